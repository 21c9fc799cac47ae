"""Command line: ``gpc-verify COMMAND``, the parser and the dispatch. The commands are the rows of
:data:`COMMAND_TABLE` (name -> arguments and run), in the order ``--help`` lists them; their code
lives in :mod:`gpc_verify.cli.run_commands` (design, simulate, check, boundary, check-certificate)
and :mod:`gpc_verify.cli.audit_commands` (ledger, falsify, reproduce, report, campaign, referee,
explain), their shared options in :mod:`gpc_verify.cli.options`, the help texts in
:mod:`gpc_verify.cli.help`, the tables in :mod:`gpc_verify.cli.console`.

Exit status: 0 success; 1 no design exists / a check failed / could not produce output;
2 bad input (a message naming the field, never a traceback).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from gpc_verify.cli import audit_commands as AC
from gpc_verify.cli import run_commands as RC
from gpc_verify.core.errors import DesignError, GpcError, SpecError


@dataclass(frozen=True)
class Command:
    """One subcommand: ``arguments(parser)`` adds its arguments, ``run(args)`` runs it and returns
    the exit status. Its help, description and epilog are ``gpc_verify.cli.help.COMMANDS[name]``."""

    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


COMMAND_TABLE: dict[str, Command] = {
    "design": Command(RC.design_arguments, RC.cmd_design),
    "simulate": Command(RC.simulate_arguments, RC.cmd_simulate),
    "ledger": Command(AC.ledger_arguments, AC.cmd_ledger),
    "falsify": Command(AC.falsify_arguments, AC.cmd_falsify),
    "reproduce": Command(AC.reproduce_arguments, AC.cmd_reproduce),
    "report": Command(AC.report_arguments, AC.cmd_report),
    "boundary": Command(RC.boundary_arguments, RC.cmd_boundary),
    "campaign": Command(AC.campaign_arguments, AC.cmd_campaign),
    "referee": Command(AC.referee_arguments, AC.cmd_referee),
    "explain": Command(AC.explain_arguments, AC.cmd_explain),
    "check": Command(RC.check_arguments, RC.cmd_check),
    "check-certificate": Command(RC.check_certificate_arguments, RC.cmd_check_certificate),
}
"""The subcommands of ``gpc-verify``, in the order ``--help`` lists them: the extension point of the
recipe "add a CLI command" (docs/ARCHITECTURE.md). Every name has an entry in
``gpc_verify.cli.help.COMMANDS``."""


def _sub(sub: Any, name: str) -> argparse.ArgumentParser:
    from gpc_verify.cli.help import COMMANDS

    h = COMMANDS[name]
    return sub.add_parser(name, help=h["help"], description=h["description"], epilog=h["epilog"],
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``gpc-verify``: one subparser per row of :data:`COMMAND_TABLE`."""
    from gpc_verify.cli.help import PROGRAM, PROGRAM_EPILOG

    p = argparse.ArgumentParser(prog="gpc-verify", description=PROGRAM, epilog=PROGRAM_EPILOG,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    from gpc_verify import __version__

    p.add_argument("--version", action="version", version=f"gpc-verify {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, command in COMMAND_TABLE.items():
        sp = _sub(sub, name)
        command.arguments(sp)
        sp.set_defaults(fn=command.run)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    from gpc_verify.core.outputs import guarded_main, safe_streams

    safe_streams()
    parser = build_parser()
    args = parser.parse_args(argv)
    return guarded_main(lambda: _dispatch(args))


def _dispatch(args: argparse.Namespace) -> int:
    from gpc_verify.claims.registry import RegistryError

    try:
        return int(args.fn(args))
    except DesignError as exc:  # before SpecError: NoDesignError is both, and "no design exists" is exit 1
        print(f"no design: {exc}", file=sys.stderr)
        return 1
    except (SpecError, RegistryError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except GpcError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
