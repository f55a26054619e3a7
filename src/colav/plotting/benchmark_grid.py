"""The figure grid of ``colav benchmark``: one trajectory thumbnail per case (rows) and policy
(columns), each the overview map of :func:`colav.plotting.trajectories.plot_overview` (own
track blue dashed, targets red, hulls at the end, reference path, land, scale bar) with the
episode's outcome as its title (red: collision or grounding; green: goal reached).

Long suites are split into pages of ``rows_per_page`` cases (``grid_<suite>_p2.png``, ...).
matplotlib (the ``render`` extra) is imported inside the functions.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

from colav.plotting.trajectories import (
    _figure,
    _styled,
    credit_line,
    load_land,
    plot_overview,
    save_figure,
)

THUMB = 2.3
"""Thumbnail width and height [in]."""

ROWS_PER_PAGE = 12
"""Cases per figure page."""


def outcome_text(record) -> tuple[str, str]:
    """A short outcome of an episode and its colour: grounding, collision, goal or time
    limit."""
    o = record.meta.get("outcome", {})
    if o.get("collision"):
        return ("grounding" if record.meta.get("grounding") else "collision"), "#c00000"
    if o.get("reached_goal"):
        return "goal", "#1a7f37"
    if o.get("truncated"):
        return "time limit", "#9a6700"
    return "ended", "#444444"


def plot_grid(grid, policies, title: str = ""):
    """The figure of ``grid``: ``[(case_id, [record or None per policy]), ...]``."""
    n_rows, n_cols = max(1, len(grid)), max(1, len(policies))
    credits = set()
    with _styled():
        fig = _figure(THUMB * n_cols + 0.6, THUMB * n_rows + 0.8)
        for i, (case_id, records) in enumerate(grid):
            for j, pol in enumerate(policies):
                ax = fig.add_subplot(n_rows, n_cols, i * n_cols + j + 1)
                rec = records[j] if j < len(records) else None
                head = f"{pol}\n" if i == 0 else ""
                if rec is None:
                    ax.set_axis_off()
                    ax.set_title(f"{head}{case_id}: not run", fontsize=7)
                    continue
                land = load_land(rec.meta.get("map"))
                plot_overview(rec, ax=ax, land=land, encounters=[], legend=False,
                              credits=False, title="")
                text, colour = outcome_text(rec)
                ax.set_title(f"{head}{case_id}: {text}", fontsize=7, color=colour)
                ax.set_xlabel("")
                ax.set_ylabel("")
                ax.tick_params(labelsize=5.5)
                line = credit_line(rec, land)
                if line:
                    credits.add(line)
        lines = [title] if title else []
        for c in sorted(credits):
            lines += textwrap.wrap(c, max(40, int(14 * fig.get_figwidth())))
        if lines:
            fig.suptitle("\n".join(lines), fontsize=8.5)
    return fig


def write_grid(path, grid, policies, title: str = "",
               rows_per_page: int = ROWS_PER_PAGE) -> list[Path]:
    """Write the grid to ``path`` (one page), or ``<stem>_p<k><suffix>`` pages of
    ``rows_per_page`` cases each; returns the files."""
    path = Path(path)
    pages = max(1, math.ceil(len(grid) / rows_per_page))
    files = []
    for k in range(pages):
        part = grid[k * rows_per_page:(k + 1) * rows_per_page]
        p = path if pages == 1 else path.with_name(f"{path.stem}_p{k + 1}{path.suffix}")
        t = title if pages == 1 else f"{title} ({k + 1}/{pages})"
        files += save_figure(plot_grid(part, policies, t), p)
    return files
