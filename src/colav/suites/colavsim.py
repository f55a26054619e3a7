r"""A small reader of colav-simulator scenario YAML files into :class:`~colav.suites.cases.Case`.

colav-simulator (NTNU TTO, MIT, https://github.com/NTNU-TTO/SFI-AutoShip-COLAV-simulator)
describes a scenario as a YAML file with a ``ship_list``. What this reader takes from it (the
field meanings are colav-simulator's, ``colav_simulator/core/ship.py`` and
``colav_simulator/core/guidances.py``):

* ``csog_state: [north, east, SOG, COG]`` [m, m, m/s, deg clockwise from north]: the ship's
  start, already colav's frame (x north, y east, courses clockwise);
* ``waypoints``: a 2 x N array, row 0 north and row 1 east [m];
* ``speed_plan``: one reference speed per waypoint [m/s]; the LOS guidance sails the leg from
  waypoint ``i`` at ``speed_plan[i]`` (missing: the ``csog_state`` SOG);
* ``model``: the ship model, whose hull size colav uses for the target (the sizes are
  colav-simulator's parameter classes in ``colav_simulator/core/models.py``: Telemetron
  8.45 x 2.71 m, R/V Gunnerus 31.25 x 9.6 m, CyberShip2 87.85 x 20.3 m, the kinematic
  ``csog`` model its ``length``/``width``, default 10 x 3 m, which is also what colav-simulator
  builds when ``model`` is absent);
* ``id``: ship 0 is the own ship (the list index where ``id`` is absent).

Conversion (colav choices):

* positions are taken relative to the own-ship start (the UTM offsets subtracted), so the own
  ship starts at (0, 0) on its ``csog_state`` course and SOG, and its reference path is its
  waypoints;
* a target ship with waypoints becomes a timed ``track``: it starts at its ``csog_state``
  position at t = 0 and sails its waypoint legs in turn at the leg speed. colav-simulator's
  LOS guidance steers it onto its first leg within seconds, so the **leg** course is the
  effective one, not the ``csog_state`` COG (they differ by up to 22.7 deg in the Imazu files);
  if the start is not the first waypoint the track runs straight from the start to the second
  waypoint (an approximation of the LOS approach). After its last waypoint it stops, as there;
* a target without waypoints keeps its ``csog_state`` course and SOG (constant velocity);
* the map (``map_data_files``, e.g. colav-simulator's non-public ``Trondelag.gdb`` map
  database) is not read: the case is open water, recorded in ``params``;
* the own ship is colav's own-ship model (CyberShip II x10, 12.55 m), not the YAML's model;
* ``collision_course`` is computed: the no-action CPA (own ship on its path at its SOG, the
  targets on their tracks, centre to centre) is below one own hull length (12.55 m).

pyyaml is needed (the ``suites`` extra, ``pip install -e ".[suites]"``); it is imported inside
:func:`read_colavsim_yaml`. Bad files raise :class:`~colav.suites.cases.CaseError` naming the
file and the field.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from colav.geometry import wrap_angle
from colav.suites.cases import Case, CaseError, OwnSpec, TargetSpec, check_case

OWN_HULL_LENGTH = 12.55
"""Own-ship hull length [m] of the no-action collision-course test. Source: colav's own ship
(:class:`colav.dynamics.cybership2.VesselConfig`, CyberShip II x10)."""

MODEL_SIZES = {
    "telemetron": (8.45, 2.71),
    "rvgunnerus": (31.25, 9.6),
    "cybership2": (1.255 * 70.0, 0.29 * 70.0),
    "csog": (10.0, 3.0),
}
"""Hull length and width [m] of colav-simulator's ship models. Source: colav-simulator
``colav_simulator/core/models.py`` (``TelemetronParams``, ``RVGunnerusParams``,
``CyberShip2Params``, ``KinematicCSOGParams`` defaults)."""


def _yaml():
    try:
        import yaml
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("reading colav-simulator YAML needs pyyaml: "
                          'pip install -e ".[suites]"') from None
    return yaml


def _numbers(v, n: int | None, where: str) -> list[float]:
    if (not isinstance(v, (list, tuple)) or (n is not None and len(v) != n)
            or not all(isinstance(c, (int, float)) and not isinstance(c, bool)
                       and math.isfinite(c) for c in v)):
        size = f"{n} " if n is not None else ""
        raise CaseError(f"{where}: expected a list of {size}finite numbers, got {v!r}")
    return [float(c) for c in v]


def _ship(s, i: int, where: str) -> dict:
    w = f"{where}: ship_list[{i}]"
    if not isinstance(s, dict):
        raise CaseError(f"{w}: expected a mapping, got {type(s).__name__}")
    if "csog_state" not in s:
        raise CaseError(f"{w}.csog_state: required ([north, east, SOG, COG])")
    csog = _numbers(s["csog_state"], 4, f"{w}.csog_state")
    if not 0.0 <= csog[2] <= 50.0:
        raise CaseError(f"{w}.csog_state[2]: SOG {csog[2]} outside [0, 50] m/s")
    wp = None
    if s.get("waypoints") is not None:
        rows = s["waypoints"]
        if not isinstance(rows, (list, tuple)) or len(rows) != 2:
            raise CaseError(f"{w}.waypoints: expected 2 rows (north, east), got {rows!r}")
        north = _numbers(rows[0], None, f"{w}.waypoints[0]")
        east = _numbers(rows[1], len(north), f"{w}.waypoints[1]")
        if len(north) < 2:
            raise CaseError(f"{w}.waypoints: at least 2 waypoints needed")
        wp = np.column_stack([north, east])
        if np.any(np.hypot(*np.diff(wp, axis=0).T) <= 0.0):
            raise CaseError(f"{w}.waypoints: two consecutive waypoints coincide")
    speeds = None
    if s.get("speed_plan") is not None:
        if wp is None:
            raise CaseError(f"{w}.speed_plan: given without waypoints")
        speeds = _numbers(s["speed_plan"], len(wp), f"{w}.speed_plan")
        if any(not 0.0 < v <= 50.0 for v in speeds[:-1]):
            raise CaseError(f"{w}.speed_plan: leg speeds must be in (0, 50] m/s, got {speeds}")
    elif wp is not None and not csog[2] > 0.0:
        raise CaseError(f"{w}.csog_state[2]: a ship with waypoints and no speed_plan needs "
                        "SOG > 0")
    model = s.get("model")
    if model is None:
        length, width, mname = *MODEL_SIZES["csog"], "csog"
    elif isinstance(model, dict) and len(model) == 1 and next(iter(model)) in MODEL_SIZES:
        mname = next(iter(model))
        length, width = MODEL_SIZES[mname]
        if mname == "csog" and isinstance(model["csog"], dict):
            length = model["csog"].get("length", length)
            width = model["csog"].get("width", width)
            _numbers([length, width], 2, f"{w}.model.csog (length, width)")
    else:
        raise CaseError(f"{w}.model: expected one of {', '.join(MODEL_SIZES)}, got {model!r}")
    if not (length > 0 and width > 0):
        raise CaseError(f"{w}.model: length and width must be positive")
    ident = s.get("id", i)
    if not isinstance(ident, int) or isinstance(ident, bool):
        raise CaseError(f"{w}.id: expected an integer, got {ident!r}")
    return {"id": ident, "csog": csog, "waypoints": wp, "speeds": speeds,
            "length": float(length), "width": float(width), "model": mname}


def _track(ship: dict, origin: np.ndarray) -> np.ndarray:
    """Timed track ``(t, x, y)`` rows of a ship with waypoints, relative to ``origin``."""
    start = np.array(ship["csog"][:2]) - origin
    wp = ship["waypoints"] - origin
    speeds = ship["speeds"] or [ship["csog"][2]] * len(wp)
    # off the first waypoint: straight from the start to the second one (see the module docs)
    pts = wp if np.hypot(*(wp[0] - start)) < 1e-6 else np.vstack([start, wp[1:]])
    t = [0.0]
    for a, b, v in zip(pts[:-1], pts[1:], speeds[:-1]):
        t.append(t[-1] + float(np.hypot(*(b - a))) / v)
    return np.column_stack([t, pts])


def _own_motion(path: np.ndarray, speed: float) -> np.ndarray:
    """The own ship's no-action motion: timed rows ``(t, x, y)`` along ``path`` at ``speed``."""
    seg = np.hypot(*np.diff(path, axis=0).T)
    return np.column_stack([np.concatenate([[0.0], np.cumsum(seg) / speed]), path])


def _at(track: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(t, track[:, 0], track[:, 1]),
                            np.interp(t, track[:, 0], track[:, 2])])


def piecewise_cpa(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """``(tcpa, dcpa)`` [s, m] of two piecewise-linear timed tracks ``(t, x, y)`` (each holds
    its end position outside its times), exact: the CPA of the linear relative motion between
    every pair of consecutive breakpoints of either track, from t = 0 to the later end (after
    which both hold still)."""
    times = np.unique(np.concatenate([[0.0], a[:, 0], b[:, 0]]))
    times = times[times >= 0.0]
    rel = _at(b, times) - _at(a, times)
    best_t, best_d = float(times[0]), float(np.hypot(*rel[0]))
    for k in range(len(times) - 1):
        dt = times[k + 1] - times[k]
        p, v = rel[k], (rel[k + 1] - rel[k]) / dt
        vv = float(v @ v)
        s = 0.0 if vv == 0.0 else min(max(-float(p @ v) / vv, 0.0), dt)
        d = float(np.hypot(*(p + v * s)))
        if d < best_d:
            best_t, best_d = float(times[k] + s), d
    return best_t, best_d


def read_colavsim_yaml(path, suite: str = "colavsim", case_id: str | None = None,
                       **fields) -> Case:
    """The :class:`Case` of one colav-simulator scenario file (see the module docstring).

    ``case_id`` defaults to the file's ``name`` (else its stem); ``fields`` (e.g. ``expected``,
    ``expected_manoeuvre``, ``source``) are set on the case. Raises
    :class:`~colav.suites.cases.CaseError` naming the file and the field.
    """
    yaml = _yaml()
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text())
    except OSError as e:
        raise CaseError(f"{p}: cannot read ({e})") from None
    except yaml.YAMLError as e:
        raise CaseError(f"{p}: not valid YAML ({e})") from None
    if not isinstance(data, dict):
        raise CaseError(f"{p}: expected a mapping at the top level, got {type(data).__name__}")
    ships = data.get("ship_list")
    if not isinstance(ships, list) or not ships:
        raise CaseError(f"{p}: ship_list: required, a non-empty list of ships")
    parsed = [_ship(s, i, str(p)) for i, s in enumerate(ships)]
    ids = [s["id"] for s in parsed]
    if len(set(ids)) != len(ids):
        raise CaseError(f"{p}: ship_list: duplicate ship ids {sorted(ids)}")
    if 0 not in ids:
        raise CaseError(f"{p}: ship_list: no ship with id 0 (the own ship)")
    own = parsed[ids.index(0)]
    origin = np.array(own["csog"][:2])
    own_speed = own["csog"][2]
    if not own_speed > 0.0:
        raise CaseError(f"{p}: ship_list[{ids.index(0)}].csog_state[2]: the own ship's SOG "
                        "must be > 0")
    own_path = None
    if own["waypoints"] is not None:
        own_path = own["waypoints"] - origin
        if np.hypot(*own_path[0]) > 1e-6:
            own_path = np.vstack([[0.0, 0.0], own_path])
    own_spec = OwnSpec(x=0.0, y=0.0, course=own["csog"][3] % 360.0, speed=own_speed,
                       path=None if own_path is None else tuple(map(tuple, own_path.tolist())))
    if own_path is None:
        c = math.radians(own["csog"][3])
        own_path = np.array([[0.0, 0.0], [1e5 * math.cos(c), 1e5 * math.sin(c)]])
    own_motion = _own_motion(own_path, own_speed)
    targets, info = [], []
    for s in (s for s in parsed if s["id"] != 0):
        rel = np.array(s["csog"][:2]) - origin
        name = f"ship {s['id']}"
        if s["waypoints"] is not None:
            tr = _track(s, origin)
            t = TargetSpec(track=tuple(map(tuple, tr.tolist())), length=s["length"],
                           beam=s["width"], name=name)
            leg = tr[1, 1:] - tr[0, 1:]
            leg_course = math.degrees(math.atan2(leg[1], leg[0])) % 360.0
            leg_speed = float(np.hypot(*leg) / (tr[1, 0] - tr[0, 0]))
        else:
            t = TargetSpec(x=float(rel[0]), y=float(rel[1]), course=s["csog"][3] % 360.0,
                           speed=s["csog"][2], length=s["length"], beam=s["width"], name=name)
            c = math.radians(s["csog"][3])
            end = rel + 1e6 * np.array([math.cos(c), math.sin(c)])
            speed = max(s["csog"][2], 1e-9)
            tr = np.array([[0.0, *rel], [1e6 / speed, *end]])
            leg_course, leg_speed = s["csog"][3] % 360.0, s["csog"][2]
        tcpa, dcpa = piecewise_cpa(own_motion, tr)
        targets.append(t)
        info.append({"id": s["id"], "model": s["model"],
                     "bearing": math.degrees(wrap_angle(math.atan2(rel[1], rel[0])
                                                        - math.radians(own["csog"][3]))),
                     "range": float(np.hypot(*rel)), "csog_course": s["csog"][3] % 360.0,
                     "leg_course": leg_course, "speed": leg_speed,
                     "tcpa_no_action": tcpa, "dcpa_no_action": dcpa})
    dcpa_min = min((d["dcpa_no_action"] for d in info), default=math.inf)
    params = {"file": p.name, "type": data.get("type"), "t_end": data.get("t_end"),
              "dt_sim": data.get("dt_sim"), "utm_zone": data.get("utm_zone"),
              "own_start_utm": [float(origin[0]), float(origin[1])],
              "own_model": own["model"],
              "map_data_files": data.get("map_data_files"),
              "map": "not read (open water)", "targets": info,
              "dcpa_no_action": dcpa_min}
    case = Case(suite=suite, id=case_id or str(data.get("name") or p.stem),
                source=fields.pop("source", f"colav-simulator scenario file {p.name}"),
                description=fields.pop("description", str(data.get("name") or p.stem)),
                collision_course=bool(dcpa_min < OWN_HULL_LENGTH), own=own_spec,
                targets=tuple(targets), synthetic_traffic=True, params=params, **fields)
    check_case(case, f"{p}")
    return case
