"""The folder tree is the architecture: imports point down the layers only, no import circle, no
module too long to read.

Layers, low to high (docs/ARCHITECTURE.md): ``core < claims < inputs < design < exact < run < search <
proofs < report < cli``; ``gpc_verify.proofs`` is the repository's top-level ``proofs/`` folder. A
module may import modules of its own layer and of lower layers only. Every import counts: at module
level, inside functions, and under ``if TYPE_CHECKING:``. ``gpc_verify/__init__.py`` (lazy
re-exports of the documented API) and ``gpc_verify/__main__.py`` are exempt.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LAYERS = ("core", "claims", "inputs", "design", "exact", "run", "search", "proofs", "report", "cli")
EXEMPT = {"gpc_verify", "gpc_verify.__main__"}
MAX_LINES = 700


@dataclass(frozen=True)
class Import:
    """One import of a module: the line, the statement's text and the package module imported."""

    line: int
    text: str
    target: str


def module_files(root: Path) -> dict[str, Path]:
    """Dotted name -> file of every module of the package (``gpc_verify/``) and of ``proofs/``."""
    out: dict[str, Path] = {}
    for base, prefix in ((root / "gpc_verify", ("gpc_verify",)), (root / "proofs", ("gpc_verify", "proofs"))):
        for f in sorted(base.rglob("*.py")):
            if "__pycache__" in f.parts or f.is_symlink():
                continue
            parts = list(prefix) + list(f.relative_to(base).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = f
    return out


def _resolve(module: str, is_package: bool, level: int, name: str | None) -> str:
    base = module.split(".") if is_package else module.split(".")[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def imports_of(module: str, path: Path, known: set[str]) -> list[Import]:
    """Every import of the package's modules in one file (function-level and TYPE_CHECKING ones too).

    ``from P import X`` counts as an import of ``P.X`` when that is a module, else of ``P``.
    """
    src = path.read_text(encoding="utf-8")
    tree = ast.parse(src, filename=str(path))
    is_package = path.name == "__init__.py"
    out: list[Import] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "gpc_verify" or a.name.startswith("gpc_verify."):
                    out.append(Import(node.lineno, ast.get_source_segment(src, node) or a.name, a.name))
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, is_package, node.level, node.module) if node.level else (node.module or "")
            if not (base == "gpc_verify" or base.startswith("gpc_verify.")):
                continue
            text = ast.get_source_segment(src, node) or base
            for a in node.names:
                sub = f"{base}.{a.name}"
                out.append(Import(node.lineno, text, sub if sub in known else base))
    return out


def import_graph(root: Path) -> dict[str, list[Import]]:
    files = module_files(root)
    known = set(files)
    return {m: imports_of(m, f, known) for m, f in files.items()}


def layer_of(module: str) -> str | None:
    parts = module.split(".")
    if len(parts) >= 2 and parts[1] in LAYERS:
        return parts[1]
    return None


def layer_violations(graph: dict[str, list[Import]]) -> list[str]:
    """``module:line: import`` of every import that points up the layers (or out of them)."""
    bad: list[str] = []
    for module, imports in sorted(graph.items()):
        if module in EXEMPT:
            continue
        own = layer_of(module)
        if own is None:
            bad.append(f"{module}: a module outside the layers {LAYERS}")
            continue
        for imp in imports:
            if imp.target == "gpc_verify":
                continue  # the package root: ``__version__`` and the lazy re-exports
            layer = layer_of(imp.target)
            if layer is None or LAYERS.index(layer) > LAYERS.index(own):
                bad.append(f"{module}:{imp.line}: {imp.text.splitlines()[0]}  ({own} imports {layer or imp.target})")
    return bad


def cycles(graph: dict[str, list[Import]]) -> list[list[str]]:
    """The import circles among the modules (strongly connected components of more than one module,
    or a module importing itself), by Tarjan's algorithm."""
    edges = {m: sorted({i.target for i in imps if i.target in graph and i.target not in EXEMPT})
             for m, imps in graph.items() if m not in EXEMPT}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = 0

    def visit(v: str) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, []):
            if w not in edges:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges.get(v, []):
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return sorted(out)


def too_long(root: Path) -> set[str]:
    return {f.relative_to(root).as_posix() for f in module_files(root).values()
            if len(f.read_text(encoding="utf-8").splitlines()) > MAX_LINES}


# --------------------------------------------------------------------------------------------
# the rules on the repository
# --------------------------------------------------------------------------------------------


def test_imports_point_down_the_layers_only() -> None:
    graph = import_graph(REPO)
    assert len(graph) > 60 and "gpc_verify.proofs.xi.theorem1" in graph  # the walk found the package and proofs/
    assert layer_violations(graph) == []


def test_no_import_circle() -> None:
    assert cycles(import_graph(REPO)) == []


def test_no_module_is_too_long() -> None:
    assert too_long(REPO) == set()


# --------------------------------------------------------------------------------------------
# the checkers see planted violations
# --------------------------------------------------------------------------------------------


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    return tmp_path


@pytest.fixture()
def planted(tmp_path: Path) -> Path:
    return _tree(tmp_path, {
        "gpc_verify/__init__.py": "",
        "gpc_verify/core/__init__.py": "",
        "gpc_verify/core/verdict.py": "def f():\n    from gpc_verify.report import findings\n    return findings\n",
        "gpc_verify/core/errors.py": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                                      "    from .verdict import f\n"),
        "gpc_verify/report/__init__.py": "",
        "gpc_verify/report/findings.py": "from gpc_verify.core import verdict\nfrom . import referee\n",
        "gpc_verify/report/referee.py": "import gpc_verify.report.findings\n",
        "gpc_verify/run/__init__.py": "",
        "gpc_verify/run/simulate.py": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                                       "    from gpc_verify.search.falsify import Y\n"),
        "gpc_verify/search/__init__.py": "",
        "gpc_verify/search/falsify.py": "from gpc_verify.proofs.xi import theorem1\n",
        "proofs/__init__.py": "",
        "proofs/xi/__init__.py": "",
        "proofs/xi/theorem1.py": "from ..xi import _kron\n",
        "proofs/xi/_kron.py": "def g():\n    from gpc_verify.core import errors\n",
    })


def test_the_layer_check_names_each_upward_import(planted: Path) -> None:
    bad = layer_violations(import_graph(planted))
    assert bad == [
        "gpc_verify.core.verdict:2: from gpc_verify.report import findings  (core imports report)",
        "gpc_verify.run.simulate:3: from gpc_verify.search.falsify import Y  (run imports search)",
        "gpc_verify.search.falsify:1: from gpc_verify.proofs.xi import theorem1  (search imports proofs)",
    ]


def test_the_circle_check_finds_circles_through_function_level_imports(planted: Path) -> None:
    assert cycles(import_graph(planted)) == [
        ["gpc_verify.core.verdict", "gpc_verify.report.findings", "gpc_verify.report.referee"],
    ]
    (planted / "gpc_verify/report/referee.py").write_text("x = 1\n", encoding="utf-8")
    (planted / "gpc_verify/core/verdict.py").write_text("y = 1\n", encoding="utf-8")
    assert cycles(import_graph(planted)) == []


def test_the_length_check_counts_lines(planted: Path) -> None:
    assert too_long(planted) == set()
    (planted / "proofs/xi/_kron.py").write_text("x = 1\n" * (MAX_LINES + 1), encoding="utf-8")
    assert too_long(planted) == {"proofs/xi/_kron.py"}
