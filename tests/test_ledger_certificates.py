"""The ledger shows the exact-certificate status of the designs and audits."""

from __future__ import annotations

from gpc_verify.claims.ledger import Context, load_obligations, run_obligation
from gpc_verify.core.verdict import Verdict


def _run(oid: str):
    ob = next(o for o in load_obligations() if o.id == oid)
    return run_obligation(ob, Context(profile="ci"))


def test_theorem1_certificate_rows() -> None:
    # the design solves the Riccati *equation*: zero margin, never "proved" by rounding
    r = _run("T1.cert.riccati").outcome
    eq = r.evidence.details["rows"][0]
    assert eq["verdict"] == "inconclusive" and "margin" in eq["reason"]
    assert r.verdict == Verdict.INCONCLUSIVE
    # each split obligation follows its one row, re-checked in exact arithmetic
    for oid in ("T1.cert.strict", "T1.cert.published"):
        out = _run(oid).outcome
        row = out.evidence.details["rows"][0]
        expected = Verdict.PROVED if row["verdict"] == row["exact_recheck"] == "proved" else Verdict.INCONCLUSIVE
        assert out.verdict == expected, oid


def test_every_theorem_has_a_certificate_obligation() -> None:
    ids = {o.id for o in load_obligations()}
    assert {"T1.cert.riccati", "T1.cert.strict", "T1.cert.published", "C1.cert", "T2.cert.strict",
            "T2.cert.published", "C2.cert"} <= ids
