"""Evaluate a policy on a scenario: per-episode outcomes, a table, and overview figures.

``evaluate(policy, scenario, episodes, out_dir)`` runs ``episodes`` seeded episodes through
:func:`colav.evaluation.rollout.record_episode` and writes into ``out_dir``:

* ``episodes.csv`` / ``summary.json``: per episode success (goal reached without collision),
  collision, grounding (collision with land), ship collision, progress, mean and max |CTE|,
  steps, return; with the COLREG judge of :mod:`colav.colregs` (docs/colregs.md) the number of
  judged encounters, compliant ones and hard violations per episode, and
  ``colreg_verdicts.csv`` with every verdict;
* ``records/episode_<seed>.npz``: the :class:`EpisodeRecord` of each episode;
* ``overview_<scenario>_<seed>.png``: the map figure (thesis Fig. 4.1.1-4.1.3 / 4.2.7 style).

Every table and figure of a synthetic-traffic scenario carries the caveat
(:data:`colav.envs.coastal.SYNTHETIC_NOTE`).

``policy`` is anything :func:`colav.policies.resolve` takes: a policy name (the scripted
manoeuvres, ``los``, ``los-path``, the shipped agents), an agent directory, an SB3 ``.zip``,
``module:Class`` or a policy object. The same policy, env and seeds give the same episodes as
``colav colreg-test`` (both run :func:`~colav.evaluation.rollout.record_episode`).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from colav.evaluation.records import episode_statistics
from colav.policies import PathLOSPolicy, resolve  # noqa: F401  (PathLOSPolicy: old path)


def make_policy(spec, env=None):
    """Old name of :func:`colav.policies.resolve` (``env`` is unused: the rollout loop hands the
    env to the policy's ``reset``)."""
    return resolve(spec)


def _judge():
    """The COLREG judge (``colav.colregs.judge.judge_episode``, docs/colregs.md) if installed."""
    try:
        from colav.colregs.judge import judge_episode
    except ImportError:
        return None
    return judge_episode


def episode_row(rec, env_world_polygons=None) -> dict:
    """Outcome row of one :class:`EpisodeRecord`: its :func:`episode_statistics`, rounded
    (grounding = collision with land; mean |CTE| over all T+1 samples)."""
    st = episode_statistics(rec)
    return {
        "seed": rec.meta.get("seed"),
        "success": st["success"],
        "collision": st["collision"],
        "grounding": st["grounding"],
        "ship_collision": st["ship_collision"],
        "progress": round(st["progress"], 4),
        "mean_abs_cte": round(st["mean_abs_cte"], 2),
        "max_abs_cte": round(st["max_abs_cte"], 2),
        "steps": st["steps"],
        "return": round(st["return"], 3),
        "min_ship_distance": round(st["min_ship_distance"], 1),
    }


def evaluate(policy: str, scenario: str = "froan", episodes: int = 5, out_dir=None,
             seed: int = 0, figures: bool = True, traffic: bool = True,
             max_steps: int | None = None) -> dict:
    """Run and record ``episodes`` episodes; write the table, summary and figures to ``out_dir``."""
    import gymnasium as gym

    import colav  # noqa: F401  (registers the envs)
    from colav.envs.coastal import ENV_OF, SCENARIO_CLASSES
    from colav.evaluation.rollout import record_episode

    if scenario in ENV_OF:
        env_id = ENV_OF[scenario]
    elif scenario in gym.registry:
        env_id = scenario
    else:
        raise ValueError(f"unknown scenario {scenario!r}; valid: {sorted(SCENARIO_CLASSES)} or "
                         f"a registered env id")
    opts = {} if scenario == "goteborg_replay" or scenario not in ENV_OF else {"traffic": traffic}
    env = gym.make(env_id, scenario_options=opts) if opts else gym.make(env_id)
    pol, pol_name = resolve(policy)
    base = env.unwrapped
    note = getattr(base.scenario, "traffic_note", "")
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        (out / "records").mkdir(parents=True, exist_ok=True)
    judge = _judge()
    rows, stats, figs, verdict_rows = [], [], [], []
    for k in range(episodes):
        ep_seed = seed + k
        rec = record_episode(env, pol, seed=ep_seed, max_steps=max_steps, policy_name=pol_name)
        rec.meta["traffic_note"] = note
        row = episode_row(rec)
        stats.append(episode_statistics(rec))
        if judge is not None:
            try:
                verdicts = [v for v in judge(rec) if v.applicable]
                row["colreg_encounters"] = len(verdicts)
                row["colreg_compliant"] = sum(bool(v.compliant) for v in verdicts)
                row["colreg_hard_violations"] = sum(bool(v.hard_violation) for v in verdicts)
                row["colreg_situations"] = "+".join(v.situation for v in verdicts)
                for v in verdicts:
                    verdict_rows.append({"seed": ep_seed, **v.as_dict()})
            except Exception as exc:  # the judge is optional; never lose an evaluation to it
                row["colreg_error"] = str(exc)
        rows.append(row)
        if out is not None:
            rec.save(out / "records" / f"episode_{ep_seed}.npz")
            if figures:
                from colav.plotting.trajectories import overview_figure

                figs.append(str(overview_figure(rec, out / f"overview_{scenario}_{ep_seed}.png")))
    summary = {
        "env_id": env_id, "scenario": scenario, "policy": pol_name, "episodes": episodes,
        "traffic": traffic, "traffic_note": note,
        "success_rate": _mean(stats, "success"),
        "collision_rate": _mean(stats, "collision"),
        "grounding_rate": _mean(stats, "grounding"),
        "mean_progress": _mean(stats, "progress"),
        "mean_abs_cte": _mean(stats, "mean_abs_cte"),
        "colreg_judge": judge is not None,
        "figures": figs,
    }
    if out is not None:
        with open(out / "episodes.csv", "w", newline="", encoding="utf-8") as fh:
            if note:
                fh.write(f"# {note}\n")
            fields = list(rows[0]) if rows else ["seed"]
            wr = csv.DictWriter(fh, fieldnames=fields)
            wr.writeheader()
            wr.writerows(rows)
        if verdict_rows:
            with open(out / "colreg_verdicts.csv", "w", newline="", encoding="utf-8") as fh:
                if note:
                    fh.write(f"# {note}\n")
                fields = sorted({k for r in verdict_rows for k in r},
                                key=lambda k: (k != "seed", k))
                wr = csv.DictWriter(fh, fieldnames=fields)
                wr.writeheader()
                wr.writerows(verdict_rows)
        with open(out / "summary.json", "w", encoding="utf-8") as fh:
            json.dump({**summary, "episodes_table": rows}, fh, indent=2, default=str)
    summary["rows"] = rows
    return summary


def _mean(stats: list[dict], key: str) -> float:
    """Mean over the episodes of one statistic (of the unrounded values; 0 without episodes)."""
    return float(np.mean([s[key] for s in stats])) if stats else 0.0


def format_table(summary: dict) -> str:
    """A plain-text table of the episode rows, with the traffic caveat line."""
    rows = summary["rows"]
    cols = ["seed", "success", "collision", "grounding", "progress", "mean_abs_cte", "steps"]
    if rows and "colreg_encounters" in rows[0]:
        cols += ["colreg_encounters", "colreg_compliant"]
    lines = [f"{summary['scenario']} / {summary['policy']}: {summary['episodes']} episodes"]
    if summary.get("traffic_note"):
        lines.append(f"NOTE: {summary['traffic_note']}")
    lines.append("  ".join(f"{c.replace('colreg_', 'colreg ')[:14]:>14}" for c in cols))
    for r in rows:
        lines.append("  ".join(f"{str(r.get(c, '')):>14}" for c in cols))
    lines.append(f"success rate {summary['success_rate']:.2f}, collision rate "
                 f"{summary['collision_rate']:.2f}, grounding rate {summary['grounding_rate']:.2f}")
    return "\n".join(lines)
