"""A seeded mutation sampler over every module: does the default test run kill planted bugs?

Each mutant changes one token in one module of the package or of the deciders (``proofs/``): a
comparison ``<`` -> ``<=``, ``+`` -> ``-``, ``and`` -> ``or``, a dropped ``not``, ``True`` ->
``False``, a numeric constant scaled, a status literal or dict key changed (``"ok"`` ->
``"ok_"``), ``return x`` -> ``return not x`` in a function declared to return ``bool``, a dropped
``continue`` or ``break`` (-> ``pass``), ``min`` <-> ``max``.

The modules are found by walking ``gpc_verify/**/*.py`` and ``proofs/**/*.py``, and each is put
in one group by its file stem (``GROUPS``; an ``__init__.py`` by its folder, ``DIR_GROUPS``;
everything under ``proofs/`` is a decider), so the sampler does not depend on the package's
layout. A module no group names stops the tool (a unit test checks that none is left out). The
sample is stratified: every group gets an equal share of the ``n`` mutants of a seed (the
remainder to groups drawn by the seed), and within a group the mutation sites are drawn
uniformly, so every group has mutants in every seed once ``n`` is at least the number of groups.

Each mutant runs, in a temporary copy of the checkout, in two phases:

1. against the test files that import its module (static analysis of the tests' imports, a
   test's own helper modules followed; ``TARGETS`` adds near-miss test files for a module), then
   those importing a module that imports it, the tests that reach every module through the
   command line (those importing the CLI or running ``python -m gpc_verify``) last, with ``-x``;
2. a mutant that survives them is run against the rest of the default test run (``pytest`` with
   the project's selection, as ``make test`` runs it, on the test files phase 1 did not run), so
   the two phases together are the whole default run and the score is that of the default run. The few
   tests marked ``wallclock`` (hang guards with a wall-clock bound) are left out of both phases:
   with several copies side by side they fail from load alone, and a mutant that makes a run
   hang is caught by the phase's time-out.

A mutant is *killed* when a test fails in either phase (or a phase exceeds its time limit: a
planted bug that makes the tests hang is caught too). Mutants judged *equivalent* (no
observable behaviour differs, so no test can kill them) are listed in ``EQUIVALENT`` with the
reason, and are left out of the score's denominator; a listed mutant that is killed all the same
is reported, since then the judgement was wrong. A seed's score is killed / (run - equivalent -
flaky).

Several fresh seeds are drawn (``--seeds K``, from ``secrets``; ``--seed-list`` names them
instead), the baseline default run happens once for all of them, and the report gives each seed's
score, each group's killed / non-equivalent per seed, the **mean over the seeds** and its spread
(min-max and sample standard deviation), with the commit and the date: never the best seed.

Usage::

    python tools/mutation.py [--seeds 3 | --seed-list 11,12,13] [--n 24] [--jobs 2] [--own-only]
                             [--group GROUP] [--module PATH] [--only PATH:INDEX]
                             [--timeout S] [--full-timeout S] [--json bench_out/mutation.json]
                             [--markdown FILE]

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
import re
import secrets
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]

_RUN_TESTS = ["tests/test_simulate.py", "tests/test_budget.py", "tests/test_nearmiss_run.py"]
_SEARCH_NEARMISS = ["tests/test_nearmiss_search.py"]
_BOUNDARY_TESTS = ["tests/test_nearmiss_boundary.py", "tests/test_boundary.py"]
_FALSIFY_TESTS = ["tests/test_falsify_units.py", "tests/test_falsify.py", "tests/test_hardening.py"]

TARGETS: dict[str, list[str]] = {
    "gpc_verify/design/methods.py": ["tests/test_nearmiss_design.py", "tests/test_design.py",
                                     "tests/test_hardening.py"],
    "gpc_verify/design/audit.py": ["tests/test_nearmiss_design.py", "tests/test_nearmiss_audit.py"],
    "gpc_verify/run/pipeline.py": ["tests/test_nearmiss_run.py"],
    **{f"gpc_verify/run/{m}.py": list(_RUN_TESTS)
       for m in ("simulate", "sim_inputs", "weights", "dynamics", "integrate", "bookkeeping", "sim_result")},
    "gpc_verify/exact/certificates.py": ["tests/test_certificates.py", "tests/test_hardening.py",
                                         "tests/test_counterexamples_exact.py"],
    "gpc_verify/inputs/model.py": ["tests/test_spec.py", "tests/test_nearmiss_inputs.py"],
    "gpc_verify/inputs/spec.py": ["tests/test_spec.py"],
    "gpc_verify/inputs/method.py": ["tests/test_spec.py"],
    "gpc_verify/inputs/lipschitz.py": ["tests/test_spec.py", "tests/test_nearmiss_inputs.py"],
    "gpc_verify/inputs/limits.py": ["tests/test_cli.py", "tests/test_nearmiss_inputs.py"],
    "gpc_verify/inputs/resources.py": ["tests/test_nearmiss_inputs.py"],
    "gpc_verify/core/validate.py": ["tests/test_validate.py", "tests/test_nearmiss_inputs.py"],
    "gpc_verify/search/falsify.py": [*_SEARCH_NEARMISS, *_FALSIFY_TESTS],
    "gpc_verify/search/cases.py": list(_FALSIFY_TESTS),
    "gpc_verify/search/margins.py": list(_FALSIFY_TESTS),
    "gpc_verify/search/properties.py": ["tests/test_falsify_units.py", "tests/test_properties.py"],
    **{f"gpc_verify/search/{m}.py": list(_SEARCH_NEARMISS)
       for m in ("attack", "campaign", "strategies", "graph_strategies", "reproducible")},
    **{f"gpc_verify/search/{m}.py": list(_BOUNDARY_TESTS) for m in ("boundary", "linearization", "side_checks")},
    "gpc_verify/__init__.py": ["tests/test_public_api.py", "tests/test_nearmiss_core.py"],
    "gpc_verify/core/outputs.py": ["tests/test_nearmiss_core.py"],
    "gpc_verify/core/safe_io.py": ["tests/test_nearmiss_core.py", "tests/test_safe_inputs.py"],
    "gpc_verify/core/safe_json.py": ["tests/test_nearmiss_core.py", "tests/test_safe_inputs.py"],
    "gpc_verify/core/solverlog.py": ["tests/test_nearmiss_core.py", "tests/test_solver_provenance.py"],
    "gpc_verify/claims/registry.py": ["tests/test_nearmiss_bookkeeping.py", "tests/test_registry_hostile.py"],
    "gpc_verify/cli/console.py": ["tests/test_nearmiss_cli.py", "tests/test_nearmiss_console.py"],
    "gpc_verify/cli/options.py": ["tests/test_nearmiss_cli.py"],
    "gpc_verify/cli/explain.py": ["tests/test_nearmiss_cli.py"],
}
"""Module -> the test files run against its mutants (its own tests and the near-miss tests)."""

_FALS = "gpc_verify/search/falsify.py"
_CASES = "gpc_verify/search/cases.py"
_MARG = "gpc_verify/search/margins.py"
_PROPS = "gpc_verify/search/properties.py"
_DECIDED_AND = "ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) and math.isfinite(ev.margin)"
_DECIDED_OR = "ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) or math.isfinite(ev.margin)"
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
    ("gpc_verify/design/methods.py", "design_theorem2", "d = A.shape[0]", "A.shape[0]", "A.shape[1]"):
        "A is square here: check_system (agent.A square) runs first",
    ("gpc_verify/exact/kinds.py", "_var_a1", "n = A.shape[0]", "A.shape[0]", "A.shape[1]"):
        "A is square here: certify() and check_certificate() both run check_shapes (inputs.A square) before a "
        "kind's claims are built",
    ("gpc_verify/run/integrate.py", "_recording_plan",
     "cap = max(2, min(int(max_samples), int(_MAX_STORED_ENTRIES // max(ny, 1))))", "max(ny, 1)", "max(ny, 2)"):
        "the state size ny = d + N d + P + accumulators is at least 7",
    ("gpc_verify/run/integrate.py", "_integrate",
     "if row + len(sel) > len(Ystore):   # only if the integrator returned another grid",
     "row + len(sel) > len(Ystore)", "row + len(sel) >= len(Ystore)"):
        "at equality the store is rebuilt at its own size (its first row rows copied, the rest written "
        "next): the same array, only reallocated",
    ("gpc_verify/run/weights.py", "_weights.positions",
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
    ("gpc_verify/exact/rational.py", "_ldl", "continue", "continue", "pass"):
        "a zero multiplier f changes no entry of row i (exact Fractions: ri[j] - 0 * rk[j] = ri[j]), and the "
        "mirror then rewrites the upper entries with the values they already hold (row i has not changed "
        "since it was last mirrored): skipping the row is only faster",
    (_FALS, "falsify.run_eval", 'if ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) and math.isfinite(ev.margin):',
     _DECIDED_AND, _DECIDED_OR): _FINITE_IFF_DECIDED,
    (_FALS, "falsify.search", 'if ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) and math.isfinite(ev.margin):',
     _DECIDED_AND, _DECIDED_OR): _FINITE_IFF_DECIDED,
    (_FALS, "falsify.objective", 'if ev.status in (EvalStatus.OK, EvalStatus.TOO_SHORT) and math.isfinite(ev.margin):',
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
    (_MARG, "_MarginDef", "linear_only: bool = False", "False", "True"): _UNUSED_DEFAULT,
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
    (_MARG, "_MarginDef", "needs_pair_weights: bool = False", "False", "True"): _UNUSED_DEFAULT,
    (_PROPS, "PropertyReport", "inconclusive: int = 0", "0", "1"): _UNUSED_DEFAULT,
    (_PROPS, "PropertyReport", "skipped: int = 0", "0", "1"): _UNUSED_DEFAULT,
    (_PROPS, "PropertyReport", "seed: int = 0", "0", "1"): _UNUSED_DEFAULT,
    (_PROPS, "PropertyReport", "tolerance: float = 0.0", "0.0", "0.001"): _UNUSED_DEFAULT,
    (_FALS, "FalsifyResult", "refuted: bool = False", "False", "True"): _UNUSED_DEFAULT,
    (_FALS, "FalsifyResult", "tolerance: float = 0.0", "0.0", "0.001"): _UNUSED_DEFAULT,
    (_FALS, "falsify", "if optimizer and remaining > 0 and base is not None:", "remaining > 0", "remaining >= 0"):
        _OPTIMIZER_NEEDS_3,
    (_FALS, "falsify", "if optimizer and remaining > 0 and base is not None:", "remaining > 0", "remaining > 1"):
        _OPTIMIZER_NEEDS_3,
    (_MARG, "score", 'status = EvalStatus.TOO_SHORT if (too_short and not conclusive) else EvalStatus.OK',
     "too_short and (not conclusive)", "too_short or not conclusive"):
        "only the consensus margin sets too_short (margin < 0 and not conclusive) and it is inconclusive only "
        "when margin < 0; every other margin is conclusive whenever finite: too_short == not conclusive",
    (_MARG, "_m_consensus", '"too_short": bool(margin < 0 and not conclusive), "max_weight": sim.max_weight,',
     "margin < 0", "margin <= 0"): _INCONCLUSIVE_IS_NEGATIVE,
    (_MARG, "_m_consensus", '"too_short": bool(margin < 0 and not conclusive), "max_weight": sim.max_weight,',
     "margin < 0", "margin < 1"): _INCONCLUSIVE_IS_NEGATIVE,
    (_PROPS, "_eval_published", 'if ev.status != "ok" or not ev.conclusive:',
     "ev.status != 'ok' or not ev.conclusive", "ev.status != 'ok' and (not ev.conclusive)"):
        "score() of jx_le_jstar and of consensus has status 'ok' exactly when it is conclusive ('too_short' "
        "and 'nonfinite' are inconclusive), so 'or' and 'and' agree",
    (_MARG, "consensus_monodromy_radius", "U = sla.null_space(np.ones((1, N)))", "np.ones((1, N))",
     "np.ones((2, N))"):
        "two rows of ones have the same null space; the radius does not depend on its orthonormal basis",
    ("gpc_verify/core/safe_io.py", "read_regular_file", "chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))",
     "max_bytes + 1", "max_bytes + 2"):
        "a file whose size on disk exceeds max_bytes is refused before the read; one that grows while read is "
        "refused once max_bytes + 1 bytes are in, and reading one byte more before that refusal changes neither "
        "the refusal nor the bytes of an accepted file (read to its end either way)",
    ("gpc_verify/run/sim_result.py", "SimResult.edge_weights", 'self.__dict__["_tracked_index"] = where',
     "self.__dict__['_tracked_index']", "self.__dict__['_tracked_index_']"):
        "the index is a cache: stored under another key it is never found and is rebuilt, identically, on "
        "every call (only slower)",
    (_CASES, "consensus_cases", "Q = q * np.eye(A.shape[0])", "A.shape[0]", "A.shape[1]"): "A is square",
    (_CASES, "consensus_cases", "x0 = draw(gs.initial_states(n, A.shape[0], bound=2.0))", "A.shape[0]",
     "A.shape[1]"): "A is square",
    (_CASES, "generic_cases", "f = draw(gs.lipschitz_nonlinearities(s.d, max_coef=0.5)) if lip else None",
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
    group: str = ""                 # the module's group (``GROUPS``)


def _walk(tree: ast.AST) -> tuple[list[ast.AST], dict[int, ast.AST]]:
    """Every node of ``tree`` in ``ast.walk`` order (breadth first) and node id -> parent, in one pass."""
    nodes = [tree]
    parents: dict[int, ast.AST] = {}
    i = 0
    while i < len(nodes):
        p = nodes[i]
        i += 1
        for c in ast.iter_child_nodes(p):
            parents[id(c)] = p
            nodes.append(c)
    return nodes, parents


def _docstring_ids(nodes: list[ast.AST]) -> set[int]:
    ids = set()
    for node in nodes:
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = getattr(node, "body", [])
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                ids.add(id(body[0].value))
    return ids


def _in_fstring_or_annotation(nodes: list[ast.AST]) -> set[int]:
    skip: set[int] = set()
    for node in nodes:
        if isinstance(node, ast.JoinedStr):
            skip.update(id(n) for n in ast.walk(node))
        for ann in ("annotation", "returns"):
            a = getattr(node, ann, None)
            if isinstance(a, ast.AST):
                skip.update(id(n) for n in ast.walk(a))
    return skip


_LITERAL = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]{0,40}$")
"""A string constant that reads as a key or a status (``"ok"``, ``"too_short"``, ``"used_by"``),
not a message: only these are mutated."""

_SWAP_NAME = {"min": "max", "max": "min"}


def _bool_returns(nodes: list[ast.AST]) -> set[int]:
    """The ``return`` statements (with a value other than a constant) of functions annotated
    ``-> bool``, nested functions' own returns aside."""
    out: set[int] = set()

    def own_returns(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
                continue
            if isinstance(child, ast.Return) and child.value is not None \
                    and not isinstance(child.value, ast.Constant):
                out.add(id(child))
            own_returns(child)

    for node in nodes:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            r = node.returns
            if (isinstance(r, ast.Name) and r.id == "bool") or (isinstance(r, ast.Constant) and r.value == "bool"):
                own_returns(node)
    return out


def _literal_site(node: ast.Constant, parents: dict[int, ast.AST]) -> bool:
    """A key-like string constant compared, used as a dict key or subscript, or returned."""
    if not (isinstance(node.value, str) and _LITERAL.match(node.value)):
        return False
    up = parents.get(id(node))
    if isinstance(up, (ast.Tuple, ast.List, ast.Set)):
        up = parents.get(id(up))
        return isinstance(up, ast.Compare)
    if isinstance(up, ast.Dict):
        return any(k is node for k in up.keys)
    if isinstance(up, ast.Subscript):
        return up.slice is node
    return isinstance(up, (ast.Compare, ast.Return))


def sites(tree: ast.AST, walked: tuple[list[ast.AST], dict[int, ast.AST]] | None = None) -> list[tuple[ast.AST, str]]:
    """Mutable sites in ``ast.walk`` order: (node, kind). ``walked`` is :func:`_walk` of ``tree``
    if the caller has it."""
    nodes, parents = _walk(tree) if walked is None else walked
    skip = _docstring_ids(nodes) | _in_fstring_or_annotation(nodes)
    bool_returns = _bool_returns(nodes)
    out: list[tuple[ast.AST, str]] = []
    for node in nodes:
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
        elif isinstance(node, ast.Constant) and _literal_site(node, parents):
            out.append((node, "string"))
        elif isinstance(node, ast.Return) and id(node) in bool_returns:
            out.append((node, "return"))
        elif isinstance(node, (ast.Continue, ast.Break)):
            out.append((node, "jump"))
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _SWAP_NAME:
            out.append((node, "minmax"))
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
    parents = _parents(tree) if kind in ("number", "bool", "string") else {}
    return _mutation(source, node, kind, parents)


_MUTATED_FIELD = {"compare": "ops", "binop": "op", "boolop": "op", "bool": "value", "number": "value",
                  "string": "value"}
"""The field of a site's node that its mutation changes."""


def _mutation(source: str, node: ast.AST, kind: str, parents: dict[int, ast.AST]) -> tuple[str, int, str, str, str]:
    """The mutation of one site (``node`` of ``kind``, parsed from ``source``), as :func:`mutate`
    returns it. The node is changed only while the mutant's text is made, then restored, so one
    parse of a module serves all its mutants. ``parents`` is needed for numbers and booleans."""
    # a constant is shown in its expression (``arr[:, 1]``, ``-1``), so that two constants on
    # one line are told apart
    shown = node
    if kind in ("number", "bool", "string"):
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
    if kind == "return":
        value = node.value  # type: ignore[attr-defined]
        segment = ast.get_source_segment(source, value) or ast.unparse(value)
        new = _splice(source, value, f"not ({segment})")
        return new, line, kind, before, f"return not ({ast.unparse(value)})"[:80]
    if kind == "jump":
        return _splice(source, node, "pass"), line, kind, before, "pass"
    if kind == "minmax":
        func = node.func  # type: ignore[attr-defined]
        name = func.id
        func.id = _SWAP_NAME[name]
        try:
            after = ast.unparse(node)[:80]
        finally:
            func.id = name
        return _splice(source, func, _SWAP_NAME[name]), line, kind, before, after
    attr = _MUTATED_FIELD[kind]
    original = getattr(node, attr)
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
        elif kind == "string":
            node.value = node.value + "_"  # type: ignore[attr-defined]
        after = ast.unparse(shown)[:80]
        text = repr(node.value) if kind in ("number", "bool", "string") else f"({ast.unparse(node)})"  # type: ignore[attr-defined]
        return _splice(source, node, text), line, kind, before, after
    finally:
        setattr(node, attr, original)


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
        if len(_PARSED) >= 256:
            _PARSED.clear()
        tree = ast.parse(source)
        walked = _walk(tree)
        _PARSED[source] = _Parsed(sites(tree, walked), walked[1], _scopes(tree))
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


GROUPS: dict[str, tuple[str, ...]] = {
    "design": ("design", "riccati", "sdp", "numeric", "conditions", "audit", "design_result", "methods", "result"),
    "inputs": ("model", "spec", "method", "limits", "lipschitz", "resources", "validate"),
    "run": ("simulate", "pipeline", "sim_result", "sim_inputs", "weights", "dynamics", "integrate",
            "bookkeeping", "dense"),
    "certificates": ("exact", "projection", "cert_kinds", "cert_check", "certificates", "design_certificate",
                     "rational", "kinds", "checker"),
    "search": ("falsify", "cases", "margins", "properties", "strategies", "graph_strategies", "attack",
               "campaign", "reproducible", "refutes"),
    "boundary": ("boundary", "linearization", "side_checks"),
    "bookkeeping": ("registry", "ledger", "parallel", "findings", "verdict", "proofgraph"),
    "report": ("report", "referee", "reproduce", "check", "commands", "provenance", "figures", "htmlfilters",
               "evidence_view", "export", "html", "referee_text", "referee_render", "collect", "assemble",
               "render", "build", "sections", "system_check", "check_result",
               "check_statements"),
    "cli": ("cli", "console", "explain", "cli_help", "main", "help", "__main__", "options", "run_commands",
            "audit_commands"),
    "core": ("errors", "outputs", "safe_io", "safe_json", "budget", "solverlog", "tolerances"),
}
"""Group -> the file stems of its modules (a module's place in the package does not matter, so the
table holds both the flat names and the names inside subpackages). Every module under
``proofs/`` is in the group ``deciders``."""

DECIDERS = "deciders"

DIR_GROUPS: dict[str, str] = {
    "gpc_verify": "core", "core": "core", "claims": "bookkeeping", "inputs": "inputs", "design": "design",
    "exact": "certificates", "run": "run", "search": "search", "report": "report", "cli": "cli",
}
"""Folder -> the group of its ``__init__.py``."""

_STEM_GROUP = {stem: g for g, stems in GROUPS.items() for stem in stems}


def discover_modules(root: Path = REPO) -> list[str]:
    """Every module of the package and of the deciders: ``gpc_verify/**/*.py`` and
    ``proofs/**/*.py`` relative to ``root``, sorted (symbolic links are not followed, so the
    package's link to ``proofs`` does not count its modules twice)."""
    out: set[str] = set()
    for top in ("gpc_verify", "proofs"):
        for dirpath, dirnames, filenames in os.walk(root / top):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__" and not d.startswith("."))
            for f in filenames:
                path = Path(dirpath) / f
                if f.endswith(".py") and not path.is_symlink():
                    out.add(path.relative_to(root).as_posix())
    return sorted(out)


def group_of(module: str) -> str | None:
    """The group of ``module`` (a path relative to the checkout), or None if no group names it."""
    parts = Path(module).parts
    if parts and parts[0] == "proofs":
        return DECIDERS
    stem = Path(module).stem
    if stem == "__init__":
        return DIR_GROUPS.get(parts[-2]) if len(parts) >= 2 else None
    return _STEM_GROUP.get(stem)


def assign_groups(modules: list[str]) -> dict[str, str]:
    """Module -> group for every module; a module no group names is an error (a new module must
    be placed in a group, not silently left out of the sample)."""
    out: dict[str, str] = {}
    missing = []
    for m in modules:
        g = group_of(m)
        if g is None:
            missing.append(m)
        else:
            out[m] = g
    if missing:
        raise ValueError(f"modules in no group (add their stems to GROUPS in tools/mutation.py): {', '.join(missing)}")
    return out


def module_name(path: str) -> str:
    """The import name of a module file: ``gpc_verify/search/falsify.py`` ->
    ``gpc_verify.search.falsify``; ``proofs/xi/theorem1.py`` -> ``gpc_verify.proofs.xi.theorem1`` (the
    package reaches the deciders through its ``proofs`` link); a package's ``__init__.py`` is the
    package."""
    parts = list(Path(path).with_suffix("").parts)
    if parts and parts[0] == "proofs":
        parts = ["gpc_verify", *parts]
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


_CLI_MODULES = ("gpc_verify.cli", "gpc_verify.__main__")
"""Modules whose import reaches every module (the command line dispatches to all of them)."""


def _imports(path: Path, tests_root: Path, seen: set[Path] | None = None) -> tuple[set[str], bool]:
    """The ``gpc_verify`` module names a test file imports (its own helper modules under
    ``tests_root`` followed, a ``from P import X`` giving both ``P`` and ``P.X``), and whether it
    reaches the command line (imports the CLI, or runs ``python -m gpc_verify`` in a subprocess)."""
    seen = set() if seen is None else seen
    if path in seen or not path.is_file():
        return set(), False
    seen.add(path)
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    cli = False
    for node in ast.walk(tree):
        found: list[str] = []
        local: list[Path] = []
        if isinstance(node, ast.Import):
            found = [a.name for a in node.names]
            local = [tests_root.parent / (a.name.replace(".", "/") + ".py") for a in node.names
                     if a.name.split(".")[0] == tests_root.name]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = path.parent
                for _ in range(node.level - 1):
                    base = base.parent
                mod = base / (node.module or "").replace(".", "/")
                local = [mod.with_suffix(".py")] if node.module else [base / (a.name + ".py") for a in node.names]
            elif node.module:
                found = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
                if node.module.split(".")[0] == tests_root.name:
                    mod = tests_root.parent / node.module.replace(".", "/")
                    local = [mod.with_suffix(".py"), *(mod / (a.name + ".py") for a in node.names)]
        elif isinstance(node, (ast.List, ast.Tuple)):
            items = [e.value if isinstance(e, ast.Constant) else None for e in node.elts]
            if any(a == "-m" and b == "gpc_verify" for a, b in zip(items, items[1:])):
                cli = True                        # a subprocess runs ``python -m gpc_verify``
        for name in found:
            if name == "gpc_verify" or name.startswith("gpc_verify."):
                names.add(name)
                if any(name == c or name.startswith(c + ".") for c in _CLI_MODULES):
                    cli = True
        for helper in local:
            sub, sub_cli = _imports(helper, tests_root, seen)
            names |= sub
            cli = cli or sub_cli
    return names, cli


def _module_imports(root: Path, path: str) -> set[str]:
    """The module names a module of the package imports (relative imports resolved, a ``from P
    import X`` giving both ``P`` and ``P.X``; imports inside functions included)."""
    name = module_name(path)
    package = name if Path(path).name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse((root / path).read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                parts = parts[:len(parts) - (node.level - 1)]
                base = ".".join([*parts, *([node.module] if node.module else [])])
            else:
                base = node.module or ""
            out.add(base)
            out |= {f"{base}.{a.name}" for a in node.names}
    return out


def _resolve(names: set[str], by_name: dict[str, str]) -> set[str]:
    """The module paths of ``names`` (importing ``a.b.c`` runs ``a`` and ``a.b`` too)."""
    paths: set[str] = set()
    for name in names:
        parts = name.split(".")
        for k in range(1, len(parts) + 1):
            hit = by_name.get(".".join(parts[:k]))
            if hit:
                paths.add(hit)
    return paths


@dataclass
class ImportIndex:
    """Which test files import which modules."""

    files: list[str]                  # every test file of the default run, relative to the checkout
    imports: dict[str, set[str]]      # test file -> module paths it imports (parent packages included)
    cli: set[str]                     # test files that reach the command line
    reaches: dict[str, set[str]] = field(default_factory=dict)   # test file -> modules its imports import, transitively


def index_tests(root: Path = REPO, modules: list[str] | None = None) -> ImportIndex:
    """Parse every test file (``tests/**/test_*.py``, ``tests/**/*_test.py``) under ``root``, the
    mutation tool's own tests aside."""
    tests_root = root / "tests"
    modules = discover_modules(root) if modules is None else modules
    by_name = {module_name(m): m for m in modules}
    found = {*tests_root.rglob("test_*.py"), *tests_root.rglob("*_test.py")}     # pytest's default names
    files = sorted(p.relative_to(root).as_posix() for p in found
                   if "__pycache__" not in p.parts and p.name != "test_mutation_tool.py")
    graph = {m: _resolve(_module_imports(root, m), by_name) for m in modules}
    imports: dict[str, set[str]] = {}
    reaches: dict[str, set[str]] = {}
    cli: set[str] = set()
    for f in files:
        names, reaches_cli = _imports(root / f, tests_root)
        imports[f] = _resolve(names, by_name)
        seen = set(imports[f])
        todo = list(seen)
        while todo:
            for dep in graph.get(todo.pop(), ()):
                if dep not in seen:
                    seen.add(dep)
                    todo.append(dep)
        reaches[f] = seen
        if reaches_cli:
            cli.add(f)
    return ImportIndex(files, imports, cli, reaches)


def select_tests(module: str, index: ImportIndex) -> list[str]:
    """Phase 1's test files for ``module``: its near-miss files (``TARGETS``), the files that
    import it, those that import a module importing it (transitively), then those that reach it
    only through the command line."""
    direct = [f for f in index.files if module in index.imports[f]]
    indirect = [f for f in index.files if f not in direct and f not in index.cli
                and module in index.reaches.get(f, ())]
    via_cli = [f for f in index.files if f in index.cli and f not in direct]
    out: list[str] = []
    for f in [*TARGETS.get(module, []), *direct, *indirect, *via_cli]:
        if f in index.files and f not in out:
            out.append(f)
    return out


def allocate(n: int, sizes: dict[str, int], rng: random.Random) -> dict[str, int]:
    """Split ``n`` mutants over the groups: equal shares (capped by a group's sites, the excess
    shared by the others), the remainder to groups drawn by ``rng``."""
    groups = sorted(g for g, k in sizes.items() if k > 0)
    alloc = dict.fromkeys(groups, 0)
    left = n
    while left > 0:
        open_ = [g for g in groups if alloc[g] < sizes[g]]
        if not open_:
            break
        if left >= len(open_):
            share = left // len(open_)
            for g in open_:
                add = min(share, sizes[g] - alloc[g])
                alloc[g] += add
                left -= add
        else:
            for g in rng.sample(open_, left):
                alloc[g] += 1
            left = 0
    return alloc


def sample(n: int, seed: int, modules: list[str] | None = None, groups: dict[str, str] | None = None) -> list[Mutant]:
    """A seeded sample of ``n`` mutants of ``modules`` (every module by default), stratified by
    group: each group gets an equal share (:func:`allocate`), drawn uniformly from its sites."""
    modules = discover_modules() if modules is None else sorted(modules)
    groups = assign_groups(modules) if groups is None else groups
    rng = random.Random(seed)
    pools: dict[str, list[tuple[str, int]]] = {}
    for mod in modules:
        g = groups[mod]
        pools.setdefault(g, [])
        pools[g] += [(mod, i) for i in range(len(_parsed((REPO / mod).read_text()).sites))]
    alloc = allocate(n, {g: len(p) for g, p in pools.items()}, rng)
    out = []
    for g in sorted(alloc):
        for mod, i in rng.sample(pools[g], alloc[g]):
            m = make_mutant(mod, i)
            m.group = g
            out.append(m)
    return out


def make_mutant(module: str, index: int) -> Mutant:
    """The ``index``-th mutant of ``module``, with its equivalence judgement if one is recorded."""
    src = (REPO / module).read_text()
    parsed = _parsed(src)
    node, kind = parsed.sites[index]
    _, line, kind, before, after = _mutation(src, node, kind, parsed.parents)
    fn = _enclosing(parsed.scopes, line)
    m = Mutant(module, index, line, kind, before, after, function=fn, group=group_of(module) or "")
    text = src.splitlines()[line - 1].strip() if line else ""
    m.equivalent = EQUIVALENT.get((module, fn, text, before, after))
    return m


def _copy_checkout(dest: Path) -> None:
    """The checkout's working tree at ``dest``, as a git checkout of the same commit (a clone,
    its tracked files then overwritten by the working tree's): as in CI's clean clone, the tests
    of a checkout's provenance (commit, constraints.txt) run there, and are skipped outside one."""
    subprocess.run(["git", "clone", "-q", "--no-checkout", str(REPO), str(dest)], capture_output=True, check=True)
    subprocess.run(["git", "reset", "-q"], cwd=dest, capture_output=True, check=True)   # index = HEAD
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        src = REPO / f
        d = dest / f
        d.parent.mkdir(parents=True, exist_ok=True)
        if src.is_symlink():
            os.symlink(os.readlink(src), d)
        elif src.is_file():
            shutil.copy2(src, d)
    for rel in discover_modules(REPO):               # uncommitted new modules of a working tree
        if not (dest / rel).exists():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / rel, dest / rel)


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


def _passes_without_mutant(status: str, code: int | None, failed: str | None) -> bool:
    """Whether the killing test, re-run on the unmutated copy, passes there.

    A test id the mutant itself created (a parametrization over a mutated constant) does not
    exist without the mutant: pytest then ends with "no tests collected" (5) or "not found" (4)
    and no failing test or collection report, which counts as passing, not as a flaky kill.
    """
    if status == "survived":
        return True
    return status == "killed" and code in (4, 5) and failed is None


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


def _run_one(work: Path, env: dict[str, str], m: Mutant, tests: list[str], rest: list[str], timeout: float,
             full_timeout: float | None) -> None:
    """Run one mutant: phase 1 on ``tests`` (its module's test files), then, for a survivor not
    judged equivalent, phase 2 on ``rest``, the default run's other test files (unless
    ``full_timeout`` is None): the two phases together are the whole default run."""
    path = work / m.module
    original = path.read_text()
    mutated = mutate(original, m.index)[0]
    path.write_text(mutated)
    t0 = time.monotonic()
    try:
        if tests:
            m.status, m.returncode, m.killed_by = _pytest(work, env, tests, timeout)
        else:
            m.status, m.returncode, m.killed_by = "survived", None, None
        m.phase = "own" if m.status != "survived" else ""
        if m.status == "survived" and m.equivalent:
            m.status = "equivalent"
        elif m.status == "survived" and full_timeout is not None and rest:
            m.status, m.returncode, m.killed_by = _pytest(work, env, rest, full_timeout)
            m.phase = "full" if m.status != "survived" else ""
        if m.status == "killed" and m.killed_by:
            # a kill is confirmed: the failing test fails again with the mutant and passes
            # without it; otherwise it failed for another reason (a flaky or load-sensitive
            # test) and the mutant is not scored
            limit = timeout if m.phase == "own" else full_timeout or timeout
            again, _, _ = _pytest(work, env, [m.killed_by], limit)
            path.write_text(original)
            clean, clean_code, clean_failed = _pytest(work, env, [m.killed_by], limit)
            if again == "survived" or not _passes_without_mutant(clean, clean_code, clean_failed):
                m.status = "flaky"
    finally:
        path.write_text(original)
    m.seconds = round(time.monotonic() - t0, 1)


def run(mutants: list[Mutant], timeout: float | None, full_timeout: float | None, jobs: int = 1,
        index: ImportIndex | None = None, full: bool = True) -> float | None:
    """Run each mutant: the test files that import its module first (:func:`select_tests`), then
    (if ``full``, and unless the mutant is judged equivalent) the rest of the default test run for
    a survivor. ``jobs`` copies of the checkout run mutants side by side. With ``full`` the default
    run must first pass on the unmutated copy; a time limit left None is then three times that
    run's duration (at least 600 s), else 1800 s. Returns the baseline's seconds (None without
    ``full``)."""
    index = index_tests() if index is None else index
    done = 0
    lock = threading.Lock()
    baseline: float | None = None
    with tempfile.TemporaryDirectory(prefix="gpc-mutation-") as tmp:
        copies: queue.Queue[tuple[Path, dict[str, str]]] = queue.Queue()
        for j in range(max(1, jobs)):
            work = Path(tmp) / f"copy{j}"
            copies.put((work, _prepare(work)))
        if full:
            # the default run must pass on the unmutated copy, or phase 2 would count the
            # copy's own failures as kills
            work, env = copies.get()
            t0 = time.monotonic()
            status, _, failed = _pytest(work, env, [], full_timeout or 3600)
            baseline = time.monotonic() - t0
            copies.put((work, env))
            print(f"[baseline] default test run on the unmutated copy: {status} ({baseline:.0f} s)", flush=True)
            if status != "survived":
                raise SystemExit(f"the default test run fails without any mutant ({failed or status}); aborting")
        default_limit = max(600.0, 3 * baseline) if baseline is not None else 1800.0
        limit = timeout if timeout is not None else default_limit
        full_limit = (full_timeout if full_timeout is not None else default_limit) if full else None

        def task(m: Mutant) -> None:
            nonlocal done
            tests = select_tests(m.module, index)
            work, env = copies.get()
            try:
                rest = [f for f in index.files if f not in tests]
                _run_one(work, env, m, tests, rest, limit, full_limit)
            finally:
                copies.put((work, env))
            with lock:
                done += 1
                where = f" [{m.phase}{': ' + m.killed_by if m.killed_by else ''}]" if m.phase else ""
                print(f"[{done:>3}/{len(mutants)}] {m.status:<10} {m.module}:{m.line} {m.function}() {m.kind}: "
                      f"{m.before!r} -> {m.after!r} ({m.seconds} s){where}", flush=True)

        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            list(pool.map(task, mutants))
    return baseline


def score(mutants: list[Mutant]) -> tuple[int, int]:
    """(killed, scored): a time-out counts as killed; equivalent survivors and mutants whose only
    failing test also fails without them (flaky) are not scored."""
    killed = sum(m.status in ("killed", "timeout") for m in mutants)
    return killed, sum(m.status not in ("equivalent", "flaky") for m in mutants)


def _spread(values: list[float]) -> dict[str, float | None]:
    """Mean, min, max and sample standard deviation (None for fewer than two values)."""
    if not values:
        return {"mean": None, "min": None, "max": None, "std": None}
    return {"mean": statistics.fmean(values), "min": min(values), "max": max(values),
            "std": statistics.stdev(values) if len(values) >= 2 else None}


def aggregate(results: list[tuple[int | None, list[Mutant]]]) -> dict[str, Any]:
    """The summary of several seeds' results, ``[(seed, mutants), ...]``: per seed its score and
    each group's killed / scored; the mean over the seeds of their scores and its spread; per
    group the mean over the seeds in which it had scored mutants, and its pooled counts. The
    best seed is never singled out."""
    groups = sorted({m.group for _, ms in results for m in ms})
    per_seed: list[dict[str, Any]] = []
    for seed, ms in results:
        k, sc = score(ms)
        per_group = {}
        for g in groups:
            gk, gs = score([m for m in ms if m.group == g])
            per_group[g] = {"killed": gk, "scored": gs}
        per_seed.append({"seed": seed, "n": len(ms), "killed": k, "scored": sc, "score": k / sc if sc else None,
                         "equivalent": sum(m.status == "equivalent" for m in ms),
                         "flaky": sum(m.status == "flaky" for m in ms), "groups": per_group})
    scores = [p["score"] for p in per_seed if p["score"] is not None]
    by_group = {}
    for g in groups:
        cells = [p["groups"][g] for p in per_seed]
        ratios = [c["killed"] / c["scored"] for c in cells if c["scored"]]
        by_group[g] = {**_spread(ratios), "killed": sum(c["killed"] for c in cells),
                       "scored": sum(c["scored"] for c in cells)}
    return {"per_seed": per_seed, **_spread(scores), "groups": by_group}


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.0f} %"


def markdown(summary: dict[str, Any], meta: dict[str, Any]) -> str:
    """The Markdown table of :func:`aggregate`'s summary: a row per group, a column per seed
    (killed / non-equivalent), the mean over the seeds and its min-max; the header gives the
    commit, the date, the seeds and n per seed."""
    per_seed: list[dict[str, Any]] = summary["per_seed"]
    groups: dict[str, dict[str, Any]] = summary["groups"]
    seeds = [str(p["seed"]) for p in per_seed]
    std = summary["std"]
    lines = [
        f"Mutation score of the default test run: commit `{meta['commit']}`, {meta['date']}, seeds "
        f"{', '.join(seeds)}, {meta['n']} mutants per seed, against {meta['against']}.",
        "",
        "| group | " + " | ".join(f"seed {s}" for s in seeds) + " | mean over seeds | min-max |",
        "|---|" + "---|" * len(seeds) + "---|---|",
    ]
    for g, row in groups.items():
        cells = [f"{p['groups'][g]['killed']} / {p['groups'][g]['scored']}" for p in per_seed]
        span = "n/a" if row["min"] is None else f"{_pct(row['min'])} - {_pct(row['max'])}"
        lines.append(f"| {g} | " + " | ".join(cells) + f" | {_pct(row['mean'])} | {span} |")
    cells = [f"{p['killed']} / {p['scored']} ({_pct(p['score'])})" for p in per_seed]
    span = "n/a" if summary["min"] is None else f"{_pct(summary['min'])} - {_pct(summary['max'])}"
    lines.append("| **all** | " + " | ".join(cells) + f" | **{_pct(summary['mean'])}** | {span} |")
    lines += ["", f"Mean over {len(seeds)} seeds: {_pct(summary['mean'])}"
              + ("" if std is None else f", standard deviation {100 * std:.1f} points")
              + f" (spread {span}); equivalent mutants and flaky kills are left out of each denominator."]
    return "\n".join(lines) + "\n"


def commit_id(root: Path = REPO) -> str:
    """``git rev-parse HEAD`` of ``root``, with ``+dirty`` when the working tree has changes."""
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                          check=False).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True, text=True,
                           check=False).stdout.strip()
    return head + ("+dirty" if dirty else "")


def fresh_seeds(k: int) -> list[int]:
    """``k`` distinct seeds no one chose (``secrets``)."""
    out: list[int] = []
    while len(out) < k:
        s = secrets.randbelow(10**6)
        if s not in out:
            out.append(s)
    return out


def _seed_list(text: str) -> list[int]:
    try:
        seeds = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seed-list {text!r}: expected integers separated by commas") from None
    if not seeds or len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"--seed-list {text!r}: expected distinct integers separated by commas")
    return seeds


def main(argv: list[str] | None = None) -> int:
    # started from a non-interactive shell's background job, this process has SIGINT ignored, and
    # its test runs would inherit that (a test of interrupt handling would then fail for no mutant):
    # a Python handler is reset to the default in every child started from here
    import signal

    signal.signal(signal.SIGINT, signal.default_int_handler)
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--n", type=int, default=24, help="mutants sampled per seed (default 24)")
    ap.add_argument("--seeds", type=int, default=3, help="fresh seeds drawn (default 3)")
    ap.add_argument("--seed-list", type=_seed_list, default=None, metavar="A,B,C",
                    help="these seeds instead of fresh ones")
    ap.add_argument("--only", action="append", default=[], metavar="MODULE:INDEX",
                    help="run these mutants instead of a sample (repeatable), e.g. gpc_verify/run/simulate.py:100")
    ap.add_argument("--module", action="append", default=[], metavar="PATH",
                    help="sample from these modules only (repeatable)")
    ap.add_argument("--group", action="append", default=[], choices=[*GROUPS, DECIDERS],
                    help="sample from these groups only (repeatable)")
    ap.add_argument("--own-only", action="store_true",
                    help="run each mutant against its module's test files only (a lower bound on the score)")
    ap.add_argument("--timeout", type=float, default=None,
                    help="seconds per run of a module's test files (default: 3 x the baseline run, at least 600)")
    ap.add_argument("--full-timeout", type=float, default=None,
                    help="seconds per default test run (default: 3 x the baseline run, at least 600)")
    ap.add_argument("--jobs", type=int, default=1, help="mutants run side by side, each in its own copy (default 1)")
    ap.add_argument("--json", type=Path, default=REPO / "bench_out" / "mutation.json")
    ap.add_argument("--markdown", type=Path, default=None, metavar="FILE", help="also write the table here")
    args = ap.parse_args(argv)
    modules = discover_modules()
    try:
        groups = assign_groups(modules)
    except ValueError as exc:
        print(f"mutation: {exc}", file=sys.stderr)
        return 2
    for mod in args.module:
        if mod not in groups:
            ap.error(f"--module {mod!r}: not a module of the package or the deciders")
    if args.n < 1 or args.seeds < 1 or args.jobs < 1:
        ap.error("--n, --seeds and --jobs must be at least 1")
    pool = sorted(set(args.module) | {m for m, g in groups.items() if g in args.group}) or modules
    seeds: list[int | None]
    if args.only:
        mutants = []
        for spec in args.only:
            mod, _, idx = spec.rpartition(":")
            if mod not in groups or not idx.isdigit():
                ap.error(f"--only {spec!r}: expected MODULE:INDEX with MODULE a module path, e.g. {modules[0]}:0")
            if int(idx) >= len(_parsed((REPO / mod).read_text()).sites):
                ap.error(f"--only {spec!r}: {mod} has fewer sites")
            mutants.append(make_mutant(mod, int(idx)))
        seeds = [None]
        samples: dict[int | None, list[Mutant]] = {None: mutants}
    else:
        seeds = list(args.seed_list or fresh_seeds(args.seeds))
        samples = {s: sample(args.n, s or 0, pool, groups) for s in seeds}
    # a mutant drawn by two seeds runs once
    unique: dict[tuple[str, int], Mutant] = {}
    for ms in samples.values():
        for m in ms:
            unique.setdefault((m.module, m.index), m)
    print(f"seeds {', '.join(map(str, seeds))}: {sum(map(len, samples.values()))} mutants "
          f"({len(unique)} distinct) over {len(pool)} modules", flush=True)
    run(list(unique.values()), args.timeout, args.full_timeout, args.jobs, full=not args.own_only)
    results = [(s, [replace(unique[(m.module, m.index)], group=m.group) for m in samples[s]]) for s in seeds]
    summary = aggregate(results)
    against = "the modules' own test files only" if args.own_only else "the default test run"
    meta: dict[str, Any] = {"commit": commit_id(), "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "seeds": seeds, "n": args.n if not args.only else len(args.only), "against": against}
    table = markdown(summary, meta)
    print()
    print(table)
    ran = list(unique.values())
    for m in ran:
        if m.status == "flaky":
            print(f"  not scored (flaky): {m.killed_by} did not fail reproducibly with {m.module}:{m.line} alone")
    for m in ran:
        if m.equivalent and m.status in ("killed", "timeout"):
            print(f"  judged equivalent but killed (the judgement is wrong): {m.module}:{m.line} {m.function}()")
    survivors = [m for m in ran if m.status == "survived"]
    if survivors:
        print("survivors (gaps in the tests, or equivalent mutants still to be judged):")
        for m in survivors:
            print(f"  {m.module}:{m.line} [{m.index}] {m.function}() {m.kind}: {m.before!r} -> {m.after!r}")
    equivalent = [m for m in ran if m.status == "equivalent"]
    if equivalent:
        print("judged equivalent:")
        for m in equivalent:
            print(f"  {m.module}:{m.line} {m.function}() {m.before!r} -> {m.after!r}: {m.equivalent}")
    out = {**meta, "summary": summary,
           "samples": [{"seed": s, "mutants": [asdict(m) for m in ms]} for s, ms in results]}
    _write_whole(args.json, json.dumps(out, indent=1))
    if args.markdown:
        _write_whole(args.markdown, table)
    return 0


def _write_whole(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (a temporary file renamed into place)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
