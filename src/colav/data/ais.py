r"""AIS position reports: loading (five formats), cleaning into tracks, and replay.

Formats (``load_ais(path, fmt="auto")`` detects them from the header line)
    ``tidy``            colav's tidy CSV (``mmsi,timestamp,lat,lon,sog,cog,heading,length,name,...``,
                        the shipped samples; see ``files/PROVENANCE.md``).
    ``thesis``          the gym-auv/thesis CSV: ``IMO, Vessel_Name, AIS_Timestamp, AIS_Longtitude``
                        (sic, ``AIS_Longitude`` accepted), ``AIS_Latitude, AIS_Speed_Over_Ground,
                        AIS_Heading, ..., AIS_Length_Overall, AIS_East, AIS_North``. The vessel id
                        is the IMO number. Without lat/lon, ``AIS_East/AIS_North`` are read as the
                        thesis frame (UTM 33N, E = 199800 + AIS_East, N = 6999800 + AIS_North).
    ``dma``             Danish Maritime Authority archive CSV (``# Timestamp`` as
                        ``dd/mm/YYYY HH:MM:SS``, ``MMSI, Latitude, Longitude, SOG, COG, Heading,
                        Name, Ship type, Length``...).
    ``marinecadastre``  MarineCadastre.gov / NOAA CSV (``MMSI, BaseDateTime, LAT, LON, SOG, COG,
                        Heading, VesselName, ..., Length``).
    ``nmea``            raw ``!AIVDM``/``!AIVDO`` sentences, decoded with the optional ``pyais``
                        (``pip install colav-drl[ais]``). Each line needs a time: an NMEA 4.10 tag block
                        ``\c:<unix s>``, a leading ISO 8601 or unix time, or a trailing ``,<unix s>``.

All times become UTC seconds since 1970; SOG stays in knots, COG/heading in degrees true; AIS
"not available" values (SOG >= 102.3, COG >= 360, heading 511, lat 91, lon 181) become NaN.
A malformed file raises :class:`AISFormatError`, whose message names the file, the line number
and the field.

Cleaning (:func:`clean_tracks`)
    1. positions to the local metric frame (x north, y east; :class:`~colav.data.frames.LocalFrame`);
       COG and heading converted from true to **grid** bearings (``grid = true + convergence``);
    2. per vessel, sort by time and drop repeated time stamps;
    3. drop reports that imply an impossible speed (> ``max_speed_kn`` from the last kept one);
    4. split into tracks where the gap between reports exceeds ``max_gap_s``;
    5. keep tracks with at least ``min_reports`` reports.
    :meth:`AISTrack.position_at` / :meth:`AISTrack.resample` interpolate positions linearly in time.

Replay (:func:`replay_ships`)
    tracks -> :class:`~colav.world.obstacles.TargetShips` with timed waypoint tracks in simulation
    time ``t_sim = t_utc - t0``.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from colav.data.frames import LocalFrame

KNOT = 1852.0 / 3600.0
"""One knot [m/s]."""


class AISFormatError(ValueError):
    """A malformed AIS file; ``path``, ``line`` and ``field`` say where."""

    def __init__(self, path, line: int | None, fld: str | None, problem: str):
        self.path, self.line, self.field = str(path), line, fld
        where = str(path)
        if line is not None:
            where += f", line {line}"
        if fld is not None:
            where += f", field {fld!r}"
        super().__init__(f"{where}: {problem}")


@dataclass
class AISReports:
    """Position reports as parallel arrays (one entry per report)."""

    mmsi: np.ndarray
    """Vessel id (MMSI; the IMO number for the thesis format) (n,) int64."""
    t: np.ndarray
    """UTC time [s since 1970-01-01] (n,)."""
    lat: np.ndarray
    """Latitude [deg] (n,)."""
    lon: np.ndarray
    """Longitude [deg] (n,)."""
    sog: np.ndarray
    """Speed over ground [kn], NaN if not available (n,)."""
    cog: np.ndarray
    """Course over ground [deg true], NaN if not available (n,)."""
    heading: np.ndarray
    """True heading [deg], NaN if not available (n,)."""
    length: np.ndarray
    """Length overall [m], NaN if unknown (n,)."""
    names: dict = field(default_factory=dict)
    """Vessel id -> name."""
    ship_types: dict = field(default_factory=dict)
    """Vessel id -> ship type (as given by the source)."""
    source: str = ""
    fmt: str = ""
    line: np.ndarray | None = None
    """Line number of each report in the file (n,) int64 (the CSV header is line 1; for NMEA the
    line of the sentence's last fragment), so that checks after loading can name the line."""

    def __len__(self) -> int:
        return len(self.t)

    @property
    def vessels(self) -> list[int]:
        return sorted(set(int(m) for m in self.mmsi))


@dataclass
class AISTrack:
    """One cleaned track of one vessel in a local frame."""

    mmsi: int
    name: str
    t: np.ndarray
    """UTC time [s] (m,), strictly increasing."""
    xy: np.ndarray
    """Position (x north, y east) [m] (m, 2)."""
    sog: np.ndarray
    """Speed over ground [m/s] (m,) (NaN where not reported)."""
    cog: np.ndarray
    """Course over ground, grid bearing [rad] clockwise from grid north (m,) (NaN if absent)."""
    heading: np.ndarray
    """Heading, grid bearing [rad] (m,) (NaN if absent)."""
    length: float
    """Length overall [m] (NaN if unknown)."""
    ship_type: str = ""

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def position_at(self, t) -> np.ndarray:
        """Linear interpolation in time (clamped to the track's time span); ``(..., 2)``."""
        t = np.asarray(t, float)
        return np.stack([np.interp(t, self.t, self.xy[:, 0]),
                         np.interp(t, self.t, self.xy[:, 1])], axis=-1)

    def resample(self, dt: float) -> AISTrack:
        """The track sampled every ``dt`` seconds by linear interpolation in time."""
        if dt <= 0:
            raise ValueError("dt must be positive")
        tt = np.arange(self.t[0], self.t[-1] + 1e-9, dt)
        if tt[-1] < self.t[-1]:
            tt = np.append(tt, self.t[-1])
        nan = np.full(len(tt), np.nan)
        sog = np.interp(tt, self.t, self.sog) if np.all(np.isfinite(self.sog)) else nan
        return AISTrack(self.mmsi, self.name, tt, self.position_at(tt), sog, nan, nan,
                        self.length, self.ship_type)


# -- parsing helpers -------------------------------------------------------------------------------
_EPOCH_DAYS: dict[str, int] = {}


def _days(y: int, m: int, d: int) -> int:
    key = (y, m, d)
    v = _EPOCH_DAYS.get(key)
    if v is None:
        v = _EPOCH_DAYS[key] = (datetime(y, m, d, tzinfo=timezone.utc).toordinal()
                                - datetime(1970, 1, 1).toordinal())
    return v


_ISO = re.compile(r"^(\d{4})-(\d{2})-(\d{2})[T ](\d{2}):(\d{2}):(\d{2})(\.\d+)?(Z|[+-]\d{2}:?\d{2})?$")
_DMY = re.compile(r"^(\d{2})/(\d{2})/(\d{4}) (\d{2}):(\d{2}):(\d{2})$")


def _parse_iso(s: str) -> float:
    m = _ISO.match(s.strip())
    if not m:
        raise ValueError(f"not an ISO 8601 time {s!r} (expected YYYY-MM-DDTHH:MM:SS[Z])")
    y, mo, d, hh, mi, ss = (int(g) for g in m.groups()[:6])
    t = _days(y, mo, d) * 86400.0 + hh * 3600 + mi * 60 + ss
    if m.group(7):
        t += float(m.group(7))
    tz = m.group(8)
    if tz and tz != "Z":
        sign = 1 if tz[0] == "+" else -1
        tz = tz[1:].replace(":", "")
        t -= sign * (int(tz[:2]) * 3600 + int(tz[2:]) * 60)
    return t


def _parse_dmy(s: str) -> float:
    m = _DMY.match(s.strip())
    if not m:
        raise ValueError(f"not a DMA time {s!r} (expected dd/mm/YYYY HH:MM:SS)")
    d, mo, y, hh, mi, ss = (int(g) for g in m.groups())
    return _days(y, mo, d) * 86400.0 + hh * 3600 + mi * 60 + ss


def _num(s: str, nodata: float | None = None, required: bool = False) -> float:
    s = s.strip()
    if s == "" or s.lower() in ("nan", "none", "null", "na"):
        if required:
            raise ValueError("value missing")
        return math.nan
    v = float(s)
    if not math.isfinite(v):
        if required:
            raise ValueError(f"not finite: {s!r}")
        return math.nan
    if nodata is not None and v >= nodata:
        return math.nan
    return v


# Column specs per format: our key -> (accepted header names (lower case), parser, required)
_SPECS = {
    "tidy": {"id": ("mmsi",), "time": ("timestamp",), "lat": ("lat",), "lon": ("lon",),
             "sog": ("sog",), "cog": ("cog",), "heading": ("heading",), "length": ("length",),
             "name": ("name",), "type": ("ship_type",)},
    "thesis": {"id": ("imo",), "time": ("ais_timestamp",),
               "lat": ("ais_latitude",), "lon": ("ais_longtitude", "ais_longitude"),
               "sog": ("ais_speed_over_ground",), "cog": (), "heading": ("ais_heading",),
               "length": ("ais_length_overall",), "name": ("vessel_name",), "type": (),
               "east": ("ais_east",), "north": ("ais_north",)},
    "dma": {"id": ("mmsi",), "time": ("# timestamp", "timestamp"), "lat": ("latitude",),
            "lon": ("longitude",), "sog": ("sog",), "cog": ("cog",), "heading": ("heading",),
            "length": ("length",), "name": ("name",), "type": ("ship type",)},
    "marinecadastre": {"id": ("mmsi",), "time": ("basedatetime",), "lat": ("lat",),
                       "lon": ("lon",), "sog": ("sog",), "cog": ("cog",),
                       "heading": ("heading",), "length": ("length",),
                       "name": ("vesselname",), "type": ("vesseltype",)},
}

THESIS_FRAME = LocalFrame(zone=33, e0=199800.0, n0=6999800.0)
"""The thesis/gym-auv frame: UTM 33N with AIS_East = E - 199800, AIS_North = N - 6999800."""


def detect_format(header: list[str]) -> str:
    h = [c.strip().lower() for c in header]
    if "ais_timestamp" in h:
        return "thesis"
    if "basedatetime" in h:
        return "marinecadastre"
    if "# timestamp" in h or ("type of mobile" in h and "mmsi" in h):
        return "dma"
    if "mmsi" in h and "timestamp" in h and "lat" in h and "lon" in h:
        return "tidy"
    raise ValueError(f"unknown AIS CSV header {header[:6]}...; expected the tidy, thesis, DMA "
                     f"or MarineCadastre columns")


def _col(header_l, names, fmt, key, path, required=True):
    for n in names:
        if n in header_l:
            return header_l.index(n)
    if required:
        raise AISFormatError(path, 1, names[0] if names else key,
                             f"{fmt} format: column missing (header has {header_l})")
    return None


def load_ais(path, fmt: str = "auto") -> AISReports:
    """Read an AIS file (see the module docstring for formats); rows sorted by (id, time)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"AIS file not found: {path}")
    if fmt == "nmea" or (fmt == "auto" and path.suffix.lower() in (".nmea", ".nm4", ".ais",
                                                                   ".txt", ".log")):
        return _load_nmea(path)
    with open(path, newline="", encoding="utf-8-sig") as fh:
        text = fh.read()
    if fmt == "auto" and text.lstrip()[:1] in ("!", "\\", "$"):
        return _load_nmea(path)
    rows = csv.reader(io.StringIO(text))
    try:
        header = next(rows)
    except StopIteration:
        raise AISFormatError(path, None, None, "empty file") from None
    if fmt == "auto":
        try:
            fmt = detect_format(header)
        except ValueError as exc:
            raise AISFormatError(path, 1, None, str(exc)) from None
    if fmt not in _SPECS:
        raise ValueError(f"unknown AIS format {fmt!r}; valid: auto, nmea, {', '.join(_SPECS)}")
    spec = _SPECS[fmt]
    hl = [c.strip().lower() for c in header]
    if fmt == "thesis" and hl and hl[0] == "":
        pass  # a pandas index column: ignored
    i_id = _col(hl, spec["id"], fmt, "id", path)
    i_t = _col(hl, spec["time"], fmt, "time", path)
    has_ll = all(_col(hl, spec[k], fmt, k, path, False) is not None for k in ("lat", "lon"))
    if has_ll:
        i_lat, i_lon = (_col(hl, spec[k], fmt, k, path) for k in ("lat", "lon"))
        i_e = i_n = None
    elif fmt == "thesis":
        i_lat = i_lon = None
        i_e = _col(hl, spec["east"], fmt, "east", path)
        i_n = _col(hl, spec["north"], fmt, "north", path)
    else:
        _col(hl, spec["lat"], fmt, "lat", path)
        _col(hl, spec["lon"], fmt, "lon", path)
    opt = {k: _col(hl, spec[k], fmt, k, path, False) for k in ("sog", "cog", "heading",
                                                             "length", "name", "type")}
    parse_t = _parse_dmy if fmt == "dma" else _parse_iso
    ids, ts, lats, lons, sogs, cogs, heads, lens = [], [], [], [], [], [], [], []
    east, north, lines = [], [], []
    names, types = {}, {}
    ncol = len(header)
    for lineno, row in enumerate(rows, start=2):
        if not row or (len(row) == 1 and not row[0].strip()):
            continue
        if len(row) != ncol:
            raise AISFormatError(path, lineno, None,
                                 f"{len(row)} fields, header has {ncol}")
        f = hl[i_id]
        try:
            vid = int(float(row[i_id]))
            f = hl[i_t]
            t = parse_t(row[i_t])
            if has_ll:
                f = hl[i_lat]
                la = _num(row[i_lat], required=True)
                if not -90.0 <= la <= 90.0:
                    raise ValueError(f"latitude {la} outside [-90, 90]")
                f = hl[i_lon]
                lo = _num(row[i_lon], required=True)
                if not -180.0 <= lo <= 180.0:
                    raise ValueError(f"longitude {lo} outside [-180, 180]")
            else:
                f = hl[i_e]
                east.append(_num(row[i_e], required=True))
                f = hl[i_n]
                north.append(_num(row[i_n], required=True))
                la = lo = math.nan
            vals = []
            for key, nodata in (("sog", 102.3), ("cog", 360.0), ("heading", 511.0),
                                ("length", None)):
                i = opt[key]
                f = hl[i] if i is not None else key
                v = _num(row[i], nodata) if i is not None else math.nan
                if key == "sog" and v < 0:
                    raise ValueError(f"negative speed {v}")
                vals.append(v)
        except ValueError as exc:
            raise AISFormatError(path, lineno, f, f"{exc} (value {row[hl.index(f)] if f in hl else ''!r})") from None
        ids.append(vid)
        lines.append(lineno)
        ts.append(t)
        lats.append(la)
        lons.append(lo)
        sogs.append(vals[0])
        cogs.append(vals[1])
        heads.append(vals[2])
        lens.append(vals[3])
        if opt["name"] is not None and row[opt["name"]].strip():
            names.setdefault(vid, row[opt["name"]].strip())
        if opt["type"] is not None and row[opt["type"]].strip():
            types.setdefault(vid, row[opt["type"]].strip())
    if not ids:
        raise AISFormatError(path, None, None, "no position reports")
    lat, lon = np.array(lats), np.array(lons)
    if not has_ll:
        from colav.data.frames import latlon_to_utm  # noqa: F401  (frame documented above)
        lat, lon = _thesis_en_to_latlon(np.array(east), np.array(north))
    return _finish(ids, ts, lat, lon, sogs, cogs, heads, lens, names, types, path, fmt, lines)


def _finish(ids, ts, lat, lon, sogs, cogs, heads, lens, names, types, path, fmt, lines=None):
    ids = np.array(ids, np.int64)
    ts = np.array(ts, float)
    order = np.lexsort((ts, ids))
    arr = lambda v: np.asarray(v, float)[order]  # noqa: E731
    length = arr(lens)
    return AISReports(ids[order], ts[order], np.asarray(lat, float)[order],
                      np.asarray(lon, float)[order], arr(sogs), arr(cogs), arr(heads), length,
                      names, types, str(path), fmt,
                      None if lines is None else np.asarray(lines, np.int64)[order])


def _thesis_en_to_latlon(e_rel, n_rel):
    """Invert the thesis frame numerically (Newton on the forward UTM series)."""
    from colav.data.frames import latlon_to_utm

    e, n = e_rel + THESIS_FRAME.e0, n_rel + THESIS_FRAME.n0
    lat = np.full(len(e), 64.0)
    lon = np.full(len(e), 9.0)
    for _ in range(6):
        e1, n1 = latlon_to_utm(lat, lon, 33)
        e2, _ = latlon_to_utm(lat, lon + 1e-4, 33)
        _, n3 = latlon_to_utm(lat + 1e-4, lon, 33)
        lon = lon + (e - e1) / ((e2 - e1) / 1e-4)
        lat = lat + (n - n1) / ((n3 - n1) / 1e-4)
    return lat, lon


_TAG_C = re.compile(r"(?:^|[,\\])c:(\d+(?:\.\d+)?)")


def _load_nmea(path: Path) -> AISReports:
    try:
        from pyais import decode  # type: ignore
        from pyais.exceptions import AISBaseException  # type: ignore
    except ImportError:
        raise ImportError(f"reading raw NMEA AIS ({path}) needs the optional package pyais: "
                          f"pip install 'colav-drl[ais]' (or pip install pyais)") from None
    ids, ts, lats, lons, sogs, cogs, heads, lens = [], [], [], [], [], [], [], []
    names, types, static_len, lines = {}, {}, {}, []
    pending: dict = {}
    with open(path, encoding="utf-8", errors="replace") as fh:
        for lineno, raw in enumerate(fh, start=1):
            line = raw.strip()
            if not line:
                continue
            t = None
            body = line
            if body.startswith("\\"):
                end = body.find("\\", 1)
                if end < 0:
                    raise AISFormatError(path, lineno, "tag block", "unterminated tag block")
                m = _TAG_C.search(body[1:end])
                if m:
                    t = float(m.group(1))
                body = body[end + 1:]
            k = body.find("!")
            if k < 0:
                raise AISFormatError(path, lineno, "sentence", "no !AIVDM/!AIVDO sentence")
            prefix, body = body[:k].strip().rstrip(",;"), body[k:]
            star = body.find("*")
            if star >= 0 and len(body) > star + 3:
                tail = body[star + 3:].lstrip(",; ")
                body = body[:star + 3]
                if tail and t is None:
                    try:
                        t = float(tail.split(",")[0])
                    except ValueError:
                        pass
            if prefix and t is None:
                try:
                    t = _parse_iso(prefix) if not prefix.replace(".", "").isdigit() else float(prefix)
                except ValueError:
                    raise AISFormatError(path, lineno, "time", f"cannot read time {prefix!r}") from None
            parts = body.split(",")
            if len(parts) < 7 or not parts[0][1:].startswith(("AIVDM", "AIVDO", "BSVDM", "ABVDM")):
                raise AISFormatError(path, lineno, "sentence", f"not an AIS sentence: {body[:40]!r}")
            try:
                total, num = int(parts[1]), int(parts[2])
            except ValueError:
                raise AISFormatError(path, lineno, "fragment count", f"bad value in {body[:40]!r}") from None
            key = (parts[3], parts[4])
            if total > 1:
                frags = pending.setdefault(key, [])
                frags.append(body)
                if num < total:
                    continue
                sentences = pending.pop(key)
            else:
                sentences = [body]
            try:
                msg = decode(*sentences).asdict()
            except (AISBaseException, ValueError, IndexError) as exc:
                raise AISFormatError(path, lineno, "payload", f"cannot decode: {exc}") from None
            mtype, mmsi = msg.get("msg_type"), int(msg.get("mmsi", 0))
            if mtype in (5, 19, 24):
                name = (msg.get("shipname") or "").strip(" @")
                if name:
                    names.setdefault(mmsi, name)
                if msg.get("to_bow") is not None and msg.get("to_stern") is not None:
                    L = float(msg["to_bow"]) + float(msg["to_stern"])
                    if L > 0:
                        static_len[mmsi] = L
            if mtype not in (1, 2, 3, 18, 19, 27):
                continue
            if t is None:
                raise AISFormatError(path, lineno, "time", "position report without a time (use a "
                                     "\\c: tag block, a leading ISO time or a trailing unix time)")
            la, lo = msg.get("lat"), msg.get("lon")
            if la is None or lo is None or abs(la) > 90 or abs(lo) > 180:
                continue  # position not available
            sog, cog, hdg = msg.get("speed"), msg.get("course"), msg.get("heading")
            ids.append(mmsi)
            lines.append(lineno)
            ts.append(t)
            lats.append(float(la))
            lons.append(float(lo))
            sogs.append(math.nan if sog is None or sog >= 102.3 else float(sog))
            cogs.append(math.nan if cog is None or cog >= 360 else float(cog))
            heads.append(math.nan if hdg is None or hdg >= 511 else float(hdg))
            lens.append(math.nan)
    if not ids:
        raise AISFormatError(path, None, None, "no position reports")
    rep = _finish(ids, ts, lats, lons, sogs, cogs, heads, lens, names, types, path, "nmea", lines)
    for k, m in enumerate(rep.mmsi):
        if int(m) in static_len:
            rep.length[k] = static_len[int(m)]
    return rep


# -- cleaning -------------------------------------------------------------------------------------
def clean_tracks(reports: AISReports, frame: LocalFrame | None = None, max_gap_s: float = 1800.0,
                 max_speed_kn: float = 50.0, min_reports: int = 2) -> list[AISTrack]:
    """Split and clean reports into :class:`AISTrack` s in ``frame`` (default: centred on data).

    ``max_gap_s`` [s]: a longer gap starts a new track (default 30 min). ``max_speed_kn`` [kn]:
    a report implying a faster move from the last kept report of its track is dropped (default
    50 kn; the predecessor used 20 m/s ~ 39 kn). Tracks with fewer than ``min_reports`` are dropped.
    """
    if frame is None:
        frame = LocalFrame.around(reports.lat, reports.lon)
    xy = frame.from_latlon(reports.lat, reports.lon)
    conv = frame.grid_bearing(np.zeros(len(reports)), reports.lat, reports.lon)
    cog = np.radians((reports.cog + conv) % 360.0)
    hdg = np.radians((reports.heading + conv) % 360.0)
    vmax = max_speed_kn * KNOT
    tracks: list[AISTrack] = []
    ids = reports.mmsi
    bounds = np.flatnonzero(np.diff(ids)) + 1
    for lo, hi in zip(np.r_[0, bounds], np.r_[bounds, len(ids)]):
        mmsi = int(ids[lo])
        keep = [lo]
        cur: list[list[int]] = []
        for k in range(lo + 1, hi):
            j = keep[-1]
            dt = reports.t[k] - reports.t[j]
            if dt <= 0:
                continue  # repeated time stamp
            if dt > max_gap_s:
                cur.append(keep)
                keep = [k]
                continue
            d = math.hypot(xy[k, 0] - xy[j, 0], xy[k, 1] - xy[j, 1])
            if d / dt > vmax:
                continue  # impossible jump
            keep.append(k)
        cur.append(keep)
        length = reports.length[lo:hi]
        length = float(np.nanmax(length)) if np.any(np.isfinite(length)) else math.nan
        for idx in cur:
            if len(idx) < min_reports:
                continue
            idx = np.array(idx)
            tracks.append(AISTrack(mmsi, reports.names.get(mmsi, ""), reports.t[idx].copy(),
                                   xy[idx].copy(), reports.sog[idx] * KNOT, cog[idx], hdg[idx],
                                   length, reports.ship_types.get(mmsi, "")))
    return tracks


# -- replay ---------------------------------------------------------------------------------------
def replay_ships(tracks, t0: float, default_length: float = 50.0, beam_ratio: float = 0.17):
    """:class:`TargetShips` that follow ``tracks`` in simulation time ``t_sim = t_utc - t0``.

    Ships without a known length get ``default_length`` [m]; beams are ``beam_ratio * length``.
    Before its first report and after its last a ship holds position (TargetShips semantics).
    """
    from colav.world.obstacles import TargetShips

    tracks = list(tracks)
    n = len(tracks)
    L = np.array([tr.length if math.isfinite(tr.length) and tr.length > 0 else default_length
                  for tr in tracks], float)
    return TargetShips(np.array([tr.xy[0] for tr in tracks]).reshape(n, 2), np.zeros(n),
                       np.zeros(n), L, L * beam_ratio,
                       tracks=[(tr.t - t0, tr.xy) for tr in tracks])


def sample_file(name: str = "dma") -> Path:
    """Path of a shipped AIS sample: ``"dma"`` (Göteborg encounter) or ``"marinecadastre"``."""
    from colav.data.locations import data_file

    files = {"dma": "dma_goteborg_2017-07-05_encounter.csv",
             "marinecadastre": "marinecadastre_boston_2014-01.csv"}
    if name not in files:
        raise ValueError(f"unknown AIS sample {name!r}; valid: {sorted(files)}")
    return data_file(files[name])
