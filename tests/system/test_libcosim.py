"""A second master: libcosim runs the exported SSP; our Jacobi scheme must give its
trajectories.

t0: libcosim propagates values in initialization mode and reads every output again after
fmi2ExitInitializationMode before the first step, so the command held over [t0, t0 + h] is
computed from the plant's outputs at t0: the same as our master's Gauss-Seidel exchange at
t0. From the first step on, libcosim is Jacobi (all step, then values transfer): our jacobi
scheme. So the two are compared from t0 on, with no offset. The residual differences
(~1e-8 m) come from libcosim's time in integer nanoseconds (t_k = k * 100000000 ns / 1e9
differs from t0 + k h in the last bit), which moves the guidance's reference lookup.
"""

from __future__ import annotations

import numpy as np
import pytest

from entry_cosim.system.libcosim import run_libcosim
from entry_cosim.system.mapping import load_mapping
from entry_cosim.system.ssp import read_ssp, write_ssp
from entry_cosim.system.description import run_system
from entry_cosim.entry.system import entry_loop_system
from tests.system.test_ssp import C_MAPPING, DISPERSED

pytestmark = pytest.mark.fmu

PARAMS = {"plant": DISPERSED, "controller": {"drag_rate_source": "observer"}}
# Tolerances of the cross-check (measured: 3e-8 m downrange, 5e-9 m altitude, 3e-10 rad).
ATOL = {"downrange": 1e-6, "altitude": 1e-6, "velocity": 1e-7, "bank_angle": 1e-8}


def _compare(ssp, names, comm_step=0.1):
    sysd = read_ssp(ssp)
    try:
        ours = run_system(sysd, comm_step=comm_step, scheme="jacobi")
        gs = run_system(sysd, comm_step=comm_step, scheme="gauss-seidel")
    finally:
        sysd.cleanup()
    lc = run_libcosim(ssp, comm_step, ours.steps, [names[k] for k in names])
    assert len(lc.time) == len(ours.time)
    assert np.allclose(lc.time, ours.time, rtol=0, atol=1e-9)
    return ours, gs, lc


def _check(ours, gs, lc, names):
    for key, atol in ATOL.items():
        col = names[key]
        diff = np.max(np.abs(lc[col] - ours[col]))
        assert diff < atol, (key, diff)
    # the check has teeth: Gauss-Seidel's zero-delay loop ends far from libcosim's
    assert abs(gs.final(names["downrange"]) - lc[names["downrange"]][-1]) > 100.0


def test_libcosim_runs_our_ssp_like_our_jacobi(tmp_path, plant_fmu, controller_fmu):
    ssp = write_ssp(entry_loop_system(plant_fmu, controller_fmu, parameters=PARAMS),
                    tmp_path / "loop.ssp")
    names = {"downrange": "plant.downrange", "altitude": "plant.altitude",
             "velocity": "plant.velocity", "bank_angle": "controller.bank_angle",
             "end": "plant.termination"}
    ours, gs, lc = _compare(ssp, names)
    assert ours.final("plant.termination") == lc["plant.termination"][-1] == 1
    _check(ours, gs, lc, names)


def test_c_plant_with_mapping_same_in_both_masters(tmp_path, plant_fmu, controller_fmu,
                                                   native_plant_fmu):
    """The SSP with the C plant and its mapping (bank in degrees through a
    LinearTransformation) gives the same flight in libcosim and in our master, and the
    Python plant's flight within 1 um."""
    ssp = write_ssp(entry_loop_system(native_plant_fmu, controller_fmu, load_mapping(C_MAPPING),
                                      parameters=PARAMS), tmp_path / "c.ssp")
    names = {"downrange": "plant.downrange", "altitude": "plant.altitude",
             "velocity": "plant.speed", "bank_angle": "controller.bank_angle",
             "end": "plant.flight_end"}
    ours, gs, lc = _compare(ssp, names)
    assert lc["plant.flight_end"][-1] == 1
    _check(ours, gs, lc, names)
    py_sys = read_ssp(write_ssp(entry_loop_system(plant_fmu, controller_fmu, parameters=PARAMS),
                                tmp_path / "py.ssp"))
    try:
        py = run_system(py_sys, comm_step=0.1, scheme="jacobi")
    finally:
        py_sys.cleanup()
    # measured 3e-8 m (libcosim's nanosecond clock, see above); C vs Python plant: the same
    # arithmetic (tests/fmu_src/test_c_plant.py)
    assert abs(lc["plant.downrange"][-1] - py.final("plant.downrange")) < 1e-6
