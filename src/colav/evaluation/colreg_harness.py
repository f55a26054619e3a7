"""The COLREG test harness: scenarios x seeded episodes -> judge -> a Table-4.2.1-like table.

:func:`run_colreg_tests` is the library function behind ``colav colreg-test`` and the tests. For
every scenario (:data:`colav.scenarios.encounters.SPECS`) it runs ``episodes`` episodes with seeds
``seed, seed + 1, ...`` (the env RNG varies the TS bearing and course), records each
(:func:`colav.evaluation.record_episode`), judges it (:func:`colav.colregs.judge_episode`) and
aggregates per scenario:

* ``thesis_success`` -- fraction passing the thesis criterion (no collision; TS on the port
  side in head-on; astern passing in both crossings);
* ``compliance`` -- fraction with COLREG score >= the preset's ``compliance_threshold`` (colav
  0.75, calibrated in docs/colregs.md) and no hard violation;
* ``hard_violation``, ``collision`` rates and ``real_risk`` (episodes whose no-action CPA is
  below the near-miss distance, i.e. still a real collision risk after the variation);
* mean and 95 % confidence half-width (1.96 s / sqrt(n)) of every score and of the CPA.

With ``out_dir`` it writes ``colreg_table.md``, ``colreg_table.csv`` (one row per scenario),
``colreg_episodes.csv`` (one row per episode: scenario parameters + flat verdict) and, unless
``figures=False``, one trajectory figure per scenario (first episode, like thesis Fig. 4.2.5)
plus ``fig_encounters.png`` with all scenarios.

``policy`` is anything :func:`colav.policies.resolve` takes (a policy name -- the scripted
manoeuvres, ``los``, ``los-path``, the shipped agents --, an agent directory, an SB3 ``.zip``,
``module:Class`` or a policy object). Episodes run through
:func:`~colav.evaluation.rollout.record_episode`, which resets the policy, exactly as
``colav evaluate`` does.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from colav.colregs.judge import judge_episode
from colav.colregs.presets import get_preset
from colav.evaluation.records import episode_statistics
from colav.policies import SB3Policy, resolve  # noqa: F401  (SB3Policy: old import path)

SCORE_KEYS = ("colreg_score", "score_safety", "score_delay", "score_apparent", "score_starboard",
              "score_port_to_port", "score_r13", "score_r14", "score_r15", "score_r16",
              "score_r17", "clearance", "cpa_distance", "action_range")
RULE_KEYS = {"r13": "score_r13", "r14": "score_r14", "r15": "score_r15", "r16": "score_r16",
             "r17": "score_r17"}


def resolve_policy(policy):
    """Old name of :func:`colav.policies.resolve`: ``(policy object, name)``."""
    return resolve(policy)


def resolve_scenarios(scenarios) -> list[str]:
    from colav.envs.encounters import SPECS

    if scenarios is None or scenarios == "all":
        return list(SPECS)
    if isinstance(scenarios, str):
        names = [s.strip() for s in scenarios.split(",")]
    else:
        names = list(scenarios)
    bad = [s for s in names if s not in SPECS]
    if bad:
        raise ValueError(f"unknown scenarios {bad}; valid: {', '.join(SPECS)} or 'all'")
    return names


@dataclass
class HarnessResult:
    episodes: list[dict]
    """One flat row per episode (scenario parameters, outcome and verdict)."""
    table: list[dict]
    """One row per scenario (rates and mean / CI of scores)."""
    records: dict = field(default_factory=dict)
    """Recorded episodes kept for figures: ``{(scenario, episode): EpisodeRecord}``."""
    verdicts: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)


def _mean_ci(values) -> tuple[float, float]:
    x = np.asarray([v for v in values if v is not None and not math.isnan(v)], float)
    if x.size == 0:
        return math.nan, math.nan
    ci = 1.96 * float(np.std(x, ddof=1)) / math.sqrt(x.size) if x.size > 1 else 0.0
    return float(np.mean(x)), ci


def run_colreg_tests(policy, scenarios="all", episodes: int = 100, seed: int = 0,
                     preset="colav", out_dir=None, figures: bool = True,
                     scenario_options: dict | None = None, keep: int = 1,
                     max_steps: int | None = None) -> HarnessResult:
    """Run, judge and tabulate (see the module docstring). ``keep`` records per scenario are
    kept in the result (and drawn); ``scenario_options`` go to every scenario."""
    import gymnasium as gym

    import colav  # noqa: F401  (registers the env ids)
    from colav.envs.encounters import ENV_IDS, SPECS
    from colav.evaluation.rollout import record_episode

    pr = get_preset(preset)
    pol, pol_name = resolve(policy)
    names = resolve_scenarios(scenarios)
    if episodes < 1:
        raise ValueError("episodes must be >= 1")
    rows, records, verdicts = [], {}, {}
    for name in names:
        opts = {"encounter": name, **(scenario_options or {})}
        env = gym.make(ENV_IDS[name], scenario_options=opts)
        for ep in range(episodes):
            rec = record_episode(env, pol, seed=seed + ep, max_steps=max_steps,
                                 policy_name=pol_name)
            v = judge_episode(rec, pr)[0]
            st = episode_statistics(rec)
            params = dict(env.unwrapped.scenario.last_params)
            no_action = (params["clearance_no_action"] if pr.distance_measure == "hull"
                         else params["dcpa_no_action"])
            row = {"scenario": name, "episode": ep, "seed": seed + ep, "policy": pol_name,
                   "expected_situation": SPECS[name].situation,
                   **{k: v_ for k, v_ in params.items() if k != "encounter"},
                   "real_risk": bool(no_action < pr.r_nm),
                   "collision_env": st["collision"],
                   "reached_goal": st["reached_goal"], "steps": st["steps"],
                   **v.as_dict()}
            rows.append(row)
            if ep < keep:
                records[(name, ep)] = rec
                verdicts[(name, ep)] = v
        env.close()
    table = summarise(rows, pr)
    result = HarnessResult(rows, table, records, verdicts)
    if out_dir is not None:
        result.files = write_outputs(result, out_dir, figures=figures, preset=pr, policy=pol_name)
    return result


def summarise(rows: list[dict], preset) -> list[dict]:
    pr = get_preset(preset)
    table = []
    for name in dict.fromkeys(r["scenario"] for r in rows):
        rs = [r for r in rows if r["scenario"] == name]
        sits = [r["situation"] for r in rs]
        situation = max(set(sits), key=sits.count)
        rules = max((r["rules"] for r in rs), key=[r["rules"] for r in rs].count)
        out = {"scenario": name, "policy": rs[0]["policy"], "preset": pr.name,
               "situation": situation, "rules": rules, "episodes": len(rs),
               "situation_agreement": float(np.mean([r["situation"] == r["expected_situation"]
                                                     for r in rs])),
               "thesis_success": float(np.mean([r["thesis_pass"] for r in rs])),
               "compliance": float(np.mean([r["compliant"] for r in rs])),
               "hard_violation": float(np.mean([r["hard_violation"] for r in rs])),
               "collision": float(np.mean([r["violation_collision"] for r in rs])),
               "real_risk": int(sum(r["real_risk"] for r in rs))}
        for k in SCORE_KEYS:
            m, ci = _mean_ci([r.get(k) for r in rs])
            out[f"{k}_mean"], out[f"{k}_ci"] = m, ci
        table.append(out)
    return table


def _fmt(m, ci, digits=2):
    if m is None or math.isnan(m):
        return "-"
    return f"{m:.{digits}f} ± {ci:.{digits}f}"


def markdown_table(table: list[dict], preset) -> str:
    pr = get_preset(preset)
    head = ("| Scenario | Situation | n | Thesis success | COLREG compliance | Hard viol. | "
            "Real risk | COLREG score | Safety | Delay | Apparent | Rule scores | "
            "Clearance [m] | CPA [m] |")
    lines = [head, "|" + "|".join(["---"] * (head.count("|") - 1)) + "|"]
    for r in table:
        rules = ", ".join(f"{k} {_fmt(r[f'{RULE_KEYS[k]}_mean'], r[f'{RULE_KEYS[k]}_ci'])}"
                          for k in r["rules"].split("+") if k)
        lines.append(
            f"| {r['scenario']} | {r['situation']} | {r['episodes']} | "
            f"{100 * r['thesis_success']:.0f} % | {100 * r['compliance']:.0f} % | "
            f"{100 * r['hard_violation']:.0f} % | {r['real_risk']}/{r['episodes']} | "
            f"{_fmt(r['colreg_score_mean'], r['colreg_score_ci'])} | "
            f"{_fmt(r['score_safety_mean'], r['score_safety_ci'])} | "
            f"{_fmt(r['score_delay_mean'], r['score_delay_ci'])} | "
            f"{_fmt(r['score_apparent_mean'], r['score_apparent_ci'])} | {rules} | "
            f"{_fmt(r['clearance_mean'], r['clearance_ci'], 0)} | "
            f"{_fmt(r['cpa_distance_mean'], r['cpa_distance_ci'], 0)} |")
    policy = table[0]["policy"] if table else "?"
    notes = (f"\nPolicy `{policy}`, preset `{pr.name}` ({pr.distance_measure} distances; "
             f"compliance = COLREG score >= {pr.compliance_threshold:g} and no hard violation; "
             f"real risk = no-action CPA below the near-miss distance {pr.r_nm:g} m). "
             "Mean ± 95 % CI. See docs/colregs.md.\n")
    return "\n".join(lines) + "\n" + notes


def write_csv(path: Path, rows: list[dict]) -> None:
    """Rows (dicts) as CSV: the union of their keys as columns; missing values and None are
    written empty."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})


def write_outputs(result: HarnessResult, out_dir, figures: bool = True, preset="colav",
                  policy: str = "") -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = {"table_md": out / "colreg_table.md", "table_csv": out / "colreg_table.csv",
             "episodes_csv": out / "colreg_episodes.csv"}
    files["table_md"].write_text(markdown_table(result.table, preset))
    write_csv(files["table_csv"], result.table)
    write_csv(files["episodes_csv"], result.episodes)
    if figures and result.records:
        from colav.plotting.trajectories import write_encounter_figures

        files.update(write_encounter_figures(result.records, result.verdicts, out,
                                             policy=policy))
    return files
