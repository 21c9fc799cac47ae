"""Benchmark of the default test run as ``make test`` runs it: whole process, wall and CPU.

``python -m pytest -q -n auto --dist loadgroup`` (every core, the tests that read the ci ledger as
one group; see tests/conftest.py), and with ``--serial`` also ``-n 0`` (one process). CPU is user +
system of pytest and every process it waited for (workers, subprocesses of the tests): what the
run costs on idle cores. On a loaded machine the wall time is inflated by the other jobs, the CPU
time much less. Prints the figures and pytest's summary line.

Usage: ``python benchmarks/bench_tests.py [--serial] [--workers N]``
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _run(args: list[str]) -> tuple[float, float, str]:
    """(wall s, CPU s, pytest's last line) of one whole test run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args], cwd=REPO,
                         capture_output=True, text=True, check=False, env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    lines = [ln for ln in out.stdout.splitlines() if ln.strip()]
    return wall, cpu, lines[-1] if lines else f"exit {out.returncode}"


def main() -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--serial", action="store_true", help="also time the run in one process (-n 0)")
    ap.add_argument("--workers", default="auto", help="pytest-xdist workers (default auto: every core)")
    args = ap.parse_args()
    load = os.getloadavg()[0]
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load average {load:.1f} at the start")
    runs = [(f"-n {args.workers} --dist loadgroup (make test)", ["-n", args.workers, "--dist", "loadgroup"])]
    if args.serial:
        runs.append(("-n 0 (one process)", ["-n", "0"]))
    print(f"{'run':<40} {'wall [s]':>9} {'CPU [s]':>9}  summary")
    for label, extra in runs:
        wall, cpu, summary = _run(extra)
        print(f"{label:<40} {wall:>9.1f} {cpu:>9.1f}  {summary}", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
