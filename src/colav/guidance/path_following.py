r"""Navigation features relative to the reference path (thesis Eq. 2.2.3-2.2.11, Table 3.3.3).

* ``s`` — arc length of the closest path point :math:`\bar\omega` (windowed search, Eq. 2.2.7).
* ``cross_track_error`` :math:`\epsilon` [m] — signed, **positive when the own ship is to the
  right (starboard side) of the path** looking along it (Eq. 2.2.3, y-component).
* ``heading_error`` :math:`\tilde\psi` [rad] — direction to the look-ahead point
  :math:`p_d(\bar\omega + \Delta_{LA})` minus the heading (Eq. 2.2.9), wrapped to [-pi, pi);
  positive means the look-ahead point lies to starboard.
* ``lookahead_heading_error`` :math:`\tilde\psi_{LA}` [rad] — path angle at the look-ahead point
  minus the heading (Eq. 2.2.11), wrapped.
* ``progress`` — :math:`\bar\omega / L` in [0, 1].
* ``goal_distance`` [m] — Euclidean distance to the path end.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from colav.world.path import Path


class NavFeatures(NamedTuple):
    s: float
    cross_track_error: float
    heading_error: float
    lookahead_heading_error: float
    progress: float
    goal_distance: float


def navigate(path: Path, x: float, y: float, psi: float, s_prev: float | None,
             lookahead: float, window: float = 300.0) -> NavFeatures:
    """Compute :class:`NavFeatures` for a vessel at (x, y) with heading ``psi``: one row of
    :func:`colav.guidance.batch.project`, the arithmetic the env uses."""
    from colav.guidance.batch import PathTables, project

    rows = _ROW0
    n = project(PathTables.of(path), rows, np.array([x], float), np.array([y], float),
                np.array([psi], float), None if s_prev is None else np.array([s_prev], float),
                lookahead, window)
    return NavFeatures(float(n.s[0]), float(n.cross_track_error[0]), float(n.heading_error[0]),
                       float(n.lookahead_heading_error[0]), float(n.progress[0]),
                       float(n.goal_distance[0]))


_ROW0 = np.zeros(1, np.intp)
