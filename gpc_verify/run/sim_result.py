"""The result of a simulation of protocol (2): :class:`SimResult` and the order of the pairs.

A run of :func:`gpc_verify.run.simulate.simulate` returns a :class:`SimResult`: the sampled
trajectory of eq. (1)/(22) under protocol (2), the weights ``w_ik`` of the pairs ``i < k`` in the
lexicographic order of :func:`pair_arrays`, and the quantities of the proof of Theorem 1
(``J_x`` of eq. (2), ``J*``, ``V`` of eq. (10) and its derivative, eq. (11)). It also writes
the CSV files of ``gpc-verify simulate --csv``.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gpc_verify.core.verdict import jsonable
from gpc_verify.inputs.model import Edge

__all__ = ["SimResult", "pair_arrays", "pair_index", "pair_position"]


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

