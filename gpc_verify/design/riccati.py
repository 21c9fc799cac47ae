"""The stabilizing solution of the Riccati equations of Theorems 1-2, with one tolerance policy.

``P A + A^T P - P G P + Qc = 0`` with

* Theorem 1 (the remark after it): ``G = gamma B B^T``, ``Qc = 2Q``;
* Theorem 2: ``G = gamma B B^T - I`` (indefinite), ``Qc = 2Q + mu^2 I``;
* the strict variants of the exact certificates: ``2Q`` replaced by ``2(1 + delta) Q`` or
  ``2Q + delta I``.

The solution is read off the stable invariant subspace of the Hamiltonian matrix (ordered real
Schur form, :func:`stabilizing_solution`). A solution is accepted by the same rule everywhere
(:func:`accept_checks`): relative residual ``<= RESIDUAL_RTOL``, ``A - G P`` Hurwitz (margin
``HURWITZ_RTOL``), ``P > 0`` (margin ``POS_RTOL``), symmetric to ``SYM_RTOL`` before
symmetrizing; tolerances in :mod:`gpc_verify.core.tolerances`.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import sys
import threading
import types
from typing import Any

import numpy as np
import scipy.linalg as sla

from gpc_verify.core.errors import DesignError
from gpc_verify.core.tolerances import HAMILTONIAN_RTOL, RESIDUAL_RTOL, X1_COND_MAX
from gpc_verify.core.verdict import Check, check_le
from gpc_verify.design.numeric import hurwitz_check, positive_check, scale_of, symmetrize

__all__ = ["accept_checks", "python_control_mateqn", "riccati_checks", "riccati_residual", "solve_stabilizing",
           "stabilizing_solution"]

_MATEQN_PACKAGE = "gpc_verify._python_control"
_MATEQN_LOCK = threading.Lock()


def python_control_mateqn() -> types.ModuleType:
    """python-control's matrix-equation module ``control.mateqn`` (``care``, ``ControlArgument``,
    ``slycot_check``), loaded without running the package's ``__init__``.

    ``import control`` imports every python-control module, matplotlib and ``scipy.signal``
    (about 2 s on a small machine); ``control.mateqn`` itself needs only numpy, ``scipy.linalg``
    and ``control.exception``. When ``control`` is already imported its own ``control.mateqn`` is
    returned; otherwise the two files are loaded from python-control's installed package directory
    as submodules of the private package ``gpc_verify._python_control`` -- the same source code,
    so ``care`` computes exactly what ``control.care`` computes. If that directory cannot be
    found (an unusual installation), this falls back to ``import control``.
    """
    full = sys.modules.get("control.mateqn")
    if full is not None:
        return full
    with _MATEQN_LOCK:
        loaded = sys.modules.get(_MATEQN_PACKAGE + ".mateqn")
        if loaded is not None:
            return loaded
        spec = importlib.util.find_spec("control")
        locations = list(spec.submodule_search_locations or []) if spec is not None else []
        if locations:
            pkg = types.ModuleType(_MATEQN_PACKAGE, "python-control's mateqn and exception modules only")
            pkg.__path__ = locations
            pkg.__package__ = _MATEQN_PACKAGE
            sys.modules[_MATEQN_PACKAGE] = pkg
            try:
                return importlib.import_module(_MATEQN_PACKAGE + ".mateqn")
            except ImportError:
                for name in [m for m in sys.modules if m == _MATEQN_PACKAGE or m.startswith(_MATEQN_PACKAGE + ".")]:
                    del sys.modules[name]
    import control.mateqn

    return control.mateqn


def stabilizing_solution(A: np.ndarray, G: np.ndarray, Qc: np.ndarray) -> tuple[np.ndarray | None, dict[str, Any]]:
    """Stabilizing solution of ``PA + A^T P - P G P + Qc = 0`` by the ordered real Schur form of
    the Hamiltonian ``H = [[A, -G], [-Qc, -A^T]]`` (``G`` may be indefinite).

    Returns ``(P, info)``; ``P`` is None (and ``info['reason']`` says why) when ``H`` has
    eigenvalues on the imaginary axis (tolerance ``HAMILTONIAN_RTOL * max(1, ||H||_2)``), the
    stable subspace is not of dimension d, or its first block ``X1`` is singular.
    """
    d = A.shape[0]
    H = np.block([[A, -G], [-Qc, -A.T]])
    ev = np.linalg.eigvals(H)
    tol = HAMILTONIAN_RTOL * scale_of(H)
    min_re = float(np.min(np.abs(ev.real)))
    info: dict[str, Any] = {"hamiltonian_min_abs_real_eig": min_re, "imaginary_axis_tol": tol}
    if min_re <= tol:
        info["reason"] = (f"Hamiltonian has eigenvalues on the imaginary axis (min |Re lambda| = "
                          f"{min_re:.3g} <= {tol:.3g}): no stabilizing Riccati solution")
        return None, info
    _, Z, sdim = sla.schur(H, output="real", sort="lhp")
    if sdim != d:
        info["reason"] = f"stable invariant subspace has dimension {sdim}, expected {d}"
        return None, info
    X1, X2 = Z[:d, :d], Z[d:, :d]
    cond = float(np.linalg.cond(X1))
    info["cond_X1"] = cond
    if not math.isfinite(cond) or cond > X1_COND_MAX:
        info["reason"] = f"X1 of the stable subspace is singular (cond = {cond:.3g} > {X1_COND_MAX:g})"
        return None, info
    P = np.linalg.solve(X1.T, X2.T).T          # P = X2 X1^{-1}
    info["asymmetry"] = float(np.max(np.abs(P - P.T))) / max(1.0, float(np.max(np.abs(P))))
    return P, info


def riccati_checks(lhs: np.ndarray, P: np.ndarray, A: np.ndarray, G: np.ndarray, Qc: np.ndarray,
                    name: str) -> list[Check]:
    """A-posteriori checks of a Riccati *equation* solution: relative residual and stabilizing."""
    denom = max(1.0, float(np.linalg.norm(Qc)), float(np.linalg.norm(P @ A)))
    return [
        check_le("Riccati residual: ||lhs||_F / max(1, ||Qc||_F, ||" + name + " A||_F)",
                 float(np.linalg.norm(lhs)) / denom, 0.0, RESIDUAL_RTOL,
                 "Qc = 2Q + mu^2 I (mu = 0 for Theorem 1)", error_measure=True),
        hurwitz_check(A - G @ P, f"A - G {name} (stabilizing solution)",
                       "G = gamma B B^T (Theorem 1) or gamma B B^T - I (Theorem 2)"),
    ]




def riccati_residual(P: np.ndarray, A: np.ndarray, G: np.ndarray, Qc: np.ndarray) -> np.ndarray:
    """``P A + A^T P - P G P + Qc`` (zero at a solution)."""
    return P @ A + A.T @ P - P @ G @ P + Qc


def accept_checks(P0: np.ndarray, A: np.ndarray, G: np.ndarray, Qc: np.ndarray,
                  name: str) -> tuple[np.ndarray, list[Check]]:
    """The acceptance rule of a stabilizing solution: symmetrize ``P0`` and check the residual,
    that it is stabilizing, ``P > 0`` and the symmetry of ``P0``. Returns ``(P, checks)``."""
    P, sym = symmetrize(P0, name)
    lhs = riccati_residual(P, A, G, Qc)
    return P, [*riccati_checks(lhs, P, A, G, Qc, name), positive_check(P, name), sym]


def solve_stabilizing(A: np.ndarray, G: np.ndarray, Qc: np.ndarray, what: str) -> np.ndarray:
    """The stabilizing, positive definite solution ``P`` (symmetrized), or :class:`DesignError`.

    Parameters
    ----------
    A, G, Qc
        ``d x d`` float arrays; ``G`` and ``Qc`` symmetric, ``G`` possibly indefinite.
    what
        What is being solved, for the error message.

    Raises
    ------
    DesignError
        The Hamiltonian has imaginary-axis eigenvalues, the stable subspace is not a graph, or the
        solution fails :func:`accept_checks` (the failing checks are named).
    """
    P0, info = stabilizing_solution(A, G, Qc)
    if P0 is None:
        raise DesignError(f"{what}: {info['reason']}; no stabilizing solution")
    P, checks = accept_checks(P0, A, G, Qc, "P")
    failed = [c for c in checks if not c.passed]
    if failed:
        raise DesignError(f"{what}: the stabilizing solution is rejected: " + "; ".join(
            f"{c.name} = {c.value:.3g}" for c in failed))
    return P
