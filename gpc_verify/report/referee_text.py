"""Text helpers of the referee report: sentences, clauses, identifiers, numbers and values.

The referee report (:mod:`gpc_verify.report.referee`) quotes the paper of Xi et al. and the
suite's evidence in prose: :func:`sentences` and :func:`clauses` cut statements without breaking
abbreviations (``eq.``, ``i.e.``) or math; :class:`Ids` keeps the suite's identifiers out of the
prose (they appear in the appendix only); :func:`num` and :func:`value` write numbers, vectors and
matrices of a counterexample the way a referee would.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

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
