"""The HTML verification report (``gpc-verify report``) and its JSON twin.

Three layers, each usable alone:

* :func:`collect_report_data` runs the ledger, the Section V reproduction and every user spec
  (design, certificate, simulation, figures) and assembles one plain-JSON ``dict``;
* :func:`render_report` validates that dict against ``schemas/report.schema.json``, renders
  ``templates/report.html.j2`` and writes ``index.html`` and ``report.json`` atomically;
* :func:`main_report` is the CLI entry: a progress bar on a terminal, exit code 0 whenever the
  report was produced (whatever the verdicts), 2 for a bad spec file, 1 when the report could not
  be produced for any other reason (the reason printed, no traceback).

The HTML is one self-contained file: inline CSS and SVG, math as MathML converted offline with
``latex2mathml`` (browsers render it natively), no script or style loaded from anywhere.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, TextIO

import jinja2
import jsonschema
import numpy as np
from markupsafe import Markup

from gpc_verify.claims import ledger as _ledger
from gpc_verify.claims.registry import registry, schema_enums
from gpc_verify.core.verdict import Check, Verdict, check_le, jsonable
from gpc_verify.inputs.method import RICCATI_METHODS, Method
from gpc_verify.report import findings as _findings
from gpc_verify.report.htmlfilters import (
    VERDICT_MARKS,
    _unique_id,
    compact,
    fmt_num,
    inline_kv,
    inline_svg,
    is_flat_mapping,
    is_matrix,
    is_records,
    is_scalar,
    mathml,
    matrix_mathml,
    obligation_anchor,
    record_columns,
    solver_label,
    to_json_text,
    verdict_class,
)
from gpc_verify.report.provenance import PACKAGES, _now, _solver_row, _version, git_state, provenance  # noqa: F401
from gpc_verify.run import pipeline
from gpc_verify.run.pipeline import SpecRun

SCHEMA_VERSION = 1
TITLE = "gpc_verify verification report"

"""Distributions whose versions the provenance section records (the first ten are required)."""

VERDICTS = tuple(v.value for v in Verdict)
REPRO_VERDICTS = ("reproduced", "consistent", "not reproducible", "contradicted")
LEDGER_FINDING_VERDICTS = ("refuted", "inconclusive")
REPRO_FINDING_VERDICTS = ("contradicted", "not reproducible")
SECTION_IDS = ("summary", "findings", "limits", "graphs", "referee", "ledger", "reproduction", "specs",
               "certificates", "provenance")
"""The ``id`` of every top-level section of ``index.html`` (the tests look for each)."""

RECONSTRUCTION_NOTICE = ("Fig. 1 is not in the paper's source; the topologies used are a documented "
                         "reconstruction.")

_HERE = Path(__file__).resolve().parent
SCHEMA_PATH = _HERE / "schemas" / "report.schema.json"
TEMPLATE_DIR = _HERE / "templates"


# --------------------------------------------------------------------------------------
# progress
# --------------------------------------------------------------------------------------


class Progress(Protocol):
    """Where :func:`collect_report_data` reports what it is doing.

    ``stage(name, total)`` opens a step (``total`` items, or ``None`` when unknown);
    ``step(item)`` reports one item of the current stage done or started.
    """

    def stage(self, name: str, total: int | None = None) -> None: ...

    def step(self, item: str) -> None: ...


class NullProgress:
    """A :class:`Progress` that says nothing (used off a terminal and in tests)."""

    def stage(self, name: str, total: int | None = None) -> None:
        pass

    def step(self, item: str) -> None:
        pass


class CallbackProgress:
    """A :class:`Progress` over a plain ``callback(message)`` (like ``run_ledger``'s)."""

    def __init__(self, callback: Callable[[str], None]) -> None:
        self._callback = callback
        self._stage = ""

    def stage(self, name: str, total: int | None = None) -> None:
        self._stage = name
        self._callback(name)

    def step(self, item: str) -> None:
        self._callback(f"{self._stage}: {item}")


# --------------------------------------------------------------------------------------
# data collection
# --------------------------------------------------------------------------------------


def _reproduction_json(profile: str, seed: int) -> dict[str, Any]:
    """Section V's reproduction as the report stores it (JSON values); also a task on Dask."""
    from gpc_verify.report.reproduce import reproduce

    return jsonable(reproduce(profile=profile, seed=seed).to_json())


def collect_report_data(specs: Sequence[Path] | None, profile: str, seed: int,
                        progress: Progress | Callable[[str], None] | None = None, *,
                        workers: int | None = None, scheduler: str | None = None,
                        out_dir: Path | None = None, ledger_entries: list[dict[str, Any]] | None = None,
                        reproduction: dict[str, Any] | None = None,
                        paper: PaperResults | None = None) -> dict[str, Any]:
    """Run every check the report shows and assemble its data (a plain-JSON ``dict``).

    Parameters
    ----------
    specs : sequence of Path or None
        User spec files (TOML) to design, certify and simulate; ``None`` or empty for none.
    profile : {"ci", "thorough"}
        Ledger and reproduction profile.
    seed : int
        Run seed, passed to the ledger and the reproduction and recorded in the provenance.
    progress : Progress or callable, optional
        Receives the stages and items as they run: a :class:`Progress`, or a plain
        ``callback(message)``.
    out_dir : Path, optional
        Where the report will be written: counterexample specs found by random searches are
        written there (``counterexamples/``) and the reproduction commands name them by path.
    ledger_entries, reproduction : optional
        Results of a ledger run (``ObligationResult.to_json()`` of every obligation) and of
        ``reproduce(...).to_json()`` made with the same profile and seed, reused instead of
        running them again.
    paper : PaperResults, optional
        The paper's results of an earlier report (:func:`find_paper_results`): its ledger,
        Section V reproduction, Section V certificates and the findings' figures are reused, only
        the user specs are run; ``meta["reused"]`` says what was reused and from where.

    Returns
    -------
    dict
        The report data, valid against ``schemas/report.schema.json``.

    A spec for which no design exists (``DesignError``, or a ``SpecError`` raised by the design such
    as an unstabilizable pair) is reported as such, with the message; a spec *file* that does not
    parse or validate stops the run.

    Raises
    ------
    gpc_verify.core.errors.SpecError
        A spec file is invalid (the message names the field).
    OSError
        A spec file cannot be read.
    """
    from gpc_verify.core.errors import SpecError
    from gpc_verify.inputs.spec import load_spec

    prog: Progress
    if progress is None:
        prog = NullProgress()
    elif hasattr(progress, "stage") and hasattr(progress, "step"):
        prog = progress
    else:
        prog = CallbackProgress(progress)
    t0 = time.perf_counter()
    started = _now()

    spec_paths = [Path(p) for p in (specs or [])]
    loaded = []
    for path in spec_paths:  # read every spec first: a bad file fails before the long runs
        try:
            loaded.append((path, load_spec(path)))
        except SpecError as exc:
            raise SpecError(exc.field, f"{exc.problem} (in {path})") from None

    # imported on use, after the specs are read: rendering a report does not need them
    from gpc_verify.inputs.spec import bundled_examples

    if paper is not None:
        ledger_entries, reproduction = paper.data["ledger"], paper.data["reproduction"]
        profile, seed = paper.data["meta"]["profile"], int(paper.data["meta"]["seed"])
    on_dask = scheduler is not None or (workers is not None and workers != 1)
    if ledger_entries is None and reproduction is None and on_dask:
        # the ledger's tasks and Section V's reproduction on one cluster: the reproduction is one more
        # independent task (a pure function of profile and seed), run beside the obligations
        from gpc_verify.claims.parallel import dask_client

        with dask_client(2 if workers is None else workers, scheduler, one_task_at_a_time=True) as client:
            pending = client.submit(_reproduction_json, profile, seed, pure=False)
            prog.stage("ledger", len(_ledger.load_obligations()))
            results = _ledger.run_ledger(profile=profile, seed=seed, progress=prog.step, client=client)
            prog.stage("reproduction (Section V)", None)
            reproduction = pending.result()
        ledger_entries = [r.to_json() for r in results]
    if ledger_entries is None:
        n_obligations = len(_ledger.load_obligations())
        prog.stage("ledger", n_obligations)
        results = _ledger.run_ledger(profile=profile, seed=seed, progress=prog.step, workers=workers,
                                     scheduler=scheduler)  # obligations on Dask when workers/scheduler is given
        ledger_entries = [r.to_json() for r in results]
    from gpc_verify.report.system_check import remember_ledger

    # "Your systems" rests its consensus guarantees on this run's verdicts of the suite's repairs
    remember_ledger(ledger_entries, "the report's ledger run" if paper is None else "the reused report's ledger")

    if reproduction is None:
        prog.stage("reproduction (Section V)", None)
        reproduction = _reproduction_json(profile, seed)

    certificates: list[dict[str, Any]] = []
    if paper is not None:
        certificates = [r for r in paper.data.get("certificates", []) if r.get("source") == "section V"]
    examples = [] if certificates else bundled_examples()
    if examples:
        prog.stage("certificates (Section V designs and audits)", len(examples))
    for path in examples:  # the designs and audits of Section V, from the bundled example specs
        prog.step(path.name)
        run = pipeline.run_file(path)
        certificates += certificate_rows(f"cert-sv-{path.stem}", f"Section V: {run.spec.title or path.stem}",
                                         "section V", run.spec, run.design, run)

    spec_entries: list[dict[str, Any]] = []
    if loaded:
        prog.stage("specs", len(loaded))
    used_ids: set[str] = set()
    for path, spec in loaded:
        prog.step(path.name)
        sid = _unique_id(f"spec-{path.stem}", used_ids)
        entry, rows = spec_entry(pipeline.SpecRun(str(path), "", spec), sid, path)
        certificates += rows
        spec_entries.append(entry)

    prog.stage("assembling report", None)
    run_seconds = round(time.perf_counter() - t0, 3)
    data = assemble_report_data(ledger_entries, reproduction, spec_entries, certificates,
                                profile=profile, seed=seed, run_seconds=run_seconds,
                                generated=started, spec_paths=[str(p) for p in spec_paths], out_dir=out_dir)
    if paper is not None:
        earlier = {f["id"]: f for f in paper.data.get("findings", [])}
        for f in data["findings"]:  # the same ledger gives the same findings: their figures are reused
            old = earlier.get(f["id"])
            if old is not None and "figures" in old:
                f["figures"] = old["figures"]
                if "figures_from" in old:
                    f["figures_from"] = old["figures_from"]
        data["meta"]["reused"] = paper.record()
    if any("figures" not in f for f in data["findings"]):
        prog.stage("figures of the findings", None)
        attach_finding_figures(data)
    return data


# --------------------------------------------------------------------------------------
# reusing the paper's results of an earlier report
# --------------------------------------------------------------------------------------


REUSED_PARTS = ("ledger", "Section V reproduction", "Section V certificates", "findings' figures")
"""What a report on user specs takes from an earlier report instead of running it again."""


@dataclass
class PaperResults:
    """The paper's results in an earlier ``report.json``, for a report on user specs.

    Attributes
    ----------
    data : dict
        That report's data.
    source : str
        Where it was read.
    problem : str or None
        Why it does not stand for a run of this suite with the requested profile and seed
        (:func:`gpc_verify.report.referee.reuse_problem`); ``None`` when it does. Only a file named
        by ``--from`` is used in spite of a problem.
    """

    data: dict[str, Any]
    source: str
    problem: str | None = None

    def record(self) -> dict[str, Any]:
        """``meta["reused"]`` of the new report: which results were reused and from where."""
        meta = self.data["meta"]
        return {"from": self.source, "generated": meta.get("generated"), "tool_version": meta.get("tool_version"),
                "git_commit": (self.data.get("provenance") or {}).get("git_commit") or "unknown",
                "profile": meta["profile"], "seed": int(meta["seed"]), "parts": list(REUSED_PARTS),
                "matches_this_run": self.problem is None, "problem": self.problem}

    def line(self) -> str:
        """The stderr line naming what is reused."""
        meta = self.data["meta"]
        text = (f"gpc-verify report: reusing the paper's results of {self.source} (made {meta.get('generated')} by "
                f"gpc_verify {meta.get('tool_version')}, profile {meta['profile']}, seed {meta['seed']}): "
                f"{', '.join(REUSED_PARTS)}; the ledger is not run again, only the spec files are")
        if self.problem is not None:
            text += f". Note: {self.problem}; its verdicts are that run's"
        return text


def find_paper_results(out_dir: Path, profile: str, seed: int, *, report_json: Path | None = None,
                       stream: Any = None) -> PaperResults | None:
    """The earlier report whose paper results a report on user specs reuses, or ``None``.

    ``report_json`` (``--from``) is used as given (a mismatch of version, profile or seed is
    said, not refused). Otherwise ``out_dir/report.json``, then ``reports/report.json`` of the
    current directory, are reused when :func:`gpc_verify.report.referee.reuse_problem` finds nothing
    against them (same package version and git commit, profile, seed and schema): the same
    decision as ``gpc-verify referee``'s. ``stream`` (default stderr) is told which file is used,
    or why none is.

    Raises
    ------
    gpc_verify.core.errors.SpecError
        ``--from``: the file cannot be read or is not a report.json.
    """
    from gpc_verify.core.errors import SpecError
    from gpc_verify.report.referee import DEFAULT_REPORT, ReportUnreadable, _read, reuse_problem

    stream = stream or sys.stderr
    if report_json is not None:
        try:
            data = _read(Path(report_json), read_report_json)
        except ReportUnreadable as exc:
            raise SpecError("--from", str(exc)) from None
        found = PaperResults(data, str(report_json), reuse_problem(data, profile, seed))
        print(found.line(), file=stream, flush=True)
        return found
    why: list[str] = []
    seen: set[Path] = set()
    for candidate in (Path(out_dir) / "report.json", DEFAULT_REPORT):
        key = candidate.resolve()
        if key in seen:
            continue
        seen.add(key)
        if not candidate.is_file():
            why.append(f"no {candidate}")
            continue
        try:
            data = _read(candidate, read_report_json)
        except ReportUnreadable as exc:
            why.append(str(exc))
            continue
        problem = reuse_problem(data, profile, seed)
        if problem is None:
            found = PaperResults(data, str(candidate))
            print(found.line(), file=stream, flush=True)
            return found
        why.append(f"{candidate} does not match this run: {problem}")
    print(f"gpc-verify report: {'; '.join(why)}; running the ledger and the Section V reproduction (profile "
          f"{profile}, seed {seed}; several minutes). The report.json written reuses them next time, as does "
          "--from FILE.", file=stream, flush=True)
    return None


def spec_entry(run: pipeline.SpecRun, sid: str, path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The "Your systems" entry of one user spec and its certificate rows, through the one pipeline
    (:class:`gpc_verify.run.pipeline.SpecRun`): the same design and the same run, reset rule and
    tolerances included, as ``gpc-verify design`` / ``simulate`` / ``check`` of that file.

    ``entry["guarantees"]`` is the summary of :func:`gpc_verify.report.system_check.check_run` on that run, with
    the spec's boundary of consensus (``boundary``: the parameter's threshold and the radius of the
    period map now, or why there is none), as ``gpc-verify check --json`` gives it.
    """
    from gpc_verify.core.errors import DesignError, SpecError

    spec = run.spec
    entry: dict[str, Any] = {"id": sid, "path": str(path), "name": spec.title or path.stem, "design": None,
                             "design_error": None, "simulation": None, "figures": [], "checks": [],
                             "guarantees": None}
    try:
        design = run.design
    except (DesignError, SpecError) as exc:  # no design for this system: a result, not a failure
        entry["design_error"] = str(exc)
        return entry, []
    entry["design"] = jsonable(design.to_json())
    rows = certificate_rows(f"cert-{sid}", f"{entry['name']} ({path.name})", "spec", spec, design)
    sim = None
    if spec.can_simulate:
        from gpc_verify.report.figures import simulation_figures

        sim = run.simulation
        entry["simulation"] = jsonable(sim.to_json())
        title = spec.title or path.stem
        note = spec.topology.reconstruction_note if spec.topology is not None else ""
        entry["figures"] = [f.to_json() for f in simulation_figures(sim, sid, title, note)]
        entry["checks"] = [c.to_json() for c in empirical_checks(sim)]
    from gpc_verify.core.errors import GpcError
    from gpc_verify.report.system_check import brief, check_run

    try:
        res = check_run(run, simulate=sim is not None, design=design, sim=sim)
    except GpcError:  # the guarantees cannot be decided for this spec: the entry says nothing about them
        return entry, rows
    entry["guarantees"] = jsonable({**brief(res), "guarantees": [
        {"property": g.property, "status": g.status, "basis": g.basis, "headline": g.headline,
         "fix": (g.fix or {}).get("diff")} for g in res.guarantees], "boundary": res.boundary})
    return entry, rows


def assemble_report_data(ledger_entries: list[dict[str, Any]], reproduction: dict[str, Any],
                         spec_entries: list[dict[str, Any]], certificates: list[dict[str, Any]], *,
                         profile: str, seed: int, run_seconds: float, generated: str | None = None,
                         spec_paths: list[str] | None = None, out_dir: Path | None = None) -> dict[str, Any]:
    """Assemble the report dict from already computed parts: the headline verdicts, the findings
    (root causes and severities, :mod:`gpc_verify.report.findings`), the dependency graphs
    (:mod:`gpc_verify.report.proofgraph`), the reproduction commands (:mod:`gpc_verify.report.commands`), the
    referee report (:mod:`gpc_verify.report.referee`), the summary and the provenance.

    Parameters
    ----------
    ledger_entries : list of dict
        ``ObligationResult.to_json()`` of every obligation run.
    reproduction : dict
        ``reproduce(...).to_json()``.
    spec_entries, certificates : list of dict
        Per user spec (see :func:`collect_report_data`).
    profile, seed, run_seconds, generated, spec_paths
        Recorded in ``meta`` and ``provenance``.
    out_dir : Path, optional
        The report's output directory (counterexample specs written there are named by path).
    """
    from gpc_verify.report import proofgraph
    from gpc_verify.report.commands import reproduction_commands
    from gpc_verify.report.referee import referee_data

    generated = generated or _now()
    reg = registry()
    labels = reg.labels
    ledger_entries = [_with_property(e) for e in ledger_entries]
    commands, spec_files = reproduction_commands(ledger_entries, out_dir, seed, profile)
    found = _findings.build_findings(ledger_entries, labels, commands)
    verdicts = _findings.theorem_verdicts(ledger_entries, found, labels)
    counts = _count_verdicts(ledger_entries)
    repro_counts = {v: 0 for v in REPRO_VERDICTS}
    for row in reproduction["rows"]:
        repro_counts[row["verdict"]] = repro_counts.get(row["verdict"], 0) + 1
    data: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "meta": {
            "title": TITLE,
            "paper": registry().paper.citation,
            "generated": generated,
            "profile": profile,
            "seed": int(seed),
            "run_seconds": float(run_seconds),
            "tool_version": _version("gpc-verify") or "unknown",
            "spec_paths": list(spec_paths or []),
        },
        "provenance": provenance(profile=profile, seed=seed, run_seconds=run_seconds, date=generated,
                                 ledger_entries=ledger_entries, spec_entries=spec_entries),
        "summary": {"counts": counts, "obligations": len(ledger_entries), "reproduction": repro_counts},
        "verdicts": verdicts,
        "findings": found,
        "limits": _findings.audit_limits(ledger_entries, labels),
        "severity_rule": _findings.SEVERITY_RULE,
        "graphs": proofgraph.graphs(ledger_entries, labels),
        "commands": commands,
        "spec_files": spec_files,
        "ledger": ledger_entries,
        "reproduction": reproduction,
        "specs": spec_entries,
        "certificates": certificates,
    }
    rep_solvers = reproduction.get("solvers")
    if isinstance(rep_solvers, dict):
        data["provenance"]["solvers"].append(_solver_row("Section V reproduction", rep_solvers))
    data["referee"] = referee_data(data)
    return jsonable(data)


COUNT_KEYS = (*VERDICTS, "proved_general", "proved_instances")
"""Summary columns: the four verdicts, and "proved" split by scope (general / on instances)."""


def _with_property(entry: dict[str, Any]) -> dict[str, Any]:
    """A ledger entry with the falsifier property that attacks its claim (from the registry)."""
    if "property" in entry:
        return entry
    try:
        prop = registry().claim(entry["id"]).property
    except KeyError:
        prop = None
    return {**entry, "property": prop}


def attach_finding_figures(data: dict[str, Any]) -> None:
    """Figures where a picture says it faster, from the stored counterexample of each finding:
    disagreement against time over the weights' reset sawtooth and V with its jumps (consensus),
    J_x against J*_cor (the corollaries' cost bound)."""
    from gpc_verify.inputs.resources import is_locator, resolve_spec_argument
    from gpc_verify.report import figures as F

    by_id = {e["id"]: e for e in data["ledger"]}
    runs: dict[str, Any] = {}
    for f in data["findings"]:
        if "figures" in f:  # already drawn (or reused from an earlier report)
            continue
        f["figures"] = []
        for m in [*f["conclusions"], *f["obligations"]]:
            ce = (by_id[m]["evidence"].get("counterexample") or {})
            where = ce.get("spec_path")
            if not (isinstance(where, str) and is_locator(where) and where.startswith("counterexample:")):
                continue
            if where not in runs:  # the pipeline's run, shared with the ledger's in this process
                r = pipeline.run_file(resolve_spec_argument(where))
                runs[where] = (r.spec, r.simulation)
            spec, sim = runs[where]
            stem = re.sub(r"[^A-Za-z0-9_-]", "-", f["root"])
            name = where.split(":", 1)[1]
            if "consensus" in spec.refutes:
                f["figures"].append(jsonable(F.fig_disagreement_weights(
                    sim, f"finding-{stem}-disagreement",
                    f"{where}: disagreement (top, log scale) does not decay; the weights (bottom) are reset "
                    f"to 1 whenever their edge is added (sawtooth).").to_json()))
                if sim.V is not None:
                    f["figures"].append(jsonable(F.fig_lyapunov(
                        sim, f"finding-{stem}-V", f"{where}: V of eq. (10) jumps up at switching instants "
                        f"(red), so V(h) <= V(0) in (16)-(18) fails.").to_json()))
            elif "jx_le_jstar_corollary" in spec.refutes:
                f["figures"].append(jsonable(F.fig_cost(
                    sim, f"finding-{stem}-cost", f"{where}: J_x(t) rises above the Corollary's bound "
                    f"J*_cor(t).").to_json()))
            if f["figures"]:
                f["figures_from"] = name
                break


def _count_verdicts(ledger_entries: list[dict[str, Any]]) -> dict[str, dict[str, int]]:
    counts = {t: dict.fromkeys(COUNT_KEYS, 0) for t in (*registry().theorem_keys, "total")}
    for e in ledger_entries:
        keys = [e["verdict"]]
        if e["verdict"] == "proved":
            keys.append("proved_general" if e.get("scope") == "general" else "proved_instances")
        for t in (e["theorem"], "total"):
            for k in keys:
                counts[t][k] += 1
    return counts


def summary_counts(results: list[_ledger.ObligationResult]) -> dict[str, dict[str, int]]:
    """``ledger.summarize`` with every theorem present (zero rows for theorems with no obligation)."""
    got = _ledger.summarize(results)
    return {t: {v: got.get(t, {}).get(v, 0) for v in COUNT_KEYS} for t in (*registry().theorem_keys, "total")}


def certificate_rows(row_id: str, subject: str, source: str, spec: Any, design: Any,
                     run: SpecRun | None = None) -> list[dict[str, Any]]:
    """Exact certificates of one design or audit: ``certify_design``, and for the Riccati designs
    of Theorems 1-2 (tight by construction, so rounding cannot prove them) also the strict variant
    (``certify_theorem1_strict`` / ``certify_theorem2_strict``).

    A certificate that cannot even be attempted (no certificate matrix for given gains, no strict
    Riccati solution) is a row with status ``not attempted`` and the reason. With ``run`` (the
    spec's pipeline) the certificates are the pipeline's, computed once per process.
    """
    from gpc_verify.core.errors import DesignError, SpecError
    from gpc_verify.exact.certificates import (
        certify_design,
        certify_theorem1_strict,
        certify_theorem2_strict,
    )

    A, B, Q, mu = spec.agent.A, spec.agent.B, spec.Q, spec.agent.mu
    attempts: list[tuple[str, Callable[[], Any]]] = [
        ("design", (lambda: run.certificate) if run is not None else lambda: certify_design(design, A, B, Q, mu))]
    strict = "strict variant (2(1 + 1e-3) Q)"  # the default delta of both strict variants
    if run is not None and design.method in RICCATI_METHODS:
        attempts.append((strict, lambda: run.strict_certificate))
    elif design.method == Method.THEOREM1:
        attempts.append((strict, lambda: certify_theorem1_strict(A, B, Q, design.gamma)))
    elif design.method == Method.THEOREM2:
        attempts.append((strict, lambda: certify_theorem2_strict(A, B, Q, design.gamma, mu)))
    rows = []
    for i, (variant, attempt) in enumerate(attempts):
        try:
            cert = jsonable(attempt().to_json())
            status = str(cert["verdict"])
        except (SpecError, DesignError) as exc:
            cert, status = {"reason": str(exc)}, "not attempted"
        rows.append({"id": row_id if i == 0 else f"{row_id}-{i}", "subject": subject, "source": source,
                     "method": str(design.method), "variant": variant, "status": status,
                     "certificate": cert})
    return rows


def empirical_checks(sim: Any, rtol: float = 1e-6) -> list[Check]:
    """Checks of one simulated run against what the paper claims for it, each with its tolerance.

    * ``J_x(T) <= J*(T)`` (Theorem form, and Corollary form when available): the
      guaranteed-performance function stays below the cost;
    * ``V`` does not increase between switching instants (the proof's ``dV/dt <= 0``);
    * ``V`` does not jump up at switching instants (needed for ``V(h) <= V(0)`` in (16)-(18));
    * ``dV/dt`` from the state matches the closed form after eq. (13) (linear agents);
    * ``disagreement(T) / disagreement(0) <= 1e-2``: consensus approached within the horizon.

    Checks whose quantities the run does not have (no ``R``, no ``gamma``, nonlinear agent) are left
    out. Tolerances are relative: ``rtol * max(1, scale)``.

    Parameters
    ----------
    sim : gpc_verify.run.sim_result.SimResult
    rtol : float
        Relative tolerance of the comparisons.
    """
    out: list[Check] = []
    jx = _last(sim.J_x)
    for label, series in (("J*", sim.J_star), ("J* (Corollary form)", sim.J_star_corollary)):
        if series is not None:
            js = _last(series)
            out.append(check_le(f"J_x(T) <= {label}(T)", jx, js, rtol * max(1.0, abs(js)),
                                detail=f"J_x(T) = {jx:.6g}, {label}(T) = {js:.6g}"))
    vscale = 1.0
    if sim.V is not None and np.size(sim.V):
        vscale = max(1.0, float(np.nanmax(np.abs(np.asarray(sim.V, dtype=float)))))
    if sim.max_increase_between_switches is not None:
        out.append(check_le("max increase of V between switches <= 0", float(sim.max_increase_between_switches),
                            0.0, rtol * vscale, detail="largest increase between consecutive samples of one "
                                                        "switching interval"))
    jumps = [j for j in sim.V_jumps if j.get("before") is not None and j.get("after") is not None]
    if jumps:
        up = max(float(j["after"]) - float(j["before"]) for j in jumps)
        n_up = sum(float(j["after"]) > float(j["before"]) + rtol * vscale for j in jumps)
        out.append(check_le("max jump of V at switching instants <= 0", up, 0.0, rtol * vscale,
                            detail=f"{n_up} of {len(jumps)} switching instants increase V"))
    if sim.vdot_actual is not None and sim.vdot_formula is not None:
        va = np.asarray(sim.vdot_actual, dtype=float).ravel()
        vf = np.asarray(sim.vdot_formula, dtype=float).ravel()
        ok = np.isfinite(va) & np.isfinite(vf)
        if ok.any():
            scale = max(1.0, float(np.max(np.abs(vf[ok]))))
            out.append(check_le("|dV/dt (state) - dV/dt (formula after (13))| <= tol",
                                float(np.max(np.abs(va[ok] - vf[ok]))), 0.0, rtol * 10 * scale,
                                detail=f"over {int(ok.sum())} samples", error_measure=True))
    dis = np.asarray(sim.disagreement, dtype=float).ravel()
    if dis.size and dis[0] > 0:
        out.append(check_le("disagreement(T) / disagreement(0) <= 1e-2", float(dis[-1] / dis[0]), 1e-2, 0.0,
                            detail="consensus approached within the simulated horizon"))
    return out


def _last(x: Any) -> float:
    arr = np.asarray(x, dtype=float).ravel()
    return float(arr[-1]) if arr.size else math.nan


# --------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------


def load_schema() -> dict[str, Any]:
    """The report's JSON Schema (draft 2020-12), its enumerations of theorems and claim kinds and
    the theorem keys of the summary's counts taken from the claim registry in use (the stored file
    lists those of the bundled paper)."""
    schema: dict[str, Any] = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    enums = schema_enums()
    schema["$defs"]["theorem"]["enum"] = enums["theorem"]
    counts = schema["$defs"]["summary"]["properties"]["counts"]
    counts["required"] = [*enums["theorem"], "total"]
    counts["properties"] = {k: {"$ref": "#/$defs/verdictCounts"} for k in counts["required"]}
    entry = schema["$defs"]["ledgerEntry"]["properties"]
    for key in ("kind", "role", "origin"):
        entry[key]["enum"] = enums[key]
    schema["$defs"]["limit"]["properties"]["kind"]["enum"] = list(_findings.LIMIT_KINDS)
    return schema


def validate_report_data(data: dict[str, Any]) -> None:
    """Raise unless ``data`` is a valid report: the JSON Schema, then cross-field consistency.

    Raises
    ------
    jsonschema.ValidationError
        ``data`` violates the schema (a bug in whoever built it).
    ValueError
        The summary or the findings disagree with the ledger (every refuted or inconclusive
        obligation in exactly one finding, findings ordered by severity).
    """
    validator = jsonschema.Draft202012Validator(load_schema(),
                                                format_checker=jsonschema.Draft202012Validator.FORMAT_CHECKER)
    validator.validate(data)
    counts = _count_verdicts(data["ledger"])
    if counts != data["summary"]["counts"]:
        raise ValueError(f"summary counts {data['summary']['counts']} disagree with the ledger {counts}")
    flagged = [e for e in data["ledger"] if e["verdict"] in LEDGER_FINDING_VERDICTS]
    want = [e["id"] for e in flagged if _findings.is_paper(e)]
    have = [i for f in data["findings"] for i in f["obligations"]]
    if sorted(want) != sorted(have):
        missing = sorted(set(want) - set(have))
        extra = sorted(set(have) - set(want))
        twice = sorted({i for i in have if have.count(i) > 1})
        raise ValueError(f"every refuted/inconclusive claim of the paper must be in exactly one finding: missing "
                         f"{missing}, not flagged or not the paper's {extra}, in several {twice}")
    own = sorted(e["id"] for e in flagged if not _findings.is_paper(e))
    listed = sorted(r["id"] for r in data["limits"])
    if own != listed:
        raise ValueError(f"the limits of the audit must list every refuted/inconclusive statement of the suite "
                         f"once: expected {own}, got {listed}")
    rank = [_findings.SEVERITIES.index(f["severity"]) for f in data["findings"]]
    if rank != sorted(rank):
        raise ValueError("findings are not ordered by severity")
    ids = [e["id"] for e in data["ledger"]]
    if len(ids) != len(set(ids)):
        raise ValueError("duplicate obligation ids in the ledger")


MAX_REPORT_BYTES = 64_000_000
"""Largest report.json read back (``referee --from``, ``explain --from``)."""


def read_report_json(path: str | Path, field: str = "--from") -> dict[str, Any]:
    """A report.json read back strictly: a regular file of bounded size, strict JSON
    (:mod:`gpc_verify.core.safe_json`: no duplicate keys, bounded nesting), then valid against the
    report's schema and its cross-field checks (:func:`validate_report_data`).

    Raises
    ------
    SpecError
        ``field`` names the option, the message the file and the first offending entry
        (``ledger/3/verdict: 'maybe' is not one of [...]``).
    """
    from gpc_verify.core.errors import SpecError
    from gpc_verify.core.safe_json import load

    data = load(path, field, max_bytes=MAX_REPORT_BYTES, what="report.json")
    try:
        validate_report_data(data)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(x) for x in exc.absolute_path) or "(top level)"
        msg = exc.message if len(exc.message) <= 200 else exc.message[:197] + "..."
        raise SpecError(field, f"{path} is not a report.json of this suite: {where}: {msg}") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise SpecError(field, f"{path} is not a consistent report.json: {str(exc)[:200]}") from None
    return data


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
                             autoescape=jinja2.select_autoescape(["html", "j2", "html.j2"], default=True),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    from gpc_verify.report.evidence_view import compact_spec_text, evidence_rows, value_text

    env.filters.update(mathml=mathml, svg=inline_svg, num=fmt_num, solver=solver_label, json=to_json_text,
                       compact=compact, matrix=matrix_mathml, anchor=obligation_anchor, vclass=verdict_class,
                       inline_kv=inline_kv, columns=record_columns,
                       evrows=lambda obj, skip=(): list(evidence_rows(obj, skip)),
                       sevword=lambda s: _findings.SEVERITY_WORDS.get(s, s), vtext=value_text,
                       spec_text=compact_spec_text)
    env.tests.update(matrix=is_matrix, scalar=is_scalar, flat_mapping=is_flat_mapping, records=is_records,
                     startswith=lambda s, prefix: str(s).startswith(prefix))
    env.globals.update(THEOREMS=registry().theorem_keys, THEOREM_LABELS=registry().labels, VERDICTS=VERDICTS,
                       REPRO_VERDICTS=REPRO_VERDICTS, MARKS=VERDICT_MARKS,
                       RECONSTRUCTION_NOTICE=RECONSTRUCTION_NOTICE, SEVERITIES=_findings.SEVERITIES,
                       SHAPES=_shapes())
    return env


def _shapes() -> dict[str, str]:
    from gpc_verify.report.proofgraph import SHAPES

    return SHAPES


def figure_numbers(data: dict[str, Any]) -> dict[str, int]:
    """The number of every figure of the page, by its HTML id, in the order the page shows them:
    the findings' figures, the proof graphs, the Section V figures, the user specs' figures."""
    ids = [f"fig-{x['id']}" for f in data["findings"] for x in f.get("figures", [])]
    ids += [graph_id(g) for g in data["graphs"]]
    ids += [f"fig-{x['id']}" for x in data["reproduction"].get("figures", [])]
    ids += [f"fig-{x['id']}" for s in data["specs"] for x in s.get("figures", [])]
    return {fid: n for n, fid in enumerate(ids, start=1)}


def graph_id(graph: dict[str, Any]) -> str:
    """The HTML id of a proof graph's figure (reports written before graphs were split by part
    have one graph per theorem and no ``id``)."""
    return str(graph.get("id") or f"graph-{graph['theorem']}")


def render_html(data: dict[str, Any]) -> str:
    """The HTML text of the report (no validation, no writing)."""
    by_theorem = {t: [e for e in data["ledger"] if e["theorem"] == t] for t in registry().theorem_keys}
    graph_of = {i: graph_id(g) for g in data["graphs"] for i in g.get("own", g["nodes"])}
    return _environment().get_template("report.html.j2").render(d=data, by_theorem=by_theorem,
                                                                 section_ids=SECTION_IDS, css=_css(),
                                                                 fig_no=figure_numbers(data), graph_of=graph_of)


def _css() -> Markup:
    """The style sheet, without comments and indentation (it is inlined in every report)."""
    text = (TEMPLATE_DIR / "report.css").read_text(encoding="utf-8")
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.DOTALL)
    text = re.sub(r"\s*\n\s*", "\n", text)
    text = re.sub(r"\s*([{};,])\s*", r"\1", text)
    return Markup(text.strip())


# --------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------


def render_report(data: dict[str, Any], out_dir: Path) -> tuple[Path, Path]:
    """Validate ``data``, render it, and write ``out_dir/index.html`` and ``out_dir/report.json``
    (with the counterexample specs and the proof graphs' standalone SVG files they name).

    Both files are rendered completely in memory first, written to temporary files in ``out_dir``,
    fsynced and moved into place with :func:`os.replace`; if anything fails, the previous pair of
    files is left (or put back) as it was and no temporary file is left behind.

    Parameters
    ----------
    data : dict
        The report data (see :func:`collect_report_data`); ``report.json`` is exactly this.
    out_dir : Path
        Output directory, created if missing.

    Returns
    -------
    (Path, Path)
        Paths of ``index.html`` and ``report.json``.

    Raises
    ------
    jsonschema.ValidationError, ValueError
        ``data`` is not a valid report (a bug: nothing is written).
    OSError
        The directory cannot be created or written.
    """
    validate_report_data(data)
    json_text = json.dumps(data, indent=1, ensure_ascii=False, allow_nan=False) + "\n"
    html_text = render_html(data)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    html_path, json_path = out_dir / "index.html", out_dir / "report.json"
    render_spec_files(data, out_dir)  # before the pair that names them
    render_graph_files(data, out_dir)
    _atomic_write_pair([(json_path, json_text), (html_path, html_text)])
    return html_path, json_path


def render_spec_files(data: dict[str, Any], out_dir: Path) -> list[Path]:
    """Write the counterexample specs the reproduction commands name (``data["spec_files"]``,
    paths relative to ``out_dir``); refuses any path that would leave ``out_dir``."""
    written = []
    root = Path(out_dir).resolve()
    for f in data.get("spec_files", []):
        target = (root / f["path"]).resolve()
        if root not in target.parents:
            raise ValueError(f"spec file {f['path']!r} would be written outside {out_dir}")
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(f["toml"], encoding="utf-8")
        written.append(target)
    return written


_GRAPH_FILE = re.compile(r"[A-Za-z0-9_-]+\.svg")


def render_graph_files(data: dict[str, Any], out_dir: Path) -> list[Path]:
    """Write every proof graph as a standalone SVG file beside ``index.html`` (its ``file``, a
    plain file name), each written whole or not at all; the report links to them."""
    from gpc_verify.report.proofgraph import standalone_svg

    written = []
    for g in data.get("graphs", []):
        name = g.get("file")
        if not name:
            continue
        if not _GRAPH_FILE.fullmatch(name):
            raise ValueError(f"graph file name {name!r} is not a plain .svg file name")
        _atomic_write_pair([(Path(out_dir) / name, standalone_svg(g))])
        written.append(Path(out_dir) / name)
    return written


def _atomic_write_pair(files: list[tuple[Path, str]]) -> None:
    """Write several files so that either all are replaced or none is."""
    temps: list[Path] = []
    backups: dict[Path, Path] = {}
    replaced: list[Path] = []
    mode = 0o666 & ~_umask()  # what open() would have given; mkstemp's files are 0600
    try:
        for path, text in files:
            fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            temps.append(Path(tmp_name))
            os.fchmod(fd, mode)
            with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
        for path, _ in files:
            if path.exists():
                backup = path.parent / f".{path.name}.{os.getpid()}.bak"
                with contextlib.suppress(FileNotFoundError):
                    backup.unlink()
                os.link(path, backup)
                backups[path] = backup
        # SIGINT, SIGTERM and SIGHUP wait until every file is in place (a signal between two
        # renames would leave a new report.json next to an old index.html); they are delivered
        # right after, and the pair is then consistent
        with _signals_held():
            for (path, _), tmp in zip(files, temps):
                os.replace(tmp, path)
                replaced.append(path)
        _fsync_dir(files[0][0].parent)
    except BaseException:
        for path in replaced:  # roll back: put the previous version back in place
            if path in backups:
                os.replace(backups.pop(path), path)
        raise
    finally:
        for tmp in temps:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        for backup in backups.values():
            with contextlib.suppress(FileNotFoundError):
                backup.unlink()


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Defer SIGINT, SIGTERM and SIGHUP for the duration (main thread); a no-op elsewhere.

    A Python-level handler records each signal and the previous handlers see it once the block
    ends. A signal mask would not do: a process-directed signal is delivered to any thread that
    does not block it (a Dask or solver thread), and Python then runs the handler in the main
    thread at once, in the middle of the block.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    names = ("SIGINT", "SIGTERM", "SIGHUP")
    held = [getattr(signal, n) for n in names if hasattr(signal, n)]
    pending: list[int] = []

    def defer(signum: int, frame: Any) -> None:
        pending.append(signum)

    old = {sig: signal.signal(sig, defer) for sig in held}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        for sig in dict.fromkeys(pending):
            signal.raise_signal(sig)


def _umask() -> int:
    current = os.umask(0o022)
    os.umask(current)
    return current


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def check_writable(out_dir: Path) -> None:
    """Raise :class:`OSError` unless ``out_dir`` exists (or can be created) and accepts files."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not out_dir.is_dir():
        raise NotADirectoryError(f"{out_dir} is not a directory")
    fd, tmp = tempfile.mkstemp(dir=out_dir, prefix=".write-test.", suffix=".tmp")
    os.close(fd)
    os.unlink(tmp)


# --------------------------------------------------------------------------------------
# CLI entry
# --------------------------------------------------------------------------------------


@contextlib.contextmanager
def _console_progress(enabled: bool) -> Iterator[Progress]:
    if not enabled:
        yield NullProgress()
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )
    from rich.progress import Progress as RichBar

    with RichBar(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                 TimeElapsedColumn(), transient=False) as bar:
        sink = _RichSink(bar)
        yield sink
        sink.close()


class _RichSink:
    """Progress sink over a ``rich.progress.Progress``: one line per stage."""

    def __init__(self, bar: Any) -> None:
        self._bar = bar
        self._task: Any = None
        self._name = ""

    def stage(self, name: str, total: int | None = None) -> None:
        self.close()
        self._name = name
        self._task = self._bar.add_task(name, total=total)

    def step(self, item: str) -> None:
        if self._task is not None:
            self._bar.update(self._task, advance=1, description=f"{self._name}: {item}")

    def close(self) -> None:
        """Mark the current stage complete."""
        if self._task is not None:
            done = next(t.completed for t in self._bar.tasks if t.id == self._task)
            self._bar.update(self._task, total=max(done, 1), completed=max(done, 1),
                             description=self._name)


def run_for_referee(profile: str, seed: int, out_dir: Path | None, stream: TextIO) -> dict[str, Any]:
    """A new run of the ledger and the Section V reproduction for ``gpc-verify referee``: its progress
    on ``stream`` (a bar on a terminal, plain lines otherwise), the counterexample spec files in
    ``out_dir`` (:func:`gpc_verify.report.referee.obtain_report`'s ``run``)."""
    from gpc_verify.report.referee import _Lines

    if stream.isatty():
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn
        from rich.progress import Progress as RichBar

        with RichBar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                     console=Console(file=stream)) as bar:
            sink = _RichSink(bar)
            data = collect_report_data(None, profile, seed, sink, out_dir=out_dir)
            sink.close()
    else:
        data = collect_report_data(None, profile, seed, _Lines(stream), out_dir=out_dir)
    if out_dir is not None:
        render_spec_files(data, out_dir)
    return data


def main_report(specs: Sequence[Path] | None, out_dir: Path, profile: str = "ci", seed: int = 20261214,
                *, echo: Callable[[str], None] | None = None, workers: int | None = None,
                scheduler: str | None = None, report_json: Path | None = None, rerun: bool = False) -> int:
    """Produce the report in ``out_dir``; the ``gpc-verify report`` command.

    Parameters
    ----------
    specs : sequence of Path or None
        User spec files.
    out_dir : Path
        Output directory (``index.html``, ``report.json``).
    profile : {"ci", "thorough"}
    seed : int
    workers, scheduler : optional
        The ledger's worker processes or a Dask scheduler address; by default the available cores
        (:func:`gpc_verify.claims.ledger.default_workers`; the serial run on one core).
    report_json : Path, optional
        ``--from``: reuse the paper's results of this report.json (:func:`find_paper_results`).
    rerun : bool
        ``--rerun``: run the ledger and the reproduction even when a matching report.json exists.
        Without specs (the paper's own report) they are always run unless ``--from`` is given;
        with specs, a matching ``out_dir/report.json`` or ``reports/report.json`` is reused.

    Returns
    -------
    int
        0 when the report was produced, whatever its verdicts; 2 when a spec file is bad input
        (``SpecError``, the message names the field; the CLI's convention); 1 when the report could
        not be produced for any other reason. The reason is printed on stderr, without a traceback.
    """
    from gpc_verify.core.errors import GpcError, SpecError

    say = echo or (lambda msg: print(msg))
    out_dir = Path(out_dir)
    try:
        check_writable(out_dir)  # fail before the long run, not after it
    except OSError as exc:
        _fail(f"cannot write the report to {out_dir}: {exc.strerror or exc}")
        return 1
    paper = None
    if report_json is not None or (specs and not rerun):
        try:
            paper = find_paper_results(out_dir, profile, seed, report_json=report_json)
        except SpecError as exc:
            _fail(str(exc))
            return 2
    if workers is None and scheduler is None and paper is None:
        from gpc_verify.claims.ledger import default_workers

        workers = default_workers()  # the ledger on the available cores (serial on one core)
    try:
        with _console_progress(sys.stdout.isatty()) as prog:
            data = collect_report_data(list(specs) if specs else None, profile, seed, prog, workers=workers,
                                       scheduler=scheduler, out_dir=out_dir, paper=paper)
        html_path, json_path = render_report(data, out_dir)
    except SpecError as exc:
        _fail(f"bad spec file: {exc}")
        return 2
    except GpcError as exc:
        _fail(str(exc))
        return 1
    except OSError as exc:
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        _fail(f"{exc.strerror or exc}{where}")
        return 1
    except Exception as exc:  # noqa: BLE001 - the CLI reports the reason, never a traceback
        _fail(f"internal error while building the report: {type(exc).__name__}: {exc}")
        return 1
    total = data["summary"]["counts"]["total"]
    say(f"report written: {html_path} and {json_path.name} "
        f"({', '.join(f'{total[v]} {v}' for v in VERDICTS)}; {len(data['findings'])} findings)")
    for v in data["verdicts"]:
        say(f"  {v['line']}")
    return 0


def _fail(reason: str) -> None:
    print(f"gpc-verify report: error: {reason}", file=sys.stderr)
