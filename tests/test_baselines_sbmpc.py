"""SB-MPC (colav.baselines.sbmpc): hand-worked cost terms of one prediction step, the
own-ship prediction against the executed closed loop on the real dynamics, the compiled
kernels against their numpy references, mirror symmetry and the rules' asymmetries,
hysteresis, grounding, activation, and episodes on thesis and Imazu encounters judged by the
COLREG judge."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from colav import kernels
from colav.baselines import Command, PlannerPolicy, ShipState, Traffic
from colav.baselines.sbmpc import (
    FLAG_NAMES,
    Route,
    SBMPCConfig,
    SBMPCPlanner,
    SBMPCPolicy,
    behaviours,
    control_costs,
    grounding_costs,
    initial_flags,
    obstacle_costs,
    obstacle_terms,
    predict_own,
    predict_own_numpy,
)
from colav.config import ConfigError

OWN_L = 12.55
D = math.radians


def _traffic(rows, land=None):
    """rows: (x, y, course [deg], speed, length)."""
    a = np.array(rows, float).reshape(-1, 5)
    c = np.radians(a[:, 2])
    return Traffic(a[:, :2].copy(), np.stack([a[:, 3] * np.cos(c), a[:, 3] * np.sin(c)], 1),
                   a[:, 4].copy(), 0.16 * a[:, 4], land)


def _flags(**on):
    return {k: np.array([bool(on.get(k, False))]) for k in FLAG_NAMES}


# -- configuration --------------------------------------------------------------------------------
def test_config_rejects_bad_values_naming_the_field():
    with pytest.raises(ConfigError, match=r"SBMPCConfig\.d_safe .*\[m\]"):
        SBMPCConfig(d_safe=-1.0)
    with pytest.raises(ConfigError, match=r"SBMPCConfig\.speed_factors\[1\]"):
        SBMPCConfig(speed_factors=(1.0, 1.5))
    with pytest.raises(ConfigError, match=r"SBMPCConfig\.course_offsets"):
        SBMPCConfig(course_offsets=())
    with pytest.raises(ConfigError, match=r"SBMPCConfig\.substeps"):
        SBMPCConfig(substeps=0)
    assert SBMPCConfig().n_samples == 60


def test_behaviours_are_39_in_the_tie_break_order():
    P, chi = behaviours(SBMPCConfig())
    assert len(P) == 39 and len(set(zip(P, chi))) == 39
    deg = np.round(np.degrees(chi)).astype(int)
    # least deviation first, starboard before port, the higher speed first
    assert list(zip(P[:9], deg[:9])) == [(1, 0), (0.5, 0), (0, 0), (1, 15), (0.5, 15), (0, 15),
                                         (1, -15), (0.5, -15), (0, -15)]
    assert sorted(set(deg)) == list(range(-90, 91, 15))


# -- one prediction step by hand ------------------------------------------------------------------
def _one_step(bearing_deg: float, flags: dict, chi_deg: float = 30.0):
    """Own ship at the origin heading north at 10 m/s at t = 10 s; a 100 m head-on target
    (course 180, 5 m/s) 156.275 m away on ``bearing_deg``: hull-reduced distance
    156.275 - (12.55 + 100)/2 = 100 m."""
    c = SBMPCConfig()
    b = D(bearing_deg)
    at10 = 156.275 * np.array([math.cos(b), math.sin(b)])
    tr = _traffic([(at10[0] + 50.0, at10[1], 180.0, 5.0, 100.0)])  # 5 m/s x 10 s further north
    z = np.zeros((1, 1))
    args = (z, z.copy(), z.copy(), np.full((1, 1), 10.0), np.array([10.0]),
            np.array([D(chi_deg)]), OWN_L, tr, flags, c)
    return c, args


def test_one_step_cost_terms_against_hand_worked_values():
    """R = (200/100)^4 / 10 = 1.6; C = 0.2 (10 + 5)^2 = 45 (the relative speed 15 m/s is above
    the 10 m/s floor); mu = 1 (head-on ship on the starboard bow within d_close); tau = 1 (it
    was on the port bow at t0: H_0, not S_0); cost = 45 x 1.6 + 10 + 20 = 102."""
    c, args = _one_step(5.0, _flags(head_on=True, ahead=True))
    risk, weight, mu, tau = obstacle_terms(*args)
    assert risk[0, 0, 0] == pytest.approx(1.6, rel=1e-12)
    assert weight[0, 0, 0] == pytest.approx(45.0, rel=1e-12)
    assert bool(mu[0, 0, 0]) and bool(tau[0, 0, 0])
    assert obstacle_costs(*args)[0, 0] == pytest.approx(102.0, rel=1e-12)
    # the same ship on the port bow: no COLREG violation, no side switch
    c, args = _one_step(-5.0, _flags(head_on=True, ahead=True))
    risk, weight, mu, tau = obstacle_terms(*args)
    assert not mu[0, 0, 0] and not tau[0, 0, 0]
    assert obstacle_costs(*args)[0, 0] == pytest.approx(72.0, rel=1e-12)
    # it started on the starboard bow (S_0): still starboard is no transition, but mu holds
    c, args = _one_step(5.0, _flags(head_on=True, ahead=True, starboard=True))
    assert obstacle_costs(*args)[0, 0] == pytest.approx(82.0, rel=1e-12)
    # a starboard crosser at t0 (X_0, S_0) taken with a port offset: tau by X
    c, args = _one_step(5.0, _flags(crossing=True, starboard=True), chi_deg=-15.0)
    assert bool(obstacle_terms(*args)[3][0, 0, 0])
    c, args = _one_step(5.0, _flags(crossing=True, starboard=True), chi_deg=15.0)
    assert not obstacle_terms(*args)[3][0, 0, 0]
    # a slower ship ahead on the same course (relative speed 10 - 7 = 3 m/s): C is floored
    # at K_coll v_floor^2 = 0.2 x 10^2 = 20, not 0.2 x 3^2 = 1.8
    c = SBMPCConfig()
    slow = _traffic([(156.275 - 70.0, 0.0, 0.0, 7.0, 100.0)])  # 156.275 m ahead at t = 10 s
    z = np.zeros((1, 1))
    risk, weight, mu, tau = obstacle_terms(z, z.copy(), z.copy(), np.full((1, 1), 10.0),
                                           np.array([10.0]), np.array([0.0]), OWN_L, slow,
                                           _flags(), c)
    assert weight[0, 0, 0] == pytest.approx(20.0) and risk[0, 0, 0] == pytest.approx(1.6)
    unfloored = dataclasses.replace(c, min_relative_speed=0.0)
    assert obstacle_terms(z, z.copy(), z.copy(), np.full((1, 1), 10.0), np.array([10.0]),
                          np.array([0.0]), OWN_L, slow, _flags(), unfloored)[1][0, 0, 0] == \
        pytest.approx(1.8)
    # outside d_safe: no risk at all (d = 250 m)
    c, args = _one_step(5.0, _flags())
    far = dataclasses.replace(c, d_safe=99.0)
    assert obstacle_terms(*args[:-1], far)[0][0, 0, 0] == 0.0


def test_deviation_and_change_costs_by_hand():
    c = SBMPCConfig()
    P, chi = np.array([1.0, 0.5, 0.0]), np.array([D(30), D(-15), 0.0])
    f, g = control_costs(P, chi, (1.0, 0.0), c)
    # f = K_u |1 - P| + K_chi chi^2: 1.3 (pi/6)^2; 2.5 + 1.6 (pi/12)^2; 5
    # (K_u 5, K_du 2.5; K_chi 1.3 starboard / 1.6 port; K_dchi 0.9 / 1.2)
    assert f == pytest.approx([1.3 * (math.pi / 6) ** 2, 2.5 + 1.6 * (math.pi / 12) ** 2, 5.0])
    # g = K_du |P - P_last| + K_dchi (chi - chi_last)^2, weight by the new offset's side
    assert g == pytest.approx([0.9 * (math.pi / 6) ** 2, 1.25 + 1.2 * (math.pi / 12) ** 2, 2.5])
    f, g = control_costs(P, chi, (0.5, D(30)), c)
    assert g == pytest.approx([1.25 + 0.0, 0.0 + 1.2 * (math.pi / 4) ** 2,
                               1.25 + 1.2 * (math.pi / 6) ** 2])


def test_initial_flags_by_hand():
    own = ShipState(0.0, 0.0, 0.0, 10.0)
    tr = _traffic([(1500.0, -20.0, 180.0, 8.0, 150.0),    # head-on, a little to port
                   (1200.0, 900.0, -90.0, 6.0, 100.0),    # crossing from starboard
                   (600.0, 0.0, 0.0, 4.0, 100.0),         # slower ship ahead, close
                   (-500.0, 30.0, 0.0, 14.0, 100.0),      # faster ship astern, close
                   (-2000.0, 0.0, 180.0, 8.0, 100.0)])    # opening astern: passed
    f = initial_flags(own, tr, SBMPCConfig())
    assert f["d"][0] == pytest.approx(math.hypot(1500, 20) - 0.5 * (OWN_L + 150))
    assert list(f["head_on"]) == [True, False, False, False, False]
    assert list(f["starboard"]) == [False, True, False, True, False]
    assert list(f["crossing"]) == [False, True, False, False, False]
    assert list(f["overtaking"]) == [False, False, True, False, False]
    assert list(f["overtaken"]) == [False, False, False, True, False]
    assert list(f["passed"]) == [False, False, False, False, True]
    # the head-on ship heads south with the own ship 20 m east of its line: on its port side;
    # the crosser heads west with the own ship to its south: on its port side too
    assert list(f["own_starboard"])[:2] == [False, False]


# -- the own-ship prediction ----------------------------------------------------------------------
class _Fixed:
    name = "fixed"

    def __init__(self, cmd):
        self.cmd = cmd

    def reset(self):
        pass

    def plan(self, t, own, traffic, chi, u):
        return self.cmd


def _executed(chi_deg: float, factor: float, seconds: int = 151):
    """The own ship under PlannerPolicy with a fixed command on the real env: rows (t, x, y)."""
    from colav.suites import case_from_dict, make_case_env

    far = {"x": 2e4, "y": 2e4, "course": 0.0, "speed": 1.0}  # one target, out of the way
    env = make_case_env(case_from_dict(dict(suite="t", id="straight", source="test",
                                            targets=[far], own={"path": [[0, 0], [8e3, 0]]})))
    pol = PlannerPolicy(_Fixed(Command(D(chi_deg), factor)))
    obs, _ = env.reset(seed=0)
    pol.reset(env)
    rows = []
    for _ in range(seconds):
        w = env.unwrapped.world
        rows.append((w.time, w.own.x, w.own.y))
        obs, *_ = env.step(pol.act(obs))
    return np.array(rows)


@pytest.mark.parametrize("chi_deg,factor", [(90.0, 1.0), (-60.0, 1.0), (45.0, 0.5),
                                            (0.0, 0.0)])
def test_prediction_follows_the_executed_closed_loop(chi_deg, factor):
    """predict_own (closed-loop LOS + offset, look-ahead 150 m) against PlannerPolicy with
    CourseSpeedController on CyberShip II: within 20 m over the 150 s horizon, and the ship
    really converges to the LOS parallel offset, not to a straight line at the offset."""
    real = _executed(chi_deg, factor)
    c = SBMPCConfig()
    chi_m = np.array([0.0 if factor < 0.1 else D(chi_deg)])
    x, y, _, u = predict_own(Route.straight(0.0, 0.0, 0.0), 0.0, 0.0, 0.0, 0.0, 10.0, 0.0,
                             chi_m, np.array([10.0 * factor]), c)
    t = c.dt * np.arange(1, c.n_samples + 1)
    err = np.hypot(x[0] - np.interp(t, real[:, 0], real[:, 1]),
                   y[0] - np.interp(t, real[:, 0], real[:, 2]))
    assert err.max() < 20.0
    if factor == 1.0 and abs(chi_deg) < 90:  # settles on 150 tan(chi) beside the path
        assert y[0, -1] == pytest.approx(150.0 * math.tan(D(chi_deg)), abs=25.0)
    if factor == 0.0:
        assert u[0, -1] < 0.1 and x[0, -1] == pytest.approx(10.0 * 12.9, rel=0.05)


@pytest.mark.skipif(not kernels.ENABLED, reason="numba kernels disabled")
def test_compiled_kernels_match_the_numpy_references():
    from colav.world.path import Path

    c = SBMPCConfig()
    path = Path([[0.0, 0.0], [800.0, 200.0], [1600.0, -300.0], [2600.0, 0.0]])
    route = Route.of_path(path, 300.0, 2000.0)
    P, chi = behaviours(c)
    chi_m = np.where(P < 0.1, 0.0, chi)
    x0, y0 = path.positions(300.0) + np.array([20.0, -35.0])
    args = (route, x0, y0, 0.4, 0.05, 8.0, route.project(x0, y0), chi_m, P * 9.0, c)
    fast, ref = predict_own(*args), predict_own_numpy(*args)
    for a, b in zip(fast, ref):
        assert np.allclose(a, b, rtol=0, atol=1e-7)
    own = ShipState(x0, y0, 0.3, 8.0)
    tr = _traffic([(900.0, 300.0, 200.0, 9.0, 150.0), (700.0, -400.0, 60.0, 6.0, 100.0),
                   (-300.0, 0.0, 20.0, 12.0, 200.0), (1500.0, 900.0, -100.0, 7.0, 120.0)])
    fl = initial_flags(own, tr, c)
    times = c.dt * np.arange(1, c.n_samples + 1)
    risk, weight, mu, tau = obstacle_terms(*ref, times, chi, own.length, tr, fl, c)
    want = (weight * risk + c.kappa * mu + c.kappa_tc * tau).max(axis=2)
    got = obstacle_costs(*ref, times, chi, own.length, tr, fl, c)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12)
    assert (want > 0).any() and mu.any() and tau.any()


# -- decisions: mirror symmetry and the rules' asymmetries ----------------------------------------
def _plan(rows, planner=None, own=None, land=None):
    planner = planner or SBMPCPlanner()
    own = own or ShipState(0.0, 0.0, 0.0, 10.0)
    cmd = planner.plan(0.0, own, _traffic(rows, land), 0.0, 10.0)
    return cmd, planner


def _mirror(rows):
    return [(x, -y, -c, v, L) for x, y, c, v, L in rows]


SYMMETRIC = dataclasses.replace(SBMPCConfig(), k_chi_port=1.3, k_dchi_port=0.9, kappa=0.0,
                                kappa_tc=0.0, colreg_roles=False)
"""SB-MPC with port weights equal to the starboard ones, no COLREG terms and no role layer:
mirror symmetric (except the tie rule, which prefers starboard)."""


@pytest.mark.parametrize("rows", [
    [(1400.0, 700.0, -110.0, 7.0, 150.0)],                                # crossing from stbd
    [(1300.0, -250.0, 170.0, 6.0, 100.0), (1100.0, 900.0, -100.0, 8.0, 150.0)],
    [(600.0, 40.0, 5.0, 4.0, 120.0)],                                     # overtaking
])
def test_a_mirrored_scene_gives_the_mirrored_choice_where_the_cost_is_symmetric(rows):
    cmd, _ = _plan(rows, SBMPCPlanner(SYMMETRIC))
    mirrored, _ = _plan(_mirror(rows), SBMPCPlanner(SYMMETRIC))
    assert cmd.course != 0.0 or cmd.speed < 1.0  # the scene asks for action
    assert mirrored.course == pytest.approx(-cmd.course) and mirrored.speed == cmd.speed


def test_head_on_is_passed_by_a_starboard_turn_not_the_mirrored_port_turn():
    """Dead ahead, 3 deg to port and 3 deg to starboard: always starboard (rule 14). Without
    the COLREG terms the ship 3 deg to starboard would be passed by a port turn (the mirror of
    the port-bow case)."""
    for y in (0.0, -80.0, 80.0):
        cmd, _ = _plan([(1550.0, y, 180.0, 8.0, 150.0)])
        assert cmd.course > 0.0 and cmd.speed == 1.0, y
    sym, _ = _plan([(1550.0, 80.0, 180.0, 8.0, 150.0)], SBMPCPlanner(SYMMETRIC))
    assert sym.course < 0.0


def test_give_way_crossing_from_starboard_turns_starboard_or_slows_never_port():
    for rows in ([(1200.0, 1000.0, -90.0, 6.0, 150.0)], [(1500.0, 600.0, -120.0, 8.0, 100.0)],
                 [(900.0, 1300.0, -70.0, 9.0, 200.0)]):
        cmd, _ = _plan(rows)
        assert cmd.course >= 0.0 and (cmd.course > 0.0 or cmd.speed < 1.0), rows
        # the same scene mirrored (a port crosser, stand-on): not the mirrored choice
        mirrored, _ = _plan(_mirror(rows))
        assert not (mirrored.course == pytest.approx(-cmd.course) and cmd.course != 0.0)


def test_stand_on_with_a_port_crosser_far_away_keeps_course_and_speed():
    """A port crosser (course 060, 8 m/s) on a collision course: both reach (2000, 0) in
    200 s, beyond the 150 s horizon (at 150 s still 473 m apart, 392 m hull-reduced): nothing
    to avoid yet, and no rule asks the stand-on vessel to act: keep (offset 0, full speed)."""
    x0, y0 = 2000.0 - 8.0 * 200.0 * math.cos(D(60)), -8.0 * 200.0 * math.sin(D(60))
    cmd, planner = _plan([(x0, y0, 60.0, 8.0, 150.0)])
    assert cmd.info["active"] and (cmd.course, cmd.speed) == (0.0, 1.0)
    assert planner.last == (1.0, 0.0)


def test_hysteresis_keeps_the_previous_choice_on_a_near_tie():
    """With the symmetric cost a dead-ahead head-on ship gives a tie between +chi and -chi:
    the tie rule takes starboard; after a port choice the change cost g keeps port."""
    rows = [(1550.0, 0.0, 180.0, 8.0, 150.0)]
    planner = SBMPCPlanner(SYMMETRIC)
    first, _ = _plan(rows, planner)
    assert first.course > 0.0
    ev = planner.last_evaluation
    total = ev.terms.total - ev.terms.change
    k = int(np.argmin(total))
    mirror = int(np.flatnonzero(np.isclose(planner.offsets, -planner.offsets[k])
                                & (planner.speed_factors == planner.speed_factors[k]))[0])
    assert total[mirror] == pytest.approx(total[k], rel=1e-9)
    planner.last = (1.0, -first.course)
    again = planner.plan(0.0, ShipState(0.0, 0.0, 0.0, 10.0), _traffic(rows), 0.0, 10.0)
    assert again.course == pytest.approx(-first.course) and again.speed == first.speed


def test_inactive_without_relevant_targets_keeps_and_forgets():
    planner = SBMPCPlanner()
    planner.last = (0.5, D(45))
    cmd, _ = _plan([(4000.0, 0.0, 180.0, 8.0, 150.0),     # beyond d_relevant
                    (-1000.0, 0.0, 180.0, 8.0, 150.0)],   # astern and opening: passed
                   planner)
    assert (cmd.course, cmd.speed, cmd.info["active"]) == (0.0, 1.0, False)
    assert planner.last == (1.0, 0.0) and planner.last_evaluation is None


# -- grounding ------------------------------------------------------------------------------------
def _coast(east: float):
    from colav.world.obstacles import StaticPolygons

    return StaticPolygons([np.array([[-3000.0, east], [5000.0, east], [5000.0, east + 2000.0],
                                     [-3000.0, east + 2000.0]])])


def test_grounding_cost_by_hand_and_an_offset_toward_the_coast_is_penalised():
    c = SBMPCConfig()
    land = _coast(56.275)  # a point at the origin is d_land_safe + L/2 from the shore
    x, y = np.zeros((1, 2)), np.zeros((1, 2))
    times = np.array([5.0, 10.0])
    assert grounding_costs(x, y, times, land, OWN_L, c)[0] == pytest.approx(
        100.0 * math.exp(-0.01 * 10.0))
    # 20 m farther: one e-fold of G_3 (0.05 1/m); 10 m closer: the linear continuation
    assert grounding_costs(x, y - 20.0, times, land, OWN_L, c)[0] == pytest.approx(
        100.0 * math.exp(-0.1) * math.exp(-1.0))
    assert grounding_costs(x, y + 10.0, times, land, OWN_L, c)[0] == pytest.approx(
        100.0 * math.exp(-0.1) * 1.5)
    # the planner near a coast 150 m to starboard, no traffic: active, the starboard offsets
    # cost more the larger they are, and it keeps its course
    planner = SBMPCPlanner()
    empty = Traffic(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0), _coast(150.0))
    cmd = planner.plan(0.0, ShipState(0.0, 0.0, 0.0, 10.0), empty, 0.0, 10.0)
    assert cmd.info["active"] and (cmd.course, cmd.speed) == (0.0, 1.0)
    g = planner.last_evaluation.terms.grounding
    full = planner.speed_factors == 1.0
    stbd = {round(math.degrees(a)): v for a, v in zip(planner.offsets[full], g[full]) if a > 0}
    assert list(stbd.values()) == sorted(stbd.values()) and stbd[90] > 10.0 > g[0]
    assert max(v for a, v in zip(planner.offsets[full], g[full]) if a < 0) <= g[0]


def test_land_makes_the_planner_avoid_a_head_on_ship_to_port():
    """A head-on ship with a coast 150 m to starboard: no starboard offset (grounding)."""
    land = _coast(150.0)
    planner = SBMPCPlanner()
    cmd = planner.plan(0.0, ShipState(0.0, 0.0, 0.0, 10.0),
                       _traffic([(1550.0, 0.0, 180.0, 8.0, 150.0)], land), 0.0, 10.0)
    assert cmd.course <= 0.0
    free, _ = _plan([(1550.0, 0.0, 180.0, 8.0, 150.0)])
    assert free.course > 0.0


# -- episodes -------------------------------------------------------------------------------------
def _first_turn(rec, threshold: float = 5.0) -> float:
    h = np.degrees(np.unwrap(rec.own[:, 2]))
    k = np.flatnonzero(np.abs(h - h[0]) > threshold)
    return float(h[k[0]] - h[0]) if k.size else 0.0


@pytest.mark.parametrize("suite,case_id", [("thesis", "head_on"),
                                           ("thesis", "crossing_starboard"),
                                           ("imazu", "imazu-01"), ("imazu", "imazu-02"),
                                           ("imazu", "imazu-05")])
def test_sbmpc_own_ship_passes_clear_turning_starboard(suite, case_id):
    from colav.colregs import encounters as enc
    from colav.colregs.judge import judge_episode
    from colav.evaluation.records import episode_statistics
    from colav.evaluation.rollout import record_episode
    from colav.suites import find_case, make_case_env

    case = find_case(suite, case_id)
    env = make_case_env(case)
    rec = record_episode(env, SBMPCPolicy(), seed=0)
    verdicts = judge_episode(rec, warn=False)
    assert not episode_statistics(rec)["collision"]
    assert all(v.clearance > 50.0 for v in verdicts)
    assert _first_turn(rec) > 0.0
    for v in verdicts:
        assert v.situation in (enc.HEAD_ON, enc.CROSSING_GIVE_WAY)
        if v.situation == enc.HEAD_ON:
            assert v.passing_side == "port"  # rule 14: port to port
        if v.situation == enc.CROSSING_GIVE_WAY:  # rule 15: not ahead of the crosser (a
            assert v.crossed != "ahead"           # head-on ship's line may be crossed ahead
            # of it while turning away to starboard: no rule and no judge flag, §2.7)
        assert not v.hard_violation


# -- the COLREG role layer (SBMPCConfig.colreg_roles) ----------------------------------------------
PUBLISHED = dataclasses.replace(SBMPCConfig(), colreg_roles=False)
"""The published-cost SB-MPC (the role layer off)."""


def _broken(planner) -> dict:
    """Role constraints each behaviour of the last plan breaks, by (P, offset [deg])."""
    ev = planner.last_evaluation
    k = planner.config.kappa_role
    return {(float(p), round(math.degrees(c))): int(round(r / k))
            for p, c, r in zip(planner.speed_factors, planner.offsets, ev.terms.roles)}


def test_role_layer_off_is_the_published_cost():
    """colreg_roles=False: no role state, no role term, H the sum of the published terms and
    the choice its argmin, on a scene where the layer changes the choice (a port crosser on a
    collision course 1.4 km away: the published cost avoids it, the stand-on ship keeps)."""
    x0, y0 = 1100.0 - 8.0 * 110.0 * math.cos(D(60)), -8.0 * 110.0 * math.sin(D(60))
    rows = [(x0, y0, 60.0, 8.0, 150.0)]
    off, p_off = _plan(rows, SBMPCPlanner(PUBLISHED))
    t = p_off.last_evaluation.terms
    assert p_off.roles is None and t.roles is None and "roles" not in off.info
    assert np.array_equal(t.total, t.obstacle + t.grounding + t.deviation + t.change)
    best = int(np.argmin(t.total))
    assert (off.speed, off.course) == (p_off.speed_factors[best],
                                       0.0 if p_off.speed_factors[best] == 0.0
                                       else p_off.offsets[best])
    assert (off.course, off.speed) != (0.0, 1.0)       # the published cost avoids
    on, p_on = _plan(rows)
    assert (on.course, on.speed) == (0.0, 1.0)         # rule 17(a)(i): keep
    assert on.info["roles"]["roles"] == ["crossing_stand_on"]


def test_head_on_give_way_constraints_by_hand():
    """A head-on ship dead ahead, 1400 m, on a collision course (TCPA 87.5 s): a give-way duty.
    Broken per behaviour: keeping (not apparent) 1; +15 and +30 deg 1 each (the predicted peak
    turns 11 and 23 deg, below 32); +45 deg (34 deg) none; half speed (apparent) none; a port
    offset 1, and 2 where it is also not apparent; a stop steers straight: none."""
    cmd, planner = _plan([(1400.0, 0.0, 180.0, 6.0, 150.0)])
    n = _broken(planner)
    assert planner.roles.roles == ["head_on"] and planner.roles.duty.tolist() == [True]
    assert n[(1.0, 0)] == 1 and n[(0.5, 0)] == 0 and n[(0.0, 0)] == 0
    assert n[(1.0, 15)] == 1 and n[(1.0, 30)] == 1 and n[(1.0, 45)] == 0 and n[(1.0, 90)] == 0
    assert n[(1.0, -45)] == 1 and n[(1.0, -15)] == 2 and n[(0.5, -15)] == 1
    assert n[(0.0, -60)] == 0
    assert cmd.course > 0.0 or cmd.speed <= 0.5
    assert planner.roles.held == (cmd.speed, cmd.course)


def test_crossing_ahead_of_a_starboard_crosser_by_hand():
    """Own ship north from the origin; a crosser at (1000, 500) heading west at 5 m/s crosses
    the own track at x = 1000 at t = 100 s. At 12 m/s the own ship is there at 83.3 s, 83 m
    ahead of the crosser's centre (crossed ahead); at 8 m/s at 125 s, 125 m astern of it."""
    from colav.baselines.sbmpc import RoleState

    tr = _traffic([(1000.0, 500.0, -90.0, 5.0, 100.0)])
    times = np.arange(1.0, 151.0)
    own = ShipState(0.0, 0.0, 0.0, 10.0)
    ox = np.stack([12.0 * times, 8.0 * times, 10.0 * times])
    oy = np.zeros_like(ox)
    oy[1] = 3.0 * times    # drifting east: at x = 1000 (t = 125 s) 375 m behind it, astern
    oy[2] = -3.0 * times   # drifting west: at x = 1000 (t = 100 s) y = -300, 300 m ahead
    got = RoleState._crosses_ahead(tr, 0, ox, oy, times, own)
    assert got.tolist() == [True, False, True]
    oy[2] = 3.0 * times    # drifting east: y = +300 when the crosser is at y = 0, astern
    assert not RoleState._crosses_ahead(tr, 0, ox, oy, times, own)[2]


def test_starboard_crosser_is_passed_astern_and_the_mirrored_port_crosser_stood_on():
    """Give way to a starboard crosser (rule 15): a starboard offset or a speed cut, and the
    prediction does not cross ahead of it. The mirrored scene is a port crosser (rule 17): the
    mirrored choice would be a port turn; the stand-on ship keeps course and speed."""
    from colav.baselines.sbmpc import RoleState

    rows = [(1000.0, 700.0, -100.0, 6.0, 150.0)]
    cmd, planner = _plan(rows)
    assert planner.roles.roles == ["crossing_give_way"]
    assert cmd.course >= 0.0 and (cmd.course >= D(45) or cmd.speed <= 0.5)
    ev = planner.last_evaluation
    best = int(np.argmin(ev.terms.total))
    ahead = RoleState._crosses_ahead(_traffic(rows), 0, ev.own[0], ev.own[1], planner.times,
                                     ShipState(0.0, 0.0, 0.0, 10.0))
    assert not ahead[best] and ahead[0]          # keeping would cross ahead of it
    mirrored, mp = _plan(_mirror(rows))
    assert mp.roles.roles == ["crossing_stand_on"]
    assert (mirrored.course, mirrored.speed) == (0.0, 1.0)


def test_port_crosser_keep_until_17a_ii_then_no_port_turn():
    """A port crosser on a collision course (both at (1000, 0) after 100 s): at 1.4 km the
    stand-on ship keeps course and speed whatever its straight-line prediction says. Inside
    1 km (the give-way ship has not acted: predicted passing distance 0 < 200 m) it may act:
    never by a course to port of the one kept (17(c)); every such behaviour breaks the floor."""
    def rows(t):  # the crosser t seconds before the meeting
        return [(1000.0 - 8.0 * t * math.cos(D(60)), -8.0 * t * math.sin(D(60)), 60.0, 8.0,
                 150.0)]

    planner = SBMPCPlanner()
    far = planner.plan(0.0, ShipState(-400.0, 0.0, 0.0, 10.0), _traffic(rows(140.0)), 0.0,
                       10.0)
    assert (far.course, far.speed) == (0.0, 1.0) and planner.roles.stand.tolist() == [True]
    near = planner.plan(5.0, ShipState(400.0, 0.0, 0.0, 10.0), _traffic(rows(60.0)), 0.0, 10.0)
    assert planner.roles.triggered == [True] and planner.roles.floors == [0]
    assert near.course >= 0.0 and (near.course, near.speed) != (0.0, 1.0)
    n = _broken(planner)
    assert all(n[(1.0, d)] >= 1 for d in (-90, -60, -30, -15))
    ev = planner.last_evaluation
    best = int(np.argmin(ev.terms.total))
    assert np.degrees(ev.own[2][best]).min() > -3.0


def test_overtaken_ship_keeps_course_and_speed():
    """A faster ship closing from astern (14 m/s against 10, 40 m to starboard of the track,
    1200 m away: TCPA 300 s, outside 1 km): being overtaken, the own ship keeps (rule
    17(a)(i), rule 13 puts the duty on the overtaker); at 800 m, inside 1 km with a predicted
    hull-to-hull passing distance of 40 - 81 < 200 m, 17(a)(ii) has come."""
    cmd, planner = _plan([(-1200.0, 40.0, 0.0, 14.0, 150.0)])
    assert planner.roles.roles == ["overtaken"] and planner.roles.stand.tolist() == [True]
    assert (cmd.course, cmd.speed) == (0.0, 1.0)
    planner.plan(30.0, ShipState(0.0, 0.0, 0.0, 10.0),
                 _traffic([(-800.0, 40.0, 0.0, 14.0, 150.0)]), 0.0, 10.0)
    assert planner.roles.triggered == [True] and planner.roles.stand.tolist() == [False]


def test_give_way_action_is_held_until_past_and_clear():
    """After the first give-way choice, a smaller offset on its side, the other side or a
    higher speed breaks the hold; once the ship is past (TCPA < 0) and the guidance clear of
    it, the duty and the hold end."""
    planner = SBMPCPlanner()
    first, _ = _plan([(1400.0, 0.0, 180.0, 6.0, 150.0)], planner)
    p_h, chi_h = planner.roles.held
    assert chi_h > 0.0 or p_h < 1.0
    planner.plan(5.0, ShipState(0.0, 0.0, 0.0, 10.0),
                 _traffic([(1320.0, 0.0, 180.0, 6.0, 150.0)]), 0.0, 10.0)
    n = _broken(planner)
    for (p, d), k in n.items():
        smaller = (p > p_h) or (chi_h > 0.0 and p > 0.0 and D(d) < chi_h - 1e-9)
        if smaller:
            assert k >= 1, (p, d)
    # the ship is past: astern, opening, 400 m to port of the track
    planner.plan(100.0, ShipState(0.0, 0.0, 0.0, 10.0),
                 _traffic([(-300.0, -400.0, 180.0, 6.0, 150.0)]), 0.0, 10.0)
    assert planner.roles.done == [True] and planner.roles.held is None


@pytest.mark.parametrize("rows", [
    [(1400.0, 60.0, 178.0, 6.0, 150.0)],                                   # head-on
    [(1400.0, -60.0, 182.0, 6.0, 150.0)],
])
def test_head_on_mirrored_is_still_passed_to_starboard(rows):
    """The rules are asymmetric in head-on: the scene and its mirror are both passed by a
    starboard turn (or an apparent slowing), never the mirrored port turn."""
    for scene in (rows, _mirror(rows)):
        cmd, planner = _plan(scene)
        assert planner.roles.roles == ["head_on"]
        assert cmd.course > 0.0 or (cmd.course == 0.0 and cmd.speed <= 0.5)
