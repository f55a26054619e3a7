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
``meta``           dict             env_id, seed, scenario, map (region name or None), policy,
                                    own hull length/beam, outcome (collision, reached_goal,
                                    truncated, steps, final progress), synthetic_traffic, ...
=================  ===============  ===========================================================

Files: ``save(path)`` writes one ``.npz`` (arrays) whose ``meta`` entry is a JSON string; ``load``
reads it back. Land polygons are not copied into the record: ``meta["map"]`` names the shipped
region so that viewers can load it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

_ARRAYS = ("t", "own", "actions", "rewards", "cte", "progress", "ship_pos", "ship_vel",
           "ship_heading", "ship_length", "ship_beam", "path", "circles")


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

    @property
    def n_steps(self) -> int:
        return len(self.actions)

    @property
    def outcome(self) -> dict:
        return self.meta.get("outcome", {})

    def save(self, path) -> Path:
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {k: np.asarray(getattr(self, k)) for k in _ARRAYS}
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
                kw = {k: data[k] for k in _ARRAYS}
                terms = {k[5:]: data[k] for k in data.files if k.startswith("term_")}
                meta = json.loads(str(data["meta"]))
        except (OSError, ValueError) as exc:
            if isinstance(exc, ValueError) and "colav episode" in str(exc):
                raise
            raise ValueError(f"{path}: cannot read episode record: {exc}") from exc
        return cls(**kw, reward_terms=terms, meta=meta)


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
