"""Tests of the guidance's pure numerics (controller/): drag dynamics, guidance law,
high-gain observer discretization and the reference profile.

References are independent of the code under test: finite differences of the plant's drag
along tightly integrated trajectories, scipy.linalg.expm, solve_ivp, RK4 written out here,
and the paper's design targets (Table 1). Every random draw is seeded.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from entry_cosim.controller import (
    DATA_FILE,
    GuidanceGains,
    GuidanceModel,
    HighGainObserver,
    ReferenceProfile,
    discretize,
    drag_dynamics,
    drag_rate_model,
    guidance_law,
    observer_matrices,
)
from entry_cosim.controller.reference import quintic_coefficients
from entry_cosim.plant import DEG, Coefficients, EntryFlight, PlantParameters, aerodynamics, derivatives, drag_rate

from ..oracles import paper_reference as pr

GAINS = GuidanceGains()  # the project's defaults: the paper's nominal gains (checked below)


def test_default_gains_are_the_papers():
    """Section 4: eps0 = 5, a = 1.982, b = 3, l1 = 2 l2 = 2, eps = 0.481."""
    assert {k: getattr(GAINS, k) for k in pr.PAPER_GAINS} == pr.PAPER_GAINS
    assert GuidanceModel() == GuidanceModel(scale_height=pr.HS, mu=pr.MU)


# --------------------------------------------------------------------------------------
# 1. Drag dynamics D'' = f + g0 u against the plant
# --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def nominal_states():
    """Plant states along a nominal flight flown with a 50 deg bank, at t = 60, 100, 140 s."""
    p = PlantParameters()
    flight = EntryFlight(p)
    states = []
    for t in (60.0, 100.0, 140.0):
        flight.advance(t, 50.0 * DEG)
        assert not flight.ended
        states.append(np.array(flight.x))
    return states


def drag_second_difference(x0, sigma, h, c):
    """(D(t+h) - 2 D(t) + D(t-h)) / h^2 with D from DOP853 (rtol 1e-13, atol 1e-12)
    trajectories of the plant ODE from x0 with sigma held."""
    d = []
    for span in (-h, h):
        sol = solve_ivp(lambda t, x: derivatives(t, x, sigma, c), (0.0, span), x0,
                        method="DOP853", rtol=1e-13, atol=1e-12)
        assert sol.success
        d.append(aerodynamics(sol.y[0, -1], sol.y[3, -1], c)[1])
    d_mid = aerodynamics(x0[0], x0[3], c)[1]
    return (d[0] - 2.0 * d_mid + d[1]) / (h * h)


def drag_ddot_fd(x0, sigma, c, h=0.2):
    """Richardson extrapolation of the second difference over h and h/2: O(h^4)."""
    coarse = drag_second_difference(x0, sigma, h, c)
    fine = drag_second_difference(x0, sigma, h / 2.0, c)
    return (4.0 * fine - coarse) / 3.0


SIGMAS = (0.0, 30.0 * DEG, 90.0 * DEG, 150.0 * DEG)


def test_drag_dynamics_matches_plant_second_derivative(nominal_states):
    p = PlantParameters()
    c = Coefficients(p)
    model = GuidanceModel(scale_height=p.scale_height, mu=p.mu)
    for x in nominal_states:
        r, _phi, _theta, v, gamma, _chi = x
        _rho, drag, lift, _g = aerodynamics(r, v, c)
        f, g0 = drag_dynamics(drag, lift, v, gamma, r, model)
        fd = {}
        for sigma in SIGMAS:
            fd[sigma] = drag_ddot_fd(x, sigma, c)
            model_value = f + g0 * math.cos(sigma)
            rel = abs(model_value - fd[sigma]) / abs(fd[sigma])
            # Richardson-extrapolated truncation and integration error are ~1e-8 relative.
            assert rel < 1e-6, f"t-state r={r:.1f} sigma={sigma / DEG:.0f} deg: rel err {rel:.3e}"
        # The u-part alone (difference of two bank angles isolates g0).
        g0_fd = (fd[SIGMAS[0]] - fd[SIGMAS[-1]]) / (math.cos(SIGMAS[0]) - math.cos(SIGMAS[-1]))
        assert g0 == pytest.approx(g0_fd, rel=1e-5), (g0, g0_fd)


def test_drag_dynamics_matches_paper_closed_form(nominal_states):
    """The paper's printed f (after Eq. 10) with C = C' = 0, except for the sign of its
    v^2 cos^2(gamma) / (r h_s) term: d/dt(-v sin(gamma)/h_s) contains
    -v cos(gamma) gamma'/h_s with gamma' ∋ +(v/r) cos(gamma), i.e. -v^2 cos^2/(r h_s); the
    printed '+' is a typo (the finite-difference test above confirms the '-')."""
    p = PlantParameters()
    c = Coefficients(p)
    model = GuidanceModel(scale_height=p.scale_height, mu=p.mu)
    hs = p.scale_height
    for x in nominal_states:
        r, _phi, _theta, v, gam, _chi = x
        _rho, d, lift, g = aerodynamics(r, v, c)
        s, co = math.sin(gam), math.cos(gam)
        f_paper = ((-v * s / hs - 4 * d / v - 2 * g * s / v)
                   * (-v * s / hs * d - 2 * d * d / v - 2 * g * s / v * d)
                   + d * ((d * s + g) / hs + (4 * g * s * s - 2 * g * co * co) / r
                          - (2 * d * d + 4 * d * g * s + 2 * g * g * s * s
                             - 2 * g * g * co * co) / v**2
                          - v * v * co * co / (r * hs)))
        g0_paper = -(v / hs + 2 * g / v) * lift * d * co / v
        f, g0 = drag_dynamics(d, lift, v, gam, r, model)
        # algebraically identical expressions: rtol 1e-12
        assert f == pytest.approx(f_paper, rel=1e-12)
        assert g0 == pytest.approx(g0_paper, rel=1e-12)


def test_drag_rate_model_equals_plant_drag_rate():
    p = PlantParameters()
    c = Coefficients(p)
    model = GuidanceModel(scale_height=p.scale_height, mu=p.mu)
    rng = np.random.default_rng(2718)
    for _ in range(20):
        x = (p.planet_radius + rng.uniform(5e3, 130e3), 0.1, -0.2,
             rng.uniform(400.0, 7000.0), rng.uniform(-0.6, 0.6), 1.0)
        _rho, drag, _lift, _g = aerodynamics(x[0], x[3], c)
        # same expression, different grouping: rtol 1e-12
        assert drag_rate_model(drag, x[3], x[4], x[0], model) == pytest.approx(
            drag_rate(x, c), rel=1e-12)


def test_guidance_model_defaults_equal_plant_planet():
    p, m = PlantParameters(), GuidanceModel()
    assert (m.scale_height, m.mu) == (p.scale_height, p.mu)


# --------------------------------------------------------------------------------------
# 2. Guidance law
# --------------------------------------------------------------------------------------

def test_guidance_law_closed_loop_substitution():
    rng = np.random.default_rng(11)
    e0, a, b = GAINS.eps0, GAINS.a, GAINS.b
    n_unsat = 0
    for _ in range(200):
        f = rng.normal(0.0, 0.3)
        g0 = -abs(rng.normal(0.0, 0.3))
        ddref, x1, x2 = rng.normal(0.0, 0.1), rng.normal(0.0, 1.0), rng.normal(0.0, 0.5)
        cmd = guidance_law(f, g0, ddref, x1, x2, GAINS)
        target = ddref - a / e0**2 * x1 - b / e0 * x2
        if abs(cmd.u_raw) <= 1.0:
            n_unsat += 1
            assert not cmd.saturated
            assert cmd.u == cmd.u_raw
            # one division and one multiplication: rtol 1e-12 (atol for target ~ 0)
            assert f + g0 * cmd.u == pytest.approx(target, rel=1e-12, abs=1e-14)
            assert cmd.bank_angle == pytest.approx(math.acos(cmd.u), rel=1e-15, abs=0.0)
        else:
            assert cmd.saturated
            assert cmd.u == math.copysign(1.0, cmd.u_raw)
            assert cmd.bank_angle == (0.0 if cmd.u > 0 else math.pi)
            # the raw command still satisfies the unsaturated law
            assert f + g0 * cmd.u_raw == pytest.approx(target, rel=1e-12, abs=1e-14)
    assert 20 < n_unsat < 180  # both branches exercised


def test_guidance_law_saturation_limits():
    # nu = -f + ... = 10 with g0 = -1 -> u_raw = -10 -> u = -1, sigma = pi
    cmd = guidance_law(-10.0, -1.0, 0.0, 0.0, 0.0, GAINS)
    assert (cmd.u_raw, cmd.u, cmd.saturated) == (-10.0, -1.0, True)
    assert cmd.bank_angle == pytest.approx(math.pi, rel=1e-15)
    cmd = guidance_law(10.0, -1.0, 0.0, 0.0, 0.0, GAINS)
    assert (cmd.u_raw, cmd.u, cmd.saturated) == (10.0, 1.0, True)
    assert cmd.bank_angle == 0.0
    cmd = guidance_law(0.5, -1.0, 0.0, 0.0, 0.0, GAINS)
    assert (cmd.u, cmd.saturated) == (0.5, False)
    assert cmd.bank_angle == pytest.approx(60.0 * DEG, rel=1e-14)


def test_guidance_law_without_authority_saturates():
    for f in (-0.3, 0.3):
        cmd = guidance_law(f, 0.0, 0.0, 0.0, 0.0, GAINS)
        assert cmd.saturated
        assert abs(cmd.u) == 1.0
        assert math.isfinite(cmd.bank_angle)
        assert cmd.bank_angle == pytest.approx(math.acos(cmd.u), abs=1e-15)
    # nu = -f > 0 with g0 -> 0-: u -> -inf, i.e. full lift down
    assert guidance_law(-0.3, 0.0, 0.0, 0.0, 0.0, GAINS).u == -1.0


# --------------------------------------------------------------------------------------
# 3. High-gain observer discretization
# --------------------------------------------------------------------------------------

M, N = observer_matrices(GAINS.a, GAINS.b, GAINS.eps0, GAINS.l1, GAINS.l2, GAINS.eps)


def observer_rhs(xh, x1):
    """The paper's Eq. (16), written out."""
    g = GAINS
    return np.array([
        xh[1] + g.l1 / g.eps * (x1 - xh[0]),
        -g.a / g.eps0**2 * x1 - g.b / g.eps0 * xh[1] + g.l2 / g.eps**2 * (x1 - xh[0]),
    ])


def test_observer_matrices_match_paper_equation():
    rng = np.random.default_rng(4)
    for _ in range(5):
        xh, x1 = rng.normal(size=2), rng.normal()
        np.testing.assert_allclose(M @ xh + N * x1, observer_rhs(xh, x1), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("period", [0.01, 0.1, 1.0])
def test_exact_discretization(period):
    phi, gam = discretize(M, N, period, "exact")
    np.testing.assert_allclose(phi, expm(M * period), rtol=1e-12, atol=1e-14)
    rng = np.random.default_rng(int(period * 1000))
    for xh0, x1 in [(np.zeros(2), 1.0)] + [(rng.normal(size=2), rng.normal()) for _ in range(3)]:
        sol = solve_ivp(lambda t, y: observer_rhs(y, x1), (0.0, period), xh0,
                        method="DOP853", rtol=1e-12, atol=1e-14)
        # solve_ivp at rtol 1e-12: agreement to ~1e-10 relative of the state scale
        scale = max(1.0, np.abs(sol.y[:, -1]).max())
        np.testing.assert_allclose(phi @ xh0 + gam * x1, sol.y[:, -1], rtol=1e-10,
                                   atol=1e-10 * scale)


@pytest.mark.parametrize("period", [0.01, 0.1, 1.0])
def test_euler_discretization(period):
    phi, gam = discretize(M, N, period, "euler")
    np.testing.assert_allclose(phi, np.eye(2) + M * period, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(gam, N * period, rtol=1e-15, atol=0.0)


@pytest.mark.parametrize("period", [0.01, 0.1, 1.0])
def test_rk4_discretization_is_one_rk4_step(period):
    phi, gam = discretize(M, N, period, "rk4")
    rng = np.random.default_rng(int(period * 1000) + 1)
    for _ in range(4):
        y, x1, h = rng.normal(size=2), rng.normal(), period
        k1 = observer_rhs(y, x1)
        k2 = observer_rhs(y + h / 2 * k1, x1)
        k3 = observer_rhs(y + h / 2 * k2, x1)
        k4 = observer_rhs(y + h * k3, x1)
        want = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        # different summation order of the same polynomial: rtol 1e-12 of the state scale
        np.testing.assert_allclose(phi @ y + gam * x1, want, rtol=1e-12,
                                   atol=1e-12 * np.abs(want).max())


@pytest.mark.parametrize("method, period", [("exact", 0.1), ("exact", 5.0), ("euler", 0.01),
                                            ("rk4", 0.1)])
def test_observer_converges_to_equilibrium_with_x1_held(method, period):
    x1 = 0.37
    equilibrium = np.linalg.solve(M, -N * x1)  # xh' = M xh + N x1 = 0
    # closed form of the same point: xh1 = x1 + eps0^2... derived by hand from Eq. (16):
    # xh2 = -(l1/eps)(x1 - xh1) and -(a/eps0^2) x1 - (b/eps0) xh2 + (l2/eps^2)(x1 - xh1) = 0
    g = GAINS
    e = x1 * (g.a / g.eps0**2) / (g.l2 / g.eps**2 + g.b / g.eps0 * g.l1 / g.eps)  # x1 - xh1
    np.testing.assert_allclose(equilibrium, [x1 - e, -g.l1 / g.eps * e], rtol=1e-12)
    obs = HighGainObserver(g.a, g.b, g.eps0, g.l1, g.l2, g.eps, method)
    assert (obs.x1_hat, obs.x2_hat) == (0.0, 0.0)
    for _ in range(int(round(200.0 / period))):
        obs.step(x1, period)
    assert math.isfinite(obs.x1_hat) and math.isfinite(obs.x2_hat)
    np.testing.assert_allclose([obs.x1_hat, obs.x2_hat], equilibrium, rtol=1e-9, atol=1e-12)


def test_observer_stability():
    g = GAINS
    eig = np.linalg.eigvals(M)
    assert np.all(eig.real < 0.0)
    # characteristic polynomial of M written out: s^2 - tr s + det
    tr = -(g.l1 / g.eps + g.b / g.eps0)
    det = g.l1 / g.eps * g.b / g.eps0 + g.l2 / g.eps**2
    np.testing.assert_allclose(np.sort_complex(eig), np.sort_complex(np.roots([1.0, -tr, det])),
                               rtol=1e-12)
    for period in (1.0, 10.0, 100.0):
        phi, _ = discretize(M, N, period, "exact")
        assert max(abs(np.linalg.eigvals(phi))) < 1.0


def test_observer_estimation_error_poles():
    """With the closed loop x2' = -(a/eps0^2) x1 - (b/eps0) xh2 (nominal, Delta = 0), the
    error x - xh has the poles of s^2 + (l1/eps) s + l2/eps^2 (GuidanceGains docstring) and
    the tracking error those of F: the 4x4 spectrum is their union."""
    g = GAINS
    a2, b1 = g.a / g.eps0**2, g.b / g.eps0
    full = np.zeros((4, 4))  # state (x1, x2, xh1, xh2)
    full[0, 1] = 1.0
    full[1, 0], full[1, 3] = -a2, -b1
    full[2:, 2:] = M
    full[2:, 0] = N
    want = np.concatenate([np.roots([1.0, b1, a2]),
                           np.roots([1.0, g.l1 / g.eps, g.l2 / g.eps**2])])
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(full)), np.sort_complex(want),
                               rtol=1e-8)


def test_unknown_discretization_is_rejected():
    g = GAINS
    with pytest.raises(ValueError, match="observer_discretization"):
        HighGainObserver(g.a, g.b, g.eps0, g.l1, g.l2, g.eps, method="trapezoid")
    with pytest.raises(ValueError, match="observer_discretization"):
        discretize(M, N, 0.1, "Exact")


# --------------------------------------------------------------------------------------
# 4. Reference profile
# --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def reference():
    return ReferenceProfile.load(DATA_FILE)


def test_quintic_coefficients_match_end_conditions():
    rng = np.random.default_rng(55)
    for _ in range(20):
        h = rng.uniform(0.01, 3.0)
        y0, d0, dd0, y1, d1, dd1 = rng.normal(size=6)
        c = np.array(quintic_coefficients(h, y0, d0, dd0, y1, d1, dd1))
        poly = np.polynomial.Polynomial(c)  # p(s), t = t0 + s h
        dp, ddp = poly.deriv(1), poly.deriv(2)
        got = [poly(0.0), dp(0.0) / h, ddp(0.0) / h**2, poly(1.0), dp(1.0) / h, ddp(1.0) / h**2]
        # rtol 1e-10 (atol 1e-10 times the data's scale / h^2 for the rounding of the sums)
        scale = max(1.0, abs(y0) + abs(y1)) / min(1.0, h) ** 2
        np.testing.assert_allclose(got, [y0, d0, dd0, y1, d1, dd1], rtol=1e-10,
                                   atol=1e-12 * scale)


def test_reference_reproduces_node_values(reference):
    table = reference.table
    scales = np.abs(table[:, 1:4]).max(axis=0)
    got = np.array([reference.drag(t) for t in table[:-1, 0]])
    # exact up to rounding of the polynomial sum at s = 0 or s = 1: 1e-12 of the column scale
    np.testing.assert_allclose(got, table[:-1, 1:4], rtol=0.0, atol=1e-12 * scales.max())
    for k in range(3):
        assert np.abs(got[:, k] - table[:-1, 1 + k]).max() <= 1e-12 * scales[k]
    assert reference.drag(reference.t_final)[0] == table[-1, 1]


def test_reference_derivatives_match_finite_differences(reference):
    rng = np.random.default_rng(77)
    h = 1e-4  # [s]; truncation ~ h^2 D'''/6, rounding ~ 1e-16 D / h
    for t in rng.uniform(reference.t0 + 0.1, reference.t_final - 0.1, 60):
        dm, dp = reference.drag(t - h), reference.drag(t + h)
        d = reference.drag(t)
        fd1 = (dp[0] - dm[0]) / (2 * h)
        fd2 = (dp[1] - dm[1]) / (2 * h)
        scale1 = np.abs(reference.table[:, 2]).max()
        scale2 = np.abs(reference.table[:, 3]).max()
        assert d[1] == pytest.approx(fd1, rel=1e-6, abs=1e-8 * scale1), t
        assert d[2] == pytest.approx(fd2, rel=1e-6, abs=1e-8 * scale2), t


def test_reference_table_columns_are_mutually_consistent(reference):
    """The tabulated D*' and D*'' agree with Richardson-extrapolated central differences of
    the tabulated D* (and D*'), on the table's own grid (independent of the interpolant)."""
    table, dt = reference.table, reference.dt
    d, dd, ddd = table[:, 1], table[:, 2], table[:, 3]

    def deriv(y):  # 4th-order central difference on interior nodes 2..n-2
        return (-y[4:] + 8 * y[3:-1] - 8 * y[1:-3] + y[:-4]) / (12 * dt)

    # dt = 0.1 s: truncation ~ dt^4 y^(5) / 30, well below 1e-5 of each column's scale
    np.testing.assert_allclose(deriv(d), dd[2:-2], rtol=0.0, atol=1e-5 * np.abs(dd).max())
    np.testing.assert_allclose(deriv(dd), ddd[2:-2], rtol=0.0, atol=1e-5 * np.abs(ddd).max())


def test_reference_beyond_final_time_holds_last_value(reference):
    last = reference.table[-1, 1]
    # at the last node itself the table's own derivatives apply (no jump at the trigger)
    np.testing.assert_allclose(reference.drag(reference.t_final), reference.table[-1, 1:4],
                               rtol=1e-9)
    for t in (reference.t_final + 1e-9, reference.t_final + 5.0, 1e6):
        assert reference.drag(t) == (last, 0.0, 0.0)
    assert reference.drag(reference.t0 - 1.0) == tuple(reference.table[0, 1:4])


def test_reference_table_meets_paper_design_targets(reference):
    meta = reference.meta
    # the design in docs/results.md: (sigma0, sigmaf) = (54.045, 47.720) deg, t_f = 229.30 s
    assert float(meta["sigma0_deg"]) == pytest.approx(54.045, abs=5e-4)
    assert float(meta["sigmaf_deg"]) == pytest.approx(47.720, abs=5e-4)
    assert reference.t_final == pytest.approx(229.30, abs=5e-3)
    assert float(meta["final_time_s"]) == pytest.approx(reference.t_final, abs=1e-8)
    end = reference.table[-1]
    altitude, velocity, downrange = end[4], end[5], end[7]
    # the design's stopping rule: both end errors below 1 mm (END_TOLERANCE), against
    # Table 1: h_f = 10 km, longitude 12.2 deg on the equator (723.32 km), V_f = 503 m/s
    assert altitude == pytest.approx(pr.TABLE_1["hf_m"], abs=1e-3)
    assert downrange == pytest.approx(pr.TARGET_DOWNRANGE_M, abs=1e-3)
    assert velocity == pytest.approx(pr.TABLE_1["vf_mps"], abs=1e-6)
    assert reference.table[0, 4] == pr.TABLE_1["h0_m"]
    assert reference.table[0, 5] == pr.TABLE_1["v0_mps"]
    assert reference.table[0, 6] == pytest.approx(math.radians(pr.TABLE_1["gamma0_deg"]),
                                                  rel=1e-15)


def test_reference_table_agrees_with_independent_flight(reference):
    """Fly the nominal plant with the metadata's linear bank law sigma(V) in DOP853 (rtol
    1e-12) and compare the tabulated drag and states at a few nodes."""
    veh = pr.Vehicle()  # the paper's equations, written again in tests/oracles/paper_reference.py
    s0, sf = float(reference.meta["sigma0_deg"]) * DEG, float(reference.meta["sigmaf_deg"]) * DEG
    v0, vf = veh.velocity, veh.trigger_velocity

    def rhs(t, x):
        sigma = s0 + (sf - s0) * (v0 - x[3]) / (v0 - vf)
        return pr.eom(x, sigma, veh)

    idx = np.linspace(0, len(reference.table) - 1, 12).astype(int)
    times = reference.table[idx, 0]
    sol = solve_ivp(rhs, (0.0, times[-1]), veh.x0, method="DOP853", rtol=1e-12, atol=1e-9,
                    t_eval=times)
    assert sol.success
    for j, i in enumerate(idx):
        r, v = sol.y[0, j], sol.y[3, j]
        row = reference.table[i]
        # metadata rounded to 1e-10 deg; state error of the integration ~1e-9 relative
        assert row[1] == pytest.approx(veh.lift_drag(r, v)[1], rel=1e-7)
        assert row[4] == pytest.approx(r - pr.R0, abs=1e-3)
        assert row[5] == pytest.approx(v, rel=1e-9)
        assert row[2] == pytest.approx(pr.true_drag_rate(sol.y[:, j], veh), rel=1e-6,
                                       abs=1e-9)


# --------------------------------------------------------------------------------------
# 5. The shipped table is not stale
# --------------------------------------------------------------------------------------

@pytest.mark.slow
def test_regenerated_reference_equals_shipped_table(tmp_path, reference):
    """The shipped table is what `entry-cosim reference` makes today, to the precision the
    design's stopping rule defines: both end errors below END_TOLERANCE (1 mm). Two designs
    that both meet it can differ in (sigma0, sigmaf) by at most |J^-1| (2 tol, 2 tol), J the
    Jacobian of the end errors; the tables then differ by at most their sensitivity to sigma
    times that. Nothing here depends on the last bits of one machine's integrator."""
    from entry_cosim.controller.reference_design import (
        END_TOLERANCE, ReferenceTargets, end_errors, fly_linear_bank, make_reference, sample)

    p, targets = PlantParameters(), ReferenceTargets()
    fresh = make_reference(path=tmp_path / "ref.csv")
    assert fresh.table.shape == reference.table.shape
    shipped = np.array([float(reference.meta["sigma0_deg"]), float(reference.meta["sigmaf_deg"])])
    regenerated = np.array([float(fresh.meta["sigma0_deg"]), float(fresh.meta["sigmaf_deg"])])
    for sigma in (shipped, regenerated):
        assert np.max(np.abs(end_errors(*(sigma * DEG), p, targets))) < END_TOLERANCE

    step = 1e-6  # [rad]
    base = np.array(end_errors(*(shipped * DEG), p, targets))
    jac = np.column_stack([(np.array(end_errors(*(shipped * DEG + step * e), p, targets)) - base)
                           / step for e in np.eye(2)])
    bound = np.abs(np.linalg.inv(jac)) @ np.full(2, 2.0 * END_TOLERANCE)  # [rad]
    assert np.all(np.abs(regenerated - shipped) * DEG <= bound)

    def table(sigma):
        return sample(*sigma, fly_linear_bank(*sigma, p), p)

    t0 = table(shipped * DEG)
    sens = [np.abs(table(shipped * DEG + step * e) - t0) / step for e in np.eye(2)]
    tol = sens[0] * bound[0] + sens[1] * bound[1] + 1e-12 * np.abs(t0).max(axis=0)
    excess = np.abs(fresh.table - reference.table) - tol
    assert np.all(excess <= 0.0), f"worst row/column {np.unravel_index(excess.argmax(), excess.shape)}"

    reread = ReferenceProfile.load(tmp_path / "ref.csv")
    np.testing.assert_array_equal(reread.table, fresh.table)


def test_reference_design_that_cannot_converge_names_targets_and_errors():
    """A target no linear bank profile reaches within the iteration limit: the error names
    the targets and the last end errors instead of a solver's internal message."""
    from entry_cosim.controller.reference_design import (ReferenceDesignError,
                                                         ReferenceTargets, design)

    with pytest.raises(ReferenceDesignError) as info:
        design(targets=ReferenceTargets(altitude=10.0e3, downrange=5000.0e3), max_iterations=3)
    text = str(info.value)
    assert "downrange 5000000.000 m" in text and "altitude 10000.000 m" in text
    assert "last end errors" in text and "3 Newton iterations" in text


# --------------------------------------------------------------------------------------
# 5. The guidance computer (controller/computer.py): one sample and one step
# --------------------------------------------------------------------------------------

def test_guidance_computer_samples_the_papers_law_and_steps_its_observer():
    """Walked open loop along the reference flight (drag 3 % off its reference), the
    computer's command and observer against Eq. 14-16 written again (tests/paper_reference:
    its own quintic reference, f and g0 as printed with the sign correction, the observer
    integrated by scipy's expm): u = (-f + D*'' - (a/eps0^2) x1 - (b/eps0) xh2) / g0, then
    xh <- Phi xh + Gamma x1 with the sample's x1 held. Measured, relative to each one's peak:
    u 5.4e-14, D* 3.6e-16, x1 1.2e-14 (D - D*: the two interpolants' last bits of D*), xh1
    4.7e-15, xh2 6.1e-14."""
    from entry_cosim.controller import GuidanceComputer, GuidanceInputs, GuidanceSettings
    from entry_cosim.controller.modes import EnergyReference
    from entry_cosim.fmu_src.contract import interface

    profile = ReferenceProfile.load(DATA_FILE)
    starts = {v.name: v.start for v in interface.GUIDANCE_VARIABLES
              if v.causality == "parameter"}
    computer = GuidanceComputer(GuidanceSettings.from_parameters(starts), profile,
                                EnergyReference(profile))
    ref = pr.QuinticReference()
    h = 0.1
    phi, gam = pr.observer_zoh(pr.PAPER_GAINS, h)
    a, b, e0 = (pr.PAPER_GAINS[k] for k in ("a", "b", "eps0"))
    xh = np.zeros(2)
    got, want = [], []
    for k in range(2000):
        t = k * h
        r = float(profile.state("altitude", t)) + 3397.0e3
        v = float(profile.state("velocity", t))
        gmm = float(profile.state("flight_path_angle", t))
        d_ref, dd_ref, ddd_ref = ref(t)
        drag = d_ref * (1.0 + 0.03 * math.sin(0.1 * t))
        out = computer.sample(t, GuidanceInputs(drag, 0.18 * drag, v, gmm, r, 0.0, 0.0))
        computer.step(h)
        x1 = drag - d_ref
        f, g0 = pr.paper_f_g0(drag, 0.18 * drag, v, gmm, r)
        u = (-f + ddd_ref - a / e0**2 * x1 - b / e0 * xh[1]) / g0
        got.append((out.bank_cos_unsaturated, out.drag_ref, out.drag_error,
                    out.drag_error_estimate, out.drag_rate_error_estimate))
        want.append((u, d_ref, x1, xh[0], xh[1]))
        assert out.bank_cos == min(1.0, max(-1.0, out.bank_cos_unsaturated))
        xh = phi @ xh + gam * x1
    got, want = np.array(got), np.array(want)
    rel = np.max(np.abs(got - want), axis=0) / np.max(np.abs(want), axis=0)
    assert (np.abs(want[:, 0]) < 1.0).any() and (np.abs(want[:, 0]) > 1.0).any()
    assert rel[0] <= 2e-13 and rel[1] <= 2e-15 and rel[2] <= 5e-14 and max(rel[3:]) <= 2e-13, rel
