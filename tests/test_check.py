"""``gpc-verify check``: what the suite guarantees for a user's own system (gpc_verify.report.system_check)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from gpc_verify.cli.main import main
from gpc_verify.inputs.resources import bundled_path
from gpc_verify.inputs.spec import dump_spec, parse_spec
from gpc_verify.report.system_check import GUARANTEED, NOT_GUARANTEED, VIOLATED, check_spec

SMALL_GAMMA = """
title = "double integrators on a path and a cycle"
[agent]
A = [[0.0, 1.0], [0.0, 0.0]]
B = [[0.0], [1.0]]
[cost]
Q = [[1.0, 0.0], [0.0, 1.0]]
[design]
method = "theorem1"
gamma = 1.0
[topology]
graphs = [[[1, 2], [2, 3], [3, 4]], [[1, 2], [2, 3], [3, 4], [4, 1]]]
dwell = 0.5
signal = [0, 1]
[initial]
x0 = [[1.0, 0.0], [-1.0, 0.5], [0.5, 0.0], [-0.5, -0.5]]
[simulation]
horizon = 10.0
"""
"""2 min lambda_2 of the path P_4 is 2 (2 - sqrt 2) = 1.17 >= gamma = 1: inside R1.small-gamma."""


def _resets_doc(**changes: Any) -> dict[str, Any]:
    """The stored counterexample consensus_resets (gamma = 5, edge-disjoint trees, dwell 0.2) as a document."""
    doc = tomllib.loads(bundled_path("counterexample", "consensus_resets").read_text())
    doc.pop("refutes", None)
    for key, value in changes.items():
        section, name = key.split("__")
        doc.setdefault(section, {})[name] = value
    return doc


def _status(res: Any) -> dict[str, str]:
    return {g.property: g.status for g in res.guarantees}


def test_stored_consensus_counterexample_is_violated_with_the_hold_fix() -> None:
    spec = parse_spec(_resets_doc(), "consensus_resets.toml")
    res = check_spec(spec, simulate=False)
    st = _status(res)
    assert st["hypotheses"] == GUARANTEED
    assert st["consensus"] == VIOLATED
    cons = res.guarantee("consensus")
    assert cons.evidence["period map"]["criterion"] is True
    assert cons.evidence["period map"]["radius"] > 1
    assert 'reset = "hold"' in cons.fix["diff"]
    # the alternative fix is gamma below 2 min lambda_2 of the spec's own graphs (two paths: 2 (2 - sqrt 2))
    alt = cons.fix["alternatives"][0]
    assert "R1.small-gamma" in alt["basis"]
    new_gamma = float(alt["diff"].split("+gamma = ")[1])
    assert 1.1 < new_gamma <= 2 * (2 - 2 ** 0.5)
    assert res.exit_code == 1
    assert res.boundary is not None and res.boundary["side"] == "below" and res.boundary["threshold"] < 5.0


@pytest.mark.parametrize("name", ["theorem2_consensus", "corollary1_consensus", "corollary2_consensus"])
def test_other_stored_consensus_counterexamples_are_violated(name: str) -> None:
    from gpc_verify.inputs.spec import load_spec

    res = check_spec(load_spec(f"counterexample:{name}"), simulate=False)
    assert _status(res)["consensus"] == VIOLATED
    assert res.exit_code == 1


def test_the_fix_applied_to_the_counterexample_makes_consensus_guaranteed() -> None:
    res = check_spec(parse_spec(_resets_doc(protocol__reset="hold"), "hold.toml"), simulate=False)
    cons = res.guarantee("consensus")
    assert cons.status == GUARANTEED
    assert "R.consensus-hold" in cons.basis
    assert res.exit_code == 0
    # the small-gamma fix, applied: guaranteed by the other repair, under the paper's own reset rule
    gamma = float(check_spec(parse_spec(_resets_doc()), simulate=False).guarantee("consensus")
                  .fix["alternatives"][0]["diff"].split("+gamma = ")[1])
    res2 = check_spec(parse_spec(_resets_doc(design__gamma=gamma)), simulate=False)
    assert res2.guarantee("consensus").status == GUARANTEED
    assert "R1.small-gamma" in res2.guarantee("consensus").basis


def test_small_gamma_design_is_guaranteed_and_its_hold_variant_too() -> None:
    doc = tomllib.loads(SMALL_GAMMA)
    res = check_spec(parse_spec(doc, "small_gamma.toml"))
    st = _status(res)
    assert st == {"hypotheses": GUARANTEED, "consensus": GUARANTEED, "cost_bound": GUARANTEED}
    cons = res.guarantee("consensus")
    assert "R1.small-gamma" in cons.basis
    assert cons.margin["small-gamma condition 2 min lambda_2 - gamma"] > 0.1
    assert cons.evidence["simulation"]["reached"] is True
    cost = res.guarantee("cost_bound")
    assert "T1.repair" in cost.basis and cost.margin["min over the run of (J* - J_x) / J*"] > 0
    assert res.exit_code == 0
    doc["protocol"] = {"reset": "hold"}
    res_h = check_spec(parse_spec(doc, "small_gamma_hold.toml"))
    assert res_h.guarantee("consensus").status == GUARANTEED
    assert "R.consensus-hold" in res_h.guarantee("consensus").basis


def test_stable_but_unproved_is_not_guaranteed_with_its_boundary_margin() -> None:
    # gamma = 3 is below this system's threshold (about 4.4): the linearization is stable, but the only
    # statement that would cover it is the paper's refuted Theorem 1 conclusion
    res = check_spec(parse_spec(_resets_doc(design__gamma=3.0)), simulate=False)
    cons = res.guarantee("consensus")
    assert cons.status == NOT_GUARANTEED
    assert "T1.consensus" in cons.basis
    assert cons.margin["radius now"] < 1
    assert 3.0 < cons.margin["gamma*"] < 5.0
    assert cons.margin["relative margin to the boundary"] > 0
    assert 'reset = "hold"' in cons.fix["diff"]
    assert res.exit_code == 1


def test_keep_rule_above_the_small_gamma_condition_is_not_guaranteed() -> None:
    res = check_spec(parse_spec(_resets_doc(protocol__reset="keep")), simulate=False)
    cons = res.guarantee("consensus")
    assert cons.status == NOT_GUARANTEED
    assert "R.consensus-keep" in cons.basis and "not proved" in cons.basis


def test_corollary_cost_bounds_side_by_side() -> None:
    from gpc_verify.inputs.spec import load_spec

    res = check_spec(load_spec("counterexample:corollary1_jstar"))
    st = _status(res)
    assert st["cost_bound"] == GUARANTEED
    assert st["cost_bound_corollary"] == VIOLATED
    run = res.guarantee("cost_bound").evidence["corollary bounds"]["on this run"]
    assert run["corrected bound holds on the run"] is True
    assert run["paper bound holds on the run"] is False


def test_cli_check_exit_codes_and_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "small_gamma.toml"
    p.write_text(SMALL_GAMMA)
    assert main(["check", str(p), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) >= {"spec", "design", "guarantees", "boundary"}
    assert [g["property"] for g in data["guarantees"]] == ["hypotheses", "consensus", "cost_bound"]
    for g in data["guarantees"]:
        assert set(g) >= {"property", "status", "basis", "evidence", "margin", "fix"}
    q = tmp_path / "resets.toml"
    q.write_text(dump_spec(_resets_doc()))
    assert main(["check", str(q), "--no-simulate"]) == 1
    out = capsys.readouterr().out
    assert "consensus   VIOLATED" in out and 'reset = "hold"' in out
    assert main(["check", str(tmp_path / "missing.toml")]) == 2


def test_design_and_simulate_carry_the_guarantee_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = tmp_path / "resets.toml"
    q.write_text(dump_spec(_resets_doc()))
    cert = tmp_path / "resets.cert.json"
    assert main(["design", str(q), "--certify", str(cert)]) == 0
    text = capsys.readouterr().out
    # the certificate is proved, but it is never printed alone: the consensus verdict follows it
    assert "exact certificate of the theorem's hypotheses: proved" in text
    line = next(ln for ln in text.splitlines() if ln.startswith("guarantees:"))
    assert "consensus (reset 'one') VIOLATED" in line
    assert main(["design", str(q), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["guarantees"]["statuses"]["consensus"] == VIOLATED
    assert data["guarantees"]["all_guaranteed"] is False

    p = tmp_path / "small_gamma.toml"
    p.write_text(SMALL_GAMMA)
    assert main(["simulate", str(p), "--json"]) == 0
    sim = json.loads(capsys.readouterr().out)
    assert sim["verdicts"]["consensus_reached"] is True
    assert sim["verdicts"]["jx_le_jstar"] is True
    assert sim["guarantees"]["all_guaranteed"] is True
    assert main(["simulate", str(p)]) == 0
    out = capsys.readouterr().out
    assert "this run: consensus reached" in out and "this run: J_x <= J* holds" in out


def test_no_design_exists_is_exit_1_and_names_the_field(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "unstabilizable.toml"
    bad.write_text((Path(__file__).parent / "fixtures" / "unstabilizable.toml").read_text())
    for command in (["design", str(bad)], ["design", str(bad), "--json"], ["check", str(bad)]):
        assert main(command) == 1
        err = capsys.readouterr().err
        assert "no design" in err and "agent.B" in err and "not stabilizable" in err
    # bad input stays exit 2
    bad.write_text(bad.read_text().replace("A = [[1.0, 0.0], [0.0, 1.0]]", "A = [[1.0, 0.0]]"))
    assert main(["design", str(bad)]) == 2
    assert "agent.A" in capsys.readouterr().err


# --------------------------------------------------------------------------------------
# design --export, graph shorthand, --set, --version
# --------------------------------------------------------------------------------------


def test_mat_export_read_back_equals_the_design_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np
    from scipy.io import loadmat

    p = tmp_path / "small_gamma.toml"
    p.write_text(SMALL_GAMMA)
    assert main(["design", str(p), "--json"]) == 0
    design = json.loads(capsys.readouterr().out)
    mat = tmp_path / "gains.mat"
    assert main(["design", str(p), "--export", str(mat)]) == 0
    got = loadmat(str(mat))
    for name in ("K_u", "K_w", "R"):
        np.testing.assert_array_equal(got[name], np.array(design[name]))
    assert float(got["gamma"].squeeze()) == design["gamma"]
    assert str(got["method"].squeeze()) == "theorem1"
    assert "epsilon" not in got  # a Theorem 1 design has no epsilon
    # the same values as .npz and .json
    npz, js = tmp_path / "gains.npz", tmp_path / "gains.json"
    assert main(["design", str(p), "--export", str(npz)]) == 0
    assert main(["design", str(p), "--export", str(js)]) == 0
    with np.load(npz) as z:
        np.testing.assert_array_equal(z["K_u"], np.array(design["K_u"]))
    assert json.loads(js.read_text())["K_w"] == design["K_w"]
    # never over an existing file, never an unknown format: exit 2 naming the option, nothing written
    capsys.readouterr()
    assert main(["design", str(p), "--export", str(mat)]) == 2
    assert "--export" in capsys.readouterr().err
    assert main(["design", str(p), "--export", str(tmp_path / "gains.csv")]) == 2
    assert not (tmp_path / "gains.csv").exists()
    assert sorted(x.name for x in tmp_path.iterdir()) == ["gains.json", "gains.mat", "gains.npz", "small_gamma.toml"]


def test_graph_shorthand_equals_the_edge_lists() -> None:
    from gpc_verify.core.errors import SpecError
    from gpc_verify.inputs.model import graph_shorthand

    assert graph_shorthand("ring:4", "g") == [[1, 2], [2, 3], [3, 4], [4, 1]]
    assert graph_shorthand("star:4", "g") == [[1, 2], [1, 3], [1, 4]]
    assert graph_shorthand("path:3", "g") == [[1, 2], [2, 3]]
    assert graph_shorthand("complete:3", "g") == [[1, 2], [1, 3], [2, 3]]
    doc = tomllib.loads(SMALL_GAMMA)
    explicit = parse_spec(doc)
    doc["topology"]["graphs"] = ["path:4", "ring:4"]
    short = parse_spec(doc)
    assert short.topology.graphs == explicit.topology.graphs
    for bad, msg in (("ring:2", "N >= 3"), ("wheel:5", "unknown graph"), ("star:x", "integer"),
                     ("complete:1000", "edges")):
        doc["topology"]["graphs"] = ["path:4", bad]
        with pytest.raises(SpecError, match=msg) as exc:
            parse_spec(doc)
        assert exc.value.field == "topology.graphs[1]"


def test_set_overrides_and_version(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = tmp_path / "resets.toml"
    q.write_text(dump_spec(_resets_doc()))
    # the counterexample's consensus is violated; with the fix given on the command line it is guaranteed
    assert main(["check", str(q), "--no-simulate", "--set", "protocol.reset=hold"]) == 0
    capsys.readouterr()
    assert main(["design", str(q), "--json", "--set", "design.gamma=3"]) == 0
    assert json.loads(capsys.readouterr().out)["gamma"] == 3.0
    assert main(["design", str(q), "--set", "design.gamma"]) == 2
    assert "--set" in capsys.readouterr().err
    assert main(["design", str(q), "--set", "design.gama=3"]) == 2
    assert "design.gama" in capsys.readouterr().err
    assert main(["check", str(q), "--no-simulate", "--set", "protocol.reset=sometimes"]) == 2
    assert "protocol.reset" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    import gpc_verify

    assert capsys.readouterr().out.strip() == f"gpc-verify {gpc_verify.__version__}"


# --------------------------------------------------------------------------------------
# the report's "Your systems" goes through the same pipeline as simulate and check
# --------------------------------------------------------------------------------------


_SCHEMA_FILE = Path(__file__).parents[1] / "gpc_verify" / "report" / "schemas" / "report.schema.json"
_SCHEMA = json.loads(_SCHEMA_FILE.read_text())
SPEC_ENTRY_SCHEMA = {"$defs": _SCHEMA["$defs"], "$ref": "#/$defs/specEntry"}


def test_report_spec_entry_agrees_with_simulate_for_every_reset_rule(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.inputs.spec import load_spec
    from gpc_verify.report.html import spec_entry
    from gpc_verify.run.pipeline import SpecRun

    finals = {}
    for reset in ("one", "keep", "hold"):
        p = tmp_path / f"resets_{reset}.toml"
        p.write_text(dump_spec(_resets_doc(protocol__reset=reset, simulation__horizon=20.0)))
        assert main(["simulate", str(p), "--json"]) == 0
        cli = json.loads(capsys.readouterr().out)
        entry, _ = spec_entry(SpecRun(str(p), "", load_spec(p)), f"spec-{reset}", p)
        rep = entry["simulation"]
        for key in ("J_x", "J_star", "disagreement_final", "max_weight"):
            assert rep[key] == cli[key], (reset, key)
        assert entry["guarantees"]["statuses"] == cli["guarantees"]["statuses"]
        jsonschema.validate(json.loads(json.dumps(entry)), SPEC_ENTRY_SCHEMA)
        finals[reset] = rep["disagreement_final"]
    # the three rules give three different runs: a caller that dropped the rule would not match
    assert len({round(v, 12) for v in finals.values()}) == 3
    assert finals["one"] > 100 * min(finals["keep"], finals["hold"])


def test_a_pipeline_run_on_another_horizon_keeps_the_spec_reset_rule_and_tolerances(tmp_path: Path) -> None:
    """Section V's runs on other signals go through SpecRun.simulate(topology=, horizon=): the spec's
    reset rule and [simulation] tolerances stay, only the signal or the horizon changes."""
    import numpy as np

    from gpc_verify.inputs.spec import load_spec
    from gpc_verify.run.pipeline import SpecRun
    from gpc_verify.run.simulate import simulate

    p = tmp_path / "resets_keep.toml"
    p.write_text(dump_spec(_resets_doc(protocol__reset="keep", simulation__horizon=20.0,
                                       simulation__rtol=1e-7, simulation__atol=1e-9)))
    run = SpecRun(str(p), "", load_spec(p))
    short = run.simulate(horizon=3.0)
    spec = run.spec
    kept = simulate(spec.agent, spec.Q, run.design, spec.topology, spec.x0, 3.0, reset="keep", rtol=1e-7, atol=1e-9)
    one = simulate(spec.agent, spec.Q, run.design, spec.topology, spec.x0, 3.0, reset="one", rtol=1e-7, atol=1e-9)
    assert short.t[-1] == 3.0 and np.array_equal(short.e, kept.e)
    assert not np.array_equal(short.e, one.e)


# --------------------------------------------------------------------------------------
# falsify --spec: attack the user's own system
# --------------------------------------------------------------------------------------


def _withheld_spec(tmp_path: Path) -> Path:
    """consensus_resets' agent, design and graphs, with its own signal, x0 and horizon withheld."""
    doc = _resets_doc()
    for key in ("initial", "simulation", "notes"):
        doc.pop(key)
    doc["topology"].pop("signal")
    p = tmp_path / "withheld.toml"
    p.write_text(dump_spec(doc))
    return p


def test_falsify_spec_finds_the_consensus_counterexample_with_signal_and_x0_withheld(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.inputs.spec import load_spec

    p = _withheld_spec(tmp_path)
    out = tmp_path / "found.toml"
    assert main(["falsify", "--spec", str(p), "--claim", "consensus", "--budget", "12", "--seed", "20261214",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "re-decide: gpc-verify check" in text
    found = load_spec(out)
    # the agent, design and graphs are the spec's; the dwell time is at least the spec's
    assert found.topology.graphs == load_spec(p).topology.graphs
    assert found.design.method == "theorem1" and found.design.gamma == 5.0
    assert found.topology.dwell >= 0.2
    res = check_spec(found, simulate=False)
    assert res.guarantee("consensus").status == VIOLATED
    assert main(["check", str(out), "--no-simulate"]) == 1
    # bad input names the option
    capsys.readouterr()
    assert main(["falsify", "--spec", str(p), "--claim", "jx_le_jstar_corollary", "--out",
                 str(tmp_path / "x.toml")]) == 2
    assert "--claim" in capsys.readouterr().err


def test_large_systems_skip_the_period_map_and_say_so() -> None:
    doc = tomllib.loads(SMALL_GAMMA)
    doc["topology"]["graphs"] = ["ring:201", "star:201"]
    doc["design"]["gamma"] = 5.0
    del doc["initial"], doc["simulation"]
    res = check_spec(parse_spec(doc), simulate=False)
    cons = res.guarantee("consensus")
    assert cons.status == NOT_GUARANTEED
    assert res.boundary is None and "gpc-verify boundary" in cons.evidence["boundary"]
    assert "period map" not in cons.evidence


def test_simulate_plot_writes_the_run_figures_once(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "small_gamma.toml"
    p.write_text(SMALL_GAMMA)
    figs = tmp_path / "figs"
    assert main(["simulate", str(p), "--plot", str(figs)]) == 0
    names = sorted(x.name for x in figs.iterdir())
    assert names == sorted(f"{n}.{e}" for n in ("cost", "disagreement_weights", "lyapunov") for e in ("png", "svg"))
    assert (figs / "cost.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    assert (figs / "cost.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = {n: (figs / n).read_bytes() for n in names}
    capsys.readouterr()
    assert main(["simulate", str(p), "--plot", str(figs)]) == 2  # never overwritten
    assert "--plot" in capsys.readouterr().err
    assert {n: (figs / n).read_bytes() for n in names} == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["figs", "small_gamma.toml"]  # no temporary left


def test_campaign_on_the_users_system_refutes_consensus_as_falsify_does(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.inputs.spec import load_spec

    p = _withheld_spec(tmp_path)
    out = tmp_path / "campaign"
    assert main(["campaign", "consensus", "--spec", str(p), "--cases", "4", "--workers", "1", "--seed", "3",
                 "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["failed"] >= 1 and data["verdict"] == "refuted"
    files = [Path(c["file"]) for c in data["counterexamples"]]
    assert files and all(f.parent == out for f in files)
    found = load_spec(files[0])
    assert found.topology.graphs == load_spec(p).topology.graphs and found.design.gamma == 5.0
    assert found.topology.dwell >= 0.2
    assert check_spec(found, simulate=False).guarantee("consensus").status == VIOLATED
    assert main(["campaign", "jx_le_jstar_corollary", "--spec", str(p), "--cases", "2"]) == 2
