"""Hypothesis strategies for the interaction graphs, dwell times and switching signals of the paper.

Every strategy here generates an object of the family of Section II.A of Xi et al.: connected
undirected interaction graphs on ``N`` nodes (trees, paths, stars, cycles, complete and random
connected graphs), switching sets of them (including pairs of edge-disjoint spanning trees, for
which every switch resets every current weight), dwell times ``T_d`` and switching signals, and
the :class:`gpc_verify.inputs.model.Topology` they make together. The pairs ``(A, B)``, costs and
the other numbers are drawn by :mod:`gpc_verify.search.strategies`.

Design rules (as in :mod:`gpc_verify.search.strategies`)
-------------------------------------------------------
* **Shrinking gives readable counterexamples.** Node counts come from small integer ranges and
  dwell times from grids ordered simplest first, so a shrunk counterexample has few agents.
* **Construct, then check.** Each graph is built connected (e.g. a Pruefer-decoded tree plus extra
  edges) and asserted with :func:`gpc_verify.inputs.model.is_connected`.
* Graph nodes are 0-based; edges are sorted tuples ``(i, k)`` with ``i < k``
  (``docs/ARCHITECTURE.md``).
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence

from hypothesis import strategies as st

from gpc_verify.inputs.model import Edge, Topology, is_connected

__all__ = [
    "GRAPH_KINDS", "SIGNAL_STYLES", "node_counts", "trees", "paths", "stars", "cycles", "complete_graphs",
    "random_connected_graphs", "connected_graphs", "graph_sets", "edge_disjoint_spanning_trees",
    "dwell_times", "switching_signals", "topologies", "prufer_decode",
]

_DWELL_GRID: tuple[float, ...] = (0.5, 1.0, 0.2, 0.1, 2.0, 0.05, 5.0)
_FAST_DWELL_GRID: tuple[float, ...] = (0.2, 0.1, 0.05)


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

    With ``distinct`` the graphs have different edge sets, as many of the drawn size as
    ``10 * size`` draws find: a set can then hold fewer than ``min_size`` graphs when ``N`` has few
    connected graphs or the drawn kinds repeat (``N = 2`` has a single connected simple graph, so
    the set is then a singleton). The bound keeps every draw finite, as hypothesis needs.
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
