"""The result of a gain design: the gains of protocol (2) and the evidence for them."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gpc_verify.core import solverlog
from gpc_verify.core.verdict import Check, jsonable

__all__ = ["Design"]



@dataclass
class Design:
    """Gains of protocol (2) and the evidence for them.

    Attributes
    ----------
    method : str
        ``theorem1 | theorem2 | corollary1 | corollary2 | given``.
    gamma, epsilon : float or None
        Translation factor (Theorems 1-2) and gain factor (Corollaries 1-2).
    R : ndarray or None
        ``R`` (Theorem 1), ``P`` (Theorem 2), ``Rt^{-1}`` / ``Pt^{-1}`` (Corollaries 1/2),
        the audit certificate (given), or None when the audit found none.
    K_u, K_w : ndarray
        ``K_u = B^T R`` (p x d) and ``K_w = R B B^T R = K_u^T K_u`` (d x d).
    checks : list of Check
        A-posteriori numeric checks, each with its tolerance.
    solver : dict
        Solver name(s), status, objective, margins, route (``riccati`` / ``lmi``), timings.
    notes : list of str
    Rtilde : ndarray or None
        The corollaries' variable ``Rt`` or ``Pt``.
    mu : float
        Lipschitz constant used (Theorem 2 / Corollary 2), else 0.
    """

    method: str
    gamma: float | None
    epsilon: float | None
    R: np.ndarray | None
    K_u: np.ndarray
    K_w: np.ndarray
    checks: list[Check]
    solver: dict[str, Any]
    notes: list[str] = field(default_factory=list)
    Rtilde: np.ndarray | None = None
    mu: float = 0.0

    def __post_init__(self) -> None:
        # the SDP routes record each Clarabel solve themselves (gpc_verify.design.sdp); the Riccati routes here
        if "clarabel" not in str(self.solver.get("name", "")).lower():
            solverlog.record(self.solver)

    @property
    def ok(self) -> bool:
        """True when there is at least one check and every check passed."""
        return bool(self.checks) and all(c.passed for c in self.checks)

    def failed(self) -> list[Check]:
        """The checks that did not pass."""
        return [c for c in self.checks if not c.passed]

    def to_json(self) -> dict[str, Any]:
        """``{"method","gamma","epsilon","R","K_u","K_w","checks","solver","notes","Rtilde","mu"}``;
        matrices as nested lists, ``null`` where not applicable."""
        return jsonable({
            "method": self.method,
            "gamma": self.gamma,
            "epsilon": self.epsilon,
            "R": self.R,
            "K_u": self.K_u,
            "K_w": self.K_w,
            "checks": [c.to_json() for c in self.checks],
            "solver": self.solver,
            "notes": list(self.notes),
            "Rtilde": self.Rtilde,
            "mu": self.mu,
        })
