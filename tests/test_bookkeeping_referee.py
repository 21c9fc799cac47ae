"""The referee report's Markdown keeps every parenthesis it opens, and a claim's place in the paper
is cut at a colon outside parentheses only."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from gpc_verify.report import referee as R
from gpc_verify.report import referee_render as RR
from gpc_verify.report import referee_text as RT


@pytest.mark.parametrize("location, expected", [
    ("title, abstract, Remark 2 ('completely distributed': criteria independent of the Laplacians)",
     "title, abstract, Remark 2 ('completely distributed': criteria independent of the Laplacians)"),
    ("proof of Theorem 1, (16): int_0^h V-dot dt = V(h) - V(0)", "proof of Theorem 1, (16)"),
    ("Remark 2 (a: b): the rest", "Remark 2 (a: b)"),
    ("eq. (12)", "eq. (12)"),
    ("text [x: y] after: more", "text [x: y] after"),
])
def test_place_cuts_at_a_colon_outside_parentheses(location: str, expected: str) -> None:
    assert RT.place({"location": location}) == expected


def _unbalanced(line: str) -> bool:
    """Whether the brackets of a line do not close: ``(`` and ``[`` open, ``)`` and ``]`` close (a
    half-open interval ``[0, 1)`` is balanced)."""
    depth = 0
    for ch in line:
        depth += {"(": 1, "[": 1, ")": -1, "]": -1}.get(ch, 0)
        if depth < 0:
            return True
    return depth != 0


def test_the_balance_check_sees_an_unbalanced_line() -> None:
    assert _unbalanced("title, abstract, Remark 2 ('completely distributed'; more")
    assert _unbalanced("a) b (")
    assert not _unbalanced("Remark 2 ('completely distributed': criteria (independent)); more")
    assert not _unbalanced("graphs: [0,1) = [1, 2; 2, 3]; [1,oo) = [1, 3]")


def test_every_line_of_the_markdown_report_has_balanced_parentheses(report_run: dict[str, Any]) -> None:
    data = json.loads(Path(report_run["json"]).read_text(encoding="utf-8"))
    md = RR.referee_markdown(data)
    bad = [ln for ln in md.splitlines() if _unbalanced(ln)]
    assert bad == []
    # the consequences of the 'completely distributed' finding name the remark whole
    assert "Remark 2 ('completely distributed': criteria independent of the Laplacians and their eigenvalues)" in md


# --------------------------------------------------------------------------------------
# the counts the referee report states, on a toy report with counts written by hand
# --------------------------------------------------------------------------------------


def _toy(ledger: list[dict[str, Any]], counts: dict[str, int]) -> dict[str, Any]:
    from gpc_verify.report import findings as F
    from gpc_verify.report.commands import reproduction_commands

    labels = {"theorem1": "Theorem 1"}
    commands, _ = reproduction_commands(ledger, None, 1, "ci")
    found = F.build_findings(ledger, labels, commands)
    return {"meta": {"paper": "A toy paper", "profile": "ci", "seed": 1, "generated": "now", "tool_version": "0"},
            "provenance": {"git_commit": "unknown"}, "ledger": ledger, "findings": found,
            "verdicts": F.theorem_verdicts(ledger, found, labels), "commands": commands,
            "summary": {"counts": {"total": counts}}, "severity_rule": F.SEVERITY_RULE,
            "reproduction": {"rows": []}}


def _claim(cid: str, verdict: str, role: str = "step", depends_on: tuple[str, ...] = (), origin: str = "paper",
           location: str = "") -> dict[str, Any]:
    return {"id": cid, "theorem": "theorem1", "verdict": verdict, "role": role, "origin": origin,
            "depends_on": list(depends_on), "repairs": [], "corrected_by": [], "part_of": None,
            "location": location or f"eq. ({cid[-1]})", "statement_text": f"The statement {cid} is true.",
            "statement_latex": "a = b", "summary": f"{cid} {verdict}", "kind": "identity", "method": "toy",
            "evidence": {"counterexample": None, "details": {}}}


def test_the_summary_states_the_runs_counts_and_issue_counts() -> None:
    ledger = [_claim("T9.a", "proved", "lemma"), _claim("T9.b", "refuted", location="eq. (21)"),
              _claim("T9.c", "refuted", location="eq. (22)"), _claim("T9.d", "holds", "conclusion", ("T9.a",)),
              _claim("T9.e", "refuted", "remark", location="Remark 3")]
    counts = {"proved": 7, "holds": 5, "refuted": 3, "inconclusive": 2}
    r = R.referee_data(_toy(ledger, counts))
    assert [i["severity"] for i in r["major"]] == ["proof-gap", "proof-gap"]
    assert [i["severity"] for i in r["minor"]] == ["wrong-remark"]
    s = r["summary"]
    assert s[1].startswith("Of the 17 claims and proof steps checked, 7 are proved (symbolically or in exact "
                           "arithmetic) and 5 hold numerically")
    assert s[2] == "No conclusion of a theorem or corollary is refuted."
    assert s[3] == ("In addition, two further steps of the proofs are not justified (Theorem 1, eq. (21); Theorem 1, "
                    "eq. (22)), and one remark is wrong as stated (Theorem 1, Remark 3).")
    assert s[4] == "The conclusions may survive, but a revision must replace the failing arguments."
    md = RR.referee_markdown(_toy(ledger, counts))
    assert "7 claims proved, 5 hold numerically, 3 refuted, 2 inconclusive." in md
    assert [ln for ln in md.splitlines() if _unbalanced(ln)] == []


def test_one_gap_and_no_remark_are_counted_in_the_singular() -> None:
    ledger = [_claim("T9.a", "proved", "lemma"), _claim("T9.b", "refuted", location="eq. (21)"),
              _claim("T9.d", "holds", "conclusion", ("T9.a",))]
    r = R.referee_data(_toy(ledger, {"proved": 1, "holds": 1, "refuted": 1, "inconclusive": 0}))
    assert r["summary"][1].startswith("Of the 3 claims and proof steps checked, ")
    assert r["summary"][3] == "In addition, one further step of the proofs is not justified (Theorem 1, eq. (21))."
    ledger[1]["role"] = "remark"
    r = R.referee_data(_toy(ledger, {"proved": 1, "holds": 1, "refuted": 1, "inconclusive": 0}))
    assert r["summary"][3] == "In addition, one remark is wrong as stated (Theorem 1, eq. (21))."
    assert r["summary"][4] == "The results hold; the remarks listed below need correcting."
    ledger[1]["verdict"] = "proved"
    r = R.referee_data(_toy(ledger, {"proved": 2, "holds": 1, "refuted": 0, "inconclusive": 0}))
    assert r["summary"][3] == "There are no further issues."
    assert r["summary"][4] == "Every claim checked holds; the audit requires no change."
