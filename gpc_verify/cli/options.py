"""Options and output helpers shared by the subcommands of ``gpc-verify``: the run seed and
profile, the resource limits (:mod:`gpc_verify.inputs.limits`), ``--set`` overrides of a spec, the
Dask options, refusing an output path that exists, and one JSON object on stdout."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from gpc_verify.core.errors import SpecError

DEFAULT_SEED = 20261214


def emit_json(obj: Any) -> None:
    from gpc_verify.core.verdict import jsonable

    sys.stdout.write(json.dumps(jsonable(obj), indent=2, allow_nan=False) + "\n")


def run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", choices=("ci", "thorough"), default="ci",
                   help="ci: fast, fixed cases (default); thorough: many more random cases")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED,
                   help=f"run seed: every random check draws from it (default {DEFAULT_SEED})")


def limits(args: argparse.Namespace) -> Any:
    """The resource limits of this run: the defaults of :mod:`gpc_verify.inputs.limits`, raised by flags."""
    from gpc_verify.inputs.limits import DEFAULT

    return DEFAULT.updated(max_intervals=args.max_intervals, max_memory=args.max_memory,
                           max_steps=args.max_steps, max_agents=args.max_agents, max_dim=args.max_dim)


def add_limit_flags(p: argparse.ArgumentParser) -> None:
    from gpc_verify.inputs.limits import DEFAULT, parse_size

    def size(text: str) -> int:
        try:
            return parse_size(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    def count(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if v < 1:
            raise argparse.ArgumentTypeError(f"must be >= 1, got {v}")
        return v

    g = p.add_argument_group("resource limits (checked before any work starts; exceeding one is exit 2)")
    g.add_argument("--max-intervals", type=count, metavar="N",
                   help=f"switching intervals horizon/dwell (default {DEFAULT.max_intervals})")
    g.add_argument("--max-memory", type=size, metavar="BYTES",
                   help=f"memory of the recorded trajectory, e.g. 500M, 2G (default {DEFAULT.max_memory:.0e})")
    g.add_argument("--max-steps", type=count, metavar="N",
                   help=f"integrator steps, lower estimate (default {DEFAULT.max_steps})")
    g.add_argument("--max-agents", type=count, metavar="N", help=f"agents (default {DEFAULT.max_agents})")
    g.add_argument("--max-dim", type=count, metavar="D", help=f"state dimension d (default {DEFAULT.max_dim})")


def overrides(args: argparse.Namespace) -> list[str]:
    """The ``--set SECTION.KEY=VALUE`` changes of this run (applied to the spec before validation)."""
    return list(getattr(args, "set", None) or [])


def add_set_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="change one value of the spec for this run (repeatable), e.g. --set design.gamma=3 "
                        "--set protocol.reset=hold; validated like the file")


def add_dask_options(sp: argparse.ArgumentParser, default_workers: int | None) -> None:
    """``--workers K`` / ``--scheduler ADDRESS``: run independent tasks on Dask distributed. Without a
    default (``None``) the command picks the available cores, capped at its number of tasks."""
    sp.add_argument("--workers", type=int, default=default_workers, metavar="K",
                    help="worker processes of an embedded Dask LocalCluster"
                         + (" (default: the available cores, capped at the number of independent tasks; "
                            "1 runs everything in this process)" if default_workers is None
                            else f" (default {default_workers})"))
    sp.add_argument("--scheduler", metavar="ADDRESS", default=None,
                    help="address of an existing Dask scheduler (e.g. tcp://host:8786) instead of a LocalCluster")


CSV_FILES = ("trajectory.csv", "weights.csv", "lyapunov_jumps.csv")
"""The files ``simulate --csv DIR`` writes (:meth:`gpc_verify.run.sim_result.SimResult.write_csv`)."""


def check_new_output(path: Path, option: str, *, directory: bool = False) -> None:
    """Refuse an output path that would overwrite a file (or that is not a directory, for ``directory``)."""
    if directory:
        if path.exists() and not path.is_dir():
            raise SpecError(option, f"{path} exists and is not a directory")
        taken = [n for n in CSV_FILES if (path / n).exists()]
        if taken:
            raise SpecError(option, f"{path / taken[0]} exists; choose a new directory (nothing is overwritten)")
        return
    if path.is_dir():
        raise SpecError(option, f"{path} is a directory; give a file name")
    if path.exists():
        raise SpecError(option, f"{path} exists; choose a new file name (nothing is overwritten)")
