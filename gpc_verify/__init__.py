"""gpc_verify: a verification suite for Xi et al., "Completely Distributed Guaranteed-performance
Consensualization for High-order Multiagent Systems with Switching Topologies".

The documented API is listed in ``__all__`` and loaded on first use (``import gpc_verify`` stays
cheap: the solvers are imported only when a design or a simulation is asked for). The functions
``registry.registry``, ``simulate.simulate`` and ``falsify.falsify`` share their module's name
and are reached through the module (``gpc_verify.run.simulate.simulate``): a package attribute of
the same name would be replaced by the module as soon as it is imported.

Homes of the ideas, one subpackage per layer (low to high): ``core`` (verdicts, errors, validation,
tolerances), ``claims`` (the paper's claims as data, the ledger), ``inputs`` (model, spec files),
``design`` (Theorems 1-2, Corollaries 1-2, audit of given gains), ``exact`` (exact rational
certificates), ``run`` (protocol (2), the pipeline spec -> design -> run -> certificate),
``search`` (hypothesis, the falsifier), ``gpc_verify.proofs`` (the deciders, one folder per paper),
``report`` (findings, referee, HTML/JSON, Section V) and ``cli``.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_EXPORTS: dict[str, str] = {
    # the paper as data
    "Registry": "claims.registry", "Claim": "claims.registry", "Paper": "claims.registry",
    # verdicts
    "Verdict": "core.verdict", "Kind": "core.verdict", "Evidence": "core.verdict", "Outcome": "core.verdict",
    "Check": "core.verdict",
    # errors
    "SpecError": "core.errors", "DesignError": "core.errors",
    # model and spec files
    "Agent": "inputs.model", "Topology": "inputs.model", "Spec": "inputs.spec", "load_spec": "inputs.spec",
    "loads_spec": "inputs.spec",
    # design (Theorems 1-2, Corollaries 1-2, audit)
    "Design": "design.methods", "design_theorem1": "design.methods", "design_theorem2": "design.methods",
    "design_corollary1": "design.methods", "design_corollary2": "design.methods", "audit_given": "design.methods",
    "design_for_spec": "design.methods",
    # simulation of protocol (2) and the one pipeline
    "SimResult": "run.sim_result", "SpecRun": "run.pipeline", "run_file": "run.pipeline",
    # the ledger
    "run_ledger": "claims.ledger", "load_obligations": "claims.ledger", "decides": "claims.ledger",
    "Context": "claims.ledger",
    "Obligation": "claims.ledger", "ObligationResult": "claims.ledger",
    # falsification and exact certificates
    "falsifiable": "search.margins", "run_property": "search.properties",
    "certify_design": "exact.certificates", "check_certificate": "exact.certificates",
    # the report
    "main_report": "report.build",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'gpc_verify' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"gpc_verify.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
