"""Synthetic traffic models of the coastline scenarios, read from ``coastal_traffic.json``.

The file holds, per coast region (``trondheim``, ``agdenes``, ``froan``; the keys of
:data:`colav.data.coast.REGIONS`), the number of target ships per episode, the traffic lanes and
the vessel classes that sail them (and, for ``agdenes``, the overtaking pair). The traffic is
**synthetic**: modelled by the colav authors on public knowledge of these waters (sources in
``docs/scenarios-real-world.md``), not measured; see ``files/PROVENANCE.md``.

:func:`load_traffic_model` parses the file once per process (cached); nothing is read at import.
The scenarios that use it are in :mod:`colav.scenarios.coastal`.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass

TRAFFIC_FILE = "coastal_traffic.json"
"""Shipped traffic models (``src/colav/data/files/``)."""


@dataclass(frozen=True)
class VesselClass:
    """One kind of target ship in a traffic model."""

    name: str
    """Label, e.g. "Hurtigruten" [-]."""
    lanes: tuple
    """Names of the lanes it sails [-]."""
    weight: float
    """Relative frequency among the area's ships [-]."""
    length: tuple
    """Uniform range of length overall [m]."""
    beam_ratio: tuple
    """Uniform range of beam / length [-]."""
    speed: tuple
    """Uniform range of speed through the water [m/s]."""
    shuttle: bool = False
    """Ferry: turns round at the end of its lane (after ``dwell`` s) and sails back."""
    dwell: float = 300.0
    """Time at the quay before a ferry returns [s]."""


@dataclass(frozen=True)
class Lane:
    """A traffic lane: via points (region-local x north, y east [km]) routed through water."""

    name: str
    via: tuple
    """(north_km, east_km) via points; each leg is routed through the water."""
    clearance: float
    """Minimum distance of the lane centre line from land [m]."""
    width: float
    """Ships keep up to this far to starboard of the centre line [m]."""


@dataclass(frozen=True)
class TrafficModel:
    """The synthetic traffic of one coast region."""

    region: str
    """Coast region (:func:`colav.data.coast.load_region`) [-]."""
    scenario: str
    """Scenario name that uses it (:data:`colav.registration.REGISTRY`) [-]."""
    n_ships: tuple
    """Uniform integer range (low, high) of the number of target ships per episode [-]."""
    lanes: tuple
    """The region's :class:`Lane` s."""
    classes: tuple
    """The region's :class:`VesselClass` es."""
    overtaking_pair: dict | None = None
    """Parameters of the extra overtaking pair (Ørland-Agdenes) or None: ``probability``,
    ``lane``, ``position_sd`` [m], ``gap`` [m] and per ship (``slow``, ``fast``) ``speed``
    [m/s], ``length`` [m] ranges and ``beam_ratio`` [-]."""


def _tuple(x):
    return tuple(_tuple(v) for v in x) if isinstance(x, list) else x


@functools.cache
def _traffic_file() -> dict:
    from colav.data.locations import data_file

    with open(data_file(TRAFFIC_FILE), encoding="utf-8") as fh:
        return json.load(fh)["regions"]


def traffic_regions() -> list[str]:
    """Regions that have a traffic model, in file order."""
    return list(_traffic_file())


@functools.cache
def load_traffic_model(region: str) -> TrafficModel:
    """The traffic model of ``region`` (parsed once, cached). Lists become tuples, so lanes and
    classes are hashable and compare equal to ones written as Python literals."""
    regions = _traffic_file()
    if region not in regions:
        raise KeyError(f"no traffic model for region {region!r} in {TRAFFIC_FILE}; "
                       f"valid: {', '.join(regions)}")
    r = regions[region]
    return TrafficModel(
        region=region, scenario=r["scenario"], n_ships=_tuple(r["n_ships"]),
        lanes=tuple(Lane(**{k: _tuple(v) for k, v in lane.items()}) for lane in r["lanes"]),
        classes=tuple(VesselClass(**{k: _tuple(v) for k, v in c.items()})
                      for c in r["classes"]),
        overtaking_pair=r.get("overtaking_pair"))
