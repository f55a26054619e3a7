"""Multi-ship colav: a PettingZoo ``ParallelEnv`` in which any ship can be a learner (issue
[2.6]; thesis §5.2.1, reacting and learning target ships).

``parallel_env(**config)`` (PettingZoo's convention) builds
:class:`colav.multi.env.ColavParallelEnv`; its defaults give four learner ships on crossing
paths. The array core :class:`colav.multi.core.MultiShipCore` (``step_arrays``) needs no
PettingZoo; the dict API needs the ``multi`` extra (``pip install -e ".[multi]"``). ``import
colav`` does not import this package. See docs/multi.md.
"""

from __future__ import annotations

from typing import Any

from colav.multi.core import MultiShipCore, SeaConfig

__all__ = ["ColavParallelEnv", "MultiShipCore", "SeaConfig", "parallel_env"]


def parallel_env(**config: Any):
    """The multi-ship ``ParallelEnv`` (keyword arguments: those of
    :class:`~colav.multi.core.MultiShipCore`: ``scenario``, ``roles``, ``reward``,
    ``n_ships``, ``suite``, ``case``, ``heading``, ``area``, ``scenario_options``, ...)."""
    from colav.multi.env import ColavParallelEnv

    return ColavParallelEnv(**config)


def __getattr__(name: str):
    if name == "ColavParallelEnv":
        from colav.multi.env import ColavParallelEnv

        return ColavParallelEnv
    raise AttributeError(f"module 'colav.multi' has no attribute {name!r}")
