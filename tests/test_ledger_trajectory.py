"""Tests of the trajectory (simulation-based) obligations of the proof ledger.

* every trajectory obligation returns a Verdict with evidence: numeric verdicts state cases and
  tolerance, refutations carry a counterexample with the spec TOML and the CLI command;
* every stored counterexample loads with ``load_spec`` and, re-simulated here through the CLI's path
  (``design_for_spec`` + ``simulate``), reproduces its violation (margins recomputed here);
* planted checks: a true claim (J_x <= J*, Theorem form) is not refuted; a converging run is not
  called a consensus failure.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gpc_verify.claims.ledger import Context, load_obligations
from gpc_verify.core.verdict import Verdict
from gpc_verify.design.methods import design_for_spec
from gpc_verify.inputs.spec import load_spec, loads_spec
from gpc_verify.proofs.xi import _trajectory as TR
from gpc_verify.run.simulate import simulate

from .conftest import ci_results_for
from .ledger_checks import assert_sound_outcome

TRAJ_IDS = (
    "T1.traj.vdot-identity", "T1.traj.vdot<=0", "T1.traj.V-monotone", "T1.eq16.corrected", "T1.eq19", "T1.eq20",
    "T1.assump-bounded", "T1.traj.Jx<=Jstar", "T1.consensus", "T1.statement",
    "T2.traj.vdot<=0", "T2.traj.V-monotone", "T2.traj.Jx<=Jstar", "T2.consensus", "T2.statement",
    "C1.traj.Jx<=Jstar-cor", "C1.statement", "C2.traj.Jx<=Jstar-cor", "C2.statement",
)

CEX_DIR = Path(TR.COUNTEREXAMPLES)


@pytest.fixture(scope="module")
def results(request, shares_ci_ledger):
    return ci_results_for(request, list(TRAJ_IDS))


def _cli_run(path: Path):
    spec = load_spec(path)
    design = design_for_spec(spec)
    kw = {k: v for k, v in (("rtol", spec.rtol), ("atol", spec.atol)) if v is not None}
    sim = simulate(spec.agent, spec.Q, design, spec.topology, spec.x0, spec.horizon, **kw)
    return spec, design, sim


def test_every_trajectory_obligation_is_registered_with_location_and_method():
    obs = {ob.id: ob for ob in load_obligations()}
    for oid in TRAJ_IDS:
        ob = obs[oid]
        assert ob.location.strip() and ob.method.strip() and ob.statement_latex.strip(), oid
    assert obs["T1.assump-bounded"].kind.value == "assumption"


def test_verdicts_and_evidence(results):
    for oid, r in results.items():
        out = r.outcome
        assert_sound_outcome(oid, out)
        if out.verdict == Verdict.REFUTED:
            cex = out.evidence.counterexample
            assert cex is not None, oid
            assert "spec_toml" in cex and "command" in cex, oid
            # a stored spec is named by its locator; a spec that exists only as text in the evidence has
            # no command here (the report writes it next to itself and names it by path)
            if cex.get("spec_path"):
                assert cex["command"] == f"gpc-verify simulate {cex['spec_path']}", oid
            else:
                assert cex["command"] is None, oid
            loads_spec(cex["spec_toml"])  # the evidence's spec is a valid spec
        r.to_json()


def test_expected_verdicts(results):
    v = {k: r.outcome.verdict for k, r in results.items()}
    # planted true claim: the suite's own repair argument proves J_x <= J* (Theorem form)
    assert v["T1.traj.Jx<=Jstar"] != Verdict.REFUTED
    assert v["T2.traj.Jx<=Jstar"] != Verdict.REFUTED
    for oid in ("T1.traj.V-monotone", "T1.consensus", "T1.statement", "T2.consensus", "T2.statement",
                "C1.traj.Jx<=Jstar-cor", "C2.traj.Jx<=Jstar-cor", "C1.statement", "C2.statement"):
        assert v[oid] == Verdict.REFUTED, oid
    d = results["T1.statement"].outcome.evidence.details
    assert any("consensus" in k for k in d["failing_parts"])
    assert any("cost bound" in k for k in d["holding_parts"])


def test_v_monotone_counterexample_jump_formula(results):
    cex = results["T1.traj.V-monotone"].outcome.evidence.counterexample
    j = cex["largest_jump"]
    assert j["simulated"] > 0 and abs(j["formula"] - j["simulated"]) <= 1e-8 * max(1.0, cex["V0"])
    # recompute the jump on the spec written in the evidence
    run = TR.spec_text_run(cex["spec_toml"])
    sim = run["sim"]
    jumps = [b["after"] - b["before"] for b in sim.V_jumps]
    assert max(jumps) == pytest.approx(j["simulated"], rel=1e-6)


@pytest.mark.parametrize("name", ["consensus_resets", "theorem2_consensus", "corollary1_consensus",
                                  "corollary2_consensus"])
def test_stored_consensus_counterexamples_reproduce(name):
    spec, design, sim = _cli_run(CEX_DIR / f"{name}.toml")
    assert design.ok
    T = sim.t[-1]
    period = spec.topology.dwell * len(spec.topology.signal)

    def env(h):
        m = (sim.t > h - period - 1e-12) & (sim.t <= h + 1e-12)
        return float(np.max(np.abs(sim.e[m])))

    d0 = float(np.max(np.abs(sim.e[0])))
    e1, e2 = env(T / 2), env(T)
    assert e2 / d0 > 1e-2            # far from consensus at the horizon
    assert e2 / e1 >= 0.99           # and not decaying from h to 2h


@pytest.mark.parametrize("name", ["corollary1_jstar", "corollary2_jstar"])
def test_stored_jstar_counterexamples_reproduce(name):
    spec, design, sim = _cli_run(CEX_DIR / f"{name}.toml")
    assert design.ok and design.method.startswith("corollary")
    assert float(np.linalg.eigvalsh(spec.agent.B @ spec.agent.B.T).max()) <= 1 + 1e-12
    assert sim.J_x[-1] > 1.5 * sim.J_star_corollary[-1]                # the violation, far beyond tolerances
    assert sim.disagreement[-1] / sim.disagreement[0] <= 1e-4           # converged: tails negligible
    assert sim.J_x[-1] <= sim.J_star[-1]                                # Theorem form still holds
    # J_x and J*_cor recomputed here from densely sampled states (same ODE, fine output grid)
    fine = simulate(spec.agent, spec.Q, design, spec.topology, spec.x0, spec.horizon, samples_per_interval=4000)
    E, t = fine.e, fine.t
    Bm = np.asarray(spec.agent.B)

    def trap(y):
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))

    jcor = float(design.epsilon) * float(np.sum(E[0] ** 2)) + float(design.gamma) * float(design.epsilon) ** 2 * trap(
        np.sum((E @ Bm) ** 2, axis=(1, 2)))
    jx = 2.0 * trap(np.einsum("tij,jk,tik->t", E, spec.Q, E))
    assert jx == pytest.approx(sim.J_x[-1], rel=1e-4)
    assert jcor == pytest.approx(sim.J_star_corollary[-1], rel=1e-4)
    assert jx > 1.5 * jcor


def test_every_stored_file_loads():
    files = sorted(CEX_DIR.glob("*.toml"))
    assert len(files) >= 6
    for f in files:
        spec = load_spec(f)
        assert spec.can_simulate


def test_consensus_criterion_does_not_refute_a_converging_run():
    ctx = Context(profile="ci")
    run = TR.example(ctx, "example1")
    env = TR.consensus_envelopes(run)
    assert not TR.consensus_refuted(env)
