"""The velocity-obstacle planner (Kuwata et al. 2014): hand-worked VO membership and passing
sides, the hand-worked choice in a head-on scene, hysteresis of the label, mirror tests (and
the rules that break the mirror), and episodes on the real dynamics judged by the judge."""

from __future__ import annotations

import ast
import dataclasses
import inspect
import math
import re

import numpy as np
import pytest

from colav.baselines import ShipState, Traffic
from colav.baselines.vo import (
    VOConfig,
    VOPlanner,
    VOPolicy,
    in_velocity_obstacle,
    kuwata_situation,
    passing_side,
)
from colav.colregs import encounters as enc
from colav.config import ConfigError


def _heading_velocity(deg, speed=10.0):
    r = math.radians(deg)
    return np.array([speed * math.cos(r), speed * math.sin(r)])


def _member(rel, v_own, v_ts, half_length, radius, horizon=1000.0, axis=(1.0, 0.0)):
    w = (np.asarray(v_own, float) - np.asarray(v_ts, float))[None, None, :]
    return bool(in_velocity_obstacle(np.asarray([rel], float), w, np.asarray([axis], float),
                                     np.array([half_length], float), np.array([radius], float),
                                     horizon)[0, 0])


def test_vo_cone_of_a_point_target_by_hand():
    """A still target 1000 m dead ahead, radius 100 m: the cone's half angle is
    asin(100/1000) = 5.739 deg, so a course of 5.5 deg is inside and 6.0 deg outside; a
    horizon of 50 s (a 500 m ray) puts even a course straight at it outside."""
    rel = (-1000.0, 0.0)                      # p_OS - p_TS
    assert _member(rel, _heading_velocity(5.5), (0, 0), 0.0, 100.0)
    assert not _member(rel, _heading_velocity(6.0), (0, 0), 0.0, 100.0)
    assert _member(rel, _heading_velocity(-5.5), (0, 0), 0.0, 100.0)
    assert not _member(rel, _heading_velocity(180.0), (0, 0), 0.0, 100.0)
    assert not _member(rel, _heading_velocity(0.0), (0, 0), 0.0, 100.0, horizon=50.0)
    assert _member(rel, _heading_velocity(0.0), (0, 0), 0.0, 100.0, horizon=95.0)


def test_vo_uses_the_relative_velocity():
    """A target 500 m north and 500 m east sailing west at 10 m/s, own ship north at 10 m/s:
    the relative velocity (10, 10) m/s runs straight through the target (inside), although the
    absolute velocity passes its present position 500 m clear (the colav-simulator port's
    defect). Course 10 deg: relative line 500 |w_N - w_E| / |w| = 61.6 m from the centre
    (inside 100 m); course 30 deg: 183.0 m (outside)."""
    rel, v_ts = (-500.0, -500.0), (0.0, -10.0)
    assert _member(rel, _heading_velocity(0.0), v_ts, 0.0, 100.0)
    assert not _member(rel, _heading_velocity(0.0), (0.0, 0.0), 0.0, 100.0)
    for deg, dist in ((10.0, 61.6), (30.0, 183.0)):
        w = _heading_velocity(deg) - np.array(v_ts)
        assert 500.0 * abs(w[0] - w[1]) / np.hypot(*w) == pytest.approx(dist, abs=0.05)
        assert _member(rel, _heading_velocity(deg), v_ts, 0.0, 100.0) == (dist <= 100.0)


def test_vo_capsule_of_a_long_hull_by_hand():
    """A still target 1000 m ahead lying across the own course (axis east, +-100 m) with
    radius 50 m: a course of 5 deg crosses its centreline (y = 1000 tan 5 = 87.5 m < 100 m);
    8 deg misses it but passes the starboard end (1000, 100) at |1000 sin 8 - 100 cos 8| =
    40.2 m (inside); 9 deg at 57.7 m (outside)."""
    rel, axis = (-1000.0, 0.0), (0.0, 1.0)
    for deg, inside in ((5.0, True), (8.0, True), (9.0, False), (-8.0, True), (-9.0, False)):
        r = math.radians(abs(deg))
        if abs(1000.0 * math.tan(r)) > 100.0:
            assert (abs(1000.0 * math.sin(r) - 100.0 * math.cos(r)) <= 50.0) == inside
        assert _member(rel, _heading_velocity(deg), (0, 0), 100.0, 50.0, axis=axis) == inside


def test_passing_sides_by_hand():
    """Kuwata's V1/V3 for a still target 1000 m ahead: course +10 deg passes east of it (the
    target on the own port side: not V1), -10 deg passes west (target to starboard: V1),
    180 deg moves away (V3)."""
    rel = np.array([-1000.0, 0.0])
    for deg, v3, v1 in ((10.0, False, False), (-10.0, False, True), (180.0, True, False)):
        got = passing_side(rel, _heading_velocity(deg))
        assert (bool(got[0]), bool(got[1])) == (v3, v1)


def test_situation_labels():
    c = VOConfig()
    assert kuwata_situation(1.0, -1.0, 180.0, 10.0, c) == enc.HEAD_ON
    assert kuwata_situation(40.0, -60.0, -100.0, 10.0, c) == enc.CROSSING_GIVE_WAY
    assert kuwata_situation(-40.0, 60.0, 100.0, 10.0, c) == enc.CROSSING_STAND_ON
    assert kuwata_situation(170.0, 10.0, 0.0, 14.0, c) == enc.OVERTAKEN
    assert kuwata_situation(10.0, 170.0, 0.0, 4.0, c) == enc.OVERTAKING
    assert kuwata_situation(10.0, 170.0, 0.0, 0.1, c) == "static"


def _own(course_deg=0.0, speed=10.0, x=0.0, y=0.0):
    """The colav own ship (12.55 x 2.9 m) at (x, y) [m] on ``course_deg`` at ``speed``."""
    return ShipState(x, y, math.radians(course_deg), speed)


def _traffic(*ships):
    """ships: (x, y, course [deg], speed, length, beam)."""
    a = np.array(ships, float)
    vel = a[:, 3:4] * np.stack([np.cos(np.radians(a[:, 2])), np.sin(np.radians(a[:, 2]))], -1)
    return Traffic(a[:, :2].copy(), vel, a[:, 4].copy(), a[:, 5].copy())


def _mirror(tr: Traffic) -> Traffic:
    f = np.array([1.0, -1.0])
    return Traffic(tr.position * f, tr.velocity * f, tr.length, tr.beam)


def test_head_on_choice_by_hand():
    """Head-on, 1500 m, a 200 x 32 m ship at 10 m/s: the capsule's near end (1400 m) with
    R = 200 + 16 + 6.275 = 222.275 m bounds the relative course at asin(R / 1400) = 9.135 deg,
    i.e. an own course of 18.27 deg (the relative velocity turns by half the own alteration).
    Without rule 8(b) the planner takes the first candidate outside, 20 deg at full speed
    (17.5 deg is inside; port turns are V1); with it, 30 deg (readily apparent)."""
    traffic = _traffic((1500.0, 0.0, 180.0, 10.0, 200.0, 32.0))
    r = 200.0 + 16.0 + 12.55 / 2
    assert 2 * math.degrees(math.asin(r / 1400.0)) == pytest.approx(18.27, abs=0.01)
    plain = VOPlanner(VOConfig(apparent_cost=0.0)).plan(0.0, _own(), traffic, 0.0, 10.0)
    assert not plain.relative
    assert math.degrees(plain.course) == pytest.approx(20.0)
    assert plain.speed == pytest.approx(10.0)
    assert plain.info["labels"] == {0: "HO"}
    apparent = VOPlanner().plan(0.0, _own(), traffic, 0.0, 10.0)
    assert math.degrees(apparent.course) == pytest.approx(30.0)
    assert apparent.speed == pytest.approx(10.0)


def test_no_relevant_ship_keeps_the_guidance():
    """A ship passing 1 km abeam is not relevant: the guidance is followed (relative 0, 1)."""
    traffic = _traffic((500.0, 1000.0, 0.0, 5.0, 100.0, 16.0))
    cmd = VOPlanner().plan(0.0, _own(), traffic, 0.0, 10.0)
    assert cmd.relative and cmd.course == 0.0 and cmd.speed == 1.0


def test_mirror_symmetric_scene_gives_the_mirrored_choice():
    """A still obstacle (no COLREG) 800 m ahead, 3 deg to starboard: the planner turns away
    from it; the mirrored scene gives the mirrored course at the same speed. The same for a
    head-on ship with the COLREG terms off (colregs and apparent costs 0)."""
    still = _traffic((800.0 * math.cos(math.radians(3)), 800.0 * math.sin(math.radians(3)),
                      0.0, 0.0, 60.0, 10.0))
    head_on = _traffic((1400.0, 40.0, 180.0, 8.0, 150.0, 24.0))
    no_rules = VOConfig(colregs_cost=0.0, apparent_cost=0.0)
    for traffic, cfg in ((still, VOConfig()), (head_on, no_rules)):
        a = VOPlanner(cfg).plan(0.0, _own(), traffic, 0.0, 10.0)
        b = VOPlanner(cfg).plan(0.0, _own(), _mirror(traffic), 0.0, 10.0)
        assert not a.relative and abs(a.course) > 0.0
        assert b.course == pytest.approx(-a.course, abs=1e-12)
        assert b.speed == pytest.approx(a.speed)
    # turning away from the obstacle: it lies to starboard, so the turn is to port
    assert VOPlanner().plan(0.0, _own(), still, 0.0, 10.0).course < 0.0


def test_mirror_head_on_turns_to_starboard_both_ways():
    """Rule 14 breaks the mirror: the same head-on ship 40 m to starboard of the own course,
    or mirrored 40 m to port, is passed with a starboard turn."""
    traffic = _traffic((1400.0, 40.0, 180.0, 8.0, 150.0, 24.0))
    for tr in (traffic, _mirror(traffic)):
        cmd = VOPlanner().plan(0.0, _own(), tr, 0.0, 10.0)
        assert cmd.info["labels"] == {0: "HO"}
        assert math.degrees(cmd.course) >= 30.0 - 1e-9


def _crossing(bearing_deg, rng, meet_time, length=150.0, beam=24.0):
    """A ship on a collision course meeting the own ship (north at 10 m/s) at (10 t_m, 0):
    it starts at (rng cos b, rng sin b) [m]; returns the traffic."""
    b = math.radians(bearing_deg)
    p = np.array([rng * math.cos(b), rng * math.sin(b)])
    meet = np.array([10.0 * meet_time, 0.0])
    v = (meet - p) / meet_time
    course = math.degrees(math.atan2(v[1], v[0]))
    return _traffic((p[0], p[1], course, float(np.hypot(*v)), length, beam))


def test_mirror_crossing_give_way_versus_stand_on():
    """Rules 15 and 17 break the mirror: a crosser on a collision course from 45 deg to
    starboard is given way to (an apparent starboard turn that passes astern, not V1); the
    mirrored crosser from port is stood on for (the guidance is kept) until within
    ``stand_on_range`` with the passing distance still below ``stand_on_dcpa``; then the
    planner acts without a port alteration (rule 17(c))."""
    far = _crossing(45.0, 1400.0, 100.0)
    give = VOPlanner().plan(0.0, _own(), far, 0.0, 10.0)
    assert give.info["labels"] == {0: "CR_SS"}
    assert not give.relative and (math.degrees(give.course) >= 30.0 - 1e-9
                                  or give.speed <= 5.0 + 1e-9)
    w = np.array([math.cos(give.course), math.sin(give.course)]) * give.speed - far.velocity[0]
    assert not passing_side(-far.position[0], w)[1]
    stand = VOPlanner().plan(0.0, _own(), _mirror(far), 0.0, 10.0)
    assert stand.relative and stand.course == 0.0 and stand.speed == 1.0
    assert stand.info["labels"] == {0: "CR_PS"}
    close = _mirror(_crossing(45.0, 950.0, 67.0))
    act = VOPlanner().plan(0.0, _own(), close, 0.0, 10.0)
    assert not act.relative and act.course >= 0.0


def test_label_hysteresis_keeps_a_crossing_ship_a_crossing_ship():
    """A starboard crosser, once labelled CR_SS, keeps the label while within the detection
    range even where a fresh classification would differ (here the geometry of an
    overtaking), and is labelled afresh only ``label_memory`` seconds after it was last
    seen."""
    planner = VOPlanner()
    first = planner.plan(0.0, _own(), _crossing(45.0, 1400.0, 100.0), 0.0, 10.0)
    assert first.info["labels"] == {0: "CR_SS"}
    behind = _traffic((600.0, 0.0, 0.0, 4.0, 150.0, 24.0))   # slower ship dead ahead
    assert kuwata_situation(0.0, 180.0, 0.0, 4.0, planner.config) == enc.OVERTAKING
    assert planner.plan(1.0, _own(), behind, 0.0, 10.0).info["labels"] == {0: "CR_SS"}
    gone = _traffic((600.0, 3000.0, 0.0, 4.0, 150.0, 24.0))
    planner.plan(2.0, _own(), gone, 0.0, 10.0)
    assert planner.plan(40.0, _own(), behind, 0.0, 10.0).info["labels"] == {0: "OT_ing"}


def test_plan_is_deterministic_and_reset_forgets():
    tr = _crossing(45.0, 1400.0, 100.0)
    p = VOPlanner()
    a = p.plan(0.0, _own(), tr, 0.0, 10.0)
    p.reset()
    b = p.plan(0.0, _own(), tr, 0.0, 10.0)
    assert (a.course, a.speed, a.relative) == (b.course, b.speed, b.relative)


def check_config_docs(cls):
    """Every field of the config ``cls`` has a docstring with a [unit] and a Source."""
    body = ast.parse(inspect.getsource(cls)).body[0].body
    docs = {n.target.id: x.value.value for n, x in zip(body, body[1:])
            if isinstance(n, ast.AnnAssign) and isinstance(x, ast.Expr)}
    for f in dataclasses.fields(cls):
        assert re.search(r"\[[^\]]+\]", docs[f.name]) and "Source" in docs[f.name], f.name


def test_config_fields_have_unit_and_source_and_bad_values_name_the_field():
    check_config_docs(VOConfig)
    with pytest.raises(ConfigError, match="VOConfig.heading_step"):
        VOConfig(heading_step=0.0)
    with pytest.raises(ConfigError, match="VOConfig.overtaking_angle"):
        VOConfig(overtaking_angle=45.0)
    with pytest.raises(ConfigError, match="VOConfig.classifier"):
        VOConfig(classifier="judge")


def check_starboard_episode(policy, case_id):
    """Thesis ``case_id`` run by ``policy`` on the real dynamics: no collision, and the judge
    sees a starboard alteration and a compliant encounter."""
    from colav.colregs.judge import judge_episode
    from colav.evaluation.rollout import record_episode
    from colav.suites import find_case, make_case_env

    env = make_case_env(find_case("thesis", case_id))
    rec = record_episode(env, policy, seed=0)
    (v,) = judge_episode(rec)
    assert not v.violations["collision"]
    assert v.course_change_direction == "starboard"
    assert v.compliant


@pytest.mark.parametrize("case_id", ["head_on", "crossing_starboard"])
def test_episode_on_the_real_dynamics_turns_to_starboard(case_id):
    check_starboard_episode(VOPolicy(), case_id)
