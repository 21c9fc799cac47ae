"""The mutation sampler (tools/mutation.py): its mutants, its score and its equivalence list."""

from __future__ import annotations

import ast
import importlib.util
import shutil
import subprocess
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


def test_every_module_found_is_in_exactly_one_group(M: ModuleType) -> None:
    """A new module cannot be left out of the sample: every .py file of the package and the
    deciders has a group, and every group has modules."""
    modules = M.discover_modules()
    assert "gpc_verify/registry.py" in modules or any(m.endswith("/registry.py") for m in modules)
    assert any(m.startswith("proofs/") for m in modules)
    groups = M.assign_groups(modules)
    assert set(groups) == set(modules)
    assert set(groups.values()) == {*M.GROUPS, M.DECIDERS}
    stems = [stem for ss in M.GROUPS.values() for stem in ss]
    assert len(stems) == len(set(stems))        # a stem names one group only


def test_groups_do_not_depend_on_the_layout(M: ModuleType, tmp_path: Path) -> None:
    for flat, nested in [("gpc_verify/falsify.py", "gpc_verify/search/falsify.py"),
                         ("gpc_verify/ledger.py", "gpc_verify/claims/ledger.py"),
                         ("gpc_verify/design.py", "gpc_verify/design/methods.py"),
                         ("gpc_verify/cli.py", "gpc_verify/cli/main.py"),
                         ("gpc_verify/exact.py", "gpc_verify/exact/rational.py"),
                         ("proofs/theorem1.py", "proofs/xi/theorem1.py")]:
        assert M.group_of(flat) == M.group_of(nested) is not None, (flat, nested)
    assert M.group_of("gpc_verify/claims/__init__.py") == "bookkeeping"
    assert M.module_name("proofs/xi/theorem1.py") == "gpc_verify.proofs.xi.theorem1"
    assert M.module_name("gpc_verify/search/__init__.py") == "gpc_verify.search"
    (tmp_path / "gpc_verify").mkdir()
    for name in ("__init__.py", "errors.py", "brand_new_module.py"):
        (tmp_path / "gpc_verify" / name).write_text("X = 1\n")
    found = M.discover_modules(tmp_path)
    assert found == ["gpc_verify/__init__.py", "gpc_verify/brand_new_module.py", "gpc_verify/errors.py"]
    with pytest.raises(ValueError, match="brand_new_module"):
        M.assign_groups(found)


def test_allocation_gives_every_group_its_share(M: ModuleType) -> None:
    import random

    rng = random.Random(0)
    sizes = {"a": 100, "b": 2, "c": 50, "d": 0}
    alloc = M.allocate(9, sizes, rng)               # b's share is capped at its 2 sites; the rest is shared
    assert alloc["b"] == 2 and sorted((alloc["a"], alloc["c"])) == [3, 4] and "d" not in alloc
    alloc = M.allocate(2, sizes, rng)               # fewer mutants than groups: drawn groups get one
    assert sum(alloc.values()) == 2 and set(alloc.values()) <= {0, 1}
    assert M.allocate(1000, sizes, rng) == {"a": 100, "b": 2, "c": 50}   # capped by the sites


def test_stratified_sample_covers_every_group_and_is_deterministic(M: ModuleType) -> None:
    groups = {*M.GROUPS, M.DECIDERS}
    a = M.sample(len(groups), 123)
    assert {m.group for m in a} == groups
    key = [(m.module, m.index, m.before, m.after) for m in a]
    assert key == [(m.module, m.index, m.before, m.after) for m in M.sample(len(groups), 123)]
    assert key != [(m.module, m.index, m.before, m.after) for m in M.sample(len(groups), 124)]
    b = M.sample(2 * len(groups) + 3, 7)
    assert len(b) == 2 * len(groups) + 3 and len({(m.module, m.index) for m in b}) == len(b)
    counts = {g: sum(m.group == g for m in b) for g in groups}
    assert set(counts.values()) <= {2, 3}


NEW_OPS = '''def ok(d: dict, xs: list) -> bool:
    for x in xs:
        if d["status"] == "ok":
            continue
        if x in ("a", "b"):
            break
    raise_if = {"used_by": min(1, 2)}
    return d.get("k") is None
'''


def test_the_added_operators(M: ModuleType) -> None:
    seen = {}
    for i in range(len(M.sites(ast.parse(NEW_OPS)))):
        new, line, kind, before, after = M.mutate(NEW_OPS, i)
        ast.parse(new)
        assert sum(a != b for a, b in zip(NEW_OPS.splitlines(), new.splitlines())) == 1
        seen[(kind, before, after)] = new.splitlines()[line - 1].strip()
    assert seen[("return", "return d.get('k') is None", "return not (d.get('k') is None)")] \
        == 'return not (d.get("k") is None)'
    assert seen[("jump", "continue", "pass")] == "pass" and seen[("jump", "break", "pass")] == "pass"
    assert seen[("minmax", "min(1, 2)", "max(1, 2)")] == 'raise_if = {"used_by": max(1, 2)}'
    assert ("string", "d['status'] == 'ok'", "d['status'] == 'ok_'") in seen
    assert ("string", "d['status']", "d['status_']") in seen
    assert ("string", "x in ('a', 'b')", "x in ('a', 'b_')") in seen
    # a message is not a key: "k" as a call's argument and the annotation are left alone
    assert not any("'k_'" in after for _, _, after in seen)


def _tree(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)


def test_test_files_are_selected_by_their_imports(M: ModuleType, tmp_path: Path) -> None:
    _tree(tmp_path, {
        "gpc_verify/__init__.py": "", "gpc_verify/errors.py": "", "gpc_verify/cli.py": "",
        "gpc_verify/search/__init__.py": "", "gpc_verify/search/falsify.py": "def f():\n    from ..errors import E\n",
        "proofs/__init__.py": "", "proofs/theorem1.py": "",
        "tests/__init__.py": "", "tests/helper.py": "from gpc_verify.proofs import theorem1\n",
        "tests/conftest.py": "from gpc_verify import errors\n",
        "tests/test_a.py": "from gpc_verify import errors\n",
        "tests/test_b.py": "def test():\n    from gpc_verify.search.falsify import f\n",
        "tests/test_c.py": "from .helper import theorem1\n",
        "tests/test_d.py": "import subprocess, sys\n"
                           "subprocess.run([sys.executable, '-m', 'gpc_verify', 'design'])\n",
        "tests/test_e.py": "from gpc_verify.cli import main\nfrom gpc_verify import errors\n",
        "tests/test_f.py": "import json\n",
    })
    idx = M.index_tests(tmp_path)
    assert idx.files == [f"tests/test_{c}.py" for c in "abcdef"]
    assert idx.cli == {"tests/test_d.py", "tests/test_e.py"}
    # the importers first (a test importing it and the CLI among them), then a test importing a
    # module that imports it, the CLI's tests last
    assert M.select_tests("gpc_verify/errors.py", idx) == ["tests/test_a.py", "tests/test_e.py", "tests/test_b.py",
                                                           "tests/test_d.py"]
    assert M.select_tests("gpc_verify/search/falsify.py", idx) == ["tests/test_b.py", "tests/test_d.py",
                                                                   "tests/test_e.py"]
    # a parent package runs when a submodule is imported; a helper's imports count
    assert M.select_tests("gpc_verify/search/__init__.py", idx)[0] == "tests/test_b.py"
    assert M.select_tests("proofs/theorem1.py", idx) == ["tests/test_c.py", "tests/test_d.py", "tests/test_e.py"]
    assert "tests/test_f.py" not in {f for m in ("gpc_verify/errors.py", "proofs/theorem1.py")
                                     for f in M.select_tests(m, idx)}


def test_aggregation_gives_the_mean_over_seeds_and_its_spread(M: ModuleType) -> None:
    def mk(group: str, status: str) -> object:
        return M.Mutant("m.py", 0, 1, "number", "1", "2", status=status, group=group)

    results = [
        (1, [mk("a", "killed"), mk("a", "survived"), mk("b", "killed"), mk("b", "equivalent")]),   # 2 / 3
        (2, [mk("a", "killed"), mk("a", "timeout"), mk("b", "killed"), mk("b", "killed")]),        # 4 / 4
        (3, [mk("a", "survived"), mk("a", "flaky"), mk("b", "killed"), mk("b", "survived")]),      # 1 / 3
    ]
    s = M.aggregate(results)
    assert [(p["seed"], p["killed"], p["scored"]) for p in s["per_seed"]] == [(1, 2, 3), (2, 4, 4), (3, 1, 3)]
    assert s["mean"] == pytest.approx((2 / 3 + 1 + 1 / 3) / 3)
    assert (s["min"], s["max"]) == (pytest.approx(1 / 3), 1.0)
    assert s["std"] == pytest.approx(1 / 3)          # sample standard deviation of 2/3, 1, 1/3
    assert s["per_seed"][0]["groups"] == {"a": {"killed": 1, "scored": 2}, "b": {"killed": 1, "scored": 1}}
    assert s["per_seed"][2]["groups"]["a"] == {"killed": 0, "scored": 1}
    assert s["groups"]["a"]["killed"] == 3 and s["groups"]["a"]["scored"] == 5
    assert s["groups"]["a"]["mean"] == pytest.approx((1 / 2 + 1 + 0) / 3)
    table = M.markdown(s, {"commit": "abc+dirty", "date": "2026-01-01 00:00 UTC", "n": 4,
                           "against": "the default test run"})
    assert "| a | 1 / 2 | 2 / 2 | 0 / 1 | 50 % | 0 % - 100 % |" in table
    assert "| **all** | 2 / 3 (67 %) | 4 / 4 (100 %) | 1 / 3 (33 %) | **67 %** | 33 % - 100 % |" in table
    assert "abc+dirty" in table and "seeds 1, 2, 3" in table
    one = M.aggregate([(5, [mk("a", "equivalent")])])
    assert one["mean"] is None and one["std"] is None


def test_seeds_commit_and_arguments(M: ModuleType, tmp_path: Path) -> None:
    import argparse
    import subprocess

    seeds = M.fresh_seeds(5)
    assert len(set(seeds)) == 5
    assert M._seed_list("3,1,2") == [3, 1, 2]
    for bad in ("1,1", "a,b", ""):
        with pytest.raises(argparse.ArgumentTypeError, match="--seed-list"):
            M._seed_list(bad)
    with pytest.raises(SystemExit) as exc:
        M.main(["--module", "gpc_verify/no_such_module.py", "--own-only"])
    assert exc.value.code == 2
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    subprocess.run([*git, "init", "-q"], cwd=tmp_path, check=True)
    (tmp_path / "a.txt").write_text("a\n")
    subprocess.run([*git, "add", "a.txt"], cwd=tmp_path, check=True)
    subprocess.run([*git, "commit", "-qm", "a"], cwd=tmp_path, check=True)
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True,
                          check=True).stdout.strip()
    assert M.commit_id(tmp_path) == head
    (tmp_path / "a.txt").write_text("b\n")
    assert M.commit_id(tmp_path) == head + "+dirty"


def test_a_kill_by_a_test_the_mutant_created_is_confirmed(M: ModuleType, tmp_path: Path) -> None:
    """The clean re-run of the killing test: a missing test id passes, a failing test does not."""
    import os

    (tmp_path / "gpc_mutation_plugin.py").write_text(M._PLUGIN)
    tests = tmp_path / "tests"
    tests.mkdir()
    (tests / "test_p.py").write_text(
        "import pytest\n\n@pytest.mark.parametrize('x', [1, 2])\ndef test_p(x):\n    assert x < 2\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "GPC_MUTATION_FAILED": str(tmp_path / "first.txt")}
    missing = M._pytest(tmp_path, env, ["tests/test_p.py::test_p[3]"], 120)
    failing = M._pytest(tmp_path, env, ["tests/test_p.py::test_p[2]"], 120)
    passing = M._pytest(tmp_path, env, ["tests/test_p.py::test_p[1]"], 120)
    assert missing[0] == "killed" and missing[1] in (4, 5) and missing[2] is None
    assert failing[0] == "killed" and failing[2] == "tests/test_p.py::test_p[2]"
    assert M._passes_without_mutant(*missing)
    assert M._passes_without_mutant(*passing)
    assert not M._passes_without_mutant(*failing)
    assert not M._passes_without_mutant("timeout", None, None)
    assert not M._passes_without_mutant("killed", 2, None)     # a collection error


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_the_copy_is_a_git_checkout_of_the_tracked_files(M: ModuleType, tmp_path: Path) -> None:
    # as in CI's clean clone, the tests of a checkout's provenance run in the copy, at the same commit
    dest = tmp_path / "copy"
    M._copy_checkout(dest)

    def head(where: Path) -> str:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True,
                              check=True).stdout.strip()

    assert len(head(dest)) == 40 and head(dest) == head(M.REPO)
    tracked = subprocess.run(["git", "ls-files"], cwd=dest, capture_output=True, text=True, check=True).stdout.split()
    assert "pyproject.toml" in tracked and "tools/mutation.py" in tracked
