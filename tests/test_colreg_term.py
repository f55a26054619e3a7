"""The optional COLREG passing-side reward term (colav.rewards.colreg_term), checked against
values worked out by hand from the definitions in its module docstring."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401  (registers the envs)
from colav.colregs import encounters as enc
from colav.colregs.scripted import make_scripted
from colav.config import ConfigError
from colav.dynamics.cybership2 import VesselState
from colav.rewards import make_reward
from colav.rewards.colreg_term import (
    ColregTerm,
    ColregTermConfig,
    crossing_penalty,
    head_on_penalty,
)
from colav.guidance.path_following import navigate
from colav.rewards import Transition
from colav.sensing.rangefinder import cast_rays, ray_angles
from colav.world.obstacles import StaticCircles, TargetShips
from colav.world.path import Path
from colav.world.world import World

CFG = ColregTermConfig()          # margin 150 m, ramp width 300 m, horizon 600 s


def make_world(own_state: VesselState, ships=()):
    """ships: (north, east, course [rad], speed [m/s]) tuples, 100 m x 16 m hulls."""
    ships = list(ships)
    ts = TargetShips([s[:2] for s in ships], [s[2] for s in ships], [s[3] for s in ships],
                     [100.0] * len(ships), [16.0] * len(ships))
    return World(path=Path([(-2000.0, 0.0), (8000.0, 0.0)]), own=own_state, hull_length=12.55,
                 hull_beam=2.9, circles=StaticCircles.empty(), ships=ts)


def transition(world: World, collision: bool = False) -> Transition:
    o = world.own
    a, b, vel, owner = world.ship_segments(within=1500.0)
    scan = cast_rays(o.x, o.y, o.psi, 180, 1500.0, None, None, a, b, vel, owner)
    nav = navigate(world.path, o.x, o.y, o.psi, None, 3000.0)
    return Transition(o, np.zeros(2), o, nav, scan, None, None, world, collision,
                      ray_angles(180), 1500.0)


# -- head-on side penalty -----------------------------------------------------------------------
@pytest.mark.parametrize("offset, expected", [
    (50.0, 200.0 / 300.0),        # TS predicted 50 m to starboard at the CPA: (50 + 150) / 300
    (-50.0, 100.0 / 300.0),       # 50 m to port: (-50 + 150) / 300
    (-150.0, 0.0),                # at the margin
    (-400.0, 0.0),
    (200.0, 1.0),                 # clipped
])
def test_head_on_penalty_by_hand(offset, expected):
    # OS at the origin heading north at 10 m/s, TS 1 km ahead heading south at 5 m/s:
    # w = (-15, 0), t* = 1000/15 > 0, CPA offset = the lateral offset itself.
    assert head_on_penalty(1000.0, offset, -15.0, 0.0, 0.0, CFG) == pytest.approx(expected)


def test_head_on_penalty_rotated_frame():
    # The same scene turned to an eastbound own ship: starboard is south (-north).
    p = head_on_penalty(-50.0, 1000.0, 0.0, -15.0, math.pi / 2, CFG)
    assert p == pytest.approx(200.0 / 300.0)


def test_head_on_penalty_zero_after_cpa_and_without_relative_motion():
    assert head_on_penalty(-500.0, 50.0, -15.0, 0.0, 0.0, CFG) == 0.0    # t* < 0: passed
    assert head_on_penalty(1000.0, 50.0, 0.0, 0.0, 0.0, CFG) == 0.0


# -- crossing-ahead penalty ---------------------------------------------------------------------
@pytest.mark.parametrize("u_os, expected", [
    (10.0, 0.5),                  # collision course: b = 1000 - 10 * 100 = 0 -> 150/300
    (5.0, 0.0),                   # t_c = 200 s, b = 1000 - 10 * 200 = -1000 m (astern)
    (10.5, (1000.0 - 10.0 * 1000.0 / 10.5 + 150.0) / 300.0),   # b = 47.6 m ahead
    (20.0, 1.0),                  # t_c = 50 s, b = 500 m ahead -> clipped
])
def test_crossing_penalty_by_hand(u_os, expected):
    # OS north at u_os from the origin; TS at (1000, 1000) heading west at 10 m/s.
    # TS frame: h = (0, -1), n = (1, 0); xi = 1000, eta = -1000, eta_dot = u_os,
    # t_c = 1000 / u_os, xi_dot = -10.
    got = crossing_penalty(1000.0, 1000.0, u_os, 0.0, 0.0, -10.0, CFG)
    assert got == pytest.approx(expected)


@pytest.mark.parametrize("u_os", [5.0, 10.0, 10.5, 11.0, 20.0])
def test_crossing_penalty_mirrored(u_os):
    # Mirror east <-> west: the TS comes from port heading east; the penalty is the same.
    right = crossing_penalty(1000.0, 1000.0, u_os, 0.0, 0.0, -10.0, CFG)
    left = crossing_penalty(1000.0, -1000.0, u_os, 0.0, 0.0, 10.0, CFG)
    assert left == pytest.approx(right)


def test_crossing_penalty_horizon_and_no_crossing():
    far = ColregTermConfig(horizon=50.0)
    assert crossing_penalty(1000.0, 1000.0, 10.0, 0.0, 0.0, -10.0, far) == 0.0   # t_c = 100 s
    # OS moving away from the TS's track line (southbound): never crosses it.
    assert crossing_penalty(1000.0, 1000.0, -10.0, 0.0, 0.0, -10.0, CFG) == 0.0
    # A TS at rest has no track line.
    assert crossing_penalty(1000.0, 1000.0, 10.0, 0.0, 0.0, 0.0, CFG) == 0.0


# -- the term on a world: latch, sum, weight ----------------------------------------------------
def own(psi=0.0, u=10.0):
    return VesselState(0.0, 0.0, psi, u, 0.0, 0.0)


def test_term_latches_situation_and_sums_ships():
    # Head-on TS 1 km ahead, 50 m to starboard; crossing TS from starboard on a collision course.
    world = make_world(own(), ships=[(1000.0, 50.0, math.pi, 5.0),
                                     (1000.0, 1000.0, -math.pi / 2, 10.0)])
    term = ColregTerm(ColregTermConfig(weight=2.0))
    r = term(transition(world))
    assert term.situations() == {0: enc.HEAD_ON, 1: enc.CROSSING_GIVE_WAY}
    assert r == pytest.approx(-2.0 * (200.0 / 300.0 + 0.5))
    # Turning the own ship 60 deg to starboard would reclassify the head-on ship; the latch keeps
    # it head-on, as the judge does.
    world.own = own(psi=math.radians(60.0))
    term(transition(world))
    assert term.situations()[0] == enc.HEAD_ON
    # A new episode (another World) clears the latch.
    other = make_world(own(), ships=[(1000.0, -1000.0, math.pi / 2, 10.0)])
    term(transition(other))
    assert term.situations() == {0: enc.CROSSING_STAND_ON}


def test_term_ignores_ships_beyond_latch_range_and_other_situations():
    # A ship 2 km ahead is not latched; an overtaken/none ship astern adds nothing.
    world = make_world(own(), ships=[(2000.0, 50.0, math.pi, 5.0),
                                     (-500.0, 300.0, 0.0, 3.0)])
    term = ColregTerm(CFG)
    assert term(transition(world)) == 0.0
    assert 0 not in term.situations()
    assert term.situations()[1] not in (enc.HEAD_ON, enc.CROSSING_GIVE_WAY,
                                        enc.CROSSING_STAND_ON)


@pytest.mark.parametrize("name", ["qualitative", "risk"])
def test_reward_total_includes_term(name):
    world = make_world(own(), ships=[(1000.0, 1000.0, -math.pi / 2, 10.0)])
    base = make_reward(name).terms(transition(world))
    with_term = make_reward(name, colreg={"weight": 2.0}).terms(transition(world))
    assert base.colreg == 0.0
    assert with_term.colreg == pytest.approx(-1.0)                      # 2 x 0.5
    assert with_term.total == pytest.approx(base.total - 1.0)
    assert with_term._replace(colreg=0.0, total=base.total) == base
    # On the collision step the reward is r_coll alone.
    coll = make_reward(name, colreg=True).terms(transition(world, collision=True))
    assert coll.total == coll.collision == -10000.0


def test_bad_options_are_errors():
    with pytest.raises(ConfigError, match="valid keys.*weight"):
        make_reward("qualitative", colreg={"wieght": 1.0})
    with pytest.raises(ConfigError, match="weight"):
        make_reward("risk", colreg={"weight": -1.0})
    with pytest.raises(ConfigError, match="colreg"):
        make_reward("qualitative", colreg=3)
    with pytest.raises(ConfigError):
        ColregTermConfig(preset="nonexistent")


# -- in the encounter envs: the term separates the sides the thesis rewards pay the same -----
def episode_colreg_return(scenario: str, manoeuvre: str, seed: int = 0) -> float:
    env = gym.make(scenario, reward="qualitative", reward_options={"colreg": {}})
    obs, _ = env.reset(seed=seed)
    pol = make_scripted(manoeuvre)
    if hasattr(pol, "reset"):
        pol.reset(env.unwrapped)
    total, done = 0.0, False
    while not done:
        obs, _, term, trunc, info = env.step(pol.act(obs))
        total += info["reward_terms"]["colreg"]
        done = term or trunc
    env.close()
    return total


def test_encounters_penalise_the_wrong_side_only():
    stbd = episode_colreg_return("colav/HeadOn-v0", "starboard_early")
    port = episode_colreg_return("colav/HeadOn-v0", "port_early")
    assert stbd > -5.0                 # passes port to port: (almost) no penalty
    assert port < -50.0                # starboard to starboard: penalised for many steps
    give_way = episode_colreg_return("colav/CrossingStarboard-v0", "starboard_early")
    ahead = episode_colreg_return("colav/CrossingStarboard-v0", "cross_ahead")
    assert give_way > ahead + 50.0


def test_env_reward_terms_sum_with_term():
    env = gym.make("colav/CrossingPort-v0", reward="risk", reward_options={"colreg": True})
    env.reset(seed=1)
    for _ in range(50):
        _, r, _, _, info = env.step(np.array([1.0, 0.0]))
        t = info["reward_terms"]
        assert r == pytest.approx(t["lam"] * t["path"] + (1 - t["lam"]) * (t["static"]
                                  + t["dynamic"]) + t["existence"] + t["colreg"])
    env.close()


def test_crossing_range_limits_the_crossing_penalty():
    # A crossing ship latched at 1.4 km, then 1.2 km away: counted with the default 1.5 km
    # crossing range, not with a 1 km one, always with 1e9 (the stage-2 setting).
    ship = [(1000.0, 1000.0, -math.pi / 2, 10.0)]           # 1414 m, collision course
    for rng, expected in ((1500.0, -0.5), (1000.0, 0.0), (1e9, -0.5)):
        term = ColregTerm(ColregTermConfig(crossing_range=rng))
        assert term(transition(make_world(own(), ships=ship))) == pytest.approx(expected)
