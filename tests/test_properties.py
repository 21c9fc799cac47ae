"""Property tests of Theorem 1, Theorem 2 and Corollaries 1-2 on generated systems.

The property logic lives in :mod:`gpc_verify.search.properties` (``run_property``) so that the ledger
uses the same code and the same counts. A property the paper proves correctly must have no
failure; where the paper can be wrong (V across switching instants, consensus under the reset
rule, the Corollary form of J*), the test asserts that the suite computes its verdict
correctly -- counts that add up, failures that are reproducible counterexamples -- and never
that the paper is right.

Case counts follow the hypothesis profile (``GPC_HYPOTHESIS_PROFILE``; see conftest.py).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import settings

from gpc_verify.core import tolerances
from gpc_verify.core.verdict import Verdict, verdict_from_counts
from gpc_verify.inputs.spec import dump_spec, loads_spec
from gpc_verify.search import cases as FC
from gpc_verify.search import margins as FM
from gpc_verify.search import properties as FP

SEED = int(os.environ.get("GPC_PROPERTY_SEED", "20261214"))


def _n(fraction: float = 1.0, cap: int = 200) -> int:
    """Cases per property: the profile's max_examples (25 ci, 500 thorough), scaled and capped."""
    return max(4, min(cap, int(settings.default.max_examples * fraction)))


_REPORTS: dict[tuple[str, int, int], FP.PropertyReport] = {}


def _report(name: str, n: int) -> FP.PropertyReport:
    key = (name, n, SEED)
    if key not in _REPORTS:
        _REPORTS[key] = FP.run_property(name, n, SEED)
    return _REPORTS[key]


def _check_counts(r: FP.PropertyReport, n: int) -> None:
    assert r.cases == r.passed + r.failed
    assert r.cases + r.inconclusive + r.skipped == n, r.details["statuses"]
    assert r.verdict == verdict_from_counts(r.cases, r.failed, r.inconclusive)
    assert r.cases > 0, f"no decided case: {r.details['statuses']}"
    if r.failed:
        assert r.worst_margin < -r.tolerance
        assert r.counterexample is not None
        loads_spec(dump_spec(r.counterexample))  # the counterexample is a valid spec
    else:
        assert r.counterexample is None
        assert math.isnan(r.worst_margin) or r.worst_margin >= -r.tolerance


def _replay_counterexample(r: FP.PropertyReport, claim: str) -> FM.Evaluation:
    """Re-run the property's counterexample from its spec (what `gpc-verify simulate` reads)."""
    spec = loads_spec(dump_spec(r.counterexample))
    prop = FP.PROPERTIES[r.name]
    ev = FM.evaluate(claim, FC.case_from_spec(spec), samples_per_interval=prop.samples_per_interval)
    return ev


# ------------------------------------------------------------------ claims the paper proves


def test_vdot_expression_after_13_equals_the_derivative_of_v() -> None:
    """Eqs. (11)-(13): the closed form of dV/dt equals dV/dt along the run (linear agent)."""
    n = _n()
    r = _report("vdot_identity", n)
    _check_counts(r, n)
    assert r.failed == 0, r.details.get("counterexample_details")
    assert r.worst_margin >= -tolerances.IDENTITY_TOL


def test_vdot_nonpositive_between_switches() -> None:
    """Proof of Theorem 1 after (13) (and Theorem 2): dV/dt <= 0 on every dwell interval."""
    n = _n()
    r = _report("vdot_nonpositive", n)
    _check_counts(r, n)
    assert r.failed == 0, r.details.get("counterexample_details")


def test_jx_le_jstar_theorem_form_at_every_time() -> None:
    """J_x(h) <= J*(h) for Theorems 1-2 at every output time. This holds by the direct argument
    d/dt x^T(L_N (x) R)x <= sum xt^T(gamma K_w - 2Q)xt (no counterexample is expected)."""
    n = _n()
    r = _report("jx_le_jstar", n)
    _check_counts(r, n)
    assert r.failed == 0, r.details.get("counterexample_details")


def test_weights_bounded_within_the_horizon() -> None:
    n = _n()
    r = _report("weights_bounded", n)
    _check_counts(r, n)
    assert r.failed == 0


# ------------------------------------------------------------------ V across switching instants


def test_v_jump_bookkeeping_and_verdict_are_computed_correctly() -> None:
    """At each switching instant the suite's V jump equals the independent formula
    -sum_removed (w-1)^2 + (2 gamma/N) sum_added (w_old-1), and the suite's verdict on
    'V nonincreasing' matches the sign of those jumps."""
    n = _n()
    r = _report("v_jumps_bookkeeping", n)
    _check_counts(r, n)
    assert r.failed == 0, r.details.get("counterexample_details")
    # the finding itself is reported, not asserted away
    assert "runs_with_increasing_jump" in r.details


def test_v_nonincreasing_verdict_matches_the_jumps() -> None:
    """The claim 'V never increases' is refuted exactly on the runs whose expected jumps are
    positive (same seed, same cases as the bookkeeping property)."""
    n = _n()
    claim = _report("v_nonincreasing", n)
    book = _report("v_jumps_bookkeeping", n)
    _check_counts(claim, n)
    assert claim.failed == book.details["runs_with_increasing_jump"]
    if claim.failed:
        assert claim.verdict is Verdict.REFUTED
        ev = _replay_counterexample(claim, "v_nonincreasing")
        assert ev.violated and ev.details["at_switching_instant"]


def test_v_jump_of_finding_a_equals_the_reset_term() -> None:
    """Finding (a) on the case of finding (b): all edges of the new tree are newly added, so every
    jump is -sum_removed (w-1)^2 + (2 gamma/N) sum_added (w_old - 1), and V increases."""
    case = _case_b(horizon=2.0)
    design = FC.case_design(case)
    from gpc_verify.run.simulate import simulate

    sim = simulate(case.agent(), case.Q, design, case.topology(), case.x0, case.horizon)
    exp = FM.expected_v_jumps(case, design, sim)
    got = [j["after"] - j["before"] for j in sim.V_jumps]
    assert len(exp) == len(got) == 9
    for e, g in zip(exp, got):
        assert g == pytest.approx(e["delta"], rel=1e-9, abs=1e-12)
        assert e["reset_term"] > 0
    assert max(got) > 0
    ev = FM.score("v_nonincreasing", case, design, sim)
    assert ev.violated


# ------------------------------------------------------------------ consensus


def _case_b(horizon: float = 20.0) -> FC.Case:
    """Finding (b): A = 1, B = 1, Q = 0.05, gamma = 5, N = 4, alternating edge-disjoint spanning
    trees {12, 23, 34}, {13, 14, 24} (1-based) every 0.2 s, x0 = [1, -1, 0.5, -0.5]."""
    return FC.Case(np.array([[1.0]]), np.array([[1.0]]), np.array([[0.05]]), "theorem1",
                  (((0, 1), (1, 2), (2, 3)), ((0, 2), (0, 3), (1, 3))), 0.2, (0, 1),
                  np.array([[1.0], [-1.0], [0.5], [-0.5]]), horizon, gamma=5.0)


@pytest.mark.parametrize("name", ["consensus", "jx_le_jstar_corollary"])
def test_property_verdict_is_consistent(name: str) -> None:
    """Consensus fails under the reset rule, and the Corollary form of J* rests on
    R B B^T R <= eps^2 B B^T, which does not follow from R <= eps I: whatever random cases give,
    the counts must be sound and every counterexample must replay as a violation."""
    n = _n(0.6)
    r = _report(name, n)
    _check_counts(r, n)
    if r.failed:
        ev = _replay_counterexample(r, name)
        assert ev.violated


def test_consensus_fails_on_finding_b() -> None:
    """Under the reset rule consensus fails: the disagreement settles on a nonzero periodic
    orbit, and the linearization at consensus of the period map is unstable."""
    case = _case_b()
    ev = FM.evaluate("consensus", case)
    assert ev.violated, ev.details
    assert ev.details["linearization_unstable"] and ev.details["monodromy_radius"] > 1.0
    assert ev.details["non_decaying"]
    assert ev.details["disagreement_ratio_final"] > 1.0
    # Theorem 1's hypotheses hold: the design is the stabilizing Riccati solution
    design = FC.case_design(case)
    assert design.ok and design.R[0, 0] == pytest.approx((2 + math.sqrt(6)) / 10, rel=1e-10)


def test_monodromy_radius_only_for_disjoint_periodic_switching() -> None:
    case = _case_b()
    design = FC.case_design(case)
    assert FM.consensus_monodromy_radius(case, design) is not None
    shared = FC.Case(case.A, case.B, case.Q, "theorem1", (((0, 1), (1, 2), (2, 3)), ((0, 1), (0, 2), (0, 3))),
                    0.2, (0, 1), case.x0, 2.0, gamma=5.0)
    assert FM.consensus_monodromy_radius(shared, design) is None


# ------------------------------------------------------------------ Corollary form of J*


def test_rbbr_le_eps2_bbt_is_false_for_r_le_eps_i() -> None:
    """The text before Corollary 1: 'R <= eps I means R B B^T R <= eps^2 B B^T'. A 2x2 instance."""
    R = np.array([[1.0, 0.5], [0.5, 1.0]]) / 1.5  # eigenvalues 1, 1/3: R <= I
    B = np.array([[0.0], [1.0]])                  # lambda_max(B B^T) = 1
    eps = 1.0
    assert np.max(np.linalg.eigvalsh(R)) <= eps + 1e-12
    gap = eps**2 * B @ B.T - R @ B @ B.T @ R
    assert np.min(np.linalg.eigvalsh(gap)) < -0.1  # not positive semidefinite


# ------------------------------------------------------------------ published gains


def test_published_gains_on_random_topology_sets() -> None:
    """Section V, Example 1 gains (audit certificate R) on random connected switching sets."""
    n = _n(0.4)
    r = _report("published_gains", n)
    _check_counts(r, n)
    if r.failed:
        assert r.worst_margin < 0


# ------------------------------------------------------------------ reproducibility


def test_property_reports_are_reproducible() -> None:
    a = FP.run_property("vdot_nonpositive", 5, 7)
    b = FP.run_property("vdot_nonpositive", 5, 7)
    assert (a.cases, a.passed, a.failed, a.skipped, a.inconclusive) == (b.cases, b.passed, b.failed, b.skipped,
                                                                        b.inconclusive)
    assert a.worst_margin == b.worst_margin or (math.isnan(a.worst_margin) and math.isnan(b.worst_margin))
    js = a.to_json()
    assert js["verdict"] in ("holds", "refuted", "inconclusive") and js["seed"] == 7


def test_unknown_property() -> None:
    with pytest.raises(KeyError):
        FP.run_property("no_such_property", 1, 0)


@pytest.mark.thorough
@pytest.mark.parametrize("name", sorted(FP.PROPERTIES))
def test_properties_thorough(name: str) -> None:
    n = 200
    r = FP.run_property(name, n, SEED + 1)
    _check_counts(r, n)
    if name in ("vdot_identity", "vdot_nonpositive", "jx_le_jstar", "v_jumps_bookkeeping", "weights_bounded"):
        assert r.failed == 0, r.details.get("counterexample_details")
