"""docs/ARCHITECTURE.md stays true to the code: the lists it states are the code's lists.

The falsifier's claims (between the ``falsifier-claims`` markers) are those of
:data:`gpc_verify.search.falsify.CLAIMS`, in order; every decorator a code example shows exists;
every file the two recipes ("add a theorem", "add a paper") name exists in the repository.
"""

from __future__ import annotations

import re
from pathlib import Path

from gpc_verify.claims import ledger
from gpc_verify.search import margins as FM

ROOT = Path(__file__).resolve().parents[1]
DOC = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")


def _section(title: str) -> str:
    start = DOC.index(f"## {title}")
    end = DOC.find("\n## ", start + 1)
    return DOC[start:] if end < 0 else DOC[start:end]


def test_the_falsifier_claims_listed_are_the_codes() -> None:
    block = DOC[DOC.index("<!-- falsifier-claims -->"):DOC.index("<!-- /falsifier-claims -->")]
    assert re.findall(r"`([a-z0-9_]+)`", block) == list(FM.CLAIMS)


def test_every_decorator_shown_exists() -> None:
    from gpc_verify.proofs.xi import _deciders

    shown = set(re.findall(r"^\s*@([A-Za-z_]\w*)\(", DOC, flags=re.M))
    shown |= set(re.findall(r"`@([A-Za-z_]\w*)", DOC))
    assert {"decides", "falsifiable"} <= shown
    known = {n for mod in (ledger, FM, _deciders) for n in dir(mod)}
    assert shown <= known, sorted(shown - known)


def test_the_files_the_recipes_name_exist() -> None:
    text = _section("Recipe: add a theorem") + _section("Recipe: add a paper")
    named = set(re.findall(r"`((?:gpc_verify|proofs|tests|tools)/[\w/.-]+\.(?:py|toml|json))", text))
    named = {n for n in named if "<" not in n}
    assert {"proofs/xi/claims.toml", "gpc_verify/report/schemas/report.schema.json",
            "tests/test_recipe_add_theorem.py", "tests/test_recipe_add_paper.py"} <= named
    missing = sorted(n for n in named if not (ROOT / n).is_file())
    assert not missing, missing
    for test in re.findall(r"`(tests/[\w/]+\.py)::(\w+)`", text):
        assert f"def {test[1]}(" in (ROOT / test[0]).read_text(encoding="utf-8"), test
