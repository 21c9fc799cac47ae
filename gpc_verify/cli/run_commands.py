"""The subcommands of ``gpc-verify`` that run one system: ``design`` (Theorems 1-2, Corollaries 1-2,
or an audit of given gains), ``simulate`` (protocol (2)), ``check`` (what the suite guarantees for a
spec), ``boundary`` (where consensus holds under the reset rule) and ``check-certificate`` (an exact
certificate re-checked). Each command is a pair: its arguments (``*_arguments``) and its run
(``cmd_*``), registered in :data:`gpc_verify.cli.main.COMMAND_TABLE`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gpc_verify.cli.help import SPEC_ARG
from gpc_verify.cli.options import (
    CSV_FILES,
    add_limit_flags,
    add_set_flag,
    emit_json,
    limits,
    overrides,
)
from gpc_verify.core.errors import GpcError, SpecError
from gpc_verify.inputs.method import Method


def design_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify design``."""
    p.add_argument("spec", help=SPEC_ARG)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (full precision)")
    p.add_argument("--certify", metavar="FILE",
                   help="write an exact rational certificate of the design to FILE (a new file), re-checked by "
                        "check-certificate; Riccati-equation designs (Theorems 1-2) certify a strict variant")
    p.add_argument("--export", metavar="FILE",
                   help="write K_u, K_w, R, gamma, epsilon (MATLAB names) to FILE (a new file): .mat, .npz or .json")
    add_set_flag(p)
    add_limit_flags(p)


def cmd_design(args: argparse.Namespace) -> int:
    from gpc_verify.inputs.limits import check_design
    from gpc_verify.inputs.spec import load_spec

    lim = limits(args)
    spec = load_spec(args.spec, limits=lim, overrides=overrides(args))  # validate before importing the solvers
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
        emit_json(out)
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
    """The guarantee summary of ``design`` (:func:`gpc_verify.report.check_result.brief`), without simulating."""
    from gpc_verify.report.check_result import brief

    res = _check_result(spec, design)
    return None if res is None else brief(res)


def simulate_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify simulate``."""
    p.add_argument("spec", help=SPEC_ARG)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (full precision)")
    p.add_argument("--csv", metavar="DIR", help="also write the sampled trajectories as CSV files into DIR")
    p.add_argument("--plot", metavar="DIR",
                   help="also write the disagreement and weights, V and J figures (SVG and PNG) into DIR")
    p.add_argument("--allow-failed-design", action="store_true",
                   help="simulate even when the design fails its checks (refused otherwise, exit 1); the "
                        "output then says so")
    add_set_flag(p)
    add_limit_flags(p)


def cmd_simulate(args: argparse.Namespace) -> int:
    from gpc_verify.inputs.limits import check_simulation
    from gpc_verify.inputs.spec import load_spec

    lim = limits(args)
    spec = load_spec(args.spec, limits=lim, overrides=overrides(args))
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
        from gpc_verify.report.check_result import brief, run_verdicts, run_verdicts_text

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
        emit_json(out)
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


def check_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify check``."""
    p.add_argument("spec", help=SPEC_ARG)
    p.add_argument("--json", action="store_true",
                    help='one JSON object: {"spec", "design", "guarantees": [...], "boundary"}')
    p.add_argument("--no-simulate", action="store_true",
                    help="decide from the exact certificate, the proved statements and the period map only")
    add_set_flag(p)
    add_limit_flags(p)


def cmd_check(args: argparse.Namespace) -> int:
    """``gpc-verify check SPEC [--json] [--no-simulate]``: one verdict per guarantee of the user's
    system (:mod:`gpc_verify.report.system_check`); exit 0 when all are guaranteed, 1 otherwise, 2 on bad input."""
    from gpc_verify.inputs.limits import check_design, check_simulation
    from gpc_verify.inputs.spec import load_spec

    lim = limits(args)
    spec = load_spec(args.spec, limits=lim, overrides=overrides(args))
    check_design(spec, lim)
    if spec.can_simulate and not args.no_simulate:
        check_simulation(spec, lim)
    from gpc_verify.report.system_check import check_run
    from gpc_verify.run.pipeline import SpecRun

    res = check_run(SpecRun(str(spec.source), "", spec), simulate=not args.no_simulate)
    if overrides(args):
        res.notes.append("checked with --set " + " --set ".join(overrides(args)) + " applied to the spec file")
    if args.json:
        emit_json(res.to_json())
    else:
        print(res.text())
    return res.exit_code


def boundary_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify boundary``."""
    p.add_argument("spec", help=SPEC_ARG)
    p.add_argument("--parameter", required=True, choices=("gamma", "dwell", "epsilon"),
                    help="the parameter whose consensus threshold is searched")
    p.add_argument("--range", nargs=2, type=float, metavar=("LO", "HI"), help="search range of the parameter")
    p.add_argument("--tolerance", type=float, default=1e-6, help="relative width of the final bracket")
    p.add_argument("--check", action="store_true",
                    help="simulate the adaptive system just inside and just outside the threshold")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (full precision)")
    p.add_argument("--plot", metavar="FILE", help="write radius vs parameter (PNG or SVG; a new file)")
    p.add_argument("--force", action="store_true", help="replace an existing --plot file")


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
        emit_json(res.to_json())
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


def check_certificate_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``gpc-verify check-certificate``."""
    p.add_argument("file", help="certificate file (JSON) written by the suite")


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
