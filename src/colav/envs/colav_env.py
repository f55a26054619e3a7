r"""The colav Gymnasium environment (thesis chapter 3).

Description
    The own ship (CyberShip II, 3 DOF, scaled to 10 m/s) must follow a smooth reference path and
    avoid static obstacles and target ships, sensing them with a 180-ray rangefinder suite
    pooled into 9 sectors. The scenario (training sea, COLREG encounter, real coastline) only
    builds the world; this class owns ``reset``/``step``.

Action Space
    ``Box(-1, 1, (2,), float32)``: ``a[0]`` surge thrust fraction (values <= 0 give zero thrust,
    no reverse), ``a[1]`` yaw moment fraction, **positive turns to starboard**. Actions outside
    the box or non-finite raise ``ValueError`` and leave the state untouched.

Observation Space
    ``Box(float32, (6 + 3 D + 1,))`` = 34 for D = 9, ``s = [s_n, s_p, lambda]`` (Eq. 3.3.1-3.3.4);
    names in :attr:`ColavEnv.feature_names`:

    ======  ===========================  ============================  ===========
    index   feature                      scaling                       range
    ======  ===========================  ============================  ===========
    0       surge u                      u / U_max                     [-1, 1]
    1       sway v                       v / U_max                     [-1, 1]
    2       yaw rate r                   r / yaw_rate_scale            [-1, 1]
    3       cross-track error eps        eps / cte_scale (+ stbd)      [-1, 1]
    4       heading error psi~           psi~ / pi                     [-1, 1]
    5       look-ahead heading error     psi~_LA / pi                  [-1, 1]
    6+3k    sector k closeness c(d_k)    clip(1 - d_k / S_r, 0, 1)     [0, 1]
    7+3k    sector k v_x (clockwise)     v_x / velocity_scale          [-1, 1]
    8+3k    sector k v_y (towards OS)    v_y / velocity_scale          [-1, 1]
    33      lambda                       weight used by this reward    [0, 1]
    ======  ===========================  ============================  ===========

    Values are clipped into the box. Sector 0 is just port of astern; sectors run clockwise.
    With ``EnvConfig.speed_reference`` one more feature follows at index 34,
    ``speed_reference`` = U_ref / U_max in [0, 1] (docs/training-v2.md); the 34 above are
    unchanged.

Rewards
    From the selected reward design (``reward=`` name), see :mod:`colav.rewards`. The named
    terms are in ``info["reward_terms"]``.

Starting State
    Drawn by the scenario from the env RNG (``reset(seed=...)``). The own ship starts at rest on
    the training sea, the coastlines and the replay, and at its full-thrust speed (10 m/s) on
    the path in the COLREG encounters.

Episode End
    * terminated: collision (hull overlaps an obstacle), or goal reached (within ``goal_radius``
      of the path end).
    * truncated: after ``config.max_episode_steps`` steps (the env's own limit; by default the
      scenario's: 2000 on the training sea and the curriculum, 1500 in the encounters and the
      replay, 3000 / 4000 / 2500 in Trondheim / Ørland-Agdenes / Froan).
    * ``step()`` after the end raises ``RuntimeError`` until ``reset()`` (Gymnasium leaves it
      undefined; sailing on would pass through the obstacle).

Arguments
    ``gym.make(id, reward="qualitative", config=None, render_mode=None, reward_options=None,
    scenario_options=None, **overrides)`` where ``overrides`` are :class:`EnvConfig` fields
    (nested dicts allowed), e.g. ``sensor={"n_rays": 90}`` or ``max_episode_steps=500`` with
    ``ColavEnv`` (through ``gym.make`` use ``config={"max_episode_steps": 500}``: Gymnasium's
    own ``max_episode_steps=`` argument only adds its ``TimeLimit`` wrapper). ``scenario_options``
    are the fields of the scenario's typed config (:attr:`ColavEnv.scenario` ``.config``) and
    add to the options the registered id fixes. ``reward_options`` are the reward design's
    configs (``qualitative=``, ``risk=``, ``colreg=``; ``config=`` sets ``EnvConfig.reward``).
    Unknown keys raise an error listing the valid keys, and every value is range checked.

Config dump
    :meth:`ColavEnv.config_dict` returns the complete, resolved configuration as a JSON-able
    dict and :func:`make_from_config` rebuilds the same env from it (same episodes).

Version History
    v0: initial release.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from colav.config import ConfigError, check_bool, check_range, override, to_dict
from colav.dynamics.cybership2 import VesselConfig, VesselModel
from colav.envs.scenarios import TrafficConfig, scenario_class
from colav.guidance.path_following import NavFeatures
from colav.rewards.base import (
    REWARDS,
    RewardConfig,
    RewardDesign,
    Transition,
    make_reward,
)
from colav.sensing.pipeline import make_pooler
from colav.sensing.rangefinder import SensorConfig, ray_angles
from colav.sim.batch import BatchSim, _nav_row

MAX_SUBSTEPS = 1000
"""Most integrator steps per env step (``step_dt / vessel.sim_dt``) [-]: beyond it one step
takes seconds (``step_dt=1e6`` would hang)."""
DEFAULT_MAX_EPISODE_STEPS = 2000
"""Step limit of a scenario class that names none [-] (the training sea's)."""


@dataclass(frozen=True)
class EnvConfig:
    """Complete environment configuration (written next to every run's results)."""

    vessel: VesselConfig = field(default_factory=VesselConfig)
    """Own-ship model [-]. Source: colav.dynamics.cybership2."""
    sensor: SensorConfig = field(default_factory=SensorConfig)
    """Rangefinder suite [-]. Source: colav.sensing.rangefinder."""
    traffic: TrafficConfig = field(default_factory=TrafficConfig)
    """Training-sea layout [-], read by the ``moving_obstacles`` and ``curriculum`` scenarios
    only (any other scenario rejects a non-default value). Source: colav.scenarios.random_sea."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """Shared reward constants [-]. Source: colav.rewards.base."""
    step_dt: float = 1.0
    """Agent time step (action hold time) [s], in (0, 10]: beyond 10 s the own ship moves 100 m
    between collision checks. Source: predecessor MovingObstacles dt = 1 s (gym-auv)."""
    lookahead: float = 3000.0
    """Look-ahead distance Delta_LA [m]. Source: thesis Table 3.3.2."""
    projection_window: float = 300.0
    """Half-width of the windowed closest-point search [m]. Source: colav choice (30 steps of
    travel at U_max)."""
    goal_radius: float = 100.0
    """Goal reached within this distance of the path end [m]. Source: colav choice (the
    predecessor's 50 m or 99 % progress ignored the lateral distance)."""
    u_max: float = 10.0
    """Speed scale U_max of the observation [m/s]. Source: thesis Table 3.3.2."""
    yaw_rate_scale: float = 0.2
    """Yaw-rate scale of the observation [rad/s]. Source: colav choice (full-helm r = 0.12)."""
    cte_scale: float | None = None
    """Cross-track-error scale of the observation [m]; None: the sensor range
    ``sensor.range`` (1500 m). Source: colav choice (= sensor range)."""
    speed_reference: bool = False
    """Speed reference U_ref [-] (docs/training-v2.md, docs/rewards.md): each episode has a
    reference speed (the scenario's: a World's ``speed_reference`` [m/s] where it sets one, e.g.
    the slow part of ``colav/Mixed-v0``, else ``u_max``, the full-thrust speed), the
    observation gets the feature ``speed_reference`` = U_ref / u_max appended at the end (the
    thesis observation stays its prefix) and the path term's speed factor u / U_max becomes
    the tracking factor 1 - |u - U_ref| / U_ref. Source: colav choice (issue [2.7]); False
    keeps the thesis observation and reward bit for bit."""
    max_episode_steps: int | None = None
    """Step limit: the env truncates the episode after this many steps [-]; None: the
    scenario's default (its ``max_episode_steps``: 2000 on the training sea). Source: colav
    choice: 2.5x the nominal time of an 8 km path at 10 m/s for the training sea."""

    def __post_init__(self):
        own = "EnvConfig"
        check_range(own, "step_dt", self.step_dt, 0.0, 10.0, low_open=True, unit="s")
        check_range(own, "lookahead", self.lookahead, 0.0, 1e5, low_open=True, unit="m")
        check_range(own, "projection_window", self.projection_window, 0.0, 1e5,
                    low_open=True, unit="m")
        check_range(own, "goal_radius", self.goal_radius, 0.0, 1e5, low_open=True, unit="m")
        check_range(own, "u_max", self.u_max, 0.0, 100.0, low_open=True, unit="m/s")
        check_range(own, "yaw_rate_scale", self.yaw_rate_scale, 0.0, 10.0, low_open=True,
                    unit="rad/s")
        check_range(own, "cte_scale", self.cte_scale, 0.0, 1e6, low_open=True, unit="m",
                    optional=True)
        check_bool(own, "speed_reference", self.speed_reference)
        check_range(own, "max_episode_steps", self.max_episode_steps, 1, 10_000_000,
                    integer=True, optional=True)
        for name, cls in (("vessel", VesselConfig), ("sensor", SensorConfig),
                          ("traffic", TrafficConfig), ("reward", RewardConfig)):
            if not isinstance(getattr(self, name), cls):
                raise ConfigError(f"{own}.{name} must be a {cls.__name__} (or a mapping of its "
                                  f"fields), got {getattr(self, name)!r}")
        substeps = self.step_dt / self.vessel.sim_dt
        if substeps > MAX_SUBSTEPS:
            raise ConfigError(f"EnvConfig.step_dt / vessel.sim_dt must be <= {MAX_SUBSTEPS} "
                              f"integrator steps per env step, got {self.step_dt:g} / "
                              f"{self.vessel.sim_dt:g} = {substeps:g}")

    def resolved(self, scenario_steps: int | None = None) -> EnvConfig:
        """This config with the derived defaults filled in: ``cte_scale`` = sensor range and
        ``max_episode_steps`` = ``scenario_steps`` (or :data:`DEFAULT_MAX_EPISODE_STEPS`)."""
        fill: dict[str, Any] = {}
        if self.cte_scale is None:
            fill["cte_scale"] = self.sensor.range
        if self.max_episode_steps is None:
            fill["max_episode_steps"] = int(scenario_steps or DEFAULT_MAX_EPISODE_STEPS)
        return dataclasses.replace(self, **fill) if fill else self


def _env_config(config, overrides) -> EnvConfig:
    if config is None:
        config = EnvConfig()
    elif isinstance(config, Mapping):
        config = override(EnvConfig(), config)
    elif not isinstance(config, EnvConfig):
        raise ConfigError(f"config must be an EnvConfig or a mapping of its fields, got "
                          f"{type(config).__name__}")
    return override(config, overrides)


def _option_keys(cls) -> str:
    config_class = getattr(cls, "config_class", None)
    if config_class is None:
        return "see the scenario class"
    return ", ".join(f.name for f in dataclasses.fields(config_class))


def _merge_fixed(name: str, fixed: dict, options: Mapping) -> dict:
    """The options a scenario name fixes plus the user's (which may repeat, not change them)."""
    merged = dict(fixed)
    for key, value in options.items():
        if key in fixed and value != fixed[key]:
            raise ConfigError(f"scenario {name!r} fixes {key}={fixed[key]!r}; got {key}="
                              f"{value!r} (choose the scenario, or the env id, of that {key})")
        merged[key] = value
    return merged


class ColavEnv(gym.Env):
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(self, scenario: str | Any = "moving_obstacles", reward: str | Any = "qualitative",
                 config: EnvConfig | dict | None = None, render_mode: str | None = None,
                 reward_options: dict | None = None, scenario_options: dict | None = None,
                 **overrides: Any):
        cfg = _env_config(config, overrides)
        options = dict(scenario_options or {})
        if isinstance(scenario, str):
            cls, fixed = scenario_class(scenario)
            options = _merge_fixed(scenario, fixed, options)
            if getattr(cls, "config_class", None) is TrafficConfig:
                # The training sea's typed config is EnvConfig.traffic: options go there.
                cfg = dataclasses.replace(cfg, traffic=override(cfg.traffic, options))
                options = {}
        else:
            cls = type(scenario)
            if options:
                raise ConfigError("scenario_options need a scenario name or class path, not a "
                                  "scenario object (configure the object itself)")
        if getattr(cls, "uses_traffic", True) is False and cfg.traffic != TrafficConfig():
            raise ConfigError(f"EnvConfig.traffic (the training-sea layout) is read only by the "
                              f"moving_obstacles and curriculum scenarios; scenario "
                              f"{scenario if isinstance(scenario, str) else cls.__name__!r} "
                              f"ignores it. Set its options with scenario_options instead "
                              f"(valid keys: {_option_keys(cls)})")
        cfg = cfg.resolved(getattr(cls, "max_episode_steps", None))
        reward_options = dict(reward_options or {})
        if "config" in reward_options:  # the shared reward constants live in EnvConfig.reward
            value = reward_options.pop("config")
            if isinstance(value, RewardConfig):
                value = to_dict(value)
            cfg = dataclasses.replace(cfg, reward=override(cfg.reward, value))
        if isinstance(reward, RewardDesign):
            if reward_options:
                raise ConfigError("reward_options need a reward design name, not a design "
                                  "object")
            cfg = dataclasses.replace(cfg, reward=reward.config)
        self.config = cfg
        self.scenario = cls(cfg, **options) if isinstance(scenario, str) else scenario
        self._scenario_ref = scenario if isinstance(scenario, str) else None
        self.reward_fn = make_reward(reward, config=cfg.reward, **reward_options)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} not supported")
        self.render_mode = render_mode
        self.model = VesselModel(cfg.vessel)
        sc = cfg.sensor
        self.ray_angles = ray_angles(sc.n_rays)
        self.pooler = make_pooler(sc)
        names = ["surge", "sway", "yaw_rate", "cross_track_error", "heading_error",
                 "lookahead_heading_error"]
        for k in range(sc.n_sectors):
            names += [f"sector{k}_closeness", f"sector{k}_vx", f"sector{k}_vy"]
        names.append("lambda")
        n_thesis = len(names)
        if cfg.speed_reference:  # appended: the thesis observation stays the prefix
            names.append("speed_reference")
        self.feature_names = tuple(names)
        low = np.full(len(names), -1.0, np.float32)
        high = np.ones(len(names), np.float32)
        low[6:n_thesis - 1:3] = 0.0
        low[n_thesis - 1:] = 0.0
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self._low, self._high = low.astype(np.float64), high.astype(np.float64)
        # The env is the batched core with one member: one pipeline (colav.sim.batch).
        self.sim = BatchSim(1, self.scenario, self.reward_fn, cfg, self.model, self.pooler,
                            (self._low, self._high))
        self._ended: str | None = None
        self._started = False
        self._renderer = None
        self._last_info: dict = {}
        self._prev_info: dict = {}

    # -- API ------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        sim = self.sim
        sim.reset_member(0, self.np_random)
        self._started = True
        self._ended = None
        ev = sim.evaluate(_ROW0, sim.X.copy(), _ZERO_ACTION)
        return self._render_hook((ev.obs[0], self._info(ev)))

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._ended is not None:
            raise RuntimeError(f"the episode has ended ({self._ended} after {self.steps} "
                               f"steps); call reset() before step()")
        a = check_actions(action, 1, single=True)
        sim = self.sim
        sim.refresh(0)  # parts of the World replaced by the user since the last step
        prev = sim.advance(a)
        ev = sim.evaluate(_ROW0, prev, a)
        sim.world(0)  # the World object stays current for whoever holds it (records, wrappers)
        collision, reached = bool(ev.collision[0]), bool(ev.reached[0])
        terminated = collision or reached
        truncated = bool(sim.steps[0] >= self.config.max_episode_steps)
        if terminated or truncated:
            self._ended = "terminated" if terminated else "truncated"
        return self._render_hook((ev.obs[0], float(ev.terms.total[0]), terminated, truncated,
                                  self._info(ev)))

    # -- the member's state (views of the core's arrays) -------------------------------------
    @property
    def world(self):
        """The episode's :class:`~colav.world.world.World`, kept up to date after every step
        (None before reset)."""
        return self.sim.worlds[0] if self._started else None

    @property
    def steps(self) -> int:
        """Steps taken in this episode."""
        return int(self.sim.steps[0])

    @property
    def nav(self) -> NavFeatures:
        """Navigation features after the last reset/step."""
        return _nav_row(self.sim.last.nav, 0)

    @property
    def _sensing(self):
        return self.sim.last.sensing.member(0)

    @property
    def scan(self):
        """The last :class:`~colav.sensing.rangefinder.RayScan`."""
        return self.sim.last.sensing.scan.member(0)

    @property
    def sector_distance(self) -> np.ndarray:
        return self.sim.last.sensing.sector_distance[0]

    @property
    def sector_velocity(self) -> np.ndarray:
        return self.sim.last.sensing.sector_velocity[0]

    @property
    def last_terms(self):
        """The last step's :class:`~colav.rewards.base.RewardTerms`."""
        return self.sim.last.terms.member(0)

    def _transition(self, prev, action, collision) -> Transition:
        """The last evaluation as a :class:`~colav.rewards.base.Transition` (with ``prev``,
        ``action`` and ``collision`` as given)."""
        return Transition(prev, action, self.world.own, self.nav, self.scan,
                          self.sector_distance, self.sector_velocity, self.world, collision,
                          self.ray_angles, self.config.sensor.range)

    # -- configuration --------------------------------------------------------------------------
    def config_dict(self) -> dict[str, Any]:
        """The complete, resolved configuration as a JSON-able dict; :func:`make_from_config`
        rebuilds the same env from it (the same episodes for the same seeds and actions).

        Keys: ``env_id`` (the registered id, or None for a directly built env), ``scenario``
        (name or ``"module:Class"``), ``scenario_options`` (the scenario's typed config; for
        the training sea it is ``config["traffic"]``), ``reward`` (design name),
        ``reward_options`` (the design's configs, the COLREG term's included: None when off)
        and ``config`` (:class:`EnvConfig`, resolved). ``render_mode`` is not part of it.
        """
        sc = self.scenario
        if self._scenario_ref is not None and ":" not in self._scenario_ref:
            name = self._scenario_ref
        else:
            name = f"{type(sc).__module__}:{type(sc).__qualname__}"
        sc_cfg = getattr(sc, "config", None)
        if getattr(type(sc), "config_class", None) is TrafficConfig:
            sc_opts = {}
        elif dataclasses.is_dataclass(sc_cfg):
            sc_opts = to_dict(sc_cfg)
        else:
            raise ConfigError(f"scenario {type(sc).__name__} has no typed config (a dataclass "
                              f"'config' attribute); its options cannot be dumped")
        return {
            "env_id": self.spec.id if self.spec is not None else None,
            "scenario": name,
            "scenario_options": sc_opts,
            "reward": _reward_name(self.reward_fn),
            "reward_options": _reward_options(self.reward_fn),
            "config": to_dict(self.config),
        }

    # -- rendering (colav.rendering reads snapshots only; pygame is imported lazily) -----------
    def snapshot(self):
        """Frozen, read-only :class:`~colav.world.snapshot.WorldSnapshot` of the current state."""
        if not self._started:
            raise RuntimeError("call reset() before snapshot()")
        from colav.world.snapshot import map_attribution, take_snapshot

        # info["colreg"] is added by a wrapper after step returns: in "human" mode (drawn inside
        # step) the panel shows the previous step's encounters.
        colreg = self._last_info.get("colreg", self._prev_info.get("colreg"))
        return take_snapshot(
            self.world, nav=self.nav, lookahead=self.config.lookahead, scan=self.scan,
            ray_angles=self.ray_angles, sector_index=self.pooler.kappa,
            sector_distance=self.sector_distance, sensor_range=self.config.sensor.range,
            reward_terms=self.last_terms.as_dict(), colreg=colreg,
            attribution=map_attribution(getattr(self.scenario, "map_name", None)))

    def render(self):
        """``"rgb_array"``: a uint8 frame of shape ``colav.rendering.FRAME_SHAPE`` (600, 800, 3);
        ``"human"``: draw the live window (returns None); no render mode: None."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode="
                            "'human' or 'rgb_array' to gym.make")
            return None
        if not self._started:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:
            from colav.rendering.renderer2d import Renderer2D

            self._renderer = Renderer2D(self.render_mode, fps=self.metadata["render_fps"])
        return self._renderer.render(self.snapshot())

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()

    def _render_hook(self, result: tuple) -> tuple:
        self._prev_info, self._last_info = self._last_info, result[-1]
        if self.render_mode == "human":
            self.render()
        return result

    # -- internals ------------------------------------------------------------------------------
    def _info(self, ev) -> dict:
        nav = ev.nav
        return {
            "collision": bool(ev.collision[0]),
            "reached_goal": bool(ev.reached[0]),
            "progress": float(nav.progress[0]),
            "cross_track_error": float(nav.cross_track_error[0]),
            "goal_distance": float(nav.goal_distance[0]),
            "reward_terms": ev.terms.member(0).as_dict(),
            "time": float(self.sim.time[0]),
        }


_ROW0 = np.zeros(1, np.intp)
_ZERO_ACTION = np.zeros((1, 2))


def check_actions(action, n: int, single: bool = False) -> np.ndarray:
    """``action`` as a float64 ``(n, 2)`` array; ``ValueError`` naming the member (the env
    member index of a batched env) if it has the wrong shape, is not finite or leaves the box
    [-1, 1]^2 (the state is left untouched)."""
    a = np.asarray(action, dtype=np.float64)
    if single:
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got {a.shape}")
        a = a.reshape(1, 2)
    elif a.shape != (n, 2):
        raise ValueError(f"actions must have shape ({n}, 2) (one row per env member), got "
                         f"{a.shape}")
    m = np.abs(a).max()
    if m <= 1.0 + 1e-6:  # the common case: finite and inside the box (NaN fails the test)
        return a
    bad = ~np.all(np.isfinite(a), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        where = "" if single else f"env member {i}: "
        raise ValueError(f"{where}action must be finite, got {a[i].tolist()}")
    i = int(np.flatnonzero(np.any(np.abs(a) > 1.0 + 1e-6, axis=1))[0])
    where = "" if single else f"env member {i}: "
    raise ValueError(f"{where}action must lie in [-1, 1]^2, got {a[i].tolist()}")


def _reward_name(fn: RewardDesign) -> str:
    name = getattr(fn, "name", None)
    if REWARDS.get(name) is not type(fn):
        raise ConfigError(f"reward design {type(fn).__name__} is not a registered design "
                          f"({', '.join(REWARDS)}); it cannot be dumped by name")
    return name


def _reward_options(fn: RewardDesign) -> dict[str, Any]:
    """The design's option configs (``config`` excepted: it is ``EnvConfig.reward``)."""
    out: dict[str, Any] = {}
    for key in getattr(type(fn), "options", ("config", "colreg")):
        if key == "config":
            continue
        value = getattr(fn, key)
        if key == "colreg":
            value = None if value is None else value.cfg
        out[key] = None if value is None else to_dict(value)
    return out


CONFIG_KEYS = ("env_id", "scenario", "scenario_options", "reward", "reward_options", "config")
"""Keys of :meth:`ColavEnv.config_dict`."""


def make_from_config(d: Mapping[str, Any], render_mode: str | None = None) -> gym.Env:
    """The env described by ``d`` (a :meth:`ColavEnv.config_dict`, e.g. read back from a run's
    ``config.json``). With an ``env_id`` it is made by ``gym.make`` (the registered wrappers
    and spec), else it is a bare :class:`ColavEnv`. Unknown keys raise
    :class:`~colav.config.ConfigError`."""
    unknown = [k for k in d if k not in CONFIG_KEYS]
    if unknown:
        raise ConfigError(f"unknown env config keys {unknown}; valid keys: "
                          f"{', '.join(CONFIG_KEYS)}")
    kwargs = {"scenario": d.get("scenario", "moving_obstacles"),
              "scenario_options": dict(d.get("scenario_options") or {}),
              "reward": d.get("reward", "qualitative"),
              "reward_options": {k: v for k, v in (d.get("reward_options") or {}).items()
                                 if v is not None},
              "config": dict(d.get("config") or {}), "render_mode": render_mode}
    env_id = d.get("env_id")
    if env_id:
        return gym.make(env_id, **kwargs)
    return ColavEnv(**kwargs)
