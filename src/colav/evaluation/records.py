"""Recorded episodes: the documented exchange format of evaluation, judging, figures and video.

An :class:`EpisodeRecord` holds everything needed to judge or draw an episode without the env:

=================  ===============  ===========================================================
field              shape            meaning (SI units, world x north / y east)
=================  ===============  ===========================================================
``t``              (T+1,)           simulation time [s] of each sample (sample 0 = after reset)
``own``            (T+1, 6)         own ship x, y [m], psi [rad], u, v [m/s], r [rad/s]
``actions``        (T, 2)           action applied between samples k and k+1
``rewards``        (T,)             reward of each step
``reward_terms``   {name: (T,)}     named reward terms (path, static, dynamic, ...)
``cte``            (T+1,)           signed cross-track error [m] (+ = starboard of the path)
``progress``       (T+1,)           path progress in [0, 1]
``ship_pos``       (T+1, n, 2)      target-ship positions [m]
``ship_vel``       (T+1, n, 2)      target-ship velocities [m/s]
``ship_heading``   (T+1, n)         target-ship headings [rad]
``ship_length``    (n,)             target-ship lengths [m]
``ship_beam``      (n,)             target-ship beams [m]
``path``           (M, 2)           reference path sampled every ~10 m
``circles``        (k, 3)           static circles: x, y, radius [m]
``obstacle_dist``  (T+1,)           own-ship centre to nearest obstacle boundary [m] (inf if
                                    none; empty in older records, which did not store it)
``obs``            (T+1, F)         the observation the agent received at each sample (float32;
                                    empty in older records, which did not store it)
``meta``           dict             env_id, seed, scenario, map (region name or None), policy,
                                    own hull length/beam, outcome (collision, reached_goal,
                                    truncated, steps, final progress, mean |CTE|, return),
                                    grounding (the collision was with land),
                                    synthetic_traffic, ...
=================  ===============  ===========================================================

Statistics: :func:`episode_statistics` is the one definition of the per-episode statistics
(success, collision, progress, mean / max |CTE|, return, reward-term sums, closest distances).
``colav evaluate``, ``colav colreg-test``, the reward landscape and the training monitor
(:class:`colav.envs.wrappers.EpisodeStats`, which keeps the same per-sample arrays while it
trains) all take their numbers from it, through :func:`sample_statistics`.

Files: ``save(path)`` writes one ``.npz`` (arrays) whose ``meta`` entry is a JSON string; ``load``
reads it back. Land polygons are not copied into the record: ``meta["map"]`` names the shipped
region so that viewers can load it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from colav.episode_stats import is_success, sample_statistics  # noqa: F401 (re-exported)

_ARRAYS = ("t", "own", "actions", "rewards", "cte", "progress", "ship_pos", "ship_vel",
           "ship_heading", "ship_length", "ship_beam", "path", "circles")
_OPTIONAL = ("obstacle_dist", "obs")


@dataclass
class EpisodeRecord:
    t: np.ndarray
    own: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    cte: np.ndarray
    progress: np.ndarray
    ship_pos: np.ndarray
    ship_vel: np.ndarray
    ship_heading: np.ndarray
    ship_length: np.ndarray
    ship_beam: np.ndarray
    path: np.ndarray
    circles: np.ndarray
    reward_terms: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    obstacle_dist: np.ndarray = field(default_factory=lambda: np.zeros(0))
    obs: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), np.float32))

    @property
    def n_steps(self) -> int:
        return len(self.actions)

    @property
    def outcome(self) -> dict:
        return self.meta.get("outcome", {})

    def statistics(self) -> dict:
        """:func:`episode_statistics` of this record."""
        return episode_statistics(self)

    def save(self, path) -> Path:
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {k: np.asarray(getattr(self, k)) for k in _ARRAYS + _OPTIONAL}
        for name, values in self.reward_terms.items():
            arrays[f"term_{name}"] = np.asarray(values)
        arrays["meta"] = np.array(json.dumps(self.meta, default=_json_default))
        np.savez_compressed(path, **arrays)
        return path

    @classmethod
    def load(cls, path) -> EpisodeRecord:
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"episode file not found: {path}")
        try:
            with np.load(path, allow_pickle=False) as data:
                missing = [k for k in (*_ARRAYS, "meta") if k not in data.files]
                if missing:
                    raise ValueError(f"{path}: not a colav episode record (missing {missing})")
                kw = {k: data[k] for k in _ARRAYS + _OPTIONAL if k in data.files}
                terms = {k[5:]: data[k] for k in data.files if k.startswith("term_")}
                meta = json.loads(str(data["meta"]))
        except (OSError, ValueError) as exc:
            if isinstance(exc, ValueError) and "colav episode" in str(exc):
                raise
            raise ValueError(f"{path}: cannot read episode record: {exc}") from exc
        return cls(**kw, reward_terms=terms, meta=meta)


def episode_statistics(record: EpisodeRecord) -> dict:
    """The per-episode statistics of a record (:func:`sample_statistics`); the events
    (collision, goal, truncation, grounding) are the env's, from ``meta``."""
    o = record.outcome
    if record.ship_pos.shape[1]:
        d = np.hypot(record.ship_pos[..., 0] - record.own[:, None, 0],
                     record.ship_pos[..., 1] - record.own[:, None, 1])
        ship_dist = d.min(axis=1)
    else:
        ship_dist = np.full(len(record.t), np.inf)
    return sample_statistics(
        cte=record.cte, progress=record.progress, rewards=record.rewards,
        reward_terms=record.reward_terms, collision=o.get("collision", False),
        reached_goal=o.get("reached_goal", False), truncated=o.get("truncated", False),
        grounding=record.meta.get("grounding", False),
        obstacle_dist=record.obstacle_dist if len(record.obstacle_dist) else None,
        ship_dist=ship_dist)


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
