"""SB3 callbacks: episode statistics, progress bar and log file, atomic checkpoints, the thesis
stopping rule, and env/learner timing."""

from __future__ import annotations

import os
import time
from collections import deque
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from colav.envs.wrappers import EPISODE_KEYS
from colav.episode_stats import is_success


class ColavCallback(BaseCallback):
    """Collects finished episodes from ``infos`` and does all per-run bookkeeping.

    * per rollout: means of the episode statistics to the SB3 logger (TensorBoard), as
      ``colav/<key>``, plus ``colav/collision_rate`` and ``colav/success_rate`` (success = goal
      reached without collision, :func:`colav.evaluation.records.is_success`), and one line in
      ``train.log``;
    * a tqdm progress bar with steps, episodes, collision and success rate (last 100 episodes);
    * a checkpoint every ``checkpoint_freq`` env steps, written atomically
      (``checkpoints/ckpt_<steps>.zip``);
    * optionally the thesis stopping rule;
    * wall time split between environment stepping (rollout collection) and learning.
    """

    def __init__(self, run_dir: Path, total_timesteps: int, checkpoint_freq: int,
                 progress_bar: bool = True, stop_rule: bool = False, stop_window: int = 500,
                 plateau_tol: float = 0.05):
        super().__init__()
        self.run_dir = Path(run_dir)
        self.total = int(total_timesteps)
        self.checkpoint_freq = int(checkpoint_freq)
        self.use_bar = progress_bar
        self.stop_rule, self.window, self.tol = stop_rule, int(stop_window), float(plateau_tol)
        self.rollout_eps: list[dict] = []
        self.recent = deque(maxlen=max(100, 2 * self.window))
        self.n_episodes = 0
        self.next_ckpt = None
        self.t_collect = self.t_learn = 0.0
        self._t_mark = None
        self.stopped_by_rule = False

    # -- lifecycle --------------------------------------------------------------------------
    def _on_training_start(self) -> None:
        start = self.model.num_timesteps
        self.next_ckpt = (start // self.checkpoint_freq + 1) * self.checkpoint_freq
        (self.run_dir / "checkpoints").mkdir(parents=True, exist_ok=True)
        self.log_file = open(self.run_dir / "train.log", "a", encoding="utf-8")
        self.bar = None
        if self.use_bar:
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, initial=start, unit="step", dynamic_ncols=True,
                            desc="colav train")
        self._last_n = start
        self._t_mark = time.perf_counter()

    def _on_rollout_start(self) -> None:
        now = time.perf_counter()
        if self._t_mark is not None:
            self.t_learn += now - self._t_mark
        self._t_mark = now

    def _on_step(self) -> bool:
        infos = self.locals.get("infos", [])
        dones = self.locals.get("dones", [])
        for info, done in zip(infos, dones):
            if done and "episode" in info:
                ep = {"reward": float(info["episode"]["r"]), "length": int(info["episode"]["l"])}
                for k in EPISODE_KEYS:
                    if k in info:
                        ep[k] = float(info[k])
                self.rollout_eps.append(ep)
                self.recent.append(ep)
                self.n_episodes += 1
        n = self.model.num_timesteps
        if self.bar is not None:
            self.bar.update(n - self._last_n)
            if dones is not None and np.any(dones):
                self.bar.set_postfix(self._postfix(), refresh=False)
        self._last_n = n
        if n >= self.next_ckpt:
            self.save_checkpoint()
            self.next_ckpt += self.checkpoint_freq
        if self.stop_rule and self._rule_met():
            self.stopped_by_rule = True
            self.log_file.write(f"stopping rule met at {n} steps, {self.n_episodes} episodes\n")
            self.log_file.flush()
            return False
        return True

    def _on_rollout_end(self) -> None:
        now = time.perf_counter()
        self.t_collect += now - self._t_mark
        self._t_mark = now
        eps, self.rollout_eps = self.rollout_eps, []
        if eps:
            keys = set().union(*eps)
            for k in sorted(keys):
                vals = [e[k] for e in eps if k in e]
                self.logger.record(f"colav/{k}", float(np.mean(vals)))
            self.logger.record("colav/collision_rate",
                               float(np.mean([e.get("collision", 0.0) for e in eps])))
            self.logger.record("colav/success_rate", _success_rate(eps))
        self.logger.record("colav/episodes", self.n_episodes)
        post = self._postfix()
        self.log_file.write(
            f"{time.strftime('%Y-%m-%dT%H:%M:%S')} steps={self.model.num_timesteps} "
            f"episodes={self.n_episodes} collision_rate={post['coll']} "
            f"success_rate={post['succ']} mean_reward={post['rew']} "
            f"t_env={self.t_collect:.1f}s t_learn={self.t_learn:.1f}s\n")
        self.log_file.flush()

    def _on_training_end(self) -> None:
        if self._t_mark is not None:
            self.t_learn += time.perf_counter() - self._t_mark
            self._t_mark = None
        if self.bar is not None:
            self.bar.set_postfix(self._postfix())
            self.bar.close()
        self.log_file.close()

    # -- helpers ----------------------------------------------------------------------------
    def _postfix(self) -> dict:
        last = list(self.recent)[-100:]
        if not last:
            return {"eps": 0, "coll": "-", "succ": "-", "rew": "-"}
        return {"eps": self.n_episodes,
                "coll": f"{np.mean([e.get('collision', 0) for e in last]):.2f}",
                "succ": f"{_success_rate(last):.2f}",
                "rew": f"{np.mean([e['reward'] for e in last]):.0f}"}

    def _rule_met(self) -> bool:
        w = self.window
        if len(self.recent) < 2 * w:
            return False
        eps = list(self.recent)
        last, prev = eps[-w:], eps[-2 * w:-w]
        if any(e.get("collision", 0.0) > 0 for e in last):
            return False
        m_last = np.mean([e["reward"] for e in last])
        m_prev = np.mean([e["reward"] for e in prev])
        return abs(m_last - m_prev) <= self.tol * (abs(m_prev) + 1.0)

    def save_checkpoint(self) -> Path:
        steps = self.model.num_timesteps
        final = self.run_dir / "checkpoints" / f"ckpt_{steps}.zip"
        tmp = final.with_name(f".tmp_ckpt_{steps}.zip")
        self.model.save(tmp)
        os.replace(tmp, final)  # atomic: a kill never leaves a half-written checkpoint
        return final


def _success_rate(eps: list[dict]) -> float:
    """Fraction of episodes that reached the goal without a collision."""
    return float(np.mean([is_success(e.get("reached_goal", 0.0) > 0.5,
                                     e.get("collision", 0.0) > 0.5) for e in eps]))


def checkpoints(run_dir) -> list[tuple[int, Path]]:
    """``(steps, path)`` of every checkpoint in ``run_dir/checkpoints``, fewest steps first."""
    ckpts = []
    for p in (Path(run_dir) / "checkpoints").glob("ckpt_*.zip"):
        try:
            ckpts.append((int(p.stem.split("_")[1]), p))
        except (IndexError, ValueError):
            continue
    return sorted(ckpts)


def latest_checkpoint(run_dir) -> Path | None:
    """The checkpoint with the most steps in ``run_dir/checkpoints`` (None if none). It may be
    unreadable (a damaged disk): :func:`colav.training.resume` then falls back to an older one."""
    ckpts = checkpoints(run_dir)
    return ckpts[-1][1] if ckpts else None
