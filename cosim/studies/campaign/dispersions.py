"""Dispersions of a Monte Carlo campaign: one dispersed FMU parameter each, the paper's
Table 2, and the TOML file that lists them (`mc --dispersions`)."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import ConfigurationError
from ...entry.system import COMPONENTS

DISTRIBUTIONS = ("uniform", "normal")


@dataclass(frozen=True)
class Dispersion:
    """One dispersed FMU parameter, `component.variable`.

    uniform: low <= x <= high. normal: mean, std, truncated to [low, high] when given.
    """

    variable: str
    distribution: str = "uniform"
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None

    @property
    def component(self) -> str:
        return self.variable.partition(".")[0]

    @property
    def name(self) -> str:
        return self.variable.partition(".")[2]

    def problems(self) -> list[str]:
        label = f"dispersion {self.variable!r}"
        if not isinstance(self.variable, str):
            return [f"{label}: variable must be a name in quotes, COMPONENT.VARIABLE"]
        if not isinstance(self.distribution, str):
            return [f"{label}: distribution = {self.distribution!r} must be one of "
                    + ", ".join(DISTRIBUTIONS) + " (in quotes)"]
        comp, dot, name = self.variable.partition(".")
        out = []
        if not dot or comp not in COMPONENTS or not name:
            out.append(f"{label}: must be COMPONENT.VARIABLE with COMPONENT one of "
                       + ", ".join(COMPONENTS))
        if self.distribution not in DISTRIBUTIONS:
            return out + [f"{label}: distribution {self.distribution!r} must be one of "
                          + ", ".join(DISTRIBUTIONS)]
        nums = {k: getattr(self, k) for k in ("low", "high", "mean", "std")}
        for k, v in nums.items():
            if isinstance(v, bool):
                out.append(f"{label}: {k} = {str(v).lower()} is true/false, not a number")
            elif v is not None and not (isinstance(v, (int, float)) and math.isfinite(v)):
                out.append(f"{label}: {k} = {v!r} must be a finite number")
        if out:
            return out
        if self.distribution == "uniform":
            if self.low is None or self.high is None or not self.low <= self.high:
                out.append(f"{label}: uniform needs low <= high (got low={self.low}, "
                           f"high={self.high})")
        else:
            if self.mean is None or self.std is None or self.std < 0:
                out.append(f"{label}: normal needs mean and std >= 0")
            lo = -math.inf if self.low is None else self.low
            hi = math.inf if self.high is None else self.high
            if self.mean is not None and not lo <= self.mean <= hi:
                out.append(f"{label}: mean {self.mean} lies outside its bounds [{lo}, {hi}]")
        return out

    def sample(self, rng: np.random.Generator) -> float:
        if self.distribution == "uniform":
            return float(rng.uniform(self.low, self.high))
        if self.std == 0:
            return float(self.mean)
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        for _ in range(10_000):  # rejection: exact for any bounds that keep some mass
            x = float(rng.normal(self.mean, self.std))
            if lo <= x <= hi:
                return x
        raise ConfigurationError(f"dispersion {self.variable!r}: its bounds [{lo}, {hi}] keep "
                                 "almost none of the normal distribution")


# The paper's Table 2: uniform, mass +-5 %, density +-20 %, C_L +-30 %, C_D +-30 %.
TABLE_2 = (
    Dispersion("plant.mass_factor", "uniform", 0.95, 1.05),
    Dispersion("plant.density_factor", "uniform", 0.80, 1.20),
    Dispersion("plant.cl_factor", "uniform", 0.70, 1.30),
    Dispersion("plant.cd_factor", "uniform", 0.70, 1.30),
)


def load_dispersions(path: str | Path) -> tuple[Dispersion, ...]:
    """Read a TOML dispersion file: one [[dispersion]] table per variable, e.g.

        [[dispersion]]
        variable = "plant.density_factor"
        distribution = "normal"   # or "uniform"
        mean = 1.0
        std = 0.07
        low = 0.8                 # bounds (the range, for uniform)
        high = 1.2
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigurationError(f"dispersion file {path}: no such file") from None
    except IsADirectoryError:
        raise ConfigurationError(f"dispersion file {path}: is a folder") from None
    except OSError as exc:
        raise ConfigurationError(f"dispersion file {path}: cannot be read ({exc.strerror})"
                                 ) from None
    except UnicodeDecodeError as exc:
        raise ConfigurationError(f"dispersion file {path}: is not UTF-8 text (byte "
                                 f"{exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigurationError(f"dispersion file {path}: not valid TOML: {exc}") from None
    entries = data.get("dispersion")
    if not isinstance(entries, list) or not entries or not all(
            isinstance(e, dict) for e in entries):
        raise ConfigurationError(f"dispersion file {path}: needs at least one [[dispersion]] "
                                 "table (dispersion = [...] of anything else is not one)")
    unknown_top = sorted(set(data) - {"dispersion"})
    if unknown_top:
        raise ConfigurationError(f"dispersion file {path}: unknown keys {unknown_top} (only "
                                 "[[dispersion]] tables)")
    allowed = {"variable", "distribution", "low", "high", "mean", "std"}
    out, problems = [], []
    for k, entry in enumerate(entries, start=1):
        unknown = set(entry) - allowed
        if unknown or "variable" not in entry:
            problems.append(f"dispersion #{k}: " + (f"unknown keys {sorted(unknown)}" if unknown
                                                    else "needs a 'variable'"))
            continue
        d = Dispersion(**entry)
        found = d.problems()
        problems += [p.replace(f"dispersion {d.variable!r}", f"dispersion #{k}")
                     if not isinstance(d.variable, str) else p for p in found]
        out.append(d)
    names = [d.variable for d in out if isinstance(d.variable, str)]
    problems += [f"dispersion {n!r}: given twice" for n in sorted(set(names))
                 if names.count(n) > 1]
    if problems:
        raise ConfigurationError(f"dispersion file {path}: " + "; ".join(problems))
    return tuple(out)


__all__ = ["DISTRIBUTIONS", "Dispersion", "TABLE_2", "load_dispersions"]
