r"""Benchmark cases as data: the own ship, the target ships and where each case comes from.

A suite is a JSON data file (``colav/suites/data/<suite>.json``) read by :func:`load_suite_file`
into :class:`Case` objects, never Python code per case. Frame and units everywhere: x north,
y east [m]; courses and headings in degrees clockwise from north; speeds in m/s; times in s.

A case is one of two kinds:

* **geometric**: an own ship (:class:`OwnSpec`) and target ships (:class:`TargetSpec`), run by
  :class:`colav.suites.scenario.CaseScenario`. A target is placed in one of three ways:

  - ``meet_time`` (the standard sets): on a collision course, at the own ship's no-action
    position after ``meet_time`` seconds (plus an optional ``cpa_offset`` across the target's
    track). The scenario scales every ``meet_time`` of a case by one factor so that the nearest
    target starts just outside the sensor range (``CaseConfig.start_range``), keeping every
    bearing, aspect and speed ratio of the source;
  - ``x``, ``y``: an explicit start position (imported scenarios), constant course and speed;
  - ``track``: timed waypoints ``[[t, x, y], ...]`` (AIS replays, routes of imported files).

* **scenario**: a registered colav scenario with options (``scenario``, ``scenario_options``):
  the thesis encounters, the coastal areas and the AIS replays, run as the env ids run them.

Bad data gets a :class:`CaseError` naming the file, the case and the field.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from colav.config import ConfigError

MANOEUVRES = ("starboard", "stand-on", "starboard-or-slow", "either", "none")
"""Values of :attr:`Case.expected_manoeuvre`: what a compliant own ship does first
("either": either side is lawful, e.g. overtaking; "none": no COLREG duty, e.g. no risk)."""


class CaseError(ConfigError):
    """A suite file or case breaks the case format (the message names file, case and field)."""


@dataclass(frozen=True)
class OwnSpec:
    """The own ship's start and reference path."""

    x: float = 0.0
    """Start north [m]. Source: the case file."""
    y: float = 0.0
    """Start east [m]. Source: the case file."""
    course: float = 0.0
    """Start heading and course [deg], clockwise from north. Source: the case file."""
    speed: float | None = None
    """Start surge speed [m/s]; None: the vessel model's full-thrust speed (10 m/s), which the
    ``meet_time`` targets are placed for. Source: the case file."""
    path: tuple | None = None
    """Reference path waypoints ``((x, y), ...)`` [m]; None: straight along ``course`` from the
    start, ``after_meeting`` past the latest meeting point. Source: the case file."""
    after_meeting: float = 2000.0
    """Length of the straight default path beyond the latest meeting point [m]. Source: colav
    choice (as the thesis encounters)."""


@dataclass(frozen=True)
class TargetSpec:
    """One target ship: placed by ``meet_time``, by ``x, y`` or by a timed ``track``."""

    course: float = 0.0
    """Course over ground [deg], clockwise from north (ignored with ``track``). Source: the
    case file."""
    speed: float | None = None
    """Speed over ground [m/s]; with ``meet_time`` it may be omitted when ``speed_ratio`` is
    given. Source: the case file."""
    speed_ratio: float | None = None
    """Speed as a multiple of the own ship's start speed [-] (the Imazu and DNV ``k``). Source:
    the case file."""
    meet_time: float | None = None
    """Time at which the no-action tracks meet [s] (before scaling, see the module docstring).
    Source: the case file."""
    cpa_offset: float = 0.0
    """The target passes this far to the starboard side of the meeting point, measured across
    its own track [m] (0: exact collision course). Source: the case file."""
    x: float | None = None
    """Explicit start north [m]. Source: the case file."""
    y: float | None = None
    """Explicit start east [m]. Source: the case file."""
    track: tuple | None = None
    """Timed waypoints ``((t, x, y), ...)`` [s, m, m], times increasing. Source: the case
    file."""
    length: float = 100.0
    """Hull length [m]. Source: the case file (default: colav choice, a 100 m coaster)."""
    beam: float = 16.0
    """Hull beam [m]. Source: the case file (default: L/B 6.25 as the thesis targets)."""
    name: str = ""
    """Label [-]. Source: the case file."""
    role: str = ""
    """The own ship's expected COLREG role towards this target (a
    :mod:`colav.colregs.encounters` situation name, or empty). Source: the case file."""

    @property
    def placement(self) -> str:
        """``"meet"``, ``"position"`` or ``"track"``."""
        if self.track is not None:
            return "track"
        return "meet" if self.meet_time is not None else "position"


@dataclass(frozen=True)
class Case:
    """One benchmark case (see the module docstring)."""

    suite: str
    """Suite name [-]."""
    id: str
    """Case id, unique in its suite (e.g. ``"imazu-05"``) [-]."""
    source: str
    """Where the case comes from (a public citation) [-]."""
    description: str = ""
    """One line on the situation [-]."""
    expected: str = ""
    """The expected COLREG behaviour of the own ship, in words [-]."""
    expected_manoeuvre: str = "none"
    """The compliant first action, one of :data:`MANOEUVRES` [-]."""
    collision_course: bool = True
    """The source places the case on a collision course under no action [-]."""
    own: OwnSpec = field(default_factory=OwnSpec)
    """The own ship [-]."""
    targets: tuple = ()
    """The target ships, :class:`TargetSpec` [-]."""
    circles: tuple = ()
    """Static circular obstacles ``((x, y, radius), ...)`` [m] [-]."""
    polygons: tuple = ()
    """Static polygon obstacles (land, islands), each ``((x, y), ...)`` [m] [-]."""
    synthetic_traffic: bool = True
    """The traffic is modelled, not recorded [-]."""
    scenario: str | None = None
    """A registered scenario name run instead of the geometry (scenario cases) [-]."""
    scenario_options: dict = field(default_factory=dict)
    """Options of ``scenario`` [-]."""
    max_steps: int | None = None
    """Step limit [-]; None: derived from the geometry (geometric cases) or the scenario's."""
    params: dict = field(default_factory=dict)
    """Source parameters of the case (e.g. the generator's draws), recorded with every
    episode [-]."""

    @property
    def key(self) -> str:
        """``"suite/id"``."""
        return f"{self.suite}/{self.id}"

    def to_dict(self) -> dict:
        """Plain JSON-able dict (the file format; defaults included)."""
        d = asdict(self)
        d["targets"] = [asdict(t) for t in self.targets]
        return _untuple(d)


def _untuple(v):
    if isinstance(v, dict):
        return {k: _untuple(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_untuple(x) for x in v]
    return v


def _tuple(v):
    if isinstance(v, (list, tuple)):
        return tuple(_tuple(x) for x in v)
    return v


_NUMBER = (int, float)


def _spec(cls, data: Any, where: str):
    if not isinstance(data, dict):
        raise CaseError(f"{where}: expected an object, got {type(data).__name__}")
    names = {f.name: f for f in fields(cls)}
    bad = sorted(set(data) - set(names))
    if bad:
        raise CaseError(f"{where}: unknown field(s) {', '.join(map(repr, bad))}; valid fields: "
                        f"{', '.join(names)}")
    out = {}
    for k, v in data.items():
        default = names[k].default
        if isinstance(default, float) or k in ("speed", "speed_ratio", "meet_time", "x", "y"):
            if v is not None and (isinstance(v, bool) or not isinstance(v, _NUMBER)
                                  or not math.isfinite(v)):
                raise CaseError(f"{where}.{k}: expected a finite number, got {v!r}")
            out[k] = None if v is None else float(v)
        elif k in ("path", "track"):
            out[k] = None if v is None else _points(v, 2 if k == "path" else 3, f"{where}.{k}")
        else:
            out[k] = v
    return cls(**out)


def _points(v, width: int, where: str, least: int = 2) -> tuple:
    if not isinstance(v, (list, tuple)) or len(v) < least:
        raise CaseError(f"{where}: expected a list of at least {least} points")
    pts = []
    for i, p in enumerate(v):
        if (not isinstance(p, (list, tuple)) or len(p) != width
                or not all(isinstance(c, _NUMBER) and not isinstance(c, bool)
                           and math.isfinite(c) for c in p)):
            raise CaseError(f"{where}[{i}]: expected {width} finite numbers, got {p!r}")
        pts.append(tuple(float(c) for c in p))
    return tuple(pts)


def case_from_dict(data: Any, suite: str | None = None, where: str = "case") -> Case:
    """A :class:`Case` from its dict form (``suite`` fills a missing ``suite`` field);
    :class:`CaseError` naming ``where`` and the field for anything wrong."""
    if not isinstance(data, dict):
        raise CaseError(f"{where}: expected an object, got {type(data).__name__}")
    data = dict(data)
    if suite is not None:
        data.setdefault("suite", suite)
    names = [f.name for f in fields(Case)]
    bad = sorted(set(data) - set(names))
    if bad:
        raise CaseError(f"{where}: unknown field(s) {', '.join(map(repr, bad))}; valid fields: "
                        f"{', '.join(names)}")
    for req in ("suite", "id", "source"):
        if not isinstance(data.get(req), str) or not data[req]:
            raise CaseError(f"{where}.{req}: required, a non-empty string")
    where = f"{where} ({data['id']})"
    data["own"] = _spec(OwnSpec, data.get("own", {}), f"{where}.own")
    tg = data.get("targets", [])
    if not isinstance(tg, (list, tuple)):
        raise CaseError(f"{where}.targets: expected a list")
    data["targets"] = tuple(_spec(TargetSpec, t, f"{where}.targets[{i}]")
                            for i, t in enumerate(tg))
    circ = data.get("circles", ())
    data["circles"] = _points(circ, 3, f"{where}.circles", least=0) if circ else ()
    polys = data.get("polygons", ())
    if not isinstance(polys, (list, tuple)):
        raise CaseError(f"{where}.polygons: expected a list of polygons")
    data["polygons"] = tuple(_points(q, 2, f"{where}.polygons[{i}]", least=3)
                             for i, q in enumerate(polys))
    for key in ("scenario_options", "params"):
        if not isinstance(data.get(key, {}), dict):
            raise CaseError(f"{where}.{key}: expected an object")
    case = Case(**data)
    check_case(case, where)
    return case


def check_case(case: Case, where: str | None = None) -> None:
    """:class:`CaseError` if ``case`` cannot be run (naming ``where`` and the field)."""
    w = where or case.key
    if case.expected_manoeuvre not in MANOEUVRES:
        raise CaseError(f"{w}.expected_manoeuvre: {case.expected_manoeuvre!r} is not one of "
                        f"{', '.join(MANOEUVRES)}")
    if case.scenario is not None:
        if case.targets:
            raise CaseError(f"{w}: a scenario case has no targets (the scenario places them)")
        return
    if case.own.speed is not None and not 0.0 < case.own.speed <= 50.0:
        raise CaseError(f"{w}.own.speed: {case.own.speed} outside (0, 50] m/s")
    for i, t in enumerate(case.targets):
        tw = f"{w}.targets[{i}]"
        kinds = [t.meet_time is not None, t.x is not None or t.y is not None,
                 t.track is not None]
        if sum(kinds) != 1:
            raise CaseError(f"{tw}: give exactly one of meet_time, (x, y) or track")
        if kinds[1] and (t.x is None or t.y is None):
            raise CaseError(f"{tw}: x and y go together")
        if t.meet_time is not None and not t.meet_time > 0.0:
            raise CaseError(f"{tw}.meet_time: must be > 0 s, got {t.meet_time}")
        if t.track is None and t.speed is None and t.speed_ratio is None:
            raise CaseError(f"{tw}: give speed or speed_ratio")
        if t.speed is not None and t.speed_ratio is not None:
            raise CaseError(f"{tw}: give speed or speed_ratio, not both")
        for name in ("speed", "speed_ratio"):
            v = getattr(t, name)
            if v is not None and not 0.0 <= v <= 50.0:
                raise CaseError(f"{tw}.{name}: {v} outside [0, 50]")
        if not (t.length > 0 and t.beam > 0):
            raise CaseError(f"{tw}: length and beam must be positive")
        if t.track is not None:
            times = [p[0] for p in t.track]
            if any(b <= a for a, b in zip(times, times[1:])):
                raise CaseError(f"{tw}.track: times must increase")
    if case.max_steps is not None and (not isinstance(case.max_steps, int)
                                       or case.max_steps < 1):
        raise CaseError(f"{w}.max_steps: a positive integer or null")


@dataclass(frozen=True)
class SuiteFile:
    """A suite's data file: its cases and what the file says about them."""

    name: str
    source: str
    licence: str
    notes: str
    cases: tuple
    path: Path | None = None


def load_suite_file(path) -> SuiteFile:
    """Read a suite JSON file: ``{"suite", "source", "licence", "notes", "cases": [...]}``.
    Errors name the file and the case/field (a JSON syntax error its line and column)."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except json.JSONDecodeError as e:
        raise CaseError(f"{p}: line {e.lineno} column {e.colno}: {e.msg}") from None
    if not isinstance(data, dict) or not isinstance(data.get("cases"), list):
        raise CaseError(f"{p}: expected an object with a 'cases' list")
    name = data.get("suite")
    if not isinstance(name, str) or not name:
        raise CaseError(f"{p}: 'suite' (the suite name) is required")
    cases = tuple(case_from_dict(c, name, f"{p.name}: cases[{i}]")
                  for i, c in enumerate(data["cases"]))
    ids = [c.id for c in cases]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise CaseError(f"{p}: duplicate case ids {dup}")
    return SuiteFile(name, str(data.get("source", "")), str(data.get("licence", "")),
                     str(data.get("notes", "")), cases, p)


def write_suite_file(path, name: str, cases, source: str = "", licence: str = "",
                     notes: str = "") -> Path:
    """Write ``cases`` as a suite file (:func:`load_suite_file` reads it back unchanged)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    doc = {"suite": name, "source": source, "licence": licence, "notes": notes,
           "cases": [c.to_dict() for c in cases]}
    p.write_text(json.dumps(doc, indent=1) + "\n")
    return p
