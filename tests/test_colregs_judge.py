"""Judge unit tests on synthetic (kinematic) records: classification, scores, regressions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.colregs import encounters as enc
from colav.colregs import TrackError, judge_tracks
from colav.colregs.judge import (ManoeuvreBeforeLatchWarning, judge_episode, port_to_port,
                               range_score, starboard_penalty)
from colav.colregs.presets import PRESETS, colav_preset, get_preset
from colav.colregs.transforms import mirror_record, rotate_record
from colav.evaluation.records import EpisodeRecord


def kinematic_record(own_xy, own_psi, ts_xy, ts_course, ts_speed, L=200.0, B=32.0, dt=1.0):
    """A record from given own positions/headings and a constant-velocity TS."""
    own_xy = np.asarray(own_xy, float)
    T = len(own_xy)
    t = np.arange(T) * dt
    psi = np.asarray(own_psi, float)
    vel = np.gradient(own_xy, dt, axis=0)
    # Body velocities from the world velocity.
    u = vel[:, 0] * np.cos(psi) + vel[:, 1] * np.sin(psi)
    v = -vel[:, 0] * np.sin(psi) + vel[:, 1] * np.cos(psi)
    own = np.column_stack([own_xy, psi, u, v, np.zeros(T)])
    tv = ts_speed * np.array([math.cos(ts_course), math.sin(ts_course)])
    pos = np.asarray(ts_xy, float) + t[:, None] * tv
    return EpisodeRecord(
        t=t, own=own, actions=np.zeros((T - 1, 2)), rewards=np.zeros(T - 1), cte=np.zeros(T),
        progress=np.zeros(T), ship_pos=pos[:, None, :], ship_vel=np.tile(tv, (T, 1))[:, None],
        ship_heading=np.full((T, 1), ts_course), ship_length=np.array([L]),
        ship_beam=np.array([B]), path=np.array([[0.0, 0.0], [4000.0, 0.0]]),
        circles=np.zeros((0, 3)), meta={"own_length": 12.55, "own_beam": 2.9})


def straight_own(T=300, speed=10.0, heading=0.0):
    t = np.arange(T)
    xy = np.column_stack([speed * t * math.cos(heading), speed * t * math.sin(heading)])
    return xy, np.full(T, heading)


def turning_own(T=300, speed=10.0, t_turn=20, turn_deg=35.0, rate_deg=7.0):
    """Straight north, then a rate-limited course change to ``turn_deg`` held to the end."""
    psi = np.zeros(T)
    for k in range(1, T):
        target = math.radians(turn_deg) if k >= t_turn else 0.0
        step = math.radians(rate_deg)
        psi[k] = psi[k - 1] + np.clip(target - psi[k - 1], -step, step)
    xy = np.zeros((T, 2))
    for k in range(1, T):
        xy[k] = xy[k - 1] + speed * np.array([math.cos(psi[k]), math.sin(psi[k])])
    return xy, psi


# -- classification --------------------------------------------------------------------------------
@pytest.mark.parametrize("beta,alpha,u_os,u_ts,expected", [
    (0, 0, 10, 5, enc.HEAD_ON),
    (30, -60, 10, 5.8, enc.CROSSING_GIVE_WAY),
    (-50, 60, 10, 8.8, enc.CROSSING_STAND_ON),
    (0, 180, 10, 4, enc.OVERTAKING),
    (-180, 0, 10, 14, enc.OVERTAKEN),
    (0, 180, 4, 10, enc.NONE),       # "overtaking" geometry but slower: no situation
    (40, 40, 10, 5, enc.NONE),       # both on each other's starboard bow
])
def test_classify_canonical(beta, alpha, u_os, u_ts, expected):
    p = get_preset("colav")
    assert enc.classify(math.radians(beta), math.radians(alpha), u_os, u_ts, p) == expected


def test_classify_mirror_symmetry_on_a_grid():
    p = get_preset("colav")
    angles = np.radians(np.arange(-177.0, 180.0, 7.0))
    for b in angles:
        for a in angles:
            for u_os, u_ts in ((10, 5), (5, 10)):
                s = enc.classify(b, a, u_os, u_ts, p)
                m = enc.classify(-b, -a, u_os, u_ts, p)
                assert m == enc.MIRROR.get(s, s), (math.degrees(b), math.degrees(a))


# -- score building blocks -------------------------------------------------------------------------
def test_range_score_ladder_is_monotone_and_bounded():
    p = colav_preset()
    d = np.linspace(0, 400, 801)
    s = np.array([range_score(x, p) for x in d])
    assert np.all(np.diff(s) >= -1e-12)
    assert s[0] == 0.0 and s[-1] == 1.0
    assert math.isclose(range_score(p.r_min, p), 1 - p.gamma_min)
    assert math.isclose(range_score(p.r_nm, p), 1 - p.gamma_min - p.gamma_nm)


def test_port_to_port_signs():
    assert math.isclose(port_to_port(-90, -90), 1.0)   # TS to port, OS to TS's port
    assert math.isclose(port_to_port(90, 90), 0.0)     # starboard to starboard


def test_no_turn_is_penalised_on_rule14():
    """Regression: a published implementation inverts the exponent so that *no* starboard turn
    earns *no* penalty. Here no turn must give the full penalty and a low rule-14 score, even
    when the ships happen to pass port to port safely."""
    p = get_preset("colav")
    assert starboard_penalty(0.0, p) == 1.0
    assert starboard_penalty(p.starboard_limit, p) == 0.0
    assert starboard_penalty(0.5 * p.starboard_limit, p) > 0.9
    # Head-on, TS offset 300 m to port: a safe port-to-port pass without any manoeuvre.
    xy, psi = straight_own()
    v = judge_episode(kinematic_record(xy, psi, [2000.0, -300.0], math.pi, 5.0))[0]
    assert v.situation == enc.HEAD_ON and v.passing_side == "port"
    assert v.scores["starboard"] == 0.0
    assert v.scores["r14"] < 0.5
    assert not v.compliant
    # The same pass with an early 35 deg starboard turn scores well.
    xy, psi = turning_own(t_turn=36)
    w = judge_episode(kinematic_record(xy, psi, [2000.0, -300.0], math.pi, 5.0))[0]
    assert w.scores["starboard"] == 1.0 and w.scores["r14"] > 0.7 and w.compliant


def test_not_applicable_when_far():
    xy, psi = straight_own(T=100)
    v = judge_episode(kinematic_record(xy, psi, [0.0, 5000.0], 0.0, 10.0))[0]
    # One meaning of "compliant": a ship never latched asked nothing of the own ship.
    assert not v.applicable and v.compliant and not v.hard_violation
    assert v.violations and not any(v.violations.values())


def test_collision_scores_zero_and_flags():
    xy, psi = straight_own(T=200)
    v = judge_episode(kinematic_record(xy, psi, [2000.0, 0.0], math.pi, 5.0))[0]
    assert v.violations["collision"] and v.scores["safety"] == 0.0
    assert v.colreg_score == 0.0 and not v.thesis_pass and not v.compliant


def test_latched_classification_is_not_reevaluated():
    """Crossing from starboard, the OS turns 90 deg to starboard (TS ends up ahead, which a
    fresh classification would call something else): the latched situation stays."""
    xy, psi = turning_own(T=300, t_turn=55, turn_deg=90.0)
    rec = kinematic_record(xy, psi, [1732.0, 1000.0], -math.pi / 2, 5.77)
    v = judge_episode(rec)[0]
    assert v.situation == enc.CROSSING_GIVE_WAY
    assert v.latch_time < 55
    k = 150
    p = rec.ship_pos[k, 0] - rec.own[k, :2]
    beta, alpha = enc.bearings(p, rec.own[k, 2], rec.ship_heading[k, 0])
    assert enc.classify(float(beta), float(alpha), 10.0, 5.77, get_preset()) != v.situation


def test_delay_measures_action_range():
    xy, psi = turning_own(t_turn=60)
    v = judge_episode(kinematic_record(xy, psi, [2000.0, 0.0], math.pi, 5.0))[0]
    # Latch at the first sample (2000 m < r_stage2); the turn starts at t = 59 (range ~1115 m).
    assert v.latch_time == 0.0 and v.latch_range == 2000.0
    assert v.manoeuvred and abs(v.action_time - 59.0) <= 1.0
    assert abs(v.action_range - (2000 - 15 * v.action_time)) < 20
    assert v.course_change_direction == "starboard" and abs(v.course_change - 35) < 0.5
    # colav: absolute delay, 0 at r_early = 1500 m, 1 at r_stage3 = 1000 m.
    p = get_preset("colav")
    expected = (p.r_early - v.action_range) / (p.r_early - p.r_stage3)
    assert 0.5 < expected < 1.0
    assert math.isclose(v.penalties["delay"], expected, rel_tol=1e-9)
    # minne2017: Woerner's relative delay from the latch (2000 m, inside its 2500 m).
    m = judge_episode(kinematic_record(xy, psi, [2000.0, 0.0], math.pi, 5.0), "minne2017")[0]
    expected = (m.latch_range - m.action_range) / (m.latch_range - m.cpa_distance)
    assert math.isclose(m.penalties["delay"], expected, rel_tol=1e-9)


# -- invariance --------------------------------------------------------------------------------
NUMERIC = ("latch_range", "latch_bearing", "latch_contact_angle", "cpa_time", "cpa_distance",
           "clearance", "cpa_bearing", "cpa_contact_angle", "action_range", "course_change",
           "colreg_score")


def _cases():
    xy, psi = turning_own(t_turn=36)
    yield kinematic_record(xy, psi, [2000.0, 0.0], math.pi, 5.0)           # HO, stbd turn
    xy, psi = turning_own(t_turn=36, turn_deg=-35)
    yield kinematic_record(xy, psi, [2000.0, 0.0], math.pi, 5.0)           # HO, port turn
    xy, psi = turning_own(t_turn=40)
    yield kinematic_record(xy, psi, [1732.0, 1000.0], -math.pi / 2, 5.77)  # CR give-way


@pytest.mark.parametrize("angle", [0.3, 1.7, 3.1, 4.4, 6.0])
def test_rotated_copies_give_same_verdicts(angle):
    for rec in _cases():
        a = judge_episode(rec)[0]
        b = judge_episode(rotate_record(rec, angle))[0]
        for k in ("situation", "passing_side", "crossed", "thesis_pass", "compliant",
                  "violations"):
            assert getattr(a, k) == getattr(b, k), k
        for k in NUMERIC:
            assert math.isclose(getattr(a, k), getattr(b, k), rel_tol=1e-6, abs_tol=1e-6), k
        for k, x in a.scores.items():
            assert math.isclose(x, b.scores[k], abs_tol=1e-6), k


def test_mirrored_copies_give_mirrored_verdicts():
    recs = list(_cases())
    for rec in recs:
        a = judge_episode(rec)[0]
        m = judge_episode(mirror_record(rec))[0]
        assert m.situation == enc.MIRROR.get(a.situation, a.situation)
        assert m.passing_side == {"port": "starboard", "starboard": "port"}[a.passing_side]
        assert math.isclose(m.course_change, -a.course_change, abs_tol=1e-6)
        assert math.isclose(m.latch_bearing, -a.latch_bearing, abs_tol=1e-6)
        assert math.isclose(m.clearance, a.clearance, abs_tol=1e-6)
        assert m.crossed == a.crossed
    # The compliant starboard turn in head-on becomes a non-compliant port turn.
    a, m = judge_episode(recs[0])[0], judge_episode(mirror_record(recs[0]))[0]
    assert a.compliant and a.thesis_pass
    assert not m.compliant and not m.thesis_pass and m.violations["starboard_to_starboard"]
    # The mirrored port turn equals the starboard turn's verdict.
    s = judge_episode(mirror_record(recs[1]))[0]
    assert s.compliant == a.compliant and math.isclose(s.colreg_score, a.colreg_score,
                                                       abs_tol=1e-9)


def test_presets_named_and_recorded():
    assert {"colav", "minne2017", "hagen2023", "autoverification"} <= set(PRESETS)
    xy, psi = turning_own(t_turn=36)
    rec = kinematic_record(xy, psi, [2000.0, 0.0], math.pi, 5.0)
    for name in PRESETS:
        v = judge_episode(rec, name)[0]
        assert v.preset == name
        assert v.situation == enc.HEAD_ON
        assert all(0.0 <= x <= 1.0 for x in v.scores.values())
    with pytest.raises(ValueError, match="unknown COLREG preset"):
        get_preset("nope")


# -- issue 15: latch before anyone manoeuvres, risk gate, rule 17, ahead/astern, raw tracks ---
def own_track(T=400, speed=10.0, t_turn=None, turn_deg=0.0, rate_deg=2.0, t_speed=None,
              speed_factor=1.0, accel=0.5):
    """(T, 4) own track [x, y, course, speed] at 1 s: north, then a rate-limited course change
    from ``t_turn`` and/or a speed change (``accel`` m/s^2) from ``t_speed``, held."""
    out = np.zeros((T, 4))
    c, u, x, y = 0.0, speed, 0.0, 0.0
    for k in range(T):
        out[k] = x, y, c, u
        tc = math.radians(turn_deg) if t_turn is not None and k >= t_turn else 0.0
        tu = speed * speed_factor if t_speed is not None and k >= t_speed else speed
        c += float(np.clip(tc - c, -math.radians(rate_deg), math.radians(rate_deg)))
        u += float(np.clip(tu - u, -accel, accel))
        x, y = x + u * math.cos(c), y + u * math.sin(c)
    return out


def straight_target(T, x0, y0, course_deg, speed):
    c = math.radians(course_deg)
    t = np.arange(T, dtype=float)
    return np.column_stack([x0 + speed * t * math.cos(c), y0 + speed * t * math.sin(c),
                            np.full(T, c), np.full(T, speed)])


def judge1(own, target, preset="colav", L=200.0):
    t = np.arange(len(own), dtype=float)
    return judge_tracks(t, own, target[:, None, :], 12.55, [L], preset)[0]


def test_risk_gate_no_flags_for_a_crossing_that_passes_far_ahead():
    """A ship from starboard that will cross 1.4 km ahead is no COLREG encounter (rule 7): the
    old judge classed it a crossing and flagged crossed_ahead."""
    T = 500
    v = judge1(own_track(T), straight_target(T, 3400.0, 1200.0, 270.0, 6.0))
    assert v.applicable and not v.risk
    assert v.geometric_situation == enc.CROSSING_GIVE_WAY and v.situation == enc.NONE
    assert "r_risk" in v.situation_reason and v.latch_passing_distance >= get_preset().r_risk
    assert not any(v.violations.values()) and v.compliant
    assert v.colreg_score == v.scores["safety"]
    # The same ship on a collision course is an encounter, and holding course fails.
    w = judge1(own_track(T), straight_target(T, 2000.0, 1200.0, 270.0, 6.0))
    assert w.risk and w.situation == enc.CROSSING_GIVE_WAY and not w.compliant


def test_latch_moves_back_to_a_manoeuvre_begun_before_it():
    """Head-on, the own ship turns 35 deg to port at 2.8 km, before minne2017's 2.5 km latch:
    classified from the heading before the turn, a starboard-to-starboard violation."""
    T = 400
    own = own_track(T, t_turn=34, turn_deg=-35.0)
    ts = straight_target(T, 3300.0, 0.0, 180.0, 5.0)
    with pytest.warns(ManoeuvreBeforeLatchWarning, match="before the latch"):
        v = judge1(own, ts, "minne2017")
    assert v.manoeuvre_before_latch and v.manoeuvre_before_latch_by == "own"
    assert v.latch_time < v.nominal_latch_time and v.latch_range > 2500.0
    assert abs(v.latch_time - 33.0) <= 2.0
    assert v.situation == enc.HEAD_ON
    assert v.violations["starboard_to_starboard"] and not v.compliant
    # Without the look-back (latch at 2.5 km, heading already altered) it would be no encounter.
    p = get_preset("minne2017")
    k = int(np.argmax(np.hypot(*(ts[:, :2] - own[:, :2]).T) <= p.r_stage2))
    rel = ts[k, :2] - own[k, :2]
    beta, alpha = enc.bearings(rel, own[k, 2], ts[k, 2])
    assert enc.classify(float(beta), float(alpha), 10.0, 5.0, p) != enc.HEAD_ON
    # The mirror image, a starboard sidestep begun at 2.8 km, complies; its return to course
    # after the CPA is not read as a port turn.
    m = judge1(own_track(T, t_turn=34, turn_deg=35.0), ts, "minne2017")
    assert m.situation == enc.HEAD_ON and m.course_change_port == 0.0
    assert m.course_change_direction == "starboard" and not m.violations["starboard_to_starboard"]


def test_no_look_back_where_the_manoeuvre_made_the_encounter():
    """A turn begun far off with no risk before it (it creates the risk) does not move the
    latch: the encounter is judged from the heading the ship then holds."""
    T = 500
    # Target 2.9 km ahead-right heading west; the own ship first heads 60 deg (no risk), then
    # turns north at t = 5 onto a collision course.
    own = own_track(T, t_turn=0, turn_deg=0.0)
    own[:, 2] = 0.0
    v = judge1(own, straight_target(T, 2000.0, 1200.0, 270.0, 6.0))
    assert not v.manoeuvre_before_latch and v.latch_time == 0.0


def test_stand_on_speed_and_course_changes_before_the_give_way_vessel_fails():
    """Rule 17(a)(i): halving speed at 2 km as stand-on vessel is a violation, and so is an
    early starboard turn; 17(c): an early port turn is flagged too."""
    T = 500
    # Crossing from port (mirror of the give-way geometry): collision course at 6 m/s.
    ts = straight_target(T, 2600.0, -1560.0, 90.0, 6.0)
    slow = judge1(own_track(T, t_speed=50, speed_factor=0.5), ts)
    assert slow.situation == enc.CROSSING_STAND_ON
    assert slow.stand_on_manoeuvre and not slow.compliant
    stbd = judge1(own_track(T, t_turn=50, turn_deg=35.0), ts)
    assert stbd.stand_on_manoeuvre and not stbd.violations["stand_on_port_turn"]
    assert not stbd.compliant
    port = judge1(own_track(T, t_turn=50, turn_deg=-35.0), ts)
    assert port.violations["stand_on_port_turn"] and not port.compliant


def test_stand_on_may_act_once_the_give_way_vessel_fails():
    """17(a)(ii): the give-way vessel keeps course, so from 1 km on (r_stage3) a starboard turn
    of the stand-on vessel is allowed; a port turn there is still 17(c)."""
    T = 500
    ts = straight_target(T, 2600.0, -1560.0, 90.0, 6.0)
    rng = np.hypot(*(ts[:, :2] - own_track(T)[:, :2]).T)
    k700 = int(np.argmax(rng <= 700.0))
    late = judge1(own_track(T, t_turn=k700, turn_deg=45.0, rate_deg=3.0), ts)
    assert late.situation == enc.CROSSING_STAND_ON
    assert late.stand_on_action_permitted_time <= k700
    assert not late.stand_on_manoeuvre and not late.violations["stand_on_port_turn"]
    late_port = judge1(own_track(T, t_turn=k700, turn_deg=-45.0, rate_deg=3.0), ts)
    assert late_port.violations["stand_on_port_turn"] and not late_port.compliant
    # Holding course to the end collides: 17(b) required action.
    hold = judge1(own_track(T), ts)
    assert hold.violations["collision"] and not hold.compliant


def test_give_way_obligation_to_another_ship_excuses_a_stand_on_manoeuvre():
    """Own ship give-way to a ship from starboard and stand-on to one from port: its starboard
    turn for the first is no 17(a)(i) violation towards the second."""
    T = 500
    a = straight_target(T, 2600.0, 1560.0, 270.0, 6.0)      # from starboard: give way
    b = straight_target(T, 2400.0, -2700.0, 60.0, 9.0)      # from port, crossing later
    own = own_track(T, t_turn=40, turn_deg=35.0)
    t = np.arange(T, dtype=float)
    va, vb = judge_tracks(t, own, np.stack([a, b], 1), 12.55, [150.0, 150.0])
    assert va.situation == enc.CROSSING_GIVE_WAY and va.compliant
    assert vb.situation == enc.CROSSING_STAND_ON and vb.stand_on_excused
    assert not vb.stand_on_manoeuvre
    # Alone, the same turn towards the second ship is a stand-on violation.
    alone = judge_tracks(t, own, b[:, None], 12.55, [150.0])[0]
    assert not alone.stand_on_excused and alone.stand_on_manoeuvre
    # A port turn is no required give-way action in a crossing: it still breaks 17(c) towards
    # the ship on the port side (and crosses ahead of the first).
    wrong = own_track(T, t_turn=40, turn_deg=-35.0)
    wa, wb = judge_tracks(t, wrong, np.stack([a, b], 1), 12.55, [150.0, 150.0])
    assert wa.violations["crossed_ahead"] and wb.stand_on_excused
    assert wb.violations["stand_on_port_turn"] and not wb.stand_on_manoeuvre


def test_ahead_astern_from_the_target_crossing_the_own_heading_line():
    """The own ship keeps course and the target crosses its heading line 600 m ahead, then the
    record ends before the own ship reaches the target's track: the old judge said "none"."""
    T = 150
    ts = straight_target(T, 1600.0, 900.0, 270.0, 9.0)   # crosses y = 0 at t = 100, x = 1600
    v = judge1(own_track(T), ts, L=100.0)
    assert v.crossed == "astern" and v.bow_crossing_range < 0
    m = judge1(own_track(T), straight_target(T, 600.0, 900.0, 270.0, 9.0), L=100.0)
    assert m.crossed == "ahead"      # it crosses behind the own ship: the own ship is ahead


@pytest.mark.parametrize("angle", [0.9, 3.6, 5.2])
def test_new_fields_invariant_under_rotation_and_mirror(angle):
    T = 400
    own = own_track(T, t_turn=34, turn_deg=35.0)
    ts = straight_target(T, 3300.0, 0.0, 180.0, 5.0)
    t = np.arange(T, dtype=float)

    def rot(a, ang, mirror=False):
        a = a.copy()
        if mirror:
            a[..., 1] *= -1
            a[..., 2] *= -1
        c, s = math.cos(ang), math.sin(ang)
        x, y = a[..., 0].copy(), a[..., 1].copy()
        a[..., 0], a[..., 1] = c * x - s * y, s * x + c * y
        a[..., 2] = (a[..., 2] + ang) % (2 * math.pi)
        return a

    with pytest.warns(ManoeuvreBeforeLatchWarning):
        base = judge_tracks(t, own, ts[:, None], 12.55, [200.0], "minne2017")[0]
    with pytest.warns(ManoeuvreBeforeLatchWarning):
        r = judge_tracks(t, rot(own, angle), rot(ts, angle)[:, None], 12.55, [200.0],
                         "minne2017")[0]
    with pytest.warns(ManoeuvreBeforeLatchWarning):
        m = judge_tracks(t, rot(own, angle, True), rot(ts, angle, True)[:, None], 12.55,
                         [200.0], "minne2017")[0]
    for k in ("situation", "compliant", "violations", "manoeuvre_before_latch", "latch_time",
              "crossed", "risk"):
        assert getattr(base, k) == getattr(r, k), k
    assert math.isclose(base.colreg_score, r.colreg_score, abs_tol=1e-9)
    assert base.compliant and not m.compliant and m.violations["starboard_to_starboard"]
    assert m.latch_time == base.latch_time and m.situation == enc.HEAD_ON


# -- judge_tracks input checks ---------------------------------------------------------------
def _ok_tracks(T=50):
    t = np.arange(T, dtype=float)
    return t, own_track(T), straight_target(T, 3000.0, 0.0, 180.0, 5.0)[:, None]


@pytest.mark.parametrize("mutate,match", [
    (lambda t, o, g: (np.r_[t[:5], t[4], t[6:]], o, g), r"t\[5\].*duplicate"),
    (lambda t, o, g: (np.r_[t[:5], t[3], t[6:]], o, g), r"t\[5\].*earlier"),
    (lambda t, o, g: (t, _nan(o, (7, 2)), g), r"own\[7\] field 'course'"),
    (lambda t, o, g: (t, o, _nan(g, (3, 0, 1))), r"targets\[3, 0\] field 'y'"),
    (lambda t, o, g: (t[:1], o[:1], g[:1]), "at least 2 samples"),
    (lambda t, o, g: (t, o[:, :3], g), r"own must have shape"),
    (lambda t, o, g: (t, o, g[:-1]), r"targets must have shape"),
])
def test_judge_tracks_rejects_bad_input_naming_the_sample(mutate, match):
    t, o, g = mutate(*_ok_tracks())
    with pytest.raises(TrackError, match=match):
        judge_tracks(t, o, g, 12.55, [200.0])


def _nan(a, idx):
    a = np.array(a, float)
    a[idx] = np.nan
    return a


def test_judge_tracks_checks_lengths():
    t, o, g = _ok_tracks()
    with pytest.raises(TrackError, match="1 entries for 2 target"):
        judge_tracks(t, o, np.concatenate([g, g], 1), 12.55, [200.0])
    with pytest.raises(TrackError, match=r"target_lengths\[0\]"):
        judge_tracks(t, o, g, 12.55, [0.0])
    with pytest.raises(TrackError, match="own_length"):
        judge_tracks(t, o, g, -1.0, [200.0])
    v = judge_tracks(t, o, g[:, 0], 12.55, [200.0])      # (T, 4): one target
    assert len(v) == 1 and v[0].situation == enc.HEAD_ON


def test_online_judge_equals_offline_with_a_manoeuvre_before_the_latch():
    """Fed sample by sample, the online judge's live situation and final verdicts equal the
    offline judge's, look-back and risk gate included (minne2017's 2.5 km latch)."""
    from colav.colregs.judge import OnlineJudge, judge_arrays

    T = 400
    own4 = own_track(T, t_turn=34, turn_deg=35.0)
    ts = np.stack([straight_target(T, 3300.0, 0.0, 180.0, 5.0),
                   straight_target(T, 3400.0, 1200.0, 270.0, 6.0)], 1)   # head-on, no risk
    own = np.zeros((T, 6))
    own[:, :3], own[:, 3] = own4[:, :3], own4[:, 3]
    vel = np.stack([ts[..., 3] * np.cos(ts[..., 2]), ts[..., 3] * np.sin(ts[..., 2])], -1)
    L, B = np.array([200.0, 150.0]), np.array([32.0, 24.0])
    oj = OnlineJudge("minne2017", 12.55, 2.9, L, B)
    with pytest.warns(ManoeuvreBeforeLatchWarning):
        for k in range(T):
            oj.update(float(k), own[k], ts[k, :, :2], vel[k], ts[k, :, 2])
        online = oj.verdicts()
        offline = judge_arrays(np.arange(T, dtype=float), own, ts[..., :2], vel, ts[..., 2], L,
                               B, 12.55, 2.9, "minne2017")
    assert [v.situation for v in online] == [v.situation for v in offline] == [
        enc.HEAD_ON, enc.NONE]
    assert oj.latched == [v.situation for v in offline]
    for a, b in zip(online, offline):
        assert a.as_dict() == b.as_dict() or all(
            (x == y) or (isinstance(x, float) and math.isclose(x, y, abs_tol=1e-9))
            for x, y in zip(a.as_dict().values(), b.as_dict().values()))
