"""Near misses of the package's public face: the names the README and the docs use are exported
under their own names and resolve to the functions of their home modules."""

from __future__ import annotations

import pytest

import gpc_verify

DOCUMENTED = {"run_ledger": "gpc_verify.claims.ledger", "load_obligations": "gpc_verify.claims.ledger",
              "decides": "gpc_verify.claims.ledger", "run_file": "gpc_verify.run.pipeline",
              "load_spec": "gpc_verify.inputs.spec", "design_theorem1": "gpc_verify.design.methods",
              "certify_design": "gpc_verify.exact.certificates", "main_report": "gpc_verify.report.build"}


@pytest.mark.parametrize("name, home", sorted(DOCUMENTED.items()))
def test_documented_names_are_exported_from_their_homes(name: str, home: str) -> None:
    assert name in gpc_verify.__all__
    obj = getattr(gpc_verify, name)
    assert obj.__module__ == home and obj.__name__ == name
