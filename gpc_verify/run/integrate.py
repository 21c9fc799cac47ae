"""Step 4 of a simulation: one ``solve_ivp`` call per switching interval, with bounded recording.

Switching instants are integration breakpoints. At each interval start ``E`` is re-projected to
zero mean and, under Section II's rule, the weights of newly added edges restart from 1
(:func:`~gpc_verify.run.weights.reset_added_edges`). The stored samples are decimated when they
would not fit (:func:`_recording_plan`), while the switching jumps of ``V`` (eq. (10)), its
largest increase between switches and the suprema ``gamma_ik`` are computed on every sample.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, OdeSolver, Radau

from gpc_verify.core.errors import SimulationDiverged, SimulationError
from gpc_verify.inputs.model import Topology
from gpc_verify.run.dynamics import _Dynamics, _qsum, _Stop
from gpc_verify.run.sim_inputs import _Inputs
from gpc_verify.run.weights import _Graph, _Weights, added_edge_positions, reset_added_edges

_MAX_STORED_ENTRIES = 5e7
"""At most this many stored numbers (400 MB) in the recorded trajectory; beyond, it is decimated."""


@dataclass
class _Run:
    """Output of :func:`_integrate`: the stored samples and the per-interval quantities that
    :func:`~gpc_verify.run.bookkeeping._bookkeeping` needs exactly even when the stored samples are decimated."""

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


_SOLVERS: dict[str, type[OdeSolver]] = {"RK45": RK45, "RK23": RK23, "DOP853": DOP853, "Radau": Radau,
                                       "BDF": BDF, "LSODA": LSODA}


@dataclass
class _Interval:
    """What :func:`_solve_interval` returns: the samples ``t`` (k,), ``y`` (ny, k), as ``solve_ivp`` does."""

    t: np.ndarray
    y: np.ndarray
    nfev: int
    status: int
    message: str | None


def _solve_interval(fun: Callable[[float, np.ndarray], np.ndarray], t0: float, t1: float, y0: np.ndarray,
                    method: str, t_eval: np.ndarray, rtol: float, atol: float) -> _Interval:
    """``solve_ivp(fun, (t0, t1), y0, method, t_eval=t_eval, rtol, atol)`` for ``t0 < t1``, step for step.

    The loop of :func:`scipy.integrate.solve_ivp` with its ``t_eval`` branch (the solver's steps,
    the dense output of every step that holds samples, evaluated there), without its per-call
    validation of arguments that are fixed here (one call per switching interval); the same steps,
    samples and evaluation count.
    """
    solver = _SOLVERS[method](fun, t0, y0, t1, rtol=rtol, atol=atol)
    ts: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    i = 0
    status = 0
    message = None
    while True:
        message = solver.step()
        if solver.status == "failed":
            status = -1
            break
        i_new = int(np.searchsorted(t_eval, solver.t, side="right"))
        if i_new > i:
            step = t_eval[i:i_new]
            ts.append(step)
            ys.append(solver.dense_output()(step))
            i = i_new
        if solver.status == "finished":
            break
    if not ts:
        return _Interval(np.zeros(0), np.zeros((len(y0), 0)), solver.nfev, status, message)
    return _Interval(np.hstack(ts), np.hstack(ys), solver.nfev, status, message)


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
            sol = _solve_interval(dyn.rhs(G), t0, t1, y, inp.method, t_eval, inp.rtol, inp.atol)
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
