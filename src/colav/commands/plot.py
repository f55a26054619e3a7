"""``colav plot``: figures from library functions (reward figures; training curves)."""

from __future__ import annotations

import argparse


def _run(args) -> int:
    if args.what == "rewards":
        from colav.plotting.reward_figures import write_all

        for path in write_all(args.out or "figures/rewards"):
            print(path)
        return 0
    if args.what == "training":
        if not args.run_dir:
            raise SystemExit("colav plot training needs a run directory: colav plot training RUN")
        from colav.plotting.training_curves import write_training_figures

        for path in write_training_figures(args.run_dir, args.out):
            print(path)
        return 0
    raise SystemExit(f"unknown plot {args.what!r}")


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plot", help="write figures (PNG): 'rewards' = thesis reward figures 3.4.1b-3.5.5; "
                     "'training RUN' = training statistics of a run (Fig. 4.2.1-4.2.3)",
        description="Write figures as PNG files (needs the render extra: matplotlib).")
    p.add_argument("what", choices=["rewards", "training"], help="which figure set")
    p.add_argument("run_dir", nargs="?", help="run directory (for 'training')")
    p.add_argument("--out", default=None,
                   help="output directory (default figures/rewards, or RUN/figures)")
    p.set_defaults(func=_run)
