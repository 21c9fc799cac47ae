"""Every edge kind of the claim graph, against a hand-built graph whose edges and counts are written
out by hand (never computed by the code under test).

The graph (theorem ``t``, one lemma of ``model``)::

    L  (model, lemma, proved)
    S1 (step, refuted)          depends_on L
    S2 (step, proved)           depends_on L, S1
    C  (conclusion, refuted)    depends_on S2
    R  (suite repair, proved)   depends_on L, repairs S1
    K  (remark, refuted)        depends_on L

"used by" (direct ``depends_on`` users): L 4 (S1, S2, R, K), S1 1 (S2), S2 1 (C), C 0, R 0, K 0.
"""

from __future__ import annotations

import re
from typing import Any

from gpc_verify.report import findings as F
from gpc_verify.report import proofgraph as G


def entry(cid: str, verdict: str, role: str = "step", theorem: str = "t", **kw: Any) -> dict[str, Any]:
    """A ledger entry as ``ObligationResult.to_json`` writes it (only the fields the graph reads)."""
    return {"id": cid, "theorem": theorem, "role": role, "origin": kw.pop("origin", "paper"), "verdict": verdict,
            "kind": kw.pop("kind", "identity"), "location": f"eq. ({cid})", "statement_text": f"Claim {cid} holds.",
            "summary": f"{cid}: {verdict}", "depends_on": [], "repairs": [], "corrected_by": [], "part_of": None,
            "evidence": {}, **kw}


def hand_graph() -> list[dict[str, Any]]:
    return [
        entry("L", "proved", "lemma", theorem="model"),
        entry("S1", "refuted", depends_on=["L"]),
        entry("S2", "proved", depends_on=["L", "S1"]),
        entry("C", "refuted", "conclusion", kind="implication", depends_on=["S2"]),
        entry("R", "proved", "repair", origin="suite", depends_on=["L"], repairs=["S1"]),
        entry("K", "refuted", "remark", depends_on=["L"]),
    ]


USED_BY = {"L": 4, "S1": 1, "S2": 1, "C": 0, "R": 0, "K": 0}


def test_dependents_are_depends_on_reversed_plus_repaired_to_repair() -> None:
    deps = F.dependents(hand_graph())
    assert {k: sorted(v) for k, v in deps.items()} == {
        "L": ["K", "R", "S1", "S2"], "S1": ["R", "S2"], "S2": ["C"], "C": [], "R": [], "K": []}


def test_used_by_counts_are_the_direct_users_of_the_argument() -> None:
    """A repair replaces a claim; it does not use it: the count is the graph's "used by N"."""
    assert F.used_by_counts(hand_graph()) == USED_BY


def test_ancestors_and_served_conclusions() -> None:
    es = hand_graph()
    assert F.ancestors(es) == {"L": set(), "S1": {"L"}, "S2": {"L", "S1"}, "C": {"L", "S1", "S2"},
                               "R": {"L", "S1"}, "K": {"L"}}
    assert F.serves(es, "S1") == ["C"]
    assert F.serves(es, "L") == ["C"]
    assert F.serves(es, "K") == []
    assert F.serves(es, "C") == []


def test_theorem_graph_nodes_edges_and_used_by_labels() -> None:
    es = hand_graph()
    g = G.theorem_graph(es, "t", "Theorem T")
    assert g["own"] == ["S1", "S2", "C", "R", "K"]
    assert g["nodes"] == ["L", "S1", "S2", "C", "R", "K"]   # L drawn dashed: another theorem's
    assert sorted(map(tuple, g["edges"])) == sorted([("L", "S1"), ("L", "S2"), ("S1", "S2"), ("S2", "C"),
                                                     ("L", "R"), ("L", "K"), ("S1", "R")])
    labels = dict(re.findall(r'class="pg-l1"[^>]*>([^<]+)</text><text[^>]*class="pg-l2">([^<]+)</text>', g["svg"]))
    verdicts = {e["id"]: e["verdict"] for e in es}
    assert labels == {i: f"{verdicts[i]} · used by {n}" for i, n in USED_BY.items()}
    # the red edges leave flagged claims: S1 -> S2 and S1 -> R (nothing leaves C or K)
    assert g["svg"].count('class="pg-e1"') == 2
    assert g["svg"].count('class="pg-e0"') == 5
    assert g["svg"].count('stroke-dasharray="4 3"') == 1


def test_theorem_graph_of_one_part() -> None:
    es = hand_graph()
    proof = G.theorem_graph(es, "t", "Theorem T", ["proof"])
    assert proof["own"] == ["S1", "S2", "C"] and proof["nodes"] == ["L", "S1", "S2", "C"]
    assert sorted(map(tuple, proof["edges"])) == [("L", "S1"), ("L", "S2"), ("S1", "S2"), ("S2", "C")]
    repairs = G.theorem_graph(es, "t", "Theorem T", ["repairs"])
    assert repairs["own"] == ["R"] and repairs["nodes"] == ["L", "R"]
    assert repairs["edges"] == [["L", "R"]]   # the repaired S1 is drawn in another part
    remarks = G.theorem_graph(es, "t", "Theorem T", ["remarks"])
    assert remarks["own"] == ["K"] and remarks["edges"] == [["L", "K"]]
    assert [G.part_of(e) for e in es] == ["proof", "proof", "proof", "proof", "repairs", "remarks"]


def test_registry_used_by_agrees_with_the_findings_count() -> None:
    """The registry's ``used_by`` and the findings' count read the same edges."""
    from gpc_verify.claims.registry import Claim, Paper, Registry, Theorem
    from gpc_verify.core.verdict import Kind

    claims = tuple(Claim(e["id"], e["theorem"], e["role"], e["origin"], Kind(e["kind"]), e["location"],
                         e["statement_text"], "", "m", tuple(e["depends_on"]), tuple(e["repairs"]))
                   for e in hand_graph())
    reg = Registry(Paper("p", "t", ("a",), "s", "", ()), (Theorem("model", "M"), Theorem("t", "T")), claims)
    assert {c.id: len(reg.used_by(c.id)) for c in claims} == USED_BY
    assert reg.serves("S1") == ("C",) and reg.serves("K") == ()
