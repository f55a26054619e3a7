"""Coast polygons: shipped regions, caching, data-root errors, GeoJSON loader, water routing."""

import json

import numpy as np
import pytest

from colav.data import coast
from colav.data.locations import ENV_VAR, DataFileNotFound, data_file


@pytest.mark.parametrize("name,n_polys", [("froan", 2769), ("agdenes", 217), ("trondheim", 32)])
def test_regions_match_provenance(name, n_polys):
    reg = coast.load_region(name)
    assert len(reg.polygons) == n_polys
    assert reg.frame.epsg == 32633
    assert all(p.is_valid for p in reg.polygons[:50])
    assert coast.load_region(name) is reg  # parsed once, cached
    assert reg.land is reg.land


def test_froan_land_area_and_frame():
    reg = coast.load_region("froan")
    area = sum(p.area for p in reg.polygons) / 1e6
    assert area == pytest.approx(18.929, rel=1e-3)
    assert (reg.frame.e0, reg.frame.n0) == (194800.0, 7094800.0)
    assert reg.size == (30000.0, 30000.0)


def test_unknown_region_and_missing_data_dir(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="shipped regions"):
        coast.load_region("oslo")
    monkeypatch.setenv(ENV_VAR, str(tmp_path))
    with pytest.raises(DataFileNotFound) as exc:
        data_file("coast_trondheimsfjord_windows.npz")
    assert str(tmp_path) in str(exc.value) and ENV_VAR in str(exc.value)
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "nope"))
    with pytest.raises(DataFileNotFound, match="not a directory"):
        data_file("x")


def test_data_root_is_not_the_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv(ENV_VAR, raising=False)
    assert data_file("thesis_frame.json").is_absolute()


def test_geojson_loader(tmp_path):
    sq = [[9.0, 64.0], [9.01, 64.0], [9.01, 64.005], [9.0, 64.005], [9.0, 64.0]]
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                                                           "coordinates": [sq]}}]}
    p = tmp_path / "land.geojson"
    p.write_text(json.dumps(doc))
    polys, frame = coast.load_geojson(p)
    assert len(polys) == 1
    # ~ 556 m north x 488 m east
    assert polys[0].area == pytest.approx(556 * 488, rel=0.02)
    doc["features"].append({"type": "Feature", "geometry": {"type": "Point",
                                                            "coordinates": [9, 64]}})
    p.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="feature 1"):
        coast.load_geojson(p)
    p.write_text("{not json")
    with pytest.raises(ValueError, match="land.geojson"):
        coast.load_geojson(p)


def test_water_route_keeps_clearance():
    reg = coast.load_region("froan")
    a, b = np.array([12000.0, 12000.0]), np.array([10500.0, 14600.0])
    assert not coast.segment_clear(reg, a, b, 50.0)  # the straight chord crosses islets
    r = coast.water_route(reg, a, b, 50.0)
    assert np.allclose(r[0], a) and np.allclose(r[-1], b)
    assert coast.polyline_clearance(reg, r) >= 49.9
