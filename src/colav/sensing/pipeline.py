"""The one sensing pipeline: rays, sector pooling and the sector features of the observation.

:func:`sense_batch` is the one sensing computation: the batched simulation core
(:meth:`colav.sim.batch.BatchSim.sense`, hence :class:`colav.envs.colav_env.ColavEnv` and the
vector env after every reset and step) gathers what each member sees (target-ship hull edges
within range, facing land edges, static circles) and calls it; the replay
(:func:`colav.plotting.video.record_sensing`, hence every video frame) senses a state rebuilt
from an :class:`~colav.evaluation.records.EpisodeRecord` through the same
:meth:`~colav.sim.batch.BatchSim.sense` of a sensing-only core, and so does :func:`sense`, the
one-pose form. There is no second gather: given the same own pose, target-ship state, circles
and land they return the same scan, sector distances and sector velocities, bit for bit.

:func:`sector_features` turns them into the ``3 D`` sector entries of the observation
(closeness, v_x, v_y per sector, scaled and clipped as in the observation box).

:func:`sense_batch` and :func:`sector_features_batch` do the same for ``N`` own ships
("members") at once, from obstacles the caller has gathered into flat arrays with a member
index; member ``i`` of the result equals the one-member call on member ``i``'s obstacles bit for
bit. :func:`sector_features` is the one-member form of :func:`sector_features_batch`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from colav.sensing.rangefinder import BatchScan, RayScan, SensorConfig, cast_rays_batch
from colav.sensing.sectors import SectorPooler


@dataclass
class Sensing:
    """One sensor reading."""

    scan: RayScan
    """Per-ray returns."""
    sector_distance: np.ndarray
    """Pooled distance per sector ``(D,)`` [m]."""
    sector_velocity: np.ndarray
    """Sector velocities ``(D, 2)``: v_x clockwise, v_y towards the own ship [m/s]."""


@dataclass
class BatchSensing:
    """The sensor readings of ``N`` own ships; row ``i`` is member ``i``'s :class:`Sensing`."""

    scan: BatchScan
    """Per-ray returns ``(N, R)``."""
    sector_distance: np.ndarray
    """Pooled distance per member and sector ``(N, D)`` [m]."""
    sector_velocity: np.ndarray
    """Sector velocities ``(N, D, 2)``: v_x clockwise, v_y towards the own ship [m/s]."""

    def __len__(self) -> int:
        return len(self.sector_distance)

    def member(self, i: int) -> Sensing:
        """Member ``i``'s reading (views of row ``i``)."""
        return Sensing(self.scan.member(i), self.sector_distance[i], self.sector_velocity[i])


def make_pooler(sensor: SensorConfig) -> SectorPooler:
    """The sector layout of ``sensor``."""
    return SectorPooler(sensor.n_rays, sensor.n_sectors, sensor.gamma_c,
                        sensor.feasibility_width, sensor.range)


def sense(sensor: SensorConfig, pooler: SectorPooler, x: float, y: float, psi: float,
          ships=None, circles=None, polygons=None) -> Sensing:
    """Scan from (x, y) with heading ``psi`` and pool the scan into sectors.

    A one-member sensing-only :class:`~colav.sim.batch.BatchSim` with the ships frozen at
    their current state: the env's own gather and :func:`sense_batch` call
    (:meth:`colav.sim.batch.BatchSim.sense`). To sense many poses of one scene, build the core
    once as :func:`colav.plotting.video.record_sensing` does.

    Args:
        ships: :class:`~colav.world.obstacles.TargetShips` (or None).
        circles: :class:`~colav.world.obstacles.StaticCircles` (or None).
        polygons: :class:`~colav.world.obstacles.StaticPolygons` (land; or None).
    """
    from colav.sim.batch import BatchSim  # colav.sim.batch imports this module

    sim = BatchSim.for_sensing(sensor, pooler)
    sim.set_pose(0, x, y, psi)
    sim.set_circles(0, circles)
    sim.set_land(0, polygons)
    sim.set_ships(0, ships)
    return sim.reading(0)


def sense_batch(sensor: SensorConfig, pooler: SectorPooler, x, y, psi, circles=None,
                segments=None) -> BatchSensing:
    """Scan from ``N`` own poses ``x, y, psi (N,)`` at once and pool every scan into sectors.

    Args:
        circles: ``(centers (C, 2), radii (C,), member (C,))``: static circles of all members.
        segments: ``(a (S, 2), b (S, 2), velocity (S, 2), target (S,), member (S,))``: the
            edges each member sees (target-ship hulls and the land edges facing it) with their
            owner's world velocity (0 for land) and member-local target-ship index (-1 for
            land). ``member`` values lie in ``[0, N)``; with ``N = 1`` it may be None.
    """
    psi = np.asarray(psi, dtype=float).reshape(-1)
    cc = cr = cm = a = b = vel = tgt = sm = None
    if circles is not None:
        cc, cr, cm = circles
    if segments is not None:
        a, b, vel, tgt, sm = segments
    scan = cast_rays_batch(x, y, psi, sensor.n_rays, sensor.range, cc, cr, cm,
                           a, b, vel, tgt, sm)
    sector_distance = pooler.pool_batch(
        scan.distance, scan.moving if sensor.moving_pooling == "nearest" else None)
    sector_velocity = pooler.velocities_batch(psi, scan.distance, scan.velocity, scan.moving)
    return BatchSensing(scan, sector_distance, sector_velocity)


SECTOR_LOW = (0.0, -1.0, -1.0)
SECTOR_HIGH = (1.0, 1.0, 1.0)
"""Bounds of each sector's (closeness, v_x, v_y) entries: the observation space's."""

_BOUNDS: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _bounds(n_sectors: int) -> tuple[np.ndarray, np.ndarray]:
    """SECTOR_LOW and SECTOR_HIGH tiled over ``n_sectors`` (cached)."""
    lh = _BOUNDS.get(n_sectors)
    if lh is None:
        lh = _BOUNDS[n_sectors] = (np.tile(SECTOR_LOW, n_sectors), np.tile(SECTOR_HIGH, n_sectors))
    return lh


def sector_features(sensing: Sensing, sensor: SensorConfig, clip: bool = True) -> np.ndarray:
    """The observation's sector entries ``(3 D,)``: per sector closeness
    ``clip(1 - d_k / S_r, 0, 1)``, ``clip(v_x / velocity_scale, -1, 1)`` and
    ``clip(v_y / velocity_scale, -1, 1)``, interleaved (float64). ``clip=False`` leaves the
    clipping to a caller that clips the whole observation to the same bounds (the env's hot
    path: one clip instead of four). The one-member form of :func:`sector_features_batch`."""
    return _features(sensing.sector_distance[None], sensing.sector_velocity[None], sensor,
                     clip)[0]


def sector_features_batch(bsensing: BatchSensing, sensor: SensorConfig,
                          clip: bool = True) -> np.ndarray:
    """:func:`sector_features` of every member ``(N, 3 D)``."""
    return _features(bsensing.sector_distance, bsensing.sector_velocity, sensor, clip)


def _features(sector_distance, sector_velocity, sensor: SensorConfig, clip: bool) -> np.ndarray:
    n, d = sector_distance.shape
    out = np.empty((n, 3 * d))
    out[:, 0::3] = 1.0 - sector_distance / sensor.range
    out[:, 1::3] = sector_velocity[..., 0] / sensor.velocity_scale
    out[:, 2::3] = sector_velocity[..., 1] / sensor.velocity_scale
    if clip:
        low, high = _bounds(d)
        np.clip(out, low, high, out=out)
    return out
