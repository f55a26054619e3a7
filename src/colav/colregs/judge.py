r"""The objective COLREG judge: a recorded episode -> one verdict per (own ship, target ship) pair.

Pure library code (numpy + shapely; no gym, no rewards import). Every formula, threshold and
source is in docs/colregs.md; the thresholds come from a named :mod:`~colav.colregs.presets`
preset recorded in each verdict.

Procedure for each target ship ``j``:

1. **Latch.** The first sample at which the centre range drops to ``r_stage2`` is the moment the
   encounter becomes relevant. The situation (:func:`~colav.colregs.encounters.classify`) and the
   reference course ``chi_0`` and speed ``U_0`` of the own ship are taken there and never
   re-evaluated. A ship that never comes that close gets ``applicable = False``.
2. **CPA.** The smallest centre range after the latch (refined inside the sample interval, where
   the relative motion is linear), and the smallest hull-to-hull clearance.
3. **Manoeuvre.** The first sample (latch..CPA) whose course over ground differs from ``chi_0`` by
   ``course_md`` or whose speed differs from ``U_0`` by ``speed_md``; the action starts at the
   last sample before it whose course rate was below ``course_rate_eps`` and speed rate below
   ``speed_rate_eps``. Its time and range are the *action time/range*. The largest course
   changes to starboard and to port and the largest speed increase/reduction between latch and
   CPA are the manoeuvre magnitudes.
4. **Passing.** Passing side = the side of the own ship on which the TS is at CPA; ahead/astern
   = the sign of the OS's along-track coordinate in the TS body frame when the OS first crosses
   the TS's centreline after the latch (its value is the bow crossing range).
5. **Scores** in [0, 1] (1 = compliant), **hard violations** and the two readings (the thesis
   criterion and the COLREG score) -- see docs/colregs.md.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from colav.colregs import encounters as enc
from colav.colregs.cpa import cpa, hull_clearance, segment_min_distance
from colav.colregs.presets import ThresholdPreset, get_preset

NAN = float("nan")


@dataclass
class EncounterVerdict:
    """The judge's verdict on one (own ship, target ship) encounter. Angles in degrees."""

    ship: int
    preset: str
    applicable: bool
    situation: str = enc.NONE
    latch_time: float = NAN
    latch_range: float = NAN
    latch_bearing: float = NAN
    latch_contact_angle: float = NAN
    latch_dcpa: float = NAN
    latch_tcpa: float = NAN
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
    crossed: str = "none"
    """Whether the OS crossed the TS's track "ahead" of it, "astern" of it, or not at all."""
    bow_crossing_range: float = NAN
    scores: dict = field(default_factory=dict)
    penalties: dict = field(default_factory=dict)
    rules: tuple = ()
    colreg_score: float = NAN
    violations: dict = field(default_factory=dict)
    hard_violation: bool = False
    compliant: bool = False
    thesis_pass: bool = False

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


def _first_crossing(eta, band: float):
    """Index ``k`` of the first interval ``[k, k+1]`` where ``eta`` changes side, ignoring visits
    to the dead band (a side change must go from one side beyond ``band`` to the other)."""
    side = np.where(eta > band, 1, np.where(eta < -band, -1, 0))
    nz = np.flatnonzero(side)
    if nz.size < 2:
        return None
    change = np.flatnonzero(side[nz[1:]] != side[nz[:-1]])
    if not change.size:
        return None
    a, b = int(nz[change[0]]), int(nz[change[0] + 1])
    seg = eta[a:b + 1]
    flips = np.flatnonzero(np.sign(seg[:-1]) != np.sign(seg[1:]))
    return a + int(flips[0]) if flips.size else a


def _ramp(x: float, p: ThresholdPreset) -> float:
    return min(1.0, max(0.0, (x - p.course_md) / (p.course_app - p.course_md)))


def _clip01(x: float) -> float:
    return min(1.0, max(0.0, float(x)))


def own_kinematics(own):
    """Course over ground [rad], speed [m/s] and world velocity ``(T, 2)`` from ``own (T, 6)``."""
    own = np.asarray(own, float)
    psi, u, v = own[:, 2], own[:, 3], own[:, 4]
    vx = u * np.cos(psi) - v * np.sin(psi)
    vy = u * np.sin(psi) + v * np.cos(psi)
    speed = np.hypot(vx, vy)
    chi = np.where(speed > 1e-6, np.arctan2(vy, vx), psi)
    return chi, speed, np.stack([vx, vy], -1)


# -- the judge --------------------------------------------------------------------------------
def judge_arrays(t, own, ship_pos, ship_vel, ship_heading, ship_length, ship_beam,
                 own_length: float, own_beam: float, preset=None, clearance=None,
                 ships=None) -> list[EncounterVerdict]:
    """Judge trajectories given as arrays (the layout of :class:`EpisodeRecord`).

    ``clearance`` optionally gives precomputed hull clearances ``(T, n)`` (NaN where missing).
    ``ships`` restricts the verdicts to these target-ship indices.
    """
    p = get_preset(preset)
    t = np.asarray(t, float)
    own = np.asarray(own, float)
    ship_pos = np.asarray(ship_pos, float)
    n = ship_pos.shape[1] if ship_pos.ndim == 3 else 0
    chi, speed, v_os = own_kinematics(own)
    out = []
    for j in (range(n) if ships is None else ships):
        clr = None if clearance is None else np.asarray(clearance, float)[:, j]
        out.append(_judge_one(j, p, t, own, chi, speed, v_os, ship_pos[:, j],
                              np.asarray(ship_vel, float)[:, j],
                              np.asarray(ship_heading, float)[:, j],
                              float(np.asarray(ship_length)[j]), float(np.asarray(ship_beam)[j]),
                              float(own_length), float(own_beam), clr))
    return out


def judge_episode(record, preset=None) -> list[EncounterVerdict]:
    """Judge an :class:`~colav.evaluation.records.EpisodeRecord` (one verdict per target ship)."""
    meta = record.meta or {}
    return judge_arrays(record.t, record.own, record.ship_pos, record.ship_vel,
                        record.ship_heading, record.ship_length, record.ship_beam,
                        meta.get("own_length", 12.55), meta.get("own_beam", 2.9), preset)


def _judge_one(j, p: ThresholdPreset, t, own, chi, speed, v_os, pos, vel, heading, L, B,
               own_L, own_B, clr) -> EncounterVerdict:
    rel = pos - own[:, :2]
    rng = np.hypot(rel[:, 0], rel[:, 1])
    inside = rng <= p.r_stage2
    if not np.any(inside):
        return EncounterVerdict(ship=j, preset=p.name, applicable=False)
    T = len(t)
    kl = int(np.argmax(inside))
    beta, alpha = enc.bearings(rel, own[:, 2], heading)
    u_ts = np.hypot(vel[:, 0], vel[:, 1])
    situation = enc.classify(float(beta[kl]), float(alpha[kl]), float(speed[kl]),
                             float(u_ts[kl]), p)
    tl, dl = cpa(rel[kl], vel[kl] - v_os[kl])

    # CPA after the latch, refined inside the neighbouring sample intervals.
    kc = kl + int(np.argmin(rng[kl:]))
    t_cpa, d_cpa = float(t[kc]), float(rng[kc])
    for k0 in (kc - 1, kc):
        if k0 >= kl and k0 + 1 < T:
            s, d = segment_min_distance(rel[k0], rel[k0 + 1])
            if d < d_cpa:
                d_cpa, t_cpa = float(d), float(t[k0] + s * (t[k0 + 1] - t[k0]))
    b_cpa, a_cpa = math.degrees(beta[kc]), math.degrees(alpha[kc])

    # Hull clearance after the latch.
    if clr is None or np.any(np.isnan(clr[kl:])):
        c = hull_clearance(own[kl:, :2], own[kl:, 2], own_L, own_B, pos[kl:], heading[kl:], L, B)
    else:
        c = clr[kl:]
    clearance = float(np.min(c))
    collision = clearance <= 1e-6

    # Manoeuvre between latch and CPA.
    w = slice(kl, kc + 1)
    chi_u = np.unwrap(chi)
    dchi = np.degrees(chi_u[w] - chi_u[kl])
    du = speed[w] - speed[kl]
    u0 = float(speed[kl])
    stbd = float(max(0.0, dchi.max()))
    port = float(max(0.0, (-dchi).max()))
    signed = stbd if stbd >= port else -port
    direction = "none" if max(stbd, port) < p.course_md else ("starboard" if signed > 0 else "port")
    inc, red = float(max(0.0, du.max())), float(max(0.0, (-du).max()))
    dt = np.diff(t)
    dt = np.where(dt > 0, dt, 1.0)
    rate_chi = np.concatenate([[0.0], np.abs(np.degrees(np.diff(chi_u))) / dt])
    rate_u = np.concatenate([[0.0], np.abs(np.diff(speed)) / dt])
    hit = np.flatnonzero((np.abs(dchi) >= p.course_md) | (np.abs(du) >= p.speed_md))
    manoeuvred = hit.size > 0
    if manoeuvred:
        ka = kl + int(hit[0])
        while ka > kl and (rate_chi[ka] > p.course_rate_eps or rate_u[ka] > p.speed_rate_eps):
            ka -= 1
        t_act, r_act = float(t[ka]), float(rng[ka])
    else:
        t_act = r_act = NAN

    # Ahead / astern: first crossing of the TS's centreline after the latch.
    q = -rel[kl:]
    h = np.stack([np.cos(heading[kl:]), np.sin(heading[kl:])], -1)
    xi = np.sum(q * h, -1)
    eta = -q[:, 0] * h[:, 1] + q[:, 1] * h[:, 0]
    crossed, bcr = "none", NAN
    k_cross = _first_crossing(eta, CROSSING_DEADBAND)
    if k_cross is not None:
        k = k_cross
        f = eta[k] / (eta[k] - eta[k + 1]) if eta[k] != eta[k + 1] else 0.0
        bcr = float(xi[k] + f * (xi[k + 1] - xi[k]))
        crossed = "ahead" if bcr > 0 else "astern"

    # -- scores -----------------------------------------------------------------------------------
    d_safe = clearance if p.distance_measure == "hull" else d_cpa
    s_r = range_score(d_safe, p)
    s_theta = pose_score(a_cpa, b_cpa)
    if p.pose_cutoff is not None and d_safe >= p.pose_cutoff:
        s_theta = 1.0
    safety = 0.0 if collision else _clip01(p.w_range * s_r + p.w_pose * s_theta)
    r_det = float(rng[kl])
    if not manoeuvred:
        p_delay = 1.0
    elif r_det - d_cpa <= 1e-9:
        p_delay = 0.0
    else:
        p_delay = _clip01((r_det - r_act) / (r_det - d_cpa))
    dchi_abs = max(stbd, port)
    f_chi = max(0.0, 1.0 - (dchi_abs / p.course_app) ** 2)
    du_abs = max(inc, red)
    du_rel = du_abs / u0 if u0 > 1e-6 else 0.0
    f_u = 0.0 if du_abs >= p.speed_app_abs else max(0.0, 1.0 - (du_rel / p.speed_app_rel) ** 2)
    p_na = p.r_max * f_chi * f_u
    p_na_chi = p.r_max * f_chi
    s16 = _clip01(safety * (1.0 - p_delay) * (1.0 - p_na))
    p_ahead = 1.0 if crossed == "ahead" else 0.0
    s15 = _clip01(s16 - p.gamma_ahead_cr * p_ahead)
    p_ahead_ot = 1.0 if abs(a_cpa) < 45.0 else 0.0
    s13 = _clip01(s16 - p.gamma_ahead_ot * p_ahead_ot)
    s_ptp = port_to_port(a_cpa, b_cpa)
    p_sts = 1.0 - s_ptp
    p_nsm = starboard_penalty(stbd, p)
    s14 = _clip01((1.0 - p.gamma_nsm * p_nsm - p.gamma_delay * p_delay - p.gamma_sts * p_sts)
                  * (1.0 - p_na_chi))
    # Rule 17: penalties weighted by stage (2: full, 3: stage3_weight, 4: none).
    r_w = rng[w]
    s2 = r_w > p.r_stage3
    s3 = (r_w <= p.r_stage3) & (r_w > p.r_stage4)

    def stage_max(x, mask):
        return float(np.max(x[mask])) if np.any(mask) else 0.0

    ws = p.stage3_weight
    p_dchi = p.r_max * max(_ramp(stage_max(np.abs(dchi), s2), p),
                           ws * _ramp(stage_max(np.abs(dchi), s3), p))
    inc_w = max(stage_max(np.maximum(du, 0), s2), ws * stage_max(np.maximum(du, 0), s3))
    red_w = max(stage_max(np.maximum(-du, 0), s2), ws * stage_max(np.maximum(-du, 0), s3))
    m_up = (u0 / (u0 + inc_w)) ** 2 if u0 > 1e-6 else 1.0
    p_down = p.r_max * red_w / u0 if u0 > 1e-6 else 0.0
    p_port = p.gamma_port_turn * _ramp(port, p) if situation == enc.CROSSING_STAND_ON else 0.0
    s17 = _clip01((safety - p_dchi) * m_up - p_down - p_port)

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
        "near_miss": bool(d_safe < p.r_nm),
        "starboard_to_starboard": bool(situation == enc.HEAD_ON and b_cpa > 0),
        "crossed_ahead": bool(situation == enc.CROSSING_GIVE_WAY and crossed == "ahead"),
        "stand_on_port_turn": bool(situation == enc.CROSSING_STAND_ON
                                   and port >= p.port_turn_limit),
    }
    hard = any(violations.values())
    if situation == enc.HEAD_ON:
        thesis = not collision and b_cpa < 0
    elif situation in (enc.CROSSING_GIVE_WAY, enc.CROSSING_STAND_ON):
        thesis = not collision and crossed != "ahead"
    else:
        thesis = not collision
    return EncounterVerdict(
        ship=j, preset=p.name, applicable=True, situation=situation,
        latch_time=float(t[kl]), latch_range=r_det, latch_bearing=math.degrees(beta[kl]),
        latch_contact_angle=math.degrees(alpha[kl]), latch_dcpa=float(dl), latch_tcpa=float(tl),
        cpa_time=t_cpa, cpa_distance=d_cpa, clearance=clearance, cpa_bearing=b_cpa,
        cpa_contact_angle=a_cpa, manoeuvred=bool(manoeuvred), action_time=t_act,
        action_range=r_act, course_change=signed, course_change_starboard=stbd,
        course_change_port=port, course_change_direction=direction, speed_increase=inc,
        speed_reduction=red, passing_side="port" if b_cpa < 0 else "starboard", crossed=crossed,
        bow_crossing_range=bcr, scores=scores, penalties=penalties, rules=rules,
        colreg_score=float(colreg_score), violations=violations, hard_violation=bool(hard),
        compliant=bool(colreg_score >= p.compliance_threshold and not hard),
        thesis_pass=bool(thesis),
    )


# -- online (incremental) judge -------------------------------------------------------------------
class OnlineJudge:
    """Incremental judge for use inside an env loop (see :mod:`colav.envs.colreg_wrapper`).

    ``update(...)`` appends one sample and returns a cheap live status per latched target ship
    (situation latched at ``r_stage2``, range, bearing, DCPA/TCPA, stage, collision/near-miss so
    far). ``verdicts()`` runs the full offline judge on the samples so far (hull clearances are
    computed once per step and reused), so the final verdict equals :func:`judge_episode`.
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
        close = np.flatnonzero(rng <= p.r_stage2)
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
        status = []
        for j in close:
            if self.latched[j] is None:
                self.latched[j] = enc.classify(float(beta[j]), float(alpha[j]), float(speed[0]),
                                               float(np.hypot(*vel[j])), p)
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
        # Samples before a ship came within r_stage2 (NaN clearance) are not used by the judge.
        return judge_arrays(np.array(self._t), np.array(self._own), np.array(self._pos),
                            np.array(self._vel), np.array(self._head), self.ship_length,
                            self.ship_beam, self.own_length, self.own_beam, self.preset,
                            clearance=np.array(self._clr), ships=ships)
