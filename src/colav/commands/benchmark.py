"""``colav benchmark``: policies x standard suites x headings -> episodes.csv, summary.json,
leaderboard.md and a figure grid (library: :mod:`colav.evaluation.benchmark`)."""

from __future__ import annotations

import argparse
import sys
import textwrap


def _suite_list(text: str) -> list[str]:
    """``--suite`` value: a comma list of :data:`colav.suites.SUITES` names."""
    from colav.suites import SUITES

    names = [s.strip() for s in text.split(",") if s.strip()]
    bad = [s for s in names if s not in SUITES]
    if bad or not names:
        raise argparse.ArgumentTypeError(f"unknown suite(s) {bad}; valid: {', '.join(SUITES)}")
    return names


def _headings(text: str) -> list[float]:
    """``--heading`` value: a comma list of degrees."""
    try:
        return [float(h) for h in text.split(",") if h.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--heading: expected degrees (e.g. 0,90), got "
                                         f"{text!r}") from None


def _positive(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return v


def _flat(groups) -> list:
    return [x for g in groups or () for x in g]


def default_policies() -> list[str]:
    """The shipped agents, hold_course and los (the acceptance run of issue [2.4])."""
    from colav.agents import available_agents

    return list(available_agents()) + ["hold_course", "los"]


def _run_multi(args) -> int:
    """``--multi``: self-play (:mod:`colav.evaluation.benchmark_multi`)."""
    from colav.agents import available_agents
    from colav.config import ConfigError
    from colav.evaluation.benchmark_multi import MULTI_SUITES, run_multi_benchmark

    policies = list(dict.fromkeys(_flat(args.policy))) or list(available_agents())
    suites = list(dict.fromkeys(_flat(args.suite))) or list(MULTI_SUITES)
    headings = list(dict.fromkeys(_flat(args.heading))) or [0.0]
    cases = [c.strip() for c in args.cases.split(",") if c.strip()] if args.cases else None
    unused = [flag for flag, on in (("--jobs", args.jobs != 1), ("--resume", args.resume),
                                    ("--preset", args.preset != "colav")) if on]
    if unused:
        print(f"note: --multi runs in one process with the colav judge preset and does not "
              f"resume; ignored: {', '.join(unused)}")
    try:
        res = run_multi_benchmark(policies, suites, episodes=args.episodes, seed=args.seed,
                                  out=args.out, headings=headings, exact=args.exact,
                                  cases=cases, progress=print)
    except ConfigError as exc:
        print(f"colav benchmark: error: {exc}", file=sys.stderr)
        return 2
    print(f"{res.wall_time:.0f} s")
    for f in res.files.values():
        print(f"wrote {f}")
    return 0


def _run(args) -> int:
    from colav.config import ConfigError

    if getattr(args, "multi", False):
        return _run_multi(args)
    from colav.evaluation.benchmark import run_benchmark

    policies = list(dict.fromkeys(_flat(args.policy))) or default_policies()
    suites = list(dict.fromkeys(_flat(args.suite))) or ["thesis", "imazu", "dnv"]
    headings = list(dict.fromkeys(_flat(args.heading))) or [0.0]
    cases = [c.strip() for c in args.cases.split(",") if c.strip()] if args.cases else None
    try:
        res = run_benchmark(policies, suites, episodes=args.episodes, seed=args.seed,
                            jobs=args.jobs, out=args.out, headings=headings,
                            resume=args.resume, exact=args.exact, cases=cases,
                            figures=not args.no_figures, preset=args.preset)
    except ConfigError as exc:
        print(f"colav benchmark: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ncolav benchmark: interrupted; the finished work units are in "
              f"{args.out}/episodes.csv: run the same command with --resume to go on",
              file=sys.stderr)
        return 130
    for note in res.notes:
        print(f"note: {note}")
    print(f"{res.units_run} work units run, {res.units_skipped} kept from an earlier run, "
          f"{res.wall_time:.0f} s")
    for key in ("episodes", "summary", "cases", "leaderboard", "config"):
        print(f"wrote {res.files[key]}")
    for f in res.files["figures"]:
        print(f"wrote {f}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    from colav.colregs.presets import PRESETS
    from colav.evaluation.benchmark import GEOMETRIC_VARIATION
    from colav.policies.registry import policy_help, policy_list_argument
    from colav.suites import SUITES

    suites = "\n".join(f"  {s.name:<15} {s.description}" for s in SUITES.values())
    cv, rv = GEOMETRIC_VARIATION["course_variation"], GEOMETRIC_VARIATION["range_variation"]
    p = sub.add_parser(
        "benchmark",
        help="run policies on the standard suites (thesis, Imazu, DNV, random, ...) and write "
             "a leaderboard",
        description=textwrap.fill(
            "Runs every policy on every case of the suites at every own-ship heading (the "
            "whole scene rotated), judges each episode (docs/colregs.md) and writes "
            "OUT/episodes.csv (one row per episode), OUT/summary.json (one row per policy x "
            "suite, rates with 95 % Wilson intervals), OUT/cases.json (per case), "
            "OUT/leaderboard.md and a figure grid (OUT/figures). Deterministic per seed and "
            "the same for any --jobs; interrupted, it goes on with --resume. See "
            "docs/benchmark.md.", 79),
        epilog=f"suites:\n{suites}\n\n" + textwrap.fill(
            f"Variation per episode (unless --exact): geometric cases (imazu, dnv, ais, ...) "
            f"course +-{cv:g} deg about the meeting point and start range x U(1, {1 + rv:g}); "
            "the thesis encounters their own +-5 deg (1 deg overtaking); the random suite's "
            "cases are episodes (--episodes N = N cases, one episode each). --heading rotates "
            "the whole scene, the real coastlines included.", 79),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", action="append", type=policy_list_argument, metavar="POLICY",
                   help=f"repeatable, or a comma list: {policy_help()} (default: the shipped "
                        "agents, hold_course and los)")
    p.add_argument("--suite", action="append", type=_suite_list, metavar="SUITE[,SUITE]",
                   help="repeatable, or a comma list of the suites below (default "
                        "thesis,imazu,dnv)")
    p.add_argument("--episodes", type=_positive, default=20,
                   help="episodes per case and heading, seeds SEED..SEED+N-1; for the random "
                        "suite the number of cases (default 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.add_argument("--jobs", type=_positive, default=1,
                   help="worker processes; the results do not depend on it (default 1)")
    p.add_argument("--out", default="colav-benchmark",
                   help="output directory (default colav-benchmark)")
    p.add_argument("--heading", action="append", type=_headings, metavar="DEG[,DEG]",
                   help="own-ship heading(s) [deg]: the whole scene rotated; repeatable or a "
                        "comma list; with several the leaderboard shows the spread (default 0)")
    p.add_argument("--resume", action="store_true",
                   help="keep the finished work units of an interrupted run in --out (the "
                        "configuration must be the same)")
    p.add_argument("--exact", action="store_true",
                   help="no per-episode variation: every episode the source geometry")
    p.add_argument("--cases", default=None, metavar="ID[,ID]",
                   help="only these case ids (for quick runs)")
    p.add_argument("--preset", default="colav", choices=sorted(PRESETS),
                   help="COLREG judge preset; its r_nm is the near-miss distance (default "
                        "colav)")
    p.add_argument("--no-figures", action="store_true", help="skip the figure grid")
    p.add_argument("--multi", action="store_true",
                   help="self-play: the policy in every seat of each case's ships (multi-ship "
                        "env, colav.multi; default suites imazu,random, default policies the "
                        "shipped agents); writes OUT/ships.csv, OUT/pairs.csv, "
                        "OUT/summary.json and OUT/selfplay.md (docs/benchmark.md)")
    p.set_defaults(func=_run)
