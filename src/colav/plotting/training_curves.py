"""Training-statistics figures from a run's monitor CSVs (thesis Fig. 4.2.1-4.2.3, 4.3.1-4.3.3).

* ``collisions.png`` — a vertical mark per episode that ended in a collision, and the
  cumulative collision ratio (collisions / episodes);
* ``progress.png`` — path progress per episode with a smoothed curve;
* ``reward.png`` — episode reward with a smoothed curve.

Episodes of all env ranks and run segments are merged in wall-clock order. matplotlib is
imported lazily (render extra).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from colav.episode_stats import is_success


def load_episodes(run_dir) -> dict[str, np.ndarray]:
    """All monitor rows of a run, merged in time order, as column arrays."""
    files = sorted((Path(run_dir) / "monitor").glob("*.monitor.csv"))
    if not files:
        raise FileNotFoundError(f"{run_dir}: no monitor CSV files in {Path(run_dir) / 'monitor'}")
    rows = []
    for f in files:
        with open(f, encoding="utf-8") as fh:
            header = json.loads(fh.readline().lstrip("#"))
            for lineno, row in enumerate(csv.DictReader(fh), start=3):
                try:
                    rec = {k: float(v) for k, v in row.items() if v not in ("", None)}
                except ValueError as exc:
                    raise ValueError(f"{f}:{lineno}: malformed monitor row: {exc}") from exc
                rec["abs_t"] = header["t_start"] + rec["t"]
                rows.append(rec)
    rows.sort(key=lambda r: r["abs_t"])
    keys = sorted(set().union(*rows)) if rows else ["r", "l", "t"]
    return {k: np.array([r.get(k, np.nan) for r in rows]) for k in keys}


def _smooth(y: np.ndarray, window: int) -> np.ndarray:
    if len(y) == 0:
        return y
    w = max(1, min(window, len(y)))
    c = np.cumsum(np.insert(y, 0, 0.0))
    out = np.empty(len(y))
    for i in range(len(y)):  # trailing mean; runs once per figure, not in the step loop
        lo = max(0, i - w + 1)
        out[i] = (c[i + 1] - c[lo]) / (i + 1 - lo)
    return out


def write_training_figures(run_dir, out_dir=None, window: int = 100) -> list[Path]:
    """Write the three figures for ``run_dir``; returns their paths."""
    from matplotlib.figure import Figure

    ep = load_episodes(run_dir)
    out = Path(out_dir) if out_dir else Path(run_dir) / "figures"
    out.mkdir(parents=True, exist_ok=True)
    n = len(ep["r"])
    idx = np.arange(1, n + 1)
    title = Path(run_dir).name
    paths = []

    fig = Figure(figsize=(8, 3.6), dpi=120)
    ax = fig.add_subplot()
    coll = ep.get("collision", np.zeros(n))
    coll = np.nan_to_num(coll)
    for x in idx[coll > 0.5]:
        ax.axvline(x, color="tab:red", alpha=0.25, lw=0.8)
    ax.plot([], [], color="tab:red", alpha=0.5, lw=0.8, label="collision (one mark per episode)")
    ax.plot(idx, np.cumsum(coll) / idx, color="black", lw=1.6, label="cumulative collision ratio")
    ax.set(xlabel="episode", ylabel="collision ratio [-]", ylim=(0, 1.02),
           title=f"Collisions during training ({title})")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    paths.append(out / "collisions.png")
    fig.tight_layout()
    fig.savefig(paths[-1])

    for key, label, fname, ylab in (("progress", "progress", "progress.png", "progress [-]"),
                                    ("r", "episode reward", "reward.png", "reward [-]")):
        fig = Figure(figsize=(8, 3.6), dpi=120)
        ax = fig.add_subplot()
        y = np.nan_to_num(ep.get(key, np.zeros(n)))
        ax.plot(idx, y, color="tab:blue", alpha=0.25, lw=0.8, label=f"{label} per episode")
        ax.plot(idx, _smooth(y, window), color="tab:blue", lw=1.8,
                label=f"trailing mean of {window} episodes")
        ax.set(xlabel="episode", ylabel=ylab, title=f"{label.capitalize()} during training "
                                                    f"({title})")
        ax.legend(loc="lower right", fontsize=8)
        ax.grid(alpha=0.3)
        paths.append(out / fname)
        fig.tight_layout()
        fig.savefig(paths[-1])
    return paths


def write_comparison(run_dirs, labels, out_path, window: int = 100) -> Path:
    """Both approaches in one figure (thesis §4.2.1/§4.3.1/§5.1): rolling collision rate,
    success rate and progress against training steps, one run per label."""
    return write_seed_comparison({lb: [r] for r, lb in zip(run_dirs, labels)}, out_path,
                                 window)


def seed_curves(run_dirs, grid, window: int = 100, max_steps: float | None = None) -> dict:
    """Trailing-mean curves of several seeds of one approach on a common step grid.

    For every run the trailing mean over ``window`` episodes of collision, reached goal,
    success (goal reached without collision, :func:`colav.evaluation.records.is_success`) and
    progress is taken at the end of each episode (x = cumulative env
    steps) and linearly interpolated onto ``grid`` [steps]; grid points beyond a run's last
    episode are NaN. ``max_steps`` drops the episodes ending after that many steps, so runs of
    different length compare over the same budget. Returns ``{key: (n_runs, len(grid))}`` plus
    ``"to_half"``: per run, the env steps at which the success curve first reaches 0.5 (NaN if
    never), a convergence-speed measure.
    """
    grid = np.asarray(grid, float)
    out = {k: [] for k in ("collision", "reached_goal", "success", "progress")}
    to_half = []
    for run in run_dirs:
        ep = load_episodes(run)
        steps = np.cumsum(ep["l"])
        keep = steps <= max_steps if max_steps is not None else np.ones(len(steps), bool)
        steps = steps[keep]
        cols = {k: np.nan_to_num(ep[k][keep]) for k in ("collision", "reached_goal",
                                                         "progress")}
        cols["success"] = is_success(cols["reached_goal"] > 0.5,
                                     cols["collision"] > 0.5).astype(float)
        smooth = {k: _smooth(cols[k], window) for k in out}
        for k, y in smooth.items():
            v = np.interp(grid, steps, y) if len(steps) else np.full(len(grid), np.nan)
            v[grid > (steps[-1] if len(steps) else -1)] = np.nan
            out[k].append(v)
        hit = np.flatnonzero(smooth["success"] >= 0.5)
        to_half.append(float(steps[hit[0]]) if hit.size else np.nan)
    res = {k: np.array(v) for k, v in out.items()}
    res["to_half"] = np.array(to_half)
    return res


def write_seed_comparison(groups: dict, out_path, window: int = 100,
                          max_steps: float | None = None, n_grid: int = 200) -> Path:
    """Approaches x seeds (thesis §4.2.1/§4.3.1/§5.1 with spread): mean over seeds (line) and
    min-max over seeds (band) of the rolling collision rate, success rate and progress.

    ``groups`` maps a label to a list of run directories (one per seed).
    """
    from matplotlib.figure import Figure

    ends = [np.sum(load_episodes(r)["l"]) for runs in groups.values() for r in runs]
    top = min(max(ends), max_steps) if max_steps is not None else max(ends)
    grid = np.linspace(0.0, top, n_grid)
    fig = Figure(figsize=(12, 3.6), dpi=120)
    axes = fig.subplots(1, 3)
    for label, runs in groups.items():
        c = seed_curves(runs, grid, window, max_steps)
        for ax, key, name in zip(axes, ("collision", "success", "progress"),
                                 ("collision rate", "success rate", "progress")):
            y = c[key]
            ok = np.all(np.isfinite(y), axis=0)
            line, = ax.plot(grid[ok] / 1e6, np.mean(y[:, ok], 0), lw=1.6,
                            label=f"{label} ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
            ax.fill_between(grid[ok] / 1e6, np.min(y[:, ok], 0), np.max(y[:, ok], 0),
                            color=line.get_color(), alpha=0.2, lw=0)
            ax.set(xlabel="env steps [millions]", ylabel=f"{name} [-]",
                   title=f"{name} (trailing {window} episodes)")
            ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    return out
