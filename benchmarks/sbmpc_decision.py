"""Time one SB-MPC decision: the default 39 behaviours (13 course offsets x 3 speed factors)
against 5 targets, no land (``colav.baselines.sbmpc.SBMPCPlanner.plan``).

Usage:
    python benchmarks/sbmpc_decision.py                    # 5 targets, 2000 decisions, 5 repeats
    python benchmarks/sbmpc_decision.py --targets 1,5,10   # several traffic sizes
    COLAV_NUMBA=0 python benchmarks/sbmpc_decision.py      # the numpy reference prediction

The scene: the own ship at 10 m/s on a straight route, targets 100-200 m long at 5-12 m/s
placed 700-1500 m away on all sides and heading within 30 deg of the own ship (every one
relevant and not passed, so every decision is a full evaluation). The first call (numba
compilation or cache load) is left out; each repeat times ``--decisions`` calls and the
median and best repeat are printed in µs per decision.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def scene(k: int):
    from colav.baselines import ShipState, Traffic

    rng = np.random.default_rng(7)
    bearing = np.radians(rng.uniform(-180.0, 180.0, k))
    rng_m = rng.uniform(700.0, 1500.0, k)
    course = bearing + np.pi + np.radians(rng.uniform(-30.0, 30.0, k))  # closing, not passed
    speed = rng.uniform(5.0, 12.0, k)
    length = rng.uniform(100.0, 200.0, k)
    traffic = Traffic(np.stack([rng_m * np.cos(bearing), rng_m * np.sin(bearing)], 1),
                      np.stack([speed * np.cos(course), speed * np.sin(course)], 1),
                      length, 0.16 * length)
    return ShipState(0.0, 0.0, 0.0, 10.0), traffic


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", default="5", help="comma list of target counts (5)")
    ap.add_argument("--decisions", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    from colav import kernels
    from colav.baselines.sbmpc import SBMPCPlanner

    planner = SBMPCPlanner()
    print(f"numba kernels: {'on' if kernels.ENABLED else 'off'}; behaviours "
          f"{len(planner.offsets)}, samples {planner.config.n_samples}, "
          f"substeps {planner.config.substeps}")
    for k in (int(v) for v in args.targets.split(",")):
        own, traffic = scene(k)
        cmd = planner.plan(0.0, own, traffic, 0.0, 10.0)
        assert cmd.info.get("active"), "the benchmark scene must activate the planner"
        runs = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            for _ in range(args.decisions):
                planner.plan(0.0, own, traffic, 0.0, 10.0)
            runs.append((time.perf_counter() - t0) / args.decisions * 1e6)
        print(f"{k:3d} targets: {statistics.median(runs):8.1f} µs per decision "
              f"(median of {args.repeats}; best {min(runs):.1f})")


if __name__ == "__main__":
    main()
