r"""Encounter geometry and classification (pure functions; angles in radians unless noted).

* Relative bearing of the TS from the OS: ``beta = wrap(atan2(p_y, p_x) - psi_OS)``, with
  ``p = p_TS - p_OS``; 0 = dead ahead, **positive to starboard**.
* Contact angle (bearing of the OS from the TS): ``alpha = wrap(atan2(-p_y, -p_x) - psi_TS)``,
  positive when the OS is on the TS's starboard side.

Classification (checked in this order, thresholds from a :class:`ThresholdPreset`, degrees):

==========================  =================================================================
situation (own-ship role)   condition
==========================  =================================================================
``overtaking`` (give-way)   ``|alpha| > overtaking_sector`` (OS abaft the TS's beam by > 22.5),
                            ``|beta| < overtaking_bearing``, ``u_OS > u_TS + margin``
``overtaken`` (stand-on)    mirror: ``|beta| > overtaking_sector``, ``|alpha| <
                            overtaking_bearing``, ``u_TS > u_OS + margin``
``head_on`` (both give way) ``|beta| < head_on_angle`` and ``|alpha| < head_on_angle``
``crossing_give_way``       ``0 < beta < overtaking_sector`` and ``-overtaking_sector < alpha <
                            crossing_alpha_crit`` (TS on the OS's starboard side)
``crossing_stand_on``       mirror: ``-overtaking_sector < beta < 0`` and ``-crossing_alpha_crit
                            < alpha < overtaking_sector``
``none``                    anything else (e.g. both on each other's starboard bow)
==========================  =================================================================

Mirroring the scene (port <-> starboard) maps ``beta -> -beta`` and ``alpha -> -alpha``, so it
maps give-way crossing <-> stand-on crossing and leaves the other classes unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from colav.geometry import wrap_angle

HEAD_ON = "head_on"
CROSSING_GIVE_WAY = "crossing_give_way"
CROSSING_STAND_ON = "crossing_stand_on"
OVERTAKING = "overtaking"
OVERTAKEN = "overtaken"
NONE = "none"

SITUATIONS = (HEAD_ON, CROSSING_GIVE_WAY, CROSSING_STAND_ON, OVERTAKING, OVERTAKEN, NONE)
GIVE_WAY = (HEAD_ON, CROSSING_GIVE_WAY, OVERTAKING)
STAND_ON = (CROSSING_STAND_ON, OVERTAKEN)
MIRROR = {CROSSING_GIVE_WAY: CROSSING_STAND_ON, CROSSING_STAND_ON: CROSSING_GIVE_WAY}

APPLICABLE_RULES = {
    HEAD_ON: ("r14", "r16"),
    CROSSING_GIVE_WAY: ("r15", "r16"),
    OVERTAKING: ("r13", "r16"),
    CROSSING_STAND_ON: ("r17",),
    OVERTAKEN: ("r17",),
    NONE: (),
}
"""Rule scores that make up the encounter's COLREG score (their minimum)."""


wrap = wrap_angle
"""Wrap radians to [-pi, pi) (:func:`colav.geometry.wrap_angle`, the one wrap of colav)."""


def bearings(p, psi_os, psi_ts):
    """``(beta, alpha)`` [rad] for relative position(s) ``p = p_TS - p_OS`` ``(..., 2)``."""
    p = np.asarray(p, float)
    beta = wrap(np.arctan2(p[..., 1], p[..., 0]) - psi_os)
    alpha = wrap(np.arctan2(-p[..., 1], -p[..., 0]) - psi_ts)
    return beta, alpha


def classify(beta: float, alpha: float, u_os: float, u_ts: float, preset) -> str:
    """The own ship's situation from ``beta``, ``alpha`` [rad] and speeds [m/s]."""
    # Rounded to 1e-9 deg, so that a geometry exactly on a limit (a rotated copy carries
    # ~1e-12 deg of rounding noise) is classified the same way in every rotation.
    b, a = round(math.degrees(beta), 9), round(math.degrees(alpha), 9)
    ot, ob, m = preset.overtaking_sector, preset.overtaking_bearing, preset.overtaking_speed_margin
    if abs(a) > ot and abs(b) < ob and u_os > u_ts + m:
        return OVERTAKING
    if abs(b) > ot and abs(a) < ob and u_ts > u_os + m:
        return OVERTAKEN
    if abs(b) < preset.head_on_angle and abs(a) < preset.head_on_angle:
        return HEAD_ON
    ac = preset.crossing_alpha_crit
    if 0.0 < b < ot and -ot < a < ac:
        return CROSSING_GIVE_WAY
    if -ot < b < 0.0 and -ac < a < ot:
        return CROSSING_STAND_ON
    return NONE
