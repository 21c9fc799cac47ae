"""The table of the HTML report's sections: the one place that lists them, in page order.

Each :class:`Section` names its ``id`` (the HTML anchor, also in the navigation bar), its label in
the navigation bar and its template (a Jinja partial under ``templates/sections/``). A section
that brings data of its own also names the key of ``report.json`` it fills, the function that
computes that value from the assembled report data, and the JSON Schema of the value: the
assembly (:func:`gpc_verify.report.assemble.assemble_report_data`), the schema
(:func:`gpc_verify.report.assemble.load_schema`) and the page
(:func:`gpc_verify.report.render.render_html`) all read this table. The sections of the audit of
Xi et al. (verdicts of Theorems 1-2 and Corollaries 1-2, findings, the Section V reproduction...)
take their data from the assembly itself and the stored schema; their rows only place them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Section:
    """One top-level section of ``index.html``.

    Attributes
    ----------
    id : str
        The section's HTML ``id`` (``<section id="...">`` in its template) and navigation anchor.
    nav : str
        Its link text in the navigation bar.
    template : str
        Its Jinja partial, relative to the report's ``templates/`` folder or to ``template_dir``.
    key : str or None
        The top-level key of ``report.json`` this section adds, or ``None`` when it shows data the
        assembly already makes.
    build : callable or None
        ``build(data) -> value`` of ``key``, called on the assembled report data (every other key
        present); the value must be plain JSON.
    schema : dict or None
        JSON Schema (draft 2020-12) of the value of ``key``; it may refer to the report schema's
        ``#/$defs/...``.
    template_dir : Path or None
        A folder searched for ``template`` besides the report's own ``templates/``.
    """

    id: str
    nav: str
    template: str
    key: str | None = None
    build: Callable[[dict[str, Any]], Any] | None = None
    schema: dict[str, Any] | None = None
    template_dir: Path | None = None

    def __post_init__(self) -> None:
        if (self.key is None) != (self.build is None) or (self.key is None) != (self.schema is None):
            raise ValueError(f"section {self.id!r}: key, build and schema go together (all or none)")


SECTIONS: list[Section] = [
    Section("summary", "Verdict", "sections/summary.html.j2"),
    Section("findings", "Findings", "sections/findings.html.j2"),
    Section("limits", "Limits", "sections/limits.html.j2"),
    Section("graphs", "Proof graphs", "sections/graphs.html.j2"),
    Section("referee", "Referee report", "sections/referee.html.j2"),
    Section("ledger", "Ledger", "sections/ledger.html.j2"),
    Section("reproduction", "Section V", "sections/reproduction.html.j2"),
    Section("specs", "Your systems", "sections/specs.html.j2"),
    Section("certificates", "Certificates", "sections/certificates.html.j2"),
    Section("provenance", "Provenance", "sections/provenance.html.j2"),
]
"""Every top-level section of ``index.html``, in page order: the extension point for a new one
(docs/ARCHITECTURE.md, "Add a report section")."""


def page_sections() -> list[Section]:
    """The sections of the page, in order (the table as it is now: read at every render)."""
    return list(SECTIONS)


def section_ids() -> tuple[str, ...]:
    """The ``id`` of every top-level section of ``index.html``, in page order (the tests look for each)."""
    return tuple(s.id for s in SECTIONS)


def data_sections() -> list[Section]:
    """The sections that add a key of their own to ``report.json``."""
    return [s for s in SECTIONS if s.key is not None]


def template_dirs() -> list[Path]:
    """The extra template folders the sections name, in table order, without repeats."""
    return list(dict.fromkeys(s.template_dir for s in SECTIONS if s.template_dir is not None))
