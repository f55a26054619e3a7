"""End-to-end PPO training throughput (env steps/s) and where the time goes (env vs learner).

Usage: python benchmarks/train_throughput.py [--steps 65536] [--sets thesis thesis-batched]
                                              [--reward qualitative] [--vec-envs native]
                                              [--batch-size 1024]

Runs a short ``colav.training.train`` for each named hyperparameter set into a temporary
directory and prints the wall-clock env steps per second, with the split between rollout
collection (env stepping, incl. policy inference and IPC) and the PPO update (learner).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from colav.training import TrainConfig, train


def run(hyperparams: str, steps: int, reward: str, n_envs: int | None = None,
        vec_env: str = "auto", batch_size: int | None = None) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        if batch_size is not None:  # a copy of the set with another minibatch size
            import yaml

            from colav.training.config import load_hyperparams

            hp = load_hyperparams(hyperparams, "colav/MovingObstacles-v0")
            hp["batch_size"] = batch_size
            path = Path(tmp) / f"{hyperparams}-b{batch_size}.yml"
            path.write_text(yaml.safe_dump({"colav/MovingObstacles-v0": hp}))
            hyperparams = str(path)
        cfg = TrainConfig(reward=reward, hyperparams=hyperparams, total_timesteps=steps,
                          n_envs=n_envs, vec_env=vec_env, checkpoint_freq=10**9,
                          progress_bar=False)
        run_dir = train(cfg, Path(tmp) / "run")
        seg = json.loads((run_dir / "timing.json").read_text())["segments"][0]
        hp = json.loads((run_dir / "config.json").read_text())["train"]
    return {"set": hyperparams, "n_envs": hp["n_envs"], "steps": seg["steps_end"],
            "steps_per_s": seg["steps_end"] / seg["wall_s"], "wall_s": seg["wall_s"],
            "env_s": seg["env_s"], "learn_s": seg["learn_s"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=65536)
    ap.add_argument("--sets", nargs="+", default=["thesis", "thesis-batched"])
    ap.add_argument("--reward", default="qualitative")
    ap.add_argument("--vec-envs", nargs="+", default=["native"],
                    help="native (the batched vector env, the default of colav train), "
                         "grouped, subproc or dummy")
    ap.add_argument("--batch-size", type=int, default=None,
                    help="override the set's minibatch size (a leaner learner layout)")
    args = ap.parse_args()
    for name, vec in [(n, v) for n in args.sets for v in args.vec_envs]:
        r = run(name, args.steps, args.reward, vec_env=vec, batch_size=args.batch_size)
        mb = f" batch {args.batch_size}" if args.batch_size else ""
        print(f"{name:>7}{mb} {vec:>8} ({r['n_envs']} envs): {r['steps_per_s']:7.0f} env steps/s "
              f"end to end "
              f"over {r['steps']} steps; env+inference {r['env_s']:.1f} s "
              f"({100 * r['env_s'] / r['wall_s']:.0f} %), learner {r['learn_s']:.1f} s "
              f"({100 * r['learn_s'] / r['wall_s']:.0f} %)")


if __name__ == "__main__":
    main()
