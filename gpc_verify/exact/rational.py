"""Exact rational matrices: conversion to :class:`fractions.Fraction`, arithmetic, and exact
definiteness by ``LDL^T`` over Q.

A matrix is a 2-D numpy object array of ``Fraction`` (:data:`FMat`): ``+``, ``-``, ``*`` and
``@`` on such arrays are exact, so the matrix conditions of :mod:`gpc_verify.design.conditions` give
the exact rational left-hand sides. Definiteness is decided by symmetric Gaussian elimination in
exact arithmetic (Sylvester's law of inertia): ``M > 0`` iff every ``LDL^T`` pivot is ``> 0``
(:func:`ldl_pivots`); ``M >= 0`` by ``LDL^T`` with symmetric pivoting that accepts a zero pivot
only with a zero remaining block.

Input conventions: ``int``, :class:`~fractions.Fraction`, ``sympy.Rational``, strings such as
``"-27/8"``, ``"-3.375"`` or ``"1e-3"``, and floats. A float ``x`` is converted with
``Fraction(repr(x))``, the exact rational of its *shortest decimal string* (so ``0.1`` means
``1/10``, not the binary double nearest to it). A one-dimensional input is a column (``B``) or a
row (``K_u``).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from fractions import Fraction
from typing import Any, TypeAlias

import numpy as np

from gpc_verify.core.errors import SpecError

__all__ = [
    "ND",
    "NSD",
    "PD",
    "PSD",
    "RELATIONS",
    "ZERO",
    "FMat",
    "accepts",
    "decide",
    "eye",
    "fmat",
    "inverse",
    "inverse_rows",
    "is_negative_definite",
    "is_negative_semidefinite",
    "is_positive_definite",
    "is_positive_semidefinite",
    "is_symmetric",
    "ldl_pivots",
    "qstr",
    "short",
    "sym",
    "to_floats",
    "to_fraction",
    "to_fraction_matrix",
    "zeros",
]

FMat: TypeAlias = np.ndarray
"""A 2-D numpy object array of :class:`~fractions.Fraction`."""

# Relations a claim can state about its (symmetric) matrix.
PD = "positive definite"
PSD = "positive semidefinite"
ND = "negative definite"
NSD = "negative semidefinite"
ZERO = "zero"
RELATIONS = (PD, PSD, ND, NSD, ZERO)
# A required relation is met by itself or by a stronger one.
_ACCEPTS: dict[str, tuple[str, ...]] = {PD: (PD,), PSD: (PD, PSD), ND: (ND,), NSD: (ND, NSD), ZERO: (ZERO,)}


def accepts(required: str) -> tuple[str, ...]:
    """The relations that meet ``required``, strongest first (``NSD`` is met by ``ND`` and ``NSD``)."""
    return _ACCEPTS[required]


# --------------------------------------------------------------------------------------------
# conversion
# --------------------------------------------------------------------------------------------


def to_fraction(x: object, field: str = "value") -> Fraction:
    """The exact rational of ``x``.

    Parameters
    ----------
    x
        ``int``, :class:`~fractions.Fraction`, ``sympy.Rational`` (any ``numbers.Rational``),
        a string (``"-27/8"``, ``"-3.375"``, ``"1e-3"``), or a float. A float is converted with
        ``Fraction(repr(x))``: the exact rational of its shortest decimal string, so
        ``to_fraction(0.1) == Fraction(1, 10)``. numpy scalars are converted through ``int`` /
        ``float`` (a ``float32`` through its ``float64`` value).
    field
        Name of the field, used in the error message.

    Raises
    ------
    SpecError
        For booleans, non-finite floats, unparsable strings and other types.
    """
    if isinstance(x, bool):
        raise SpecError(field, "a boolean is not a number")
    if isinstance(x, Fraction):
        return x
    if isinstance(x, int):
        return Fraction(x)
    if isinstance(x, float):  # includes numpy.float64 (whose repr is "np.float64(...)")
        x = float(x)
        if not math.isfinite(x):
            raise SpecError(field, f"not a finite number: {x!r}")
        return Fraction(repr(x))
    if isinstance(x, str):
        try:
            return Fraction(x.strip())
        except (ValueError, ZeroDivisionError):
            raise SpecError(field, f"not a rational number: {x!r}") from None
    if isinstance(x, numbers.Rational):  # sympy.Rational, gmpy2.mpq, ...
        return Fraction(int(x.numerator), int(x.denominator))
    if getattr(x, "is_Rational", False):  # sympy Rational without the numbers registration
        return Fraction(int(x.p), int(x.q))  # type: ignore[attr-defined]
    if isinstance(x, np.integer):
        return Fraction(int(x))
    if isinstance(x, np.floating):
        return to_fraction(float(x), field)
    if isinstance(x, np.ndarray) and x.ndim == 0:
        return to_fraction(x.item(), field)
    raise SpecError(field, f"cannot convert a {type(x).__name__} to an exact rational")


def to_fraction_matrix(x: object, field: str = "matrix", *, vector: str = "column") -> FMat:
    """A matrix of exact rationals (a 2-D numpy object array of :class:`~fractions.Fraction`).

    Parameters
    ----------
    x
        Nested sequence or numpy array; entries as in :func:`to_fraction`.
    field
        Name used in error messages.
    vector
        How to read a one-dimensional ``x``: ``"column"`` (``n x 1``) or ``"row"`` (``1 x n``).
    """
    if hasattr(x, "tolist") and not isinstance(x, (str, bytes)):
        x = x.tolist()
    if not isinstance(x, (list, tuple)) or len(x) == 0:
        raise SpecError(field, "expected a non-empty matrix (a list of rows)")
    if all(not isinstance(r, (list, tuple)) for r in x):  # one-dimensional
        vals = [to_fraction(v, f"{field}[{i}]") for i, v in enumerate(x)]
        return fmat([[v] for v in vals] if vector == "column" else [vals])
    rows: list[list[Fraction]] = []
    for i, r in enumerate(x):
        if not isinstance(r, (list, tuple)):
            raise SpecError(field, f"row {i} is not a list")
        rows.append([to_fraction(v, f"{field}[{i}][{j}]") for j, v in enumerate(r)])
    width = len(rows[0])
    if width == 0 or any(len(r) != width for r in rows):
        raise SpecError(field, "rows have different lengths (or are empty)")
    return fmat(rows)


def fmat(rows: Sequence[Sequence[Fraction]] | np.ndarray) -> FMat:
    """A 2-D object array from rows of ``Fraction`` (no conversion of the entries)."""
    out = np.empty((len(rows), len(rows[0]) if len(rows) else 0), dtype=object)
    for i, r in enumerate(rows):
        for j, v in enumerate(r):
            out[i, j] = v
    return out


def to_floats(M: FMat) -> np.ndarray:
    """The nearest floats of an exact matrix (diagnostics and the numeric side only)."""
    return np.array([[float(v) for v in r] for r in M], dtype=float)


def qstr(x: Fraction) -> str:
    """``"p/q"`` or ``"p"``: the exact text of a rational."""
    return str(x)


def short(x: Fraction) -> str:
    """A rational for a message: in full if short, else its sign, digit counts and decimal
    exponent, computed from bit lengths (``str`` of a 5000-digit integer raises ValueError)."""
    num, den = x.numerator, x.denominator
    if abs(num).bit_length() + den.bit_length() <= 128:
        s = qstr(x)
        if len(s) <= 40:
            return s
    nd = _int_digits(num)
    dd = _int_digits(den)
    exp = _log10_floor(abs(num)) - _log10_floor(den) if num else 0
    sign = "-" if num < 0 else ""
    return f"{sign}(a rational of {nd}/{dd} digits, about 10^{exp})"


def _log10_floor(n: int) -> int:
    """About floor(log10(n)) for n > 0, from the bit length (within 1)."""
    return int((n.bit_length() - 1) * 0.30102999566398)


def _int_digits(n: int) -> int:
    """Number of decimal digits of |n| (exact for small n, within 1 otherwise)."""
    n = abs(n)
    if n.bit_length() <= 1000:
        return len(str(n))
    return _log10_floor(n) + 1


# --------------------------------------------------------------------------------------------
# exact matrix arithmetic over Q
# --------------------------------------------------------------------------------------------


def eye(n: int, c: Fraction | int = 1) -> FMat:
    """``c I_n`` exactly."""
    out = zeros(n, n)
    for i in range(n):
        out[i, i] = Fraction(c)
    return out


def zeros(m: int, n: int) -> FMat:
    """The exact ``m x n`` zero matrix."""
    return np.full((m, n), Fraction(0), dtype=object)


def sym(M: FMat) -> FMat:
    """``(M + M^T) / 2`` exactly."""
    return (M + M.T) / 2


def is_symmetric(M: FMat | Sequence[Sequence[Fraction]]) -> bool:
    """``M = M^T`` exactly (and ``M`` square)."""
    rows = M.tolist() if isinstance(M, np.ndarray) else M
    n = len(rows)
    return all(len(r) == n for r in rows) and all(rows[i][j] == rows[j][i] for i in range(n)
                                                  for j in range(i + 1, n))


def inverse(M: FMat) -> FMat:
    """Exact inverse by Gauss-Jordan elimination over Q (raises ``ZeroDivisionError`` if singular)."""
    return fmat(inverse_rows(M.tolist() if isinstance(M, np.ndarray) else M))


def inverse_rows(M: Sequence[Sequence[Fraction]]) -> list[list[Fraction]]:
    """:func:`inverse` on rows (lists) of ``Fraction``."""
    n = len(M)
    a = [list(r) + [Fraction(int(i == j)) for j in range(n)] for i, r in enumerate(M)]
    for c in range(n):
        p = next((r for r in range(c, n) if a[r][c] != 0), None)
        if p is None:
            raise ZeroDivisionError("singular matrix")
        a[c], a[p] = a[p], a[c]
        piv = a[c][c]
        a[c] = [v / piv for v in a[c]]
        for r in range(n):
            if r != c and a[r][c] != 0:
                f = a[r][c]
                a[r] = [v - f * w for v, w in zip(a[r], a[c])]
    return [r[n:] for r in a]


# --------------------------------------------------------------------------------------------
# exact definiteness
# --------------------------------------------------------------------------------------------


def _rows(M: Any) -> list[list[Fraction]]:
    """Rows of exact rationals (a private copy, modified by the eliminations)."""
    return [[to_fraction(v, "M") for v in r] for r in M]


def ldl_pivots(M: Sequence[Sequence[object]] | np.ndarray) -> list[Fraction]:
    """Pivots (the diagonal ``D``) of the ``LDL^T`` factorization of a symmetric matrix over Q.

    Symmetric Gaussian elimination without pivoting, in exact rational arithmetic. The
    elimination stops at the first zero pivot (which is then the last entry of the list).
    By Sylvester's law of inertia, ``M`` is positive definite iff the list has ``n`` entries and
    all are ``> 0``; ``M`` is negative definite iff that holds for ``-M``.

    Parameters
    ----------
    M
        Square symmetric matrix; entries are converted with :func:`to_fraction`.
    """
    a = _rows(M)
    if not is_symmetric(a):
        raise ValueError("ldl_pivots: the matrix is not (exactly) symmetric")
    pivots, _ = _ldl(a, stop_at_nonpositive=False)
    return pivots


def _ldl(a: list[list[Fraction]], *, stop_at_nonpositive: bool) -> tuple[list[Fraction], int | None]:
    """In-place symmetric elimination; returns (pivots, index of the first failing pivot)."""
    n = len(a)
    pivots: list[Fraction] = []
    for k in range(n):
        p = a[k][k]
        pivots.append(p)
        if p == 0 or (stop_at_nonpositive and p < 0):
            return pivots, k
        rk = a[k]
        for i in range(k + 1, n):
            f = a[i][k]
            if f == 0:
                continue
            f = f / p
            ri = a[i]
            for j in range(k + 1, i + 1):  # lower triangle only; mirror below
                if rk[j]:
                    ri[j] -= f * rk[j]
            for j in range(k + 1, i):
                a[j][i] = ri[j]
    return pivots, None


def _check_pd(a: list[list[Fraction]], label: str) -> tuple[bool, str]:
    if not is_symmetric(a):
        return False, f"{label} is not exactly symmetric"
    pivots, bad = _ldl(a, stop_at_nonpositive=True)
    if bad is not None:
        return False, f"LDL^T pivot {bad + 1} of {label} is {short(pivots[bad])} (not > 0)"
    return True, f"all {len(pivots)} LDL^T pivots of {label} are > 0 (smallest {short(min(pivots))})"


def _check_psd(a: list[list[Fraction]], label: str) -> tuple[bool, str]:
    """Exact PSD test: LDL^T with symmetric (diagonal) pivoting; a zero pivot needs a zero row."""
    if not is_symmetric(a):
        return False, f"{label} is not exactly symmetric"
    idx = list(range(len(a)))
    rank = 0
    while idx:
        best = max(idx, key=lambda i: a[i][i])
        p = a[best][best]
        if p < 0:
            return False, f"{label} has a negative pivot {short(p)}"
        if p == 0:
            for i in idx:
                for j in idx:
                    if a[i][j] != 0:
                        return False, (f"{label}: after {rank} pivots the remaining block has a zero "
                                       f"diagonal but the nonzero entry {short(a[i][j])}")
            break
        idx.remove(best)
        rank += 1
        rb = a[best]
        for i in idx:
            f = a[i][best]
            if f == 0:
                continue
            f = f / p
            ri = a[i]
            for j in idx:
                if rb[j]:
                    ri[j] -= f * rb[j]
    return True, f"{label} is positive semidefinite of rank {rank} (exact LDL^T with pivoting)"


def _negated(a: list[list[Fraction]]) -> list[list[Fraction]]:
    return [[-v for v in r] for r in a]


def is_positive_definite(M: Sequence[Sequence[object]] | np.ndarray) -> bool:
    """Exact test ``M = M^T > 0`` (all ``LDL^T`` pivots over Q positive)."""
    return _check_pd(_rows(M), "M")[0]


def is_negative_definite(M: Sequence[Sequence[object]] | np.ndarray) -> bool:
    """Exact test ``M = M^T < 0`` (all ``LDL^T`` pivots of ``-M`` over Q positive)."""
    return _check_pd(_negated(_rows(M)), "-M")[0]


def is_positive_semidefinite(M: Sequence[Sequence[object]] | np.ndarray) -> bool:
    """Exact test ``M = M^T >= 0`` (``LDL^T`` with symmetric pivoting over Q)."""
    return _check_psd(_rows(M), "M")[0]


def is_negative_semidefinite(M: Sequence[Sequence[object]] | np.ndarray) -> bool:
    """Exact test ``M = M^T <= 0``."""
    return _check_psd(_negated(_rows(M)), "-M")[0]


def decide(relation: str, M: FMat) -> tuple[bool, str]:
    """Whether the exact matrix ``M`` has ``relation`` (one of :data:`RELATIONS`), and why."""
    a = [list(r) for r in M.tolist()]
    if relation == PD:
        return _check_pd(a, "M")
    if relation == ND:
        return _check_pd(_negated(a), "-M")
    if relation == PSD:
        return _check_psd(a, "M")
    if relation == NSD:
        return _check_psd(_negated(a), "-M")
    if relation == ZERO:
        for i, r in enumerate(a):
            for j, v in enumerate(r):
                if v != 0:
                    return False, f"entry ({i},{j}) is {short(v)}, not 0"
        return True, "exactly zero"
    raise ValueError(f"unknown relation {relation!r}")
