r"""Judge raw kinematic tracks (AIS-style ``t, x, y, course, speed`` per ship).

:func:`judge_tracks` is the public entry point for data that did not come from a colav env:
AIS recordings, the standard scenario suites, another simulator's logs. Each ship is a rigid
hull whose heading equals its course over ground (no drift angle is known from such data),
with the :func:`colav.geometry.ship_outline` shape scaled to its length and beam.

Validation names the offending array, sample index and field, so that a bad input is found
at once (times that do not increase, NaN, a wrong shape, a single sample, a non-positive
length).
"""

from __future__ import annotations

import numpy as np

from colav.colregs.judge import EncounterVerdict, judge_arrays

DEFAULT_BEAM_RATIO = 0.16
"""Beam / length used when no beam is given [-]. Source: the colav target ships (200 m x 32 m,
L/B = 6.25, docs/colregs.md); typical merchant ships have L/B of 5-7."""

FIELDS = ("x", "y", "course", "speed")
"""Columns of a track row: x north [m], y east [m], course [rad, clockwise from north],
speed over ground [m/s]."""


class TrackError(ValueError):
    """Invalid track input; the message names the array, sample and field."""


def _check_rows(name: str, a: np.ndarray) -> None:
    bad = np.argwhere(~np.isfinite(a))
    if bad.size:
        idx = tuple(int(i) for i in bad[0])
        field = FIELDS[idx[-1]]
        where = ", ".join(str(i) for i in idx[:-1])
        raise TrackError(f"{name}[{where}] field {field!r} is {a[idx]!r}: tracks must be finite")
    speed = a[..., 3]
    neg = np.argwhere(speed < 0)
    if neg.size:
        idx = tuple(int(i) for i in neg[0])
        raise TrackError(f"{name}[{', '.join(map(str, idx))}] field 'speed' is {speed[idx]!r}: "
                         "speed over ground must be >= 0")


def validate_tracks(t, own, targets, own_length, target_lengths, own_beam=None,
                    target_beams=None):
    """Check and convert the inputs of :func:`judge_tracks`; returns numpy arrays.

    Raises :class:`TrackError` naming the array, the sample index and the field.
    """
    t = np.asarray(t, float)
    own = np.asarray(own, float)
    targets = np.asarray(targets, float)
    if t.ndim != 1:
        raise TrackError(f"t must have shape (T,), got {t.shape}")
    T = len(t)
    if T < 2:
        raise TrackError(f"t has {T} sample(s): a track needs at least 2 samples")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise TrackError(f"t[{bad[0]}] is {t[bad[0]]!r}: times must be finite")
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        what = "duplicate" if dt[k - 1] == 0 else "earlier than the one before"
        raise TrackError(f"t[{k}] = {t[k]!r} is {what} (t[{k - 1}] = {t[k - 1]!r}): times must "
                         "strictly increase")
    if own.shape != (T, 4):
        raise TrackError(f"own must have shape (T, 4) = ({T}, 4) with rows {list(FIELDS)}, "
                         f"got {own.shape}")
    if targets.ndim == 2 and targets.shape == (T, 4):
        targets = targets[:, None, :]
    if targets.ndim != 3 or targets.shape[0] != T or targets.shape[2] != 4:
        raise TrackError(f"targets must have shape (T, K, 4) with T = {T} and rows "
                         f"{list(FIELDS)}, got {targets.shape}")
    K = targets.shape[1]
    _check_rows("own", own)
    _check_rows("targets", targets)
    lengths = np.asarray(target_lengths, float).reshape(-1)
    if len(lengths) != K:
        raise TrackError(f"target_lengths has {len(lengths)} entries for {K} target(s)")
    own_length = float(own_length)
    if not (np.isfinite(own_length) and own_length > 0):
        raise TrackError(f"own_length must be a positive length in metres, got {own_length!r}")
    bad = np.flatnonzero(~(np.isfinite(lengths) & (lengths > 0)))
    if bad.size:
        raise TrackError(f"target_lengths[{bad[0]}] = {lengths[bad[0]]!r}: lengths must be "
                         "positive [m]")
    own_beam = DEFAULT_BEAM_RATIO * own_length if own_beam is None else float(own_beam)
    if target_beams is None:
        beams = DEFAULT_BEAM_RATIO * lengths
    else:
        beams = np.asarray(target_beams, float).reshape(-1)
        if len(beams) != K:
            raise TrackError(f"target_beams has {len(beams)} entries for {K} target(s)")
    if not own_beam > 0 or np.any(~(beams > 0)):
        raise TrackError("beams must be positive [m]")
    return t, own, targets, own_length, lengths, own_beam, beams


def judge_tracks(t, own, targets, own_length, target_lengths, preset="colav", *,
                 own_beam=None, target_beams=None) -> list[EncounterVerdict]:
    """Judge one own ship against ``K`` target ships given as kinematic tracks.

    Args:
        t: ``(T,)`` sample times [s], strictly increasing, ``T >= 2``.
        own: ``(T, 4)`` own-ship rows ``[x north m, y east m, course rad clockwise from north,
            speed m/s]``.
        targets: ``(T, K, 4)`` the same per target ship (``(T, 4)`` is one target).
        own_length: own-ship length overall [m].
        target_lengths: ``(K,)`` target-ship lengths [m].
        preset: a :mod:`colav.colregs.presets` name or :class:`ThresholdPreset`.
        own_beam, target_beams: beams [m]; default :data:`DEFAULT_BEAM_RATIO` x length.

    Returns:
        One :class:`~colav.colregs.judge.EncounterVerdict` per target, in input order. The
        episode complies when every verdict's ``compliant`` is true.

    Raises:
        TrackError: on invalid input, naming the array, sample and field.
    """
    t, own, targets, own_length, lengths, own_beam, beams = validate_tracks(
        t, own, targets, own_length, target_lengths, own_beam, target_beams)
    T = len(t)
    own6 = np.zeros((T, 6))
    own6[:, :2] = own[:, :2]
    own6[:, 2] = own[:, 2]
    own6[:, 3] = own[:, 3]
    course = targets[:, :, 2]
    speed = targets[:, :, 3]
    vel = np.stack([speed * np.cos(course), speed * np.sin(course)], -1)
    return judge_arrays(t, own6, targets[:, :, :2], vel, course, lengths, beams, own_length,
                        own_beam, preset)
