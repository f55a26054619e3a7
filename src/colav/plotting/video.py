r"""Videos of recorded episodes: :class:`~colav.evaluation.records.EpisodeRecord` -> mp4 / gif.

Each frame is drawn by :class:`colav.rendering.Renderer2D` (the same view as the live window,
:data:`colav.rendering.FRAME_SHAPE` = (600, 800, 3) uint8) from a
:class:`~colav.world.snapshot.WorldSnapshot` rebuilt from the record:

* ships, static circles, path, cross-track error, progress and the reward terms of the step
  come from the record;
* the closest point is the path point at ``progress x path length``, the look-ahead point lies
  ``lookahead`` metres further on (default 3000 m, the env default);
* the sensor rays and the sector distances are **recomputed** from the recorded state (own
  pose, target ships, circles, land) by :func:`record_sensing`, which senses with the env's
  own sensing (:meth:`colav.sim.batch.BatchSim.sense` of a sensing-only core) with ``sensor``
  (default :class:`~colav.sensing.rangefinder.SensorConfig`, the env default): for a record of
  an env with that sensor the replayed sector features equal the agent's observation bit for
  bit (tested);
* a record has no per-step COLREG labels, so the panel's COLREG entry reads "none";
* land is drawn when the record's ``meta["map"]`` region can be loaded (see
  :func:`colav.plotting.trajectories.load_land`), and also used by the recomputed rays.

Writers: ``.mp4`` needs ``imageio`` and ``imageio-ffmpeg`` (``pip install "colav-drl[video]"``);
``.gif`` is written with Pillow (installed with matplotlib, i.e. the render extra, and with
imageio). Frames need pygame (``pip install "colav-drl[render]"``).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from colav.world.snapshot import clip_land, snapshot_from_arrays

VIDEO_HINT = 'pip install "colav-drl[video]"'
"""Command that installs the video extra (imageio, imageio-ffmpeg)."""


class MissingVideoExtra(ImportError):
    """Raised when an mp4 is asked for but imageio / imageio-ffmpeg are not installed."""


def _path_arclength(path: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])


def _along(path: np.ndarray, s_tab: np.ndarray, s: float) -> np.ndarray:
    s = min(max(s, 0.0), s_tab[-1])
    return np.array([np.interp(s, s_tab, path[:, 0]), np.interp(s, s_tab, path[:, 1])])


def record_sensing(record, land=None, sensor=None, steps=None) -> Iterator:
    """Yield ``(k, Sensing)`` for the samples ``steps`` (default all) of ``record``: what the
    agent's rangefinder read at sample k, from the env's one sensing gather
    (:meth:`colav.sim.batch.BatchSim.sense`) on the recorded own pose, target ships (frozen at
    their recorded state), circles and land. One sensing-only core serves the whole record:
    circles and land are packed once, pose and ships set per sample.

    ``land``: shapely polygons, default the record's ``meta["map"]`` region;
    ``sensor``: the env's :class:`~colav.sensing.rangefinder.SensorConfig` (default config).
    """
    from colav.plotting.trajectories import load_land
    from colav.sensing.rangefinder import SensorConfig
    from colav.sim.batch import BatchSim
    from colav.world.obstacles import StaticCircles, StaticPolygons, TargetShips

    sim = BatchSim.for_sensing(sensor or SensorConfig())
    land = load_land(record.meta.get("map")) if land is None else land
    sim.set_land(0, StaticPolygons(land or ()))
    c = np.asarray(record.circles, float).reshape(-1, 3)
    sim.set_circles(0, StaticCircles(c[:, :2], c[:, 2]))
    n_ships = record.ship_pos.shape[1]
    for k in range(record.n_steps + 1) if steps is None else steps:
        ships = TargetShips.at_state(record.ship_pos[k], record.ship_vel[k],
                                     record.ship_heading[k], record.ship_length,
                                     record.ship_beam) if n_ships else None
        x, y, psi = (float(v) for v in record.own[k, :3])
        sim.set_pose(0, x, y, psi)
        sim.set_ships(0, ships)
        yield k, sim.reading(0)


def record_snapshots(record, land=None, sensor=None, lookahead: float = 3000.0,
                     every: int = 1, land_radius: float = 4000.0) -> Iterator:
    """Yield a :class:`~colav.world.snapshot.WorldSnapshot` for every ``every``-th sample
    (always including the last one). ``land``: shapely polygons, default from ``meta["map"]``."""
    from colav.plotting.trajectories import credit_line, load_land
    from colav.sensing.rangefinder import SensorConfig, ray_angles
    from colav.sensing.sectors import sector_partition

    sc = sensor or SensorConfig()
    angles = ray_angles(sc.n_rays)
    kappa = sector_partition(sc.n_rays, sc.n_sectors, sc.gamma_c)
    land = load_land(record.meta.get("map")) if land is None else land
    credit = credit_line(record, land)
    path = np.asarray(record.path, float)
    s_tab = _path_arclength(path)
    circles = np.asarray(record.circles, float).reshape(-1, 3)
    L0 = float(record.meta.get("own_length", 12.55))
    B0 = float(record.meta.get("own_beam", 2.9))
    T = record.n_steps
    steps = list(range(0, T + 1, max(1, int(every))))
    if steps[-1] != T:
        steps.append(T)
    for k, reading in record_sensing(record, land=land, sensor=sc, steps=steps):
        own = np.asarray(record.own[k], float)
        ext, holes = clip_land(land, own[0], own[1], land_radius) if land else ((), ())
        prog = float(record.progress[k])
        s = prog * s_tab[-1]
        terms = {name: float(v[k - 1]) for name, v in record.reward_terms.items()} if k else {}
        yield snapshot_from_arrays(
            time=float(record.t[k]), own=own, own_length=L0, own_beam=B0,
            ship_pos=record.ship_pos[k], ship_vel=record.ship_vel[k],
            ship_heading=record.ship_heading[k], ship_length=record.ship_length,
            ship_beam=record.ship_beam, circles=circles, land=ext, land_holes=holes, path=path,
            closest_point=_along(path, s_tab, s),
            lookahead_point=_along(path, s_tab, s + lookahead),
            sensor_range=sc.range, ray_angles=angles, ray_distances=reading.scan.distance,
            ray_sector=kappa, sector_distance=reading.sector_distance,
            cross_track_error=float(record.cte[k]), progress=prog, reward_terms=terms,
            attribution=credit)


def record_frames(record, every: int = 1, view_height: float = 3600.0, **kw) -> Iterator:
    """Yield RGB frames (:data:`colav.rendering.FRAME_SHAPE`, uint8) of ``record``."""
    from colav.rendering.renderer2d import Renderer2D

    r = Renderer2D("rgb_array", view_height=view_height)
    try:
        for snap in record_snapshots(record, every=every, **kw):
            yield r.render(snap)
    finally:
        r.close()


def write_video(record, out, fps: float = 20.0, every: int | None = None,
                scale: float | None = None, **kw) -> Path:
    """Write ``record`` as ``out`` (``.mp4`` or ``.gif``); returns the path.

    Args:
        fps: frames per second of the file.
        every: draw every ``every``-th step (default 1 for mp4, 4 for gif).
        scale: frame scale factor (default 1 for mp4, 0.75 for gif, to keep files small).
        kw: passed to :func:`record_snapshots` (``land``, ``sensor``, ``lookahead``) and
            ``view_height``.
    """
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".mp4", ".gif"):
        raise ValueError(f"video must end in .mp4 or .gif, got {out.name!r}")
    gif = suffix == ".gif"
    every = (4 if gif else 1) if every is None else int(every)
    scale = (0.75 if gif else 1.0) if scale is None else float(scale)
    if every < 1 or not 0 < scale <= 4:
        raise ValueError("every must be >= 1 and scale in (0, 4]")
    out.parent.mkdir(parents=True, exist_ok=True)
    frames = record_frames(record, every=every, **kw)
    if gif:
        _write_gif(frames, out, fps, scale)
    else:
        _write_mp4(frames, out, fps, scale)
    return out


def _resize(frame: np.ndarray, scale: float) -> np.ndarray:
    if scale == 1.0:
        return frame
    from PIL import Image

    h, w = frame.shape[:2]
    size = (max(16, int(round(w * scale / 2)) * 2), max(16, int(round(h * scale / 2)) * 2))
    return np.asarray(Image.fromarray(frame).resize(size, Image.LANCZOS))


def _write_mp4(frames, out: Path, fps: float, scale: float) -> None:
    try:
        import imageio.v2 as iio
        import imageio_ffmpeg  # noqa: F401
    except ImportError as exc:
        raise MissingVideoExtra(f"writing .mp4 needs imageio and imageio-ffmpeg; install them "
                                f"with: {VIDEO_HINT} (or write a .gif)") from exc
    writer = iio.get_writer(out, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                            quality=7, macro_block_size=8, pixelformat="yuv420p")
    try:
        for f in frames:
            writer.append_data(_resize(f, scale))
    finally:
        writer.close()


def _write_gif(frames, out: Path, fps: float, scale: float) -> None:
    try:
        from PIL import Image
    except ImportError as exc:  # pragma: no cover - Pillow comes with matplotlib and imageio
        raise MissingVideoExtra(f"writing .gif needs Pillow; install it with: {VIDEO_HINT}") \
            from exc
    # Octree quantisation keeps small areas of saturated colour (ships, rays) exact.
    images = [Image.fromarray(_resize(f, scale)).quantize(256, method=Image.Quantize.FASTOCTREE)
              for f in frames]
    if not images:
        raise ValueError("no frames to write")
    images[0].save(out, save_all=True, append_images=images[1:],
                   duration=max(20, int(round(1000.0 / fps))), loop=0, optimize=False)
