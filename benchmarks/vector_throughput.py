"""Throughput of colav's native vector env (``gymnasium.make_vec``), env-steps per second.

Usage:
    python benchmarks/vector_throughput.py                 # the full table (several minutes)
    python benchmarks/vector_throughput.py --gates         # only the issue-[2.3] gate figures
    python benchmarks/vector_throughput.py --env colav/Froan-v0 --n 64 --policy los --seconds 20

Each figure steps one ``ColavVectorEnv`` of N members (next-step autoreset, so resets are
included in the wall time) for ``--seconds`` after a warm-up and prints env-steps/s (members x
vector steps / wall time) and per CPU-second (process CPU time, the figure that does not depend
on other load on the machine). Policies: ``random`` (uniform actions) and ``los`` (the batched
observation LOS policy, :class:`colav.policies.LOSPolicy`: full thrust towards the 3 km
look-ahead point). ``--ships K`` sets the training sea's target-ship count (``n_moving``).

The 2-core figure runs two such processes at once (each with N members, each on its own core)
and adds their rates. ``--memory`` reports the peak resident memory of one process.

The single env (N = 1 through ``gym.make``, with its wrappers) is measured by
``benchmarks/env_throughput.py``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import resource
import time

import numpy as np


def measure(env_id: str, n: int, policy: str, seconds: float, ships: int | None = None,
            seed: int = 0, warmup: int = 20) -> dict:
    import gymnasium as gym

    import colav  # noqa: F401
    from colav.policies import LOSPolicy

    kwargs = {}
    if ships is not None:
        kwargs["scenario_options"] = {"n_moving": ships}
    venv = gym.make_vec(env_id, num_envs=n, **kwargs)
    obs, _ = venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    los = LOSPolicy()

    def act(o):
        if policy == "random":
            return rng.uniform(-1.0, 1.0, (n, 2)).astype(np.float32)
        return los.act(o)

    for _ in range(warmup):
        obs, *_ = venv.step(act(obs))
    steps = ends = 0
    t0, c0 = time.perf_counter(), time.process_time()
    while True:
        obs, _, term, trunc, _ = venv.step(act(obs))
        steps += 1
        ends += int(np.count_nonzero(term | trunc))
        wall = time.perf_counter() - t0
        if wall >= seconds and steps >= 5:
            break
    cpu = time.process_time() - c0
    venv.close()
    return {"env": env_id, "n": n, "policy": policy, "ships": ships,
            "steps_per_s": n * steps / wall, "steps_per_cpu_s": n * steps / cpu,
            "vector_steps": steps, "episodes_ended": ends,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _worker(args, q):
    q.put(measure(*args))


def measure_parallel(args: tuple, processes: int = 2) -> dict:
    """``processes`` copies of :func:`measure` at once; their rates added."""
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    procs = [ctx.Process(target=_worker, args=(args[:5] + (args[5] + k,), q))
             for k in range(processes)]
    for p in procs:
        p.start()
    res = [q.get() for _ in procs]
    for p in procs:
        p.join()
    out = dict(res[0])
    out["steps_per_s"] = sum(r["steps_per_s"] for r in res)
    out["steps_per_cpu_s"] = sum(r["steps_per_cpu_s"] for r in res)
    out["processes"] = processes
    return out


def _row(r: dict) -> str:
    ships = "default" if r["ships"] is None else r["ships"]
    procs = r.get("processes", 1)
    return (f"| {r['env'].split('/')[-1]} | {r['n']} | {ships} | {r['policy']} | {procs} | "
            f"{r['steps_per_s']:,.0f} | {r['steps_per_cpu_s']:,.0f} | {r['episodes_ended']} | "
            f"{r['peak_rss_mb']:,.0f} |")


HEADER = ("| env | N | ships | policy | processes | env-steps/s | per CPU-s | episodes ended "
          "| peak RSS MB |\n|---|---|---|---|---|---|---|---|---|")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--gates", action="store_true", help="only the gate figures")
    p.add_argument("--env", help="one env id (with --n and --policy)")
    p.add_argument("--n", type=int, default=256, help="members (with --env)")
    p.add_argument("--policy", default="los", choices=["los", "random"])
    p.add_argument("--ships", type=int, default=None, help="training-sea target ships")
    p.add_argument("--processes", type=int, default=1, help="parallel processes (with --env)")
    p.add_argument("--seconds", type=float, default=10.0, help="measuring time per figure")
    p.add_argument("--json", help="also write the rows to this JSON file")
    a = p.parse_args(argv)
    sea, froan = "colav/MovingObstacles-v0", "colav/Froan-v0"
    if a.env:
        cases = [(a.env, a.n, a.policy, a.ships, a.processes)]
    elif a.gates:
        cases = [(sea, 256, "los", None, 1), (froan, 64, "los", None, 1),
                 (sea, 1, "los", None, 1), (sea, 1024, "los", None, 1)]
    else:
        cases = [(sea, n, pol, None, 1) for pol in ("los", "random")
                 for n in (1, 8, 64, 256, 1024)]
        cases += [(sea, 256, "los", k, 1) for k in (0, 5, 20, 50)]
        cases += [(froan, n, pol, None, 1) for pol in ("los", "random") for n in (1, 8, 64, 256)]
        cases += [(sea, 256, "los", None, 2), (froan, 64, "los", None, 2)]
    print(HEADER, flush=True)
    rows = []
    for env_id, n, pol, ships, procs in cases:
        args = (env_id, n, pol, a.seconds, ships, 0)
        r = measure_parallel(args, procs) if procs > 1 else measure(*args)
        rows.append(r)
        print(_row(r), flush=True)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
