"""Bit-for-bit regression: every registered env with default settings plays the same episodes.

The shipped agents' acceptance figures depend on the default envs, so refactoring the config
tree, the scenarios or the registration must not change a single bit of what they produce. The
hashes below are recorded by running this file as a script (``python
tests/test_env_regression.py``); a deliberate change of the default behaviour must update them
and say so in the commit. They were recorded before the config-tree refactor (issue 16) and
again with the batched core (issue [2.3]), which changed the last bits only: the goal distance
is numpy's ``hypot`` (not Python's ``math.hypot``), the reward's ray sums are per-member sums in
ray order (not a BLAS ``dot``) and the risk CRI is computed in array form; the largest change of
any observation, reward or info value over the 16 rollouts was 1.4e-14, with the same steps,
terminations and truncations (measured against commit f7e579a).

Each fingerprint covers a fixed-seed rollout with fixed (or fixed pseudo-random) actions:
every observation (float32 bytes), reward, terminated/truncated flag and the scalar info
fields, up to the end of the episode or ``n`` steps, then the first observation after a
seedless ``reset()``. Some cases run into a collision (terminated) or to the step limit
(truncated: 1500 steps for the encounters, 2000 for the training sea). The numbers are
floating point results of this platform's numpy; they are compared exactly.
"""

from __future__ import annotations

import hashlib

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401

INFO_KEYS = ("collision", "reached_goal", "progress", "cross_track_error", "goal_distance",
             "time")


def fingerprint(env_id: str, seed: int, n: int, action=None) -> tuple[str, int, bool, bool]:
    """(sha256 prefix, steps, last terminated, last truncated) of a recorded rollout."""
    env = gym.make(env_id)
    rng = np.random.default_rng(1234)
    h = hashlib.sha256()
    obs, info = env.reset(seed=seed)
    h.update(np.asarray(obs, np.float32).tobytes())
    term = trunc = False
    steps = 0
    for _ in range(n):
        a = (rng.uniform(-1, 1, 2) if action is None else np.asarray(action)).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        steps += 1
        h.update(np.asarray(obs, np.float32).tobytes())
        h.update(np.array([r, term, trunc, *(float(info[k]) for k in INFO_KEYS),
                           *info["reward_terms"].values()], np.float64).tobytes())
        if term or trunc:
            break
    obs, info = env.reset()  # the next episode, drawn from the env RNG
    h.update(np.asarray(obs, np.float32).tobytes())
    env.close()
    return h.hexdigest()[:20], steps, bool(term), bool(trunc)


CASES = {
    # (env id, seed, max steps, fixed action or None for random):
    #     (hash, steps, terminated, truncated), recorded with the batched core (issue [2.3])
    ('colav/MovingObstacles-v0', 3, 300, None):
        ('b33b46f52e9c78d5267e', 300, False, False),
    ('colav/HeadOn-v0', 3, 300, None):
        ('b3cebd4edd42758af467', 300, False, False),
    ('colav/CrossingPort-v0', 3, 300, None):
        ('3c634f142d00cb43c828', 300, False, False),
    ('colav/CrossingStarboard-v0', 5, 200, None):
        ('acc0f1bacb36c17f7add', 200, False, False),
    ('colav/Overtaking-v0', 5, 200, None):
        ('1f1146890513ec65a200', 200, False, False),
    ('colav/Overtaken-v0', 5, 200, None):
        ('4b604e3d55d713e0b9dd', 200, False, False),
    ('colav/Curriculum-v0', 4, 300, None):
        ('dbfbec81d578acbd6a33', 300, False, False),
    ('colav/Froan-v0', 2, 150, None):
        ('2e1f4db077d21508370a', 150, False, False),
    ('colav/Trondheim-v0', 2, 150, None):
        ('33bc810e497f5c7e463f', 150, False, False),
    ('colav/OrlandAgdenes-v0', 2, 150, None):
        ('923b372819f899bcc439', 150, False, False),
    ('colav/GoteborgReplay-v0', 2, 150, None):
        ('6e9fc6e505756950703b', 150, False, False),
    ('colav/HeadOn-v0', 0, 5000, (0.0, 1.0)):
        ('f9d8f738c11d43a0c202', 1500, False, True),
    ('colav/CrossingPort-v0', 1, 5000, (0.3, 1.0)):
        ('9ed23ffe586376a987a8', 1500, False, True),
    ('colav/HeadOn-v0', 2, 5000, (1.0, 0.0)):
        ('932427e9da8c76e581e9', 290, True, False),
    ('colav/CrossingStarboard-v0', 2, 5000, (1.0, 0.0)):
        ('a15b2cd694e3e1b3f8f7', 129, True, False),
    ('colav/MovingObstacles-v0', 1, 5000, (0.0, 0.0)):
        ('4623992f59e39285cff5', 2000, False, True),
}


@pytest.mark.parametrize("case", list(CASES), ids=lambda c: f"{c[0]}-{c[1]}-{c[2]}")
def test_default_env_is_bit_for_bit_unchanged(case):
    assert fingerprint(*case) == CASES[case]


if __name__ == "__main__":
    for case in CASES:
        print(f"    {case!r}: {fingerprint(*case)!r},")
