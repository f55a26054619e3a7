r"""Expert-labelled COLREG case library: plans -> kinematic tracks -> 8 variants -> verdicts.

The cases live in ``tests/data/colreg_cases.json`` (format: ``docs`` block of that file). Each
case is a *plan*: the own ship and its targets start at given places and follow manoeuvre plans
whose triggers are a range to a named ship or a time. :func:`simulate` turns a plan into the
:func:`colav.colregs.judge_tracks` arrays at 1 s sampling (smooth, rate-limited turns and speed
changes). :func:`transform` rotates and/or mirrors a scene; :func:`iter_library` yields every
case in its 8 variants (4 rotations, each plain and mirrored) with its **hand-written** expected
verdict (the mirrored labels are written out in the data, never derived from the base).

Conventions (as colav): x north, y east [m]; courses clockwise from north; bearings positive to
starboard. In the base frame the own ship starts at the origin heading north (course 0).

Run ``python tests/colreg_library.py [--preset P] [--sweep]`` for a Markdown summary of the
judge's agreement with the library (per preset), its disagreements, the ``colreg_score``
distribution of expected-compliant and expected-non-compliant targets and, with ``--sweep``,
the agreement for each compliance threshold tau (the calibration in docs/colregs.md).
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import shapely

DATA = Path(__file__).resolve().parent / "data" / "colreg_cases.json"
ROTATIONS = (0.0, 75.0, 200.0, 290.0)
"""Scene rotations of the variants [deg] (two of them above 180)."""
FLAGS = ("collision", "near_miss", "starboard_to_starboard", "crossed_ahead",
         "stand_on_port_turn")
"""The hard flags every expected verdict lists."""
SITUATIONS = ("head_on", "crossing_give_way", "crossing_stand_on", "overtaking", "overtaken",
              "none")
MIRROR_SITUATION = {"crossing_give_way": "crossing_stand_on",
                    "crossing_stand_on": "crossing_give_way"}
BEAM_RATIO = 0.16
"""Beam / length of every hull (as :data:`colav.colregs.tracks.DEFAULT_BEAM_RATIO`)."""
OWN_LENGTH = 12.55
OWN_SPEED = 10.0
DT = 1.0
"""Sampling interval of the generated tracks [s]."""
MAX_TIME = 2400.0
RELEASE_RANGE = 1800.0
"""A simulation ends when every target is past its CPA and beyond this range [m]."""
PRESETS = ("colav", "minne2017", "hagen2023")
CROSS_BAND = 1.0
"""Half-width of the band around a target's heading line that counts as on the line [m]."""


# -- geometry helpers ---------------------------------------------------------------------------
def unit(course_rad: float) -> np.ndarray:
    """Unit vector ``[north, east]`` of a course [rad, clockwise from north]."""
    return np.array([math.cos(course_rad), math.sin(course_rad)])


def wrap180(a_deg):
    """Wrap degrees to [-180, 180)."""
    return (np.asarray(a_deg, float) + 180.0) % 360.0 - 180.0


def cpa_of(p, v) -> tuple[float, float]:
    """``(tcpa, dcpa)`` of relative position ``p`` and velocity ``v`` (future CPA only)."""
    p, v = np.asarray(p, float), np.asarray(v, float)
    vv = float(v @ v)
    tc = 0.0 if vv < 1e-12 else max(0.0, -float(p @ v) / vv)
    return tc, float(np.linalg.norm(p + tc * v))


def meeting_speed(bearing_deg: float, course_deg: float, start_range: float,
                  own_speed: float = OWN_SPEED) -> tuple[float, float]:
    """Collision-course helper: the target speed that brings a target seen at ``bearing_deg``
    and ``start_range``, sailing ``course_deg`` (both relative to the own course), to the
    meeting point on the own track at the same time as the own ship (constant bearing, no-action
    CPA 0). Returns ``(speed [m/s], time to the meeting point [s])``."""
    b, c = math.radians(bearing_deg), math.radians(course_deg)
    px, py = start_range * math.cos(b), start_range * math.sin(b)
    if abs(math.sin(c)) < 1e-9:
        raise ValueError("a target on a parallel course has no unique meeting speed; use 'cpa'")
    w = -py / math.sin(c)          # distance the target sails to the own track
    t_m = (px + w * math.cos(c)) / own_speed
    if not (w > 0 and t_m > 0):
        raise ValueError(f"no collision course for bearing {bearing_deg}, course {course_deg}")
    return w / t_m, t_m


def cpa_start(course_deg: float, speed: float, miss: float, start_range: float,
              own_speed: float = OWN_SPEED) -> np.ndarray:
    """Start position (own frame, own at the origin heading north) of a target on
    ``course_deg`` at ``speed`` whose no-action CPA is ``|miss|`` at ``start_range``.

    ``miss > 0``: the line of sight turns anticlockwise (the bearing draws left): the target
    passes on the own ship's port side (head-on, overtaking) or, crossing, crosses ahead from
    starboard / falls astern from port. ``miss < 0``: the mirror image. ``miss = 0``: collision.
    """
    v = speed * unit(math.radians(course_deg)) - own_speed * unit(0.0)
    vn = float(np.linalg.norm(v))
    if vn < 1e-9 or abs(miss) >= start_range:
        raise ValueError("no relative motion, or |miss| >= start_range")
    n = np.array([-v[1], v[0]]) / vn          # v rotated 90 deg clockwise (NED)
    t_c = math.sqrt(start_range ** 2 - miss ** 2) / vn
    return miss * n - v * t_c


def place_target(spec: dict, own_speed: float = OWN_SPEED) -> tuple[np.ndarray, float, float]:
    """``(position, course [rad], speed)`` of a target from its ``placement`` block."""
    mode = spec["mode"]
    course = float(spec["course"])
    if mode == "bearing":
        speed, _ = meeting_speed(spec["bearing"], course, spec["range"], own_speed)
        b = math.radians(spec["bearing"])
        pos = spec["range"] * unit(b)
    elif mode == "cpa":
        speed = float(spec["speed"])
        pos = cpa_start(course, speed, float(spec["miss"]), float(spec["range"]), own_speed)
    elif mode == "absolute":
        speed = float(spec["speed"])
        pos = np.array([float(spec["x"]), float(spec["y"])])
    else:
        raise ValueError(f"unknown placement mode {mode!r}")
    return pos, math.radians(course), speed


# -- simulation ---------------------------------------------------------------------------------
@dataclass
class Scene:
    """Tracks of one variant, in the :func:`colav.colregs.judge_tracks` layout."""

    t: np.ndarray
    own: np.ndarray
    """``(T, 4)`` rows ``[x, y, course rad, speed]``."""
    targets: np.ndarray
    """``(T, K, 4)``."""
    own_length: float
    target_lengths: np.ndarray
    events: list = field(default_factory=list)
    """Manoeuvre onsets: dicts ``ship, action, time, ranges`` (centre range to every ship)."""

    def arrays(self):
        """``(t, own, targets, own_length, target_lengths)`` for ``judge_tracks``."""
        return self.t, self.own, self.targets, self.own_length, self.target_lengths


@dataclass
class _Action:
    spec: dict
    state: str = "pending"           # pending -> active -> done
    t_on: float = math.nan
    d_min: float = math.inf


class _Ship:
    def __init__(self, pos, course, speed, plan):
        self.pos = np.array(pos, float)
        self.course, self.speed = float(course), float(speed)
        self.course0, self.speed0 = float(course), float(speed)
        self.actions = [_Action(dict(a)) for a in plan]

    def commands(self) -> tuple[float, float]:
        c, f = self.course0, 1.0
        for a in self.actions:
            if a.state == "active":
                if a.spec["do"] == "turn":
                    c += math.radians(a.spec["by"])
                else:
                    f *= a.spec["to_factor"]
        return c, self.speed0 * f


def _ref(ref, n_targets: int) -> int:
    """Ship index of a plan reference: ``"own"`` -> 0, target ``k`` -> ``k + 1``."""
    if ref == "own":
        return 0
    k = int(ref)
    if not 0 <= k < n_targets:
        raise ValueError(f"plan refers to target {k}, the case has {n_targets}")
    return k + 1


def _triggered(when: dict, t: float, rng_row: np.ndarray, n_targets: int) -> bool:
    if "time" in when:
        return t >= float(when["time"])
    return rng_row[_ref(when["range_to"], n_targets)] <= float(when["below"])


def _settled(s: _Ship) -> bool:
    """No action in progress and the ship on its commanded course and speed."""
    c_cmd, u_cmd = s.commands()
    err = abs((c_cmd - s.course + math.pi) % (2 * math.pi) - math.pi)
    return all(a.state != "active" for a in s.actions) and err < 1e-6 and \
        abs(u_cmd - s.speed) < 1e-6


def simulate(case: dict, dt: float = DT) -> Scene:
    """Generate the base-frame tracks of a case (1 s sampling by default)."""
    own_spec = case["own"]
    u0 = float(own_spec.get("speed", OWN_SPEED))
    ships = [_Ship((0.0, 0.0), 0.0, u0, own_spec.get("plan", []))]
    for tg in case["targets"]:
        pos, course, speed = place_target(tg["placement"], u0)
        ships.append(_Ship(pos, course, speed, tg.get("plan", [])))
    K = len(ships) - 1
    t_max = float(case.get("duration", MAX_TIME))
    rows, times, events = [], [], []
    t = 0.0
    prev_rng = None
    while True:
        pos = np.array([s.pos for s in ships])
        rng = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
        rows.append([[s.pos[0], s.pos[1], s.course % (2 * math.pi), s.speed] for s in ships])
        times.append(t)
        # Plans: trigger and release actions on this sample's ranges.
        for i, s in enumerate(ships):
            for a in s.actions:
                sp = a.spec
                if a.state == "pending" and _triggered(sp["when"], t, rng[i], K):
                    a.state, a.t_on = "active", t
                    events.append({"ship": "own" if i == 0 else i - 1, "action": sp,
                                   "time": t, "ranges": rng[i].tolist()})
                elif a.state == "active":
                    until = sp.get("until", {"opened": sp["when"].get("range_to", "0"),
                                             "margin": 50.0})
                    if "hold_s" in until:
                        if t - a.t_on >= float(until["hold_s"]):
                            a.state = "done"
                    elif "never" in until:
                        pass
                    else:
                        d = rng[i, _ref(until["opened"], K)]
                        a.d_min = min(a.d_min, d)
                        if d > a.d_min + float(until.get("margin", 50.0)):
                            a.state = "done"
        # Stop when every target is past its CPA and far enough, or at the time limit.
        own_r = rng[0, 1:]
        if prev_rng is not None and t >= 60.0 and np.all(own_r > prev_rng) and \
                np.all(own_r > RELEASE_RANGE) and all(_settled(s) for s in ships):
            break
        if t >= t_max:
            break
        prev_rng = own_r
        # Advance: rate-limited course and speed, midpoint integration.
        for s in ships:
            c_cmd, u_cmd = s.commands()
            rate = math.radians(max([a.spec.get("rate", 2.0) for a in s.actions
                                     if a.spec["do"] == "turn"] or [2.0]))
            err = (c_cmd - s.course + math.pi) % (2 * math.pi) - math.pi
            c_new = s.course + min(max(err, -rate * dt), rate * dt)
            acc = max([a.spec.get("accel", 0.1) for a in s.actions
                       if a.spec["do"] == "speed"] or [0.1])
            du = u_cmd - s.speed
            u_new = s.speed + min(max(du, -acc * dt), acc * dt)
            c_mid, u_mid = 0.5 * (s.course + c_new), 0.5 * (s.speed + u_new)
            s.pos = s.pos + u_mid * dt * unit(c_mid)
            s.course, s.speed = c_new, u_new
        t += dt
    arr = np.array(rows)
    lengths = np.array([float(tg["length"]) for tg in case["targets"]])
    return Scene(np.array(times), arr[:, 0, :], arr[:, 1:, :],
                 float(own_spec.get("length", OWN_LENGTH)), lengths, events)


def transform(scene: Scene, rotation_deg: float = 0.0, mirror: bool = False) -> Scene:
    """The scene mirrored (``y -> -y``, course -> -course) if asked, then rotated clockwise by
    ``rotation_deg`` about the own ship's start (the origin)."""
    def tf(a):
        a = a.copy()
        if mirror:
            a[..., 1] = -a[..., 1]
            a[..., 2] = -a[..., 2]
        th = math.radians(rotation_deg)
        x, y = a[..., 0].copy(), a[..., 1].copy()
        a[..., 0] = x * math.cos(th) - y * math.sin(th)
        a[..., 1] = x * math.sin(th) + y * math.cos(th)
        a[..., 2] = (a[..., 2] + th) % (2 * math.pi)
        return a
    return Scene(scene.t.copy(), tf(scene.own), tf(scene.targets), scene.own_length,
                 scene.target_lengths.copy(), scene.events)


# -- the library --------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _load(path: str) -> dict:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def load_cases(path: Path | str = DATA) -> list[dict]:
    """The kinematic cases (``cases`` of the JSON file)."""
    return _load(str(path))["cases"]


def load_env_cases(path: Path | str = DATA) -> list[dict]:
    """The real-dynamics cases (``env_cases`` of the JSON file)."""
    return _load(str(path)).get("env_cases", [])


@lru_cache(maxsize=None)
def _base_scene(case_json: str) -> Scene:
    return simulate(json.loads(case_json))


def variant_names() -> list[str]:
    """``r000 r075 r200 r290 m000 m075 m200 m290``."""
    return [f"{p}{int(r):03d}" for p in "rm" for r in ROTATIONS]


def scene_of(case: dict, variant: str) -> Scene:
    """The tracks of one variant (``r`` = plain, ``m`` = mirrored; then the rotation)."""
    base = _base_scene(json.dumps({k: case[k] for k in ("own", "targets")}, sort_keys=True))
    return transform(base, float(variant[1:]), variant[0] == "m")


def expected_of(case: dict, variant: str) -> dict:
    """The hand-written expected verdict of a variant (``expected`` or ``mirrored``)."""
    return case["expected" if variant[0] == "r" else "mirrored"]


def iter_library(cases: list[dict] | None = None) -> Iterator[tuple[str, str, Scene, dict]]:
    """Yield ``(case_id, variant, scene, expected)`` for every case and its 8 variants."""
    for case in load_cases() if cases is None else cases:
        for v in variant_names():
            yield case["id"], v, scene_of(case, v), expected_of(case, v)


# -- measurements of a scene (the library's own, independent of the judge) ----------------------
def _rectangles(track: np.ndarray, length: float) -> np.ndarray:
    """Rectangular hull polygons ``length x BEAM_RATIO length`` along ``track (T, 4)``."""
    h, b = 0.5 * length, 0.5 * BEAM_RATIO * length
    body = np.array([[h, b], [h, -b], [-h, -b], [-h, b], [h, b]])
    c, s = np.cos(track[:, 2]), np.sin(track[:, 2])
    x = track[:, None, 0] + c[:, None] * body[:, 0] - s[:, None] * body[:, 1]
    y = track[:, None, 1] + s[:, None] * body[:, 0] + c[:, None] * body[:, 1]
    return shapely.polygons(np.stack([x, y], -1))


def clearance_track(scene: Scene, k: int) -> np.ndarray:
    """Hull-to-hull distance to target ``k`` per sample [m], rectangular hulls (a slightly
    conservative stand-in for the pointed-bow outline: it is never larger)."""
    return shapely.distance(_rectangles(scene.own, scene.own_length),
                            _rectangles(scene.targets[:, k], float(scene.target_lengths[k])))


def outcome(scene: Scene, k: int) -> dict:
    """What happened with target ``k``: smallest clearance and centre range, the side of the
    own ship the target was on at the centre CPA, and where the own ship crossed the target's
    heading line (``ahead`` of its bow, ``astern`` of its stern, ``through`` the hull, or
    ``none``)."""
    rel = scene.targets[:, k, :2] - scene.own[:, :2]
    rng = np.hypot(rel[:, 0], rel[:, 1])
    kc = int(np.argmin(rng))
    psi = scene.own[kc, 2]
    side = math.cos(psi) * rel[kc, 1] - math.sin(psi) * rel[kc, 0]
    hd = scene.targets[:, k, 2]
    q = -rel                                   # own relative to the target
    xi = q[:, 0] * np.cos(hd) + q[:, 1] * np.sin(hd)
    eta = -q[:, 0] * np.sin(hd) + q[:, 1] * np.cos(hd)
    crossed, bcr = "none", math.nan
    # First change of side of the target's heading line; visits to a 1 m band around it (a
    # start on the line, as head-on) do not count as a side.
    side_of = np.where(eta > CROSS_BAND, 1, np.where(eta < -CROSS_BAND, -1, 0))
    nz = np.flatnonzero(side_of)
    change = np.flatnonzero(side_of[nz[1:]] != side_of[nz[:-1]]) if nz.size > 1 else []
    if len(change):
        a, b = int(nz[change[0]]), int(nz[change[0] + 1])
        seg = np.sign(eta[a:b + 1])
        i = a + int(np.flatnonzero(seg[:-1] != seg[1:])[0])
        f = eta[i] / (eta[i] - eta[i + 1])
        bcr = float(xi[i] + f * (xi[i + 1] - xi[i]))
        half = 0.5 * float(scene.target_lengths[k])
        crossed = "ahead" if bcr > half else ("astern" if bcr < -half else "through")
    clr = clearance_track(scene, k)
    return {"clearance": float(np.min(clr)), "min_range": float(rng[kc]),
            "t_cpa": float(scene.t[kc]), "passing_side": "starboard" if side > 0 else "port",
            "crossed": crossed, "bow_crossing_range": bcr}


def no_action_cpa(scene: Scene, k: int) -> tuple[float, float]:
    """``(tcpa, dcpa)`` of target ``k`` if both ships kept their initial course and speed."""
    o, g = scene.own[0], scene.targets[0, k]
    v = g[3] * unit(g[2]) - o[3] * unit(o[2])
    return cpa_of(g[:2] - o[:2], v)


def initial_geometry(scene: Scene, k: int) -> dict:
    """Bearing of target ``k`` from the own ship (``beta``), of the own ship from the target
    (``alpha``), both + starboard [deg], and the course difference, at the first sample."""
    o, g = scene.own[0], scene.targets[0, k]
    p = g[:2] - o[:2]
    beta = float(wrap180(math.degrees(math.atan2(p[1], p[0]) - o[2])))
    alpha = float(wrap180(math.degrees(math.atan2(-p[1], -p[0]) - g[2])))
    dc = float(wrap180(math.degrees(g[2] - o[2])))
    return {"range": float(np.hypot(*p)), "beta": beta, "alpha": alpha, "course_diff": dc,
            "own_speed": float(o[3]), "target_speed": float(g[3])}


# -- geometry checks of a case set (shared by the tests of every expert-labelled set) -----------
# Each ``*_problems`` function returns one line per problem found (empty: the set passes); the
# tests (tests/test_colreg_library.py, tests/test_colreg_validation.py) hand it to :func:`_fail`.
RANGE_LIMITS = (2500.0, 3300.0)
"""Initial centre range of every target [m]."""
LABEL_VARIANTS = ("r000", "m000", "r290", "m200")
"""Variants on which the flag labels are checked against the measured outcome (plain and mirrored
base frame, one more rotation of each)."""


def _fail(msgs: list[str], what: str, limit: int = 60) -> None:
    """Fail the calling test with ``what``, the number of problems and the first ``limit``."""
    if msgs:
        import pytest

        more = f"\n... and {len(msgs) - limit} more" if len(msgs) > limit else ""
        pytest.fail(f"{what}: {len(msgs)}\n" + "\n".join(msgs[:limit]) + more)


def _within(x: float, limits: tuple[float, float]) -> bool:
    """``lo <= x <= hi``; a single value ``(v, v)`` is matched with :func:`math.isclose`."""
    lo, hi = limits
    return math.isclose(x, lo) if lo == hi else lo <= x <= hi


def _plans(case: dict) -> list[tuple]:
    """``(ship, plan)`` of the own ship (``"own"``) and of every target (its index)."""
    return [("own", case["own"]["plan"])] + [(k, t["plan"]) for k, t in enumerate(case["targets"])]


def format_problems(cases: list[dict]) -> list[str]:
    """Format of a case set: unique ids, 2- and 3-target scenes, a note exactly on the
    threshold-sensitive cases, and labels (plain and mirrored) that are complete and coherent:
    one per target, episode verdict = all targets compliant, a rule cited, known situations,
    the five flags, no compliant target with a hard flag, no collision without a near miss."""
    bad = []
    ids = Counter(c["id"] for c in cases)
    bad += [f"{i}: id used {n} times" for i, n in ids.items() if n > 1]
    n_targets = Counter(len(c["targets"]) for c in cases)
    if not (n_targets[2] >= 2 and n_targets[3] >= 1):
        bad.append(f"too few multi-target scenes: {dict(n_targets)} (want >= 2 with two "
                   f"targets, >= 1 with three)")
    for c in cases:
        if c["threshold_sensitive"] != bool(c["threshold_note"].strip()):
            bad.append(f"{c['id']}: threshold_sensitive {c['threshold_sensitive']} but "
                       f"threshold_note {'given' if c['threshold_note'].strip() else 'empty'}")
        for key in ("expected", "mirrored"):
            e = c[key]
            if len(e["targets"]) != len(c["targets"]):
                bad.append(f"{c['id']} {key}: {len(e['targets'])} labels for "
                           f"{len(c['targets'])} targets")
            if e["episode_compliant"] != all(t["compliant"] for t in e["targets"]):
                bad.append(f"{c['id']} {key}: episode verdict != all targets compliant")
            if "Rule" not in e["rationale"]:
                bad.append(f"{c['id']} {key}: rationale cites no rule")
            for t in e["targets"]:
                if t["situation"] not in SITUATIONS:
                    bad.append(f"{c['id']} {key}: unknown situation {t['situation']!r}")
                if set(t["flags"]) != set(FLAGS):
                    bad.append(f"{c['id']} {key}: flags {sorted(t['flags'])}")
                if t["compliant"] and any(t["flags"].values()):
                    bad.append(f"{c['id']} {key}: compliant with a hard flag")
                if t["flags"].get("collision") and not t["flags"].get("near_miss"):
                    bad.append(f"{c['id']} {key}: collision without near_miss")
    return bad


def mirror_label_problems(cases: list[dict]) -> list[str]:
    """The hand-written mirror labels agree with what mirroring can and cannot change: give-way
    and stand-on crossings swap, every other situation stays, and so do collision and near miss
    (distances are kept)."""
    bad = []
    for c in cases:
        for k, (b, m) in enumerate(zip(c["expected"]["targets"], c["mirrored"]["targets"],
                                       strict=True)):
            want = MIRROR_SITUATION.get(b["situation"], b["situation"])
            if m["situation"] != want:
                bad.append(f"{c['id']} T{k}: mirrored situation {m['situation']}, "
                           f"expected {want}")
            for f in ("collision", "near_miss"):
                if m["flags"][f] != b["flags"][f]:
                    bad.append(f"{c['id']} T{k}: mirrored {f} differs (distances are kept)")
    return bad


def scale_problems(cases: list[dict], own_speed: tuple[float, float],
                   target_speed: tuple[float, float], target_length: tuple[float, float],
                   own_length: float = OWN_LENGTH,
                   initial_range: tuple[float, float] = RANGE_LIMITS,
                   variants=None) -> list[str]:
    """Scale of the ``variants`` (default: all 8): the own ship's length and speed, every
    target's initial range, speed and length within the limits ``(lo, hi)`` (``(v, v)``:
    exactly ``v``)."""
    bad = []
    for c in cases:
        for v in variant_names() if variants is None else variants:
            sc = scene_of(c, v)
            if not (math.isclose(sc.own_length, own_length) and _within(sc.own[0, 3], own_speed)):
                bad.append(f"{c['id']}/{v}: own ship {sc.own_length} m, {sc.own[0, 3]} m/s")
            for k in range(sc.targets.shape[1]):
                g = initial_geometry(sc, k)
                if not _within(g["range"], initial_range):
                    bad.append(f"{c['id']}/{v} T{k}: initial range {g['range']:.0f} m")
                if not _within(g["target_speed"], target_speed):
                    bad.append(f"{c['id']}/{v} T{k}: speed {g['target_speed']:.2f} m/s")
                if not _within(sc.target_lengths[k], target_length):
                    bad.append(f"{c['id']}/{v} T{k}: length {sc.target_lengths[k]} m")
    return bad


def no_action_cpa_problems(cases: list[dict]) -> list[str]:
    """Every placement meets its intent: the no-action CPA in ``intended.no_action_cpa``, a
    risk CPA (< 1 km) ahead in time, a ``bearing`` placement at its bearing, and the same
    no-action CPA in a rotated and a mirrored variant."""
    bad = []
    for c in cases:
        sc = scene_of(c, "r000")
        for k, tg in enumerate(c["targets"]):
            lo, hi = tg["intended"]["no_action_cpa"]
            tc, dc = no_action_cpa(sc, k)
            if not lo <= dc <= hi:
                bad.append(f"{c['id']} T{k}: no-action CPA {dc:.1f} m not in [{lo}, {hi}]")
            if tc <= 0 and dc < 1000.0:
                bad.append(f"{c['id']} T{k}: the risk CPA lies in the past")
            if tg["placement"]["mode"] == "bearing":
                b = initial_geometry(sc, k)["beta"]
                if abs(wrap180(b - tg["placement"]["bearing"])) > 1e-6:
                    bad.append(f"{c['id']} T{k}: initial bearing {b:.3f}")
            for v in ("r200", "m075"):
                _, dv = no_action_cpa(scene_of(c, v), k)
                if abs(dv - dc) > 1e-6:
                    bad.append(f"{c['id']} T{k} {v}: no-action CPA {dv:.3f} != {dc:.3f}")
    return bad


def onset_problems(cases: list[dict], speed_up_apparent_from: float = math.inf) -> list[str]:
    """Every planned action fires once, at its planned range (within 30 m below it) or time;
    ``early`` onsets at 1.5-2.5 km, ``late`` ones inside 1 km; an ``apparent`` turn is >= 30
    deg, a ``not_apparent`` one 10-15 deg, every turn at 1-3 deg/s; an ``apparent`` speed
    change is to half the speed or less, or to ``speed_up_apparent_from`` times it or more."""
    bad = []
    for c in cases:
        sc = scene_of(c, "r000")
        for ship, plan in _plans(c):
            for a in plan:
                ev = [e for e in sc.events if e["ship"] == ship and e["action"] == a]
                if len(ev) != 1:
                    bad.append(f"{c['id']} {ship}: action {a} fired {len(ev)} times")
                    continue
                when = a["when"]
                if "range_to" in when:
                    ref = when["range_to"]
                    r = ev[0]["ranges"][0 if ref == "own" else int(ref) + 1]
                    if not when["below"] - 30.0 <= r <= when["below"]:
                        bad.append(f"{c['id']} {ship}: onset at {r:.0f} m, planned "
                                   f"{when['below']} m")
                    if a["timing"] == "early" and not 1500.0 <= r <= 2500.0:
                        bad.append(f"{c['id']} {ship}: 'early' onset at {r:.0f} m")
                    if a["timing"] == "late" and not r < 1000.0:
                        bad.append(f"{c['id']} {ship}: 'late' onset at {r:.0f} m")
                elif not when["time"] <= ev[0]["time"] < when["time"] + DT:
                    bad.append(f"{c['id']} {ship}: onset at {ev[0]['time']} s, planned "
                               f"{when['time']} s")
                mag = a["magnitude"]
                if a["do"] == "turn":
                    if mag == "apparent" and abs(a["by"]) < 30:
                        bad.append(f"{c['id']} {ship}: 'apparent' turn of {a['by']} deg")
                    if mag == "not_apparent" and not 10 <= abs(a["by"]) <= 15:
                        bad.append(f"{c['id']} {ship}: 'not apparent' turn of {a['by']} deg")
                    if not 1.0 <= a["rate"] <= 3.0:
                        bad.append(f"{c['id']} {ship}: turn rate {a['rate']} deg/s")
                elif mag == "apparent" and 0.5 < a["to_factor"] < speed_up_apparent_from:
                    bad.append(f"{c['id']} {ship}: 'apparent' speed factor {a['to_factor']}")
    return bad


def track_problems(cases: list[dict]) -> list[str]:
    """Every track turns at 3 deg/s at most and ends on its initial course and speed, or, where
    actions that fired are held to the end (``until: never``), on the course and speed they
    command."""
    bad = []
    for c in cases:
        sc = scene_of(c, "r000")
        plans = dict(_plans(c))
        for ship, name, tr in [("own", "own", sc.own)] + [
                (k, f"T{k}", sc.targets[:, k]) for k in range(sc.targets.shape[1])]:
            rate = np.degrees(np.abs(np.diff(np.unwrap(tr[:, 2]))))
            if rate.max() > 3.0 + 1e-9:
                bad.append(f"{c['id']} {name}: course rate {rate.max():.2f} deg/s")
            fired = [e["action"] for e in sc.events if e["ship"] == ship]
            held = [a for a in plans[ship] if "never" in a.get("until", {}) and a in fired]
            turn = sum(a["by"] for a in held if a["do"] == "turn")
            factor = math.prod(a["to_factor"] for a in held if a["do"] == "speed")
            d_end = abs(wrap180(math.degrees(tr[-1, 2] - tr[0, 2]) - turn))
            du = tr[-1, 3] - factor * tr[0, 3]
            if d_end > 1e-6 or abs(du) > 1e-6:
                bad.append(f"{c['id']} {name}: ends {d_end:.1f} deg / {du:+.2f} m/s off its "
                           f"{'commanded' if held else 'initial'} course/speed")
    return bad


def outcome_problems(cases: list[dict], variants=LABEL_VARIANTS) -> list[str]:
    """Hard-flag labels against the library's own measurement of each scene (rectangular hulls,
    never larger clearance than the judge's pointed outline): collision at clearance 0, near
    miss under 50 m, starboard-to-starboard and crossed-ahead from the passing, a stand-on port
    turn flagged exactly where the own ship turns to port as the only stand-on vessel, a
    compliant target >= 200 m clear, and no clear case near a flag limit."""
    bad = []
    for c in cases:
        for v in variants:
            sc, exp = scene_of(c, v), expected_of(c, v)
            own_turns = [a["by"] * (-1 if v[0] == "m" else 1) for a in c["own"]["plan"]
                         if a["do"] == "turn"]
            port_turn = any(b < 0 for b in own_turns)
            for k, t in enumerate(exp["targets"]):
                o = outcome(sc, k)
                fl, sit, tag = t["flags"], t["situation"], f"{c['id']}/{v} T{k}"
                col = o["clearance"] <= 0.0
                if fl["collision"] != col:
                    bad.append(f"{tag}: collision {fl['collision']}, clearance "
                               f"{o['clearance']:.1f} m")
                if fl["near_miss"] != (o["clearance"] < 50.0):
                    bad.append(f"{tag}: near_miss {fl['near_miss']}, clearance "
                               f"{o['clearance']:.1f} m")
                sts = sit == "head_on" and not col and o["passing_side"] == "starboard"
                if fl["starboard_to_starboard"] != sts:
                    bad.append(f"{tag}: starboard_to_starboard {fl['starboard_to_starboard']}, "
                               f"passed on {o['passing_side']}")
                ahead = sit == "crossing_give_way" and not col and o["crossed"] == "ahead"
                if fl["crossed_ahead"] != ahead:
                    bad.append(f"{tag}: crossed_ahead {fl['crossed_ahead']}, crossed "
                               f"{o['crossed']}")
                if fl["stand_on_port_turn"] and not (sit == "crossing_stand_on" and port_turn):
                    bad.append(f"{tag}: stand_on_port_turn without a stand-on port turn")
                if len(exp["targets"]) == 1 and sit == "crossing_stand_on" and port_turn and \
                        not fl["stand_on_port_turn"]:
                    bad.append(f"{tag}: stand-on port turn not flagged")
                if sit != "none" and t["compliant"] and o["clearance"] < 200.0:
                    bad.append(f"{tag}: compliant but only {o['clearance']:.0f} m clear")
                if not c["threshold_sensitive"] and (0.0 < o["clearance"] < 3.0
                                                     or 40.0 < o["clearance"] < 65.0):
                    bad.append(f"{tag}: clearance {o['clearance']:.1f} m too near a flag limit")
    return bad


def rule_situation(sc: Scene, k: int) -> str | None:
    """Situation from the initial (no-action) geometry by the rule text, independent of any
    judge: rule 7 risk (no-action CPA <= 300 m; >= 1 km none), rule 13 (more than 22.5 deg
    abaft the beam, closing), rule 14 (nearly reciprocal: within 10 deg, target within 6 deg of
    the bow), rule 15 otherwise. ``None`` in the grey zones."""
    g = initial_geometry(sc, k)
    _, dcpa = no_action_cpa(sc, k)
    if dcpa >= 1000.0:
        return "none"
    if dcpa > 300.0:
        return None
    b, a = g["beta"], g["alpha"]
    if abs(a) > 112.5 and g["own_speed"] > g["target_speed"]:
        return "overtaking"
    if abs(b) > 112.5 and g["target_speed"] > g["own_speed"]:
        return "overtaken"
    if abs(abs(g["course_diff"]) - 180.0) <= 10.0 and abs(b) <= 6.0:
        return "head_on"
    if 0.0 < b < 112.5:
        return "crossing_give_way"
    if -112.5 < b < 0.0:
        return "crossing_stand_on"
    return None


def situation_problems(cases: list[dict], variants=("r000", "m000")) -> list[str]:
    """Situation labels of the cases that are not threshold-sensitive against
    :func:`rule_situation`."""
    bad = []
    for c in cases:
        if c["threshold_sensitive"]:
            continue
        for v in variants:
            sc = scene_of(c, v)
            for k, t in enumerate(expected_of(c, v)["targets"]):
                want = rule_situation(sc, k)
                if want != t["situation"]:
                    bad.append(f"{c['id']}/{v} T{k}: labelled {t['situation']}, rule text "
                               f"gives {want}")
    return bad


# -- judging ------------------------------------------------------------------------------------
def verdict_labels(v) -> dict:
    """The compared part of an ``EncounterVerdict``: situation, compliant, the 5 flags."""
    viol = getattr(v, "violations", {}) or {}
    return {"situation": v.situation, "compliant": bool(v.compliant),
            "flags": {f: bool(viol.get(f, False)) for f in FLAGS}}


def expected_labels(expected: dict, k: int) -> dict:
    tg = expected["targets"][k]
    return {"situation": tg["situation"], "compliant": bool(tg["compliant"]),
            "flags": {f: bool(tg["flags"][f]) for f in FLAGS}}


def judge_scene(scene: Scene, preset: str = "colav"):
    """``colav.colregs.judge_tracks`` on a scene (the judge's warnings are silenced: the
    library plans early manoeuvres on purpose)."""
    from colav.colregs import judge_tracks
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return judge_tracks(*scene.arrays(), preset=preset)


def evaluate(preset: str = "colav", cases: list[dict] | None = None) -> list[dict]:
    """Judge every variant; one row per (case, variant) with the expected and got labels."""
    rows = []
    by_id = {c["id"]: c for c in (load_cases() if cases is None else cases)}
    for case_id, variant, scene, exp in iter_library(cases):
        case = by_id[case_id]
        try:
            verdicts = judge_scene(scene, preset)
            got = [verdict_labels(v) for v in verdicts]
            scores = [float(getattr(v, "colreg_score", math.nan)) for v in verdicts]
            error = None
        except Exception as e:  # noqa: BLE001 - a crashing judge is a disagreement, reported
            got, scores, error = [], [], f"{type(e).__name__}: {e}"
        want = [expected_labels(exp, k) for k in range(len(exp["targets"]))]
        ep_got = bool(got) and len(got) == len(want) and all(g["compliant"] for g in got)
        rows.append({"case": case_id, "variant": variant, "expected": want, "got": got,
                     "scores": scores, "error": error,
                     "episode_expected": bool(exp["episode_compliant"]),
                     "episode_got": ep_got if error is None else None,
                     "threshold_sensitive": bool(case["threshold_sensitive"])})
    return rows


# -- real-dynamics cases (CyberShip II with sway, colav encounter envs) --------------------------
def run_env_case(case: dict, preset: str = "colav"):
    """Record one ``env_cases`` entry with its scripted policy; returns ``(record, verdicts)``
    (``colav.colregs.judge_episode``)."""
    import gymnasium as gym

    import colav  # noqa: F401  (registers the envs)
    from colav.colregs import judge_episode
    from colav.colregs.scripted import TurnAndReturn
    from colav.evaluation import record_episode

    env = gym.make(case["env_id"], scenario_options=dict(case["scenario_options"]))
    try:
        pol = TurnAndReturn(name=case["id"], **case["policy"])
        pol.reset(env)
        rec = record_episode(env, pol, seed=int(case.get("seed", 0)), policy_name=case["id"])
    finally:
        env.close()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return rec, judge_episode(rec, preset)


def env_scene(rec) -> Scene:
    """A recorded episode as a :class:`Scene` (own course and speed over ground, with sway)."""
    own = np.asarray(rec.own, float)
    psi, u, v = own[:, 2], own[:, 3], own[:, 4]
    vx, vy = u * np.cos(psi) - v * np.sin(psi), u * np.sin(psi) + v * np.cos(psi)
    track = np.stack([own[:, 0], own[:, 1], psi, np.hypot(vx, vy)], -1)
    vel = np.asarray(rec.ship_vel, float)
    tg = np.concatenate([np.asarray(rec.ship_pos, float),
                         np.asarray(rec.ship_heading, float)[..., None],
                         np.hypot(vel[..., 0], vel[..., 1])[..., None]], -1)
    return Scene(np.asarray(rec.t, float), track, tg, float((rec.meta or {}).get(
        "own_length", OWN_LENGTH)), np.asarray(rec.ship_length, float))


def _fmt_labels(lab: dict) -> str:
    fl = ",".join(f for f in FLAGS if lab["flags"][f]) or "-"
    return f"{lab['situation']}/{'C' if lab['compliant'] else 'NC'}/{fl}"


def summary(preset: str, rows: list[dict] | None = None, env: bool = True) -> str:
    """Markdown summary of the judge with ``preset`` against the library (and, with ``env``,
    the real-dynamics cases)."""
    rows = evaluate(preset) if rows is None else rows
    n = len(rows)
    ep = sum(r["episode_got"] == r["episode_expected"] for r in rows)
    tgt_tot = tgt_ok = flag_tot = flag_ok = flag_tot_nts = flag_ok_nts = sit_ok = 0
    dis = []
    comp_scores, nonc_scores = [], []
    for r in rows:
        for k, want in enumerate(r["expected"]):
            got = r["got"][k] if k < len(r["got"]) else None
            tgt_tot += 1
            if got is not None and got["compliant"] == want["compliant"]:
                tgt_ok += 1
            if got is not None and got["situation"] == want["situation"]:
                sit_ok += 1
            for f in FLAGS:
                ok = got is not None and got["flags"][f] == want["flags"][f]
                flag_tot += 1
                flag_ok += ok
                if not r["threshold_sensitive"]:
                    flag_tot_nts += 1
                    flag_ok_nts += ok
            if got != want:
                dis.append(f"| {r['case']} | {r['variant']} | T{k} | {_fmt_labels(want)} | "
                           f"{_fmt_labels(got) if got else r['error'] or 'missing'} | "
                           f"{'yes' if r['threshold_sensitive'] else ''} |")
            if k < len(r["scores"]) and math.isfinite(r["scores"][k]):
                (comp_scores if want["compliant"] else nonc_scores).append(r["scores"][k])
    pct = lambda a, b: f"{100.0 * a / b:.1f} % ({a}/{b})" if b else "n/a"  # noqa: E731
    out = [f"## preset `{preset}`", "",
           "| measure | agreement |", "|---|---|",
           f"| episode verdict | {pct(ep, n)} |",
           f"| target `compliant` | {pct(tgt_ok, tgt_tot)} |",
           f"| target situation | {pct(sit_ok, tgt_tot)} |",
           f"| hard flags, all cases | {pct(flag_ok, flag_tot)} |",
           f"| hard flags, not threshold-sensitive | {pct(flag_ok_nts, flag_tot_nts)} |", ""]
    out += ["**colreg_score by expected verdict (targets, all variants)**", "",
            "| expected | n | min | q05 | q25 | median | q75 | q95 | max |",
            "|---|---|---|---|---|---|---|---|---|"]
    for name, s in (("compliant", comp_scores), ("non-compliant", nonc_scores)):
        if s:
            q = np.quantile(s, [0, 0.05, 0.25, 0.5, 0.75, 0.95, 1])
            out.append(f"| {name} | {len(s)} | " + " | ".join(f"{x:.3f}" for x in q) + " |")
        else:
            out.append(f"| {name} | 0 |" + " |" * 7)
    out += ["", "**target `compliant` agreement by expected situation**", "",
            "| expected situation | targets | compliant agreement | situation agreement |",
            "|---|---|---|---|"]
    for sit in SITUATIONS:
        pairs = [(want, r["got"][k] if k < len(r["got"]) else None) for r in rows
                 for k, want in enumerate(r["expected"]) if want["situation"] == sit]
        if pairs:
            ok_c = sum(g is not None and g["compliant"] == w["compliant"] for w, g in pairs)
            ok_s = sum(g is not None and g["situation"] == w["situation"] for w, g in pairs)
            out.append(f"| {sit} | {len(pairs)} | {pct(ok_c, len(pairs))} | "
                       f"{pct(ok_s, len(pairs))} |")
    out += ["", f"**disagreements ({len(dis)} target verdicts; situation/compliant/flags)**", "",
            "| case | variant | target | expected | got | threshold-sensitive |",
            "|---|---|---|---|---|---|"] + dis + [""]
    if env:
        out += ["**real-dynamics cases (CyberShip II, `judge_episode`)**", "",
                "| case | expected | got | colreg_score | agrees | threshold-sensitive |",
                "|---|---|---|---|---|---|"]
        for c in load_env_cases():
            _, verdicts = run_env_case(c, preset)
            want = [expected_labels(c["expected"], k) for k in range(len(c["expected"]
                                                                        ["targets"]))]
            got = [verdict_labels(v) for v in verdicts]
            out.append(f"| {c['id']} | {'; '.join(map(_fmt_labels, want))} | "
                       f"{'; '.join(map(_fmt_labels, got))} | "
                       f"{'; '.join(f'{v.colreg_score:.3f}' for v in verdicts)} | "
                       f"{'yes' if got == want else 'NO'} | "
                       f"{'yes' if c['threshold_sensitive'] else ''} |")
        out.append("")
    return "\n".join(out)


def tau_sweep(preset: str, taus=None, cases: list[dict] | None = None) -> str:
    """Calibration of the compliance threshold tau: episode- and target-verdict agreement of
    the judge with ``preset``'s scores and flags for each tau (a Markdown table)."""
    from dataclasses import replace

    from colav.colregs.presets import get_preset

    taus = np.round(np.arange(0.30, 1.0001, 0.05), 2) if taus is None else taus
    p = get_preset(preset)
    judged = []     # per scene: [(applicable, score, hard)], [expected compliant]
    for _, _, scene, exp in iter_library(cases):
        vs = judge_scene(scene, replace(p, compliance_threshold=0.0))
        judged.append(([(v.applicable, v.colreg_score, v.hard_violation) for v in vs],
                       [bool(t["compliant"]) for t in exp["targets"]]))

    def ok(a, s, h, tau):
        return (not a) or (s >= tau and not h)

    out = [f"**tau sweep, preset `{preset}`** (now {p.compliance_threshold:g})", "",
           "| tau | episode agreement | target agreement |", "|---|---|---|"]
    for tau in taus:
        ep = np.mean([all(ok(*g, tau) for g in got) == all(want) for got, want in judged])
        tg = np.mean([ok(*g, tau) == w for got, want in judged for g, w in zip(got, want)])
        out.append(f"| {tau:.2f} | {100 * ep:.1f} % | {100 * tg:.1f} % |")
    return "\n".join(out) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", action="append",
                    help="judge preset (repeatable; default: colav, minne2017, hagen2023)")
    ap.add_argument("--no-env", action="store_true", help="skip the real-dynamics cases")
    ap.add_argument("--sweep", action="store_true",
                    help="also print the tau calibration sweep (agreement per threshold)")
    args = ap.parse_args(argv)
    cases = load_cases()
    n_ts = sum(c["threshold_sensitive"] for c in cases)
    print(f"# COLREG case library: {len(cases)} base cases x 8 variants = {8 * len(cases)} "
          f"scenes ({n_ts} threshold-sensitive cases)\n")
    for p in args.preset or PRESETS:
        print(summary(p, env=not args.no_env))
        if args.sweep:
            print(tau_sweep(p))


if __name__ == "__main__":
    main()
