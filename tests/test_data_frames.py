"""Map projection: thesis lat/lon -> UTM values (thesis_frame.json), grid-north correction."""

import json
import math

import numpy as np
import pytest

from colav.data.frames import LocalFrame, grid_convergence, latlon_to_utm, scale_factor, utm_zone
from colav.data.locations import data_file


def _frame():
    return json.loads(data_file("thesis_frame.json").read_text())


@pytest.mark.parametrize("key", ["Sorbuoya (Froan)", "Agdenes (Orland-Agdenes entrance)",
                                 "Trondheim (fjord crossing)"])
def test_known_latlon_gives_known_utm(key):
    s = _frame()["scenarios"][key]
    ll = np.array(s["path_latlon"])
    e, n = latlon_to_utm(ll[:, 0], ll[:, 1], zone=33)
    # lat/lon are given to 1e-5 deg (~1.1 m north, 0.5 m east)
    assert np.max(np.abs(e - np.array(s["path_EN"]["E"]))) < 0.6
    assert np.max(np.abs(n - np.array(s["path_EN"]["N"]))) < 1.2


def test_central_meridian_and_equator():
    e, n = latlon_to_utm(0.0, 15.0, zone=33)
    assert e == pytest.approx(500000.0, abs=1e-6) and n == pytest.approx(0.0, abs=1e-6)
    # meridian arc to 60 N times k0 (standard value 6,651,411.190 m for WGS84 * 0.9996)
    _, n60 = latlon_to_utm(60.0, 15.0, zone=33)
    assert n60 == pytest.approx(0.9996 * 6654072.819, abs=0.01)
    assert utm_zone(9.06) == 33 - 1 and utm_zone(15.1) == 33


# region centres (PROVENANCE: approx lon/lat ranges of the regions)
@pytest.mark.parametrize("region,lat,lon", [("froan", 63.995, 9.06),
                                            ("agdenes", 63.63, 9.72),
                                            ("trondheim", 63.535, 10.265)])
def test_grid_convergence_values_and_sign(region, lat, lon):
    f = _frame()
    g = float(grid_convergence(lat, lon, zone=33))
    assert g == pytest.approx(f["grid_bearing_of_true_north_deg"][region], abs=0.05)
    assert g > 0  # west of the central meridian, north hemisphere: true north is east of grid N
    # finite-difference check: a step due true north moves to grid bearing +g
    e1, n1 = latlon_to_utm(lat, lon, 33)
    e2, n2 = latlon_to_utm(lat + 1e-4, lon, 33)
    assert math.degrees(math.atan2(e2 - e1, n2 - n1)) == pytest.approx(g, abs=1e-3)
    assert float(scale_factor(lat, lon, 33)) == pytest.approx(f["utm33_scale_factor"][region],
                                                              abs=5e-5)


def test_east_of_central_meridian_has_negative_convergence():
    assert grid_convergence(63.0, 18.0, zone=33) < 0


def test_local_frame_true_to_grid_bearing():
    fr = LocalFrame(33, 194800.0, 7094800.0)
    lat, lon = 63.98527, 9.06349
    assert fr.grid_bearing(0.0, lat, lon) == pytest.approx(5.339, abs=0.01)
    assert fr.grid_bearing(358.0, lat, lon) == pytest.approx(3.339, abs=0.01)
    xy = fr.from_latlon(lat, lon)
    assert xy == pytest.approx([7108900 - 7094800, 209800 - 194800], abs=1.2)  # x north, y east
