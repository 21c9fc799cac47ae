"""Hypothesis strategies for the systems, graphs and switching signals of the paper.

Every strategy here generates an object of the family studied by Xi et al.: connected
undirected interaction graphs and switching sets with a dwell time ``T_d`` (Section II.A),
stabilizable pairs ``(A, B)`` (the hypothesis under which the Riccati equation of
Theorem 1 has a solution ``R > 0``, text after Theorem 1), cost matrices ``Q = Q^T > 0``
(protocol (2)), translation factors ``gamma`` and gain factors ``epsilon`` (Theorem 1,
Corollary 1), initial states, and Lipschitz nonlinearities ``f`` with a known constant
``mu`` (eq. (22), Theorem 2).

Design rules
------------
* **Shrinking gives readable counterexamples.** Numbers are drawn with
  :func:`hypothesis.strategies.sampled_from` from grids ordered simplest first
  (``0, 1, -1, 0.5, -0.5, 2, ...``), node counts and dimensions from small integer ranges,
  and similarity transforms from unit-triangular matrices whose entries shrink to 0 (so
  the transform shrinks to the identity). A shrunk counterexample therefore has few
  agents, a small state dimension and 0/1-ish entries.
* **Construct, then check.** Each kind of ``(A, B)`` is built so that it is of its kind
  (e.g. block-triangular form with a Hurwitz uncontrollable block, then a similarity), and
  the result is asserted with :func:`gpc_verify.inputs.model.is_stabilizable`; the rare numeric
  corner case that fails the assertion is rejected with :func:`hypothesis.assume`, never
  passed on.
* Graph nodes are 0-based; edges are sorted tuples ``(i, k)`` with ``i < k``
  (``docs/ARCHITECTURE.md``).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from gpc_verify.inputs.model import Agent, Edge, Nonlinearity, PairDims, Topology, is_connected, is_stabilizable

__all__ = [
    "GRAPH_KINDS", "SYSTEM_KINDS", "LIPSCHITZ_FUNCTIONS", "SystemSample",
    "grid_values", "node_counts", "trees", "paths", "stars", "cycles", "complete_graphs",
    "random_connected_graphs", "connected_graphs", "graph_sets", "edge_disjoint_spanning_trees",
    "dwell_times", "switching_signals", "topologies",
    "controllability_matrix", "controllability_rank", "systems", "stabilizable_pairs",
    "spd_matrices", "gammas", "epsilons", "initial_states",
    "lipschitz_nonlinearities", "lipschitz_agents", "prufer_decode",
]

# --------------------------------------------------------------------------------------
# number grids (simplest first, so that shrinking moves towards 0 / 1 / small halves)
# --------------------------------------------------------------------------------------

_SIGNED_GRID: tuple[float, ...] = (
    0.0, 1.0, -1.0, 0.5, -0.5, 2.0, -2.0, 1.5, -1.5, 3.0, -3.0, 2.5, -2.5, 4.0, -4.0, 5.0, -5.0,
)
_POSITIVE_GRID: tuple[float, ...] = (1.0, 0.5, 2.0, 1.5, 3.0, 2.5, 4.0, 5.0)
_NEGATIVE_GRID: tuple[float, ...] = (-1.0, -0.5, -2.0, -1.5, -3.0, -2.5, -4.0)
_GAMMA_GRID: tuple[float, ...] = (1.0, 0.5, 2.0, 5.0, 0.2, 10.0, 0.1, 20.0, 50.0)
_EPSILON_GRID: tuple[float, ...] = (1.0, 2.0, 5.0, 0.5, 10.0, 20.0, 0.2, 50.0)
_SCALE_GRID: tuple[float, ...] = (1.0, 0.5, 2.0, 0.1, 0.05, 5.0, 10.0, 0.01)
_DWELL_GRID: tuple[float, ...] = (0.5, 1.0, 0.2, 0.1, 2.0, 0.05, 5.0)
_FAST_DWELL_GRID: tuple[float, ...] = (0.2, 0.1, 0.05)
_COEF_GRID: tuple[float, ...] = (1.0, 0.5, -1.0, -0.5, 0.25, -0.25, 2.0, -2.0, 0.1, -0.1)
_INNER_GRID: tuple[float, ...] = (1.0, 2.0, 0.5, -1.0, 3.0)


def grid_values(bound: float = 5.0, *, nonzero: bool = False, positive: bool = False,
                negative: bool = False) -> st.SearchStrategy[float]:
    """Numbers from a small half-integer grid ordered simplest first.

    Parameters
    ----------
    bound : float
        Largest absolute value allowed (the grid goes up to 5).
    nonzero, positive, negative : bool
        Restrict to nonzero, positive or negative grid values.

    Returns
    -------
    SearchStrategy[float]
        Shrinks towards ``0`` (or ``1`` / ``-1`` when zero is excluded).
    """
    if positive:
        grid = _POSITIVE_GRID
    elif negative:
        grid = _NEGATIVE_GRID
    else:
        grid = _SIGNED_GRID[1:] if nonzero else _SIGNED_GRID
    vals = tuple(v for v in grid if abs(v) <= bound)
    if not vals:
        raise ValueError(f"no grid value with |v| <= {bound}")
    return st.sampled_from(vals)


def _grid_matrix(draw: st.DrawFn, rows: int, cols: int, bound: float) -> np.ndarray:
    vals = draw(st.lists(grid_values(bound), min_size=rows * cols, max_size=rows * cols))
    return np.array(vals, dtype=float).reshape(rows, cols)


# --------------------------------------------------------------------------------------
# graphs (Section II.A: connected undirected graphs on N nodes)
# --------------------------------------------------------------------------------------

GRAPH_KINDS: tuple[str, ...] = ("tree", "path", "star", "cycle", "complete", "random")


def node_counts(min_n: int = 2, max_n: int = 6) -> st.SearchStrategy[int]:
    """Numbers of agents ``N`` in ``[min_n, max_n]`` (shrinks to ``min_n``)."""
    if min_n < 2 or max_n < min_n:
        raise ValueError(f"need 2 <= min_n <= max_n, got {min_n}, {max_n}")
    return st.integers(min_n, max_n)


def _norm_edges(edges: Sequence[tuple[int, int]]) -> tuple[Edge, ...]:
    return tuple(sorted({(min(i, k), max(i, k)) for i, k in edges}))


def prufer_decode(seq: Sequence[int], n: int) -> tuple[Edge, ...]:
    """The labelled tree on ``n`` nodes with Prüfer sequence ``seq`` (length ``n - 2``).

    Every sequence in ``{0..n-1}^(n-2)`` gives a distinct spanning tree (Cayley), so a
    uniform sequence gives a uniform random labelled tree.
    """
    if len(seq) != n - 2:
        raise ValueError(f"Prüfer sequence for n={n} must have length {n - 2}, got {len(seq)}")
    degree = [1] * n
    for v in seq:
        degree[v] += 1
    leaves = [v for v in range(n) if degree[v] == 1]
    heapq.heapify(leaves)
    edges: list[tuple[int, int]] = []
    for v in seq:
        leaf = heapq.heappop(leaves)
        edges.append((leaf, v))
        degree[v] -= 1
        if degree[v] == 1:
            heapq.heappush(leaves, v)
    u, w = heapq.heappop(leaves), heapq.heappop(leaves)
    edges.append((u, w))
    return _norm_edges(edges)


def _n(draw: st.DrawFn, n: int | None, min_n: int, max_n: int) -> int:
    return n if n is not None else draw(node_counts(min_n, max_n))


@st.composite
def trees(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 6) -> tuple[Edge, ...]:
    """Uniform random labelled spanning trees (random Prüfer sequence).

    Shrinks to the all-zero sequence, i.e. the star centred at node 0.
    """
    n = _n(draw, n, min_n, max_n)
    seq = draw(st.lists(st.integers(0, n - 1), min_size=n - 2, max_size=n - 2))
    return prufer_decode(seq, n)


@st.composite
def paths(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 6) -> tuple[Edge, ...]:
    """Hamiltonian paths through a random node order (shrinks to ``0-1-...-(N-1)``)."""
    n = _n(draw, n, min_n, max_n)
    order = draw(st.permutations(range(n)))
    return _norm_edges(list(zip(order[:-1], order[1:])))


@st.composite
def stars(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 6) -> tuple[Edge, ...]:
    """Stars with a random centre (shrinks to centre 0)."""
    n = _n(draw, n, min_n, max_n)
    c = draw(st.integers(0, n - 1))
    return _norm_edges([(c, k) for k in range(n) if k != c])


@st.composite
def cycles(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 6) -> tuple[Edge, ...]:
    """Hamiltonian cycles through a random node order. For ``N = 2`` a simple graph has no
    cycle, and the single edge ``(0, 1)`` is returned."""
    n = _n(draw, n, min_n, max_n)
    order = draw(st.permutations(range(n)))
    pairs = list(zip(order[:-1], order[1:]))
    if n >= 3:
        pairs.append((order[-1], order[0]))
    return _norm_edges(pairs)


@st.composite
def complete_graphs(draw: st.DrawFn, n: int | None = None, min_n: int = 2,
                    max_n: int = 6) -> tuple[Edge, ...]:
    """Complete graphs ``K_N``."""
    n = _n(draw, n, min_n, max_n)
    return tuple((i, k) for i in range(n) for k in range(i + 1, n))


@st.composite
def random_connected_graphs(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 6,
                            density: float | None = None) -> tuple[Edge, ...]:
    """Random graphs of a given edge density conditioned on connectivity.

    A uniform spanning tree (Prüfer) is drawn, then each remaining pair is added
    independently with probability ``density`` (drawn from ``{0, 1/4, 1/2, 3/4, 1}`` when
    not given). Connectivity holds by construction; the extra edges shrink away.
    """
    n = _n(draw, n, min_n, max_n)
    if density is None:
        density = draw(st.sampled_from((0.0, 0.25, 0.5, 0.75, 1.0)))
    if not 0.0 <= density <= 1.0:
        raise ValueError(f"density must be in [0, 1], got {density}")
    tree = draw(trees(n=n))
    present = set(tree)
    extra = []
    for i in range(n):
        for k in range(i + 1, n):
            if (i, k) in present:
                continue
            u = draw(st.integers(0, 999))  # shrinks to 0 -> edge absent
            if u >= 1000 * (1.0 - density) and density > 0:
                extra.append((i, k))
    return _norm_edges(list(tree) + extra)


_KIND_STRATEGY = {
    "tree": trees, "path": paths, "star": stars, "cycle": cycles,
    "complete": complete_graphs, "random": random_connected_graphs,
}


@st.composite
def connected_graphs(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 6,
                     kinds: Sequence[str] = GRAPH_KINDS) -> tuple[Edge, ...]:
    """A connected simple undirected graph of one of ``kinds`` (see :data:`GRAPH_KINDS`).

    Returns
    -------
    tuple of (int, int)
        Sorted 0-based edges ``(i, k)``, ``i < k``, no repeats, spanning all ``N`` nodes.
    """
    bad = [k for k in kinds if k not in _KIND_STRATEGY]
    if bad or not kinds:
        raise ValueError(f"unknown graph kinds {bad}; choose from {GRAPH_KINDS}")
    n = _n(draw, n, min_n, max_n)
    kind = draw(st.sampled_from(tuple(kinds)))
    g = draw(_KIND_STRATEGY[kind](n=n))
    assert is_connected(n, g), (kind, g)
    return g


@st.composite
def graph_sets(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 6,
               min_size: int = 1, max_size: int = 3, kinds: Sequence[str] = GRAPH_KINDS,
               distinct: bool = True) -> tuple[tuple[Edge, ...], ...]:
    """A switching set: ``min_size..max_size`` connected graphs on the same ``N`` nodes.

    With ``distinct`` the graphs have different edge sets whenever ``N`` admits that many
    (``N = 2`` has a single connected simple graph, so the set is then a singleton).
    """
    n = _n(draw, n, min_n, max_n)
    size = draw(st.integers(min_size, max_size))
    if distinct and n == 2:
        size = 1
    graphs: list[tuple[Edge, ...]] = []
    tries = 0
    while len(graphs) < size:
        g = draw(connected_graphs(n=n, kinds=kinds))
        tries += 1
        if distinct and g in graphs:
            if tries > 10 * size:
                break
            continue
        graphs.append(g)
    return tuple(graphs)


@st.composite
def edge_disjoint_spanning_trees(draw: st.DrawFn, n: int | None = None, min_n: int = 4,
                                 max_n: int = 6) -> tuple[tuple[Edge, ...], tuple[Edge, ...]]:
    """Two spanning trees with disjoint edge sets (``N >= 4``).

    Under the reset rule of protocol (2) (``w = 1`` for an edge newly added at ``t_m``),
    alternating between them resets *every* weight at every switch, which is the
    situation in which consensus can fail (finding (b)). The second tree is a uniform
    spanning tree of the complement of the first, redrawn until the complement is
    connected (shrinks to the star at 0 plus a path avoiding it, when possible).
    """
    import networkx as nx

    n = _n(draw, n, max(4, min_n), max(4, max_n))
    for _ in range(20):
        t1 = draw(trees(n=n))
        comp = nx.complement(nx.Graph(list(t1)))
        comp.add_nodes_from(range(n))
        if nx.is_connected(comp):
            break
    else:  # the complement of a Hamiltonian path is connected for N >= 4
        t1 = _norm_edges([(i, i + 1) for i in range(n - 1)])
        comp = nx.complement(nx.Graph(list(t1)))
    # a spanning tree of the complement: BFS tree from a drawn root over a drawn edge order
    cedges = sorted(_norm_edges(list(comp.edges())))
    perm = draw(st.permutations(range(len(cedges))))
    # Kruskal over the drawn order -> a spanning tree of the (connected) complement
    parent = list(range(n))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    t2: list[Edge] = []
    for j in perm:
        i, k = cedges[j]
        ri, rk = find(i), find(k)
        if ri != rk:
            parent[ri] = rk
            t2.append((i, k))
    t2n = _norm_edges(t2)
    assert is_connected(n, t2n) and not set(t1) & set(t2n)
    return t1, t2n


def dwell_times(fast: bool | None = None, min_dwell: float = 0.05,
                max_dwell: float = 5.0) -> st.SearchStrategy[float]:
    """Dwell times ``T_d > 0`` (Section II.A) from a grid; ``fast=True`` gives only small
    dwell times (fast switching, ``T_d <= 0.2``); ``fast=False`` excludes them."""
    if fast:
        grid = _FAST_DWELL_GRID
    elif fast is False:
        grid = tuple(v for v in _DWELL_GRID if v not in _FAST_DWELL_GRID)
    else:
        grid = _DWELL_GRID
    vals = tuple(v for v in grid if min_dwell <= v <= max_dwell)
    if not vals:
        raise ValueError(f"no dwell time in [{min_dwell}, {max_dwell}]")
    return st.sampled_from(vals)


SIGNAL_STYLES: tuple[str, ...] = ("random", "cyclic", "long_runs", "single")


@st.composite
def switching_signals(draw: st.DrawFn, n_graphs: int, max_intervals: int = 12,
                      style: str | None = None) -> tuple[int, ...]:
    """A switching signal: graph indices, one per dwell interval (cyclic in
    :class:`~gpc_verify.inputs.model.Topology`).

    Styles: ``random`` (any index per interval), ``cyclic`` (``0, 1, ..., M-1``),
    ``long_runs`` (runs of 3 to 10 intervals on one graph), ``single`` (one graph).
    Shrinks to ``(0,)``.
    """
    if n_graphs < 1:
        raise ValueError("n_graphs must be >= 1")
    style = style if style is not None else draw(st.sampled_from(SIGNAL_STYLES))
    if style not in SIGNAL_STYLES:
        raise ValueError(f"unknown style {style!r}; choose from {SIGNAL_STYLES}")
    idx = st.integers(0, n_graphs - 1)
    if style == "single":
        return (draw(idx),)
    if style == "cyclic":
        return tuple(range(n_graphs))
    if style == "random":
        return tuple(draw(st.lists(idx, min_size=1, max_size=max_intervals)))
    runs = draw(st.lists(st.tuples(idx, st.integers(3, 10)), min_size=1, max_size=4))
    sig: list[int] = []
    for g, length in runs:
        sig.extend([g] * length)
    return tuple(sig)


@st.composite
def topologies(draw: st.DrawFn, n: int | None = None, min_n: int = 2, max_n: int = 5,
               min_graphs: int = 1, max_graphs: int = 3, kinds: Sequence[str] = GRAPH_KINDS,
               fast: bool | None = None, style: str | None = None,
               max_intervals: int = 12) -> Topology:
    """A :class:`gpc_verify.inputs.model.Topology`: a switching set of connected graphs, a dwell
    time and a (cyclic) switching signal."""
    n = _n(draw, n, min_n, max_n)
    graphs = draw(graph_sets(n=n, min_size=min_graphs, max_size=max_graphs, kinds=kinds))
    dwell = draw(dwell_times(fast=fast))
    sig = draw(switching_signals(len(graphs), max_intervals=max_intervals, style=style))
    return Topology(n, graphs, float(dwell), sig)


# --------------------------------------------------------------------------------------
# (A, B): stabilizable pairs of every kind
# --------------------------------------------------------------------------------------

SYSTEM_KINDS: tuple[str, ...] = (
    "controllable", "uncontrollable_stable", "unstable", "marginal", "multi_input", "badly_scaled",
)


@dataclass(frozen=True)
class SystemSample(PairDims):
    """A generated agent pair ``(A, B)`` of eq. (1) with its kind.

    Attributes
    ----------
    A, B : ndarray
        ``d x d`` and ``d x p``.
    kind : str
        One of :data:`SYSTEM_KINDS`.
    info : dict
        Construction facts a test can check independently, e.g. ``marginal_eig`` (the
        eigenvalue placed on the imaginary axis), ``uncontrollable_dim``, ``exponents``.
    """

    A: np.ndarray
    B: np.ndarray
    kind: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def pair(self) -> tuple[np.ndarray, np.ndarray]:
        return self.A, self.B


def controllability_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``[B, AB, ..., A^{d-1} B]``."""
    d = A.shape[0]
    blocks = [B]
    for _ in range(d - 1):
        blocks.append(A @ blocks[-1])
    return np.hstack(blocks)


def controllability_rank(A: np.ndarray, B: np.ndarray, rtol: float = 1e-9) -> int:
    """Numerical rank of the controllability matrix (singular values above ``rtol * s_max``).

    Rows are scaled to unit norm first, so a diagonal similarity (bad scaling) does not
    change the answer.
    """
    C = controllability_matrix(A, B)
    nrm = np.linalg.norm(C, axis=1)
    nrm[nrm == 0] = 1.0
    sv = np.linalg.svd(C / nrm[:, None], compute_uv=False)
    if sv.size == 0 or sv[0] == 0:
        return 0
    return int(np.sum(sv > rtol * sv[0]))


def _is_controllable(A: np.ndarray, B: np.ndarray) -> bool:
    return controllability_rank(A, B) == A.shape[0]


@st.composite
def _unimodular(draw: st.DrawFn, d: int) -> tuple[np.ndarray, np.ndarray]:
    """``T = U L`` with unit upper / unit lower triangular ``U, L`` of small grid entries:
    ``det T = 1`` and the entries shrink to the identity. Returns ``(T, T^{-1})``."""
    U = np.eye(d)
    L = np.eye(d)
    for i in range(d):
        for k in range(d):
            if k > i:
                U[i, k] = draw(grid_values(1.0))
            elif k < i:
                L[i, k] = draw(grid_values(1.0))
    T = U @ L
    Tinv = np.linalg.solve(L, np.linalg.solve(U, np.eye(d)))
    return T, Tinv


def _controllable_pair(draw: st.DrawFn, d: int, p: int, bound: float) -> tuple[np.ndarray, np.ndarray]:
    A = _grid_matrix(draw, d, d, bound)
    B = _grid_matrix(draw, d, p, bound)
    assume(_is_controllable(A, B))
    return A, B


def _max_real(A: np.ndarray) -> float:
    return float(np.max(np.linalg.eigvals(A).real))


@st.composite
def systems(draw: st.DrawFn, kind: str | None = None, min_d: int = 1, max_d: int = 3,
            max_p: int = 2, bound: float = 3.0, bb_norm_le_one: bool = False,
            kinds: Sequence[str] = SYSTEM_KINDS) -> SystemSample:
    """Stabilizable pairs ``(A, B)`` of the requested kind (one of :data:`SYSTEM_KINDS`).

    Kinds
    -----
    controllable
        ``rank [B, AB, ..., A^{d-1}B] = d``.
    uncontrollable_stable
        Stabilizable but not controllable: ``[[A11, A12], [0, A22]]``, ``B = [B1; 0]`` with
        ``(A11, B1)`` controllable and ``A22`` Hurwitz (triangular with negative diagonal, or
        a damped rotation block), then a random similarity ``T`` (``det T = 1``).
        Needs ``d >= 2``.
    unstable
        Controllable with ``max Re lambda(A) >= 1/2`` (a half-integer shift ``A + cI`` is
        applied when needed; controllability is shift invariant).
    marginal
        ``A = T blkdiag(J, A_rest) T^{-1}`` with ``J = [0]`` or ``[[0, w], [-w, 0]]``: an
        eigenvalue exactly on the imaginary axis (``info["marginal_eig"]``).
    multi_input
        Controllable with ``p >= 2`` inputs.
    badly_scaled
        ``D A D^{-1}``, ``D B E`` for a controllable pair, ``D = diag(10^e_i)``,
        ``E = diag(10^f_j)``, with exponents in ``[-2, 2]`` and spread at least 2 decades
        (entries bounded by ``bound * 10^4``).

    Parameters
    ----------
    bb_norm_le_one : bool
        Rescale ``B`` so that ``lambda_max(B B^T) <= 1`` (hypothesis of Corollaries 1, 2).

    Every sample satisfies :func:`gpc_verify.inputs.model.is_stabilizable`.
    """
    if kind is None:
        kind = draw(st.sampled_from(tuple(kinds)))
    if kind not in SYSTEM_KINDS:
        raise ValueError(f"unknown system kind {kind!r}; choose from {SYSTEM_KINDS}")
    info: dict[str, Any] = {}
    if kind in ("uncontrollable_stable", "marginal", "badly_scaled"):
        min_d = max(min_d, 2)
    max_d = max(max_d, min_d)
    d = draw(st.integers(min_d, max_d))
    if kind == "multi_input":
        p = draw(st.integers(2, max(2, max_p)))
    else:
        p = draw(st.integers(1, max(1, max_p)))

    if kind in ("controllable", "multi_input"):
        A, B = _controllable_pair(draw, d, p, bound)
    elif kind == "unstable":
        A, B = _controllable_pair(draw, d, p, bound)
        mr = _max_real(A)
        if mr < 0.5:
            c = math.ceil((0.5 - mr) * 2.0 - 1e-12) / 2.0
            A = A + c * np.eye(d)
            info["shift"] = c
    elif kind == "uncontrollable_stable":
        d1 = draw(st.integers(1, d - 1))
        d2 = d - d1
        A11, B1 = _controllable_pair(draw, d1, p, bound)
        A12 = _grid_matrix(draw, d1, d2, bound)
        A22 = np.zeros((d2, d2))
        use_rot = d2 >= 2 and draw(st.booleans())
        if use_rot:
            a = draw(grid_values(bound, positive=True))
            w = draw(grid_values(bound, positive=True))
            A22[:2, :2] = [[-a, w], [-w, -a]]
            start = 2
        else:
            start = 0
        for i in range(start, d2):
            A22[i, i] = draw(grid_values(bound, negative=True))
        for i in range(d2):
            for k in range(max(i + 1, start), d2):
                A22[i, k] = draw(grid_values(bound))
        M = np.block([[A11, A12], [np.zeros((d2, d1)), A22]])
        Bm = np.vstack([B1, np.zeros((d2, p))])
        T, Tinv = draw(_unimodular(d))
        A, B = T @ M @ Tinv, T @ Bm
        info.update(uncontrollable_dim=d2, uncontrollable_eigs=np.linalg.eigvals(A22).tolist())
    elif kind == "marginal":
        rot = d >= 2 and draw(st.booleans())
        if rot:
            w = draw(grid_values(bound, positive=True))
            J = np.array([[0.0, w], [-w, 0.0]])
            info["marginal_eig"] = complex(0.0, w)
        else:
            J = np.zeros((1, 1))
            info["marginal_eig"] = 0j
        r = d - J.shape[0]
        A_rest = _grid_matrix(draw, r, r, bound)
        M = np.block([[J, np.zeros((J.shape[0], r))], [np.zeros((r, J.shape[0])), A_rest]])
        T, Tinv = draw(_unimodular(d))
        A = T @ M @ Tinv
        B = _grid_matrix(draw, d, p, bound)
        assume(_is_controllable(A, B))
    else:  # badly_scaled
        A0, B0 = _controllable_pair(draw, d, p, bound)
        exps = draw(st.lists(st.integers(-2, 2), min_size=d, max_size=d))
        assume(max(exps) - min(exps) >= 2)
        fexp = draw(st.lists(st.integers(-2, 2), min_size=p, max_size=p))
        D = np.diag(10.0 ** np.array(exps, float))
        Dinv = np.diag(10.0 ** -np.array(exps, float))
        E = np.diag(10.0 ** np.array(fexp, float))
        A, B = D @ A0 @ Dinv, D @ B0 @ E
        info.update(exponents=list(exps), input_exponents=list(fexp))
        nz = np.abs(np.concatenate([A.ravel(), B.ravel()]))
        nz = nz[nz > 0]
        assume(nz.size > 0 and nz.max() / nz.min() >= 100.0)

    if bb_norm_le_one:
        s = float(np.linalg.norm(B, 2))
        if s > 1.0:
            B = B / s
            info["b_scaled_by"] = 1.0 / s
    assume(is_stabilizable(A, B))
    return SystemSample(np.array(A, float), np.array(B, float), kind, info)


def stabilizable_pairs(**kwargs: Any) -> st.SearchStrategy[tuple[np.ndarray, np.ndarray]]:
    """``(A, B)`` tuples from :func:`systems` (same keyword arguments)."""
    return systems(**kwargs).map(lambda s: s.pair)


# --------------------------------------------------------------------------------------
# Q, gamma, epsilon, initial states
# --------------------------------------------------------------------------------------


def _ceil_half(v: float) -> float:
    return math.ceil(v * 2.0 - 1e-12) / 2.0


@st.composite
def spd_matrices(draw: st.DrawFn, d: int, max_cond: float = 10.0, diagonal: bool | None = None,
                 scale: float | None = None) -> np.ndarray:
    """``Q = Q^T > 0`` with condition number at most ``max_cond`` (protocol (2)).

    ``Q = s (S + c I)`` with ``S`` a symmetric grid matrix (diagonal when ``diagonal``),
    ``c`` the smallest half-integer making ``lambda_min(S + cI) >= 1`` and
    ``cond(S + cI) <= max_cond``, and ``s`` a scale from ``{1, 0.5, 2, 0.1, 0.05, 5, 10,
    0.01}``. Shrinks to the identity.
    """
    if max_cond < 1.0:
        raise ValueError("max_cond must be >= 1")
    if diagonal is None:
        diagonal = draw(st.booleans())
    S = np.zeros((d, d))
    for i in range(d):  # a fixed number of draws (whatever ``diagonal``) shrinks cleanly
        S[i, i] = draw(grid_values(3.0))
        for k in range(i + 1, d):
            v = draw(grid_values(2.0))
            S[i, k] = S[k, i] = 0.0 if diagonal else v
    if max_cond == 1.0:
        S = np.diag(np.full(d, S[0, 0]))
    lam = np.linalg.eigvalsh(S)
    lo, hi = float(lam[0]), float(lam[-1])
    need = 1.0 - lo
    if max_cond > 1.0:
        need = max(need, (hi - max_cond * lo) / (max_cond - 1.0))
    c = _ceil_half(need)
    # the half-integer rounding only increases c, which only lowers the condition number
    Q0 = S + c * np.eye(d)
    s = scale if scale is not None else draw(st.sampled_from(_SCALE_GRID))
    return s * Q0


def gammas(min_value: float = 0.1, max_value: float = 50.0) -> st.SearchStrategy[float]:
    """Translation factors ``gamma > 0`` (Theorem 1) from a grid (shrinks to 1)."""
    vals = tuple(v for v in _GAMMA_GRID if min_value <= v <= max_value)
    if not vals:
        raise ValueError(f"no gamma in [{min_value}, {max_value}]")
    return st.sampled_from(vals)


def epsilons(min_value: float = 0.2, max_value: float = 50.0) -> st.SearchStrategy[float]:
    """Gain factors ``epsilon > 0`` (Corollaries 1, 2) from a grid (shrinks to 1)."""
    vals = tuple(v for v in _EPSILON_GRID if min_value <= v <= max_value)
    if not vals:
        raise ValueError(f"no epsilon in [{min_value}, {max_value}]")
    return st.sampled_from(vals)


@st.composite
def initial_states(draw: st.DrawFn, n: int, d: int, bound: float = 3.0,
                   nonconsensus: bool = True) -> np.ndarray:
    """Initial states ``x0`` as an ``(N, d)`` array (row ``i`` is agent ``i``).

    With ``nonconsensus`` the agents do not all start equal (otherwise ``J_x = 0``
    trivially): if the drawn rows coincide, ``x0[0, 0]`` is moved by 1.
    """
    x0 = _grid_matrix(draw, n, d, bound)
    if nonconsensus and np.allclose(x0, x0[0]):
        x0[0, 0] += 1.0
    return x0


# --------------------------------------------------------------------------------------
# Lipschitz nonlinearities (eq. (22))
# --------------------------------------------------------------------------------------

#: Scalar functions with global Lipschitz constant 1 in the whitelisted language of
#: :class:`gpc_verify.inputs.model.Nonlinearity`; ``linear`` is the identity ``z``.
LIPSCHITZ_FUNCTIONS: tuple[str, ...] = ("sin", "tanh", "sat", "atan", "cos", "linear")


def _fmt(v: float) -> str:
    return repr(float(v))


@st.composite
def lipschitz_nonlinearities(draw: st.DrawFn, d: int,
                             functions: Sequence[str] = LIPSCHITZ_FUNCTIONS,
                             nonzero: bool = True, max_coef: float = 2.0) -> Nonlinearity:
    """Lipschitz ``f`` (eq. (22)) with an exactly computed constant ``mu``.

    Component ``i`` is ``"0"`` or ``c_i * g_i(a_i * x_{j_i})`` with ``g_i`` a 1-Lipschitz
    function (sin, tanh, sat, atan, cos, or the identity). Then

    ``||f(x) - f(y)||^2 = sum_i c_i^2 (g_i(a_i x_{j_i}) - g_i(a_i y_{j_i}))^2
    <= sum_j (sum_{i: j_i = j} (c_i a_i)^2) (x_j - y_j)^2``,

    so ``mu = sqrt(max_j sum_{i: j_i = j} (c_i a_i)^2)`` is a valid constant, and it is
    attained in the limit ``x -> y`` at a point where every ``g_i' = 1`` (so it is the
    best constant for sin, tanh, sat, atan and the identity). ``sat`` and ``abs``-type
    kinks make ``f`` non-differentiable at isolated points; pass ``functions`` without
    ``sat`` to respect the paper's differentiability assumption strictly.

    With ``nonzero`` (the paper takes ``mu > 0``) at least one component is nonzero.
    """
    bad = [g for g in functions if g not in LIPSCHITZ_FUNCTIONS]
    if bad or not functions:
        raise ValueError(f"unknown functions {bad}; choose from {LIPSCHITZ_FUNCTIONS}")
    coefs = tuple(c for c in _COEF_GRID if abs(c) <= max_coef)
    comps: list[str] = []
    weight = np.zeros(d)
    for i in range(d):
        on = draw(st.booleans())
        if not on and not (nonzero and i == d - 1 and not np.any(weight)):
            comps.append("0")
            continue
        g = draw(st.sampled_from(tuple(functions)))
        j = draw(st.integers(0, d - 1))
        c = draw(st.sampled_from(coefs))
        a = draw(st.sampled_from(_INNER_GRID))
        arg = f"x{j + 1}" if a == 1.0 else f"{_fmt(a)}*x{j + 1}"
        body = arg if g == "linear" else f"{g}({arg})"
        comps.append(f"{_fmt(c)}*{body}")
        weight[j] += (c * a) ** 2
    mu = float(math.sqrt(float(np.max(weight))))
    return Nonlinearity.parse(comps, mu, d)


@st.composite
def lipschitz_agents(draw: st.DrawFn, kind: str | None = None, min_d: int = 1, max_d: int = 3,
                     max_p: int = 2, functions: Sequence[str] = LIPSCHITZ_FUNCTIONS,
                     bb_norm_le_one: bool = False, max_coef: float = 1.0) -> Agent:
    """Agents of eq. (22): a stabilizable ``(A, B)`` from :func:`systems` and a Lipschitz
    ``f`` from :func:`lipschitz_nonlinearities`."""
    s = draw(systems(kind=kind, min_d=min_d, max_d=max_d, max_p=max_p, bb_norm_le_one=bb_norm_le_one))
    f = draw(lipschitz_nonlinearities(s.d, functions=functions, max_coef=max_coef))
    return Agent(s.A, s.B, f)
