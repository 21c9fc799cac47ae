"""``gpc-verify falsify`` cuts each case by work (``--max-rhs``), never by the wall clock: the same
seed gives the same verdict on any machine and under any load."""

from __future__ import annotations

from pathlib import Path

import pytest

from gpc_verify.cli.main import main
from gpc_verify.core.budget import LEDGER_MAX_RHS, current_budget


def test_a_tiny_work_budget_leaves_every_case_undecided(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["falsify", "consensus", "--budget", "2", "--max-rhs", "5", "--seed", "0",
                 "--out", str(tmp_path / "cex.toml")])
    out = capsys.readouterr().out
    assert code == 0
    assert "at most 5 right-hand-side evaluations" in out
    assert "inconclusive 2" in out and "failed 0" in out
    assert not (tmp_path / "cex.toml").exists()


@pytest.mark.parametrize("argv", [["falsify", "consensus"], ["falsify", "--spec", "example:example1"]])
def test_the_budget_is_checked_before_any_work(argv: list[str], tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*argv, "--max-rhs", "0", "--out", str(tmp_path / "c.toml")]) == 2
    err = capsys.readouterr().err
    assert "--max-rhs: must be >= 1, got 0" in err
    assert "counterexample file" not in err


def test_the_default_is_the_ledgers_budget() -> None:
    import argparse

    from gpc_verify.cli.audit_commands import _work_budget, falsify_arguments

    p = argparse.ArgumentParser()
    falsify_arguments(p)
    args = p.parse_args(["consensus"])
    assert args.max_rhs == LEDGER_MAX_RHS
    with _work_budget(p.parse_args(["consensus", "--max-rhs", "77"])):
        assert current_budget() == 77


def test_the_spec_attack_draws_dwell_times_up_to_its_factor_and_no_further() -> None:
    """``falsify --spec`` searches dwell times in [T_d, DWELL_FACTOR T_d] (the spec's T_d = 0.5
    here): a dwell near the top of that range is drawn, none above it."""
    from hypothesis import find, settings
    from hypothesis.errors import NoSuchExample

    from gpc_verify.inputs.spec import loads_spec
    from gpc_verify.search.attack import DWELL_FACTOR, spec_space

    spec = loads_spec((Path(__file__).parent / "fixtures" / "small.toml").read_text())
    space = spec_space(spec)
    top = DWELL_FACTOR * 0.5
    few = settings(max_examples=300, database=None, derandomize=True)
    assert find(space, lambda c: c.dwell > 0.9 * top, settings=few).dwell <= top
    with pytest.raises(NoSuchExample):
        find(space, lambda c: c.dwell > top or c.dwell < 0.5, settings=few)
