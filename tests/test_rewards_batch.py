"""Batched reward terms (RewardDesign.terms_batch): member i of a batch equals the design's
single-transition terms on member i's Transition, bit for bit, for every design and option."""

from __future__ import annotations

import math
from typing import NamedTuple

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401  (registers the envs)
from colav.dynamics.cybership2 import VesselState
from colav.rewards import (
    BatchTerms,
    BatchTransition,
    RewardTerms,
    Transition,
    batch_transition_from,
    make_reward,
)
from colav.sensing.rangefinder import cast_rays, ray_angles
from colav.world.obstacles import StaticCircles, TargetShips
from colav.world.path import Path
from colav.world.world import World

N_RAYS = 180
RANGE = 1500.0

DESIGNS = [
    ("path", {}),
    ("qualitative", {}),
    ("qualitative", {"config": {"lam": 0.3}, "qualitative": {"alpha_x": 50.0}}),
    ("risk", {}),
    ("risk", {"risk": {"cpa_gate": True}}),
    ("risk", {"risk": {"cpa_gate": True, "gate_range": False}}),
    ("risk", {"risk": {"proximity": 0.5}}),
    ("risk", {"risk": {"lam_source": "fixed", "proximity": 0.3}}),
    ("risk", {"risk": {"lam_source": "fixed", "l_pp": 30.0, "beta_cri": 3.0}}),
    ("qualitative", {"colreg": True}),
    ("risk", {"colreg": {"weight": 2.0, "crossing_range": 1e9}}),
]
IDS = [f"{n}-{i}" for i, (n, _) in enumerate(DESIGNS)]


def design(name, opts):
    from colav.rewards import RewardConfig
    opts = dict(opts)
    if "config" in opts:
        opts["config"] = RewardConfig(**opts["config"])
    return make_reward(name, **opts)


class Nav(NamedTuple):
    heading_error: float
    cross_track_error: float


class StackedScan(NamedTuple):
    """Stand-in for a batch scan: the per-member RayScans stacked row by row."""

    distance: np.ndarray
    velocity: np.ndarray
    moving: np.ndarray
    static: np.ndarray
    target: np.ndarray


def stack(transitions: list[Transition], collision=None, transpose_state=False) -> BatchTransition:
    """The BatchTransition of per-member Transitions (the members' own ships, flattened)."""
    scans = [t.scan for t in transitions]
    scan = StackedScan(*(np.stack([getattr(s, f) for s in scans])
                         for f in ("distance", "velocity", "moving", "static", "target")))
    ships = [t.world.ships for t in transitions]
    counts = [len(s) for s in ships]
    pos = np.concatenate([s.position for s in ships]).reshape(-1, 2)
    vel = np.concatenate([s.velocity for s in ships]).reshape(-1, 2)
    offset = np.concatenate([[0], np.cumsum(counts)]).astype(np.intp)
    prev = np.array([tuple(t.prev_state) for t in transitions], float)
    state = np.array([tuple(t.state) for t in transitions], float)
    if transpose_state:   # the layout of the batched core: (6, N) column arrays, transposed
        prev, state = np.ascontiguousarray(prev.T).T, np.ascontiguousarray(state.T).T
    n = len(transitions)
    sd = [t.sector_distance for t in transitions]
    sv = [t.sector_velocity for t in transitions]
    return BatchTransition(
        prev, np.array([np.asarray(t.action, float) for t in transitions]), state,
        np.array([t.nav.heading_error for t in transitions]),
        np.array([t.nav.cross_track_error for t in transitions]), scan,
        np.zeros((n, 0)) if sd[0] is None else np.stack(sd),
        np.zeros((n, 0, 2)) if sv[0] is None else np.stack(sv),
        pos, vel, offset,
        np.array([t.collision for t in transitions] if collision is None else collision, bool),
        transitions[0].ray_angles, transitions[0].sensor_range,
        np.array([t.world.hull_length for t in transitions], float),
        lambda i: transitions[i])


def random_member(rng: np.random.Generator, kind: str) -> Transition:
    """One member's transition. kind: "busy" (ships and islands around), "empty" (no ship, no
    return), "far" (ships beyond the sensor range), "still" (a ship with the own velocity and a
    ship at rest), "land" (islands only)."""
    psi = float(rng.uniform(-math.pi, math.pi))
    u = float(rng.uniform(0.0, 9.0))
    v = float(rng.uniform(-0.5, 0.5))
    own = VesselState(float(rng.uniform(-300, 300)), float(rng.uniform(-300, 300)), psi, u, v,
                      float(rng.uniform(-0.05, 0.05)))
    prev = VesselState(own.x - 1.0, own.y + 0.5, psi - 0.01, u, v, 0.0)
    ships, circles = [], []
    if kind in ("busy", "still", "far"):
        k = int(rng.integers(1, 7))
        lo, hi = (1700.0, 2500.0) if kind == "far" else (150.0, 1400.0)
        for _ in range(k):
            d, b = rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi)
            ships.append((own.x + d * math.cos(b), own.y + d * math.sin(b),
                          float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(0.0, 10.0))))
        if kind == "still":
            # own velocity exactly (no relative motion) and a ship at rest, both close
            ships[0] = (own.x + 400.0 * math.cos(psi + 0.3), own.y + 400.0 * math.sin(psi + 0.3),
                        psi, u)
            ships.append((own.x + 500.0 * math.cos(psi - 0.5),
                          own.y + 500.0 * math.sin(psi - 0.5), 0.0, 0.0))
            v = 0.0
            own = own._replace(v=0.0)
    if kind in ("busy", "land"):
        for _ in range(int(rng.integers(1, 4))):
            d, b = rng.uniform(200.0, 1300.0), rng.uniform(-math.pi, math.pi)
            circles.append((own.x + d * math.cos(b), own.y + d * math.sin(b),
                            float(rng.uniform(30.0, 150.0))))
    ts = TargetShips([s[:2] for s in ships], [s[2] for s in ships], [s[3] for s in ships],
                     rng.uniform(40.0, 200.0, len(ships)), rng.uniform(8.0, 30.0, len(ships))) \
        if ships else TargetShips.empty()
    circ = StaticCircles(np.array([c[:2] for c in circles]).reshape(-1, 2),
                         np.array([c[2] for c in circles])) if circles else StaticCircles.empty()
    world = World(path=Path([(-3000.0, 0.0), (9000.0, 0.0)]), own=own,
                  hull_length=float(rng.choice([12.55, 20.0])), hull_beam=2.9, circles=circ,
                  ships=ts)
    if len(ts):
        a, b_, vel, owner = world.ship_segments(within=RANGE)
    else:
        a = b_ = vel = owner = None
    scan = cast_rays(own.x, own.y, psi, N_RAYS, RANGE, circ.centers if len(circ) else None,
                     circ.radii if len(circ) else None, a, b_, vel, owner)
    nav = Nav(float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(-800.0, 800.0)))
    return Transition(prev, rng.uniform(-1, 1, 2), own, nav, scan, None, None, world,
                      bool(rng.random() < 0.2), ray_angles(N_RAYS), RANGE)


KINDS = ("busy", "empty", "busy", "far", "still", "land", "busy", "busy")


def members(seed: int, n: int = 12) -> list[Transition]:
    rng = np.random.default_rng(seed)
    return [random_member(rng, KINDS[i % len(KINDS)]) for i in range(n)]


def assert_members_equal(bt_terms: BatchTerms, singles: list[RewardTerms]):
    assert isinstance(bt_terms, BatchTerms)
    for f in BatchTerms._fields:
        assert getattr(bt_terms, f).shape == (len(singles),), f
    for i, t in enumerate(singles):
        got = bt_terms.member(i)
        assert isinstance(got, RewardTerms)
        assert all(type(x) is float for x in got), got
        for f in RewardTerms._fields:
            a, b = getattr(got, f), getattr(t, f)
            assert a == b, (i, f, a, b)


def test_random_members_have_what_the_contract_needs():
    trs = members(0)
    moving = [int(t.scan.moving.sum()) for t in trs]
    assert min(moving) == 0 and max(moving) >= 16      # no target / many target rays
    assert any(t.collision for t in trs) and not all(t.collision for t in trs)
    assert len({len(t.world.ships) for t in trs}) >= 3  # different numbers of ships
    assert any(len(t.world.ships) == 0 for t in trs)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("name, opts", DESIGNS, ids=IDS)
def test_batch_member_equals_single_transition(name, opts, seed):
    trs = members(seed)
    batch = design(name, opts).terms_batch(stack(trs))
    single = design(name, opts)                  # own instance: the COLREG latch is stateful
    assert_members_equal(batch, [single.terms(t) for t in trs])


@pytest.mark.parametrize("name, opts", DESIGNS, ids=IDS)
def test_batch_is_layout_and_size_independent(name, opts):
    """The batched core's transposed state columns, a sub-batch and one member alone agree."""
    trs = members(7)
    ref = design(name, opts).terms_batch(stack(trs))
    got = design(name, opts).terms_batch(stack(trs, transpose_state=True))
    for f in BatchTerms._fields:
        assert np.array_equal(getattr(ref, f), getattr(got, f)), f
    sub = [4, 0, 9]
    part = design(name, opts).terms_batch(stack([trs[i] for i in sub]))
    for j, i in enumerate(sub):
        assert part.member(j) == ref.member(i)
    for i in (0, 4):
        alone = design(name, opts).terms_batch(batch_transition_from(trs[i]))
        assert alone.member(0) == ref.member(i)


@pytest.mark.parametrize("name, opts", DESIGNS, ids=IDS)
def test_repeated_steps_of_a_batch_equal_single_envs(name, opts):
    """Several steps of the same worlds, the members evaluated in changing order and subsets
    (the COLREG latch persists per member world): the same as one design per member."""
    trs = members(11, n=6)
    batch_design, singles = design(name, opts), [design(name, opts) for _ in trs]
    for step, rows in enumerate(([0, 1, 2, 3, 4, 5], [5, 3, 1], [0, 1, 2, 3, 4, 5],
                                 [2, 0], [4, 5, 0, 1, 2, 3])):
        for t in trs:
            t.world.ships.set_time(10.0 * step)
        now = [trs[i] for i in rows]
        got = batch_design.terms_batch(stack(now))
        assert_members_equal(got, [singles[i].terms(trs[i]) for i in rows])


def test_collision_override_per_member():
    trs = members(5, n=6)
    flags = np.array([True, False, False, True, False, True])
    for name, opts in DESIGNS:
        t = design(name, opts).terms_batch(stack(trs, collision=flags))
        assert np.all(t.total[flags] == -10000.0) and np.all(t.collision[flags] == -10000.0)
        assert np.all(t.existence[flags] == 0.0) and np.all(t.collision[~flags] == 0.0)
        assert np.all(t.existence[~flags] == -1.0)
        free = ~flags
        expect = (t.lam * t.path + (1 - t.lam) * (t.static + t.dynamic) - 1.0 + t.colreg)[free]
        assert np.array_equal(t.total[free], expect)


def _permuted(bt: BatchTransition, order) -> BatchTransition:
    """The batch with its members in ``order`` (rows, ship blocks and offsets moved along)."""
    off = bt.ship_offset
    blocks = [np.arange(off[i], off[i + 1]) for i in order]
    rows = np.concatenate(blocks).astype(np.intp)
    new_off = np.concatenate([[0], np.cumsum([len(x) for x in blocks])]).astype(np.intp)
    return bt._replace(prev=bt.prev[order], action=bt.action[order], state=bt.state[order],
                       heading_error=bt.heading_error[order],
                       cross_track_error=bt.cross_track_error[order],
                       scan=StackedScan(*(x[order] for x in bt.scan)),
                       ship_position=bt.ship_position[rows], ship_velocity=bt.ship_velocity[rows],
                       ship_offset=new_off, collision=bt.collision[order],
                       hull_length=bt.hull_length[order])


@pytest.mark.parametrize("name, opts", DESIGNS[:9], ids=IDS[:9])
def test_members_permuted_results_permuted(name, opts):
    bt = stack(members(4))
    order = np.random.default_rng(0).permutation(len(bt.state))
    ref = design(name, opts).terms_batch(bt)
    got = design(name, opts).terms_batch(_permuted(bt, order))
    for f in BatchTerms._fields:
        assert np.array_equal(getattr(got, f), getattr(ref, f)[order]), f


def test_mutations_change_the_members_concerned():
    """Giving two members each other's ships changes their risk terms and no other member's;
    giving them each other's scans (or states) changes their qualitative terms."""
    trs = members(3, n=24)
    bt = stack(trs)
    off = bt.ship_offset
    count = np.diff(off)
    seen = [i for i, t in enumerate(trs) if t.scan.moving.any()]
    a, b = next((i, j) for i in seen for j in seen if i < j and count[i] == count[j])
    rows = np.arange(len(bt.ship_position))
    rows[off[a]:off[a + 1]], rows[off[b]:off[b + 1]] = (rows[off[b]:off[b + 1]].copy(),
                                                        rows[off[a]:off[a + 1]].copy())
    others = [i for i in range(len(trs)) if i not in (a, b)]
    for opts in ({}, {"cpa_gate": True}):
        d = design("risk", {"risk": opts})
        ref = d.terms_batch(bt)
        mut = d.terms_batch(bt._replace(ship_position=bt.ship_position[rows],
                                        ship_velocity=bt.ship_velocity[rows]))
        assert mut.dynamic[a] != ref.dynamic[a] and mut.dynamic[b] != ref.dynamic[b]
        assert np.array_equal(mut.dynamic[others], ref.dynamic[others])
        assert np.array_equal(mut.static, ref.static) and np.array_equal(mut.lam, ref.lam)
    # The qualitative terms read the scans and the heading, not the ship table.
    q = design("qualitative", {})
    ref = q.terms_batch(bt)
    same = q.terms_batch(bt._replace(ship_position=bt.ship_position[rows]))
    assert all(np.array_equal(x, y) for x, y in zip(same, ref))
    order = np.arange(len(trs))
    order[[a, b]] = order[[b, a]]
    mut = q.terms_batch(bt._replace(scan=StackedScan(*(x[order] for x in bt.scan))))
    assert (mut.dynamic[a], mut.lam[a]) != (ref.dynamic[a], ref.lam[a])
    assert np.array_equal(mut.static, ref.static[order])
    assert np.array_equal(mut.dynamic[others], ref.dynamic[others])
    psi = bt.state.copy()
    psi[a, 2] += 0.1
    mut = q.terms_batch(bt._replace(state=psi))
    assert mut.dynamic[a] != ref.dynamic[a]
    assert np.array_equal(mut.dynamic[others + [b]], ref.dynamic[others + [b]])


def test_one_member_batch_from_a_transition():
    tr = members(2, n=1)[0]
    bt = batch_transition_from(tr)
    assert bt.state.shape == bt.prev.shape == (1, 6) and bt.action.shape == (1, 2)
    assert bt.state[0].tolist() == list(tr.state) and bt.prev[0].tolist() == list(tr.prev_state)
    assert bt.scan.distance.shape == (1, N_RAYS) and bt.scan.velocity.shape == (1, N_RAYS, 2)
    assert bt.ship_offset.tolist() == [0, len(tr.world.ships)]
    assert bt.member_transition(0) is tr
    assert bt.sector_distance.shape == (1, 0) and bt.sector_velocity.shape == (1, 0, 2)
    d = make_reward("qualitative")
    assert d.terms(tr) == d.terms_batch(bt).member(0)
    assert d.colav_terms(tr) == tuple(float(x[0]) for x in d.colav_terms_batch(bt))


@pytest.mark.parametrize("reward", ["qualitative", "risk"])
def test_env_transitions_batched(reward):
    """Real sensor readings of several training-sea envs, stacked: the same terms as the envs'
    own reward function, and as many detected ships as in the training sea."""
    trs, envs = [], []
    for seed in range(6):
        env = gym.make("colav/MovingObstacles-v0", reward=reward)
        env.reset(seed=seed)
        for _ in range(40 * seed):
            env.step(np.array([0.0, 0.6], np.float32))
        u = env.unwrapped
        trs.append(u._transition(u.world.own, np.zeros(2), False))
        envs.append(env)
    batch = make_reward(reward).terms_batch(stack(trs))
    assert_members_equal(batch, [e.unwrapped.reward_fn.terms(t) for e, t in zip(envs, trs)])


@pytest.mark.parametrize("opts", [{}, {"cpa_gate": True}, {"cpa_gate": True, "gate_range": False},
                                  {"l_pp": 30.0}])
def test_batched_cri_matches_the_membership_functions(opts):
    """r_dyn of every member = -beta_CRI * sum of ship_risk's CRI over its detected ships,
    including a ship without relative motion and a ship at rest ("still" members)."""
    from colav.rewards import risk as rk

    trs = members(6, n=16)
    assert any(len(t.world.ships) and t.world.ships.speed0.min() == 0.0 and t.scan.moving.any()
               for t in trs)
    cfg = rk.RiskConfig(**opts)
    got = design("risk", {"risk": opts}).terms_batch(stack(trs))
    for i, t in enumerate(trs):
        if not t.scan.moving.any():
            assert got.dynamic[i] == 0.0
            continue
        s, ships = t.state, t.world.ships
        ids = np.unique(t.scan.target[t.scan.moving])
        comp = rk.ship_risk((s.x, s.y), rk.own_velocity(s.psi, s.u, s.v), s.psi,
                            ships.position[ids], ships.velocity[ids],
                            cfg.l_pp or t.world.hull_length, cfg)
        assert got.dynamic[i] == pytest.approx(-10.0 * comp.cri.sum(), rel=1e-12, abs=1e-12)


def test_colreg_latch_belongs_to_the_world_not_the_row():
    """A member's latch survives other worlds passing through its batch row (subset batches)."""
    from colav.colregs import encounters as enc
    from colav.rewards.colreg_term import ColregTerm, ColregTermConfig

    def world(ship):
        own = VesselState(0.0, 0.0, 0.0, 5.0, 0.0, 0.0)
        ts = TargetShips([ship[:2]], [ship[2]], [ship[3]], [100.0], [16.0])
        return World(path=Path([(-2000.0, 0.0), (8000.0, 0.0)]), own=own, hull_length=12.55,
                     hull_beam=2.9, ships=ts)

    def tr(w, x=0.0):
        own = w.own._replace(x=x)
        return Transition(own, np.zeros(2), own, Nav(0.0, 0.0), None, None, None, w, False,
                          ray_angles(N_RAYS), RANGE)

    a = world((1400.0, 0.0, math.pi, 5.0))          # head-on, inside the latch range
    b = world((900.0, 900.0, -math.pi / 2, 5.0))
    term = ColregTerm(ColregTermConfig())
    term(tr(a), member=0)
    assert term.situations(0) == {0: enc.HEAD_ON}
    term(tr(b), member=0)                            # row 0 of a subset batch is member b
    assert 0 in term.situations(0)
    term(tr(a, x=-300.0), member=0)                  # a again, its ship now beyond the range
    assert term.situations(0) == {0: enc.HEAD_ON}    # the latch of a's episode is kept
    fresh = ColregTerm(ColregTermConfig())
    fresh(tr(a, x=-300.0))
    assert fresh.situations() == {}
