r"""Training mixture: the training sea plus randomised COLREG encounters (``colav/Curriculum-v0``).

Why. Agents trained on the thesis training distribution alone
(:class:`colav.scenarios.random_sea.MovingObstaclesScenario`, 17 target ships on random
courses) meet clean single-ship head-on and crossing geometries rarely, and always among other
ships. The 5 M-step agents of session 1 avoided collisions there but picked the passing side
almost at random in the COLREG suite (qualitative: 26 % / 0 % / 0 % on the thesis criterion).
The rewards rank several of the manoeuvres in the thesis' order (``colav reward-landscape``,
docs/agents.md): e.g. crossing from starboard, 35 deg starboard turn -35 vs. 35 deg port turn
-196 (qualitative return); crossing from port, port turn -284 vs. starboard turn -1022 (risk).
The mixture lets the agent meet those encounters often; the reward designs are unchanged.
(Measured outcome: it did not make the session-1 agents compliant, see docs/agents.md.)

Each ``build`` draws one component from the env RNG with probabilities ``weights``:

* ``moving_obstacles`` -- the training sea, unchanged;
* an encounter name (:data:`colav.scenarios.encounters.SPECS`) -- that encounter with **wider**
  randomisation than the test suite, so the test episodes are not training episodes: bearing
  and course ``U(-variation, +variation)`` (default 15 deg instead of the suite's 5), TS speed
  ``U(-speed_variation, +speed_variation)`` relative (default 20 %), start range
  ``U(start_range)`` (default 1500-2500 m) and the whole scene rotated by a uniform path angle.

Mixed traffic (``reactive_share``, ``behaviour_mix``; default off): each target ship is
reactive with probability ``reactive_share`` -- steered from its own bridge by a planner drawn
from ``behaviour_mix`` (:class:`colav.baselines.traffic.PlannedTargetShips`) -- in the
encounter episodes and on the training sea (where it overrides ``TrafficConfig``). The
behaviours are drawn after the geometry, so a seed gives the same scene with or without them.
Or one fixed behaviour for every target ship (``ts_behaviour``, no draw at all).

All randomness comes from the RNG passed to ``build`` (the env's ``reset(seed)``), so the same
seed gives the same episode. The evaluation harnesses never use this scenario: the training
distribution is judged on ``colav/MovingObstacles-v0`` and the COLREG suite on its own ids.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from colav.baselines.traffic import check_behaviours, check_mix, draw_behaviours, plan_traffic
from colav.config import ConfigError, check_interval, check_range, override
from colav.scenarios.encounters import MIN_START_RANGE, SPECS, EncounterScenario
from colav.scenarios.random_sea import MovingObstaclesScenario

DEFAULT_WEIGHTS = {"moving_obstacles": 0.35, "head_on": 0.15, "crossing_starboard": 0.25,
                   "crossing_port": 0.25}
"""Episode probabilities of the default mixture. Encounter episodes are 3-4 times shorter than
training-sea episodes, so about 65 % of the env steps are still on the training sea. Crossings
get the largest share: a first mixture (0.5 sea, 0.15 per head-on / crossing, 0.025 per
overtaking case) fixed head-on passing for the qualitative agent within 1 M steps but left
both crossings at 0 % after 2.5 M. The overtaking cases are left out: both session-1 agents
already pass them."""


@dataclass(frozen=True)
class CurriculumConfig:
    """Options of :class:`CurriculumScenario` (the env's ``scenario_options``)."""

    weights: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))
    """Episode probability of each component [-] ({name: weight}, normalised; names
    ``moving_obstacles`` or a :data:`~colav.scenarios.encounters.SPECS` encounter). The components
    are drawn in the canonical order (``moving_obstacles``, then the SPECS order) whatever the
    order of the mapping, so a config read back from sorted JSON draws the same episodes.
    Source: :data:`DEFAULT_WEIGHTS`."""
    variation: float = 15.0
    """Half-width of the uniform bearing and course variation of an encounter [deg]. Source:
    colav choice, 3x the COLREG suite's 5 deg."""
    speed_variation: float = 0.2
    """Half-width of the uniform relative TS speed variation of an encounter [-]. Source: colav
    choice."""
    start_range: tuple[float, float] = (MIN_START_RANGE, MIN_START_RANGE + 1000.0)
    """Uniform range of an encounter's start range [m], low >= MIN_START_RANGE (the sensor
    range). Source: colav choice (1500-2500 m)."""
    reactive_share: float | None = None
    """Probability that a target ship is reactive (a planner on its own bridge,
    colav.baselines.traffic.PlannedTargetShips), in the encounter episodes and (overriding
    TrafficConfig.reactive_share) on the training sea [-]; None: encounter targets keep course
    and the sea follows EnvConfig.traffic. Source: colav choice (issue [2.5]); None keeps the
    shipped agents' training episodes bit for bit."""
    behaviour_mix: dict[str, float] = field(default_factory=lambda: {"rules": 1.0})
    """Weights of the reactive ships' behaviours over "rules", "sbmpc", "vo" [-] (normalised;
    used when reactive_share is set). Source: colav choice, as TrafficConfig.behaviour_mix."""
    ts_behaviour: str = "none"
    """One fixed behaviour for every target ship of every episode instead of a drawn mix [-]:
    "none" (the components' own traffic), "rules", "sbmpc", "vo" or a "module:Class" planner
    (colav.baselines.traffic.PlannedTargetShips), given to the encounter's target and (as
    TrafficConfig.ts_behaviour) to the training sea; one name only, since the components have
    different numbers of ships; not with reactive_share. Source: colav choice (issue
    [2.5])."""

    def __post_init__(self):
        own = "CurriculumConfig"
        valid = COMPONENTS
        w = self.weights
        if not isinstance(w, Mapping):
            raise ConfigError(f"{own}.weights must be a mapping {{component: weight}}, got {w!r}")
        bad = [k for k in w if k not in valid]
        if bad:
            raise ConfigError(f"{own}.weights: unknown curriculum components {bad}; valid: "
                              f"{', '.join(valid)}")
        for k, v in w.items():
            check_range(own, f"weights[{k!r}]", v, 0.0)
        if not w or sum(float(v) for v in w.values()) <= 0:
            raise ConfigError(f"{own}.weights must be non-negative with a positive sum, "
                              f"got {dict(w)!r}")
        object.__setattr__(self, "weights", {k: w[k] for k in valid if k in w})
        check_range(own, "variation", self.variation, 0.0, 180.0, unit="deg")
        check_range(own, "speed_variation", self.speed_variation, 0.0, 1.0, high_open=True)
        check_interval(own, "start_range", self.start_range, MIN_START_RANGE, 1e5, unit="m")
        check_range(own, "reactive_share", self.reactive_share, 0.0, 1.0, optional=True)
        object.__setattr__(self, "behaviour_mix",
                           check_mix(own, "behaviour_mix", self.behaviour_mix))
        check_behaviours(own, "ts_behaviour", self.ts_behaviour)
        if self.ts_behaviour != "none" and self.reactive_share is not None:
            raise ConfigError(f"{own}: give either reactive_share (a drawn behaviour mix) or "
                              f"ts_behaviour (one fixed behaviour), not both")


COMPONENTS = ("moving_obstacles", *SPECS)
"""Valid curriculum components in their canonical (drawing) order."""


class CurriculumScenario:
    """Mixture of the training sea and randomised encounters (see the module docstring).

    Options (the env's ``scenario_options``, strict): the fields of :class:`CurriculumConfig`,
    ``weights`` ({component: probability}, normalised; unknown names raise an error listing
    the valid ones), ``variation`` [deg], ``speed_variation`` [-], ``start_range`` ((low, high)
    [m], low >= 1500), ``reactive_share`` and ``behaviour_mix`` (mixed traffic) or
    ``ts_behaviour`` (one fixed behaviour for every target ship). The
    training-sea component reads ``EnvConfig.traffic`` (its reactive share and mix replaced by
    these when ``reactive_share`` is set).
    """

    synthetic_traffic = True
    map_name = None
    name = "curriculum"
    config_class = CurriculumConfig
    uses_traffic = True
    max_episode_steps = 2000
    """Default step limit [-]: the training sea's."""

    def __init__(self, env_config=None, **options):
        cfg = override(CurriculumConfig(), options)
        self.config = cfg
        w = cfg.weights
        self.components = list(w)
        p = np.array([float(w[k]) for k in w])
        self.p = p / p.sum()
        self.variation, self.speed_variation = float(cfg.variation), float(cfg.speed_variation)
        self.start_range = tuple(float(v) for v in cfg.start_range)
        self.reactive_share = cfg.reactive_share
        self.behaviour_mix = dict(cfg.behaviour_mix)
        sea = {} if cfg.reactive_share is None else {"reactive_share": cfg.reactive_share,
                                                       "behaviour_mix": self.behaviour_mix}
        self.ts_behaviour = cfg.ts_behaviour
        if self.ts_behaviour != "none":
            sea["ts_behaviour"] = self.ts_behaviour
        self.sea = MovingObstaclesScenario(env_config, **sea)
        self.last_params: dict = {}

    @property
    def last_component(self) -> str | None:
        """The component drawn by the last ``build`` (None before the first)."""
        return self.last_params.get("component")

    def build(self, rng: np.random.Generator, cfg):
        comp = self.components[int(rng.choice(len(self.components), p=self.p))]
        if comp == "moving_obstacles":
            world = self.sea.build(rng, cfg)
            self.last_params = {"component": comp, **self.sea.last_params}
            return world
        sc = EncounterScenario(cfg, encounter=comp, bearing_variation=self.variation,
                               course_variation=self.variation,
                               speed_variation=self.speed_variation,
                               path_angle=float(rng.uniform(-180.0, 180.0)),
                               start_range=float(rng.uniform(*self.start_range)),
                               ts_behaviour=self.ts_behaviour)
        world = sc.build(rng, cfg)
        self.last_params = {"component": comp, **sc.last_params}
        if self.reactive_share:  # drawn after the geometry: the same seed, the same encounter
            (b,) = draw_behaviours(rng, 1, self.reactive_share, self.behaviour_mix)
            plan_traffic(world, [b])
            self.last_params["ts_behaviour"] = b
        return world
