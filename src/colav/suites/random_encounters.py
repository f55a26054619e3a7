r"""The ``random`` suite: seeded single- and multi-target encounters covering the COLREG classes.

Every case is one episode (ids ``random-0000``, ``random-0001``, ...). Case ``k`` of seed ``s``
is drawn from its own generator ``np.random.default_rng([s, k])`` (and its class plan from its
block's, step 3), so it is the same whatever the number of episodes, and :func:`random_case`
re-makes it alone;
:func:`case_from_params` re-makes it from the parameters it records (``Case.params``).

The draws of one case, in this order (defaults; docs/suites-random-ais.md has the tables):

1. the number of targets ``n`` in ``1 .. max_targets`` (``target_shares``: equal by default);
2. the own ship: speed from :data:`OWN_SPEEDS` (5, 7.5, 10 m/s; ``OwnSpec.speed``) and course
   from :data:`OWN_COURSES` (every 45 deg; ``OwnSpec.course``), uniformly;
3. per target its COLREG class (the own ship's role, a :mod:`colav.colregs.encounters`
   situation), **stratified**: target slot ``j`` of the five cases of block ``k // 5`` takes
   the five classes in the order of a permutation drawn from
   ``default_rng([seed, k // 5, j, 1])``, so every class appears once per block and slot (the
   five classes are covered evenly) and any combination, repeats included, can occur;
4. per target the bearing ``beta`` uniform in its class's bearing sector of the judge's
   classifier (:func:`colav.colregs.encounters.classify` with the thresholds of ``preset``)
   shrunk by ``margin_deg``, and the speed ratio ``k`` uniform in :data:`SPEED_RATIOS` (DNV's
   random-generation ranges, below); the relative course then follows from the collision
   course: on a collision course the bearing is constant and the sine rule gives
   ``sin(psi - beta) = -sin(beta) / k`` (two roots: the target closing from ahead of its beam,
   or one the own ship comes up on / that comes up on the own ship). A draw is kept only if the
   classifier gives the class at ``(beta, alpha)`` and at every point ``margin_deg`` away (a
   3 x 3 grid), the ships close, and the time to close from the sensor edge is at most
   ``max_tcpa``; otherwise it is drawn again (rejection sampling);
5. the meeting times: the target that meets first (after its sensor-edge time) starts just
   outside the sensor, the others ``U(0, stagger)`` seconds of closing later (so that the
   targets of one case meet at different times: at least ``min_gap`` s apart), TCPA at most
   ``max_tcpa``. :class:`~colav.suites.scenario.CaseScenario`'s scale factor is then 1 (at the
   default ``start_range``), so the recorded ``tcpa`` is the episode's;
6. per target a near miss with probability ``near_miss_share`` (0.2): ``cpa_offset`` =
   ``+-U(50, 250)`` m across its track, else 0 (exact collision course). The geometry at
   t = 0 (with the offset) is checked again, the class with the same margin and the TCPA
   limit; a case that fails is drawn again from step 4 (its classes are kept). The offset is
   not part of the start-range scaling (as in every suite), so a near miss that meets first
   can start up to its offset closer than the sensor edge (rejecting those would bias the
   side on which first-met crossers pass).

``expected_manoeuvre``: ``"starboard"`` if any target is head-on or a give-way crossing, else
``"either"`` if the own ship overtakes one, else ``"stand-on"``. ``collision_course``: every
offset is 0.

Sources: class sectors, colav's judge (:mod:`colav.colregs.presets`, docs/colregs.md); speed
ratios, DNV's ``trafficgen`` random-generation settings ``settings/encounter_settings.json``
(head-on and crossing 0.5-1.5, overtaking 0.25-0.75, overtaken 1.5-2.0; Pedersen et al.,
"Generating Structured Set of Encounters for Verifying Automated Collision and Grounding
Avoidance Systems", ICMASS 2023; https://github.com/dnv-opensource/ship-traffic-generator).

``python -m colav.suites.random_encounters [--episodes N] [--seed S]`` prints
:func:`coverage_table` (the table in docs/suites-random-ais.md).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from colav.colregs.encounters import (
    CROSSING_GIVE_WAY,
    CROSSING_STAND_ON,
    HEAD_ON,
    OVERTAKEN,
    OVERTAKING,
    classify,
)
from colav.config import ConfigError
from colav.geometry import wrap_angle
from colav.suites.cases import Case, OwnSpec, TargetSpec, check_case

CLASSES = (HEAD_ON, CROSSING_GIVE_WAY, CROSSING_STAND_ON, OVERTAKING, OVERTAKEN)
"""The COLREG classes (own-ship roles) the generator covers."""

OWN_SPEEDS = (5.0, 7.5, 10.0)
"""Own start speeds [m/s]. Source: colav choice (half, three quarters and full thrust speed)."""

OWN_COURSES = tuple(float(c) for c in range(0, 360, 45))
"""Own courses [deg]. Source: colav choice (issue [2.4]: several own-ship headings)."""

SPEED_RATIOS = {
    HEAD_ON: (0.5, 1.5),
    CROSSING_GIVE_WAY: (0.5, 1.5),
    CROSSING_STAND_ON: (0.5, 1.5),
    OVERTAKING: (0.25, 0.75),
    OVERTAKEN: (1.5, 2.0),
}
"""Target/own speed ratio k per class [-]. Source: DNV trafficgen ``encounter_settings.json``
(see the module docstring)."""

NEAR_MISS_OFFSET = (50.0, 250.0)
"""Range of a near miss's ``cpa_offset`` magnitude [m]. Source: colav choice (below the judge's
351 m risk-of-collision gate, above its 50 m near-miss distance)."""

TARGET_LENGTH, TARGET_BEAM = 100.0, 16.0
"""Target hull [m] (the :class:`~colav.suites.cases.TargetSpec` default)."""

START_RANGE = 1550.0
"""Default ``CaseConfig.start_range`` [m] (the 1500 m sensor + 50 m) that the meet times are
computed for."""

SOURCE = ("colav random encounter generator (colav.suites.random_encounters); class sectors of "
          "colav's COLREG judge (colav.colregs.encounters, preset {preset}); speed ratios after "
          "DNV trafficgen encounter_settings.json (Pedersen et al., ICMASS 2023, "
          "https://github.com/dnv-opensource/ship-traffic-generator)")

_RULES = {
    HEAD_ON: "Rule 14, alter to starboard and pass port to port",
    CROSSING_GIVE_WAY: "Rule 15/16, give way early and pass astern",
    CROSSING_STAND_ON: "Rule 17, stand on (never a port turn towards it)",
    OVERTAKING: "Rule 13, keep clear of the ship overtaken (either side)",
    OVERTAKEN: "Rule 17, stand on while it overtakes",
}

DEFAULTS = dict(max_targets=3, target_shares=None, own_speeds=OWN_SPEEDS, own_courses=OWN_COURSES,
                near_miss_share=0.2, margin_deg=2.0, max_tcpa=900.0, stagger=240.0,
                min_gap=30.0, preset="colav")
"""Generator options and their defaults (the keyword arguments of :func:`random_cases` besides
``episodes`` and ``seed``)."""

_MAX_TRIES = 10_000


# -- options --------------------------------------------------------------------------------------
def _options(**options) -> dict:
    bad = sorted(set(options) - set(DEFAULTS))
    if bad:
        raise ConfigError(f"random suite: unknown option(s) {', '.join(map(repr, bad))}; valid: "
                          f"episodes, seed, {', '.join(DEFAULTS)}")
    o = {**DEFAULTS, **options}
    n = o["max_targets"]
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 10:
        raise ConfigError(f"random suite: max_targets must be a whole number in 1..10, got {n!r}")
    shares = o["target_shares"]
    if shares is None:
        shares = (1.0,) * n
    shares = tuple(float(s) for s in shares)
    if len(shares) != n or any(not (s >= 0.0 and math.isfinite(s)) for s in shares) \
            or sum(shares) <= 0.0:
        raise ConfigError(f"random suite: target_shares must be {n} non-negative weights (one per "
                          f"number of targets 1..{n}), got {o['target_shares']!r}")
    o["target_shares"] = shares
    for key, lo, hi in (("own_speeds", 0.0, 50.0), ("own_courses", -360.0, 360.0)):
        vals = tuple(float(v) for v in o[key])
        if not vals or any(not lo <= v <= hi for v in vals) or (key == "own_speeds"
                                                                 and min(vals) <= 0.0):
            raise ConfigError(f"random suite: {key} must be a non-empty list of values in "
                              f"({lo:g}, {hi:g}], got {o[key]!r}")
        o[key] = vals
    for key, lo, hi in (("near_miss_share", 0.0, 1.0), ("margin_deg", 0.0, 10.0),
                        ("max_tcpa", 60.0, 7200.0), ("stagger", 0.0, 3600.0),
                        ("min_gap", 0.0, 600.0)):
        v = o[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
            raise ConfigError(f"random suite: {key} must be a number in [{lo:g}, {hi:g}], got "
                              f"{v!r}")
        o[key] = float(v)
    _preset(o["preset"])
    return o


@functools.lru_cache(maxsize=None)
def _preset(name: str):
    from colav.colregs.presets import PRESETS

    if name not in PRESETS:
        raise ConfigError(f"random suite: unknown preset {name!r}; valid: {', '.join(PRESETS)}")
    return PRESETS[name]


# -- geometry -------------------------------------------------------------------------------------
def robust_class(beta: float, alpha: float, u_os: float, u_ts: float, preset,
                  margin: float) -> str | None:
    """The class at ``(beta, alpha)`` [deg] if every point of the 3 x 3 grid ``margin`` [deg]
    around it has the same class (every sector limit is a limit on beta or on alpha alone),
    else None."""
    cls = None
    for db in (0.0, -margin, margin):
        for da in (0.0, -margin, margin):
            c = classify(math.radians(beta + db), math.radians(alpha + da), u_os, u_ts, preset)
            if cls is None:
                cls = c
            elif c != cls:
                return None
            if margin == 0.0:
                return cls
    return cls


def _bearing_sector(cls: str, preset, margin: float) -> tuple[float, float]:
    """The bearing interval [deg] drawn for ``cls`` (the classifier's sector less the margin;
    the overtaken sector is given as ``(ot, 360 - ot)``, wrapped when used)."""
    ho, ot, ob = preset.head_on_angle, preset.overtaking_sector, preset.overtaking_bearing
    return {HEAD_ON: (-ho + margin, ho - margin),
            CROSSING_GIVE_WAY: (margin, ot - margin),
            CROSSING_STAND_ON: (-ot + margin, -margin),
            OVERTAKING: (-ob + margin, ob - margin),
            OVERTAKEN: (ot + margin, 360.0 - ot - margin)}[cls]


def collision_courses(beta: float, k: float) -> list[tuple[float, float]]:
    """``(relative course [deg] in [0, 360), closing speed / own speed)`` of the collision
    courses of a target at constant bearing ``beta`` [deg] with speed ratio ``k``: the roots of
    ``k sin(psi - beta) = -sin(beta)`` whose range decreases (closing speed > 0)."""
    s = math.sin(math.radians(beta)) / k
    if abs(s) > 1.0:
        return []
    a = math.degrees(math.asin(s))
    out = []
    for theta in (180.0 + a, -a):
        w = math.cos(math.radians(beta)) - k * math.cos(math.radians(theta))
        if w > 1e-6:
            out.append(((beta + theta) % 360.0, w))
    return out


def start_geometry(rel_course: float, k: float, U: float, meet_time: float,
                   cpa_offset: float = 0.0) -> dict:
    """The target's start relative to the own ship (at the origin, heading 0, speed ``U``):
    placement of :class:`~colav.suites.scenario.CaseScenario` (meeting point ``U t_m`` ahead,
    ``cpa_offset`` to starboard across the target's track) at scale 1. Angles in degrees."""
    from colav.colregs.cpa import cpa

    psi = math.radians(rel_course)
    V = k * U
    vx, vy = V * math.cos(psi), V * math.sin(psi)
    x = U * meet_time - vx * meet_time - cpa_offset * math.sin(psi)
    y = -vy * meet_time + cpa_offset * math.cos(psi)
    beta = math.degrees(wrap_angle(math.atan2(y, x)))
    alpha = math.degrees(wrap_angle(math.atan2(-y, -x) - psi))
    tcpa, dcpa = cpa(np.array([x, y]), np.array([vx - U, vy]))
    return {"bearing": beta, "aspect": alpha, "range": math.hypot(x, y), "tcpa": float(tcpa),
            "dcpa": float(dcpa)}


START_CENTRE = START_RANGE + 0.5 * math.hypot(TARGET_LENGTH, TARGET_BEAM)
"""Centre range [m] at which a target's hull starts just outside the sensor (as
:class:`~colav.suites.scenario.CaseScenario` places the nearest one)."""


def _sensor_time(w: float, U: float) -> float:
    """Time [s] to close from the start range (hull just outside the sensor) at ``w U``."""
    return START_CENTRE / (w * U)


def _draw_target(rng: np.random.Generator, cls: str, U: float, o: dict) -> dict:
    preset, m = _preset(o["preset"]), o["margin_deg"]
    b_lo, b_hi = _bearing_sector(cls, preset, m)
    k_lo, k_hi = SPEED_RATIOS[cls]
    for _ in range(_MAX_TRIES):
        beta = float(wrap_angle(math.radians(rng.uniform(b_lo, b_hi))))
        beta = math.degrees(beta)
        k = float(rng.uniform(k_lo, k_hi))
        ok = []
        for rc, w in collision_courses(beta, k):
            alpha = math.degrees(wrap_angle(math.radians(180.0 + beta - rc)))
            if (robust_class(beta, alpha, U, k * U, preset, m) == cls
                    and _sensor_time(w, U) <= o["max_tcpa"]):
                ok.append((rc, w, alpha))
        if ok:
            rc, w, alpha = ok[int(rng.integers(len(ok)))] if len(ok) > 1 else ok[0]
            return {"class": cls, "bearing": beta, "aspect": alpha, "rel_course": rc,
                    "speed_ratio": k, "closing": w, "sensor_time": _sensor_time(w, U)}
    raise ConfigError(f"random suite: no {cls} geometry found within the options {o}")


def _class_plan(rng: np.random.Generator, index: int, seed: int, o: dict) -> list[str]:
    """The number of targets (from the case's generator) and the class of each: slot ``j`` of
    the five cases of block ``index // 5`` takes the five classes in the order of a permutation
    drawn from ``default_rng([seed, index // 5, j, 1])`` (stratified: every class once per
    block and slot, any combination possible)."""
    shares = np.array(o["target_shares"]) / sum(o["target_shares"])
    n = int(rng.choice(len(shares), p=shares)) + 1
    nc = len(CLASSES)
    return [CLASSES[int(np.random.default_rng([seed, index // nc, j, 1]).permutation(nc)
                        [index % nc])] for j in range(n)]


def _draw(index: int, seed: int, o: dict) -> dict:
    """All draws of case ``index`` (the ``params`` of its :class:`Case`)."""
    rng = np.random.default_rng([seed, index])
    classes = _class_plan(rng, index, seed, o)
    U = float(o["own_speeds"][int(rng.integers(len(o["own_speeds"])))])
    course = float(o["own_courses"][int(rng.integers(len(o["own_courses"])))])
    preset, m = _preset(o["preset"]), o["margin_deg"]
    for _ in range(_MAX_TRIES):
        tg = [_draw_target(rng, cls, U, o) for cls in classes]
        lead = rng.uniform(0.0, o["stagger"], len(tg))
        lead -= lead.min()
        tm = [t["sensor_time"] + float(d) for t, d in zip(tg, lead)]
        if max(tm) > o["max_tcpa"] or (len(tm) > 1 and np.min(np.diff(np.sort(tm)))
                                       < o["min_gap"]):
            continue
        ok = True
        for t, meet in zip(tg, tm):
            off = 0.0
            if rng.uniform() < o["near_miss_share"]:
                off = float(rng.uniform(*NEAR_MISS_OFFSET)) * (1.0 if rng.uniform() < 0.5
                                                               else -1.0)
            g = start_geometry(t["rel_course"], t["speed_ratio"], U, meet, off)
            if (robust_class(g["bearing"], g["aspect"], U, t["speed_ratio"] * U, preset,
                              m) != t["class"] or g["tcpa"] > o["max_tcpa"]):
                ok = False
            t.update(meet_time=meet, cpa_offset=off, bearing_t0=g["bearing"],
                     aspect_t0=g["aspect"], range=g["range"], tcpa=g["tcpa"], dcpa=g["dcpa"])
            del t["sensor_time"]
        if ok:
            break
    else:  # pragma: no cover - the defaults accept within a few tries
        raise ConfigError(f"random suite: case {index} of seed {seed}: no geometry accepted")
    default = {**DEFAULTS, "target_shares": (1.0,) * o["max_targets"]}
    opts = {k: (list(v) if isinstance(v, tuple) else v) for k, v in o.items() if v != default[k]}
    return {"generator": "colav.suites.random_encounters", "seed": int(seed), "index": int(index),
            "own_speed": U, "own_course": course, "n_targets": len(tg), "preset": o["preset"],
            "options": opts, "targets": tg}


# -- cases ----------------------------------------------------------------------------------------
def expected_manoeuvre(roles) -> str:
    """The compliant first action towards targets of the given roles (situation names):
    ``"starboard"`` if any is head-on or a give-way crossing, else ``"either"`` if the own
    ship overtakes one, else ``"stand-on"`` if it stands on for one, else ``"none"``."""
    roles = list(roles)
    if any(r in (HEAD_ON, CROSSING_GIVE_WAY) for r in roles):
        return "starboard"
    if OVERTAKING in roles:
        return "either"
    if any(r in (CROSSING_STAND_ON, OVERTAKEN) for r in roles):
        return "stand-on"
    return "none"


def expected_text(roles) -> str:
    """The expected behaviour in words, one clause per target (``T1``, ``T2``, ...)."""
    return "; ".join(f"T{j + 1} ({r}): {_RULES.get(r, 'no COLREG duty')}"
                     for j, r in enumerate(roles)) + "."


def case_from_params(params: dict) -> Case:
    """The :class:`Case` of the recorded draws ``params`` (a case's ``Case.params``)."""
    U, course = params["own_speed"], params["own_course"]
    targets, roles = [], []
    for j, t in enumerate(params["targets"]):
        roles.append(t["class"])
        targets.append(TargetSpec(
            course=(course + t["rel_course"]) % 360.0, speed_ratio=t["speed_ratio"],
            meet_time=t["meet_time"], cpa_offset=t["cpa_offset"], length=TARGET_LENGTH,
            beam=TARGET_BEAM, name=f"T{j + 1}", role=t["class"]))
    parts = [f"T{j + 1} {t['class']} (bearing {t['bearing']:+.0f} deg, relative course "
             f"{t['rel_course']:.0f} deg, k {t['speed_ratio']:.2f}, TCPA {t['tcpa']:.0f} s"
             + (f", offset {t['cpa_offset']:+.0f} m" if t["cpa_offset"] else "") + ")"
             for j, t in enumerate(params["targets"])]
    case = Case(
        suite="random", id=f"random-{params['index']:04d}",
        source=SOURCE.format(preset=params["preset"]) + f"; seed {params['seed']}, case "
        f"{params['index']}",
        description=f"{len(targets)} target(s), own {U:g} m/s on {course:g} deg: "
        + "; ".join(parts),
        expected=expected_text(roles), expected_manoeuvre=expected_manoeuvre(roles),
        collision_course=all(t["cpa_offset"] == 0.0 for t in params["targets"]),
        own=OwnSpec(course=course, speed=U), targets=tuple(targets), synthetic_traffic=True,
        params=params)
    check_case(case)
    return case


def random_case(index: int, seed: int = 0, **options) -> Case:
    """Case ``index`` of seed ``seed`` alone (equal to ``random_cases(...)[index]``)."""
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or index < 0:
        raise ConfigError(f"random suite: case index must be a whole number >= 0, got {index!r}")
    return case_from_params(_draw(int(index), _seed(seed), _options(**options)))


def _seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"random suite: seed must be a whole number >= 0, got {seed!r}")
    return int(seed)


def random_cases(episodes: int = 500, seed: int = 0, max_targets: int = 3, **options) -> list:
    """The ``random`` suite: ``episodes`` cases of seed ``seed`` (see the module docstring;
    ``options``: the other keys of :data:`DEFAULTS`)."""
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) \
            or not 1 <= episodes <= 1_000_000:
        raise ConfigError(f"random suite: episodes must be a whole number in 1..1000000, got "
                          f"{episodes!r}")
    o = _options(max_targets=max_targets, **options)
    s = _seed(seed)
    return [case_from_params(_draw(k, s, o)) for k in range(int(episodes))]


# -- coverage -------------------------------------------------------------------------------------
BEARING_BINS = tuple(float(b) for b in range(-180, 181, 30))
"""Bearing bin edges [deg] (the bearing histogram)."""
CELL_BEARING_BINS = tuple(float(b) for b in range(-180, 181, 15))
"""Bearing bin edges [deg] of the coverage cells."""
COURSE_BINS = tuple(float(b) for b in range(0, 361, 30))
"""Relative course bin edges [deg]."""
RATIO_BINS = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0)
"""Speed-ratio bin edges [-]."""
TCPA_BINS = (0.0, 120.0, 240.0, 480.0, 900.0)
"""TCPA bin edges [s] (beyond the last: one more bin)."""


def _bin(v: float, edges) -> int:
    i = int(np.searchsorted(edges, v, side="right")) - 1
    return min(max(i, 0), len(edges) - 2)


def _label(edges, i: int, fmt: str = "{:g}") -> str:
    return f"[{fmt.format(edges[i])}, {fmt.format(edges[i + 1])})"


def _cell(t: dict) -> tuple:
    return (t["class"], _bin(t["bearing"], CELL_BEARING_BINS),
            _bin(t["speed_ratio"], RATIO_BINS))


@functools.lru_cache(maxsize=None)
def reachable_cells(preset: str = "colav", margin_deg: float = 2.0, max_tcpa: float = 900.0,
                    own_speeds: tuple = OWN_SPEEDS) -> frozenset:
    """The (class, bearing bin, speed-ratio bin) cells the generator can reach: a scan of the
    collision-course geometry (bearings 1 deg apart, speed ratios 0.02 apart, at the centres of
    the steps in the drawn ranges) with the generator's acceptance test at the highest own
    speed (where the TCPA limit rejects least)."""
    p = _preset(preset)
    cells = set()
    U = max(own_speeds)
    for cls in CLASSES:
        b_lo, b_hi = _bearing_sector(cls, p, margin_deg)
        k_lo, k_hi = SPEED_RATIOS[cls]
        for b in np.arange(b_lo + 0.5, b_hi, 1.0):
            beta = math.degrees(wrap_angle(math.radians(float(b))))
            for k in np.arange(k_lo + 0.01, k_hi, 0.02):
                cell = (cls, _bin(beta, CELL_BEARING_BINS), _bin(float(k), RATIO_BINS))
                if cell in cells:
                    continue
                for rc, w in collision_courses(beta, float(k)):
                    alpha = math.degrees(wrap_angle(math.radians(180.0 + beta - rc)))
                    if (robust_class(beta, alpha, U, k * U, p, margin_deg) == cls
                            and _sensor_time(w, U) <= max_tcpa):
                        cells.add(cell)
                        break
    return frozenset(cells)


def coverage(cases) -> dict:
    """What ``cases`` (of the ``random`` suite) cover: counts per class, number of targets,
    bearing, relative course, speed ratio, TCPA, own speed and course, expected manoeuvre, near
    misses, and the (class x bearing bin x speed-ratio bin) cells covered, of those the
    generator can reach (:func:`reachable_cells`) and of all."""
    cases = list(cases)
    tg = [t for c in cases for t in c.params["targets"]]

    def count(keys, order=None):
        out = {k: 0 for k in (order or [])}
        for k in keys:
            out[k] = out.get(k, 0) + 1
        return out

    def binned(key, edges, fmt="{:g}", over=False):
        labels = [_label(edges, i, fmt) for i in range(len(edges) - 1)]
        if over:
            labels.append(f">= {fmt.format(edges[-1])}")
        vals = []
        for t in tg:
            v = t[key]
            vals.append(labels[-1] if over and v >= edges[-1] else labels[_bin(v, edges)])
        return count(vals, labels)

    first = cases[0].params if cases else {}
    reach = reachable_cells(first.get("preset", "colav"),
                            first.get("options", {}).get("margin_deg", DEFAULTS["margin_deg"]),
                            first.get("options", {}).get("max_tcpa", DEFAULTS["max_tcpa"]),
                            tuple(first.get("options", {}).get("own_speeds", OWN_SPEEDS)))
    covered = {_cell(t) for t in tg}
    total = len(CLASSES) * (len(CELL_BEARING_BINS) - 1) * (len(RATIO_BINS) - 1)
    n_reach = len(reach)
    return {
        "cases": len(cases), "targets": len(tg),
        "class": count((t["class"] for t in tg), CLASSES),
        "missing_classes": [c for c in CLASSES if not any(t["class"] == c for t in tg)],
        "targets_per_case": count(sorted(c.params["n_targets"] for c in cases)),
        "bearing": binned("bearing", BEARING_BINS),
        "relative_course": binned("rel_course", COURSE_BINS),
        "speed_ratio": binned("speed_ratio", RATIO_BINS, "{:.2f}"),
        "tcpa": binned("tcpa", TCPA_BINS, "{:g}", over=True),
        "own_speed": count(sorted(c.params["own_speed"] for c in cases)),
        "own_course": count(sorted(c.params["own_course"] for c in cases)),
        "expected_manoeuvre": count(c.expected_manoeuvre for c in cases),
        "near_miss": sum(1 for t in tg if t["cpa_offset"] != 0.0),
        "cells": {"covered": len(covered & reach), "reachable": n_reach, "total": total,
                  "outside_reachable": len(covered - reach),
                  "fraction": len(covered & reach) / n_reach if n_reach else 0.0,
                  "fraction_of_all": len(covered) / total},
        "cells_per_class": {c: (sum(1 for x in covered & reach if x[0] == c),
                                sum(1 for x in reach if x[0] == c)) for c in CLASSES},
    }


def coverage_table(cases) -> str:
    """:func:`coverage` as markdown tables."""
    cov = coverage(cases)
    n = max(cov["targets"], 1)
    lines = [f"{cov['cases']} cases, {cov['targets']} targets, {cov['near_miss']} near misses "
             f"({100.0 * cov['near_miss'] / n:.1f} % of the targets).", ""]

    def table(title, d, unit="", of=n):
        lines.extend([f"| {title} | count | share |", "|---|---:|---:|"])
        for k, v in d.items():
            lines.append(f"| {k}{unit} | {v} | {100.0 * v / max(of, 1):.1f} % |")
        lines.append("")

    table("class (own-ship role)", cov["class"])
    table("targets per case", cov["targets_per_case"], of=cov["cases"])
    table("own speed [m/s]", cov["own_speed"], of=cov["cases"])
    table("own course [deg]", cov["own_course"], of=cov["cases"])
    table("expected manoeuvre", cov["expected_manoeuvre"], of=cov["cases"])
    table("bearing [deg]", cov["bearing"])
    table("relative course [deg]", cov["relative_course"])
    table("speed ratio k", cov["speed_ratio"])
    table("TCPA at t = 0 [s]", cov["tcpa"])
    c = cov["cells"]
    lines.extend(["| class | (bearing x k) cells covered | reachable |", "|---|---:|---:|"])
    for cls, (a, b) in cov["cells_per_class"].items():
        lines.append(f"| {cls} | {a} | {b} |")
    lines.extend(["", f"Cells (class x 15 deg bearing bin x speed-ratio bin): {c['covered']} of "
                  f"the {c['reachable']} the generator can reach covered "
                  f"({100.0 * c['fraction']:.1f} %); {c['total']} cells in all "
                  f"({100.0 * c['fraction_of_all']:.1f} % of them)."])
    if cov["missing_classes"]:
        lines.append(f"Classes not covered: {', '.join(cov['missing_classes'])}.")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m colav.suites.random_encounters",
                                 description="Coverage table of the random suite (markdown).")
    ap.add_argument("--episodes", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-targets", type=int, default=3)
    a = ap.parse_args(argv)
    print(coverage_table(random_cases(a.episodes, a.seed, a.max_targets)), end="")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
