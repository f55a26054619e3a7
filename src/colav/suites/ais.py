r"""The ``ais`` suite: the shipped real AIS tracks replayed with the own ship in a recorded ship's
place.

Data (``colav/data/files``, provenance in ``PROVENANCE.md`` there): the Danish Maritime
Authority sample of a real close-quarters crossing at Göteborg (STENA JUTLANDICA and TANKSKAR,
2017-07-05, closest approach about 380 m) and the MarineCadastre sample of four vessels in the
Boston main channel (2014-01-01 .. 07). Both are treated as open water (no coastline; the
PROVENANCE notes say why), so every case has ``synthetic_traffic=False`` and no obstacles.

Every case (:data:`ENCOUNTERS`) is built the same way (:func:`encounter_case`):

* the tracks are the loader's (:func:`colav.data.ais.load_ais`, :func:`colav.data.ais.clean_tracks`
  in a :class:`~colav.data.frames.LocalFrame` around the sample), the sizes
  :func:`colav.data.ais.replay_ships`'s (neither sample has a length column: the Göteborg ships
  get the particulars :class:`colav.scenarios.replay.GoteborgReplayScenario` uses, the Boston
  ships its 50 m default; beam 0.17 L);
* the own ship starts **at the recorded vessel's position** at the first report from which it
  is under way (SOG >= :data:`UNDERWAY`) -- for the Boston pairs, the report :data:`LEAD` m of
  track before the meeting point -- on the recorded track's course, and follows the recorded
  track thinned to waypoints at least :data:`WAYPOINT_SPACING` m apart (as the Göteborg replay
  scenario does: AIS jitter makes the smooth path wiggle);
* its start speed is the **full-thrust speed** :data:`OWN_SPEED` (10 m/s), not the recorded SOG
  (recorded in ``params``): every colav policy sails at full thrust, and the recorded speeds
  (2-8 m/s) would need a policy that holds a part thrust. So that the recorded geometry still
  happens, the other vessel's clock is shifted ("nominal" alignment, as
  ``GoteborgReplayScenario(align="nominal")``): it reaches its meeting position when the own
  ship, at 10 m/s along the recorded path, reaches the recorded vessel's;
* the other vessel is a timed ``track`` target (x north, y east, relative to the own start);
* its ``role``: under the ideal no action (own ship on the path at 10 m/s) at the judge's latch,
  the classifier's situation if the judge's rule-7 gate sees a risk of collision there, else
  ``"none"``; ``expected_manoeuvre`` follows from it
  (:func:`colav.suites.random_encounters.expected_manoeuvre`).

The meeting: at Göteborg the real closest approach of the two ships (the same instant on both
tracks). The Boston sample holds **no real encounter**: its vessels are never in the channel at
the same time (the only two tracks that overlap in time are 17.7 km apart; :func:`real_cpa`).
Its cases are therefore *paired* tracks: two passages of the main channel sailed on different
days, met at the points where the two tracks come closest while both ships are under way
(:func:`track_meeting`). The tracks and positions are recorded; the timing is not.

Attribution (required by the DMA conditions; the MarineCadastre credit as suggested):
:data:`DMA_ATTRIBUTION`, :data:`MARINECADASTRE_ATTRIBUTION`.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from colav.suites.cases import Case, OwnSpec, TargetSpec, check_case

OWN_SPEED = 10.0
"""Own start speed [m/s]: the full-thrust speed of the colav own ship. Source: colav choice
(see the module docstring)."""

WAYPOINT_SPACING = 60.0
"""Least spacing of the own path's waypoints [m]. Source: the Göteborg replay scenario."""

UNDERWAY = 1.0
"""SOG from which a recorded vessel counts as under way [m/s] (about 2 kn). Source: colav
choice."""

LEAD = 3000.0
"""Own track before a paired meeting [m] (300 s at 10 m/s: the judge's 3 km latch range).
Source: colav choice."""

AFTER = 2000.0
"""Own track after a paired meeting [m] (as ``OwnSpec.after_meeting``). Source: colav choice."""

MAX_GAP = {"dma": 120.0, "marinecadastre": 600.0}
"""``clean_tracks`` gap [s] that splits a track, per sample (DMA: the Göteborg replay's 120 s
at 5 s sampling; MarineCadastre: 10 reports at its 61 s sampling)."""

DMA_ATTRIBUTION = ("Contains data from the Danish Maritime Authority that is used in accordance "
                   "with the conditions for the use of Danish public data.")
"""The attribution the DMA conditions require (the use does not imply DMA endorsement)."""

MARINECADASTRE_ATTRIBUTION = ("AIS data: U.S. Coast Guard NAIS via MarineCadastre.gov "
                              "(BOEM/NOAA); a U.S. Government work in the public domain "
                              "(17 U.S.C. §105).")
"""The suggested credit of the MarineCadastre sample."""

_SOURCES = {
    "dma": ("Danish Maritime Authority AIS (web.ais.dk/aisdata), 2017-07-05, Göta älv at "
            "Göteborg; extract from movingpandas/qgis-trajectools sample_data/ais_dk_cpa.gpkg "
            "(commit 24088c1), colav/data/files/dma_goteborg_2017-07-05_encounter.csv. "
            + DMA_ATTRIBUTION + " Its use here does not imply any endorsement by the DMA."),
    "marinecadastre": ("MarineCadastre.gov AIS, Boston main channel, 2014-01; from "
                       "movingpandas/qgis-trajectools sample_data/ais.gpkg (commit d185ea3), "
                       "colav/data/files/marinecadastre_boston_2014-01.csv. "
                       + MARINECADASTRE_ATTRIBUTION),
}


@dataclass(frozen=True)
class Encounter:
    """One case of the suite: which recorded ships play the own ship and the target."""

    id: str
    sample: str
    """``"dma"`` or ``"marinecadastre"`` (:func:`colav.data.ais.sample_file`)."""
    own_mmsi: int
    target_mmsi: int
    own_track_start: str = ""
    """ISO UTC date-time of the own track's first report (the vessel's track that day), or
    empty if the vessel has one track."""
    target_track_start: str = ""
    meeting: str = "real"
    """``"real"``: the ships' real closest approach; ``"paired"``: the closest points of two
    tracks sailed at different times."""
    note: str = ""


ENCOUNTERS = (
    Encounter("goteborg-ferry", "dma", 265410000, 265550210, note=(
        "Own ship in STENA JUTLANDICA's place, departing down the Göta älv; TANKSKAR crosses "
        "the river (real closest approach 380 m)")),
    Encounter("goteborg-tanker", "dma", 265550210, 265410000, note=(
        "Own ship in TANKSKAR's place crossing the Göta älv; STENA JUTLANDICA comes down the "
        "river (real closest approach 380 m)")),
    Encounter("boston-head-on", "marinecadastre", 240000208, 257990100,
              "2014-01-01T04:43:53Z", "2014-01-07T04:21:30Z", "paired", note=(
                  "Own ship outbound in MMSI 240000208's track (2014-01-01); MMSI 257990100 "
                  "inbound (2014-01-07) in the same channel")),
    Encounter("boston-crossing-give-way", "marinecadastre", 255880350, 215020081,
              "2014-01-01T17:44:27Z", "2014-01-07T15:07:43Z", "paired", note=(
                  "Own ship outbound in MMSI 255880350's track (2014-01-01 evening); MMSI "
                  "215020081 (2014-01-07) crosses from starboard")),
    Encounter("boston-crossing-stand-on", "marinecadastre", 215020081, 240000208,
              "2014-01-05T09:48:32Z", "2014-01-01T04:43:53Z", "paired", note=(
                  "Own ship inbound in MMSI 215020081's track (2014-01-05 morning); MMSI "
                  "240000208 (2014-01-01, outbound) meets it fine on the port bow, on a "
                  "relative course of about 155 deg (a crossing by the judge's sectors)")),
    Encounter("boston-overtaking", "marinecadastre", 255880350, 240000208,
              "2014-01-01T17:44:27Z", "2014-01-01T04:43:53Z", "paired", note=(
                  "Own ship outbound in MMSI 255880350's track (2014-01-01 evening); MMSI "
                  "240000208, outbound the same morning, is overtaken")),
)
"""The cases, in suite order. The four Boston pairs are :func:`select_pairings`'s choice."""


# -- tracks -------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def sample_tracks(sample: str):
    """``(frame, tracks)`` of a shipped AIS sample: :func:`~colav.data.ais.load_ais` and
    :func:`~colav.data.ais.clean_tracks` (gap :data:`MAX_GAP`) in a
    :class:`~colav.data.frames.LocalFrame` around its reports."""
    from colav.data.ais import AISDataWarning, clean_tracks, load_ais, sample_file
    from colav.data.frames import LocalFrame

    rep = load_ais(sample_file(sample))
    ok = np.isfinite(rep.lat) & np.isfinite(rep.lon)
    frame = LocalFrame.around(rep.lat[ok], rep.lon[ok])
    with warnings.catch_warnings():  # the short berth tracks dropped are of no use here
        warnings.simplefilter("ignore", AISDataWarning)
        tracks = clean_tracks(rep, frame, max_gap_s=MAX_GAP[sample])
    return frame, tuple(tracks)


def _utc(iso: str) -> float:
    from datetime import datetime, timezone

    return datetime.fromisoformat(iso.replace("Z", "+00:00")).replace(
        tzinfo=timezone.utc).timestamp()


def _iso(t: float) -> str:
    from datetime import datetime, timezone

    return datetime.fromtimestamp(t, timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def find_track(sample: str, mmsi: int, start: str = ""):
    """The cleaned track of vessel ``mmsi`` in ``sample`` (the one whose first report is at
    ``start``, ISO UTC, when the vessel has several)."""
    tracks = [tr for tr in sample_tracks(sample)[1] if tr.mmsi == mmsi]
    if start:
        t0 = _utc(start)
        tracks = [tr for tr in tracks if abs(tr.t[0] - t0) < 0.5]
    if len(tracks) != 1:
        raise ValueError(f"AIS sample {sample!r}: {len(tracks)} tracks of MMSI {mmsi}"
                         + (f" starting {start}" if start else "") + "; expected one")
    return tracks[0]


def real_cpa(a, b, dt: float = 1.0):
    """``(t_utc, distance)`` of the closest approach of tracks ``a`` and ``b`` while both are
    recorded (positions interpolated on a common ``dt`` clock), or None if they never are."""
    lo, hi = max(a.t[0], b.t[0]), min(a.t[-1], b.t[-1])
    if hi < lo:
        return None
    tt = np.arange(lo, hi + 0.5 * dt, dt)
    d = np.hypot(*(a.position_at(tt) - b.position_at(tt)).T)
    k = int(np.argmin(d))
    return float(tt[k]), float(d[k])


def _speed(tr, t):
    """SOG [m/s] of track ``tr`` at times ``t`` (the reported SOG, else from the positions)."""
    if np.all(np.isfinite(tr.sog)):
        return np.interp(t, tr.t, tr.sog)
    v = np.hypot(*np.diff(tr.xy, axis=0).T) / np.diff(tr.t)
    return np.interp(t, 0.5 * (tr.t[1:] + tr.t[:-1]), v)


def track_meeting(a, b, dt: float = 10.0, lead: float = LEAD, after: float = AFTER):
    """``(t_a, t_b, distance)``: the times at which tracks ``a`` and ``b`` pass their closest
    points while both ships are under way (SOG >= :data:`UNDERWAY`), whatever the clock, with
    at least ``lead`` m of ``a``'s track before the point and ``after`` m after it (sampled
    every ``dt`` s)."""
    ta = np.arange(a.t[0], a.t[-1], dt)
    tb = np.arange(b.t[0], b.t[-1], dt)
    pa, pb = a.position_at(ta), b.position_at(tb)
    sa = np.r_[0.0, np.cumsum(np.hypot(*np.diff(pa, axis=0).T))]
    ma = (_speed(a, ta) >= UNDERWAY) & (sa >= lead) & (sa <= sa[-1] - after)
    mb = _speed(b, tb) >= UNDERWAY
    if not ma.any() or not mb.any():
        return None
    ia, ib = np.flatnonzero(ma), np.flatnonzero(mb)
    d = np.hypot(pa[ia, None, 0] - pb[None, ib, 0], pa[ia, None, 1] - pb[None, ib, 1])
    i, j = np.unravel_index(int(np.argmin(d)), d.shape)
    return float(ta[ia[i]]), float(tb[ib[j]]), float(d[i, j])


def _waypoints(xy: np.ndarray, spacing: float = WAYPOINT_SPACING) -> np.ndarray:
    """``xy`` thinned so that consecutive points are at least ``spacing`` apart (the last point
    kept, replacing a kept point closer than ``spacing``)."""
    keep = [0]
    for i in range(1, len(xy)):
        if math.dist(xy[i], xy[keep[-1]]) >= spacing:
            keep.append(i)
    if keep[-1] != len(xy) - 1:
        if len(keep) > 1 and math.dist(xy[-1], xy[keep[-1]]) < spacing:
            keep[-1] = len(xy) - 1
        else:
            keep.append(len(xy) - 1)
    return xy[keep]


# -- cases --------------------------------------------------------------------------------------
def _no_action(path, U: float, tr_t: np.ndarray, tr_xy: np.ndarray, t_end: float, preset,
               length: float, beam: float) -> dict:
    """The ideal no action: the own ship on its path at ``U``, the target on its track. At the
    latch (the first instant the centre range is within the judge's ``r_stage2``): the
    classifier's situation (``geometric_situation``), the rule-7 gate as the judge applies it
    (straight-line hull passing distance < ``r_risk``, TCPA in (0, ``t_risk``]) and the role
    (``situation``: the geometric one with a risk of collision, else ``"none"``); the closest
    approach along the tracks."""
    from colav.colregs.cpa import cpa, straight_line_clearance
    from colav.colregs.encounters import NONE, bearings, classify
    from colav.dynamics.cybership2 import VesselConfig

    t = np.arange(0.0, t_end + 0.5, 1.0)
    own = path.positions(U * t)
    ts = np.stack([np.interp(t, tr_t, tr_xy[:, 0]), np.interp(t, tr_t, tr_xy[:, 1])], -1)
    v_own = np.gradient(own, t, axis=0)
    v_ts = np.gradient(ts, t, axis=0)
    rel = ts - own
    rng = np.hypot(rel[:, 0], rel[:, 1])
    inside = np.flatnonzero(rng <= preset.r_stage2)
    k = int(inside[0]) if inside.size else int(np.argmin(rng))
    psi_os = math.atan2(v_own[k, 1], v_own[k, 0])
    psi_ts = math.atan2(v_ts[k, 1], v_ts[k, 0])
    b, a = bearings(rel[k], psi_os, psi_ts)
    u_ts = float(np.hypot(*v_ts[k]))
    geometric = classify(float(b), float(a), U, u_ts, preset)
    vc = VesselConfig()
    tcpa, dcpa = cpa(rel[k], v_ts[k] - v_own[k])
    if preset.distance_measure == "hull":
        passing = straight_line_clearance(own[k], v_own[k], psi_os, vc.hull_length,
                                          vc.hull_beam, ts[k], v_ts[k], psi_ts, length, beam)
    else:
        passing = float(dcpa)
    risk = bool(passing < preset.r_risk and 0.0 < tcpa <= preset.t_risk)
    j = int(np.argmin(rng))
    return {"situation": geometric if risk else NONE, "geometric_situation": geometric,
            "risk": risk, "passing_distance_latch": float(passing), "tcpa_latch": float(tcpa),
            "t_latch": float(t[k]), "range_latch": float(rng[k]),
            "bearing_latch": math.degrees(float(b)), "aspect_latch": math.degrees(float(a)),
            "target_speed_latch": u_ts, "t_cpa": float(t[j]), "dcpa": float(rng[j]),
            "range_t0": float(rng[0])}


def _target_size(enc: Encounter, track) -> tuple[float, float]:
    from colav.data.ais import replay_ships

    default = 50.0
    if enc.sample == "dma":
        from colav.scenarios.replay import GoteborgReplayScenario

        own = {v: k for k, v in GoteborgReplayScenario.MMSI.items()}[enc.own_mmsi]
        default = GoteborgReplayScenario(own=own).other_length
    ships = replay_ships([track], float(track.t[0]), default_length=default)
    return float(ships.lengths[0]), float(ships.beams[0])


def encounter_case(enc: Encounter, preset: str = "colav") -> Case:
    """The :class:`Case` of ``enc`` (see the module docstring)."""
    from colav.colregs.presets import PRESETS
    from colav.suites.random_encounters import expected_manoeuvre, expected_text
    from colav.world.path import Path

    frame, _ = sample_tracks(enc.sample)
    own = find_track(enc.sample, enc.own_mmsi, enc.own_track_start)
    other = find_track(enc.sample, enc.target_mmsi, enc.target_track_start)
    if enc.meeting == "real":
        hit = real_cpa(own, other)
        if hit is None:
            raise ValueError(f"{enc.id}: the two tracks are never recorded at the same time")
        t_own = t_other = hit[0]
        meet_d = hit[1]
    else:
        hit = track_meeting(own, other)
        if hit is None:
            raise ValueError(f"{enc.id}: the tracks have no meeting point under way")
        t_own, t_other, meet_d = hit
    # the own start: a report, under way, (paired) LEAD m of track before the meeting
    sog = _speed(own, own.t)
    s_rep = np.r_[0.0, np.cumsum(np.hypot(*np.diff(own.xy, axis=0).T))]
    s_meet = float(np.interp(t_own, own.t, s_rep))
    first = np.flatnonzero((sog >= UNDERWAY) & (own.t < t_own))
    i0 = int(first[0])
    i1 = len(own.t) - 1
    if enc.meeting == "paired":
        i0 = max(i0, int(np.flatnonzero(s_rep <= s_meet - LEAD)[-1]))
        i1 = int(np.flatnonzero(s_rep >= s_meet + AFTER)[0])
    origin = own.xy[i0].copy()
    wp = _waypoints(own.xy[i0:i1 + 1] - origin)
    path = Path(wp)
    s_m = path.closest(*(own.position_at(t_own) - origin))
    shift = round(t_other - s_m / OWN_SPEED, 3)  # target clock: t_sim = t_utc - shift
    t_end = 1.5 * path.length / OWN_SPEED + 60.0  # colav.suites.case_step_limit
    t_sim = other.t - shift
    lo = max(int(np.searchsorted(t_sim, 0.0, side="right")) - 1, 0)
    hi = min(int(np.searchsorted(t_sim, t_end, side="left")), len(t_sim) - 1)
    track = tuple((round(float(t_sim[i]), 3), round(float(other.xy[i, 0] - origin[0]), 3),
                   round(float(other.xy[i, 1] - origin[1]), 3)) for i in range(lo, hi + 1))
    length, beam = _target_size(enc, other)
    p = PRESETS[preset]
    na = _no_action(path, OWN_SPEED, np.array([q[0] for q in track]),
                    np.array([q[1:] for q in track]), t_end, p, length, beam)
    role = na["situation"]
    e0, n0 = frame.to_utm(origin)
    params = {
        "sample": enc.sample, "meeting": enc.meeting, "own_mmsi": enc.own_mmsi,
        "target_mmsi": enc.target_mmsi, "start_utc": _iso(float(own.t[i0])),
        "end_utc": _iso(float(own.t[i1])), "origin_utm": [float(e0), float(n0)],
        "utm_zone": frame.zone, "own_recorded_sog": float(np.median(sog[i0:i1 + 1])),
        "own_recorded_sog_start": float(sog[i0]), "own_speed": OWN_SPEED,
        "meeting_utc_own": _iso(t_own), "meeting_utc_target": _iso(t_other),
        "meeting_distance": meet_d, "clock_shift_s": round(float(shift - own.t[i0]), 3),
        "target_parked_s": max(0.0, track[0][0]), "target_length": length,
        "target_beam": beam, "no_action": na, "preset": preset,
    }
    real = real_cpa(own, other)
    params["real_cpa"] = None if real is None else {"utc": _iso(real[0]), "distance": real[1]}
    course = math.degrees(path.angle(0.0)) % 360.0
    timing = ("the real encounter, the other ship's clock shifted" if enc.meeting == "real" else
              "tracks sailed on different days, paired at their closest points (not a recorded "
              "encounter)")
    case = Case(
        suite="ais", id=enc.id, source=_SOURCES[enc.sample],
        description=(f"{enc.note}. Real AIS tracks ({timing}); own ship at MMSI {enc.own_mmsi}'s "
                     f"position at {params['start_utc']}, {OWN_SPEED:g} m/s (recorded "
                     f"{params['own_recorded_sog']:.1f} m/s); no-action closest approach "
                     f"{na['dcpa']:.0f} m at {na['t_cpa']:.0f} s; open water"),
        expected=expected_text([role]), expected_manoeuvre=expected_manoeuvre([role]),
        collision_course=na["dcpa"] < 0.5 * (length + 12.55),
        own=OwnSpec(x=0.0, y=0.0, course=course, speed=OWN_SPEED,
                    path=tuple((float(x), float(y)) for x, y in wp)),
        targets=(TargetSpec(track=track, length=length, beam=beam,
                            name=f"MMSI {enc.target_mmsi}", role=role),),
        synthetic_traffic=False, params=params)
    check_case(case)
    return case


def pairings(sample: str = "marinecadastre", min_track: float = 8000.0) -> list[dict]:
    """Every paired case of ``sample``: each ordered pair of tracks of different vessels at
    least ``min_track`` m long, met at :func:`track_meeting`; per pair its :class:`Encounter`
    and its no-action figures (``Case.params["no_action"]``)."""
    _, tracks = sample_tracks(sample)
    long = [tr for tr in tracks if np.hypot(*np.diff(tr.xy, axis=0).T).sum() >= min_track]
    out = []
    for a in long:
        for b in long:
            if a.mmsi == b.mmsi or track_meeting(a, b) is None:
                continue
            enc = Encounter(f"{a.mmsi}-{b.mmsi}", sample, a.mmsi, b.mmsi, _iso(float(a.t[0])),
                            _iso(float(b.t[0])), "paired")
            case = encounter_case(enc)
            out.append({"encounter": enc, **case.params["no_action"]})
    return out


def select_pairings(candidates=None, min_speed: float = 3.0, margin_deg: float = 2.0) -> dict:
    """The Boston choice: per COLREG class, of the :func:`pairings` whose target is under way at
    ``min_speed`` m/s or more at the latch and whose class holds ``margin_deg`` inside its
    sector (:func:`colav.suites.random_encounters.robust_class`), the one with the smallest
    no-action closest approach. Returns ``{class: candidate}``."""
    from colav.colregs.presets import PRESETS
    from colav.suites.random_encounters import robust_class

    p = PRESETS["colav"]
    best: dict = {}
    for c in pairings() if candidates is None else candidates:
        if c["situation"] == "none" or c["target_speed_latch"] < min_speed:
            continue
        if robust_class(c["bearing_latch"], c["aspect_latch"], OWN_SPEED,
                        c["target_speed_latch"], p, margin_deg) != c["situation"]:
            continue
        if c["situation"] not in best or c["dcpa"] < best[c["situation"]]["dcpa"]:
            best[c["situation"]] = c
    return best


def ais_cases() -> list[Case]:
    """The ``ais`` suite: one case per :data:`ENCOUNTERS` entry."""
    return [encounter_case(e) for e in ENCOUNTERS]


def _markdown(head: str, align: str, rows) -> str:
    return "\n".join([head, align, *rows]) + "\n"


def cases_table(cases=None) -> str:
    """The cases as a markdown table (docs/suites-random-ais.md)."""
    from colav.world.path import Path

    starts = {e.id: e.target_track_start or "same day" for e in ENCOUNTERS}
    rows = []
    for c in ais_cases() if cases is None else cases:
        p, na = c.params, c.params["no_action"]
        rows.append(
            f"| {c.id} | {p['own_mmsi']} ({p['start_utc']}) | {p['target_mmsi']} "
            f"({starts[c.id]}) | {p['meeting']} | {c.targets[0].role} | {na['dcpa']:.0f} | "
            f"{na['passing_distance_latch']:.0f} | {na['range_t0']:.0f} | "
            f"{Path(np.array(c.own.path)).length:.0f} | {p['own_recorded_sog']:.1f} |")
    return _markdown("| case | own ship (track start, UTC) | target (track start) | meeting | "
                     "role | no-action CPA [m] | passing at latch [m] | range at t = 0 [m] | "
                     "own path [m] | recorded own SOG [m/s] |",
                     "|---|---|---|---|---|---:|---:|---:|---:|---:|", rows)


def pairings_table(candidates=None) -> str:
    """:func:`pairings` as a markdown table (the Boston choice's candidates)."""
    rows = [f"| {c['encounter'].own_mmsi} ({c['encounter'].own_track_start}) | "
            f"{c['encounter'].target_mmsi} ({c['encounter'].target_track_start}) | "
            f"{c['geometric_situation']} | {'yes' if c['risk'] else 'no'} | "
            f"{c['bearing_latch']:+.0f} | {c['aspect_latch']:+.0f} | "
            f"{c['target_speed_latch']:.1f} | {c['dcpa']:.0f} | "
            f"{c['passing_distance_latch']:.0f} |"
            for c in (pairings() if candidates is None else candidates)]
    return _markdown("| own (track start) | target (track start) | class at latch | risk | "
                     "bearing | aspect | target SOG [m/s] | no-action CPA [m] | passing at "
                     "latch [m] |", "|---|---|---|---|---:|---:|---:|---:|---:|", rows)


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m colav.suites.ais",
                                 description="The ais suite's cases (markdown); --pairings: "
                                 "every Boston pairing the choice was made from.")
    ap.add_argument("--pairings", action="store_true")
    a = ap.parse_args(argv)
    print(pairings_table() if a.pairings else cases_table(), end="")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
