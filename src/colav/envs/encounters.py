"""Old import path of the COLREG encounter scenarios, which now live in
:mod:`colav.scenarios.encounters`. Everything is re-exported here unchanged."""

from __future__ import annotations

from colav.scenarios.encounters import (
    ENV_IDS,
    MIN_START_RANGE,
    SPECS,
    EncounterConfig,
    EncounterScenario,
    EncounterSpec,
    ReactiveTargetShips,
    meeting_geometry,
)

__all__ = ["ENV_IDS", "MIN_START_RANGE", "SPECS", "EncounterConfig", "EncounterScenario",
           "EncounterSpec", "ReactiveTargetShips", "meeting_geometry"]
