"""Shape, symmetry and positivity validation of the paper's data, one home for every layer.

Every check takes the *name* of the field first (the spec field, e.g. ``agent.A``, or the entry
of a certificate file, e.g. ``inputs.B``) and raises :class:`~gpc_verify.core.errors.SpecError` (or
the subclass given as ``error``) whose message names that field and the problem::

    agent.A: must be square, got 2 x 3

The style follows python-control's ``mateqn._check_shape(M, n, m, square=..., symmetric=...,
name=...)``: one function per property, dimensions as arguments, ``None`` for "any". The
checks accept float arrays, numpy object arrays of :class:`fractions.Fraction` and nested lists,
so that the numeric designs (Theorems 1-2, Corollaries 1-2) and the exact certificates share
the same rules and the same messages.

The standing hypotheses of Section II checked here: ``A`` is ``d x d``, ``B`` is ``d x p``,
``Q = Q^T > 0`` is ``d x d``; the scalars ``gamma > 0``, ``epsilon > 0``, ``mu >= 0``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.core.tolerances import INPUT_SYMMETRY_RTOL

__all__ = [
    "as_matrix",
    "check_number",
    "check_positive",
    "check_shape",
    "check_spd",
    "check_square",
    "check_symmetric",
    "check_system",
    "shape_of",
]



def shape_of(M: Any) -> tuple[int, int]:
    """``(rows, columns)`` of a 2-D array or of a list of rows (``(0, 0)`` when empty)."""
    shape = getattr(M, "shape", None)
    if shape is not None:
        if len(shape) != 2:
            raise ValueError(f"shape_of: expected a 2-D array, got {len(shape)} dimension(s)")
        return int(shape[0]), int(shape[1])
    rows = len(M)
    return rows, (len(M[0]) if rows else 0)


def _dim(x: int | None) -> str:
    return "?" if x is None else str(x)


def check_shape(name: str, M: Any, rows: int | None = None, cols: int | None = None, *,
                context: str = "", error: type[SpecError] = SpecError) -> tuple[int, int]:
    """Require ``M`` to be ``rows x cols`` (``None``: any size); returns the shape.

    Parameters
    ----------
    name
        Field named in the message (``agent.B``).
    M
        2-D array or list of rows.
    rows, cols
        Required dimensions; ``None`` leaves one free.
    context
        Where the required size comes from, appended in parentheses (``"d = rows of A"``).
    error
        The exception class raised (a :class:`SpecError` subclass).
    """
    r, c = shape_of(M)
    if (rows is not None and r != rows) or (cols is not None and c != cols):
        hint = f" ({context})" if context else ""
        raise error(name, f"must be {_dim(rows)} x {_dim(cols)}{hint}, got {r} x {c}")
    return r, c


def check_square(name: str, M: Any, *, error: type[SpecError] = SpecError) -> int:
    """Require ``M`` to be square; returns its size."""
    r, c = shape_of(M)
    if r != c:
        raise error(name, f"must be square, got {r} x {c}")
    return r


def as_matrix(name: str, value: object, rows: int | None = None, cols: int | None = None, *,
              context: str = "") -> np.ndarray:
    """``value`` as a finite, non-empty 2-D float array of the given size (``None``: any).

    Raises
    ------
    SpecError
        Not a rectangular array of numbers, empty, non-finite entries, or the wrong size.
    """
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SpecError(name, "must be a matrix of numbers (a list of equal-length rows)") from None
    if arr.ndim != 2 or arr.size == 0:
        raise SpecError(name, f"must be a non-empty matrix (list of rows), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise SpecError(name, "contains non-finite numbers (nan or inf)")
    check_shape(name, arr, rows, cols, context=context)
    return arr


def check_symmetric(name: str, M: np.ndarray, *, rtol: float = INPUT_SYMMETRY_RTOL) -> np.ndarray:
    """Require ``M = M^T`` (float matrices to ``rtol * max(1, max|M|)``, exact ones exactly);
    returns the symmetric part ``(M + M^T) / 2``."""
    check_square(name, M)
    if M.dtype == object:
        if np.any(M != M.T):
            raise SpecError(name, "must be symmetric (exactly)")
        return M
    scale = max(1.0, float(np.max(np.abs(M)))) if M.size else 1.0
    if M.size and float(np.max(np.abs(M - M.T))) > rtol * scale:
        sym = name.rsplit(".", 1)[-1]
        raise SpecError(name, f"must be symmetric ({sym}^T = {sym})")
    return (M + M.T) / 2


def check_spd(name: str, M: np.ndarray, *, rtol: float = INPUT_SYMMETRY_RTOL) -> np.ndarray:
    """Require a float matrix ``M = M^T > 0`` (symmetric to ``rtol``, smallest eigenvalue of the
    symmetric part ``> 0``); returns the symmetric part."""
    S = check_symmetric(name, M, rtol=rtol)
    lam = float(np.linalg.eigvalsh(S)[0])
    if lam <= 0:
        raise SpecError(name, f"must be positive definite; smallest eigenvalue is {lam:.3g}")
    return S


def check_number(name: str, value: object, *, positive: bool = False, nonneg: bool = False) -> float:
    """A finite real number (not a boolean); ``positive``: ``> 0``, ``nonneg``: ``>= 0``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise SpecError(name, f"must be a number, got {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x):
        raise SpecError(name, f"must be finite, got {x!r}")
    if positive and x <= 0:
        raise SpecError(name, f"must be > 0, got {x:g}")
    if nonneg and x < 0:
        raise SpecError(name, f"must be >= 0, got {x:g}")
    return x


def check_positive(name: str, value: object, *, allow_zero: bool = False) -> float:
    """``gamma > 0``, ``epsilon > 0`` (or ``mu >= 0`` with ``allow_zero``) as a float."""
    return check_number(name, value, positive=not allow_zero, nonneg=allow_zero)


def check_system(A: object, B: object, Q: object,
                 names: Sequence[str] = ("agent.A", "agent.B", "cost.Q")) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate the data of agent (1) and the cost of ``J_x``: ``A`` (d x d), ``B`` (d x p),
    ``Q = Q^T > 0`` (d x d). Returns float arrays, ``Q`` symmetrized.

    Parameters
    ----------
    A, B, Q
        Array-likes.
    names
        Field names of ``A``, ``B`` and ``Q`` used in the messages.
    """
    nA, nB, nQ = names
    Am = as_matrix(nA, A)
    d = check_square(nA, Am)
    Bm = as_matrix(nB, B, d, None, context="d = rows of A")
    Qm = as_matrix(nQ, Q, d, d, context="as A")
    return Am, Bm, check_spd(nQ, Qm)
