"""``colav colreg-test``: run the COLREG encounter scenarios, judge them and write the table."""

from __future__ import annotations

import argparse

from colav.registration import scenario_names

COLREG_SCENARIOS = scenario_names("encounter")
"""Names ``--scenarios`` accepts (besides ``all``): the registry's encounters."""


def scenario_list(text: str) -> str:
    """``--scenarios`` value: ``all`` or a comma list of :data:`COLREG_SCENARIOS` names."""
    if text.strip() == "all":
        return "all"
    names = [s.strip() for s in text.split(",")]
    bad = [s for s in names if s not in COLREG_SCENARIOS]
    if bad:
        raise argparse.ArgumentTypeError(f"unknown scenarios {bad}; valid: "
                                         f"{', '.join(COLREG_SCENARIOS)} or 'all'")
    return ",".join(names)


TS_BEHAVIOURS = {
    "none": "constant velocity (the thesis)",
    "colreg": "the old fixed 30 deg starboard rule (ReactiveTargetShips)",
    "rules": "the rule-following state machine (colav.baselines.rules)",
    "sbmpc": "scenario-based MPC, course offsets (colav.baselines.sbmpc)",
    "vo": "velocity obstacles, courses only (colav.baselines.vo)",
}
"""``--ts-behaviour`` names and what they do (besides a ``module:Class`` planner)."""


def ts_behaviour_list(text: str) -> str | tuple[str, ...]:
    """``--ts-behaviour`` value: one behaviour for every target ship, or a comma list with one
    per target ship (the COLREG encounters have one ship each, so a list of one); each a
    :data:`TS_BEHAVIOURS` name or a ``module:Class`` planner."""
    names = [s.strip() for s in text.split(",")]
    valid = f"{', '.join(TS_BEHAVIOURS)} or a 'module:Class' planner"
    bad = [s for s in names if s not in TS_BEHAVIOURS
           and not (":" in s and all(p.strip() for p in s.split(":", 1)))]
    if bad:
        raise argparse.ArgumentTypeError(f"unknown target-ship behaviours {bad}; valid: {valid}")
    if len(names) != 1:
        raise argparse.ArgumentTypeError(
            f"{len(names)} behaviours given ({text!r}), but every COLREG encounter has one "
            f"target ship: give one name ({valid})")
    return names[0]


def _run(args) -> int:
    from colav.evaluation.colreg_harness import run_colreg_tests

    opts = {}
    if args.ts_behaviour != "none":
        opts["ts_behaviour"] = args.ts_behaviour
    if args.variation is not None:
        opts["bearing_variation"] = opts["course_variation"] = args.variation
    res = run_colreg_tests(args.policy, scenarios=args.scenarios, episodes=args.episodes,
                           seed=args.seed, preset=args.preset, out_dir=args.out,
                           figures=not args.no_figures, scenario_options=opts or None)
    from colav.evaluation.colreg_harness import markdown_table

    print(markdown_table(res.table, args.preset))
    if args.out:
        for path in res.files.values():
            print(f"wrote {path}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    from colav.colregs.presets import PRESETS
    from colav.policies.registry import policy_argument, policy_help

    p = sub.add_parser(
        "colreg-test",
        help="run the COLREG encounter scenarios with a policy and judge COLREG compliance",
        description="Runs head-on, crossing (starboard/port), overtaking and overtaken "
                    "encounters with seeded +-5 deg variation, judges every episode objectively "
                    "(docs/colregs.md) and writes a table like thesis Table 4.2.1 (Markdown + "
                    "CSV), a per-episode verdict CSV and trajectory figures.")
    p.add_argument("--policy", default="hold_course", type=policy_argument,
                   help=f"{policy_help()} (default hold_course)")
    p.add_argument("--scenarios", default="all", type=scenario_list,
                   help=f"'all' or a comma list of {', '.join(COLREG_SCENARIOS)}")
    p.add_argument("--episodes", type=int, default=100, help="episodes per scenario (100)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (0)")
    p.add_argument("--preset", default="colav", choices=sorted(PRESETS),
                   help="judge threshold preset (colav)")
    p.add_argument("--ts-behaviour", default="none", type=ts_behaviour_list,
                   metavar="NAME[,NAME...]",
                   help="target-ship behaviour, one per target ship (comma list; the "
                        "encounters have one ship each): "
                        + "; ".join(f"{k}: {v}" for k, v in TS_BEHAVIOURS.items())
                        + "; or module:Class, a planner class. Planned ships (rules, sbmpc, vo) "
                        "see every vessel AIS-like and judge from their own bridge "
                        "(docs/baselines.md §5) (default none)")
    p.add_argument("--variation", type=float, default=None,
                   help="half-width of the bearing and course variation [deg] (scenario default)")
    p.add_argument("--out", default=None, help="output directory (tables, CSV, figures)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=_run)
