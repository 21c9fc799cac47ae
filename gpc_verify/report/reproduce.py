"""Reproduction and audit of the paper's Section V (Examples 1 and 2).

For every number and claim of Section V, a :class:`Row` gives the published value, the value the
suite recomputes, the method, the difference, and a verdict:

* **reproduced** -- equal to the printed digits (half a unit of the last printed digit);
* **consistent** -- not unique, but the suite exhibits a certificate that yields it (e.g. an ``R``
  with ``B^T R = K_u`` satisfying the theorem's inequality);
* **not reproducible** -- depends on what the paper does not give (Fig. 1, the solver's objective);
* **contradicted** -- the suite's computation is incompatible with the published value.

Published numbers are read from the ``[published]`` sections of the bundled example specs and are
only ever compared against.

Fig. 1 (the switching set) is missing from the paper's source. The bundled examples use one
documented reconstruction; :func:`reproduce` also runs the examples over many random
reconstructions (four random connected graphs on six nodes, a random signal with interval 0.5 s)
and reports distributions and which conclusions hold for every reconstruction tried.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.core.solverlog import capture, describe, summarize
from gpc_verify.core.tolerances import CONSENSUS_RATIO, CONVERGENCE_RTOL
from gpc_verify.core.verdict import jsonable
from gpc_verify.design.methods import audit_given, design_for_spec, xi_hat
from gpc_verify.inputs.model import Topology, is_connected
from gpc_verify.inputs.resources import bundled_path
from gpc_verify.inputs.spec import Spec
from gpc_verify.report.figures import PAPER_FIGURES, Figure, fig_histograms, simulation_figures
from gpc_verify.run import pipeline

REPRODUCED, CONSISTENT, NOT_REPRODUCIBLE, CONTRADICTED = (
    "reproduced", "consistent", "not reproducible", "contradicted")

#: horizon of the audit runs (long enough for J* integrals to settle on the examples)
AUDIT_HORIZON = 30.0


@dataclass
class Row:
    """One audited number or claim of Section V."""

    example: str
    quantity: str
    published: Any
    recomputed: Any
    difference: float | None
    method: str
    verdict: str
    note: str = ""
    tolerance: float | None = None
    solver: dict[str, Any] | None = None
    """Name, version and status of the solver behind the recomputed value, when one ran."""

    def to_json(self) -> dict[str, Any]:
        return jsonable({"example": self.example, "quantity": self.quantity, "published": self.published,
                         "recomputed": self.recomputed, "difference": self.difference,
                         "method": self.method, "verdict": self.verdict, "note": self.note,
                         "tolerance": self.tolerance, "solver": self.solver})


@dataclass
class Reproduction:
    rows: list[Row]
    reconstruction: str
    distribution: dict[str, Any]
    conclusions: list[str]
    figures: list[Figure]
    profile: str
    seed: int
    seconds: float = 0.0
    figure_paths: list[str] = field(default_factory=list)
    solvers: dict[str, Any] | None = None
    """Every solver run of the reproduction, summarized (names, versions, statuses with counts)."""

    def to_json(self, include_svg: bool = True) -> dict[str, Any]:
        return jsonable({
            "rows": [r.to_json() for r in self.rows],
            "solvers": self.solvers,
            "reconstruction": self.reconstruction,
            "distribution": self.distribution,
            "conclusions": self.conclusions,
            "figures": [f.to_json(include_svg) for f in self.figures],
            "figure_paths": self.figure_paths,
            "profile": self.profile,
            "seed": self.seed,
            "seconds": round(self.seconds, 2),
        })

    def table(self) -> str:
        """A plain-text audit table."""
        lines = [f"{'example':<18} {'quantity':<44} {'verdict':<17} difference   note"]
        for r in self.rows:
            diff = "" if r.difference is None else f"{r.difference:.3g}"
            lines.append(f"{r.example:<18} {r.quantity[:44]:<44} {r.verdict:<17} {diff:<12} {r.note}")
        lines.append("")
        lines.append("Fig. 1: " + self.reconstruction)
        for c in self.conclusions:
            lines.append("  - " + c)
        if self.figure_paths:
            lines.append("figures: " + ", ".join(self.figure_paths))
        lines.append(f"profile {self.profile}, seed {self.seed}, {self.seconds:.1f} s")
        return "\n".join(lines)


# --------------------------------------------------------------------------------------
# printed-digit comparison
# --------------------------------------------------------------------------------------


def printed_unit(values: Any) -> float:
    """Unit of the last printed digit of a published number or matrix.

    Non-integers: ``10**-decimals`` of their shortest repr, the largest count over all entries
    (a matrix printed to 4 decimals has unit 1e-4 even where an entry like 0.4610 reads 0.461).
    Integer-valued floats such as 41478.0 (printed 4.1478e4) or 159530.0 (printed 15.953e4): the
    unit of the last non-zero digit.
    """
    arr = np.atleast_1d(np.asarray(values, float)).ravel()
    best = None
    for v in arr:
        if v == 0:
            continue
        s = repr(float(v))
        if "e" in s or "E" in s:
            mant, exp = s.lower().split("e")
            dec = len(mant.split(".")[1].rstrip("0")) if "." in mant else 0
            unit = 10.0 ** (int(exp) - dec)
        elif float(v).is_integer():
            digits = str(int(abs(v)))
            unit = 10.0 ** (len(digits) - len(digits.rstrip("0")))
        else:
            unit = 10.0 ** -len(s.split(".")[1])
        best = unit if best is None else min(best, unit)
    return 1.0 if best is None else best


def _max_abs_diff(a: Any, b: Any) -> float:
    return float(np.max(np.abs(np.asarray(a, float) - np.asarray(b, float))))


def _matches_printed(published: Any, recomputed: Any) -> tuple[bool, float, float]:
    tol = 0.5 * printed_unit(published) * (1 + 1e-9)
    diff = _max_abs_diff(published, recomputed)
    return diff <= tol, diff, tol


# --------------------------------------------------------------------------------------
# runs
# --------------------------------------------------------------------------------------


def _pipeline(name: str) -> pipeline.SpecRun:
    """A bundled example's pipeline (parsed and designed once per process)."""
    return pipeline.run_file(bundled_path("example", name))


def _example(name: str) -> Spec:
    return _pipeline(name).spec


def random_reconstruction(rng: np.random.Generator, n: int = 6, m: int = 4, p: float = 0.4) -> list[tuple]:
    """``m`` random connected graphs on ``n`` nodes (G(n, p) conditioned on connectivity)."""
    graphs: list[tuple] = []
    while len(graphs) < m:
        g = nx.gnp_random_graph(n, p, seed=int(rng.integers(2**31)))
        edges = tuple(sorted((min(a, b), max(a, b)) for a, b in g.edges()))
        if edges and is_connected(n, edges):
            graphs.append(edges)
    return graphs


@dataclass
class _Case:
    label: str
    run: pipeline.SpecRun   # the example's pipeline: its spec, its design, its tolerances and reset rule
    bound: str = "J_star"   # which J* the paper publishes for this case: "J_star" or "J_star_corollary"


def _run(case: _Case, topology: Topology, horizon: float) -> Any:
    """The example's run on ``topology`` up to ``horizon``, through its pipeline (every pair's weight tracked)."""
    return case.run.simulate(topology=topology, horizon=horizon, pair_weights=True)


def _summary(sim: Any) -> dict[str, Any]:
    t = sim.t
    q = np.searchsorted(t, 0.75 * t[-1])
    jx_end = float(sim.J_x[-1])
    jx_q = float(sim.J_x[q])
    converged = (jx_end - jx_q) <= CONVERGENCE_RTOL * max(jx_end, 1e-300)
    ok_theorem = None if sim.J_star is None else bool(np.all(sim.J_x <= sim.J_star * (1 + 1e-9) + 1e-9))
    ok_cor = None
    if sim.J_star_corollary is not None:
        ok_cor = bool(np.all(sim.J_x <= sim.J_star_corollary * (1 + 1e-9) + 1e-9))
    dis0 = float(sim.disagreement[0])
    ups = [j for j in sim.V_jumps if j["after"] is not None and j["before"] is not None
           and j["after"] > j["before"] + 1e-9 * max(1.0, abs(j["before"]))]
    return {
        "J_x": jx_end, "J_x_converged": bool(converged),
        "J_star": None if sim.J_star is None else float(sim.J_star[-1]),
        "J_star_x0": sim.J_star_x0,
        "J_star_corollary": None if sim.J_star_corollary is None else float(sim.J_star_corollary[-1]),
        "Jx_le_Jstar": ok_theorem, "Jx_le_Jstar_corollary": ok_cor,
        "consensus": bool(sim.disagreement[-1] <= CONSENSUS_RATIO * dis0),
        "disagreement_ratio": float(sim.disagreement[-1] / dis0) if dis0 > 0 else 0.0,
        "V_increasing_jumps": len(ups), "switches": len(sim.V_jumps),
        "max_weight": float(np.max(sim.w_tracked)) if sim.w_tracked.size else 1.0,
    }


# --------------------------------------------------------------------------------------
# the audit
# --------------------------------------------------------------------------------------


def reproduce(profile: str = "ci", seed: int = 20261214, figures_dir: Path | None = None,
              n_reconstructions: int | None = None) -> Reproduction:
    """Recompute and audit every number of Section V (see :func:`_reproduce`); the solvers that
    ran are recorded in ``Reproduction.solvers``."""
    with capture() as runs:
        rep = _reproduce(profile, seed, figures_dir, n_reconstructions)
    rep.solvers = summarize(runs)
    return rep


def _reproduce(profile: str = "ci", seed: int = 20261214, figures_dir: Path | None = None,
              n_reconstructions: int | None = None) -> Reproduction:
    """Audit every number and claim of Section V; see the module docstring.

    Parameters
    ----------
    profile : {"ci", "thorough"}
        ``ci`` runs 8 random reconstructions of Fig. 1, ``thorough`` 100.
    seed : int
        Seeds the random reconstructions and signals (recorded in the output).
    figures_dir : Path, optional
        Where the redrawn Figs. 2-7 are written as SVG and PNG.
    """
    t0 = time.perf_counter()
    rows: list[Row] = []
    ex1 = _example("example1.toml")
    ex1p = _example("example1_published.toml")
    ex25 = _example("example2_eps5.toml")
    ex210 = _example("example2_eps10.toml")
    ex25p = _example("example2_eps5_published.toml")
    ex210p = _example("example2_eps10_published.toml")
    pub1, pub25, pub210 = ex1.published, ex25.published, ex210.published

    d1 = _pipeline("example1.toml").design
    d25 = _pipeline("example2_eps5.toml").design
    d210 = _pipeline("example2_eps10.toml").design
    a1 = _audit(ex1p)
    a25 = _audit(ex25p)
    a210 = _audit(ex210p)
    H = AUDIT_HORIZON
    topo = ex1.topology
    assert topo is not None
    bundled_topo = Topology.random_signal(topo.n, topo.graphs, topo.dwell, H, topo.seed or 1,
                                          topo.reconstruction_note)
    sims = {
        "ex1": _run(_Case("ex1", _pipeline("example1.toml")), bundled_topo, H),
        "ex1p": _run(_Case("ex1p", _pipeline("example1_published.toml")), bundled_topo, H),
        "ex25": _run(_Case("ex25", _pipeline("example2_eps5.toml")), bundled_topo, H),
        "ex25p": _run(_Case("ex25p", _pipeline("example2_eps5_published.toml")), bundled_topo, H),
        "ex210p": _run(_Case("ex210p", _pipeline("example2_eps10_published.toml")), bundled_topo, H),
    }

    # ---------------- Example 1
    E1 = "Example 1"
    rows += _gain_rows(E1, "Theorem 1 (stabilizing solution of the Riccati equation, gamma = 5)",
                       pub1, d1, a1, "Riccati inequality of Theorem 1 with gamma = 5")
    rows.append(_kw_relation_row(E1, pub1))
    rows.append(_jstar_row(E1, pub1["J_star"], a1, sims["ex1p"], "theorem"))
    rows.append(_claim_row(E1, "J_x(t) converges and J_x(t) < J* (bundled reconstruction)",
                           [_summary(sims["ex1"]), _summary(sims["ex1p"])], "Jx_le_Jstar"))

    # ---------------- Example 2
    E25, E210 = "Example 2, eps=5", "Example 2, eps=10"
    rows.append(_gamma_row(E25, pub25.get("gamma"), d25, a25))
    rows += _gain_rows(E25, "Corollary 2 (eps = 5, documented objective)", pub25, d25, a25,
                       "Corollary 2 / Theorem 2 inequality with the published gamma and R <= eps I")
    rows.append(_kw_relation_row(E25, pub25))
    rows.append(_jstar_row(E25, pub25["J_star"], a25, sims["ex25p"], "corollary"))
    rows += _gain_rows(E210, "Corollary 2 (eps = 10, documented objective)", pub210, d210, a210,
                       "Theorem 2 inequality, gamma searched (the paper prints none), R <= eps I")
    rows.append(_kw_relation_row(E210, pub210))
    rows.append(_jstar_row(E210, pub210["J_star"], a210, sims["ex210p"], "corollary"))
    rows.append(_claim_row(E25, "J_x(t) < J* (bundled reconstruction, Theorem and Corollary forms)",
                           [_summary(sims["ex25"]), _summary(sims["ex25p"])], "Jx_le_Jstar_corollary"))
    rows += _growth_rows(pub25, pub210, d25, d210, ex210)
    rows.append(_n_independence_row(ex1, d1))

    # ---------------- reconstructions of Fig. 1
    n_rec = n_reconstructions or (100 if profile == "thorough" else 8)
    dist, conclusions, hist = _reconstructions(n_rec, seed, {
        "Example 1, Theorem 1 design": _Case("ex1", _pipeline("example1.toml")),
        "Example 1, published gains": _Case("ex1p", _pipeline("example1_published.toml")),
        "Example 2 eps=5, published gains": _Case("ex25p", _pipeline("example2_eps5_published.toml"),
                                                   "J_star_corollary"),
        "Example 2 eps=10, published gains": _Case("ex210p", _pipeline("example2_eps10_published.toml"),
                                                    "J_star_corollary"),
    }, {"Example 1": pub1["J_star"], "Example 2 eps=5": pub25["J_star"], "Example 2 eps=10": pub210["J_star"]})
    rows.append(_consensus_row(E1, dist))

    # the reconstruction is stated once, in ``reconstruction`` below, not in every caption
    figs = simulation_figures(sims["ex1"], "fig-ex1", "Example 1 (Theorem 1 design, gamma = 5)",
                              paper_figures=PAPER_FIGURES["example1"])
    figs += simulation_figures(sims["ex25"], "fig-ex2", "Example 2 (Corollary 2 design, eps = 5)",
                               paper_figures=PAPER_FIGURES["example2"])
    figs += hist
    paths: list[str] = []
    if figures_dir is not None:
        for f in figs:
            paths += [str(p) for p in f.write(figures_dir)]
    rec = (f"Fig. 1 is not in the paper's source. The bundled examples use a suite reconstruction "
           f"({topo.reconstruction_note}); random signal over the four graphs with interval "
           f"{topo.dwell} s, seed {topo.seed}. Additionally {n_rec} random reconstructions (four "
           f"random connected G(6, 0.4) graphs each, random signal, interval 0.5 s) from seed {seed}.")
    return Reproduction(rows, rec, dist, conclusions, figs, profile, seed, time.perf_counter() - t0, paths)


def _audit(spec: Spec) -> Any:
    ds, ag = spec.design, spec.agent
    if ds.K_u is None:
        raise SpecError("design.K_u", "is required to audit given gains")
    return audit_given(ag.A, ag.B, spec.Q, ds.K_u, ds.gamma, ag.mu, ds.epsilon, ds.R, spec.x0, K_w=ds.K_w)


def _certifying_variant(audit: Any) -> Any:
    """The audit variant that answers the example's own question: with the corollary's bound
    ``R <= eps I`` when the example has an eps (Corollary 2), else the theorem's inequality."""
    if audit.epsilon is not None:
        return next(v for v in audit.variants if v.name.endswith("R <= epsilon I"))
    return audit.variants[0]


def _gain_rows(example: str, method: str, pub: dict, design: Any, audit: Any, audit_what: str) -> list[Row]:
    rows = []
    v = _certifying_variant(audit)
    strict = "strictly (positive margin)" if v.strict else "only at the tolerance (zero margin: boundary)"
    for key, recomputed in (("K_u", design.K_u), ("K_w", design.K_w)):
        ok, diff, tol = _matches_printed(pub[key], recomputed)
        if ok:
            verdict, note = REPRODUCED, "matches the printed digits"
        elif v.certificate:
            verdict = CONSISTENT
            note = (f"the suite's design differs, but an R > 0 with B^T R = K_u (published) satisfies the "
                    f"{audit_what} {strict} (audit variant {v.name!r}, status {v.status!r}, a-posteriori "
                    f"margin {v.posteriori_margin:.3g}"
                    + (f", gamma = {v.gamma:.6g}" if v.gamma is not None else "") + ")")
            if key == "K_w":
                note += f"; published K_w vs published K_u^T K_u: max diff {audit.kw_max_abs_diff:.3g}"
        else:
            verdict = CONTRADICTED
            note = (f"no R > 0 with B^T R = K_u (published) satisfies the {audit_what}: best margin "
                    f"{v.margin}, status {v.status!r}")
        rows.append(Row(example, f"{key} ({method})", pub[key], recomputed, diff,
                        method + "; audit of the published gain: " + audit_what, verdict, note, tol,
                        solver=describe(design.solver)))
    return rows


def _kw_relation_row(example: str, pub: dict) -> Row:
    Ku = np.asarray(pub["K_u"], float)
    Kw = np.asarray(pub["K_w"], float)
    prod = Ku.T @ Ku
    h = 0.5 * printed_unit(Ku)
    # rounding of K_u entries propagates to |k_i k_j| by at most h(|k_i| + |k_j|) + h^2,
    # plus half a printed unit of K_w itself
    bound = h * (np.abs(Ku).T + np.abs(Ku)) + h * h + 0.5 * printed_unit(Kw)
    excess = float(np.max(np.abs(prod - Kw) - bound))
    verdict = REPRODUCED if excess <= 0 else CONTRADICTED
    return Row(example, "K_w = K_u^T K_u (published numbers)", pub["K_w"], prod, _max_abs_diff(prod, Kw),
               "published K_u multiplied out; rounding of the printed digits propagated entrywise",
               verdict, f"largest excess over the rounding bound: {excess:.3g}", float(np.max(bound)))


def _jstar_row(example: str, published: float, audit: Any, sim: Any, form: str) -> Row:
    s = _summary(sim)
    if form == "theorem":
        lower = audit.J_star_x0
        recomputed = s["J_star"]
        what = ("J* = J*_x(0) + J*_x(t) of Theorem 1 with the published gains and the certificate R "
                "minimizing J*_x(0)")
        lower_what = "min over certificates of J*_x(0) (topology independent)"
    else:
        eps = audit.epsilon
        lower = None
        recomputed = s["J_star_corollary"]
        what = "J* of Corollary 2 (eps sum ||x_i(0)||^2 + gamma eps^2 int sum ||B^T x_i||^2) with the published gains"
        lower_what = "eps sum_i ||x~_i(0)||^2 (topology independent)"
        if eps is not None and sim.x is not None:
            X0 = sim.x[0]
            lower = float(eps * np.sum((X0 - X0.mean(axis=0)) ** 2))
    if lower is not None and lower > published * (1 + 1e-12):
        verdict = CONTRADICTED
        note = f"the topology-independent part alone, {lower_what} = {lower:.6g}, exceeds the published J*"
    else:
        verdict = NOT_REPRODUCIBLE
        note = (f"depends on the switching topologies of Fig. 1 (not in the source); {lower_what} = "
                f"{'n/a' if lower is None else f'{lower:.6g}'} <= published; value on the bundled "
                f"reconstruction at t = {sim.t[-1]:g} s shown (converged: {s['J_x_converged']})")
    diff = None if recomputed is None else abs(recomputed - published)
    return Row(example, "J* (guaranteed-performance cost)", published, recomputed, diff, what, verdict, note)


def _claim_row(example: str, claim: str, summaries: list[dict], key: str) -> Row:
    oks = [s[k] for s in summaries for k in ("Jx_le_Jstar", key) if s.get(k) is not None]
    conv = [s["J_x_converged"] for s in summaries]
    holds = all(oks) and all(conv) and bool(oks)
    return Row(example, claim, "J_x(t) converges, J_x(t) < J*",
               {"J_x": [s["J_x"] for s in summaries], "J_star": [s["J_star"] for s in summaries],
                "J_star_corollary": [s["J_star_corollary"] for s in summaries]},
               None, "simulation of protocol (2) on the bundled reconstruction (suite design and published gains)",
               REPRODUCED if holds else CONTRADICTED,
               f"J_x <= J* at every sample: {oks}; J_x converged: {conv}")


def _gamma_row(example: str, published: float | None, design: Any, audit: Any) -> Row:
    ok, diff, tol = _matches_printed(published, design.gamma)
    if ok:
        verdict, note = REPRODUCED, "matches the printed digits"
    elif _certifying_variant(audit).certificate:
        verdict = CONSISTENT
        note = (f"Corollary 2's gamma is not unique (the paper does not state feasp's objective); the suite's "
                f"objective {design.solver.get('objective')!r} gives {design.gamma:.6g}; with the published "
                f"gamma a certificate for the published K_u exists")
    else:
        verdict = NOT_REPRODUCIBLE
        note = "gamma is not unique and no certificate exists for the published gamma and K_u"
    return Row(example, "gamma (Corollary 2)", published, design.gamma, diff,
               "Corollary 2 LMI, cvxpy + Clarabel", verdict, note, tol, solver=describe(design.solver))


def _growth_rows(pub5: dict, pub10: dict, d5: Any, d10: Any, spec10: Spec) -> list[Row]:
    rows = []
    grows_pub = {k: bool(np.all(np.abs(np.asarray(pub10[k])) >= np.abs(np.asarray(pub5[k]))))
                 for k in ("K_u", "K_w")}
    grows_pub["J_star"] = bool(pub10["J_star"] > pub5["J_star"])
    rows.append(Row("Example 2", "K_u, K_w, J* larger for eps = 10 than eps = 5 (published numbers)",
                    "larger", grows_pub, None, "entrywise comparison of the printed numbers",
                    REPRODUCED if all(grows_pub.values()) else CONTRADICTED, ""))
    # is it a property of Corollary 2? The eps = 5 solution is feasible for eps = 10 as well.
    Pt = d5.Rtilde
    ag = spec10.agent
    xi = xi_hat(Pt, ag.A, ag.B, spec10.Q, d5.gamma, ag.mu)
    lam_xi = float(np.max(np.linalg.eigvalsh((xi + xi.T) / 2)))
    lam_bound = float(np.min(np.linalg.eigvalsh(Pt - np.eye(Pt.shape[0]) / 10.0)))
    feasible10 = lam_xi < 0 and lam_bound >= -1e-9
    verdict = CONTRADICTED if feasible10 else NOT_REPRODUCIBLE
    rows.append(Row("Example 2", "'K_u, K_w and J* become larger as eps gets larger' as a property of Corollary 2",
                    "gains grow with eps", {"lambda_max(Xi_hat) at eps=5 solution": lam_xi,
                                            "lambda_min(Pt - I/10)": lam_bound},
                    None,
                    "the eps = 5 solution (gamma, Pt) checked against the eps = 10 constraints (numpy eigenvalues)",
                    verdict,
                    ("the eps = 5 design satisfies Corollary 2 for eps = 10 too (Pt >= I/5 implies Pt >= I/10), "
                     "so Corollary 2 admits eps = 10 gains equal to the eps = 5 ones: growth is the solver's "
                     "choice, not a consequence of the corollary"
                     f"; suite's designs: ||K_u|| = {np.linalg.norm(d5.K_u):.4g} (eps=5), "
                     f"{np.linalg.norm(d10.K_u):.4g} (eps=10)") if feasible10 else
                    "the eps = 5 solution is not feasible for eps = 10 within tolerance"))
    return rows


def _n_independence_row(spec: Spec, design: Any) -> Row:
    """Theorem 1's design does not depend on N: the design of the same agent with 60 agents."""
    if spec.x0 is None:
        raise SpecError("initial.x0", "is required to repeat the agents")
    x0 = np.tile(spec.x0, (10, 1))
    big = replace(spec, x0=x0, topology=None)
    d_big = design_for_spec(big)
    diff = _max_abs_diff(d_big.K_u, design.K_u) + _max_abs_diff(d_big.K_w, design.K_w)
    return Row("Example 1", "design complexity does not grow with N (completely distributed)",
               "independent of N", {"N=6": design.K_u, "N=60": d_big.K_u}, diff,
               "the design routine takes (A, B, Q, gamma) only; recomputed with N = 60 agents",
               REPRODUCED if diff == 0.0 else CONTRADICTED,
               "identical gains; the design never sees N or the topologies" if diff == 0.0 else
               f"the gains with N = 60 differ from those with N = {spec.x0.shape[0]} (max abs difference "
               f"{diff:.3g})")


def _reconstructions(n: int, seed: int, cases: dict[str, _Case], published: dict[str, float]
                     ) -> tuple[dict[str, Any], list[str], list[Figure]]:
    rng = np.random.default_rng(seed)
    per_case: dict[str, list[dict]] = {k: [] for k in cases}
    for j in range(n):
        graphs = random_reconstruction(rng)
        topo = Topology.random_signal(6, graphs, 0.5, AUDIT_HORIZON, int(rng.integers(2**31)),
                                      f"random reconstruction {j}")
        for label, case in cases.items():
            s = _summary(_run(case, topo, AUDIT_HORIZON))
            s["graphs"] = [[[a + 1, b + 1] for a, b in g] for g in graphs]
            s["signal_seed"] = topo.seed
            per_case[label].append(s)
    dist: dict[str, Any] = {"n_reconstructions": n, "seed": seed, "horizon": AUDIT_HORIZON, "cases": {}}
    conclusions = []
    for label, ss in per_case.items():
        key = cases[label].bound
        vals = np.array([s[key] for s in ss if s[key] is not None], float)
        jx = np.array([s["J_x"] for s in ss], float)
        entry = {
            "bound": key,
            "J_x": _stats(jx), key: _stats(vals),
            "J_star_x0": ss[0]["J_star_x0"],
            "all_Jx_le_Jstar": all(s["Jx_le_Jstar"] is not False for s in ss),
            "all_Jx_le_Jstar_corollary": all(s["Jx_le_Jstar_corollary"] is not False for s in ss),
            "all_consensus": all(s["consensus"] for s in ss),
            "all_J_x_converged": all(s["J_x_converged"] for s in ss),
            "V_increasing_jumps_total": int(sum(s["V_increasing_jumps"] for s in ss)),
            "switches_total": int(sum(s["switches"] for s in ss)),
            "runs": ss,
        }
        pub = next((v for k, v in published.items() if label.startswith(k)), None)
        if pub is not None and vals.size:
            entry["published_J_star"] = pub
            entry["published_percentile"] = float(np.mean(vals <= pub) * 100)
        dist["cases"][label] = entry
        conclusions.append(
            f"{label}: over {n} reconstructions, J_x <= J*"
            f" {'in every run' if entry['all_Jx_le_Jstar'] else 'NOT in every run'}; "
            f"consensus (disagreement ratio <= {CONSENSUS_RATIO:g})"
            f" {'in every run' if entry['all_consensus'] else 'NOT in every run'}; "
            f"J_x converged by t = {AUDIT_HORIZON:g} s"
            f" {'in every run' if entry['all_J_x_converged'] else 'not in every run'}; "
            f"V increased at {entry['V_increasing_jumps_total']} of {entry['switches_total']} switching instants"
            + (f"; the published J* lies at the {entry['published_percentile']:.0f}th percentile of the "
               f"recomputed {key}" if "published_percentile" in entry else ""))
    panels = []
    for ex, pub in published.items():
        bounds = {lab: [s[dist['cases'][lab]['bound']] for s in per_case[lab]]
                  for lab in per_case if lab.startswith(ex) and "published" in lab}
        present = {k: [v for v in vs if v is not None] for k, vs in bounds.items()}
        if any(present.values()):
            panels.append((ex, {k: np.asarray(v, float) for k, v in present.items()}, {"published J*": pub}))
    # one figure with a panel per example (one SVG's axes and fonts instead of three)
    hist = [fig_histograms(panels, "fig-dist-jstar",
                           f"J* with the published gains over {n} random reconstructions (seed {seed}), one panel "
                           f"per example ({', '.join(p[0] for p in panels)}); dashed line: the published value.",
                           "J*")] if panels else []
    return dist, conclusions, hist


def _stats(v: np.ndarray) -> dict[str, float] | None:
    if v.size == 0:
        return None
    return {"min": float(v.min()), "median": float(np.median(v)), "max": float(v.max()),
            "mean": float(v.mean())}


def _consensus_row(example: str, dist: dict) -> Row:
    cases = dist["cases"]
    ok = {k: v["all_consensus"] for k, v in cases.items()}
    return Row(example + " & 2", "consensus is achieved (all reconstructions tried)", "consensus",
               ok, None, f"simulation over {dist['n_reconstructions']} random reconstructions, "
               f"final/initial disagreement <= {CONSENSUS_RATIO:g} at t = {dist['horizon']:g} s",
               REPRODUCED if all(ok.values()) else CONTRADICTED,
               "holds for every reconstruction tried" if all(ok.values()) else
               "fails for some reconstruction (see the distribution)")



