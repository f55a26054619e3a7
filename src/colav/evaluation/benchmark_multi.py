r"""``colav benchmark --multi``: self-play, one policy in every seat of a multi-ship case.

:func:`run_multi_benchmark` runs each policy spec (:func:`colav.policies.resolve`: a shipped
agent, a scripted policy, a classical baseline) in *every* seat of the multi-ship env
(:class:`colav.multi.core.MultiShipCore`, ``scenario="case"``) on each case of the named suites:
the case's own ship and each of its target ships are steered ships, each target on its own path
through its meeting point with the own ship (:func:`colav.multi.scenes.world_scene`), every ship
judged from its own bridge against every other (:meth:`MultiShipCore.verdicts`). All seats are
learner seats of the core, driven here by one instance of the policy per seat (reset on the
seat's view, :class:`colav.multi.core.SeatView`, as the core does for its fixed-policy seats),
so the core needs no change for self-play.

Episodes: for a geometric suite (``imazu``) the episodes of a case are the seeds
``seed + k``, ``k < episodes``, with the benchmark's per-episode variation
(:data:`colav.evaluation.benchmark.GEOMETRIC_VARIATION`, none with ``exact``); the ``random``
suite's cases are episodes themselves: its first ``episodes`` cases (``random-0000``, ...,
those of the shipped seed-0 suite that :func:`colav.suites.find_case` knows), each once, seed
``seed + index``.

Written into ``out``:

``ships.csv``
    one row per ship and episode (:data:`SHIP_COLUMNS`): its outcome (collision, goal,
    timeout), its smallest hull clearance to any other ship, and its verdicts reduced as the
    single-ship benchmark does (compliant = every verdict compliant, the mean COLREG score over
    the applicable ones, any hard violation, the situation against each other ship);
``pairs.csv``
    one row per pair of ships and episode (:data:`PAIR_COLUMNS`): whether their hulls touched,
    their smallest hull clearance [m] over the episode, and each side's situation, compliance,
    score and hard-violation flag as judged from its own bridge, with ``roles_agree`` (the two
    situations are each other's counterpart: head-on/head-on, give-way/stand-on,
    overtaking/overtaken, none/none);
``summary.json``
    per policy x suite (:func:`summarise`), per policy x suite x pair type
    (:func:`pair_summary`), per situation as each bridge judged it (:func:`situation_summary`)
    and per case;
``selfplay.md``
    the tables of :func:`markdown`;
``multi_config.json``
    the run's configuration.
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from colav.config import ConfigError

MULTI_SUITES = ("imazu", "random")
"""The suites ``--multi`` runs by default."""

RANDOM_CASES = 500
"""Cases of the random suite that :func:`colav.suites.find_case` (and so the multi-ship env)
knows: the suite's default ``random_cases(episodes=500, seed=0)``."""

COUNTERPART = {"head_on": "head_on", "crossing_give_way": "crossing_stand_on",
               "crossing_stand_on": "crossing_give_way", "overtaking": "overtaken",
               "overtaken": "overtaking", "none": "none"}
"""The situation the other ship should see (COLREG rules 13-15: each role has its mirror)."""

PAIR_TYPES = {"crossing_give_way": "crossing", "crossing_stand_on": "crossing",
              "overtaking": "overtaking", "overtaken": "overtaking"}
"""The pair type of a counterpart situation (head-on and none are their own)."""

SHIP_COLUMNS = ("policy", "suite", "case", "heading", "episode", "seed", "ship", "n_ships",
                "collision", "reached_goal", "timeout", "steps", "min_separation", "judged",
                "compliance", "mean_score", "hard_violation", "situations")
PAIR_COLUMNS = ("policy", "suite", "case", "heading", "episode", "seed", "ship_a", "ship_b",
                "collision", "min_separation", "pair_type", "roles_agree", "a_situation",
                "a_compliant", "a_score", "a_hard_violation", "b_situation", "b_compliant",
                "b_score", "b_hard_violation", "compliant_sides")


def pair_type(sa: str, sb: str) -> str:
    """The pair's encounter type from both bridges: ``head_on``, ``crossing``, ``overtaking``,
    ``none`` when the two situations are counterparts (:data:`COUNTERPART`), else
    ``mismatch``."""
    if COUNTERPART.get(sa) != sb:
        return "mismatch"
    return PAIR_TYPES.get(sa, sa)


def _score(v) -> float:
    return float(v.colreg_score) if v.applicable and math.isfinite(v.colreg_score) else math.nan


def _verdict_of(verdicts, others, b: int):
    """Ship ``a``'s verdict against vessel ``b`` (``others``: a's other vessels in order)."""
    return verdicts[list(others).index(b)]


@dataclass
class EpisodeResult:
    ships: list
    pairs: list


def selfplay_episodes(policy: str, suite: str, case_id: str, seeds, heading: float = 0.0,
                      variation: dict | None = None) -> EpisodeResult:
    """Self-play episodes of one case: ``policy`` in every seat, one episode per seed.

    Returns the rows of ``ships.csv`` and ``pairs.csv`` (without the policy/suite/case
    columns' run-level ``episode`` numbering: ``episode`` is the index into ``seeds``)."""
    from colav.colregs.cpa import hull_clearance
    from colav.multi.core import MultiShipCore, SeatView
    from colav.policies import resolve

    core = MultiShipCore(scenario="case", suite=suite, case=case_id, heading=float(heading),
                         scenario_options=dict(variation or {}))
    n = core.n_seats
    if len(core.learners) != n or n < 2:
        raise ConfigError(f"benchmark --multi: case {suite}/{case_id} has {n} ship(s); "
                          "self-play needs two or more steered ships")
    try:
        pols = [resolve(policy)[0] for _ in range(n)]
    except (ValueError, TypeError, FileNotFoundError) as exc:
        raise ConfigError(f"benchmark --multi: policy {policy!r}: {exc}") from None
    ships, pairs = [], []
    base = {"policy": policy, "suite": suite, "case": case_id, "heading": float(heading)}
    for ep, seed in enumerate(seeds):
        obs, _ = core.reset(int(seed))
        for s, pol in zip(core.learners, pols):
            reset = getattr(pol, "reset", None)
            if callable(reset):
                reset(SeatView(core, core.member[s]))
        P, H = [core.P.copy()], [core.H.copy()]
        outcome = [None] * n
        verdicts = [None] * n
        steps = np.zeros(n, int)
        k = 0
        while core.active[core.learner_members].any():
            live = core.active[core.learner_members]
            a = np.zeros((n, 2))
            for i in np.flatnonzero(live):
                a[i] = np.asarray(pols[i].act(obs[i]), np.float64).reshape(-1)
            obs, _, term, trunc, info = core.step_arrays(a)
            k += 1
            P.append(core.P.copy())
            H.append(core.H.copy())
            for i in np.flatnonzero(term | trunc):
                outcome[i] = ("collision" if info["collision"][i] else
                              "goal" if info["reached_goal"][i] else "timeout")
                steps[i] = k
                verdicts[i] = info["verdicts"][i]
        P, H = np.array(P), np.array(H)
        L, B = core.lengths, core.beams
        clear = {}
        for a_ in range(n):
            for b_ in range(a_ + 1, n):
                c = hull_clearance(P[:, a_], H[:, a_], L[a_], B[a_], P[:, b_], H[:, b_], L[b_],
                                   B[b_])
                clear[a_, b_] = clear[b_, a_] = float(c.min())
        row0 = {**base, "episode": ep, "seed": int(seed)}
        for i in range(n):
            vs = verdicts[i] or []
            judged = [v for v in vs if v.applicable]
            scores = [_score(v) for v in judged if math.isfinite(_score(v))]
            ships.append({
                **row0, "ship": f"ship_{i}", "n_ships": n,
                "collision": int(outcome[i] == "collision"),
                "reached_goal": int(outcome[i] == "goal"),
                "timeout": int(outcome[i] == "timeout"), "steps": int(steps[i]),
                "min_separation": min(clear[i, j] for j in range(n) if j != i),
                "judged": len(judged), "compliance": int(all(v.compliant for v in vs)),
                "mean_score": float(np.mean(scores)) if scores else math.nan,
                "hard_violation": int(any(v.hard_violation for v in vs)),
                "situations": json.dumps([v.situation for v in vs])})
        for a_ in range(n):
            for b_ in range(a_ + 1, n):
                va = _verdict_of(verdicts[a_], core.others[core.member[a_]], b_)
                vb = _verdict_of(verdicts[b_], core.others[core.member[b_]], a_)
                pairs.append({
                    **row0, "ship_a": f"ship_{a_}", "ship_b": f"ship_{b_}",
                    "collision": int(clear[a_, b_] <= 0.0),
                    "min_separation": clear[a_, b_],
                    "pair_type": pair_type(va.situation, vb.situation),
                    "roles_agree": int(COUNTERPART.get(va.situation) == vb.situation),
                    "a_situation": va.situation, "a_compliant": int(va.compliant),
                    "a_score": _score(va), "a_hard_violation": int(va.hard_violation),
                    "b_situation": vb.situation, "b_compliant": int(vb.compliant),
                    "b_score": _score(vb), "b_hard_violation": int(vb.hard_violation),
                    "compliant_sides": int(va.compliant) + int(vb.compliant)})
    return EpisodeResult(ships, pairs)


# -- aggregation -------------------------------------------------------------------------------
def _mean(values) -> float:
    v = [float(x) for x in values if x == x]
    return float(np.mean(v)) if v else math.nan


def summarise(ship_rows, pair_rows, keys=("policy", "suite")) -> list[dict]:
    """One row per group of ``keys``: episodes (one per case, heading and seed, so runs
    with other seeds can be tabulated together), ship-episodes, the share of episodes with any
    collision, the ships' collision / goal / compliance rates, the share of episodes in which
    every ship complied, the mean score, and the pairs' collision, both-sides-compliant and
    roles-agree rates, the smallest and the median pair clearance [m]."""
    groups: dict = {}
    for r in ship_rows:
        groups.setdefault(tuple(r[k] for k in keys), ([], []))[0].append(r)
    for r in pair_rows:
        groups.setdefault(tuple(r[k] for k in keys), ([], []))[1].append(r)
    out = []
    for key, (ships, pairs) in groups.items():
        eps: dict = {}
        for r in ships:
            eps.setdefault((r["case"], r["heading"], r["seed"]), []).append(r)
        ns, npairs = len(ships), len(pairs)
        sep = [p["min_separation"] for p in pairs]
        out.append({
            **dict(zip(keys, key)), "episodes": len(eps), "ships": ns,
            "episode_collisions": sum(any(r["collision"] for r in e) for e in eps.values()),
            "ship_collisions": sum(int(r["collision"]) for r in ships),
            "pair_collisions": sum(int(p["collision"]) for p in pairs),
            "episode_collision": _frac(any(r["collision"] for r in e) for e in eps.values()),
            "ship_collision": _frac(r["collision"] for r in ships),
            "ship_goal": _frac(r["reached_goal"] for r in ships),
            "ship_compliance": _frac(r["compliance"] for r in ships),
            "episode_compliance": _frac(all(r["compliance"] for r in e) for e in eps.values()),
            "mean_score": _mean(r["mean_score"] for r in ships),
            "pairs": npairs, "pair_collision": _frac(p["collision"] for p in pairs),
            "pair_both_compliant": _frac(p["compliant_sides"] == 2 for p in pairs),
            "pair_roles_agree": _frac(p["roles_agree"] for p in pairs),
            "min_separation": float(min(sep)) if sep else math.nan,
            "median_pair_separation": float(np.median(sep)) if sep else math.nan})
    return out


def _frac(flags) -> float:
    f = [bool(x) for x in flags]
    return sum(f) / len(f) if f else math.nan


def pair_summary(pair_rows) -> list[dict]:
    """Per policy x suite x pair type: pairs, collisions, how many had 2 / 1 / 0 compliant
    sides, and the smallest and median clearance [m]."""
    groups: dict = {}
    for p in pair_rows:
        groups.setdefault((p["policy"], p["suite"], p["pair_type"]), []).append(p)
    out = []
    for (pol, suite, kind), ps in sorted(groups.items()):
        sep = [p["min_separation"] for p in ps]
        out.append({"policy": pol, "suite": suite, "pair_type": kind, "pairs": len(ps),
                    "collisions": sum(p["collision"] for p in ps),
                    **{f"sides_{k}": sum(p["compliant_sides"] == k for p in ps)
                       for k in (2, 1, 0)},
                    "min_separation": float(min(sep)),
                    "median_separation": float(np.median(sep))})
    return out


def situation_summary(pair_rows) -> list[dict]:
    """Per policy x suite x situation (as one bridge judged it): verdicts, the share
    compliant and the share with a hard violation (both sides of every pair counted)."""
    groups: dict = {}
    for p in pair_rows:
        for side in ("a", "b"):
            key = (p["policy"], p["suite"], p[f"{side}_situation"])
            groups.setdefault(key, []).append((p[f"{side}_compliant"],
                                               p[f"{side}_hard_violation"]))
    return [{"policy": pol, "suite": suite, "situation": sit, "verdicts": len(v),
             "compliant": _frac(c for c, _ in v), "hard_violation": _frac(h for _, h in v)}
            for (pol, suite, sit), v in sorted(groups.items())]


def _pct(x) -> str:
    return "–" if x != x else f"{100 * x:.0f} %"


def markdown(summary, pairs_by_type, per_case=None, situations=None) -> str:
    """The self-play tables: per policy x suite, per pair type, (``situations``) per situation
    and (``per_case``) per case."""
    lines = ["| policy | suite | episodes | ships | episodes with a collision | ships collided "
             "| ships at goal | ships compliant | episodes all compliant | mean score | pairs "
             "both compliant | roles agree | min / median pair clearance [m] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in summary:
        lines.append(
            f"| {r['policy']} | {r['suite']} | {r['episodes']} | {r['ships']} | "
            f"{r['episode_collisions']} ({_pct(r['episode_collision'])}) | "
            f"{r['ship_collisions']} ({_pct(r['ship_collision'])}) | {_pct(r['ship_goal'])} | "
            f"{_pct(r['ship_compliance'])} | "
            f"{_pct(r['episode_compliance'])} | "
            f"{r['mean_score']:.2f} | {_pct(r['pair_both_compliant'])} | "
            f"{_pct(r['pair_roles_agree'])} | {r['min_separation']:.0f} / "
            f"{r['median_pair_separation']:.0f} |")
    lines += ["", "| policy | suite | pair type | pairs | collisions | both sides compliant | "
              "one side | neither | min / median clearance [m] |",
              "|---|---|---|---:|---:|---:|---:|---:|---:|"]
    for r in pairs_by_type:
        lines.append(f"| {r['policy']} | {r['suite']} | {r['pair_type']} | {r['pairs']} | "
                     f"{r['collisions']} | {r['sides_2']} | {r['sides_1']} | {r['sides_0']} | "
                     f"{r['min_separation']:.0f} / {r['median_separation']:.0f} |")
    if situations:
        lines += ["", "| policy | suite | situation (own bridge) | verdicts | compliant | "
                  "hard violation |", "|---|---|---|---:|---:|---:|"]
        for r in situations:
            lines.append(f"| {r['policy']} | {r['suite']} | {r['situation']} | "
                         f"{r['verdicts']} | {_pct(r['compliant'])} | "
                         f"{_pct(r['hard_violation'])} |")
    if per_case:
        pols = list(dict.fromkeys(r["policy"] for r in per_case))
        rows: dict = {}
        for r in per_case:
            rows.setdefault((r["suite"], r["case"]), {})[r["policy"]] = r
        lines += ["", "Per case: episodes with a collision / ships compliant / pairs both "
                  "compliant.", "",
                  "| case | ships | " + " | ".join(pols) + " |",
                  "|---|---:|" + "---|" * len(pols)]
        for (suite, case), by in rows.items():
            if suite == "random":
                continue
            n = next(iter(by.values()))
            cells = [f"{_pct(by[p]['episode_collision'])} / {_pct(by[p]['ship_compliance'])} "
                     f"/ {_pct(by[p]['pair_both_compliant'])}" if p in by else "–"
                     for p in pols]
            lines.append(f"| {case} | {n['ships'] // max(n['episodes'], 1)} | "
                         + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def read_rows(*dirs) -> tuple[list, list]:
    """The ship and pair rows of ``ships.csv`` / ``pairs.csv`` in run directories ``dirs``
    (numbers parsed; the pair type recomputed from the two situations), e.g. to tabulate
    several runs together with :func:`summarise` and :func:`markdown`."""
    ints = {"episode", "seed", "n_ships", "collision", "reached_goal", "timeout", "steps",
            "judged", "compliance", "hard_violation", "roles_agree", "a_compliant",
            "b_compliant", "a_hard_violation", "b_hard_violation", "compliant_sides"}
    floats = {"heading", "min_separation", "mean_score", "a_score", "b_score"}

    def parse(row):
        return {k: int(v) if k in ints else float(v) if k in floats else v
                for k, v in row.items()}

    ships, pairs = [], []
    for d in dirs:
        with open(Path(d) / "ships.csv", encoding="utf-8") as f:
            ships += [parse(r) for r in csv.DictReader(f)]
        with open(Path(d) / "pairs.csv", encoding="utf-8") as f:
            for r in csv.DictReader(f):
                r = parse(r)
                r["pair_type"] = pair_type(r["a_situation"], r["b_situation"])
                pairs.append(r)
    return ships, pairs


# -- the run -----------------------------------------------------------------------------------
@dataclass
class MultiResult:
    files: dict
    summary: list
    pair_summary: list
    wall_time: float
    notes: list = field(default_factory=list)


def plan(suites, episodes: int, seed: int, cases=None) -> list[tuple]:
    """The (suite, case id, seeds, variation key) units of a run, in output order."""
    from colav.suites import SUITES, load_suite

    units = []
    for name in suites:
        if name not in SUITES:
            raise ConfigError(f"benchmark --multi: unknown suite {name!r}; valid: "
                              f"{', '.join(MULTI_SUITES)}")
        if name == "random":
            if episodes > RANDOM_CASES:
                raise ConfigError(f"benchmark --multi: the random suite has {RANDOM_CASES} "
                                  f"cases for the multi-ship env (its seed-0 suite); got "
                                  f"--episodes {episodes}")
            cs = load_suite("random", episodes=int(episodes))
            ids = [c.id for c in cs]
            for i, c in enumerate(ids):
                if cases is None or c in cases:
                    units.append((name, c, (seed + i,)))
            continue
        cs = load_suite(name)
        if any(c.scenario is not None for c in cs):
            raise ConfigError(f"benchmark --multi: suite {name!r} has scenario cases; self-play "
                              f"runs the geometric suites ({', '.join(MULTI_SUITES)})")
        for c in cs:
            if cases is None or c.id in cases:
                units.append((name, c.id, tuple(seed + k for k in range(episodes))))
    if not units:
        raise ConfigError(f"benchmark --multi: no case of {', '.join(suites)} matches --cases "
                          f"{','.join(cases or [])}")
    return units


def _write_csv(path: Path, columns, rows) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(columns))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def run_multi_benchmark(policies, suites=MULTI_SUITES, episodes: int = 5, seed: int = 0,
                        out="colav-benchmark-multi", headings=(0.0,), exact: bool = False,
                        cases=None, progress=None) -> MultiResult:
    """Self-play of every policy on every case of ``suites`` at every heading (see the
    module docstring); ``progress(text)`` is called after each case."""
    from colav.evaluation.benchmark import GEOMETRIC_VARIATION

    t0 = time.time()
    policies, suites = list(policies), list(suites)
    if not policies:
        raise ConfigError("benchmark --multi: name at least one policy")
    units = plan(suites, int(episodes), int(seed), cases)
    ships, pairs = [], []
    for pol in policies:
        for suite, cid, seeds in units:
            var = {} if exact or suite == "random" else dict(GEOMETRIC_VARIATION)
            for h in headings:
                r = selfplay_episodes(pol, suite, cid, seeds, h, var)
                ships += r.ships
                pairs += r.pairs
                if progress:
                    col = sum(p["collision"] for p in r.pairs)
                    ok = sum(s["compliance"] for s in r.ships)
                    progress(f"{pol} {suite}/{cid} heading {h:g}: {len(seeds)} episode(s), "
                             f"{col} pair collision(s), {ok}/{len(r.ships)} ships compliant, "
                             f"{time.time() - t0:.0f} s")
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    summ = summarise(ships, pairs)
    by_type = pair_summary(pairs)
    per_case = summarise(ships, pairs, keys=("policy", "suite", "case"))
    files = {"ships": d / "ships.csv", "pairs": d / "pairs.csv", "summary": d / "summary.json",
             "markdown": d / "selfplay.md", "config": d / "multi_config.json"}
    _write_csv(files["ships"], SHIP_COLUMNS, ships)
    _write_csv(files["pairs"], PAIR_COLUMNS, pairs)
    sits = situation_summary(pairs)
    files["summary"].write_text(json.dumps(
        {"summary": summ, "pair_types": by_type, "situations": sits, "cases": per_case},
        indent=1, default=float).replace("NaN", "null"), encoding="utf-8")
    files["markdown"].write_text(markdown(summ, by_type, per_case, sits), encoding="utf-8")
    files["config"].write_text(json.dumps(
        {"policies": policies, "suites": suites, "episodes": int(episodes), "seed": int(seed),
         "headings": [float(h) for h in headings], "exact": bool(exact),
         "cases": list(cases) if cases else None,
         "variation": {} if exact else dict(GEOMETRIC_VARIATION)}, indent=1),
        encoding="utf-8")
    return MultiResult(files, summ, by_type, time.time() - t0)


__all__ = ["COUNTERPART", "MULTI_SUITES", "MultiResult", "PAIR_COLUMNS", "PAIR_TYPES",
           "RANDOM_CASES", "SHIP_COLUMNS", "markdown", "pair_summary", "pair_type", "plan",
           "read_rows", "run_multi_benchmark", "selfplay_episodes", "situation_summary",
           "summarise"]
