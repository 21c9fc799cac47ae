"""Tests of gpc_verify.boundary: where consensus holds under the reset rule.

The radius at the returned threshold is 1 within the stated tolerance, simulations of the
nonlinear adaptive system just inside / just outside agree with the reported side, the period
map's radius agrees with an independent product of exponentials, and bad input exits 2 naming
the field.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

import gpc_verify
from gpc_verify import falsify as F
from gpc_verify.boundary import (
    boundary,
    check_sides,
    period_radius,
    persistent_edges,
    radius_function,
    threshold_table,
)
from gpc_verify.cli import main
from gpc_verify.errors import SpecError
from gpc_verify.spec import dump_spec, load_spec, loads_spec

CEX = Path(gpc_verify.__file__).resolve().parent / "counterexamples"
STORED = [("consensus_resets", "gamma", "below"), ("corollary1_consensus", "epsilon", "above"),
          ("theorem2_consensus", "gamma", "below"), ("corollary2_consensus", "epsilon", "above")]


@pytest.mark.parametrize("name,parameter,side", STORED)
def test_threshold_radius_is_one_and_simulations_agree_with_the_side(name, parameter, side):
    spec = load_spec(CEX / f"{name}.toml")
    res = boundary(spec, parameter, tolerance=1e-6, n_grid=12)
    # the stored spec is a counterexample: its radius is > 1
    assert res.radius_in_spec > 1.0
    assert res.threshold is not None and res.side == side
    assert res.radius_tolerance is not None and res.radius_tolerance < 1e-4
    assert abs(res.radius_at_threshold - 1.0) <= res.radius_tolerance
    # the bracket is narrow: one step of the tolerance either side crosses 1
    lo, hi = res.threshold * (1 - 1e-5), res.threshold * (1 + 1e-5)
    rho = radius_function(spec, parameter)[0]
    assert (rho(lo) - 1.0) * (rho(hi) - 1.0) < 0
    chk = check_sides(spec, parameter, res.threshold, res.side)
    assert chk["inside"]["converged"], chk["inside"]
    assert chk["outside"]["failed"], chk["outside"]
    assert chk["inside"]["radius"] < 1.0 < chk["outside"]["radius"]


def test_period_radius_matches_an_independent_product_of_exponentials():
    spec = load_spec(CEX / "consensus_resets.toml")
    case = F.case_from_spec(spec)
    des = F.case_design(case)
    # independent: full-space product, restricted to the disagreement subspace by projection
    N = case.n
    Pn = np.eye(N) - np.ones((N, N)) / N
    M = np.eye(N)
    for s in case.signal:
        L = np.zeros((N, N))
        for i, k in case.graphs[s]:
            L[i, i] += 1
            L[k, k] += 1
            L[i, k] -= 1
            L[k, i] -= 1
        M = sla.expm((float(case.A[0, 0]) * np.eye(N) - float(des.K_u[0, 0]) * L) * case.dwell) @ M
    ref = float(np.max(np.abs(np.linalg.eigvals(Pn @ M @ Pn))))
    assert period_radius(case, des) == pytest.approx(ref, rel=1e-10)
    assert period_radius(case, des) == pytest.approx(F.consensus_monodromy_radius(case, des), rel=1e-12)


def test_dwell_threshold_where_fast_switching_is_needed():
    # two edge-disjoint paths on 5 agents, gamma = 1.5: each path alone (weights 1) is unstable,
    # fast switching averages them into a stable system -> consensus only for short dwell times
    spec = load_spec(CEX / "consensus_resets.toml")
    doc = dict(spec.raw)
    doc["design"] = {"method": "theorem1", "gamma": 1.5}
    doc["topology"] = {"graphs": [[[1, 2], [2, 3], [3, 4], [4, 5]], [[1, 3], [3, 5], [2, 5], [2, 4]]],
                       "dwell": 0.5, "signal": [0, 1]}
    doc["initial"] = {"x0": [[1.0], [-1.0], [0.5], [-0.5], [0.2]]}
    s5 = loads_spec(dump_spec(doc))
    res = boundary(s5, "dwell", 0.01, 20.0, tolerance=1e-6, n_grid=12)
    assert res.side == "below" and res.threshold is not None
    assert abs(res.radius_at_threshold - 1.0) <= res.radius_tolerance
    chk = check_sides(s5, "dwell", res.threshold, res.side)
    assert chk["agree"], chk
    # the spec's two paths on 4 agents commute: at gamma = 5 no dwell time gives consensus
    res5 = boundary(spec, "dwell", 0.01, 10.0, n_grid=10)
    assert res5.threshold is None and all(r > 1 for _, r in res5.samples)
    assert any("nowhere" in n for n in res5.notes)


def test_threshold_depends_on_dwell_and_topology():
    spec = load_spec(CEX / "consensus_resets.toml")
    five = [[(0, 1), (1, 2), (2, 3), (3, 4)], [(0, 2), (2, 4), (1, 4), (1, 3)]]
    rows = threshold_table(spec, [0.05, 5.0], [("spec", None), ("N=5 disjoint paths", five)], lo=0.05, hi=500)
    thr = {(r["topology"], r["dwell"]): r["threshold"] for r in rows}
    assert all(r["persistent_edges"] == 0 and r["side"] == "below" for r in rows)
    # the spec's two paths commute (their Laplacians sum to K_4's): dwell-independent threshold
    assert thr[("spec", 0.05)] == pytest.approx(thr[("spec", 5.0)], rel=1e-3)
    # the five-agent pair does not: the threshold moves with the dwell time, and with the topology
    assert thr[("N=5 disjoint paths", 5.0)] < 0.8 * thr[("N=5 disjoint paths", 0.05)]
    assert thr[("N=5 disjoint paths", 0.05)] < 0.8 * thr[("spec", 0.05)]


def test_persistent_edges_are_reported():
    spec = load_spec(CEX / "consensus_resets.toml")
    case = F.case_from_spec(spec)
    assert persistent_edges(case) == []
    shared = replace(case, graphs=(((0, 1), (1, 2), (2, 3)), ((0, 1), (0, 2), (0, 3))))
    assert persistent_edges(shared) == [(0, 1)]


def test_non_periodic_signal_uses_the_growth_rate_per_interval():
    text = (CEX / "consensus_resets.toml").read_text().replace("signal = [0, 1]", 'signal = "random"\nseed = 3')
    spec = loads_spec(text)
    rho, value, _case, criterion = radius_function(spec, "gamma")
    assert "non-periodic" in criterion
    r = rho(value)
    assert math.isfinite(r) and r > 0
    # a large gain makes the linearization contract on every interval
    assert rho(0.05) < 1.0


def test_boundary_refuses_keep_and_wrong_parameters():
    spec = load_spec(CEX / "consensus_resets.toml")
    with pytest.raises(SpecError, match="protocol.reset"):
        boundary(replace(spec, reset="keep"), "gamma")
    with pytest.raises(SpecError, match="design.epsilon"):
        boundary(spec, "epsilon")
    with pytest.raises(SpecError, match="--parameter"):
        boundary(spec, "mu")
    with pytest.raises(SpecError, match="--range"):
        boundary(spec, "gamma", 5.0, 1.0)


def test_cli_boundary_json_and_plot(tmp_path, capsys):
    png = tmp_path / "b.png"
    rc = main(["boundary", str(CEX / "consensus_resets.toml"), "--parameter", "gamma", "--range", "1", "20",
               "--json", "--plot", str(png)])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("parameter", "threshold", "tolerance", "radius_at_threshold", "side", "samples"):
        assert key in out
    assert out["parameter"] == "gamma" and out["side"] == "below"
    assert 1 <= out["threshold"] <= 20 and abs(out["radius_at_threshold"] - 1) < 1e-4
    assert all(len(s) == 2 for s in out["samples"])
    assert png.exists() and png.read_bytes()[:4] == b"\x89PNG"


def test_cli_boundary_bad_input_exits_2(tmp_path, capsys):
    bad = tmp_path / "keep.toml"
    bad.write_text((CEX / "consensus_resets.toml").read_text() + '\n[protocol]\nreset = "keep"\n')
    assert main(["boundary", str(bad), "--parameter", "gamma"]) == 2
    assert "protocol.reset" in capsys.readouterr().err
    assert main(["boundary", str(CEX / "consensus_resets.toml"), "--parameter", "gamma", "--range", "0", "1"]) == 2
    assert "--range" in capsys.readouterr().err
