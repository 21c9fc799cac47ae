"""Assembling the report's data from computed parts, and the report.json schema.

:func:`assemble_report_data` turns the ledger entries, the Section V reproduction and the user
specs' entries into the one plain-JSON ``dict`` of the report (verdicts per theorem, findings,
limits, proof graphs, reproduction commands, referee report, provenance, and the sections of
:data:`gpc_verify.report.sections.SECTIONS` that bring their own data);
:func:`attach_finding_figures` draws the findings' figures from their counterexamples;
:func:`load_schema`, :func:`validate_report_data` and :func:`read_report_json` are the schema of
``report.json`` and its strict reading back.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import jsonschema

from gpc_verify.claims import ledger as _ledger
from gpc_verify.claims.registry import registry, schema_enums
from gpc_verify.core.verdict import Verdict, jsonable
from gpc_verify.report import findings as _findings
from gpc_verify.report.provenance import _now, _solver_row, _version, provenance
from gpc_verify.report.sections import data_sections
from gpc_verify.run import pipeline

SCHEMA_VERSION = 1
TITLE = "gpc_verify verification report"


VERDICTS = tuple(v.value for v in Verdict)
REPRO_VERDICTS = ("reproduced", "consistent", "not reproducible", "contradicted")
LEDGER_FINDING_VERDICTS = ("refuted", "inconclusive")
REPRO_FINDING_VERDICTS = ("contradicted", "not reproducible")

SCHEMA_PATH = Path(__file__).resolve().parent / "schemas" / "report.schema.json"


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
    for section in data_sections():  # sections that bring data of their own (the table's extension point)
        assert section.key is not None and section.build is not None
        data[section.key] = jsonable(section.build(data))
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
    for section in data_sections():  # each section that adds a key of report.json brings its schema
        assert section.key is not None
        schema["properties"][section.key] = section.schema
        if section.key not in schema["required"]:
            schema["required"].append(section.key)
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
