r"""Thesis-style episode figures, drawn from recorded episodes only.

The input is always a :class:`~colav.evaluation.records.EpisodeRecord` (never env internals).

* :func:`plot_overview` -- the whole episode (thesis Fig. 4.2.7): reference path, the own-ship
  trajectory as a **blue dashed** line, target-ship trajectories in **red**, static obstacles,
  land (when the record names a coast region that can be loaded), start and goal, and the
  encounters lettered (a), (b), ... as in the snippets.
* :func:`plot_snippets` -- local "snippets" around each encounter (thesis Fig. 4.2.4-4.2.6):
  own ship blue, target ships red, each at the *present* step and as a **dotted outline 100
  steps earlier**; trajectories as in the overview.
* :func:`plot_episode` -- overview and snippets in one figure (the README example).
* :func:`write_episode_figures` -- overview and snippets as files, PNG and/or PDF.

Display convention: **north up, east right** (plot x = world y east, plot y = world x north),
equal aspect, axes in km (overview) or m (snippets), and a scale bar. Hulls are drawn at their
last (overview) or present and past (snippets) positions; the own ship (12.55 m) is drawn
enlarged so it stays visible (snippet legend: "not to scale"), and target ships are enlarged
when smaller than 2 % (snippets) or 2.5 % (overview) of the view.

An encounter is a target ship whose centre comes within ``max_distance`` (default 1500 m, the
sensor range) of the own ship; its step is the closest approach (CPA). Encounters closer in time
than ``lag`` steps share one snippet. A snippet's present step is ``CPA + lag/2`` (clipped to the
episode), so it shows the approach (dotted) and the passing (solid).

Land: a record stores only the region name ``meta["map"]``; :func:`load_land` looks the region
up with ``colav.data.coast.load_region(name)`` when that function exists, else no land is
drawn.

matplotlib is imported inside the functions (Agg canvas, no pyplot state).
"""

from __future__ import annotations

import importlib
import math
import warnings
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
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


# -- data helpers --------------------------------------------------------------------------------
def load_land(region: str | None):
    """Land polygons (list of shapely Polygons, world frame) of a shipped coast region, or None.

    Uses ``colav.data.coast.load_region(name)`` if that module and function exist at run time
    (the result may be shapely geometries, a :class:`~colav.world.obstacles.StaticPolygons`, an
    object with ``polygons``/``land``/``geometries``, or ``(n, 2)`` vertex arrays). Returns None
    when ``region`` is None or no loader is available (a warning says so for a named region).
    """
    if not region:
        return None
    fn = None
    for modname in ("colav.data.coast", "colav.data.charts", "colav.data"):
        try:
            mod = importlib.import_module(modname)
        except ImportError:
            continue
        fn = getattr(mod, "load_region", None)
        if fn is not None:
            break
    if fn is None:
        warnings.warn(f"record names coast region {region!r} but no region loader "
                      "(colav.data.coast.load_region) is available; drawing no land",
                      stacklevel=2)
        return None
    return as_geometries(fn(region))


def as_geometries(obj) -> list:
    """Shapely polygons from the various shapes a land loader may return."""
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


def credit_line(record, land) -> str:
    """Credit/caveat line of a figure: the coast data attribution when land is drawn, and the
    record's traffic note (``meta["traffic_note"]``, or "synthetic traffic" for a coast region
    with modelled traffic)."""
    from colav.world.snapshot import map_attribution

    parts = []
    if land:
        parts.append("Coastline " + (map_attribution(record.meta.get("map"))
                                     or "© OpenStreetMap contributors (ODbL)"))
    note = record.meta.get("traffic_note")
    if note:
        parts.append(str(note))
    elif record.meta.get("synthetic_traffic") and record.meta.get("map"):
        parts.append("synthetic traffic (not real AIS)")
    return "; ".join(parts)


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
    own = np.asarray(record.own, float)[:, None, :2]
    d = np.hypot(*(pos - own).transpose(2, 0, 1))      # (T+1, n)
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


def _ship_hulls(record, k: int, enlarge_to: float = 0.0) -> np.ndarray:
    p, h = record.ship_pos[k], record.ship_heading[k]
    L = np.maximum(np.asarray(record.ship_length, float), enlarge_to)
    B = np.asarray(record.ship_beam, float) * L / np.maximum(record.ship_length, 1e-9)
    return hull_vertices(p[:, 0], p[:, 1], h, L, B)


def _own_hull(record, k: int, enlarge_to: float = 0.0) -> np.ndarray:
    L0 = float(record.meta.get("own_length", 12.55))
    B0 = float(record.meta.get("own_beam", 2.9))
    f = max(1.0, enlarge_to / L0)
    x, y, psi = record.own[k, :3]
    return hull_vertices(x, y, psi, L0 * f, B0 * f)[0]


def _en(xy):
    """World (north, east) -> plot (east, north)."""
    xy = np.asarray(xy, float)
    return xy[..., 1], xy[..., 0]


# -- drawing -------------------------------------------------------------------------------------
def _draw_static(ax, record, land, unit: float) -> None:
    from matplotlib.patches import Circle, Polygon

    for x, y, r in np.asarray(record.circles, float).reshape(-1, 3):
        ax.add_patch(Circle((y / unit, x / unit), r / unit, facecolor=style.mpl(style.OBSTACLE),
                            edgecolor=style.mpl(style.OBSTACLE_EDGE), lw=0.6, zorder=1))
    for g in land or []:
        e, n = _en(np.asarray(g.exterior.coords))
        ax.add_patch(Polygon(np.column_stack([e, n]) / unit, closed=True,
                             facecolor=style.mpl(style.LAND), edgecolor=style.mpl(style.LAND_EDGE),
                             lw=0.5, zorder=1))
        for ring in g.interiors:
            e, n = _en(np.asarray(ring.coords))
            ax.add_patch(Polygon(np.column_stack([e, n]) / unit, closed=True, facecolor="white",
                                 edgecolor=style.mpl(style.LAND_EDGE), lw=0.5, zorder=1))


def _draw_tracks(ax, record, unit: float, k_end: int | None = None) -> None:
    e, n = _en(record.path)
    ax.plot(e / unit, n / unit, color=style.mpl(style.PATH, 0.55), lw=1.0, zorder=2)
    sl = slice(None, None if k_end is None else k_end + 1)
    pos = np.asarray(record.ship_pos, float)[sl]
    for j in range(pos.shape[1]):
        e, n = _en(pos[:, j])
        ax.plot(e / unit, n / unit, color=style.mpl(style.TARGET_SHIP), lw=0.9, zorder=3)
    e, n = _en(record.own[sl, :2])
    ax.plot(e / unit, n / unit, color=style.mpl(style.OWN_SHIP), lw=style.FIG_LINEWIDTH,
            ls=style.FIG_OWN_LINESTYLE, zorder=5)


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


def _nice(target: float) -> float:
    exp = 10 ** math.floor(math.log10(max(target, 1e-9)))
    for m in (5, 2, 1):
        if m * exp <= target:
            return m * exp
    return exp


def _north_arrow(ax) -> None:
    ax.annotate("N", xy=(0.045, 0.96), xytext=(0.045, 0.84), xycoords="axes fraction",
                ha="center", va="center", fontsize=8, fontweight="bold",
                arrowprops={"arrowstyle": "-|>", "color": "#222222", "lw": 1.0})


def _legend(target, snippet: bool, lag: int = LAG, land: bool = False, circles: bool = False,
            ships: bool = True, **kw) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    h = [Line2D([], [], color=style.mpl(style.OWN_SHIP), lw=style.FIG_LINEWIDTH,
                ls=style.FIG_OWN_LINESTYLE,
                label="own ship (not to scale)" if snippet else "own ship"),
         Line2D([], [], color=style.mpl(style.PATH, 0.55), lw=1.0, label="reference path")]
    if ships:
        h.insert(1, Line2D([], [], color=style.mpl(style.TARGET_SHIP), lw=1.0,
                           label="target ships"))
    if snippet:
        h.append(Patch(facecolor="white", edgecolor="#444444", ls=style.FIG_OUTLINE_PAST,
                       label=f"{lag} steps earlier"))
    else:
        h.append(Line2D([], [], marker="o", ls="none", color=style.mpl(style.OWN_SHIP),
                        markersize=5, label="start"))
        h.append(Line2D([], [], marker="*", ls="none", color="black", markersize=8,
                        label="goal"))
    if circles:
        h.append(Patch(facecolor=style.mpl(style.OBSTACLE), label="static obstacle"))
    if land:
        h.append(Patch(facecolor=style.mpl(style.LAND), edgecolor=style.mpl(style.LAND_EDGE),
                       label="land"))
    if snippet:
        ncol = len(h) if kw.get("wide") else (len(h) + 1) // 2
        target.legend(handles=h, loc="outside lower center", ncol=ncol, frameon=False)
    else:
        target.legend(handles=h, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False,
                      borderaxespad=0.0)


def _limits(ax, pts_en: np.ndarray, margin: float, min_span: float, unit: float):
    lo, hi = pts_en.min(axis=0), pts_en.max(axis=0)
    c = 0.5 * (lo + hi)
    half = max(0.5 * float(np.max(hi - lo)) * (1 + margin), 0.5 * min_span)
    ax.set_xlim((c[0] - half) / unit, (c[0] + half) / unit)
    ax.set_ylim((c[1] - half) / unit, (c[1] + half) / unit)
    ax.set_aspect("equal", adjustable="box")
    return 2 * half


def _title(record) -> str:
    m = record.meta
    o = m.get("outcome", {})
    end = ("collision" if o.get("collision") else "goal reached" if o.get("reached_goal")
           else "time limit" if o.get("truncated") else "ended")
    what = m.get("map") or m.get("scenario") or m.get("env_id") or "episode"
    seed = m.get("seed")
    return (f"{what}" + (f", seed {seed}" if seed is not None else "")
            + f": {record.n_steps} steps, {end}")


def plot_overview(record, ax=None, land=None, encounters=None, title: str | None = None,
                  legend: bool = True):
    """Full-trajectory overview of ``record`` (thesis Fig. 4.2.7). Returns the figure.

    ``land``: shapely polygons; by default from :func:`load_land` (``meta["map"]``).
    ``encounters``: from :func:`find_encounters` (default); they are lettered on the map.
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
        _draw_static(ax, record, land, unit)
        _draw_tracks(ax, record, unit)
        e, n = _en(record.own[0, :2])
        ax.plot(e / unit, n / unit, "o", color=style.mpl(style.OWN_SHIP), ms=5, zorder=7)
        e, n = _en(record.path[-1])
        ax.plot(e / unit, n / unit, "*", color="black", ms=9, zorder=7)
        pts = np.concatenate([np.column_stack(_en(record.path)),
                              np.column_stack(_en(record.own[:, :2]))])
        span = _limits(ax, pts, 0.12, 1000.0, unit)
        T = record.n_steps
        for hull in _ship_hulls(record, T, enlarge_to=0.025 * span):
            _hull_patch(ax, hull, style.TARGET_SHIP, unit)
        _hull_patch(ax, _own_hull(record, T, enlarge_to=0.03 * span), style.OWN_SHIP, unit, z=7)
        for i, g in enumerate(enc):
            e, n = _en(record.own[g["step"], :2])
            ax.annotate(f"({chr(97 + i)})", (e / unit, n / unit), xytext=(6, 6),
                        textcoords="offset points", fontsize=8, fontweight="bold", zorder=8,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                              "alpha": 0.8})
        ax.set_xlabel("east [km]")
        ax.set_ylabel("north [km]")
        ax.set_title(title if title is not None else _title(record))
        credit = credit_line(record, land)
        if credit:
            import textwrap

            credit = "\n".join(textwrap.wrap(credit, 70))  # stays inside the axes
            ax.text(0.005, 0.005, credit, transform=ax.transAxes, ha="left", va="bottom",
                    fontsize=6.5, color="#333333", zorder=9,
                    bbox={"facecolor": "white", "alpha": 0.75, "edgecolor": "none", "pad": 1})
        _scale_bar(ax, span, unit)
        _north_arrow(ax)
        if legend:
            _legend(ax, snippet=False, land=bool(land), circles=len(record.circles) > 0,
                    ships=record.ship_pos.shape[1] > 0)
    return fig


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
        T = record.n_steps
        k = int(min(max(step, 0), T))
        k0 = max(0, k - lag)
        unit = 1.0
        land = load_land(record.meta.get("map")) if land is None else land
        own = record.own[k0:k + 1, :2]
        pts = [np.column_stack(_en(own))]
        pos = np.asarray(record.ship_pos, float)
        if ships is None:
            ships = [j for j in range(pos.shape[1])
                     if np.min(np.hypot(*(pos[k0:k + 1, j] - own).T)) < frame_distance]
        for j in ships:
            pts.append(np.column_stack(_en(pos[[k0, k], j])))
        pts = np.concatenate(pts)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        span = max(float(np.max(hi - lo)) * 1.3, min_span)
        _draw_static(ax, record, land, unit)
        _draw_tracks(ax, record, unit, k_end=k)
        big = 0.05 * span
        for kk, past in ((k0, True), (k, False)):
            if past and kk == k:
                continue
            for hull in _ship_hulls(record, kk, enlarge_to=0.02 * span):
                _hull_patch(ax, hull, style.TARGET_SHIP, unit, past=past)
            _hull_patch(ax, _own_hull(record, kk, enlarge_to=big), style.OWN_SHIP, unit,
                        past=past, z=7)
        span = _limits(ax, pts, 0.3, min_span, unit)
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]")
        t = record.t[k]
        ax.set_title(f"{label} t = {t:.0f} s".strip())
        ax.ticklabel_format(useOffset=False, style="plain")
        _scale_bar(ax, span, unit)
        _north_arrow(ax)
    return ax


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
        credit = credit_line(record, land)
        fig.suptitle(_title(record) + (f"\n{credit}" if credit else ""), fontsize=9)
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
                      legend=False)
        for i, (ax, g) in enumerate(zip(axes[1:], enc)):
            plot_snippet(record, min(record.n_steps, g["step"] + lag // 2), ax=ax, lag=lag,
                         land=land, label=f"({chr(97 + i)})", ships=g["ships"])
        _legend(fig, snippet=True, lag=lag, land=bool(land), circles=len(record.circles) > 0,
                ships=record.ship_pos.shape[1] > 0, wide=True)
        credit = credit_line(record, land)
        fig.suptitle(_title(record) + (f"\n{credit}" if credit else ""), fontsize=9)
    return fig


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
    Returns the files written.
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
