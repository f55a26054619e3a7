r"""The v2 training distribution of issue [2.7] (``colav/Mixed-v0``): one part per episode.

Why (issue [2.7], the measured failures of the shipped agents and their cause, the training
distribution): the agents were trained against ships that never give way, one or a few at a
time, on open water with no land, always started at rest and sent to full thrust. This mix
gives them, from the reset RNG only, one of these parts per episode (weights
:class:`MixConfig` ``w_*``, normalised):

========  =================================================================================
part      world
========  =================================================================================
sea       the training sea (``moving_obstacles``, ``EnvConfig.traffic``), unchanged
random    an encounter of the ``random`` generator (:mod:`colav.suites.random_encounters`:
          1-3 targets, every COLREG class, own speeds 5 / 7.5 / 10 m/s) from a training seed
          (below), the scene rotated by ``U(-180, 180)`` deg; targets keep course and speed
reactive  the same kind of encounter with each target reactive with probability
          ``reactive_share`` (at least one per episode), steered from its own bridge by a
          planner drawn from ``behaviour_mix`` (:func:`colav.baselines.traffic.plan_traffic`);
          the others keep course: standing on pays when the give-way ship gives way, and
          acting in extremis is needed when it does not
islands   a random path with procedural islands beside it (:func:`colav.scenarios.islands.
          islands`), the path ``land_clearance`` clear of land; no traffic
channel   a path through a procedural channel (:func:`colav.scenarios.islands.channel`); no
          traffic
coastal   one of the real coastlines (Trondheim, Ørland-Agdenes, Froan: the coastal
          scenarios with their synthetic traffic), drawn uniformly
empty     a straight or curved path of ``empty_path_length`` and nothing else: plain path
          following, where the shipped agents drift 13-22 deg off the path
slow      the training sea with the own ship started on the path heading at ``U0 ~
          U(slow_speed)`` (below full thrust) and the traffic timed for that speed
          (``TrafficConfig.own_nominal_speed = U0``)
========  =================================================================================

Speed reference (``EnvConfig.speed_reference``, off by default): every world carries
``speed_reference`` [m/s], read by the core: ``U0`` in the ``slow`` part, the case's own start
speed in ``random`` and ``reactive``, None (the env's ``u_max``, full thrust) elsewhere.

Seeds of the ``random`` and ``reactive`` parts: case ``index`` of generator seed ``seed``
(:func:`colav.suites.random_encounters.random_case`) with ``seed ~ U{random_seeds}``
(default 10,000,000 .. 1,999,999,999) and ``index ~ U{0 .. random_index_count - 1}``: never
seed 0, whose cases 0-499 are the ``random`` suite, nor seed 5,000,000, whose cases are the
acceptance and validation sets of ``colav.evaluation.acceptance_v2`` (``RANDOM_SUITE_SEED``),
nor any other seed below 10,000,000 (:data:`RESERVED_SEEDS`; the tests check
acceptance_v2's seeds against it).

Every draw comes from the RNG that ``build`` gets (the env's ``reset(seed)``): the same seed
gives the same episode. ``last_params`` records the part and its draws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from colav.baselines.traffic import check_mix, draw_behaviours, plan_traffic, planner_factory
from colav.config import ConfigError, check_interval, check_range, override
from colav.dynamics.cybership2 import VesselState
from colav.geometry import wrap_angle
from colav.scenarios import islands as land
from colav.scenarios.random_sea import MovingObstaclesScenario
from colav.world.obstacles import StaticPolygons, TargetShips
from colav.world.path import Path, random_training_path
from colav.world.world import World

PARTS = ("sea", "random", "reactive", "islands", "channel", "coastal", "empty", "slow")
"""The parts in their canonical (drawing) order; part ``p`` has the weight ``MixConfig.w_p``."""

COASTAL_AREAS = ("trondheim", "orland_agdenes", "froan")
"""The real-coastline scenarios of the ``coastal`` part (colav.scenarios.coastal)."""

RESERVED_SEEDS = (0, 10_000_000)
"""Generator seeds ``[low, high)`` of the ``random`` generator that training never draws: seed 0
is the ``random`` suite (cases 0-499), 5,000,000 the acceptance and validation cases of
``colav.evaluation.acceptance_v2`` (``RANDOM_SUITE_SEED``), and the rest is left free for
later held-out sets."""


@dataclass(frozen=True)
class MixConfig:
    """Options of :class:`MixedScenario` (the env's ``scenario_options``). The weights are
    episode probabilities before normalisation [-]; their default shares are colav choices
    (docs/training-v2.md gives the reasons)."""

    w_sea: float = 0.25
    """Weight of the training sea [-]. Source: colav choice: the thesis distribution stays the
    largest single part (a quarter) so that what the agents do well is kept."""
    w_random: float = 0.15
    """Weight of the non-reacting ``random`` encounters [-]. Source: colav choice (issue [2.7]:
    multi-ship scenes, every class, several own speeds)."""
    w_reactive: float = 0.2
    """Weight of the encounters with reactive targets [-]. Source: colav choice (issue [2.7]:
    stand-on behaviour is learnt only where the other ship gives way)."""
    w_islands: float = 0.08
    """Weight of the procedural islands [-]. Source: colav choice."""
    w_channel: float = 0.07
    """Weight of the procedural channel [-]. Source: colav choice."""
    w_coastal: float = 0.05
    """Weight of the real coastlines [-]. Source: colav choice (fewer: three fixed maps, and
    they are acceptance scenarios, seen here only with fresh traffic)."""
    w_empty: float = 0.1
    """Weight of the empty sea [-]. Source: colav choice (issue [2.7]: the agents drift off
    the path when nothing is in range)."""
    w_slow: float = 0.1
    """Weight of the slow start with its speed reference [-]. Source: colav choice (issue
    [2.7]: speed is never used)."""

    random_seeds: tuple[int, int] = (10_000_000, 2_000_000_000)
    """Generator seeds drawn ``U{low .. high - 1}`` for the random and reactive parts [-];
    must not meet :data:`RESERVED_SEEDS`. Source: colav choice."""
    random_index_count: int = 5000
    """Case indices drawn ``U{0 .. count - 1}`` per seed [-]. Source: colav choice."""
    random_max_targets: int = 3
    """Most targets of a generated encounter [-]. Source: the ``random`` suite's 3."""
    random_own_speeds: tuple[float, ...] = (5.0, 7.5, 10.0)
    """Own start speeds of the generated encounters [m/s]. Source: the ``random`` suite's
    (colav.suites.random_encounters.OWN_SPEEDS)."""
    reactive_share: float = 0.5
    """Probability that a target of the reactive part is reactive [-] (at least one is).
    Source: colav choice (half give way, half do not)."""
    behaviour_mix: dict[str, float] = field(default_factory=lambda: {"rules": 0.5,
                                                                     "sbmpc": 0.5})
    """Weights of the reactive targets' planners over "rules", "sbmpc", "vo" [-]. Source:
    colav choice (issue [2.5]'s two COLREG-aware planners, equally)."""

    land_path_length: float = 6000.0
    """Chord length of the islands' and the channel's path [m]. Source: colav choice."""
    land_clearance: float = 200.0
    """Smallest distance from the path to procedural land [m]. Source: colav choice (two own
    hull lengths plus a turning margin; the coastal paths keep 50 m)."""
    island_count: tuple[int, int] = (3, 8)
    """Number of islands, drawn ``U{low .. high}`` [-]. Source: colav choice."""
    island_radius: tuple[float, float] = (100.0, 500.0)
    """Island radius [m], uniform. Source: colav choice (the training sea's circles: 50-250)."""
    island_spread: float = 600.0
    """Extra distance of an island's centre beyond clearance + radius, ``U(0, spread)`` [m].
    Source: colav choice (islands within the 1.5 km sensor range)."""
    channel_half_width: tuple[float, float] = (300.0, 700.0)
    """Channel half width at the path, uniform [m]. Source: colav choice (fjord narrows)."""
    channel_wiggle: float = 0.3
    """Relative amplitude of the bank's sine undulation [-], below 1 - land_clearance /
    channel_half_width[0]. Source: colav choice."""
    channel_bank_depth: float = 500.0
    """Width of each bank strip [m]. Source: colav choice."""

    empty_path_length: float = 5000.0
    """Chord length (start to goal) of the empty-sea paths [m]; a curved path is longer along
    its arc. Source: issue [2.7]'s acceptance (5 km paths)."""
    empty_curved_share: float = 0.5
    """Share of curved (random smooth) paths in the empty part; the rest are straight [-].
    Source: issue [2.7] ("straight and curved paths")."""
    start_heading_spread: float = 30.0
    """Start heading = path angle + U(-a, a) in the islands, channel and empty parts [deg].
    Source: colav choice."""
    slow_speed: tuple[float, float] = (3.0, 10.0)
    """Own start speed = speed reference of the slow part, uniform [m/s]. Source: issue
    [2.7]'s example U(3, 10)."""

    def __post_init__(self):
        own = "MixConfig"
        for p in PARTS:
            check_range(own, f"w_{p}", getattr(self, f"w_{p}"), 0.0, 1e6)
        if sum(float(getattr(self, f"w_{p}")) for p in PARTS) <= 0.0:
            raise ConfigError(f"{own}: the weights w_{{{','.join(PARTS)}}} must have a "
                              f"positive sum")
        lo, hi = self.random_seeds
        for name, v in (("random_seeds[0]", lo), ("random_seeds[1]", hi)):
            check_range(own, name, v, 0, 2**63 - 1, integer=True)
        if not lo < hi:
            raise ConfigError(f"{own}.random_seeds must be (low, high) with low < high, got "
                              f"{self.random_seeds!r}")
        if lo < RESERVED_SEEDS[1] and hi > RESERVED_SEEDS[0]:
            raise ConfigError(f"{own}.random_seeds {self.random_seeds!r} meets the reserved "
                              f"seeds [{RESERVED_SEEDS[0]}, {RESERVED_SEEDS[1]}) of the random "
                              f"suite, validation and acceptance")
        check_range(own, "random_index_count", self.random_index_count, 1, 10**9, integer=True)
        check_range(own, "random_max_targets", self.random_max_targets, 1, 10, integer=True)
        speeds = tuple(float(v) for v in self.random_own_speeds)
        if not speeds:
            raise ConfigError(f"{own}.random_own_speeds must list at least one speed")
        for k, v in enumerate(speeds):
            check_range(own, f"random_own_speeds[{k}]", v, 0.0, 50.0, low_open=True,
                        unit="m/s")
        object.__setattr__(self, "random_own_speeds", speeds)
        check_range(own, "reactive_share", self.reactive_share, 0.0, 1.0)
        object.__setattr__(self, "behaviour_mix",
                           check_mix(own, "behaviour_mix", self.behaviour_mix))
        check_range(own, "land_path_length", self.land_path_length, 1000.0, 1e5, unit="m")
        check_range(own, "land_clearance", self.land_clearance, 0.0, 5000.0, unit="m")
        a, b = self.island_count
        check_range(own, "island_count[0]", a, 0, 50, integer=True)
        check_range(own, "island_count[1]", b, a, 50, integer=True)
        check_interval(own, "island_radius", self.island_radius, 0.0, 1e4, low_open=True,
                       unit="m")
        check_range(own, "island_spread", self.island_spread, 0.0, 1e4, unit="m")
        check_interval(own, "channel_half_width", self.channel_half_width, 0.0, 1e4,
                       low_open=True, unit="m")
        check_range(own, "channel_wiggle", self.channel_wiggle, 0.0, 1.0, high_open=True)
        if self.channel_half_width[0] * (1.0 - self.channel_wiggle) < self.land_clearance:
            raise ConfigError(f"{own}: channel_half_width[0] x (1 - channel_wiggle) = "
                              f"{self.channel_half_width[0] * (1 - self.channel_wiggle):g} m "
                              f"must be at least land_clearance ({self.land_clearance:g} m)")
        check_range(own, "channel_bank_depth", self.channel_bank_depth, 0.0, 1e4,
                    low_open=True, unit="m")
        check_range(own, "empty_path_length", self.empty_path_length, 100.0, 1e5, unit="m")
        check_range(own, "empty_curved_share", self.empty_curved_share, 0.0, 1.0)
        check_range(own, "start_heading_spread", self.start_heading_spread, 0.0, 180.0,
                    unit="deg")
        check_interval(own, "slow_speed", self.slow_speed, 0.0, 50.0, low_open=True,
                       unit="m/s")

    @property
    def weights(self) -> dict[str, float]:
        """{part: weight} in :data:`PARTS` order (not normalised)."""
        return {p: float(getattr(self, f"w_{p}")) for p in PARTS}


class MixedScenario:
    """The v2 training mix (see the module docstring). Options: the fields of
    :class:`MixConfig`; the ``sea`` and ``slow`` parts read ``EnvConfig.traffic``."""

    name = "mixed"
    config_class = MixConfig
    uses_traffic = True
    synthetic_traffic = True
    max_episode_steps = 4000
    """Default step limit [-]: the longest part's (Ørland-Agdenes, 4000 steps)."""

    def __init__(self, env_config=None, **options):
        self.config = cfg = override(MixConfig(), options)
        self.env_config = env_config
        w = np.array(list(cfg.weights.values()))
        self.p = w / w.sum()
        self.sea = MovingObstaclesScenario(env_config)
        if cfg.w_reactive > 0:
            for b in cfg.behaviour_mix:  # a missing planner is an error now, not at reset
                planner_factory(b)
        self._coastal_cache: dict = {}
        self.map_name = None
        self.last_params: dict = {}

    @property
    def last_part(self) -> str | None:
        """The part drawn by the last ``build`` (None before the first)."""
        return self.last_params.get("part")

    def build(self, rng: np.random.Generator, cfg) -> World:
        part = PARTS[int(rng.choice(len(PARTS), p=self.p))]
        self.map_name = None
        world, params = getattr(self, f"_{part}")(rng, cfg)
        u_ref = getattr(world, "speed_reference", None)
        self.last_params = {"part": part, **params, "speed_reference": u_ref}
        return world

    # -- parts ------------------------------------------------------------------------------
    def _sea(self, rng, cfg):
        world = self.sea.build(rng, cfg)
        world.speed_reference = None
        return world, dict(self.sea.last_params)

    def _case(self, rng, cfg):
        from colav.suites.random_encounters import random_case
        from colav.suites.scenario import CaseScenario

        mc = self.config
        seed = int(rng.integers(*mc.random_seeds))
        index = int(rng.integers(0, mc.random_index_count))
        case = random_case(index, seed, max_targets=mc.random_max_targets,
                           own_speeds=mc.random_own_speeds)
        heading = float(rng.uniform(-180.0, 180.0))
        sc = CaseScenario.of(case, cfg, heading=heading)
        world = sc.build(rng, cfg)
        world.speed_reference = float(sc.last_params["own_speed"])
        return world, {"seed": seed, "index": index, "case": case.id, "heading": heading,
                       "n_targets": len(case.targets),
                       "roles": [t.role for t in case.targets]}

    def _random(self, rng, cfg):
        return self._case(rng, cfg)

    def _reactive(self, rng, cfg):
        mc = self.config
        world, params = self._case(rng, cfg)
        n = len(world.ships)
        names = draw_behaviours(rng, n, mc.reactive_share, mc.behaviour_mix)
        if all(b == "none" for b in names):  # at least one reactive target per episode
            k = int(rng.integers(0, n))
            (names[k],) = draw_behaviours(rng, 1, 1.0, mc.behaviour_mix)
        u_ref = world.speed_reference
        plan_traffic(world, names)
        world.speed_reference = u_ref
        return world, {**params, "ts_behaviour": names}

    def _start(self, rng, path: Path) -> VesselState:
        sx, sy = path.start
        spread = math.radians(self.config.start_heading_spread)
        psi = wrap_angle(path.angle(0.0) + rng.uniform(-spread, spread))
        return VesselState(sx, sy, psi, 0.0, 0.0, 0.0)

    def _land_world(self, rng, cfg, path, polygons) -> World:
        world = World(path=path, own=self._start(rng, path), hull_length=cfg.vessel.hull_length,
                      hull_beam=cfg.vessel.hull_beam, ships=TargetShips.empty(),
                      polygons=polygons)
        world.speed_reference = None
        return world

    def _islands(self, rng, cfg):
        mc = self.config
        path, polys = land.islands(rng, length=mc.land_path_length, n=mc.island_count,
                                   radius=mc.island_radius, clearance=mc.land_clearance,
                                   spread=mc.island_spread)
        return self._land_world(rng, cfg, path, polys), {"n_islands": len(polys)}

    def _channel(self, rng, cfg):
        mc = self.config
        path, polys = land.channel(rng, length=mc.land_path_length,
                                   half_width=mc.channel_half_width,
                                   depth=mc.channel_bank_depth, wiggle=mc.channel_wiggle,
                                   clearance=mc.land_clearance)
        return self._land_world(rng, cfg, path, polys), {}

    def _coastal(self, rng, cfg):
        area = COASTAL_AREAS[int(rng.integers(0, len(COASTAL_AREAS)))]
        sc = self._coastal_cache.get(area)
        if sc is None:
            from colav.envs.scenarios import scenario_class

            cls, fixed = scenario_class(area)
            sc = self._coastal_cache[area] = cls(self.env_config, **fixed)
        world = sc.build(rng, cfg)
        world.speed_reference = None
        self.map_name = getattr(sc, "map_name", None)
        return world, {"area": area, **sc.last_params}

    def _empty(self, rng, cfg):
        mc = self.config
        curved = bool(rng.random() < mc.empty_curved_share)
        if curved:
            path = random_training_path(rng, mc.empty_path_length)
        else:
            phi = rng.uniform(-math.pi, math.pi)
            d = 0.5 * mc.empty_path_length * np.array([math.cos(phi), math.sin(phi)])
            path = Path(np.array([-d, d]))
        world = self._land_world(rng, cfg, path, StaticPolygons())
        return world, {"curved": curved}

    def _slow(self, rng, cfg):
        u0 = float(rng.uniform(*self.config.slow_speed))
        sea = MovingObstaclesScenario(self.env_config, own_nominal_speed=u0)
        world = sea.build(rng, cfg)
        o = world.own
        world.own = VesselState(o.x, o.y, world.path.angle(0.0), u0, 0.0, 0.0)
        world.speed_reference = u0
        return world, {"start_speed": u0, **sea.last_params}


# -- measurement (docs/training-v2.md) ---------------------------------------------------------
def part_options(part: str, **options) -> dict:
    """``scenario_options`` of ``colav/Mixed-v0`` that draw only ``part`` (its weight 1, the
    others 0), plus ``options``."""
    if part not in PARTS:
        raise ConfigError(f"unknown part {part!r}; valid: {', '.join(PARTS)}")
    return {**{f"w_{p}": float(p == part) for p in PARTS}, **options}


def _policy_env(policy: str) -> dict:
    """The reward design (and its options) a policy's observation expects: a shipped agent's
    own (its ``agent.json`` training config; the COLREG term, which the observation does not
    see, left out), else the qualitative design."""
    import json

    from colav.agents import AGENT_DIR

    meta = AGENT_DIR / policy / "agent.json"
    if not meta.is_file():
        return {"reward": "qualitative"}
    d = json.loads(meta.read_text(encoding="utf-8"))
    opts = dict(d["config"]["train"].get("env_kwargs", {}).get("reward_options", {}))
    opts.pop("colreg", None)
    return {"reward": d["reward"], "reward_options": opts}


def measure_parts(policies, episodes: int = 50, parts=PARTS, seed: int = 0) -> list[dict]:
    """Success, collision, grounding and mean |CTE| of each policy on ``episodes`` episodes
    (reset seeds ``seed .. seed + episodes - 1``) of each part alone (no training; the
    thesis observation, speed reference off). One row per (part, policy)."""
    from colav.evaluation.batch_rollout import record_episodes
    from colav.evaluation.records import episode_statistics

    rows = []
    for part in parts:
        for pol in policies:
            kw = {"scenario": "mixed", "scenario_options": part_options(part), **_policy_env(pol)}
            recs = record_episodes(kw, pol, range(seed, seed + episodes))
            st = [episode_statistics(r) for r in recs]
            n = len(st)
            rows.append({"part": part, "policy": pol, "episodes": n,
                         "success": sum(s["success"] for s in st) / n,
                         "collision": sum(s["ship_collision"] for s in st) / n,
                         "grounding": sum(bool(s["grounding"]) for s in st) / n,
                         "timeout": sum(s["truncated"] for s in st) / n,
                         "mean_cte": float(np.mean([s["mean_abs_cte"] for s in st])),
                         "progress": float(np.mean([s["progress"] for s in st]))})
    return rows


def _main(argv=None) -> None:
    import argparse
    import json

    ap = argparse.ArgumentParser(prog="python -m colav.scenarios.mixed",
                                 description="the policies on each part of colav/Mixed-v0")
    ap.add_argument("--policies", default="qualitative,risk,hold_course,sbmpc")
    ap.add_argument("--parts", default=",".join(PARTS))
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="also write the rows to this file")
    a = ap.parse_args(argv)
    rows = []
    print("| part | policy | episodes | success | collision | grounding | timeout | mean CTE [m] "
          "| progress |")
    print("|---|---|---|---|---|---|---|---|---|")
    for part in a.parts.split(","):
        for pol in a.policies.split(","):
            (r,) = measure_parts([pol], a.episodes, [part], a.seed)
            rows.append(r)
            print(f"| {r['part']} | {r['policy']} | {r['episodes']} | {r['success']:.0%} | "
                  f"{r['collision']:.0%} | {r['grounding']:.0%} | {r['timeout']:.0%} | "
                  f"{r['mean_cte']:.0f} | {r['progress']:.2f} |", flush=True)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    _main()
