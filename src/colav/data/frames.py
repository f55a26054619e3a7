r"""WGS84 -> UTM (transverse Mercator) and the local metric frame of a scenario.

Projection
    The forward transverse Mercator map of the WGS84 ellipsoid in Krüger's series in the third
    flattening ``n``, to order ``n^4`` (sub-millimetre inside a UTM zone). Formulas from
    C. F. F. Karney, "Transverse Mercator with an accuracy of a few nanometers", J. Geodesy 85
    (2011) 475-485, Eqs. (7)-(11) and (35)-(36) (the same series as in the Wikipedia article
    "Universal Transverse Mercator coordinate system", section "From latitude, longitude to UTM").
    UTM: false easting 500 km, false northing 0 (north) / 10,000 km (south), k0 = 0.9996, central
    meridian ``-183 + 6 zone`` degrees. No pyproj needed; tests check the thesis frame's own values
    (``thesis_frame.json``: known lat/lon -> known E/N, residual below a metre).

Grid north
    UTM grid north differs from true north by the meridian convergence. :func:`grid_convergence`
    returns the **grid bearing of true north** (degrees, clockwise positive); west of the central
    meridian in the northern hemisphere it is positive (+5.34 deg at Froan). A true bearing (AIS
    COG or heading) becomes a grid bearing by ``grid = true + grid_convergence``.

Local frame (the simulator's)
    x north, y east [m]: ``x = N - N0``, ``y = E - E0`` for an origin (E0, N0) in one UTM zone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

WGS84_A = 6378137.0
"""WGS84 semi-major axis [m]."""
WGS84_F = 1.0 / 298.257223563
"""WGS84 flattening [-]."""
UTM_K0 = 0.9996
"""UTM central scale factor [-]."""

_N = WGS84_F / (2.0 - WGS84_F)
_A = WGS84_A / (1.0 + _N) * (1.0 + _N**2 / 4.0 + _N**4 / 64.0)
_ALPHA = (
    _N / 2 - 2 * _N**2 / 3 + 5 * _N**3 / 16 + 41 * _N**4 / 180,
    13 * _N**2 / 48 - 3 * _N**3 / 5 + 557 * _N**4 / 1440,
    61 * _N**3 / 240 - 103 * _N**4 / 140,
    49561 * _N**4 / 161280,
)
_E2N = 2.0 * math.sqrt(_N) / (1.0 + _N)  # the eccentricity e, written in n


def utm_zone(lon: float) -> int:
    """Standard UTM zone number of a longitude [deg] (no Norway/Svalbard exceptions)."""
    return int((float(lon) + 180.0) // 6.0) % 60 + 1


def _series(lat, lon, zone):
    phi = np.radians(np.asarray(lat, float))
    dlam = np.radians(np.asarray(lon, float) - (-183.0 + 6.0 * zone))
    if np.any(np.abs(phi) > math.radians(84.5)):
        raise ValueError("UTM is defined for latitudes within [-84, 84] degrees")
    t = np.sinh(np.arctanh(np.sin(phi)) - _E2N * np.arctanh(_E2N * np.sin(phi)))
    xi_p = np.arctan2(t, np.cos(dlam))
    eta_p = np.arctanh(np.sin(dlam) / np.sqrt(1.0 + t * t))
    xi, eta = xi_p.copy(), eta_p.copy()
    sigma, tau = np.ones_like(xi), np.zeros_like(xi)
    for j, a in enumerate(_ALPHA, start=1):
        s, c = np.sin(2 * j * xi_p), np.cos(2 * j * xi_p)
        sh, ch = np.sinh(2 * j * eta_p), np.cosh(2 * j * eta_p)
        xi += a * s * ch
        eta += a * c * sh
        sigma += 2 * j * a * c * ch
        tau += 2 * j * a * s * sh
    return phi, dlam, t, xi, eta, sigma, tau


def latlon_to_utm(lat, lon, zone: int | None = None, south: bool | None = None):
    """UTM easting and northing [m] of WGS84 ``lat``, ``lon`` [deg] (arrays or scalars).

    ``zone`` defaults to the zone of the first longitude (all points use one zone, so a track
    crossing a zone border stays continuous); ``south`` defaults to ``lat < 0`` of the first point.
    """
    lat_a, lon_a = np.asarray(lat, float), np.asarray(lon, float)
    if zone is None:
        zone = utm_zone(lon_a.flat[0]) if lon_a.size else 33
    if south is None:
        south = bool(lat_a.flat[0] < 0) if lat_a.size else False
    _, _, _, xi, eta, _, _ = _series(lat_a, lon_a, zone)
    e = 500000.0 + UTM_K0 * _A * eta
    n = UTM_K0 * _A * xi + (10000000.0 if south else 0.0)
    return e, n


def grid_convergence(lat, lon, zone: int | None = None):
    """Grid bearing of true north [deg], clockwise positive (add it to a true bearing)."""
    lat_a, lon_a = np.asarray(lat, float), np.asarray(lon, float)
    if zone is None:
        zone = utm_zone(lon_a.flat[0]) if lon_a.size else 33
    _, dlam, t, _, _, sigma, tau = _series(lat_a, lon_a, zone)
    # Karney Eq. (26): gamma = atan2(tau sqrt(1+t^2) + sigma t tan(dlam),
    # sigma sqrt(1+t^2) - tau t tan(dlam)) is the convergence in Karney's sign convention,
    # positive east of the central meridian, where true north lies anticlockwise of grid north.
    # The grid bearing of true north is therefore -gamma (checked by finite differences in tests).
    r = np.sqrt(1.0 + t * t)
    tl = np.tan(dlam)
    gamma = np.arctan2(tau * r + sigma * t * tl, sigma * r - tau * t * tl)
    return -np.degrees(gamma)


def scale_factor(lat, lon, zone: int | None = None):
    """Point scale factor k of UTM [-] (grid distance / true distance)."""
    lat_a, lon_a = np.asarray(lat, float), np.asarray(lon, float)
    if zone is None:
        zone = utm_zone(lon_a.flat[0]) if lon_a.size else 33
    phi, dlam, t, _, _, sigma, tau = _series(lat_a, lon_a, zone)
    return (UTM_K0 * _A / WGS84_A) * np.sqrt(
        (1.0 + ((1.0 - _N) / (1.0 + _N) * np.tan(phi)) ** 2) * (sigma**2 + tau**2)
        / (t * t + np.cos(dlam) ** 2))


@dataclass(frozen=True)
class LocalFrame:
    """Local metric frame: x north, y east [m] relative to UTM (E0, N0) of one zone."""

    zone: int
    """UTM zone number [-]."""
    e0: float
    """Easting of the origin [m]."""
    n0: float
    """Northing of the origin [m]."""
    south: bool = False
    """Southern-hemisphere UTM (false northing 10,000 km) [-]."""

    @property
    def epsg(self) -> int:
        return (32700 if self.south else 32600) + self.zone

    @classmethod
    def around(cls, lat, lon) -> LocalFrame:
        """A frame whose origin is the UTM position of the mean of ``lat``/``lon``, rounded to 1 m."""
        lat_m, lon_m = float(np.mean(lat)), float(np.mean(lon))
        zone = utm_zone(lon_m)
        e, n = latlon_to_utm(lat_m, lon_m, zone, lat_m < 0)
        return cls(zone, float(np.round(e)), float(np.round(n)), lat_m < 0)

    def from_latlon(self, lat, lon) -> np.ndarray:
        """Local (x north, y east) [m] of WGS84 points; shape ``(..., 2)``."""
        e, n = latlon_to_utm(lat, lon, self.zone, self.south)
        return np.stack([n - self.n0, e - self.e0], axis=-1)

    def from_utm(self, e, n) -> np.ndarray:
        """Local (x north, y east) [m] of UTM easting/northing in this frame's zone."""
        return np.stack([np.asarray(n, float) - self.n0, np.asarray(e, float) - self.e0], -1)

    def to_utm(self, xy) -> tuple[np.ndarray, np.ndarray]:
        xy = np.asarray(xy, float)
        return xy[..., 1] + self.e0, xy[..., 0] + self.n0

    def grid_bearing(self, true_bearing_deg, lat, lon):
        """Convert true bearings [deg] (AIS COG/heading) at ``lat``/``lon`` to grid bearings [deg]."""
        return (np.asarray(true_bearing_deg, float)
                + grid_convergence(lat, lon, self.zone)) % 360.0
