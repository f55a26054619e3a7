"""CPA / TCPA and hull-clearance primitives (pure numpy/shapely; no gym, no rewards import).

Conventions: world x north, y east [m]; ``p = p_TS - p_OS`` and ``v = v_TS - v_OS`` (over ground).

* ``TCPA = -(p . v) / |v|^2`` if ``|v| > eps`` else ``inf`` (the range never changes);
* ``DCPA = |p + v TCPA|``; with ``future=True`` the TCPA is clipped at 0 (a CPA in the past is
  the current range).

The CPA itself is :func:`colav.geometry.cpa`, the one CPA of colav (the risk reward uses it
too); this module adds the judge's conventions: unsigned DCPA, ``inf`` TCPA without relative
motion, and the ``future`` clip. The judge stays a test oracle through its tests against
brute-force sampling (tests/test_colregs_cpa.py), not through a second implementation.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from colav.geometry import NO_RELATIVE_MOTION, ship_outline
from colav.geometry import cpa as geometry_cpa

_EPS_V2 = 1e-12


def cpa(p, v, future: bool = True):
    """``(tcpa, dcpa)`` of relative position(s) ``p`` and velocity(ies) ``v`` ``(..., 2)``."""
    p = np.asarray(p, float)
    t_raw, d_signed, vr = geometry_cpa(p, v)
    w = np.asarray(v, float)
    moving = w[..., 0] ** 2 + w[..., 1] ** 2 > NO_RELATIVE_MOTION
    tcpa = np.where(moving, t_raw, np.inf)
    dcpa = np.abs(d_signed)
    if future:  # a CPA in the past is the current range
        past = t_raw < 0.0
        tcpa = np.where(past, 0.0, tcpa)
        dcpa = np.where(past & moving, np.hypot(p[..., 0], p[..., 1]), dcpa)
    if tcpa.ndim == 0:
        return float(tcpa), float(dcpa)
    return tcpa, dcpa


def segment_min_distance(p0, p1):
    """Minimum of ``|p0 + s (p1 - p0)|`` over ``s in [0, 1]``: ``(s*, d_min)`` (``(..., 2)``).

    Between two samples both ships move on straight lines at constant velocity, so the relative
    position is linear in time and this is the exact CPA inside the sample interval.
    """
    p0 = np.asarray(p0, float)
    d = np.asarray(p1, float) - p0
    dd = np.sum(d * d, axis=-1)
    s = np.where(dd > _EPS_V2, -np.sum(p0 * d, axis=-1) / np.where(dd > _EPS_V2, dd, 1.0), 0.0)
    s = np.clip(s, 0.0, 1.0)
    return s, np.linalg.norm(p0 + d * s[..., None], axis=-1)


def hull_polygons(xy, psi, length, beam):
    """Hull polygons (shapely array) of ships at ``xy (k, 2)`` with headings ``psi (k,)``."""
    xy = np.asarray(xy, float).reshape(-1, 2)
    psi = np.asarray(psi, float).reshape(-1)
    length = np.broadcast_to(np.asarray(length, float), psi.shape)
    beam = np.broadcast_to(np.asarray(beam, float), psi.shape)
    tpl = ship_outline(1.0, 1.0)
    body = tpl[None] * np.stack([length, beam], -1)[:, None, :]
    c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
    wx = c * body[..., 0] - s * body[..., 1] + xy[:, 0:1]
    wy = s * body[..., 0] + c * body[..., 1] + xy[:, 1:2]
    return shapely.polygons(np.stack([wx, wy], -1))


def hull_clearance(own_xy, own_psi, own_length, own_beam, ts_xy, ts_psi, ts_length, ts_beam):
    """Hull-to-hull distance [m] per sample (0 where the hulls touch or overlap).

    Hulls are the :func:`colav.geometry.ship_outline` polygons the world uses for collisions.
    """
    a = hull_polygons(own_xy, own_psi, own_length, own_beam)
    b = hull_polygons(ts_xy, ts_psi, ts_length, ts_beam)
    return np.asarray(shapely.distance(a, b), float)


def straight_line_clearance(own_xy, own_v, own_psi, own_length, own_beam, ts_xy, ts_v, ts_psi,
                            ts_length, ts_beam, dt: float = 0.5, window: float = 120.0) -> float:
    """Smallest hull clearance [m] if both ships keep their current velocity ("no action").

    Sampled every ``dt`` seconds within ``window`` seconds around the centre TCPA.
    """
    own_xy, ts_xy = np.asarray(own_xy, float), np.asarray(ts_xy, float)
    own_v, ts_v = np.asarray(own_v, float), np.asarray(ts_v, float)
    tcpa, _ = cpa(ts_xy - own_xy, ts_v - own_v)
    if not math.isfinite(tcpa):
        tcpa = 0.0
    t = np.arange(max(0.0, tcpa - window), tcpa + window + dt, dt)
    n = len(t)
    c = hull_clearance(own_xy + own_v * t[:, None], np.full(n, own_psi), own_length, own_beam,
                       ts_xy + ts_v * t[:, None], np.full(n, ts_psi), ts_length, ts_beam)
    return float(np.min(c))
