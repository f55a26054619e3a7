"""Thesis-style episode figures from EpisodeRecords: a scripted head-on episode must come out
with the own ship blue and the target ship red, north up and east right, as PNG and PDF."""

from __future__ import annotations

import dataclasses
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


# -- one module for every episode figure --------------------------------------------------------
def _legend_texts(ax_or_fig):
    leg = ax_or_fig.get_legend() if hasattr(ax_or_fig, "get_legend") else None
    if leg is None:
        leg = ax_or_fig.legends[0]
    return [t.get_text() for t in leg.get_texts()]


def _hull_patches(ax, rgb):
    """Hull polygons of colour ``rgb`` as (centre (east, north), length [m], dotted)."""
    from matplotlib.colors import to_rgb

    out = []
    for p in ax.patches:
        if not hasattr(p, "get_xy") or np.allclose(to_rgb(p.get_edgecolor()), (1, 1, 1)):
            continue
        dotted = p.get_linestyle() not in ("-", "solid")
        colour = p.get_edgecolor() if dotted else p.get_facecolor()
        if not np.allclose(to_rgb(colour), style.mpl(rgb), atol=0.02):
            continue
        xy = p.get_xy()[:-1]
        length = max(np.hypot(*(a - b)) for a in xy for b in xy)
        out.append((xy.mean(axis=0), length, dotted))
    return out


@pytest.fixture(scope="module")
def head_on_verdict(head_on):
    from colav.colregs.judge import judge_episode

    (v,) = judge_episode(head_on)
    assert v.applicable
    return v


def test_harness_figure_is_fig_4_2_5(head_on, head_on_verdict, tmp_path):
    """colav colreg-test: OS blue dashed, TS red; outlines solid 60 steps after the CPA and
    dotted 100 steps earlier; OS outline enlarged x8 and the legend says so; the CPA segment."""
    from colav.plotting.trajectories import encounter_figure, write_encounter_figures

    v = head_on_verdict
    fig = encounter_figure(head_on, v, "head_on (scripted, ep 0)")
    ax = fig.axes[0]
    texts = _legend_texts(ax)
    assert texts[:4] == ["own ship (outline x8)", "target ship", "reference path",
                         "100 steps earlier"]
    assert f"CPA ({v.cpa_distance:.0f} m)" in texts and any(t.startswith("latch") for t in texts)
    reading = f"COLREG {'pass' if v.compliant else 'fail'} (score {v.colreg_score:.2f})"
    assert ax.get_title().startswith("head_on (scripted, ep 0)\nhead_on")
    assert reading in ax.get_title()
    own_line = next(ln for ln in ax.lines if ln.get_linestyle() == "--")
    assert np.allclose(own_line.get_color()[:3], style.mpl(style.OWN_SHIP))
    assert np.allclose(own_line.get_xdata(), head_on.own[:, 1])
    ts_line = next(ln for ln in ax.lines if len(ln.get_xdata()) == len(head_on.t)
                   and ln.get_linestyle() == "-")
    assert np.allclose(ts_line.get_color()[:3], style.mpl(style.TARGET_SHIP))
    k_cpa = int(np.argmin(np.abs(head_on.t - v.cpa_time)))
    k_now = k_cpa + 60
    own = _hull_patches(ax, style.OWN_SHIP)
    ts = _hull_patches(ax, style.TARGET_SHIP)
    assert sorted(d for *_, d in own) == [False, True]   # one solid, one dotted outline
    assert sorted(d for *_, d in ts) == [False, True]
    for (c, length, dotted) in own:
        k = k_now - 100 if dotted else k_now
        assert np.allclose(c, head_on.own[k, [1, 0]], atol=5.0)  # (east, north), solid after CPA
        assert length == pytest.approx(8 * 12.55, rel=0.02)     # enlarged x8
    for (c, length, dotted) in ts:
        k = k_now - 100 if dotted else k_now
        assert np.allclose(c, head_on.ship_pos[k, 0, ::-1], atol=5.0)
        assert length == pytest.approx(120.0, rel=0.02)          # target ship to scale
    cpa = next(ln for ln in ax.lines if ln.get_label().startswith("CPA"))
    (e0, e1), (n0, n1) = cpa.get_xdata(), cpa.get_ydata()
    assert math.hypot(e1 - e0, n1 - n0) == pytest.approx(v.cpa_distance, abs=1.0)
    files = write_encounter_figures({("head_on", 0): head_on}, {("head_on", 0): v}, tmp_path,
                                    policy="scripted")
    assert sorted(files) == ["fig_encounters", "fig_head_on_ep0"]
    assert all(f.read_bytes()[:4] == b"\x89PNG" and f.stat().st_size > 10_000
               for f in files.values())


def test_map_overview_has_land_attribution_and_caveat(tmp_path):
    """colav evaluate's overview and the spawned-scenario map: land, the OSM attribution and the
    synthetic-traffic caveat in red, the target ships at their starts."""
    from matplotlib.colors import to_rgb

    from colav.plotting.trajectories import (CAVEAT, overview_figure, plot_overview,
                                             scenario_figure, scenario_record)

    rec = scenario_record("colav/Froan-v0", 0, horizon=600.0, samples=61)
    assert rec.meta["map"] == "froan" and rec.meta["synthetic_traffic"]
    n_ships = rec.ship_pos.shape[1]
    assert n_ships >= 1
    fig = plot_overview(rec, encounters=[], hull_step=0)
    ax = fig.axes[0]
    (land,) = [c for c in ax.collections if c.get_gid() == "land"]
    assert len(land.get_paths()) > 20
    texts = {t.get_text().replace("\n", " "): t for t in ax.texts}
    attribution = [t for s, t in texts.items() if "© OpenStreetMap contributors" in s]
    caveat = [t for s, t in texts.items() if s.startswith("synthetic traffic")]
    assert len(attribution) == 1 and len(caveat) == 1
    assert np.allclose(to_rgb(caveat[0].get_color()), to_rgb(CAVEAT))
    assert _legend_texts(ax) == ["own ship", "target ships", "reference path", "start", "goal",
                                 "land"]
    ts_tracks = [ln for ln in ax.lines if len(ln.get_xdata()) == len(rec.t)
                 and np.allclose(ln.get_color()[:3], style.mpl(style.TARGET_SHIP))]
    assert len(ts_tracks) == n_ships
    hulls = _hull_patches(ax, style.TARGET_SHIP)
    assert len(hulls) == n_ships
    for c, _, _ in hulls:   # at their starts (hull_step=0)
        assert np.min(np.hypot(*(rec.ship_pos[0, :, ::-1] / 1000.0 - c).T)) < 0.05
    for path in (scenario_figure("colav/Froan-v0", 0, tmp_path / "s.png", horizon=600.0),
                 overview_figure(rec, tmp_path / "o.png")):
        assert path.read_bytes()[:4] == b"\x89PNG" and path.stat().st_size > 20_000
    # Without a coast region or traffic note: no land, no attribution, no caveat.
    plain = dataclasses.replace(rec, meta={k: v for k, v in rec.meta.items()
                                           if k not in ("map", "traffic_note")})
    ax = plot_overview(plain, encounters=[]).axes[0]
    assert [t.get_text() for t in ax.texts] == ["N"] and not ax.collections
    assert "land" not in _legend_texts(ax)


@pytest.fixture(scope="module")
def dma_encounter():
    from colav.data.ais import sample_file
    from colav.evaluation.judge_ais import judge_ais_file

    res = judge_ais_file(sample_file("dma"))
    (r,) = [r for r in res.targets if r.t is not None]
    assert r.verdict.applicable and r.verdict.manoeuvred
    return res, r


def test_ais_figure_latch_cpa_onset_and_caption(dma_encounter, tmp_path):
    """colav judge: the latch, the CPA segment, the manoeuvre onset, the verdict caption and the
    reported positions, drawn by the same panel as the harness figures."""
    from colav.plotting.trajectories import track_encounter_figure, write_track_figure

    res, r = dma_encounter
    v = r.verdict
    fig = track_encounter_figure(r.t, r.own, r.target, v, own_reports=res.own.xy,
                                 target_reports=r.ship.xy, own_label="OS A",
                                 target_label="TS B", title="A vs B")
    ax = fig.axes[0]
    texts = _legend_texts(ax)
    assert texts == ["OS A (not to scale)", "TS B (not to scale)", "100 s earlier",
                     f"latch ({v.latch_range:.0f} m)", f"CPA ({v.cpa_distance:.0f} m)",
                     "OS manoeuvre onset"]
    title = ax.get_title()
    flat = title.replace("\n", " ")
    assert title.startswith("A vs B\n") and f"CPA {v.cpa_distance:.0f} m" in flat
    assert "COLREG pass (score 1.00)" in flat and "manoeuvre before latch: no" in flat

    def at(xy, tq):
        return np.array([np.interp(tq, r.t, xy[:, 1]), np.interp(tq, r.t, xy[:, 0])])

    latch = next(ln for ln in ax.lines if ln.get_label().startswith("latch"))
    pts = np.column_stack([latch.get_xdata(), latch.get_ydata()])
    assert np.allclose(pts, [at(r.own, v.latch_time), at(r.target, v.latch_time)])
    cpa = next(ln for ln in ax.lines if ln.get_label().startswith("CPA"))
    pts = np.column_stack([cpa.get_xdata(), cpa.get_ydata()])
    assert np.allclose(pts, [at(r.own, v.cpa_time), at(r.target, v.cpa_time)])
    assert np.hypot(*(pts[1] - pts[0])) == pytest.approx(v.cpa_distance, abs=2.0)
    onset = next(ln for ln in ax.lines if ln.get_label() == "OS manoeuvre onset")
    assert np.allclose([onset.get_xdata()[0], onset.get_ydata()[0]], at(r.own, v.action_time))
    dots = [ln for ln in ax.lines if ln.get_marker() == "." and ln.get_linestyle() == "None"]
    assert sorted(len(d.get_xdata()) for d in dots) == sorted([len(res.own.xy), len(r.ship.xy)])
    assert len(_hull_patches(ax, style.OWN_SHIP)) == 2
    assert len(_hull_patches(ax, style.TARGET_SHIP)) == 2
    p = write_track_figure(tmp_path / "ais.png", r.t, r.own, r.target, v)
    assert p.read_bytes()[:4] == b"\x89PNG" and p.stat().st_size > 10_000


def test_replay_figures_legend_and_caveat(head_on):
    """colav replay: overview legend right of the map, snippets' legend underneath, and the
    traffic caveat in the snippets' title when the record has one."""
    from colav.plotting.trajectories import plot_overview, plot_snippets

    assert _legend_texts(plot_overview(head_on).axes[0]) == [
        "own ship", "target ships", "reference path", "start", "goal"]
    rec = dataclasses.replace(head_on, meta={**head_on.meta, "traffic_note": "synthetic X"})
    fig = plot_snippets(rec)
    assert _legend_texts(fig) == ["own ship (not to scale)", "target ships", "reference path",
                                  "100 steps earlier"]
    assert fig.get_suptitle().splitlines()[-1] == "synthetic X"
    assert "synthetic X" in [t.get_text() for t in plot_overview(rec).axes[0].texts]


def test_every_caller_draws_with_the_one_module(head_on, head_on_verdict, dma_encounter,
                                                tmp_path, monkeypatch):
    """Harness, evaluate, judge and replay figures all go through colav.plotting.trajectories
    (one implementation of tracks, hulls, CPA, land, legend and scale)."""
    import colav.plotting.trajectories as figures
    from colav.cli import main
    from colav.evaluation import colreg_harness, judge_ais
    from colav.evaluation.evaluate import evaluate

    calls = []
    draw = figures._draw_tracks
    monkeypatch.setattr(figures, "_draw_tracks",
                        lambda *a, **kw: calls.append(1) or draw(*a, **kw))

    def count(fn):
        calls.clear()
        fn()
        return len(calls)

    harness = colreg_harness.HarnessResult.__new__(colreg_harness.HarnessResult)
    harness.table, harness.episodes = [], []
    harness.records, harness.verdicts = {("head_on", 0): head_on}, {("head_on", 0): head_on_verdict}
    assert count(lambda: colreg_harness.write_outputs(harness, tmp_path / "h", preset="colav",
                                                      policy="p")) == 2
    assert count(lambda: evaluate("los-path", "froan", episodes=1, out_dir=tmp_path / "e",
                                  max_steps=30)) == 1
    assert count(lambda: judge_ais.write_outputs(dma_encounter[0], tmp_path / "j")) == 1
    path = head_on.save(tmp_path / "r.npz")
    assert count(lambda: main(["replay", str(path), "--figure", str(tmp_path / "r.png")])) == 2
