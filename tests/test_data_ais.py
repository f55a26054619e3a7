"""AIS loading (tidy, thesis, DMA, MarineCadastre, NMEA), cleaning and replay."""

import csv
import math

import numpy as np
import pytest

from colav.data.ais import (KNOT, AISFormatError, clean_tracks, load_ais, replay_ships,
                            sample_file)
from colav.data.frames import LocalFrame


def _tidy_rows(name="dma"):
    with open(sample_file(name), newline="") as fh:
        return list(csv.DictReader(fh))


def test_shipped_dma_sample():
    rep = load_ais(sample_file("dma"))
    assert rep.fmt == "tidy" and len(rep) == 255
    assert rep.vessels == [265410000, 265550210]
    assert rep.names[265410000] == "STENA JUTLANDICA"
    assert np.sum(rep.mmsi == 265410000) == 155
    assert np.all(np.isnan(rep.heading))
    assert np.all(np.diff(rep.t[rep.mmsi == 265410000]) > 0)


def test_shipped_marinecadastre_sample():
    rep = load_ais(sample_file("marinecadastre"))
    assert len(rep) == 972 and len(rep.vessels) == 4
    assert np.nanmax(rep.sog) < 20


def test_dma_encounter_cpa_matches_provenance():
    tracks = {t.mmsi: t for t in clean_tracks(load_ais(sample_file("dma")), max_gap_s=120)}
    a, b = tracks[265410000], tracks[265550210]
    tt = np.arange(max(a.t[0], b.t[0]), min(a.t[-1], b.t[-1]), 1.0)
    d = np.hypot(*(a.position_at(tt) - b.position_at(tt)).T)
    k = int(np.argmin(d))
    assert 360 < d[k] < 400  # "closest approach ~380 m"
    assert tt[k] % 86400 == pytest.approx(19 * 3600 + 8 * 60 + 32, abs=5)  # 19:08:32 UTC


def _write(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def test_dma_and_marinecadastre_exports(tmp_path):
    rows = _tidy_rows()
    dma = _write(tmp_path / "aisdk.csv",
                 ["# Timestamp", "Type of mobile", "MMSI", "Latitude", "Longitude",
                  "Navigational status", "ROT", "SOG", "COG", "Heading", "IMO", "Callsign",
                  "Name", "Ship type", "Length"],
                 [[f"{r['timestamp'][8:10]}/{r['timestamp'][5:7]}/{r['timestamp'][:4]} "
                   f"{r['timestamp'][11:19]}", "Class A", r["mmsi"], r["lat"], r["lon"],
                   r["nav_status"], "", r["sog"], r["cog"], "", "", "", r["name"],
                   r["ship_type"], "190"] for r in rows])
    mc = _write(tmp_path / "AIS_2017_01_01.csv",
                ["MMSI", "BaseDateTime", "LAT", "LON", "SOG", "COG", "Heading", "VesselName",
                 "IMO", "CallSign", "VesselType", "Status", "Length", "Width", "Draft", "Cargo",
                 "TranscieverClass"],
                [[r["mmsi"], r["timestamp"][:19], r["lat"], r["lon"], r["sog"], r["cog"], "511",
                  r["name"], "", "", "60", "0", "", "", "", "", "A"] for r in rows])
    ref = load_ais(sample_file("dma"))
    for path, fmt in ((dma, "dma"), (mc, "marinecadastre")):
        rep = load_ais(path)
        assert rep.fmt == fmt
        assert np.array_equal(rep.t, ref.t) and np.array_equal(rep.mmsi, ref.mmsi)
        assert np.allclose(rep.lat, ref.lat) and np.allclose(rep.sog, ref.sog, equal_nan=True)
        assert np.all(np.isnan(rep.heading))  # 511 = not available
    assert load_ais(dma).length[0] == 190.0


def test_thesis_format_with_and_without_latlon(tmp_path):
    fr = LocalFrame(33, 199800.0, 6999800.0)
    lat, lon = np.array([63.98527, 63.97403]), np.array([9.06349, 9.03105])
    en = fr.from_latlon(lat, lon)  # (N - 6999800, E - 199800)
    header = ["", "IMO", "Vessel_Name", "AIS_Timestamp", "AIS_Longtitude", "AIS_Latitude",
              "AIS_Speed_Over_Ground", "AIS_Heading", "AIS_Breadth_Moulded",
              "AIS_Breadth_Extreme", "AIS_Length_Overall", "AIS_East", "AIS_North"]
    rows = [[k, "9123456", "TEST", f"2020-01-03 10:0{k}:00", lon[k], lat[k], "10.5", "200",
             "12", "12.5", "75", en[k, 1], en[k, 0]] for k in range(2)]
    rep = load_ais(_write(tmp_path / "vessel_data_local.csv", header, rows))
    assert rep.fmt == "thesis" and rep.mmsi[0] == 9123456 and rep.length[0] == 75
    assert rep.t[1] - rep.t[0] == 60.0
    no_ll = [h for h in header if h not in ("AIS_Longtitude", "AIS_Latitude")]
    rows2 = [[r[i] for i, h in enumerate(header) if h in no_ll] for r in rows]
    rep2 = load_ais(_write(tmp_path / "thesis_en.csv", no_ll, rows2))
    assert np.allclose(rep2.lat, lat, atol=1e-7) and np.allclose(rep2.lon, lon, atol=1e-7)


@pytest.mark.parametrize("mutate,line,fld", [
    (lambda r: r.__setitem__(2, "95.0"), 4, "lat"),
    (lambda r: r.__setitem__(3, "east"), 4, "lon"),
    (lambda r: r.__setitem__(1, "2017-13-05 19:00"), 4, "timestamp"),
    (lambda r: r.__setitem__(4, "-3"), 4, "sog"),
    (lambda r: r.pop(), 4, None),
])
def test_malformed_file_names_file_line_field(tmp_path, mutate, line, fld):
    with open(sample_file("dma"), newline="") as fh:
        rows = list(csv.reader(fh))
    mutate(rows[3])
    path = _write(tmp_path / "broken.csv", rows[0], rows[1:])
    with pytest.raises(AISFormatError) as exc:
        load_ais(path)
    msg = str(exc.value)
    assert "broken.csv" in msg and f"line {line}" in msg
    if fld:
        assert repr(fld) in msg and exc.value.field == fld
    assert exc.value.line == line


def test_missing_column_and_unknown_header(tmp_path):
    p = _write(tmp_path / "x.csv", ["mmsi", "timestamp", "lat"], [["1", "2017-01-01T00:00:00Z",
                                                                   "57"]])
    with pytest.raises(AISFormatError, match="x.csv, line 1"):
        load_ais(p)
    with pytest.raises(FileNotFoundError):
        load_ais(tmp_path / "nope.csv")


def test_cleaning_grid_bearing_gaps_speeds_interpolation(tmp_path):
    t0 = "2020-01-03T10:00:"
    lat0, lon0 = 63.98527, 9.06349
    dlat = 500.0 / 111400.0  # ~500 m north per minute = 16 kn
    rows = []
    for k in range(6):
        rows.append(["1", f"2020-01-03T10:{k:02d}:00Z", f"{lat0 + k * dlat:.6f}", f"{lon0:.6f}",
                     "16", "0.0", "", "", "", "", ""])
    rows.insert(3, ["1", "2020-01-03T10:02:30Z", f"{lat0 + 1.0:.6f}", f"{lon0:.6f}", "16", "0",
                    "", "", "", "", ""])  # impossible jump (111 km in 30 s)
    rows.append(["1", "2020-01-03T12:00:00Z", f"{lat0:.6f}", f"{lon0:.6f}", "0", "", "", "", "",
                 "", ""])  # after a 2 h gap
    rows.append(["1", "2020-01-03T12:01:00Z", f"{lat0:.6f}", f"{lon0 + 0.001:.6f}", "2", "", "",
                 "", "", "", ""])
    hdr = ["mmsi", "timestamp", "lat", "lon", "sog", "cog", "heading", "length", "name",
           "ship_type", "nav_status"]
    rep = load_ais(_write(tmp_path / "t.csv", hdr, rows))
    fr = LocalFrame(33, 194800.0, 7094800.0)
    tracks = clean_tracks(rep, fr, max_gap_s=1800)
    assert [len(t.t) for t in tracks] == [6, 2]  # jump dropped, split at the gap
    tr = tracks[0]
    assert np.degrees(tr.cog[0]) == pytest.approx(5.339, abs=0.01)  # true 0 -> grid +5.34
    assert tr.sog[0] == pytest.approx(16 * KNOT)
    mid = tr.position_at(tr.t[0] + 30.0)
    assert mid == pytest.approx(0.5 * (tr.xy[0] + tr.xy[1]))
    rs = tr.resample(10.0)
    assert len(rs.t) == 31 and np.allclose(rs.xy[6], tr.xy[1])
    # the track heads grid bearing ~ +5.3 deg: moving north, slightly east in grid
    d = tr.xy[-1] - tr.xy[0]
    assert math.degrees(math.atan2(d[1], d[0])) == pytest.approx(5.34, abs=0.05)


def test_replay_follows_track_in_sim_time():
    tracks = clean_tracks(load_ais(sample_file("dma")), max_gap_s=120)
    t0 = tracks[0].t[0]
    ships = replay_ships(tracks, t0)
    for t in (0.0, 100.0, 457.5):
        ships.set_time(t)
        for k, tr in enumerate(tracks):
            assert ships.position[k] == pytest.approx(tr.position_at(t0 + t), abs=1e-6)


def test_loading_thousands_of_reports(tmp_path):
    # The loading time is measured by benchmarks/ais_loading.py, not asserted here.
    with open(sample_file("marinecadastre"), newline="") as fh:
        rows = list(csv.reader(fh))
    body = rows[1:] * 6  # 5,832 reports
    path = _write(tmp_path / "big.csv", rows[0], body)
    rep = load_ais(path)
    tracks = clean_tracks(rep)
    assert len(rep) == 5832 and tracks
    ref = clean_tracks(load_ais(sample_file("marinecadastre")))
    assert {t.mmsi for t in tracks} == {t.mmsi for t in ref}


def test_nmea_via_pyais(tmp_path):
    pyais = pytest.importorskip("pyais")
    lines = []
    for k in range(3):
        msg = {"type": 1, "mmsi": 257000000, "lat": 63.98 + 0.001 * k, "lon": 9.06,
               "speed": 10.0, "course": 45.0, "heading": 44}
        for s in pyais.encode_dict(msg, radio_channel="A", talker_id="AI"):
            lines.append(f"\\c:{1578045600 + 10 * k}*00\\{s}")
    lines.append(f"{'2020-01-03T10:00:30Z'} "
                 + pyais.encode_dict({"type": 1, "mmsi": 257000001, "lat": 63.9, "lon": 9.0,
                                      "speed": 5.0, "course": 90.0})[0])
    p = tmp_path / "log.nmea"
    p.write_text("\n".join(lines) + "\n")
    rep = load_ais(p)
    assert rep.fmt == "nmea" and len(rep) == 4
    sel = rep.mmsi == 257000000
    assert np.allclose(rep.lat[sel], [63.98, 63.981, 63.982], atol=1e-4)
    assert np.allclose(np.diff(rep.t[sel]), 10.0) and rep.sog[sel][0] == pytest.approx(10.0)
    bad = tmp_path / "bad.nmea"
    bad.write_text(lines[0] + "\n!AIVDM,1,1,,A,13u?etPv2;0n:dDPwUM1U1Cb069D,0*24\n")
    with pytest.raises(AISFormatError, match=r"bad.nmea, line 2, field 'time'"):
        load_ais(bad)
