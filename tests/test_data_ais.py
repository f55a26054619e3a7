"""AIS loading (tidy, thesis, DMA, MarineCadastre, NMEA), cleaning and replay."""

import csv
import gzip
import hashlib
import math
import sys
import warnings

import numpy as np
import pytest

from colav.data.ais import (KNOT, AISDataWarning, AISFormatError, AISReports, clean_tracks,
                            load_ais, nmea_checksum, replay_ships, sample_file)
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


def _tag(fields: str) -> str:
    """An NMEA 4.10 tag block with its checksum."""
    return f"\\{fields}*{nmea_checksum(fields)}\\"


def test_nmea_via_pyais(tmp_path):
    pyais = pytest.importorskip("pyais")
    lines = []
    for k in range(3):
        msg = {"type": 1, "mmsi": 257000000, "lat": 63.98 + 0.001 * k, "lon": 9.06,
               "speed": 10.0, "course": 45.0, "heading": 44}
        for s in pyais.encode_dict(msg, radio_channel="A", talker_id="AI"):
            lines.append(_tag(f"c:{1578045600 + 10 * k}") + s)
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


# -- rejected input names file, line and field; drops are counted and reported (issue 16) --------
_SAMPLE_DIGESTS = {  # computed before the issue-16 loader changes
    "dma": "a28e1d8d43f02b43956e6ad3fdb7eeb720009515a7829aaa8e6510ac158a7b07",
    "marinecadastre": "17d5999c37db37e58dcc0f5e8bd796ba535829db0db8f22116073edef2908081",
}


@pytest.mark.parametrize("name", sorted(_SAMPLE_DIGESTS))
def test_shipped_samples_load_exactly_as_before(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a valid file loads without a warning
        r = load_ais(sample_file(name))
    h = hashlib.sha256()
    for a in (r.mmsi, r.t, r.lat, r.lon, r.sog, r.cog, r.heading, r.length, r.line):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr(sorted(r.names.items())).encode())
    h.update(repr(sorted(r.ship_types.items())).encode())
    assert h.hexdigest() == _SAMPLE_DIGESTS[name]
    assert r.dropped == {} and r.encoding == "utf-8"


def _sample_rows():
    with open(sample_file("dma"), newline="") as fh:
        return list(csv.reader(fh))


def _broken(tmp_path, col, value, k=3, name="broken.csv"):
    """The DMA sample with ``rows[k][col] = value`` (file line k + 1)."""
    rows = _sample_rows()
    rows[k][rows[0].index(col)] = value
    return _write(tmp_path / name, rows[0], rows[1:])


def _raises_at(path, line, fld):
    with pytest.raises(AISFormatError) as exc:
        load_ais(path)
    assert exc.value.line == line and exc.value.field == fld, str(exc.value)
    msg = str(exc.value)
    assert msg.startswith(f"{path}, line {line}" + (f", field {fld!r}:" if fld else ":"))
    return msg


def test_latin1_file_is_read_as_latin1(tmp_path):
    rows = _sample_rows()
    rows[1][rows[0].index("name")] = "SJÖFART ÆGIR"  # the ship of line 2 and of many more
    for k in range(2, len(rows)):
        if rows[k][0] == rows[1][0]:
            rows[k][rows[0].index("name")] = "SJÖFART ÆGIR"
    p = tmp_path / "latin1.csv"
    with open(p, "w", newline="", encoding="latin-1") as fh:
        csv.writer(fh).writerows(rows)
    rep = load_ais(p)
    ref = load_ais(sample_file("dma"))
    assert rep.encoding == "cp1252" and rep.names[int(rows[1][0])] == "SJÖFART ÆGIR"
    assert np.array_equal(rep.t, ref.t) and np.array_equal(rep.lat, ref.lat)
    p2 = tmp_path / "utf8bom.csv"
    p2.write_bytes(b"\xef\xbb\xbf" + p.read_bytes().decode("latin-1").encode("utf-8"))
    rep2 = load_ais(p2)
    assert rep2.encoding == "utf-8" and rep2.names == rep.names


@pytest.mark.parametrize("junk,suffix", [(b"\x00\x00\x01\x02", ".csv"), (b"\x81\x8d\x90", ".csv"),
                                         (b"\x00\x00", ".nmea")])
def test_binary_data_names_file_and_line(tmp_path, junk, suffix):
    lines = sample_file("dma").read_bytes().split(b"\n")
    lines[4] = lines[4][:10] + junk + lines[4][10:]  # line 5
    p = tmp_path / f"bin{suffix}"
    p.write_bytes(b"\n".join(lines))
    msg = _raises_at(p, 5, None)
    assert "binary data" in msg and "column 11" in msg


def test_compressed_file_names_line_1(tmp_path):
    p = tmp_path / "aisdk.csv"
    p.write_bytes(gzip.compress(sample_file("dma").read_bytes()))
    assert "decompress" in _raises_at(p, 1, None)


@pytest.mark.parametrize("value", ["9" * 25, "1e400", "inf", "-5", "2654.5", "1234567890", "x1",
                                   ""])
def test_bad_vessel_id_names_line_and_field(tmp_path, value):
    _raises_at(_broken(tmp_path, "mmsi", value), 4, "mmsi")


def test_vessel_id_written_as_float_is_read(tmp_path):
    rows = _sample_rows()
    for r in rows[1:]:
        r[0] += ".0"  # as pandas writes an int column with a missing value
    rep = load_ais(_write(tmp_path / "f.csv", rows[0], rows[1:]))
    assert rep.vessels == [265410000, 265550210]


@pytest.mark.parametrize("value", ["2017-07-05T25:61:61Z", "2017-07-05T24:00:00Z",
                                   "2017-07-05T19:60:00Z", "2017-07-05T19:00:60Z",
                                   "2017-02-30T10:00:00Z", "2017-07-05T19:00:00+25:00",
                                   "0000-01-01T00:00:00Z"])
def test_impossible_time_names_line_and_field(tmp_path, value):
    _raises_at(_broken(tmp_path, "timestamp", value), 4, "timestamp")


def test_impossible_dma_time_names_line_and_field(tmp_path):
    p = _write(tmp_path / "aisdk.csv", ["# Timestamp", "MMSI", "Latitude", "Longitude"],
               [["05/07/2017 19:00:00", "265410000", "57.7", "11.9"],
                ["05/07/2017 25:61:61", "265410000", "57.7", "11.9"]])
    assert "impossible time of day 25:61:61" in _raises_at(p, 3, "# timestamp")


def test_not_available_position_is_nan_and_dropped_by_cleaning(tmp_path):
    rows = _sample_rows()
    rows[3][2] = "91"  # lat not available, line 4
    rows[10][3] = "181.0"  # lon not available, line 11
    rep = load_ais(_write(tmp_path / "na.csv", rows[0], rows[1:]))
    assert len(rep) == 255
    k4, k11 = (int(np.flatnonzero(rep.line == n)[0]) for n in (4, 11))
    assert np.isnan(rep.lat[k4]) and np.isfinite(rep.lon[k4])
    assert np.isnan(rep.lon[k11]) and np.isfinite(rep.lat[k11])
    with pytest.warns(AISDataWarning, match=r"position not available 2 \(lines 4, 11\)"):
        tracks = clean_tracks(rep, max_gap_s=120)
    assert sorted(tracks.dropped["position not available"].tolist()) == sorted([k4, k11])
    assert sum(len(t.t) for t in tracks) == 253 and np.all(np.isfinite(tracks[0].xy))


@pytest.mark.parametrize("col,value", [("lat", "-91"), ("lat", "90.5"), ("lat", "inf"),
                                       ("lon", "181.5"), ("lon", "-181"), ("lon", "")])
def test_impossible_position_names_line_and_field(tmp_path, col, value):
    _raises_at(_broken(tmp_path, col, value), 4, col)


@pytest.mark.parametrize("col,value", [("heading", "400"), ("heading", "512"), ("heading", "-1"),
                                       ("cog", "-5"), ("sog", "inf"), ("sog", "-0.1"),
                                       ("length", "-3"), ("length", "1e999")])
def test_impossible_value_names_line_and_field(tmp_path, col, value):
    _raises_at(_broken(tmp_path, col, value), 4, col)


def test_not_available_codes_are_nan(tmp_path):
    rows = _sample_rows()
    h = rows[0]
    rows[3][h.index("heading")], rows[3][h.index("cog")], rows[3][h.index("sog")] = \
        "511", "360.0", "102.3"
    rows[4][h.index("heading")], rows[4][h.index("length")] = "360", "0"
    rep = load_ais(_write(tmp_path / "na.csv", h, rows[1:]))
    k4, k5 = (int(np.flatnonzero(rep.line == n)[0]) for n in (4, 5))
    assert np.isnan([rep.heading[k4], rep.cog[k4], rep.sog[k4]]).all()
    assert rep.heading[k5] == 360.0 and rep.length[k5] == 0.0


def test_line_numbers_count_a_quoted_newline(tmp_path):
    rows = _sample_rows()
    rows[2][rows[0].index("name")] = "TWO\nLINES"  # row 2 takes file lines 3 and 4
    rows[5][2] = "95"  # file line 7 (the old count, one record a line, said 6)
    p = _write(tmp_path / "nl.csv", rows[0], rows[1:])
    _raises_at(p, 7, "lat")
    rows[5][2] = rows[6][2]
    rep = load_ais(_write(tmp_path / "nl2.csv", rows[0], rows[1:]))
    assert sorted(rep.line.tolist())[:4] == [2, 3, 5, 6]


def test_short_row_names_the_first_missing_field(tmp_path):
    rows = _sample_rows()
    rows[3] = rows[3][:5]
    msg = _raises_at(_write(tmp_path / "short.csv", rows[0], rows[1:]), 4, None)
    assert "5 fields, header has 11 (no value for 'cog'" in msg


# -- NMEA -----------------------------------------------------------------------------------------
_GOOD = "!AIVDM,1,1,,A,13u?etPv2;0n:dDPwUM1U1Cb069D,0*24"  # MMSI 265547250, 57.660353 N


def test_nmea_checksum_known_values():
    # pyais-independent: the sentences of the pyais and gpsd documentation
    assert nmea_checksum(_GOOD[1:-3]) == "24"
    assert nmea_checksum("AIVDM,1,1,,B,177KQJ5000G?tO`K>RA1wUbN0TKH,0") == "5C"
    assert nmea_checksum("c:1578045600") == "{:02X}".format(
        np.bitwise_xor.reduce(np.frombuffer(b"c:1578045600", np.uint8)))


def _sentence(payload: str, total=1, num=1, seq="", talker="AI"):
    body = f"{talker}VDM,{total},{num},{seq},A,{payload},0"
    return f"!{body}*{nmea_checksum(body)}"


def test_nmea_checksums_and_fragments_without_pyais(tmp_path):
    """The line scan (checksums, tag blocks, fragments, times) needs no pyais."""
    from colav.data.ais import _nmea_messages

    bad = _GOOD.replace("13u?", "13v?")  # one payload character changed
    lines = [
        "1578045600 " + _GOOD,  # 1: kept
        "1578045601 " + bad,  # 2: checksum mismatch
        "1578045602 " + _GOOD[:-3],  # 3: no checksum
        "\\c:1578045603*00\\" + _GOOD,  # 4: tag block checksum mismatch
        _tag("c:1578045604") + _GOOD,  # 5: kept
        _sentence("AAAA", 2, 2, "3"),  # 6: fragment 2 without fragment 1
        _sentence("BBBB", 2, 1, "4"),  # 7: fragment 1 ...
        _sentence("CCCC", 2, 2, "4"),  # 8: ... and 2: kept (line 8)
        "",
        _sentence("DDDD", 2, 1, "5", talker="BS"),  # 10: never completed
        _GOOD[:-2] + "24",  # 11: kept (no time: the decoder decides)
        _GOOD[:-2] + "zz",  # 12: checksum not hex
    ]
    dropped = {}
    got = list(_nmea_messages(tmp_path / "x.nmea", "\n".join(lines), dropped))
    assert [(ln, t) for ln, t, _ in got] == [(1, 1578045600.0), (5, 1578045604.0), (8, None),
                                            (11, None)]
    assert got[2][2] == [_sentence("BBBB", 2, 1, "4"), _sentence("CCCC", 2, 2, "4")]
    assert dropped == {"checksum mismatch": [2, 12], "no checksum (truncated sentence)": [3],
                       "tag block checksum mismatch": [4],
                       "incomplete multi-sentence message": [6, 10]}


@pytest.mark.parametrize("line,fld", [
    ("1578045600000 " + _GOOD, "time"),  # milliseconds
    (_GOOD + ",nan", "time"),
    (_GOOD + ",1e30", "time"),
    ("2020-01-03T25:00:00Z " + _GOOD, "time"),
    ("\\c:99999999999999*" + nmea_checksum("c:99999999999999") + "\\" + _GOOD, "time"),
    ("1578045600 " + _sentence("AAAA", 3, 4), "fragment count"),
    ("1578045600 !AIXDM,1,1,,A,AAAA,0*" + nmea_checksum("AIXDM,1,1,,A,AAAA,0"), "sentence"),
    ("1578045600 !AIVDM,1,1,,A*" + nmea_checksum("AIVDM,1,1,,A"), "sentence"),
])
def test_nmea_bad_line_names_line_and_field(tmp_path, line, fld):
    from colav.data.ais import _nmea_messages

    with pytest.raises(AISFormatError) as exc:
        list(_nmea_messages(tmp_path / "x.nmea", _GOOD + ",1578045600\n" + line + "\n", {}))
    assert exc.value.line == 2 and exc.value.field == fld, str(exc.value)


def test_nmea_without_pyais_names_file_and_install(tmp_path, monkeypatch):
    p = tmp_path / "log.nmea"
    p.write_text("1578045600 " + _GOOD + "\n")
    monkeypatch.setitem(sys.modules, "pyais", None)
    with pytest.raises(ImportError, match=r"log\.nmea.*pip install"):
        load_ais(p)


def test_nmea_drops_are_counted_and_warned(tmp_path):
    pyais = pytest.importorskip("pyais")

    def pos(mmsi, lat, lon, **kw):
        return pyais.encode_dict({"type": 1, "mmsi": mmsi, "lat": lat, "lon": lon,
                                  "speed": 10.0, "course": 45.0, "heading": 44, **kw},
                                 talker_id="AI")[0]

    good = [f"{1578045600 + 10 * k} {pos(257000000, 63.98 + 0.001 * k, 9.06)}" for k in range(4)]
    body, cs = good[2].split("*")
    flipped = body[:-5] + ("A" if body[-5] != "A" else "B") + body[-4:] + "*" + cs
    static = pyais.encode_dict({"type": 5, "mmsi": 257000000, "shipname": "TESTSHIP",
                                "to_bow": 50, "to_stern": 20}, talker_id="AI")
    sa = pos(257000002, 63.9, 9.0).split("*")[0].replace("!AIVDO", "SAVDO")
    lines = [good[0], good[1], flipped, good[3][:-2],  # 3: checksum mismatch, 4: truncated
             static[0],  # 5: first half of a type 5 whose second half never comes
             f"1578045700 {pos(257000001, 91, 181, speed=102.3, course=360, heading=511)}",
             f"1578045710 !{sa}*{nmea_checksum(sa)}",  # talker SA
             static[0], static[1]]  # a complete type 5: name and length
    p = tmp_path / "log.nmea"
    p.write_text("\n".join(lines) + "\n")
    with pytest.warns(AISDataWarning) as rec:
        rep = load_ais(p)
    msg = str(rec[0].message)
    assert f"{p}: dropped 3 lines (4 reports kept)" in msg
    assert "checksum mismatch 1 (line 3)" in msg and "no checksum (truncated sentence) 1" in msg
    assert "incomplete multi-sentence message 1 (line 5)" in msg
    assert rep.dropped == {"checksum mismatch": [3], "no checksum (truncated sentence)": [4],
                           "incomplete multi-sentence message": [5]}
    assert sorted(rep.line.tolist()) == [1, 2, 6, 7]
    na = rep.mmsi == 257000001  # lat 91 / lon 181 etc.: kept, NaN
    assert na.sum() == 1 and np.isnan([rep.lat[na], rep.lon[na], rep.sog[na], rep.cog[na],
                                       rep.heading[na]]).all()
    assert 257000002 in rep.vessels  # any talker (!SAVDO)
    assert rep.names[257000000] == "TESTSHIP" and np.all(rep.length[rep.mmsi == 257000000] == 70)
    assert rep.dropped and rep.encoding == "utf-8"


def test_nmea_impossible_value_names_line_and_field(tmp_path):
    pyais = pytest.importorskip("pyais")
    s = pyais.encode_dict({"type": 1, "mmsi": 257000000, "lat": 63.9, "lon": 9.0,
                           "heading": 400}, talker_id="AI")[0]
    p = tmp_path / "h.nmea"
    p.write_text(f"1578045600 {_GOOD}\n1578045610 {s}\n")
    with pytest.raises(AISFormatError, match=r"h\.nmea, line 2, field 'heading'"):
        load_ais(p)
    s = pyais.encode_dict({"type": 1, "mmsi": 257000000, "lat": 100.0, "lon": 9.0},
                          talker_id="AI")[0]
    p.write_text(f"1578045600 {_GOOD}\n1578045610 {s}\n")
    with pytest.raises(AISFormatError, match=r"h\.nmea, line 2, field 'lat'"):
        load_ais(p)


def test_nmea_all_dropped_names_the_drops(tmp_path):
    p = tmp_path / "x.nmea"
    p.write_text("1578045600 " + _GOOD.replace("13u?", "13v?") + "\n")
    pytest.importorskip("pyais")
    with pytest.raises(AISFormatError, match=r"no position reports \(dropped: checksum mismatch"
                                             r" 1 \(line 1\)\)"):
        load_ais(p)


# -- cleaning reports what it drops ---------------------------------------------------------------
def _reports(rows):
    """AISReports of ``(mmsi, t, lat, lon)`` rows, in the given order, lines 2, 3, ..."""
    a = np.array(rows, float)
    n = len(a)
    nan = np.full(n, np.nan)
    return AISReports(a[:, 0].astype(np.int64), a[:, 1], a[:, 2], a[:, 3], np.full(n, 10.0),
                      nan, nan, nan, source="mem", line=np.arange(n) + 2)


def test_clean_tracks_counts_and_reports_what_it_drops():
    d = 500.0 / 111400.0  # ~500 m north per minute
    rows = [(1, 60.0 * k, 63.9 + k * d, 9.0) for k in range(6)]
    rows.insert(3, (1, 150.0, 64.9, 9.0))  # impossible jump (111 km in 30 s): line 6
    rows.insert(2, (1, 60.0, 63.9 + d, 9.0))  # repeated time: line 4
    rows += [(1, 9000.0, 63.9, 9.0)]  # after a gap, alone: line 10 (short track)
    rows += [(2, 0.0, math.nan, 9.0), (2, 60.0, 63.9, 9.0), (2, 120.0, 63.9 + d, 9.0)]  # line 11
    rep = _reports(rows)
    with pytest.warns(AISDataWarning) as rec:
        tracks = clean_tracks(rep, max_gap_s=1800)
    assert [len(t.t) for t in tracks] == [6, 2] and tracks.gap_splits == 1
    assert {r: rep.line[v].tolist() for r, v in tracks.dropped.items()} == {
        "repeated time stamp": [4], "impossible speed": [6], "short track": [10],
        "position not available": [11]}
    assert tracks.n_dropped == 4 and tracks.n_reports == 12
    msg = str(rec[0].message)
    assert msg.startswith("clean_tracks(mem): dropped 4 of 12 reports: ")
    assert "impossible speed 1 (line 6)" in msg and "2 tracks (1 gap splits > 1800 s)" in msg
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        clean = clean_tracks(_reports([(1, 0.0, 63.9, 9.0), (1, 60.0, 63.9 + d, 9.0)]))
    assert clean.dropped == {} and len(clean) == 1


def test_clean_tracks_sorts_by_vessel_and_time():
    d = 500.0 / 111400.0
    rows = [(m, 60.0 * k, 63.9 + k * d, 9.0 + m * 0.01) for m in (7, 3) for k in range(5)]
    rng = np.random.default_rng(0)
    shuffled = [rows[i] for i in rng.permutation(len(rows))]
    frame = LocalFrame.around([63.9], [9.0])
    got = clean_tracks(_reports(shuffled), frame)
    ref = clean_tracks(_reports(sorted(rows)), frame)
    assert [t.mmsi for t in got] == [3, 7] and got.dropped == {}
    for a, b in zip(got, ref):
        assert np.array_equal(a.t, b.t) and np.allclose(a.xy, b.xy)


@pytest.mark.parametrize("kw", [{"max_gap_s": 0}, {"max_gap_s": float("nan")},
                                {"max_speed_kn": -1}, {"min_reports": 0},
                                {"min_reports": 1.5}])
def test_clean_tracks_argument_ranges(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        clean_tracks(load_ais(sample_file("dma")), **kw)
