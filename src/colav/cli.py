"""The ``colav`` command line. Thin: parses arguments and calls library functions.

Sub-commands live in :mod:`colav.commands` (one module each, with ``add_parser``).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

import colav
import colav.commands


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="colav",
        description="colav: COLREG-compliant collision avoidance for autonomous surface vessels "
                    "with deep reinforcement learning (CyberShip II dynamics, 180-ray "
                    "rangefinder suite, thesis reward designs).",
        epilog="Frame: x north, y east (m); heading clockwise from north; bearings positive to "
               "starboard. Run 'colav COMMAND --help' for a command's options.",
    )
    p.add_argument("--version", action="version", version=f"colav {colav.__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for mod in sorted(pkgutil.iter_modules(colav.commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"colav.commands.{mod.name}")
        module.add_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
