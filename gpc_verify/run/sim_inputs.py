"""Step 1 of a simulation: the inputs checked, every bad field named, the matrices symmetrised.

:func:`_validate` turns the agent (eq. (1)/(22)), the cost ``Q`` of eq. (2), the design
(``K_u``, ``K_w`` of protocol (2); ``R``, ``gamma``, ``epsilon`` of Theorem 1 / Corollary 1), the
initial states, the horizon and the integrator's options into one :class:`_Inputs`, or raises
:class:`~gpc_verify.core.errors.SpecError` naming the offending field.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.model import Agent, Topology

__all__ = ["RESET_RULES"]

RESET_RULES = ("one", "keep", "hold")
"""Protocol variants at switching instants: Section II's ``w = 1`` for a newly added edge (``"one"``);
no reset, every pair adapting (``"keep"``); no reset, only current edges adapting, so a removed edge
holds its weight until it is added again (``"hold"``)."""

_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


def _matrix(value: Any, fieldname: str, shape: tuple[int, int]) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SpecError(fieldname, "must be a matrix of numbers") from None
    if arr.ndim == 1 and shape[0] == 1:
        arr = arr.reshape(1, -1)
    if arr.shape != shape:
        raise SpecError(fieldname, f"has shape {' x '.join(map(str, arr.shape)) or 'scalar'}, "
                        f"expected {shape[0]} x {shape[1]}")
    if not np.all(np.isfinite(arr)):
        raise SpecError(fieldname, "contains non-finite numbers (nan or inf)")
    return arr


def _positive(value: Any, fieldname: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SpecError(fieldname, f"must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise SpecError(fieldname, f"must be a finite number > 0, got {value!r}")
    return v




@dataclass
class _Inputs:
    """Validated, symmetrised data of one run (the output of :func:`_validate`)."""

    A: np.ndarray
    B: np.ndarray
    N: int
    d: int
    horizon: float
    X0: np.ndarray
    Qs: np.ndarray               # symmetric part of Q (same quadratic form)
    Kws: np.ndarray              # symmetric part of K_w (same adaptation law)
    Rs: np.ndarray | None        # symmetric part of R (Theorem 1), None without a certificate
    M_xt: np.ndarray             # integrand matrix of J*_x(t): R B B^T R, or K_w without R
    gamma: float | None
    eps: float | None
    AT: np.ndarray               # A^T (row-vector form of e_i' = A e_i)
    K_u: np.ndarray              # the feedback gain of protocol (2), p x d
    F: Callable[[np.ndarray], np.ndarray] | None
    rtol: float
    atol: float
    method: str
    spi: int
    kw_psd: bool                 # K_w >= 0: weights are nondecreasing between resets
    reset: str                   # one of RESET_RULES
    notes: list[str]

    @property
    def wants_V(self) -> bool:
        """V of eq. (10) needs the certificate ``R`` and ``gamma``."""
        return self.Rs is not None and self.gamma is not None


def _validate(agent: Agent, Q: Any, design: Any, topology: Topology, x0: Any, horizon: Any, rtol: Any,
              atol: Any, method: str, samples_per_interval: Any, reset: str = "one") -> _Inputs:
    """Check every input and name the offending field (:class:`SpecError`)."""
    A = np.asarray(agent.A, float)
    B = np.asarray(agent.B, float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.size == 0:
        raise SpecError("agent.A", f"must be a square matrix, got shape {A.shape}")
    d = A.shape[0]
    if B.ndim != 2 or B.shape[0] != d or B.shape[1] == 0:
        raise SpecError("agent.B", f"has shape {B.shape}, expected ({d}, p)")
    p = B.shape[1]
    N = int(topology.n)
    try:
        hz = float(horizon)
    except (TypeError, ValueError):
        raise SpecError("simulation.horizon", f"must be a number, got {horizon!r}") from None
    if not (math.isfinite(hz) and hz > 0):
        raise SpecError("simulation.horizon", f"must be a finite number > 0, got {horizon!r}")
    try:
        X0 = np.array(x0, dtype=float)
    except (TypeError, ValueError):
        raise SpecError("initial.x0", "must be an N x d matrix of numbers (row i is agent i)") from None
    if X0.shape != (N, d):
        raise SpecError("initial.x0", f"has shape {X0.shape}, expected ({N}, {d}) = (agents, state dimension)")
    if not np.all(np.isfinite(X0)):
        raise SpecError("initial.x0", "contains non-finite numbers (nan or inf)")
    Qm = _matrix(Q, "cost.Q", (d, d))
    K_u = _matrix(design.K_u, "design.K_u", (p, d))
    K_w = _matrix(design.K_w, "design.K_w", (d, d))
    R = None if getattr(design, "R", None) is None else _matrix(design.R, "design.R", (d, d))
    gamma = getattr(design, "gamma", None)
    gamma = None if gamma is None else _positive(gamma, "design.gamma")
    eps = getattr(design, "epsilon", None)
    eps = None if eps is None else _positive(eps, "design.epsilon")
    rtol_f = _positive(rtol, "simulation.rtol")
    atol_f = _positive(atol, "simulation.atol")
    if method not in _METHODS:
        raise SpecError("simulation.method", f"unknown integrator {method!r}; choose one of {list(_METHODS)}")
    if (not isinstance(samples_per_interval, (int, np.integer)) or isinstance(samples_per_interval, bool)
            or samples_per_interval < 1):
        raise SpecError("simulation.samples_per_interval", f"must be an integer >= 1, got {samples_per_interval!r}")
    if reset not in RESET_RULES:
        raise SpecError("protocol.reset", f"must be one of {list(RESET_RULES)}, got {reset!r}")

    notes: list[str] = []
    Qs = (Qm + Qm.T) / 2
    Kws = (K_w + K_w.T) / 2
    if np.max(np.abs(K_w - K_w.T)) > 0:
        notes.append("K_w is not symmetric; the adaptation law uses its symmetric part (same quadratic form).")
    Rs = None if R is None else (R + R.T) / 2
    # J*_{x(t)} integrand: R B B^T R (Theorem 1) when R is given, else K_w
    if Rs is not None:
        M_xt = Rs @ B @ B.T @ Rs
        notes.append("J*_x(t) uses R B B^T R as in Theorem 1 (equal to K_w for Theorem-1 gains).")
        if not np.allclose(M_xt, Kws, rtol=1e-9, atol=1e-12 * max(1.0, np.max(np.abs(M_xt)))):
            notes.append("R B B^T R differs from the given K_w; J*_x(t) and vdot_formula use R B B^T R.")
    else:
        M_xt = Kws
        notes.append("design.R is None: J*_x(0) and V are unavailable; J*_x(t) uses K_w.")
    kw_psd = not bool(np.any(np.linalg.eigvalsh(Kws) < -1e-14 * max(1.0, float(np.max(np.abs(Kws))))))
    F = agent.f.numpy() if agent.f is not None else None
    return _Inputs(A=A, B=B, N=N, d=d, horizon=hz, X0=X0, Qs=Qs, Kws=Kws, Rs=Rs, M_xt=M_xt, gamma=gamma,
                   eps=eps, AT=A.T.copy(), K_u=K_u, F=F, rtol=rtol_f, atol=atol_f, method=method,
                   spi=int(samples_per_interval), kw_psd=kw_psd, reset=reset, notes=notes)
