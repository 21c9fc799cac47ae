"""Near-miss tests of the notes and details that carry a finding.

Each note is asserted present when its condition holds and absent on the near miss just on the
other side of the condition (the numbers of a run alone do not say what the note says).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gpc_verify
from gpc_verify.core import tolerances
from gpc_verify.core.tolerances import AUDIT_RTOL
from gpc_verify.core.verdict import check_ge, check_le
from gpc_verify.design.audit import audit_given
from gpc_verify.design.methods import design_theorem1
from gpc_verify.design.result import Design
from gpc_verify.inputs.spec import load_spec
from gpc_verify.run.simulate import simulate
from gpc_verify.search import margins as FM
from gpc_verify.search.boundary import _search, boundary
from tests.test_falsify_units import _case

CEX = Path(gpc_verify.__file__).resolve().parent / "counterexamples"


def test_within_tolerance_only_detail_states_the_excess_on_both_kinds() -> None:
    le = check_le("x <= 1", 1.0 + 3e-7, 1.0, 1e-6, "d")
    ge = check_ge("x >= 1", 1.0 - 3e-7, 1.0, 1e-6, "d")
    for c in (le, ge):
        assert c.passed and c.detail.startswith("d; passes within tolerance only")
        assert "fails by 3e-07" in c.detail
    # near misses: the bound met exactly carries no such detail, a value past the tolerance fails
    for c in (check_le("x <= 1", 1.0, 1.0, 1e-6, "d"), check_ge("x >= 1", 1.0, 1.0, 1e-6, "d")):
        assert c.passed and c.detail == "d"
    assert not check_le("x <= 1", 1.0 + 2e-6, 1.0, 1e-6).passed
    assert not check_ge("x >= 1", 1.0 - 2e-6, 1.0, 1e-6).passed
    # an error measure has no exact inequality behind it: no such detail
    assert check_le("err", 3e-7, 0.0, 1e-6, "d", error_measure=True).detail == "d"


def _given_design(K_w: float) -> Design:
    one = np.eye(1)
    return Design("given", 1.0, None, one, one, np.array([[K_w]]), [], {})


@pytest.mark.parametrize("K_w,noted", [(1.0, False), (1.0 + 1e-12, False), (1.0 + 1e-6, True)])
def test_simulation_says_when_r_b_bt_r_differs_from_the_given_k_w(K_w: float, noted: bool) -> None:
    case = _case(horizon=0.5)
    sim = simulate(case.agent(), case.Q, _given_design(K_w), case.topology(), case.x0, case.horizon)
    differs = [n for n in sim.notes if "R B B^T R differs from the given K_w" in n]
    assert bool(differs) is noted
    # whichever holds, the note on J*_x(t)'s integrand is there
    assert any("J*_x(t) uses R B B^T R" in n for n in sim.notes)


@pytest.mark.parametrize("factor,differs", [(0.5, False), (2.0, True)])
def test_audit_note_says_whether_the_given_k_w_differs(factor: float, differs: bool) -> None:
    # K_u = 1: K_u^T K_u = 1, tolerance AUDIT_RTOL * max(1, 1)
    K_w = np.array([[1.0 + factor * AUDIT_RTOL]])
    au = audit_given(np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[1.0]]), 1.0, K_w=K_w)
    kw_notes = [n for n in au.notes if n.startswith("given K_w")]
    assert len(kw_notes) == 1
    assert ("differs from K_u^T K_u = R B B^T R" in kw_notes[0]) is differs
    assert ("agrees with K_u^T K_u" in kw_notes[0]) is (not differs)
    kw_check = next(c for c in au.checks if c.name.startswith("given K_w"))
    assert kw_check.passed is (not differs)


def test_theorem1_design_k_w_note_absent_when_it_is_r_b_bt_r() -> None:
    D = design_theorem1(np.array([[1.0]]), np.array([[1.0]]), np.array([[0.05]]), 5.0)
    case = _case(A=np.array([[1.0]]), Q=np.array([[0.05]]), horizon=0.5)
    sim = simulate(case.agent(), case.Q, D, case.topology(), case.x0, case.horizon)
    assert not any("differs from the given K_w" in n for n in sim.notes)


# ------------------------------------------------------------------ boundary notes


def test_no_crossing_note_says_where_the_criterion_holds() -> None:
    def rho(v: float) -> float:
        return v / 3.0                          # radius 1 at v = 3, consensus below

    below = _search(rho, 1.0, 0.1, 2.9, 1e-6, 7)
    above = _search(rho, 10.0, 3.1, 30.0, 1e-6, 7)
    assert below.threshold is None and any("holds everywhere on the grid" in n for n in below.notes)
    assert above.threshold is None and any("holds nowhere on the grid" in n for n in above.notes)
    # the near miss: a range reaching just past the crossing finds it and has no such note
    found = _search(rho, 1.0, 0.1, 3.1, 1e-6, 7)
    assert found.threshold == pytest.approx(3.0, rel=1e-6) and found.side == "below"
    assert not any("no crossing" in n for n in found.notes)


def test_several_crossings_note_only_with_several_crossings() -> None:
    def two(v: float) -> float:
        return 2.0 - abs(np.log(v))            # radius 1 at v = 1/e and at v = e, < 1 beyond e

    res = _search(two, 2.0, 0.1, 10.0, 1e-6, 11)
    assert res.threshold == pytest.approx(np.e, rel=1e-6) and res.side == "above"
    assert any("2 crossings on the grid" in n for n in res.notes)
    one = _search(two, 2.0, 1.0, 10.0, 1e-6, 11)
    assert one.threshold == pytest.approx(np.e, rel=1e-6) and not any("crossings" in n for n in one.notes)


def test_linear_boundary_has_the_constant_label_and_none_of_the_nonlinear_notes() -> None:
    res = boundary(load_spec(CEX / "consensus_resets.toml"), "gamma", tolerance=1e-4, n_grid=8)
    assert res.linearization == "constant" and res.x0_dependent is False
    for text in ("x0-dependent", "Df has no limit", "leaves every compact set", "never reset"):
        assert not any(text in n for n in res.notes), (text, res.notes)


def test_limit_boundary_names_its_linearization_in_a_note() -> None:
    res = boundary(load_spec(CEX / "theorem2_consensus.toml"), "gamma", tolerance=1e-3, n_grid=6)
    assert res.linearization == "limit" and res.synchronous["trajectory"] == "leaves every compact set"
    assert any("the limit linearization A + lim Df is used" in n for n in res.notes)
    assert not any("x0-dependent" in n for n in res.notes) and res.x0_dependent is False


# ------------------------------------------------------------------ falsifier details


def test_paper_form_refuted_detail_needs_a_converged_run_and_a_final_violation() -> None:
    t = np.array([0.0, 1.0])

    def det(final_jx: float, final_dis: float) -> dict:
        from types import SimpleNamespace

        sim = SimpleNamespace(t=t, J_x=np.array([0.0, final_jx]), J_star=np.ones(2), J_star_corollary=None,
                              disagreement=np.array([1.0, final_dis]))
        return FM.CLAIMS["jx_le_jstar"].margin(_case(), _given_design(1.0), sim)[2]

    tol, conv = tolerances.J_TOL, tolerances.CONVERGED_RATIO
    assert det(1 + 2 * tol, conv / 2)["paper_form_refuted"] is True
    assert det(1 + tol / 2, conv / 2)["paper_form_refuted"] is False        # within the tolerance
    assert det(1 + 2 * tol, conv * 2)["paper_form_refuted"] is False        # not converged


def test_n_independence_note_follows_the_comparison() -> None:
    from types import SimpleNamespace

    from gpc_verify.report.reproduce import CONTRADICTED, REPRODUCED, _example, _n_independence_row, _pipeline

    spec = _example("example1.toml")
    design = _pipeline("example1.toml").design
    same = _n_independence_row(spec, design)
    assert same.verdict == REPRODUCED and same.note.startswith("identical gains")
    # a design that is not the one the routine recomputes: the note says they differ
    other = SimpleNamespace(K_u=np.asarray(design.K_u) * (1 + 1e-6), K_w=np.asarray(design.K_w))
    row = _n_independence_row(spec, other)
    assert row.verdict == CONTRADICTED and "identical" not in row.note and "differ" in row.note


@pytest.mark.parametrize("factor,family", [(0.5, True), (2.0, False)])
def test_check_given_gain_match_and_its_note(factor: float, family: bool) -> None:
    from types import SimpleNamespace

    from gpc_verify.core.tolerances import GAIN_MATCH_RTOL
    from gpc_verify.report.system_check import _riccati_family

    spec = SimpleNamespace(agent=SimpleNamespace(f=None, B=np.array([[1.0]])))
    # B^T R = 2; K_u off by factor * GAIN_MATCH_RTOL relative
    K_u = np.array([[2.0 * (1 + factor * GAIN_MATCH_RTOL)]])
    design = SimpleNamespace(method="given", R=np.array([[2.0]]), K_u=K_u)
    ok, why = _riccati_family(spec, design)
    assert ok is family
    assert ("B^T R = K_u and Theorem 1's inequality" in why) is family
    assert ("B^T R differs from K_u by" in why) is (not family)
