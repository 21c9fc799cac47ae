"""Which heavy libraries a command loads (a list of modules, never a time).

``import gpc_verify`` and ``gpc-verify --help`` load no numerical library at all;
``gpc-verify simulate`` and ``design`` of Example 1 (a Theorem 1 design) load numpy and scipy
but none of python-control's package, cvxpy, sympy, matplotlib, dask, jinja2, networkx,
hypothesis, latex2mathml or jsonschema: each of those is imported by the code that uses it (the
falsifier's margins, which ``simulate`` uses, import hypothesis only for a search or a draw).
Theorem 1's Riccati equation is still solved by python-control's ``care``, loaded from
``control/mateqn.py`` alone (:func:`gpc_verify.design.riccati.python_control_mateqn`). The start-up
times themselves are measured by ``benchmarks/bench_startup.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

HEAVY = ("control", "cvxpy", "sympy", "matplotlib", "dask", "distributed", "jinja2", "networkx",
         "hypothesis", "latex2mathml", "jsonschema", "pandas", "clarabel")
NUMERIC = ("numpy", "scipy")

_RUN_CLI = """
import contextlib, io, json, sys
from gpc_verify.cli.main import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        rc = main({args!r})
    except SystemExit as exc:
        rc = exc.code
print(json.dumps({{"rc": rc, "modules": sorted(sys.modules)}}))
"""


def _loaded(code: str) -> tuple[object, set[str]]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    return out["rc"], set(out["modules"])


def _roots(modules: set[str], packages: tuple[str, ...]) -> list[str]:
    """The packages of ``packages`` of which some module is loaded."""
    return sorted(p for p in packages if any(m == p or m.startswith(p + ".") for m in modules))


def test_plain_import_loads_no_numerical_library() -> None:
    _, modules = _loaded('import gpc_verify, json, sys; print(json.dumps({"rc": 0, "modules": sorted(sys.modules)}))')
    assert _roots(modules, HEAVY + NUMERIC) == []


def test_help_loads_no_numerical_library() -> None:
    rc, modules = _loaded(_RUN_CLI.format(args=["--help"]))
    assert rc == 0
    assert _roots(modules, HEAVY + NUMERIC) == []


@pytest.mark.parametrize("command", ["simulate", "design"])
def test_example1_commands_load_no_heavy_library(command: str) -> None:
    rc, modules = _loaded(_RUN_CLI.format(args=[command, "example:example1"]))
    assert rc == 0
    assert _roots(modules, HEAVY) == []
    assert _roots(modules, NUMERIC) == ["numpy", "scipy"]
    # the Riccati equation of Theorem 1 was solved by python-control's care, loaded from its module
    assert "gpc_verify._python_control.mateqn" in modules


def test_falsifier_margins_load_no_hypothesis() -> None:
    """The falsifier's claims, cases and margins (used by ``simulate`` to decide a stored
    counterexample's claims) import hypothesis only when a search or a draw runs."""
    _, modules = _loaded("import json, sys, gpc_verify.search.margins as M; M.CLAIMS; "
                         "import gpc_verify.search.cases, gpc_verify.search.properties, gpc_verify.search.falsify; "
                         'print(json.dumps({"rc": 0, "modules": sorted(sys.modules)}))')
    assert _roots(modules, ("hypothesis",)) == []


def test_python_control_care_is_the_packages_own() -> None:
    """The module loaded without python-control's ``__init__`` is the package's ``mateqn.py``, its
    ``care`` returns exactly what ``control.care`` returns, and once ``control`` is imported its own
    ``control.mateqn`` is used."""
    code = """
import json, numpy as np
from gpc_verify.design.riccati import python_control_mateqn
light = python_control_mateqn()
A = np.array([[0.0, 1.0], [-2.0, 0.5]]); B = np.array([[0.0], [1.0]]); Q = np.diag([2.0, 1.0])
X_light = light.care(A, B, Q, np.eye(1) / 3.0)[0]
import control
X_full = control.care(A, B, Q, np.eye(1) / 3.0)[0]
print(json.dumps({"file": light.__file__, "full_file": control.mateqn.__file__,
                  "same": bool(np.array_equal(X_light, X_full)),
                  "slycot": light.slycot_check() == control.slycot_check(),
                  "reused": python_control_mateqn() is control.mateqn}))
"""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["file"] == out["full_file"]
    assert out["same"] and out["slycot"] and out["reused"]
