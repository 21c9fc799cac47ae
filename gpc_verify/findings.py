"""Findings, not obligations: refuted and inconclusive claims grouped by root cause, with a
severity computed from the claims' dependency graph and the verdicts.

The graph is the claim registry's (``depends_on``: the claims an argument uses; ``repairs``: the
paper claims a suite statement replaces), as carried by every ledger entry. A claim is *flagged*
when its verdict is refuted or inconclusive.

Root causes
    A flagged claim is a *root* when no claim it depends on directly is flagged. A failure explains
    another along chains of flagged claims only (a claim that holds stops the chain). Every other
    flagged claim is put in the finding of the first root, in ledger order, that explains it, so
    every flagged claim is in exactly one finding. A suite statement that repairs a claim rests on
    the claim it repairs. Flagged remarks that are roots explaining nothing further, of one theorem
    and resting on the same claims (sub-claims of one sentence of the paper), make one finding.

Severity (:data:`SEVERITY_RULE`, stated in the report)
    ``conclusion-false`` when the finding holds a flagged conclusion of a theorem or corollary;
    otherwise ``wrong-remark`` when every flagged paper claim in it is a remark (text outside the
    theorems); otherwise ``slip`` when every flagged paper claim in it has a suite repair that is
    proved or holds (false as typeset, true under the correction); otherwise ``proof-gap`` (a step
    fails; the conclusions it serves are not refuted by it -- they hold, or fall for another root
    cause, which is then its own finding).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from typing import Any

SEVERITIES = ("conclusion-false", "proof-gap", "wrong-remark", "slip")
"""Most severe first; ``report.json`` lists the findings in this order."""

FLAGGED = ("refuted", "inconclusive")
SURVIVES = ("proved", "holds")

SEVERITY_RULE = (
    "Findings group the refuted and inconclusive (flagged) claims by root cause: a root is a flagged "
    "claim none of whose direct dependencies is flagged; a failure explains another only along a chain "
    "of flagged claims, and every other flagged claim joins the finding of the first root (in ledger "
    "order) that explains it. Severity is computed, not assigned: conclusion-false "
    "when the finding contains a refuted or inconclusive conclusion of a theorem or corollary; "
    "wrong-remark when all its flagged paper claims are remarks made outside the theorems; slip when "
    "each of its flagged paper claims has a suite repair that is proved or holds (false as typeset, "
    "true under the evident correction); proof-gap otherwise (a step fails while the conclusions it "
    "serves are not refuted by it).")

SEVERITY_WORDS = {"conclusion-false": "conclusion false", "proof-gap": "proof gap",
                  "wrong-remark": "wrong remark", "slip": "slip", "holds": "holds", "proved": "proved",
                  "inconclusive": "inconclusive"}


# --------------------------------------------------------------------------------------
# the graph
# --------------------------------------------------------------------------------------


def dependents(entries: Sequence[dict[str, Any]]) -> dict[str, list[str]]:
    """``id -> ids whose argument uses it`` (``depends_on`` reversed), plus ``repaired -> repair``."""
    known = {e["id"] for e in entries}
    out: dict[str, list[str]] = {e["id"]: [] for e in entries}
    for e in entries:
        for d in e.get("depends_on", ()):
            if d in known:
                out[d].append(e["id"])
        for r in e.get("repairs", ()):
            if r in known:
                out[r].append(e["id"])
    return out


def ancestors(entries: Sequence[dict[str, Any]]) -> dict[str, set[str]]:
    """``id -> every claim it rests on`` (transitive ``depends_on``; a repair rests on what it repairs)."""
    by_id = {e["id"]: e for e in entries}
    parents = {e["id"]: [d for d in (*e.get("depends_on", ()), *e.get("repairs", ())) if d in by_id]
               for e in entries}
    memo: dict[str, set[str]] = {}

    def anc(i: str, trail: frozenset[str] = frozenset()) -> set[str]:
        if i in memo:
            return memo[i]
        acc: set[str] = set()
        for p in parents[i]:
            if p in trail:  # the registry is acyclic; a malformed toy graph must not loop
                continue
            acc.add(p)
            acc |= anc(p, trail | {i})
        memo[i] = acc
        return acc

    return {i: anc(i) for i in by_id}


def serves(entries: Sequence[dict[str, Any]], claim_id: str) -> list[str]:
    """Conclusions whose argument uses ``claim_id`` (directly or through other claims)."""
    anc = ancestors(entries)
    return [e["id"] for e in entries if e.get("role") == "conclusion" and claim_id in anc[e["id"]]]


def used_by_counts(entries: Sequence[dict[str, Any]]) -> dict[str, int]:
    """``id -> number of claims whose argument uses it directly`` (the graph's "used by N")."""
    return {i: len(set(v)) for i, v in dependents(entries).items()}


# --------------------------------------------------------------------------------------
# grouping and severity
# --------------------------------------------------------------------------------------


def flagged_parents(entries: Sequence[dict[str, Any]]) -> dict[str, list[str]]:
    """``id -> the flagged claims it rests on directly`` (``depends_on``, and for a suite repair the
    claims it repairs), for every flagged claim."""
    by_id = {e["id"]: e for e in entries}
    flagged = {e["id"] for e in entries if e["verdict"] in FLAGGED}
    return {i: [d for d in (*by_id[i].get("depends_on", ()), *by_id[i].get("repairs", ())) if d in flagged]
            for i in flagged}


def root_cause_groups(entries: Sequence[dict[str, Any]]) -> list[tuple[str, list[str]]]:
    """``[(root id, [member ids in ledger order])]``: every flagged claim in exactly one group.

    A failure explains another only along a chain of flagged claims: a claim that holds (say, a
    cost bound re-proved by another argument) stops the chain.
    """
    order = {e["id"]: k for k, e in enumerate(entries)}
    by_id = {e["id"]: e for e in entries}
    parents = flagged_parents(entries)
    flagged = [e["id"] for e in entries if e["id"] in parents]
    memo: dict[str, list[str]] = {}

    def roots_of(i: str, trail: frozenset[str] = frozenset()) -> list[str]:
        if i in memo:
            return memo[i]
        ps = [p for p in parents[i] if p not in trail]
        if not ps:
            res = [i]
        else:
            res = sorted({r for p in ps for r in roots_of(p, trail | {i})}, key=order.__getitem__)
        memo[i] = res
        return res

    roots = [i for i in flagged if roots_of(i) == [i]]
    has_children = {p for i in flagged for p in parents[i]}
    # remarks of one theorem resting on the same claims, explaining nothing further: sub-claims of
    # one sentence of the paper, one finding
    merged: dict[str, str] = {}
    for k, r in enumerate(roots):
        e = by_id[r]
        if e.get("role") != "remark" or r in has_children or not e.get("depends_on"):
            continue
        key = (e["theorem"], tuple(sorted(e["depends_on"])))
        for r2 in roots[:k]:
            e2 = by_id[r2]
            if (r2 not in merged and r2 not in has_children and e2.get("role") == "remark"
                    and (e2["theorem"], tuple(sorted(e2.get("depends_on", ())))) == key):
                merged[r] = r2
                break
    groups: dict[str, list[str]] = {r: [] for r in roots if r not in merged}
    for i in flagged:
        r = roots_of(i)[0]
        groups[merged.get(r, r)].append(i)
    return [(r, sorted(m, key=order.__getitem__)) for r, m in sorted(groups.items(), key=lambda kv: order[kv[0]])]


def repairs_of(entries: Sequence[dict[str, Any]], claim_id: str) -> list[dict[str, Any]]:
    """The suite statements that repair ``claim_id`` (``repairs = [...]`` naming it)."""
    return [e for e in entries if claim_id in e.get("repairs", ())]


def severity(entries: Sequence[dict[str, Any]], members: Iterable[str]) -> str:
    """The severity of one finding (see :data:`SEVERITY_RULE`)."""
    by_id = {e["id"]: e for e in entries}
    flagged = [by_id[m] for m in members if by_id[m]["verdict"] in FLAGGED]
    if any(e.get("role") == "conclusion" for e in flagged):
        return "conclusion-false"
    paper = [e for e in flagged if e.get("origin", "paper") == "paper"] or flagged
    if all(e.get("role") == "remark" for e in paper):
        return "wrong-remark"
    if all(any(r["verdict"] in SURVIVES for r in repairs_of(entries, e["id"])) for e in paper):
        return "slip"
    return "proof-gap"


# --------------------------------------------------------------------------------------
# findings and headline
# --------------------------------------------------------------------------------------


def finding_id(root: str) -> str:
    """The stable id of the finding whose root cause is ``root`` (``F-T1.V-continuity``)."""
    return f"F-{root}"


def _one_line(text: str, limit: int = 220) -> str:
    text = re.sub(r"\s+", " ", text or "").strip()
    return text if len(text) <= limit else text[: limit - 1].rstrip() + "…"


_SENTENCE_END = re.compile(r"(?<!i\.e\.)(?<!e\.g\.)(?<=[.;])\s+(?=[A-Z(])")
_PAPER_PREFIX = re.compile(r"^(The paper( states that)?:?\s*|Sub-claim \([^)]*\):\s*)", re.IGNORECASE)


def claim_title(entry: dict[str, Any], limit: int = 150) -> str:
    """The claim that fails, in one sentence: the first sentence of its statement."""
    text = _PAPER_PREFIX.sub("", re.sub(r"\s+", " ", entry.get("statement_text") or "").strip())
    first = _SENTENCE_END.split(text, maxsplit=1)[0] if text else entry["id"]
    first = first[:1].upper() + first[1:]
    return _one_line(first, limit)


def counterexample_line(entry: dict[str, Any]) -> str:
    """The counterexample of one obligation in one line: its summary and, for a simulated one,
    the spec it came from."""
    ce = (entry.get("evidence") or {}).get("counterexample") or {}
    where = ce.get("spec_path")
    line = _one_line(entry.get("summary") or entry.get("statement_text", ""))
    return f"{line} (spec {where})" if where else line


def build_findings(entries: Sequence[dict[str, Any]], labels: dict[str, str],
                   commands: dict[str, list[dict[str, str]]] | None = None) -> list[dict[str, Any]]:
    """The findings of a ledger run, ordered by severity.

    Parameters
    ----------
    entries : sequence of dict
        Ledger entries (``ObligationResult.to_json()``), with ``role``, ``origin``, ``depends_on``,
        ``repairs``.
    labels : dict
        Theorem key -> printed label.
    commands : dict, optional
        Obligation id -> reproduction commands (``{"command", "expect"}``), best first; the finding
        takes the first command of its members (conclusions first, then the root, then the rest).

    Returns
    -------
    list of dict
        ``id``, ``title``, ``severity``, ``obligations``, ``root``, ``claim`` (the root's id,
        theorem, location, text), ``counterexample`` (one line), ``reproduce`` (a shell command),
        ``reproduce_expect`` (what its output states), ``conclusions`` (flagged conclusions in it),
        ``theorems``, ``repair`` (a suite repair of the root that is proved or holds, or ``None``),
        ``anchor``.
    """
    commands = commands or {}
    by_id = {e["id"]: e for e in entries}
    order = {e["id"]: k for k, e in enumerate(entries)}
    out: list[dict[str, Any]] = []
    for root, members in root_cause_groups(entries):
        r = by_id[root]
        conclusions = [m for m in members if by_id[m].get("role") == "conclusion"]
        preferred = [*conclusions, root, *[m for m in members if m not in conclusions and m != root]]
        cmd = next((c for m in preferred for c in commands.get(m, [])), None)
        ce_member = next((m for m in preferred if (by_id[m].get("evidence") or {}).get("counterexample")), root)
        good = [x for x in repairs_of(entries, root) if x["verdict"] in SURVIVES]
        if not good:
            good = [x for m in members for x in repairs_of(entries, m) if x["verdict"] in SURVIVES]
        repair = None
        if good:
            g = good[0]
            repair = {"id": g["id"], "repairs": list(g.get("repairs", ())), "verdict": g["verdict"],
                      "text": _one_line(g.get("statement_text", ""), 400), "location": g.get("location", "")}
        # every other surviving suite statement about the same claims: the further repairs and the
        # boundary of validity of the original (e.g. the consensus threshold under the reset rule)
        chosen = repair["id"] if repair else None
        every = {x["id"]: x for m in (root, *members) for x in repairs_of(entries, m) if x["verdict"] in SURVIVES}
        also = [{"id": x["id"], "verdict": x["verdict"], "text": _one_line(x.get("statement_text", ""), 300)}
                for i, x in every.items() if i != chosen]
        sev = severity(entries, members)
        out.append({
            "id": finding_id(root),
            "title": claim_title(r),
            "severity": sev,
            "obligations": list(members),
            "root": root,
            "claim": {"id": root, "theorem": r["theorem"], "label": labels.get(r["theorem"], r["theorem"]),
                      "location": r["location"], "text": _one_line(r.get("statement_text", ""), 400)},
            "counterexample": counterexample_line(by_id[ce_member]),
            "counterexample_of": ce_member,
            "reproduce": cmd["command"] if cmd else None,
            "reproduce_expect": cmd["expect"] if cmd else None,
            "reproduce_of": cmd.get("obligation") if cmd else None,
            "conclusions": conclusions,
            "theorems": sorted({by_id[m]["theorem"] for m in members},
                               key=lambda t: list(labels).index(t) if t in labels else 99),
            "repair": repair,
            "also_repairs": also,
            "anchor": f"finding-{re.sub(r'[^A-Za-z0-9_-]', '-', root)}",
        })
    rank = {s: k for k, s in enumerate(SEVERITIES)}
    out.sort(key=lambda f: (rank[f["severity"]], -len(f["conclusions"]), order[f["root"]]))
    return out


def theorem_verdicts(entries: Sequence[dict[str, Any]], findings: Sequence[dict[str, Any]],
                     labels: dict[str, str]) -> list[dict[str, Any]]:
    """One verdict line per theorem and corollary (the report's headline).

    The verdict is the most severe severity of the findings touching the theorem's own claims
    (``conclusion-false`` only through its own conclusions), else ``proved`` when every claim of
    the theorem is proved, else ``holds``. The line names what fails (the summary of the
    theorem's top conclusion, i.e. the one no other of its conclusions uses), the root cause, and
    what survives.
    """
    anc = ancestors(entries)
    of = {m: f for f in findings for m in f["obligations"]}
    rank = {s: k for k, s in enumerate(SEVERITIES)}
    out: list[dict[str, Any]] = []
    for key, label in labels.items():
        own = [e for e in entries if e["theorem"] == key]
        concl = [e for e in own if e.get("role") == "conclusion"]
        if not concl:
            continue
        top = [c for c in concl if not any(c["id"] in anc[o["id"]] for o in concl if o is not c)] or concl
        flagged = [e for e in own if e["verdict"] in FLAGGED]
        fs = {of[e["id"]]["id"]: of[e["id"]] for e in flagged if e["id"] in of}
        sevs: list[str] = ["conclusion-false"] if any(c["verdict"] in FLAGGED for c in concl) else []
        sevs += [f["severity"] for f in fs.values() if f["severity"] != "conclusion-false"]
        if sevs:
            verdict = min(sevs, key=rank.__getitem__)
        else:
            verdict = "proved" if all(e["verdict"] == "proved" for e in own) else "holds"
        failed_c = [c for c in concl if c["verdict"] in FLAGGED]
        surviving = [c for c in concl if c["verdict"] in SURVIVES]
        if verdict == "conclusion-false":
            t = top[0]
            what = _one_line(re.sub(rf"^{re.escape(label)}\s*:\s*", "", t.get("summary") or ""), 160)
            causes = list(dict.fromkeys(of[c["id"]]["id"] for c in failed_c if c["id"] in of))
            detail = what
            if causes:
                where = [next(f"{f['claim']['location']} ({f['root']})" for f in findings if f["id"] == c)
                         for c in causes]
                detail += f". Root cause{'s' if len(causes) > 1 else ''}: " + "; ".join(where) + " refuted"
            line = f"{label} — conclusion false: {detail}"
            finding_ids = causes
        elif verdict in SEVERITIES:
            names = ", ".join(f"{f['id']}" for f in fs.values())
            keep = "; ".join(_one_line(c.get("summary") or c["id"], 80) for c in surviving)
            detail = (f"{len(flagged)} claim(s) of the text fail ({names}); the conclusions stand: "
                      f"{keep or 'none stated'}")
            line = f"{label} — {SEVERITY_WORDS[verdict]}: {detail}"
            finding_ids = list(fs)
        else:
            detail = f"every conclusion and step checked ({len(own)} obligations)"
            line = f"{label} — {verdict}: {detail}"
            finding_ids = []
        out.append({"theorem": key, "label": label, "verdict": verdict, "line": line, "detail": detail,
                    "findings": finding_ids, "conclusions": [c["id"] for c in concl],
                    "failed": [c["id"] for c in failed_c], "surviving": [c["id"] for c in surviving]})
    return out
