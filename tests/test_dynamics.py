"""Tests of the CyberShip II own-ship model (colav.dynamics).

Oracles are closed-form solutions or quantities computed here independently from the published
coefficients (never the model's own analytic helpers).

Conventions: world x north, y east; psi clockwise from north; body y to starboard; r > 0 and
a[1] > 0 turn to starboard.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from colav.dynamics import VesselConfig, VesselModel, VesselState, euler_step, rk4_step
from colav.dynamics.cybership2 import _PARAMS

# Reduced-model (gym-auv) coefficients at model scale, written out independently of the source.
M = 23.8
X_UDOT = -2.0
X_U = -2.0
Y_VDOT = -10.0
N_RDOT = -1.0
I_Z = 1.760
X_G = 0.046
Y_V, Y_R, N_V, N_R = -7.0, -0.1, -0.1, -0.5
THRUST_MAX = 2.0
MOMENT_MAX = 0.15
LENGTH_SCALE = 10.0

U_INF = THRUST_MAX / (-X_U) * LENGTH_SCALE  # 10 m/s
T_SURGE = (M - X_UDOT) / (-X_U)  # 25.8 / 2 = 12.9 s

REST = VesselState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def simulate(model: VesselModel, state: VesselState, action, t_end: float, dt: float = 1.0):
    """Step ``model`` from ``state`` for ``t_end`` seconds in ``dt`` chunks; return all states."""
    out = [state]
    for _ in range(int(round(t_end / dt))):
        state = model.step(state, action, dt)
        out.append(state)
    return out


# --------------------------------------------------------------------------------------------
# Sanity of the independent constants
# --------------------------------------------------------------------------------------------
def test_independent_constants():
    assert U_INF == pytest.approx(10.0)
    assert T_SURGE == pytest.approx(12.9)
    cfg = VesselConfig()
    assert (cfg.thrust_max, cfg.moment_max, cfg.length_scale) == (THRUST_MAX, MOMENT_MAX,
                                                                   LENGTH_SCALE)
    c = _PARAMS["reduced"]
    assert (c.m, c.X_udot, c.X_u, c.Y_vdot, c.N_rdot, c.I_z, c.x_g) == (
        M, X_UDOT, X_U, Y_VDOT, N_RDOT, I_Z, X_G)
    assert (c.Y_v, c.Y_r, c.N_v, c.N_r) == (Y_V, Y_R, N_V, N_R)


# --------------------------------------------------------------------------------------------
# Rest and free motion
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("model_name", ["reduced", "full"])
def test_zero_input_from_rest_stays_exactly_at_rest(model_name):
    model = VesselModel(VesselConfig(model=model_name))
    states = simulate(model, REST, (0.0, 0.0), 200.0)
    for s in states:
        assert tuple(s) == (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    # Same with a non-trivial pose: velocities and position stay exactly zero / fixed; the heading
    # may move by an ulp per step from the [-pi, pi) wrap only.
    start = VesselState(123.0, -45.0, 2.5, 0.0, 0.0, 0.0)
    for s in simulate(model, start, np.zeros(2), 50.0):
        assert (s.x, s.y, s.u, s.v, s.r) == (123.0, -45.0, 0.0, 0.0, 0.0)
        assert s.psi == pytest.approx(2.5, abs=1e-12)


@pytest.mark.parametrize("psi", [0.0, math.pi / 2, -math.pi / 2, 3.0])
def test_zero_input_coasting_is_straight_along_heading(psi):
    """Kinematics check: pure surge, no input -> straight line along psi (x north, y east)."""
    model = VesselModel()
    s = model.step(VesselState(0.0, 0.0, psi, 5.0, 0.0, 0.0), (0.0, 0.0), 10.0)
    assert s.v == 0.0 and s.r == 0.0
    assert s.psi == pytest.approx(psi, abs=1e-12)
    dist = math.hypot(s.x, s.y)
    assert dist > 0
    assert math.atan2(s.y, s.x) == pytest.approx(psi, abs=1e-9)
    # Closed form for coasting: u = u0 exp(-t/T), distance = u0 T (1 - exp(-t/T)).
    assert s.u == pytest.approx(5.0 * math.exp(-10.0 / T_SURGE), rel=1e-4)
    assert dist == pytest.approx(5.0 * T_SURGE * (1 - math.exp(-10.0 / T_SURGE)), rel=1e-4)


# --------------------------------------------------------------------------------------------
# Surge step response (closed form)
# --------------------------------------------------------------------------------------------
def test_surge_step_response_matches_closed_form():
    model = VesselModel()  # default sim_dt = 1 s, RK4
    states = simulate(model, REST, (1.0, 0.0), 120.0)
    for t in (1, 3, 5, 10, 13, 20, 40, 80, 120):
        s = states[t]
        u_exact = U_INF * (1.0 - math.exp(-t / T_SURGE))
        x_exact = U_INF * (t - T_SURGE * (1.0 - math.exp(-t / T_SURGE)))
        assert s.u == pytest.approx(u_exact, rel=1e-4), t
        assert s.x == pytest.approx(x_exact, rel=1e-4), t
        # Straight ahead: no sway, yaw, lateral motion or heading change at all.
        assert (s.y, s.psi, s.v, s.r) == (0.0, 0.0, 0.0, 0.0)


def test_surge_step_response_one_long_step_equals_substeps():
    """step(dt=12.9) is split into ceil(12.9 / sim_dt) substeps; check it against the closed form
    at t = T exactly (u = u_inf (1 - 1/e)) and against stepping by hand."""
    model = VesselModel()
    s = model.step(REST, (1.0, 0.0), T_SURGE)
    assert s.u == pytest.approx(U_INF * (1.0 - math.exp(-1.0)), rel=1e-4)
    # 13 RK4 substeps of 12.9/13 s.
    cfg = dataclasses.replace(VesselConfig(), sim_dt=T_SURGE / 13)
    s_manual = REST
    for _ in range(13):
        s_manual = VesselModel(cfg).step(s_manual, (1.0, 0.0), T_SURGE / 13)
    assert tuple(s) == pytest.approx(tuple(s_manual), abs=1e-12)


def test_top_speed_at_full_thrust():
    model = VesselModel()
    s = simulate(model, REST, (1.0, 0.0), 300.0)[-1]
    assert s.u == pytest.approx(10.0, rel=0.05)
    assert s.speed == pytest.approx(10.0, rel=0.05)
    # And it is monotone (first-order response, no overshoot).
    us = [q.u for q in simulate(model, REST, (1.0, 0.0), 100.0)]
    assert all(b > a for a, b in zip(us, us[1:]))
    assert max(us) < 10.0


# --------------------------------------------------------------------------------------------
# Steady turn
# --------------------------------------------------------------------------------------------
def _fit_circle(p: np.ndarray) -> tuple[float, float, float]:
    """Algebraic (Kasa) least-squares circle fit: returns (xc, yc, R)."""
    a = np.c_[2.0 * p, np.ones(len(p))]
    b = (p ** 2).sum(axis=1)
    (xc, yc, c), *_ = np.linalg.lstsq(a, b, rcond=None)
    return float(xc), float(yc), float(math.sqrt(c + xc * xc + yc * yc))


def test_steady_turning_radius_full_thrust_full_moment():
    model = VesselModel()
    states = simulate(model, REST, (1.0, 1.0), 600.0)
    steady = states[300:]
    p = np.array([[s.x, s.y] for s in steady])
    xc, yc, radius = _fit_circle(p)
    assert radius == pytest.approx(90.0, rel=0.05)
    # The positions really lie on that circle (steady state reached).
    dist = np.hypot(p[:, 0] - xc, p[:, 1] - yc)
    assert np.ptp(dist) < 1e-3 * radius
    # Diameter traced: extent of the trajectory in north and in east.
    assert np.ptp(p[:, 0]) == pytest.approx(180.0, rel=0.05)
    assert np.ptp(p[:, 1]) == pytest.approx(180.0, rel=0.05)
    # U / r at steady state.
    last = steady[-1]
    assert last.speed / last.r == pytest.approx(90.0, rel=0.05)
    assert last.speed / last.r == pytest.approx(radius, rel=1e-4)
    # Starboard turn: centre of the circle is on the starboard side (body y > 0).
    c, s_ = math.cos(last.psi), math.sin(last.psi)
    dx, dy = xc - last.x, yc - last.y
    body_y = -s_ * dx + c * dy
    assert body_y == pytest.approx(radius, rel=0.15)


def test_steady_turn_matches_linear_steady_state_solution():
    """Independent oracle: with u at its steady value 1 m/s (model scale; surge is decoupled), the
    reduced sway/yaw equations at steady state are linear:
        0 = -(d22 v + d23 r) - m u r
        0 = N_max - (d32 v + d33 r) - m x_g u r
    Solve them here and compare with the simulated steady turn."""
    u = U_INF / LENGTH_SCALE
    a = np.array([[-Y_V, -Y_R + M * u], [-N_V, -N_R + M * X_G * u]])
    b = np.array([0.0, MOMENT_MAX])
    v_ss, r_ss = np.linalg.solve(a, b)
    v_ss *= LENGTH_SCALE
    radius = math.hypot(U_INF, v_ss) / r_ss
    assert radius == pytest.approx(90.26, abs=0.01)  # the thesis' "about 90 m"

    s = simulate(VesselModel(), REST, (1.0, 1.0), 600.0)[-1]
    assert s.u == pytest.approx(U_INF, rel=1e-6)
    assert s.v == pytest.approx(v_ss, rel=1e-6)
    assert s.r == pytest.approx(r_ss, rel=1e-6)
    assert s.speed / s.r == pytest.approx(radius, rel=1e-6)
    assert s.v < 0  # bow points into the turn; the hull drifts to port in a starboard turn


# --------------------------------------------------------------------------------------------
# Symmetry and sign conventions
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("model_name,sim_dt", [("reduced", 1.0), ("full", 0.25)])
@pytest.mark.parametrize("k", [0.05, 0.3, 0.7, 1.0])
def test_port_and_starboard_turns_are_mirror_images(model_name, sim_dt, k):
    model = VesselModel(VesselConfig(model=model_name, sim_dt=sim_dt))
    start = VesselState(10.0, 0.0, 0.0, 3.0, 0.0, 0.0)
    stbd = simulate(model, start, (1.0, k), 120.0)
    port = simulate(model, start, (1.0, -k), 120.0)
    moved = False
    for a, b in zip(stbd, port):
        assert a.x == pytest.approx(b.x, abs=1e-9)
        assert a.y == pytest.approx(-b.y, abs=1e-9)
        assert wrap(a.psi + b.psi) == pytest.approx(0.0, abs=1e-9)
        assert a.u == pytest.approx(b.u, abs=1e-9)
        assert a.v == pytest.approx(-b.v, abs=1e-9)
        assert a.r == pytest.approx(-b.r, abs=1e-9)
        moved = moved or abs(a.y) > 1.0
    assert moved  # the comparison is not vacuous


@pytest.mark.parametrize("model_name,sim_dt", [("reduced", 1.0), ("full", 0.25)])
@pytest.mark.parametrize("a1", [0.2, 1.0])
def test_positive_a1_turns_to_starboard(model_name, sim_dt, a1):
    model = VesselModel(VesselConfig(model=model_name, sim_dt=sim_dt))
    # North-bound at rest: starboard is east.
    states = simulate(model, REST, (1.0, a1), 10.0)
    for s in states[1:]:
        assert s.r > 0
        assert s.psi > 0
    assert states[-1].y > 0
    # East-bound and moving: starboard is south. Turn until the heading has changed by 90 deg;
    # the ship must then be south (and east) of its start. (Early in the turn the full model
    # skids outward, to port/north, by a few cm -- so the check is made after a quarter turn.)
    s = VesselState(0.0, 0.0, math.pi / 2, 5.0, 0.0, 0.0)
    turned = 0.0
    for _ in range(2000):
        nxt = model.step(s, (1.0, a1), 0.5)
        assert nxt.r > 0
        turned += wrap(nxt.psi - s.psi)
        s = nxt
        if turned >= math.pi / 2:
            break
    assert turned >= math.pi / 2
    assert s.x < 0 and s.y > 0
    # Negative a1: port.
    s = model.step(REST, (1.0, -a1), 10.0)
    assert s.r < 0 and s.psi < 0 and s.y < 0


def test_state_properties():
    s = VesselState(0.0, 0.0, math.pi / 2, 3.0, 4.0, 0.0)
    assert s.speed == pytest.approx(5.0)
    assert s.course == pytest.approx(math.pi / 2 + math.atan2(4.0, 3.0))
    # Heading east, surge east, sway to starboard = south.
    vn, ve = s.velocity
    assert vn == pytest.approx(-4.0)
    assert ve == pytest.approx(3.0)


def test_heading_is_wrapped():
    model = VesselModel()
    states = simulate(model, REST, (1.0, 1.0), 300.0)
    psis = [s.psi for s in states]
    assert all(-math.pi <= p < math.pi for p in psis)
    # The ship has turned more than a full circle (r ~ 0.12 rad/s for most of 300 s).
    total = sum(wrap(b - a) for a, b in zip(psis, psis[1:]))
    assert total > 4 * math.pi


# --------------------------------------------------------------------------------------------
# Integrators
# --------------------------------------------------------------------------------------------
def _integrate(step, f, y0, t_end, h):
    n = int(round(t_end / h))
    y = tuple(y0)
    for _ in range(n):
        y = step(f, y, t_end / n)
    return np.array(y)


def _observed_orders(errors):
    return [math.log2(e0 / e1) for e0, e1 in zip(errors, errors[1:])]


def test_rk4_and_euler_order_on_exponential_decay():
    f = lambda y: (-y[0],)  # noqa: E731
    exact = math.exp(-2.0)
    e_rk4 = [abs(_integrate(rk4_step, f, (1.0,), 2.0, h)[0] - exact) for h in (0.4, 0.2, 0.1)]
    e_eul = [abs(_integrate(euler_step, f, (1.0,), 2.0, h)[0] - exact)
             for h in (0.02, 0.01, 0.005)]
    for p in _observed_orders(e_rk4):
        assert 3.5 < p < 4.5
    for p in _observed_orders(e_eul):
        assert 0.9 < p < 1.1
    # One step against the exact Taylor polynomials.
    h = 0.1
    assert rk4_step(f, (1.0,), h)[0] == pytest.approx(1 - h + h**2 / 2 - h**3 / 6 + h**4 / 24,
                                                      abs=1e-15)
    assert euler_step(f, (1.0,), h)[0] == pytest.approx(1 - h, abs=1e-15)


def test_rk4_and_euler_order_on_harmonic_oscillator():
    f = lambda y: (y[1], -y[0])  # noqa: E731
    t_end = 5.0
    exact = np.array([math.cos(t_end), -math.sin(t_end)])
    e_rk4 = [np.linalg.norm(_integrate(rk4_step, f, (1.0, 0.0), t_end, h) - exact)
             for h in (0.2, 0.1, 0.05)]
    e_eul = [np.linalg.norm(_integrate(euler_step, f, (1.0, 0.0), t_end, h) - exact)
             for h in (0.01, 0.005, 0.0025)]
    for p in _observed_orders(e_rk4):
        assert 3.5 < p < 4.5
    for p in _observed_orders(e_eul):
        assert 0.9 < p < 1.1


def test_rk4_and_euler_order_on_vessel_derivative():
    model = VesselModel()
    thrust, moment = model.tau_from_action(1.0, 0.7)
    f = lambda s: model.derivative(s, thrust, moment)  # noqa: E731
    y0 = (0.0, 0.0, 0.3, 4.0, 0.5, 0.05)
    t_end = 20.0
    ref = _integrate(rk4_step, f, y0, t_end, 0.005)
    e_rk4 = [np.linalg.norm(_integrate(rk4_step, f, y0, t_end, h) - ref) for h in (2.0, 1.0, 0.5)]
    e_eul = [np.linalg.norm(_integrate(euler_step, f, y0, t_end, h) - ref)
             for h in (0.2, 0.1, 0.05)]
    for p in _observed_orders(e_rk4):
        assert 3.5 < p < 4.5
    for p in _observed_orders(e_eul):
        assert 0.9 < p < 1.1


def test_integrators_are_pure_and_return_tuples():
    f = lambda y: (y[1], -y[0])  # noqa: E731
    y0 = (1.0, 0.5)
    for step in (rk4_step, euler_step):
        out = step(f, y0, 0.1)
        assert isinstance(out, tuple) and len(out) == 2
        assert y0 == (1.0, 0.5)
        assert step(f, y0, 0.1) == out


def test_config_integrator_selects_euler():
    cfg = VesselConfig(integrator="euler")
    model = VesselModel(cfg)
    start = VesselState(0.0, 0.0, 0.2, 3.0, 0.1, 0.01)
    thrust, moment = model.tau_from_action(0.8, -0.4)
    manual = euler_step(lambda s: model.derivative(s, thrust, moment), tuple(start), 1.0)
    s = model.step(start, (0.8, -0.4), 1.0)
    assert tuple(s) == pytest.approx(manual, abs=1e-12)
    rk = VesselModel().step(start, (0.8, -0.4), 1.0)
    assert abs(rk.u - s.u) > 1e-6  # the integrator choice matters


# --------------------------------------------------------------------------------------------
# Actuators
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "a0,a1,thrust,moment",
    [
        (0.0, 0.0, 0.0, 0.0),
        (1.0, 1.0, 2.0, 0.15),
        (0.5, -0.4, 1.0, -0.06),
        (-1.0, 0.0, 0.0, 0.0),
        (-0.3, 0.2, 0.0, 0.03),
        (3.0, 5.0, 2.0, 0.15),
        (1.5, -7.0, 2.0, -0.15),
        (-1e9, -1.0, 0.0, -0.15),
    ],
)
def test_actuator_saturation(a0, a1, thrust, moment):
    th, mo = VesselModel().tau_from_action(a0, a1)
    assert th == pytest.approx(thrust, abs=1e-15)
    assert mo == pytest.approx(moment, abs=1e-15)
    assert 0.0 <= th <= THRUST_MAX
    assert -MOMENT_MAX <= mo <= MOMENT_MAX


def test_negative_thrust_command_gives_no_reverse():
    model = VesselModel()
    # From rest: nothing moves.
    for s in simulate(model, REST, (-1.0, 0.0), 30.0):
        assert tuple(s) == (0.0,) * 6
    # From 5 m/s: pure damping decay u = u0 exp(-t/T), never negative.
    states = simulate(model, VesselState(0.0, 0.0, 0.0, 5.0, 0.0, 0.0), (-1.0, 0.0), 100.0)
    for t in (5, 20, 60, 100):
        assert states[t].u == pytest.approx(5.0 * math.exp(-t / T_SURGE), rel=1e-4)
    assert all(s.u > 0 for s in states)


def test_saturated_actions_give_the_same_trajectory_as_the_limits():
    model = VesselModel()
    a = simulate(model, REST, (4.0, 9.0), 50.0)[-1]
    b = simulate(model, REST, (1.0, 1.0), 50.0)[-1]
    assert tuple(a) == tuple(b)
    a = simulate(model, REST, (1.0, -9.0), 50.0)[-1]
    b = simulate(model, REST, (1.0, -1.0), 50.0)[-1]
    assert tuple(a) == tuple(b)


# --------------------------------------------------------------------------------------------
# Purity, determinism, validation
# --------------------------------------------------------------------------------------------
def test_step_does_not_mutate_and_is_deterministic():
    model = VesselModel()
    state = VesselState(1.0, 2.0, 0.3, 4.0, -0.2, 0.01)
    state_copy = tuple(state)
    action = np.array([0.7, -0.3])
    action_copy = action.copy()
    s1 = model.step(state, action, 1.0)
    s2 = model.step(state, action, 1.0)
    s3 = VesselModel().step(state, [0.7, -0.3], 1.0)
    assert tuple(state) == state_copy
    np.testing.assert_array_equal(action, action_copy)
    assert isinstance(s1, VesselState)
    assert s1 == s2 == s3
    assert s1 != state


@pytest.mark.parametrize(
    "kwargs",
    [
        {"model": "bogus"},
        {"model": ""},
        {"integrator": "rk5"},
        {"sim_dt": 0.0},
        {"sim_dt": -1.0},
        {"sim_dt": float("nan")},
        {"sim_dt": float("inf")},
        {"thrust_max": 0.0},
        {"moment_max": -0.1},
        {"length_scale": 0.0},
    ],
)
def test_config_rejects_invalid_values(kwargs):
    with pytest.raises(ValueError):
        VesselConfig(**kwargs)


def test_config_accepts_valid_values():
    for name in ("reduced", "full"):
        assert VesselConfig(model=name, sim_dt=0.1).model == name


# --------------------------------------------------------------------------------------------
# Full (Skjetne et al. 2004) model
# --------------------------------------------------------------------------------------------
def test_full_model_runs_finite_and_is_slower_than_reduced():
    full = VesselModel(VesselConfig(model="full", sim_dt=0.25))
    reduced = VesselModel()
    s_full = simulate(full, REST, (1.0, 0.0), 300.0)
    s_red = simulate(reduced, REST, (1.0, 0.0), 300.0)
    assert all(np.all(np.isfinite(tuple(s))) for s in s_full)
    u_full, u_red = s_full[-1].u, s_red[-1].u
    # Observed: u_full = 5.7875 m/s (vs 10.0 m/s for the reduced model).
    assert 0.0 < u_full < u_red
    assert s_full[-1].u == pytest.approx(s_full[-2].u, abs=1e-9)  # steady
    # Independent oracle: real root of -X_u u + -X_|u|u u^2 + -X_uuu u^3 = thrust_max
    # (Skjetne et al. 2004 coefficients), times the length scale.
    roots = np.roots([5.86643, 1.32742, 0.72253, -THRUST_MAX])
    u_root = float(max(r.real for r in roots if abs(r.imag) < 1e-12)) * LENGTH_SCALE
    assert u_full == pytest.approx(u_root, rel=1e-6)
    assert u_full == pytest.approx(5.7875, abs=1e-3)


def test_full_model_turning_is_finite_and_steady():
    full = VesselModel(VesselConfig(model="full", sim_dt=0.25))
    states = simulate(full, REST, (1.0, 1.0), 400.0)
    assert all(np.all(np.isfinite(tuple(s))) for s in states)
    last, prev = states[-1], states[-2]
    assert last.r > 0 and last.u > 0
    assert (last.u, last.v, last.r) == pytest.approx((prev.u, prev.v, prev.r), abs=1e-8)
    # Observed: u = 2.68 m/s, v = -2.62 m/s, r = 0.185 rad/s, U/r = 20.3 m (much tighter than the
    # reduced model's 90 m: the full model has large quadratic sway damping).
    assert last.speed / last.r == pytest.approx(20.32, abs=0.05)
