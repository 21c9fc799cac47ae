"""Collecting the report's data: running the ledger, the Section V reproduction and every user spec.

:func:`collect_report_data` runs every check the report shows (the ledger of the paper's claims,
the reproduction of Section V of Xi et al., the certificates of the Section V designs, and the
design, certificate and simulation of every user spec) and hands the parts to
:func:`gpc_verify.report.assemble.assemble_report_data`. :func:`find_paper_results` finds an
earlier report whose paper results can be reused instead of running them again;
:func:`spec_entry`, :func:`certificate_rows` and :func:`empirical_checks` compute the entry of one
user spec (Theorems 1-2, Corollaries 1-2: design, exact certificates, the checks of a simulated run
against eqs. (10)-(18)).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from gpc_verify.claims import ledger as _ledger
from gpc_verify.core.verdict import Check, check_le, jsonable
from gpc_verify.inputs.method import RICCATI_METHODS, Method
from gpc_verify.report.assemble import assemble_report_data, attach_finding_figures, read_report_json
from gpc_verify.report.htmlfilters import (
    _unique_id,
)
from gpc_verify.report.provenance import _now
from gpc_verify.run import pipeline
from gpc_verify.run.pipeline import SpecRun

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
    from gpc_verify.report.check_statements import remember_ledger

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
    from gpc_verify.report.check_result import brief
    from gpc_verify.report.system_check import check_run

    try:
        res = check_run(run, simulate=sim is not None, design=design, sim=sim)
    except GpcError:  # the guarantees cannot be decided for this spec: the entry says nothing about them
        return entry, rows
    entry["guarantees"] = jsonable({**brief(res), "guarantees": [
        {"property": g.property, "status": g.status, "basis": g.basis, "headline": g.headline,
         "fix": (g.fix or {}).get("diff")} for g in res.guarantees], "boundary": res.boundary})
    return entry, rows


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
