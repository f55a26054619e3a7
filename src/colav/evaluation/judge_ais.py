r"""Judge the encounters in an AIS file: one own ship against every other ship (``colav judge``).

:func:`judge_ais_file` reads position reports with :func:`colav.data.ais.load_ais` (the tidy CSV
``mmsi,timestamp,lat,lon,sog,cog,heading,length,name,...`` of the shipped samples; the other CSV
formats that ``load_ais`` detects work too), picks one **own ship** by MMSI (default: the ship of
the file's first report) and judges it against each other ship (the **targets**) with
:func:`colav.colregs.judge_tracks`.

Conversion
    * positions to a local metric frame, x north / y east [m]
      (:meth:`colav.data.frames.LocalFrame.around` the judged ships' reports, as
      :func:`colav.data.ais.clean_tracks` does); COG from true to grid bearings and to radians;
      SOG from knots to m/s. The hull heading is taken equal to the course over ground.
    * **time grid**: for each target, a regular grid of ``dt`` seconds (default 5 s) from the
      start of its overlap with the own ship to the end (the end appended when it is not a
      multiple of ``dt``). Positions and speeds are interpolated linearly in time, courses on the
      unit circle (``atan2`` of the interpolated sine and cosine), so a course through north is
      not swept the long way round. Nothing is extrapolated. No report is dropped or smoothed;
      the largest gap between reports inside the overlap is reported (``max_report_gap_s``).
    * times of the verdicts (``latch_time``, ``cpa_time``, ``action_time``) are seconds since
      the own ship's first report (``t_ref``); the ``*_utc`` columns give them as UTC.
    * lengths: the largest ``length`` reported for a ship; where none is reported,
      ``default_length`` (50 m, as :func:`colav.data.ais.replay_ships`); the source is recorded
      (``length_source`` "ais" or "default"). Beams:
      :data:`colav.colregs.tracks.DEFAULT_BEAM_RATIO` x length.

Checks (an :class:`~colav.data.ais.AISFormatError` naming the file, line and field)
    malformed rows (from ``load_ais``); a duplicate or out-of-order time stamp of one ship in
    file order (``clean_tracks`` would silently drop or re-sort them); a missing / "not
    available" SOG or COG (AIS 102.3 kn, 360 deg) or lat/lon in any report of a judged ship; an
    own or target MMSI that is not in the file (the message lists the MMSIs that are); a judged
    ship with a single report. An unknown preset raises ``ValueError``. When several reports are
    bad, the one on the earliest line is named.

Each target gets a :class:`TargetResult`: ``status`` "judged", "not_applicable" (the ships never
came within the preset's latch range ``r_stage2``) or "no_overlap" (its reports do not overlap
the own ship's in time; reported, not dropped). With ``out_dir`` it writes ``verdicts.csv``
(one row per target: mmsi, name, track info and the verdict's flat ``as_dict()`` fields),
``verdicts.md`` (:func:`markdown_table`) and one figure ``fig_<own>_<target>.png`` per target
that overlaps the own ship (:mod:`colav.plotting.trajectories`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from colav.colregs.presets import get_preset
from colav.colregs.tracks import judge_tracks
from colav.data.ais import _SPECS, KNOT, AISFormatError, AISReports, load_ais
from colav.data.frames import LocalFrame
from colav.evaluation.colreg_harness import write_csv

DEFAULT_DT = 5.0
"""Default time step of the common grid [s]: AIS class A ships under way report every 2-10 s."""

DEFAULT_LENGTH = 50.0
"""Length [m] of a ship that reports none (the default of :func:`colav.data.ais.replay_ships`)."""

STATUS_JUDGED, STATUS_NOT_APPLICABLE, STATUS_NO_OVERLAP = "judged", "not_applicable", "no_overlap"


def utc(t: float) -> str:
    """UTC ISO 8601 time of ``t`` seconds since 1970 (whole seconds unless fractional)."""
    if not (t is not None and math.isfinite(t)):
        return ""
    d = datetime.fromtimestamp(float(t), timezone.utc)
    s = d.strftime("%Y-%m-%dT%H:%M:%S")
    if abs(t - round(t)) > 5e-4:
        s += f"{t - math.floor(t):.3f}"[1:]
    return s + "Z"


@dataclass
class ShipTrack:
    """One ship's reports in the local frame, in file (= time) order."""

    mmsi: int
    name: str
    t: np.ndarray
    """UTC time [s] (n,), strictly increasing."""
    xy: np.ndarray
    """Position (x north, y east) [m] (n, 2)."""
    course: np.ndarray
    """Course over ground, grid bearing [rad] clockwise from north (n,)."""
    speed: np.ndarray
    """Speed over ground [m/s] (n,)."""
    length: float
    """Length overall used by the judge [m]."""
    length_source: str
    """"ais" (the largest reported length) or "default"."""
    lines: np.ndarray
    """File line of each report (n,)."""

    def sample(self, tt) -> np.ndarray:
        """``(len(tt), 4)`` rows ``[x, y, course, speed]`` at times ``tt`` (inside the track):
        positions and speed linear in time, course on the unit circle."""
        tt = np.asarray(tt, float)
        x = np.interp(tt, self.t, self.xy[:, 0])
        y = np.interp(tt, self.t, self.xy[:, 1])
        c = np.interp(tt, self.t, np.cos(self.course))
        s = np.interp(tt, self.t, np.sin(self.course))
        u = np.interp(tt, self.t, self.speed)
        return np.stack([x, y, np.arctan2(s, c) % (2 * np.pi), u], -1)

    def max_gap(self, t0: float, t1: float) -> float:
        """Largest time between reports that bracket or lie in ``[t0, t1]`` [s]."""
        inside = self.t[(self.t > t0) & (self.t < t1)]
        return float(np.max(np.diff(np.r_[t0, inside, t1]))) if t1 > t0 else 0.0


@dataclass
class TargetResult:
    """The judgement of the own ship against one target ship."""

    ship: ShipTrack
    status: str
    """"judged", "not_applicable" or "no_overlap"."""
    note: str = ""
    verdict: object = None
    """The :class:`~colav.colregs.judge.EncounterVerdict` (``None`` for "no_overlap")."""
    t: np.ndarray | None = None
    """The common time grid [s since ``t_ref``] (T,)."""
    own: np.ndarray | None = None
    """Own-ship rows on the grid ``(T, 4)``: x, y [m], course [rad], speed [m/s]."""
    target: np.ndarray | None = None
    """Target rows on the grid ``(T, 4)``."""
    overlap: tuple | None = None
    """(start, end) of the overlap [UTC s]."""
    max_report_gap: float = math.nan
    """Largest gap between reports of either ship inside the overlap [s]."""
    figure: Path | None = None


@dataclass
class JudgeResult:
    """What :func:`judge_ais_file` found."""

    path: str
    own: ShipTrack
    targets: list[TargetResult]
    preset: str
    dt: float
    t_ref: float
    """UTC time [s] of the own ship's first report; verdict times count from it."""
    frame: LocalFrame
    own_choice: str = ""
    """How the own ship was chosen ("--own" / "first report of the file")."""
    files: dict = field(default_factory=dict)

    @property
    def verdicts(self) -> list:
        return [r.verdict for r in self.targets]

    def rows(self) -> list[dict]:
        """One flat dict per target (the rows of ``verdicts.csv``)."""
        return [target_row(k, r, self.t_ref) for k, r in enumerate(self.targets)]


# -- loading and checks ---------------------------------------------------------------------------
def _field(fmt: str, key: str) -> str:
    names = _SPECS.get(fmt, {}).get(key) or ()
    if names:
        return names[0]
    return {"id": "mmsi", "time": "timestamp"}.get(key, key)


def _ship_list(rep: AISReports) -> str:
    return ", ".join(f"{m} ({rep.names[m]})" if rep.names.get(m) else str(m)
                     for m in _file_order(rep))


def _file_order(rep: AISReports) -> list[int]:
    """MMSIs in the order of their first report in the file."""
    lines = _lines(rep)
    first: dict[int, int] = {}
    for m, ln in zip(rep.mmsi.tolist(), lines.tolist()):
        if m not in first or ln < first[m]:
            first[m] = ln
    return sorted(first, key=first.get)


def _lines(rep: AISReports) -> np.ndarray:
    if rep.line is not None:
        return np.asarray(rep.line, np.int64)
    return np.arange(len(rep), dtype=np.int64) + 2  # assume a header and one report a line


def _check_ship(rep: AISReports, mmsi: int, role: str) -> list[AISFormatError]:
    """Problems of one ship's reports (each naming the line and field), in file order."""
    path, fmt = rep.source, rep.fmt
    idx = np.flatnonzero(rep.mmsi == mmsi)
    lines = _lines(rep)[idx]
    order = np.argsort(lines, kind="stable")
    idx, lines = idx[order], lines[order]
    errs = []
    if len(idx) < 2:
        errs.append(AISFormatError(path, int(lines[0]), _field(fmt, "id"),
                                   f"{role} {mmsi} has a single report: a track needs at least "
                                   "2 (choose other targets with --targets / targets=)"))
    for key, arr, what in (("lat", rep.lat, "latitude"), ("lon", rep.lon, "longitude"),
                           ("sog", rep.sog, "speed over ground"),
                           ("cog", rep.cog, "course over ground")):
        bad = np.flatnonzero(~np.isfinite(arr[idx]))
        if bad.size:
            errs.append(AISFormatError(
                path, int(lines[bad[0]]), _field(fmt, key),
                f"{what} of {role} {mmsi} is missing or 'not available' (NaN, empty, or the AIS "
                "code SOG 102.3 / COG 360); colav judge needs lat, lon, sog and cog in every "
                "report of a judged ship"))
    t = rep.t[idx]
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        what = "repeats the time of" if dt[k - 1] == 0 else "is earlier than"
        errs.append(AISFormatError(
            path, int(lines[k]), _field(fmt, "time"),
            f"time {utc(t[k])} of {role} {mmsi} {what} its report on line {int(lines[k - 1])} "
            f"({utc(t[k - 1])}): each ship's reports must be in strictly increasing time order"))
    return errs


def select_ships(rep: AISReports, own_mmsi=None, targets=None) -> tuple[int, list[int], str]:
    """``(own, targets, how the own ship was chosen)``; raises AISFormatError for a missing
    MMSI, listing the MMSIs in the file."""
    ships = _file_order(rep)
    fid = _field(rep.fmt, "id")
    if own_mmsi is None:
        own, how = ships[0], f"the file's first report, line {int(_lines(rep).min())}"
    else:
        own, how = int(own_mmsi), "chosen by MMSI"
        if own not in ships:
            raise AISFormatError(rep.source, None, fid, f"own ship MMSI {own} is not in the "
                                 f"file; MMSIs there: {_ship_list(rep)}")
    if targets is None:
        tg = [m for m in ships if m != own]
    else:
        tg = [int(m) for m in targets]
        for m in tg:
            if m not in ships:
                raise AISFormatError(rep.source, None, fid, f"target MMSI {m} is not in the "
                                     f"file; MMSIs there: {_ship_list(rep)}")
            if m == own:
                raise AISFormatError(rep.source, None, fid,
                                     f"target MMSI {m} is the own ship")
        tg = list(dict.fromkeys(tg))
    if not tg:
        raise AISFormatError(rep.source, None, fid, f"no target ship: the file holds only the "
                             f"own ship {own}")
    return own, tg, how


def check_reports(rep: AISReports, ships) -> None:
    """Raise the problem on the earliest line among the reports of ``ships`` (own first)."""
    errs = []
    for k, m in enumerate(ships):
        errs += _check_ship(rep, m, "own ship" if k == 0 else "target ship")
    if errs:
        raise min(errs, key=lambda e: (e.line if e.line is not None else 0))


def ship_track(rep: AISReports, mmsi: int, frame: LocalFrame,
               default_length: float = DEFAULT_LENGTH) -> ShipTrack:
    """One ship's reports as a :class:`ShipTrack` in ``frame`` (after :func:`check_reports`)."""
    idx = np.flatnonzero(rep.mmsi == mmsi)
    idx = idx[np.argsort(rep.t[idx], kind="stable")]
    lat, lon = rep.lat[idx], rep.lon[idx]
    course = np.radians(frame.grid_bearing(rep.cog[idx], lat, lon))
    L = rep.length[idx]
    if np.any(np.isfinite(L) & (L > 0)):
        length, src = float(np.nanmax(np.where(L > 0, L, np.nan))), "ais"
    else:
        length, src = float(default_length), "default"
    return ShipTrack(int(mmsi), rep.names.get(int(mmsi), ""), rep.t[idx].copy(),
                     frame.from_latlon(lat, lon), course, rep.sog[idx] * KNOT, length, src,
                     _lines(rep)[idx])


# -- judging --------------------------------------------------------------------------------------
def time_grid(t0: float, t1: float, dt: float) -> np.ndarray:
    """``t0, t0 + dt, ...`` up to ``t1``, with ``t1`` appended when it is not on the grid."""
    n = math.floor((t1 - t0) / dt + 1e-9)
    g = t0 + dt * np.arange(n + 1)
    if t1 - g[-1] > 1e-6:
        g = np.append(g, t1)
    return g


def judge_pair(own: ShipTrack, tgt: ShipTrack, preset="colav", dt: float = DEFAULT_DT,
               t_ref: float | None = None) -> TargetResult:
    """Judge ``own`` against ``tgt`` over their time overlap on a ``dt`` grid."""
    t_ref = float(own.t[0]) if t_ref is None else float(t_ref)
    t0, t1 = max(own.t[0], tgt.t[0]), min(own.t[-1], tgt.t[-1])
    if not t1 > t0:
        return TargetResult(tgt, STATUS_NO_OVERLAP,
                            f"no time overlap: own ship {utc(own.t[0])} to {utc(own.t[-1])}, "
                            f"target {utc(tgt.t[0])} to {utc(tgt.t[-1])}")
    g = time_grid(float(t0), float(t1), dt)
    a, b = own.sample(g), tgt.sample(g)
    v = judge_tracks(g - t_ref, a, b, own.length, [tgt.length], preset)[0]
    if getattr(v, "applicable", True):
        status, note = STATUS_JUDGED, ""
    else:
        r2 = getattr(get_preset(preset), "r_stage2", math.nan)
        status = STATUS_NOT_APPLICABLE
        note = f"never within the latch range r_stage2 = {r2:g} m"
    gap = max(own.max_gap(t0, t1), tgt.max_gap(t0, t1))
    return TargetResult(tgt, status, note, v, g - t_ref, a, b, (float(t0), float(t1)), gap)


def judge_reports(rep: AISReports, own_mmsi=None, preset="colav", dt: float = DEFAULT_DT,
                  targets=None, default_length: float = DEFAULT_LENGTH) -> JudgeResult:
    """Judge loaded reports (see the module docstring); no files written."""
    p = get_preset(preset)  # unknown preset -> ValueError before any work
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    if not (math.isfinite(default_length) and default_length > 0):
        raise ValueError(f"default_length must be a positive length [m], got {default_length!r}")
    own_id, tg_ids, how = select_ships(rep, own_mmsi, targets)
    check_reports(rep, [own_id] + tg_ids)
    sel = np.isin(rep.mmsi, [own_id] + tg_ids)
    frame = LocalFrame.around(rep.lat[sel], rep.lon[sel])
    own = ship_track(rep, own_id, frame, default_length)
    t_ref = float(own.t[0])
    res = [judge_pair(own, ship_track(rep, m, frame, default_length), preset, dt, t_ref)
           for m in tg_ids]
    return JudgeResult(rep.source, own, res, p.name, float(dt), t_ref, frame, how)


def judge_ais_file(path, own_mmsi=None, preset="colav", dt: float = DEFAULT_DT, out_dir=None,
                   targets=None, default_length: float = DEFAULT_LENGTH, figures: bool = True,
                   fmt: str = "auto") -> JudgeResult:
    """Judge the own ship ``own_mmsi`` (default: the ship of the file's first report) against
    every other ship (or ``targets``) of the AIS file ``path``; see the module docstring.

    With ``out_dir`` writes ``verdicts.csv``, ``verdicts.md`` and (``figures``) one PNG per
    target that overlaps the own ship in time; ``result.files`` names them.
    """
    get_preset(preset)
    rep = load_ais(path, fmt)
    result = judge_reports(rep, own_mmsi, preset, dt, targets, default_length)
    if out_dir is not None:
        write_outputs(result, out_dir, figures=figures)
    return result


# -- tables ---------------------------------------------------------------------------------------
_TIME_KEYS = ("latch_time", "cpa_time", "action_time")


def target_row(k: int, r: TargetResult, t_ref: float) -> dict:
    """The flat ``verdicts.csv`` row of one target."""
    s = r.ship
    d = {"mmsi": s.mmsi, "name": s.name, "status": r.status, "note": r.note,
         "length_m": s.length, "length_source": s.length_source, "reports": len(s.t),
         "first_line": int(s.lines.min()), "last_line": int(s.lines.max()),
         "overlap_start_utc": utc(r.overlap[0]) if r.overlap else "",
         "overlap_end_utc": utc(r.overlap[1]) if r.overlap else "",
         "overlap_s": (r.overlap[1] - r.overlap[0]) if r.overlap else 0.0,
         "samples": 0 if r.t is None else len(r.t), "max_report_gap_s": r.max_report_gap}
    if r.verdict is not None:
        v = r.verdict.as_dict(flat=True)
        v["ship"] = k
        for key in ("mmsi", "name", "status", "note"):
            if key in v:  # never let a verdict field shadow the track's identity
                v[f"verdict_{key}"] = v.pop(key)
        d.update(v)
        for key in _TIME_KEYS:
            val = v.get(key)
            if isinstance(val, (int, float)) and math.isfinite(val):
                d[key.replace("_time", "_utc")] = utc(t_ref + val)
    return d


def _num(x, digits=0, unit="") -> str:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return "—"
    return f"{x:.{digits}f}{unit}" if math.isfinite(x) else "—"


def _when(s, t_ref) -> str:
    try:
        s = float(s)
    except (TypeError, ValueError):
        return "—"
    if not math.isfinite(s):
        return "—"
    return f"{s:.0f} s ({utc(t_ref + s)[11:19]})"


def _cell(x) -> str:
    if x is None:
        return "none"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    return str(x).replace("|", "/")


def markdown_table(result: JudgeResult) -> str:
    """The main fields per target as a Markdown table, with a note on the own ship and grid."""
    has_mbl = any(hasattr(r.verdict, "manoeuvre_before_latch") for r in result.targets
                  if r.verdict is not None)
    head = ["MMSI", "name", "situation", "compliant", "COLREG score", "violations",
            "passing side", "crossed", "CPA [m]", "CPA time", "latch time", "latch range [m]"]
    if has_mbl:
        head.append("manoeuvre before latch")
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] * len(head)) + "|"]
    for r in result.targets:
        v = r.verdict
        cells = [str(r.ship.mmsi), _cell(r.ship.name or "—")]
        if r.status != STATUS_JUDGED:
            cells += [f"not judged: {r.note}"] + ["—"] * (len(head) - 3)
        else:
            viol = [k for k, x in (getattr(v, "violations", None) or {}).items() if x]
            if getattr(v, "stand_on_manoeuvre", False):
                viol.append("stand_on_manoeuvre")
            situation = _cell(v.situation)
            reason = getattr(v, "situation_reason", None)
            if reason and v.situation in ("none", None):
                situation += f" ({_cell(reason)})"
            cells += [situation, _cell(bool(v.compliant)), _num(v.colreg_score, 2),
                      ", ".join(viol) if viol else "none",
                      _cell(getattr(v, "passing_side", None)),
                      _cell(getattr(v, "crossed", None)),
                      _num(v.cpa_distance), _when(v.cpa_time, result.t_ref),
                      _when(v.latch_time, result.t_ref), _num(v.latch_range)]
            if has_mbl:
                cells.append(_cell(getattr(v, "manoeuvre_before_latch", None)))
        lines.append("| " + " | ".join(cells) + " |")
    o = result.own
    lsrc = "from AIS" if o.length_source == "ais" else "the default: no AIS length"
    defaults = [r.ship.mmsi for r in result.targets if r.ship.length_source == "default"]
    note = (f"\nOwn ship {o.mmsi}{' ' + o.name if o.name else ''} ({result.own_choice}; "
            f"length {o.length:g} m, {lsrc}); file `{result.path}`; preset `{result.preset}`; "
            f"common grid every {result.dt:g} s over each overlap (positions and speed linear, "
            f"course on the unit circle). Times: s since the own ship's first report "
            f"{utc(result.t_ref)} (UTC clock in brackets). Frame: local x north / y east [m], "
            f"UTM zone {result.frame.zone} origin E {result.frame.e0:.0f}, "
            f"N {result.frame.n0:.0f}.")
    if defaults:
        note += (f" Targets with the default length (no AIS length): "
                 f"{', '.join(map(str, defaults))}.")
    return "\n".join(lines) + "\n" + note + "\n"


def _label(s: ShipTrack, role: str) -> str:
    return f"{role} {s.mmsi}" + (f" {s.name}" if s.name else "")


def write_outputs(result: JudgeResult, out_dir, figures: bool = True) -> dict:
    """Write ``verdicts.csv``, ``verdicts.md`` and the figures into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = {"csv": out / "verdicts.csv", "md": out / "verdicts.md"}
    write_csv(files["csv"], result.rows())
    files["md"].write_text(markdown_table(result))
    if figures:
        from colav.plotting.trajectories import write_track_figure

        o = result.own
        for r in result.targets:
            if r.t is None:
                continue
            s = r.ship
            m_own = (o.t >= r.overlap[0]) & (o.t <= r.overlap[1])
            m_tg = (s.t >= r.overlap[0]) & (s.t <= r.overlap[1])
            path = out / f"fig_{o.mmsi}_{s.mmsi}.png"
            write_track_figure(
                path, r.t, r.own, r.target, r.verdict, own_reports=o.xy[m_own],
                target_reports=s.xy[m_tg], own_label=_label(o, "OS"),
                target_label=_label(s, "TS"),
                title=f"{_label(o, 'OS')} vs {_label(s, 'TS')}, {utc(r.overlap[0])[:10]}",
                time_fmt=lambda x: _when(x, result.t_ref), own_length=o.length,
                target_length=s.length)
            r.figure = path
            files[f"fig_{s.mmsi}"] = path
    result.files = files
    return files
