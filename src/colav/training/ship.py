"""Package a trained run as an agent:
``python -m colav.training.ship RUN NAME --to DIR [--model M]``.

Writes ``DIR/NAME/`` and nothing else (a maintainer ships an agent with
``--to src/colav/agents/files`` in a colav checkout; nothing is written into an installed
package unless the user names it):

* ``policy.npz`` — actor weights for numpy inference (:class:`colav.agents.NumpyPolicy`);
* ``agent.json`` — reward, the training command, the full run config, colav version, training
  steps and wall time (evaluation results are added by ``--results``);
* ``monitor/training.monitor.csv`` — the run's episodes (reward, length, collision, goal,
  progress) merged in time order, so ``colav plot training`` and ``colav demo`` can draw the
  training curves without the run directory.

A run warm-started from a shipped agent (``--init-policy NAME``, or ``--init-model`` of its
run with ``--previous NAME`` here) is a further training stage:
the earlier stage's command, training record and evaluation go into ``agent.json`` under
``previous_stages`` and its episodes stay in the monitor folder (``stage<k>.monitor.csv``,
shifted in time so that the stages follow each other), so the curves show the whole history.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from colav.agents import AGENT_DIR
from colav.plotting.training_curves import load_episodes
from colav.training.export import export_model

KEEP = ("r", "l", "t", "collision", "reached_goal", "progress")


def _previous_stages(init_policy: str | None) -> tuple[list[dict], float]:
    """Earlier stages of a warm-started run: ``([{"meta", "csv"}, ...], time offset [s])``.

    Read before the export overwrites the agent directory (a stage-2 agent usually replaces
    its stage 1).
    """
    if not init_policy:
        return [], 0.0
    src = Path(init_policy) if (Path(init_policy) / "agent.json").exists() \
        else AGENT_DIR / init_policy
    if not (src / "agent.json").exists():
        return [], 0.0
    meta = json.loads((src / "agent.json").read_text())
    stages = [{"meta": m, "csv": None} for m in meta.pop("previous_stages", [])]
    stages.append({"meta": {k: meta[k] for k in ("name", "reward", "env_id", "command",
                                                 "training", "colav_version", "git_commit",
                                                 "evaluation") if k in meta}, "csv": None})
    files = sorted((src / "monitor").glob("stage*.monitor.csv")) + \
        [src / "monitor" / "training.monitor.csv"]
    files = [f for f in files if f.exists()]
    for st, f in zip(stages, files):
        st["csv"] = f.read_text(encoding="utf-8")
    stages = [st for st in stages if st["csv"] is not None]
    if not stages:
        return [], 0.0
    ep = load_episodes(src)
    return stages, float(ep["abs_t"].max()) + 1.0


def _timing_from_log(log: Path, steps: int) -> dict:
    """Timing segment of a checkpoint at ``steps`` that is not the end of the run's timing.json
    (the run was stopped after it, or went on): the last ``train.log`` line at or before
    ``steps`` (wall time = env + learning time there)."""
    best = None
    for line in log.read_text().splitlines():
        f = dict(kv.split("=", 1) for kv in line.split()[1:] if "=" in kv)
        if "steps" in f and int(f["steps"]) <= steps:
            best = f
    if best is None:
        raise FileNotFoundError(f"{log}: no progress line at or before step {steps}")
    env_s, learn_s = float(best["t_env"].rstrip("s")), float(best["t_learn"].rstrip("s"))
    return {"wall_s": env_s + learn_s, "env_s": env_s, "learn_s": learn_s,
            "steps_end": steps, "episodes": int(best["episodes"]), "stopped_by_rule": False,
            "source": "train.log (checkpoint before the end of the run)"}


def multi_agent_options(multi: dict) -> str:
    """The ``colav train --multi-agent`` options that rebuild a run's ``multi`` config section
    (:class:`colav.training.multi_vec.MultiTrainConfig`)."""
    out = f" --multi-agent --multi-scenario {multi['scenario']} --ended {multi['ended']}"
    if multi.get("n_ships") is not None:
        out += f" --ships {multi['n_ships']}"
    if multi.get("roles"):
        out += " --roles " + ",".join(multi["roles"])
    if multi.get("scenes") is not None:
        out += f" --scenes {multi['scenes']}"
    for key in ("suite", "case", "area"):
        if multi.get(key) is not None:
            out += f" --{key} {multi[key]}"
    if multi.get("heading"):
        out += f" --heading {multi['heading']:g}"
    if multi.get("scenario_options"):
        out += f" --multi-options '{json.dumps(multi['scenario_options'], sort_keys=True)}'"
    return out


def _out_of(command: str) -> str | None:
    """The ``--out`` directory of a recorded ``colav train`` command."""
    parts = command.split()
    return parts[parts.index("--out") + 1] if "--out" in parts[:-1] else None


def ship(run_dir, name: str, model: str | None = None, results: str | None = None,
         previous: str | None = None, *, to) -> Path:
    """Export ``run_dir`` (its final model, or the checkpoint ``model``) as agent ``name`` into
    the directory ``to`` (written: ``to/name/``).

    ``previous`` (a shipped agent name or directory) is the stage this run continued; it
    defaults to the run's ``init_policy``. A run warm-started with ``init_model`` names its
    previous stage here, so that its history and a reproducible command (``--init-model``
    pointing at the previous stage's ``--out``) are recorded.
    """
    run = Path(run_dir)
    full = json.loads((run / "config.json").read_text())
    tr = full["train"]
    model_path = Path(model) if model else run / "final_model.zip"
    from stable_baselines3 import PPO

    loaded = PPO.load(model_path, device="cpu")
    steps = int(loaded.num_timesteps)
    # Steps whose rollouts have shaped these weights: a checkpoint is written during a rollout
    # (or at its last step, before its update), so the run that ends with exactly these weights
    # is the one with --steps = (PPO updates done) x (n_steps x n_envs), not --steps = steps.
    learned = loaded._n_updates // loaded.n_epochs * loaded.n_steps * loaded.n_envs
    timing_file = run / "timing.json"
    timing = json.loads(timing_file.read_text())["segments"] if timing_file.exists() else []
    if not timing or timing[-1]["steps_end"] != steps:
        # a checkpoint of a run that went on (or was stopped): the train.log line at that step
        timing = [_timing_from_log(run / "train.log", steps)]
    # The learning rate is constant, so the checkpoint of a longer run is the final model of a
    # run with --steps = learned (same seed, same vec-env layout).
    previous = previous or tr.get("init_policy")
    stages, t0 = _previous_stages(previous)
    outs = [_out_of(s["meta"].get("command", "")) for s in stages]
    out_dir = (f"runs/{name}" if f"runs/{name}" not in outs
               else f"runs/{name}-stage{len(stages) + 1}")
    command = f"colav train --reward {tr['reward']} --out {out_dir} --seed {tr['seed']} "
    if tr["env_id"] != "colav/MovingObstacles-v0":
        command += f"--env {tr['env_id']} "
    if tr.get("init_policy"):
        command += f"--init-policy {tr['init_policy']} --init-log-std {tr['init_log_std']:g} "
        if tr.get("init_thrust_scale", 1.0) != 1.0:
            command += f"--init-thrust-scale {tr['init_thrust_scale']:g} "
    if tr.get("init_model"):
        prev_out = outs[-1] if outs and outs[-1] else None
        command += "--init-model " + (f"{prev_out}/final_model.zip " if prev_out
                                      else f"{tr['init_model']} ")
    command += f"--steps {learned} --hyperparams {Path(tr['hyperparams']).stem}"
    if tr.get("env_kwargs"):
        command += f" --env-kwargs '{json.dumps(tr['env_kwargs'], sort_keys=True)}'"
    if full.get("multi"):
        command += multi_agent_options(full["multi"])
    meta = {
        "name": name, "reward": tr["reward"], "env_id": tr["env_id"], "command": command,
        "model_file": model_path.name,
        "training": {"steps": learned, "steps_collected": steps,
                     "wall_time_h": round(sum(s["wall_s"] for s in timing) / 3600.0, 2),
                     "episodes": int(sum(s["episodes"] for s in timing)),
                     "segments": timing},
        "colav_version": full["versions"]["colav"], "versions": full["versions"],
        "git_commit": full.get("git_commit"), "config": full,
    }
    if results:
        meta["evaluation"] = json.loads(Path(results).read_text())
    out = Path(to) / name
    if stages:
        meta["previous_stages"] = [s["meta"] for s in stages]
    export_model(model_path, out, meta)
    ep = load_episodes(run)
    n_ep = int(sum(s["episodes"] for s in timing))
    if "abs_t" in ep and len(ep["r"]) > n_ep:  # drop episodes after the shipped checkpoint
        ep = {k: v[:n_ep] for k, v in ep.items()}  # load_episodes sorts by time
    mon = out / "monitor"
    mon.mkdir(parents=True, exist_ok=True)
    for k, st in enumerate(stages, 1):
        (mon / f"stage{k}.monitor.csv").write_text(st["csv"], encoding="utf-8")
    with open(mon / "training.monitor.csv", "w", encoding="utf-8") as fh:
        fh.write("#" + json.dumps({"t_start": t0, "env_id": tr["env_id"],
                                   "note": "merged from all ranks"}) + "\n")
        fh.write(",".join(KEEP) + "\n")
        if "abs_t" not in ep:  # no episode finished
            return out
        t = ep["abs_t"] - ep["abs_t"].min()
        for i in range(len(ep["r"])):
            vals = [ep["r"][i], ep["l"][i], t[i]] + [ep.get(k, [0] * len(t))[i]
                                                     for k in KEEP[3:]]
            fh.write(",".join(f"{v:.6g}" for v in vals) + "\n")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", help="training run directory (colav train --out)")
    ap.add_argument("name", help="agent name (the directory written is TO/NAME)")
    ap.add_argument("--to", required=True, metavar="DIR",
                    help="directory the agent is written into, e.g. src/colav/agents/files in a "
                         "colav checkout (nothing is written anywhere else)")
    ap.add_argument("--model", help="model zip (default RUN/final_model.zip)")
    ap.add_argument("--results", help="JSON file with evaluation results to embed")
    ap.add_argument("--previous", metavar="AGENT",
                    help="shipped agent (name or directory) this run continued; needed for a "
                         "run warm-started with --init-model (default: the run's init_policy)")
    args = ap.parse_args()
    print(ship(args.run_dir, args.name, args.model, args.results, args.previous, to=args.to))


if __name__ == "__main__":
    main()
