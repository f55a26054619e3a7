"""Acceptance evaluation of an agent (the figures of docs/agents.md), with the baselines on the
same episodes.

``python -m colav.evaluation.acceptance POLICY --out DIR [--quick]`` measures, deterministic
policy, seeds disjoint from training (training uses seed + rank at reset only, so seeds
>= 1,000,000 are fresh episodes):

1. the training distribution (``colav/MovingObstacles-v0``, 200 episodes): success (goal
   without collision) and collision rate, next to the LOS baseline (no collision avoidance);
2. the COLREG suite (5 scenarios x 100 episodes, +-5 deg): thesis criterion, COLREG compliance,
   hard-violation rate and mean scores, next to ``hold_course``;
3. Trondheim, Orland-Agdenes, Froan (20 episodes each, synthetic traffic): success, collision,
   grounding, next to the ``los-path`` baseline.

Writes ``results.json`` and ``results.md`` into DIR. ``--only colreg`` runs part 2 alone (the
part that depends on the COLREG judge: re-judging after a judge change needs nothing else).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

TRAIN_SEED = 1_000_000
SYNTHETIC = ("Traffic in Trondheim, Orland-Agdenes and Froan is synthetic (modelled, not real "
             "AIS). Map data (c) OpenStreetMap contributors (ODbL).")


PARTS = ("training", "colreg", "real")


def run_acceptance(policy: str, out_dir, train_episodes: int = 200, colreg_episodes: int = 100,
                   real_episodes: int = 20, baselines: bool = True, parts=PARTS) -> dict:
    from colav.evaluation.colreg_harness import run_colreg_tests
    from colav.evaluation.evaluate import evaluate

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res: dict = {"policy": policy, "note": SYNTHETIC}

    def train_dist(pol):
        s = evaluate(pol, scenario="colav/MovingObstacles-v0", episodes=train_episodes,
                     seed=TRAIN_SEED, out_dir=None, figures=False)
        return {"episodes": train_episodes, "success_rate": s["success_rate"],
                "collision_rate": s["collision_rate"], "mean_progress": s["mean_progress"]}

    unknown = set(parts) - set(PARTS)
    if unknown:
        raise ValueError(f"unknown acceptance part(s) {sorted(unknown)}; valid: {list(PARTS)}")
    if "training" in parts:
        res["training_distribution"] = train_dist(policy)
        if baselines:
            res["training_distribution_los"] = train_dist("los")
        print("training distribution:", res["training_distribution"], flush=True)

    def colreg(pol):
        r = run_colreg_tests(pol, scenarios="all", episodes=colreg_episodes, seed=TRAIN_SEED,
                             out_dir=out / "colreg" / pol.replace("/", "_"), figures=True)
        return {row["scenario"]: {k: row[k] for k in
                                  ("episodes", "thesis_success", "compliance", "hard_violation",
                                   "collision", "colreg_score_mean", "clearance_mean",
                                   "real_risk")} for row in r.table}

    if "colreg" in parts:
        res["colreg"] = colreg(policy)
        if baselines:
            res["colreg_hold_course"] = colreg("hold_course")
        print("colreg:", json.dumps(res["colreg"], indent=1), flush=True)

    def real(pol):
        out_r = {}
        for sc in ("trondheim", "orland_agdenes", "froan"):
            s = evaluate(pol, scenario=sc, episodes=real_episodes, seed=TRAIN_SEED,
                         out_dir=out / "real" / pol.replace("/", "_") / sc, figures=False)
            out_r[sc] = {k: s[k] for k in ("episodes", "success_rate", "collision_rate",
                                           "grounding_rate", "mean_progress")}
        return out_r

    if "real" in parts:
        res["real_world"] = real(policy)
        if baselines:
            res["real_world_los_path"] = real("los-path")
        print("real world:", res["real_world"], flush=True)
    (out / "results.json").write_text(json.dumps(res, indent=2, default=float))
    (out / "results.md").write_text(to_markdown(res))
    return res


def to_markdown(res: dict) -> str:
    pol = res["policy"]
    lines = [f"## Acceptance results: `{pol}`", ""]
    td, tl = res.get("training_distribution"), res.get("training_distribution_los")
    if td:
        lines += ["Training distribution (`colav/MovingObstacles-v0`, fresh seeds):", "",
                  "| policy | episodes | success | collisions | mean progress |",
                  "|---|---|---|---|---|",
                  f"| {pol} | {td['episodes']} | {100 * td['success_rate']:.1f} % | "
                  f"{100 * td['collision_rate']:.1f} % | {td['mean_progress']:.2f} |"]
    if tl:
        lines.append(f"| LOS baseline | {tl['episodes']} | {100 * tl['success_rate']:.1f} % | "
                     f"{100 * tl['collision_rate']:.1f} % | {tl['mean_progress']:.2f} |")
    if "colreg" in res:
        lines += ["", "COLREG suite (±5° variation):", "",
                  "| scenario | policy | n | thesis criterion | COLREG compliance | "
                  "hard violations | collisions | mean COLREG score |",
                  "|---|---|---|---|---|---|---|---|"]
    for sc, r in res.get("colreg", {}).items():
        for name, rr in ((pol, r), ("hold_course", res.get("colreg_hold_course", {}).get(sc))):
            if rr is None:
                continue
            lines.append(f"| {sc} | {name} | {rr['episodes']} | "
                         f"{100 * rr['thesis_success']:.0f} % | {100 * rr['compliance']:.0f} % | "
                         f"{100 * rr['hard_violation']:.0f} % | {100 * rr['collision']:.0f} % | "
                         f"{rr['colreg_score_mean']:.2f} |")
    if "real_world" in res:
        lines += ["", f"Real-world scenarios. **{SYNTHETIC}**", "",
                  "| scenario | policy | n | success | collision | grounding | progress |",
                  "|---|---|---|---|---|---|---|"]
    for sc, r in res.get("real_world", {}).items():
        for name, rr in ((pol, r), ("los-path", res.get("real_world_los_path", {}).get(sc))):
            if rr is None:
                continue
            lines.append(f"| {sc} | {name} | {rr['episodes']} | "
                         f"{100 * rr['success_rate']:.0f} % | {100 * rr['collision_rate']:.0f} % | "
                         f"{100 * rr['grounding_rate']:.0f} % | {rr['mean_progress']:.2f} |")
    out = [x for k, x in enumerate(lines) if x or k == 0 or lines[k - 1]]  # no double blanks
    return "\n".join(out) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    from colav.policies.registry import policy_argument, policy_help

    ap.add_argument("policy", type=policy_argument, help=policy_help())
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true", help="10/5/2 episodes (smoke test)")
    ap.add_argument("--no-baselines", action="store_true")
    ap.add_argument("--only", choices=PARTS, action="append",
                    help="run only this part (repeatable); default: all three")
    args = ap.parse_args()
    n = (10, 5, 2) if args.quick else (200, 100, 20)
    run_acceptance(args.policy, args.out, *n, baselines=not args.no_baselines,
                   parts=tuple(args.only or PARTS))


if __name__ == "__main__":
    main()
