r"""``colav benchmark``: policies x suites x cases x headings, one table row per episode.

:func:`run_benchmark` runs every policy on every case of the named suites
(:data:`colav.suites.SUITES`) at every own-ship heading (the whole scene rotated), judges each
episode with the COLREG judge (:func:`colav.colregs.judge.judge_episode`) and writes into
``out``:

``episodes.csv``
    one row per episode (:func:`episode_row`): its identity and seed, the scenario's drawn
    parameters (``param_*``, flattened; lists as JSON), the outcome (success, collision,
    grounding, near miss, timeout), the minimum separation (m and own lengths), the path-length
    and time ratios and the judge reduced to one episode (compliance, mean COLREG score, each
    hard-violation flag, the situation of every target);
``summary.json``
    a list of rows, one per policy x suite (:func:`aggregate`): rates with 95 % Wilson
    intervals (:func:`wilson_interval`), mean COLREG score, separations, ratios and, with
    several headings, the spread (max - min over headings) of every rate;
``cases.json``
    the same aggregation per policy x suite x case;
``leaderboard.md``
    the tables of both (:func:`leaderboard_markdown`), per case for the Imazu and DNV suites;
``figures/grid_<suite>*.png``
    a trajectory thumbnail per case (rows) and policy (columns)
    (:mod:`colav.plotting.benchmark_grid`; needs matplotlib);
``records/``
    the recorded first episode of every (policy, case) at the figure heading (observations
    dropped), from which the figures are drawn;
``benchmark_config.json``
    the run's configuration; ``resume=True`` refuses a different one.

Episodes: for each work unit (policy, suite, case, heading) the episodes are the seeds
``seed + k``, ``k < episodes``, recorded by
:func:`colav.evaluation.batch_rollout.record_episodes` in one env of the case
(:func:`colav.suites.case_env_kwargs`). The cases of :data:`EPISODE_SUITES` (``random``) are
episodes themselves: ``episodes`` is their number, each runs once (seed ``seed + index``).
Work units run in ``jobs`` processes (spawn); their rows are appended to ``episodes.csv`` as
each finishes, and when all are done the file is rewritten in the fixed order
policy, suite, case, heading, episode, so the outputs are identical for any ``jobs``.
Everything is aggregated from the rows read back from that file, so a resumed run gives the
same files as an uninterrupted one.

Metric definitions (docs/benchmark.md; the field's conventions in the standard-suites
reference, appendix 3.3 of colav's research notes):

* success: the goal reached with no collision (:func:`colav.episode_stats.is_success`);
  collision: any hull contact (the env's); grounding: a collision with land; timeout: the step
  limit reached (truncation);
* minimum separation: the smallest hull-to-hull clearance to any target ship over the episode
  [m] (the judge's ``hull`` distance measure), also in own-ship lengths (12.55 m);
  ``min_centre_distance`` is the centre-to-centre one (RL_CORALL's
  ``min ||p_OS - p_TS||``);
* near miss: minimum separation below the judge preset's ``r_nm`` (50 m = 4 L in ``colav``)
  without a collision (Hagen et al. 2022's near-miss ladder);
* path-length ratio: distance sailed / length of the reference path; time ratio: episode
  time / (path length / start speed). Aggregated over the successful episodes only;
* path following: ``mean_abs_cte`` and ``max_abs_cte``, the mean and the largest |cross-track
  error| [m] over every sample of the episode, t = 0 included (no start transient is left
  out: :func:`colav.evaluation.records.episode_statistics`); aggregated as ``cte_mean`` (the
  mean of the episodes' means) and ``cte_max`` (the largest of their maxima), over all
  episodes;
* compliance: every verdict of the episode compliant (score >= tau and no hard violation);
  mean score: the mean COLREG score over the applicable verdicts (episodes with none are left
  out of the mean);
* rates carry the Wilson (1927) score interval at 95 %.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from colav.config import ConfigError

RATES = ("success", "collision", "near_miss", "grounding", "timeout", "compliance")
"""The per-episode 0/1 outcomes aggregated as rates with Wilson intervals."""

FLAGS = ("collision", "near_miss", "starboard_to_starboard", "crossed_ahead",
         "stand_on_port_turn", "stand_on_manoeuvre")
"""The judge's hard-violation flags (:data:`colav.colregs.judge.VIOLATIONS` and colav's rule
17(a)(i) flag ``stand_on_manoeuvre``); column ``v_<flag>`` is their OR over the targets."""

PER_CASE_SUITES = ("imazu", "imazu-colavsim", "dnv")
"""Suites whose leaderboard carries a per-case table."""

EPISODE_SUITES = ("random",)
"""Suites whose cases are episodes: loaded with ``episodes`` and ``seed``, each run once."""

GEOMETRIC_VARIATION = {"course_variation": 2.0, "range_variation": 0.25}
"""Per-episode variation of a geometric case (:class:`colav.suites.scenario.CaseConfig`
fields) unless ``exact``: each target course +-2 deg about its meeting point, start ranges
x U(1, 1.25). The thesis encounters vary +-5 deg in their own scenario. Source: colav
choice (issue [2.4])."""

Z95 = 1.959963984540054
"""Two-sided 95 % standard-normal quantile."""

OWN_LENGTH = 12.55
"""Own-ship length [m] (CyberShip II scaled, the env's hull) when a record does not say."""

BASE_COLUMNS = (
    "policy", "policy_name", "suite", "case", "heading", "episode", "seed",
    "expected_manoeuvre", "success", "collision", "grounding", "ship_collision", "near_miss",
    "timeout", "steps", "time", "progress", "min_separation", "min_separation_L",
    "min_centre_distance", "min_obstacle_distance", "path_length", "sailed_distance",
    "path_ratio", "time_ratio", "mean_abs_cte", "max_abs_cte", "judged", "compliance",
    "mean_score", "hard_violation", *(f"v_{f}" for f in FLAGS), "situations", "case_params")
"""The fixed columns of ``episodes.csv``, in order; the scenario's ``param_*`` columns follow,
sorted."""

FILES = ("episodes.csv", "summary.json", "cases.json", "leaderboard.md",
         "benchmark_config.json")


# -- statistics --------------------------------------------------------------------------------
def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion ``k / n`` (Wilson 1927, JASA 22:209):
    ``(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)``; ``(0, 1)`` when ``n = 0``."""
    if n <= 0:
        return 0.0, 1.0
    if not 0 <= k <= n:
        raise ValueError(f"wilson_interval: need 0 <= k <= n, got k={k}, n={n}")
    p = k / n
    z2 = z * z
    den = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / den
    half = z / den * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n))
    # exact at the ends: 0/n has lower bound 0 and n/n upper bound 1 (not 1 - 1e-16)
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else
                                                          min(1.0, centre + half))


def min_separation(rec) -> float:
    """Smallest hull-to-hull clearance [m] between the own ship and any target ship over the
    episode (0 at contact, inf without targets); samples where a ship has no position (a track
    not begun) are left out.

    Exact, but the hull polygons are built only at the samples that can hold the minimum: each
    hull lies within its half-diagonal of its centre and contains it, so a sample's clearance
    is at least its centre distance minus both half-diagonals and at most its centre distance;
    samples whose lower bound exceeds the smallest centre distance are skipped."""
    from colav.colregs.cpa import hull_clearance

    pos = np.asarray(rec.ship_pos, float)
    if not pos.shape[1]:
        return math.inf
    own = np.asarray(rec.own, float)
    head = np.asarray(rec.ship_heading, float)
    L0 = float(rec.meta.get("own_length", OWN_LENGTH))
    B0 = float(rec.meta.get("own_beam", 2.9))
    d = np.hypot(pos[..., 0] - own[:, None, 0], pos[..., 1] - own[:, None, 1])
    ok = np.isfinite(d) & np.isfinite(head)
    if not ok.any():
        return math.inf
    reach = 0.5 * math.hypot(L0, B0) + 0.5 * np.hypot(np.asarray(rec.ship_length, float),
                                                      np.asarray(rec.ship_beam, float))
    upper = float(np.min(d[ok]))
    best = math.inf
    for j in range(pos.shape[1]):
        k = ok[:, j] & (d[:, j] - reach[j] <= upper + 1e-9)
        if k.any():
            c = hull_clearance(own[k, :2], own[k, 2], L0, B0, pos[k, j], head[k, j],
                               float(rec.ship_length[j]), float(rec.ship_beam[j]))
            best = min(best, float(np.min(c)))
    return best


def _polyline_length(xy) -> float:
    xy = np.asarray(xy, float).reshape(-1, 2)
    return float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(xy) > 1 else 0.0


def flatten_params(params: dict, prefix: str = "param_") -> dict:
    """A scenario's ``last_params`` as flat columns: nested dicts joined by ``_``, lists and
    tuples as JSON."""
    out = {}
    for k, v in params.items():
        if isinstance(v, dict):
            out.update(flatten_params(v, f"{prefix}{k}_"))
        elif isinstance(v, (list, tuple)):
            out[f"{prefix}{k}"] = json.dumps(_plain(v), sort_keys=True)
        else:
            out[f"{prefix}{k}"] = _plain(v)
    return out


def _plain(v):
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return _plain(v.tolist())
    return v


def episode_row(rec, *, policy: str, suite: str, case, heading: float, episode: int,
                preset="colav") -> dict:
    """The ``episodes.csv`` row of one recorded episode (see the module docstring for every
    metric); ``case`` is its :class:`~colav.suites.cases.Case`."""
    from colav.colregs.judge import judge_episode
    from colav.colregs.presets import get_preset
    from colav.evaluation.records import episode_statistics

    p = get_preset(preset)
    st = episode_statistics(rec)
    verdicts = judge_episode(rec, p, warn=False)
    applicable = [v for v in verdicts if v.applicable]
    scores = [float(v.colreg_score) for v in applicable if math.isfinite(v.colreg_score)]
    sep = min_separation(rec)
    own_L = float(rec.meta.get("own_length", OWN_LENGTH))
    collision = bool(st["collision"])
    path_len = _polyline_length(rec.path)
    sailed = _polyline_length(np.asarray(rec.own)[:, :2])
    duration = float(rec.t[-1] - rec.t[0])
    speed0 = float(math.hypot(rec.own[0, 3], rec.own[0, 4]))
    nominal_time = path_len / speed0 if speed0 > 0 else math.nan
    flags = {f: any(bool(v.violations.get(f, False)) for v in verdicts) for f in FLAGS[:-1]}
    flags["stand_on_manoeuvre"] = any(bool(v.stand_on_manoeuvre) for v in verdicts)
    row = {
        "policy": policy, "policy_name": rec.meta.get("policy", policy), "suite": suite,
        "case": case.id, "heading": float(heading), "episode": int(episode),
        "seed": int(rec.meta.get("seed")), "expected_manoeuvre": case.expected_manoeuvre,
        "success": bool(st["success"]), "collision": collision,
        "grounding": bool(st["grounding"]), "ship_collision": bool(st["ship_collision"]),
        "near_miss": (not collision) and sep < p.r_nm,
        "timeout": bool(st["truncated"]), "steps": int(st["steps"]), "time": duration,
        "progress": float(st["progress"]), "min_separation": sep,
        "min_separation_L": sep / own_L, "min_centre_distance": float(st["min_ship_distance"]),
        "min_obstacle_distance": float(st["min_obstacle_distance"]),
        "path_length": path_len, "sailed_distance": sailed,
        "path_ratio": sailed / path_len if path_len > 0 else math.nan,
        "time_ratio": duration / nominal_time if nominal_time > 0 else math.nan,
        "mean_abs_cte": float(st["mean_abs_cte"]), "max_abs_cte": float(st["max_abs_cte"]),
        "judged": len(applicable),
        "compliance": all(bool(v.compliant) and not v.hard_violation for v in verdicts),
        "mean_score": float(np.mean(scores)) if scores else math.nan,
        "hard_violation": any(bool(v.hard_violation) for v in verdicts),
        **{f"v_{f}": flags[f] for f in FLAGS},
        "situations": "+".join(v.situation for v in verdicts),
        "case_params": json.dumps(_plain(case.params), sort_keys=True),
    }
    row.update(flatten_params(rec.meta.get("scenario_params") or {}))
    return row


# -- cells of episodes.csv ---------------------------------------------------------------------
def cell(v) -> str:
    """The text of one ``episodes.csv`` cell: 0/1 for flags, floats rounded to 4 decimals."""
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return repr(round(v, 4)) if math.isfinite(v) else repr(v)
    return str(v)


def _num(text: str) -> float:
    return float(text) if text not in ("", None) else math.nan


# -- work units --------------------------------------------------------------------------------
@dataclass
class WorkUnit:
    """One (policy, suite, case, heading) and its episodes: ``record_episodes`` in one env."""

    index: int
    """Position in the fixed output order."""
    policy: str
    suite: str
    case: object
    heading: float
    episodes: tuple
    """The episode numbers ``k``."""
    seeds: tuple
    """The seeds of those episodes."""
    env_kwargs: dict = field(default_factory=dict)
    keep_record: bool = False
    """Return the first episode's record (for the figures)."""
    max_steps: int | None = None

    @property
    def key(self) -> tuple:
        return unit_key(self.policy, self.suite, self.case.id, self.heading)


def unit_key(policy: str, suite: str, case: str, heading) -> tuple:
    h = cell(float(heading)) if not isinstance(heading, str) else heading
    return (str(policy), str(suite), str(case), h)


def _run_unit(unit: WorkUnit, preset: str = "colav") -> tuple:
    """Record and judge one work unit: ``(index, rows, first record or None)``. Runs in the
    worker processes (each resolves the policy from its spec string)."""
    from colav.evaluation.batch_rollout import record_episodes

    recs = record_episodes(unit.env_kwargs, unit.policy, list(unit.seeds),
                           max_steps=unit.max_steps)
    rows = [episode_row(r, policy=unit.policy, suite=unit.suite, case=unit.case,
                        heading=unit.heading, episode=k, preset=preset)
            for k, r in zip(unit.episodes, recs)]
    first = None
    if unit.keep_record and recs:
        first = recs[0]
        first.obs = np.zeros((0, 0), np.float32)  # the figures do not need the observations
    return unit.index, rows, first


def _run_unit_args(args) -> tuple:
    return _run_unit(*args)


def _worker_init() -> None:
    """Workers ignore Ctrl-C: the main process stops them (the finished units are saved)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def case_variation(case, exact: bool, suite: str | None = None) -> dict:
    """The variation options of ``case`` run in ``suite`` (default its own;
    :func:`colav.suites.case_env_kwargs`): geometric cases :data:`GEOMETRIC_VARIATION` (none
    when ``exact`` or in :data:`EPISODE_SUITES`); the thesis encounter scenarios keep their
    own +-5 deg, or none when ``exact``; other scenario cases none."""
    from colav.registration import scenario_names

    if case.scenario is None:
        if exact or (suite or case.suite) in EPISODE_SUITES:
            return {}
        return dict(GEOMETRIC_VARIATION)
    if exact and case.scenario in scenario_names("encounter"):
        return {"bearing_variation": 0.0, "course_variation": 0.0}
    return {}


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(text)).strip("_") or "x"


def record_path(out, policy: str, suite: str, case_id: str) -> Path:
    """Where the first episode of (policy, suite, case) at the figure heading is saved."""
    return Path(out) / "records" / _slug(policy) / _slug(suite) / f"{_slug(case_id)}.npz"


# -- configuration -----------------------------------------------------------------------------
def _as_list(v) -> list:
    if isinstance(v, str):
        return [s.strip() for s in v.split(",") if s.strip()]
    return list(v)


def _load_suites(suites, episodes: int, seed: int) -> dict:
    from colav.suites import SUITES, load_suite

    if isinstance(suites, dict):
        return {str(k): tuple(v) for k, v in suites.items()}
    out = {}
    for name in _as_list(suites):
        if name not in SUITES:
            raise ConfigError(f"unknown suite {name!r}; valid: {', '.join(SUITES)}")
        opts = {"episodes": int(episodes), "seed": int(seed)} if name in EPISODE_SUITES else {}
        try:
            out[name] = load_suite(name, **opts)
        except ImportError as exc:
            raise ConfigError(f"suite {name!r} cannot be loaded: {exc}") from exc
    return out


def _digest(cases) -> str:
    text = json.dumps([c.to_dict() for c in cases], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _check_resume_config(path: Path, config: dict) -> None:
    old = json.loads(path.read_text(encoding="utf-8"))
    new = json.loads(json.dumps(config))
    diff = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    if diff:
        parts = [f"{k}: {json.dumps(old.get(k))} -> {json.dumps(new.get(k))}" for k in diff]
        raise ConfigError(f"--resume: {path} was written by a different run ("
                          + "; ".join(parts) + "); use another --out or run without --resume")


# -- the episode log (episodes.csv) ------------------------------------------------------------
class EpisodeLog:
    """``episodes.csv`` as text rows: appended per finished unit (flushed), rewritten when a
    unit brings new columns, and at the end in the fixed order."""

    def __init__(self, path: Path, rows: list | None = None):
        self.path = Path(path)
        self.rows: list[dict] = list(rows or [])
        self.columns: list[str] = _columns(self.rows)
        if rows is not None:
            self._rewrite()

    @classmethod
    def read(cls, path: Path) -> list[dict]:
        """The complete rows of an existing file (a torn last line is dropped)."""
        path = Path(path)
        if not path.exists():
            return []
        with open(path, newline="", encoding="utf-8") as fh:
            rd = csv.DictReader(fh)
            return [r for r in rd if None not in r and None not in r.values()]

    def append(self, rows: list[dict]) -> None:
        text = [{k: cell(v) for k, v in r.items()} for r in rows]
        self.rows.extend(text)
        new = {k for r in text for k in r}
        if not new <= set(self.columns) or not self.path.exists():
            self.columns = _columns(self.rows)
            self._rewrite()
            return
        with open(self.path, "a", newline="", encoding="utf-8") as fh:
            wr = csv.DictWriter(fh, fieldnames=self.columns, restval="")
            wr.writerows(text)
            fh.flush()

    def finish(self, order: dict) -> None:
        """Rewrite in the fixed order (``order``: unit key -> position)."""
        self.rows.sort(key=lambda r: (order[unit_key(r["policy"], r["suite"], r["case"],
                                                     r["heading"])], int(r["episode"])))
        self.columns = _columns(self.rows)
        self._rewrite()

    def _rewrite(self) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            wr = csv.DictWriter(fh, fieldnames=self.columns, restval="")
            wr.writeheader()
            wr.writerows(self.rows)
            fh.flush()
        os.replace(tmp, self.path)


def _columns(rows) -> list[str]:
    extra = sorted({k for r in rows for k in r} - set(BASE_COLUMNS))
    return list(BASE_COLUMNS) + extra


# -- aggregation -------------------------------------------------------------------------------
def _mean(values) -> float | None:
    v = [x for x in values if math.isfinite(x)]
    return float(np.mean(v)) if v else None


def _round(v, nd: int = 6):
    return None if v is None or not math.isfinite(v) else round(float(v), nd)


def aggregate(rows: list[dict], headings=None) -> dict:
    """The aggregate of some ``episodes.csv`` rows (text or typed): every rate of
    :data:`RATES` and ``v_<flag>`` with its ``_ci`` Wilson pair, ``mean_score``, the
    separations (mean and smallest per-episode minimum, m and own lengths), the path-length and
    time ratios of the successful episodes, the path-following ``cte_mean`` (mean of the
    episodes' mean |CTE|) and ``cte_max`` (largest episode max |CTE|) and, with several
    ``headings``, ``heading_spread``:
    max - min over the headings of each rate."""
    n = len(rows)
    out: dict = {"episodes": n}
    for name in RATES + tuple(f"v_{f}" for f in FLAGS):
        k = sum(int(float(r[name])) for r in rows)
        lo, hi = wilson_interval(k, n)
        out[name] = _round(k / n if n else math.nan)
        out[f"{name}_ci"] = [_round(lo), _round(hi)]
    out["mean_score"] = _round(_mean(_num(r["mean_score"]) for r in rows))
    for col in ("min_separation", "min_separation_L"):
        vals = [_num(r[col]) for r in rows]
        fin = [v for v in vals if math.isfinite(v)]
        out[f"{col}_mean"] = _round(_mean(fin))
        out[f"{col}_min"] = _round(min(fin)) if fin else None
    ok = [r for r in rows if int(float(r["success"]))]
    out["path_ratio"] = _round(_mean(_num(r["path_ratio"]) for r in ok))
    out["time_ratio"] = _round(_mean(_num(r["time_ratio"]) for r in ok))
    out["cte_mean"] = _round(_mean(_num(r.get("mean_abs_cte", "")) for r in rows))
    cmax = [v for v in (_num(r.get("max_abs_cte", "")) for r in rows) if math.isfinite(v)]
    out["cte_max"] = _round(max(cmax)) if cmax else None
    hs = sorted({cell(_num(r["heading"])) for r in rows}, key=float)
    out["headings"] = [float(h) for h in hs]
    spread = {}
    if len(hs) > 1:
        for name in RATES:
            per = []
            for h in hs:
                sub = [r for r in rows if cell(_num(r["heading"])) == h]
                per.append(sum(int(float(r[name])) for r in sub) / len(sub))
            spread[name] = _round(max(per) - min(per))
    out["heading_spread"] = spread
    return out


def summarise(rows: list[dict], policies, suites, per_case: bool = False) -> list[dict]:
    """:func:`aggregate` per (policy, suite), or per (policy, suite, case), in the run order."""
    groups: dict = {}
    for r in rows:
        key = (r["policy"], r["suite"]) + ((r["case"],) if per_case else ())
        groups.setdefault(key, []).append(r)
    out = []
    for pol in policies:
        for s in suites:
            keys = [k for k in groups if k[0] == pol and k[1] == s]
            for k in keys:
                head = {"policy": pol, "suite": s}
                if per_case:
                    head["case"] = k[2]
                    head["expected_manoeuvre"] = groups[k][0].get("expected_manoeuvre", "")
                head["cases"] = len({r["case"] for r in groups[k]})
                out.append({**head, **aggregate(groups[k])})
    return out


# -- the leaderboard ---------------------------------------------------------------------------
def _pc(x: float) -> str:
    """A share in percent: whole numbers, one decimal where that would round to 0 or 100
    without being it (the bounds of 0/1100 are 0 and 0.3 %)."""
    v = 100.0 * x
    return f"{v:.1f}" if 0.0 < v < 0.5 or 99.5 <= v < 100.0 else f"{v:.0f}"


def _pct(row: dict, name: str) -> str:
    v, ci = row.get(name), row.get(f"{name}_ci") or [None, None]
    if v is None:
        return "–"
    lo, hi = ci
    return f"{_pc(v)} % ({_pc(lo)}–{_pc(hi)})"


def _f(v, fmt: str = ".2f", unit: str = "") -> str:
    return "–" if v is None else f"{v:{fmt}}{unit}"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(r) + " |" for r in rows])


def leaderboard_markdown(summary: list[dict], cases: list[dict], config: dict,
                         figures: list | None = None, out: Path | None = None) -> str:
    """The ``leaderboard.md`` text: outcomes, COLREG judge, separation and efficiency tables
    (one row per policy x suite), the heading spread, the per-case tables of
    :data:`PER_CASE_SUITES` and the figure grids."""
    import colav

    v = config.get("variation", {})
    var = ("none (--exact)" if config.get("exact") else
           f"geometric cases: course ±{v.get('course_variation', 0):g}°, start range "
           f"x U(1, {1 + v.get('range_variation', 0):g}); thesis: its own ±5°")
    lines = [
        "# colav benchmark", "",
        f"colav {colav.__version__}; policies {', '.join(config['policies'])}; suites "
        f"{', '.join(config['suites'])}; {config['episodes']} episodes per case and heading "
        f"(seeds from {config['seed']}); headings "
        f"{', '.join(f'{h:g}°' for h in config['headings'])}; variation {var}; judge preset "
        f"`{config['preset']}`.", "",
        "Rates are percentages of episodes with their 95 % Wilson interval in parentheses; "
        "definitions in docs/benchmark.md.", "",
        "## Outcomes", ""]
    lines += _table(["policy", "suite", "episodes", "success", "collision", "near miss",
                     "grounding", "timeout"],
                    [[r["policy"], r["suite"], str(r["episodes"])]
                     + [_pct(r, k) for k in ("success", "collision", "near_miss", "grounding",
                                             "timeout")] for r in summary])
    lines += ["", "## COLREG judge", "",
              "Compliance: every encounter of the episode compliant (score ≥ τ, no hard "
              "violation). Hard-violation flags: share of episodes with the flag on any "
              "target.", ""]
    lines += _table(["policy", "suite", "compliance", "mean score"]
                    + [f.replace("_", " ") for f in FLAGS],
                    [[r["policy"], r["suite"], _pct(r, "compliance"), _f(r["mean_score"])]
                     + [_pct(r, f"v_{f}") for f in FLAGS] for r in summary])
    lines += ["", "## Separation and efficiency", "",
              "Minimum separation: hull-to-hull clearance to the nearest target ship, the mean "
              "of the episodes' minima and the smallest; in metres and own-ship lengths. "
              "Path-length and time ratios: over the successful episodes.", ""]
    lines += _table(["policy", "suite", "min sep. mean [m]", "(L)", "min sep. smallest [m]",
                     "(L)", "path ratio", "time ratio"],
                    [[r["policy"], r["suite"], _f(r["min_separation_mean"], ".1f"),
                      _f(r["min_separation_L_mean"], ".1f"), _f(r["min_separation_min"], ".1f"),
                      _f(r["min_separation_L_min"], ".1f"), _f(r["path_ratio"], ".3f"),
                      _f(r["time_ratio"], ".3f")] for r in summary])
    lines += ["", "## Path following", "",
              "Absolute cross-track error over every sample of every episode (t = 0 included): "
              "the mean of the episodes' means and the largest episode maximum.", ""]
    lines += _table(["policy", "suite", "mean abs. CTE [m]", "max abs. CTE [m]"],
                    [[r["policy"], r["suite"], _f(r.get("cte_mean"), ".1f"),
                      _f(r.get("cte_max"), ".1f")] for r in summary])
    if len(config["headings"]) > 1:
        lines += ["", "## Heading spread", "",
                  "The whole scene rotated to each heading; the outcome should not depend on "
                  "it. Range (max - min over the headings) of each rate, in percentage "
                  "points.", ""]
        lines += _table(["policy", "suite", "headings"] + [k.replace("_", " ") for k in RATES],
                        [[r["policy"], r["suite"], ", ".join(f"{h:g}°" for h in r["headings"])]
                         + [_f(None if r["heading_spread"].get(k) is None
                               else 100 * r["heading_spread"][k], ".0f", " pp") for k in RATES]
                         for r in summary])
    for s in config["suites"]:
        if s not in PER_CASE_SUITES:
            continue
        rows = [c for c in cases if c["suite"] == s]
        if not rows:
            continue
        lines += ["", f"## Per case: {s}", ""]
        lines += _table(["case", "expected", "policy", "episodes", "success", "collision",
                         "near miss", "compliance", "mean score", "min sep. mean [m]"],
                        [[c["case"], c.get("expected_manoeuvre", ""), c["policy"],
                          str(c["episodes"]), _pct(c, "success"), _pct(c, "collision"),
                          _pct(c, "near_miss"), _pct(c, "compliance"), _f(c["mean_score"]),
                          _f(c["min_separation_mean"], ".1f")]
                         for c in sorted(rows, key=lambda c: _case_order(cases, c))])
    if figures:
        lines += ["", "## Trajectories", "",
                  "First episode of every case (rows) and policy (columns) at heading "
                  f"{config.get('figure_heading', 0.0):g}°.", ""]
        for f in figures:
            rel = Path(f).relative_to(out) if out is not None else Path(f)
            lines += [f"![{Path(f).stem}]({rel.as_posix()})", ""]
    return "\n".join(lines).rstrip() + "\n"


def _case_order(cases: list[dict], c: dict) -> int:
    ids = []
    for x in cases:
        if x["suite"] == c["suite"] and x["case"] not in ids:
            ids.append(x["case"])
    return ids.index(c["case"])


# -- progress ----------------------------------------------------------------------------------
class _Progress:
    """tqdm when installed (the train extra), else a counter line on stderr."""

    def __init__(self, total: int, initial: int, enabled: bool):
        self.total, self.done, self.enabled, self.bar = total, initial, enabled, None
        if not enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:
            self._line()
            return
        self.bar = tqdm(total=total, initial=initial, unit="ep", desc="benchmark",
                        file=sys.stderr, dynamic_ncols=True)

    def update(self, n: int, text: str = "") -> None:
        self.done += n
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=False)
            self.bar.update(n)
        else:
            self._line(text)

    def _line(self, text: str = "") -> None:
        end = "\r" if sys.stderr.isatty() else "\n"
        print(f"benchmark: {self.done}/{self.total} episodes {text}".rstrip(), end=end,
              file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.enabled and sys.stderr.isatty():
            print(file=sys.stderr)


# -- the run -----------------------------------------------------------------------------------
@dataclass
class BenchmarkResult:
    """What :func:`run_benchmark` wrote and did."""

    out: Path
    summary: list
    cases: list
    files: dict
    units_run: int
    units_skipped: int
    wall_time: float
    notes: list = field(default_factory=list)


def plan_units(policies, suite_cases: dict, episodes: int, seed: int, headings,
               exact: bool = False, max_steps: int | None = None) -> tuple[list, float, list]:
    """The work units of a run in the fixed output order, the figure heading and notes
    (suites that cannot be rotated run at 0° only)."""
    from colav.suites import SUITES, case_env_kwargs

    headings = [float(h) for h in headings]
    fig_heading = 0.0 if 0.0 in headings else headings[0]
    units, notes = [], []
    for pol in policies:
        for s, cases in suite_cases.items():
            rotatable = SUITES[s].rotatable if s in SUITES else True
            hs = headings if rotatable else [0.0]
            if not rotatable and hs != headings and pol == policies[0]:
                notes.append(f"suite {s!r} has a real coastline: run at heading 0 only")
            for i, case in enumerate(cases):
                if s in EPISODE_SUITES:
                    eps, seeds = (0,), (seed + i,)
                else:
                    eps = tuple(range(episodes))
                    seeds = tuple(seed + k for k in eps)
                var = case_variation(case, exact, s)
                for h in hs:
                    units.append(WorkUnit(
                        index=len(units), policy=pol, suite=s, case=case, heading=h,
                        episodes=eps, seeds=seeds, env_kwargs=case_env_kwargs(case, h, **var),
                        keep_record=h == (fig_heading if rotatable else 0.0),
                        max_steps=max_steps))
    return units, fig_heading, notes


def run_benchmark(policies, suites, episodes: int = 20, seed: int = 0, jobs: int = 1,
                  out="colav-benchmark", headings=(0.0,), resume: bool = False,
                  exact: bool = False, cases=None, figures: bool = True,
                  progress: bool = True, preset: str = "colav",
                  max_steps: int | None = None) -> BenchmarkResult:
    """Run the benchmark and write its files into ``out`` (see the module docstring).

    ``policies``: :func:`colav.policies.resolve` spec strings (names, agent directories, SB3
    ``.zip`` paths, ``module:Class``), a list or a comma string. ``suites``: suite names of
    :data:`colav.suites.SUITES` (a list or comma string), or a dict ``{name: [Case, ...]}``
    of cases built elsewhere. ``cases``: only these case ids. ``headings``: own-ship headings
    [deg] (the scene rotated). ``exact``: no per-episode variation. ``resume``: keep the
    finished work units of an earlier run with the same configuration.
    """
    from colav.colregs.presets import get_preset
    from colav.policies.registry import check_spec

    t0 = time.perf_counter()
    policies = _as_list(policies)
    if not policies:
        raise ConfigError("run_benchmark: give at least one policy")
    for p in policies:
        if not isinstance(p, str):
            raise ConfigError(f"run_benchmark: policies are spec strings (each worker resolves "
                              f"its own), got {type(p).__name__}")
        check_spec(p)
    if len(set(policies)) != len(policies):
        raise ConfigError(f"run_benchmark: a policy is given twice: {policies}")
    if int(episodes) < 1:
        raise ConfigError(f"run_benchmark: episodes must be >= 1, got {episodes}")
    if int(jobs) < 1:
        raise ConfigError(f"run_benchmark: jobs must be >= 1, got {jobs}")
    get_preset(preset)
    headings = [float(h) for h in _as_list(headings)] if isinstance(headings, str) \
        else [float(h) for h in headings]
    if not headings or len(set(headings)) != len(headings):
        raise ConfigError(f"run_benchmark: headings must be distinct and not empty: {headings}")
    suite_cases = _load_suites(suites, episodes, seed)
    if cases:
        want = _as_list(cases)
        known = {c.id for cs in suite_cases.values() for c in cs}
        bad = [c for c in want if c not in known]
        if bad:
            raise ConfigError(f"--cases: no case {', '.join(map(repr, bad))} in the suites "
                              f"{', '.join(suite_cases)}; valid: {', '.join(sorted(known))}")
        suite_cases = {s: tuple(c for c in cs if c.id in want) for s, cs in suite_cases.items()}
        suite_cases = {s: cs for s, cs in suite_cases.items() if cs}
    units, fig_heading, notes = plan_units(policies, suite_cases, int(episodes), int(seed),
                                           headings, exact, max_steps)
    config = {
        "policies": policies, "suites": list(suite_cases), "episodes": int(episodes),
        "seed": int(seed), "headings": headings, "exact": bool(exact),
        "variation": {} if exact else dict(GEOMETRIC_VARIATION),
        "cases": _as_list(cases) if cases else None, "preset": get_preset(preset).name,
        "max_steps": max_steps,
        "suite_data": {s: _digest(cs) for s, cs in suite_cases.items()},
        "figure_heading": fig_heading,
    }
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg_path = out / "benchmark_config.json"
    csv_path = out / "episodes.csv"
    order = {u.key: u.index for u in units}
    if resume and cfg_path.exists():
        _check_resume_config(cfg_path, config)
        old = [r for r in EpisodeLog.read(csv_path)
               if unit_key(r["policy"], r["suite"], r["case"], r["heading"]) in order]
    else:
        old = []
    have: dict = {}
    for r in old:
        have.setdefault(unit_key(r["policy"], r["suite"], r["case"], r["heading"]),
                        set()).add(int(r["episode"]))
    done = {u.key for u in units if set(u.episodes) <= have.get(u.key, set())
            and (not u.keep_record or record_path(out, u.policy, u.suite, u.case.id).exists())}
    old = [r for r in old if unit_key(r["policy"], r["suite"], r["case"], r["heading"]) in done
           and int(r["episode"]) in set(units[order[unit_key(r["policy"], r["suite"], r["case"],
                                                             r["heading"])]].episodes)]
    cfg_path.write_text(json.dumps(config, indent=1) + "\n", encoding="utf-8")
    if not resume:
        for f in FILES[:4]:
            (out / f).unlink(missing_ok=True)
    log = EpisodeLog(csv_path, old)
    todo = [u for u in units if u.key not in done]
    total = sum(len(u.episodes) for u in units)
    bar = _Progress(total, total - sum(len(u.episodes) for u in todo), progress)

    def finish(res) -> None:
        idx, rows, rec = res
        u = units[idx]
        if rec is not None:
            rec.save(record_path(out, u.policy, u.suite, u.case.id))
        log.append(rows)
        bar.update(len(rows), f"{u.policy} {u.suite}/{u.case.id} {u.heading:g}°")

    try:
        if jobs > 1 and len(todo) > 1:
            import multiprocessing as mp

            with mp.get_context("spawn").Pool(min(int(jobs), len(todo)),
                                              initializer=_worker_init) as pool:
                for res in pool.imap_unordered(_run_unit_args, [(u, preset) for u in todo]):
                    finish(res)
        else:
            for u in todo:
                finish(_run_unit(u, preset))
    finally:
        bar.close()
    log.finish(order)
    rows = EpisodeLog.read(csv_path)
    summary = summarise(rows, policies, list(suite_cases))
    per_case = summarise(rows, policies, list(suite_cases), per_case=True)
    files = {"episodes": csv_path, "config": cfg_path}
    files["summary"] = _write_json(out / "summary.json", summary)
    files["cases"] = _write_json(out / "cases.json", per_case)
    figs = []
    if figures:
        figs, note = _figures(out, units, suite_cases, policies)
        if note:
            notes.append(note)
    board = out / "leaderboard.md"
    board.write_text(leaderboard_markdown(summary, per_case, config, figs, out),
                     encoding="utf-8")
    files["leaderboard"] = board
    files["figures"] = figs
    return BenchmarkResult(out, summary, per_case, files, len(todo), len(units) - len(todo),
                           time.perf_counter() - t0, notes)


def _write_json(path: Path, data) -> Path:
    path.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return path


def _figures(out: Path, units, suite_cases: dict, policies) -> tuple[list, str]:
    """The figure grids, or a note on why there are none."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return [], ('figures skipped: they need matplotlib (pip install -e ".[render]"); '
                    "or pass --no-figures")
    from colav.evaluation.records import EpisodeRecord
    from colav.plotting.benchmark_grid import write_grid

    files = []
    for s, cases in suite_cases.items():
        grid = []
        for c in cases:
            row = []
            for p in policies:
                path = record_path(out, p, s, c.id)
                row.append(EpisodeRecord.load(path) if path.exists() else None)
            grid.append((c.id, row))
        files += write_grid(out / "figures" / f"grid_{_slug(s)}.png", grid, policies,
                            title=f"suite {s}")
    return files, ""
