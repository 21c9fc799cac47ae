"""The matrix conditions of the paper, each written once.

Every function builds the left-hand side of one matrix inequality of Xi et al. from its data and
serves three kinds of numbers alike:

* float arrays (the numeric designs and their a-posteriori checks, :mod:`gpc_verify.design.methods`);
* numpy object arrays of :class:`fractions.Fraction` (the exact certificates,
  :mod:`gpc_verify.exact.certificates`): ``@`` on object arrays sums exact products, so the result is
  the exact rational matrix;
* cvxpy expressions in the unknowns (the LMIs of Corollaries 1-2 and of the audit of given
  gains): then the block matrices are assembled with a symmetrized ``cp.bmat``.

Identity and zero blocks take the kind of the data: exact when any argument is an object array,
float otherwise. Float results are bit-for-bit those of the expressions as printed in the
docstrings (the order of the operations is part of the definition).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np

from gpc_verify.inputs.method import RICCATI_METHODS, Method

__all__ = ["audit_lhs", "theorem1_lhs", "theorem2_lhs", "xi_hat", "xi_tilde"]


def _exact(*xs: Any) -> bool:
    return any(isinstance(x, np.ndarray) and x.dtype == object for x in xs)


def _eye(d: int, *like: Any) -> np.ndarray:
    """``I_d``, exact (``Fraction``) when any of ``like`` is an object array."""
    if _exact(*like):
        out = np.full((d, d), Fraction(0), dtype=object)
        for i in range(d):
            out[i, i] = Fraction(1)
        return out
    return np.eye(d)


def _zeros(d: int, *like: Any) -> np.ndarray:
    if _exact(*like):
        return np.full((d, d), Fraction(0), dtype=object)
    return np.zeros((d, d))


def _assemble(blocks: list[list[Any]]) -> Any:
    """``np.block`` for numbers, a symmetrized ``cp.bmat`` when any block is a cvxpy expression."""
    if not all(isinstance(b, np.ndarray) for row in blocks for b in row):
        import cvxpy as cp

        if any(isinstance(b, cp.Expression) for row in blocks for b in row):
            M = cp.bmat(blocks)
            return (M + M.T) / 2
    return np.block(blocks)


def theorem1_lhs(R: Any, A: Any, B: Any, Q: Any, gamma: Any) -> Any:
    """Left-hand side of Theorem 1's Riccati inequality, ``RA + A^T R - gamma R B B^T R + 2Q``.

    Theorem 1 asks for ``R = R^T > 0`` with this matrix ``<= 0``; the remark after it takes the
    stabilizing solution of the equation ``= 0``.
    """
    RB = R @ B
    return R @ A + A.T @ R - gamma * RB @ RB.T + 2 * Q


def theorem2_lhs(P: Any, A: Any, B: Any, Q: Any, gamma: Any, mu: Any) -> Any:
    """Left-hand side of Theorem 2, ``PA + A^T P - P(gamma B B^T - I)P + 2Q + mu^2 I``."""
    d = A.shape[0]
    I = _eye(d, P, A, B, Q)
    G = gamma * B @ B.T - I
    return P @ A + A.T @ P - P @ G @ P + 2 * Q + mu**2 * I


def xi_tilde(Rt: Any, A: Any, B: Any, Q: Any, gamma: Any) -> Any:
    """Corollary 1's matrix ``Xi~ = [[A Rt + Rt A^T - gamma B B^T, 2 Rt Q], [2 Q Rt, -2Q]]``.

    Its Schur complement is ``A Rt + Rt A^T - gamma B B^T + 2 Rt Q Rt``; with ``R = Rt^{-1}``,
    ``Xi~ < 0`` is equivalent to ``RA + A^T R - gamma R B B^T R + 2Q < 0`` (Theorem 1).
    ``Rt`` and ``gamma`` may be cvxpy expressions (then a symmetrized ``cp.bmat``).
    """
    return _assemble([[A @ Rt + Rt @ A.T - gamma * (B @ B.T), 2 * Rt @ Q],
                      [2 * Q @ Rt, -2 * Q]])


def xi_hat(Pt: Any, A: Any, B: Any, Q: Any, gamma: Any, mu: Any) -> Any:
    """Corollary 2's matrix
    ``Xi^ = [[A Pt + Pt A^T - gamma B B^T + I, 2 Pt Q, mu Pt], [2 Q Pt, -2Q, 0], [mu Pt, 0, -I]]``.

    Its Schur complement is ``A Pt + Pt A^T - gamma B B^T + I + 2 Pt Q Pt + mu^2 Pt Pt``; with
    ``P = Pt^{-1}``, ``Xi^ < 0`` is equivalent to Theorem 2's inequality holding strictly.
    ``Pt`` and ``gamma`` may be cvxpy expressions (then a symmetrized ``cp.bmat``).
    """
    d = A.shape[0]
    I, Z = _eye(d, Pt, A, B, Q), _zeros(d, Pt, A, B, Q)
    return _assemble([[A @ Pt + Pt @ A.T - gamma * (B @ B.T) + I, 2 * Pt @ Q, mu * Pt],
                      [2 * Q @ Pt, -2 * Q, Z],
                      [mu * Pt, Z, -I]])


def audit_lhs(form: str, A: Any, Q: Any, K_u: Any, R: Any, gamma: Any, mu: Any = 0) -> Any:
    """The theorem's inequality for given gains, ``K_w = K_u^T K_u`` fixed: linear in ``(R, gamma)``.

    ``form="theorem1"``: ``RA + A^T R - gamma K_u^T K_u + 2Q`` (Theorem 1 with ``K_u = B^T R``).
    ``form="theorem2"``: ``[[RA + A^T R - gamma K_u^T K_u + 2Q + mu^2 I, R], [R, -I]]``, the Schur
    complement form of Theorem 2, since ``P(gamma BB^T - I)P = gamma K_u^T K_u - PP`` when
    ``B^T P = K_u``.
    """
    if form not in RICCATI_METHODS:
        raise ValueError(f"audit_lhs: form must be 'theorem1' or 'theorem2', got {form!r}")
    d = A.shape[0]
    top = R @ A + A.T @ R - gamma * (K_u.T @ K_u) + 2 * Q
    if form == Method.THEOREM1:
        return _assemble([[top]])
    I = _eye(d, A, Q, K_u, R)
    return _assemble([[top + mu**2 * I, R], [R, -I]])
