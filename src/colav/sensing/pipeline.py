"""The one sensing pipeline: rays, sector pooling and the sector features of the observation.

:func:`sense` is what :class:`colav.envs.colav_env.ColavEnv` calls after every reset and step,
and what the replay (:func:`colav.plotting.video.record_sensing`, hence every video frame)
calls on a state rebuilt from an :class:`~colav.evaluation.records.EpisodeRecord`; there is no
second copy. Given the same own pose, target-ship state, circles and land it returns the same
scan, sector distances and sector velocities, bit for bit.

:func:`sector_features` turns them into the ``3 D`` sector entries of the observation
(closeness, v_x, v_y per sector, scaled and clipped as in the observation box).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from colav.sensing.rangefinder import RayScan, SensorConfig, cast_rays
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


def make_pooler(sensor: SensorConfig) -> SectorPooler:
    """The sector layout of ``sensor``."""
    return SectorPooler(sensor.n_rays, sensor.n_sectors, sensor.gamma_c,
                        sensor.feasibility_width, sensor.range)


def sense(sensor: SensorConfig, pooler: SectorPooler, x: float, y: float, psi: float,
          ships=None, circles=None, polygons=None) -> Sensing:
    """Scan from (x, y) with heading ``psi`` and pool the scan into sectors.

    Args:
        ships: :class:`~colav.world.obstacles.TargetShips` (or None).
        circles: :class:`~colav.world.obstacles.StaticCircles` (or None).
        polygons: :class:`~colav.world.obstacles.StaticPolygons` (land; or None).
    """
    if ships is not None and len(ships):
        a, b, vel, owner = ships.segments(x, y, within=sensor.range)
    else:
        a = b = vel = owner = None
    if polygons is not None and len(polygons):
        idx = polygons.edges_facing(x, y, polygons.edges_near(x, y, sensor.range))
        pa, pb = polygons.a[idx], polygons.b[idx]
        if a is None:
            a, b = pa, pb
            vel, owner = np.zeros((len(idx), 2)), np.full(len(idx), -1)
        else:
            a, b = np.concatenate([a, pa]), np.concatenate([b, pb])
            vel = np.concatenate([vel, np.zeros((len(idx), 2))])
            owner = np.concatenate([owner, np.full(len(idx), -1)])
    has_c = circles is not None and len(circles)
    scan = cast_rays(x, y, psi, sensor.n_rays, sensor.range,
                     circles.centers if has_c else None, circles.radii if has_c else None,
                     a, b, vel, owner)
    sector_distance = pooler.pool(
        scan.distance, scan.moving if sensor.moving_pooling == "nearest" else None)
    sector_velocity = pooler.velocities(psi, scan.distance, scan.velocity, scan.moving)
    return Sensing(scan, sector_distance, sector_velocity)


SECTOR_LOW = (0.0, -1.0, -1.0)
SECTOR_HIGH = (1.0, 1.0, 1.0)
"""Bounds of each sector's (closeness, v_x, v_y) entries: the observation space's."""


def sector_features(sensing: Sensing, sensor: SensorConfig, clip: bool = True) -> np.ndarray:
    """The observation's sector entries ``(3 D,)``: per sector closeness
    ``clip(1 - d_k / S_r, 0, 1)``, ``clip(v_x / velocity_scale, -1, 1)`` and
    ``clip(v_y / velocity_scale, -1, 1)``, interleaved (float64). ``clip=False`` leaves the
    clipping to a caller that clips the whole observation to the same bounds (the env's hot
    path: one clip instead of four)."""
    n = len(sensing.sector_distance)
    out = np.empty(3 * n)
    out[0::3] = 1.0 - sensing.sector_distance / sensor.range
    out[1::3] = sensing.sector_velocity[:, 0] / sensor.velocity_scale
    out[2::3] = sensing.sector_velocity[:, 1] / sensor.velocity_scale
    if clip:
        np.clip(out, np.tile(SECTOR_LOW, n), np.tile(SECTOR_HIGH, n), out=out)
    return out
