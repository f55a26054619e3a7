"""Start-up cost: process start to the first env step done (``gym.make(id)``, reset, step).

Usage:
    python benchmarks/startup.py                       # cached start, both envs, 2 runs each
    python benchmarks/startup.py --cold                # delete numba's caches first (cold)
    COLAV_NUMBA=0 python benchmarks/startup.py         # numpy only

Each run is a fresh ``python`` process; ``--cold`` deletes every ``*.nbi`` / ``*.nbc`` cache
file of the colav package before each run, so the kernels compile again.
"""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import sys

CHILD = """
import time, sys
t0 = time.perf_counter()
import gymnasium as gym, colav
env = gym.make(sys.argv[1]); env.reset(seed=0); env.step(env.action_space.sample())
print(f"{time.perf_counter() - t0:.2f}")
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", action="append", help="env id (repeatable; default: the training "
                    "sea and Froan)")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--cold", action="store_true", help="delete numba's caches before each run")
    args = ap.parse_args()
    import colav

    pkg = pathlib.Path(colav.__file__).parent
    for env_id in args.env or ["colav/MovingObstacles-v0", "colav/Froan-v0"]:
        times = []
        for _ in range(args.runs):
            if args.cold:
                for f in list(pkg.rglob("*.nbi")) + list(pkg.rglob("*.nbc")):
                    f.unlink()
            out = subprocess.run([sys.executable, "-c", CHILD, env_id], capture_output=True,
                                 text=True, check=True)
            times.append(float(out.stdout.strip().splitlines()[-1]))
        kind = "cold" if args.cold else "cached"
        print(f"{env_id:28s} {kind}: " + ", ".join(f"{t:.2f} s" for t in times))


if __name__ == "__main__":
    main()
