"""The consensus criterion under the reset rule: the linearization at consensus and its radius.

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

The radius as a function of the searched parameter (``gamma``, ``dwell`` or ``epsilon``) is
:func:`radius_function`; :mod:`gpc_verify.search.boundary` searches where it crosses 1 and
:mod:`gpc_verify.search.side_checks` simulates either side of the threshold.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from gpc_verify.core.errors import (
    DesignError,
    SimulationBudgetExceeded,
    SimulationDiverged,
    SimulationError,
    SpecError,
)
from gpc_verify.core.tolerances import SETTLE_TOL
from gpc_verify.inputs.method import COROLLARY_METHODS, RICCATI_METHODS, Method

if TYPE_CHECKING:
    from gpc_verify.search.cases import Case

__all__ = [
    "LINEARIZATIONS",
    "PARAMETERS",
    "Linearization",
    "consensus_linearization",
    "consensus_matrix",
    "period_radius",
    "persistent_edges",
    "radius_function",
]

PARAMETERS = ("gamma", "dwell", "epsilon")
LINEARIZATIONS = ("constant", "along-trajectory", "limit")
ESCAPE = 1e12
"""A synchronous trajectory with ``max |s| >= ESCAPE`` has left every compact set of interest."""
_ALONG_SUBSTEPS = 8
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
    from gpc_verify.run.simulate import simulate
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


_MAIN_LINEARIZATIONS: dict[tuple, tuple[tuple[str, Any], Any]] = {}
"""The main linearization (or the error that ends it) of each case seen in this process, keyed by
the case's content (:func:`_case_key`): the boundary and the period map of one spec ask for it
twice, and it costs a simulated networked run plus a long agent trajectory."""
_MAIN_LINEARIZATIONS_MAX = 64


def _case_key(case: Any) -> tuple | None:
    """Everything :func:`_main_linearization` reads from a case (None: not cacheable)."""
    if getattr(case, "design_factory", None) is not None:
        return None
    from gpc_verify.search.cases import _key

    return _key(case.A, case.B, case.Q, case.method, tuple(case.graphs), float(case.dwell), tuple(case.signal),
                np.asarray(case.x0, float), float(case.horizon), case.gamma, case.epsilon, case.objective, case.f,
                case.K_u, case.R, case.reset)


def _main_linearization(case: Any, A: np.ndarray, fn: Callable[[np.ndarray], np.ndarray],
                        T_ext: float) -> Linearization:
    """The linearization along the mean of the simulated run, continued by the agent's flow; cached
    per case content with its solver runs replayed on reuse (:func:`gpc_verify.core.solverlog.cached`),
    a ``SpecError`` / ``DesignError`` as well (raised again on reuse)."""
    from gpc_verify.core import solverlog

    def compute() -> tuple[str, Any]:
        try:
            hist, t_sim, src = _simulated_mean(case)
            main = _classify(A, fn, hist[-1], T_ext, history=hist)
        except (SpecError, DesignError) as exc:
            return ("error", exc)
        phase = int(math.floor(t_sim / float(case.dwell) + 1e-9)) % len(case.signal)
        source = ("mean of the simulated networked run (protocol (2), reset 'one', the spec's x0), continued by "
                  "s' = A s + f(s)")
        lin = _make_linearization(A, main, phase, {"source": source, **src})
        if lin.kind == "undetermined":
            return ("error", SpecError("agent.f", f"{lin.description} (mean of the simulated run at t = {t_sim:g}: "
                                                  f"{src['mean_at_horizon']}, continued to "
                                                  f"{np.asarray(main['s_end']).tolist()}); "
                                                  f"the consensus boundary is not decided"))
        return ("ok", lin)

    key = _case_key(case)
    if key is None:
        status, value = compute()
    else:
        if key not in _MAIN_LINEARIZATIONS and len(_MAIN_LINEARIZATIONS) >= _MAIN_LINEARIZATIONS_MAX:
            _MAIN_LINEARIZATIONS.clear()
        status, value = solverlog.cached(_MAIN_LINEARIZATIONS, key, compute)
    if status == "error":
        raise value
    return value


_SAMPLE_CLASSIFICATIONS: dict[tuple, dict[str, Any]] = {}
"""The agent trajectory of each ``x0`` sample seen in this process (:func:`_classify` without a
history), keyed by ``A``, the components of ``f``, the start and the length: ``design`` and
``simulate`` of one spec in one process (a report, a test session) follow the same eight or so
trajectories, each a long high-accuracy integration."""


def _sample_classification(case: Any, A: np.ndarray, fn: Callable[[np.ndarray], np.ndarray], s0: np.ndarray,
                           T_ext: float) -> dict[str, Any]:
    """:func:`_classify` of the agent trajectory from ``s0``, computed once per process and content."""
    key = (A.shape, A.tobytes(), tuple(case.f.components), np.asarray(s0, float).tobytes(), float(T_ext))
    info = _SAMPLE_CLASSIFICATIONS.get(key)
    if info is None:
        if len(_SAMPLE_CLASSIFICATIONS) >= 8 * _MAIN_LINEARIZATIONS_MAX:
            _SAMPLE_CLASSIFICATIONS.clear()
        info = _SAMPLE_CLASSIFICATIONS[key] = _classify(A, fn, s0, T_ext)
    return info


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
    lin = _main_linearization(case, A, fn, T_ext)
    samples: list[Linearization] = []
    if x0_samples:
        x0 = np.asarray(case.x0, float)
        m = x0.mean(axis=0)
        r = max(1.0, float(np.max(np.abs(x0 - m))))
        for j in range(case.d):
            for sgn in (1.0, -1.0):
                s0 = m + sgn * r * np.eye(case.d)[j]
                info = _sample_classification(case, A, fn, s0, T_ext)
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
    if case.method == Method.GIVEN:
        raise SpecError("design.method", "boundary needs a design method with a parameter (theorem1/2, "
                                         "corollary1/2), got 'given'")
    if parameter == "gamma" and case.method not in RICCATI_METHODS:
        raise SpecError("design.gamma", f"parameter gamma needs method theorem1 or theorem2 (for {case.method!r} "
                                        f"gamma is an output of the LMI); use epsilon")
    if parameter == "epsilon" and case.method not in COROLLARY_METHODS:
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


def _with_parameter(case: Case, parameter: str, value: float) -> Case:
    """``case`` with the searched parameter (gamma, dwell or epsilon) set to ``value``."""
    if parameter == "gamma":
        return replace(case, gamma=value)
    if parameter == "epsilon":
        return replace(case, epsilon=value)
    if parameter == "dwell":
        return replace(case, dwell=value)
    raise SpecError("--parameter", f"must be gamma, dwell or epsilon, got {parameter!r}")
