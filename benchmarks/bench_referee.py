"""Benchmark of ``gpc-verify referee`` when a report.json exists (no ledger run).

Run: ``.venv/bin/python benchmarks/bench_referee.py REPORT_JSON [--repeat N]`` (a report.json written
by ``gpc-verify report``). Times the whole command in a fresh interpreter (start-up and imports
included), Markdown and LaTeX, ``--repeat`` times each, and prints the median and the largest wall
time. The target is well under 5 s; nothing is saved (the outputs go to a temporary directory).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report_json", type=Path)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    exe = Path(sys.executable).with_name("gpc-verify")
    with tempfile.TemporaryDirectory() as tmp:
        for fmt in ("md", "tex"):
            walls = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                subprocess.run([str(exe), "referee", "--from", str(args.report_json), "--format", fmt,
                                "--out", str(Path(tmp) / f"referee.{fmt}")], check=True, capture_output=True)
                walls.append(time.perf_counter() - t0)
            print(f"referee --format {fmt}: median {statistics.median(walls):.2f} s, max {max(walls):.2f} s "
                  f"({args.repeat} runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
