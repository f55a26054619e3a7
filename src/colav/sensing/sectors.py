r"""Sector partition, feasibility pooling and sector velocities (thesis §3.3.1.2, App. A).

Logistic partition (Eq. 3.3.2, normalised)
    With :math:`\sigma` the logistic function and ray centre fraction
    :math:`q_i = (i + \tfrac12)/N`,

    .. math::
        \kappa(i) = \Big\lfloor D\,\frac{\sigma(\gamma_C (q_i - \tfrac12)) - \sigma(-\gamma_C/2)}
                                       {1 - 2\sigma(-\gamma_C/2)} \Big\rfloor .

    The thesis prints the numerator only; dividing by its range makes the last sector full width
    and, with the half-step ray offset, makes the partition exactly mirror-symmetric: the bow
    sector is centred on the bow and sector ``k`` mirrors sector ``D-1-k``. Sector 0 starts just
    port of astern and indices increase clockwise (port → bow → starboard).

Feasibility pooling (App. A, Algorithm 1), symmetric reading
    For each sector with rays :math:`x_1..x_n` and candidates :math:`x_c` in ascending order, a
    ray is *free* if it reaches beyond :math:`x_c`. An opening is a maximal run of ``k >= 0``
    consecutive free rays; it spans the ``k + 1`` ray spacings between the two rays (or sector
    edges) that bound it, i.e. an arc :math:`(k + 1)\,d` with :math:`d = \theta x_c`. If some
    opening is wider than ``W`` the vessel can pass :math:`x_c`; the pooled distance is the
    first candidate without such an opening, or the sector's largest reading if every candidate
    has one.

    The printed listing is garbled: it credits ``d/2`` at the start of the sector, ``d`` per
    free ray and ``d/2`` at a blocking ray before resetting to 0, so a gap is worth
    ``(k + 1) d`` at the sector start, ``(k + 1/2) d`` in the middle and ``k d`` at the end —
    the result depends on the scan direction and a mirrored scene is not pooled as the mirror
    image. We reset to ``d/2`` after a blocker and check the run that ends at the sector edge,
    which gives every opening its symmetric width ``(k + 1) d``.
    :func:`feasibility_pooling_reference` is that loop written out plainly; the tests check the
    vectorised :meth:`SectorPooler.pool` against it and check mirror symmetry.

Sector velocity (Fig. 3.3.2)
    The velocity of the obstacle returned by the sector's closest ray, decomposed on the sector's
    centre line (mean bearing of its rays): ``v_y`` along the line, **positive towards the own
    ship**; ``v_x`` across it, **positive clockwise** around the own ship. Absolute (over-ground)
    velocities, as AIS provides them. Static returns give (0, 0).
"""

from __future__ import annotations

import math

import numpy as np

from colav.sensing.rangefinder import SENSOR_RANGE


def sector_partition(n_rays: int, n_sectors: int, gamma_c: float) -> np.ndarray:
    """Sector index ``kappa(i)`` of each ray, shape ``(n_rays,)``, values in ``[0, n_sectors)``."""
    q = (np.arange(n_rays) + 0.5) / n_rays
    sig = lambda z: 1.0 / (1.0 + np.exp(-z))  # noqa: E731
    lo = sig(-gamma_c / 2.0)
    f = n_sectors * (sig(gamma_c * (q - 0.5)) - lo) / (1.0 - 2.0 * lo)
    kappa = np.floor(f).astype(np.intp)
    kappa = np.clip(kappa, 0, n_sectors - 1)
    # Exact mirror symmetry also when f(i) hits an integer in floating point.
    half = n_rays // 2
    kappa[half:] = n_sectors - 1 - kappa[:half][::-1]
    if np.any(np.diff(kappa) < 0) or len(np.unique(kappa)) != n_sectors:
        raise ValueError(
            f"gamma_c={gamma_c} leaves empty sectors for N={n_rays}, D={n_sectors}"
        )
    return kappa


def feasibility_pooling_reference(x, width: float, theta: float) -> float:
    """Algorithm 1 (thesis App. A), symmetric reading, for one sector in plain Python (oracle)."""
    x = list(map(float, x))
    for i in sorted(range(len(x)), key=lambda k: x[k]):
        d = theta * x[i]
        y = d / 2.0
        found = False
        for j in range(len(x)):
            if x[j] > x[i]:
                y += d
            else:
                y += d / 2.0
                if y > width:
                    found = True
                    break
                y = d / 2.0
        if not found and y + d / 2.0 > width:  # opening that ends at the sector edge
            found = True
        if not found:
            return x[i]
    return max(x)


class SectorPooler:
    """Precomputed sector layout; pools a full ray scan in a few vectorised numpy calls.

    Target ships (colav choice, ``SensorConfig.moving_pooling = "nearest"``): feasibility
    pooling answers "how far can I sail in this sector", which is right for static geometry
    but hides a ship that covers only part of a wide sector — there is always an opening beside
    it, so the sector reads free (closeness 0) until the ship fills it, seconds before contact.
    Trained agents then collided with ships from abeam and astern they never saw (measured,
    docs/sensing.md). A sector that returns a target ship therefore reports
    ``min(feasibility-pooled distance, nearest target-ship return)``; ``"feasibility"`` keeps
    the thesis's pooling for every return.
    """

    def __init__(self, n_rays: int, n_sectors: int, gamma_c: float, width: float,
                 max_range: float):
        self.n_rays, self.n_sectors = n_rays, n_sectors
        self.width, self.max_range = float(width), float(max_range)
        self.theta = 2.0 * math.pi / n_rays
        self.kappa = sector_partition(n_rays, n_sectors, gamma_c)
        self.sizes = np.bincount(self.kappa, minlength=n_sectors)
        self.starts = np.concatenate([[0], np.cumsum(self.sizes)[:-1]])
        n_max = int(self.sizes.max())
        idx = self.starts[:, None] + np.arange(n_max)[None, :]
        self.pad = np.arange(n_max)[None, :] >= self.sizes[:, None]
        self.index = np.where(self.pad, n_rays, idx)  # n_rays -> sentinel slot
        bearings = -math.pi + (np.arange(n_rays) + 0.5) * self.theta
        self.centre = np.bincount(self.kappa, weights=bearings) / self.sizes
        self._x_open = self.width / self.theta

    def pool(self, distance: np.ndarray, moving: np.ndarray | None = None) -> np.ndarray:
        """Feasibility-pooled distance per sector ``(D,)`` [m].

        With ``moving`` (per-ray mask of target-ship returns) a sector that sees a target ship
        reports at most that ship's nearest return (see :class:`SectorPooler`).
        """
        x = distance
        pooled = self._feasibility(x)
        if moving is not None and np.any(moving):
            idx = np.flatnonzero(moving)
            np.minimum.at(pooled, self.kappa[idx], x[idx])
        return pooled

    def _feasibility(self, x: np.ndarray) -> np.ndarray:
        pooled = np.maximum.reduceat(x, self.starts)
        # A candidate with d = theta x > W always has an opening (even k = 0 gives d > W), so
        # only nearer ones are tested; the test uses the same product as the oracle.
        hits = np.flatnonzero(self.theta * x <= self.width)
        if hits.size == 0:
            return pooled
        xe = np.append(x, -np.inf)                 # sentinel for padding: never free
        # Quick accept: rays with no return are free for every candidate < S_r, so a run of K of
        # them is an opening of width (K + 1) d; candidates with (K + 1) d > W are decided.
        nohit = xe[self.index] >= self.max_range
        longest = _longest_run(nohit)
        k = self.kappa[hits]
        xc = x[hits]
        undecided = (longest[k] + 1.0) * (self.theta * xc) <= self.width
        if not np.any(undecided):
            return pooled
        k, xc = k[undecided], xc[undecided]
        free = xe[self.index[k]] > xc[:, None]     # (n_c, n_max); padding is never free
        found = (_longest_run(free) + 1.0) * (self.theta * xc) > self.width
        nf = ~found
        if np.any(nf):
            np.minimum.at(pooled, k[nf], xc[nf])
        return pooled

    def velocities(self, psi: float, distance: np.ndarray, velocity: np.ndarray,
                   moving: np.ndarray) -> np.ndarray:
        """Sector velocities ``(D, 2)`` as (v_x clockwise, v_y towards own ship) [m/s]."""
        out = np.zeros((self.n_sectors, 2))
        if not np.any(moving):
            return out
        xe = np.append(distance, np.inf)
        j = self.index[np.arange(self.n_sectors), np.argmin(xe[self.index], axis=1)]
        sel = moving[j]
        if not np.any(sel):
            return out
        js = j[sel]
        phi = self.centre[sel] + psi
        c, s = np.cos(phi), np.sin(phi)
        vn, ve = velocity[js, 0], velocity[js, 1]
        out[sel, 0] = -vn * s + ve * c
        out[sel, 1] = -(vn * c + ve * s)
        return out


def _longest_run(mask: np.ndarray) -> np.ndarray:
    """Length of the longest run of True along the last axis, per row."""
    cs = np.cumsum(mask, axis=-1)
    return (cs - np.maximum.accumulate(np.where(mask, 0, cs), axis=-1)).max(axis=-1)


def feasibility_pooling(distance, n_sectors: int = 9, gamma_c: float = 10.0,
                        width: float = 25.1, max_range: float = SENSOR_RANGE) -> np.ndarray:
    """Convenience wrapper: pool a full ray scan (builds the layout each call)."""
    d = np.asarray(distance, float)
    return SectorPooler(len(d), n_sectors, gamma_c, width, max_range).pool(d)
