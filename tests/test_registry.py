"""The bundled claim registry (proofs/xi/claims.toml) and what is derived from it."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from gpc_verify.claims import ledger
from gpc_verify.claims.registry import ROLES, bundled_paper_path, registry, schema_enums
from gpc_verify.search import margins as FM
from gpc_verify.search import properties as FP

SCHEMA = Path(ledger.__file__).parents[1] / "report" / "schemas" / "report.schema.json"


def claims_file_theorems() -> list[dict[str, str]]:
    """The ``[[theorem]]`` tables of the bundled claims file, read as plain TOML (not through the
    registry), so that a theorem added to the file is checked without editing this test."""
    return tomllib.loads(bundled_paper_path("xi").read_text(encoding="utf-8"))["theorem"]


def test_bundled_registry_is_complete() -> None:
    reg = registry("xi")
    obs = ledger.load_obligations(reg)
    assert [o.id for o in obs] == [c.id for c in reg.claims]
    assert reg.paper.title.startswith("Completely Distributed Guaranteed-performance Consensualization")
    tables = claims_file_theorems()
    assert reg.theorem_keys == tuple(t["key"] for t in tables)
    assert {"theorem1", "corollary1", "theorem2", "corollary2"} <= set(reg.theorem_keys)
    # every theorem and corollary states a conclusion; the shared model identities do not
    conclusions = {c.theorem for c in reg.claims if c.role == "conclusion"}
    assert conclusions == {t["key"] for t in tables if t.get("kind", "theorem") != "model"}


def test_suite_statements_are_labelled_and_repair_paper_claims() -> None:
    reg = registry("xi")
    for c in reg.claims:
        if c.role == "repair":
            assert c.origin == "suite" and c.repairs, c.id
            assert all(reg.claim(r).origin == "paper" for r in c.repairs), c.id


def test_serves_follows_the_argument() -> None:
    reg = registry("xi")
    assert "T1.statement" in reg.serves("T1.eq12")
    assert "T1.consensus" in reg.serves("T1.V-continuity")
    assert reg.serves("T1.statement") == ("C1.statement",)
    assert reg.serves("C2.statement") == ()


def test_stored_schema_enums_match_the_registry() -> None:
    schema = json.loads(SCHEMA.read_text())
    enums = schema_enums(registry("xi"))
    assert schema["$defs"]["theorem"]["enum"] == enums["theorem"]
    counts = schema["$defs"]["summary"]["properties"]["counts"]
    assert counts["required"] == list(counts["properties"]) == [*enums["theorem"], "total"]
    entry = schema["$defs"]["ledgerEntry"]["properties"]
    assert entry["kind"]["enum"] == enums["kind"]
    assert entry["role"]["enum"] == list(ROLES) == enums["role"]
    assert entry["origin"]["enum"] == enums["origin"]


def test_falsifier_claims_come_from_registry_properties() -> None:
    reg = registry("xi")
    assert set(FM.CLAIMS) == {n for n, p in reg.properties.items() if p.falsifiable}
    for name, c in FM.CLAIMS.items():
        assert c.location == reg.properties[name].location
        assert "${" not in c.description
    for name, p in FP.PROPERTIES.items():
        assert p.description == reg.properties[name].describe(**FM.TEXT_VALUES)
