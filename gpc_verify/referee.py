"""The referee report: what a reviewer would send to the editor, built from a report's data.

``gpc-verify referee [--out FILE]`` writes it as Markdown; the HTML report shows the same content
as its ``#referee`` section (both come from :func:`referee_data`). Sections: a summary verdict
(one line per theorem and corollary, and the recommendation it implies), major issues
(``conclusion-false``, ``proof-gap``), minor issues (``wrong-remark``, ``slip``) -- each with the
paper's equation or section, the counterexample, a reproduction command and the suite's repair
where one is proved or holds -- and Section V as a short table.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any

MAJOR = ("conclusion-false", "proof-gap")
MINOR = ("wrong-remark", "slip")
SECTIONS = ("Summary verdict", "Major issues", "Minor issues", "Section V", "How this report was made")
"""Headings of the Markdown, in order (CI checks each is present)."""


def _short(value: Any, limit: int = 48) -> str:
    from .evidence_view import value_text

    if isinstance(value, list) and value and isinstance(value[0], list):
        rows, cols = len(value), len(value[0])
        if rows * cols > 4:
            return f"{rows} x {cols} matrix"
    text = value_text(value).replace("\n", " ")
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _recommendation(verdicts: list[dict[str, Any]], findings: list[dict[str, Any]]) -> str:
    false = [v["label"] for v in verdicts if v["verdict"] == "conclusion-false"]
    gaps = sum(f["severity"] == "proof-gap" for f in findings)
    if false:
        return (f"The conclusions of {', '.join(false)} are false as stated (counterexamples below, each "
                f"reproducible with one command). The manuscript cannot be accepted in its present form; "
                f"a major revision would have to change the statements, not only the proofs.")
    if gaps:
        return (f"The stated conclusions survive, but {gaps} step(s) of the proofs fail; a revision must "
                f"replace those arguments.")
    if findings:
        return "The results hold; the remarks listed below need correcting."
    return "Every claim checked holds; no change is required by this audit."


def referee_data(data: dict[str, Any]) -> dict[str, Any]:
    """The referee report's content from a report's data (``report.json``)."""
    findings = data["findings"]

    def issue(f: dict[str, Any]) -> dict[str, Any]:
        return {"id": f["id"], "severity": f["severity"], "title": f["title"],
                "where": f"{f['claim']['label']}, {f['claim']['location']}", "claim": f["claim"]["text"],
                "counterexample": f["counterexample"], "reproduce": f["reproduce"],
                "obligations": f["obligations"], "conclusions": f["conclusions"], "repair": f.get("repair"),
                "also_repairs": f.get("also_repairs", []), "anchor": f["anchor"]}

    rows = [{"example": str(r["example"]), "quantity": r["quantity"], "verdict": r["verdict"],
             "published": _short(r["published"]), "recomputed": _short(r["recomputed"]),
             "note": _short(r.get("note") or "", 110)}
            for r in data["reproduction"]["rows"]]
    meta = data["meta"]
    return {
        "paper": meta["paper"],
        "verdicts": [{"label": v["label"], "verdict": v["verdict"], "line": v["line"]} for v in data["verdicts"]],
        "recommendation": _recommendation(data["verdicts"], findings),
        "major": [issue(f) for f in findings if f["severity"] in MAJOR],
        "minor": [issue(f) for f in findings if f["severity"] in MINOR],
        "section_v": rows,
        "severity_rule": data.get("severity_rule", ""),
        "made": {"profile": meta["profile"], "seed": meta["seed"], "generated": meta["generated"],
                 "tool_version": meta["tool_version"], "commit": data["provenance"].get("git_commit", "unknown"),
                 "counts": data["summary"]["counts"]["total"]},
    }


def _md_escape(text: str) -> str:
    return re.sub(r"([|])", r"\\\1", text)


def referee_markdown(data: dict[str, Any]) -> str:
    """The referee report as Markdown (sections :data:`SECTIONS`)."""
    r = data.get("referee") or referee_data(data)
    out = [f"# Referee report on {r['paper']}", ""]
    out += ["## Summary verdict", ""]
    out += [f"- **{v['label']}**: {v['line'].split(' — ', 1)[-1]}" for v in r["verdicts"]]
    out += ["", r["recommendation"], ""]
    for title, issues in (("Major issues", r["major"]), ("Minor issues", r["minor"])):
        out += [f"## {title}", ""]
        if not issues:
            out += ["None.", ""]
        for k, i in enumerate(issues, 1):
            out += [f"### {k}. {i['title']} ({i['severity']}, {i['id']})", "",
                    f"- **Where:** {i['where']}",
                    f"- **The paper's claim:** {i['claim']}",
                    f"- **Counterexample:** {i['counterexample']}"]
            if i["conclusions"]:
                out.append(f"- **Conclusions that fall with it:** {', '.join(i['conclusions'])}")
            out.append(f"- **Claims affected ({len(i['obligations'])}):** {', '.join(i['obligations'])}")
            if i["reproduce"]:
                out.append(f"- **Reproduce (from any directory):** `{i['reproduce']}`")
            if i["repair"]:
                rp = i["repair"]
                out.append(f"- **Suggested repair** ({rp['id']}, {rp['verdict']} by the suite): {rp['text']}")
            for rp in i.get("also_repairs", []):
                out.append(f"- **Also true, and where the original holds** ({rp['id']}, {rp['verdict']} by the "
                           f"suite): {rp['text']}")
            out.append("")
    out += ["## Section V", "", "| example | quantity | verdict | published | recomputed | note |",
            "|---|---|---|---|---|---|"]
    for row in r["section_v"]:
        out.append("| " + " | ".join(_md_escape(str(row[k])) for k in
                                      ("example", "quantity", "verdict", "published", "recomputed", "note")) + " |")
    m = r["made"]
    c = m["counts"]
    out += ["", "## How this report was made", "",
            (f"gpc_verify {m['tool_version']} (commit {str(m['commit'])[:12]}), profile `{m['profile']}`, seed "
             f"`{m['seed']}`, {m['generated']}: {c['proved']} claims proved, {c['holds']} hold numerically, "
             f"{c['refuted']} refuted, {c['inconclusive']} inconclusive."), "",
            f"How findings and severities are computed: {r['severity_rule']}", ""]
    return "\n".join(out)


def cli_referee(out: Path | None, report_json: Path | None, profile: str, seed: int, force: bool = False) -> int:
    """``gpc-verify referee [--out FILE] [--from REPORT_JSON]``.

    Returns
    -------
    int
        0 when written; 2 when the report.json given cannot be read (missing, not a report.json of
        this suite: the message names the entry) or ``out`` exists without ``force``; 1 when the
        output cannot be written (checked before the run; written whole or not at all).
    """
    if out is not None:
        from .outputs import check_destination

        check_destination(out, "--out", force=force)
    if report_json is not None:
        from .errors import SpecError
        from .report import read_report_json

        try:
            data = read_report_json(report_json, "--from")
        except SpecError as exc:
            print(f"gpc-verify referee: error: --from: {exc.problem}", file=sys.stderr)
            return 2
    else:
        from .report import collect_report_data, render_spec_files

        out_dir = Path(out).resolve().parent if out is not None else None
        data = collect_report_data(None, profile, seed, None, out_dir=out_dir)
        if out_dir is not None:
            render_spec_files(data, out_dir)
    text = referee_markdown(data)
    if out is None:
        sys.stdout.write(text)
        return 0
    from .outputs import write_atomic

    write_atomic(out, text, "--out", force=force)   # whole or not at all; OutputError is exit 1
    print(f"referee report written: {out}")
    return 0
