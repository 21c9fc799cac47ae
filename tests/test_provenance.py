"""Provenance names the commit of the code that ran, however the package was installed.

A plain ``pip install .`` (as the drift step of CI does) installs the project non-editable: the package then lives in
site-packages, not in a checkout, and git run beside it finds nothing. The commit is then read
from the checkout the package was installed from (pip's ``direct_url.json``) or from the working
directory's checkout, but only when the installed files are identical to that checkout's.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from gpc_verify.report import provenance as P

REPO = Path(__file__).resolve().parents[1]


def _head(where: Path) -> str | None:
    if shutil.which("git") is None:
        return None
    r = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, check=False)
    return r.stdout.strip() if r.returncode == 0 else None


needs_checkout = pytest.mark.skipif(_head(REPO) is None or P.project_checkout(REPO) is None,
                                    reason="the tests do not run from a git checkout of the project")


def _copy_package(dst: Path) -> Path:
    """A copy of the checkout's package outside any checkout, as ``pip install .`` leaves it."""
    pkg = dst / "site-packages" / "gpc_verify"
    shutil.copytree(REPO / "gpc_verify", pkg, symlinks=False,
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    # the checkout's top-level proofs/ folder installs as gpc_verify.proofs (already there when the
    # checkout links it into the package, as the mutation tool's copies do)
    shutil.copytree(REPO / "proofs", pkg / "proofs", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"),
                    dirs_exist_ok=True)
    return pkg


@needs_checkout
def test_an_installed_copy_identical_to_the_checkout_names_its_commit(tmp_path: Path) -> None:
    pkg = _copy_package(tmp_path)
    assert P.project_checkout(pkg) is None  # git beside the installed package finds nothing
    state = P.source_state(pkg, cwd=REPO)
    assert state["git_commit"] == _head(REPO)
    assert isinstance(state["git_dirty"], bool)
    assert "identical" in state["git_source"]


@needs_checkout
def test_an_installed_copy_that_differs_from_the_checkout_names_no_commit(tmp_path: Path) -> None:
    pkg = _copy_package(tmp_path)
    (pkg / "report" / "provenance.py").write_text("# changed after the install\n", encoding="utf-8")
    state = P.source_state(pkg, cwd=REPO)
    assert state["git_commit"] == "unknown" and state["git_dirty"] is None
    assert "differ" in state["git_source"]


@needs_checkout
def test_the_package_in_its_checkout_names_the_checkouts_commit() -> None:
    state = P.source_state(REPO / "gpc_verify", cwd=REPO)
    assert state["git_commit"] == _head(REPO)
    assert state["git_source"].startswith("checkout holding the package")


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_a_checkout_of_another_project_is_not_used(tmp_path: Path) -> None:
    other = tmp_path / "other"
    other.mkdir()
    (other / "pyproject.toml").write_text('[project]\nname = "something-else"\n', encoding="utf-8")
    subprocess.run(["git", "init", "-q"], cwd=other, check=True)
    assert P.project_checkout(other) is None
    assert P.project_checkout(tmp_path / "missing") is None


def test_version_and_install_kind_of_the_running_package() -> None:
    version, directory, editable = P.install_source()
    state = P.source_state()
    assert state["package_version"] == version
    assert state["install"] == ("source tree" if version is None else "editable" if editable else "installed")
    if directory is not None:
        assert directory.is_absolute()
