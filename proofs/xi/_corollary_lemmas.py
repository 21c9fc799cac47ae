"""Lemma checks shared by Corollaries 1 and 2.

* the Schur-complement argument turning the LMIs ``Xi~ < 0`` / ``Xi^ < 0`` into the Riccati
  inequalities of Theorems 1 and 2 (:func:`schur_symbolic`, :func:`schur_nc`, :func:`schur_numeric`);
* ``Rt >= eps^{-1} I  <=>  R <= eps I`` (:func:`eps_inverse_exact`);
* the false step ``R <= eps I => R B B^T R <= eps^2 B B^T`` of the text before Corollary 1:
  random search, exact shrinking and an exact counterexample embedded in the corollary
  (:func:`rbbr_outcome`, :func:`integrand_outcome`), and the correct bound;
* ``J*_{x(0)} <= eps sum ||x~_i(0)||^2`` (:func:`jstar_x0_outcome`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import networkx as nx
import numpy as np
import sympy as sp

from gpc_verify.core.verdict import Evidence, Outcome, Verdict
from gpc_verify.design.methods import theorem1_lhs, theorem2_lhs, xi_hat, xi_tilde

from ._exact import exact_str, is_nd_exact, is_pd_exact, is_psd_exact
from ._general import jstar_x0_general
from ._graphs import random_connected_graph
from ._numeric import rand_spd, sym_eigmax, sym_eigmin
from ._outcomes import (
    IdentityCase,
    general_with_instances,
    identity_outcome,
    merge_outcomes,
    numeric_outcome,
)
from ._symbolic import scalar, sym_matrix, sym_symmetric
from ._symbolic_n import nc_reduce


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
        B = B / max(1.0, float(np.linalg.norm(B)))
        Q = rand_spd(rng, d, 0.05, 1.0)
        gamma = float(rng.uniform(0.3, 5.0))
        mu = float(rng.uniform(0.05, 0.8)) if nonlinear else None
        Rt = rand_spd(rng, d, 0.05, 2.0)
        Xi = xi_hat(Rt, A, B, Q, gamma, mu) if mu is not None else xi_tilde(Rt, A, B, Q, gamma)
        R = np.linalg.inv(Rt)
        if mu is not None:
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
        Rr = sp.Matrix([[sp.Rational(round(float(R[min(i, j), max(i, j)]) * q), q) for j in range(d)]
                        for i in range(d)])
        Br = sp.Matrix([[sp.Rational(round(float(B[i, j]) * q), q) for j in range(p)] for i in range(d)])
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
    if mu is not None:
        S = S - R * R - mu**2 * sp.eye(d)
    A = R.inv() * S / 2
    if mu is not None:
        ric = R * A + A.T * R - R * (gamma * B * B.T - sp.eye(d)) * R + 2 * Q + mu**2 * sp.eye(d)
    else:
        ric = R * A + A.T * R - gamma * R * B * B.T * R + 2 * Q
    Rt = R.inv()
    X11 = A * Rt + Rt * A.T - gamma * B * B.T
    if mu is None:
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
    hypotheses = {f"{name} > 0": is_pd_exact(small["R"]),
                  f"{name} <= eps I": is_psd_exact(small["eps"] * sp.eye(small["R"].rows) - small["R"]),
                  "lambda_max(BB^T) <= 1": is_psd_exact(sp.eye(small["R"].rows) - small["B"] * small["B"].T)}
    cex = {name: exact_str(small["R"]), "B": exact_str(small["B"]), "eps": str(small["eps"]),
           "x": exact_str(small["witness_x"].T)[0],
           f"x^T(eps^2 BB^T - {name}BB^T{name})x": str(small["x^T(eps^2 BB^T - RBB^TR)x"]),
           f"lambda_max({name})": str(max(small["R"].eigenvals())),
           "hypotheses_exact": hypotheses,
           "embedded_in_corollary_instance": real,
           "smallest_dimension_with_violation": {"d": res["first"]["d"], "p": res["first"]["p"]},
           "impact": "the corollary's J* (eps^2 int ||B^T x~||^2) need not dominate Theorem %s's J*; "
                     "J_x <= J*_corollary must be checked on trajectories" % ("2" if nonlinear else "1")}
    exact_ok = (all(hypotheses.values()) and small["x^T(eps^2 BB^T - RBB^TR)x"] < 0)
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
    cases_sym = []
    for d in (1, 2, 3):
        R = sym_symmetric("r", d)
        x = sym_matrix("x", d, 1)
        eps = sp.Symbol("epsilon", positive=True)
        cases_sym.append(IdentityCase(f"d={d}", eps * scalar(x.T * x) - scalar(x.T * R * x),
                                      scalar(x.T * (eps * sp.eye(d) - R) * x)))
    instances = identity_outcome(cases_sym, "sympy", "d = 1..3, symbolic R, x, eps")
    sym = general_with_instances(jstar_x0_general(), instances,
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
