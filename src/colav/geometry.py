"""Planar geometry helpers in the colav frame.

Frame (used everywhere in colav):

* World frame: ``x`` north, ``y`` east, metres (a local NED plane).
* Heading ``psi``: radians, clockwise from north (``0`` = north, ``pi/2`` = east).
* Body frame: ``x`` forward, ``y`` to starboard.
* Bearings and relative angles are positive to starboard (clockwise).

All functions are pure and accept scalars or numpy arrays.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Wrap an angle (rad) to ``[-pi, pi)``. Works on scalars and arrays."""
    if isinstance(angle, float | int):
        return (angle + math.pi) % TWO_PI - math.pi
    return (np.asarray(angle) + np.pi) % TWO_PI - np.pi


def velocity_over_ground(psi, u, v):
    """World velocity ``(north, east)`` [m/s] of a ship with heading ``psi`` [rad] and body
    surge ``u`` / sway ``v`` [m/s] (the body y axis points to starboard): ``R(psi) @ (u, v)``.
    Scalars give a tuple of floats, arrays a tuple of arrays. The one own-velocity function of
    colav (thesis Eq. 2.1.7 gives the course ``psi + atan2(v, u)`` of the same vector)."""
    if isinstance(psi, float | int) and isinstance(u, float | int) and isinstance(v, float | int):
        c, s = math.cos(psi), math.sin(psi)
        return u * c - v * s, u * s + v * c
    psi, u, v = np.asarray(psi, float), np.asarray(u, float), np.asarray(v, float)
    c, s = np.cos(psi), np.sin(psi)
    return u * c - v * s, u * s + v * c


NO_RELATIVE_MOTION = 1e-12
"""Squared relative speed [m^2/s^2] at or below which two ships have no relative motion: their
range never changes and the CPA is now."""


def cpa(p, v):
    """Closest point of approach: the one CPA of colav (the judge, the risk reward and the
    scenarios use it; the risk reward evaluates the same formulas for all detected ships at once).

    ``p = p_TS - p_OS`` [m] and ``v = v_TS - v_OS`` [m/s] over ground, shape ``(..., 2)``
    (north, east). Returns ``(tcpa, dcpa, speed)``: TCPA = -p.v / |v|^2 [s] (negative once the
    ships have passed), the **signed** DCPA = (v_n p_e - v_e p_n) / |v| [m] (its magnitude is the
    miss distance; thesis Eq. 2.2.12-2.2.13 in vector form) and the relative speed |v| [m/s].
    With no relative motion (:data:`NO_RELATIVE_MOTION`): TCPA = 0 and DCPA = the range.
    """
    p = np.asarray(p, float)
    w = np.asarray(v, float)
    vr2 = w[..., 0] ** 2 + w[..., 1] ** 2
    vr = np.sqrt(vr2)
    still = vr2 <= NO_RELATIVE_MOTION
    tcpa = np.where(still, 0.0, -(p[..., 0] * w[..., 0] + p[..., 1] * w[..., 1])
                    / np.where(still, 1.0, vr2))
    dcpa = np.where(still, np.hypot(p[..., 0], p[..., 1]),
                    (w[..., 0] * p[..., 1] - w[..., 1] * p[..., 0]) / np.where(still, 1.0, vr))
    return tcpa, dcpa, vr


def heading_of(dx, dy):
    """Direction (rad, clockwise from north) of the vector (dx north, dy east)."""
    if isinstance(dx, float | int) and isinstance(dy, float | int):
        return math.atan2(dy, dx)
    return np.arctan2(dy, dx)


def body_to_world(psi: float, points: np.ndarray) -> np.ndarray:
    """Rotate body-frame points ``(..., 2)`` (forward, starboard) into world axes (north, east).

    This is ``R(psi) @ p`` with ``R = [[cos, -sin], [sin, cos]]`` (Fossen 2021, Eq. 2.17 restricted
    to yaw), which maps body ``x`` to heading ``psi`` and body ``y`` to ``psi + 90 deg``.
    """
    c, s = math.cos(psi), math.sin(psi)
    pts = np.asarray(points, dtype=float)
    out = np.empty_like(pts)
    out[..., 0] = c * pts[..., 0] - s * pts[..., 1]
    out[..., 1] = s * pts[..., 0] + c * pts[..., 1]
    return out


def world_to_body(psi: float, vectors: np.ndarray) -> np.ndarray:
    """Inverse of :func:`body_to_world`: world vectors ``(..., 2)`` into (forward, starboard)."""
    c, s = math.cos(psi), math.sin(psi)
    v = np.asarray(vectors, dtype=float)
    out = np.empty_like(v)
    out[..., 0] = c * v[..., 0] + s * v[..., 1]
    out[..., 1] = -s * v[..., 0] + c * v[..., 1]
    return out


def relative_bearing(own_x: float, own_y: float, own_psi: float, tx, ty):
    """Bearing (rad, ``[-pi, pi)``, positive to starboard) of point(s) ``(tx, ty)`` from the own ship."""
    return wrap_angle(heading_of(np.asarray(tx) - own_x, np.asarray(ty) - own_y) - own_psi)


def ship_outline(length: float, beam: float) -> np.ndarray:
    """Body-frame hull outline ``(5, 2)``: a rectangle with a pointed bow, centred on the origin.

    Vertex order: stern-port, stern-starboard, shoulder-starboard, bow, shoulder-port. The bow is at
    ``+length/2`` and the stern at ``-length/2``; the shoulders are at ``length/6``.
    """
    h, b = 0.5 * length, 0.5 * beam
    shoulder = length / 6.0
    return np.array(
        [[-h, -b], [-h, b], [shoulder, b], [h, 0.0], [shoulder, -b]],
        dtype=float,
    )
