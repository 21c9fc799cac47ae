"""A small seeded mutation sampler: do the tests kill planted bugs?

Each mutant changes one operator or constant in one core module (a comparison ``<`` -> ``<=``,
``+`` -> ``-``, ``and`` -> ``or``, a dropped ``not``, ``True`` -> ``False``, a numeric
constant scaled). A seeded sample of the possible mutants is run, one at a time, against the
module's own test files in a temporary copy of the checkout; a mutant is *killed* when a
test fails (or the run exceeds the time limit). The score is killed / run. Survivors are
listed with their location so they can be judged: some are equivalent (no test can kill
them), the others are gaps in the tests.

Usage::

    python tools/mutation.py [--n 40] [--seed 14] [--timeout 300] [--json bench_out/mutation.json]
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

TARGETS: dict[str, list[str]] = {
    "gpc_verify/design.py": ["tests/test_design.py", "tests/test_hardening.py"],
    "gpc_verify/simulate.py": ["tests/test_simulate.py"],
    "gpc_verify/certificates.py": ["tests/test_certificates.py", "tests/test_hardening.py",
                                   "tests/test_counterexamples_exact.py"],
    "gpc_verify/model.py": ["tests/test_spec.py"],
    "gpc_verify/spec.py": ["tests/test_spec.py"],
    "gpc_verify/lipschitz.py": ["tests/test_spec.py"],
    "gpc_verify/limits.py": ["tests/test_cli.py"],
    "gpc_verify/falsify.py": ["tests/test_falsify.py", "tests/test_hardening.py"],
}
"""Module -> the test files run against its mutants (its own tests and the near-miss tests)."""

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
    status: str = ""    # killed | survived | timeout
    seconds: float = 0.0
    returncode: int | None = None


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


def mutate(source: str, index: int) -> tuple[str, int, str, str, str]:
    """Apply the ``index``-th mutation; return (new source, line, kind, before, after)."""
    tree = ast.parse(source)
    node, kind = sites(tree)[index]
    before = ast.unparse(node)[:80]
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
    if kind == "not":
        tree = ast.parse(source)
        target = sites(tree)[index][0]
        for parent in ast.walk(tree):
            for field, value in ast.iter_fields(parent):
                if value is target:
                    setattr(parent, field, target.operand)  # type: ignore[attr-defined]
                elif isinstance(value, list) and any(v is target for v in value):
                    setattr(parent, field, [target.operand if v is target else v for v in value])  # type: ignore[attr-defined]
        after = ast.unparse(target.operand)[:80]  # type: ignore[attr-defined]
    else:
        after = ast.unparse(node)[:80]
    ast.fix_missing_locations(tree)
    return ast.unparse(tree), getattr(node, "lineno", 0), kind, before, after


def sample(n: int, seed: int) -> list[Mutant]:
    """A seeded sample of ``n`` mutants, spread over the target modules in proportion to their sites."""
    rng = random.Random(seed)
    pool: list[tuple[str, int]] = []
    for mod in TARGETS:
        src = (REPO / mod).read_text()
        pool += [(mod, i) for i in range(len(sites(ast.parse(src))))]
    chosen = rng.sample(pool, min(n, len(pool)))
    out = []
    for mod, i in chosen:
        src = (REPO / mod).read_text()
        _, line, kind, before, after = mutate(src, i)
        out.append(Mutant(mod, i, line, kind, before, after))
    return out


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


def run(mutants: list[Mutant], timeout: float) -> None:
    with tempfile.TemporaryDirectory(prefix="gpc-mutation-") as tmp:
        work = Path(tmp)
        _copy_checkout(work)
        env = {**os.environ, "PYTHONPATH": str(work), "OPENBLAS_NUM_THREADS": "1",
               "PYTHONDONTWRITEBYTECODE": "1"}
        probe = subprocess.run([sys.executable, "-c", "import gpc_verify; print(gpc_verify.__file__)"], cwd=work,
                               env=env, capture_output=True, text=True, check=True).stdout.strip()
        if not probe.startswith(str(work)):
            raise SystemExit(f"the copy is not the imported package ({probe}); aborting")
        for k, m in enumerate(mutants, 1):
            path = work / m.module
            original = path.read_text()
            path.write_text(mutate(original, m.index)[0])
            t0 = time.monotonic()
            try:
                r = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                                    *TARGETS[m.module]], cwd=work, env=env, capture_output=True, text=True,
                                   timeout=timeout, check=False)
                # any failing run kills the mutant: failing tests (1), a collection error (2), a
                # crash of the run (3, 4) caused by the mutated module
                m.status = "survived" if r.returncode == 0 else "killed"
                m.returncode = r.returncode
            except subprocess.TimeoutExpired:
                m.status = "timeout"
            m.seconds = round(time.monotonic() - t0, 1)
            path.write_text(original)
            print(f"[{k:>3}/{len(mutants)}] {m.status:<8} {m.module}:{m.line} {m.kind}: {m.before!r} -> {m.after!r}"
                  f" ({m.seconds} s)", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40, help="mutants sampled (default 40)")
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--timeout", type=float, default=300, help="seconds per mutant run (a time-out counts as killed)")
    ap.add_argument("--json", type=Path, default=REPO / "bench_out" / "mutation.json")
    args = ap.parse_args()
    mutants = sample(args.n, args.seed)
    run(mutants, args.timeout)
    killed = sum(m.status in ("killed", "timeout") for m in mutants)
    scored = len(mutants)
    score = killed / scored if scored else float("nan")
    print(f"\nmutation score: {killed}/{scored} killed = {100 * score:.0f} % (seed {args.seed}; equivalent "
          "mutants are not removed: judge the survivors below)")
    survivors = [m for m in mutants if m.status == "survived"]
    if survivors:
        print("survivors (equivalent, or a gap in the tests):")
        for m in survivors:
            print(f"  {m.module}:{m.line} {m.kind}: {m.before!r} -> {m.after!r}")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"seed": args.seed, "n": len(mutants), "killed": killed, "scored": scored,
                                     "score": score, "mutants": [asdict(m) for m in mutants]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
