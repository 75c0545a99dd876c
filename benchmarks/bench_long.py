"""Long runs from the command line: wall time, CPU time and peak memory against the leaps.

Each run is ``dynaclimb simulate --preset PRESET --leaps N --set max_events=M --json`` in a
fresh process (the command a user types, start-up and numba's cache loading included),
with ``M`` = ``--events-per-leap`` x N so that the event cap does not end the run early.
The process's peak resident memory comes from the kernel (``wait4``'s ru_maxrss), as
``/usr/bin/time -v`` reports it.  Columns:

- ``leaps``: leaps asked; ``done``, ``status``, ``gait``: what the summary says;
- ``wall s``, ``cpu s``: wall-clock and CPU (user + system) time of the whole command;
- ``peak RSS MB``: peak resident memory (MB = 1e6 bytes);
- ``B / leap``: the growth of the peak over the previous row, per added leap (a killed
  run's peak is its memory when the timeout killed it).

Options: ``--leaps 10000,100000`` (comma-separated), ``--preset``, ``--record K`` (passed on,
default the command's), ``--events-per-leap`` (default 10), ``--src DIR`` (run the package in
DIR instead of the installed one, e.g. another checkout's ``src``), ``--timeout`` seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time


def run(preset: str, leaps: int, events_per_leap: int, record: int | None, src: str | None,
        timeout: float) -> dict:
    cmd = [sys.executable, "-m", "dynaclimb.cli", "simulate", "--preset", preset, "--leaps", str(leaps),
           "--set", f"max_events={events_per_leap * leaps}", "--json"]
    if record is not None:
        cmd += ["--record", str(record)]
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)
    deadline = start + timeout
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() > deadline:
            proc.kill()
            _, status, usage = os.wait4(proc.pid, 0)
            break
        time.sleep(0.05)
    wall = time.perf_counter() - start
    out = proc.stdout.read()
    proc.stdout.close()
    proc.stderr.close()
    row = {"leaps": leaps, "wall": wall, "cpu": usage.ru_utime + usage.ru_stime,
           "rss": usage.ru_maxrss * 1024, "done": "-", "status": "killed", "gait": "-"}
    if os.waitstatus_to_exitcode(status) == 0:
        data = json.loads(out)
        row.update(done=data["leaps"], status=data["status"], gait=data["gait"])
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--leaps", default="10000,100000")
    ap.add_argument("--preset", default="paper-sim")
    ap.add_argument("--record", type=int, default=None)
    ap.add_argument("--events-per-leap", type=int, default=10)
    ap.add_argument("--src", default=None)
    ap.add_argument("--timeout", type=float, default=600.0)
    args = ap.parse_args()
    rows = []
    for n in [int(v) for v in args.leaps.split(",")]:
        rows.append(run(args.preset, n, args.events_per_leap, args.record, args.src, args.timeout))
    head = ("leaps", "done", "status", "gait", "wall s", "cpu s", "peak RSS MB", "B / leap")
    print(f"dynaclimb simulate --preset {args.preset} --leaps N --set max_events={args.events_per_leap}N "
          f"--json{'' if args.record is None else f' --record {args.record}'}"
          f"{'' if not args.src else f'  (package from {args.src})'}")
    table = []
    for i, r in enumerate(rows):
        grow = "-"
        if i:
            grow = f"{(r['rss'] - rows[i - 1]['rss']) / (r['leaps'] - rows[i - 1]['leaps']):.0f}"
        table.append((f"{r['leaps']:,}", str(r["done"]), r["status"], r["gait"], f"{r['wall']:.2f}",
                      f"{r['cpu']:.2f}", f"{r['rss'] / 1e6:.0f}", grow))
    widths = [max(len(h), *(len(t[i]) for t in table)) for i, h in enumerate(head)]
    print("  ".join(h.ljust(w) for h, w in zip(head, widths)))
    print("  ".join("-" * w for w in widths))
    for t in table:
        print("  ".join(c.ljust(w) for c, w in zip(t, widths)))


if __name__ == "__main__":
    main()
