r"""The ``empty`` suite: plain path following on an empty sea (no traffic, no land).

Issue [2.7] asks that "plain path following is exact": on a 5 km straight or curved path with
nothing in sensor range, the own ship should stay on the path (acceptance: mean |cross-track
error| <= 15 m, max <= 60 m over 100 episodes). This suite is that test. Its two cases are
*scenario cases* (:class:`~colav.suites.cases.Case` with ``scenario`` set) that run
:class:`EmptySeaScenario`:

``straight``
    a straight path of ``length`` (5 km);
``curved``
    a path of the same arc length whose curvature varies sinusoidally along it,
    ``kappa(s) = kappa_max sin(2 pi s / lambda + phi)``, so it bends both ways.

What each episode draws from the env RNG (in this order; the same seed gives the same path):

1. the path direction at its start, ``path_angle + U(-direction_variation,
   +direction_variation)`` [deg] (default +-180 deg: every direction);
2. (curved only) ``kappa_max ~ U(curvature)`` [1/m], ``lambda ~ U(wavelength)`` [m] and
   ``phi ~ U(0, 2 pi)``. The defaults give turning radii of 500 m and more and a heading change
   of at most ~45 deg per bend (``kappa_max lambda / 2 pi``), within what the LOS path follower
   tracks to a few metres (tests/test_suites_empty.py).

The own ship starts on the path's first point, heading along its tangent, at ``own_speed``
(default the vessel's full-thrust speed, 10 m/s), so there is no start transient for the
cross-track error to excuse: the path-following metrics (``mean_abs_cte``, ``max_abs_cte`` of
:mod:`colav.evaluation.benchmark`) count every sample from t = 0.

The heading option of the benchmark (``--heading``) adds to ``path_angle`` (the scene is
rotated by the scenario itself). ``colav benchmark --suite empty --episodes N`` runs N episodes
of each case (seeds ``seed .. seed + N - 1``). Source: colav choice (issue [2.7]); the path
construction is :class:`colav.world.path.Path` (PCHIP through the waypoints, thesis §2.2.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from colav.config import ConfigError, check_range, override
from colav.dynamics.cybership2 import VesselModel, VesselState
from colav.geometry import wrap_angle
from colav.suites.cases import Case
from colav.world.obstacles import StaticCircles, TargetShips
from colav.world.path import Path
from colav.world.world import World

SHAPES = ("straight", "curved")
"""The path shapes (one case each)."""

WAYPOINT_SPACING = 25.0
"""Distance between the integrated path points handed to :class:`~colav.world.path.Path` [m]
(the PCHIP through them differs from the integrated curve by far less than a metre)."""

SOURCE = ("colav empty-sea path-following suite (colav.suites.empty; issue [2.7]: straight and "
          "curved 5 km paths, no traffic, no land)")


@dataclass(frozen=True)
class EmptySeaConfig:
    """Options of :class:`EmptySeaScenario` (the env's ``scenario_options``)."""

    shape: str = "straight"
    """Path shape, one of :data:`SHAPES` [-]. Source: issue [2.7]."""
    length: float = 5000.0
    """Path arc length [m]. Source: issue [2.7] (5 km paths)."""
    path_angle: float = 0.0
    """Rotation of the scene [deg], clockwise from north (the benchmark heading). Source:
    colav."""
    direction_variation: float = 180.0
    """Half-width of the uniform per-episode draw of the start direction about ``path_angle``
    [deg]. Source: colav choice (every direction)."""
    curvature: tuple = (1.0 / 2000.0, 1.0 / 500.0)
    """Range of the peak curvature ``kappa_max`` of a curved path [1/m] (radii 2000 to
    500 m). Source: colav choice (turns a 10 m/s ship makes at a few degrees of rudder)."""
    wavelength: tuple = (1000.0, 2500.0)
    """Range of the wavelength ``lambda`` of the curvature along the path [m]. Source: colav
    choice (two to five bends in 5 km)."""
    own_speed: float | None = None
    """Own start speed [m/s]; None: the vessel's full-thrust speed. Source: colav choice."""

    def __post_init__(self):
        own = "EmptySeaConfig"
        if self.shape not in SHAPES:
            raise ConfigError(f"{own}.shape: {self.shape!r} is not one of {', '.join(SHAPES)}")
        check_range(own, "length", self.length, 100.0, 1e5, unit="m")
        check_range(own, "path_angle", self.path_angle, -360.0, 360.0, unit="deg")
        check_range(own, "direction_variation", self.direction_variation, 0.0, 180.0,
                    unit="deg")
        for name, lo, hi in (("curvature", 0.0, 0.01), ("wavelength", 100.0, 1e5)):
            v = getattr(self, name)
            if (not isinstance(v, (tuple, list)) or len(v) != 2
                    or not all(isinstance(x, (int, float)) for x in v)):
                raise ConfigError(f"{own}.{name}: a pair (low, high), got {v!r}")
            object.__setattr__(self, name, (float(v[0]), float(v[1])))
            if not lo <= v[0] <= v[1] <= hi:
                raise ConfigError(f"{own}.{name}: need {lo:g} <= low <= high <= {hi:g}, "
                                  f"got {tuple(v)}")
        check_range(own, "own_speed", self.own_speed, 0.0, 50.0, low_open=True, unit="m/s",
                    optional=True)


def path_points(shape: str, length: float, angle: float, kappa: float = 0.0,
                wavelength: float = 1.0, phase: float = 0.0,
                spacing: float = WAYPOINT_SPACING) -> np.ndarray:
    """Points ``(n, 2)`` [m] of a path from the origin with start direction ``angle`` [rad]:
    straight (``kappa`` unused) or with curvature ``kappa sin(2 pi s / wavelength + phase)``,
    integrated exactly in the heading (closed form) and by the midpoint rule in position every
    ``spacing`` metres of arc length."""
    n = max(int(math.ceil(length / spacing)), 1)
    s = np.linspace(0.0, length, n + 1)
    if shape == "straight":
        return np.column_stack([s * math.cos(angle), s * math.sin(angle)])
    w = 2.0 * math.pi / wavelength

    def theta(x):  # heading at arc length x: angle + integral of kappa
        return angle + kappa / w * (math.cos(phase) - np.cos(w * x + phase))

    mid = theta(0.5 * (s[1:] + s[:-1]))
    ds = np.diff(s)
    xy = np.zeros((n + 1, 2))
    xy[1:, 0] = np.cumsum(ds * np.cos(mid))
    xy[1:, 1] = np.cumsum(ds * np.sin(mid))
    return xy


class EmptySeaScenario:
    """A straight or curved path on an empty sea (see the module docstring)."""

    name = "empty_sea"
    config_class = EmptySeaConfig
    uses_traffic = False
    max_episode_steps = 810
    """Step limit [-]: 1.5 x the nominal 500 s of a 5 km path at 10 m/s + 60 s (the rule of
    :func:`colav.suites.case_step_limit`)."""
    synthetic_traffic = False
    map_name = None

    def __init__(self, env_config=None, **options):
        self.config = override(EmptySeaConfig(), options)
        self.last_params: dict = {}

    def build(self, rng: np.random.Generator, cfg) -> World:
        c = self.config
        angle = math.radians(c.path_angle
                             + rng.uniform(-c.direction_variation, c.direction_variation))
        kappa = wavelength = phase = 0.0
        if c.shape == "curved":
            kappa = float(rng.uniform(*c.curvature))
            wavelength = float(rng.uniform(*c.wavelength))
            phase = float(rng.uniform(0.0, 2.0 * math.pi))
        xy = path_points(c.shape, c.length, angle, kappa, wavelength or 1.0, phase)
        path = Path(xy)
        U = float(c.own_speed) if c.own_speed is not None else VesselModel(cfg.vessel).top_speed
        psi0 = wrap_angle(path.angle(0.0))
        own = VesselState(float(xy[0, 0]), float(xy[0, 1]), psi0, U, 0.0, 0.0)
        self.last_params = {"shape": c.shape, "path_angle": float(c.path_angle),
                            "start_direction": math.degrees(angle), "kappa_max": kappa,
                            "wavelength": wavelength, "phase": phase,
                            "path_length": float(path.length), "own_speed": U}
        return World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                     hull_beam=cfg.vessel.hull_beam, circles=StaticCircles.empty(),
                     ships=TargetShips.empty())


def empty_cases() -> list[Case]:
    """The two cases of the ``empty`` suite: ``straight`` and ``curved``."""
    what = {"straight": "a straight 5 km path", "curved": "a curved 5 km path (sinusoidal "
            "curvature, radii >= 500 m)"}
    return [Case(suite="empty", id=shape, source=SOURCE,
                 description=f"Path following on an empty sea: {what[shape]}, no traffic, no "
                             "land; start on the path, on its tangent, at full speed.",
                 expected="Follow the path: no COLREG duty.", expected_manoeuvre="none",
                 collision_course=False, synthetic_traffic=False,
                 scenario="colav.suites.empty:EmptySeaScenario",
                 scenario_options={"shape": shape}, params={"shape": shape})
            for shape in SHAPES]
