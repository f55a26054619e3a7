"""Thesis-style episode figures from EpisodeRecords: a scripted head-on episode must come out
with the own ship blue and the target ship red, north up and east right, as PNG and PDF."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.dynamics.cybership2 import VesselState
from colav.envs.colav_env import ColavEnv
from colav.evaluation import EpisodeRecord, record_episode
from colav.rendering import style
from colav.world.obstacles import TargetShips
from colav.world.path import Path
from colav.world.world import World

pytest.importorskip("matplotlib")


class HeadOnScript:
    """A straight path due north; one target ship (120 m) comes down it, due south, at 6 m/s."""

    name = "scripted_head_on"

    def build(self, rng, cfg):
        return World(path=Path([[0.0, 0.0], [6000.0, 0.0]]),
                     own=VesselState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                     hull_length=cfg.vessel.hull_length, hull_beam=cfg.vessel.hull_beam,
                     ships=TargetShips([[4500.0, 0.0]], [math.pi], [6.0], [120.0], [20.0]))


class StarboardThenBack:
    """LOS path following, a 20-step turn to starboard at step 150, steady until 330, LOS again."""

    def __init__(self):
        self.k = 0

    def __call__(self, obs):
        self.k += 1
        if 150 <= self.k < 170:
            return np.array([1.0, 0.15])
        if 170 <= self.k < 330:
            return np.array([1.0, float(np.clip(-5.0 * obs[2], -0.3, 0.3))])
        return np.array([1.0, float(np.clip(3.0 * math.pi * obs[4], -1.0, 1.0))])


@pytest.fixture(scope="module")
def head_on():
    return record_episode(ColavEnv(scenario=HeadOnScript()), StarboardThenBack(), seed=0,
                          max_steps=700, policy_name="scripted starboard")


def _count(img, rgb, tol=10):
    px = np.asarray(img)[..., :3]
    px = np.round(px * 255) if px.dtype.kind == "f" else px
    return int(np.sum(np.abs(px.astype(int) - np.array(rgb)).max(axis=-1) <= tol))


def _inside_axes(img, fig, ax):
    """The part of the saved image ``img`` inside ``ax`` (legends and titles excluded)."""
    scale = img.shape[1] / (fig.get_figwidth() * fig.dpi)
    b = ax.get_window_extent()
    h = img.shape[0]
    return img[int(h - b.y1 * scale) + 2:int(h - b.y0 * scale) - 2,
               int(b.x0 * scale) + 2:int(b.x1 * scale) - 2]


def _centroid(img, rgb, tol=10):
    px = np.round(np.asarray(img)[..., :3] * 255).astype(int)
    rows, cols = np.nonzero(np.abs(px - np.array(rgb)).max(axis=-1) <= tol)
    return cols.mean(), rows.mean()


def test_scripted_head_on_passes_port_to_port(head_on):
    from colav.plotting.trajectories import find_encounters

    assert head_on.outcome["reached_goal"] and not head_on.outcome["collision"]
    (enc,) = find_encounters(head_on)
    assert enc["ships"] == [0] and 200.0 < enc["distance"] < 800.0
    k = enc["step"]
    assert head_on.own[k, 1] > head_on.ship_pos[k, 0, 1] + 200.0  # own ship east of the TS


def test_head_on_figures_exist_and_show_blue_own_and_red_target(head_on, tmp_path):
    import matplotlib.image as mpimg

    from colav.plotting.trajectories import (plot_overview, plot_snippets, save_figure,
                                             write_episode_figures)

    files = write_episode_figures(head_on, tmp_path / "head_on.png")
    assert [f.name for f in files] == ["head_on.png", "head_on_snippets.png"]
    assert all(f.exists() and f.stat().st_size > 10_000 for f in files)
    # The same figures again, checking the colours inside the map axes (not the legend).
    for name, fig in (("overview", plot_overview(head_on)), ("snippets", plot_snippets(head_on))):
        (f,) = save_figure(fig, tmp_path / f"{name}.png")
        img = _inside_axes(mpimg.imread(f), fig, fig.axes[0])
        assert _count(img, style.OWN_SHIP) > 30, f"no own-ship blue in the {name} map"
        assert _count(img, style.TARGET_SHIP) > 30, f"no target-ship red in the {name} map"
    # In the snippet the own ship has turned to starboard: east of (right of) the target ship.
    own_x, _ = _centroid(img, style.OWN_SHIP)
    ts_x, _ = _centroid(img, style.TARGET_SHIP)
    assert own_x > ts_x


def test_colour_check_can_fail(head_on, tmp_path):
    """Without target ships the red check must fail: the colour test is not vacuous."""
    import dataclasses

    import matplotlib.image as mpimg

    from colav.plotting.trajectories import plot_overview, save_figure

    empty = dataclasses.replace(head_on, ship_pos=head_on.ship_pos[:, :0],
                                ship_vel=head_on.ship_vel[:, :0],
                                ship_heading=head_on.ship_heading[:, :0],
                                ship_length=head_on.ship_length[:0],
                                ship_beam=head_on.ship_beam[:0])
    fig = plot_overview(empty)
    (f,) = save_figure(fig, tmp_path / "no_ships.png")
    img = _inside_axes(mpimg.imread(f), fig, fig.axes[0])
    assert _count(img, style.TARGET_SHIP) == 0
    assert _count(img, style.OWN_SHIP) > 30


def _eastward_record():
    """Own ship sails due east along y; one stationary target ship 800 m north of its end."""
    T = 100
    k = np.arange(T + 1)
    own = np.zeros((T + 1, 6))
    own[:, 1] = 20.0 * k
    own[:, 2] = math.pi / 2
    own[:, 3] = 10.0
    return EpisodeRecord(
        t=k.astype(float), own=own, actions=np.zeros((T, 2)), rewards=np.zeros(T),
        cte=np.zeros(T + 1), progress=k / T,
        ship_pos=np.tile([[[800.0, 2000.0]]], (T + 1, 1, 1)), ship_vel=np.zeros((T + 1, 1, 2)),
        ship_heading=np.zeros((T + 1, 1)), ship_length=np.array([150.0]),
        ship_beam=np.array([25.0]),
        path=np.column_stack([np.zeros(201), np.linspace(0.0, 2000.0, 201)]),
        circles=np.zeros((0, 3)), meta={"own_length": 12.55, "own_beam": 2.9, "seed": 0})


def test_figures_draw_north_up_east_right(tmp_path):
    import matplotlib.image as mpimg

    from colav.plotting.trajectories import plot_overview, save_figure

    rec = _eastward_record()
    fig = plot_overview(rec)
    ax = fig.axes[0]
    own_line = next(ln for ln in ax.lines if ln.get_linestyle() == "--")
    assert np.allclose(own_line.get_xdata() * 1000.0, rec.own[:, 1])   # plot x = east
    assert np.allclose(own_line.get_ydata() * 1000.0, rec.own[:, 0])   # plot y = north
    assert ax.get_xlim()[0] < ax.get_xlim()[1] and ax.get_ylim()[0] < ax.get_ylim()[1]
    assert "east" in ax.get_xlabel() and "north" in ax.get_ylabel()
    (f,) = save_figure(fig, tmp_path / "east.png")
    img = _inside_axes(mpimg.imread(f), fig, ax)
    # The target ship lies north of the own ship's end: above it in the image.
    _, own_row = _centroid(img, style.OWN_SHIP)
    _, ts_row = _centroid(img, style.TARGET_SHIP)
    assert ts_row < own_row


def test_pdf_and_snippet_outlines(head_on, tmp_path):
    from colav.plotting.trajectories import LAG, plot_snippets, save_figure

    fig = plot_snippets(head_on, steps=[338])
    ax = fig.axes[0]
    dotted = [p for p in ax.patches if p.get_linestyle() not in ("-", "solid")]
    assert len(dotted) == 2  # own ship and target ship, LAG steps earlier
    assert LAG == 100 and "t = 338 s" in ax.get_title()
    files = save_figure(fig, tmp_path / "snip.png", formats=("png", "pdf"))
    assert files[1].read_bytes()[:4] == b"%PDF"
    assert all(f.stat().st_size > 5_000 for f in files)
