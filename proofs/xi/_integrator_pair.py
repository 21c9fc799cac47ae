"""The closed-form two-agent integrator example.

Two scalar integrators on one edge under protocol (2) have a closed-form solution; it
refutes (16) (and Theorem 2's analogue) and gives ``J*`` as a function of ``gamma``.
:func:`integrator_pair_numeric` integrates the same example numerically as an independent check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp

from ._graphs import exact_basis
from ._setups import make_setup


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
