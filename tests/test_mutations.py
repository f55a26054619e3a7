"""Fast tests that catch mistakes the rest of the suite let through (issue 16).

Each test below failed under one deliberate mutation of the code and passes without it:

* (a) sector v_x and v_y swapped in the observation;
* (b) the constant term -gamma_r^2 of the path reward (thesis Eq. 3.4.3) halved;
* (c) the signed instead of the absolute cross-track error in the path reward;
* (d) an episode statistic of the monitor CSV not divided by the step count;
* (e) the COLREG wrapper's "compliance" taken from the thesis criterion instead of the judge.

(f), the shipped agents' yaw output negated, is caught by tests/test_agents.py.

Hand-worked values use the defaults of :class:`colav.rewards.base.RewardConfig`
(U_max = 10 m/s, gamma_r = 1, gamma_eps = 0.005 /m) and ``SensorConfig.velocity_scale`` = 15 m/s.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401  (registers the envs)
from colav.colregs.scripted import make_scripted
from colav.envs.colreg_wrapper import ColregInfoWrapper
from colav.envs.wrappers import EPISODE_KEYS, TERM_NAMES, EpisodeStats
from colav.rewards.base import RewardConfig, path_reward


def _sector_velocity_obs(env, obs):
    """(v_x, v_y) per sector as the observation gives them, by feature name."""
    names = env.unwrapped.feature_names
    d = env.unwrapped.config.sensor.n_sectors
    vx = np.array([obs[names.index(f"sector{k}_vx")] for k in range(d)])
    vy = np.array([obs[names.index(f"sector{k}_vy")] for k in range(d)])
    return vx, vy


# -- (a) sector velocities in the observation (thesis Fig. 3.3.2) -----------------------------
def test_observation_head_on_target_closes_along_the_bow_sector():
    """A 5 m/s target ahead on a reciprocal course: in the bow sector v_y (towards the own ship)
    is +5 m/s, i.e. 5/15 = 0.333 of the velocity scale, and v_x (across the line) about 0."""
    env = gym.make("colav/HeadOn-v0")
    obs, _ = env.reset(seed=0)
    w = env.unwrapped.world
    assert w.own.psi == 0.0 and len(w.ships) == 1
    assert np.hypot(*w.ships.velocity[0]) == pytest.approx(5.0)
    vx, vy = _sector_velocity_obs(env, obs)
    bow = env.unwrapped.config.sensor.n_sectors // 2
    assert vy[bow] == pytest.approx(5.0 / 15.0, abs=0.005)
    assert abs(vx[bow]) < 0.02
    others = np.arange(len(vx)) != bow
    assert np.all(vx[others] == 0.0) and np.all(vy[others] == 0.0)


def test_observation_crossing_target_moves_counter_clockwise():
    """A target on the starboard bow heading west (crossing ahead, to port) moves
    counter-clockwise around the own ship (v_x < 0) and closes (v_y > 0). Hand decomposition of
    its velocity (north, east) on the sector centre line phi: v_x = -v_n sin(phi) + v_e cos(phi),
    v_y = -(v_n cos(phi) + v_e sin(phi))."""
    env = gym.make("colav/CrossingStarboard-v0")
    obs, _ = env.reset(seed=0)
    w = env.unwrapped.world
    vn, ve = w.ships.velocity[0]
    assert ve < -5.0 and abs(vn) < 1.0                 # heading (about) west
    vx, vy = _sector_velocity_obs(env, obs)
    (k,) = np.flatnonzero(vy)
    assert k > env.unwrapped.config.sensor.n_sectors // 2   # a starboard sector
    phi = env.unwrapped.pooler.centre[k] + w.own.psi
    assert vx[k] == pytest.approx((-vn * math.sin(phi) + ve * math.cos(phi)) / 15.0, abs=1e-6)
    assert vy[k] == pytest.approx(-(vn * math.cos(phi) + ve * math.sin(phi)) / 15.0, abs=1e-6)
    assert vx[k] < -0.2 and vy[k] > 0.1


# -- (b), (c) path reward, Eq. 3.4.3 ----------------------------------------------------------
E = math.exp(-1.0)  # exp(-gamma_eps |eps|) at |eps| = 200 m


@pytest.mark.parametrize("u, psi, eps, expected", [
    (10.0, 0.0, 0.0, 3.0),                     # (1 + 1)(1 + 1) - 1
    (0.0, 0.0, 0.0, 1.0),                      # at rest on the path: (0 + 1)(1 + 1) - 1
    (10.0, math.pi / 2, 0.0, 1.0),             # across the path: cos = 0
    (10.0, math.pi, 0.0, -1.0),                # backwards: (-1 + 1)(2) - 1
    (5.0, 0.0, 200.0, 1.5 * (E + 1.0) - 1.0),  # 1.0518
    (5.0, 0.0, -200.0, 1.5 * (E + 1.0) - 1.0),  # port of the path: the same, |eps|
    (10.0, 0.0, -1.0e4, 2.0 * (math.exp(-50.0) + 1.0) - 1.0),  # far off: tends to 1, not +inf
])
def test_path_reward_by_hand(u, psi, eps, expected):
    assert path_reward(u, psi, eps, RewardConfig()) == pytest.approx(expected, abs=1e-9)


def test_env_path_term_is_eq_3_4_3_on_both_sides_of_the_path():
    """In the env, every step's path term is Eq. 3.4.3 of that step's state, with |eps|, on
    both sides of the path: steer east (starboard of the northbound path), then west."""
    env = gym.make("colav/HeadOn-v0")
    env.reset(seed=0)
    base, cfg = env.unwrapped, RewardConfig()
    assert base.world.own.psi == 0.0
    g = cfg.gamma_r
    sides = set()
    for k in range(150):
        course = math.pi / 2 if k < 40 else -math.pi / 2
        err = (course - base.world.own.psi + math.pi) % (2 * math.pi) - math.pi
        _, _, term, trunc, info = env.step(np.array([1.0, np.clip(2 * err, -1, 1)], np.float32))
        eps, psi, u = info["cross_track_error"], base.nav.heading_error, base.world.own.u
        by_hand = ((u / cfg.u_max) * math.cos(psi) + g) * \
            (math.exp(-cfg.gamma_e * abs(eps)) + g) - g * g
        assert info["reward_terms"]["path"] == pytest.approx(by_hand, rel=1e-12)
        if abs(eps) > 100:
            sides.add(bool(eps > 0))
        assert not (term or trunc)
    assert sides == {True, False}


# -- (d) monitor statistics -------------------------------------------------------------------
def test_episode_statistics_are_means_and_sums_over_the_episode():
    """EpisodeStats (whose final info SB3's Monitor writes to the monitor CSV, see
    colav.training.ppo): mean_abs_cte is the mean of |eps| over the reset and every step, the
    r_<term> are sums of the step terms."""
    n = 40
    env = EpisodeStats(gym.make("colav/HeadOn-v0", max_episode_steps=n))
    _, info = env.reset(seed=0)
    cte, terms = [info["cross_track_error"]], []
    trunc = term = False
    while not (term or trunc):
        _, _, term, trunc, info = env.step(np.array([1.0, 0.5], np.float32))
        cte.append(info["cross_track_error"])
        terms.append(info["reward_terms"])
    assert trunc and not term and len(terms) == n
    assert set(EPISODE_KEYS) <= set(info)
    assert np.mean(np.abs(cte)) > 50.0            # turned well off the path
    assert info["mean_abs_cte"] == pytest.approx(np.mean(np.abs(cte)), rel=1e-12)
    for t in TERM_NAMES:
        assert info[f"r_{t}"] == pytest.approx(sum(x[t] for x in terms), rel=1e-12, abs=1e-12)
    assert info["r_existence"] == -n
    assert info["collision"] == 0 and info["reached_goal"] == 0
    assert 0 < info["min_obstacle_distance"] < 1500.0


# -- (e) the COLREG wrapper's summary is the judge's ------------------------------------------
def test_wrapper_compliance_is_the_judges_not_the_thesis_criterion():
    """Stand-on in a crossing from port, an early port turn passes astern of the target: the
    thesis criterion passes it, the judge does not (rule 17(c))."""
    env = ColregInfoWrapper(gym.make("colav/CrossingPort-v0"))
    pol = make_scripted("port_early")
    obs, _ = env.reset(seed=1)
    pol.reset(env)
    term = trunc = False
    while not (term or trunc):
        obs, _, term, trunc, info = env.step(pol.act(obs))
    c = info["colreg"]
    assert [v["compliant"] for v in c["verdicts"]] == [False]
    assert [v["thesis_pass"] for v in c["verdicts"]] == [True]
    assert c["compliance"] == 0.0 and c["thesis_pass"] == 1.0
    assert c["min_score"] == min(v["colreg_score"] for v in c["verdicts"])


def test_colreg_reward_term_reaches_the_monitor_columns():
    """The COLREG passing-side term is summed into the final info (``r_colreg``), which SB3's
    Monitor writes to the CSV: it used to be left out of the monitor's term list."""
    import gymnasium as gym
    import numpy as np

    assert "r_colreg" in EPISODE_KEYS and "colreg" in TERM_NAMES
    env = EpisodeStats(gym.make("colav/HeadOn-v0", reward_options={"colreg": {"weight": 2.0}}))
    env.reset(seed=0)
    total, info = 0.0, {}
    for _ in range(400):         # hold course at full thrust: a starboard-to-starboard risk
        _, _, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        total += info["reward_terms"]["colreg"]
        if term or trunc:
            break
    assert total < 0.0
    assert math.isclose(info["r_colreg"], total, rel_tol=1e-9, abs_tol=1e-12)
