r"""What every classical baseline shares: the kinematic picture, the command, the controller and
the own-ship policy wrapper.

A **planner** (SB-MPC, velocity obstacles, the rule state machine) sees the traffic as an AIS
plot does: positions, velocities and sizes of the other vessels (:class:`Traffic`), its own
kinematic state (:class:`ShipState`) and the course and speed its guidance asks for. It
returns a :class:`Command`: a course and a speed, either absolute or relative to the guidance
(SB-MPC's course offset and speed factor, applied to the live guidance until the next plan).
Planners know nothing of the env, so the same planner steers the own ship
(:class:`PlannerPolicy`, through :class:`CourseSpeedController` and the real CyberShip II
dynamics) and target ships (:mod:`colav.baselines.traffic`, on a kinematic model).

Frame: x north, y east [m]; courses clockwise from north [rad]; bearings + starboard.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from colav.geometry import wrap_angle


@dataclass(frozen=True)
class ShipState:
    """A vessel's kinematic state as seen on AIS (own ship or target)."""

    x: float
    """North [m]."""
    y: float
    """East [m]."""
    course: float
    """Course over ground [rad], clockwise from north."""
    speed: float
    """Speed over ground [m/s]."""
    length: float = 12.55
    """Hull length [m]."""
    beam: float = 2.9
    """Hull beam [m]."""
    heading: float | None = None
    """Heading [rad] (None: the course)."""

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y])

    @property
    def velocity(self) -> np.ndarray:
        return self.speed * np.array([math.cos(self.course), math.sin(self.course)])


@dataclass(frozen=True)
class Traffic:
    """The other vessels from one bridge: arrays over ``k`` vessels (AIS-like picture)."""

    position: np.ndarray
    """``(k, 2)`` [m]."""
    velocity: np.ndarray
    """``(k, 2)`` [m/s]."""
    length: np.ndarray
    """``(k,)`` [m]."""
    beam: np.ndarray
    """``(k,)`` [m]."""
    land: Any = None
    """:class:`~colav.world.obstacles.StaticPolygons` of the scenario, or None."""

    def __len__(self) -> int:
        return len(self.position)

    @classmethod
    def empty(cls) -> Traffic:
        z = np.zeros(0)
        return cls(np.zeros((0, 2)), np.zeros((0, 2)), z, z)

    @property
    def heading(self) -> np.ndarray:
        """Courses over ground ``(k,)`` [rad] (0 for a vessel at rest)."""
        return np.arctan2(self.velocity[:, 1], self.velocity[:, 0])


@dataclass(frozen=True)
class Command:
    """A planner's decision: course and speed, absolute or relative to the guidance."""

    course: float
    """Course [rad]: absolute, or (``relative``) an offset added to the guidance course."""
    speed: float
    """Speed: absolute [m/s], or (``relative``) a factor on the guidance speed [-]."""
    relative: bool = True
    info: dict = field(default_factory=dict, compare=False)
    """What the planner wants recorded (costs, situation labels)."""

    def resolve(self, guidance_course: float, guidance_speed: float) -> tuple[float, float]:
        """``(course [rad], speed [m/s])`` to steer now."""
        if self.relative:
            return wrap_angle(guidance_course + self.course), self.speed * guidance_speed
        return wrap_angle(self.course), self.speed


KEEP = Command(0.0, 1.0, relative=True)
"""Follow the guidance unchanged."""


class Planner(Protocol):
    """A collision-avoidance planner (see the module docstring)."""

    name: str

    def reset(self) -> None:
        """Forget the previous episode (hysteresis, latched situations)."""

    def plan(self, t: float, own: ShipState, traffic: Traffic, guidance_course: float,
             guidance_speed: float) -> Command:
        """The command for the next planning interval at time ``t`` [s]."""


# -- the controller --------------------------------------------------------------------------------
@dataclass(frozen=True)
class ControllerConfig:
    """Gains of :class:`CourseSpeedController`."""

    heading_gain: float = 3.0
    """Yaw command per radian of heading error [1/rad]. Source: colav's path LOS follower
    (``colav.policies.los.PathLOSPolicy``)."""
    yaw_damping: float = 4.0
    """Yaw command per rad/s of yaw rate [s/rad]. Source: as ``heading_gain``."""
    speed_gain: float = 0.5
    """Surge command per m/s of speed error, on top of the steady-state command [s/m].
    Source: colav choice (the step response in tests/test_baselines_base.py)."""


class CourseSpeedController:
    """Course and speed references -> colav's normalised actions ``[thrust, yaw]`` for the
    CyberShip II model: steady-state thrust (:meth:`VesselModel.thrust_for_speed`) plus a
    proportional speed term, and a PD law on the heading error (course held through heading;
    the sideslip of the model is small at these speeds)."""

    def __init__(self, vessel=None, config: ControllerConfig | None = None):
        from colav.dynamics.cybership2 import VesselConfig, VesselModel

        self.model = VesselModel(vessel or VesselConfig())
        self.config = config or ControllerConfig()
        self.top_speed = self.model.top_speed

    def action(self, psi: float, u: float, r: float, course_ref: float,
               speed_ref: float) -> np.ndarray:
        c = self.config
        err = wrap_angle(course_ref - psi)
        yaw = min(max(c.heading_gain * err - c.yaw_damping * r, -1.0), 1.0)
        if speed_ref >= self.top_speed - 1e-9:
            thrust = 1.0
        else:
            a = self.model.thrust_for_speed(max(speed_ref, 0.0))
            thrust = min(max(a + c.speed_gain * (speed_ref - u), 0.0), 1.0)
        return np.array([thrust, yaw], np.float32)


# -- the own-ship policy -----------------------------------------------------------------------
CIRCLE_SIDES = 16
"""Sides of the regular polygon that stands for a static circle in a planner's land picture;
its vertices lie at ``r / cos(pi / CIRCLE_SIDES)`` so that it contains the circle (a planner
that keeps clear of it keeps clear of the circle; 2 % larger for 16 sides). Source: colav
choice."""

_LAND_CACHE: dict = {}


def planner_land(world):
    """The static obstacles of ``world`` as one :class:`~colav.world.obstacles.StaticPolygons`
    for a planner's picture (SB-MPC's grounding cost): its land polygons and its static circles
    (the training sea's obstacles, a case's circles) as circumscribed regular polygons; None
    when it has neither. Built once per world's obstacle objects (cached)."""
    circles, polygons = world.circles, world.polygons
    n_c = 0 if circles is None else len(circles)
    if not n_c:
        return polygons if polygons is not None and len(polygons) else None
    key = id(world)
    hit = _LAND_CACHE.get(key)
    if hit is not None and hit[0] is circles and hit[1] is polygons:
        return hit[2]
    from colav.world.obstacles import StaticPolygons

    ang = 2.0 * math.pi * np.arange(CIRCLE_SIDES) / CIRCLE_SIDES
    ring = np.stack([np.cos(ang), np.sin(ang)], -1) / math.cos(math.pi / CIRCLE_SIDES)
    shapes = [c + r * ring for c, r in zip(circles.centers, circles.radii)]
    base = list(polygons.geometries) if polygons is not None and len(polygons) else []
    land = StaticPolygons(base + shapes)
    if len(_LAND_CACHE) > 256:
        _LAND_CACHE.clear()
    _LAND_CACHE[key] = (circles, polygons, land)
    return land


def own_picture(world) -> tuple[ShipState, Traffic]:
    """The own ship's state and the traffic picture from its bridge (a World)."""
    o = world.own
    c, s = math.cos(o.psi), math.sin(o.psi)
    vx, vy = o.u * c - o.v * s, o.u * s + o.v * c
    own = ShipState(o.x, o.y, math.atan2(vy, vx) if (vx or vy) else o.psi, math.hypot(vx, vy),
                    world.hull_length, world.hull_beam, heading=o.psi)
    sh = world.ships
    land = planner_land(world)
    if not len(sh):
        return own, Traffic(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0), land)
    return own, Traffic(np.array(sh.position, float), np.array(sh.velocity, float),
                        np.array(sh.lengths, float), np.array(sh.beams, float), land)


class PlannerPolicy:
    """An own-ship policy from a :class:`Planner`: LOS guidance on the env's path, a new plan
    every ``replan_interval`` seconds (the command is held in between; a relative command is
    applied to the live guidance), and :class:`CourseSpeedController` on the real dynamics.

    The guidance speed is the speed the episode started with (at least 1 m/s; from rest, the
    full-thrust speed). It reads the env's world (own ship, traffic) as AIS and radar would, so
    it is not batched: one instance per episode (``colav.evaluation.record_episodes`` makes
    one per member).
    """

    batched = False

    def __init__(self, planner: Planner, replan_interval: float = 5.0, lookahead: float = 150.0,
                 name: str | None = None, controller: ControllerConfig | None = None):
        self.planner = planner
        self.replan_interval = float(replan_interval)
        self.lookahead = float(lookahead)
        self.name = name or getattr(planner, "name", type(planner).__name__)
        self._controller_config = controller
        self.env = None
        self.last_command: Command = KEEP

    def reset(self, env: Any) -> None:
        self.env = env
        base = env.unwrapped
        self.controller = CourseSpeedController(base.config.vessel, self._controller_config)
        self.planner.reset()
        u0 = float(base.world.own.u)
        self.guidance_speed = u0 if u0 >= 1.0 else self.controller.top_speed
        self._next = -math.inf
        self._s = None
        self.last_command = KEEP
        self.commands: list = []

    def guidance_course(self, world) -> float:
        """LOS course to the point ``lookahead`` metres further along the path."""
        s = world.path.closest(world.own.x, world.own.y, getattr(self, "_s", None))
        self._s = s
        xl, yl = world.path.position(s + self.lookahead)
        return math.atan2(yl - world.own.y, xl - world.own.x)

    def act(self, obs) -> np.ndarray:
        if self.env is None:
            raise RuntimeError(f"{self.name} reads the env's world: call reset(env) first")
        w = self.env.unwrapped.world
        chi_g = self.guidance_course(w)
        if w.time >= self._next - 1e-9:
            own, traffic = own_picture(w)
            self.last_command = self.planner.plan(w.time, own, traffic, chi_g,
                                                  self.guidance_speed)
            self.commands.append((w.time, self.last_command))
            self._next = w.time + self.replan_interval
        course, speed = self.last_command.resolve(chi_g, self.guidance_speed)
        o = w.own
        return self.controller.action(o.psi, o.u, o.r, course, speed)

    __call__ = act
