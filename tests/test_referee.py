"""The referee report (``gpc-verify referee``): a lint of what an editor would send, the LaTeX version
parsed, and the reuse of a report's run.

The report under test is built from the session's report.json (``report_run`` in ``conftest.py``:
the shared ci ledger run, written once per session); nothing here runs the ledger again. The lint
rules are also applied to reports with planted defects, so that each rule is seen to fail.
"""

from __future__ import annotations

import copy
import io
import json
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pylatexenc.latexwalker import (
    LatexCommentNode,
    LatexEnvironmentNode,
    LatexGroupNode,
    LatexMacroNode,
    LatexMathNode,
    LatexWalker,
)

from gpc_verify.report import assemble
from gpc_verify.report import referee as R
from gpc_verify.report import referee_render as RR
from gpc_verify.report import referee_text as RT

from .toy_reports import toy_report

# --------------------------------------------------------------------------------------
# fixtures
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def data(report_run: dict[str, Any]) -> dict[str, Any]:
    """The session's report.json, as the referee command reads it."""
    return json.loads(Path(report_run["json"]).read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def md(data: dict[str, Any]) -> str:
    return RR.referee_markdown(data)


@pytest.fixture(scope="module")
def tex(data: dict[str, Any]) -> str:
    return RR.referee_latex(data)


# --------------------------------------------------------------------------------------
# the lint (independent of the code that writes the report)
# --------------------------------------------------------------------------------------

ID_LIKE = re.compile(r"(?<![\w.-])(?:F-)?[A-Z][0-9]?(?:-[A-Z][0-9]?)?\.[A-Za-z][\w.<=>*-]*")
"""Anything shaped like a suite identifier (T1.eq16, R.V-keep, R-C1.Jstar, F-M.xc-indep)."""
REFERENCE = re.compile(r"\(\d+\)|\b(?:Remark|Theorem|Corollary|Definition|Lemma) \d|\bSection [IVX]+\b")
EMPHASIS_CAPS = re.compile(r"\b[A-Z]{3,}(?:'S)?(?:[ ,]+[A-Z]{3,}(?:'S)?)+\b")
REPEAT = re.compile(r"\b((?:Theorem|Corollary|Remark|Section|Example) [\w.]+), \1\b")


def body_of(md_text: str) -> str:
    """The report before its appendix, without code spans (commands may name identifiers)."""
    body = md_text.split(f"## {R.APPENDIX}", 1)[0]
    return re.sub(r"`[^`]*`", "`code`", body)


def issue_sections(md_text: str, heading: str) -> list[str]:
    part = md_text.split(f"## {heading}", 1)[1].split("\n## ", 1)[0]
    return [s for s in re.split(r"\n(?=### \d+\. )", part) if s.startswith("### ")]


def lint(md_text: str, data: dict[str, Any]) -> list[str]:
    """Every rule the report an editor sends must follow; returns the violations."""
    problems: list[str] = []
    if "…" in md_text:
        problems.append("an ellipsis (a cut text)")
    body = body_of(md_text)
    known = {e["id"] for e in data["ledger"]} | {f["id"] for f in data["findings"]}
    for i in sorted(known, key=len, reverse=True):
        if re.search(rf"(?<![\w.-]){re.escape(i)}(?![\w])", body):
            problems.append(f"identifier {i} outside the appendix")
    problems += [f"identifier-like {m} outside the appendix" for m in ID_LIKE.findall(body)]
    problems += [f"capitals for emphasis: {m}" for m in EMPHASIS_CAPS.findall(body)]
    problems += [f"repetition: {m}" for m in REPEAT.findall(md_text)]
    if re.search(r"\d+ x \d+ matrix", md_text):
        problems.append("a matrix placeholder instead of numbers")
    if "Also true" in md_text:
        problems.append("'Also true' bullets")
    for k, sec in enumerate(issue_sections(md_text, "Major issues"), 1):
        claim = sec.split("**Why it", 1)[0]
        if not REFERENCE.search(claim):
            problems.append(f"major issue {k}: no equation or remark reference in its claim")
        numbers = re.split(r"\*\*(?:Counterexample|What the computation shows)[^*]*\*\*", sec)
        if len(numbers) < 2 or not re.search(r"\d", numbers[1].split("**", 1)[0]):
            problems.append(f"major issue {k}: no number in its counterexample")
        if "`gpc-verify " not in sec:
            problems.append(f"major issue {k}: no command")
        if sec.count("the referee's suggestion") > 1:
            problems.append(f"major issue {k}: the suggestion marked more than once")
    return problems


def test_the_report_passes_the_lint(md: str, data: dict[str, Any]) -> None:
    assert lint(md, data) == []
    heads = [line[3:] for line in md.splitlines() if line.startswith("## ")]
    assert heads == list(R.SECTIONS)
    assert issue_sections(md, "Major issues"), "the paper has refuted conclusions: there are major issues"


@pytest.mark.parametrize("defect, rule", [
    ("the jump is +4/3 at the switch (T1.V-continuity)", "identifier T1.V-continuity"),
    ("so the cost is J_x …", "ellipsis"),
    ("THE SUITE'S REPAIR, NOT THE PAPER'S: it holds", "capitals"),
    ("see Corollary 2, Corollary 2 (conclusion)", "repetition"),
    ("K_w = 4 x 4 matrix", "placeholder"),
])
def test_the_lint_sees_each_defect(md: str, data: dict[str, Any], defect: str, rule: str) -> None:
    planted = md.replace("## Major issues\n", f"## Major issues\n\n{defect}\n", 1)
    assert any(rule in p for p in lint(planted, data))


def test_the_lint_sees_an_issue_without_reference_number_or_command(md: str, data: dict[str, Any]) -> None:
    first = issue_sections(md, "Major issues")[0]
    stripped = re.sub(r"\(\d+\)|\b(Remark|Theorem|Corollary|Definition|Lemma) (\d)|Section [IVX]+", "here", first)
    stripped = re.sub(r"`gpc-verify [^`]*`", "", stripped)
    ce = re.split(r"(\*\*(?:Counterexample|What the computation shows)[^*]*\*\*)", stripped)
    stripped = ce[0] + ce[1] + re.sub(r"\d", "n", ce[2].split("**", 1)[0]) + "**" + ce[2].split("**", 1)[1]
    found = lint(md.replace(first, stripped), data)
    assert any("no equation or remark reference" in p for p in found)
    assert any("no number" in p for p in found)
    assert any("no command" in p for p in found)


def test_only_the_papers_claims_are_issues(data: dict[str, Any]) -> None:
    by = {e["id"]: e for e in data["ledger"]}
    r = R.referee_data(data)
    for i in r["major"] + r["minor"]:
        assert all(by[o]["origin"] == "paper" for o in i["obligations"])
        root = next(f for f in data["findings"] if f["id"] == i["id"])["root"]
        assert by[root]["origin"] == "paper"
    # a finding rooted in a claim of the suite is left out, whatever its severity
    planted = copy.deepcopy(data)
    suite = next(e for e in planted["ledger"] if e["origin"] == "suite")
    suite["verdict"] = "refuted"
    planted["findings"].insert(0, {**copy.deepcopy(planted["findings"][0]), "id": f"F-{suite['id']}",
                                   "root": suite["id"], "obligations": [suite["id"]], "severity": "proof-gap",
                                   "conclusions": [], "claim": {**planted["findings"][0]["claim"],
                                                                "id": suite["id"]}})
    r2 = R.referee_data(planted)
    assert f"F-{suite['id']}" not in {i["id"] for i in r2["major"] + r2["minor"]}
    assert len(r2["major"]) == len(r["major"])


def test_issues_quote_whole_statements(data: dict[str, Any], md: str) -> None:
    """No truncation: every sentence of each issue's claim statement is in the report, whole."""
    r = R.referee_data(data)
    ids = RT.Ids(data["ledger"], data["findings"])
    by = {e["id"]: e for e in data["ledger"]}
    for i in r["major"] + r["minor"]:
        root = next(f for f in data["findings"] if f["id"] == i["id"])["root"]
        text = RT.plain(by[root]["statement_text"], ids)
        issue_text = " ".join([i["title"], i["why"]]).lower()  # a clause may open a sentence of its own
        for piece in re.split(r"(?<=[.;]) ", text):
            assert piece.rstrip(".;").strip().lower() in issue_text, piece
        if i["formula"]:
            assert i["formula"] in md


def test_summary_is_five_sentences_and_repairs_are_condensed(data: dict[str, Any], md: str) -> None:
    r = R.referee_data(data)
    assert len(r["summary"]) == 5 and all(s.endswith(".") for s in r["summary"])
    assert all(len([x for x in i["repairs"] if not x.get("hidden")]) <= R.MAX_REPAIRS for i in r["major"] + r["minor"])
    for sec in issue_sections(md, "Major issues") + issue_sections(md, "Minor issues"):
        bullets = sec.split("**What is true instead**", 1)[1].split("**Reproduce", 1)[0] if \
            "**What is true instead**" in sec else ""
        assert bullets.count("\n- ") <= R.MAX_REPAIRS


def test_section_v_shows_numbers_and_how_far_a_published_gain_is(data: dict[str, Any], md: str) -> None:
    sv = md.split("## Section V", 1)[1].split("\n## ", 1)[0]
    rows = [r for r in data["reproduction"]["rows"]]
    for row in rows:
        pub = row["published"]
        if isinstance(pub, list):
            flat = np.asarray(pub, dtype=float).ravel()
            assert all(f"{x:g}"[:5] in sv for x in flat[:3]), row["quantity"]
    differing = 0
    for row in rows:
        try:
            a, b = np.asarray(row["published"], dtype=float), np.asarray(row["recomputed"], dtype=float)
        except (TypeError, ValueError):
            continue
        if a.shape != b.shape or a.size < 2 or row["verdict"] == "reproduced":
            continue
        ratio = np.linalg.norm(a) / np.linalg.norm(b)
        if abs(ratio - 1) < 0.05:
            continue
        differing += 1
        line = next(ln for ln in sv.splitlines() if ln.startswith(f"| {row['example']} | {row['quantity']} |"))
        assert f"{ratio:.3g} times the suite's" in line
        if row["verdict"] == "consistent":
            assert "consistent (a different design)" in line
    assert differing, "the published Example 1 gain is not the suite's design: its ratio must be stated"


def test_the_appendix_maps_ids_to_places_and_commands(data: dict[str, Any], md: str) -> None:
    app = md.split(f"## {R.APPENDIX}", 1)[1]
    r = R.referee_data(data)
    by = {e["id"]: e for e in data["ledger"]}
    for i in r["major"] + r["minor"]:
        for oid in i["obligations"]:
            line = next(ln for ln in app.splitlines() if ln.startswith(f"| `{oid}` |"))
            assert by[oid]["verdict"] in line and "`gpc-verify " in line


# --------------------------------------------------------------------------------------
# the LaTeX report
# --------------------------------------------------------------------------------------

KERNEL_MACROS = {
    # LaTeX2e kernel and the article class: text, structure, spacing
    "documentclass", "usepackage", "newcommand", "title", "author", "date", "maketitle", "section", "subsection",
    "appendix", "item", "textbf", "emph", "texttt", "textbackslash", "textasciitilde", "textasciicircum",
    "textless", "textgreater", "textbar", "allowbreak", "sloppy", "begin", "end", "\\", ",", "&", "%", "$",
    "#", "_", "{", "}", " ",
    # math mode (kernel)
    "alpha", "beta", "gamma", "delta", "epsilon", "varepsilon", "zeta", "lambda", "mu", "sigma", "rho", "Xi",
    "frac", "sqrt", "sum", "prod", "int", "lim", "max", "min", "sup", "inf", "left", "right", "le", "ge", "ne",
    "leq", "geq", "in", "infty", "to", "otimes", "cdot", "dot", "tilde", "hat", "bar", "mathrm", "mathbf",
    "mathcal", "quad", "qquad", "forall", "exists", "wedge", "Rightarrow", "Leftrightarrow", "iff", "subseteq",
    "equiv", "|", "ldots", "cdots",
}
AMS_MACROS = {"text", "tfrac", "overset", "operatorname", "mathbb"}
"""Macros of amsmath and amssymb (loaded by the document's preamble)."""
ENVIRONMENTS = {"document", "quote", "itemize", "description", "bmatrix", "pmatrix", "array", "cases"}


def _walk(nodes: Any, macros: set[str], envs: set[str]) -> None:
    for n in nodes or []:
        if isinstance(n, LatexMacroNode):
            macros.add(n.macroname)
            if n.nodeargd is not None:
                _walk([a for a in n.nodeargd.argnlist if a is not None], macros, envs)
        elif isinstance(n, LatexEnvironmentNode):
            envs.add(n.environmentname)
            _walk(n.nodelist, macros, envs)
        elif isinstance(n, (LatexGroupNode, LatexMathNode)):
            _walk(n.nodelist, macros, envs)
        elif isinstance(n, LatexCommentNode):
            continue


def latex_problems(text: str) -> list[str]:
    """Parse a LaTeX document strictly; returns unbalanced groups or environments and undefined macros."""
    problems: list[str] = []
    if not text.lstrip().startswith(r"\documentclass") or r"\begin{document}" not in text \
            or not text.rstrip().endswith(r"\end{document}"):
        problems.append("not a complete document")
    try:
        nodes, _, _ = LatexWalker(text, tolerant_parsing=False).get_latex_nodes()
    except Exception as exc:  # noqa: BLE001 - the parser's error is the finding
        return problems + [f"does not parse: {exc}"]
    defined = set(re.findall(r"\\newcommand\{\\([A-Za-z]+)\}", text))
    macros: set[str] = set()
    envs: set[str] = set()
    _walk(nodes, macros, envs)
    problems += [f"undefined macro \\{m}" for m in sorted(macros - KERNEL_MACROS - AMS_MACROS - defined)]
    problems += [f"unknown environment {e}" for e in sorted(envs - ENVIRONMENTS)]
    return problems


def test_the_latex_report_parses_with_known_macros_only(tex: str) -> None:
    assert latex_problems(tex) == []
    assert r"\usepackage{amsmath,amssymb}" in tex and "…" not in tex


@pytest.mark.parametrize("defect, rule", [
    (r"\begin{quote} unclosed", "does not parse"),
    (r"\frobnicate{x}", "undefined macro \\frobnicate"),
    (r"\begin{tabularx}{x}a\end{tabularx}", "unknown environment tabularx"),
])
def test_the_latex_check_sees_each_defect(tex: str, defect: str, rule: str) -> None:
    planted = tex.replace(r"\maketitle", r"\maketitle" + "\n" + defect, 1)
    assert any(rule in p for p in latex_problems(planted))


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex is not installed")
def test_the_latex_report_compiles(tex: str, tmp_path: Path) -> None:
    (tmp_path / "referee.tex").write_text(tex, encoding="utf-8")
    run = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "referee.tex"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300, check=False)
    assert run.returncode == 0, run.stdout[-3000:]
    assert (tmp_path / "referee.pdf").stat().st_size > 0


# --------------------------------------------------------------------------------------
# reusing results
# --------------------------------------------------------------------------------------


def _no_run(*args: Any, **kwargs: Any) -> Any:
    raise AssertionError("the ledger ran although a matching report.json exists")


def test_referee_reuses_reports_report_json(report_run: dict[str, Any], tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.claims import ledger
    from gpc_verify.cli.main import main
    from gpc_verify.report import build

    (tmp_path / "reports").mkdir()
    shutil.copy(report_run["json"], tmp_path / "reports" / "report.json")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(ledger, "run_ledger", _no_run)
    monkeypatch.setattr(build, "collect_report_data", _no_run)
    assert main(["referee", "--out", "referee.md"]) == 0
    err = capsys.readouterr().err
    assert "using reports/report.json" in err and "no new ledger run" in err
    assert (tmp_path / "referee.md").read_text(encoding="utf-8").startswith("# Referee report on ")
    assert main(["referee", "--format", "tex", "--out", "referee.tex"]) == 0
    assert (tmp_path / "referee.tex").read_text(encoding="utf-8").startswith(r"\documentclass")


def test_referee_runs_only_when_no_matching_report(data: dict[str, Any], tmp_path: Path) -> None:
    calls: list[tuple[str, int]] = []

    def run(profile: str, seed: int, out_dir: Path | None, stream: Any) -> dict[str, Any]:
        calls.append((profile, seed))
        return data

    seed = data["meta"]["seed"]
    err = io.StringIO()
    read = assemble.read_report_json
    assert R.obtain_report(None, "ci", seed, default=tmp_path / "none.json", run=run, read=read, stream=err) is data
    assert calls == [("ci", seed)] and "running the ledger" in err.getvalue()
    other = tmp_path / "report.json"
    tool, commit = R.current_version()  # only the seed differs
    other.write_text(json.dumps({**data, "meta": {**data["meta"], "seed": seed + 1, "tool_version": tool},
                                 "provenance": {**data["provenance"], "git_commit": commit}}), encoding="utf-8")
    err = io.StringIO()
    R.obtain_report(None, "ci", seed, default=other, run=run, read=read, stream=err)
    assert len(calls) == 2 and f"seed {seed + 1}, not {seed}" in err.getvalue()
    # --from is used as given, whatever its seed; the default file is not even looked at
    R.obtain_report(other, "ci", seed, default=tmp_path / "none.json", run=run, read=read, stream=io.StringIO())
    assert len(calls) == 2


def test_reuse_problem_names_what_differs(data: dict[str, Any]) -> None:
    version = (data["meta"]["tool_version"], data["provenance"]["git_commit"])
    meta = data["meta"]
    assert R.reuse_problem(data, meta["profile"], meta["seed"], version) is None
    assert "profile" in (R.reuse_problem(data, "thorough", meta["seed"], version) or "")
    assert "seed" in (R.reuse_problem(data, meta["profile"], meta["seed"] + 1, version) or "")
    assert "gpc_verify" in (R.reuse_problem(data, meta["profile"], meta["seed"], ("9.9", version[1])) or "")
    if version[1] != "unknown":
        assert "commit" in (R.reuse_problem(data, meta["profile"], meta["seed"], (version[0], "0" * 40)) or "")
    assert "schema" in (R.reuse_problem({**data, "schema_version": -1}, meta["profile"], meta["seed"], version) or "")


def test_referee_from_a_file_that_is_not_a_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.cli.main import main

    bad = tmp_path / "x.json"
    bad.write_text('{"a": 1}', encoding="utf-8")
    assert main(["referee", "--from", str(bad)]) == 2          # bad input, naming --from and the entry
    err = capsys.readouterr().err
    assert "--from: " in err and "not a report.json" in err and "'schema_version' is a required property" in err


# --------------------------------------------------------------------------------------
# the paper's words
# --------------------------------------------------------------------------------------


def test_quotes_name_claims_of_the_registry_and_balance_their_math() -> None:
    from gpc_verify.claims.registry import registry

    q = R.load_quotes()
    ids = {c.id for c in registry().claims}
    assert q["quote"] and set(q["quote"]) <= ids
    for text in [q["claims"], *q["quote"].values(), *q["location"].values()]:
        assert len(re.findall(r"(?<!\\)\$", text)) % 2 == 0, text
        assert "…" not in text


def test_a_claim_without_quote_is_cited_by_its_statement() -> None:
    q = R.load_quotes()
    entry = {"id": "X.new", "location": "a place no quote names", "statement_text": "A new claim."}
    assert R.quote_of(entry, q) is None
    by_place = {"id": "X.new", "location": "Remark 2 ('completely distributed')"}
    assert R.quote_of(by_place, q) == q["location"]["Remark 2"]


def test_a_new_run_off_a_terminal_prints_progress_lines() -> None:
    out = io.StringIO()
    lines = R._Lines(out)
    lines.stage("ledger", 2)
    lines.step("T1.eq16")
    lines.step("T1.eq19")
    lines.stage("reproduction (Section V)")
    assert out.getvalue().splitlines() == ["referee: ledger (2 items)", "referee: ledger 1/2: T1.eq16",
                                           "referee: ledger 2/2: T1.eq19", "referee: reproduction (Section V)"]


# --------------------------------------------------------------------------------------
# generic over the findings: a toy paper
# --------------------------------------------------------------------------------------


def _toy_claim(id: str, verdict: str, role: str = "step", depends_on: tuple[str, ...] = (),
               origin: str = "paper", repairs: tuple[str, ...] = (), location: str = "",
               counterexample: dict[str, Any] | None = None) -> dict[str, Any]:
    return {"id": id, "theorem": "theorem1", "verdict": verdict, "role": role, "origin": origin,
            "depends_on": list(depends_on), "repairs": list(repairs), "location": location or f"eq. ({len(id)})",
            "statement_text": f"The statement of the claim at {location or 'its place'}; it has two clauses. "
                              "A second sentence (with a parenthesis. Inside) ends here.",
            "statement_latex": r"\frac{a}{b} \le 1", "summary": "the computed summary with 3 cases",
            "kind": "inequality", "method": "toy", "evidence": {"counterexample": counterexample, "details": {}}}


def _toy_report() -> dict[str, Any]:
    ledger = [
        _toy_claim("T9.lemma", "proved", "lemma"),
        _toy_claim("T9.step", "refuted", "step", ("T9.lemma",), location="proof of Theorem 1, eq. (7)",
                   counterexample={"gamma": 0.123456789, "R": [[1.0, 0.5], [0.5, 2.0]], "note": "a long prose value"}),
        _toy_claim("T9.concl", "refuted", "conclusion", ("T9.step",), location="Theorem 1 (conclusion)"),
        _toy_claim("T9.fix", "proved", "repair", ("T9.lemma",), origin="suite", repairs=("T9.step",),
                   location="eq. (7), corrected (the suite's statement)"),
        _toy_claim("T9.own", "inconclusive", "step", origin="suite", location="the suite's own check"),
        _toy_claim("T9.remark", "refuted", "remark", ("T9.lemma",), location="Remark 1"),
    ]
    return toy_report(ledger, {"theorem1": "Theorem 1"},
                      [{"example": "Example 1", "quantity": "K_u", "verdict": "consistent",
                        "published": [[1.0, 2.0]], "recomputed": [[0.5, 1.0]], "note": ""}])


def test_any_findings_list_gives_a_clean_report() -> None:
    data = _toy_report()
    # the findings never hold the suite's own check; the referee filters one out all the same
    assert not any(f["root"] == "T9.own" for f in data["findings"])
    data["findings"].append({**data["findings"][0], "id": "F-T9.own", "root": "T9.own", "obligations": ["T9.own"],
                             "conclusions": [], "severity": "proof-gap"})
    md_text = RR.referee_markdown(data)
    assert lint(md_text, data) == []
    r = R.referee_data(data)
    assert [i["obligations"] for i in r["major"]] == [["T9.step", "T9.concl"]]
    assert [i["obligations"] for i in r["minor"]] == [["T9.remark"]]
    assert r["major"][0]["repairs"][0]["id"] == "T9.fix" and "0.1235" in md_text and "[1, 0.5; 0.5, 2]" in md_text
    assert "2 times the suite's" in md_text and "a different R" in md_text
    assert latex_problems(RR.referee_latex(data)) == []
