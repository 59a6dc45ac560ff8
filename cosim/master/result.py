"""What a run of the master recorded (Result), and the one table of how a run can end.

ENDED_BY names every value of Result.ended_by with its meaning; the master, the compiled
loop and every reader of a result use these names, never string literals of their own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .algorithm import Settings

STOP_TIME = "stop-time"
STOP_SIGNAL = "stop-signal"
STOP_CONDITION = "stop-condition"
TERMINATE_SIMULATION = "terminate-simulation"
ERROR = "error"
GROUND = "ground"
ENDED_BY = {
    STOP_TIME: "the stop time was reached",
    STOP_SIGNAL: "the stop signal (a component output) became non-zero",
    STOP_CONDITION: "the stop condition `output op threshold` held",
    TERMINATE_SIMULATION: "a component's FMU asked to end the simulation",
    ERROR: "a component failed (the partial result of a CosimulationError)",
    GROUND: "the bound Settings.limit held (the entry loop's ground: altitude <= 0, for a plant "
            "that does not report the ground itself)",
}


@dataclass
class Result:
    """What a run recorded: one row per communication point.

    time[k] = t0 + k h; columns["component.output"][k] is that output at t_k (after the
    exchange at t_k). `ended_by` is one of ENDED_BY (a component's FMU asked to end:
    metadata['terminated'] = {component: the time its state reached}).

    As a table (a notebook's view): `names` is ["time", every column]; `r[name]` is that
    column as a numpy array ("time" included); `len(r)` its rows; `name in r`; iterating
    gives the names; `r.array()` (or `numpy.asarray(r)`) the rows x names float array;
    `r.to_pandas()` a pandas DataFrame of the same (pandas only if installed).
    """

    time: np.ndarray
    columns: dict[str, np.ndarray]
    settings: Settings
    ended_by: str
    steps: int
    metadata: dict = field(default_factory=dict)
    # base-step indices at which each component sampled (exchanged and stepped), for the
    # components whose samples are not every row (multi-rate, jitter)
    samples: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def names(self) -> list[str]:
        """"time", then every recorded output, in recording order."""
        return ["time", *self.columns]

    def __getitem__(self, key: str) -> np.ndarray:
        if key == "time":
            return self.time
        try:
            return self.columns[key]
        except KeyError:
            raise KeyError(f"no recorded output {key!r}; have time, "
                           f"{', '.join(self.columns)}") from None

    def __contains__(self, key) -> bool:
        return key == "time" or key in self.columns

    def __iter__(self):
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.time)

    def final(self, key: str) -> float:
        return float(self[key][-1])

    def array(self, names=None) -> np.ndarray:
        """The rows as a (len(self), len(names)) float array; names: default self.names."""
        names = self.names if names is None else list(names)
        if not names:
            return np.empty((len(self), 0))
        return np.column_stack([np.asarray(self[n], dtype=float) for n in names])

    def __array__(self, dtype=None, copy=None):
        a = self.array()
        return a if dtype is None else a.astype(dtype)

    def to_pandas(self):
        """A pandas DataFrame: one column per name ("time" first), one row per point. Needs
        pandas (not a dependency of this project): ImportError saying so otherwise."""
        try:
            import pandas  # optional: pandas, not a dependency (the DataFrame view only)
        except ImportError:
            raise ImportError("Result.to_pandas needs pandas (pip install pandas); "
                              "Result.array() gives the same table as a numpy array") from None
        return pandas.DataFrame({n: self[n] for n in self.names})
