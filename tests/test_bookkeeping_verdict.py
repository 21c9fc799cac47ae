"""The verdict vocabulary's bookkeeping against tables written by hand: conjunctions of every pair of
verdicts (with their scopes), numeric verdicts from counts at each boundary, and the numbers a
"passes within tolerance only" detail prints."""

from __future__ import annotations

import re

import pytest

from gpc_verify.core.verdict import (
    Evidence,
    Outcome,
    Scope,
    Verdict,
    check_ge,
    check_gt,
    check_le,
    check_lt,
    conjoin,
    strength,
    verdict_from_counts,
)

P, H, R, I = Verdict.PROVED, Verdict.HOLDS, Verdict.REFUTED, Verdict.INCONCLUSIVE
G, N = Scope.GENERAL, Scope.INSTANCES

# the five ranks of a verdict with its scope, weakest first
KINDS = {"refuted": (R, N), "inconclusive": (I, None), "holds": (H, N), "proved-inst": (P, N), "proved": (P, G)}

# conjunction of two required parts: the weakest, written out pair by pair
TABLE = {
    "refuted":      {"refuted": "refuted", "inconclusive": "refuted", "holds": "refuted",
                     "proved-inst": "refuted", "proved": "refuted"},
    "inconclusive": {"refuted": "refuted", "inconclusive": "inconclusive", "holds": "inconclusive",
                     "proved-inst": "inconclusive", "proved": "inconclusive"},
    "holds":        {"refuted": "refuted", "inconclusive": "inconclusive", "holds": "holds",
                     "proved-inst": "holds", "proved": "holds"},
    "proved-inst":  {"refuted": "refuted", "inconclusive": "inconclusive", "holds": "holds",
                     "proved-inst": "proved-inst", "proved": "proved-inst"},
    "proved":       {"refuted": "refuted", "inconclusive": "inconclusive", "holds": "holds",
                     "proved-inst": "proved-inst", "proved": "proved"},
}


def out(kind: str, tag: str = "") -> Outcome:
    v, sc = KINDS[kind]
    return Outcome(v, Evidence(method=f"m-{kind}{tag}", cases=2), f"{kind}{tag}", scope=sc,
                   instances=[f"{kind}{tag}-1", f"{kind}{tag}-2"] if sc == N else [])


def kind_of(o: Outcome) -> str:
    return next(k for k, (v, sc) in KINDS.items() if o.verdict == v and o.resolved_scope() == sc)


def test_strength_ranks_the_five_kinds_in_order() -> None:
    assert [strength(v, sc) for v, sc in KINDS.values()] == [0, 1, 2, 3, 4]
    assert strength(P, None) == 3 and strength(H, G) == 2 and strength(R, G) == 0


@pytest.mark.parametrize("a", list(KINDS))
@pytest.mark.parametrize("b", list(KINDS))
def test_conjoin_keeps_the_weakest_required_part(a: str, b: str) -> None:
    c = conjoin({"first": out(a, "A"), "second": out(b, "B")}, "conj")
    assert kind_of(c) == TABLE[a][b]
    weakest = "first" if TABLE[a][b] == a else "second"
    assert c.evidence.details["weakest_required_part"] == weakest
    # the instances of an instances-scoped conjunction are those of its instance-scoped parts
    if c.resolved_scope() == N:
        inst = [(k, x) for k, x in (("first", a), ("second", b)) if KINDS[x][1] == N]
        tags = {"first": "A", "second": "B"}
        prefix = (lambda k: "") if len(inst) == 1 else (lambda k: f"{k}: ")
        expected = [f"{prefix(k)}{x}{tags[k]}-{j}" for k, x in inst for j in (1, 2)]
        assert c.instances == expected
    else:
        assert c.instances == []


@pytest.mark.parametrize("a", list(KINDS))
@pytest.mark.parametrize("b", list(KINDS))
def test_an_optional_part_never_moves_the_verdict(a: str, b: str) -> None:
    c = conjoin({"req": out(a), "opt": out(b)}, "conj", optional=["opt"])
    assert kind_of(c) == a
    assert "opt (optional, does not affect the verdict): " in c.summary


# a cross-check of a required part: refuted while the part is established is a contradiction
# (inconclusive); refuted while the part is undecided is a counterexample (refuted)
CROSS = {
    "refuted":      {"refuted": "refuted", "inconclusive": "refuted", "holds": "refuted",
                     "proved-inst": "refuted", "proved": "refuted"},
    "inconclusive": {"refuted": "refuted", "inconclusive": "inconclusive", "holds": "inconclusive",
                     "proved-inst": "inconclusive", "proved": "inconclusive"},
    "holds":        {"refuted": "inconclusive", "inconclusive": "holds", "holds": "holds",
                     "proved-inst": "holds", "proved": "holds"},
    "proved-inst":  {"refuted": "inconclusive", "inconclusive": "proved-inst", "holds": "proved-inst",
                     "proved-inst": "proved-inst", "proved": "proved-inst"},
    "proved":       {"refuted": "inconclusive", "inconclusive": "proved", "holds": "proved",
                     "proved-inst": "proved", "proved": "proved"},
}


@pytest.mark.parametrize("a", list(KINDS))
@pytest.mark.parametrize("b", list(KINDS))
def test_a_cross_check_only_contradicts_or_refutes(a: str, b: str) -> None:
    c = conjoin({"req": out(a), "xc": out(b)}, "conj", cross_checks=["xc"])
    assert kind_of(c) == CROSS[a][b]
    conflict = a in ("holds", "proved-inst", "proved") and b == "refuted"
    assert ("conflict" in c.evidence.details) is conflict
    assert ("CONFLICT" in c.summary) is conflict


def test_conjunction_with_no_required_part_is_inconclusive() -> None:
    assert conjoin({}, "m").verdict == I
    assert conjoin({"o": out("proved")}, "m", optional=["o"]).verdict == I
    assert conjoin({"x": out("proved")}, "m", cross_checks=["x"]).verdict == I
    assert conjoin({"x": out("refuted")}, "m", cross_checks=["x"]).verdict == R


def test_conjunction_evidence_sums_counted_parts_and_takes_the_first_counterexample() -> None:
    a = Outcome(R, Evidence(method="a", cases=3, failures=1, tolerance=1e-9, seed=5, counterexample={"x": 1}))
    b = Outcome(R, Evidence(method="b", cases=4, failures=2, tolerance=1e-6, counterexample={"x": 2}))
    o = Outcome(R, Evidence(method="o", cases=100, failures=50, tolerance=1.0, counterexample={"x": 3}))
    c = conjoin({"o": o, "a": a, "b": b}, "m", optional=["o"])
    ev = c.evidence
    assert (ev.cases, ev.failures, ev.tolerance, ev.seed) == (7, 3, 1e-6, 5)
    assert ev.counterexample == {"part": "a", "x": 1}


@pytest.mark.parametrize("cases, failures, inaccurate, expected", [
    (0, 0, 0, I), (1, 0, 0, H), (1, 1, 0, R), (10, 0, 1, I), (10, 1, 1, R), (10, 0, 0, H), (0, 0, 1, I),
])
def test_verdict_from_counts_at_each_boundary(cases: int, failures: int, inaccurate: int, expected: Verdict) -> None:
    assert verdict_from_counts(cases, failures, inaccurate) == expected


def test_unscoped_outcomes_count_as_instances() -> None:
    assert Outcome(P, Evidence(method="m", cases=4)).resolved_scope() == N
    assert Outcome(P, Evidence(method="m", cases=4)).label() == "proved on 4 instances"
    assert Outcome(P, Evidence(method="m", cases=1)).label() == "proved on 1 instance"
    assert Outcome(P, Evidence(method="m")).label() == "proved on instances"
    assert Outcome(P, Evidence(method="m"), scope=G).label() == "proved"
    assert Outcome(I, Evidence(method="m")).resolved_scope() is None
    assert Outcome(P, Evidence(method="m", cases=9), instances=["a", "b"]).instance_count() == 2
    assert Outcome(P, Evidence(method="m", cases=9), scope=G).instance_count() is None


_NOTE = re.compile(r"passes within tolerance only: the inequality itself fails by ([-+0-9.e]+), within the "
                   r"tolerance ([-+0-9.e]+) \(an exact check of this value would fail\)")


@pytest.mark.parametrize("value, bound, tol", [(1.25, 1.0, 0.5), (2.75, 3.0, 0.5), (-0.5, -0.75, 0.375)])
def test_within_tolerance_detail_prints_the_margin_and_tolerance(value: float, bound: float, tol: float) -> None:
    """Numbers exact in binary: the printed excess is |value - bound| and the printed tolerance is the case's."""
    le = check_le("le", value, bound, tol, "ctx")
    ge = check_ge("ge", value, bound, tol, "ctx")
    if value > bound:
        c, excess = le, value - bound
        assert "within tolerance" not in ge.detail and ge.passed
    else:
        c, excess = ge, bound - value
        assert "within tolerance" not in le.detail and le.passed
    assert c.passed and c.detail.startswith("ctx; ")
    m = _NOTE.search(c.detail)
    assert m is not None, c.detail
    assert float(m.group(1)) == excess and float(m.group(2)) == tol


def test_within_tolerance_boundaries() -> None:
    # exactly at the bound: the inequality holds, no note
    assert check_le("x", 1.0, 1.0, 0.5).detail == "" and check_ge("x", 1.0, 1.0, 0.5).detail == ""
    # exactly at bound + tolerance: passes, with the note; just beyond: fails
    assert check_le("x", 1.5, 1.0, 0.5).passed and "fails by 0.5, within the tolerance 0.5" in \
        check_le("x", 1.5, 1.0, 0.5).detail
    assert not check_le("x", 1.5000001, 1.0, 0.5).passed
    assert check_ge("x", 0.5, 1.0, 0.5).passed and not check_ge("x", 0.4999999, 1.0, 0.5).passed
    # an error measure says nothing of an inequality
    assert check_le("err", 1.25, 1.0, 0.5, error_measure=True).detail == ""
    # NaN never passes
    assert not check_le("x", float("nan"), 1.0, 0.5).passed and not check_ge("x", float("nan"), 1.0, 0.5).passed
    # strict checks need the margin on the right side
    assert check_lt("x", 0.5, 1.0, 0.5).passed and not check_lt("x", 0.5000001, 1.0, 0.5).passed
    assert check_gt("x", 1.5, 1.0, 0.5).passed and not check_gt("x", 1.4999999, 1.0, 0.5).passed
