"""Command line: ``gpc-verify {design,simulate,ledger,falsify,boundary,campaign,reproduce,report,referee,
explain,check-certificate}``. Help texts live in :mod:`gpc_verify.cli.help`, the tables in
:mod:`gpc_verify.cli.console`.

Exit status: 0 success; 1 no design exists / a check failed / could not produce output;
2 bad input (a message naming the field, never a traceback).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gpc_verify.core.errors import DesignError, GpcError, SpecError
from gpc_verify.core.outputs import default_output_dir
from gpc_verify.inputs.method import Method

DEFAULT_SEED = 20261214


def _emit_json(obj: Any) -> None:
    from gpc_verify.core.verdict import jsonable

    sys.stdout.write(json.dumps(jsonable(obj), indent=2, allow_nan=False) + "\n")


# --------------------------------------------------------------------------------------
# design
# --------------------------------------------------------------------------------------


def _limits(args: argparse.Namespace) -> Any:
    """The resource limits of this run: the defaults of :mod:`gpc_verify.inputs.limits`, raised by flags."""
    from gpc_verify.inputs.limits import DEFAULT

    return DEFAULT.updated(max_intervals=args.max_intervals, max_memory=args.max_memory,
                           max_steps=args.max_steps, max_agents=args.max_agents, max_dim=args.max_dim)


def _add_limit_flags(p: argparse.ArgumentParser) -> None:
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


CSV_FILES = ("trajectory.csv", "weights.csv", "lyapunov_jumps.csv")
"""The files ``simulate --csv DIR`` writes (:meth:`gpc_verify.run.sim_result.SimResult.write_csv`)."""


def _check_new_output(path: Path, option: str, *, directory: bool = False) -> None:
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


def cmd_design(args: argparse.Namespace) -> int:
    from gpc_verify.inputs.limits import check_design
    from gpc_verify.inputs.spec import load_spec

    lim = _limits(args)
    spec = load_spec(args.spec, limits=lim, overrides=_overrides(args))  # validate before importing the solvers
    check_design(spec, lim)
    if getattr(args, "certify", None):
        from gpc_verify.core.outputs import check_destination

        check_destination(Path(args.certify), "--certify")
    if getattr(args, "export", None):
        from gpc_verify.design.export import check_export_path

        check_export_path(Path(args.export))
    from gpc_verify.design.methods import design_for_spec

    design = design_for_spec(spec)
    cert_summary = None
    if args.json or args.certify:
        cert_summary = _certify(spec, design, Path(args.certify) if args.certify else None)
    guarantees = _guarantees(spec, design)
    if args.json:
        out = design.to_json()
        if spec.lipschitz_check is not None:
            out["lipschitz_check"] = spec.lipschitz_check
        out["certificate"] = cert_summary
        out["guarantees"] = guarantees
        _emit_json(out)
    else:
        from gpc_verify.cli.console import console, print_design

        print_design(console(), spec, design)
        if cert_summary is not None:
            print(f"exact certificate of the theorem's hypotheses: {cert_summary['status']}"
                  + (f", written to {cert_summary['file']}" if cert_summary["file"] else "")
                  + (f" ({cert_summary['reason']})" if cert_summary.get("reason") else ""))
        if guarantees is not None:
            print(f"guarantees: {guarantees['summary']}")
    if not design.ok:
        failed = [c.name for c in design.checks if not c.passed]
        print(f"design has failing checks: {', '.join(failed) or 'no certificate'}", file=sys.stderr)
        return 1
    if getattr(args, "export", None):
        from gpc_verify.design.export import export_design

        print(f"gains written to {export_design(design, Path(args.export))}", file=sys.stderr)
    if args.certify and (cert_summary is None or cert_summary["file"] is None):
        print(f"no exact certificate written: {(cert_summary or {}).get('reason', 'not proved')}", file=sys.stderr)
        return 1
    return 0


def _certify(spec: Any, design: Any, path: Path | None) -> dict[str, Any]:
    """The ``certificate`` entry of ``design --json``: ``{status, file, claims, ...}``; writes the
    certificate to ``path`` (a new file) when it is proved."""
    from gpc_verify.exact.design_certificate import certify_spec_design, write_certificate

    try:
        cert, summary = certify_spec_design(spec, design)
    except GpcError as exc:          # e.g. no variables to certify (an audit without certificate R)
        return {"status": "inconclusive", "file": None, "claims": [], "reason": str(exc)}
    summary["file"] = None
    if path is not None and summary["status"] == "proved":
        summary["file"] = str(write_certificate(cert, path))
    return summary


# --------------------------------------------------------------------------------------
# simulate
# --------------------------------------------------------------------------------------


def cmd_simulate(args: argparse.Namespace) -> int:
    from gpc_verify.inputs.limits import check_simulation
    from gpc_verify.inputs.spec import load_spec

    lim = _limits(args)
    spec = load_spec(args.spec, limits=lim, overrides=_overrides(args))
    spec.require_simulation()  # before importing the solvers (fast failure on bad input)
    check_simulation(spec, lim)
    if args.csv:
        from gpc_verify.core.outputs import check_directory_destination

        check_directory_destination(Path(args.csv), CSV_FILES, "--csv")
    if getattr(args, "plot", None):
        _check_plot_dir(Path(args.plot))
    from gpc_verify.run.pipeline import SpecRun
    from gpc_verify.search.refutes import decide_refutations

    run = SpecRun("<spec>", "", spec)   # what simulate_spec runs, with the design checked first
    design = run.design
    failed_checks = [c.name for c in design.checks if not c.passed]
    if failed_checks and not args.allow_failed_design:
        print(f"error: the design fails its checks ({', '.join(failed_checks)}): J*, V and the theorem's "
              "guarantees do not apply; simulate it anyway with --allow-failed-design", file=sys.stderr)
        return 1
    res = run.simulation
    out = res.to_json()
    checked = _check_result(spec, design, res)
    out["design_method"] = design.method
    if design.method == Method.GIVEN:
        out["certificate_note"] = ("J*_{x(0)} uses the audit's certificate R" if design.R is not None
                                   else "no certificate R exists: J*_{x(0)} and V are not available")
    refutations = decide_refutations(spec, design, res)
    if refutations:
        out["refutes"] = refutations
    if failed_checks:
        out["design_failed_checks"] = failed_checks
        out["warning"] = (f"simulated with a design that fails its checks ({', '.join(failed_checks)}) "
                          "(--allow-failed-design): J*, V and the theorem's guarantees do not apply")
    verdict_lines: list[str] = []
    if checked is not None:
        from gpc_verify.report.system_check import brief, run_verdicts, run_verdicts_text

        out["verdicts"] = run_verdicts(checked)
        out["guarantees"] = brief(checked)
        verdict_lines = run_verdicts_text(out["verdicts"]) + [f"guarantees: {out['guarantees']['summary']}"]
    if args.csv:
        from gpc_verify.core.outputs import write_files_atomic

        write_files_atomic(Path(args.csv), CSV_FILES, res.write_csv, "--csv")
    if getattr(args, "plot", None):
        from gpc_verify.report.figures import run_figures, write_figures

        written = write_figures(run_figures(res, spec.title or Path(str(spec.source)).stem), Path(args.plot))
        print(f"figures written: {', '.join(str(p) for p in written)}", file=sys.stderr)
    if args.json:
        _emit_json(out)
    else:
        from gpc_verify.cli.console import console, print_simulation

        print_simulation(console(), spec, out, refutations)
        for line in verdict_lines:
            print(line)
        if failed_checks:
            print(f"warning: {out['warning']}")
    return 0


PLOT_FIGURES = ("disagreement_weights", "lyapunov", "cost")
"""The figures ``simulate --plot DIR`` writes, each as SVG and PNG (:func:`gpc_verify.report.figures.run_figures`)."""


def _check_plot_dir(path: Path) -> None:
    """Refuse a ``--plot`` directory that is a file or already holds one of the figure files."""
    if path.exists() and not path.is_dir():
        raise SpecError("--plot", f"{path} exists and is not a directory")
    taken = [f"{n}.{e}" for n in PLOT_FIGURES for e in ("svg", "png") if (path / f"{n}.{e}").exists()]
    if taken:
        raise SpecError("--plot", f"{path / taken[0]} exists; choose a new directory (nothing is overwritten)")


def _check_result(spec: Any, design: Any, sim: Any = None) -> Any:
    """The :mod:`gpc_verify.report.system_check` verdicts of a spec (with the caller's design and run), or None when
    they cannot be computed for it (the design or simulation output is still printed)."""
    from gpc_verify.report.system_check import check_run
    from gpc_verify.run.pipeline import SpecRun

    try:
        return check_run(SpecRun(str(spec.source), "", spec), simulate=False if sim is None else True,
                         design=design, sim=sim)
    except (GpcError, ValueError):  # numpy's LinAlgError is a ValueError
        return None


def _guarantees(spec: Any, design: Any) -> dict[str, Any] | None:
    """The guarantee summary of ``design`` (:func:`gpc_verify.report.system_check.brief`), without simulating."""
    from gpc_verify.report.system_check import brief

    res = _check_result(spec, design)
    return None if res is None else brief(res)


# --------------------------------------------------------------------------------------
# ledger / falsify / reproduce / report / certificates
# --------------------------------------------------------------------------------------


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
        _emit_json({"profile": args.profile, "seed": args.seed,
                    "obligations": [r.to_json() for r in results],
                    "summary": summarize(results)})
        return 0
    from gpc_verify.cli.console import console, print_ledger

    print_ledger(console(), results, summarize(results))
    if args.id:  # one line per requested obligation: what a reproduction command is checked against
        for r in results:
            print(f"{r.obligation.id}: {r.outcome.verdict.value.upper()}")
    return 0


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
    if args.budget < 1:
        raise SpecError("--budget", f"must be >= 1, got {args.budget}")
    out = Path(args.out) if args.out else None
    if out is None:
        out = default_output_dir() / f"counterexample_{args.claim}_seed{args.seed}.toml"
        print(f"counterexample file (if one is found): {out} (choose another with --out)", file=sys.stderr)
    _check_new_output(out, "--out")
    res = falsify(args.claim, budget=args.budget, seed=args.seed, out=out)
    print_falsify(console(), CLAIMS[args.claim], res, args.seed)
    return 0


def cmd_falsify_spec(args: argparse.Namespace) -> int:
    """``gpc-verify falsify --spec SPEC [--claim CLAIM]``: attack the user's own system, its agent,
    design and graphs fixed, over switching signals (dwell >= the spec's) and initial states
    (:mod:`gpc_verify.search.attack`). Exit 0 either way (a counterexample is a finding), 2 for bad input."""
    from gpc_verify.inputs.spec import load_spec

    if args.claim is not None and args.claim_opt is not None and args.claim != args.claim_opt:
        raise SpecError("--claim", f"two claims given: {args.claim!r} and {args.claim_opt!r}")
    claim = args.claim_opt or args.claim or "consensus"
    if args.budget < 1:
        raise SpecError("--budget", f"must be >= 1, got {args.budget}")
    spec = load_spec(args.spec, overrides=_overrides(args))
    out = Path(args.out) if args.out else None
    if out is None:
        out = default_output_dir() / f"counterexample_{Path(str(spec.source)).stem}_{claim}_seed{args.seed}.toml"
        print(f"counterexample file (if one is found): {out} (choose another with --out)", file=sys.stderr)
    _check_new_output(out, "--out")
    from gpc_verify.cli.console import console, print_falsify
    from gpc_verify.search.attack import falsify_spec
    from gpc_verify.search.margins import CLAIMS

    res = falsify_spec(spec, claim, budget=args.budget, seed=args.seed, out=out)
    search = res.details.get("search", {})
    print(f"system: {spec.title or spec.source}; kept: {search.get('fixed')}; searched: {search.get('searched')}")
    print_falsify(console(), CLAIMS[claim], res, args.seed)
    if res.path is not None:
        print(f"re-decide: gpc-verify check {res.path}   |   gpc-verify simulate {res.path}")
    return 0


def cmd_explain(args: argparse.Namespace) -> int:
    from gpc_verify.cli.explain import cli_explain

    return cli_explain(args.id, Path(args.report) if args.report else None, args.profile, args.seed)


def cmd_referee(args: argparse.Namespace) -> int:
    from gpc_verify.report.html import read_report_json, run_for_referee
    from gpc_verify.report.referee import cli_referee

    return cli_referee(Path(args.out) if args.out else None, Path(args.report) if args.report else None,
                       args.profile, args.seed, args.format, force=args.force, run=run_for_referee,
                       read=read_report_json)


def cmd_reproduce(args: argparse.Namespace) -> int:
    from gpc_verify.report.reproduce import reproduce

    rep = reproduce(profile=args.profile, seed=args.seed, figures_dir=Path(args.figures) if args.figures else None)
    if args.json:
        _emit_json(rep.to_json(include_svg=False))
    else:
        print(rep.table())
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from gpc_verify.report.html import main_report

    specs = [Path(s) for s in args.spec] or None
    return main_report(specs, Path(args.out), args.profile, args.seed, workers=args.workers,
                       scheduler=args.scheduler, report_json=Path(args.report) if args.report else None,
                       rerun=args.rerun)


def cmd_campaign(args: argparse.Namespace) -> int:
    from gpc_verify.search.campaign import cli_campaign

    spec_text = _campaign_spec(args)
    return cli_campaign(args.claim, args.cases, args.workers, args.scheduler, args.seed, args.out, args.json,
                        _emit_json, spec_text=spec_text)


def _campaign_spec(args: argparse.Namespace) -> str | None:
    """``campaign CLAIM --spec SPEC``: the validated spec (with ``--set``) as TOML text for the workers."""
    if not getattr(args, "spec", None):
        return None
    from gpc_verify.inputs.spec import dump_spec, load_spec
    from gpc_verify.search.attack import check_claim
    from gpc_verify.search.campaign import _property

    _property(args.claim)  # an unknown claim names the field before the spec is read
    spec = load_spec(args.spec, overrides=_overrides(args))
    check_claim(spec, args.claim, "claim")
    return dump_spec(spec)


def _add_dask_options(sp: argparse.ArgumentParser, default_workers: int | None) -> None:
    """``--workers K`` / ``--scheduler ADDRESS``: run independent tasks on Dask distributed. Without a
    default (``None``) the command picks the available cores, capped at its number of tasks."""
    sp.add_argument("--workers", type=int, default=default_workers, metavar="K",
                    help="worker processes of an embedded Dask LocalCluster"
                         + (" (default: the available cores, capped at the number of independent tasks; "
                            "1 runs everything in this process)" if default_workers is None
                            else f" (default {default_workers})"))
    sp.add_argument("--scheduler", metavar="ADDRESS", default=None,
                    help="address of an existing Dask scheduler (e.g. tcp://host:8786) instead of a LocalCluster")


def cmd_check_certificate(args: argparse.Namespace) -> int:
    """Re-check a certificate file exactly: prints one line; exit ``0`` valid, ``1`` invalid (the
    failing claim is named), ``2`` unreadable or bad format (a message, never a traceback)."""
    from gpc_verify.exact.certificates import check_certificate

    path = Path(args.file)
    try:
        out = check_certificate(path)
    except Exception as e:  # the CLI must never show a traceback
        print(f"error: cannot check certificate {path}: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    status = out.evidence.details.get("status")
    if status == "valid":
        print(f"valid: {path}: {out.summary}")
        return 0
    if status == "invalid":
        print(f"invalid: {path}: {out.summary}")
        return 1
    print(f"error: {path}: {out.summary}", file=sys.stderr)
    return 2


def cmd_boundary(args: argparse.Namespace) -> int:
    from gpc_verify.inputs.spec import load_spec

    spec = load_spec(args.spec)
    spec.require_simulation()
    lo = hi = None
    if args.range is not None:
        lo, hi = args.range
    from gpc_verify.search.boundary import boundary, plot_boundary

    if args.plot:
        from gpc_verify.core.outputs import check_destination

        check_destination(Path(args.plot), "--plot", force=args.force)
    res = boundary(spec, args.parameter, lo, hi, tolerance=args.tolerance, check=args.check)
    if args.plot:
        from gpc_verify.core.outputs import atomic_path

        with atomic_path(Path(args.plot), "--plot", force=args.force) as tmp:
            plot_boundary(res, tmp, title=spec.title)
    if args.json:
        _emit_json(res.to_json())
    else:
        print(f"{spec.title or spec.source}")
        print(f"  parameter: {res.parameter}  (spec value {res.value_in_spec:g}, radius {res.radius_in_spec:.6g})")
        print(f"  criterion: {res.criterion}")
        print(f"  linearization: {res.linearization}" + ("  (x0-dependent: see --json x0_samples)"
                                                         if res.x0_dependent else ""))
        if res.threshold is None:
            print("  no threshold in the range")
        else:
            print(f"  threshold: {res.threshold:.8g} (relative tolerance {res.tolerance:g}); radius there "
                  f"{res.radius_at_threshold:.8g}; consensus holds {res.side} the threshold")
        if res.checks:
            for side in ("inside", "outside"):
                c = res.checks[side]
                factor = c.get("window_factor")
                span = (f" x{factor:.3g} over {c['periods']} periods from t = {c['window'][0]:.4g}"
                        if factor is not None else "")
                print(f"  simulation {side} ({res.parameter} = {c['value']:.6g}, h = {c['horizon']:g}): "
                      f"{c['trend']} of the disagreement envelope{span}, agrees: {c['agrees']}")
        for n in res.notes:
            print(f"  note: {n}")
    return 0


def _overrides(args: argparse.Namespace) -> list[str]:
    """The ``--set SECTION.KEY=VALUE`` changes of this run (applied to the spec before validation)."""
    return list(getattr(args, "set", None) or [])


def _add_set_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="change one value of the spec for this run (repeatable), e.g. --set design.gamma=3 "
                        "--set protocol.reset=hold; validated like the file")


def cmd_check(args: argparse.Namespace) -> int:
    """``gpc-verify check SPEC [--json] [--no-simulate]``: one verdict per guarantee of the user's
    system (:mod:`gpc_verify.report.system_check`); exit 0 when all are guaranteed, 1 otherwise, 2 on bad input."""
    from gpc_verify.inputs.limits import check_design, check_simulation
    from gpc_verify.inputs.spec import load_spec

    lim = _limits(args)
    spec = load_spec(args.spec, limits=lim, overrides=_overrides(args))
    check_design(spec, lim)
    if spec.can_simulate and not args.no_simulate:
        check_simulation(spec, lim)
    from gpc_verify.report.system_check import check_run
    from gpc_verify.run.pipeline import SpecRun

    res = check_run(SpecRun(str(spec.source), "", spec), simulate=not args.no_simulate)
    if _overrides(args):
        res.notes.append("checked with --set " + " --set ".join(_overrides(args)) + " applied to the spec file")
    if args.json:
        _emit_json(res.to_json())
    else:
        print(res.text())
    return res.exit_code


def _sub(sub: Any, name: str) -> argparse.ArgumentParser:
    from gpc_verify.cli.help import COMMANDS

    h = COMMANDS[name]
    return sub.add_parser(name, help=h["help"], description=h["description"], epilog=h["epilog"],
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def _run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", choices=("ci", "thorough"), default="ci",
                   help="ci: fast, fixed cases (default); thorough: many more random cases")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED,
                   help=f"run seed: every random check draws from it (default {DEFAULT_SEED})")


def build_parser() -> argparse.ArgumentParser:
    from gpc_verify.cli.help import PROGRAM, PROGRAM_EPILOG, SPEC_ARG

    p = argparse.ArgumentParser(prog="gpc-verify", description=PROGRAM, epilog=PROGRAM_EPILOG,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    from gpc_verify import __version__

    p.add_argument("--version", action="version", version=f"gpc-verify {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    d = _sub(sub, "design")
    d.add_argument("spec", help=SPEC_ARG)
    d.add_argument("--json", action="store_true", help="one JSON object on stdout (full precision)")
    d.add_argument("--certify", metavar="FILE",
                   help="write an exact rational certificate of the design to FILE (a new file), re-checked by "
                        "check-certificate; Riccati-equation designs (Theorems 1-2) certify a strict variant")
    d.add_argument("--export", metavar="FILE",
                   help="write K_u, K_w, R, gamma, epsilon (MATLAB names) to FILE (a new file): .mat, .npz or .json")
    _add_set_flag(d)
    _add_limit_flags(d)
    d.set_defaults(fn=cmd_design)

    s = _sub(sub, "simulate")
    s.add_argument("spec", help=SPEC_ARG)
    s.add_argument("--json", action="store_true", help="one JSON object on stdout (full precision)")
    s.add_argument("--csv", metavar="DIR", help="also write the sampled trajectories as CSV files into DIR")
    s.add_argument("--plot", metavar="DIR",
                   help="also write the disagreement and weights, V and J figures (SVG and PNG) into DIR")
    s.add_argument("--allow-failed-design", action="store_true",
                   help="simulate even when the design fails its checks (refused otherwise, exit 1); the "
                        "output then says so")
    _add_set_flag(s)
    _add_limit_flags(s)
    s.set_defaults(fn=cmd_simulate)

    lg = _sub(sub, "ledger")
    lg.add_argument("--json", action="store_true", help="every obligation with its evidence, as JSON")
    _run_options(lg)
    lg.add_argument("--only", metavar="PREFIX", help="only obligations whose id starts with PREFIX")
    _add_dask_options(lg, None)
    lg.add_argument("--id", metavar="ID", action="append",
                    help="only the obligation with exactly this id (repeatable)")
    lg.set_defaults(fn=cmd_ledger)

    f = _sub(sub, "falsify")
    f.add_argument("claim", nargs="?", help="the claim to attack (names: --list)")
    f.add_argument("--list", action="store_true", help="list the claims with where the paper states them")
    f.add_argument("--budget", type=int, default=200, help="number of evaluations (default 200)")
    f.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"search seed (default {DEFAULT_SEED})")
    f.add_argument("--out", metavar="PATH",
                   help="where to write a counterexample spec (a new file; default "
                        "$GPC_VERIFY_OUT or ~/.cache/gpc-verify/counterexample_<claim>_seed<seed>.toml)")
    f.add_argument("--spec", metavar="SPEC",
                   help="attack your own system: keep its agent, design and graphs, search the switching signal "
                        "(dwell >= the spec's) and x0")
    f.add_argument("--claim", dest="claim_opt", metavar="CLAIM",
                   help="with --spec: the claim to attack (default consensus)")
    _add_set_flag(f)
    f.set_defaults(fn=cmd_falsify)

    r = _sub(sub, "reproduce")
    r.add_argument("--json", action="store_true", help="the rows, distribution and conclusions as JSON")
    _run_options(r)
    r.add_argument("--figures", metavar="DIR", default="reports/figures",
                   help="where the SVG and PNG figures are written (default reports/figures)")
    r.set_defaults(fn=cmd_reproduce)

    rp = _sub(sub, "report")
    rp.add_argument("spec", nargs="*", help="your own spec files, added to the report (optional)")
    rp.add_argument("--out", default="reports", help="output directory (default reports)")
    rp.add_argument("--from", dest="report", metavar="REPORT_JSON",
                    help="reuse the paper's results (ledger, Section V, findings) of this report.json; with SPEC "
                         "files and no --from, OUT/report.json or reports/report.json is reused when it was made by "
                         "this version with the same profile and seed")
    rp.add_argument("--rerun", action="store_true",
                    help="run the paper's ledger and reproduction again even when a matching report.json exists")
    _run_options(rp)
    _add_dask_options(rp, None)
    rp.set_defaults(fn=cmd_report)

    bd = _sub(sub, "boundary")
    bd.add_argument("spec", help=SPEC_ARG)
    bd.add_argument("--parameter", required=True, choices=("gamma", "dwell", "epsilon"),
                    help="the parameter whose consensus threshold is searched")
    bd.add_argument("--range", nargs=2, type=float, metavar=("LO", "HI"), help="search range of the parameter")
    bd.add_argument("--tolerance", type=float, default=1e-6, help="relative width of the final bracket")
    bd.add_argument("--check", action="store_true",
                    help="simulate the adaptive system just inside and just outside the threshold")
    bd.add_argument("--json", action="store_true", help="one JSON object on stdout (full precision)")
    bd.add_argument("--plot", metavar="FILE", help="write radius vs parameter (PNG or SVG; a new file)")
    bd.add_argument("--force", action="store_true", help="replace an existing --plot file")
    bd.set_defaults(fn=cmd_boundary)

    cp = _sub(sub, "campaign")
    cp.add_argument("claim", help="a falsifier property (see `falsify --list`)")
    cp.add_argument("--cases", type=int, default=100, help="number of random cases (default 100)")
    _add_dask_options(cp, 2)
    cp.add_argument("--seed", type=int, default=DEFAULT_SEED, help="campaign seed; case i uses (seed, i)")
    cp.add_argument("--out", metavar="DIR", default=None,
                    help="directory for the shrunk counterexample specs (default campaign-CLAIM-SEED under "
                         "$GPC_VERIFY_OUT or ~/.cache/gpc-verify)")
    cp.add_argument("--json", action="store_true")
    cp.add_argument("--spec", metavar="SPEC",
                    help="the cases are your system's: its agent, design and graphs, a drawn switching signal "
                         "(dwell >= the spec's) and x0")
    _add_set_flag(cp)
    cp.set_defaults(fn=cmd_campaign)

    rf = _sub(sub, "referee")
    rf.add_argument("--out", metavar="FILE", help="write the report here (a new file; default: stdout)")
    rf.add_argument("--force", action="store_true", help="replace an existing --out file")
    rf.add_argument("--from", dest="report", metavar="REPORT_JSON",
                    help="build it from this report.json (default: reports/report.json when it was made by this "
                         "version with the same profile and seed, else a new ledger run)")
    rf.add_argument("--format", choices=("md", "tex"), default="md",
                    help="md: Markdown (default); tex: a LaTeX document that compiles on its own")
    _run_options(rf)
    rf.set_defaults(fn=cmd_referee)

    ex = _sub(sub, "explain")
    ex.add_argument("id", help="an obligation id (T1.consensus) or a finding id (F-T1.V-continuity)")
    ex.add_argument("--from", dest="report", metavar="REPORT_JSON",
                    help="look the id up in an existing report.json instead of running the ledger")
    _run_options(ex)
    ex.set_defaults(fn=cmd_explain)

    ck = _sub(sub, "check")
    ck.add_argument("spec", help=SPEC_ARG)
    ck.add_argument("--json", action="store_true",
                    help='one JSON object: {"spec", "design", "guarantees": [...], "boundary"}')
    ck.add_argument("--no-simulate", action="store_true",
                    help="decide from the exact certificate, the proved statements and the period map only")
    _add_set_flag(ck)
    _add_limit_flags(ck)
    ck.set_defaults(fn=cmd_check)

    c = _sub(sub, "check-certificate")
    c.add_argument("file", help="certificate file (JSON) written by the suite")
    c.set_defaults(fn=cmd_check_certificate)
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
