"""The compiled reward loops (colav.rewards._kernels) give the numpy reference's BatchTerms bit
for bit: every design and option, random batches (members without ships, without target
returns, in collision), the batches the env cores build, and no member mixed up with another."""

from __future__ import annotations

import functools
import math

import gymnasium as gym
import numpy as np
import pytest
from test_rewards_batch import DESIGNS, IDS, StackedScan, _permuted, design, stack
from test_rewards_batch import members as _members

import colav  # noqa: F401  (registers the envs)
from colav import kernels
from colav.rewards import BatchTerms, QualitativeReward, RewardConfig, batch_transition_from
from colav.rewards import _kernels as K

pytestmark = pytest.mark.skipif(not kernels.ENABLED, reason="numba not installed or disabled")


@pytest.fixture(autouse=True)
def _compiled_rewards(monkeypatch):
    """The compiled reward path is opt-in (COLAV_NUMBA_REWARDS=1); these tests switch it on."""
    monkeypatch.setattr(K, "ENABLED", True)

members = functools.lru_cache(maxsize=None)(_members)
"""test_rewards_batch.members, cached (the tests here only read the transitions)."""

RISK_OPTIONS = [
    {"cpa_gate": g, "gate_range": r, "proximity": p, "lam_source": s}
    for g in (False, True) for r in (True, False) for p in (0.0, 0.4)
    for s in ("prioritisation", "fixed")
] + [
    {"l_pp": 30.0, "beta_cri": 3.0, "d_l": 200.0, "d_u": 900.0},
    {"theta_pu": 150.0, "theta_pl": 10.0, "theta_nu": 120.0, "theta_nl": 0.0,
     "alpha_cpa": 0.1, "alpha_theta": 0.4, "alpha_r": 0.25, "alpha_v": 0.25},
    {"beta_rl": 2.0, "beta_ru": 40.0, "cpa_gate": True, "gate_range": False, "proximity": 2.0},
]
QUALITATIVE_OPTIONS = [
    {"stern_bearing": 60.0, "velocity_unit": 1.0, "gamma_theta_dyn": 3.0},
    {"gamma_x_stat": 0.05, "alpha_lambda_pos": -1.0, "gamma_lambda_neg": 0.02},
]
ALL = DESIGNS + [("risk", {"risk": o}) for o in RISK_OPTIONS] + \
    [("qualitative", {"qualitative": o}) for o in QUALITATIVE_OPTIONS] + \
    [("risk", {"risk": {"proximity": 0.7}, "qualitative": QUALITATIVE_OPTIONS[0]}),
     ("qualitative", {"config": {"u_max": 4.0, "gamma_r": 0.3, "gamma_e": 0.05,
                                 "r_exists": -0.25, "r_collision": -77.0, "lam": 0.9}}),
     ("path", {"config": {"gamma_r": 2.0, "lam": 0.1}})]
ALL_IDS = IDS + [f"risk-opt{i}" for i in range(len(RISK_OPTIONS))] + \
    [f"qual-opt{i}" for i in range(len(QUALITATIVE_OPTIONS))] + \
    ["risk-qual", "qual-cfg", "path-cfg"]


def _probe(a, b, out):
    for i in range(a.shape[0]):
        out[0, i] = math.exp(a[i] / 10.0)
        out[1, i] = math.cos(a[i])
        out[2, i] = math.sin(a[i])
        out[3, i] = math.atan2(a[i], b[i])
        out[4, i] = math.hypot(a[i], b[i])
        out[5, i] = math.sqrt(abs(a[i]))


def _libm_agrees() -> bool:
    """numpy's float64 exp, cos, sin, arctan2, hypot and sqrt give the compiled (libm) results
    on this CPU. On some CPUs numpy's SIMD loops differ from libm in the last bit; there the
    compiled path can only agree to ~1e-15. (Python's own math.hypot is not libm's.)"""
    import numba

    rng = np.random.default_rng(0)
    a, b = rng.normal(0.0, 30.0, 4000), rng.normal(0.0, 30.0, 4000)
    got = np.empty((6, len(a)))
    numba.njit(_probe)(a, b, got)
    ref = (np.exp(a / 10.0), np.cos(a), np.sin(a), np.arctan2(a, b), np.hypot(a, b),
           np.sqrt(np.abs(a)))
    return all(np.array_equal(x, y) for x, y in zip(got, ref))


EXACT = _libm_agrees()


def test_numpy_transcendentals_are_libm_here():
    """The precondition of the bit-for-bit claims below (see _libm_agrees)."""
    assert EXACT, "numpy's SIMD transcendentals differ from libm on this CPU"


def assert_same(got: BatchTerms, ref: BatchTerms):
    assert isinstance(got, BatchTerms)
    for f in BatchTerms._fields:
        a, b = getattr(got, f), getattr(ref, f)
        # (the numpy path's np.bincount returns int zeros when no member has a term to sum)
        assert a.shape == b.shape and a.dtype == np.float64 and b.dtype.kind in "fi", f
        b = b.astype(np.float64)
        if EXACT:
            assert np.array_equal(a.view(np.int64), b.view(np.int64)), \
                (f, np.flatnonzero(a != b), a[a != b], b[a != b])
        else:  # pragma: no cover - CPUs whose numpy transcendentals are not libm's
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=f)


def both(name, opts, bt):
    """(compiled, numpy) terms of ``bt`` from two fresh designs (the COLREG term is
    stateful)."""
    return design(name, opts).terms_batch(bt), design(name, opts).terms_batch_numpy(bt)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name, opts", ALL, ids=ALL_IDS)
def test_random_batches_equal_numpy(name, opts, seed):
    trs = members(seed, 16)
    for transpose in (False, True):
        assert_same(*both(name, opts, stack(trs, transpose_state=transpose)))
    for tr in trs[:3]:                                     # one member (the single env)
        assert_same(*both(name, opts, batch_transition_from(tr)))


@pytest.mark.parametrize("name, opts", ALL, ids=ALL_IDS)
def test_edge_batches(name, opts):
    """Every member in collision, no member with a ship or a target return, one member."""
    trs = members(8, 8)
    n = len(trs)
    assert_same(*both(name, opts, stack(trs, collision=np.ones(n, bool))))
    assert_same(*both(name, opts, stack(trs, collision=np.zeros(n, bool))))
    empty = [t for t in members(9, 16) if not len(t.world.ships)]
    assert len(empty) >= 2 and not any(t.scan.moving.any() for t in empty)
    assert_same(*both(name, opts, stack(empty)))
    blind = [t for t in members(10, 16) if not t.scan.moving.any()]
    assert any(len(t.world.ships) for t in blind)          # ships, none detected
    assert_same(*both(name, opts, stack(blind)))


def test_the_compiled_path_runs_and_one_signature_serves_every_design():
    bt = stack(members(3, 6))
    assert_same(*both("risk", {}, bt))
    sigs = set(K._terms_rows.signatures)
    assert sigs
    for name, opts in ALL:
        d = design(name, opts)
        assert d._kernel_kind == {"path": K.KIND_GIVEN, "qualitative": K.KIND_QUALITATIVE,
                                  "risk": K.KIND_RISK}[name]
        d.terms_batch(bt)
        d.terms_batch(stack(members(3, 6), transpose_state=True))
        d.terms_batch(batch_transition_from(members(4, 1)[0]))
    assert set(K._terms_rows.signatures) == sigs


def test_dispatch(monkeypatch):
    bt = stack(members(2, 5))
    d = design("risk", {"risk": {"proximity": 0.5}})
    ref = d.terms_batch_numpy(bt)

    def no_numpy(*a, **k):
        raise AssertionError("numpy path used")

    monkeypatch.setattr(d, "terms_batch_numpy", no_numpy)
    assert_same(d.terms_batch(bt), ref)
    monkeypatch.setattr(K, "ENABLED", False)
    with pytest.raises(AssertionError, match="numpy path used"):
        d.terms_batch(bt)


def test_a_subclass_with_its_own_colav_terms_keeps_them():
    class Halved(QualitativeReward):
        def colav_terms_batch(self, bt):
            s, d, lam = super().colav_terms_batch(bt)
            return 0.5 * s, 0.5 * d, lam

    bt = stack(members(1, 8))
    h = Halved()
    assert h._kernel_kind == K.KIND_GIVEN
    assert_same(h.terms_batch(bt), h.terms_batch_numpy(bt))
    full = QualitativeReward().terms_batch(bt)
    assert np.array_equal(h.terms_batch(bt).static, 0.5 * full.static)


@pytest.mark.parametrize("name, opts", [d for d in ALL if d[0] != "path"],
                         ids=[i for i, d in zip(ALL_IDS, ALL) if d[0] != "path"])
def test_members_are_not_mixed_up(name, opts):
    """Member i of a batch = member i alone; a permuted batch gives permuted terms; giving two
    members each other's ships changes the risk terms of those two only."""
    trs = members(4, 12)
    bt = stack(trs)
    ref = design(name, opts).terms_batch(bt)
    for i in range(len(trs)):
        alone = design(name, opts).terms_batch(batch_transition_from(trs[i]))
        for f in BatchTerms._fields:
            assert getattr(alone, f)[0] == getattr(ref, f)[i], (i, f)
    if "colreg" in opts:
        return
    order = np.random.default_rng(1).permutation(len(trs))
    got = design(name, opts).terms_batch(_permuted(bt, order))
    for f in BatchTerms._fields:
        assert np.array_equal(getattr(got, f), getattr(ref, f)[order]), f
    # scans of two members with as many ships swapped: their scan terms swap, no other member
    # changes
    off, count = bt.ship_offset, np.diff(bt.ship_offset)
    seen = [i for i, t in enumerate(trs) if t.scan.moving.any()]
    a, b = next((i, j) for i in seen for j in seen if i < j and count[i] == count[j])
    sw = np.arange(len(trs))
    sw[[a, b]] = sw[[b, a]]
    mut = design(name, opts).terms_batch(bt._replace(scan=StackedScan(*(x[sw] for x in bt.scan))))
    assert np.array_equal(mut.static, ref.static[sw])
    others = [i for i in range(len(trs)) if i not in (a, b)]
    for f in BatchTerms._fields:
        assert np.array_equal(getattr(mut, f)[others], getattr(ref, f)[others]), f
    assert_same(mut, design(name, opts).terms_batch_numpy(
        bt._replace(scan=StackedScan(*(x[sw] for x in bt.scan)))))
    if name == "risk":
        rows = np.arange(len(bt.ship_position))
        rows[off[a]:off[a + 1]], rows[off[b]:off[b + 1]] = (rows[off[b]:off[b + 1]].copy(),
                                                            rows[off[a]:off[a + 1]].copy())
        sbt = bt._replace(ship_position=bt.ship_position[rows],
                          ship_velocity=bt.ship_velocity[rows])
        mut = design(name, opts).terms_batch(sbt)
        assert mut.dynamic[a] != ref.dynamic[a] and mut.dynamic[b] != ref.dynamic[b]
        others = [i for i in range(len(trs)) if i not in (a, b)]
        assert np.array_equal(mut.dynamic[others], ref.dynamic[others])
        assert_same(mut, design(name, opts).terms_batch_numpy(sbt))


class _Checked:
    """Replaces a core's reward design: every batch the core builds is evaluated by both
    paths (fresh COLREG-free designs share no state), compared, and the compiled terms
    returned."""

    def __init__(self, fn):
        self.fn, self.calls, self.sizes = fn, 0, set()

    def __call__(self, bt):
        got = self.fn.__class__.terms_batch(self.fn, bt)
        assert_same(got, self.fn.terms_batch_numpy(bt))
        self.calls += 1
        self.sizes.add(len(bt.collision))
        return got


ENV_CASES = [("qualitative", {}), ("risk", {}),
             ("risk", {"risk": {"cpa_gate": True, "gate_range": False, "proximity": 0.5}}),
             ("risk", {"risk": {"lam_source": "fixed", "l_pp": 25.0}})]


@pytest.mark.parametrize("reward, opts", ENV_CASES, ids=[f"{r}-{i}" for i, (r, _) in
                                                        enumerate(ENV_CASES)])
def test_env_transitions(reward, opts):
    """The single env (N = 1 core) and a vector env's core batches (subsets at autoreset)."""
    env = gym.make("colav/MovingObstacles-v0", reward=reward, reward_options=opts)
    u = env.unwrapped
    check = _Checked(u.reward_fn)
    u.sim.reward_fn.terms_batch = check
    env.reset(seed=3)
    for k in range(60):
        env.step(np.array([0.3, 0.5 if k < 30 else -0.5], np.float32))
        tr = u._transition(u.world.own, np.zeros(2), k % 7 == 0)
        assert_same(*both(reward, opts, batch_transition_from(tr)))
    assert check.calls >= 60 and check.sizes == {1}
    venv = gym.make_vec("colav/MovingObstacles-v0", num_envs=6, reward=reward,
                        reward_options=opts, autoreset_mode="same_step")
    check = _Checked(venv.unwrapped.sim.reward_fn)
    venv.unwrapped.sim.reward_fn.terms_batch = check
    venv.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(40):
        venv.step(rng.uniform(-1.0, 1.0, (6, 2)).astype(np.float32))
    assert check.calls >= 40 and 6 in check.sizes


def test_colreg_term_is_added_as_in_numpy():
    d = design("risk", {"colreg": {"weight": 2.0, "crossing_range": 1e9}})
    trs = members(11, 6)
    got = d.terms_batch(stack(trs))
    assert np.any(got.colreg != 0.0)
    ref = design("risk", {"colreg": {"weight": 2.0, "crossing_range": 1e9}}).terms_batch_numpy(
        stack(trs))
    assert_same(got, ref)


def test_reward_config_values_reach_the_kernel():
    bt = stack(members(6, 8), collision=np.array([1, 0, 0, 0, 1, 0, 0, 0], bool))
    cfg = RewardConfig(r_exists=-0.5, r_collision=-3.0, lam=0.25)
    got = QualitativeReward(cfg).terms_batch(bt)
    assert np.all(got.total[[0, 4]] == -3.0) and np.all(got.existence[[1, 2, 3]] == -0.5)
    assert_same(got, QualitativeReward(cfg).terms_batch_numpy(bt))
