"""``colav replay``: recorded episodes (EpisodeRecord ``.npz``) -> video and/or figures."""

from __future__ import annotations

import argparse
from pathlib import Path


def episode_files(source) -> list[Path]:
    """The ``.npz`` episode files of ``source``: one file, or every ``*.npz`` below a directory."""
    p = Path(source)
    if p.is_dir():
        files = sorted(p.rglob("*.npz"))
        if not files:
            raise SystemExit(f"colav replay: no episode files (*.npz) under {p}")
        return files
    if not p.exists():
        raise SystemExit(f"colav replay: no such file or directory: {p}")
    return [p]


def _target(out: str, episode: Path, many: bool) -> Path:
    o = Path(out)
    return o.with_name(f"{o.stem}_{episode.stem}{o.suffix}") if many else o


def _run(args) -> int:
    from colav.evaluation.records import EpisodeRecord

    if not (args.video or args.figure):
        raise SystemExit("colav replay: give --video OUT.mp4|OUT.gif and/or --figure OUT.png|.pdf")
    if args.video and Path(args.video).suffix.lower() not in (".mp4", ".gif"):
        raise SystemExit(f"colav replay: --video must end in .mp4 or .gif, got {args.video!r}")
    if args.figure and Path(args.figure).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise SystemExit(f"colav replay: --figure must end in .png, .pdf or .svg, got "
                         f"{args.figure!r}")
    files = episode_files(args.episodes)
    many = len(files) > 1
    for f in files:
        try:
            rec = EpisodeRecord.load(f)
        except (OSError, ValueError) as exc:
            raise SystemExit(f"colav replay: {exc}") from exc
        if args.figure:
            from colav.plotting.trajectories import write_episode_figures

            formats = ("png", "pdf") if args.pdf else None
            for p in write_episode_figures(rec, _target(args.figure, f, many), formats=formats,
                                           lag=args.lag):
                print(p)
        if args.video:
            from colav.plotting.video import write_video

            print(write_video(rec, _target(args.video, f, many), fps=args.fps, every=args.every,
                              view_height=args.view))
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay", help="render recorded episodes (.npz) as a video (.mp4/.gif) and/or "
                       "thesis-style figures (.png/.pdf)",
        description="Render recorded episodes (EpisodeRecord .npz files, see "
                    "colav.evaluation.records) as videos and/or figures. A directory replays "
                    "every .npz below it, writing OUT_<episode>.<ext> per episode. Figures: "
                    "OUT (full-trajectory overview) and OUT_snippets (one panel per encounter: "
                    "own ship blue, target ships red, dotted outlines LAG steps earlier). "
                    "Needs the render extra (pip install \"colav-drl[render]\"); .mp4 also needs "
                    "the video extra (pip install \"colav-drl[video]\").")
    p.add_argument("episodes", help="an episode .npz file or a directory of them")
    p.add_argument("--video", metavar="OUT", help="write a video: OUT.mp4 or OUT.gif")
    p.add_argument("--figure", metavar="OUT", help="write figures: OUT.png, OUT.pdf or OUT.svg")
    p.add_argument("--pdf", action="store_true", help="write each figure as both PNG and PDF")
    p.add_argument("--fps", type=float, default=20.0, help="video frames per second (default 20)")
    p.add_argument("--every", type=int, default=None,
                   help="draw every N-th step (default 1 for mp4, 4 for gif)")
    p.add_argument("--view", type=float, default=3600.0,
                   help="height of the video's map view in metres (default 3600)")
    p.add_argument("--lag", type=int, default=100,
                   help="steps between solid and dotted outlines in snippets (default 100)")
    p.set_defaults(func=_run)
