r"""The Göteborg real-encounter AIS replay.

The Danish Maritime Authority sample (STENA JUTLANDICA and TANKSKAR, 2017-07-05): real AIS,
treated as open water (no coastline, see the AIS PROVENANCE). The own ship follows the path one
of the two ships sailed; the other is replayed from its AIS track in simulation time. Contains
data from the Danish Maritime Authority that is used in accordance with the conditions for the
use of Danish public data.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from colav.config import ConfigError, check_choice, check_range, override
from colav.dynamics.cybership2 import VesselState
from colav.world.path import Path
from colav.world.world import World


@dataclass(frozen=True)
class ReplayConfig:
    """Options of :class:`GoteborgReplayScenario` (the env's ``scenario_options``)."""

    own: str = "ferry"
    """Which of the two ships the own ship replaces [-]: "ferry" (STENA JUTLANDICA) or "tanker"
    (TANKSKAR); the other is replayed from its AIS track. Source: DMA AIS sample."""
    align: str = "nominal"
    """Replay clock [-]: "nominal" (the real closest approach happens when an own ship at
    ``own_nominal_speed`` gets there) or "real" (the AIS clock). Source: colav choice."""
    own_nominal_speed: float = 8.0
    """Own-ship speed that times the nominal alignment [m/s]. Source: colav choice (80 % of
    U_max)."""
    time_jitter: float = 30.0
    """The replay is shifted by U(-a, a) each episode [s]. Source: colav choice."""
    start_jitter: float = 15.0
    """The own ship starts U(-a, a) to the side of the path start [m]. Source: colav choice."""
    heading_jitter_deg: float = 10.0
    """The initial heading is the path angle + U(-a, a) [deg]. Source: colav choice."""
    ts_behaviour: str = "none"
    """Target-ship behaviour [-]: only "none". The other ship follows its recorded AIS track
    (what it really did); a planner would make it something else than the replay. Use the
    ``ais`` suite (colav.suites, geometric cases from AIS tracks, ``ts_behaviour`` per ship)
    for recorded ships that react. Source: colav (issue [2.5])."""

    def __post_init__(self):
        own = "ReplayConfig"
        if self.ts_behaviour != "none":
            raise ConfigError(
                f"{own}.ts_behaviour must be 'none', got {self.ts_behaviour!r}: the Göteborg "
                "replay's other ship follows its recorded AIS track, and steering it by a "
                "planner would no longer replay the real encounter (for reacting ships on "
                "recorded tracks use the 'ais' suite's cases, whose ts_behaviour takes "
                "'rules', 'sbmpc', 'vo' per ship)")
        check_choice(own, "own", self.own, ("ferry", "tanker"))
        check_choice(own, "align", self.align, ("nominal", "real"))
        check_range(own, "own_nominal_speed", self.own_nominal_speed, 0.0, 50.0, low_open=True,
                    unit="m/s")
        check_range(own, "time_jitter", self.time_jitter, 0.0, 3600.0, unit="s")
        check_range(own, "start_jitter", self.start_jitter, 0.0, 1000.0, unit="m")
        check_range(own, "heading_jitter_deg", self.heading_jitter_deg, 0.0, 180.0, unit="deg")


class GoteborgReplayScenario:
    """Real close-quarters crossing from DMA AIS (Göta älv, Göteborg, 2017-07-05), open water.

    The own ship follows the path sailed by ``own`` (``"ferry"``: STENA JUTLANDICA, default, or
    ``"tanker"``: TANKSKAR); the other ship is replayed from its AIS track. With
    ``align="nominal"`` the replay clock is shifted so that the real closest approach happens when
    an own ship at ``own_nominal_speed`` along the path reaches the real ship's position at that
    moment (the own ship starts at rest and is faster than the ferry); ``align="real"`` keeps the
    AIS clock. ``time_jitter`` [s] shifts the replay uniformly at random each episode. Options:
    the fields of :class:`ReplayConfig` (strict keys).
    """

    name = "goteborg_replay"
    map_name = None
    synthetic_traffic = False
    traffic_note = ("real AIS replay (Danish Maritime Authority data, Göta älv 2017-07-05), "
                    "treated as open water")
    MMSI = {"ferry": 265410000, "tanker": 265550210}
    config_class = ReplayConfig
    uses_traffic = False
    max_episode_steps = 1500
    """Default step limit [-]."""

    def __init__(self, env_config=None, **options):
        cfg = override(ReplayConfig(), options)
        self.config = cfg
        self.own_name, self.align = cfg.own, cfg.align
        self.own_nominal_speed = float(cfg.own_nominal_speed)
        self.time_jitter = float(cfg.time_jitter)
        self.start_jitter = float(cfg.start_jitter)
        self.heading_jitter = math.radians(cfg.heading_jitter_deg)
        self.path, self.other, self.t0, self.cpa = _replay_data(cfg.own, cfg.align,
                                                                 cfg.own_nominal_speed)

    def build(self, rng: np.random.Generator, cfg) -> World:
        path = self.path
        sx, sy = path.start
        a0 = path.angle(0.0)
        lat = rng.uniform(-self.start_jitter, self.start_jitter)
        psi0 = a0 + rng.uniform(-self.heading_jitter, self.heading_jitter)
        psi0 = (psi0 + math.pi) % (2 * math.pi) - math.pi
        own = VesselState(sx - math.sin(a0) * lat, sy + math.cos(a0) * lat, psi0, 0.0, 0.0, 0.0)
        shift = rng.uniform(-self.time_jitter, self.time_jitter)
        from colav.data.ais import replay_ships

        ships = replay_ships([self.other], self.t0 + shift, default_length=self.other_length)
        return World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                     hull_beam=cfg.vessel.hull_beam, ships=ships)

    @property
    def other_length(self) -> float:
        # No length column in the sample: public particulars, STENA JUTLANDICA 183.7 m
        # (IMO 9125944); TANKSKAR, a small coastal tanker, taken as 75 m (assumption).
        return 183.7 if self.own_name == "tanker" else 75.0


@functools.cache
def _replay_data(own: str, align: str, nominal: float):
    from colav.data.ais import clean_tracks, load_ais, sample_file

    rep = load_ais(sample_file("dma"))
    tracks = {tr.mmsi: tr for tr in clean_tracks(rep, max_gap_s=120.0)}
    mine = tracks[GoteborgReplayScenario.MMSI[own]]
    other_id = [m for m in GoteborgReplayScenario.MMSI.values() if m != mine.mmsi][0]
    other = tracks[other_id]
    # Own path: the real track thinned to >= 60 m spacing (AIS jitter would make PCHIP wiggle).
    pts = [mine.xy[0]]
    for p in mine.xy[1:]:
        if np.hypot(*(p - pts[-1])) >= 60.0:
            pts.append(p)
    if np.hypot(*(mine.xy[-1] - pts[-1])) > 1.0:
        pts[-1] = mine.xy[-1]
    path = Path(np.array(pts))
    # Real CPA between the two ships (both interpolated on a common 1 s clock).
    t_lo, t_hi = max(mine.t[0], other.t[0]), min(mine.t[-1], other.t[-1])
    tt = np.arange(t_lo, t_hi, 1.0)
    d = np.hypot(*(mine.position_at(tt) - other.position_at(tt)).T)
    k = int(np.argmin(d))
    t_cpa, d_cpa = float(tt[k]), float(d[k])
    if align == "real":
        t0 = float(mine.t[0])
    else:
        s_cpa = path.closest(*mine.position_at(t_cpa))
        t0 = t_cpa - s_cpa / nominal
    return path, other, t0, {"t_utc": t_cpa, "distance": d_cpa}
