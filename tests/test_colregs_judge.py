"""Judge unit tests on synthetic (kinematic) records: classification, scores, regressions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.colregs import encounters as enc
from colav.colregs.judge import judge_episode, port_to_port, range_score, starboard_penalty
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
