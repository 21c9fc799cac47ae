"""A small seeded mutation sampler: does the default test run kill planted bugs?

Each mutant changes one operator or constant in one core module (a comparison ``<`` -> ``<=``,
``+`` -> ``-``, ``and`` -> ``or``, a dropped ``not``, ``True`` -> ``False``, a numeric
constant scaled). A seeded sample of the possible mutants is run, one at a time, in a temporary
copy of the checkout, in two phases:

1. against the module's own test files and the near-miss tests (``TARGETS``; seconds);
2. a mutant that survives them is run against the whole default test run (``pytest`` with the
   project's selection, as ``make test`` runs it), so the score is that of the default run. The
   few tests marked ``wallclock`` (hang guards with a wall-clock bound) are left out of both
   phases: with several copies side by side they fail from load alone, and a mutant that makes a
   run hang is caught by the phase's time-out.

A mutant is *killed* when a test fails in either phase (or a phase exceeds its time limit: a
planted bug that makes the tests hang is caught too). Mutants judged *equivalent* (no
observable behaviour differs, so no test can kill them) are listed in ``EQUIVALENT`` with the
reason, and are left out of the score's denominator; a listed mutant that is killed all the same
is reported, since then the judgement was wrong. The score is killed / (run - equivalent).

Usage::

    python tools/mutation.py [--n 40] [--seed 14] [--jobs 1] [--own-only] [--only MODULE:INDEX]
                             [--timeout 300] [--full-timeout 1800] [--json bench_out/mutation.json]

Before any mutant, the default test run must pass on the unmutated copy (the copy imports the
package alone, as an install does). A kill is confirmed: the first failing test must fail again
with the mutant and pass without it; otherwise the mutant is reported as *flaky* and not scored.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import queue
import random
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

TARGETS: dict[str, list[str]] = {
    "gpc_verify/design/methods.py": ["tests/test_design.py", "tests/test_hardening.py"],
    "gpc_verify/run/simulate.py": ["tests/test_simulate.py", "tests/test_budget.py"],
    "gpc_verify/exact/certificates.py": ["tests/test_certificates.py", "tests/test_hardening.py",
                                   "tests/test_counterexamples_exact.py"],
    "gpc_verify/inputs/model.py": ["tests/test_spec.py"],
    "gpc_verify/inputs/spec.py": ["tests/test_spec.py"],
    "gpc_verify/inputs/lipschitz.py": ["tests/test_spec.py"],
    "gpc_verify/inputs/limits.py": ["tests/test_cli.py"],
    "gpc_verify/search/falsify.py": ["tests/test_falsify_units.py", "tests/test_falsify.py", "tests/test_hardening.py"],
}
"""Module -> the test files run against its mutants (its own tests and the near-miss tests)."""

_FALS = "gpc_verify/search/falsify.py"
_DECIDED_AND = "ev.status in ('ok', 'too_short') and math.isfinite(ev.margin)"
_DECIDED_OR = "ev.status in ('ok', 'too_short') or math.isfinite(ev.margin)"
_FINITE_IFF_DECIDED = ("every Evaluation that evaluate() returns has a finite margin exactly when its status is "
                       "'ok' or 'too_short' (run_case, the scopes and score give nan otherwise)")
_UNUSED_DEFAULT = "a default never used: every construction of the dataclass passes this field"
_OPTIMIZER_NEEDS_3 = ("with 0 or 1 simulation left the optimizer block does nothing: it runs only when "
                      "remaining >= dim + 1 >= 3 (x0 alone has N d >= 2 entries)")
_ONLY_CALLS_LEFT = ("the compilers run only on trees the parser validated, where the one node type left at this "
                    "test is a call of a whitelisted function by name: both tests are true for it")
_REAL_WHERE_FINITE = ("a constant of the whitelisted language is real wherever it is finite (no roots, logarithms "
                      "or non-integer powers), and sympy's oo, -oo, zoo and nan are neither finite nor real: the "
                      "two tests are true or false together")
_EPIGRAPH_X = ("X is the epigraph variable of the trace of the inverse of Rt (Pt in Theorem 2's LMI): it enters "
               "only through trace(X) and the PSD constraint of [[X, I], [I, Rt]], and its value is never read; a "
               "skew part of X changes neither the trace nor (whether the PSD constraint symmetrizes or forbids "
               "it) the feasible Rt")
_PADDING_UNREAD = "padding beyond the first L entries is never read: only sig[:L] is used"
_INCONCLUSIVE_IS_NEGATIVE = ("the run is inconclusive only when margin < 0 (margin >= 0 is conclusive), so "
                             "the comparison adds nothing to 'not conclusive'")

EQUIVALENT: dict[tuple[str, str, str, str, str], str] = {
    ("gpc_verify/run/simulate.py", "_recording_plan",
     "cap = max(2, min(int(max_samples), int(_MAX_STORED_ENTRIES // max(ny, 1))))", "max(ny, 1)", "max(ny, 2)"):
        "the state size ny = d + N d + P + accumulators is at least 7",
    ("gpc_verify/run/simulate.py", "_weights.positions",
     "return np.asarray(pair_position(N, arr[:, 0], arr[:, 1]), np.intp).reshape(-1)", "-1", "-2"):
        "numpy's reshape takes any negative size as the one inferred dimension",
    ("gpc_verify/inputs/lipschitz.py", "_abs_upper", "if not val.is_finite or not val.is_real:",
     "not val.is_finite or not val.is_real", "not val.is_finite and (not val.is_real)"): _REAL_WHERE_FINITE,
    ("gpc_verify/exact/certificates.py", "certify_design", "max_digits: int = 30) -> Certificate:", "30", "31"):
        "every certify() call here uses the schedule 4, 6, ..., max_digits: 31 adds no attempt",
    ("gpc_verify/exact/certificates.py", "_same_point",
     "if isinstance(v, Fraction) or isinstance(w, Fraction):",
     "isinstance(v, Fraction) or isinstance(w, Fraction)", "isinstance(v, Fraction) and isinstance(w, Fraction)"):
        "both points come from the same rounding of the same variables: a name is a Fraction in both or in neither",
    # falsify.py
    (_FALS, "falsify.run_eval", 'if ev.status in ("ok", "too_short") and math.isfinite(ev.margin):',
     _DECIDED_AND, _DECIDED_OR): _FINITE_IFF_DECIDED,
    (_FALS, "falsify.search", 'if ev.status in ("ok", "too_short") and math.isfinite(ev.margin):',
     _DECIDED_AND, _DECIDED_OR): _FINITE_IFF_DECIDED,
    (_FALS, "falsify.objective", 'if ev.status in ("ok", "too_short") and math.isfinite(ev.margin):',
     _DECIDED_AND, _DECIDED_OR): _FINITE_IFF_DECIDED,
    (_FALS, "_params", "L = min(max(2, len(case.signal)), 6) if multi else 0",
     "min(max(2, len(case.signal)), 6) if multi else 0", "min(max(2, len(case.signal)), 6) if multi else 1"):
        "L is read only when there are several graphs",
    (_FALS, "_params", "sig = list(case.signal) + [case.signal[-1]] * max(0, L - len(case.signal))",
     "max(0, L - len(case.signal))", "max(1, L - len(case.signal))"):
        _PADDING_UNREAD,
    (_FALS, "_params", "sig = list(case.signal) + [case.signal[-1]] * max(0, L - len(case.signal))",
     "L - len(case.signal)", "L + len(case.signal)"):
        _PADDING_UNREAD,
    (_FALS, "_MarginDef", "linear_only: bool = False", "False", "True"): _UNUSED_DEFAULT,
    ("gpc_verify/inputs/lipschitz.py", "_abs_lower", "if not val.is_finite or not val.is_real:",
     "not val.is_finite or not val.is_real", "not val.is_finite and (not val.is_real)"): _REAL_WHERE_FINITE,
    ("gpc_verify/exact/certificates.py", "_strict_common", "n = Af.shape[0]", "Af.shape[0]", "Af.shape[1]"):
        "check_system has just required A to be square",
    ("gpc_verify/design/methods.py", "_theorem2_lmi", "X = cp.Variable((d, d), symmetric=True)",
     "cp.Variable((d, d), symmetric=True)", "cp.Variable((d, d), symmetric=False)"): _EPIGRAPH_X,
    ("gpc_verify/design/methods.py", "_design_corollary", "X = cp.Variable((d, d), symmetric=True)",
     "cp.Variable((d, d), symmetric=True)", "cp.Variable((d, d), symmetric=False)"): _EPIGRAPH_X,
    ("gpc_verify/inputs/model.py", "_to_numpy", "if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):",
     "isinstance(node, ast.Call) and isinstance(node.func, ast.Name)",
     "isinstance(node, ast.Call) or isinstance(node.func, ast.Name)"): _ONLY_CALLS_LEFT,
    ("gpc_verify/inputs/model.py", "_to_sympy", "if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):",
     "isinstance(node, ast.Call) and isinstance(node.func, ast.Name)",
     "isinstance(node, ast.Call) or isinstance(node.func, ast.Name)"): _ONLY_CALLS_LEFT,
    (_FALS, "_MarginDef", "needs_pair_weights: bool = False", "False", "True"): _UNUSED_DEFAULT,
    (_FALS, "PropertyReport", "inconclusive: int = 0", "0", "1"): _UNUSED_DEFAULT,
    (_FALS, "PropertyReport", "skipped: int = 0", "0", "1"): _UNUSED_DEFAULT,
    (_FALS, "PropertyReport", "seed: int = 0", "0", "1"): _UNUSED_DEFAULT,
    (_FALS, "PropertyReport", "tolerance: float = 0.0", "0.0", "0.001"): _UNUSED_DEFAULT,
    (_FALS, "FalsifyResult", "refuted: bool = False", "False", "True"): _UNUSED_DEFAULT,
    (_FALS, "FalsifyResult", "tolerance: float = 0.0", "0.0", "0.001"): _UNUSED_DEFAULT,
    (_FALS, "falsify", "if optimizer and remaining > 0 and base is not None:", "remaining > 0", "remaining >= 0"):
        _OPTIMIZER_NEEDS_3,
    (_FALS, "falsify", "if optimizer and remaining > 0 and base is not None:", "remaining > 0", "remaining > 1"):
        _OPTIMIZER_NEEDS_3,
    (_FALS, "score", 'status = "too_short" if (too_short and not conclusive) else "ok"',
     "too_short and (not conclusive)", "too_short or not conclusive"):
        "only the consensus margin sets too_short (margin < 0 and not conclusive) and it is inconclusive only "
        "when margin < 0; every other margin is conclusive whenever finite: too_short == not conclusive",
    (_FALS, "_m_consensus", '"too_short": bool(margin < 0 and not conclusive), "max_weight": sim.max_weight,',
     "margin < 0", "margin <= 0"): _INCONCLUSIVE_IS_NEGATIVE,
    (_FALS, "_m_consensus", '"too_short": bool(margin < 0 and not conclusive), "max_weight": sim.max_weight,',
     "margin < 0", "margin < 1"): _INCONCLUSIVE_IS_NEGATIVE,
    (_FALS, "_eval_published", 'if ev.status != "ok" or not ev.conclusive:',
     "ev.status != 'ok' or not ev.conclusive", "ev.status != 'ok' and (not ev.conclusive)"):
        "score() of jx_le_jstar and of consensus has status 'ok' exactly when it is conclusive ('too_short' "
        "and 'nonfinite' are inconclusive), so 'or' and 'and' agree",
    (_FALS, "consensus_monodromy_radius", "U = sla.null_space(np.ones((1, N)))", "np.ones((1, N))",
     "np.ones((2, N))"):
        "two rows of ones have the same null space; the radius does not depend on its orthonormal basis",
    (_FALS, "consensus_cases", "Q = q * np.eye(A.shape[0])", "A.shape[0]", "A.shape[1]"): "A is square",
    (_FALS, "consensus_cases", "x0 = draw(gs.initial_states(n, A.shape[0], bound=2.0))", "A.shape[0]",
     "A.shape[1]"): "A is square",
    (_FALS, "generic_cases", "f = draw(gs.lipschitz_nonlinearities(s.d, max_coef=0.5)) if lip else None",
     "gs.lipschitz_nonlinearities(s.d, max_coef=0.5)", "gs.lipschitz_nonlinearities(s.d, max_coef=0.75)"):
        "the coefficient grid of lipschitz_nonlinearities has no value with 0.5 < |c| <= 0.75",
}
"""Mutants judged equivalent, by (module, enclosing function, source line, before, after), with
the reason: no input can tell them from the original, so no test can kill them."""

_CMP_SWAP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq,
             ast.NotEq: ast.Eq}
_BIN_SWAP = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult}


@dataclass
class Mutant:
    module: str
    index: int          # the index-th mutable site of the module (in ast.walk order)
    line: int
    kind: str
    before: str
    after: str
    function: str = "<module>"   # the enclosing function (qualified), which identifies the site
    status: str = ""    # killed | survived | timeout | equivalent | flaky
    phase: str = ""     # own (the module's tests) | full (the default test run) | "" (not killed)
    seconds: float = 0.0
    returncode: int | None = None
    killed_by: str | None = None    # the first failing test
    equivalent: str | None = None   # why no test can kill it, if judged so (``EQUIVALENT``)


def _docstring_ids(tree: ast.AST) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = getattr(node, "body", [])
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                ids.add(id(body[0].value))
    return ids


def _in_fstring_or_annotation(tree: ast.AST) -> set[int]:
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            skip.update(id(n) for n in ast.walk(node))
        for ann in ("annotation", "returns"):
            a = getattr(node, ann, None)
            if isinstance(a, ast.AST):
                skip.update(id(n) for n in ast.walk(a))
    return skip


def sites(tree: ast.AST) -> list[tuple[ast.AST, str]]:
    """Mutable sites in ``ast.walk`` order: (node, kind)."""
    skip = _docstring_ids(tree) | _in_fstring_or_annotation(tree)
    out: list[tuple[ast.AST, str]] = []
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in _CMP_SWAP:
            out.append((node, "compare"))
        elif isinstance(node, ast.BinOp) and type(node.op) in _BIN_SWAP:
            if not (isinstance(node.left, ast.Constant) and isinstance(node.left.value, str)):
                out.append((node, "binop"))
        elif isinstance(node, ast.BoolOp):
            out.append((node, "boolop"))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            out.append((node, "not"))
        elif isinstance(node, ast.Constant) and isinstance(node.value, bool):
            out.append((node, "bool"))
        elif (isinstance(node, ast.Constant) and isinstance(node.value, (int, float))
              and not isinstance(node.value, bool)):
            out.append((node, "number"))
    return out


def _mutate_number(v: float) -> int | float:
    if isinstance(v, int):
        return v + 1
    if v != 0 and abs(v) < 1e-3:
        return v * 1e5            # a tolerance loosened by five orders of magnitude
    return v * 1.5 if v != 0 else 1e-3


def _splice(source: str, node: ast.AST, text: str) -> str:
    """``source`` with the span of ``node`` replaced by ``text``; nothing else changes (the
    columns of ``ast`` are UTF-8 byte offsets, so the splice works on bytes)."""
    raw = source.encode()
    starts = [0]
    for line in raw.splitlines(keepends=True):
        starts.append(starts[-1] + len(line))
    a = starts[node.lineno - 1] + node.col_offset  # type: ignore[attr-defined]
    b = starts[node.end_lineno - 1] + node.end_col_offset  # type: ignore[attr-defined]
    return (raw[:a] + text.encode() + raw[b:]).decode()


def _parents(tree: ast.AST) -> dict[int, ast.AST]:
    """Node id -> its parent node."""
    return {id(c): p for p in ast.walk(tree) for c in ast.iter_child_nodes(p)}


def mutate(source: str, index: int) -> tuple[str, int, str, str, str]:
    """Apply the ``index``-th mutation; return (new source, line, kind, before, after).

    The new source is the old one with the mutated node's span replaced (the rest of the file,
    comments and layout included, is untouched); the replacement is parenthesized, so operator
    precedence around it cannot change."""
    tree = ast.parse(source)
    node, kind = sites(tree)[index]
    parents = _parents(tree) if kind in ("number", "bool") else {}
    return _mutation(source, node, kind, parents)


_MUTATED_FIELD = {"compare": "ops", "binop": "op", "boolop": "op", "bool": "value", "number": "value"}
"""The field of a site's node that its mutation changes."""


def _mutation(source: str, node: ast.AST, kind: str, parents: dict[int, ast.AST]) -> tuple[str, int, str, str, str]:
    """The mutation of one site (``node`` of ``kind``, parsed from ``source``), as :func:`mutate`
    returns it. The node is changed only while the mutant's text is made, then restored, so one
    parse of a module serves all its mutants. ``parents`` is needed for numbers and booleans."""
    # a constant is shown in its expression (``arr[:, 1]``, ``-1``), so that two constants on
    # one line are told apart
    shown = node
    if kind in ("number", "bool"):
        up = parents.get(id(node))
        while isinstance(up, (ast.Tuple, ast.Slice, ast.keyword)):
            up = parents.get(id(up))
        if isinstance(up, ast.expr) and len(ast.unparse(up)) <= 80:
            shown = up
    before = ast.unparse(shown)[:80]
    line = getattr(node, "lineno", 0)
    if kind == "not":
        operand = node.operand  # type: ignore[attr-defined]
        segment = ast.get_source_segment(source, operand) or ast.unparse(operand)
        new = _splice(source, node, f"({segment})")
        return new, line, kind, before, ast.unparse(operand)[:80]
    field = _MUTATED_FIELD[kind]
    original = getattr(node, field)
    try:
        if kind == "compare":
            node.ops = [_CMP_SWAP[type(node.ops[0])]()]  # type: ignore[attr-defined]
        elif kind == "binop":
            node.op = _BIN_SWAP[type(node.op)]()  # type: ignore[attr-defined]
        elif kind == "boolop":
            node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()  # type: ignore[attr-defined]
        elif kind == "bool":
            node.value = not node.value  # type: ignore[attr-defined]
        elif kind == "number":
            node.value = _mutate_number(node.value)  # type: ignore[attr-defined]
        after = ast.unparse(shown)[:80]
        text = repr(node.value) if kind in ("number", "bool") else f"({ast.unparse(node)})"  # type: ignore[attr-defined]
        return _splice(source, node, text), line, kind, before, after
    finally:
        setattr(node, field, original)


def enclosing_function(source: str, line: int) -> str:
    """The qualified name of the innermost function or class around ``line`` (``<module>`` if none)."""
    return _enclosing(_scopes(ast.parse(source)), line)


def _scopes(tree: ast.AST) -> list[tuple[int, int, int, str]]:
    """Every function and class of ``tree``: (depth, first line, last line, qualified name), in
    the order :func:`enclosing_function` visits them."""
    out: list[tuple[int, int, int, str]] = []

    def visit(node: ast.AST, prefix: str, depth: int) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}{child.name}"
                out.append((depth, child.lineno, child.end_lineno or child.lineno, name))
                visit(child, name + ".", depth + 1)
            else:
                visit(child, prefix, depth)

    visit(tree, "", 0)
    return out


def _enclosing(scopes: list[tuple[int, int, int, str]], line: int) -> str:
    """The innermost of ``scopes`` around ``line`` (the first found at the greatest depth)."""
    best: tuple[int, str] = (-1, "<module>")
    for depth, first, last, name in scopes:
        if first <= line <= last and depth > best[0]:
            best = (depth, name)
    return best[1]


@dataclass
class _Parsed:
    """One parse of a module's source: its sites, parents and scopes, shared by its mutants."""

    sites: list[tuple[ast.AST, str]]
    parents: dict[int, ast.AST]
    scopes: list[tuple[int, int, int, str]]


_PARSED: dict[str, _Parsed] = {}
"""Source text -> its parse (the source is the key, so an edited module is parsed anew)."""


def _parsed(source: str) -> _Parsed:
    if source not in _PARSED:
        if len(_PARSED) >= 32:
            _PARSED.clear()
        tree = ast.parse(source)
        _PARSED[source] = _Parsed(sites(tree), _parents(tree), _scopes(tree))
    return _PARSED[source]


def find(module: str, function: str, text: str, before: str, after: str) -> list[Mutant]:
    """The mutants of ``module`` on source lines equal to ``text`` inside ``function`` that
    change ``before`` into ``after`` (how an ``EQUIVALENT`` key is looked up)."""
    src = (REPO / module).read_text()
    lines = src.splitlines()
    out = []
    for i, (node, _) in enumerate(_parsed(src).sites):
        line = getattr(node, "lineno", 0)
        if line and lines[line - 1].strip() == text:
            m = make_mutant(module, i)
            if (m.function, m.before, m.after) == (function, before, after):
                out.append(m)
    return out


def sample(n: int, seed: int, modules: list[str] | None = None) -> list[Mutant]:
    """A seeded sample of ``n`` mutants, spread over the target modules (or ``modules``) in
    proportion to their sites."""
    rng = random.Random(seed)
    pool: list[tuple[str, int]] = []
    for mod in modules or TARGETS:
        pool += [(mod, i) for i in range(len(_parsed((REPO / mod).read_text()).sites))]
    chosen = rng.sample(pool, min(n, len(pool)))
    return [make_mutant(mod, i) for mod, i in chosen]


def make_mutant(module: str, index: int) -> Mutant:
    """The ``index``-th mutant of ``module``, with its equivalence judgement if one is recorded."""
    src = (REPO / module).read_text()
    parsed = _parsed(src)
    node, kind = parsed.sites[index]
    _, line, kind, before, after = _mutation(src, node, kind, parsed.parents)
    fn = _enclosing(parsed.scopes, line)
    m = Mutant(module, index, line, kind, before, after, function=fn)
    text = src.splitlines()[line - 1].strip() if line else ""
    m.equivalent = EQUIVALENT.get((module, fn, text, before, after))
    return m


def _copy_checkout(dest: Path) -> None:
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        src = REPO / f
        d = dest / f
        d.parent.mkdir(parents=True, exist_ok=True)
        if src.is_symlink():
            os.symlink(os.readlink(src), d)
        elif src.is_file():
            shutil.copy2(src, d)
    for f in (REPO / "gpc_verify").rglob("*.py"):     # uncommitted new modules of a working tree
        rel = f.relative_to(REPO)
        if not (dest / rel).exists() and "proofs" not in rel.parts:
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dest / rel)


_PLUGIN = """
import os


def pytest_runtest_logreport(report):
    path = os.environ["GPC_MUTATION_FAILED"]
    if report.failed and not os.path.exists(path):
        with open(path, "w") as fh:
            fh.write(report.nodeid)


def pytest_collectreport(report):
    pytest_runtest_logreport(report)
"""
"""A pytest plugin, written into each copy, that records the node id of the first failing test
(node ids may hold any character, so the summary line is not parsed)."""


def _pytest(work: Path, env: dict[str, str], args: list[str], timeout: float) -> tuple[str, int | None, str | None]:
    """Run pytest in the copy: ("killed" | "survived" | "timeout", return code, first failing test)."""
    failed_file = Path(env["GPC_MUTATION_FAILED"])
    failed_file.unlink(missing_ok=True)
    try:
        # the default selection, less the wall-clock hang guards: several copies side by side
        # slow every test down, and a hang is caught by this run's own time-out
        r = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                            "-p", "gpc_mutation_plugin", "-m", "not thorough and not wallclock",
                            "--ignore", "tests/test_mutation_tool.py", *args], cwd=work,
                           env=env, capture_output=True, text=True, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        return "timeout", None, None
    failed = failed_file.read_text() if failed_file.exists() else None
    # any failing run kills the mutant: failing tests (1), a collection error (2), a crash of
    # the run (3, 4) caused by the mutated module
    return ("survived" if r.returncode == 0 else "killed"), r.returncode, failed


def _prepare(work: Path) -> dict[str, str]:
    """Copy the checkout to ``work`` and return the environment that imports the copy."""
    _copy_checkout(work)
    (work / "gpc_mutation_plugin.py").write_text(_PLUGIN)
    # the import path holds the package only (as an install does): with the copy's root on it,
    # the top-level "proofs" folder would be importable, which a packaging test rules out
    site = work / "_site"
    site.mkdir()
    # in the copy only, the top-level proofs/ folder is linked in where an install puts it (gpc_verify.proofs)
    (work / "gpc_verify" / "proofs").symlink_to(Path("..") / "proofs", target_is_directory=True)
    (site / "gpc_verify").symlink_to(work / "gpc_verify", target_is_directory=True)
    (site / "gpc_mutation_plugin.py").symlink_to(work / "gpc_mutation_plugin.py")
    env = {**os.environ, "PYTHONPATH": str(site), "OPENBLAS_NUM_THREADS": "1",
           "PYTHONDONTWRITEBYTECODE": "1", "GPC_VERIFY_OUT": str(work / "out"),
           "GPC_MUTATION_FAILED": str(work / "first_failure.txt")}
    env.pop("GPC_HYPOTHESIS_PROFILE", None)       # the default run's profile (ci)
    probe = subprocess.run([sys.executable, "-c", "import gpc_verify; print(gpc_verify.__file__)"], cwd=work,
                           env=env, capture_output=True, text=True, check=True).stdout.strip()
    if not probe.startswith(str(work)):
        raise SystemExit(f"the copy is not the imported package ({probe}); aborting")
    return env


def _run_one(work: Path, env: dict[str, str], m: Mutant, timeout: float, full_timeout: float | None) -> None:
    path = work / m.module
    original = path.read_text()
    mutated = mutate(original, m.index)[0]
    path.write_text(mutated)
    t0 = time.monotonic()
    try:
        m.status, m.returncode, m.killed_by = _pytest(work, env, TARGETS[m.module], timeout)
        m.phase = "own" if m.status != "survived" else ""
        if m.status == "survived" and m.equivalent:
            m.status = "equivalent"
        elif m.status == "survived" and full_timeout is not None:
            m.status, m.returncode, m.killed_by = _pytest(work, env, [], full_timeout)
            m.phase = "full" if m.status != "survived" else ""
        if m.status == "killed" and m.killed_by:
            # a kill is confirmed: the failing test fails again with the mutant and passes
            # without it; otherwise it failed for another reason (a flaky or load-sensitive
            # test) and the mutant is not scored
            limit = timeout if m.phase == "own" else full_timeout or timeout
            again, _, _ = _pytest(work, env, [m.killed_by], limit)
            path.write_text(original)
            clean, _, _ = _pytest(work, env, [m.killed_by], limit)
            if again == "survived" or clean != "survived":
                m.status = "flaky"
    finally:
        path.write_text(original)
    m.seconds = round(time.monotonic() - t0, 1)


def run(mutants: list[Mutant], timeout: float, full_timeout: float | None, jobs: int = 1) -> None:
    """Run each mutant: its module's tests first, then (unless ``full_timeout`` is None, or the
    mutant is judged equivalent) the whole default test run for a survivor. ``jobs`` copies of
    the checkout run mutants side by side."""
    done = 0
    lock = threading.Lock()
    with tempfile.TemporaryDirectory(prefix="gpc-mutation-") as tmp:
        copies: queue.Queue[tuple[Path, dict[str, str]]] = queue.Queue()
        for j in range(max(1, jobs)):
            work = Path(tmp) / f"copy{j}"
            copies.put((work, _prepare(work)))

        def task(m: Mutant) -> None:
            nonlocal done
            work, env = copies.get()
            try:
                _run_one(work, env, m, timeout, full_timeout)
            finally:
                copies.put((work, env))
            with lock:
                done += 1
                where = f" [{m.phase}{': ' + m.killed_by if m.killed_by else ''}]" if m.phase else ""
                print(f"[{done:>3}/{len(mutants)}] {m.status:<10} {m.module}:{m.line} {m.function}() {m.kind}: "
                      f"{m.before!r} -> {m.after!r} ({m.seconds} s){where}", flush=True)

        if full_timeout is not None:
            # the default run must pass on the unmutated copy, or phase 2 would count the
            # copy's own failures as kills
            work, env = copies.get()
            t0 = time.monotonic()
            status, _, failed = _pytest(work, env, [], full_timeout)
            copies.put((work, env))
            print(f"[baseline] default test run on the unmutated copy: {status} ({time.monotonic() - t0:.0f} s)",
                  flush=True)
            if status != "survived":
                raise SystemExit(f"the default test run fails without any mutant ({failed or status}); aborting")
        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            list(pool.map(task, mutants))


def score(mutants: list[Mutant]) -> tuple[int, int]:
    """(killed, scored): a time-out counts as killed; equivalent survivors and mutants whose only
    failing test also fails without them (flaky) are not scored."""
    killed = sum(m.status in ("killed", "timeout") for m in mutants)
    return killed, sum(m.status not in ("equivalent", "flaky") for m in mutants)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40, help="mutants sampled (default 40)")
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--only", action="append", default=[], metavar="MODULE:INDEX",
                    help="run these mutants instead of a sample (repeatable), e.g. gpc_verify/run/simulate.py:100")
    ap.add_argument("--module", action="append", default=[], choices=list(TARGETS),
                    help="sample from these modules only (repeatable)")
    ap.add_argument("--own-only", action="store_true",
                    help="run each mutant against its module's tests only (a lower bound on the score)")
    ap.add_argument("--timeout", type=float, default=300, help="seconds per run of a module's tests")
    ap.add_argument("--full-timeout", type=float, default=1800, help="seconds per default test run")
    ap.add_argument("--jobs", type=int, default=1, help="mutants run side by side, each in its own copy (default 1)")
    ap.add_argument("--json", type=Path, default=REPO / "bench_out" / "mutation.json")
    args = ap.parse_args()
    if args.only:
        mutants = []
        for spec in args.only:
            mod, _, idx = spec.rpartition(":")
            if mod not in TARGETS or not idx.isdigit():
                ap.error(f"--only {spec!r}: expected MODULE:INDEX with MODULE one of {', '.join(TARGETS)}")
            mutants.append(make_mutant(mod, int(idx)))
    else:
        mutants = sample(args.n, args.seed, args.module or None)
    run(mutants, args.timeout, None if args.own_only else args.full_timeout, args.jobs)
    killed, scored = score(mutants)
    pct = f"{100 * killed / scored:.0f} %" if scored else "n/a"
    against = "the modules' own tests only" if args.own_only else "the default test run"
    print(f"\nmutation score: {killed}/{scored} non-equivalent mutants killed = {pct} (seed {args.seed}; "
          f"{len(mutants) - scored} judged equivalent; against {against})")
    for m in mutants:
        if m.status == "flaky":
            print(f"  not scored (flaky): {m.killed_by} did not fail reproducibly with {m.module}:{m.line} alone")
    wrong = [m for m in mutants if m.equivalent and m.status in ("killed", "timeout")]
    for m in wrong:
        print(f"  judged equivalent but killed (the judgement is wrong): {m.module}:{m.line} {m.function}()")
    survivors = [m for m in mutants if m.status == "survived"]
    if survivors:
        print("survivors (gaps in the tests, or equivalent mutants still to be judged):")
        for m in survivors:
            print(f"  {m.module}:{m.line} [{m.index}] {m.function}() {m.kind}: {m.before!r} -> {m.after!r}")
    equivalent = [m for m in mutants if m.status == "equivalent"]
    if equivalent:
        print("judged equivalent:")
        for m in equivalent:
            print(f"  {m.module}:{m.line} {m.function}() {m.before!r} -> {m.after!r}: {m.equivalent}")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"seed": args.seed, "n": len(mutants), "killed": killed, "scored": scored,
                                     "score": killed / scored if scored else None, "against": against,
                                     "mutants": [asdict(m) for m in mutants]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
