"""Settings.limit: a bound the run does not cross, a stop condition with an ended_by of its
own (GROUND: the entry loop's ground), on mock components (no FMU)."""

from __future__ import annotations

import pytest

from entry_cosim.components.component import Component
from entry_cosim.errors import ConfigurationError
from entry_cosim.master.algorithm import Master, Settings
from entry_cosim.master.result import GROUND


class Falling(Component):
    """One output h(t) = h0 - v t, exact at every communication point; parameter v."""

    input_names = ()
    output_names = ("h", "v")

    def __init__(self, name="body", h0=10.0):
        self.name, self.h0 = name, h0
        self.variables = {}

    def initialize(self, start_time, parameters):
        self.t, self.speed = start_time, float(dict(parameters).get("v", 1.0))

    def input_handles(self, names):
        return None

    def set_inputs(self, handles, values):
        pass

    def get_outputs(self):
        return [self.h0 - self.speed * self.t, self.speed]

    def do_step(self, t, h):
        self.t = t + h

    def reset(self):
        pass

    def close(self):
        pass


def test_the_limit_ends_the_run_with_its_own_name():
    m = Master([Falling()], [])
    r = m.run(Settings(comm_step=0.3, stop_time=100.0, limit=("body", "h", "<=", 0.0)))
    # h = 10 - t: the first point at or below 0 is t = 10.2 (k = 34)
    assert r.ended_by == GROUND and r.steps == 34
    assert r.time[-1] == pytest.approx(10.2) and r["body.h"][-1] <= 0.0 < r["body.h"][-2]
    assert r.metadata["limit_threshold"] == 0.0


def test_a_stop_condition_that_holds_first_wins_and_at_the_same_point_too():
    m = Master([Falling()], [])
    early = Settings(comm_step=1.0, stop_time=100.0, stop_when=("body", "h", "<=", 5.0),
                     limit=("body", "h", "<=", 0.0))
    assert m.run(early).ended_by == "stop-condition"
    same = Settings(comm_step=1.0, stop_time=100.0, stop_when=("body", "h", "<=", 0.0),
                    limit=("body", "h", "<=", 0.0))
    r = m.run(same)
    assert r.ended_by == "stop-condition" and r.time[-1] == 10.0


def test_a_parameter_threshold_follows_the_run():
    """(parameter, a, b): the limit at a * v + b with this run's v."""
    m = Master([Falling()], [])
    s = Settings(comm_step=0.5, stop_time=100.0, limit=("body", "h", "<=", ("v", 2.0, 1.0)))
    r = m.run(s, {"body": {"v": 2.0}})  # threshold 5: h = 10 - 2 t <= 5 at t = 2.5
    assert r.ended_by == GROUND and r.time[-1] == 2.5 and r.metadata["limit_threshold"] == 5.0


@pytest.mark.parametrize("limit, said", [
    (("body", "h", "<=", 0.0, "ground"), "limit = "),
    (("body", "h", "=<", 0.0), "op one of"),
    (("body", "h", "<=", float("nan")), "finite threshold"),
    (("body", "x", "<=", 0.0), "limit body.x: no such output"),
])
def test_a_bad_limit_is_refused_naming_it(limit, said):
    with pytest.raises(ConfigurationError, match="limit") as info:
        Master([Falling()], []).run(Settings(comm_step=1.0, stop_time=5.0, limit=limit))
    assert said in str(info.value)
