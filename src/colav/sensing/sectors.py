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

from colav.sensing import _kernels as _K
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
    """Precomputed sector layout; pools ray scans in a few vectorised numpy calls.

    Target ships (colav choice, ``SensorConfig.moving_pooling = "nearest"``): feasibility
    pooling answers "how far can I sail in this sector", which is right for static geometry
    but hides a ship that covers only part of a wide sector — there is always an opening beside
    it, so the sector reads free (closeness 0) until the ship fills it, seconds before contact.
    Trained agents then collided with ships from abeam and astern they never saw (measured,
    docs/sensing.md). A sector that returns a target ship therefore reports
    ``min(feasibility-pooled distance, nearest target-ship return)``; ``"feasibility"`` keeps
    the thesis's pooling for every return.

    :meth:`pool_batch` and :meth:`velocities_batch` pool the scans of ``N`` own ships
    ("members", one row each) at once; each row equals the one-member call bit for bit (every
    step is per (member, sector) row or per (member, ray)). :meth:`pool` and
    :meth:`velocities` are their one-member forms.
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
        self._layouts: dict[int, tuple] = {}

    def _layout(self, n: int):
        """Flat layout of ``n`` members, cached per ``n``. Member ``m``'s ray ``r`` is the flat
        ray ``m R + r`` and its sector ``k`` the row ``m D + k``. Returns ``rows (n D, n_max)``,
        the flat rays of each row, padded with the row's first ray; ``real (n D, n_max)``, False
        on padding; ``ray_row (n R,)``, the row of each flat ray; ``row_member (n D,)``;
        ``row_centre (n D,)``, each row's centre bearing; ``all_rows``, ``arange(n D)``."""
        lay = self._layouts.get(n)
        if lay is None:
            r, d = self.n_rays, self.n_sectors
            m = np.arange(n)
            first = np.where(self.pad, self.starts[:, None], self.index)
            rows = (m[:, None, None] * r + first[None]).reshape(n * d, -1)
            real = np.tile(~self.pad, (n, 1))
            ray_row = (m[:, None] * d + self.kappa[None]).reshape(-1)
            if len(self._layouts) >= 8:
                self._layouts.clear()
            lay = self._layouts[n] = (rows, real, ray_row, np.repeat(m, d),
                                      np.tile(self.centre, n), np.arange(n * d))
        return lay

    def pool(self, distance: np.ndarray, moving: np.ndarray | None = None) -> np.ndarray:
        """Feasibility-pooled distance per sector ``(D,)`` [m]: :meth:`pool_batch` of one scan.

        With ``moving`` (per-ray mask of target-ship returns) a sector that sees a target ship
        reports at most that ship's nearest return (see :class:`SectorPooler`).
        """
        moving = None if moving is None else np.asarray(moving)[None]
        return self.pool_batch(np.asarray(distance)[None], moving)[0]

    def pool_batch(self, distance: np.ndarray, moving: np.ndarray | None = None) -> np.ndarray:
        """Feasibility-pooled distance per member and sector ``(N, D)`` [m] of the scans
        ``distance (N, R)``; ``moving (N, R)`` as in :meth:`pool`. With numba
        (:data:`colav.sensing._kernels.POOL_ENABLED`) the compiled per-(member, sector) loop
        :func:`colav.sensing._kernels.pool`, else :meth:`pool_batch_numpy` (the reference; the
        same results bit for bit)."""
        if _K.POOL_ENABLED:
            return _K.pool(distance, moving, self.starts, self.sizes, self.n_rays, self.theta,
                           self.width, self.max_range)
        return self.pool_batch_numpy(distance, moving)

    def pool_batch_numpy(self, distance: np.ndarray,
                         moving: np.ndarray | None = None) -> np.ndarray:
        """:meth:`pool_batch` in numpy (the reference): a few vectorised calls over all
        members' rows."""
        x = np.ascontiguousarray(distance, dtype=float)
        n = x.shape[0]
        lay = self._layout(n)
        pooled = np.maximum.reduceat(x, self.starts, axis=1)
        flat = pooled.reshape(-1)
        x = x.reshape(-1)
        self._feasibility(x, flat, n, lay)
        if moving is not None:
            idx = np.asarray(moving).reshape(-1).nonzero()[0]
            if idx.size:
                np.minimum.at(flat, lay[2][idx], x[idx])
        return pooled

    def _feasibility(self, x, pooled, n, lay) -> None:
        """Feasibility pooling of the flat scans ``x (n R,)`` into the flat sector maxima
        ``pooled (n D,)`` (in place)."""
        rows, real, ray_row, _, _, all_rows = lay
        # A candidate with d = theta x > W always has an opening (even k = 0 gives d > W), so
        # only nearer ones are tested; the test uses the same product as the oracle.
        hits = (self.theta * x <= self.width).nonzero()[0]
        if hits.size == 0:
            return
        # Quick accept: rays with no return are free for every candidate < S_r, so a run of K of
        # them is an opening of width (K + 1) d; candidates with (K + 1) d > W are decided.
        # Padding is never free.
        k = ray_row[hits]                          # (member, sector) row of each candidate
        if n <= 4:                                 # few rows: every row beats selecting some
            nohit = x[rows] >= self.max_range
            nohit &= real
            longest = _longest_run(nohit)
        else:                                      # only the rows that hold a candidate
            need = np.zeros(len(all_rows), bool)
            need[k] = True
            sel = need.nonzero()[0]
            nohit = x[rows[sel]] >= self.max_range
            nohit &= real[sel]
            longest = np.empty(len(all_rows), dtype=np.intp)
            longest[sel] = _longest_run(nohit)
        xc = x[hits]
        undecided = ((longest[k] + 1.0) * (self.theta * xc) <= self.width).nonzero()[0]
        if undecided.size == 0:
            return
        k, xc = k[undecided], xc[undecided]
        free = x[rows[k]] > xc[:, None]            # (n_c, n_max)
        free &= real[k]
        nf = ((_longest_run(free) + 1.0) * (self.theta * xc) <= self.width).nonzero()[0]
        if nf.size:
            np.minimum.at(pooled, k[nf], xc[nf])

    def velocities(self, psi: float, distance: np.ndarray, velocity: np.ndarray,
                   moving: np.ndarray) -> np.ndarray:
        """Sector velocities ``(D, 2)`` as (v_x clockwise, v_y towards own ship) [m/s]:
        :meth:`velocities_batch` of one scan."""
        return self.velocities_batch((psi,), np.asarray(distance)[None],
                                     np.asarray(velocity)[None], np.asarray(moving)[None])[0]

    def velocities_batch(self, psi: np.ndarray, distance: np.ndarray, velocity: np.ndarray,
                         moving: np.ndarray) -> np.ndarray:
        """Sector velocities ``(N, D, 2)`` of the scans ``distance (N, R)``, ``velocity
        (N, R, 2)``, ``moving (N, R)`` seen with headings ``psi (N,)``: per member and sector
        the velocity of the obstacle returned by the sector's closest ray (the first one of
        equal distance) if that is a target ship, else (0, 0). The compiled loop
        :func:`colav.sensing._kernels.velocities` where :data:`colav.sensing._kernels.ENABLED`
        (numba, numpy's cos/sin are libm's), else :meth:`velocities_batch_numpy` (the
        reference; the same bits)."""
        if _K.ENABLED:
            return _K.velocities(psi, distance, velocity, moving, self.starts, self.sizes,
                                 self.centre)
        return self.velocities_batch_numpy(psi, distance, velocity, moving)

    def velocities_batch_numpy(self, psi: np.ndarray, distance: np.ndarray,
                               velocity: np.ndarray, moving: np.ndarray) -> np.ndarray:
        """:meth:`velocities_batch` in numpy (the reference)."""
        moving = np.asarray(moving, dtype=bool)
        n, d = moving.shape[0], self.n_sectors
        out = np.zeros((n, d, 2))
        mflat = moving.reshape(-1)
        idx = mflat.nonzero()[0]
        if idx.size == 0:
            return out
        rows, _, ray_row, row_member, row_centre, all_rows = self._layout(n)
        if n <= 4:                                 # few rows: every row beats selecting some
            sel, g = all_rows, rows
        else:                                      # only (member, sector) rows with a ship
            need = np.zeros(len(all_rows), bool)
            need[ray_row[idx]] = True
            sel = need.nonzero()[0]
            g = rows[sel]
        # Closest ray, the first of equal distance (padding repeats the row's first ray).
        j = g[all_rows[:len(sel)], np.asarray(distance, dtype=float).reshape(-1)[g].argmin(1)]
        hit = mflat[j].nonzero()[0]
        if hit.size == 0:
            return out
        sel, j = sel[hit], j[hit]
        phi = row_centre[sel] + np.asarray(psi, dtype=float).reshape(-1)[row_member[sel]]
        c, s = np.cos(phi), np.sin(phi)
        vel = np.asarray(velocity, dtype=float).reshape(-1, 2)[j]
        vn, ve = vel[:, 0], vel[:, 1]
        flat = out.reshape(-1, 2)
        flat[sel, 0] = -vn * s + ve * c
        flat[sel, 1] = -(vn * c + ve * s)
        return out


def _longest_run(mask: np.ndarray) -> np.ndarray:
    """Length of the longest run of True along the last axis, per row."""
    cs = mask.cumsum(axis=-1)
    reset = np.where(mask, 0, cs)
    np.maximum.accumulate(reset, axis=-1, out=reset)
    cs -= reset
    return cs.max(axis=-1)


def feasibility_pooling(distance, n_sectors: int = 9, gamma_c: float = 10.0,
                        width: float = 25.1, max_range: float = SENSOR_RANGE) -> np.ndarray:
    """Convenience wrapper: pool a full ray scan (builds the layout each call)."""
    d = np.asarray(distance, float)
    return SectorPooler(len(d), n_sectors, gamma_c, width, max_range).pool(d)
