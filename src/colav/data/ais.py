r"""AIS position reports: loading (five formats), cleaning into tracks, and replay.

Formats (``load_ais(path, fmt="auto")`` detects them from the header line)
    ``tidy``            colav's tidy CSV (``mmsi,timestamp,lat,lon,sog,cog,heading,length,
                        name,...``, the shipped samples; see ``files/PROVENANCE.md``).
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
    ``nmea``            raw ``!xxVDM``/``!xxVDO`` sentences (any talker: ``!AIVDM``, ``!BSVDM``,
                        ...), decoded with the optional ``pyais`` (``pip install colav-drl[ais]``);
                        chosen by the suffix ``.nmea .nm4 .ais .txt .log`` or a first character
                        ``!``, ``\`` or ``$``. Every AIS position report needs a time: an NMEA 4.10
                        tag block ``\c:<unix s>``, a leading ISO 8601 or unix time, or a trailing
                        ``,<unix s>`` (a multi-sentence message: on its last or first fragment).

Text: UTF-8 (with or without a byte-order mark); a file that is not valid UTF-8 is read as
Windows-1252 / Latin-1 (only names can hold such characters; ``AISReports.encoding`` says which
was used). A file with NUL or other control bytes (binary, compressed) is an error naming the
line.

Values
    All times become UTC seconds since 1970; SOG stays in knots, COG/heading in degrees true. AIS
    "not available" values become NaN: SOG >= 102.3 kn, COG >= 360, heading 511, lat 91, lon 181
    (a report stays in the arrays with NaN there; :func:`clean_tracks` drops reports without a
    position). Other impossible values are errors: a time of day beyond 23:59:59 or an impossible
    date; a unix time outside 1970-9999 (a time in milliseconds); a lat outside [-90, 90] or a lon
    outside [-180, 180]; a negative SOG or COG; a heading outside [0, 360]; a negative length;
    ``inf``; a vessel id that is not a whole number in 0..999999999 (an MMSI has 9 digits, an IMO
    number 7; ``265410000.0`` is accepted). Empty, ``nan`` or ``NA`` optional fields are NaN.

Errors and drops
    A malformed file raises :class:`AISFormatError`, whose message (and ``path``/``line``/
    ``field``) names the file, the line number and the field (the field is ``None`` only where no
    field applies: a wrong field count, binary data, an empty file).
    The CSV loaders keep every report or raise. The NMEA loader drops damaged radio data instead
    of failing on it: a sentence whose checksum (``*hh``) does not match, a sentence without one
    (truncated), a tag block whose checksum does not match, a multi-sentence message with a
    missing fragment, a message type that pyais cannot decode. Every dropped line is counted:
    ``AISReports.dropped`` maps each reason to the line numbers, and ``load_ais`` warns
    (:class:`AISDataWarning`) with the counts per reason and the first lines. A sentence whose
    checksum matches but that cannot be read is an error. NMEA messages that are not position
    reports (base stations, static data, ...) are not counted; static data (types 5, 19, 24)
    give names and lengths.

Cleaning (:func:`clean_tracks`)
    1. positions to the local metric frame (x north, y east;
       :class:`~colav.data.frames.LocalFrame`); COG and heading converted from true to **grid**
       bearings (``grid = true + convergence``); reports without a position (lat 91 / lon 181)
       are dropped;
    2. per vessel, sort by time and drop repeated time stamps;
    3. drop reports that imply an impossible speed (> ``max_speed_kn`` from the last kept one);
    4. split into tracks where the gap between reports exceeds ``max_gap_s``;
    5. keep tracks with at least ``min_reports`` reports.
    The result (:class:`AISTracks`, a list) counts what was dropped per reason (``.dropped``:
    reason -> indices into the reports) and the gap splits (``.gap_splits``); anything dropped
    is also reported by an :class:`AISDataWarning` naming the first lines.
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
import warnings
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from colav.data.frames import LocalFrame

KNOT = 1852.0 / 3600.0
"""One knot [m/s]."""

MAX_VESSEL_ID = 999_999_999
"""The largest vessel id accepted (an MMSI has 9 digits, an IMO number 7)."""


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


class AISDataWarning(UserWarning):
    """Reports or sentences dropped while loading or cleaning AIS data (counts per reason)."""


def _drop_summary(dropped: dict, lines=None, first: int = 5, unit: str = "line") -> str:
    """``reason n (lines a, b, ...); ...``: the count and the first ``first`` lines (or, with
    ``lines``, ``lines[i]`` of the indices ``i``) of each reason."""
    out = []
    for reason, where in dropped.items():
        where = sorted(where if lines is None else np.asarray(lines)[np.asarray(where, int)])
        shown = ", ".join(str(int(v)) for v in where[:first])
        shown += ", ..." if len(where) > first else ""
        units = unit if len(where) == 1 else ("indices" if unit == "index" else unit + "s")
        out.append(f"{reason} {len(where)} ({units} {shown})")
    return "; ".join(out)


@dataclass
class AISReports:
    """Position reports as parallel arrays (one entry per report)."""

    mmsi: np.ndarray
    """Vessel id (MMSI; the IMO number for the thesis format) (n,) int64."""
    t: np.ndarray
    """UTC time [s since 1970-01-01] (n,)."""
    lat: np.ndarray
    """Latitude [deg] (n,), NaN if not available (91)."""
    lon: np.ndarray
    """Longitude [deg] (n,), NaN if not available (181)."""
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
    dropped: dict = field(default_factory=dict)
    """Reason -> line numbers of what the loader dropped (NMEA: damaged sentences; the CSV
    loaders drop nothing); empty if nothing was dropped."""
    encoding: str = ""
    """The text encoding the file was read with: ``"utf-8"`` or ``"cp1252"`` (Latin-1)."""

    def __len__(self) -> int:
        return len(self.t)

    @property
    def vessels(self) -> list[int]:
        return sorted({int(m) for m in self.mmsi})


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
_EPOCH_DAYS: dict[tuple[int, int, int], int] = {}


def _days(y: int, m: int, d: int) -> int:
    key = (y, m, d)
    v = _EPOCH_DAYS.get(key)
    if v is None:
        try:
            day = datetime(y, m, d, tzinfo=timezone.utc).toordinal()
        except ValueError as exc:
            raise ValueError(f"impossible date {y:04d}-{m:02d}-{d:02d} ({exc})") from None
        v = _EPOCH_DAYS[key] = day - datetime(1970, 1, 1).toordinal()
    return v


def _clock(hh: int, mi: int, ss: int, s: str) -> int:
    """Seconds of the day; an impossible time of day (25:61:61, 24:00:00, a leap second
    23:59:60) raises."""
    if hh > 23 or mi > 59 or ss > 59:
        raise ValueError(f"impossible time of day {hh:02d}:{mi:02d}:{ss:02d} in {s.strip()!r} "
                         f"(hours 00-23, minutes and seconds 00-59)")
    return hh * 3600 + mi * 60 + ss


_ISO = re.compile(r"^(\d{4})-(\d{2})-(\d{2})[T ](\d{2}):(\d{2}):(\d{2})(\.\d+)?"
                  r"(Z|[+-]\d{2}:?\d{2})?$")
_DMY = re.compile(r"^(\d{2})/(\d{2})/(\d{4}) (\d{2}):(\d{2}):(\d{2})$")


def _parse_iso(s: str) -> float:
    m = _ISO.match(s.strip())
    if not m:
        raise ValueError(f"not an ISO 8601 time {s!r} (expected YYYY-MM-DDTHH:MM:SS[Z])")
    y, mo, d, hh, mi, ss = (int(g) for g in m.groups()[:6])
    t = _days(y, mo, d) * 86400.0 + _clock(hh, mi, ss, s)
    if m.group(7):
        t += float(m.group(7))
    tz = m.group(8)
    if tz and tz != "Z":
        sign = 1 if tz[0] == "+" else -1
        tz = tz[1:].replace(":", "")
        oh, om = int(tz[:2]), int(tz[2:])
        if oh > 23 or om > 59:
            raise ValueError(f"impossible UTC offset {m.group(8)!r} in {s.strip()!r}")
        t -= sign * (oh * 3600 + om * 60)
    return t


def _parse_dmy(s: str) -> float:
    m = _DMY.match(s.strip())
    if not m:
        raise ValueError(f"not a DMA time {s!r} (expected dd/mm/YYYY HH:MM:SS)")
    d, mo, y, hh, mi, ss = (int(g) for g in m.groups())
    return _days(y, mo, d) * 86400.0 + _clock(hh, mi, ss, s)


_UNIX_MAX = 253402300800.0
"""10000-01-01T00:00:00Z [s]: a unix time beyond it is in milliseconds or garbage."""


def _unix(v: float, s: str) -> float:
    if not (math.isfinite(v) and 0.0 <= v < _UNIX_MAX):
        raise ValueError(f"unix time {s!r} outside 0 .. {_UNIX_MAX:.0f} s (years 1970-9999; "
                         f"a time in milliseconds?)")
    return v


def _num(s: str, nodata: float | None = None, required: bool = False) -> float:
    s = s.strip()
    if s == "" or s.lower() in ("nan", "none", "null", "na"):
        if required:
            raise ValueError("value missing")
        return math.nan
    v = float(s)
    if not math.isfinite(v):
        raise ValueError(f"not a finite number: {s!r}")
    if nodata is not None and v >= nodata:
        return math.nan
    return v


def _vessel_id(s: str) -> int:
    """A vessel id: a whole number in 0..MAX_VESSEL_ID (``265410000.0`` accepted)."""
    s = s.strip()
    if s.isascii() and s.isdigit():
        v = int(s)
    else:
        if s == "":
            raise ValueError("value missing")
        try:
            x = float(s)
        except ValueError:
            raise ValueError(f"not a vessel id {s!r} (expected a whole number)") from None
        if not (math.isfinite(x) and x == math.floor(x)):
            raise ValueError(f"not a vessel id {s!r} (expected a whole number)")
        if abs(x) > 1e15:
            raise ValueError(f"vessel id {s} outside 0..{MAX_VESSEL_ID} (an MMSI has 9 digits, "
                             f"an IMO number 7)")
        v = int(x)
    if not 0 <= v <= MAX_VESSEL_ID:
        raise ValueError(f"vessel id {s} outside 0..{MAX_VESSEL_ID} (an MMSI has 9 digits, an "
                         f"IMO number 7)")
    return v


def _lat(v: float) -> float:
    if v == 91.0:
        return math.nan  # AIS "not available"
    if not -90.0 <= v <= 90.0:
        raise ValueError(f"latitude {v} outside [-90, 90] (91 = not available)")
    return v


def _lon(v: float) -> float:
    if v == 181.0:
        return math.nan  # AIS "not available"
    if not -180.0 <= v <= 180.0:
        raise ValueError(f"longitude {v} outside [-180, 180] (181 = not available)")
    return v


def _sog(v: float) -> float:
    if v < 0:
        raise ValueError(f"negative speed {v}")
    return math.nan if v >= 102.3 else v  # 102.3 = not available


def _cog(v: float) -> float:
    if v < 0:
        raise ValueError(f"negative course over ground {v} (0 to 359.9 deg; 360 = not available)")
    return math.nan if v >= 360.0 else v


def _heading(v: float) -> float:
    if v == 511.0:
        return math.nan  # not available
    if not 0.0 <= v <= 360.0:
        raise ValueError(f"heading {v} outside [0, 360] (511 = not available)")
    return v


def _length(v: float) -> float:
    if v < 0:
        raise ValueError(f"negative length {v}")
    return v


_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f]")


def _read_text(path: Path) -> tuple[str, str]:
    """The file's text and encoding (UTF-8, else Windows-1252/Latin-1); binary data raises
    AISFormatError naming the line of the first control byte."""
    raw = path.read_bytes()
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    try:
        text, enc = raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError:
        try:
            text, enc = raw.decode("cp1252"), "cp1252"
        except UnicodeDecodeError:
            text, enc = raw.decode("latin-1"), "latin-1"  # leaves a C1 control character
    text = text.removesuffix("\x1a")  # a DOS end-of-file mark
    m = _CONTROL.search(text)
    if m:
        k = m.start()
        line = text.count("\n", 0, k) + 1
        col = k - (text.rfind("\n", 0, k) + 1) + 1
        byte = (f"byte 0x{ord(m.group()):02x}" if enc != "utf-8"
                else f"character U+{ord(m.group()):04X}")
        raise AISFormatError(path, line, None,
                             f"binary data, not an AIS text file: {byte} at column {col} "
                             f"(a compressed or binary file? decompress or export it as "
                             f"CSV / NMEA text)")
    return text, enc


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
    """Read an AIS file (see the module docstring for formats, values, errors and drops); rows
    sorted by (id, time). Raises :class:`AISFormatError` naming the file, line and field of a
    malformed input; warns (:class:`AISDataWarning`) when NMEA sentences were dropped."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"AIS file not found: {path}")
    if fmt != "auto" and fmt != "nmea" and fmt not in _SPECS:
        raise ValueError(f"unknown AIS format {fmt!r}; valid: auto, nmea, {', '.join(_SPECS)}")
    text, enc = _read_text(path)
    if fmt == "nmea" or (fmt == "auto" and (
            path.suffix.lower() in (".nmea", ".nm4", ".ais", ".txt", ".log")
            or text.lstrip()[:1] in ("!", "\\", "$"))):
        rep = _load_nmea(path, text)
    else:
        rep = _load_csv(path, text, fmt)
    rep.encoding = enc
    if rep.dropped:
        n = sum(len(v) for v in rep.dropped.values())
        warnings.warn(AISDataWarning(
            f"{path}: dropped {n} line{'s' if n > 1 else ''} ({len(rep)} reports kept): "
            f"{_drop_summary(rep.dropped)}; all line numbers in AISReports.dropped"),
            stacklevel=2)
    return rep


def _load_csv(path: Path, text: str, fmt: str) -> AISReports:
    rows = csv.reader(io.StringIO(text))
    try:
        header = next(rows)
    except StopIteration:
        raise AISFormatError(path, None, None, "empty file") from None
    except csv.Error as exc:
        raise AISFormatError(path, 1, None, f"CSV header unreadable: {exc}") from None
    if fmt == "auto":
        try:
            fmt = detect_format(header)
        except ValueError as exc:
            raise AISFormatError(path, 1, None, str(exc)) from None
    spec = _SPECS[fmt]
    hl = [c.strip().lower() for c in header]
    # thesis: a leading empty column is a pandas index column, ignored (no spec names it)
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
    checks = (("sog", _sog), ("cog", _cog), ("heading", _heading), ("length", _length))
    parse_t = _parse_dmy if fmt == "dma" else _parse_iso
    ids, ts, lats, lons, sogs, cogs, heads, lens = [], [], [], [], [], [], [], []
    east, north, lines = [], [], []
    names, types = {}, {}
    ncol = len(header)
    end = rows.line_num
    while True:
        lineno = end + 1  # a quoted field may span lines: a row starts after the last one
        try:
            row = next(rows)
        except StopIteration:
            break
        except csv.Error as exc:
            raise AISFormatError(path, lineno, None, f"CSV: {exc}") from None
        end = rows.line_num
        if not row or (len(row) == 1 and not row[0].strip()):
            continue
        if len(row) != ncol:
            if len(row) < ncol:
                more = f"no value for {header[len(row)].strip()!r} or the columns after it"
            else:
                more = f"{len(row) - ncol} more than the header names"
            raise AISFormatError(path, lineno, None,
                                 f"{len(row)} fields, header has {ncol} ({more})")
        i = i_id
        try:
            vid = _vessel_id(row[i])
            i = i_t
            t = parse_t(row[i])
            if has_ll:
                i = i_lat
                la = _lat(_num(row[i], required=True))
                i = i_lon
                lo = _lon(_num(row[i], required=True))
            else:
                i = i_e
                e = _num(row[i], required=True)
                i = i_n
                n = _num(row[i], required=True)
                la = lo = math.nan
            vals = []
            for key, check in checks:
                i = opt[key]
                v = math.nan if i is None else _num(row[i])
                vals.append(v if math.isnan(v) else check(v))
        except ValueError as exc:
            raise AISFormatError(path, lineno, hl[i], f"{exc} (value {row[i]!r})") from None
        if not has_ll:
            east.append(e)
            north.append(n)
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
        lat, lon = _thesis_en_to_latlon(np.array(east), np.array(north))
    return _finish(ids, ts, lat, lon, sogs, cogs, heads, lens, names, types, path, fmt, lines)


def _finish(ids, ts, lat, lon, sogs, cogs, heads, lens, names, types, path, fmt, lines=None):
    ids = np.array(ids, np.int64)
    ts = np.array(ts, float)
    order = np.lexsort((ts, ids))
    arr = lambda v: np.asarray(v, float)[order]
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


# -- NMEA -----------------------------------------------------------------------------------------
_TAG_C = re.compile(r"(?:^|[,\\])c:(\d+(?:\.\d+)?)")
_VDM = re.compile(r"^![A-Z]{2}VD[MO]$")
_HEX2 = re.compile(r"^[0-9A-Fa-f]{2}$")

DROP_CHECKSUM = "checksum mismatch"
DROP_NO_CHECKSUM = "no checksum (truncated sentence)"
DROP_TAG_CHECKSUM = "tag block checksum mismatch"
DROP_FRAGMENT = "incomplete multi-sentence message"
DROP_UNSUPPORTED = "message type not decodable by pyais"


def nmea_checksum(data: str) -> str:
    """The NMEA 0183 checksum of ``data`` (the text between ``!``/``$`` or ``\\`` and ``*``):
    the XOR of its characters, as two upper-case hex digits."""
    x = 0
    for c in data:
        x ^= ord(c)
    return f"{x:02X}"


def _checksum_ok(data: str, given: str) -> bool:
    return bool(_HEX2.match(given)) and nmea_checksum(data) == given.upper()


def _nmea_messages(path: Path, text: str, dropped: dict):
    """Yield ``(line, time or None, [sentences])`` per complete AIS message of an NMEA log.

    Checks the tag-block and sentence checksums and assembles multi-sentence messages; what is
    dropped goes to ``dropped`` (reason -> line numbers); a line that is not an AIS sentence, or
    whose time cannot be read, raises :class:`AISFormatError`. Needs no pyais.
    """
    def drop(reason, lineno):
        dropped.setdefault(reason, []).append(lineno)

    pending: dict = {}  # (sequence id, channel) -> [total, sentences, first time, last line]
    for lineno, raw in enumerate(text.split("\n"), start=1):
        line = raw.strip()
        if not line:
            continue
        t = None
        body = line
        if body.startswith("\\"):
            end = body.find("\\", 1)
            if end < 0:
                raise AISFormatError(path, lineno, "tag block", "unterminated tag block")
            tag = body[1:end]
            star = tag.rfind("*")
            if star >= 0:
                if not _checksum_ok(tag[:star], tag[star + 1:]):
                    drop(DROP_TAG_CHECKSUM, lineno)
                    continue
                tag = tag[:star]
            m = _TAG_C.search(tag)
            if m:
                try:
                    t = _unix(float(m.group(1)), m.group(1))
                except ValueError as exc:
                    raise AISFormatError(path, lineno, "time", str(exc)) from None
            body = body[end + 1:]
        k = body.find("!")
        if k < 0:
            raise AISFormatError(path, lineno, "sentence", "no !AIVDM/!AIVDO sentence")
        prefix, body = body[:k].strip().rstrip(",;"), body[k:]
        star = body.find("*")
        if star < 0 or len(body) < star + 3:
            drop(DROP_NO_CHECKSUM, lineno)
            continue
        tail = body[star + 3:].lstrip(",; ")
        if not _checksum_ok(body[1:star], body[star + 1:star + 3]):
            drop(DROP_CHECKSUM, lineno)
            continue
        body = body[:star + 3]
        try:
            if tail and t is None:
                tok = tail.split(",")[0].strip()
                try:
                    v = float(tok)
                except ValueError:
                    pass  # not a time (a receiver id, ...)
                else:
                    t = _unix(v, tok)
            if prefix and t is None:
                if prefix.replace(".", "").isdigit():
                    t = _unix(float(prefix), prefix)
                else:
                    t = _parse_iso(prefix)
        except ValueError as exc:
            raise AISFormatError(path, lineno, "time",
                                 f"cannot read time {(prefix or tail)!r}: {exc}") from None
        parts = body.split(",")
        if len(parts) < 7 or not _VDM.match(parts[0]):
            raise AISFormatError(path, lineno, "sentence",
                                 f"not an AIS sentence: {body[:40]!r}")
        try:
            total, num = int(parts[1]), int(parts[2])
        except ValueError:
            raise AISFormatError(path, lineno, "fragment count",
                                 f"bad value in {body[:40]!r}") from None
        if not 1 <= num <= total <= 9:
            raise AISFormatError(path, lineno, "fragment count",
                                 f"fragment {num} of {total} in {body[:40]!r}")
        if total == 1:
            yield lineno, t, [body]
            continue
        key = (parts[3], parts[4])
        entry = pending.get(key)
        if num == 1:
            if entry is not None:
                drop(DROP_FRAGMENT, entry[3])  # its later fragments never came
            entry = pending[key] = [total, [], t, lineno]
        elif entry is None or entry[0] != total or len(entry[1]) != num - 1:
            if entry is not None:
                drop(DROP_FRAGMENT, entry[3])
                del pending[key]
            drop(DROP_FRAGMENT, lineno)  # an earlier fragment is missing
            continue
        entry[1].append(body)
        entry[3] = lineno
        if num == total:
            del pending[key]
            yield lineno, t if t is not None else entry[2], entry[1]
    for entry in pending.values():
        drop(DROP_FRAGMENT, entry[3])


def _load_nmea(path: Path, text: str | None = None) -> AISReports:
    try:
        from pyais import decode  # type: ignore
        from pyais import exceptions as pyais_exc  # type: ignore
    except ImportError:
        raise ImportError(f"reading raw NMEA AIS ({path}) needs the optional package pyais: "
                          f"pip install 'colav-drl[ais]' (or pip install pyais)") from None
    unknown = getattr(pyais_exc, "UnknownMessageException", ())
    if text is None:
        text, _ = _read_text(path)
    ids, ts, lats, lons, sogs, cogs, heads, lens = [], [], [], [], [], [], [], []
    names, types, static_len, lines = {}, {}, {}, []
    dropped: dict = {}
    for lineno, t, sentences in _nmea_messages(path, text, dropped):
        try:
            msg = decode(*sentences).asdict()
        except unknown:
            dropped.setdefault(DROP_UNSUPPORTED, []).append(lineno)
            continue
        except (pyais_exc.AISBaseException, ValueError, IndexError) as exc:
            raise AISFormatError(path, lineno, "payload", f"cannot decode: {exc}") from None
        mtype, mmsi = msg.get("msg_type"), int(msg.get("mmsi", 0))
        if not 0 <= mmsi <= MAX_VESSEL_ID:
            raise AISFormatError(path, lineno, "mmsi", f"MMSI {mmsi} outside "
                                 f"0..{MAX_VESSEL_ID} (an MMSI has 9 digits)")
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
        fld = "lat"
        try:
            la = msg.get("lat")
            la = math.nan if la is None else _lat(float(la))
            fld = "lon"
            lo = msg.get("lon")
            lo = math.nan if lo is None else _lon(float(lo))
            fld = "heading"
            hdg = msg.get("heading")
            hdg = math.nan if hdg is None else _heading(float(hdg))
        except ValueError as exc:
            raise AISFormatError(path, lineno, fld, f"{exc} (message type {mtype}, "
                                 f"MMSI {mmsi})") from None
        sog, cog = msg.get("speed"), msg.get("course")
        sog_na = 63 if mtype == 27 else 102.3  # type 27: whole knots, 63 = not available
        ids.append(mmsi)
        lines.append(lineno)
        ts.append(t)
        lats.append(la)
        lons.append(lo)
        sogs.append(math.nan if sog is None or sog >= sog_na else float(sog))
        cogs.append(math.nan if cog is None or cog >= 360 else float(cog))
        heads.append(hdg)
        lens.append(math.nan)
    if not ids:
        more = f" (dropped: {_drop_summary(dropped)})" if dropped else ""
        raise AISFormatError(path, None, None, f"no position reports{more}")
    rep = _finish(ids, ts, lats, lons, sogs, cogs, heads, lens, names, types, path, "nmea", lines)
    rep.dropped = dropped
    for k, m in enumerate(rep.mmsi):
        if int(m) in static_len:
            rep.length[k] = static_len[int(m)]
    return rep


# -- cleaning -------------------------------------------------------------------------------------
DROP_NO_POSITION = "position not available"
DROP_REPEATED_TIME = "repeated time stamp"
DROP_SPEED = "impossible speed"
DROP_SHORT = "short track"


class AISTracks(list):
    """The :class:`AISTrack` list that :func:`clean_tracks` returns, with what it dropped."""

    def __init__(self, tracks=(), dropped: dict | None = None, gap_splits: int = 0,
                 n_reports: int = 0):
        super().__init__(tracks)
        self.dropped: dict = dropped if dropped is not None else {}
        """Reason -> indices into the cleaned :class:`AISReports` of the dropped reports
        (``reports.line[idx]`` gives their lines); empty if nothing was dropped."""
        self.gap_splits = gap_splits
        """How many times a track was split at a gap longer than ``max_gap_s``."""
        self.n_reports = n_reports
        """How many reports went in."""

    @property
    def n_dropped(self) -> int:
        return sum(len(v) for v in self.dropped.values())


def clean_tracks(reports: AISReports, frame: LocalFrame | None = None, max_gap_s: float = 1800.0,
                 max_speed_kn: float = 50.0, min_reports: int = 2) -> AISTracks:
    """Split and clean reports into :class:`AISTrack` s in ``frame`` (default: centred on the
    reports that have a position); see the module docstring for the steps.

    ``max_gap_s`` [s]: a longer gap starts a new track (default 30 min). ``max_speed_kn`` [kn]:
    a report implying a faster move from the last kept report of its track is dropped (default
    50 kn; the predecessor used 20 m/s ~ 39 kn). Tracks with fewer than ``min_reports`` are
    dropped, and so are reports without a position and repeated time stamps. The returned
    :class:`AISTracks` counts the dropped reports per reason (``.dropped``) and the gap splits;
    an :class:`AISDataWarning` names the first lines of what was dropped.
    """
    if not max_gap_s > 0:
        raise ValueError(f"max_gap_s must be > 0 s, got {max_gap_s!r}")
    if not max_speed_kn > 0:
        raise ValueError(f"max_speed_kn must be > 0 kn, got {max_speed_kn!r}")
    if isinstance(min_reports, bool) or int(min_reports) != min_reports or min_reports < 1:
        raise ValueError(f"min_reports must be a whole number >= 1, got {min_reports!r}")
    n = len(reports)
    has_pos = np.isfinite(reports.lat) & np.isfinite(reports.lon)
    if frame is None:
        if not np.any(has_pos):
            raise ValueError(f"{reports.source or 'AIS reports'}: no report has a position "
                             f"(lat/lon not available); cannot centre a frame")
        frame = LocalFrame.around(reports.lat[has_pos], reports.lon[has_pos])
    xy = np.full((n, 2), np.nan)
    conv = np.full(n, np.nan)
    xy[has_pos] = frame.from_latlon(reports.lat[has_pos], reports.lon[has_pos])
    conv[has_pos] = frame.grid_bearing(np.zeros(int(has_pos.sum())), reports.lat[has_pos],
                                       reports.lon[has_pos])
    cog = np.radians((reports.cog + conv) % 360.0)
    hdg = np.radians((reports.heading + conv) % 360.0)
    vmax = max_speed_kn * KNOT
    tracks: list[AISTrack] = []
    dropped: dict[str, list[int]] = {}
    splits = 0
    order = np.lexsort((reports.t, reports.mmsi))  # stable: load_ais output stays as it is
    ids = reports.mmsi[order]
    bounds = np.flatnonzero(np.diff(ids)) + 1
    for lo, hi in zip(np.r_[0, bounds], np.r_[bounds, n]):
        if hi <= lo:
            continue
        mmsi = int(ids[lo])
        rows = order[lo:hi]
        no_pos = rows[~has_pos[rows]]
        if no_pos.size:
            dropped.setdefault(DROP_NO_POSITION, []).extend(no_pos.tolist())
            rows = rows[has_pos[rows]]
        if not rows.size:
            continue
        keep = [int(rows[0])]
        cur: list[list[int]] = []
        for k in rows[1:].tolist():
            j = keep[-1]
            dt = reports.t[k] - reports.t[j]
            if dt <= 0:
                dropped.setdefault(DROP_REPEATED_TIME, []).append(k)
                continue
            if dt > max_gap_s:
                cur.append(keep)
                keep = [k]
                splits += 1
                continue
            d = math.hypot(xy[k, 0] - xy[j, 0], xy[k, 1] - xy[j, 1])
            if d / dt > vmax:
                dropped.setdefault(DROP_SPEED, []).append(k)
                continue
            keep.append(k)
        cur.append(keep)
        length = reports.length[order[lo:hi]]
        length = float(np.nanmax(length)) if np.any(np.isfinite(length)) else math.nan
        for idx in cur:
            if len(idx) < min_reports:
                dropped.setdefault(DROP_SHORT, []).extend(idx)
                continue
            idx = np.array(idx)
            tracks.append(AISTrack(mmsi, reports.names.get(mmsi, ""), reports.t[idx].copy(),
                                   xy[idx].copy(), reports.sog[idx] * KNOT, cog[idx], hdg[idx],
                                   length, reports.ship_types.get(mmsi, "")))
    out = AISTracks(tracks, {r: np.sort(np.array(v, np.int64)) for r, v in dropped.items()},
                    splits, n)
    if out.dropped:
        if reports.line is not None:
            summary = _drop_summary(out.dropped, reports.line)
        else:
            summary = _drop_summary(out.dropped, np.arange(n), unit="index")
        warnings.warn(AISDataWarning(
            f"clean_tracks({reports.source or 'reports'}): dropped {out.n_dropped} of {n} "
            f"reports: {summary}; {len(out)} tracks ({splits} gap splits > {max_gap_s:g} s); "
            f"report indices in AISTracks.dropped"), stacklevel=2)
    return out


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
