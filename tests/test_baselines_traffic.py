"""Planned target ships (colav.baselines.traffic): the kinematic vessel against closed forms,
the picture from each bridge, the scenarios' ts_behaviour / mixed-traffic options, determinism,
the batched core against the single env, and the two-ship acceptance encounters.

The machinery is tested with a small rule planner of this file (:class:`GiveWay`, reachable
as the behaviour spec ``"test_baselines_traffic:GiveWay"``); the acceptance encounters also
run with colav's own planners where they are importable (``pytest.importorskip``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.baselines.base import KEEP, Command, PlannerPolicy
from colav.baselines.traffic import (
    PlannedTargetShips,
    TargetShipConfig,
    draw_behaviours,
    plan_traffic,
    target_verdicts,
)
from colav.colregs.judge import judge_episode
from colav.config import ConfigError
from colav.dynamics.cybership2 import VesselState
from colav.envs.colav_env import ColavEnv
from colav.evaluation.batch_rollout import record_episodes
from colav.evaluation.rollout import record_episode
from colav.geometry import wrap_angle
from colav.policies import resolve
from colav.suites import case_env_kwargs, case_from_dict, find_case
from colav.world.obstacles import TargetShips
from colav.world.path import Path
from colav.world.world import World

SPEC = f"{__name__}:GiveWay"
"""This file's planner as a behaviour spec (the scenarios' ``ts_behaviour``)."""


class GiveWay:
    """A minimal rule planner. Each vessel's role is latched when it first comes within
    1.6 km: give-way if it is on the starboard side (0 < beta < 112.5 deg), dead ahead on a
    reciprocal course (head-on) or slower and ahead on a similar course (overtaking), unless
    it comes up from abaft the beam, faster (it overtakes, and keeps clear); else stand-on.
    While a give-way vessel closes (TCPA > 0) with a DCPA below 500 m, the planner steers
    ``turn`` to starboard of its course of that moment (an absolute course), until that vessel
    is abaft the beam, opening and 1 km off; then back to the guidance. A stand-on ship keeps
    its guidance."""

    name = "give_way"
    turn = math.radians(60.0)

    def __init__(self):
        self.reset()

    def reset(self):
        self.role: dict[int, str] = {}
        self.avoid: set[int] = set()
        self.course: float | None = None
        self.calls: list = []

    def plan(self, t, own, traffic, chi, u):
        self.calls.append((t, own, traffic, chi, u))
        for i in range(len(traffic)):
            rel = traffic.position[i] - own.position
            vr = traffic.velocity[i] - own.velocity
            vv = float(vr @ vr)
            tcpa = -float(rel @ vr) / vv if vv > 1e-12 else 0.0
            dcpa = float(np.hypot(*(rel + max(tcpa, 0.0) * vr)))
            rng = float(np.hypot(*rel))
            beta = wrap_angle(math.atan2(rel[1], rel[0]) - own.course)
            if i not in self.role and rng < 1600:
                psi = math.atan2(traffic.velocity[i, 1], traffic.velocity[i, 0])
                dpsi = abs(wrap_angle(psi - own.course))
                faster = float(np.hypot(*traffic.velocity[i])) > own.speed
                head_on = abs(beta) < math.radians(10) and dpsi > math.radians(170)
                overtaking = abs(beta) < math.radians(22.5) and dpsi < math.radians(67.5) \
                    and not faster
                overtaken = abs(beta) > math.radians(112.5) and faster
                give_way = (0.0 < beta < math.radians(112.5) or head_on or overtaking) and \
                    not overtaken
                self.role[i] = "give_way" if give_way else "stand_on"
            if i in self.avoid:
                if tcpa < 0 and abs(beta) > math.pi / 2 and rng > 1000:
                    self.avoid.discard(i)
            elif self.role.get(i) == "give_way" and tcpa > 0 and dcpa < 500:
                self.avoid.add(i)
        if not self.avoid:
            self.course = None
            return KEEP
        if self.course is None:
            self.course = own.course + self.turn
        return Command(self.course, u, relative=False)


class Fixed:
    """Always the same command (records its calls)."""

    name = "fixed"

    def __init__(self, cmd=KEEP):
        self.cmd, self.calls = cmd, []

    def reset(self):
        self.calls = []

    def plan(self, t, own, traffic, chi, u):
        self.calls.append((t, own, traffic, chi, u))
        return self.cmd


def _world(ships, own=VesselState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)):
    w = World(path=Path([[0.0, 0.0], [5000.0, 0.0]]), own=own, hull_length=12.55,
              hull_beam=2.9, ships=ships)
    ships.attach(w)
    return w


def _run(ships, seconds, dt=1.0):
    out = []
    for i in range(1, int(seconds / dt) + 1):
        ships.set_time(i * dt)
        out.append((ships.position.copy(), ships.heading.copy(), ships.velocity.copy()))
    return out


# -- the kinematic vessel ----------------------------------------------------------------------
def test_scripted_ships_are_the_base_class_bit_for_bit():
    """"none" ships (constant velocity and a timed track) move exactly as TargetShips, beside
    a planned ship."""
    track = (np.array([10.0, 50.0, 120.0]), np.array([[0.0, 500.0], [200.0, 500.0],
                                                       [200.0, 900.0]]))
    args = ([[1000.0, 0.0], [0.0, 0.0], [-500.0, 300.0]], [math.pi, 0.0, 1.0], [6.0, 0.0, 4.0],
            [150.0, 80.0, 60.0], [24.0, 12.0, 10.0])
    ref = TargetShips(*args, tracks=[None, track, None])
    ships = PlannedTargetShips(*args, tracks=[None, track, None],
                               behaviours=["none", "none", Fixed(Command(0.5, 1.0))])
    _world(ships)
    for t in np.arange(1.0, 200.0, 1.0):
        ref.set_time(t)
        ships.set_time(t)
        for k in (0, 1):
            assert np.array_equal(ships.position[k], ref.position[k])
            assert np.array_equal(ships.velocity[k], ref.velocity[k])
            assert ships.heading[k] == ref.heading[k]
            assert np.array_equal(ships.vertices[k], ref.vertices[k])
    assert not np.allclose(ships.position[2], ref.position[2])  # the planned one turned


def test_keep_on_the_start_track_is_constant_velocity():
    """A planned ship that keeps its guidance sails its start line: p0 + v0 t (LOS with no
    cross-track error adds nothing)."""
    ships = PlannedTargetShips([[800.0, -300.0]], [math.radians(120)], [7.0], [120.0], [20.0],
                               behaviours=[Fixed()])
    _world(ships)
    for t, (p, h, v) in enumerate(_run(ships, 300), start=1):
        exp = np.array([800.0, -300.0]) + 7.0 * t * np.array([math.cos(math.radians(120)),
                                                              math.sin(math.radians(120))])
        assert np.allclose(p[0], exp, atol=1e-9)
        assert h[0] == pytest.approx(math.radians(120), abs=1e-12)


ALWAYS = {"picture_range": None}
"""Plan whatever the distances (the own ship is parked far away in the kinematic tests)."""


def _course_step(course_deg, length, speed=6.0, seconds=120, cfg=ALWAYS, cmd_speed=None):
    cmd = Command(math.radians(course_deg), speed if cmd_speed is None else cmd_speed,
                  relative=False)
    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [speed], [length], [0.16 * length],
                               behaviours=[Fixed(cmd)], config=cfg)
    _world(ships, own=VesselState(-9000.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    return _run(ships, seconds)


def test_course_step_is_first_order():
    """A 20 deg absolute course command to a 50 m ship at 6 m/s (rate limit 1 deg/s not
    reached: 20/30 deg/s at most) follows 20 (1 - exp(-t / 30 s)) exactly; the mirrored
    command gives the mirrored track."""
    tr = _course_step(20.0, 50.0)
    for t in (1, 10, 30, 90):
        assert math.degrees(tr[t - 1][1][0]) == pytest.approx(20.0 * (1 - math.exp(-t / 30.0)),
                                                               abs=1e-9)
    mirror = _course_step(-20.0, 50.0)
    for (p, h, _), (q, g, _) in zip(tr, mirror):
        assert g[0] == pytest.approx(-h[0], abs=1e-12)
        assert q[0, 0] == pytest.approx(p[0, 0], abs=1e-9)
        assert q[0, 1] == pytest.approx(-p[0, 1], abs=1e-9)


def test_turn_rate_limit_is_the_imo_turning_circle():
    """A 90 deg command to a 200 m ship at 6 m/s: limited to U / (5 L / 2) = 0.012 rad/s
    (0.6875 deg/s) while the first-order demand is larger; a 50 m ship is capped at 1 deg/s."""
    tr = _course_step(90.0, 200.0)
    for t in (1, 10, 40):
        assert tr[t - 1][1][0] == pytest.approx(0.012 * t, abs=1e-12)
    # the track is the circle of radius 500 m while the rate is limited (speed constant)
    x, y = tr[39][0][0]
    assert math.hypot(x, y - 500.0) == pytest.approx(500.0, abs=0.01)
    small = _course_step(90.0, 50.0)
    assert small[9][1][0] == pytest.approx(math.radians(10.0), abs=1e-12)


def test_speed_change_is_limited_by_the_imo_stopping_reach():
    """6 -> 3 m/s for a 150 m ship: the deceleration limit U0^2 / (2 x 15 L) = 0.008 m/s^2
    holds (the first-order demand, 3 (1 - exp(-1/60)) per second, is larger)."""
    tr = _course_step(0.0, 150.0, cmd_speed=3.0)
    for t in (1, 30, 60, 120):
        assert np.hypot(*tr[t - 1][2][0]) == pytest.approx(6.0 - 0.008 * t, abs=1e-12)
    # the distance run is the integral of the speed (mid-step speeds)
    assert tr[59][0][0, 0] == pytest.approx(6.0 * 60 - 0.004 * 60 ** 2, abs=1e-9)


def test_relative_offset_on_los_converges_to_the_parallel_track():
    """A constant +20 deg offset on the LOS (look-ahead 5 L = 500 m) settles on the track
    parallel to the start line, 500 tan 20 deg = 182.0 m to starboard, on the start course."""
    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [6.0], [100.0], [16.0],
                               behaviours=[Fixed(Command(math.radians(20), 1.0))],
                               config=ALWAYS)
    _world(ships, own=VesselState(-9000.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    tr = _run(ships, 2000)
    assert tr[-1][0][0, 1] == pytest.approx(500.0 * math.tan(math.radians(20)), abs=0.5)
    assert tr[-1][1][0] == pytest.approx(0.0, abs=1e-3)


def test_mirrored_offsets_give_mirrored_tracks():
    """+-25 deg relative offsets on the LOS of a ship sailing north along y = 0: the tracks are
    mirror images about its start line (the guidance and kinematics have no side bias)."""
    out = []
    for sign in (1.0, -1.0):
        ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [7.0], [120.0], [20.0],
                                   behaviours=[Fixed(Command(sign * math.radians(25), 1.0))],
                                   config=ALWAYS)
        _world(ships, own=VesselState(-9000.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        out.append(_run(ships, 400))
    for (p, h, _), (q, g, _) in zip(*out):
        assert q[0, 0] == pytest.approx(p[0, 0], abs=1e-9)
        assert q[0, 1] == pytest.approx(-p[0, 1], abs=1e-9)
        assert g[0] == pytest.approx(-h[0], abs=1e-12)
    assert out[0][-1][0][0, 1] > 100.0  # it did leave the line, to starboard (east)


def test_timed_track_waits_then_follows_its_legs():
    """A planned ship on a timed track holds its first point (at rest) until the first time,
    then sails the legs at their speeds and ends on the last leg, extended."""
    track = (np.array([20.0, 120.0, 220.0]), np.array([[0.0, 0.0], [600.0, 0.0],
                                                       [600.0, 600.0]]))
    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [0.0], [60.0], [10.0], tracks=[track],
                               behaviours=[Fixed()])
    _world(ships, own=VesselState(-9000.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    tr = _run(ships, 600)
    assert np.array_equal(tr[9][0][0], [0.0, 0.0]) and np.array_equal(tr[9][2][0], [0.0, 0.0])
    assert np.allclose(tr[69][0][0], [300.0, 0.0], atol=1e-9)  # t = 70 s on leg 1 at 6 m/s
    p, h, v = tr[-1]
    assert p[0, 0] == pytest.approx(600.0, abs=1.0)  # on the last leg (x = 600) ...
    assert p[0, 1] > 1500.0  # ... beyond its end
    assert h[0] == pytest.approx(math.pi / 2, abs=0.01)
    assert np.hypot(*v[0]) == pytest.approx(6.0, abs=1e-9)


def test_forward_only_and_reset():
    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [6.0], [60.0], [10.0],
                               behaviours=[Fixed(Command(0.5, 1.0))])
    _world(ships)
    first = [s[0].copy() for s in _run(ships, 50)]
    with pytest.raises(ValueError, match="forward"):
        ships.set_time(10.0)
    ships.set_time(0.0)  # reset: the same motion again
    again = [s[0].copy() for s in _run(ships, 50)]
    assert all(np.array_equal(a, b) for a, b in zip(first, again))


# -- the picture and the planning cadence -----------------------------------------------------
def test_each_bridge_sees_the_own_ship_first_then_the_others():
    p1, p2 = Fixed(), Fixed()
    ships = PlannedTargetShips([[1000.0, 0.0], [0.0, 800.0], [500.0, 500.0]],
                               [math.pi, -math.pi / 2, 0.0], [6.0, 5.0, 4.0],
                               [150.0, 100.0, 50.0], [24.0, 16.0, 8.0],
                               behaviours=[p1, "none", p2])
    own = VesselState(0.0, 0.0, 0.0, 10.0, 0.0, 0.0)
    w = _world(ships, own)
    t, me, traffic, chi, u = p1.calls[0]  # the plan at t = 0
    assert t == 0.0 and len(traffic) == 3
    assert (me.x, me.y, me.speed, me.length) == (1000.0, 0.0, 6.0, 150.0)
    assert me.course == pytest.approx(math.pi)
    assert np.allclose(traffic.position, [[0.0, 0.0], [0.0, 800.0], [500.0, 500.0]])
    assert np.allclose(traffic.velocity, [[10.0, 0.0], [0.0, -5.0], [4.0, 0.0]], atol=1e-12)
    assert np.array_equal(traffic.length, [12.55, 100.0, 50.0])
    assert traffic.land is None
    assert chi == pytest.approx(math.pi) and u == 6.0
    _, _, tr2, _, _ = p2.calls[0]
    assert np.allclose(tr2.position, [[0.0, 0.0], [1000.0, 0.0], [0.0, 800.0]])
    # every 5 s, on the picture of that time (the own ship as the world holds it)
    for i in range(1, 21):
        w.own = VesselState(10.0 * i, 0.0, 0.0, 10.0, 0.0, 0.0)
        ships.set_time(float(i))
    assert [c[0] for c in p1.calls] == [0.0, 5.0, 10.0, 15.0, 20.0]
    assert np.allclose(p1.calls[-1][2].position[0], [200.0, 0.0])
    assert np.allclose(p1.calls[-1][2].position[1], [0.0, 800.0 - 5.0 * 20])


def test_no_vessel_within_the_picture_range_keeps_the_guidance_unasked():
    p = Fixed(Command(0.5, 1.0))
    ships = PlannedTargetShips([[5000.0, 0.0]], [0.0], [6.0], [100.0], [16.0], behaviours=[p],
                               config={"picture_range": 3000.0})
    w = _world(ships)
    _run(ships, 30)
    assert p.calls == [] and ships.command(0) == KEEP
    w.own = VesselState(2500.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    ships.set_time(31.0)  # the next plan is due at 30 s and the own ship is now 2.7 km off
    ships.set_time(35.0)
    assert [c[0] for c in p.calls] == [35.0]
    assert ships.command(0) == Command(0.5, 1.0)


def test_config_and_behaviour_errors():
    with pytest.raises(ConfigError, match="TargetShipConfig.course_time_constant"):
        TargetShipConfig(course_time_constant=0.0)
    with pytest.raises(ConfigError, match=r"target ship 1: behaviour must be one of 'none', "
                                          r"'rules', 'sbmpc', 'vo'"):
        PlannedTargetShips([[0.0, 0.0], [1.0, 1.0]], [0.0, 0.0], [1.0, 1.0], [10.0, 10.0],
                           [2.0, 2.0], behaviours=["none", "bogus"])
    with pytest.raises(ConfigError, match="target ship 0: behaviour 'nosuch.module:X' needs"):
        PlannedTargetShips([[0.0, 0.0]], [0.0], [1.0], [10.0], [2.0],
                           behaviours=["nosuch.module:X"])


class Hooked(Fixed):
    """A planner class made per ship by ``for_target_ship(info)``."""

    @classmethod
    def for_target_ship(cls, info):
        p = cls()
        p.info = info
        return p


def test_for_target_ship_gets_the_ship_kinematics_and_its_leg():
    """info: look-ahead 5 L, turning radius max(2.5 L, U / 1 deg/s), the IMO speed-change
    limit, and leg() follows the track's legs."""
    track = (np.array([0.0, 100.0, 200.0]), np.array([[0.0, 0.0], [600.0, 0.0],
                                                      [600.0, 600.0]]))
    ships = PlannedTargetShips([[0.0, 0.0], [0.0, 0.0]], [0.0, 1.0], [0.0, 3.0], [60.0, 200.0],
                               [10.0, 30.0], tracks=[track, None],
                               behaviours=[f"{__name__}:Hooked"] * 2, config=ALWAYS)
    a, b = ships.planners[0].info, ships.planners[1].info
    assert (a.index, a.length, a.speed, a.lookahead) == (0, 60.0, 6.0, 300.0)
    assert a.turning_radius == pytest.approx(6.0 / math.radians(1.0))  # 343.8 m > 150 m
    assert b.turning_radius == 500.0  # 2.5 x 200 m > 3 / (1 deg/s) = 171.9 m
    assert a.max_acceleration == pytest.approx(36.0 / (30 * 60.0))
    assert b.max_acceleration == pytest.approx(9.0 / (30 * 200.0))
    _world(ships, own=VesselState(-9000.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert a.leg() == (0.0, 0.0, 0.0, 600.0)
    assert b.leg() == (0.0, 0.0, 1.0, math.inf)
    _run(ships, 150)
    x, y, c, ln = a.leg()
    assert (x, y, ln) == (600.0, 0.0, math.inf) and c == pytest.approx(math.pi / 2)


def test_sbmpc_target_predicts_with_the_target_kinematics():
    sbmpc = pytest.importorskip("colav.baselines.sbmpc")
    from colav.baselines.traffic import SBMPCTargetPlanner

    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [6.0], [150.0], [24.0], behaviours="sbmpc")
    p = ships.planners[0]
    if not isinstance(p, SBMPCTargetPlanner):  # SBMPCPlanner has its own for_target_ship
        pytest.skip("SBMPCPlanner.for_target_ship is used")
    c = p.config
    assert isinstance(p.inner, sbmpc.SBMPCPlanner)
    assert (c.lookahead, c.course_time_constant, c.turning_radius) == \
        (750.0, 30.0, 375.0)  # 5 L; T_chi; max(2.5 L, 6 m/s / (1 deg/s) = 343.8 m)
    assert c.top_speed == 6.0 and c.surge_time_constant == 60.0
    assert c.speed_factors == (1.0,)  # course offsets only: the speed cannot follow


def test_vo_target_chooses_courses_at_the_guidance_speed():
    vo = pytest.importorskip("colav.baselines.vo")
    if hasattr(vo.VOPlanner, "for_target_ship"):
        pytest.skip("VOPlanner.for_target_ship is used")
    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [6.0], [150.0], [24.0], behaviours="vo")
    p = ships.planners[0]
    assert isinstance(p, vo.VOPlanner)
    assert p.config.speed_count == 1 and p.config.apparent_cost == 0.0
    course, speed, _ = p.candidates(0.3, 6.0)
    assert np.all(speed == 6.0) and len(course) == len(p.offsets)


def test_plan_traffic_leaves_all_none_worlds_alone():
    ships = TargetShips([[100.0, 0.0]], [0.0], [1.0], [10.0], [2.0])
    w = World(path=Path([[0.0, 0.0], [100.0, 0.0]]), own=VesselState(0, 0, 0, 0, 0, 0),
              hull_length=12.55, hull_beam=2.9, ships=ships)
    assert plan_traffic(w, "none").ships is ships
    assert type(plan_traffic(w, [SPEC]).ships) is PlannedTargetShips
    assert w.ships.world is w


# -- the scenarios -----------------------------------------------------------------------------
_TWO = case_from_dict({
    "suite": "test", "id": "two", "source": "hand-made",
    "targets": [{"course": 180.0, "speed_ratio": 0.6, "meet_time": 1.0},
                {"course": 270.0, "speed_ratio": 0.8, "meet_time": 1.3}]})
"""Head-on and a starboard crosser (as tests/test_batch_rollout.py)."""


def test_case_per_ship_behaviours():
    """Ship 0 (head-on) planned, ship 1 scripted: ship 1 moves exactly as with no behaviour
    (the own ship holds course whatever the traffic does), ship 0 gives way to starboard."""
    pol, _ = resolve("hold_course")
    ref = record_episode(ColavEnv(**case_env_kwargs(_TWO)), pol, seed=0)
    env = ColavEnv(**case_env_kwargs(_TWO, ts_behaviour=[SPEC, "none"]))
    rec = record_episode(env, pol, seed=0)
    assert env.scenario.last_params["ts_behaviour"] == [SPEC, "none"]
    n = min(len(ref.t), len(rec.t))
    assert np.array_equal(rec.ship_pos[:n, 1], ref.ship_pos[:n, 1])
    assert not np.allclose(rec.ship_pos[:n, 0], ref.ship_pos[:n, 0])
    turn = np.degrees(wrap_angle(rec.ship_heading[:, 0] - rec.ship_heading[0, 0]))
    assert turn.max() > 20.0 and turn.min() > -1.0  # starboard only


def test_case_behaviour_errors_name_the_ship_and_the_valid_names():
    with pytest.raises(ConfigError, match=r"CaseConfig.ts_behaviour\[1\] \(target ship 1\) "
                                          r"must be one of 'none', 'rules', 'sbmpc', 'vo'"):
        ColavEnv(**case_env_kwargs(_TWO, ts_behaviour=["none", "bogus"]))
    with pytest.raises(ConfigError, match="lists 3 behaviours; case test/two has 2 target"):
        ColavEnv(**case_env_kwargs(_TWO, ts_behaviour=["none", "none", "none"]))
    with pytest.raises(ConfigError, match="EncounterConfig.ts_behaviour must be one of 'none', "
                                          "'colreg', 'rules'"):
        ColavEnv(**case_env_kwargs(find_case("thesis", "head_on"), ts_behaviour="bogus"))


def test_same_seed_same_episode_and_the_batched_core_equals_the_single_env():
    from test_batch_rollout import _equal, _single

    kw = case_env_kwargs(_TWO, course_variation=3.0, range_variation=0.3, ts_behaviour=SPEC)
    seeds = [0, 5]
    got = record_episodes(kw, "hold_course", seeds)
    ref = _single(kw, "hold_course", seeds)
    again = _single(kw, "hold_course", seeds)
    for a, b, c in zip(got, ref, again):
        _equal(a, b)
        _equal(b, c)
    # the planners acted: the targets left their no-action lines
    plain = _single(case_env_kwargs(_TWO, course_variation=3.0, range_variation=0.3),
                    "hold_course", seeds)
    for a, b in zip(got, plain):
        n = min(len(a.t), len(b.t))
        assert np.abs(a.ship_pos[:n] - b.ship_pos[:n]).max() > 50.0


def test_batched_core_with_a_planner_policy_own_ship():
    """A PlannerPolicy own ship among planned targets: record_episodes (one policy copy per
    member) equals record_episode."""
    from test_batch_rollout import _equal

    kw = case_env_kwargs(find_case("thesis", "head_on"), ts_behaviour=SPEC)
    pol = PlannerPolicy(GiveWay())
    got = record_episodes(kw, pol, [2, 3], max_steps=150)
    env = ColavEnv(**kw)
    for s, a in zip([2, 3], got):
        b = record_episode(env, pol, seed=s, max_steps=150, policy_name=a.meta["policy"])
        b.meta["scenario_params"] = dict(env.scenario.last_params)
        _equal(a, b)


def test_training_sea_mixed_traffic():
    """reactive_share 0 (default) keeps plain TargetShips; with a share the same seed gives the
    same sea (the behaviours are drawn after the layout) and the draw follows share and mix."""
    env0 = ColavEnv()
    env0.reset(seed=3)
    w0 = env0.world
    assert type(w0.ships) is TargetShips
    env = ColavEnv(traffic={"reactive_share": 0.5, "behaviour_mix": {"rules": 1.0}})
    try:
        import colav.baselines.rules  # noqa: F401
    except ImportError:
        with pytest.raises(ConfigError, match="behaviour 'rules' needs the planner"):
            env.reset(seed=3)
        return
    env.reset(seed=3)
    w = env.world
    assert isinstance(w.ships, PlannedTargetShips)
    assert np.array_equal(w.ships.p0, w0.ships.p0) and np.array_equal(w.circles.centers,
                                                                      w0.circles.centers)
    b = env.scenario.last_params["ts_behaviour"]
    assert set(b) <= {"none", "rules"} and 0 < b.count("rules") < len(b)


def test_draw_behaviours_follows_share_and_mix():
    rng = np.random.default_rng(0)
    b = draw_behaviours(rng, 20000, 0.3, {"rules": 1.0, "vo": 3.0})
    share = np.mean([x != "none" for x in b])
    vo = np.mean([x == "vo" for x in b if x != "none"])
    assert share == pytest.approx(0.3, abs=0.015) and vo == pytest.approx(0.75, abs=0.02)
    # a fixed consumption of the RNG: the next draw does not depend on the outcome
    r1, r2 = np.random.default_rng(1), np.random.default_rng(1)
    draw_behaviours(r1, 5, 0.0, {"rules": 1.0})
    draw_behaviours(r2, 5, 1.0, {"sbmpc": 1.0})
    assert r1.random() == r2.random()


@pytest.mark.parametrize("options,match", [
    ({"traffic": {"behaviour_mix": {"bogus": 1.0}}}, "TrafficConfig.behaviour_mix: unknown"),
    ({"traffic": {"reactive_share": 1.5}}, "TrafficConfig.reactive_share"),
    ({"scenario": "curriculum", "scenario_options": {"behaviour_mix": {"rules": 0.0}}},
     "CurriculumConfig.behaviour_mix must have non-negative weights"),
])
def test_mixed_traffic_options_are_checked(options, match):
    with pytest.raises(ConfigError, match=match):
        ColavEnv(**options)


def test_curriculum_mixed_traffic(monkeypatch):
    """The curriculum's reactive_share reaches the encounter episodes and the sea; unset, the
    curriculum's episodes are unchanged."""
    import colav.baselines.traffic as traffic

    monkeypatch.setitem(traffic.PLANNERS, "rules", SPEC)  # this file's planner as "rules"
    monkeypatch.setattr(traffic, "_FACTORIES", {})
    base = ColavEnv(scenario="curriculum")
    env = ColavEnv(scenario="curriculum", scenario_options={"reactive_share": 1.0})
    seen = set()
    for seed in range(12):
        base.reset(seed=seed)
        env.reset(seed=seed)
        comp = env.scenario.last_component
        assert comp == base.scenario.last_component
        assert np.array_equal(env.world.ships.p0, base.world.ships.p0)
        assert type(base.world.ships) is TargetShips
        assert isinstance(env.world.ships, PlannedTargetShips)
        assert set(env.world.ships.behaviours) == {"rules"}
        assert all(type(p) is GiveWay for p in env.world.ships.planners)
        seen.add(comp == "moving_obstacles")
    assert seen == {True, False}


# -- acceptance: crossing from port with a target that gives way -------------------------------
def _crossing_port(behaviour, seeds, policy="hold_course"):
    kw = case_env_kwargs(find_case("thesis", "crossing_port"), ts_behaviour=behaviour)
    return record_episodes(kw, policy, seeds)


def _stand_on_ok(rec):
    (v,) = judge_episode(rec, warn=False)
    assert not rec.outcome["collision"]
    assert v.situation == "crossing_stand_on"
    assert not v.hard_violation and v.compliant, (v.colreg_score, v.violations)
    return v


def test_crossing_port_with_a_give_way_target_hold_course_complies():
    """thesis crossing_port, the target giving way (this file's planner): a hold-course own
    ship stands on and complies in every episode; from the target's bridge it gave way by a
    starboard turn and passed astern."""
    for rec in _crossing_port(SPEC, range(5)):
        _stand_on_ok(rec)
        tv = target_verdicts(rec, 0)[0]
        assert tv.situation == "crossing_give_way"
        assert tv.course_change_direction == "starboard" and tv.crossed == "astern"


@pytest.mark.parametrize("behaviour", ["rules", "sbmpc"])
def test_crossing_port_with_colav_planners(behaviour):
    pytest.importorskip(f"colav.baselines.{behaviour}")
    for rec in _crossing_port(behaviour, range(10)):
        _stand_on_ok(rec)


# -- acceptance: two planner ships meet each other ---------------------------------------------
_MEETINGS = {
    "head_on": ("head_on", "head_on"),
    "crossing_starboard": ("crossing_give_way", "crossing_stand_on"),
    "overtaking": ("overtaking", "overtaken"),
}


def _two_ships(own_policy, behaviour, encounter, seeds):
    kw = case_env_kwargs(find_case("thesis", encounter), ts_behaviour=behaviour)
    out = []
    for rec in record_episodes(kw, own_policy, seeds):
        (v,) = judge_episode(rec, warn=False)
        (tv,) = target_verdicts(rec, 0)
        out.append((rec, v, tv))
    return out


@pytest.mark.parametrize("encounter", list(_MEETINGS))
def test_two_rule_ships_pass_clear_and_compliant(encounter):
    """The own ship and the target both steered by this file's planner: no collision, and both
    bridges' verdicts are compliant with the situations each should see."""
    for rec, v, tv in _two_ships(PlannerPolicy(GiveWay()), SPEC, encounter, [0, 1]):
        assert not rec.outcome["collision"]
        assert (v.situation, tv.situation) == _MEETINGS[encounter]
        assert v.compliant and not v.hard_violation, (v.colreg_score, v.violations)
        assert tv.compliant and not tv.hard_violation, (tv.colreg_score, tv.violations)


_COMPLY_BOTH = ("crossing_starboard", "crossing_port", "overtaking")
"""Where both bridges of a rules or VO pair comply (docs/baselines.md §5.4: in head-on the
200 m target's alteration, made after the own ship's, is not readily apparent)."""


@pytest.mark.parametrize("policy", ["rules", "vo"])
@pytest.mark.parametrize("encounter", [*_MEETINGS, "crossing_port"])
def test_two_colav_rule_planner_ships(policy, encounter):
    """Own ship and target both "rules" (or both "vo"): clear, the right situations on both
    bridges, the own ship compliant, and the target too where docs/baselines.md §5.4 says."""
    pytest.importorskip(f"colav.baselines.{policy}")
    situations = {**_MEETINGS, "crossing_port": ("crossing_stand_on", "crossing_give_way")}
    for rec, v, tv in _two_ships(policy, policy, encounter, [0]):
        assert not rec.outcome["collision"]
        assert not v.violations["near_miss"] and not tv.violations["near_miss"]
        assert (v.situation, tv.situation) == situations[encounter]
        assert v.compliant and not v.hard_violation, (v.colreg_score, v.violations)
        if encounter in _COMPLY_BOTH:
            assert tv.compliant and not tv.hard_violation, (tv.colreg_score, tv.violations)
        else:
            assert not tv.hard_violation


@pytest.mark.parametrize("encounter", list(_MEETINGS))
def test_two_sbmpc_ships_pass_clear(encounter):
    """Own ship SBMPCPolicy, target "sbmpc": no collision, no near miss, the situations each
    bridge should see."""
    sbmpc = pytest.importorskip("colav.baselines.sbmpc")
    for rec, v, tv in _two_ships(sbmpc.SBMPCPolicy(), "sbmpc", encounter, [0, 1]):
        assert not rec.outcome["collision"]
        assert (v.situation, tv.situation) == _MEETINGS[encounter]
        assert not v.violations["near_miss"] and not tv.violations["near_miss"]


@pytest.mark.parametrize("encounter", [*_MEETINGS, "crossing_port"])
def test_two_sbmpc_ships_comply(encounter):
    """Own ship SBMPCPolicy, target "sbmpc", both with the COLREG role layer
    (SBMPCConfig.colreg_roles): both bridges compliant with no hard violation -- in head-on
    both make an apparent starboard alteration (rule 14), the give-way ship passes astern of
    the starboard crosser without a port turn (15), the stand-on ship keeps course and speed
    and turns no port (17), the overtaker acts early (13). docs/baselines.md §5.4."""
    sbmpc = pytest.importorskip("colav.baselines.sbmpc")
    situations = {**_MEETINGS, "crossing_port": ("crossing_stand_on", "crossing_give_way")}
    for rec, v, tv in _two_ships(sbmpc.SBMPCPolicy(), "sbmpc", encounter, [0, 1]):
        assert (v.situation, tv.situation) == situations[encounter]
        assert v.compliant and not v.hard_violation, (v.colreg_score, v.violations)
        assert tv.compliant and not tv.hard_violation, (tv.colreg_score, tv.violations)
