r"""The batched simulation core: N env members stepped with one set of array calls.

:class:`BatchSim` holds the state of ``n`` members of one env configuration (scenario, reward
design, :class:`~colav.envs.colav_env.EnvConfig`) in arrays and advances all of them at once:

1. **dynamics**: :meth:`colav.dynamics.cybership2.VesselModel.step_matrix` on the state matrix
   (x, y, psi, u, v, r) of all members (compiled where that gives numpy's bits; with one
   member, :meth:`~colav.dynamics.cybership2.VesselModel.step_arrays` on floats: the same
   arithmetic);
2. **traffic**: constant-velocity target ships ``p0 + v0 t`` for all members in one expression;
   ships with their own behaviour (timed tracks, reactive COLREG ships) are advanced by their
   :class:`~colav.world.obstacles.TargetShips` object and copied in;
3. **guidance**: :func:`colav.guidance.batch.project` on padded path tables;
4. **sensing** (:meth:`BatchSim.sense`): the members' target-ship hull edges within range and
   facing land edges, then :func:`colav.sensing.pipeline.sense_batch` (one ray expansion over
   all members' circles, ship hulls and land edges; pooling and sector velocities);
5. **collision**: exact hull tests on candidate (member, obstacle) pairs only; land uses a
   per-member clearance (the exact distance to the nearest edge at the last check, from a local
   STRtree query): no test is needed until the ship has moved that far, minus its hull radius;
6. **reward** (:meth:`colav.rewards.base.RewardDesign.terms_batch`) and **observation**.

Every member's result depends only on its own state: the reductions are per member and in the
member's own order, so member ``i`` of a batch equals the same member stepped alone
(:class:`~colav.envs.colav_env.ColavEnv` is this core with one member). The tests check it bit
for bit for every registered scenario.

The sensing step (:meth:`BatchSim.sense`) is the only gather of what the sensor sees, the
replay's included: :meth:`BatchSim.for_sensing` makes a core without scenario, reward or
dynamics whose members are set to a pose, circles, land and target ships frozen at a recorded
state (:meth:`~BatchSim.set_pose`, :meth:`~BatchSim.set_circles`, :meth:`~BatchSim.set_land`,
:meth:`~BatchSim.set_ships`) and read with :meth:`~BatchSim.reading`;
:func:`colav.sensing.pipeline.sense` and :func:`colav.plotting.video.record_sensing` (every
video frame) sense that way.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from colav import kernels
from colav.dynamics.cybership2 import VesselState
from colav.geometry import ship_outline
from colav.guidance.batch import NavArrays, PathTables, project
from colav.guidance.path_following import NavFeatures
from colav.rewards.base import BatchTransition, Transition
from colav.sensing.pipeline import make_pooler, sector_features_batch, sense_batch
from colav.sensing.rangefinder import ray_angles
from colav.world.obstacles import StaticCircles, TargetShips

_NEXT = np.array([1, 2, 3, 4, 0])
"""Successor of each of the 5 hull vertices (colav.geometry.ship_outline)."""
LAND_QUERY_MARGIN = 250.0
"""Extra half-size of a member's cached land-edge query for sensing [m] (refreshed after about
25 steps at 10 m/s)."""
LAND_CLEARANCE_BOX = 200.0
"""Half-size beyond the hull radius of the local land query of the collision test [m]."""


def _grow(arr: np.ndarray, axis1: int, fill=0) -> np.ndarray:
    shape = list(arr.shape)
    shape[1] = axis1
    out = np.full(shape, fill, dtype=arr.dtype)
    out[:, :arr.shape[1]] = arr
    return out


class Evaluation:
    """What one pipeline evaluation produced for the members ``m`` (rows in that order)."""

    __slots__ = ("m", "nav", "sensing", "terms", "collision", "reached", "obs")

    def __init__(self, m, nav, sensing, terms, collision, reached, obs):
        self.m, self.nav, self.sensing, self.terms = m, nav, sensing, terms
        self.collision, self.reached, self.obs = collision, reached, obs


class BatchSim:
    """State and pipeline of ``n`` members of one env configuration.

    Args:
        n: number of members.
        scenario: the scenario object (``build(rng, config) -> World``), shared by the members.
        reward_fn: the reward design.
        config: the resolved :class:`~colav.envs.colav_env.EnvConfig`.
        model: the own-ship :class:`~colav.dynamics.cybership2.VesselModel`.
        pooler: the :class:`~colav.sensing.sectors.SectorPooler` of ``config.sensor``.
        bounds: (low, high) float64 arrays of the observation box.
        sensor: the :class:`~colav.sensing.rangefinder.SensorConfig` (default
            ``config.sensor``). A sensing-only core (:meth:`for_sensing`) has a sensor and a
            pooler and None for scenario, reward_fn, config, model and bounds.
    """

    def __init__(self, n: int, scenario, reward_fn, config, model, pooler, bounds, *,
                 sensor=None):
        self.n = int(n)
        self.scenario, self.reward_fn, self.config = scenario, reward_fn, config
        self.model, self.pooler = model, pooler
        self.sensor = config.sensor if sensor is None else sensor
        self.ray_angles = ray_angles(self.sensor.n_rays)
        self._low, self._high = bounds if bounds is not None else (np.zeros(0), np.zeros(0))
        self.n_features = len(self._low)
        n = self.n
        self.all = np.arange(n)
        self.worlds: list = [None] * n
        self.X = np.zeros((6, n))
        self.time = np.zeros(n)
        self.steps = np.zeros(n, np.int64)
        self.s = np.zeros(n)
        self.fresh = np.ones(n, bool)
        self.paths = PathTables(n)
        self.hull_length = np.zeros(n)
        self.hull_radius = np.zeros(n)
        self.outline = np.zeros((n, 5, 2))
        # static circles (padded, valid mask) and their flat view (rebuilt after resets)
        self.cc = np.zeros((n, 0, 2))
        self.cr = np.zeros((n, 0))
        self.cvalid = np.zeros((n, 0), bool)
        self._circles_flat = None
        # target ships (padded; constant-velocity members computed here, others copied in)
        self.p0 = np.zeros((n, 0, 2))
        self.v0 = np.zeros((n, 0, 2))
        self.rot = np.zeros((n, 0, 5, 2))
        self.rad = np.zeros((n, 0))
        self.svalid = np.zeros((n, 0), bool)
        self.nships = np.zeros(n, np.intp)
        self.obj_ships = np.zeros(n, bool)
        self.held = np.zeros(n, bool)
        """Members whose ship rows the caller sets every step (:meth:`hold_ship_rows`)."""
        self.pos = np.zeros((n, 0, 2))
        self.vel = np.zeros((n, 0, 2))
        self.verts = np.zeros((n, 0, 5, 2))
        # land: per-member polygons, sensing-edge cache and collision clearance
        self.land = [None] * n
        self.has_land = np.zeros(n, bool)
        self._land_cache = [None] * n          # (x, y, half, a, b)
        self._land_key = np.tile([0.0, 0.0, -1.0], (n, 1))
        self._land_idx = np.zeros((n, 0), np.int64)  # cached edge indices, padded
        self._land_cnt = np.zeros(n, np.int64)
        self._clear_xy = np.zeros((n, 2))
        self._clear_r = np.full(n, -np.inf)
        self.last: Evaluation | None = None
        self._obs_scales = None  # (U_max, r scale, cte scale, range, velocity scale)
        self.speed_ref = None if config is None or not getattr(config, "speed_reference", False) \
            else np.full(n, float(config.u_max))
        """Each member's reference speed U_ref [m/s] (``EnvConfig.speed_reference``; None when
        off): its World's ``speed_reference`` where the scenario set one, else ``u_max``."""
        self._n_thesis = self.n_features - (self.speed_ref is not None)
        self._packed: list = [[None] * 5 for _ in range(n)]
        self._tracks = _Tracks(n)

    @classmethod
    def for_sensing(cls, sensor, pooler=None, n: int = 1) -> BatchSim:
        """A sensing-only core of ``n`` members (no scenario, reward, dynamics or observation):
        set each member with :meth:`set_pose`, :meth:`set_circles`, :meth:`set_land` and
        :meth:`set_ships`, then read it with :meth:`reading` (or :meth:`sense`). ``pooler``
        defaults to :func:`colav.sensing.pipeline.make_pooler` of ``sensor``."""
        return cls(n, None, None, None, None, make_pooler(sensor) if pooler is None else pooler,
                   None, sensor=sensor)

    # -- members --------------------------------------------------------------------------------
    def reset_member(self, i: int, rng: np.random.Generator) -> None:
        """Build a new episode for member ``i`` from its RNG ``rng`` (the scenario's draws)."""
        w = self.scenario.build(rng, self.config)
        self.load_world(i, w)

    def load_world(self, i: int, w) -> None:
        """Make ``w`` (a :class:`~colav.world.world.World` at its start) member ``i``'s world."""
        self.worlds[i] = w
        if self.speed_ref is not None:
            u_ref = getattr(w, "speed_reference", None)
            self.speed_ref[i] = self.config.u_max if u_ref is None else float(u_ref)
        self.time[i] = w.time
        self.steps[i] = 0
        self.fresh[i] = True
        self._packed[i] = [None] * 5
        self.refresh(i)

    def refresh(self, i: int) -> None:
        """Re-read the parts of member ``i``'s World that were replaced since they were packed
        (``world.own``, ``path``, ``circles``, ``ships`` or ``polygons`` set to a new object, as
        tests and interactive users do); identity checks only, so it costs nothing otherwise."""
        w, p = self.worlds[i], self._packed[i]
        if w.own is not p[0]:
            o = w.own
            self.X[:, i] = (o.x, o.y, o.psi, o.u, o.v, o.r)
            p[0] = o
        if w.path is not p[1]:
            self.paths.set(i, w.path)
            self.hull_length[i] = w.hull_length
            self.outline[i] = ship_outline(w.hull_length, w.hull_beam)
            self.hull_radius[i] = float(np.max(np.hypot(self.outline[i, :, 0],
                                                        self.outline[i, :, 1])))
            p[1] = w.path
        if w.circles is not p[2]:
            self._pack_circles(i, w.circles)
            p[2] = w.circles
        if w.ships is not p[3]:
            self._pack_ships(i, w)
            p[3] = w.ships
        if w.polygons is not p[4]:
            self._pack_land(i, w.polygons)
            p[4] = w.polygons

    def set_pose(self, i: int, x: float, y: float, psi: float) -> None:
        """Put member ``i``'s own ship at (x, y) with heading ``psi`` (sensing-only use)."""
        self.X[:3, i] = (x, y, psi)

    def set_circles(self, i: int, circles) -> None:
        """Member ``i``'s static circles (:class:`~colav.world.obstacles.StaticCircles`, or
        None for none)."""
        self._pack_circles(i, StaticCircles.empty() if circles is None else circles)

    def set_land(self, i: int, polygons) -> None:
        """Member ``i``'s land (:class:`~colav.world.obstacles.StaticPolygons`, or None)."""
        self._pack_land(i, () if polygons is None else polygons)

    def set_ships(self, i: int, ships) -> None:
        """Member ``i``'s target ships frozen at their current state (positions, velocities,
        hulls and radii copied from ``ships``, e.g. a
        :meth:`~colav.world.obstacles.TargetShips.at_state` object; None for none). They are
        held like ships with their own behaviour, so no traffic update overwrites them, and
        they are never moved in time (``at_state`` ships have no constant velocity)."""
        k = 0 if ships is None else len(ships)
        self._ship_rows(i, k, True)
        if k:
            self.rad[i, :k] = ships.radius
            self._copy_ships(i, ships)

    def hold_ship_rows(self, pos: np.ndarray, vel: np.ndarray, verts: np.ndarray,
                       radius: np.ndarray | None = None) -> None:
        """Every member's target-ship rows from arrays in one call: positions ``(n, k, 2)``,
        velocities over ground ``(n, k, 2)`` and hull vertices ``(n, k, 5, 2)`` (row ``j`` of
        member ``i`` is its ``j``-th target ship). With ``radius`` ``(n, k)`` (the bounding
        radii; give it when the layout is new, e.g. after loading the members' worlds) the
        members get exactly ``k`` ships each, held like :meth:`set_ships`' ships, and
        :meth:`advance` no longer copies them from the members' worlds: the caller sets them
        again after every :meth:`advance` (what :mod:`colav.multi` does, its vessels being each
        other's target ships). A later :meth:`load_world` of a member releases it."""
        k = pos.shape[1]
        if radius is not None:
            for i in range(self.n):
                self._ship_rows(i, k, True)
            self.rad[:, :k] = radius
            self.held[:] = True
        self.pos[:, :k], self.vel[:, :k], self.verts[:, :k] = pos, vel, verts

    def _pack_circles(self, i: int, c) -> None:
        k = len(c)
        if k > self.cc.shape[1]:
            self.cc, self.cr = _grow(self.cc, k), _grow(self.cr, k)
            self.cvalid = _grow(self.cvalid, k, False)
        self.cvalid[i] = False
        self.cc[i, :k], self.cr[i, :k], self.cvalid[i, :k] = c.centers, c.radii, True
        self._circles_flat = None

    def _pack_land(self, i: int, poly) -> None:
        self.land[i] = poly if len(poly) else None
        self.has_land[i] = bool(len(poly))
        self._land_cache[i] = None
        self._land_key[i] = (0.0, 0.0, -1.0)
        self._land_cnt[i] = 0
        self._clear_r[i] = -np.inf

    def _ship_rows(self, i: int, k: int, obj: bool) -> None:
        """Make room for ``k`` ships in member ``i``'s rows (ships with their own behaviour,
        copied in, if ``obj``; no timed tracks)."""
        if k > self.p0.shape[1]:
            for name in ("p0", "v0", "rot", "pos", "vel", "verts"):
                setattr(self, name, _grow(getattr(self, name), k))
            self.rad = _grow(self.rad, k)
            self.svalid = _grow(self.svalid, k, False)
        self.svalid[i] = False
        self.svalid[i, :k] = True
        self.nships[i] = k
        self.obj_ships[i] = obj
        self.held[i] = False
        self._tracks.clear(i)

    def _pack_ships(self, i: int, w) -> None:
        s = w.ships
        k = len(s)
        self._ship_rows(i, k, bool(k) and type(s) is not TargetShips)
        if k:
            self.rad[i, :k] = s.radius
            if self.obj_ships[i]:
                s.set_time(float(self.time[i]))
                self._copy_ships(i, s)
            else:
                self.p0[i, :k], self.v0[i, :k] = s.p0, s.v0
                c_, s_ = np.cos(s.course0)[:, None], np.sin(s.course0)[:, None]
                bx, by = s._body[..., 0], s._body[..., 1]
                self.rot[i, :k] = np.stack([c_ * bx - s_ * by, s_ * bx + c_ * by], -1)
                if s._tk.size:
                    self._tracks.load(i, s, float(self.time[i]))

    def _copy_ships(self, i: int, s) -> None:
        k = len(s)
        self.pos[i, :k], self.vel[i, :k], self.verts[i, :k] = s.position, s.velocity, s.vertices

    def world(self, i: int):
        """Member ``i``'s :class:`~colav.world.world.World`, brought up to date (own ship, time,
        target ships): the core keeps its state in arrays and writes it back only when asked."""
        w = self.worlds[i]
        if w is None:
            return None
        w.own = self._packed[i][0] = self.state(i)
        if w.time != self.time[i]:
            w.time = float(self.time[i])
            if not self.obj_ships[i]:
                w.ships.set_time(w.time)
        return w

    def state(self, i: int) -> VesselState:
        return VesselState(*(float(v) for v in self.X[:, i]))

    # -- stepping -------------------------------------------------------------------------------
    def advance(self, action: np.ndarray) -> np.ndarray:
        """Dynamics and traffic of one env step for every member; returns the previous state
        ``(6, n)``. ``action`` is ``(n, 2)`` float64 (validated by the caller)."""
        cfg = self.config
        prev = self.X.copy()
        if self.n == 1:  # floats: the same arithmetic, without numpy's per-call cost
            y = self.model.step_arrays(tuple(float(v) for v in self.X[:, 0]),
                                       float(action[0, 0]), float(action[0, 1]), cfg.step_dt)
            new = np.array(y, float)[:, None]
        else:  # compiled where it gives numpy's bits (VesselModel.step_matrix)
            new = self.model.step_matrix(self.X, action[:, 0], action[:, 1], cfg.step_dt)
        self.X = new
        self.time += cfg.step_dt
        self.steps += 1
        for i in np.flatnonzero(self.obj_ships & ~self.held):
            w = self.worlds[i]
            w.own = self._packed[i][0] = self.state(i)
            w.time = float(self.time[i])
            w.ships.set_time(w.time)
            self._copy_ships(i, w.ships)
        return prev

    def evaluate(self, m: np.ndarray, prev: np.ndarray, action: np.ndarray) -> Evaluation:
        """Guidance, sensing, collision, reward and observation of the members ``m`` (sorted
        indices) after a step from ``prev`` (``(6, n)``) with ``action`` (``(n, 2)``)."""
        cfg, sc = self.config, self.sensor
        X = self.X.take(m, axis=1)  # C order: its rows are contiguous (one kernel signature)
        x, y, psi = X[0], X[1], X[2]
        # guidance (global search right after a reset)
        fresh = self.fresh[m]
        if not fresh.any():
            nav = project(self.paths, m, x, y, psi, self.s[m], cfg.lookahead,
                          cfg.projection_window)
        else:
            navs = []
            for sel, s_prev in ((~fresh, True), (fresh, None)):
                if not sel.any():
                    continue
                rows = m[sel]
                navs.append((sel, project(self.paths, rows, x[sel], y[sel], psi[sel],
                                          None if s_prev is None else self.s[rows],
                                          cfg.lookahead, cfg.projection_window)))
            nav = _merge_nav(navs, len(m))
            self.fresh[m] = False
        self.s[m] = nav.s
        # traffic of the constant-velocity members
        t = self.time[m]
        if self.p0.shape[1]:
            const = ~self.obj_ships[m]
            if const.all() and len(m) == self.n:  # every member: in place, no gathers
                np.multiply(self.v0, t[:, None, None], out=self.pos)
                self.pos += self.p0
                self.vel[...] = self.v0
                np.add(self.rot, self.pos[:, :, None, :], out=self.verts)
                if self._tracks.any:
                    self._tracks.apply(self, m, t)
            elif const.any():
                mc = m[const]
                pos = self.p0[mc] + self.v0[mc] * t[const][:, None, None]
                self.pos[mc] = pos
                self.vel[mc] = self.v0[mc]
                self.verts[mc] = self.rot[mc] + pos[:, :, None, :]
                if self._tracks.any:
                    self._tracks.apply(self, mc, self.time[mc])
            valid = self.svalid[m]
        else:
            valid = None
        sensing, circles, ship_cand = self.sense(m, x, y, psi)
        collision = self.collide(m, X, circles, ship_cand)
        # reward and observation
        st = X.T
        ship_off = np.zeros(len(m) + 1, np.intp)
        np.cumsum(self.nships[m], out=ship_off[1:])
        if valid is not None:  # pos[valid] (C order), by np.compress: a third of its cost
            vf = valid.reshape(-1)
            pos, vel = (self.pos, self.vel) if len(m) == self.n else (self.pos[m], self.vel[m])
            ship_pos = np.compress(vf, pos.reshape(-1, 2), axis=0)
            ship_vel = np.compress(vf, vel.reshape(-1, 2), axis=0)
        else:
            ship_pos = ship_vel = np.zeros((0, 2))
        act = action[m]

        def member_transition(j: int) -> Transition:
            i = int(m[j])
            return Transition(VesselState(*(float(v) for v in prev[:, i])), act[j],
                              self.state(i), _nav_row(nav, j), sensing.scan.member(j),
                              sensing.sector_distance[j], sensing.sector_velocity[j],
                              self.world(i), bool(collision[j]), self.ray_angles, sc.range)

        bt = BatchTransition(prev[:, m].T, act, st, nav.heading_error, nav.cross_track_error,
                             sensing.scan, sensing.sector_distance, sensing.sector_velocity,
                             ship_pos, ship_vel, ship_off, collision, self.ray_angles, sc.range,
                             self.hull_length[m], member_transition,
                             None if self.speed_ref is None else self.speed_ref[m])
        terms = self.reward_fn.terms_batch(bt)
        reached = nav.goal_distance <= cfg.goal_radius
        k = self._n_thesis  # the thesis features; the speed reference (if on) follows them
        if kernels.ENABLED and len(m) > 1:
            # one compiled pass, the same bits as the numpy lines below (not for one member:
            # the single env's start compiles nothing more)
            if self._obs_scales is None:
                self._obs_scales = np.array([cfg.u_max, cfg.yaw_rate_scale, cfg.cte_scale,
                                             sc.range, sc.velocity_scale], float)
            obs = kernels.observation(X, nav, sensing.sector_distance, sensing.sector_velocity,
                                      terms.lam, self._obs_scales, self._low[:k],
                                      self._high[:k])
            if self.speed_ref is not None:
                ref = np.clip(self.speed_ref[m] / cfg.u_max, self._low[k], self._high[k])
                obs = np.concatenate([obs, ref.astype(np.float32)[:, None]], axis=1)
            ev = Evaluation(m, nav, sensing, terms, collision, reached, obs)
            self.last = ev
            return ev
        obs = np.empty((len(m), self.n_features))
        obs[:, 0] = X[3] / cfg.u_max
        obs[:, 1] = X[4] / cfg.u_max
        obs[:, 2] = X[5] / cfg.yaw_rate_scale
        obs[:, 3] = nav.cross_track_error / cfg.cte_scale
        obs[:, 4] = nav.heading_error / math.pi
        obs[:, 5] = nav.lookahead_heading_error / math.pi
        obs[:, 6:k - 1] = sector_features_batch(sensing, sc, clip=False)
        obs[:, k - 1] = terms.lam
        if self.speed_ref is not None:
            obs[:, k] = self.speed_ref[m] / cfg.u_max
        np.clip(obs, self._low, self._high, out=obs)
        ev = Evaluation(m, nav, sensing, terms, collision, reached, obs.astype(np.float32))
        self.last = ev
        return ev

    def sense(self, m: np.ndarray, x: np.ndarray, y: np.ndarray, psi: np.ndarray):
        """The sensor readings of the members ``m`` (sorted indices) at the own poses ``x, y,
        psi`` (their rows of ``X``, contiguous): the target-ship hull edges within sensor range
        (bounding-circle culling), the land edges facing each member (:meth:`_land_segments`)
        and the static circles, through :func:`colav.sensing.pipeline.sense_batch`.

        Returns ``(sensing, circles, ship_cand)``: the
        :class:`~colav.sensing.pipeline.BatchSensing`, the flat circles ``(centers, radii,
        row)`` (or None) and the ``(row, ship)`` pairs near enough for the hull collision test
        (or None without ships). The one gather of what the sensor sees: the env, the vector
        env and the replay (:meth:`reading`) all sense through it."""
        sc = self.sensor
        segs = []
        ship_cand = None
        if self.p0.shape[1]:
            if kernels.ENABLED:
                edges, ship_cand = kernels.ship_edges(self.pos, self.vel, self.verts,
                                                      self.svalid, self.rad, self.nships, m,
                                                      x, y, sc.range, self.hull_radius[m])
                if len(edges[4]):
                    segs.append(edges)
            else:
                valid = self.svalid[m]
                pos, vel, verts = self.pos[m], self.vel[m], self.verts[m]
                d_ship = np.hypot(pos[..., 0] - x[:, None], pos[..., 1] - y[:, None])
                seen = valid & (d_ship - self.rad[m] < sc.range)
                mi, si = np.nonzero(seen)
                if mi.size:
                    v = verts[mi, si]
                    segs.append((v.reshape(-1, 2), v[:, _NEXT].reshape(-1, 2),
                                 np.repeat(vel[mi, si], 5, axis=0), np.repeat(si, 5),
                                 np.repeat(mi, 5)))
                ship_cand = np.argwhere(valid & (d_ship < self.rad[m]
                                                 + self.hull_radius[m][:, None]))
        land = self._land_segments(m, x, y)
        if land is not None:
            segs.append(land)
        if not segs:
            segments = None
        elif len(segs) == 1:
            segments = segs[0]
        else:
            segments = tuple(np.concatenate([a[k] for a in segs]) for k in range(5))
        circles = self._circles(m)
        sensing = sense_batch(sc, self.pooler, x, y, psi, circles=circles, segments=segments)
        return sensing, circles, ship_cand

    def reading(self, i: int):
        """Member ``i``'s :class:`~colav.sensing.pipeline.Sensing` at its current pose, through
        :meth:`sense` (the sensing-only use, :meth:`for_sensing`)."""
        m = np.array([i], np.intp)
        X = self.X.take(m, axis=1)
        return self.sense(m, X[0], X[1], X[2])[0].member(0)

    def collide(self, m: np.ndarray, X: np.ndarray, circles, ship_cand) -> np.ndarray:
        """Whether each member of ``m`` (own states ``X`` ``(6, len(m))``) has its hull on an
        obstacle: exact hull tests on the candidates of :meth:`sense` (``circles`` and
        ``ship_cand`` are its outputs; land through :meth:`_land_collision`, which needs the
        edge cache that :meth:`sense` keeps). The one collision test of the env, the vector env
        and :meth:`colav.world.world.World.collision`."""
        x, y = X[0], X[1]
        hull = None  # the own hulls, built when a candidate needs them (member by member)
        collision = np.zeros(len(m), bool)
        if circles is not None:
            cc, cr, cm = circles
            d = np.hypot(cc[:, 0] - x[cm], cc[:, 1] - y[cm])
            cand = np.flatnonzero(d < cr + self.hull_radius[m][cm])
            if cand.size:
                hull = self._hulls(m, X)
                hit = _circle_hull_overlap(cc[cand], cr[cand], hull[cm[cand]])
                collision[cm[cand][hit]] = True
        if ship_cand is not None and len(ship_cand):
            if hull is None:
                hull = self._hulls(m, X)
            mi, si = ship_cand[:, 0], ship_cand[:, 1]
            hit = shapely.intersects(shapely.polygons(hull[mi]),
                                     shapely.polygons(self.verts[m[mi], si]))
            collision[mi[hit]] = True
        if self.has_land[m].any():
            self._land_collision(m, x, y, self._hulls(m, X) if hull is None else hull,
                                 collision)
        return collision

    @classmethod
    def of_world(cls, world, sensor=None) -> BatchSim:
        """A sensing-only one-member core holding ``world`` as it is now (own pose and hull,
        circles, land, target ships frozen at their current state): what
        :meth:`~colav.world.world.World.collision` and
        :meth:`~colav.world.world.World.min_obstacle_distance` evaluate."""
        from colav.sensing.rangefinder import SensorConfig

        sim = cls.for_sensing(sensor or SensorConfig())
        o = world.own
        sim.set_pose(0, o.x, o.y, o.psi)
        sim.outline[0] = ship_outline(world.hull_length, world.hull_beam)
        sim.hull_radius[0] = float(np.max(np.hypot(sim.outline[0, :, 0], sim.outline[0, :, 1])))
        sim.hull_length[0] = world.hull_length
        sim.set_circles(0, world.circles)
        sim.set_land(0, world.polygons)
        sim.set_ships(0, world.ships if len(world.ships) else None)
        return sim

    def collision_now(self, i: int = 0) -> bool:
        """Whether member ``i``'s hull is on an obstacle at its current pose (:meth:`collide`
        after :meth:`sense`)."""
        m = np.array([i], np.intp)
        X = self.X.take(m, axis=1)
        _, circles, ship_cand = self.sense(m, X[0], X[1], X[2])
        return bool(self.collide(m, X, circles, ship_cand)[0])

    def min_obstacle_distance(self, rows) -> np.ndarray:
        """Distance [m] from each member's own-ship centre to the nearest obstacle boundary
        (inf if none): :meth:`colav.world.world.World.min_obstacle_distance` for the members
        ``rows`` at their last evaluated state, circles and ship hulls in one array pass."""
        rows = np.asarray(rows, np.intp)
        x, y = self.X[0, rows], self.X[1, rows]
        best = np.full(len(rows), np.inf)
        if self.cvalid.shape[1]:
            cc = self.cc[rows]
            d = np.hypot(cc[..., 0] - x[:, None], cc[..., 1] - y[:, None]) - self.cr[rows]
            best = np.minimum(best, np.where(self.cvalid[rows], d, np.inf).min(axis=1))
        if self.p0.shape[1]:
            a = self.verts[rows]
            b = a[:, :, _NEXT]
            ex, ey = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
            px, py = x[:, None, None] - a[..., 0], y[:, None, None] - a[..., 1]
            den = np.maximum(ex * ex + ey * ey, 1e-12)
            w = np.clip((px * ex + py * ey) / den, 0.0, 1.0)
            d = np.hypot(px - w * ex, py - w * ey)
            d = np.where(self.svalid[rows][:, :, None], d, np.inf)
            best = np.minimum(best, d.min(axis=(1, 2)))
        for j in np.flatnonzero(self.has_land[rows]):
            poly = self.land[rows[j]]
            idx = poly.edges_near(x[j], y[j], 5000.0)
            if idx.size:
                best[j] = min(best[j], float(np.min(_point_segment_distance(
                    x[j], y[j], poly.a[idx], poly.b[idx]))))
        return np.maximum(best, 0.0)

    # -- internals ------------------------------------------------------------------------------
    def _circles(self, m):
        if not self.cvalid.shape[1]:
            return None
        if len(m) == self.n:
            if self._circles_flat is None:
                mi, ci = np.nonzero(self.cvalid)
                self._circles_flat = (self.cc[mi, ci], self.cr[mi, ci], mi)
            out = self._circles_flat
        else:
            mi, ci = np.nonzero(self.cvalid[m])
            out = (self.cc[m][mi, ci], self.cr[m][mi, ci], mi)
        return out if len(out[2]) else None

    def _hulls(self, m, X) -> np.ndarray:
        c, s = np.cos(X[2])[:, None], np.sin(X[2])[:, None]
        o = self.outline[m]
        hull = np.empty_like(o)
        hull[..., 0] = c * o[..., 0] - s * o[..., 1] + X[0][:, None]
        hull[..., 1] = s * o[..., 0] + c * o[..., 1] + X[1][:, None]
        return hull

    def _land_segments(self, m, x, y):
        """Facing land edges within sensor range (plus the cache margin) of every member."""
        hl = self.has_land[m]
        if not hl.any():
            return None
        r = self.sensor.range
        key = self._land_key[m]
        stale = hl & ((np.abs(x - key[:, 0]) + r > key[:, 2]) |
                      (np.abs(y - key[:, 1]) + r > key[:, 2]))
        for j in np.flatnonzero(stale):
            i = m[j]
            poly = self.land[i]
            half = r + LAND_QUERY_MARGIN
            idx = np.sort(poly.edge_tree.query(shapely.box(x[j] - half, y[j] - half,
                                                           x[j] + half, y[j] + half)))
            self._land_cache[i] = idx
            self._land_key[i] = (x[j], y[j], half)
            if len(idx) > self._land_idx.shape[1]:
                self._land_idx = _grow(self._land_idx, int(len(idx) * 1.25) + 1)
            self._land_idx[i, :len(idx)] = idx
            self._land_cnt[i] = len(idx)
        js = np.flatnonzero(hl)
        polys = {id(self.land[m[j]]) for j in js}
        if kernels.ENABLED and len(polys) == 1:  # one map (the usual case): compiled gather
            poly = self.land[m[js[0]]]
            cnt = np.where(hl, self._land_cnt[m], 0)
            a, b, mem = kernels.facing_edges(poly.a, poly.b, self._land_idx, cnt, m, x, y,
                                             self.sensor.range)
        else:
            parts = [(self.land[m[j]], self._land_cache[m[j]]) for j in js]
            sizes = np.array([len(q[1]) for q in parts])
            if not sizes.sum():
                return None
            a = np.concatenate([q[0].a[q[1]] for q in parts])
            b = np.concatenate([q[0].b[q[1]] for q in parts])
            mem = np.repeat(js, sizes)
            xm, ym = x[mem], y[mem]
            cross = (b[:, 0] - a[:, 0]) * (ym - a[:, 1]) - (b[:, 1] - a[:, 1]) * (xm - a[:, 0])
            f = cross <= 0.0
            a, b, mem = a[f], b[f], mem[f]
        n = len(mem)
        if not n:
            return None
        return a, b, np.zeros((n, 2)), np.full(n, -1, np.intp), mem

    def _land_collision(self, m, x, y, hull, collision) -> None:
        """Exact hull-land test (shapely) for the members whose hull radius reaches a land
        edge. Compiled: the distance to every edge of the member's sensing cache (it holds all
        edges within the sensor range); numpy: a local STRtree query, repeated once the ship
        has moved its clearance (the distance to land at the last query) minus its hull
        radius. Both find the same members."""
        hl = self.has_land[m]
        js = np.flatnonzero(hl)
        if kernels.ENABLED and len({id(self.land[m[j]]) for j in js}) == 1:
            poly = self.land[m[js[0]]]
            near = kernels.land_near(poly.a, poly.b, self._land_idx, np.where(hl,
                                     self._land_cnt[m], 0), m, x, y, self.hull_radius[m])
            for j in np.flatnonzero(near & hl):
                if self.land[m[j]].intersects(shapely.Polygon(hull[j])):
                    collision[j] = True
            return
        cxy = self._clear_xy[m]
        moved = np.hypot(x - cxy[:, 0], y - cxy[:, 1])
        hr = self.hull_radius[m]
        need = hl & (moved >= self._clear_r[m] - hr)
        for j in np.flatnonzero(need):
            i = m[j]
            poly = self.land[i]
            half = hr[j] + LAND_CLEARANCE_BOX
            idx = poly.edge_tree.query(shapely.box(x[j] - half, y[j] - half, x[j] + half,
                                                   y[j] + half))
            dmin = half
            if idx.size:
                a, b = poly.a[idx], poly.b[idx]
                ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
                px, py = x[j] - a[:, 0], y[j] - a[:, 1]
                w = np.clip((px * ex + py * ey) / np.maximum(ex * ex + ey * ey, 1e-12), 0.0, 1.0)
                d2 = float(np.min((px - w * ex) ** 2 + (py - w * ey) ** 2))
                if d2 <= hr[j] * hr[j] and poly.intersects(shapely.Polygon(hull[j])):
                    collision[j] = True
                dmin = min(half, math.sqrt(d2))
            self._clear_xy[i] = (x[j], y[j])
            self._clear_r[i] = dmin


class _Tracks:
    """Timed waypoint tracks of the members' :class:`~colav.world.obstacles.TargetShips`,
    interpolated for all members at once with exactly the arithmetic of
    :meth:`~colav.world.obstacles.TargetShips.set_time` (each member's own time-shifted table;
    the segment index is found by advancing a per-ship pointer, which gives searchsorted's
    result because time only grows within an episode)."""

    def __init__(self, n: int):
        self.n = n
        self.mask = np.zeros((n, 0), bool)       # ship k of member i follows a track
        self.T = np.zeros((n, 0))
        self.XY = np.zeros((n, 0, 2))
        self.any = False

    def clear(self, i: int) -> None:
        if self.mask.shape[1]:
            self.mask[i] = False
        self.any = bool(self.mask.any())

    def _fit(self, ships: int, table: int) -> None:
        if ships > self.mask.shape[1]:
            self.mask = _grow(self.mask, ships, False)
            for name in ("first", "last", "t_first", "t_last", "off", "g"):
                setattr(self, name, _grow(getattr(self, name), ships))
            self.body = _grow(self.body, ships)
        if table > self.T.shape[1]:
            self.T, self.XY = _grow(self.T, table), _grow(self.XY, table)

    def load(self, i: int, s, t: float) -> None:
        if not hasattr(self, "first"):
            n = self.n
            self.first = self.last = self.g = np.zeros((n, 0), np.intp)
            self.t_first = self.t_last = self.off = np.zeros((n, 0))
            self.body = np.zeros((n, 0, 5, 2))
        self._fit(len(s), len(s._T))
        tk = s._tk
        self.mask[i] = False
        self.mask[i, tk] = True
        self.T[i, :len(s._T)] = s._T
        self.XY[i, :len(s._XY)] = s._XY
        self.first[i, tk], self.last[i, tk] = s._first, s._last_seg
        self.t_first[i, tk], self.t_last[i, tk], self.off[i, tk] = s._t_first, s._t_last, s._offset
        self.body[i, :len(s)] = s._body
        q = np.clip(t, s._t_first, s._t_last) + s._offset
        g = np.searchsorted(s._T, q, side="right") - 1
        self.g[i, tk] = np.clip(g, s._first, s._last_seg)
        self.any = True

    def apply(self, sim, members, times) -> None:
        """Overwrite the tracked ships' positions, velocities and hulls of ``members``."""
        mi, ki = np.nonzero(self.mask[members])
        if not mi.size:
            return
        rows = members[mi]
        t = times[mi]
        tc = np.clip(t, self.t_first[rows, ki], self.t_last[rows, ki])
        q = tc + self.off[rows, ki]
        g = self.g[rows, ki]
        last = self.last[rows, ki]
        width = self.T.shape[1]
        Tf = self.T.reshape(-1)
        base = rows * width
        while True:  # advance to the last segment start <= q (searchsorted side="right" - 1)
            adv = (g < last) & (Tf.take(base + g + 1) <= q)
            if not adv.any():
                break
            g = g + adv
        self.g[rows, ki] = g
        f = base + g
        t0, t1 = Tf.take(f), Tf.take(f + 1)
        XYf = self.XY.reshape(-1, 2)
        p0, p1 = XYf.take(f, axis=0), XYf.take(f + 1, axis=0)
        dt = t1 - t0
        seg = p1 - p0
        w = (q - t0) / dt
        pos = p0 + w[:, None] * seg
        heading = np.arctan2(seg[:, 1], seg[:, 0])
        moving = (self.t_first[rows, ki] <= t) & (t <= self.t_last[rows, ki])
        vel = np.where(moving[:, None], seg / dt[:, None], 0.0)
        c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
        body = self.body[rows, ki]
        bx, by = body[..., 0], body[..., 1]
        rot = np.stack([c * bx - s * by, s * bx + c * by], -1)
        sim.pos[rows, ki] = pos
        sim.vel[rows, ki] = vel
        sim.verts[rows, ki] = rot + pos[:, None, :]


def _circle_hull_overlap(centers, radii, hulls) -> np.ndarray:
    """Circle ``k`` vs convex polygon ``hulls[k]`` ``(k, 5, 2)`` overlap (any winding)."""
    a = hulls
    b = hulls[:, _NEXT]
    ex, ey = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]        # (k, 5)
    px = centers[:, 0:1] - a[..., 0]
    py = centers[:, 1:2] - a[..., 1]
    den = np.maximum(ex * ex + ey * ey, 1e-12)
    w = np.clip((px * ex + py * ey) / den, 0.0, 1.0)
    dist = np.hypot(px - w * ex, py - w * ey).min(axis=1)
    cross = ex * py - ey * px
    inside = np.all(cross >= 0, axis=1) | np.all(cross <= 0, axis=1)
    return inside | (dist <= radii)


def _merge_nav(navs, k: int) -> NavArrays:
    if len(navs) == 1 and navs[0][0].all():
        return navs[0][1]
    fields = NavArrays.__slots__
    out = {f: np.empty(k) for f in fields}
    for sel, nav in navs:
        for f in fields:
            out[f][sel] = getattr(nav, f)
    return NavArrays(*(out[f] for f in fields))


def _nav_row(nav: NavArrays, j: int) -> NavFeatures:
    return NavFeatures(*(float(getattr(nav, f)[j]) for f in NavArrays.__slots__))


def _point_segment_distance(x, y, a, b):
    ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    px, py = x - a[:, 0], y - a[:, 1]
    den = np.maximum(ex * ex + ey * ey, 1e-12)
    w = np.clip((px * ex + py * ey) / den, 0.0, 1.0)
    return np.hypot(px - w * ex, py - w * ey)
