"""The PettingZoo ``ParallelEnv`` of :mod:`colav.multi` (needs the ``multi`` extra).

:class:`ColavParallelEnv` is the dict API over :class:`colav.multi.core.MultiShipCore`: agents
are the learner seats ``"ship_<k>"`` (seat order); each has the single-agent observation and
action spaces (:class:`colav.envs.colav_env.ColavEnv`). See docs/multi.md.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

try:
    from pettingzoo import ParallelEnv
except ImportError as exc:  # pragma: no cover - exercised without the extra only
    raise ImportError("colav.multi needs PettingZoo: pip install -e \".[multi]\" (or pip "
                      "install 'pettingzoo>=1.24')") from exc

from colav.multi.core import MultiShipCore

# the per-agent info entries, in the order _agent_infos unpacks them
_SCALARS = ("collision", "reached_goal", "progress", "cross_track_error", "goal_distance",
            "time")


class ColavParallelEnv(ParallelEnv):
    """Multi-ship colav as a PettingZoo ``ParallelEnv`` (keyword arguments: those of
    :class:`~colav.multi.core.MultiShipCore`).

    ``step(actions)`` needs one action for every live agent (``self.agents``); a missing or
    unknown key, an agent that has ended, or an action of the wrong shape, not finite or
    outside ``[-1, 1]^2`` raises ``ValueError`` naming the agent, before anything moves.
    ``infos[agent]`` holds the single env's step entries (``collision``, ``reached_goal``,
    ``progress``, ``cross_track_error``, ``goal_distance``, ``time``, ``reward_terms``) and, in
    the step at which the agent leaves, ``verdicts``: its judge verdicts against every other
    vessel. ``reset(options=...)`` ignores the options (PettingZoo's API test passes some).
    """

    metadata = {"name": "colav_multi_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(self, **config: Any):
        self.core = MultiShipCore(**config)
        self.possible_agents = self.core.agent_names
        self.agents: list[str] = []
        self._index = {a: k for k, a in enumerate(self.possible_agents)}
        self.render_mode = None
        c = self.core
        self._obs_spaces = {a: type(c.observation_space)(c.observation_space.low,
                                                         c.observation_space.high,
                                                         dtype=np.float32)
                            for a in self.possible_agents}
        self._act_spaces = {a: type(c.action_space)(-1.0, 1.0, (2,), dtype=np.float32)
                            for a in self.possible_agents}

    @functools.lru_cache(maxsize=None)  # noqa: B019 - PettingZoo's advice: the same object
    def observation_space(self, agent):
        return self._space(self._obs_spaces, agent)

    @functools.lru_cache(maxsize=None)  # noqa: B019
    def action_space(self, agent):
        return self._space(self._act_spaces, agent)

    def _space(self, spaces, agent):
        try:
            return spaces[agent]
        except KeyError:
            raise KeyError(f"unknown agent {agent!r}; agents: "
                           f"{', '.join(self.possible_agents)}") from None

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, info = self.core.reset(seed)
        self.agents = list(self.possible_agents)
        return (dict(zip(self.agents, obs)),
                dict(zip(self.agents, _agent_infos(info, None))))

    def step(self, actions: dict):
        if not self.agents:
            raise RuntimeError("the episode has ended (no live agents); call reset()")
        live = self.agents
        if not isinstance(actions, dict):
            raise ValueError(f"actions must be a dict agent -> action, got "
                             f"{type(actions).__name__}")
        everyone = len(live) == len(self.possible_agents)
        # the fast path: the live agents' keys exactly, stacked into one (live, 2) array in
        # agent order; anything else (a missing, unknown or ended key, a ragged or
        # badly-shaped action) goes to _check_actions, which names the agent at fault
        v = None
        if len(actions) == len(live) and actions.keys() == set(live):
            try:
                v = np.array([actions[name] for name in live], np.float64)
            except (ValueError, TypeError):
                v = None
            if v is not None and v.shape != (len(live), 2):
                v = None
        if v is None:
            v = self._check_actions(actions, live)
        if everyone:
            a, idx = v, None
        else:
            idx = [self._index[n] for n in live]
            a = np.zeros((len(self.possible_agents), 2))
            a[idx] = v
        obs, rew, term, trunc, info = self.core.step_arrays(a)
        rew, term, trunc = rew.tolist(), term.tolist(), trunc.tolist()
        if idx is None:  # every agent live: the rows in agent order
            o, ended = obs, any(term) or any(trunc)
        else:
            o = [obs[k] for k in idx]
            rew, term, trunc = ([c[k] for k in idx] for c in (rew, term, trunc))
            ended = True
        out = (dict(zip(live, o)), dict(zip(live, rew)), dict(zip(live, term)),
               dict(zip(live, trunc)), dict(zip(live, _agent_infos(info, idx))))
        self.agents = ([n for n, te, tr in zip(live, term, trunc) if not (te or tr)]
                       if ended else list(live))
        return out

    def _check_actions(self, actions: dict, live: list[str]) -> np.ndarray:
        """The live agents' actions ``(live, 2)`` in agent order, or ``ValueError`` naming the
        first agent at fault (an unknown or ended key in ``actions`` order, then a missing
        action or one of the wrong shape in agent order)."""
        for key in actions:
            if key not in self._index:
                raise ValueError(f"unknown agent {key!r} in actions; agents: "
                                 f"{', '.join(self.possible_agents)}")
            if key not in live:
                raise ValueError(f"agent {key!r} has ended; it takes no action")
        a = np.zeros((len(live), 2))
        for j, name in enumerate(live):
            if name not in actions:
                raise ValueError(f"agent {name!r} has no action (every live agent needs one)")
            v = np.asarray(actions[name], np.float64)
            if v.shape != (2,):
                raise ValueError(f"agent {name!r}: action must have shape (2,), got "
                                 f"{v.shape}")
            a[j] = v
        return a

    def render(self):
        return None

    def close(self):
        self.core.template.close()

    def state(self) -> np.ndarray:
        """Every vessel's x, y [m], heading [rad] and velocity over ground [m/s] ``(V, 5)``."""
        c = self.core
        return np.column_stack([c.P, c.H, c.Vel])


def _agent_infos(info: dict, rows) -> list[dict]:
    """The per-agent info dicts of the learner rows ``rows`` (``None``: every row), built from
    Python lists (arrays to lists once, the reward terms as one ``(agents, terms)`` list, rows
    by ``zip`` and dict displays: cheaper than indexing numpy scalars or one comprehension per
    key and agent)."""
    cols = [info[key].tolist() for key in _SCALARS]
    terms = info["reward_terms"]
    names = tuple(terms)
    trows = np.array(list(terms.values()), np.float64).reshape(len(names), -1).T.tolist()
    verdicts = info["verdicts"]
    if rows is not None:
        cols = [[c[k] for k in rows] for c in cols]
        trows = [trows[k] for k in rows]
        verdicts = [verdicts[k] for k in rows]
    out = [{"collision": c, "reached_goal": r, "progress": p, "cross_track_error": x,
            "goal_distance": g, "time": t, "reward_terms": dict(zip(names, tv))}
           for c, r, p, x, g, t, tv in zip(*cols, trows)]
    for d, v in zip(out, verdicts):
        if v is not None:
            d["verdicts"] = v
    return out
