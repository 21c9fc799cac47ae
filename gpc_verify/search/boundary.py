"""Where consensus holds under the paper's reset rule: the boundary of validity of Theorems 1-2.

Criterion (periodic switching signals)
--------------------------------------
Under protocol (2) with the reset rule of Section II (``w = 1`` for a newly added edge), the
consensus manifold ``e = 0`` is invariant, and near it the weights stay ``1 + O(|e|^2)`` on every
edge that is reset at least once per period (``w'`` is quadratic in ``e``). On the manifold every
agent follows the synchronous trajectory ``s' = A s + f(s)`` (eq. (22); ``f = 0`` for linear
agents (1)). The criterion is the one of the master stability function (Pecora and Carroll): the
growth of the disagreement subspace of the variational equation along that trajectory,

    xi' = (I_{N-1} (x) (A + Df(s(t))) - U^T L_sigma(t) U (x) B K_u) xi,

with ``U`` an orthonormal basis of ``1_N^perp`` and ``L_m`` the Laplacian of the ``m``-th graph
of the period (weight 1 on reset edges, ``persistent_weight`` on edges present in every graph of
the period, which are never reset and keep the value reached in the transient). Which linear part
governs consensus depends on the trajectory the system actually follows, so the linearization
(``BoundaryResult.linearization``) is one of

* ``"constant"`` -- linear agents (1): ``A_c = A`` and the criterion is exact, the spectral radius
  of the period map ``M = prod_m P^T expm((I_N (x) A - L_m (x) B K_u) T_m) P`` (``P = U (x) I_d``);
* ``"limit"`` -- Lipschitz agents whose ``Df`` has a limit ``J_inf`` along the synchronous
  trajectory (it settles at an equilibrium, or it leaves every compact set while ``Df`` converges,
  e.g. ``Df -> 0`` for a bounded ``f`` such as ``tanh``): the period map of ``A_c = A + J_inf``.
  The variational system is then asymptotically periodic, so its Floquet multiplier is the one of
  the limit and the transient does not decide local stability;
* ``"along-trajectory"`` -- ``Df`` has no limit (e.g. a periodic orbit on the consensus manifold):
  the geometric-mean growth per period of the variational flow along the computed trajectory
  (``||Phi||_2^(1/K)`` over the ``K`` periods of the second half of the continuation, renormalized), a
  finite-horizon estimate of ``exp(lambda_T T_period)`` with ``lambda_T`` the transverse Lyapunov exponent;
  a diagnostic (two such estimates within ``ALONG_AGREEMENT`` count as one attractor).

The synchronous trajectory is taken from the *simulated* run of the networked system (protocol
(2), reset rule 'one', the spec's ``x0`` and parameter value, :func:`gpc_verify.run.simulate.simulate`):
its mean ``xbar(t)`` at the horizon is continued by ``s' = A s + f(s)``, and ``Df`` is read along
the run's mean and the continuation. The point ``mean(x0)`` itself is not used: when it is an
unstable equilibrium of the agent (``0`` for an odd ``f``), the disagreement and the nonlinearity
push the realized mean away from it and the linearization at ``mean(x0)`` is not the one the
system follows. To see whether the answer depends on ``x0`` (several attractors on the consensus
manifold), the agent's trajectory is also followed from the means of ``x0 + r u`` for
``u = +-e_j`` (``r`` the spread of ``x0``); a sample whose linearization gives another radius at
the spec's value makes the result ``x0_dependent``, with every sample and its own threshold listed.
The trajectory is computed once, at the spec's value of the parameter, and its linearization is
used for every value searched; the side checks confirm at the threshold that the runs' means follow
it (``mean_follows_linearization``). A trajectory that leaves every compact set while ``Df`` has
no limit (``f = sin``: ``Df = cos(s(t))`` oscillates ever faster), or that cannot be followed within
the work budget, is refused with an error naming ``agent.f``: no linearization decides it.

A radius ``rho < 1`` makes consensus locally exponentially stable; ``rho > 1`` makes it unstable
(only a null set of initial states can reach it).

Non-periodic signals (``signal = "random"``): there is no period map. What is computed instead is
the geometric-mean growth factor per switching interval of the same linearization along the
realized signal, ``||Phi(h, 0)||_2^(1/K)`` over the ``K`` intervals of the horizon -- a
finite-horizon estimate of ``exp(lambda_top T_d)`` (top Lyapunov exponent); it is a diagnostic,
not a proof of stability or instability.

Under ``reset = "keep"`` no weight is reset: the consensus states form a continuum indexed by the
frozen weights, which keep growing while the disagreement persists, so a linearization at given
weights is not a criterion; :func:`boundary` refuses that variant (field ``protocol.reset``).

Search
------
The radius is sampled on a log-spaced grid of the parameter (``gamma``, ``dwell`` or
``epsilon``) over ``[lo, hi]`` (the spec's value included); every sign change of ``rho - 1``
is a bracket; the bracket nearest (in log scale) to the spec's value is bisected in log scale
until ``hi / lo - 1 <= tolerance``. The reported threshold is the bracket's geometric midpoint,
``radius_tolerance`` the largest ``|rho - 1|`` at the final bracket's ends, and ``side`` says
where consensus holds (``rho < 1``): ``below`` or ``above`` the threshold.

Side checks (:func:`check_sides`)
---------------------------------
The nonlinear adaptive system (protocol (2), reset rule, :func:`gpc_verify.run.simulate.simulate`)
is simulated at ``threshold * (1 -/+ CHECK_OFFSET)`` (2 %) from the spec's mean plus
``CHECK_SCALE`` times its disagreement (the criterion is local). The trend is read on a window
that starts once the run's mean follows the linearization (``|Df(xbar(t)) - J_inf| <=
SETTLE_CHECK_TOL`` from then on; at ``t = 0`` for ``"constant"`` and ``"along-trajectory"``) and
lasts the number of periods in which the predicted factor ``rho^n`` reaches ``1e2`` (``1e-2``).
On the window the envelope ``D_k`` (largest disagreement in period ``k``) is fitted by
``log D_k = a + k log rho_sim``. Decay is established when ``D_last / D_first <= 1 / TREND_FACTOR``,
the last quarter's largest envelope is below the third quarter's and ``rho_sim < 1``; growth when
``D_last / D_first >= TREND_FACTOR``, the last quarter's envelope is above the third quarter's and
``rho_sim > 1``. A side agrees when the inside run decays and the outside run grows; a run that
establishes the opposite trend ``contradicts`` the reported side (the ledger's ``R1.boundary`` is
then refuted); a run that establishes neither (window too short, the horizon capped, the mean never
follows the linearization) is ``undecided``, does not agree, and leaves ``R1.boundary`` inconclusive.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from gpc_verify.core.errors import DesignError, SimulationBudgetExceeded, SimulationDiverged, SpecError

if TYPE_CHECKING:
    from gpc_verify.search.cases import Case

__all__ = [
    "LINEARIZATIONS",
    "PARAMETERS",
    "TABLE_DWELLS",
    "TABLE_TOPOLOGIES",
    "BoundaryResult",
    "Linearization",
    "boundary",
    "check_sides",
    "consensus_linearization",
    "period_radius",
    "persistent_edges",
    "plot_boundary",
    "radius_function",
    "threshold_table",
]

PARAMETERS = ("gamma", "dwell", "epsilon")
LINEARIZATIONS = ("constant", "along-trajectory", "limit")
DEFAULT_TOLERANCE = 1e-6
"""Relative width of the final bracket of the threshold (``hi / lo - 1``)."""
DEFAULT_GRID = 25
CHECK_OFFSET = 0.02
"""The side checks simulate at ``threshold * (1 -/+ CHECK_OFFSET)``."""
CHECK_SCALE = 1e-3
"""The side checks start from the spec's mean plus ``CHECK_SCALE`` times its disagreement (local criterion)."""
TREND_FACTOR = 10.0
"""Growth (decay) of the disagreement envelope over the window that establishes the trend."""
WINDOW_FACTOR = 100.0
"""The window lasts the periods in which the predicted factor ``rho^n`` reaches ``WINDOW_FACTOR`` (its inverse)."""
SETTLE_TOL = 1e-8
"""``Df`` has settled on the synchronous trajectory when it moves by at most this (relative to ``max(1, |A|)``)."""
SETTLE_CHECK_TOL = 1e-6
"""A side check's window starts when ``|Df(xbar(t)) - J_inf|`` stays below this (relative to ``max(1, |A|)``)."""
ESCAPE = 1e12
"""A synchronous trajectory with ``max |s| >= ESCAPE`` has left every compact set of interest."""
_MAX_CHECK_INTERVALS = 20000
_MAX_MEAN_EXPONENT = 600.0
"""A side check's horizon keeps ``(max Re lambda(A) + mu) h`` below this, so that the mean stays finite."""
_ALONG_SUBSTEPS = 8
ALONG_AGREEMENT = 0.02
"""Two finite-horizon (along-trajectory) radii within this relative distance count as the same attractor."""
_AGENT_FLOW_RHS = 200_000
"""Work budget (right-hand-side evaluations) of one continuation ``s' = A s + f(s)``."""
_MEAN_RUN_RHS_PER_INTERVAL = 200
"""Work budget (right-hand-side evaluations per switching interval, about 4 times a smooth run's) of the run
whose mean gives the synchronous trajectory; past it the horizon is halved (a mean that grows like ``e^t``
through an oscillating ``f`` needs ever smaller steps)."""


@dataclass
class Linearization:
    """The linear part that governs consensus along the synchronous trajectory (module docstring).

    ``kind`` is one of :data:`LINEARIZATIONS`. ``A_c`` is the constant matrix of ``"constant"`` and
    ``"limit"``; for ``"along-trajectory"`` ``trajectory`` is ``s(tau)`` on ``[0, duration]``
    (``tau = 0`` at the end of the simulated run, whose switching position is ``phase``).
    ``details`` says where the trajectory came from (JSON-able).
    """

    kind: str
    A_c: np.ndarray | None
    description: str
    details: dict[str, Any] = field(default_factory=dict)
    trajectory: Callable[[np.ndarray], np.ndarray] | None = None
    duration: float = 0.0
    phase: int = 0
    J_inf: np.ndarray | None = None


@dataclass
class BoundaryResult:
    """Outcome of :func:`boundary`. ``to_json`` gives the CLI contract
    ``{parameter, threshold, tolerance, radius_at_threshold, side, samples, linearization, ...}``."""

    parameter: str
    threshold: float | None
    tolerance: float
    radius_at_threshold: float | None
    side: str | None
    samples: list[tuple[float, float]]
    value_in_spec: float
    radius_in_spec: float
    radius_tolerance: float | None = None
    crossings: list[tuple[float, float]] = field(default_factory=list)
    criterion: str = ""
    range: tuple[float, float] = (math.nan, math.nan)
    checks: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    linearization: str = "constant"
    synchronous: dict[str, Any] = field(default_factory=dict)
    x0_dependent: bool = False
    x0_samples: list[dict[str, Any]] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        from gpc_verify.core.verdict import jsonable

        return jsonable({
            "parameter": self.parameter, "threshold": self.threshold, "tolerance": self.tolerance,
            "radius_at_threshold": self.radius_at_threshold, "side": self.side,
            "samples": [[float(v), float(r)] for v, r in self.samples],
            "radius_tolerance": self.radius_tolerance, "value_in_spec": self.value_in_spec,
            "radius_in_spec": self.radius_in_spec, "crossings": [list(c) for c in self.crossings],
            "range": list(self.range), "criterion": self.criterion, "linearization": self.linearization,
            "synchronous_trajectory": self.synchronous, "x0_dependent": self.x0_dependent,
            "x0_samples": self.x0_samples, "checks": self.checks, "notes": self.notes,
        })


# --------------------------------------------------------------------------------------
# the synchronous trajectory and the linearization along it
# --------------------------------------------------------------------------------------


def _jacobian(fn: Callable[[np.ndarray], np.ndarray], x: np.ndarray) -> np.ndarray:
    """Central-difference Jacobian of ``f`` (row-vectorized ``(N, d) -> (N, d)``) at ``x``."""
    return _jacobians(fn, np.asarray(x, float)[None, :])[0]


def _jacobians(fn: Callable[[np.ndarray], np.ndarray], X: np.ndarray) -> np.ndarray:
    """Central-difference Jacobians of ``f`` at the rows of ``X`` (``(n, d) -> (n, d, d)``), one batch."""
    X = np.asarray(X, float)
    n, d = X.shape
    h = 1e-6 * np.maximum(1.0, np.max(np.abs(X), axis=1))          # (n,)
    E = np.eye(d)
    pts = np.concatenate([X[:, None, :] + h[:, None, None] * E[None], X[:, None, :] - h[:, None, None] * E[None]],
                         axis=1)                                      # (n, 2d, d)
    FX = np.asarray(fn(pts.reshape(-1, d)), float).reshape(n, 2 * d, d)
    # J[k, i, j] = d f_i / d x_j at X[k]
    return np.transpose((FX[:, :d, :] - FX[:, d:, :]) / (2 * h[:, None, None]), (0, 2, 1))


def _agent_flow(A: np.ndarray, fn: Callable[[np.ndarray], np.ndarray], s0: np.ndarray, T: float) -> Any:
    """``s' = A s + f(s)`` from ``s0`` over ``[0, T]`` (dense output), stopped when ``max |s|`` reaches ESCAPE."""
    def esc(t: float, y: np.ndarray) -> float:
        return float(np.max(np.abs(y))) - ESCAPE
    esc.terminal = True  # type: ignore[attr-defined]
    calls = [0]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        calls[0] += 1
        if calls[0] > _AGENT_FLOW_RHS:
            raise SpecError("agent.f", f"the synchronous trajectory s' = A s + f(s) needs more than "
                                       f"{_AGENT_FLOW_RHS} steps to follow for {T:g} s (stopped at t = {t:.6g}, "
                                       f"|s| = {float(np.max(np.abs(y))):.3g}): f oscillates too fast along it")
        return A @ y + fn(y[None, :])[0]

    sol = solve_ivp(rhs, (0.0, float(T)), np.asarray(s0, float),
                    rtol=1e-10, atol=1e-12, method="DOP853", dense_output=True, events=esc)
    if sol.status < 0 or not np.all(np.isfinite(sol.y)):
        raise SpecError("agent.f", "the synchronous trajectory s' = A s + f(s) could not be integrated")
    return sol


def _classify(A: np.ndarray, fn: Callable[[np.ndarray], np.ndarray], s0: np.ndarray, T: float,
              history: np.ndarray | None = None) -> dict[str, Any]:
    """Follow ``s' = A s + f(s)`` from ``s0`` for ``T`` and decide whether ``Df`` has a limit on it.

    ``history`` (rows: earlier points of the same trajectory, e.g. the simulated run's mean) is
    prepended to the samples. Returns ``{kind, J_inf, trajectory, sol, escaped, s_end, ...}``.
    """
    scale = max(1.0, float(np.max(np.abs(A))))
    s0 = np.asarray(s0, float)
    for grow in (1.0, 4.0, 16.0):
        # a slow approach to the limit gets a longer continuation before Df is declared unsettled
        if float(np.max(np.abs(s0))) >= ESCAPE:
            sol, pts, t_end = None, s0[None, :], 0.0
        else:
            sol = _agent_flow(A, fn, s0, grow * T)
            t_end = float(sol.t[-1])
            pts = sol.sol(np.linspace(0.0, t_end, 201)).T if t_end > 0 else s0[None, :]
        allpts = pts if history is None or len(history) == 0 else np.vstack([history, pts])
        Js = _jacobians(fn, allpts)
        tail = Js[len(Js) // 2:]
        J_end = Js[-1]
        spread = float(np.max(np.abs(tail - J_end))) if len(tail) else 0.0
        if spread <= SETTLE_TOL * scale or sol is None or t_end < grow * T:
            break
    s_end = allpts[-1]
    escaped = float(np.max(np.abs(s_end))) >= 0.999 * ESCAPE
    rate = float(np.max(np.abs(A @ s_end + fn(s_end[None, :])[0])))
    settled = spread <= SETTLE_TOL * scale
    if settled:
        where = ("leaves every compact set" if escaped else
                 "settles at an equilibrium" if rate <= 1e-8 * max(1.0, float(np.max(np.abs(s_end)))) else
                 "Df constant on its tail")
    elif escaped:
        where = "leaves every compact set while Df has no limit"
    else:
        where = "Df does not settle"
    kind = "limit" if settled else "undetermined" if escaped or sol is None else "along-trajectory"
    return {"kind": kind, "J_inf": J_end if settled else None,
            "trajectory": where, "sol": sol, "duration": min(t_end, float(T)), "escaped": escaped,
            "s_end": s_end, "Df_spread_on_tail": spread}


def _simulated_mean(case: Any) -> tuple[np.ndarray, float, dict[str, Any]]:
    """Mean ``xbar(t)`` of the simulated networked run (protocol (2), reset 'one', the case's x0 and
    parameters): its samples, the final time and a description. Halves the horizon when the run
    diverges (the mean of an unstable agent can overflow)."""
    from gpc_verify.run.simulate import SimulationError, simulate
    from gpc_verify.search.cases import case_design

    des = case_design(case)
    if not des.ok:
        raise DesignError("no valid design at the spec's parameter value: the synchronous trajectory of the "
                          "simulated run is not available")
    horizon = float(case.horizon)
    last: Exception | None = None
    for _ in range(6):
        try:
            sim = simulate(case.agent(), case.Q, des, case.topology(), case.x0, horizon, samples_per_interval=4,
                           pair_weights=False, reset="one",
                           max_rhs=max(20_000, int(_MEAN_RUN_RHS_PER_INTERVAL * horizon / float(case.dwell))))
        except (SimulationError, SimulationDiverged, SimulationBudgetExceeded) as exc:
            last = exc
            horizon /= 2.0
            continue
        xb = np.asarray(sim.xbar, float)
        T = float(sim.t[-1])
        sel = sim.t >= 0.5 * T
        return xb[sel], T, {"simulated_horizon": T, "mean_at_horizon": xb[-1].tolist(),
                            "disagreement_at_horizon": float(sim.disagreement[-1])}
    raise SpecError("agent.f", f"the networked run could not be simulated to read its synchronous trajectory: {last}")


def consensus_linearization(case: Any, *, x0_samples: bool = True) -> tuple[Linearization, list[Linearization]]:
    """The linearization that governs consensus (module docstring) and those of the ``x0`` samples.

    Linear agents: ``("constant", A)``. Lipschitz agents (22): the mean of the simulated networked
    run at the horizon, continued by ``s' = A s + f(s)``; ``"limit"`` when ``Df`` settles along it
    (``A_c = A + J_inf``), else ``"along-trajectory"``. The samples (``x0_samples``) follow the agent
    from the means of ``x0 + r u``, ``u = +-e_j``, ``r = max_i |x_i(0) - mean|`` (at least 1).

    Raises
    ------
    SpecError
        ``agent.f``: the synchronous trajectory cannot be integrated or simulated.
    """
    A = np.asarray(case.A, float)
    if case.f is None:
        return Linearization("constant", A, "A (linear agents (1)): the period map of the linear part, exact"), []
    fn = case.f.numpy()
    period = float(case.dwell) * len(case.signal)
    T_ext = max(float(case.horizon), 50.0 * period)
    hist, t_sim, src = _simulated_mean(case)
    main = _classify(A, fn, hist[-1], T_ext, history=hist)
    phase = int(math.floor(t_sim / float(case.dwell) + 1e-9)) % len(case.signal)
    lin = _make_linearization(A, main, phase, {"source": "mean of the simulated networked run (protocol (2), reset "
                                                          "'one', the spec's x0), continued by s' = A s + f(s)",
                                               **src})
    if lin.kind == "undetermined":
        raise SpecError("agent.f", f"{lin.description} (mean of the simulated run at t = {t_sim:g}: "
                                   f"{src['mean_at_horizon']}, continued to {np.asarray(main['s_end']).tolist()}); "
                                   f"the consensus boundary is not decided")
    samples: list[Linearization] = []
    if x0_samples:
        x0 = np.asarray(case.x0, float)
        m = x0.mean(axis=0)
        r = max(1.0, float(np.max(np.abs(x0 - m))))
        for j in range(case.d):
            for sgn in (1.0, -1.0):
                s0 = m + sgn * r * np.eye(case.d)[j]
                info = _classify(A, fn, s0, T_ext)
                samples.append(_make_linearization(A, info, 0, {"source": "agent trajectory from a shifted mean",
                                                                "start": s0.tolist(),
                                                                "shift": (sgn * r * np.eye(case.d)[j]).tolist()}))
    return lin, samples


def _make_linearization(A: np.ndarray, info: dict[str, Any], phase: int, src: dict[str, Any]) -> Linearization:
    details = {**src, "trajectory": info["trajectory"], "end_point": np.asarray(info["s_end"]).tolist(),
               "Df_spread_on_tail": info["Df_spread_on_tail"], "continued_for": info["duration"]}
    if info["kind"] == "limit":
        J = np.asarray(info["J_inf"])
        details["Df_limit"] = J.tolist()
        return Linearization("limit", A + J, f"A + lim Df(s(t)) (Lipschitz agents (22); the synchronous trajectory "
                                             f"{info['trajectory']}, Df -> {np.round(J, 10).tolist()})",
                             details, J_inf=J)
    if info["kind"] == "undetermined":
        return Linearization("undetermined", None, "the synchronous trajectory leaves every compact set and Df has "
                                                   "no limit along it: no linearization is computed", details)
    sol = info["sol"]
    assert sol is not None
    return Linearization("along-trajectory", None,
                         "A + Df(s(t)) along the synchronous trajectory (Lipschitz agents (22); Df has no limit "
                         f"on it): geometric-mean growth per period over {info['duration']:g} s", details,
                         trajectory=lambda t: sol.sol(t), duration=float(info["duration"]), phase=phase)


def consensus_matrix(case: Any) -> tuple[np.ndarray, str]:
    """``A_c`` of a constant or limit linearization (:func:`consensus_linearization`).

    Raises
    ------
    SpecError
        ``agent.f``: ``Df`` has no limit along the synchronous trajectory (no constant ``A_c``).
    """
    lin, _ = consensus_linearization(case, x0_samples=False)
    if lin.A_c is None:
        raise SpecError("agent.f", "Df has no limit along the synchronous trajectory: no constant linearization")
    return lin.A_c, lin.description


def persistent_edges(case: Any) -> list[tuple[int, int]]:
    """Edges present in every graph the signal visits (never reset under the rule 'one')."""
    return sorted(set.intersection(*[set(case.graphs[int(s)]) for s in set(case.signal)]))


def _interval_laplacians(case: Any, persistent_weight: float) -> list[np.ndarray]:
    """Laplacians of one period at the linearization: 1 on reset edges, ``persistent_weight`` on
    edges present in every graph of the period (never reset)."""
    sig = [int(s) for s in case.signal]
    always = set.intersection(*[set(case.graphs[s]) for s in set(sig)])
    out = []
    for s in sig:
        L = np.zeros((case.n, case.n))
        for (i, k) in case.graphs[s]:
            w = persistent_weight if (i, k) in always else 1.0
            L[i, i] += w
            L[k, k] += w
            L[i, k] -= w
            L[k, i] -= w
        out.append(L)
    return out


def period_radius(case: Any, design: Any, *, persistent_weight: float = 1.0, random_signal: bool = False,
                  A_c: np.ndarray | None = None, linearization: Linearization | None = None) -> float:
    """Spectral radius of the period map's linearization at consensus (see module docstring).

    ``A_c`` (default: :func:`consensus_matrix`) is the constant linear part; an
    ``"along-trajectory"`` ``linearization`` gives the geometric-mean growth per period along its
    trajectory instead. For ``random_signal`` the geometric-mean growth per interval
    ``||Phi||_2^(1/K)`` over the case's realized signal is returned.
    """
    if linearization is not None and linearization.kind == "along-trajectory":
        return _along_radius(case, design, linearization, persistent_weight)
    N, d = case.n, case.d
    if A_c is None:
        A_c = linearization.A_c if linearization is not None else consensus_matrix(case)[0]
    Ac = np.asarray(A_c, float)
    BK = np.asarray(case.B, float) @ np.asarray(design.K_u, float)
    U = sla.null_space(np.ones((1, N)))
    P = np.kron(U, np.eye(d))
    Ls = _interval_laplacians(case, persistent_weight)
    cache: dict[int, np.ndarray] = {}
    M = np.eye((N - 1) * d)
    log_norm = 0.0
    for m, s in enumerate(case.signal):
        key = int(s)
        if key not in cache:
            Acl = np.kron(np.eye(N), Ac) - np.kron(Ls[m], BK)
            cache[key] = P.T @ sla.expm(Acl * float(case.dwell)) @ P
        M = cache[key] @ M
        if random_signal:
            nrm = float(np.linalg.norm(M, 2))
            if nrm > 0:
                log_norm += math.log(nrm)
                M = M / nrm
    if random_signal:
        return float(math.exp(log_norm / max(1, len(case.signal))))
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def _along_radius(case: Any, design: Any, lin: Linearization, persistent_weight: float) -> float:
    """Geometric-mean growth per period of ``xi' = (I (x) (A + Df(s(t))) - U^T L U (x) BK) xi`` along
    ``lin.trajectory`` (midpoint ``Df`` on ``_ALONG_SUBSTEPS`` sub-steps per interval, renormalized)."""
    assert lin.trajectory is not None and case.f is not None
    N, d = case.n, case.d
    A = np.asarray(case.A, float)
    BK = np.asarray(case.B, float) @ np.asarray(design.K_u, float)
    U = sla.null_space(np.ones((1, N)))
    Ls = [U.T @ L @ U for L in _interval_laplacians(case, persistent_weight)]
    dwell = float(case.dwell)
    n_sig = len(case.signal)
    # the first half of the continuation is its transient towards the attractor; the second half is used
    k0 = int((0.5 * lin.duration) // dwell)
    n_iv = int(lin.duration // dwell) - k0
    n_iv -= n_iv % n_sig
    if n_iv < n_sig:
        return math.nan
    h = dwell / _ALONG_SUBSTEPS
    tm = k0 * dwell + (np.arange(n_iv * _ALONG_SUBSTEPS) + 0.5) * h
    S = np.asarray(lin.trajectory(tm), float).T
    J = A[None] + _jacobians(case.f.numpy(), S)
    I = np.eye(N - 1)
    M = np.eye((N - 1) * d)
    log_norm = 0.0
    for k in range(n_iv):
        pos = (lin.phase + k0 + k) % n_sig
        LBK = np.kron(Ls[pos], BK)
        for j in range(_ALONG_SUBSTEPS):
            M = sla.expm((np.kron(I, J[k * _ALONG_SUBSTEPS + j]) - LBK) * h) @ M
        nrm = float(np.linalg.norm(M, 2))
        if nrm > 0:
            log_norm += math.log(nrm)
            M = M / nrm
    return float(math.exp(log_norm / (n_iv // n_sig)))


def _validated_case(spec: Any, parameter: str) -> Any:
    from gpc_verify.search.cases import case_from_spec

    if parameter not in PARAMETERS:
        raise SpecError("--parameter", f"must be one of {list(PARAMETERS)}, got {parameter!r}")
    if getattr(spec, "reset", "one") != "one":
        raise SpecError("protocol.reset", "boundary is computed for the reset rule 'one' (Section II); under "
                                          "'keep' the consensus states form a continuum of frozen weights")
    case = case_from_spec(spec)
    if case.method == "given":
        raise SpecError("design.method", "boundary needs a design method with a parameter (theorem1/2, "
                                         "corollary1/2), got 'given'")
    if parameter == "gamma" and case.method not in ("theorem1", "theorem2"):
        raise SpecError("design.gamma", f"parameter gamma needs method theorem1 or theorem2 (for {case.method!r} "
                                        f"gamma is an output of the LMI); use epsilon")
    if parameter == "epsilon" and case.method not in ("corollary1", "corollary2"):
        raise SpecError("design.epsilon", f"parameter epsilon needs method corollary1 or corollary2, got "
                                          f"{case.method!r}")
    if len(case.graphs) < 1 or len(case.signal) < 1:
        raise SpecError("topology.signal", "must visit at least one graph")
    return case


def _rho_for(case: Any, parameter: str, lin: Linearization, persistent_weight: float,
             random_signal: bool) -> Callable[[float], float]:
    from gpc_verify.search.cases import case_design

    def rho(v: float) -> float:
        c = _with_parameter(case, parameter, float(v))
        try:
            des = case_design(c)
        except (DesignError, SpecError, np.linalg.LinAlgError):
            return math.nan
        if not des.ok:
            return math.nan
        return period_radius(c, des, persistent_weight=persistent_weight, random_signal=random_signal,
                             linearization=lin)
    return rho


def radius_function(spec: Any, parameter: str, *, persistent_weight: float = 1.0,
                    linearization: Linearization | None = None
                    ) -> tuple[Callable[[float], float], float, Any, str]:
    """``(rho(value), value_in_spec, case, criterion)`` for a validated spec.

    ``linearization`` (default: :func:`consensus_linearization` of the spec's case) fixes the
    linear part along the synchronous trajectory.

    Raises
    ------
    SpecError
        naming the field: unknown parameter, a parameter the spec's design method does not have,
        ``protocol.reset = "keep"``, or a spec that cannot be simulated.
    """
    case = _validated_case(spec, parameter)
    random_signal = bool(getattr(spec.topology, "random", False))
    lin = consensus_linearization(case, x0_samples=False)[0] if linearization is None else linearization
    value = {"gamma": case.gamma, "dwell": case.dwell, "epsilon": case.epsilon}[parameter]
    assert value is not None
    kind = ("geometric-mean growth per switching interval of the linearization at consensus along the realized "
            "(non-periodic) signal, ||Phi(h,0)||^(1/K)" if random_signal else
            "spectral radius of the linearization at consensus of the period map on the disagreement subspace"
            if lin.kind != "along-trajectory" else
            "geometric-mean growth per period of the variational flow on the disagreement subspace along the "
            "synchronous trajectory (finite-horizon transverse Lyapunov estimate)")
    criterion = (f"{kind}; reset rule 'one' (weight 1 on reset edges, {persistent_weight:g} on edges never "
                 f"reset); linearization {lin.kind!r}: {lin.description}")
    if random_signal and lin.kind == "along-trajectory":
        raise SpecError("topology.signal", "a random signal needs a constant or limit linearization (Df has no "
                                           "limit along the synchronous trajectory)")
    return _rho_for(case, parameter, lin, persistent_weight, random_signal), float(value), case, criterion


# --------------------------------------------------------------------------------------
# the search
# --------------------------------------------------------------------------------------


def _with_parameter(case: Case, parameter: str, value: float) -> Case:
    """``case`` with the searched parameter (gamma, dwell or epsilon) set to ``value``."""
    if parameter == "gamma":
        return replace(case, gamma=value)
    if parameter == "epsilon":
        return replace(case, epsilon=value)
    if parameter == "dwell":
        return replace(case, dwell=value)
    raise SpecError("--parameter", f"must be gamma, dwell or epsilon, got {parameter!r}")


@dataclass
class _Search:
    samples: list[tuple[float, float]]
    brackets: list[tuple[tuple[float, float], tuple[float, float]]]
    threshold: float | None = None
    radius_at_threshold: float | None = None
    radius_tolerance: float | None = None
    side: str | None = None
    notes: list[str] = field(default_factory=list)


def _search(rho: Callable[[float], float], value: float, lo: float, hi: float, tolerance: float,
            n_grid: int) -> _Search:
    """Grid scan of ``rho - 1`` over ``[lo, hi]`` and log-bisection of the bracket nearest ``value``."""
    grid = sorted(set(np.geomspace(lo, hi, max(3, int(n_grid))).tolist() + ([value] if lo <= value <= hi else [])))
    samples = [(float(v), rho(v)) for v in grid]
    good = [(v, r) for v, r in samples if math.isfinite(r)]
    out = _Search(samples, [(a, b) for a, b in itertools.pairwise(good)
                            if (a[1] - 1.0) * (b[1] - 1.0) < 0 or a[1] == 1.0])
    if len(good) < len(samples):
        out.notes.append(f"{len(samples) - len(good)} grid values have no valid design (radius nan, skipped)")
    if not out.brackets:
        where = ("everywhere" if good and all(r < 1 for _, r in good) else
                 "nowhere" if good and all(r > 1 for _, r in good) else "undecided")
        out.notes.append(f"no crossing of radius 1 in [{lo:g}, {hi:g}]: the criterion holds {where} on the grid")
        return out
    lv = math.log(value)
    a, b = min(out.brackets, key=lambda ab: min(abs(math.log(ab[0][0]) - lv), abs(math.log(ab[1][0]) - lv)))
    (x0, r0), (x1, r1) = a, b
    for _ in range(200):
        if x1 / x0 - 1.0 <= tolerance:
            break
        xm = math.sqrt(x0 * x1)
        rm = rho(xm)
        if not math.isfinite(rm):
            out.notes.append(f"bisection stopped: no valid design at {xm:g}")
            break
        if (rm - 1.0) * (r0 - 1.0) <= 0:
            x1, r1 = xm, rm
        else:
            x0, r0 = xm, rm
    out.threshold = math.sqrt(x0 * x1)
    out.radius_at_threshold = rho(out.threshold)
    out.radius_tolerance = max(abs(r0 - 1.0), abs(r1 - 1.0))
    out.side = "below" if r0 < 1.0 else "above"
    if len(out.brackets) > 1:
        out.notes.append(f"{len(out.brackets)} crossings on the grid; the one nearest the spec's value is reported")
    return out


SAME_RADIUS_RTOL = 1e-6
"""Two radii of constant or limit linearizations within this relative distance are the same attractor's."""


def same_attractor(r_other: float, r_run: float, kind_run: str, kind_other: str) -> bool:
    """Whether a shifted start's radius ``r_other`` is the simulated run's ``r_run`` (same attractor).

    Relative distance at most :data:`ALONG_AGREEMENT` when either linearization is the
    finite-horizon along-trajectory estimate, else :data:`SAME_RADIUS_RTOL`; a non-finite
    radius is never the same."""
    rel = ALONG_AGREEMENT if "along-trajectory" in (kind_run, kind_other) else SAME_RADIUS_RTOL
    return (math.isfinite(r_other) and math.isfinite(r_run)
            and abs(r_other - r_run) <= rel * max(abs(r_run), 1e-300))


def boundary(spec: Any, parameter: str, lo: float | None = None, hi: float | None = None, *,
             tolerance: float = DEFAULT_TOLERANCE, n_grid: int = DEFAULT_GRID, persistent_weight: float = 1.0,
             check: bool = False, check_offset: float = CHECK_OFFSET) -> BoundaryResult:
    """The threshold of ``parameter`` where the consensus criterion crosses 1 (Theorems 1-2 fail beyond it).

    The linear part is the one along the synchronous trajectory the simulated run follows
    (:func:`consensus_linearization`; ``BoundaryResult.linearization`` names it).

    Parameters
    ----------
    spec : Spec
        A validated spec that can be simulated (``[topology]``, ``[initial]``, ``[simulation]``).
    parameter : {"gamma", "dwell", "epsilon"}
        ``gamma`` for Theorem 1/2 designs, ``epsilon`` for Corollary 1/2 designs, ``dwell`` for all.
    lo, hi : float, optional
        Search range (default: the spec's value / 100 and * 100).
    tolerance : float
        Relative width of the final bracket (``hi / lo - 1 <= tolerance``).
    n_grid : int
        Log-spaced samples of the initial scan (the spec's value is added).
    check : bool
        Also simulate the nonlinear adaptive system just inside and just outside the threshold
        (:func:`check_sides`, at ``threshold * (1 -/+ check_offset)``).

    Raises
    ------
    SpecError
        Bad parameter or range (field named: ``--parameter``, ``--range``, ``design.*``,
        ``protocol.reset``, ``agent.f``).
    """
    case = _validated_case(spec, parameter)
    value = {"gamma": case.gamma, "dwell": case.dwell, "epsilon": case.epsilon}[parameter]
    assert value is not None
    lo = value / 100.0 if lo is None else float(lo)
    hi = value * 100.0 if hi is None else float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise SpecError("--range", f"must be 0 < LO < HI, got {lo!r} {hi!r}")
    if not (0 < tolerance < 1):
        raise SpecError("--tolerance", f"must be in (0, 1), got {tolerance!r}")
    lin, x0_lins = consensus_linearization(case)
    rho, value, case, criterion = radius_function(spec, parameter, persistent_weight=persistent_weight,
                                                  linearization=lin)
    random_signal = bool(getattr(spec.topology, "random", False))
    found = _search(rho, value, lo, hi, tolerance, n_grid)
    r_spec = rho(value)
    notes = list(found.notes)
    persistent = persistent_edges(case)
    if persistent:
        notes.append(f"edges {[(i + 1, k + 1) for i, k in persistent]} are in every graph of the period and are "
                     f"never reset: the radius uses their weight = {persistent_weight:g}, but at a consensus "
                     f"point they keep the value reached in the transient, so the radius is not a criterion "
                     f"for these edges' weights")
    if lin.kind == "limit" and lin.details.get("trajectory") == "leaves every compact set":
        notes.append("the synchronous trajectory of the simulated run leaves every compact set and Df has a limit "
                     "along it: the limit linearization A + lim Df is used (not A + Df(mean(x0)))")
    if lin.kind == "along-trajectory":
        notes.append("Df has no limit along the synchronous trajectory: the radius is a finite-horizon estimate "
                     "of the transverse growth per period (a diagnostic, not a proof)")
    res = BoundaryResult(parameter, found.threshold, tolerance, found.radius_at_threshold, found.side,
                         found.samples, value, r_spec, radius_tolerance=found.radius_tolerance,
                         crossings=[(float(p[0][0]), float(p[1][0])) for p in found.brackets],
                         criterion=criterion, range=(lo, hi), notes=notes, linearization=lin.kind,
                         synchronous={"linearization": lin.kind, "description": lin.description, **lin.details})
    for other in x0_lins:
        if other.kind == "undetermined":
            res.x0_samples.append({"start": other.details.get("start"), "linearization": other.kind,
                                   "trajectory": other.details.get("trajectory"), "radius_in_spec": None,
                                   "same_as_run": None})
            continue
        rho_k = _rho_for(case, parameter, other, persistent_weight, random_signal)
        r_k = rho_k(value)
        same = same_attractor(r_k, r_spec, lin.kind, other.kind)
        entry: dict[str, Any] = {"start": other.details.get("start"), "linearization": other.kind,
                                 "trajectory": other.details.get("trajectory"),
                                 "Df_limit": other.details.get("Df_limit"), "radius_in_spec": r_k,
                                 "same_as_run": bool(same)}
        if not same:
            alt = _search(rho_k, value, lo, hi, tolerance, n_grid)
            entry.update(threshold=alt.threshold, side=alt.side, radius_at_threshold=alt.radius_at_threshold)
        res.x0_samples.append(entry)
    if any(e["same_as_run"] is False for e in res.x0_samples):
        res.x0_dependent = True
        res.notes.append("x0-dependent: the agent's trajectories from shifted means reach synchronous trajectories "
                         "with another linearization (several attractors on the consensus manifold); the threshold "
                         "reported is the one of the simulated run's trajectory, the others are in x0_samples")
    if check and found.threshold is not None and found.side is not None:
        res.checks = check_sides(spec, parameter, found.threshold, found.side, offset=check_offset,
                                 linearization=lin)
    return res


def _trend(t: np.ndarray, dis: np.ndarray, t_start: float, period: float) -> dict[str, Any]:
    """Envelope of the disagreement per period on ``[t_start, t_end]`` and its trend (module docstring)."""
    T = float(t[-1])
    n = int((T - t_start) // period + 1e-9)
    env = []
    for k in range(n):
        sel = (t >= t_start + k * period) & (t <= t_start + (k + 1) * period)
        if np.any(sel):
            env.append(float(np.max(dis[sel])))
    out: dict[str, Any] = {"window": [t_start, T], "periods": len(env)}
    if len(env) < 8 or min(env) <= 0:
        out.update(trend="undecided", window_factor=None, rho_sim=None, reason="fewer than 8 periods in the window")
        return out
    D = np.log(np.asarray(env))
    slope = float(np.polyfit(np.arange(len(D)), D, 1)[0])
    q = len(env) // 4
    q3, q4 = max(env[-2 * q:-q]), max(env[-q:])
    G = env[-1] / env[0]
    if G <= 1.0 / TREND_FACTOR and q4 < q3 and slope < 0:
        trend = "decay"
    elif G >= TREND_FACTOR and q4 > q3 and slope > 0:
        trend = "growth"
    else:
        trend = "undecided"
    out.update(trend=trend, window_factor=G, rho_sim=math.exp(slope), envelope_first=env[0], envelope_last=env[-1],
               envelope_q3=q3, envelope_q4=q4)
    return out


def _settle_time(case: Any, lin: Linearization, t: np.ndarray, xbar: np.ndarray) -> float | None:
    """First time after which ``Df(xbar(t))`` stays within SETTLE_CHECK_TOL of ``J_inf`` (limit linearization)."""
    if lin.kind != "limit" or lin.J_inf is None or case.f is None:
        return 0.0
    scale = max(1.0, float(np.max(np.abs(np.asarray(case.A, float)))))
    Js = _jacobians(case.f.numpy(), xbar)
    off = np.max(np.abs(Js - lin.J_inf[None]), axis=(1, 2)) > SETTLE_CHECK_TOL * scale
    if not off.any():
        return float(t[0])
    last = int(np.nonzero(off)[0][-1])
    return None if last + 1 >= len(t) else float(t[last + 1])


CHECK_CRITERION = (
    f"disagreement envelope per period on a window that starts once the mean follows the linearization "
    f"(|Df(xbar) - J_inf| <= {SETTLE_CHECK_TOL:g} x max(1, |A|)) and lasts until the predicted factor rho^n "
    f"reaches {WINDOW_FACTOR:g}; decay: last/first <= 1/{TREND_FACTOR:g}, last quarter below the third, fitted "
    f"factor < 1; growth: last/first >= {TREND_FACTOR:g}, last quarter above the third, fitted factor > 1")


def check_sides(spec: Any, parameter: str, threshold: float, side: str, *, offset: float = CHECK_OFFSET,
                scale: float = CHECK_SCALE, linearization: Linearization | None = None) -> dict[str, Any]:
    """Simulate the nonlinear adaptive system (protocol (2), reset rule) just inside and just outside.

    Values ``threshold * (1 -/+ offset)``; the initial state is the spec's mean plus ``scale``
    times its disagreement (the criterion is local). The trend is decided on a window (module
    docstring, :data:`CHECK_CRITERION`): the inside run must decay, the outside run must grow.
    The horizon is the window's start plus the periods in which the predicted factor reaches
    ``WINDOW_FACTOR`` (capped at ``_MAX_CHECK_INTERVALS`` intervals, and so that the mean of an
    unstable agent stays finite); a capped or too-short window leaves the side ``undecided``.
    """
    from gpc_verify.run.simulate import SimulationError, simulate
    from gpc_verify.search import cases as FC

    case = _validated_case(spec, parameter)
    lin = consensus_linearization(case, x0_samples=False)[0] if linearization is None else linearization
    rho = _rho_for(case, parameter, lin, 1.0, bool(getattr(spec.topology, "random", False)))
    below, above = threshold * (1 - offset), threshold * (1 + offset)
    inside, outside = (below, above) if side == "below" else (above, below)
    xbar = case.x0.mean(axis=0)
    x0 = xbar + scale * (case.x0 - xbar)
    A = np.asarray(case.A, float)
    rate = max(0.0, float(np.max(np.linalg.eigvals(A).real))) + case.mu
    out: dict[str, Any] = {"offset": offset, "initial_scale": scale, "linearization": lin.kind,
                           "criterion": CHECK_CRITERION}
    for label, v in (("inside", inside), ("outside", outside)):
        c = replace(case, **{parameter: float(v)}, x0=x0)
        r = rho(v)
        des = FC.case_design(c)
        period = float(c.dwell) * len(c.signal)
        lr = abs(math.log(r)) if math.isfinite(r) and r > 0 and r != 1 else 1e-3
        n_win = math.ceil(math.log(WINDOW_FACTOR) / lr) + 2
        cap = _MAX_CHECK_INTERVALS * float(c.dwell)
        if rate > 0:
            cap = min(cap, _MAX_MEAN_EXPONENT / rate)
        # the mean of a limit linearization needs a transient to follow it: guessed, then extended
        t_pre = min(float(case.horizon), 0.25 * n_win * period) if lin.kind == "limit" else 0.0
        horizon = min(t_pre + n_win * period, cap)
        entry: dict[str, Any] = {"value": float(v), "radius": r, "predicted_periods": n_win}
        t_s: float | None = None
        sim = None
        for _attempt in range(3):
            try:
                sim = simulate(c.agent(), c.Q, des, c.topology(), c.x0, horizon, samples_per_interval=4,
                               pair_weights=False, reset="one")
            except (SimulationError, SimulationDiverged, SimulationBudgetExceeded) as exc:
                entry["error"] = str(exc)
                sim = None
                break
            t_s = _settle_time(c, lin, sim.t, sim.xbar)
            if horizon >= cap or (t_s is not None and float(sim.t[-1]) - t_s >= n_win * period):
                break
            # the mean has not followed the linearization yet, or the window after it is too short
            horizon = min(2.0 * horizon if t_s is None else t_s + (n_win + 1) * period, cap)
        entry["horizon"] = horizon
        entry["horizon_capped"] = bool(horizon >= cap)
        if sim is None:
            entry.update(trend="undecided", disagreement_ratio_final=math.nan, envelope_trend=math.nan)
        else:
            d0 = max(float(sim.disagreement[0]), 1e-300)
            entry["disagreement_ratio_final"] = float(sim.disagreement[-1]) / d0
            entry["mean_follows_linearization"] = t_s is not None
            if t_s is None:
                entry.update(trend="undecided", reason="the run's mean never follows the limit linearization")
            else:
                entry.update(_trend(np.asarray(sim.t), np.asarray(sim.disagreement), t_s, period))
            q3, q4 = entry.get("envelope_q3"), entry.get("envelope_q4")
            entry["envelope_trend"] = float(q4 / q3) if q3 and q4 else math.nan
        entry["converged"] = entry["trend"] == "decay"
        entry["failed"] = entry["trend"] == "growth"
        entry["agrees"] = entry["converged"] if label == "inside" else entry["failed"]
        out[label] = entry
    out["agree"] = bool(out["inside"]["agrees"] and out["outside"]["agrees"])
    out["contradicts"] = bool(out["inside"]["failed"] or out["outside"]["converged"])
    return out


def plot_boundary(res: BoundaryResult, path: str | Path, title: str = "") -> Path:
    """Radius vs parameter (log axis), radius 1 and the threshold marked; written as PNG or SVG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    xs = [v for v, r in res.samples if math.isfinite(r)]
    ys = [r for v, r in res.samples if math.isfinite(r)]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.semilogx(xs, ys, "o-", ms=3, label="radius")
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="radius 1")
    ax.axvline(res.value_in_spec, color="tab:gray", lw=0.8, ls=":", label=f"spec: {res.value_in_spec:g}")
    if res.threshold is not None:
        ax.axvline(res.threshold, color="tab:red", lw=1.2,
                   label=f"threshold {res.threshold:.6g} (consensus {res.side})")
    ax.set_xlabel(res.parameter)
    ax.set_ylabel("radius of the linearized period map")
    ax.set_title(title or f"consensus boundary in {res.parameter}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(p)
    plt.close(fig)
    return p


def threshold_table(spec: Any, dwells: list[float], graph_sets: list[tuple[str, Any]] | None = None,
                    lo: float | None = None, hi: float | None = None,
                    tolerance: float = 1e-4) -> list[dict[str, Any]]:
    """The gamma (Theorem 1/2) or epsilon (Corollary 1/2) threshold for several dwell times and
    topologies: rows ``{topology, n, dwell, parameter, threshold, side, persistent_edges}``.

    ``graph_sets`` are ``(name, graphs)`` with 0-based edges (``None``: the spec's); a set on a
    different number of agents gets the initial state ``x_i = (i - (N-1)/2) 1_d`` (only the mean
    matters for linear agents). A threshold that moves with the dwell time or the topology
    means the design parameter that guarantees consensus under the reset rule depends on them.
    """
    from gpc_verify.inputs.spec import parse_spec

    parameter = "gamma" if spec.design.method in ("theorem1", "theorem2") else "epsilon"
    rows = []
    d = int(spec.agent.A.shape[0])
    for name, graphs in (graph_sets or [("spec", None)]):
        for dw in dwells:
            doc = {k: (dict(v) if isinstance(v, dict) else v) for k, v in spec.raw.items()}
            doc["topology"] = dict(doc["topology"])
            doc["topology"]["dwell"] = float(dw)
            if graphs is not None:
                n = 1 + max(max(e) for g in graphs for e in g)
                doc["topology"]["graphs"] = [[[i + 1, k + 1] for i, k in g] for g in graphs]
                doc["topology"]["signal"] = list(range(len(graphs)))
                if n != len(doc["initial"]["x0"]):
                    doc["initial"] = {"x0": [[float(i - (n - 1) / 2)] * d for i in range(n)]}
            s = parse_spec(doc)
            r = boundary(s, parameter, lo, hi, tolerance=tolerance, n_grid=15)
            from gpc_verify.search.cases import case_from_spec

            n_agents = s.topology.n if s.topology is not None else n
            rows.append({"topology": name, "n": int(n_agents), "dwell": float(dw), "parameter": parameter,
                         "threshold": r.threshold, "side": r.side, "radius_at_threshold": r.radius_at_threshold,
                         "persistent_edges": len(persistent_edges(case_from_spec(s)))})
    return rows


#: Topologies with no persistent edge (every edge is reset once per period), used to show how the
#: threshold moves: the spec's two edge-disjoint paths on 4 agents commute (their Laplacians sum
#: to the complete graph's), the others do not.
TABLE_TOPOLOGIES: list[tuple[str, Any]] = [
    ("spec's graphs", None),
    ("N=4: P4 {12,23,34}, star {12,13,14}, P4 {13,34,24}", [[(0, 1), (1, 2), (2, 3)], [(0, 1), (0, 2), (0, 3)],
                                                            [(0, 2), (2, 3), (1, 3)]]),
    ("N=5: edge-disjoint paths 1-2-3-4-5, 1-3-5-2-4", [[(0, 1), (1, 2), (2, 3), (3, 4)],
                                                      [(0, 2), (2, 4), (1, 4), (1, 3)]]),
    ("N=6: edge-disjoint paths 1-..-6, 1-3-5-2-6-4", [[(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)],
                                                     [(0, 2), (2, 4), (1, 4), (1, 5), (3, 5)]]),
]
TABLE_DWELLS = [0.05, 0.2, 1.0, 5.0]
