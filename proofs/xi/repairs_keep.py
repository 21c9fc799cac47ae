"""The suite's repairs of the Lyapunov argument under reset = "keep" (no weight jumps, every pair
adapts): V still jumps at switching instants (R.V-keep, a candidate repair that is false), U = V - V2
= V1 + V3 is continuous (R.U-keep), and (16) holds with the integral up to h and V replaced by U
(R1.eq16). The paper's claims they answer are T1.V-continuity, T1.traj.V-monotone and T1.eq16
(proof of Theorem 1, eqs. (10)-(16)). Claims of the suite (``origin = "suite"``), never the paper's.

Notation as in :mod:`.repairs`: ``V1`` the first term of (10), ``V2`` the edge term, ``V3`` the
translation term, ``U = V1 + V3``.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core import tolerances
from gpc_verify.core.tolerances import JUMP_TOL
from gpc_verify.core.verdict import Evidence, Outcome, Verdict, jsonable
from gpc_verify.inputs.spec import dump_spec
from gpc_verify.search import cases as FC

from . import _trajectory as TR
from ._graphs import edges_path, exact_basis
from ._outcomes import IdentityCase, identity_outcome, merge_outcomes, numeric_outcome
from ._repair_runs import (
    CONSENSUS_STORED,
    once,
    stored_consensus_under,
    with_reset,
)
from ._setups import make_setup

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
    runs = [stored_consensus_under(ctx, nm, with_reset("keep"), "reset keep") for nm in CONSENSUS_STORED]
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
    return once(ctx, "R.V-keep", run)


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
    return once(ctx, "R.U-keep", run)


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
    return once(ctx, "R1.eq16", run)
