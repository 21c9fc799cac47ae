"""Targeted search for a counterexample to one claim of Xi et al.

:func:`falsify` runs hypothesis with :func:`hypothesis.target` on ``-margin`` over the claim's search
space (:func:`gpc_verify.search.cases.search_space`), then :func:`scipy.optimize.differential_evolution`
(seeded, bounded number of evaluations) over the initial states, the switching sequence, the dwell
time and the design parameters of the best case found (:func:`_params`: the optimizer's encoding of a
case). A counterexample is rounded to readable numbers (:func:`round_case`), re-simulated with the
CLI's integrator settings and returned as a spec document (``gpc_verify.inputs.spec`` format,
:func:`write_spec`) that ``gpc-verify simulate`` reproduces. The margins and claims are those of
:mod:`gpc_verify.search.margins`; every random thing takes a seed, recorded in the result.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.core.tolerances import SIM_TIME_LIMIT
from gpc_verify.core.verdict import Verdict, jsonable
from gpc_verify.design.methods import Design
from gpc_verify.inputs.method import Method
from gpc_verify.search.cases import COROLLARY_METHODS, THEOREM_METHODS, Case, as_lists, case_design, search_space
from gpc_verify.search.margins import CLAIMS, OUTCOMES, EvalStatus, Evaluation, evaluate, outcome_of, search_verdict

if TYPE_CHECKING:
    from hypothesis import strategies as st

__all__ = ["FalsifyResult", "falsify", "write_spec", "round_case"]


@dataclass
class FalsifyResult:
    """Outcome of :func:`falsify`.

    ``best_margin`` is the smallest decided margin found (``nan`` if no case was decided);
    ``refuted`` means it is below ``-tolerance``, conclusive, and confirmed by re-simulating
    the written spec with the CLI's settings; then ``counterexample_spec`` reproduces it.
    ``counts`` tallies the search's evaluations by :func:`gpc_verify.search.margins.outcome_of` and ``confirmed`` says
    how the worst case's re-simulation came out (``None``: not re-simulated); :attr:`verdict`
    maps both to the verdict word by :func:`gpc_verify.search.margins.search_verdict`, as a campaign does.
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


@dataclass
class _SearchState:
    """What :func:`falsify` has seen so far: simulations spent (``n``; out-of-scope cases cost none),
    cases tried, the best case by margin (decided cases ranked first), the best violation of the
    paper's infinite-horizon form, and the tallies by status, outcome and search phase."""

    n: int = 0
    tries: int = 0
    best: Case | None = None
    best_margin: float = math.inf
    best_eval: Evaluation | None = None
    found_by: str | None = None
    paper_best: tuple[float, Case, Evaluation, str] | None = None
    statuses: dict[str, int] = field(default_factory=dict)
    phases: dict[str, int] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(OUTCOMES, 0))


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
    if case.method in THEOREM_METHODS or (case.method == Method.GIVEN.value and case.epsilon is None):
        add(-1.0, math.log10(50.0), math.log10(case.gamma or 1.0))
    elif case.method in COROLLARY_METHODS:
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
        if case.method in THEOREM_METHODS or (case.method == Method.GIVEN.value and case.epsilon is None):
            kw["gamma"] = float(10 ** theta[j])
            j += 1
        elif case.method in COROLLARY_METHODS:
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


def round_case(case: Case) -> Case:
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
        A key of :data:`gpc_verify.search.margins.CLAIMS`.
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
    strat = space if space is not None else search_space(claim)
    if design_factory is not None:
        strat = strat.map(lambda c: replace(c, design_factory=design_factory))
    state = _SearchState()

    def run_eval(case: Case, phase: str) -> Evaluation:
        state.tries += 1
        ev = evaluate(cl, case, samples_per_interval=samples_per_interval, time_limit=time_limit)
        if ev.status != EvalStatus.OUT_OF_SCOPE:
            state.n += 1  # the budget counts simulations; out-of-scope cases cost no simulation
        state.statuses[ev.status] = state.statuses.get(ev.status, 0) + 1
        state.counts[outcome_of(ev)] += 1
        state.phases[phase] = state.phases.get(phase, 0) + 1
        if ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) and math.isfinite(ev.margin):
            # rank decided cases first, undecided negative margins after them
            key = ev.margin if ev.decided else max(ev.margin, -cl.tolerance)
            if key < state.best_margin or state.best is None:
                state.best, state.best_margin, state.best_eval, state.found_by = case, key, ev, phase
            if ev.decided and ev.details.get("paper_form_refuted"):
                fm = float(ev.details["final_margin"])
                if state.paper_best is None or fm < state.paper_best[0]:
                    state.paper_best = (fm, case, ev, phase)
        return ev

    n_h = budget if not optimizer else max(1, int(math.ceil(0.6 * budget)))

    from hypothesis import Phase, given, target
    from hypothesis import seed as hypothesis_seed

    from gpc_verify.search.reproducible import controlled, settings_for

    @settings_for(3 * n_h, (Phase.generate, Phase.target))
    @hypothesis_seed(seed)
    @given(strat)
    def search(case: Case) -> None:
        if state.n >= n_h:
            return
        ev = run_eval(case, "hypothesis.target")
        if ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) and math.isfinite(ev.margin):
            target(float(np.clip(-ev.margin, -1e12, 1e12)), label=f"-margin[{claim}]")

    with controlled():
        search()

    remaining = budget - state.n
    base = state.best
    if optimizer and remaining > 0 and base is not None:
        from scipy.optimize import differential_evolution

        bounds, x_init, integ, build = _params(base, claim)
        dim = len(bounds)
        if remaining >= dim + 1:
            popsize = 1
            maxiter = max(0, remaining // (popsize * dim) - 1)
            limit = state.n + remaining

            tries_limit = state.tries + 3 * remaining

            def objective(theta: np.ndarray) -> float:
                if state.n >= limit or state.tries >= tries_limit:
                    raise _Budget()
                try:
                    c = build(np.asarray(theta, float))
                except (SpecError, ValueError):
                    return 1e6
                ev = run_eval(c, "differential_evolution")
                if ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) and math.isfinite(ev.margin):
                    return float(ev.margin)
                return 1e6

            try:
                differential_evolution(objective, bounds, x0=x_init, seed=seed, popsize=popsize,
                                       maxiter=maxiter, polish=False, tol=0.0, init="latinhypercube",
                                       integrality=np.array(integ), updating="immediate")
            except _Budget:
                pass

    evaluations = state.n
    best_eval = state.best_eval
    details: dict[str, Any] = {"statuses": state.statuses, "found_by": state.found_by, "tries": state.tries,
                               "budget": budget, "search_samples_per_interval": samples_per_interval,
                               "evaluations_by_method": dict(state.phases)}
    # the methods that actually evaluated a case (differential evolution needs a decided case
    # and more remaining budget than its dimension; at small budgets it never runs)
    ran = "+".join(m for m in ("hypothesis.target", "differential_evolution") if state.phases.get(m)) or "none"
    if best_eval is None:
        return FalsifyResult(claim, math.nan, evaluations, None, seed, ran,
                             False, cl.tolerance, {**details, "reason": "no case in scope was decided"},
                             counts=state.counts)
    best_case = state.best
    assert best_case is not None  # set together with best_eval
    details["search_margin"] = best_eval.margin
    details["search_details"] = jsonable(best_eval.details)
    if state.paper_best is not None:
        # prefer a violation of the paper's own (infinite-horizon) statement: a converged run
        # whose final J_x exceeds the final bound
        _, best_case, best_eval, state.found_by = state.paper_best
        details["preferred"] = "a converged run violating the bound at the horizon (the paper's h -> infinity form)"
    refuted = False
    reproduced: bool | None = None  # how the confirmation run came out (None: none was needed)
    spec = None
    path = None
    final_margin = best_eval.margin
    if best_eval.margin < -cl.tolerance:
        # confirm with readable numbers and the CLI's settings; the consensus claim also at 2x horizon
        confirmed = None
        for cand in (round_case(best_case), best_case):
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
                             f"gpc_verify.search.falsify (seed {seed}, {state.found_by}). Reproduce: "
                             f"gpc-verify simulate THIS_FILE")
            if cand.design_factory is not None:
                spec["notes"] += ("\nThe design was supplied in code (design_factory); the spec records its "
                                  "gains as method 'given', which `simulate` re-audits.")
                des = case_design(cand)
                # a design without a translation factor leaves gamma out: the audit of the given
                # gains then searches the smallest certified gamma (no invented value)
                spec["design"] = {"method": Method.GIVEN.value, "K_u": as_lists(des.K_u), "K_w": as_lists(des.K_w)}
                if des.gamma is not None:
                    spec["design"]["gamma"] = float(des.gamma)
                if des.R is not None:
                    spec["design"]["R"] = as_lists(des.R)
            if out is not None:
                path = write_spec(spec, Path(out))
        else:
            details["not_confirmed"] = "the violation did not survive re-simulation with the CLI's settings"
        reproduced = refuted
    return FalsifyResult(claim, float(final_margin), evaluations, spec, seed,
                         f"{ran} (best by {state.found_by})",
                         refuted, cl.tolerance, details, path, counts=state.counts, confirmed=reproduced)
