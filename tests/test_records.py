"""EpisodeRecord: recording, save/load round trip, clear errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.evaluation import EpisodeRecord, record_episode
from colav.policies import LOSPolicy


def test_record_and_roundtrip(tmp_path):
    env = gym.make("colav/MovingObstacles-v0")
    rec = record_episode(env, LOSPolicy(), seed=3, max_steps=150)
    T = rec.n_steps
    assert 0 < T <= 150
    assert rec.own.shape == (T + 1, 6) and rec.t.shape == (T + 1,)
    assert rec.ship_pos.shape == (T + 1, 17, 2)
    assert np.allclose(np.diff(rec.t), 1.0)
    # Constant-velocity ships: recorded positions advance by velocity * dt.
    assert np.allclose(rec.ship_pos[1] - rec.ship_pos[0], rec.ship_vel[0] * 1.0)
    assert set(rec.reward_terms) >= {"path", "static", "dynamic", "total", "lam"}
    assert np.allclose(rec.reward_terms["total"], rec.rewards)
    path = rec.save(tmp_path / "ep")
    back = EpisodeRecord.load(path)
    for k in ("t", "own", "actions", "rewards", "ship_pos", "path", "circles"):
        assert np.array_equal(getattr(back, k), getattr(rec, k))
    assert back.meta == rec.meta and back.meta["seed"] == 3
    # Same seed and policy: the same record, bit for bit.
    again = record_episode(gym.make("colav/MovingObstacles-v0"), LOSPolicy(), seed=3,
                           max_steps=150)
    assert np.array_equal(again.own, rec.own)


def test_load_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.npz"):
        EpisodeRecord.load(tmp_path / "nope.npz")
    bad = tmp_path / "bad.npz"
    np.savez(bad, x=np.zeros(3))
    with pytest.raises(ValueError, match="bad.npz"):
        EpisodeRecord.load(bad)
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="junk.npz"):
        EpisodeRecord.load(junk)
