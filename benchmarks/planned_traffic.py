"""Env steps per second on the training sea with planned (reactive) target ships.

Usage:
    python benchmarks/planned_traffic.py                 # the speed table, docs/baselines.md §5
    python benchmarks/planned_traffic.py --ships 5 --n 64 --seconds 20 --mix rules sbmpc
    python benchmarks/planned_traffic.py --encounters    # the encounter tables of §5

Each row steps ``colav/MovingObstacles-v0`` with ``--ships`` target ships
(``TrafficConfig.n_moving``) and ``reactive_share`` 0 (the plain training sea) or ``--share``
(default 1) with one behaviour for every reactive ship: ``keep`` (this script's planner that
always keeps the guidance: the cost of the kinematic ships and the pictures alone), ``rules``,
``sbmpc``, ``vo``. The own
ship is steered by the batched LOS policy (:class:`colav.policies.LOSPolicy`), so it crosses
the traffic as a trained agent would. Two figures per row:

* the single env (N = 1, ``ColavEnv``, resets included): env-steps/s;
* the vector env (``ColavVectorEnv`` of ``--n`` members, next-step autoreset): env-steps/s
  (members x vector steps / wall time) and per CPU-second.

and the planners' own share: the mean wall time of one ``plan`` call and the calls per env
step (every ship plans every 5 s while some vessel is within 3 km). Behaviours whose planner
cannot be imported are skipped with a note.

``--encounters`` instead prints the two encounter tables of docs/baselines.md §5 (``--seeds``
episodes per row, :func:`colav.evaluation.batch_rollout.record_episodes`):

* thesis ``crossing_port`` (the target gives way, rule 15; the own ship stands on, rule 17)
  for the own-ship policies ``hold_course`` and the shipped agents ``qualitative`` and
  ``risk``, with the target's behaviour ``none``, ``colreg`` (the old 30 deg rule), ``rules``,
  ``sbmpc`` and ``vo``: collisions, near misses (< 50 m hull to hull), the own ship's judge verdict
  (compliant, hard violation, mean COLREG score) and the target's verdict from its own bridge
  (:func:`colav.baselines.traffic.target_verdicts`);
* two planner ships meeting (own ship ``SBMPCPolicy`` / ``RulesPolicy`` / ``VOPolicy`` with
  the target of the same behaviour) in the thesis head-on, crossing (both roles) and
  overtaking encounters: both verdicts.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


class KeepPlanner:
    """Always keeps the guidance (the machinery's cost without a planner's)."""

    name = "keep"

    def reset(self):
        pass

    def plan(self, t, own, traffic, chi, u):
        from colav.baselines.base import KEEP

        return KEEP


_PLAN_TIME = {"calls": 0, "seconds": 0.0}
_SHARE = [1.0]
"""The reactive share of the planned rows (``--share``)."""


def _time_plans() -> None:
    """Time every target-ship planner's ``plan`` calls (wraps what
    :func:`colav.baselines.traffic.make_planner` returns)."""
    import colav.baselines.traffic as traffic

    if getattr(traffic.make_planner, "_timed", False):
        return
    make = traffic.make_planner

    def timed_make(behaviour, info):
        planner = make(behaviour, info)
        plan = planner.plan

        def timed_plan(*a, **kw):
            t0 = time.perf_counter()
            out = plan(*a, **kw)
            _PLAN_TIME["seconds"] += time.perf_counter() - t0
            _PLAN_TIME["calls"] += 1
            return out
        planner.plan = timed_plan
        return planner
    timed_make._timed = True
    traffic.make_planner = timed_make


def _prepare(name: str) -> dict | None:
    """The training-sea options of row ``name`` (None: its planner cannot be imported), with
    the planners' ``plan`` calls timed."""
    import colav.baselines.traffic as traffic
    from colav.config import ConfigError

    if name == "none":
        return {}
    mix = name
    if name == "keep":  # this script's planner, under the name "rules"
        traffic.PLANNERS["rules"] = f"{__name__}:KeepPlanner"
        mix = "rules"
    try:
        traffic.planner_factory(traffic.PLANNERS[mix])
    except ConfigError as e:
        print(f"# {name}: skipped ({e})")
        return None
    _time_plans()
    return {"reactive_share": _SHARE[0], "behaviour_mix": {mix: 1.0}}


def single(ships: int, options: dict, steps: int, seed: int) -> float:
    from colav.envs.colav_env import ColavEnv
    from colav.policies import LOSPolicy

    env = ColavEnv(scenario="moving_obstacles", scenario_options={"n_moving": ships, **options})
    los = LOSPolicy()
    obs, _ = env.reset(seed=seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step(los.act(obs[None])[0])
        if term or trunc:
            obs, _ = env.reset()
    return steps / (time.perf_counter() - t0)


def vector(ships: int, options: dict, n: int, seconds: float, seed: int) -> dict:
    from colav.envs.vector_env import ColavVectorEnv
    from colav.policies import LOSPolicy

    venv = ColavVectorEnv(num_envs=n, scenario="moving_obstacles",
                          scenario_options={"n_moving": ships, **options})
    los = LOSPolicy()
    obs, _ = venv.reset(seed=seed)
    for _ in range(10):
        obs, *_ = venv.step(los.act(obs))
    _PLAN_TIME.update(calls=0, seconds=0.0)
    steps = 0
    t0, c0 = time.perf_counter(), time.process_time()
    while True:
        obs, *_ = venv.step(los.act(obs))
        steps += 1
        wall = time.perf_counter() - t0
        if wall >= seconds and steps >= 5:
            break
    cpu = time.process_time() - c0
    venv.close()
    calls = _PLAN_TIME["calls"]
    return {"steps_per_s": n * steps / wall, "steps_per_cpu_s": n * steps / cpu,
            "plan_ms": 1e3 * _PLAN_TIME["seconds"] / calls if calls else 0.0,
            "plans_per_step": calls / (n * steps)}


def _rate(xs) -> str:
    return f"{100.0 * sum(xs) / max(len(xs), 1):.0f} %"


def encounter_row(encounter: str, policy, behaviour: str, seeds) -> dict | None:
    """One row of the encounter tables (None where a planner is missing)."""
    from colav.baselines.traffic import target_verdicts
    from colav.colregs.judge import judge_episode
    from colav.config import ConfigError
    from colav.evaluation.batch_rollout import record_episodes
    from colav.suites import case_env_kwargs, find_case

    kw = case_env_kwargs(find_case("thesis", encounter), ts_behaviour=behaviour)
    try:
        recs = record_episodes(kw, policy, list(seeds))
    except (ConfigError, ImportError, ValueError) as e:
        print(f"# {encounter} {policy} {behaviour}: skipped ({e})")
        return None
    own = [judge_episode(r, warn=False)[0] for r in recs]
    ts = [target_verdicts(r, 0)[0] for r in recs]
    return {
        "encounter": encounter, "policy": recs[0].meta["policy"], "ts_behaviour": behaviour,
        "episodes": len(recs),
        "collision": _rate([r.outcome["collision"] for r in recs]),
        "near_miss": _rate([v.violations.get("near_miss", False) for v in own]),
        "own_situation": own[0].situation,
        "own_compliant": _rate([v.compliant for v in own]),
        "own_hard": _rate([v.hard_violation for v in own]),
        "own_score": f"{np.nanmean([v.colreg_score for v in own]):.2f}",
        "ts_situation": ts[0].situation,
        "ts_compliant": _rate([v.compliant for v in ts]),
        "ts_score": f"{np.nanmean([v.colreg_score for v in ts]):.2f}",
        "min_clearance": f"{min(v.clearance for v in own):.0f}",
    }


def encounters(seeds) -> list[dict]:
    rows = []
    for policy in ("hold_course", "qualitative", "risk"):
        for behaviour in ("none", "colreg", "rules", "sbmpc", "vo"):
            rows.append(encounter_row("crossing_port", policy, behaviour, seeds))
    planners = []
    try:
        from colav.baselines.sbmpc import SBMPCPolicy

        planners.append((SBMPCPolicy, "sbmpc"))
    except ImportError as e:
        print(f"# SB-MPC pairs skipped ({e})")
    try:
        from colav.baselines.rules import RulesPolicy

        planners.append((RulesPolicy, "rules"))
    except ImportError as e:
        print(f"# rules pairs skipped ({e})")
    try:
        from colav.baselines.vo import VOPolicy

        planners.append((VOPolicy, "vo"))
    except ImportError as e:
        print(f"# VO pairs skipped ({e})")
    for cls, behaviour in planners:
        for encounter in ("head_on", "crossing_starboard", "crossing_port", "overtaking"):
            rows.append(encounter_row(encounter, cls(), behaviour, seeds))
    return [r for r in rows if r is not None]


def _markdown(rows: list[dict]) -> str:
    keys = list(rows[0])
    out = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    out += ["| " + " | ".join(str(r[k]) for k in keys) + " |" for r in rows]
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ships", type=int, default=5)
    ap.add_argument("--n", type=int, default=64, help="vector-env members")
    ap.add_argument("--seconds", type=float, default=15.0, help="per vector-env figure")
    ap.add_argument("--steps", type=int, default=3000, help="single-env steps per figure")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mix", nargs="*", default=["none", "keep", "rules", "sbmpc", "vo"],
                    help="rows: none (reactive_share 0) or a behaviour for every ship")
    ap.add_argument("--share", type=float, default=1.0,
                    help="reactive_share of the planned rows (default 1: every ship)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--encounters", action="store_true",
                    help="the encounter tables instead of the speed table")
    ap.add_argument("--seeds", type=int, default=20, help="episodes per encounter row")
    args = ap.parse_args()
    _SHARE[0] = args.share
    if args.encounters:
        t0 = time.perf_counter()
        rows = encounters(range(args.seeds))
        print(json.dumps(rows, indent=2) if args.json else _markdown(rows))
        print(f"# {time.perf_counter() - t0:.0f} s")
        return
    import colav.baselines.traffic as traffic

    original = dict(traffic.PLANNERS)
    rows = []
    for name in args.mix:
        traffic.PLANNERS.clear()
        traffic.PLANNERS.update(original)
        traffic._FACTORIES.clear()
        opts = _prepare(name)
        if opts is None:
            continue
        s1 = single(args.ships, opts, args.steps, args.seed)
        v = vector(args.ships, opts, args.n, args.seconds, args.seed)
        row = {"behaviour": name, "ships": args.ships, "single_steps_per_s": s1, "n": args.n,
               **v}
        rows.append(row)
        if not args.json:
            print(f"{name:>6}  single {s1:8.0f} steps/s   N={args.n} {v['steps_per_s']:9.0f} "
                  f"steps/s ({v['steps_per_cpu_s']:9.0f} per CPU-s)   plan "
                  f"{v['plan_ms']:.3f} ms x {v['plans_per_step']:.3f} per step", flush=True)
    if args.json:
        print(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
