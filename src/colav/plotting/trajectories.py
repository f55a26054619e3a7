r"""Episode figures: the one module that draws own and target tracks, hull outlines, the CPA,
the reference path, land, legend and scale of an episode (thesis Fig. 4.1.1-4.2.7 style).

Every figure is drawn from an :class:`~colav.evaluation.records.EpisodeRecord` (never from env
internals). Kinematic tracks (AIS) and freshly spawned scenarios are first turned into a record
(:func:`track_record`, :func:`scenario_record`), so all figures share one implementation.

Map views (km):

* :func:`plot_overview` -- the whole episode (thesis Fig. 4.2.7): reference path, the own-ship
  trajectory as a **blue dashed** line, target-ship trajectories in **red** (dots at their
  starts), static obstacles, land (when the record names a coast region), start and goal, hulls
  at the last step, and the encounters lettered (a), (b), ... as in the snippets.
  :func:`overview_figure` writes it (``colav evaluate``); :func:`scenario_figure` draws a
  spawned scenario with the traffic's planned tracks and the ships at their starts
  (Fig. 4.1.1-4.1.3).

Local views (m):

* :func:`plot_snippet` / :func:`plot_snippets` -- local "snippets" around each encounter (thesis
  Fig. 4.2.4-4.2.6): own ship blue, target ships red, each at the *present* step and as a
  **dotted outline 100 steps earlier**; trajectories up to the present.
* :func:`draw_encounter` -- one judged encounter over the whole episode (thesis Fig. 4.2.5, the
  ``colav colreg-test`` figures): outlines solid ``after_cpa`` steps after the CPA and dotted
  ``outline_step`` steps earlier, the own-ship outline enlarged (the legend gives the factor),
  the CPA as a grey segment joining the ships, the latch (diamonds), the own ship's manoeuvre
  onset (star) and the verdict as the caption (:func:`verdict_caption`).
  :func:`write_encounter_figures` writes them.
* :func:`draw_track_encounter` -- the same panel for AIS tracks (``colav judge``), with the
  reported positions as dots; :func:`write_track_figure` writes it.

* :func:`plot_episode` -- overview and snippets in one figure (the README example).
* :func:`write_episode_figures` -- overview and snippets as files, PNG and/or PDF
  (``colav replay``).

Display convention: **north up, east right** (plot x = world y east, plot y = world x north),
equal aspect, a scale bar and a north arrow. The own ship (12.55 m) is drawn enlarged so it stays
visible; target ships are enlarged when smaller than 2 % (snippets) or 2.5 % (overview) of the
view, and drawn to scale in the encounter panels.

An encounter is a target ship whose centre comes within ``max_distance`` (default 1000 m) of the
own ship; its step is the closest approach (CPA). Encounters closer in time than ``lag`` steps
share one snippet. A snippet's present step is ``CPA + lag/2`` (clipped to the episode), so it
shows the approach (dotted) and the passing (solid).

Land: a record stores only the region name ``meta["map"]``; :func:`load_land` loads it with
``colav.data.coast.load_region``. Maps with land carry the coast-data attribution, and records
of modelled traffic the "synthetic traffic" caveat (in red).

matplotlib is imported inside the functions (Agg canvas, no pyplot state).
"""

from __future__ import annotations

import math
import textwrap
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from colav.rendering import style
from colav.world.snapshot import hull_vertices

LAG = 100
"""Steps between a snippet's present outline (solid) and its past outline (dotted)."""

STYLE = {
    "font.size": 8.5,
    "axes.titlesize": 9.5,
    "axes.labelsize": 8.5,
    "legend.fontsize": 7.5,
    "xtick.labelsize": 7.5,
    "ytick.labelsize": 7.5,
    "axes.grid": True,
    "grid.color": "#dddddd",
    "grid.linewidth": 0.5,
    "axes.edgecolor": "#444444",
    "axes.linewidth": 0.7,
    "savefig.dpi": 150,
    "figure.dpi": 100,
    "pdf.fonttype": 42,
}
"""matplotlib rc settings used by every figure of this module."""

WATER = "#e6f0f8"
"""Sea colour of maps that show land."""
CAVEAT = "#aa0000"
"""Colour of the traffic caveat ("synthetic traffic ...")."""
CPA_COLOUR = "0.45"


def _mpl():
    try:
        import matplotlib
    except ImportError as exc:
        raise ImportError('figures need matplotlib; install the render extra with: '
                          'pip install "colav-drl[render]"') from exc
    return matplotlib


@contextmanager
def _styled():
    mpl = _mpl()
    with mpl.rc_context(STYLE):
        yield mpl


def _figure(width: float, height: float):
    _mpl()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="compressed")
    FigureCanvasAgg(fig)
    return fig


# -- data ------------------------------------------------------------------------------------------
def load_land(region: str | None):
    """Land polygons (list of shapely Polygons, world frame) of a shipped coast region, or None
    when ``region`` is None (``colav.data.coast.load_region``)."""
    if not region:
        return None
    from colav.data.coast import load_region

    return as_geometries(load_region(region))


def as_geometries(obj) -> list:
    """Shapely polygons from the various shapes a land loader may return (a CoastRegion,
    StaticPolygons, shapely geometries or ``(n, 2)`` vertex arrays)."""
    import shapely

    if obj is None:
        return []
    for attr in ("polygons", "geometries", "land"):
        inner = getattr(obj, attr, None)
        if inner is not None and not callable(inner) and not isinstance(obj, shapely.Geometry):
            return as_geometries(inner)
    if isinstance(obj, shapely.Geometry):
        parts = getattr(obj, "geoms", [obj])
        return [p for p in parts if p.geom_type == "Polygon" and not p.is_empty]
    if isinstance(obj, np.ndarray) and obj.dtype != object and obj.ndim == 2:
        return [shapely.Polygon(obj)]
    out = []
    for item in obj:
        out.extend(as_geometries(item))
    return out


def _attribution(record, land) -> str:
    from colav.world.snapshot import map_attribution

    if not land:
        return ""
    return "Coastline " + (map_attribution(record.meta.get("map"))
                           or "© OpenStreetMap contributors (ODbL)")


def _traffic_note(record) -> str:
    note = record.meta.get("traffic_note")
    if note:
        return str(note)
    if record.meta.get("synthetic_traffic") and record.meta.get("map"):
        return "synthetic traffic (not real AIS)"
    return ""


def credit_line(record, land) -> str:
    """Credit/caveat line of a figure: the coast data attribution when land is drawn, and the
    record's traffic note (``meta["traffic_note"]``, or "synthetic traffic" for a coast region
    with modelled traffic)."""
    return "; ".join(p for p in (_attribution(record, land), _traffic_note(record)) if p)


def _distances(record) -> np.ndarray:
    """Centre distances own ship - target ships ``(T+1, n)`` [m]."""
    pos = np.asarray(record.ship_pos, float)
    own = np.asarray(record.own, float)[:, None, :2]
    return np.hypot(*(pos - own).transpose(2, 0, 1))


def find_encounters(record, max_distance: float = 1000.0, lag: int = LAG) -> list[dict]:
    """Encounters of an episode, in time order.

    A target ship is encountered when its centre comes within ``max_distance`` [m] of the own
    ship's at a closest approach inside the episode (a minimum at the last sample counts only if
    the ships are within a few hull lengths, e.g. at a collision). Returns a list of dicts
    ``{"step": CPA step, "ships": [indices], "distance": CPA [m]}``; encounters whose CPA steps
    lie within ``lag / 2`` steps of a group's first one share it.
    """
    pos = np.asarray(record.ship_pos, float)
    if pos.ndim != 3 or pos.shape[1] == 0:
        return []
    d = _distances(record)
    kc = np.argmin(d, axis=0)
    dmin = d[kc, np.arange(d.shape[1])]
    T = d.shape[0] - 1
    close = np.asarray(record.ship_length, float) + float(record.meta.get("own_length", 12.55))
    ok = (dmin < max_distance) & ((kc < T) | (dmin < close))
    cand = sorted((int(kc[j]), int(j), float(dmin[j])) for j in np.flatnonzero(ok))
    groups: list[dict] = []
    for k, j, dist in cand:
        if groups and k - groups[-1]["first"] <= lag // 2:
            g = groups[-1]
            g["ships"].append(j)
            if dist < g["distance"]:
                g.update(step=k, distance=dist)
        else:
            groups.append({"step": k, "ships": [j], "distance": dist, "first": k})
    for g in groups:
        g.pop("first")
    return groups


def track_record(t, own, target, *, own_length: float | None = None,
                 target_length: float | None = None, meta: dict | None = None):
    """An :class:`~colav.evaluation.records.EpisodeRecord` of two kinematic tracks (e.g. AIS on a
    common time grid), so that they are drawn like a simulated episode.

    ``own``, ``target``: ``(T, >=2)`` rows ``[x north m, y east m, course rad, speed m/s]`` on
    the times ``t`` (course and speed optional: then taken from the track). The hulls get the
    given lengths (default 50 m, marked "not to scale" in the legend) and a beam of a sixth of
    it. The record has no reference path.
    """
    from colav.evaluation.records import EpisodeRecord

    t = np.asarray(t, float)
    own, target = np.asarray(own, float), np.asarray(target, float)

    def kin(xy):
        if xy.shape[1] >= 4:
            return xy[:, 2], xy[:, 3]
        d = np.gradient(xy[:, :2], t, axis=0) if len(t) > 1 else np.zeros((len(t), 2))
        return np.arctan2(d[:, 1], d[:, 0]), np.hypot(d[:, 0], d[:, 1])

    n = len(t)
    psi, u = kin(own)
    course, speed = kin(target)
    L_own, L_tgt = float(own_length or 50.0), float(target_length or 50.0)
    rec_meta = {"own_length": L_own, "own_beam": L_own / 6.0,
                "hull_to_scale": own_length is not None, **(meta or {})}
    zeros = np.zeros(n)
    return EpisodeRecord(
        t=t, own=np.column_stack([own[:, 0], own[:, 1], psi, u, zeros, zeros]),
        actions=np.zeros((max(n - 1, 0), 2)), rewards=np.zeros(max(n - 1, 0)), cte=zeros,
        progress=zeros, ship_pos=target[:, None, :2],
        ship_vel=np.column_stack([speed * np.cos(course), speed * np.sin(course)])[:, None],
        ship_heading=course[:, None], ship_length=np.array([L_tgt]),
        ship_beam=np.array([L_tgt / 6.0]), path=np.zeros((0, 2)), circles=np.zeros((0, 3)),
        meta=rec_meta)


def scenario_record(env_id: str, seed: int, horizon: float = 1500.0, samples: int = 300):
    """A record of a freshly spawned scenario: the own ship at its start (not moving) and the
    traffic's planned tracks over ``horizon`` [s]."""
    import gymnasium as gym

    import colav  # noqa: F401  (registers the envs)
    from colav.evaluation.records import EpisodeRecord

    env = gym.make(env_id)
    try:
        env.reset(seed=seed)
        base = env.unwrapped
        w, sc = base.world, base.scenario
        t0 = float(w.time)
        times = t0 + np.linspace(0.0, horizon, samples)
        pos, head = [], []
        for tk in times:
            w.ships.set_time(float(tk))
            pos.append(w.ships.position.copy())
            head.append(w.ships.heading.copy())
        w.ships.set_time(t0)
        n = len(w.ships)
        s = np.linspace(0.0, w.path.length, max(2, int(w.path.length / 10.0) + 1))
        c = w.circles
        meta = {"env_id": env_id, "seed": int(seed),
                "scenario": getattr(sc, "name", type(sc).__name__),
                "map": getattr(sc, "map_name", None),
                "synthetic_traffic": bool(getattr(sc, "synthetic_traffic", False)),
                "traffic_note": getattr(sc, "traffic_note", ""),
                "own_length": w.hull_length, "own_beam": w.hull_beam}
        return EpisodeRecord(
            t=times, own=np.tile(np.asarray(tuple(w.own)[:6], float), (samples, 1)),
            actions=np.zeros((samples - 1, 2)), rewards=np.zeros(samples - 1),
            cte=np.zeros(samples), progress=np.zeros(samples),
            ship_pos=np.array(pos).reshape(samples, n, 2),
            ship_vel=np.zeros((samples, n, 2)), ship_heading=np.array(head).reshape(samples, n),
            ship_length=w.ships.lengths.copy(), ship_beam=w.ships.beams.copy(),
            path=w.path.positions(s),
            circles=np.column_stack([c.centers, c.radii]) if len(c) else np.zeros((0, 3)),
            meta=meta)
    finally:
        env.close()


def _en(xy):
    """World (north, east) -> plot (east, north)."""
    xy = np.asarray(xy, float)
    return xy[..., 1], xy[..., 0]


def _at(t, xy, tq: float) -> np.ndarray:
    """Position ``(x, y)`` at time ``tq`` by linear interpolation (clamped)."""
    return np.array([np.interp(tq, t, xy[:, 0]), np.interp(tq, t, xy[:, 1])])


def _finite(x) -> bool:
    try:
        return x is not None and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


# -- drawing primitives ----------------------------------------------------------------------------
def _draw_static(ax, record, land, unit: float, view=None) -> None:
    """Static circles, and the land polygons that reach into ``view`` (e0, e1, n0, n1) [m]."""
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Circle

    for x, y, r in np.asarray(record.circles, float).reshape(-1, 3):
        ax.add_patch(Circle((y / unit, x / unit), r / unit, facecolor=style.mpl(style.OBSTACLE),
                            edgecolor=style.mpl(style.OBSTACLE_EDGE), lw=0.6, zorder=1))
    if not land:
        return
    outer, holes = [], []
    for g in land:
        if view is not None:
            n0, e0, n1, e1 = g.bounds
            if e1 < view[0] or e0 > view[1] or n1 < view[2] or n0 > view[3]:
                continue
        outer.append(np.column_stack(_en(np.asarray(g.exterior.coords))) / unit)
        holes.extend(np.column_stack(_en(np.asarray(r.coords))) / unit for r in g.interiors)
    ax.set_facecolor(WATER)
    ax.add_collection(PolyCollection(outer, facecolors=style.mpl(style.LAND), linewidths=0.5,
                                     edgecolors=style.mpl(style.LAND_EDGE), zorder=1, gid="land"))
    if holes:
        ax.add_collection(PolyCollection(holes, facecolors=WATER, linewidths=0.5,
                                         edgecolors=style.mpl(style.LAND_EDGE), zorder=1))


def _draw_tracks(ax, record, unit: float, k_end: int | None = None, *, starts: bool = False,
                 arrows: bool = False, reports=None) -> None:
    """Reference path (if any), target-ship tracks (red) and the own-ship track (blue dashed)
    up to step ``k_end``; optionally start dots, arrows at the ends and reported positions
    ``reports = (own (n, 2), [target (m, 2), ...])``."""
    if len(record.path) >= 2:
        e, n = _en(record.path)
        ax.plot(e / unit, n / unit, color=style.mpl(style.PATH, 0.55), lw=1.0, zorder=2)
    sl = slice(None, None if k_end is None else k_end + 1)
    pos = np.asarray(record.ship_pos, float)[sl]
    own = np.asarray(record.own, float)[sl, :2]
    tracks = [(pos[:, j], style.TARGET_SHIP, "-", 0.9, 3) for j in range(pos.shape[1])]
    tracks.append((own, style.OWN_SHIP, style.FIG_OWN_LINESTYLE, style.FIG_LINEWIDTH, 5))
    if reports is not None:
        own_rep, tgt_rep = reports
        for rep, colour in [(own_rep, style.OWN_SHIP)] + [(r, style.TARGET_SHIP)
                                                           for r in tgt_rep or ()]:
            if rep is not None and len(rep):
                e, n = _en(rep)
                ax.plot(e / unit, n / unit, ".", color=style.mpl(colour), ms=2, alpha=0.35,
                        zorder=2)
    for xy, colour, ls, lw, z in tracks:
        e, n = _en(xy)
        ax.plot(e / unit, n / unit, color=style.mpl(colour), lw=lw, ls=ls, zorder=z)
        if starts and len(e):
            ax.plot(e[0] / unit, n[0] / unit, "o", color=style.mpl(colour), ms=3.5, zorder=z)
        if arrows and len(e) >= 2:
            ax.annotate("", xy=(e[-1] / unit, n[-1] / unit), xytext=(e[-2] / unit, n[-2] / unit),
                        arrowprops={"arrowstyle": "-|>", "color": style.mpl(colour), "lw": 1.2},
                        zorder=z)


def _hull_patch(ax, hull, colour, unit: float, past: bool = False, z: int = 6):
    from matplotlib.patches import Polygon

    e, n = _en(hull)
    xy = np.column_stack([e, n]) / unit
    if past:
        patch = Polygon(xy, closed=True, facecolor=(1, 1, 1, 0.85), edgecolor=style.mpl(colour),
                        lw=1.1, ls=style.FIG_OUTLINE_PAST, zorder=z)
    else:
        edge = tuple(0.55 * v for v in style.mpl(colour))
        patch = Polygon(xy, closed=True, facecolor=style.mpl(colour), edgecolor=edge, lw=0.4,
                        zorder=z)
    ax.add_patch(patch)


def _own_factor(record, span: float, own_scale: float | None, frac: float) -> float:
    """Enlargement of the own-ship outline: ``own_scale``, or to ``frac`` of the view."""
    if own_scale is not None:
        return float(own_scale)
    return max(1.0, frac * span / float(record.meta.get("own_length", 12.55)))


def _factor_text(f: float) -> str:
    return f"{f:.0f}" if f >= 10 else f"{f:.2g}"


def _draw_hulls(ax, record, k: int, unit: float, *, past: bool, own_factor: float,
                ts_min_length: float) -> None:
    """Target-ship hulls (at least ``ts_min_length`` long) and the own-ship hull (scaled by
    ``own_factor``) at step ``k``; dotted outlines when ``past``."""
    if record.ship_pos.shape[1]:
        p, h = record.ship_pos[k], record.ship_heading[k]
        length = np.asarray(record.ship_length, float)
        L = np.maximum(length, ts_min_length)
        B = np.asarray(record.ship_beam, float) * L / np.maximum(length, 1e-9)
        for hull in hull_vertices(p[:, 0], p[:, 1], h, L, B):
            _hull_patch(ax, hull, style.TARGET_SHIP, unit, past=past)
    L0 = float(record.meta.get("own_length", 12.55))
    B0 = float(record.meta.get("own_beam", 2.9))
    x, y, psi = record.own[k, :3]
    hull = hull_vertices(x, y, psi, L0 * own_factor, B0 * own_factor)[0]
    _hull_patch(ax, hull, style.OWN_SHIP, unit, past=past, z=7)


def _nice(target: float) -> float:
    exp = 10 ** math.floor(math.log10(max(target, 1e-9)))
    for m in (5, 2, 1):
        if m * exp <= target:
            return m * exp
    return exp


def _scale_bar(ax, span_m: float, unit: float) -> None:
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    length = _nice(span_m * 0.25)
    label = f"{length / 1000:g} km" if length >= 1000 else f"{length:g} m"
    bar = AnchoredSizeBar(ax.transData, length / unit, label, "lower right", pad=0.4,
                          borderpad=0.5, sep=3, frameon=True, size_vertical=0,
                          fontproperties={"size": 7.5})
    bar.patch.set_alpha(0.8)
    bar.patch.set_edgecolor("none")
    ax.add_artist(bar)


def _north_arrow(ax) -> None:
    ax.annotate("N", xy=(0.045, 0.96), xytext=(0.045, 0.84), xycoords="axes fraction",
                ha="center", va="center", fontsize=8, fontweight="bold",
                arrowprops={"arrowstyle": "-|>", "color": "#222222", "lw": 1.0})


def _view(pts_en: np.ndarray, margin: float, min_span: float) -> tuple:
    """Square view ``(e0, e1, n0, n1)`` [m] around points ``(m, 2)`` (east, north)."""
    lo, hi = pts_en.min(axis=0), pts_en.max(axis=0)
    c = 0.5 * (lo + hi)
    half = max(0.5 * float(np.max(hi - lo)) * (1 + margin), 0.5 * min_span)
    return c[0] - half, c[0] + half, c[1] - half, c[1] + half


def _apply_view(ax, view, unit: float) -> float:
    """Set the limits to ``view``; returns its larger span [m]."""
    ax.set_xlim(view[0] / unit, view[1] / unit)
    ax.set_ylim(view[2] / unit, view[3] / unit)
    ax.set_aspect("equal", adjustable="box")
    return max(view[1] - view[0], view[3] - view[2])


def _handles(*, own_label: str = "own ship", ships: bool = True,
             ship_label: str = "target ships", path: bool = True, past_label: str | None = None,
             overview: bool = False, circles: bool = False, land: bool = False) -> list:
    """Legend handles of the episode figures (one legend vocabulary for all of them)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    h = [Line2D([], [], color=style.mpl(style.OWN_SHIP), lw=style.FIG_LINEWIDTH,
                ls=style.FIG_OWN_LINESTYLE, label=own_label)]
    if ships:
        h.append(Line2D([], [], color=style.mpl(style.TARGET_SHIP), lw=1.0, label=ship_label))
    if path:
        h.append(Line2D([], [], color=style.mpl(style.PATH, 0.55), lw=1.0,
                        label="reference path"))
    if past_label:
        h.append(Patch(facecolor="white", edgecolor="#444444", ls=style.FIG_OUTLINE_PAST,
                       label=past_label))
    if overview:
        h.append(Line2D([], [], marker="o", ls="none", color=style.mpl(style.OWN_SHIP),
                        markersize=5, label="start"))
        h.append(Line2D([], [], marker="*", ls="none", color="black", markersize=8,
                        label="goal"))
    if circles:
        h.append(Patch(facecolor=style.mpl(style.OBSTACLE), label="static obstacle"))
    if land:
        h.append(Patch(facecolor=style.mpl(style.LAND), edgecolor=style.mpl(style.LAND_EDGE),
                       label="land"))
    return h


def _legend(target, snippet: bool, lag: int = LAG, land: bool = False, circles: bool = False,
            ships: bool = True, **kw) -> None:
    """The legend of the overview (right of the map) or of a row of snippets (underneath)."""
    h = _handles(own_label="own ship (not to scale)" if snippet else "own ship", ships=ships,
                 past_label=f"{lag} steps earlier" if snippet else None, overview=not snippet,
                 circles=circles, land=land)
    if snippet:
        ncol = len(h) if kw.get("wide") else (len(h) + 1) // 2
        target.legend(handles=h, loc="outside lower center", ncol=ncol, frameon=False)
    else:
        target.legend(handles=h, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False,
                      borderaxespad=0.0)


def _credits(ax, record, land, width: int = 70) -> None:
    """The coast-data attribution (grey) and the traffic caveat (red), bottom left in ``ax``."""
    box = {"facecolor": "white", "alpha": 0.75, "edgecolor": "none", "pad": 1}
    below = None
    for text, colour in ((_traffic_note(record), CAVEAT), (_attribution(record, land), "#333333")):
        if not text:
            continue
        text = "\n".join(textwrap.wrap(text, width))
        if below is None:
            below = ax.text(0.005, 0.005, text, transform=ax.transAxes, ha="left", va="bottom",
                            fontsize=6.5, color=colour, zorder=9, bbox=box)
        else:
            below = ax.annotate(text, xy=(0.0, 1.0), xycoords=below, xytext=(0, 2),
                                textcoords="offset points", ha="left", va="bottom",
                                fontsize=6.5, color=colour, zorder=9, bbox=box)


def _suptitle(fig, record, land) -> None:
    """Title and credit line (wrapped to the figure's width) over a multi-panel figure."""
    width = max(40, int(14 * fig.get_figwidth()))
    lines = [_title(record)] + textwrap.wrap(credit_line(record, land), width)
    fig.suptitle("\n".join(lines), fontsize=9)


def _title(record) -> str:
    m = record.meta
    o = m.get("outcome", {})
    end = ("grounding" if o.get("collision") and m.get("grounding")
           else "collision" if o.get("collision") else "goal reached" if o.get("reached_goal")
           else "time limit" if o.get("truncated") else "ended")
    parts = [str(m.get("scenario") or m.get("map") or m.get("env_id") or "episode")]
    if m.get("policy"):
        parts.append(str(m["policy"]))
    if m.get("seed") is not None:
        parts.append(f"seed {m['seed']}")
    progress = f", progress {o['progress']:.2f}" if _finite(o.get("progress")) else ""
    return f"{' — '.join(parts)}: {end} after {record.n_steps} steps{progress}"


def verdict_caption(verdict, time_fmt=None, width: int = 80) -> str:
    """The verdict as a few wrapped lines: situation, COLREG and thesis reading, score,
    violations, CPA and clearance, passing side, crossing (works with older verdict objects)."""
    if verdict is None:
        return "not judged"
    tf = time_fmt or (lambda s: f"t = {s:.0f} s")
    if not getattr(verdict, "applicable", True):
        return "not applicable: the ships never came within the latch range"
    viol = [k for k, v in (getattr(verdict, "violations", None) or {}).items() if v]
    compliant = "pass" if getattr(verdict, "compliant", False) else "fail"
    situation = str(verdict.situation)
    reason = getattr(verdict, "situation_reason", None)
    if reason:
        situation += f" ({reason})"
    first = f"{situation}; COLREG {compliant} (score {verdict.colreg_score:.2f})"
    thesis = getattr(verdict, "thesis_pass", None)
    if thesis is not None:
        first += f"; thesis {'pass' if thesis else 'fail'}"
    first += f"; violations: {', '.join(viol) if viol else 'none'}"
    clear = getattr(verdict, "clearance", None)
    second = (f"CPA {verdict.cpa_distance:.0f} m"
              + (f" (clearance {clear:.0f} m)" if _finite(clear) else "")
              + f" at {tf(verdict.cpa_time)}, TS on the "
              f"{getattr(verdict, 'passing_side', '?')} side; OS crossed "
              f"{getattr(verdict, 'crossed', None) or 'none'}")
    mbl = getattr(verdict, "manoeuvre_before_latch", None)
    if mbl is not None:
        second += f"; manoeuvre before latch: {'yes' if mbl else 'no'}"
    return "\n".join(textwrap.fill(p, width) for p in (first, second))


def _verdict_ship(record, verdict) -> int:
    j = getattr(verdict, "ship", 0) if verdict is not None else 0
    try:
        j = int(j)
    except (TypeError, ValueError):
        j = 0
    return j if 0 <= j < record.ship_pos.shape[1] else 0


def _cpa_step(record, verdict) -> int:
    """The sample of the CPA: the verdict's CPA time, else the closest approach of any ship."""
    t = np.asarray(record.t, float)
    if verdict is not None and getattr(verdict, "applicable", False) \
            and _finite(getattr(verdict, "cpa_time", None)):
        return int(np.argmin(np.abs(t - float(verdict.cpa_time))))
    if record.ship_pos.shape[1] == 0:
        return len(t) - 1
    return int(np.argmin(_distances(record).min(axis=1)))


def _verdict_marks(ax, record, verdict, k_cpa: int, unit: float = 1.0) -> list:
    """CPA segment, latch and manoeuvre onset on ``ax``; returns their labelled artists."""
    if record.ship_pos.shape[1] == 0:
        return []
    t = np.asarray(record.t, float)
    own = np.asarray(record.own, float)[:, :2]
    j = _verdict_ship(record, verdict)
    tgt = np.asarray(record.ship_pos, float)[:, j]
    applicable = verdict is not None and getattr(verdict, "applicable", False)
    out = []

    def seg(a, b, **kw):
        (ln,) = ax.plot([a[1] / unit, b[1] / unit], [a[0] / unit, b[0] / unit], **kw)
        return ln

    if applicable and _finite(getattr(verdict, "latch_time", None)):
        a, b = _at(t, own, verdict.latch_time), _at(t, tgt, verdict.latch_time)
        seg(a, b, color="0.35", ls=":", lw=0.9, zorder=8)
        out.append(seg(a, b, ls="none", marker="D", color="0.2", ms=4, zorder=8,
                       label=f"latch ({verdict.latch_range:.0f} m)"))
    if applicable and _finite(verdict.cpa_time):
        a, b = _at(t, own, verdict.cpa_time), _at(t, tgt, verdict.cpa_time)
        d = verdict.cpa_distance
    else:
        a, b = own[k_cpa], tgt[k_cpa]
        d = float(np.hypot(*(a - b)))
    out.append(seg(a, b, color=CPA_COLOUR, lw=1.6, zorder=8, label=f"CPA ({d:.0f} m)"))
    if applicable and getattr(verdict, "manoeuvred", False) \
            and _finite(getattr(verdict, "action_time", None)):
        a = _at(t, own, verdict.action_time)
        (ln,) = ax.plot(a[1] / unit, a[0] / unit, "*", color="tab:orange", ms=11, mec="k",
                        mew=0.5, zorder=9, label="OS manoeuvre onset")
        out.append(ln)
    return out


# -- panels ----------------------------------------------------------------------------------------
def plot_overview(record, ax=None, land=None, encounters=None, title: str | None = None,
                  legend: bool = True, *, hull_step: int | None = None, view=None,
                  credits: bool = True, frame_distance: float = 1500.0):
    """Full-trajectory map of ``record`` (thesis Fig. 4.2.7), axes in km. Returns the figure.

    ``land``: shapely polygons; by default from :func:`load_land` (``meta["map"]``).
    ``encounters``: from :func:`find_encounters` (default); they are lettered on the map.
    ``hull_step``: the step of the hulls (default the last). ``view``: ``(east_min, east_max,
    north_min, north_max)`` [m]; by default the path, the own track and the target ships while
    within ``frame_distance`` of the own ship. ``credits``: attribution and caveat in the map.
    """
    with _styled():
        fig = None
        if ax is None:
            fig = _figure(7.2, 5.6)
            ax = fig.add_subplot()
        fig = fig or ax.figure
        land = load_land(record.meta.get("map")) if land is None else land
        enc = find_encounters(record) if encounters is None else encounters
        unit = 1000.0
        if view is None:
            pts = [np.column_stack(_en(record.own[:, :2]))]
            if len(record.path):
                pts.append(np.column_stack(_en(record.path)))
            if record.ship_pos.shape[1]:
                near = _distances(record) < frame_distance
                pts.append(np.column_stack(_en(np.asarray(record.ship_pos)[near])))
            view = _view(np.concatenate(pts), 0.12, 1000.0)
        span = _apply_view(ax, view, unit)
        _draw_static(ax, record, land, unit, view)
        _draw_tracks(ax, record, unit)
        if record.ship_pos.shape[1]:
            e, n = _en(record.ship_pos[0])
            ax.plot(e / unit, n / unit, "o", ls="none", color=style.mpl(style.TARGET_SHIP),
                    ms=3, zorder=4)
        e, n = _en(record.own[0, :2])
        ax.plot(e / unit, n / unit, "o", color=style.mpl(style.OWN_SHIP), ms=5, zorder=7)
        if len(record.path):
            e, n = _en(record.path[-1])
            ax.plot(e / unit, n / unit, "*", color="black", ms=9, zorder=7)
        k = record.n_steps if hull_step is None else int(hull_step)
        _draw_hulls(ax, record, k, unit, past=False, ts_min_length=0.025 * span,
                    own_factor=_own_factor(record, span, None, 0.03))
        for i, g in enumerate(enc):
            e, n = _en(record.own[g["step"], :2])
            ax.annotate(f"({chr(97 + i)})", (e / unit, n / unit), xytext=(6, 6),
                        textcoords="offset points", fontsize=8, fontweight="bold", zorder=8,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                              "alpha": 0.8})
        ax.set_xlabel("east [km]")
        ax.set_ylabel("north [km]")
        ax.set_title(title if title is not None else _title(record))
        if credits:
            _credits(ax, record, land)
        _scale_bar(ax, span, unit)
        _north_arrow(ax)
        if legend:
            _legend(ax, snippet=False, land=bool(land), circles=len(record.circles) > 0,
                    ships=record.ship_pos.shape[1] > 0)
    return fig


def _local_panel(ax, record, k: int, lag: int, land, *, ships=None, whole: bool = False,
                 frame_distance: float = 1000.0, min_span: float = 1200.0, margin: float = 0.3,
                 own_scale: float | None = None, ts_frac: float = 0.02, starts: bool = False,
                 arrows: bool = False, reports=None) -> tuple[float, float]:
    """A local view in metres: tracks, hulls at step ``k`` (solid) and ``k - lag`` (dotted).

    The view frames the own ship and the target ships ``ships`` (default: those within
    ``frame_distance`` [m] of the own ship) over ``[k - lag, k]``, or over the whole episode
    when ``whole`` (then the tracks are drawn to the end, else up to ``k``). Returns the view's
    span [m] and the own-ship outline's enlargement.
    """
    T = len(record.t) - 1
    k = int(min(max(k, 0), T))
    k0 = max(0, k - lag)
    a, b = (0, T) if whole else (k0, k)
    own = np.asarray(record.own, float)[a:b + 1, :2]
    pos = np.asarray(record.ship_pos, float)
    if ships is None:
        ships = [j for j in range(pos.shape[1])
                 if np.min(np.hypot(*(pos[a:b + 1, j] - own).T)) < frame_distance]
    pts = [np.column_stack(_en(own))]
    for j in ships:
        pts.append(np.column_stack(_en(pos[a:b + 1, j] if whole else pos[[k0, k], j])))
    view = _view(np.concatenate(pts), margin, min_span)
    span = _apply_view(ax, view, 1.0)
    _draw_static(ax, record, land, 1.0, view)
    _draw_tracks(ax, record, 1.0, k_end=None if whole else k, starts=starts, arrows=arrows,
                 reports=reports)
    factor = _own_factor(record, span, own_scale, 0.05)
    for kk, past in ((k0, True), (k, False)):
        if past and kk == k:
            continue
        _draw_hulls(ax, record, kk, 1.0, past=past, own_factor=factor,
                    ts_min_length=ts_frac * span)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.ticklabel_format(useOffset=False, style="plain")
    _scale_bar(ax, span, 1.0)
    _north_arrow(ax)
    return span, factor


def plot_snippet(record, step: int, ax=None, lag: int = LAG, land=None, label: str = "",
                 min_span: float = 1200.0, ships=None, frame_distance: float = 1000.0):
    """One snippet: ships at ``step`` (solid) and ``step - lag`` (dotted outline).

    The view frames the own ship over ``[step - lag, step]`` and the target ships ``ships``
    (default: those within ``frame_distance`` [m] of the own ship during that interval); other
    ships in view are drawn too. Returns the axes.
    """
    with _styled():
        if ax is None:
            fig = _figure(4.2, 4.2)
            ax = fig.add_subplot()
        land = load_land(record.meta.get("map")) if land is None else land
        k = int(min(max(step, 0), len(record.t) - 1))
        _local_panel(ax, record, k, lag, land, ships=ships, frame_distance=frame_distance,
                     min_span=min_span)
        ax.set_title(f"{label} t = {record.t[k]:.0f} s".strip())
    return ax


def draw_encounter(ax, record, verdict=None, title: str | None = None, outline_step: int = 100,
                   after_cpa: int = 60, own_scale: float | None = 8.0, legend: bool = True, *,
                   land=None, own_label: str = "own ship", target_label: str = "target ship",
                   past_label: str | None = None, reports=None, time_fmt=None,
                   caption_width: int = 88, ts_frac: float = 0.0) -> None:
    """One judged encounter over the whole episode on ``ax`` (thesis Fig. 4.2.5; axes in m).

    Outlines solid ``after_cpa`` steps after the CPA (the verdict's, else the closest approach)
    and dotted ``outline_step`` steps earlier; the own-ship outline enlarged by ``own_scale``
    (None: to 5 % of the view, "not to scale"), as the legend says. The CPA is a grey segment
    joining the ships, the latch two diamonds joined by a dotted line, the own ship's
    manoeuvre onset a star; the title is ``title`` over :func:`verdict_caption`. Target ships
    are drawn to scale, or at least ``ts_frac`` of the view long.
    ``reports``: reported positions ``(own (n, 2), [target (m, 2)])``, drawn as dots.
    """
    with _styled():
        land = load_land(record.meta.get("map")) if land is None else land
        k_cpa = _cpa_step(record, verdict)
        k_now = min(len(record.t) - 1, k_cpa + after_cpa)
        _, factor = _local_panel(ax, record, k_now, outline_step, land, whole=True,
                                 frame_distance=1500.0, min_span=500.0, margin=0.08,
                                 own_scale=own_scale, ts_frac=ts_frac, starts=True, arrows=True,
                                 reports=reports)
        marks = _verdict_marks(ax, record, verdict, k_cpa)
        cap = verdict_caption(verdict, time_fmt, caption_width)
        ax.set_title(f"{title}\n{cap}" if title else cap, fontsize=7.5)
        if own_scale is not None or record.meta.get("hull_to_scale", True):
            own_label += f" (outline x{_factor_text(factor)})" if factor > 1 else ""
        else:
            own_label += " (not to scale)"
        if credit_line(record, land):
            _credits(ax, record, land)
        if legend:
            h = _handles(own_label=own_label, ships=record.ship_pos.shape[1] > 0,
                         ship_label=target_label, path=len(record.path) >= 2,
                         past_label=past_label or f"{outline_step} steps earlier",
                         circles=len(record.circles) > 0, land=bool(land))
            ax.legend(handles=h + marks, fontsize=6.5, loc="best", framealpha=0.85)


def draw_track_encounter(ax, t, own, target, verdict=None, *, own_reports=None,
                         target_reports=None, own_label: str = "own ship",
                         target_label: str = "target ship", title: str | None = None,
                         time_fmt=None, legend: bool = True, own_length: float | None = None,
                         target_length: float | None = None) -> None:
    """:func:`draw_encounter` for a judged track encounter (AIS, ``colav judge``).

    Args:
        t: ``(T,)`` sample times, in the time base of the verdict's times [s].
        own, target: ``(T, >=2)`` rows ``[x north m, y east m, course, speed]`` on those times.
        verdict: the :class:`~colav.colregs.judge.EncounterVerdict` (or ``None``).
        own_reports, target_reports: optional ``(n, 2)`` reported positions (drawn as dots).
        time_fmt: ``seconds -> str`` for the caption's times.
        own_length, target_length: hull lengths [m] (default: 50 m, and the hulls are drawn
            not to scale).

    Outlines are drawn 60 s after the CPA (solid) and 100 s before that (dotted).
    """
    rec = track_record(t, own, target, own_length=own_length, target_length=target_length)
    tt = np.asarray(t, float)
    dt = float(np.median(np.diff(tt))) if len(tt) > 1 else 1.0
    step = max(1, round(100.0 / dt))
    to_scale = target_length is not None
    draw_encounter(ax, rec, verdict, title, outline_step=step,
                   after_cpa=max(0, round(60.0 / dt)), own_scale=None, legend=legend, land=[],
                   own_label=own_label,
                   target_label=target_label + ("" if to_scale else " (not to scale)"),
                   past_label=f"{step * dt:g} s earlier", reports=(own_reports, [target_reports]),
                   time_fmt=time_fmt, ts_frac=0.0 if to_scale else 0.04)


# -- figures ---------------------------------------------------------------------------------------
def plot_snippets(record, encounters=None, lag: int = LAG, max_panels: int = 4, land=None,
                  steps=None):
    """A row of snippets, one per encounter (thesis Fig. 4.2.4/4.2.6). Returns the figure,
    or None if the episode has no encounter. ``steps`` overrides the present steps."""
    steps_given = steps
    if steps is None:
        enc = find_encounters(record, lag=lag) if encounters is None else encounters
        steps = [min(record.n_steps, g["step"] + lag // 2) for g in enc]
    steps = list(steps)[:max_panels]
    if not steps:
        return None
    land = load_land(record.meta.get("map")) if land is None else land
    with _styled():
        n = len(steps)
        fig = _figure(max(3.4 * n, 5.6) + 0.2, 4.3)
        axes = fig.subplots(1, n, squeeze=False)[0]
        groups = [g["ships"] for g in enc] if steps_given is None else [None] * n
        for i, (ax, k) in enumerate(zip(axes, steps)):
            plot_snippet(record, k, ax=ax, lag=lag, land=land, label=f"({chr(97 + i)})",
                         ships=groups[i])
        _legend(fig, snippet=True, lag=lag, land=bool(land), circles=len(record.circles) > 0,
                ships=record.ship_pos.shape[1] > 0, wide=n > 1)
        _suptitle(fig, record, land)
    return fig


def plot_episode(record, lag: int = LAG, max_snippets: int = 2, land=None):
    """One figure: the overview and up to ``max_snippets`` encounter snippets side by side,
    with one legend underneath (used for the README example)."""
    land = load_land(record.meta.get("map")) if land is None else land
    enc = find_encounters(record, lag=lag)[:max_snippets]
    with _styled():
        n = 1 + len(enc)
        fig = _figure(3.6 * n + 0.3, 4.3)
        axes = fig.subplots(1, n, squeeze=False)[0]
        plot_overview(record, ax=axes[0], land=land, encounters=enc, title="overview",
                      legend=False, credits=False)
        for i, (ax, g) in enumerate(zip(axes[1:], enc)):
            plot_snippet(record, min(record.n_steps, g["step"] + lag // 2), ax=ax, lag=lag,
                         land=land, label=f"({chr(97 + i)})", ships=g["ships"])
        _legend(fig, snippet=True, lag=lag, land=bool(land), circles=len(record.circles) > 0,
                ships=record.ship_pos.shape[1] > 0, wide=True)
        _suptitle(fig, record, land)
    return fig


def encounter_figure(record, verdict=None, title: str | None = None, **kw):
    """A figure with :func:`draw_encounter` (keywords passed on)."""
    with _styled():
        fig = _figure(5.4, 5.8)
        draw_encounter(fig.add_subplot(), record, verdict, title, **kw)
    return fig


def track_encounter_figure(t, own, target, verdict=None, **kw):
    """A figure with :func:`draw_track_encounter` (keywords passed on)."""
    with _styled():
        fig = _figure(5.6, 6.0)
        draw_track_encounter(fig.add_subplot(), t, own, target, verdict, **kw)
    return fig


# -- files -----------------------------------------------------------------------------------------
def save_figure(fig, path, formats=None) -> list[Path]:
    """Save ``fig`` to ``path``; with ``formats`` (e.g. ``("png", "pdf")``) one file per format."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    outs = [path] if not formats else [path.with_suffix("." + f.lstrip(".")) for f in formats]
    with _styled():
        for p in outs:
            if p.suffix.lower() not in (".png", ".pdf", ".svg"):
                raise ValueError(f"figure format must be .png, .pdf or .svg, got {p.name!r}")
            fig.savefig(p)
    return outs


def write_episode_figures(record, out, formats=None, lag: int = LAG) -> list[Path]:
    """Overview to ``out`` and, if the episode has encounters, snippets to ``<out>_snippets``.

    The suffix of ``out`` picks the format (.png/.pdf/.svg) unless ``formats`` is given.
    Returns the files written (``colav replay --figure``).
    """
    out = Path(out)
    if not out.suffix:
        out = out.with_suffix(".png")
    land = load_land(record.meta.get("map"))
    enc = find_encounters(record, lag=lag)
    files = save_figure(plot_overview(record, land=land, encounters=enc), out, formats)
    snip = plot_snippets(record, encounters=enc, lag=lag, land=land)
    if snip is not None:
        files += save_figure(snip, out.with_name(out.stem + "_snippets" + out.suffix), formats)
    return files


def overview_figure(rec, out_path, title: str | None = None) -> Path:
    """Write the overview map of a recorded episode (``colav evaluate``); returns its path."""
    (path,) = save_figure(plot_overview(rec, title=title), Path(out_path))
    return path


def scenario_figure(env_id: str, seed: int, out_path, horizon: float = 1500.0) -> Path:
    """Write a Fig. 4.1.1-4.1.3 style map of a spawned scenario: path, land, the target ships at
    their starts and their planned tracks over ``horizon`` [s]; returns its path."""
    rec = scenario_record(env_id, seed, horizon)
    e, n = _en(rec.path)
    lo = np.array([e.min(), n.min()]) - 2500.0
    hi = np.array([e.max(), n.max()]) + 2500.0
    c, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    n_ships = rec.ship_pos.shape[1]
    fig = plot_overview(rec, encounters=[], hull_step=0,
                        view=(c[0] - half, c[0] + half, c[1] - half, c[1] + half),
                        title=f"{env_id}, seed {seed}: {n_ships} target ships, tracks over "
                              f"{horizon / 60:.0f} min")
    (path,) = save_figure(fig, Path(out_path))
    return path


def write_encounter_figures(records: dict, verdicts: dict, out_dir, policy: str = "") -> dict:
    """One PNG per recorded episode ``{(scenario, ep): record}`` (``fig_<scenario>_ep<ep>``),
    plus ``fig_encounters.png`` with the first episode of each scenario (``colav colreg-test``).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = {}
    for (name, ep), rec in records.items():
        fig = encounter_figure(rec, verdicts.get((name, ep)), f"{name} ({policy}, ep {ep})")
        (files[f"fig_{name}_ep{ep}"],) = save_figure(fig, out / f"fig_{name}_ep{ep}.png")
    first_ep = {}
    for name, ep in records:
        first_ep[name] = min(ep, first_ep.get(name, ep))
    firsts = [(k, r) for k, r in records.items() if k[1] == first_ep[k[0]]]
    if firsts:
        n = len(firsts)
        cols = min(3, n)
        rows = math.ceil(n / cols)
        with _styled():
            fig = _figure(4.8 * cols, 5.2 * rows)
            for i, ((name, ep), rec) in enumerate(firsts):
                ax = fig.add_subplot(rows, cols, i + 1)
                draw_encounter(ax, rec, verdicts.get((name, ep)), f"{name} ({policy})",
                               legend=i == 0, caption_width=70)
        (files["fig_encounters"],) = save_figure(fig, out / "fig_encounters.png")
    return files


def write_track_figure(path, t, own, target, verdict=None, **kw) -> Path:
    """Write :func:`track_encounter_figure` to ``path`` (format from the suffix)."""
    (path,) = save_figure(track_encounter_figure(t, own, target, verdict, **kw), Path(path))
    return path
