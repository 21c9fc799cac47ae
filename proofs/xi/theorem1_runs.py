"""Theorem 1 of Xi et al. on simulated trajectories: the trajectory obligations (V-dot, V, (16)
corrected, (19), (20), bounded weights, J_x <= J*, consensus, the statement), the convergence step
after (13), and "completely distributed" (title, abstract, Remark 2: the consensus criterion under
the reset rule does not depend on the topologies).

Stored counterexamples (gpc_verify/counterexamples/*.toml) and the bundled Example 1 are
re-simulated through the CLI's path on every run; random cases come from the falsifier's strategies
(seeded from ctx.seed, recorded). Shared code: :mod:`._trajectory`. The proof's static steps are
decided in :mod:`.theorem1`, the remark on gamma in :mod:`.theorem1_gamma`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core import tolerances
from gpc_verify.core.tolerances import DISTRIBUTED_TOL, EQ19_TOL, EQ20_CROSS_CHECK_RTOL, EQ20_TOL, JX_GROWTH_TOL
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict
from gpc_verify.search import cases as FC

from . import _convergence as CV
from . import _trajectory as TR
from ._deciders import decides_once
from ._integrator_pair import pair_example, pair_lyapunov

# ======================================================================================
# trajectory obligations (simulation)
# ======================================================================================

T1_STORED = "consensus_resets"
T1_EXAMPLE = "example1"


def _t1_random(ctx: Context) -> dict:
    """Random Theorem 1 runs (linear agents, K_u = B^T R, K_w = R B B^T R), simulated once per ledger run."""
    return TR.random_runs(ctx, "t1", lambda: FC.generic_cases(methods=("theorem1",), horizon=6.0),
                          ctx.n_cases(6, 40), TR.seed_for(ctx, "t1.random"))


@decides_once("T1.traj.vdot-identity")
def check_traj_vdot_identity(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "vdot_identity", 6, 100, "T1.traj.vdot-identity")
    return TR.merge({"property vdot_identity": prop,
                     "example1": TR.run_claim_part(TR.example(ctx, T1_EXAMPLE), "vdot_identity")},
                    "V-dot formula vs derivative of V from the simulated state", "V-dot identity: ")


@decides_once("T1.traj.vdot<=0")
def check_traj_vdot_nonpos(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "vdot_nonpositive", 6, 100, "T1.traj.vdot<=0")
    return TR.merge({"property vdot_nonpositive": prop,
                     "example1": TR.run_claim_part(TR.example(ctx, T1_EXAMPLE), "vdot_nonpositive"),
                     "consensus_resets": TR.run_claim_part(TR.stored(ctx, T1_STORED), "vdot_nonpositive")},
                    "dV/dt from the simulated state, between switches", "V-dot <= 0: ")


@decides_once("T1.traj.V-monotone")
def check_traj_v_monotone(ctx: Context) -> Outcome:
    prop = TR.property_part(ctx, "v_nonincreasing", 8, 100, "T1.traj.V-monotone")
    return TR.vmonotone_outcome(ctx, prop, None, [T1_STORED], "theorem1")


def _eq16_corrected_static(ctx: Context) -> Outcome:
    r, z0, gamma, q = sp.Integer(1), sp.sqrt(2), sp.Integer(2), sp.Integer(1)
    pl = pair_lyapunov(ctx, r, z0, gamma, q, gamma12=pair_example(ctx, r, z0).c)
    wh = pl["w_h"]
    gap = sp.factor(sp.simplify(-gamma * pl["Kw"] * pl["int_h"] + pl["V0"] - pl["V"] - pl["Jxh"]))
    # w_h ranges over [1, c): gap must be >= 0 there
    c = pl["pc"].c
    nonneg = bool(sp.simplify(gap.subs(wh, 1)) >= 0) and bool(sp.simplify(gap.subs(wh, c)) >= 0) and \
        sp.degree(sp.expand(gap), wh) <= 1
    verdict = Verdict.PROVED if nonneg else Verdict.REFUTED
    ev = Evidence(method="exact closed form, fixed edge (two-agent integrator); switching: the simulation part",
                  cases=1, failures=int(not nonneg), tolerance=0.0,
                  counterexample=None if nonneg else {"RHS - LHS": str(gap), "example": "two-agent integrator"},
                  details={"RHS - LHS (function of w_h in [1, c))": str(gap),
                           "fixed topology": "holds" if nonneg else "fails"})
    return Outcome(verdict, ev, f"fixed topology (exact, one instance): RHS - LHS = {gap} >= 0"
                   if nonneg else f"fails already without switching: {gap}")


@decides_once("T1.eq16.corrected")
def check_eq16_corrected(ctx: Context) -> Outcome:
    rr = _t1_random(ctx)

    def fn(r: dict) -> tuple[str, bool, dict]:
        m = TR.eq16_corrected_margin(r["sim"])
        if m is None:
            return "skip", False, {"reason": "V unavailable"}
        return "ok", m["relative"] < -tolerances.J_TOL, m
    sim_part = TR.multi_run_outcome(TR.as_runs(ctx, [T1_EXAMPLE], [T1_STORED], rr), fn, tolerances.J_TOL,
                                    "J_xh vs -J*_x(t)(h) + V(0) - V(h) at every sample of switched runs",
                                    "corrected (16) with switching", seed=rr["seed"], worst_key="relative")
    return TR.merge({"switched trajectories": sim_part, "fixed topology (exact)": _eq16_corrected_static(ctx)},
                    "simulation (switching) + exact closed form (fixed edge)", "corrected (16): ")


RunRecord = tuple[str, bool, dict]


def _converged_runs_outcome(ctx: Context, check: Callable[[dict, float], RunRecord], tol: float, method: str,
                            what: str, worst_key: str) -> Outcome:
    """(19) and (20) are statements about ``t -> oo``: they are checked at the horizon of the runs
    (Example 1 and the random Theorem 1 cases) whose agents have converged there; the other runs
    are skipped and counted. ``check(run, disagreement_ratio)`` decides one converged run."""
    rr = _t1_random(ctx)

    def fn(r: dict) -> RunRecord:
        ratio = TR.converged_ratio(r["sim"])
        if ratio > tolerances.CONVERGED_RATIO:
            return "skip", False, {"reason": "not converged at the horizon", "disagreement_ratio": ratio}
        return check(r, ratio)
    return TR.multi_run_outcome(TR.as_runs(ctx, [T1_EXAMPLE], [], rr), fn, tol, method, what,
                                seed=rr["seed"], worst_key=worst_key)


@decides_once("T1.eq19")
def check_eq19(ctx: Context) -> Outcome:
    def check(r: dict, ratio: float) -> RunRecord:
        rec = TR.weight_reset_record(r["case"], r["sim"])
        tol = EQ19_TOL * max(1.0, 2.0 * r["sim"].sum_sup_weights())
        bad = rec["sum_ordered_pairs_sup_minus_final"] > tol and rec["reset_after_peak"]
        return "ok", bad, {**rec, "tolerance_abs": tol, "disagreement_ratio": ratio,
                           "neg_gap": -rec["sum_ordered_pairs_sup_minus_final"]}
    return _converged_runs_outcome(ctx, check, EQ19_TOL,
                                   "sum over ordered pairs of (sup_t w_ik - w_ik(h)) at the horizon of converged runs",
                                   "(19)", "neg_gap")


def eq20_record(sd: dict[str, Any], ratio: float) -> RunRecord:
    """One converged run's check of (20) from :func:`proofs._trajectory.eq20_sides`.

    ``"inaccurate"`` when the cross-check of ``sum int w'`` against ``2N J*_x(t) / gamma`` fails
    (the run then leaves a holding verdict inconclusive), else ``"ok"`` with the relative
    difference of the two sides of (20) compared with ``EQ20_TOL``."""
    scale = max(1.0, abs(sd["rhs_sum_int_wdot_from_weights"]))
    acc = sd["rhs_2N_int_xLKx_from_Jstar_xt"]
    sd = {**sd, "cross_check_relative_error": (None if acc is None else
                                               abs(acc - sd["rhs_sum_int_wdot_from_weights"]) / scale)}
    if acc is not None and sd["cross_check_relative_error"] > EQ20_CROSS_CHECK_RTOL:
        return "inaccurate", False, {"reason": "the two computations of sum int w' disagree", **sd}
    rel = sd["difference_rhs_minus_lhs"] / scale
    return "ok", abs(rel) > EQ20_TOL, {**sd, "relative_difference": rel, "neg_rel": -abs(rel),
                                       "disagreement_ratio": ratio}


@decides_once("T1.eq20")
def check_eq20(ctx: Context) -> Outcome:
    def check(r: dict, ratio: float) -> RunRecord:
        return eq20_record(TR.eq20_sides(r["case"], r["design"], r["sim"]), ratio)
    return _converged_runs_outcome(ctx, check, EQ20_TOL, "both sides of (20) over ordered pairs, converged runs",
                                   "(20)", "neg_rel")


@decides_once("T1.assump-bounded")
def check_assump_bounded(ctx: Context) -> Outcome:
    rr = _t1_random(ctx)
    prop, _ = TR.property_part(ctx, "weights_bounded", 6, 100, "T1.assump-bounded")

    def fn(r: dict) -> tuple[str, bool, dict]:
        g = TR.weight_growth(r["sim"])
        return "ok", g["relative_growth_last_quarter"] > JX_GROWTH_TOL, g
    growth = TR.multi_run_outcome(TR.as_runs(ctx, [T1_EXAMPLE], [T1_STORED], rr), fn, JX_GROWTH_TOL,
                                  "growth of the largest weight over the last quarter of the horizon",
                                  "weights growing at the horizon", seed=rr["seed"])
    parts = {"property weights_bounded": prop, "growth over the last quarter": growth}
    out = TR.merge(parts, "finite-horizon evidence for an infinite-horizon assumption", "w bounded: ",
                   extra={"limitation": "boundedness for all t >= 0 cannot be decided by a finite simulation"})
    if out.verdict == Verdict.REFUTED:
        # a weight still growing at the horizon does not refute boundedness: undecided
        out = Outcome(Verdict.INCONCLUSIVE, out.evidence,
                      out.summary + " -- weights still growing at the horizon: boundedness undecided")
    else:
        out.summary += " (on the stated horizons only; t -> infinity not checkable by simulation)"
    return out


@decides_once("T1.traj.Jx<=Jstar")
def check_traj_jx(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "jx_le_jstar", 6, 100, "T1.traj.Jx<=Jstar")
    return TR.merge({"property jx_le_jstar": prop,
                     "falsify jx_le_jstar": TR.falsify_part(ctx, "jx_le_jstar", 10, 60, "T1.traj.Jx<=Jstar"),
                     "example1": TR.jstar_part(ctx, TR.example(ctx, T1_EXAMPLE), "theorem"),
                     "consensus_resets": TR.jstar_part(ctx, TR.stored(ctx, T1_STORED), "theorem")},
                    "J_x <= J* (Theorem 1 form) on simulated trajectories", "J_x <= J*: ")


@decides_once("T1.consensus")
def check_t1_consensus(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "consensus", 4, 60, "T1.consensus")
    return TR.merge({"stored counterexample consensus_resets.toml": TR.consensus_stored_part(ctx, T1_STORED),
                     "property consensus": prop},
                    "stored counterexample re-simulated + random cases", "consensus: ")


@decides("T1.statement")
def check_t1_statement(ctx: Context) -> Outcome:
    return TR.statement_outcome(check_t1_consensus(ctx), check_traj_jx(ctx), "Theorem 1")


# ======================================================================================
# the convergence step after (13), and "completely distributed" (title, abstract, Remark 2)
# ======================================================================================


@decides("T1.convergence")
def check_t1_convergence(ctx: Context) -> Outcome:
    return ctx.cached("outcome.convergence-inference", CV.inference_counterexample)


DISTRIBUTED_DWELLS = [0.2, 1.0]


def _distributed_spec(spec: Any, graphs: Any, dwell: float) -> Any:
    """``spec`` with ``graphs`` (0-based edges, ``None``: the spec's) and ``dwell``, as
    :func:`gpc_verify.search.boundary.threshold_table` builds its rows."""
    from gpc_verify.inputs.spec import parse_spec

    doc = {k: (dict(v) if isinstance(v, dict) else v) for k, v in spec.raw.items()}
    doc["topology"] = dict(doc["topology"])
    doc["topology"]["dwell"] = float(dwell)
    if graphs is not None:
        doc["topology"]["graphs"] = [[[i + 1, k + 1] for i, k in g] for g in graphs]
        doc["topology"]["signal"] = list(range(len(graphs)))
    return parse_spec(doc)


@decides("T1.distributed")
def check_t1_distributed(ctx: Context) -> Outcome:
    from gpc_verify.inputs.spec import load_spec
    from gpc_verify.search.boundary import TABLE_TOPOLOGIES, threshold_table
    from gpc_verify.search.linearization import radius_function

    def run() -> Outcome:
        spec = load_spec(TR.COUNTEREXAMPLES / f"{T1_STORED}.toml")
        topologies = TABLE_TOPOLOGIES[:2]     # the spec's two paths, and three trees on the same 4 agents
        table = threshold_table(spec, DISTRIBUTED_DWELLS, topologies, lo=0.05, hi=500.0, tolerance=DISTRIBUTED_TOL)
        rows = [r for r in table if r["threshold"] is not None and r["side"] == "below"]
        details: dict[str, Any] = {"thresholds": table,
                                   "spec": f"gpc_verify/counterexamples/{T1_STORED}.toml",
                                   "criterion": "spectral radius of the linearized period map (linear agents: exact "
                                                "period map), Riccati-equation design at each gamma"}
        if len(rows) < 2:
            return Outcome(Verdict.INCONCLUSIVE, Evidence(method="boundary.threshold_table", cases=len(table),
                                                          tolerance=DISTRIBUTED_TOL, details=details),
                           "fewer than two thresholds found: dependence on the topology not decided")
        lo_row = min(rows, key=lambda r: r["threshold"])
        hi_row = max(rows, key=lambda r: r["threshold"])
        spread = hi_row["threshold"] / lo_row["threshold"] - 1.0
        by_topo: dict[str, list[float]] = {}
        for r in rows:
            by_topo.setdefault(r["topology"], []).append(r["threshold"])
        details["threshold depends on the dwell time"] = any(max(v) / min(v) - 1 > 10 * DISTRIBUTED_TOL
                                                             for v in by_topo.values())
        details["threshold depends on the topologies"] = (
            len(by_topo) > 1 and max(min(v) for v in by_topo.values()) / min(max(v) for v in by_topo.values()) - 1
            > 10 * DISTRIBUTED_TOL)
        if spread <= 10 * DISTRIBUTED_TOL:
            return Outcome(Verdict.INCONCLUSIVE, Evidence(method="boundary.threshold_table", cases=len(rows),
                                                          tolerance=DISTRIBUTED_TOL, details=details),
                           f"the gamma threshold does not move on the table ({lo_row['threshold']:.4g}): a finite "
                           "table cannot show independence")
        gamma = float(math.sqrt(lo_row["threshold"] * hi_row["threshold"]))
        graphs = dict(topologies)
        radii = {}
        for label, row in (("consensus", hi_row), ("no consensus", lo_row)):
            s = _distributed_spec(spec, graphs[row["topology"]], row["dwell"])
            rho, _, _, _ = radius_function(s, "gamma")
            radii[label] = {"topology": row["topology"], "dwell": row["dwell"], "threshold": row["threshold"],
                            "radius at gamma": float(rho(gamma))}
        ok = radii["consensus"]["radius at gamma"] < 1.0 < radii["no consensus"]["radius at gamma"]
        cex = {"A": spec.raw["agent"]["A"], "B": spec.raw["agent"]["B"], "Q": spec.raw["cost"]["Q"], "gamma": gamma,
               "design": "stabilizing solution of Theorem 1's Riccati equation (the criterion, independent of L)",
               **radii,
               "command": f"gpc-verify boundary counterexample:{T1_STORED} --parameter gamma --json"}
        ev = Evidence(method="boundary.threshold_table + radius of the linearized period map at one gamma",
                      cases=len(rows), failures=int(ok), tolerance=DISTRIBUTED_TOL,
                      counterexample=cex if ok else None, details=details)
        if not ok:
            return Outcome(Verdict.INCONCLUSIVE, ev, "thresholds differ but the radii at their geometric mean do "
                           "not straddle 1")
        yes, no = radii["consensus"], radii["no consensus"]
        return Outcome(Verdict.REFUTED, ev,
                       f"the same design (gamma = {gamma:.4g}, Theorem 1's Riccati equation) gives consensus on "
                       f"{yes['topology']} (dwell {yes['dwell']:g}: radius {yes['radius at gamma']:.4f}) and none "
                       f"on {no['topology']} (dwell {no['dwell']:g}: radius {no['radius at gamma']:.4f}); gamma "
                       f"thresholds range over [{lo_row['threshold']:.4g}, {hi_row['threshold']:.4g}] with the "
                       "topologies and dwell times: the consensus criterion under the reset rule depends on them",
                       scope=Scope.INSTANCES, instances=[f"{r['topology']}, dwell {r['dwell']:g}" for r in rows])
    return ctx.cached("outcome.T1.distributed", run)
