"""A mapping's stop_when on a transformed plant output (FMU value = gain * contract +
offset, both not trivial), walked exactly at the threshold: the condition the entry system
gives the master (entry/system.py _stop_condition: the threshold in the FMU's units, the
operator mirrored for a negative gain, a parameter threshold's (a, b)) and the master's
stop at the first communication point where it holds, equality included for <= and >=,
not for < and >."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from entry_cosim.entry.system import _stop_condition
from entry_cosim.master.algorithm import Master, Settings
from entry_cosim.system.mapping import Mapped, parse_stop_when

from tests.master.test_master import FunctionComponent

H = 0.5


def _plant(name, gain, offset, parameter=None, start=None):
    """y(t) = gain * V(t) + offset, V(t) = 603 - 10 t [m/s]: V = 503 exactly at t = 10 s
    (a communication point of h = 0.5 s), y a whole number there."""
    c = FunctionComponent("plant", [name], [], init=lambda t0, p: None,
                          outputs=lambda t, s, i: [gain * (603.0 - 10.0 * t) + offset],
                          step=lambda t, h, s, i: s)
    c.variables = {} if parameter is None else {parameter: SimpleNamespace(start=start)}
    return c


def _fly(cond, plant, params=None):
    m = Master([plant], [])
    r = m.run(Settings(comm_step=H, stop_time=30.0, stop_when=(
        cond.component, cond.variable, cond.op, cond.master_threshold())), params or {})
    assert r.ended_by == "stop-condition"
    return r


@pytest.mark.parametrize("op,t_end", [("<=", 10.0), ("<", 10.5)])
@pytest.mark.parametrize("gain,offset", [(2.0, -4.0), (-2.0, 4.0)])
def test_a_fixed_threshold_through_a_gain_and_an_offset(op, t_end, gain, offset):
    """velocity op 503 with velocity = { name = "v_fmu", gain, offset }: the threshold is
    gain 503 + offset (1002, or -1002 with the operator mirrored for gain < 0); the flight
    ends where V reaches 503 exactly (t = 10 s) for <=, one step later for <."""
    pres = SimpleNamespace(variables={"velocity": Mapped("v_fmu", gain, offset)})
    cond, warning = _stop_condition(None, parse_stop_when(f"velocity {op} 503"), pres, None)
    assert warning is None
    assert cond.threshold == gain * 503.0 + offset
    assert cond.op == (op if gain > 0 else {"<=": ">=", "<": ">"}[op])
    r = _fly(cond, _plant("v_fmu", gain, offset))
    assert r.time[-1] == t_end


@pytest.mark.parametrize("op,t_end", [("<=", 10.0), ("<", 10.5)])
@pytest.mark.parametrize("set_as", ["contract", "fmu"])
def test_a_parameter_threshold_through_gains_and_offsets_on_both(op, t_end, set_as):
    """velocity op trigger_velocity, velocity = { gain 2, offset -4 } and trigger_velocity =
    { name = "vt", gain 0.5, offset 3 }: the master's threshold is a vt + b with a = 2 / 0.5
    and b = -4 - 2 * 3 / 0.5, i.e. 2 V_trig - 4 in the velocity's FMU units, whether the
    trigger is set in contract units (503) or the FMU's (vt = 254.5)."""
    pres = SimpleNamespace(variables={"velocity": Mapped("v_fmu", 2.0, -4.0),
                                      "trigger_velocity": Mapped("vt", 0.5, 3.0)})
    given = ({"trigger_velocity": 503.0} if set_as == "contract" else {"vt": 254.5})
    cond, _ = _stop_condition(None, parse_stop_when(f"velocity {op} trigger_velocity"), pres,
                              {"plant": given})
    assert cond.master_threshold() == ("vt", 4.0, -16.0)
    assert cond.threshold == 1002.0
    r = _fly(cond, _plant("v_fmu", 2.0, -4.0, "vt", 254.5), {"plant": {"vt": 254.5}})
    assert r.metadata["stop_threshold"] == 1002.0
    assert r.time[-1] == t_end
