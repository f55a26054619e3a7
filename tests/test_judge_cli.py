"""``colav judge``: AIS tracks -> verdict table and figures (colav.evaluation.judge_ais)."""

import csv
import math
import subprocess
import sys

import numpy as np
import pytest

from colav.cli import main
from colav.data.ais import AISFormatError, load_ais, sample_file
from colav.evaluation.judge_ais import (
    STATUS_JUDGED,
    STATUS_NO_OVERLAP,
    ShipTrack,
    judge_ais_file,
    time_grid,
)

HEADER = ["mmsi", "timestamp", "lat", "lon", "sog", "cog", "heading", "length", "name",
          "ship_type", "nav_status"]
LAT0, LON0 = 57.0, 11.0
M_PER_DEG_LAT = 111_360.0  # near 57 N (good to ~0.1 %)


def _iso(t):
    return f"2020-06-01T12:{int(t) // 60:02d}:{int(t) % 60:02d}Z"


def _ship(mmsi, name, x0, y0, cog_deg, sog_kn, times, length=""):
    """Tidy rows of a ship on a straight line from (x0 north, y0 east) [m] from LAT0/LON0."""
    v = sog_kn * 1852 / 3600
    c = math.radians(cog_deg)
    rows = []
    for t in times:
        x, y = x0 + v * t * math.cos(c), y0 + v * t * math.sin(c)
        lat = LAT0 + x / M_PER_DEG_LAT
        lon = LON0 + y / (M_PER_DEG_LAT * math.cos(math.radians(lat)))
        rows.append([str(mmsi), _iso(t), f"{lat:.7f}", f"{lon:.7f}", f"{sog_kn:.1f}",
                     f"{cog_deg % 360:.1f}", "", length, name, "Cargo", "Under way"])
    return rows


def _head_on_rows(offset=200.0):
    """Own ship north-bound at 10 kn; target 6 km north (``offset`` m east), south-bound."""
    times = range(0, 1200, 10)
    return (_ship(111000111, "OWN", 0.0, 0.0, 0.0, 10.0, times, "120")
            + _ship(222000222, "HEADON", 6000.0, offset, 180.0, 10.0, times, "80"))


def _write(path, rows, header=HEADER):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def _cli_error(capsys, tmp_path, argv):
    # --out in tmp_path: a regression that wrote output must not write into the cwd
    rc = main(["judge", *map(str, argv), "--out", str(tmp_path / "cli_out")])
    err = capsys.readouterr().err
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("colav judge: error: "), err
    return lines[0]


# -- end to end on the shipped sample --------------------------------------------------------------
def test_dma_sample_end_to_end(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["judge", str(sample_file("dma")), "--out", str(out)])
    stdout = capsys.readouterr().out
    assert rc == 0
    assert (out / "verdicts.csv").is_file() and (out / "verdicts.md").is_file()
    figs = sorted(out.glob("fig_*.png"))
    assert [f.name for f in figs] == ["fig_265410000_265550210.png"]
    assert figs[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figs[0].stat().st_size > 10_000
    with open(out / "verdicts.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1  # one row per target
    r = rows[0]
    assert r["mmsi"] == "265550210" and r["name"] == "TANKSKAR" and r["status"] == "judged"
    assert r["length_source"] == "default" and float(r["length_m"]) == 50.0
    assert 360 < float(r["cpa_distance"]) < 400  # PROVENANCE: closest approach ~380 m
    assert r["cpa_utc"].startswith("2017-07-05T19:08:3")  # 19:08:32 UTC
    for key in ("situation", "compliant", "colreg_score", "passing_side", "crossed",
                "latch_time", "latch_range", "violation_collision", "score_safety"):
        assert key in r
    md = (out / "verdicts.md").read_text()
    table = [ln for ln in md.splitlines() if ln.startswith("| 265550210 ")]
    assert len(table) == 1 and "TANKSKAR" in table[0]
    assert table[0] in stdout  # the table is printed
    assert "265410000 STENA JUTLANDICA" in md and "the file's first report, line 2" in md
    assert f"wrote {out / 'verdicts.csv'}" in stdout


def test_dma_sample_library_own_choice():
    a = judge_ais_file(sample_file("dma"))
    b = judge_ais_file(sample_file("dma"), own_mmsi=265550210, dt=2.0, targets=[265410000])
    assert a.own.mmsi == 265410000 and [r.ship.mmsi for r in a.targets] == [265550210]
    assert b.own.mmsi == 265550210 and b.dt == 2.0
    va, vb = a.targets[0].verdict, b.targets[0].verdict
    # CPA distance is symmetric in the two ships and hardly depends on the grid step.
    assert vb.cpa_distance == pytest.approx(va.cpa_distance, abs=2.0)
    assert a.files == {}  # no out_dir, nothing written
    rep = load_ais(sample_file("dma"))  # file lines kept per report (header = line 1)
    assert rep.line.min() == 2 and rep.line.max() == 256 and len(set(rep.line)) == 255
    assert list(a.targets[0].ship.lines[:2]) == [157, 158]


# -- synthetic geometry ----------------------------------------------------------------------------
def test_synthetic_head_on(tmp_path):
    path = _write(tmp_path / "head_on.csv", _head_on_rows(200.0))
    res = judge_ais_file(path, out_dir=tmp_path / "out")
    (r,) = res.targets
    v = r.verdict
    assert r.status == STATUS_JUDGED and res.own.mmsi == 111000111
    assert res.own.length == 120.0 and r.ship.length == 80.0 and r.ship.length_source == "ais"
    assert v.situation == "head_on"
    assert v.cpa_distance == pytest.approx(200.0, abs=3.0)
    # Both at 10 kn from 6000 m apart: CPA after 6000 / (2 * 5.144 m/s) = 583 s.
    assert v.cpa_time == pytest.approx(6000 / (2 * 10 * 1852 / 3600), abs=3.0)
    assert v.passing_side == "starboard" and not v.compliant
    assert not v.manoeuvred
    # Frame: x north, y east; the own ship sails true north at 10 kn. In the UTM grid (zone 32,
    # 2 deg east of its central meridian) true north is ~1.7 deg west of grid north: the grid
    # course and the direction of the track agree (COG converted from true to grid bearings).
    assert np.all(np.diff(r.own[:, 0]) > 0)
    assert r.own[:, 3] == pytest.approx(10 * 1852 / 3600)
    d = r.own[-1, :2] - r.own[0, :2]
    course = np.degrees(np.angle(np.exp(1j * r.own[:, 2])))
    assert -2.0 < course.mean() < -1.4
    assert math.degrees(math.atan2(d[1], d[0])) == pytest.approx(course.mean(), abs=0.1)
    assert (tmp_path / "out" / "fig_111000111_222000222.png").is_file()


def test_synthetic_no_overlap_is_reported(tmp_path, capsys):
    rows = _head_on_rows() + _ship(333000333, "LATER", 0.0, 3000.0, 90.0, 8.0,
                                   range(1300, 1500, 10))
    path = _write(tmp_path / "three.csv", rows)
    rc = main(["judge", str(path), "--out", str(tmp_path / "o"), "--dt", "10"])
    out = capsys.readouterr().out
    assert rc == 0
    with open(tmp_path / "o" / "verdicts.csv", newline="") as fh:
        got = {r["mmsi"]: r for r in csv.DictReader(fh)}
    assert set(got) == {"222000222", "333000333"}
    assert got["333000333"]["status"] == STATUS_NO_OVERLAP and got["333000333"]["situation"] == ""
    assert got["222000222"]["situation"] == "head_on"
    assert "| 333000333 | LATER | not judged: no time overlap" in out
    assert len(list((tmp_path / "o").glob("fig_*.png"))) == 1


def test_course_interpolated_on_unit_circle_and_grid():
    tr = ShipTrack(1, "", np.array([0.0, 10.0]), np.zeros((2, 2)),
                   np.radians([359.0, 1.0]), np.array([2.0, 4.0]), 50.0, "default",
                   np.array([2, 3]))
    row = tr.sample([5.0])[0]
    assert math.degrees(np.angle(np.exp(1j * row[2]))) == pytest.approx(0.0, abs=1e-9)
    assert row[3] == pytest.approx(3.0)
    assert list(time_grid(0.0, 12.0, 5.0)) == [0.0, 5.0, 10.0, 12.0]
    assert list(time_grid(0.0, 10.0, 5.0)) == [0.0, 5.0, 10.0]


# -- bad input: file, line and field named ---------------------------------------------------------
def test_duplicate_time_names_line(tmp_path, capsys):
    rows = _head_on_rows()
    rows.insert(5, list(rows[4]))  # data rows 4 and 5 are lines 6 and 7
    path = _write(tmp_path / "dup.csv", rows)
    msg = _cli_error(capsys, tmp_path, [path])
    assert f"{path}, line 7, field 'timestamp'" in msg
    assert "repeats the time of its report on line 6" in msg and "111000111" in msg


def test_out_of_order_time_names_line(tmp_path, capsys):
    rows = _head_on_rows()
    tgt = [i for i, r in enumerate(rows) if r[0] == "222000222"]
    a, b = tgt[3], tgt[4]
    rows[a], rows[b] = rows[b], rows[a]
    path = _write(tmp_path / "order.csv", rows)
    msg = _cli_error(capsys, tmp_path, [path])
    assert f"{path}, line {b + 2}, field 'timestamp'" in msg
    assert f"is earlier than its report on line {a + 2}" in msg and "222000222" in msg
    # clean_tracks would have re-sorted silently; the library raises the same error
    with pytest.raises(AISFormatError) as exc:
        judge_ais_file(path)
    assert exc.value.line == b + 2 and exc.value.field == "timestamp"


@pytest.mark.parametrize("col,value", [("sog", ""), ("sog", "102.3"), ("cog", "nan"),
                                       ("cog", "360")])
def test_missing_sog_cog_names_line_and_field(tmp_path, capsys, col, value):
    rows = _head_on_rows()
    k = 150  # a target report: line 152
    rows[k][HEADER.index(col)] = value
    path = _write(tmp_path / "na.csv", rows)
    msg = _cli_error(capsys, tmp_path, [path])
    assert f"{path}, line {k + 2}, field {col!r}" in msg and "not available" in msg


@pytest.mark.parametrize("value,problem", [("", "value missing"), ("91", "not available")])
def test_missing_lat_names_line_and_field(tmp_path, capsys, value, problem):
    rows = _head_on_rows()
    rows[9][HEADER.index("lat")] = value
    path = _write(tmp_path / "lat.csv", rows)
    msg = _cli_error(capsys, tmp_path, [path])
    assert f"{path}, line 11, field 'lat'" in msg and problem in msg


def test_earliest_bad_line_is_named(tmp_path, capsys):
    rows = _head_on_rows()
    rows[150][HEADER.index("sog")] = ""  # line 152 (target)
    rows[30][HEADER.index("cog")] = ""  # line 32 (own ship)
    path = _write(tmp_path / "two.csv", rows)
    assert f"{path}, line 32, field 'cog'" in _cli_error(capsys, tmp_path, [path])


def test_missing_own_ship_lists_mmsis(tmp_path, capsys):
    path = _write(tmp_path / "ok.csv", _head_on_rows())
    msg = _cli_error(capsys, tmp_path, [path, "--own", "999"])
    assert f"{path}, field 'mmsi'" in msg and "999 is not in the file" in msg
    assert "111000111 (OWN), 222000222 (HEADON)" in msg
    msg = _cli_error(capsys, tmp_path, [path, "--targets", "222000222,5"])
    assert "target MMSI 5 is not in the file" in msg


def test_single_report_ship_names_line(tmp_path, capsys):
    rows = _head_on_rows() + _ship(444000444, "ONCE", 0.0, 900.0, 0.0, 5.0, [30])
    path = _write(tmp_path / "single.csv", rows)
    n = len(rows) + 1
    msg = _cli_error(capsys, tmp_path, [path])
    assert f"{path}, line {n}, field 'mmsi'" in msg and "444000444 has a single report" in msg
    # leaving it out with --targets judges the rest
    assert main(["judge", str(path), "--targets", "222000222", "--no-figures",
                 "--out", str(tmp_path / "o")]) == 0


def test_malformed_row_and_unknown_preset(tmp_path, capsys):
    rows = _head_on_rows()
    rows[2] = rows[2][:5]
    path = _write(tmp_path / "short.csv", rows)
    assert f"{path}, line 4: 5 fields, header has 11" in _cli_error(capsys, tmp_path, [path])
    good = _write(tmp_path / "ok.csv", _head_on_rows())
    msg = _cli_error(capsys, tmp_path, [good, "--preset", "nope"])
    assert "unknown COLREG preset 'nope'" in msg and "colav" in msg
    assert "not found" in _cli_error(capsys, tmp_path, [tmp_path / "missing.csv"])


def test_help_explains_itself(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["judge", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for phrase in ("TRACKS.csv", "--own", "first report", "mmsi,timestamp,lat,lon,sog,cog",
                   "x north / y east", "--dt", "verdicts.csv", "verdicts.md", "fig_", "--preset",
                   "exit status 2"):
        assert phrase in text, phrase


def test_exit_status_from_the_entry_point(tmp_path):
    p = subprocess.run([sys.executable, "-m", "colav.cli", "judge", str(tmp_path / "none.csv")],
                       check=False, capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert p.stderr.startswith("colav judge: error: ") and p.stdout == ""
