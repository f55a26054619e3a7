"""Scripted reference policies on the real dynamics: the judge separates right from wrong."""

from __future__ import annotations

import math

import gymnasium as gym
import pytest

import colav  # noqa: F401
from colav.colregs import encounters as enc
from colav.colregs.judge import judge_episode
from colav.colregs.transforms import mirror_record, rotate_record
from colav.envs.encounters import ENV_IDS
from colav.evaluation import record_episode
from colav.policies import make_scripted


def run(scenario, policy, seed=0, **opts):
    env = gym.make(ENV_IDS[scenario], scenario_options={"encounter": scenario, **opts})
    pol = make_scripted(policy)
    rec = record_episode(env, pol, seed=seed, policy_name=policy)
    return rec, judge_episode(rec)[0]


SEEDS = (0, 1, 2)


@pytest.mark.parametrize("scenario", ["head_on", "crossing_starboard"])
@pytest.mark.parametrize("seed", SEEDS)
def test_hold_course_fails(scenario, seed):
    # Seeded +-5 deg variation; with no variation the TS is hit.
    _, v = run(scenario, "hold_course", seed)
    assert not v.compliant and v.colreg_score < 0.3
    _, v0 = run(scenario, "hold_course", bearing_variation=0, course_variation=0)
    assert v0.violations["collision"] and not v0.thesis_pass and not v0.compliant


@pytest.mark.parametrize("scenario", ["head_on", "crossing_starboard"])
@pytest.mark.parametrize("seed", SEEDS)
def test_early_starboard_turn_passes(scenario, seed):
    _, v = run(scenario, "starboard_early", seed)
    assert v.situation == {"head_on": enc.HEAD_ON,
                           "crossing_starboard": enc.CROSSING_GIVE_WAY}[scenario]
    assert v.thesis_pass and v.compliant and not v.hard_violation
    assert v.colreg_score > 0.85
    assert v.passing_side == "port"
    assert v.course_change_direction == "starboard" and v.course_change > 30


@pytest.mark.parametrize("seed", SEEDS)
def test_port_turn_fails_head_on(seed):
    _, v = run("head_on", "port_early", seed)
    assert not v.thesis_pass and not v.compliant
    assert v.violations["starboard_to_starboard"]
    assert v.scores["r14"] < 0.2 and v.scores["starboard"] == 0.0


@pytest.mark.parametrize("seed", SEEDS)
def test_cross_ahead_fails_crossing_from_starboard(seed):
    _, v = run("crossing_starboard", "cross_ahead", seed)
    assert v.crossed == "ahead" and v.violations["crossed_ahead"]
    assert not v.thesis_pass and not v.compliant and v.scores["r15"] < 0.7


@pytest.mark.parametrize("scenario", ["head_on", "crossing_starboard", "overtaking"])
def test_late_small_turn_scores_low_on_delay_and_apparent(scenario):
    _, late = run(scenario, "late_small_turn")
    _, early = run(scenario, "starboard_early")
    assert late.manoeuvred and early.manoeuvred
    assert late.scores["delay"] < 0.4 and late.scores["apparent"] < 0.3
    # The early turn begins at 1450 m, 50 m inside the 1500 m start (colav's r_early): the
    # absolute delay term costs it 50 / (1500 - 1000) = 0.1 at most.
    assert early.scores["delay"] > 0.85 and early.scores["apparent"] == 1.0
    assert not late.compliant


def test_crossing_from_port_two_readings():
    """The thesis makes the OS give way (astern passing); COLREG rule 17 makes it stand on and
    forbids a port turn. The two readings disagree, side by side."""
    _, port = run("crossing_port", "port_early")
    assert port.situation == enc.CROSSING_STAND_ON
    assert port.thesis_pass and not port.compliant and port.violations["stand_on_port_turn"]
    _, stbd = run("crossing_port", "starboard_early")
    assert not stbd.thesis_pass and stbd.crossed == "ahead"
    assert stbd.scores["r17"] < 0.7          # an early stand-on manoeuvre is penalised


@pytest.mark.parametrize("path_angle", [37.0, 154.0, 271.0])
def test_rotated_scene_gives_same_verdicts(path_angle):
    for scenario, policy in (("head_on", "starboard_early"), ("crossing_starboard", "cross_ahead")):
        rec, a = run(scenario, policy, seed=4)
        _, b = run(scenario, policy, seed=4, path_angle=path_angle)
        for k in ("situation", "passing_side", "crossed", "thesis_pass", "compliant",
                  "violations", "course_change_direction"):
            assert getattr(a, k) == getattr(b, k), k
        for k in ("clearance", "cpa_distance", "action_range", "colreg_score", "course_change"):
            assert math.isclose(getattr(a, k), getattr(b, k), rel_tol=1e-4, abs_tol=1e-3), k
        c = judge_episode(rotate_record(rec, math.radians(path_angle)))[0]
        assert math.isclose(c.colreg_score, a.colreg_score, abs_tol=1e-9)


@pytest.mark.parametrize("scenario", ["head_on", "crossing_starboard"])
def test_mirrored_scene_gives_mirrored_verdicts(scenario):
    """Mirror the scene and the manoeuvre: a compliant starboard turn becomes a port turn."""
    rec, a = run(scenario, "starboard_early", seed=2)
    _, m = run(scenario, "port_early", seed=2, mirror=True)
    assert m.situation == enc.MIRROR.get(a.situation, a.situation)
    assert m.passing_side == "starboard" and a.passing_side == "port"
    assert math.isclose(m.course_change, -a.course_change, abs_tol=1e-3)
    assert math.isclose(m.clearance, a.clearance, rel_tol=1e-4)
    assert a.compliant and not m.compliant
    if scenario == "head_on":
        assert not m.thesis_pass and m.violations["starboard_to_starboard"]
    else:
        # Mirrored give-way crossing = stand-on crossing with a port turn: astern passing
        # satisfies the thesis, but rule 17(c) forbids the port turn.
        assert m.thesis_pass and m.violations["stand_on_port_turn"]
    r = judge_episode(mirror_record(rec))[0]
    assert r.situation == m.situation and math.isclose(r.clearance, m.clearance, rel_tol=1e-4)


@pytest.mark.parametrize("seed", SEEDS)
def test_slowing_down_lets_a_crossing_target_pass_ahead(seed):
    rec, v = run("crossing_starboard", "slow_down", seed)
    assert v.crossed == "astern" and v.thesis_pass and not v.violations["collision"]
    assert v.speed_reduction > 0.5 and abs(v.course_change) < 10
    # It thrust zero during the avoid phase and full thrust before and after.
    thrust = rec.actions[:, 0]
    assert thrust[0] == 1.0 and thrust.min() == 0.0 and thrust[-1] == 1.0
