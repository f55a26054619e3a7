"""colav.multi: the multi-ship PettingZoo ParallelEnv (issue [2.6], part 1)."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from colav.config import ConfigError  # noqa: E402
from colav.multi import parallel_env  # noqa: E402
from colav.multi.core import FrozenShips, MultiShipCore  # noqa: E402
from colav.multi.scenes import SeaConfig, sea_scene  # noqa: E402
from colav.world.world import World  # noqa: E402

FULL = np.array([1.0, 0.0])


def _step_all(env, action=FULL):
    return env.step({a: action for a in env.agents})


def test_pettingzoo_api_and_seed_tests():
    from pettingzoo.test import parallel_api_test, parallel_seed_test

    parallel_api_test(parallel_env(n_ships=3), num_cycles=40)
    parallel_seed_test(lambda: parallel_env(n_ships=3), num_cycles=20)


def test_defaults_give_four_learners_with_single_env_spaces():
    from colav.envs.colav_env import ColavEnv

    env = parallel_env()
    single = ColavEnv()
    assert env.possible_agents == ["ship_0", "ship_1", "ship_2", "ship_3"]
    obs, infos = env.reset(seed=3)
    for a in env.possible_agents:
        assert env.observation_space(a) == single.observation_space
        assert env.action_space(a) == single.action_space
        assert obs[a].shape == (34,) and obs[a].dtype == np.float32
        assert env.observation_space(a).contains(obs[a])
        assert set(infos[a]) >= {"collision", "reached_goal", "progress", "reward_terms"}


def test_sea_paths_cross_at_the_origin_without_offset():
    sc = SeaConfig(n_ships=6, offset_std=0.0, start_distance=(3000.0, 3500.0))
    scene = sea_scene(np.random.default_rng(5), sc, 12.55, 2.9)
    starts = []
    for v in scene.vessels:
        path = v.path
        r = math.hypot(*path.start)
        assert 3000.0 <= r <= 3500.0
        # the origin lies on the straight path, at the start distance along it
        s = path.closest(0.0, 0.0)
        assert abs(path.cross_track_error(0.0, 0.0, s)) < 1e-6
        assert s == pytest.approx(r, abs=1.0)
        assert path.length == pytest.approx(2 * r, abs=1.0)  # the goal as far beyond
        starts.append(path.start)
    d = [math.dist(a, b) for i, a in enumerate(starts) for b in starts[i + 1:]]
    assert min(d) >= sc.min_start_distance


def test_same_seed_same_episode_bit_for_bit():
    def run(seed):
        env = parallel_env(n_ships=4)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        out = [np.stack([obs[a] for a in env.possible_agents])]
        for _ in range(30):
            acts = {a: rng.uniform(-1, 1, 2) for a in env.agents}
            obs, rew, *_ = env.step(acts)
            out.append(np.stack([obs[a] for a in env.possible_agents]))
            out.append(np.array([rew[a] for a in env.possible_agents]))
        return out, env.core.sim.X.copy()

    a, xa = run(7)
    b, xb = run(7)
    c, _ = run(8)
    assert all(np.array_equal(p, q) for p, q in zip(a, b))
    assert np.array_equal(xa, xb)
    assert not np.array_equal(a[0], c[0])


def _single_obs(core: MultiShipCore, j: int, s_prev=None) -> np.ndarray:
    """Seat j's observation recomputed by a single ColavEnv whose world is seat j's picture:
    its own ship and path, and the other vessels frozen as target ships."""
    from colav.envs.colav_env import ColavEnv

    env = ColavEnv(reward=core.reward_fn.name)
    env.reset(seed=0)
    X = core.sim.X
    sv = np.array(core.steered)
    pos = np.column_stack([X[0], X[1]])
    vel = np.column_stack([X[3] * np.cos(X[2]) - X[4] * np.sin(X[2]),
                           X[3] * np.sin(X[2]) + X[4] * np.cos(X[2])])
    others = [k for k in range(len(sv)) if k != j]
    ships = FrozenShips.at_state(pos[others], vel[others], X[2, others],
                                 core.lengths[sv[others]], core.beams[sv[others]])
    o = core.sim.state(j)
    w = World(path=core.scene.vessels[core.steered[j]].path, own=o,
              hull_length=core.lengths[core.steered[j]],
              hull_beam=core.beams[core.steered[j]], ships=ships,
              time=float(core.sim.time[j]))
    env.sim.load_world(0, w)
    if s_prev is not None:  # the windowed path search from the previous step, as the seat's
        env.sim.s[0] = s_prev
        env.sim.fresh[0] = False
    ev = env.sim.evaluate(np.zeros(1, np.intp), env.sim.X.copy(), np.zeros((1, 2)))
    return ev.obs[0]


def test_seat_observation_equals_the_single_env_of_that_ship():
    # start close together so that every ship senses the others
    core = MultiShipCore(n_ships=5, scenario_options={"start_distance": (700.0, 900.0),
                                                      "min_start_distance": 200.0})
    obs, _ = core.reset(seed=2)
    for j in (0, 3):
        assert np.array_equal(obs[j], _single_obs(core, j))
    assert (obs[:, 6:-1:3] > 0).any()  # a ship is in view: the check covers the sensing
    rng = np.random.default_rng(1)
    for _ in range(25):
        s_prev = core.sim.s.copy()
        obs, *_ = core.step_arrays(rng.uniform(-1, 1, (5, 2)))
    for j in (0, 2, 4):
        if core.active[j]:
            assert np.array_equal(obs[j], _single_obs(core, j, s_prev[j]))


def test_fixed_policy_seats_act_as_an_outside_agent_on_their_observation():
    """A shipped agent in seats 0 and 3 inside the env gives exactly the episode of an
    all-learner env whose seats 0 and 3 are driven from outside by the same agent."""
    from colav.policies import resolve

    roles = ["qualitative", "learner", "learner", "qualitative"]
    inside = parallel_env(roles=roles)
    outside = parallel_env(n_ships=4)
    assert inside.possible_agents == ["ship_1", "ship_2"]
    oi, _ = inside.reset(seed=4)
    oo, _ = outside.reset(seed=4)
    agents = {a: resolve("qualitative")[0] for a in ("ship_0", "ship_3")}
    for _ in range(40):
        if not inside.agents:
            break
        acts = {a: np.array([0.7, 0.1]) for a in inside.agents}
        oi, ri, *_ = inside.step(acts)
        out_acts = {**acts, **{a: p.act(oo[a]) for a, p in agents.items()
                               if a in outside.agents}}
        oo, ro, *_ = outside.step(out_acts)
        for a in oi:
            assert np.array_equal(oi[a], oo[a])
            assert ri[a] == ro[a]
    assert np.array_equal(inside.core.sim.X, outside.core.sim.X)
    assert np.abs(inside.core.sim.X[5, [0, 3]]).max() > 0  # the agents did steer


def test_baseline_and_scripted_seats_run():
    env = parallel_env(roles=["learner", "sbmpc", "starboard_early", "rules"])
    env.reset(seed=0)
    for _ in range(5):
        _step_all(env)
    assert env.core.sim.steps[0] == 5


@pytest.mark.parametrize("bad, match", [
    ({"ship_0": [np.nan, 0.0]}, "ship_0"),
    ({"ship_1": [1.5, 0.0]}, "ship_1"),
    ({"ship_2": [0.0, 0.0, 0.0]}, "ship_2"),
])
def test_bad_actions_name_the_agent(bad, match):
    env = parallel_env(n_ships=3)
    env.reset(seed=0)
    x0 = env.core.sim.X.copy()
    acts = {a: FULL for a in env.agents}
    acts.update(bad)
    with pytest.raises(ValueError, match=match):
        env.step(acts)
    assert np.array_equal(env.core.sim.X, x0)  # nothing moved
    with pytest.raises(ValueError, match="ship_1.*no action"):
        env.step({"ship_0": FULL, "ship_2": FULL})
    with pytest.raises(ValueError, match="ship_9"):
        env.step({**{a: FULL for a in env.agents}, "ship_9": FULL})


def test_head_on_collision_ends_both_seats_and_leaves_stopped_hulls():
    # Imazu 1: head-on on a common CPA; both hold course at full speed and collide
    env = parallel_env(scenario="case", suite="imazu", case="imazu-01")
    env.reset(seed=0)
    ended = {}
    for _ in range(400):
        obs, rew, term, trunc, infos = _step_all(env)
        ended.update({a: infos[a] for a in term if term[a] or trunc[a]})
        if not env.agents:
            break
    assert set(ended) == {"ship_0", "ship_1"}
    assert all(i["collision"] for i in ended.values())
    core = env.core
    assert np.array_equal(core.Vel, np.zeros((2, 2)))  # stopped, for the other's rows too
    assert np.array_equal(core.sim.vel[:, 0], np.zeros((2, 2)))
    for a, i in ended.items():
        (v,) = i["verdicts"]  # one verdict: against the other vessel
        assert v.situation == "head_on"
        assert v.clearance == 0.0 and v.hard_violation
    with pytest.raises(RuntimeError):
        env.step({})


def test_terminated_ship_stays_in_the_scene_stopped():
    core = MultiShipCore(n_ships=3)
    core.reset(seed=1)
    core.step_arrays(np.tile(FULL, (3, 1)))
    # end seat 1 by hand as a goal would, then step on: its hull stays, at rest
    core.active[1] = False
    core.frozen[:, 1] = core.sim.X[:, 1]
    core.frozen[3:, 1] = 0.0
    p1 = core.sim.X[:2, 1].copy()
    for _ in range(5):
        obs, rew, term, trunc, info = core.step_arrays(np.tile(FULL, (3, 1)))
    assert np.array_equal(core.sim.X[:2, 1], p1)
    assert np.array_equal(core.P[1], p1) and np.array_equal(core.Vel[1], [0.0, 0.0])
    assert rew[1] == 0.0 and not info["active"][1] and info["active"][0]
    # seat 0's rows hold vessel 1 where it stopped (row 0 = vessel 1)
    assert np.array_equal(core.sim.pos[0, 0], p1)


def test_ais_seat_replays_its_recorded_track():
    env = parallel_env(scenario="case", suite="ais", case="boston-head-on",
                       roles=["learner", "ais"])
    env.reset(seed=0)
    core = env.core
    assert env.possible_agents == ["ship_0"]
    times, xy = core.scene.vessels[1].track
    for _ in range(30):
        _step_all(env)
    t = float(core.sim.time[0])
    expect = [np.interp(t, times, xy[:, 0]), np.interp(t, times, xy[:, 1])]
    assert core.P[1] == pytest.approx(expect, abs=1e-6)
    # ship 0 senses the replayed ship in its rows at the same place
    assert np.array_equal(core.sim.pos[0, 0], core.P[1])


def test_ais_role_needs_a_track():
    env = parallel_env(roles=["learner", "ais", "learner", "learner"])
    with pytest.raises(ConfigError, match="ship_1.*no recorded track"):
        env.reset(seed=0)


@pytest.mark.parametrize("kwargs, match", [
    ({"roles": ["learner", "learner"]}, "2 roles for 4 seats"),
    ({"roles": ["learner", "no_such_policy", "learner", "learner"]}, "ship_1"),
    ({"roles": "qualitative"}, "no 'learner'"),
    ({"scenario": "harbour"}, "unknown scenario"),
    ({"scenario": "case"}, "suite= and case="),
    ({"scenario": "case", "suite": "imazu", "case": "imazu-01", "n_ships": 3}, "2 vessels"),
])
def test_bad_configuration_is_named(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        parallel_env(**kwargs)


def test_imazu_case_gives_every_target_its_own_path_through_the_meeting_point():
    env = parallel_env(scenario="case", suite="imazu", case="imazu-22")
    env.reset(seed=0)
    core = env.core
    assert len(env.possible_agents) == core.n_vessels == 4
    o = core.scene.vessels[0]
    for v in core.scene.vessels[1:]:
        # straight path along the start heading
        assert math.cos(v.path.angle(0.0) - v.state.psi) == pytest.approx(1.0, abs=1e-12)
        assert -math.pi <= v.state.psi <= math.pi
        assert v.path.start == pytest.approx((v.state.x, v.state.y))
        # its meeting point with the own ship (common CPA of Imazu's geometry) is on it:
        # the own ship's position on its straight course at the target's CPA time
        rel = np.array([v.state.x - o.state.x, v.state.y - o.state.y])
        vrel = v.state.u * np.array([math.cos(v.state.psi), math.sin(v.state.psi)]) \
            - o.state.u * np.array([math.cos(o.state.psi), math.sin(o.state.psi)])
        tc = -rel @ vrel / (vrel @ vrel)
        mx = o.state.x + o.state.u * math.cos(o.state.psi) * tc
        my = o.state.y + o.state.u * math.sin(o.state.psi) * tc
        s = v.path.closest(mx, my)
        assert abs(v.path.cross_track_error(mx, my, s)) < 1.0
        assert v.path.length - s == pytest.approx(2000.0, abs=2.0)  # the goal beyond


def test_coastal_area_gives_land_and_track_paths():
    env = parallel_env(scenario="coastal", area="trondheim", n_ships=3)
    env.reset(seed=0)
    core = env.core
    assert core.sim.has_land.all()
    for k in (1, 2):
        v = core.scene.vessels[k]
        assert v.path.start == pytest.approx((v.state.x, v.state.y))
        times, xy = v.track
        assert len(v.path.waypoints) >= 2
    _step_all(env)


def test_hold_ship_rows_survive_advance_and_load_world_releases_them():
    core = MultiShipCore(n_ships=3)
    core.reset(seed=0)
    sim = core.sim
    assert sim.held.all() and sim.obj_ships.all() and (sim.nships == 2).all()
    before = sim.pos.copy()
    sim.advance(np.zeros((3, 2)))
    assert np.array_equal(sim.pos, before)  # advance did not copy from the worlds
    sim.load_world(0, core.sim.worlds[0])
    assert not sim.held[0] and sim.held[1:].all()


def test_import_colav_does_not_import_multi_or_pettingzoo():
    code = ("import sys, colav, colav.envs; "
            "assert 'colav.multi' not in sys.modules and 'pettingzoo' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_missing_pettingzoo_names_the_extra():
    code = ("import sys; sys.modules['pettingzoo'] = None\n"
            "from colav.multi import MultiShipCore\n"  # the array core needs no PettingZoo
            "try:\n    from colav.multi import parallel_env; parallel_env()\n"
            "except ImportError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout
    assert 'pip install -e ".[multi]"' in out
