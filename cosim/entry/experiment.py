"""The guided-entry experiment: one flight of a plant and a guidance, as a frozen config.

This layer knows the entry problem (what the mission targets are, what to report); the
system description below it knows how the loop is wired, the master nothing of either.

Data flow, the same for every run, campaign and sweep: EntryExperiment (this frozen config)
-> check() before anything runs (checks.py) -> loop.describe(): one
SystemDescription (the project's own loop, a loop of swapped FMUs through their mappings, or
an SSP) -> open_master(): the Master -> Result -> finish(): contract names (aliases), the end
located (flight.py) -> summarize(): what can be derived, errors against the mission targets,
saying what it derived and what was not given (summary.py) -> trajectory.csv,
summary.json (outputs.py), figures. A user's --set values are read by assignments.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Mapping

from ..components.model_exchange import DEFAULT_SOLVER, SolverOptions
from ..errors import ConfigurationError
from .system import CONTROLLER_FMU_NAME, DEFAULT_FMU_DIR, PLANT_FMU_NAME, mapping_of, mapping_to_dict
from ..master.algorithm import Settings
from ..system.native_pair import NATIVE_CONTROLLER, NATIVE_PLANT


@dataclass(frozen=True)
class EntryExperiment:
    """One guided flight. FMU paths of None mean the project's own FMUs in fmu_dir, built
    when missing or out of date. Parameters are {variable: value} per component."""

    plant_fmu: Path | None = None
    controller_fmu: Path | None = None
    fmu_dir: Path = DEFAULT_FMU_DIR
    comm_step: float = 0.1
    scheme: str = "gauss-seidel"
    drag_rate: str = "observer"
    plant_parameters: Mapping[str, object] = field(default_factory=dict)
    controller_parameters: Mapping[str, object] = field(default_factory=dict)
    stop_time: float = 1000.0
    controller_period: float | None = None  # [s] sample period T_c; None: the comm step
    # Flight-computer timing (realized by the master, for any guidance FMU): the command
    # computed from the sample at t_k is applied from t_k + latency [s], a whole multiple
    # of the comm step in [0, T_c]; each sample instant moves by whole plant steps drawn
    # uniformly within +-jitter [s] (seeded by jitter_seed).
    latency: float = 0.0
    jitter: float = 0.0
    jitter_seed: int = 0
    # A whole system as an SSP instead (components, connections, parameter bindings); its
    # components must be named plant and controller with the contract's outputs (directly
    # or through the SSP's aliases). Parameters given here override its bindings, by the
    # FMUs' own variable names; drag_rate is then the SSP's unless set as a parameter.
    ssp: Path | None = None
    # How a swapped FMU meets the contract (cosim/system/mapping.py): a mapping file (Path), or a
    # Mapping, or its dict form; parameters above are then still by contract names.
    plant_mapping: object = None
    controller_mapping: object = None
    # "component.name" of parameters set only where the FMU has them (defaults a study
    # adds, like the Monte Carlo gains, which a swapped guidance may not have)
    optional_parameters: tuple[str, ...] = ()
    # Which of the project's pairs: "python" (EntryPlant, DragGuidance: pythonfmu) or
    # "native" (EntryPlantC, DragGuidanceC: C, see native_pair.py). Only for FMUs not given.
    fmus: str = "python"
    # A Model Exchange plant: the master's integrator between communication points
    # (cosim/components/model_exchange.py): relative tolerance, and scipy method RK45 or DOP853
    me_rtol: float = DEFAULT_SOLVER.rtol
    me_method: str = DEFAULT_SOLVER.method
    # Which interface of a plant FMU with both the master runs: auto (co-simulation where
    # the FMU has it), co-simulation, or model-exchange (integrated as above)
    plant_interface: str = "auto"

    _PATHS = ("plant_fmu", "controller_fmu", "fmu_dir", "ssp")
    _MAPPINGS = ("plant_mapping", "controller_mapping")

    def to_dict(self) -> dict:
        """Plain JSON-able fields (paths as strings, mappings with their content): how an
        experiment travels to workers (no shared file system needed)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        for k in self._PATHS:
            if d[k] is not None:
                d[k] = str(d[k])
        for k in self._MAPPINGS:
            if d[k] is not None:
                d[k] = mapping_to_dict(mapping_of(d[k], k.partition("_")[0]))
        d["plant_parameters"] = dict(self.plant_parameters)
        d["controller_parameters"] = dict(self.controller_parameters)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "EntryExperiment":
        d = dict(d)
        for k in cls._PATHS:
            if d.get(k) is not None:
                d[k] = Path(d[k])
        d["optional_parameters"] = tuple(d.get("optional_parameters", ()))
        return cls(**d)

    def mapping_label(self, component: str) -> str | None:
        """The mapping of a component as a string (its file, or its source), or None."""
        m = getattr(self, f"{component}_mapping")
        if m is None:
            return None
        if isinstance(m, dict):
            return str(m.get("source", "mapping"))
        return str(getattr(m, "source", m))

    def controller_rate(self) -> int:
        """T_c / h as a whole number of plant steps (1 when T_c is not given)."""
        if self.controller_period is None:
            return 1
        tc, h = self.controller_period, self.comm_step
        bad = ConfigurationError(
            f"controller period T_c = {tc} s: must be a whole multiple of the plant's "
            f"communication step h = {h} s (e.g. {h:g}, {2 * h:g}, {10 * h:g} s)")
        if not (isinstance(tc, (int, float)) and math.isfinite(tc) and tc > 0):
            raise bad
        if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
            return 1  # the comm step's own problem is reported by Settings.problems()
        n = round(tc / h)
        if n < 1 or abs(n * h - tc) > 1e-9 * tc:
            raise bad
        return n

    def latency_steps(self) -> int:
        """L / h as a whole number of plant steps, 0 <= L <= T_c."""
        lat, h = self.latency, self.comm_step
        if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
            return 0  # the comm step's own problem is reported by Settings.problems()
        tc = h * self.controller_rate()
        bad = ConfigurationError(
            f"latency L = {lat} s: must be a whole multiple of the plant's communication step "
            f"h = {h:g} s with 0 <= L <= T_c = {tc:g} s (e.g. 0, {h:g}, {tc:g} s)")
        if isinstance(lat, bool) or not isinstance(lat, (int, float)) or not math.isfinite(lat):
            raise bad
        d = round(lat / h)
        if abs(d * h - lat) > 1e-9 * max(h, abs(lat)) or not 0 <= d <= round(tc / h):
            raise bad
        return d

    def jitter_seconds(self) -> float:
        j = self.jitter
        if isinstance(j, bool) or not isinstance(j, (int, float)) or not math.isfinite(j) \
                or j < 0:
            raise ConfigurationError(f"jitter J = {j} s: must be a number of seconds >= 0")
        return float(j)

    def fmu_path(self, component: str) -> Path:
        if self.ssp is not None:
            return Path(self.ssp)
        given = self.plant_fmu if component == "plant" else self.controller_fmu
        if given is not None:
            return Path(given)
        if self.fmus == "native":

            return Path(self.fmu_dir) / (NATIVE_PLANT if component == "plant"
                                         else NATIVE_CONTROLLER)
        return Path(self.fmu_dir) / (PLANT_FMU_NAME if component == "plant" else CONTROLLER_FMU_NAME)

    def own_fmu(self, component: str) -> bool:
        if self.ssp is not None:
            return False
        return (self.plant_fmu if component == "plant" else self.controller_fmu) is None

    def parameters(self) -> dict[str, dict[str, object]]:
        """Per-component parameter values the master sets (drag_rate included, except for
        an SSP, whose own binding stands unless drag_rate_source is set explicitly)."""
        extra = {} if self.ssp is not None else {"drag_rate_source": self.drag_rate}
        ctrl = {**extra, **dict(self.controller_parameters)}
        return {"plant": dict(self.plant_parameters), "controller": ctrl}

    def solver(self) -> SolverOptions:
        """How a Model Exchange FMU of the loop is integrated (unused for co-simulation)."""
        return SolverOptions(rtol=self.me_rtol, method=self.me_method)

    def settings(self) -> Settings:
        n, d, jitter = self.controller_rate(), self.latency_steps(), self.jitter_seconds()
        return Settings(comm_step=self.comm_step, scheme=self.scheme, stop_time=self.stop_time,
                        stop_signal=("plant", "termination"),
                        rates={"controller": n} if n != 1 else {},
                        latency={"controller": d} if d else {},
                        jitter={"controller": float(jitter)} if jitter else {},
                        jitter_seed=self.jitter_seed)



__all__ = ["EntryExperiment"]
