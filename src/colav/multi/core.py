r"""The multi-ship core: every vessel a seat of one :class:`~colav.sim.batch.BatchSim`.

:class:`MultiShipCore` holds one episode of a multi-ship scene (:mod:`colav.multi.scenes`) and
steps it with arrays; :class:`colav.multi.env.ColavParallelEnv` is its PettingZoo dict API and a
vector adapter can use :meth:`MultiShipCore.step_arrays` directly (one row per learner seat).

* Each steered vessel (a learner, or a fixed policy) is one member of a single
  :class:`~colav.sim.batch.BatchSim`: member ``j``'s own ship is that vessel (CyberShip II, the
  single-agent own ship's dynamics) and its target ships are all the other vessels, their
  positions, velocities over ground and hulls copied into the member's rows after every
  dynamics step (:meth:`~colav.sim.batch.BatchSim.hold_ship_rows`). The guidance, sensing,
  collision test, reward and observation are the core's own, so seat ``j`` observes exactly
  what the single-agent env would for that vessel as own ship, with the others as target ships
  frozen at that instant.
* A vessel in the ``"ais"`` role (and any vessel of the scene beyond the seats) replays its
  timed track through :class:`~colav.world.obstacles.TargetShips` (the single env's traffic
  arithmetic).
* A seat whose episode ends (collision or goal: the single env's termination) stops: its ship
  stays where it ended with zero speed, a hull the others still see and can hit. The step
  limit truncates every seat at once.

Determinism: every draw comes from the generator that :meth:`MultiShipCore.reset` makes from
its seed (Gymnasium's ``seeding.np_random``, as the single env), and the fixed policies are
deterministic, so the same seed and actions give the same episode bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from colav import kernels
from colav.config import ConfigError, override, to_dict
from colav.dynamics.cybership2 import VesselState
from colav.geometry import ship_outline
from colav.multi.scenes import AFTER_MEETING, SeaConfig, sea_scene, world_scene
from colav.world.obstacles import TargetShips
from colav.world.world import World

LEARNER = "learner"
REPLAY = "ais"
SCENARIOS = ("sea", "case", "coastal")
COASTAL_SHIPS = 4
"""Default number of seats in a coastal area [-] (the own ship and its 3 nearest ships)."""
_INFO_KEYS = ("collision", "reached_goal", "progress", "cross_track_error", "goal_distance")


class FrozenShips(TargetShips):
    """Target ships frozen at one state (:meth:`~colav.world.obstacles.TargetShips.at_state`)
    that :meth:`set_time` does not move: the other vessels as a seat's world shows them (what
    fixed policies read, and a single-agent env loaded with a seat's picture)."""

    def set_time(self, t: float) -> None:
        if not hasattr(self, "position"):  # the constructor's call
            super().set_time(t)
        self.time = t


def _hulls(heading: np.ndarray, position: np.ndarray, body: np.ndarray) -> np.ndarray:
    """Hull vertices ``(n, 5, 2)``: exactly the arithmetic of
    :attr:`colav.world.obstacles.TargetShips.vertices` (``body`` = the unit outline scaled by
    length and beam)."""
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    bx, by = body[..., 0], body[..., 1]
    return np.stack([c * bx - s * by, s * bx + c * by], -1) + position[:, None, :]


class MultiShipCore:
    """One multi-ship scene stepped by the batched core (see the module docstring).

    Args:
        scenario: ``"sea"`` (default), ``"case"`` (with ``suite`` and ``case``) or
            ``"coastal"`` (with ``area``).
        roles: one role per seat: ``"learner"``, ``"ais"`` (replay the vessel's recorded
            track) or a policy spec of :func:`colav.policies.resolve` (a shipped agent such as
            ``"qualitative"``, a scripted policy, a baseline ``"sbmpc"``/``"vo"``/``"rules"``).
            None: every seat a learner. A single string applies to every seat.
        reward: the reward design of every seat (``"qualitative"`` or ``"risk"``).
        n_ships: number of seats (sea: ships, default 4; coastal: the own ship and its
            nearest ships, default :data:`COASTAL_SHIPS`; case: must equal the case's vessel
            count if given).
        suite, case, heading: the case (``colav.suites.find_case``) and the scene rotation
            [deg].
        area: the coastal scenario name (``"trondheim"``, ``"orland_agdenes"``, ``"froan"``).
        scenario_options: :class:`~colav.multi.scenes.SeaConfig` fields (sea), the case
            variation (:class:`~colav.suites.scenario.CaseConfig` fields) or the coastal
            scenario's options.
        reward_options, config, overrides: as for :class:`~colav.envs.colav_env.ColavEnv`.
        judge: judge each learner seat's encounters when it leaves (``verdicts`` info).
    """

    def __init__(self, scenario: str = "sea", roles: Sequence[str] | str | None = None,
                 reward: str = "qualitative", *, n_ships: int | None = None,
                 suite: str | None = None, case: str | None = None, heading: float = 0.0,
                 area: str | None = None, scenario_options: Mapping | None = None,
                 reward_options: Mapping | None = None, config: Any = None, judge: bool = True,
                 **overrides: Any):
        from colav.envs.colav_env import ColavEnv

        if scenario not in SCENARIOS:
            raise ConfigError(f"colav.multi: unknown scenario {scenario!r}; valid: "
                              f"{', '.join(SCENARIOS)}")
        self.scenario_name = scenario
        opts = dict(scenario_options or {})
        cfg = to_dict(config) if config is not None and not isinstance(config, Mapping) \
            else dict(config or {})
        common = dict(reward=reward, reward_options=dict(reward_options or {}), **overrides)
        self.sea = None
        self.case = None
        if scenario == "sea":
            for name, value in (("suite", suite), ("case", case), ("area", area)):
                if value is not None:
                    raise ConfigError(f"colav.multi: {name}= needs scenario='case' or "
                                      f"'coastal', not 'sea'")
            if n_ships is not None:
                opts["n_ships"] = n_ships
            self.sea = override(SeaConfig(), opts)
            self.template = ColavEnv(scenario="moving_obstacles", config=cfg, **common)
            seats = self.sea.n_ships
        elif scenario == "case":
            if suite is None or case is None:
                raise ConfigError("colav.multi: scenario='case' needs suite= and case= (e.g. "
                                  "suite='imazu', case='05')")
            from colav.suites import case_env_kwargs, find_case

            self.case = find_case(suite, str(case))
            kw = case_env_kwargs(self.case, heading, **opts)
            cfg = {**kw.pop("config", {}), **cfg}
            self.template = ColavEnv(config=cfg, **kw, **common)
            # the case's vessels (a scenario case draws them: count them in one built world)
            probe = self.template.scenario.build(np.random.default_rng(0), self.template.config)
            seats = 1 + len(probe.ships)
            if n_ships is not None and n_ships != seats:
                raise ConfigError(f"colav.multi: case {self.case.suite}/{self.case.id} has "
                                  f"{seats} vessels, got n_ships={n_ships}")
        else:
            if area is None:
                raise ConfigError("colav.multi: scenario='coastal' needs area= ('trondheim', "
                                  "'orland_agdenes' or 'froan')")
            self.template = ColavEnv(scenario=area, scenario_options=opts, config=cfg,
                                     **common)
            seats = COASTAL_SHIPS if n_ships is None else int(n_ships)
            if seats < 1:
                raise ConfigError(f"colav.multi: n_ships must be >= 1, got {n_ships}")
        t = self.template
        self.config, self.reward_fn = t.config, t.reward_fn
        from colav.rewards import _kernels as reward_kernels

        if reward_kernels.MULTI_DEFAULT and t.reward_fn.compiled is None:
            # compiled reward loops (numpy's bits here): the numpy path made ~40-110 small
            # array calls per step, a quarter of a 16-ship step (docs/performance.md)
            t.reward_fn.compiled = True
        self.observation_space, self.action_space = t.observation_space, t.action_space
        self.feature_names = t.feature_names
        self.n_seats = seats
        self.names = [f"ship_{k}" for k in range(seats)]
        self.roles = self._check_roles(roles, seats)
        self.learners = [k for k, r in enumerate(self.roles) if r == LEARNER]
        if not self.learners:
            raise ConfigError("colav.multi: roles name no 'learner' seat (the env needs at "
                              "least one agent)")
        self.steered = [k for k, r in enumerate(self.roles) if r != REPLAY]
        self.member = {s: j for j, s in enumerate(self.steered)}
        self.learner_members = np.array([self.member[s] for s in self.learners], np.intp)
        self.policies: dict[int, Any] = {}
        from colav.policies import resolve

        for s, r in enumerate(self.roles):
            if r not in (LEARNER, REPLAY):
                try:
                    self.policies[s] = resolve(r)[0]
                except (ValueError, TypeError, FileNotFoundError) as exc:
                    raise ConfigError(f"colav.multi: roles[{s}] (seat ship_{s}): {exc}"
                                      ) from None
        from colav.sim.batch import BatchSim

        self.sim = BatchSim(len(self.steered), t.scenario, t.reward_fn, t.config, t.model,
                            t.pooler, (t._low, t._high))
        self.top_speed = t.model.top_speed
        self.judge = bool(judge)
        self._rng = None
        self._started = False
        self._over = False
        self._unit = ship_outline(1.0, 1.0)

    # -- configuration -----------------------------------------------------------------------
    @staticmethod
    def _check_roles(roles, seats: int) -> list[str]:
        if roles is None:
            return [LEARNER] * seats
        if isinstance(roles, str):
            return [roles] * seats
        roles = list(roles)
        if len(roles) != seats:
            raise ConfigError(f"colav.multi: roles lists {len(roles)} roles for {seats} seats "
                              f"(one per ship: ship_0 .. ship_{seats - 1})")
        for k, r in enumerate(roles):
            if not isinstance(r, str) or not r:
                raise ConfigError(f"colav.multi: roles[{k}] (seat ship_{k}) must be 'learner', "
                                  f"'ais' or a policy name, got {r!r}")
        return roles

    @property
    def agent_names(self) -> list[str]:
        """The learner seats' names, in seat order (PettingZoo's ``possible_agents``)."""
        return [self.names[s] for s in self.learners]

    # -- episode -----------------------------------------------------------------------------
    def _scene(self, rng):
        cfg = self.config
        if self.sea is not None:
            return sea_scene(rng, self.sea, cfg.vessel.hull_length, cfg.vessel.hull_beam)
        sc = self.template.scenario
        world = sc.build(rng, cfg)
        scene = world_scene(world, cfg.vessel.hull_length, cfg.vessel.hull_beam,
                            AFTER_MEETING, getattr(sc, "map_name", None))
        v = scene.vessels
        if self.scenario_name == "coastal":  # the seats: the own ship and its nearest ships
            o = v[0].state
            rest = sorted(v[1:], key=lambda q: math.hypot(q.state.x - o.x, q.state.y - o.y))
            if len(rest) < self.n_seats - 1:
                raise ConfigError(f"colav.multi: this {self.template.scenario.name} episode "
                                  f"has {len(rest)} target ships; n_ships={self.n_seats} "
                                  f"needs {self.n_seats - 1}")
            scene.vessels = [v[0], *rest]
        elif len(v) != self.n_seats:
            raise ConfigError(f"colav.multi: this episode of case {self.case.suite}/"
                              f"{self.case.id} has {len(v)} vessels; the env was built for "
                              f"{self.n_seats}")
        return scene

    def reset(self, seed: int | None = None):
        """A new episode; returns ``(obs (n_learners, F) float32, infos)`` (see
        :meth:`step_arrays`). ``seed`` as Gymnasium's: a new generator from it, or (None)
        the previous generator continued (a fresh one the first time)."""
        from gymnasium.utils import seeding

        if seed is not None or self._rng is None:
            self._rng, _ = seeding.np_random(seed)
        scene = self._scene(self._rng)
        self.scene = scene
        V = len(scene.vessels)
        self.n_vessels = V
        sim = self.sim
        replay = [k for k in range(V) if k >= self.n_seats or self.roles[k] == REPLAY]
        for k in replay:
            if k < self.n_seats and scene.vessels[k].track is None:
                raise ConfigError(
                    f"colav.multi: seat ship_{k} has role 'ais' but ship {k} of this "
                    f"{self.scenario_name} scenario has no recorded track (AIS replay needs "
                    f"scenario='case' with suite='ais', or a coastal area)")
        self.replay = np.array(replay, np.intp)
        self.steered_v = np.array(self.steered, np.intp)
        L = np.empty(V)
        B = np.empty(V)
        for k, vs in enumerate(scene.vessels):
            L[k], B[k] = vs.track_hull if (k in replay and vs.track_hull) else (vs.length,
                                                                                 vs.beam)
        self.lengths, self.beams = L, B
        self.body = self._unit[None, :, :] * np.stack([L, B], -1)[:, None, :]
        self.radius = 0.5 * np.hypot(L, B)
        self.rships = None
        if replay:
            rv = [scene.vessels[k] for k in replay]
            self.rships = TargetShips(
                [(q.state.x, q.state.y) for q in rv], [q.state.psi for q in rv],
                [math.hypot(q.state.u, q.state.v) for q in rv], L[replay], B[replay],
                tracks=[q.track for q in rv])
        self.others = np.array([[v for v in range(V) if v != s] for s in self.steered],
                               np.intp).reshape(len(self.steered), V - 1)
        self.P = np.zeros((V, 2))
        self.Vel = np.zeros((V, 2))
        self.H = np.zeros(V)
        for j, s in enumerate(self.steered):
            q = scene.vessels[s]
            st = q.state
            own = VesselState(st.x, st.y, st.psi, min(st.u, self.top_speed), st.v, st.r)
            w = World(path=q.path, own=own, hull_length=q.length, hull_beam=q.beam,
                      circles=scene.circles, ships=TargetShips.empty(),
                      polygons=scene.polygons, time=scene.time)
            sim.load_world(j, w)
        self._vessels(float(scene.time))
        self._place(first=True)
        self.active = np.ones(len(self.steered), bool)
        self.frozen = np.zeros((6, len(self.steered)))
        self._started, self._over = True, False
        ev = sim.evaluate(sim.all, sim.X.copy(), np.zeros((sim.n, 2)))
        self.obs = ev.obs.copy()
        for s, pol in self.policies.items():  # as record_episode: after the env's reset
            reset = getattr(pol, "reset", None)
            if callable(reset):
                reset(SeatView(self, self.member[s]))
        self._hist = None
        self._clr: dict = {}
        self._polys: dict = {}
        if self.judge:
            self._hist = ([float(scene.time)], [sim.X.copy()], [self.P.copy()],
                          [self.Vel.copy()], [self.H.copy()])
        self.ended_at = np.full(len(self.learners), -1)
        n = len(self.learners)
        info = self._info_arrays(ev, np.arange(n), n, self.learner_members)
        return self.obs[self.learner_members].copy(), info

    def _vessels(self, t: float) -> None:
        """Every vessel's position, velocity over ground and heading at time ``t``."""
        X = self.sim.X
        sv = self.steered_v
        psi, u, v = X[2], X[3], X[4]
        c, s = np.cos(psi), np.sin(psi)
        self.P[sv, 0], self.P[sv, 1] = X[0], X[1]
        self.Vel[sv, 0], self.Vel[sv, 1] = u * c - v * s, u * s + v * c
        self.H[sv] = psi
        if self.rships is not None:
            r = self.rships
            r.set_time(t)
            self.P[self.replay], self.Vel[self.replay] = r.position, r.velocity
            self.H[self.replay] = r.heading

    def _update_rows(self, t: float) -> None:
        """:meth:`_vessels` then :meth:`_place`: in one compiled pass
        (:func:`colav.kernels.vessel_rows`, the same bits) where numpy's sin/cos are libm's
        and the members' rows are laid out for the vessels."""
        sim = self.sim
        o = self.others
        if not (kernels.DYNAMICS_ENABLED and sim.pos.shape[1] == o.shape[1]):
            self._vessels(t)
            self._place()
            return
        if self.rships is not None:
            r = self.rships
            r.set_time(t)
            self.P[self.replay], self.Vel[self.replay] = r.position, r.velocity
            self.H[self.replay] = r.heading
        if self.verts.shape != self.body.shape:
            self.verts = np.empty_like(self.body)
        kernels.vessel_rows(sim.X, self.steered_v, self.P, self.Vel, self.H, self.body, o,
                            self.verts, sim.pos, sim.vel, sim.verts)

    def _place(self, first: bool = False) -> None:
        """Copy the vessels into every member's target-ship rows."""
        verts = _hulls(self.H, self.P, self.body)
        o = self.others
        self.verts = verts
        sim = self.sim
        if first or sim.pos.shape[1] != o.shape[1]:
            sim.hold_ship_rows(self.P[o], self.Vel[o], verts[o],
                               self.radius[o] if first else None)
        else:  # the rows are exactly the other vessels: gather straight into them
            np.take(self.P, o, axis=0, out=sim.pos)
            np.take(self.Vel, o, axis=0, out=sim.vel)
            np.take(verts, o, axis=0, out=sim.verts)

    def step_arrays(self, actions):
        """One step of every seat. ``actions`` ``(n_learners, 2)``: one row per learner seat
        in seat order (rows of seats that have ended are ignored). Returns ``(obs (n_learners,
        F) float32, rewards (n_learners,), terminated, truncated, infos)``: a seat that ended
        before this step keeps its last observation with reward 0 and both flags false;
        ``infos`` is a dict of arrays (``collision``, ``reached_goal``, ``progress``,
        ``cross_track_error``, ``goal_distance``, ``time``, ``active`` (the seat was live
        during this step) and ``verdicts``: a list per learner, filled for the seats that
        ended in this step when judging is on, else None)."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._over:
            raise RuntimeError("the episode has ended (every learner seat is done); call "
                               "reset()")
        sim = self.sim
        n = len(self.learners)
        lm = self.learner_members
        live = self.active[lm]
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (n, 2):
            raise ValueError(f"actions must have shape ({n}, 2) (one row per learner seat: "
                             f"{', '.join(self.agent_names)}), got {a.shape}")
        A = np.zeros((sim.n, 2))
        A[lm[live]] = a[live]
        if not (np.abs(A).max() <= 1.0 + 1e-6):  # NaN fails this test too
            self._bad_action(A, lm[live])
        for s, pol in self.policies.items():
            j = self.member[s]
            if self.active[j]:
                act = np.asarray(pol.act(self.obs[j]), np.float64).reshape(-1)
                if act.shape != (2,) or not np.all(np.abs(act) <= 1.0 + 1e-6):
                    raise ValueError(f"seat {self.names[s]} ({self.roles[s]}) returned the "
                                     f"bad action {act.tolist()}")
                A[j] = act
        prev = sim.advance(A)
        done = ~self.active
        if done.any():
            sim.X[:, done] = self.frozen[:, done]
        t = float(sim.time[0])
        self._update_rows(t)
        m = np.flatnonzero(self.active)
        ev = sim.evaluate(m, prev, A)
        term = ev.collision | ev.reached
        trunc = (sim.steps[m] >= self.config.max_episode_steps) & ~term
        self.obs[m] = ev.obs
        ended = m[term | trunc]
        if ended.size:
            self.active[ended] = False
            self.frozen[:, ended] = sim.X[:, ended]
            self.frozen[3:, ended] = 0.0
            sim.X[3:, ended] = 0.0
            self._update_rows(t)  # the stopped ships' zero velocity, for the record and rows
        if self._hist is not None:
            h = self._hist
            h[0].append(t)
            h[1].append(sim.X.copy())
            h[2].append(self.P.copy())
            h[3].append(self.Vel.copy())
            h[4].append(self.H.copy())
        # the learners' rows
        pos = np.full(sim.n, -1, np.intp)
        pos[m] = np.arange(len(m))
        rows = pos[lm]
        lv = np.flatnonzero(live)
        rewards = np.zeros(n)
        rewards[lv] = ev.terms.total[rows[lv]]
        terminated = np.zeros(n, bool)
        truncated = np.zeros(n, bool)
        terminated[lv] = term[rows[lv]]
        truncated[lv] = trunc[rows[lv]]
        info = self._info_arrays(ev, lv, n, rows)
        info["active"] = live
        newly = np.flatnonzero(terminated | truncated)
        self.ended_at[newly] = int(sim.steps[0])
        if self._hist is not None and newly.size:
            for k in newly:
                info["verdicts"][k] = self.verdicts(int(k))
        if not self.active[lm].any():
            self._over = True
        return self.obs[lm].copy(), rewards, terminated, truncated, info

    def _info_arrays(self, ev, lv, n, rows=None) -> dict:
        rows = lv if rows is None else rows[lv]
        nav = ev.nav
        flags = np.zeros((2, n), bool)
        flags[0, lv], flags[1, lv] = ev.collision[rows], ev.reached[rows]
        nums = np.zeros((3, n))
        nums[0, lv] = nav.progress[rows]
        nums[1, lv] = nav.cross_track_error[rows]
        nums[2, lv] = nav.goal_distance[rows]
        info = {"collision": flags[0], "reached_goal": flags[1], "progress": nums[0],
                "cross_track_error": nums[1], "goal_distance": nums[2],
                "time": np.full(n, float(self.sim.time[0]))}
        terms = np.zeros((len(ev.terms), n))
        terms[:, lv] = np.array(ev.terms, float)[:, rows]
        info["reward_terms"] = dict(zip(ev.terms._fields, terms))
        info["verdicts"] = [None] * n
        return info

    def _bad_action(self, A, rows) -> None:
        inv = {self.member[s]: s for s in self.learners}
        for j in rows:
            row = A[j]
            if not np.all(np.isfinite(row)):
                raise ValueError(f"agent {self.names[inv[j]]}: action must be finite, got "
                                 f"{row.tolist()}")
            if np.any(np.abs(row) > 1.0 + 1e-6):
                raise ValueError(f"agent {self.names[inv[j]]}: action must lie in [-1, 1]^2, "
                                 f"got {row.tolist()}")

    # -- judging -----------------------------------------------------------------------------
    def verdicts(self, k: int) -> list:
        """Learner ``k``'s (index into the learner seats) judge verdicts
        (:func:`colav.colregs.judge.judge_arrays`) against every other vessel, in vessel
        order, over the episode so far (up to the step at which it ended)."""
        from colav.colregs.judge import judge_arrays

        if self._hist is None:
            raise RuntimeError("judging is off (judge=False)")
        s = self.learners[k]
        j = self.member[s]
        end = self.ended_at[k] + 1 if self.ended_at[k] >= 0 else len(self._hist[0])
        t = np.array(self._hist[0][:end])
        X = np.array(self._hist[1][:end])
        P, Vel, H = (np.array(h[:end]) for h in self._hist[2:])
        o = self.others[j]
        clr = np.column_stack([self._pair_clearance(s, int(q), P, H) for q in o])
        return judge_arrays(t, X[:, :, j], P[:, o], Vel[:, o], H[:, o], self.lengths[o],
                            self.beams[o], self.lengths[s], self.beams[s], clearance=clr,
                            warn=False)

    def _pair_clearance(self, a: int, b: int, P, H) -> np.ndarray:
        """Hull clearance of vessels ``a`` and ``b`` over the samples of ``P``, ``H``: the
        judge's own :func:`colav.colregs.cpa.hull_clearance` (``shapely.distance`` of the
        :func:`~colav.colregs.cpa.hull_polygons`), with each vessel's hull polygons built once
        per sample and each pair's distances once (both seats' verdicts share them)."""
        import shapely

        key = (min(a, b), max(a, b))
        have = self._clr.get(key, np.zeros(0))
        T = len(P)
        if len(have) < T:
            T0 = len(have)
            pa, pb = self._hull_history(key[0], P, H), self._hull_history(key[1], P, H)
            new = np.asarray(shapely.distance(pa[T0:T], pb[T0:T]), float)
            have = self._clr[key] = np.concatenate([have, new])
        return have[:T]

    def _hull_history(self, k: int, P, H) -> np.ndarray:
        from colav.colregs.cpa import hull_polygons

        have = self._polys.get(k, np.zeros(0, object))
        if len(have) < len(P):
            new = hull_polygons(P[len(have):, k], H[len(have):, k], self.lengths[k],
                                self.beams[k])
            have = self._polys[k] = np.concatenate([have, new])
        return have

    # -- views -------------------------------------------------------------------------------
    def seat_world(self, j: int) -> World:
        """Member ``j``'s :class:`~colav.world.world.World` now: its own ship, path, land and
        the other vessels as :class:`FrozenShips` at this instant."""
        w = self.sim.world(j)
        o = self.others[j]
        w.ships = FrozenShips.at_state(self.P[o], self.Vel[o], self.H[o], self.lengths[o],
                                       self.beams[o])
        return w


class SeatView:
    """What a fixed policy's ``reset(env)`` gets: an env-like view of one seat (``unwrapped``
    is itself; ``world``, ``config``, ``nav``, ``observation_space``, ``action_space``), as
    the single env offers its policies."""

    def __init__(self, core: MultiShipCore, member: int):
        self.core, self.member = core, member
        self.config = core.config
        self.observation_space, self.action_space = core.observation_space, core.action_space
        self.spec = None

    @property
    def unwrapped(self):
        return self

    @property
    def world(self) -> World:
        return self.core.seat_world(self.member)

    @property
    def nav(self):
        from colav.sim.batch import _nav_row

        last = self.core.sim.last
        j = int(np.searchsorted(last.m, self.member))
        return _nav_row(last.nav, j)

    @property
    def sim(self):
        return self.core.sim


__all__ = ["COASTAL_SHIPS", "FrozenShips", "LEARNER", "MultiShipCore", "REPLAY", "SCENARIOS",
           "SeaConfig", "SeatView"]
