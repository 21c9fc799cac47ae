"""Provenance of a report run: package versions, interpreter, platform, git commit, seeds and the
solvers that ran (name, version, status)."""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

_HERE = Path(__file__).resolve().parent

PACKAGES = ("numpy", "scipy", "sympy", "cvxpy", "clarabel", "control", "hypothesis", "networkx",
            "jinja2", "matplotlib", "latex2mathml", "jsonschema", "rich", "grandalf")
"""Distributions whose versions the provenance section records (the first ten are required)."""



def provenance(*, profile: str, seed: int, run_seconds: float, date: str,
               ledger_entries: list[dict[str, Any]], spec_entries: list[dict[str, Any]]) -> dict[str, Any]:
    """Package versions, interpreter, platform, git commit, seeds and solver statuses of a run."""
    commit, dirty = git_state()
    solvers: list[dict[str, Any]] = []
    obligation_seeds: dict[str, int] = {}
    for e in ledger_entries:
        ev = e["evidence"]
        if isinstance(ev.get("solver"), dict):
            solvers.append(_solver_row(e["id"], ev["solver"]))
        if ev.get("seed") is not None:
            obligation_seeds[e["id"]] = int(ev["seed"])
    for s in spec_entries:
        solver = (s["design"] or {}).get("solver")
        if isinstance(solver, dict):
            solvers.append(_solver_row(s["path"], solver))
    return {
        "python": platform.python_version(),
        "implementation": f"{platform.python_implementation()} {sys.version.split()[0]}",
        "platform": platform.platform(),
        "machine": platform.machine(),
        "packages": {name: _version(name) for name in PACKAGES},
        "constraints": constraints_state(),
        "git_commit": commit,
        "git_dirty": dirty,
        "date": date,
        "profile": profile,
        "seeds": {"run": int(seed), "obligations": obligation_seeds},
        "solvers": solvers,
        "run_seconds": float(run_seconds),
    }


CONSTRAINTS_FILE = _HERE.parent / "constraints.txt"
"""The lock file of the checkout (``make install`` installs exactly these versions)."""


def constraints_state(path: Path = CONSTRAINTS_FILE) -> dict[str, Any] | None:
    """Whether the installed versions are those of the checkout's ``constraints.txt``.

    Returns ``None`` when the file is absent (an installed package without its checkout), else
    ``{"file", "pinned", "differ"}``: the number of pinned distributions and, for each recorded
    package (:data:`PACKAGES`) whose installed version is not the pinned one, both versions.
    """
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError:
        return None
    pins: dict[str, str] = {}
    for line in lines:
        line = line.split("#", 1)[0].strip()
        if "==" in line:
            name, _, ver = line.partition("==")
            pins[name.strip().lower().replace("_", "-")] = ver.strip()
    differ = {}
    for name in PACKAGES:
        pinned = pins.get(name.lower())
        installed = _version(name)
        if pinned is not None and installed != pinned:
            differ[name] = {"pinned": pinned, "installed": installed}
    return {"file": path.name, "pinned": len(pins), "differ": differ}


def _solver_row(source: str, solver: dict[str, Any]) -> dict[str, Any]:
    from .solverlog import solver_version

    name = solver.get("name", solver.get("solver"))
    status = solver.get("status")
    version = solver.get("version") or (solver_version(str(name)) if name is not None else None)
    return {"source": source, "name": None if name is None else str(name),
            "version": version, "status": None if status is None else str(status)}


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def git_state(where: Path = _HERE) -> tuple[str, bool | None]:
    """``(commit, dirty)`` of the checkout holding ``where``, or ``("unknown", None)``."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True,
                              timeout=10, check=False)
        if head.returncode != 0 or not head.stdout.strip():
            return "unknown", None
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=where,
                                capture_output=True, text=True, timeout=10, check=False)
        dirty = bool(status.stdout.strip()) if status.returncode == 0 else None
        return head.stdout.strip(), dirty
    except (OSError, subprocess.SubprocessError):
        return "unknown", None


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
