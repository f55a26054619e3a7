"""Old import path of the real-coastline scenarios and the AIS replay, which now live in
:mod:`colav.scenarios` (:mod:`~colav.scenarios.lanes`, :mod:`~colav.scenarios.coastal`,
:mod:`~colav.scenarios.replay`) with their traffic data in ``coastal_traffic.json``
(:mod:`colav.data.traffic`). Everything is re-exported here unchanged."""

from __future__ import annotations

from colav.data.traffic import Lane, TrafficModel, VesselClass, load_traffic_model
from colav.registration import entries
from colav.scenarios.coastal import (
    ADJUSTED_PATHS,
    OSM_ATTRIBUTION,
    SYNTHETIC_NOTE,
    THESIS_PATHS,
    CoastalConfig,
    CoastalScenario,
    FroanScenario,
    OrlandAgdenesScenario,
    TrondheimScenario,
)
from colav.scenarios.lanes import LANE_FILE, route_lanes, write_lane_file
from colav.scenarios.replay import GoteborgReplayScenario, ReplayConfig

__all__ = ["ADJUSTED_PATHS", "ENV_OF", "LANE_FILE", "OSM_ATTRIBUTION", "SCENARIO_CLASSES",
           "SYNTHETIC_NOTE", "THESIS_PATHS", "CoastalConfig", "CoastalScenario", "FroanScenario",
           "GoteborgReplayScenario", "Lane", "OrlandAgdenesScenario", "ReplayConfig",
           "TrafficModel", "TrondheimScenario", "VesselClass", "load_traffic_model",
           "route_lanes", "write_lane_file"]

SCENARIO_CLASSES = {e.scenario: e.scenario_class for e in entries("coastal", "replay")}
"""Real-world scenario classes by name (``colav evaluate --scenario``; a view of
:data:`colav.registration.REGISTRY`)."""
ENV_OF = {e.scenario: e.env_id for e in entries("coastal", "replay")}
"""Registered env id of each real-world scenario (a view of the registry)."""
