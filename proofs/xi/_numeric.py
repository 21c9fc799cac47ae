"""Numeric generators and float linear algebra of the numeric checks.

Random SPD matrices, stabilizable pairs ``(A, B)``, the stabilizing Riccati solution of the
remark after Theorem 1 (independent of :mod:`gpc_verify.design.methods`), system matrices built to
satisfy the Riccati inequalities of Theorems 1-2 exactly, and all Hamiltonian solutions of
the Riccati equation.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import scipy.linalg as sla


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
    Deliberately independent of :mod:`gpc_verify.design.methods`, so the ledger cross-checks it."""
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
