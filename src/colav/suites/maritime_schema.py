r"""DNV maritime-schema traffic situations (JSON) in and out of colav.

The format
    ``maritime-schema`` 0.2.0 (DNV, MIT; https://github.com/dnv-opensource/maritime-schema,
    ``schemas/traffic_situation.json``) is what DNV's traffic generator ``trafficgen`` writes and
    what DNV-style collision-and-grounding-avoidance test harnesses exchange::

        {"version", "title", "description", "startTime",
         "ownShip":     {"initial", "waypoints", "static"},
         "targetShips": [{"initial", "waypoints", "static"}, ...]}

    ``initial``: ``position {lat, lon}`` [deg WGS-84], ``sog`` [knots], ``cog`` and ``heading``
    [deg, clockwise from north], ``navStatus``. ``waypoints``: ``[{position, turnRadius, leg}]``;
    the leg *into* waypoint ``i`` (``WP(i-1)`` -> ``WP(i)``) is described on waypoint ``i``,
    its speed in ``leg.data.sog.value`` or ``leg.sog`` [knots] (``data`` first, as the schema
    says). ``static``: ``id``, ``mmsi``, ``imo``, ``name``, ``dimensions {length, width, a, b,
    c, d}`` [m], ``shipType``, ``initDelay`` [s]. trafficgen writes ``trafficgenVersion`` and
    ``schemaVersion`` instead of ``version`` and drops ``initial.position/sog/cog`` (they are
    the first waypoint and leg); both spellings are read.

Projection
    Latitude/longitude <-> the local frame (x north, y east [m]) by the flat-Earth
    (local tangent plane) approximation of Fossen, *Handbook of Marine Craft Hydrodynamics and
    Motion Control*, 2nd ed. (Wiley 2021), flat-Earth navigation; the MSS toolbox's
    ``llh2flat``/``flat2llh`` (https://github.com/cybergalactic/MSS) and trafficgen
    (``src/trafficgen/marine_system_simulator.py``) use the same equations:
    ``x = (lat - lat0) R_M``, ``y = (lon - lon0) R_N cos(lat0)`` with the WGS-84 meridian and
    prime-vertical radii ``R_M``, ``R_N`` at the origin latitude ``lat0``. It is linear, so the
    inverse is exact (round trips to 1e-9 m), and it is the frame in which trafficgen builds
    its encounters, so the DNV collision courses stay collision courses (a true ENU tangent
    plane puts a point 15 km east at 59 N 29 m further north; docs/interop.md). North is +x
    everywhere in this frame, so ``cog`` and ``heading`` are read as directions in the plane.
    The origin is the own ship's start unless ``origin`` is given.

Units
    knots <-> m/s by the international knot, 1852 m / 3600 s (trafficgen itself uses
    0.5144 m/s, 0.009 % less); degrees stay degrees; lengths in metres; ``turnRadius`` and
    cross-track distances (nautical miles) are not used.

Reading (:func:`read_traffic_situation`) gives a geometric :class:`~colav.suites.cases.Case`:

* own ship: start, course (``cog``, else ``heading``, else the first leg), speed (``sog``,
  else the first leg's), path through the waypoints (two or more; none: straight on);
* target with legs (two or more waypoints; trafficgen writes one 30-min leg): a timed track,
  each leg sailed at its own speed, starting after ``static.initDelay``; the ship holds at
  its last waypoint (colav's timed-track rule);
* target without legs (no or one waypoint): constant velocity from ``initial``
  (``position``, ``sog``, ``cog``, else ``heading``).

Writing (:func:`write_traffic_situation`) puts any case (or built :class:`World`) at t = 0
into the format: the own ship's start, speed, heading and path waypoints; a constant-velocity
target as its initial state and its start as the one waypoint the schema requires; a timed
track as its waypoints with each leg's speed (``initDelay`` = the track's first time; a track
that began before t = 0 starts where its ship is at t = 0). Read back, every ship moves as
before. The schema has no static obstacles: circles and polygons are not written (a warning
says so), nor stops inside a track (an error: waypoints carry no times).

A file that breaks the schema raises :class:`~colav.suites.cases.CaseError` naming the file
and the JSON field path, e.g. ``targetShips[2].initial.position.lat: missing``.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from colav.data.frames import WGS84_A, WGS84_F
from colav.suites.cases import Case, CaseError, OwnSpec, TargetSpec, check_case

KNOT = 1852.0 / 3600.0
"""One knot [m/s] (international nautical mile per hour)."""
SCHEMA_VERSION = "0.2.0"
"""The maritime-schema version written."""
DEFAULT_ORIGIN = (58.763449, 10.490654)
"""Latitude, longitude [deg] of the local origin when writing a case that has none: the own
ship's start in DNV's baseline situations (trafficgen ``data/baseline_situations_input``)."""
_SAME_POINT = 1e-6
"""Positions closer than this are one point [m]."""


@dataclass(frozen=True)
class FlatEarth:
    """Flat-Earth (local tangent plane) frame about ``(lat0, lon0)``: x north, y east [m]."""

    lat0: float
    """Origin latitude [deg]."""
    lon0: float
    """Origin longitude [deg]."""

    def __post_init__(self):
        if not (math.isfinite(self.lat0) and abs(self.lat0) < 89.0):
            raise ValueError(f"origin latitude {self.lat0} outside (-89, 89) deg")
        if not (math.isfinite(self.lon0) and -180.0 <= self.lon0 <= 180.0):
            raise ValueError(f"origin longitude {self.lon0} outside [-180, 180] deg")

    @property
    def radii(self) -> tuple[float, float]:
        """Meridian radius ``R_M`` and prime-vertical radius ``R_N`` at ``lat0`` [m]."""
        e2 = WGS84_F * (2.0 - WGS84_F)
        s2 = math.sin(math.radians(self.lat0)) ** 2
        rn = WGS84_A / math.sqrt(1.0 - e2 * s2)
        return rn * (1.0 - e2) / (1.0 - e2 * s2), rn

    def to_local(self, lat: float, lon: float) -> tuple[float, float]:
        """(x north, y east) [m] of ``lat``, ``lon`` [deg]."""
        rm, rn = self.radii
        dlon = lon - self.lon0
        if not -180.0 <= dlon <= 180.0:  # across the antimeridian (wrap only then: exact)
            dlon = (dlon + 180.0) % 360.0 - 180.0
        return (math.radians(lat - self.lat0) * rm,
                math.radians(dlon) * rn * math.cos(math.radians(self.lat0)))

    def to_latlon(self, x: float, y: float) -> tuple[float, float]:
        """(lat, lon) [deg] of local ``x`` north, ``y`` east [m] (exact inverse)."""
        rm, rn = self.radii
        lat = self.lat0 + math.degrees(x / rm)
        lon = self.lon0 + math.degrees(y / (rn * math.cos(math.radians(self.lat0))))
        if not -90.0 <= lat <= 90.0:
            raise ValueError(f"local point ({x:g}, {y:g}) m lies beyond a pole")
        return lat, (lon if -180.0 <= lon <= 180.0 else (lon + 180.0) % 360.0 - 180.0)


# -- reading ---------------------------------------------------------------------------------

class _Doc:
    """Typed access to a JSON document with errors naming ``where`` and the field path."""

    def __init__(self, where: str):
        self.where = where

    def fail(self, path: str, msg: str):
        raise CaseError(f"{self.where}: {path}: {msg}")

    def obj(self, d: dict, key: str, path: str, required: bool = True):
        v = d.get(key)
        if v is None:
            if required:
                self.fail(f"{path}.{key}" if path else key, "missing")
            return None
        if not isinstance(v, dict):
            self.fail(f"{path}.{key}" if path else key,
                      f"expected an object, got {type(v).__name__}")
        return v

    def num(self, d: dict, key: str, path: str, required: bool = False, low=None,
            high=None, low_open: bool = False):
        p = f"{path}.{key}"
        v = d.get(key)
        if v is None:
            if required:
                self.fail(p, "missing")
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(p, f"expected a number, got {v!r}")
        v = float(v)
        if (low is not None and (v < low or (low_open and v == low))) or (
                high is not None and v > high):
            lo = "(" if low_open else "["
            self.fail(p, f"{v:g} outside {lo}{'-inf' if low is None else f'{low:g}'}, "
                         f"{'inf' if high is None else f'{high:g}'}]")
        return v

    def position(self, d: dict, path: str) -> tuple[float, float]:
        lat = self.num(d, "lat", path, required=True, low=-90.0, high=90.0)
        lon = self.num(d, "lon", path, required=True, low=-180.0, high=180.0)
        return lat, lon


@dataclass
class _Ship:
    start: tuple            # (lat, lon)
    points: list            # waypoint positions (lat, lon)
    legs: list              # speed [m/s] of the leg into each waypoint (None: not given)
    sog: float | None       # m/s
    cog: float | None       # deg
    heading: float | None   # deg
    static: dict
    init_delay: float
    path: str


def _ship(doc: _Doc, d: Any, path: str) -> _Ship:
    if not isinstance(d, dict):
        doc.fail(path, f"expected an object, got {type(d).__name__}")
    init = doc.obj(d, "initial", path, required=False) or {}
    ip = f"{path}.initial"
    wps = d.get("waypoints")
    if wps is not None and not isinstance(wps, list):
        doc.fail(f"{path}.waypoints", f"expected a list, got {type(wps).__name__}")
    points, legs = [], []
    for i, w in enumerate(wps or []):
        wp = f"{path}.waypoints[{i}]"
        if not isinstance(w, dict):
            doc.fail(wp, f"expected an object, got {type(w).__name__}")
        points.append(doc.position(doc.obj(w, "position", wp), f"{wp}.position"))
        leg = doc.obj(w, "leg", wp, required=False) or {}
        sog = None
        data = doc.obj(leg, "data", f"{wp}.leg", required=False) or {}
        dsog = doc.obj(data, "sog", f"{wp}.leg.data", required=False)
        if dsog is not None:
            sog = doc.num(dsog, "value", f"{wp}.leg.data.sog", low=0.0)
        if sog is None:
            sog = doc.num(leg, "sog", f"{wp}.leg", low=0.0)
        legs.append(None if sog is None else sog * KNOT)
    pos = doc.obj(init, "position", ip, required=False)
    if pos is not None:
        start = doc.position(pos, f"{ip}.position")
    elif points:
        start = points[0]
    else:
        doc.fail(f"{ip}.position", "missing (and no waypoints)")
    sog = doc.num(init, "sog", ip, low=0.0)
    static = doc.obj(d, "static", path)
    sid = static.get("id")
    if isinstance(sid, bool) or not isinstance(sid, int) or sid < 0:
        doc.fail(f"{path}.static.id", "missing" if sid is None
                 else f"expected a non-negative integer, got {sid!r}")
    dims = doc.obj(static, "dimensions", f"{path}.static", required=False) or {}
    for k in ("length", "width", "a", "b", "c", "d"):
        doc.num(dims, k, f"{path}.static.dimensions", low=0.0, low_open=True)
    delay = doc.num(static, "initDelay", f"{path}.static", low=0.0) or 0.0
    return _Ship(start=start, points=points, legs=legs,
                 sog=None if sog is None else sog * KNOT,
                 cog=doc.num(init, "cog", ip, low=0.0, high=360.0),
                 heading=doc.num(init, "heading", ip, low=0.0, high=360.0),
                 static=static, init_delay=delay, path=path)


def _bearing(a, b) -> float:
    """Course [deg, 0..360) from local point ``a`` to ``b``."""
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 360.0


def _route(doc: _Doc, ship: _Ship, frame: FlatEarth):
    """Local start and route points (start first) with the speed of each leg [m/s]."""
    start = frame.to_local(*ship.start)
    pts = [frame.to_local(*p) for p in ship.points]
    speeds = list(ship.legs)
    if pts and math.dist(pts[0], start) <= _SAME_POINT:
        pts, speeds = pts[1:], speeds[1:]
        first = 1
    else:
        first = 0
    route, out = [start], []
    fallback = ship.sog
    for j, (p, v) in enumerate(zip(pts, speeds)):
        if math.dist(p, route[-1]) <= _SAME_POINT:
            continue  # a repeated waypoint adds nothing
        if v is None:
            v = fallback
        if v is None:
            doc.fail(f"{ship.path}.waypoints[{j + first}].leg.sog",
                     "missing (and no initial.sog to fall back on)")
        route.append(p)
        out.append(v)
        fallback = v
    return start, route, out


def _dimensions(ship: _Ship) -> tuple[float | None, float | None]:
    dims = ship.static.get("dimensions") or {}
    length, width = dims.get("length"), dims.get("width")
    if length is None and dims.get("a") is not None and dims.get("b") is not None:
        length = dims["a"] + dims["b"]
    if width is None and dims.get("c") is not None and dims.get("d") is not None:
        width = dims["c"] + dims["d"]
    return (None if length is None else float(length)), (None if width is None
                                                          else float(width))


def _static_params(ship: _Ship) -> dict:
    keep = ("id", "mmsi", "imo", "name", "shipType", "dimensions", "initDelay")
    return {k: ship.static[k] for k in keep if k in ship.static}


def load_json(source, where: str | None = None) -> tuple[dict, str, str]:
    """``(document, where, stem)`` of a JSON file path or an already parsed dict."""
    if isinstance(source, dict):
        return source, where or "traffic situation", "situation"
    p = Path(source)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise CaseError(f"{p}: cannot read: {e.strerror}") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise CaseError(f"{p}: line {e.lineno} column {e.colno}: {e.msg}") from None
    return doc, where or p.name, p.stem


def read_traffic_situation(source, *, suite: str = "maritime-schema",
                           case_id: str | None = None, origin: tuple | None = None,
                           where: str | None = None) -> Case:
    """A geometric :class:`Case` from a maritime-schema traffic situation (file path or dict).

    ``origin``: (lat, lon) [deg] of the local (0, 0); None: the own ship's start. See the
    module docstring for what is read; :class:`CaseError` names the file and field of
    anything that breaks the schema.
    """
    data, where, stem = load_json(source, where)
    doc = _Doc(where)
    if not isinstance(data, dict):
        doc.fail("(top level)", f"expected an object, got {type(data).__name__}")
    for key in ("version", "schemaVersion", "title", "description"):
        if data.get(key) is not None and not isinstance(data[key], str):
            doc.fail(key, f"expected a string, got {data[key]!r}")
    own = _ship(doc, doc.obj(data, "ownShip", ""), "ownShip")
    tl = data.get("targetShips", [])
    if tl is None:
        tl = []
    if not isinstance(tl, list):
        doc.fail("targetShips", f"expected a list, got {type(tl).__name__}")
    targets = [_ship(doc, t, f"targetShips[{i}]") for i, t in enumerate(tl)]
    try:
        frame = FlatEarth(*(origin if origin is not None else own.start))
    except (TypeError, ValueError) as e:
        raise CaseError(f"{where}: origin: {e}") from None

    start, route, speeds = _route(doc, own, frame)
    if own.cog is not None:
        course = own.cog
    elif own.heading is not None:
        course = own.heading
    elif len(route) > 1:
        course = _bearing(route[0], route[1])
    else:
        course = 0.0
    speed = own.sog if own.sog is not None else (speeds[0] if speeds else None)
    if speed is not None and not 0.0 < speed <= 50.0:
        doc.fail("ownShip.initial.sog", f"{speed / KNOT:g} kn: the own ship needs a speed in "
                                        "(0, 97] kn")
    ospec = OwnSpec(x=start[0], y=start[1], course=course % 360.0, speed=speed,
                    path=tuple(route) if len(route) > 1 else None)

    tspecs, tparams = [], []
    for i, t in enumerate(targets):
        length, width = _dimensions(t)
        size = {}
        if length is not None:
            size["length"] = length
        if width is not None:
            size["beam"] = width
        name = str(t.static.get("name") or f"target_{i + 1}")
        tstart, troute, tspeeds = _route(doc, t, frame)
        if len(troute) == 1:  # no legs: constant velocity from the initial state
            c = t.cog if t.cog is not None else t.heading
            if c is None:
                doc.fail(f"{t.path}.initial.cog", "missing (and no waypoints to follow)")
            if t.sog is None:
                doc.fail(f"{t.path}.initial.sog", "missing (and no waypoints to follow)")
            spec = TargetSpec(course=c % 360.0, speed=t.sog, x=tstart[0], y=tstart[1],
                              name=name, **size)
            kind = "constant velocity (initial state)"
        else:
            times = [t.init_delay]
            for j, v in enumerate(tspeeds):
                if v <= 0.0:
                    doc.fail(f"{t.path}.waypoints: leg {j + 1}",
                             "speed 0 on a leg of non-zero length (no time to sail it in)")
                times.append(times[-1] + math.dist(troute[j], troute[j + 1]) / v)
            spec = TargetSpec(track=tuple((tt, p[0], p[1]) for tt, p in zip(times, troute)),
                              name=name, **size)
            kind = "timed track"
        tspecs.append(spec)
        tparams.append({"static": _static_params(t), "reading": kind,
                        "navStatus": (tl[i].get("initial") or {}).get("navStatus")})

    title = data.get("title") or stem
    case = Case(
        suite=suite, id=case_id or stem, source=f"maritime-schema traffic situation {where}",
        description=str(data.get("description") or title), collision_course=False,
        expected_manoeuvre="none", own=ospec, targets=tuple(tspecs),
        params={"format": "maritime-schema",
                "version": data.get("version") or data.get("schemaVersion"),
                "trafficgenVersion": data.get("trafficgenVersion"), "title": title,
                "origin": {"lat": frame.lat0, "lon": frame.lon0},
                "projection": "flat-Earth tangent plane (Fossen 2021)",
                "own": {"static": _static_params(own)}, "targets": tparams})
    check_case(case, f"{where} -> case {case.key}")
    return case


# -- writing ---------------------------------------------------------------------------------

def _world_of(case_or_world, heading: float, seed: int):
    from colav.world.world import World

    if isinstance(case_or_world, World):
        return case_or_world
    case = case_or_world
    if not isinstance(case, Case):
        raise TypeError(f"expected a Case or a World, got {type(case).__name__}")
    if case.scenario is not None:  # a registered scenario: its world after reset(seed)
        from colav.suites import make_case_env

        env = make_case_env(case, heading)
        try:
            env.reset(seed=seed)
            return env.world
        finally:
            env.close()
    from colav.envs.colav_env import EnvConfig
    from colav.suites.scenario import CaseScenario

    return CaseScenario.of(case, heading=heading).build(np.random.default_rng(seed),
                                                        EnvConfig())


def _pos(frame: FlatEarth, p) -> dict:
    lat, lon = frame.to_latlon(float(p[0]), float(p[1]))
    return {"lat": lat, "lon": lon}


def _wp(frame: FlatEarth, p, speed: float | None) -> dict:
    w = {"position": _pos(frame, p)}
    if speed is not None:
        w["leg"] = {"sog": speed / KNOT}
    return w


def _deg(rad: float) -> float:
    return math.degrees(rad) % 360.0


def traffic_situation_dict(case_or_world, *, origin: tuple | None = None,
                           title: str | None = None, description: str | None = None,
                           heading: float = 0.0, seed: int = 0) -> dict:
    """The maritime-schema document of a case (its world at t = 0) or of a built World.

    ``origin``: (lat, lon) [deg] of the local (0, 0) (default: the case's ``params["origin"]``,
    else :data:`DEFAULT_ORIGIN`); ``heading``, ``seed``: the scene rotation and the reset seed
    (scenario cases) of the world written.
    """
    case = case_or_world if isinstance(case_or_world, Case) else None
    if origin is None and case is not None and isinstance(case.params.get("origin"), dict):
        origin = (case.params["origin"]["lat"], case.params["origin"]["lon"])
    frame = FlatEarth(*(origin or DEFAULT_ORIGIN))
    world = _world_of(case_or_world, heading, seed)
    key = case.key if case is not None else "world"
    if len(world.circles) or len(world.polygons):
        warnings.warn(f"{key}: maritime-schema has no static obstacles; the circles and "
                      "polygons are not written", stacklevel=2)
    own = world.own
    u = math.hypot(own.u, own.v)
    cog = own.psi + math.atan2(own.v, own.u) if u > 0 else own.psi
    wps = [_wp(frame, p, u) for p in world.path.waypoints]
    if math.dist(world.path.waypoints[0], (own.x, own.y)) > _SAME_POINT:
        wps.insert(0, _wp(frame, (own.x, own.y), None))
    else:
        wps[0].pop("leg", None)
    own_doc = {
        "initial": {"position": _pos(frame, (own.x, own.y)), "sog": u / KNOT,
                    "cog": _deg(cog), "heading": _deg(own.psi),
                    "navStatus": "Under way using engine"},
        "waypoints": wps,
        "static": {"id": 1, "name": "own ship",
                   "dimensions": {"length": float(world.hull_length),
                                  "width": float(world.hull_beam)}},
    }
    ships = world.ships
    ships.set_time(0.0)
    tdocs = []
    for k in range(len(ships)):
        name = None
        if case is not None and k < len(case.targets) and case.targets[k].name:
            name = case.targets[k].name
        static = {"id": k + 2, "name": name or f"target_{k + 1}",
                  "dimensions": {"length": float(ships.lengths[k]),
                                 "width": float(ships.beams[k])}}
        tr = ships.tracks[k]
        if tr is None:
            p0 = ships.p0[k]
            v = ships.v0[k]
            speed = float(np.hypot(*v))
            course = _deg(float(ships.course0[k]))
            init = {"position": _pos(frame, p0), "sog": speed / KNOT, "cog": course,
                    "heading": course, "navStatus": "Under way using engine"}
            wp = [{"position": _pos(frame, p0)}]  # no leg: constant velocity from initial
        else:
            times, xy = np.asarray(tr[0], float), np.asarray(tr[1], float)
            if times[0] < 0.0:  # start the route at its position at t = 0
                keep = times > 0.0
                xy = np.vstack([ships.position[k], xy[keep]])
                times = np.concatenate([[0.0], times[keep]])
            seg = np.diff(xy, axis=0)
            dist = np.hypot(seg[:, 0], seg[:, 1])
            for j in np.flatnonzero(dist <= _SAME_POINT):
                raise CaseError(f"{key}: target {k} track: stop between t = {times[j]:g} s and "
                                f"{times[j + 1]:g} s; maritime-schema waypoints carry no "
                                "times, so a ship cannot wait at a waypoint")
            speeds = dist / np.diff(times)
            if times[0] > 0.0:
                static["initDelay"] = float(times[0])
            course = _deg(math.atan2(seg[0, 1], seg[0, 0]))
            init = {"position": _pos(frame, xy[0]), "sog": float(speeds[0]) / KNOT,
                    "cog": course, "heading": course, "navStatus": "Under way using engine"}
            wp = [{"position": _pos(frame, xy[0])}]
            wp += [_wp(frame, p, float(s)) for p, s in zip(xy[1:], speeds)]
        tdocs.append({"initial": init, "waypoints": wp, "static": static})
    return {"version": SCHEMA_VERSION,
            "title": title or (case.id if case is not None else "colav world"),
            "description": description or (case.description if case is not None else ""),
            "ownShip": own_doc, "targetShips": tdocs}


def write_traffic_situation(case_or_world, path, **options) -> Path:
    """Write :func:`traffic_situation_dict` (same options) to ``path`` as JSON."""
    doc = traffic_situation_dict(case_or_world, **options)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return p


__all__ = ["DEFAULT_ORIGIN", "KNOT", "SCHEMA_VERSION", "FlatEarth", "load_json",
           "read_traffic_situation", "traffic_situation_dict", "write_traffic_situation"]
