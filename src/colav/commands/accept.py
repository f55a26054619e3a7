"""``colav accept``: the acceptance / validation harness of issue [2.7] (library:
:mod:`colav.evaluation.acceptance_v2`)."""

from __future__ import annotations

import argparse
import sys
import textwrap


def _run(args) -> int:
    from colav.config import ConfigError
    from colav.evaluation.acceptance_v2 import run_acceptance_v2

    out = args.out or ("colav-validation" if args.validation else "colav-accept")
    try:
        res = run_acceptance_v2(args.policy, out=out, validation=args.validation,
                                quick=args.quick, jobs=args.jobs, resume=args.resume,
                                parts=tuple(args.only) if args.only else _all_parts(),
                                compare=None if args.no_compare else args.compare,
                                progress=not args.no_progress)
    except ConfigError as exc:
        print(f"colav accept: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ncolav accept: interrupted; the finished tasks are in {out}/tasks: run the "
              "same command with --resume to go on", file=sys.stderr)
        return 130
    print(f"{res['set']} set: {res['passed']} of {res['total']} bars met "
          f"({res['tasks_run']} tasks run, {res['wall_time']:.0f} s)")
    for b in res["bars"]:
        if b["status"] != "PASS":
            print(f"  FAIL {b['id']}: {b.get('value')}")
    print(f"wrote {out}/results.json, {out}/results.md, {out}/accept_config.json")
    return 0


def _all_parts() -> tuple:
    from colav.evaluation.acceptance_v2 import PARTS

    return PARTS


def add_parser(sub: argparse._SubParsersAction) -> None:
    from colav.commands.benchmark import _positive
    from colav.evaluation.acceptance_v2 import (
        ACCEPTANCE_SEED,
        COMPARE,
        PARTS,
        VALIDATION_SEED,
    )
    from colav.policies.registry import policy_argument, policy_help

    p = sub.add_parser(
        "accept",
        help="the issue-[2.7] acceptance table for one policy (or --validation: the same "
             "measures on the validation seeds, for choosing a checkpoint)",
        description=textwrap.fill(
            "Runs every row of the issue-[2.7] acceptance table (training sea, empty sea "
            "path following, thesis suite, give-way crossing from port, Imazu and DNV, the "
            "random suite, Trondheim / Orland-Agdenes / Froan, the heading spread over 8 "
            "headings and SB-MPC on the same episodes) and writes OUT/results.json and "
            "OUT/results.md (each bar, the value with its 95 % Wilson interval, PASS/FAIL) "
            "and OUT/accept_config.json. Acceptance seeds start at "
            f"{ACCEPTANCE_SEED:,}, validation seeds at {VALIDATION_SEED:,}; the two sets "
            "share no seed, random case or heading. Select on --validation only; the "
            "acceptance run happens once per shipped agent (docs/agents.md).", 79),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("policy", type=policy_argument, help=policy_help())
    p.add_argument("--validation", action="store_true",
                   help="the validation set (seeds, random cases and headings the acceptance "
                        "run never uses)")
    p.add_argument("--out", default=None,
                   help="output directory (default colav-accept, or colav-validation)")
    p.add_argument("--quick", action="store_true",
                   help="smoke-test counts (a few episodes per part, 2 headings)")
    p.add_argument("--jobs", type=_positive, default=1,
                   help="worker processes; the results do not depend on it (default 1)")
    p.add_argument("--resume", action="store_true",
                   help="keep the finished tasks of an interrupted run in --out (same "
                        "configuration)")
    p.add_argument("--only", action="append", choices=PARTS, metavar="PART",
                   help=f"run only this part (repeatable): {', '.join(PARTS)}")
    p.add_argument("--compare", default=COMPARE,
                   help=f"baseline run on the same episodes (default {COMPARE})")
    p.add_argument("--no-compare", action="store_true", help="no baseline")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)
