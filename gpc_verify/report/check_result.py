"""The ratings of ``gpc-verify check``: one :class:`Guarantee` per property, and their summaries.

A :class:`CheckResult` holds the guarantees of one spec (``hypotheses``, ``consensus``,
``cost_bound`` and, for Corollaries 1-2 of Xi et al., ``cost_bound_corollary``), each
``guaranteed``, ``not-guaranteed`` or ``violated`` with its basis, evidence, margin and fix (a spec
diff); :func:`summary_line`, :func:`brief` and :func:`run_verdicts` are the lines and the JSON
that ``check``, ``design`` and ``simulate`` print. The decisions themselves are
:func:`gpc_verify.report.system_check.check_run`'s.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

GUARANTEED, NOT_GUARANTEED, VIOLATED = "guaranteed", "not-guaranteed", "violated"
STATUSES = (GUARANTEED, NOT_GUARANTEED, VIOLATED)


@dataclass
class Guarantee:
    """One guarantee of the system: ``property``, ``status`` (guaranteed | not-guaranteed |
    violated), the statement it rests on (``basis``), the ``evidence`` computed for this spec,
    the ``margin`` to the statement's condition and the ``fix`` (a spec diff) when not guaranteed."""

    property: str
    status: str
    basis: str
    evidence: dict[str, Any] = field(default_factory=dict)
    margin: dict[str, Any] | None = None
    fix: dict[str, Any] | None = None
    headline: str = ""

    def to_json(self) -> dict[str, Any]:
        from gpc_verify.core.verdict import jsonable

        return jsonable({"property": self.property, "status": self.status, "basis": self.basis,
                         "evidence": self.evidence, "margin": self.margin, "fix": self.fix,
                         "headline": self.headline})


@dataclass
class CheckResult:
    """The guarantees of one spec (:func:`check_run`)."""

    spec: str
    title: str
    design: dict[str, Any]
    guarantees: list[Guarantee]
    boundary: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)

    def guarantee(self, prop: str) -> Guarantee:
        return next(g for g in self.guarantees if g.property == prop)

    @property
    def all_guaranteed(self) -> bool:
        return all(g.status == GUARANTEED for g in self.guarantees)

    @property
    def exit_code(self) -> int:
        """0 when every guarantee is ``guaranteed``, else 1 (the CLI's contract)."""
        return 0 if self.all_guaranteed else 1

    def summary(self) -> str:
        """The one-line guarantee summary (also carried by ``design`` and ``simulate``)."""
        return summary_line(self)

    def to_json(self) -> dict[str, Any]:
        from gpc_verify.core.verdict import jsonable

        return jsonable({"spec": self.spec, "title": self.title, "design": self.design,
                         "guarantees": [g.to_json() for g in self.guarantees], "boundary": self.boundary,
                         "summary": self.summary(), "notes": self.notes})

    def text(self) -> str:
        """One line per guarantee, then the details."""
        lines = [f"check: {self.title or self.spec}", f"  spec: {self.spec}"]
        for g in self.guarantees:
            lines.append(f"  {g.property:<11} {g.status.upper():<15} {g.headline}")
        lines.append("")
        lines.append(f"summary: {self.summary()}")
        for g in self.guarantees:
            lines.append("")
            lines.append(f"{g.property}: {g.status}")
            lines.append(f"  basis: {g.basis}")
            for k, v in g.evidence.items():
                lines.append(f"  {k}: {_short(v)}")
            if g.margin:
                lines.append("  margin: " + ", ".join(f"{k} = {_short(v)}" for k, v in g.margin.items()))
            if g.fix:
                lines.append(f"  fix ({g.fix.get('basis', '')}):")
                for ln in str(g.fix.get("diff", "")).splitlines():
                    lines.append(f"    {ln}")
                for alt in g.fix.get("alternatives", []):
                    lines.append(f"  or ({alt.get('basis', '')}):")
                    for ln in str(alt.get("diff", "")).splitlines():
                        lines.append(f"    {ln}")
                if g.fix.get("note"):
                    lines.append(f"  note: {g.fix['note']}")
        for n in self.notes:
            lines.append(f"note: {n}")
        return "\n".join(lines)


def _short(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_short(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_short(x) for x in v) + "]"
    return str(v)


def summary_line(res: CheckResult) -> str:
    """``hypotheses guaranteed; consensus (reset 'one') NOT GUARANTEED (...); cost_bound guaranteed (...)``."""
    parts = []
    for g in res.guarantees:
        word = g.status if g.status == GUARANTEED else g.status.upper()
        label = g.property
        if g.property == "consensus":
            label = f"consensus (reset {res.design.get('reset', 'one')!r})"
        parts.append(f"{label} {word}" + (f" ({g.headline})" if g.headline else ""))
    return "; ".join(parts)


def run_verdicts(res: CheckResult) -> dict[str, Any]:
    """The verdicts of the simulated run behind ``res`` (what ``gpc-verify simulate`` states):
    ``consensus_reached`` (disagreement at the horizon <= the falsifier's threshold times the initial
    one; ``None`` when the run cannot decide it) and ``jx_le_jstar`` (``J_x(h) <= J*(h)`` at every
    sample, relative tolerance ``J_TOL``; ``None`` without J*)."""
    from gpc_verify.core.tolerances import J_TOL

    cons = res.guarantee("consensus").evidence.get("simulation") or {}
    cost = res.guarantee("cost_bound").margin or {}
    m = cost.get("min over the run of (J* - J_x) / J*")
    out: dict[str, Any] = {
        "consensus_reached": (cons.get("reached") if cons.get("decided") else None),
        "disagreement_ratio_final": cons.get("disagreement_ratio_final"),
        "consensus_threshold": cons.get("threshold"),
        "jx_le_jstar": None if m is None else bool(m >= -J_TOL),
        "jx_le_jstar_margin": m, "tolerance": J_TOL,
    }
    if "cost_bound_corollary" in [g.property for g in res.guarantees]:
        cm = (res.guarantee("cost_bound_corollary").margin or {}).get("min over the run of (J*_cor - J_x) / J*_cor")
        out["jx_le_jstar_corollary"] = None if cm is None else bool(cm >= -J_TOL)
    return out


def run_verdicts_text(v: dict[str, Any]) -> list[str]:
    """``this run: ...`` lines for the text output of ``simulate``."""
    lines = []
    c = v.get("consensus_reached")
    ratio = v.get("disagreement_ratio_final")
    if c is None:
        lines.append("this run: consensus not decided on the horizon")
    else:
        lines.append(f"this run: consensus {'reached' if c else 'NOT reached'} (disagreement at h / initial = "
                     f"{ratio:.3g}, threshold {v.get('consensus_threshold'):g})")
    j = v.get("jx_le_jstar")
    if j is not None:
        lines.append(f"this run: J_x <= J* {'holds' if j else 'FAILS'} at every sample (worst relative margin "
                     f"{v['jx_le_jstar_margin']:.3g}, tolerance {v['tolerance']:g})")
    jc = v.get("jx_le_jstar_corollary")
    if jc is not None:
        lines.append(f"this run: the paper's J_x <= J*_cor {'holds' if jc else 'FAILS'}")
    return lines


def brief(res: CheckResult) -> dict[str, Any]:
    """The guarantee summary carried by ``design --json`` and ``simulate --json``:
    ``{"summary", "statuses", "all_guaranteed", "command"}``."""
    return {"summary": res.summary(), "statuses": {g.property: g.status for g in res.guarantees},
            "all_guaranteed": res.all_guaranteed,
            "command": "gpc-verify check SPEC (details, evidence and fixes)"}
