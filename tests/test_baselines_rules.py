"""The COLREG rule state machine: roles latched from the own bridge, the computed give-way
alteration (hand-worked), stand-on until rule 17(a)(ii), no port turn (17(c)), slowing where
no starboard turn clears, mirror tests of the asymmetric rules, and episodes on the real
dynamics judged by the judge."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_baselines_vo import (
    _crossing,
    _mirror,
    _own,
    _traffic,
    check_config_docs,
    check_starboard_episode,
)

from colav.baselines import ShipState, Traffic
from colav.baselines.rules import (
    AVOID,
    WATCH,
    RulesConfig,
    RulesPlanner,
    RulesPolicy,
    crosses_ahead,
)
from colav.colregs import encounters as enc
from colav.config import ConfigError


def _alteration(cmd):
    return math.degrees(cmd.course) if not cmd.relative else 0.0


@pytest.mark.parametrize("rng, expected", [(1500.0, 30.0), (1000.0, 42.0)])
def test_head_on_alteration_is_computed(rng, expected):
    """Head-on, a 200 m ship at 10 m/s: the hull-to-hull passing distance 250 m needs a centre
    DCPA of 250 + (12.55 + 200) / 2 = 356.3 m = rng sin(delta / 2) (the relative velocity turns
    by half the alteration): 27.5 deg at 1500 m -> the rule-8(b) minimum 30 deg; 41.75 deg at
    1000 m -> 42 deg on the 2-deg grid. Full speed, starboard."""
    d = 250.0 + (12.55 + 200.0) / 2
    need = 2 * math.degrees(math.asin(d / rng))
    assert need == pytest.approx({1500.0: 27.48, 1000.0: 41.75}[rng], abs=0.01)
    tr = _traffic((rng, 0.0, 180.0, 10.0, 200.0, 32.0))
    cmd = RulesPlanner().plan(0.0, _own(), tr, 0.0, 10.0)
    assert cmd.info["roles"] == [enc.HEAD_ON] and cmd.info["modes"] == [AVOID]
    assert not cmd.relative
    assert _alteration(cmd) == pytest.approx(expected)
    assert cmd.speed == pytest.approx(10.0)


def test_role_is_latched_from_the_own_bridge():
    """The same two ships from either bridge: the ship with the other on its starboard side
    gives way, the other stands on; each keeps its role when the geometry changes (here: the
    crosser has crossed ahead and would now be classified otherwise)."""
    tr = _crossing(45.0, 1400.0, 100.0)
    own = _own()
    me = RulesPlanner()
    me.plan(0.0, own, tr, 0.0, 10.0)
    assert me.roles == [enc.CROSSING_GIVE_WAY]
    other = ShipState(float(tr.position[0, 0]), float(tr.position[0, 1]),
                      float(tr.heading[0]), float(np.hypot(*tr.velocity[0])), 150.0, 24.0)
    them = RulesPlanner()
    them.plan(0.0, other, Traffic(own.position[None], own.velocity[None], np.array([12.55]),
                                  np.array([2.9])), other.course, other.speed)
    assert them.roles == [enc.CROSSING_STAND_ON]
    ahead = _traffic((900.0, -300.0, 180.0 + 45.0, 10.0, 150.0, 24.0))
    me.plan(1.0, _own(x=0.0), ahead, 0.0, 10.0)
    assert me.roles == [enc.CROSSING_GIVE_WAY]
    # a ship beyond the detection range (3 km) has no role yet; within it, a role but no
    # give-way action until within the action range (1.5 km)
    fresh = RulesPlanner()
    cmd = fresh.plan(0.0, own, _crossing(45.0, 3100.0, 220.0), 0.0, 10.0)
    assert fresh.roles == [None] and cmd.relative
    cmd = fresh.plan(1.0, own, _crossing(45.0, 2000.0, 140.0), 0.0, 10.0)
    assert fresh.roles == [enc.CROSSING_GIVE_WAY] and fresh.modes == [WATCH] and cmd.relative
    fresh.plan(2.0, own, _crossing(45.0, 1450.0, 100.0), 0.0, 10.0)
    assert fresh.modes == [AVOID]


def test_stand_on_keeps_course_until_the_give_way_vessel_fails():
    """A port crosser on a collision course: course and speed kept (the guidance, relative 0 /
    1) at 1400 m and at 1050 m; at 990 m, with the passing distance still below 200 m, the
    planner acts (rule 17(a)(ii)) -- to starboard. A crosser that has given way (passing
    400 m clear at 990 m) is stood on for."""
    p = RulesPlanner()
    for t, (rng, tm) in enumerate(((1400.0, 100.0), (1050.0, 75.0))):
        cmd = p.plan(float(t), _own(), _mirror(_crossing(45.0, rng, tm)), 0.0, 10.0)
        assert p.roles == [enc.CROSSING_STAND_ON] and p.modes == [WATCH]
        assert cmd.relative and (cmd.course, cmd.speed) == (0.0, 1.0)
    act = p.plan(2.0, _own(), _mirror(_crossing(45.0, 990.0, 70.0)), 0.0, 10.0)
    assert p.modes == [AVOID] and not act.relative and _alteration(act) > 0.0
    q = RulesPlanner()
    gave_way = _mirror(_crossing(45.0, 990.0, 70.0))
    gave_way = Traffic(gave_way.position + np.array([0.0, -400.0]), gave_way.velocity,
                       gave_way.length, gave_way.beam)
    q.plan(0.0, _own(), gave_way, 0.0, 10.0)
    assert q.roles == [enc.CROSSING_STAND_ON]
    cmd = q.plan(1.0, _own(), gave_way, 0.0, 10.0)
    assert q.modes == [WATCH] and cmd.relative


@pytest.mark.parametrize("bearing", [-20.0, -45.0, -70.0, -100.0])
def test_rule_17c_never_a_port_turn_towards_a_port_side_ship(bearing):
    """In extremis with a port crosser at several bearings, the alteration is never to port
    (the course commanded is at or to starboard of the course held)."""
    rng = 800.0
    tr = _crossing(-bearing, rng, rng / 14.0)
    tr = _mirror(tr)
    p = RulesPlanner()
    cmd = p.plan(0.0, _own(), tr, 0.0, 10.0)
    assert p.roles[0] in (enc.CROSSING_STAND_ON, enc.NONE)
    if p.modes == [AVOID]:
        assert not cmd.relative and _alteration(cmd) >= 0.0


def test_slows_down_where_no_starboard_turn_clears():
    """A 100 m ship crossing from 45 deg to starboard 400 m away on a collision course
    (meeting in 33 s): every full-speed alteration of 30-90 deg to starboard leaves a
    predicted hull passing distance below 250 m or crosses its bow (checked here in closed
    form), so the planner cuts the speed; its choice clears and passes astern."""
    tr = _crossing(45.0, 400.0, 400.0 / 12.0, length=100.0, beam=16.0)
    p0, v_ts = tr.position[0], tr.velocity[0]
    half = (12.55 + 100.0) / 2
    for deg in range(30, 91, 2):
        v = 10.0 * np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
        w = v_ts - v
        t = -float(p0 @ w) / float(w @ w)
        clear = t <= 0 or np.hypot(*(p0 + w * t)) - half >= 250.0
        assert not clear or bool(crosses_ahead(p0, -w, tr.heading[0]))
    p = RulesPlanner()
    cmd = p.plan(0.0, _own(), tr, 0.0, 10.0)
    assert p.roles == [enc.CROSSING_GIVE_WAY]
    assert cmd.speed < 10.0 and _alteration(cmd) >= 0.0 and cmd.info["clears"]
    v = cmd.speed * np.array([math.cos(cmd.course), math.sin(cmd.course)])
    assert not crosses_ahead(p0, v - v_ts, tr.heading[0])


def test_crosses_ahead_closed_form():
    """The own ship at the origin going north at 10 m/s; a ship at (1000, 1500) m going west
    at 10 m/s: own crosses its course line (x = 1000) at t = 100 s, when the ship is at
    y = 500, so the own ship (y = 0) is 500 m ahead of its bow (west of it); a ship starting at
    (1000, 700) is then at y = -300: the own ship crosses 300 m astern. A ship on a parallel
    course is never crossed."""
    v_own = np.array([10.0, 0.0])
    v_ts = np.array([0.0, -10.0])
    west = math.radians(270.0)
    assert crosses_ahead(np.array([1000.0, 1500.0]), v_own - v_ts, west)
    assert not crosses_ahead(np.array([1000.0, 700.0]), v_own - v_ts, west)
    assert not crosses_ahead(np.array([500.0, 300.0]), v_own - np.array([5.0, 0.0]), 0.0)


def test_mirror_head_on_turns_to_starboard_both_ways():
    """Rule 14 breaks the mirror: a head-on ship 30 m to starboard of the own course, and its
    mirror 30 m to port, are both passed with a starboard alteration of the same size."""
    tr = _traffic((1400.0, 30.0, 180.0, 8.0, 150.0, 24.0))
    a = RulesPlanner().plan(0.0, _own(), tr, 0.0, 10.0)
    b = RulesPlanner().plan(0.0, _own(), _mirror(tr), 0.0, 10.0)
    assert _alteration(a) >= 30.0 - 1e-9 and _alteration(b) >= 30.0 - 1e-9


def test_mirror_crossing_give_way_versus_stand_on_and_symmetric_overtaken():
    """Rules 15/17 break the mirror: the starboard crosser is given way to (a starboard
    alteration), its mirror is stood on for (guidance kept). Where the rules are symmetric the
    choice is mirrored: an overtaking ship coming up 5 deg either side of dead astern is
    stood on for in both scenes (no action either way)."""
    tr = _crossing(45.0, 1400.0, 100.0)
    give = RulesPlanner().plan(0.0, _own(), tr, 0.0, 10.0)
    stand = RulesPlanner().plan(0.0, _own(), _mirror(tr), 0.0, 10.0)
    assert _alteration(give) >= 30.0 - 1e-9 or give.speed <= 5.0
    assert stand.relative and (stand.course, stand.speed) == (0.0, 1.0)
    b = math.radians(175.0)
    astern = _traffic((1200.0 * math.cos(b), 1200.0 * math.sin(b), 0.0, 14.0, 150.0, 24.0))
    for scene in (astern, _mirror(astern)):
        p = RulesPlanner()
        cmd = p.plan(0.0, _own(), scene, 0.0, 10.0)
        assert p.roles == [enc.OVERTAKEN]
        assert cmd.relative and (cmd.course, cmd.speed) == (0.0, 1.0)


def test_multiple_vessels_give_way_dominates_with_one_starboard_turn():
    """A starboard crosser (give way) and a port crosser (stand on) at once: one starboard
    alteration, made for the give-way duty, that also keeps the port crosser clear."""
    tr1 = _crossing(45.0, 1400.0, 100.0)
    tr2 = _mirror(_crossing(50.0, 1450.0, 105.0))
    tr = Traffic(np.vstack([tr1.position, tr2.position]), np.vstack([tr1.velocity,
                                                                     tr2.velocity]),
                 np.array([150.0, 150.0]), np.array([24.0, 24.0]))
    p = RulesPlanner()
    cmd = p.plan(0.0, _own(), tr, 0.0, 10.0)
    assert p.roles == [enc.CROSSING_GIVE_WAY, enc.CROSSING_STAND_ON]
    assert p.modes == [AVOID, WATCH]
    assert _alteration(cmd) >= 30.0 - 1e-9 or cmd.speed <= 5.0
    assert cmd.info["clears"]


def test_no_port_turn_back_to_the_guidance_while_a_port_crosser_approaches():
    """Rule 17(c) on the return: after a starboard alteration the guidance points back to
    port, but a port-side crosser latched while the own ship steered 000 deg still approaches,
    so the planner holds 000 deg instead; once that ship is past (TCPA < 0 and the range 50 m
    beyond its smallest), the guidance is followed."""
    p = RulesPlanner()
    port_crosser = _mirror(_crossing(60.0, 2500.0, 190.0))
    p.plan(0.0, _own(), port_crosser, 0.0, 10.0)
    assert p.roles == [enc.CROSSING_STAND_ON] and p.modes == [WATCH]
    back = math.radians(-40.0)                 # the LOS after an earlier starboard detour
    moved = Traffic(port_crosser.position + 50.0 * port_crosser.velocity, port_crosser.velocity,
                    port_crosser.length, port_crosser.beam)
    cmd = p.plan(50.0, _own(course_deg=10.0, x=500.0, y=150.0), moved, back, 10.0)
    assert not cmd.relative and cmd.course == pytest.approx(0.0)
    past = Traffic(np.array([[-600.0, 2000.0]]), port_crosser.velocity, port_crosser.length,
                   port_crosser.beam)          # behind, opening, beyond its closest range
    cmd = p.plan(60.0, _own(), past, back, 10.0)
    assert cmd.relative and (cmd.course, cmd.speed) == (0.0, 1.0)


def test_alteration_is_held_then_resumed_once_past_and_clear():
    """Held: a later plan in the same encounter never takes back the alteration. Resumed: a
    ship that is past (opening on the current and held course) and clear of the guidance ends
    the duty, and the guidance is followed again."""
    p = RulesPlanner()
    first = p.plan(0.0, _own(), _traffic((1500.0, 0.0, 180.0, 10.0, 200.0, 32.0)), 0.0, 10.0)
    later = p.plan(1.0, _own(course_deg=30.0, x=10.0, y=5.0),
                   _traffic((1490.0, 0.0, 180.0, 10.0, 200.0, 32.0)), 0.0, 10.0)
    assert _alteration(later) >= _alteration(first) - 1e-9
    past = _traffic((-600.0, -400.0, 180.0, 10.0, 200.0, 32.0))
    cmd = p.plan(2.0, _own(course_deg=30.0), past, 0.0, 10.0)
    assert p.modes == [WATCH] and cmd.relative and (cmd.course, cmd.speed) == (0.0, 1.0)


def test_config_fields_have_unit_and_source_and_bad_values_name_the_field():
    check_config_docs(RulesConfig)
    with pytest.raises(ConfigError, match="RulesConfig.speed_factors"):
        RulesConfig(speed_factors=(0.5, 1.0))
    with pytest.raises(ConfigError, match="RulesConfig.max_alteration"):
        RulesConfig(max_alteration=10.0)


@pytest.mark.parametrize("case_id", ["head_on", "crossing_starboard"])
def test_episode_on_the_real_dynamics_turns_to_starboard(case_id):
    check_starboard_episode(RulesPolicy(), case_id)
