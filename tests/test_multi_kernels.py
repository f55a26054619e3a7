"""The multi-ship core's compiled paths (own-ship step, reward loops) give its numpy results
bit for bit, step by step."""

from __future__ import annotations

import numpy as np
import pytest

from colav import kernels
from colav.multi.core import MultiShipCore
from colav.policies import LOSPolicy
from colav.rewards import _kernels as RK


def _episode(reward: str, compiled_reward: bool, compiled_dynamics: bool, monkeypatch,
             steps: int = 80, n: int = 6):
    monkeypatch.setattr(kernels, "DYNAMICS_ENABLED", compiled_dynamics)
    core = MultiShipCore(n_ships=n, reward=reward, judge=False,
                         scenario_options={"start_distance": (1200.0, 1500.0)})
    core.reward_fn.compiled = compiled_reward
    los = LOSPolicy()
    obs, _ = core.reset(seed=3)
    out = [obs]
    for _ in range(steps):
        obs, rew, term, trunc, info = core.step_arrays(los.act(obs))
        out += [obs, rew, term, trunc, np.stack(list(info["reward_terms"].values()))]
        if core._over:
            break
    return out


@pytest.mark.skipif(not (RK.EXACT and kernels.DYNAMICS_ENABLED),
                    reason="numba missing or numpy's transcendentals are not libm's")
@pytest.mark.parametrize("reward", ["qualitative", "risk"])
def test_compiled_multi_core_equals_numpy_bit_for_bit(reward, monkeypatch):
    ref = _episode(reward, False, False, monkeypatch)
    new = _episode(reward, True, True, monkeypatch)
    assert len(ref) == len(new) > 100
    for a, b in zip(ref, new):
        assert np.array_equal(a, b)
    # the ships met: some seat sensed another (lambda < 1 somewhere, a dynamic term)
    assert any(np.any(t[2] != 0.0) for t in ref[5::5])


def test_multi_core_switches_compiled_rewards_on_where_exact(monkeypatch):
    core = MultiShipCore(n_ships=2, judge=False)
    assert core.reward_fn.compiled is (True if RK.MULTI_DEFAULT else None)
    monkeypatch.setattr(RK, "MULTI_DEFAULT", False)
    assert MultiShipCore(n_ships=2, judge=False).reward_fn.compiled is None
