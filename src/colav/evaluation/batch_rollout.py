"""Many episodes of one env configuration and one policy: :func:`record_episodes`.

Each episode equals :func:`colav.evaluation.rollout.record_episode` on the single env
``ColavEnv(**env_kwargs)`` reset with the same seed, record for record.
"""

from __future__ import annotations

from colav.evaluation.records import EpisodeRecord


def record_episodes(env_kwargs: dict, policy, seeds, max_steps: int | None = None,
                    policy_name: str | None = None) -> list[EpisodeRecord]:
    """Record one episode per seed of ``policy`` (a :func:`colav.policies.resolve` spec or
    object) in ``ColavEnv(**env_kwargs)``; the records come back in ``seeds`` order, and
    ``records[k].meta["scenario_params"]`` holds that episode's scenario ``last_params``."""
    from colav.envs.colav_env import ColavEnv
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    pol, name = resolve(policy)
    env = ColavEnv(**env_kwargs)
    out = []
    for s in seeds:
        rec = record_episode(env, pol, seed=int(s), max_steps=max_steps,
                             policy_name=policy_name or name)
        rec.meta["scenario_params"] = dict(getattr(env.scenario, "last_params", {}) or {})
        out.append(rec)
    env.close()
    return out
