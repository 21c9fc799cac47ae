"""The two evaluation paths of the right-hand side of protocol (2) (eq. (1)/(22)) agree.

Small systems take the dense-operator path (``_Dynamics.kernel``), large ones the gather/sparse path
of ``_Dynamics.parts``; both must give the same derivative of ``(xbar, E, w, accumulators)`` for
every variant the engine supports (nonlinear ``f``, ``K_w != K_u^T K_u``, several inputs, the reset
rules, all-pairs tracking), and the state checks of the right-hand side (non-finite derivative,
divergence bound) must stop exactly where the bound says.
"""

from __future__ import annotations

import numpy as np
import pytest

from gpc_verify.design.methods import Design, design_theorem1
from gpc_verify.inputs.model import Agent, Nonlinearity, Topology
from gpc_verify.run.dynamics import _Dynamics, _Stop
from gpc_verify.run.sim_inputs import _validate
from gpc_verify.run.simulate import simulate
from gpc_verify.run.weights import _weights

A3 = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -2.0, -1.5]])
F3 = ["0.3*sin(x2)", "0.2*tanh(x1) - 0.1", "2*x3/(1 + x1**2) + pi"]
"""A nonlinearity with numbers on either side of ``+ - * /`` and a named constant."""
GRAPHS5 = (((0, 1), (1, 2), (2, 3), (3, 4)), ((0, 2), (2, 4), (1, 4), (1, 3)), ((0, 4), (1, 2), (2, 3), (3, 4)))


def _dynamics(case: str, reset: str = "one", pair_weights: bool = False,
              divergence_bound: float = 1e100) -> tuple[_Dynamics, Topology]:
    B = np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.5]]) if case == "two_inputs" else np.array([[0.0], [0.0], [1.0]])
    des = design_theorem1(A3, B, np.eye(3), 2.0)
    if case == "K_w_full_rank":
        des = Design(method="given", gamma=des.gamma, epsilon=None, R=des.R, K_u=des.K_u,
                     K_w=des.K_w + 0.2 * np.eye(3), checks=[], solver={})
    f = Nonlinearity.parse(F3, 0.6, 3) if case == "nonlinear" else None
    top = Topology.random_signal(5, GRAPHS5, 0.4, 2.4, seed=4)
    x0 = np.random.default_rng(1).normal(size=(5, 3))
    inp = _validate(Agent(A3, B, f), np.eye(3), des, top, x0, 2.4, 1e-9, 1e-11, "DOP853", 4, reset)
    w = _weights(inp, top, pair_weights)
    return _Dynamics(inp, w, divergence_bound), top


@pytest.mark.parametrize("case", ["linear", "nonlinear", "two_inputs", "K_w_full_rank"])
@pytest.mark.parametrize("reset,pair_weights", [("one", False), ("one", True), ("hold", False), ("keep", False)])
def test_small_path_equals_general_path(case: str, reset: str, pair_weights: bool) -> None:
    dyn, _ = _dynamics(case, reset, pair_weights)
    assert dyn.small
    rng = np.random.default_rng(7)
    for G in dyn.w.graphs:
        for _ in range(3):
            y = rng.normal(size=dyn.ny) * 3
            y[dyn.oW:dyn.oA] = rng.uniform(0.5, 4.0, dyn.w.M)
            small = np.empty(dyn.ny)
            dyn.kernel(G)(y, small)
            dyn.small = False
            general = np.concatenate([np.ravel(p) for p in dyn.parts(y, G)])
            dyn.small = True
            np.testing.assert_allclose(small, general, rtol=1e-12, atol=1e-12 * np.max(np.abs(general)))


def test_small_and_general_paths_give_the_same_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """A whole nonlinear run under the reset rule with the small path and with the general one."""
    B = np.array([[0.0], [0.0], [1.0]])
    agent = Agent(A3, B, Nonlinearity.parse(F3, 0.6, 3))
    des = design_theorem1(A3, B, np.eye(3), 2.0)
    top = Topology.random_signal(5, GRAPHS5, 0.4, 2.4, seed=4)
    x0 = np.random.default_rng(1).normal(size=(5, 3))
    fast = simulate(agent, np.eye(3), des, top, x0, 2.4)
    monkeypatch.setattr("gpc_verify.run.dynamics._SMALL_MAX_ENTRIES", 0)
    slow = simulate(agent, np.eye(3), des, top, x0, 2.4)
    np.testing.assert_array_equal(fast.t, slow.t)
    # the two paths round differently; should that move one step of the adaptive integrator, the
    # runs differ by the integrator's error, far below these bounds (a wrong term gives O(1))
    np.testing.assert_allclose(fast.e, slow.e, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(fast.w_tracked, slow.w_tracked, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(fast.J_x, slow.J_x, rtol=1e-6, atol=1e-8)


def test_large_systems_take_the_general_path() -> None:
    n = 60
    graphs = (tuple((i, i + 1) for i in range(n - 1)), tuple((0, i) for i in range(1, n)))
    top = Topology.random_signal(n, graphs, 0.5, 1.0, seed=0)
    des = design_theorem1(A3, np.array([[0.0], [0.0], [1.0]]), np.eye(3), 2.0)
    x0 = np.random.default_rng(0).normal(size=(n, 3))
    inp = _validate(Agent(A3, np.array([[0.0], [0.0], [1.0]])), np.eye(3), des, top, x0, 1.0, 1e-9, 1e-11,
                    "DOP853", 4, "one")
    assert not _Dynamics(inp, _weights(inp, top, False), 1e100).small


@pytest.mark.parametrize("bound", [1e100, 1e200])
def test_divergence_bound_is_on_the_largest_component(bound: float) -> None:
    """The check passes a state whose components are all below the bound although the sum of
    their squares exceeds its square (or overflows), and stops one with a component beyond it."""
    dyn, _ = _dynamics("linear", divergence_bound=bound)
    rhs = dyn.rhs(dyn.w.graphs[0])
    y = np.random.default_rng(3).normal(size=dyn.ny)
    y[dyn.oW:dyn.oA] = 0.9 * bound
    assert np.all(np.isfinite(rhs(0.0, y)))
    y[dyn.oW + 1] = 1.5 * bound
    with pytest.raises(_Stop, match="divergence bound"):
        rhs(0.0, y)


def test_non_finite_derivative_stops() -> None:
    dyn, _ = _dynamics("linear")
    rhs = dyn.rhs(dyn.w.graphs[0])
    y = np.ones(dyn.ny)
    y[dyn.oE] = np.nan
    with pytest.raises(_Stop, match="non-finite"):
        rhs(0.0, y)


def test_two_inputs_on_a_single_edge_graph() -> None:
    """p = 2 inputs and one edge: the edge term K_u (e_i - e_k) w_ik is a p x 1 block, which the
    general path must not read as one row of p edges."""
    B = np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.5]])
    des = design_theorem1(A3, B, np.eye(3), 2.0)
    top = Topology.random_signal(2, (((0, 1),),), 0.4, 1.2, seed=1)
    x0 = np.array([[1.0, -0.5, 0.2], [-0.3, 0.8, 1.1]])
    inp = _validate(Agent(A3, B, None), np.eye(3), des, top, x0, 1.2, 1e-9, 1e-11, "DOP853", 4, "one")
    dyn = _Dynamics(inp, _weights(inp, top, False), 1e100)
    (G,) = dyn.w.graphs
    y = np.random.default_rng(3).normal(size=dyn.ny)
    y[dyn.oW:dyn.oA] = 1.7
    small = np.empty(dyn.ny)
    dyn.kernel(G)(y, small)
    dyn.small = False
    general = np.concatenate([np.ravel(p) for p in dyn.parts(y, G)])
    # the two paths sum in another order: equal far above round-off, a misread block is off by O(1)
    np.testing.assert_allclose(general, small, rtol=1e-9, atol=1e-9 * np.max(np.abs(small)))
