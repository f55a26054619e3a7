"""Training configuration and named hyperparameter sets (rl-zoo3 YAML, keyed by env id)."""

from __future__ import annotations

import ast
import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from colav.config import ConfigError

HYPERPARAM_DIR = Path(__file__).with_name("hyperparams")


@dataclass(frozen=True)
class TrainConfig:
    """One training run. Written to ``config.json`` in the run directory."""

    env_id: str = "colav/MovingObstacles-v0"
    """Registered env id [-]. Source: colav default, the thesis training env (§3.1)."""
    reward: str = "qualitative"
    """Reward design name ("qualitative", "risk", "path") [-]. Source: thesis §3.4/§3.5."""
    hyperparams: str = "thesis"
    """Named hyperparameter set (a YAML in colav/training/hyperparams) or a YAML path [-].
    Source: thesis Table 3.3.1 ("thesis"); "fast" is tuned for throughput."""
    seed: int = 0
    """Seed of the run; env rank r is seeded seed + r [-]. Source: SB3 convention."""
    total_timesteps: int | None = None
    """Env steps to train; None takes n_timesteps from the hyperparameter set [steps].
    Source: hyperparameter YAML."""
    n_envs: int | None = None
    """Parallel envs; None takes n_envs from the hyperparameter set [-]. Source: thesis N_A = 8."""
    vec_env: str = "auto"
    """"native" (colav's batched vector env in the learner process, through the SB3 adapter
    colav.training.sb3_vec), "grouped" (single envs spread over one worker process per core),
    "subproc" (SB3, one process per env), "dummy" (single envs in-process) or "auto" (=
    native) [-]. Source: colav choice: the batched core steps all envs in one set of array
    calls (docs/performance.md); the others give the same episodes for the same seeds."""
    checkpoint_freq: int = 50_000
    """Save a checkpoint every this many env steps (all envs together) [steps]. Source: colav
    choice: a SIGKILL loses at most this much training."""
    stop_rule: bool = False
    """Stop early by the thesis rule: no collision in the last ``stop_window`` episodes and the
    episode reward has plateaued [-]. Source: thesis §4.2.1 (stopped after ~4000 episodes)."""
    stop_window: int = 500
    """Episode window of the stopping rule [episodes]. Source: thesis §4.2.1 (500)."""
    plateau_tol: float = 0.05
    """Plateau test: |mean(last window) - mean(previous window)| <= tol (|mean(previous)| + 1)
    [-]. Source: colav choice (the thesis judged the plateau by eye)."""
    torch_threads: int = 1
    """torch CPU threads in the learner process [-]. Source: colav choice: the env workers
    need the other cores, and one thread keeps results bit-reproducible."""
    progress_bar: bool = True
    """Show a tqdm progress bar [-]. Source: colav choice."""
    env_kwargs: dict = field(default_factory=dict)
    """Extra gym.make keyword overrides for the env (EnvConfig fields) [-]. Source: colav."""
    init_policy: str | None = None
    """Warm start: a shipped agent name or a directory holding ``policy.npz``; the actor MLP
    and action head start from its weights, the critic from scratch [-]. Source: colav choice
    (fine-tuning the session-1 agents on the curriculum, docs/agents.md)."""
    init_model: str | None = None
    """Warm start from a whole Stable-Baselines3 PPO checkpoint (``.zip``): actor, critic and
    action log std are copied, the optimizer and step counter start fresh, and the env,
    reward and hyperparameters are this run's own (unlike ``resume``). Exclusive with
    ``init_policy`` [-]. Source: colav choice (fine-tuning stages, docs/agents.md): a fresh
    critic first drags a trained actor down for ~1 M steps."""
    init_log_std: float = -1.0
    """Initial log standard deviation of the Gaussian actions when ``init_policy`` is set
    (std 0.37 in units of the [-1, 1] action) [-]. Source: colav choice: SB3's default 0 (std 1)
    would swamp a trained policy with noise."""
    init_thrust_scale: float = 1.0
    """With ``init_policy``: multiply the warm-started actor's surge-thrust output (weights and
    bias of row 0 of the action head) by this factor [-]. Source: colav choice. PPO's
    Gaussian mean is not squashed, so a trained agent's raw thrust drifts far above the
    action limit 1 (median 4.4 / 3.4 for the session-1 qualitative / risk agents); the
    clipped action is then always full thrust and no exploration noise ever slows the ship.
    Scaling the row back towards 1 keeps the full-thrust behaviour but lets the noise reach
    lower thrust again (docs/agents.md: not enough by itself to learn slowing down)."""

    def __post_init__(self):
        check_count("total_timesteps", self.total_timesteps, optional=True)
        check_count("n_envs", self.n_envs, optional=True)
        check_count("checkpoint_freq", self.checkpoint_freq)


def check_count(name: str, value, optional: bool = False) -> int | None:
    """``value`` if it is a positive integer (or None when ``optional``), else
    :class:`~colav.config.ConfigError` naming ``name`` and the value."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value <= 0:
        raise ConfigError(f"{name} must be a positive integer"
                          f"{' or None' if optional else ''}, got {value!r}")
    return int(value)


def _policy_kwargs(text: str) -> dict:
    """Safely evaluate an rl-zoo3 ``policy_kwargs`` string like
    ``"dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)"``."""
    import torch.nn as nn

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
                and node.func.id == "dict" and not node.args:
            return {kw.arg: ev(kw.value) for kw in node.keywords}
        if isinstance(node, ast.Dict):
            return {ev(k): ev(v) for k, v in zip(node.keys, node.values)}
        if isinstance(node, ast.List | ast.Tuple):
            return [ev(e) for e in node.elts]
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id == "nn" and hasattr(nn, node.attr):
            return getattr(nn, node.attr)
        raise ConfigError(f"unsupported expression in policy_kwargs: {ast.dump(node)}")

    return ev(ast.parse(text, mode="eval"))


def load_hyperparams(name_or_path: str, env_id: str) -> dict[str, Any]:
    """Hyperparameters for ``env_id`` from a named set or a YAML file (rl-zoo3 layout).

    Returns a plain dict (``policy_kwargs`` still a string, as in the YAML) so it can be written
    to the run's config.json.
    """
    path = Path(name_or_path)
    if not path.suffix:
        path = HYPERPARAM_DIR / f"{name_or_path}.yml"
    if not path.exists():
        names = sorted(p.stem for p in HYPERPARAM_DIR.glob("*.yml"))
        raise ConfigError(f"hyperparameter set {name_or_path!r} not found; named sets: "
                          f"{', '.join(names)} (or give a path to a YAML file)")
    with open(path, encoding="utf-8") as fh:
        data = yaml.safe_load(fh) or {}
    if env_id not in data:
        raise ConfigError(f"{path}: no entry for env {env_id!r}; entries: {', '.join(data)}")
    hp = dict(data[env_id])
    allowed = {"n_envs", "n_timesteps", "policy", "n_steps", "batch_size", "n_epochs", "gamma",
               "gae_lambda", "learning_rate", "ent_coef", "vf_coef", "clip_range",
               "max_grad_norm", "policy_kwargs", "normalize", "use_sde", "sde_sample_freq"}
    unknown = set(hp) - allowed
    if unknown:
        raise ConfigError(f"{path}: unknown hyperparameters {sorted(unknown)}; valid: "
                          f"{', '.join(sorted(allowed))}")
    return hp
