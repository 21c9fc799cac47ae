"""The referee report: what a reviewer sends to the editor, built from a report's data.

``gpc-verify referee [--out FILE] [--from REPORT_JSON] [--format md|tex]`` writes it as Markdown or
as a LaTeX document that compiles on its own; the HTML report shows the same content as its
``#referee`` section (both come from :func:`referee_data`).

Sections (:data:`SECTIONS`): a summary (what the paper claims, what holds, what does not, in five
sentences), the major issues (findings of severity ``conclusion-false`` or ``proof-gap``), the
minor issues (``wrong-remark``, ``slip``), Section V (the published numbers against the recomputed
ones) and an appendix that maps the suite's identifiers to the paper's equations and to the
commands that reproduce each verdict. Every issue gives the claim in the paper's words with its
equation or remark number, why it fails, the counterexample in numbers, what is true instead (the
suite's repairs that are proved or hold, offered as the referee's suggestion) and the command.

Only the paper's claims are issues: a finding whose flagged claims are all of origin ``suite``
(the suite's own checks and repairs) is left out. The suite's identifiers appear only in the
appendix and inside commands; the prose never truncates a statement.

The paper's own words come from ``proofs/<key>/quotes.toml``, next to the paper's claims file (claim id, or
a phrase of the claim's location, to the sentence of the paper); a claim without a quote is cited by its statement.
"""

from __future__ import annotations

import contextlib
import json
import re
import sys
import tomllib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

MAJOR = ("conclusion-false", "proof-gap")
MINOR = ("wrong-remark", "slip")
SECTIONS = ("Summary", "Major issues", "Minor issues", "Section V", "Appendix: identifiers, equations and commands")
"""Headings of the report, in order."""
APPENDIX = SECTIONS[-1]
FORMATS = ("md", "tex")
DEFAULT_REPORT = Path("reports") / "report.json"
"""Where ``gpc-verify report`` writes by default; ``referee`` reuses it when it matches the run."""

FLAGGED = ("refuted", "inconclusive")
SURVIVES = ("proved", "holds")
MAX_REPAIRS = 3
"""Repairs stated per issue (the strongest first); the appendix lists every one."""


# --------------------------------------------------------------------------------------
# reusing a report's run
# --------------------------------------------------------------------------------------


def current_version() -> tuple[str, str]:
    """``(package version, git commit)`` of the running suite (``"unknown"`` when not known)."""
    from gpc_verify.report.provenance import _version, git_state

    return _version("gpc-verify") or "unknown", git_state()[0]


def schema_version() -> Any:
    """The report schema version this suite writes (the ``const`` of ``schemas/report.schema.json``;
    read from the schema, so that checking a report.json does not import the report's machinery)."""
    from importlib import resources

    schema_file = resources.files("gpc_verify") / "report" / "schemas" / "report.schema.json"
    schema = json.loads(schema_file.read_text(encoding="utf-8"))
    return schema["properties"]["schema_version"]["const"]


def reuse_problem(data: dict[str, Any], profile: str, seed: int,
                  version: tuple[str, str] | None = None) -> str | None:
    """Why ``data`` (a ``report.json``) cannot stand for a run of this suite with ``profile`` and
    ``seed``, or ``None`` when it can.

    A report is reused when it was made by the same package version (and, when both are known,
    the same git commit: the verdicts are the code's), with the same ledger profile and seed, and
    has the current report schema.
    """
    meta = data.get("meta") if isinstance(data, dict) else None
    if not isinstance(meta, dict):
        return "it has no meta section"
    schema = schema_version()
    if data.get("schema_version") != schema:
        return f"its schema version is {data.get('schema_version')!r}, this suite writes {schema!r}"
    tool, commit = version or current_version()
    if meta.get("tool_version") != tool:
        return f"it was made by gpc_verify {meta.get('tool_version')}, this is {tool}"
    theirs = (data.get("provenance") or {}).get("git_commit") or "unknown"
    if "unknown" not in (theirs, commit) and theirs != commit:
        return f"it was made at commit {str(theirs)[:12]}, this checkout is at {commit[:12]}"
    if meta.get("profile") != profile:
        return f"it was made with profile {meta.get('profile')!r}, not {profile!r}"
    if meta.get("seed") != seed:
        return f"it was made with seed {meta.get('seed')}, not {seed}"
    return None


class _Lines:
    """Progress of a new run as plain lines on a stream (when it is not a terminal)."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self._stage = ""
        self._total: int | None = None
        self._done = 0

    def stage(self, name: str, total: int | None = None) -> None:
        self._stage, self._total, self._done = name, total, 0
        print(f"referee: {name}" + (f" ({total} items)" if total else ""), file=self._stream, flush=True)

    def step(self, item: str) -> None:
        self._done += 1
        of = f"/{self._total}" if self._total else ""
        print(f"referee: {self._stage} {self._done}{of}: {item}", file=self._stream, flush=True)


class ReportUnreadable(Exception):
    """The report.json named by ``--from`` cannot be read (the message says why)."""


ReadJson = Callable[[Path, str], dict[str, Any]]
"""``read(path, field) -> data``: a report.json read strictly (:func:`gpc_verify.report.html.read_report_json`),
raising :class:`gpc_verify.core.errors.SpecError` naming ``field``."""
RunReport = Callable[[str, int, Path | None, TextIO], dict[str, Any]]
"""``run(profile, seed, out_dir, stream) -> data``: a new run of the ledger and the reproduction
(:func:`gpc_verify.report.html.run_for_referee`)."""


def _read(path: Path, read: ReadJson) -> dict[str, Any]:
    """A report.json read strictly by ``read`` (a regular file of bounded size, strict JSON, valid
    against the report schema), a failure as :class:`ReportUnreadable`."""
    from gpc_verify.core.errors import SpecError

    try:
        return read(path, "--from")
    except SpecError as exc:
        raise ReportUnreadable(f"--from: {exc.problem}") from None


def obtain_report(report_json: Path | None, profile: str, seed: int, *, run: RunReport, read: ReadJson,
                  default: Path = DEFAULT_REPORT, out_dir: Path | None = None,
                  stream: TextIO | None = None) -> dict[str, Any]:
    """The report data the referee report is built from, running the ledger only when needed.

    Parameters
    ----------
    report_json : Path or None
        ``--from``: used as it is (whatever its profile and seed).
    profile, seed
        Of the run the report must stand for.
    default : Path
        Reused when ``report_json`` is ``None`` and :func:`reuse_problem` finds nothing against it.
    out_dir : Path, optional
        Where a new run writes its counterexample spec files.
    stream : text stream, optional
        Where what happens is said (default ``sys.stderr``): which file is used, or why a new run
        is needed, and the run's progress (a bar on a terminal, plain lines otherwise).
    run : callable
        ``run(profile, seed, out_dir, stream) -> data``: the full ledger and reproduction
        (:func:`gpc_verify.report.html.run_for_referee`, passed in by the caller: the report
        machinery is a layer above this module).
    read : callable
        ``read(path, field) -> data``: a report.json read strictly
        (:func:`gpc_verify.report.html.read_report_json`).

    Raises
    ------
    ReportUnreadable
        ``report_json`` cannot be read or is not a report.
    """
    stream = stream or sys.stderr
    if report_json is not None:
        return _read(report_json, read)
    default = Path(default)
    why = f"no {default} here"
    if default.is_file():
        try:
            data = _read(default, read)
        except ReportUnreadable as exc:
            why = str(exc)
        else:
            problem = reuse_problem(data, profile, seed)
            if problem is None:
                meta = data["meta"]
                print(f"referee: using {default} (made {meta.get('generated')}, profile {profile}, seed {seed}); "
                      "no new ledger run", file=stream, flush=True)
                return data
            why = f"{default} does not match this run: {problem}"
    print(f"referee: {why}; running the ledger and the Section V reproduction (profile {profile}, seed {seed}; "
          "several minutes). `gpc-verify report` writes a report.json that later runs reuse, as does "
          "--from FILE.", file=stream, flush=True)
    return run(profile, seed, out_dir, stream)


# --------------------------------------------------------------------------------------
# text: sentences, identifiers, numbers
# --------------------------------------------------------------------------------------

_PREFIX = re.compile(
    r"^\s*(?:THE SUITE'S [A-Z' ,]+?(?:, NOT THE PAPER'S)?:|Candidate repair \(the suite's\):|"
    r"The paper states that|The paper:|Sub-claim \([^)]*\):|Assumption:)\s*")
_CAPS_RUN = re.compile(r"\b[A-Z][A-Z']{2,}(?:[ ,]+[A-Z][A-Z']{2,}){1,}\b")
_ABBREV = ("i.e.", "e.g.", "eq.", "eqs.", "Fig.", "cf.", "vs.", "resp.", "approx.")


def sentences(text: str) -> list[str]:
    """Split prose into sentences at ``. `` outside parentheses and brackets (abbreviations kept)."""
    text = re.sub(r"\s+", " ", text or "").strip()
    out: list[str] = []
    depth, start = 0, 0
    for k, ch in enumerate(text):
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth = max(depth - 1, 0)
        elif ch == "." and depth == 0 and k + 1 < len(text) and text[k + 1] == " ":
            word = text[start:k + 1].rsplit(" ", 1)[-1]
            nxt = text[k + 2:k + 3]
            if word in _ABBREV or not (nxt.isupper() or nxt.isdigit() or nxt in "('\""):
                continue
            out.append(text[start:k + 1].strip())
            start = k + 2
    rest = text[start:].strip()
    if rest:
        out.append(rest)
    return out


_MATH_WORDS = {"sup", "inf", "lim", "int", "max", "min", "exp", "sqrt", "det", "log", "rank", "lambda_max",
               "lambda_min", "eps", "gamma", "mu", "sum"}


def _cap(s: str) -> str:
    """Capitalize a sentence unless it opens with a formula (``x_c(t) ...``, ``sup w ...``, ``w bounded``)."""
    first = re.split(r"[\s(,:;]", s, maxsplit=1)[0] if s else ""
    if not first.isalpha() or not first.islower() or len(first) < 3 or first in _MATH_WORDS:
        return s
    return s[:1].upper() + s[1:]


def _lower(s: str) -> str:
    """Lower-case the first letter of a sentence opening with a plain word (not a name or a formula)."""
    first = re.split(r"[\s(,:;]", s, maxsplit=1)[0] if s else ""
    if first[:1].isupper() and first[1:].islower() and first.isalpha() and first not in (
            "Theorem", "Corollary", "Remark", "Section", "Definition", "Lemma", "Example", "Fig"):
        return s[:1].lower() + s[1:]
    return s


def clauses(text: str) -> list[str]:
    """Split a sentence at ``; `` outside parentheses (the first clause makes a title)."""
    out, depth, start = [], 0, 0
    for k, ch in enumerate(text):
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth = max(depth - 1, 0)
        elif ch == ";" and depth == 0 and text[k + 1:k + 2] == " ":
            out.append(text[start:k].strip())
            start = k + 2
    out.append(text[start:].strip())
    return [c for c in out if c]


def _end(s: str) -> str:
    s = s.strip()
    return s if not s or s[-1] in ".!?" else s + "."


class Ids:
    """The suite's identifiers of one report and how prose refers to them instead.

    A parenthesis holding only identifiers is dropped; any other identifier becomes a reference
    the reader can follow: a claim of the paper by its place in the paper, a statement of the
    suite by what it is.
    """

    def __init__(self, ledger: Sequence[dict[str, Any]], findings: Sequence[dict[str, Any]]) -> None:
        self.refs: dict[str, str] = {}
        for e in ledger:
            if e.get("origin", "paper") == "paper":
                self.refs[e["id"]] = place(e)
            elif e.get("repairs"):
                self.refs[e["id"]] = "the corrected statement suggested below"
            else:
                self.refs[e["id"]] = "the suite's own check"
        for f in findings:
            self.refs[f["id"]] = "the issue on " + place({"location": (f.get("claim") or {}).get("location", "")})
        alts = "|".join(re.escape(i) for i in sorted(self.refs, key=len, reverse=True))
        self._any = re.compile(rf"(?<![\w.-])(?:{alts})(?![\w])") if alts else None
        self._paren = re.compile(rf"\s*\((?:see |cf\. )?(?:{alts})(?:(?:, | and |; )(?:{alts}))*\)") if alts else None

    def found(self, text: str) -> list[str]:
        """Identifiers occurring in ``text``."""
        return self._any.findall(text) if self._any else []

    def scrub(self, text: str) -> str:
        if not self._any or not self._paren:
            return text
        text = self._paren.sub("", text)
        return self._any.sub(lambda m: self.refs[m.group(0)], text)


def place(entry: dict[str, Any]) -> str:
    """Where a claim sits in the paper, from its ``location`` (the part before a colon outside
    parentheses: a colon inside a parenthesis explains a quoted word and stays with it)."""
    loc = re.sub(r"\s+", " ", entry.get("location") or "").strip()
    depth = 0
    for k, ch in enumerate(loc):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth = max(depth - 1, 0)
        elif depth == 0 and loc.startswith(": ", k):
            return loc[:k].strip()
    return loc


def plain(text: str, ids: Ids) -> str:
    """A statement of the registry as prose: no prefix in capitals, no identifier, whole."""
    text = _PREFIX.sub("", re.sub(r"\s+", " ", text or "").strip())
    text = _CAPS_RUN.sub(lambda m: m.group(0).lower(), text)
    text = re.sub(r"'(-?[\d./]+)'", r"\1", text)  # exact numbers printed as strings: ['1', '1/2'] -> [1, 1/2]
    return _cap(ids.scrub(text).strip())


def num(x: Any, digits: int = 4) -> str:
    """A number with the digits that matter: ``digits`` significant digits, integers whole."""
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if x != x or x in (float("inf"), float("-inf")):
            return str(x)
        if x == int(x) and abs(x) < 1e15 or 1e4 <= abs(x) < 1e15:
            return str(int(round(x)))
        s = f"{x:.{digits}g}"
        if "e" in s:
            mant, exp = s.split("e")
            return f"{mant}e{int(exp)}"
        return s
    return str(x)


def is_matrix(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(r, list) for r in v)


def value(v: Any, digits: int = 4) -> str:
    """A value in plain text: numbers, vectors ``[a, b]``, matrices ``[a, b; c, d]``, dicts."""
    if is_matrix(v):
        if len(v) == 1:
            return "[" + ", ".join(num(x, digits) for x in v[0]) + "]"
        return "[" + "; ".join(", ".join(num(x, digits) for x in r) for r in v) + "]"
    if isinstance(v, list):
        return "[" + ", ".join(value(x, digits) for x in v) + "]"
    if isinstance(v, dict):
        return "; ".join(f"{k} = {value(x, digits)}" for k, x in v.items())
    if v is None:
        return "none"
    return num(v, digits)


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
# the paper's words
# --------------------------------------------------------------------------------------


def load_quotes(paper_key: str | None = None) -> dict[str, Any]:
    """``{"claims": str, "quote": {id: text}, "location": {phrase: text}}`` of the paper, or empty.

    The quotes are ``quotes.toml`` beside the paper's claims file: the bundled paper's
    (``proofs/<key>/quotes.toml``), then, for the paper file in use (a plugin's, or one extending a
    bundled paper), the one in its own folder, whose entries win.
    """

    from gpc_verify.claims.registry import bundled_paper_path, registry

    files = []
    if paper_key:
        files.append(bundled_paper_path(paper_key).parent / "quotes.toml")
    else:
        reg = registry()
        files.append(bundled_paper_path(reg.paper.key).parent / "quotes.toml")
        if reg.path:
            files.append(Path(reg.path).parent / "quotes.toml")
    out: dict[str, Any] = {"claims": "", "quote": {}, "location": {}}
    for path in dict.fromkeys(files):
        try:
            text = path.read_text(encoding="utf-8")
        except (FileNotFoundError, OSError):
            continue
        doc = tomllib.loads(text)
        out["claims"] = (doc.get("paper") or {}).get("claims", "") or out["claims"]
        out["quote"] = {**out["quote"], **doc.get("quote", {})}
        out["location"] = {**out["location"], **doc.get("location", {})}
    return out


def quote_of(entry: dict[str, Any], quotes: dict[str, Any]) -> str | None:
    if entry["id"] in quotes["quote"]:
        return str(quotes["quote"][entry["id"]])
    loc = entry.get("location") or ""
    for phrase, text in quotes["location"].items():
        if phrase in loc:
            return str(text)
    return None


# --------------------------------------------------------------------------------------
# the content
# --------------------------------------------------------------------------------------

_SKIP_KEYS = {"spec_toml", "command", "spec_path", "part", "impact", "notes", "why"}


def _ce_numbers(ce: dict[str, Any]) -> list[str]:
    """The counterexample's entries as ``key = value`` lines (the spec's text is summarized apart)."""
    out: list[str] = []
    for k, v in ce.items():
        if k in _SKIP_KEYS or v is None:
            continue
        if k == "design" and isinstance(v, dict):
            bits = [f"{kk} = {value(vv)}" for kk, vv in v.items()
                    if kk in ("gamma", "epsilon", "mu") and vv is not None]
            out.append(f"design: {v.get('method', '?')}" + (f" ({', '.join(bits)})" if bits else ""))
            continue
        if isinstance(v, dict):
            out.append(f"{k}: " + "; ".join(f"{kk} = {value(vv)}" for kk, vv in v.items() if vv is not None))
            continue
        if isinstance(v, str) and re.search(r"[A-Za-z]{3,} [A-Za-z]{3,}", v):
            out.append(f"{k}: {v}")
        else:
            out.append(f"{k} = {value(v)}")
    return out


def _graphs_text(graphs: Any) -> str:
    if not isinstance(graphs, list):
        return value(graphs)
    parts = []
    for g in graphs:
        if isinstance(g, list):
            parts.append("{" + ", ".join(f"{a}-{b}" for a, b in g) + "}")
        else:
            parts.append(str(g))
    return ", ".join(parts)


def spec_summary(toml_text: str) -> str | None:
    """The system of a counterexample spec in one line of numbers (agent, cost, design, topology,
    initial state, horizon), or ``None`` when the text is not a spec."""
    try:
        doc = tomllib.loads(toml_text)
    except tomllib.TOMLDecodeError:
        return None
    bits: list[str] = []
    agent = doc.get("agent") or {}
    for k in ("A", "B"):
        if k in agent:
            bits.append(f"{k} = {value(agent[k])}")
    if agent.get("f"):
        bits.append(f"f(x) = {value(agent['f'])} (Lipschitz constant {num(agent.get('lipschitz'))})")
    if "Q" in (doc.get("cost") or {}):
        bits.append(f"Q = {value(doc['cost']['Q'])}")
    des = doc.get("design") or {}
    if des:
        par = ", ".join(f"{k} = {num(des[k])}" for k in ("gamma", "epsilon") if k in des)
        bits.append(f"design by {des.get('method', '?')}" + (f" with {par}" if par else ""))
    top = doc.get("topology") or {}
    if top:
        t = f"graphs {_graphs_text(top.get('graphs'))}"
        if "dwell" in top:
            t += f", dwell time {num(top['dwell'])} s"
        if "signal" in top:
            t += f", signal {value(top['signal'])}"
        bits.append(t)
    if "x0" in (doc.get("initial") or {}):
        bits.append(f"x(0) = {value(doc['initial']['x0'])}")
    if "horizon" in (doc.get("simulation") or {}):
        bits.append(f"horizon {num(doc['simulation']['horizon'])} s")
    return "; ".join(bits) if bits else None


def _where(entry: dict[str, Any], labels: dict[str, str]) -> str:
    loc = re.sub(r"\s+", " ", entry.get("location") or "").strip()
    label = labels.get(entry.get("theorem", ""), "")
    if not label or label in loc or entry.get("theorem") == "model":
        return loc
    return f"{label}, {loc}"


def _join(words: Sequence[str], sep: str = ", ") -> str:
    words = list(dict.fromkeys(words))
    if len(words) <= 1:
        return "".join(words)
    return sep.join(words[:-1]) + " and " + words[-1]


def _issue(f: dict[str, Any], by: dict[str, dict[str, Any]], labels: dict[str, str], ids: Ids,
           quotes: dict[str, Any], commands: dict[str, list[dict[str, str]]]) -> dict[str, Any]:
    """One issue of the report from one finding (see :func:`referee_data` for the fields)."""
    root = by[f["root"]]
    paper = [by[m] for m in f["obligations"] if m in by and by[m].get("origin", "paper") == "paper"]
    flagged = [e for e in paper if e["verdict"] in FLAGGED]
    undecided = not any(e["verdict"] == "refuted" for e in flagged)
    first, *rest = sentences(plain(root.get("statement_text", ""), ids)) or [place(root)]
    head, *tail = clauses(first)
    rest = ([_cap("; ".join(tail))] if tail else []) + rest
    quote = quote_of(root, quotes)
    ce_ids = list(dict.fromkeys([root["id"], f.get("counterexample_of") or root["id"]]))
    why = [_end(s) for s in rest]
    summary = plain(root.get("summary") or "", ids)
    said = " ".join([head, *why])
    new_numbers = set(re.findall(r"\d+(?:[./]\d+)?", summary)) - set(re.findall(r"\d+(?:[./]\d+)?", said))
    if summary and summary.lower() not in said.lower() and (new_numbers or not re.search(r"\d", summary)):
        why.append(_end(summary))
    numbers: list[dict[str, Any]] = []
    for cid in ce_ids:
        e = by.get(cid)
        if e is None:
            continue
        ev = e.get("evidence") or {}
        ce = ev.get("counterexample") or {}
        impact = ce.get("impact") or (ev.get("details") or {}).get("impact")
        if impact and isinstance(impact, str):
            s = _end(plain(impact, ids))
            if s not in why:
                why.append(s)
        system = spec_summary(ce["spec_toml"]) if isinstance(ce, dict) and ce.get("spec_toml") else None
        lines = _ce_numbers({k: v for k, v in ce.items() if not (system and k == "design")}) \
            if isinstance(ce, dict) else []
        if not lines and not system:
            continue
        what = place(e) if e is not root else place(root)
        if ce.get("spec_path"):
            what += f" (the stored counterexample {str(ce['spec_path']).removeprefix('counterexample:')})"
        numbers.append({"of": what, "verdict": e["verdict"], "system": system,
                        "values": [ids.scrub(x) for x in lines]})
    conclusions = [by[c] for c in f.get("conclusions", []) if c in by]
    falls = _join([labels.get(c["theorem"], c["theorem"]) for c in conclusions])
    also = _join([place(e) for e in flagged if e is not root and e.get("role") != "conclusion"], "; ")
    repairs = _repairs(f, by, ids)
    loc_ref = _where({**root, "location": place(root)}, labels)
    command, expect = f.get("reproduce"), f.get("reproduce_expect")
    if not command:  # the ledger re-decides any flagged claim on its own
        first_cmd = next((c for m in [root["id"], *f["obligations"]] for c in commands.get(m, [])), None)
        command, expect = (first_cmd["command"], first_cmd.get("expect")) if first_cmd else (None, None)
    return {
        "id": f["id"], "severity": f["severity"], "anchor": f.get("anchor", ""),
        "title": _end(head), "where": loc_ref, "theorem": labels.get(root["theorem"], root["theorem"]),
        "quote": quote, "claim": plain(root.get("statement_text", ""), ids),
        "why": " ".join(why), "formula": root.get("statement_latex") or "",
        "undecided": undecided, "numbers": numbers,
        "counterexample": "; ".join(x for n in numbers for x in ([n["system"]] if n["system"] else []) + n["values"]),
        "falls": falls, "also": also, "repairs": repairs, "repair": repairs[0] if repairs else None,
        "reproduce": command, "expect": expect,
        "obligations": [e["id"] for e in paper], "conclusions": [c["id"] for c in conclusions],
    }


def _repairs(f: dict[str, Any], by: dict[str, dict[str, Any]], ids: Ids) -> list[dict[str, Any]]:
    """The suite's repairs of the finding's claims that are proved or hold: the finding's chosen one
    first, then proved before numerically checked, one sentence each, at most :data:`MAX_REPAIRS`."""
    cands: list[str] = []
    if f.get("repair"):
        cands.append(f["repair"]["id"])
    cands += [r["id"] for r in f.get("also_repairs", [])]
    members = set(f["obligations"])
    cands += [e["id"] for e in by.values() if set(e.get("repairs", ())) & members]
    seen: dict[str, dict[str, Any]] = {}
    for i in cands:
        e = by.get(i)
        if e is None or i in seen or e["verdict"] not in SURVIVES:
            continue
        seen[i] = e
    chosen = f["repair"]["id"] if f.get("repair") and f["repair"]["id"] in seen else None
    order = sorted(seen.values(), key=lambda e: (e["id"] != chosen, e["verdict"] != "proved"))
    out = []
    texts: set[str] = set()
    for e in order:
        s = sentences(plain(e.get("statement_text", ""), ids))
        if not s:
            continue
        text = _end(s[0])
        if text in texts:
            continue
        texts.add(text)
        out.append({"id": e["id"], "verdict": e["verdict"], "text": text, "location": e.get("location", "")})
    return out[:MAX_REPAIRS] + [dict(r, hidden=True) for r in out[MAX_REPAIRS:]]


def _ratio_note(pub: Any, rec: Any, gain: bool = False) -> str | None:
    """For two numeric arrays of one shape that differ: how far apart, computed from the data."""
    import numpy as np

    try:
        a, b = np.asarray(pub, dtype=float), np.asarray(rec, dtype=float)
    except (TypeError, ValueError):
        return None
    if a.shape != b.shape or a.size < 2 or not np.all(np.isfinite(a)) or not np.all(np.isfinite(b)):
        return None
    nb = float(np.linalg.norm(b))
    if nb == 0.0:
        return None
    r = float(np.linalg.norm(a)) / nb
    if abs(r - 1.0) < 0.01:
        return None
    mask = np.abs(b) > 1e-12 * max(nb, 1.0)
    el = a[mask] / b[mask]
    rng = f" (entry by entry {num(float(el.min()), 3)} to {num(float(el.max()), 3)})" if el.size else ""
    what = "a different R (another solution of the design condition)" if gain else \
        "another solution of the design condition"
    return f"the published value is {num(r, 3)} times the suite's in norm{rng}: it comes from {what}"


def _section_v(rows: Sequence[dict[str, Any]], ids: Ids) -> list[dict[str, Any]]:
    out = []
    for r in rows:
        note = ids.scrub(re.sub(r"\s+", " ", str(r.get("note") or "")).strip())
        gain = str(r.get("quantity", "")).startswith("K_")  # a gain K_u = B^T R, K_w = R B B^T R of a design
        extra = _ratio_note(r.get("published"), r.get("recomputed"), gain) if r.get("verdict") != "reproduced" \
            else None
        if extra:
            note = _cap(extra) + (f". {_cap(note)}" if note else "")
        out.append({"example": str(r["example"]), "quantity": ids.scrub(str(r["quantity"])), "verdict": r["verdict"],
                    "published": value(r.get("published"), 10), "recomputed": value(r.get("recomputed")),
                    "published_raw": r.get("published"), "recomputed_raw": r.get("recomputed"),
                    "note": _end(note) if note else "", "differs": bool(extra)})
    return out


def _is_papers(f: dict[str, Any], by: dict[str, dict[str, Any]]) -> bool:
    """A finding about the paper: its root and some flagged claim in it are of origin ``paper``."""
    root = by.get(f["root"])
    if root is None or root.get("origin", "paper") != "paper":
        return False
    return any(by[m].get("origin", "paper") == "paper" and by[m]["verdict"] in FLAGGED
               for m in f["obligations"] if m in by)


def _summary(data: dict[str, Any], major: list[dict[str, Any]], minor: list[dict[str, Any]],
             by: dict[str, dict[str, Any]], quotes: dict[str, Any], labels: dict[str, str]) -> list[str]:
    """Five sentences: what the paper claims, what holds, what does not, the other gaps, the recommendation."""
    verdicts = data["verdicts"]
    counts = data["summary"]["counts"]["total"]
    n = sum(counts[v] for v in ("proved", "holds", "refuted", "inconclusive"))
    claims = quotes.get("claims") or (f"The manuscript states {_join([v['label'] for v in verdicts])}, each giving "
                                      "conditions under which protocol (2) reaches consensus with a guaranteed cost.")
    surviving = [by[c] for v in verdicts for c in v.get("surviving", []) if c in by]
    keep = _join([f"{labels.get(e['theorem'], e['theorem'])}'s {_conclusion_name(e)}" for e in surviving])
    holds = (f"Of the {n} claims and proof steps checked, {counts['proved']} are proved (symbolically or in exact "
             f"arithmetic) and {counts['holds']} hold numerically"
             + (f"; among the conclusions, {keep} survive{'s' if len(surviving) == 1 else ''}, by a different "
                "argument where the paper's fails." if keep else "."))
    false = [(k, i) for k, i in enumerate(major, 1) if i["severity"] == "conclusion-false"]
    if false:
        parts = [f"the conclusions of {i['falls'] or i['theorem']} fall with the step in "
                 f"{_the(i['where'])} (major issue {k})" for k, i in false]
        fails = "Not true as stated: " + "; ".join(parts) + "."
    else:
        fails = "No conclusion of a theorem or corollary is refuted."
    gaps = [i for i in major if i["severity"] != "conclusion-false"]
    other = []
    if gaps:
        other.append(f"{_count(len(gaps))} further step{'s' if len(gaps) > 1 else ''} of the proofs "
                     f"{'are' if len(gaps) > 1 else 'is'} not justified ({'; '.join(i['where'] for i in gaps)})")
    if minor:
        other.append(f"{_count(len(minor))} remark{'s' if len(minor) > 1 else ''} {'are' if len(minor) > 1 else 'is'} "
                     f"wrong as stated ({'; '.join(i['where'] for i in minor)})")
    rest = ("In addition, " + ", and ".join(other) + ".") if other else "There are no further issues."
    if false:
        rec = ("Since the main conclusions are false as stated, the manuscript cannot be accepted in its present form; "
               "a revision would have to change the statements, not only the proofs.")
    elif gaps:
        rec = "The conclusions may survive, but a revision must replace the failing arguments."
    elif minor:
        rec = "The results hold; the remarks listed below need correcting."
    else:
        rec = "Every claim checked holds; the audit requires no change."
    return [_end(claims), holds, fails, rest, rec]


def _the(where: str) -> str:
    return where if where[:1].isupper() else "the " + where


def _count(n: int) -> str:
    words = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")
    return words[n] if 0 <= n < len(words) else str(n)


def _conclusion_name(e: dict[str, Any]) -> str:
    t = (e.get("summary") or "").split(":", 1)[0].strip()
    return f"bound {t}" if t.startswith("J_") else (t or place(e))


def referee_data(data: dict[str, Any]) -> dict[str, Any]:
    """The referee report's content from a report's data (``report.json``).

    Returns
    -------
    dict
        ``paper``, ``summary`` (five sentences), ``verdicts``, ``recommendation``, ``major`` and
        ``minor`` (issues: ``title``, ``where``, ``quote``, ``claim``, ``why``, ``formula``,
        ``numbers``, ``counterexample``, ``repairs``, ``reproduce``, ...), ``section_v``,
        ``appendix`` (identifier, place in the paper, verdict, issue, command),
        ``severity_rule`` and ``made``.
    """
    from gpc_verify.claims.registry import registry

    ledger = data["ledger"]
    by = {e["id"]: e for e in ledger}
    labels = {v["theorem"]: v["label"] for v in data.get("verdicts", [])}
    try:
        labels = {**registry().labels, **labels}
        quotes = load_quotes()
    except Exception:  # noqa: BLE001 - a report of another paper file still gets a report, unquoted
        quotes = {"claims": "", "quote": {}, "location": {}}
    findings = [f for f in data["findings"] if _is_papers(f, by)]
    ids = Ids(ledger, data["findings"])
    commands = data.get("commands") or {}
    major = [_issue(f, by, labels, ids, quotes, commands) for f in findings if f["severity"] in MAJOR]
    minor = [_issue(f, by, labels, ids, quotes, commands) for f in findings if f["severity"] in MINOR]
    summary = _summary(data, major, minor, by, quotes, labels)
    appendix = []
    for group, issues in (("major", major), ("minor", minor)):
        for k, i in enumerate(issues, 1):
            for oid in i["obligations"]:
                e = by[oid]
                cmd = next((c["command"] for c in commands.get(oid, [])), None)
                appendix.append({"id": oid, "where": _where(e, labels), "verdict": e["verdict"],
                                 "issue": f"{group} {k}", "finding": i["id"], "command": cmd})
            for r in i["repairs"]:
                appendix.append({"id": r["id"], "where": r["location"], "verdict": r["verdict"],
                                 "issue": f"{group} {k} (repair)", "finding": i["id"],
                                 "command": f"gpc-verify ledger --id {r['id']}"})
    meta = data["meta"]
    return {
        "paper": meta["paper"],
        "summary": summary,
        "verdicts": [{"label": v["label"], "verdict": v["verdict"], "line": ids.scrub(v["line"])}
                     for v in data["verdicts"]],
        "recommendation": summary[-1],
        "major": major,
        "minor": minor,
        "section_v": _section_v(data["reproduction"]["rows"], ids),
        "appendix": appendix,
        "severity_rule": data.get("severity_rule", ""),
        "made": {"profile": meta["profile"], "seed": meta["seed"], "generated": meta["generated"],
                 "tool_version": meta["tool_version"], "commit": (data.get("provenance") or {}).get("git_commit",
                                                                                                  "unknown"),
                 "counts": data["summary"]["counts"]["total"]},
    }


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
