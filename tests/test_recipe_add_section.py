"""The documented recipe "add a report section" (docs/ARCHITECTURE.md), followed in a fixture.

A toy section is added the way a contributor adds one: a template partial (here in a temporary
folder) and one row of the section table :data:`gpc_verify.report.sections.SECTIONS`, with the key
of ``report.json`` it fills, the function that computes it and its JSON Schema. No module of the
package is edited; the section must then appear in ``index.html`` (in the navigation bar and in
page order) and in ``report.json``, which the strict reader accepts against the extended schema.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from gpc_verify.core.errors import SpecError
from gpc_verify.report import assemble, render, sections

TOY_TEMPLATE = """<section id="toy">
<h2>Toy section</h2>
<p class="toy">{{ d.toy.claims }} claims checked; theorems: {{ d.toy.theorems|join(", ") }}.</p>
</section>
"""

TOY_SCHEMA = {"type": "object", "required": ["claims", "theorems"], "additionalProperties": False,
              "properties": {"claims": {"type": "integer", "minimum": 0},
                             "theorems": {"type": "array", "items": {"$ref": "#/$defs/theorem"}}}}

EMPTY_REPRODUCTION = {"rows": [], "reconstruction": "none", "distribution": {"runs": 0}, "conclusions": [],
                      "figures": []}


def _toy_value(data: dict[str, Any]) -> dict[str, Any]:
    return {"claims": len(data["ledger"]), "theorems": [t for t in data["summary"]["counts"] if t != "total"]}


@pytest.fixture
def toy_section(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> sections.Section:
    """Steps 1 and 2 of the recipe: the partial, and the row before "provenance"."""
    folder = tmp_path / "templates"
    (folder / "sections").mkdir(parents=True)
    (folder / "sections" / "toy.html.j2").write_text(TOY_TEMPLATE, encoding="utf-8")
    toy = sections.Section("toy", "Toy", "sections/toy.html.j2", key="toy", build=_toy_value, schema=TOY_SCHEMA,
                           template_dir=folder)
    table = list(sections.SECTIONS)
    table.insert(sections.section_ids().index("provenance"), toy)
    monkeypatch.setattr(sections, "SECTIONS", table)
    return toy


def _report(out: Path) -> tuple[dict[str, Any], str, Path]:
    data = assemble.assemble_report_data([], EMPTY_REPRODUCTION, [], [], profile="ci", seed=1, run_seconds=0.0)
    html_path, json_path = render.render_report(data, out)
    return data, html_path.read_text(encoding="utf-8"), json_path


def test_a_toy_section_appears_in_the_page_and_in_the_json(toy_section: sections.Section, tmp_path: Path) -> None:
    data, page, json_path = _report(tmp_path / "out")
    assert data["toy"] == _toy_value(data) and data["toy"]["theorems"]
    ids = sections.section_ids()
    assert ids[-2:] == ("toy", "provenance")
    # in page order, each section once, and the navigation bar links every one in the same order
    assert re.findall(r'<section id="([^"]+)"', page) == list(ids)
    nav = page[page.index('<nav class="sections"'):page.index("</nav>")]
    assert re.findall(r'<a href="#([^"]+)">', nav) == list(ids)
    assert '<a href="#toy">Toy</a>' in nav
    assert f'{data["toy"]["claims"]} claims checked; theorems: {", ".join(data["toy"]["theorems"])}.' in page
    # report.json carries the value and reads back strictly, against the schema the row extended
    written = json.loads(json_path.read_text(encoding="utf-8"))
    assert written["toy"] == data["toy"]
    assert "toy" in assemble.load_schema()["required"]
    assert assemble.read_report_json(json_path)["toy"] == data["toy"]


def test_the_toy_sections_schema_is_enforced(toy_section: sections.Section, tmp_path: Path) -> None:
    data, _, json_path = _report(tmp_path / "out")
    bad = {**data, "toy": {**data["toy"], "theorems": ["no such theorem"]}}
    with pytest.raises(jsonschema.ValidationError):
        assemble.validate_report_data(bad)
    missing = {k: v for k, v in data.items() if k != "toy"}
    json_path.write_text(json.dumps(missing), encoding="utf-8")
    with pytest.raises(SpecError, match=r"is not a report.json of this suite: \(top level\): 'toy' is a required"):
        assemble.read_report_json(json_path)


def test_without_the_row_the_page_has_the_stored_sections_only(tmp_path: Path) -> None:
    data, page, _ = _report(tmp_path / "out")
    assert "toy" not in data and "toy" not in assemble.load_schema()["properties"]
    assert re.findall(r'<section id="([^"]+)"', page) == list(sections.section_ids())
    assert sections.section_ids()[0] == "summary" and sections.section_ids()[-1] == "provenance"


def test_a_row_with_data_needs_its_build_and_its_schema() -> None:
    with pytest.raises(ValueError, match="key, build and schema go together"):
        sections.Section("toy", "Toy", "sections/toy.html.j2", key="toy", build=_toy_value)
