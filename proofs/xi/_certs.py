"""Exact-certificate checks shared by the theorem modules.

Each function certifies, in exact rational arithmetic (:mod:`gpc_verify.exact.certificates`), the matrix
inequalities behind one theorem or corollary on the paper's own example data: the suite's design,
its strict variant where the design sits on the boundary (Riccati *equation*), and the audit of the
published gains. The verdict is ``proved`` only when an exact certificate was found; a float pass
never counts.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

from gpc_verify.claims.ledger import Context
from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict
from gpc_verify.design.methods import audit_given
from gpc_verify.exact.certificates import Certificate, certify_design, check_certificate
from gpc_verify.inputs.spec import Spec
from gpc_verify.run import pipeline


def example(name: str) -> Spec:
    return _run(name).spec


def _run(name: str) -> pipeline.SpecRun:
    return pipeline.run_file(Path(str(resources.files("gpc_verify") / "examples" / name)))


def _row(label: str, cert: Certificate) -> dict[str, Any]:
    recheck = check_certificate(cert.to_json())
    return {"row": label, "verdict": cert.outcome.verdict.value, "reason": cert.reason,
            "exact_recheck": recheck.verdict.value,
            "precision_digits": cert.to_json().get("precision_digits")}


def certify_rows(ctx: Context, rows: list[tuple[str, Callable[[], Certificate]]], need: list[str],
                 what: str) -> Outcome:
    """Certify every row; the obligation is ``proved`` when every row named in ``need`` is proved
    and re-checked by :func:`check_certificate`, ``inconclusive`` otherwise (never a float pass).
    Rows not in ``need`` are optional: reported, and said to be, but they never change the verdict.

    The claim is about the example's own data, which the exact certificate covers entirely, so a
    proved certificate has scope ``general`` for that claim."""
    out = []
    for label, make in rows:
        cert = ctx.cached(f"cert:{label}", make)
        out.append(_row(label, cert))
    needed = [r for r in out if r["row"] in need]
    ok = all(r["verdict"] == "proved" and r["exact_recheck"] == "proved" for r in needed)
    verdict = Verdict.PROVED if ok and needed else Verdict.INCONCLUSIVE
    summary = "; ".join(f"{r['row']}" + ("" if r["row"] in need else " (optional, does not affect the verdict)")
                        + f": {r['verdict']}" + (f" ({r['reason']})" if r["reason"] else "") for r in out)
    return Outcome(verdict, Evidence(method="Peyrl-Parrilo rounding + exact LDL^T over Q "
                                            "(gpc_verify.exact.certificates), re-checked by check_certificate",
                                     cases=len(out), details={"rows": out, "required": need, "claim": what,
                                                              "scope": "the claim is about the example's data; "
                                                                       "the exact certificate covers it entirely"}),
                   summary, scope=Scope.GENERAL if verdict == Verdict.PROVED else None)


def design_cert(spec_name: str) -> Callable[[], Certificate]:
    def make() -> Certificate:
        return _run(spec_name).certificate
    return make


def strict_cert(spec_name: str) -> Callable[[], Certificate]:
    def make() -> Certificate:
        cert = _run(spec_name).strict_certificate
        if cert is None:
            raise ValueError(f"{spec_name}: not a Riccati design, no strict variant")
        return cert
    return make


def audit_cert(spec_name: str) -> Callable[[], Certificate]:
    def make() -> Certificate:
        s = example(spec_name)
        ds, ag = s.design, s.agent
        if ds.K_u is None:
            raise SpecError("design.K_u", f"{spec_name}: the audit of published gains needs the gains")
        a = audit_given(ag.A, ag.B, s.Q, ds.K_u, ds.gamma, ag.mu, ds.epsilon, None, None, K_w=ds.K_w)
        return certify_design(a.design, ag.A, ag.B, s.Q, ag.mu)
    return make
