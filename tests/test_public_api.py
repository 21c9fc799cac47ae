"""The public face of the package: ``gpc_verify.__all__`` is the documented API."""

from __future__ import annotations

import subprocess
import sys

import pytest

import gpc_verify


def test_all_is_sorted_unique_and_complete() -> None:
    names = [n for n in gpc_verify.__all__ if n != "__version__"]
    assert names == sorted(set(names))
    assert set(gpc_verify.__all__) <= set(dir(gpc_verify))


@pytest.mark.parametrize("name", [n for n in gpc_verify.__all__ if n != "__version__"])
def test_every_export_resolves_and_is_documented(name: str) -> None:
    obj = getattr(gpc_verify, name)
    assert (obj.__doc__ or "").strip(), f"{name} has no docstring"
    assert obj.__module__.startswith("gpc_verify"), name


def test_unknown_attribute_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        gpc_verify.nope  # noqa: B018


def test_import_is_cheap() -> None:
    code = "import sys, gpc_verify; print(int(any(m.startswith('cvxpy') for m in sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "0", out.stderr
