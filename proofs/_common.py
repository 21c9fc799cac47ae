"""Shared helpers of the proof ledger (``proofs`` package).

Everything that more than one proof module needs lives here, once:

* verdict plumbing (:func:`combine`, :func:`identity_outcome`, :func:`numeric_outcome`);
* exact zero tests for sympy expressions with algebraic coefficients (:func:`is_zero`);
* the symbolic-``N`` prover for double-sum identities that are linear in a bilinear form
  ``b_{ik} = x_i^T Q x_k`` (:func:`prove_double_sum_identity`);
* exact orthonormal eigenbases ``U = [1/sqrt(N), U~]`` of 0-1 Laplacians, Section III of
  Xi et al. (:class:`ExactBasis`, :func:`exact_basis`, :func:`graph_families`);
* the symbolic multiagent model (1)/(22) with protocol (2) and the Lyapunov function (10)
  (:class:`AdaptiveSetup`), used for (11)-(13), the V-expression after (13), (23)-(26) and
  the suite's alternative argument ``T1.repair`` / ``T2.repair``;
* the closed-form two-agent integrator example (:func:`integrator_pair`), used to refute
  (16) and to compute J* as a function of gamma;
* numeric generators (stabilizable pairs, Riccati solutions, instances built to satisfy the
  Riccati inequalities of Theorems 1-2 exactly);
* the lemma checks shared by Corollaries 1 and 2 (Schur complements, the epsilon bounds and
  the false step ``R <= eps I => R B B^T R <= eps^2 B B^T``).

No function here returns a literal verdict: verdicts are computed from the checks.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Iterable, Sequence

import numpy as np
import scipy.linalg as sla
import sympy as sp
from sympy.matrices import kronecker_product
from sympy.polys.rings import ring as sp_ring

from gpc_verify.design import theorem1_lhs, theorem2_lhs, xi_hat, xi_tilde  # residual helpers (one home)
from gpc_verify.verdict import Evidence, Outcome, Scope, Verdict, conjoin, verdict_from_counts

# ======================================================================================
# verdict plumbing
# ======================================================================================

_RANK = {Verdict.REFUTED: 0, Verdict.INCONCLUSIVE: 1, Verdict.HOLDS: 2, Verdict.PROVED: 3}


def combine(*verdicts: Verdict) -> Verdict:
    """The verdict of a conjunction of checks: the weakest one.

    ``refuted`` if any part is refuted, else ``inconclusive`` if any part is, else
    ``holds`` if any part is only numeric, else ``proved``.
    """
    if not verdicts:
        return Verdict.INCONCLUSIVE
    return min(verdicts, key=lambda v: _RANK[v])


def exact_str(M: sp.MatrixBase) -> list[list[str]]:
    """Exact entries of a sympy matrix as strings (nested lists)."""
    return [[str(v) for v in M.row(i)] for i in range(M.rows)]


# ======================================================================================
# exact zero tests
# ======================================================================================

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


def _witness(expr: sp.Expr, seed: int = 7) -> dict[str, Any]:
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


@dataclass
class IdentityCase:
    """One instance of an identity: ``lhs == rhs`` under the stated scope ``label``."""

    label: str
    lhs: Any
    rhs: Any


def check_identity_cases(cases: Iterable[IdentityCase]) -> tuple[int, list[dict[str, Any]], list[dict[str, Any]]]:
    """Check every case exactly. Returns (number of cases, failures, undecided).

    A case fails only if its residual is nonzero *and* a concrete rational substitution
    makes it exactly nonzero (the witness); a residual the zero test could not reduce but
    no witness exposes is ``undecided``.
    """
    n = 0
    failures: list[dict[str, Any]] = []
    undecided: list[dict[str, Any]] = []
    for c in cases:
        n += 1
        bad = residual(c.lhs, c.rhs)
        if bad:
            idx, expr = bad[0]
            rec = {"case": c.label, "entry": list(idx) if idx else None,
                   "residual": str(expr)[:600], "witness": _witness(expr), "nonzero_entries": len(bad)}
            (failures if rec["witness"]["substitution"] is not None else undecided).append(rec)
    return n, failures, undecided


def identity_outcome(cases: Iterable[IdentityCase], method: str, scope: str,
                     details: dict[str, Any] | None = None) -> Outcome:
    """Verdict of an identity checked exactly on a list of instances.

    Parameters
    ----------
    cases : iterable of IdentityCase
        Instances ``lhs == rhs`` (scalars or matrices), e.g. (14) for ``N = 2..7``.
    method : str
        How the instances were built / compared (goes to ``Evidence.method``).
    scope : str
        What the instances cover (``N``, ``d``, graphs), stated in the evidence and summary.
    details : dict, optional
        Extra evidence.

    Returns
    -------
    Outcome
        ``proved`` iff every residual is exactly 0; ``refuted`` if some residual is nonzero
        at a concrete rational substitution (the counterexample); ``inconclusive`` if there
        are no cases or a residual could be neither reduced to 0 nor exposed by a witness.
    """
    cases = list(cases)
    labels = [c.label for c in cases]
    n, failures, undecided = check_identity_cases(cases)
    if failures:
        verdict = Verdict.REFUTED
    elif n == 0 or undecided:
        verdict = Verdict.INCONCLUSIVE
    else:
        verdict = Verdict.PROVED
    ev = Evidence(method=method, cases=n, failures=len(failures), tolerance=0.0,
                  counterexample=failures[0] if failures else None,
                  details={"scope": scope, "case_labels": labels, **(details or {}),
                           **({"undecided": undecided} if undecided else {})})
    if failures:
        summary = f"{len(failures)} of {n} case(s) have a nonzero residual (first: {failures[0]['case']})"
    elif undecided:
        summary = f"{len(undecided)} of {n} case(s) undecided by the exact zero test"
    else:
        summary = f"exact on {n} case(s): {scope}"
    return Outcome(verdict, ev, summary, scope=Scope.INSTANCES, instances=labels)


def numeric_outcome(cases: int, failures: list[dict[str, Any]], tolerance: float, method: str,
                    seed: int | None, details: dict[str, Any] | None = None, inaccurate: int = 0,
                    what: str = "") -> Outcome:
    """A numeric verdict from case counts, with the tolerance always stated.

    Parameters
    ----------
    cases : int
        Number of numeric cases actually checked.
    failures : list of dict
        One reproducible record per failing case (the first becomes the counterexample).
    tolerance : float
        The tolerance used for the comparison (stated in ``Evidence.tolerance``).
    method, seed, details, inaccurate, what
        Evidence fields; ``inaccurate`` cases make the verdict inconclusive.

    Returns
    -------
    Outcome
        ``verdict_from_counts(cases, len(failures), inaccurate)``.
    """
    v = verdict_from_counts(cases, len(failures), inaccurate)
    ev = Evidence(method=method, cases=cases, failures=len(failures), tolerance=tolerance, seed=seed,
                  counterexample=failures[0] if failures else None,
                  details={**(details or {}), "inaccurate": inaccurate})
    if failures:
        summary = f"{len(failures)} of {cases} numeric case(s) violate {what or 'the claim'} (tol {tolerance:g})"
    else:
        summary = f"{what or 'claim'}: {cases} numeric case(s), none failed (tol {tolerance:g})"
    return Outcome(v, ev, summary)


def merge_outcomes(parts: dict[str, Outcome], method: str, summary_prefix: str = "",
                   extra: dict[str, Any] | None = None, corroboration: Sequence[str] = (),
                   optional: Sequence[str] = ()) -> Outcome:
    """Combine named sub-outcomes (conjunction, :func:`gpc_verify.verdict.conjoin`): the verdict
    and scope of the weakest required part; every part's evidence under ``details.parts``.

    Parts named in ``corroboration`` are cross-checks of a part that is already exact (numeric
    corroboration, or exact instances of an identity proved in general): they do not lower the
    verdict, and a refuted cross-check of a proved part is a contradiction (``inconclusive``).
    Parts named in ``optional`` are reported only.
    """
    return conjoin(parts, method, optional=optional, cross_checks=corroboration,
                   summary_prefix=summary_prefix, extra=extra)


def general_outcome(ok: bool | None, method: str, argument: str, details: dict[str, Any] | None = None,
                    counterexample: dict[str, Any] | None = None, summary: str = "") -> Outcome:
    """Outcome of a general (symbolic in everything the claim quantifies over) proof attempt.

    ``ok=True``: ``proved`` with scope ``general``; ``ok=False`` (a nonzero residual made
    concrete by ``counterexample``): ``refuted``; ``ok=None``: ``inconclusive`` (the prover could
    not decide).
    """
    if ok is False and counterexample is None:
        ok = None
    verdict = {True: Verdict.PROVED, False: Verdict.REFUTED, None: Verdict.INCONCLUSIVE}[ok]
    # a general proof is not a count of cases: ``cases`` stays None (instances are counted elsewhere)
    ev = Evidence(method=method, cases=None, failures=int(ok is False), tolerance=0.0, counterexample=counterexample,
                  details={"argument": argument, **(details or {})})
    text = summary or {True: f"proved in general: {argument}", False: "general prover: identity false",
                       None: "general prover could not decide"}[ok]
    return Outcome(verdict, ev, text, scope=Scope.GENERAL if ok is not None else None)


def rescope_general(out: Outcome, argument: str) -> Outcome:
    """An exact check whose cases are themselves symbolic in everything the claim quantifies
    over (noncommutative blocks for every ``N``, abstract scalars): scope ``general``."""
    if out.verdict == Verdict.INCONCLUSIVE:
        return out
    out.evidence.details["general because"] = argument
    return Outcome(out.verdict, out.evidence, out.summary, scope=Scope.GENERAL)


def general_with_instances(general: Outcome, instances: Outcome | None, method: str,
                           extra: dict[str, Any] | None = None) -> Outcome:
    """A general proof with its exact instance checks kept as cross-checks.

    ``proved`` (general) when the general proof succeeds and no instance contradicts it (an
    instance that does is a prover bug: ``inconclusive``); ``refuted`` when the general prover
    exhibits a counterexample; when the general prover cannot decide, the instances decide
    ("proved on k instances" at best), and the evidence says so.
    """
    if instances is None:
        return general
    parts = {"general": general, "instances": instances}
    if general.verdict == Verdict.INCONCLUSIVE:
        return conjoin(parts, method, optional=("general",),
                       extra={"general prover": "undecided; the verdict rests on the instances", **(extra or {})})
    return conjoin(parts, method, cross_checks=("instances",), extra=extra)


# ======================================================================================
# symbolic N: double sums linear in a bilinear form b_{ik}
# ======================================================================================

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
        factors = sp.Mul.make_args(term)
        hit = None
        for f in factors:
            if isinstance(f, sp.KroneckerDelta) and var in f.free_symbols:
                other = f.args[1] if f.args[0] == var else f.args[0]
                if other != var:
                    hit = (f, other)
                    break
        if hit is None:
            raise ValueError(f"cannot sum {term} over {var}")
        f, other = hit
        rest = sp.Mul(*[g for g in factors if g is not f])
        out += rest.subs(var, other)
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


# ======================================================================================
# symbolic N: block algebra of U = [u, U~] with noncommutative symbols
# ======================================================================================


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


# ======================================================================================
# graphs and exact eigenbases
# ======================================================================================

Edge = tuple[int, int]


def edges_complete(n: int) -> list[Edge]:
    return [(i, k) for i in range(n) for k in range(i + 1, n)]


def edges_star(n: int) -> list[Edge]:
    return [(0, i) for i in range(1, n)]


def edges_path(n: int) -> list[Edge]:
    return [(i, i + 1) for i in range(n - 1)]


def edges_cycle(n: int) -> list[Edge]:
    return sorted({tuple(sorted((i, (i + 1) % n))) for i in range(n)})  # type: ignore[misc]


def edges_wheel(n: int) -> list[Edge]:
    rim = {(min(1 + i, 1 + (i + 1) % (n - 1)), max(1 + i, 1 + (i + 1) % (n - 1))) for i in range(n - 1)}
    return sorted(set(edges_star(n)) | rim)


def edges_bipartite(n: int) -> list[Edge]:
    a = n // 2
    return [(i, k) for i in range(a) for k in range(a, n)]


# graphs whose spectra need cubic (casus irreducibilis) radicals: no exact basis here
CUBIC_EXCLUDED = {"cycle C_7", "path P_7"}
# graphs with irrational spectra (quadratic surds): exact, but slower; ci keeps two of them
IRRATIONAL_CI = {"path P_4", "cycle C_5"}


def graph_families(n: int, profile: str = "ci", rational_only: bool = False) -> list[tuple[str, list[Edge]]]:
    """Connected test graphs on ``n`` nodes: complete, star, path, cycle, wheel, complete
    bipartite (several have repeated Laplacian eigenvalues). Graphs needing cubic radicals
    (``C_7``, ``P_7``) are excluded; in the ``ci`` profile the slower quadratic-surd spectra
    are limited to ``P_4`` and ``C_5``. ``rational_only`` keeps the graphs with rational
    Laplacian spectra (cheap normalized bases)."""
    fams: list[tuple[str, list[Edge]]] = [(f"complete K_{n}", edges_complete(n))]
    if n >= 3:
        fams.append((f"star S_{n}", edges_star(n)))
    if n >= 4:
        fams.append((f"path P_{n}", edges_path(n)))
        fams.append((f"cycle C_{n}", edges_cycle(n)))
        fams.append((f"wheel W_{n}", edges_wheel(n)))
        fams.append((f"complete bipartite K_{{{n // 2},{n - n // 2}}}", edges_bipartite(n)))
    elif n == 3:
        fams.append(("path P_3", edges_path(3)))
    out = []
    seen: set[tuple[Edge, ...]] = set()
    for name, e in fams:
        key = tuple(sorted(e))
        if key in seen or name in CUBIC_EXCLUDED:
            continue
        seen.add(key)
        out.append((name, e))
    if rational_only:
        out = [(nm, e) for nm, e in out if exact_basis(n, tuple(e), nm).rational_spectrum]
    elif profile == "ci":
        out = [(nm, e) for nm, e in out
               if nm in IRRATIONAL_CI or exact_basis(n, tuple(e), nm).rational_spectrum]
    return out


def laplacian_exact(n: int, edges: Sequence[Edge], weights: Sequence[sp.Expr] | None = None) -> sp.Matrix:
    """The 0-1 Laplacian ``L_{sigma,0}`` (or weighted ``L_{sigma,w}``) of Section II.A, exact."""
    L = sp.zeros(n, n)
    ws = [sp.Integer(1)] * len(edges) if weights is None else list(weights)
    for (i, k), w in zip(edges, ws):
        L[i, k] -= w
        L[k, i] -= w
        L[i, i] += w
        L[k, k] += w
    return L


def L_N(n: int) -> sp.Matrix:
    """``L_N = I_N - (1/N) 1 1^T`` (the paper's Laplacian of the complete graph with weights 1/N)."""
    return sp.eye(n) - sp.ones(n, n) / n


def _clean(z: sp.Expr) -> sp.Expr:
    return sp.expand(sp.radsimp(z))


@dataclass(frozen=True)
class ExactBasis:
    """An exact orthonormal eigenbasis ``U = [1/sqrt(N), U~]`` of a 0-1 Laplacian ``L_0``.

    Stored as ``U = V diag(nsq)^{-1/2}``: the columns ``v_k`` of ``V`` are exactly orthogonal
    eigenvectors (Gram-Schmidt inside each eigenspace, without normalization), ``v_1 = 1``,
    ``nsq[k] = v_k^T v_k``. Products of ``U`` with itself are then computed exactly in the
    field of the eigenvalues, without nested radicals.
    """

    name: str
    n: int
    edges: tuple[Edge, ...]
    L0: sp.Matrix
    V: sp.Matrix
    nsq: tuple[sp.Expr, ...]
    lams: tuple[sp.Expr, ...]
    rational_spectrum: bool

    def U(self) -> sp.Matrix:
        """The normalized orthonormal matrix ``U`` (cheap only for rational spectra)."""
        cols = [self.V[:, k] / sp.sqrt(self.nsq[k]) for k in range(self.n)]
        return sp.Matrix.hstack(*cols).applyfunc(_clean)

    def Ut(self) -> sp.Matrix:
        """``U~`` (columns 2..N of ``U``)."""
        return self.U()[:, 1:]

    def UtUtT(self) -> sp.Matrix:
        """``U~ U~^T = sum_{k>=2} v_k v_k^T / nsq_k``, exactly."""
        P = sp.zeros(self.n, self.n)
        for k in range(1, self.n):
            P += self.V[:, k] * self.V[:, k].T / self.nsq[k]
        return P.applyfunc(_clean)


_BASIS_CACHE: dict[tuple[int, tuple[Edge, ...]], ExactBasis] = {}


def exact_basis(n: int, edges: tuple[Edge, ...], name: str = "") -> ExactBasis:
    """Exact orthonormal eigenbasis ``U = [1_N/sqrt(N), U~]`` of the 0-1 Laplacian (Section III).

    Parameters
    ----------
    n : int
        Number of agents ``N``.
    edges : tuple of (i, k)
        0-based undirected edges of a connected graph.
    name : str
        Label used in evidence.

    Returns
    -------
    ExactBasis
        Cached per process. Eigenspaces of repeated eigenvalues are orthogonalized exactly
        (Gram-Schmidt without normalization); raises ``ValueError`` if the graph is not
        connected (the zero eigenvalue must be simple, Section II.A).
    """
    key = (n, tuple(sorted(edges)))
    if key in _BASIS_CACHE:
        return _BASIS_CACHE[key]
    L = laplacian_exact(n, edges)
    cols = [sp.ones(n, 1)]
    nsq: list[sp.Expr] = [sp.Integer(n)]
    lams: list[sp.Expr] = [sp.Integer(0)]
    for lam, mult, vecs in sorted(L.eigenvects(), key=lambda t: float(t[0])):
        if lam == 0:
            if mult != 1:
                raise ValueError(f"graph {name or edges} is not connected")
            continue
        lam = _clean(lam)
        done: list[tuple[sp.Matrix, sp.Expr]] = []
        for v in vecs:
            v = sp.Matrix(v).applyfunc(_clean)
            for w, ws in done:
                c = sp.radsimp((w.T * v)[0] / ws)
                v = (v - c * w).applyfunc(_clean)
            done.append((v, _clean((v.T * v)[0])))
        for v, vs in done:
            cols.append(v)
            nsq.append(vs)
            lams.append(lam)
    rational = all(l.is_Rational for l in lams)
    B = ExactBasis(name or f"graph{key[1]}", n, key[1], L, sp.Matrix.hstack(*cols), tuple(nsq), tuple(lams), rational)
    _BASIS_CACHE[key] = B
    return B


# ======================================================================================
# symbolic matrices and the adaptive multiagent model
# ======================================================================================


def sym_matrix(name: str, r: int, c: int) -> sp.Matrix:
    """A matrix of independent real symbols ``name_ij``."""
    return sp.Matrix(r, c, lambda i, j: sp.Symbol(f"{name}_{i + 1}{j + 1}", real=True))


def sym_symmetric(name: str, d: int) -> sp.Matrix:
    """A symmetric matrix of real symbols."""
    return sp.Matrix(d, d, lambda i, j: sp.Symbol(f"{name}_{min(i, j) + 1}{max(i, j) + 1}", real=True))


def kron(A: sp.MatrixBase, B: sp.MatrixBase) -> sp.Matrix:
    return sp.Matrix(kronecker_product(sp.Matrix(A), sp.Matrix(B)))


def block_vec(blocks: Sequence[sp.Matrix]) -> sp.Matrix:
    return sp.Matrix.vstack(*blocks)


def scalar(M: sp.MatrixBase) -> sp.Expr:
    """The single entry of a 1 x 1 matrix."""
    assert M.shape == (1, 1), M.shape
    return M[0, 0]


@dataclass
class AdaptiveSetup:
    """The multiagent system (1) (or (22) with ``nonlinear=True``) under protocol (2) on one
    graph ``G_sigma`` (a switching interval), with symbolic states, weights and gains.

    ``w[(i, k)]`` (``i < k``) is the weight of the pair, practical if ``(i, k)`` is an edge,
    virtual otherwise (Section II.B); ``w_ik = w_ki``. ``gam[(i, k)]`` is the bound ``gamma_ik``.
    """

    basis: ExactBasis
    d: int
    p: int
    x: list[sp.Matrix]
    w: dict[Edge, sp.Symbol]
    gam: dict[Edge, sp.Symbol]
    gamma: sp.Symbol
    A: sp.Matrix
    B: sp.Matrix
    R: sp.Matrix
    Ku: sp.Matrix
    Kw: sp.Matrix
    f: list[sp.Matrix] | None = None
    _U: sp.Matrix | None = field(default=None, repr=False)

    @property
    def n(self) -> int:
        return self.basis.n

    @property
    def edges(self) -> tuple[Edge, ...]:
        return self.basis.edges

    @property
    def X(self) -> sp.Matrix:
        return block_vec(self.x)

    @property
    def U(self) -> sp.Matrix:
        if self._U is None:
            self._U = self.basis.U()
        return self._U

    @property
    def Ut(self) -> sp.Matrix:
        return self.U[:, 1:]

    def pair(self, i: int, k: int) -> Edge:
        return (min(i, k), max(i, k))

    def neighbors(self, i: int) -> list[int]:
        return [k for k in range(self.n) if k != i and self.pair(i, k) in self.edges]

    def l(self, i: int, k: int) -> int:
        """Entry ``l_{sigma,ik}`` of the 0-1 Laplacian (``-1`` for neighbours)."""
        return -1 if self.pair(i, k) in self.edges else 0

    def Lw(self) -> sp.Matrix:
        return laplacian_exact(self.n, self.edges, [self.w[e] for e in self.edges])

    def L0(self) -> sp.Matrix:
        return self.basis.L0

    def F(self) -> sp.Matrix:
        assert self.f is not None
        return block_vec(self.f)

    def u_input(self, i: int) -> sp.Matrix:
        """Protocol (2): ``u_i = K_u sum_{k in N_i} w_ik (x_k - x_i)``."""
        s = sp.zeros(self.d, 1)
        for k in self.neighbors(i):
            s += self.w[self.pair(i, k)] * (self.x[k] - self.x[i])
        return self.Ku * s

    def xdot_agents(self) -> sp.Matrix:
        """Agent by agent: (1) ``A x_i + B u_i`` (plus ``f(x_i)`` for (22))."""
        blocks = []
        for i in range(self.n):
            v = self.A * self.x[i] + self.B * self.u_input(i)
            if self.f is not None:
                v += self.f[i]
            blocks.append(v)
        return block_vec(blocks)

    def xdot_compact(self) -> sp.Matrix:
        """(3): ``(I_N (x) A - L_w (x) B K_u) x`` (plus ``F(x)`` for (22))."""
        M = kron(sp.eye(self.n), self.A) - kron(self.Lw(), self.B * self.Ku)
        v = M * self.X
        if self.f is not None:
            v += self.F()
        return v

    def wdot(self, i: int, k: int) -> sp.Expr:
        """(2): ``w_ik' = (x_k - x_i)^T K_w (x_k - x_i)`` (practical and virtual pairs)."""
        e = self.x[k] - self.x[i]
        return scalar(e.T * self.Kw * e)

    def xtilde(self) -> list[sp.Matrix]:
        """``x~_i = ((U e_i)^T (x) I_d) x``, i = 1..N."""
        Xt = kron(self.U.T, sp.eye(self.d)) * self.X
        return [Xt[j * self.d:(j + 1) * self.d, :] for j in range(self.n)]

    def zeta(self) -> sp.Matrix:
        """``zeta = [x~_2; ...; x~_N] = (U~^T (x) I_d) x``."""
        return kron(self.Ut.T, sp.eye(self.d)) * self.X

    def V_terms(self) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        """The three terms of the Lyapunov function (10)."""
        z = self.zeta()
        t1 = scalar(z.T * kron(sp.eye(self.n - 1), self.R) * z)
        t2 = sp.Integer(0)
        t3 = sp.Integer(0)
        for i in range(self.n):
            for k in self.neighbors(i):
                t2 += (self.w[self.pair(i, k)] + self.l(i, k)) ** 2 / 2
            for k in range(self.n):
                if k != i:
                    t3 += self.gam[self.pair(i, k)] - self.w[self.pair(i, k)]
        return t1, t2, self.gamma / self.n * t3

    def V(self) -> sp.Expr:
        return sum(self.V_terms(), sp.Integer(0))

    def state_symbols(self) -> list[sp.Symbol]:
        return [s for xi in self.x for s in xi]

    def Vdot_chain(self, expr: sp.Expr | None = None) -> sp.Expr:
        """Time derivative by the chain rule along (3) and (2) (``gamma_ik`` constant, ``f(x_i)``
        treated as the given values of the vector field; the graph is fixed on the interval)."""
        expr = self.V() if expr is None else expr
        xs = self.state_symbols()
        xd = self.xdot_compact()
        out = sp.Integer(0)
        for s, v in zip(xs, xd):
            out += sp.diff(expr, s) * v
        for (i, k), ws in self.w.items():
            out += sp.diff(expr, ws) * self.wdot(i, k)
        return out


def make_setup(basis: ExactBasis, d: int, p: int = 1, gains: str = "general",
               nonlinear: bool = False, matrix_name: str = "R") -> AdaptiveSetup:
    """Build the symbolic closed loop (3) (or (22)) with protocol (2) and the function (10).

    Parameters
    ----------
    basis : ExactBasis
        The graph ``G_sigma`` of the switching interval and its exact eigenbasis.
    d, p : int
        State and input dimensions.
    gains : {"general", "theorem"}
        ``"general"``: independent symbolic ``K_u``, ``K_w`` (as in (11)-(12));
        ``"theorem"``: ``K_u = B^T R``, ``K_w = R B B^T R`` (Theorems 1 and 2).
    nonlinear : bool
        Add symbolic values ``f(x_i)`` of the Lipschitz term of (22).
    matrix_name : str
        Name of the Riccati matrix (``"R"`` for Theorem 1, ``"P"`` for Theorem 2).

    Returns
    -------
    AdaptiveSetup
    """
    n = basis.n
    x = [sp.Matrix(d, 1, lambda j, _c, i=i: sp.Symbol(f"x{i + 1}_{j + 1}", real=True)) for i in range(n)]
    pairs = [(i, k) for i in range(n) for k in range(i + 1, n)]
    w = {pr: sp.Symbol(f"w_{pr[0] + 1}{pr[1] + 1}", positive=True) for pr in pairs}
    gam = {pr: sp.Symbol(f"gamma_{pr[0] + 1}{pr[1] + 1}", positive=True) for pr in pairs}
    A = sym_matrix("a", d, d)
    B = sym_matrix("b", d, p)
    R = sym_symmetric(matrix_name.lower(), d)
    if gains == "theorem":
        Ku = B.T * R
        Kw = R * B * B.T * R
    else:
        Ku = sym_matrix("ku", p, d)
        Kw = sym_matrix("kw", d, d)
    f = None
    if nonlinear:
        f = [sp.Matrix(d, 1, lambda j, _c, i=i: sp.Symbol(f"f{i + 1}_{j + 1}", real=True)) for i in range(n)]
    return AdaptiveSetup(basis, d, p, x, w, gam, sp.Symbol("gamma", positive=True), A, B, R, Ku, Kw, f)


# ======================================================================================
# the closed-form two-agent integrator (used for (16), Theorem 2's analogue, J*(gamma))
# ======================================================================================


@dataclass
class PairClosedForm:
    """Two scalar integrator agents ``x_i' = u_i`` on the single edge (1,2), protocol (2)
    with ``K_u = r``, ``K_w = r^2``, ``w(0) = 1`` and ``x(0) = (z0/sqrt 2, -z0/sqrt 2)``.

    With ``zeta = (x_1 - x_2)/sqrt 2``: ``zeta' = -2 r w zeta``, ``w' = 2 r^2 zeta^2``. The
    quantity ``zeta^2 + w^2 / r`` is invariant, so with ``c = sqrt(1 + r z0^2)``
    ``w(t) = c tanh(2 r c t + atanh(1/c))``, ``w(oo) = c`` and
    ``int_0^oo zeta^2 dt = (c - 1) / (2 r^2)``.
    """

    r: sp.Expr
    z0: sp.Expr
    t: sp.Symbol
    c: sp.Expr
    w: sp.Expr
    zeta2: sp.Expr
    w_inf: sp.Expr
    int_zeta2_inf: sp.Expr
    verified: dict[str, bool]


def integrator_pair(r: sp.Expr, z0: sp.Expr) -> PairClosedForm:
    """Closed form of the two-agent integrator example (see :class:`PairClosedForm`).

    Parameters
    ----------
    r : sympy number
        ``R`` (scalar ARE solution), so ``K_u = r`` and ``K_w = r^2``.
    z0 : sympy number
        ``zeta(0) = (x_1(0) - x_2(0))/sqrt 2``.

    Returns
    -------
    PairClosedForm
        With ``verified``: each step (ODE, initial values, limit) checked by sympy.
    """
    r = sp.nsimplify(r)
    z0 = sp.nsimplify(z0)
    t = sp.Symbol("t", nonnegative=True)
    c = sp.sqrt(1 + r * z0**2)
    w = c * sp.tanh(2 * r * c * t + sp.atanh(1 / c))
    zeta2 = z0**2 + 1 / r - w**2 / r
    checks = {
        "w' = 2 r^2 zeta^2": sp.simplify(sp.diff(w, t) - 2 * r**2 * zeta2) == 0,
        "(zeta^2)' = -4 r w zeta^2": sp.simplify(sp.diff(zeta2, t) + 4 * r * w * zeta2) == 0,
        "w(0) = 1": sp.simplify(w.subs(t, 0) - 1) == 0,
        "zeta(0)^2 = z0^2": sp.simplify(zeta2.subs(t, 0) - z0**2) == 0,
    }
    # w = c tanh(u), u = 2 r c t + atanh(1/c) -> oo since r c > 0; tanh(u) -> 1
    u = sp.Symbol("u", real=True)
    checks["2 r c > 0"] = bool((2 * r * c).is_positive)
    w_inf = c * sp.limit(sp.tanh(u), u, sp.oo)
    checks["w(oo) = c"] = sp.simplify(w_inf - c) == 0
    # int_0^oo zeta^2 = int w'/(2 r^2) = (w(oo) - w(0)) / (2 r^2)
    int_inf = sp.simplify((w_inf - 1) / (2 * r**2))
    return PairClosedForm(r, z0, t, c, w, zeta2, w_inf, int_inf, checks)


def integrator_pair_numeric(r: float, z0: float, horizon: float | None = None) -> dict[str, float]:
    """The same two-agent example integrated with ``solve_ivp`` (independent check):
    returns ``int_0^T zeta^2``, ``w(T)`` and the solver's settings. The default horizon
    ``T = 25 / (r c)`` makes the neglected tail ``int_T^oo zeta^2 <= z0^2 e^{-100}`` (zeta^2
    decays at least like ``exp(-4 r t)`` since ``w >= 1``... and like ``exp(-4 r c t)`` asymptotically)."""
    if horizon is None:
        horizon = 25.0 / (r * math.sqrt(1 + r * z0 * z0)) + 25.0 / r * 0.2
    from scipy.integrate import solve_ivp

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        x1, x2, w, I = y
        u1 = r * w * (x2 - x1)
        u2 = r * w * (x1 - x2)
        wd = r * r * (x2 - x1) ** 2
        zeta2 = (x1 - x2) ** 2 / 2
        return [u1, u2, wd, zeta2]

    y0 = [z0 / math.sqrt(2), -z0 / math.sqrt(2), 1.0, 0.0]
    sol = solve_ivp(rhs, (0, horizon), y0, method="DOP853", rtol=1e-11, atol=1e-13)
    return {"int_zeta2": float(sol.y[3, -1]), "w_T": float(sol.y[2, -1]), "horizon": horizon,
            "rtol": 1e-11, "atol": 1e-13, "success": bool(sol.success)}


# ======================================================================================
# shared by Theorems 1 and 2: small graph specs, the two-agent example, the repair argument
# ======================================================================================

P3 = ("path P_3", 3, tuple(edges_path(3)))
K3 = ("complete K_3", 3, tuple(edges_complete(3)))
S4 = ("star S_4", 4, tuple(edges_star(4)))


def spec_basis(spec: tuple[str, int, tuple]) -> ExactBasis:
    """Exact basis of a ``(name, n, edges)`` graph spec."""
    name, n, edges = spec
    return exact_basis(n, edges, name)


def pair_example(ctx: Any, r: sp.Expr, z0: sp.Expr) -> PairClosedForm:
    """The closed-form two-agent example, cached in the run context."""
    return ctx.cached(f"pair.{r}.{z0}", lambda: integrator_pair(r, z0))


def pair_lyapunov(ctx: Any, r: sp.Expr, z0: sp.Expr, gamma: sp.Expr, q: sp.Expr,
                  gamma12: sp.Expr) -> dict[str, Any]:
    """V, J_xh and the integrals of the two-agent example as functions of ``w_h = w(h)``,
    computed from the generic formulas (10), (14)-(15) with the N = 2 setup."""
    pc = pair_example(ctx, r, z0)
    b = exact_basis(2, ((0, 1),), "K_2")
    s = make_setup(b, 1, 1, gains="theorem")
    wh = sp.Symbol("w_h", positive=True)
    zeta2 = pc.z0**2 + 1 / pc.r - wh**2 / pc.r
    zeta = sp.sqrt(zeta2)
    sub = {s.A[0, 0]: 0, s.B[0, 0]: 1, s.R[0, 0]: pc.r, s.x[0][0]: zeta / sp.sqrt(2), s.x[1][0]: -zeta / sp.sqrt(2),
           s.w[(0, 1)]: wh, s.gamma: gamma, s.gam[(0, 1)]: gamma12}
    V = sp.simplify(s.V().subs(sub))
    V0 = sp.simplify(V.subs(wh, 1))
    # int_0^h zeta^2 = (w_h - 1)/(2 r^2) (w' = 2 r^2 zeta^2); J_xh = int 2 q zeta^2 by (14)-(15)
    int_h = (wh - 1) / (2 * pc.r**2)
    Jxh = 2 * q * int_h
    Kw = pc.r**2  # R B B^T R
    return {"pc": pc, "w_h": wh, "V": V, "V0": V0, "int_h": int_h, "Jxh": Jxh, "Kw": Kw, "setup": s}


def repair_parts(ctx: Any, nonlinear: bool) -> dict[str, Outcome]:
    """Exact parts of the suite's alternative argument (T1.repair / T2.repair).

    For ``W = zeta^T (I (x) R) zeta`` (Theorem 2: ``R`` is ``P`` and the vector field has ``F``):
    (a) ``W' = sum x~^T (RA + A^T R) x~ - 2 zeta^T (U~^T L_w U~ (x) K_w) zeta [+ 2 zeta^T (U~^T (x) R) F]``;
    (b) ``zeta^T (U~^T L_w U~ (x) K_w) zeta = sum_edges w_ik ||B^T R (x_i - x_k)||^2``;
    (c) ``W`` is the same for the eigenbases of different graphs (no jump at switches);
    (d) ``W' - sum x~^T (gamma K_w - 2Q) x~ = sum x~^T Ric x~ - 2 sum_edges w ||...||^2`` for Theorem 1
        (Theorem 2: ``... = sum x~^T Ric2 x~ - 2 sum_edges ... - ||(I (x) R) zeta - (U~^T (x) I)F||^2``).
    """
    specs = [(P3, 1), (P3, 2), (K3, 1)] if ctx.profile == "ci" else [(P3, 1), (P3, 2), (K3, 1), (K3, 2), (S4, 1)]
    a_cases, b_cases, d_cases = [], [], []
    Q = None
    for spec, d in specs:
        s = make_setup(spec_basis(spec), d, 1, gains="theorem", nonlinear=nonlinear)
        z = s.zeta()
        W = scalar(z.T * kron(sp.eye(s.n - 1), s.R) * z)
        Wdot = s.Vdot_chain(W)
        xt = s.xtilde()
        R, A, B, g = s.R, s.A, s.B, s.gamma
        Ut = s.Ut
        quad = sum((scalar(xt[i].T * (R * A + A.T * R) * xt[i]) for i in range(1, s.n)), sp.Integer(0))
        coup = scalar(z.T * kron(Ut.T * s.Lw() * Ut, s.Kw) * z)
        extra = sp.Integer(0)
        if nonlinear:
            extra = 2 * scalar(z.T * kron(Ut.T, R) * s.F())
        a_cases.append(IdentityCase(f"{spec[0]}, d={d}", Wdot, quad - 2 * coup + extra))
        sos = sum((s.w[e] * scalar((B.T * R * (s.x[e[0]] - s.x[e[1]])).T * (B.T * R * (s.x[e[0]] - s.x[e[1]])))
                   for e in s.edges), sp.Integer(0))
        b_cases.append(IdentityCase(f"{spec[0]}, d={d}", coup, sos))
        Q = sym_symmetric("q", d)
        I = sp.eye(d)
        if not nonlinear:
            ric = R * A + A.T * R - g * R * B * B.T * R + 2 * Q
            target = sum((scalar(xt[i].T * ric * xt[i]) for i in range(1, s.n)), sp.Integer(0)) - 2 * sos
        else:
            mu = sp.Symbol("mu", positive=True)
            ric = R * A + A.T * R - R * (g * B * B.T - I) * R + 2 * Q + mu**2 * I
            Fv = s.F()
            a_vec = kron(sp.eye(s.n - 1), R) * z
            b_vec = kron(Ut.T, sp.eye(d)) * Fv
            young = scalar((a_vec - b_vec).T * (a_vec - b_vec))
            lip = (scalar(Fv.T * kron(Ut * Ut.T, sp.eye(d)) * Fv)
                   - mu**2 * sum((scalar(xt[i].T * xt[i]) for i in range(1, s.n)), sp.Integer(0)))
            # W' - sum x~^T (gamma K_w - 2Q) x~ = sum x~^T Ric2 x~ - 2 sos - young + lip  (lip <= 0 by (25))
            target = (sum((scalar(xt[i].T * ric * xt[i]) for i in range(1, s.n)), sp.Integer(0))
                      - 2 * sos - young + lip)
        lhs_d = Wdot - sum((scalar(xt[i].T * (g * s.Kw - 2 * Q) * xt[i]) for i in range(1, s.n)), sp.Integer(0))
        d_cases.append(IdentityCase(f"{spec[0]}, d={d}", lhs_d, target))
    c_cases = []
    for n_, graphs in ((3, [P3, K3, ("star centred at 1", 3, ((0, 1), (0, 2)))]),
                       (4, [(nm, 4, tuple(e)) for nm, e in graph_families(4, ctx.profile, rational_only=True)[:3]])):
        Ws = []
        for spec in graphs:
            s = make_setup(spec_basis(spec), 2, 1, gains="theorem")
            z = s.zeta()
            Ws.append((spec[0], scalar(z.T * kron(sp.eye(s.n - 1), s.R) * z)))
        for (n1, W1), (n2, W2) in zip(Ws, Ws[1:]):
            c_cases.append(IdentityCase(f"N={n_}: {n1} vs {n2}", W1, W2))
    scope = ", ".join(f"{sp_[0]} d={d}" for sp_, d in specs)
    return {
        "(a) derivative identity": identity_outcome(a_cases, "sympy chain rule", scope),
        "(b) coupling = weighted sum of squares": identity_outcome(b_cases, "sympy", scope),
        "(c) W continuous across switches": identity_outcome(c_cases, "sympy", "N = 3, 4, d = 2, pairs of graphs"),
        "(d) bound = -(hypothesis terms) - (squares)": identity_outcome(d_cases, "sympy", scope),
    }


def repair_numeric(ctx: Any, nonlinear: bool, salt: str) -> Outcome:
    """Numeric corroboration of ``W' <= sum x~^T (gamma K_w - 2Q) x~`` on random instances
    (random connected graphs, weights w >= 1, states; for Theorem 2 ``f = mu sin``)."""

    rng = ctx.rng(salt)
    n_cases = ctx.n_cases(100, 2000)
    tol = 1e-8
    fails = []
    for _ in range(n_cases):
        n = int(rng.integers(2, 7))
        d = int(rng.integers(1, 4))
        p = int(rng.integers(1, d + 1))
        edges = list(random_connected_graph(rng, n, 0.5).edges())
        Q = rand_spd(rng, d, 0.05, 2.0)
        gamma = float(rng.uniform(0.1, 10))
        P = rand_spd(rng, d)
        B = rng.normal(size=(d, p))
        mu = float(rng.uniform(0.05, 1.0)) if nonlinear else None
        D = rand_spd(rng, d, 0.0, 1.0) * rng.uniform(0, 1)
        A = construct_A(P, B, Q, gamma, D, rng, mu=mu)
        w = rng.uniform(1.0, 5.0, size=len(edges))
        from gpc_verify.model import laplacian
        Lw = laplacian(n, edges, w)
        x = rng.normal(size=(n, d)) * rng.uniform(0.1, 3)
        Ku = B.T @ P
        Kw = P @ B @ B.T @ P
        F = mu * np.sin(x) if nonlinear else np.zeros_like(x)
        xdot = x @ A.T - (Lw @ x) @ (B @ Ku).T + F
        LNn = np.eye(n) - np.ones((n, n)) / n
        # W = x^T (L_N (x) P) x, W' = 2 x^T (L_N (x) P) x'
        Wdot = 2 * float(np.sum((LNn @ x) @ P * xdot))
        bound = float(np.sum((LNn @ x) @ (gamma * Kw - 2 * Q) * x))
        scale = max(1.0, abs(Wdot), abs(bound))
        if Wdot > bound + tol * scale:
            fails.append({"n": n, "edges": edges, "w": w, "A": A, "B": B, "P": P, "Q": Q, "gamma": gamma, "mu": mu,
                          "x": x, "Wdot": Wdot, "bound": bound})
    return numeric_outcome(n_cases, fails, tol, "random graphs/weights/states (numpy), relative tolerance",
                           ctx.seed, what="W' <= sum x~^T (gamma K_w - 2Q) x~")


# ======================================================================================
# numeric generators
# ======================================================================================


def random_connected_graph(rng: np.random.Generator, n: int, p: float) -> "nx.Graph":
    """A G(n, p) graph conditioned on connectivity: redrawn (seeded from ``rng``) until connected."""
    import networkx as nx

    g = nx.gnp_random_graph(n, p, seed=int(rng.integers(1 << 30)))
    while not nx.is_connected(g):
        g = nx.gnp_random_graph(n, p, seed=int(rng.integers(1 << 30)))
    return g


def rand_spd(rng: np.random.Generator, d: int, lo: float = 0.2, hi: float = 3.0) -> np.ndarray:
    """A random symmetric positive definite matrix with eigenvalues in ``[lo, hi]``."""
    Qm, _ = np.linalg.qr(rng.normal(size=(d, d)))
    return Qm @ np.diag(rng.uniform(lo, hi, size=d)) @ Qm.T


def stabilizable_pair(rng: np.random.Generator, d: int, p: int, n_unc: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A random stabilizable ``(A, B)``; ``n_unc`` uncontrollable modes, all stable (a
    Kalman decomposition ``[[A11, A12], [0, A22]]``, ``B = [B1; 0]``, transformed by a random
    similarity ``T = (orthogonal) diag(s)``, ``s`` in ``[0.5, 2]``, so ``cond(T) <= 4``: the
    instances stay numerically well conditioned)."""
    dc = d - n_unc
    A11 = rng.normal(size=(dc, dc)) * rng.choice([0.5, 1.0, 2.0])
    B1 = rng.normal(size=(dc, p))
    A12 = rng.normal(size=(dc, n_unc))
    A22 = rng.normal(size=(n_unc, n_unc))
    if n_unc:
        shift = np.max(np.linalg.eigvals(A22).real) + rng.uniform(0.2, 1.5)
        A22 = A22 - shift * np.eye(n_unc)
    A = np.block([[A11, A12], [np.zeros((n_unc, dc)), A22]])
    B = np.vstack([B1, np.zeros((n_unc, p))])
    Om, _ = np.linalg.qr(rng.normal(size=(d, d)))
    T = Om @ np.diag(rng.uniform(0.5, 2.0, size=d))
    Ti = np.linalg.inv(T)
    return Ti @ A @ T, Ti @ B


def riccati_R(A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float) -> np.ndarray:
    """The stabilizing solution of ``RA + A^T R - gamma R B B^T R + 2Q = 0`` (remark after
    Theorem 1), by scipy ``solve_continuous_are`` with ``Q -> 2Q`` and input weight ``I/gamma``.
    Deliberately independent of :mod:`gpc_verify.design`, so the ledger cross-checks it."""
    p = B.shape[1]
    R = sla.solve_continuous_are(A, B, 2 * Q, np.eye(p) / gamma)
    return (R + R.T) / 2


def construct_A(P: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float, D: np.ndarray,
                rng: np.random.Generator, mu: float | None = None) -> np.ndarray:
    """An ``A`` for which Theorem 1's (``mu is None``) or Theorem 2's Riccati expression with
    the given ``P > 0`` equals ``-D`` exactly (``D >= 0``): ``PA + A^T P = S`` is solved by
    ``A = P^{-1}(S/2 + K)`` with a random skew ``K``."""
    d = P.shape[0]
    S = gamma * P @ B @ B.T @ P - 2 * Q - D
    if mu is not None:
        S = S - P @ P - mu**2 * np.eye(d)
    K = rng.normal(size=(d, d))
    K = K - K.T
    return np.linalg.solve(P, S / 2 + K)


def sym_eigmax(M: np.ndarray) -> float:
    return float(np.linalg.eigvalsh((M + M.T) / 2).max())


def sym_eigmin(M: np.ndarray) -> float:
    return float(np.linalg.eigvalsh((M + M.T) / 2).min())


def hamiltonian_solutions(A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float,
                          res_tol: float = 1e-7) -> dict[str, Any]:
    """All solutions of ``RA + A^T R - gamma R B B^T R + 2Q = 0`` built from ``d``-dimensional
    invariant subspaces of the Hamiltonian ``[[A, -gamma B B^T], [-2Q, -A^T]]`` spanned by
    eigenvectors (distinct eigenvalues required). Returns the list of real symmetric
    solutions with their smallest eigenvalue, and the minimum eigenvalue gap."""
    d = A.shape[0]
    H = np.block([[A, -gamma * B @ B.T], [-2 * Q, -A.T]])
    lam, vec = np.linalg.eig(H)
    gaps = [abs(a - b) for a, b in itertools.combinations(lam, 2)]
    min_gap = float(min(gaps)) if gaps else float("inf")
    sols = []
    scale = max(1.0, float(np.abs(H).max()))
    for S in itertools.combinations(range(2 * d), d):
        # closed under conjugation
        ok = True
        for j in S:
            if abs(lam[j].imag) > 1e-9 * scale:
                conj = [m for m in range(2 * d) if abs(lam[m] - np.conj(lam[j])) < 1e-7 * scale]
                if not conj or not any(m in S for m in conj):
                    ok = False
                    break
        if not ok:
            continue
        Vs = vec[:, list(S)]
        V1, V2 = Vs[:d], Vs[d:]
        if np.linalg.cond(V1) > 1e10:
            continue
        X = V2 @ np.linalg.inv(V1)
        if np.abs(X.imag).max() > 1e-6 * max(1.0, np.abs(X).max()):
            continue
        X = X.real
        resid = X @ A + A.T @ X - gamma * X @ B @ B.T @ X + 2 * Q
        rel = float(np.abs(resid).max() / max(1.0, np.abs(X).max() ** 2))
        if rel > res_tol:
            continue
        asym = float(np.abs(X - X.T).max() / max(1.0, np.abs(X).max()))
        sols.append({"eigs": [complex(lam[j]) for j in S], "X": X, "asym": asym,
                     "symmetric": asym < 1e-7, "min_eig": float(np.linalg.eigvalsh((X + X.T) / 2).min()),
                     "residual": rel})
    return {"solutions": sols, "min_gap": min_gap, "eigs": lam}


# ======================================================================================
# exact rational linear algebra
# ======================================================================================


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


# ======================================================================================
# lemma checks shared by Corollaries 1 and 2
# ======================================================================================


def schur_symbolic(d: int, nonlinear: bool) -> dict[str, Any]:
    """Symbolic Schur-complement argument of Corollary 1 (``nonlinear=False``, matrix
    Xi~) or Corollary 2 (``nonlinear=True``, matrix Xi^), dimension ``d``.

    Returns the exact residuals of: (a) the congruence ``T Xi T^T = diag(S, -2Q[, -I])``
    with ``T = [[I, -X_12 X_22^{-1}], [0, I]]``; (b) ``R S R = `` the Theorem-1 (resp.
    Theorem-2) Riccati expression with ``R = Rt^{-1}``.
    """
    A = sym_matrix("a", d, d)
    B = sym_matrix("b", d, 1)
    Q = sym_symmetric("q", d)
    Rt = sym_symmetric("rt", d)
    g = sp.Symbol("gamma", positive=True)
    mu = sp.Symbol("mu", positive=True)
    I = sp.eye(d)
    Z = sp.zeros(d, d)
    if not nonlinear:
        X11 = A * Rt + Rt * A.T - g * B * B.T
        X12 = 2 * Rt * Q
        X22 = -2 * Q
        Xi = sp.Matrix(sp.BlockMatrix([[X11, X12], [X12.T, X22]]))
        S = X11 - X12 * X22.inv() * X12.T
        S_paper = A * Rt + Rt * A.T - g * B * B.T + 2 * Rt * Q * Rt
    else:
        X11 = A * Rt + Rt * A.T - g * B * B.T + I
        X12 = sp.Matrix.hstack(2 * Rt * Q, mu * Rt)
        X22 = sp.Matrix(sp.BlockMatrix([[-2 * Q, Z], [Z, -I]]))
        Xi = sp.Matrix(sp.BlockMatrix([[X11, X12], [X12.T, X22]]))
        S = X11 - X12 * X22.inv() * X12.T
        S_paper = A * Rt + Rt * A.T - g * B * B.T + I + 2 * Rt * Q * Rt + mu**2 * Rt * Rt
    m = X22.rows
    T = sp.Matrix(sp.BlockMatrix([[I, -X12 * X22.inv()], [sp.zeros(m, d), sp.eye(m)]]))
    cong = (T * Xi * T.T).applyfunc(sp.cancel)
    target = sp.Matrix(sp.BlockMatrix([[S, sp.zeros(d, m)], [sp.zeros(m, d), X22]]))
    R = Rt.inv()
    if not nonlinear:
        ric = R * A + A.T * R - g * R * B * B.T * R + 2 * Q
    else:
        ric = R * A + A.T * R - R * (g * B * B.T - I) * R + 2 * Q + mu**2 * I
    return {
        "congruence": IdentityCase(f"T Xi T^T = diag(S, X22), d={d}", cong, target),
        "schur_form": IdentityCase(f"Schur complement = paper's form, d={d}", S.applyfunc(sp.cancel), S_paper),
        "multiply_by_R": IdentityCase(f"R S R = Riccati expression, R = Rt^-1, d={d}",
                                      (R * S_paper * R).applyfunc(sp.cancel), ric.applyfunc(sp.cancel)),
    }


def schur_nc(nonlinear: bool) -> dict[str, IdentityCase]:
    """Dimension-free version of :func:`schur_symbolic`: the blocks are noncommutative
    symbols with the relations ``Q Qi = Qi Q = 1`` and ``R Rt = Rt R = 1`` (``Rt``, ``Q``
    symmetric), so the congruence and the multiplication by ``R`` are proved for every
    ``d`` and ``p``."""
    A, At, B, Bt, Q, Qi, Rt, R = sp.symbols("A A^T B B^T Q Q^-1 Rt Rt^-1", commutative=False)
    g, mu = sp.symbols("gamma mu", positive=True)
    rel = {Q * Qi: 1, Qi * Q: 1, R * Rt: 1, Rt * R: 1}
    red = lambda e: nc_reduce(e, rel)  # noqa: E731
    if not nonlinear:
        X11 = A * Rt + Rt * At - g * B * Bt
        X12 = sp.Matrix([[2 * Rt * Q]])
        X12T = sp.Matrix([[2 * Q * Rt]])
        X22 = sp.Matrix([[-2 * Q]])
        X22inv = sp.Matrix([[-Qi / 2]])
        S_paper = A * Rt + Rt * At - g * B * Bt + 2 * Rt * Q * Rt
        ric = R * A + At * R - g * R * B * Bt * R + 2 * Q
    else:
        X11 = A * Rt + Rt * At - g * B * Bt + 1
        X12 = sp.Matrix([[2 * Rt * Q, mu * Rt]])
        X12T = sp.Matrix([[2 * Q * Rt], [mu * Rt]])
        X22 = sp.Matrix([[-2 * Q, 0], [0, -1]])
        X22inv = sp.Matrix([[-Qi / 2, 0], [0, -1]])
        S_paper = A * Rt + Rt * At - g * B * Bt + 1 + 2 * Rt * Q * Rt + mu**2 * Rt * Rt
        ric = R * A + At * R - R * (g * B * Bt - 1) * R + 2 * Q + mu**2
    m = X22.rows
    inv_ok = (X22 * X22inv).applyfunc(red)
    Xi = sp.Matrix(sp.BlockMatrix([[sp.Matrix([[X11]]), X12], [X12T, X22]]))
    K = -(X12 * X22inv)
    T = sp.Matrix(sp.BlockMatrix([[sp.Matrix([[1]]), K], [sp.zeros(m, 1), sp.eye(m)]]))
    KT = -(X22inv * X12T)  # (X12 X22^-1)^T, X22^-1 symmetric
    TT = sp.Matrix(sp.BlockMatrix([[sp.Matrix([[1]]), sp.zeros(1, m)], [KT, sp.eye(m)]]))
    cong = (T * Xi * TT).applyfunc(red)
    target = sp.Matrix(sp.BlockMatrix([[sp.Matrix([[red(S_paper)]]), sp.zeros(1, m)], [sp.zeros(m, 1), X22]]))
    return {
        "inverse": IdentityCase("X22 X22^-1 = I (noncommutative)", inv_ok, sp.eye(m)),
        "congruence": IdentityCase("T Xi T^T = diag(S, X22), any d (noncommutative blocks)", cong, target),
        "multiply_by_R": IdentityCase("R S R = Riccati expression, R = Rt^-1, any d (noncommutative)",
                                      red(R * S_paper * R), red(ric)),
    }


def schur_numeric(rng: np.random.Generator, cases: int, nonlinear: bool, tol: float = 1e-9) -> dict[str, Any]:
    """Numeric check of ``Xi < 0  <=>  S < 0  <=>  Riccati(R = Rt^{-1}) < 0`` on random
    instances near the feasibility boundary (both signs occur). Cases whose decisive
    eigenvalues are within ``tol`` of 0 are skipped and counted."""
    failures: list[dict[str, Any]] = []
    n_feas = n_infeas = skipped = 0
    for _ in range(cases):
        d = int(rng.integers(1, 4))
        A = rng.normal(size=(d, d))
        B = rng.normal(size=(d, 1))
        B = B / max(1.0, np.linalg.norm(B))
        Q = rand_spd(rng, d, 0.05, 1.0)
        gamma = float(rng.uniform(0.3, 5.0))
        mu = float(rng.uniform(0.05, 0.8)) if nonlinear else None
        Rt = rand_spd(rng, d, 0.05, 2.0)
        Xi = xi_hat(Rt, A, B, Q, gamma, mu) if nonlinear else xi_tilde(Rt, A, B, Q, gamma)
        R = np.linalg.inv(Rt)
        if nonlinear:
            S = A @ Rt + Rt @ A.T - gamma * B @ B.T + np.eye(d) + 2 * Rt @ Q @ Rt + mu**2 * Rt @ Rt
            ric = theorem2_lhs(R, A, B, Q, gamma, mu)
        else:
            S = A @ Rt + Rt @ A.T - gamma * B @ B.T + 2 * Rt @ Q @ Rt
            ric = theorem1_lhs(R, A, B, Q, gamma)
        e = [sym_eigmax(Xi), sym_eigmax(S), sym_eigmax(ric)]
        if min(abs(v) for v in e) < tol:
            skipped += 1
            continue
        signs = [v < 0 for v in e]
        if signs[0]:
            n_feas += 1
        else:
            n_infeas += 1
        if len(set(signs)) != 1:
            failures.append({"A": A, "B": B, "Q": Q, "gamma": gamma, "mu": mu, "Rt": Rt,
                             "max_eigs [Xi, S, Riccati]": e})
    return {"cases": n_feas + n_infeas, "failures": failures, "feasible": n_feas, "infeasible": n_infeas,
            "skipped_near_boundary": skipped, "tolerance": tol}


def eps_inverse_exact(rng: np.random.Generator, cases: int) -> dict[str, Any]:
    """``Rt >= eps^{-1} I  <=>  R = Rt^{-1} <= eps I`` on random rational SPD ``Rt`` with
    ``eps`` drawn around the threshold ``1/lambda_min(Rt)``; both sides decided exactly
    (principal minors, rational arithmetic)."""
    failures: list[dict[str, Any]] = []
    n_true = 0
    for _ in range(cases):
        d = int(rng.integers(1, 4))
        M = rng.integers(-3, 4, size=(d, d))
        Rt = sp.Matrix(M) * sp.Matrix(M).T + sp.Rational(int(rng.integers(1, 5)), 4) * sp.eye(d)
        lam_min = min(float(v) for v in np.linalg.eigvalsh(np.array(Rt, dtype=float)))
        eps = sp.nsimplify(Fraction(float(rng.uniform(0.7, 1.3)) / lam_min).limit_denominator(50))
        left = is_psd_exact(Rt - sp.eye(d) / eps)
        right = is_psd_exact(eps * sp.eye(d) - Rt.inv())
        n_true += int(left)
        if left != right:
            failures.append({"Rt": exact_str(Rt), "eps": str(eps), "Rt >= I/eps": left, "Rt^-1 <= eps I": right})
    return {"cases": cases, "failures": failures, "instances_with_Rt>=I/eps": n_true}


def rbbr_violation(R: np.ndarray, B: np.ndarray, eps: float) -> float:
    """Smallest eigenvalue of ``eps^2 B B^T - R B B^T R`` (negative = the claimed bound fails)."""
    return sym_eigmin(eps**2 * B @ B.T - R @ B @ B.T @ R)


def rbbr_search(rng: np.random.Generator, cases: int, tol: float = 1e-9) -> dict[str, Any]:
    """Search instances satisfying the hypotheses of the text before Corollary 1 (``R > 0``,
    ``R <= eps I``, ``lambda_max(B B^T) <= 1``) for violations of ``R B B^T R <= eps^2 B B^T``.

    Dimensions are searched in increasing order ``(d, p)``; the smallest dimension with a
    violation is reported. Returns counts and the float counterexamples found first.
    """
    per_dim: dict[str, dict[str, int]] = {}
    first: dict[str, Any] | None = None
    total = 0
    violations = 0
    dims = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)]
    per = max(1, cases // len(dims))
    for d, p in dims:
        key = f"d={d},p={p}"
        per_dim[key] = {"cases": 0, "violations": 0}
        for _ in range(per):
            R = rand_spd(rng, d, 0.05, 3.0)
            eps = float(np.linalg.eigvalsh(R).max() * rng.uniform(1.0, 1.5))
            B = rng.normal(size=(d, p))
            B = B / math.sqrt(max(np.linalg.eigvalsh(B @ B.T).max(), 1e-12)) * rng.uniform(0.2, 1.0)
            total += 1
            per_dim[key]["cases"] += 1
            v = rbbr_violation(R, B, eps)
            if v < -tol * max(1.0, eps**2):
                violations += 1
                per_dim[key]["violations"] += 1
                if first is None:
                    first = {"R": R, "B": B, "eps": eps, "min_eig": v, "d": d, "p": p}
    return {"cases": total, "violations": violations, "per_dimension": per_dim, "first": first, "tolerance": tol}


def _simple_rationals(max_height: int = 8) -> list[sp.Rational]:
    """Rationals ordered by height ``|num| + den`` (0, 1, -1, 1/2, -1/2, 2, -2, ...)."""
    vals: dict[sp.Rational, int] = {}
    for den in range(1, max_height):
        for num in range(-max_height, max_height + 1):
            r = sp.Rational(num, den)
            h = abs(r.p) + r.q
            if h <= max_height and r not in vals:
                vals[r] = h
    return sorted(vals, key=lambda r: (vals[r], bool(r < 0), abs(r)))


def _rbbr_exact(Rr: sp.Matrix, Br: sp.Matrix) -> dict[str, Any] | None:
    """Exact check of one candidate: the simplest ``eps`` (integer, then halves, quarters,
    tenths) with ``eps I >= R``; hypotheses ``R > 0``, ``lambda_max(BB^T) <= 1``; a witness
    ``x`` with ``x^T (eps^2 BB^T - RBB^TR) x < 0``. ``None`` if it is not a counterexample."""
    d = Rr.rows
    if not is_pd_exact(Rr) or not is_psd_exact(sp.eye(d) - Br * Br.T):
        return None
    lmax = float(np.linalg.eigvalsh(np.array(Rr, dtype=float)).max())
    for den in (1, 2, 4, 10):
        eps = sp.Rational(math.ceil(lmax * den - 1e-12), den)
        if eps > 0 and is_psd_exact(eps * sp.eye(d) - Rr):
            break
    else:
        return None
    BBt = Br * Br.T
    wit = _psd_witness(eps**2 * BBt - Rr * BBt * Rr)
    if wit is None:
        return None
    return {"R": Rr, "B": Br, "eps": eps, "witness_x": wit[0], "x^T(eps^2 BB^T - RBB^TR)x": wit[1]}


def shrink_rbbr(cex: dict[str, Any]) -> dict[str, Any] | None:
    """Shrink a float counterexample of ``R B B^T R <= eps^2 B B^T`` to simple rationals.

    The claim is invariant under orthogonal changes of coordinates and homogeneous in ``B``,
    so for ``p = 1`` the candidate is first rotated (Householder) to ``B = e_1``. Its entries
    are rounded to multiples of ``1/q`` (``q = 1..10``, first exact counterexample kept); then
    each entry of ``R`` is greedily replaced by the simplest rational (by height) that keeps an
    exact counterexample, until nothing changes. Every accepted candidate passes the exact
    checks of :func:`_rbbr_exact`.
    """
    R = np.array(cex["R"], float)
    B = np.array(cex["B"], float)
    d, p = B.shape
    if p == 1:
        b = B[:, 0] / np.linalg.norm(B[:, 0])
        e1 = np.zeros(d)
        e1[0] = 1.0
        v = b - e1
        H = np.eye(d) if np.linalg.norm(v) < 1e-14 else np.eye(d) - 2 * np.outer(v, v) / (v @ v)
        R = H @ R @ H.T
        B = e1.reshape(d, 1)
    best = None
    for q in range(1, 11):
        Rr = sp.Matrix(d, d, lambda i, j: sp.Rational(round(R[min(i, j), max(i, j)] * q), q))
        Br = sp.Matrix(d, p, lambda i, j: sp.Rational(round(B[i, j] * q), q))
        best = _rbbr_exact(Rr, Br)
        if best is not None:
            best["denominator"] = q
            break
    if best is None:
        return None
    cands = _simple_rationals()
    changed = True
    while changed:
        changed = False
        for i in range(d):
            for j in range(i, d):
                cur = best["R"][i, j]
                for c in cands:
                    if c == cur:
                        break
                    Rn = best["R"].copy()
                    Rn[i, j] = Rn[j, i] = c
                    trial = _rbbr_exact(Rn, best["B"])
                    if trial is not None:
                        trial["denominator"] = best["denominator"]
                        best = trial
                        changed = True
                        break
    return best


def _psd_witness(M: sp.Matrix) -> tuple[sp.Matrix, sp.Expr] | None:
    """A simple rational vector ``x`` with ``x^T M x < 0`` (unit vectors, then sums/differences
    of two unit vectors, then a rounded eigenvector), or ``None``."""
    n = M.rows
    cands = []
    for i in range(n):
        e = sp.zeros(n, 1)
        e[i] = 1
        cands.append(e)
    for i, j in itertools.combinations(range(n), 2):
        for s in (1, -1):
            e = sp.zeros(n, 1)
            e[i], e[j] = 1, s
            cands.append(e)
    lam, vec = np.linalg.eigh(np.array(M, dtype=float))
    v = vec[:, 0]
    cands.append(sp.Matrix([sp.Rational(round(10 * c), 10) for c in v]))
    for x in cands:
        val = scalar(x.T * M * x)
        if val < 0:
            return x, val
    return None


def realize_in_corollary(R: sp.Matrix, B: sp.Matrix, eps: sp.Expr, nonlinear: bool) -> dict[str, Any]:
    """Embed a matrix counterexample ``(R, B, eps)`` in an exact instance of Corollary 1
    (``nonlinear=False``) or 2: rational ``A, Q, gamma (, mu)`` such that, with
    ``Rt = R^{-1}``, ``Rt >= eps^{-1} I``, ``lambda_max(B B^T) <= 1`` and ``Xi < 0`` all hold
    exactly (``A = R^{-1}(S/2)`` makes the Riccati expression equal to ``-I``)."""
    d = R.rows
    Q = sp.eye(d) / 2
    gamma = sp.Integer(1)
    mu = sp.Rational(1, 2) if nonlinear else None
    D = sp.eye(d)
    S = gamma * R * B * B.T * R - 2 * Q - D
    if nonlinear:
        S = S - R * R - mu**2 * sp.eye(d)
    A = R.inv() * S / 2
    if nonlinear:
        ric = R * A + A.T * R - R * (gamma * B * B.T - sp.eye(d)) * R + 2 * Q + mu**2 * sp.eye(d)
    else:
        ric = R * A + A.T * R - gamma * R * B * B.T * R + 2 * Q
    Rt = R.inv()
    X11 = A * Rt + Rt * A.T - gamma * B * B.T
    if not nonlinear:
        Xi = sp.Matrix(sp.BlockMatrix([[X11, 2 * Rt * Q], [(2 * Rt * Q).T, -2 * Q]]))
    else:
        Z = sp.zeros(d, d)
        Xi = sp.Matrix(sp.BlockMatrix([[X11 + sp.eye(d), 2 * Rt * Q, mu * Rt],
                                       [(2 * Rt * Q).T, -2 * Q, Z], [(mu * Rt).T, Z, -sp.eye(d)]]))
    return {
        "A": exact_str(A), "Q": exact_str(Q), "gamma": str(gamma), "mu": None if mu is None else str(mu),
        "Rt": exact_str(Rt), "Riccati expression": exact_str(ric.applyfunc(sp.nsimplify)),
        "Xi_negative_definite": is_nd_exact(Xi),
        "Rt >= I/eps": is_psd_exact(Rt - sp.eye(d) / eps),
        "lambda_max(BB^T) <= 1": is_psd_exact(sp.eye(d) - B * B.T),
    }


def rbbr_outcome(rng: np.random.Generator, seed: int, cases: int, nonlinear: bool) -> Outcome:
    """The check of ``R <= eps I, lambda_max(BB^T) <= 1  =>  R B B^T R <= eps^2 B B^T`` (text
    before Corollary 1; the same step is needed for Corollary 2's cost with ``P``).

    ``refuted`` iff the random search finds a violation *and* its shrunk rational version
    passes the exact checks; the counterexample is also embedded in an exact instance of the
    corollary's LMI. ``holds`` if the search finds no violation.
    """
    res = rbbr_search(rng, cases)
    name = "P" if nonlinear else "R"
    details = {k: res[k] for k in ("per_dimension", "violations")}
    if res["first"] is None:
        return numeric_outcome(res["cases"], [], res["tolerance"], "random search", seed, details,
                               what=f"{name} B B^T {name} <= eps^2 B B^T")
    small = shrink_rbbr(res["first"])
    if small is None:
        ev = Evidence(method="random search + exact shrinking", cases=res["cases"], failures=res["violations"],
                      tolerance=res["tolerance"], seed=seed,
                      counterexample={"float_counterexample": res["first"]}, details=details)
        return Outcome(Verdict.REFUTED if res["violations"] else Verdict.INCONCLUSIVE, ev,
                       "float violations found; exact shrinking failed")
    real = realize_in_corollary(small["R"], small["B"], small["eps"], nonlinear)
    cex = {name: exact_str(small["R"]), "B": exact_str(small["B"]), "eps": str(small["eps"]),
           "x": exact_str(small["witness_x"].T)[0],
           f"x^T(eps^2 BB^T - {name}BB^T{name})x": str(small["x^T(eps^2 BB^T - RBB^TR)x"]),
           f"lambda_max({name})": str(max(small["R"].eigenvals())),
           "hypotheses_exact": {f"{name} > 0": is_pd_exact(small["R"]),
                                f"{name} <= eps I": is_psd_exact(small["eps"] * sp.eye(small["R"].rows) - small["R"]),
                                "lambda_max(BB^T) <= 1": is_psd_exact(sp.eye(small["R"].rows)
                                                                      - small["B"] * small["B"].T)},
           "embedded_in_corollary_instance": real,
           "smallest_dimension_with_violation": {"d": res["first"]["d"], "p": res["first"]["p"]},
           "impact": "the corollary's J* (eps^2 int ||B^T x~||^2) need not dominate Theorem %s's J*; "
                     "J_x <= J*_corollary must be checked on trajectories" % ("2" if nonlinear else "1")}
    exact_ok = (all(cex["hypotheses_exact"].values()) and small["x^T(eps^2 BB^T - RBB^TR)x"] < 0)
    verdict = Verdict.REFUTED if exact_ok else Verdict.INCONCLUSIVE
    ev = Evidence(method="random search over the hypotheses, then exact shrinking (rational arithmetic)",
                  cases=res["cases"], failures=res["violations"], tolerance=res["tolerance"], seed=seed,
                  counterexample=cex, details=details)
    return Outcome(verdict, ev,
                   f"{res['violations']} of {res['cases']} random instances violate it; smallest exact "
                   f"counterexample: d={small['R'].rows}, p={small['B'].cols}, {name}={exact_str(small['R'])}, "
                   f"eps={small['eps']}")


def integrand_outcome(rng: np.random.Generator, seed: int, cases: int, nonlinear: bool) -> Outcome:
    """The integrand bound behind the corollaries' J*: ``x^T R B B^T R x <= eps^2 ||B^T x||^2``.
    Refuted with the exact shrunk counterexample of :func:`rbbr_outcome` and its witness ``x``."""
    out = rbbr_outcome(rng, seed, cases, nonlinear)
    name = "P" if nonlinear else "R"
    cex = out.evidence.counterexample
    if out.verdict != Verdict.REFUTED or cex is None or name not in cex:
        return out
    Rm = sp.Matrix([[sp.Rational(v) for v in row] for row in cex[name]])
    Bm = sp.Matrix([[sp.Rational(v) for v in row] for row in cex["B"]])
    eps = sp.Rational(cex["eps"])
    x = sp.Matrix([sp.Rational(v) for v in cex["x"]])
    lhs = scalar(x.T * Rm * Bm * Bm.T * Rm * x)
    rhs = eps**2 * scalar((Bm.T * x).T * (Bm.T * x))
    cex2 = {**cex, "x^T RBB^TR x": str(lhs), "eps^2 ||B^T x||^2": str(rhs)}
    verdict = Verdict.REFUTED if lhs > rhs else Verdict.INCONCLUSIVE
    ev = Evidence(method=out.evidence.method, cases=out.evidence.cases, failures=out.evidence.failures,
                  tolerance=out.evidence.tolerance, seed=seed, counterexample=cex2, details=out.evidence.details)
    return Outcome(verdict, ev, f"x = {cex['x']}: x^T {name}BB^T{name} x = {lhs} > eps^2||B^T x||^2 = {rhs}")


def bound_correct(R: np.ndarray, B: np.ndarray, eps: float, x: np.ndarray) -> float:
    """``eps^2 lambda_max(B B^T) ||x||^2`` (what ``0 < R <= eps I`` gives)."""
    return eps**2 * float(np.linalg.eigvalsh(B @ B.T).max()) * float(x @ x)


def bound_paper(R: np.ndarray, B: np.ndarray, eps: float, x: np.ndarray) -> float:
    """``eps^2 ||B^T x||^2`` (the bound used in the corollaries' J*)."""
    return eps**2 * float(np.sum((B.T @ x) ** 2))


def integrand_bound_check(rng: np.random.Generator, seed: int, cases: int,
                          bound: Callable[[np.ndarray, np.ndarray, float, np.ndarray], float] = bound_correct,
                          tol: float = 1e-10, what: str = "x^T RBB^TR x <= eps^2 lambda_max(BB^T) ||x||^2") -> Outcome:
    """Numeric check of ``x^T R B B^T R x <= bound(R, B, eps, x)`` on random instances with
    ``0 < R <= eps I`` and ``lambda_max(B B^T) <= 1`` (relative tolerance ``tol``). The bound is
    a parameter so that the same checker tests the correct bound, the paper's bound and (in
    the tests) a deliberately wrong one."""
    failures = []
    for _ in range(cases):
        d = int(rng.integers(1, 5))
        p = int(rng.integers(1, 3))
        R = rand_spd(rng, d, 0.05, 3.0)
        eps = float(np.linalg.eigvalsh(R).max() * rng.uniform(1.0, 1.3))
        B = rng.normal(size=(d, p))
        B = B / math.sqrt(float(np.linalg.eigvalsh(B @ B.T).max())) * rng.uniform(0.2, 1.0)
        x = rng.normal(size=d)
        lhs = float(x @ R @ B @ B.T @ R @ x)
        rhs = float(bound(R, B, eps, x))
        if lhs > rhs + tol * max(1.0, abs(rhs)):
            failures.append({"R": R, "B": B, "eps": eps, "x": x, "lhs": lhs, "rhs": rhs})
    return numeric_outcome(cases, failures, tol, "random instances (numpy), relative tolerance", seed, what=what)


def integrand_correct_outcome(rng: np.random.Generator, seed: int, cases: int, tol: float = 1e-10) -> Outcome:
    """The correct bound ``x^T R B B^T R x <= eps^2 lambda_max(B B^T) ||x||^2`` (``0 < R <= eps I``)."""
    return integrand_bound_check(rng, seed, cases, bound_correct, tol)


def jstar_x0_outcome(rng: np.random.Generator, seed: int, cases: int, tol: float = 1e-10) -> Outcome:
    """``J*_{x(0)} = x(0)^T (L_N (x) R) x(0) = sum_i x~_i^T R x~_i <= eps sum_i ||x~_i(0)||^2`` when
    ``R <= eps I``: the identity ``eps||x||^2 - x^T R x = x^T(eps I - R)x`` exactly (sympy,
    d = 1..3) with ``eps I - R >= 0`` by hypothesis, and numerically on random instances
    (with a numpy orthonormal eigenbasis of random connected graphs)."""
    import networkx as nx

    cases_sym = []
    for d in (1, 2, 3):
        R = sym_symmetric("r", d)
        x = sym_matrix("x", d, 1)
        eps = sp.Symbol("epsilon", positive=True)
        cases_sym.append(IdentityCase(f"d={d}", eps * scalar(x.T * x) - scalar(x.T * R * x),
                                      scalar(x.T * (eps * sp.eye(d) - R) * x)))
    from ._general import jstar_x0_general

    sym = general_with_instances(jstar_x0_general(), identity_outcome(cases_sym, "sympy", "d = 1..3, symbolic R, x, eps"),
                                 "general proof (Kronecker algebra, any N, d); exact instances as cross-checks")
    failures = []
    for _ in range(cases):
        n = int(rng.integers(2, 7))
        d = int(rng.integers(1, 4))
        g = random_connected_graph(rng, n, 0.6)
        L0 = nx.laplacian_matrix(g, nodelist=range(n)).toarray().astype(float)
        lam, U = np.linalg.eigh(L0)
        U[:, 0] = 1 / math.sqrt(n)
        R = rand_spd(rng, d, 0.05, 3.0)
        eps = float(np.linalg.eigvalsh(R).max() * rng.uniform(1.0, 1.3))
        x0 = rng.normal(size=n * d)
        Jx0 = float(x0 @ np.kron(np.eye(n) - np.ones((n, n)) / n, R) @ x0)
        xt = (np.kron(U.T, np.eye(d)) @ x0).reshape(n, d)
        bound = eps * float(np.sum(xt[1:] ** 2))
        if Jx0 > bound + tol * max(1.0, bound):
            failures.append({"n": n, "R": R, "eps": eps, "x0": x0, "J*_x0": Jx0, "bound": bound})
    num = numeric_outcome(cases, failures, tol, "random graphs/instances (numpy)", seed,
                          what="J*_x(0) <= eps sum ||x~_i(0)||^2")
    return merge_outcomes({"exact identity": sym, "numeric": num},
                          "sympy identity + hypothesis eps I - R >= 0; numeric corroboration",
                          corroboration=("numeric",))
