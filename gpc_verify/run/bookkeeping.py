"""Step 5 of a simulation: the bookkeeping of the proof of Theorem 1 from an integrated run.

From the stored samples and the per-interval quantities of
:func:`~gpc_verify.run.integrate._integrate`: ``J_x`` (eq. (2), via identity (14)), ``J*_{x(0)}``
and ``J*_{x(t)}`` (Theorem 1), Corollary 1's bound, ``V`` of eq. (10) with its three terms and its
jumps at switching instants, ``V'`` from the state (eq. (11)) and the paper's expression of ``V'``
after eq. (13) (:func:`_vdot_formula`).
"""

from __future__ import annotations

import numpy as np

from gpc_verify.inputs.model import Topology, laplacian
from gpc_verify.run.dynamics import _Dynamics, _qsum
from gpc_verify.run.integrate import _Run
from gpc_verify.run.sim_inputs import _Inputs
from gpc_verify.run.sim_result import SimResult
from gpc_verify.run.weights import _Weights

_EIGENBASIS_MAX_N = 300
"""Above this many agents ``vdot_formula`` uses the trace identity instead of a dense ``eigh`` (whose
``O(N^3)`` cost, and the ``O(N^2 d)`` change of basis per sample, would dominate the run)."""

_VDOT_CHUNK_ENTRIES = 4_000_000
"""``V'`` at the stored samples is computed for this many state entries at a time (about 32 MB)."""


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
