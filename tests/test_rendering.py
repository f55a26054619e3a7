"""Rendering: rgb_array frames for every env, the headless human window, snapshots, screen
orientation (east = right, north = up), the missing-extra errors, videos and ``colav replay``."""

from __future__ import annotations

import dataclasses
import math
import os
import sys

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless window for render_mode="human"

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import colav  # noqa: E402
from colav.envs.colav_env import ColavEnv  # noqa: E402
from colav.evaluation import EpisodeRecord, record_episode  # noqa: E402
from colav.policies import LOSPolicy  # noqa: E402
from colav.rendering import FRAME_SHAPE, MissingRenderExtra  # noqa: E402
from colav.rendering import style  # noqa: E402
from colav.world.snapshot import WorldSnapshot, snapshot_from_arrays  # noqa: E402

pygame = pytest.importorskip("pygame")

ENV_IDS = list(colav.ENV_IDS)


def _mask(frame, rgb, tol=12):
    return np.abs(frame.astype(int) - np.array(rgb)).max(axis=-1) <= tol


def _centroid(mask):
    rows, cols = np.nonzero(mask)
    assert rows.size, "colour not found in the frame"
    return cols.mean(), rows.mean()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_rgb_array_frames_have_documented_shape_and_dtype(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    policy = LOSPolicy()
    for _ in range(5):
        obs, *_ = env.step(policy.act(obs))
    frame = env.render()
    assert frame.shape == FRAME_SHAPE == (600, 800, 3)
    assert frame.dtype == np.uint8
    assert frame.std() > 5  # something is drawn
    assert _mask(frame, style.OWN_SHIP).any()
    env.close()
    env.close()  # closing twice is allowed


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_human_mode_renders_headless(env_id):
    env = gym.make(env_id, render_mode="human")
    obs, _ = env.reset(seed=1)  # reset and step draw the window themselves
    env.step(env.action_space.sample() * 0)
    assert env.render() is None
    env.close()


def test_snapshot_is_frozen_read_only_and_detached():
    env = ColavEnv(render_mode="rgb_array")
    env.reset(seed=2)
    snap = env.snapshot()
    assert isinstance(snap, WorldSnapshot)
    with pytest.raises(dataclasses.FrozenInstanceError):
        snap.time = 5.0
    for name in ("own_pose", "own_hull", "ship_hulls", "ray_distances", "path"):
        with pytest.raises(ValueError):
            getattr(snap, name)[...] = 0.0
    with pytest.raises(TypeError):
        snap.reward_terms["path"] = 1.0
    n = len(env.world.ships)
    assert snap.ship_hulls.shape == (n, 5, 2) and snap.ship_velocities.shape == (n, 2)
    assert snap.ray_distances.shape == snap.ray_angles.shape == snap.ray_sector.shape == (180,)
    assert snap.sector_closeness.shape == (9,)
    assert np.all((snap.sector_closeness >= 0) & (snap.sector_closeness <= 1))
    assert "lam" in snap.reward_terms and snap.lam == snap.reward_terms["lam"]
    pose = snap.own_pose.copy()
    env.step(np.array([1.0, 0.5], np.float32))
    env.step(np.array([1.0, 0.5], np.float32))
    assert np.array_equal(snap.own_pose, pose)  # a snapshot does not follow the env


def _snap(own_psi=0.0, ships=(), colreg=None):
    """A snapshot with the own ship at the origin and stationary target ships at ``ships``."""
    pos = np.array(ships, float).reshape(-1, 2)
    n = len(pos)
    return snapshot_from_arrays(
        time=0.0, own=[0.0, 0.0, own_psi, 0.0, 0.0, 0.0], own_length=12.55, own_beam=2.9,
        ship_pos=pos, ship_vel=np.zeros((n, 2)), ship_heading=np.zeros(n),
        ship_length=np.full(n, 150.0), ship_beam=np.full(n, 25.0),
        path=np.array([[-3000.0, 0.0], [3000.0, 0.0]]), colreg=colreg)


def _frame(snap, map_only=True):
    """The frame of ``snap`` (only the 600 x 600 px map, without the panel's legend)."""
    from colav.rendering import Renderer2D

    r = Renderer2D("rgb_array")
    try:
        frame = r.render(snap)
    finally:
        r.close()
    return frame[:, :600] if map_only else frame


def test_screen_orientation_east_right_north_up():
    centre = 300.0  # the map is 600 x 600 px, centred on the own ship
    fx, fy = _centroid(_mask(_frame(_snap(ships=[(0.0, 800.0)])), style.TARGET_SHIP))
    assert fx > centre + 100 and abs(fy - centre) < 15      # east -> right
    fx, fy = _centroid(_mask(_frame(_snap(ships=[(800.0, 0.0)])), style.TARGET_SHIP))
    assert fy < centre - 100 and abs(fx - centre) < 15      # north -> up
    # A target ship moving east moves right on the screen.
    x1, _ = _centroid(_mask(_frame(_snap(ships=[(300.0, -200.0)])), style.TARGET_SHIP))
    x2, _ = _centroid(_mask(_frame(_snap(ships=[(300.0, 200.0)])), style.TARGET_SHIP))
    assert x2 > x1 + 50
    # Own ship heading east: its bow (the blue pixels' extent) points right.
    blue = _mask(_frame(_snap(own_psi=math.pi / 2)), style.OWN_SHIP)
    rows, cols = np.nonzero(blue[250:350, 250:350])
    assert np.ptp(cols) > np.ptp(rows)


def test_panel_shows_colreg_encounter():
    from colav.rendering.renderer2d import _colreg_lines

    snap = _snap(ships=[(900.0, 0.0)], colreg={"encounter": "head-on", "ship": 0})
    assert snap.colreg["encounter"] == "head-on"
    assert _colreg_lines(snap.colreg)[0] == "head-on"
    frame = _frame(snap, map_only=False)
    assert _mask(frame[:, 600:], style.COLREG_ALERT, tol=40).any()  # highlighted in the panel
    assert _colreg_lines(None) == ["none"]
    # The ColregInfoWrapper format: one status per close target ship.
    info = {"encounters": [{"ship": 2, "situation": "crossing_give_way", "range": 812.4,
                            "dcpa": 95.0, "stage": 3}]}
    snap = _snap(colreg=info)
    assert snap.colreg["encounters"][0]["situation"] == "crossing_give_way"
    with pytest.raises(TypeError):
        snap.colreg["encounters"][0]["ship"] = 1  # frozen deep copy
    assert _colreg_lines(snap.colreg) == ["TS 2: crossing give way", "  812 m, DCPA 95 m"]
    assert _colreg_lines({"encounters": []}) == ["no encounter"]


def test_missing_render_extra_names_install_command(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)  # import pygame -> ImportError
    env = ColavEnv(render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    obs, r, *_ = env.step(np.array([1.0, 0.0], np.float32))  # the core still works
    assert np.isfinite(r)
    with pytest.raises(MissingRenderExtra, match=r'pip install "colav-drl\[render\]"'):
        env.render()
    # Headless training without the extra: no render mode, no pygame needed.
    env = ColavEnv()
    env.reset(seed=0)
    env.step(np.array([1.0, 0.0], np.float32))
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
    env.close()


@pytest.fixture(scope="module")
def short_record():
    return record_episode(gym.make("colav/MovingObstacles-v0"), LOSPolicy(), seed=3,
                          max_steps=40)


def test_gif_video_from_record(tmp_path, short_record):
    from PIL import Image

    from colav.plotting.video import write_video

    out = write_video(short_record, tmp_path / "ep.gif", every=10)
    with Image.open(out) as im:
        assert im.n_frames == 5  # steps 0, 10, 20, 30, 40
        assert im.size == (600, 450)


def test_mp4_video_from_record(tmp_path, short_record):
    iio = pytest.importorskip("imageio.v3")
    pytest.importorskip("imageio_ffmpeg")
    from colav.plotting.video import write_video

    out = write_video(short_record, tmp_path / "ep.mp4", every=8)
    frame = iio.imread(out, index=0)
    assert frame.shape == FRAME_SHAPE


def test_missing_video_extra_names_install_command(tmp_path, short_record, monkeypatch):
    from colav.plotting.video import MissingVideoExtra, write_video

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(MissingVideoExtra, match=r'pip install "colav-drl\[video\]"'):
        write_video(short_record, tmp_path / "ep.mp4", every=20)


def test_replay_command_writes_video_and_figures(tmp_path, short_record):
    from colav.cli import main

    runs = tmp_path / "runs"
    short_record.save(runs / "a.npz")
    short_record.save(runs / "b.npz")
    assert main(["replay", str(runs / "a.npz"), "--video", str(tmp_path / "a.gif"),
                 "--every", "20", "--figure", str(tmp_path / "a.png")]) == 0
    assert (tmp_path / "a.gif").stat().st_size > 0 and (tmp_path / "a.png").stat().st_size > 0
    assert main(["replay", str(runs), "--figure", str(tmp_path / "f.pdf")]) == 0
    assert (tmp_path / "f_a.pdf").exists() and (tmp_path / "f_b.pdf").exists()
    with pytest.raises(SystemExit, match="mp4 or .gif"):
        main(["replay", str(runs), "--video", str(tmp_path / "x.avi")])
    with pytest.raises(SystemExit, match="no such file"):
        main(["replay", str(tmp_path / "missing.npz"), "--figure", str(tmp_path / "m.png")])
    assert EpisodeRecord.load(runs / "a.npz").n_steps == short_record.n_steps
