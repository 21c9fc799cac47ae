"""The design method names have one source, :class:`gpc_verify.inputs.method.Method`.

Package code selects behaviour by comparing with its members; a string literal ``"theorem1"``
(``"theorem2"``, ``"corollary1"``, ``"corollary2"``, ``"given"``) elsewhere in the package's code
(docstrings aside) is a second source. Members equal their values, so records and JSON output keep the
plain names of the spec files.
"""

from __future__ import annotations

import ast
import json
from pathlib import Path

from gpc_verify.design.methods import DESIGN_METHODS
from gpc_verify.inputs.method import COROLLARY_METHODS, LIPSCHITZ_METHODS, METHOD_NAMES, RICCATI_METHODS, Method

REPO = Path(__file__).resolve().parents[1]
# modules whose method literals are still to be replaced by Method members (none left)
NOT_YET: set[str] = set()


def _literals(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docs = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant)}
    return [f"{n.lineno}: {n.value!r}" for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and n.value in METHOD_NAMES and id(n) not in docs]


def test_no_method_name_literal_outside_the_enum() -> None:
    stray = []
    for path in sorted((REPO / "gpc_verify").rglob("*.py")):
        rel = path.relative_to(REPO).as_posix()
        if rel == "gpc_verify/inputs/method.py" or rel in NOT_YET:
            continue
        stray += [f"{rel}:{hit}" for hit in _literals(path)]
    assert not stray, "design method names spelled out instead of gpc_verify.inputs.method.Method: " + ", ".join(stray)


def test_the_enum_is_the_method_table() -> None:
    assert tuple(DESIGN_METHODS) == METHOD_NAMES == tuple(m.value for m in Method)
    assert set(RICCATI_METHODS) | set(COROLLARY_METHODS) | {Method.GIVEN} == set(Method)
    assert set(LIPSCHITZ_METHODS) == {Method.THEOREM2, Method.COROLLARY2}


def test_a_member_reads_and_writes_as_its_value() -> None:
    m = Method.COROLLARY2
    assert m == "corollary2" and f"{m}" == str(m) == "corollary2" and hash(m) == hash("corollary2")
    assert json.dumps({"method": m, m: 1}) == '{"method": "corollary2", "corollary2": 1}'
    assert {"corollary2": 1}[m] == 1 and Method("corollary2") is m
