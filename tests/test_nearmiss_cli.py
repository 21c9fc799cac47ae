"""Near misses of the console's tables: a check's name wraps at the documented column width (60
characters), so a long a-posteriori check stays readable in ``gpc-verify design`` and friends."""

from __future__ import annotations

import io

from rich.console import Console

from gpc_verify.cli.console import checks_table
from gpc_verify.core.verdict import check_le


def _rendered(name: str) -> list[str]:
    buf = io.StringIO()
    Console(file=buf, width=200, highlight=False, color_system=None).print(
        checks_table([check_le(name, 0.5, 1.0, 1e-9)]))
    return buf.getvalue().splitlines()


def test_a_long_check_name_folds_at_sixty_characters() -> None:
    name = "".join(chr(ord("a") + i % 26) for i in range(75))
    lines = _rendered(name)
    first = next(line for line in lines if name[:10] in line)
    assert name[:60] in first and name[:61] not in first
    assert any(name[60:] in line for line in lines)


def test_a_name_of_sixty_characters_stays_on_one_line() -> None:
    name = "".join(chr(ord("A") + i % 26) for i in range(60))
    assert any(name in line for line in _rendered(name))
