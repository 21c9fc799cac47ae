"""Exact certificates for the user's own designs: ``gpc-verify design SPEC --certify FILE``.

The design of a spec (:func:`gpc_verify.design.design_for_spec`) is certified in exact rational
arithmetic (:mod:`gpc_verify.certificates`, re-checked by ``gpc-verify check-certificate``):

* Corollary 1 / Corollary 2 designs (LMI solutions with a margin) and audits of given gains:
  the design's own variables, rounded and projected (:func:`~gpc_verify.certificates.certify_design`).
* Theorem 1 / Theorem 2 designs solve the Riccati *equation* (the stabilizing solution): the
  inequality of the theorem holds with equality, which no rounding can prove. A **strict
  variant** is certified instead: the stabilizing solution of the same equation with ``2Q``
  replaced by ``2(1 + delta) Q`` (so the theorem's left-hand side is ``-2 delta Q < 0``), with
  ``delta`` decreased from ``1e-9`` until the certified gain ``K_u = B^T R`` is within
  :data:`GAIN_RTOL` (relative, max-abs) of the design's gain. The certificate's notes and the
  ``certificate`` entry of ``design --json`` say so and give the distance.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

GAIN_RTOL = 1e-8
"""Largest relative distance ``max|K_cert - K_design| / max|K_design|`` of a strict variant's gain."""
STRICT_DELTAS = (1e-9, 1e-10, 1e-11, 1e-12)
"""The ``delta`` of ``2(1 + delta) Q`` tried in turn for Riccati-equation designs."""


def certify_spec_design(spec: Any, design: Any, *, max_digits: int = 40) -> tuple[Any, dict[str, Any]]:
    """Certify ``design`` (computed from ``spec``); returns ``(certificate, summary)``.

    ``summary`` is the ``certificate`` entry of ``design --json`` without the file:
    ``status`` (``proved`` | ``inconclusive``), ``kind``, ``claims`` (name, relation, holds),
    ``variant`` (what exactly is certified) and ``reason`` when not proved.
    """
    from .certificates import certify_design, certify_theorem1_strict, certify_theorem2_strict

    A, B, Q = spec.agent.A, spec.agent.B, spec.Q
    mu = float(spec.agent.mu)
    method = design.method
    variant: dict[str, Any]
    if method in ("theorem1", "theorem2"):
        K0 = np.asarray(design.K_u, float)
        cert = None
        for delta in STRICT_DELTAS:
            if method == "theorem1":
                cert = certify_theorem1_strict(A, B, Q, design.gamma, delta, max_digits=max_digits)
            else:
                cert = certify_theorem2_strict(A, B, Q, design.gamma, mu, delta, max_digits=max_digits)
            sv = cert.outcome.evidence.details.get("strict_variant", {})
            Kc = np.asarray(sv.get("K_u_certified", K0), float)
            rel = float(np.max(np.abs(Kc - K0)) / max(float(np.max(np.abs(K0))), 1e-300))
            variant = {"strict_variant": f"Riccati equation with 2Q replaced by 2(1 + delta) Q, delta = {delta:g}",
                       "delta": delta, "gain_distance_relative": rel, "gain_rtol": GAIN_RTOL}
            if cert.proved and rel <= GAIN_RTOL:
                break
        assert cert is not None
        if cert.proved and variant["gain_distance_relative"] > GAIN_RTOL:
            cert.notes.append(f"the certified gain is {variant['gain_distance_relative']:.2e} (relative) from the "
                              f"design's, more than {GAIN_RTOL:g}: it certifies a nearby design only")
    else:
        cert = certify_design(design, A, B, Q, mu, max_digits=max_digits)
        variant = {"variables": "the design's own variables (rounded and projected)"}
    status = "proved" if cert.proved else "inconclusive"
    if status == "proved" and "gain_distance_relative" in variant and variant["gain_distance_relative"] > GAIN_RTOL:
        status = "inconclusive"
    summary: dict[str, Any] = {
        "status": status, "kind": cert.kind,
        "claims": [{"name": c["name"], "relation": c["matrix"], "holds": bool(c["holds"])} for c in cert.claims],
        "variant": variant,
    }
    if status != "proved":
        summary["reason"] = cert.reason or cert.outcome.summary
    return cert, summary


def write_certificate(cert: Any, path: Path) -> Path:
    """Write ``cert`` to a new file ``path`` (refuses to overwrite)."""
    import json

    with path.open("x", encoding="utf-8") as fh:
        fh.write(json.dumps(cert.to_json(), indent=1) + "\n")
    return path
