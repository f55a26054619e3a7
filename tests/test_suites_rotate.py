"""Scenario cases rotated as a whole (colav.suites.rotate): the real coastlines at other
headings give the same episode, rotated."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.envs.colav_env import ColavEnv
from colav.evaluation.rollout import record_episode
from colav.policies import resolve
from colav.suites import case_env_kwargs, find_case
from colav.suites.rotate import rotate_path
from colav.world.path import Path


def test_rotate_path_is_exact():
    p = Path([[0.0, 0.0], [500.0, 200.0], [1200.0, -100.0]])
    r = rotate_path(p, math.radians(90.0), 0.0, 0.0)
    assert np.allclose(r.x_table, -p.y_table) and np.allclose(r.y_table, p.x_table)
    s = 0.37 * p.length
    assert np.allclose(r.position(s), (-p.position(s)[1], p.position(s)[0]))
    assert r.angle(s) == pytest.approx(math.remainder(p.angle(s) + math.pi / 2, 2 * math.pi))


@pytest.mark.parametrize("case_id", ["trondheim", "froan"])
def test_rotated_coastal_case_is_the_same_episode(case_id):
    case = find_case("coastal", case_id)
    pol, _ = resolve("hold_course")
    recs = {}
    for h in (0.0, 120.0):
        env = ColavEnv(**case_env_kwargs(case, heading=h))
        recs[h] = (record_episode(env, pol, seed=3, max_steps=300), env)
    a, b = recs[0.0][0], recs[120.0][0]
    assert a.n_steps == b.n_steps and a.outcome["collision"] == b.outcome["collision"]
    h = math.radians(120.0)
    x0, y0 = a.own[0, 0], a.own[0, 1]
    dx, dy = a.own[:, 0] - x0, a.own[:, 1] - y0
    rx, ry = x0 + math.cos(h) * dx - math.sin(h) * dy, y0 + math.sin(h) * dx + math.cos(h) * dy
    assert np.allclose(b.own[:, 0], rx, atol=1e-3) and np.allclose(b.own[:, 1], ry, atol=1e-3)
    assert np.allclose(a.obstacle_dist, b.obstacle_dist, atol=1e-3)
    if a.ship_pos.shape[1]:
        assert np.allclose(np.hypot(*(a.ship_pos - a.own[:, None, :2]).transpose(2, 0, 1)),
                           np.hypot(*(b.ship_pos - b.own[:, None, :2]).transpose(2, 0, 1)),
                           atol=1e-3)
    env = recs[120.0][1]
    assert env.scenario.map_name is None
    assert env.scenario.rotated_map == recs[0.0][1].scenario.map_name
    assert len(env.world.polygons) == len(recs[0.0][1].world.polygons)


def _rotated_back(rec, h_deg):
    """Ship positions of ``rec`` rotated by ``h_deg`` about its own-ship start."""
    h = math.radians(h_deg)
    x0, y0 = rec.own[0, 0], rec.own[0, 1]
    dx, dy = rec.ship_pos[..., 0] - x0, rec.ship_pos[..., 1] - y0
    return np.stack([x0 + math.cos(h) * dx - math.sin(h) * dy,
                     y0 + math.sin(h) * dx + math.cos(h) * dy], axis=-1)


@pytest.mark.parametrize("behaviour", ["sbmpc", "rules", "vo"])
def test_rotated_world_with_planned_ships_is_the_rotated_episode(behaviour):
    """imazu-05 (two crossing targets that both alter) through RotatedScenario: rotate_world
    rebuilds the PlannedTargetShips on the rotated starts, and the planners' choices rotate
    with the scene (the same commands, the positions within 1e-6 m after 300 s). A scene
    without leg ends: a ship that must turn back at the end of a timed-track leg (a coastal
    ferry at its quay) turns by about 180 deg, where the side it turns to follows rounding."""
    from colav.baselines.traffic import PlannedTargetShips

    pol, _ = resolve("hold_course")
    recs, ships = {}, {}
    for h in (0.0, 120.0):
        env = ColavEnv(scenario="colav.suites.rotate:RotatedScenario", scenario_options={
            "scenario": "colav.suites.scenario:CaseScenario", "heading": h,
            "options": {"suite": "imazu", "case": "imazu-05", "ts_behaviour": behaviour}})
        recs[h] = record_episode(env, pol, seed=0, max_steps=300)
        ships[h] = env.world.ships
        assert isinstance(ships[h], PlannedTargetShips) and ships[h].world is env.world
        assert ships[h].behaviours == [behaviour] * 2
    a, b = recs[0.0], recs[120.0]
    assert a.n_steps == b.n_steps == 300
    assert np.allclose(_rotated_back(a, 120.0), b.ship_pos, rtol=0, atol=1e-6)
    h = math.radians(120.0)
    for m0, m1 in zip(ships[0.0].commands, ships[120.0].commands):
        assert [(t, c.relative) for t, c in m0] == [(t, c.relative) for t, c in m1]
        assert np.allclose([c.speed for _, c in m0], [c.speed for _, c in m1], atol=1e-9)
        # an absolute course command (rules, vo) turns with the scene
        turn = np.array([math.remainder(c1.course - c0.course - (0.0 if c0.relative else h),
                                        math.tau) for (_, c0), (_, c1) in zip(m0, m1)])
        assert np.allclose(turn, 0.0, atol=1e-6)
        # the target really altered: some command is not KEEP
        assert any(not c.relative or c.course != 0.0 for _, c in m0)


def test_rotated_coastal_case_with_planned_ships():
    case = find_case("coastal", "trondheim")
    pol, _ = resolve("hold_course")
    recs = {h: record_episode(ColavEnv(**case_env_kwargs(case, heading=h, ts_behaviour="rules")),
                              pol, seed=3, max_steps=200) for h in (0.0, 120.0)}
    assert recs[0.0].ship_pos.shape[1] > 0
    assert np.allclose(_rotated_back(recs[0.0], 120.0), recs[120.0].ship_pos, atol=1e-6)


def test_rotate_world_refuses_the_encounters_reactive_ships():
    from colav.config import ConfigError
    from colav.suites.rotate import rotate_world

    env = ColavEnv(scenario="head_on", scenario_options={"ts_behaviour": "colreg"})
    env.reset(seed=0)
    with pytest.raises(ConfigError, match="ReactiveTargetShips"):
        rotate_world(env.world, 30.0)


def test_rotated_ferry_turns_round_to_the_same_side():
    """Trondheim seed 3 with SB-MPC targets: a ferry turns round at its quay (its next leg the
    reverse one). It turns to starboard at every heading (traffic.REVERSAL), so the rotated
    scene stays within metres of the unrotated one (without that rule the ferry turned the
    other way at 120 deg and was 463 m off after 150 s; the metres left are SB-MPC choices
    that branch on rounding, docs/baselines.md §5.6)."""
    case = find_case("coastal", "trondheim")
    pol, _ = resolve("hold_course")
    recs = {h: record_episode(ColavEnv(**case_env_kwargs(case, heading=h,
                                                         ts_behaviour="sbmpc")),
                              pol, seed=3, max_steps=150) for h in (0.0, 120.0)}
    off = np.abs(_rotated_back(recs[0.0], 120.0) - recs[120.0].ship_pos).max()
    assert off < 20.0, off
