"""The SB3 adapter over the native vector env gives SB3 what DummyVecEnv + Monitor +
EpisodeStats over single envs gave it: the same observations, rewards, dones, terminal
observations and episode statistics (monitor rows), for the same seeds."""

from __future__ import annotations

import csv
import functools

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from colav.envs.wrappers import EPISODE_KEYS  # noqa: E402
from colav.training.ppo import _make_env  # noqa: E402
from colav.training.sb3_vec import SB3ColavVecEnv  # noqa: E402


def _rows(path):
    with open(path, encoding="utf-8") as fh:
        next(fh)  # the JSON header line
        return [{k: float(v) for k, v in r.items() if k != "t"} for r in csv.DictReader(fh)]


@pytest.mark.parametrize("env_id", ["colav/MovingObstacles-v0", "colav/Froan-v0"])
def test_adapter_equals_dummy_vec_env_with_monitor(env_id, tmp_path):
    n, kw = 3, {"config": {"max_episode_steps": 12}}
    a = SB3ColavVecEnv(env_id, n, monitor_paths=[str(tmp_path / f"a{r}") for r in range(n)],
                       reward="qualitative", **kw)
    b = DummyVecEnv([functools.partial(_make_env, env_id, "qualitative", kw,
                                       str(tmp_path / f"b{r}")) for r in range(n)])
    a.seed(5)
    b.seed(5)
    oa, ob = a.reset(), b.reset()
    assert np.array_equal(oa, ob)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(30):
        act = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        oa, ra, da, ia = a.step(act)
        ob, rb, db, ib = b.step(act)
        assert np.array_equal(oa, ob) and np.array_equal(ra, rb) and np.array_equal(da, db)
        for i in np.flatnonzero(da):
            ends += 1
            assert np.array_equal(ia[i]["terminal_observation"], ib[i]["terminal_observation"])
            assert ia[i]["TimeLimit.truncated"] == ib[i]["TimeLimit.truncated"]
            assert ia[i]["episode"]["l"] == ib[i]["episode"]["l"]
            assert ia[i]["episode"]["r"] == pytest.approx(ib[i]["episode"]["r"], abs=1e-5)
            for k in EPISODE_KEYS:
                assert ia[i][k] == pytest.approx(ib[i][k], rel=1e-12, abs=1e-12), k
    assert ends >= n
    a.close()
    b.close()
    for r in range(n):
        ra, rb = _rows(tmp_path / f"a{r}.monitor.csv"), _rows(tmp_path / f"b{r}.monitor.csv")
        assert len(ra) == len(rb) >= 1
        for x, y in zip(ra, rb):
            for k in y:
                assert x[k] == pytest.approx(y[k], rel=1e-6, abs=1e-6), k
