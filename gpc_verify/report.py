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
import datetime as _dt
import html
import importlib.metadata
import json
import math
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any, Protocol
from xml.etree import ElementTree as ET

import jinja2
import jsonschema
import numpy as np
from latex2mathml.converter import convert as latex_to_mathml
from markupsafe import Markup

from . import ledger as _ledger
from . import pipeline
from .pipeline import SpecRun
from .registry import registry, schema_enums
from .verdict import Check, Verdict, check_le, jsonable

SCHEMA_VERSION = 1
TITLE = "gpc_verify verification report"

PACKAGES = ("numpy", "scipy", "sympy", "cvxpy", "clarabel", "control", "hypothesis", "networkx",
            "jinja2", "matplotlib", "latex2mathml", "jsonschema", "rich")
"""Distributions whose versions the provenance section records (the first ten are required)."""

VERDICTS = tuple(v.value for v in Verdict)
REPRO_VERDICTS = ("reproduced", "consistent", "not reproducible", "contradicted")
LEDGER_FINDING_VERDICTS = ("refuted", "inconclusive")
REPRO_FINDING_VERDICTS = ("contradicted", "not reproducible")
SECTION_IDS = ("summary", "findings", "ledger", "reproduction", "specs", "certificates", "provenance")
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


def collect_report_data(specs: Sequence[Path] | None, profile: str, seed: int,
                        progress: Progress | Callable[[str], None] | None = None, *,
                        workers: int | None = None, scheduler: str | None = None) -> dict[str, Any]:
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

    Returns
    -------
    dict
        The report data, valid against ``schemas/report.schema.json``.

    A spec for which no design exists (``DesignError``, or a ``SpecError`` raised by the design such
    as an unstabilizable pair) is reported as such, with the message; a spec *file* that does not
    parse or validate stops the run.

    Raises
    ------
    gpc_verify.errors.SpecError
        A spec file is invalid (the message names the field).
    OSError
        A spec file cannot be read.
    """
    from .errors import DesignError, SpecError
    from .spec import load_spec

    prog: Progress
    if progress is None:
        prog = NullProgress()
    elif hasattr(progress, "stage") and hasattr(progress, "step"):
        prog = progress  # type: ignore[assignment]
    else:
        prog = CallbackProgress(progress)  # type: ignore[arg-type]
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
    from . import reproduce as _reproduce
    from .design import design_for_spec
    from .spec import bundled_examples

    n_obligations = len(_ledger.load_obligations())
    prog.stage("ledger", n_obligations)
    results = _ledger.run_ledger(profile=profile, seed=seed, progress=prog.step, workers=workers,
                                 scheduler=scheduler)  # obligations on Dask when workers/scheduler is given
    ledger_entries = [r.to_json() for r in results]

    prog.stage("reproduction (Section V)", None)
    reproduction = jsonable(_reproduce.reproduce(profile=profile, seed=seed).to_json())

    certificates: list[dict[str, Any]] = []
    examples = bundled_examples()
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
        entry: dict[str, Any] = {"id": sid, "path": str(path), "name": spec.title or path.stem, "design": None,
                                 "design_error": None, "simulation": None, "figures": [], "checks": []}
        try:
            design = design_for_spec(spec)
        except (DesignError, SpecError) as exc:  # no design for this system: a result, not a failure
            entry["design_error"] = str(exc)
            spec_entries.append(entry)
            continue
        entry["design"] = jsonable(design.to_json())
        certificates += certificate_rows(f"cert-{sid}", f"{entry['name']} ({path.name})", "spec", spec, design)
        if spec.can_simulate:
            from .figures import simulation_figures
            from .simulate import simulate

            tols = {k: v for k, v in (("rtol", spec.rtol), ("atol", spec.atol)) if v is not None}
            sim = simulate(spec.agent, spec.Q, design, spec.topology, spec.x0, spec.horizon, **tols)
            entry["simulation"] = jsonable(sim.to_json())
            title = spec.title or path.stem
            entry["figures"] = [f.to_json() for f in
                                simulation_figures(sim, sid, title, spec.topology.reconstruction_note)]
            entry["checks"] = [c.to_json() for c in empirical_checks(sim)]
        spec_entries.append(entry)

    prog.stage("assembling report", None)
    run_seconds = round(time.perf_counter() - t0, 3)
    return assemble_report_data(ledger_entries, reproduction, spec_entries, certificates,
                                profile=profile, seed=seed, run_seconds=run_seconds,
                                generated=started, spec_paths=[str(p) for p in spec_paths])


def assemble_report_data(ledger_entries: list[dict[str, Any]], reproduction: dict[str, Any],
                         spec_entries: list[dict[str, Any]], certificates: list[dict[str, Any]], *,
                         profile: str, seed: int, run_seconds: float, generated: str | None = None,
                         spec_paths: list[str] | None = None) -> dict[str, Any]:
    """Assemble the report dict from already computed parts (summary, findings, provenance).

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
    """
    generated = generated or _now()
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
        "findings": findings(ledger_entries, reproduction, spec_entries),
        "ledger": ledger_entries,
        "reproduction": reproduction,
        "specs": spec_entries,
        "certificates": certificates,
    }
    return jsonable(data)


COUNT_KEYS = (*VERDICTS, "proved_general", "proved_instances")
"""Summary columns: the four verdicts, and "proved" split by scope (general / on instances)."""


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


def findings(ledger_entries: list[dict[str, Any]], reproduction: dict[str, Any],
             spec_entries: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """What a reviewer should read first: every refuted or inconclusive obligation, every
    contradicted or not reproducible Section V quantity, every user spec whose design failed a
    check or does not exist. Refutations and contradictions come first."""
    out: list[dict[str, Any]] = []
    for e in ledger_entries:
        if e["verdict"] in LEDGER_FINDING_VERDICTS:
            out.append({"source": "ledger", "id": e["id"], "verdict": e["verdict"],
                        "title": f"{registry().labels[e['theorem']]}, {e['location']}",
                        "summary": e["summary"] or e["statement_text"], "anchor": obligation_anchor(e["id"])})
    for i, row in enumerate(reproduction["rows"]):
        if row["verdict"] in REPRO_FINDING_VERDICTS:
            out.append({"source": "reproduction", "id": f"{row['example']}: {row['quantity']}",
                        "verdict": row["verdict"], "title": f"Section V, {row['example']}",
                        "summary": row.get("note") or f"published {row['published']!r}, "
                                                      f"recomputed {row['recomputed']!r}",
                        "anchor": f"repro-row-{i}"})
    for s in spec_entries:
        if s["design_error"]:
            out.append({"source": "spec", "id": s["path"], "verdict": "no design", "title": s["name"],
                        "summary": s["design_error"], "anchor": s["id"]})
            continue
        failed = [c["name"] for c in (s["design"] or {}).get("checks", []) if not c["passed"]]
        failed += [c["name"] for c in s["checks"] if not c["passed"]]
        if failed:
            out.append({"source": "spec", "id": s["path"], "verdict": "check failed", "title": s["name"],
                        "summary": "failed: " + "; ".join(failed), "anchor": s["id"]})
    severity = {"refuted": 0, "contradicted": 0, "no design": 1, "check failed": 1, "inconclusive": 2,
                "not reproducible": 2}
    return sorted(out, key=lambda f: severity.get(f["verdict"], 3))  # stable: ledger order kept


def certificate_rows(row_id: str, subject: str, source: str, spec: Any, design: Any,
                     run: SpecRun | None = None) -> list[dict[str, Any]]:
    """Exact certificates of one design or audit: ``certify_design``, and for the Riccati designs
    of Theorems 1-2 (tight by construction, so rounding cannot prove them) also the strict variant
    (``certify_theorem1_strict`` / ``certify_theorem2_strict``).

    A certificate that cannot even be attempted (no certificate matrix for given gains, no strict
    Riccati solution) is a row with status ``not attempted`` and the reason. With ``run`` (the
    spec's pipeline) the certificates are the pipeline's, computed once per process.
    """
    from .certificates import certify_design, certify_theorem1_strict, certify_theorem2_strict
    from .errors import DesignError, SpecError

    A, B, Q, mu = spec.agent.A, spec.agent.B, spec.Q, spec.agent.mu
    attempts: list[tuple[str, Callable[[], Any]]] = [
        ("design", (lambda: run.certificate) if run is not None else lambda: certify_design(design, A, B, Q, mu))]
    if run is not None and design.method in ("theorem1", "theorem2"):
        attempts.append(("strict variant (2(1 + 1e-3) Q)", lambda: run.strict_certificate))
    elif design.method == "theorem1":
        attempts.append(("strict variant (2(1 + 1e-3) Q)",
                         lambda: certify_theorem1_strict(A, B, Q, design.gamma)))
    elif design.method == "theorem2":
        attempts.append(("strict variant (2(1 + 1e-3) Q)",
                         lambda: certify_theorem2_strict(A, B, Q, design.gamma, mu)))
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
    sim : gpc_verify.simulate.SimResult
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
# provenance
# --------------------------------------------------------------------------------------


def provenance(*, profile: str, seed: int, run_seconds: float, date: str,
               ledger_entries: list[dict[str, Any]], spec_entries: list[dict[str, Any]]) -> dict[str, Any]:
    """Package versions, interpreter, platform, git commit, seeds and solver statuses of a run."""
    commit, dirty = git_state()
    solvers: list[dict[str, Any]] = []
    obligation_seeds: dict[str, int] = {}
    for e in ledger_entries:
        ev = e["evidence"]
        if isinstance(ev.get("solver"), dict):
            solvers.append(_solver_row(e["id"], ev["solver"]))
        if ev.get("seed") is not None:
            obligation_seeds[e["id"]] = int(ev["seed"])
    for s in spec_entries:
        solver = (s["design"] or {}).get("solver")
        if isinstance(solver, dict):
            solvers.append(_solver_row(s["path"], solver))
    return {
        "python": platform.python_version(),
        "implementation": f"{platform.python_implementation()} {sys.version.split()[0]}",
        "platform": platform.platform(),
        "machine": platform.machine(),
        "packages": {name: _version(name) for name in PACKAGES},
        "git_commit": commit,
        "git_dirty": dirty,
        "date": date,
        "profile": profile,
        "seeds": {"run": int(seed), "obligations": obligation_seeds},
        "solvers": solvers,
        "run_seconds": float(run_seconds),
    }


def _solver_row(source: str, solver: dict[str, Any]) -> dict[str, Any]:
    name = solver.get("name", solver.get("solver"))
    status = solver.get("status")
    return {"source": source, "name": None if name is None else str(name),
            "status": None if status is None else str(status)}


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def git_state(where: Path = _HERE) -> tuple[str, bool | None]:
    """``(commit, dirty)`` of the checkout holding ``where``, or ``("unknown", None)``."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True,
                              timeout=10, check=False)
        if head.returncode != 0 or not head.stdout.strip():
            return "unknown", None
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=where,
                                capture_output=True, text=True, timeout=10, check=False)
        dirty = bool(status.stdout.strip()) if status.returncode == 0 else None
        return head.stdout.strip(), dirty
    except (OSError, subprocess.SubprocessError):
        return "unknown", None


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


# --------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------


def load_schema() -> dict[str, Any]:
    """The report's JSON Schema (draft 2020-12), its enumerations of theorems and claim kinds
    taken from the claim registry in use (the stored file lists those of the bundled paper)."""
    schema: dict[str, Any] = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    enums = schema_enums()
    schema["$defs"]["theorem"]["enum"] = enums["theorem"]
    entry = schema["$defs"]["ledgerEntry"]["properties"]
    for key in ("kind", "role", "origin"):
        entry[key]["enum"] = enums[key]
    return schema


def validate_report_data(data: dict[str, Any]) -> None:
    """Raise unless ``data`` is a valid report: the JSON Schema, then cross-field consistency.

    Raises
    ------
    jsonschema.ValidationError
        ``data`` violates the schema (a bug in whoever built it).
    ValueError
        The summary or the findings disagree with the ledger.
    """
    validator = jsonschema.Draft202012Validator(load_schema(),
                                                format_checker=jsonschema.Draft202012Validator.FORMAT_CHECKER)
    validator.validate(data)
    counts = _count_verdicts(data["ledger"])
    if counts != data["summary"]["counts"]:
        raise ValueError(f"summary counts {data['summary']['counts']} disagree with the ledger {counts}")
    want = {e["id"] for e in data["ledger"] if e["verdict"] in LEDGER_FINDING_VERDICTS}
    have = {f["id"] for f in data["findings"] if f["source"] == "ledger"}
    if want != have:
        raise ValueError(f"findings miss refuted/inconclusive obligations {sorted(want - have)} "
                         f"or list others {sorted(have - want)}")
    ids = [e["id"] for e in data["ledger"]]
    if len(ids) != len(set(ids)):
        raise ValueError("duplicate obligation ids in the ledger")


# --------------------------------------------------------------------------------------
# rendering helpers (template filters)
# --------------------------------------------------------------------------------------

_MATHML_NS = "http://www.w3.org/1998/Math/MathML"
_MATHML_TAGS = frozenset("""math mrow mi mn mo ms mtext mspace msub msup msubsup mfrac msqrt mroot mover
    munder munderover mtable mtr mtd mlabeledtr mstyle mpadded mphantom menclose merror mfenced semantics
    annotation mmultiscripts mprescripts none""".split())
_MATHML_ATTRS = frozenset("""display mathvariant stretchy fence separator accent accentunder linethickness
    columnalign rowalign rowspacing columnspacing columnlines rowlines frame framespacing width height depth
    lspace rspace minsize maxsize movablelimits largeop symmetric form linebreak notation open close
    separators displaystyle scriptlevel encoding columnspan rowspan align equalrows equalcolumns voffset
    bevelled numalign denomalign mathcolor mathbackground mathsize""".split())
_BARE_AMP = re.compile(r"&(?!#x?[0-9A-Fa-f]+;|[A-Za-z]+;)")


def _serialize_mathml(el: ET.Element, out: list[str]) -> None:
    tag = el.tag.split("}", 1)[-1]
    if tag not in _MATHML_TAGS:
        raise ValueError(f"unexpected element <{tag}> in MathML")
    attrs = ""
    for k, v in el.attrib.items():
        k = k.split("}", 1)[-1]
        if k not in _MATHML_ATTRS:
            raise ValueError(f"unexpected attribute {k!r} in MathML")
        attrs += f' {k}="{html.escape(v, quote=True)}"'
    if tag == "math":
        attrs = f' xmlns="{_MATHML_NS}"' + attrs
    out.append(f"<{tag}{attrs}>")
    if el.text:
        out.append(html.escape(el.text, quote=False))
    for child in el:
        _serialize_mathml(child, out)
        if child.tail:
            out.append(html.escape(child.tail, quote=False))
    out.append(f"</{tag}>")


@lru_cache(maxsize=4096)
def _mathml_cached(latex: str, display: str) -> tuple[str, str | None]:
    try:
        raw = latex_to_mathml(latex, display=display)
        root = ET.fromstring(_BARE_AMP.sub("&amp;", raw))
        parts: list[str] = []
        _serialize_mathml(root, parts)
    except Exception as exc:  # noqa: BLE001 - any converter failure degrades to the LaTeX source
        return "", f"{type(exc).__name__}: {exc}"
    leftover = sorted({t.text for t in root.iter() if t.text and t.text.startswith("\\")})
    return "".join(parts), ("unconverted commands: " + ", ".join(leftover)) if leftover else None


def mathml(latex: str | None, display: str = "block") -> Markup:
    """LaTeX to sanitized MathML markup.

    The converter's output is re-parsed and re-serialized through a whitelist of MathML elements and
    attributes, with all text escaped; when the LaTeX cannot be converted the escaped source is shown
    in a ``<code class="latex-fallback">`` instead (the plain-text statement is always shown too).
    """
    if not latex or not latex.strip():
        return Markup("")
    markup, problem = _mathml_cached(latex, display)
    if not markup:
        return Markup(
            f'<code class="latex-fallback" title="{html.escape(problem or "", quote=True)}">'
            f"{html.escape(latex)}</code>")
    if problem:
        markup += f'<span class="math-note">({html.escape(problem)})</span>'
    return Markup(markup)


_SVG_FORBIDDEN = re.compile(r"<\s*(script|foreignObject|iframe|object|embed)\b|\bon[a-z]+\s*=|javascript:",
                            re.IGNORECASE)
_SVG_EXTERNAL = re.compile(r"""(?:\bhref|\bsrc)\s*=\s*["'](?!#|data:)""", re.IGNORECASE)
_SVG_PROLOG = re.compile(r"^\s*(<\?xml[^>]*\?>\s*)?(<!DOCTYPE[^>]*>\s*)?", re.IGNORECASE | re.DOTALL)
_SVG_METADATA = re.compile(r"<metadata\b.*?</metadata>", re.IGNORECASE | re.DOTALL)


def inline_svg(svg: str) -> Markup:
    """An SVG document made fit to inline: prolog and metadata dropped; scripts, event handlers and
    references to anything outside the document refused.

    Raises
    ------
    ValueError
        The SVG contains a script, an event handler or an external reference (a bug upstream).
    """
    body = _SVG_METADATA.sub("", _SVG_PROLOG.sub("", svg, count=1))
    if not body.lstrip().startswith("<svg"):
        raise ValueError("figure is not an SVG document")
    if _SVG_FORBIDDEN.search(body):
        raise ValueError("figure SVG contains a script or an event handler")
    if _SVG_EXTERNAL.search(body):
        raise ValueError("figure SVG references an external resource")
    return Markup(body)


def fmt_num(value: Any, digits: int = 6) -> str:
    """Compact display of a scalar: ``%.{digits}g`` for floats, ``—`` for ``None``."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def solver_label(solver: dict[str, Any] | None) -> str:
    """``name (status)`` of a solver record, for the evidence table."""
    if not solver:
        return "—"
    name = solver.get("name", solver.get("solver", "solver"))
    status = solver.get("status")
    return f"{name} ({status})" if status is not None else str(name)


def is_matrix(value: Any, max_size: int = 12) -> bool:
    """A small non-empty list of equal-length lists of numbers, or a short list of numbers
    (at most ``max_size`` rows and columns): shown as a bracketed matrix."""
    if not isinstance(value, list) or not value or len(value) > max_size:
        return False
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return True
    return (all(isinstance(r, list) and 0 < len(r) <= max_size for r in value)
            and len({len(r) for r in value}) == 1
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for r in value for v in r))


def matrix_mathml(value: Any, digits: int = 4) -> Markup:
    """A numeric matrix (or row vector) as bracketed MathML."""
    rows = value if isinstance(value[0], list) else [value]
    latex = (r"\begin{bmatrix}" + r" \\ ".join(" & ".join(_latex_num(v, digits) for v in r) for r in rows)
             + r"\end{bmatrix}")
    return mathml(latex, display="inline")


def _latex_num(v: float, digits: int) -> str:
    s = f"{v:.{digits}g}"
    if "e" in s:
        m, e = s.split("e")
        return rf"{m}\times 10^{{{int(e)}}}"
    return s


_FLAT_LIST = re.compile(r"\[\s*([^\[\]{}]*?)\s*\]", re.DOTALL)


def to_json_text(value: Any, limit: int = 4000) -> str:
    """Pretty JSON with innermost lists on one line, cut at ``limit`` characters (the full value is
    in ``report.json``)."""
    text = json.dumps(value, indent=2, ensure_ascii=False)
    text = _FLAT_LIST.sub(lambda m: "[" + re.sub(r"\s*\n\s*", " ", m.group(1)) + "]", text)
    if len(text) > limit:
        text = text[:limit] + "\n… (truncated; the full value is in report.json)"
    return text


def compact(value: Any, limit: int = 160) -> str:
    """One-line display of a detail value."""
    if isinstance(value, (str, int, float, bool)) or value is None:
        text = fmt_num(value) if not isinstance(value, str) else value
    else:
        text = json.dumps(value, separators=(",", ":"), ensure_ascii=False)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def is_scalar(value: Any) -> bool:
    return value is None or isinstance(value, (str, int, float, bool))


def is_flat_mapping(value: Any) -> bool:
    """A small dict of scalars (shown inline as ``k = v · ...``)."""
    return isinstance(value, dict) and 0 < len(value) <= 8 and all(is_scalar(v) for v in value.values())


def is_records(value: Any) -> bool:
    """A list of dicts (shown as a table with one row per dict and one column per scalar key)."""
    return isinstance(value, list) and 0 < len(value) <= 500 and all(isinstance(v, dict) for v in value)


def record_columns(records: list[dict[str, Any]]) -> list[str]:
    """Keys whose values are scalars in every record, in first-seen order."""
    cols: list[str] = []
    for r in records:
        for k in r:
            if k not in cols:
                cols.append(k)
    return [k for k in cols if all(is_scalar(r.get(k)) for r in records)]


def inline_kv(value: dict[str, Any]) -> str:
    return " · ".join(f"{k} = {v if isinstance(v, str) else fmt_num(v)}" for k, v in value.items())


def obligation_anchor(ob_id: str) -> str:
    """HTML ``id`` of an obligation's entry (letters, digits, ``-`` and ``_`` only)."""
    return "ob-" + re.sub(r"[^A-Za-z0-9_-]", "-", ob_id)


def _unique_id(base: str, used: set[str]) -> str:
    base = re.sub(r"[^A-Za-z0-9_-]", "-", base)
    if not base[:1].isalpha():
        base = "x" + base
    cand, i = base, 2
    while cand in used:
        cand, i = f"{base}-{i}", i + 1
    used.add(cand)
    return cand


VERDICT_MARKS = {"proved": "✔", "holds": "✓", "refuted": "✗", "inconclusive": "?",
                 "reproduced": "✔", "consistent": "≈", "not reproducible": "?", "contradicted": "✗",
                 "no design": "✗", "check failed": "✗", "not attempted": "?"}


def verdict_class(verdict: str) -> str:
    return "v-" + re.sub(r"[^a-z]+", "-", str(verdict).lower()).strip("-")


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
                             autoescape=jinja2.select_autoescape(["html", "j2", "html.j2"], default=True),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    env.filters.update(mathml=mathml, svg=inline_svg, num=fmt_num, solver=solver_label, json=to_json_text, compact=compact,
                       matrix=matrix_mathml, anchor=obligation_anchor, vclass=verdict_class,
                       inline_kv=inline_kv, columns=record_columns)
    env.tests.update(matrix=is_matrix, scalar=is_scalar, flat_mapping=is_flat_mapping, records=is_records)
    env.globals.update(THEOREMS=registry().theorem_keys, THEOREM_LABELS=registry().labels, VERDICTS=VERDICTS,
                       REPRO_VERDICTS=REPRO_VERDICTS, MARKS=VERDICT_MARKS,
                       RECONSTRUCTION_NOTICE=RECONSTRUCTION_NOTICE)
    return env


def render_html(data: dict[str, Any]) -> str:
    """The HTML text of the report (no validation, no writing)."""
    by_theorem = {t: [e for e in data["ledger"] if e["theorem"] == t] for t in registry().theorem_keys}
    return _environment().get_template("report.html.j2").render(d=data, by_theorem=by_theorem,
                                                                 section_ids=SECTION_IDS)


# --------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------


def render_report(data: dict[str, Any], out_dir: Path) -> tuple[Path, Path]:
    """Validate ``data``, render it, and write ``out_dir/index.html`` and ``out_dir/report.json``.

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
    _atomic_write_pair([(json_path, json_text), (html_path, html_text)])
    return html_path, json_path


def _atomic_write_pair(files: list[tuple[Path, str]]) -> None:
    """Write several files so that either all are replaced or none is."""
    temps: list[Path] = []
    backups: dict[Path, Path] = {}
    replaced: list[Path] = []
    mode = 0o666 & ~_umask()  # what open() would have given; mkstemp's files are 0600
    try:
        for path, text in files:
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            temps.append(Path(tmp))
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
    from rich.progress import BarColumn, MofNCompleteColumn, SpinnerColumn, TextColumn, TimeElapsedColumn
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


def main_report(specs: Sequence[Path] | None, out_dir: Path, profile: str = "ci", seed: int = 20261214,
                *, echo: Callable[[str], None] | None = None, workers: int | None = None,
                scheduler: str | None = None) -> int:
    """Produce the report in ``out_dir``; the ``gpc-verify report`` command.

    Parameters
    ----------
    specs : sequence of Path or None
        User spec files.
    out_dir : Path
        Output directory (``index.html``, ``report.json``).
    profile : {"ci", "thorough"}
    seed : int

    Returns
    -------
    int
        0 when the report was produced, whatever its verdicts; 2 when a spec file is bad input
        (``SpecError``, the message names the field; the CLI's convention); 1 when the report could
        not be produced for any other reason. The reason is printed on stderr, without a traceback.
    """
    from .errors import GpcError, SpecError

    say = echo or (lambda msg: print(msg))
    out_dir = Path(out_dir)
    try:
        check_writable(out_dir)  # fail before the long run, not after it
    except OSError as exc:
        _fail(f"cannot write the report to {out_dir}: {exc.strerror or exc}")
        return 1
    try:
        with _console_progress(sys.stdout.isatty()) as prog:
            data = collect_report_data(list(specs) if specs else None, profile, seed, prog, workers=workers,
                                       scheduler=scheduler)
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
        f"({', '.join(f'{total[v]} {v}' for v in VERDICTS)})")
    return 0


def _fail(reason: str) -> None:
    print(f"gpc-verify report: error: {reason}", file=sys.stderr)
