"""``colav judge``: judge the COLREG encounters in an AIS file (own ship vs every other ship)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

PROG = "colav judge"


def _error(msg) -> int:
    print(f"{PROG}: error: {msg}", file=sys.stderr)
    return 2


def _mmsi_list(text: str) -> list[int]:
    try:
        return [int(x) for x in text.replace(" ", "").split(",") if x]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma list of MMSIs: {text!r}") from None


def _run(args) -> int:
    from colav.colregs.tracks import TrackError
    from colav.data.ais import AISFormatError
    from colav.evaluation.judge_ais import judge_ais_file, markdown_table

    out = args.out if args.out is not None else f"judge_{Path(args.tracks).stem}"
    try:
        res = judge_ais_file(args.tracks, own_mmsi=args.own, preset=args.preset, dt=args.dt,
                             out_dir=out, targets=args.targets,
                             default_length=args.default_length,
                             figures=not args.no_figures)
    except (AISFormatError, TrackError, FileNotFoundError, ImportError) as exc:
        return _error(exc)
    except ValueError as exc:  # unknown preset, bad --dt / --default-length
        return _error(exc)
    except OSError as exc:
        return _error(f"{exc.filename or ''}: {exc.strerror or exc}")
    print(markdown_table(res))
    for path in res.files.values():
        print(f"wrote {path}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    from colav.colregs.presets import PRESETS
    from colav.evaluation.judge_ais import DEFAULT_DT, DEFAULT_LENGTH

    p = sub.add_parser(
        "judge", help="judge COLREG compliance of real tracks: an AIS file, one own ship "
                      "against every other ship (verdict table + one figure per encounter)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=f"""\
Judge the encounters recorded in an AIS file with the objective COLREG judge
(colav.colregs.judge_tracks, docs/colregs.md): one own ship, chosen by MMSI, against each
other ship of the file (the targets), each over the time both are reported.

Input: the tidy AIS CSV read by colav.data.ais (the shipped samples, e.g.
src/colav/data/files/dma_goteborg_2017-07-05_encounter.csv), one report a line:
  mmsi,timestamp,lat,lon,sog,cog,heading,length,name,ship_type,...
  timestamp UTC ISO 8601 (2017-07-05T19:00:01Z), lat/lon WGS84 degrees, sog knots,
  cog degrees true, length metres (may be empty). The DMA, MarineCadastre and thesis CSVs that
  colav.data.ais detects are read too. Every report of a judged ship needs lat, lon, sog and
  cog, and each ship's reports must be in strictly increasing time order (no duplicates).

Frame and time: positions go to a local metric frame, x north / y east [m] (UTM around the
judged reports); COG becomes a grid bearing in radians, SOG m/s, heading = COG. For each
target, both ships are sampled on a regular grid every --dt seconds over their overlap,
positions and speed linearly, course on the unit circle; nothing is extrapolated. Verdict
times are seconds since the own ship's first report (the CSV adds UTC columns). A ship with
no length in the file gets --default-length.

Written into --out (default ./judge_<file stem>):
  verdicts.csv    one row per target: mmsi, name, status (judged / not_applicable /
                  no_overlap), track info and the verdict's flat fields (as_dict)
  verdicts.md     the main fields (situation, compliant, COLREG score, violations, passing
                  side, crossed, CPA distance/time, latch time/range, ...) as a Markdown table,
                  also printed to stdout
  fig_<own>_<target>.png   one figure per target that overlaps the own ship: tracks (east
                  right, north up, metres), latch point, CPA segment, own-ship manoeuvre
                  onset and the verdict as caption

Bad input (a malformed row, NaN / not-available lat, lon, sog or cog, an out-of-order or
duplicate time, an MMSI not in the file, a ship with one report, an unknown preset) stops with
'{PROG}: error: FILE, line N, field F: ...' and exit status 2.""",
        epilog="example: colav judge src/colav/data/files/dma_goteborg_2017-07-05_encounter.csv "
               "--own 265410000 --out judge_dma")
    p.add_argument("tracks", metavar="TRACKS.csv", help="AIS file (tidy CSV)")
    p.add_argument("--own", type=int, default=None, metavar="MMSI",
                   help="MMSI of the own ship (default: the ship of the file's first report, "
                        "i.e. its line 2)")
    p.add_argument("--targets", type=_mmsi_list, default=None, metavar="MMSI,...",
                   help="judge only these target ships (default: every other ship)")
    p.add_argument("--preset", default="colav", metavar="P",
                   help=f"judge threshold preset: {', '.join(sorted(PRESETS))} (default colav)")
    p.add_argument("--dt", type=float, default=DEFAULT_DT,
                   help=f"time step of the common grid [s] (default {DEFAULT_DT:g})")
    p.add_argument("--default-length", type=float, default=DEFAULT_LENGTH, metavar="M",
                   help=f"length [m] of a ship without an AIS length (default "
                        f"{DEFAULT_LENGTH:g})")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output directory (default ./judge_<file stem>)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=_run)
