"""The replay path senses with the env's own pipeline: a replayed episode's sector features
equal the observations the agent saw, bit for bit (issue 17, "one pipeline").

The replay rebuilds each recorded sample (own pose, target ships at their recorded position,
velocity and heading, circles, the ``meta["map"]`` land) in a sensing-only
:class:`colav.sim.batch.BatchSim` and senses it with :meth:`~colav.sim.batch.BatchSim.sense`,
the gather and sensing call the env makes; the same inputs through the same arithmetic give
identical floats, so the comparison is exact.
"""

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401 (registers the envs)
from colav.evaluation.records import EpisodeRecord
from colav.evaluation.rollout import record_episode
from colav.plotting.video import record_sensing, record_snapshots
from colav.policies import LOSPolicy
from colav.sensing.pipeline import sector_features


class _Capture:
    """LOS policy that also keeps what the env's sensing produced at every sample it acts on."""

    def __init__(self, env):
        self.inner, self.env, self.obs, self.sector_distance, self.rays = LOSPolicy(), env, [], \
            [], []

    def reset(self, env):
        if hasattr(self.inner, "reset"):
            self.inner.reset(env)

    def act(self, obs):
        base = self.env.unwrapped
        self.obs.append(np.array(obs))
        self.sector_distance.append(base.sector_distance.copy())
        self.rays.append(base.scan.distance.copy())
        return self.inner.act(obs)


@pytest.mark.parametrize("env_id, seed, steps", [("colav/MovingObstacles-v0", 3, 400),
                                                ("colav/Froan-v0", 1, 250)])
def test_replayed_observations_equal_the_agents(env_id, seed, steps, tmp_path):
    env = gym.make(env_id)
    policy = _Capture(env)
    rec = record_episode(env, policy, seed=seed, max_steps=steps)
    env.close()
    T = rec.n_steps
    assert T >= 50
    # The record keeps the observations the agent received (last one included).
    assert rec.obs.shape == (T + 1, 34) and rec.obs.dtype == np.float32
    assert np.array_equal(rec.obs[:T], np.array(policy.obs))
    # Round trip through the file format; the replay works from the loaded file.
    rec = EpisodeRecord.load(rec.save(tmp_path / "ep.npz"))
    sensor = env.unwrapped.config.sensor
    feats, sd, rays = [], [], []
    for _, reading in record_sensing(rec, sensor=sensor):
        feats.append(sector_features(reading, sensor).astype(np.float32))
        sd.append(reading.sector_distance)
        rays.append(reading.scan.distance)
    assert np.array_equal(np.array(feats), rec.obs[:, 6:-1])
    assert np.array_equal(np.array(sd[:T]), np.array(policy.sector_distance))
    assert np.array_equal(np.array(rays[:T]), np.array(policy.rays))
    # The frames draw the same reading.
    snaps = list(record_snapshots(rec, sensor=sensor, every=50))
    for snap, k in zip(snaps, [*range(0, T + 1, 50), T][:len(snaps)]):
        assert np.array_equal(snap.sector_distance, sd[k])
    # The episode senses something (ships or land), so the check is not vacuous.
    assert np.any(rec.obs[:, 6:-1:3] > 0)


def test_older_records_without_obs_still_load(tmp_path):
    env = gym.make("colav/MovingObstacles-v0")
    rec = record_episode(env, LOSPolicy(), seed=0, max_steps=5)
    env.close()
    path = rec.save(tmp_path / "ep.npz")
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "obs"}
    np.savez_compressed(path, **arrays)
    old = EpisodeRecord.load(path)
    assert old.obs.size == 0
    assert len(list(record_sensing(old))) == old.n_steps + 1
