"""The mutation sampler (tools/mutation.py): its mutants, its score and its equivalence list."""

from __future__ import annotations

import ast
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def M() -> ModuleType:
    spec = importlib.util.spec_from_file_location("gpc_mutation_tool", REPO / "tools" / "mutation.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod            # dataclasses resolve their module by name
    spec.loader.exec_module(mod)
    return mod


SOURCE = '''"""doc"""
def f(x, y):
    """doc"""
    if x < 1 and not y:  # a comment that must survive
        return x + 2.5
    return -1
'''


def test_sites_skip_docstrings_and_cover_each_kind(M: ModuleType) -> None:
    kinds = sorted(k for _, k in M.sites(ast.parse(SOURCE)))
    assert kinds == ["binop", "boolop", "compare", "not", "number", "number", "number"]


def test_each_mutant_changes_one_thing(M: ModuleType) -> None:
    n = len(M.sites(ast.parse(SOURCE)))
    seen = set()
    for i in range(n):
        new, line, kind, before, after = M.mutate(SOURCE, i)
        assert before != after and line in (4, 5, 6)
        old_lines, new_lines = SOURCE.splitlines(), new.splitlines()
        # only the mutated line changes: comments, docstrings and layout stay as they are
        assert [k + 1 for k, (a, b) in enumerate(zip(old_lines, new_lines)) if a != b] == [line]
        assert len(old_lines) == len(new_lines)
        ast.parse(new)                           # still valid Python
        seen.add((kind, before, after))
    assert ("compare", "x < 1", "x <= 1") in seen
    assert ("boolop", "x < 1 and (not y)", "x < 1 or not y") in seen
    assert ("not", "not y", "y") in seen
    assert ("number", "x + 2.5", "x + 3.75") in seen     # a constant is shown in its expression
    assert ("number", "-1", "-2") in seen
    assert M.enclosing_function(SOURCE, 5) == "f" and M.enclosing_function(SOURCE, 1) == "<module>"


def test_a_negated_condition_keeps_its_precedence(M: ModuleType) -> None:
    src = "def g(a, b, c):\n    return not (a or b) and c\n"
    i = next(i for i, (_, k) in enumerate(M.sites(ast.parse(src))) if k == "not")
    new = M.mutate(src, i)[0]
    assert new.splitlines()[1] == "    return (a or b) and c"
    body = ast.parse(new).body[0].body[0].value  # type: ignore[attr-defined]
    assert isinstance(body, ast.BoolOp) and isinstance(body.op, ast.And)
    assert isinstance(body.values[0], ast.BoolOp) and isinstance(body.values[0].op, ast.Or)


def test_sample_is_seeded_and_spread_over_the_targets(M: ModuleType) -> None:
    a = M.sample(4, 3)
    assert [(m.module, m.index) for m in a] == [(m.module, m.index) for m in M.sample(4, 3)]
    assert [(m.module, m.index) for m in a] != [(m.module, m.index) for m in M.sample(4, 4)]
    assert {m.module for m in M.sample(6, 1, ["gpc_verify/inputs/spec.py"])} == {"gpc_verify/inputs/spec.py"}


def test_score_leaves_out_equivalent_and_flaky_mutants(M: ModuleType) -> None:
    def mk(status: str) -> object:
        return M.Mutant("m.py", 0, 1, "number", "1", "2", status=status)

    ms = [mk("killed"), mk("timeout"), mk("survived"), mk("equivalent"), mk("flaky"), mk("killed")]
    assert M.score(ms) == (3, 4)


def test_every_equivalence_judgement_names_an_existing_mutant(M: ModuleType) -> None:
    """A judgement must not outlive its code: each entry of EQUIVALENT matches a mutant of
    today's source (module, function, line, before, after)."""
    for key, reason in M.EQUIVALENT.items():
        found = M.find(*key)
        assert len(found) == 1 and found[0].equivalent == reason, key
