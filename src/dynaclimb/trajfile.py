"""Reading a trajectory file (``.npz``) and checking it before any of it is used.

:func:`read` opens the archive written by :meth:`dynaclimb.trajectory.Trajectory.save`
and checks, in this order: the path (exists, is a file, is a zip archive), that every
member decompresses, the format version in ``meta``, the set of arrays, their shapes and
dtypes, that the sample arrays are finite and ``t`` never runs backwards, and the event
rows' codes.  Anything wrong raises :class:`TrajectoryFileError` (a
:class:`~dynaclimb.params.ParameterError`) with one line that names the file, says what
is wrong, what is allowed and how to get a good file.  The loader never returns a
half-read trajectory.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dynaclimb.eventlog import KINDS, WIDTH, Event
from dynaclimb.model.kinematics import BODY_FEATURES, WALLS
from dynaclimb.params import ClimberParams, ParameterError

__all__ = ["TrajectoryFileError", "FORMAT", "READABLE", "read"]

FORMAT = "dynaclimb-trajectory-2"
"""The format version :meth:`Trajectory.save` writes (``meta["format"]``)."""
_PREFIX = "dynaclimb-trajectory-"
READABLE = (1, 2)
"""The format versions :func:`read` accepts (1: the events as JSON in ``meta``)."""

FIX = "write it again with `dynaclimb simulate --out DIR` (or Trajectory.save)"
_ALLOWED_FILE = f"a .npz file written by Trajectory.save, format version {READABLE[0]}..{READABLE[-1]}"

SAMPLE_KEYS = ("t", "q", "qd", "mode", "forces", "tau", "kinetic", "potential", "motor_work",
               "friction_work", "impact_loss")
"""The per-sample arrays, each with n rows (n samples)."""
_TRAILING = {"q": (4,), "qd": (4,), "forces": (4, 2)}  # shape after the n rows; others: ()
_FINITE = ("t", "q", "qd", "kinetic", "potential")  # forces and tau are NaN where undefined
_EVENT_FIELDS = {"t", "kind", "corner", "wall", "q_before", "qd_before", "q_after", "qd_after",
                 "impulse", "motor_impulse", "energy_loss", "mode_after"}


class TrajectoryFileError(ParameterError):
    """A trajectory file that cannot be read: missing, not an npz, damaged, or of another format."""


@dataclass(frozen=True)
class Contents:
    """The checked parts of a trajectory file: sample arrays, ``meta``, the events.

    ``rows`` is the (m, 25) event log of format 2; ``events`` the Event list of format 1.
    """

    arrays: dict[str, np.ndarray]
    meta: dict[str, Any]
    params: ClimberParams
    rows: np.ndarray | None
    events: list[Event] | None


def _fail(path: Path, what: str, allowed: str = _ALLOWED_FILE, fix: str = FIX) -> TrajectoryFileError:
    return TrajectoryFileError(f"{path}: {what}; allowed: {allowed}; {fix}")


def _check_path(path: Path) -> None:
    if not path.exists():
        raise _fail(path, "does not exist", fix="give the path of an existing file")
    if path.is_dir():
        inside = path / "trajectory.npz"
        hint = f"give {inside}" if inside.is_file() else "give the .npz file, not its directory"
        raise _fail(path, "is a directory", fix=hint)
    try:
        with path.open("rb") as fh:
            head = fh.read(4)
    except OSError as exc:
        raise _fail(path, f"cannot be read ({exc.strerror or exc})",
                    fix="make the file readable, or give another") from None
    if head[:2] != b"PK":
        raise _fail(path, "is not an .npz archive (no zip header)")
    if not zipfile.is_zipfile(path):
        raise _fail(path, "is a truncated or damaged .npz archive (its zip directory is missing)")


def _read_members(path: Path) -> dict[str, np.ndarray]:
    """Every array of the archive, decompressed; any failure is a damaged file."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except MemoryError:
        raise _fail(path, "is damaged (an array header asks for more memory than there is)") from None
    except Exception as exc:  # zlib, zip CRC, npy header parsing, pickled objects: all damage
        name = type(exc).__name__
        if name == "error":  # zlib.error and its kind: say whose
            name = f"{type(exc).__module__} error"
        why = str(exc).splitlines()[0] if str(exc) else "no detail"
        raise _fail(path, f"is damaged ({name}: {why[:120]})") from None


def _format_version(path: Path, meta: dict[str, Any]) -> int:
    fmt = meta.get("format")
    if fmt is None:
        raise _fail(path, "has no format version (meta['format'] is missing)")
    number = fmt[len(_PREFIX):] if isinstance(fmt, str) and fmt.startswith(_PREFIX) else ""
    if not number.isdigit():
        raise _fail(path, f"has the format {fmt!r}, not a dynaclimb trajectory")
    version = int(number)
    if version > READABLE[-1]:
        raise _fail(path, f"has format version {version}, newer than this dynaclimb reads",
                    fix="upgrade dynaclimb to read it")
    if version < READABLE[0]:
        raise _fail(path, f"has format version {version}, older than this dynaclimb reads")
    return version


def _meta(path: Path, members: dict[str, np.ndarray]) -> dict[str, Any]:
    if "meta" not in members:
        raise _fail(path, "has no 'meta' array")
    raw = members["meta"]
    if raw.shape != () or raw.dtype.kind != "U":
        raise _fail(path, f"'meta' is {raw.dtype} of shape {raw.shape}, not one JSON string")
    try:
        meta = json.loads(str(raw))
    except ValueError as exc:
        raise _fail(path, f"'meta' is not valid JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise _fail(path, "'meta' is not a JSON object")
    return meta


def _check_keys(path: Path, members: Collection[str], version: int) -> None:
    wanted = {*SAMPLE_KEYS, "meta"} | ({"events"} if version >= 2 else set())
    unknown = sorted(set(members) - wanted)
    if unknown:
        raise _fail(path, f"holds an unknown array {unknown[0]!r}",
                    allowed=f"the arrays {', '.join(sorted(wanted))}")
    missing = [k for k in (*SAMPLE_KEYS, "events") if k in wanted and k not in members]
    if missing:
        raise _fail(path, f"lacks the array {missing[0]!r}",
                    allowed=f"the arrays {', '.join(sorted(wanted))}")


def _check_samples(path: Path, arrays: dict[str, np.ndarray], n_modes: int) -> None:
    n = arrays["t"].shape[0] if arrays["t"].ndim == 1 else -1
    for key in SAMPLE_KEYS:
        a = arrays[key]
        want = (n, *_TRAILING.get(key, ()))
        if a.shape != want or n < 0:
            shape = "(n, " + ", ".join(map(str, want[1:])) + ")" if len(want) > 1 else "(n,)"
            raise _fail(path, f"array {key!r} has shape {a.shape}",
                        allowed=f"shape {shape} with n = len(t) (here {max(n, 0)}) samples")
        kind = "iu" if key == "mode" else "fiu"
        if a.dtype.kind not in kind:
            raise _fail(path, f"array {key!r} has dtype {a.dtype}",
                        allowed="integers" if key == "mode" else "real numbers")
    for key in _FINITE:
        bad = ~np.isfinite(arrays[key])
        if bad.any():
            i = int(np.argwhere(bad)[0][0])
            raise _fail(path, f"array {key!r} is not finite at sample {i}", allowed="finite values")
    if np.any(np.diff(arrays["t"]) < 0):
        i = int(np.flatnonzero(np.diff(arrays["t"]) < 0)[0]) + 1
        raise _fail(path, f"t runs backwards at sample {i}", allowed="non-decreasing sample times")
    mode = arrays["mode"]
    if mode.size and (mode.min() < 0 or mode.max() >= n_modes):
        raise _fail(path, f"array 'mode' indexes beyond the {n_modes} modes of meta['modes']",
                    allowed=f"0..{n_modes - 1}")


def _check_rows(path: Path, rows: np.ndarray, n_labels: int) -> None:
    if rows.ndim != 2 or rows.shape[1] != WIDTH or rows.dtype.kind not in "fiu":
        raise _fail(path, f"array 'events' has shape {rows.shape} and dtype {rows.dtype}",
                    allowed=f"real numbers of shape (m, {WIDTH})")
    codes = {"kind": (1, len(KINDS) - 1, 0), "corner": (2, len(BODY_FEATURES) - 1, -1),
             "wall": (3, len(WALLS) - 1, -1), "mode_after": (24, n_labels - 1, 0)}
    for name, (col, hi, lo) in codes.items():
        c = rows[:, col]
        bad = ~((c == np.round(c)) & (c >= lo) & (c <= hi))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise _fail(path, f"event {i} has the {name} code {float(c[i])!r}",
                        allowed=f"integers {lo}..{hi}")
    if not np.isfinite(rows[:, 0]).all():
        raise _fail(path, "an event time is not finite", allowed="finite times")


def _events_v1(path: Path, meta: dict[str, Any]) -> list[Event]:
    raw = meta.get("events")
    if not isinstance(raw, list):
        raise _fail(path, "meta['events'] is missing or not a list", allowed="format 1's event list")
    events = []
    for i, e in enumerate(raw):
        unknown = sorted(set(e) - _EVENT_FIELDS) if isinstance(e, dict) else ["(not an object)"]
        if unknown:
            raise _fail(path, f"event {i} has the unknown key {unknown[0]!r}",
                        allowed=", ".join(sorted(_EVENT_FIELDS)))
        try:
            events.append(Event(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in e.items()}))
        except TypeError as exc:
            raise _fail(path, f"event {i} is incomplete ({exc})",
                        allowed=", ".join(sorted(_EVENT_FIELDS))) from None
        if events[-1].kind not in KINDS:
            raise _fail(path, f"event {i} has the kind {events[-1].kind!r}", allowed=", ".join(KINDS))
    return events


def _strings(path: Path, meta: dict[str, Any], key: str) -> list[str]:
    value = meta.get(key)
    if not isinstance(value, list) or not all(isinstance(s, str) for s in value):
        raise _fail(path, f"meta[{key!r}] is missing or not a list of strings")
    return value


def _params(path: Path, meta: dict[str, Any]) -> ClimberParams:
    if not isinstance(meta.get("params"), dict):
        raise _fail(path, "meta['params'] is missing or not an object")
    try:
        return ClimberParams.from_dict(meta["params"])
    except (ParameterError, TypeError) as exc:
        raise _fail(path, f"its parameters are invalid ({exc})", allowed="valid parameters") from None


def read(path: str | Path, statuses: Collection[str]) -> Contents:
    """The checked contents of the trajectory file ``path``; ``statuses`` are the
    allowed ``meta["status"]`` codes.  Raises :class:`TrajectoryFileError` in one line."""
    path = Path(path)
    _check_path(path)
    members = _read_members(path)
    meta = _meta(path, members)
    version = _format_version(path, meta)
    _check_keys(path, members, version)
    modes = _strings(path, meta, "modes")
    arrays = {k: members[k] for k in SAMPLE_KEYS}
    _check_samples(path, arrays, len(modes))
    if meta.get("status") not in statuses:
        raise _fail(path, f"meta['status'] is {meta.get('status')!r}", allowed=", ".join(statuses))
    if not isinstance(meta.get("message"), str) or not isinstance(meta.get("stats", {}), dict):
        raise _fail(path, "meta['message'] or meta['stats'] is missing or of the wrong type")
    params = _params(path, meta)
    if version == 1:
        return Contents(arrays, meta, params, None, _events_v1(path, meta))
    labels = _strings(path, meta, "event_labels")
    _check_rows(path, members["events"], len(labels))
    return Contents(arrays, meta, params, members["events"].astype(float), None)
