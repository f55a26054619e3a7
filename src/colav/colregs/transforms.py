"""Rotated and mirrored copies of a recorded episode (for the judge's invariance tests).

* :func:`rotate_record` turns the whole world by ``angle`` [rad] clockwise about the origin:
  positions and velocities rotate, headings gain ``angle``; body-frame quantities are unchanged.
  A correct judge gives the same verdict.
* :func:`mirror_record` reflects the world about the north axis (``y -> -y``), which swaps port
  and starboard: headings, sway, yaw rate, cross-track error and the yaw action change sign. A
  correct judge gives the mirrored verdict (give-way crossing <-> stand-on crossing, passing
  side and turn direction swapped).

Both work on any object with the :class:`~colav.evaluation.records.EpisodeRecord` fields (a
dataclass), and return a new object of the same type.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from colav.geometry import wrap_angle


def _rot(xy, angle):
    c, s = math.cos(angle), math.sin(angle)
    xy = np.asarray(xy, float)
    out = np.empty_like(xy)
    out[..., 0] = c * xy[..., 0] - s * xy[..., 1]
    out[..., 1] = s * xy[..., 0] + c * xy[..., 1]
    return out


def rotate_record(rec, angle: float):
    own = np.array(rec.own, float)
    own[:, :2] = _rot(own[:, :2], angle)
    own[:, 2] = wrap_angle(own[:, 2] + angle)
    circles = np.array(rec.circles, float).reshape(-1, 3)
    circles[:, :2] = _rot(circles[:, :2], angle)
    return dataclasses.replace(
        rec, own=own, ship_pos=_rot(rec.ship_pos, angle), ship_vel=_rot(rec.ship_vel, angle),
        ship_heading=wrap_angle(np.asarray(rec.ship_heading, float) + angle),
        path=_rot(rec.path, angle), circles=circles, meta=dict(rec.meta))


def _flip(xy):
    xy = np.array(xy, float)
    xy[..., 1] *= -1.0
    return xy


def mirror_record(rec):
    own = np.array(rec.own, float)
    own[:, 1] *= -1.0
    own[:, 2] = wrap_angle(-own[:, 2])
    own[:, 4] *= -1.0
    own[:, 5] *= -1.0
    actions = np.array(rec.actions, float)
    if actions.size:
        actions[:, 1] *= -1.0
    circles = np.array(rec.circles, float).reshape(-1, 3)
    circles[:, 1] *= -1.0
    return dataclasses.replace(
        rec, own=own, actions=actions, cte=-np.asarray(rec.cte, float),
        ship_pos=_flip(rec.ship_pos), ship_vel=_flip(rec.ship_vel),
        ship_heading=wrap_angle(-np.asarray(rec.ship_heading, float)), path=_flip(rec.path),
        circles=circles, meta=dict(rec.meta))
