"""``colav train``: train a PPO agent (thesis hyperparameters by default), or resume a run."""

from __future__ import annotations

import argparse
import json


def _positive_int(text: str) -> int:
    """argparse type: a positive integer (``200000`` or ``200_000``)."""
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def _run(args) -> int:
    from colav.config import ConfigError
    from colav.training import TrainConfig, resume, train
    from colav.training.ppo import RunFinishedError

    try:
        if args.resume:
            run = resume(args.resume, args.steps)
        else:
            if not args.out:
                raise SystemExit("colav train: --out RUN_DIR is required (or --resume RUN_DIR)")
            env_kwargs = json.loads(args.env_kwargs) if args.env_kwargs else {}
            cfg = TrainConfig(env_id=args.env, reward=args.reward, hyperparams=args.hyperparams,
                              seed=args.seed, total_timesteps=args.steps, n_envs=args.n_envs,
                              vec_env=args.vec_env, checkpoint_freq=args.checkpoint_freq,
                              stop_rule=args.stop_rule, progress_bar=not args.no_progress,
                              env_kwargs=env_kwargs, init_policy=args.init_policy,
                              init_model=args.init_model,
                              init_log_std=args.init_log_std,
                              init_thrust_scale=args.init_thrust_scale)
            run = train(cfg, args.out)
    except (ConfigError, RunFinishedError, FileExistsError, FileNotFoundError) as exc:
        raise SystemExit(f"colav train: {exc}") from exc
    print(f"run directory: {run}")
    print(f"model: {run / 'final_model.zip'}; figures: colav plot training {run}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train", help="train a PPO agent (SB3) in a colav env; needs the train extra",
        description="Train a PPO agent with Stable-Baselines3. Defaults reproduce thesis "
                    "Table 3.3.1 (8 parallel envs, 1024 steps each per update, 32 minibatches, "
                    "lr 2e-4, gamma 0.999, GAE 0.95, 2x64 tanh MLPs). The run directory holds "
                    "config.json, monitor CSVs, TensorBoard logs, checkpoints and the final "
                    "model. Example: colav train --reward qualitative --out runs/q1 --seed 1",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--reward", default="qualitative", choices=["qualitative", "risk", "path"],
                   help="reward design")
    p.add_argument("--out", help="new run directory")
    p.add_argument("--resume", metavar="RUN_DIR",
                   help="continue RUN_DIR from its newest readable checkpoint (same optimizer "
                        "state and step counter); a finished run is left as it is (error) "
                        "unless --steps extends it; a run that stopped before its first "
                        "checkpoint restarts from scratch")
    p.add_argument("--seed", type=int, default=0, help="seed (env rank r gets seed + r)")
    p.add_argument("--env", default="colav/MovingObstacles-v0", help="registered env id")
    p.add_argument("--hyperparams", default="thesis",
                   help="named set (thesis, fast) or path to an rl-zoo3 style YAML")
    p.add_argument("--steps", type=_positive_int, default=None,
                   help="total env steps (default: n_timesteps of the hyperparameter set), "
                        "rounded up to whole PPO updates (n_steps x n_envs) with a message; "
                        "config.json records the total trained; with --resume, a larger total "
                        "extends the run")
    p.add_argument("--n-envs", type=_positive_int, default=None,
                   help="parallel envs (default: set's)")
    p.add_argument("--vec-env", default="auto",
                   choices=["auto", "native", "grouped", "subproc", "dummy"],
                   help="vectorisation: native (= auto) = colav's batched vector env, all envs "
                        "in one set of array calls; grouped = single envs in one worker "
                        "process per core; subproc = SB3 SubprocVecEnv; dummy = single envs "
                        "in-process")
    p.add_argument("--checkpoint-freq", type=_positive_int, default=50_000,
                   help="checkpoint every N env steps")
    p.add_argument("--stop-rule", action="store_true",
                   help="stop when no collision in the last 500 episodes and the reward has "
                        "plateaued (thesis §4.2.1)")
    p.add_argument("--env-kwargs", default=None,
                   help='JSON env overrides, e.g. \'{"traffic": {"n_moving": 5}}\'')
    p.add_argument("--init-policy", default=None, metavar="AGENT",
                   help="warm start: copy the actor of a shipped agent (qualitative, risk) or "
                        "of a directory with policy.npz; the critic starts fresh")
    p.add_argument("--init-model", default=None, metavar="ZIP",
                   help="warm start from a whole SB3 PPO checkpoint (actor, critic, log std); "
                        "optimizer and step counter start fresh, env and hyperparameters are "
                        "this run's")
    p.add_argument("--init-log-std", type=float, default=-1.0,
                   help="initial log std of the action noise with --init-policy")
    p.add_argument("--init-thrust-scale", type=float, default=1.0,
                   help="with --init-policy: scale the actor's raw thrust output (brings a "
                        "saturated full-thrust policy back within reach of exploration)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)
