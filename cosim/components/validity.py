"""Can an FMU work at all? Its binary's functions, its modelDescription's validity.

Does the binary export every function its FMI version and interfaces require?
Looked up in the shared library the master would load (binaries/<platform>/<id>.<ext>),
before any instance is made, so that `check` refuses an FMU `run` could not use, in one line
naming what is missing, instead of the run ending in fmpy's AttributeError.

What is required:

* FMI 3.0 (3.0.1, section 2.2.1): every function declared in fmi3Functions.h, "even if they
  are only needed for interface types or optional capabilities that the FMU does not
  support" (fmusim refuses an FMU that lacks one, FMI-NOTES.md);
* FMI 2.0 (section 2.1): the common functions and those of each interface the FMU offers
  (Model Exchange, co-simulation).

Is its modelDescription.xml valid (fmpy's validation: the schema, then the rules behind it),
and are its start values numbers? Those are warnings (`check` and `run` print them with
their count): fmpy.simulate_fmu refuses such an FMU, this master flies what it can read.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import re
import tempfile
import zipfile
from pathlib import Path

import fmpy
from fmpy import platform, platform_tuple, sharedLibraryExtension

from ..errors import FmuLoadError
from .platforms import binary_problem

__all__ = ["FMI2_COMMON", "FMI2_CS", "FMI2_ME", "FMI3_FUNCTIONS", "binary_problems",
           "missing_functions", "non_numeric_starts", "require_functions",
           "required_functions", "summarize_problems", "validation_problems"]

FMI2_COMMON = (
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal",
    "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative")
FMI2_ME = (
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates")
FMI2_CS = (
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep",
    "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus")
_TYPES3 = ("Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
           "Int64", "UInt64", "Boolean", "String", "Binary", "Clock")
FMI3_FUNCTIONS = (
    "fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation", "fmi3InstantiateScheduledExecution", "fmi3FreeInstance",
    "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3EnterEventMode",
    "fmi3Terminate", "fmi3Reset",
    *(f"fmi3Get{t}" for t in _TYPES3), *(f"fmi3Set{t}" for t in _TYPES3),
    "fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies", "fmi3GetFMUState",
    "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState", "fmi3DeserializeFMUState", "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative", "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction", "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction", "fmi3SetIntervalDecimal", "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal", "fmi3SetShiftFraction", "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    # Model Exchange
    "fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep", "fmi3SetTime",
    "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators",
    "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates",
    # Co-Simulation
    "fmi3EnterStepMode", "fmi3GetOutputDerivatives", "fmi3DoStep",
    # Scheduled Execution
    "fmi3ActivateModelPartition")


def required_functions(fmi_version: str, model_exchange: bool, co_simulation: bool) -> tuple:
    """The functions the standard requires of a binary of this version and interfaces."""
    if fmi_version.startswith("3."):
        return FMI3_FUNCTIONS
    return (FMI2_COMMON + (FMI2_ME if model_exchange else ())
            + (FMI2_CS if co_simulation else ()))


def missing_functions(library: str | Path, required) -> list[str]:
    """The names in required that the shared library does not export (it is loaded, as the
    master would load it; OSError when it cannot be)."""
    lib = ctypes.CDLL(str(library))
    return [name for name in required if not hasattr(lib, name)]


_CHECKED: dict[tuple, list[str]] = {}


def binary_problems(path: str | Path, md) -> list[str]:
    """For each interface binary of the FMU at path for this machine (loadable_interfaces),
    one line per binary that lacks functions its FMI version and interfaces require (cached
    per file, size and modification time)."""
    path = Path(path)
    key = _key(path)
    if key in _CHECKED:
        return _CHECKED[key]
    if binary_problem(path) is not None:
        return []  # not loadable here at all: platforms.require_platform says why
    folder = platform_tuple if md.fmiVersion == "3.0" else platform
    binaries: dict[str, set] = {}  # archive name -> the interfaces it serves
    for label, iface in (("ME", md.modelExchange), ("CS", md.coSimulation)):
        if iface is not None:
            name = f"binaries/{folder}/{iface.modelIdentifier}{sharedLibraryExtension}"
            binaries.setdefault(name, set()).add(label)
    out = []
    with zipfile.ZipFile(path) as z, tempfile.TemporaryDirectory(prefix="fmu_functions_") as tmp:
        names = set(z.namelist())
        for name, labels in binaries.items():
            if name not in names:
                continue  # (no binary for this machine: require_platform says so)
            lib = Path(z.extract(name, tmp))
            required = required_functions(md.fmiVersion, "ME" in labels, "CS" in labels)
            try:
                missing = missing_functions(lib, required)
            except OSError as exc:
                out.append(f"its {name} cannot be loaded: {exc}")
                continue
            if missing:
                out.append(f"its {name} lacks {len(missing)} function(s) FMI "
                           f"{md.fmiVersion} requires: {', '.join(missing)}")
    _CHECKED[key] = out
    return out


def require_functions(path: str | Path, md) -> None:
    """FmuLoadError in one line when a binary of the FMU lacks a required function."""
    problems = binary_problems(path, md)
    if problems:
        raise FmuLoadError(f"{Path(path).name}: " + "; ".join(problems))


_VALIDATED: dict[tuple, list[str]] = {}


def _key(path: Path) -> tuple:
    stat = path.stat()
    return (str(path.resolve()), stat.st_size, stat.st_mtime_ns)


def validation_problems(path: str | Path) -> list[str]:
    """fmpy's validation of the FMU's modelDescription.xml (schema, then the rules behind
    it: units defined, names legal, ...), the first sentence of each problem.

    Cached in the process and on disk ($ENTRY_COSIM_CACHE/validation/, default
    ~/.cache/entry-cosim), by a hash of the modelDescription and fmpy's version: fmpy's check
    of structured names takes about 20 ms a variable (0.4-1 s for a pythonfmu FMU)."""
    path = Path(path)
    key = _key(path)
    if key in _VALIDATED:
        return _VALIDATED[key]
    try:
        with zipfile.ZipFile(path) as z:
            text = z.read("modelDescription.xml")
    except (OSError, KeyError, zipfile.BadZipFile):
        text = None
    stored = None
    if text is not None:
        digest = hashlib.sha256(text + fmpy.__version__.encode()).hexdigest()[:32]
        stored = (Path(os.environ.get("ENTRY_COSIM_CACHE") or Path.home() / ".cache"
                       / "entry-cosim") / "validation" / f"{digest}.json")
        try:
            _VALIDATED[key] = json.loads(stored.read_text())
            return _VALIDATED[key]
        except (OSError, ValueError):
            pass
    from fmpy.validation import validate_fmu  # start-up: lark and lxml's schemas, 0.3 s

    try:
        found = validate_fmu(str(path))
    except Exception as exc:  # a validator that cannot read it: say so, as a problem
        found = [f"the validator failed: {exc}"]
    _VALIDATED[key] = [_sentence(p) for p in found if p.strip()]
    if stored is not None:
        try:
            stored.parent.mkdir(parents=True, exist_ok=True)
            tmp = stored.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps(_VALIDATED[key]))
            tmp.replace(stored)
        except OSError:
            pass  # a cache that cannot be written costs only the time
    return _VALIDATED[key]


def summarize_problems(problems: list[str], shown: int = 3) -> str:
    """'N problem(s): k x <first of a kind>; ...': problems grouped by their text with the
    quoted names and the numbers taken out, most frequent first, `shown` kinds."""
    kinds: dict[str, list[str]] = {}
    for p in problems:
        kinds.setdefault(re.sub(r'"[^"]*"|\'[^\']*\'|\d+', "_", p), []).append(p)
    ordered = sorted(kinds.values(), key=len, reverse=True)
    parts = [f"{len(v)} x {v[0]}" if len(v) > 1 else v[0] for v in ordered[:shown]]
    more = len(ordered) - shown
    return (f"{len(problems)} problem(s): " + "; ".join(parts)
            + (f"; and {more} other kind(s)" if more > 0 else ""))


def non_numeric_starts(md) -> list[tuple[str, str]]:
    """(name, start) of the numeric variables whose start value is not a number (or, in FMI
    3.0, a list of numbers separated by spaces): an expression such as (m0 / (beta * S))."""
    out = []
    for v in md.modelVariables:
        start = getattr(v, "start", None)
        if start is None or v.type in ("String", "Binary", "Boolean", "Enumeration", "Clock"):
            continue
        if not _numbers(str(start)):
            out.append((v.name, str(start)))
    return out


def _numbers(text: str) -> bool:
    """Is text one number, or numbers separated by spaces (an FMI 3.0 array's start)?"""
    parts = text.split()
    try:
        for x in parts:
            float(x)
    except ValueError:
        return False
    return bool(parts)


def _sentence(problem: str) -> str:
    """A problem's first sentence (fmpy appends parser diagnostics to some)."""
    line = problem.strip().splitlines()[0]
    head, dot, _ = line.partition(". ")
    return head + "." if dot else line
