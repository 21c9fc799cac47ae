"""Sanity of the declared Lipschitz constant ``mu`` of ``f`` (eq. (22), Theorem 2, Corollary 2).

Theorem 2 assumes ``||f(x) - f(y)|| <= mu ||x - y||`` for all ``x, y``; a design for a ``mu``
that is too small is void. The declared ``agent.lipschitz`` is therefore checked when a spec
is read:

1. **Symbolic bound.** When every component of ``f`` is built from the variables, constants,
   ``+ -``, products and quotients by constants, and the 1-Lipschitz functions
   ``sin cos tanh atan abs sat`` (integer powers only of constants), the rules
   ``L(a + b) <= L(a) + L(b)``, ``L(c a) = |c| L(a)``, ``L(g(a)) <= L(a)`` give a bound ``L_i``
   on each component, and ``||f(x) - f(y)|| <= sqrt(sum_i L_i^2) ||x - y||``. The bound is
   computed in exact rational arithmetic (constants enter as upper bounds of their absolute
   values); ``mu >= bound`` is then **proved**.
2. **Attack.** Otherwise (and always when the bound exceeds ``mu``) pairs ``(x, y)`` are
   sampled at several scales and separations, and the best ratios
   ``||f(x) - f(y)|| / ||x - y||`` are improved by local optimisation (Nelder-Mead). A ratio
   above ``mu`` is re-evaluated in 50-digit arithmetic (sympy) and, if confirmed, the spec is
   bad input: the :class:`~gpc_verify.core.errors.SpecError` names ``agent.lipschitz`` and gives the
   witness pair. A non-finite value of ``f`` at a sampled point names ``agent.f[i]``.

Without a violation and without a proof the declared constant is **not refuted** on the stated
number of pairs (seeded), which is what :class:`LipschitzReport` records.
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.core.errors import SpecError
from gpc_verify.core.tolerances import LIPSCHITZ_RATIO_ATOL, LIPSCHITZ_RATIO_RTOL
from gpc_verify.inputs.model import Nonlinearity

_ONE_LIPSCHITZ = {"sin", "cos", "tanh", "atan", "abs", "sat"}
SEED = 0
"""Seed of the attack (fixed, so a spec is accepted or refused the same way on every run)."""


@dataclass
class LipschitzReport:
    """Outcome of :func:`check_declared` for an accepted constant."""

    declared: float
    status: str                      # "proved" | "not refuted"
    bound: float | None              # the symbolic bound when available
    best_ratio: float | None         # largest ||f(x) - f(y)|| / ||x - y|| found by the attack
    pairs: int                       # pairs evaluated by the attack
    seed: int = SEED
    details: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"declared": self.declared, "status": self.status, "bound": self.bound,
                "best_ratio": self.best_ratio, "pairs": self.pairs, "seed": self.seed, **self.details}


# --------------------------------------------------------------------------------------
# symbolic bound
# --------------------------------------------------------------------------------------


def _has_variable(node: ast.AST) -> bool:
    return any(isinstance(n, ast.Name) and n.id.startswith("x") for n in ast.walk(node))


def _abs_upper(node: ast.AST) -> Fraction | None:
    """A rational upper bound of ``|value|`` of a constant subtree (50 significant digits, rounded up)."""
    from gpc_verify.inputs.model import _to_sympy

    try:
        expr = sp.Abs(_to_sympy(node, []))
        if expr.is_Rational:
            return Fraction(int(expr.p), int(expr.q))   # exact: literals enter as their decimals
        val = expr.evalf(50)
    except (ZeroDivisionError, ValueError, TypeError, OverflowError):
        return None
    if not val.is_finite or not val.is_real:
        return None
    q = Fraction(str(sp.Float(val, 50)))
    return q * (1 + Fraction(1, 10**40)) + Fraction(1, 10**45)


def _abs_lower(node: ast.AST) -> Fraction | None:
    """A rational lower bound of ``|value|`` of a constant subtree (for division)."""
    from gpc_verify.inputs.model import _to_sympy

    try:
        expr = sp.Abs(_to_sympy(node, []))
        if expr.is_Rational:
            return Fraction(int(expr.p), int(expr.q)) if expr != 0 else None
        val = expr.evalf(50)
    except (ZeroDivisionError, ValueError, TypeError, OverflowError):
        return None
    if not val.is_finite or not val.is_real:
        return None
    q = Fraction(str(sp.Float(val, 50))) * (1 - Fraction(1, 10**40)) - Fraction(1, 10**45)
    return q if q > 0 else None


def _lip(node: ast.AST) -> Fraction | None:
    """Upper bound of the Lipschitz constant of a scalar expression (2-norm on x), or None."""
    if isinstance(node, ast.Expression):
        return _lip(node.body)
    if not _has_variable(node):
        return Fraction(0) if _abs_upper(node) is not None else None   # a finite constant
    if isinstance(node, ast.Name):
        return Fraction(1)                      # |x_j - y_j| <= ||x - y||
    if isinstance(node, ast.UnaryOp):
        return _lip(node.operand)
    if isinstance(node, ast.Call):
        name = node.func.id  # type: ignore[attr-defined]
        return _lip(node.args[0]) if name in _ONE_LIPSCHITZ else None
    if isinstance(node, ast.BinOp):
        a, b, op = node.left, node.right, node.op
        if isinstance(op, (ast.Add, ast.Sub)):
            la, lb = _lip(a), _lip(b)
            return None if la is None or lb is None else la + lb
        if isinstance(op, ast.Mult):
            if not _has_variable(a):
                c, other = _abs_upper(a), _lip(b)
            elif not _has_variable(b):
                c, other = _abs_upper(b), _lip(a)
            else:
                return None
            return None if c is None or other is None else c * other
        if isinstance(op, ast.Div):
            if _has_variable(b):
                return None
            c, la = _abs_lower(b), _lip(a)
            return None if c is None or la is None else la / c
        if isinstance(op, ast.Pow):
            e = ast.literal_eval(ast.unparse(node.right))
            if e == 1:
                return _lip(a)
            if e == 0:
                return Fraction(0)
            return None
    return None


def symbolic_bound_squared(f: Nonlinearity) -> Fraction | None:
    """``sum_i L_i^2`` for the componentwise bounds ``L_i`` (exact), or None when unavailable."""
    total = Fraction(0)
    for tree in f._trees:
        li = _lip(tree)
        if li is None:
            return None
        total += li * li
    return total


# --------------------------------------------------------------------------------------
# attack
# --------------------------------------------------------------------------------------


def _ratios(F: Any, X: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    with np.errstate(all="ignore"):
        FX, FY = F(X), F(Y)
        num = np.linalg.norm(FX - FY, axis=1)
        den = np.linalg.norm(X - Y, axis=1)
        return num / den, FX, FY


def _special_points(d: int) -> np.ndarray:
    """All points with entries in {-1, 0, 1} for d <= 5 (3^5 = 243 points), else the origin and the
    +-unit vectors (2 d + 1 points)."""
    if d <= 5:
        grids = np.meshgrid(*([np.array([-1.0, 0.0, 1.0])] * d), indexing="ij")
        return np.stack([g.ravel() for g in grids], axis=1)
    eye = np.eye(d)
    return np.vstack([np.zeros((1, d)), eye, -eye])


def _exact_ratio(f: Nonlinearity, x: np.ndarray, y: np.ndarray) -> float | None:
    """``||f(x) - f(y)|| / ||x - y||`` at the binary values of x, y, in 50-digit arithmetic."""
    xs = sp.symbols(f"x1:{f.d + 1}", real=True)
    exprs = f.sympy(list(xs))
    try:
        fx = [sp.N(e.subs({s: sp.Rational(float(v)) for s, v in zip(xs, x)}), 50) for e in exprs]
        fy = [sp.N(e.subs({s: sp.Rational(float(v)) for s, v in zip(xs, y)}), 50) for e in exprs]
        num = sp.sqrt(sum((a - b) ** 2 for a, b in zip(fx, fy)))
        den = sp.sqrt(sum((sp.Rational(float(a)) - sp.Rational(float(b))) ** 2 for a, b in zip(x, y)))
        r = sp.N(num / den, 50)
    except (TypeError, ValueError, ZeroDivisionError):
        return None
    return float(r) if r.is_real and r.is_finite else None


def _require_finite(Z: np.ndarray, FZ: np.ndarray) -> None:
    bad = ~np.isfinite(FZ)
    if bad.any():
        row, comp = map(int, np.argwhere(bad)[0])
        raise SpecError(f"agent.f[{comp}]", f"is not finite ({FZ[row, comp]}) at x = "
                        f"{[float(v) for v in Z[row]]}; f must be defined (and Lipschitz) everywhere")


def check_declared(f: Nonlinearity, *, n_pairs: int = 3000, n_local: int = 4, seed: int = SEED,
                   fieldname: str = "agent.lipschitz") -> LipschitzReport:
    """Check the declared Lipschitz constant of ``f`` (eq. (22)); raise on a violation.

    Returns
    -------
    LipschitzReport
        ``status = "proved"`` when the exact symbolic bound is at most the declared constant,
        else ``"not refuted"`` on ``pairs`` sampled and locally optimised pairs (seed recorded).

    Raises
    ------
    SpecError
        ``agent.lipschitz`` with the witness pair when ``||f(x) - f(y)|| > mu ||x - y||`` is
        found (and confirmed at 50 digits); ``agent.f[i]`` when ``f`` is not finite at a point.
    """
    mu = float(f.lipschitz)
    d = f.d
    F = f.numpy()
    S = _special_points(d)
    with np.errstate(all="ignore"):
        FS = F(S)
    _require_finite(S, FS)
    b2 = symbolic_bound_squared(f)
    bound = None if b2 is None else math.sqrt(float(b2))
    if b2 is not None and b2 <= Fraction(mu) ** 2:
        return LipschitzReport(mu, "proved", bound, None, 0, seed,
                               {"method": "exact symbolic bound sqrt(sum_i L_i^2) <= mu"})
    rng = np.random.default_rng(seed)
    # the special points, each paired with a small and a unit step
    n_pairs = max(n_pairs, 2 * len(S))
    Xs, Ys = [S, S], [S + 1e-3 * rng.standard_normal(S.shape), S + rng.standard_normal(S.shape)]
    m = max(1, (n_pairs - 2 * len(S)))
    scales = rng.choice([0.1, 1.0, 10.0, 100.0], size=(m, 1))
    seps = rng.choice([1e-3, 1e-2, 0.1, 1.0, 10.0], size=(m, 1))
    X = scales * rng.standard_normal((m, d))
    Xs.append(X)
    Ys.append(X + seps * scales * rng.standard_normal((m, d)))
    X, Y = np.vstack(Xs), np.vstack(Ys)
    r, FX, FY = _ratios(F, X, Y)
    _require_finite(X, FX)
    _require_finite(Y, FY)
    r = np.where(np.isfinite(r), r, -np.inf)
    pairs = sampled = len(r)
    best = float(np.max(r))
    witness = (X[int(np.argmax(r))], Y[int(np.argmax(r))])
    # one acceptance threshold for the sampled pairs, the local searches and the verdict
    threshold = mu * (1 + LIPSCHITZ_RATIO_RTOL) + LIPSCHITZ_RATIO_ATOL
    local_searches = 0
    if best <= threshold:
        # local optimisation from the best sampled pairs
        from scipy.optimize import minimize

        def neg(z: np.ndarray) -> float:
            x, y = z[:d][None, :], z[d:][None, :]
            if np.linalg.norm(x - y) < 1e-8 * max(1.0, float(np.linalg.norm(x))):
                return 0.0
            rr, _, _ = _ratios(F, x, y)
            v = float(rr[0])
            return -v if math.isfinite(v) else 0.0

        for j in np.argsort(-r)[:n_local]:
            local_searches += 1
            res = minimize(neg, np.concatenate([X[j], Y[j]]), method="Nelder-Mead",
                           options={"maxfev": 100 * d, "xatol": 1e-10, "fatol": 1e-12})
            pairs += int(res.nfev)
            if -res.fun > best:
                best, witness = float(-res.fun), (res.x[:d], res.x[d:])
            if best > threshold:
                break
    if best > threshold:
        x, y = witness
        exact = _exact_ratio(f, x, y)
        if exact is not None and exact > mu:
            raise SpecError(fieldname, f"declared Lipschitz constant {mu:g} is violated: "
                            f"||f(x) - f(y)|| / ||x - y|| = {exact:.6g} at x = {[float(v) for v in x]}, "
                            f"y = {[float(v) for v in y]} (confirmed in 50-digit arithmetic); Theorem 2 "
                            "assumes ||f(x) - f(y)|| <= mu ||x - y|| for all x, y")
    status = "not refuted"
    return LipschitzReport(mu, status, bound, best, pairs, seed,
                           {"method": f"{pairs} sampled and locally optimised pairs (seed {seed})",
                            "tolerance": LIPSCHITZ_RATIO_RTOL, "sampled_pairs": sampled,
                            "local_searches": local_searches})
