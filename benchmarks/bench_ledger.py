"""Benchmark of the ci ledger and the report as a user runs them: whole processes, wall and CPU.

``gpc-verify ledger --json`` with ``--workers 1`` (the serial run in one process) and with the
default (the available cores), then ``gpc-verify report --out DIR`` with the default workers.
CPU is user + system of the command and every process it waited for (``RUSAGE_CHILDREN``), i.e.
what the run costs on idle cores; on a loaded machine the wall time is inflated by the other jobs,
the CPU time much less. The two ledger runs' obligations (verdict and evidence, without the
``seconds`` field) are compared and must be identical.

Usage: ``python benchmarks/bench_ledger.py [--no-serial] [--no-report]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BIN = Path(sys.executable).with_name("gpc-verify")


def _run(args: list[str]) -> tuple[float, float, str]:
    """(wall s, CPU s, stdout) of one whole command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([str(BIN), *args], capture_output=True, text=True, check=True,
                         env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out.stdout


def _strip(doc: dict) -> list[dict]:
    return [{k: v for k, v in ob.items() if k != "seconds"} for ob in doc["obligations"]]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-serial", action="store_true", help="skip the serial ledger run")
    ap.add_argument("--no-report", action="store_true", help="skip the report run")
    args = ap.parse_args()
    print(f"platform: {platform.platform()}; python {platform.python_version()}; CPUs: {os.cpu_count()}; "
          f"load average {os.getloadavg()[0]:.2f}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    rows: list[tuple[str, float, float]] = []
    docs = {}
    runs = [] if args.no_serial else [("ledger --json --workers 1 (serial)", ["ledger", "--json", "--workers", "1"])]
    runs.append(("ledger --json (default workers)", ["ledger", "--json"]))
    for label, cmd in runs:
        wall, cpu, out = _run(cmd)
        docs[label] = json.loads(out)
        rows.append((label, wall, cpu))
    if not args.no_report:
        with tempfile.TemporaryDirectory() as tmp:
            wall, cpu, _ = _run(["report", "--out", str(Path(tmp) / "report")])
            rows.append(("report --out DIR (default workers)", wall, cpu))
    print(f"{'command':45s} {'wall [s]':>9s} {'cpu [s]':>9s}")
    for label, wall, cpu in rows:
        print(f"{label:45s} {wall:9.1f} {cpu:9.1f}")
    print(f"load average after the runs: {os.getloadavg()[0]:.2f}")
    if len(docs) == 2:
        a, b = docs.values()
        same = _strip(a) == _strip(b) and a["summary"] == b["summary"]
        print(f"serial and parallel ledger: identical verdicts and evidence: {same}")
        return 0 if same else 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
