"""The whole closed loop as one co-simulation FMU, with fmpy's container-FMU support
(`fmpy.container_fmu`): `entry-cosim export-fmu loop.fmu [--fmus native] [--set ...]`.

The container (fmpy's prebuilt container binary; FMI 2.0 here) holds the plant, the guidance
and, for the native pair, a LinearTransformation FMU that turns the bank command [rad] into
EntryPlantC's degrees (the container connects variables one to one, without gains). Every
fixed step h of the container: all components step from t_k to t_k + h, then the
connections are copied in the order written: the plant's outputs to the guidance's inputs
first, then the guidance's (direct-feedthrough) command to the plant. So the command held
over [t_k, t_k + h] is computed from the plant's outputs at t_k: the zero-delay
sampled-data loop of our master's Gauss-Seidel scheme, one communication step h.

The container exposes the plant's outputs under "plant.<name>" and the guidance's command,
drag reference and drag-rate estimate under "controller.<name>" (contract names), and every
parameter of its components (for the native pair bank_to_deg's too) as a container parameter
"<component>.<name>" with the value given by --set (or the FMU's default).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Mapping

import fmpy
from ..components.model_description import read as read_model_description
from fmpy.model_description import (CoSimulation, DefaultExperiment, ModelDescription,
                                    ModelVariable, Unknown)

from ..errors import ConfigurationError, EntryCosimError
from ..master.algorithm import comm_step_problem
from ..fmu_src.contract import interface
from .system import ensure_fmus
from ..fmu_src.native.models import DEG_PER_RAD, LINEAR
from ..fmu_src.native.build import ensure_native
from ..system.native_pair import native_mapping

OUTPUTS = ("state_time", "altitude", "velocity", "flight_path_angle", "downrange",
           "crossrange", "drag_accel", "termination")


def export_loop_fmu(out: str | Path, fmus: str = "python",
                    parameters: Mapping[str, Mapping[str, object]] | None = None,
                    fmu_dir: str | Path = Path("build") / "fmu", comm_step: float = 0.1) -> Path:
    """Write the loop FMU to out; returns its path."""
    try:  # start-up: fmpy's container-FMU builder (attrs, jinja2) is for export-fmu only
        from fmpy.container_fmu.cli import create_container_fmu  # start-up: as above
    except ImportError:
        raise EntryCosimError(
            f"export-fmu needs fmpy's container FMU (fmpy.container_fmu, fmpy >= 0.3.28); "
            f"this environment has fmpy {fmpy.__version__}: pip install 'fmpy>=0.3.28'"
        ) from None
    from fmpy.container_fmu.config import (  # start-up: as above
        Component, Configuration, Connection)
    from attrs import evolve  # start-up: as above (attrs comes with the container builder)


    if comm_step_problem(comm_step) is not None:
        raise ConfigurationError(comm_step_problem(comm_step))
    parameters = {c: dict(v) for c, v in (parameters or {}).items()}
    plant_fmu, ctrl_fmu = ensure_fmus(Path(fmu_dir), fmus=fmus)
    comps = {"plant": plant_fmu, "controller": ctrl_fmu}
    if fmus == "native":

        comps["bank_to_deg"] = ensure_native(LINEAR, fmu_dir)
        parameters.setdefault("bank_to_deg", {})["factor"] = DEG_PER_RAD
        mapping = native_mapping()
    else:
        mapping = None
    mds = {n: read_model_description(p) for n, p in comps.items()}
    var = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
    components = {n: Component(name=n, filename=Path(p), modelDescription=mds[n])
                  for n, p in comps.items()}

    def plant_name(contract):
        return mapping.fmu_name(contract) if mapping else contract

    problems = []
    for comp, values in parameters.items():
        for name in values:
            v = var.get(comp, {}).get(name)
            if v is None or v.causality != "parameter":
                problems.append(f"{comp}.{name}: not a parameter of {comps.get(comp, comp)}")
    if problems:
        raise ConfigurationError("; ".join(problems))

    def conn(a, out_var, b, in_var):
        # fmpy writes a connection's type as the connector's: FMI 3.0 names for the container
        typed = {"Real": "Float64", "Integer": "Int32"}
        return Connection(components[a], [evolve(out_var, type=typed.get(out_var.type,
                                                                           out_var.type))],
                          components[b], [in_var])

    connections = []
    for src, o, dst, i in interface.LOOP_CONNECTIONS:  # plant -> guidance first
        if src == "plant":
            connections.append(conn("plant", var["plant"][plant_name(o)], "controller",
                                    var["controller"][i]))
    if fmus == "native":
        connections.append(conn("controller", var["controller"]["bank_angle"], "bank_to_deg",
                                var["bank_to_deg"]["u"]))
        connections.append(conn("bank_to_deg", var["bank_to_deg"]["y"], "plant",
                                var["plant"]["bank_cmd_deg"]))
    else:
        connections.append(conn("controller", var["controller"]["bank_angle"], "plant",
                                var["plant"]["bank_angle"]))

    variables, mappings = [ModelVariable(type="Real", variability="continuous",
                                         causality="independent", name="time")], {}
    for comp in comps:
        for v in mds[comp].modelVariables:
            if v.causality != "parameter":
                continue
            start = parameters.get(comp, {}).get(v.name, v.start)
            if isinstance(start, bool):  # xs:boolean: str(True) is "True", not valid XML
                start = "true" if start else "false"
            cv = ModelVariable(type=v.type, variability="fixed", causality="parameter",
                               name=f"{comp}.{v.name}", initial="exact",
                               start=None if start is None else str(start),
                               description=v.description)
            variables.append(cv)
            mappings[cv] = [(components[comp], v)]
    outputs = []
    shown = [("plant", n, plant_name(n)) for n in OUTPUTS] + [
        ("controller", n, n) for n in ("bank_angle", "drag_ref", "drag_rate_estimate")]
    for comp, contract, name in shown:
        v = var[comp][name]
        cv = ModelVariable(type=v.type, variability="discrete" if v.type != "Real" else
                           "continuous", causality="output", initial="calculated",
                           name=f"{comp}.{contract}", description=v.description)
        variables.append(cv)
        outputs.append(cv)
        mappings[cv] = [(components[comp], v)]
    md = ModelDescription(
        fmiVersion="2.0", modelName="EntryLoop", instantiationToken="",
        description=f"Guided Mars entry: the {fmus} plant and drag-tracking guidance in one FMU "
                    f"(fmpy container; zero-delay loop, step {comm_step:g} s)",
        defaultExperiment=DefaultExperiment(startTime="0", stopTime="240",
                                            stepSize=repr(float(comm_step))),
        coSimulation=CoSimulation(fixedInternalStepSize=float(comm_step)),
        modelVariables=variables,
        outputs=[Unknown(variable=v, dependencies=[]) for v in outputs],
        initialUnknowns=[Unknown(variable=v) for v in outputs])
    config = Configuration(parallelDoStep=False, modelDescription=md,
                           components=list(components.values()), connections=connections,
                           variableMappings=mappings)
    out = Path(out).resolve()
    if out.is_dir():
        raise ConfigurationError(f"{out}: is a folder; give the FMU file to write")
    part = out.with_name(out.name + ".part")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix="entry_loop_fmu_") as tmp:
            create_container_fmu(config, Path(tmp), part)
        part.replace(out)
    except OSError as exc:
        part.unlink(missing_ok=True)
        raise ConfigurationError(f"{out}: cannot be written ({exc.strerror})") from None
    return out


__all__ = ["OUTPUTS", "export_loop_fmu"]
