"""Packaging: the proof obligations ship inside the package, not as a top-level module."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def _run(code: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def test_proofs_import_inside_the_package(tmp_path: Path) -> None:
    # Run outside the checkout so that only the installed package is importable.
    ok = _run("import gpc_verify.proofs.xi.theorem1 as t; print(t.__name__)", tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.strip() == "gpc_verify.proofs.xi.theorem1"


def test_no_top_level_proofs_module(tmp_path: Path) -> None:
    bad = _run("import proofs", tmp_path)
    assert bad.returncode != 0
    assert "ModuleNotFoundError" in bad.stderr
