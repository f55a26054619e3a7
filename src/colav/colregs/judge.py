r"""The objective COLREG judge: a recorded episode -> one verdict per (own ship, target ship) pair.

Pure library code (numpy + shapely; no gym, no rewards import). Every formula, threshold and
source is in docs/colregs.md; the thresholds come from a named :mod:`~colav.colregs.presets`
preset recorded in each verdict.

Procedure for each target ship ``j``:

1. **Latch, before anyone manoeuvres.** The encounter starts at the first sample whose centre
   range is within ``r_stage2`` (the preset's latch range, independent of the own sensor). If
   the own ship (or the target) began to depart from its course or speed before that sample,
   while the range was within ``r_lookback``, and there was a risk of collision before that
   departure, the latch moves back to the onset of the departure (the verdict records it, and
   the judge warns). The situation (:func:`~colav.colregs.encounters.classify`) and the own
   reference course ``chi_0`` and speed ``U_0`` are taken at the latch and never re-evaluated.
   A ship that never comes within ``r_stage2`` gets ``applicable = False`` (and is compliant:
   nothing was asked of the own ship).
2. **Risk of collision (rule 7).** The latched ship is a COLREG encounter only if its
   no-action passing distance (both ships keep course and speed) is below ``r_risk`` with a
   TCPA in (0, ``t_risk``]. Otherwise its situation is ``none`` (``situation_reason`` says
   why): no rule flags, no no-action penalty, only the safety score.
3. **CPA.** The smallest centre range after the latch (refined inside the sample interval, where
   the relative motion is linear), and the smallest hull-to-hull clearance.
4. **Manoeuvre.** The first departure after the latch from ``chi_0`` by ``course_md`` or from
   ``U_0`` by ``speed_md``, walked back to the last sample with course and speed rates below
   ``course_rate_eps`` / ``speed_rate_eps``: the *action time/range*. The largest course
   changes to starboard and to port and the largest speed increase/reduction between latch and
   CPA are the manoeuvre magnitudes.
5. **Passing.** Passing side = the side of the own ship on which the TS is at CPA; ahead/astern
   from the bow-crossing event nearest the CPA, on either ship's heading line
   (:func:`crossing_events`).
6. **Stand-on (rule 17).** Until the give-way vessel can be seen to fail (inside ``r_stage3``
   with a predicted passing distance still below ``r_pref``) the stand-on vessel must keep
   course and speed (17(a)(i)); from then on it may act (17(a)(ii)), and in close quarters
   (``r_stage4``) any action is allowed (17(b)). A port turn for a crossing vessel on the port
   side outside close quarters is flagged (17(c)). A give-way obligation of the own ship to
   another ship during the encounter excuses a stand-on manoeuvre (``stand_on_excused``); a
   port turn only where that obligation is an overtaking one.
7. **Scores** in [0, 1] (1 = compliant), **hard violations** and the two readings (the thesis
   criterion and the COLREG score) -- see docs/colregs.md.

``compliant`` has one meaning everywhere: COLREG score >= the preset's ``compliance_threshold``
and no hard violation (``True`` for a ship never latched).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np

from colav.colregs import encounters as enc
from colav.colregs.cpa import cpa, hull_clearance, segment_min_distance, straight_line_clearance
from colav.colregs.presets import ThresholdPreset, get_preset
from colav.geometry import velocity_over_ground

NAN = float("nan")


TOL_M, TOL_DEG, TOL = 1e-6, 1e-6, 1e-9
"""Tolerances [m], [deg], [-] of every threshold test, in favour of reaching the threshold: a
scene that meets a threshold exactly (a 10 deg turn against a 10 deg limit, a range of
exactly 1500 m) gets the same verdict in every rotation, whatever the rounding of its
coordinates."""

VIOLATIONS = ("collision", "near_miss", "starboard_to_starboard", "crossed_ahead",
              "stand_on_port_turn")
"""Keys of :attr:`EncounterVerdict.violations`: the published set of hard violations (Minne
2017 / Hagen 2023; docs/colregs.md). colav's rule-17(a)(i) flag is the separate attribute
:attr:`EncounterVerdict.stand_on_manoeuvre`; both count in ``hard_violation``."""


class ManoeuvreBeforeLatchWarning(UserWarning):
    """A ship began to manoeuvre before the latch range; the latch moved back to the onset."""


@dataclass
class EncounterVerdict:
    """The judge's verdict on one (own ship, target ship) encounter. Angles in degrees."""

    ship: int
    preset: str
    applicable: bool
    situation: str = enc.NONE
    situation_reason: str = ""
    """Why the situation is what it is (e.g. the risk-of-collision gate)."""
    geometric_situation: str = enc.NONE
    """The class from the latch geometry alone, before the risk gate."""
    risk: bool = False
    """Risk of collision at the latch (rule 7): no-action passing distance < r_risk."""
    latch_time: float = NAN
    latch_range: float = NAN
    latch_bearing: float = NAN
    latch_contact_angle: float = NAN
    latch_dcpa: float = NAN
    latch_tcpa: float = NAN
    latch_passing_distance: float = NAN
    """No-action passing distance at the latch (hull or centre, by the preset) [m]."""
    manoeuvre_before_latch: bool = False
    """A manoeuvre began before the latch range and the latch moved back to its onset."""
    manoeuvre_before_latch_by: str = ""
    """Which ship's manoeuvre moved the latch: "own", "target" or ""."""
    nominal_latch_time: float = NAN
    """Time of the first sample within r_stage2 [s]."""
    cpa_time: float = NAN
    cpa_distance: float = NAN
    """Centre-to-centre distance at CPA [m]."""
    clearance: float = NAN
    """Smallest hull-to-hull distance after the latch [m] (0 = contact)."""
    cpa_bearing: float = NAN
    cpa_contact_angle: float = NAN
    manoeuvred: bool = False
    action_time: float = NAN
    action_range: float = NAN
    course_change: float = 0.0
    """Largest course alteration latch..CPA, signed (+ starboard) [deg]."""
    course_change_starboard: float = 0.0
    course_change_port: float = 0.0
    course_change_direction: str = "none"
    speed_increase: float = 0.0
    speed_reduction: float = 0.0
    passing_side: str = "none"
    """Side of the own ship on which the TS passed ("port"/"starboard")."""
    crossed: str | None = None
    """Whether the OS crossed "ahead" of the TS or "astern" of it (the bow-crossing event
    nearest the CPA, on either ship's heading line), or None."""
    bow_crossing_range: float = NAN
    """Signed distance of that crossing from the crossed ship's bow (+ = the OS ahead) [m]."""
    stand_on_action_permitted_time: float = NAN
    """First time at which the stand-on vessel may act (17(a)(ii) or 17(b)) [s]."""
    stand_on_excused: bool = False
    """The own ship, stand-on here, had a give-way obligation to another ship meanwhile."""
    stand_on_manoeuvre: bool = False
    """Hard violation of rule 17(a)(i): a course or speed change as stand-on vessel before the
    give-way vessel could be seen to fail (colav's addition to the published flags)."""
    scores: dict = field(default_factory=dict)
    penalties: dict = field(default_factory=dict)
    rules: tuple = ()
    colreg_score: float = NAN
    violations: dict = field(default_factory=dict)
    hard_violation: bool = False
    compliant: bool = True
    thesis_pass: bool = True

    def as_dict(self, flat: bool = True) -> dict:
        """Plain dict; with ``flat`` the nested scores/penalties/violations get prefixed keys."""
        d = asdict(self)
        d["rules"] = "+".join(self.rules)
        if flat:
            for group in ("scores", "penalties", "violations"):
                for k, v in d.pop(group).items():
                    d[f"{group[:-1] if group != 'penalties' else 'penalty'}_{k}"] = v
        return d


# -- helpers ---------------------------------------------------------------------------------------
def range_score(d: float, p: ThresholdPreset) -> float:
    """S_r: the range part of the safety score (piecewise linear ladder)."""
    if d >= p.r_pref:
        return 1.0
    if d >= p.r_min:
        return 1.0 - p.gamma_min * (p.r_pref - d) / (p.r_pref - p.r_min)
    if d >= p.r_nm:
        return 1.0 - p.gamma_min - p.gamma_nm * (p.r_min - d) / (p.r_min - p.r_nm)
    if d >= p.r_col:
        return 1.0 - p.gamma_min - p.gamma_nm - p.gamma_col * (p.r_nm - d) / (p.r_nm - p.r_col)
    return 0.0


def pose_score(alpha_deg: float, beta_deg: float) -> float:
    """S_theta = (1 - cos alpha)(1 - cos beta), each angle saturated at 90 deg."""
    fa = 1.0 - math.cos(math.radians(min(abs(alpha_deg), 90.0)))
    fb = 1.0 - math.cos(math.radians(min(abs(beta_deg), 90.0)))
    return fa * fb


def port_to_port(alpha_deg: float, beta_deg: float) -> float:
    """S_ptp: 1 for a clean port-to-port pass (alpha = beta = -90 deg in colav's + starboard
    convention), 0 for a clean starboard-to-starboard pass."""
    sa, sb = math.sin(math.radians(alpha_deg)), math.sin(math.radians(beta_deg))
    return ((1.0 - sa) / 2.0) ** 2 * ((1.0 - sb) / 2.0) ** 2


def starboard_penalty(stbd_deg: float, p: ThresholdPreset) -> float:
    """P_nsm = 1 - min(1, dchi_stbd / phi_SB)^4: 1 with no starboard turn, 0 from phi_SB on.

    (One public implementation inverts this, so that "no turn" gives no penalty; the regression
    test tests/test_colregs_judge.py::test_no_turn_is_penalised_on_rule14 guards it.)
    """
    x = min(1.0, max(0.0, stbd_deg) / p.starboard_limit)
    return 1.0 - x ** 4


CROSSING_DEADBAND = 1.0
"""|eta| below this [m] counts as "on the TS's centreline": moving off it is not a crossing
(so a head-on start exactly on the centreline does not depend on rounding)."""


def _ramp(x: float, p: ThresholdPreset) -> float:
    return min(1.0, max(0.0, (x - p.course_md) / (p.course_app - p.course_md)))


def _clip01(x: float) -> float:
    return min(1.0, max(0.0, float(x)))


def own_kinematics(own):
    """Course over ground [rad], speed [m/s] and world velocity ``(T, 2)`` from ``own (T, 6)``."""
    own = np.asarray(own, float)
    psi = own[:, 2]
    vx, vy = velocity_over_ground(psi, own[:, 3], own[:, 4])
    speed = np.hypot(vx, vy)
    chi = np.where(speed > 1e-6, np.arctan2(vy, vx), psi)
    return chi, speed, np.stack([vx, vy], -1)


# -- latch, risk and crossing events -----------------------------------------------------------
def _departure_onset(chi_u, speed, rate_chi, rate_u, k_from: int, k_to: int, p) -> int | None:
    """Onset of the first departure from the course and speed at ``k_from`` within
    ``[k_from, k_to]``: the first sample whose course differs by ``course_md`` or speed by
    ``speed_md``, walked back to the last sample with course and speed rates below their
    epsilons. ``None`` if the ship keeps its course and speed."""
    if k_to <= k_from:
        return None
    w = slice(k_from, k_to + 1)
    dchi = np.degrees(chi_u[w] - chi_u[k_from])
    du = speed[w] - speed[k_from]
    hit = np.flatnonzero((np.abs(dchi) >= p.course_md - TOL_DEG) | (np.abs(du) >= p.speed_md - TOL))
    if not hit.size:
        return None
    k = k_from + int(hit[0])
    while k > k_from and (rate_chi[k] > p.course_rate_eps + TOL
                          or rate_u[k] > p.speed_rate_eps + TOL):
        k -= 1
    return k


def _rates(t, chi_u, speed):
    dt = np.diff(t)
    dt = np.where(dt > 0, dt, 1.0)
    rate_chi = np.concatenate([[0.0], np.abs(np.degrees(np.diff(chi_u))) / dt])
    rate_u = np.concatenate([[0.0], np.abs(np.diff(speed)) / dt])
    return rate_chi, rate_u


def _side_changes(eta, band: float) -> list[int]:
    """Indices ``k`` of every interval ``[k, k+1]`` where ``eta`` changes side, ignoring visits
    to the dead band (a change must go from one side beyond ``band`` to the other)."""
    side = np.where(eta > band, 1, np.where(eta < -band, -1, 0))
    nz = np.flatnonzero(side)
    if nz.size < 2:
        return []
    out = []
    for c in np.flatnonzero(side[nz[1:]] != side[nz[:-1]]):
        a, b = int(nz[c]), int(nz[c + 1])
        seg = eta[a:b + 1]
        flips = np.flatnonzero(np.sign(seg[:-1]) != np.sign(seg[1:]))
        out.append(a + int(flips[0]) if flips.size else a)
    return out


def crossing_events(t, rel, psi_os, psi_ts):
    """Every bow-crossing event of an encounter: ``(time, crossed, bcr)`` tuples.

    * the own ship crosses the target's heading line: ``crossed = "ahead"`` where it does so
      ahead of the target's bow (``bcr`` = its along-track distance ahead of the target, > 0);
    * the target crosses the own ship's heading line: where it does so ahead of the own ship,
      the own ship passes astern of it (``crossed = "astern"``, ``bcr`` < 0), and vice versa.

    ``rel = p_TS - p_OS`` ``(T, 2)``; headings [rad]. Sign of ``bcr``: + = own ship ahead.
    """
    out = []
    h_ts = np.stack([np.cos(psi_ts), np.sin(psi_ts)], -1)
    h_os = np.stack([np.cos(psi_os), np.sin(psi_os)], -1)
    q = -rel
    for lat, lon, sign in (
            (-q[:, 0] * h_ts[:, 1] + q[:, 1] * h_ts[:, 0], np.sum(q * h_ts, -1), 1.0),
            (-rel[:, 0] * h_os[:, 1] + rel[:, 1] * h_os[:, 0], np.sum(rel * h_os, -1), -1.0)):
        for k in _side_changes(lat, CROSSING_DEADBAND):
            f = lat[k] / (lat[k] - lat[k + 1]) if lat[k] != lat[k + 1] else 0.0
            bcr = sign * float(lon[k] + f * (lon[k + 1] - lon[k]))
            out.append((float(t[k] + f * (t[k + 1] - t[k])), "ahead" if bcr > 0 else "astern",
                        bcr))
    return sorted(out)


class _Ship:
    """Kinematics of one target ship, shared by the set-up and the verdict."""

    def __init__(self, pos, vel, heading):
        self.pos, self.vel, self.heading = pos, vel, heading
        self.speed = np.hypot(vel[:, 0], vel[:, 1])
        self.chi = np.where(self.speed > 1e-6, np.arctan2(vel[:, 1], vel[:, 0]), heading)
        self.chi_u = np.unwrap(self.chi)


def _no_action(p, k, own, v_os, ts: _Ship, own_L, own_B, L, B):
    """``(tcpa, passing distance)`` at sample ``k`` if both ships keep course and speed; the
    distance is hull to hull or centre to centre by the preset's ``distance_measure``."""
    rel = ts.pos[k] - own[k, :2]
    tcpa, dcpa = cpa(rel, ts.vel[k] - v_os[k], future=False)
    if p.distance_measure == "centre" or not math.isfinite(tcpa):
        return tcpa, dcpa
    d = straight_line_clearance(own[k, :2], v_os[k], own[k, 2], own_L, own_B, ts.pos[k],
                                ts.vel[k], ts.heading[k], L, B)
    return tcpa, d


def _is_risk(p, tcpa, dist) -> bool:
    return bool(math.isfinite(tcpa) and TOL < tcpa <= p.t_risk + TOL and dist < p.r_risk - TOL_M)


def _setup(j, p, t, own, chi_u, speed, rate_chi, rate_u, v_os, ts: _Ship, L, B, own_L, own_B):
    """Latch, classification and risk gate of one target; ``None`` if it never comes within
    ``r_stage2``."""
    rel = ts.pos - own[:, :2]
    rng = np.hypot(rel[:, 0], rel[:, 1])
    inside = rng <= p.r_stage2 + TOL_M
    if not np.any(inside):
        return None
    k0 = int(np.argmax(inside))
    beyond = np.flatnonzero(rng[:k0] > p.lookback_range + TOL_M)
    kw = int(beyond[-1]) + 1 if beyond.size else 0
    T = len(t)
    kl, moved_by = k0, None
    ts_rate_chi, ts_rate_u = _rates(t, ts.chi_u, ts.speed)
    onsets = []
    for who, cu, sp, rc, ru in (("own", chi_u, speed, rate_chi, rate_u),
                                ("target", ts.chi_u, ts.speed, ts_rate_chi, ts_rate_u)):
        k = _departure_onset(cu, sp, rc, ru, kw, T - 1, p)
        # A departure needs a steady course and speed before it: not the first sample (the
        # ship may be mid-turn or speeding up from rest there, as at an env's start).
        if (k is not None and 0 < k < k0 and rc[k] <= p.course_rate_eps + TOL
                and ru[k] <= p.speed_rate_eps + TOL):
            onsets.append((k, who))
    risk_cache = {}

    def risk_at(k):
        if k not in risk_cache:
            risk_cache[k] = _no_action(p, k, own, v_os, ts, own_L, own_B, L, B)
        return risk_cache[k]

    # Move the latch back to the onset of a manoeuvre begun before it -- unless there was no
    # risk of collision before that manoeuvre (then the manoeuvre made the encounter).
    for k, who in sorted(onsets):
        if _is_risk(p, *risk_at(k)):
            kl, moved_by = k, who
            break
    beta, alpha = enc.bearings(rel, own[:, 2], ts.heading)
    geometric = enc.classify(float(beta[kl]), float(alpha[kl]), float(speed[kl]),
                             float(ts.speed[kl]), p)
    tcpa0, dist0 = risk_at(kl)
    risk = _is_risk(p, tcpa0, dist0)
    if risk:
        situation = geometric
        reason = ("risk of collision; geometry outside every COLREG class"
                  if geometric == enc.NONE else "risk of collision")
    else:
        situation = enc.NONE
        if not (math.isfinite(tcpa0) and tcpa0 > 0.0):
            reason = "no risk of collision: the ships are not closing at the latch"
        elif tcpa0 > p.t_risk:
            reason = (f"no risk of collision: no-action TCPA {tcpa0:.0f} s > t_risk "
                      f"{p.t_risk:g} s")
        else:
            reason = (f"no risk of collision: no-action passing distance {dist0:.0f} m >= "
                      f"r_risk {p.r_risk:g} m")
    kc = kl + int(np.argmin(rng[kl:]))
    return {"j": j, "rel": rel, "rng": rng, "k0": k0, "kl": kl, "moved_by": moved_by,
            "beta": beta, "alpha": alpha, "geometric": geometric, "situation": situation,
            "risk": risk, "reason": reason, "tcpa0": tcpa0, "dist0": dist0, "kc": kc,
            "ts": ts, "L": L, "B": B}


# -- the judge --------------------------------------------------------------------------------
def judge_arrays(t, own, ship_pos, ship_vel, ship_heading, ship_length, ship_beam,
                 own_length: float, own_beam: float, preset=None, clearance=None,
                 ships=None, warn: bool = True) -> list[EncounterVerdict]:
    """Judge trajectories given as arrays (the layout of :class:`EpisodeRecord`).

    ``clearance`` optionally gives precomputed hull clearances ``(T, n)`` (NaN where missing).
    ``ships`` restricts the verdicts to these target-ship indices. With ``warn`` a
    :class:`ManoeuvreBeforeLatchWarning` is issued for every encounter whose latch moved back
    to a manoeuvre begun before the latch range.
    """
    p = get_preset(preset)
    t = np.asarray(t, float)
    own = np.asarray(own, float)
    ship_pos = np.asarray(ship_pos, float)
    ship_vel = np.asarray(ship_vel, float)
    ship_heading = np.asarray(ship_heading, float)
    lengths = np.asarray(ship_length, float).reshape(-1)
    beams = np.asarray(ship_beam, float).reshape(-1)
    n = ship_pos.shape[1] if ship_pos.ndim == 3 else 0
    chi, speed, v_os = own_kinematics(own)
    chi_u = np.unwrap(chi)
    rate_chi, rate_u = _rates(t, chi_u, speed)
    setups = {}
    for j in range(n):
        ts = _Ship(ship_pos[:, j], ship_vel[:, j], ship_heading[:, j])
        setups[j] = _setup(j, p, t, own, chi_u, speed, rate_chi, rate_u, v_os, ts,
                           float(lengths[j]), float(beams[j]), float(own_length),
                           float(own_beam))
    # Give-way obligations of the own ship, per target: [latch time, CPA time].
    give_way = {j: (float(t[s["kl"]]), float(t[s["kc"]]), s["situation"])
                for j, s in setups.items() if s is not None and s["situation"] in enc.GIVE_WAY}
    out = []
    for j in (range(n) if ships is None else ships):
        s = setups[j]
        if s is None:
            out.append(EncounterVerdict(ship=j, preset=p.name, applicable=False,
                                        situation_reason="never within the latch range",
                                        violations=dict.fromkeys(VIOLATIONS, False)))
            continue
        clr = None if clearance is None else np.asarray(clearance, float)[:, j]
        others = [iv for i, iv in give_way.items() if i != j]
        v = _verdict(s, p, t, own, chi_u, speed, rate_chi, rate_u, v_os, float(own_length),
                     float(own_beam), clr, others)
        if warn and v.manoeuvre_before_latch:
            warnings.warn(
                f"ship {j}: the {s['moved_by']} ship began to manoeuvre before the latch range "
                f"({p.r_stage2:g} m); latched at the onset, t = {v.latch_time:.1f} s, range "
                f"{v.latch_range:.0f} m", ManoeuvreBeforeLatchWarning, stacklevel=2)
        out.append(v)
    return out


def judge_episode(record, preset=None, warn: bool = True) -> list[EncounterVerdict]:
    """Judge an :class:`~colav.evaluation.records.EpisodeRecord` (one verdict per target ship)."""
    meta = record.meta or {}
    return judge_arrays(record.t, record.own, record.ship_pos, record.ship_vel,
                        record.ship_heading, record.ship_length, record.ship_beam,
                        meta.get("own_length", 12.55), meta.get("own_beam", 2.9), preset,
                        warn=warn)


def _verdict(s, p: ThresholdPreset, t, own, chi_u, speed, rate_chi, rate_u, v_os, own_L,
             own_B, clr, other_give_way) -> EncounterVerdict:
    j, ts, rel, rng = s["j"], s["ts"], s["rel"], s["rng"]
    kl, kc, situation = s["kl"], s["kc"], s["situation"]
    beta, alpha = s["beta"], s["alpha"]
    L, B = s["L"], s["B"]
    T = len(t)
    tl, dl = cpa(rel[kl], ts.vel[kl] - v_os[kl])

    # CPA after the latch, refined inside the neighbouring sample intervals.
    t_cpa, d_cpa = float(t[kc]), float(rng[kc])
    for k0 in (kc - 1, kc):
        if k0 >= kl and k0 + 1 < T:
            sm, d = segment_min_distance(rel[k0], rel[k0 + 1])
            if d < d_cpa:
                d_cpa, t_cpa = float(d), float(t[k0] + sm * (t[k0 + 1] - t[k0]))
    b_cpa, a_cpa = math.degrees(beta[kc]), math.degrees(alpha[kc])

    # Hull clearance after the latch.
    if clr is None or np.any(np.isnan(clr[kl:])):
        c = hull_clearance(own[kl:, :2], own[kl:, 2], own_L, own_B, ts.pos[kl:],
                           ts.heading[kl:], L, B)
    else:
        c = clr[kl:]
    clearance = float(np.min(c))
    collision = clearance <= 1e-6

    # Manoeuvre between latch and CPA, against the reference course and speed at the latch.
    w = slice(kl, kc + 1)
    dchi = np.degrees(chi_u[w] - chi_u[kl])
    du = speed[w] - speed[kl]
    u0 = float(speed[kl])
    stbd = float(max(0.0, dchi.max()))
    port = float(max(0.0, (-dchi).max()))
    signed = stbd if stbd >= port else -port
    direction = ("none" if max(stbd, port) < p.course_md - TOL_DEG
                 else ("starboard" if signed > 0 else "port"))
    inc, red = float(max(0.0, du.max())), float(max(0.0, (-du).max()))
    ka = _departure_onset(chi_u, speed, rate_chi, rate_u, kl, kc, p)
    manoeuvred = ka is not None
    t_act, r_act = (float(t[ka]), float(rng[ka])) if manoeuvred else (NAN, NAN)

    # Ahead / astern: the bow-crossing event nearest the CPA, on either ship's heading line.
    events = crossing_events(t[kl:], rel[kl:], own[kl:, 2], ts.heading[kl:])
    crossed, bcr = None, NAN
    if events:
        _, crossed, bcr = min(events, key=lambda e: abs(e[0] - t_cpa))

    # -- scores -----------------------------------------------------------------------------------
    d_safe = clearance if p.distance_measure == "hull" else d_cpa
    s_r = range_score(d_safe, p)
    s_theta = pose_score(a_cpa, b_cpa)
    clear = p.pose_cutoff is not None and d_safe >= p.pose_cutoff - TOL_M
    if clear:
        s_theta = 1.0
    safety = 0.0 if collision else _clip01(p.w_range * s_r + p.w_pose * s_theta)
    r_det = float(rng[kl])
    if not manoeuvred:
        p_delay = 1.0
    elif p.delay_model == "absolute":
        r_e = min(p.r_early, r_det)
        r_l = p.r_stage3 * r_e / p.r_early
        p_delay = _clip01((r_e - r_act) / (r_e - r_l))
    elif r_det - d_cpa <= 1e-9:
        p_delay = 0.0
    else:
        p_delay = _clip01((r_det - r_act) / (r_det - d_cpa))
    dchi_abs = max(stbd, port)
    f_chi = max(0.0, 1.0 - (dchi_abs / p.course_app) ** 2)
    du_abs = max(inc, red)
    du_rel = du_abs / u0 if u0 > 1e-6 else 0.0
    f_u = (0.0 if du_abs >= p.speed_app_abs - TOL
           else max(0.0, 1.0 - (du_rel / p.speed_app_rel) ** 2))
    p_na = p.r_max * f_chi * f_u
    p_na_chi = p.r_max * f_chi
    s16 = _clip01(safety * (1.0 - p_delay) * (1.0 - p_na))
    p_ahead = 1.0 if crossed == "ahead" else 0.0
    s15 = _clip01(s16 - p.gamma_ahead_cr * p_ahead)
    # Minne's "ahead of the overtaken vessel at CPA" is a pose test: colav skips it, like the
    # pose part of the safety score, for a pass at least pose_cutoff clear.
    p_ahead_ot = 1.0 if abs(a_cpa) < 45.0 and not clear else 0.0
    s13 = _clip01(s16 - p.gamma_ahead_ot * p_ahead_ot)
    if clear:  # a pass this far clear: only its side counts
        s_ptp = 0.5 * (float(b_cpa < 0) + float(a_cpa < 0))
    else:
        s_ptp = port_to_port(a_cpa, b_cpa)
    p_sts = 1.0 - s_ptp
    p_nsm = starboard_penalty(stbd, p)
    s14 = _clip01((1.0 - p.gamma_nsm * p_nsm - p.gamma_delay * p_delay - p.gamma_sts * p_sts)
                  * (1.0 - p_na_chi))

    # Rule 17. The stand-on vessel keeps course and speed (17(a)(i)) until the give-way vessel
    # can be seen to fail -- inside r_stage3 with a predicted no-action passing distance still
    # below r_pref -- and may act from then on (17(a)(ii)); in close quarters (r_stage4) any
    # action is allowed (17(b)). A give-way obligation to another ship excuses the manoeuvre.
    r_w = rng[w]
    tc, dc = cpa(rel[w], ts.vel[w] - v_os[w], future=False)
    pred = dc - (0.5 * (own_L + L) if p.distance_measure == "hull" else 0.0)
    failing = (r_w <= p.r_stage3 + TOL_M) & (pred < p.r_pref - TOL_M) & (tc > TOL)
    permitted = np.maximum.accumulate(failing) | (r_w <= p.r_stage4 + TOL_M)
    t_w = t[w]
    # Excused: the own ship's manoeuvre began while it had to give way to another ship. A port
    # turn is excused only for an overtaking obligation (either side is lawful there): for a
    # head-on or crossing one it is no required give-way action, and 17(c) stands.
    during = [sit for a, b, sit in other_give_way if manoeuvred and a <= t_act <= b]
    excused = bool(during)
    port_excused = enc.OVERTAKING in during
    keep = ~permitted
    if situation in enc.STAND_ON and not excused and np.any(keep):
        obl_chi = float(np.max(np.abs(dchi[keep])))
        obl_up = float(np.max(np.maximum(du[keep], 0.0)))
        obl_down = float(np.max(np.maximum(-du[keep], 0.0)))
    else:
        obl_chi = obl_up = obl_down = 0.0
    p_dchi = p.r_max * _ramp(obl_chi, p)
    m_up = (u0 / (u0 + obl_up)) ** 2 if u0 > 1e-6 else 1.0
    p_down = p.r_max * obl_down / u0 if u0 > 1e-6 else 0.0
    outside_cq = r_w > p.r_stage4 + TOL_M
    port_out = float(np.max(np.maximum(-dchi[outside_cq], 0.0))) if np.any(outside_cq) else 0.0
    if port_excused:  # the turn is the other obligation's, judged there
        port_out = 0.0
    p_port = (p.gamma_port_turn * _ramp(port_out, p) if situation == enc.CROSSING_STAND_ON
              else 0.0)
    # The pose of the pass is the give-way vessel's doing: the stand-on score takes the range
    # part of the safety score only.
    safety_so = 0.0 if collision else s_r
    s17 = _clip01((safety_so - p_dchi) * m_up - p_down - p_port)
    stand_on_manoeuvre = bool(
        situation in enc.STAND_ON and (obl_chi >= p.stand_on_course_tol - TOL_DEG
                                       or (u0 > 1e-6 and max(obl_up, obl_down) / u0
                                           >= p.stand_on_speed_tol - TOL)))
    k_perm = np.flatnonzero(permitted)
    t_perm = float(t_w[k_perm[0]]) if k_perm.size else NAN

    scores = {"safety": safety, "range": s_r, "pose": s_theta, "delay": 1.0 - p_delay,
              "apparent": 1.0 - f_chi * f_u, "starboard": 1.0 - p_nsm, "port_to_port": s_ptp,
              "r13": s13, "r14": s14, "r15": s15, "r16": s16, "r17": s17}
    penalties = {"delay": p_delay, "non_apparent": p_na, "non_apparent_course": p_na_chi,
                 "ahead_crossing": p_ahead, "ahead_overtaking": p_ahead_ot,
                 "starboard_to_starboard": p_sts, "non_starboard": p_nsm,
                 "stand_on_course": p_dchi, "stand_on_speed_up": 1.0 - m_up,
                 "stand_on_slow_down": p_down, "stand_on_port_turn": p_port}
    rules = enc.APPLICABLE_RULES[situation]
    colreg_score = min(scores[r] for r in rules) if rules else safety
    violations = {
        "collision": bool(collision),
        "near_miss": bool(d_safe < p.r_nm - TOL_M),
        "starboard_to_starboard": bool(situation == enc.HEAD_ON and b_cpa > 0
                                       and not collision),
        "crossed_ahead": bool(situation == enc.CROSSING_GIVE_WAY and crossed == "ahead"
                              and not collision),
        "stand_on_port_turn": bool(situation == enc.CROSSING_STAND_ON
                                   and port_out >= p.port_turn_limit - TOL_DEG),
    }
    hard = any(violations.values()) or stand_on_manoeuvre
    if s["geometric"] == enc.HEAD_ON:
        thesis = not collision and b_cpa < 0
    elif s["geometric"] in (enc.CROSSING_GIVE_WAY, enc.CROSSING_STAND_ON):
        thesis = not collision and crossed != "ahead"
    else:
        thesis = not collision
    return EncounterVerdict(
        ship=j, preset=p.name, applicable=True, situation=situation,
        situation_reason=s["reason"], geometric_situation=s["geometric"], risk=s["risk"],
        latch_time=float(t[kl]), latch_range=r_det, latch_bearing=math.degrees(beta[kl]),
        latch_contact_angle=math.degrees(alpha[kl]), latch_dcpa=float(dl), latch_tcpa=float(tl),
        latch_passing_distance=float(s["dist0"]),
        manoeuvre_before_latch=s["moved_by"] is not None,
        manoeuvre_before_latch_by=s["moved_by"] or "",
        nominal_latch_time=float(t[s["k0"]]),
        cpa_time=t_cpa, cpa_distance=d_cpa, clearance=clearance, cpa_bearing=b_cpa,
        cpa_contact_angle=a_cpa, manoeuvred=bool(manoeuvred), action_time=t_act,
        action_range=r_act, course_change=signed, course_change_starboard=stbd,
        course_change_port=port, course_change_direction=direction, speed_increase=inc,
        speed_reduction=red, passing_side="port" if b_cpa < 0 else "starboard", crossed=crossed,
        bow_crossing_range=bcr, stand_on_action_permitted_time=t_perm,
        stand_on_excused=bool(excused and situation in enc.STAND_ON),
        stand_on_manoeuvre=stand_on_manoeuvre,
        scores=scores, penalties=penalties, rules=rules,
        colreg_score=float(colreg_score), violations=violations, hard_violation=bool(hard),
        compliant=bool(colreg_score >= p.compliance_threshold - TOL and not hard),
        thesis_pass=bool(thesis),
    )


# -- online (incremental) judge -------------------------------------------------------------------
class OnlineJudge:
    """Incremental judge for use inside an env loop (see :mod:`colav.envs.colreg_wrapper`).

    ``update(...)`` appends one sample and returns a cheap live status per latched target ship
    (range, bearing, DCPA/TCPA, stage, collision/near-miss so far, and the situation, classified
    once with the offline judge's latch -- look-back and risk gate included -- on the samples so
    far when the ship first comes within ``r_stage2``). ``verdicts()`` runs the full offline
    judge on the samples so far (hull clearances are computed once per step and reused), so the
    final verdict equals :func:`judge_episode`.
    """

    def __init__(self, preset=None, own_length: float = 12.55, own_beam: float = 2.9,
                 ship_length=(), ship_beam=()):
        self.preset = get_preset(preset)
        self.own_length, self.own_beam = float(own_length), float(own_beam)
        self.ship_length = np.asarray(ship_length, float).reshape(-1)
        self.ship_beam = np.asarray(ship_beam, float).reshape(-1)
        n = len(self.ship_length)
        self._t, self._own, self._pos, self._vel, self._head, self._clr = [], [], [], [], [], []
        self.latched = [None] * n
        self.min_clearance = np.full(n, np.inf)

    def _arrays(self):
        return (np.array(self._t), np.array(self._own), np.array(self._pos),
                np.array(self._vel), np.array(self._head))

    def update(self, t: float, own, ship_pos, ship_vel, ship_heading) -> list[dict]:
        p = self.preset
        own = np.asarray(own, float).reshape(6)
        pos = np.asarray(ship_pos, float).reshape(-1, 2)
        vel = np.asarray(ship_vel, float).reshape(-1, 2)
        head = np.asarray(ship_heading, float).reshape(-1)
        n = len(pos)
        rel = pos - own[:2]
        rng = np.hypot(rel[:, 0], rel[:, 1])
        clr = np.full(n, np.nan)
        close = np.flatnonzero(rng <= p.r_stage2 + TOL_M)
        if close.size:
            clr[close] = hull_clearance(np.repeat(own[None, :2], close.size, 0),
                                        np.full(close.size, own[2]), self.own_length,
                                        self.own_beam, pos[close], head[close],
                                        self.ship_length[close], self.ship_beam[close])
            self.min_clearance[close] = np.minimum(self.min_clearance[close], clr[close])
        self._t.append(float(t))
        self._own.append(own)
        self._pos.append(pos.copy())
        self._vel.append(vel.copy())
        self._head.append(head.copy())
        self._clr.append(clr)
        chi, speed, v_os = own_kinematics(own[None])
        beta, alpha = enc.bearings(rel, own[2], head)
        tcpa, dcpa = cpa(rel, vel - v_os[0])
        new = [int(j) for j in close if self.latched[j] is None]
        if new:
            tt, oo, pp, vv, hh = self._arrays()
            for v in judge_arrays(tt, oo, pp, vv, hh, self.ship_length, self.ship_beam,
                                  self.own_length, self.own_beam, p, ships=new, warn=False):
                self.latched[v.ship] = v.situation
        status = []
        for j in close:
            r = float(rng[j])
            stage = 2 if r > p.r_stage3 else (3 if r > p.r_stage4 else 4)
            status.append({"ship": int(j), "situation": self.latched[j], "range": r,
                           "bearing": math.degrees(beta[j]), "dcpa": float(dcpa[j]),
                           "tcpa": float(tcpa[j]), "clearance": float(clr[j]), "stage": stage,
                           "collision": bool(self.min_clearance[j] <= 1e-6),
                           "near_miss": bool(self.min_clearance[j] < p.r_nm)})
        return status

    def verdicts(self) -> list[EncounterVerdict]:
        """Full verdicts for every target ship that has been latched so far."""
        if not self._t:
            return []
        ships = [j for j, s in enumerate(self.latched) if s is not None]
        # Samples before a ship came within r_stage2 (NaN clearance) are recomputed by the judge.
        tt, oo, pp, vv, hh = self._arrays()
        return judge_arrays(tt, oo, pp, vv, hh, self.ship_length, self.ship_beam,
                            self.own_length, self.own_beam, self.preset,
                            clearance=np.array(self._clr), ships=ships)
