"""Floating-point primitives and the a-posteriori checks shared by every numeric design.

Each check recomputes its quantity with numpy eigenvalues from the returned numbers and states
its tolerance (see :mod:`gpc_verify.core.tolerances`); no solver's report is ever taken as a pass.
"""

from __future__ import annotations

import numpy as np

from gpc_verify.core.tolerances import HURWITZ_RTOL, MARGIN_RTOL, POS_RTOL, SYM_RTOL
from gpc_verify.core.verdict import Check, check_gt, check_le, check_lt


def norm2(M: np.ndarray) -> float:
    """Spectral norm ``||M||_2`` (0 for an empty matrix)."""
    return float(np.linalg.norm(M, 2)) if M.size else 0.0


def scale_of(*mats: np.ndarray) -> float:
    """``max(1, ||M_1||_2, ...)``: the scale a relative tolerance is taken of."""
    return max([1.0] + [norm2(np.atleast_2d(m)) for m in mats])


def lmax(M: np.ndarray) -> float:
    """Largest eigenvalue of the symmetric part of ``M``."""
    return float(np.linalg.eigvalsh((M + M.T) / 2)[-1])


def lmin(M: np.ndarray) -> float:
    """Smallest eigenvalue of the symmetric part of ``M``."""
    return float(np.linalg.eigvalsh((M + M.T) / 2)[0])


def lmi_margin(A: np.ndarray, B: np.ndarray, Q: np.ndarray) -> float:
    """The margin ``delta`` of a strict LMI ``M <= -delta I`` (``MARGIN_RTOL`` times the data's scale)."""
    return MARGIN_RTOL * scale_of(A, B @ B.T, Q)


def symmetrize(R: np.ndarray, name: str) -> tuple[np.ndarray, Check]:
    """``(R + R^T)/2`` and the check that ``R`` was symmetric to ``SYM_RTOL`` before."""
    asym = float(np.max(np.abs(R - R.T))) if R.size else 0.0
    scale = max(1.0, float(np.max(np.abs(R))))
    c = check_le(f"{name} symmetric: max|{name} - {name}^T| / max(1, max|{name}|)", asym / scale, 0.0,
                 SYM_RTOL, "before symmetrizing", error_measure=True)
    return (R + R.T) / 2, c


def positive_check(R: np.ndarray, name: str) -> Check:
    """``R > 0``: ``lambda_min(R) >= POS_RTOL * max(1, ||R||_2)``."""
    return check_gt(f"{name} > 0: lambda_min({name})", lmin(R), 0.0, POS_RTOL * scale_of(R),
                    f"margin POS_RTOL * max(1, ||{name}||_2), POS_RTOL = {POS_RTOL:g}")


def hurwitz_check(Acl: np.ndarray, name: str, detail: str) -> Check:
    """``Acl`` Hurwitz: ``max Re lambda(Acl) <= -HURWITZ_RTOL * max(1, ||Acl||_2)``."""
    v = float(np.max(np.linalg.eigvals(Acl).real))
    return check_lt(f"{name} Hurwitz: max Re lambda", v, 0.0, HURWITZ_RTOL * scale_of(Acl), detail)


def gain_checks(R: np.ndarray, A: np.ndarray, B: np.ndarray, gamma: float, name: str) -> list[Check]:
    """Checks shared by every design: ``R > 0`` and ``A - gamma B B^T R`` Hurwitz.

    The second follows from either theorem's inequality: ``(A - gamma B B^T R)^T R + R(A - gamma
    B B^T R) = lhs - 2Q - gamma R B B^T R (- mu^2 I - RR) < 0``.
    """
    return [positive_check(R, name),
            hurwitz_check(A - gamma * B @ B.T @ R, f"A - gamma B B^T {name}",
                           "Lyapunov consequence of the theorem's inequality (proof of Theorem 1)")]


def inequality_check(lhs: np.ndarray, label: str, tol: float, detail: str = "") -> Check:
    """A non-strict matrix inequality ``lhs <= 0``: ``lambda_max(lhs) <= tol``."""
    return check_le(f"inequality {label}: lambda_max(lhs) <= 0", lmax(lhs), 0.0, tol, detail)


def gains(R: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``K_u = B^T R`` and ``K_w = R B B^T R = K_u^T K_u`` (Theorem 1)."""
    K_u = B.T @ R
    return K_u, K_u.T @ K_u
