"""The policy protocol: what every policy in colav implements.

A policy steers the own ship from the standard observation. It has two methods:

* ``reset(env)`` -- called by the rollout loop (:func:`colav.evaluation.rollout.record_episode`)
  once at the start of every episode, right after ``env.reset(seed=...)`` and before the first
  ``act``. ``env`` is the Gymnasium env (any wrapper of a
  :class:`colav.envs.colav_env.ColavEnv`); a policy may keep it and read the world from
  ``env.unwrapped`` the way an AIS or radar plot would (the scripted manoeuvres read target
  ranges, ``los-path`` reads the reference path). A stateless policy ignores it.
* ``act(obs) -> action`` -- one observation ``(obs_dim,)`` gives one action ``(2,)``:
  ``[thrust, yaw]`` in ``[-1, 1]``. A policy with ``batched = True`` also takes a batch
  ``(n, obs_dim)`` and returns ``(n, 2)``, row by row the same actions as ``n`` single calls.

Which policies are batched: the observation LOS baseline ``los``
(:class:`~colav.policies.los.LOSPolicy`), the shipped agents and any agent directory
(:class:`~colav.policies.mlp.NumpyPolicy`) and SB3 ``.zip`` agents
(:class:`~colav.policies.sb3.SB3Policy`). Not batched: the scripted manoeuvres
(:class:`~colav.policies.scripted.TurnAndReturn`, one episode's state each) and ``los-path``
(:class:`~colav.policies.los.PathLOSPolicy`, reads one env's path).

An object with only ``act(obs)``, or a plain callable ``obs -> action``, is accepted wherever a
policy is (it is treated as stateless: nothing to reset).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Policy(Protocol):
    """``reset(env)`` at every episode start, then ``act(obs) -> action`` each step."""

    def reset(self, env: Any) -> None:
        """Start a new episode in ``env`` (called after ``env.reset``, before the first act)."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Action ``[thrust, yaw]`` in ``[-1, 1]`` for observation ``obs``."""


def is_batched(policy: Any) -> bool:
    """Whether ``policy.act`` takes a batch of observations ``(n, obs_dim)``."""
    return bool(getattr(policy, "batched", False))


def act_function(policy: Any) -> Callable[[np.ndarray], np.ndarray]:
    """The ``obs -> action`` function of a policy object or plain callable."""
    if hasattr(policy, "act"):
        return policy.act
    if callable(policy):
        return policy
    raise TypeError(f"a policy needs an act(obs) method or must be callable, got "
                    f"{type(policy).__name__}")


def reset_policy(policy: Any, env: Any) -> None:
    """Call ``policy.reset(env)`` if the policy has one (plain callables have nothing to reset)."""
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset(env)
