"""Simulation of protocol (2) with the bookkeeping of the proof of Theorem 1.

The closed loop is eq. (1) (or eq. (22) when the agent has a nonlinearity ``f``) under the
adaptive protocol (2)::

    x_i' = A x_i + f(x_i) + B u_i,     u_i = K_u sum_{k in N_sigma,i} w_ik (x_k - x_i),
    w_ik' = (x_k - x_i)^T K_w (x_k - x_i)        for EVERY pair i != k.

Semantics (fixed from Section II and the proof of Theorem 1)
------------------------------------------------------------
* ``w_ik(0) = 1`` for every pair. The adaptation law runs for every pair: practical for
  neighbours, *virtual* otherwise -- the proof's ``V`` of eq. (10) and eq. (20) sum over all
  pairs. At a switching instant ``t_m`` the weight of every edge newly added (in
  ``G_sigma(t_m)`` but not in ``G_sigma(t_{m-1})``) is set to 1; persisting edges carry on;
  removed edges carry on as virtual ones. Consecutive intervals with the same graph reset
  nothing.
* Switching instants are integration breakpoints: each interval of
  :meth:`~gpc_verify.inputs.model.Topology.intervals` is integrated by its own ``solve_ivp`` call.
* ``J_x`` (eq. (2), via identity (14)), ``J*_{x(t)}`` (Theorem 1) and the Corollary-1
  integral are ODE states integrated along the trajectory, not quadratures of the output grid.

Numerics
--------
Integrating ``x`` directly loses the disagreement to cancellation when ``A`` is unstable (the
mean grows like ``e^{lambda t}`` while ``x_i - xbar`` stays O(1)). The state is therefore
centred: ``(xbar, E, w, accumulators)`` with rows ``e_i = x_i - xbar`` of ``E``::

    xbar' = A xbar + mean_j f(xbar + e_j),
    e_i'  = A e_i + f(xbar + e_i) - mean_j f(xbar + e_j) + B u_i,

with ``u`` computed from the exact differences ``e_k - e_i`` (``sum_i u_i = 0`` for
symmetric weights, so the mean of ``E`` stays zero in exact arithmetic). ``E`` is re-projected
to zero mean at every interval start (the removed mean is moved to ``xbar`` so ``x`` is
unchanged); the largest mean removed is reported in ``integrator["reprojection"]``.

Scale
-----
The right-hand side is vectorized over edges: no Python loop over agents or edges. With
``K_w = F^T diag(s) F`` (``F = K_u`` for the suite's designs, where ``K_w = K_u^T K_u``) a weight's
rate needs only the ``r`` numbers ``F e_i`` of its two agents, and the feedback ``B K_u (L_w E)_i``
is ``B (L_w Y)_i`` with ``Y = E K_u^T``, one sparse product with the current graph's incidence
matrix; the integrals of quadratic forms come from the ``d x d`` Gram matrix ``E^T E``. One
evaluation costs ``O(N d^2 + |E_union| r + |E_sigma| p)`` with work arrays reused between
evaluations. By default only the weights on the union of the edges of the switching set are ODE
states. A pair outside that union is never an edge, so
it is never reset and, with ``K_w >= 0``, its weight is nondecreasing: it enters ``V`` (eq. (10))
only through ``sum_p (gamma_p - w_p(t)) = sum_p (w_p(T) - w_p(t))``, and that sum follows from
one more accumulator, ``int (N sum_i e_i^T K_w e_i - sum_{tracked} w')`` (over unordered pairs,
``sum (x_i - x_k)^T K_w (x_i - x_k) = N sum_i e_i^T K_w e_i``). So ``V``, its jumps, ``J_x`` and
``J*`` are exact at the cost above. ``pair_weights=True`` tracks all
``N(N-1)/2`` pair weights and is kept as the reference (tests compare the two).

Steps
-----
:func:`simulate` is :func:`~gpc_verify.run.sim_inputs._validate` (inputs, fields named),
:func:`~gpc_verify.run.weights._weights` (tracked weights, incidence),
:class:`~gpc_verify.run.dynamics._Dynamics` (right-hand side; stops on a non-finite or divergent
state), :func:`~gpc_verify.run.integrate._integrate` (interval by interval, reset of newly added
edges by :func:`~gpc_verify.run.weights.reset_added_edges`, bounded recording) and
:func:`~gpc_verify.run.bookkeeping._bookkeeping` (J_x, J*, V, V'). The result is a
:class:`~gpc_verify.run.sim_result.SimResult`; :mod:`gpc_verify.run.dense` holds an independent,
naive reference of eq. (3) for cross-checks.
"""

from __future__ import annotations

from typing import Any

from gpc_verify.inputs.model import Agent, Topology
from gpc_verify.run.bookkeeping import _bookkeeping
from gpc_verify.run.dynamics import _Dynamics
from gpc_verify.run.integrate import _integrate
from gpc_verify.run.sim_inputs import _validate
from gpc_verify.run.sim_result import SimResult
from gpc_verify.run.weights import _weights

__all__ = ["DEFAULT_MAX_SAMPLES", "DIVERGENCE_BOUND", "simulate"]

DEFAULT_MAX_SAMPLES = 200_000
"""Default cap on stored samples (time points) of one run."""

DIVERGENCE_BOUND = 1e100
"""A run stops as divergent when a disagreement component ``|e_i|`` or a weight exceeds this
(well below the overflow of the squares in ``w' = d^T K_w d``); the mean is not bounded."""


def simulate(agent: Agent, Q: Any, design: Any, topology: Topology, x0: Any, horizon: float, *,
             rtol: float = 1e-9, atol: float = 1e-11, method: str = "DOP853",
             samples_per_interval: int = 20, pair_weights: bool = False, reset: str = "one",
             max_samples: int = DEFAULT_MAX_SAMPLES,
             divergence_bound: float = DIVERGENCE_BOUND, max_rhs: int | None = None) -> SimResult:
    """Simulate eq. (1)/(22) under protocol (2) on the switching topology, with ``J_x``, ``J*``, ``V``.

    Parameters
    ----------
    agent : Agent
        ``A`` (d x d), ``B`` (d x p), optional Lipschitz ``f`` (eq. (22)).
    Q : (d, d) array
        Weight of the performance index ``J_x`` of eq. (2).
    design : object
        Duck-typed: ``K_u`` (p x d), ``K_w`` (d x d), ``R`` (d x d or None), ``gamma``,
        ``epsilon`` (float or None), ``method`` (str). ``R`` is the Riccati solution of
        Theorem 1 (``P`` of Theorem 2, ``Rt^{-1}`` of Corollary 1).
    topology : Topology
        Switching set and signal; ``topology.intervals(horizon)`` gives the breakpoints.
    x0 : (N, d) array
        Initial states, row ``i`` is agent ``i``.
    horizon : float
        Final time ``> 0``.
    rtol, atol, method
        Passed to :func:`scipy.integrate.solve_ivp` (one call per switching interval).
    samples_per_interval : int
        Each interval is sampled at ``samples_per_interval + 1`` equally spaced points
        including both ends.
    pair_weights : bool
        ``True``: every pair's weight is an ODE state (``O(N^2)``; the reference for the
        default). ``False`` (default): the weights on the union of the switching set's edges are
        states and the other pairs -- never reset, so nondecreasing when ``K_w >= 0`` -- enter
        ``V`` only through their sum, integrated as one state; ``V``, its jumps, ``J_x`` and
        ``J*`` are the same at ``O(|E_union| d + N d^2)`` per evaluation.
    reset : {"one", "keep", "hold"}
        What a newly added edge's weight does at a switching instant: ``"one"`` is the rule
        of Section II (``w = 1``, :func:`~gpc_verify.run.weights.reset_added_edges`); ``"keep"`` continues from its
        virtual weight (no jump of any weight; every pair adapts by protocol (2), as with
        ``"one"``); ``"hold"`` continues too, but only the current edges adapt (a removed edge
        holds its weight).
    max_samples : int
        Cap on stored samples (also capped so that the stored state holds at most
        ``gpc_verify.run.integrate._MAX_STORED_ENTRIES`` numbers); beyond it the recording is decimated (see
        :func:`~gpc_verify.run.integrate._recording_plan`).
    divergence_bound : float
        The run stops with :class:`SimulationDiverged` when some ``|e_i|`` component or weight
        exceeds this bound; it also stops on any non-finite state.

    Returns
    -------
    SimResult

    Raises
    ------
    SpecError
        Bad input; the field is named (``initial.x0``, ``simulation.horizon``,
        ``design.K_u``, ``design.K_w``, ``design.R``, ``cost.Q``, ``simulation.*``).
    SimulationDiverged
        Non-finite state, or a state past ``divergence_bound``.
    SimulationError
        ``solve_ivp`` failed.
    """
    inp = _validate(agent, Q, design, topology, x0, horizon, rtol, atol, method, samples_per_interval, reset)
    w = _weights(inp, topology, pair_weights)
    dyn = _Dynamics(inp, w, float(divergence_bound), max_rhs)
    run = _integrate(inp, w, dyn, topology, max_samples)
    return _bookkeeping(inp, w, dyn, run, topology)
