"""Real-coastline scenarios and the Göteborg replay: paths, traffic, spaces, speed, feasibility."""


import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.data.coast import load_region, polyline_clearance
from colav.envs import coastal
from colav.envs.colav_env import EnvConfig

COAST = [coastal.TrondheimScenario, coastal.OrlandAgdenesScenario, coastal.FroanScenario]
IDS = ["colav/Trondheim-v0", "colav/OrlandAgdenes-v0", "colav/Froan-v0",
       "colav/GoteborgReplay-v0"]


@pytest.mark.parametrize("cls", COAST)
def test_own_path_in_water_with_clearance(cls):
    sc = cls(EnvConfig(), traffic=False)
    s = np.linspace(0.0, sc.path.length, int(sc.path.length / 5.0))
    clear = sc.region.clearance(sc.path.positions(s))
    assert clear.min() >= sc.path_clearance


def test_unadjusted_froan_path_would_ground():
    """The adjustment is needed: the smoothed thesis path itself crosses islets."""
    sc = coastal.FroanScenario(EnvConfig(), traffic=False, adjusted_path=False)
    s = np.linspace(0.0, sc.path.length, 4000)
    assert sc.region.clearance(sc.path.positions(s)).min() < 1.0
    adj = np.array(coastal.ADJUSTED_PATHS["froan"])
    thesis = np.array(coastal.THESIS_PATHS["froan"])
    assert all(any(np.array_equal(t, a) for a in adj) for t in thesis)  # only insertions


@pytest.mark.parametrize("cls", COAST)
def test_traffic_never_starts_on_or_crosses_land(cls):
    sc = cls(EnvConfig())
    reg = sc.region
    n_total = 0
    for seed in range(40):
        w = sc.build(np.random.default_rng(seed), EnvConfig())
        ships = w.ships
        assert len(ships) > 0
        for k, (times, xy) in enumerate(ships.tracks):
            half = ships.lengths[k] / 2.0
            assert polyline_clearance(reg, xy) >= half, (seed, k)
            assert np.all(np.diff(times) > 0)
            n_total += 1
        assert not np.any(w.polygons.contains_points(ships.position))
    assert n_total >= 40 * sc.n_range[0]


@pytest.mark.parametrize("cls", COAST)
def test_traffic_is_random_per_episode_and_synthetic(cls):
    sc = cls(EnvConfig())
    a = sc.build(np.random.default_rng(1), EnvConfig()).ships
    b = sc.build(np.random.default_rng(1), EnvConfig()).ships
    c = sc.build(np.random.default_rng(2), EnvConfig()).ships
    assert np.array_equal(a.p0, b.p0) and np.array_equal(a.lengths, b.lengths)
    assert not (len(a) == len(c) and np.array_equal(a.p0, c.p0))
    assert sc.synthetic_traffic and "synthetic" in sc.traffic_note


def test_traffic_character_per_area():
    cfg = EnvConfig()
    tr = coastal.TrondheimScenario(cfg)
    fr = coastal.FroanScenario(cfg)
    L_tr = np.concatenate([tr.build(np.random.default_rng(s), cfg).ships.lengths
                           for s in range(20)])
    L_fr = np.concatenate([fr.build(np.random.default_rng(s), cfg).ships.lengths
                           for s in range(20)])
    n_fr = [len(fr.build(np.random.default_rng(s), cfg).ships) for s in range(20)]
    assert np.median(L_tr) > 60.0  # mainly larger vessels
    assert L_fr.max() <= 25.0 and max(n_fr) <= 4  # light traffic of small vessels


def test_agdenes_has_overtaking_pairs():
    cfg = EnvConfig()
    sc = coastal.OrlandAgdenesScenario(cfg)
    found = 0
    for seed in range(10):
        ships = sc.build(np.random.default_rng(seed), cfg).ships
        slow, fast = ships.tracks[-2], ships.tracks[-1]
        # same lane polyline end, faster ship astern that catches up
        v_slow = np.hypot(*np.diff(slow[1][:2], axis=0)[0]) / np.diff(slow[0][:2])[0]
        v_fast = np.hypot(*np.diff(fast[1][:2], axis=0)[0]) / np.diff(fast[0][:2])[0]
        if np.allclose(slow[1][-1], fast[1][-1]) and v_fast > v_slow + 1.0:
            found += 1
    assert found >= 3


@pytest.mark.parametrize("env_id", IDS)
def test_same_spaces_as_training_env(env_id):
    ref = gym.make("colav/MovingObstacles-v0")
    env = gym.make(env_id)
    assert env.observation_space == ref.observation_space
    assert env.action_space == ref.action_space
    assert env.unwrapped.feature_names == ref.unwrapped.feature_names


@pytest.mark.parametrize("env_id", IDS[:3])
def test_reset_reuses_cached_geometry(env_id, monkeypatch):
    # Reset speed itself is measured by benchmarks/coastal_throughput.py, not asserted here.
    env = gym.make(env_id)
    env.reset(seed=0)
    poly = env.unwrapped.world.polygons

    def no_parse(*a, **k):
        raise AssertionError("reset re-parsed a data file")

    monkeypatch.setattr(np, "load", no_parse)
    for s in range(10):
        env.reset(seed=s)
    assert env.unwrapped.world.polygons is poly


def test_los_path_follower_completes_froan_without_traffic():
    from colav.evaluation.evaluate import PathLOSPolicy

    env = gym.make("colav/Froan-v0", scenario_options={"traffic": False})
    pol = PathLOSPolicy(env)
    obs, _ = env.reset(seed=0)
    for _ in range(2500):
        obs, r, term, trunc, info = env.step(pol.act(obs))
        if term or trunc:
            break
    assert info["reached_goal"] and not info["collision"]


@pytest.mark.slow
@pytest.mark.parametrize("env_id", IDS)
def test_los_path_follower_completes_every_area_without_traffic(env_id):
    from colav.evaluation.evaluate import PathLOSPolicy

    opts = {} if "Goteborg" in env_id else {"traffic": False}
    env = gym.make(env_id, scenario_options=opts)
    pol = PathLOSPolicy(env)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        term = trunc = False
        while not (term or trunc):
            obs, r, term, trunc, info = env.step(pol.act(obs))
        assert info["reached_goal"] and not info["collision"], (env_id, seed)


def test_goteborg_replay_is_real_ais():
    sc = coastal.GoteborgReplayScenario(EnvConfig())
    assert not sc.synthetic_traffic and sc.map_name is None
    assert sc.cpa["distance"] == pytest.approx(380, abs=20)
    w = sc.build(np.random.default_rng(0), EnvConfig())
    assert len(w.ships) == 1 and len(w.polygons) == 0
    other = sc.other
    times, xy = w.ships.tracks[0]
    assert np.allclose(xy, other.xy)  # replayed exactly along its AIS positions
    assert np.allclose(np.diff(times), np.diff(other.t))
    # own path = the ferry's real track, ~ 6 km
    assert 4000 < sc.path.length < 8000
    tanker = coastal.GoteborgReplayScenario(EnvConfig(), own="tanker")
    assert tanker.other.mmsi == 265410000


def test_froan_throughput_smoke():
    """Functional check only; the >= 1,500 steps/s claim is measured by benchmarks/."""
    from colav.evaluation.evaluate import PathLOSPolicy

    env = gym.make("colav/Froan-v0")
    pol = PathLOSPolicy(env)
    obs, info = env.reset(seed=0)
    p0 = info["progress"]
    for k in range(200):
        obs, _, term, trunc, info = env.step(pol.act(obs))
        # 200 s of path following among the islands: no grounding, no goal, no time limit.
        assert not (term or trunc or info["collision"]), k
        assert info["time"] == k + 1.0 and abs(info["cross_track_error"]) < 50.0
    # From rest to 10 m/s: about 1.9 km along the 10 km lane.
    assert 1700.0 < (info["progress"] - p0) * env.unwrapped.world.path.length < 2000.0
