"""The strategies generate what they claim (gpc_verify/search/strategies.py, graph_strategies.py).

Graphs are connected and simple (Section II.A); every ``(A, B)`` is stabilizable and of its
kind; ``Q`` is SPD with the condition-number bound; the Lipschitz constant of each
generated ``f`` (eq. (22)) is a true bound and, for the functions with slope 1 at 0, the
best one; shrinking reaches small readable examples.
"""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import find, given, settings
from hypothesis import strategies as st

from gpc_verify.inputs.model import Topology, is_stabilizable
from gpc_verify.search import graph_strategies as gg
from gpc_verify.search import strategies as gs

# ------------------------------------------------------------------------------ graphs


def _check_simple_connected(n: int, edges: tuple) -> nx.Graph:
    assert edges, "empty graph"
    assert all(isinstance(i, int) and isinstance(k, int) for i, k in edges)
    assert all(0 <= i < k < n for i, k in edges), edges  # 0-based, i < k, no self-loops
    assert len(set(edges)) == len(edges), "repeated edge"
    assert list(edges) == sorted(edges)
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_edges_from(edges)
    assert nx.is_connected(g), edges
    return g


@pytest.mark.parametrize("kind", gg.GRAPH_KINDS)
@given(data=st.data())
def test_graphs_connected_simple_and_of_their_kind(kind: str, data: st.DataObject) -> None:
    n = data.draw(gg.node_counts(2, 7), label="n")
    edges = data.draw(gg.connected_graphs(n=n, kinds=[kind]), label="edges")
    g = _check_simple_connected(n, edges)
    deg = sorted(d for _, d in g.degree())
    if kind in ("tree", "path", "star"):
        assert len(edges) == n - 1 and nx.is_tree(g)
    if kind == "path":
        assert max(deg) <= 2
    if kind == "star":
        assert deg[-1] == n - 1
    if kind == "cycle":
        assert deg == ([1, 1] if n == 2 else [2] * n)
    if kind == "complete":
        assert len(edges) == n * (n - 1) // 2


@given(gg.random_connected_graphs(n=6, density=1.0))
def test_random_graph_density_one_is_complete(edges: tuple) -> None:
    assert len(edges) == 15


@given(gg.random_connected_graphs(n=6, density=0.0))
def test_random_graph_density_zero_is_a_tree(edges: tuple) -> None:
    _check_simple_connected(6, edges)
    assert len(edges) == 5


def test_prufer_decode_is_a_bijection_onto_labelled_trees() -> None:
    n = 5
    seen = set()
    for seq in itertools.product(range(n), repeat=n - 2):
        t = gg.prufer_decode(seq, n)
        _check_simple_connected(n, t)
        assert len(t) == n - 1
        seen.add(t)
    assert len(seen) == n ** (n - 2)  # Cayley's formula


@given(gg.graph_sets(min_n=2, max_n=6, min_size=1, max_size=4))
def test_graph_sets_share_the_nodes_and_are_distinct(graphs: tuple) -> None:
    n = 1 + max(k for g in graphs for _, k in g)
    for g in graphs:
        _check_simple_connected(n, g)
    assert len(set(graphs)) == len(graphs)


@given(gg.edge_disjoint_spanning_trees(min_n=4, max_n=7))
def test_edge_disjoint_spanning_trees(pair: tuple) -> None:
    t1, t2 = pair
    n = len(t1) + 1
    for t in (t1, t2):
        g = _check_simple_connected(n, t)
        assert nx.is_tree(g)
    assert not set(t1) & set(t2)


@given(gg.topologies(min_n=2, max_n=5))
def test_topologies_are_valid(topo: Topology) -> None:
    assert isinstance(topo, Topology)
    assert topo.dwell > 0
    for g in topo.graphs:
        _check_simple_connected(topo.n, g)
    assert all(0 <= s < len(topo.graphs) for s in topo.signal)
    # the intervals cover the horizon with the dwell time between switches
    iv = topo.intervals(3.0)
    assert iv[0][0] == 0.0 and math.isclose(iv[-1][1], 3.0)
    assert all(b - a <= topo.dwell + 1e-12 for a, b, _ in iv)


@given(gg.topologies(min_n=3, max_n=4, min_graphs=2, max_graphs=3, fast=True))
def test_fast_switching_has_small_dwell(topo: Topology) -> None:
    assert topo.dwell <= 0.2


@given(st.integers(1, 4).flatmap(lambda m: st.tuples(st.just(m), gg.switching_signals(m, style="long_runs"))))
def test_long_runs_signal(arg: tuple) -> None:
    m, sig = arg
    assert all(0 <= s < m for s in sig)
    runs = [len(list(grp)) for _, grp in itertools.groupby(sig)]
    assert len(sig) >= 3 and max(runs) >= 3


@given(st.integers(1, 4).flatmap(lambda m: st.tuples(st.just(m), gg.switching_signals(m, max_intervals=9))))
def test_switching_signals_index_the_set(arg: tuple) -> None:
    m, sig = arg
    assert 1 <= len(sig) and all(0 <= s < m for s in sig)


# ------------------------------------------------------------------------------ (A, B)


def _pbh_deficient_eigs(A: np.ndarray, B: np.ndarray, tol: float = 1e-8) -> list[complex]:
    d = A.shape[0]
    out = []
    for s in np.linalg.eigvals(A):
        sv = np.linalg.svd(np.hstack([A - s * np.eye(d), B]), compute_uv=False)
        if sv[-1] <= tol * max(1.0, sv[0]):
            out.append(complex(s))
    return out


@pytest.mark.parametrize("kind", gs.SYSTEM_KINDS)
@given(data=st.data())
def test_systems_are_stabilizable_and_of_their_kind(kind: str, data: st.DataObject) -> None:
    s = data.draw(gs.systems(kind=kind, max_d=4, max_p=3), label="system")
    A, B = s.A, s.B
    d, p = s.d, s.p
    assert A.shape == (d, d) and B.shape == (d, p) and s.kind == kind
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(B))
    assert is_stabilizable(A, B)
    rank = gs.controllability_rank(A, B)
    if kind in ("controllable", "unstable", "multi_input", "badly_scaled"):
        assert rank == d
    if kind == "multi_input":
        assert p >= 2
    if kind == "unstable":
        assert np.max(np.linalg.eigvals(A).real) >= 0.5 - 1e-9
    if kind == "uncontrollable_stable":
        C = gs.controllability_matrix(A, B)
        sv = np.linalg.svd(C, compute_uv=False)
        assert sv[-1] <= 1e-9 * sv[0], "controllability matrix is not rank deficient"
        assert rank < d
        bad = _pbh_deficient_eigs(A, B)
        assert bad, "no uncontrollable mode found by PBH"
        assert all(z.real < 0 for z in bad), bad  # the uncontrollable modes are stable
    if kind == "marginal":
        z = s.info["marginal_eig"]
        scale = max(1.0, float(np.linalg.norm(A, 2)))
        smin = np.linalg.svd(A - z * np.eye(d), compute_uv=False)[-1]
        assert smin <= 1e-10 * scale, "A - j w I is not singular"
        eig = np.linalg.eigvals(A)
        assert np.min(np.abs(eig - z)) <= 1e-5 * scale
        assert abs(z.real) == 0.0
    if kind == "badly_scaled":
        nz = np.abs(np.concatenate([A.ravel(), B.ravel()]))
        nz = nz[nz > 0]
        assert nz.max() / nz.min() >= 100.0
        assert nz.max() <= 3.0 * 1e4


@given(gs.systems(max_d=3, max_p=2))
def test_any_system_is_stabilizable(s: gs.SystemSample) -> None:
    assert is_stabilizable(s.A, s.B)
    assert s.kind in gs.SYSTEM_KINDS


@given(gs.systems(max_d=3, max_p=3, bb_norm_le_one=True))
def test_bb_norm_le_one_for_the_corollaries(s: gs.SystemSample) -> None:
    assert np.max(np.linalg.eigvalsh(s.B @ s.B.T)) <= 1.0 + 1e-12
    assert is_stabilizable(s.A, s.B)


# ------------------------------------------------------------------------------ Q, gamma, eps, x0


@pytest.mark.parametrize("max_cond", [1.0, 2.0, 10.0, 100.0])
@given(data=st.data())
def test_q_is_spd_with_bounded_condition_number(max_cond: float, data: st.DataObject) -> None:
    d = data.draw(st.integers(1, 4), label="d")
    Q = data.draw(gs.spd_matrices(d, max_cond=max_cond), label="Q")
    assert Q.shape == (d, d)
    assert np.array_equal(Q, Q.T)
    lam = np.linalg.eigvalsh(Q)
    assert lam[0] > 0
    assert lam[-1] / lam[0] <= max_cond * (1 + 1e-9)
    np.linalg.cholesky(Q)


@pytest.mark.parametrize("max_cond", [1.0, 1.5, 2.0, 10.0, 100.0])
def test_q_shift_is_the_smallest_half_integer_that_bounds_the_condition_number(max_cond: float) -> None:
    assert gs.smallest_shift(-1.0, 3.0, 2.0) == 5.0        # (3 + 5) / (-1 + 5) = 2 exactly
    for lo in (-3.0, -1.5, 0.0, 0.5, 2.0):
        # condition number 1 only for a multiple of I, which spd_matrices then draws
        for hi in (lo,) if max_cond == 1.0 else (lo, lo + 0.5, lo + 3.0, lo + 7.0):
            c = gs.smallest_shift(lo, hi, max_cond)
            assert c * 2 == round(c * 2)
            assert lo + c >= 1.0 and (hi + c) / (lo + c) <= max_cond * (1 + 1e-12)
            c0 = c - 0.5                                  # half a step less fails one of the two
            assert lo + c0 < 1.0 or (hi + c0) / (lo + c0) > max_cond * (1 + 1e-12), (lo, hi, c)


@given(gs.gammas(), gs.epsilons())
def test_gamma_epsilon_positive(gamma: float, eps: float) -> None:
    assert gamma > 0 and eps > 0 and math.isfinite(gamma) and math.isfinite(eps)


@given(st.integers(2, 5).flatmap(lambda n: st.tuples(st.just(n), gs.initial_states(n, 2))))
def test_initial_states_shape_and_disagreement(arg: tuple) -> None:
    n, x0 = arg
    assert x0.shape == (n, 2)
    assert not np.allclose(x0, x0[0])


# ------------------------------------------------------------------------------ Lipschitz f


@given(data=st.data())
def test_lipschitz_constant_is_a_true_bound(data: st.DataObject) -> None:
    d = data.draw(st.integers(1, 4), label="d")
    f = data.draw(gs.lipschitz_nonlinearities(d), label="f")
    assert f.d == d and f.lipschitz > 0
    F = f.numpy()
    seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
    rng = np.random.default_rng(seed)
    for scale in (1e-3, 1.0, 10.0):
        X = rng.normal(scale=3.0, size=(200, d))
        Y = X + rng.normal(scale=scale, size=(200, d))
        lhs = np.linalg.norm(F(X) - F(Y), axis=1)
        rhs = f.lipschitz * np.linalg.norm(X - Y, axis=1)
        assert np.all(lhs <= rhs + 1e-9 * (1 + rhs)), float(np.max(lhs - rhs))


@given(data=st.data())
def test_lipschitz_constant_is_attained_without_cos(data: st.DataObject) -> None:
    """All of sin, tanh, sat, atan and the identity have slope 1 at 0, so the computed
    ``mu`` is the best constant: it is approached by pairs near the origin."""
    d = data.draw(st.integers(1, 3), label="d")
    f = data.draw(gs.lipschitz_nonlinearities(d, functions=("sin", "tanh", "sat", "atan", "linear")),
                  label="f")
    F = f.numpy()
    h = 1e-6
    ratios = []
    for j in range(d):
        e = np.zeros((1, d))
        e[0, j] = h
        ratios.append(float(np.linalg.norm(F(e) - F(-e)) / (2 * h)))
    assert max(ratios) >= f.lipschitz * (1 - 1e-6)


@given(st.integers(1, 3).flatmap(lambda d: gs.lipschitz_agents(min_d=d, max_d=d)))
def test_lipschitz_agents(agent) -> None:  # noqa: ANN001 - model.Agent
    assert agent.f is not None and agent.mu > 0
    assert is_stabilizable(agent.A, agent.B)


# ------------------------------------------------------------------------------ shrinking

_FIND = settings(database=None, max_examples=300, derandomize=True)


def test_shrinking_gives_small_graphs() -> None:
    g = find(gg.connected_graphs(min_n=2, max_n=7), lambda e: True, settings=_FIND)
    assert g == ((0, 1),)
    t = find(gg.topologies(min_n=2, max_n=5, min_graphs=2, max_graphs=3),
             lambda tp: len(tp.graphs) >= 2, settings=_FIND)
    assert t.n == 3 and len(t.graphs) == 2 and t.signal in ((0,), (0, 1)) and t.dwell == 0.5


def test_shrinking_gives_readable_systems() -> None:
    s = find(gs.systems(kind="controllable"), lambda s: True, settings=_FIND)
    assert s.A.tolist() == [[0.0]] and s.B.tolist() == [[1.0]]
    v = find(gs.systems(kind="uncontrollable_stable"), lambda s: True, settings=_FIND)
    assert v.d == 2 and set(np.abs(v.A).ravel()) <= {0.0, 0.5, 1.0}
    q = find(gs.spd_matrices(2), lambda q: True, settings=_FIND)
    assert q.tolist() == [[1.0, 0.0], [0.0, 1.0]]
    x0 = find(gs.initial_states(3, 1), lambda x: True, settings=_FIND)
    assert x0.tolist() == [[1.0], [0.0], [0.0]]


def test_shrinking_gives_readable_nonlinearity() -> None:
    f = find(gs.lipschitz_nonlinearities(2), lambda f: True, settings=_FIND)
    assert f.components == ("0", "1.0*sin(x1)") and f.lipschitz == 1.0


@pytest.mark.parametrize("kinds", [[], ["path", "no-such-kind"], ["no-such-kind"]])
def test_graph_kinds_are_checked_before_drawing(kinds: list[str]) -> None:
    """An empty or unknown list of graph kinds is refused when drawn, naming the kinds to choose from."""
    with pytest.raises(ValueError, match="choose from"):
        find(gg.connected_graphs(n=3, kinds=kinds), lambda g: True)
