"""The world: own ship, reference path, static obstacles and traffic; collision queries.

Collision is a geometric test of the own-ship hull polygon against obstacle geometry (circles,
target-ship hulls, land polygons). It never uses the sensors.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from colav.dynamics.cybership2 import VesselState
from colav.geometry import body_to_world, ship_outline
from colav.world.obstacles import StaticCircles, StaticPolygons, TargetShips
from colav.world.path import Path


@dataclass
class World:
    """Mutable simulation world. Scenario builders create it; the env advances it."""

    path: Path
    own: VesselState
    hull_length: float
    hull_beam: float
    circles: StaticCircles = field(default_factory=StaticCircles.empty)
    ships: TargetShips = field(default_factory=TargetShips.empty)
    polygons: StaticPolygons = field(default_factory=StaticPolygons)
    time: float = 0.0

    def __post_init__(self):
        self._outline = ship_outline(self.hull_length, self.hull_beam)
        self._hull_radius = float(np.max(np.hypot(self._outline[:, 0], self._outline[:, 1])))
        self.ships.set_time(self.time)

    # -- geometry ---------------------------------------------------------------------------
    def own_hull(self, state: VesselState | None = None) -> np.ndarray:
        """Own-ship hull vertices ``(5, 2)`` in the world frame."""
        s = state or self.own
        return body_to_world(s.psi, self._outline) + np.array([s.x, s.y])

    def ship_segments(self, within: float | None = None):
        """Target-ship hull edges ``(a, b, owner velocity, owner index)``.

        With ``within`` only ships whose bounding circle comes within that distance of the own
        ship are returned (range culling).
        """
        return self.ships.segments(self.own.x, self.own.y, within)

    # -- collision ----------------------------------------------------------------------------
    def collision(self) -> bool:
        """True if the own-ship hull overlaps any obstacle (exact polygon/circle geometry): the
        env's own test (:meth:`colav.sim.batch.BatchSim.collide`) on this world as it is now."""
        from colav.sim.batch import BatchSim

        return BatchSim.of_world(self).collision_now(0)

    def min_obstacle_distance(self) -> float:
        """Distance [m] from the own-ship centre to the nearest obstacle boundary (inf if none):
        the env's own measure (:meth:`colav.sim.batch.BatchSim.min_obstacle_distance`) on this
        world as it is now."""
        from colav.sim.batch import BatchSim

        return float(BatchSim.of_world(self).min_obstacle_distance([0])[0])
