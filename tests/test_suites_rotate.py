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
