"""What the suite guarantees for a user's own system: ``gpc-verify check SPEC``.

One verdict per guarantee, for the spec's design, graphs, reset rule and initial state, from what
the suite knows about the paper (Xi et al., Theorems 1-2, Corollaries 1-2):

``hypotheses``
    The theorem's matrix condition for the designed gains (Theorem 1's Riccati inequality
    ``RA + A^T R - gamma R B B^T R + 2Q <= 0``, Theorem 2's, or the corollaries' LMIs), decided by
    the exact certificate of :mod:`gpc_verify.exact.design_certificate` (for Riccati-equation designs, the
    strict variant ``2Q -> 2(1 + delta) Q`` whose gain is within ``STRICT_GAIN_RTOL`` of the design's).
``consensus``
    ``lim (x_i - x_k) = 0`` under the spec's ``[protocol] reset`` rule. ``guaranteed`` only when a
    statement the suite proves covers the system: ``R.consensus-hold`` (reset ``hold``, Theorem 1's
    inequality, any gamma) or ``R1.small-gamma`` (reset ``one`` or ``keep``, Theorem 1's inequality
    and ``gamma <= 2 min_sigma lambda_2(L_sigma,0)`` over the spec's graphs). The paper's own
    consensus conclusions (``T1.consensus``, ``T2.consensus``, ``C1.statement``,
    ``C2.statement``) are refuted by the suite, so a system they alone cover is
    ``not-guaranteed``, with its boundary (:func:`gpc_verify.search.boundary.boundary`). ``violated``
    when the linearized period map at consensus has radius > 1 (every edge reset once per
    period) or the spec's simulation does not reach consensus.
``cost_bound``
    ``J_x(h) <= J*(h) = J*_x(0) + gamma int_0^h x^T (L_N (x) R B B^T R) x dt`` for every ``h`` and
    every switching signal: the suite's argument ``T1.repair`` / ``T2.repair`` (proved), which
    replaces the paper's (16). For the corollaries the paper's ``J*_cor`` and the corrected
    bound ``eps sum ||x~_i(0)||^2 + J*_x(t)(h)`` (``R-C1.Jstar`` / ``R-C2.Jstar``) are
    compared on the run.

Every ``not-guaranteed`` or ``violated`` verdict carries the smallest spec change the suite knows
that makes it ``guaranteed``, as a spec diff.

This module decides the guarantees (:func:`check_run`); :mod:`gpc_verify.report.check_result`
holds the ratings and their summaries, :mod:`gpc_verify.report.check_statements` the ledger's
verdicts of the repairs the consensus guarantee rests on.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from gpc_verify.core.errors import GpcError, SimulationDiverged, SpecError
from gpc_verify.core.tolerances import CHECK_BOUNDARY_RTOL, GAIN_MATCH_RTOL, PERIOD_MAP_RADIUS_TOL
from gpc_verify.inputs.method import RICCATI_METHODS, Method
from gpc_verify.report.check_result import GUARANTEED, NOT_GUARANTEED, VIOLATED, CheckResult, Guarantee
from gpc_verify.report.check_statements import StatementVerdict, statement_verdict

if TYPE_CHECKING:
    from gpc_verify.inputs.spec import Spec
    from gpc_verify.run.pipeline import SpecRun

__all__ = ["check_run", "check_spec"]

BOUNDARY_GRID = 15
MAX_PERIOD_MAP_DIM = 400
"""The period map is computed only when ``N d`` is at most this (its matrix exponentials are
``N d x N d``); above it the boundary is left to ``gpc-verify boundary``."""

#: the paper's consensus conclusion of each design method (all refuted by the suite)
PAPER_CONSENSUS: dict[str, str] = {Method.THEOREM1: "T1.consensus", Method.THEOREM2: "T2.consensus",
                                   Method.COROLLARY1: "C1.statement", Method.COROLLARY2: "C2.statement",
                                   Method.GIVEN: "T1.consensus"}
#: the suite's proved cost argument per method
COST_REPAIR: dict[str, str] = {Method.THEOREM1: "T1.repair", Method.COROLLARY1: "T1.repair", Method.GIVEN: "T1.repair",
               Method.THEOREM2: "T2.repair", Method.COROLLARY2: "T2.repair"}
COROLLARY_REPAIR: dict[str, str] = {Method.COROLLARY1: "R-C1.Jstar", Method.COROLLARY2: "R-C2.Jstar"}

_HOLD = ("R.consensus-hold: with reset = 'hold' (only current edges adapt; a removed edge holds its "
         "weight) and K_u = B^T R, K_w = R B B^T R from Theorem 1's Riccati inequality, consensus holds "
         "for every switching signal with dwell time over connected graphs, for every gamma > 0 "
         "(V_alpha = x^T(L_N (x) R)x + sum_{i<k}(w_ik - alpha)^2, alpha >= gamma / (2 min lambda_2))")
_SMALL = ("R1.small-gamma: if R satisfies Theorem 1's Riccati inequality and gamma <= 2 min_sigma "
          "lambda_2(L_sigma,0), then for every switching signal and reset rule 'one' or 'keep' "
          "W = x^T(L_N (x) R)x has W' <= -2x^T(L_N (x) Q)x: exponential consensus and J_x(h) <= J*_x(0)")
_LEDGER = ("the suite's ledger decides it {label} ({source}; re-decide: gpc-verify ledger --id {id}); the claim "
           "is the suite's repair, not the paper's statement")
_LEDGER_COST = ("the suite's ledger decides it proved (re-decide: gpc-verify ledger --id {id}); the claim is the "
                "suite's repair, not the paper's statement")


# --------------------------------------------------------------------------------------
# the checks
# --------------------------------------------------------------------------------------


def check_spec(spec: Spec, *, simulate: bool = True, boundary_tolerance: float = CHECK_BOUNDARY_RTOL) -> CheckResult:
    """The guarantees of a validated spec (see :func:`check_run`)."""
    from gpc_verify.run.pipeline import SpecRun

    return check_run(SpecRun(str(spec.source), "", spec), simulate=simulate, boundary_tolerance=boundary_tolerance)


def check_run(run: SpecRun, *, simulate: bool = True, boundary_tolerance: float = CHECK_BOUNDARY_RTOL,
              design: Any = None, sim: Any = None) -> CheckResult:
    """Decide ``hypotheses``, ``consensus`` and ``cost_bound`` for the spec of ``run``.

    Parameters
    ----------
    run : SpecRun
        The one pipeline of the spec (:mod:`gpc_verify.run.pipeline`): its design and, when
        ``simulate``, its simulation (the run ``gpc-verify simulate`` makes) are used.
    simulate : bool
        Also simulate the spec (evidence for ``violated`` and the values of ``J_x``, ``J*``); without
        it only the period map, the exact certificate and the proved statements decide.
    boundary_tolerance : float
        Relative width of the boundary's bracket (:func:`gpc_verify.search.boundary.boundary`).
    design, sim : optional
        The design and simulation of this spec when the caller already has them (``simulate``
        passes its own run, so that its verdicts are those of the run it prints).

    Raises
    ------
    SpecError
        Bad input (the field is named).
    DesignError
        No design exists for the spec.
    """
    spec = run.spec
    design = run.design if design is None else design
    hyp, cert_summary = _hypotheses(spec, design)
    sim_error = None
    if sim is not None:
        simulate = True
    elif simulate and spec.can_simulate:
        try:
            sim = run.simulation
        except SimulationDiverged as exc:
            sim_error = str(exc)
    bres, bnote = _boundary(spec, design, boundary_tolerance)
    cons = _consensus(spec, design, hyp, sim, sim_error, bres, bnote)
    cost = _cost(spec, design, hyp, sim, cons)
    guarantees = [hyp, cons, cost]
    if design.method in COROLLARY_REPAIR:
        guarantees.append(_corollary_paper_bound(spec, design, hyp, sim))
    design_json = {"method": design.method, "gamma": design.gamma, "epsilon": design.epsilon, "mu": design.mu,
                   "K_u": design.K_u, "K_w": design.K_w, "R": design.R, "reset": getattr(spec, "reset", "one"),
                   "checks_passed": design.ok, "certificate": cert_summary}
    notes = []
    if not simulate:
        notes.append("no simulation was run (--no-simulate): violations are decided by the period map only")
    elif not spec.can_simulate:
        notes.append("the spec has no [topology], [initial] or [simulation]: nothing was simulated")
    return CheckResult(str(spec.source), spec.title, design_json, guarantees,
                       None if bres is None else _boundary_json(bres, bnote), notes)


def _hypotheses(spec: Any, design: Any) -> tuple[Guarantee, dict[str, Any]]:
    from gpc_verify.exact.design_certificate import certify_spec_design

    failed = [c for c in design.checks if not c.passed]
    tol_only = [{"check": c.name, "value": c.value, "tolerance": c.tolerance, "detail": c.detail}
                for c in design.checks if c.passed and "within tolerance only" in c.detail]
    try:
        _, summary = certify_spec_design(spec, design)
    except GpcError as exc:
        summary = {"status": "inconclusive", "claims": [], "reason": str(exc)}
    thm = {Method.THEOREM1: "Theorem 1's Riccati inequality RA + A^T R - gamma R B B^T R + 2Q <= 0",
           Method.THEOREM2: "Theorem 2's Riccati inequality (with the Lipschitz terms of (25)-(26))",
           Method.COROLLARY1: "Corollary 1's LMI Xi~ < 0 with Rt >= I/eps",
           Method.COROLLARY2: "Corollary 2's LMI Xi^ < 0 with Pt >= I/eps",
           Method.GIVEN: "Theorem 1's Riccati inequality for the audit's certificate R with B^T R = K_u"}[design.method]
    evidence: dict[str, Any] = {"condition": thm,
                                "numeric checks": f"{len(design.checks) - len(failed)} of {len(design.checks)} pass"}
    variant = summary.get("variant") or {}
    if failed:
        evidence["failed checks"] = [{"check": c.name, "value": c.value, "tolerance": c.tolerance} for c in failed]
        g = Guarantee("hypotheses", VIOLATED, f"a-posteriori checks of the design fail: {thm} is not met",
                      evidence, None, None, f"{len(failed)} design check(s) fail")
        return g, summary
    if tol_only:
        riccati = design.method in RICCATI_METHODS
        evidence["within tolerance only"] = [
            {"check": t["check"], "meaning": (
                "the design's R solves the Riccati equation, so the theorem's inequality is tight (= 0) and "
                "its floating-point value is round-off on either side of 0; the inequality holds exactly for "
                "the exact stabilizing solution, and the exact certificate proves the strict variant whose gain "
                "is within the stated distance of the design's" if riccati else
                "the floating-point value of the inequality fails by round-off; the exact certificate (when "
                "proved) is for the rounded point, whose gain is within the stated distance of the design's")}
            for t in tol_only]
    if summary.get("status") == "proved":
        if variant.get("strict_variant"):
            basis = (f"exact certificate of the strict variant ({variant['strict_variant']}); certified gain "
                     f"{variant.get('gain_distance_relative', float('nan')):.2e} (relative) from the design's")
            head = f"exact certificate (strict variant, delta = {variant.get('delta', 0):g})"
        else:
            basis = f"exact certificate ({variant.get('variables', summary.get('kind', ''))})"
            head = "exact certificate"
        margin = {k: variant[k] for k in ("gain_distance_relative", "gain_rtol", "delta") if k in variant} or None
        return Guarantee("hypotheses", GUARANTEED, basis, evidence, margin, None, head), summary
    evidence["certificate"] = summary.get("reason", "not proved")
    return (Guarantee("hypotheses", NOT_GUARANTEED,
                      "the numeric checks pass within their tolerances, but no exact certificate was proved",
                      evidence, None, None, "numeric checks only, no exact certificate"), summary)


def _riccati_family(spec: Any, design: Any) -> tuple[bool, str]:
    """Whether the design gives ``K_u = B^T R``, ``K_w = R B B^T R`` with R satisfying Theorem 1's
    inequality for linear agents (1): the hypothesis of ``R.consensus-hold`` and ``R1.small-gamma``."""
    if spec.agent.f is not None:
        return False, ("the agents are Lipschitz agents (22): R.consensus-hold and R1.small-gamma are stated for "
                       "Theorem 1's linear agents (1); no proved consensus statement covers Theorem 2 / "
                       "Corollary 2 designs")
    if design.method == Method.THEOREM1:
        return True, "Theorem 1 design: R solves Theorem 1's Riccati equation"
    if design.method == Method.COROLLARY1:
        return True, ("Corollary 1 design: R = Rt^-1 satisfies Theorem 1's Riccati inequality strictly (Schur "
                      "complement, C1.schur)")
    if design.method == Method.GIVEN and design.R is not None and design.K_u is not None:
        B = np.asarray(spec.agent.B, float)
        K = np.asarray(design.K_u, float)
        dist = float(np.max(np.abs(B.T @ np.asarray(design.R, float) - K)) / max(float(np.max(np.abs(K))), 1e-300))
        if dist <= GAIN_MATCH_RTOL:
            return True, "given gains with an audit certificate R: B^T R = K_u and Theorem 1's inequality"
        return False, f"given gains: B^T R differs from K_u by {dist:.2e} (relative)"
    return False, f"design method {design.method!r} is not a Theorem 1 design of linear agents (1)"


def _min_lambda2(spec: Any) -> float | None:
    topo = spec.topology
    if topo is None:
        return None
    from gpc_verify.inputs.model import laplacian

    return float(min(np.linalg.eigvalsh(laplacian(topo.n, g))[1] for g in topo.graphs))


def _too_big(spec: Any) -> bool:
    return spec.topology is not None and spec.topology.n * int(spec.agent.A.shape[0]) > MAX_PERIOD_MAP_DIM


def _boundary(spec: Any, design: Any, tol: float) -> tuple[Any, str | None]:
    """The boundary of consensus under the reset rule 'one' for the design's parameter, or a reason."""
    if getattr(spec, "reset", "one") != "one":
        return None, f"no boundary: the period-map criterion is for reset 'one', the spec has {spec.reset!r}"
    if _too_big(spec):
        return None, (f"no boundary: N d = {spec.topology.n * spec.agent.A.shape[0]} > {MAX_PERIOD_MAP_DIM} "
                      "(run gpc-verify boundary SPEC --parameter ...)")
    if not spec.can_simulate:
        return None, "no boundary: the spec has no [topology] / [initial] / [simulation]"
    if design.method == Method.GIVEN:
        return None, "no boundary: given gains have no design parameter (the period map at the spec is reported)"
    from gpc_verify.search.boundary import boundary

    par = "gamma" if design.method in RICCATI_METHODS else "epsilon"
    try:
        return boundary(spec, par, tolerance=tol, n_grid=BOUNDARY_GRID), None
    except SpecError as exc:
        return None, f"no boundary: {exc}"


def _boundary_json(b: Any, note: str | None) -> dict[str, Any]:
    out = {"parameter": b.parameter, "value_in_spec": b.value_in_spec, "radius_in_spec": b.radius_in_spec,
           "threshold": b.threshold, "side": b.side, "tolerance": b.tolerance,
           "radius_at_threshold": b.radius_at_threshold, "criterion": b.criterion,
           "linearization": getattr(b, "linearization", None), "notes": list(b.notes)}
    if b.threshold is not None and b.side is not None:
        rel = (b.threshold - b.value_in_spec) / b.threshold
        out["relative_margin"] = rel if b.side == "below" else -rel
    if note:
        out["note"] = note
    return out


def _period_map(spec: Any, design: Any, bres: Any) -> dict[str, Any] | None:
    """The linearized period map at consensus: radius and whether it is a criterion here (reset 'one',
    periodic signal, every edge reset once per period)."""
    if getattr(spec, "reset", "one") != "one" or not spec.can_simulate or _too_big(spec):
        return None
    from gpc_verify.search.cases import case_from_spec
    from gpc_verify.search.linearization import period_radius, persistent_edges

    case = case_from_spec(spec)
    persistent = persistent_edges(case)
    random_signal = bool(getattr(spec.topology, "random", False))
    if bres is not None:
        radius = float(bres.radius_in_spec)
    else:
        try:
            radius = period_radius(case, design)
        except (SpecError, ValueError, np.linalg.LinAlgError):
            return None
    criterion = not persistent and not random_signal and len(case.signal) >= 1
    why = ("every edge is reset once per period: radius > 1 makes consensus unstable (only a null set of "
           "initial states reaches it)" if criterion else
           "not a criterion here: " + ("the signal is random (no period)" if random_signal else
                                       f"edges {[(i + 1, k + 1) for i, k in persistent]} are never reset"))
    return {"radius": radius, "criterion": criterion, "meaning": why}


def _consensus(spec: Any, design: Any, hyp: Guarantee, sim: Any, sim_error: str | None, bres: Any,
               bnote: str | None) -> Guarantee:
    reset = getattr(spec, "reset", "one")
    family, why = _riccati_family(spec, design)
    lam2 = _min_lambda2(spec)
    gamma = None if design.gamma is None else float(design.gamma)
    evidence: dict[str, Any] = {"reset rule": reset, "design": why}
    margin: dict[str, Any] = {}
    if lam2 is not None:
        evidence["min lambda_2 of the spec's graphs"] = lam2
        if gamma is not None:
            margin["small-gamma condition 2 min lambda_2 - gamma"] = 2 * lam2 - gamma
    # evidence of failure: the period map and the simulation
    violated: list[str] = []
    pm = _period_map(spec, design, bres)
    if pm is not None:
        evidence["period map"] = pm
        margin["radius now"] = pm["radius"]
        if pm["criterion"] and pm["radius"] > 1 + PERIOD_MAP_RADIUS_TOL:
            violated.append(f"the linearized period map at consensus has radius {pm['radius']:.6g} > 1")
    if sim is not None:
        from gpc_verify.core import tolerances
        from gpc_verify.search import cases as FC
        from gpc_verify.search import margins as FM

        ev = FM.score("consensus", FC.case_from_spec(spec), design, sim)
        run = {"disagreement_ratio_final": ev.details.get("disagreement_ratio_final"),
               "envelope_trend": ev.details.get("envelope_trend"), "horizon": float(sim.t[-1]),
               "max_weight": sim.max_weight, "threshold": tolerances.CONSENSUS_THRESHOLD,
               "decided": ev.decided, "reached": bool(ev.decided and not ev.violated)}
        evidence["simulation"] = run
        if ev.violated:
            violated.append(f"the simulation does not reach consensus (disagreement ratio "
                            f"{run['disagreement_ratio_final']:.3g} at h = {run['horizon']:g}, envelope trend "
                            f"{run['envelope_trend']:.3g})")
    elif sim_error:
        evidence["simulation"] = {"diverged": sim_error}
        violated.append(f"the simulation diverged: {sim_error}")
    if bres is not None:
        b = _boundary_json(bres, None)
        if b.get("threshold") is not None:
            evidence["boundary"] = (f"{b['parameter']}* = {b['threshold']:.6g}, consensus {b['side']} it "
                                    f"(spec {b['value_in_spec']:.6g}, radius now {b['radius_in_spec']:.6g})")
            margin[f"{b['parameter']}*"] = b["threshold"]
            margin["relative margin to the boundary"] = b.get("relative_margin")
        else:
            evidence["boundary"] = "; ".join(b["notes"]) or "no threshold in the range"
        lin = getattr(bres, "linearization", None)
        evidence["linearization"] = lin if lin is not None else bres.criterion
    elif bnote:
        evidence["boundary"] = bnote
    covered, basis = None, ""
    candidate = None
    if hyp.status == GUARANTEED and family:
        if reset == "hold":
            candidate = "R.consensus-hold"
        elif lam2 is not None and gamma is not None and gamma <= 2 * lam2:
            candidate = "R1.small-gamma"
    unproved: StatementVerdict | None = None
    if candidate is not None:
        sv = statement_verdict(candidate)
        evidence[f"ledger verdict of {candidate}"] = f"{sv.label} ({sv.source})"
        ledger_text = _LEDGER.format(id=candidate, label=sv.label, source=sv.source)
        if not sv.proved:
            unproved = sv
        elif candidate == "R.consensus-hold":
            covered, basis = candidate, _HOLD + "; " + ledger_text
        else:
            covered, basis = candidate, (_SMALL + f"; here gamma = {gamma:.6g} <= 2 min lambda_2 = "
                                         f"{2 * lam2:.6g} over the spec's {len(spec.topology.graphs)} "  # type: ignore[operator]
                                         "graphs; " + ledger_text)
    fix = _consensus_fix(spec, design, family, lam2, hyp)
    if violated:
        basis_v = "; ".join(violated)
        if covered:
            basis_v += f" -- contradicting the proved {covered}: a numerical problem of the run, report it"
        return Guarantee("consensus", VIOLATED, basis_v, evidence, margin or None, fix,
                         violated[0])
    if covered:
        head = ("R.consensus-hold (reset 'hold', any gamma)" if covered == "R.consensus-hold" else
                f"R1.small-gamma (gamma {gamma:.4g} <= 2 min lambda_2 = {2 * lam2:.4g})")  # type: ignore[operator]
        return Guarantee("consensus", GUARANTEED, basis, evidence, margin or None, None, head)
    paper = PAPER_CONSENSUS.get(design.method, "T1.consensus")
    reasons = [f"only the paper's {paper} would cover it, and the suite refutes it (counterexample:"
               f"{'consensus_resets' if design.method in (Method.THEOREM1, Method.GIVEN) else _stored(design.method)})"]
    if unproved is not None:
        reasons.append(f"{unproved.id} would cover it, but the suite's ledger decides it {unproved.label}, not "
                       f"proved in general ({unproved.source}: {unproved.summary[:200]}; re-decide: gpc-verify "
                       f"ledger --id {unproved.id})")
    if hyp.status != GUARANTEED:
        reasons.append("the theorem's hypotheses are not guaranteed")
    elif not family:
        reasons.append(why)
    elif reset != "hold":
        if unproved is not None and unproved.id == "R1.small-gamma":
            pass
        elif gamma is not None and lam2 is not None:
            reasons.append(f"R1.small-gamma needs gamma <= 2 min lambda_2 = {2 * lam2:.6g}, the design has "
                           f"gamma = {gamma:.6g}")
        elif lam2 is None:
            reasons.append("R1.small-gamma needs the graphs (the spec has no [topology])")
        reasons.append("R.consensus-hold needs reset = 'hold'")
    if reset == "keep":
        reasons.append("R.consensus-keep (reset 'keep') is checked by the suite, not proved")
    head = "no proved statement covers it" if unproved is None else f"{unproved.id} is {unproved.label}, not proved"
    if bres is not None and bres.threshold is not None:
        head += f"; {bres.parameter}* = {bres.threshold:.4g} ({bres.side}), radius now {bres.radius_in_spec:.4g}"
    return Guarantee("consensus", NOT_GUARANTEED, "; ".join(reasons), evidence, margin or None, fix, head)


def _stored(method: str) -> str:
    stored: dict[str, str] = {Method.THEOREM2: "theorem2_consensus", Method.COROLLARY1: "corollary1_consensus",
                              Method.COROLLARY2: "corollary2_consensus"}
    return stored.get(method, "consensus_resets")


def _consensus_fix(spec: Any, design: Any, family: bool, lam2: float | None, hyp: Guarantee) -> dict[str, Any] | None:
    if hyp.status != GUARANTEED:
        return {"diff": None, "basis": "", "note": "first make the hypotheses guaranteed (see hypotheses)"}
    if not family:
        return {"diff": None, "basis": "",
                "note": "no statement the suite proves covers this design's consensus; the boundary's side gives "
                        "local stability of consensus at the linearization only, not a guarantee"}
    reset = getattr(spec, "reset", "one")
    out: dict[str, Any] = {}
    if reset != "hold":
        proto = spec.raw.get("protocol")
        if isinstance(proto, dict) and "reset" in proto:
            diff = f'[protocol]\n-reset = "{reset}"\n+reset = "hold"'
        elif isinstance(proto, dict):
            diff = '[protocol]\n+reset = "hold"'
        else:
            diff = '+[protocol]\n+reset = "hold"'
        out = {"diff": diff, "basis": "R.consensus-hold (keeps the gains; any gamma)"}
    g_new = 0.0 if lam2 is None else math.floor(2 * lam2 * 1e6) / 1e6
    if design.method == Method.THEOREM1 and lam2 is not None and g_new > 0 and design.gamma is not None:
        alt = {"diff": f"[design]\n-gamma = {float(design.gamma):g}\n+gamma = {g_new}",
               "basis": f"R1.small-gamma (gamma <= 2 min lambda_2 = {2 * lam2:.6g} of the spec's graphs; keeps "
                        f"reset {reset!r}; changes the gains)"}
        if out:
            out["alternatives"] = [alt]
        else:
            out = alt
    return out or None


def _cost(spec: Any, design: Any, hyp: Guarantee, sim: Any, cons: Guarantee) -> Guarantee:
    method = design.method
    repair = "T2.repair" if spec.agent.f is not None else COST_REPAIR.get(method, "T1.repair")
    statement = (f"{repair}: J_x(h) <= J*(h) = J*_x(0) + gamma int_0^h x^T(L_N (x) R B B^T R)x dt for every h >= 0 "
                 "and every switching signal (the suite's argument with W = x^T(L_N (x) R)x, continuous at "
                 "switching instants; it replaces the paper's (16))")
    evidence: dict[str, Any] = {}
    if design.R is None or design.gamma is None:
        return Guarantee("cost_bound", NOT_GUARANTEED, f"{statement}; it needs R and gamma, the design has none",
                         evidence, None, None, "no certificate R: J* is not defined")
    if spec.x0 is not None:
        x0 = np.asarray(spec.x0, float)
        e0 = x0 - x0.mean(axis=0)
        R = np.asarray(design.R, float)
        evidence["J*_x(0) = x(0)^T(L_N (x) R)x(0)"] = float(np.einsum("ij,jk,ik->", e0, R, e0))
    margin: dict[str, Any] = {}
    violated = None
    if sim is not None and sim.J_star is not None:
        Js, Jx = np.asarray(sim.J_star, float), np.asarray(sim.J_x, float)
        rel = (Js - Jx) / np.maximum(np.abs(Js), 1e-300)
        k = int(np.argmin(rel))
        evidence["run"] = {"horizon": float(sim.t[-1]), "J_x(h)": float(Jx[-1]), "J*(h)": float(Js[-1]),
                           "J*_x(t)(h)": None if sim.J_star_xt is None else float(sim.J_star_xt[-1])}
        margin["min over the run of (J* - J_x) / J*"] = float(rel[k])
        from gpc_verify.core.tolerances import J_TOL

        if rel[k] < -J_TOL:
            violated = f"J_x = {Jx[k]:.6g} > J* = {Js[k]:.6g} at t = {sim.t[k]:g} on the run"
        if cons.status == GUARANTEED and "R1.small-gamma" in cons.basis and sim.J_star_x0 is not None:
            j0 = float(sim.J_star_x0)
            evidence["R1.small-gamma also gives J_x(h) <= J*_x(0)"] = {
                "J*_x(0)": j0, "max J_x": float(np.max(Jx)), "holds on the run": bool(np.max(Jx) <= j0 * (1 + J_TOL))}
    if method in COROLLARY_REPAIR:
        evidence.update(_corollary_bounds(design, sim, method))
    if violated:
        return Guarantee("cost_bound", VIOLATED, violated + f" -- contradicting the proved {repair}: a numerical "
                         "problem of the run, report it", evidence, margin or None, None, violated)
    if hyp.status != GUARANTEED:
        return Guarantee("cost_bound", NOT_GUARANTEED, f"{statement}; it needs the theorem's hypotheses, which are "
                         f"{hyp.status}", evidence, margin or None,
                         {"diff": None, "basis": "", "note": "first make the hypotheses guaranteed"},
                         "hypotheses not guaranteed")
    basis = statement + "; " + _LEDGER_COST.format(id=repair)
    head = f"J_x <= J* ({repair})"
    if "J*_x(0) = x(0)^T(L_N (x) R)x(0)" in evidence:
        head += f", J*_x(0) = {evidence['J*_x(0) = x(0)^T(L_N (x) R)x(0)']:.4g}"
    return Guarantee("cost_bound", GUARANTEED, basis, evidence, margin or None, None, head)


def _corollary_bounds(design: Any, sim: Any, method: str) -> dict[str, Any]:
    """The paper's J*_cor and the corrected bound of the suite, side by side on the run."""
    from gpc_verify.core.tolerances import J_TOL

    rep = COROLLARY_REPAIR[method]
    out: dict[str, Any] = {
        "corollary bounds": {
            "paper": "J*_cor = sum_i (eps ||x~_i(0)||^2 + gamma eps^2 int ||B^T x~_i||^2): refuted by the suite "
                     "(counterexample:" + ("corollary1_jstar" if method == Method.COROLLARY1 else "corollary2_jstar")
                     + "), so it is not guaranteed",
            "corrected": f"{rep}: J_x <= sum_i (eps ||x~_i(0)||^2 + gamma int ||B^T R x~_i||^2), from the proved "
                         "cost argument and R <= eps I (Rt >= I/eps, in the exact certificate): guaranteed",
        }}
    if sim is None or sim.J_star_corollary is None or sim.J_star_xt is None or design.epsilon is None:
        return out
    Jx = np.asarray(sim.J_x, float)
    Jp = np.asarray(sim.J_star_corollary, float)
    Jc = float(design.epsilon) * float(np.sum(np.asarray(sim.e[0]) ** 2)) + np.asarray(sim.J_star_xt, float)
    mp = float(np.min((Jp - Jx) / np.maximum(np.abs(Jp), 1e-300)))
    mc = float(np.min((Jc - Jx) / np.maximum(np.abs(Jc), 1e-300)))
    out["corollary bounds"]["on this run"] = {
        "J_x(h)": float(Jx[-1]), "paper J*_cor(h)": float(Jp[-1]), "corrected bound(h)": float(Jc[-1]),
        "paper bound holds on the run": mp >= -J_TOL, "corrected bound holds on the run": mc >= -J_TOL,
        "paper margin": mp, "corrected margin": mc}
    return out


def _corollary_paper_bound(spec: Any, design: Any, hyp: Guarantee, sim: Any) -> Guarantee:
    """The paper's ``J*_cor`` of Corollary 1 / 2 (refuted in general, C1.RBBR / C2.PBBP).

    It does follow for this design when ``R B B^T R <= eps^2 B B^T`` (then
    ``gamma int x~^T R B B^T R x~ <= gamma eps^2 int ||B^T x~||^2``, and ``x~(0)^T R x~(0) <= eps ||x~(0)||^2``
    by ``R <= eps I``): that matrix inequality is checked numerically for the design's R.
    """
    from gpc_verify.core.tolerances import J_TOL

    paper = "C1.traj.Jx<=Jstar-cor" if design.method == Method.COROLLARY1 else "C2.traj.Jx<=Jstar-cor"
    stored = "corollary1_jstar" if design.method == Method.COROLLARY1 else "corollary2_jstar"
    evidence: dict[str, Any] = {"paper's statement": f"{paper}: J_x <= J*_cor = sum_i (eps ||x~_i(0)||^2 + gamma "
                                                     f"eps^2 int ||B^T x~_i||^2), refuted by the suite "
                                                     f"(counterexample:{stored})"}
    R = None if design.R is None else np.asarray(design.R, float)
    eps = design.epsilon
    margin: dict[str, Any] = {}
    covered = False
    if R is not None and eps is not None:
        B = np.asarray(spec.agent.B, float)
        M = float(eps) ** 2 * B @ B.T - R @ B @ B.T @ R
        lam = float(np.min(np.linalg.eigvalsh((M + M.T) / 2)))
        scale = max(1.0, float(np.max(np.abs(R @ B @ B.T @ R))))
        tol = 1e-9 * scale
        margin["lambda_min(eps^2 BB^T - R BB^T R)"] = lam
        evidence["the step the paper needs"] = (f"R B B^T R <= eps^2 B B^T for this design: lambda_min = {lam:.3g} "
                                                f"(numeric, tolerance {tol:.1e})")
        covered = hyp.status == GUARANTEED and lam >= tol
    run_fail = None
    if sim is not None and sim.J_star_corollary is not None:
        Jp, Jx = np.asarray(sim.J_star_corollary, float), np.asarray(sim.J_x, float)
        rel = (Jp - Jx) / np.maximum(np.abs(Jp), 1e-300)
        k = int(np.argmin(rel))
        margin["min over the run of (J*_cor - J_x) / J*_cor"] = float(rel[k])
        if rel[k] < -J_TOL:
            run_fail = f"J_x = {Jx[k]:.6g} > the paper's J*_cor = {Jp[k]:.6g} at t = {sim.t[k]:g} on the run"
    fix = {"diff": None, "basis": COROLLARY_REPAIR[design.method],
           "note": "no spec change makes the paper's J*_cor a guarantee in general; the corrected bound "
                   "(cost_bound) is guaranteed"}
    if run_fail:
        return Guarantee("cost_bound_corollary", VIOLATED, run_fail, evidence, margin or None, fix, run_fail)
    if covered:
        return Guarantee("cost_bound_corollary", GUARANTEED,
                         "T1.repair / T2.repair with R <= eps I and R B B^T R <= eps^2 B B^T for this design "
                         "(numeric check, tolerance stated)", evidence, margin or None, None,
                         "the paper's J*_cor follows for this design")
    return Guarantee("cost_bound_corollary", NOT_GUARANTEED,
                     f"only the paper's refuted {paper} gives J*_cor, and R B B^T R <= eps^2 B B^T does not hold "
                     "for this design", evidence, margin or None, fix, "the paper's J*_cor is not guaranteed")
