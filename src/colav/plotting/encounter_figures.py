"""Encounter trajectory figures like thesis Fig. 4.2.5, drawn from EpisodeRecords only.

Own-ship trajectory blue dashed, target-ship trajectory red, the reference path thin black
dotted; hull outlines solid at the "present" time (``after_cpa`` steps after the CPA, or the
end) and dotted ``outline_step`` (100) steps earlier, as in the thesis. The own ship's 12.55 m
hull is invisible at kilometre scale, so its outline is drawn enlarged (``own_scale``, noted in
the legend). A grey segment joins the ships at the CPA.

matplotlib is imported inside the functions (Agg canvas, no pyplot state).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from colav.geometry import ship_outline


def _figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _outline(x, y, psi, length, beam):
    o = ship_outline(length, beam)
    c, s = math.cos(psi), math.sin(psi)
    wx = c * o[:, 0] - s * o[:, 1] + x
    wy = s * o[:, 0] + c * o[:, 1] + y
    return np.append(wx, wx[0]), np.append(wy, wy[0])


def draw_encounter(ax, record, verdict=None, title: str | None = None, outline_step: int = 100,
                   after_cpa: int = 60, own_scale: float = 8.0, legend: bool = True) -> None:
    """Draw one recorded encounter on ``ax`` (east to the right, north up)."""
    own = np.asarray(record.own)
    t = np.asarray(record.t)
    T = len(t) - 1
    ax.plot(record.path[:, 1], record.path[:, 0], color="k", lw=0.6, ls=":", label="path")
    ax.plot(own[:, 1], own[:, 0], color="tab:blue", ls="--", lw=1.4, label="own ship")
    if verdict is not None and verdict.applicable and math.isfinite(verdict.cpa_time):
        k_cpa = int(np.clip(np.searchsorted(t, verdict.cpa_time), 0, T))
    else:
        d = np.hypot(*(record.ship_pos[:, 0] - own[:, :2]).T) if record.ship_pos.shape[1] else None
        k_cpa = int(np.argmin(d)) if d is not None else T
    k_now = min(T, k_cpa + after_cpa)
    k_before = max(0, k_now - outline_step)
    L, B = record.meta.get("own_length", 12.55), record.meta.get("own_beam", 2.9)
    for k, ls in ((k_now, "-"), (k_before, ":")):
        ox, oy = _outline(own[k, 0], own[k, 1], own[k, 2], L * own_scale, B * own_scale)
        if ls == "-":
            ax.fill(oy, ox, color="tab:blue", alpha=0.35)
        ax.plot(oy, ox, color="tab:blue", ls=ls, lw=1.0)
    ax.plot(own[0, 1], own[0, 0], "o", color="tab:blue", ms=3)
    for j in range(record.ship_pos.shape[1]):
        p = record.ship_pos[:, j]
        ax.plot(p[:, 1], p[:, 0], color="tab:red", lw=1.4, label="target ship" if j == 0 else None)
        ax.plot(p[0, 1], p[0, 0], "o", color="tab:red", ms=3)
        for k, ls in ((k_now, "-"), (k_before, ":")):
            ox, oy = _outline(p[k, 0], p[k, 1], record.ship_heading[k, j],
                              record.ship_length[j], record.ship_beam[j])
            ax.fill(oy, ox, color="tab:red", alpha=0.25 if ls == "-" else 0.0)
            ax.plot(oy, ox, color="tab:red", ls=ls, lw=1.0)
        if j == 0:
            q = record.ship_pos[k_cpa, 0]
            ax.plot([own[k_cpa, 1], q[1]], [own[k_cpa, 0], q[0]], color="0.5", lw=0.8,
                    label="CPA")
    ax.plot([], [], color="tab:blue", lw=1.0, label=f"OS outline x{own_scale:g}")
    ax.plot([], [], color="0.3", ls=":", lw=1.0, label=f"{outline_step} steps earlier")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(True, lw=0.3)
    if verdict is not None and verdict.applicable:
        sub = (f"{verdict.situation}; clearance {verdict.clearance:.0f} m; "
               f"score {verdict.colreg_score:.2f}; "
               f"thesis {'pass' if verdict.thesis_pass else 'fail'}"
               f"; COLREG {'pass' if verdict.compliant else 'fail'}")
        title = f"{title}\n{sub}" if title else sub
    if title:
        ax.set_title(title, fontsize=8)
    if legend:
        ax.legend(fontsize=6, loc="best")


def encounter_figure(record, verdict=None, title: str | None = None, **kw):
    fig = _figure(5.2, 5.4)
    draw_encounter(fig.add_subplot(), record, verdict, title, **kw)
    fig.tight_layout()
    return fig


def write_encounter_figures(records: dict, verdicts: dict, out_dir, policy: str = "") -> dict:
    """One PNG per recorded episode ``{(scenario, ep): record}`` plus ``fig_encounters.png``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = {}
    for (name, ep), rec in records.items():
        fig = encounter_figure(rec, verdicts.get((name, ep)), f"{name} ({policy}, ep {ep})")
        path = out / f"fig_{name}_ep{ep}.png"
        fig.savefig(path)
        files[f"fig_{name}_ep{ep}"] = path
    first_ep = {}
    for name, ep in records:
        first_ep[name] = min(ep, first_ep.get(name, ep))
    firsts = [(k, r) for k, r in records.items() if k[1] == first_ep[k[0]]]
    if firsts:
        n = len(firsts)
        cols = min(3, n)
        rows = math.ceil(n / cols)
        fig = _figure(4.6 * cols, 4.8 * rows)
        for i, ((name, ep), rec) in enumerate(firsts):
            ax = fig.add_subplot(rows, cols, i + 1)
            draw_encounter(ax, rec, verdicts.get((name, ep)), f"{name} ({policy})", legend=i == 0)
        fig.tight_layout()
        path = out / "fig_encounters.png"
        fig.savefig(path)
        files["fig_encounters"] = path
    return files
