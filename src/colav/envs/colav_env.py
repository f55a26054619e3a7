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
    * truncated: the ``TimeLimit`` step limit set at registration.

Arguments
    ``gym.make(id, reward="qualitative", config=None, render_mode=None, reward_options=None,
    scenario_options=None, **overrides)`` where
    ``overrides`` are :class:`EnvConfig` fields (nested dicts allowed), e.g.
    ``sensor={"n_rays": 90}``. Unknown keys raise an error listing the valid keys.

Version History
    v0: initial release.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from colav.config import override
from colav.dynamics.cybership2 import VesselConfig, VesselModel
from colav.envs.scenarios import SCENARIOS, TrafficConfig
from colav.guidance.path_following import navigate
from colav.rewards.base import RewardConfig, Transition, make_reward
from colav.sensing.rangefinder import SensorConfig, cast_rays, ray_angles
from colav.sensing.sectors import SectorPooler


@dataclass(frozen=True)
class EnvConfig:
    """Complete environment configuration (written next to every run's results)."""

    vessel: VesselConfig = field(default_factory=VesselConfig)
    """Own-ship model [-]. Source: colav.dynamics.cybership2."""
    sensor: SensorConfig = field(default_factory=SensorConfig)
    """Rangefinder suite [-]. Source: colav.sensing.rangefinder."""
    traffic: TrafficConfig = field(default_factory=TrafficConfig)
    """Training-scenario layout [-]. Source: colav.envs.scenarios."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """Shared reward constants [-]. Source: colav.rewards.base."""
    step_dt: float = 1.0
    """Agent time step (action hold time) [s]. Source: predecessor MovingObstacles dt = 1 s
    (anchor §1.4)."""
    lookahead: float = 3000.0
    """Look-ahead distance Delta_LA [m]. Source: thesis Table 3.3.2."""
    projection_window: float = 300.0
    """Half-width of the windowed closest-point search [m]. Source: colav choice (30 steps of
    travel at U_max)."""
    goal_radius: float = 100.0
    """Goal reached within this distance of the path end [m]. Source: colav choice (the
    predecessor's 50 m or 99 % progress ignored the lateral distance, anchor §2.4)."""
    u_max: float = 10.0
    """Speed scale U_max of the observation [m/s]. Source: thesis Table 3.3.2."""
    yaw_rate_scale: float = 0.2
    """Yaw-rate scale of the observation [rad/s]. Source: colav choice (full-helm r = 0.12)."""
    cte_scale: float = 1500.0
    """Cross-track-error scale of the observation [m]. Source: colav choice (= sensor range)."""
    max_episode_steps: int = 2000
    """Step limit used by the registered ids (truncation) [-]. Source: colav choice: 2.5x the
    nominal time of an 8 km path at 10 m/s."""


def _resolve_scenario(scenario, cfg: EnvConfig, options: dict):
    """A scenario object from a registered name, an import path ``"pkg.mod:Class"`` or an object."""
    if not isinstance(scenario, str):
        return scenario
    if ":" in scenario:
        module, _, attr = scenario.partition(":")
        cls = getattr(importlib.import_module(module), attr)
    elif scenario in SCENARIOS:
        cls = SCENARIOS[scenario]
    else:
        raise ValueError(f"unknown scenario {scenario!r}; valid: {sorted(SCENARIOS)} or "
                         f"'package.module:Class'")
    return cls(cfg, **options)


class ColavEnv(gym.Env):
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(self, scenario: str | Any = "moving_obstacles", reward: str | Any = "qualitative",
                 config: EnvConfig | dict | None = None, render_mode: str | None = None,
                 reward_options: dict | None = None, scenario_options: dict | None = None,
                 **overrides: Any):
        if isinstance(config, dict):
            config = override(EnvConfig(), config)
        cfg = override(config or EnvConfig(), overrides)
        self.config = cfg
        self.scenario = _resolve_scenario(scenario, cfg, scenario_options or {})
        self.reward_fn = make_reward(reward, config=cfg.reward, **(reward_options or {}))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} not supported")
        self.render_mode = render_mode
        self.model = VesselModel(cfg.vessel)
        sc = cfg.sensor
        self.ray_angles = ray_angles(sc.n_rays)
        self.pooler = SectorPooler(sc.n_rays, sc.n_sectors, sc.gamma_c, sc.feasibility_width,
                                   sc.range)
        names = ["surge", "sway", "yaw_rate", "cross_track_error", "heading_error",
                 "lookahead_heading_error"]
        for k in range(sc.n_sectors):
            names += [f"sector{k}_closeness", f"sector{k}_vx", f"sector{k}_vy"]
        names.append("lambda")
        self.feature_names = tuple(names)
        low = np.full(len(names), -1.0, np.float32)
        high = np.ones(len(names), np.float32)
        low[6:-1:3] = 0.0
        low[-1] = 0.0
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self._low, self._high = low.astype(np.float64), high.astype(np.float64)
        self.world = None
        self._renderer = None
        self._last_info: dict = {}
        self._prev_info: dict = {}

    # -- API ------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.world = self.scenario.build(self.np_random, self.config)
        self.steps = 0
        w = self.world
        self.nav = navigate(w.path, w.own.x, w.own.y, w.own.psi, None, self.config.lookahead)
        self._sense()
        collision = w.collision()
        terms = self.reward_fn.terms(self._transition(w.own, np.zeros(2), collision))
        self.last_terms = terms
        return self._render_hook((self._observation(terms.lam), self._info(collision, terms)))

    def step(self, action):
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        if np.any(np.abs(a) > 1.0 + 1e-6):
            raise ValueError(f"action must lie in [-1, 1]^2, got {a.tolist()}")
        cfg = self.config
        w = self.world
        prev = w.own
        w.own = self.model.step(prev, a, cfg.step_dt)
        w.time += cfg.step_dt
        w.ships.set_time(w.time)
        self.steps += 1
        self.nav = navigate(w.path, w.own.x, w.own.y, w.own.psi, self.nav.s, cfg.lookahead,
                            cfg.projection_window)
        self._sense()
        collision = w.collision()
        terms = self.reward_fn.terms(self._transition(prev, a, collision))
        self.last_terms = terms
        reached = self._reached_goal()
        terminated = bool(collision or reached)
        return self._render_hook((self._observation(terms.lam), float(terms.total), terminated,
                                  False, self._info(collision, terms, reached)))

    # -- rendering (colav.rendering reads snapshots only; pygame is imported lazily) -----------
    def snapshot(self):
        """Frozen, read-only :class:`~colav.world.snapshot.WorldSnapshot` of the current state."""
        if self.world is None:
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
        if self.world is None:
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
    def _sense(self) -> None:
        w, sc = self.world, self.config.sensor
        o = w.own
        if len(w.ships):
            a, b, vel, owner = w.ship_segments(within=sc.range)
        else:
            a = b = vel = owner = None
        if len(w.polygons):
            idx = w.polygons.edges_facing(o.x, o.y, w.polygons.edges_near(o.x, o.y, sc.range))
            pa, pb = w.polygons.a[idx], w.polygons.b[idx]
            if a is None:
                a, b = pa, pb
                vel, owner = np.zeros((len(idx), 2)), np.full(len(idx), -1)
            else:
                a, b = np.concatenate([a, pa]), np.concatenate([b, pb])
                vel = np.concatenate([vel, np.zeros((len(idx), 2))])
                owner = np.concatenate([owner, np.full(len(idx), -1)])
        c = w.circles
        self.scan = cast_rays(o.x, o.y, o.psi, sc.n_rays, sc.range,
                              c.centers if len(c) else None, c.radii if len(c) else None,
                              a, b, vel, owner)
        self.sector_distance = self.pooler.pool(
            self.scan.distance, self.scan.moving if sc.moving_pooling == "nearest" else None)
        self.sector_velocity = self.pooler.velocities(o.psi, self.scan.distance,
                                                      self.scan.velocity, self.scan.moving)

    def _transition(self, prev, action, collision) -> Transition:
        return Transition(prev, action, self.world.own, self.nav, self.scan,
                          self.sector_distance, self.sector_velocity, self.world, collision,
                          self.ray_angles, self.config.sensor.range)

    def _reached_goal(self) -> bool:
        return self.nav.goal_distance <= self.config.goal_radius

    def _observation(self, lam: float) -> np.ndarray:
        cfg, o, nav = self.config, self.world.own, self.nav
        sc = cfg.sensor
        obs = np.empty(len(self.feature_names))
        obs[0] = o.u / cfg.u_max
        obs[1] = o.v / cfg.u_max
        obs[2] = o.r / cfg.yaw_rate_scale
        obs[3] = nav.cross_track_error / cfg.cte_scale
        obs[4] = nav.heading_error / math.pi
        obs[5] = nav.lookahead_heading_error / math.pi
        obs[6:-1:3] = 1.0 - self.sector_distance / sc.range
        obs[7:-1:3] = self.sector_velocity[:, 0] / sc.velocity_scale
        obs[8:-1:3] = self.sector_velocity[:, 1] / sc.velocity_scale
        obs[-1] = lam
        np.clip(obs, self._low, self._high, out=obs)
        return obs.astype(np.float32)

    def _info(self, collision: bool, terms, reached: bool = False) -> dict:
        nav = self.nav
        return {
            "collision": bool(collision),
            "reached_goal": bool(reached),
            "progress": nav.progress,
            "cross_track_error": nav.cross_track_error,
            "goal_distance": nav.goal_distance,
            "reward_terms": terms.as_dict(),
            "time": self.world.time,
        }
