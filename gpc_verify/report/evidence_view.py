"""Evidence made readable: nested evidence dictionaries as short ``(key, text)`` rows.

The report's HTML and the CLI's ``explain`` show an obligation's evidence with these rows instead
of raw JSON: nested keys are joined with ``" › "``, numbers are rounded, small matrices are written
as aligned rows, and long lists or strings are cut with a count of what was left out (the full
values stay in ``report.json`` and ``gpc-verify ledger --json``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

MAX_ITEMS = 8
"""List items shown before the rest is cut with a count."""
MAX_TEXT = 200
"""Characters of a string shown before the rest is cut with a count."""
MAX_DEPTH = 3
"""Levels of nested dictionaries flattened into keys; deeper levels are summarized."""
MAX_ROWS = 6
"""Rows shown for one evidence dictionary before the rest is cut with a count."""


def short_num(v: Any, digits: int = 5) -> str:
    """A scalar for reading: rounded floats, ``—`` for ``None``, ``yes``/``no`` for booleans."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return str(v)
        return f"{v:.{digits}g}"
    return str(v)


def cut_text(text: str, limit: int = MAX_TEXT) -> str:
    """``text`` cut at ``limit`` characters with the count of the rest."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}… ({len(text) - limit} more characters)"


def _is_scalar(v: Any) -> bool:
    return v is None or isinstance(v, (str, int, float, bool))


def _is_matrix(v: Any) -> bool:
    return (isinstance(v, list) and 0 < len(v) <= MAX_ITEMS and all(isinstance(r, list) for r in v)
            and len({len(r) for r in v}) == 1 and 0 < len(v[0]) <= MAX_ITEMS
            and all(_is_scalar(x) and not isinstance(x, bool) for r in v for x in r))


def matrix_block(rows: list[list[Any]]) -> str:
    """A matrix as aligned rows, one line per row."""
    cells = [[short_num(x, 4) for x in r] for r in rows]
    width = max(len(c) for r in cells for c in r)
    return "\n".join("[ " + "  ".join(c.rjust(width) for c in r) + " ]" for r in cells)


def value_text(v: Any) -> str:
    """One value as short text (a matrix on several lines; a long list cut with a count)."""
    if _is_scalar(v):
        return cut_text(short_num(v))
    if _is_matrix(v):
        return matrix_block(v)
    if isinstance(v, list):
        if all(_is_scalar(x) for x in v):
            items: list[str] = []
            for x in v[:MAX_ITEMS]:  # a few items, at most about two lines of text
                if items and sum(len(i) + 2 for i in items) + len(short_num(x, 4)) > MAX_TEXT // 2:
                    break
                items.append(short_num(x, 4))
            more = f", … ({len(v) - len(items)} more)" if len(v) > len(items) else ""
            return f"[{', '.join(items)}{more}]"
        parts = [value_text(x).replace("\n", " ") for x in v[:MAX_ITEMS // 2]]
        more = f"\n… ({len(v) - MAX_ITEMS // 2} more items)" if len(v) > MAX_ITEMS // 2 else ""
        return cut_text("\n".join(parts)) + more
    if isinstance(v, dict):
        pairs = list(v.items())
        shown = "; ".join(f"{k} = {value_text(x)}".replace("\n", " ") for k, x in pairs[:MAX_ITEMS])
        more = f"; … ({len(pairs) - MAX_ITEMS} more keys)" if len(pairs) > MAX_ITEMS else ""
        return cut_text(shown + more)
    return cut_text(str(v))


def _is_outcome(v: Any) -> bool:
    """A sub-verdict of a conjunction (``{"verdict", "summary", ...}``), shown as one line."""
    return isinstance(v, dict) and "verdict" in v and "summary" in v


def _outcome_line(v: dict[str, Any]) -> str:
    counts = [f"{short_num(v[k])} {k}" for k in ("cases", "failures") if v.get(k) is not None]
    if v.get("tolerance") is not None:
        counts.append(f"tolerance {short_num(v['tolerance'])}")
    tail = f" ({', '.join(counts)})" if counts else ""
    return cut_text(f"{v['verdict']}: {v.get('summary') or v.get('method') or ''}{tail}")


def evidence_rows(obj: dict[str, Any] | None, skip: Sequence[str] = (), prefix: str = "",
                  depth: int = 0, limit: int = MAX_ROWS) -> Iterator[tuple[str, str]]:
    """``(key, text)`` rows of a nested evidence dictionary (see the module docstring), at most
    ``limit`` of them (then one row with the count of the rest)."""
    rows = list(_rows(obj, skip, prefix, depth))
    yield from rows[:limit]
    if len(rows) > limit:
        yield ("…", f"{len(rows) - limit} more rows (the full evidence is in report.json)")


def _rows(obj: dict[str, Any] | None, skip: Sequence[str], prefix: str, depth: int) -> Iterator[tuple[str, str]]:
    if not obj:
        return
    for k, v in obj.items():
        if k in skip:
            continue
        key = f"{prefix}{k}"
        if _is_outcome(v):
            yield (key, _outcome_line(v))
        elif isinstance(v, dict) and v and depth < MAX_DEPTH and (
                not all(_is_scalar(x) for x in v.values()) or len(v) > MAX_ITEMS // 2):
            yield from _rows(v, skip, f"{key} › ", depth + 1)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v) and depth < MAX_DEPTH:
            n = len(v)
            for i, x in enumerate(v[:3]):
                yield from _rows(x, skip, f"{key}[{i + 1}/{n}] › ", depth + 1)
            if n > 3:
                yield (f"{key}", f"… ({n - 3} more records)")
        else:
            yield (key, value_text(v))


def _toml_value(v: Any) -> str:
    import json

    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a valid TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _toml_key(k: str) -> str:
    import json
    import re

    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def compact_toml(doc: dict[str, Any]) -> str:
    """A spec document as short TOML: arrays and matrices on one line, one ``[table]`` per section
    (``tomllib.loads`` gives ``doc`` back exactly; floats are written with ``repr``)."""
    head = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    out = head[:]
    for k, v in doc.items():
        if isinstance(v, dict):
            out += ["", f"[{_toml_key(k)}]"] + [f"{_toml_key(a)} = {_toml_value(b)}" for a, b in v.items()]
    return "\n".join(out) + "\n"


def compact_spec_text(toml_text: str) -> str:
    """A spec file's text re-written by :func:`compact_toml` (unchanged when it is not TOML)."""
    import tomllib

    try:
        return compact_toml(tomllib.loads(toml_text))
    except (tomllib.TOMLDecodeError, TypeError):
        return toml_text
