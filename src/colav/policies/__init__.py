"""Policies: who steers the own ship. One protocol, one resolver, one home for every policy.

* The protocol (:class:`Policy`, documented in :mod:`colav.policies.base`): ``reset(env)`` at
  every episode start -- called by the rollout loop
  :func:`colav.evaluation.rollout.record_episode`, never by its callers -- and
  ``act(obs) -> [thrust, yaw]``; policies with ``batched = True`` also take ``(n, obs_dim)``
  and return ``(n, 2)``.
* The resolver (:func:`resolve`, :mod:`colav.policies.registry`): one name space for the scripted
  manoeuvres, the LOS baselines, the shipped agents, agent directories, SB3 ``.zip`` files and
  ``module:Class``; every CLI command resolves ``--policy`` through it, and :func:`register`
  adds a name.
* The policies (name -> class, module; batched or not):

  - ``los`` -> :class:`LOSPolicy` (:mod:`.los`), batched;
  - ``los-path`` -> :class:`PathLOSPolicy` (:mod:`.los`), not batched (reads one env's path);
  - ``hold_course``, ``starboard_early``, ... (:data:`SCRIPTED_POLICIES`) ->
    :class:`TurnAndReturn` (:mod:`.scripted`), not batched (one episode's state);
  - ``qualitative``, ``risk`` and agent directories -> :class:`NumpyPolicy` (:mod:`.mlp`),
    batched;
  - ``path/to/model.zip`` -> :class:`SB3Policy` (:mod:`.sb3`, torch imported lazily), batched.

Importing this package needs numpy only (no gymnasium, no torch).
"""

from colav.policies.base import Policy, act_function, is_batched, reset_policy
from colav.policies.los import LOSPolicy, PathLOSPolicy
from colav.policies.mlp import NumpyPolicy
from colav.policies.registry import (
    SPEC_FORMS,
    PolicyEntry,
    policy_entries,
    policy_help,
    policy_names,
    register,
    resolve,
    unregister,
)
from colav.policies.sb3 import SB3Policy
from colav.policies.scripted import SCRIPTED_POLICIES, TurnAndReturn, make_scripted

__all__ = [
    "SCRIPTED_POLICIES",
    "SPEC_FORMS",
    "LOSPolicy",
    "NumpyPolicy",
    "PathLOSPolicy",
    "Policy",
    "PolicyEntry",
    "SB3Policy",
    "TurnAndReturn",
    "act_function",
    "is_batched",
    "make_scripted",
    "policy_entries",
    "policy_help",
    "policy_names",
    "register",
    "reset_policy",
    "resolve",
    "unregister",
]
