"""Repaired statements: the suite's own versions of the refuted claims of Theorems 1-2 and
Corollaries 1-2, and the boundary of validity of the original ones.

Every claim decided here is the suite's (``origin = "suite"``, ``role = "repair"`` in the paper
file, ids ``R...``), never the paper's; ``repairs`` names the paper claims each one replaces.
Each repair is proved where the structure allows (sympy, exact arithmetic) and otherwise
checked; in every case it is attacked by the falsifier (:mod:`gpc_verify.search.margins`, claims
``consensus_keep``, ``consensus_small_gamma``, ``jx_le_jx0_small_gamma``,
``jx_le_jstar_corollary_repaired``) and the stored counterexamples of the original claim are
re-simulated under the repair. A candidate repair that is false comes out refuted.

Notation: ``W = x^T (L_N (x) R) x = zeta^T (I (x) R) zeta`` (the first term ``V1`` of (10));
``V2`` the edge term and ``V3`` the translation term of (10); ``U = V1 + V3 = V - V2``.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core import tolerances
from gpc_verify.core.budget import work_budget
from gpc_verify.core.tolerances import JUMP_TOL, REPAIR_BOUNDARY_RTOL
from gpc_verify.core.verdict import Evidence, Outcome, Verdict, jsonable
from gpc_verify.inputs.spec import dump_spec, load_spec, parse_spec
from gpc_verify.run import pipeline
from gpc_verify.search import cases as FC
from gpc_verify.search import margins as FM
from gpc_verify.search.boundary import TABLE_DWELLS, TABLE_TOPOLOGIES, boundary, threshold_table
from gpc_verify.search.side_checks import CHECK_CRITERION, CHECK_OFFSET

from . import _repair_argument as RA
from . import _trajectory as TR
from ._exact import is_psd_exact
from ._graphs import L_N as L_N_exact
from ._graphs import P3, S4, edges_path, exact_basis, laplacian_exact
from ._numeric import rand_spd, riccati_R, stabilizable_pair, sym_eigmin
from ._outcomes import IdentityCase, combine, identity_outcome, merge_outcomes, numeric_outcome
from ._setups import make_setup
from ._symbolic import kron, scalar, sym_matrix, sym_symmetric

CONSENSUS_STORED = ("consensus_resets", "corollary1_consensus", "theorem2_consensus", "corollary2_consensus")
JSTAR_STORED = ("corollary1_jstar", "corollary2_jstar")
CROSS_CHECK_MAX_RHS = 40_000
"""Right-hand-side evaluations allowed per simulated case of a repair's falsifier cross-check (a
deterministic budget, :mod:`gpc_verify.core.budget`): every decided case of these searches needs under
30 000; a stiff case beyond it is cut and counted as a time-out instead of costing a minute."""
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
_RBBR_ARGUMENT = (
    'v^T R B B^T R v = ||B^T R v||^2 <= lambda_max(BB^T) ||R v||^2 <= lambda_max(BB^T) eps^2 ||v||^2 '
    'since 0 < R <= eps I'
)
_GAMMA_FOLLOWS = (
    'min over the feasible set of J*_x(0) = x(0)^T(L_N (x) R)x(0) is non-increasing in gamma; the '
    'integral term J*_x(t) and K_w are not monotone (T1.gamma.Jstar, T1.gamma.Kw stay refuted)'
)
_EPS_FOLLOWS = (
    'the feasible set grows with eps, so gamma*(eps) = min gamma is non-increasing; every feasible R = '
    'Rt^-1 has lambda_max(R) <= eps, and the least admissible eps equals inf over Xi~ < 0 of '
    "lambda_max(Rt^-1) (eps is an upper bound on R's eigenvalues, equal to the largest only at that "
    'optimum)'
)


def _once(ctx: Context, key: str, fn: Callable[[], Outcome]) -> Outcome:
    return ctx.cached(f"outcome.{key}", fn)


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


def _stored_consensus_under(ctx: Context, name: str, mutate: Callable[[dict[str, Any]], dict[str, Any] | None],
                            label: str) -> dict[str, Any]:
    """Re-simulate the stored counterexample ``name`` through the CLI path, its document changed by
    ``mutate(doc)`` (a copy; None: the repair does not apply to this spec)."""
    def run() -> dict[str, Any]:
        text = (TR.COUNTEREXAMPLES / f"{name}.toml").read_text()
        doc = mutate(tomllib.loads(text))
        if doc is None:
            return {"name": name, "skipped": True}
        spec2 = parse_spec(doc, f"{name}.toml ({label})")
        design, sim = TR._simulate_spec(spec2)
        return {"name": name, "path": f"gpc_verify/counterexamples/{name}.toml ({label})", "spec": spec2,
                "design": design, "sim": sim, "case": FC.case_from_spec(spec2), "toml": dump_spec(doc),
                "command": f"gpc-verify simulate <{name}.toml with {label}> --json", "skipped": False}
    return ctx.cached(f"repairs.stored.{name}.{label}", run)


def _consensus_stored_outcome(runs: list[dict[str, Any]], what: str) -> Outcome:
    """Consensus on re-simulated stored counterexamples (falsifier's consensus claim and envelopes)."""
    rows, fails, undecided = [], [], 0
    for r in runs:
        if r.get("skipped"):
            rows.append({"spec": r["name"], "status": "out of the repair's scope"})
            continue
        sc = FM.score("consensus", r["case"], r["design"], r["sim"])
        row = {"spec": r["path"], "margin": sc.margin, "decided": sc.decided, "violated": sc.violated,
               "disagreement_ratio_final": sc.details.get("disagreement_ratio_final"),
               "envelope_trend": sc.details.get("envelope_trend"), "max_weight": r["sim"].max_weight}
        rows.append(row)
        if not sc.decided:
            undecided += 1
        elif sc.violated:
            fails.append({**row, "spec_toml": r["toml"], "command": r["command"]})
    n = sum(1 for r in rows if "margin" in r)
    v = Verdict.REFUTED if fails else (Verdict.HOLDS if n and not undecided else Verdict.INCONCLUSIVE)
    ev = Evidence(method=f"re-simulate the stored consensus counterexamples {what} (CLI path); consensus margin "
                         f"(disagreement at h <= {tolerances.CONSENSUS_THRESHOLD:g} x initial)", cases=n,
                  failures=len(fails), tolerance=tolerances.CONSENSUS_THRESHOLD,
                  counterexample=fails[0] if fails else None,
                  details={"runs": jsonable(rows)})
    return Outcome(v, ev, f"{n - len(fails)} of {n} stored counterexamples reach consensus {what}")


def _with_reset(reset: str) -> Callable[[dict[str, Any]], dict[str, Any]]:
    def mutate(doc: dict[str, Any]) -> dict[str, Any]:
        doc["protocol"] = {"reset": reset}
        return doc
    return mutate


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


def _falsify_cross_check(ctx: Context, claim: str, budget_ci: int, budget_thorough: int, salt: str,
                         space: Any = None) -> Outcome:
    """A repair's falsifier search as a cross-check, each simulated case cut at
    :data:`CROSS_CHECK_MAX_RHS` right-hand-side evaluations (``space`` replaces the claim's search space)."""
    with work_budget(CROSS_CHECK_MAX_RHS):
        out = TR.falsify_part(ctx, claim, budget_ci, budget_thorough, salt, space=space)
    out.evidence.details["max_rhs_per_case"] = CROSS_CHECK_MAX_RHS
    return out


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
        stored = _consensus_stored_outcome(
            [_stored_consensus_under(ctx, nm, _small_gamma(rr, SMALL_GAMMA_HORIZON),
                                     f"gamma = 2 min lambda_2, reset {rr}, horizon <= {SMALL_GAMMA_HORIZON:g} s")
             for nm in CONSENSUS_STORED for rr in ("one", "keep")], "with gamma = 2 min lambda_2")
        fz_c = _falsify_cross_check(ctx, "consensus_small_gamma", 10, 100, "R1.small-gamma.consensus",
                                    _small_gamma_space(SMALL_GAMMA_HORIZON))
        fz_j = _falsify_cross_check(ctx, "jx_le_jx0_small_gamma", 10, 100, "R1.small-gamma.J",
                                    _small_gamma_space(SMALL_GAMMA_HORIZON))
        parts = {"general proof (Kronecker algebra, index calculus, sign steps)": general,
                 "W' identity on an instance (sympy)": ident, "L_0 >= lambda_2 L_N on instances (exact)": lemma,
                 "stored counterexamples re-run under the repair": stored,
                 "falsify consensus_small_gamma": fz_c, "falsify jx_le_jx0_small_gamma": fz_j}
        return merge_outcomes(parts, "general proof (symbolic N, graph, weights, d, p); an exact instance, the "
                                     "lambda_2 lemma on instances, stored counterexamples and falsifier as "
                                     "cross-checks",
                              corroboration=tuple(k for k in parts if not k.startswith("general proof")),
                              extra={"argument": _SMALL_GAMMA_ARGUMENT,
                                     "not the paper's statement": True,
                                     "distributed?": "no: the condition uses min lambda_2 of the switching set"})
    return _once(ctx, "R1.small-gamma", run)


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
            return _cap_horizon(_with_reset("hold")(doc), HOLD_HORIZON)
        stored = _consensus_stored_outcome([_stored_consensus_under(ctx, nm, hold,
                                                                    f"reset hold, horizon <= {HOLD_HORIZON:g} s")
                                            for nm in CONSENSUS_STORED], "under reset = 'hold'")
        fz = _falsify_cross_check(ctx, "consensus_hold", 10, 100, "R.consensus-hold")
        parts = {"general proof (Kronecker algebra, index calculus, sign steps, Barbalat)": general,
                 "V_alpha' identity on an instance (sympy)": ident, "L_0 >= lambda_2 L_N on instances (exact)": lemma,
                 "stored counterexamples re-run under reset hold": stored, "falsify consensus_hold": fz}
        return merge_outcomes(parts, "general proof (symbolic N, graph, weights, d, p); an exact instance, the "
                                     "lambda_2 lemma on instances, stored counterexamples and falsifier as "
                                     "cross-checks",
                              corroboration=tuple(k for k in parts if not k.startswith("general proof")),
                              extra={"argument": _HOLD_ARGUMENT,
                                     "not the paper's statement": True,
                                     "distributed?": "yes: the protocol and the design do not use the graphs"})
    return _once(ctx, "R.consensus-hold", run)


# ======================================================================================
# R.consensus-keep: consensus under reset = "keep"
# ======================================================================================


@decides("R.consensus-keep")
def check_consensus_keep(ctx: Context) -> Outcome:
    def run() -> Outcome:
        stored = _consensus_stored_outcome([_stored_consensus_under(ctx, nm, _with_reset("keep"), "reset keep")
                                            for nm in CONSENSUS_STORED], "under reset = 'keep'")
        fz = _falsify_cross_check(ctx, "consensus_keep", 10, 100, "R.consensus-keep")
        cond = "general proof IF the weights are bounded (the missing step: not proved)"
        return merge_outcomes({"stored counterexamples re-run under reset keep": stored, "falsify consensus_keep": fz,
                               cond: RA.keep_bounded_general()},
                              "simulation: stored counterexamples with reset = 'keep' + targeted falsifier search; "
                              "a general proof that needs bounded weights (optional: its premise is not proved)",
                              "consensus under keep: ", optional=(cond,),
                              extra={"not the paper's statement": True, "missing": RA.KEEP_MISSING,
                                     "limitation": "checked on finite horizons only; proved in general only under "
                                                   "the unproved premise of bounded weights"})
    return _once(ctx, "R.consensus-keep", run)


# ======================================================================================
# R.V-keep (candidate repair, false) and R.U-keep (what is continuous under keep)
# ======================================================================================


def _keep_switch_cases(which: str) -> tuple[list[IdentityCase], dict[str, str]]:
    """V (``which = 'V'``) or U = V - V2 (``'U'``) after minus before a symbolic switch without reset."""
    G1 = exact_basis(3, tuple(edges_path(3)), "path P_3")
    before = make_setup(G1, 2, 1, gains="theorem")
    cases, formulas = [], {}
    for G, added, removed in ((exact_basis(3, ((0, 1), (1, 2), (0, 2)), "complete K_3"), [(0, 2)], []),
                              (exact_basis(3, ((0, 1), (0, 2)), "star centred at 1"), [(0, 2)], [(1, 2)])):
        after = make_setup(G, 2, 1, gains="theorem")
        if which == "V":
            jump = after.V() - before.V()
            formula = (sum(((before.w[e] - 1) ** 2 for e in added), sp.Integer(0))
                       - sum(((before.w[e] - 1) ** 2 for e in removed), sp.Integer(0)))
        else:
            ta, tb = after.V_terms(), before.V_terms()
            jump = (ta[0] + ta[2]) - (tb[0] + tb[2])
            formula = sp.Integer(0)
        label = f"P_3 -> {G.name}, no reset: added {[(a + 1, b + 1) for a, b in added]}, " \
                f"removed {[(a + 1, b + 1) for a, b in removed]}"
        cases.append(IdentityCase(label, jump, formula))
        formulas[label] = str(formula)
    return cases, formulas


def _keep_runs(ctx: Context) -> list[dict[str, Any]]:
    """Stored switching counterexamples and a few random switching cases, simulated with reset 'keep'."""
    runs = [_stored_consensus_under(ctx, nm, _with_reset("keep"), "reset keep") for nm in CONSENSUS_STORED]
    rr = TR.random_runs(ctx, "repairs.keep", lambda: FC.switching_cases(methods=("theorem1",), horizon_intervals=6).map(
        lambda c: replace(c, reset="keep")), ctx.n_cases(4, 30), TR.seed_for(ctx, "repairs.keep"))
    for case, design, sim in rr["runs"]:
        runs.append({"name": "random", "path": "random switching case (reset keep)", "case": case, "design": design,
                     "sim": sim, "toml": dump_spec(case.spec_dict()), "skipped": False,
                     "command": "gpc-verify simulate <spec_toml written to a file> --json"})
    return [r for r in runs if not r.get("skipped") and r["sim"].V is not None]


def _u_jumps(sim: Any) -> list[float]:
    """Jumps of U = V1 + V3 at the simulated switching instants (duplicated sample times)."""
    U = sim.V_terms[:, 0] + sim.V_terms[:, 2]
    idx = np.flatnonzero(np.diff(sim.t) == 0)
    return [float(U[j + 1] - U[j]) for j in idx]


@decides("R.V-keep")
def check_v_keep(ctx: Context) -> Outcome:
    def run() -> Outcome:
        cases, formulas = _keep_switch_cases("V")
        exact = identity_outcome(cases, "sympy exact (d = 2, symbolic states, weights, R, B, gamma, gamma_ik)",
                                 "N = 3 switches without reset")
        wv = sp.Symbol("w13", positive=True)
        val = (wv - 1) ** 2
        witness = {"switch": "P_3 -> K_3 (edge 13 added, no reset)", "w_13(t_m^-)": 3,
                   "V(t_m^+) - V(t_m^-)": str(val.subs(wv, 3))}
        rows, ups = [], 0
        for r in _keep_runs(ctx):
            jumps = [j["after"] - j["before"] for j in r["sim"].V_jumps]
            mx = max(jumps, default=0.0)
            scale = max(float(r["sim"].V[0]), 1e-300)
            ups += int(mx > JUMP_TOL * scale)
            rows.append({"spec": r["path"], "max_jump_of_V": mx, "relative": mx / scale})
        jump_formula_ok = exact.verdict == Verdict.PROVED
        refuted = jump_formula_ok and val.subs(wv, 3) != 0
        v = Verdict.REFUTED if refuted else (Verdict.INCONCLUSIVE if not jump_formula_ok else Verdict.HOLDS)
        ev = Evidence(method="sympy: V of (10) before and after a switch without reset; simulated runs with reset "
                             "'keep' (jumps of V at the duplicated switching samples)",
                      cases=len(cases) + len(rows), failures=int(refuted) + ups, tolerance=JUMP_TOL,
                      counterexample=witness if refuted else None,
                      details={"jump formula (keep)": formulas, "simulated runs": jsonable(rows),
                               "runs with an upward jump": ups,
                               "why": "the edge term V2 = sum over the CURRENT edges of (w - 1)^2 gains (w - 1)^2 for "
                                      "every added edge whose virtual weight grew, and loses it for removed edges",
                               "what is continuous": "U = V1 + V3 (R.U-keep)"})
        return Outcome(v, ev, "candidate repair 'V continuous under keep' is false: exact jump "
                              "sum_added (w-1)^2 - sum_removed (w-1)^2; "
                              f"{ups} of {len(rows)} simulated keep runs jump up")
    return _once(ctx, "R.V-keep", run)


@decides("R.U-keep")
def check_u_keep(ctx: Context) -> Outcome:
    def run() -> Outcome:
        cases, _ = _keep_switch_cases("U")
        exact = identity_outcome(cases, "sympy exact (d = 2, symbolic states, weights, R, B, gamma, gamma_ik)",
                                 "N = 3 switches without reset: U(t_m^+) - U(t_m^-) = 0")
        # U' = W' - 2 gamma x^T(L_N (x) K)x <= -2 x^T(L_N (x) Q)x - gamma x^T(L_N (x) K)x between switches
        rows, fails = [], []
        for r in _keep_runs(ctx):
            sim = r["sim"]
            scale = max(float(sim.V[0]), 1e-300)
            jumps = _u_jumps(sim)
            mx = max((abs(j) for j in jumps), default=0.0) / scale
            U = sim.V_terms[:, 0] + sim.V_terms[:, 2]
            inc = float(np.max(np.diff(U))) / scale if len(U) > 1 else 0.0
            row = {"spec": r["path"], "max_abs_jump_relative": mx, "max_increase_relative": inc,
                   "switching_instants": len(jumps)}
            rows.append(row)
            if mx > JUMP_TOL or inc > tolerances.V_TOL:
                fails.append({**row, "spec_toml": r["toml"], "command": r["command"]})
        sim_out = numeric_outcome(len(rows), fails, JUMP_TOL,
                                  "simulated runs with reset 'keep': |U(t_m^+) - U(t_m^-)| / V(0) at every switching "
                                  f"instant (tolerance {JUMP_TOL:g}) and U non-increasing over the run (tolerance "
                                  f"{tolerances.V_TOL:g} of V(0))", ctx.seed, {"runs": jsonable(rows)},
                                  what="U continuous and non-increasing")
        return merge_outcomes({"exact switch (sympy)": exact, "simulated runs": sim_out},
                              "sympy exact + simulation", corroboration=("simulated runs",),
                              extra={"not the paper's statement": True,
                                     "argument": "no weight jumps under 'keep', V1 depends on x only: U is continuous; "
                                                 "U' = sum x~^T(RA + A^T R - 2 gamma K)x~ - 2 x^T(L_w (x) K)x <= "
                                                 "-2 sum x~^T Q x~ - gamma sum x~^T K x~ (T1.strict, L_w >= 0)"})
    return _once(ctx, "R.U-keep", run)


# ======================================================================================
# R1.eq16: (16) with the integral up to h, V replaced by U, under reset = "keep"
# ======================================================================================


def _eq16_u_margin(sim: Any) -> dict[str, Any] | None:
    if sim.V_terms is None or sim.J_star_xt is None:
        return None
    U = sim.V_terms[:, 0] + sim.V_terms[:, 2]
    rhs = -sim.J_star_xt + U[0] - U
    scale = max(float(U[0]), float(np.max(np.abs(sim.J_x))), 1e-300)
    gap = (rhs - sim.J_x) / scale
    k = int(np.argmin(gap))
    return {"relative": float(gap[k]), "t": float(sim.t[k]), "J_xh": float(sim.J_x[k]), "rhs": float(rhs[k])}


def _eq16_v_margin(sim: Any) -> dict[str, Any] | None:
    if sim.V is None or sim.J_star_xt is None:
        return None
    rhs = -sim.J_star_xt + sim.V[0] - sim.V
    scale = max(float(sim.V[0]), float(np.max(np.abs(sim.J_x))), 1e-300)
    gap = (rhs - sim.J_x) / scale
    k = int(np.argmin(gap))
    return {"relative": float(gap[k]), "t": float(sim.t[k])}


@decides("R1.eq16")
def check_eq16_keep(ctx: Context) -> Outcome:
    def run() -> Outcome:
        rows, fails, with_v = [], [], []
        for r in _keep_runs(ctx):
            m = _eq16_u_margin(r["sim"])
            if m is None:
                continue
            mv = _eq16_v_margin(r["sim"])
            rows.append({"spec": r["path"], **m})
            with_v.append({"spec": r["path"], "relative_margin_with_V_of_(10)": None if mv is None else mv["relative"]})
            if m["relative"] < -tolerances.J_TOL:
                fails.append({**m, "spec": r["path"], "spec_toml": r["toml"], "command": r["command"]})
        sim_out = numeric_outcome(len(rows), fails, tolerances.J_TOL,
                                  "J_xh <= -gamma int_0^h x~^T RBB^TR x~ + U(0) - U(h) at every sample of simulated "
                                  "runs with reset 'keep' (relative tolerance of max(U(0), J_x))", ctx.seed,
                                  {"runs": jsonable(rows),
                                   "same with V of (10) (edge term included)": jsonable(with_v)},
                                  what="corrected (16) with U")
        neg_v = sum(1 for w in with_v if w["relative_margin_with_V_of_(10)"] is not None
                    and w["relative_margin_with_V_of_(10)"] < -tolerances.J_TOL)
        sim_out.evidence.details["runs where (16) up to h with V itself fails under keep"] = neg_v
        cont = check_u_keep(ctx)
        return merge_outcomes({"U continuous and non-increasing (R.U-keep)": cont, "simulated runs": sim_out},
                              "proof: integrate U' <= -2 x~^T Q x~ - gamma x~^T K x~ over [0, h] (U continuous under "
                              "keep); simulation corroborates", corroboration=("simulated runs",),
                              extra={"not the paper's statement": True})
    return _once(ctx, "R1.eq16", run)


# ======================================================================================
# R-C1.Jstar / R-C2.Jstar: a corollary J* that follows from R <= eps I and lambda_max(BB^T) <= 1
# ======================================================================================


def _rbbr_lemma_exact(rng: np.random.Generator, cases: int) -> Outcome:
    """``lambda_max(BB^T) eps^2 I - R B B^T R >= 0`` for ``0 < R <= eps I``, exact rational instances
    (d = 2, 3; p = 1, 2), including R on the boundary ``lambda_max(R) = eps``."""
    fails, done = [], 0
    for j in range(cases):
        d = 2 + j % 2
        p = 1 + (j // 2) % 2
        G = sp.Matrix(d, d, lambda a, b: sp.Rational(int(rng.integers(-5, 6)), 4))
        S = G * G.T + sp.eye(d) / 10
        lam_s = max(float(v) for v in np.linalg.eigvalsh(np.array(S, dtype=float)))
        eps = sp.Rational(math.ceil(lam_s * 8) + int(rng.integers(0, 3)), 8)
        v = sp.Matrix(d, 1, lambda a, b: sp.Integer(int(rng.integers(1, 4))))
        # every third instance on the boundary: lambda_max(R) = eps exactly (R = eps (I - v v^T / (2 v^T v)))
        R = S if j % 3 else eps * (sp.eye(d) - v * v.T / (2 * (v.T * v)[0, 0]))
        Bm = sp.Matrix(d, p, lambda a, b: sp.Rational(int(rng.integers(-4, 5)), 4))
        BB = Bm * Bm.T
        lam_b = max(BB.eigenvals().keys(), key=lambda v: float(v))
        hyp = is_psd_exact(sp.simplify(eps * sp.eye(d) - R))
        if not hyp:
            continue
        done += 1
        M = sp.simplify(lam_b * eps**2 * sp.eye(d) - R * BB * R)
        if not is_psd_exact(M):
            fails.append({"R": str(R), "B": str(Bm), "eps": str(eps)})
    v = Verdict.PROVED if done and not fails else (Verdict.REFUTED if fails else Verdict.INCONCLUSIVE)
    return Outcome(v, Evidence(method="exact rational instances, Sylvester minors of lambda_max(BB^T) eps^2 I - RBB^TR",
                               cases=done, failures=len(fails), tolerance=0.0,
                               counterexample=fails[0] if fails else None,
                               details={"general argument": _RBBR_ARGUMENT}),
                   f"lambda_max(BB^T) eps^2 I - RBB^TR >= 0 on {done} exact instances")


def _jstar_form_a(ctx: Context, name: str) -> dict[str, Any]:
    """Both repaired bounds on a stored J* counterexample at its horizon: (b) with int ||B^T R x~||^2
    (from J*_x(t)) and (a) with lambda_max(BB^T) eps^2 int ||x~||^2 (a second run with Q = I gives
    int ||x~||^2 = J_x / 2)."""
    run_ = TR.stored(ctx, name)
    spec, design, sim = run_["spec"], run_["design"], run_["sim"]
    eps = float(design.epsilon)
    gamma = float(design.gamma)
    d = spec.agent.A.shape[0]
    simI = pipeline.run_file(TR.COUNTEREXAMPLES / f"{name}.toml").simulate(Q=np.eye(d))
    int_x2 = simI.J_x / 2.0
    lam_b = float(np.max(np.linalg.eigvalsh(spec.agent.B @ spec.agent.B.T)))
    e0 = eps * float(np.sum(sim.e[0] ** 2))
    Jb = e0 + sim.J_star_xt
    Ja = e0 + gamma * eps**2 * lam_b * int_x2
    return {"spec": run_["path"], "J_x_final": float(sim.J_x[-1]),
            "paper_J_star_cor_final": float(sim.J_star_corollary[-1]),
            "repaired_b_final": float(Jb[-1]), "repaired_a_final": float(Ja[-1]),
            "margin_b": float(np.min((Jb - sim.J_x) / np.maximum(Jb, 1e-300))),
            "margin_a": float(np.min((Ja - sim.J_x) / np.maximum(Ja, 1e-300))),
            "toml": run_["toml"], "command": run_["command"]}


def _jstar_repair(ctx: Context, key: str, stored: str) -> Outcome:
    def run() -> Outcome:
        general = RA.corollary_jstar_general(nonlinear=key == "R-C2.Jstar")
        lemma = ctx.cached("repairs.rbbr.lemma", lambda: _rbbr_lemma_exact(ctx.rng("R-C.rbbr"), ctx.n_cases(4, 40)))
        row = _jstar_form_a(ctx, stored)
        bad = row["margin_a"] < -tolerances.J_TOL or row["margin_b"] < -tolerances.J_TOL
        st_out = Outcome(Verdict.REFUTED if bad else Verdict.HOLDS,
                         Evidence(method=f"re-simulate {row['spec']} (the paper's bound fails there); both repaired "
                                         f"bounds at every sample, relative tolerance {tolerances.J_TOL:g}", cases=1,
                                  failures=int(bad), tolerance=tolerances.J_TOL,
                                  counterexample={k: row[k] for k in ("toml", "command")} if bad else None,
                                  details=jsonable({k: v for k, v in row.items() if k not in ("toml",)})),
                         f"{stored}: J_x = {row['J_x_final']:.4g} <= repaired (b) {row['repaired_b_final']:.4g} <= (a) "
                         f"{row['repaired_a_final']:.4g} (paper's J*_cor {row['paper_J_star_cor_final']:.4g})")
        fz = _falsify_cross_check(ctx, "jx_le_jstar_corollary_repaired", 60, 200, "R-C.Jstar")
        parts = {"general proof (Kronecker algebra, index calculus, sign steps)": general,
                 "R B B^T R <= lambda_max(BB^T) eps^2 I on exact instances": lemma,
                 "stored counterexample re-run under the repair": st_out,
                 "falsify jx_le_jstar_corollary_repaired": fz}
        return merge_outcomes(parts,
                              "general proof: T1.repair / T2.repair (J_x <= x~(0)^T R x~(0) + gamma int ||B^T R x~||^2 "
                              "for every switching signal) + R <= eps I (C1.eps-inverse) + lambda_max(BB^T) eps^2 I - "
                              "RBB^TR as a sum of squares (any d, p); exact instances, simulation and falsifier as "
                              "cross-checks",
                              corroboration=tuple(k for k in parts if not k.startswith("general proof")),
                              extra={"not the paper's statement": True})
    return _once(ctx, key, run)


@decides("R-C1.Jstar")
def check_c1_jstar(ctx: Context) -> Outcome:
    return _jstar_repair(ctx, "R-C1.Jstar", "corollary1_jstar")


@decides("R-C2.Jstar")
def check_c2_jstar(ctx: Context) -> Outcome:
    return _jstar_repair(ctx, "R-C2.Jstar", "corollary2_jstar")


# ======================================================================================
# the gamma and epsilon remarks as properties of feasible sets / optimal values
# ======================================================================================


@decides("R1.gamma-feasible")
def check_gamma_feasible(ctx: Context) -> Outcome:
    def run() -> Outcome:
        d = 2
        A, B, R, Q = sym_matrix("a", d, d), sym_matrix("b", d, 1), sym_symmetric("r", d), sym_symmetric("q", d)
        g1, dg = sp.Symbol("gamma_1", positive=True), sp.Symbol("delta", positive=True)

        def lhs(g: sp.Expr) -> sp.Matrix:
            return R * A + A.T * R - g * R * B * B.T * R + 2 * Q
        ident = identity_outcome([IdentityCase(f"d = {d}, entry {i}{j}", (lhs(g1 + dg) - lhs(g1))[i, j],
                                               (-dg * R * B * B.T * R)[i, j]) for i in range(d) for j in range(d)],
                                 "sympy exact", "Ric(gamma_1 + delta) - Ric(gamma_1) = -delta R B B^T R <= 0")
        # the ARE solution (the least element of the feasible set) is Loewner non-increasing in gamma
        rng = ctx.rng("R1.gamma-feasible")
        n = ctx.n_cases(12, 200)
        grid = np.geomspace(0.05, 50, 10)
        fails, cases = [], 0
        for _ in range(n):
            dd = int(rng.integers(1, 4))
            p = int(rng.integers(1, dd + 1))
            A_, B_ = stabilizable_pair(rng, dd, p)
            Q_ = rand_spd(rng, dd, 0.05, 2.0)
            Rs = [riccati_R(A_, B_, Q_, float(g)) for g in grid]
            for j in range(len(grid) - 1):
                cases += 1
                # R(gamma_1) is feasible at gamma_2 (nested sets) and R(gamma_2) <= R(gamma_1)
                lhs2 = Rs[j] @ A_ + A_.T @ Rs[j] - grid[j + 1] * Rs[j] @ B_ @ B_.T @ Rs[j] + 2 * Q_
                e_feas = float(np.max(np.linalg.eigvalsh((lhs2 + lhs2.T) / 2)))
                e_mono = sym_eigmin(Rs[j] - Rs[j + 1])
                scale = max(1.0, float(np.abs(Rs[j]).max()) ** 2)
                if e_feas > 1e-8 * scale or e_mono < -1e-8 * max(1.0, float(np.abs(Rs[j]).max())):
                    fails.append({"A": A_, "B": B_, "Q": Q_, "gamma_1": float(grid[j]), "gamma_2": float(grid[j + 1]),
                                  "lambda_max Ric(gamma_2) at R(gamma_1)": e_feas, "lambda_min(R1 - R2)": e_mono})
        num = numeric_outcome(cases, fails, 1e-8, "scipy ARE on a gamma grid (10 points in [0.05, 50]), random "
                                                  "stabilizable systems", ctx.seed,
                              {"systems": n}, what="R(gamma_1) feasible at gamma_2 and R(gamma_2) <= R(gamma_1)")
        return merge_outcomes({"nested feasible sets (sympy)": ident, "ARE solutions (numeric)": num},
                              "sympy identity (proof of nesting) + numeric corroboration",
                              corroboration=("ARE solutions (numeric)",),
                              extra={"what follows": _GAMMA_FOLLOWS,
                                     "not the paper's statement": True})
    return _once(ctx, "R1.gamma-feasible", run)


@decides("R-C1.eps-feasible")
def check_eps_feasible(ctx: Context) -> Outcome:
    def run() -> Outcome:
        from gpc_verify.design.methods import design_corollary1

        e1, de = sp.Symbol("epsilon_1", positive=True), sp.Symbol("delta", positive=True)
        nest = sp.simplify(sp.eye(2) / e1 - sp.eye(2) / (e1 + de))
        exact_ok = all(sp.simplify(v - de / (e1 * (e1 + de))) == 0 for v in (nest[0, 0], nest[1, 1])) and \
            nest[0, 1] == 0
        exact = Outcome(Verdict.PROVED if exact_ok else Verdict.REFUTED,
                        Evidence(method="sympy exact", cases=1, failures=int(not exact_ok), tolerance=0.0,
                                 details={"I/eps_1 - I/(eps_1 + delta)": str(nest)}),
                        "Rt >= I/eps_1 implies Rt >= I/eps_2 for eps_2 >= eps_1 (nested feasible sets)")
        rng = ctx.rng("R-C1.eps-feasible")
        n = ctx.n_cases(6, 60)
        grid = [0.2, 0.5, 1.0, 2.0, 5.0, 10.0]
        fails, cases, skipped = [], 0, 0
        tol = 1e-6
        for _ in range(n):
            dd = int(rng.integers(1, 3))
            A_, B_ = stabilizable_pair(rng, dd, 1)
            B_ = B_ / max(1.0, float(np.linalg.norm(B_, 2)))
            Q_ = rand_spd(rng, dd, 0.05, 2.0)
            gam: list[float | None] = []
            lam_ok = True
            for eps in grid:
                try:
                    des = design_corollary1(A_, B_, Q_, eps, "min_gamma")
                except Exception:  # noqa: BLE001 - an infeasible or failed solve is recorded, not fatal
                    gam.append(None)
                    continue
                if not des.ok or des.gamma is None or des.R is None:
                    gam.append(None)
                    continue
                gam.append(float(des.gamma))
                lam_ok = lam_ok and float(np.max(np.linalg.eigvalsh(des.R))) <= eps * (1 + 1e-7)
            for j in range(len(grid) - 1):
                a, b = gam[j], gam[j + 1]
                if a is None:
                    skipped += 1
                    continue
                cases += 1
                if b is None or b > a * (1 + tol) + tol or not lam_ok:
                    fails.append({"A": A_, "B": B_, "Q": Q_, "eps_1": grid[j], "eps_2": grid[j + 1],
                                  "gamma*(eps_1)": a, "gamma*(eps_2)": b, "lambda_max(R) <= eps": lam_ok})
        num = numeric_outcome(cases, fails, tol, "cvxpy/Clarabel: min gamma of Corollary 1's LMI on an eps grid "
                                                 f"{grid}, random systems with lambda_max(BB^T) <= 1", ctx.seed,
                              {"systems": n, "pairs with no design at eps_1": skipped},
                              what="gamma*(eps) non-increasing, lambda_max(R) <= eps")
        return merge_outcomes({"nested feasible sets (sympy)": exact, "optimal gamma (numeric)": num},
                              "sympy (proof) + LMI solves (corroboration, solver tolerance)",
                              corroboration=("optimal gamma (numeric)",),
                              extra={"what follows": _EPS_FOLLOWS,
                                     "not the paper's statement": True})
    return _once(ctx, "R-C1.eps-feasible", run)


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
    return _once(ctx, "R1.boundary", run)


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
    "check_c1_jstar",
    "check_c2_jstar",
    "check_consensus_hold",
    "check_consensus_keep",
    "check_eps_feasible",
    "check_eq16_keep",
    "check_gamma_feasible",
    "check_small_gamma",
    "check_u_keep",
    "check_v_keep",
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
    return _once(ctx, "R.barbalat", run)
