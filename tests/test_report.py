"""The HTML verification report and its JSON twin (``gpc-verify report``).

The report data used here is computed, not invented: ledger results come from the real ledger
(``run_ledger(only="M.")`` when the model-identity obligations exist) plus a handful of small
obligations whose outcomes are real computations run through ``ledger.run_obligation`` (a sympy
identity, a numeric identity, a refuted claim with a found counterexample, a check that crashes);
the Section V rows compare the suite's own Theorem 1 design of Example 1 with the published gains;
the user spec is designed and simulated by the real ``design`` / ``simulate`` / ``figures`` modules.
"""

from __future__ import annotations

import copy
import html.parser
import importlib.util
import json
import os
import re
from functools import lru_cache
from pathlib import Path
from typing import Any

import jsonschema
import networkx as nx
import numpy as np
import pytest
import sympy as sp
import tomli_w

from gpc_verify import ledger, report
from gpc_verify.ledger import Context, Obligation, run_obligation
from gpc_verify.verdict import Evidence, Kind, Outcome, Verdict, check_le, verdict_from_counts

SMALL_SPEC = """\
title = "test system: 3 agents, d = 2"
[agent]
A = [[0.0, 1.0], [-1.0, 0.5]]
B = [[0.0], [1.0]]
[cost]
Q = [[0.2, 0.0], [0.0, 0.1]]
[design]
method = "theorem1"
gamma = 2.0
[topology]
graphs = [[[1, 2], [2, 3]], [[1, 3], [2, 3]]]
dwell = 0.5
reconstruction = "two paths on three nodes, chosen for this test"
[initial]
x0 = [[1.0, 0.0], [-1.0, 2.0], [0.5, -1.5]]
[simulation]
horizon = 4.0
"""

UNSTABILIZABLE_SPEC = """\
title = "test system without a design: (A, B) not stabilizable"
[agent]
A = [[1.0, 0.0], [0.0, 1.0]]
B = [[1.0], [0.0]]
[cost]
Q = [[1.0, 0.0], [0.0, 1.0]]
[design]
method = "theorem1"
gamma = 1.0
"""

EXAMPLES = Path(report.__file__).parent / "examples"


# --------------------------------------------------------------------------------------
# small real obligations (not registered: run through the ledger's own runner)
# --------------------------------------------------------------------------------------


def _ob(id: str, latex: str, text: str, kind: Kind, method: str, check: Any) -> Obligation:
    return Obligation(id=id, theorem="model", location="test obligation", statement_latex=latex,
                      statement_text=text, kind=kind, method=method, check=check)


def _check_square(ctx: Context) -> Outcome:
    x = sp.symbols("x")
    diff = sp.expand((1 + x) ** 2 - (1 + 2 * x + x**2))
    v = Verdict.PROVED if diff == 0 else Verdict.REFUTED
    return Outcome(v, Evidence(method="sympy expand", details={"difference": str(diff)}),
                   "(1+x)^2 - (1 + 2x + x^2) expands to " + str(diff))


def _check_LN(ctx: Context) -> Outcome:
    rng = ctx.rng("LN")
    cases = ctx.n_cases(20, 200)
    tol = 1e-12
    worst, failures = 0.0, 0
    for _ in range(cases):
        n = int(rng.integers(2, 12))
        U, _ = np.linalg.qr(rng.standard_normal((n, n)))
        U[:, 0] = 1 / np.sqrt(n)
        U, _ = np.linalg.qr(U)
        Ut = U[:, 1:]
        err = float(np.max(np.abs(Ut @ Ut.T - (np.eye(n) - np.ones((n, n)) / n))))
        worst = max(worst, err)
        failures += err > tol
    return Outcome(verdict_from_counts(cases, failures),
                   Evidence(method="numpy, random orthonormal bases", cases=cases, failures=failures,
                            tolerance=tol, seed=ctx.seed, details={"max error": worst}),
                   f"max |U~ U~^T - L_N| = {worst:.2e} over {cases} bases")


def _check_lambda2(ctx: Context) -> Outcome:
    """The false claim 'every connected graph on 6 nodes has lambda_2 >= 1', searched on paths/trees."""
    rng = ctx.rng("lambda2")
    cases = ctx.n_cases(30, 300)
    found = None
    for c in range(cases):
        g = nx.random_labeled_tree(6, seed=int(rng.integers(2**31)))
        lam2 = float(np.sort(np.linalg.eigvalsh(nx.laplacian_matrix(g).toarray().astype(float)))[1])
        if lam2 < 1 - 1e-9:
            found = (c, sorted(g.edges()), lam2)
            break
    if found is None:
        return Outcome(Verdict.HOLDS, Evidence(method="random trees", cases=cases, tolerance=1e-9), "")
    c, edges, lam2 = found
    doc = {"title": "counterexample: connected graph with lambda_2 < 1",
           "topology": {"graphs": [[[i + 1, k + 1] for i, k in edges]], "dwell": 1.0}}
    ce = {"edges_1based": [[i + 1, k + 1] for i, k in edges], "lambda_2": lam2,
          "spec_toml": tomli_w.dumps(doc),
          "command": ("python -c \"import networkx as nx, numpy as np; g = nx.Graph("
                      f"{[(i, k) for i, k in edges]}); print(sorted(np.linalg.eigvalsh("
                      "nx.laplacian_matrix(g).toarray()))[1])\"")}
    return Outcome(Verdict.REFUTED,
                   Evidence(method="random trees", cases=c + 1, failures=1, tolerance=1e-9, seed=ctx.seed,
                            counterexample=ce),
                   f"tree {edges} has lambda_2 = {lam2:.4f} < 1")


def _check_crash(ctx: Context) -> Outcome:
    return Outcome(Verdict.HOLDS, Evidence(method="never reached", cases=1 // 0))


def _check_riccati(ctx: Context) -> Outcome:
    from gpc_verify.design import design_theorem1, theorem1_lhs
    from gpc_verify.spec import load_spec

    spec = load_spec(EXAMPLES / "example1.toml")
    d = design_theorem1(spec.agent.A, spec.agent.B, spec.Q, spec.design.gamma)
    res = float(np.max(np.abs(theorem1_lhs(d.R, spec.agent.A, spec.agent.B, spec.Q, spec.design.gamma))))
    tol = 1e-8
    v = Verdict.HOLDS if res <= tol else Verdict.REFUTED
    return Outcome(v, Evidence(method="Riccati solve, residual re-checked with numpy", cases=1,
                               failures=int(v is Verdict.REFUTED), tolerance=tol, solver=d.solver,
                               details={"residual": res, "R": d.R}),
                   f"Example 1 Riccati residual {res:.2e}")


TEST_OBLIGATIONS = [
    _ob("X.square", r"(1+x)^2 = 1 + 2x + x^2", "(1+x)^2 = 1 + 2x + x^2", Kind.IDENTITY, "sympy", _check_square),
    _ob("X.LN", r"\tilde U_{\sigma(t)} \tilde U_{\sigma(t)}^T = I_N - \frac{1}{N}\mathbf{1}_N \mathbf{1}_N^T = L_N",
        "U~ U~^T = I_N - 11^T/N = L_N", Kind.IDENTITY, "numpy", _check_LN),
    _ob("X.lambda2", r"\lambda_{2}(L_{G}) \ge 1 \quad \text{for every connected } G",
        "lambda_2 >= 1 for every connected graph (false)", Kind.INEQUALITY, "search", _check_lambda2),
    _ob("X.crash", r"\text{a check that divides by zero}", "a check that crashes", Kind.ASSUMPTION, "none",
        _check_crash),
    _ob("X.riccati", r"RA + A^T R - \gamma R B B^T R + 2Q = 0", "Riccati equation of Theorem 1, Example 1",
        Kind.IDENTITY, "riccati", _check_riccati),
]


# --------------------------------------------------------------------------------------
# report data from real computations
# --------------------------------------------------------------------------------------


def _ledger_results() -> list[ledger.ObligationResult]:
    results: list[ledger.ObligationResult] = []
    if importlib.util.find_spec("gpc_verify.proofs.model_identities") is not None:
        results += ledger.run_ledger(profile="ci", seed=7, only="M.")
    ctx = Context(profile="ci", seed=7)
    results += [run_obligation(ob, ctx) for ob in TEST_OBLIGATIONS]
    return results


def _reproduction(sim: Any) -> dict[str, Any]:
    from gpc_verify import figures
    from gpc_verify.design import design_for_spec
    from gpc_verify.spec import load_spec

    spec = load_spec(EXAMPLES / "example1.toml")
    d = design_for_spec(spec)
    rows = []
    for q, ours in (("K_u", d.K_u), ("K_w", d.K_w)):
        pub = np.asarray(spec.published[q], float)
        diff = float(np.max(np.abs(np.asarray(ours) - pub)))
        rows.append({"example": "1", "quantity": q, "published": pub.tolist(), "recomputed": np.asarray(ours).tolist(),
                     "difference": diff, "method": "Theorem 1 Riccati equation",
                     "verdict": "reproduced" if diff <= 5.5e-5 else "contradicted",
                     "note": "agreement to the 4 printed decimals" if diff <= 5.5e-5 else "differs beyond rounding"})
    x0 = spec.x0
    n = x0.shape[0]
    Pi = np.eye(n) - np.ones((n, n)) / n
    j0 = float(x0.reshape(-1) @ np.kron(Pi, d.R) @ x0.reshape(-1))
    pub_j = float(spec.published["J_star"])
    rows.append({"example": "1", "quantity": "J*_x(0) (a lower bound of J*)", "published": pub_j, "recomputed": j0,
                 "difference": j0 - pub_j, "method": "x(0)^T ((I - 11^T/N) (x) R) x(0)",
                 "verdict": "consistent" if j0 <= pub_j else "contradicted",
                 "note": None})
    rows.append({"example": "1", "quantity": "J* (needs the Fig. 2 switching sequence)", "published": pub_j,
                 "recomputed": None, "difference": None, "method": "not computable from the source",
                 "verdict": "not reproducible", "note": "the switching sequence of Fig. 2 is not in the source"})
    fig = figures.fig_switching(sim, "test-switching", "switching signal of the test system (Fig. 2 analogue)")
    return {"rows": rows,
            "reconstruction": spec.topology.reconstruction_note,
            "distribution": {"runs": 1, "J_x(T)": float(sim.J_x[-1]), "spread": {"min": 0.0, "max": 1.0}},
            "conclusions": [f"Example 1: K_u reproduced to {rows[0]['difference']:.1e}."],
            "figures": [fig.to_json()]}


@lru_cache(maxsize=1)
def _report_data_cached(spec_dir: str) -> str:
    from gpc_verify.design import design_for_spec
    from gpc_verify.errors import SpecError
    from gpc_verify.figures import simulation_figures
    from gpc_verify.simulate import simulate
    from gpc_verify.spec import load_spec

    results = _ledger_results()
    entries = [r.to_json() for r in results]
    d = Path(spec_dir)
    small, bad = d / "small.toml", d / "unstabilizable.toml"
    small.write_text(SMALL_SPEC)
    bad.write_text(UNSTABILIZABLE_SPEC)

    spec = load_spec(small)
    design = design_for_spec(spec)
    sim = simulate(spec.agent, spec.Q, design, spec.topology, spec.x0, spec.horizon)
    spec_entries = [{
        "id": "spec-small", "path": str(small), "name": spec.title, "design": design.to_json(),
        "design_error": None, "simulation": sim.to_json(),
        "figures": [f.to_json() for f in simulation_figures(sim, "spec-small", spec.title,
                                                            spec.topology.reconstruction_note)],
        "checks": [c.to_json() for c in report.empirical_checks(sim)],
    }]
    bad_spec = load_spec(bad)
    with pytest.raises(SpecError) as exc:
        design_for_spec(bad_spec)
    spec_entries.append({"id": "spec-unstabilizable", "path": str(bad), "name": bad_spec.title, "design": None,
                         "design_error": str(exc.value), "simulation": None, "figures": [], "checks": []})
    ex1 = load_spec(EXAMPLES / "example1_published.toml")  # an audit of the published gains
    certificates = (report.certificate_rows("cert-sv-example1_published", "Section V: " + ex1.title, "section V",
                                            ex1, design_for_spec(ex1))
                    + report.certificate_rows("cert-spec-small", spec.title, "spec", spec, design))
    data = report.assemble_report_data(entries, _reproduction(sim), spec_entries, certificates,
                                       profile="ci", seed=7, run_seconds=1.25, spec_paths=[str(small), str(bad)])
    # the summary is ledger.summarize's, with zero rows for the parts that have no obligation here
    assert data["summary"]["counts"] == report.summary_counts(results)
    return json.dumps(data)


def report_data(tmp_dir: Path) -> dict[str, Any]:
    """A fresh copy of the report data (computed once per session)."""
    return json.loads(_report_data_cached(str(tmp_dir)))


@pytest.fixture(scope="session")
def data_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("report-specs")


@pytest.fixture
def data(data_dir: Path) -> dict[str, Any]:
    return report_data(data_dir)


@pytest.fixture
def rendered(data: dict[str, Any], tmp_path: Path) -> tuple[dict[str, Any], Path, Path]:
    html_path, json_path = report.render_report(data, tmp_path / "out")
    return data, html_path, json_path


# --------------------------------------------------------------------------------------
# HTML inspection helpers
# --------------------------------------------------------------------------------------


class _Collector(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.style_text: list[str] = []
        self._in_style = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        self.tags.append((tag, a))
        if a.get("id"):
            self.ids.add(a["id"] or "")
        self._in_style = tag == "style"

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.handle_starttag(tag, attrs)

    def handle_endtag(self, tag: str) -> None:
        if tag == "style":
            self._in_style = False

    def handle_data(self, data: str) -> None:
        if self._in_style:
            self.style_text.append(data)


def parse_html(text: str) -> _Collector:
    c = _Collector()
    c.feed(text)
    return c


URL_ATTRS = {"src", "href", "xlink:href", "action", "formaction", "poster", "data", "srcset", "background",
             "manifest", "ping", "cite", "longdesc", "codebase", "archive", "icon"}


def external_references(text: str) -> list[str]:
    """Every attribute or CSS reference that would make the browser fetch something."""
    doc = parse_html(text)
    bad = []
    for tag, attrs in doc.tags:
        if tag == "link" or (tag in ("script", "iframe", "img", "embed", "object", "audio", "video", "source")
                             and attrs.get("src")):
            bad.append(f"<{tag} {attrs}>")
        for k, v in attrs.items():
            if k in URL_ATTRS and v and not v.startswith("#") and not v.startswith("data:"):
                bad.append(f"<{tag} {k}={v!r}>")
            if k == "style" and v and "url(" in v:
                bad.append(f"<{tag} style={v!r}>")
    css = "".join(doc.style_text)
    bad += re.findall(r"@import[^;]*;|url\([^)]*\)", css)
    return bad


# --------------------------------------------------------------------------------------
# tests
# --------------------------------------------------------------------------------------


def test_report_json_is_the_data_and_valid(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    data, html_path, json_path = rendered
    assert html_path.name == "index.html" and json_path.name == "report.json"
    assert html_path.parent == json_path.parent
    loaded = json.loads(json_path.read_text(encoding="utf-8"))
    assert loaded == data
    schema = json.loads(report.SCHEMA_PATH.read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    jsonschema.Draft202012Validator(schema).validate(loaded)


def test_html_has_every_section_and_entry(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    data, html_path, _ = rendered
    text = html_path.read_text(encoding="utf-8")
    doc = parse_html(text)
    for sid in report.SECTION_IDS:
        assert sid in doc.ids, f"section #{sid} missing"
    for t in ledger.THEOREMS:
        assert f"ledger-{t}" in doc.ids
    for e in data["ledger"]:
        assert report.obligation_anchor(e["id"]) in doc.ids
    for i in range(len(data["reproduction"]["rows"])):
        assert f"repro-row-{i}" in doc.ids
    for f in data["reproduction"]["figures"] + [f for s in data["specs"] for f in s["figures"]]:
        assert f"fig-{f['id']}" in doc.ids
    for s in data["specs"]:
        assert s["id"] in doc.ids
    for c in data["certificates"]:
        assert c["id"] in doc.ids
    # every finding links to an element of the page
    for f in data["findings"]:
        assert f["anchor"] in doc.ids
        assert f'href="#{f["anchor"]}"' in text
    assert report.RECONSTRUCTION_NOTICE in html.unescape(text)
    assert '<meta name="viewport"' in text and "@media print" in text
    assert text.count("<svg") >= 1 + len(data["specs"][0]["figures"])


def test_statements_are_mathml(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    data, html_path, _ = rendered
    text = html_path.read_text(encoding="utf-8")
    n_math = len(re.findall(r'<math xmlns="http://www.w3.org/1998/Math/MathML"', text))
    assert n_math >= len(data["ledger"])
    assert "<mfrac>" in text and "<mover" in text  # \frac and \tilde of X.LN came through
    for e in data["ledger"]:
        assert report.mathml(e["statement_latex"]).startswith("<math") or not e["statement_latex"].strip()
        assert e["statement_text"] in html.unescape(text)


def test_no_external_requests(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    _, html_path, _ = rendered
    text = html_path.read_text(encoding="utf-8")
    assert external_references(text) == []
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", text, re.IGNORECASE)
    assert "<script src" not in text.lower()


def test_external_reference_detector_is_not_blind() -> None:
    assert external_references('<img src="https://example.org/x.png">')
    assert external_references('<link rel="stylesheet" href="a.css">')
    assert external_references("<style>@import 'x.css';</style>")
    assert external_references('<svg><image xlink:href="http://x/y.png"/></svg>')
    assert external_references('<a href="#summary">x</a>') == []


def test_findings_list_every_refuted_and_inconclusive(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    data, html_path, _ = rendered
    text = html_path.read_text(encoding="utf-8")
    flagged = [e for e in data["ledger"] if e["verdict"] in ("refuted", "inconclusive")]
    assert {"X.lambda2", "X.crash"} <= {e["id"] for e in flagged}
    ledger_findings = {f["id"] for f in data["findings"] if f["source"] == "ledger"}
    assert ledger_findings == {e["id"] for e in flagged}
    section = html.unescape(text[text.index('id="findings"'):text.index('id="ledger"')])
    for e in flagged:
        assert f'data-id="{e["id"]}"' in section
        assert (e["summary"] or e["statement_text"]) in section
    # findings come before the ledger, refutations before inconclusive ones
    verdicts = [f["verdict"] for f in data["findings"]]
    assert verdicts.index("refuted") < verdicts.index("inconclusive")
    # the Section V row that cannot be reproduced and the spec without design are flagged too
    sources = {f["source"] for f in data["findings"]}
    assert {"reproduction", "spec"} <= sources


def test_counterexample_spec_and_command_shown(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    data, html_path, _ = rendered
    text = html_path.read_text(encoding="utf-8")
    ce = next(e for e in data["ledger"] if e["id"] == "X.lambda2")["evidence"]["counterexample"]
    art = text[text.index(f'id="{report.obligation_anchor("X.lambda2")}"'):]
    art = html.unescape(art[:art.index("</article>")])
    assert '<pre class="toml">' in art and "[topology]" in art
    assert '<pre class="cmd">' in art
    assert "nx.laplacian_matrix" in art
    assert '"lambda_2"' in art  # the rest of the counterexample as JSON
    assert ce["spec_toml"] in art and ce["command"] in art
    crash = text[text.index(f'id="{report.obligation_anchor("X.crash")}"'):]
    assert "ZeroDivisionError" in crash[:crash.index("</article>")]


def test_provenance(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    data, html_path, _ = rendered
    p = data["provenance"]
    for name in ("numpy", "scipy", "sympy", "cvxpy", "clarabel", "control", "hypothesis", "networkx",
                 "jinja2", "matplotlib"):
        assert p["packages"][name], name
    assert p["python"] and p["platform"]
    assert p["git_commit"] == "unknown" or re.fullmatch(r"[0-9a-f]{40}", p["git_commit"])
    assert p["seeds"]["run"] == 7 and p["profile"] == "ci"
    assert any(s["source"] == "X.riccati" and s["name"] for s in p["solvers"])
    text = html_path.read_text(encoding="utf-8")
    prov = text[text.index('id="provenance"'):]
    assert p["packages"]["numpy"] in prov and p["git_commit"] in prov


def test_git_state_outside_a_checkout(tmp_path: Path) -> None:
    assert report.git_state(tmp_path) == ("unknown", None)


def test_schema_violation_raises_and_writes_nothing(data: dict[str, Any], tmp_path: Path) -> None:
    bad = copy.deepcopy(data)
    bad["ledger"][0]["verdict"] = "probably"
    with pytest.raises(jsonschema.ValidationError):
        report.render_report(bad, tmp_path)
    bad = copy.deepcopy(data)
    bad["reproduction"]["rows"][0]["verdict"] = "close enough"
    with pytest.raises(jsonschema.ValidationError):
        report.render_report(bad, tmp_path)
    bad = copy.deepcopy(data)
    bad["findings"] = [f for f in bad["findings"] if f["id"] != "X.crash"]
    with pytest.raises(ValueError, match="X.crash"):
        report.render_report(bad, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_failed_render_leaves_previous_report(data: dict[str, Any], tmp_path: Path) -> None:
    html_path, json_path = report.render_report(data, tmp_path)
    old_html, old_json = html_path.read_bytes(), json_path.read_bytes()
    bad = copy.deepcopy(data)
    bad["meta"]["seed"] = 8
    # a figure with a script passes the schema but makes the template raise midway
    bad["specs"][0]["figures"][-1]["svg"] = '<svg xmlns="http://www.w3.org/2000/svg"><script>x()</script></svg>'
    with pytest.raises(ValueError, match="script"):
        report.render_report(bad, tmp_path)
    assert html_path.read_bytes() == old_html and json_path.read_bytes() == old_json
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html", "report.json"]


def test_failed_replace_rolls_back(data: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    html_path, json_path = report.render_report(data, tmp_path)
    old_html, old_json = html_path.read_bytes(), json_path.read_bytes()
    real_replace = os.replace
    calls = {"n": 0}

    def flaky_replace(src: Any, dst: Any) -> None:  # the disk fills up after the first file
        calls["n"] += 1
        if calls["n"] == 2:
            raise OSError(28, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", flaky_replace)
    new = copy.deepcopy(data)
    new["meta"]["seed"] = 9
    with pytest.raises(OSError):
        report.render_report(new, tmp_path)
    monkeypatch.setattr(os, "replace", real_replace)
    assert html_path.read_bytes() == old_html and json_path.read_bytes() == old_json
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html", "report.json"]


def test_written_files_have_the_usual_permissions(rendered: tuple[dict[str, Any], Path, Path]) -> None:
    _, html_path, json_path = rendered
    umask = os.umask(0o022)
    os.umask(umask)
    for p in (html_path, json_path):
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask


def test_render_replaces_previous_report(data: dict[str, Any], tmp_path: Path) -> None:
    report.render_report(data, tmp_path)
    new = copy.deepcopy(data)
    new["meta"]["seed"] = 11
    _, json_path = report.render_report(new, tmp_path)
    assert json.loads(json_path.read_text())["meta"]["seed"] == 11
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html", "report.json"]


def test_main_report_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    code = report.main_report(None, blocker / "report", "ci", 1)
    err = capsys.readouterr().err
    assert code == 1
    assert "cannot write the report" in err and "Traceback" not in err
    code = report.main_report(None, blocker, "ci", 1)  # the output path itself is a regular file
    assert code == 1
    assert "Traceback" not in capsys.readouterr().err
    assert blocker.read_text() == "not a directory"


def test_main_report_bad_spec_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('title = "x"\n[agent]\nA = [[1, 2]]\nB = [[1]]\n')
    code = report.main_report([bad], tmp_path / "out", "ci", 1)
    err = capsys.readouterr().err
    assert code == 2
    assert "agent.A" in err and str(bad) in err and "Traceback" not in err
    assert not (tmp_path / "out" / "index.html").exists()


def test_main_report_end_to_end(data_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The full `gpc-verify report` path: ledger, Section V reproduction, a user spec, certificates."""
    small = data_dir / "small-e2e.toml"
    small.write_text(SMALL_SPEC)
    out = tmp_path / "out"
    assert report.main_report([small], out, "ci", 20261214) == 0
    assert "report written" in capsys.readouterr().out
    loaded = json.loads((out / "report.json").read_text())
    report.validate_report_data(loaded)
    assert loaded["summary"]["obligations"] == len(ledger.load_obligations())
    assert loaded["specs"][0]["simulation"] is not None and loaded["certificates"]
    assert external_references((out / "index.html").read_text()) == []


# ------------------------------------------------------------------ filters

def test_mathml_is_sanitized() -> None:
    out = str(report.mathml(r"\text{<script>alert(1)</script>} x"))
    assert "<script" not in out and "latex-fallback" in out
    assert "&lt;script&gt;" in out
    out = str(report.mathml(r"x & y"))  # the converter emits a bare '&'
    assert out.startswith("<math") and "&amp;" in out
    out = str(report.mathml(r"\left( x"))  # the converter raises
    assert "latex-fallback" in out and r"\left( x" in out
    out = str(report.mathml(r"\foo{x} + 1"))  # unknown command: rendered, and flagged
    assert out.startswith("<math") and "unconverted" in out
    assert str(report.mathml("")) == ""


def test_inline_svg_refuses_scripts_and_external_references() -> None:
    ok = report.inline_svg('<?xml version="1.0"?>\n<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" '
                           '"http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">\n<svg xmlns="http://www.w3.org/2000/svg">'
                           '<metadata><a href="http://x">x</a></metadata><use xlink:href="#a"/></svg>')
    assert str(ok).startswith("<svg") and "metadata" not in str(ok)
    for bad in ('<svg><script>1</script></svg>', '<svg onload="x()"></svg>',
                '<svg><image href="https://example.org/a.png"/></svg>', "<div>not svg</div>"):
        with pytest.raises(ValueError):
            report.inline_svg(bad)


def test_number_formatting() -> None:
    assert report.fmt_num(None) == "—"
    assert report.fmt_num(267.9357) == "267.936"
    assert report.fmt_num(41478.0) == "41478"
    assert report.fmt_num(1.2e-9) == "1.2e-09"
    assert report.solver_label({"name": "cvxpy + CLARABEL", "status": "optimal"}) == "cvxpy + CLARABEL (optimal)"
    assert report.fmt_num(True) == "yes"
    assert report.is_matrix([[1.0, 2.0], [3.0, 4.0]]) and report.is_matrix([1, 2])
    assert not report.is_matrix([[1.0], [2.0, 3.0]]) and not report.is_matrix(list(range(40)))
    assert str(report.matrix_mathml([[1.0, 2.5e-7]])).count("<mtd>") == 2


def test_empirical_checks_on_a_real_run(data: dict[str, Any]) -> None:
    checks = data["specs"][0]["checks"]
    names = [c["name"] for c in checks]
    assert "J_x(T) <= J*(T)" in names
    for c in checks:
        assert c["tolerance"] is not None
        if c["name"] == "J_x(T) <= J*(T)":
            assert c["passed"]  # Theorem 1's bound on the test system
    check = check_le("x", 1.0, 0.5, 0.1)
    assert not check.passed


def test_console_progress_sink() -> None:
    import io

    from rich.console import Console
    from rich.progress import Progress as RichBar

    buf = io.StringIO()
    with RichBar(console=Console(file=buf, force_terminal=True, width=100)) as bar:
        sink = report._RichSink(bar)
        sink.stage("ledger", 2)
        sink.step("M.a")
        sink.step("M.b")
        sink.stage("reproduction (Section V)", None)
        sink.close()
        assert [t.completed for t in bar.tasks] == [2, 1] and all(t.finished for t in bar.tasks)
    assert "ledger" in buf.getvalue()
    null = report.NullProgress()
    null.stage("x", 1)
    null.step("y")
