"""Exact certificates for the user's own designs: ``gpc-verify design SPEC --certify FILE``.

The design of a spec (:func:`gpc_verify.design.methods.design_for_spec`) is certified in exact rational
arithmetic (:mod:`gpc_verify.exact.certificates`, re-checked by ``gpc-verify check-certificate``):

* Corollary 1 / Corollary 2 designs (LMI solutions) and audits of given gains: the design's own
  variables, rounded (Corollaries: from 10 digits on) and projected. A proof for a rounded point
  whose gain ``K_u`` is more than :data:`STRICT_GAIN_RTOL` (relative) from the design's does not count:
  the status is then ``inconclusive`` and the reason says how far the point is.
* Theorem 1 / Theorem 2 designs solve the Riccati *equation* (the stabilizing solution): the
  inequality of the theorem holds with equality, which no rounding can prove. A **strict
  variant** is certified instead: the stabilizing solution of the same equation with ``2Q``
  replaced by ``2(1 + delta) Q`` (so the theorem's left-hand side is ``-2 delta Q < 0``), with
  ``delta`` decreased from ``1e-9`` until the certified gain ``K_u = B^T R`` is within
  :data:`STRICT_GAIN_RTOL` (relative, max-abs) of the design's gain. The certificate's notes and the
  ``certificate`` entry of ``design --json`` say so and give the distance.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from gpc_verify.core.tolerances import STRICT_GAIN_RTOL
from gpc_verify.inputs.method import COROLLARY_METHODS, RICCATI_METHODS, Method

STRICT_DELTAS = (1e-9, 1e-10, 1e-11, 1e-12)
"""The ``delta`` of ``2(1 + delta) Q`` tried in turn for Riccati-equation designs."""


def certify_spec_design(spec: Any, design: Any, *, max_digits: int = 40) -> tuple[Any, dict[str, Any]]:
    """Certify ``design`` (computed from ``spec``); returns ``(certificate, summary)``.

    ``summary`` is the ``certificate`` entry of ``design --json`` without the file:
    ``status`` (``proved`` | ``inconclusive``), ``kind``, ``claims`` (name, relation, holds),
    ``variant`` (what exactly is certified) and ``reason`` when not proved.
    """
    from gpc_verify.exact.certificates import certify_design

    A, B, Q = spec.agent.A, spec.agent.B, spec.Q
    mu = float(spec.agent.mu)
    method = design.method
    variant: dict[str, Any]
    if method in RICCATI_METHODS:
        cert, variant = _strict_riccati(spec, design, max_digits)
    elif method in COROLLARY_METHODS:
        from gpc_verify.exact.certificates import certify

        inputs: dict[str, Any] = {"A": A, "B": B, "Q": Q, "epsilon": design.epsilon}
        name = "Rt"
        if method == Method.COROLLARY2:
            inputs["mu"] = spec.agent.mu
            name = "Pt"
        # rounding from 10 digits on: the certified point is the design's own, not a coarse neighbour
        cert = certify(method, inputs, {name: design.Rtilde, "gamma": design.gamma}, min_digits=10,
                       max_digits=max_digits)
        variant = {"variables": f"the design's own {name} and gamma, rounded (from 10 digits on) and projected"}
    else:
        cert = certify_design(design, A, B, Q, mu, max_digits=max_digits)
        variant = {"variables": "the design's own certificate R (rounded and projected)"}
    if "gain_distance_relative" not in variant and cert.proved and "K_u" in cert.derived and design.K_u is not None:
        Kc = np.array([[float(v) for v in row] for row in cert.derived["K_u"]])
        K0 = np.asarray(design.K_u, float)
        variant["gain_distance_relative"] = float(np.max(np.abs(Kc - K0)) / max(float(np.max(np.abs(K0))), 1e-300))
        variant["gain_rtol"] = STRICT_GAIN_RTOL
    status = "proved" if cert.proved else "inconclusive"
    far = status == "proved" and variant.get("gain_distance_relative", 0.0) > STRICT_GAIN_RTOL
    if far:
        # a proof for a point whose gain is not the design's gain does not certify the design
        status = "inconclusive"
    summary: dict[str, Any] = {
        "status": status, "kind": cert.kind,
        "claims": [{"name": c["name"], "relation": c["matrix"], "holds": bool(c["holds"])} for c in cert.claims],
        "variant": variant,
    }
    if far:
        dist = variant["gain_distance_relative"]
        summary["reason"] = (f"the certified point's gain is {dist:.2e} (relative) from the "
                             f"design's, more than {STRICT_GAIN_RTOL:g}: " + "; ".join(cert.notes))
    elif status != "proved":
        summary["reason"] = cert.reason or cert.outcome.summary
    return cert, summary


def _strict_riccati(spec: Any, design: Any, max_digits: int) -> tuple[Any, dict[str, Any]]:
    """Certificate of the strict variant of a Theorem 1 / Theorem 2 (Riccati equation) design.

    ``X`` solves ``X A + A^T X - X G X + Qc(delta) = 0`` with ``G = gamma B B^T`` (Theorem 1) or
    ``gamma B B^T - I`` (Theorem 2) and ``Qc(delta) = 2(1 + delta) Q`` (``+ mu^2 I`` for Theorem 2),
    so the theorem's left-hand side at ``X`` is ``-2 delta Q``; the rounding starts at 12 digits
    so that the certified gain stays within :data:`STRICT_GAIN_RTOL` of the design's.
    """
    from gpc_verify.design.riccati import solve_stabilizing
    from gpc_verify.exact.certificates import certify

    A, B, Q = (np.asarray(M, float) for M in (spec.agent.A, spec.agent.B, spec.Q))
    gamma, mu = float(design.gamma), float(spec.agent.mu)
    n = A.shape[0]
    thm2 = design.method == Method.THEOREM2
    G = gamma * B @ B.T - (np.eye(n) if thm2 else 0.0)
    K0 = np.asarray(design.K_u, float)
    inputs: dict[str, Any] = {"A": spec.agent.A, "B": spec.agent.B, "Q": spec.Q, "gamma": design.gamma}
    if thm2:
        inputs["mu"] = spec.agent.mu
    var = "P" if thm2 else "R"
    cert = None
    variant: dict[str, Any] = {}
    for delta in STRICT_DELTAS:
        Qc = 2 * (1 + delta) * Q + (mu**2 * np.eye(n) if thm2 else 0.0)
        X = solve_stabilizing(A, G, Qc, f"{design.method} strict variant (delta = {delta:g})")
        cert = certify(design.method, inputs, {var: X}, min_digits=12, max_digits=max_digits)
        Xc = np.array([[float(v) for v in row] for row in cert.variables[var]]) if cert.variables else X
        rel = float(np.max(np.abs(B.T @ Xc - K0)) / max(float(np.max(np.abs(K0))), 1e-300))
        variant = {"strict_variant": f"stabilizing solution of the Riccati equation of {design.method} with 2Q "
                                     f"replaced by 2(1 + delta) Q, delta = {delta:g}: the theorem's left-hand "
                                     "side is -2 delta Q < 0 before rounding",
                   "delta": delta, "gain_distance_relative": rel, "gain_rtol": STRICT_GAIN_RTOL}
        if cert.proved and rel <= STRICT_GAIN_RTOL:
            break
    assert cert is not None
    cert.notes.append(str(variant["strict_variant"]))
    cert.notes.append(f"the certified gain K_u = B^T {var} is {variant['gain_distance_relative']:.2e} (relative, "
                      f"max-abs) from the design's gain, the stabilizing solution of the equation itself")
    return cert, variant


def write_certificate(cert: Any, path: Path) -> Path:
    """Write ``cert`` to a new file ``path``, whole or not at all (refuses to overwrite or to
    write through a symbolic link; :func:`gpc_verify.core.outputs.write_atomic`)."""
    import json

    from gpc_verify.core.outputs import write_atomic

    return write_atomic(path, json.dumps(cert.to_json(), indent=1) + "\n", "--certify")
