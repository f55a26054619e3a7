"""Multi-ship scenes: every vessel with its own path and goal (or its recorded track).

A :class:`Scene` lists the vessels of one episode. A vessel that a seat steers (a learner or a
fixed policy) has a reference path and a start state and sails as a CyberShip II (the
single-agent own ship); a vessel with a timed track can instead replay it (role ``"ais"``).

* :func:`sea_scene`: the multi-ship training sea (:class:`SeaConfig`): N ships on straight
  crossing paths through a common area around the origin, each from its own start, at a random
  course and lateral offset, to its own goal beyond the area.
* :func:`world_scene`: a single-agent scenario's built :class:`~colav.world.world.World` (an
  encounter or Imazu case, a coastal area) turned into vessels: the own ship keeps its path;
  a constant-velocity target ship gets a straight path along its course through its meeting
  point with the own ship (its closest point of approach to the own ship's straight-line
  motion) and a goal :attr:`SeaConfig.after_meeting` beyond it; a target ship with a timed
  track gets a path through its track's remaining waypoints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from colav.config import ConfigError, check_interval, check_range
from colav.dynamics.cybership2 import VesselState
from colav.geometry import wrap_angle
from colav.world.obstacles import StaticCircles, StaticPolygons
from colav.world.path import Path

MAX_SHIPS = 256
"""Most vessels of a multi-ship scene [-] (a guard against typos)."""
AFTER_MEETING = 2000.0
"""Path length beyond a target ship's meeting point [m]. Source: the own ship's default
``after_meeting`` of the suites (colav.suites.cases.OwnSpec)."""
MIN_TRACK_LEG = 1.0
"""Track waypoints closer than this to the previous one are dropped from the path [m]."""


@dataclass(frozen=True)
class SeaConfig:
    """Layout of the multi-ship training sea (``scenario="sea"``). Source: colav choice (issue
    [2.6]; the single-agent training sea, colav.scenarios.random_sea, aims its target ships at
    the own ship's path the same way)."""

    n_ships: int = 4
    """Number of ships N [-]."""
    start_distance: tuple[float, float] = (3000.0, 4000.0)
    """Uniform range of each ship's start distance from the crossing point [m] (two sensor
    ranges or more: every ship starts with nobody in view)."""
    offset_std: float = 300.0
    """Std of each path's lateral offset from the crossing point [m]. Source: as the training
    sea's ``ts_meeting_std``."""
    after_meeting: float | None = None
    """Path length beyond the crossing area [m]; None: the ship's start distance (the goal as
    far beyond as the start was before)."""
    min_start_distance: float = 500.0
    """Smallest distance between two ships' starts [m] (rejection sampling)."""
    start_speed: float = 0.0
    """Surge speed at the start [m/s] (0: at rest, as on the single-agent training sea)."""
    start_heading_spread: float = 0.5
    """Start heading = path angle + U(-a, a) [rad]."""

    def __post_init__(self):
        own = "SeaConfig"
        check_range(own, "n_ships", self.n_ships, 1, MAX_SHIPS, integer=True)
        check_interval(own, "start_distance", self.start_distance, 0.0, 1e6, low_open=True,
                       unit="m")
        check_range(own, "offset_std", self.offset_std, 0.0, 1e5, unit="m")
        check_range(own, "after_meeting", self.after_meeting, 0.0, 1e6, low_open=True,
                    unit="m", optional=True)
        check_range(own, "min_start_distance", self.min_start_distance, 0.0, 1e5, unit="m")
        check_range(own, "start_speed", self.start_speed, 0.0, 20.0, unit="m/s")
        check_range(own, "start_heading_spread", self.start_heading_spread, 0.0, math.pi,
                    unit="rad")


@dataclass
class Vessel:
    """One vessel of a scene."""

    name: str
    state: VesselState
    """Start state (x, y [m], psi [rad], u, v [m/s], r [rad/s])."""
    length: float
    beam: float
    path: Path | None = None
    """Reference path of a steered vessel (None: only a track to replay)."""
    track: tuple | None = None
    """Timed track ``(times (m,), xy (m, 2))`` the vessel replays in the ``"ais"`` role."""
    track_hull: tuple | None = None
    """Hull (length, beam) [m] of the recorded ship, used when the track is replayed."""


@dataclass
class Scene:
    vessels: list[Vessel]
    circles: StaticCircles = field(default_factory=StaticCircles.empty)
    polygons: StaticPolygons = field(default_factory=StaticPolygons)
    time: float = 0.0
    map_name: str | None = None


MAX_PLACEMENT_TRIES = 100_000


def sea_scene(rng: np.random.Generator, sc: SeaConfig, hull_length: float,
              hull_beam: float) -> Scene:
    """N ships on straight crossing paths (see :class:`SeaConfig`); all draws from ``rng``."""
    vessels: list[Vessel] = []
    starts: list[tuple[float, float]] = []
    tries = 0
    while len(vessels) < sc.n_ships:
        tries += 1
        if tries > MAX_PLACEMENT_TRIES:
            raise ConfigError(f"could not place {sc.n_ships} ships in {MAX_PLACEMENT_TRIES} "
                              "draws: relax SeaConfig.min_start_distance or widen "
                              "start_distance")
        chi = rng.uniform(-math.pi, math.pi)
        r = rng.uniform(*sc.start_distance)
        off = rng.normal(0.0, sc.offset_std)
        dx, dy = math.cos(chi), math.sin(chi)
        cx, cy = -dy * off, dx * off  # the path's point nearest the crossing point
        x0, y0 = cx - dx * r, cy - dy * r
        if any(math.hypot(x0 - a, y0 - b) < sc.min_start_distance for a, b in starts):
            continue
        beyond = r if sc.after_meeting is None else sc.after_meeting
        path = Path(np.array([[x0, y0], [cx + dx * beyond, cy + dy * beyond]]))
        psi0 = wrap_angle(chi + rng.uniform(-sc.start_heading_spread, sc.start_heading_spread))
        starts.append((x0, y0))
        vessels.append(Vessel(f"ship_{len(vessels)}",
                              VesselState(x0, y0, psi0, sc.start_speed, 0.0, 0.0),
                              hull_length, hull_beam, path))
    return Scene(vessels)


def world_scene(world, hull_length: float, hull_beam: float,
                after_meeting: float = AFTER_MEETING, map_name: str | None = None) -> Scene:
    """The vessels of a single-agent scenario's ``world`` (see the module docstring): the own
    ship first, then the target ships in their order. Steered vessels get the CyberShip hull
    (``hull_length``, ``hull_beam``) and start at the target ship's speed and heading."""
    t0 = float(world.time)
    o = world.own
    vessels = [Vessel("ship_0", VesselState(*map(float, o)), world.hull_length, world.hull_beam,
                      world.path)]
    ships = world.ships
    ships.set_time(t0)
    own_v = np.array([o.u * math.cos(o.psi) - o.v * math.sin(o.psi),
                      o.u * math.sin(o.psi) + o.v * math.cos(o.psi)])
    own_p = np.array([o.x, o.y])
    for k in range(len(ships)):
        p = np.array(ships.position[k], float)
        v = np.array(ships.velocity[k], float)
        track = ships.tracks[k]
        heading = float(ships.heading[k])
        speed = float(np.hypot(*v))
        if track is not None:
            times, xy = np.asarray(track[0], float), np.asarray(track[1], float)
            wp = [p]
            for q in xy[times > t0]:
                if math.hypot(*(q - wp[-1])) >= MIN_TRACK_LEG:
                    wp.append(q)
            if len(wp) < 2:  # the track is over: a short straight leg along its heading
                wp.append(p + after_meeting * np.array([math.cos(heading), math.sin(heading)]))
            path = Path(np.array(wp))
            heading = path.angle(0.0)
            if speed == 0.0 and len(times) > 1:  # not moving yet: its first leg's speed
                speed = float(np.hypot(*(xy[1] - xy[0])) / (times[1] - times[0]))
        else:
            d = np.array([math.cos(heading), math.sin(heading)])
            rel, vrel = p - own_p, v - own_v
            vv = float(vrel @ vrel)
            tcpa = max(-float(rel @ vrel) / vv, 0.0) if vv > 1e-12 else 0.0
            meet = speed * tcpa
            path = Path(np.array([p, p + d * (meet + after_meeting)]))
        state = VesselState(float(p[0]), float(p[1]), wrap_angle(heading), speed, 0.0, 0.0)
        vessels.append(Vessel(f"ship_{k + 1}", state, hull_length, hull_beam, path, track,
                              (float(ships.lengths[k]), float(ships.beams[k]))))
    return Scene(vessels, world.circles, world.polygons, t0, map_name)
