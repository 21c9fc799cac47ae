"""Start-up of the command line: import time per command and whole-process wall time.

Run: ``python benchmarks/bench_startup.py [--runs K]`` (with the project's virtual environment's
python, so that ``gpc-verify`` is the installed command). Prints a table and saves nothing.

For every command it reports

* the total of ``python -X importtime`` (the sum of the "self" column: every module imported by the
  process, the interpreter's own start-up modules included) and the three heaviest packages
  (the import time of all their modules), from one run;
* the whole-process wall time and CPU time (user + system of the child), medians of ``--runs``
  runs after one warm-up run (which also fills the byte-code caches).

The wall time depends on the load of the machine: the CPU time is the figure to compare across
runs on a shared machine, the wall time the one a user waits for on an idle one.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

COMMANDS: list[tuple[str, list[str]]] = [
    ("import gpc_verify", ["-c", "import gpc_verify"]),
    ("gpc-verify --help", ["@cli", "--help"]),
    ("gpc-verify simulate example:example1", ["@cli", "simulate", "example:example1"]),
    ("gpc-verify design example:example1", ["@cli", "design", "example:example1"]),
]


def _cli() -> list[str]:
    """The installed ``gpc-verify`` script run by this interpreter, else ``-m gpc_verify``."""
    script = Path(sys.executable).with_name("gpc-verify")
    if not script.exists():
        found = shutil.which("gpc-verify")
        script = Path(found) if found else script
    return [str(script)] if script.exists() else ["-m", "gpc_verify"]


def _argv(args: list[str]) -> list[str]:
    if args and args[0] == "@cli":
        return _cli() + args[1:]
    return args


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    return env


def import_profile(args: list[str]) -> tuple[float, list[tuple[str, float]]]:
    """``(total seconds, [(top-level package, seconds)] heaviest first)`` from ``python -X importtime``:
    a package's seconds are the "self" times of all its modules."""
    proc = subprocess.run([sys.executable, "-X", "importtime", *_argv(args)], capture_output=True, text=True,
                          env=_env(), check=False)
    total = 0.0
    top: dict[str, float] = {}
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        try:
            self_us, _, name = line[len("import time:"):].split("|")
            total += int(self_us) / 1e6
        except ValueError:
            continue
        root = name.strip().split(".")[0]
        top[root] = top.get(root, 0.0) + int(self_us) / 1e6
    return total, sorted(top.items(), key=lambda kv: -kv[1])


def whole_process(args: list[str], runs: int) -> tuple[float, float]:
    """Median wall time and median CPU time (user + system) of ``runs`` runs, after one warm-up."""
    walls, cpus = [], []
    for i in range(runs + 1):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *_argv(args)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       env=_env(), check=False)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if i == 0:
            continue                    # warm-up: byte-code caches, file-system cache
        walls.append(wall)
        cpus.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
    return statistics.median(walls), statistics.median(cpus)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="timed runs per command (default 5), after one warm-up")
    args = ap.parse_args()
    print(f"platform: {platform.platform()}; python {platform.python_version()}; CPUs: {os.cpu_count()}; "
          f"load average {os.getloadavg()[0]:.2f}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    hdr = f"{'command':<40}{'imports [s]':>12}{'wall [s]':>10}{'cpu [s]':>9}  heaviest packages (import s)"
    print(hdr)
    print("-" * len(hdr))
    for label, cmd in COMMANDS:
        total, top = import_profile(cmd)
        wall, cpu = whole_process(cmd, args.runs)
        heavy = ", ".join(f"{name} {sec:.2f}" for name, sec in top[:3])
        print(f"{label:<40}{total:>12.3f}{wall:>10.3f}{cpu:>9.3f}  {heavy}", flush=True)
    print("-" * len(hdr))
    print(f"wall and cpu: medians of {args.runs} runs after one warm-up; imports: sum of the 'self' column of "
          f"python -X importtime (one run)")


if __name__ == "__main__":
    main()
