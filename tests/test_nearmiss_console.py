"""What ``gpc-verify simulate`` prints carries the run's finding: the table is titled by the spec's
title (its path only without one), and the count of switching instants that raise V is read from
the run's jumps (eq. (10)'s V at each switch)."""

from __future__ import annotations

import io
from types import SimpleNamespace

from rich.console import Console

from gpc_verify.cli.console import print_simulation


def _printed(spec: SimpleNamespace, data: dict) -> str:
    buf = io.StringIO()
    print_simulation(Console(file=buf, width=160, highlight=False, soft_wrap=False), spec, data, [])
    return buf.getvalue()


JUMPS = [{"t": 1.0, "before": 2.0, "after": 3.0}, {"t": 2.0, "before": 3.0, "after": 1.5},
         {"t": 3.0, "before": 1.5, "after": 1.6}]


def test_the_count_of_switches_that_raise_v() -> None:
    text = _printed(SimpleNamespace(title="My run", source="my.toml"), {"lyapunov": {"jumps": JUMPS}})
    assert "2 of 3" in text
    assert "0 of 0" in _printed(SimpleNamespace(title="My run", source="my.toml"), {"lyapunov": {}})


def test_the_table_is_titled_by_the_specs_title_else_its_path() -> None:
    titled = _printed(SimpleNamespace(title="My run", source="dir/my.toml"), {})
    assert "My run" in titled and "dir/my.toml" not in titled
    untitled = _printed(SimpleNamespace(title="", source="dir/my.toml"), {})
    assert "dir/my.toml" in untitled


def _claims_list(width: int) -> str:
    from gpc_verify.cli.console import print_claims
    from gpc_verify.search.margins import CLAIMS

    buf = io.StringIO()
    print_claims(Console(file=buf, width=width, highlight=False, soft_wrap=False), CLAIMS.values())
    return buf.getvalue()


def test_the_claims_list_keeps_each_claims_name_on_one_line_in_a_narrow_terminal() -> None:
    """``falsify --list``: a claim's name is what the user types after ``falsify``, so it is never
    broken across lines, however narrow the terminal (the other columns fold instead)."""
    from gpc_verify.search.margins import CLAIMS

    for width in (60, 100):
        lines = _claims_list(width).splitlines()
        for name in CLAIMS:
            assert any(name in line for line in lines), f"{name!r} broken at width {width}"
