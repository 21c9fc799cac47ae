"""Repaired statements: the suite's own versions of the refuted claims of Theorems 1-2 and
Corollaries 1-2, and the boundary of validity of the original ones.

Every claim decided here is the suite's (``origin = "suite"``, ``role = "repair"`` in the paper
file, ids ``R...``), never the paper's; ``repairs`` names the paper claims each one replaces.
Each repair is proved where the structure allows (sympy, exact arithmetic) and otherwise
checked; in every case it is attacked by the falsifier (:mod:`gpc_verify.search.falsify`, claims
``consensus_keep``, ``consensus_small_gamma``, ``jx_le_jx0_small_gamma``,
``jx_le_jstar_corollary_repaired``) and the stored counterexamples of the original claim are
re-simulated under the repair. A candidate repair that is false comes out refuted.

The repairs live in three modules, one per part of the argument: this one (consensus: R1.small-gamma,
R.consensus-hold, R.consensus-keep, R1.boundary, R.barbalat), :mod:`.repairs_keep` (the Lyapunov
function under reset = "keep": R.V-keep, R.U-keep, R1.eq16) and :mod:`.repairs_cost` (the corollaries' cost
bounds and the remarks on gamma and epsilon: R-C1.Jstar, R-C2.Jstar, R1.gamma-feasible,
R-C1.eps-feasible); the
stored runs and falsifier cross-checks they share are in :mod:`._repair_runs`.

Notation: ``W = x^T (L_N (x) R) x = zeta^T (I (x) R) zeta`` (the first term ``V1`` of (10));
``V2`` the edge term and ``V3`` the translation term of (10); ``U = V1 + V3 = V - V2``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.tolerances import REPAIR_BOUNDARY_RTOL
from gpc_verify.core.verdict import Evidence, Outcome, Verdict, jsonable
from gpc_verify.inputs.spec import load_spec, parse_spec
from gpc_verify.search import cases as FC
from gpc_verify.search.boundary import TABLE_DWELLS, TABLE_TOPOLOGIES, boundary, threshold_table
from gpc_verify.search.side_checks import CHECK_CRITERION, CHECK_OFFSET

from . import _repair_argument as RA
from . import _trajectory as TR
from ._exact import is_psd_exact
from ._graphs import L_N as L_N_exact
from ._graphs import P3, S4, edges_path, laplacian_exact
from ._outcomes import IdentityCase, combine, identity_outcome, merge_outcomes, numeric_outcome
from ._repair_runs import (
    CONSENSUS_STORED,
    consensus_stored_outcome,
    falsify_cross_check,
    once,
    stored_consensus_under,
    with_reset,
)
from ._symbolic import kron, scalar, sym_matrix, sym_symmetric

SMALL_GAMMA_HORIZON = 10.0
"""Horizon (s) of the stored counterexamples re-run under R1.small-gamma and of its falsifier cases:
the repair's consensus is exponential (the stored runs are below 1e-11 of their initial disagreement
by then)."""
HOLD_HORIZON = 60.0
"""Horizon cap (s) of the stored counterexamples re-run under reset 'hold' (each reaches the consensus
margin before it)."""

_SMALL_GAMMA_ARGUMENT = (
    "W' + 2x^T(L_N (x) Q)x = x^T(L_N (x) M)x + (gamma - 2 lam)x^T(L_N (x) K)x - 2x^T((L_0 - lam L_N) (x) "
    'K)x - 2 sum_edges (w - 1)||B^T R(x_i - x_k)||^2 with lam = lambda_2(L_sigma,0): every term <= 0 when'
    ' M <= 0 (Riccati inequality), gamma <= 2 lam, L_0 >= lam L_N and w >= 1 (both reset rules keep w >= '
    '1). W depends on x only, so it is continuous at switching instants: W(h) + J_x(h) <= W(0) = J*_x(0) '
    "for every h and every signal, and W' <= -2 (q_min / r_max) W gives exponential consensus"
)
_HOLD_ARGUMENT = (
    "no weight jumps under 'hold' and V_alpha depends on (x, w) only: V_alpha is continuous at switching "
    "instants. With alpha >= gamma / (2 min lambda_2) every term of V_alpha' + 2x^T(L_N (x) Q)x is <= 0, "
    "so (w - alpha)^2 <= V_alpha(0) (weights bounded), int x~^T Q x~ < oo and x~' bounded: x~ -> 0 "
    '(Barbalat). alpha appears in the proof only.'
)

# ======================================================================================
# shared pieces
# ======================================================================================


def _state(n: int, d: int) -> tuple[list[sp.Matrix], sp.Matrix]:
    xs = [sp.Matrix(d, 1, lambda j, _c, i=i: sp.Symbol(f"x{i + 1}_{j + 1}", real=True)) for i in range(n)]
    return xs, sp.Matrix.vstack(*xs)


def _small_gamma_identity(n: int, edges: list[tuple[int, int]], d: int, name: str) -> IdentityCase:
    """``W' + 2x^T(L_N (x) Q)x = x^T(L_N (x) M)x + (gamma - 2 lam) x^T(L_N (x) K)x
    - 2 x^T((L_0 - lam L_N) (x) K)x - 2 sum_edges (w - 1)(x_i - x_k)^T K (x_i - x_k)``
    along ``x' = (I (x) A - L_w (x) B B^T R) x``, ``M = RA + A^T R - gamma K + 2Q``, ``K = R B B^T R``,
    symbolic ``A, B, R, Q, gamma, lam`` and edge weights ``w``."""
    xs, X = _state(n, d)
    A = sym_matrix("a", d, d)
    B = sym_matrix("b", d, 1)
    R = sym_symmetric("r", d)
    Q = sym_symmetric("q", d)
    g, lam = sp.Symbol("gamma", positive=True), sp.Symbol("lambda", positive=True)
    ws = {e: sp.Symbol(f"w{e[0] + 1}{e[1] + 1}", positive=True) for e in edges}
    L0 = laplacian_exact(n, edges)
    Lw = laplacian_exact(n, edges, [ws[e] for e in edges])
    LN = L_N_exact(n)
    K = R * B * B.T * R
    xdot = (kron(sp.eye(n), A) - kron(Lw, B * B.T * R)) * X
    W = scalar(X.T * kron(LN, R) * X)
    Wdot = sum((sp.diff(W, s) * v for s, v in zip(list(X), list(xdot))), sp.Integer(0))
    M = R * A + A.T * R - g * K + 2 * Q
    sos = sum(((ws[e] - 1) * scalar((xs[e[0]] - xs[e[1]]).T * K * (xs[e[0]] - xs[e[1]])) for e in edges),
              sp.Integer(0))
    rhs = (scalar(X.T * kron(LN, M) * X) + (g - 2 * lam) * scalar(X.T * kron(LN, K) * X)
           - 2 * scalar(X.T * kron(L0 - lam * LN, K) * X) - 2 * sos)
    return IdentityCase(f"{name}, d={d}", Wdot + 2 * scalar(X.T * kron(LN, Q) * X), rhs)


def _lambda2_lemma(graphs: list[tuple[str, int, list[tuple[int, int]]]]) -> Outcome:
    """``L_0 - lambda_2(L_0) L_N >= 0`` exactly (Sylvester minors) on the given graphs."""
    rows, fails = [], []
    for name, n, edges in graphs:
        L0 = laplacian_exact(n, edges)
        lam2 = sorted(L0.eigenvals().keys(), key=lambda v: float(v))[1]
        M = sp.simplify(L0 - lam2 * L_N_exact(n))
        ok = is_psd_exact(M)
        rows.append({"graph": name, "lambda_2": str(lam2), "psd": ok})
        if not ok:
            fails.append({"graph": name, "lambda_2": str(lam2)})
    v = Verdict.PROVED if not fails else Verdict.REFUTED
    return Outcome(v, Evidence(method="exact: eigenvalues of L_0 and principal minors of L_0 - lambda_2 L_N",
                               cases=len(rows), failures=len(fails), tolerance=0.0,
                               counterexample=fails[0] if fails else None, details={"graphs": rows}),
                   f"L_0 - lambda_2 L_N >= 0 on {len(rows)} graphs")


# ======================================================================================
# R1.small-gamma: consensus and J_x <= J*_x(0) when gamma <= 2 min lambda_2 (any reset rule)
# ======================================================================================


def _small_gamma(reset: str, horizon: float | None = None) -> Callable[[dict[str, Any]], dict[str, Any] | None]:
    """The document with gamma = 2 min lambda_2 (inside the repair's hypothesis), the given reset
    rule and (optionally) a horizon cap; None for LMI designs (their gamma is an output)."""
    def mutate(doc: dict[str, Any]) -> dict[str, Any] | None:
        if doc["design"]["method"] not in ("theorem1", "theorem2"):
            return None
        lam = FC.min_lambda2(FC.case_from_spec(parse_spec(doc)))
        doc["design"]["gamma"] = float(2.0 * lam)
        doc["protocol"] = {"reset": reset}
        return _cap_horizon(doc, horizon)
    return mutate


def _cap_horizon(doc: dict[str, Any], horizon: float | None) -> dict[str, Any]:
    if horizon is not None:
        doc["simulation"]["horizon"] = min(float(doc["simulation"]["horizon"]), horizon)
    return doc


def _small_gamma_space(horizon: float) -> Any:
    """The falsifier's space of the small-gamma claims (disjoint spanning trees switched periodically,
    gamma = u * 2 min lambda_2 with u <= 1, reset 'one' or 'keep') over a shorter horizon: inside the
    hypothesis consensus is exponential, and the cases decide well before 20 s."""
    import hypothesis.strategies as st

    def inside(t: tuple[Any, float, str]) -> Any:
        c, u, rule = t
        return replace(c, gamma=float(u * 2.0 * FC.min_lambda2(c)), reset=rule,
                       title="consensus, gamma <= 2 min lambda_2")
    return st.tuples(FC.consensus_cases(horizon=horizon), st.sampled_from((1.0, 0.99, 0.9, 0.5, 0.2)),
                     st.sampled_from(("one", "keep"))).map(inside)


@decides("R1.small-gamma")
def check_small_gamma(ctx: Context) -> Outcome:
    def run() -> Outcome:
        general = RA.small_gamma_general()
        ident = identity_outcome([_small_gamma_identity(3, list(P3[2]), 1, P3[0])],
                                 "sympy exact (symbolic A, B, R, Q, gamma, lambda, edge weights)", "graph P_3, d = 1")
        lemma = _lambda2_lemma([(P3[0], 3, list(P3[2])), ("edge-disjoint P_4 {13,14,24}", 4, [(0, 2), (0, 3), (1, 3)])])
        stored = consensus_stored_outcome(
            [stored_consensus_under(ctx, nm, _small_gamma(rr, SMALL_GAMMA_HORIZON),
                                     f"gamma = 2 min lambda_2, reset {rr}, horizon <= {SMALL_GAMMA_HORIZON:g} s")
             for nm in CONSENSUS_STORED for rr in ("one", "keep")], "with gamma = 2 min lambda_2")
        fz_c = falsify_cross_check(ctx, "consensus_small_gamma", 10, 100, "R1.small-gamma.consensus",
                                    _small_gamma_space(SMALL_GAMMA_HORIZON))
        fz_j = falsify_cross_check(ctx, "jx_le_jx0_small_gamma", 10, 100, "R1.small-gamma.J",
                                    _small_gamma_space(SMALL_GAMMA_HORIZON))
        parts = {"general proof (Kronecker algebra, index calculus, sign steps)": general,
                 "W' identity on an instance (sympy)": ident, "L_0 >= lambda_2 L_N on instances (exact)": lemma,
                 "stored counterexamples re-run under the repair": stored,
                 "falsify consensus_small_gamma": fz_c, "falsify jx_le_jx0_small_gamma": fz_j}
        return _general_repair(parts, _SMALL_GAMMA_ARGUMENT,
                               "no: the condition uses min lambda_2 of the switching set")
    return once(ctx, "R1.small-gamma", run)


def _general_repair(parts: dict[str, Outcome], argument: str, distributed: str) -> Outcome:
    """A consensus repair proved in general: the part whose name starts with "general proof"
    decides, every other part (an exact instance, the lambda_2 lemma on instances, stored
    counterexamples, falsifier searches) corroborates. ``argument`` is the repair's proof in
    outline and ``distributed`` whether its condition uses the graphs (Remark 2's "completely
    distributed"), both stated in the evidence."""
    return merge_outcomes(parts, "general proof (symbolic N, graph, weights, d, p); an exact instance, the "
                                 "lambda_2 lemma on instances, stored counterexamples and falsifier as "
                                 "cross-checks",
                          corroboration=tuple(k for k in parts if not k.startswith("general proof")),
                          extra={"argument": argument, "not the paper's statement": True,
                                 "distributed?": distributed})


# ======================================================================================
# R.consensus-hold: completely distributed consensus under reset = "hold" (proved)
# ======================================================================================


def _hold_identity(n: int, edges: list[tuple[int, int]], d: int, name: str,
                   adapt_all: bool = False) -> IdentityCase:
    """``V_alpha' + 2x^T(L_N (x) Q)x = x^T(L_N (x) M)x + (gamma - 2 alpha lam) x^T(L_N (x) K)x
    - 2 alpha x^T((L_0 - lam L_N) (x) K)x`` along ``x' = (I (x) A - L_w (x) BB^TR)x`` with
    ``w' = (x_i - x_k)^T K (x_i - x_k)`` on the graph's edges and ``w' = 0`` on every other pair
    (``V_alpha = x^T(L_N (x) R)x + sum_{all pairs} (w - alpha)^2``; symbolic everything).
    ``adapt_all`` lets every pair adapt (the variants "one"/"keep"): the identity then fails."""
    xs, X = _state(n, d)
    A = sym_matrix("a", d, d)
    B = sym_matrix("b", d, 1)
    R = sym_symmetric("r", d)
    Q = sym_symmetric("q", d)
    g, lam, al = (sp.Symbol("gamma", positive=True), sp.Symbol("lambda", positive=True),
                  sp.Symbol("alpha", positive=True))
    pairs = [(i, k) for i in range(n) for k in range(i + 1, n)]
    ws = {e: sp.Symbol(f"w{e[0] + 1}{e[1] + 1}", positive=True) for e in pairs}
    K = R * B * B.T * R
    L0 = laplacian_exact(n, edges)
    Lw = laplacian_exact(n, edges, [ws[e] for e in edges])
    LN = L_N_exact(n)
    xdot = (kron(sp.eye(n), A) - kron(Lw, B * B.T * R)) * X
    Va = scalar(X.T * kron(LN, R) * X) + sum(((ws[e] - al) ** 2 for e in pairs), sp.Integer(0))
    wdot = {e: (scalar((xs[e[0]] - xs[e[1]]).T * K * (xs[e[0]] - xs[e[1]])) if (e in edges or adapt_all)
                else sp.Integer(0)) for e in pairs}
    dV = sum((sp.diff(Va, s_) * v for s_, v in zip(list(X), list(xdot))), sp.Integer(0))
    dV += sum((sp.diff(Va, ws[e]) * wdot[e] for e in pairs), sp.Integer(0))
    M = R * A + A.T * R - g * K + 2 * Q
    rhs = (scalar(X.T * kron(LN, M) * X) + (g - 2 * al * lam) * scalar(X.T * kron(LN, K) * X)
           - 2 * al * scalar(X.T * kron(L0 - lam * LN, K) * X))
    return IdentityCase(f"{name} (non-edge pairs held), d={d}", dV + 2 * scalar(X.T * kron(LN, Q) * X), rhs)


@decides("R.consensus-hold")
def check_consensus_hold(ctx: Context) -> Outcome:
    def run() -> Outcome:
        general = RA.hold_general()
        ident = identity_outcome([_hold_identity(3, list(P3[2]), 1, P3[0])],
                                 "sympy exact (symbolic A, B, R, Q, gamma, lambda, alpha, all pair weights)",
                                 "P_3, d = 1: a graph with a non-edge pair")
        lemma = _lambda2_lemma([(S4[0], 4, list(S4[2])), ("path P_4", 4, edges_path(4))])

        def hold(doc: dict[str, Any]) -> dict[str, Any]:
            return _cap_horizon(with_reset("hold")(doc), HOLD_HORIZON)
        stored = consensus_stored_outcome([stored_consensus_under(ctx, nm, hold,
                                                                    f"reset hold, horizon <= {HOLD_HORIZON:g} s")
                                            for nm in CONSENSUS_STORED], "under reset = 'hold'")
        fz = falsify_cross_check(ctx, "consensus_hold", 10, 100, "R.consensus-hold")
        parts = {"general proof (Kronecker algebra, index calculus, sign steps, Barbalat)": general,
                 "V_alpha' identity on an instance (sympy)": ident, "L_0 >= lambda_2 L_N on instances (exact)": lemma,
                 "stored counterexamples re-run under reset hold": stored, "falsify consensus_hold": fz}
        return _general_repair(parts, _HOLD_ARGUMENT, "yes: the protocol and the design do not use the graphs")
    return once(ctx, "R.consensus-hold", run)


# ======================================================================================
# R.consensus-keep: consensus under reset = "keep"
# ======================================================================================


@decides("R.consensus-keep")
def check_consensus_keep(ctx: Context) -> Outcome:
    def run() -> Outcome:
        stored = consensus_stored_outcome([stored_consensus_under(ctx, nm, with_reset("keep"), "reset keep")
                                            for nm in CONSENSUS_STORED], "under reset = 'keep'")
        fz = falsify_cross_check(ctx, "consensus_keep", 10, 100, "R.consensus-keep")
        cond = "general proof IF the weights are bounded (the missing step: not proved)"
        return merge_outcomes({"stored counterexamples re-run under reset keep": stored, "falsify consensus_keep": fz,
                               cond: RA.keep_bounded_general()},
                              "simulation: stored counterexamples with reset = 'keep' + targeted falsifier search; "
                              "a general proof that needs bounded weights (optional: its premise is not proved)",
                              "consensus under keep: ", optional=(cond,),
                              extra={"not the paper's statement": True, "missing": RA.KEEP_MISSING,
                                     "limitation": "checked on finite horizons only; proved in general only under "
                                                   "the unproved premise of bounded weights"})
    return once(ctx, "R.consensus-keep", run)


# ======================================================================================
# R1.boundary: where consensus holds under the reset rule, and what the threshold depends on
# ======================================================================================


def boundary_status(res: Any) -> str:
    """How one stored counterexample's boundary counts in R1.boundary.

    ``"failed"``: no threshold with radius 1 within the bracket's radius spread, the spec's own
    radius not above 1, or side checks that contradict the reported side; ``"undecided"``: side
    checks that do not establish the side, or a threshold that depends on ``x0``; else ``"ok"``."""
    chk = res.checks or {}
    radius_ok = (res.threshold is not None and res.side is not None and res.radius_tolerance is not None
                 and res.radius_at_threshold is not None
                 and abs(res.radius_at_threshold - 1.0) <= max(res.radius_tolerance, 1e-12)
                 and res.radius_in_spec > 1.0)
    if not radius_ok or chk.get("contradicts"):
        return "failed"
    if not chk.get("agree") or res.x0_dependent:
        return "undecided"
    return "ok"


@decides("R1.boundary")
def check_boundary(ctx: Context) -> Outcome:
    """Each stored consensus counterexample's threshold, decided by simulations of the adaptive system
    at ``threshold x (1 -/+ CHECK_OFFSET)``: a side that contradicts the reported side refutes the
    claim, a side whose trend is not established (:data:`gpc_verify.search.side_checks.CHECK_CRITERION`) makes
    it inconclusive; plus the threshold table over topologies and dwell times."""
    def run() -> Outcome:
        rows, fails, undecided = [], [], []
        linearizations: list[tuple[str, str]] = []
        for name, par in (("consensus_resets", "gamma"), ("corollary1_consensus", "epsilon"),
                          ("theorem2_consensus", "gamma"), ("corollary2_consensus", "epsilon")):
            spec = load_spec(TR.COUNTEREXAMPLES / f"{name}.toml")
            res = boundary(spec, par, tolerance=REPAIR_BOUNDARY_RTOL, n_grid=15, check=True, check_offset=CHECK_OFFSET)
            chk: dict = res.checks
            row = {"spec": f"gpc_verify/counterexamples/{name}.toml", "parameter": par,
                   "value_in_spec": res.value_in_spec, "linearization": res.linearization,
                   "synchronous_trajectory": res.synchronous.get("trajectory"), "x0_dependent": res.x0_dependent,
                   "radius_in_spec": res.radius_in_spec, "threshold": res.threshold, "side": res.side,
                   "radius_at_threshold": res.radius_at_threshold, "radius_tolerance": res.radius_tolerance,
                   "checks": chk, "command": f"gpc-verify boundary gpc_verify/counterexamples/{name}.toml "
                                             f"--parameter {par} --check --json"}
            rows.append(row)
            linearizations.append((name, res.linearization))
            status = boundary_status(res)
            if status == "failed":
                fails.append(row)
            elif status == "undecided":
                undecided.append(row)
        spec = load_spec(TR.COUNTEREXAMPLES / "consensus_resets.toml")
        table = threshold_table(spec, TABLE_DWELLS, TABLE_TOPOLOGIES, lo=0.05, hi=500.0)
        thr = [r["threshold"] for r in table if r["threshold"] is not None]
        by_topo: dict[str, list[float]] = {}
        for r in table:
            if r["threshold"] is not None:
                by_topo.setdefault(r["topology"], []).append(r["threshold"])
        dwell_dep = any(max(v) / min(v) - 1 > 1e-3 for v in by_topo.values())
        topo_dep = bool(thr) and max(thr) / min(thr) - 1 > 1e-3
        num = numeric_outcome(len(rows), fails, REPAIR_BOUNDARY_RTOL,
                              "boundary(): radius of the period map linearized along the synchronous trajectory "
                              "of the simulated run (constant for linear agents, limit of Df for Lipschitz ones), "
                              f"log-bisection to relative width {REPAIR_BOUNDARY_RTOL:g}; radius at the threshold = 1 "
                              "within "
                              "the bracket's radius spread; nonlinear adaptive simulations at threshold x "
                              f"(1 -/+ {CHECK_OFFSET:g}) from a small disagreement decide the side: "
                              f"{CHECK_CRITERION}", ctx.seed,
                              {"boundaries": jsonable(rows), "gamma threshold table": jsonable(table),
                               "threshold depends on the dwell time": dwell_dep,
                               "threshold depends on the topologies": topo_dep,
                               "sides not established": [r["spec"] for r in undecided]},
                              inaccurate=len(undecided),
                              what="threshold found and its side confirmed by simulation")
        num.summary += "; side checks at -/+ {:g} %; linearizations: {}".format(
            100 * CHECK_OFFSET, ", ".join(f"{name} {lin}" for name, lin in linearizations))
        num.summary += (f"; gamma threshold ranges over [{min(thr):.3g}, {max(thr):.3g}] across the table's topologies "
                        f"and dwell times (depends on dwell: {dwell_dep}, on topology: {topo_dep})") if thr else ""
        num.evidence.details["completely distributed"] = (
            "does not survive under the reset rule: the gamma (or eps) that gives consensus depends on the "
            "switching set and the dwell time" if (dwell_dep or topo_dep) else "not decided by this table")
        return num
    return once(ctx, "R1.boundary", run)


def side_by_side(results: list[Any]) -> list[dict[str, Any]]:
    """Rows for a report: each paper claim that a suite repair replaces, next to the repair and, for
    the consensus conclusions, the boundary of validity (``R1.boundary``).

    ``results`` are :class:`gpc_verify.claims.ledger.ObligationResult` of one ledger run. Rows:
    ``{paper_claim, paper_verdict, paper_text, repair, repair_verdict, repair_text, boundary}``.
    """
    from gpc_verify.claims.registry import registry

    reg = registry()
    by_id = {r.obligation.id: r for r in results}
    bd = by_id.get("R1.boundary")
    boundary_summary = bd.outcome.summary if bd is not None else None
    rows = []
    for c in reg.claims:
        if c.origin != "suite" or c.role != "repair":
            continue
        for pid in c.repairs:
            pr, rr = by_id.get(pid), by_id.get(c.id)
            rows.append({"paper_claim": pid, "paper_verdict": None if pr is None else pr.outcome.verdict.value,
                         "paper_text": reg.claim(pid).text, "repair": c.id,
                         "repair_verdict": None if rr is None else rr.outcome.verdict.value, "repair_text": c.text,
                         "boundary": boundary_summary if reg.claim(pid).role == "conclusion"
                         or pid.endswith(".consensus") else None})
    return rows


__all__ = [
    "check_barbalat",
    "check_boundary",
    "check_consensus_hold",
    "check_consensus_keep",
    "check_small_gamma",
    "combine",
    "side_by_side",
]


# ======================================================================================
# R.barbalat: the convergence step after (13) with Barbalat's lemma
# ======================================================================================


@decides("R.barbalat")
def check_barbalat(ctx: Context) -> Outcome:
    from . import _convergence as CV

    def run() -> Outcome:
        out = CV.barbalat_runs(ctx)
        out.evidence.details["argument"] = (
            "the Riccati inequality gives V-dot <= -2 lambda_min(Q) ||zeta||^2 on every switching interval "
            "(T1.strict, T2.strict); where V is continuous and bounded below, int_0^oo ||zeta||^2 <= V(0) / "
            "(2 lambda_min(Q)); with the weights bounded zeta-dot is bounded, so ||zeta||^2 is uniformly continuous "
            "and tends to 0 (Barbalat's lemma)")
        out.evidence.details["what is missing for a proof"] = (
            "Barbalat's lemma and the integral bound are not in the symbolic provers (checked here on simulated "
            "fixed-graph runs only); the premises fail or are undecided under the paper's reset rule: V jumps at "
            "switching instants (T1.V-continuity) and boundedness of the weights for all t is undecided "
            "(T1.assump-bounded)")
        return out
    return once(ctx, "R.barbalat", run)
