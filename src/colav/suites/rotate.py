"""Any registered scenario with its whole scene rotated about the own-ship start.

``colav benchmark --heading`` runs every suite at several own-ship headings; geometric cases
rotate inside :class:`~colav.suites.scenario.CaseScenario`, the thesis encounters through their
own ``path_angle``, and every other scenario case (the real coastlines) through
:class:`RotatedScenario`: the scenario builds its world as usual (same RNG draws), then
:func:`rotate_world` turns the path, the own ship, the circles, the land and the target ships
(constant-velocity and timed-track :class:`~colav.world.obstacles.TargetShips`, and the
planner-steered :class:`~colav.baselines.traffic.PlannedTargetShips` with their behaviours and
kinematics: their guidance lines are built again from the rotated starts and tracks) rigidly by
``heading`` about the own start. The path tables are rotated exactly (not re-fitted), so the
rotated episode is the same episode up to rounding. A rotated coast is no longer the map's
frame, so ``map_name`` is None (figures then draw no land) and ``rotated_map`` names it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.affinity

from colav.config import ConfigError, check_range
from colav.dynamics.cybership2 import VesselState
from colav.geometry import wrap_angle
from colav.world.obstacles import StaticCircles, StaticPolygons, TargetShips
from colav.world.path import Path


def _rotator(h: float, x0: float, y0: float):
    c, s = math.cos(h), math.sin(h)

    def rot(xy):
        xy = np.asarray(xy, float)
        dx, dy = xy[..., 0] - x0, xy[..., 1] - y0
        return np.stack([x0 + c * dx - s * dy, y0 + s * dx + c * dy], axis=-1)
    return rot


def rotate_path(path: Path, h: float, x0: float, y0: float) -> Path:
    """``path`` rotated by ``h`` [rad] (clockwise, x north / y east) about (x0, y0): its
    tables rotated point by point, the tangent angles shifted by ``h``."""
    rot = _rotator(h, x0, y0)
    p = Path.__new__(Path)
    p.waypoints = rot(path.waypoints)
    xy = rot(np.stack([path.x_table, path.y_table], axis=-1))
    p.x_table, p.y_table = np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1])
    p.angle_table = path.angle_table + h
    p.s_table, p.length, p.ds, p._last = path.s_table, path.length, path.ds, path._last
    return p


def rotate_world(world, heading_deg: float, _land_cache: dict | None = None):
    """``world`` (at its start) rotated by ``heading_deg`` about the own-ship start (in place;
    returns it). Target ships must be plain :class:`TargetShips` (constant velocity or timed
    tracks) or :class:`~colav.baselines.traffic.PlannedTargetShips` (rebuilt with the same
    behaviour specs and :class:`~colav.baselines.traffic.TargetShipConfig` on the rotated
    starts, attached to ``world`` and reset to its time: a planner object given as a behaviour
    is reused and reset); others (the encounters' ``ReactiveTargetShips``, which rotate with
    their own ``path_angle``) raise :class:`~colav.config.ConfigError`."""
    h = math.radians(heading_deg)
    if h == 0.0:
        return world
    o = world.own
    x0, y0 = o.x, o.y
    rot = _rotator(h, x0, y0)
    world.path = rotate_path(world.path, h, x0, y0)
    world.own = VesselState(x0, y0, wrap_angle(o.psi + h), o.u, o.v, o.r)
    c = world.circles
    if len(c):
        world.circles = StaticCircles(rot(c.centers), c.radii.copy())
    if len(world.polygons):
        key = (id(world.polygons), heading_deg, x0, y0)
        cache = _land_cache if _land_cache is not None else {}
        if key not in cache:
            geoms = [shapely.affinity.rotate(g, h, origin=(x0, y0), use_radians=True)
                     for g in world.polygons.geometries]
            cache[key] = (world.polygons, StaticPolygons(geoms))
        world.polygons = cache[key][1]
    s = world.ships
    if len(s):
        from colav.baselines.traffic import PlannedTargetShips

        planned = type(s) is PlannedTargetShips
        if type(s) is not TargetShips and not planned:
            raise ConfigError(f"cannot rotate target ships of type {type(s).__name__} (only "
                              "constant-velocity and timed-track TargetShips and "
                              "colav.baselines.traffic.PlannedTargetShips)")
        tracks = [None if tr is None else (tr[0].copy(), rot(tr[1])) for tr in s.tracks]
        args = (rot(s.p0), s.course0 + h, s.speed0.copy(), s.lengths.copy(),
                s.beams.copy())
        if planned:  # the same behaviours and kinematics; guidance built from the rotated starts
            ships = PlannedTargetShips(*args, tracks=tracks, behaviours=s.behaviour_specs,
                                       config=s.config)
            world.ships = ships
            ships.attach(world)  # reset to the world's time, planners reset, first plan
        else:
            ships = TargetShips(*args, tracks=tracks)
            ships.set_time(world.time)
            world.ships = ships
    return world


@dataclass(frozen=True)
class RotatedConfig:
    """Options of :class:`RotatedScenario`."""

    scenario: str = "froan"
    """The registered scenario name to rotate [-]. Source: colav.registration."""
    heading: float = 0.0
    """Rotation of the whole scene about the own-ship start [deg], + clockwise. Source: colav
    choice (issue [2.4])."""
    options: dict = field(default_factory=dict)
    """The scenario's own options [-]. Source: the scenario's config."""

    def __post_init__(self):
        check_range("RotatedConfig", "heading", self.heading, -360.0, 360.0, unit="deg")


class RotatedScenario:
    """A registered scenario with its built worlds rotated (see the module docstring)."""

    config_class = RotatedConfig
    uses_traffic = False

    def __init__(self, env_config=None, **options):
        from colav.config import override
        from colav.envs.scenarios import scenario_class

        self.config = override(RotatedConfig(), options)
        cls, fixed = scenario_class(self.config.scenario)
        self.inner = cls(env_config, **{**fixed, **dict(self.config.options)})
        self.heading = float(self.config.heading)
        self.name = f"{getattr(self.inner, 'name', self.config.scenario)}_rot{self.heading:g}"
        inner_map = getattr(self.inner, "map_name", None)
        self.map_name = inner_map if self.heading == 0.0 else None
        self.rotated_map = inner_map
        self.synthetic_traffic = getattr(self.inner, "synthetic_traffic", False)
        self.max_episode_steps = getattr(type(self.inner), "max_episode_steps", None)
        self._land: dict = {}

    @property
    def last_params(self) -> dict:
        params = dict(getattr(self.inner, "last_params", {}) or {})
        params["heading"] = self.heading
        return params

    def build(self, rng, cfg):
        return rotate_world(self.inner.build(rng, cfg), self.heading, self._land)
