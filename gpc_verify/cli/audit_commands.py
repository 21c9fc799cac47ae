"""The subcommands of ``gpc-verify`` that audit the paper: ``ledger`` (every obligation of the
proofs), ``falsify`` (attack a claim, or a user's system), ``reproduce`` (Section V), ``report``
(HTML and report.json), ``campaign`` (many random cases), ``referee`` (the referee report) and
``explain`` (one obligation or finding). Each command is a pair: its arguments (``*_arguments``)
and its run (``cmd_*``), registered in :data:`gpc_verify.cli.main.COMMAND_TABLE`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gpc_verify.cli.options import (
    DEFAULT_SEED,
    add_dask_options,
    add_set_flag,
    check_new_output,
    emit_json,
    overrides,
    run_options,
)
from gpc_verify.core.budget import LEDGER_MAX_RHS
from gpc_verify.core.errors import SpecError
from gpc_verify.core.outputs import default_output_dir


def ledger_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify ledger``."""
    p.add_argument("--json", action="store_true", help="every obligation with its evidence, as JSON")
    run_options(p)
    p.add_argument("--only", metavar="PREFIX", help="only obligations whose id starts with PREFIX")
    add_dask_options(p, None)
    p.add_argument("--id", metavar="ID", action="append",
                    help="only the obligation with exactly this id (repeatable)")


def cmd_ledger(args: argparse.Namespace) -> int:
    from gpc_verify.claims.ledger import default_workers, load_obligations, run_ledger, summarize

    progress = None
    if sys.stderr.isatty():
        progress = lambda oid: print(f"  checking {oid} ...", file=sys.stderr)  # noqa: E731
    if args.only is not None:
        ids = [ob.id for ob in load_obligations()]
        if not any(i.startswith(args.only) for i in ids):
            prefixes = sorted({i.split(".")[0] for i in ids})
            raise SpecError("--only", f"no obligation id starts with {args.only!r} (ids start with "
                            f"{', '.join(prefixes)})")
    if args.id:
        known = {ob.id for ob in load_obligations()}
        unknown = [i for i in args.id if i not in known]
        if unknown:
            raise SpecError("--id", f"unknown obligation {unknown[0]!r} (see gpc-verify ledger)")
    if args.id:  # each requested obligation alone (an obligation computes what it needs itself)
        wanted = list(dict.fromkeys(args.id))
        results = [r for i in wanted for r in run_ledger(profile=args.profile, seed=args.seed, only=i,
                                                         progress=progress) if r.obligation.id == i]
    else:
        workers = args.workers
        if workers is None and args.scheduler is None:
            workers = default_workers(args.only)  # the available cores, 1 (serial) on one core
        results = run_ledger(profile=args.profile, seed=args.seed, only=args.only, progress=progress,
                             workers=workers, scheduler=args.scheduler)
    if args.json:
        emit_json({"profile": args.profile, "seed": args.seed,
                    "obligations": [r.to_json() for r in results],
                    "summary": summarize(results)})
        return 0
    from gpc_verify.cli.console import console, print_ledger

    print_ledger(console(), results, summarize(results))
    if args.id:  # one line per requested obligation: what a reproduction command is checked against
        for r in results:
            print(f"{r.obligation.id}: {r.outcome.verdict.value.upper()}")
    return 0


def falsify_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify falsify``."""
    p.add_argument("claim", nargs="?", help="the claim to attack (names: --list)")
    p.add_argument("--list", action="store_true", help="list the claims with where the paper states them")
    p.add_argument("--budget", type=int, default=200, help="number of evaluations (default 200)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"search seed (default {DEFAULT_SEED})")
    p.add_argument("--out", metavar="PATH",
                   help="where to write a counterexample spec (a new file; default "
                        "$GPC_VERIFY_OUT or ~/.cache/gpc-verify/counterexample_<claim>_seed<seed>.toml)")
    p.add_argument("--spec", metavar="SPEC",
                   help="attack your own system: keep its agent, design and graphs, search the switching signal "
                        "(dwell >= the spec's) and x0")
    p.add_argument("--claim", dest="claim_opt", metavar="CLAIM",
                   help="with --spec: the claim to attack (default consensus)")
    p.add_argument("--max-rhs", type=int, default=LEDGER_MAX_RHS, metavar="N",
                   help=f"work per case: right-hand-side evaluations of its simulation (default {LEDGER_MAX_RHS}, "
                        f"as in the ledger); a case past it counts as a timeout, on any machine and load")
    add_set_flag(p)


def _check_search_limits(args: argparse.Namespace) -> None:
    """``--budget`` and ``--max-rhs`` of a falsifier search, checked before any work."""
    if args.budget < 1:
        raise SpecError("--budget", f"must be >= 1, got {args.budget}")
    if args.max_rhs < 1:
        raise SpecError("--max-rhs", f"must be >= 1, got {args.max_rhs}")


def _counterexample_out(args: argparse.Namespace, default_name: str) -> Path:
    """Where a search writes its counterexample: ``--out``, else ``default_name`` in the default
    output directory (said on stderr); checked as a new file before the search starts."""
    out = Path(args.out) if args.out else None
    if out is None:
        out = default_output_dir() / default_name
        print(f"counterexample file (if one is found): {out} (choose another with --out)", file=sys.stderr)
    check_new_output(out, "--out")
    return out


def _work_budget(args: argparse.Namespace) -> Any:
    """The deterministic work budget of a search (``--max-rhs``): cases are cut by work, never by the
    wall clock, so the printed seed reproduces the verdict whatever the machine's load."""
    from gpc_verify.core.budget import work_budget

    return work_budget(args.max_rhs)


def cmd_falsify(args: argparse.Namespace) -> int:
    """``gpc-verify falsify CLAIM [--budget N] [--seed S] [--out PATH]`` and ``--list``.

    Prints the best margin found; a confirmed counterexample is written as a spec file (``--out``,
    default in :func:`gpc_verify.core.outputs.default_output_dir`, never over an existing file) with its
    reproduce command. Exit 0 either way (a counterexample is a finding), 2 for bad input.
    """
    if getattr(args, "spec", None):
        return cmd_falsify_spec(args)
    if getattr(args, "claim_opt", None):  # --claim NAME without --spec: the positional CLAIM
        if args.claim is not None and args.claim != args.claim_opt:
            raise SpecError("--claim", f"two claims given: {args.claim!r} and {args.claim_opt!r}")
        args.claim = args.claim_opt
    from gpc_verify.cli.console import console, print_claims, print_falsify
    from gpc_verify.search.falsify import falsify
    from gpc_verify.search.margins import CLAIMS

    if args.list:
        print_claims(console(), CLAIMS.values())
        return 0
    if args.claim is None:
        raise SpecError("claim", "give a claim to attack (names: gpc-verify falsify --list)")
    if args.claim not in CLAIMS:
        raise SpecError("claim", f"unknown claim {args.claim!r}; known claims: {', '.join(CLAIMS)}")
    _check_search_limits(args)
    out = _counterexample_out(args, f"counterexample_{args.claim}_seed{args.seed}.toml")
    with _work_budget(args):
        res = falsify(args.claim, budget=args.budget, seed=args.seed, out=out)
    print_falsify(console(), CLAIMS[args.claim], res, args.seed, max_rhs=args.max_rhs)
    return 0


def cmd_falsify_spec(args: argparse.Namespace) -> int:
    """``gpc-verify falsify --spec SPEC [--claim CLAIM]``: attack the user's own system, its agent,
    design and graphs fixed, over switching signals (dwell >= the spec's) and initial states
    (:mod:`gpc_verify.search.attack`). Exit 0 either way (a counterexample is a finding), 2 for bad input."""
    from gpc_verify.inputs.spec import load_spec

    if args.claim is not None and args.claim_opt is not None and args.claim != args.claim_opt:
        raise SpecError("--claim", f"two claims given: {args.claim!r} and {args.claim_opt!r}")
    claim = args.claim_opt or args.claim or "consensus"
    _check_search_limits(args)
    spec = load_spec(args.spec, overrides=overrides(args))
    out = _counterexample_out(args, f"counterexample_{Path(str(spec.source)).stem}_{claim}_seed{args.seed}.toml")
    from gpc_verify.cli.console import console, print_falsify
    from gpc_verify.search.attack import falsify_spec
    from gpc_verify.search.margins import CLAIMS

    with _work_budget(args):
        res = falsify_spec(spec, claim, budget=args.budget, seed=args.seed, out=out)
    search = res.details.get("search", {})
    print(f"system: {spec.title or spec.source}; kept: {search.get('fixed')}; searched: {search.get('searched')}")
    print_falsify(console(), CLAIMS[claim], res, args.seed, max_rhs=args.max_rhs)
    if res.path is not None:
        print(f"re-decide: gpc-verify check {res.path}   |   gpc-verify simulate {res.path}")
    return 0


def reproduce_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify reproduce``."""
    p.add_argument("--json", action="store_true", help="the rows, distribution and conclusions as JSON")
    run_options(p)
    p.add_argument("--figures", metavar="DIR", default="reports/figures",
                   help="where the SVG and PNG figures are written (default reports/figures)")


def cmd_reproduce(args: argparse.Namespace) -> int:
    from gpc_verify.report.reproduce import reproduce

    rep = reproduce(profile=args.profile, seed=args.seed, figures_dir=Path(args.figures) if args.figures else None)
    if args.json:
        emit_json(rep.to_json(include_svg=False))
    else:
        print(rep.table())
    return 0


def report_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify report``."""
    p.add_argument("spec", nargs="*", help="your own spec files, added to the report (optional)")
    p.add_argument("--out", default="reports", help="output directory (default reports)")
    p.add_argument("--from", dest="report", metavar="REPORT_JSON",
                    help="reuse the paper's results (ledger, Section V, findings) of this report.json; with SPEC "
                         "files and no --from, OUT/report.json or reports/report.json is reused when it was made by "
                         "this version with the same profile and seed")
    p.add_argument("--rerun", action="store_true",
                    help="run the paper's ledger and reproduction again even when a matching report.json exists")
    run_options(p)
    add_dask_options(p, None)


def cmd_report(args: argparse.Namespace) -> int:
    from gpc_verify.report.build import main_report

    specs = [Path(s) for s in args.spec] or None
    return main_report(specs, Path(args.out), args.profile, args.seed, workers=args.workers,
                       scheduler=args.scheduler, report_json=Path(args.report) if args.report else None,
                       rerun=args.rerun)


def campaign_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify campaign``."""
    p.add_argument("claim", help="a falsifier property (see `falsify --list`)")
    p.add_argument("--cases", type=int, default=100, help="number of random cases (default 100)")
    add_dask_options(p, 2)
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help="campaign seed; case i uses (seed, i)")
    p.add_argument("--out", metavar="DIR", default=None,
                    help="directory for the shrunk counterexample specs (default campaign-CLAIM-SEED under "
                         "$GPC_VERIFY_OUT or ~/.cache/gpc-verify)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--spec", metavar="SPEC",
                    help="the cases are your system's: its agent, design and graphs, a drawn switching signal "
                         "(dwell >= the spec's) and x0")
    add_set_flag(p)


def cmd_campaign(args: argparse.Namespace) -> int:
    from gpc_verify.search.campaign import cli_campaign

    spec_text = _campaign_spec(args)
    return cli_campaign(args.claim, args.cases, args.workers, args.scheduler, args.seed, args.out, args.json,
                        emit_json, spec_text=spec_text)


def _campaign_spec(args: argparse.Namespace) -> str | None:
    """``campaign CLAIM --spec SPEC``: the validated spec (with ``--set``) as TOML text for the workers."""
    if not getattr(args, "spec", None):
        return None
    from gpc_verify.inputs.spec import dump_spec, load_spec
    from gpc_verify.search.attack import check_claim
    from gpc_verify.search.campaign import _property

    _property(args.claim)  # an unknown claim names the field before the spec is read
    spec = load_spec(args.spec, overrides=overrides(args))
    check_claim(spec, args.claim, "claim")
    return dump_spec(spec)


def referee_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify referee``."""
    p.add_argument("--out", metavar="FILE", help="write the report here (a new file; default: stdout)")
    p.add_argument("--force", action="store_true", help="replace an existing --out file")
    p.add_argument("--from", dest="report", metavar="REPORT_JSON",
                    help="build it from this report.json (default: reports/report.json when it was made by this "
                         "version with the same profile and seed, else a new ledger run)")
    p.add_argument("--format", choices=("md", "tex"), default="md",
                    help="md: Markdown (default); tex: a LaTeX document that compiles on its own")
    run_options(p)


def cmd_referee(args: argparse.Namespace) -> int:
    from gpc_verify.report.assemble import read_report_json
    from gpc_verify.report.build import run_for_referee
    from gpc_verify.report.referee_render import cli_referee

    return cli_referee(Path(args.out) if args.out else None, Path(args.report) if args.report else None,
                       args.profile, args.seed, args.format, force=args.force, run=run_for_referee,
                       read=read_report_json)


def explain_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify explain``."""
    p.add_argument("id", help="an obligation id (T1.consensus) or a finding id (F-T1.V-continuity)")
    p.add_argument("--from", dest="report", metavar="REPORT_JSON",
                    help="look the id up in an existing report.json instead of running the ledger")
    run_options(p)


def cmd_explain(args: argparse.Namespace) -> int:
    from gpc_verify.cli.explain import cli_explain

    return cli_explain(args.id, Path(args.report) if args.report else None, args.profile, args.seed)
