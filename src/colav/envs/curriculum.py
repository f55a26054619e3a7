"""Old import path of the training curriculum (``colav/Curriculum-v0``), which now lives in
:mod:`colav.scenarios.curriculum`. Everything is re-exported here unchanged."""

from __future__ import annotations

from colav.scenarios.curriculum import (
    COMPONENTS,
    DEFAULT_WEIGHTS,
    CurriculumConfig,
    CurriculumScenario,
)

__all__ = ["COMPONENTS", "DEFAULT_WEIGHTS", "CurriculumConfig", "CurriculumScenario"]
