"""Index calculus for sums over a symbolic number of agents ``N`` on a symbolic graph.

The sums of Xi et al. over agents and neighbours (protocol (2), the weight terms of (10)-(12),
(14), (21)) are written as ``sum_{i=1}^{N} sum_{k=1}^{N}`` of summands built from

* Kronecker deltas ``delta(i, k)``;
* *edge families*: the 0-1 adjacency ``a[i, k]`` of ``G_sigma`` (symmetric, zero diagonal,
  entries in {0, 1} so ``a^2 = a``) and the weights ``w[i, k]`` (symmetric), so that
  ``k in N_i`` is the factor ``a[i, k]``, ``(L_0)_{ik} = delta_ik sum_s a[i,s] - a[i,k]`` and
  ``(L_w)_{ik} = delta_ik sum_s a[i,s] w[i,s] - a[i,k] w[i,k]``;
* the quantity the identity is linear in: a bilinear form ``b[i, k] = x_i^T K x_k`` (any
  ``d``, any ``K``) or the agent states ``x[k]`` multiplied by noncommutative matrix symbols.

Nothing fixes ``N`` or the graph: an identity proved here holds for every ``N``, every graph
(every symmetric 0-1 adjacency) and all weights. A sum over an index collapses a delta, or
turns the factors that depend on the index into a row sum ``Sum(f[j, s], (s, 1, N))`` (a
symbolic degree); row sums are atoms of the final comparison. Two sides agree iff the
coefficient of every ``b[p, q]`` (or ``x[q]``) agrees, separately for ``p = q`` and ``p != q``.
A nonzero difference is made a counterexample by evaluating it exactly on concrete graphs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import sympy as sp

from ._outcomes import general_outcome
from ._symbolic_n import _I, _K, _P, _Q, B_FORM, N_SYM, collapse_delta

ADJ = sp.IndexedBase("a")      # 0-1 adjacency of G_sigma
WGT = sp.IndexedBase("w")      # weights w_{sigma,ik}
XV = sp.IndexedBase("x")       # agent states (linear identities, e.g. (3))
GAM = sp.IndexedBase("gamma")  # the bounds gamma_ik of (10)
_S = sp.Symbol("s", integer=True)   # the canonical dummy of row sums

SYMMETRIC = {ADJ, WGT, GAM}
ZERO_DIAGONAL = {ADJ}
IDEMPOTENT = {ADJ}

_ORDER = {_I: 0, _K: 1, _P: 2, _Q: 3, _S: 9}


def _key(s: sp.Expr) -> tuple[int, str]:
    return (_ORDER.get(s, 5), str(s))


def _canon_atom(e: sp.Expr) -> sp.Expr:
    if isinstance(e, sp.Indexed) and e.base in SYMMETRIC and len(e.indices) == 2:
        a, b = e.indices
        if a == b and e.base in ZERO_DIAGONAL:
            return sp.Integer(0)
        if _key(b) < _key(a):
            return e.base[b, a]
    return e


def _delta_kills(term: sp.Expr) -> bool:
    """``delta(i, k) a[i, k] = a[i, i] = 0`` (zero diagonal of the adjacency)."""
    factors = sp.Mul.make_args(term)
    pairs = {frozenset(f.args) for f in factors if isinstance(f, sp.KroneckerDelta)}
    for f in factors:
        base = f.base if isinstance(f, sp.Pow) else f
        if isinstance(base, sp.Indexed) and base.base in ZERO_DIAGONAL and frozenset(base.indices) in pairs:
            return True
    return False


def canon(expr: sp.Expr) -> sp.Expr:
    """Expand; symmetric families in a fixed index order; ``a[i,i] = 0``, ``delta_ik a_ik = 0``;
    ``a^n = a`` (0-1 entries)."""
    e = sp.expand(expr)
    e = e.replace(lambda z: isinstance(z, sp.Indexed), _canon_atom)
    e = e.replace(lambda z: isinstance(z, sp.Pow) and isinstance(z.base, sp.Indexed) and z.base.base in IDEMPOTENT
                  and z.exp.is_Integer and z.exp > 0, lambda z: z.base)
    e = sp.expand(e)
    return sp.Add(*[t for t in sp.Add.make_args(e) if not _delta_kills(t)])


def rowsum(f: sp.Expr, var: sp.Symbol) -> sp.Expr:
    """``sum_{var=1}^{N} f`` as an atom with the canonical dummy."""
    g = canon(f.subs(var, _S))
    return sp.Sum(g, (_S, 1, N_SYM))


def isum(expr: sp.Expr, var: sp.Symbol) -> sp.Expr:
    """Exact ``sum_{var=1}^{N} expr`` (free indices in ``1..N``), term by term.

    A delta ``delta(var, j)`` collapses the sum to ``var = j``; a term without ``var`` is
    multiplied by ``N``; otherwise the factors containing ``var`` must be family entries
    ``f[j, var]`` with a single other index ``j``: they become a row sum. Anything else
    raises ``ValueError`` (the prover then reports "undecided")."""
    out = sp.Integer(0)
    for term in sp.Add.make_args(canon(expr)):
        if var not in term.free_symbols:
            out += N_SYM * term
            continue
        factors = sp.Mul.make_args(term)
        collapsed = collapse_delta(factors, var)
        if collapsed is not None:
            out += canon(collapsed)
            continue
        dep = [g for g in factors if var in g.free_symbols]
        indep = [g for g in factors if var not in g.free_symbols]
        others: set[sp.Expr] = set()
        for g in dep:
            base = g.base if isinstance(g, sp.Pow) else g
            if not isinstance(base, sp.Indexed) or var not in base.indices:
                raise ValueError(f"cannot sum {term} over {var}")
            others |= {ix for ix in base.indices if ix != var}
        if len(others) > 1:
            raise ValueError(f"cannot sum {term} over {var}: several other indices")
        out += sp.Mul(*indep) * rowsum(sp.Mul(*dep), var)
    return canon(out)


def coefficient(terms: Sequence[tuple[sp.Expr, Sequence[sp.Symbol]]], target: sp.Expr) -> sp.Expr:
    """Coefficient of ``target`` (``b[p, q]`` or ``x[q]``) in ``sum_j sum_{vars_j} summand_j``."""
    total = sp.Integer(0)
    for summand, variables in terms:
        e = canon(sp.diff(canon(summand), target))
        for v in variables:
            e = isum(e, v)
        total += e
    return canon(total)


def _cases(expr: sp.Expr, a: sp.Symbol, b: sp.Symbol) -> dict[str, sp.Expr]:
    same = canon(expr.subs(b, a))
    diff = canon(expr.replace(lambda z: isinstance(z, sp.KroneckerDelta) and set(z.args) == {a, b},
                              lambda z: sp.Integer(0)))
    return {f"{a} = {b}": same, f"{a} != {b}": diff}


def _concrete_graphs() -> list[tuple[str, int, list[tuple[int, int]]]]:
    return [("path P_2", 2, [(1, 2)]), ("path P_3", 3, [(1, 2), (2, 3)]),
            ("complete K_3", 3, [(1, 2), (1, 3), (2, 3)]), ("star S_4", 4, [(1, 2), (1, 3), (1, 4)])]


def evaluate(expr: sp.Expr, n: int, edges: list[tuple[int, int]], pq: dict[sp.Symbol, int],
             scalars: dict[sp.Symbol, Any]) -> sp.Expr:
    """Exact value of a coefficient expression on a concrete graph with weights ``w_ik = i + k + 1``
    and bounds ``gamma_ik = 2 (i + k)``."""
    adj = {(i, k): 0 for i in range(1, n + 1) for k in range(1, n + 1)}
    for i, k in edges:
        adj[(i, k)] = adj[(k, i)] = 1
    e = expr.subs(pq).subs(N_SYM, n).subs(scalars)
    e = e.replace(lambda z: isinstance(z, sp.Sum), lambda z: z.doit())
    vals = {}
    for i in range(1, n + 1):
        for k in range(1, n + 1):
            vals[ADJ[i, k]] = adj[(i, k)]
            vals[WGT[i, k]] = i + k + 1
            vals[GAM[i, k]] = 2 * (i + k)
    e = e.subs(vals)
    return sp.nsimplify(sp.expand(e.doit()))


def prove_index_identity(lhs: Sequence[tuple[sp.Expr, Sequence[sp.Symbol]]],
                         rhs: Sequence[tuple[sp.Expr, Sequence[sp.Symbol]]], target: sp.Expr,
                         case_indices: tuple[sp.Symbol, sp.Symbol], method: str, argument: str,
                         scalars: dict[sp.Symbol, Any] | None = None,
                         nc_values: dict[sp.Symbol, Any] | None = None,
                         details: dict[str, Any] | None = None) -> Any:
    """Prove ``sum lhs = sum rhs`` for symbolic ``N`` and a symbolic graph.

    Parameters
    ----------
    lhs, rhs : sequence of (summand, summation indices)
        Each side as ``sum_j sum_{indices_j} summand_j`` (indices run over ``1..N``).
    target : sympy expression
        What both sides are linear in: ``b[p, q]`` or ``x[q]``; its coefficients are compared.
    case_indices : (a, b)
        The two indices whose equality splits the comparison (``p, q`` or ``i, q``).
    scalars, nc_values : dict, optional
        Values for the remaining symbols when a difference is evaluated on concrete graphs
        (noncommutative matrix symbols get scalar values: a ``d = p = 1`` instance).

    Returns
    -------
    Outcome
        ``proved`` (general), ``refuted`` (a concrete graph, ``N`` and index pair where the
        coefficients differ) or ``inconclusive``.
    """
    try:
        cl = coefficient(lhs, target)
        cr = coefficient(rhs, target)
    except ValueError as exc:
        return general_outcome(None, method, argument, {"error": str(exc), **(details or {})})
    a, b = case_indices
    cases = _cases(cl - cr, a, b)
    info = {"coefficient of " + str(target) + " (lhs)": str(cl), "coefficient (rhs)": str(cr),
            "difference by case": {k: str(v) for k, v in cases.items()}, **(details or {})}
    if all(v == 0 for v in cases.values()):
        return general_outcome(True, method, argument, info)
    sc = dict(scalars or {})
    sc.update(nc_values or {})
    for name, n, edges in _concrete_graphs():
        for case, v in cases.items():
            if v == 0:
                continue
            pq = {a: 1, b: 1} if "!=" not in case else {a: 1, b: 2}
            val = evaluate(v, n, edges, pq, sc)
            if val != 0:
                cex = {"graph": name, "N": n, "edges (1-based)": edges, "weights": "w_ik = i + k + 1",
                       "index case": case, "indices": {str(k): v_ for k, v_ in pq.items()},
                       "scalars": {str(k): str(v_) for k, v_ in sc.items()},
                       "coefficient difference": str(val)}
                return general_outcome(False, method, argument, info, counterexample=cex)
    return general_outcome(None, method, argument, info)


# the paper's objects, entry by entry ----------------------------------------------------------


def lap0(i: sp.Symbol, k: sp.Symbol) -> sp.Expr:
    """``(L_{sigma,0})_{ik} = delta_ik deg_i - a_ik``."""
    return sp.KroneckerDelta(i, k) * rowsum(ADJ[i, _S], _S) - ADJ[i, k]


def lapw(i: sp.Symbol, k: sp.Symbol) -> sp.Expr:
    """``(L_{sigma,w})_{ik} = delta_ik sum_s a_is w_is - a_ik w_ik``."""
    return sp.KroneckerDelta(i, k) * rowsum(ADJ[i, _S] * WGT[i, _S], _S) - ADJ[i, k] * WGT[i, k]


def lapN(i: sp.Symbol, k: sp.Symbol) -> sp.Expr:
    """``(L_N)_{ik} = delta_ik - 1/N``."""
    return sp.KroneckerDelta(i, k) - 1 / N_SYM


def qpair(i: sp.Symbol, k: sp.Symbol) -> sp.Expr:
    """``(x_k - x_i)^T K (x_k - x_i)`` through ``b[i,k] = x_i^T K x_k``."""
    b = B_FORM
    return b[k, k] + b[i, i] - b[i, k] - b[k, i]
