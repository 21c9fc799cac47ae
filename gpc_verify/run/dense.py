"""A straightforward reference simulation of eq. (3), for cross-checks and the benchmark.

:func:`simulate_dense_reference` integrates ``x' = (I_N (x) A - L_{sigma,w} (x) B K_u) x`` (eq. (3),
plus ``F(x)`` for eq. (22)) as written, with the dense Kronecker matrix, the dense ``N x N``
weights of protocol (2) and ``J_x`` from the double sum of eq. (2). It is deliberately naive and
independent of :func:`gpc_verify.run.simulate.simulate`, whose centred, vectorized engine it
checks on small runs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from gpc_verify.core.errors import SimulationError
from gpc_verify.inputs.model import Agent, Topology
from gpc_verify.run.sim_result import pair_arrays

__all__ = ["DenseReference", "simulate_dense_reference"]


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
