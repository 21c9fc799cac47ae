"""The referee report's content: what a reviewer sends to the editor, built from a report's data.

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

This module decides what the report says (:func:`referee_data`: issues from the findings, the
Section V rows, the summary) and which report.json it is built from (:func:`obtain_report`,
:func:`reuse_problem`); :mod:`gpc_verify.report.referee_text` holds its sentence and number
helpers and :mod:`gpc_verify.report.referee_render` turns it into Markdown or LaTeX
(``gpc-verify referee``, :func:`gpc_verify.report.referee_render.cli_referee`).

The paper's own words come from ``proofs/<key>/quotes.toml``, next to the paper's claims file (claim id, or
a phrase of the claim's location, to the sentence of the paper); a claim without a quote is cited by its statement.
"""

from __future__ import annotations

import json
import re
import sys
import tomllib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TextIO

from gpc_verify.report.referee_text import Ids, _cap, _end, clauses, num, place, plain, sentences, value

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
"""``read(path, field) -> data``: a report.json read strictly (:func:`gpc_verify.report.assemble.read_report_json`),
raising :class:`gpc_verify.core.errors.SpecError` naming ``field``."""
RunReport = Callable[[str, int, Path | None, TextIO], dict[str, Any]]
"""``run(profile, seed, out_dir, stream) -> data``: a new run of the ledger and the reproduction
(:func:`gpc_verify.report.build.run_for_referee`)."""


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
        (:func:`gpc_verify.report.build.run_for_referee`, passed in by the caller: the report
        machinery is a layer above this module).
    read : callable
        ``read(path, field) -> data``: a report.json read strictly
        (:func:`gpc_verify.report.assemble.read_report_json`).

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
