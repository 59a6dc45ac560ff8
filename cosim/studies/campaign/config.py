"""A campaign's configuration: how many runs of which experiment, the dispersions and the
seed they are drawn from (run i's values depend only on the seed and i), the columns of its
runs.csv, and the JSON it travels to the workers in."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ...entry import experiment as ex
from .dispersions import TABLE_2, Dispersion
from ..floor import FLOOR_COLUMNS

PAPER_MC_GAINS = {"eps0": 20.0, "a": 20.0, "b": 5.0, "l1": 2.0, "l2": 1.0, "eps": 0.45}
RESULT_COLUMNS = ("downrange_error_km", "altitude_error_km", "crossrange_km", "miss_km",
                  "bank_reversals", "final_time_s", "final_velocity_mps", "drag_error_rms",
                  "saturated_fraction", "termination", "status", "error")


@dataclass(frozen=True)
class CampaignConfig:
    """A campaign: `runs` flights of `base` with `dispersions` drawn from `seed`.

    The base experiment's controller parameters default to the paper's Monte Carlo gains
    (eps0 = 20, a = 20, b = 5, l1 = 2, l2 = 1, eps = 0.45); anything set in base overrides.
    """

    runs: int = 1000
    seed: int = 0
    dispersions: tuple[Dispersion, ...] = TABLE_2
    base: ex.EntryExperiment = field(default_factory=ex.EntryExperiment)
    # Fly each draw's plant alone at full lift up and down too: the floor columns of
    # runs.csv (cosim/studies/floor.py), through the system's own wiring: our plant, a swapped one
    # through its mapping, or an SSP's.
    floor: bool = True

    def experiment(self) -> ex.EntryExperiment:
        """The base experiment with the Monte Carlo gains filled in (set where the guidance
        has them: a swapped guidance without them flies with its own values)."""
        given = dict(self.base.controller_parameters)
        ctrl = {**PAPER_MC_GAINS, **given}
        optional = tuple(self.base.optional_parameters) + tuple(
            f"controller.{k}" for k in PAPER_MC_GAINS if k not in given)
        return replace(self.base, controller_parameters=ctrl,
                       optional_parameters=tuple(dict.fromkeys(optional)))

    def problems(self) -> list[str]:
        out = []
        if not isinstance(self.runs, int) or self.runs < 1:
            out.append(f"runs = {self.runs!r}: must be a whole number >= 1")
        if not isinstance(self.seed, int) or self.seed < 0:
            out.append(f"seed = {self.seed!r}: must be a whole number >= 0")
        for d in self.dispersions:
            out += d.problems()
        base = self.experiment()
        fixed = {f"{c}.{k}" for c, ps in base.parameters().items() for k in ps}
        out += [f"dispersion {d.variable!r}: also set with --set; choose one"
                for d in self.dispersions if d.variable in fixed and
                d.name in dict(getattr(self.base, f"{d.component}_parameters"))]
        return out

    def draw(self, i: int) -> dict[str, float]:
        """Run i's dispersed values {component.variable: value}; depends only on (seed, i)."""
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, i]))
        return {d.variable: d.sample(rng) for d in self.dispersions}

    def run_experiment(self, values: dict[str, float],
                       base: ex.EntryExperiment | None = None) -> ex.EntryExperiment:
        """The experiment of a run's values; base: self.experiment(), or that experiment
        with other FMU files (a worker's copies), when the caller has it."""
        base = self.experiment() if base is None else base
        params = {c: dict(p) for c, p in base.parameters().items()}
        for key, value in values.items():
            comp, _, name = key.partition(".")
            params[comp][name] = value
        ctrl = dict(params["controller"])
        drag_rate = ctrl.pop("drag_rate_source", base.drag_rate)
        return replace(base, plant_parameters=params["plant"], controller_parameters=ctrl,
                       drag_rate=drag_rate)

    def describe(self) -> dict:
        """Everything that defines the campaign's results (stored with them)."""
        base = self.experiment()
        return {
            "runs": self.runs,
            "seed": self.seed,
            "sampling": "numpy default_rng(SeedSequence([seed, run])); dispersions drawn in "
                        "the order listed",
            "dispersions": [asdict(d) for d in self.dispersions],
            "comm_step_s": base.comm_step,
            "scheme": base.scheme,
            "drag_rate_source": base.drag_rate,
            "stop_time_s": base.stop_time,
            "parameters": base.parameters(),
            "plant_fmu": str(base.fmu_path("plant")),
            "controller_fmu": str(base.fmu_path("controller")),
            "ssp": None if base.ssp is None else str(base.ssp),
            "plant_mapping": base.mapping_label("plant"),
            "controller_mapping": base.mapping_label("controller"),
            "floor": self.floor,
        }

    def columns(self) -> list[str]:
        floor = list(FLOOR_COLUMNS) if self.floor else []
        # the floor before termination, status, error: those stay the last three
        return (["run"] + [d.variable for d in self.dispersions] + list(RESULT_COLUMNS[:-3])
                + floor + list(RESULT_COLUMNS[-3:]))


def config_to_json(config: CampaignConfig) -> str:
    d = {"runs": config.runs, "seed": config.seed,
         "dispersions": [asdict(x) for x in config.dispersions],
         "base": config.base.to_dict(), "floor": config.floor}
    return json.dumps(d, sort_keys=True)


def config_from_json(text: str) -> CampaignConfig:
    d = json.loads(text)
    return CampaignConfig(runs=d["runs"], seed=d["seed"],
                          dispersions=tuple(Dispersion(**x) for x in d["dispersions"]),
                          base=ex.EntryExperiment.from_dict(d["base"]),
                          floor=d.get("floor", True))


__all__ = ["CampaignConfig", "PAPER_MC_GAINS", "RESULT_COLUMNS", "config_from_json",
           "config_to_json"]
