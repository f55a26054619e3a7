"""``colav reward-landscape``: returns of scripted manoeuvres per encounter and reward design."""

from __future__ import annotations

import argparse


def _run(args) -> int:
    import json

    from colav.evaluation.landscape import manoeuvre_returns, markdown, write

    rows = manoeuvre_returns(rewards=args.rewards.split(","),
                             scenarios=args.scenarios.split(","),
                             policies=args.policies, episodes=args.episodes,
                             seed=args.seed,
                             reward_options=json.loads(args.reward_options)
                             if args.reward_options else None)
    print(markdown(rows))
    if args.out:
        for path in write(rows, args.out).values():
            print(f"wrote {path}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    from colav.evaluation.landscape import DEFAULT_POLICIES, DEFAULT_SCENARIOS
    from colav.policies.registry import policy_help, policy_list_argument

    p = sub.add_parser(
        "reward-landscape",
        help="which manoeuvre does each reward design pay most for, per COLREG encounter?",
        description="Runs scripted manoeuvres (hold course, early starboard/port turn, crossing "
                    "ahead, slowing down) through the COLREG encounters and prints, per reward "
                    "design, the mean episode return next to the thesis criterion. Shows "
                    "whether a reward makes the COLREG-compliant manoeuvre the best-paid one.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--rewards", default="qualitative,risk", help="comma list of reward designs")
    p.add_argument("--scenarios", default=",".join(DEFAULT_SCENARIOS),
                   help="comma list of encounters")
    p.add_argument("--policies", default=",".join(DEFAULT_POLICIES), type=policy_list_argument,
                   help=f"comma list of policies, each {policy_help()}")
    p.add_argument("--reward-options", default=None,
                   help='JSON reward constants, e.g. \'{"qualitative": {"gamma_x_stbd": 0.005}}\'')
    p.add_argument("--episodes", type=int, default=5, help="episodes per manoeuvre")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--out", default=None, help="directory for landscape.md / landscape.csv")
    p.set_defaults(func=_run)
