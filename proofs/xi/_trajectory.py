"""Shared machinery of the *trajectory obligations* (simulation-based) of the proof ledger.

Every trajectory obligation of ``proofs/xi/theorem1_runs.py``, ``theorem2.py``, ``corollary1.py`` and
``corollary2.py`` is built from the functions here:

* stored counterexamples (``gpc_verify/counterexamples/*.toml``) and bundled examples are
  re-simulated on every run through the CLI's path (``load_spec`` -> ``design_for_spec`` ->
  ``simulate`` with the spec's tolerances), once per ledger run (``ctx.cached``);
* random cases are drawn from the falsifier's hypothesis strategies (seeded, recorded) and
  simulated once, so several claims share one simulation;
* :func:`gpc_verify.search.properties.run_property` / :func:`gpc_verify.search.falsify.falsify` give counts and
  best margins that go into the evidence.

No verdict is a literal: every verdict is computed from the runs made here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import Phase, given
from hypothesis import seed as hypothesis_seed

from gpc_verify.claims.ledger import Context
from gpc_verify.core import tolerances
from gpc_verify.core.verdict import Evidence, Outcome, Verdict, jsonable, verdict_from_counts
from gpc_verify.inputs.resources import KINDS, locator, package_dir
from gpc_verify.inputs.spec import dump_spec, loads_spec
from gpc_verify.run import pipeline
from gpc_verify.run.pipeline import simulate_spec
from gpc_verify.run.sim_result import SimResult
from gpc_verify.search import cases as FC
from gpc_verify.search import falsify as F
from gpc_verify.search import margins as FM
from gpc_verify.search import properties as FP
from gpc_verify.search.reproducible import controlled, settings_for

from ._outcomes import combine

PKG = package_dir()
COUNTEREXAMPLES = PKG / KINDS["counterexample"]
EXAMPLES = PKG / KINDS["example"]
_TINY = 1e-300


# ======================================================================================
# runs of spec files (stored counterexamples, bundled examples)
# ======================================================================================


def _simulate_spec(spec: Any) -> tuple[Any, SimResult]:
    """The CLI's path (``gpc-verify simulate``): design_for_spec + simulate with the spec's tolerances,
    tracking every pair's weight (the per-pair checks below read them)."""
    with np.errstate(all="ignore"):
        return simulate_spec(spec)


def spec_run(ctx: Context, path: Path) -> dict[str, Any]:
    """Re-simulate a spec file (once per process, :mod:`gpc_verify.run.pipeline`): spec, design, sim,
    TOML text, command."""
    path = Path(path)

    def run() -> dict[str, Any]:
        r = pipeline.run_file(path)
        # a bundled file is named by its locator, which works from any directory
        where = locator(path) or str(path)
        return {"path": where, "spec": r.spec, "design": r.design, "sim": r.simulation,
                "case": FC.case_from_spec(r.spec), "toml": r.text, "command": f"gpc-verify simulate {where}"}
    return ctx.cached(f"traj.spec.{path}", run)


def stored(ctx: Context, name: str) -> dict[str, Any]:
    """A stored counterexample ``gpc_verify/counterexamples/<name>.toml``, re-simulated."""
    return spec_run(ctx, COUNTEREXAMPLES / f"{name}.toml")


def example(ctx: Context, name: str) -> dict[str, Any]:
    """A bundled example ``gpc_verify/examples/<name>.toml``, re-simulated."""
    return spec_run(ctx, EXAMPLES / f"{name}.toml")


def spec_text_run(toml_text: str) -> dict[str, Any]:
    """Simulate a spec given as TOML text (e.g. a property's counterexample), through the CLI path."""
    spec = loads_spec(toml_text)
    design, sim = _simulate_spec(spec)
    return {"path": None, "spec": spec, "design": design, "sim": sim, "case": FC.case_from_spec(spec),
            "toml": toml_text, "command": None}


def cex_record(run: dict[str, Any], **numbers: Any) -> dict[str, Any]:
    """The counterexample evidence of a refutation by a simulated run."""
    return jsonable({"spec_path": run["path"], "spec_toml": run["toml"], "command": run["command"],
                     "design": {"method": run["design"].method, "gamma": run["design"].gamma,
                                "epsilon": run["design"].epsilon, "ok": run["design"].ok},
                     **numbers})


def converged_ratio(sim: SimResult) -> float:
    return float(sim.disagreement[-1]) / max(float(sim.disagreement[0]), _TINY)


# ======================================================================================
# random cases (hypothesis strategies of gpc_verify.search.cases), simulated once
# ======================================================================================


def draw_cases(strategy: Any, n: int, seed: int) -> list[FC.Case]:
    """``n`` cases drawn from a hypothesis strategy (generation phase only, seeded, no database)."""
    out: list[FC.Case] = []

    @settings_for(n, (Phase.generate,))
    @hypothesis_seed(seed)
    @given(strategy)
    def run(case: FC.Case) -> None:
        out.append(case)

    with controlled():   # the draws depend on the seed only (install mode, cwd, pytest)
        run()
    return out[:n]


def random_runs(ctx: Context, key: str, strategy: Callable[[], Any], n: int, seed: int) -> dict[str, Any]:
    """Draw and simulate ``n`` cases (cached under ``key``). Returns ``runs`` (case, design, sim)
    and ``skipped`` (out of scope / failed runs, with the falsifier's status)."""
    def make() -> dict[str, Any]:
        runs: list[tuple[FC.Case, Any, SimResult]] = []
        skipped: dict[str, int] = {}
        for case in draw_cases(strategy(), n, seed):
            # no wall-clock limit here: a time-out would make the case set (and the verdict) depend on
            # the machine's load; the ledger must give the same verdicts for the same seed
            r = FM.run_case(case, samples_per_interval=8, time_limit=None, pair_weights=True)  # per-pair checks below
            if isinstance(r, FM.Evaluation):
                skipped[r.status] = skipped.get(r.status, 0) + 1
                continue
            runs.append((case, *r))
        return {"runs": runs, "skipped": skipped, "seed": seed, "drawn": n}
    return ctx.cached(f"traj.random.{key}.{n}.{seed}", make)


def seed_for(ctx: Context, salt: str) -> int:
    return int(ctx.rng(salt).integers(1 << 31))


def claim_counts(claim: str, runs: Sequence[tuple[FC.Case, Any, SimResult]]) -> dict[str, Any]:
    """Score one falsifier claim on already simulated runs: counts, worst margin, worst failing case."""
    cl = FM.CLAIMS[claim]
    res: dict[str, Any] = {"cases": 0, "failed": 0, "undecided": 0, "out_of_scope": 0, "worst_margin": math.inf,
                           "worst": None}
    for case, design, sim in runs:
        if case.method not in cl.methods or (cl.linear_only and case.f is not None):
            res["out_of_scope"] += 1
            continue
        ev = FM.score(cl, case, design, sim)
        if not ev.decided:
            res["undecided"] += 1
            continue
        res["cases"] += 1
        if ev.margin < res["worst_margin"]:
            res["worst_margin"] = ev.margin
        if ev.margin < -cl.tolerance:
            res["failed"] += 1
            if res["worst"] is None or ev.margin < res["worst"]["margin"]:
                res["worst"] = {"margin": ev.margin, "spec_toml": dump_spec(case.spec_dict()), "details": ev.details}
    res["tolerance"] = cl.tolerance
    return res


def property_part(ctx: Context, name: str, n_ci: int, n_thorough: int, salt: str) -> tuple[Outcome, Any]:
    """``falsify.run_property(name, n, seed)`` as an outcome (counts, worst margin, counterexample spec)."""
    seed = seed_for(ctx, salt)
    n = ctx.n_cases(n_ci, n_thorough)
    rep = ctx.cached(f"traj.prop.{name}.{n}.{seed}", lambda: FP.run_property(name, n, seed))
    cex = None
    if rep.counterexample is not None:
        cex = {"spec_toml": dump_spec(rep.counterexample),
               "command": None,
               "found_by": f"gpc_verify.search.properties.run_property({name!r}, {n}, seed={seed})",
               "margin": rep.worst_margin, "details": rep.details.get("counterexample_details")}
    ev = Evidence(method=f"falsify.run_property({name!r}, n_cases={n}, seed={seed}): {rep.description}",
                  cases=rep.cases, failures=rep.failed, tolerance=rep.tolerance, seed=seed, counterexample=cex,
                  details={"passed": rep.passed, "inconclusive": rep.inconclusive, "skipped": rep.skipped,
                           "worst_margin": rep.worst_margin, "statuses": rep.details.get("statuses"),
                           "worst_details": rep.details.get("worst_details")})
    return (Outcome(rep.verdict, ev, f"property {name}: {rep.cases} case(s), {rep.failed} failed, "
                                     f"{rep.inconclusive} inconclusive, worst margin {rep.worst_margin:.3g}"), rep)


def counts_part(claim: str, rr: dict[str, Any], what: str) -> Outcome:
    """An outcome from :func:`claim_counts` on the cached random runs ``rr``."""
    c = claim_counts(claim, rr["runs"])
    cex = None
    if c["worst"] is not None:
        cex = {"spec_toml": c["worst"]["spec_toml"], "command": None,
               "margin": c["worst"]["margin"], "details": jsonable(c["worst"]["details"])}
    ev = Evidence(method=f"falsifier claim {claim!r} scored on {len(rr['runs'])} simulated random case(s) ({what})",
                  cases=c["cases"], failures=c["failed"], tolerance=c["tolerance"], seed=rr["seed"], counterexample=cex,
                  details={"undecided": c["undecided"], "out_of_scope": c["out_of_scope"],
                           "worst_margin": c["worst_margin"], "skipped_at_design": rr["skipped"]})
    v = verdict_from_counts(c["cases"], c["failed"], c["undecided"])
    return Outcome(v, ev, f"{claim} on {c['cases']} random {what} case(s): {c['failed']} failed, "
                          f"worst margin {c['worst_margin']:.3g}")


def falsify_part(ctx: Context, claim: str, budget_ci: int, budget_thorough: int, salt: str,
                 space: Any = None) -> Outcome:
    """A small targeted search with :func:`gpc_verify.search.falsify.falsify` (budget by profile)."""
    seed = seed_for(ctx, salt)
    budget = ctx.n_cases(budget_ci, budget_thorough)
    fr = ctx.cached(f"traj.falsify.{claim}.{budget}.{seed}.{salt}",
                    lambda: F.falsify(claim, budget=budget, seed=seed, space=space, optimizer=budget >= 20))
    decided = int(fr.details.get("statuses", {}).get("ok", 0))
    cex = None
    if fr.refuted and fr.counterexample_spec is not None:
        cex = {"spec_toml": dump_spec(fr.counterexample_spec),
               "command": None, "margin": fr.best_margin}
    ev = Evidence(method=f"falsify({claim!r}, budget={budget}, seed={seed}) ({fr.method})", cases=decided,
                  failures=int(fr.refuted), tolerance=fr.tolerance, seed=seed, counterexample=cex,
                  details={"best_margin": fr.best_margin, "evaluations": fr.evaluations,
                           "statuses": fr.details.get("statuses")})
    if fr.refuted:
        v = Verdict.REFUTED
    else:
        v = Verdict.HOLDS if (decided > 0 and math.isfinite(fr.best_margin)) else Verdict.INCONCLUSIVE
    return Outcome(v, ev, f"falsify {claim}: {fr.evaluations} evaluation(s), best margin {fr.best_margin:.3g}, "
                          f"refuted={fr.refuted}")


def merge(parts: dict[str, Outcome], method: str, summary_prefix: str = "",
          extra: dict[str, Any] | None = None) -> Outcome:
    """Conjunction of parts; the first refuted part with a ``spec_toml`` counterexample provides it."""
    verdict = combine(*(o.verdict for o in parts.values()))
    cex = None
    for name, o in parts.items():
        c = o.evidence.counterexample
        if o.verdict == Verdict.REFUTED and c is not None and (
                cex is None or ("spec_toml" in c and "spec_toml" not in cex)):
            cex = {"part": name, **c}
            if "spec_toml" in c:
                break
    tols = [o.evidence.tolerance for o in parts.values() if o.evidence.tolerance is not None]
    seeds = [o.evidence.seed for o in parts.values() if o.evidence.seed is not None]
    ev = Evidence(method=method, cases=sum(o.evidence.cases or 0 for o in parts.values()),
                  failures=sum(o.evidence.failures for o in parts.values()),
                  tolerance=max(tols) if tols else None, seed=seeds[0] if seeds else None, counterexample=cex,
                  details={"parts": {k: {"verdict": o.verdict.value, "summary": o.summary, **o.evidence.to_json()}
                                     for k, o in parts.items()}, **(extra or {})})
    return Outcome(verdict, ev, summary_prefix + "; ".join(f"{k}: {o.verdict.value}" for k, o in parts.items()))


def run_claim_part(run: dict[str, Any], claim: str) -> Outcome:
    """A falsifier claim's margin on one re-simulated spec run (stored counterexample or example)."""
    cl = FM.CLAIMS[claim]
    ev = FM.score(cl, run["case"], run["design"], run["sim"])
    if not ev.decided:
        return Outcome(Verdict.INCONCLUSIVE, Evidence(method=f"claim {claim!r} on {run['path']}", cases=0,
                                                      tolerance=cl.tolerance, details=jsonable(ev.details)),
                       f"{claim} undecided on {run['path']} ({ev.status})")
    return single_run_outcome(not ev.violated, run, cl.tolerance,
                              f"falsifier claim {claim!r} (margin, tolerance {cl.tolerance:g}) "
                              f"on the re-simulated {run['path']}",
                              f"{claim} on {run['path']}: margin {ev.margin:.3g}", {"margin": ev.margin, **ev.details})


def single_run_outcome(ok: bool, run: dict[str, Any], tolerance: float, method: str, summary: str,
                       numbers: dict[str, Any]) -> Outcome:
    """Verdict of a claim checked on one re-simulated spec: refuted with the spec as counterexample."""
    ev = Evidence(method=method, cases=1, failures=int(not ok), tolerance=tolerance,
                  counterexample=None if ok else cex_record(run, **numbers),
                  details={"spec_path": run["path"], "command": run["command"], **jsonable(numbers)})
    return Outcome(Verdict.HOLDS if ok else Verdict.REFUTED, ev, summary)


# ======================================================================================
# the quantities of the proof, recomputed from a run
# ======================================================================================


def v_jumps_recomputed(case: FC.Case, design: Any, sim: SimResult) -> list[dict[str, float]]:
    """V's jump at every switching instant from the formula
    ``Delta V = (2 gamma / N) sum_added (w_old - 1) - sum_removed (w - 1)^2`` (reset rule of
    Section II, V of (10) in the simulator's normalization), next to the simulator's jump."""
    if sim.V is None or design.gamma is None:
        return []
    out = []
    for m, jmp in enumerate(sim.V_jumps, start=1):
        a = int(np.flatnonzero(sim.interval == m - 1)[-1])
        gp, gn = set(case.graphs[sim.signal[m - 1]]), set(case.graphs[sim.signal[m]])
        # edges of the switching set are tracked in every simulation mode
        removed = float(np.sum((sim.edge_weights(sorted(gp - gn))[a] - 1.0) ** 2))
        added = float(np.sum(sim.edge_weights(sorted(gn - gp))[a] - 1.0))
        formula = 2.0 * float(design.gamma) / case.n * added - removed
        out.append({"t": jmp["t"], "formula": formula, "simulated": jmp["after"] - jmp["before"],
                    "reset_term": 2.0 * float(design.gamma) / case.n * added, "removed_term": removed})
    return out


def eq16_corrected_margin(sim: SimResult) -> dict[str, Any] | None:
    """``RHS - LHS`` of ``J_xh <= -gamma int_0^h sum x~^T RBB^TR x~ + V(0) - V(h)`` at every sample
    (``gamma int ... = J*_x(t)(h)`` of the simulator, with ``R B B^T R``)."""
    if sim.V is None or sim.J_star_xt is None:
        return None
    rhs = -sim.J_star_xt + sim.V[0] - sim.V
    gap = rhs - sim.J_x
    scale = max(float(sim.V[0]), float(np.max(np.abs(sim.J_x))), _TINY)
    k = int(np.argmin(gap))
    return {"min_gap": float(gap[k]), "relative": float(gap[k]) / scale, "t": float(sim.t[k]),
            "J_xh": float(sim.J_x[k]), "rhs": float(rhs[k]), "V0": float(sim.V[0]), "Vh": float(sim.V[k]),
            "gamma_int": float(sim.J_star_xt[k]), "scale": scale,
            "V_jumps_up_to_t": float(sum(max(0.0, j["after"] - j["before"])
                                   for j in sim.V_jumps if j["t"] <= sim.t[k]))}


def weight_reset_record(case: FC.Case, sim: SimResult) -> dict[str, Any]:
    """Per pair: ``sup w`` over the run (the smallest valid gamma_ik), final w, and the time of the sup;
    the pair with the largest ``sup - final`` and whether it was reset after its peak. Pairs that are
    not tracked individually (the simulator's default) are never reset, so their ``sup - final`` is 0."""
    W = sim.w_tracked
    sup = W.max(axis=0)
    final = W[-1]
    gaps = sup - final
    p = int(np.argmax(gaps))
    I = [i for i, _ in sim.tracked_pairs]
    K = [k for _, k in sim.tracked_pairs]
    k_sup = int(np.argmax(W[:, p]))
    drops = [float(sim.t[j + 1]) for j in range(len(sim.t) - 1)
             if sim.t[j + 1] == sim.t[j] and W[j + 1, p] < W[j, p] and j >= k_sup]
    return {"pair": [int(I[p]) + 1, int(K[p]) + 1], "sup_w": float(sup[p]), "final_w": float(final[p]),
            "t_sup": float(sim.t[k_sup]), "reset_after_peak_at": drops[:5], "reset_after_peak": bool(drops),
            "sum_pairs_sup_minus_final": float(np.sum(gaps)),
            "sum_ordered_pairs_sup_minus_final": 2.0 * float(np.sum(gaps))}


def eq20_sides(case: FC.Case, design: Any, sim: SimResult) -> dict[str, Any]:
    """Both sides of (20) over ordered pairs: ``sum (gamma_ik - w_ik(0))`` with gamma_ik = sup w and
    ``sum int w'`` computed two ways: from the sampled weights (sum of the increments within each
    switching interval, resets excluded) and as ``2N int sum_i e_i^T K_w e_i`` (= 2N J*_x(t)/gamma when
    R B B^T R = K_w). Untracked pairs (the simulator's default) are never reset: their weights' total
    growth ``sim.untracked_growth`` enters both sides."""
    W = sim.w_tracked
    U = np.zeros(len(sim.t)) if sim.untracked_growth is None else sim.untracked_growth
    lhs = 2.0 * (float(np.sum(W.max(axis=0) - W[0])) + float(U[-1] - U[0]))
    inc = 0.0
    for m in np.unique(sim.interval):
        pos = np.flatnonzero(sim.interval == m)
        inc += float(np.sum(W[pos[-1]] - W[pos[0]])) + float(U[pos[-1]] - U[pos[0]])
    rhs_w = 2.0 * inc
    R = design.R
    kw_equal = R is not None and np.allclose(R @ case.B @ case.B.T @ R, design.K_w, rtol=1e-9,
                                             atol=1e-12 * max(1.0, float(np.max(np.abs(design.K_w)))))
    rhs_acc = (2.0 * case.n * float(sim.J_star_xt[-1]) / float(design.gamma)
               if (kw_equal and sim.J_star_xt is not None) else None)
    return {"lhs_sum_gamma_minus_w0": lhs, "rhs_sum_int_wdot_from_weights": rhs_w,
            "rhs_2N_int_xLKx_from_Jstar_xt": rhs_acc, "RBB^TR == K_w": bool(kw_equal),
            "difference_rhs_minus_lhs": rhs_w - lhs}


def weight_growth(sim: SimResult) -> dict[str, float]:
    """Largest weight and its growth over the last quarter of the horizon (relative to the max before)."""
    W = sim.w_tracked
    T = float(sim.t[-1])
    early = W[sim.t < 0.75 * T]
    late = W[sim.t >= 0.75 * T]
    m_early = float(early.max()) if early.size else 1.0
    m_late = float(late.max()) if late.size else m_early
    return {"max_weight": float(W.max()), "max_before_last_quarter": m_early, "max_last_quarter": m_late,
            "relative_growth_last_quarter": max(0.0, m_late - m_early) / max(m_early, _TINY), "horizon": T}


def consensus_envelopes(run: dict[str, Any]) -> dict[str, Any]:
    """Disagreement envelope (max over the last switching period) at ``h = T/2`` and ``2h = T`` of one
    run, the ratio, and the monodromy radius of the linearization at consensus where it applies."""
    sim, spec = run["sim"], run["spec"]
    T = float(sim.t[-1])
    topo = spec.topology
    # window: one period of a periodic signal; for a random signal, as many intervals as graphs
    n_iv = len(topo.graphs) if getattr(topo, "random", False) else len(topo.signal)
    period = float(topo.dwell) * max(1, n_iv)

    def env(h: float) -> float:
        m = (sim.t > h - period - 1e-12) & (sim.t <= h + 1e-12)
        return float(sim.disagreement[m].max())

    d0 = float(sim.disagreement[0])
    e1, e2 = env(T / 2), env(T)
    rho = FM.consensus_monodromy_radius(run["case"], run["design"])
    return {"h": T / 2, "2h": T, "period": period, "envelope_h": e1, "envelope_2h": e2, "ratio": e2 / max(e1, _TINY),
            "initial_disagreement": d0, "envelope_2h_over_initial": e2 / max(d0, _TINY),
            "monodromy_radius": rho, "max_weight": sim.max_weight}


def consensus_refuted(env: dict[str, Any]) -> bool:
    """Consensus fails on the run: the disagreement is not near zero at 2h and it does not decay from h to
    2h (ratio >= NON_DECAY_RATIO), or the linearization at consensus of the period map is unstable."""
    not_small = env["envelope_2h_over_initial"] > tolerances.CONSENSUS_THRESHOLD
    non_decay = env["ratio"] >= tolerances.NON_DECAY_RATIO
    unstable = env["monodromy_radius"] is not None and env["monodromy_radius"] > 1.0 + 1e-9
    return bool(not_small and (non_decay or unstable))


def consensus_stored_part(ctx: Context, name: str) -> Outcome:
    run = stored(ctx, name)
    env = consensus_envelopes(run)
    bad = consensus_refuted(env)
    return single_run_outcome(
        not bad, run, tolerances.NON_DECAY_RATIO,
        f"re-simulate {run['path']} (CLI path); refuted iff envelope(2h)/initial > "
        f"{tolerances.CONSENSUS_THRESHOLD:g} and (envelope(2h)/envelope(h) >= {tolerances.NON_DECAY_RATIO} or "
        f"monodromy radius > 1); envelope = max disagreement over the last switching period",
        (f"{run['path']}: disagreement envelope {env['envelope_h']:.4g} at h={env['h']:g}, {env['envelope_2h']:.4g} at "
         f"2h={env['2h']:g} (ratio {env['ratio']:.4f}), monodromy radius {env['monodromy_radius']}") +
        (" -> consensus fails" if bad else " -> no failure shown"), env)


def jstar_stored_part(ctx: Context, name: str, which: str) -> Outcome:
    """:func:`jstar_part` on the stored counterexample ``name``."""
    return jstar_part(ctx, stored(ctx, name), which)


def jstar_part(ctx: Context, run: dict[str, Any], which: str) -> Outcome:
    """``J_x(h) <= J*(h)`` (``which = 'theorem'``) or ``<= J*_cor(h)`` (``'corollary'``) on a re-simulated
    spec run, from the run's arrays (the J accumulators are ODE states)."""
    sim = run["sim"]
    Js = sim.J_star if which == "theorem" else sim.J_star_corollary
    tol = tolerances.J_TOL
    diff = (Js - sim.J_x) / np.maximum(np.abs(Js), _TINY)
    k = int(np.argmin(diff))
    ratio = converged_ratio(sim)
    nums: dict[str, Any] = {"J_x_final": float(sim.J_x[-1]), f"J_star_{which}_final": float(Js[-1]),
                            "t_worst": float(sim.t[k]), "J_x_worst": float(sim.J_x[k]), "J_star_worst": float(Js[k]),
                            "relative_margin_worst": float(diff[k]), "relative_margin_final": float(diff[-1]),
                            "disagreement_ratio_final": ratio, "converged": ratio <= tolerances.CONVERGED_RATIO,
                            "J_star_theorem_final": None if sim.J_star is None else float(sim.J_star[-1])}
    bad = bool(diff[k] < -tol)
    lbl = "J*" if which == "theorem" else "J*_cor"
    return single_run_outcome(
        not bad, run, tol,
        f"re-simulate {run['path']} (CLI path); relative margin (J* - J_x)/J* at every sample, tolerance {tol:g}",
        f"{run['path']}: J_x = {sim.J_x[-1]:.4g} vs {lbl} = {Js[-1]:.4g} at h = {sim.t[-1]:g} (worst relative margin "
        f"{diff[k]:.3g} at t = {sim.t[k]:g}; converged: {ratio <= tolerances.CONVERGED_RATIO})", nums)


def statement_outcome(consensus: Outcome, jbound: Outcome, name: str) -> Outcome:
    """Definition 1: consensus AND J_x <= J*; refuted when either part is refuted (says which)."""
    parts = {"consensus (lim x_i - x_k = 0)": consensus, "cost bound J_x <= J*": jbound}
    out = merge(parts, "conjunction of the trajectory obligations for consensus and for the cost bound "
                       "(Definition 1: adaptively guaranteed-performance consensualizable)", f"{name}: ")
    failing = [k for k, o in parts.items() if o.verdict == Verdict.REFUTED]
    holding = [k for k, o in parts.items() if o.verdict in (Verdict.HOLDS, Verdict.PROVED)]
    out.evidence.details["failing_parts"] = failing
    out.evidence.details["holding_parts"] = holding
    if failing:
        out.summary = f"{name}: fails through {', '.join(failing)}" + (
            f"; holds: {', '.join(holding)}" if holding else "")
    return out


def vmonotone_outcome(ctx: Context, prop: tuple[Outcome, Any] | None, rr: dict[str, Any] | None,
                      stored_names: Sequence[str], what: str) -> Outcome:
    """V non-increasing over the whole run: the property/claim counts plus the case with the largest
    jump among the stored runs and the property's counterexample, with the jump formula recomputed."""
    parts: dict[str, Outcome] = {}
    candidates: list[dict[str, Any]] = []
    if prop is not None:
        parts["property v_nonincreasing"] = prop[0]
        if prop[1].counterexample is not None:
            candidates.append(spec_text_run(dump_spec(prop[1].counterexample)))
    if rr is not None:
        parts[f"random {what} cases"] = counts_part("v_nonincreasing", rr, what)
        c = claim_counts("v_nonincreasing", rr["runs"])
        if c["worst"] is not None:
            candidates.append(spec_text_run(c["worst"]["spec_toml"]))
    candidates += [stored(ctx, n) for n in stored_names]
    best = None
    for run in candidates:
        js = v_jumps_recomputed(run["case"], run["design"], run["sim"])
        if not js:
            continue
        j = max(js, key=lambda r: r["simulated"])
        if best is None or j["simulated"] > best[1]["simulated"]:
            best = (run, j, js)
    if best is not None:
        run, j, js = best
        V0 = float(run["sim"].V[0])
        err = max(abs(r["formula"] - r["simulated"]) for r in js) / max(V0, _TINY)
        inc = j["simulated"] / max(V0, _TINY)
        consistent = err <= tolerances.V_BOOKKEEPING_TOL
        bad = inc > tolerances.V_TOL and consistent
        nums = {"largest_jump": j, "V0": V0, "relative_jump": inc, "jump_formula_max_relative_error": err,
                "jump_formula": "Delta V = (2 gamma/N) sum_added (w_old - 1) - sum_removed (w - 1)^2",
                "increasing_jumps": int(sum(r["simulated"] > tolerances.V_TOL * V0 for r in js)),
                "switching_instants": len(js)}
        parts["largest jump (formula recomputed)"] = single_run_outcome(
            not bad, run, tolerances.V_TOL,
            f"largest V jump over the candidate runs, relative to V(0), tolerance {tolerances.V_TOL:g}; jump "
            f"formula must match the simulator within {tolerances.V_BOOKKEEPING_TOL:g}",
            f"largest jump +{j['simulated']:.4g} at t = {j['t']:g} (formula {j['formula']:.4g}; V(0) = {V0:.4g})", nums)
        if not consistent:
            parts["largest jump (formula recomputed)"] = Outcome(
                Verdict.INCONCLUSIVE, parts["largest jump (formula recomputed)"].evidence,
                f"jump formula disagrees with the simulator's V (relative error {err:.3g})")
    # the largest-jump part first: its run is the counterexample of a refutation
    ordered = {k: parts[k] for k in sorted(parts, key=lambda k: not k.startswith("largest jump"))}
    return merge(ordered, f"V of (10) along switched trajectories ({what}): counts and the largest jump",
                 "V non-increasing: ")


def as_runs(ctx: Context, examples: Sequence[str] = (), stored_names: Sequence[str] = (),
            rr: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """Bundled examples, stored counterexamples and cached random runs as uniform run records."""
    out = [example(ctx, n) for n in examples] + [stored(ctx, n) for n in stored_names]
    for case, design, sim in (rr["runs"] if rr else []):
        out.append({"path": None, "spec": None, "design": design, "sim": sim, "case": case,
                    "toml": dump_spec(case.spec_dict()),
                    "command": None})
    return out


def multi_run_outcome(runs: Sequence[dict[str, Any]], fn: Callable[[dict[str, Any]], tuple[str, bool, dict[str, Any]]],
                      tolerance: float, method: str, what: str, seed: int | None = None,
                      worst_key: str | None = None) -> Outcome:
    """Check ``fn(run) -> (status, violated, numbers)`` on every run; status ``"skip"`` excludes a run
    outside the claim's hypotheses (the reason is recorded), status ``"inaccurate"`` records a run
    whose own cross-check failed: it is not counted as a case and makes a verdict that would hold
    inconclusive (:func:`gpc_verify.core.verdict.verdict_from_counts`). The counterexample is the
    failing run with the most negative ``numbers[worst_key]`` (or the first failing run)."""
    cases, fails, skipped, rows = 0, [], [], []
    inaccurate: list[dict[str, Any]] = []
    for run in runs:
        status, bad, nums = fn(run)
        label = run["path"] or (run["case"].title or "random case")
        if status == "skip":
            skipped.append({"run": label, **jsonable(nums)})
            continue
        if status == "inaccurate":
            inaccurate.append({"run": label, **jsonable(nums)})
            continue
        cases += 1
        rows.append({"run": label, "violated": bad, **jsonable(nums)})
        if bad:
            fails.append((run, nums))
    cex = None
    if fails:
        key = (lambda rn: rn[1].get(worst_key, 0.0)) if worst_key else (lambda rn: 0.0)
        run, nums = min(fails, key=key) if worst_key else fails[0]
        cex = cex_record(run, **nums)
    ev = Evidence(method=method, cases=cases, failures=len(fails), tolerance=tolerance, seed=seed, counterexample=cex,
                  details={"runs": rows[:12], "skipped": skipped[:12], "n_skipped": len(skipped),
                           **({"inaccurate": inaccurate[:12], "n_inaccurate": len(inaccurate)} if inaccurate else {})})
    v = verdict_from_counts(cases, len(fails), len(inaccurate))
    return Outcome(v, ev, f"{what}: {len(fails)} of {cases} run(s) violate it (tol {tolerance:g})"
                          + (f", {len(skipped)} excluded" if skipped else "")
                          + (f", {len(inaccurate)} failed their cross-check" if inaccurate else ""))
