"""A decider plugin installed in a temporary folder, the way ``pip install`` of a plugin leaves it.

The claim registry imports deciders only from ``gpc_verify.proofs`` or from the modules that
installed distributions declare as entry points of group ``gpc_verify.papers``
(:data:`gpc_verify.claims.registry.PLUGIN_GROUP`). The recipe tests put their toy modules on
``sys.path`` with such a distribution's metadata beside them.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from gpc_verify.claims.registry import PLUGIN_GROUP


def install_plugin(where: Path, dist: str, entry_points: dict[str, str], files: dict[str, str]) -> None:
    """Write ``files`` (relative path -> source, dedented) under ``where`` and a ``DIST-0.1.dist-info``
    declaring ``entry_points`` (name -> module) in group ``gpc_verify.papers``."""
    for rel, text in files.items():
        path = where / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    meta = where / f"{dist.replace('-', '_')}-0.1.dist-info"
    meta.mkdir()
    (meta / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (meta / "entry_points.txt").write_text(f"[{PLUGIN_GROUP}]\n"
                                           + "".join(f"{k} = {v}\n" for k, v in entry_points.items()))
