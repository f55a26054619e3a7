"""Many episodes of one env configuration and one policy at once: :func:`record_episodes`.

The episodes run as members of one batched core (:class:`colav.sim.batch.BatchSim`, through
:class:`~colav.envs.vector_env.ColavVectorEnv`'s reset): member ``k`` is the single env
``ColavEnv(**env_kwargs)`` reset with ``seeds[k]``, so record ``k`` equals
:func:`colav.evaluation.rollout.record_episode` on that env and seed, array for array (tested).
A member that has ended is no longer evaluated (its state is left to drift, unread) until the
last member ends; no member is reset twice.

Policies: a batched policy (:func:`colav.policies.base.is_batched`) acts on the observations of
all running members in one call; any other gets one instance per member (resolved again from
its spec, or deep-copied), reset with a view of that member's env whose ``unwrapped.world`` is
the member's current :class:`~colav.world.world.World`, as the single env's would be.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from colav.evaluation.records import EpisodeRecord

MAX_MEMBERS = 64
"""Episodes per batch (more seeds run in consecutive batches)."""


class _RecordingScenario:
    """The scenario, keeping a copy of ``last_params`` after every build (in member order)."""

    def __init__(self, scenario):
        self._sc = scenario
        self.params: list[dict] = []

    def build(self, rng, cfg):
        w = self._sc.build(rng, cfg)
        self.params.append(copy.deepcopy(dict(getattr(self._sc, "last_params", {}) or {})))
        return w

    def __getattr__(self, name):
        return getattr(self._sc, name)


class MemberEnv:
    """What a per-episode policy sees of member ``i`` (``env.unwrapped.world`` and the env's
    configuration, as on the single env)."""

    def __init__(self, venv, i: int):
        self._venv, self._i = venv, i
        self.config = venv.config
        self.scenario = venv.template.scenario
        self.observation_space = venv.single_observation_space
        self.action_space = venv.single_action_space
        self.spec = None

    @property
    def unwrapped(self):
        return self

    @property
    def world(self):
        return self._venv.sim.world(self._i)

    @property
    def nav(self):
        """The member's navigation features of the last evaluation (as ``ColavEnv.nav``)."""
        from colav.sim.batch import _nav_row

        ev = self._venv.sim.last
        j = np.flatnonzero(ev.m == self._i)
        if not j.size:
            raise RuntimeError(f"member {self._i} was not evaluated in the last step")
        return _nav_row(ev.nav, int(j[0]))


def _policies(policy, n: int):
    from colav.policies import resolve
    from colav.policies.base import is_batched

    pol, name = resolve(policy)
    if is_batched(pol) or not hasattr(pol, "act"):
        return pol, None, name
    if isinstance(policy, str):
        per = [pol] + [resolve(policy)[0] for _ in range(n - 1)]
    else:
        per = [pol] + [copy.deepcopy(pol) for _ in range(n - 1)]
    return pol, per, name


def record_episodes(env_kwargs: dict, policy: Any, seeds, max_steps: int | None = None,
                    policy_name: str | None = None) -> list[EpisodeRecord]:
    """Record one episode per seed of ``policy`` (a :func:`colav.policies.resolve` spec or
    object) in ``ColavEnv(**env_kwargs)``; the records come back in ``seeds`` order, and
    ``records[k].meta["scenario_params"]`` holds that episode's scenario ``last_params``."""
    seeds = [int(s) for s in seeds]
    out: list[EpisodeRecord] = []
    for b in range(0, len(seeds), MAX_MEMBERS):
        out += _batch(env_kwargs, policy, seeds[b:b + MAX_MEMBERS], max_steps, policy_name)
    return out


def _batch(env_kwargs, policy, seeds, max_steps, policy_name):
    import colav
    from colav.envs.colav_env import check_actions
    from colav.envs.vector_env import ColavVectorEnv
    from colav.evaluation.records import episode_statistics
    from colav.evaluation.rollout import _grounded
    from colav.policies.base import act_function, reset_policy

    n = len(seeds)
    kw = dict(env_kwargs)
    scenario = kw.get("scenario", "moving_obstacles")
    if not isinstance(scenario, str):
        kw["scenario"] = copy.deepcopy(scenario)  # the members' own copy (params recorded)
    venv = ColavVectorEnv(num_envs=n, **kw)
    sim = venv.sim
    rec_sc = _RecordingScenario(sim.scenario)
    sim.scenario = rec_sc
    pol, per, name = _policies(policy, n)
    obs, info = venv.reset(seed=seeds)
    views = [MemberEnv(venv, i) for i in range(n)]
    if per is None:
        for v in views:
            reset_policy(pol, v)
        act_all = act_function(pol)
    else:
        for p, v in zip(per, views):
            reset_policy(p, v)
        acts = [act_function(p) for p in per]
    worlds = [sim.world(i) for i in range(n)]
    dist0 = sim.min_obstacle_distance(np.arange(n))
    nships = [len(w.ships) for w in worlds]
    data = []
    for i, w in enumerate(worlds):
        data.append({
            "own": [tuple(w.own)], "t": [w.time], "cte": [float(info["cross_track_error"][i])],
            "prog": [float(info["progress"][i])], "pos": [w.ships.position.copy()],
            "vel": [w.ships.velocity.copy()], "head": [w.ships.heading.copy()],
            "dist": [float(dist0[i])], "obs": [np.array(obs[i], np.float32, copy=True)],
            "actions": [], "rewards": [], "terms": {}, "end": None})
    active = np.ones(n, bool)
    steps = np.zeros(n, np.int64)
    limit = venv.config.max_episode_steps
    last_obs = np.array(obs, np.float32)
    a_full = np.zeros((n, 2))
    while active.any():
        idx = np.flatnonzero(active)
        a_full[:] = 0.0
        if per is None:
            a = np.asarray(act_all(last_obs[idx]), dtype=np.float64).reshape(len(idx), 2)
            a_full[idx] = a
        else:
            for i in idx:
                a_full[i] = np.asarray(acts[i](last_obs[i]), dtype=np.float64)
        a_chk = check_actions(a_full, n)
        for i in idx:  # as the single env: parts of a World replaced since the last step
            sim.refresh(int(i))
        prev = sim.advance(a_chk)
        ev = sim.evaluate(idx, prev, a_chk)
        terms = ev.terms
        term_names = terms._fields
        dist = sim.min_obstacle_distance(idx)
        for j, i in enumerate(idx):
            w = sim.world(int(i))
            d = data[i]
            steps[i] += 1
            d["actions"].append(a_full[i].copy())
            d["rewards"].append(float(terms.total[j]))
            for k in term_names:
                d["terms"].setdefault(k, []).append(float(getattr(terms, k)[j]))
            d["own"].append(tuple(w.own))
            d["t"].append(w.time)
            d["cte"].append(float(ev.nav.cross_track_error[j]))
            d["prog"].append(float(ev.nav.progress[j]))
            d["pos"].append(w.ships.position.copy())
            d["vel"].append(w.ships.velocity.copy())
            d["head"].append(w.ships.heading.copy())
            d["dist"].append(float(dist[j]))
            o = np.array(ev.obs[j], np.float32, copy=True)
            d["obs"].append(o)
            last_obs[i] = o
            coll, reached = bool(ev.collision[j]), bool(ev.reached[j])
            term = coll or reached
            trunc = bool(sim.steps[i] >= limit)
            if max_steps is not None and steps[i] >= max_steps:
                trunc = True
            if term or trunc:
                d["end"] = (coll, reached, term, trunc)
                active[i] = False
    base = venv.template
    out = []
    for i in range(n):
        d, w = data[i], sim.world(i)
        coll, reached, term, trunc = d["end"]
        k = nships[i]
        path = w.path
        s = np.linspace(0.0, path.length, max(2, int(path.length / 10.0) + 1))
        c = w.circles
        meta = {
            "env_id": None,
            "seed": seeds[i],
            "scenario": getattr(base.scenario, "name", type(base.scenario).__name__),
            "map": getattr(base.scenario, "map_name", None),
            "synthetic_traffic": bool(getattr(base.scenario, "synthetic_traffic", False)),
            "policy": policy_name or name,
            "colav_version": colav.__version__,
            "reward": base.reward_fn.name,
            "own_length": w.hull_length,
            "own_beam": w.hull_beam,
            "outcome": {"collision": coll, "reached_goal": reached,
                        "truncated": bool(trunc and not term)},
            "grounding": coll and _grounded(w),
        }
        T = len(d["t"])
        rec = EpisodeRecord(
            t=np.array(d["t"]), own=np.array(d["own"]),
            actions=np.array(d["actions"]).reshape(-1, 2), rewards=np.array(d["rewards"]),
            cte=np.array(d["cte"], float), progress=np.array(d["prog"], float),
            ship_pos=np.array(d["pos"]).reshape(-1, k, 2) if k else np.zeros((T, 0, 2)),
            ship_vel=np.array(d["vel"]).reshape(-1, k, 2) if k else np.zeros((T, 0, 2)),
            ship_heading=np.array(d["head"]).reshape(-1, k) if k else np.zeros((T, 0)),
            ship_length=w.ships.lengths.copy(), ship_beam=w.ships.beams.copy(),
            path=path.positions(s), circles=np.column_stack([c.centers, c.radii]) if len(c)
            else np.zeros((0, 3)),
            reward_terms={kk: np.array(v) for kk, v in d["terms"].items()}, meta=meta,
            obstacle_dist=np.array(d["dist"], float), obs=np.array(d["obs"]))
        stats = episode_statistics(rec)
        meta["outcome"].update({kk: stats[kk] for kk in ("steps", "progress", "mean_abs_cte",
                                                         "return")})
        meta["scenario_params"] = rec_sc.params[i] if i < len(rec_sc.params) else {}
        out.append(rec)
    venv.close()
    return out
