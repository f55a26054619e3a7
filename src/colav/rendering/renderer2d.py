r"""2-D renderer: the live window (``"human"``) and RGB frames (``"rgb_array"``).

The renderer draws a :class:`~colav.world.snapshot.WorldSnapshot` and nothing else: it never
sees the env, the world or the sensors.

Frame layout (fixed): :data:`FRAME_SHAPE` = ``(600, 800, 3)`` uint8, i.e. 600 px high and
800 px wide: a 600 x 600 px map on the left and a 200 px text panel on the right.

Map
    North is **up** and east is **right** (screen x = world y, screen y = -world x). The camera
    follows the own ship (the map is centred on it) at a fixed scale: ``view_height`` metres
    (default 3600 m, a little more than the 1.5 km sensor range each way) span the map height.
    Grid lines every 500 m show the motion; a scale bar sits bottom-left and a north arrow
    top-left. Drawn, bottom to top: land, static circles, reference path, own-ship trail,
    sensor rays (coloured by the closeness of their sector, green = free to red = touching,
    fainter where a ray has no return), the pooled distance of each sector as a thick arc,
    the closest point on the path (black dot), the look-ahead point (green diamond, or a green
    arrow at the map edge when it lies outside the view), target ships (red, with a 60 s
    velocity vector and a 2 min trail) and the own ship (blue, with a 60 s heading vector and
    its trail). Ships shorter than a few pixels are drawn enlarged
    (not to scale) so that they stay visible.

Panel
    Time, speed, heading, cross-track error, progress, the reward terms of the latest step,
    lambda, any active COLREG encounter (from ``info["colreg"]``), a bar chart of the sector
    closeness and a colour legend.

pygame is imported when a :class:`Renderer2D` is created. Without it
:class:`MissingRenderExtra` names the install command ``pip install "colav-drl[render]"``.
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from collections import deque

import numpy as np

from colav.rendering import style

FRAME_WIDTH = 800
"""Frame width [px]."""
FRAME_HEIGHT = 600
"""Frame height [px]."""
FRAME_SHAPE = (FRAME_HEIGHT, FRAME_WIDTH, 3)
"""Shape of every ``rgb_array`` frame (height, width, RGB); dtype uint8."""
MAP_SIZE = 600
"""Side of the square map area [px] (the rest of the width is the text panel)."""
INSTALL_HINT = 'pip install "colav-drl[render]"'
"""Command that installs the rendering extra (pygame and matplotlib)."""


class MissingRenderExtra(ImportError):
    """Raised when rendering is asked for but the ``[render]`` extra is not installed."""


def require_pygame():
    """Import and return pygame, or raise :class:`MissingRenderExtra` naming the install command."""
    try:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame
    except ImportError as exc:
        raise MissingRenderExtra(
            f"rendering needs pygame, which is not installed; install the render extra with: "
            f"{INSTALL_HINT}") from exc
    return pygame


def _headless() -> bool:
    return (sys.platform.startswith("linux") and not os.environ.get("DISPLAY")
            and not os.environ.get("WAYLAND_DISPLAY"))


class Renderer2D:
    """Draws snapshots into a pygame surface; shows them in a window or returns RGB frames.

    Args:
        mode: ``"human"`` (window) or ``"rgb_array"`` (frames only, no window).
        view_height: map height [m] (the map is square, so also its width).
        fps: frame rate of the window in ``"human"`` mode [1/s] (0 = no throttling).
        trail: number of own-ship positions kept for the trail [-].
        title: window caption.
    """

    def __init__(self, mode: str = "rgb_array", view_height: float = 3600.0, fps: float = 10.0,
                 trail: int = 5000, title: str = "colav"):
        if mode not in ("human", "rgb_array"):
            raise ValueError(f"mode must be 'human' or 'rgb_array', got {mode!r}")
        if not (view_height > 0 and math.isfinite(view_height)):
            raise ValueError("view_height must be positive")
        self.pg = pg = require_pygame()
        self.mode, self.fps, self.title = mode, float(fps), title
        self.view_height = float(view_height)
        self.scale = MAP_SIZE / self.view_height  # px per metre
        if not pg.font.get_init():
            pg.font.init()
        self.font = pg.font.Font(None, 19)
        self.small = pg.font.Font(None, 16)
        self.bold = pg.font.Font(None, 22)
        self.canvas = pg.Surface((FRAME_WIDTH, FRAME_HEIGHT))
        self.overlay = pg.Surface((MAP_SIZE, MAP_SIZE), pg.SRCALPHA)
        self.window = None
        self.clock = None
        self._trail: deque = deque(maxlen=int(trail))
        self._ship_trails: list[deque] = []
        self.ship_trail_s = 120.0  # target-ship trails cover the last 2 minutes [s]
        self._last_time = -math.inf
        self.closed = False

    # -- public ---------------------------------------------------------------------------------
    def render(self, snap) -> np.ndarray | None:
        """Draw ``snap``; return the frame (``"rgb_array"``) or show it in the window (None)."""
        self.draw(snap)
        if self.mode == "rgb_array":
            return self.frame()
        self._show()
        return None

    def frame(self) -> np.ndarray:
        """The current canvas as an array of shape :data:`FRAME_SHAPE`, dtype uint8."""
        arr = self.pg.surfarray.array3d(self.canvas)  # (W, H, 3)
        return np.ascontiguousarray(np.transpose(arr, (1, 0, 2)), dtype=np.uint8)

    def reset_trail(self) -> None:
        self._trail.clear()
        self._ship_trails = []

    def close(self) -> None:
        """Close the window (if any). Safe to call more than once."""
        if self.window is not None:
            self.pg.display.quit()
            self.window = None
        self.closed = True

    # -- coordinates ------------------------------------------------------------------------------
    def to_screen(self, xy, centre) -> np.ndarray:
        """World (north, east) [m] -> screen (px, py): east right, north up."""
        xy = np.asarray(xy, float)
        px = MAP_SIZE / 2 + (xy[..., 1] - centre[1]) * self.scale
        py = MAP_SIZE / 2 - (xy[..., 0] - centre[0]) * self.scale
        return np.stack([px, py], axis=-1)

    # -- drawing ----------------------------------------------------------------------------------
    def draw(self, snap) -> None:
        pg = self.pg
        if snap.time < self._last_time:  # a new episode
            self.reset_trail()
        self._last_time = snap.time
        centre = np.asarray(snap.own_pose[:2], float)
        self._trail.append(centre.copy())
        if len(self._ship_trails) != snap.n_ships:
            self._ship_trails = [deque() for _ in range(snap.n_ships)]
        for k, tr in enumerate(self._ship_trails):
            tr.append((snap.time, np.array(snap.ship_positions[k], float)))
            while tr and tr[0][0] < snap.time - self.ship_trail_s:
                tr.popleft()

        c = self.canvas
        c.fill(style.SEA)
        c.set_clip(pg.Rect(0, 0, MAP_SIZE, MAP_SIZE))
        self._grid(centre)
        self._land(snap, centre)
        self._circles(snap, centre)
        self._path(snap, centre)
        self._trails(centre)
        self._rays(snap, centre)
        self._path_points(snap, centre)
        self._ships(snap, centre)
        self._own(snap, centre)
        self._scale_bar()
        self._north_arrow()
        if snap.attribution:
            img = self.small.render(snap.attribution, True, (90, 90, 90))
            x, y = MAP_SIZE - img.get_width() - 4, MAP_SIZE - img.get_height() - 3
            pg.draw.rect(c, (255, 255, 255), pg.Rect(x - 3, y - 1, img.get_width() + 6,
                                                     img.get_height() + 2))
            c.blit(img, (x, y))
        c.set_clip(None)
        self._panel(snap)

    def _grid(self, centre) -> None:
        pg, c = self.pg, self.canvas
        step = 500.0
        half = 0.5 * self.view_height
        for n in np.arange(math.floor((centre[0] - half) / step) * step, centre[0] + half + step,
                           step):
            py = int(round(MAP_SIZE / 2 - (n - centre[0]) * self.scale))
            pg.draw.line(c, style.GRID, (0, py), (MAP_SIZE, py), 1)
        for e in np.arange(math.floor((centre[1] - half) / step) * step, centre[1] + half + step,
                           step):
            px = int(round(MAP_SIZE / 2 + (e - centre[1]) * self.scale))
            pg.draw.line(c, style.GRID, (px, 0), (px, MAP_SIZE), 1)

    def _visible(self, pts: np.ndarray, margin: float = 50.0) -> bool:
        return bool(np.any((pts[:, 0] > -margin) & (pts[:, 0] < MAP_SIZE + margin)
                           & (pts[:, 1] > -margin) & (pts[:, 1] < MAP_SIZE + margin)))

    def _poly(self, pts: np.ndarray) -> list:
        return [(float(x), float(y)) for x, y in np.clip(pts, -1e4, 1e4)]

    def _land(self, snap, centre) -> None:
        pg, c = self.pg, self.canvas
        for ring in snap.land:
            pts = self.to_screen(ring, centre)
            if len(pts) >= 3:
                pg.draw.polygon(c, style.LAND, self._poly(pts))
                pg.draw.polygon(c, style.LAND_EDGE, self._poly(pts), 1)
        for ring in snap.land_holes:
            pts = self.to_screen(ring, centre)
            if len(pts) >= 3:
                pg.draw.polygon(c, style.SEA, self._poly(pts))
                pg.draw.polygon(c, style.LAND_EDGE, self._poly(pts), 1)

    def _circles(self, snap, centre) -> None:
        pg, c = self.pg, self.canvas
        if not len(snap.circles):
            return
        pts = self.to_screen(snap.circles[:, :2], centre)
        rad = snap.circles[:, 2] * self.scale
        for (px, py), r in zip(pts, rad):
            if px + r < 0 or px - r > MAP_SIZE or py + r < 0 or py - r > MAP_SIZE:
                continue
            r = max(2, int(round(r)))
            pg.draw.circle(c, style.OBSTACLE, (int(round(px)), int(round(py))), r)
            pg.draw.circle(c, style.OBSTACLE_EDGE, (int(round(px)), int(round(py))), r, 1)

    def _path(self, snap, centre) -> None:
        if len(snap.path) < 2:
            return
        pts = self.to_screen(snap.path, centre)
        inside = ((pts[:, 0] > -200) & (pts[:, 0] < MAP_SIZE + 200)
                  & (pts[:, 1] > -200) & (pts[:, 1] < MAP_SIZE + 200))
        keep = inside | np.roll(inside, 1) | np.roll(inside, -1)
        idx = np.flatnonzero(keep)
        if len(idx) < 2:
            return
        # Draw each contiguous run of kept samples.
        breaks = np.flatnonzero(np.diff(idx) > 1)
        for run in np.split(idx, breaks + 1):
            if len(run) >= 2:
                self.pg.draw.lines(self.canvas, style.PATH, False, self._poly(pts[run]), 2)

    def _trails(self, centre) -> None:
        pg = self.pg
        for tr in self._ship_trails:
            if len(tr) >= 2:
                pts = self.to_screen(np.array([p for _, p in tr]), centre)
                if self._visible(pts):
                    pg.draw.lines(self.canvas, _blend(style.TARGET_SHIP, style.SEA, 0.7), False,
                                  self._poly(pts), 2)
        if len(self._trail) >= 2:
            pts = self.to_screen(np.array(self._trail), centre)
            pg.draw.lines(self.canvas, _blend(style.OWN_SHIP, style.SEA, 0.35), False,
                          self._poly(pts), 2)

    def _rays(self, snap, centre) -> None:
        n = len(snap.ray_distances)
        if n == 0 or snap.sensor_range <= 0:
            return
        pg, ov = self.pg, self.overlay
        ov.fill((0, 0, 0, 0))
        x, y, psi = snap.own_pose
        o = self.to_screen(np.array([x, y]), centre)
        sr = snap.sensor_range
        bearings = psi + np.asarray(snap.ray_angles, float)
        d = np.asarray(snap.ray_distances, float)
        ends = np.stack([x + d * np.cos(bearings), y + d * np.sin(bearings)], -1)
        ends = self.to_screen(ends, centre)
        has_sectors = len(snap.ray_sector) == n and len(snap.sector_closeness)
        for i in range(n):
            clo = snap.sector_closeness[snap.ray_sector[i]] if has_sectors else 1.0 - d[i] / sr
            col = style.closeness_colour(clo)
            alpha = style.RAY_ALPHA_HIT if d[i] < sr - 1e-6 else style.RAY_ALPHA_FREE
            pg.draw.line(ov, (*col, alpha), o, ends[i], 1)
            if d[i] < sr - 1e-6:
                pg.draw.circle(ov, (*col, 230), ends[i], 2)
        if has_sectors:
            step = 2 * math.pi / n
            for k, dk in enumerate(snap.sector_distance):
                rays = np.flatnonzero(snap.ray_sector == k)
                if not len(rays) or dk >= sr - 1e-6:
                    continue
                a0, a1 = snap.ray_angles[rays[0]] - step / 2, snap.ray_angles[rays[-1]] + step / 2
                th = psi + np.linspace(a0, a1, max(3, len(rays) * 2))
                arc = self.to_screen(np.stack([x + dk * np.cos(th), y + dk * np.sin(th)], -1),
                                     centre)
                col = style.closeness_colour(snap.sector_closeness[k])
                pg.draw.lines(ov, (*col, 235), False, self._poly(arc), 3)
        self.canvas.blit(ov, (0, 0))

    def _scaled(self, hull: np.ndarray, min_px: float) -> np.ndarray:
        """Hull (screen px) enlarged about its centre to at least ``min_px`` long."""
        bow = hull[3]
        stern = 0.5 * (hull[0] + hull[1])
        length = float(np.hypot(*(bow - stern)))
        centre = 0.5 * (bow + stern)
        f = max(1.0, min_px / max(length, 1e-9))
        return centre + f * (hull - centre)

    def _ships(self, snap, centre) -> None:
        pg, c = self.pg, self.canvas
        for k in range(snap.n_ships):
            hull = self.to_screen(snap.ship_hulls[k], centre)
            if not self._visible(hull):
                continue
            hull = self._scaled(hull, style.MIN_TARGET_SHIP_PX)
            p = self.to_screen(snap.ship_positions[k], centre)
            tip = self.to_screen(snap.ship_positions[k] + 60.0 * snap.ship_velocities[k], centre)
            pg.draw.line(c, style.TARGET_SHIP, p, tip, 1)
            pg.draw.polygon(c, style.TARGET_SHIP, self._poly(hull))
            pg.draw.polygon(c, _blend(style.TARGET_SHIP, (0, 0, 0), 0.6), self._poly(hull), 1)

    def _own(self, snap, centre) -> None:
        pg, c = self.pg, self.canvas
        hull = self._scaled(self.to_screen(snap.own_hull, centre), style.MIN_OWN_SHIP_PX)
        x, y, psi = snap.own_pose
        p = self.to_screen(np.array([x, y]), centre)
        speed = max(snap.speed, 0.0)
        tip = self.to_screen(np.array([x + 60.0 * speed * math.cos(psi),
                                       y + 60.0 * speed * math.sin(psi)]), centre)
        pg.draw.line(c, style.OWN_SHIP, p, tip, 2)
        pg.draw.polygon(c, (255, 255, 255), self._poly(hull), 4)  # halo over the rays
        pg.draw.polygon(c, style.OWN_SHIP, self._poly(hull))
        pg.draw.polygon(c, (0, 0, 0), self._poly(hull), 1)

    def _path_points(self, snap, centre) -> None:
        pg, c = self.pg, self.canvas
        if snap.closest_point is not None:
            p = self.to_screen(snap.closest_point, centre)
            pg.draw.circle(c, style.CLOSEST_POINT, p, 4)
            pg.draw.circle(c, (255, 255, 255), p, 4, 1)
        if snap.lookahead_point is None:
            return
        p = self.to_screen(snap.lookahead_point, centre)
        if 6 <= p[0] <= MAP_SIZE - 6 and 6 <= p[1] <= MAP_SIZE - 6:
            x, y = p
            pg.draw.polygon(c, style.LOOKAHEAD_POINT, [(x, y - 7), (x + 7, y), (x, y + 7),
                                                      (x - 7, y)])
            pg.draw.polygon(c, (0, 0, 0), [(x, y - 7), (x + 7, y), (x, y + 7), (x - 7, y)], 1)
            return
        # Off the map: an arrow at the map edge pointing towards it.
        m = MAP_SIZE / 2
        v = p - m
        f = (m - 14) / max(abs(v[0]), abs(v[1]), 1e-9)
        q = m + f * v
        u = v / max(float(np.hypot(*v)), 1e-9)
        w = np.array([-u[1], u[0]])
        tri = [tuple(q + 10 * u), tuple(q - 6 * u + 7 * w), tuple(q - 6 * u - 7 * w)]
        pg.draw.polygon(c, style.LOOKAHEAD_POINT, tri)
        pg.draw.polygon(c, (0, 0, 0), tri, 1)

    def _scale_bar(self) -> None:
        pg, c = self.pg, self.canvas
        length_m = _nice_length(0.25 * self.view_height)
        px = length_m * self.scale
        x0, y0 = 14, MAP_SIZE - 18
        pg.draw.rect(c, (255, 255, 255), pg.Rect(x0 - 6, y0 - 18, px + 12, 28))
        pg.draw.line(c, style.TEXT, (x0, y0), (x0 + px, y0), 3)
        for xx in (x0, x0 + px):
            pg.draw.line(c, style.TEXT, (xx, y0 - 5), (xx, y0 + 5), 2)
        label = f"{length_m / 1000:g} km" if length_m >= 1000 else f"{length_m:g} m"
        img = self.small.render(label, True, style.TEXT)
        c.blit(img, (x0 + px / 2 - img.get_width() / 2, y0 - 17))

    def _north_arrow(self) -> None:
        pg, c = self.pg, self.canvas
        x, y = 22, 14
        pg.draw.polygon(c, style.TEXT, [(x, y), (x + 7, y + 20), (x, y + 15), (x - 7, y + 20)])
        img = self.small.render("N", True, style.TEXT)
        c.blit(img, (x - img.get_width() / 2, y + 22))

    # -- panel ------------------------------------------------------------------------------------
    def _panel(self, snap) -> None:
        pg, c = self.pg, self.canvas
        x0 = MAP_SIZE
        pg.draw.rect(c, style.PANEL, pg.Rect(x0, 0, FRAME_WIDTH - x0, FRAME_HEIGHT))
        pg.draw.line(c, (180, 180, 180), (x0, 0), (x0, FRAME_HEIGHT), 1)
        y = 8
        y = self._text(c, "colav", x0 + 10, y, self.bold)
        y += 2
        psi_deg = math.degrees(snap.own_pose[2]) % 360.0
        rows = [("time", f"{snap.time:7.0f} s"),
                ("speed", f"{snap.speed:6.2f} m/s"),
                ("heading", f"{psi_deg:6.1f} deg"),
                ("cross-track", _signed(snap.cross_track_error, "m")),
                ("progress", "-" if math.isnan(snap.progress) else f"{100 * snap.progress:5.1f} %")]
        y = self._rows(rows, y)
        y = self._heading("reward terms", y + 6)
        terms = dict(snap.reward_terms)
        lam = terms.pop("lam", snap.lam)
        total = terms.pop("total", None)
        rows = [(k, f"{v:+8.3f}") for k, v in terms.items()]
        if total is not None:
            rows.append(("total", f"{total:+8.3f}"))
        rows.append(("lambda", "-" if lam is None or math.isnan(lam) else f"{lam:6.3f}"))
        y = self._rows(rows, y)
        y = self._heading("COLREG", y + 6)
        lines = _colreg_lines(snap.colreg)
        for text in lines[:5]:
            plain = text in ("none", "no encounter") or text.startswith((" ", "compliance"))
            col = style.TEXT if plain else style.COLREG_ALERT
            y = self._text(c, text, x0 + 12, y, self.font, col)
        y = self._heading("sector closeness", y + 6)
        y = self._closeness_bars(snap, y)
        self._legend(max(y + 8, FRAME_HEIGHT - 96))

    def _text(self, c, text, x, y, font, colour=style.TEXT) -> int:
        img = font.render(text, True, colour)
        c.blit(img, (x, y))
        return y + img.get_height() + 2

    def _heading(self, text, y) -> int:
        x0 = MAP_SIZE + 10
        img = self.small.render(text.upper(), True, (110, 110, 110))
        self.canvas.blit(img, (x0, y))
        y += img.get_height() + 1
        self.pg.draw.line(self.canvas, (200, 200, 200), (x0, y), (FRAME_WIDTH - 10, y), 1)
        return y + 3

    def _rows(self, rows, y) -> int:
        for label, value in rows:
            img = self.font.render(label, True, style.TEXT)
            self.canvas.blit(img, (MAP_SIZE + 12, y))
            val = self.font.render(value.strip(), True, style.TEXT)
            self.canvas.blit(val, (FRAME_WIDTH - 12 - val.get_width(), y))
            y += img.get_height() + 2
        return y

    def _closeness_bars(self, snap, y) -> int:
        pg, c = self.pg, self.canvas
        cl = np.asarray(snap.sector_closeness, float)
        x0, w, h = MAP_SIZE + 12, FRAME_WIDTH - MAP_SIZE - 24, 40
        pg.draw.rect(c, (245, 245, 245), pg.Rect(x0, y, w, h))
        if len(cl):
            bw = w / len(cl)
            for k, v in enumerate(cl):
                bh = max(1.0, v * h)
                pg.draw.rect(c, style.closeness_colour(v),
                             pg.Rect(x0 + k * bw + 1, y + h - bh, bw - 2, bh))
        pg.draw.rect(c, (160, 160, 160), pg.Rect(x0, y, w, h), 1)
        lab = self.small.render("port      bow      stbd", True, (110, 110, 110))
        c.blit(lab, (x0 + w / 2 - lab.get_width() / 2, y + h + 2))
        return y + h + 4 + lab.get_height()

    def _legend(self, y) -> None:
        pg, c = self.pg, self.canvas
        x0 = MAP_SIZE + 12
        items = [("own ship", style.OWN_SHIP, "box"), ("target ship", style.TARGET_SHIP, "box"),
                 ("path", style.PATH, "line"), ("closest point", style.CLOSEST_POINT, "dot"),
                 ("look-ahead point", style.LOOKAHEAD_POINT, "diamond")]
        for label, col, kind in items:
            cy = y + 7
            if kind == "box":
                pg.draw.rect(c, col, pg.Rect(x0, cy - 5, 16, 10))
            elif kind == "line":
                pg.draw.line(c, col, (x0, cy), (x0 + 16, cy), 2)
            elif kind == "dot":
                pg.draw.circle(c, col, (x0 + 8, cy), 4)
            else:
                pg.draw.polygon(c, col, [(x0 + 8, cy - 6), (x0 + 14, cy), (x0 + 8, cy + 6),
                                         (x0 + 2, cy)])
            img = self.small.render(label, True, style.TEXT)
            c.blit(img, (x0 + 24, cy - img.get_height() / 2))
            y += 18

    def _show(self) -> None:
        pg = self.pg
        if self.window is None:
            if _headless() and "SDL_VIDEODRIVER" not in os.environ:
                warnings.warn("no display found: the 'human' window uses SDL's dummy video "
                              "driver (nothing is shown); use render_mode='rgb_array' headless",
                              stacklevel=3)
                os.environ["SDL_VIDEODRIVER"] = "dummy"
            pg.display.init()
            pg.display.set_caption(self.title)
            self.window = pg.display.set_mode((FRAME_WIDTH, FRAME_HEIGHT))
            self.clock = pg.time.Clock()
        for event in pg.event.get():
            if event.type == pg.QUIT:
                self.close()
                return
        self.window.blit(self.canvas, (0, 0))
        pg.display.flip()
        if self.fps > 0:
            self.clock.tick(self.fps)


# -- helpers ----------------------------------------------------------------------------------
def _blend(a, b, w: float):
    """``a`` mixed with ``b``: w = 0 gives a, 1 gives b."""
    return tuple(int(round(a[i] + w * (b[i] - a[i]))) for i in range(3))


def _nice_length(target: float) -> float:
    """The largest 1/2/5 x 10^k not above ``target``."""
    exp = 10 ** math.floor(math.log10(target))
    for m in (5, 2, 1):
        if m * exp <= target:
            return m * exp
    return exp


def _signed(v: float, unit: str) -> str:
    return "-" if v is None or math.isnan(v) else f"{v:+8.1f} {unit}"


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    if isinstance(v, list | tuple):
        return f"[{len(v)}]" if len(v) > 3 else ", ".join(_short(x) for x in v)
    return str(v)


def _colreg_lines(colreg) -> list[str]:
    """Short lines describing ``info["colreg"]``.

    Understands ``{"encounters": [{"ship", "situation", "range", "dcpa", ...}, ...],
    "compliance": ...}`` (:class:`colav.envs.colreg_wrapper.ColregInfoWrapper`); any other
    mapping is listed as ``key: value`` lines. ``["none"]`` when there is nothing to show.
    """
    if not colreg:
        return ["none"]
    if "encounters" in colreg:
        encs = [e for e in (colreg.get("encounters") or ()) if hasattr(e, "get")]
        encs = [e for e in encs if e.get("situation") not in (None, "none")] or encs
        lines = []
        for e in sorted(encs, key=lambda e: e.get("range", math.inf))[:2]:
            sit = str(e.get("situation", "?")).replace("_", " ")
            lines.append(f"TS {e.get('ship', '?')}: {sit}")
            extra = []
            if e.get("range") is not None:
                extra.append(f"{e['range']:.0f} m")
            if e.get("dcpa") is not None and math.isfinite(e["dcpa"]):
                extra.append(f"DCPA {e['dcpa']:.0f} m")
            if extra:
                lines.append("  " + ", ".join(extra))
        comp = colreg.get("compliance")
        if isinstance(comp, float) and math.isfinite(comp):
            lines.append(f"compliance {100 * comp:.0f} %")
        return [ln[:26] for ln in lines] or ["no encounter"]
    lines = []
    main = next((colreg[k] for k in ("encounter", "situation", "class", "type")
                 if k in colreg and colreg[k]), None)
    if main is not None:
        lines.append(str(main))
    for k, v in colreg.items():
        if v is main or v is None:
            continue
        if hasattr(v, "items"):
            inner = ", ".join(f"{a}={_short(b)}" for a, b in list(v.items())[:2])
            lines.append(f"{k}: {inner}")
        else:
            lines.append(f"{k}: {_short(v)}")
    return [ln if len(ln) <= 26 else ln[:25] + "." for ln in lines] or ["none"]
