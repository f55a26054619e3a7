"""Reward designs of thesis §3.4 (qualitative) and §3.5 (risk-based CRI).

Every expected value is written out from the thesis formulas with literals (Table 3.4.1 /
Table 3.5.1 constants), not taken from the implementation.
"""

from __future__ import annotations

import math
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import colav  # noqa: F401  (registers the envs)
from colav.config import ConfigError
from colav.dynamics.cybership2 import VesselState
from colav.guidance.path_following import navigate
from colav.policies import LOSPolicy
from colav.rewards import REWARDS, RewardConfig, Transition, make_reward
from colav.rewards import qualitative as ql
from colav.rewards import risk as rk
from colav.rewards.qualitative import QualitativeConfig, QualitativeReward
from colav.rewards.risk import RiskConfig, RiskReward
from colav.sensing.rangefinder import RayScan, cast_rays, ray_angles
from colav.world.obstacles import StaticCircles, TargetShips
from colav.world.path import Path
from colav.world.world import World

D = math.radians
N = 180
THETA = ray_angles(N)
L_PP = 12.55


# -- helpers ----------------------------------------------------------------------------------
def make_world(own: VesselState, ships=(), circles=()):
    """ships: (north, east, course [rad], speed [m/s]) tuples, 100 m x 16 m hulls."""
    ships = list(ships)
    ts = TargetShips([s[:2] for s in ships], [s[2] for s in ships], [s[3] for s in ships],
                     [100.0] * len(ships), [16.0] * len(ships)) if ships else TargetShips.empty()
    circ = StaticCircles(np.array([c[:2] for c in circles]).reshape(-1, 2),
                         np.array([c[2] for c in circles])) if circles else StaticCircles.empty()
    return World(path=Path([(-2000.0, 0.0), (8000.0, 0.0)]), own=own, hull_length=L_PP,
                 hull_beam=2.9, circles=circ, ships=ts)


def transition(world: World, collision: bool = False, n_rays: int = N) -> Transition:
    o = world.own
    if len(world.ships):
        a, b, vel, owner = world.ship_segments(within=1500.0)
    else:
        a = b = vel = owner = None
    c = world.circles
    scan = cast_rays(o.x, o.y, o.psi, n_rays, 1500.0, c.centers if len(c) else None,
                     c.radii if len(c) else None, a, b, vel, owner)
    nav = navigate(world.path, o.x, o.y, o.psi, None, 3000.0)
    return Transition(o, np.zeros(2), o, nav, scan, None, None, world, collision,
                      ray_angles(n_rays), 1500.0)


def scan_with(hits, n=N) -> RayScan:
    """hits: {ray index: (distance, target index or -1 for static, (v_north, v_east))}."""
    dist = np.full(n, 1500.0)
    vel = np.zeros((n, 2))
    moving = np.zeros(n, bool)
    static = np.zeros(n, bool)
    target = np.full(n, -1)
    for i, (d, tgt, v) in hits.items():
        dist[i] = d
        if tgt >= 0:
            moving[i] = True
            target[i] = tgt
            vel[i] = v
        else:
            static[i] = True
    return RayScan(dist, vel, moving, static, target)


def hand_transition(scan, psi=0.0, u=5.0, world=None):
    own = VesselState(0.0, 0.0, psi, u, 0.0, 0.0)
    world = world or make_world(own)
    nav = navigate(world.path, 0.0, 0.0, psi, None, 3000.0)
    return Transition(own, np.zeros(2), own, nav, scan, None, None, world, False, THETA, 1500.0)


# Field docstrings (unit + source) and frozenness of QualitativeConfig / RiskConfig are checked
# with every other config in tests/test_config.py.


def test_table_constants():
    q = QualitativeConfig()
    assert (q.alpha_x, q.gamma_theta_stat, q.gamma_theta_dyn, q.gamma_x_stat) == (75, 10, 1, 0.01)
    assert (q.gamma_v_stbd_pos, q.gamma_v_stbd_neg, q.gamma_v_port_pos, q.gamma_v_port_neg,
            q.gamma_v_stern_pos, q.gamma_v_stern_neg) == (0.004, 0.05, 0.007, 0.005, 0.007, 0.005)
    assert (q.gamma_x_stbd, q.gamma_x_port, q.gamma_x_stern) == (0.007, 0.009, 0.01)
    assert (q.alpha_lambda_pos, q.alpha_lambda_neg, q.gamma_lambda_pos, q.gamma_lambda_neg) == \
        (4, 2, 0.003, 0.005)
    r = RiskConfig()
    assert (r.beta_cri, r.beta_rl, r.beta_ru) == (10, 8, 18)
    assert (r.theta_pu, r.theta_pl, r.theta_nu, r.theta_nl) == (180, 45, 90, 22.5)
    assert (r.alpha_cpa, r.alpha_theta, r.alpha_r, r.alpha_v) == (0.3, 0.2, 0.3, 0.2)
    assert (r.d_l, r.d_u) == (320, 1500)
    c = RewardConfig()
    assert (c.gamma_e, c.r_exists, c.r_collision) == (0.005, -1, -10000)


def test_registered_and_options():
    assert REWARDS["qualitative"] is QualitativeReward and REWARDS["risk"] is RiskReward
    d = make_reward("risk", config=RewardConfig(), risk={"beta_cri": 5.0},
                    qualitative={"alpha_x": 50.0})
    assert d.risk.beta_cri == 5.0 and d.qualitative.alpha_x == 50.0
    for name, valid in (("qualitative", "qualitative"), ("risk", "risk")):
        with pytest.raises(ConfigError, match=f"valid keys: config, .*{valid}"):
            make_reward(name, config=RewardConfig(), bogus=1)
    with pytest.raises(ConfigError, match="valid keys"):
        make_reward("qualitative", qualitative={"alpha_xx": 1.0})
    with pytest.raises(ConfigError, match="Eq. 3.5.14"):
        RiskConfig(alpha_v=0.5)
    with pytest.raises(ConfigError):
        RiskConfig(lam_source="maybe")


# -- qualitative: single equations ------------------------------------------------------------
def test_static_raw_penalty_and_weight_eq_3_4_4():
    for x in (0.0, 200.0, 250.0, 500.0, 1500.0):
        assert ql.static_raw_penalty(x) == pytest.approx(75 * math.exp(-0.01 * x))
    assert ql.static_raw_penalty(200.0) == pytest.approx(75 * math.exp(-2.0))
    assert 75 * math.exp(-0.01 * 500) == pytest.approx(0.505, abs=1e-3)   # "< 500 m" (§3.4.1.2)
    for th in (0.0, 0.5, -0.5, math.pi):
        assert ql.static_weight(th) == pytest.approx(1 / (1 + 10 * abs(th)))
        assert ql.dynamic_weight(th) == pytest.approx(1 / (1 + math.exp(1 * abs(th))))
    assert ql.dynamic_weight(0.0) == 0.5


def test_sectors_eq_3_4_6():
    eps = 1e-9
    cases = [(0.0, ql.STARBOARD), (-eps, ql.PORT), (D(112.5) - eps, ql.STARBOARD),
             (D(112.5), ql.STERN), (-D(112.5), ql.PORT), (-D(112.5) - eps, ql.STERN),
             (math.pi - eps, ql.STERN), (-math.pi, ql.STERN), (D(90), ql.STARBOARD),
             (-D(90), ql.PORT)]
    for th, sec in cases:
        assert int(ql.bearing_sector(th)) == sec, th
    assert ql.zeta_x(D(30)) == 0.007 and ql.zeta_x(D(-30)) == 0.009 and ql.zeta_x(D(150)) == 0.01
    assert ql.zeta_x(D(-150)) == 0.01
    assert ql.zeta_v(D(30), 2.0) == 0.004 and ql.zeta_v(D(30), -2.0) == 0.05
    assert ql.zeta_v(D(30), 0.0) == 0.004                                   # v_y >= 0 branch
    assert ql.zeta_v(D(-30), 2.0) == 0.007 and ql.zeta_v(D(-30), -2.0) == 0.005
    assert ql.zeta_v(D(170), 2.0) == 0.007 and ql.zeta_v(D(-170), -2.0) == 0.005


def test_dynamic_raw_penalty_eq_3_4_7():
    # v_y enters as v_y / 10 (m/s in 10 m units per second)
    assert ql.dynamic_raw_penalty(300.0, D(45), 5.0) == \
        pytest.approx(75 * math.exp((0.004 * 0.5 - 0.007) * 300))
    assert ql.dynamic_raw_penalty(300.0, D(-45), 5.0) == \
        pytest.approx(75 * math.exp((0.007 * 0.5 - 0.009) * 300))
    assert ql.dynamic_raw_penalty(300.0, D(150), -3.0) == \
        pytest.approx(75 * math.exp((0.005 * -0.3 - 0.01) * 300))
    assert ql.dynamic_raw_penalty(250.0, D(10), -2.0) == \
        pytest.approx(75 * math.exp((0.05 * -0.2 - 0.007) * 250))
    assert ql.dynamic_raw_penalty(0.0, D(10), 12.0) == 75.0
    # Fig. 3.4.6: a 5 m/s approaching target lifts the curve (larger penalty at 400 m) ...
    assert ql.dynamic_raw_penalty(400.0, D(45), 5.0) > ql.dynamic_raw_penalty(400.0, D(45), 0.0)
    # ... and it still decays: 500 m penalty well below 1 % of alpha_x on every side at 5 m/s.
    for th in (D(45), D(-45), D(150)):
        assert ql.dynamic_raw_penalty(1500.0, th, 5.0) < 0.01 * 75


def test_dynamic_raw_penalty_decays_for_all_speeds_and_bearings():
    x = np.linspace(0.0, 1500.0, 301)
    for th in THETA:
        for vy in np.linspace(-12.0, 12.0, 49):
            p = ql.dynamic_raw_penalty(x, th, vy)
            assert np.all(np.diff(p) < 0), (math.degrees(th), vy)
    # The printed units (v_y in m/s) would make the penalty grow: 0.004*5 - 0.007 > 0.
    assert 75 * math.exp((0.004 * 5 - 0.007) * 500) == pytest.approx(4.99e4, rel=1e-3)


@settings(max_examples=200, deadline=None)
@given(x1=st.floats(0, 1500), x2=st.floats(0, 1500), th=st.floats(-math.pi, math.pi),
       vy=st.floats(-12, 12))
def test_penalties_monotone_in_distance(x1, x2, th, vy):
    lo, hi = min(x1, x2), max(x1, x2)
    assert ql.dynamic_raw_penalty(lo, th, vy) >= ql.dynamic_raw_penalty(hi, th, vy)
    assert ql.static_raw_penalty(lo) >= ql.static_raw_penalty(hi)
    assert ql.prioritisation(lo, vy) <= ql.prioritisation(hi, vy)


def test_prioritisation_eq_3_4_10_fig_3_4_7():
    assert ql.prioritisation(1000.0, 3.0) == pytest.approx(1 / (1 + math.exp(-0.003 * 1000 + 4)))
    assert ql.prioritisation(1000.0, -3.0) == pytest.approx(1 / (1 + math.exp(-0.005 * 1000 + 2)))
    assert ql.prioritisation(0.0, 0.0) == pytest.approx(1 / (1 + math.exp(4)))  # v_y = 0: "+"
    assert ql.prioritisation(400.0, -1.0) == pytest.approx(0.5)          # receding: 400 m
    x_half = 4 / 0.003
    assert x_half == pytest.approx(1333.3, abs=0.1)
    assert ql.prioritisation(x_half, 1.0) == pytest.approx(0.5)          # approaching: ~1333 m
    assert ql.prioritisation(1300.0, 1.0) < 0.5 < ql.prioritisation(1400.0, 1.0)


def test_static_penalty_eq_3_4_5_by_hand():
    hits = {89: (120.0, -1, (0, 0)), 90: (125.0, -1, (0, 0)), 10: (300.0, -1, (0, 0)),
            100: (200.0, 0, (1.0, 2.0))}                                # a ship ray: not static
    scan = scan_with(hits)
    num = 0.0
    for i in (89, 90, 10):
        num += 75 / (1 + 10 * abs(THETA[i])) * math.exp(-0.01 * hits[i][0])
    den = sum(1 / (1 + 10 * abs(t)) for t in THETA)                     # all N rays
    expected = -num / den
    assert ql.static_penalty(scan.distance, THETA, scan.static) == pytest.approx(expected)
    r_stat, _, _ = QualitativeReward().colav_terms(hand_transition(scan))
    assert r_stat == pytest.approx(expected)


def hand_dynamic(scan, psi):
    """Eq. 3.4.9 written out ray by ray (Table 3.4.1): (r_colav,dyn, [lambda_i])."""
    num, lams = 0.0, []
    for i in np.flatnonzero(scan.moving):
        x, th = scan.distance[i], THETA[i]
        vn, ve = scan.velocity[i]
        vy = -(vn * math.cos(psi + th) + ve * math.sin(psi + th))
        if 0 <= th < D(112.5):
            zx, zv = 0.007, (0.004 if vy >= 0 else 0.05)
        elif -D(112.5) <= th < 0:
            zx, zv = 0.009, (0.007 if vy >= 0 else 0.005)
        else:
            zx, zv = 0.01, (0.007 if vy >= 0 else 0.005)
        lam = 1 / (1 + math.exp(-(0.003 if vy >= 0 else 0.005) * x + (4 if vy >= 0 else 2)))
        lams.append(lam)
        num += 75 * (1 - lam) / (1 + math.exp(abs(th))) * math.exp((zv * vy / 10 - zx) * x)
    den = sum(1 / (1 + math.exp(abs(t))) for t in THETA)
    return -num / den, lams


def test_dynamic_penalty_eq_3_4_9_and_lambda_by_hand():
    psi = 0.3
    v = (3.0, -4.0)
    rays = {95: 400.0, 96: 390.0, 97: 395.0, 20: 900.0}                 # starboard bow + port
    hits = {i: (d, 0 if i < 50 else 1, v) for i, d in rays.items()}
    scan = scan_with(hits)
    expected, lams = hand_dynamic(scan, psi)
    vy_all = ql.ray_vy(psi, THETA, scan.velocity)
    assert ql.dynamic_penalty(scan.distance, THETA, vy_all, scan.moving) == \
        pytest.approx(expected)
    r_stat, r_dyn, lam = QualitativeReward().colav_terms(hand_transition(scan, psi=psi))
    assert r_stat == 0.0
    assert r_dyn == pytest.approx(expected)
    assert lam == pytest.approx(min(lams))


def test_risk_proximity_term_by_hand():
    """RiskConfig.proximity adds w_P times Eq. 3.4.9 to the CRI penalty of Eq. 3.5.3."""
    own = VesselState(0.0, 0.0, 0.2, 6.0, 0.0, 0.0)
    # One ship 350 m off the starboard bow crossing, one 800 m to port and receding.
    tr = transition(make_world(own, ships=[(300.0, 180.0, -1.6, 6.0), (200.0, -780.0, 3.0, 5.0)]))
    assert tr.scan.moving.any()
    prox, lams = hand_dynamic(tr.scan, own.psi)
    assert prox < -0.01                                  # the ships are close enough to count
    base = RiskReward(risk={"beta_cri": 2.0, "cpa_gate": True})
    with_p = RiskReward(risk={"beta_cri": 2.0, "cpa_gate": True, "proximity": 0.7})
    s0, d0, l0 = base.colav_terms(tr)
    s1, d1, l1 = with_p.colav_terms(tr)
    assert (s1, l1) == (s0, l0)
    assert l1 == pytest.approx(min(lams))
    assert d1 == pytest.approx(d0 + 0.7 * prox, rel=1e-9)
    # Same with the fixed lambda (target_rays is then computed by the proximity term itself).
    fixed = {"beta_cri": 2.0, "cpa_gate": True, "lam_source": "fixed"}
    d2 = RiskReward(risk={**fixed, "proximity": 0.7}).colav_terms(tr)[1]
    assert d2 == pytest.approx(RiskReward(risk=fixed).colav_terms(tr)[1] + 0.7 * prox, rel=1e-9)
    # No target ship detected: nothing added.
    empty = transition(make_world(own))
    assert with_p.colav_terms(empty) == base.colav_terms(empty)
    with pytest.raises(ConfigError, match="proximity"):
        RiskConfig(proximity=-1.0)


def test_lambda_without_target_is_config_lam():
    scan = scan_with({90: (100.0, -1, (0, 0))})
    for cfg in (RewardConfig(), RewardConfig(lam=0.3)):
        for design in (QualitativeReward(config=cfg), RiskReward(config=cfg)):
            r_stat, r_dyn, lam = design.colav_terms(hand_transition(scan))
            assert r_dyn == 0.0 and lam == cfg.lam and r_stat < 0


def test_angle_tables_cached_per_ray_count():
    d = QualitativeReward()
    own = VesselState(0.0, 0.0, 0.0, 5.0, 0.0, 0.0)
    w = make_world(own, ships=[(500.0, 50.0, math.pi, 5.0)])
    d.terms(transition(w))
    d.terms(transition(w))
    assert list(d._features._tables) == [180]
    d.terms(transition(w, n_rays=90))
    assert sorted(d._features._tables) == [90, 180]


# -- risk: single equations -------------------------------------------------------------------
def test_cpa_matches_eq_2_2_12_2_2_13():
    chi_os, u_os = D(30), 5.0
    v_os = np.array([u_os * math.cos(chi_os), u_os * math.sin(chi_os)])
    for theta_t, rng_, v_ts in ((D(40), 1000.0, (-4.0, -1.0)), (D(-70), 800.0, (0.5, 6.0)),
                                (D(170), 300.0, (6.0, 3.0))):
        beta = chi_os + theta_t
        p = np.array([rng_ * math.cos(beta), rng_ * math.sin(beta)])
        w = np.array(v_ts) - v_os
        chi_r, v_r = math.atan2(w[1], w[0]), math.hypot(*w)
        dcpa_th = rng_ * math.sin(chi_r - chi_os - theta_t - math.pi)        # Eq. 2.2.12
        tcpa_th = rng_ / v_r * math.cos(chi_r - chi_os - theta_t - math.pi)  # Eq. 2.2.13
        dcpa, tcpa, vr = rk.cpa(p, w)
        assert dcpa == pytest.approx(dcpa_th) and tcpa == pytest.approx(tcpa_th)
        assert vr == pytest.approx(v_r)
        # |DCPA| is the miss distance
        assert abs(dcpa) == pytest.approx(float(np.hypot(*(p + w * tcpa))))
    dcpa, tcpa, vr = rk.cpa(np.array([300.0, 400.0]), np.zeros(2))     # no relative motion
    assert (dcpa, tcpa, vr) == (500.0, 0.0, 0.0)


def test_u_dcpa_eq_3_5_4():
    for d, exp in ((0.0, 1.0), (200.0, 1.0), (320.0, 1.0), (-320.0, 1.0),
                   (1000.0, ((1500 - 1000) / (1500 - 320)) ** 2),
                   (-1000.0, ((1500 - 1000) / (1500 - 320)) ** 2),
                   (321.0, ((1500 - 321) / (1500 - 320)) ** 2), (1500.0, 0.0), (2000.0, 0.0)):
        assert rk.u_dcpa(d) == pytest.approx(exp), d


def test_tcpa_bounds_eq_3_5_5():
    t_l, t_u = rk.tcpa_bounds(0.0, 1.0)
    assert (t_l, t_u) == (320.0, 1500.0)
    t_l, t_u = rk.tcpa_bounds(200.0, 2.0)
    assert t_l == pytest.approx(math.sqrt(320 ** 2 - 200 ** 2) / 2)
    assert t_u == pytest.approx(math.sqrt(1500 ** 2 - 200 ** 2) / 2)
    assert rk.tcpa_bounds(320.0, 2.0)[0] == 0.0                       # boundary d_L
    t_l, t_u = rk.tcpa_bounds(-500.0, 4.0)                            # |DCPA| > d_L: corrected
    assert t_l == 0.0 and t_u == pytest.approx(math.sqrt(1500 ** 2 - 500 ** 2) / 4)
    assert (320 - 500) / 4 < 0                                         # printed form: negative
    assert rk.tcpa_bounds(1500.0, 1.0) == (0.0, 0.0)                  # boundary d_U


def test_u_tcpa_eq_3_5_7():
    f = lambda t, d=0.0, v=1.0: float(rk.u_tcpa(t, d, v))  # noqa: E731
    # DCPA = 0, v_R = 1: t_L = 320 s, t_U = 1500 s, t_NL = 320 s
    assert f(0.0) == 1.0 and f(100.0) == 1.0 and f(320.0) == 1.0
    assert f(1000.0) == pytest.approx(((1500 - 1000) / (1500 - 320)) ** 2)
    assert f(1500.0) == 0.0 and f(2000.0) == 0.0
    assert f(-100.0) == pytest.approx(((320 - 100) / 320) ** 2)
    assert f(-320.0) == 0.0 and f(-500.0) == 0.0
    # sign change: continuous at TCPA = 0, also when |DCPA| > d_L (t_L = 0)
    for d in (0.0, 200.0, 500.0, 1200.0):
        assert f(1e-9, d) == pytest.approx(1.0, abs=1e-6)
        assert f(-1e-9, d) == pytest.approx(1.0, abs=1e-6)
    t_u = math.sqrt(1500 ** 2 - 500 ** 2) / 2
    assert f(300.0, 500.0, 2.0) == pytest.approx(((t_u - 300) / (t_u - 0)) ** 2)
    assert f(-80.0, 500.0, 2.0) == pytest.approx(((160 - 80) / 160) ** 2)   # t_NL = 320/2
    assert f(0.0, 100.0, 0.0) == 1.0                                   # no relative motion


@settings(max_examples=200, deadline=None)
@given(t1=st.floats(-3000, 3000), t2=st.floats(-3000, 3000), d=st.floats(0, 1600),
       v=st.floats(0.1, 25))
def test_u_tcpa_monotone_each_side(t1, t2, d, v):
    lo, hi = min(t1, t2), max(t1, t2)
    a, b = float(rk.u_tcpa(lo, d, v)), float(rk.u_tcpa(hi, d, v))
    assert 0.0 <= a <= 1.0 and 0.0 <= b <= 1.0
    if lo >= 0:
        assert a >= b - 1e-12                       # decreasing for positive TCPA
    if hi <= 0:
        assert a <= b + 1e-12                       # increasing towards TCPA = 0 from below


def test_u_range_eq_3_5_10():
    r_l, r_u = 8 * 12.55, 18 * 12.55
    assert rk.range_bounds(L_PP) == pytest.approx((100.4, 225.9))
    for r, exp in ((0.0, 1.0), (50.0, 1.0), (r_l, 1.0), (150.0, ((r_u - 150) / (r_u - r_l)) ** 2),
                   (200.0, ((r_u - 200) / (r_u - r_l)) ** 2), (r_u, 0.0), (1000.0, 0.0)):
        assert rk.u_range(r, L_PP) == pytest.approx(exp), r
    # the printed numerator (R_U - R_L) would give 1 everywhere between the bounds
    assert rk.u_range(200.0, L_PP) < 0.1


def test_u_bearing_eq_3_5_11():
    for deg, exp in ((0, 1.0), (30, 1.0), (45, 1.0), (90, ((180 - 90) / (180 - 45)) ** 2),
                     (135, ((180 - 135) / 135) ** 2), (180, 0.0), (-22.5, 1.0), (-10, 1.0),
                     (-45, ((90 - 45) / (90 - 22.5)) ** 2), (-90, 0.0), (-135, 0.0),
                     (-179.999, 0.0)):
        assert rk.u_bearing(D(deg)) == pytest.approx(exp, abs=1e-12), deg
    assert ((90 - 135) / 67.5) ** 2 > 0.4           # printed order (square, then clip) at -135°


def test_u_velocity_eq_3_5_12():
    p = np.array([1000.0, 0.0])                     # TS due north of the own ship
    vx, vy = rk.los_velocity(p, np.array([-5.0, 0.0]))      # heading south: towards OS
    assert (vx, vy) == pytest.approx((0.0, 5.0)) and rk.u_velocity(vx, vy) == pytest.approx(1.0)
    vx, vy = rk.los_velocity(p, np.array([0.0, 5.0]))       # heading east: clockwise
    assert (vx, vy) == pytest.approx((5.0, 0.0)) and rk.u_velocity(vx, vy) == pytest.approx(0.0)
    vx, vy = rk.los_velocity(p, np.array([3.0, 4.0]))
    assert rk.u_velocity(vx, vy) == pytest.approx(-3 / math.sqrt(3 ** 2 + 4 ** 2))
    assert rk.u_velocity(0.0, 0.0) == 0.0


def test_cri_eq_3_5_13():
    assert rk.cri(1.0, 0.25, 1.0, 0.0, 0.5) == pytest.approx(0.3 * math.sqrt(0.25) + 0.2 + 0.1)
    assert rk.cri(1, 1, 1, 1, 1) == pytest.approx(1.0)
    assert rk.cri(0, 0, 0, 0, -1) == 0.0             # max(0, .)
    assert rk.cri(0, 0, 0.25, 0, -1) == 0.0          # 0.05 - 0.2 < 0
    assert rk.cri(0, 0, 1, 0, -0.5) == pytest.approx(0.2 - 0.1)


def test_ship_risk_head_on_by_hand():
    # OS at origin heading north at 5 m/s; TS 400 m ahead heading south at 5 m/s:
    # v_R = 10 m/s, TCPA = 40 s, t_L = 32 s, t_U = 150 s.
    comp = rk.ship_risk((0.0, 0.0), (5.0, 0.0), 0.0, [(400.0, 0.0)], [(-5.0, 0.0)], L_PP)
    assert comp.dcpa[0] == pytest.approx(0.0) and comp.tcpa[0] == pytest.approx(40.0)
    u_t = ((1500 / 10 - 40) / (1500 / 10 - 320 / 10)) ** 2
    assert comp.u_tcpa[0] == pytest.approx(u_t)
    assert (comp.u_dcpa[0], comp.u_bearing[0], comp.u_range[0], comp.u_velocity[0]) == \
        pytest.approx((1.0, 1.0, 0.0, 1.0))
    assert comp.cri[0] == pytest.approx(0.3 * math.sqrt(1.0 * u_t) + 0.2 * 1 + 0.3 * 0 + 0.2 * 1)
    # the same through the env objects: one detected ship, r_dyn = -10 CRI
    own = VesselState(0.0, 0.0, 0.0, 5.0, 0.0, 0.0)
    tr = transition(make_world(own, ships=[(400.0, 0.0, math.pi, 5.0)]))
    r_stat, r_dyn, lam = RiskReward().colav_terms(tr)
    assert r_stat == 0.0 and r_dyn == pytest.approx(-10 * comp.cri[0])
    # lambda: the qualitative prioritisation factor of the ship's rays (Eq. 3.4.10)
    x_min = tr.scan.distance[tr.scan.moving].min()
    assert lam == pytest.approx(1 / (1 + math.exp(-0.003 * x_min + 4)), rel=1e-6)
    fixed = RiskReward(risk={"lam_source": "fixed"}).colav_terms(tr)
    assert fixed[2] == 0.5 and fixed[1] == pytest.approx(r_dyn)


def test_ship_risk_passed_ship_tcpa_negative():
    # TS 200 m astern, receding (moving south at 5 m/s) while OS goes north at 5 m/s
    comp = rk.ship_risk((0.0, 0.0), (5.0, 0.0), 0.0, [(-200.0, 0.0)], [(-5.0, 0.0)], L_PP)
    assert comp.tcpa[0] == pytest.approx(-20.0) and comp.v_r[0] == pytest.approx(10.0)
    assert comp.u_tcpa[0] == pytest.approx(((32 - 20) / 32) ** 2)     # t_NL = 320/10
    assert comp.u_bearing[0] == 0.0 and comp.u_velocity[0] == pytest.approx(-1.0)
    u_r = ((225.9 - 200) / (225.9 - 100.4)) ** 2
    assert comp.cri[0] == pytest.approx(max(0.0, 0.3 * math.sqrt(((32 - 20) / 32) ** 2)
                                            + 0.3 * u_r - 0.2))


ship_st = st.tuples(st.floats(-1400, 1400), st.floats(-1400, 1400), st.floats(-math.pi, math.pi),
                    st.floats(0, 12))


@settings(max_examples=150, deadline=None)
@given(own=st.tuples(st.floats(-math.pi, math.pi), st.floats(0, 10), st.floats(-1, 1)),
       ships=st.lists(ship_st, min_size=1, max_size=5))
def test_cri_in_unit_interval_and_hot_path_matches(own, ships):
    psi, u, v = own
    ships = [s for s in ships if math.hypot(s[0], s[1]) > 80.0]
    if not ships:
        return
    state = VesselState(0.0, 0.0, psi, u, v, 0.0)
    w = make_world(state, ships=ships)
    comp = rk.ship_risk((0.0, 0.0), rk.own_velocity(psi, u, v), psi, w.ships.position,
                        w.ships.velocity, L_PP)
    assert np.all((comp.cri >= 0.0) & (comp.cri <= 1.0 + 1e-12))
    for name in ("u_dcpa", "u_tcpa", "u_bearing", "u_range"):
        arr = getattr(comp, name)
        assert np.all((arr >= 0.0) & (arr <= 1.0)), name
    assert np.all(np.abs(comp.u_velocity) <= 1.0 + 1e-12)
    tr = transition(w)
    detected = np.unique(tr.scan.target[tr.scan.moving])
    _, r_dyn, _ = RiskReward().colav_terms(tr)
    assert r_dyn == pytest.approx(-10.0 * float(np.sum(comp.cri[detected])), abs=1e-9)
    # The optional CPA gate scales each CRI by sqrt(u_DCPA u_TCPA), in both code paths.
    gated = rk.ship_risk((0.0, 0.0), rk.own_velocity(psi, u, v), psi, w.ships.position,
                         w.ships.velocity, L_PP, RiskConfig(cpa_gate=True))
    assert np.allclose(gated.cri, comp.cri * np.sqrt(comp.u_dcpa * comp.u_tcpa))
    _, r_gated, _ = RiskReward(risk={"cpa_gate": True}).colav_terms(tr)
    assert r_gated == pytest.approx(-10.0 * float(np.sum(gated.cri[detected])), abs=1e-9)
    # gate_range=False: the range term alpha_R u_R stays ungated, in both code paths.
    cfg = RiskConfig(cpa_gate=True, gate_range=False)
    part = rk.ship_risk((0.0, 0.0), rk.own_velocity(psi, u, v), psi, w.ships.position,
                        w.ships.velocity, L_PP, cfg)
    g = np.sqrt(comp.u_dcpa * comp.u_tcpa)
    raw = 0.3 * g + 0.2 * comp.u_bearing + 0.3 * comp.u_range + 0.2 * comp.u_velocity
    assert np.allclose(part.cri, np.maximum(0.0, raw * g + 0.3 * comp.u_range * (1 - g)))
    _, r_part, _ = RiskReward(risk={"cpa_gate": True, "gate_range": False}).colav_terms(tr)
    assert r_part == pytest.approx(-10.0 * float(np.sum(part.cri[detected])), abs=1e-9)


@settings(max_examples=150, deadline=None)
@given(a=st.floats(0, 3000), b=st.floats(0, 3000))
def test_memberships_monotone_in_distance(a, b):
    lo, hi = min(a, b), max(a, b)
    assert rk.u_dcpa(lo) >= rk.u_dcpa(hi)
    assert rk.u_dcpa(-lo) >= rk.u_dcpa(-hi)
    assert rk.u_range(lo, L_PP) >= rk.u_range(hi, L_PP)


@settings(max_examples=150, deadline=None)
@given(a=st.floats(0, math.pi), b=st.floats(0, math.pi))
def test_u_bearing_monotone_away_from_bow(a, b):
    lo, hi = min(a, b), max(a, b)
    assert rk.u_bearing(lo) >= rk.u_bearing(hi)      # starboard side
    assert rk.u_bearing(-lo) >= rk.u_bearing(-hi)    # port side
    assert rk.u_bearing(lo) >= rk.u_bearing(-lo)     # starboard never below port


# -- COLREG bias: mirrored scene ---------------------------------------------------------------
def mirrored_pair(bearing_deg=40.0, dist=600.0, closing=4.0):
    """OS heading north at 5 m/s; TS on a collision course at the given starboard bearing
    (closing speed ``closing`` m/s), and the same scene mirrored port <-> starboard."""
    b = D(bearing_deg)
    p = np.array([dist * math.cos(b), dist * math.sin(b)])
    v_ts = np.array([5.0, 0.0]) - closing * p / dist          # relative velocity towards OS
    course, speed = math.atan2(v_ts[1], v_ts[0]), float(np.hypot(*v_ts))
    own = VesselState(0.0, 0.0, 0.0, 5.0, 0.0, 0.0)
    stbd = make_world(own, ships=[(p[0], p[1], course, speed)])
    port = make_world(own, ships=[(p[0], -p[1], -course, speed)])
    return transition(stbd), transition(port)


@pytest.mark.parametrize("design", [QualitativeReward, RiskReward])
@pytest.mark.parametrize("bearing, closing", [(10.0, 8.0), (40.0, 6.0), (80.0, 4.0),
                                              (100.0, 4.0)])
def test_mirrored_scene_starboard_penalised_more(design, bearing, closing):
    """An approaching target ship (0 < v_y < 6.67 m/s on every ray) on a collision course."""
    tr_s, tr_p = mirrored_pair(bearing, closing=closing)
    vy = ql.ray_vy(0.0, THETA[tr_s.scan.moving], tr_s.scan.velocity[tr_s.scan.moving])
    assert np.all((vy > 0) & (vy < 20 / 3))
    assert tr_s.scan.moving.sum() == tr_p.scan.moving.sum() > 0
    assert np.array_equal(tr_s.scan.moving, tr_p.scan.moving[::-1])   # the scan is mirrored
    d = design()
    t_s, t_p = d.terms(tr_s), d.terms(tr_p)
    assert t_s.lam == pytest.approx(t_p.lam)
    if design is RiskReward and bearing <= 22.5:
        # u_theta = 1 on both sides within theta_NL = 22.5 deg of the bow (Fig. 3.5.5)
        assert t_s.dynamic == pytest.approx(t_p.dynamic)
        return
    assert t_s.dynamic < t_p.dynamic < 0.0
    assert t_s.total < t_p.total


def test_qualitative_side_crossover_speed():
    """Table 3.4.1 property (documented): starboard's smaller zeta_x outweighs port's larger
    zeta_v only while the approach speed v_y < 10 (0.009 - 0.007) / (0.007 - 0.004) = 6.67 m/s."""
    v_eq = 10 * (0.009 - 0.007) / (0.007 - 0.004)
    assert v_eq == pytest.approx(20 / 3)
    for vy in (0.0, 3.0, 6.0, 6.6):
        assert ql.dynamic_raw_penalty(500.0, D(40), vy) > ql.dynamic_raw_penalty(500.0, D(-40), vy)
    assert ql.dynamic_raw_penalty(500.0, D(40), v_eq) == \
        pytest.approx(ql.dynamic_raw_penalty(500.0, D(-40), v_eq))
    assert ql.dynamic_raw_penalty(500.0, D(40), 8.0) < ql.dynamic_raw_penalty(500.0, D(-40), 8.0)
    for vy in (-0.5, -3.0):                         # receding: starboard decays faster (0.05)
        assert ql.dynamic_raw_penalty(500.0, D(40), vy) < ql.dynamic_raw_penalty(500.0, D(-40), vy)


def test_static_term_is_symmetric():
    own = VesselState(0.0, 0.0, 0.0, 5.0, 0.0, 0.0)
    a = transition(make_world(own, circles=[(300.0, 120.0, 60.0)]))
    b = transition(make_world(own, circles=[(300.0, -120.0, 60.0)]))
    for d in (QualitativeReward(), RiskReward()):
        sa, sb = d.colav_terms(a)[0], d.colav_terms(b)[0]
        assert sa < 0 and sa == pytest.approx(sb)


# -- combination (Eq. 3.4.1 / 3.5.1) and statelessness --------------------------------------------
@pytest.mark.parametrize("design", [QualitativeReward, RiskReward])
def test_combination_and_collision(design):
    own = VesselState(0.0, 30.0, 0.1, 6.0, 0.0, 0.0)
    w = make_world(own, ships=[(700.0, 150.0, math.pi, 6.0)], circles=[(400.0, -60.0, 50.0)])
    d = design()
    tr = transition(w)
    t = d.terms(tr)
    assert t == d.terms(tr)                                   # stateless, deterministic
    assert t.static < 0 and t.dynamic < 0 and 0 < t.lam < 1
    assert t.total == pytest.approx(t.lam * t.path + (1 - t.lam) * (t.static + t.dynamic) - 1)
    tc = d.terms(transition(w, collision=True))
    assert tc.total == -10000 and tc.collision == -10000 and tc.existence == 0.0


# -- in the training env ----------------------------------------------------------------------
@pytest.mark.parametrize("reward", ["qualitative", "risk"])
def test_selectable_in_training_env(reward):
    env = gym.make("colav/MovingObstacles-v0", reward=reward)
    assert type(env.unwrapped.reward_fn).__name__ == \
        {"qualitative": "QualitativeReward", "risk": "RiskReward"}[reward]
    rng = np.random.default_rng(0)
    los = LOSPolicy()
    obs, info = env.reset(seed=3)
    keys = {"path", "static", "dynamic", "existence", "collision", "lam", "total", "colreg"}
    seen_dyn = 0
    for k in range(600):
        # 300 random steps, then 300 LOS steps (which reach the traffic near the path)
        a = rng.uniform(-1, 1, 2).astype(np.float32) if k < 300 else los.act(obs)
        obs, r, term, trunc, info = env.step(a)
        t = info["reward_terms"]
        assert set(t) == keys
        assert t["colreg"] == 0.0          # the optional colav term is off by default
        assert obs[-1] == np.float32(t["lam"])
        assert math.isfinite(r) and r == t["total"]
        if not info["collision"]:
            assert r == pytest.approx(t["lam"] * t["path"]
                                      + (1 - t["lam"]) * (t["static"] + t["dynamic"]) - 1)
        seen_dyn += t["dynamic"] < 0
        if term or trunc:
            obs, info = env.reset()
    assert seen_dyn > 0, "no target ship was ever detected"


@pytest.mark.parametrize("reward", ["qualitative", "risk"])
def test_env_reward_options(reward):
    opts = {"qualitative": {"alpha_x": 10.0}}
    if reward == "risk":
        opts["risk"] = {"beta_cri": 3.0}
    env = gym.make("colav/MovingObstacles-v0", reward=reward, reward_options=opts)
    assert env.unwrapped.reward_fn.qualitative.alpha_x == 10.0
    with pytest.raises(ConfigError, match="valid keys"):
        gym.make("colav/MovingObstacles-v0", reward=reward, reward_options={"nope": 1})


# -- figures ----------------------------------------------------------------------------------
def test_figure_module_imports_without_matplotlib():
    code = ("import sys, colav.plotting.reward_figures as f, colav.rewards; "
            "assert 'matplotlib' not in sys.modules; print(len(f.FIGURES))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "10"


def test_write_all_figures(tmp_path):
    pytest.importorskip("matplotlib")
    from colav.plotting.reward_figures import write_all

    paths = write_all(tmp_path / "figs")
    names = sorted(p.name for p in paths)
    assert names == sorted(f"fig_3_{n}.png" for n in
                           ("4_1b", "4_2", "4_3", "4_4", "4_6", "4_7", "5_1", "5_3", "5_4",
                            "5_5"))
    for p in paths:
        assert p.stat().st_size > 10_000 and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cpa_gate_by_hand():
    # Head-on, 1 km ahead, 10 m/s closing, passing 400 m to starboard (beyond d_L = 320 m):
    # DCPA = 400, u_DCPA = ((1500 - 400) / 1180)^2; TCPA = 100 s,
    # t_L = 0, t_U = sqrt(1500^2 - 400^2) / 10, u_TCPA = ((t_U - 100) / t_U)^2.
    comp = rk.ship_risk((0.0, 0.0), (5.0, 0.0), 0.0, [(1000.0, 400.0)], [(-5.0, 0.0)], L_PP,
                        RiskConfig(cpa_gate=True))
    ud = ((1500.0 - 400.0) / 1180.0) ** 2
    t_u = math.sqrt(1500.0 ** 2 - 400.0 ** 2) / 10.0
    ut = ((t_u - 100.0) / t_u) ** 2
    theta = math.atan2(400.0, 1000.0)                  # 21.8 deg to starboard: u_theta = 1
    r = math.hypot(1000.0, 400.0)                      # beyond R_U: u_R = 0
    uv = 5.0 * 1000.0 / (r * 5.0)                      # v_y / |v_TS|, towards the own ship
    assert theta < math.radians(45.0)
    raw = 0.3 * math.sqrt(ud * ut) + 0.2 * 1.0 + 0.0 + 0.2 * uv
    assert comp.cri[0] == pytest.approx(raw * math.sqrt(ud * ut))
    with pytest.raises(ConfigError, match="cpa_gate"):
        RiskConfig(cpa_gate="yes")


def test_ungated_range_term_by_hand():
    # Memberships given directly; Table 3.5.1 weights 0.3 / 0.2 / 0.3 / 0.2.
    part = RiskConfig(cpa_gate=True, gate_range=False)
    # No CPA risk (g = 0): only alpha_R u_R is left, 0.3 * 1.
    assert rk.cri(0.0, 0.0, 0.5, 1.0, 0.5, part) == pytest.approx(0.3)
    assert rk.cri(0.0, 0.0, 0.5, 1.0, 0.5, RiskConfig(cpa_gate=True)) == 0.0
    # g = 0.5: raw = 0.15 + 0.1 + 0.3 + 0.1 = 0.65; gated 0.325; range ungated 0.325 + 0.15.
    assert rk.cri(0.5, 0.5, 0.5, 1.0, 0.5, RiskConfig(cpa_gate=True)) == pytest.approx(0.325)
    assert rk.cri(0.5, 0.5, 0.5, 1.0, 0.5, part) == pytest.approx(0.475)
    with pytest.raises(ConfigError, match="gate_range"):
        RiskConfig(gate_range=1)
