"""``colav evaluate``: run a policy through a scenario; write outcome tables and map figures."""

from __future__ import annotations

import argparse

from colav.registration import env_ids, scenario_names

EVALUATE_SCENARIOS = [*scenario_names("coastal", "replay"), *env_ids()]
"""Choices of ``--scenario``: the registry's real-world scenario names and every registered id."""


def _run(args) -> int:
    from colav.evaluation.evaluate import evaluate, format_table

    summary = evaluate(args.policy, args.scenario, args.episodes, args.out, seed=args.seed,
                       figures=not args.no_figures, traffic=not args.no_traffic,
                       max_steps=args.max_steps)
    print(format_table(summary))
    print(f"wrote {args.out}/episodes.csv, summary.json, records/ and "
          f"{len(summary['figures'])} figure(s)")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    from colav.policies.registry import policy_argument, policy_help

    p = sub.add_parser(
        "evaluate", help="run a policy (scripted, shipped agent or SB3 .zip) through a scenario "
                         "and write per-episode outcomes and overview map figures",
        description="Evaluate a policy: per-episode success, collision, grounding, progress and "
                    "CTE (episodes.csv, summary.json), episode records and overview figures "
                    "(thesis Fig. 4.2.7 style). The Trondheim, Ørland-Agdenes and Froan "
                    "scenarios use SYNTHETIC traffic; the tables and figures say so.")
    p.add_argument("--policy", default="los", type=policy_argument,
                   help=f"{policy_help()} (default los)")
    p.add_argument("--scenario", default="froan", choices=EVALUATE_SCENARIOS, metavar="SCENARIO",
                   help=f"{', '.join(scenario_names('coastal', 'replay'))} or a registered env "
                        f"id ({', '.join(env_ids())})")
    p.add_argument("--episodes", type=int, default=5, help="number of episodes (default 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.add_argument("--out", default="evaluation", help="output directory (default ./evaluation)")
    p.add_argument("--max-steps", type=int, default=None, help="cap on steps per episode")
    p.add_argument("--no-traffic", action="store_true", help="coastline scenarios without ships")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=_run)
