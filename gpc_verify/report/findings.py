"""Findings, not obligations: the paper's refuted and inconclusive claims grouped by root cause,
with a severity computed from the claims' dependency graph and the verdicts; and, apart from them,
the limits of the audit (the suite's own statements that are refuted or undecided).

The graph is the claim registry's (``depends_on``: the claims an argument uses; ``repairs``: the
paper claims a suite statement replaces; ``corrected_by``: the claims that state a claim's evident
correction; ``part_of``: the claim whose sentence a claim is a conjunct of), as carried by every
ledger entry. A claim is *flagged* when its verdict is refuted or inconclusive.

The paper's, not the suite's
    Only claims of the paper (``origin = "paper"``) make findings. A flagged statement of the
    suite (a candidate repair that is refuted, a check of the suite's own design that is
    undecided, a reading the suite adds) says nothing about the paper: it is listed among the
    limits of the audit (:func:`audit_limits`), and a refuted candidate repair is shown beside the
    finding it was meant to repair as "candidate, refuted", never as a repair.

Root causes
    A flagged paper claim is a *root* when no claim it depends on directly is flagged. A failure
    explains another along chains of flagged claims only (a claim that holds stops the chain).
    Every other flagged claim is put in the finding of the first root, in ledger order, that
    explains it, so every flagged paper claim is in exactly one finding. Roots that share one root
    cause make one finding: a flagged part of a flagged sentence (``part_of``) joins the finding
    of the whole, and flagged remarks that are roots explaining nothing further, of one theorem
    and resting on the same claims (sub-claims of one sentence of the paper), make one finding.
    A merged finding is named after its most decisive member (a refuted claim before an
    inconclusive one): the part of the sentence that is false.

Severity (:data:`SEVERITY_RULE`, stated in the report)
    ``conclusion-false`` when the finding holds a flagged conclusion of a theorem or corollary;
    otherwise ``slip`` when every flagged paper claim in it has an evident correction that the
    suite proves (a ``corrected_by`` claim that is proved; for a claim that is not a remark, also
    a suite repair that is proved): false as typeset, true under the correction;
    otherwise ``wrong-remark`` when every flagged paper claim in it is a remark (text outside the
    theorems); otherwise ``proof-gap`` (a step fails; the conclusions it serves are not refuted by
    it -- they hold, or fall for another root cause, which is then its own finding).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from typing import Any

from gpc_verify.claims.registry import Origin, Role

SEVERITIES = ("conclusion-false", "proof-gap", "wrong-remark", "slip")
"""Most severe first; ``report.json`` lists the findings in this order."""

FLAGGED = ("refuted", "inconclusive")
SURVIVES = ("proved", "holds")

SEVERITY_RULE = (
    "Findings group the refuted and inconclusive (flagged) claims of the paper by root cause; the "
    "suite's own flagged statements (refuted candidate repairs, undecided checks of its own design) "
    "are never findings: they are listed as the limits of this audit. A root is a flagged claim none "
    "of whose direct dependencies is flagged; a failure explains another only along a chain "
    "of flagged claims, and every other flagged claim joins the finding of the first root (in ledger "
    "order) that explains it. Roots sharing one root cause make one finding (a flagged part of a "
    "sentence joins the finding of the whole; sub-claims of one remark make one finding), named after "
    "its most decisive member, the part that is false. Severity is computed, not assigned: "
    "conclusion-false when the finding contains a refuted or inconclusive conclusion of a theorem or "
    "corollary; slip when each of its flagged paper claims has an evident correction the suite proves "
    "(a stated correction or, for a claim that is not a remark, a suite repair, that is proved): false as "
    "typeset, true under the correction; wrong-remark when all its flagged "
    "paper claims are remarks made outside the theorems; proof-gap otherwise (a step fails while the "
    "conclusions it serves are not refuted by it).")

SEVERITY_WORDS = {"conclusion-false": "conclusion false", "proof-gap": "proof gap",
                  "wrong-remark": "wrong remark", "slip": "slip", "holds": "holds", "proved": "proved",
                  "inconclusive": "inconclusive"}

CANDIDATE_REFUTED = "candidate, refuted"
"""How a suite repair that comes out refuted is shown: a candidate, never a repair."""

LIMIT_KINDS = (CANDIDATE_REFUTED, "candidate, undecided", "suite reading, refuted", "suite check, refuted",
               "suite check, undecided")
"""The kinds of the limits of the audit (a suite statement that is refuted or inconclusive)."""


def is_paper(entry: dict[str, Any]) -> bool:
    """Whether the claim is the paper's (``origin = "paper"``, the default) and not the suite's."""
    return entry.get("origin", Origin.PAPER) == Origin.PAPER


def paper_flagged(entries: Sequence[dict[str, Any]]) -> list[str]:
    """The ids of the paper's flagged claims, in ledger order (what the findings partition)."""
    return [e["id"] for e in entries if e["verdict"] in FLAGGED and is_paper(e)]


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
    return [e["id"] for e in entries if e.get("role") == Role.CONCLUSION and claim_id in anc[e["id"]]]


def used_by_counts(entries: Sequence[dict[str, Any]]) -> dict[str, int]:
    """``id -> number of claims whose argument uses it directly`` (the graph's "used by N"): the
    ``depends_on`` edges only; a repair replaces the claim it repairs, it does not use it."""
    known = {e["id"] for e in entries}
    users: dict[str, set[str]] = {e["id"]: set() for e in entries}
    for e in entries:
        for d in e.get("depends_on", ()):
            if d in known:
                users[d].add(e["id"])
    return {i: len(v) for i, v in users.items()}


# --------------------------------------------------------------------------------------
# grouping and severity
# --------------------------------------------------------------------------------------


def flagged_parents(entries: Sequence[dict[str, Any]]) -> dict[str, list[str]]:
    """``id -> the flagged paper claims it rests on directly`` (``depends_on``), for every flagged
    claim of the paper; the suite's statements take no part (they are never findings)."""
    by_id = {e["id"]: e for e in entries}
    flagged = set(paper_flagged(entries))
    return {i: [d for d in by_id[i].get("depends_on", ()) if d in flagged] for i in flagged}


_DECISIVE = {"refuted": 0, "inconclusive": 1}


def root_cause_groups(entries: Sequence[dict[str, Any]]) -> list[tuple[str, list[str]]]:
    """``[(root id, [member ids in ledger order])]``: every flagged paper claim in exactly one group.

    A failure explains another only along a chain of flagged claims: a claim that holds (say, a
    cost bound re-proved by another argument) stops the chain. Roots sharing one root cause are
    merged (a part with its flagged whole, the sub-claims of one remark), and a merged group is
    named after its most decisive root (refuted before inconclusive, then ledger order).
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
    # union of roots that share one root cause; each class is one finding
    cls: dict[str, str] = {r: r for r in roots}

    def find(r: str) -> str:
        while cls[r] != r:
            r = cls[r]
        return r

    def join(a: str, b: str) -> None:
        ra, rb = find(a), find(b)
        if ra != rb:
            cls[max(ra, rb, key=order.__getitem__)] = min(ra, rb, key=order.__getitem__)

    # a flagged part of a sentence whose whole is flagged: the whole's root cause
    for r in roots:
        whole = by_id[r].get("part_of")
        if whole in parents:
            for w in roots_of(whole):
                join(r, w)
    # remarks of one theorem resting on the same claims, explaining nothing further: sub-claims of
    # one sentence of the paper, one finding
    for k, r in enumerate(roots):
        e = by_id[r]
        if e.get("role") != Role.REMARK or r in has_children or not e.get("depends_on"):
            continue
        key = (e["theorem"], tuple(sorted(e["depends_on"])))
        for r2 in roots[:k]:
            e2 = by_id[r2]
            if (r2 not in has_children and e2.get("role") == Role.REMARK
                    and (e2["theorem"], tuple(sorted(e2.get("depends_on", ())))) == key):
                join(r, r2)
                break
    members: dict[str, list[str]] = {}
    for i in flagged:
        members.setdefault(find(roots_of(i)[0]), []).append(i)
    out = []
    for rep, ms in members.items():
        cands = [r for r in roots if find(r) == rep]
        # the most decisive member names the finding; a whole before its parts, then ledger order
        name = min(cands, key=lambda r: (_DECISIVE.get(by_id[r]["verdict"], 2), bool(by_id[r].get("part_of")),
                                         order[r]))
        out.append((name, sorted(ms, key=order.__getitem__)))
    return sorted(out, key=lambda kv: order[kv[0]])


def repairs_of(entries: Sequence[dict[str, Any]], claim_id: str) -> list[dict[str, Any]]:
    """The suite statements that repair ``claim_id`` (``repairs = [...]`` naming it)."""
    return [e for e in entries if claim_id in e.get("repairs", ())]


def corrections_of(entries: Sequence[dict[str, Any]], claim_id: str) -> list[dict[str, Any]]:
    """The claims that state the evident correction of ``claim_id`` (its ``corrected_by``)."""
    by_id = {e["id"]: e for e in entries}
    own = by_id.get(claim_id, {})
    return [by_id[c] for c in own.get("corrected_by", ()) if c in by_id]


def _corrected(entries: Sequence[dict[str, Any]], e: dict[str, Any]) -> bool:
    """Whether the suite proves an evident correction of the flagged claim ``e`` (see
    :data:`SEVERITY_RULE`): a stated correction that is proved, or for a claim that is not a remark
    a suite repair that is proved (a remark's repair is a restatement, not a correction; a repair
    that only holds numerically is evidence, not a proof that the correction is right)."""
    if any(c["verdict"] == "proved" for c in corrections_of(entries, e["id"])):
        return True
    return e.get("role") != Role.REMARK and any(r["verdict"] == "proved" for r in repairs_of(entries, e["id"]))


def severity(entries: Sequence[dict[str, Any]], members: Iterable[str]) -> str:
    """The severity of one finding (see :data:`SEVERITY_RULE`); suite statements among
    ``members`` are ignored (a finding is about the paper's claims)."""
    by_id = {e["id"]: e for e in entries}
    flagged = [by_id[m] for m in members if by_id[m]["verdict"] in FLAGGED]
    paper = [e for e in flagged if is_paper(e)]
    if not paper:
        raise ValueError(f"a finding needs a flagged claim of the paper, got {list(members)}")
    if any(e.get("role") == Role.CONCLUSION for e in paper):
        return "conclusion-false"
    if all(_corrected(entries, e) for e in paper):
        return "slip"
    if all(e.get("role") == Role.REMARK for e in paper):
        return "wrong-remark"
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


def _statement_row(e: dict[str, Any], limit: int = 400) -> dict[str, Any]:
    return {"id": e["id"], "verdict": e["verdict"], "text": _one_line(e.get("statement_text", ""), limit),
            "location": e.get("location", "")}


def build_findings(entries: Sequence[dict[str, Any]], labels: dict[str, str],
                   commands: dict[str, list[dict[str, str]]] | None = None) -> list[dict[str, Any]]:
    """The findings of a ledger run, ordered by severity: the paper's flagged claims only.

    Parameters
    ----------
    entries : sequence of dict
        Ledger entries (``ObligationResult.to_json()``), with ``role``, ``origin``, ``depends_on``,
        ``repairs``, ``corrected_by``, ``part_of``.
    labels : dict
        Theorem key -> printed label.
    commands : dict, optional
        Obligation id -> reproduction commands (``{"command", "expect"}``), best first; the finding
        takes the first command of its members (conclusions first, then the root, then the rest).

    Returns
    -------
    list of dict
        ``id``, ``title``, ``severity``, ``obligations`` (claims of the paper only), ``root``,
        ``claim`` (the root's id, theorem, location, text), ``counterexample`` (one line, from a
        refuted member when there is one), ``reproduce`` (a shell command), ``reproduce_expect``
        (what its output states), ``conclusions`` (flagged conclusions in it), ``undecided``
        (members that are inconclusive), ``theorems``, ``repair`` (an evident correction the suite
        proves, or a suite repair of the root that is proved or holds, or ``None``; ``kind`` says
        which), ``also_repairs``, ``candidates_refuted`` (suite repairs of its claims that came out
        refuted, shown as "candidate, refuted"), ``anchor``.
    """
    commands = commands or {}
    by_id = {e["id"]: e for e in entries}
    order = {e["id"]: k for k, e in enumerate(entries)}
    out: list[dict[str, Any]] = []
    for root, members in root_cause_groups(entries):
        r = by_id[root]
        conclusions = [m for m in members if by_id[m].get("role") == Role.CONCLUSION]
        preferred = [*conclusions, root, *[m for m in members if m not in conclusions and m != root]]
        cmd = next((c for m in preferred for c in commands.get(m, [])), None)
        with_ce = [m for m in preferred if (by_id[m].get("evidence") or {}).get("counterexample")]
        # decisive evidence first: a refuted member's counterexample, never an undecided one's
        ce_member = next((m for m in with_ce if by_id[m]["verdict"] == "refuted"),
                         next((m for m in preferred if by_id[m]["verdict"] == "refuted"), root))
        repair = None
        fixes = [x for m in (root, *members) for x in corrections_of(entries, m) if x["verdict"] == "proved"]
        if fixes:
            repair = {**_statement_row(fixes[0]), "kind": "correction",
                      "repairs": [m for m in (root, *members) if fixes[0] in corrections_of(entries, m)][:1]}
        else:
            good = [x for x in repairs_of(entries, root) if x["verdict"] in SURVIVES]
            if not good:
                good = [x for m in members for x in repairs_of(entries, m) if x["verdict"] in SURVIVES]
            if good:
                g = good[0]
                repair = {**_statement_row(g), "kind": "repair", "repairs": list(g.get("repairs", ()))}
        # every other surviving suite statement about the same claims: the further repairs and the
        # boundary of validity of the original (e.g. the consensus threshold under the reset rule)
        chosen = repair["id"] if repair else None
        every = {x["id"]: x for m in (root, *members) for x in repairs_of(entries, m) if x["verdict"] in SURVIVES}
        also = [{"id": x["id"], "verdict": x["verdict"], "text": _one_line(x.get("statement_text", ""), 300)}
                for i, x in every.items() if i != chosen]
        failed = {x["id"]: x for m in (root, *members) for x in repairs_of(entries, m) if x["verdict"] == "refuted"}
        candidates = [{**_statement_row(x, 300), "status": CANDIDATE_REFUTED,
                       "repairs": [m for m in x.get("repairs", ()) if m in members]}
                      for x in sorted(failed.values(), key=lambda x: order[x["id"]])]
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
            "undecided": [m for m in members if by_id[m]["verdict"] == "inconclusive"],
            "theorems": sorted({by_id[m]["theorem"] for m in members},
                               key=lambda t: list(labels).index(t) if t in labels else 99),
            "repair": repair,
            "also_repairs": also,
            "candidates_refuted": candidates,
            "anchor": f"finding-{re.sub(r'[^A-Za-z0-9_-]', '-', root)}",
        })
    rank = {s: k for k, s in enumerate(SEVERITIES)}
    out.sort(key=lambda f: (rank[f["severity"]], -len(f["conclusions"]), order[f["root"]]))
    return out


def limit_kind(entry: dict[str, Any]) -> str:
    """What a flagged suite statement is, in the words of :data:`LIMIT_KINDS`."""
    refuted = entry["verdict"] == "refuted"
    if entry.get("role") == Role.REPAIR:
        return CANDIDATE_REFUTED if refuted else "candidate, undecided"
    if entry.get("role") == Role.REMARK and refuted:
        return "suite reading, refuted"  # a reading of the paper's text the suite adds, not the paper's claim
    return "suite check, refuted" if refuted else "suite check, undecided"


def audit_limits(entries: Sequence[dict[str, Any]], labels: dict[str, str]) -> list[dict[str, Any]]:
    """The limits of this audit: the suite's own statements that are refuted or inconclusive.

    They are not findings about the paper (a suite design without a strict margin, a candidate
    repair that fails, a reading the suite adds); each row says what it is and what it was about.

    Returns
    -------
    list of dict
        In ledger order: ``id``, ``theorem``, ``label``, ``verdict``, ``kind`` (one of
        :data:`LIMIT_KINDS`), ``role``, ``location``, ``text``, ``summary``, ``about`` (the paper
        claims it repairs, if any), ``anchor``.
    """
    out = []
    for e in entries:
        if e["verdict"] not in FLAGGED or is_paper(e):
            continue
        out.append({"id": e["id"], "theorem": e["theorem"], "label": labels.get(e["theorem"], e["theorem"]),
                    "verdict": e["verdict"], "kind": limit_kind(e), "role": e.get("role", Role.STEP.value),
                    "location": e.get("location", ""), "text": _one_line(e.get("statement_text", ""), 300),
                    "summary": _one_line(e.get("summary", ""), 300), "about": list(e.get("repairs", ())),
                    "anchor": f"limit-{re.sub(r'[^A-Za-z0-9_-]', '-', e['id'])}"})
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
        concl = [e for e in own if e.get("role") == Role.CONCLUSION]
        if not concl:
            continue
        top = [c for c in concl if not any(c["id"] in anc[o["id"]] for o in concl if o is not c)] or concl
        flagged = [e for e in own if e["verdict"] in FLAGGED and is_paper(e)]
        fs = {of[e["id"]]["id"]: of[e["id"]] for e in flagged if e["id"] in of}
        sevs: list[str] = ["conclusion-false"] if any(c["verdict"] in FLAGGED and is_paper(c) for c in concl) else []
        sevs += [f["severity"] for f in fs.values() if f["severity"] != "conclusion-false"]
        if sevs:
            verdict = min(sevs, key=rank.__getitem__)
        else:
            verdict = "proved" if all(e["verdict"] == "proved" for e in own) else "holds"
        failed_c = [c for c in concl if c["verdict"] in FLAGGED and is_paper(c)]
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
