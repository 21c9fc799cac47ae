"""``gpc-verify design SPEC --export FILE``: the designed gains of protocol (2) for other tools.

The file holds ``K_u`` (p x d), ``K_w`` (d x d), ``R`` (the design's R of Theorem 1, P of Theorem 2,
Rt^-1 / Pt^-1 of the corollaries, the audit's certificate for given gains), ``gamma``, ``epsilon``
and ``mu`` (when the design has them) and ``method``, under these names (valid MATLAB identifiers).
The format follows the suffix: ``.mat`` (:func:`scipy.io.savemat`, MATLAB 5 format), ``.npz``
(:func:`numpy.savez`) or ``.json``. The file is written whole or not at all (a temporary file in the
same directory, renamed), and never over an existing file.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from gpc_verify.core.errors import SpecError

FORMATS = (".mat", ".npz", ".json")
FIELDS = ("K_u", "K_w", "R", "gamma", "epsilon", "mu")

__all__ = ["FIELDS", "FORMATS", "check_export_path", "export_design", "export_values"]


def check_export_path(path: Path, option: str = "--export") -> None:
    """Refuse an unknown suffix, an existing file or a directory (the message names ``option``)."""
    if path.suffix.lower() not in FORMATS:
        raise SpecError(option, f"{path.name}: the file name must end in {', '.join(FORMATS)}")
    if path.is_dir():
        raise SpecError(option, f"{path} is a directory; give a file name")
    if path.exists():
        raise SpecError(option, f"{path} exists; choose a new file name (nothing is overwritten)")
    if not path.parent.is_dir():
        raise SpecError(option, f"{path.parent} is not a directory")


def export_values(design: Any) -> dict[str, Any]:
    """The exported values: ``method`` and the fields of :data:`FIELDS` the design has (float
    matrices; ``None`` values are left out)."""
    out: dict[str, Any] = {"method": design.method}
    for name in FIELDS:
        v = getattr(design, name, None)
        if v is None:
            continue
        out[name] = float(v) if np.ndim(v) == 0 else np.asarray(v, dtype=float)
    return out


def export_design(design: Any, path: Path) -> Path:
    """Write the design's gains to ``path`` (a new ``.mat``, ``.npz`` or ``.json`` file).

    Raises
    ------
    SpecError
        ``--export``: unknown suffix, the file exists, or its directory does not.
    """
    path = Path(path)
    check_export_path(path)
    values = export_values(design)
    suffix = path.suffix.lower()
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=suffix, dir=path.parent)
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as fh:
            if suffix == ".mat":
                from scipy.io import savemat

                savemat(fh, values, do_compression=False, oned_as="row")
            elif suffix == ".npz":
                np.savez(fh, **values)
            else:
                data = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in values.items()}
                fh.write((json.dumps(data, indent=1, allow_nan=False) + "\n").encode("utf-8"))
        if path.exists():  # appeared meanwhile: still never overwrite
            raise SpecError("--export", f"{path} exists; choose a new file name (nothing is overwritten)")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
