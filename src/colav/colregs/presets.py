"""Named threshold presets of the COLREG judge. Every verdict records the preset it used.

=================  ==========================================================================
preset             source
=================  ==========================================================================
``colav``          default. The Minne 2017 / Hagen 2023 scoring, with distances **scaled to the
                   colav own ship** (CyberShip II x10: L = 12.55 m, U = 10 m/s, turning radius
                   90.3 m) and measured **hull to hull** (the encounter scenarios use 200 m
                   target ships, for which a centre distance says little); a latch range
                   independent of the 1.5 km sensor, an absolute (range-based) delay term and a
                   threshold calibrated on colav's expert-labelled case library.
                   Built by :func:`colav_preset`; see docs/colregs.md for each number.
``minne2017``      Minne 2017 metric set as configured in the colav-simulator ``evaluator.yaml``
                   (small vessel): centre distances, no r_pref band, relative delay.
``hagen2023``      as ``minne2017`` plus Hagen et al. 2023's r_pref band (gamma_min = 0.2).
``autoverification``  AutoVerification (Hagen's public Python) AIS defaults: ship-scale ranges.
=================  ==========================================================================

Every preset shares colav's corrections of the published procedure (docs/colregs.md): the
latch looks back to the onset of a manoeuvre begun before it, a rule-7 risk-of-collision gate,
rule 17(a)(i)/(ii)/(b)/(c) for the stand-on vessel, and ahead/astern from either ship's heading
line.

Angles are in degrees, distances in metres, times in seconds, speeds in m/s.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace


@dataclass(frozen=True)
class ThresholdPreset:
    """All thresholds and weights of the judge (see docs/colregs.md for each formula)."""

    name: str = "colav"
    # -- which distance the safety terms use --------------------------------------------------
    distance_measure: str = "hull"
    """``"hull"``: hull-to-hull clearance; ``"centre"``: centre-to-centre distance."""
    # -- latch and stages (Woerner/Minne); always centre ranges (radar range) ------------------
    r_stage2: float = 3000.0
    """Latch range: the encounter starts (stage 2, COLREG applies) when the centre range first
    drops to this; the situation, reference course and speed are taken there, or earlier where
    a manoeuvre began before it (``r_lookback``). Independent of the own sensor range [m]."""
    r_lookback: float | None = None
    """The judge looks back for a manoeuvre of either ship begun before the latch while the
    range was within this; ``None`` = 1.5 x ``r_stage2`` [m]."""
    r_stage3: float = 1000.0
    """Stage 3: a give-way action begun inside this range is late; a stand-on vessel may act
    here once the give-way vessel can be seen to fail (17(a)(ii)) [m]."""
    r_stage4: float = 300.0
    """Close quarters: action in extremis is allowed to the stand-on vessel (17(b)) [m]."""
    # -- risk of collision (rule 7) -------------------------------------------------------------
    r_risk: float = 351.0
    """A target is a COLREG encounter only if its no-action passing distance at the latch
    (both ships keep course and speed; hull to hull or centre to centre, by
    ``distance_measure``) is below this [m]."""
    t_risk: float = 1200.0
    """... and the no-action TCPA lies in (0, t_risk] [s]."""
    # -- classification -------------------------------------------------------------------------
    head_on_angle: float = 13.0
    """Head-on if |beta| and |alpha| are both below this [deg]."""
    overtaking_sector: float = 112.5
    """Abaft-the-beam limit of the overtaking sector (22.5 deg abaft the beam) [deg]."""
    overtaking_bearing: float = 45.0
    """The overtaken vessel must be within +-this of the overtaker's bow [deg]."""
    overtaking_speed_margin: float = 0.0
    """The overtaker must be faster by more than this [m/s]."""
    crossing_alpha_crit: float = -10.0
    """Give-way crossing needs alpha < this (OS seen on the TS's port side) [deg]."""
    # -- safety (S_r ladder, S_theta pose) --------------------------------------------------------
    r_pref: float = 200.0
    r_min: float = 100.0
    r_nm: float = 50.0
    """Near-miss distance (hard violation below it) [m]."""
    r_col: float = 25.0
    gamma_min: float = 0.1
    gamma_nm: float = 0.3
    gamma_col: float = 0.6
    w_range: float = 0.5
    w_pose: float = 0.5
    pose_cutoff: float | None = 200.0
    """colav addition: at a safety distance >= this the pose part S_theta counts as 1 (a pass
    this far clear is safe whatever the pose). ``None`` = the published formula [m]."""
    # -- manoeuvre detection and magnitude -------------------------------------------------------
    course_rate_eps: float = 0.3
    """Course rate that marks a manoeuvre in progress [deg/s]."""
    speed_rate_eps: float = 0.05
    """Speed rate that marks a manoeuvre in progress [m/s^2]."""
    course_md: float = 2.0
    """Minimum detectable course change [deg]."""
    speed_md: float = 0.2
    """Minimum detectable speed change [m/s]."""
    course_app: float = 30.0
    """Readily apparent course change (rule 8(b)) [deg]."""
    speed_app_rel: float = 0.5
    """Readily apparent relative speed change (halve it) [-]."""
    speed_app_abs: float = 5.0
    """A speed change of at least this is apparent anyway [m/s]."""
    r_max: float = 0.5
    """Largest non-apparent / stand-on manoeuvre penalty R_max [-]."""
    delay_model: str = "absolute"
    """``"absolute"``: P_delay ramps from 0 for an action begun at ``r_early`` or farther to 1
    for one begun at ``r_stage3`` (both scaled down when the encounter starts closer than
    ``r_early``); ``"relative"``: Woerner's (r_latch - r_action) / (r_latch - r_cpa)."""
    r_early: float = 1500.0
    """Action begun at or beyond this range is early (no delay penalty) [m]."""
    # -- rule weights ----------------------------------------------------------------------
    starboard_limit: float = 15.0
    """phi_SB: starboard alteration that fully satisfies rule 14 [deg]."""
    gamma_nsm: float = 0.5
    gamma_delay: float = 0.2
    gamma_sts: float = 0.6
    gamma_ahead_cr: float = 0.5
    gamma_ahead_ot: float = 0.3
    gamma_port_turn: float = 0.7
    """Stand-on port-turn penalty (17(c), Minne) [-]."""
    stand_on_course_tol: float = 5.0
    """A stand-on course change of at least this while the vessel must keep her course and
    speed (17(a)(i)) is a hard violation [deg]."""
    stand_on_speed_tol: float = 0.2
    """... and so is a relative speed change of at least this [-]."""
    port_turn_limit: float = 5.0
    """A port turn of at least this by a crossing stand-on vessel outside close quarters is a
    hard violation (17(c)) [deg]."""
    compliance_threshold: float = 0.75
    """tau: an encounter complies if its rule score >= tau and no hard violation occurred [-].
    Calibrated per preset on colav's expert-labelled case library (docs/colregs.md, 2.9):
    Woerner's example 0.7 is not a calibration."""

    def __post_init__(self):
        if self.distance_measure not in ("hull", "centre"):
            raise ValueError("distance_measure must be 'hull' or 'centre'")
        if not self.r_stage2 > self.r_stage3 > self.r_stage4 >= 0:
            raise ValueError("need r_stage2 > r_stage3 > r_stage4 >= 0")
        if self.delay_model not in ("absolute", "relative"):
            raise ValueError("delay_model must be 'absolute' or 'relative'")
        if self.delay_model == "absolute" and not self.r_early > self.r_stage3:
            raise ValueError("need r_early > r_stage3")
        if self.r_lookback is not None and self.r_lookback < self.r_stage2:
            raise ValueError("need r_lookback >= r_stage2")
        if not self.r_pref >= self.r_min > self.r_nm > self.r_col >= 0:
            raise ValueError("need r_pref >= r_min > r_nm > r_col >= 0")
        if self.gamma_min + self.gamma_nm + self.gamma_col > 1.0 + 1e-9:
            raise ValueError("gamma_min + gamma_nm + gamma_col must be <= 1")

    @property
    def lookback_range(self) -> float:
        """``r_lookback``, or 1.5 x ``r_stage2`` where it is ``None`` [m]."""
        return 1.5 * self.r_stage2 if self.r_lookback is None else self.r_lookback

    def as_dict(self) -> dict:
        return asdict(self)


def colav_preset(hull_length: float = 12.55, speed: float = 10.0) -> ThresholdPreset:
    """The default preset scaled to an own ship of ``hull_length`` [m] and ``speed`` [m/s].

    * clearances ``r_col, r_nm, r_min, r_pref = 2, 4, 8, 16 L`` (25/50/100/200 m for L = 12.55;
      the colav-simulator small-vessel ladder 30/50/100/190 m is the same ladder for a ~12 m boat);
      the risk-of-collision gate ``r_risk = 28 L`` (351 m, 1.75 r_pref: calibrated on the case
      library, whose expert reading has a 300 m no-action pass a risk and a 400 m one none);
    * ranges in seconds of own-ship travel, independent of the sensor: latch
      ``r_stage2 = 300 s x U`` (3 km, twice the 1.5 km sensor range: the encounter has started
      before the own ship can see the target, as in AIS recordings and the standard suites),
      ``r_early = 150 s x U`` (1.5 km), ``r_stage3 = 100 s x U`` (1 km: a give-way action begun
      closer is late, and a give-way vessel that has not acted by then can be seen to fail),
      ``r_stage4 = 30 s x U`` (300 m: half a 200 m target ship plus a tactical diameter);
    * speed thresholds in proportion to the speed (0.2 m/s and 5 m/s at 10 m/s).

    The calibration of these numbers and of the threshold tau on colav's expert-labelled case
    library is in docs/colregs.md.
    """
    L, U = float(hull_length), float(speed)
    return ThresholdPreset(
        name="colav", distance_measure="hull",
        r_stage2=300.0 * U, r_stage3=100.0 * U, r_stage4=30.0 * U, r_early=150.0 * U,
        r_risk=28 * L, t_risk=1200.0,
        r_col=2 * L, r_nm=4 * L, r_min=8 * L, r_pref=16 * L, pose_cutoff=16 * L,
        speed_md=0.02 * U, speed_app_abs=0.5 * U, compliance_threshold=0.75,
    )


_MINNE = ThresholdPreset(
    name="minne2017", distance_measure="centre",
    r_stage2=2500.0, r_stage3=1100.0, r_stage4=200.0, delay_model="relative", r_early=2500.0,
    r_risk=350.0, t_risk=1200.0,
    head_on_angle=13.0, crossing_alpha_crit=-10.0,
    r_pref=100.0, r_min=100.0, r_nm=50.0, r_col=30.0, gamma_min=0.0, gamma_nm=0.4,
    gamma_col=0.6, pose_cutoff=None, starboard_limit=10.0, course_rate_eps=0.3, gamma_nsm=0.5,
    gamma_delay=0.2, gamma_sts=0.6, port_turn_limit=10.0, compliance_threshold=0.4,
)

PRESETS: dict[str, ThresholdPreset] = {
    "colav": colav_preset(),
    "minne2017": _MINNE,
    "hagen2023": replace(_MINNE, name="hagen2023", r_pref=190.0, gamma_min=0.2, gamma_nm=0.3,
                         gamma_col=0.5),
    "autoverification": ThresholdPreset(
        name="autoverification", distance_measure="centre",
        r_stage2=6000.0, r_stage3=3000.0, r_stage4=400.0, head_on_angle=30.0,
        delay_model="relative", r_early=6000.0, r_risk=1852.0, t_risk=1800.0,
        crossing_alpha_crit=0.0, overtaking_speed_margin=0.2,
        r_pref=1500.0, r_min=1000.0, r_nm=800.0, r_col=200.0, gamma_min=0.0, gamma_nm=0.4,
        gamma_col=0.6, pose_cutoff=None, starboard_limit=20.0, course_rate_eps=4.0,
        speed_rate_eps=0.5,
        port_turn_limit=20.0, compliance_threshold=0.7,
    ),
}


def get_preset(preset: str | ThresholdPreset | None = None) -> ThresholdPreset:
    """A preset by name (``None`` = ``"colav"``) or the preset object itself."""
    if preset is None:
        return PRESETS["colav"]
    if isinstance(preset, ThresholdPreset):
        return preset
    try:
        return PRESETS[preset]
    except KeyError:
        raise ValueError(f"unknown COLREG preset {preset!r}; valid: {sorted(PRESETS)}") from None
