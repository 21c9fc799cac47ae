"""Rendering the referee report: its blocks of inline spans, as Markdown or as a LaTeX document.

:func:`referee_blocks` lays out the content of :func:`gpc_verify.report.referee.referee_data`
(summary, major and minor issues, Section V, the appendix) as :class:`Block` s of :data:`Span` s;
:func:`render_markdown` and :func:`render_latex` write them (the LaTeX compiles on its own);
:func:`write_whole` writes a file whole or not at all and :func:`cli_referee` is
``gpc-verify referee [--out FILE] [--from REPORT_JSON] [--format md|tex]``.
"""

from __future__ import annotations

import contextlib
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gpc_verify.report.referee import (
    APPENDIX,
    FORMATS,
    SECTIONS,
    ReadJson,
    ReportUnreadable,
    RunReport,
    obtain_report,
    referee_data,
)
from gpc_verify.report.referee_text import _cap, _lower, is_matrix, num

# --------------------------------------------------------------------------------------
# the document: blocks of inline spans, rendered to Markdown or LaTeX
# --------------------------------------------------------------------------------------

Span = tuple[str, str]
"""``("t", text)`` prose, ``("m", latex)`` inline math, ``("c", code)``, ``("b", bold)``, ``("i", italic)``."""


def spans_of(text: str) -> list[Span]:
    """Prose with ``$...$`` math (the quotes' format) as spans."""
    out: list[Span] = []
    for k, part in enumerate(re.split(r"(?<!\\)\$", text)):
        if part:
            out.append(("m" if k % 2 else "t", part))
    return out


@dataclass
class Block:
    kind: str  # h1 h2 h3 p quote display ul table
    spans: list[Span] = field(default_factory=list)
    items: list[list[Span]] = field(default_factory=list)
    header: list[str] = field(default_factory=list)
    rows: list[list[list[Span]]] = field(default_factory=list)
    latex: str = ""


def T(s: str) -> Span:
    return ("t", s)


def B(s: str) -> Span:
    return ("b", s)


def C(s: str) -> Span:
    return ("c", s)


# --------------------------------------------------------------------------------------
# blocks
# --------------------------------------------------------------------------------------


def _issue_blocks(k: int, i: dict[str, Any]) -> list[Block]:
    verdict = "Undecided" if i["undecided"] else "Refuted"
    out = [Block("h3", [T(f"{k}. {verdict}: {_lower(i['title'])}")])]
    out.append(Block("p", [B("The claim."), T(f" {_cap(i['where'])}" + (": the paper states" if i["quote"] else
                                                                           ": the manuscript asserts that"))]))
    out.append(Block("quote", spans_of(i["quote"]) if i["quote"] else [T(_lower(i["title"]))]))
    label = "Why it cannot be decided." if i["undecided"] else "Why it fails."
    out.append(Block("p", [B(label), T(" " + i["why"])]))
    if i["formula"]:
        out.append(Block("display", latex=i["formula"]))
    if i["falls"] or i["also"]:
        bits = []
        if i["falls"]:
            bits.append(f"With it fall the conclusions of {i['falls']}.")
        if i["also"]:
            bits.append(f"The same failure carries over to {i['also']}.")
        out.append(Block("p", [B("Consequences."), T(" " + " ".join(bits))]))
    ce_label = "What the computation shows (no counterexample: the claim is undecided)." if i["undecided"] \
        else "Counterexample."
    items: list[list[Span]] = []
    for n in i["numbers"]:
        head = _cap(n["of"]) + (f", {n['verdict']}" if n["verdict"] else "") + ": "
        body = []
        if n["system"]:
            body.append(f"system {n['system']}")
        body += n["values"]
        items.append([T(head + "; ".join(body) + ".")])
    if items:
        out.append(Block("p", [B(ce_label)]))
        out.append(Block("ul", items=items))
    shown = [r for r in i["repairs"] if not r.get("hidden")]
    if shown:
        out.append(Block("p", [B("What is true instead"), T(" (the referee's suggestion; each statement below is "
                                                              "proved or checked numerically by the suite):")]))
        out.append(Block("ul", items=[[T(r["text"] + (" (checked numerically)" if r["verdict"] == "holds" else
                                                      " (proved)"))] for r in shown]))
    if i["reproduce"]:
        sp: list[Span] = [B("Reproduce"), T(" (from any directory): "), C(i["reproduce"])]
        if i.get("expect"):
            sp += [T(", which prints "), C(i["expect"])]
        sp.append(T("."))
        out.append(Block("p", sp))
    return out


def _cell(s: str) -> list[Span]:
    return [T(s)]


def referee_blocks(r: dict[str, Any]) -> list[Block]:
    """The report as a list of blocks (headings, paragraphs, quotes, lists, tables)."""
    out = [Block("h1", [T(f"Referee report on {r['paper']}")])]
    out += [Block("h2", [T(SECTIONS[0])]),
            Block("p", spans_of(r["summary"][0]) + [T(" " + " ".join(r["summary"][1:]))])]
    for title, issues in ((SECTIONS[1], r["major"]), (SECTIONS[2], r["minor"])):
        out.append(Block("h2", [T(title)]))
        if not issues:
            out.append(Block("p", [T("None.")]))
        for k, i in enumerate(issues, 1):
            out += _issue_blocks(k, i)
    out.append(Block("h2", [T(SECTIONS[3])]))
    out.append(Block("p", [T("Each number and statement of Section V against the suite's recomputation. Published "
                             "values are shown as printed; recomputed ones with four significant digits. Verdicts: "
                             "reproduced (equal to the printed digits), consistent (not unique, but a certificate "
                             "yields it), not reproducible (depends on what the paper does not give), contradicted.")]))
    out.append(Block("table", header=["example", "quantity", "verdict", "published", "recomputed", "note"],
                     rows=[[_cell(row["example"]), _cell(row["quantity"]),
                            _cell(row["verdict"] + (" (a different design)" if row["differs"] and
                                                    row["verdict"] == "consistent" else "")),
                            _cell(row["published"]), _cell(row["recomputed"]), _cell(row["note"])]
                           for row in r["section_v"]]))
    out.append(Block("h2", [T(APPENDIX)]))
    out.append(Block("p", [T("The suite's identifier of every claim behind the issues above, where it sits in the "
                             "paper, its verdict and the command that re-decides it (from any directory).")]))
    out.append(Block("table", header=["identifier", "in the paper", "verdict", "issue", "command"],
                     rows=[[[C(a["id"])], _cell(a["where"]), _cell(a["verdict"]),
                            _cell(f"{a['issue']} ({a['finding']})"), [C(a["command"])] if a["command"] else _cell("")]
                           for a in r["appendix"]]))
    m = r["made"]
    c = m["counts"]
    out.append(Block("p", [T(f"Made by gpc_verify {m['tool_version']} (commit {str(m['commit'])[:12]}), profile "),
                           C(str(m["profile"])), T(", seed "), C(str(m["seed"])),
                           T(f", {m['generated']}: {c['proved']} claims proved, {c['holds']} hold numerically, "
                             f"{c['refuted']} refuted, {c['inconclusive']} inconclusive.")]))
    if r.get("severity_rule"):
        out.append(Block("p", [T("How findings and severities are computed: " + r["severity_rule"])]))
    return out


# --------------------------------------------------------------------------------------
# Markdown
# --------------------------------------------------------------------------------------


def _md_text(s: str) -> str:
    """Prose for Markdown: escape only what would start emphasis, strike-through, code, math or a tag
    (``J*`` and ``x~_i`` stay as typed; ``2*t`` and ``~x`` are escaped)."""
    s = s.replace("\\", "\\\\").replace("`", "\\`").replace("$", "\\$")
    s = re.sub(r"(?:(?<=^)|(?<=[\s(\[{]))([*~_])(?=[A-Za-z0-9])", r"\\\1", s)
    s = re.sub(r"(?<=[A-Za-z0-9])\*(?=[A-Za-z0-9])", r"\\*", s)
    return re.sub(r"<(?=[A-Za-z/!?])", r"\\<", s)


def _md_spans(spans: Iterable[Span], cell: bool = False) -> str:
    out = []
    for kind, s in spans:
        if kind == "t":
            out.append(_md_text(s))
        elif kind == "b":
            out.append(f"**{_md_text(s)}**")
        elif kind == "i":
            out.append(f"*{_md_text(s)}*")
        elif kind == "m":
            out.append(f"${s}$")
        elif kind == "c":
            out.append(f"`{s}`")
    text = "".join(out)
    return text.replace("|", "\\|") if cell else text


def render_markdown(blocks: Sequence[Block]) -> str:
    """The blocks as Markdown (GitHub flavour: ``$...$`` math, pipe tables)."""
    lines: list[str] = []
    for b in blocks:
        if b.kind in ("h1", "h2", "h3"):
            lines += ["#" * int(b.kind[1]) + " " + _md_spans(b.spans), ""]
        elif b.kind == "p":
            lines += [_md_spans(b.spans), ""]
        elif b.kind == "quote":
            lines += ["> " + _md_spans(b.spans), ""]
        elif b.kind == "display":
            lines += ["$$", b.latex, "$$", ""]
        elif b.kind == "ul":
            lines += [f"- {_md_spans(it)}" for it in b.items] + [""]
        elif b.kind == "table":
            lines.append("| " + " | ".join(b.header) + " |")
            lines.append("|" + "---|" * len(b.header))
            lines += ["| " + " | ".join(_md_spans(c, cell=True) for c in row) + " |" for row in b.rows]
            lines.append("")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------
# LaTeX
# --------------------------------------------------------------------------------------

_TEX_ESC = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{",
            "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "<": r"\textless{}",
            ">": r"\textgreater{}", "|": r"\textbar{}"}
_UNICODE = {"—": "---", "–": "--", "…": "...", "’": "'", "‘": "`", "“": "``", "”": "''", "≤": "<=", "≥": ">=",
            "×": "x", "→": "->", "≠": "!=", "≈": "~", "−": "-", "·": "*", "∞": "oo", "λ": "lambda",
            "γ": "gamma", "ε": "eps", "μ": "mu", "σ": "sigma", "ζ": "zeta", " ": " "}
TEX_PREAMBLE = r"""\documentclass[11pt]{article}
\usepackage[T1]{fontenc}
\usepackage{amsmath,amssymb}
\usepackage[margin=2.5cm]{geometry}
\newcommand{\cmd}[1]{\texttt{#1}}
\sloppy
"""
"""The document's preamble: only standard LaTeX and the amsmath, amssymb and geometry packages; the
one macro of the document, ``\\cmd``, typesets a command."""


def _tex_text(s: str) -> str:
    s = "".join(_UNICODE.get(ch, ch) for ch in s)
    s = "".join(ch if ord(ch) < 128 else "?" for ch in s)
    return "".join(_TEX_ESC.get(ch, ch) for ch in s)


def _tex_code(s: str) -> str:
    return r"\cmd{" + _tex_text(s).replace("/", r"/\allowbreak{}").replace("-", r"-\allowbreak{}") + "}"


def _tex_spans(spans: Iterable[Span]) -> str:
    out = []
    for kind, s in spans:
        if kind == "t":
            out.append(_tex_text(s))
        elif kind == "b":
            out.append(r"\textbf{" + _tex_text(s) + "}")
        elif kind == "i":
            out.append(r"\emph{" + _tex_text(s) + "}")
        elif kind == "m":
            out.append("$" + s + "$")
        elif kind == "c":
            out.append(_tex_code(s))
    return "".join(out)


def _tex_matrix(v: Any, digits: int) -> str | None:
    if not is_matrix(v) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for r in v for x in r):
        return None
    body = r" \\ ".join(" & ".join(num(x, digits) for x in row) for row in v)
    return r"$\begin{bmatrix}" + body + r"\end{bmatrix}$"


def render_latex(blocks: Sequence[Block], r: dict[str, Any]) -> str:
    """The blocks as a complete LaTeX document (:data:`TEX_PREAMBLE`); tables become description
    lists and Section V's matrices ``bmatrix`` environments."""
    title = _tex_text(f"Referee report on {r['paper']}")
    lines = [TEX_PREAMBLE, r"\title{" + title + "}", r"\date{" + _tex_text(str(r["made"]["generated"])) + "}",
             r"\author{}", r"\begin{document}", r"\maketitle", ""]
    for b in blocks:
        if b.kind == "h1":
            continue
        if b.kind == "h2":
            name = _tex_spans(b.spans)
            lines += [(r"\appendix" + "\n" if name == _tex_text(APPENDIX) else "") + r"\section*{" + name + "}", ""]
        elif b.kind == "h3":
            lines += [r"\subsection*{" + _tex_spans(b.spans) + "}", ""]
        elif b.kind == "p":
            lines += [_tex_spans(b.spans), ""]
        elif b.kind == "quote":
            lines += [r"\begin{quote}", _tex_spans(b.spans), r"\end{quote}", ""]
        elif b.kind == "display":
            lines += [r"\[", b.latex, r"\]", ""]
        elif b.kind == "ul":
            lines += [r"\begin{itemize}"] + [r"\item " + _tex_spans(it) for it in b.items] + [r"\end{itemize}", ""]
        elif b.kind == "table":
            lines += _tex_table(b, r)
    lines += [r"\end{document}", ""]
    return "\n".join(lines)


def _tex_table(b: Block, r: dict[str, Any]) -> list[str]:
    """A table as a description list (long cells and matrices do not fit a tabular on a page)."""
    out = [r"\begin{description}"]
    section_v = b.header[0] == "example"
    for k, row in enumerate(b.rows):
        if section_v:
            src = r["section_v"][k]
            pub = _tex_matrix(src["published_raw"], 10) or _tex_spans(row[3])
            rec = _tex_matrix(src["recomputed_raw"], 4) or _tex_spans(row[4])
            out.append(r"\item[" + _tex_spans(row[0]) + ", " + _tex_spans(row[1]) + "] " + _tex_spans(row[2])
                       + r". Published: " + pub + r"; recomputed: " + rec + ". " + _tex_spans(row[5]))
        else:
            out.append(r"\item[" + _tex_spans(row[0]) + "] " + _tex_spans(row[1]) + "; " + _tex_spans(row[2])
                       + "; " + _tex_spans(row[3]) + (". " + _tex_spans(row[4]) if row[4] and row[4][0][1] else ""))
    out += [r"\end{description}", ""]
    return out


# --------------------------------------------------------------------------------------
# entry points
# --------------------------------------------------------------------------------------


def referee_markdown(data: dict[str, Any]) -> str:
    """The referee report as Markdown (sections :data:`SECTIONS`), from a report's data."""
    r = referee_data(data)
    return render_markdown(referee_blocks(r))


def referee_latex(data: dict[str, Any]) -> str:
    """The referee report as a complete LaTeX document (``\\documentclass{article}``), from a report's data."""
    r = referee_data(data)
    return render_latex(referee_blocks(r), r)


def write_whole(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (a temporary file in the same folder, then
    :func:`os.replace`)."""
    import os
    import tempfile

    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        umask = os.umask(0o022)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def cli_referee(out: Path | None, report_json: Path | None, profile: str, seed: int, fmt: str = "md",
                force: bool = False, *, run: RunReport, read: ReadJson) -> int:
    """``gpc-verify referee [--out FILE [--force]] [--from REPORT_JSON] [--format md|tex]``.

    ``run`` and ``read`` are those of :func:`obtain_report` (the CLI passes the report's).

    Without ``--from``, ``reports/report.json`` is reused when it was made by this version with the
    same profile and seed (:func:`reuse_problem`); otherwise the ledger runs (stderr says which).

    Returns
    -------
    int
        0 when written; 2 when the report.json given cannot be read (missing, not a report.json of
        this suite: the message names the entry) or ``out`` exists without ``force``; 1 when the
        output cannot be written (checked before the run; written whole or not at all).
    """
    if fmt not in FORMATS:
        from gpc_verify.core.errors import SpecError

        raise SpecError("--format", f"must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if out is not None:   # before any work: a new file (or --force) in a writable directory
        from gpc_verify.core.outputs import check_destination

        check_destination(out, "--out", force=force)
    out_dir = Path(out).resolve().parent if out is not None else None
    try:
        data = obtain_report(report_json, profile, seed, out_dir=out_dir, run=run, read=read)
    except ReportUnreadable as exc:   # bad input: the message names --from and the entry
        print(f"gpc-verify referee: error: {exc}", file=sys.stderr)
        return 2
    try:
        text = referee_latex(data) if fmt == "tex" else referee_markdown(data)
    except (KeyError, TypeError, ValueError) as exc:
        print(f"gpc-verify referee: error: the report data is incomplete ({type(exc).__name__}: {exc})",
              file=sys.stderr)
        return 1
    if out is None:
        sys.stdout.write(text)
        return 0
    from gpc_verify.core.outputs import write_atomic

    write_atomic(out, text, "--out", force=force)   # whole or not at all; OutputError is exit 1
    print(f"referee report written: {out}")
    return 0
