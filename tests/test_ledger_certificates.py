"""The ledger shows the exact-certificate status of the designs and audits."""

from __future__ import annotations

from gpc_verify.ledger import Context, load_obligations, run_obligation
from gpc_verify.verdict import Verdict


def _run(oid: str):
    ob = next(o for o in load_obligations() if o.id == oid)
    return run_obligation(ob, Context(profile="ci"))


def test_theorem1_certificate_rows() -> None:
    r = _run("T1.cert").outcome
    rows = {row["row"]: row for row in r.evidence.details["rows"]}
    # the design solves the Riccati *equation*: zero margin, never "proved" by rounding
    eq = rows["Example 1 design (stabilizing Riccati solution)"]
    assert eq["verdict"] == "inconclusive" and "margin" in eq["reason"]
    # the obligation's verdict follows the required rows, each re-checked in exact arithmetic
    required = [rows[k] for k in r.evidence.details["required"]]
    expected = Verdict.PROVED if all(x["verdict"] == x["exact_recheck"] == "proved" for x in required) \
        else Verdict.INCONCLUSIVE
    assert r.verdict == expected


def test_every_theorem_has_a_certificate_obligation() -> None:
    ids = {o.id for o in load_obligations()}
    assert {"T1.cert", "C1.cert", "T2.cert", "C2.cert"} <= ids
