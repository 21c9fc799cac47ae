"""The falsifier (gpc_verify/search/falsify.py) is itself checked.

* Deliberately broken designs must be caught as violating J_x <= J* (Theorem 1 form).
* Changes that do NOT break the claim must not be "caught": J_x <= J* does not involve K_w
  (d/dt x^T(L_N (x) R)x = x^T(L_N (x) (RA + A^T R))x - 2 x^T(L_w (x) R B K_u)x with
  K_u = B^T R), so a K_w scaled down, or K_u = 0, leaves the bound valid.
* True claims are never refuted on a small budget.
* The known findings are found and their counterexample specs reproduce through the CLI path
  (spec parser -> design_for_spec -> simulate).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from gpc_verify.core import tolerances
from gpc_verify.core.budget import work_budget
from gpc_verify.core.verdict import Check
from gpc_verify.design.methods import Design, design_for_spec, design_theorem1
from gpc_verify.inputs.spec import load_spec
from gpc_verify.run.simulate import simulate
from gpc_verify.search import cases as FC
from gpc_verify.search import falsify as F
from gpc_verify.search import margins as FM

REQUIRED = ("jx_le_jstar", "jx_le_jstar_corollary", "v_nonincreasing", "vdot_nonpositive", "consensus")


def test_claim_registry() -> None:
    for name in REQUIRED:
        c = FM.CLAIMS[name]
        assert c.name == name and c.description and c.location and callable(c.margin)
        assert c.tolerance >= 0 and c.methods


# ------------------------------------------------------------------ broken designs


def _synthetic(R: np.ndarray, K_u: np.ndarray, K_w: np.ndarray, gamma: float, note: str) -> Design:
    return Design("given", gamma, None, R, K_u, K_w, [Check("synthetic design (test)", 0.0, 0.0, True)],
                  {"name": note})


def _riccati_with_q_over_100(case: FC.Case) -> Design:
    """R from RA + A^T R - gamma R B B^T R + 2(Q/100) = 0 while J_x uses the real Q."""
    R = design_theorem1(case.A, case.B, case.Q / 100.0, case.gamma).R
    return _synthetic(R, case.B.T @ R, R @ case.B @ case.B.T @ R, case.gamma, "2Q -> Q/100")


def _riccati_with_q_not_2q(case: FC.Case) -> Design:
    """The subtler bug: 2Q replaced by Q in the Riccati equation."""
    R = design_theorem1(case.A, case.B, case.Q / 2.0, case.gamma).R
    return _synthetic(R, case.B.T @ R, R @ case.B @ case.B.T @ R, case.gamma, "2Q -> Q")


def _bound_from_small_r(case: FC.Case) -> Design:
    """Gains from the right R, but J* computed from 0.01 R."""
    R = design_theorem1(case.A, case.B, case.Q, case.gamma).R
    return _synthetic(0.01 * R, case.B.T @ R, R @ case.B @ case.B.T @ R, case.gamma, "J* from 0.01 R")


def _kw_scaled_down(case: FC.Case) -> Design:
    """K_w -> 0.01 K_w, J* from the design's R (J*_x(t) uses R B B^T R)."""
    R = design_theorem1(case.A, case.B, case.Q, case.gamma).R
    return _synthetic(R, case.B.T @ R, 0.01 * R @ case.B @ case.B.T @ R, case.gamma, "K_w -> 0.01 K_w")


def _ku_zero(case: FC.Case) -> Design:
    R = design_theorem1(case.A, case.B, case.Q, case.gamma).R
    return _synthetic(R, 0.0 * case.B.T, R @ case.B @ case.B.T @ R, case.gamma, "K_u -> 0")


@pytest.mark.parametrize("factory", [_riccati_with_q_over_100, _riccati_with_q_not_2q, _bound_from_small_r],
                         ids=["2Q->Q/100", "2Q->Q", "J*-from-0.01R"])
def test_broken_designs_are_caught(factory, tmp_path: Path) -> None:  # noqa: ANN001
    res = F.falsify("jx_le_jstar", budget=10, seed=0, design_factory=factory, out=tmp_path / "cex.toml",
                    optimizer=False)
    assert res.refuted, res.details
    assert res.best_margin < -tolerances.J_TOL
    assert res.counterexample_spec is not None and res.path is not None and res.path.exists()
    assert res.counterexample_spec["design"]["method"] == "given"
    # the spec records the supplied design's own translation factor, the one the run used
    assert res.counterexample_spec["design"]["gamma"] == res.details["confirmed_details"]["design"]["gamma"]


@pytest.mark.parametrize("factory", [_kw_scaled_down, _ku_zero], ids=["K_w->0.01K_w", "K_u->0"])
def test_changes_that_keep_the_bound_valid_are_not_refuted(factory) -> None:  # noqa: ANN001
    """J_x <= J* holds for any K_w >= 0 and any K_u = c B^T R, c >= 0 (the coupling term only
    helps), so these modified designs must not be reported as counterexamples.

    Without coupling (K_u = 0) two of the drawn cases run until any work budget ends them
    ("timeout", not decided, whatever the budget); the decided cases need far fewer than
    60 000 right-hand-side evaluations, so the smaller budget decides the same cases."""
    with work_budget(60_000):
        res = F.falsify("jx_le_jstar", budget=10, seed=1, design_factory=factory)
    assert res.details["statuses"].get("ok", 0) >= 4, res.details["statuses"]
    assert not res.refuted
    assert math.isnan(res.best_margin) or res.best_margin >= -tolerances.J_TOL


# ------------------------------------------------------------------ true claims


@pytest.mark.parametrize("claim", ["jx_le_jstar", "vdot_identity", "vdot_nonpositive", "weights_bounded"])
def test_true_claims_are_never_refuted_on_a_small_budget(claim: str) -> None:
    res = F.falsify(claim, budget=8, seed=3)
    assert not res.refuted, res.details
    assert res.counterexample_spec is None
    assert res.evaluations <= 8


# ------------------------------------------------------------------ the findings


def _cli_reproduce(path: Path) -> dict:
    """What `gpc-verify simulate PATH --json` computes: spec parser, design_for_spec, simulate
    with the spec's integrator settings."""
    spec = load_spec(path)
    design = design_for_spec(spec)
    kw = {k: v for k, v in (("rtol", spec.rtol), ("atol", spec.atol)) if v is not None}
    return simulate(spec.agent, spec.Q, design, spec.topology, spec.x0, spec.horizon, **kw).to_json()


def test_finding_a_v_increases_at_switching_instants(tmp_path: Path) -> None:
    res = F.falsify("v_nonincreasing", budget=6, seed=0, out=tmp_path / "v.toml")
    assert res.refuted and res.best_margin < -tolerances.V_TOL
    out = _cli_reproduce(res.path)
    ups = [j for j in out["lyapunov"]["jumps"] if j["after"] > j["before"]]
    assert ups, out["lyapunov"]
    jump = max(j["after"] - j["before"] for j in out["lyapunov"]["jumps"])
    assert jump == pytest.approx(res.details["confirmed_details"]["max_jump"], rel=1e-9)


def test_finding_b_consensus_fails_under_resets(tmp_path: Path) -> None:
    res = F.falsify("consensus", budget=6, seed=0, out=tmp_path / "c.toml")
    assert res.refuted, res.details
    det = res.details["confirmed_details"]
    assert det["non_decaying"] or det["linearization_unstable"]
    assert res.details["confirmation_2x_horizon"]["margin"] < 0
    spec = load_spec(res.path)
    # edge-disjoint switching graphs: every switch resets every weight (the mechanism)
    g0, g1 = (set(map(tuple, g)) for g in spec.topology.graphs[:2])
    assert not g0 & g1
    out = _cli_reproduce(res.path)
    assert out["disagreement_final"] == pytest.approx(
        det["disagreement_ratio_final"] * float(np.max(np.abs(spec.x0 - spec.x0.mean(axis=0)))), rel=1e-9)
    assert out["disagreement_final"] > tolerances.CONSENSUS_THRESHOLD * float(np.max(np.abs(spec.x0 - spec.x0.mean(0))))


def test_finding_c_corollary_bound_is_violated(tmp_path: Path) -> None:
    """J_x <= J*_cor fails: J*_cor weights the disagreement by eps^2 ||B^T xt||^2 where the proof
    needs ||B^T R xt||^2, and R <= eps I does not give R B B^T R <= eps^2 B B^T."""
    res = F.falsify("jx_le_jstar_corollary", budget=12, seed=0, out=tmp_path / "cor.toml")
    assert res.refuted, res.details
    det = res.details["confirmed_details"]
    spec = load_spec(res.path)
    assert spec.design.method in ("corollary1", "corollary2")
    out = _cli_reproduce(res.path)
    # the CLI's final values are the falsifier's, and the violation is visible in them
    assert out["J_x"] == pytest.approx(det["J_x_final"], rel=1e-9)
    assert out["J_star_corollary"] == pytest.approx(det["J_star_final"], rel=1e-9)
    if det["paper_form_refuted"]:
        assert out["J_x"] > out["J_star_corollary"]
        # the Theorem-form bound still holds on the same run (finding (d))
        assert out["J_x"] <= out["J_star"] * (1 + 1e-9)
    # the design satisfies the corollary's hypotheses (lambda_max(BB^T) <= 1, Xi~ < 0, Rt >= I/eps)
    assert design_for_spec(spec).ok


def test_counterexample_spec_round_trip_is_exact(tmp_path: Path) -> None:
    res = F.falsify("v_nonincreasing", budget=4, seed=5, out=tmp_path / "v.toml")
    assert res.refuted
    case = FC.case_from_spec(load_spec(res.path))
    ev = FM.evaluate("v_nonincreasing", case)
    assert ev.margin == res.best_margin


# ------------------------------------------------------------------ CLI hook


def test_cli_falsify(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.cli.main import main

    assert main(["falsify", "--list"]) == 0
    listed = capsys.readouterr().out
    for name in REQUIRED:
        assert name in listed
    assert main(["falsify", "no_such_claim", "--budget", "5", "--out", str(tmp_path / "x.toml")]) == 2
    assert "unknown claim" in capsys.readouterr().err
    assert main(["falsify"]) == 2
    assert "claim: give a claim" in capsys.readouterr().err
    out = tmp_path / "cex.toml"
    assert main(["falsify", "v_nonincreasing", "--budget", "4", "--seed", "0", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "best margin" in text and str(out) in text and f"gpc-verify simulate {out}" in text
    assert out.exists()
    assert main(["falsify", "vdot_identity", "--budget", "3", "--seed", "0", "--out", str(tmp_path / "none.toml")]) == 0
    assert "no counterexample" in capsys.readouterr().out
    assert not (tmp_path / "none.toml").exists()


def test_falsify_result_json() -> None:
    res = F.falsify("weights_bounded", budget=2, seed=0, optimizer=False)
    js = res.to_json()
    json.dumps(js)
    assert js["claim"] == "weights_bounded" and js["seed"] == 0 and js["evaluations"] <= 2


def test_unknown_claim() -> None:
    with pytest.raises(KeyError):
        F.falsify("nope", budget=1, seed=0)


# ------------------------------------------------------------------ heavier runs


@pytest.mark.thorough
@pytest.mark.parametrize("claim", sorted(FM.CLAIMS))
def test_falsify_thorough(claim: str, tmp_path: Path) -> None:
    res = F.falsify(claim, budget=120, seed=11, out=tmp_path / f"{claim}.toml")
    if claim in ("jx_le_jstar", "vdot_identity", "vdot_nonpositive", "weights_bounded"):
        assert not res.refuted, res.details
    if claim in ("v_nonincreasing", "consensus", "jx_le_jstar_corollary"):
        assert res.refuted, res.details
    if res.refuted:
        assert FM.evaluate(claim, FC.case_from_spec(load_spec(res.path))).violated
