"""The documented recipe "add a paper" (docs/ARCHITECTURE.md), followed in a fixture.

A paper is one folder: ``claims.toml`` (the paper as data: ``[paper]``, its ``[[theorem]]`` and
``[[claim]]`` tables, the suite's repairs naming in ``repairs`` the claims they repair) and the
modules that decide its claims. Outside this repository the folder is a package of an installed
plugin (a distribution with an entry point of group ``gpc_verify.papers``) and the paper is chosen
with ``GPC_VERIFY_PAPER=<path of its claims.toml>``. The toy paper here is such a plugin in a
temporary folder; it must run through the ledger and reach the report's JSON, its refuted
conclusion as a finding with the suite's repair beside it.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from gpc_verify.claims import ledger
from gpc_verify.claims import registry as R
from gpc_verify.cli.main import main

from .plugin_fixture import install_plugin

DECIDERS = '''
"""Deciders of the toy paper: exact arithmetic on a few rationals, and sympy."""

from fractions import Fraction

import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict


@decides("TP.square-nonneg")
def square_nonneg(ctx: Context) -> Outcome:
    x = sp.symbols("x", real=True)
    ok = sp.ask(sp.Q.nonnegative(x**2), sp.Q.real(x))
    return Outcome(Verdict.PROVED if ok else Verdict.INCONCLUSIVE, Evidence(method="sympy ask"),
                   "x^2 >= 0 for real x", scope=Scope.GENERAL)


@decides("TP.statement")
def statement(ctx: Context) -> Outcome:
    """The paper's claim x^2 >= x, tried on exact rationals: a counterexample refutes it."""
    bad = [x for x in (Fraction(k, 4) for k in range(-4, 9)) if x * x < x]
    if bad:
        return Outcome(Verdict.REFUTED, Evidence(method="exact rationals", details={"x": str(bad[0])}),
                       f"x = {bad[0]}: x^2 = {bad[0] ** 2} < x")
    return Outcome(Verdict.HOLDS, Evidence(method="exact rationals"), "no counterexample on 13 rationals")


@decides("TP.repair")
def repair(ctx: Context) -> Outcome:
    """The repaired statement: x^2 >= x exactly when x <= 0 or x >= 1 (x^2 - x = x (x - 1))."""
    x = sp.symbols("x", real=True)
    sol = sp.solve_univariate_inequality(x**2 - x >= 0, x, relational=False)
    want = sp.Union(sp.Interval(-sp.oo, 0), sp.Interval(1, sp.oo))
    return Outcome(Verdict.PROVED if sol == want else Verdict.REFUTED, Evidence(method="sympy"),
                   f"x^2 >= x on {sol}", scope=Scope.GENERAL)
'''

CLAIMS = '''
[paper]
key = "toypaper"
title = "A Toy Paper on Squares"
authors = ["A. Author"]
short = "Author"
source = "toy.tex"
modules = ["toy_paper_pkg.theorem1"]

[[theorem]]
key = "model"
label = "Preliminaries"
kind = "model"

[[theorem]]
key = "thm1"
label = "Theorem 1"
kind = "theorem"

[[claim]]
id = "TP.square-nonneg"
theorem = "model"
role = "lemma"
kind = "inequality"
location = "eq. (1)"
method = "sympy"
text = "x^2 >= 0 for every real x"

[[claim]]
id = "TP.statement"
theorem = "thm1"
role = "conclusion"
kind = "inequality"
location = "Theorem 1"
method = "exact rationals"
depends_on = ["TP.square-nonneg"]
text = "x^2 >= x for every real x"

[[claim]]
id = "TP.repair"
theorem = "thm1"
role = "repair"
origin = "suite"
kind = "inequality"
location = "Theorem 1, repaired"
method = "sympy"
repairs = ["TP.statement"]
depends_on = ["TP.square-nonneg"]
text = "x^2 >= x exactly when x <= 0 or x >= 1"
'''

QUOTES = '''
[quote]
"TP.statement" = "Theorem 1: for every real $x$, $x^2 \\\\ge x$."
'''


@pytest.fixture
def toy_paper(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    install_plugin(tmp_path, "toy-paper", {"toypaper": "toy_paper_pkg"},
                   {"toy_paper_pkg/__init__.py": '"""The toy paper\'s deciders."""\n',
                    "toy_paper_pkg/claims.toml": CLAIMS, "toy_paper_pkg/quotes.toml": QUOTES,
                    "toy_paper_pkg/theorem1.py": DECIDERS})
    claims = tmp_path / "toy_paper_pkg" / "claims.toml"
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv(R.ENV_VAR, str(claims))
    yield claims
    for name in ("toy_paper_pkg.theorem1", "toy_paper_pkg"):
        sys.modules.pop(name, None)


def test_toy_paper_runs_through_the_ledger_and_the_report(toy_paper: Path, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    reg = R.registry()
    assert (reg.path, reg.paper.key, reg.paper.modules) == (str(toy_paper.resolve()), "toypaper",
                                                           ("toy_paper_pkg.theorem1",))
    assert reg.theorem_keys == ("model", "thm1")
    assert reg.claim("TP.repair").repairs == ("TP.statement",)

    results = ledger.run_ledger(profile="ci")
    verdicts = {r.obligation.id: r.outcome.verdict.value for r in results}
    assert verdicts == {"TP.square-nonneg": "proved", "TP.statement": "refuted", "TP.repair": "proved"}
    entries = [r.to_json() for r in results]
    assert entries[-1]["repairs"] == ["TP.statement"] and entries[-1]["origin"] == "suite"

    assert main(["ledger", "--json", "--workers", "1"]) == 0   # the command line reads the same paper
    out = json.loads(capsys.readouterr().out)
    assert {e["id"]: e["verdict"] for e in out["obligations"]} == verdicts

    from gpc_verify.report import html as report

    reproduction = {"rows": [], "reconstruction": "none", "distribution": {"runs": 0},
                    "conclusions": [], "figures": []}
    data = report.assemble_report_data(entries, reproduction, [], [], profile="ci", seed=1, run_seconds=0.0)
    _, json_path = report.render_report(data, tmp_path / "out")   # validated against the schema
    written = json.loads(Path(json_path).read_text())
    assert written["meta"]["paper"] == 'Author: "A Toy Paper on Squares"'
    assert [(v["theorem"], v["verdict"]) for v in written["verdicts"]] == [("thm1", "conclusion-false")]
    [finding] = written["findings"]
    assert "TP.statement" in finding["obligations"] and "TP.repair" in json.dumps(finding)
    assert written["limits"] == []
    # the referee report quotes the paper's words from quotes.toml beside its claims file
    [major] = written["referee"]["major"]
    assert major["quote"] == "Theorem 1: for every real $x$, $x^2 \\ge x$."
    assert major["repair"]["id"] == "TP.repair"

