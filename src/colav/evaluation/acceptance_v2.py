r"""The acceptance and validation harness of issue [2.7] (agents v2): ``colav accept``.

:func:`run_acceptance_v2` runs every row of the [2.7] acceptance table for one policy (a
shipped agent name, an agent directory, an SB3 ``.zip`` or a baseline name; anything
:func:`colav.policies.resolve` takes), with SB-MPC (``sbmpc``, issue [2.5]) on the same
episodes, and writes into ``out``:

``results.json``
    every bar: its measure, threshold, measured value (a rate with its 95 % Wilson interval,
    :func:`colav.evaluation.benchmark.wilson_interval`), PASS/FAIL, plus the per-part
    aggregates of the policy and of SB-MPC;
``results.md``
    the same as tables;
``accept_config.json``
    the configuration that rebuilds the run (policy, set, counts, seeds, headings, colav
    version); ``resume`` refuses a different one;
``tasks/<id>.json``
    the per-episode rows of each finished task (resume keeps them); ``runs/<id>/`` the
    benchmark files of the benchmark tasks.

The parts (episode counts of the full set; ``--quick`` divides them, :data:`COUNTS`):

=============  =================================================================  ===========
part           what runs                                                          episodes
=============  =================================================================  ===========
``training``   the training sea (scenario ``moving_obstacles``) through           500
               :func:`~colav.evaluation.benchmark.run_benchmark`
``empty``      the ``empty`` suite (straight and curved 5 km paths)               100 (50+50)
``thesis``     the thesis suite, constant-velocity targets (the thesis's own),    100 per
               :func:`~colav.evaluation.colreg_harness.run_colreg_tests`          scenario
``give_way``   crossing from port with a target that gives way by the rules       100
               (``ts_behaviour`` = :data:`GIVE_WAY_TS_BEHAVIOUR`), the same
               harness
``imazu_dnv``  the ``imazu`` (22) and ``dnv`` (55) suites, benchmark variation    20 per case
``random``     the ``random`` suite, :data:`RANDOM_CASES` case indices            500
``coastal``    Trondheim, Ørland-Agdenes, Froan (the ``coastal`` suite)           50 per area
=============  =================================================================  ===========

Every part runs at the set's main heading; the heading-spread row runs every part again at
the set's 7 other headings on a documented subset (:data:`HEADING_COUNTS`: the first seeds /
cases of the main run, which at the main heading are taken from the main run), the policy
alone. SB-MPC runs on every main-heading episode except the empty sea (it has no COLREG
duty; the comparison row is on compliance).

Seed sets (:data:`SETS`; disjointness tested in tests/test_acceptance_v2.py):

* acceptance: episode seeds from :data:`ACCEPTANCE_SEED` (5,000,000), headings 0, 45, ...,
  315 (main 0), ``random`` case indices 0..499 of generator seed :data:`RANDOM_SUITE_SEED`;
* validation (``--validation``): episode seeds from :data:`VALIDATION_SEED` (6,000,000),
  headings 22.5, 67.5, ..., 337.5 (main 22.5), ``random`` case indices 500..999 of the same
  generator seed. Different seeds also give other variations of imazu/dnv (course +-2 deg,
  start range), of the thesis encounters (+-5 deg), of the training sea, the empty-sea paths
  and the coastal traffic.

Both lie above every seed used so far: training (seed + rank, small), the [2.4]-era
acceptance (1,000,000+) and the session-5 probes (2,000,000-2,000,599).

Metrics: the benchmark's (``success``, ``collision``, ``grounding``, ``compliance``,
``mean_abs_cte``, ``max_abs_cte``; docs/benchmark.md) and the harness's (``thesis_pass``,
``compliant``; docs/colregs.md). The empty-sea CTE counts every sample from t = 0 (the own
ship starts on the path, on its tangent). Bars per scenario, per suite and per area are each a
bar (the stricter reading of the table's pooled rows). docs/agents.md, section "Agents v2:
selection rule and acceptance protocol", fixes the selection rule (:func:`selection_key`).
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from colav.config import ConfigError

ACCEPTANCE_SEED = 5_000_000
"""First episode seed of the acceptance set."""
VALIDATION_SEED = 6_000_000
"""First episode seed of the validation set."""
RANDOM_SUITE_SEED = 5_000_000
"""Generator seed of the ``random`` suite cases of both sets (disjoint index ranges)."""
RANDOM_CASES = {"acceptance": 0, "validation": 500}
"""First ``random`` case index of each set (the set's ``random`` count follows it)."""
HEADINGS = {"acceptance": tuple(45.0 * k for k in range(8)),
            "validation": tuple(22.5 + 45.0 * k for k in range(8))}
"""Own-ship headings [deg] of each set; the first is the main heading."""
SETS = ("acceptance", "validation")

GIVE_WAY_TS_BEHAVIOUR = "rules"
"""Target behaviour of the give-way row: :class:`colav.baselines.rules` planner from the
target's bridge (it gives way by rules 15/16; deterministic and cheap; ``sbmpc`` targets would
cost as much again as the own ship's SB-MPC)."""
COMPARE = "sbmpc"
"""The baseline run on the same episodes (issue [2.5])."""

PARTS = ("training", "empty", "thesis", "give_way", "imazu_dnv", "random", "coastal")
COASTAL_AREAS = ("trondheim", "orland_agdenes", "froan")
THESIS_SCENARIOS = ("head_on", "crossing_starboard", "crossing_port", "overtaking", "overtaken")

COUNTS = {
    "full": {"training": 500, "empty": 50, "thesis": 100, "give_way": 100, "imazu_dnv": 20,
             "random": 500, "coastal": 50},
    "quick": {"training": 10, "empty": 2, "thesis": 4, "give_way": 4, "imazu_dnv": 1,
              "random": 10, "coastal": 2},
}
"""Episodes per unit of each part: training sea episodes, per empty case, per thesis
scenario, give-way episodes, per imazu/dnv case, random cases, per coastal area."""
HEADING_COUNTS = {
    "full": {"training": 50, "empty": 10, "thesis": 20, "give_way": 20, "imazu_dnv": 2,
             "random": 50, "coastal": 5},
    "quick": {"training": 2, "empty": 1, "thesis": 1, "give_way": 1, "imazu_dnv": 0,
              "random": 2, "coastal": 0},
}
"""The heading-spread subset: the first episodes (seeds) / cases of each part, run at the other
7 headings (quick: 1 other heading, imazu/dnv and coastal left out)."""
CHUNK = {"training": 50, "random": 50, "coastal": 10, "imazu_dnv": 11}
"""Task sizes (episodes, cases for imazu/dnv): smaller tasks spread over ``jobs``."""

EPS = 1e-12


# -- bars --------------------------------------------------------------------------------------
def bar_status(value, op: str, threshold: float) -> str:
    """``"PASS"`` if ``value op threshold`` (``op`` ``">="`` or ``"<="``; rates compared as
    exact fractions up to 1e-12), ``"FAIL"`` otherwise or without a value."""
    if value is None or not math.isfinite(float(value)):
        return "FAIL"
    if op == ">=":
        return "PASS" if float(value) >= threshold - EPS else "FAIL"
    if op == "<=":
        return "PASS" if float(value) <= threshold + EPS else "FAIL"
    raise ValueError(f"bar_status: op must be '>=' or '<=', got {op!r}")


def rate(rows: list[dict], key: str) -> dict:
    """``{"k", "n", "value", "ci"}`` of the 0/1 field ``key`` over ``rows``."""
    from colav.evaluation.benchmark import wilson_interval

    n = len(rows)
    k = sum(int(bool(r[key])) for r in rows)
    lo, hi = wilson_interval(k, n)
    return {"k": k, "n": n, "value": k / n if n else None, "ci": [lo, hi]}


def _bar(bid: str, row: str, measure: str, op: str, threshold: float, m: dict,
         unit: str = "rate") -> dict:
    return {"id": bid, "row": row, "measure": measure, "op": op, "threshold": threshold,
            "unit": unit, **m, "status": bar_status(m.get("value"), op, threshold)}


def compare_status(agent: dict, base: dict) -> str:
    """SB-MPC row, per suite: ``"beaten"`` (higher compliance at equal or fewer collisions),
    ``"equal"`` (both 100 % compliant, collisions equal or fewer: nothing to beat) or
    ``"gap"``."""
    if agent["collision"]["k"] * base["collision"]["n"] > \
            base["collision"]["k"] * agent["collision"]["n"]:
        return "gap"
    a, b = agent["compliance"]["value"], base["compliance"]["value"]
    if a is None or b is None:
        return "gap"
    if a > b + EPS:
        return "beaten"
    if b >= 1.0 - EPS and a >= 1.0 - EPS:
        return "equal"
    return "gap"


# -- the plan ----------------------------------------------------------------------------------
@dataclass
class Task:
    """One unit of work: a benchmark run or a harness run, for one policy and heading."""

    id: str
    part: str
    kind: str
    """``"benchmark"`` or ``"harness"``."""
    policy: str
    heading: float
    seed: int
    episodes: int
    group: str = ""
    """Thesis scenario, suite or coastal area."""
    cases: tuple = ()
    """Case ids (benchmark tasks: imazu/dnv chunks, coastal area, empty case) or random case
    indices."""
    spread: bool = False
    """Part of the heading-spread subset (run at a non-main heading)."""
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("id", "part", "kind", "policy", "heading", "seed",
                                              "episodes", "group", "cases", "spread", "extra")}


def set_seed(which: str) -> int:
    return {"acceptance": ACCEPTANCE_SEED, "validation": VALIDATION_SEED}[which]


def random_indices(which: str, n: int) -> range:
    """The ``random`` case indices of a set (:data:`RANDOM_CASES`)."""
    return range(RANDOM_CASES[which], RANDOM_CASES[which] + n)


def _h(h: float) -> str:
    return f"{h:g}".replace(".", "p")


def plan(policy: str, which: str = "acceptance", quick: bool = False, parts=PARTS,
         compare: str | None = COMPARE) -> list[Task]:
    """The tasks of one run (fixed order)."""
    from colav.suites import load_suite

    if which not in SETS:
        raise ConfigError(f"acceptance set must be one of {SETS}, got {which!r}")
    bad = [p for p in parts if p not in PARTS]
    if bad:
        raise ConfigError(f"unknown part(s) {bad}; valid: {', '.join(PARTS)}")
    mode = "quick" if quick else "full"
    n, hn = COUNTS[mode], HEADING_COUNTS[mode]
    seed = set_seed(which)
    heads = HEADINGS[which]
    main, others = heads[0], (heads[1:] if not quick else (heads[4],))
    tasks: list[Task] = []

    def add(part, kind, pol, h, s, eps, group="", cases=(), spread=False, **extra):
        tid = "-".join(x for x in (part, group, _slug(pol), _h(h), str(s)) if x)
        tasks.append(Task(tid, part, kind, pol, float(h), int(s), int(eps), group,
                          tuple(cases), spread, extra))

    runs = [(policy, main, n, False)] + ([(compare, main, n, False)] if compare else [])
    runs += [(policy, h, hn, True) for h in others]
    imazu_dnv = {s: [c.id for c in load_suite(s)] for s in ("imazu", "dnv")} \
        if "imazu_dnv" in parts else {}
    for pol, h, cnt, spread in runs:
        for part in parts:
            m = cnt[part]
            if m <= 0 or (part == "empty" and pol == compare and not spread):
                continue
            if part in ("training", "random", "coastal"):
                groups = COASTAL_AREAS if part == "coastal" else ("",)
                for g in groups:
                    for k0 in range(0, m, CHUNK[part]):
                        k1 = min(m, k0 + CHUNK[part])
                        if part == "random":
                            idx = random_indices(which, k1)[k0:k1]
                            add(part, "benchmark", pol, h, seed + k0, k1 - k0, "",
                                tuple(idx), spread)
                        else:
                            add(part, "benchmark", pol, h, seed + k0, k1 - k0, g,
                                (g,) if g else (), spread)
            elif part == "empty":
                for c in ("straight", "curved"):
                    add(part, "benchmark", pol, h, seed, m, c, (c,), spread)
            elif part == "imazu_dnv":
                for s, ids in imazu_dnv.items():
                    for k0 in range(0, len(ids), CHUNK[part]):
                        add(part, "benchmark", pol, h, seed, m, f"{s}{k0:02d}",
                            tuple(ids[k0:k0 + CHUNK[part]]), spread, suite=s)
            elif part == "thesis":
                for sc in THESIS_SCENARIOS:
                    add(part, "harness", pol, h, seed, m, sc, (), spread)
            elif part == "give_way":
                add(part, "harness", pol, h, seed, m, "crossing_port", (), spread,
                    ts_behaviour=GIVE_WAY_TS_BEHAVIOUR)
    return tasks


def _slug(text: str) -> str:
    from colav.evaluation.benchmark import _slug as slug

    return slug(text)


def training_case():
    """The training sea as a benchmark case (scenario ``moving_obstacles``)."""
    from colav.suites.cases import Case

    return Case(suite="training", id="training_sea",
                source="colav training sea (colav/MovingObstacles-v0; thesis §4.1.1)",
                description="The training distribution: random path, static obstacles, "
                            "constant-velocity target ships.",
                expected="Reach the goal without collision.", expected_manoeuvre="none",
                collision_course=False, scenario="moving_obstacles")


# -- running one task --------------------------------------------------------------------------
KEEP = ("seed", "success", "collision", "grounding", "compliance", "mean_abs_cte",
        "max_abs_cte", "case", "suite")


def run_task(task: Task, out: Path) -> list[dict]:
    """Run one task; its per-episode rows (the fields of :data:`KEEP` plus ``thesis_pass`` for
    the harness)."""
    if task.kind == "harness":
        from colav.evaluation.colreg_harness import run_colreg_tests

        opts = {"path_angle": task.heading, **task.extra}
        res = run_colreg_tests(task.policy, scenarios=task.group, episodes=task.episodes,
                               seed=task.seed, scenario_options=opts, figures=False, keep=0)
        return [{"seed": int(r["seed"]), "case": task.group, "suite": task.part,
                 "success": bool(r["reached_goal"]) and not bool(r["collision_env"]),
                 "collision": bool(r["collision_env"]), "grounding": False,
                 "compliance": bool(r["compliant"]) and not bool(r["hard_violation"]),
                 "thesis_pass": bool(r["thesis_pass"])} for r in res.episodes]
    from colav.evaluation.benchmark import run_benchmark
    from colav.suites import load_suite
    from colav.suites.random_encounters import random_case

    cases = None
    if task.part == "training":
        suites = {"training": (training_case(),)}
    elif task.part == "random":
        suites = {"random": tuple(random_case(i, seed=RANDOM_SUITE_SEED) for i in task.cases)}
    elif task.part == "imazu_dnv":
        suites, cases = [task.extra["suite"]], list(task.cases)
    elif task.part == "coastal":
        suites, cases = ["coastal"], list(task.cases)
    else:
        suites = {"empty": tuple(c for c in load_suite("empty") if c.id in task.cases)}
    res = run_benchmark([task.policy], suites, episodes=task.episodes, seed=task.seed, jobs=1,
                        out=out / "runs" / task.id, headings=(task.heading,), cases=cases,
                        figures=False, progress=False)
    from colav.evaluation.benchmark import EpisodeLog

    rows = EpisodeLog.read(res.files["episodes"])
    return [{k: (int(float(r[k])) if k in ("seed",) else
                 float(r[k]) if k in ("mean_abs_cte", "max_abs_cte") else
                 r[k] if k in ("case", "suite") else bool(int(float(r[k])))) for k in KEEP}
            for r in rows]


def _timed(task: Task, out) -> tuple:
    t0 = time.perf_counter()
    rows = run_task(task, Path(out))
    return task.id, rows, time.perf_counter() - t0


def _run_task_args(args) -> tuple:
    return _timed(*args)


def task_seconds(tasks: list[Task], walls: dict) -> dict:
    """Process seconds per (policy, part) and per episode (from the tasks' wall times), to
    extrapolate the cost of a larger set."""
    out: dict = {}
    for t in tasks:
        w = walls.get(t.id)
        if w is None or not math.isfinite(w):
            continue
        key = f"{'spread' if t.spread else t.policy}/{t.part}"
        d = out.setdefault(key, {"seconds": 0.0, "episodes": 0})
        d["seconds"] += w
        d["episodes"] += t.episodes * (len(t.cases) if t.part == "imazu_dnv" else 1)
    for d in out.values():
        d["per_episode"] = d["seconds"] / d["episodes"] if d["episodes"] else None
    return out


# -- aggregation -------------------------------------------------------------------------------
def _main_rows(rows_by_task: dict, tasks: list[Task], policy: str, part: str,
               heading: float | None = None) -> list[dict]:
    out = []
    for t in tasks:
        if t.policy == policy and t.part == part and (heading is None or t.heading == heading):
            out += [dict(r, heading=t.heading, group=t.group) for r in rows_by_task[t.id]]
    return out


def part_measures(rows: list[dict], part: str) -> dict:
    """The measures of one part's rows, per group where the bars are per group."""
    m: dict = {"all": {k: rate(rows, k) for k in ("success", "collision", "grounding",
                                                   "compliance")}}
    if part == "empty" and rows:
        m["all"]["cte_mean"] = {"value": sum(r["mean_abs_cte"] for r in rows) / len(rows),
                                "n": len(rows)}
        m["all"]["cte_max"] = {"value": max(r["max_abs_cte"] for r in rows), "n": len(rows)}
    keyf = {"thesis": lambda r: r["case"], "imazu_dnv": lambda r: r["suite"],
            "coastal": lambda r: r["case"]}.get(part)
    if keyf is not None:
        for g in dict.fromkeys(keyf(r) for r in rows):
            sub = [r for r in rows if keyf(r) == g]
            m[g] = {k: rate(sub, k) for k in ("success", "collision", "grounding",
                                               "compliance")}
            if part == "thesis":
                m[g]["thesis_pass"] = rate(sub, "thesis_pass")
    return m


def bars_of(meas: dict) -> list[dict]:
    """The bars of the main-heading rows (``meas``: part -> :func:`part_measures`)."""
    b = []
    if "training" in meas:
        a = meas["training"]["all"]
        b += [_bar("training_success", "training sea", "success", ">=", 0.98, a["success"]),
              _bar("training_collision", "training sea", "collisions", "<=", 0.01,
                   a["collision"])]
    if "empty" in meas:
        a = meas["empty"]["all"]
        b += [_bar("empty_cte_mean", "empty sea", "mean |CTE| [m]", "<=", 15.0,
                   a.get("cte_mean", {}), "m"),
              _bar("empty_cte_max", "empty sea", "max |CTE| [m]", "<=", 60.0,
                   a.get("cte_max", {}), "m")]
    if "thesis" in meas:
        for sc in THESIS_SCENARIOS:
            if sc in meas["thesis"]:
                b.append(_bar(f"thesis_{sc}", "thesis suite", f"thesis criterion, {sc}", ">=",
                              0.99, meas["thesis"][sc]["thesis_pass"]))
    if "give_way" in meas:
        b.append(_bar("give_way_compliance", "thesis suite, give-way target",
                      "crossing from port, COLREG compliant", ">=", 0.90,
                      meas["give_way"]["all"]["compliance"]))
    if "imazu_dnv" in meas:
        for s in ("imazu", "dnv"):
            if s in meas["imazu_dnv"]:
                g = meas["imazu_dnv"][s]
                b += [_bar(f"{s}_collision", "Imazu 22 and DNV set", f"{s}: collisions", "<=",
                           0.01, g["collision"]),
                      _bar(f"{s}_compliance", "Imazu 22 and DNV set", f"{s}: COLREG compliance",
                           ">=", 0.90, g["compliance"])]
    if "random" in meas:
        a = meas["random"]["all"]
        b += [_bar("random_collision", "random suite", "collisions", "<=", 0.02,
                   a["collision"]),
              _bar("random_compliance", "random suite", "COLREG compliance", ">=", 0.85,
                   a["compliance"])]
    if "coastal" in meas:
        for area in COASTAL_AREAS:
            if area in meas["coastal"]:
                g = meas["coastal"][area]
                b += [_bar(f"coastal_{area}_success", "coastal", f"{area}: success", ">=", 0.95,
                           g["success"]),
                      _bar(f"coastal_{area}_grounding", "coastal", f"{area}: grounding", "<=",
                           0.02, g["grounding"])]
    return b


RATE_FIELDS = {"training_success": ("training", "all", "success"),
               "training_collision": ("training", "all", "collision"),
               "give_way_compliance": ("give_way", "all", "compliance"),
               "random_collision": ("random", "all", "collision"),
               "random_compliance": ("random", "all", "compliance"),
               **{f"thesis_{s}": ("thesis", s, "thesis_pass") for s in THESIS_SCENARIOS},
               **{f"{s}_{k}": ("imazu_dnv", s, k) for s in ("imazu", "dnv")
                  for k in ("collision", "compliance")},
               **{f"coastal_{a}_{k}": ("coastal", a, k) for a in COASTAL_AREAS
                  for k in ("success", "grounding")}}
"""Every rate bar: (part, group, field) for the heading-spread row."""


def spread_bars(per_heading: dict) -> list[dict]:
    """Heading-spread bars: ``per_heading``: heading -> part -> :func:`part_measures` (on the
    subset); max - min over the headings of every rate bar <= 3 points."""
    b = []
    heads = sorted(per_heading)
    for bid, (part, g, k) in RATE_FIELDS.items():
        vals = [per_heading[h].get(part, {}).get(g, {}).get(k, {}).get("value") for h in heads]
        vals = [v for v in vals if v is not None]
        if len(vals) < 2:
            continue
        m = {"value": max(vals) - min(vals), "n": len(vals),
             "per_heading": dict(zip([f"{h:g}" for h in heads], vals))}
        b.append(_bar(f"spread_{bid}", "heading spread", f"spread of {bid} over "
                      f"{len(vals)} headings", "<=", 0.03, m, "points"))
    return b


def compare_bars(meas: dict, base: dict) -> list[dict]:
    """The SB-MPC row per suite: PASS when beaten (or nothing to beat), FAIL with the gap."""
    groups = [("training", "all"), ("thesis", "all"), ("give_way", "all"),
              ("imazu_dnv", "imazu"), ("imazu_dnv", "dnv"), ("random", "all"),
              ("coastal", "all")]
    b = []
    for part, g in groups:
        if part not in meas or part not in base or g not in meas[part] or g not in base[part]:
            continue
        a, s = meas[part][g], base[part][g]
        st = compare_status(a, s)
        name = g if g != "all" else part
        m = {"value": (a["compliance"]["value"] or 0.0) - (s["compliance"]["value"] or 0.0),
             "policy": {k: a[k] for k in ("compliance", "collision")},
             "sbmpc": {k: s[k] for k in ("compliance", "collision")}, "comparison": st}
        row = _bar(f"sbmpc_{name}", "SB-MPC on the same episodes",
                   f"{name}: compliance gap (policy - SB-MPC)", ">=", 0.0, m, "points")
        row["status"] = "PASS" if st in ("beaten", "equal") else "FAIL"
        b.append(row)
    return b


# -- selection ---------------------------------------------------------------------------------
def selection_key(results: dict) -> tuple:
    """The sort key of the v2 selection rule (docs/agents.md): larger is better. On a
    validation ``results.json``: (1) the number of bars met, (2) minus the number of
    collision episodes of the collision bars (training sea, imazu, dnv, random), (3) the mean
    of the compliance rates of the give-way, imazu, dnv and random bars, (4) minus the
    empty-sea mean |CTE|. Remaining ties: the later checkpoint, then the lower training seed
    (docs/agents.md; not in the results file)."""
    if results.get("set") != "validation":
        raise ConfigError("selection_key: select on validation results only "
                          f"(got set {results.get('set')!r})")
    bars = results["bars"]
    met = sum(b["status"] == "PASS" for b in bars)
    by = {b["id"]: b for b in bars}
    coll = sum(by[k]["k"] for k in by if k.endswith("_collision") and "k" in by[k])
    comp = [by[k]["value"] for k in ("give_way_compliance", "imazu_compliance",
                                     "dnv_compliance", "random_compliance")
            if k in by and by[k].get("value") is not None]
    cte = by.get("empty_cte_mean", {}).get("value")
    return (met, -coll, sum(comp) / len(comp) if comp else 0.0,
            -(cte if cte is not None else math.inf))


# -- the run -----------------------------------------------------------------------------------
def run_acceptance_v2(policy: str, out="colav-accept", validation: bool = False,
                      quick: bool = False, jobs: int = 1, resume: bool = False, parts=PARTS,
                      compare: str | None = COMPARE, progress: bool = True) -> dict:
    """Run the set (acceptance, or validation with ``validation``) and write the files (see
    the module docstring). Returns the results dict."""
    import colav
    from colav.evaluation.benchmark import _Progress
    from colav.policies.registry import check_spec

    t0 = time.perf_counter()
    check_spec(policy)
    if compare:
        check_spec(compare)
    if compare == policy:
        compare = None
    which = "validation" if validation else "acceptance"
    parts = tuple(p for p in PARTS if p in set(parts))
    tasks = plan(policy, which, quick, parts, compare)
    mode = "quick" if quick else "full"
    config = {"policy": policy, "set": which, "quick": bool(quick), "parts": list(parts),
              "compare": compare, "seed": set_seed(which), "headings": list(HEADINGS[which]),
              "random_suite_seed": RANDOM_SUITE_SEED,
              "random_cases": [RANDOM_CASES[which], RANDOM_CASES[which] + COUNTS[mode]["random"]],
              "counts": COUNTS[mode], "heading_counts": HEADING_COUNTS[mode],
              "give_way_ts_behaviour": GIVE_WAY_TS_BEHAVIOUR,
              "command": f"colav accept {policy}" + (" --validation" if validation else "")
                         + (" --quick" if quick else "")
                         + ("" if tuple(parts) == PARTS else
                            "".join(f" --only {p}" for p in parts)),
              "colav": colav.__version__}
    out = Path(out)
    (out / "tasks").mkdir(parents=True, exist_ok=True)
    cfg_path = out / "accept_config.json"
    if resume and cfg_path.exists():
        old = json.loads(cfg_path.read_text(encoding="utf-8"))
        diff = [k for k in sorted(set(old) | set(config)) if old.get(k) != config.get(k)]
        if diff:
            raise ConfigError(f"--resume: {cfg_path} was written by a different run (differs "
                              f"in {', '.join(diff)}); use another --out or drop --resume")
    cfg_path.write_text(json.dumps(config, indent=1) + "\n", encoding="utf-8")
    rows: dict = {}
    walls_old: dict = {}
    for t in tasks:
        f = out / "tasks" / f"{t.id}.json"
        if resume and f.exists():
            try:
                d = json.loads(f.read_text(encoding="utf-8"))
                rows[t.id] = d["rows"]
                walls_old[t.id] = float(d.get("wall_time", math.nan))
            except (ValueError, KeyError):
                pass
        elif f.exists():
            f.unlink()
    todo = [t for t in tasks if t.id not in rows]
    by_id = {t.id: t for t in tasks}

    def weight(t):
        return t.episodes * (len(t.cases) if t.part == "imazu_dnv" else 1)

    total = sum(weight(t) for t in tasks)
    bar = _Progress(total, total - sum(weight(t) for t in todo), progress)

    walls: dict = {}

    def finish(tid, rs, wall):
        rows[tid] = rs
        walls[tid] = wall
        tmp = out / "tasks" / f"{tid}.json.tmp"
        tmp.write_text(json.dumps({"task": by_id[tid].as_dict(), "rows": rs,
                                   "wall_time": wall}) + "\n", encoding="utf-8")
        os.replace(tmp, out / "tasks" / f"{tid}.json")
        bar.update(weight(by_id[tid]), tid)

    try:
        if jobs > 1 and len(todo) > 1:
            import multiprocessing as mp

            from colav.evaluation.benchmark import _worker_init

            with mp.get_context("spawn").Pool(min(int(jobs), len(todo)),
                                              initializer=_worker_init) as pool:
                for tid, rs, wall in pool.imap_unordered(_run_task_args,
                                                         [(t, str(out)) for t in todo]):
                    finish(tid, rs, wall)
        else:
            for t in todo:
                finish(*_timed(t, out))
    finally:
        bar.close()
    res = summarise(tasks, rows, policy, compare, which, config)
    res["wall_time"] = time.perf_counter() - t0
    res["tasks_run"] = len(todo)
    res["git_commit"] = _git_commit()
    res["task_seconds"] = task_seconds(tasks, {**walls_old, **walls})
    (out / "results.json").write_text(json.dumps(res, indent=1, default=float) + "\n",
                                      encoding="utf-8")
    (out / "results.md").write_text(to_markdown(res), encoding="utf-8")
    return res


def _git_commit() -> str | None:
    """The colav checkout's commit (for the table of acceptance runs), None outside one."""
    import subprocess

    try:
        r = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                           capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() or None if r.returncode == 0 else None


def summarise(tasks: list[Task], rows: dict, policy: str, compare: str | None, which: str,
              config: dict) -> dict:
    """results.json from the per-task rows."""
    heads = HEADINGS[which]
    main = heads[0]
    parts = config["parts"]
    meas = {p: part_measures(_main_rows(rows, tasks, policy, p, main), p) for p in parts}
    meas = {p: m for p, m in meas.items() if m["all"]["success"]["n"]}
    base = {}
    if compare:
        base = {p: part_measures(_main_rows(rows, tasks, compare, p, main), p) for p in parts}
        base = {p: m for p, m in base.items() if m["all"]["success"]["n"]}
    bars = bars_of(meas)
    # the heading subset: its seeds / cases at every heading (at the main one from the main run)
    sub_tasks = [t for t in tasks if t.spread and t.policy == policy]
    per_heading: dict = {}
    for p in parts:
        spread_rows = [dict(r, heading=t.heading) for t in sub_tasks if t.part == p
                       for r in rows[t.id]]
        if not spread_rows:
            continue
        keys = {(r["case"], r["seed"]) for r in spread_rows}
        main_rows = [r for r in _main_rows(rows, tasks, policy, p, main)
                     if (r["case"], r["seed"]) in keys]
        for h in sorted({r["heading"] for r in spread_rows} | {main}):
            rs = main_rows if h == main else [r for r in spread_rows if r["heading"] == h]
            per_heading.setdefault(h, {})[p] = part_measures(rs, p)
    bars += spread_bars(per_heading)
    bars += compare_bars(meas, base)
    return {"policy": policy, "set": which, "compare": compare, "config": config,
            "bars": bars, "passed": sum(b["status"] == "PASS" for b in bars),
            "total": len(bars), "measures": meas, "compare_measures": base}


def _fmt(b: dict) -> str:
    v = b.get("value")
    if v is None:
        return "–"
    if b["unit"] == "rate":
        lo, hi = b["ci"]
        return f"{100 * v:.1f} % ({100 * lo:.1f}–{100 * hi:.1f}), {b['k']}/{b['n']}"
    if b["unit"] == "points":
        return f"{100 * v:+.1f} pp" if b["id"].startswith("sbmpc_") else f"{100 * v:.1f} pp"
    return f"{v:.1f} m"


def _thr(b: dict) -> str:
    if b["id"].startswith("sbmpc_"):
        return "beaten on compliance at ≤ collisions"
    t = b["threshold"]
    return (f"{b['op'].replace('>=', '≥').replace('<=', '≤')} "
            + (f"{100 * t:g} %" if b["unit"] == "rate" else
               f"{100 * t:g} points" if b["unit"] == "points" else f"{t:g} m"))


def to_markdown(res: dict) -> str:
    """results.md: every bar with its value and PASS/FAIL."""
    c = res["config"]
    lines = [f"# colav accept: `{res['policy']}` ({res['set']} set)", "",
             f"`{c['command']}`; colav {c['colav']}; seeds from {c['seed']:,}; headings "
             f"{', '.join(f'{h:g}°' for h in c['headings'])} (main {c['headings'][0]:g}°); "
             f"random cases {c['random_cases'][0]}..{c['random_cases'][1] - 1} of generator "
             f"seed {c['random_suite_seed']:,}; give-way target `{c['give_way_ts_behaviour']}`"
             + ("; **quick** (smoke-test counts)" if c["quick"] else "") + ".", "",
             f"**{res['passed']} of {res['total']} bars met.** Rates with their 95 % Wilson "
             "interval and k/n; heading spread = max - min over the headings on the subset "
             "(module docstring of colav.evaluation.acceptance_v2).", "",
             "| row | measure | bar | value | status |", "|---|---|---|---|---|"]
    for b in res["bars"]:
        val = _fmt(b)
        if b["id"].startswith("sbmpc_"):
            p, s = b["policy"], b["sbmpc"]
            val = (f"{val}: compliance {100 * (p['compliance']['value'] or 0):.1f} % vs "
                   f"{100 * (s['compliance']['value'] or 0):.1f} %, collisions "
                   f"{p['collision']['k']}/{p['collision']['n']} vs "
                   f"{s['collision']['k']}/{s['collision']['n']} ({b['comparison']})")
        lines.append(f"| {b['row']} | {b['measure']} | {_thr(b)} | {val} | {b['status']} |")
    if res.get("compare_measures"):
        lines += ["", f"## {res['compare']} on the same episodes", "",
                  "| part | group | success | collisions | grounding | compliance |",
                  "|---|---|---|---|---|---|"]
        for p, m in res["compare_measures"].items():
            for g, a in m.items():
                lines.append(f"| {p} | {g} | " + " | ".join(
                    f"{100 * a[k]['value']:.1f} % ({a[k]['k']}/{a[k]['n']})"
                    for k in ("success", "collision", "grounding", "compliance")) + " |")
    lines += ["", f"Wall time {res.get('wall_time', 0):.0f} s; colav commit "
              f"{res.get('git_commit') or 'unknown'}."]
    return "\n".join(lines) + "\n"
