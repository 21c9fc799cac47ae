"""Exact trust in the stored counterexamples (``gpc_verify/counterexamples/*.toml``).

* the data are exact decimals: no float artefacts such as ``6.123e-17`` (``cos(pi/2)``);
* each carries an exact certificate (``<name>.cert.json``) that the theorem's hypotheses hold
  for the design it simulates; ``check_certificate`` re-checks it with fractions only; its inputs
  are the spec's numbers exactly; its gain is within 1e-8 of the simulated design's gain;
* the current code still proves the same statement about the same data.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from gpc_verify.core.tolerances import STRICT_GAIN_RTOL
from gpc_verify.design.methods import design_for_spec
from gpc_verify.exact.certificates import check_certificate
from gpc_verify.exact.design_certificate import certify_spec_design
from gpc_verify.inputs.spec import load_spec

ROOT = Path(str(resources.files("gpc_verify") / "counterexamples"))
NAMES = sorted(p.stem for p in ROOT.glob("*.toml"))
KIND = {"theorem1": "theorem1", "theorem2": "theorem2", "corollary1": "corollary1", "corollary2": "corollary2"}


def _numbers(obj: object, where: str = ""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k not in ("title", "notes", "published"):
                yield from _numbers(v, f"{where}.{k}" if where else k)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _numbers(v, f"{where}[{i}]")
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield where, obj


def _fr(M) -> list[list[Fraction]]:
    return [[Fraction(repr(float(v))) for v in row] for row in np.atleast_2d(M)]


def _cert_fr(M) -> list[list[Fraction]]:
    return [[Fraction(v) for v in row] for row in M]


def test_there_are_counterexamples() -> None:
    assert {"corollary1_jstar", "corollary2_jstar", "consensus_resets"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_data_are_exact_decimals(name: str) -> None:
    spec = load_spec(ROOT / f"{name}.toml")
    for where, v in _numbers(spec.raw):
        if isinstance(v, float) and v != 0:
            assert abs(v) >= 1e-9, f"{name}: {where} = {v!r} looks like a float artefact"
            digits = repr(v).lower().split("e")[0].replace("-", "").replace(".", "").strip("0")
            assert len(digits) <= 10, f"{name}: {where} = {v!r} is not a short decimal"
        assert math.isfinite(v)


@pytest.mark.parametrize("name", NAMES)
def test_stored_exact_certificate_of_the_hypotheses(name: str) -> None:
    spec = load_spec(ROOT / f"{name}.toml")
    cert_path = ROOT / f"{name}.cert.json"
    assert cert_path.exists(), f"{name}: no exact certificate stored"
    data = json.loads(cert_path.read_text())
    out = check_certificate(cert_path)
    assert out.verdict.value == "proved", out.summary
    assert data["kind"] == KIND[spec.design.method]
    # the certificate is about this spec's data, exactly
    assert _cert_fr(data["inputs"]["A"]) == _fr(spec.agent.A)
    assert _cert_fr(data["inputs"]["B"]) == _fr(spec.agent.B)
    assert _cert_fr(data["inputs"]["Q"]) == _fr(spec.Q)
    if "epsilon" in data["inputs"]:
        assert Fraction(data["inputs"]["epsilon"]) == Fraction(repr(spec.design.epsilon))
    if "mu" in data["inputs"]:
        assert Fraction(data["inputs"]["mu"]) == Fraction(repr(spec.agent.mu))
    # and about the design that the counterexample simulates
    design = design_for_spec(spec)
    var = data["variables"]
    key = next(k for k in ("R", "P", "Rt", "Pt") if k in var)
    X = np.array([[float(Fraction(v)) for v in row] for row in var[key]])
    if data["kind"] in ("corollary1", "corollary2"):
        X = np.linalg.inv(X)
    B = np.asarray(spec.agent.B, float)
    K0 = np.asarray(design.K_u, float)
    assert np.max(np.abs(B.T @ X - K0)) <= STRICT_GAIN_RTOL * np.max(np.abs(K0))


@pytest.mark.parametrize("name", NAMES)
def test_stored_certificate_is_what_the_code_writes(name: str) -> None:
    spec = load_spec(ROOT / f"{name}.toml")
    cert, summary = certify_spec_design(spec, design_for_spec(spec))
    assert summary["status"] == "proved", summary.get("reason")
    stored = json.loads((ROOT / f"{name}.cert.json").read_text())
    fresh = json.loads(json.dumps(cert.to_json()))
    # the same statement about the same data (the rounded variables may differ in far digits between
    # machines: the solver's last bits are not portable)
    for key in ("format", "kind", "paper", "inputs", "verdict"):
        assert fresh[key] == stored[key], key
    assert [(c["name"], c["holds"]) for c in fresh["claims"]] == [(c["name"], c["holds"]) for c in stored["claims"]]
