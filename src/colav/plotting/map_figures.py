"""Map figures of the real-coastline scenarios (thesis Fig. 4.1.1-4.1.3 and 4.2.7 style).

* :func:`overview_figure` draws a recorded episode (:class:`~colav.evaluation.records.
  EpisodeRecord`): land (OSM), the desired path (dashed black), the target-ship tracks (dotted
  red, hulls at their initial positions), the own-ship trajectory (dashed blue).
* :func:`scenario_figure` draws a freshly spawned scenario (path and the traffic's planned tracks)
  like Fig. 4.1.1-4.1.3.

Every map carries a km scale bar, "© OpenStreetMap contributors (ODbL)" and, for modelled
traffic, the synthetic-traffic caveat. matplotlib is imported inside the functions (Agg canvas,
no pyplot state). Axes: east to the right, north up, in km from the region's SW corner.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

LAND = "#d9c7a0"
WATER = "#dcebf5"


def _figure(width=7.0, height=7.0):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=120)
    FigureCanvasAgg(fig)
    return fig


def _draw_land(ax, region_name, bounds):
    from matplotlib.collections import PolyCollection

    from colav.data.coast import load_region

    reg = load_region(region_name)
    x0, x1, y0, y1 = bounds  # east_min, east_max, north_min, north_max [m]
    polys = []
    for p in reg.polygons:
        bx0, by0, bx1, by1 = p.bounds  # (north_min, east_min, north_max, east_max)
        if by1 < x0 or by0 > x1 or bx1 < y0 or bx0 > y1:
            continue
        ext = np.asarray(p.exterior.coords)
        polys.append(np.column_stack([ext[:, 1], ext[:, 0]]) / 1000.0)
    ax.add_collection(PolyCollection(polys, facecolors=LAND, edgecolors="#7a6a4f",
                                     linewidths=0.3, zorder=1))


def _scale_bar(ax, span_km):
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    nice = [0.5, 1, 2, 5, 10]
    length = max(v for v in nice if v <= max(span_km / 4.0, 0.5))
    bx, by = x0 + 0.05 * (x1 - x0), y0 + 0.05 * (y1 - y0)
    ax.plot([bx, bx + length], [by, by], color="k", lw=3, solid_capstyle="butt", zorder=6)
    ax.text(bx + length / 2, by + 0.015 * (y1 - y0), f"{length:g} km", ha="center",
            va="bottom", fontsize=8, zorder=6)


def _hull(x, y, psi, L, B):
    from colav.geometry import ship_outline

    o = ship_outline(L, B)
    c, s = np.cos(psi), np.sin(psi)
    px = x + c * o[:, 0] - s * o[:, 1]
    py = y + s * o[:, 0] + c * o[:, 1]
    return np.column_stack([py, px]) / 1000.0  # (east, north) km


def _finish(ax, fig, title, note, attribution, bounds):
    x0, x1, y0, y1 = bounds
    ax.set_xlim(x0 / 1000, x1 / 1000)
    ax.set_ylim(y0 / 1000, y1 / 1000)
    ax.set_aspect("equal")
    ax.set_facecolor(WATER)
    ax.set_xlabel("east [km]")
    ax.set_ylabel("north [km]")
    ax.set_title(title, fontsize=10)
    _scale_bar(ax, (x1 - x0) / 1000)
    ax.text(0.995, 0.005, attribution, transform=ax.transAxes, ha="right", va="bottom",
            fontsize=7, color="#333", zorder=7,
            bbox=dict(facecolor="white", alpha=0.7, edgecolor="none", pad=1))
    if note:
        fig.text(0.5, 0.01, note, ha="center",
                 va="bottom", fontsize=7.5, color="#a00" if "synthetic" in note else "#333",
                 wrap=True)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.85)


def _bounds(points_en, margin=1500.0, square=True):
    pts = np.asarray(points_en, float)
    lo, hi = pts.min(0) - margin, pts.max(0) + margin
    if square:
        c, half = (lo + hi) / 2, (hi - lo).max() / 2
        lo, hi = c - half, c + half
    return lo[0], hi[0], lo[1], hi[1]


def _attribution(map_name, synthetic):
    if map_name:
        return "Coastline © OpenStreetMap contributors (ODbL)"
    return "AIS: Danish Maritime Authority (open water, no coastline)"


def overview_figure(rec, out_path, title: str | None = None):
    """Write the overview PNG of a recorded episode; returns its path."""
    fig = _figure()
    fig.subplots_adjust(bottom=0.12)
    ax = fig.add_subplot(1, 1, 1)
    meta = rec.meta
    map_name = meta.get("map")
    path_en = rec.path[:, ::-1]
    own_en = rec.own[:, 1::-1]
    pts = [path_en, own_en]
    bounds = _bounds(np.vstack(pts))
    if map_name:
        _draw_land(ax, map_name, bounds)
    ax.plot(path_en[:, 0] / 1000, path_en[:, 1] / 1000, "k--", lw=1.3, label="desired path",
            zorder=3)
    n = rec.ship_pos.shape[1]
    for k in range(n):
        tr = rec.ship_pos[:, k, ::-1] / 1000
        ax.plot(tr[:, 0], tr[:, 1], ":", color="red", lw=1.2, zorder=4,
                label="target ships" if k == 0 else None)
        h = _hull(rec.ship_pos[0, k, 0], rec.ship_pos[0, k, 1], rec.ship_heading[0, k],
                  rec.ship_length[k], rec.ship_beam[k])
        ax.fill(h[:, 0], h[:, 1], color="red", zorder=5)
        ax.plot(tr[0, 0], tr[0, 1], "o", color="red", ms=3.5, zorder=5)
    ax.plot(own_en[:, 0] / 1000, own_en[:, 1] / 1000, "--", color="tab:blue", lw=1.6,
            label="own ship", zorder=5)
    o = rec.outcome
    verdict = ("goal reached" if o.get("reached_goal") else
               "grounding" if meta.get("grounding") else
               "collision" if o.get("collision") else "time limit")
    title = title or (f"{meta.get('scenario')} — {meta.get('policy')} — seed {meta.get('seed')}"
                      f": {verdict}, progress {o.get('progress', 0):.2f}")
    note = meta.get("traffic_note") or ("synthetic traffic (not real AIS)"
                                        if meta.get("synthetic_traffic") else "")
    _finish(ax, fig, title, note, _attribution(map_name, meta.get("synthetic_traffic")), bounds)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path)
    return out_path


def scenario_figure(env_id: str, seed: int, out_path, horizon: float = 1500.0):
    """Write a Fig. 4.1.1-4.1.3 style map of a spawned scenario (TS at start, planned tracks)."""
    import gymnasium as gym

    import colav  # noqa: F401

    env = gym.make(env_id)
    env.reset(seed=seed)
    base = env.unwrapped
    w, sc = base.world, base.scenario
    fig = _figure()
    fig.subplots_adjust(bottom=0.12)
    ax = fig.add_subplot(1, 1, 1)
    s = np.linspace(0, w.path.length, 500)
    path_en = w.path.positions(s)[:, ::-1]
    bounds = _bounds(path_en, margin=2500.0)
    if getattr(sc, "map_name", None):
        _draw_land(ax, sc.map_name, bounds)
    ax.plot(path_en[:, 0] / 1000, path_en[:, 1] / 1000, "k--", lw=1.3, label="desired path",
            zorder=3)
    ships = w.ships
    times = np.linspace(0.0, horizon, 300)
    traj = []
    for t in times:
        ships.set_time(t)
        traj.append(ships.position.copy())
    ships.set_time(0.0)
    traj = np.array(traj)
    for k in range(len(ships)):
        ax.plot(traj[:, k, 1] / 1000, traj[:, k, 0] / 1000, ":", color="red", lw=1.2,
                zorder=4, label="target ships" if k == 0 else None)
        h = _hull(ships.position[k, 0], ships.position[k, 1], ships.heading[k],
                  ships.lengths[k], ships.beams[k])
        ax.fill(h[:, 0], h[:, 1], color="red", zorder=5)
        ax.plot(ships.position[k, 1] / 1000, ships.position[k, 0] / 1000, "o", color="red",
                ms=3.5, zorder=5)
    note = getattr(sc, "traffic_note", "")
    _finish(ax, fig, f"{env_id}, seed {seed}: {len(ships)} target ships, tracks over "
                     f"{horizon / 60:.0f} min", note,
            _attribution(getattr(sc, "map_name", None), getattr(sc, "synthetic_traffic", False)),
            bounds)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path)
    return out_path
