"""Proofs for a symbolic number of agents ``N``.

* double sums ``sum_{i,k=1}^N`` linear in the bilinear form ``b_{ik} = x_i^T Q x_k``, as in
  (14), (21) and (25): exact Kronecker-delta sums and the coefficient comparison
  (:func:`prove_double_sum_identity`, :func:`symbolic_N_outcome`);
* block algebra of ``U = [u, U~]`` (``u = 1_N / sqrt N``, Section III) with noncommutative
  symbols (:func:`nc_symbols`, :func:`nc_reduce`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import sympy as sp

from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict

N_SYM = sp.Symbol("N", integer=True, positive=True)
_I, _K, _P, _Q = sp.symbols("i k p q", integer=True)
B_FORM = sp.IndexedBase("b")


def _in_range(expr: sp.Expr, *idx: sp.Symbol) -> sp.Expr:
    """Resolve the range conditions ``1 <= p <= N`` that sympy leaves in Piecewise results."""
    reps: dict[Any, Any] = {}
    for v in idx:
        for c in (sp.Ge(N_SYM, v), sp.Le(v, N_SYM), sp.Ge(v, 1), sp.Le(1, v), sp.Gt(v, 0), sp.Lt(0, v)):
            reps[c] = sp.true
    return sp.piecewise_fold(expr).subs(reps)


def collapse_delta(factors: Sequence[sp.Expr], var: sp.Symbol) -> sp.Expr | None:
    """``sum_{var=1}^{N}`` of the product of ``factors`` when one of them is a Kronecker delta
    ``delta(var, j)`` with ``j`` another index: the other factors at ``var = j`` (the free indices
    range over ``1..N``). ``None`` when there is no such delta."""
    for f in factors:
        if isinstance(f, sp.KroneckerDelta) and var in f.free_symbols:
            other = f.args[1] if f.args[0] == var else f.args[0]
            if other != var:
                return sp.Mul(*[g for g in factors if g is not f]).subs(var, other)
    return None


def delta_sum(expr: sp.Expr, var: sp.Symbol) -> sp.Expr:
    """Exact ``sum_{var=1}^{N}`` of a polynomial in Kronecker deltas (free indices in ``1..N``).

    Term by term: a factor ``delta(var, j)`` (``j`` another index) collapses the sum to the
    term at ``var = j``; a term without ``var`` is multiplied by ``N``. A term in which ``var``
    occurs outside the deltas cannot be summed here (``ValueError``).
    """
    out = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr)):
        if var not in term.free_symbols:
            out += N_SYM * term
            continue
        collapsed = collapse_delta(sp.Mul.make_args(term), var)
        if collapsed is None:
            raise ValueError(f"cannot sum {term} over {var}")
        out += collapsed
    return sp.expand(out)


def double_sum_coefficient(terms: Sequence[tuple[sp.Expr, Sequence[tuple]]]) -> sp.Expr:
    """Coefficient of ``b[p, q]`` in ``sum_j Sum(summand_j, *limits_j)`` for symbolic ``N``.

    The sums are linear in the bilinear form ``b``; differentiating under the sum turns
    ``b[i, k]`` into ``delta(i, p) delta(k, q)``, and the delta sums are evaluated exactly by
    :func:`delta_sum` (every limit must be ``(var, 1, N)``).
    """
    total = sp.Integer(0)
    for summand, limits in terms:
        e = sp.expand(sp.diff(summand, B_FORM[_P, _Q]))
        for var, lo, hi in limits:
            if lo != 1 or hi != N_SYM:
                raise ValueError("double_sum_coefficient: limits must be 1..N")
            e = delta_sum(e, var)
        total += e
    return sp.expand(total)


def _coefficient_cases(expr: sp.Expr) -> dict[str, sp.Expr]:
    """The two cases of an expression in ``delta(p, q)``: ``p = q`` and ``p != q``."""
    same = sp.simplify(expr.subs(_Q, _P))
    diff = sp.simplify(expr.replace(lambda e: isinstance(e, sp.KroneckerDelta) and set(e.args) == {_P, _Q},
                                    lambda e: sp.Integer(0)))
    return {"p = q": same, "p != q": diff}


def prove_double_sum_identity(lhs: Sequence[tuple[sp.Expr, Sequence[tuple]]],
                              rhs: Sequence[tuple[sp.Expr, Sequence[tuple]]],
                              concrete_N: Sequence[int] = (2, 3, 4)) -> dict[str, Any]:
    """Prove a double-sum identity for a symbolic number of agents ``N``.

    Both sides are sums ``sum_{i,k=1}^{N}`` of expressions linear in the bilinear form
    ``b[i, k] = x_i^T Q x_k`` (as in (14), (21), (25)); they are equal for all states iff the
    coefficient of every ``b[p, q]`` agrees, separately for ``p = q`` and ``p != q``.

    Parameters
    ----------
    lhs, rhs : sequence of (summand, limits)
        Each side as a sum of ``Sum(summand, *limits)`` with limits ``(var, 1, N)``.
    concrete_N : sequence of int
        Values of ``N`` tried to produce a witness when the identity is false.

    Returns
    -------
    dict
        ``ok`` (True / False / None = could not decide), the coefficient functions, and a
        ``witness`` ``{N, p, q, coefficient_difference}`` when false.
    """
    try:
        cl = double_sum_coefficient(lhs)
        cr = double_sum_coefficient(rhs)
    except ValueError as exc:
        return {"ok": None, "error": str(exc)}
    cases = _coefficient_cases(cl - cr)
    out: dict[str, Any] = {"coefficient_lhs": str(cl), "coefficient_rhs": str(cr),
                           "difference": {k: str(v) for k, v in cases.items()}}
    if all(v == 0 for v in cases.values()):
        out["ok"] = True
        return out
    if any(v.free_symbols - {N_SYM} for v in cases.values()):
        out["ok"] = None
        return out
    out["ok"] = False
    for n in concrete_N:
        for name, v in cases.items():
            val = sp.nsimplify(v.subs(N_SYM, n))
            if val != 0:
                pq = (1, 1) if name == "p = q" else (1, 2)
                out["witness"] = {"N": n, "p": pq[0], "q": pq[1], "coefficient_difference": str(val)}
                return out
    return out


def symbolic_N_outcome(lhs: Sequence[tuple[sp.Expr, Sequence[tuple]]], rhs: Sequence[tuple[sp.Expr, Sequence[tuple]]],
                       method: str, scope: str, details: dict[str, Any] | None = None) -> Outcome:
    """Outcome of :func:`prove_double_sum_identity`: proved / refuted (with witness) /
    inconclusive (sympy left a Piecewise or an unevaluated Sum)."""
    res = prove_double_sum_identity(lhs, rhs)
    ok = res["ok"]
    verdict = Verdict.PROVED if ok is True else (Verdict.REFUTED if ok is False else Verdict.INCONCLUSIVE)
    cex = None
    if ok is False:
        cex = {"reason": "coefficients of b[p,q] differ", **{k: res[k] for k in res if k != "ok"}}
    ev = Evidence(method=method, cases=1, failures=0 if ok is not False else 1, tolerance=0.0,
                  counterexample=cex, details={"scope": scope, **res, **(details or {})})
    summary = {True: f"proved for symbolic N ({scope})", False: "coefficients differ: identity false",
               None: "sympy could not decide the coefficient comparison"}[ok]
    return Outcome(verdict, ev, summary, scope=Scope.GENERAL if ok is not None else None)


def quad_pair(i: sp.Expr, k: sp.Expr) -> sp.Expr:
    """``(x_k - x_i)^T Q (x_k - x_i)`` written through the bilinear form ``b[i,k] = x_i^T Q x_k``."""
    b = B_FORM
    return b[k, k] + b[i, i] - b[i, k] - b[k, i]


def nc_symbols() -> dict[str, sp.Symbol]:
    """Noncommutative symbols for the blocks of ``U = [u, U~]`` (``u = 1_N / sqrt N``) and
    their transposes, plus a generic matrix ``M`` (e.g. ``L_w``) and its transpose."""
    names = {"u": "u", "ut": "u^T", "W": "Ut", "Wt": "Ut^T", "M": "M"}
    return {k: sp.Symbol(v, commutative=False) for k, v in names.items()}


def nc_reduce(expr: sp.Expr, rel: dict[sp.Expr, sp.Expr], rounds: int = 6) -> sp.Expr:
    """Expand and rewrite with the relations ``rel`` (e.g. ``u^T u -> 1``) until stable."""
    e = sp.expand(expr)
    for _ in range(rounds):
        e2 = sp.expand(e.subs(rel))
        if e2 == e:
            break
        e = e2
    return e


DELTA_METHOD = "sympy: coefficient of every b[p,q], Kronecker-delta sums evaluated exactly"
"""The method of the symbolic-N identities decided coefficient by coefficient."""


def eq14_symbolic_N(coef: sp.Expr = 1 / N_SYM) -> Outcome:
    """(14) for symbolic ``N``, written with ``b_ik = x_i^T Q x_k`` (any ``d``, any ``Q``):
    ``(1/N) sum_{i,k} (b_kk + b_ii - b_ik - b_ki) = 2 sum_{i,k} (delta_ik - coef) b_ik``;
    the paper's statement is ``coef = 1/N`` (a test passes ``1/(N-1)``)."""
    i, k = _I, _K
    lhs = [(quad_pair(i, k) / N_SYM, [(i, 1, N_SYM), (k, 1, N_SYM)])]
    rhs = [(2 * (sp.KroneckerDelta(i, k) - coef) * B_FORM[i, k], [(i, 1, N_SYM), (k, 1, N_SYM)])]
    return symbolic_N_outcome(lhs, rhs, DELTA_METHOD,
                              "symbolic N and d, b_ik = x_i^T Q x_k")
