"""The shape of a JSON output, stable across machines: what a report's reader and a machine rely on.

A JSON output (report.json, a design, a simulation) is a contract with whoever reads it: its keys,
its texts and its logical flags must not change unless the change is meant. :func:`tree` reduces a
JSON value to what is the same on every machine and every run:

- every key path (a list of objects with an ``id`` is indexed by the id, any other list by
  position; a list of numbers is one leaf ``[numbers]``, its length left out, since an adaptive
  integrator records more or fewer samples on another CPU);
- every text, with its numbers replaced by ``#`` (the digits of a computed value differ in the last
  places between BLAS kernels; the numbers themselves are pinned with tolerances elsewhere) and
  absolute paths by ``<path>`` (temporary directories differ);
- the note of a check that passes within its tolerance only (round-off on either side of a
  tight bound) left out;
- every boolean and null as its value, the counts ``cases`` and ``failures`` too; every other
  number as ``int`` or ``float`` (its type, not its value); a figure drawn by matplotlib as
  ``<matplotlib svg>`` (its drawing is pinned by the figures' own tests; its digits and clip-path
  ids vary).

A stored shape (``tests/fixtures/*.shape.json``) is compared with :func:`compare`; when an output
is changed on purpose, ``GPC_UPDATE_SHAPES=1 pytest tests/test_output_shapes.py`` rewrites the
stored shapes (review the diff before committing it).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from pathlib import Path
from typing import Any

UPDATE_ENV = "GPC_UPDATE_SHAPES"

_NUMBER = re.compile(r"(?<![A-Za-z0-9_.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![A-Za-z0-9_])")
"""A number standing alone in a text (not part of a name such as ``T1`` or ``x_2``)."""
_PATH = re.compile(r"(?<![\w.])(?:/[\w.+-]+){2,}/?")
"""An absolute path of at least two components."""


_ROUNDOFF_NOTE = re.compile(r"(?:; )?passes within tolerance only: the inequality itself fails by \S+, within the "
                            r"tolerance \S+ \(an exact check of this value would fail\)")
"""The note of a check whose value is above its bound by less than its tolerance: for a Riccati
equation's solution the value is round-off on either side of 0, so whether the note is there
differs between CPUs (the evidence key :data:`ROUNDOFF_KEYS` with it)."""
ROUNDOFF_KEYS = frozenset({"within tolerance only"})


_TRUNCATED = re.compile(r"… \(\d+ more characters\)$")
"""The end of a text the report cut at a fixed number of characters."""


_DATE = re.compile(r"\d{4}-\d\d-\d\d[T ]\d\d:\d\d(?::\d\d(?:\.\d+)?)?(?:[+-]\d\d:\d\d|Z)?")
"""A date and time (ISO 8601), the moment of a run."""


_STATUS = r"(?:optimal|infeasible|unbounded|solved|solver_error|user_limit)(?:_inaccurate)?(?: x #)?"
_STATUSES = re.compile(rf"\({_STATUS}(?:, {_STATUS})*;")
"""The solvers' statuses with their counts at the head of a provenance line ("(solved x #, infeasible x #;
scipy ..."). Whether Clarabel ends an infeasible instance near the feasibility boundary as
``infeasible`` or ``infeasible_inaccurate`` differs between BLAS kernels for the same code (and the
verdicts do not: an instance found infeasible either way is not designed), so the statuses are
kept as ``<solver statuses>``; a ``status`` under a key of :data:`SOLVER_PARENTS` is kept so in JSON."""
SOLVER_PARENTS = frozenset({"solver", "solvers"})


def mask(text: str) -> str:
    """``text`` with dates as ``<date>``, absolute paths as ``<path>``, stand-alone numbers as ``#`` and the
    round-off-dependent "within tolerance only" note left out. A text cut at a fixed length
    (``… (N more characters)``) is kept up to its first number only: where the cut falls depends
    on how many digits the numbers before it print with."""
    cut = _TRUNCATED.search(text)
    if cut:
        first = _NUMBER.search(text, 0, cut.start())
        text = text[:first.start() if first else cut.start()] + "… (cut)"
    masked = _NUMBER.sub("#", _PATH.sub("<path>", _DATE.sub("<date>", _ROUNDOFF_NOTE.sub("", text))))
    return _STATUSES.sub("(<solver statuses>;", masked)


_BOX = re.compile(r"[\u2500-\u257f]")
"""Box-drawing characters (the console's table borders)."""


def words(text: str, per_line: int = 40) -> dict[str, Any]:
    """The shape of a console text: its words in reading order, masked, ``per_line`` to an entry.
    Table borders and line breaks are left out: where a table cell wraps depends on how many
    digits a number prints with, which differs in the last places between CPUs; the words and
    their order do not."""
    ws = [w for w in mask(_BOX.sub(" ", text)).split() if w]
    return tree({"words": [" ".join(ws[i:i + per_line]) for i in range(0, len(ws), per_line)]})


def _key(k: str) -> str:
    return "#" if _NUMBER.fullmatch(k) else mask(k)


LONG = 1000
"""Texts longer than this (drawn SVG proof graphs) are stored as a digest of their masked text."""


def _leaf(value: str) -> str:
    if value.startswith("<svg") and "Matplotlib" in value:
        return "<matplotlib svg>"
    text = mask(value)
    if len(text) > LONG:
        return f"sha256:{hashlib.sha256(text.encode()).hexdigest()[:16]} ({len(text)} chars masked)"
    return text


def _list_keys(value: list[Any]) -> list[str]:
    """The keys of a list's entries: ``[id]`` when every entry is an object with its own text
    ``id`` (obligations, findings: a new entry elsewhere in the list does not rename the others),
    ``[position]`` otherwise."""
    ids = [v.get("id") for v in value if isinstance(v, dict)]
    by_id = len(ids) == len(value) and all(isinstance(i, str) for i in ids) and len(set(ids)) == len(ids)
    return [f"[{ids[i] if by_id else i}]" for i in range(len(value))]


COUNTS = frozenset({"cases", "failures"})
"""Integer keys kept as their value: how many cases an obligation decided and how many failed are
fixed by the profile and the seed, the same on every machine."""


def tree(value: Any, path: str = "$", skip: frozenset[str] = frozenset()) -> Any:
    """The machine-independent shape of a JSON value as a tree (see the module): objects keep
    their keys, a list becomes an object keyed ``[id]`` or ``[position]``, leaves are masked.

    ``skip`` names key paths (as :func:`flatten` spells them) left out with everything below
    them (a run's provenance, dates).
    """
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            key = _key(str(k))
            if f"{path}.{key}" not in skip and key not in ROUNDOFF_KEYS:
                parent = path.rsplit(".", 1)[-1].split("[")[0]      # the key this object sits under
                if key == "status" and parent in SOLVER_PARENTS and isinstance(v, str):
                    out[key] = "<solver statuses>"
                elif key in COUNTS and isinstance(v, int) and not isinstance(v, bool):
                    out[key] = v
                else:
                    out[key] = tree(v, f"{path}.{key}", skip)
        return out
    if isinstance(value, list):
        if value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return "[numbers]"
        return {k: tree(v, f"{path}{k}", skip) for k, v in zip(_list_keys(value), value)
                if f"{path}{k}" not in skip} if value else "[]"
    if isinstance(value, str):
        return _leaf(value)
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, (int, float)):
        return type(value).__name__
    raise TypeError(f"{path}: not a JSON value ({type(value).__name__})")


def flatten(shape_tree: Any, path: str = "$") -> dict[str, Any]:
    """Key path -> leaf of a shape tree (list entries are the ``[...]`` keys :func:`tree` wrote)."""
    if not isinstance(shape_tree, dict):
        return {path: shape_tree}
    out: dict[str, Any] = {}
    for k, v in shape_tree.items():
        out.update(flatten(v, f"{path}{k}" if k.startswith("[") else f"{path}.{k}"))
    return out


def _stored(current: Any, stored_path: Path, indent: int) -> Any:
    """The value stored at ``stored_path``; with ``GPC_UPDATE_SHAPES=1`` ``current`` is stored
    there instead and ``None`` returned."""
    if os.environ.get(UPDATE_ENV) == "1":
        stored_path.write_text(json.dumps(current, indent=indent, sort_keys=True, ensure_ascii=False) + "\n",
                               encoding="utf-8")
        return None
    return json.loads(stored_path.read_text(encoding="utf-8"))


def _clip(diffs: list[str], limit: int) -> list[str]:
    """At most ``limit`` of ``diffs``, then a count of the rest."""
    return diffs[:limit] + [f"... and {len(diffs) - limit} more"] if len(diffs) > limit else diffs


def compare(current: Any, stored_path: Path, limit: int = 25) -> list[str]:
    """Differences between the shape tree ``current`` and the one stored at ``stored_path`` (at
    most ``limit`` lines, then a count); rewrites the stored shape instead when
    ``GPC_UPDATE_SHAPES=1``."""
    tree_ = _stored(current, stored_path, indent=1)
    if tree_ is None:
        return []
    stored, now = flatten(tree_), flatten(current)
    diffs = [f"missing {p}: {stored[p]!r}" for p in sorted(set(stored) - set(now))]
    diffs += [f"new {p}: {now[p]!r}" for p in sorted(set(now) - set(stored))]
    diffs += [f"changed {p}: {stored[p]!r} -> {now[p]!r}"
              for p in sorted(set(stored) & set(now)) if stored[p] != now[p]]
    return _clip(diffs, limit)


SUMMARIZED = 50
"""A list of more numbers than this is pinned by its first and last entries, minimum and maximum
(its length depends on the integrator's steps)."""


def numbers(value: Any, path: str = "$") -> dict[str, float]:
    """Key path -> every number of a JSON value (booleans aside), for :func:`compare_numbers`; the
    paths are spelled as :func:`flatten` spells them (a list of objects with ids indexed by id)."""
    out: dict[str, float] = {}
    if isinstance(value, dict):
        for k, v in value.items():
            if k not in ROUNDOFF_KEYS:
                out.update(numbers(v, f"{path}.{_key(str(k))}"))
    elif isinstance(value, list):
        nums = [v for v in value if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if len(value) > SUMMARIZED and len(nums) == len(value):
            out.update({f"{path}.first": nums[0], f"{path}.last": nums[-1], f"{path}.min": min(nums),
                        f"{path}.max": max(nums)})
        else:
            for k, v in zip(_list_keys(value), value):
                out.update(numbers(v, f"{path}{k}"))
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        out[path] = float(value)
    return out


def compare_numbers(current: dict[str, float], stored_path: Path, rtol: float, atol: float,
                    limit: int = 25) -> list[str]:
    """Numbers of ``current`` that differ from the stored ones by more than ``atol + rtol |stored|``
    (and paths present on one side only); rewrites the stored numbers when ``GPC_UPDATE_SHAPES=1``."""
    stored = _stored(current, stored_path, indent=0)
    if stored is None:
        return []
    diffs = [f"missing {p}" for p in sorted(set(stored) - set(current))]
    diffs += [f"new {p}" for p in sorted(set(current) - set(stored))]
    for p in sorted(set(stored) & set(current)):
        a, b = stored[p], current[p]
        same = (a == b) or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= atol + rtol * abs(a))
        if not same:
            diffs.append(f"changed {p}: {a!r} -> {b!r}")
    return _clip(diffs, limit)
