"""Limits and keys that one-token changes of the code slipped past: each test sits just inside and
just outside a limit, or reads the key a consumer reads.

* ``gpc-verify falsify``: a claim given by ``--claim`` alone is the claim attacked; the same claim
  given twice is accepted, two different claims are refused naming ``--claim``.
* the audit of given gains: the ``min J*_x(0)`` certificate is the bounded, minimal one even when
  ``J*_x(0)`` does not see a direction of ``R`` (an uncontrollable stable mode in which all agents
  agree), as its ``+ eta trace(R)`` regularization intends.
* ``read_regular_file``: a file of exactly ``max_bytes`` is read, one byte more is refused, and a
  file larger than its ``stat`` size (a ``/proc`` file) is refused by the read-time guard.
* the boundary's linearization: a spec with a single graph is accepted (its period map is the
  exponential of one fixed graph's disagreement dynamics), a spec with no graph is refused when
  it is loaded, naming the field.
* ``graph_sets``: repeated draws of a graph already in the set are retried up to a budget of ten
  draws per requested graph, then the set is returned short (the strategy always terminates).
* the referee report: the gain factor ``epsilon`` of a counterexample's design appears among the
  issue's numbers when the counterexample carries no spec text.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import gpc_verify
from gpc_verify.cli.main import main
from gpc_verify.core.errors import SpecError
from gpc_verify.core.safe_io import read_regular_file
from gpc_verify.design.audit import audit_given
from gpc_verify.inputs.spec import dump_spec, load_spec, loads_spec
from gpc_verify.report import referee as R
from gpc_verify.report import referee_render as RR
from gpc_verify.search import cases as FC
from gpc_verify.search import graph_strategies as gg
from gpc_verify.search.linearization import radius_function

from .toy_reports import toy_report

CEX = Path(gpc_verify.__file__).resolve().parent / "counterexamples"


# --------------------------------------------------------------------------------------
# gpc-verify falsify: the positional claim and --claim
# --------------------------------------------------------------------------------------


def test_falsify_takes_the_claim_from_the_claim_option_alone(capsys: pytest.CaptureFixture[str]) -> None:
    # --claim without --spec and without a positional claim is the claim attacked: an unknown name is
    # reported as such (field "claim"), not as two claims in conflict
    assert main(["falsify", "--claim", "no_such_claim"]) == 2
    err = capsys.readouterr().err
    assert "unknown claim 'no_such_claim'" in err and "two claims" not in err
    # a known name passes the claim checks: the search limits are checked next (field --budget)
    assert main(["falsify", "--claim", "consensus", "--budget", "0"]) == 2
    err = capsys.readouterr().err
    assert "--budget" in err and "two claims" not in err


def test_falsify_accepts_one_claim_given_twice_and_refuses_two(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["falsify", "consensus", "--claim", "consensus", "--list"]) == 0
    capsys.readouterr()
    assert main(["falsify", "consensus", "--claim", "v_nonincreasing", "--list"]) == 2
    err = capsys.readouterr().err
    assert "--claim" in err and "two claims given: 'consensus' and 'v_nonincreasing'" in err


# --------------------------------------------------------------------------------------
# the audit's min J*_x(0) search
# --------------------------------------------------------------------------------------


def test_min_jstar_certificate_is_bounded_where_jstar_does_not_see_r() -> None:
    # x1' = u (controlled), x2' = -x2 (uncontrollable, stable). B^T R = K_u = [2, 0] fixes
    # r11 = 2, r12 = 0; the Theorem 1 inequality M(R) = diag(-3, 1 - 2 r22) <= 0 needs r22 >= 1/2
    # and holds for every larger r22. All agents agree in x2, so J*_x(0) = trace(X0^T L_N X0 R)
    # = W11 r11 does not depend on r22: only the trace(R) term of the objective keeps r22 at its
    # smallest value instead of unbounded.
    A = np.array([[0.0, 0.0], [0.0, -1.0]])
    B = np.array([[1.0], [0.0]])
    Q = 0.5 * np.eye(2)
    K_u = np.array([[2.0, 0.0]])
    x0 = np.array([[1.0, 3.0], [-1.0, 3.0], [0.5, 3.0]])
    audit = audit_given(A, B, Q, K_u, gamma=1.0, x0=x0)
    minJ = audit.variant("min J*_x(0)")
    assert minJ is not None and minJ.status == "optimal" and minJ.certificate
    assert minJ.R is not None
    assert 0.5 - 1e-6 <= minJ.R[1, 1] <= 0.6           # the smallest feasible r22 (1/2), not a drift
    W11 = float(np.sum((x0[:, 0] - x0[:, 0].mean()) ** 2))
    assert audit.J_star_x0 == pytest.approx(2.0 * W11, rel=1e-6)
    assert audit.design.R is not None and audit.design.R[1, 1] <= 0.6   # the design keeps that certificate


# --------------------------------------------------------------------------------------
# read_regular_file: the size limit on both sides
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("max_bytes", [1, 100, (1 << 20) + 3])
def test_a_file_of_exactly_the_limit_is_read_and_one_byte_more_is_refused(tmp_path: Path, max_bytes: int) -> None:
    data = bytes(range(256)) * (max_bytes // 256 + 1)
    at = tmp_path / "at.bin"
    at.write_bytes(data[:max_bytes])
    assert read_regular_file(at, "certificate", max_bytes) == data[:max_bytes]
    over = tmp_path / "over.bin"
    over.write_bytes(data[:max_bytes] + b"x")
    with pytest.raises(SpecError, match=f"certificate: .*{max_bytes + 1} bytes, more than the limit of {max_bytes}"):
        read_regular_file(over, "certificate", max_bytes)


@pytest.mark.skipif(not os.path.isfile("/proc/self/status"), reason="needs a /proc file system")
def test_a_file_longer_than_its_stat_size_is_refused_when_read() -> None:
    # /proc files are regular files whose stat size is 0: only the bounded read can see their length
    proc = Path("/proc/self/status")
    assert os.stat(proc).st_size == 0
    with pytest.raises(SpecError, match="spec: .*has more than 16 bytes, the limit"):
        read_regular_file(proc, "spec", 16)
    assert len(read_regular_file(proc, "spec", 1 << 20)) > 16


# --------------------------------------------------------------------------------------
# the boundary's linearization with one graph
# --------------------------------------------------------------------------------------


def _path_laplacian(n: int) -> np.ndarray:
    L = np.zeros((n, n))
    for i in range(n - 1):
        L[i, i] += 1
        L[i + 1, i + 1] += 1
        L[i, i + 1] = L[i + 1, i] = -1
    return L


def test_a_single_graph_spec_has_the_radius_of_its_fixed_graph() -> None:
    # scalar agents x' = x + u on a fixed path of 4 agents: the period map on the disagreement
    # subspace is exp((A - lambda_i B K_u) T_d) over the nonzero Laplacian eigenvalues lambda_i
    doc = dict(load_spec(CEX / "consensus_resets.toml").raw)
    doc["topology"] = {"graphs": [[[1, 2], [2, 3], [3, 4]]], "dwell": 0.5, "signal": [0]}
    spec = loads_spec(dump_spec(doc))
    rho, value, case, _criterion = radius_function(spec, "gamma")
    assert len(case.graphs) == 1
    lam = np.linalg.eigvalsh(_path_laplacian(4))[1:]
    for g in (value, 0.5):
        k = float(FC.case_design(replace(case, gamma=g)).K_u[0, 0])
        ref = max(abs(math.exp((1.0 - lam_i * k) * 0.5)) for lam_i in lam)
        assert rho(g) == pytest.approx(ref, rel=1e-9)


def test_a_spec_without_graphs_is_refused_naming_the_field() -> None:
    doc = dict(load_spec(CEX / "consensus_resets.toml").raw)
    doc["topology"] = {"graphs": [], "dwell": 0.5, "signal": [0]}
    with pytest.raises(SpecError, match="topology.graphs"):
        loads_spec(dump_spec(doc))


# --------------------------------------------------------------------------------------
# graph_sets: the retry budget for repeated graphs
# --------------------------------------------------------------------------------------

_G1 = ((0, 1), (1, 2), (2, 3))
_G2 = ((0, 2), (1, 2), (1, 3))
_G3 = ((0, 1), (0, 2), (0, 3))


def _scripted(script: Sequence[tuple[tuple[int, int], ...]], drawn: list[int]) -> Any:
    """A stand-in for ``connected_graphs`` that hands out ``script`` in order (its last entry after)."""

    def nxt(_: Any) -> tuple[tuple[int, int], ...]:
        i = min(len(drawn), len(script) - 1)
        drawn.append(i)
        return script[i]

    def connected_graphs(n: int | None = None, kinds: Sequence[str] = gg.GRAPH_KINDS) -> Any:
        return st.just(None).map(nxt)

    return connected_graphs


@pytest.mark.parametrize("repeats, expected", [(10 * 3 - 1, (_G1, _G2, _G3)), (10 * 3, (_G1,))])
def test_graph_sets_retries_repeated_graphs_up_to_ten_draws_per_graph(
        monkeypatch: pytest.MonkeyPatch, repeats: int, expected: tuple[Any, ...]) -> None:
    # a set of 3 graphs: the first draw, then `repeats` draws of the same graph, then two new ones.
    # 29 repeats fit in the budget of 30 draws (the set is complete); the 30th repeat exhausts it
    # and the set is returned with the graphs found so far
    drawn: list[int] = []
    monkeypatch.setattr(gg, "connected_graphs", _scripted([_G1] * (1 + repeats) + [_G2, _G3], drawn))
    results: list[tuple[Any, ...]] = []

    @settings(max_examples=1, database=None, phases=[Phase.generate], suppress_health_check=list(HealthCheck))
    @given(st.data())
    def run(data: st.DataObject) -> None:
        drawn.clear()
        results.append(data.draw(gg.graph_sets(n=4, min_size=3, max_size=3)))

    run()
    assert results and all(r == expected for r in results)


@settings(max_examples=20, database=None, deadline=None)
@given(gg.graph_sets(n=4, min_size=3, max_size=3, kinds=("complete",)))
def test_graph_sets_terminates_when_fewer_distinct_graphs_exist(graphs: tuple[Any, ...]) -> None:
    # one complete graph on 4 nodes: three distinct ones cannot be found, the budget ends the search
    assert graphs == (tuple((i, k) for i in range(4) for k in range(i + 1, 4)),)


# --------------------------------------------------------------------------------------
# the referee report: a counterexample's design numbers
# --------------------------------------------------------------------------------------


def _claim(cid: str, verdict: str, role: str, depends_on: tuple[str, ...] = (),
           counterexample: dict[str, Any] | None = None) -> dict[str, Any]:
    return {"id": cid, "theorem": "corollary1", "verdict": verdict, "role": role, "origin": "paper",
            "depends_on": list(depends_on), "repairs": [], "location": f"Corollary 1, {cid}",
            "statement_text": "The agents reach consensus for every epsilon of the corollary.",
            "statement_latex": r"\lim e(t) = 0", "summary": "simulated on one case",
            "kind": "simulation", "method": "toy", "evidence": {"counterexample": counterexample, "details": {}}}


def _report_with(counterexample: dict[str, Any]) -> dict[str, Any]:
    ledger = [_claim("C9.lemma", "proved", "lemma"),
              _claim("C9.step", "refuted", "step", ("C9.lemma",), counterexample),
              _claim("C9.concl", "refuted", "conclusion", ("C9.step",))]
    return toy_report(ledger, {"corollary1": "Corollary 1"})


def test_the_referee_shows_the_epsilon_of_a_counterexample_design() -> None:
    # the record of a refutation by a simulated run without spec text (spec_toml None): the design's
    # parameters are the numbers that reproduce it, so epsilon (and gamma when set) must be shown
    ce = {"spec_path": None, "spec_toml": None, "command": None, "margin": -0.25,
          "design": {"method": "corollary1", "gamma": None, "epsilon": 2.5, "ok": True}}
    data = _report_with(ce)
    r = R.referee_data(data)
    values = [v for i in r["major"] for n in i["numbers"] for v in n["values"]]
    assert "design: corollary1 (epsilon = 2.5)" in values
    assert "design: corollary1 (epsilon = 2.5)" in RR.referee_markdown(data)
    ce2 = {**ce, "design": {"method": "theorem2", "gamma": 4.0, "epsilon": None, "mu": 0.5}}
    values2 = [v for i in R.referee_data(_report_with(ce2))["major"] for n in i["numbers"] for v in n["values"]]
    assert "design: theorem2 (gamma = 4, mu = 0.5)" in values2
