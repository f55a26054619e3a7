"""The training sea (thesis §3.1 MovingObstacles, ``colav/MovingObstacles-v0``): a random path,
static circles and constant-velocity target ships aimed at the own ship's path.

:class:`TrafficConfig` is its layout (``EnvConfig.traffic``); :data:`MAX_OBJECTS` bounds the
number of obstacles or ships any scenario may ask for. The scenario protocol and the lookup of a
scenario by name are in :mod:`colav.envs.scenarios`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from colav.baselines.traffic import (
    check_behaviours,
    check_mix,
    draw_behaviours,
    per_ship,
    plan_traffic,
    planner_factory,
)
from colav.config import ConfigError, check_interval, check_range, override
from colav.dynamics.cybership2 import VesselState
from colav.geometry import wrap_angle
from colav.world.obstacles import StaticCircles, TargetShips
from colav.world.path import random_training_path
from colav.world.world import World


@dataclass(frozen=True)
class TrafficConfig:
    """Training-scenario layout (thesis §3.1 MovingObstacles; gym-auv
    ``gym_auv/envs/movingobstacles.py``)."""

    path_length: float = 8000.0
    """Chord length of the random path [m]. Source: predecessor 800 units (gym-auv
    ``gym_auv/objects/path.py``)."""
    path_lateral_std: float = 0.1
    """Std of interior-waypoint offsets as a fraction of the path length [-]. Source: colav
    choice giving 1-4 gentle bends (predecessor: scalar diagonal offsets, gym-auv
    ``gym_auv/objects/path.py``)."""
    n_static: int = 10
    """Number of static circular obstacles [-]. Source: the predecessor's 10-11 (gym-auv
    ``gym_auv/envs/movingobstacles.py``)."""
    static_lateral_std: float = 250.0
    """Std of the static obstacles' offset from the path [m]. Source: predecessor sigma 25 units
    applied to static obstacles in the author's fork scale; chosen so obstacles are near the
    path."""
    static_radius: tuple[float, float] = (50.0, 250.0)
    """Uniform range of static-obstacle radii [m]. Source: colav choice (predecessor 150-390 m)."""
    n_moving: int = 17
    """Number of target ships [-]. Source: predecessor MovingObstacles (17)."""
    ts_speed: tuple[float, float] = (5.0, 7.0)
    """Uniform range of target-ship speeds [m/s]. Source: thesis §3.5 ("6 +- 1 m/s")."""
    ts_length: tuple[float, float] = (50.0, 200.0)
    """Uniform range of target-ship lengths [m]. Source: colav choice (large ships, thesis §4.1)."""
    ts_beam_ratio: tuple[float, float] = (0.14, 0.18)
    """Uniform range of beam/length ratios [-]. Source: typical merchant hulls (L/B 5.5-7)."""
    ts_meeting_std: float = 300.0
    """Std of the lateral offset of a ship's meeting point from the path [m]. Source: colav
    choice: each ship is aimed to pass near the path when the own ship is expected there."""
    own_nominal_speed: float = 8.0
    """Own-ship speed used to time the meetings [m/s]. Source: colav choice (80 % of U_max)."""
    ts_min_start_distance: float = 1000.0
    """Minimum initial distance of any target ship from the own ship [m]. Source: colav choice."""
    start_offset: float = 250.0
    """Own-ship start is path start + U(-a, a)^2 [m]. Source: predecessor 25 units (gym-auv
    ``gym_auv/envs/movingobstacles.py``)."""
    start_heading_spread: float = math.pi
    """Initial heading is path angle + U(-a, a) [rad]. Source: predecessor (fully random)."""
    reactive_share: float = 0.0
    """Probability that a target ship is reactive, steered by a planner from its own bridge
    (colav.baselines.traffic.PlannedTargetShips) instead of keeping course and speed [-].
    Source: colav choice (issue [2.5]); 0 keeps the thesis traffic and the shipped agents'
    episodes bit for bit."""
    behaviour_mix: dict[str, float] = field(default_factory=lambda: {"rules": 1.0})
    """Weights of the reactive ships' behaviours over "rules", "sbmpc", "vo" [-] (normalised).
    Source: colav choice (the rule state machine: the cheapest traffic that gives way)."""
    ts_behaviour: str | tuple[str, ...] = "none"
    """Fixed target-ship behaviour instead of a drawn mix [-]: "none" (keep course and speed,
    the thesis), or "rules", "sbmpc", "vo", a "module:Class" planner (each ship steered from
    its own bridge, colav.baselines.traffic.PlannedTargetShips); one name for every ship or a
    list of ``n_moving`` names in placement order. Not with ``reactive_share`` > 0. Source:
    colav choice (issue [2.5]); "none" keeps the thesis traffic bit for bit."""

    def __post_init__(self):
        own = "TrafficConfig"
        check_range(own, "path_length", self.path_length, 0.0, 1e6, low_open=True, unit="m")
        check_range(own, "path_lateral_std", self.path_lateral_std, 0.0, 1.0)
        check_range(own, "n_static", self.n_static, 0, MAX_OBJECTS, integer=True)
        check_range(own, "static_lateral_std", self.static_lateral_std, 0.0, unit="m")
        check_interval(own, "static_radius", self.static_radius, 0.0, low_open=True, unit="m")
        check_range(own, "n_moving", self.n_moving, 0, MAX_OBJECTS, integer=True)
        check_interval(own, "ts_speed", self.ts_speed, 0.0, 50.0, low_open=True, unit="m/s")
        check_interval(own, "ts_length", self.ts_length, 0.0, low_open=True, unit="m")
        check_interval(own, "ts_beam_ratio", self.ts_beam_ratio, 0.0, 1.0, low_open=True)
        check_range(own, "ts_meeting_std", self.ts_meeting_std, 0.0, unit="m")
        check_range(own, "own_nominal_speed", self.own_nominal_speed, 0.0, 50.0, low_open=True,
                    unit="m/s")
        check_range(own, "ts_min_start_distance", self.ts_min_start_distance, 0.0, unit="m")
        check_range(own, "start_offset", self.start_offset, 0.0, unit="m")
        check_range(own, "start_heading_spread", self.start_heading_spread, 0.0, math.pi,
                    unit="rad")
        check_range(own, "reactive_share", self.reactive_share, 0.0, 1.0)
        object.__setattr__(self, "behaviour_mix",
                           check_mix(own, "behaviour_mix", self.behaviour_mix))
        object.__setattr__(self, "ts_behaviour", check_behaviours(
            own, "ts_behaviour", self.ts_behaviour,
            n=None if isinstance(self.ts_behaviour, str) else self.n_moving))
        if self.reactive_share > 0 and fixed_behaviours(self) is not None:
            raise ConfigError(f"{own}: give either reactive_share (a drawn behaviour mix) or "
                              f"ts_behaviour (fixed behaviours), not both; got reactive_share "
                              f"{self.reactive_share} and ts_behaviour {self.ts_behaviour!r}")


def fixed_behaviours(tc: TrafficConfig) -> list[str] | None:
    """``tc.ts_behaviour`` as one name per target ship, or None where every ship is "none"."""
    names = per_ship(tc.ts_behaviour, tc.n_moving)
    return None if all(b == "none" for b in names) else names


MAX_OBJECTS = 1000
"""Largest number of static obstacles or target ships a scenario may ask for [-] (a guard
against typos: 17 ships take ~1 ms per step, 1000 about 50 ms)."""
MAX_PLACEMENT_TRIES = 100_000
"""Rejection sampling of obstacle and ship positions gives up after this many draws with an
error naming the fields to relax, instead of hanging (the defaults need a few dozen)."""


class MovingObstaclesScenario:
    """Training distribution: random path, static circles and constant-velocity target ships.

    Each target ship is aimed at a meeting point near the path (arc length ``s_m ~ U(0.15, 0.95)
    L``, lateral offset ``N(0, ts_meeting_std)``) at the time the own ship would reach it at
    ``own_nominal_speed``, with a uniformly random course; so the traffic really meets the own ship
    from every bearing (head-on, crossing, overtaking) instead of drifting away as in the
    predecessor.
    """

    name = "moving_obstacles"
    config_class = TrafficConfig
    """Its typed config is ``EnvConfig.traffic``: the env merges this scenario's
    ``scenario_options`` (TrafficConfig keys) into it."""
    uses_traffic = True
    max_episode_steps = 2000
    """Default step limit [-]: 2.5x the nominal time of an 8 km path at 10 m/s."""
    synthetic_traffic = True
    map_name = None

    def __init__(self, env_config=None, **options):
        base = env_config.traffic if env_config is not None else TrafficConfig()
        self.config = override(base, options)
        self.last_params: dict = {}
        if self.config.reactive_share > 0:
            for b in self.config.behaviour_mix:  # a missing planner is an error now
                planner_factory(b)
        self.ts_behaviours = fixed_behaviours(self.config)
        for k, b in enumerate(self.ts_behaviours or ()):
            if b != "none":
                planner_factory(b, k)

    @property
    def traffic(self) -> TrafficConfig:
        """The layout in use (= ``config``)."""
        return self.config

    def build(self, rng: np.random.Generator, cfg) -> World:
        tc = self.traffic
        path = random_training_path(rng, tc.path_length, tc.path_lateral_std)
        sx, sy = path.start
        x0 = sx + rng.uniform(-tc.start_offset, tc.start_offset)
        y0 = sy + rng.uniform(-tc.start_offset, tc.start_offset)
        psi0 = path.angle(0.0) + rng.uniform(-tc.start_heading_spread, tc.start_heading_spread)
        psi0 = wrap_angle(psi0)
        own = VesselState(x0, y0, psi0, 0.0, 0.0, 0.0)
        ex, ey = path.end

        centers, radii = [], []
        tries = 0
        while len(radii) < tc.n_static:
            tries = _count_try(tries, "static obstacles", "n_static, static_radius, "
                               "static_lateral_std or path_length")
            s = rng.uniform(0.1, 0.9) * path.length
            off = rng.normal(0.0, tc.static_lateral_std)
            r = rng.uniform(*tc.static_radius)
            px, py = path.position(s)
            a = path.angle(s)
            cx, cy = px - math.sin(a) * off, py + math.cos(a) * off
            if math.hypot(cx - x0, cy - y0) - r > 300.0 and math.hypot(cx - ex, cy - ey) - r > 200:
                centers.append((cx, cy))
                radii.append(r)

        pos, course, speed, length, beam = [], [], [], [], []
        tries = 0
        while len(pos) < tc.n_moving:
            tries = _count_try(tries, "target ships", "n_moving, ts_min_start_distance or "
                               "ts_meeting_std")
            s_m = rng.uniform(0.15, 0.95) * path.length
            off = rng.normal(0.0, tc.ts_meeting_std)
            chi = rng.uniform(-math.pi, math.pi)
            u = rng.uniform(*tc.ts_speed)
            L = rng.uniform(*tc.ts_length)
            B = L * rng.uniform(*tc.ts_beam_ratio)
            px, py = path.position(s_m)
            a = path.angle(s_m)
            mx, my = px - math.sin(a) * off, py + math.cos(a) * off
            t_m = s_m / tc.own_nominal_speed
            qx, qy = mx - u * math.cos(chi) * t_m, my - u * math.sin(chi) * t_m
            if math.hypot(qx - x0, qy - y0) < tc.ts_min_start_distance:
                continue
            pos.append((qx, qy))
            course.append(chi)
            speed.append(u)
            length.append(L)
            beam.append(B)
        ships = TargetShips(pos, course, speed, length, beam)
        world = World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                      hull_beam=cfg.vessel.hull_beam,
                      circles=StaticCircles(np.array(centers).reshape(-1, 2), np.array(radii)),
                      ships=ships)
        if tc.reactive_share > 0:  # drawn after the layout: the same seed, the same sea
            behaviours = draw_behaviours(rng, len(pos), tc.reactive_share, tc.behaviour_mix)
            plan_traffic(world, behaviours)
            self.last_params = {"ts_behaviour": behaviours}
        elif self.ts_behaviours is not None:  # fixed: no draw, the same sea as "none"
            plan_traffic(world, self.ts_behaviours)
            self.last_params = {"ts_behaviour": list(self.ts_behaviours)}
        return world


def _count_try(tries: int, what: str, fields: str) -> int:
    if tries >= MAX_PLACEMENT_TRIES:
        raise ConfigError(f"could not place the {what} in {MAX_PLACEMENT_TRIES} draws: relax "
                          f"TrafficConfig.{fields}")
    return tries + 1
