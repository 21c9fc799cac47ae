"""The convergence step after (13): from "V-dot <= 0 and V-dot = 0 iff zeta = 0" to consensus.

The proof of Theorem 1 ends with "one can obtain that V-dot <= 0 and V-dot = 0 if and only if
lim zeta = 0, which means that multiagent system (1) achieves adaptive consensus"; Theorem 2 and
the corollaries reuse it. As an inference this does not follow for a time-varying system (the
closed loop (3) with (2) is switched and its weights vary): LaSalle's invariance principle needs
an autonomous (or periodic) system, and Lyapunov's direct argument gives only that V converges.
:func:`inference_counterexample` is an exact two-agent consensus protocol with a time-varying
coupling for which every premise the proof states holds and zeta does not tend to 0.

What the argument needs is Barbalat's lemma (a uniformly continuous, integrable f >= 0 tends to
0): a uniform bound V-dot <= -c ||zeta||^2 with c > 0 (the Riccati inequalities give c = 2
lambda_min(Q), T1.strict / T2.strict), V continuous and bounded below (so that int ||zeta||^2 <=
(V(0) - inf V) / c) and zeta-dot bounded (bounded weights). :func:`barbalat_runs` checks those
ingredients on simulated fixed-graph runs, where V is continuous.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context
from gpc_verify.core.tolerances import BARBALAT_TOL
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict
from gpc_verify.inputs.method import Method
from gpc_verify.search import cases as FC
from gpc_verify.search import margins as FM

from . import _trajectory as TR
from ._numeric import rand_spd, stabilizable_pair, sym_eigmin

GAP_ARGUMENT = (
    "V-dot <= 0 and (V-dot = 0 iff zeta = 0) do not imply zeta -> 0 for a time-varying system; LaSalle's "
    "invariance principle needs an autonomous (or periodic) system. Missing: V-dot <= -c ||zeta||^2 with c > 0 "
    "uniform in t, V continuous and bounded below (int_0^oo ||zeta||^2 < oo), and zeta-dot bounded (bounded "
    "weights), then Barbalat's lemma")


def inference_counterexample() -> Outcome:
    """Exact counterexample to the inference after (13).

    Two scalar agents ``x_i' = c(t) (x_k - x_i)`` (A = 0, B = 1, K_u = 1, one edge with the
    time-varying weight ``c(t) = 1 / (2 (1 + t)^2) > 0``): with ``zeta = (x_1 - x_2) / sqrt 2`` and
    ``V = zeta^2``, ``V >= 0``, ``V-dot = -4 c(t) zeta^2 <= 0`` and ``V-dot = 0`` iff ``zeta = 0``,
    yet ``zeta(t) = zeta_0 exp(-(1 - 1 / (1 + t)))`` tends to ``zeta_0 / e != 0``.
    """
    t = sp.Symbol("t", nonnegative=True)
    z0 = sp.Symbol("zeta_0", positive=True)
    c = 1 / (2 * (1 + t) ** 2)
    zeta = z0 * sp.exp(-(1 - 1 / (1 + t)))
    V = zeta**2
    vdot = sp.diff(V, t)
    checks = {
        "zeta' = -2 c(t) zeta (the protocol's disagreement dynamics)":
            sp.simplify(sp.diff(zeta, t) + 2 * c * zeta) == 0,
        "zeta(0) = zeta_0": sp.simplify(zeta.subs(t, 0) - z0) == 0,
        "c(t) > 0 (a connected graph at every t)": bool(c.is_positive),
        "V-dot = -4 c(t) zeta^2": sp.simplify(vdot + 4 * c * zeta**2) == 0,
        "V-dot <= 0": bool((-4 * c * zeta**2).is_nonpositive),
    }
    lim = sp.limit(zeta, t, sp.oo)
    # V-dot = -4 c zeta^2 with c > 0 vanishes exactly where zeta does
    checks["V-dot = 0 iff zeta = 0"] = bool(c.is_positive)
    refuted = (all(bool(v) for v in checks.values()) and bool(sp.simplify(lim - z0 / sp.E) == 0)
               and bool(lim.is_positive))
    int_c = sp.integrate(c, (t, 0, sp.oo))
    ev = Evidence(method="exact closed form (sympy: derivative, limit, integral)", cases=1, failures=int(refuted),
                  tolerance=0.0,
                  counterexample={"agents": 2, "A": [[0]], "B": [[1]], "K_u": [[1]], "edge": [1, 2],
                                  "coupling c(t)": str(c), "zeta(t)": str(zeta), "V": "zeta^2",
                                  "V-dot": str(sp.simplify(vdot)), "lim zeta": str(lim),
                                  "int_0^oo c(t) dt": str(int_c)} if refuted else None,
                  details={"checks": {k: bool(v) for k, v in checks.items()}, "what is missing": GAP_ARGUMENT,
                           "why it fails": "int_0^oo c(t) dt is finite: V-dot -> 0 while zeta stays away from 0; "
                                           "no uniform bound V-dot <= -c ||zeta||^2 (c constant) holds"})
    if not refuted:
        return Outcome(Verdict.INCONCLUSIVE, ev, "the counterexample did not build")
    return Outcome(Verdict.REFUTED, ev,
                   f"V >= 0, V-dot <= 0 and V-dot = 0 iff zeta = 0 hold, yet lim zeta = {lim} != 0 (two agents, "
                   f"coupling {c}): the step needs Barbalat's lemma, not only V-dot <= 0", scope=Scope.INSTANCES,
                   instances=["two scalar agents with a time-varying coupling"])


def inherited_gap(ctx: Context, source: str, how: str) -> Outcome:
    """The convergence step of a result whose proof reuses the one after (13) (``how``): the same
    inference, decided by the same exact counterexample."""
    base = ctx.cached("outcome.convergence-inference", inference_counterexample)
    ev = Evidence(method=base.evidence.method, cases=base.evidence.cases, failures=base.evidence.failures,
                  tolerance=0.0, counterexample=base.evidence.counterexample,
                  details={"inherited from": source})
    return Outcome(base.verdict, ev, f"{how}: {base.summary}", scope=base.scope, instances=list(base.instances))




BARBALAT_GRAPHS = (((0, 1), (1, 2)), ((0, 1), (1, 2), (0, 2)), ((0, 1), (0, 2), (0, 3)))
"""Fixed graphs of the runs: the path P_3, the triangle K_3, the star S_4."""


def _fixed_graph_cases(ctx: Context, n: int) -> list[FC.Case]:
    """Small Theorem 1 (linear) and Theorem 2 (Lipschitz, f = mu sin) cases on one fixed graph
    each (no switching: V of (10) is continuous), drawn from ``ctx.rng``."""
    from gpc_verify.inputs.model import Nonlinearity

    rng = ctx.rng("R.barbalat")
    out = []
    for j in range(n):
        # Theorem 2's inequality has -P P off range(B): scalar agents keep its cases feasible
        d = int(rng.integers(1, 3)) if j % 2 == 0 else 1
        A, B = stabilizable_pair(rng, d, 1)
        Q = rand_spd(rng, d, 0.2, 1.5)
        graph = BARBALAT_GRAPHS[j % len(BARBALAT_GRAPHS)]
        N = 1 + max(max(e) for e in graph)
        x0 = rng.uniform(-2.0, 2.0, size=(N, d))
        if j % 2 == 0:
            out.append(FC.Case(A, B, Q, Method.THEOREM1.value, (graph,), 1.0, (0,), x0, 6.0,
                              gamma=float(rng.uniform(0.5, 5.0)), title="fixed graph, theorem1"))
        else:
            mu = 0.2
            f = Nonlinearity.parse([f"{mu}*sin(x{d})" if k == d - 1 else "0" for k in range(d)], mu, d)
            out.append(FC.Case(A, B, Q, Method.THEOREM2.value, (graph,), 1.0, (0,), x0, 6.0,
                              gamma=min(float(rng.uniform(2.0, 8.0)) / max(float(B[0, 0]) ** 2, 0.05), 20.0), f=f,
                              title="fixed graph, theorem2"))
    return out


def _integral_record(case: FC.Case, design: Any, sim: Any) -> dict[str, Any]:
    c = 2.0 * sym_eigmin(np.asarray(case.Q, dtype=float))
    t = np.asarray(sim.t, dtype=float)
    e = np.asarray(sim.e, dtype=float)
    z2 = np.sum(e.reshape(len(t), -1) ** 2, axis=1)             # ||zeta||^2 = ||x - 1 (x) xbar||^2
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (z2[1:] + z2[:-1]) * np.diff(t))])
    V = np.asarray(sim.V, dtype=float)
    slack = (V[0] - V) - c * integral                           # >= 0 when V-dot <= -c ||zeta||^2
    w = np.asarray(sim.w_tracked, dtype=float)
    return {"c = 2 lambda_min(Q)": c, "V(0)": float(V[0]), "min_t (V(0) - V(t) - c int_0^t ||zeta||^2)":
            float(slack.min()), "int_0^h ||zeta||^2": float(integral[-1]),
            "bound (V(0) - V(h)) / c": float((V[0] - V[-1]) / c), "max weight": float(w.max()) if w.size else 1.0,
            "disagreement ratio": TR.converged_ratio(sim), "horizon": float(t[-1])}


def barbalat_runs(ctx: Context) -> Outcome:
    """The ingredients of the Barbalat argument on simulated fixed-graph runs (Theorem 1 and 2
    designs): ``V(0) - V(t) >= c int_0^t ||zeta||^2`` at every sample (c = 2 lambda_min(Q)),
    bounded weights and a decaying disagreement."""
    cases = _fixed_graph_cases(ctx, ctx.n_cases(4, 24))
    rows: list[dict[str, Any]] = []
    fails: list[dict[str, Any]] = []
    skipped: list[dict[str, Any]] = []
    for case in cases:
        res = FM.run_case(case)
        if isinstance(res, FM.Evaluation) or getattr(res[1], "V", None) is None:
            why = res.details if isinstance(res, FM.Evaluation) else {"reason": "no V (design without R)"}
            skipped.append({"method": case.method, "n": case.n, **why})
            continue
        design, sim = res
        rec = _integral_record(case, design, sim)
        tol = BARBALAT_TOL * max(1.0, abs(rec["V(0)"]))
        rec.update({"method": case.method, "n": case.n, "d": int(case.A.shape[0]), "tolerance_abs": tol})
        rows.append(rec)
        if rec["min_t (V(0) - V(t) - c int_0^t ||zeta||^2)"] < -tol:
            fails.append(rec)
    checked = len(rows)
    ev = Evidence(method="simulated fixed-graph runs (protocol (2), one graph, no switching): trapezoidal "
                         "int ||zeta||^2 against V(0) - V(t)", cases=checked, failures=len(fails),
                  tolerance=BARBALAT_TOL, seed=ctx.seed, counterexample=fails[0] if fails else None,
                  details={"runs": rows, "skipped": skipped})
    if fails:
        return Outcome(Verdict.REFUTED, ev, f"{len(fails)} of {checked} fixed-graph run(s) violate "
                       "V(0) - V(t) >= c int ||zeta||^2", scope=Scope.INSTANCES)
    if not checked:
        return Outcome(Verdict.INCONCLUSIVE, ev, "no fixed-graph run could be simulated")
    worst = max(r["disagreement ratio"] for r in rows)
    return Outcome(Verdict.HOLDS, ev, f"{checked} fixed-graph run(s): V(0) - V(t) >= 2 lambda_min(Q) int_0^t "
                   f"||zeta||^2 at every sample (tol {BARBALAT_TOL:g} V(0)), weights bounded on the horizon; zeta -> 0 "
                   f"itself is not decided on a finite horizon (largest final/initial disagreement {worst:.2g})",
                   scope=Scope.INSTANCES,
                   instances=[f"{r['method']}, N={r['n']}, d={r['d']}, fixed graph" for r in rows])
