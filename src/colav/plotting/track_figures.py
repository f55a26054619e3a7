"""Figures of an encounter judged from kinematic tracks (AIS), in the style of
:mod:`colav.plotting.encounter_figures`.

Own ship blue dashed, target ship red, both in the local metric frame drawn with east to the
right and north up (axes in metres). Marked: the start of each track (dot), the direction at its
end (arrow), the latch point (diamonds joined by a dotted line: where the judge fixed the
situation), the CPA (a grey segment joining the two ships at the time of closest approach) and
the own ship's manoeuvre onset (star; the judge's ``action_time``), if any. The title is the
verdict caption (situation, COLREG reading, score, violations, CPA, passing side, crossing).

matplotlib is imported inside the functions (Agg canvas, no pyplot state).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def _figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _at(t, xy, tq: float) -> np.ndarray:
    """Position ``(x, y)`` at time ``tq`` by linear interpolation (clamped)."""
    return np.array([np.interp(tq, t, xy[:, 0]), np.interp(tq, t, xy[:, 1])])


def _finite(x) -> bool:
    try:
        return x is not None and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def verdict_caption(verdict, time_fmt=None, width: int = 80) -> str:
    """The verdict as a few wrapped lines (works with or without the newer verdict fields)."""
    import textwrap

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
    parts = [(f"{situation}; COLREG {compliant} (score {verdict.colreg_score:.2f}); "
              f"violations: {', '.join(viol) if viol else 'none'}"),
             (f"CPA {verdict.cpa_distance:.0f} m at {tf(verdict.cpa_time)}, TS on the "
              f"{getattr(verdict, 'passing_side', '?')} side; OS crossed "
              f"{getattr(verdict, 'crossed', None) or 'none'}")]
    mbl = getattr(verdict, "manoeuvre_before_latch", None)
    if mbl is not None:
        parts[-1] += f"; manoeuvre before latch: {'yes' if mbl else 'no'}"
    return "\n".join(textwrap.fill(p, width) for p in parts)


def draw_track_encounter(ax, t, own, target, verdict=None, *, own_reports=None,
                         target_reports=None, own_label: str = "own ship",
                         target_label: str = "target ship", title: str | None = None,
                         time_fmt=None, legend: bool = True) -> None:
    """Draw one judged track encounter on ``ax`` (east to the right, north up).

    Args:
        t: ``(T,)`` sample times, in the time base of the verdict's times [s].
        own, target: ``(T, >=2)`` rows ``[x north m, y east m, ...]`` on those times.
        verdict: the :class:`~colav.colregs.judge.EncounterVerdict` (or ``None``).
        own_reports, target_reports: optional ``(n, 2)`` reported positions (drawn as dots).
        time_fmt: ``seconds -> str`` for the caption's times.
    """
    t = np.asarray(t, float)
    own = np.asarray(own, float)
    target = np.asarray(target, float)
    for xy, rep, color, ls, label in ((own, own_reports, "tab:blue", "--", own_label),
                                      (target, target_reports, "tab:red", "-", target_label)):
        if rep is not None and len(rep):
            rep = np.asarray(rep, float)
            ax.plot(rep[:, 1], rep[:, 0], ".", color=color, ms=2, alpha=0.35)
        ax.plot(xy[:, 1], xy[:, 0], color=color, ls=ls, lw=1.4, label=label)
        ax.plot(xy[0, 1], xy[0, 0], "o", color=color, ms=4)
        if len(xy) >= 2:
            ax.annotate("", xy=(xy[-1, 1], xy[-1, 0]), xytext=(xy[-2, 1], xy[-2, 0]),
                        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.2})
    applicable = verdict is not None and getattr(verdict, "applicable", False)
    if applicable and _finite(verdict.latch_time):
        a, b = _at(t, own, verdict.latch_time), _at(t, target, verdict.latch_time)
        ax.plot([a[1], b[1]], [a[0], b[0]], color="0.35", ls=":", lw=0.9)
        ax.plot([a[1], b[1]], [a[0], b[0]], "D", color="0.2", ms=4,
                label=f"latch ({verdict.latch_range:.0f} m)")
    if applicable and _finite(verdict.cpa_time):
        a, b = _at(t, own, verdict.cpa_time), _at(t, target, verdict.cpa_time)
        ax.plot([a[1], b[1]], [a[0], b[0]], color="0.5", lw=1.6,
                label=f"CPA ({verdict.cpa_distance:.0f} m)")
    if applicable and getattr(verdict, "manoeuvred", False) and _finite(verdict.action_time):
        a = _at(t, own, verdict.action_time)
        ax.plot(a[1], a[0], "*", color="tab:orange", ms=11, mec="k", mew=0.5,
                label="OS manoeuvre onset")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(True, lw=0.3)
    cap = verdict_caption(verdict, time_fmt)
    title = f"{title}\n{cap}" if title else cap
    ax.set_title(title, fontsize=7.5)
    if legend:
        ax.legend(fontsize=6, loc="best")


def track_encounter_figure(t, own, target, verdict=None, **kw):
    """A figure with :func:`draw_track_encounter` (keywords passed on)."""
    fig = _figure(5.6, 5.8)
    draw_track_encounter(fig.add_subplot(), t, own, target, verdict, **kw)
    fig.tight_layout()
    return fig


def write_track_figure(path, t, own, target, verdict=None, **kw) -> Path:
    """Write :func:`track_encounter_figure` to ``path`` (format from the suffix)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    track_encounter_figure(t, own, target, verdict, **kw).savefig(path)
    return path
