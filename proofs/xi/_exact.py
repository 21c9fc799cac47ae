"""Exact decision procedures on sympy expressions and matrices.

* exact zero tests for polynomials and rational functions with algebraic coefficients
  (:func:`is_zero`, :func:`residual`), with a concrete rational substitution exposing a
  nonzero residual (:func:`witness`);
* exact definiteness of symmetric rational matrices by principal minors
  (:func:`is_psd_exact`, :func:`is_pd_exact`, :func:`is_nd_exact`), as needed for the LMIs
  of Corollaries 1 and 2 and the hypotheses ``R <= eps I``, ``lambda_max(B B^T) <= 1``.

Nothing here is numeric: every answer is decided in exact arithmetic.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import sympy as sp
from sympy.polys.rings import ring as sp_ring


def exact_str(M: sp.MatrixBase) -> list[list[str]]:
    """Exact entries of a sympy matrix as strings (nested lists)."""
    return [[str(v) for v in M.row(i)] for i in range(M.rows)]


_XMP = sp.Symbol("_zeta_mp")


def _number_is_zero(c: sp.Expr) -> bool:
    c = sp.expand(c)
    if c == 0:
        return True
    c2 = sp.expand(sp.radsimp(c))
    if c2 == 0:
        return True
    if not c2.is_number:
        return False
    # exact: the minimal polynomial of an algebraic number is x iff the number is 0
    return sp.minimal_polynomial(c2, _XMP) == _XMP


def _has_irrational(expr: sp.Expr) -> bool:
    """Whether ``expr`` contains a non-rational number (e.g. ``sqrt(2)``, ``pi``) or a function."""
    for a in sp.preorder_traversal(expr):
        if isinstance(a, sp.Pow) and a.base.is_number and not a.exp.is_Integer:
            return True
        if isinstance(a, (sp.Function, sp.NumberSymbol)) or (a.is_Number and not a.is_Rational):
            return True
    return False


def is_zero(expr: sp.Expr) -> bool:
    """Exact zero test for polynomials / rational functions with algebraic coefficients.

    Parameters
    ----------
    expr : sympy expression
        Typically ``lhs - rhs`` of an identity of the paper (e.g. eq. (12)).

    Returns
    -------
    bool
        ``True`` iff ``expr`` is identically zero. Rational polynomials are reduced in the
        polynomial ring ``QQ[gens]``; otherwise the expression is expanded and, if needed,
        each coefficient (an algebraic number) is tested through its minimal polynomial.
        Never numeric.
    """
    expr = sp.sympify(expr)
    if expr == 0:
        return True
    if expr.free_symbols and not _has_irrational(expr):
        # rational coefficients: exact arithmetic in the polynomial ring QQ[gens] (fast path)
        gens = sorted(expr.free_symbols, key=str)
        try:
            ring_, *_g = sp_ring(gens, sp.QQ)
            return ring_.from_expr(expr) == 0
        except (ValueError, sp.polys.polyerrors.CoercionFailed):
            pass  # not a polynomial (e.g. a rational function): general path below
    e = sp.expand(expr)
    if e == 0:
        return True
    if e.is_number:
        return _number_is_zero(e)
    num = sp.numer(sp.together(e))
    num = sp.expand(num)
    if num == 0:
        return True
    gens = sorted(num.free_symbols, key=str)
    try:
        poly = sp.Poly(num, *gens)
    except sp.PolynomialError:
        return sp.simplify(e) == 0
    return all(_number_is_zero(c) for c in poly.coeffs())


def residual(lhs: Any, rhs: Any) -> list[tuple[Any, sp.Expr]]:
    """The nonzero entries of ``lhs - rhs`` (scalars or matrices): ``[(index, expr), ...]``."""
    if isinstance(lhs, sp.MatrixBase) or isinstance(rhs, sp.MatrixBase):
        D = sp.Matrix(lhs) - sp.Matrix(rhs)
        out = []
        for i in range(D.rows):
            for j in range(D.cols):
                if not is_zero(D[i, j]):
                    out.append(((i, j), D[i, j]))
        return out
    d = sp.sympify(lhs) - sp.sympify(rhs)
    return [] if is_zero(d) else [((), d)]


def witness(expr: sp.Expr, seed: int = 7) -> dict[str, Any]:
    """A concrete substitution (small integers) at which a nonzero residual is nonzero."""
    syms = sorted(expr.free_symbols, key=str)
    if not syms:
        return {"substitution": {}, "value": str(sp.nsimplify(expr)), "value_float": float(sp.N(expr))}
    rng = np.random.default_rng(seed)
    for _ in range(50):
        sub = {s: sp.Integer(int(v)) for s, v in zip(syms, rng.integers(1, 6, size=len(syms)))}
        try:
            val = sp.expand(expr.subs(sub))
            if not (val.is_number and val.is_finite) or _number_is_zero(val):
                continue
        except (ZeroDivisionError, ValueError, sp.polys.polyerrors.NotAlgebraic):
            continue
        return {"substitution": {str(k): int(v) for k, v in sub.items()}, "value": str(sp.nsimplify(val)),
                "value_float": float(sp.N(val))}
    return {"substitution": None, "value": str(expr)[:400]}


def is_psd_exact(M: sp.Matrix) -> bool:
    """Exact PSD test of a symmetric rational matrix: every principal minor is ``>= 0``."""
    n = M.rows
    for r in range(1, n + 1):
        for S in itertools.combinations(range(n), r):
            if M.extract(list(S), list(S)).det() < 0:
                return False
    return True


def is_pd_exact(M: sp.Matrix) -> bool:
    """Exact PD test (Sylvester): every leading principal minor is ``> 0``."""
    return all(M[:r, :r].det() > 0 for r in range(1, M.rows + 1))


def is_nd_exact(M: sp.Matrix) -> bool:
    return is_pd_exact(-M)
