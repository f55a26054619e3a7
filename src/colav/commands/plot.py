"""``colav plot``: figures from library functions (reward figures; training curves)."""

from __future__ import annotations

import argparse


def _run(args) -> int:
    if args.what == "rewards":
        # The directory may be given as ``colav plot rewards OUT_DIR`` or with ``--out``.
        if args.run_dir and args.out and args.run_dir != args.out:
            raise SystemExit(f"colav plot rewards: two output directories given "
                             f"({args.run_dir!r} and --out {args.out!r}); give one")
        from colav.plotting.reward_figures import write_all

        for path in write_all(args.out or args.run_dir or "figures/rewards"):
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
        description="Write figures as PNG files (needs the render extra: matplotlib): "
                    "colav plot rewards [OUT_DIR | --out OUT_DIR]; "
                    "colav plot training RUN [--out OUT_DIR].")
    p.add_argument("what", choices=["rewards", "training"], help="which figure set")
    p.add_argument("run_dir", nargs="?", metavar="DIR",
                   help="'training': the run directory; 'rewards': the output directory")
    p.add_argument("--out", default=None,
                   help="output directory (default figures/rewards, or RUN/figures)")
    p.set_defaults(func=_run)
