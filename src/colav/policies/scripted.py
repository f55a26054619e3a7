r"""Scripted manoeuvres: reference policies for testing the judge on the real dynamics.

They steer on the **standard observation** (``act(obs) -> action``, like a trained agent) and
read the range of the target ships like an AIS/radar plot, through this small interface:

* ``obs[4] * pi`` -- heading error to the look-ahead point (LOS path following, as
  :class:`colav.policies.LOSPolicy`);
* ``obs[5] * pi`` -- look-ahead heading error ``alpha_p(s + Delta) - psi``; on the straight
  encounter paths it is exactly the path direction minus the heading, so holding
  ``obs[5] * pi = -offset`` holds the heading ``offset`` radians to starboard of the path;
* ``reset(env)`` (called by the rollout loop at the start of every episode, see
  :mod:`colav.policies.base`) hands the policy the env; ``act`` then reads the centre range to
  the nearest target ship from ``env.unwrapped.world``.
  Without an env the policy falls back to the sector closeness ``obs[6::3]`` (``d = S_r (1 -
  c)``), which feasibility pooling leaves at 0 for a single distant ship, so that fallback
  reacts only at a few hundred metres.

:class:`TurnAndReturn` follows the path until a target is within ``trigger`` metres, then holds
the path heading + ``turn_deg`` (positive = starboard) until the range has grown
``open_margin`` metres beyond its minimum (the target is passing clear), then returns to the
path with LOS. ``avoid_thrust`` (default: ``thrust``) is the surge command during that avoid
phase, so ``turn_deg=0, avoid_thrust=0`` is a pure speed reduction (rule 8(e), 17(a)(ii)).

They live here, not in :mod:`colav.colregs` (which stays a pure judge), because they read the
env; :mod:`colav.colregs.scripted` re-exports them for old imports. Not batched: each instance
holds one episode's manoeuvre phase.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from colav.sensing.rangefinder import SENSOR_RANGE

MIN_HELD_SPEED = 1.0
"""Start speeds [m/s] below this count as a start from rest: the policy then sails at
``thrust`` rather than holding them."""
SPEED_GAIN = 0.5
"""Surge command per m/s of speed error while holding the start speed [1/(m/s)]."""


class TurnAndReturn:
    """Follow the path, turn ``turn_deg`` when a target is within ``trigger`` m, then return.

    Parameters
    ----------
    turn_deg
        Heading offset from the path direction during the avoid phase [deg], + starboard.
    trigger
        Range to the nearest target [m] that starts the avoid phase.
    open_margin
        The avoid phase ends once the range exceeds its minimum by this much [m].
    gain, thrust
        Yaw command per radian of heading error; surge command outside the avoid phase.
    sensor_range
        Sensor range [m] of the observation fallback (no env given to :meth:`reset`).
    name
        Display name (default from the turn and trigger).
    avoid_thrust
        Surge command during the avoid phase (default ``thrust``).
    hold_speed
        Keep the speed the own ship starts with ("no action" keeps course and speed, rule 17):
        when an episode starts between :data:`MIN_HELD_SPEED` and just below the full-thrust
        speed, the surge command holds that speed (steady-state thrust plus a proportional
        term) instead of ``thrust``; from rest or at full speed it is ``thrust`` (so the
        thesis encounters, which start at full speed, are unchanged). Needs the env.
    """

    batched = False

    def __init__(self, turn_deg: float = 35.0, trigger: float = 1450.0, open_margin: float = 50.0,
                 gain: float = 3.0, thrust: float = 1.0, sensor_range: float = SENSOR_RANGE,
                 name: str | None = None, avoid_thrust: float | None = None,
                 hold_speed: bool = True):
        self.turn = math.radians(turn_deg)
        self.avoid_thrust = float(thrust if avoid_thrust is None else avoid_thrust)
        self.manoeuvres = self.turn != 0.0 or self.avoid_thrust != float(thrust)
        self.trigger, self.open_margin = float(trigger), float(open_margin)
        self.gain, self.thrust, self.sensor_range = float(gain), float(thrust), float(sensor_range)
        self.name = name or f"turn{turn_deg:+g}@{trigger:g}m"
        self.hold_speed = bool(hold_speed)
        self.reset()

    def reset(self, env: Any = None) -> None:
        """Start a new episode; ``env`` (any wrapper of a ColavEnv) gives the target ranges."""
        self.phase = "path"
        self.d_min = math.inf
        self._d_min = np.zeros(0)     # per ship: smallest range since it came within trigger
        self._engaged = np.zeros(0, bool)
        self._base = None if env is None else env.unwrapped
        self._speed_ref = None  # (speed [m/s], steady surge command, u_max) when holding
        if self.hold_speed and self._base is not None and self._base.world is not None:
            from colav.dynamics.cybership2 import VesselModel

            cfg = self._base.config
            model = VesselModel(cfg.vessel)
            u0 = float(self._base.world.own.u)
            if MIN_HELD_SPEED <= u0 < model.top_speed - 1e-6:
                self._speed_ref = (u0, model.thrust_for_speed(u0), float(cfg.u_max))

    def sensed_distances(self, obs) -> np.ndarray:
        """Centre range [m] to every target ship (from the env's world), or without an env the
        one nearest range the sector closeness gives (``inf`` if nothing is sensed)."""
        if self._base is not None:
            w = self._base.world
            if w is None or not len(w.ships):
                return np.zeros(0)
            d = w.ships.position - np.array([w.own.x, w.own.y])
            return np.hypot(d[:, 0], d[:, 1])
        c = float(np.max(np.asarray(obs)[6:-1:3]))
        return np.array([self.sensor_range * (1.0 - c) if c > 0.0 else math.inf])

    def sensed_distance(self, obs) -> float:
        """Centre range [m] to the nearest target ship (``inf`` if none is known)."""
        d = self.sensed_distances(obs)
        return float(np.min(d)) if len(d) else math.inf

    def act(self, obs) -> np.ndarray:
        d = self.sensed_distances(obs)
        if len(d) != len(self._engaged):
            self._d_min, self._engaged = np.full(len(d), math.inf), np.zeros(len(d), bool)
        near = d <= self.trigger
        new = near & ~self._engaged        # a ship comes within the trigger range
        self._engaged |= near
        self._d_min = np.where(self._engaged, np.minimum(self._d_min, d), self._d_min)
        self.d_min = float(np.min(self._d_min)) if len(d) else math.inf
        if self.manoeuvres and self.phase != "avoid" and new.any():
            self.phase = "avoid"           # the first ship, or a later one of a multi-ship scene
        elif self.phase == "avoid" and np.all(~self._engaged
                                              | (d > self._d_min + self.open_margin)):
            self.phase = "return"          # every ship met has passed its closest point
        if self.phase == "avoid":
            err = float(obs[5]) * math.pi + self.turn
            thrust = self.avoid_thrust
        else:
            err = float(obs[4]) * math.pi
            thrust = self.thrust
        if self._speed_ref is not None and thrust == self.thrust:
            u_ref, a_ref, u_max = self._speed_ref
            thrust = min(max(a_ref + SPEED_GAIN * (u_ref - float(obs[0]) * u_max), 0.0), 1.0)
        return np.array([thrust, min(max(self.gain * err, -1.0), 1.0)], np.float32)

    __call__ = act


SCRIPTED_POLICIES = {
    "hold_course": dict(turn_deg=0.0),
    "starboard_early": dict(turn_deg=35.0, trigger=1450.0),
    "port_early": dict(turn_deg=-35.0, trigger=1450.0),
    "cross_ahead": dict(turn_deg=-20.0, trigger=1450.0),
    "late_small_turn": dict(turn_deg=10.0, trigger=400.0),
    "stand_on_late_starboard": dict(turn_deg=60.0, trigger=300.0),
    "slow_down": dict(turn_deg=0.0, trigger=1450.0, avoid_thrust=0.0),
}
"""Named scripted policies (keyword arguments of :class:`TurnAndReturn`):

* ``hold_course`` -- LOS path following, no avoidance ("no action");
* ``starboard_early`` -- 35 deg to starboard as soon as the target is sensed within 1450 m (just
  after the latch at 1500 m),
  then back to the path (the rule 8/14/15/16 textbook manoeuvre);
* ``port_early`` -- the same turn to port;
* ``cross_ahead`` -- 20 deg to port early: passes ahead of a target crossing from starboard;
* ``late_small_turn`` -- 10 deg to starboard at 400 m (late and not readily apparent);
* ``stand_on_late_starboard`` -- stand on, then 60 deg to starboard at 300 m (rule 17(b));
* ``slow_down`` -- keep the course but cut the thrust when the target is sensed within 1450 m,
  until the range opens, then resume (lets a crossing target pass ahead).
"""


def make_scripted(name: str, **overrides) -> TurnAndReturn:
    """The scripted policy ``name`` of :data:`SCRIPTED_POLICIES`, keyword ``overrides`` applied."""
    try:
        kw = dict(SCRIPTED_POLICIES[name])
    except KeyError:
        raise ValueError(f"unknown scripted policy {name!r}; valid: {sorted(SCRIPTED_POLICIES)}"
                         ) from None
    kw.update(overrides)
    return TurnAndReturn(name=name, **kw)
