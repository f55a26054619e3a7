"""Bit-for-bit regression: every registered env with default settings plays the same episodes.

The shipped agents' acceptance figures depend on the default envs, so refactoring the config
tree, the scenarios or the registration must not change a single bit of what they produce. The
hashes below were recorded with the code *before* the config-tree refactor (issue 16) by
running this file as a script (``python tests/test_env_regression.py``); a deliberate change of
the default behaviour must update them and say so in the commit.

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
    #     (hash, steps, terminated, truncated), recorded before the issue-16 refactor
    ('colav/MovingObstacles-v0', 3, 300, None):
        ('55149bacd535f43abacd', 300, False, False),
    ('colav/HeadOn-v0', 3, 300, None):
        ('efe7bdfb0cba7c0203a5', 300, False, False),
    ('colav/CrossingPort-v0', 3, 300, None):
        ('b38693b80a8b912f8359', 300, False, False),
    ('colav/CrossingStarboard-v0', 5, 200, None):
        ('acc0f1bacb36c17f7add', 200, False, False),
    ('colav/Overtaking-v0', 5, 200, None):
        ('1f1146890513ec65a200', 200, False, False),
    ('colav/Overtaken-v0', 5, 200, None):
        ('b0a16bb8b9a1585cac87', 200, False, False),
    ('colav/Curriculum-v0', 4, 300, None):
        ('3deb096ce9f04d415063', 300, False, False),
    ('colav/Froan-v0', 2, 150, None):
        ('d9b30b1dba437978e9fb', 150, False, False),
    ('colav/Trondheim-v0', 2, 150, None):
        ('78e97ad54f5327881e3b', 150, False, False),
    ('colav/OrlandAgdenes-v0', 2, 150, None):
        ('01a8cf1059c02d394aff', 150, False, False),
    ('colav/GoteborgReplay-v0', 2, 150, None):
        ('6e9fc6e505756950703b', 150, False, False),
    ('colav/HeadOn-v0', 0, 5000, (0.0, 1.0)):
        ('70ac60ebdc876f9b26c5', 1500, False, True),
    ('colav/CrossingPort-v0', 1, 5000, (0.3, 1.0)):
        ('9ed23ffe586376a987a8', 1500, False, True),
    ('colav/HeadOn-v0', 2, 5000, (1.0, 0.0)):
        ('0a42ecfd02ac0ca075fc', 290, True, False),
    ('colav/CrossingStarboard-v0', 2, 5000, (1.0, 0.0)):
        ('00da4caff19542bb9938', 129, True, False),
    ('colav/MovingObstacles-v0', 1, 5000, (0.0, 0.0)):
        ('4623992f59e39285cff5', 2000, False, True),
}


@pytest.mark.parametrize("case", list(CASES), ids=lambda c: f"{c[0]}-{c[1]}-{c[2]}")
def test_default_env_is_bit_for_bit_unchanged(case):
    assert fingerprint(*case) == CASES[case]


if __name__ == "__main__":
    for case in CASES:
        print(f"    {case!r}: {fingerprint(*case)!r},")
