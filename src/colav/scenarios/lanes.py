"""Traffic lanes of the coastline scenarios: routing through the water, the shipped centre
lines, starboard offsets and timed tracks along them.

A lane (:class:`colav.data.traffic.Lane`) is a list of via points; :func:`route_lanes` routes
each leg through the region's water with :func:`colav.data.coast.water_route` (slow: seconds,
so it is done offline). The routed centre lines ship in ``traffic_lanes.json``, keyed by the
lane's via points and clearance; a lane whose key changed is routed again at run time.
:func:`write_lane_file` recomputes that file, and writes it only where the caller says.
"""

from __future__ import annotations

import functools

import numpy as np


@functools.cache
def _region(name):
    from colav.data.coast import load_region

    return load_region(name)



LANE_FILE = "traffic_lanes.json"
"""Routed lane centre lines, computed by :func:`route_lanes` and shipped (see docs)."""


def route_lanes(region_name: str, lanes: tuple) -> dict:
    """Route every lane's via points through the water (slow: seconds; done offline)."""
    from colav.data.coast import water_route

    reg = _region(region_name)
    out = {}
    for lane in lanes:
        via = np.array(lane.via, float) * 1000.0
        pts = [via[0]]
        for k, b in enumerate(via[1:]):
            cell = float(np.clip(lane.clearance / 3.0, 15.0, 100.0))
            r = water_route(reg, pts[-1], b, lane.clearance, cell=cell,
                            margin=max(3000.0, 8 * lane.clearance))
            if k == 0:
                pts = [r[0]]  # the first via point may have been snapped off the land
            elif np.hypot(*(r[0] - pts[-1])) > 1e-6:
                raise ValueError(f"{region_name}: lane {lane.name}: via point {k} not in water")
            pts.extend(r[1:])
        out[lane.name] = _dedupe(np.array(pts))
    return out


def _lane_key(lane) -> str:
    return repr((lane.via, lane.clearance))


def write_lane_file(path, regions=None) -> str:
    """Recompute the lane centre lines of ``regions`` (default: every region with a traffic
    model, :func:`colav.data.traffic.traffic_regions`) and write them as JSON to ``path``
    (required: nothing is written into the installed package unless the caller names it, e.g.
    ``src/colav/data/files/traffic_lanes.json`` in a checkout). Slow: routes every lane."""
    import json

    from colav.data.traffic import load_traffic_model, traffic_regions

    if path is None or str(path) == "":
        raise ValueError("write_lane_file needs the output path")
    doc = {"_about": "Traffic-lane centre lines (x north, y east [m] from the region's SW "
                     "corner) routed through OSM water by colav.scenarios.lanes.route_lanes. "
                     "Project data derived from OpenStreetMap (ODbL).", "regions": {}}
    for region in regions or traffic_regions():
        lanes = load_traffic_model(region).lanes
        lines = route_lanes(region, lanes)
        doc["regions"][region] = {
            lane.name: {"key": _lane_key(lane), "xy": np.round(lines[lane.name], 1).tolist()}
            for lane in lanes}
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, separators=(",", ":"))
    return str(path)


@functools.cache
def _lane_file():
    import json

    from colav.data.locations import data_file

    with open(data_file(LANE_FILE), encoding="utf-8") as fh:
        return json.load(fh)["regions"]


@functools.cache
def _lane_geometry(region_name: str, lanes: tuple, max_half_length: float):
    """Centre lines (shipped, or routed if the lane changed) and checked starboard offsets."""
    from colav.data.coast import polyline_clearance

    reg = _region(region_name)
    try:
        shipped = _lane_file().get(region_name, {})
    except FileNotFoundError:
        shipped = {}
    out = {}
    for lane in lanes:
        rec = shipped.get(lane.name)
        if rec is not None and rec["key"] == _lane_key(lane):
            centre = np.array(rec["xy"], float)
        else:
            centre = route_lanes(region_name, (lane,))[lane.name]
        # Starboard offsets for each direction, checked exactly against land.
        offsets = {}
        for direction in (1, -1):
            line = centre if direction == 1 else centre[::-1]
            good = []
            for d in np.linspace(0.0, lane.width, 5):
                cand = _offset_starboard(line, d)
                if polyline_clearance(reg, cand) >= max_half_length + 10.0:
                    good.append(cand)
            if not good:
                raise ValueError(f"{region_name}: lane {lane.name} leaves no room for ships of "
                                 f"half length {max_half_length} m (centre line clearance "
                                 f"{polyline_clearance(reg, centre):.0f} m)")
            offsets[direction] = tuple(good)
        out[lane.name] = (centre, offsets)
    return out


def _dedupe(xy):
    keep = np.r_[True, np.hypot(*np.diff(xy, axis=0).T) > 1.0]
    return xy[keep]


def _offset_starboard(line, d):
    """Polyline shifted ``d`` metres to starboard (right, looking along it) by vertex bisectors."""
    if d == 0.0:
        return line.copy()
    t = np.diff(line, axis=0)
    t /= np.hypot(t[:, 0], t[:, 1])[:, None]
    # starboard normal of a direction (cos a, sin a) in the x-north/y-east frame: (-sin a, cos a)
    n = np.column_stack([-t[:, 1], t[:, 0]])
    nv = np.vstack([n[:1], n[:-1] + n[1:], n[-1:]])
    nv /= np.maximum(np.hypot(nv[:, 0], nv[:, 1]), 1e-9)[:, None]
    cosh = np.ones(len(line))
    cosh[1:-1] = np.maximum(np.einsum("ij,ij->i", nv[1:-1], n[:-1]), 0.5)
    return line + d * nv / cosh[:, None]


def _timed_track(line, s0, speed, horizon, shuttle, dwell):
    """Track ``(times, xy)`` along polyline from arc length ``s0`` at ``speed`` up to
    ``horizon``."""
    seg = np.hypot(*np.diff(line, axis=0).T)
    cum = np.r_[0.0, np.cumsum(seg)]
    L = cum[-1]
    s0 = min(max(s0, 0.0), L - 1.0)
    k = int(np.searchsorted(cum, s0, side="right")) - 1
    w = (s0 - cum[k]) / seg[k]
    p0 = line[k] + w * (line[k + 1] - line[k])
    xy = [p0, *line[k + 1:]]
    d = np.r_[0.0, np.cumsum(np.hypot(*np.diff(np.array(xy), axis=0).T))]
    times = list(d / speed)
    pts = list(xy)
    back = line[::-1]
    fwd = line
    leg = 1
    while shuttle and times[-1] < horizon:
        path = back if leg % 2 else fwd
        t_quay = times[-1] + dwell
        # hold at the quay: repeat the last point a little later (tiny move to keep times strictly
        # increasing and the track polyline unchanged)
        times.append(t_quay)
        pts.append(pts[-1] + 1e-3 * (path[1] - path[0]) / np.hypot(*(path[1] - path[0])))
        dd = np.r_[0.0, np.cumsum(np.hypot(*np.diff(path, axis=0).T))]
        for p, s in zip(path[1:], dd[1:]):
            pts.append(p)
            times.append(t_quay + s / speed)
        leg += 1
    return np.array(times), np.array(pts)
