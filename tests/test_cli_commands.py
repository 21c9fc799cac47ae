"""The command table of ``gpc-verify`` and the recipe "add a CLI command" (docs/ARCHITECTURE.md).

The list of commands is pinned (the table and the help texts name the same commands, ``--help``
lists them in the table's order), and the recipe is followed in a fixture: a toy command registered
at test time in :data:`gpc_verify.cli.main.COMMAND_TABLE` with its help texts in
:data:`gpc_verify.cli.help.COMMANDS` is listed by ``--help``, runs (exit 0) and rejects bad input
with exit 2 and the field named.
"""

from __future__ import annotations

import argparse
import re

import pytest

from gpc_verify.cli import help as H
from gpc_verify.cli import main as M
from gpc_verify.core.errors import SpecError

COMMANDS = ("design", "simulate", "ledger", "falsify", "reproduce", "report", "boundary", "campaign", "referee",
            "explain", "check", "check-certificate")


def _listed(help_text: str) -> list[str]:
    """The command names of ``gpc-verify --help``, in the order printed."""
    block = help_text.split("positional arguments:", 1)[1].split("options:", 1)[0]
    return re.findall(r"^    ([a-z][a-z-]*)\s", block, flags=re.MULTILINE)


def test_the_command_list() -> None:
    assert tuple(M.COMMAND_TABLE) == COMMANDS
    assert set(H.COMMANDS) == set(M.COMMAND_TABLE)        # every command has its help texts, and only those
    for name, h in H.COMMANDS.items():
        assert h["help"].strip() and h["description"].strip() and "exit codes" in h["epilog"], name
    assert _listed(M.build_parser().format_help()) == list(COMMANDS)


# --------------------------------------------------------------------------------------------
# the recipe, followed with a toy command
# --------------------------------------------------------------------------------------------


def toy_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("word", help="the word to repeat")
    p.add_argument("--times", type=int, default=2, help="how often (default 2)")


def cmd_toy(args: argparse.Namespace) -> int:
    if args.times < 1:
        raise SpecError("--times", f"must be >= 1, got {args.times}")
    print(" ".join([args.word] * args.times))
    return 0


@pytest.fixture()
def toy(monkeypatch: pytest.MonkeyPatch) -> str:
    monkeypatch.setitem(H.COMMANDS, "toy", {
        "help": "repeat a word (a toy command of the test)",
        "description": "Prints WORD --times times.",
        "epilog": H.EXIT_CODES + "\n\nexamples:\n  gpc-verify toy hello --times 3",
    })
    monkeypatch.setitem(M.COMMAND_TABLE, "toy", M.Command(toy_arguments, cmd_toy))
    return "toy"


def test_a_registered_command_is_listed_by_help(toy: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        M.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert _listed(out) == [*COMMANDS, toy]
    assert "repeat a word (a toy command of the test)" in out
    with pytest.raises(SystemExit):
        M.main([toy, "--help"])
    out = capsys.readouterr().out
    assert "Prints WORD --times times." in out and "--times TIMES" in out and "exit codes" in out


def test_a_registered_command_runs(toy: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert M.main([toy, "hi", "--times", "3"]) == 0
    assert capsys.readouterr().out == "hi hi hi\n"


def test_a_registered_command_names_the_field_of_bad_input(toy: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert M.main([toy, "hi", "--times", "0"]) == 2
    err = capsys.readouterr().err
    assert err == "error: --times: must be >= 1, got 0\n"
    assert "Traceback" not in err


def test_the_toy_command_is_gone_after_the_fixture() -> None:
    assert "toy" not in M.COMMAND_TABLE and "toy" not in H.COMMANDS
