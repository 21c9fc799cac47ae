"""Simulation of protocol (2) with the bookkeeping of the proof of Theorem 1.

The closed loop is eq. (1) (or eq. (22) when the agent has a nonlinearity ``f``) under the
adaptive protocol (2)::

    x_i' = A x_i + f(x_i) + B u_i,     u_i = K_u sum_{k in N_sigma,i} w_ik (x_k - x_i),
    w_ik' = (x_k - x_i)^T K_w (x_k - x_i)        for EVERY pair i != k.

Semantics (fixed from Section II and the proof of Theorem 1)
------------------------------------------------------------
* ``w_ik(0) = 1`` for every pair. The adaptation law runs for every pair: practical for
  neighbours, *virtual* otherwise -- the proof's ``V`` of eq. (10) and eq. (20) sum over all
  pairs. At a switching instant ``t_m`` the weight of every edge newly added (in
  ``G_sigma(t_m)`` but not in ``G_sigma(t_{m-1})``) is set to 1; persisting edges carry on;
  removed edges carry on as virtual ones. Consecutive intervals with the same graph reset
  nothing.
* Switching instants are integration breakpoints: each interval of
  :meth:`~gpc_verify.inputs.model.Topology.intervals` is integrated by its own ``solve_ivp`` call.
* ``J_x`` (eq. (2), via identity (14)), ``J*_{x(t)}`` (Theorem 1) and the Corollary-1
  integral are ODE states integrated along the trajectory, not quadratures of the output grid.

Numerics
--------
Integrating ``x`` directly loses the disagreement to cancellation when ``A`` is unstable (the
mean grows like ``e^{lambda t}`` while ``x_i - xbar`` stays O(1)). The state is therefore
centred: ``(xbar, E, w, accumulators)`` with rows ``e_i = x_i - xbar`` of ``E``::

    xbar' = A xbar + mean_j f(xbar + e_j),
    e_i'  = A e_i + f(xbar + e_i) - mean_j f(xbar + e_j) + B u_i,

with ``u`` computed from the exact differences ``e_k - e_i`` (``sum_i u_i = 0`` for
symmetric weights, so the mean of ``E`` stays zero in exact arithmetic). ``E`` is re-projected
to zero mean at every interval start (the removed mean is moved to ``xbar`` so ``x`` is
unchanged); the largest mean removed is reported in ``integrator["reprojection"]``.

Scale
-----
The right-hand side is vectorized over edges: no Python loop over agents or edges. With
``K_w = F^T diag(s) F`` (``F = K_u`` for the suite's designs, where ``K_w = K_u^T K_u``) a weight's
rate needs only the ``r`` numbers ``F e_i`` of its two agents, and the feedback ``B K_u (L_w E)_i``
is ``B (L_w Y)_i`` with ``Y = E K_u^T``, one sparse product with the current graph's incidence
matrix; the integrals of quadratic forms come from the ``d x d`` Gram matrix ``E^T E``. One
evaluation costs ``O(N d^2 + |E_union| r + |E_sigma| p)`` with work arrays reused between
evaluations. By default only the weights on the union of the edges of the switching set are ODE
states. A pair outside that union is never an edge, so
it is never reset and, with ``K_w >= 0``, its weight is nondecreasing: it enters ``V`` (eq. (10))
only through ``sum_p (gamma_p - w_p(t)) = sum_p (w_p(T) - w_p(t))``, and that sum follows from
one more accumulator, ``int (N sum_i e_i^T K_w e_i - sum_{tracked} w')`` (over unordered pairs,
``sum (x_i - x_k)^T K_w (x_i - x_k) = N sum_i e_i^T K_w e_i``). So ``V``, its jumps, ``J_x`` and
``J*`` are exact at the cost above. ``pair_weights=True`` tracks all
``N(N-1)/2`` pair weights and is kept as the reference (tests compare the two).

Steps
-----
:func:`simulate` is :func:`_validate` (inputs, fields named), :func:`_weights` (tracked
weights, incidence), :class:`_Dynamics` (right-hand side; stops on a non-finite or divergent
state), :func:`_integrate` (interval by interval, reset of newly added edges by
:func:`reset_added_edges`, bounded recording) and :func:`_bookkeeping` (J_x, J*, V, V').
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sps
from scipy.integrate import solve_ivp

from gpc_verify.core.errors import GpcError, SimulationBudgetExceeded, SimulationDiverged, SpecError
from gpc_verify.core.verdict import jsonable
from gpc_verify.inputs.model import Agent, Edge, Topology, laplacian

__all__ = [
    "DenseReference",
    "SimResult",
    "SimulationDiverged",
    "SimulationError",
    "pair_arrays",
    "pair_index",
    "pair_position",
    "reset_added_edges", "RESET_RULES",
    "simulate",
    "simulate_dense_reference",
]

RESET_RULES = ("one", "keep", "hold")
"""Protocol variants at switching instants: Section II's ``w = 1`` for a newly added edge (``"one"``);
no reset, every pair adapting (``"keep"``); no reset, only current edges adapting, so a removed edge
holds its weight until it is added again (``"hold"``)."""

_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
_EIGENBASIS_MAX_N = 300
"""Above this many agents ``vdot_formula`` uses the trace identity instead of a dense ``eigh`` (whose
``O(N^3)`` cost, and the ``O(N^2 d)`` change of basis per sample, would dominate the run)."""


_DENSE_INCIDENCE_MAX_N = 32
"""Up to this many agents the incidence matrix is held dense (scipy.sparse call overhead dominates)."""


_VDOT_CHUNK_ENTRIES = 4_000_000
"""``V'`` at the stored samples is computed for this many state entries at a time (about 32 MB)."""

_MAX_STORED_ENTRIES = 5e7
"""At most this many stored numbers (400 MB) in the recorded trajectory; beyond, it is decimated."""

DEFAULT_MAX_SAMPLES = 200_000
"""Default cap on stored samples (time points) of one run."""

DIVERGENCE_BOUND = 1e100
"""A run stops as divergent when a disagreement component ``|e_i|`` or a weight exceeds this
(well below the overflow of the squares in ``w' = d^T K_w d``); the mean is not bounded."""

_AUTO_PAIRS_MAX = 500_000
"""Aggregate mode falls back to all pairs (indefinite ``K_w``) only up to this many pairs."""

_PAIRS_MAX = 1_000_000
"""``pair_weights=True`` refuses more pairs than this (the integrator holds about 13 copies of the state)."""


class SimulationError(GpcError):
    """The integrator failed (``solve_ivp`` status < 0) on some switching interval."""


# --------------------------------------------------------------------------------------
# pairs
# --------------------------------------------------------------------------------------


def pair_arrays(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays ``(I, K)`` of all pairs ``i < k`` of ``n`` agents in lexicographic order."""
    i, k = np.triu_indices(n, 1)
    return i.astype(np.intp), k.astype(np.intp)


def pair_position(n: int, i: np.ndarray | int, k: np.ndarray | int) -> np.ndarray | int:
    """Position of pair ``(i, k)``, ``i < k`` (0-based), in the lexicographic order of :func:`pair_arrays`."""
    i = np.asarray(i)
    k = np.asarray(k)
    p = i * (2 * n - i - 1) // 2 + (k - i - 1)
    return int(p) if p.ndim == 0 else p.astype(np.intp)


def pair_index(n: int) -> dict[tuple[int, int], int]:
    """The mapping ``(i, k) -> p`` of pairs ``i < k`` (0-based) to columns of :attr:`SimResult.w`."""
    I, K = pair_arrays(n)
    return {(int(a), int(b)): p for p, (a, b) in enumerate(zip(I, K))}


def _incidence(n: int, I: np.ndarray, K: np.ndarray) -> sps.csr_matrix:
    """Oriented incidence (m x n): row of edge (i, k) has +1 at i and -1 at k; ``L_w = Inc^T W Inc``."""
    m = len(I)
    rows = np.repeat(np.arange(m), 2)
    cols = np.column_stack([I, K]).ravel()
    vals = np.tile([1.0, -1.0], m)
    return sps.csr_matrix((vals, (rows, cols)), shape=(m, n))


# --------------------------------------------------------------------------------------
# result
# --------------------------------------------------------------------------------------


@dataclass
class SimResult:
    """Sampled trajectory of protocol (2) with the quantities of Theorem 1's proof.

    The time grid ``t`` is non-decreasing: every switching instant appears twice, once as the
    last sample of the ending interval (before the reset of newly added edges) and once as the
    first sample of the next one (after it), so weights and ``V`` show their jumps.

    Attributes
    ----------
    t, sigma, interval : (T,) arrays
        Sample times, graph index ``sigma(t)`` and interval index of every sample.
    x, xbar, e : (T, N, d), (T, d), (T, N, d)
        States ``x_i``, the mean ``xbar`` and the disagreement ``e_i = x_i - xbar`` (integrated
        directly, so accurate even when ``x`` is dominated by an unstable mean).
    w : (T, P) array or None
        Weights of all pairs ``i < k`` (lexicographic, see :func:`pair_index`) when
        ``pair_weights=True``; None in the default aggregate mode.
    tracked_pairs, w_tracked
        The pairs whose weights were ODE states (all pairs, or the union of the switching set's
        edges by default) and their sampled weights (T, M).
    J_x : (T,)
        ``J_x(t) = int_0^t (1/N) sum_i sum_k (x_k-x_i)^T Q (x_k-x_i) = int 2 sum_i e_i^T Q e_i``
        (eq. (2), identity (14)).
    J_star_x0 : float or None
        ``x(0)^T ((I - 11^T/N) (x) R) x(0)`` (Theorem 1; needs ``R``).
    J_star_xt : (T,) or None
        ``gamma int x^T ((I - 11^T/N) (x) R B B^T R) x`` (Theorem 1; ``K_w`` in place of
        ``R B B^T R`` when ``R`` is None; needs ``gamma``).
    J_star : (T,) or None
        ``J*_{x(0)} + J*_{x(t)}(t)``.
    J_star_corollary : (T,) or None
        ``eps sum_i ||e_i(0)||^2 + gamma eps^2 int sum_i ||B^T e_i||^2`` (Corollary 1), when
        ``epsilon`` and ``gamma`` are given.
    V, V_terms : (T,), (T, 3) or None
        ``V`` of eq. (10) and its three terms ``V1 = sum_i e_i^T R e_i``,
        ``V2 = sum_{edges of G_sigma(t)} (w - 1)^2``,
        ``V3 = (2 gamma / N) sum_pairs (gamma_p - w_p(t))`` with ``gamma_p`` the supremum of
        ``w_p`` over the run (``gamma_ik_choice``). Needs ``R``, ``gamma`` and pair weights.
    untracked_growth : (T,) or None
        Default mode: ``sum over the untracked pairs of (w_p(t) - 1)`` (they are never reset),
        integrated as ``int (N sum_i e_i^T K_w e_i - sum_tracked w')``; None with ``pair_weights``.
    V_jumps : list of dict
        ``{"t", "before", "after"}`` at each switching instant.
    max_increase_between_switches : float or None
        Largest increase of ``V`` between consecutive samples of one interval (the proof says
        ``<= 0``; reported, not asserted).
    vdot_actual : (T,) or None
        ``dV/dt`` from the state: ``2 sum e_i^T R e_i' + 2 sum_edges (w-1) w' -
        (2 gamma / N) sum_pairs w_p'`` (eq. (11)). Needs ``R`` and ``gamma``.
    vdot_formula : (T,) or None
        The paper's expression after eq. (13),
        ``sum_{i>=2} xt_i^T (RA + A^T R - 2(lambda_i + gamma) R B B^T R) xt_i``, with an
        orthonormal eigenbasis of the current ``L_{sigma,0}`` (linear agents only).
    disagreement : (T,)
        ``max_i ||x_i - xbar||_inf``.
    gamma_ik : (M,) or None
        The upper bounds ``gamma_ik`` used in ``V3`` for the tracked pairs: the largest computed
        sample of each weight (interval ends are samples, and ``w`` is nondecreasing between
        resets when ``K_w >= 0``, so this is the supremum over the run). Untracked pairs (default
        mode) are never reset, so their supremum is their final weight and enters ``V3`` through
        the aggregate.
    integrator : dict
        ``method``, ``rtol``, ``atol``, ``reprojection`` (largest mean removed from ``E`` at an
        interval start), coordinates, tracked weights, basis used by ``vdot_formula``.
    n_rhs : int
        Right-hand-side evaluations made by ``solve_ivp`` (the post-run evaluations for
        ``vdot_actual`` are not counted).
    signal, seed
        Graph index of each interval and the topology's seed.
    notes : list of str
        Modelling choices that apply to this run (e.g. ``R B B^T R`` vs ``K_w``).
    """

    t: np.ndarray
    x: np.ndarray
    xbar: np.ndarray
    e: np.ndarray
    sigma: np.ndarray
    interval: np.ndarray
    w: np.ndarray | None
    tracked_pairs: list[Edge]
    w_tracked: np.ndarray
    J_x: np.ndarray
    J_star_x0: float | None
    J_star_xt: np.ndarray | None
    J_star: np.ndarray | None
    J_star_corollary: np.ndarray | None
    V: np.ndarray | None
    V_terms: np.ndarray | None
    V_jumps: list[dict[str, float]]
    max_increase_between_switches: float | None
    vdot_actual: np.ndarray | None
    vdot_formula: np.ndarray | None
    disagreement: np.ndarray
    horizon: float
    gamma_ik: np.ndarray | None = None
    untracked_growth: np.ndarray | None = None
    gamma_ik_choice: str = "sup over run"
    integrator: dict[str, Any] = field(default_factory=dict)
    n_rhs: int = 0
    signal: list[int] = field(default_factory=list)
    seed: int | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def max_weight(self) -> float:
        """Largest weight reached over the run by any tracked pair: the edges of the switching set
        by default, every pair (virtual weights of never-adjacent pairs included) with ``pair_weights``."""
        return float(np.max(self.w_tracked)) if self.w_tracked.size else 1.0

    def sum_sup_weights(self) -> float:
        """``sum over all pairs of sup_t w_ik`` (untracked pairs are never reset: their sup is their
        final weight, summed through :attr:`untracked_growth`)."""
        s = float(np.sum(self.w_tracked.max(axis=0)))
        if self.untracked_growth is not None:
            s += float(self.integrator.get("untracked_pairs", 0)) + float(self.untracked_growth[-1])
        return s

    def edge_weights(self, edges: Sequence[Edge]) -> np.ndarray:
        """Sampled weights ``(T, len(edges))`` of the given pairs ``(i, k)`` (0-based, either order).

        Every edge of the switching set is tracked in both modes, so this works for them always;
        other pairs only with ``pair_weights=True`` (``KeyError`` otherwise).
        """
        where = self.__dict__.get("_tracked_index")
        if where is None:
            where = {e: j for j, e in enumerate(self.tracked_pairs)}
            self.__dict__["_tracked_index"] = where
        cols = [where[(min(i, k), max(i, k))] for i, k in edges]
        return self.w_tracked[:, cols]

    def to_json(self) -> dict[str, Any]:
        """The CLI contract: final values (floats), ``null`` where not applicable."""

        def last(a: np.ndarray | None) -> float | None:
            return None if a is None else float(a[-1])

        out = {
            "horizon": float(self.horizon),
            "J_x": last(self.J_x),
            "J_star": last(self.J_star),
            "J_star_x0": None if self.J_star_x0 is None else float(self.J_star_x0),
            "J_star_xt": last(self.J_star_xt),
            "J_star_corollary": last(self.J_star_corollary),
            "disagreement_final": float(self.disagreement[-1]),
            "max_weight": self.max_weight,
            "lyapunov": {
                "max_increase_between_switches": (None if self.max_increase_between_switches is None
                                                  else float(self.max_increase_between_switches)),
                "jumps": [{"t": float(j["t"]), "before": float(j["before"]), "after": float(j["after"])}
                          for j in self.V_jumps],
            },
            "signal": [int(s) for s in self.signal],
            "seed": self.seed,
            "integrator": {"method": self.integrator.get("method"),
                           "rtol": self.integrator.get("rtol"),
                           "atol": self.integrator.get("atol")},
        }
        return jsonable(out)

    def write_csv(self, directory: str | os.PathLike[str]) -> list[Path]:
        """Write ``trajectory.csv`` (t, sigma, x_i_j, J_x, J*_x(t), J*, V), ``weights.csv``
        (tracked weights) and ``lyapunov_jumps.csv`` into ``directory``; return the paths.

        Agents and components are 1-based in column names (``x3_2`` is component 2 of agent 3).
        """
        d_ = Path(directory)
        d_.mkdir(parents=True, exist_ok=True)
        T, N, d = self.x.shape
        paths = []

        def col(a: np.ndarray | None) -> np.ndarray:
            return np.full(T, np.nan) if a is None else np.asarray(a, float)

        p = d_ / "trajectory.csv"
        header = (["t", "sigma"] + [f"x{i + 1}_{j + 1}" for i in range(N) for j in range(d)]
                  + ["J_x", "J_star_xt", "J_star", "V", "disagreement"])
        with p.open("w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow(header)
            body = np.column_stack([self.t, self.sigma, self.x.reshape(T, N * d), self.J_x,
                                    col(self.J_star_xt), col(self.J_star), col(self.V), self.disagreement])
            for j, row in enumerate(body):
                wr.writerow([repr(float(row[0])), int(self.sigma[j])] + [_fmt(v) for v in row[2:]])
        paths.append(p)

        p = d_ / "weights.csv"
        with p.open("w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow(["t", "sigma"] + [f"w{i + 1}_{k + 1}" for i, k in self.tracked_pairs])
            for j in range(T):
                wr.writerow([repr(float(self.t[j])), int(self.sigma[j])] + [_fmt(v) for v in self.w_tracked[j]])
        paths.append(p)

        p = d_ / "lyapunov_jumps.csv"
        with p.open("w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow(["t", "before", "after"])
            for jmp in self.V_jumps:
                wr.writerow([_fmt(jmp["t"]), _fmt(jmp["before"]), _fmt(jmp["after"])])
        paths.append(p)
        return paths


def _fmt(v: float) -> str:
    v = float(v)
    return repr(v) if math.isfinite(v) else ""


# --------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------
# the engine, step 1: validate
# --------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------
# step 2: which weights are ODE states
# --------------------------------------------------------------------------------------


@dataclass
class _Graph:
    """Per-graph precomputation: positions of its edges among the tracked weights, incidence."""

    edges: tuple[Edge, ...]
    pos: np.ndarray          # (m,) positions in the tracked weight vector
    inc_T: Any               # (N, m) transpose of the oriented incidence (sparse; dense when tiny)
    edge_set: frozenset[Edge]
    mask: np.ndarray | None = None   # reset "hold": 1 on the graph's edges, 0 elsewhere (only edges adapt)
    I: np.ndarray = field(default_factory=lambda: np.zeros(0, np.intp))   # (m,) first node of each edge
    K: np.ndarray = field(default_factory=lambda: np.zeros(0, np.intp))   # (m,) second node, I < K


@dataclass
class _Weights:
    """The tracked weights: all pairs (``mode == "pairs"``) or the union of the switching set's
    edges with the remaining pairs in aggregate (``mode == "aggregate"``)."""

    mode: str
    tracked: list[Edge]
    I_tr: np.ndarray
    K_tr: np.ndarray
    graphs: list[_Graph]
    positions: Callable[[Sequence[Edge]], np.ndarray]
    n_untracked: int         # pairs whose weights are only tracked through their sum

    @property
    def M(self) -> int:
        return len(self.tracked)


def _edge_arrays(N: int, g: Sequence[Edge]) -> tuple[np.ndarray, np.ndarray]:
    """The edges of one graph as index arrays ``(I, K)`` with ``I < K``, in the graph's order."""
    arr = np.asarray(g, dtype=np.intp).reshape(-1, 2)
    return np.minimum(arr[:, 0], arr[:, 1]), np.maximum(arr[:, 0], arr[:, 1])


def _weights(inp: _Inputs, topology: Topology, pair_weights: bool) -> _Weights:
    """Choose the tracked weights and precompute each graph's incidence (eq. (3): ``L_w = Inc^T W Inc``)."""
    N = inp.N
    mode = "pairs" if pair_weights else "aggregate"
    if mode == "aggregate" and inp.wants_V and not inp.kw_psd:
        # an indefinite K_w lets untracked weights decrease, so their supremum (gamma_ik of V's
        # third term) is not their final value and the aggregate would not give V exactly
        if N * (N - 1) // 2 <= _AUTO_PAIRS_MAX:
            mode = "pairs"
            inp.notes.append("K_w is indefinite: all pair weights are tracked so that gamma_ik in V is exact.")
        else:
            inp.notes.append("K_w is indefinite: V uses the untracked weights' final values as their "
                             "supremum (exact only when they are nondecreasing).")
    positions: Callable[[Sequence[Edge]], np.ndarray]
    if mode == "pairs" and N * (N - 1) // 2 > _PAIRS_MAX:
        raise SpecError("simulation.pair_weights", f"{N * (N - 1) // 2} pairs exceed the limit {_PAIRS_MAX} "
                        f"for tracking every pair; the default (pair_weights=False) gives the same V")
    graph_arrays = [_edge_arrays(N, g) for g in topology.graphs]
    if mode == "pairs":
        I_tr, K_tr = pair_arrays(N)

        def positions(edges: Sequence[Edge]) -> np.ndarray:
            if not edges:
                return np.zeros(0, np.intp)
            arr = np.asarray(edges, dtype=np.intp)
            return np.asarray(pair_position(N, arr[:, 0], arr[:, 1]), np.intp).reshape(-1)
    else:
        # the union of the edges, as codes i N + k (i < k) sorted: the lexicographic order of the pairs
        codes = np.unique(np.concatenate([I * N + K for I, K in graph_arrays]))
        I_tr, K_tr = (codes // N).astype(np.intp), (codes % N).astype(np.intp)

        def positions(edges: Sequence[Edge]) -> np.ndarray:
            if not edges:
                return np.zeros(0, np.intp)
            arr = np.asarray(edges, dtype=np.intp).reshape(-1, 2)
            return np.searchsorted(codes, arr[:, 0] * N + arr[:, 1]).astype(np.intp)
    tracked: list[Edge] = list(zip(I_tr.tolist(), K_tr.tolist()))

    graphs: list[_Graph] = []
    for I_g, K_g in graph_arrays:
        edges = tuple(zip(I_g.tolist(), K_g.tolist()))   # pairs i < k
        inc_T = _incidence(N, I_g, K_g).T.tocsr()
        if N <= _DENSE_INCIDENCE_MAX_N:
            inc_T = inc_T.toarray()   # same matrix; numpy beats scipy.sparse call overhead when tiny
        pos_g = (np.asarray(pair_position(N, I_g, K_g), np.intp).reshape(-1) if mode == "pairs"
                 else np.searchsorted(codes, I_g * N + K_g).astype(np.intp))
        mask = None
        if inp.reset == "hold":
            mask = np.zeros(len(tracked))
            mask[pos_g] = 1.0
        graphs.append(_Graph(edges, pos_g, inc_T, frozenset(edges), mask, I_g, K_g))
    return _Weights(mode, tracked, I_tr, K_tr, graphs, positions, N * (N - 1) // 2 - len(tracked))


def added_edge_positions(w: _Weights, previous: _Graph, current: _Graph) -> np.ndarray:
    """Positions (among the tracked weights) of the edges of ``current`` that are not in ``previous``."""
    return w.positions([e for e in current.edges if e not in previous.edge_set])


def reset_added_edges(W: np.ndarray, added: np.ndarray) -> None:
    """Weights of newly added edges at a switching instant ``t_m``, in place (Section II).

    ``W`` is the tracked weight vector at ``t_m``, ``added`` the positions of the edges in
    ``G_sigma(t_m)`` but not in ``G_sigma(t_{m-1})``: each restarts from 1. Persisting edges
    carry on, removed edges carry on as virtual ones (nothing to do for them here).
    """
    W[added] = 1.0


# --------------------------------------------------------------------------------------
# step 3: the right-hand side
# --------------------------------------------------------------------------------------


class _Stop(Exception):
    """Raised inside the right-hand side to end the integration of a non-finite or divergent state."""

    def __init__(self, t: float, what: str) -> None:
        super().__init__(what)
        self.t = t
        self.what = what


def _factor_kw(Kws: np.ndarray, K_u: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(F, s, shared)`` with ``K_w = F^T diag(s) F`` for the adaptation law of protocol (2).

    When ``K_w = K_u^T K_u`` to round-off (``8 eps`` relative; every design of the suite has
    ``K_u = B^T R``, ``K_w = R B B^T R``), ``F = K_u`` and ``s = 1``: ``shared``, the same ``p``
    numbers per agent give the weights' rates and the feedback. Otherwise ``F`` holds the
    eigenvectors of ``K_w`` and ``s`` its eigenvalues (all ``d`` of them, so nothing is dropped).
    """
    KtK = K_u.T @ K_u
    scale = max(float(np.max(np.abs(Kws))), float(np.max(np.abs(KtK))), np.finfo(float).tiny)
    if float(np.max(np.abs(Kws - KtK))) <= 8.0 * np.finfo(float).eps * scale:
        return np.ascontiguousarray(K_u, dtype=float), np.ones(K_u.shape[0]), True
    s, V = np.linalg.eigh(Kws)
    return np.ascontiguousarray(V.T), s, False


class _Dynamics:
    """Right-hand side of the centred closed loop (module docstring) with the accumulators.

    State layout: ``xbar`` (d), ``E`` (N d), tracked weights (M), then the accumulators
    ``int sum e^T Q e``, ``int sum e^T M_xt e``, ``int sum ||B^T e||^2`` and, in aggregate mode,
    ``int (sum over untracked pairs of w')``: the sum over all unordered pairs,
    ``N sum_i e_i^T K_w e_i``, less the tracked pairs' rates.
    """

    def __init__(self, inp: _Inputs, w: _Weights, divergence_bound: float, max_rhs: int | None = None) -> None:
        self.inp, self.w = inp, w
        self.max_rhs = max_rhs
        self.n_rhs = 0
        d, N = inp.d, inp.N
        self.oE, self.oW = d, d + N * d
        self.oA = self.oW + w.M
        self.n_acc = 4 if w.mode == "aggregate" else 3
        self.ny = self.oA + self.n_acc
        self.bound = divergence_bound
        self.Fw, self.sw, self.shared = _factor_kw(inp.Kws, inp.K_u)
        r = self.Fw.shape[0]
        # work arrays reused by every evaluation (the returned derivative is always a new array)
        self._DZ = np.empty((r, w.M))
        self._DZk = np.empty((r, w.M))
        self._BT = inp.B.T.copy()
        # the accumulators are traces against the Gram matrix E^T E: (Q, M_xt, B B^T, K_w)
        self._acc_mats = np.stack([inp.Qs, inp.M_xt, inp.B @ inp.B.T, inp.Kws]).reshape(4, d * d)

    def parts(self, y: np.ndarray, G: _Graph,
              out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Derivatives of (xbar, E, tracked w, accumulators) (eq. (1)/(22) under protocol (2)).

        Written into ``out`` (a new array of the state's size when None) and returned as views of
        it. Cost ``O(N d^2 + M r + m p)`` for ``M`` tracked weights, ``m`` edges of the current
        graph, ``K_w = F^T diag(s) F`` with ``F`` of ``r`` rows (``F = K_u``, ``r = p``, for
        Theorem-1 gains ``K_w = K_u^T K_u``) and ``p`` inputs:

        * ``w_ik' = (e_i - e_k)^T K_w (e_i - e_k) = sum_j s_j ((F e_i)_j - (F e_k)_j)^2``, from
          the ``r`` numbers ``F e_i`` per agent gathered over the tracked pairs;
        * ``B u_i = -B K_u (L_{sigma,w} E)_i = -B (L_{sigma,w} Y)_i`` with ``Y = E K_u^T``
          (``p`` numbers per agent): one sparse product with the incidence of the current graph;
        * the four accumulators are traces against the ``d x d`` Gram matrix ``E^T E``.
        """
        inp, d, N = self.inp, self.inp.d, self.inp.N
        if out is None:
            out = np.empty(self.ny)
        xdot = out[:d]
        Edot = out[self.oE:self.oW].reshape(N, d)
        wdot = out[self.oW:self.oA]
        acc = out[self.oA:]
        xbar = y[:d]
        E = y[self.oE:self.oW].reshape(N, d)
        W = y[self.oW:self.oA]
        ET = E.T
        ZT = self.Fw @ ET                            # (r, N): F e_i for every agent
        DZ = self._DZ
        np.take(ZT, self.w.I_tr, axis=1, out=DZ)
        np.subtract(DZ, np.take(ZT, self.w.K_tr, axis=1, out=self._DZk), out=DZ)   # F (e_i - e_k), i < k
        if DZ.shape[0] == 1:
            np.multiply(DZ[0], DZ[0], out=wdot)      # w_ik' = (x_k - x_i)^T K_w (x_k - x_i), eq. (2)
            if self.sw[0] != 1.0:
                wdot *= self.sw[0]
        else:
            np.multiply(DZ, DZ, out=self._DZk)
            np.matmul(self.sw, self._DZk, out=wdot)
        if G.mask is not None:
            wdot *= G.mask                           # reset "hold": absent edges do not adapt
        if self.shared:
            DY = np.take(DZ, G.pos, axis=1)          # K_u (e_i - e_k) on the graph's edges
        else:
            YT = inp.K_u @ ET
            DY = np.take(YT, G.I, axis=1)
            DY -= np.take(YT, G.K, axis=1)
        DY *= np.take(W, G.pos)
        LY = G.inc_T @ (DY[0] if DY.shape[0] == 1 else DY.T)   # L_{sigma,w} E K_u^T
        np.matmul(E, inp.AT, out=Edot)
        Edot -= LY.reshape(N, -1) @ self._BT         # e_i' = A e_i + B u_i, u_i = -K_u (L_w E)_i
        if inp.F is not None:
            FX = inp.F(xbar[None, :] + E)
            mF = FX.mean(axis=0)
            Edot += FX - mF
            xdot[:] = inp.A @ xbar + mF
        else:
            xdot[:] = inp.A @ xbar
        gram = (ET @ E).reshape(d * d)
        np.matmul(self._acc_mats[:self.n_acc], gram, out=acc)   # sum_i e_i^T M e_i = trace(M E^T E)
        if self.n_acc == 4:
            # untracked pairs are never edges: under "hold" they do not adapt at all
            acc[3] = 0.0 if G.mask is not None else N * acc[3] - wdot.sum()
        return xdot, Edot, wdot, acc

    def segment_rates(self, Ys: np.ndarray, G: _Graph) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """At the samples ``Ys`` (S, ny) of one interval on graph ``G``: ``E'`` (S, N, d), the rates
        ``w'`` of the graph's edges (S, m) and ``sum over all pairs of w'`` (S,), as :meth:`parts`
        computes them, vectorized over the samples (for ``V'`` of eq. (11)).

        The sum over all unordered pairs is ``N sum_i e_i^T K_w e_i - s^T K_w s`` with
        ``s = sum_i e_i`` (an identity; ``s = 0`` up to round-off, and the aggregate mode drops it
        as the integrated accumulator does); under ``reset = "hold"`` only the edges adapt.
        """
        inp, d, N = self.inp, self.inp.d, self.inp.N
        S = Ys.shape[0]
        xbar = Ys[:, :d]
        E = Ys[:, self.oE:self.oW].reshape(S, N, d)
        W = Ys[:, self.oW:self.oA]
        Z = E @ self.Fw.T                            # (S, N, r)
        DZ = Z[:, G.I] - Z[:, G.K]
        wdot_g = (DZ * DZ) @ self.sw                 # (S, m)
        Y = Z if self.shared else E @ inp.K_u.T      # (S, N, p)
        DY = (Y[:, G.I] - Y[:, G.K]) * W[:, G.pos][:, :, None]
        m, p = DY.shape[1], DY.shape[2]
        LY = (G.inc_T @ DY.transpose(1, 0, 2).reshape(m, S * p)).reshape(N, S, p).transpose(1, 0, 2)
        Edot = E @ inp.AT - LY @ self._BT
        if inp.F is not None:
            FX = inp.F((xbar[:, None, :] + E).reshape(S * N, d)).reshape(S, N, d)
            Edot += FX - FX.mean(axis=1, keepdims=True)
        if inp.reset == "hold":
            sum_pairs = wdot_g.sum(axis=1)
        else:
            sum_pairs = N * _qsum(E, inp.Kws, axes=(1, 2))
            if self.w.mode == "pairs":
                s_ = E.sum(axis=1)
                sum_pairs = sum_pairs - ((s_ @ inp.Kws) * s_).sum(axis=1)
        return Edot, wdot_g, sum_pairs


    def rhs(self, G: _Graph) -> Callable[[float, np.ndarray], np.ndarray]:
        """``y' = rhs(t, y)`` on one graph; stops on a non-finite or divergent state."""
        oE, oA, ny, bound = self.oE, self.oA, self.ny, self.bound

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            self.n_rhs += 1
            if self.max_rhs is not None and self.n_rhs > self.max_rhs:
                raise SimulationBudgetExceeded(f"the run needs more than {self.max_rhs} right-hand-side "
                                               f"evaluations (stopped at t = {t:.6g})")
            out = np.empty(ny)
            self.parts(y, G, out)
            if not np.isfinite(out).all():
                raise _Stop(t, "non-finite state")
            body = y[oE:oA]
            size = max(float(body.max()), -float(body.min())) if body.size else 0.0
            if size > bound:
                raise _Stop(t, f"state past the divergence bound {bound:.0e} (max |e_i|, |w_ik| = {size:.3e})")
            return out
        return rhs


# --------------------------------------------------------------------------------------
# step 4: integrate interval by interval
# --------------------------------------------------------------------------------------


@dataclass
class _Run:
    """Output of :func:`_integrate`: the stored samples and the per-interval quantities that
    :func:`_bookkeeping` needs exactly even when the stored samples are decimated."""

    t: np.ndarray
    Y: np.ndarray                    # (T, ny) stored samples
    sigma: np.ndarray
    interval: np.ndarray
    ivs: list[tuple[float, float, int]]
    nfev: int
    max_mean_removed: float
    w_sup: np.ndarray                # (M,) max over all computed samples of each tracked weight
    # per interval, over all computed samples: V without its constant part at the first and last
    # sample, and its largest increase between consecutive samples (None without R and gamma)
    v_first: list[float]
    v_last: list[float]
    v_max_increase: list[float | None]
    computed_samples: int
    stored_interior: int | None      # stored samples per interval when decimated (None: all)
    interval_stride: int


def _recording_plan(n_iv: int, spi: int, ny: int, max_samples: int) -> tuple[np.ndarray, int, int | None]:
    """Which computed samples are stored: ``(indices within an interval, interval stride, k)``.

    All ``n_iv (spi + 1)`` samples are stored when they fit in ``max_samples`` samples and in
    ``_MAX_STORED_ENTRIES`` numbers; otherwise each interval keeps ``k`` evenly spaced samples
    including both ends, and if even 2 per interval do not fit, every ``stride``-th interval
    (and the last) keeps its two ends, so at most ``max_samples + 3`` samples are stored (the
    last interval's ends, and one for an odd cap). Switching jumps, ``gamma_ik`` and the largest
    increase of ``V`` are computed on all samples regardless (see :class:`_Run`).
    """
    cap = max(2, min(int(max_samples), int(_MAX_STORED_ENTRIES // max(ny, 1))))
    full = np.arange(spi + 1)
    if n_iv * (spi + 1) <= cap:
        return full, 1, None
    k = cap // n_iv
    if k >= 2:
        return np.unique(np.round(np.linspace(0, spi, k)).astype(np.intp)), 1, k
    return np.array([0, spi], np.intp), math.ceil(2 * n_iv / cap), 2


def _v_partial(inp: _Inputs, dyn: _Dynamics, Yf: np.ndarray, G: _Graph) -> np.ndarray:
    """``V`` of eq. (10) less its constant ``(2 gamma / N) sum_pairs gamma_ik``, at samples ``Yf``.

    ``V1 + V2 - (2 gamma / N) (sum_tracked w + int untracked w')``: the untracked pairs start
    at 1 and are never reset, so their sum is their count plus the last accumulator.
    """
    assert inp.Rs is not None and inp.gamma is not None
    N, d = inp.N, inp.d
    E = Yf[:, dyn.oE:dyn.oW].reshape(len(Yf), N, d)
    W = Yf[:, dyn.oW:dyn.oA]
    V1 = _qsum(E, inp.Rs, axes=(1, 2))
    V2 = np.sum((W[:, G.pos] - 1.0) ** 2, axis=1)
    s = W.sum(axis=1)
    if dyn.n_acc == 4:
        s = s + Yf[:, -1]
    return np.asarray(V1 + V2 - (2.0 * inp.gamma / N) * s)


def _integrate(inp: _Inputs, w: _Weights, dyn: _Dynamics, topology: Topology, max_samples: int) -> _Run:
    """One ``solve_ivp`` call per switching interval, with the re-projection of ``E`` and the
    reset of newly added edges at every switching instant."""
    d, N, spi = inp.d, inp.N, inp.spi
    oE, oW, oA = dyn.oE, dyn.oW, dyn.oA
    ivs = topology.intervals(inp.horizon)
    keep, stride, k_stored = _recording_plan(len(ivs), spi, dyn.ny, max_samples)
    y = np.empty(dyn.ny)
    xbar0 = inp.X0.mean(axis=0)
    y[:d] = xbar0
    y[oE:oW] = (inp.X0 - xbar0).ravel()
    y[oW:oA] = 1.0
    y[oA:] = 0.0
    max_mean_removed = 0.0
    ts, sig, ivx = [], [], []
    stored = [m for m in range(len(ivs)) if m % stride == 0 or m == len(ivs) - 1]
    Ystore = np.empty((len(stored) * len(keep), dyn.ny))   # the stored samples, written in place
    row = 0
    w_sup = np.ones(w.M)
    v_first: list[float] = []
    v_last: list[float] = []
    v_inc: list[float | None] = []
    nfev = 0
    prev: int | None = None
    added_cache: dict[tuple[int, int], np.ndarray] = {}
    for m, (t0, t1, g) in enumerate(ivs):
        G = w.graphs[g]
        if prev is not None:
            # re-projection of E to zero mean (a no-op in exact arithmetic)
            E = y[oE:oW].reshape(N, d)
            delta = E.mean(axis=0)
            max_mean_removed = max(max_mean_removed, float(np.max(np.abs(delta))))
            y[oE:oW] = (E - delta).ravel()
            y[:d] = y[:d] + delta
            if inp.reset == "one":
                if (prev, g) not in added_cache:
                    added_cache[(prev, g)] = added_edge_positions(w, w.graphs[prev], G)
                reset_added_edges(y[oW:oA], added_cache[(prev, g)])
        t_eval = np.linspace(t0, t1, spi + 1)
        try:
            sol = solve_ivp(dyn.rhs(G), (t0, t1), y, method=inp.method, t_eval=t_eval, rtol=inp.rtol,
                            atol=inp.atol)
        except _Stop as stop:
            if stop.what == "non-finite state":
                raise SimulationDiverged(f"non-finite state at t = {stop.t:.6g} (interval {m} "
                                         f"[{t0:g}, {t1:g}]); the run is stopped") from None
            raise SimulationDiverged(f"divergence at t = {stop.t:.6g} (interval {m} [{t0:g}, {t1:g}]): "
                                     f"{stop.what}; the run is stopped") from None
        if sol.status < 0:
            raise SimulationError(f"solve_ivp ({inp.method}) failed on interval {m} [{t0}, {t1}]: {sol.message}")
        nfev += int(sol.nfev)
        store = m % stride == 0 or m == len(ivs) - 1
        sel = keep if len(sol.t) == spi + 1 else np.arange(len(sol.t))
        if store and len(sel) == len(sol.t) and row + len(sel) <= len(Ystore):
            Yf = Ystore[row:row + len(sel)]     # every sample is stored: written in place once
            Yf[...] = sol.y.T
        else:
            Yf = sol.y.T.copy()
        Yf[0] = y                       # the sample at t0 is the initial state exactly
        np.maximum(w_sup, Yf[:, oW:oA].max(axis=0), out=w_sup)
        if inp.wants_V:
            vp = _v_partial(inp, dyn, Yf, G)
            v_first.append(float(vp[0]))
            v_last.append(float(vp[-1]))
            v_inc.append(float(np.max(np.diff(vp))) if len(vp) > 1 else None)
        if store:
            if Yf.base is not Ystore:
                if row + len(sel) > len(Ystore):   # only if the integrator returned another grid
                    Ystore = np.concatenate([Ystore[:row], np.empty((row + len(sel) - row, dyn.ny))])
                Ystore[row:row + len(sel)] = Yf[sel]
            row += len(sel)
            ts.append(sol.t[sel])
            sig.append(np.full(len(sel), g))
            ivx.append(np.full(len(sel), m))
        y = sol.y[:, -1].copy()
        prev = g
    return _Run(t=np.concatenate(ts), Y=Ystore[:row], sigma=np.concatenate(sig).astype(int),
                interval=np.concatenate(ivx).astype(int), ivs=ivs, nfev=nfev, max_mean_removed=max_mean_removed,
                w_sup=w_sup, v_first=v_first, v_last=v_last, v_max_increase=v_inc,
                computed_samples=len(ivs) * (spi + 1), stored_interior=k_stored, interval_stride=stride)


# --------------------------------------------------------------------------------------
# step 5: bookkeeping (J_x, J*, V of eq. (10), its derivative)
# --------------------------------------------------------------------------------------


def _bookkeeping(inp: _Inputs, w: _Weights, dyn: _Dynamics, run: _Run, topology: Topology) -> SimResult:
    """Costs and the Lyapunov function of the proof of Theorem 1 from an integrated run."""
    d, N = inp.d, inp.N
    Rs, gamma, eps, notes = inp.Rs, inp.gamma, inp.eps, inp.notes
    t, Y, ivs = run.t, run.Y, run.ivs
    T = len(t)
    xbar = Y[:, :d]
    E = Y[:, dyn.oE:dyn.oW].reshape(T, N, d)
    Wt = Y[:, dyn.oW:dyn.oA]
    accs = Y[:, dyn.oA:]
    x = xbar[:, None, :] + E

    J_x = 2.0 * accs[:, 0]
    J_star_x0 = None if Rs is None else _qsum(E[0], Rs)
    J_star_xt = None if gamma is None else gamma * accs[:, 1]
    J_star = None if (J_star_x0 is None or J_star_xt is None) else J_star_x0 + J_star_xt
    J_cor = None
    if eps is not None and gamma is not None:
        J_cor = eps * float(np.sum(E[0] ** 2)) + gamma * eps**2 * accs[:, 2]
    disagreement = np.maximum(E.max(axis=(1, 2)), -E.min(axis=(1, 2)))   # max_i ||e_i||_inf

    # stored intervals: (first sample, last sample, graph)
    segs = []
    for m in np.unique(run.interval):
        idx = np.flatnonzero(run.interval == m)
        segs.append((int(idx[0]), int(idx[-1]), int(ivs[int(m)][2])))

    V = V_terms = gamma_ik = vdot_actual = vdot_formula = None
    jumps: list[dict[str, float]] = []
    max_inc = None
    if Rs is not None and gamma is not None:
        gamma_ik = np.maximum(1.0, run.w_sup)   # w nondecreasing between resets: sup at interval ends
        # untracked pairs are never reset: with K_w >= 0 their supremum is their final value (the
        # last stored sample is always the end of the run)
        untracked_final = float(accs[-1, 3]) if dyn.n_acc == 4 else 0.0
        V1 = _qsum(E, Rs, axes=(1, 2))
        V2 = np.empty(T)
        for a, b, g in segs:
            V2[a:b + 1] = np.sum((Wt[a:b + 1][:, w.graphs[g].pos] - 1.0) ** 2, axis=1)
        V3 = (2.0 * gamma / N) * (float(np.sum(gamma_ik)) - Wt.sum(axis=1))
        if dyn.n_acc == 4:
            V3 = V3 + (2.0 * gamma / N) * (untracked_final - accs[:, 3])
        V_terms = np.column_stack([V1, V2, V3])
        V = V_terms.sum(axis=1)
        const = (2.0 * gamma / N) * (float(np.sum(gamma_ik)) + untracked_final)
        incs = [v for v in run.v_max_increase if v is not None]
        max_inc = max(incs) if incs else None
        for m in range(1, len(ivs)):
            jumps.append({"t": float(ivs[m][0]), "before": run.v_last[m - 1] + const,
                          "after": run.v_first[m] + const})
        if not inp.kw_psd:
            notes.append("K_w is indefinite: weights may decrease, gamma_ik is the max over samples only.")
        # derivative of V along the trajectory, eq. (11), from the state
        vdot_actual = np.empty(T)
        chunk = max(1, int(_VDOT_CHUNK_ENTRIES // max(1, N * d + w.M)))
        for a, b, g in segs:
            G = w.graphs[g]
            for j0 in range(a, b + 1, chunk):
                j1 = min(b + 1, j0 + chunk)
                Edot, wdot_g, sum_pairs = dyn.segment_rates(Y[j0:j1], G)
                cross = np.matmul(E[j0:j1].transpose(0, 2, 1), Edot)      # E^T E' per sample
                vdot_actual[j0:j1] = (2.0 * (cross * Rs).sum(axis=(1, 2))
                                      + 2.0 * ((Wt[j0:j1][:, G.pos] - 1.0) * wdot_g).sum(axis=1)
                                      - (2.0 * gamma / N) * sum_pairs)
        if inp.F is None:
            vdot_formula = _vdot_formula(inp.A, inp.B, Rs, gamma, N, E, segs, topology)
    else:
        notes.append("V, vdot_actual and vdot_formula need design.R and design.gamma.")
    if run.stored_interior is not None:
        notes.append(f"recording decimated: {T} of {run.computed_samples} computed samples stored; V_jumps, "
                     f"gamma_ik and the largest increase of V use every computed sample.")

    return SimResult(
        t=t, x=x, xbar=xbar, e=E, sigma=run.sigma, interval=run.interval,
        w=Wt if w.mode == "pairs" else None, tracked_pairs=w.tracked, w_tracked=Wt,
        J_x=J_x, J_star_x0=J_star_x0, J_star_xt=J_star_xt, J_star=J_star, J_star_corollary=J_cor,
        V=V, V_terms=V_terms, V_jumps=jumps, max_increase_between_switches=max_inc,
        vdot_actual=vdot_actual, vdot_formula=vdot_formula, disagreement=disagreement, horizon=inp.horizon,
        gamma_ik=gamma_ik, untracked_growth=accs[:, 3].copy() if dyn.n_acc == 4 else None,
        gamma_ik_choice="sup over run",
        integrator={"method": inp.method, "rtol": inp.rtol, "atol": inp.atol, "reset": inp.reset,
                    "reprojection": {"when": "E re-projected to zero mean at each interval start "
                                             "(mean moved to xbar)",
                                     "max_mean_removed": run.max_mean_removed},
                    "coordinates": "centred (xbar, e_i = x_i - xbar)",
                    "n_intervals": len(ivs), "samples_per_interval": inp.spi,
                    "pair_weights": w.mode == "pairs", "weights": w.mode, "tracked_weights": w.M,
                    "untracked_pairs": w.n_untracked,
                    "recording": {"computed_samples": run.computed_samples, "stored_samples": T,
                                  "decimated": run.stored_interior is not None,
                                  "interval_stride": run.interval_stride},
                    "vdot_formula_basis": ("eigenbasis of L_sigma,0 (numpy eigh)" if N <= _EIGENBASIS_MAX_N
                                           else "trace identity sum_i lambda_i xt_i^T K xt_i = "
                                                "sum_edges d^T K d")},
        n_rhs=run.nfev, signal=[int(g) for (_, _, g) in ivs], seed=topology.seed, notes=notes,
    )


def simulate(agent: Agent, Q: Any, design: Any, topology: Topology, x0: Any, horizon: float, *,
             rtol: float = 1e-9, atol: float = 1e-11, method: str = "DOP853",
             samples_per_interval: int = 20, pair_weights: bool = False, reset: str = "one",
             max_samples: int = DEFAULT_MAX_SAMPLES,
             divergence_bound: float = DIVERGENCE_BOUND, max_rhs: int | None = None) -> SimResult:
    """Simulate eq. (1)/(22) under protocol (2) on the switching topology, with ``J_x``, ``J*``, ``V``.

    Parameters
    ----------
    agent : Agent
        ``A`` (d x d), ``B`` (d x p), optional Lipschitz ``f`` (eq. (22)).
    Q : (d, d) array
        Weight of the performance index ``J_x`` of eq. (2).
    design : object
        Duck-typed: ``K_u`` (p x d), ``K_w`` (d x d), ``R`` (d x d or None), ``gamma``,
        ``epsilon`` (float or None), ``method`` (str). ``R`` is the Riccati solution of
        Theorem 1 (``P`` of Theorem 2, ``Rt^{-1}`` of Corollary 1).
    topology : Topology
        Switching set and signal; ``topology.intervals(horizon)`` gives the breakpoints.
    x0 : (N, d) array
        Initial states, row ``i`` is agent ``i``.
    horizon : float
        Final time ``> 0``.
    rtol, atol, method
        Passed to :func:`scipy.integrate.solve_ivp` (one call per switching interval).
    samples_per_interval : int
        Each interval is sampled at ``samples_per_interval + 1`` equally spaced points
        including both ends.
    pair_weights : bool
        ``True``: every pair's weight is an ODE state (``O(N^2)``; the reference for the
        default). ``False`` (default): the weights on the union of the switching set's edges are
        states and the other pairs -- never reset, so nondecreasing when ``K_w >= 0`` -- enter
        ``V`` only through their sum, integrated as one state; ``V``, its jumps, ``J_x`` and
        ``J*`` are the same at ``O(|E_union| d + N d^2)`` per evaluation.
    reset : {"one", "keep", "hold"}
        What a newly added edge's weight does at a switching instant: ``"one"`` is the rule
        of Section II (``w = 1``, :func:`reset_added_edges`); ``"keep"`` continues from its
        virtual weight (no jump of any weight; every pair adapts by protocol (2), as with
        ``"one"``); ``"hold"`` continues too, but only the current edges adapt (a removed edge
        holds its weight).
    max_samples : int
        Cap on stored samples (also capped so that the stored state holds at most
        ``_MAX_STORED_ENTRIES`` numbers); beyond it the recording is decimated (see
        :func:`_recording_plan`).
    divergence_bound : float
        The run stops with :class:`SimulationDiverged` when some ``|e_i|`` component or weight
        exceeds this bound; it also stops on any non-finite state.

    Returns
    -------
    SimResult

    Raises
    ------
    SpecError
        Bad input; the field is named (``initial.x0``, ``simulation.horizon``,
        ``design.K_u``, ``design.K_w``, ``design.R``, ``cost.Q``, ``simulation.*``).
    SimulationDiverged
        Non-finite state, or a state past ``divergence_bound``.
    SimulationError
        ``solve_ivp`` failed.
    """
    inp = _validate(agent, Q, design, topology, x0, horizon, rtol, atol, method, samples_per_interval, reset)
    w = _weights(inp, topology, pair_weights)
    dyn = _Dynamics(inp, w, float(divergence_bound), max_rhs)
    run = _integrate(inp, w, dyn, topology, max_samples)
    return _bookkeeping(inp, w, dyn, run, topology)


def _qsum(X: np.ndarray, M: np.ndarray, axes: tuple[int, ...] | None = None) -> Any:
    """Sum of the quadratic forms ``x^T M x`` over the rows ``x`` (last axis) of ``X``.

    ``axes=None`` sums everything (a float); otherwise sums over the given axes. A sum over the
    last two axes (rows and components) is taken as ``trace(M^T X^T X)`` through the ``d x d``
    Gram matrix of the rows (no temporary of the size of ``X``).
    """
    if X.ndim == 2 and axes is None:
        return float(np.sum((X.T @ X) * M))
    if X.ndim == 3 and axes == (1, 2):
        return (np.matmul(X.transpose(0, 2, 1), X) * M).sum(axis=(1, 2))
    v = (X @ M) * X
    return float(v.sum()) if axes is None else v.sum(axis=axes)


def _vdot_formula(A: np.ndarray, B: np.ndarray, R: np.ndarray, gamma: float, N: int, E: np.ndarray,
                  segs: list[tuple[int, int, int]], topology: Topology) -> np.ndarray:
    """The paper's ``V'`` after eq. (13): ``sum_{i>=2} xt_i^T (RA + A^T R - 2(lambda_i+gamma) RBB^TR) xt_i``.

    ``xt = (U_sigma^T (x) I_d) x`` with ``U_sigma`` an orthonormal eigenbasis of ``L_{sigma,0}``
    (``U^T 1 = 0`` for ``i >= 2``, so it is applied to ``e`` to avoid cancellation against an
    unstable mean). For ``N > _EIGENBASIS_MAX_N`` the basis-free identity
    ``sum_{i>=2} lambda_i xt_i^T K xt_i = sum_edges (e_i - e_k)^T K (e_i - e_k)`` replaces ``eigh``.
    ``segs`` lists the stored intervals as (first sample, last sample, graph index).
    """
    S = R @ A + A.T @ R
    G = B.T @ R                                  # K = R B B^T R = G^T G
    K = G.T @ G
    out = np.empty(E.shape[0])
    cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for a, b, g in segs:
        Em = E[a:b + 1]
        if N <= _EIGENBASIS_MAX_N:
            if g not in cache:
                lam, U = np.linalg.eigh(laplacian(N, topology.graphs[g]))
                cache[g] = (lam[1:], U[:, 1:])
            lam, Ut = cache[g]
            Xt = Ut.T @ Em                       # (T, N-1, d): rows xt_i, i >= 2
            q1 = _qsum(Xt, S, axes=(1, 2))
            q2 = _qsum(Xt, K, axes=(2,))
            out[a:b + 1] = q1 - 2.0 * (q2 @ (lam + gamma))
        else:
            arr = np.asarray(topology.graphs[g], np.intp)
            Zm = Em @ G.T                        # d^T K d = ||G d||^2 on the edges
            Dm = Zm[:, arr[:, 0]] - Zm[:, arr[:, 1]]
            out[a:b + 1] = _qsum(Em, S - 2.0 * gamma * K, axes=(1, 2)) - 2.0 * (Dm * Dm).sum(axis=(1, 2))
    return out


# --------------------------------------------------------------------------------------
# a straightforward reference implementation (for cross-checks and the benchmark)
# --------------------------------------------------------------------------------------


@dataclass
class DenseReference:
    """Output of :func:`simulate_dense_reference` on the same grid as :func:`simulate`."""

    t: np.ndarray      # (T,)
    x: np.ndarray      # (T, N, d)
    w: np.ndarray      # (T, P) pair weights, lexicographic pairs i < k
    J_x: np.ndarray    # (T,)
    n_rhs: int


def simulate_dense_reference(agent: Agent, Q: Any, design: Any, topology: Topology, x0: Any, horizon: float,
                             *, rtol: float = 1e-9, atol: float = 1e-11, method: str = "DOP853",
                             samples_per_interval: int = 20) -> DenseReference:
    """Eq. (3) integrated as written: ``x' = (I_N (x) A - L_{sigma,w} (x) B K_u) x (+ F(x))``.

    Deliberately naive and independent of :func:`simulate`: ``x`` itself is the state (no
    centring), the Kronecker matrix is built with dense ``np.kron`` at every evaluation, the
    weights are a dense symmetric ``N x N`` matrix updated for every pair, and ``J_x`` is
    accumulated from the double sum of eq. (2) over all ordered pairs. Cost ``O(N^2 d^2)`` per
    evaluation; loses the disagreement to cancellation when ``A`` is unstable (use only where
    the mean stays moderate). Same switching/reset semantics as :func:`simulate`.
    """
    A = np.asarray(agent.A, float)
    B = np.asarray(agent.B, float)
    d, N = A.shape[0], topology.n
    Qm = np.asarray(Q, float)
    K_u = np.asarray(design.K_u, float)
    K_w = np.asarray(design.K_w, float)
    BK = B @ K_u
    F = agent.f.numpy() if agent.f is not None else None
    IA = np.kron(np.eye(N), A)
    adj = []
    for graph in topology.graphs:
        a = np.zeros((N, N))
        for i, k in graph:
            a[i, k] = a[k, i] = 1.0
        adj.append(a)
    n_rhs = [0]

    def make_rhs(a: np.ndarray) -> Callable[[float, np.ndarray], np.ndarray]:
        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            n_rhs[0] += 1
            x = y[:N * d]
            W = y[N * d:N * d + N * N].reshape(N, N)
            Lw = np.diag((a * W).sum(axis=1)) - a * W
            dx = (IA - np.kron(Lw, BK)) @ x
            X = x.reshape(N, d)
            if F is not None:
                dx = dx + F(X).ravel()
            Dif = X[None, :, :] - X[:, None, :]            # [i, k] = x_k - x_i
            dW = np.einsum("ikd,de,ike->ik", Dif, K_w, Dif)
            dJ = np.einsum("ikd,de,ike->", Dif, Qm, Dif) / N
            return np.concatenate([dx, dW.ravel(), [dJ]])
        return rhs

    y = np.concatenate([np.asarray(x0, float).ravel(), np.ones(N * N), [0.0]])
    ts, Ys = [], []
    prev = None
    for t0, t1, g in topology.intervals(float(horizon)):
        if prev is not None:
            W = y[N * d:N * d + N * N].reshape(N, N).copy()
            new = (adj[g] > 0) & (adj[prev] == 0)
            W[new] = 1.0
            y[N * d:N * d + N * N] = W.ravel()
        sol = solve_ivp(make_rhs(adj[g]), (t0, t1), y, method=method, rtol=rtol, atol=atol,
                        t_eval=np.linspace(t0, t1, samples_per_interval + 1))
        if sol.status < 0:
            raise SimulationError(f"reference solve_ivp failed on [{t0}, {t1}]: {sol.message}")
        Y = sol.y.T.copy()
        Y[0] = y
        ts.append(sol.t)
        Ys.append(Y)
        y = sol.y[:, -1].copy()
        prev = g
    t = np.concatenate(ts)
    Y = np.concatenate(Ys)
    I, K = pair_arrays(N)
    W_all = Y[:, N * d:N * d + N * N].reshape(len(t), N, N)
    return DenseReference(t=t, x=Y[:, :N * d].reshape(len(t), N, d), w=W_all[:, I, K], J_x=Y[:, -1],
                          n_rhs=n_rhs[0])
