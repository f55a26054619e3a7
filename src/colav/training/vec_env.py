"""A subprocess vector env that runs several envs per worker process.

SB3's ``SubprocVecEnv`` starts one process per env. On a 2-core machine the thesis setting of
8 actors then means 9 busy processes, 8 pipe round trips per vector step and constant context
switching. :class:`GroupedSubprocVecEnv` runs ``n_envs`` envs in ``n_workers`` processes (by
default one per core), each worker stepping its group of envs in sequence, so a vector step
costs ``n_workers`` round trips. The results are identical to ``DummyVecEnv``/``SubprocVecEnv``
with the same env functions and seeds (env ``i`` still gets seed ``seed + i``): only the
placement of envs in processes changes (tested).

Semantics follow SB3's VecEnv contract: auto-reset on episode end with
``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]``.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Sequence

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import CloudpickleWrapper, VecEnv


def _worker(remote, parent_remote, fns_wrapper) -> None:
    parent_remote.close()
    envs = [fn() for fn in fns_wrapper.var]
    try:
        while True:
            cmd, data = remote.recv()
            if cmd == "step":
                out = []
                for env, action in zip(envs, data):
                    obs, reward, term, trunc, info = env.step(action)
                    done = term or trunc
                    info["TimeLimit.truncated"] = trunc and not term
                    if done:
                        info["terminal_observation"] = obs
                        obs, reset_info = env.reset()
                    else:
                        reset_info = {}
                    out.append((obs, reward, done, info, reset_info))
                remote.send(out)
            elif cmd == "reset":
                remote.send([env.reset(seed=s, **({"options": o} if o else {}))
                             for env, (s, o) in zip(envs, data)])
            elif cmd == "get_attr":
                idx, name = data
                remote.send([getattr(envs[i], name) for i in idx])
            elif cmd == "set_attr":
                idx, name, value = data
                for i in idx:
                    setattr(envs[i], name, value)
                remote.send(None)
            elif cmd == "env_method":
                idx, name, args, kwargs = data
                remote.send([getattr(envs[i], name)(*args, **kwargs) for i in idx])
            elif cmd == "is_wrapped":
                idx, cls = data
                from stable_baselines3.common.env_util import is_wrapped

                remote.send([is_wrapped(envs[i], cls) for i in idx])
            elif cmd == "close":
                for env in envs:
                    env.close()
                remote.close()
                break
            else:
                raise NotImplementedError(f"unknown command {cmd!r}")
    except KeyboardInterrupt:
        pass


class GroupedSubprocVecEnv(VecEnv):
    """Vector env with ``len(env_fns)`` envs spread over ``n_workers`` processes."""

    def __init__(self, env_fns: Sequence[Callable], n_workers: int | None = None,
                 start_method: str = "forkserver"):
        n = len(env_fns)
        n_workers = min(n, n_workers or os.cpu_count() or 1)
        bounds = np.linspace(0, n, n_workers + 1).round().astype(int)
        self.groups = [list(range(bounds[k], bounds[k + 1])) for k in range(n_workers)]
        self.where = {i: (w, j) for w, g in enumerate(self.groups) for j, i in enumerate(g)}
        ctx = mp.get_context(start_method)
        self.remotes, self.processes = [], []
        for g in self.groups:
            remote, work_remote = ctx.Pipe()
            proc = ctx.Process(target=_worker, daemon=True,
                               args=(work_remote, remote,
                                     CloudpickleWrapper([env_fns[i] for i in g])))
            proc.start()
            work_remote.close()
            self.remotes.append(remote)
            self.processes.append(proc)
        self.waiting = self.closed = False
        self.remotes[0].send(("get_attr", ([0], "observation_space")))
        obs_space = self.remotes[0].recv()[0]
        self.remotes[0].send(("get_attr", ([0], "action_space")))
        act_space = self.remotes[0].recv()[0]
        super().__init__(n, obs_space, act_space)

    # -- core -------------------------------------------------------------------------------
    def step_async(self, actions: np.ndarray) -> None:
        for remote, g in zip(self.remotes, self.groups):
            remote.send(("step", [actions[i] for i in g]))
        self.waiting = True

    def step_wait(self):
        results = [r for remote in self.remotes for r in remote.recv()]
        self.waiting = False
        obs, rews, dones, infos, self.reset_infos = zip(*results)
        return (np.stack(obs), np.array(rews, dtype=np.float32), np.array(dones, dtype=bool),
                list(infos))

    def reset(self):
        for remote, g in zip(self.remotes, self.groups):
            remote.send(("reset", [(self._seeds[i], self._options[i]) for i in g]))
        results = [r for remote in self.remotes for r in remote.recv()]
        obs, self.reset_infos = zip(*results)
        self._reset_seeds()
        self._reset_options()
        return np.stack(obs)

    def close(self) -> None:
        if self.closed:
            return
        if self.waiting:
            for remote in self.remotes:
                remote.recv()
        for remote in self.remotes:
            remote.send(("close", None))
        for proc in self.processes:
            proc.join()
        self.closed = True

    # -- attribute access ---------------------------------------------------------------------
    def _by_worker(self, indices):
        idx = self._get_indices(indices)
        per = {}
        for i in idx:
            w, j = self.where[i]
            per.setdefault(w, []).append((i, j))
        return idx, per

    def _gather(self, indices, cmd, *payload):
        idx, per = self._by_worker(indices)
        out = {}
        for w, pairs in per.items():
            self.remotes[w].send((cmd, ([j for _, j in pairs], *payload)))
            for (i, _), val in zip(pairs, self.remotes[w].recv()):
                out[i] = val
        return [out[i] for i in idx]

    def get_attr(self, attr_name, indices=None):
        return self._gather(indices, "get_attr", attr_name)

    def set_attr(self, attr_name, value, indices=None) -> None:
        _, per = self._by_worker(indices)
        for w, pairs in per.items():
            self.remotes[w].send(("set_attr", ([j for _, j in pairs], attr_name, value)))
            self.remotes[w].recv()

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return self._gather(indices, "env_method", method_name, method_args, method_kwargs)

    def env_is_wrapped(self, wrapper_class, indices=None):
        return self._gather(indices, "is_wrapped", wrapper_class)

    def get_images(self):
        return self.env_method("render")
