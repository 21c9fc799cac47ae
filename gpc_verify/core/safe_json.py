"""One strict JSON loader for every JSON file the suite reads back (certificates, report.json).

The file is read by :func:`gpc_verify.core.safe_io.read_regular_file` (regular files only, size
capped); then, before any value is built, the nesting depth is measured and capped (the standard
parser recurses and would raise ``RecursionError``); duplicate keys in an object are refused (the
standard parser keeps the last one, so ``"verdict": "refuted", "verdict": "proved"`` would read as
proved); ``NaN``/``Infinity`` are refused; and a number longer than ``max_number_chars`` is
refused, described by its digit count (never converted: ``str`` of a 5000-digit int raises).
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gpc_verify.core.errors import SpecError
from gpc_verify.core.safe_io import read_text

MAX_JSON_BYTES = 64_000_000
"""Default size limit of a JSON file read back (a full report.json is a few MB)."""
MAX_DEPTH = 64
"""Default nesting limit (objects and arrays); the suite's files nest at most about ten levels."""
MAX_NUMBER_CHARS = 400
"""Default longest JSON number literal."""

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_BRACKET = re.compile(r"[\[\]{}]")


class _Refused(ValueError):
    """Raised inside the parser's hooks; turned into a :class:`SpecError` naming the field."""


def describe_number(text: str) -> str:
    """A JSON number as a message shows it: itself when short, else its digit count."""
    if len(text) <= 40:
        return text
    digits = sum(ch.isdigit() for ch in text)
    return f"a number with {digits} digits"


def nesting_depth(text: str) -> int:
    """The deepest nesting of ``[`` and ``{`` outside strings (linear time, no recursion)."""
    depth = best = 0
    for m in _BRACKET.finditer(_STRING.sub('""', text)):
        if m.group() in "[{":
            depth += 1
            best = max(best, depth)
        else:
            depth -= 1
    return best


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise _Refused(f"duplicate key {k[:60]!r} in one object (a reader would keep only the last)")
        out[k] = v
    return out


def loads(text: str, field: str, *, max_depth: int = MAX_DEPTH, max_number_chars: int = MAX_NUMBER_CHARS,
          parse_number: Callable[[str], Any] | None = None) -> Any:
    """Parse JSON text strictly.

    Parameters
    ----------
    text : str
        The document.
    field : str
        What an error message names (the file or option).
    max_depth : int
        Deepest nesting of arrays and objects accepted.
    max_number_chars : int
        Longest number literal accepted.
    parse_number : callable, optional
        Builds every number from its text (default: ``int`` or ``float``). Certificates keep
        numbers as text so that a float is recognised and refused.

    Raises
    ------
    SpecError
        Not JSON, too deep, a duplicate key, a non-finite constant or an overlong number.
    """
    depth = nesting_depth(text)
    if depth > max_depth:
        raise SpecError(field, f"not a usable JSON document: nested {depth} levels deep (limit {max_depth})")

    def number(s: str) -> Any:
        if len(s) > max_number_chars:
            raise _Refused(f"{describe_number(s)} is longer than the limit of {max_number_chars} characters")
        if parse_number is not None:
            return parse_number(s)
        if any(c in s for c in ".eE"):
            v = float(s)
            if v in (float("inf"), float("-inf")):
                raise _Refused(f"the number {describe_number(s)} overflows a float")
            return v
        return int(s)

    def constant(s: str) -> Any:
        raise _Refused(f"{s} is not a JSON number")

    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_int=number, parse_float=number,
                          parse_constant=constant)
    except _Refused as exc:
        raise SpecError(field, str(exc)) from None
    except json.JSONDecodeError as exc:
        raise SpecError(field, f"not valid JSON: {exc}") from None
    except (ValueError, RecursionError) as exc:  # defensive: the checks above should catch these first
        raise SpecError(field, f"not a usable JSON document: {type(exc).__name__}") from None


def load(path: str | Path, field: str, *, max_bytes: int = MAX_JSON_BYTES, what: str = "JSON file",
         **kw: Any) -> Any:
    """Read a JSON file: :func:`gpc_verify.core.safe_io.read_text` (regular file, size capped) then
    :func:`loads` (keyword arguments as there)."""
    text = read_text(path, field, max_bytes, what)
    try:
        return loads(text, field, **kw)
    except SpecError as exc:
        raise SpecError(field, f"{path}: {exc.problem}") from None
