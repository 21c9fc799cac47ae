"""Tests of gpc_verify.search.boundary: where consensus holds under the reset rule.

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
from scipy.integrate import solve_ivp

import gpc_verify
from gpc_verify.cli.main import main
from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.spec import dump_spec, load_spec, loads_spec
from gpc_verify.search import cases as FC
from gpc_verify.search import margins as FM
from gpc_verify.search.boundary import boundary, threshold_table
from gpc_verify.search.linearization import (
    consensus_linearization,
    period_radius,
    persistent_edges,
    radius_function,
)
from gpc_verify.search.side_checks import check_sides

CEX = Path(gpc_verify.__file__).resolve().parent / "counterexamples"
STORED = [("consensus_resets", "gamma", "below"), ("corollary1_consensus", "epsilon", "above"),
          ("theorem2_consensus", "gamma", "below"), ("corollary2_consensus", "epsilon", "above")]


@pytest.mark.parametrize("name,parameter,side", STORED)
def test_threshold_radius_is_one_at_the_threshold(name, parameter, side):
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
    assert res.linearization == ("constant" if spec.agent.f is None else "limit")


def _laplacian(n: int, edges) -> np.ndarray:
    """The 0-1 Laplacian of an edge list, built by hand (an independent reference)."""
    L = np.zeros((n, n))
    for i, k in edges:
        L[i, i] += 1
        L[k, k] += 1
        L[i, k] -= 1
        L[k, i] -= 1
    return L


def _assert_sides_agree(chk: dict, side_offset: float = 0.02) -> None:
    assert chk["offset"] == side_offset
    for label, trend in (("inside", "decay"), ("outside", "growth")):
        run = chk[label]
        assert run["trend"] == trend, run
        assert not run["horizon_capped"], run
        # the window is long enough that the trend is established beyond the decision factor
        assert run["periods"] >= run["predicted_periods"] - 2, run
    assert chk["inside"]["converged"] and chk["outside"]["failed"]
    assert chk["inside"]["radius"] < 1.0 < chk["outside"]["radius"]
    assert chk["agree"] and not chk["contradicts"]


@pytest.mark.parametrize("name,parameter,side", STORED)
def test_ledger_boundaries_agree_with_simulations_at_2_percent(ci_ledger, name, parameter, side):
    """The side checks at -/+ 2 % of the four stored boundaries, read from the shared ci ledger run
    (``R1.boundary`` runs ``boundary(..., check=True)`` on each; the direct runs are the thorough
    tests below)."""
    ob = next(r for r in ci_ledger if r.obligation.id == "R1.boundary")
    row = next(b for b in ob.outcome.evidence.details["boundaries"] if b["spec"].endswith(f"/{name}.toml"))
    spec = load_spec(CEX / f"{name}.toml")
    assert row["parameter"] == parameter and row["side"] == side and not row["x0_dependent"]
    assert row["linearization"] == ("constant" if spec.agent.f is None else "limit")
    assert abs(row["radius_at_threshold"] - 1.0) <= row["radius_tolerance"] < 1e-4
    _assert_sides_agree(row["checks"])
    for label in ("inside", "outside"):  # the measured growth per period is the predicted radius's
        run = row["checks"][label]
        assert abs(math.log(run["rho_sim"]) - math.log(run["radius"])) < 0.2 * abs(math.log(run["radius"]))
    if name == "theorem2_consensus":
        # the run's mean leaves every compact set (Df -> 0); the linearization at the point mean(x0)
        # gives another threshold: the one the old criterion reported
        assert row["synchronous_trajectory"] == "leaves every compact set"
        case = FC.case_from_spec(spec)
        assert boundary_with_constant(spec, np.asarray(case.A) + 0.05) < row["threshold"] * 0.98


@pytest.mark.thorough
def test_theorem2_gamma_boundary_agrees_with_simulations_at_2_percent():
    # Lipschitz agents, mean(x0) = 0 is an unstable equilibrium of x' = x + 0.05 tanh(x): the simulated
    # run's mean leaves every compact set, Df -> 0, and the linear part is A, not A + Df(0)
    spec = load_spec(CEX / "theorem2_consensus.toml")
    res = boundary(spec, "gamma", tolerance=1e-6, n_grid=12, check=True)
    assert res.linearization == "limit" and res.synchronous["trajectory"] == "leaves every compact set"
    assert res.synchronous["Df_limit"] == [[0.0]]
    assert not res.x0_dependent
    # the linearization at the point mean(x0) gives another threshold: the one the old criterion reported
    case = FC.case_from_spec(spec)
    at_mean = boundary_with_constant(spec, np.asarray(case.A) + 0.05)
    assert at_mean < res.threshold * 0.98
    assert res.side == "below"
    _assert_sides_agree(res.checks)
    # the measured growth per period on the window is the predicted radius's
    for label in ("inside", "outside"):
        run = res.checks[label]
        assert abs(math.log(run["rho_sim"]) - math.log(run["radius"])) < 0.2 * abs(math.log(run["radius"]))


def boundary_with_constant(spec, A_c) -> float:
    """The gamma threshold of the period map with a fixed linear part ``A_c`` (bisection on rho)."""
    case = FC.case_from_spec(spec)

    def rho(g):
        c = replace(case, gamma=g)
        return period_radius(c, FC.case_design(c), A_c=A_c)

    lo, hi = 3.0, 8.0
    assert rho(lo) < 1.0 < rho(hi)
    for _ in range(40):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if rho(mid) < 1.0 else (lo, mid)
    return math.sqrt(lo * hi)


def test_side_checks_contradict_the_linearization_at_mean_x0():
    # the threshold of A + Df(mean(x0)) is contradicted at +2 %: the adaptive system still converges there
    spec = load_spec(CEX / "theorem2_consensus.toml")
    case = FC.case_from_spec(spec)
    wrong = boundary_with_constant(spec, np.asarray(case.A) + 0.05)
    chk = check_sides(spec, "gamma", wrong, "below")
    assert chk["outside"]["trend"] == "decay" and chk["outside"]["converged"], chk["outside"]
    assert chk["contradicts"] and not chk["agree"]


@pytest.mark.thorough
@pytest.mark.parametrize("name,parameter", [("corollary2_consensus", "epsilon"), ("consensus_resets", "gamma"),
                                            ("corollary1_consensus", "epsilon")])
def test_stored_boundaries_agree_with_simulations_at_2_percent(name, parameter):
    spec = load_spec(CEX / f"{name}.toml")
    res = boundary(spec, parameter, tolerance=1e-6, n_grid=12, check=True)
    _assert_sides_agree(res.checks)
    assert res.linearization == ("constant" if spec.agent.f is None else "limit")


def _shifted(name: str, replacements: dict[str, str]):
    text = (CEX / f"{name}.toml").read_text()
    for old, new in replacements.items():
        assert old in text
        text = text.replace(old, new)
    return loads_spec(text)


def test_mean_that_is_not_an_equilibrium_follows_the_simulated_trajectory():
    # mean(x0) = 0.7 is not an equilibrium of x' = x + 0.05 tanh(x); the run's mean escapes to +inf
    spec = _shifted("theorem2_consensus", {"x0 = [[1.0], [-1.0], [0.5], [-0.5]]":
                                           "x0 = [[1.7], [-0.3], [1.2], [0.2]]"})
    res = boundary(spec, "gamma", tolerance=1e-6, n_grid=12)
    assert res.linearization == "limit" and res.synchronous["trajectory"] == "leaves every compact set"
    assert res.synchronous["mean_at_horizon"][0] > 1e6
    ref = boundary(load_spec(CEX / "theorem2_consensus.toml"), "gamma", tolerance=1e-6, n_grid=12)
    assert res.threshold == pytest.approx(ref.threshold, rel=1e-5)


def test_several_attractors_make_the_boundary_x0_dependent():
    # x' = x - 1.5 tanh(x): 0 is stable (Df = -1.5), beyond +-1.37 the trajectory escapes (Df -> 0).
    # mean(x0) = 0.25 is not an equilibrium; the simulated run's mean settles at 0, where consensus holds
    # for every gamma of the range, while a shifted mean escapes and has a threshold
    spec = _shifted("theorem2_consensus", {'f = ["0.05*tanh(x1)"]': 'f = ["-1.5*tanh(x1)"]',
                                           "lipschitz = 0.05": "lipschitz = 1.5",
                                           "x0 = [[1.0], [-1.0], [0.5], [-0.5]]":
                                           "x0 = [[1.75], [-1.25], [0.75], [-0.25]]"})
    res = boundary(spec, "gamma", 1.0, 100.0, tolerance=1e-4, n_grid=10)
    assert res.linearization == "limit" and res.synchronous["trajectory"] == "settles at an equilibrium"
    assert res.synchronous["Df_limit"][0][0] == pytest.approx(-1.5, rel=1e-6)
    assert res.radius_in_spec < 1.0 and res.threshold is None
    assert res.x0_dependent and any("x0-dependent" in n for n in res.notes)
    escaped = [s for s in res.x0_samples if not s["same_as_run"]]
    assert escaped and all(s["trajectory"] == "leaves every compact set" for s in escaped)
    # the escaping trajectory's linear part is A: consensus only below a gamma threshold in the range
    assert all(s["Df_limit"] == [[0.0]] and s["threshold"] is not None and s["side"] == "below" for s in escaped)
    assert all(s["radius_in_spec"] > res.radius_in_spec for s in escaped)
    out = res.to_json()
    assert out["x0_dependent"] is True and len(out["x0_samples"]) == 2


def test_period_radius_matches_an_independent_product_of_exponentials():
    spec = load_spec(CEX / "consensus_resets.toml")
    case = FC.case_from_spec(spec)
    des = FC.case_design(case)
    # independent: full-space product, restricted to the disagreement subspace by projection
    N = case.n
    Pn = np.eye(N) - np.ones((N, N)) / N
    M = np.eye(N)
    for s in case.signal:
        L = _laplacian(N, case.graphs[s])
        M = sla.expm((float(case.A[0, 0]) * np.eye(N) - float(des.K_u[0, 0]) * L) * case.dwell) @ M
    ref = float(np.max(np.abs(np.linalg.eigvals(Pn @ M @ Pn))))
    assert period_radius(case, des) == pytest.approx(ref, rel=1e-10)
    assert period_radius(case, des) == pytest.approx(FM.consensus_monodromy_radius(case, des), rel=1e-12)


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
    case = FC.case_from_spec(spec)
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
    assert out["linearization"] == "constant" and out["x0_dependent"] is False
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


def test_cli_boundary_json_names_the_limit_linearization(capsys):
    rc = main(["boundary", "counterexample:theorem2_consensus", "--parameter", "gamma", "--range", "3", "8",
               "--tolerance", "1e-4", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["linearization"] == "limit"
    assert out["synchronous_trajectory"]["trajectory"] == "leaves every compact set"
    assert "'limit'" in out["criterion"]
    rc = main(["boundary", "counterexample:theorem2_consensus", "--parameter", "gamma", "--range", "3", "8",
               "--tolerance", "1e-4"])
    assert rc == 0
    assert "linearization: limit" in capsys.readouterr().out


def test_limit_cycle_gives_the_along_trajectory_growth_of_the_variational_flow():
    # x'' = -x + (0.4 tanh(x') - 0.2 x') has a limit cycle: Df(s(t)) is periodic and has no limit
    spec = load_spec(Path(__file__).parent / "fixtures" / "limit_cycle_agent.toml")
    case = FC.case_from_spec(spec)
    lin, _ = consensus_linearization(case, x0_samples=False)
    assert lin.kind == "along-trajectory" and lin.details["trajectory"] == "Df does not settle"
    des = FC.case_design(case)
    got = period_radius(case, des, linearization=lin)
    # independent: the variational equation integrated by solve_ivp with the analytic Df on the same window
    N, d = case.n, case.d
    U = sla.null_space(np.ones((1, N)))
    BK = np.asarray(case.B) @ np.asarray(des.K_u)
    dwell, n_sig = case.dwell, len(case.signal)
    k0 = int((0.5 * lin.duration) // dwell)
    n_iv = int(lin.duration // dwell) - k0
    n_iv -= n_iv % n_sig
    log_norm, Phi = 0.0, np.eye((N - 1) * d)
    for k in range(n_iv):
        g = case.signal[(lin.phase + k0 + k) % n_sig]
        L = _laplacian(N, case.graphs[g])
        LBK = np.kron(U.T @ L @ U, BK)

        def rhs(t, y, LBK=LBK):
            x2 = float(lin.trajectory(np.array([t]))[1, 0])
            J = np.array(case.A, float) + np.array([[0.0, 0.0], [0.0, 0.4 / np.cosh(x2) ** 2 - 0.2]])
            M = np.kron(np.eye(N - 1), J) - LBK
            return (M @ y.reshape(M.shape)).ravel()

        t0 = (k0 + k) * dwell
        sol = solve_ivp(rhs, (t0, t0 + dwell), Phi.ravel(), rtol=1e-10, atol=1e-12)
        Phi = sol.y[:, -1].reshape(Phi.shape)
        nrm = np.linalg.norm(Phi, 2)
        log_norm += math.log(nrm)
        Phi = Phi / nrm
    ref = math.exp(log_norm / (n_iv // n_sig))
    assert got == pytest.approx(ref, rel=1e-3)
    assert 0.0 < got < 1.0


def test_escaping_trajectory_without_a_limit_of_df_is_refused(tmp_path, capsys):
    # x' = x + 0.05 sin(x): the mean escapes and Df = 0.05 cos(s(t)) oscillates ever faster (no limit)
    path = tmp_path / "sin.toml"
    path.write_text((CEX / "theorem2_consensus.toml").read_text().replace("0.05*tanh(x1)", "0.05*sin(x1)"))
    assert main(["boundary", str(path), "--parameter", "gamma", "--range", "3", "8"]) == 2
    err = capsys.readouterr().err
    assert "agent.f" in err and ("no limit" in err or "oscillates too fast" in err), err
    assert "Traceback" not in err


def test_the_threshold_tables_topologies_are_the_graphs_their_labels_name() -> None:
    """Each named topology of the threshold table is drawn as its label says: "P4 {12,23,34}" and
    "star {12,13,14}" list their edges, "paths 1-3-5-2-4" the order of a path's vertices; the
    paths of one label are edge-disjoint and span the same agents (the table's claim that no edge
    persists over a period rests on it)."""
    import re

    from gpc_verify.search.boundary import TABLE_TOPOLOGIES

    def edge_set(g: list[tuple[int, int]]) -> set[frozenset[int]]:
        return {frozenset((i + 1, k + 1)) for i, k in g}

    for label, graphs in TABLE_TOPOLOGIES[1:]:
        named = [{frozenset((int(e[0]), int(e[1]))) for e in part.split(",")}
                 for part in re.findall(r"\{([\d,]+)\}", label)]
        for path in re.findall(r"\b\d(?:-\d)+\b", label.replace("1-..-6", "1-2-3-4-5-6")):
            nodes = [int(v) for v in path.split("-")]
            named.append({frozenset(p) for p in zip(nodes, nodes[1:])})
        assert [edge_set(g) for g in graphs] == named, label
        if "edge-disjoint" in label:
            assert all(not (a & b) for i, a in enumerate(named) for b in named[i + 1:]), label
        assert len({v for g in named for e in g for v in e}) == int(label[2]), label
