"""``colav demo``: the main command — shipped agents through the COLREG suite and a coast."""

from __future__ import annotations

import argparse

from colav.registration import scenario_names

DEMO_SCENARIOS = scenario_names("coastal", "replay")
"""Choices of ``--scenario``: the registry's real-world scenarios."""


def _run(args) -> int:
    from colav.demo import main_cli

    return main_cli(args)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo", help="run the shipped agents through the COLREG suite and a real-world "
                     "scenario and write a report (the main command; no arguments needed)",
        description="Runs both shipped agents (and the LOS baseline) through the COLREG "
                    "encounter suite, the first Imazu cases and one real-world scenario, and "
                    "writes a self-contained "
                    "Markdown report with tables, trajectory figures and training curves.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--out", default="colav-demo", help="output directory for the report")
    p.add_argument("--episodes", type=int, default=10, help="episodes per COLREG scenario")
    p.add_argument("--full", action="store_true", help="the full 100 episodes per scenario")
    p.add_argument("--scenario", default="trondheim", choices=DEMO_SCENARIOS,
                   help="real-world scenario")
    p.add_argument("--real-episodes", type=int, default=3, help="episodes in that scenario")
    p.add_argument("--imazu-cases", type=int, default=4,
                   help="Imazu cases in the report's Imazu section (0: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.set_defaults(func=_run)
