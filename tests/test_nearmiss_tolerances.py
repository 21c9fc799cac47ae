"""Near-miss tests of every tolerance and limit: a case just inside and one just outside each.

Each test builds the quantity a tolerance or limit is compared with (a matrix whose smallest
eigenvalue is half or twice the margin, a run whose robustness margin is half or twice the
claim's tolerance, a spec at its limit and one past it) and asserts that the decision flips.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import gpc_verify
from gpc_verify.core import tolerances
from gpc_verify.core import tolerances as TOL
from gpc_verify.core.budget import work_budget
from gpc_verify.core.errors import SpecError
from gpc_verify.design.audit import audit_given
from gpc_verify.design.numeric import hurwitz_check, inequality_check, positive_check, symmetrize
from gpc_verify.design.riccati import accept_checks, riccati_residual
from gpc_verify.inputs import limits as LIM
from gpc_verify.inputs.lipschitz import check_declared
from gpc_verify.inputs.model import Nonlinearity
from gpc_verify.inputs.spec import dump_spec, load_spec, loads_spec
from gpc_verify.search import margins as FM
from tests.test_falsify_units import _case, _design

CEX = Path(gpc_verify.__file__).resolve().parent / "counterexamples"

# ------------------------------------------------------------------ a-posteriori checks


@pytest.mark.parametrize("scale", [1.0, 1e4])
def test_positive_check_flips_at_its_margin(scale: float) -> None:
    margin = TOL.POS_RTOL * scale            # POS_RTOL * max(1, ||R||_2)
    assert positive_check(np.diag([scale, 2 * margin]), "R").passed
    assert not positive_check(np.diag([scale, margin / 2]), "R").passed


@pytest.mark.parametrize("scale", [1.0, 100.0])
def test_hurwitz_check_flips_at_its_margin(scale: float) -> None:
    margin = TOL.HURWITZ_RTOL * scale
    assert hurwitz_check(np.diag([-scale, -2 * margin]), "A", "").passed
    assert not hurwitz_check(np.diag([-scale, -margin / 2]), "A", "").passed


def test_symmetry_check_flips_at_its_tolerance() -> None:
    R = np.array([[50.0, 1.0], [1.0, 50.0]])     # max|R| = 50: tolerance SYM_RTOL * 50
    for factor, ok in ((0.5, True), (2.0, False)):
        Rp = R.copy()
        Rp[0, 1] += factor * TOL.SYM_RTOL * 50.0
        _, c = symmetrize(Rp, "R")
        assert c.passed is ok, (factor, c)


def test_inequality_check_flips_and_says_when_it_passes_within_tolerance_only() -> None:
    tol = 1e-6
    inside = inequality_check(np.diag([tol / 2, -1.0]), "T", tol, "d")
    outside = inequality_check(np.diag([2 * tol, -1.0]), "T", tol, "d")
    strict = inequality_check(np.diag([-tol / 2, -1.0]), "T", tol, "d")
    assert inside.passed and not outside.passed and strict.passed
    assert "passes within tolerance only" in inside.detail and "5e-07" in inside.detail
    # the note is absent on the near miss below 0, and on the failure
    assert "within tolerance only" not in strict.detail and strict.detail == "d"
    assert "within tolerance only" not in outside.detail


def _scalar_riccati(a: float, g: float, qc: float) -> float:
    """The stabilizing root of ``2 a p - g p^2 + qc = 0``."""
    return (a + math.sqrt(a * a + g * qc)) / g


@pytest.mark.parametrize("factor,ok", [(0.5, True), (2.0, False)])
def test_riccati_residual_check_flips_at_its_tolerance(factor: float, ok: bool) -> None:
    a, g, qc = 0.5, 2.0, 3.0
    p = _scalar_riccati(a, g, qc)
    A, G, Qc = (np.array([[v]]) for v in (a, g, qc))
    denom = max(1.0, qc, abs(p * a))
    slope = abs(2 * a - 2 * g * p)               # d(residual)/dp at the root
    P = np.array([[p + factor * TOL.RESIDUAL_RTOL * denom / slope]])
    rel = float(np.linalg.norm(riccati_residual(P, A, G, Qc))) / denom
    assert (rel <= TOL.RESIDUAL_RTOL) is ok      # the perturbation lands on the intended side
    _, checks = accept_checks(P, A, G, Qc, "R")
    res = next(c for c in checks if c.name.startswith("Riccati residual"))
    assert res.passed is ok and all(c.passed for c in checks if c is not res)


def test_riccati_stabilizing_check_rejects_the_antistabilizing_root() -> None:
    a, g, qc = 0.5, 2.0, 3.0
    bad = (a - math.sqrt(a * a + g * qc)) / g     # the other root: residual zero, A - G P unstable
    _, checks = accept_checks(np.array([[bad]]), *(np.array([[v]]) for v in (a, g, qc)), "R")
    by = {c.name.split(":")[0]: c.passed for c in checks}
    assert by["Riccati residual"] is True
    assert not all(by.values())


# ------------------------------------------------------------------ falsifier tolerances


def _jt(m: float) -> dict[str, Any]:
    """A run whose J-type margin ``(J* - J_x) / J*`` is ``m`` (J* = 1 at the worst time)."""
    return dict(t=np.array([0.0, 1.0]), J_x=np.array([0.0, 1.0 - m]), disagreement=np.array([1.0, 1e-6]))


def _run_with_margin(name: str, m: float) -> tuple[Any, Any]:
    """(design, sim) on which the claim ``name``'s margin is ``m`` (hand-built trajectories)."""
    ones = np.ones(2)
    if name in ("jx_le_jstar", "jx_le_jstar_corollary"):
        sim = SimpleNamespace(**_jt(m), J_star=ones, J_star_corollary=ones)
    elif name == "jx_le_jx0_small_gamma":
        sim = SimpleNamespace(**_jt(m), J_star_x0=1.0)
    elif name == "jx_le_jstar_corollary_repaired":
        sim = SimpleNamespace(**_jt(m), J_star_xt=ones, e=np.zeros((2, 2, 1)))
        return _design(epsilon=0.5), sim
    elif name == "v_nonincreasing":
        sim = SimpleNamespace(t=np.array([0.0, 1.0]), V=np.array([1.0, 1.0 - m]), V_jumps=[],
                              max_increase_between_switches=0.0)
    elif name == "vdot_nonpositive":
        sim = SimpleNamespace(t=np.array([0.0, 1.0]), vdot_actual=np.array([-1.0, -m]))
    elif name == "vdot_identity":
        sim = SimpleNamespace(t=np.array([0.0, 1.0]), vdot_actual=np.array([-1.0, -1.0]),
                              vdot_formula=np.array([-1.0, -1.0 + abs(m)]))
    elif name == "weights_bounded":
        sim = SimpleNamespace(max_weight=tolerances.WEIGHT_CAP * (1.0 - m))
    elif name.startswith("consensus"):
        # a final disagreement of threshold - m, with a flat envelope (decided either way)
        r = tolerances.CONSENSUS_THRESHOLD - m
        sim = SimpleNamespace(t=np.linspace(0.0, 4.0, 9), disagreement=np.array([1.0] * 4 + [r] * 5),
                              max_weight=1.0)
    else:
        raise KeyError(name)
    return _design(), sim


@pytest.mark.parametrize("name", sorted(FM.CLAIMS))
def test_every_falsifier_tolerance_flips_the_outcome(name: str) -> None:
    tol = FM.CLAIMS[name].tolerance
    # a zero tolerance: the bound itself holds, the smallest resolved violation fails
    inside, outside = (-tol / 2, -2 * tol) if tol > 0 else (0.0, -1e-6)
    outcomes = {}
    for label, m in (("inside", inside), ("outside", outside)):
        design, sim = _run_with_margin(name, m)
        ev = FM.score(name, _case(), design, sim)
        assert ev.decided and ev.tolerance == tol
        assert ev.margin == pytest.approx(m, rel=1e-6, abs=1e-12)
        outcomes[label] = FM.outcome_of(ev)
    assert outcomes == {"inside": "passed", "outside": "failed"}


def test_the_near_miss_runs_cover_every_falsifier_claim() -> None:
    for name in FM.CLAIMS:
        _run_with_margin(name, 0.0)


# ------------------------------------------------------------------ resource limits


@pytest.fixture(scope="module")
def spec() -> Any:
    return load_spec(CEX / "consensus_resets.toml")     # 4 agents, d = 1, 2 graphs


def test_agents_dim_and_graphs_at_the_limit_and_one_past(spec: Any) -> None:
    N, d = int(spec.x0.shape[0]), int(spec.agent.d)
    LIM.check_simulation(spec, LIM.DEFAULT.updated(max_agents=N, max_dim=d))
    with pytest.raises(SpecError, match="4 agents exceed the limit 3") as e:
        LIM.check_simulation(spec, LIM.DEFAULT.updated(max_agents=N - 1))
    assert e.value.field == "initial.x0"
    with pytest.raises(SpecError, match="exceeds the limit 0") as e:
        LIM.check_design(spec, LIM.DEFAULT.updated(max_dim=d - 1))
    assert e.value.field == "agent.A"
    n_graphs = len(spec.topology.graphs)
    text = dump_spec(dict(spec.raw))
    loads_spec(text, limits=LIM.DEFAULT.updated(max_graphs=n_graphs))
    with pytest.raises(SpecError, match="2 graphs exceed the limit of 1") as e:
        loads_spec(text, limits=LIM.DEFAULT.updated(max_graphs=n_graphs - 1))
    assert e.value.field == "topology.graphs"


def test_interval_count_at_the_limit_and_one_past() -> None:
    assert LIM.check_interval_count(10.0, 1.0, LIM.Limits(max_intervals=10)) == 10
    with pytest.raises(SpecError, match="exceed the limit 9") as e:
        LIM.check_interval_count(10.0, 1.0, LIM.Limits(max_intervals=9))
    assert e.value.field == "simulation.horizon"
    # a ratio that is an integer up to round-off is that integer; a visible excess is one interval more
    assert LIM.n_intervals(10.0 * (1 + 1e-14), 1.0) == 10
    assert LIM.n_intervals(10.0 * (1 + 1e-9), 1.0) == 11


def test_memory_and_steps_at_the_limit_and_one_past(spec: Any) -> None:
    est = LIM.estimate(spec)
    LIM.check_simulation(spec, LIM.DEFAULT.updated(max_memory=est.memory_bytes, max_steps=est.steps))
    with pytest.raises(SpecError, match="over the limit") as e:
        LIM.check_simulation(spec, LIM.DEFAULT.updated(max_memory=est.memory_bytes - 1))
    assert e.value.field == "simulation.horizon"
    with pytest.raises(SpecError, match="integrator steps") as e:
        LIM.check_simulation(spec, LIM.DEFAULT.updated(max_steps=est.steps - 1))
    assert e.value.field == "simulation.horizon"


def test_spec_file_size_at_the_limit_and_one_past(tmp_path: Path, spec: Any) -> None:
    body = dump_spec(dict(spec.raw)).encode()
    pad = LIM.MAX_SPEC_BYTES - len(body) - 2       # a comment line fills the file to the limit
    at = tmp_path / "at.toml"
    at.write_bytes(body + b"\n#" + b"x" * pad)
    assert at.stat().st_size == LIM.MAX_SPEC_BYTES
    load_spec(at)
    past = tmp_path / "past.toml"
    past.write_bytes(at.read_bytes() + b"x")
    with pytest.raises(SpecError):
        load_spec(past)


def test_work_budget_at_the_runs_need_and_one_below() -> None:
    case = _case(horizon=2.0)
    with work_budget(None):
        design, sim = FM.run_case(case, time_limit=None)
    need = int(sim.n_rhs)
    with work_budget(need):
        assert not isinstance(FM.run_case(case), FM.Evaluation)
    with work_budget(need - 1):
        ev = FM.run_case(case)
    assert isinstance(ev, FM.Evaluation) and ev.status == "timeout" and ev.details["max_rhs"] == need - 1


# ------------------------------------------------------------------ Lipschitz attack


@pytest.mark.parametrize("expr,status", [("0.5*tanh(x1)", "proved"), ("0.5*x1/(1+x1*x1)", "not refuted")])
def test_lipschitz_attack_flips_at_the_declared_constant(expr: str, status: str) -> None:
    # both have Lipschitz constant exactly 0.5 (their slope at 0); the first is bounded
    # symbolically, the second only by the sampled and locally optimised pairs
    rep = check_declared(Nonlinearity.parse((expr,), 0.5, 1))
    assert rep.status == status
    if status == "not refuted":
        assert rep.best_ratio is not None and rep.best_ratio <= 0.5 * (1 + rep.details["tolerance"])
    # 1e-4 below the true constant: a violation, confirmed in 50 digits
    with pytest.raises(SpecError, match="declared Lipschitz constant 0.49995 is violated") as e:
        check_declared(Nonlinearity.parse((expr,), 0.5 * (1 - 1e-4), 1))
    assert e.value.field == "agent.lipschitz"


# ------------------------------------------------------------------ boundary precision and side checks


def _hand_radius(gamma: float) -> float:
    """Radius of consensus_resets' period map at ``gamma``, from the scalar Riccati root by hand.

    Theorem 1 with ``a = b = 1``, ``q = 0.05``: ``2 a r - gamma r^2 + 2 q = 0``, ``K_u = r``; the
    period map is ``expm((a I - K_u L_1) T) expm((a I - K_u L_0) T)`` on the disagreement subspace."""
    import scipy.linalg as sla

    a, q, T = 1.0, 0.05, 0.2
    r = (a + math.sqrt(a * a + 2 * q * gamma)) / gamma
    graphs = [[(0, 1), (1, 2), (2, 3)], [(0, 2), (0, 3), (1, 3)]]
    M = np.eye(4)
    for g in graphs:
        L = np.zeros((4, 4))
        for i, k in g:
            L[i, i] += 1
            L[k, k] += 1
            L[i, k] -= 1
            L[k, i] -= 1
        M = sla.expm((a * np.eye(4) - r * L) * T) @ M
    Pn = np.eye(4) - np.ones((4, 4)) / 4
    return float(np.max(np.abs(np.linalg.eigvals(Pn @ M @ Pn))))


@pytest.fixture(scope="module")
def gamma_star() -> float:
    from scipy.optimize import brentq

    return float(brentq(lambda g: _hand_radius(g) - 1.0, 1.0, 20.0, xtol=1e-14, rtol=1e-14))


@pytest.mark.parametrize("tolerance", [1e-3, 1e-6])
def test_boundary_threshold_is_within_its_precision_of_the_hand_threshold(spec: Any, gamma_star: float,
                                                                          tolerance: float) -> None:
    from gpc_verify.search.boundary import boundary

    res = boundary(spec, "gamma", tolerance=tolerance, n_grid=8)
    assert res.side == "below" and res.threshold is not None
    assert abs(res.threshold / gamma_star - 1.0) <= tolerance
    # the decision flips across the precision: consensus just below, none just above (hand radius)
    assert _hand_radius(res.threshold * (1 - 2 * tolerance)) < 1.0 < _hand_radius(res.threshold * (1 + 2 * tolerance))


def test_boundary_default_precision_is_what_the_search_reaches(spec: Any, gamma_star: float) -> None:
    from gpc_verify.search.boundary import boundary

    res = boundary(spec, "gamma", n_grid=8)
    assert res.tolerance == TOL.BOUNDARY_BRACKET_RTOL
    assert abs(res.threshold / gamma_star - 1.0) <= TOL.BOUNDARY_BRACKET_RTOL


@pytest.mark.parametrize("factor,trend", [(1.2, "growth"), (0.8, "decay")])
def test_side_checks_at_a_wrong_threshold_contradict_it(spec: Any, gamma_star: float, factor: float,
                                                        trend: str) -> None:
    from gpc_verify.search.side_checks import CHECK_OFFSET, check_sides

    # 20 % off the true threshold both side values (-/+ 2 %) lie on the same side of it
    chk = check_sides(spec, "gamma", gamma_star * factor, "below")
    assert chk["offset"] == CHECK_OFFSET
    assert chk["inside"]["trend"] == trend and chk["outside"]["trend"] == trend
    assert chk["agree"] is False and chk["contradicts"] is True
    # the reported ratio of the final to the initial disagreement says the same as the trend
    for side in ("inside", "outside"):
        ratio = chk[side]["disagreement_ratio_final"]
        assert (ratio > 1.0) if trend == "growth" else (ratio < 1.0), (side, ratio)


# ------------------------------------------------------------------ audit, Hamiltonian, corollary hypothesis


def _scalar_audit_data() -> tuple[np.ndarray, ...]:
    """a = b = k = 1, q = 1/2: B^T R = K_u fixes R = 1, Theorem 1's lhs is 3 - gamma."""
    return np.array([[1.0]]), np.array([[1.0]]), np.array([[0.5]]), np.array([[1.0]])


@pytest.mark.parametrize("factor,ok", [(0.5, True), (2.0, False)])
def test_audit_certificate_check_flips_at_audit_rtol(factor: float, ok: bool) -> None:
    from gpc_verify.design.audit import _certificate_checks

    A, B, Q, K = _scalar_audit_data()
    tol = TOL.AUDIT_RTOL * 3.0                  # AUDIT_RTOL * max(1, ||RA||, ||gamma K^T K||, ||2Q||) at gamma ~ 3
    gamma = 3.0 - factor * tol                  # lhs = factor * tol > 0: the inequality itself fails
    checks, margin = _certificate_checks(np.eye(1), A, B, Q, K, gamma, 0.0, "theorem1", None, TOL.AUDIT_RTOL)
    ineq = checks[0]
    assert margin == pytest.approx(-factor * tol, rel=1e-3)
    assert ineq.passed is ok
    assert ("passes within tolerance only" in ineq.detail) is ok


def test_audit_smallest_gamma_is_within_the_bisection_accuracy_of_the_exact_one() -> None:
    A, B, Q, K = _scalar_audit_data()
    au = audit_given(A, B, Q, K, None)
    assert au.certificate_exists and au.gamma is not None
    # exact smallest gamma: 3 (the certificate may pass at 3 minus the audit tolerance)
    assert 3.0 * (1 - 1e-6) <= au.gamma <= 3.0 * (1 + TOL.GAMMA_BISECT_RTOL)
    assert any(f"to {TOL.GAMMA_BISECT_RTOL:g} relative" in n for n in au.notes)
    # the decision flips across it: 1 % below no certificate, 1 % above one
    assert not audit_given(A, B, Q, K, 3.0 * 0.99).certificate_exists
    assert audit_given(A, B, Q, K, 3.0 * 1.01).certificate_exists


@pytest.mark.parametrize("factor,found", [(2.0, True), (0.5, False)])
def test_hamiltonian_imaginary_axis_tolerance(factor: float, found: bool) -> None:
    from gpc_verify.design.riccati import stabilizing_solution

    # H = [[a, 0], [-qc, -a]] has eigenvalues +-a exactly; ||H||_2 ~ 1
    tol = TOL.HAMILTONIAN_RTOL
    a = -factor * tol
    P, info = stabilizing_solution(np.array([[a]]), np.zeros((1, 1)), np.array([[1e-20]]))
    assert (P is not None) is found
    assert ("imaginary axis" in info.get("reason", "")) is (not found)


@pytest.mark.parametrize("excess,ok", [(0.5, True), (2.0, False)])
def test_corollary_hypothesis_bbt_flips_at_its_tolerance(excess: float, ok: bool) -> None:
    from gpc_verify.design.methods import design_corollary1

    b = math.sqrt(1.0 + excess * TOL.BBT_TOL)   # lambda_max(B B^T) = 1 + excess * BBT_TOL (to round-off)
    D = design_corollary1(np.array([[-1.0]]), np.array([[b]]), np.array([[1.0]]), 2.0)
    hyp = next(c for c in D.checks if c.name.startswith("hypothesis lambda_max(B B^T)"))
    assert hyp.passed is ok
    assert ("passes within tolerance only" in hyp.detail) is ok
    noted = any("hypothesis lambda_max(B B^T) <= 1 fails" in n for n in D.notes)
    assert noted is (not ok)


def _x1_cond(eps: float) -> float:
    """cond(X1) of the stable subspace of H for A = diag(-1, 1), G = diag(1, eps), Qc = I, by hand.

    The two modes decouple; mode j's stable eigenvector of ``[[a, -g], [-q, -a]]`` at
    ``lambda = -sqrt(a^2 + g q)`` is ``(g, a - lambda)``, and X1 is diagonal in the orthonormal basis."""
    def x1(a: float, g: float) -> float:
        x2 = a + math.sqrt(a * a + g)
        return g / math.hypot(g, x2)
    return x1(-1.0, 1.0) / x1(1.0, eps)


@pytest.mark.parametrize("factor,found", [(0.5, True), (2.0, False)])
def test_stable_subspace_conditioning_limit(factor: float, found: bool) -> None:
    from scipy.optimize import brentq

    from gpc_verify.design.riccati import stabilizing_solution

    target = factor * TOL.X1_COND_MAX
    eps = math.exp(brentq(lambda le: math.log(_x1_cond(math.exp(le))) - math.log(target), -40.0, 0.0))
    P, info = stabilizing_solution(np.diag([-1.0, 1.0]), np.diag([1.0, eps]), np.eye(2))
    assert info["cond_X1"] == pytest.approx(target, rel=1e-2)
    assert (P is not None) is found
    assert ("singular" in info.get("reason", "")) is (not found)


@pytest.mark.parametrize("factor,ok", [(2.0, True), (0.5, False)])
def test_strict_lmi_posteriori_margin_scales_with_the_data(factor: float, ok: bool) -> None:
    from gpc_verify.core.verdict import check_lt
    from gpc_verify.design.numeric import lmi_margin

    A = np.diag([-100.0, 1.0])                 # ||A||_2 = 100 dominates ||B B^T|| = 4 and ||Q|| = 1
    delta = lmi_margin(A, np.array([[2.0], [0.0]]), np.eye(2))
    assert delta == pytest.approx(TOL.MARGIN_RTOL * 100.0)
    # the a-posteriori strictness test of every strict LMI: lambda_max <= -POSTERIORI_FRACTION delta
    lam = -factor * TOL.POSTERIORI_FRACTION * delta
    assert check_lt("Xi < 0", lam, 0.0, TOL.POSTERIORI_FRACTION * delta).passed is ok
    # at the unscaled margin (as if ||A|| were ignored) the near miss would pass
    assert check_lt("Xi < 0", -0.5 * TOL.POSTERIORI_FRACTION * delta, 0.0,
                    TOL.POSTERIORI_FRACTION * TOL.MARGIN_RTOL).passed


@pytest.mark.parametrize("kinds,rel", [(("constant", "limit"), "SAME_RADIUS_RTOL"),
                                       (("limit", "along-trajectory"), "ALONG_AGREEMENT"),
                                       (("along-trajectory", "limit"), "ALONG_AGREEMENT")])
def test_x0_samples_count_as_the_same_attractor_within_their_tolerance(kinds: tuple[str, str], rel: str) -> None:
    import gpc_verify.search.boundary as BD

    tol = getattr(TOL, rel)
    r = 1.3
    assert BD.same_attractor(r * (1 + tol / 2), r, *kinds)
    assert BD.same_attractor(r * (1 - tol / 2), r, *kinds)
    assert not BD.same_attractor(r * (1 + 2 * tol), r, *kinds)
    assert not BD.same_attractor(math.nan, r, *kinds) and not BD.same_attractor(r, math.inf, *kinds)


def test_spec_reading_limits_at_the_limit_and_one_past(spec: Any) -> None:
    text = dump_spec(dict(spec.raw))                 # 4 agents, d = 1, horizon / dwell intervals
    loads_spec(text, limits=LIM.DEFAULT.updated(max_agents=4, max_dim=1))
    with pytest.raises(SpecError, match="4 agents exceed the limit of 3") as e:
        loads_spec(text, limits=LIM.DEFAULT.updated(max_agents=3))
    assert e.value.field == "topology.graphs"
    with pytest.raises(SpecError, match="state dimension 1 exceeds the limit 0") as e:
        loads_spec(text, limits=LIM.DEFAULT.updated(max_dim=0))
    assert e.value.field == "agent.A"
    # a random signal is drawn when the spec is read: its length is bounded there
    doc = dict(spec.raw)
    doc["topology"] = {**doc["topology"], "signal": "random", "seed": 1}
    doc["simulation"] = {**doc.get("simulation", {}), "horizon": 2.0}   # dwell 0.2: 10 intervals
    rtext = dump_spec(doc)
    loads_spec(rtext, limits=LIM.DEFAULT.updated(max_intervals=10))
    with pytest.raises(SpecError, match="exceed the limit 9"):
        loads_spec(rtext, limits=LIM.DEFAULT.updated(max_intervals=9))


# ------------------------------------------------------------------ reproduction's run summaries


def _summary_sim(jx_final: float, dis_final: float, jx_q: float = 10.0) -> SimpleNamespace:
    """A run with J* = 10 throughout, J_x reaching ``jx_q`` at 3/4 of the horizon, ``jx_final`` at its end."""
    t = np.linspace(0.0, 4.0, 5)
    return SimpleNamespace(t=t, J_x=np.array([0.0, 5.0, 8.0, jx_q, jx_final]), J_star=np.full(5, 10.0),
                           J_star_corollary=None, J_star_x0=1.0, disagreement=np.array([1.0, .5, .1, .01, dis_final]),
                           V_jumps=[], w_tracked=np.ones((5, 1)), x=None)


def test_reproduction_summary_tolerances_on_both_sides() -> None:
    from gpc_verify.core.tolerances import CONSENSUS_RATIO, CONVERGENCE_RTOL
    from gpc_verify.report.reproduce import _summary

    # J_x <= J* with the allowance J* (1 + 1e-9) + 1e-9 (here 1.1e-8)
    assert _summary(_summary_sim(10.0 + 0.5e-8, 1e-4, 10.0))["Jx_le_Jstar"] is True
    assert _summary(_summary_sim(10.0 + 2.2e-8, 1e-4, 10.0))["Jx_le_Jstar"] is False
    # consensus: final disagreement at most CONSENSUS_RATIO of the initial
    assert _summary(_summary_sim(9.0, CONSENSUS_RATIO, 9.0))["consensus"] is True
    assert _summary(_summary_sim(9.0, 1.01 * CONSENSUS_RATIO, 9.0))["consensus"] is False
    # J_x converged: relative increase over the last quarter at most CONVERGENCE_RTOL
    assert _summary(_summary_sim(9.0, 1e-4, 9.0 * (1 - CONVERGENCE_RTOL / 2)))["J_x_converged"] is True
    assert _summary(_summary_sim(9.0, 1e-4, 9.0 * (1 - 2 * CONVERGENCE_RTOL)))["J_x_converged"] is False


@pytest.mark.parametrize("excess,contradicted", [(1e-13, False), (1e-9, True)])
def test_jstar_row_lower_bound_contradicts_only_past_round_off(excess: float, contradicted: bool) -> None:
    from gpc_verify.report.reproduce import CONTRADICTED, NOT_REPRODUCIBLE, _jstar_row

    published = 5.0
    audit = SimpleNamespace(J_star_x0=published * (1 + excess), epsilon=None)
    row = _jstar_row("E", published, audit, _summary_sim(9.0, 1e-4, 9.0), "theorem")
    assert row.verdict == (CONTRADICTED if contradicted else NOT_REPRODUCIBLE)
    assert ("exceeds the published J*" in row.note) is contradicted
    assert ("<= published" in row.note) is (not contradicted)


@pytest.mark.parametrize("direction", ["decay", "growth"])
@pytest.mark.parametrize("factor,decided", [(1.1, True), (0.9, False)])
def test_side_check_trend_flips_at_the_trend_factor(direction: str, factor: float, decided: bool) -> None:
    from gpc_verify.core.tolerances import TREND_FACTOR
    from gpc_verify.search.side_checks import _trend

    n = 12                                        # periods of length 1 in the window
    G = (factor * TREND_FACTOR) if direction == "growth" else 1.0 / (factor * TREND_FACTOR)
    r = G ** (1.0 / (n - 1))                      # envelope r^k per period: last / first = G
    t = np.linspace(0.0, float(n), 20 * n + 1)
    out = _trend(t, r ** t, 0.0, 1.0)
    assert out["periods"] == n and out["window_factor"] == pytest.approx(G, rel=1e-9)
    assert out["trend"] == (direction if decided else "undecided")


def test_side_check_trend_needs_eight_periods() -> None:
    from gpc_verify.search.side_checks import _trend

    for n, trend in ((8, "decay"), (7, "undecided")):
        t = np.linspace(0.0, float(n), 20 * n + 1)
        out = _trend(t, 0.01 ** t, 0.0, 1.0)
        assert out["periods"] == n and out["trend"] == trend
    assert "fewer than 8 periods" in out["reason"]


def test_reproduction_summary_counts_v_jumps_past_round_off_only() -> None:
    from gpc_verify.report.reproduce import _summary

    sim = _summary_sim(9.0, 1e-4, 9.0)
    for after, ups in ((1.0 + 0.5e-9, 0), (1.0 + 2e-9, 1), (None, 0)):
        sim.V_jumps = [{"before": 1.0, "after": after}]
        assert _summary(sim)["V_increasing_jumps"] == ups
