"""Tests of :mod:`gpc_verify.run.simulate` against independent facts.

Closed forms (two agents, scalar), the invariant eq. (4), a naive dense implementation of
eq. (3), the reset rule of Section II on a hand-built case, the bookkeeping of V (eq. (10)) and
its derivative (eq. (11), the expression after eq. (13)), and the stored counterexample to
consensus under switching. No mocks, no timing assertions.
"""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from gpc_verify.core.errors import SpecError
from gpc_verify.design.methods import Design, design_theorem1
from gpc_verify.inputs.model import Agent, Nonlinearity, Topology, laplacian
from gpc_verify.run.dense import simulate_dense_reference
from gpc_verify.run.sim_result import pair_arrays, pair_index, pair_position
from gpc_verify.run.simulate import simulate

# Example 1 of Section V (A, B, Q, gamma = 5)
A1 = np.array([[-3.375, -4.500, -4.125, -3.250],
               [1.625, -1.500, -1.125, 1.250],
               [-0.875, 0.500, -1.625, 1.750],
               [1.750, 3.500, 2.750, -0.500]])
B1 = np.array([[0.0], [1.5], [0.0], [0.0]])
Q1 = np.array([[0.10, 0.02, 0.01, 0.00],
               [0.02, 0.10, 0.01, 0.02],
               [0.01, 0.01, 0.10, 0.03],
               [0.00, 0.02, 0.03, 0.10]])
X01 = np.array([[-1, 0, -4, 5], [5, -4, -8, -2], [-7, 3, -4, 7], [-2, 7, -1, -5], [4, 6, -1, -3],
                [8, 1, 5, -4]], dtype=float)
# four connected graphs on six nodes (a stand-in: the paper's Fig. 1 is not in its source)
G6 = (((0, 1), (1, 2), (2, 3), (3, 4), (4, 5)),
      ((0, 1), (0, 2), (0, 3), (0, 4), (0, 5)),
      ((0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (0, 5)),
      ((0, 2), (2, 4), (0, 4), (1, 3), (3, 5), (1, 5), (0, 1)))


def given(K_u: np.ndarray, K_w: np.ndarray, gamma: float | None = None, R: np.ndarray | None = None,
          epsilon: float | None = None) -> Design:
    """A plain design container for given gains (no certificate)."""
    return Design(method="given", gamma=gamma, epsilon=epsilon, R=R, K_u=np.atleast_2d(K_u),
                  K_w=np.atleast_2d(K_w), checks=[], solver={})


@pytest.fixture(scope="module")
def example1() -> tuple[Agent, Design, Topology]:
    des = design_theorem1(A1, B1, Q1, 5.0)
    top = Topology.random_signal(6, G6, 0.5, 6.0, seed=3)
    return Agent(A1, B1), des, top


@pytest.fixture(scope="module")
def example1_run(example1: tuple[Agent, Design, Topology]):
    agent, des, top = example1
    return simulate(agent, Q1, des, top, X01, 6.0, rtol=1e-10, atol=1e-12, pair_weights=True)


# --------------------------------------------------------------------------------------
# closed forms and invariants
# --------------------------------------------------------------------------------------


def test_two_agents_scalar_closed_form() -> None:
    """N = 2, a = 0, b = 1, one edge: e = x2 - x1 obeys e' = -2 k w e, w' = k_w e^2.

    Conserved: e^2 + (2k/k_w) w^2 = C, so w' = k_w C - 2k w^2 (a Riccati equation solved by
    tanh), e = e0 exp(-2k int w), and int e^2 = (w - 1)/k_w gives J_x and J*_{x(t)} exactly.
    """
    k, kw, q, gam = 0.7, 1.3, 0.4, 2.0
    x0 = np.array([[1.0], [-2.0]])
    e0 = x0[1, 0] - x0[0, 0]
    top = Topology(2, (((0, 1),),), 0.75, (0,))
    res = simulate(Agent(np.zeros((1, 1)), np.ones((1, 1))), [[q]], given([[k]], [[kw]], gamma=gam),
                   top, x0, 3.0, rtol=1e-11, atol=1e-13, pair_weights=True)
    C = e0**2 + 2 * k / kw
    alpha, beta = kw * C, 2 * k
    c = math.atanh(math.sqrt(beta / alpha))
    s = np.sqrt(alpha * beta) * res.t + c
    w = np.sqrt(alpha / beta) * np.tanh(s)
    int_w = (np.log(np.cosh(s)) - math.log(math.cosh(c))) / beta
    e = e0 * np.exp(-2 * k * int_w)
    np.testing.assert_allclose(res.w[:, 0], w, rtol=1e-9)
    np.testing.assert_allclose(res.x[:, 1, 0] - res.x[:, 0, 0], e, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(res.xbar[:, 0], -0.5, rtol=0, atol=1e-11)      # a = 0: mean constant
    np.testing.assert_allclose(res.J_x, q * (w - 1) / kw, rtol=1e-8, atol=1e-13)  # 2 sum e_i^2 q = q e^2
    np.testing.assert_allclose(res.J_star_xt, gam * (w - 1) / 2, rtol=1e-8, atol=1e-13)
    assert res.J_star_x0 is None and res.V is None and res.J_star is None  # no certificate R
    # intervals of the same graph reset nothing: w is continuous across t = 0.75, 1.5, 2.25
    assert len(res.V_jumps) == 0
    for j in np.flatnonzero(np.diff(res.t) == 0):
        assert res.w[j + 1, 0] == res.w[j, 0]


def test_unstable_mean_keeps_disagreement() -> None:
    """a = 1: xbar grows like e^t; the disagreement must still match the (e, w) ODE at t = 40."""
    a, k, kw = 1.0, 0.5, 0.01
    top = Topology(2, (((0, 1),),), 10.0, (0,))
    x0 = np.array([[3.0], [1.0]])
    res = simulate(Agent(np.array([[a]]), np.ones((1, 1))), [[1.0]], given([[k]], [[kw]]), top, x0, 40.0,
                   atol=1e-20, pair_weights=True)

    def f(t: float, y: np.ndarray) -> list[float]:
        e, w = y
        return [(a - 2 * k * w) * e, kw * e * e]

    ref = solve_ivp(f, (0, 40), [x0[1, 0] - x0[0, 0], 1.0], method="DOP853", rtol=1e-12, atol=1e-300,
                    t_eval=[10, 20, 30, 40])
    for tt, e_ref, w_ref in zip(ref.t, ref.y[0], ref.y[1]):
        j = np.flatnonzero(res.t == tt)[-1]
        assert res.xbar[j, 0] == pytest.approx(2.0 * math.exp(tt), rel=1e-7)
        np.testing.assert_allclose(res.e[j, :, 0], [-e_ref / 2, e_ref / 2], rtol=1e-6)
        assert res.w[j, 0] == pytest.approx(w_ref, rel=1e-9)
    # at t = 40 x ~ 5e17: x_2 - x_1 formed from x would be rounding noise (ulp 64), e is not
    assert res.disagreement[-1] == pytest.approx(abs(ref.y[0, -1]) / 2, rel=1e-6)
    assert res.disagreement[-1] < 1e-2 and np.spacing(res.xbar[-1, 0]) > 1.0


def test_mean_follows_expm_eq4() -> None:
    """Eq. (4): with f = 0 the mean obeys xbar' = A xbar, so xbar(t) = expm(A t) xbar(0)."""
    rng = np.random.default_rng(7)
    A = np.array([[0.3, 1.0], [-1.0, 0.2]])
    B = np.array([[0.0], [1.0]])
    des = design_theorem1(A, B, np.eye(2) * 0.5, 2.0)
    graphs = (((0, 1), (1, 2), (2, 3), (3, 4)), ((0, 2), (2, 4), (1, 4), (1, 3)), ((0, 4), (1, 4), (2, 4), (3, 4)))
    top = Topology.random_signal(5, graphs, 0.4, 8.0, seed=11)
    x0 = rng.normal(size=(5, 2)) * 3
    res = simulate(Agent(A, B), np.eye(2), des, top, x0, 8.0)
    xbar_exact = np.array([expm(A * t) @ x0.mean(axis=0) for t in res.t])
    np.testing.assert_allclose(res.xbar, xbar_exact, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(res.x.mean(axis=1), xbar_exact, rtol=1e-8, atol=1e-9)
    # the disagreement keeps mean zero and the re-projection removes only round-off (|x| ~ 10);
    # a drift of the mean through the integrator would be of the order of its tolerance, 1e-6
    np.testing.assert_allclose(res.e.mean(axis=1), 0.0, atol=1e-10)
    assert res.integrator["reprojection"]["max_mean_removed"] < 1e-10


@pytest.mark.parametrize("nonlinear", [False, True])
def test_agrees_with_dense_kron_reference(nonlinear: bool) -> None:
    """The centred sparse engine against a naive dense np.kron implementation of eq. (3) (and (22))."""
    rng = np.random.default_rng(5)
    A = np.array([[0.0, 1.0], [-1.0, -0.5]])
    B = np.array([[0.0], [1.0]])
    f = Nonlinearity.parse(["0.3*sin(x2)", "0.2*tanh(x1)"], 0.3, 2) if nonlinear else None
    des = design_theorem1(A, B, np.eye(2), 1.0)
    graphs = (((0, 1), (1, 2), (2, 3), (3, 4)), ((0, 2), (2, 4), (1, 4), (1, 3)))
    top = Topology.random_signal(5, graphs, 0.5, 4.0, seed=2)
    x0 = rng.normal(size=(5, 2)) * 2
    agent = Agent(A, B, f)
    res = simulate(agent, np.eye(2), des, top, x0, 4.0, rtol=1e-11, atol=1e-13, pair_weights=True)
    ref = simulate_dense_reference(agent, np.eye(2), des, top, x0, 4.0, rtol=1e-11, atol=1e-13)
    np.testing.assert_array_equal(res.t, ref.t)
    np.testing.assert_allclose(res.x, ref.x, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(res.w, ref.w, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(res.J_x, ref.J_x, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("case", ["two_inputs", "K_w_full_rank", "K_w_indefinite"])
def test_factored_rates_agree_with_dense_kron_reference(case: str) -> None:
    """The right-hand side factors K_w = F^T diag(s) F: F = K_u when K_w = K_u^T K_u (here with
    p = 2 inputs), the eigenvectors of K_w otherwise (a full-rank and an indefinite K_w). Each
    against the dense np.kron implementation of eq. (3) in both weight modes; V' from the state
    against central differences of V, and (Theorem 1 gains) against the paper's V' after eq. (13)."""
    rng = np.random.default_rng(11)
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -2.0, -1.5]])
    B = np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.5]]) if case == "two_inputs" else np.array([[0.0], [0.0], [1.0]])
    des = design_theorem1(A, B, np.eye(3), 2.0)
    if case == "K_w_full_rank":
        des = given(des.K_u, des.K_w + 0.2 * np.eye(3), des.gamma, des.R)
    elif case == "K_w_indefinite":
        des = given(des.K_u, des.K_w - 0.05 * np.eye(3), des.gamma, des.R)
    graphs = (((0, 1), (1, 2), (2, 3), (3, 4)), ((0, 2), (2, 4), (1, 4), (1, 3)), ((0, 4), (1, 2), (2, 3), (3, 4)))
    top = Topology.random_signal(5, graphs, 0.4, 2.4, seed=4)
    x0 = rng.normal(size=(5, 3))
    agent = Agent(A, B)
    ref = simulate_dense_reference(agent, np.eye(3), des, top, x0, 2.4, rtol=1e-11, atol=1e-13)
    for pair_weights in (True, False):
        res = simulate(agent, np.eye(3), des, top, x0, 2.4, rtol=1e-11, atol=1e-13, pair_weights=pair_weights)
        np.testing.assert_allclose(res.x, ref.x, rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(res.J_x, ref.J_x, rtol=1e-8, atol=1e-10)
        if res.w is not None:
            np.testing.assert_allclose(res.w, ref.w, rtol=1e-8, atol=1e-9)
        assert res.vdot_actual is not None and res.vdot_formula is not None and res.V is not None
        if case == "two_inputs":   # Theorem 1 gains: V' after eq. (13) equals dV/dt from the state
            scale = np.max(np.abs(res.vdot_actual))
            np.testing.assert_allclose(res.vdot_formula, res.vdot_actual, rtol=0, atol=1e-9 * scale)
        fine = simulate(agent, np.eye(3), des, top, x0, 0.8, rtol=1e-12, atol=1e-14, samples_per_interval=200,
                        pair_weights=pair_weights)
        assert fine.V is not None and fine.vdot_actual is not None
        for m in range(len(fine.signal)):
            idx = np.flatnonzero(fine.interval == m)
            fd = (fine.V[idx][2:] - fine.V[idx][:-2]) / (fine.t[idx][2:] - fine.t[idx][:-2])
            scale = np.max(np.abs(fine.vdot_actual[idx]))
            np.testing.assert_allclose(fine.vdot_actual[idx][1:-1], fd, rtol=0, atol=2e-5 * scale)


def test_tolerance_convergence(example1: tuple[Agent, Design, Topology]) -> None:
    """J_x, J* and the final state converge as the tolerance shrinks."""
    agent, des, top = example1
    runs = [simulate(agent, Q1, des, top, X01, 6.0, rtol=r, atol=r * 1e-2, samples_per_interval=2)
            for r in (1e-5, 1e-8, 1e-11)]
    for key in ("J_x", "J_star"):
        v = [float(getattr(r, key)[-1]) for r in runs]
        assert abs(v[1] - v[2]) < abs(v[0] - v[2]) or abs(v[0] - v[2]) < 1e-12 * abs(v[2])
        assert abs(v[1] - v[2]) <= 1e-6 * abs(v[2])
    assert np.max(np.abs(runs[1].x[-1] - runs[2].x[-1])) <= 1e-6 * np.max(np.abs(runs[2].x[-1]))


# --------------------------------------------------------------------------------------
# weights: adaptation of every pair, resets, aggregate identity
# --------------------------------------------------------------------------------------


def test_reset_rule_three_agents() -> None:
    """Graphs {12, 23} and {13, 23} (1-based) alternating: at each switch the newly added edge is
    reset to 1, the removed one continues as a virtual weight, the persisting one carries on."""
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    des = design_theorem1(A, B, np.eye(2) * 0.2, 1.0)
    top = Topology(3, (((0, 1), (1, 2)), ((0, 2), (1, 2))), 0.3, (0, 1))
    x0 = np.array([[2.0, 0.0], [0.0, 1.0], [-1.0, -2.0]])
    res = simulate(Agent(A, B), np.eye(2), des, top, x0, 1.2, pair_weights=True)
    pidx = pair_index(3)
    w12, w13, w23 = pidx[(0, 1)], pidx[(0, 2)], pidx[(1, 2)]
    assert res.signal == [0, 1, 0, 1]
    for m, tm in enumerate((0.3, 0.6, 0.9), start=1):
        before, after = [j for j in np.flatnonzero(np.isclose(res.t, tm))]
        assert res.interval[before] == m - 1 and res.interval[after] == m
        added, removed = (w13, w12) if res.signal[m] == 1 else (w12, w13)
        assert res.w[before, added] > 1.0                       # grew as a virtual weight
        assert res.w[after, added] == 1.0                       # reset exactly at the switch
        assert res.w[after, removed] == res.w[before, removed]  # continues (virtual now)
        assert res.w[after, w23] == res.w[before, w23]          # persisting edge carries on
        np.testing.assert_allclose(res.x[after], res.x[before], rtol=1e-12, atol=1e-12)  # re-projection only
    # virtual and practical weights all follow w' = (x_k - x_i)^T K_w (x_k - x_i): nondecreasing between resets
    for m in range(4):
        seg = res.w[res.interval == m]
        assert np.all(np.diff(seg, axis=0) >= -1e-12 * np.max(np.abs(seg)))


def test_aggregate_pair_weight_identity(example1_run) -> None:
    """sum_{i != k} w_ik' = 2N x^T (L_N (x) K_w) x (proof of Theorem 1, before (21)): over one interval
    the pair weights (ODE states) grow in total by N * J*_{x(t)} increment / gamma."""
    res = example1_run
    N = res.x.shape[1]
    for m in range(len(res.signal)):
        idx = np.flatnonzero(res.interval == m)
        a, b = idx[0], idx[-1]
        growth = float(np.sum(res.w[b] - res.w[a]))
        agg = N * float(res.J_star_xt[b] - res.J_star_xt[a]) / 5.0
        assert growth == pytest.approx(agg, rel=1e-7, abs=1e-9)


def test_aggregate_mode_same_trajectory(example1: tuple[Agent, Design, Topology], example1_run) -> None:
    """The default (union of the switching set's edges tracked, other pairs in aggregate) gives the
    same x, J_x, J*, union weights, V and V' as tracking every pair."""
    agent, des, top = example1
    res = example1_run
    lean = simulate(agent, Q1, des, top, X01, 6.0, rtol=1e-10, atol=1e-12)
    assert lean.w is None and lean.V is not None and lean.integrator["weights"] == "aggregate"
    np.testing.assert_allclose(lean.x, res.x, rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(lean.J_x, res.J_x, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(lean.J_star, res.J_star, rtol=1e-7)
    cols = [pair_position(6, i, k) for i, k in lean.tracked_pairs]
    np.testing.assert_allclose(lean.w_tracked, res.w[:, cols], rtol=1e-7)
    np.testing.assert_allclose(lean.V, res.V, rtol=1e-7)
    np.testing.assert_allclose(lean.vdot_actual, res.vdot_actual, rtol=1e-6, atol=1e-6)
    assert len(lean.tracked_pairs) == len({e for g in G6 for e in g}) < 15
    assert lean.integrator["untracked_pairs"] == 15 - len(lean.tracked_pairs)
    # the aggregate is the untracked pairs' total growth
    others = [pair_position(6, i, k) for i in range(6) for k in range(i + 1, 6) if (i, k) not in lean.tracked_pairs]
    np.testing.assert_allclose(lean.untracked_growth, np.sum(res.w[:, others] - 1.0, axis=1), rtol=1e-7, atol=1e-9)
    np.testing.assert_array_equal(lean.edge_weights([(1, 0)]), lean.w_tracked[:, [lean.tracked_pairs.index((0, 1))]])


def _random_switching_case(seed: int) -> tuple[Agent, np.ndarray, Design, Topology, np.ndarray]:
    """A random stable-or-not agent, Theorem-1 gains and 3 random sparse connected graphs on N
    nodes whose union misses many pairs, with a random signal (so edges are added and reset)."""
    import networkx as nx

    rng = np.random.default_rng([15, seed])
    n, d = int(rng.integers(5, 9)), int(rng.integers(1, 4))
    A = rng.normal(size=(d, d))
    B = rng.normal(size=(d, 1))
    Q = np.eye(d) * float(rng.uniform(0.1, 1.0))
    des = design_theorem1(A, B, Q, float(rng.uniform(1.0, 4.0)))
    graphs = []
    for _ in range(3):
        tree = nx.random_labeled_tree(n, seed=int(rng.integers(2**31)))
        graphs.append(tuple(sorted((min(a, b), max(a, b)) for a, b in tree.edges())))
    top = Topology.random_signal(n, graphs, 0.3, 3.0, seed=int(rng.integers(2**31)))
    return Agent(A, B), Q, des, top, rng.normal(size=(n, d)) * 2


@pytest.mark.parametrize("seed, reset", [(s, "one") for s in range(6)] + [(0, "keep"), (1, "hold")])
def test_aggregate_V_equals_per_pair_V(seed: int, reset: str) -> None:
    """V of eq. (10), its three terms, its jumps at every switching instant, J_x and J* from the
    aggregate mode equal the per-pair oracle to 1e-9 (relative to max V) on random switching runs
    with resets of newly added edges (Section II's rule; also the protocol variants keep / hold)."""
    agent, Q, des, top, x0 = _random_switching_case(seed)
    kw: dict = {"rtol": 1e-12, "atol": 1e-14, "samples_per_interval": 10, "reset": reset}
    agg = simulate(agent, Q, des, top, x0, 3.0, **kw)
    ref = simulate(agent, Q, des, top, x0, 3.0, pair_weights=True, **kw)
    union = {e for g in top.graphs for e in g}
    n = top.n
    assert agg.integrator["weights"] == "aggregate" and ref.integrator["weights"] == "pairs"
    assert agg.integrator["untracked_pairs"] == n * (n - 1) // 2 - len(union) > 0
    sig = top.signal[:len(agg.signal)]
    resets = sum(len(set(top.graphs[b]) - set(top.graphs[a])) for a, b in itertools.pairwise(sig))
    assert resets > 0                                   # edges were added (and reset) in the run
    scale = float(np.max(ref.V))
    np.testing.assert_allclose(agg.V, ref.V, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(agg.V_terms, ref.V_terms, rtol=0, atol=1e-9 * scale)
    assert len(agg.V_jumps) == len(ref.V_jumps) == len(agg.signal) - 1
    for ja, jr in zip(agg.V_jumps, ref.V_jumps):
        assert ja["t"] == jr["t"]
        assert abs(ja["before"] - jr["before"]) <= 1e-9 * scale and abs(ja["after"] - jr["after"]) <= 1e-9 * scale
    assert agg.max_increase_between_switches == pytest.approx(ref.max_increase_between_switches, abs=1e-9 * scale)
    np.testing.assert_allclose(agg.J_x, ref.J_x, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(agg.J_star, ref.J_star, rtol=1e-9)
    np.testing.assert_allclose(agg.vdot_actual, ref.vdot_actual, rtol=0,
                               atol=1e-8 * float(np.max(np.abs(ref.vdot_actual))))


def test_reset_added_edges_only_touches_added() -> None:
    """The reset rule of Section II in one place: newly added edges restart from 1, others keep."""
    from gpc_verify.run.weights import reset_added_edges

    W = np.array([1.5, 2.0, 3.0, 4.0])
    reset_added_edges(W, np.array([1, 3], np.intp))
    np.testing.assert_array_equal(W, [1.5, 1.0, 3.0, 1.0])


def test_non_finite_state_stops_the_run() -> None:
    """f that evaluates to inf or nan (``exp(exp(exp(x1)))`` at x1 = 2, ``x1/x1`` at x1 = 0): the run stops at once
    with 'non-finite state at t = ...' instead of shrinking its step forever."""
    from gpc_verify.core.errors import SimulationDiverged

    A = np.zeros((1, 1))
    B = np.ones((1, 1))
    top = Topology(2, (((0, 1),),), 1.0, (0,))
    for expr, x0 in (("exp(exp(exp(x1)))", [[2.0], [3.0]]), ("x1/x1", [[0.0], [1.0]])):
        f = Nonlinearity.parse([expr], 1.0, 1)
        with np.errstate(all="ignore"), pytest.raises(SimulationDiverged, match=r"^non-finite state at t = 0 "):
            simulate(Agent(A, B, f), [[1.0]], given([[0.0]], [[0.0]]), top, np.array(x0), 5.0)


def test_divergence_bound_stops_the_run() -> None:
    """Exponential growth of the disagreement past a stated bound is reported as divergence."""
    from gpc_verify.core.errors import SimulationDiverged

    top = Topology(2, (((0, 1),),), 1.0, (0,))
    with pytest.raises(SimulationDiverged, match=r"divergence at t = .*bound 1e\+06"):
        simulate(Agent(np.array([[1.0]]), np.ones((1, 1))), [[1.0]], given([[0.0]], [[0.0]]), top,
                 np.array([[1.0], [-1.0]]), 30.0, divergence_bound=1e6)


@pytest.mark.parametrize("max_samples", [40, 20])    # 20: every 2nd of the 12 intervals, and the last
def test_recording_is_decimated_with_exact_bookkeeping(example1: tuple[Agent, Design, Topology],
                                                      example1_run, max_samples: int) -> None:
    """With a cap on stored samples the trajectory is decimated, but V_jumps, gamma_ik and the
    largest increase of V (computed on every sample) are unchanged, and stored samples match."""
    agent, des, top = example1
    res = example1_run
    small = simulate(agent, Q1, des, top, X01, 6.0, rtol=1e-10, atol=1e-12, pair_weights=True,
                     max_samples=max_samples)
    assert small.integrator["recording"]["decimated"] and len(small.t) <= max_samples + 3 < len(res.t)
    # the last interval is always stored: the run ends at the horizon with the full run's state
    assert small.t[-1] == res.t[-1] == 6.0
    np.testing.assert_array_equal(small.x[-1], res.x[-1])
    assert small.V_jumps == res.V_jumps
    np.testing.assert_array_equal(small.gamma_ik, res.gamma_ik)
    assert small.max_increase_between_switches == res.max_increase_between_switches
    for j, tt in enumerate(small.t):
        k = np.flatnonzero((res.t == tt) & (res.interval == small.interval[j]))[0]
        np.testing.assert_array_equal(small.x[j], res.x[k])
        assert small.V[j] == res.V[k]


# --------------------------------------------------------------------------------------
# costs and the Lyapunov function of the proof
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("n_iv, spi, max_samples", [
    (10, 10, 2), (25, 4, 2), (7, 3, 5), (40, 20, 11), (3, 50, 100), (100, 4, 9), (6, 6, 42)])
def test_recording_plan_stays_within_max_samples(n_iv: int, spi: int, max_samples: int) -> None:
    """Stored samples exceed ``max_samples`` by at most 3 (the last interval's two ends, always
    kept, and one for an odd cap), and every stored interval keeps both of its ends."""
    from gpc_verify.run.integrate import _recording_plan

    keep, stride, k = _recording_plan(n_iv, spi, ny=3, max_samples=max_samples)
    kept = [m for m in range(n_iv) if m % stride == 0 or m == n_iv - 1]
    stored = len(kept) * len(keep)
    assert keep[0] == 0 and keep[-1] == spi and np.all(np.diff(keep) > 0)
    if n_iv * (spi + 1) <= max_samples:
        assert (stride, k, stored) == (1, None, n_iv * (spi + 1))
    else:
        assert stored <= max(max_samples, 2) + 3 and k is not None


def test_single_input_gain_may_be_a_flat_row() -> None:
    """design.K_u of a single-input agent (p = 1) given as d numbers is the 1 x d row K_u = B^T R;
    d numbers for a two-input agent are refused, naming the field."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    des = design_theorem1(A, B, np.eye(2), 1.0)
    top = Topology(3, (((0, 1), (1, 2)),), 1.0, (0,))
    x0 = np.arange(6.0).reshape(3, 2)
    row = simulate(Agent(A, B), np.eye(2), des, top, x0, 1.0)
    flat_gain = Design(method="given", gamma=des.gamma, epsilon=None, R=des.R, K_u=des.K_u.ravel(), K_w=des.K_w,
                       checks=[], solver={})
    flat = simulate(Agent(A, B), np.eye(2), flat_gain, top, x0, 1.0)
    np.testing.assert_array_equal(flat.x, row.x)
    B2 = np.eye(2)
    with pytest.raises(SpecError, match="design.K_u"):
        simulate(Agent(A, B2), np.eye(2), Design(method="given", gamma=1.0, epsilon=None, R=None,
                                                 K_u=np.ones(2), K_w=np.eye(2), checks=[], solver={}),
                 top, x0, 1.0)


def test_pair_tracking_limits_are_inclusive(monkeypatch: pytest.MonkeyPatch) -> None:
    """``pair_weights=True`` tracks up to the pair limit and refuses one graph size more, naming the
    field; an indefinite K_w switches to tracking every pair up to its own limit and beyond it says
    that V uses the final weights. Limits are lowered so that the boundary is a few agents."""
    import gpc_verify.run.weights as S

    monkeypatch.setattr(S, "_PAIRS_MAX", 15)       # N = 6 has 15 pairs, N = 7 has 21
    monkeypatch.setattr(S, "_AUTO_PAIRS_MAX", 15)

    def run(N: int, K_w: float, pair_weights: bool):
        top = Topology(N, (tuple((i, i + 1) for i in range(N - 1)),), 1.0, (0,))
        des = given(np.ones((1, 1)), np.full((1, 1), K_w), gamma=1.0, R=np.ones((1, 1)))
        return simulate(Agent(np.zeros((1, 1)), np.ones((1, 1))), np.eye(1), des, top,
                        np.arange(float(N)).reshape(N, 1), 0.5, pair_weights=pair_weights)

    assert run(6, 1.0, True).w.shape[1] == 15
    with pytest.raises(SpecError) as ei:
        run(7, 1.0, True)
    assert ei.value.field == "simulation.pair_weights" and "21 pairs exceed the limit 15" in str(ei.value)
    tracked, untracked = run(6, -1.0, False), run(7, -1.0, False)
    assert any("all pair weights are tracked" in n for n in tracked.notes)
    assert tracked.w.shape[1] == 15
    assert any("final values as their supremum" in n for n in untracked.notes)
    assert not any("all pair weights are tracked" in n for n in untracked.notes)


def test_K_w_definiteness_is_decided_at_round_off_scale() -> None:
    """An eigenvalue of K_w of -1e-11 (relative) makes it indefinite, so every pair weight is
    tracked for V; -1e-16 is round-off of a semidefinite K_w and changes nothing. The threshold
    is absolute (1e-14) for a K_w with entries below 1 and relative above."""
    top = Topology(3, (((0, 1), (1, 2)),), 1.0, (0,))
    x0 = np.arange(6.0).reshape(3, 2)

    def notes(eig: float, scale: float = 1.0) -> list[str]:
        des = given(np.eye(2), np.diag([scale, eig]), gamma=1.0, R=np.eye(2))
        return simulate(Agent(np.zeros((2, 2)), np.eye(2)), np.eye(2), des, top, x0, 0.5).notes

    assert any("K_w is indefinite" in n for n in notes(-1e-11))
    assert not any("K_w is indefinite" in n for n in notes(-1e-16))
    assert not any("K_w is indefinite" in n for n in notes(0.0))
    # the threshold is 1e-14 max(1, max|K_w|): both sides of it, below and above unit scale
    for scale in (0.01, 1.0, 100.0):
        floor = 1e-14 * max(1.0, scale)
        assert any("K_w is indefinite" in n for n in notes(-1.2 * floor, scale)), scale
        assert not any("K_w is indefinite" in n for n in notes(-0.8 * floor, scale)), scale


def test_asymmetric_K_w_acts_through_its_symmetric_part() -> None:
    """The adaptation law of eq. (2) uses (x_i - x_k)^T K_w (x_i - x_k), a quadratic form: a
    skew-symmetric part of K_w changes nothing, and the run says it was dropped."""
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    des = design_theorem1(A, B, np.eye(2), 1.0)
    top = Topology(3, (((0, 1), (1, 2)),), 1.0, (0,))
    x0 = np.arange(6.0).reshape(3, 2)
    sym = simulate(Agent(A, B), np.eye(2), des, top, x0, 1.0)
    skew = np.array([[0.0, 0.3], [-0.3, 0.0]])
    asym = simulate(Agent(A, B), np.eye(2), given(des.K_u, des.K_w + skew, des.gamma, des.R), top, x0, 1.0)
    assert not any("not symmetric" in n for n in sym.notes)
    assert any("K_w is not symmetric" in n for n in asym.notes)
    np.testing.assert_allclose(asym.x, sym.x, rtol=0, atol=1e-12)
    assert asym.J_x == pytest.approx(sym.J_x, rel=1e-12)


def test_largest_increase_of_V_is_measured_with_one_step_per_interval() -> None:
    """With samples_per_interval = 1 each interval has its two ends only; the largest increase of
    V between switches is still measured (from those two samples)."""
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    des = design_theorem1(A, B, np.eye(2), 1.0)
    top = Topology(3, (((0, 1), (1, 2)), ((0, 2), (1, 2))), 0.5, (0, 1))
    res = simulate(Agent(A, B), np.eye(2), des, top, np.arange(6.0).reshape(3, 2), 2.0, samples_per_interval=1)
    assert len(res.t) == 2 * 4
    assert res.max_increase_between_switches is not None
    ends = [(int(np.flatnonzero(res.interval == m)[0]), int(np.flatnonzero(res.interval == m)[-1])) for m in range(4)]
    assert res.max_increase_between_switches == pytest.approx(max(res.V[b] - res.V[a] for a, b in ends),
                                                              rel=1e-9, abs=1e-12)


def test_J_star_x0_formula(example1_run, example1) -> None:
    """J*_{x(0)} = x(0)^T ((I - 11^T/N) (x) R) x(0) with an explicit Kronecker product (Theorem 1)."""
    _, des, _ = example1
    N = 6
    x = X01.ravel()
    expect = x @ np.kron(np.eye(N) - np.ones((N, N)) / N, des.R) @ x
    assert example1_run.J_star_x0 == pytest.approx(expect, rel=1e-12)
    np.testing.assert_allclose(example1_run.J_star, example1_run.J_star_x0 + example1_run.J_star_xt)
    assert example1_run.J_star[0] == pytest.approx(expect, rel=1e-12)


def test_corollary_cost_basis_independent() -> None:
    """Corollary form at t = 0: sum_{i>=2} eps ||xt_i(0)||^2 with an eigenbasis of L_{sigma,0}."""
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    t1 = design_theorem1(A, B, np.eye(2) * 0.3, 2.0)
    des = given(t1.K_u, t1.K_w, gamma=2.0, R=t1.R, epsilon=3.0)
    top = Topology(4, (((0, 1), (1, 2), (2, 3)),), 1.0, (0,))
    x0 = np.array([[1.0, 2.0], [-1.0, 0.5], [3.0, -2.0], [0.0, 1.0]])
    res = simulate(Agent(A, B), np.eye(2), des, top, x0, 1.0)
    _, U = np.linalg.eigh(laplacian(4, top.graphs[0]))
    xt = U.T @ x0
    assert res.J_star_corollary[0] == pytest.approx(3.0 * np.sum(xt[1:] ** 2), rel=1e-12)
    # and its integral term: gamma eps^2 int sum ||B^T e_i||^2 grows like the Theorem-1 one with B B^T
    assert np.all(np.diff(res.J_star_corollary) >= 0)


def _V_from_state(res, j: int, gamma: float, R: np.ndarray, graphs) -> float:
    """V of eq. (10) recomputed from the sampled state, the graph and gamma_ik = max over samples."""
    N = res.x.shape[1]
    e = res.x[j] - res.x[j].mean(axis=0)
    V1 = float(np.einsum("nd,de,ne->", e, R, e))
    pos = [pair_position(N, i, k) for i, k in graphs[res.sigma[j]]]
    V2 = float(np.sum((res.w[j, pos] - 1.0) ** 2))     # sum_i sum_{k in N_i} (w_ik + l_ik)^2 / 2
    gam_ik = res.w.max(axis=0)
    V3 = 2.0 * gamma / N * float(np.sum(gam_ik - res.w[j]))
    return V1 + V2 + V3


def test_V_terms_and_jumps_bookkeeping(example1_run, example1) -> None:
    """V_jumps before/after equal V recomputed from the state just before/after each switch, and the
    jump equals -sum_removed (w - 1)^2 + (2 gamma / N) sum_added (w_old - 1) (the jump formula of the reset rule)."""
    _, des, top = example1
    res = example1_run
    N = 6
    assert res.gamma_ik_choice == "sup over run"
    np.testing.assert_allclose(res.gamma_ik, res.w.max(axis=0), rtol=0, atol=0)
    assert len(res.V_jumps) == len(res.signal) - 1
    for j in (0, 7, len(res.t) - 1):
        assert res.V[j] == pytest.approx(_V_from_state(res, j, 5.0, des.R, top.graphs), rel=1e-10)
    assert any(jmp["after"] > jmp["before"] + 1e-6 for jmp in res.V_jumps)   # V is not monotone
    for m, jmp in enumerate(res.V_jumps, start=1):
        b = np.flatnonzero(res.interval == m - 1)[-1]
        a = np.flatnonzero(res.interval == m)[0]
        assert res.t[a] == res.t[b] == jmp["t"]
        assert jmp["before"] == pytest.approx(_V_from_state(res, b, 5.0, des.R, top.graphs), rel=1e-10)
        assert jmp["after"] == pytest.approx(_V_from_state(res, a, 5.0, des.R, top.graphs), rel=1e-10)
        old, new = set(top.graphs[res.signal[m - 1]]), set(top.graphs[res.signal[m]])
        rem = [pair_position(N, i, k) for i, k in old - new]
        add = [pair_position(N, i, k) for i, k in new - old]
        predicted = -np.sum((res.w[b, rem] - 1) ** 2) + 2 * 5.0 / N * np.sum(res.w[b, add] - 1)
        assert jmp["after"] - jmp["before"] == pytest.approx(predicted, rel=1e-9, abs=1e-9)
    assert res.max_increase_between_switches <= 1e-9 * np.max(res.V)   # the proof's V' <= 0 inside intervals


def test_vdot_actual_matches_finite_difference(example1) -> None:
    """vdot_actual (eq. (11) from the state) against central differences of the sampled V."""
    agent, des, top = example1
    res = simulate(agent, Q1, des, top, X01, 1.5, rtol=1e-12, atol=1e-14, samples_per_interval=400)
    for m in range(len(res.signal)):
        idx = np.flatnonzero(res.interval == m)
        t, V = res.t[idx], res.V[idx]
        fd = (V[2:] - V[:-2]) / (t[2:] - t[:-2])
        scale = np.max(np.abs(res.vdot_actual[idx]))
        np.testing.assert_allclose(res.vdot_actual[idx][1:-1], fd, rtol=0, atol=2e-5 * scale)


def test_vdot_formula_equals_actual_linear(example1_run) -> None:
    """Linear agents, K_u = B^T R, K_w = R B B^T R: the paper's expression after eq. (13),
    sum_{i>=2} xt_i^T (RA + A^T R - 2(lambda_i + gamma) R B B^T R) xt_i, equals dV/dt from the state."""
    res = example1_run
    scale = np.max(np.abs(res.vdot_actual))
    np.testing.assert_allclose(res.vdot_formula, res.vdot_actual, rtol=0, atol=1e-11 * scale)
    assert np.all(res.vdot_actual <= 1e-12 * scale)  # V' <= 0 within intervals (Theorem 1's proof)


def test_vdot_formula_branches_agree(example1_run, example1, monkeypatch: pytest.MonkeyPatch) -> None:
    """The paper's V' after eq. (13) by the eigenbasis of L_sigma,0 (N <= 1000) and by the
    edge identity sum_i lambda_i xt_i^T K xt_i = sum_edges (e_i - e_k)^T K (e_i - e_k) (larger N):
    the same numbers on the same trajectory, with the edge branch forced on a small N."""
    from gpc_verify.run import bookkeeping as S

    res = example1_run
    agent, des, top = example1
    E = res.x - res.x.mean(axis=1, keepdims=True)
    segs = [(int(np.flatnonzero(res.interval == m)[0]), int(np.flatnonzero(res.interval == m)[-1]), g)
            for m, g in enumerate(res.signal)]
    eig = S._vdot_formula(agent.A, agent.B, des.R, des.gamma, top.n, E, segs, top)
    monkeypatch.setattr(S, "_EIGENBASIS_MAX_N", 1)
    edges = S._vdot_formula(agent.A, agent.B, des.R, des.gamma, top.n, E, segs, top)
    scale = np.max(np.abs(eig))
    np.testing.assert_allclose(edges, eig, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(eig, res.vdot_formula, rtol=0, atol=1e-11 * scale)


def test_nonlinear_has_no_vdot_formula() -> None:
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    des = design_theorem1(A, B, np.eye(2), 1.0)
    f = Nonlinearity.parse(["0", "0.1*sin(x1)"], 0.1, 2)
    top = Topology(3, (((0, 1), (1, 2)),), 1.0, (0,))
    res = simulate(Agent(A, B, f), np.eye(2), des, top, np.arange(6.0).reshape(3, 2), 1.0)
    assert res.vdot_formula is None and res.vdot_actual is not None and res.V is not None


# --------------------------------------------------------------------------------------
# the counterexample to consensus under switching
# --------------------------------------------------------------------------------------


def _counterexample(signal: tuple[int, ...], horizon: float):
    A, B, Q = np.array([[1.0]]), np.array([[1.0]]), np.array([[0.05]])
    des = design_theorem1(A, B, Q, 5.0)
    assert float(des.R[0, 0]) == pytest.approx(0.44495, abs=5e-6)
    top = Topology(4, (((0, 1), (1, 2), (2, 3)), ((0, 2), (0, 3), (1, 3))), 0.2, signal)
    return simulate(Agent(A, B), Q, des, top, np.array([[1.0], [-1.0], [0.5], [-0.5]]), horizon,
                    pair_weights=True)


def test_counterexample_no_consensus_short() -> None:
    """A = B = 1, Q = 0.05, gamma = 5, N = 4, G0 = {12,23,34}, G1 = {13,14,24} alternating every 0.2 s:
    the disagreement does not decay (Theorem 1's conclusion fails under switching)."""
    res = _counterexample((0, 1), 100.0)
    late = res.t >= 90.0
    assert np.min(res.disagreement[late]) > 1.0
    assert res.max_weight < 2.0                       # weights stay bounded
    assert any(j["after"] > j["before"] for j in res.V_jumps)   # V jumps up at switches


@pytest.mark.thorough
def test_counterexample_periodic_orbit_t500() -> None:
    """Reference numbers of an independent run: at t = 500 the disagreement is 1.2537 and the weights
    1.4977 at most, on the orbit reached when the final interval uses G0 (signal starting with G1;
    with G0 first the same orbit is sampled half a period later)."""
    res = _counterexample((1, 0), 500.0)
    assert res.disagreement[-1] == pytest.approx(1.2537, abs=1e-4)
    assert float(np.max(res.w[res.interval == res.interval[-1]])) == pytest.approx(1.4977, abs=1e-4)
    # periodic: the state two intervals earlier is the same
    j = np.flatnonzero(np.isclose(res.t, 499.6))[-1]
    np.testing.assert_allclose(res.e[j], res.e[-1], atol=1e-6)


# --------------------------------------------------------------------------------------
# output and input contracts
# --------------------------------------------------------------------------------------


def test_to_json_and_csv(example1_run, tmp_path) -> None:
    res = example1_run
    obj = res.to_json()
    assert set(obj) == {"horizon", "J_x", "J_star", "J_star_x0", "J_star_xt", "J_star_corollary",
                        "disagreement_final", "max_weight", "lyapunov", "signal", "seed", "integrator"}
    assert set(obj["lyapunov"]) == {"max_increase_between_switches", "jumps"}
    assert set(obj["integrator"]) == {"method", "rtol", "atol"}
    # the run's own record of what it integrated: every pair tracked (pair_weights=True), none left over
    N = res.x.shape[1]
    assert res.integrator["tracked_weights"] == res.w_tracked.shape[1] == N * (N - 1) // 2
    assert res.integrator["untracked_pairs"] == 0 and res.integrator["weights"] == "pairs"
    assert obj["J_star_corollary"] is None and obj["seed"] == 3 and obj["horizon"] == 6.0
    assert obj["J_x"] == float(res.J_x[-1]) and obj["max_weight"] == float(np.max(res.w))
    assert obj["disagreement_final"] == pytest.approx(np.max(np.abs(res.x[-1] - res.x[-1].mean(0))), rel=1e-9)
    assert all(set(j) == {"t", "before", "after"} for j in obj["lyapunov"]["jumps"])
    json.dumps(obj)
    paths = res.write_csv(tmp_path / "out")
    names = {p.name for p in paths}
    assert "trajectory.csv" in names
    rows = (tmp_path / "out" / "trajectory.csv").read_text().splitlines()
    assert len(rows) == len(res.t) + 1
    head = rows[0].split(",")
    assert head[:3] == ["t", "sigma", "x1_1"] and "J_x" in head and "V" in head
    # every row has a value under every heading, and the values are the run's
    assert all(len(r.split(",")) == len(head) for r in rows[1:])
    last = dict(zip(head, rows[-1].split(",")))
    assert float(last["t"]) == res.t[-1] and int(last["sigma"]) == res.sigma[-1]
    assert float(last["x1_1"]) == pytest.approx(res.x[-1, 0, 0], rel=1e-12)
    assert float(last["J_x"]) == pytest.approx(res.J_x[-1], rel=1e-12)
    assert float(last["V"]) == pytest.approx(res.V[-1], rel=1e-12)
    # an existing directory is written into (the CLI refuses existing paths before this), and
    # missing parents are created
    for where in (tmp_path / "out", tmp_path / "new" / "deeper"):
        again = res.write_csv(where)
        assert [p.name for p in again] == [p.name for p in paths]
        assert (where / "trajectory.csv").read_text().splitlines() == rows


def test_pair_index_lexicographic() -> None:
    m = pair_index(5)
    assert list(m) == [(i, k) for i in range(5) for k in range(i + 1, 5)]
    I, K = pair_arrays(5)
    assert all(m[(int(i), int(k))] == p == pair_position(5, int(i), int(k)) for p, (i, k) in enumerate(zip(I, K)))


@pytest.mark.parametrize("change, field", [
    ({"x0": np.zeros((5, 4))}, "initial.x0"),
    ({"x0": np.zeros((6, 3))}, "initial.x0"),
    ({"x0": np.full((6, 4), np.nan)}, "initial.x0"),
    ({"horizon": 0.0}, "simulation.horizon"),
    ({"horizon": -1.0}, "simulation.horizon"),
    ({"horizon": float("inf")}, "simulation.horizon"),
    ({"horizon": float("nan")}, "simulation.horizon"),
    ({"K_u": np.zeros((1, 3))}, "design.K_u"),
    ({"K_u": np.zeros((2, 4))}, "design.K_u"),
    ({"K_w": np.zeros((4, 3))}, "design.K_w"),
    ({"rtol": 0.0}, "simulation.rtol"),
    ({"method": "Euler"}, "simulation.method"),
])
def test_bad_inputs_name_the_field(example1: tuple[Agent, Design, Topology], change: dict, field: str) -> None:
    agent, des, top = example1
    args = {"x0": X01, "horizon": 1.0, "K_u": des.K_u, "K_w": des.K_w, "rtol": 1e-9, "method": "DOP853"}
    args.update(change)
    d = given(args["K_u"], args["K_w"], gamma=5.0, R=des.R)
    with pytest.raises(SpecError) as ei:
        simulate(agent, Q1, d, top, args["x0"], args["horizon"], rtol=args["rtol"], method=args["method"])
    assert ei.value.field == field


def test_cli_simulate_divergence_exits_1_quickly(tmp_path, capsys) -> None:
    """``gpc-verify simulate`` on a run whose disagreement grows like e^{60 t} (A + 60 I, given
    K_u = 0, so no coupling): exit 1 with 'divergence at t = ...' past the stated bound, no
    traceback, instead of integrating towards overflow."""
    from gpc_verify.cli.main import main
    from gpc_verify.inputs.spec import bundled_examples

    src = next(p for p in bundled_examples() if p.name == "example1.toml").read_text()
    A = (np.array([[-3.375, -4.500, -4.125, -3.250], [1.625, -1.500, -1.125, 1.250],
                   [-0.875, 0.500, -1.625, 1.750], [1.750, 3.500, 2.750, -0.500]]) + 60.0 * np.eye(4))
    head, rest = src.split("[agent]", 1)
    rest = rest.split("B = ", 1)[1]
    bad = (head + "[agent]\nA = " + repr(A.tolist()) + "\nB = " + rest).replace(
        'method = "theorem1"\ngamma = 5.0', 'method = "given"\ngamma = 5.0\nK_u = [[0.0, 0.0, 0.0, 0.0]]')
    assert 'method = "given"' in bad
    path = tmp_path / "diverging.toml"
    path.write_text(bad)
    with np.errstate(all="ignore"):
        assert main(["simulate", str(path), "--json"]) == 1       # the design fails its checks: refused
        assert "the design fails its checks" in capsys.readouterr().err
        rc = main(["simulate", str(path), "--json", "--allow-failed-design"])
    err = capsys.readouterr().err
    assert rc == 1 and "divergence at t = " in err and "bound 1e+100" in err and "Traceback" not in err, err
