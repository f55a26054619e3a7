r"""Ray RLlib PPO on the multi-ship env (issue [2.6]): ``colav train --engine rllib``.

:func:`train_rllib` trains RLlib's PPO (the new API stack: RLModule, Learner, EnvRunner) on
:func:`colav.multi.parallel_env` wrapped as an RLlib ``MultiAgentEnv``: every learner seat
(``"ship_<k>"``) is an agent; fixed-policy and AIS seats are part of the env. By default all
learner seats share one policy (``"shared"``); ``mapping`` gives them their own policy ids
(:func:`policy_table`). Ray runs locally (``ray.init()``) unless ``address`` names a cluster
(``"ray://HOST:10001"`` for Ray Client, ``"auto"`` on a cluster node): see docs/distributed.md.

Written into ``out``:

``rllib_config.json``
    everything that rebuilds the run (:func:`run_config`: the env config, the policy table,
    the PPO settings, the seed, the workers); ``resume`` restores the latest checkpoint and
    refuses a different config;
``checkpoints/iter_<k>``, ``checkpoints/latest.txt``
    RLlib checkpoints (``Algorithm.save_to_path``; restore with
    ``Algorithm.from_checkpoint``);
``progress.jsonl``, ``train.log``
    one line per training iteration: env and agent steps, episodes, episode return mean,
    episode length mean, collisions and goals per episode (the env's ``collision`` /
    ``reached_goal`` infos, summed over the agents), wall time.

The model is colav's agent architecture (``DefaultModelConfig(fcnet_hiddens=[64, 64],
fcnet_activation="tanh", vf_share_layers=False, free_log_std=True)``: separate 2x64 tanh MLPs
for policy and value and a state-independent log std, as the SB3 ``MlpPolicy`` of
src/colav/training/hyperparams/thesis.yml), so :func:`export_numpy_policy` turns a policy of a
checkpoint into colav's ``policy.npz`` agent format (:class:`colav.agents.NumpyPolicy`): its
deterministic action equals RLlib's (the Gaussian mean, clipped to [-1, 1]). PPO settings
default to thesis Table 3.3.1 (:data:`PPO_DEFAULTS`).

Ray, torch and PettingZoo are imported only inside the functions that need them (the
``distributed`` extra: ``pip install -e ".[distributed]"``); the config helpers work without.
RLlib API: https://docs.ray.io/en/latest/rllib/ (Ray 2.61; ``PPOConfig().environment(...)
.multi_agent(policies=..., policy_mapping_fn=...)``, ``ParallelPettingZooEnv``).
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys
import time
from collections.abc import Mapping
from pathlib import Path

from colav.config import ConfigError

ENV_NAME = "colav_multi"
"""The name under which the env creator is registered with Ray (``register_env``)."""

SHARED = "shared"
"""Policy id of the learner seats by default."""

MAPPINGS = ("shared", "per_seat", "own_targets")
"""Named policy mappings (:func:`policy_table`)."""

HIDDEN = (64, 64)
"""Hidden layers of the policy and the value MLPs (tanh): colav's agents (thesis §3.3)."""

PPO_DEFAULTS = {"gamma": 0.999, "lambda_": 0.95, "lr": 2e-4, "entropy_coeff": 0.01,
                "vf_loss_coeff": 0.5, "clip_param": 0.2, "grad_clip": 0.5, "num_epochs": 4,
                "minibatch_size": 256, "train_batch_size_per_learner": 8192}
"""PPO settings: thesis Table 3.3.1 as colav's SB3 runs use them (src/colav/training/
hyperparams/thesis.yml: gamma 0.999, GAE lambda 0.95, lr 2e-4, c2 0.01, c1 0.5, clip 0.2,
grad norm 0.5, 4 epochs, minibatch 256, 8 x 1024 steps per update)."""

EXTRA_HINT = ('RLlib training needs the "distributed" extra: pip install -e ".[distributed]" '
              '(ray[rllib]==2.61.0, torch, pettingzoo)')


def require_ray():
    """Import ray and RLlib, or raise ImportError naming the ``distributed`` extra."""
    try:
        import ray
        from ray.rllib.algorithms.ppo import PPOConfig  # noqa: F401
    except ImportError as exc:
        raise ImportError(f"{EXTRA_HINT} ({exc})") from exc
    return ray


# -- configuration (no ray needed) -------------------------------------------------------------
def learner_agents(env_config: Mapping) -> list[str]:
    """The agent ids of ``env_config`` (the learner seats ``ship_<k>``, seat order), from the
    multi-ship core alone (no PettingZoo)."""
    from colav.multi.core import MultiShipCore

    return list(MultiShipCore(**dict(env_config), judge=False).agent_names)


def policy_table(agents, mapping: str | Mapping | None = None) -> dict[str, str]:
    """Agent id -> policy id.

    ``mapping``: ``"shared"`` / None (every learner seat the policy ``"shared"``),
    ``"per_seat"`` (each seat its own policy, named after it), ``"own_targets"`` (``ship_0``
    -> ``"own"``, every other seat -> ``"targets"``), or a dict agent id -> policy id (seats it
    does not name get ``"shared"``; a key that is no agent is an error)."""
    agents = list(agents)
    if mapping is None or mapping == "shared":
        return {a: SHARED for a in agents}
    if mapping == "per_seat":
        return {a: a for a in agents}
    if mapping == "own_targets":
        return {a: "own" if a == "ship_0" else "targets" for a in agents}
    if isinstance(mapping, Mapping):
        bad = [k for k in mapping if k not in agents]
        if bad:
            raise ConfigError(f"rllib mapping: {', '.join(map(repr, bad))} is not a learner "
                              f"seat; agents: {', '.join(agents)}")
        out = {}
        for a in agents:
            pid = mapping.get(a, SHARED)
            if not isinstance(pid, str) or not pid:
                raise ConfigError(f"rllib mapping[{a!r}]: a policy id must be a non-empty "
                                  f"string, got {pid!r}")
            out[a] = pid
        return out
    raise ConfigError(f"rllib mapping: expected one of {', '.join(MAPPINGS)} or a dict agent "
                      f"-> policy id, got {mapping!r}")


def parse_mapping(text: str | None):
    """``--mapping`` value: a name of :data:`MAPPINGS` or ``ship_0=own,ship_1=b,...``."""
    if text is None or text in MAPPINGS:
        return text
    out = {}
    for item in text.split(","):
        key, sep, val = item.partition("=")
        if not sep or not key.strip() or not val.strip():
            raise ConfigError(f"--mapping: expected {', '.join(MAPPINGS)} or "
                              f"AGENT=POLICY[,AGENT=POLICY], got {text!r}")
        out[key.strip()] = val.strip()
    return out


def run_config(env_config: Mapping | None = None, *, mapping=None, num_workers: int = 2,
               seed: int = 0, ppo: Mapping | None = None, hidden=HIDDEN,
               envs_per_worker: int = 1) -> dict:
    """The JSON-able description of a run (written as ``rllib_config.json``): the env config,
    the agent -> policy table, the PPO settings (:data:`PPO_DEFAULTS` updated with ``ppo``; an
    unknown key is an error), the model, the seed and the workers."""
    env_config = json.loads(json.dumps(dict(env_config or {})))  # JSON-able, a copy
    if isinstance(num_workers, bool) or not isinstance(num_workers, int) or num_workers < 0:
        raise ConfigError(f"rllib: num_workers must be a whole number >= 0, got "
                          f"{num_workers!r}")
    if isinstance(envs_per_worker, bool) or not isinstance(envs_per_worker, int) \
            or envs_per_worker < 1:
        raise ConfigError(f"rllib: envs_per_worker must be a whole number >= 1, got "
                          f"{envs_per_worker!r}")
    settings = dict(PPO_DEFAULTS)
    for k, v in dict(ppo or {}).items():
        if k not in PPO_DEFAULTS:
            raise ConfigError(f"rllib ppo option {k!r} unknown; valid: "
                              f"{', '.join(PPO_DEFAULTS)}")
        settings[k] = v
    hidden = [int(h) for h in hidden]
    if not hidden or min(hidden) < 1:
        raise ConfigError(f"rllib: hidden layers must be positive sizes, got {hidden}")
    try:
        agents = learner_agents(env_config)
    except TypeError as exc:
        raise ConfigError(f"rllib env_config: {exc}") from None
    table = policy_table(agents, mapping)
    return {"env_config": env_config, "policies": table, "ppo": settings, "hidden": hidden,
            "seed": int(seed), "num_workers": num_workers, "envs_per_worker": envs_per_worker}


# -- the env under RLlib -----------------------------------------------------------------------
@functools.cache
def _env_class():
    """``ColavMultiAgentEnv``: RLlib's ``ParallelPettingZooEnv`` over colav's ``ParallelEnv``
    with ``__all__`` set when no agent is left (PettingZoo's wrapper takes all() over the step's
    agents, which misses a step in which one seat terminates and another is truncated)."""
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    class ColavMultiAgentEnv(ParallelPettingZooEnv):
        def step(self, action_dict):
            obs, rew, term, trunc, infos = self.par_env.step(action_dict)
            over = not self.par_env.agents
            truncated = over and any(trunc.values())
            term["__all__"] = over and not truncated
            trunc["__all__"] = truncated
            return obs, rew, term, trunc, infos

    return ColavMultiAgentEnv


def make_env(env_config: Mapping):
    """The env creator registered as :data:`ENV_NAME`: colav's multi-ship env for RLlib."""
    from colav.multi import parallel_env

    cfg = {k: v for k, v in dict(env_config).items()}
    return _env_class()(parallel_env(**cfg))


@functools.cache
def _callbacks_class():
    from ray.rllib.callbacks.callbacks import RLlibCallback

    class ColavCallbacks(RLlibCallback):
        """Logs the collisions and goals of every finished episode (summed over agents)."""

        def on_episode_end(self, *, episode, metrics_logger=None, **kwargs):
            col = goal = 0
            for sa in getattr(episode, "agent_episodes", {}).values():
                try:
                    info = sa.get_infos(-1)
                except (IndexError, KeyError, ValueError):
                    continue
                col += int(bool(info.get("collision", False)))
                goal += int(bool(info.get("reached_goal", False)))
            if metrics_logger is not None:
                metrics_logger.log_value("collisions", col, reduce="mean")
                metrics_logger.log_value("goals", goal, reduce="mean")

    return ColavCallbacks


class PolicyMapping:
    """``policy_mapping_fn`` of a policy table (picklable for the env runners)."""

    def __init__(self, table: Mapping[str, str]):
        self.table = dict(table)

    def __call__(self, agent_id, episode=None, **kwargs) -> str:
        return self.table[agent_id]


def register() -> None:
    """Register the env creator :func:`make_env` with Ray as :data:`ENV_NAME` (needed in any
    process that builds or restores an algorithm: ``Algorithm.from_checkpoint`` looks the env
    up by that name)."""
    require_ray()
    from ray.tune.registry import register_env

    register_env(ENV_NAME, make_env)


def restore(checkpoint):
    """``Algorithm.from_checkpoint(checkpoint)`` with the env registered first."""
    register()
    from ray.rllib.algorithms.algorithm import Algorithm

    return Algorithm.from_checkpoint(str(Path(checkpoint).resolve()))


def algo_config(rc: Mapping):
    """RLlib ``PPOConfig`` of a :func:`run_config` dict."""
    register()
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec

    pids = sorted(set(rc["policies"].values()))
    model = DefaultModelConfig(fcnet_hiddens=list(rc["hidden"]), fcnet_activation="tanh",
                               vf_share_layers=False, free_log_std=True)
    return (PPOConfig()
            .environment(ENV_NAME, env_config=dict(rc["env_config"]))
            .framework("torch")
            .env_runners(num_env_runners=int(rc["num_workers"]),
                         num_envs_per_env_runner=int(rc.get("envs_per_worker", 1)),
                         num_cpus_per_env_runner=1)
            .learners(num_learners=0)
            .multi_agent(policies=set(pids), policy_mapping_fn=PolicyMapping(rc["policies"]),
                         policies_to_train=pids)
            .rl_module(model_config=model,
                       rl_module_spec=MultiRLModuleSpec(
                           rl_module_specs={p: RLModuleSpec() for p in pids}))
            .training(**rc["ppo"])
            .callbacks(_callbacks_class())
            .debugging(seed=int(rc["seed"])))


# -- training ----------------------------------------------------------------------------------
def _get(d: Mapping, *keys, default=math.nan):
    for k in keys:
        if not isinstance(d, Mapping) or k not in d:
            return default
        d = d[k]
    return d


def progress_row(result: Mapping, t0: float) -> dict:
    """The progress line of one ``algo.train()`` result."""
    er = result.get("env_runners", {})

    def num(v):
        return float(v) if isinstance(v, (int, float)) else math.nan

    return {"iteration": int(result.get("training_iteration", 0)),
            "env_steps": int(num(_get(er, "num_env_steps_sampled_lifetime", default=0))),
            "agent_steps": int(num(_get(er, "num_agent_steps_sampled_lifetime", default=0))
                               if not isinstance(_get(er, "num_agent_steps_sampled_lifetime"),
                                                 Mapping) else
                               sum(_get(er, "num_agent_steps_sampled_lifetime").values())),
            "episodes": int(num(_get(er, "num_episodes_lifetime", default=0))),
            "episode_return_mean": num(_get(er, "episode_return_mean")),
            "episode_len_mean": num(_get(er, "episode_len_mean")),
            "collisions_per_episode": num(_get(er, "collisions")),
            "goals_per_episode": num(_get(er, "goals")),
            "wall_s": round(time.time() - t0, 2)}


def latest_checkpoint(out) -> Path | None:
    """The last checkpoint of run directory ``out`` (``checkpoints/latest.txt``), or None."""
    f = Path(out) / "checkpoints" / "latest.txt"
    if not f.exists():
        return None
    p = Path(f.read_text(encoding="utf-8").strip())
    return p if p.is_absolute() else Path(out) / p


def train_rllib(out, steps: int, env_config: Mapping | None = None, *, address: str | None =
                None, num_workers: int = 2, seed: int = 0, mapping=None,
                ppo: Mapping | None = None, hidden=HIDDEN, envs_per_worker: int = 1,
                checkpoint_every: int = 10, resume: bool = False, num_cpus: int | None = None,
                log=print) -> Path:
    """Train RLlib PPO for ``steps`` env steps on ``colav.multi.parallel_env(**env_config)``;
    returns the final checkpoint's path.

    ``address``: None (a local Ray, ``ray.init()``; ``num_cpus`` caps it), ``"auto"`` or
    ``"ray://HOST:PORT"`` (a running cluster). ``mapping``: :func:`policy_table`. ``ppo``:
    overrides of :data:`PPO_DEFAULTS`. A checkpoint is saved every ``checkpoint_every``
    iterations and at the end. ``resume``: go on from ``out``'s latest checkpoint (its
    ``rllib_config.json`` must equal this run's)."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ConfigError(f"rllib: steps must be a whole number >= 1, got {steps!r}")
    rc = run_config(env_config, mapping=mapping, num_workers=num_workers, seed=seed, ppo=ppo,
                    hidden=hidden, envs_per_worker=envs_per_worker)
    ray = require_ray()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg_file = out / "rllib_config.json"
    start = latest_checkpoint(out) if resume else None
    if resume:
        if start is None or not cfg_file.exists():
            raise ConfigError(f"rllib: --resume, but {out} has no checkpoint "
                              f"(checkpoints/latest.txt) and rllib_config.json")
        old = json.loads(cfg_file.read_text(encoding="utf-8"))
        if old != rc:
            diff = sorted(k for k in set(old) | set(rc) if old.get(k) != rc.get(k))
            raise ConfigError(f"rllib: --resume with a different configuration than "
                              f"{cfg_file} (differs in: {', '.join(diff)})")
    cfg_file.write_text(json.dumps(rc, indent=1), encoding="utf-8")
    if not ray.is_initialized():
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False)
    algo = algo_config(rc).build_algo()
    if start is not None:
        algo.restore_from_path(str(start))
        log(f"resumed from {start}")
    ckdir = out / "checkpoints"
    ckdir.mkdir(exist_ok=True)
    t0 = time.time()
    path = None

    def save(it: int) -> Path:
        p = ckdir / f"iter_{it:05d}"
        algo.save_to_path(str(p.resolve()))
        (ckdir / "latest.txt").write_text(p.relative_to(out).as_posix(), encoding="utf-8")
        return p

    try:
        with open(out / "progress.jsonl", "a", encoding="utf-8") as prog, \
                open(out / "train.log", "a", encoding="utf-8") as tlog:
            while True:
                row = progress_row(algo.train(), t0)
                prog.write(json.dumps(row) + "\n")
                prog.flush()
                text = " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                for k, v in row.items())
                tlog.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')} {text}\n")
                tlog.flush()
                log(text)
                done = row["env_steps"] >= steps
                if done or row["iteration"] % max(int(checkpoint_every), 1) == 0:
                    path = save(row["iteration"])
                if done:
                    break
    finally:
        algo.stop()
    log(f"checkpoint {path}")
    return path


# -- export ------------------------------------------------------------------------------------
def module_layers(module) -> tuple[list, list]:
    """The actor of an RLlib ``DefaultPPOTorchRLModule`` as colav's MLP: the weights and
    biases of the actor encoder's and the policy head's Linear layers (the mean rows of the
    last), checking that they are Linear layers with tanh between them (the architecture of
    :class:`colav.agents.NumpyPolicy`); raises ValueError otherwise."""
    import torch.nn as nn

    enc = getattr(module.encoder, "actor_encoder", None)
    if enc is None:
        raise ValueError("the module shares its encoder between policy and value "
                         "(vf_share_layers=True); only separate actors can be exported")
    leaves = [m for part in (enc, module.pi) for m in part.modules()
              if not list(m.children())]
    weights, biases, expect_linear = [], [], True
    for m in leaves:
        if isinstance(m, nn.Linear):
            if not expect_linear:
                raise ValueError("two Linear layers without tanh between them")
            weights.append(m.weight.detach().cpu().numpy().astype(float))
            biases.append(m.bias.detach().cpu().numpy().astype(float))
            expect_linear = False
        elif isinstance(m, nn.Tanh):
            if expect_linear:
                raise ValueError("a tanh where a Linear layer was expected")
            expect_linear = True
        elif isinstance(m, (nn.Identity, nn.Dropout)):
            continue
        else:
            raise ValueError(f"the actor has a {type(m).__name__} layer; colav's agents are "
                             f"Linear/tanh MLPs (fcnet_activation='tanh', no layer norm)")
    if expect_linear or len(weights) < 2:
        raise ValueError("the actor does not end in a linear output layer")
    n = module.action_space.shape[0]
    if weights[-1].shape[0] not in (n, 2 * n):
        raise ValueError(f"the policy head has {weights[-1].shape[0]} outputs for {n} actions")
    weights[-1], biases[-1] = weights[-1][:n], biases[-1][:n]  # the Gaussian mean
    return weights, biases


def export_numpy_policy(checkpoint, out_dir, policy_id: str = SHARED,
                        meta: dict | None = None) -> Path:
    """Write policy ``policy_id`` of an RLlib checkpoint as colav's agent format
    (``policy.npz`` + ``agent.json`` in ``out_dir``; :func:`colav.agents.load_agent` reads it).
    Only the RLModule is loaded (no Ray cluster needed)."""
    require_ray()
    from ray.rllib.core.rl_module.rl_module import RLModule

    from colav.agents import NumpyPolicy

    sub = Path(checkpoint) / "learner_group" / "learner" / "rl_module" / policy_id
    if not sub.exists():
        have = sorted(p.name for p in sub.parent.glob("*") if p.is_dir()) \
            if sub.parent.exists() else []
        raise FileNotFoundError(f"{checkpoint}: no policy {policy_id!r} in the checkpoint "
                                f"(policies: {', '.join(have) or 'none'})")
    module = RLModule.from_checkpoint(str(sub))
    w, b = module_layers(module)
    low = float(module.action_space.low.min())
    high = float(module.action_space.high.max())
    info = {"engine": "rllib", "checkpoint": str(checkpoint), "policy_id": policy_id,
            **(meta or {})}
    rc_file = Path(checkpoint).parent.parent / "rllib_config.json"
    if rc_file.exists():
        info["rllib_config"] = json.loads(rc_file.read_text(encoding="utf-8"))
    return NumpyPolicy(w, b, info, low, high).save(out_dir)


# -- command line ------------------------------------------------------------------------------
def add_arguments(p: argparse.ArgumentParser, common: bool = False) -> None:
    """The RLlib options of ``colav train --engine rllib``: ``--address``, ``--workers``,
    ``--envs-per-worker``, ``--mapping``, ``--ppo``, ``--checkpoint-every``, ``--num-cpus``,
    ``--export``. ``common``: also the options ``colav train`` already has, with the same
    names and meanings (``--out``, ``--steps``, ``--seed``, ``--resume RUN_DIR``,
    ``--reward`` and the multi-agent scene options ``--multi-scenario``, ``--ships``,
    ``--roles``, ``--suite``, ``--case``, ``--heading``, ``--area``, ``--multi-options``), for
    ``python -m colav.training.rllib``."""
    g = p.add_argument_group("RLlib (--engine rllib; docs/distributed.md)")
    g.add_argument("--address", default=None,
                   help="Ray cluster to join: ray://HOST:10001 (Ray Client) or 'auto' on a "
                        "cluster node (default: a local Ray)")
    g.add_argument("--workers", type=int, default=2,
                   help="RLlib env runners (processes sampling the env; default 2)")
    g.add_argument("--envs-per-worker", type=int, default=1,
                   help="envs per env runner (default 1)")
    g.add_argument("--mapping", default=None, metavar="MAPPING",
                   help=f"learner seats -> policy ids: {', '.join(MAPPINGS)} or "
                        "ship_0=own,ship_1=target,... (default: one shared policy)")
    g.add_argument("--ppo", default=None, metavar="JSON",
                   help=f"PPO overrides as JSON (keys: {', '.join(PPO_DEFAULTS)})")
    g.add_argument("--checkpoint-every", type=int, default=10,
                   help="checkpoint every N training iterations (default 10, and at the end)")
    g.add_argument("--num-cpus", type=int, default=None,
                   help="CPUs of a local Ray (default: all)")
    g.add_argument("--export", default=None, metavar="DIR",
                   help="after training, write the shared policy as colav's policy.npz into "
                        "DIR")
    if not common:
        return
    p.add_argument("--out", default=None, help="run directory (default runs/rllib)")
    p.add_argument("--steps", type=int, default=None,
                   help=f"env steps to train (default {DEFAULT_STEPS})")
    p.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    p.add_argument("--resume", default=None, metavar="RUN_DIR",
                   help="go on from RUN_DIR's latest checkpoint (same configuration)")
    p.add_argument("--reward", default="qualitative", choices=["qualitative", "risk"],
                   help="reward design of every seat")
    from colav.commands.train import add_scene_arguments

    add_scene_arguments(p.add_argument_group("the multi-ship scene (colav.multi)"))


DEFAULT_STEPS = 200_000
"""Env steps of ``--engine rllib`` without ``--steps``."""


def _json_arg(text: str | None, what: str) -> dict:
    if not text:
        return {}
    src = text
    if not text.lstrip().startswith("{"):
        path = Path(text)
        if not path.exists():
            raise ConfigError(f"{what}: {text!r} is neither JSON nor a file")
        src = path.read_text(encoding="utf-8")
    try:
        v = json.loads(src)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{what}: not valid JSON ({text!r}): line {exc.lineno}, column "
                          f"{exc.colno}: {exc.msg}") from None
    if not isinstance(v, dict):
        raise ConfigError(f"{what}: expected a JSON object, got {type(v).__name__}")
    return v


def env_config_from_args(args: argparse.Namespace) -> dict:
    """``colav.multi.parallel_env`` keyword arguments from ``colav train``'s scene options
    (absent attributes are left to the env's defaults)."""
    cfg: dict = {}
    scenario = getattr(args, "multi_scenario", None) or "sea"
    cfg["scenario"] = scenario
    if getattr(args, "reward", None):
        cfg["reward"] = args.reward
    roles = getattr(args, "roles", None)
    ships = getattr(args, "ships", None)
    if roles:
        rl = [r.strip() for r in roles.split(",")]
        cfg["roles"] = rl[0] if len(rl) == 1 else rl
    if ships is not None:
        cfg["n_ships"] = int(ships)
    for key in ("suite", "case", "area"):
        v = getattr(args, key, None)
        if v is not None:
            cfg[key] = v
    if scenario == "case" and getattr(args, "heading", 0.0):
        cfg["heading"] = float(args.heading)
    opts = _json_arg(getattr(args, "multi_options", None), "--multi-options")
    if opts:
        cfg["scenario_options"] = opts
    return cfg


def main(args: argparse.Namespace) -> int:
    """Run ``colav train --engine rllib`` from parsed options (:func:`add_arguments`; the
    common ones read from ``args`` when present)."""
    resume = getattr(args, "resume", None)
    out = resume or getattr(args, "out", None) or "runs/rllib"
    try:
        env_config = env_config_from_args(args)
        ppo = _json_arg(args.ppo, "--ppo")
        steps = getattr(args, "steps", None) or DEFAULT_STEPS
        ck = train_rllib(out, int(steps), env_config, address=args.address,
                         num_workers=args.workers, seed=int(getattr(args, "seed", 0) or 0),
                         mapping=parse_mapping(args.mapping), ppo=ppo,
                         envs_per_worker=args.envs_per_worker,
                         checkpoint_every=args.checkpoint_every, resume=bool(resume),
                         num_cpus=args.num_cpus)
        if args.export:
            pids = set(json.loads((Path(out) / "rllib_config.json")
                                  .read_text())["policies"].values())
            pid = SHARED if SHARED in pids else sorted(pids)[0]
            print(f"wrote {export_numpy_policy(ck, args.export, pid)}")
    except (ConfigError, ImportError) as exc:
        print(f"colav train --engine rllib: error: {exc}", file=sys.stderr)
        return 2
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m colav.training.rllib",
        description="RLlib PPO on colav's multi-ship env (colav.multi); the options of "
                    "'colav train --engine rllib'. See docs/distributed.md.")
    add_arguments(p, common=True)
    return p


if __name__ == "__main__":  # pragma: no cover - the command line
    sys.exit(main(_parser().parse_args()))


__all__ = ["DEFAULT_STEPS", "ENV_NAME", "EXTRA_HINT", "HIDDEN", "MAPPINGS", "PPO_DEFAULTS",
           "PolicyMapping", "SHARED", "add_arguments", "algo_config", "env_config_from_args",
           "export_numpy_policy", "latest_checkpoint", "learner_agents", "main", "make_env",
           "module_layers", "parse_mapping", "policy_table", "progress_row", "register",
           "require_ray", "restore", "run_config", "train_rllib"]
