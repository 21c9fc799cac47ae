"""Template filters of the HTML report: sanitized MathML and SVG, number and matrix formatting,
anchors and verdict classes.

Only what passes through :func:`mathml` (re-serialized through a whitelist of MathML elements and
attributes) and :func:`inline_svg` (no script, no event handler, no external reference) is
inserted into the page as markup; everything else is escaped by Jinja's autoescaping.
"""

from __future__ import annotations

import html
import json
import re
from functools import lru_cache
from typing import Any
from xml.etree import ElementTree as ET

from latex2mathml.converter import convert as latex_to_mathml
from markupsafe import Markup

from gpc_verify.report.evidence_view import short_num

_MATHML_NS = "http://www.w3.org/1998/Math/MathML"
_MATHML_TAGS = frozenset([
    "math", "mrow", "mi", "mn", "mo", "ms", "mtext", "mspace", "msub", "msup", "msubsup", "mfrac", "msqrt",
    "mroot", "mover", "munder", "munderover", "mtable", "mtr", "mtd", "mlabeledtr", "mstyle", "mpadded",
    "mphantom", "menclose", "merror", "mfenced", "semantics", "annotation", "mmultiscripts", "mprescripts",
    "none"
])
_MATHML_ATTRS = frozenset([
    "display", "mathvariant", "stretchy", "fence", "separator", "accent", "accentunder", "linethickness",
    "columnalign", "rowalign", "rowspacing", "columnspacing", "columnlines", "rowlines", "frame",
    "framespacing", "width", "height", "depth", "lspace", "rspace", "minsize", "maxsize", "movablelimits",
    "largeop", "symmetric", "form", "linebreak", "notation", "open", "close", "separators", "displaystyle",
    "scriptlevel", "encoding", "columnspan", "rowspan", "align", "equalrows", "equalcolumns", "voffset",
    "bevelled", "numalign", "denomalign", "mathcolor", "mathbackground", "mathsize"
])
_BARE_AMP = re.compile(r"&(?!#x?[0-9A-Fa-f]+;|[A-Za-z]+;)")


def _serialize_mathml(el: ET.Element, out: list[str]) -> None:
    tag = el.tag.split("}", 1)[-1]
    if tag not in _MATHML_TAGS:
        raise ValueError(f"unexpected element <{tag}> in MathML")
    attrs = ""
    for k, v in el.attrib.items():
        k = k.split("}", 1)[-1]
        if k not in _MATHML_ATTRS:
            raise ValueError(f"unexpected attribute {k!r} in MathML")
        attrs += f' {k}="{html.escape(v, quote=True)}"'
    if tag == "math":
        attrs = f' xmlns="{_MATHML_NS}"' + attrs
    out.append(f"<{tag}{attrs}>")
    if el.text:
        out.append(html.escape(el.text, quote=False))
    for child in el:
        _serialize_mathml(child, out)
        if child.tail:
            out.append(html.escape(child.tail, quote=False))
    out.append(f"</{tag}>")


@lru_cache(maxsize=4096)
def _mathml_cached(latex: str, display: str) -> tuple[str, str | None]:
    try:
        raw = latex_to_mathml(latex, display=display)
        root = ET.fromstring(_BARE_AMP.sub("&amp;", raw))
        parts: list[str] = []
        _serialize_mathml(root, parts)
    except Exception as exc:  # noqa: BLE001 - any converter failure degrades to the LaTeX source
        return "", f"{type(exc).__name__}: {exc}"
    leftover = sorted({t.text for t in root.iter() if t.text and t.text.startswith("\\")})
    return "".join(parts), ("unconverted commands: " + ", ".join(leftover)) if leftover else None


def mathml(latex: str | None, display: str = "block") -> Markup:
    """LaTeX to sanitized MathML markup.

    The converter's output is re-parsed and re-serialized through a whitelist of MathML elements and
    attributes, with all text escaped; when the LaTeX cannot be converted the escaped source is shown
    in a ``<code class="latex-fallback">`` instead (the plain-text statement is always shown too).
    """
    if not latex or not latex.strip():
        return Markup("")
    markup, problem = _mathml_cached(latex, display)
    if not markup:
        return Markup(
            f'<code class="latex-fallback" title="{html.escape(problem or "", quote=True)}">'
            f"{html.escape(latex)}</code>")
    if problem:
        markup += f'<span class="math-note">({html.escape(problem)})</span>'
    return Markup(markup)


_SVG_FORBIDDEN = re.compile(r"<\s*(script|foreignObject|iframe|object|embed)\b|\bon[a-z]+\s*=|javascript:",
                            re.IGNORECASE)
_SVG_EXTERNAL = re.compile(r"""(?:\bhref|\bsrc)\s*=\s*["'](?!#|data:)""", re.IGNORECASE)
_SVG_PROLOG = re.compile(r"^\s*(<\?xml[^>]*\?>\s*)?(<!DOCTYPE[^>]*>\s*)?", re.IGNORECASE | re.DOTALL)
_SVG_METADATA = re.compile(r"<metadata\b.*?</metadata>", re.IGNORECASE | re.DOTALL)


def inline_svg(svg: str) -> Markup:
    """An SVG document made fit to inline: prolog and metadata dropped; scripts, event handlers and
    references to anything outside the document refused.

    Raises
    ------
    ValueError
        The SVG contains a script, an event handler or an external reference (a bug upstream).
    """
    body = _SVG_METADATA.sub("", _SVG_PROLOG.sub("", svg, count=1))
    if not body.lstrip().startswith("<svg"):
        raise ValueError("figure is not an SVG document")
    if _SVG_FORBIDDEN.search(body):
        raise ValueError("figure SVG contains a script or an event handler")
    if _SVG_EXTERNAL.search(body):
        raise ValueError("figure SVG references an external resource")
    return Markup(body)


def fmt_num(value: Any, digits: int = 6) -> str:
    """Compact display of a scalar: ``%.{digits}g`` for floats, ``—`` for ``None`` (the evidence
    view's :func:`~gpc_verify.report.evidence_view.short_num` at the report's precision)."""
    return short_num(value, digits)


def solver_label(solver: dict[str, Any] | None) -> str:
    """``name (status)`` of a solver record, for the evidence table."""
    if not solver:
        return "—"
    name = solver.get("name", solver.get("solver", "solver"))
    status = solver.get("status")
    version = solver.get("version")
    inner = "; ".join(str(x) for x in (status, version) if x)
    return f"{name} ({inner})" if inner else str(name)


def is_matrix(value: Any, max_size: int = 12) -> bool:
    """A small non-empty list of equal-length lists of numbers, or a short list of numbers
    (at most ``max_size`` rows and columns): shown as a bracketed matrix."""
    if not isinstance(value, list) or not value or len(value) > max_size:
        return False
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return True
    return (all(isinstance(r, list) and 0 < len(r) <= max_size for r in value)
            and len({len(r) for r in value}) == 1
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for r in value for v in r))


def matrix_mathml(value: Any, digits: int = 4) -> Markup:
    """A numeric matrix (or row vector) as bracketed MathML."""
    rows = value if isinstance(value[0], list) else [value]
    latex = (r"\begin{bmatrix}" + r" \\ ".join(" & ".join(_latex_num(v, digits) for v in r) for r in rows)
             + r"\end{bmatrix}")
    return mathml(latex, display="inline")


def _latex_num(v: float, digits: int) -> str:
    s = f"{v:.{digits}g}"
    if "e" in s:
        m, e = s.split("e")
        return rf"{m}\times 10^{{{int(e)}}}"
    return s


_FLAT_LIST = re.compile(r"\[\s*([^\[\]{}]*?)\s*\]", re.DOTALL)


def to_json_text(value: Any, limit: int = 4000) -> str:
    """Pretty JSON with innermost lists on one line, cut at ``limit`` characters (the full value is
    in ``report.json``)."""
    text = json.dumps(value, indent=2, ensure_ascii=False)
    text = _FLAT_LIST.sub(lambda m: "[" + re.sub(r"\s*\n\s*", " ", m.group(1)) + "]", text)
    if len(text) > limit:
        text = text[:limit] + "\n… (truncated; the full value is in report.json)"
    return text


def compact(value: Any, limit: int = 160) -> str:
    """One-line display of a detail value."""
    if isinstance(value, (str, int, float, bool)) or value is None:
        text = fmt_num(value) if not isinstance(value, str) else value
    else:
        text = json.dumps(value, separators=(",", ":"), ensure_ascii=False)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def is_scalar(value: Any) -> bool:
    return value is None or isinstance(value, (str, int, float, bool))


def is_flat_mapping(value: Any) -> bool:
    """A small dict of scalars (shown inline as ``k = v · ...``)."""
    return isinstance(value, dict) and 0 < len(value) <= 8 and all(is_scalar(v) for v in value.values())


def is_records(value: Any) -> bool:
    """A list of dicts (shown as a table with one row per dict and one column per scalar key)."""
    return isinstance(value, list) and 0 < len(value) <= 500 and all(isinstance(v, dict) for v in value)


def record_columns(records: list[dict[str, Any]]) -> list[str]:
    """Keys whose values are scalars in every record, in first-seen order."""
    cols: list[str] = []
    for r in records:
        for k in r:
            if k not in cols:
                cols.append(k)
    return [k for k in cols if all(is_scalar(r.get(k)) for r in records)]


def inline_kv(value: dict[str, Any]) -> str:
    return " · ".join(f"{k} = {v if isinstance(v, str) else fmt_num(v)}" for k, v in value.items())


def obligation_anchor(ob_id: str) -> str:
    """HTML ``id`` of an obligation's entry (letters, digits, ``-`` and ``_`` only)."""
    return "ob-" + re.sub(r"[^A-Za-z0-9_-]", "-", ob_id)


def _unique_id(base: str, used: set[str]) -> str:
    base = re.sub(r"[^A-Za-z0-9_-]", "-", base)
    if not base[:1].isalpha():
        base = "x" + base
    cand, i = base, 2
    while cand in used:
        cand, i = f"{base}-{i}", i + 1
    used.add(cand)
    return cand


VERDICT_MARKS = {"proved": "✔", "holds": "✓", "refuted": "✗", "inconclusive": "?",
                 "reproduced": "✔", "consistent": "≈", "not reproducible": "?", "contradicted": "✗",
                 "no design": "✗", "check failed": "✗", "not attempted": "?"}


def verdict_class(verdict: str) -> str:
    return "v-" + re.sub(r"[^a-z]+", "-", str(verdict).lower()).strip("-")
