r"""Procedural land for training (issue [2.7]): random islands beside a path, and a channel.

Two generators, every draw from the RNG passed in (same seed, same land), each returning the
path and a :class:`~colav.world.obstacles.StaticPolygons`:

* :func:`islands` -- ``n`` star-shaped islands (``vertices`` corners at evenly spaced angles,
  each corner's radius ``R U(0.6, 1)``), each placed beside a random smooth path
  (:func:`colav.world.path.random_training_path`) at arc length ``U(0.1, 0.9) L``, on a random
  side, with its centre ``clearance + R + U(0, spread)`` off the path. An island is kept only if
  its distance to the path (sampled every :data:`SAMPLE_STEP` m) is at least ``clearance`` and
  it keeps ``clearance`` from the islands already placed; otherwise it is drawn again
  (rejection sampling, at most :data:`MAX_TRIES` draws per island).
* :func:`channel` -- two banks along a gentle random path from ``0.15 L`` to ``0.85 L`` (open
  water at the start and the goal): each bank is the strip between the offsets ``w(s)`` and
  ``w(s) + depth`` on its side, ``w(s) = half_width (1 + wiggle sin(2 pi s / P + phi))`` with a
  period ``P = U(1, 3) km`` and phase per bank. A draw whose banks are not valid polygons (a
  bend tighter than the bank) or come nearer the path than ``clearance`` is drawn again.

:func:`land_clearance` is the check both apply (and the tests repeat): the smallest distance
[m] from the path, sampled every :data:`SAMPLE_STEP` m, to the land.

Source: colav choice (issue [2.7]: "land: procedural islands and channels"); the polygons are
new, not taken from any map. Coordinates: x north, y east [m], as everywhere in colav.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from colav.config import ConfigError
from colav.world.obstacles import StaticPolygons
from colav.world.path import Path, random_training_path

SAMPLE_STEP = 10.0
"""Spacing of the path samples of :func:`land_clearance` [m]."""
MAX_TRIES = 1000
"""Draws per island (and per channel) before giving up with an error [-]."""


def path_line(path: Path, step: float = SAMPLE_STEP) -> shapely.LineString:
    """The path sampled every ``step`` metres (ends included) as a shapely line."""
    n = max(int(math.ceil(path.length / step)), 1)
    return shapely.LineString(path.positions(np.linspace(0.0, path.length, n + 1)))


def land_clearance(path: Path, land) -> float:
    """Smallest distance [m] from ``path`` (sampled every :data:`SAMPLE_STEP` m) to ``land``
    (a :class:`~colav.world.obstacles.StaticPolygons` or shapely geometries); inf without land;
    0 where the path crosses land."""
    geoms = list(land.geometries if isinstance(land, StaticPolygons) else land)
    if not geoms:
        return math.inf
    return float(shapely.distance(path_line(path), shapely.union_all(geoms)))


def _star(rng: np.random.Generator, cx: float, cy: float, radius: float,
          vertices: int) -> shapely.Polygon:
    ang = np.sort(rng.uniform(0.0, 2 * math.pi) + 2 * math.pi * np.arange(vertices) / vertices
                  + rng.uniform(-0.3, 0.3, vertices) * (2 * math.pi / vertices))
    r = radius * rng.uniform(0.6, 1.0, vertices)
    return shapely.Polygon(np.stack([cx + r * np.cos(ang), cy + r * np.sin(ang)], axis=1))


def islands(rng: np.random.Generator, *, length: float, n: tuple[int, int],
            radius: tuple[float, float], clearance: float, spread: float,
            lateral_std: float = 0.1, vertices: int = 12) -> tuple[Path, StaticPolygons]:
    """A random path and ``U{n[0]..n[1]}`` islands beside it (see the module docstring).
    ``length``, ``radius``, ``clearance``, ``spread`` [m]; ``lateral_std`` [-] as
    :func:`~colav.world.path.random_training_path`."""
    path = random_training_path(rng, length, lateral_std)
    line = path_line(path)
    k = int(rng.integers(n[0], n[1] + 1))
    placed: list[shapely.Polygon] = []
    for _ in range(k):
        for _try in range(MAX_TRIES):
            s = rng.uniform(0.1, 0.9) * path.length
            side = 1.0 if rng.random() < 0.5 else -1.0
            R = rng.uniform(*radius)
            off = side * (clearance + R + rng.uniform(0.0, spread))
            px, py = path.position(s)
            a = path.angle(s)
            poly = _star(rng, px - math.sin(a) * off, py + math.cos(a) * off, R, vertices)
            if shapely.distance(line, poly) >= clearance and all(
                    shapely.distance(poly, q) >= clearance for q in placed):
                placed.append(poly)
                break
        else:
            raise ConfigError(f"could not place island {len(placed) + 1} of {k} in {MAX_TRIES} "
                              f"draws: relax MixConfig.island_radius, island_clearance or "
                              f"island_count")
    return path, StaticPolygons(placed)


def _bank(path: Path, s: np.ndarray, inner: np.ndarray, depth: float,
          side: float) -> shapely.Polygon:
    p = path.positions(s)
    a = np.array([path.angle(v) for v in s])
    nrm = side * np.stack([-np.sin(a), np.cos(a)], axis=1)  # side +1: starboard of the path
    near = p + inner[:, None] * nrm
    far = p + (inner + depth)[:, None] * nrm
    return shapely.Polygon(np.concatenate([near, far[::-1]]))


def channel(rng: np.random.Generator, *, length: float, half_width: tuple[float, float],
            depth: float, wiggle: float, clearance: float,
            lateral_std: float = 0.04) -> tuple[Path, StaticPolygons]:
    """A gentle random path through a channel of two banks (see the module docstring).
    ``length``, ``half_width``, ``depth``, ``clearance`` [m]; ``wiggle`` [-]."""
    for _try in range(MAX_TRIES):
        path = random_training_path(rng, length, lateral_std)
        w = rng.uniform(*half_width)
        s = np.arange(0.15 * path.length, 0.85 * path.length, 50.0)
        banks = []
        for side in (1.0, -1.0):
            period = rng.uniform(1000.0, 3000.0)
            phase = rng.uniform(0.0, 2 * math.pi)
            inner = w * (1.0 + wiggle * np.sin(2 * math.pi * s / period + phase))
            banks.append(_bank(path, s, inner, depth, side))
        if all(b.is_valid for b in banks) and not banks[0].intersects(banks[1]) \
                and land_clearance(path, banks) >= clearance:
            return path, StaticPolygons(banks)
    raise ConfigError(f"could not draw a channel in {MAX_TRIES} draws: relax "
                      f"MixConfig.channel_half_width, channel_wiggle or land_clearance")
