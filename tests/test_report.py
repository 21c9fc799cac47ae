"""The HTML verification report and its JSON twin (``gpc-verify report``).

The report under test is built from the session's real ci ledger run (``ci_ledger`` and
``report_run`` in ``conftest.py``): the real Section V reproduction, the real findings, graphs and
reproduction commands, plus two user specs (one designed and simulated, one without a design).
The severity rule is also applied to small hand-made dependency graphs whose answer is known.
"""

from __future__ import annotations

import copy
import html
import html.parser
import json
import os
import re
import tomllib
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest

from gpc_verify.claims.registry import registry
from gpc_verify.report import assemble, build, collect, htmlfilters, render, sections
from gpc_verify.report import findings as F
from gpc_verify.report.evidence_view import MAX_ROWS, MAX_TEXT, compact_toml, evidence_rows, value_text
from gpc_verify.report.referee import SECTIONS
from gpc_verify.report.referee_render import referee_markdown


@pytest.fixture
def data(report_run: dict[str, Any]) -> dict[str, Any]:
    """A fresh copy of the session's report data."""
    return copy.deepcopy(report_run["data"])


@pytest.fixture
def page(report_run: dict[str, Any]) -> str:
    return report_run["html"].read_text(encoding="utf-8")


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


SIBLING_FILE = re.compile(r"[A-Za-z0-9_-]+\.svg")
"""A link to a file beside index.html (a proof graph's standalone SVG): followed on a click,
never fetched by the page."""


def external_references(text: str) -> list[str]:
    """Every attribute or CSS reference that would make the browser fetch something."""
    doc = parse_html(text)
    bad = []
    for tag, attrs in doc.tags:
        if tag == "link" or (tag in ("script", "iframe", "img", "embed", "object", "audio", "video", "source")
                             and attrs.get("src")):
            bad.append(f"<{tag} {attrs}>")
        for k, v in attrs.items():
            if (k in URL_ATTRS and v and not v.startswith("#") and not v.startswith("data:")
                    and not (tag == "a" and k == "href" and SIBLING_FILE.fullmatch(v))):
                bad.append(f"<{tag} {k}={v!r}>")
            if k == "style" and v and "url(" in v:
                bad.append(f"<{tag} style={v!r}>")
    css = "".join(doc.style_text)
    bad += re.findall(r"@import[^;]*;|url\([^)]*\)", css)
    return bad


# --------------------------------------------------------------------------------------
# toy dependency graphs: the severity rule
# --------------------------------------------------------------------------------------


def _claim(id: str, verdict: str, role: str = "step", depends_on: tuple[str, ...] = (), theorem: str = "theorem1",
           origin: str = "paper", repairs: tuple[str, ...] = ()) -> dict[str, Any]:
    return {"id": id, "theorem": theorem, "verdict": verdict, "role": role, "origin": origin,
            "depends_on": list(depends_on), "repairs": list(repairs), "location": f"loc of {id}",
            "statement_text": f"statement of {id}.", "summary": f"summary of {id}", "evidence": {}}


LABELS = {"theorem1": "Theorem 1"}


def test_refuted_step_whose_conclusion_survives_is_a_proof_gap() -> None:
    toy = [_claim("lemma", "proved", "lemma"), _claim("step", "refuted", "step", ("lemma",)),
           _claim("other", "proved", "step", ("lemma",)),
           _claim("concl", "holds", "conclusion", ("step", "other"))]
    found = F.build_findings(toy, LABELS)
    assert [f["obligations"] for f in found] == [["step"]]
    assert found[0]["severity"] == "proof-gap" and found[0]["conclusions"] == []
    [v] = F.theorem_verdicts(toy, found, LABELS)
    assert v["verdict"] == "proof-gap" and "step" not in v["failed"]


def test_refuted_step_whose_conclusion_falls_is_conclusion_false() -> None:
    toy = [_claim("lemma", "proved", "lemma"), _claim("step", "refuted", "step", ("lemma",)),
           _claim("concl", "refuted", "conclusion", ("step",))]
    found = F.build_findings(toy, LABELS)
    assert [(f["root"], f["obligations"], f["severity"]) for f in found] == [
        ("step", ["step", "concl"], "conclusion-false")]
    [v] = F.theorem_verdicts(toy, found, LABELS)
    assert v["verdict"] == "conclusion-false" and v["failed"] == ["concl"]


def test_a_claim_that_holds_stops_the_chain_of_explanation() -> None:
    # the cost bound is re-proved by another argument: the broken step does not explain what lies beyond it
    toy = [_claim("step", "refuted"), _claim("bound", "holds", "conclusion", ("step",)),
           _claim("later", "refuted", "conclusion", ("bound",))]
    found = F.build_findings(toy, LABELS)
    assert sorted(f["root"] for f in found) == ["later", "step"]
    assert {f["root"]: f["severity"] for f in found} == {"later": "conclusion-false", "step": "proof-gap"}
    assert [f["severity"] for f in found] == ["conclusion-false", "proof-gap"]  # ordered by severity


def test_remarks_and_slips() -> None:
    toy = [_claim("base", "proved"), _claim("r1", "refuted", "remark", ("base",)),
           _claim("r2", "refuted", "remark", ("base",)),
           _claim("typo", "refuted", "step"), _claim("typo.fixed", "proved", "repair", origin="suite",
                                                      repairs=("typo",)),
           _claim("gap", "inconclusive", "step")]
    found = F.build_findings(toy, LABELS)
    sev = {f["root"]: f["severity"] for f in found}
    assert sev == {"r1": "wrong-remark", "typo": "slip", "gap": "proof-gap"}
    assert next(f for f in found if f["root"] == "r1")["obligations"] == ["r1", "r2"]  # one sentence, one finding
    assert next(f for f in found if f["root"] == "typo")["repair"]["id"] == "typo.fixed"
    assert [f["severity"] for f in found] == ["proof-gap", "wrong-remark", "slip"]


def test_a_failed_repair_is_a_refuted_candidate_not_a_finding_member() -> None:
    toy = [_claim("step", "refuted"), _claim("step.fix", "refuted", "repair", origin="suite", repairs=("step",))]
    [f] = F.build_findings(toy, LABELS)
    assert f["obligations"] == ["step"] and f["repair"] is None
    assert [(c["id"], c["status"]) for c in f["candidates_refuted"]] == [("step.fix", "candidate, refuted")]
    assert [(r["id"], r["kind"]) for r in F.audit_limits(toy, LABELS)] == [("step.fix", "candidate, refuted")]


def test_no_finding_is_built_from_a_suite_statement() -> None:
    # a flagged suite check with nothing of the paper flagged: no finding, one limit of the audit
    toy = [_claim("design.cert", "inconclusive", "reproduction", origin="suite"),
           _claim("reading", "refuted", "remark", ("base",), origin="suite"), _claim("base", "proved")]
    assert F.build_findings(toy, LABELS) == []
    assert {r["id"]: r["kind"] for r in F.audit_limits(toy, LABELS)} == {
        "design.cert": "suite check, undecided", "reading": "suite reading, refuted"}
    # a paper claim resting on a flagged suite statement is its own root; the suite's is not a member
    toy2 = [*toy, _claim("uses", "refuted", "step", ("design.cert",))]
    [f] = F.build_findings(toy2, LABELS)
    assert f["root"] == "uses" and f["obligations"] == ["uses"]
    with pytest.raises(ValueError, match="flagged claim of the paper"):
        F.severity(toy2, ["design.cert"])


def test_no_finding_from_a_suite_statement_on_the_stored_ledger() -> None:
    # the stored ci ledger (tests/fixtures) with the registry's graph: every finding is the paper's
    stored = json.loads((Path(__file__).parent / "fixtures" / "ledger_ci_before_restructure.json").read_text())
    reg = registry()
    known = set(reg.ids)
    entries = []
    for o in stored["obligations"]:
        if o["id"] not in known:
            continue
        c = reg.claim(o["id"])
        entries.append({**_claim(c.id, o["verdict"], c.role, tuple(d for d in c.depends_on if d in known),
                                 c.theorem, c.origin, c.repairs),
                        "corrected_by": list(c.corrected_by), "part_of": c.part_of,
                        "evidence": {"counterexample": o["counterexample"]}})
    suite = {e["id"] for e in entries if e["origin"] == "suite"}
    flagged_suite = {e["id"] for e in entries if e["id"] in suite and e["verdict"] in ("refuted", "inconclusive")}
    found = F.build_findings(entries, reg.labels)
    assert found and flagged_suite
    for f in found:
        assert not suite & {f["root"], *f["obligations"]}, f["id"]
    assert {r["id"] for r in F.audit_limits(entries, reg.labels)} == flagged_suite
    of = {m: f for f in found for m in f["obligations"]}
    assert of["M.xc-indep"]["severity"] == "slip" and of["M.xc-indep"]["repair"]["id"] == "M.xc-orth"
    assert of["T1.convergence"]["root"] == "T1.convergence"


def test_a_remark_whose_stated_correction_is_proved_is_a_slip() -> None:
    toy = [_claim("base", "proved"), _claim("orth", "proved", "lemma", ("base",)),
           {**_claim("indep", "refuted", "remark", ("base",)), "corrected_by": ["orth"]},
           _claim("other", "refuted", "remark", ("orth",))]
    found = {f["root"]: f for f in F.build_findings(toy, LABELS)}
    assert found["indep"]["severity"] == "slip" and found["other"]["severity"] == "wrong-remark"
    assert found["indep"]["repair"]["id"] == "orth" and found["indep"]["repair"]["kind"] == "correction"
    # an unproved correction does not make a slip; neither does a repair that only holds
    toy[1] = _claim("orth", "holds", "lemma", ("base",))
    assert {f["root"]: f["severity"] for f in F.build_findings(toy, LABELS)}["indep"] == "wrong-remark"
    gap = [_claim("step", "refuted"), _claim("step.fix", "holds", "repair", origin="suite", repairs=("step",))]
    [f] = F.build_findings(gap, LABELS)
    assert f["severity"] == "proof-gap" and f["repair"]["id"] == "step.fix"


def test_a_part_joins_its_whole_and_the_decisive_member_names_the_finding() -> None:
    toy = [{**_claim("bounded", "inconclusive", "assumption"), "part_of": "whole"},
           _claim("whole", "refuted", "assumption"),
           _claim("concl", "holds", "conclusion", ("bounded", "whole"))]
    [f] = F.build_findings(toy, LABELS)
    assert f["root"] == "whole" and f["obligations"] == ["bounded", "whole"]
    assert f["undecided"] == ["bounded"] and f["counterexample_of"] == "whole"
    # the sub-claims of one remark: a whole before its parts when both are refuted
    rem = [_claim("base", "proved"), {**_claim("weight", "refuted", "remark", ("base",)), "part_of": "cost"},
           _claim("cost", "refuted", "remark", ("base",))]
    [g] = F.build_findings(rem, LABELS)
    assert g["root"] == "cost" and g["obligations"] == ["weight", "cost"]


# --------------------------------------------------------------------------------------
# report.json
# --------------------------------------------------------------------------------------


def test_report_json_is_the_data_and_valid(report_run: dict[str, Any]) -> None:
    loaded = json.loads(report_run["json"].read_text(encoding="utf-8"))
    assert loaded == report_run["data"]
    schema = assemble.load_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    jsonschema.Draft202012Validator(schema).validate(loaded)
    assemble.validate_report_data(loaded)


def test_findings_ordered_by_severity(data: dict[str, Any]) -> None:
    ranks = [F.SEVERITIES.index(f["severity"]) for f in data["findings"]]
    assert ranks == sorted(ranks)
    for f in data["findings"]:
        assert {"id", "title", "severity", "obligations", "claim", "counterexample", "reproduce"} <= set(f)
        assert f["reproduce"] and f["reproduce"].startswith("gpc-verify ")
    bad = copy.deepcopy(data)
    bad["findings"].reverse()
    with pytest.raises(ValueError, match="severity"):
        assemble.validate_report_data(bad)


def test_every_flagged_obligation_in_exactly_one_finding(data: dict[str, Any]) -> None:
    flagged = [e for e in data["ledger"] if e["verdict"] in ("refuted", "inconclusive")]
    paper = sorted(e["id"] for e in flagged if e["origin"] == "paper")
    listed = [i for f in data["findings"] for i in f["obligations"]]
    assert paper and sorted(listed) == paper
    assert sorted(r["id"] for r in data["limits"]) == sorted(e["id"] for e in flagged if e["origin"] == "suite")
    bad = copy.deepcopy(data)
    bad["findings"][0]["obligations"].append(bad["findings"][-1]["obligations"][0])
    with pytest.raises(ValueError, match="exactly one finding"):
        assemble.validate_report_data(bad)
    bad = copy.deepcopy(data)
    bad["limits"].pop()
    with pytest.raises(ValueError, match="limits of the audit"):
        assemble.validate_report_data(bad)


def test_findings_are_the_papers_and_the_suites_flags_are_limits(data: dict[str, Any], page: str) -> None:
    by_id = {e["id"]: e for e in data["ledger"]}
    suite = {i for i, e in by_id.items() if e["origin"] == "suite"}
    for f in data["findings"]:
        assert not suite & {f["root"], *f["obligations"]}, f["id"]
        assert f["repair"] is None or by_id[f["repair"]["id"]]["verdict"] in ("proved", "holds")
        for c in f["candidates_refuted"]:
            assert by_id[c["id"]]["verdict"] == "refuted" and c["status"] == "candidate, refuted"
    # the suite's Riccati design without a strict margin is a limit of the audit, not a finding
    assert "F-T1.cert.riccati" not in {f["id"] for f in data["findings"]}
    kinds = {r["id"]: r["kind"] for r in data["limits"]}
    assert kinds.get("T1.cert.riccati", "suite check, undecided") == "suite check, undecided"
    for cand in ("R.V-keep", "T1.eq16.corrected"):
        if by_id[cand]["verdict"] == "refuted":
            assert kinds[cand] == "candidate, refuted"
            assert any(cand in [c["id"] for c in f["candidates_refuted"]] for f in data["findings"])
            assert not any(f["repair"] and f["repair"]["id"] == cand for f in data["findings"])
    section = page[page.index('<section id="limits"'):page.index('<section id="graphs"')]
    assert "Limits of this audit" in section
    for r in data["limits"]:
        assert f'data-id="{r["id"]}"' in section and r["kind"] in section
    assert F.audit_limits(data["ledger"], registry().labels) == data["limits"]


def test_the_severity_rule_on_the_papers_remarks(data: dict[str, Any]) -> None:
    by_root = {f["root"]: f for f in data["findings"]}
    of = {m: f for f in data["findings"] for m in f["obligations"]}
    # 'linearly independent' where the proved statement is 'orthogonal': a slip, linked to its correction
    xc = of["M.xc-indep"]
    assert xc["severity"] == "slip" and xc["repair"]["id"] == "M.xc-orth" and xc["repair"]["kind"] == "correction"
    # the remark after Theorem 1 is false in its cost part: J* grows with gamma on the suite's data
    cost = of["T1.gamma.Jstar"]
    assert cost["root"] == "T1.gamma.Jstar" and cost["counterexample_of"] == "T1.gamma.Jstar"
    jstar = next(e for e in data["ledger"] if e["id"] == "T1.gamma.Jstar")
    table = jstar["evidence"]["details"]["J*(gamma)"]
    assert table["8"]["J*_float"] < table["32"]["J*_float"] and "J* increases with gamma" in cost["counterexample"]
    assert "T1.gamma.Kw" not in of  # K_w is the suite's reading, not the remark's words
    # the weights' boundedness is part of the assumption on gamma_ik: one finding, decided by the refuted whole
    bounded = of["T1.assump-bounded"]
    assert bounded["root"] == "T1.assump-gamma_ik" and "T1.assump-bounded" not in by_root
    assert bounded["counterexample_of"] == "T1.assump-gamma_ik"
    assert next(e for e in data["ledger"] if e["id"] == "T1.assump-bounded")["verdict"] != "refuted"


def test_the_missing_claims_are_in_the_ledger_and_the_report(data: dict[str, Any], page: str) -> None:
    by_id = {e["id"]: e for e in data["ledger"]}
    of = {m: f for f in data["findings"] for m in f["obligations"]}
    gaps = ("T1.convergence", "T2.convergence", "C1.convergence", "C2.convergence")
    for g in gaps:
        assert by_id[g]["origin"] == "paper" and by_id[g]["role"] == "step"
        assert f'id="{g}"' in page or g in page
    # the convergence step after (13) is one proof gap with its analogues, repaired with Barbalat's lemma
    assert by_id["T1.convergence"]["verdict"] == "refuted"
    conv = of["T1.convergence"]
    assert conv["root"] == "T1.convergence" and conv["severity"] == "proof-gap"
    assert {g for g in gaps if by_id[g]["verdict"] == "refuted"} <= set(conv["obligations"])
    barbalat = by_id["R.barbalat"]
    assert barbalat["origin"] == "suite" and set(gaps) <= set(barbalat["repairs"])
    assert barbalat["verdict"] != "proved" or barbalat["scope"] == "general"
    if barbalat["verdict"] in ("proved", "holds"):
        assert "R.barbalat" in {conv["repair"]["id"], *(a["id"] for a in conv["also_repairs"])}
    assert "what is missing for a proof" in barbalat["evidence"]["details"]
    # 'completely distributed' is decided from the threshold's dependence on the topologies and the dwell
    dist = by_id["T1.distributed"]
    assert dist["origin"] == "paper" and "T1.consensus" in dist["depends_on"]
    if dist["verdict"] == "refuted":
        cex = dist["evidence"]["counterexample"]
        assert cex["consensus"]["radius at gamma"] < 1 < cex["no consensus"]["radius at gamma"]
        assert cex["consensus"]["topology"] != cex["no consensus"]["topology"] or (
            cex["consensus"]["dwell"] != cex["no consensus"]["dwell"])
        assert "T1.distributed" in of


def test_severity_is_the_rule_applied_to_the_registry_graph(data: dict[str, Any]) -> None:
    by_id = {e["id"]: e for e in data["ledger"]}
    for f in data["findings"]:
        flagged = [by_id[i] for i in f["obligations"]]
        has_conclusion = any(e["role"] == "conclusion" for e in flagged)
        assert (f["severity"] == "conclusion-false") == has_conclusion, f["id"]
        assert F.severity(data["ledger"], f["obligations"]) == f["severity"]
        # the root rests on no flagged claim; every member is explained by it along flagged claims
        assert not any(d in {i for g in data["findings"] for i in g["obligations"]}
                       for d in by_id[f["root"]]["depends_on"])
    assert "conclusion-false" in data["severity_rule"] and "proof-gap" in data["severity_rule"]


def test_one_verdict_line_per_theorem_and_corollary(data: dict[str, Any]) -> None:
    labels = registry().labels
    want = [t for t in labels if any(e["theorem"] == t and e["role"] == "conclusion" for e in data["ledger"])]
    assert [v["theorem"] for v in data["verdicts"]] == want and len(want) == 4
    by_id = {e["id"]: e for e in data["ledger"]}
    for v in data["verdicts"]:
        assert v["line"].startswith(labels[v["theorem"]] + " — ")
        concl = [by_id[c] for c in v["conclusions"]]
        if any(c["verdict"] in ("refuted", "inconclusive") for c in concl):
            assert v["verdict"] == "conclusion-false" and v["findings"]
        else:
            assert v["verdict"] != "conclusion-false"


def test_solver_provenance_wherever_a_solver_ran(data: dict[str, Any]) -> None:
    with_solver = [e for e in data["ledger"] if e["evidence"]["solver"]]
    assert with_solver
    for e in with_solver:
        assert {"name", "version", "status"} <= set(e["evidence"]["solver"]), e["id"]
    rows = [r for r in data["reproduction"]["rows"] if r.get("solver")]
    assert rows and all({"name", "version", "status"} <= set(r["solver"]) for r in rows)
    assert "clarabel" in data["reproduction"]["solvers"]["version"]
    prov = data["provenance"]["solvers"]
    assert any(s["source"] == "Section V reproduction" and s["version"] for s in prov)


def test_graphs_cover_every_theorem_readably(data: dict[str, Any], report_run: dict[str, Any]) -> None:
    """One graph per theorem, or one per part of its argument when a single graph would be wider
    than the report's text column (Theorem 1's is): every claim of a theorem is drawn in exactly
    one of its graphs, and no graph is wider than ``MAX_WIDTH`` (so labels keep 10-11 px)."""
    from xml.etree import ElementTree

    from gpc_verify.report import proofgraph

    by_id = {e["id"]: e for e in data["ledger"]}
    keys = list(dict.fromkeys(g["theorem"] for g in data["graphs"]))
    theorems = [t.key for t in registry().theorems if t.kind != "model"]   # the claims file's order
    assert {"theorem1", "corollary1", "theorem2", "corollary2"} <= set(theorems)
    assert keys == theorems
    assert len({g["id"] for g in data["graphs"]}) == len(data["graphs"])
    whole_t1 = proofgraph.theorem_graph(data["ledger"], "theorem1", "Theorem 1")
    assert whole_t1["width"] > proofgraph.MAX_WIDTH  # the case the split exists for
    assert len([g for g in data["graphs"] if g["theorem"] == "theorem1"]) >= 2
    for key in keys:
        own = [e["id"] for e in data["ledger"] if e["theorem"] == key]
        drawn = [i for g in data["graphs"] if g["theorem"] == key for i in g["own"]]
        assert sorted(drawn) == sorted(own)
    for g in data["graphs"]:
        assert g["width"] <= proofgraph.MAX_WIDTH, (g["id"], g["width"])
        assert set(g["own"]) <= set(g["nodes"])
        for a, b in g["edges"]:
            assert a in by_id[b]["depends_on"] or a in by_id[b]["repairs"]
        svg = str(htmlfilters.inline_svg(g["svg"]))  # no script, no external reference
        assert svg.count("<a href=\"#ob-") == len(g["nodes"]) and "used by" in svg
        for i in g["nodes"]:
            assert f">{html.escape(i)}</text>" in svg
        # the standalone file beside index.html: well-formed XML whose nodes link into the report
        path = report_run["out"] / g["file"]
        text = path.read_text(encoding="utf-8")
        root = ElementTree.fromstring(text)
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert text.count('<a href="index.html#ob-') == len(g["nodes"]) and 'href="#' not in text
        assert f'href="{g["file"]}"' in (report_run["html"]).read_text(encoding="utf-8")


def test_graphs_do_not_depend_on_where_objects_live_in_memory(data: dict[str, Any]) -> None:
    """The layout library keeps vertices and edges in sets; hashed by memory address, their order
    (and with it a graph's width, and whether a theorem's graph is split into parts) changed from
    run to run. Drawn again with other objects allocated in between, every graph is the same."""
    from gpc_verify.report import proofgraph

    labels = {t.key: t.label for t in registry().theorems}
    first = proofgraph.graphs(data["ledger"], labels)
    for n in (1, 997, 50_000):
        junk = [object() for _ in range(n)]  # moves the next allocations elsewhere
        again = proofgraph.graphs(data["ledger"], labels)
        assert [(g["id"], g["width"], g["svg"]) for g in again] == [(g["id"], g["width"], g["svg"]) for g in first]
        del junk


def test_figures_are_numbered_in_page_order(data: dict[str, Any], page: str) -> None:
    """Captions start "Figure N." in the order the page shows the figures, and the page refers to
    figures by number, never by their internal ids."""
    numbers = render.figure_numbers(data)
    order = re.findall(r'<figure[^>]*\bid="([^"]+)"', page)
    assert [numbers[i] for i in order] == list(range(1, len(order) + 1))
    captions = re.findall(r"<figcaption><b>(.*?)</b>", page)
    assert captions == [f"Figure {k}." for k in range(1, len(order) + 1)]
    for fig in [x for f in data["findings"] for x in f.get("figures", [])]:
        assert f"<b>{fig['id']}" not in page


def test_provenance_names_version_and_commit(data: dict[str, Any]) -> None:
    prov = data["provenance"]
    assert prov["install"] in ("editable", "installed", "source tree")
    if prov["install"] != "source tree":
        assert prov["package_version"] == data["meta"]["tool_version"] != "unknown"
    assert (prov["git_commit"] == "unknown") == (prov["git_dirty"] is None)
    assert prov["git_source"]


# --------------------------------------------------------------------------------------
# index.html
# --------------------------------------------------------------------------------------


def test_html_has_every_section_and_anchor(data: dict[str, Any], page: str) -> None:
    doc = parse_html(page)
    for sid in sections.section_ids():
        assert sid in doc.ids, f"section #{sid} missing"
    for e in data["ledger"]:
        assert htmlfilters.obligation_anchor(e["id"]) in doc.ids
    for f in data["findings"]:
        assert f["anchor"] in doc.ids
        for o in f["obligations"]:
            assert f'href="#{htmlfilters.obligation_anchor(o)}"' in page
    for fig in data["reproduction"]["figures"] + [x for s in data["specs"] for x in s["figures"]]:
        assert f"fig-{fig['id']}" in doc.ids
    for c in data["certificates"]:
        assert c["id"] in doc.ids
    summary = page[page.index('<section id="summary"'):page.index('<section id="findings"')]
    assert summary.count('class="verdict-line') == len(data["verdicts"])


def test_page_size_and_layout_limits(default_report: dict[str, Any], page: str) -> None:
    # ~3 KB per ledger entry and graph node: 600 KB held the 94 claims; the convergence steps, the Barbalat
    # repair, 'completely distributed' and the limits of the audit add ~26 KB
    assert default_report["html"].stat().st_size <= 640_000
    assert default_report["json"].stat().st_size <= 2_000_000
    # evidence is tables and short blocks: no raw JSON object in a table cell
    for cell in re.findall(r"<td[^>]*>(.*?)</td>", page, re.DOTALL):
        assert not re.search(r'\{\s*&#34;|\{\s*"', cell), cell[:200]
    for block in re.findall(r'<pre class="v">(.*?)</pre>', page, re.DOTALL):
        assert block.count("\n") < 12


def test_figures_name_the_papers_figures_and_the_reconstruction_once(data: dict[str, Any], page: str) -> None:
    captions = " ".join(f["caption"] for f in data["reproduction"]["figures"])
    for k in range(2, 8):
        assert f"Fig. {k}." in captions
    text = html.unescape(page)
    assert text.count(render.RECONSTRUCTION_NOTICE) == 1
    assert "reconstruction" not in " ".join(f["caption"] for f in data["reproduction"]["figures"][:6]).lower()


def test_statements_are_mathml(data: dict[str, Any], page: str) -> None:
    n_math = len(re.findall(r'<math xmlns="http://www.w3.org/1998/Math/MathML"', page))
    assert n_math >= len(data["ledger"])
    text = html.unescape(page)
    for e in data["ledger"]:
        assert e["statement_text"] in text


def test_no_external_requests(page: str) -> None:
    assert external_references(page) == []
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", page, re.IGNORECASE)


def test_external_reference_detector_is_not_blind() -> None:
    assert external_references('<img src="https://example.org/x.png">')
    assert external_references('<link rel="stylesheet" href="a.css">')
    assert external_references("<style>@import 'x.css';</style>")
    assert external_references('<svg><image xlink:href="http://x/y.png"/></svg>')
    assert external_references('<a href="#summary">x</a>') == []
    assert external_references('<a href="graph-theorem1-proof.svg">x</a>') == []
    assert external_references('<a href="../graph.svg">x</a>')
    assert external_references('<image href="graph.svg"/>')


def test_referee_section_and_markdown(data: dict[str, Any], page: str, tmp_path: Path) -> None:
    md = referee_markdown(data)  # its content is linted in test_referee.py
    heads = [line[3:] for line in md.splitlines() if line.startswith("## ")]
    assert heads == list(SECTIONS)
    major = [f for f in data["findings"] if f["severity"] in ("conclusion-false", "proof-gap")]
    assert md.index("## Major issues") < md.index(f"`{major[0]['reproduce']}`") < md.index("## Minor issues")
    assert md.count("\n| ") >= len(data["reproduction"]["rows"])
    ref = page[page.index('<section id="referee"'):page.index('<section id="ledger"')]
    for h in ("Summary verdict", "Major issues", "Minor issues", "Section V"):
        assert f"<h3>{h}</h3>" in ref


def test_referee_cli_from_a_report(report_run: dict[str, Any], tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.cli.main import main

    out = tmp_path / "referee.md"
    assert main(["referee", "--from", str(report_run["json"]), "--out", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("# Referee report on ") and all(f"## {s}" in text for s in SECTIONS)
    assert main(["referee", "--from", str(tmp_path / "missing.json")]) == 2
    err = capsys.readouterr().err
    assert "--from: " in err and "cannot read" in err and "missing.json: no such file" in err


def test_spec_files_written_next_to_the_report(data: dict[str, Any], report_run: dict[str, Any]) -> None:
    for f in data["spec_files"]:
        path = report_run["out"] / f["path"]
        assert path.read_text() == f["toml"]
        doc = tomllib.loads(f["toml"])
        assert doc["refutes"]
        assert any(str(path.resolve()) in c["command"] for c in data["commands"][f["obligation"]])
    bad = copy.deepcopy(data)
    bad["spec_files"] = [{"path": "../outside.toml", "toml": "x = 1\n", "obligation": "X"}]
    with pytest.raises(ValueError, match="outside"):
        render.render_spec_files(bad, report_run["out"])


def test_explain_an_obligation_and_a_finding(report_run: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.cli.main import main

    f = report_run["data"]["findings"][0]
    assert main(["explain", f["id"], "--from", str(report_run["json"])]) == 0
    out = capsys.readouterr().out
    assert f["id"] in out and f["severity"] in out and f["reproduce"] in out
    assert main(["explain", f["root"], "--from", str(report_run["json"])]) == 0
    assert f["root"] in capsys.readouterr().out
    assert main(["explain", "NO.such-claim", "--from", str(report_run["json"])]) == 2
    assert "NO.such-claim" in capsys.readouterr().err


# --------------------------------------------------------------------------------------
# validation and writing
# --------------------------------------------------------------------------------------


def test_schema_violation_raises_and_writes_nothing(data: dict[str, Any], tmp_path: Path) -> None:
    bad = copy.deepcopy(data)
    bad["ledger"][0]["verdict"] = "probably"
    with pytest.raises(jsonschema.ValidationError):
        render.render_report(bad, tmp_path)
    bad = copy.deepcopy(data)
    bad["findings"][0]["severity"] = "serious"
    with pytest.raises(jsonschema.ValidationError):
        render.render_report(bad, tmp_path)
    bad = copy.deepcopy(data)
    dropped = bad["findings"].pop()
    with pytest.raises(ValueError, match=re.escape(dropped["obligations"][0])):
        render.render_report(bad, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_failed_render_leaves_previous_report(data: dict[str, Any], tmp_path: Path) -> None:
    html_path, json_path = render.render_report(data, tmp_path)
    old_html, old_json = html_path.read_bytes(), json_path.read_bytes()
    bad = copy.deepcopy(data)
    bad["meta"]["seed"] = 8
    # a figure with a script passes the schema but makes the template raise midway
    bad["specs"][0]["figures"][-1]["svg"] = '<svg xmlns="http://www.w3.org/2000/svg"><script>x()</script></svg>'
    with pytest.raises(ValueError, match="script"):
        render.render_report(bad, tmp_path)
    assert html_path.read_bytes() == old_html and json_path.read_bytes() == old_json


def test_failed_replace_rolls_back(data: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    html_path, json_path = render.render_report(data, tmp_path)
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
        render.render_report(new, tmp_path)
    monkeypatch.setattr(os, "replace", real_replace)
    assert html_path.read_bytes() == old_html and json_path.read_bytes() == old_json


def test_written_files_have_the_usual_permissions(report_run: dict[str, Any]) -> None:
    umask = os.umask(0o022)
    os.umask(umask)
    for p in (report_run["html"], report_run["json"]):
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask


def test_user_specs_in_the_report(data: dict[str, Any], page: str) -> None:
    small, bad = data["specs"]
    assert small["simulation"] is not None and small["figures"] and small["checks"]
    assert any(c["name"] == "J_x(T) <= J*(T)" and c["passed"] for c in small["checks"])
    assert bad["design_error"] and "stabiliz" in bad["design_error"]
    assert bad["design_error"] in html.unescape(page)


def test_main_report_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    code = build.main_report(None, blocker / "report", "ci", 1)
    err = capsys.readouterr().err
    assert code == 1
    assert "cannot write the report" in err and "Traceback" not in err
    assert blocker.read_text() == "not a directory"


def test_main_report_bad_spec_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('title = "x"\n[agent]\nA = [[1, 2]]\nB = [[1]]\n')
    code = build.main_report([bad], tmp_path / "out", "ci", 1)
    err = capsys.readouterr().err
    assert code == 2
    assert "agent.A" in err and str(bad) in err and "Traceback" not in err
    assert not (tmp_path / "out" / "index.html").exists()


# --------------------------------------------------------------------------------------
# evidence display
# --------------------------------------------------------------------------------------


def test_evidence_rows_cut_long_lists_with_a_count() -> None:
    rows = dict(evidence_rows({"labels": [f"case {i}" for i in range(100)], "R": [[1.0, 2.5e-7], [3.0, 4.0]],
                               "nested": {"a": {"b": 1.23456789, "c": [1, 2, 3]}},
                               "parts": {"p1": {"verdict": "refuted", "summary": "found one", "cases": 3}}}))
    assert "more)" in rows["labels"] and "case 0" in rows["labels"] and "case 99" not in rows["labels"]
    assert rows["R"].count("\n") == 1 and "2.5e-07" in rows["R"]
    assert rows["nested › a › b"] == "1.2346"
    assert rows["parts › p1"].startswith("refuted: found one (3 cases")
    many = dict(evidence_rows({f"k{i}": i for i in range(40)}))
    assert len(many) == MAX_ROWS + 1 and f"{40 - MAX_ROWS} more rows" in many["…"]
    assert value_text("x" * 1000).endswith(f"({1000 - MAX_TEXT} more characters)")


def test_compact_toml_round_trips() -> None:
    doc = {"title": 'a "quoted" title', "refutes": ["consensus"], "notes": "two\nlines",
           "agent": {"A": [[1.0, -0.5], [1e-300, 2.0]], "B": [[0.1]]}, "topology": {"graphs": [[[1, 2]]], "dwell": 0.2}}
    text = compact_toml(doc)
    assert tomllib.loads(text) == doc
    assert "A = [[1.0, -0.5], [1e-300, 2.0]]" in text


def test_thinned_curves_keep_extremes_and_jumps() -> None:
    from gpc_verify.report.figures import thin

    t = np.linspace(0, 10, 20001)
    y = np.sin(7 * t) * np.exp(-t / 5)
    y[12345] = 5.0  # a spike
    tt, yy = thin(t, y, 400)
    assert len(tt) <= 400 and np.isclose(yy.max(), 5.0) and np.isclose(yy.min(), y.min())
    assert tt[0] == 0 and tt[-1] == 10 and np.all(np.diff(tt) >= 0)


# ------------------------------------------------------------------ filters

def test_mathml_is_sanitized() -> None:
    out = str(htmlfilters.mathml(r"\text{<script>alert(1)</script>} x"))
    assert "<script" not in out and "latex-fallback" in out
    assert "&lt;script&gt;" in out
    out = str(htmlfilters.mathml(r"x & y"))  # the converter emits a bare '&'
    assert out.startswith("<math") and "&amp;" in out
    out = str(htmlfilters.mathml(r"\left( x"))  # the converter raises
    assert "latex-fallback" in out and r"\left( x" in out
    out = str(htmlfilters.mathml(r"\foo{x} + 1"))  # unknown command: rendered, and flagged
    assert out.startswith("<math") and "unconverted" in out
    assert str(htmlfilters.mathml("")) == ""


def test_inline_svg_refuses_scripts_and_external_references() -> None:
    ok = htmlfilters.inline_svg('<?xml version="1.0"?>\n<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" '
                           '"http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">\n<svg xmlns="http://www.w3.org/2000/svg">'
                           '<metadata><a href="http://x">x</a></metadata><use xlink:href="#a"/></svg>')
    assert str(ok).startswith("<svg") and "metadata" not in str(ok)
    for bad in ('<svg><script>1</script></svg>', '<svg onload="x()"></svg>',
                '<svg><image href="https://example.org/a.png"/></svg>', "<div>not svg</div>"):
        with pytest.raises(ValueError):
            htmlfilters.inline_svg(bad)


def test_number_formatting() -> None:
    assert htmlfilters.fmt_num(None) == "—"
    assert htmlfilters.fmt_num(267.9357) == "267.936"
    assert htmlfilters.fmt_num(41478.0) == "41478"
    assert htmlfilters.fmt_num(1.2e-9) == "1.2e-09"
    assert htmlfilters.solver_label({"name": "cvxpy + CLARABEL", "status": "optimal"}) == "cvxpy + CLARABEL (optimal)"
    assert htmlfilters.fmt_num(True) == "yes"
    assert htmlfilters.is_matrix([[1.0, 2.0], [3.0, 4.0]]) and htmlfilters.is_matrix([1, 2])
    assert not htmlfilters.is_matrix([[1.0], [2.0, 3.0]]) and not htmlfilters.is_matrix(list(range(40)))
    assert str(htmlfilters.matrix_mathml([[1.0, 2.5e-7]])).count("<mtd>") == 2


def test_console_progress_sink() -> None:
    import io

    from rich.console import Console
    from rich.progress import Progress as RichBar

    buf = io.StringIO()
    with RichBar(console=Console(file=buf, force_terminal=True, width=100)) as bar:
        sink = build._RichSink(bar)
        sink.stage("ledger", 2)
        sink.step("M.a")
        sink.step("M.b")
        sink.stage("reproduction (Section V)", None)
        sink.close()
        assert [t.completed for t in bar.tasks] == [2, 1] and all(t.finished for t in bar.tasks)
    assert "ledger" in buf.getvalue()
    null = collect.NullProgress()
    null.stage("x", 1)
    null.step("y")
