"""Step 2 of a simulation: which weights of protocol (2) are ODE states, and each graph's incidence.

Either every pair's weight ``w_ik`` is a state (``pair_weights=True``) or only the weights on the
union of the switching set's edges are (the default; the other pairs enter ``V`` of eq. (10)
through one aggregate). Each graph's Laplacian is ``L_w = Inc^T W Inc`` (eq. (3)) with its
oriented incidence matrix ``Inc``. At a switching instant the weights of newly added edges restart
from 1 (Section II, :func:`reset_added_edges`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sps

from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.model import Edge, Topology
from gpc_verify.run.sim_inputs import _Inputs
from gpc_verify.run.sim_result import pair_arrays, pair_position

__all__ = ["added_edge_positions", "reset_added_edges"]

_DENSE_INCIDENCE_MAX_N = 32
"""Up to this many agents the incidence matrix is held dense (scipy.sparse call overhead dominates)."""

_AUTO_PAIRS_MAX = 500_000
"""Aggregate mode falls back to all pairs (indefinite ``K_w``) only up to this many pairs."""

_PAIRS_MAX = 1_000_000
"""``pair_weights=True`` refuses more pairs than this (the integrator holds about 13 copies of the state)."""


def _incidence(n: int, I: np.ndarray, K: np.ndarray) -> sps.csr_matrix:
    """Oriented incidence (m x n): row of edge (i, k) has +1 at i and -1 at k; ``L_w = Inc^T W Inc``."""
    m = len(I)
    rows = np.repeat(np.arange(m), 2)
    cols = np.column_stack([I, K]).ravel()
    vals = np.tile([1.0, -1.0], m)
    return sps.csr_matrix((vals, (rows, cols)), shape=(m, n))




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
