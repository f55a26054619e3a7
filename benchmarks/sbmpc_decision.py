"""Time one SB-MPC decision: the default 39 behaviours (13 course offsets x 3 speed factors)
against 5 targets, no land (``colav.baselines.sbmpc.SBMPCPlanner.plan``).

Usage:
    python benchmarks/sbmpc_decision.py                    # 5 targets, 2000 decisions, 5 repeats
    python benchmarks/sbmpc_decision.py --targets 1,5,10   # several traffic sizes
    python benchmarks/sbmpc_decision.py --roles off        # the published cost only
    python benchmarks/sbmpc_decision.py --clock cpu        # process CPU time (a loaded machine)
    COLAV_NUMBA=0 python benchmarks/sbmpc_decision.py      # the numpy reference prediction

The scene: the own ship at 10 m/s on a straight route, targets 100-200 m long at 5-12 m/s
placed 700-1500 m away on all sides and heading within 30 deg of the own ship (every one
relevant and not passed, so every decision is a full evaluation). The first call (numba
compilation or cache load) is left out; each repeat times ``--decisions`` calls and the
median and best repeat are printed in µs per decision.

With the COLREG role layer on (``SBMPCConfig.colreg_roles``, the default) a second scene,
``duties``, times the layer at its most expensive: 5 targets within 1.5 km that give it every
constraint at once -- a head-on ship and two starboard crossers (give-way duties: no port
offset, not ahead of either crosser, apparent, held after the first plan) and a port crosser
that was a risk when latched (the 17(c) floor on the predicted course), plus an overtaker.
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


def duties_scene():
    """Five targets that put every role constraint on the first plans (module docstring)."""
    from colav.baselines import ShipState, Traffic

    rows = [(1400.0, 30.0, 180.0, 6.0, 150.0),      # head-on
            (1000.0, 900.0, -90.0, 7.0, 120.0),     # crossing from starboard
            (1300.0, 500.0, -110.0, 6.0, 180.0),    # crossing from starboard
            (900.0, -800.0, 60.0, 8.0, 100.0),      # crossing from port (stand-on, floor)
            (-800.0, 40.0, 0.0, 13.0, 150.0)]       # overtaking the own ship
    a = np.array(rows)
    c = np.radians(a[:, 2])
    traffic = Traffic(a[:, :2].copy(), np.stack([a[:, 3] * np.cos(c), a[:, 3] * np.sin(c)], 1),
                      a[:, 4].copy(), 0.16 * a[:, 4])
    return ShipState(0.0, 0.0, 0.0, 10.0), traffic


CLOCK = [time.perf_counter]


def _time(planner, own, traffic, decisions: int, repeats: int) -> list:
    clock = CLOCK[0]
    runs = []
    for _ in range(repeats):
        t0 = clock()
        for _ in range(decisions):
            planner.plan(0.0, own, traffic, 0.0, 10.0)
        runs.append((clock() - t0) / decisions * 1e6)
    return runs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", default="5", help="comma list of target counts (5)")
    ap.add_argument("--decisions", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--roles", choices=("on", "off"), default="on",
                    help="SBMPCConfig.colreg_roles (default on, the planner's default)")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="wall (perf_counter, default) or this process's CPU time "
                         "(process_time: for a machine shared with other work)")
    args = ap.parse_args()
    CLOCK[0] = time.perf_counter if args.clock == "wall" else time.process_time
    from colav import kernels
    from colav.baselines.sbmpc import SBMPCConfig, SBMPCPlanner

    config = SBMPCConfig(colreg_roles=args.roles == "on")
    planner = SBMPCPlanner(config)
    print(f"numba kernels: {'on' if kernels.ENABLED else 'off'}; behaviours "
          f"{len(planner.offsets)}, samples {planner.config.n_samples}, "
          f"substeps {planner.config.substeps}, colreg_roles {args.roles}")
    for k in (int(v) for v in args.targets.split(",")):
        own, traffic = scene(k)
        cmd = planner.plan(0.0, own, traffic, 0.0, 10.0)
        assert cmd.info.get("active"), "the benchmark scene must activate the planner"
        planner.reset()
        runs = _time(planner, own, traffic, args.decisions, args.repeats)
        print(f"{k:3d} targets ({args.clock}): {statistics.median(runs):8.1f} µs per decision "
              f"(median of {args.repeats}; best {min(runs):.1f})")
    if config.colreg_roles:
        own, traffic = duties_scene()
        planner = SBMPCPlanner(config)
        cmd = planner.plan(0.0, own, traffic, 0.0, 10.0)
        r = cmd.info["roles"]
        assert any(r["duty"]) and r["floors"] and r["held"] is not None, r
        runs = _time(planner, own, traffic, args.decisions, args.repeats)
        print(f"  5 targets, duties scene: {statistics.median(runs):8.1f} µs per decision "
              f"(median of {args.repeats}; best {min(runs):.1f}; roles {r['roles']})")


if __name__ == "__main__":
    main()
