"""gpc_verify: a verification suite for Xi et al., "Completely Distributed Guaranteed-performance
Consensualization for High-order Multiagent Systems with Switching Topologies".

The documented API is listed in ``__all__`` and loaded on first use (``import gpc_verify`` stays
cheap: the solvers are imported only when a design or a simulation is asked for). The functions
``registry.registry``, ``simulate.simulate`` and ``falsify.falsify`` share their module's name
and are reached through the module (``gpc_verify.simulate.simulate``): a package attribute of
the same name would be replaced by the module as soon as it is imported.

Homes of the ideas: ``registry`` (the paper's claims as data), ``model`` (agents, graphs,
switching), ``spec`` (TOML spec files), ``design`` (Theorems 1-2, Corollaries 1-2, audit of given
gains), ``simulate`` (protocol (2)), ``pipeline`` (spec -> design -> run -> certificate, once),
``ledger`` + ``gpc_verify.proofs`` (the proof obligations), ``certificates`` (exact rational
certificates), ``strategies``/``falsify`` (hypothesis), ``reproduce`` (Section V), ``report``.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_EXPORTS: dict[str, str] = {
    # the paper as data
    "Registry": "registry", "Claim": "registry", "Paper": "registry",
    # verdicts
    "Verdict": "verdict", "Kind": "verdict", "Evidence": "verdict", "Outcome": "verdict", "Check": "verdict",
    # errors
    "SpecError": "errors", "DesignError": "errors",
    # model and spec files
    "Agent": "model", "Topology": "model", "Spec": "spec", "load_spec": "spec", "loads_spec": "spec",
    # design (Theorems 1-2, Corollaries 1-2, audit)
    "Design": "design", "design_theorem1": "design", "design_theorem2": "design",
    "design_corollary1": "design", "design_corollary2": "design", "audit_given": "design",
    "design_for_spec": "design",
    # simulation of protocol (2) and the one pipeline
    "SimResult": "simulate", "SpecRun": "pipeline", "run_file": "pipeline",
    # the ledger
    "run_ledger": "ledger", "load_obligations": "ledger", "decides": "ledger", "Context": "ledger",
    "Obligation": "ledger", "ObligationResult": "ledger",
    # falsification and exact certificates
    "falsifiable": "falsify", "run_property": "falsify",
    "certify_design": "certificates", "check_certificate": "certificates",
    # the report
    "main_report": "report",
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
