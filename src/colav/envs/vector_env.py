r"""colav's native vector env: N members of one env id stepped by the batched core.

``gymnasium.make_vec("colav/<id>", num_envs=N)`` returns a :class:`ColavVectorEnv` (every id
registers it as its ``vector_entry_point``; ``vectorization_mode="vector_entry_point"`` gives
the same). It follows the Gymnasium 1.x :class:`~gymnasium.vector.VectorEnv` API:

* ``reset(seed=s)`` seeds member ``i`` as the single env seeded ``s + i`` (a list seeds each
  member; ``None`` draws fresh seeds the first time and continues each member's RNG after);
  ``options={"reset_mask": mask}`` resets only the masked members.
* ``step(actions)`` takes ``(N, 2)`` actions and returns ``(N, 34)`` float32 observations,
  rewards, terminations and truncations ``(N,)`` and one ``info`` dict of arrays, each with its
  ``"_<key>"`` mask (Gymnasium's vector info convention); ``info["reward_terms"]`` is a dict of
  arrays.
* Autoreset (``metadata["autoreset_mode"]``): ``"next_step"`` (Gymnasium's default) resets an
  ended member on the following ``step``, ignoring its action, and returns its first observation
  with reward 0 and both flags false; ``"same_step"`` (``autoreset_mode="same_step"``, what the
  SB3 adapter uses) resets it within the step that ended it and puts the last observation and
  info in ``info["final_obs"]`` / ``info["final_info"]`` (masked by ``info["_final_obs"]``).
* A bad action raises ``ValueError`` naming the env member and leaves every member untouched.

Member ``i`` plays exactly the episodes of ``gym.make(id)`` reset with seed ``s + i`` and given
the same actions (tested bit for bit for every registered id): both are
:class:`colav.sim.batch.BatchSim`, with one member in the single env.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector.utils import batch_space

from colav.envs.colav_env import ColavEnv, check_actions
from colav.sim.batch import BatchSim

try:  # Gymnasium >= 1.1
    from gymnasium.vector import AutoresetMode

    NEXT_STEP, SAME_STEP = AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP
except ImportError:  # pragma: no cover
    NEXT_STEP, SAME_STEP = "NextStep", "SameStep"

_MODES = {"next_step": NEXT_STEP, "same_step": SAME_STEP}
INFO_KEYS = ("collision", "reached_goal", "progress", "cross_track_error", "goal_distance",
             "time")
"""Scalar info entries of every step (the single env's), as arrays over members."""


class ColavVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` members of one colav env configuration in one process.

    Args:
        num_envs: number of members N.
        autoreset_mode: ``"next_step"`` (default) or ``"same_step"``.
        scenario, reward, config, reward_options, scenario_options, overrides: as for
            :class:`~colav.envs.colav_env.ColavEnv` (every member gets the same).
    """

    metadata = {"autoreset_mode": NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, scenario: str | Any = "moving_obstacles",
                 reward: str | Any = "qualitative", config=None, render_mode: str | None = None,
                 reward_options: dict | None = None, scenario_options: dict | None = None,
                 autoreset_mode: str | Any = "next_step", **overrides: Any):
        if not (isinstance(num_envs, int | np.integer) and 1 <= num_envs <= 100_000):
            raise ValueError(f"num_envs must be an integer in [1, 100000], got {num_envs!r}")
        if render_mode is not None:
            raise ValueError("ColavVectorEnv does not render; make a single env "
                             "(gym.make(id, render_mode=...)) to watch an episode")
        mode = _MODES.get(autoreset_mode, autoreset_mode)
        if mode not in (NEXT_STEP, SAME_STEP):
            raise ValueError(f"autoreset_mode must be 'next_step' or 'same_step', got "
                             f"{autoreset_mode!r}")
        self.metadata = dict(self.metadata, autoreset_mode=mode)
        self.template = ColavEnv(scenario=scenario, reward=reward, config=config,
                                 reward_options=reward_options,
                                 scenario_options=scenario_options, **overrides)
        t = self.template
        self.num_envs = int(num_envs)
        self.config = t.config
        self.feature_names = t.feature_names
        self.single_observation_space = t.observation_space
        self.single_action_space = t.action_space
        self.observation_space = batch_space(t.observation_space, self.num_envs)
        self.action_space = batch_space(t.action_space, self.num_envs)
        self.render_mode = None
        self.sim = BatchSim(self.num_envs, t.scenario, t.reward_fn, t.config, t.model, t.pooler,
                            (t._low, t._high))
        self._rngs: list = [None] * self.num_envs
        self._needs_reset = np.zeros(self.num_envs, bool)
        self._started = False
        self._zero = np.zeros((self.num_envs, 2))
        self.track_distance = False
        """When True, ``info["obstacle_distance"]`` holds every member's distance to the nearest
        obstacle after each reset/step (before a same-step reset), and
        :attr:`last_reset_distance` / :attr:`last_reset_info` those of the members a same-step
        autoreset restarted (what the SB3 adapter's episode statistics need)."""
        self.last_reset_info: dict = {}
        self.last_reset_distance = np.zeros(0)

    # -- API ------------------------------------------------------------------------------------
    def reset(self, *, seed: int | list | None = None, options: dict | None = None):
        n = self.num_envs
        mask = np.ones(n, bool)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], bool)
            if mask.shape != (n,):
                raise ValueError(f"options['reset_mask'] must have shape ({n},), got "
                                 f"{mask.shape}")
        elif options:
            raise ValueError(f"unknown reset options {sorted(options)}; valid: reset_mask")
        if not self._started and not mask.all():
            raise RuntimeError("the first reset() must reset every member")
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"reset(seed=list) needs {n} seeds (one per member), got "
                                 f"{len(seeds)}")
        for i in np.flatnonzero(mask):
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
            self.sim.reset_member(int(i), self._rngs[i])
        self._needs_reset[mask] = False
        self._started = True
        m = np.flatnonzero(mask) if not mask.all() else self.sim.all
        ev = self.sim.evaluate(m, self.sim.X.copy(), self._zero)
        if mask.all():
            obs, info = ev.obs, self._infos(ev)
        else:
            obs = np.zeros((n, self.n_features), np.float32)
            obs[m] = ev.obs
            info = self._infos(ev, m)
        if self.track_distance:
            d = np.zeros(n)
            d[m] = self.sim.min_obstacle_distance(m)
            info["obstacle_distance"], info["_obstacle_distance"] = d, mask
        return obs, info

    @property
    def n_features(self) -> int:
        return len(self.feature_names)

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = check_actions(actions, self.num_envs)
        sim = self.sim
        redo = self._needs_reset
        prev = sim.advance(a)
        if redo.any():
            a = a.copy()
            for i in np.flatnonzero(redo):
                sim.reset_member(int(i), self._rngs[i])
                prev[:, i] = sim.X[:, i]
            a[redo] = 0.0
        ev = sim.evaluate(sim.all, prev, a)
        terminated = ev.collision | ev.reached
        truncated = sim.steps >= self.config.max_episode_steps
        rewards = ev.terms.total.astype(np.float64)
        infos = self._infos(ev)
        if redo.any():
            rewards[redo] = 0.0
            terminated[redo] = False
            truncated[redo] = False
        ended = terminated | truncated
        obs = ev.obs
        if self.track_distance:
            infos["obstacle_distance"] = self.sim.min_obstacle_distance(sim.all)
            infos["_obstacle_distance"] = np.ones(self.num_envs, bool)
        if self.metadata["autoreset_mode"] == SAME_STEP and ended.any():
            idx = np.flatnonzero(ended)
            final_obs = obs[idx].copy()
            for i in idx:
                sim.reset_member(int(i), self._rngs[i])
            ev2 = sim.evaluate(idx, sim.X.copy(), self._zero)
            self.last_reset_info = self._infos(ev2, idx)
            if self.track_distance:
                self.last_reset_distance = sim.min_obstacle_distance(idx)
            obs = obs.copy()
            obs[idx] = ev2.obs
            fo = np.empty(self.num_envs, object)
            fi = np.empty(self.num_envs, object)
            for k, i in enumerate(idx):
                fo[i] = final_obs[k]
                fi[i] = _member_info(infos, i)
            infos["final_obs"], infos["_final_obs"] = fo, ended.copy()
            infos["final_info"], infos["_final_info"] = fi, ended.copy()
            self._needs_reset[:] = False
        else:
            self._needs_reset = ended
        return obs, rewards, terminated, truncated, infos

    def close_extras(self, **kwargs):
        self.template.close()

    # -- internals ------------------------------------------------------------------------------
    def _infos(self, ev, m=None) -> dict:
        n = self.num_envs
        nav = ev.nav
        vals = {"collision": ev.collision, "reached_goal": ev.reached, "progress": nav.progress,
                "cross_track_error": nav.cross_track_error,
                "goal_distance": nav.goal_distance, "time": self.sim.time[ev.m]}
        mask = np.ones(n, bool) if m is None else np.isin(np.arange(n), m)
        info: dict = {}
        for k, v in vals.items():
            if m is None:
                info[k] = np.array(v)
            else:
                full = np.zeros(n, np.asarray(v).dtype)
                full[m] = v
                info[k] = full
            info["_" + k] = mask
        terms = {}
        for k in ev.terms._fields:
            v = np.asarray(getattr(ev.terms, k), float)
            if m is not None:
                full = np.zeros(n)
                full[m] = v
                v = full
            terms[k] = v
            terms["_" + k] = mask
        info["reward_terms"], info["_reward_terms"] = terms, mask
        return info


def _member_info(infos: dict, i: int) -> dict:
    """Member ``i``'s entries of a vector info dict, as the single env's info."""
    out = {k: (bool(infos[k][i]) if infos[k].dtype == bool else float(infos[k][i]))
           for k in INFO_KEYS}
    out["reward_terms"] = {k: float(v[i]) for k, v in infos["reward_terms"].items()
                           if not k.startswith("_")}
    return out


def make_vector_env(num_envs: int = 1, **kwargs) -> ColavVectorEnv:
    """The registered ``vector_entry_point`` of every colav id."""
    return ColavVectorEnv(num_envs=num_envs, **kwargs)
