"""``colav train``: train a PPO agent (thesis hyperparameters by default), or resume a run;
``--multi-agent``: one parameter-shared policy for every learner seat of multi-ship scenes
(:mod:`colav.training.multi_vec`); ``--engine rllib``: Ray RLlib's PPO on the multi-ship env
(:mod:`colav.training.rllib`, docs/distributed.md)."""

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
    if args.engine == "rllib":
        from colav.training.rllib import main as rllib_main

        return rllib_main(args)
    from colav.config import ConfigError
    from colav.training import TrainConfig, resume, train
    from colav.training.ppo import RunFinishedError

    try:
        if args.resume:
            from colav.training.multi_vec import is_multi_run, resume_multi

            if is_multi_run(args.resume):
                run = resume_multi(args.resume, args.steps)
            else:
                if args.multi_agent:
                    raise ConfigError(f"{args.resume} is not a multi-agent run (its "
                                      f"config.json has no 'multi' section)")
                run = resume(args.resume, args.steps)
        else:
            if not args.out:
                raise SystemExit("colav train: --out RUN_DIR is required (or --resume RUN_DIR)")
            try:
                env_kwargs = json.loads(args.env_kwargs) if args.env_kwargs else {}
            except json.JSONDecodeError as exc:
                raise ConfigError(f"--env-kwargs is not valid JSON: {exc}") from None
            cfg = TrainConfig(env_id=args.env, reward=args.reward, hyperparams=args.hyperparams,
                              seed=args.seed, total_timesteps=args.steps, n_envs=args.n_envs,
                              vec_env=args.vec_env, checkpoint_freq=args.checkpoint_freq,
                              stop_rule=args.stop_rule, progress_bar=not args.no_progress,
                              env_kwargs=env_kwargs, init_policy=args.init_policy,
                              init_model=args.init_model,
                              init_log_std=args.init_log_std,
                              init_thrust_scale=args.init_thrust_scale)
            if args.multi_agent:
                run = _train_multi(cfg, args)
            else:
                run = train(cfg, args.out)
    except (ConfigError, RunFinishedError, FileExistsError, FileNotFoundError) as exc:
        raise SystemExit(f"colav train: {exc}") from exc
    print(f"run directory: {run}")
    print(f"model: {run / 'final_model.zip'}; figures: colav plot training {run}")
    return 0


def _multi_config(args):
    """The :class:`~colav.training.multi_vec.MultiTrainConfig` of the ``--multi-*`` options."""
    from colav.config import ConfigError
    from colav.training.multi_vec import MultiTrainConfig

    try:
        options = json.loads(args.multi_options) if args.multi_options else {}
    except json.JSONDecodeError as exc:
        raise ConfigError(f"--multi-options is not valid JSON: {exc}") from None
    if not isinstance(options, dict):
        raise ConfigError(f"--multi-options must be a JSON object, got {args.multi_options!r}")
    roles = [r.strip() for r in args.roles.split(",")] if args.roles else None
    ships = args.ships
    if ships is None and args.multi_scenario == "sea":
        ships = len(roles) if roles and len(roles) > 1 else 4
    if roles is not None and len(roles) == 1:  # one role for every seat
        if ships is None:
            raise ConfigError("--roles with a single role needs --ships N (one role per seat)")
        roles = roles * ships
    return MultiTrainConfig(scenario=args.multi_scenario, n_ships=ships, roles=roles,
                            scenes=args.scenes, ended=args.ended, suite=args.suite,
                            case=args.case, heading=args.heading, area=args.area,
                            scenario_options=options)


def _train_multi(cfg, args):
    from colav.training.multi_vec import train_multi

    if cfg.vec_env not in ("auto", "native"):
        from colav.config import ConfigError

        raise ConfigError("--vec-env does not apply to --multi-agent (the multi-ship adapter "
                          "steps its scenes in-process)")
    return train_multi(cfg, _multi_config(args), args.out)


def add_scene_arguments(m) -> None:
    """The multi-ship scene options (``colav.multi``) of ``colav train --multi-agent`` and
    ``--engine rllib`` (also ``python -m colav.training.rllib``): one definition for both."""
    m.add_argument("--multi-scenario", default="sea", choices=["sea", "case", "coastal"],
                   help="colav.multi scenario")
    m.add_argument("--ships", type=_positive_int, default=None,
                   help="ships (seats) per scene (sea: default 4; coastal: own ship and its "
                        "nearest; case: the case's count)")
    m.add_argument("--roles", default=None,
                   help="comma-separated role per seat: learner, ais, or a policy name "
                        "(qualitative, hold_course, sbmpc, ...); at least one learner; "
                        "default all learners")
    m.add_argument("--suite", default=None, help="case scenario: suite name")
    m.add_argument("--case", default=None, help="case scenario: case id")
    m.add_argument("--heading", type=float, default=0.0, help="case scenario: rotation [deg]")
    m.add_argument("--area", default=None,
                   help="coastal scenario: trondheim, orland_agdenes or froan")
    m.add_argument("--multi-options", default=None,
                   help='JSON scenario options, e.g. \'{"start_distance": [3000, 4000]}\' '
                        "(SeaConfig fields for sea)")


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
    m = p.add_argument_group(
        "multi-agent (parameter-shared) training",
        "--multi-agent trains one policy for every learner seat of colav.multi scenes: slot "
        "r*L+k of the vector env is learner seat k of scene r (colav.training.multi_vec); "
        "--steps counts agent steps, the PPO hyperparameters are the set's (n_envs = scenes "
        "x learner seats), the policy runs in --env (same observation and action spaces) and "
        "ships like a single-agent one. Example: colav train --multi-agent --ships 4 "
        "--hyperparams thesis-batched --out runs/m1")
    m.add_argument("--multi-agent", action="store_true",
                   help="parameter-shared multi-ship training (see the group text)")
    add_scene_arguments(m)
    m.add_argument("--scenes", type=_positive_int, default=None,
                   help="scenes stepped side by side (default: the set's n_envs / learner "
                        "seats)")
    m.add_argument("--ended", default="mask", choices=["mask", "scene"],
                   help="a seat that ends before its scene: mask = the scene runs on, the "
                        "slot's ghost steps are left out of the PPO loss (exact per-seat "
                        "episodes); scene = the first seat to end truncates the others and "
                        "resets the scene")
    p.add_argument("--engine", default="sb3", choices=["sb3", "rllib"],
                   help="sb3 = Stable-Baselines3 PPO in this process (single-agent, or "
                        "--multi-agent); rllib = Ray RLlib PPO on the multi-ship env "
                        "(colav.multi), locally or on a cluster with --address; needs the "
                        "distributed extra (docs/distributed.md)")
    from colav.training.rllib import add_arguments as rllib_arguments

    rllib_arguments(p)
    p.set_defaults(func=_run)
