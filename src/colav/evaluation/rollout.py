"""The rollout loop: run a policy in an env and record the episode as an :class:`EpisodeRecord`.

:func:`record_episode` is the one place that runs a policy's episode lifecycle
(:mod:`colav.policies.base`): ``env.reset(seed)``, then ``policy.reset(env)``, then ``act`` /
``step`` until the episode ends. Every evaluation (``colav evaluate``, ``colav colreg-test``,
``colav reward-landscape``, ``colav rollout``, the demo and the acceptance runs) goes through
it, so a policy sees the same episode start whichever tool runs it; callers never reset a
policy themselves.
"""

from __future__ import annotations

import numpy as np

import colav
from colav.evaluation.records import EpisodeRecord, episode_statistics
from colav.policies.base import act_function, reset_policy


def record_episode(env, policy, seed: int, max_steps: int | None = None,
                   policy_name: str | None = None) -> EpisodeRecord:
    """Run one episode of ``policy`` in ``env`` from ``env.reset(seed=seed)``.

    ``env`` is a Gymnasium env wrapping a :class:`colav.envs.colav_env.ColavEnv`; ``policy`` is a
    :class:`colav.policies.Policy` (its ``reset(env)`` is called here, once, after the env's
    reset and before the first action), an object with only ``act(obs)``, or a plain callable.
    The episode ends when the env terminates or truncates, or after ``max_steps``.
    """
    act = act_function(policy)
    base = env.unwrapped
    obs, info = env.reset(seed=seed)
    reset_policy(policy, env)
    world = base.world
    n = len(world.ships)
    own, t, cte, prog = [tuple(world.own)], [world.time], [info["cross_track_error"]], \
        [info["progress"]]
    ship_pos, ship_vel, ship_head = [world.ships.position.copy()], \
        [world.ships.velocity.copy()], [world.ships.heading.copy()]
    row0 = np.zeros(1, np.intp)  # the env's own distance measure (BatchSim), member 0
    obstacle_dist = [float(base.sim.min_obstacle_distance(row0)[0])]
    observations = [np.array(obs, np.float32, copy=True)]
    actions, rewards, terms = [], [], {}
    term = trunc = False
    steps = 0
    while not (term or trunc):
        a = np.asarray(act(obs), dtype=np.float64)
        obs, r, term, trunc, info = env.step(a)
        steps += 1
        actions.append(a)
        rewards.append(float(r))
        for k, v in info["reward_terms"].items():
            terms.setdefault(k, []).append(float(v))
        own.append(tuple(world.own))
        t.append(world.time)
        cte.append(info["cross_track_error"])
        prog.append(info["progress"])
        ship_pos.append(world.ships.position.copy())
        ship_vel.append(world.ships.velocity.copy())
        ship_head.append(world.ships.heading.copy())
        obstacle_dist.append(float(base.sim.min_obstacle_distance(row0)[0]))
        observations.append(np.array(obs, np.float32, copy=True))
        if max_steps is not None and steps >= max_steps:
            trunc = True
    path = world.path
    s = np.linspace(0.0, path.length, max(2, int(path.length / 10.0) + 1))
    c = world.circles
    meta = {
        "env_id": env.spec.id if env.spec is not None else None,
        "seed": int(seed),
        "scenario": getattr(base.scenario, "name", type(base.scenario).__name__),
        "map": getattr(base.scenario, "map_name", None),
        "synthetic_traffic": bool(getattr(base.scenario, "synthetic_traffic", False)),
        "policy": policy_name or type(policy).__name__,
        "colav_version": colav.__version__,
        "reward": base.reward_fn.name,
        "own_length": world.hull_length,
        "own_beam": world.hull_beam,
        "outcome": {
            "collision": bool(info["collision"]),
            "reached_goal": bool(info["reached_goal"]),
            "truncated": bool(trunc and not term),
        },
        "grounding": bool(info["collision"]) and _grounded(world),
    }
    rec = EpisodeRecord(
        t=np.array(t), own=np.array(own), actions=np.array(actions).reshape(-1, 2),
        rewards=np.array(rewards), cte=np.array(cte, float), progress=np.array(prog, float),
        ship_pos=np.array(ship_pos).reshape(-1, n, 2) if n else np.zeros((len(t), 0, 2)),
        ship_vel=np.array(ship_vel).reshape(-1, n, 2) if n else np.zeros((len(t), 0, 2)),
        ship_heading=np.array(ship_head).reshape(-1, n) if n else np.zeros((len(t), 0)),
        ship_length=world.ships.lengths.copy(), ship_beam=world.ships.beams.copy(),
        path=path.positions(s), circles=np.column_stack([c.centers, c.radii]) if len(c)
        else np.zeros((0, 3)),
        reward_terms={k: np.array(v) for k, v in terms.items()}, meta=meta,
        obstacle_dist=np.array(obstacle_dist, float), obs=np.array(observations),
    )
    stats = episode_statistics(rec)
    meta["outcome"].update({k: stats[k] for k in ("steps", "progress", "mean_abs_cte",
                                                  "return")})
    return rec


def _grounded(world) -> bool:
    """Whether the own hull overlaps land (a collision with land: grounding)."""
    if not len(world.polygons):
        return False
    import shapely

    return bool(world.polygons.intersects(shapely.Polygon(world.own_hull())))
