"""Package a trained run as a shipped agent: ``python -m colav.training.ship RUN NAME [--model M]``.

Writes ``src/colav/agents/files/NAME/``:

* ``policy.npz`` — actor weights for numpy inference (:class:`colav.agents.NumpyPolicy`);
* ``agent.json`` — reward, the training command, the full run config, colav version, training
  steps and wall time (evaluation results are added by ``--results``);
* ``monitor/training.monitor.csv`` — the run's episodes (reward, length, collision, goal,
  progress) merged in time order, so ``colav plot training`` and ``colav demo`` can draw the
  training curves without the run directory.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from colav.agents import AGENT_DIR
from colav.plotting.training_curves import load_episodes
from colav.training.export import export_model

KEEP = ("r", "l", "t", "collision", "reached_goal", "progress")


def ship(run_dir, name: str, model: str | None = None, results: str | None = None) -> Path:
    run = Path(run_dir)
    full = json.loads((run / "config.json").read_text())
    tr = full["train"]
    timing = json.loads((run / "timing.json").read_text())["segments"]
    model_path = Path(model) if model else run / "final_model.zip"
    from stable_baselines3 import PPO

    steps = int(PPO.load(model_path, device="cpu").num_timesteps)
    command = (f"colav train --reward {tr['reward']} --out runs/{name} --seed {tr['seed']} "
               f"--steps {tr['total_timesteps']} --hyperparams {Path(tr['hyperparams']).stem}")
    meta = {
        "name": name, "reward": tr["reward"], "env_id": tr["env_id"], "command": command,
        "model_file": model_path.name,
        "training": {"steps": steps,
                     "wall_time_h": round(sum(s["wall_s"] for s in timing) / 3600.0, 2),
                     "episodes": int(sum(s["episodes"] for s in timing)),
                     "segments": timing},
        "colav_version": full["versions"]["colav"], "versions": full["versions"],
        "git_commit": full.get("git_commit"), "config": full,
    }
    if results:
        meta["evaluation"] = json.loads(Path(results).read_text())
    out = AGENT_DIR / name
    export_model(model_path, out, meta)
    ep = load_episodes(run)
    (out / "monitor").mkdir(parents=True, exist_ok=True)
    with open(out / "monitor" / "training.monitor.csv", "w", encoding="utf-8") as fh:
        fh.write('#{"t_start": 0.0, "env_id": "%s", "note": "merged from all ranks"}\n'
                 % tr["env_id"])
        fh.write(",".join(KEEP) + "\n")
        t = ep["abs_t"] - ep["abs_t"].min()
        for i in range(len(ep["r"])):
            vals = [ep["r"][i], ep["l"][i], t[i]] + [ep.get(k, [0] * len(t))[i]
                                                     for k in KEEP[3:]]
            fh.write(",".join(f"{v:.6g}" for v in vals) + "\n")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("name")
    ap.add_argument("--model", help="model zip (default RUN/final_model.zip)")
    ap.add_argument("--results", help="JSON file with evaluation results to embed")
    args = ap.parse_args()
    print(ship(args.run_dir, args.name, args.model, args.results))


if __name__ == "__main__":
    main()
