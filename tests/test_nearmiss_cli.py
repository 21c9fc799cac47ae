"""Near misses of the command line: a check's name wraps at the console's column width (60
characters); the shared limit flags accept 1 and refuse 0 by the flag's name; an output that would
overwrite a file is refused by its option."""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import pytest
from rich.console import Console

from gpc_verify.cli import options as OPT
from gpc_verify.cli.console import checks_table
from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import check_le
from gpc_verify.inputs.limits import DEFAULT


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


# --------------------------------------------------------------------------------------------
# shared options: the limit flags' counts and sizes, output paths that would overwrite
# --------------------------------------------------------------------------------------------


class _Refused(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise _Refused(message)


def _limit_parser() -> _Parser:
    p = _Parser(prog="t")
    OPT.add_limit_flags(p)
    OPT.run_options(p)
    return p


def test_a_count_flag_takes_one_and_refuses_zero_by_name() -> None:
    p = _limit_parser()
    args = p.parse_args(["--max-agents", "1", "--max-dim", "7", "--max-memory", "2K"])
    lim = OPT.limits(args)
    assert (lim.max_agents, lim.max_dim, lim.max_memory) == (1, 7, 2000)
    assert lim.max_steps == DEFAULT.max_steps and lim.max_intervals == DEFAULT.max_intervals
    with pytest.raises(_Refused, match=r"--max-agents: must be >= 1, got 0"):
        p.parse_args(["--max-agents", "0"])
    with pytest.raises(_Refused, match=r"--max-steps: not an integer: '2.5'"):
        p.parse_args(["--max-steps", "2.5"])
    with pytest.raises(_Refused, match=r"--max-memory: not a size: 'lots'"):
        p.parse_args(["--max-memory", "lots"])


def test_the_run_options_default_to_the_ci_profile_and_the_fixed_seed() -> None:
    args = _limit_parser().parse_args([])
    assert (args.profile, args.seed) == ("ci", OPT.DEFAULT_SEED)
    with pytest.raises(_Refused, match="--profile"):
        _limit_parser().parse_args(["--profile", "fast"])


def test_an_output_that_would_overwrite_is_refused_by_its_option(tmp_path: Path) -> None:
    OPT.check_new_output(tmp_path / "new.json", "--out")
    OPT.check_new_output(tmp_path / "newdir", "--csv", directory=True)
    OPT.check_new_output(tmp_path, "--csv", directory=True)       # an empty directory is fine
    (tmp_path / "weights.csv").write_text("x")
    with pytest.raises(SpecError, match=r"^--csv: .*weights.csv exists; choose a new directory"):
        OPT.check_new_output(tmp_path, "--csv", directory=True)
    with pytest.raises(SpecError, match=r"^--csv: .*weights.csv exists and is not a directory"):
        OPT.check_new_output(tmp_path / "weights.csv", "--csv", directory=True)
    with pytest.raises(SpecError, match=r"^--out: .*weights.csv exists; choose a new file name"):
        OPT.check_new_output(tmp_path / "weights.csv", "--out")
    with pytest.raises(SpecError, match=r"^--out: .* is a directory; give a file name"):
        OPT.check_new_output(tmp_path, "--out")


# --------------------------------------------------------------------------------------------
# explain: which record an id names, and the refusals (exit 2, the field named)
# --------------------------------------------------------------------------------------------


def test_lookup_finds_a_finding_or_an_obligation_by_its_exact_id() -> None:
    from gpc_verify.cli.explain import lookup

    data = {"findings": [{"id": "F-T1.a", "n": 1}], "ledger": [{"id": "T1.a", "n": 2}, {"id": "T1.b", "n": 3}]}
    assert lookup("F-T1.a", data) == ("finding", {"id": "F-T1.a", "n": 1})
    assert lookup("T1.b", data) == ("obligation", {"id": "T1.b", "n": 3})
    assert lookup("T1", data) is None and lookup("T1.a", {}) is None


def test_explain_refuses_an_unknown_id_and_an_unreadable_report(tmp_path: Path,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.cli.explain import cli_explain

    for ident in ("NO.such-claim", "F-NO.such-claim"):
        assert cli_explain(ident, None, "ci", 1) == 2
        err = capsys.readouterr().err
        assert f"error: id: unknown obligation or finding {ident!r}" in err and "F-<root obligation>" in err
    assert cli_explain("T1.x", tmp_path / "none.json", "ci", 1) == 2
    assert "gpc-verify explain: error: --from: cannot read" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# the console's number and verdict formatting
# --------------------------------------------------------------------------------------------


def test_numbers_are_shown_rounded_with_their_special_values() -> None:
    import numpy as np

    from gpc_verify.cli.console import matrix_text, num

    assert (num(None), num(float("nan")), num(float("inf")), num(float("-inf"))) == ("—", "—", "∞", "-∞")
    assert (num(True), num(False), num(np.int64(12345678)), num(7)) == ("yes", "no", "12345678", "7")
    assert (num(3.14159265), num(3.14159265, 6), num("n/a"), num(np.float64(2.5e-7))) == \
        ("3.142", "3.14159", "n/a", "2.5e-07")
    assert matrix_text(None) == "n/a"
    assert matrix_text([[1.0, -22.5], [3.0, 4.0]]).splitlines() == ["[     1  -22.5 ]", "[     3      4 ]"]


def test_verdicts_are_styled_by_their_meaning() -> None:
    from gpc_verify.cli.console import verdict_text

    assert verdict_text("refuted").style == "bold red" and verdict_text("FAIL").style == "bold red"
    assert verdict_text("proved on 12 instances").style == "green"
    assert verdict_text("holds").style == "blue" and verdict_text("whatever").style == ""
