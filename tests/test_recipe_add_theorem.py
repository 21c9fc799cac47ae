"""The documented recipe "add a theorem" (docs/ARCHITECTURE.md), followed in a fixture.

A toy theorem is added the way a contributor adds one to the bundled paper: a ``[[theorem]]``
table, one ``[[claim]]`` (its conclusion) and the module named in ``[paper] modules`` that decides
it with ``@decides``. Here the tables sit in a paper file that extends the bundled one and the
module is an installed plugin, so no file of the package is edited; the theorem must then reach
the ledger (in the claims file's order), the report's headline verdicts, its proof graphs and its
JSON, validated against the schema whose theorem enumeration the registry fills in.
"""

from __future__ import annotations

import json
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import pytest

from gpc_verify.claims import ledger
from gpc_verify.claims import registry as R

from .plugin_fixture import install_plugin

TOY_MODULE = '''
"""A toy theorem: the sum of the first n odd numbers is n^2, by sympy for a symbolic n."""

import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict


@decides("TT.statement")
def check_statement(ctx: Context) -> Outcome:
    n, k = sp.symbols("n k", integer=True, positive=True)
    diff = sp.simplify(sp.summation(2 * k - 1, (k, 1, n)) - n**2)
    verdict = Verdict.PROVED if diff == 0 else Verdict.REFUTED
    return Outcome(verdict, Evidence(method="sympy summation"), f"sum - n^2 = {diff}", scope=Scope.GENERAL)
'''

TOY_PAPER = '''
[paper]
extends = "xi"
modules = ["toy_theorem_module"]

[[theorem]]
key = "toy_theorem"
label = "Theorem 9"
kind = "theorem"

[[claim]]
id = "TT.statement"
theorem = "toy_theorem"
role = "conclusion"
kind = "identity"
location = "toy Theorem 9"
method = "sympy summation, symbolic n"
text = "1 + 3 + ... + (2n - 1) = n^2 for every n >= 1"
latex = '\\\\sum_{k=1}^{n} (2k - 1) = n^2'
'''


@pytest.fixture
def toy_theorem(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    install_plugin(tmp_path, "toy-theorem", {"toy_theorem": "toy_theorem_module"},
                   {"toy_theorem_module.py": TOY_MODULE})
    paper = tmp_path / "toy_theorem.toml"
    paper.write_text(textwrap.dedent(TOY_PAPER))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv(R.ENV_VAR, str(paper))
    yield paper
    sys.modules.pop("toy_theorem_module", None)


def test_toy_theorem_reaches_ledger_and_report_json(toy_theorem: Path, tmp_path: Path) -> None:
    reg = R.registry()
    assert reg.path == str(toy_theorem.resolve())
    xi = R.registry("xi")
    assert reg.theorem_keys == (*xi.theorem_keys, "toy_theorem")
    assert reg.labels["toy_theorem"] == "Theorem 9"
    assert R.schema_enums(reg)["theorem"][-1] == "toy_theorem"

    # the ledger pairs the claim with its decider and orders it after the bundled theorems
    obligations = ledger.load_obligations(reg)
    assert [o.id for o in obligations][-1] == "TT.statement"
    results = ledger.run_ledger(profile="ci", only="TT.")
    assert [r.obligation.id for r in results] == ["TT.statement"]
    entry = results[0].to_json()
    assert (entry["theorem"], entry["role"], entry["verdict"], entry["scope"]) == (
        "toy_theorem", "conclusion", "proved", "general")

    from gpc_verify.report import html as report

    reproduction = {"rows": [], "reconstruction": "none", "distribution": {"runs": 0},
                    "conclusions": [], "figures": []}
    data = report.assemble_report_data([entry], reproduction, [], [], profile="ci", seed=1, run_seconds=0.0)
    _, json_path = report.render_report(data, tmp_path / "out")   # validated against the schema
    written = json.loads(Path(json_path).read_text())
    assert [e["id"] for e in written["ledger"]] == ["TT.statement"]
    verdicts = {v["theorem"]: v for v in written["verdicts"]}
    assert list(verdicts) == ["toy_theorem"]
    assert (verdicts["toy_theorem"]["label"], verdicts["toy_theorem"]["verdict"]) == ("Theorem 9", "proved")
    graphs = [g for g in written["graphs"] if g["theorem"] == "toy_theorem"]
    assert len(graphs) == 1 and graphs[0]["own"] == ["TT.statement"]
    assert written["summary"]["counts"]["toy_theorem"]["proved"] == 1


def test_a_claim_of_an_undeclared_theorem_is_refused(tmp_path: Path) -> None:
    """The recipe's first step: without its ``[[theorem]]`` table the claim names an unknown theorem."""
    text = textwrap.dedent(TOY_PAPER)
    paper = tmp_path / "no_theorem.toml"
    paper.write_text(text[:text.index("[[theorem]]")] + text[text.index("[[claim]]"):])
    install_plugin(tmp_path, "toy-theorem", {"toy_theorem": "toy_theorem_module"},
                   {"toy_theorem_module.py": TOY_MODULE})
    sys.path.insert(0, str(tmp_path))
    try:
        with pytest.raises(R.RegistryError, match=r"claim TT\.statement\.theorem: must be one of \[.*\], "
                                                  r"got 'toy_theorem'"):
            R.load_registry(paper)
    finally:
        sys.path.remove(str(tmp_path))
