"""Falsification of the paper's claims: property counts and targeted counterexample search.

Every claim of Xi et al. that a simulation can test is registered here with a *robustness
margin* (the S-TaLiRo / Breach idea): a number that is ``>= 0`` when the claim holds on the
run and negative when the run violates it, so that a negative margin beyond the claim's
tolerance is a counterexample. Margins are relative (divided by a stated scale) so that one
tolerance serves every system.

Two uses share the same code:

* :func:`run_property` -- a property on ``n_cases`` seeded random cases (hypothesis
  generation, no shrinking), with counts ``cases / passed / failed / inconclusive``; used by
  ``tests/test_properties.py`` and by the ledger (``proofs/xi/theorem1.py`` ...).
* :func:`falsify` -- a targeted search for a counterexample to one claim: hypothesis with
  :func:`hypothesis.target` on ``-margin``, then :func:`scipy.optimize.differential_evolution`
  (seeded, bounded number of evaluations) over the initial states, the switching sequence,
  the dwell time and the design parameters of the best case found. A counterexample is
  returned as a spec document (``gpc_verify.inputs.spec`` format) that ``gpc-verify simulate``
  reproduces: it is re-simulated with the CLI's integrator settings before it is reported.

Claims (:data:`CLAIMS`)
-----------------------
``jx_le_jstar``            J_x(h) <= J*(h) (Theorem 1 / Theorem 2 form), every output time h.
``jx_le_jstar_corollary``  J_x(h) <= J*_cor(h) (Corollary 1 / 2 form), every output time h.
``v_nonincreasing``        V of eq. (10) never increases, switching instants included.
``vdot_nonpositive``       dV/dt <= 0 between switching instants (proof of Theorem 1).
``vdot_identity``          the expression for dV/dt after (13) equals dV/dt along the run.
``consensus``              disagreement at the horizon <= threshold * initial disagreement.
``weights_bounded``        the adaptive weights stay below a cap (the paper assumes bounds
                           ``gamma_ik``).

Every numeric verdict states its tolerance; every random thing takes a seed, recorded in the
result.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import math
import signal as _signal
import threading
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla

from gpc_verify.claims.registry import registry
from gpc_verify.core import solverlog
from gpc_verify.core.budget import current_budget
from gpc_verify.core.errors import (
    DesignError,
    SimulationBudgetExceeded,
    SimulationDiverged,
    SimulationError,
    SpecError,
)
from gpc_verify.core.verdict import Check, Verdict, jsonable, verdict_from_counts
from gpc_verify.design.methods import DESIGN_METHODS, Design
from gpc_verify.inputs.method import COROLLARY_METHODS, LIPSCHITZ_METHODS, RICCATI_METHODS
from gpc_verify.inputs.model import Agent, Edge, Nonlinearity, PairDims, Topology, laplacian
from gpc_verify.run.sim_result import SimResult
from gpc_verify.run.simulate import simulate


class _LazyModule:
    """A module imported on first attribute access: hypothesis (and the suite's strategies, which
    use it) are imported by the searches and the draws, not by ``import gpc_verify.search.falsify`` (the
    margins, claims and cases are also used by ``simulate`` and the ledger without a search)."""

    def __init__(self, name: str) -> None:
        self._name = name

    def __getattr__(self, attr: str) -> Any:
        return getattr(importlib.import_module(self._name), attr)


if TYPE_CHECKING:
    from hypothesis import Phase, settings
    from hypothesis import strategies as st

    from gpc_verify.search import strategies as gs
else:
    st = _LazyModule("hypothesis.strategies")
    gs = _LazyModule("gpc_verify.search.strategies")


def _composite(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``hypothesis.strategies.composite``, applied when the strategy is first asked for."""
    built: list[Callable[..., Any]] = []

    @functools.wraps(fn)
    def strategy(*args: Any, **kwargs: Any) -> Any:
        if not built:
            from hypothesis import strategies as hst

            built.append(hst.composite(fn))
        return built[0](*args, **kwargs)

    return strategy

__all__ = [
    "Case", "Evaluation", "Claim", "CLAIMS", "PropertyReport", "PROPERTIES", "FalsifyResult",
    "case_design", "case_from_spec", "run_case", "score", "evaluate", "run_property", "falsify",
    "write_spec", "OUTCOMES", "outcome_of", "search_verdict", "search_space",
    "expected_v_jumps", "consensus_monodromy_radius", "CONSENSUS_THRESHOLD", "WEIGHT_CAP", "min_lambda2",
]

#: Relative tolerance of the J_x <= J* margins (the accumulators are ODE states integrated
#: with rtol 1e-9; a relative violation below 1e-6 is not counted).
J_TOL = 1e-6
#: Relative tolerance of V's monotonicity (V is recomputed from the state; 1e-7 of V(0)).
V_TOL = 1e-7
#: Relative tolerance of the V-jump bookkeeping against the independent formula (of V(0)).
V_BOOKKEEPING_TOL = 1e-8
#: Relative tolerance of dV/dt <= 0 (of max |dV/dt| over the run).
VDOT_TOL = 1e-9
#: Relative tolerance of the identity "vdot_formula = vdot_actual" (of max |dV/dt|).
IDENTITY_TOL = 1e-8
#: Consensus: disagreement at the horizon must be <= CONSENSUS_THRESHOLD * initial.
CONSENSUS_THRESHOLD = 1e-2
#: Consensus: a run whose disagreement envelope over the last quarter of the horizon is
#: below NON_DECAY_RATIO times that over the quarter before is still decaying ("too short").
NON_DECAY_RATIO = 0.99
#: Weights: the cap of ``weights_bounded``.
WEIGHT_CAP = 1e6
#: Wall-clock limit of one simulation (stiff cases are abandoned, counted inconclusive).
SIM_TIME_LIMIT = 8.0
#: A run is "converged" (tails of the infinite-horizon integrals negligible) when its
#: disagreement at the horizon is below this fraction of the initial one.
CONVERGED_RATIO = 1e-4

_TINY = 1e-300


# ======================================================================================
# cases
# ======================================================================================


@dataclass
class Case(PairDims):
    """One complete scenario: agent, cost, design, switching topology, initial state, horizon.

    ``graphs`` are 0-based edge tuples; :meth:`spec_dict` writes them 1-based. ``method``
    is a design method of :mod:`gpc_verify.design.methods` (``theorem1 | theorem2 | corollary1 |
    corollary2 | given``); for ``given`` the gains ``K_u`` (and ``R``) are part of the case.
    ``design_factory`` (not serialized) replaces the design entirely -- used to check that
    the falsifier catches deliberately broken designs.
    """

    A: np.ndarray
    B: np.ndarray
    Q: np.ndarray
    method: str
    graphs: tuple[tuple[Edge, ...], ...]
    dwell: float
    signal: tuple[int, ...]
    x0: np.ndarray
    horizon: float
    gamma: float | None = None
    epsilon: float | None = None
    objective: str | None = None
    f: Nonlinearity | None = None
    K_u: np.ndarray | None = None
    R: np.ndarray | None = None
    title: str = ""
    note: str = ""
    reset: str = "one"
    design_factory: Callable[[Case], Design] | None = field(default=None, repr=False, compare=False)

    @property
    def n(self) -> int:
        return int(self.x0.shape[0])

    @property
    def mu(self) -> float:
        return 0.0 if self.f is None else float(self.f.lipschitz)

    def agent(self) -> Agent:
        return Agent(np.asarray(self.A, float), np.asarray(self.B, float), self.f)

    def topology(self) -> Topology:
        return Topology(self.n, tuple(tuple(g) for g in self.graphs), float(self.dwell),
                        tuple(int(s) for s in self.signal))

    def spec_dict(self) -> dict[str, Any]:
        """The case as a spec document (TOML-able, 1-based graph pairs; see gpc_verify.inputs.spec)."""
        agent: dict[str, Any] = {"A": _lists(self.A), "B": _lists(self.B)}
        if self.f is not None:
            agent["f"] = list(self.f.components)
            agent["lipschitz"] = float(self.f.lipschitz)
        design: dict[str, Any] = {"method": self.method}
        if self.gamma is not None:
            design["gamma"] = float(self.gamma)
        if self.epsilon is not None:
            design["epsilon"] = float(self.epsilon)
        if self.objective is not None:
            design["objective"] = self.objective
        if self.method == "given":
            if self.K_u is not None:
                design["K_u"] = _lists(self.K_u)
            if self.R is not None:
                design["R"] = _lists(self.R)
        doc: dict[str, Any] = {
            "title": self.title or "gpc_verify.search.falsify case",
            "agent": agent,
            "cost": {"Q": _lists(self.Q)},
            "design": design,
            "topology": {
                "graphs": [[[int(i) + 1, int(k) + 1] for i, k in g] for g in self.graphs],
                "dwell": float(self.dwell),
                "signal": [int(s) for s in self.signal],
            },
            "initial": {"x0": _lists(self.x0)},
            "simulation": {"horizon": float(self.horizon)},
        }
        if self.note:
            doc["notes"] = self.note
        if self.reset != "one":
            doc["protocol"] = {"reset": self.reset}
        return doc


def _lists(M: np.ndarray) -> list[list[float]]:
    return [[float(v) for v in row] for row in np.atleast_2d(np.asarray(M, float))]


def case_from_spec(spec: Any) -> Case:
    """A :class:`Case` from a validated :class:`gpc_verify.inputs.spec.Spec` that can be simulated
    (the inverse of :meth:`Case.spec_dict` for the design methods theorem1/2, corollary1/2)."""
    spec.require_simulation()
    ds, topo = spec.design, spec.topology
    return Case(np.asarray(spec.agent.A, float), np.asarray(spec.agent.B, float), np.asarray(spec.Q, float),
                ds.method, tuple(tuple(g) for g in topo.graphs), float(topo.dwell), tuple(topo.signal),
                np.asarray(spec.x0, float), float(spec.horizon), gamma=ds.gamma, epsilon=ds.epsilon,
                objective=ds.objective, f=spec.agent.f, K_u=ds.K_u, R=ds.R, title=spec.title,
                reset=getattr(spec, "reset", "one"))


# designs with the solver runs that made them, replayed on every reuse (gpc_verify.core.solverlog), so
# that a ledger obligation names the same solver runs whatever was designed before it in the process
_DESIGN_CACHE: dict[tuple, tuple[Design, solverlog.Trace]] = {}
_DESIGN_CACHE_MAX = 512


def _key(*arrays: Any) -> tuple:
    out: list[Any] = []
    for a in arrays:
        if isinstance(a, np.ndarray):
            out.append((a.shape, a.tobytes()))
        else:
            out.append(a)
    return tuple(out)


def case_design(case: Case) -> Design:
    """The design of a case (cached on the inputs that determine it).

    Raises
    ------
    DesignError, SpecError
        No design for these data (propagated from :mod:`gpc_verify.design.methods`).
    """
    if case.design_factory is not None:
        return case.design_factory(case)
    m = case.method
    fc = None if case.f is None else case.f.components
    key = _key(m, case.A, case.B, case.Q, case.gamma, case.epsilon, case.objective, fc, case.mu,
               case.K_u if case.K_u is not None else None, case.R if case.R is not None else None)

    def solve() -> Design:
        if m == "given":
            return _given_design(case)
        entry = DESIGN_METHODS.get(m)
        if entry is None or entry.solve is None:
            raise SpecError("design.method", f"unknown method {m!r}")
        return entry.solve(case.A, case.B, case.Q, gamma=case.gamma, epsilon=case.epsilon, mu=case.mu,
                           objective=case.objective)

    if key not in _DESIGN_CACHE and len(_DESIGN_CACHE) >= _DESIGN_CACHE_MAX:
        _DESIGN_CACHE.clear()
    return solverlog.cached(_DESIGN_CACHE, key, solve)


def _given_design(case: Case) -> Design:
    """Given gains used as they are (``K_w = K_u^T K_u``), with the caller's ``R``; the checks
    are the corollary hypotheses when ``epsilon`` is given, else Theorem 1's inequality."""
    from gpc_verify.design.methods import theorem1_lhs, xi_tilde

    if case.K_u is None or case.R is None or case.gamma is None:
        raise SpecError("design", "method 'given' in a falsification case needs K_u, R and gamma")
    K_u = np.asarray(case.K_u, float)
    R = np.asarray(case.R, float)
    g = float(case.gamma)
    checks: list[Check] = []
    lhs = theorem1_lhs(R, case.A, case.B, case.Q, g)
    lam = float(np.max(np.linalg.eigvalsh((lhs + lhs.T) / 2)))
    checks.append(Check("Theorem 1 inequality at R", lam, 1e-9, lam <= 1e-9 * max(1.0, np.abs(lhs).max())))
    checks.append(Check("K_u = B^T R", float(np.max(np.abs(K_u - case.B.T @ R))), 1e-12,
                        bool(np.max(np.abs(K_u - case.B.T @ R)) <= 1e-12 * max(1.0, np.abs(K_u).max()))))
    if case.epsilon is not None:
        eps = float(case.epsilon)
        Rt = np.linalg.inv(R)
        xi = float(np.max(np.linalg.eigvalsh(xi_tilde(Rt, case.A, case.B, case.Q, g))))
        checks.append(Check("Xi~ < 0 (Corollary 1)", xi, 0.0, xi < 0))
        rmin = float(np.min(np.linalg.eigvalsh(Rt - np.eye(case.d) / eps)))
        checks.append(Check("Rt >= I/epsilon", rmin, 0.0, rmin >= 0))
        lbb = float(np.max(np.linalg.eigvalsh(case.B @ case.B.T)))
        checks.append(Check("lambda_max(BB^T) <= 1", lbb, 1e-12, lbb <= 1 + 1e-12))
    return Design("given", g, case.epsilon, R, K_u, K_u.T @ K_u, checks, {"name": "given (falsify)"})


# ======================================================================================
# evaluation of one claim on one case
# ======================================================================================


class _Timeout(Exception):
    pass


@contextlib.contextmanager
def _time_limit(seconds: float | None) -> Iterator[None]:
    """Abort the block after ``seconds`` of wall clock (SIGALRM; main thread only, else no limit)."""
    if not seconds or threading.current_thread() is not threading.main_thread() or not hasattr(_signal, "SIGALRM"):
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise _Timeout()

    old = _signal.signal(_signal.SIGALRM, handler)
    _signal.setitimer(_signal.ITIMER_REAL, float(seconds))
    try:
        yield
    finally:
        _signal.setitimer(_signal.ITIMER_REAL, 0)
        _signal.signal(_signal.SIGALRM, old)


@dataclass
class Evaluation:
    """The outcome of one claim on one case.

    Attributes
    ----------
    margin : float
        Robustness (relative): ``>= 0`` holds, ``< -tolerance`` violates. ``nan`` when the run
        is out of scope or failed.
    status : str
        ``ok`` (evaluated), ``out_of_scope`` (the theorem's hypotheses are not certified:
        no design, or ``design.ok`` false), ``timeout``, ``nonfinite``, ``error``
        (integrator failure), ``too_short`` (consensus not decided within the horizon).
    conclusive : bool
        A negative margin is a counterexample only when conclusive.
    details : dict
    """

    margin: float
    status: str
    conclusive: bool
    details: dict[str, Any] = field(default_factory=dict)
    tolerance: float = 0.0

    @property
    def in_scope(self) -> bool:
        return self.status != "out_of_scope"

    @property
    def decided(self) -> bool:
        return self.status == "ok" and self.conclusive

    @property
    def violated(self) -> bool:
        return self.decided and self.margin < -self.tolerance


OUTCOMES = ("passed", "failed", "inconclusive", "skipped")
"""How one evaluation counts as evidence about its claim (:func:`outcome_of`)."""


def outcome_of(ev: Evaluation) -> str:
    """How one evaluation counts: ``skipped`` (outside the claim's hypotheses, e.g. no certified
    design), ``inconclusive`` (in scope but not decided: time-out, non-finite state, integrator
    failure, consensus not decided within the horizon), ``failed`` (decided, margin below
    ``-tolerance``: the run violates the claim) or ``passed``.

    :func:`run_property`, :func:`falsify` and the campaigns (:mod:`gpc_verify.search.campaign`) count
    their cases with this one function.
    """
    if not ev.in_scope:
        return "skipped"
    if not ev.decided:
        return "inconclusive"
    return "failed" if ev.margin < -ev.tolerance else "passed"


def search_verdict(counts: Mapping[str, int], confirmed: bool | None = None) -> Verdict:
    """The verdict word of a search's evidence: the one mapping used by :func:`falsify`,
    :func:`run_property` and the campaigns, so the same evidence gives the same word.

    Parameters
    ----------
    counts : mapping
        Outcome (:data:`OUTCOMES`, from :func:`outcome_of`) -> number of evaluations.
    confirmed : bool or None
        Whether the worst case was re-simulated with the command line's settings and still
        violates the claim: ``True`` (a confirmed counterexample), ``False`` (the re-run did
        not reproduce the violation), ``None`` (no confirmation run).

    Returns
    -------
    Verdict
        ``refuted`` for a confirmed counterexample or a failing case that no confirmation run
        contradicted; ``inconclusive`` when the only failures did not survive their
        confirmation, when no case was decided or when any in-scope case was undecided;
        ``holds`` otherwise (:func:`gpc_verify.core.verdict.verdict_from_counts`: the number of
        decided cases and the claim's tolerance are stated beside it).
    """
    failed = int(counts.get("failed", 0))
    if confirmed:
        return Verdict.REFUTED
    if failed and confirmed is False:
        return Verdict.INCONCLUSIVE
    return verdict_from_counts(int(counts.get("passed", 0)) + failed, failed, int(counts.get("inconclusive", 0)))


MarginFn = Callable[[Case, Design, SimResult], tuple[float, bool, dict[str, Any]]]


@dataclass(frozen=True)
class _MarginDef:
    """How a registry property is scored on a run (registered with :func:`falsifiable`).

    Attributes
    ----------
    tolerance : float
        A margin below ``-tolerance`` is a violation.
    methods : tuple of str
        Design methods the claim is made for.
    margin : callable
        ``margin(case, design, sim) -> (margin, conclusive, details)``.
    linear_only : bool
        The claim needs the linear agent (1) (e.g. the expression after (13)).
    needs_pair_weights : bool
        The margin reads every pair's weight (the simulator's per-pair mode).
    scope : callable or None
        Hypotheses of a repaired statement: ``scope(case)`` is None in scope, else the reason it is not.
    """

    tolerance: float
    methods: tuple[str, ...]
    margin: MarginFn
    linear_only: bool = False
    needs_pair_weights: bool = False
    scope: Callable[[Case], str | None] | None = None


@dataclass(frozen=True, kw_only=True)
class Claim(_MarginDef):
    """A claim of the paper with its robustness margin: the registry's statement (``name``,
    ``description``, ``location``) and the registered :class:`_MarginDef`."""

    name: str
    description: str
    location: str


def run_case(case: Case, *, samples_per_interval: int = 20, time_limit: float | None = SIM_TIME_LIMIT,
             linear_only: bool = False, pair_weights: bool = False) -> tuple[Design, SimResult] | Evaluation:
    """Design and simulate one case; an :class:`Evaluation` (with ``nan`` margin) when the case
    is out of scope or the run fails, else ``(design, sim)``. ``pair_weights`` as in
    :func:`gpc_verify.run.simulate.simulate` (the default is the CLI's)."""
    try:
        design = case_design(case)
    except (DesignError, SpecError, np.linalg.LinAlgError) as exc:
        return Evaluation(math.nan, "out_of_scope", False, {"reason": f"{type(exc).__name__}: {exc}"})
    if not design.ok:
        failed = [c.name for c in design.checks if not c.passed]
        return Evaluation(math.nan, "out_of_scope", False, {"reason": "design checks failed", "failed": failed})
    if linear_only and case.f is not None:
        return Evaluation(math.nan, "out_of_scope", False, {"reason": "claim is for the linear agent (1)"})
    max_rhs = current_budget()
    if max_rhs is not None:  # a deterministic budget replaces the wall clock (see gpc_verify.core.budget)
        time_limit = None
    try:
        with _time_limit(time_limit), np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            sim = simulate(case.agent(), case.Q, design, case.topology(), case.x0, case.horizon,
                           samples_per_interval=samples_per_interval, reset=case.reset,
                           pair_weights=pair_weights, max_rhs=max_rhs)
    except _Timeout:
        return Evaluation(math.nan, "timeout", False, {"time_limit": time_limit})
    except SimulationBudgetExceeded as exc:
        return Evaluation(math.nan, "timeout", False, {"max_rhs": max_rhs, "reason": str(exc)})
    except SimulationDiverged as exc:
        return Evaluation(math.nan, "nonfinite", False, {"reason": str(exc)})
    except (SimulationError, FloatingPointError, ValueError) as exc:
        return Evaluation(math.nan, "error", False, {"reason": f"{type(exc).__name__}: {exc}"})
    if not (np.all(np.isfinite(sim.e)) and np.all(np.isfinite(sim.J_x)) and np.all(np.isfinite(sim.w_tracked))):
        return Evaluation(math.nan, "nonfinite", False, {"reason": "non-finite trajectory"})
    return design, sim


def score(claim: Claim | str, case: Case, design: Design, sim: SimResult) -> Evaluation:
    """The claim's margin on an already simulated case."""
    cl = CLAIMS[claim] if isinstance(claim, str) else claim
    m, conclusive, det = cl.margin(case, design, sim)
    if not math.isfinite(m):
        return Evaluation(math.nan, "nonfinite", False, det, cl.tolerance)
    too_short = bool(det.get("too_short"))
    status = "too_short" if (too_short and not conclusive) else "ok"
    det.setdefault("design", {"method": design.method, "gamma": design.gamma, "epsilon": design.epsilon})
    return Evaluation(float(m), status, bool(conclusive), det, cl.tolerance)


def evaluate(claim: Claim | str, case: Case, *, samples_per_interval: int = 20,
             time_limit: float | None = SIM_TIME_LIMIT) -> Evaluation:
    """Design, simulate and compute the claim's margin on one case.

    ``samples_per_interval=20`` and the simulator's default tolerances are those of
    ``gpc-verify simulate``, so an evaluation with the defaults is what the CLI reproduces.
    """
    cl = CLAIMS[claim] if isinstance(claim, str) else claim
    if cl.scope is not None:
        why = cl.scope(case)
        if why is not None:
            return Evaluation(math.nan, "out_of_scope", False, {"reason": why}, cl.tolerance)
    r = run_case(case, samples_per_interval=samples_per_interval, time_limit=time_limit,
                 linear_only=cl.linear_only)
    if isinstance(r, Evaluation):
        r.tolerance = cl.tolerance
        return r
    return score(cl, case, *r)


# ------------------------------------------------------------------------------ margins


def _converged(sim: SimResult) -> float:
    d0 = float(sim.disagreement[0])
    return float(sim.disagreement[-1]) / max(d0, _TINY)


def _m_j(which: str) -> MarginFn:
    def margin(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
        Js = sim.J_star if which == "theorem" else sim.J_star_corollary
        if Js is None:
            return math.nan, False, {"reason": f"J* ({which} form) unavailable for this design"}
        Jx = sim.J_x
        # per-time relative margin 1 - J_x(h)/J*(h): J*(h) >= J*(0) > 0 when the agents start apart
        scale = np.maximum(np.abs(Js), _TINY)
        diff = (Js - Jx) / scale
        k = int(np.argmin(diff))
        ratio = _converged(sim)
        final = float(diff[-1])
        det = {
            "t_worst": float(sim.t[k]), "J_x_worst": float(Jx[k]), "J_star_worst": float(Js[k]),
            "J_x_final": float(Jx[-1]), "J_star_final": float(Js[-1]), "final_margin": final,
            "disagreement_ratio_final": ratio, "converged": ratio <= CONVERGED_RATIO,
            # the paper's statement is about h -> infinity: a violation at the horizon of a
            # converged run (tails negligible) refutes it, a violation at some finite h refutes
            # the finite-horizon form J_x(h) <= J*(h)
            "paper_form_refuted": bool(final < -J_TOL and ratio <= CONVERGED_RATIO),
        }
        return float(diff[k]), True, det
    return margin


def expected_v_jumps(case: Case, design: Design, sim: SimResult) -> list[dict[str, float]]:
    """Independent bookkeeping of V (eq. (10)) across each switching instant ``t_m``.

    ``V1`` is continuous. ``V2 = sum_{edges of G_sigma} (w - 1)^2`` loses the removed edges'
    terms. The reset ``w = 1`` of every newly added edge raises ``V3 = (2 gamma / N)
    sum_pairs (gamma_p - w_p)`` by ``(2 gamma / N)(w_old - 1)``. So
    ``Delta V = -sum_removed (w - 1)^2 + (2 gamma / N) sum_added (w_old - 1)``.
    """
    if sim.V is None or design.gamma is None:
        return []
    out = []
    ivs = case.topology().intervals(case.horizon)
    # the last sample of each interval: the state just before the next switch
    last = [int(np.flatnonzero(sim.interval == m)[-1]) for m in range(len(ivs))]
    g = float(design.gamma)
    for m in range(1, len(ivs)):
        gp, gn = set(case.graphs[ivs[m - 1][2]]), set(case.graphs[ivs[m][2]])
        j = last[m - 1]
        removed = float(np.sum((sim.edge_weights(sorted(gp - gn))[j] - 1.0) ** 2))
        added = float(np.sum(sim.edge_weights(sorted(gn - gp))[j] - 1.0))
        out.append({"t": float(ivs[m][0]), "delta": float(-removed + 2.0 * g / case.n * added),
                    "removed_term": float(removed), "reset_term": float(2.0 * g / case.n * added)})
    return out


def _m_v_nonincreasing(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    if sim.V is None:
        return math.nan, False, {"reason": "V unavailable (needs R, gamma and pair weights)"}
    V = sim.V
    scale = max(float(V[0]), _TINY)
    dV = np.diff(V)
    k = int(np.argmax(dV))
    jumps = [j["after"] - j["before"] for j in sim.V_jumps]
    det = {
        "largest_increase": float(dV[k]), "t_largest_increase": float(sim.t[k + 1]),
        "at_switching_instant": bool(sim.t[k + 1] == sim.t[k]),
        "max_increase_between_switches": sim.max_increase_between_switches,
        "max_jump": float(max(jumps)) if jumps else None,
        "increasing_jumps": int(sum(j > V_TOL * scale for j in jumps)), "switching_instants": len(jumps),
        "V0": float(V[0]),
    }
    return -float(dV[k]) / scale, True, det


def _m_vdot_nonpositive(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    if sim.vdot_actual is None:
        return math.nan, False, {"reason": "dV/dt unavailable"}
    v = sim.vdot_actual
    scale = max(float(np.max(np.abs(v))), _TINY)
    k = int(np.argmax(v))
    return -float(v[k]) / scale, True, {"max_vdot": float(v[k]), "t": float(sim.t[k]), "scale": scale}


def _m_vdot_identity(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    if sim.vdot_actual is None or sim.vdot_formula is None:
        return math.nan, False, {"reason": "vdot_formula needs the linear agent and R"}
    a, f = sim.vdot_actual, sim.vdot_formula
    scale = max(float(np.max(np.abs(a))), _TINY)
    err = np.abs(a - f)
    k = int(np.argmax(err))
    return -float(err[k]) / scale, True, {"max_abs_error": float(err[k]), "t": float(sim.t[k]), "scale": scale}


def consensus_monodromy_radius(case: Case, design: Design) -> float | None:
    """Spectral radius of the linearization at consensus of the period map, when it exists.

    Applies to the linear agent (1) with a periodic signal in which consecutive graphs
    (cyclically) share no edge: then every switch resets *every* current weight to 1, the
    state of the period map is the disagreement alone, and near consensus the weights stay
    ``1 + O(|e|^2)``. The map's linearization is
    ``M = prod_m expm((I_N (x) A - L_{sigma_m,0} (x) B K_u) T_d)`` on the disagreement
    subspace. A radius ``> 1`` makes consensus an unstable fixed point: only initial states on
    its stable manifold (a null set) can reach consensus. Returns None when it does not apply.
    """
    if case.f is not None or case.reset != "one":
        return None
    sig = list(case.signal)
    if len(sig) < 2:
        return None
    for m in range(len(sig)):
        a, b = sig[m - 1], sig[m]
        if set(case.graphs[a]) & set(case.graphs[b]):
            return None
    N, d = case.n, case.d
    BK = case.B @ design.K_u
    # orthonormal basis of the disagreement subspace (orthogonal to 1_N)
    U = sla.null_space(np.ones((1, N)))
    P = np.kron(U, np.eye(d))
    M = np.eye((N - 1) * d)
    for s in sig:
        L = laplacian(N, case.graphs[s])
        Acl = np.kron(np.eye(N), case.A) - np.kron(L, BK)
        M = (P.T @ sla.expm(Acl * case.dwell) @ P) @ M
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def _m_consensus(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    d0 = max(float(sim.disagreement[0]), _TINY)
    ratio = float(sim.disagreement[-1]) / d0
    T = float(sim.t[-1])
    w2 = sim.disagreement[sim.t >= 0.75 * T]
    w1 = sim.disagreement[(sim.t >= 0.5 * T) & (sim.t < 0.75 * T)]
    trend = float(np.max(w2) / max(float(np.max(w1)), _TINY)) if w1.size and w2.size else 0.0
    rho = consensus_monodromy_radius(case, design)
    margin = CONSENSUS_THRESHOLD - ratio
    non_decaying = trend >= NON_DECAY_RATIO
    certified = rho is not None and rho > 1.0 + 1e-9
    conclusive = margin >= 0 or non_decaying or certified
    det = {
        "disagreement_ratio_final": ratio, "envelope_trend": trend, "threshold": CONSENSUS_THRESHOLD,
        "monodromy_radius": rho, "linearization_unstable": certified, "non_decaying": non_decaying,
        "too_short": bool(margin < 0 and not conclusive), "max_weight": sim.max_weight,
    }
    return margin, conclusive, det


def _m_weights(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    mw = sim.max_weight
    return 1.0 - mw / WEIGHT_CAP, True, {"max_weight": mw, "cap": WEIGHT_CAP}


_THM = tuple(m.value for m in RICCATI_METHODS)
_COR = tuple(m.value for m in COROLLARY_METHODS)
_ALL = _THM + _COR

# ------------------------------------------------------------------ repaired statements
# Claims of the suite's repaired statements (gpc_verify.proofs.xi.repairs), attacked with the same
# search machinery as the paper's claims. Their hypotheses are ``scope`` functions: a case
# outside them is out of scope, never a counterexample.


def min_lambda2(case: Case) -> float:
    """``min_sigma lambda_2(L_{sigma,0})`` over the graphs the signal visits (algebraic connectivity)."""
    used = sorted(set(int(s) for s in case.signal))
    return float(min(np.linalg.eigvalsh(laplacian(case.n, case.graphs[g]))[1] for g in used))


def _scope_keep(case: Case) -> str | None:
    return None if case.reset == "keep" else f"the repair is for reset = 'keep' (case has {case.reset!r})"


def _scope_hold(case: Case) -> str | None:
    return None if case.reset == "hold" else f"the repair is for reset = 'hold' (case has {case.reset!r})"


def _scope_small_gamma(case: Case) -> str | None:
    try:
        des = case_design(case)
    except (DesignError, SpecError, np.linalg.LinAlgError) as exc:
        return f"no design: {type(exc).__name__}: {exc}"
    if des.gamma is None:
        return "design has no gamma"
    lam = min_lambda2(case)
    if not float(des.gamma) <= 2.0 * lam:
        return f"gamma = {float(des.gamma):.6g} > 2 min lambda_2 = {2.0 * lam:.6g}"
    return None


def _m_jx_le_jx0(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    if sim.J_star_x0 is None:
        return math.nan, False, {"reason": "J*_x(0) needs R"}
    J0 = max(float(sim.J_star_x0), _TINY)
    diff = (J0 - sim.J_x) / J0
    k = int(np.argmin(diff))
    return float(diff[k]), True, {"J_x_worst": float(sim.J_x[k]), "J_star_x0": J0, "t_worst": float(sim.t[k]),
                                  "disagreement_ratio_final": _converged(sim)}


def _m_j_cor_repaired(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    if sim.J_star_xt is None or design.epsilon is None:
        return math.nan, False, {"reason": "needs epsilon, gamma and R"}
    eps = float(design.epsilon)
    Js = eps * float(np.sum(sim.e[0] ** 2)) + sim.J_star_xt
    scale = np.maximum(np.abs(Js), _TINY)
    diff = (Js - sim.J_x) / scale
    k = int(np.argmin(diff))
    return float(diff[k]), True, {"t_worst": float(sim.t[k]), "J_x_worst": float(sim.J_x[k]),
                                  "J_star_repaired_worst": float(Js[k]), "final_margin": float(diff[-1])}


_TEXT_VALUES = {"consensus_threshold": CONSENSUS_THRESHOLD, "non_decay_ratio": NON_DECAY_RATIO,
                "weight_cap": WEIGHT_CAP}
"""Values the registry's property texts name as ``${...}`` placeholders."""


_MARGINS: dict[str, _MarginDef] = {}


def falsifiable(name: str, tolerance: float, methods: Sequence[str], *, linear_only: bool = False,
                needs_pair_weights: bool = False,
                scope: Callable[[Case], str | None] | None = None) -> Callable[[MarginFn], MarginFn]:
    """Register ``margin(case, design, sim)`` as the robustness margin of the registry property ``name``.

    The property's statement and location come from the claim registry; a registered margin
    makes it a falsifier claim (``falsify --list``).
    """

    def deco(fn: MarginFn) -> MarginFn:
        _MARGINS[name] = _MarginDef(float(tolerance), tuple(methods), fn, linear_only, needs_pair_weights, scope)
        return fn

    return deco


class _ClaimTable(Mapping[str, Claim]):
    """The falsifier's claims: registry properties that are falsifiable and have a margin.

    A live view, so that a property added to the registry with a registered margin shows up
    without editing this module.
    """

    def _names(self) -> list[str]:
        props = registry().properties
        return [n for n, p in props.items() if p.falsifiable and n in _MARGINS]

    def __getitem__(self, name: str) -> Claim:
        if name not in self._names():
            raise KeyError(name)
        p, m = registry().properties[name], _MARGINS[name]
        return Claim(m.tolerance, m.methods, m.margin, m.linear_only, m.needs_pair_weights, m.scope,
                     name=name, description=p.describe(**_TEXT_VALUES), location=p.location)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())


falsifiable("jx_le_jstar", J_TOL, _THM)(_m_j("theorem"))
falsifiable("jx_le_jstar_corollary", J_TOL, _COR)(_m_j("corollary"))
falsifiable("v_nonincreasing", V_TOL, _ALL, needs_pair_weights=True)(_m_v_nonincreasing)
falsifiable("vdot_nonpositive", VDOT_TOL, _ALL)(_m_vdot_nonpositive)
falsifiable("vdot_identity", IDENTITY_TOL, ("theorem1", "corollary1"), linear_only=True)(_m_vdot_identity)
falsifiable("consensus", 0.0, _ALL)(_m_consensus)
falsifiable("weights_bounded", 0.0, _ALL)(_m_weights)

falsifiable("consensus_keep", 0.0, _ALL, scope=_scope_keep)(_m_consensus)
falsifiable("consensus_hold", 0.0, _ALL, scope=_scope_hold)(_m_consensus)
falsifiable("consensus_small_gamma", 0.0, _ALL, scope=_scope_small_gamma)(_m_consensus)
falsifiable("jx_le_jx0_small_gamma", J_TOL, _ALL, scope=_scope_small_gamma)(_m_jx_le_jx0)
falsifiable("jx_le_jstar_corollary_repaired", J_TOL, _COR)(_m_j_cor_repaired)

CLAIMS: Mapping[str, Claim] = _ClaimTable()
"""Name -> falsifier claim (statement and location from the claim registry)."""


# ======================================================================================
# search spaces (hypothesis strategies of cases)
# ======================================================================================

_SIM_KINDS = ("controllable", "uncontrollable_stable", "unstable", "marginal", "multi_input")


@_composite
def generic_cases(draw: st.DrawFn, methods: Sequence[str] = ("theorem1",), min_n: int = 2, max_n: int = 4,
                  max_d: int = 2, min_graphs: int = 1, max_graphs: int = 3, horizon: float = 3.0,
                  kinds: Sequence[str] = _SIM_KINDS, fast: bool | None = None,
                  objectives: Sequence[str | None] = (None,)) -> Case:
    """Random cases of the paper's family (small N and d, short horizons)."""
    method = draw(st.sampled_from(tuple(methods)))
    cor = method in _COR
    lip = method in LIPSCHITZ_METHODS
    s = draw(gs.systems(max_d=max_d, max_p=2, kinds=kinds, bb_norm_le_one=cor))
    Q = draw(gs.spd_matrices(s.d, max_cond=10.0))
    f = draw(gs.lipschitz_nonlinearities(s.d, max_coef=0.5)) if lip else None
    gamma = None if cor else draw(gs.gammas(0.2, 20.0))
    eps = draw(gs.epsilons(0.5, 20.0)) if cor else None
    obj = draw(st.sampled_from(tuple(objectives))) if cor else None
    topo = draw(gs.topologies(min_n=min_n, max_n=max_n, min_graphs=min_graphs, max_graphs=max_graphs,
                              fast=fast, max_intervals=6))
    x0 = draw(gs.initial_states(topo.n, s.d, bound=2.0))
    return Case(s.A, s.B, Q, method, topo.graphs, topo.dwell, topo.signal, x0, float(horizon),
                gamma=gamma, epsilon=eps, objective=obj, f=f, title=f"{method} {s.kind}")


@_composite
def switching_cases(draw: st.DrawFn, methods: Sequence[str] = ("theorem1",), horizon_intervals: int = 6) -> Case:
    """Cases aimed at V across switching instants: two or three graphs, often edge-disjoint
    spanning trees (every switch resets every current weight), large gamma."""
    method = draw(st.sampled_from(tuple(methods)))
    n = draw(st.integers(3, 5))
    graphs: tuple[tuple[Edge, ...], ...]
    if n >= 4 and draw(st.booleans()):
        graphs = draw(gs.edge_disjoint_spanning_trees(n=n))
    else:
        graphs = draw(gs.graph_sets(n=n, min_size=2, max_size=3))
        if len(graphs) < 2:  # graph_sets gave up finding a distinct second graph
            path = tuple((i, i + 1) for i in range(n - 1))
            star = tuple((0, k) for k in range(1, n))
            graphs = (graphs[0], path if graphs[0] != path else star)
    s = draw(gs.systems(max_d=2, max_p=1, kinds=("controllable", "unstable", "marginal")))
    Q = draw(gs.spd_matrices(s.d, max_cond=10.0))
    gamma = draw(st.sampled_from((10.0, 5.0, 20.0, 50.0, 2.0)))
    dwell = draw(st.sampled_from((0.5, 0.2, 1.0, 0.1)))
    sig = tuple(range(len(graphs)))
    x0 = draw(gs.initial_states(n, s.d, bound=3.0))
    return Case(s.A, s.B, Q, method, tuple(graphs), dwell, sig, x0, dwell * horizon_intervals,
                gamma=gamma, title="switching: V across resets")


@_composite
def consensus_cases(draw: st.DrawFn, horizon: float = 20.0) -> Case:
    """Cases aimed at consensus failure: edge-disjoint spanning trees switched periodically
    (every switch resets every weight to 1), fast switching, unstable A, large gamma, small Q."""
    n = draw(st.integers(4, 5))
    graphs = draw(gs.edge_disjoint_spanning_trees(n=n))
    d = draw(st.sampled_from((1, 1, 2)))
    if d == 1:
        a = draw(st.sampled_from((1.0, 0.5, 2.0, 1.5)))
        A, B = np.array([[a]]), np.array([[1.0]])
    else:
        s = draw(gs.systems(kind="unstable", min_d=2, max_d=2, max_p=1, bound=2.0))
        A, B = s.A, s.B
    q = draw(st.sampled_from((0.05, 0.01, 0.1, 0.02, 0.5)))
    Q = q * np.eye(A.shape[0])
    gamma = draw(st.sampled_from((5.0, 10.0, 20.0, 2.0, 50.0)))
    dwell = draw(st.sampled_from((0.2, 0.1, 0.3, 0.5)))
    x0 = draw(gs.initial_states(n, A.shape[0], bound=2.0))
    return Case(A, B, Q, "theorem1", tuple(graphs), dwell, (0, 1), x0, horizon, gamma=gamma,
                title="consensus under resets (edge-disjoint spanning trees)")


@_composite
def corollary_cases(draw: st.DrawFn, horizon: float = 40.0) -> Case:
    """Cases aimed at ``J_x <= J*_cor``: the bound replaces ``||B^T R xt||^2`` by
    ``eps^2 ||B^T xt||^2``, which fails when the disagreement lives along directions nearly
    orthogonal to B that R couples to B. Two agents (one edge), d = 2, unit-norm B, an unstable
    mode whose eigenvector is nearly orthogonal to B, small Q, small epsilon."""
    th = draw(st.sampled_from((0.0, 0.25, 0.5, 0.75, 1.0))) * math.pi / 2
    B = np.array([[math.sin(th)], [math.cos(th)]])
    lam_u = draw(st.sampled_from((0.5, 0.25, 1.0)))
    lam_s = draw(st.sampled_from((-1.0, -2.0, -0.5)))
    off = draw(st.sampled_from((0.1, 0.2, 0.05, -0.1)))
    c = draw(st.sampled_from((0.5, 1.0, -0.5, 2.0)))
    # unstable eigenvector B_perp + off B (nearly orthogonal to B), stable eigenvector B_perp + c B;
    # in modal coordinates B = (-1, 1) / (c - off): both modes are controllable
    bp = np.array([math.cos(th), -math.sin(th)])
    V = np.column_stack([bp + off * B[:, 0], bp + c * B[:, 0]])
    A = V @ np.diag([lam_u, lam_s]) @ np.linalg.inv(V)
    A = np.round(A, 6)
    q1 = draw(st.sampled_from((0.01, 0.05, 0.1)))
    q2 = draw(st.sampled_from((0.05, 0.01, 0.1)))
    Q = np.diag([q1, q2])
    eps = draw(st.sampled_from((0.2, 0.1, 0.5, 1.0)))
    obj = None  # the trace objectives drive gamma to GAMMA_MAX (very stiff runs)
    ang = draw(st.sampled_from((0.0, 0.5, 1.0, 1.5, 2.0, 2.5)))
    x = np.array([math.cos(ang), math.sin(ang)])
    x0 = np.vstack([x, -x])
    return Case(A, B, Q, "corollary1", (((0, 1),),), horizon, (0,), x0, horizon, epsilon=eps, objective=obj,
                title="Corollary 1 bound with B^T R xt large, B^T xt small")


def _small_gamma(c: Case, u: float) -> Case:
    return replace(c, gamma=float(u * 2.0 * min_lambda2(c)), title="consensus, gamma <= 2 min lambda_2")


def search_space(claim: str) -> st.SearchStrategy[Case]:
    """The cases a search attacks ``claim`` on: :func:`falsify` and a campaign of the claim
    (:mod:`gpc_verify.search.campaign`) draw from this one space, aimed at where the claim fails (for
    ``consensus``: edge-disjoint spanning trees switched periodically, so every switch resets
    every weight). :data:`PROPERTIES` keeps the ledger's own count spaces."""
    return _space(claim)


def _space(claim: str) -> st.SearchStrategy[Case]:
    if claim == "consensus":
        return consensus_cases()
    if claim in ("consensus_keep", "consensus_hold"):
        rule = claim.split("_")[1]
        return st.one_of(consensus_cases(), generic_cases(methods=_ALL, horizon=10.0, max_n=4)).map(
            lambda c: replace(c, reset=rule))
    if claim in ("consensus_small_gamma", "jx_le_jx0_small_gamma"):
        resets = st.sampled_from(("one", "keep"))
        return st.tuples(consensus_cases(), st.sampled_from((1.0, 0.99, 0.9, 0.5, 0.2)), resets).map(
            lambda t: replace(_small_gamma(t[0], t[1]), reset=t[2]))
    if claim == "jx_le_jstar_corollary_repaired":
        return st.one_of(corollary_cases(), generic_cases(methods=_COR, horizon=5.0))
    if claim == "jx_le_jstar_corollary":
        return st.one_of(corollary_cases(), generic_cases(methods=_COR, horizon=5.0))
    if claim == "v_nonincreasing":
        return switching_cases()
    if claim == "jx_le_jstar":
        return st.one_of(generic_cases(methods=("theorem1", "theorem1", "theorem2"), horizon=4.0),
                        corollary_cases(horizon=10.0).map(
            lambda c: replace(c, method="theorem1", gamma=5.0, epsilon=None, objective=None)))
    if claim == "vdot_identity":
        return generic_cases(methods=("theorem1", "corollary1"), horizon=2.0)
    return generic_cases(methods=_ALL, horizon=3.0)


# ======================================================================================
# properties (counts for the tests and the ledger)
# ======================================================================================


@dataclass
class PropertyReport:
    """Counts of one property over ``cases`` evaluated runs.

    ``cases = passed + failed`` are the decided, in-scope runs; ``inconclusive`` counts runs
    that were in scope but could not be decided (timeout, non-finite, integrator failure,
    consensus not decided within the horizon); ``skipped`` counts generated cases outside the
    theorem's hypotheses (no design, or a design check failed). ``worst_margin`` is the
    smallest margin seen; ``counterexample`` the spec of the worst failing case.
    """

    name: str
    cases: int
    passed: int
    failed: int
    worst_margin: float
    counterexample: dict[str, Any] | None
    inconclusive: int = 0
    skipped: int = 0
    seed: int = 0
    description: str = ""
    location: str = ""
    tolerance: float = 0.0
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def verdict(self) -> Verdict:
        """``refuted`` on any failure, ``inconclusive`` on no decided case or any undecided one,
        else ``holds`` (:func:`search_verdict`)."""
        return search_verdict({"passed": self.cases - self.failed, "failed": self.failed,
                               "inconclusive": self.inconclusive})

    def to_json(self) -> dict[str, Any]:
        return jsonable({
            "name": self.name, "cases": self.cases, "passed": self.passed, "failed": self.failed,
            "inconclusive": self.inconclusive, "skipped": self.skipped, "worst_margin": self.worst_margin,
            "verdict": self.verdict.value, "seed": self.seed, "description": self.description,
            "location": self.location, "tolerance": self.tolerance, "counterexample": self.counterexample,
            "details": self.details,
        })


@dataclass(frozen=True)
class PropertyDef:
    name: str
    claim: str | None
    description: str
    location: str
    space: Callable[[], st.SearchStrategy[Case]]
    evaluator: Callable[[Case], Evaluation] | None = None
    samples_per_interval: int = 8
    tolerance: float = 0.0


def _hyp_settings(n: int, phases: Sequence[Phase] | None = None) -> settings:
    # no database, hypothesis' default profile; runs are wrapped in reproducible.controlled()
    from hypothesis import Phase

    from gpc_verify.search.reproducible import settings_for

    return settings_for(n, (Phase.generate,) if phases is None else phases)


def _eval_v_jumps(case: Case) -> Evaluation:
    """V across switching instants: the suite's bookkeeping (SimResult.V_jumps) against the
    independent formula of :func:`expected_v_jumps`, and the suite's verdict on the claim
    ``v_nonincreasing`` against the sign of those jumps; the details count the increases."""
    r = run_case(case, samples_per_interval=4)
    if isinstance(r, Evaluation):
        return r
    design, sim = r
    ev = score("v_nonincreasing", case, design, sim)
    if ev.status != "ok" or sim.V is None:
        return ev
    exp = expected_v_jumps(case, design, sim)
    got = [j["after"] - j["before"] for j in sim.V_jumps]
    scale = max(float(sim.V[0]), _TINY)
    if len(exp) != len(got):
        err = math.inf
    else:
        err = max((abs(a - b["delta"]) for a, b in zip(got, exp)), default=0.0) / scale
    inc = sum(1 for b in exp if b["delta"] > V_TOL * scale)
    between = sim.max_increase_between_switches
    expected_refuted = inc > 0 or (between is not None and between > V_TOL * scale)
    verdict_ok = ev.violated == expected_refuted
    margin = -err if verdict_ok else -1.0
    det = {"bookkeeping_error": err, "increasing_jumps_expected": inc, "switching_instants": len(exp),
           "claim_margin": ev.margin, "claim_refuted_on_run": ev.violated,
           "verdict_consistent": bool(verdict_ok), "max_expected_jump": max((b["delta"] for b in exp), default=None)}
    return Evaluation(margin, "ok", True, det, V_BOOKKEEPING_TOL)


_EXAMPLE1: dict[str, tuple[tuple[Any, Design], solverlog.Trace]] = {}


def _example1_published() -> tuple[Any, Design]:
    """Example 1 with the published gains and its audited design (computed once per process; the
    audit's solver runs are replayed on every use, :mod:`gpc_verify.core.solverlog`)."""
    def make() -> tuple[Any, Design]:
        from gpc_verify.design.methods import design_for_spec
        from gpc_verify.inputs.spec import load_spec

        spec = load_spec("example:example1_published")
        return spec, design_for_spec(spec)
    return solverlog.cached(_EXAMPLE1, "example1_published", make)


@_composite
def published_gain_cases(draw: st.DrawFn, horizon: float = 20.0) -> Case:
    """Example 1's system and initial states with random connected switching sets on six
    agents (Section V: "randomly switch ... with switching interval 0.5 s")."""
    spec, design = _example1_published()
    graphs = draw(gs.graph_sets(n=6, min_size=1, max_size=4))
    dwell = 0.5
    m = int(math.ceil(horizon / dwell))
    sig = tuple(draw(st.lists(st.integers(0, len(graphs) - 1), min_size=m, max_size=m)))
    c = Case(spec.agent.A, spec.agent.B, spec.Q, "given", tuple(graphs), dwell, sig, spec.x0, horizon,
             gamma=design.gamma, K_u=design.K_u, R=design.R,
             title="Example 1, published gains (audit certificate R), random switching set")
    return replace(c, design_factory=lambda _c: _example1_published()[1])


def _eval_published(case: Case) -> Evaluation:
    r = run_case(case, samples_per_interval=4)
    if isinstance(r, Evaluation):
        return r
    a = score("jx_le_jstar", case, *r)
    b = score("consensus", case, *r)
    for ev in (a, b):
        if ev.status != "ok" or not ev.conclusive:
            return ev
    # shift the J margin by its tolerance so that both margins are violated below 0
    return Evaluation(min(a.margin + J_TOL, b.margin), "ok", True,
                      {"jx_le_jstar": a.details, "consensus": b.details,
                       "jx_margin": a.margin, "consensus_margin": b.margin}, 0.0)


def _eval_consensus_extending(case: Case) -> Evaluation:
    """Consensus with the horizon doubled (up to 4x) while the run is too short to decide."""
    ev = evaluate("consensus", case, samples_per_interval=4)
    h = case.horizon
    while ev.status == "too_short" and h < 4 * case.horizon:
        h *= 2
        ev = evaluate("consensus", replace(case, horizon=h), samples_per_interval=4)
        ev.details["horizon_used"] = h
    return ev


def _prop(name: str, space: Callable[[], st.SearchStrategy[Case]], **kw: Any) -> PropertyDef:
    """A property whose statement and location come from the registry's ``[property.<name>]``."""
    p = registry().property_of(name)
    claim = name if p.falsifiable else None
    return PropertyDef(name, claim, p.describe(**_TEXT_VALUES), p.location, space, **kw)


PROPERTIES: dict[str, PropertyDef] = {p.name: p for p in (
    _prop("vdot_identity", lambda: generic_cases(methods=("theorem1", "corollary1"), horizon=2.0)),
    _prop("vdot_nonpositive", lambda: generic_cases(methods=_ALL, horizon=2.0)),
    _prop("v_jumps_bookkeeping", lambda: switching_cases(horizon_intervals=4), evaluator=_eval_v_jumps,
          tolerance=V_BOOKKEEPING_TOL),
    _prop("v_nonincreasing", lambda: switching_cases(horizon_intervals=4), samples_per_interval=4),
    _prop("jx_le_jstar", lambda: generic_cases(methods=_THM, horizon=4.0)),
    _prop("jx_le_jstar_corollary", lambda: generic_cases(methods=_COR, horizon=4.0)),
    _prop("consensus", lambda: generic_cases(methods=("theorem1",), horizon=10.0, max_n=4),
          evaluator=_eval_consensus_extending),
    _prop("weights_bounded", lambda: generic_cases(methods=_THM, horizon=4.0)),
    _prop("published_gains", lambda: published_gain_cases(), evaluator=_eval_published),
)}


def run_property(name: str, n_cases: int, seed: int) -> PropertyReport:
    """Run one property of :data:`PROPERTIES` on ``n_cases`` generated cases.

    Cases come from hypothesis (generation phase only, seeded with ``seed``, no example
    database), so the same ``(name, n_cases, seed)`` gives the same report. Every generated
    case is counted exactly once, as passed, failed, inconclusive or skipped.

    Raises
    ------
    KeyError
        Unknown property name.
    """
    if name not in PROPERTIES:
        raise KeyError(f"unknown property {name!r}; known: {sorted(PROPERTIES)}")
    p = PROPERTIES[name]
    claim = CLAIMS[p.claim] if p.claim else None
    tol = claim.tolerance if claim else p.tolerance
    counts = {"passed": 0, "failed": 0, "inconclusive": 0, "skipped": 0}
    worst: dict[str, Any] = {"margin": math.inf, "case": None, "eval": None, "fail_case": None, "fail_margin": math.inf}
    extra: dict[str, Any] = {"statuses": {}}

    def one(case: Case) -> None:
        if p.evaluator:
            ev = p.evaluator(case)
        elif p.claim is not None:
            ev = evaluate(p.claim, case, samples_per_interval=p.samples_per_interval)
        else:
            raise ValueError(f"property {name!r} has neither an evaluator nor a claim")
        extra["statuses"][ev.status] = extra["statuses"].get(ev.status, 0) + 1
        kind = outcome_of(ev)
        counts[kind] += 1
        if kind in ("skipped", "inconclusive"):
            return
        if ev.margin < worst["margin"]:
            worst.update(margin=ev.margin, case=case, eval=ev)
        if kind == "failed" and ev.margin < worst["fail_margin"]:
            worst.update(fail_case=case, fail_margin=ev.margin, fail_eval=ev)
        if name == "v_jumps_bookkeeping":
            extra["runs_with_increasing_jump"] = extra.get("runs_with_increasing_jump", 0) + int(
                ev.details["increasing_jumps_expected"] > 0)
            mj = ev.details.get("max_expected_jump")
            if mj is not None:
                extra["max_expected_jump"] = max(extra.get("max_expected_jump", -math.inf), mj)

    from hypothesis import given
    from hypothesis import seed as hypothesis_seed

    @_hyp_settings(n_cases)
    @hypothesis_seed(seed)
    @given(p.space())
    def run(case: Case) -> None:
        one(case)

    from gpc_verify.search.reproducible import controlled

    with controlled():
        run()
    cex = None
    if worst["fail_case"] is not None:
        cex = worst["fail_case"].spec_dict()
        cex["notes"] = (f"property {name}: margin {worst['fail_margin']:.6g} (tolerance {tol:g}); "
                        f"found by run_property(seed={seed})")
        extra["counterexample_details"] = jsonable(worst["fail_eval"].details)
    if worst["eval"] is not None:
        extra["worst_details"] = jsonable(worst["eval"].details)
    return PropertyReport(name, counts["passed"] + counts["failed"], counts["passed"], counts["failed"],
                          float(worst["margin"]) if math.isfinite(worst["margin"]) else math.nan, cex,
                          inconclusive=counts["inconclusive"], skipped=counts["skipped"], seed=seed,
                          description=p.description, location=p.location, tolerance=tol, details=extra)


# ======================================================================================
# targeted falsification
# ======================================================================================


@dataclass
class FalsifyResult:
    """Outcome of :func:`falsify`.

    ``best_margin`` is the smallest decided margin found (``nan`` if no case was decided);
    ``refuted`` means it is below ``-tolerance``, conclusive, and confirmed by re-simulating
    the written spec with the CLI's settings; then ``counterexample_spec`` reproduces it.
    ``counts`` tallies the search's evaluations by :func:`outcome_of` and ``confirmed`` says
    how the worst case's re-simulation came out (``None``: not re-simulated); :attr:`verdict`
    maps both to the verdict word by :func:`search_verdict`, as a campaign does.
    """

    claim: str
    best_margin: float
    evaluations: int
    counterexample_spec: dict[str, Any] | None
    seed: int
    method: str
    refuted: bool = False
    tolerance: float = 0.0
    details: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(OUTCOMES, 0))
    confirmed: bool | None = None

    @property
    def verdict(self) -> Verdict:
        """The verdict word of the search's evidence (:func:`search_verdict`)."""
        return search_verdict(self.counts, True if self.refuted else self.confirmed)

    def to_json(self) -> dict[str, Any]:
        return jsonable({"claim": self.claim, "best_margin": self.best_margin, "evaluations": self.evaluations,
                         "refuted": self.refuted, "verdict": self.verdict.value, "counts": dict(self.counts),
                         "tolerance": self.tolerance, "seed": self.seed,
                         "method": self.method, "counterexample_spec": self.counterexample_spec,
                         "details": self.details, "path": None if self.path is None else str(self.path)})


class _Budget(Exception):
    pass


def _params(case: Case, claim: str) -> tuple[list[tuple[float, float]], np.ndarray, list[bool],
                                                  Callable[[np.ndarray], Case]]:
    """Continuous/integer parametrization of a case for the optimizer: initial states, design
    parameter (log gamma or log epsilon), dwell time and switching sequence (when there are
    several graphs), and -- for the corollary claim -- the entries of A."""
    N, d = case.n, case.d
    bounds: list[tuple[float, float]] = []
    x: list[float] = []
    integ: list[bool] = []

    def add(lo: float, hi: float, v: float, is_int: bool = False) -> None:
        bounds.append((lo, hi))
        x.append(float(min(max(v, lo), hi)))
        integ.append(is_int)

    for v in case.x0.ravel():
        add(-3.0, 3.0, v)
    if case.method in _THM or (case.method == "given" and case.epsilon is None):
        add(-1.0, math.log10(50.0), math.log10(case.gamma or 1.0))
    elif case.method in _COR:
        add(-1.0, math.log10(20.0), math.log10(case.epsilon or 1.0))
    multi = len(case.graphs) >= 2
    L = min(max(2, len(case.signal)), 6) if multi else 0
    if multi:
        add(0.05, 1.0, case.dwell)
        sig = list(case.signal) + [case.signal[-1]] * max(0, L - len(case.signal))
        for s in sig[:L]:
            add(0.0, float(len(case.graphs) - 1), float(s), True)
    tune_A = claim == "jx_le_jstar_corollary"
    if tune_A:
        for v in case.A.ravel():
            add(-3.0, 3.0, v)
    nx0 = N * d

    def build(theta: np.ndarray) -> Case:
        x0 = np.array(theta[:nx0], float).reshape(N, d)
        j = nx0
        kw: dict[str, Any] = {"x0": x0}
        if case.method in _THM or (case.method == "given" and case.epsilon is None):
            kw["gamma"] = float(10 ** theta[j])
            j += 1
        elif case.method in _COR:
            kw["epsilon"] = float(10 ** theta[j])
            j += 1
        if multi:
            dwell = float(theta[j])
            j += 1
            sig = tuple(int(round(v)) for v in theta[j:j + L])
            j += L
            kw["dwell"] = dwell
            kw["signal"] = sig
            if claim == "v_nonincreasing":  # a few switches suffice; keep runs short
                kw["horizon"] = dwell * max(4, L + 1)
        if tune_A:
            kw["A"] = np.array(theta[j:j + d * d], float).reshape(d, d)
            j += d * d
        return replace(case, **kw)

    return bounds, np.array(x), integ, build


def _round_case(case: Case) -> Case:
    """Readable numbers: x0 to 3 decimals, gamma/epsilon/dwell to 4 significant digits, A to 4 decimals."""

    def sig4(v: float) -> float:
        return float(f"{v:.4g}")

    def opt_sig4(v: float | None) -> float | None:
        return None if v is None else sig4(v)

    return replace(case, x0=np.round(case.x0, 3), gamma=opt_sig4(case.gamma), epsilon=opt_sig4(case.epsilon),
                   dwell=sig4(case.dwell), horizon=sig4(case.horizon), A=np.round(case.A, 4))


def write_spec(doc: dict[str, Any], path: Path, *, force: bool = True) -> Path:
    """Write a spec document as TOML (``gpc_verify.inputs.spec.dump_spec``), after checking that the
    spec parser accepts it; whole or not at all (a rename), never through a symbolic link, over
    an existing regular file only with ``force`` (the command line checks first). When the
    destination cannot be written the counterexample is printed on stderr before the error
    (:class:`gpc_verify.core.outputs.OutputError`), so that a long search is not lost."""
    import sys

    from gpc_verify.core.outputs import OutputError, write_atomic
    from gpc_verify.inputs.spec import dump_spec, parse_spec

    path = Path(path)
    parse_spec(doc)
    text = dump_spec(doc)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return write_atomic(path, text, "--out", force=force)
    except (OSError, OutputError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        sys.stderr.write(f"the counterexample could not be written to {path} ({reason}); here it is:\n{text}")
        raise OutputError(f"--out: cannot write {path}: {reason} (the counterexample is printed above)") from None


def falsify(claim: str, budget: int = 60, seed: int = 0, out: Path | None = None, *,
            space: st.SearchStrategy[Case] | None = None,
            design_factory: Callable[[Case], Design] | None = None,
            optimizer: bool = True, samples_per_interval: int = 6,
            time_limit: float | None = SIM_TIME_LIMIT) -> FalsifyResult:
    """Search for a counterexample to ``claim`` with at most ``budget`` simulations.

    Phase 1 (about 60 % of the budget): hypothesis generation + targeting on the claim's
    search space, ``target(-margin)``. Phase 2 (the rest): seeded
    :func:`scipy.optimize.differential_evolution` over the initial states, the design
    parameter, the dwell time and the switching sequence of the best case (and A for the
    corollary claim). The best case is then rounded to readable numbers, re-simulated with
    the CLI's settings (``samples_per_interval=20``, default tolerances) and, when still
    violating, written to ``out`` as a spec.

    Parameters
    ----------
    claim : str
        A key of :data:`CLAIMS`.
    budget : int
        Maximum number of simulations in the search (confirmation runs excluded).
    seed : int
        Seeds hypothesis and the optimizer (recorded in the result).
    out : Path, optional
        Where to write the counterexample spec (only when refuted).
    space : SearchStrategy[Case], optional
        Replace the claim's search space.
    design_factory : callable, optional
        ``case -> Design`` replacing the design (to check that broken designs are caught).
    """
    if claim not in CLAIMS:
        raise KeyError(f"unknown claim {claim!r}; known: {sorted(CLAIMS)}")
    cl = CLAIMS[claim]
    budget = max(1, int(budget))
    strat = space if space is not None else _space(claim)
    if design_factory is not None:
        strat = strat.map(lambda c: replace(c, design_factory=design_factory))
    state: dict[str, Any] = {"n": 0, "tries": 0, "best": None, "best_margin": math.inf,
                              "best_eval": None, "found_by": None,
                             "statuses": {}, "paper_best": None, "phases": {},
                             "counts": dict.fromkeys(OUTCOMES, 0)}

    def run_eval(case: Case, phase: str) -> Evaluation:
        state["tries"] += 1
        ev = evaluate(cl, case, samples_per_interval=samples_per_interval, time_limit=time_limit)
        if ev.status != "out_of_scope":
            state["n"] += 1  # the budget counts simulations; out-of-scope cases cost no simulation
        state["statuses"][ev.status] = state["statuses"].get(ev.status, 0) + 1
        state["counts"][outcome_of(ev)] += 1
        state["phases"][phase] = state["phases"].get(phase, 0) + 1
        if ev.status in ("ok", "too_short") and math.isfinite(ev.margin):
            # rank decided cases first, undecided negative margins after them
            key = ev.margin if ev.decided else max(ev.margin, -cl.tolerance)
            if key < state["best_margin"] or state["best"] is None:
                state.update(best=case, best_margin=key, best_eval=ev, found_by=phase)
            if ev.decided and ev.details.get("paper_form_refuted"):
                fm = float(ev.details["final_margin"])
                if state["paper_best"] is None or fm < state["paper_best"][0]:
                    state["paper_best"] = (fm, case, ev, phase)
        return ev

    n_h = budget if not optimizer else max(1, int(math.ceil(0.6 * budget)))

    from hypothesis import Phase, given, target
    from hypothesis import seed as hypothesis_seed

    @_hyp_settings(3 * n_h, phases=(Phase.generate, Phase.target))
    @hypothesis_seed(seed)
    @given(strat)
    def search(case: Case) -> None:
        if state["n"] >= n_h:
            return
        ev = run_eval(case, "hypothesis.target")
        if ev.status in ("ok", "too_short") and math.isfinite(ev.margin):
            target(float(np.clip(-ev.margin, -1e12, 1e12)), label=f"-margin[{claim}]")

    from gpc_verify.search.reproducible import controlled

    with controlled():
        search()

    remaining = budget - state["n"]
    base = state["best"]
    if optimizer and remaining > 0 and base is not None:
        from scipy.optimize import differential_evolution

        bounds, x_init, integ, build = _params(base, claim)
        dim = len(bounds)
        if remaining >= dim + 1:
            popsize = 1
            maxiter = max(0, remaining // (popsize * dim) - 1)
            limit = state["n"] + remaining

            tries_limit = state["tries"] + 3 * remaining

            def objective(theta: np.ndarray) -> float:
                if state["n"] >= limit or state["tries"] >= tries_limit:
                    raise _Budget()
                try:
                    c = build(np.asarray(theta, float))
                except (SpecError, ValueError):
                    return 1e6
                ev = run_eval(c, "differential_evolution")
                if ev.status in ("ok", "too_short") and math.isfinite(ev.margin):
                    return float(ev.margin)
                return 1e6

            try:
                differential_evolution(objective, bounds, x0=x_init, seed=seed, popsize=popsize,
                                       maxiter=maxiter, polish=False, tol=0.0, init="latinhypercube",
                                       integrality=np.array(integ), updating="immediate")
            except _Budget:
                pass

    evaluations = state["n"]
    best_eval: Evaluation | None = state["best_eval"]
    details: dict[str, Any] = {"statuses": state["statuses"], "found_by": state["found_by"], "tries": state["tries"],
                               "budget": budget, "search_samples_per_interval": samples_per_interval,
                               "evaluations_by_method": dict(state["phases"])}
    # the methods that actually evaluated a case (differential evolution needs a decided case
    # and more remaining budget than its dimension; at small budgets it never runs)
    ran = "+".join(m for m in ("hypothesis.target", "differential_evolution") if state["phases"].get(m)) or "none"
    if best_eval is None:
        return FalsifyResult(claim, math.nan, evaluations, None, seed, ran,
                             False, cl.tolerance, {**details, "reason": "no case in scope was decided"},
                             counts=state["counts"])
    best_case: Case = state["best"]
    details["search_margin"] = best_eval.margin
    details["search_details"] = jsonable(best_eval.details)
    if state["paper_best"] is not None:
        # prefer a violation of the paper's own (infinite-horizon) statement: a converged run
        # whose final J_x exceeds the final bound
        _, best_case, best_eval, state["found_by"] = state["paper_best"]
        details["preferred"] = "a converged run violating the bound at the horizon (the paper's h -> infinity form)"
    refuted = False
    reproduced: bool | None = None  # how the confirmation run came out (None: none was needed)
    spec = None
    path = None
    final_margin = best_eval.margin
    if best_eval.margin < -cl.tolerance:
        # confirm with readable numbers and the CLI's settings; the consensus claim also at 2x horizon
        confirmed = None
        for cand in (_round_case(best_case), best_case):
            ev = evaluate(cl, cand, samples_per_interval=20, time_limit=None)
            if ev.violated:
                confirmed = (cand, ev)
                break
        if confirmed is not None and claim.startswith("consensus"):
            cand, ev = confirmed
            ev2 = evaluate(cl, replace(cand, horizon=2 * cand.horizon), samples_per_interval=20, time_limit=None)
            details["confirmation_2x_horizon"] = {"margin": ev2.margin, "status": ev2.status,
                                                  **jsonable(ev2.details)}
            if not ev2.violated:
                confirmed = None
        if confirmed is not None:
            cand, ev = confirmed
            refuted = True
            final_margin = ev.margin
            details["confirmed_details"] = jsonable(ev.details)
            spec = cand.spec_dict()
            spec["title"] = f"Counterexample to claim '{claim}' ({cl.location})"
            spec["refutes"] = [claim]  # `gpc-verify simulate` decides the claim again on its own run
            spec["notes"] = (f"{cl.description}\nmargin {ev.margin:.6g} < -{cl.tolerance:g} (relative); found by "
                             f"gpc_verify.search.falsify (seed {seed}, {state['found_by']}). Reproduce: "
                             f"gpc-verify simulate THIS_FILE")
            if cand.design_factory is not None:
                spec["notes"] += ("\nThe design was supplied in code (design_factory); the spec records its "
                                  "gains as method 'given', which `simulate` re-audits.")
                des = case_design(cand)
                spec["design"] = {"method": "given", "gamma": float(des.gamma) if des.gamma else 1.0,
                                  "K_u": _lists(des.K_u), "K_w": _lists(des.K_w)}
                if des.R is not None:
                    spec["design"]["R"] = _lists(des.R)
            if out is not None:
                path = write_spec(spec, Path(out))
        else:
            details["not_confirmed"] = "the violation did not survive re-simulation with the CLI's settings"
        reproduced = refuted
    return FalsifyResult(claim, float(final_margin), evaluations, spec, seed,
                         f"{ran} (best by {state['found_by']})",
                         refuted, cl.tolerance, details, path, counts=state["counts"], confirmed=reproduced)
