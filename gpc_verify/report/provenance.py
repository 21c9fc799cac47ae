"""Provenance of a report run: package versions, interpreter, platform, git commit, seeds and the
solvers that ran (name, version, status)."""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import json
import platform
import subprocess
import sys
import urllib.parse
from pathlib import Path
from typing import Any

_HERE = Path(__file__).resolve().parent.parent
"""The installed ``gpc_verify`` package folder."""

PACKAGES = ("numpy", "scipy", "sympy", "cvxpy", "clarabel", "control", "hypothesis", "networkx",
            "jinja2", "matplotlib", "latex2mathml", "jsonschema", "rich", "grandalf")
"""Distributions whose versions the provenance section records (the first ten are required)."""


def provenance(*, profile: str, seed: int, run_seconds: float, date: str,
               ledger_entries: list[dict[str, Any]], spec_entries: list[dict[str, Any]]) -> dict[str, Any]:
    """Package versions, interpreter, platform, git commit, seeds and solver statuses of a run."""
    source, checkout = _locate_source(_HERE, None)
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
        **source,
        "constraints": constraints_state(checkout / "constraints.txt" if checkout else CONSTRAINTS_FILE),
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
    from gpc_verify.core.solverlog import solver_version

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


PROJECT = "gpc-verify"
"""The distribution name, also the ``[project] name`` of the checkout's ``pyproject.toml``."""

_COMPARED = (".py", ".toml", ".j2", ".css", ".json")
"""Kinds of files compared between an installed package and a checkout."""


def _git(args: list[str], where: Path) -> str | None:
    """Output of ``git ARGS`` run in ``where`` (stripped), or ``None`` when git fails there."""
    try:
        r = subprocess.run(["git", *args], cwd=where, capture_output=True, text=True, timeout=10,
                           check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() if r.returncode == 0 else None


def project_checkout(where: Path) -> Path | None:
    """The top of the git checkout holding ``where`` if it is a checkout of this project (its
    ``pyproject.toml`` names the project ``gpc-verify``), else ``None``."""
    if not where.is_dir():
        return None
    top = _git(["rev-parse", "--show-toplevel"], where)
    if not top:
        return None
    root = Path(top)
    try:
        import tomllib

        name = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))["project"]["name"]
    except (OSError, KeyError, TypeError, ValueError):
        return None
    return root if str(name).lower().replace("_", "-") == PROJECT else None


def git_state(where: Path = _HERE) -> tuple[str, bool | None]:
    """``(commit, dirty)`` of the checkout holding ``where``, or ``("unknown", None)``."""
    head = _git(["rev-parse", "HEAD"], where) if where.is_dir() else None
    if not head:
        return "unknown", None
    status = _git(["status", "--porcelain", "--untracked-files=no"], where)
    return head, (bool(status) if status is not None else None)


def install_source() -> tuple[str | None, Path | None, bool]:
    """``(version, directory, editable)`` of the installed distribution: its version, the local
    directory it was installed from (pip's ``direct_url.json``, PEP 610) and whether the install is
    editable; ``(None, None, False)`` when the package runs from a source tree without being
    installed."""
    # a checkout's own build metadata (an ``*.egg-info`` beside the sources) may be found first;
    # the installed distribution is the one pip recorded ``direct_url.json`` for
    dists = list(importlib.metadata.distributions(name=PROJECT))
    if not dists:
        return None, None, False
    dist = next((d for d in dists if d.read_text("direct_url.json")), dists[0])
    directory, editable = None, False
    try:
        info = json.loads(dist.read_text("direct_url.json") or "{}")
    except ValueError:
        info = {}
    url = info.get("url") if isinstance(info, dict) else None
    if isinstance(url, str) and url.startswith("file://") and isinstance(info.get("dir_info"), dict):
        directory = Path(urllib.parse.unquote(urllib.parse.urlparse(url).path))
        editable = bool(info["dir_info"].get("editable"))
    return dist.version, directory, editable


def same_files(package: Path, checkout: Path) -> bool:
    """Whether every source file of the installed ``package`` directory (Python, TOML, templates,
    schemas) is byte for byte the file of the same name in ``checkout``'s package (so the
    checkout's commit describes the code that ran)."""
    source = checkout / package.name
    found = False
    for f in sorted(package.rglob("*")):
        if not f.is_file() or f.suffix not in _COMPARED or "__pycache__" in f.parts:
            continue
        found = True
        rel = f.relative_to(package)
        # the suite's proofs are the checkout's top-level proofs/ folder, installed as gpc_verify.proofs
        twin = checkout / rel if rel.parts[0] == "proofs" else source / rel
        try:
            if not twin.is_file() or twin.read_bytes() != f.read_bytes():
                return False
        except OSError:
            return False
    return found


def source_state(package: Path = _HERE, cwd: Path | None = None) -> dict[str, Any]:
    """The commit of the code that runs, and where it was read from.

    In order: the checkout holding the package itself (an editable install, or running from the
    source tree); else a checkout of this project that the package was installed from (pip's
    ``direct_url.json``) or that holds the working directory (``make report`` installs the
    project non-editable into ``.venv``, so the package's own directory is in site-packages, not in
    a checkout). A checkout other than the package's own counts only when the installed files are
    identical to it; otherwise the commit is ``"unknown"`` and ``git_source`` says why.

    Returns
    -------
    dict
        ``git_commit`` (``"unknown"`` when none applies), ``git_dirty`` (``None`` when unknown),
        ``git_source`` (how the commit was found, or why it was not), ``package_version`` (the
        installed distribution's version, ``None`` when not installed) and ``install``
        (``editable``, ``installed`` or ``source tree``).
    """
    return _locate_source(package, cwd)[0]


def _locate_source(package: Path, cwd: Path | None) -> tuple[dict[str, Any], Path | None]:
    """:func:`source_state` and the checkout it found (``None`` when none applies), whose
    ``constraints.txt`` describes the install."""
    version, installed_from, editable = install_source()
    install = "source tree" if version is None else ("editable" if editable else "installed")
    out: dict[str, Any] = {"git_commit": "unknown", "git_dirty": None, "git_source": None,
                           "package_version": version, "install": install}
    own = project_checkout(package)
    if own is not None:
        commit, dirty = git_state(own)
        if commit != "unknown":
            out.update(git_commit=commit, git_dirty=dirty, git_source=f"checkout holding the package ({own})")
            return out, own
    candidates: list[tuple[str, Path]] = []
    if installed_from is not None:
        candidates.append(("checkout the package was installed from", installed_from))
    candidates.append(("checkout holding the working directory", Path.cwd() if cwd is None else cwd))
    differing = []
    for what, where in candidates:
        root = project_checkout(where)
        if root is None:
            continue
        if not same_files(package, root):
            differing.append(f"{what} ({root})")
            continue
        commit, dirty = git_state(root)
        if commit != "unknown":
            out.update(git_commit=commit, git_dirty=dirty,
                       git_source=f"{what} ({root}); the installed files are identical to it")
            return out, root
    out["git_source"] = ("the installed files differ from the " + " and the ".join(differing) if differing
                         else "no git checkout of this project holds the package, its install source "
                              "or the working directory")
    return out, None


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
