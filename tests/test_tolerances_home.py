"""Every tunable tolerance has one home, :mod:`gpc_verify.core.tolerances`.

A module-level constant named like a tolerance (``*_TOL``, ``*_RTOL``, ``*_ATOL``, ``*TOLERANCE``,
``*THRESHOLD``, ``*PRECISION``) anywhere else in the package or in ``proofs/`` is a second home: the
modules import their tolerances from ``core/tolerances.py`` instead.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from gpc_verify.core import tolerances

REPO = Path(__file__).resolve().parents[1]
NAME = re.compile(r"(^|_)(TOL|RTOL|ATOL|TOLERANCE|THRESHOLD|PRECISION)$")
# the falsifier's margins are moved with the falsifier's own split
NOT_YET = {"gpc_verify/search/falsify.py"}


def _module_constants(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = []
    for node in tree.body:
        targets = (node.targets if isinstance(node, ast.Assign)
                   else [node.target] if isinstance(node, ast.AnnAssign) else [])
        names += [t.id for t in targets if isinstance(t, ast.Name)]
    return names


def test_no_tolerance_is_defined_outside_core_tolerances() -> None:
    stray = []
    for path in sorted([*(REPO / "gpc_verify").rglob("*.py"), *(REPO / "proofs").rglob("*.py")]):
        rel = path.relative_to(REPO).as_posix()
        if rel == "gpc_verify/core/tolerances.py" or rel in NOT_YET:
            continue
        stray += [f"{rel}: {n}" for n in _module_constants(path) if NAME.search(n.lstrip("_"))]
    assert not stray, "tolerances defined outside gpc_verify/core/tolerances.py: " + ", ".join(stray)


def test_every_tolerance_is_documented() -> None:
    tree = ast.parse(Path(tolerances.__file__).read_text(encoding="utf-8"))
    body = tree.body
    undocumented = [node.targets[0].id for i, node in enumerate(body)
                    if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name)
                    and not (i + 1 < len(body) and isinstance(body[i + 1], ast.Expr)
                             and isinstance(body[i + 1].value, ast.Constant)
                             and isinstance(body[i + 1].value.value, str))]
    assert not undocumented, f"tolerances without a docstring: {undocumented}"
