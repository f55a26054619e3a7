"""COLREG logic: encounter geometry, CPA, threshold presets and the objective judge.

A pure module: it imports numpy and shapely only (no gymnasium, no rewards), so it can serve as
an independent test oracle. See docs/colregs.md.

* :mod:`~colav.colregs.cpa` -- CPA/TCPA, hull clearance;
* :mod:`~colav.colregs.encounters` -- bearings and encounter classification;
* :mod:`~colav.colregs.presets` -- named threshold presets (``colav``, ``minne2017``, ...);
* :mod:`~colav.colregs.judge` -- :func:`judge_episode`, :class:`OnlineJudge`;
* :mod:`~colav.colregs.tracks` -- :func:`judge_tracks` for raw kinematic tracks (AIS, suites);
* :mod:`~colav.colregs.scripted` -- old path of the scripted reference policies, which live in
  :mod:`colav.policies.scripted` (they read the env; the judge does not use them);
* :mod:`~colav.colregs.transforms` -- rotated / mirrored copies of recorded episodes.
"""

from colav.colregs.cpa import cpa
from colav.colregs.judge import EncounterVerdict, OnlineJudge, judge_arrays, judge_episode
from colav.colregs.presets import PRESETS, ThresholdPreset, colav_preset, get_preset
from colav.colregs.tracks import TrackError, judge_tracks

__all__ = ["cpa", "EncounterVerdict", "OnlineJudge", "judge_arrays", "judge_episode", "PRESETS",
           "ThresholdPreset", "colav_preset", "get_preset", "TrackError", "judge_tracks"]
