"""Damaged trajectory files: each is refused in one line naming the file, before any work."""

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dynaclimb import preset, simulate
from dynaclimb.params import ParameterError
from dynaclimb.trajectory import Trajectory, TrajectoryFileError


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """(trajectory, path of its .npz, the file's bytes)."""
    tr = simulate(preset("paper-sim"), leaps=2)
    path = tr.save(tmp_path_factory.mktemp("good") / "trajectory.npz")
    return tr, path, path.read_bytes()


def _members(path) -> dict:
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def _rewrite(src, dst, change):
    """Write ``dst``: the arrays of ``src`` after ``change(arrays, meta)``."""
    arrays = _members(src)
    meta = json.loads(str(arrays.pop("meta")))
    change(arrays, meta)
    np.savez_compressed(dst, **arrays, meta=np.array(json.dumps(meta)))
    return dst


def _one_line(exc: Exception, path) -> str:
    text = str(exc)
    assert "\n" not in text and str(path) in text and "; allowed: " in text, text
    assert text.count(";") >= 2, f"no fix given: {text}"
    return text


def _set(key, value):
    def change(arrays, meta):
        arrays[key] = value
    return change


def _meta(key, value):
    def change(arrays, meta):
        if value is None:
            meta.pop(key)
        else:
            meta[key] = value
    return change


def _nan_in_q(arrays, meta):
    arrays["q"] = arrays["q"].copy()
    arrays["q"][3, 2] = np.nan


def _bad_corner(arrays, meta):
    arrays["events"] = arrays["events"].copy()
    arrays["events"][1, 2] = 17.0  # beyond every body feature (corners, edges, bob, rod)


DAMAGE = {
    "unknown array": (_set("extra", np.zeros(3)), "unknown array 'extra'"),
    "q of the wrong shape": (lambda a, m: a.update(q=a["q"][:, :3]), "'q' has shape"),
    "t of the wrong shape": (lambda a, m: a.update(t=a["t"][:-1]), "has shape"),
    "events of the wrong shape": (lambda a, m: a.update(events=a["events"][:, :20]), "'events' has shape"),
    "NaN in q": (_nan_in_q, "'q' is not finite at sample 3"),
    "event corner code": (_bad_corner, "event 1 has the corner code 17.0"),
    "newer format": (_meta("format", "dynaclimb-trajectory-3"), "newer than this dynaclimb reads"),
    "older format": (_meta("format", "dynaclimb-trajectory-0"), "older than this dynaclimb reads"),
    "missing format": (_meta("format", None), "has no format version"),
    "foreign format": (_meta("format", "something-else"), "not a dynaclimb trajectory"),
    "unknown status": (_meta("status", "flew"), "meta['status'] is 'flew'"),
    "bad params": (_meta("params", {"robot": {"W": -1.0}}), "its parameters are invalid"),
}


@pytest.mark.parametrize("name", DAMAGE)
def test_a_damaged_file_is_refused_in_one_line(saved, tmp_path, name):
    change, what = DAMAGE[name]
    bad = _rewrite(saved[1], tmp_path / "bad.npz", change)
    with pytest.raises(TrajectoryFileError) as err:
        Trajectory.load(bad)
    assert what in _one_line(err.value, bad)
    assert isinstance(err.value, ParameterError)


def test_an_unknown_key_in_a_first_format_event_is_refused(saved, tmp_path):
    from dataclasses import asdict

    tr = saved[0]
    events = [asdict(e) for e in tr.events]
    events[2]["spin"] = 1.0
    meta = {"format": "dynaclimb-trajectory-1", "params": tr.params.to_dict(), "modes": tr.modes,
            "events": events, "status": tr.status.value, "message": tr.message, "stats": {}}
    arrays = {k: getattr(tr, k) for k in ("t", "q", "qd", "mode", "forces", "tau", "kinetic",
                                         "potential", "motor_work", "friction_work", "impact_loss")}
    bad = tmp_path / "old.npz"
    np.savez_compressed(bad, **arrays, meta=np.array(json.dumps(meta)))
    with pytest.raises(TrajectoryFileError) as err:
        Trajectory.load(bad)
    assert "event 2 has the unknown key 'spin'" in _one_line(err.value, bad)


def test_truncated_not_npz_directory_and_missing_files(saved, tmp_path):
    data = saved[2]
    cases = {tmp_path / "cut.npz": data[: len(data) // 2], tmp_path / "notes.npz": b"x, y\n1, 2\n",
             tmp_path / "array.npz": None}
    for path, content in cases.items():
        if content is None:
            np.save(path.with_suffix(".npy"), np.arange(3.0))
            path.with_suffix(".npy").rename(path)
        else:
            path.write_bytes(content)
    expect = {"cut.npz": "truncated", "notes.npz": "not an .npz archive", "array.npz": "not an .npz"}
    for path in cases:
        with pytest.raises(TrajectoryFileError) as err:
            Trajectory.load(path)
        assert expect[path.name] in _one_line(err.value, path)
    with pytest.raises(TrajectoryFileError) as err:
        Trajectory.load(saved[1].parent)
    assert "is a directory" in err.value.args[0] and "trajectory.npz" in _one_line(err.value, saved[1].parent)
    with pytest.raises(TrajectoryFileError, match="does not exist"):
        Trajectory.load(tmp_path / "nothing.npz")


def test_a_corrupted_member_is_refused(saved, tmp_path):
    """A zip whose directory is whole but one member's compressed bytes are damaged."""
    bad = tmp_path / "crc.npz"
    with zipfile.ZipFile(saved[1]) as src, zipfile.ZipFile(bad, "w") as dst:
        for info in src.infolist():
            raw = src.read(info)
            if info.filename == "q.npy":
                raw = raw[:200] + bytes(b ^ 0xFF for b in raw[200:260]) + raw[260:]
            dst.writestr(info, raw)
    with pytest.raises(TrajectoryFileError) as err:
        Trajectory.load(bad)
    assert "damaged" in _one_line(err.value, bad) or "not finite" in str(err.value)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_truncation_or_corruption_loads_cleanly_or_fails_in_one_line(saved, tmp_path, data):
    tr, _, good = saved
    raw = bytearray(good)
    if data.draw(st.booleans(), label="truncate"):
        raw = raw[: data.draw(st.integers(0, len(raw) - 1), label="length")]
    else:
        for _ in range(data.draw(st.integers(1, 8), label="bytes")):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
    path = tmp_path / "damaged.npz"
    path.write_bytes(bytes(raw))
    try:
        back = Trajectory.load(path)
    except TrajectoryFileError as exc:
        _one_line(exc, path)
    else:  # a byte the archive does not read (a comment, a header field): the same run
        assert back.t.shape == tr.t.shape and len(back.events) == len(tr.events)
        assert np.isfinite(back.q).all()


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "dynaclimb.cli", *args], capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("command,out", [("figures", "out"), ("animate", "out.gif"),
                                         ("report", "out.html")])
def test_commands_that_read_a_trajectory_exit_2_with_the_line(saved, tmp_path, command, out):
    bad = _rewrite(saved[1], tmp_path / "bad.npz", _meta("format", "dynaclimb-trajectory-9"))
    proc = _cli(command, "--from", str(bad), "--out", str(tmp_path / out))
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --from ") and "Traceback" not in proc.stderr
    assert str(bad) in lines[0] and "newer than this dynaclimb reads" in lines[0]
    assert not (tmp_path / out).exists()
