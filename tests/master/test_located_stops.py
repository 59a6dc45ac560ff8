"""The master's logic for stops a component locates itself (a Model Exchange FMU's
integrator, components/model_exchange.py): which stops it is handed, and what the run
records when it stops. Mock components, no FMU."""

from __future__ import annotations

import pytest

from entry_cosim.components.component import Component
from entry_cosim.master.algorithm import Master, Settings
from entry_cosim.master.result import STOP_CONDITION, STOP_SIGNAL, TERMINATE_SIMULATION


class Falling(Component):
    """y = 10 - t, and a flag; it stops itself where a watched stop first holds (found
    analytically, as an integrator would locate it), or at `terminate_at` as its FMU's
    terminateSimulation."""

    output_names = ("y", "flag")
    input_names = ()

    def __init__(self, name="plant", terminate_at=None):
        self.name, self.terminate_at = name, terminate_at
        self.handed = None

    def watch(self, stops):
        self.handed = [name for name, _ in stops]
        self._tests = stops

    def initialize(self, start_time, parameters):
        self.t, self.stopped_by = start_time, None

    def input_handles(self, names):
        return None

    def set_inputs(self, handles, values):
        pass

    def get_outputs(self):
        return [10.0 - self.t, 1.0 if self.t >= 7.25 else 0.0]

    def do_step(self, t, h):
        if self.stopped_by:
            return self.t
        for k in range(1, 1001):  # fine enough to find the instants below exactly
            tk = t + h * k / 1000
            self.t = tk
            y, flag = self.get_outputs()
            values = {"y": y, "flag": flag}
            if any(test(values[name]) for name, test in self._tests):
                self.stopped_by = "watch"
                return tk
            if self.terminate_at is not None and tk >= self.terminate_at:
                self.stopped_by = "terminate"
                return tk
        return None


@pytest.mark.parametrize("settings,ended_by,t_end,handed", [
    (Settings(comm_step=1.0, stop_time=20.0, stop_when=("plant", "y", "<=", 3.5)),
     STOP_CONDITION, 6.5, ["y"]),
    (Settings(comm_step=1.0, stop_time=20.0, stop_signal=("plant", "flag")),
     STOP_SIGNAL, 7.25, ["flag"]),
    (Settings(comm_step=1.0, stop_time=20.0, stop_signal=("plant", "flag"),
              stop_when=("plant", "y", "<=", 3.5)), STOP_CONDITION, 6.5, ["flag", "y"]),
])
def test_the_component_is_handed_its_stops_and_its_end_is_recorded(settings, ended_by, t_end,
                                                                   handed):
    plant = Falling()
    result = Master([plant], []).run(settings)
    assert plant.handed == handed
    assert result.ended_by == ended_by
    assert result.metadata["end_event"] == {"component": "plant", "time": pytest.approx(t_end)}
    assert result.time[-1] == pytest.approx(t_end // 1.0 + 1.0)  # the next point
    assert result.final("plant.y") == pytest.approx(10.0 - t_end)  # the event's outputs


def test_a_stop_on_another_component_is_not_handed_and_terminate_alone_is_not_an_end_event():
    plant = Falling(terminate_at=4.5)
    other = Falling("other")
    result = Master([plant, other], []).run(
        Settings(comm_step=1.0, stop_time=20.0, stop_when=("other", "y", "<=", 0.5)))
    assert plant.handed == [] and other.handed == ["y"]
    assert result.ended_by == TERMINATE_SIMULATION
    assert "end_event" not in result.metadata
    assert result.metadata["terminated"]["plant"] == pytest.approx(4.5)
