"""Which manoeuvre does a reward design prefer? Returns of scripted manoeuvres per encounter.

A trained agent can only be as COLREG-compliant as its reward makes compliance pay. This tool
runs the scripted manoeuvres of :mod:`colav.policies.scripted` (hold course, early starboard or
port turn, crossing ahead, slowing down, ...) through the COLREG encounters on the real
dynamics, and reports for each reward design the mean undiscounted episode return next to the
judge's thesis criterion and collision rate. If the compliant manoeuvre earns the highest
return, failures of an agent are an optimisation problem (exploration, local optima); if a
non-compliant manoeuvre earns more, the reward itself teaches it.

``colav reward-landscape`` prints the table (and writes ``landscape.md`` / ``landscape.csv``
with ``--out``). Episodes use seeds ``seed, seed + 1, ...`` with the suite's +-5 deg
variation. A policy may also be a shipped agent or an SB3 ``.zip`` (anything
:func:`colav.policies.resolve` takes), to put a trained agent's return
next to the scripted ones; ``reward_options`` (the env's ``reward_options``, e.g.
``{"qualitative": {"gamma_x_stbd": 0.005}}``) tries other reward constants.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

DEFAULT_POLICIES = ("hold_course", "starboard_early", "port_early", "cross_ahead", "slow_down")
DEFAULT_SCENARIOS = ("head_on", "crossing_starboard", "crossing_port")


def manoeuvre_returns(rewards=("qualitative", "risk"), scenarios=DEFAULT_SCENARIOS,
                      policies=DEFAULT_POLICIES, episodes: int = 5, seed: int = 0,
                      reward_options: dict | None = None) -> list[dict]:
    """One row per (reward, scenario, policy): mean / std return, thesis criterion, collisions.

    Every reward sees the same episodes (same seeds, same scripted actions), so the returns of
    one scenario are directly comparable across policies.
    """
    import gymnasium as gym

    import colav  # noqa: F401  (registers the env ids)
    from colav.colregs.judge import judge_episode
    from colav.envs.encounters import ENV_IDS
    from colav.evaluation.records import episode_statistics
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    if episodes < 1:
        raise ValueError("episodes must be >= 1")
    rows = []
    for reward in rewards:
        for sc in scenarios:
            if sc not in ENV_IDS:
                raise ValueError(f"unknown scenario {sc!r}; valid: {', '.join(ENV_IDS)}")
            env = gym.make(ENV_IDS[sc], reward=reward, reward_options=reward_options)
            for spec in policies:
                pol, name = resolve(spec)
                ret, passed, coll = [], [], []
                for ep in range(episodes):
                    rec = record_episode(env, pol, seed=seed + ep, policy_name=name)
                    st = episode_statistics(rec)
                    ret.append(st["return"])
                    passed.append(judge_episode(rec)[0].thesis_pass)
                    coll.append(st["collision"])
                rows.append({"reward": reward, "scenario": sc, "policy": str(spec),
                             "episodes": episodes, "return_mean": float(np.mean(ret)),
                             "return_std": float(np.std(ret)),
                             "thesis_success": float(np.mean(passed)),
                             "collision": float(np.mean(coll))})
            env.close()
    for r in rows:
        same = [q["return_mean"] for q in rows
                if q["reward"] == r["reward"] and q["scenario"] == r["scenario"]]
        r["rank"] = 1 + sum(v > r["return_mean"] for v in same)
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["| reward | scenario | manoeuvre | return (mean ± sd) | rank | thesis criterion | "
             "collisions |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['reward']} | {r['scenario']} | {r['policy']} | "
                     f"{r['return_mean']:.0f} ± {r['return_std']:.0f} | {r['rank']} | "
                     f"{100 * r['thesis_success']:.0f} % | {100 * r['collision']:.0f} % |")
    n = rows[0]["episodes"] if rows else 0
    return "\n".join(lines) + (f"\n\nUndiscounted episode return of scripted manoeuvres, "
                               f"{n} episodes each (±5° variation); rank 1 = highest return "
                               "within a reward and scenario.\n")


def write(rows: list[dict], out_dir) -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    md, csv_path = out / "landscape.md", out / "landscape.csv"
    md.write_text(markdown(rows))
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return {"md": md, "csv": csv_path}
