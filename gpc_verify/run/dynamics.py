"""Step 3 of a simulation: the right-hand side of the centred closed loop with its accumulators.

The state is ``(xbar, E, w, accumulators)`` with rows ``e_i = x_i - xbar`` of ``E`` (see
:mod:`gpc_verify.run.simulate`): eq. (1)/(22) under protocol (2), the adaptation law
``w_ik' = (x_k - x_i)^T K_w (x_k - x_i)`` of the tracked weights, and the integrands of ``J_x``
(eq. (2), identity (14)), ``J*_{x(t)}`` (Theorem 1) and Corollary 1. The right-hand side stops
the run on a non-finite or divergent state. A small system (every dense operator of at most
``_SMALL_MAX_ENTRIES`` entries) is evaluated by :meth:`_Dynamics.kernel` with operators built once
per graph, a large one by the gathers and the sparse incidence of :meth:`_Dynamics.parts`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from gpc_verify.core.errors import SimulationBudgetExceeded
from gpc_verify.run.sim_inputs import _Inputs
from gpc_verify.run.weights import _Graph, _Weights

_SMALL_MAX_ENTRIES = 4096
"""The small-system path (dense operators on the flattened state, :meth:`_Dynamics.kernel`) is taken
when each dense operator has at most this many entries; Python's per-call overhead then dominates
the arithmetic, and one matrix product replaces several gathers."""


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
    """Right-hand side of the centred closed loop (:mod:`gpc_verify.run.simulate`) with the accumulators.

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
        Nd, p = N * d, inp.K_u.shape[0]
        m_max = max((len(G.pos) for G in w.graphs), default=0)
        self.small = max(r * w.M * Nd, (d + Nd) * (d + 2 * Nd + p * m_max), self.n_acc * Nd * Nd) <= _SMALL_MAX_ENTRIES
        self._kernels: dict[int, Callable[[np.ndarray, np.ndarray], None]] = {}
        if self.small:
            # z = Pz e: the r numbers F (e_i - e_k) of every tracked pair i < k, (j, q) row-major
            D = np.zeros((w.M, N))
            D[np.arange(w.M), w.I_tr] = 1.0
            D[np.arange(w.M), w.K_tr] = -1.0
            self._Pz = np.einsum("ja,qi->jqia", self.Fw, D).reshape(r * w.M, Nd)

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
        if self.small:
            self.kernel(G)(y, out)
            return out[:d], out[self.oE:self.oW].reshape(N, d), out[self.oW:self.oA], out[self.oA:]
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

    def kernel(self, G: _Graph) -> Callable[[np.ndarray, np.ndarray], None]:
        """``kernel(y, out)``: :meth:`parts` for a small system, with dense operators on the flat state.

        The same eq. (1)/(22) under protocol (2) and accumulators as :meth:`parts`, in fewer numpy
        calls. With ``e`` the flattened ``E``, ``v_(j, edge) = (K_u (e_i - e_k))_j w_ik`` over the
        graph's edges and ``f_i = f(xbar + e_i)``:

        * ``z = P_z e`` gives ``F (e_i - e_k)`` for every tracked pair, so ``w_ik' = sum_j s_j z^2``;
        * ``[xbar'; e'] = [[A, 0, 0, 1^T/N (x) I], [0, I_N (x) A, -(Inc_sigma^T (x) B), (I_N - 11^T/N)
          (x) I]] [xbar; e; v; f]`` (eq. (3): ``L_w = Inc^T W Inc``) is one product with an operator
          built once per graph;
        * every accumulator is a quadratic form ``e^T Q_k e``: ``I_N (x) M`` for ``M`` in ``(Q, M_xt,
          B B^T)``, and for the untracked pairs' rates ``(N I_N - D^T D) (x) K_w`` (``D`` the oriented
          incidence of the tracked pairs; 0 under ``"hold"``), two products for all of them.

        Used when every such operator has at most ``_SMALL_MAX_ENTRIES`` entries.
        """
        key = id(G)
        if key in self._kernels:
            return self._kernels[key]
        inp, w = self.inp, self.w
        d, N = inp.d, inp.N
        Nd, p, M = N * d, inp.K_u.shape[0], w.M
        oE, oW, oA, n_acc = self.oE, self.oW, self.oA, self.n_acc
        m = len(G.pos)
        F, mask = inp.F, G.mask
        nf = Nd if F is not None else 0
        inc_T = np.asarray(G.inc_T.toarray() if hasattr(G.inc_T, "toarray") else G.inc_T, float)
        Id = np.eye(d)
        big = np.zeros((d + Nd, d + Nd + p * m + nf))
        big[:d, :d] = inp.A
        big[d:, d:d + Nd] = np.kron(np.eye(N), inp.A)
        big[d:, d + Nd:d + Nd + p * m] = -np.einsum("ie,aj->iaje", inc_T, inp.B).reshape(Nd, p * m)
        if F is not None:
            big[:d, d + Nd + p * m:] = np.kron(np.full((1, N), 1.0 / N), Id)
            big[d:, d + Nd + p * m:] = np.kron(np.eye(N) - np.full((N, N), 1.0 / N), Id)
        buf = np.zeros(d + Nd + p * m + nf)
        vv = buf[d + Nd:d + Nd + p * m]
        fbuf = buf[d + Nd + p * m:].reshape(N if nf else 0, d)
        w_idx = oW + np.tile(G.pos, p)             # w_ik of the graph's edges, for each j
        if self.shared:
            z_idx = (np.arange(p)[:, None] * M + G.pos[None, :]).ravel()
            Pg = None
        else:
            Dg = np.zeros((m, N))
            Dg[np.arange(m), G.I] = 1.0
            Dg[np.arange(m), G.K] = -1.0
            Pg = np.einsum("ja,ei->jeia", inp.K_u, Dg).reshape(p * m, Nd)
            z_idx = np.zeros(0, np.intp)
        Dtr = np.zeros((M, N))
        Dtr[np.arange(M), w.I_tr] = 1.0
        Dtr[np.arange(M), w.K_tr] = -1.0
        mats = [np.kron(np.eye(N), Mk) for Mk in (inp.Qs, inp.M_xt, inp.B @ inp.B.T)]
        if n_acc == 4:
            untracked = N * np.eye(N) - Dtr.T @ Dtr
            mats.append(np.zeros((Nd, Nd)) if mask is not None else np.kron(untracked, inp.Kws))
        Qstack = np.ascontiguousarray(np.concatenate(mats))       # (n_acc Nd, Nd)
        qe = np.empty(n_acc * Nd)
        qe2 = qe.reshape(n_acc, Nd)
        Pz, sw, r = self._Pz, self.sw, self.Fw.shape[0]
        s0 = float(sw[0]) if r == 1 else 1.0
        z = np.empty(r * M)
        zz = np.empty(r * M)
        head = buf[:oW]

        def kernel(y: np.ndarray, out: np.ndarray) -> None:
            e = y[oE:oW]
            wdot = out[oW:oA]
            np.matmul(Pz, e, out=z)                  # F (e_i - e_k), i < k
            if r == 1:
                np.multiply(z, z, out=wdot)          # w_ik' = (x_k - x_i)^T K_w (x_k - x_i), eq. (2)
                if s0 != 1.0:
                    wdot *= s0
            else:
                np.multiply(z, z, out=zz)
                np.matmul(sw, zz.reshape(r, M), out=wdot)
            if mask is not None:
                wdot *= mask                         # reset "hold": absent edges do not adapt
            head[...] = y[:oW]
            np.multiply(z[z_idx] if Pg is None else Pg @ e, y[w_idx], out=vv)
            if F is not None:
                fbuf[...] = F(y[:d] + e.reshape(N, d))
            # xbar' = A xbar + mean f, e_i' = A e_i + B u_i + f_i - mean f, u_i = -K_u (L_w E)_i
            np.matmul(big, buf, out=out[:oW])
            np.matmul(Qstack, e, out=qe)
            np.matmul(qe2, e, out=out[oA:])          # e^T Q_k e for every accumulator

        self._kernels[key] = kernel
        return kernel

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
        zeros = np.zeros(ny)
        bound2 = bound * bound if math.isfinite(bound * bound) else -1.0   # -1: always take the maximum
        parts: Callable[[np.ndarray, np.ndarray], Any] = (
            self.kernel(G) if self.small else lambda y, out: self.parts(y, G, out))

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            self.n_rhs += 1
            if self.max_rhs is not None and self.n_rhs > self.max_rhs:
                raise SimulationBudgetExceeded(f"the run needs more than {self.max_rhs} right-hand-side "
                                               f"evaluations (stopped at t = {t:.6g})")
            out = np.empty(ny)
            parts(y, out)
            # out . 0 is 0 for a finite out and nan otherwise (0 inf = nan): one product, no reduction
            if not out @ zeros == 0.0:
                raise _Stop(t, "non-finite state")
            body = y[oE:oA]
            # |body|^2 <= bound^2 implies max |body| <= bound; only otherwise is the maximum needed
            if bound2 > 0.0 and body @ body <= bound2:
                return out
            size = float(np.abs(body).max()) if body.size else 0.0
            if size > bound:
                raise _Stop(t, f"state past the divergence bound {bound:.0e} (max |e_i|, |w_ik| = {size:.3e})")
            return out
        return rhs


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
