r"""CommonOcean XML scenarios into colav cases (a small reader, standard library only).

The format
    CommonOcean benchmark scenarios (Krasowski and Althoff, "CommonOcean: Composable
    Benchmarks for Motion Planning on Oceans", IEEE ITSC 2022), XSD version ``2022a``
    (``commonocean/common/XML_commonOcean_XSD.xsd`` in https://github.com/Maionepy/CommonOceanIO).
    The official reader ``commonocean-io`` pins an old numpy and its rule checker is GPL, so
    colav reads the XML itself with :mod:`xml.etree.ElementTree`, written against that XSD:

    * root ``commonRoad`` (as the XSD names it; the published example files use
      ``commonOcean``, also read) with ``timeStepSize`` [s] and ``benchmarkID``;
    * ``staticObstacle`` (``type``, ``shape``, ``initialState``): the shape (``rectangle``,
      ``circle``, ``polygon``) is given in the obstacle's frame and placed by its initial
      position and orientation -> colav circles and polygons (``environmentObstacle`` shapes,
      already in the scenario frame, likewise);
    * ``dynamicObstacle`` (``type``, ``shape``, ``initialState``, ``trajectory``): the initial
      state (time step 0) and every trajectory ``state`` (integer ``time`` step ``k`` ->
      ``k * timeStepSize`` seconds, ``position/point``) -> a timed track; the shape's length and
      width -> the hull (an ``occupancySet`` is not read);
    * ``planningProblem``: ``initialState`` (``position/point``, ``orientation``,
      ``velocity``) -> the own ship's start, course and speed; the centres of the
      ``waypoint`` regions and of the first ``goalState`` position region (rectangle, circle,
      polygon or water reference) -> the own ship's path; the goal's time interval is kept in
      ``params`` (seconds);
    * ``water`` / ``waters`` (navigable water areas, not obstacles) are counted, not read.

Frame
    CommonOcean, as CommonRoad, is a right-handed plane: x east, y north [m], orientation
    counter-clockwise from +x [rad] (CommonOceanIO's ``scenarios/OCEAN_test_encounter.xml``:
    a ship at orientation 1.5707963 moves along +y). colav: ``x_colav = y``, ``y_colav = x``,
    ``course = 90 deg - orientation``. Values given as an interval are read at its midpoint
    (noted in ``params``).

Errors name the file and the element, e.g. ``dynamicObstacle[id=4]/trajectory/state[2]/time:
missing``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

from colav.suites.cases import Case, CaseError, OwnSpec, TargetSpec, check_case

ROOTS = ("commonRoad", "commonOcean")
"""Accepted root element names (the XSD's and the published files')."""


class _Reader:
    def __init__(self, where: str):
        self.where = where
        self.intervals: list[str] = []

    def fail(self, path: str, msg: str):
        raise CaseError(f"{self.where}: {path}: {msg}")

    def child(self, el, tag: str, path: str, required: bool = True):
        c = el.find(tag)
        if c is None and required:
            self.fail(f"{path}/{tag}", "missing")
        return c

    def number(self, el, path: str) -> float:
        text = (el.text or "").strip()
        try:
            v = float(text)
        except ValueError:
            self.fail(path, f"expected a decimal number, got {text!r}")
        if not math.isfinite(v):
            self.fail(path, f"expected a finite number, got {text!r}")
        return v

    def decimal(self, el, tag: str, path: str, required: bool = True):
        c = self.child(el, tag, path, required)
        return None if c is None else self.number(c, f"{path}/{tag}")

    def exact_or_interval(self, el, tag: str, path: str, required: bool = True):
        """``<tag><exact/></tag>`` or its ``intervalStart``/``intervalEnd`` midpoint."""
        c = self.child(el, tag, path, required)
        if c is None:
            return None
        p = f"{path}/{tag}"
        if c.find("exact") is not None:
            return self.decimal(c, "exact", p)
        if c.find("intervalStart") is not None or c.find("intervalEnd") is not None:
            a = self.decimal(c, "intervalStart", p)
            b = self.decimal(c, "intervalEnd", p)
            if b < a:
                self.fail(p, f"intervalEnd {b:g} < intervalStart {a:g}")
            self.intervals.append(p)
            return 0.5 * (a + b)
        self.fail(f"{p}/exact", "missing (nor intervalStart/intervalEnd)")

    def time_step(self, el, path: str) -> int:
        t = self.child(el, "time", path)
        p = f"{path}/time"
        e = self.child(t, "exact", p)
        text = (e.text or "").strip()
        try:
            k = int(text)
        except ValueError:
            self.fail(f"{p}/exact", f"expected an integer time step, got {text!r}")
        if k < 0:
            self.fail(f"{p}/exact", f"time step {k} < 0")
        return k

    def point(self, el, path: str) -> tuple[float, float]:
        return self.decimal(el, "x", path), self.decimal(el, "y", path)

    def state_point(self, state, path: str) -> tuple[float, float]:
        pos = self.child(state, "position", path)
        pt = pos.find("point")
        if pt is None:
            self.fail(f"{path}/position/point", "missing (a region is not a vessel position)")
        return self.point(pt, f"{path}/position/point")

    def shapes(self, el, path: str, pos=(0.0, 0.0), theta: float = 0.0) -> list:
        """``[("circle", (x, y, r)) | ("polygon", [(x, y), ...])]`` in the scenario frame:
        the local shapes of ``el`` rotated by ``theta`` and moved to ``pos``."""
        c, s = math.cos(theta), math.sin(theta)

        def place(p):
            return (pos[0] + c * p[0] - s * p[1], pos[1] + s * p[0] + c * p[1])

        out = []
        for i, sh in enumerate(el):
            p = f"{path}/{sh.tag}[{i}]"
            if sh.tag == "rectangle":
                length = self.positive(sh, "length", p)
                width = self.positive(sh, "width", p)
                o = self.decimal(sh, "orientation", p, required=False) or 0.0
                ce = sh.find("center")
                cx, cy = self.point(ce, f"{p}/center") if ce is not None else (0.0, 0.0)
                co, so = math.cos(o), math.sin(o)
                corners = [(cx + co * a - so * b, cy + so * a + co * b)
                           for a, b in ((0.5 * length, 0.5 * width),
                                        (-0.5 * length, 0.5 * width),
                                        (-0.5 * length, -0.5 * width),
                                        (0.5 * length, -0.5 * width))]
                out.append(("polygon", [place(q) for q in corners], (length, width)))
            elif sh.tag == "circle":
                r = self.positive(sh, "radius", p)
                ce = sh.find("center")
                cx, cy = self.point(ce, f"{p}/center") if ce is not None else (0.0, 0.0)
                out.append(("circle", (*place((cx, cy)), r), (2 * r, 2 * r)))
            elif sh.tag == "polygon":
                pts = [self.point(q, f"{p}/point[{j}]") for j, q in enumerate(sh.findall("point"))]
                if len(pts) < 3:
                    self.fail(p, f"a polygon needs at least 3 points, got {len(pts)}")
                xs, ys = [q[0] for q in pts], [q[1] for q in pts]
                out.append(("polygon", [place(q) for q in pts],
                            (max(xs) - min(xs), max(ys) - min(ys))))
            else:
                self.fail(p, "unknown shape (rectangle, circle or polygon)")
        if not out:
            self.fail(path, "no rectangle, circle or polygon")
        return out

    def positive(self, el, tag: str, path: str) -> float:
        v = self.decimal(el, tag, path)
        if not v > 0:
            self.fail(f"{path}/{tag}", f"must be > 0, got {v:g}")
        return v


def _colav(p) -> tuple[float, float]:
    """CommonOcean (x east, y north) -> colav (x north, y east)."""
    return float(p[1]), float(p[0])


def _course(orientation: float) -> float:
    return (90.0 - math.degrees(orientation)) % 360.0


def _centroid(pts) -> tuple[float, float]:
    """Area centroid of a simple polygon (vertex mean if degenerate)."""
    a = cx = cy = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]):
        w = x0 * y1 - x1 * y0
        a += w
        cx += (x0 + x1) * w
        cy += (y0 + y1) * w
    if abs(a) < 1e-12:
        return sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts)
    return cx / (3 * a), cy / (3 * a)


def _region_centre(rd: _Reader, el, path: str, waters: dict):
    """Centre of a ``positionInterval`` region (scenario frame) or None if it has none."""
    if el is None:
        return None
    lanelets = el.findall("lanelet")
    if lanelets:
        ref = lanelets[0].get("ref")
        if ref not in waters:
            rd.fail(f"{path}/lanelet", f"ref={ref!r} names no water element")
        return waters[ref]
    kids = [k for k in el if k.tag in ("rectangle", "circle", "polygon")]
    if not kids:
        rd.fail(path, "no rectangle, circle, polygon or lanelet")
    wrap = ET.Element("shape")
    wrap.append(kids[0])
    kind, geo, _ = rd.shapes(wrap, path)[0]
    if kind == "circle":
        return geo[0], geo[1]
    if kids[0].tag == "rectangle":  # shapes() gives its corners; the centre is their mean
        return sum(q[0] for q in geo) / 4.0, sum(q[1] for q in geo) / 4.0
    return _centroid(geo)


def _waters(rd: _Reader, root) -> dict:
    """``{id: centre}`` of the water elements (their bounds' vertex centroid)."""
    out = {}
    for tag in ("water", "waters"):
        for i, w in enumerate(root.findall(tag)):
            p = f"{tag}[id={w.get('id')}]"
            bounds = []
            for side in ("leftBound", "rightBound"):
                b = rd.child(w, side, p)
                bounds.append([rd.point(q, f"{p}/{side}/point[{j}]")
                               for j, q in enumerate(b.findall("point"))])
            ring = bounds[0] + bounds[1][::-1]  # left bound out, right bound back
            if ring:
                out[w.get("id")] = _centroid(ring)
    return out


def read_commonocean_xml(path, *, planning_problem: int | None = None,
                         suite: str = "commonocean", case_id: str | None = None) -> Case:
    """A geometric :class:`Case` from a CommonOcean XML scenario (module docstring).

    ``planning_problem``: the id of the planning problem that becomes the own ship (default:
    the first). :class:`CaseError` names the file and the element of anything malformed.
    """
    p = Path(path)
    where = p.name
    try:
        root = ET.parse(p).getroot()
    except ET.ParseError as e:
        line, col = e.position
        raise CaseError(f"{p}: line {line} column {col}: not well-formed XML") from None
    except OSError as e:
        raise CaseError(f"{p}: cannot read: {e.strerror}") from None
    rd = _Reader(where)
    if root.tag not in ROOTS:
        rd.fail(root.tag, f"root element must be one of {', '.join(ROOTS)}")
    r = root.tag
    dt_text = root.get("timeStepSize")
    if dt_text is None:
        rd.fail(f"{r}@timeStepSize", "missing")
    try:
        dt = float(dt_text)
    except ValueError:
        rd.fail(f"{r}@timeStepSize", f"expected a decimal number, got {dt_text!r}")
    if not (math.isfinite(dt) and dt > 0):
        rd.fail(f"{r}@timeStepSize", f"must be > 0, got {dt_text!r}")
    version = root.get("commonRoadVersion") or root.get("commonOceanVersion")
    waters = _waters(rd, root)

    circles, polygons, static_types = [], [], {}
    for tag in ("staticObstacle", "environmentObstacle"):
        for el in root.findall(tag):
            sp = f"{tag}[id={el.get('id')}]"
            kind = rd.child(el, "type", sp).text
            if tag == "staticObstacle":
                ini = rd.child(el, "initialState", sp)
                ip = f"{sp}/initialState"
                pos = rd.state_point(ini, ip)
                theta = rd.exact_or_interval(ini, "orientation", ip)
            else:
                pos, theta = (0.0, 0.0), 0.0
            for k, geo, _ in rd.shapes(rd.child(el, "shape", sp), f"{sp}/shape", pos, theta):
                if k == "circle":
                    circles.append((*_colav(geo[:2]), geo[2]))
                else:
                    polygons.append(tuple(_colav(q) for q in geo))
            static_types[el.get("id")] = kind

    targets, dyn = [], {}
    for el in root.findall("dynamicObstacle"):
        sp = f"dynamicObstacle[id={el.get('id')}]"
        kind = (rd.child(el, "type", sp).text or "").strip()
        _, _, (length, width) = rd.shapes(rd.child(el, "shape", sp), f"{sp}/shape")[0]
        ini = rd.child(el, "initialState", sp)
        ip = f"{sp}/initialState"
        k0 = rd.time_step(ini, ip)
        states = [(k0, rd.state_point(ini, ip))]
        traj = el.find("trajectory")
        if traj is None:
            if el.find("occupancySet") is not None:
                rd.fail(f"{sp}/occupancySet", "not read: give the obstacle a trajectory")
            rd.fail(f"{sp}/trajectory", "missing")
        for i, st in enumerate(traj.findall("state")):
            stp = f"{sp}/trajectory/state[{i}]"
            states.append((rd.time_step(st, stp), rd.state_point(st, stp)))
            if states[-1][0] <= states[-2][0]:
                rd.fail(f"{stp}/time", f"time step {states[-1][0]} does not follow "
                                       f"{states[-2][0]}")
        if len(states) < 2:
            rd.fail(f"{sp}/trajectory/state", "missing (a trajectory needs a state)")
        track = tuple((k * dt, *_colav(q)) for k, q in states)
        targets.append(TargetSpec(track=track, length=length, beam=width,
                                  name=f"{kind or 'vessel'} {el.get('id')}"))
        dyn[el.get("id")] = kind

    problems = root.findall("planningProblem")
    if not problems:
        rd.fail(f"{r}/planningProblem", "missing")
    if planning_problem is None:
        pp = problems[0]
    else:
        pp = next((q for q in problems if q.get("id") == str(planning_problem)), None)
        if pp is None:
            rd.fail(f"planningProblem[id={planning_problem}]", "no such planning problem; ids: "
                    + ", ".join(str(q.get("id")) for q in problems))
    pp_path = f"planningProblem[id={pp.get('id')}]"
    ini = rd.child(pp, "initialState", pp_path)
    ip = f"{pp_path}/initialState"
    start = rd.state_point(ini, ip)
    theta = rd.exact_or_interval(ini, "orientation", ip)
    speed = rd.exact_or_interval(ini, "velocity", ip)
    goals = pp.findall("goalState")
    if not goals:
        rd.fail(f"{pp_path}/goalState", "missing")
    gp = f"{pp_path}/goalState[0]"
    gt = rd.child(goals[0], "time", gp)
    goal_time = [rd.decimal(gt, "intervalStart", f"{gp}/time") * dt,
                 rd.decimal(gt, "intervalEnd", f"{gp}/time") * dt]
    route = [start]
    for i, w in enumerate(pp.findall("waypoint")):
        c = _region_centre(rd, w.find("position"), f"{pp_path}/waypoint[{i}]/position", waters)
        if c is not None:
            route.append(c)
    goal = _region_centre(rd, goals[0].find("position"), f"{gp}/position", waters)
    if goal is not None:
        route.append(goal)
    pts = [_colav(route[0])]
    for q in route[1:]:
        if math.dist(_colav(q), pts[-1]) > 1e-6:
            pts.append(_colav(q))
    own = OwnSpec(x=pts[0][0], y=pts[0][1], course=_course(theta),
                  speed=speed if speed and speed > 0 else None,
                  path=tuple(pts) if len(pts) > 1 else None)

    bench = root.get("benchmarkID") or p.stem
    loc = root.find("location")
    location = {}
    if loc is not None:
        for tag in ("geoNameId", "gpsLatitude", "gpsLongitude"):
            e = loc.find(tag)
            if e is not None and e.text:
                location[tag] = e.text.strip()
    case = Case(
        suite=suite, id=case_id or bench,
        source=f"CommonOcean scenario {where} (benchmark {bench}; author "
               f"{root.get('author', '?')}, {root.get('affiliation', '?')}, source "
               f"{root.get('source', '?')})",
        description=f"CommonOcean {bench}: planning problem {pp.get('id')}, "
                    f"{len(targets)} dynamic obstacle(s), "
                    f"{len(circles) + len(polygons)} static shape(s)",
        expected_manoeuvre="none", collision_course=False, own=own, targets=tuple(targets),
        circles=tuple(circles), polygons=tuple(polygons),
        params={"format": "CommonOcean XML", "version": version, "time_step_size": dt,
                "benchmark_id": bench, "planning_problem": pp.get("id"),
                "goal_time_s": goal_time, "goal_states": len(goals),
                "own_speed_given": speed, "dynamic_obstacles": dyn,
                "static_obstacles": static_types, "waters": len(waters),
                "location": location, "interval_midpoints": rd.intervals})
    check_case(case, f"{where} -> case {case.key}")
    return case


__all__ = ["ROOTS", "read_commonocean_xml"]
