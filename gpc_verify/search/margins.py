"""Robustness margins of the paper's claims (the S-TaLiRo / Breach idea) and the evaluation of one
claim on one case.

A margin is a number that is ``>= 0`` when the claim holds on the run and negative when the run
violates it, so that a negative margin beyond the claim's tolerance is a counterexample. Margins are
relative (divided by a stated scale) so that one tolerance serves every system.

Claims (:data:`CLAIMS`, registered with :func:`falsifiable`)
-----------------------------------------------------------
``jx_le_jstar``            J_x(h) <= J*(h) (Theorem 1 / Theorem 2 form), every output time h.
``jx_le_jstar_corollary``  J_x(h) <= J*_cor(h) (Corollary 1 / 2 form), every output time h.
``v_nonincreasing``        V of eq. (10) never increases, switching instants included.
``vdot_nonpositive``       dV/dt <= 0 between switching instants (proof of Theorem 1).
``vdot_identity``          the expression for dV/dt after (13) equals dV/dt along the run.
``consensus``              disagreement at the horizon <= threshold * initial disagreement.
``weights_bounded``        the adaptive weights stay below a cap (the paper assumes bounds
                           ``gamma_ik``).

and the claims of the suite's repaired statements (``consensus_keep`` ..., with ``scope``
hypotheses). :func:`run_case` designs and simulates a case, :func:`score` computes a claim's margin
on the run, :func:`evaluate` does both; :func:`outcome_of` and :func:`search_verdict` are the one
way every search counts its evaluations and words its verdict.
"""

from __future__ import annotations

import contextlib
import math
import signal as _signal
import threading
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
import scipy.linalg as sla

from gpc_verify.claims.registry import registry
from gpc_verify.core.budget import current_budget
from gpc_verify.core.errors import (
    DesignError,
    SimulationBudgetExceeded,
    SimulationDiverged,
    SimulationError,
    SpecError,
)
from gpc_verify.core.tolerances import (
    CONSENSUS_THRESHOLD,
    CONVERGED_RATIO,
    IDENTITY_TOL,
    J_TOL,
    NON_DECAY_RATIO,
    SIM_TIME_LIMIT,
    TINY,
    V_TOL,
    VDOT_TOL,
    WEIGHT_CAP,
)
from gpc_verify.core.verdict import Verdict, verdict_from_counts
from gpc_verify.design.methods import Design
from gpc_verify.inputs.method import Method
from gpc_verify.inputs.model import laplacian
from gpc_verify.run.sim_result import SimResult
from gpc_verify.run.simulate import simulate
from gpc_verify.search.cases import (
    ALL_METHODS,
    COROLLARY_METHODS,
    THEOREM_METHODS,
    Case,
    case_design,
    min_lambda2,
)

__all__ = [
    "Evaluation", "Claim", "CLAIMS", "OUTCOMES", "MarginFn", "falsifiable", "run_case", "score", "evaluate",
    "outcome_of", "search_verdict", "expected_v_jumps", "consensus_monodromy_radius", "TEXT_VALUES",
]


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



class EvalStatus(StrEnum):
    """How one evaluation of a claim on a case ended (:attr:`Evaluation.status`). A member equals
    its value, so details, counts and JSON hold the plain words."""

    OK = "ok"                        # evaluated
    TOO_SHORT = "too_short"          # consensus not decided within the horizon
    OUT_OF_SCOPE = "out_of_scope"    # the theorem's hypotheses are not certified (no design, design.ok false)
    TIMEOUT = "timeout"              # past the work budget (or the wall-clock limit outside the ledger)
    NONFINITE = "nonfinite"          # a non-finite or divergent state
    ERROR = "error"                  # an integrator failure


@dataclass
class Evaluation:
    """The outcome of one claim on one case.

    Attributes
    ----------
    margin : float
        Robustness (relative): ``>= 0`` holds, ``< -tolerance`` violates. ``nan`` when the run
        is out of scope or failed.
    status : EvalStatus
        ``ok`` (evaluated), ``out_of_scope`` (the theorem's hypotheses are not certified:
        no design, or ``design.ok`` false), ``timeout``, ``nonfinite``, ``error``
        (integrator failure), ``too_short`` (consensus not decided within the horizon).
    conclusive : bool
        A negative margin is a counterexample only when conclusive.
    details : dict
    """

    margin: float
    status: EvalStatus
    conclusive: bool
    details: dict[str, Any] = field(default_factory=dict)
    tolerance: float = 0.0

    @property
    def in_scope(self) -> bool:
        return self.status != EvalStatus.OUT_OF_SCOPE

    @property
    def decided(self) -> bool:
        return self.status == EvalStatus.OK and self.conclusive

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

    :func:`gpc_verify.search.properties.run_property`, :func:`gpc_verify.search.falsify.falsify` and the
    campaigns (:mod:`gpc_verify.search.campaign`) count
    their cases with this one function.
    """
    if not ev.in_scope:
        return "skipped"
    if not ev.decided:
        return "inconclusive"
    return "failed" if ev.margin < -ev.tolerance else "passed"


def search_verdict(counts: Mapping[str, int], confirmed: bool | None = None) -> Verdict:
    """The verdict word of a search's evidence: the one mapping used by
    :func:`gpc_verify.search.falsify.falsify`, :func:`gpc_verify.search.properties.run_property` and the
    campaigns, so the same evidence gives the same word.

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
        return Evaluation(math.nan, EvalStatus.OUT_OF_SCOPE, False, {"reason": f"{type(exc).__name__}: {exc}"})
    if not design.ok:
        failed = [c.name for c in design.checks if not c.passed]
        return Evaluation(math.nan, EvalStatus.OUT_OF_SCOPE, False,
                          {"reason": "design checks failed", "failed": failed})
    if linear_only and case.f is not None:
        return Evaluation(math.nan, EvalStatus.OUT_OF_SCOPE, False, {"reason": "claim is for the linear agent (1)"})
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
        return Evaluation(math.nan, EvalStatus.TIMEOUT, False, {"time_limit": time_limit})
    except SimulationBudgetExceeded as exc:
        return Evaluation(math.nan, EvalStatus.TIMEOUT, False, {"max_rhs": max_rhs, "reason": str(exc)})
    except SimulationDiverged as exc:
        return Evaluation(math.nan, EvalStatus.NONFINITE, False, {"reason": str(exc)})
    except (SimulationError, FloatingPointError, ValueError) as exc:
        return Evaluation(math.nan, EvalStatus.ERROR, False, {"reason": f"{type(exc).__name__}: {exc}"})
    if not (np.all(np.isfinite(sim.e)) and np.all(np.isfinite(sim.J_x)) and np.all(np.isfinite(sim.w_tracked))):
        return Evaluation(math.nan, EvalStatus.NONFINITE, False, {"reason": "non-finite trajectory"})
    return design, sim


def score(claim: Claim | str, case: Case, design: Design, sim: SimResult) -> Evaluation:
    """The claim's margin on an already simulated case."""
    cl = CLAIMS[claim] if isinstance(claim, str) else claim
    m, conclusive, det = cl.margin(case, design, sim)
    if not math.isfinite(m):
        return Evaluation(math.nan, EvalStatus.NONFINITE, False, det, cl.tolerance)
    too_short = bool(det.get("too_short"))
    status = EvalStatus.TOO_SHORT if (too_short and not conclusive) else EvalStatus.OK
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
            return Evaluation(math.nan, EvalStatus.OUT_OF_SCOPE, False, {"reason": why}, cl.tolerance)
    r = run_case(case, samples_per_interval=samples_per_interval, time_limit=time_limit,
                 linear_only=cl.linear_only)
    if isinstance(r, Evaluation):
        r.tolerance = cl.tolerance
        return r
    return score(cl, case, *r)


# ------------------------------------------------------------------------------ margins


def _converged(sim: SimResult) -> float:
    d0 = float(sim.disagreement[0])
    return float(sim.disagreement[-1]) / max(d0, TINY)


def _m_j(which: str) -> MarginFn:
    def margin(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
        Js = sim.J_star if which == "theorem" else sim.J_star_corollary
        if Js is None:
            return math.nan, False, {"reason": f"J* ({which} form) unavailable for this design"}
        Jx = sim.J_x
        # per-time relative margin 1 - J_x(h)/J*(h): J*(h) >= J*(0) > 0 when the agents start apart
        scale = np.maximum(np.abs(Js), TINY)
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
    scale = max(float(V[0]), TINY)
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
    scale = max(float(np.max(np.abs(v))), TINY)
    k = int(np.argmax(v))
    return -float(v[k]) / scale, True, {"max_vdot": float(v[k]), "t": float(sim.t[k]), "scale": scale}


def _m_vdot_identity(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    if sim.vdot_actual is None or sim.vdot_formula is None:
        return math.nan, False, {"reason": "vdot_formula needs the linear agent and R"}
    a, f = sim.vdot_actual, sim.vdot_formula
    scale = max(float(np.max(np.abs(a))), TINY)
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
    d0 = max(float(sim.disagreement[0]), TINY)
    ratio = float(sim.disagreement[-1]) / d0
    T = float(sim.t[-1])
    w2 = sim.disagreement[sim.t >= 0.75 * T]
    w1 = sim.disagreement[(sim.t >= 0.5 * T) & (sim.t < 0.75 * T)]
    trend = float(np.max(w2) / max(float(np.max(w1)), TINY)) if w1.size and w2.size else 0.0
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


# ------------------------------------------------------------------ repaired statements
# Claims of the suite's repaired statements (gpc_verify.proofs.xi.repairs), attacked with the same
# search machinery as the paper's claims. Their hypotheses are ``scope`` functions: a case
# outside them is out of scope, never a counterexample.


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
    J0 = max(float(sim.J_star_x0), TINY)
    diff = (J0 - sim.J_x) / J0
    k = int(np.argmin(diff))
    return float(diff[k]), True, {"J_x_worst": float(sim.J_x[k]), "J_star_x0": J0, "t_worst": float(sim.t[k]),
                                  "disagreement_ratio_final": _converged(sim)}


def _m_j_cor_repaired(case: Case, design: Design, sim: SimResult) -> tuple[float, bool, dict[str, Any]]:
    if sim.J_star_xt is None or design.epsilon is None:
        return math.nan, False, {"reason": "needs epsilon, gamma and R"}
    eps = float(design.epsilon)
    Js = eps * float(np.sum(sim.e[0] ** 2)) + sim.J_star_xt
    scale = np.maximum(np.abs(Js), TINY)
    diff = (Js - sim.J_x) / scale
    k = int(np.argmin(diff))
    return float(diff[k]), True, {"t_worst": float(sim.t[k]), "J_x_worst": float(sim.J_x[k]),
                                  "J_star_repaired_worst": float(Js[k]), "final_margin": float(diff[-1])}


TEXT_VALUES = {"consensus_threshold": CONSENSUS_THRESHOLD, "non_decay_ratio": NON_DECAY_RATIO,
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
                     name=name, description=p.describe(**TEXT_VALUES), location=p.location)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())


falsifiable("jx_le_jstar", J_TOL, THEOREM_METHODS)(_m_j("theorem"))
falsifiable("jx_le_jstar_corollary", J_TOL, COROLLARY_METHODS)(_m_j("corollary"))
falsifiable("v_nonincreasing", V_TOL, ALL_METHODS, needs_pair_weights=True)(_m_v_nonincreasing)
falsifiable("vdot_nonpositive", VDOT_TOL, ALL_METHODS)(_m_vdot_nonpositive)
falsifiable("vdot_identity", IDENTITY_TOL, (Method.THEOREM1.value, Method.COROLLARY1.value),
            linear_only=True)(_m_vdot_identity)
falsifiable("consensus", 0.0, ALL_METHODS)(_m_consensus)
falsifiable("weights_bounded", 0.0, ALL_METHODS)(_m_weights)

falsifiable("consensus_keep", 0.0, ALL_METHODS, scope=_scope_keep)(_m_consensus)
falsifiable("consensus_hold", 0.0, ALL_METHODS, scope=_scope_hold)(_m_consensus)
falsifiable("consensus_small_gamma", 0.0, ALL_METHODS, scope=_scope_small_gamma)(_m_consensus)
falsifiable("jx_le_jx0_small_gamma", J_TOL, ALL_METHODS, scope=_scope_small_gamma)(_m_jx_le_jx0)
falsifiable("jx_le_jstar_corollary_repaired", J_TOL, COROLLARY_METHODS)(_m_j_cor_repaired)

CLAIMS: Mapping[str, Claim] = _ClaimTable()
"""Name -> falsifier claim (statement and location from the claim registry)."""
