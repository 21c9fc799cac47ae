"""The documented recipe "add a theorem" (docs/ARCHITECTURE.md), followed in a fixture.

A toy claim is added the way a contributor adds one: a paper file that extends the bundled paper
with a ``[[claim]]`` (and a falsifiable ``[property]``), and a module that decides it with
``@decides`` and gives the property a margin with ``@falsifiable``. No module of the package is
edited; the claim must then appear in the ledger, in ``falsify --list`` and in ``report.json``.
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
from gpc_verify.cli.main import main

from .plugin_fixture import install_plugin

TOY_MODULE = '''
"""A toy decider: (1 + x)^2 = 1 + 2x + x^2, by sympy."""

import sympy as sp

from gpc_verify.search.margins import falsifiable
from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Verdict


@decides("TOY.square")
def check_square(ctx: Context) -> Outcome:
    x = sp.symbols("x")
    diff = sp.expand((1 + x) ** 2 - (1 + 2 * x + x**2))
    verdict = Verdict.PROVED if diff == 0 else Verdict.REFUTED
    return Outcome(verdict, Evidence(method="sympy expand"), f"difference {diff}")


@falsifiable("toy_square_margin", tolerance=0.0, methods=("theorem1",))
def margin(case, design, sim):
    return 1.0, True, {}
'''

TOY_PAPER = '''
[paper]
extends = "xi"
modules = ["toy_decider_module"]

[property.toy_square_margin]
location = "toy section"
text = "a toy property attacking the toy claim"
attacks = ["TOY.square"]

[[claim]]
id = "TOY.square"
theorem = "model"
role = "lemma"
kind = "identity"
location = "toy eq. (99)"
depends_on = ["M.LN"]
property = "toy_square_margin"
method = "sympy expand"
text = "(1 + x)^2 = 1 + 2x + x^2 (a toy claim)"
latex = '(1 + x)^2 = 1 + 2x + x^2'
'''


def install_toy_plugin(where: Path) -> None:
    """The toy decider module as an installed plugin: the module and its distribution metadata
    with an entry point of group ``gpc_verify.papers`` (what ``pip install`` of a plugin leaves)."""
    install_plugin(where, "toy-plugin", {"toy": "toy_decider_module"}, {"toy_decider_module.py": TOY_MODULE})


@pytest.fixture
def toy_paper(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    install_toy_plugin(tmp_path)
    paper = tmp_path / "toy.toml"
    paper.write_text(textwrap.dedent(TOY_PAPER))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv(R.ENV_VAR, str(paper))
    yield paper
    sys.modules.pop("toy_decider_module", None)


def test_toy_claim_reaches_ledger_falsifier_and_report(toy_paper: Path, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    reg = R.registry()
    assert reg.path == str(toy_paper.resolve())
    assert reg.claim("TOY.square").depends_on == ("M.LN",)
    assert "TOY.square" in reg.used_by("M.LN")

    results = ledger.run_ledger(profile="ci", only="TOY.")
    assert [r.obligation.id for r in results] == ["TOY.square"]
    assert results[0].outcome.verdict.value == "proved"
    assert results[0].to_json()["location"] == "toy eq. (99)"

    assert main(["falsify", "--list"]) == 0
    listed = capsys.readouterr().out
    assert "toy_square_margin" in listed and "a toy property attacking the toy claim" in listed

    from gpc_verify.report import assemble, render

    entries = [r.to_json() for r in results]
    reproduction = {"rows": [], "reconstruction": "none", "distribution": {"runs": 0},
                    "conclusions": [], "figures": []}
    data = assemble.assemble_report_data(entries, reproduction, [], [], profile="ci", seed=1, run_seconds=0.0)
    _, json_path = render.render_report(data, tmp_path / "out")
    written = json.loads(Path(json_path).read_text())
    ids = [e["id"] for e in written["ledger"]]
    assert ids == ["TOY.square"]
    assert written["ledger"][0]["statement_text"].startswith("(1 + x)^2")


def test_registry_errors_name_the_field(tmp_path: Path) -> None:
    install_toy_plugin(tmp_path)
    sys.path.insert(0, str(tmp_path))
    try:
        _registry_errors(tmp_path)
    finally:
        sys.path.remove(str(tmp_path))


def test_a_decider_module_outside_the_suite_and_its_plugins_is_refused(tmp_path: Path) -> None:
    """The toy module on sys.path but without a plugin's entry point: refused before it is imported."""
    (tmp_path / "toy_decider_module.py").write_text("raise SystemExit('imported')\n")
    paper = tmp_path / "toy.toml"
    paper.write_text(textwrap.dedent(TOY_PAPER))
    sys.path.insert(0, str(tmp_path))
    try:
        with pytest.raises(R.RegistryError, match=r"paper.modules\[0\]: 'toy_decider_module' is not a decider "
                                                  r"module of the suite or of an installed plugin"):
            R.load_registry(paper)
    finally:
        sys.path.remove(str(tmp_path))
    assert "toy_decider_module" not in sys.modules


def _registry_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(textwrap.dedent(TOY_PAPER).replace('depends_on = ["M.LN"]', 'depends_on = ["NOPE"]'))
    with pytest.raises(R.RegistryError, match=r"TOY.square.depends_on: unknown claim\(s\) \['NOPE'\]"):
        R.load_registry(bad)
    cyc = tmp_path / "cycle.toml"
    cyc.write_text(textwrap.dedent(TOY_PAPER).replace('depends_on = ["M.LN"]', 'depends_on = ["TOY.square"]'))
    with pytest.raises(R.RegistryError, match="cycle"):
        R.load_registry(cyc)
    for field, value, msg in (("corrected_by", '["NOPE"]', r"TOY.square.corrected_by: unknown claim\(s\) \['NOPE'\]"),
                              ("corrected_by", '["TOY.square"]', "its own correction"),
                              ("part_of", '"TOY.square"', "part_of: must name a whole claim"),
                              ("part_of", "3", "part_of: must be a claim id")):
        odd = tmp_path / f"{field}.toml"
        odd.write_text(textwrap.dedent(TOY_PAPER).replace('depends_on = ["M.LN"]',
                                                          f'depends_on = ["M.LN"]\n{field} = {value}'))
        with pytest.raises(R.RegistryError, match=msg):
            R.load_registry(odd)


def test_claim_without_decider_is_an_error(tmp_path: Path) -> None:
    paper = tmp_path / "nodecider.toml"
    paper.write_text(textwrap.dedent(TOY_PAPER).replace('modules = ["toy_decider_module"]', "modules = []")
                     .replace("TOY.square", "TOY.undecided"))
    with pytest.raises(R.RegistryError, match="without a decider.*TOY.undecided"):
        ledger.load_obligations(R.load_registry(paper))
