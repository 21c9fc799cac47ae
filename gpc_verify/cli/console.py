"""Human output of the command line: rich tables with rounded numbers.

``--json`` gives every number at full precision; the tables here are for reading. Off a terminal
rich prints the same tables without colour, so the output can be piped or pasted into a review.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from rich import box
from rich.console import Console
from rich.table import Table
from rich.text import Text

from gpc_verify.inputs.method import Method

VERDICT_STYLE = {"proved": "bold green", "proved on instances": "green", "holds": "blue", "refuted": "bold red",
                 "inconclusive": "yellow",
                 "not refuted": "green", "undecided": "yellow", "pass": "green", "FAIL": "bold red",
                 "conclusion-false": "bold red", "proof-gap": "red", "wrong-remark": "magenta", "slip": "yellow"}


def console() -> Console:
    """The console of a CLI run (stdout; no colour when piped; 120 columns when piped, so the
    tables stay readable in a file or a review)."""
    import sys

    return Console(highlight=False, soft_wrap=False, width=None if sys.stdout.isatty() else 120)


def num(value: Any, digits: int = 4) -> str:
    """A number rounded for reading: ``digits`` significant digits, ``—`` for ``None``/NaN."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    try:
        f = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(f):
        return "—" if math.isnan(f) else ("∞" if f > 0 else "-∞")
    return f"{f:.{digits}g}"


def verdict_text(verdict: str) -> Text:
    style = VERDICT_STYLE.get(verdict) or ("green" if verdict.startswith("proved on") else "")
    return Text(verdict, style=style)


def matrix_text(M: Any, digits: int = 4) -> str:
    """A small matrix as aligned rows of rounded numbers (``n/a`` for ``None``)."""
    if M is None:
        return "n/a"
    arr = np.atleast_2d(np.asarray(M, dtype=float))
    cells = [[num(v, digits) for v in row] for row in arr]
    width = max(len(c) for row in cells for c in row)
    return "\n".join("[ " + "  ".join(c.rjust(width) for c in row) + " ]" for row in cells)


def _kv_table(title: str, rows: Iterable[tuple[str, Any]]) -> Table:
    t = Table(title=title, box=box.ROUNDED, show_header=False, title_justify="left", pad_edge=True)
    t.add_column("quantity", style="bold")
    t.add_column("value", overflow="fold")
    for k, v in rows:
        t.add_row(k, v if isinstance(v, Text) else str(v))
    return t


def checks_table(checks: Sequence[Any], title: str = "checks") -> Table:
    """A-posteriori checks (``verdict.Check``): name, value, tolerance, result."""
    t = Table(title=title, box=box.ROUNDED, title_justify="left")
    t.add_column("check", overflow="fold", max_width=60)
    t.add_column("value", justify="right")
    t.add_column("tolerance", justify="right")
    t.add_column("result")
    for c in checks:
        t.add_row(c.name, num(c.value), num(c.tolerance), verdict_text("pass" if c.passed else "FAIL"))
    return t


# --------------------------------------------------------------------------------------
# design / simulate
# --------------------------------------------------------------------------------------


def print_design(out: Console, spec: Any, design: Any) -> None:
    """``gpc-verify design``: the method, the gains, the certificate and the checks."""
    label = {Method.THEOREM1: "R", Method.THEOREM2: "P", Method.COROLLARY1: "Rt^-1", Method.COROLLARY2: "Pt^-1",
             Method.GIVEN: "certificate R"}.get(design.method, "R")
    from gpc_verify.core.solverlog import describe

    sv = describe(design.solver) or {}
    out.print(_kv_table(spec.title or str(spec.source), [
        ("method", design.method), ("gamma", num(design.gamma)), ("epsilon", num(design.epsilon)),
        ("solver", f"{sv.get('name', '—')} ({sv.get('status', '—')}; {sv.get('version', '')})"),
        (label, matrix_text(design.R)), ("K_u", matrix_text(design.K_u)), ("K_w", matrix_text(design.K_w)),
    ]))
    out.print(checks_table(design.checks, "a-posteriori checks"))
    for n in design.notes:
        out.print(f"note: {n}")


def print_simulation(out: Console, spec: Any, data: dict[str, Any], refutations: list[dict[str, Any]]) -> None:
    """``gpc-verify simulate``: costs, V bookkeeping and, for a stored counterexample, the claims it
    refutes with the verdict of this run."""
    lyap = data.get("lyapunov") or {}
    jumps = lyap.get("jumps") or []
    ups = [j for j in jumps if j.get("before") is not None and j["after"] > j["before"]]
    rows: list[tuple[str, Any]] = [
        ("design", data.get("design_method", "—")), ("horizon", num(data.get("horizon"))),
        ("J_x(h)", num(data.get("J_x"))), ("J*(h) (Theorem form)", num(data.get("J_star"))),
        ("J*_x(0)", num(data.get("J_star_x0"))), ("J*_cor(h) (Corollary form)", num(data.get("J_star_corollary"))),
        ("disagreement at h: max_i ||x_i - x_bar||", num(data.get("disagreement_final"))),
        ("largest weight w_ik", num(data.get("max_weight"))),
        ("V: largest increase between switches", num(lyap.get("max_increase_between_switches"))),
        ("V: switching instants that raise V", f"{len(ups)} of {len(jumps)}"),
    ]
    integ = data.get("integrator")
    if isinstance(integ, dict):
        rows.append(("integrator", (f"{integ.get('method', '')} rtol {num(integ.get('rtol'))} "
                                    f"atol {num(integ.get('atol'))}")))
    if data.get("certificate_note"):
        rows.append(("note", data["certificate_note"]))
    out.print(_kv_table(spec.title or str(spec.source), rows))
    if refutations:
        t = Table(title="claims this spec is a counterexample to, decided on this run", box=box.ROUNDED,
                  title_justify="left")
        t.add_column("claim", style="bold")
        t.add_column("paper's claim", no_wrap=True)
        t.add_column("where the paper states it", overflow="fold", max_width=40)
        t.add_column("margin", justify="right")
        t.add_column("this run")
        for r in refutations:
            t.add_row(r["claim"], (r.get("paper_claims") or ["—"])[0], r["location"], num(r["margin"]),
                      verdict_text(r["verdict"]))
        out.print(t)
        for r in refutations:
            claims = r.get("paper_claims") or []
            refd = f" (the paper's {claims[0]}, ledger id)" if claims else ""
            out.print(f"{r['claim']}{refd}: {r['description']}")
            out.print(f"  this run: {r['verdict'].upper()} (margin {num(r['margin'])}, "
                      f"tolerance {num(r['tolerance'])})")


# --------------------------------------------------------------------------------------
# ledger / falsify / explain
# --------------------------------------------------------------------------------------


def print_ledger(out: Console, results: Sequence[Any], summary: dict[str, dict[str, int]]) -> None:
    """``gpc-verify ledger``: one row per obligation (verdict, where in the paper, cases, tolerance,
    the one-line summary), then the counts."""
    t = Table(box=box.ROUNDED, title="proof ledger", title_justify="left")
    t.add_column("verdict")
    t.add_column("obligation", style="bold", no_wrap=True)
    t.add_column("where", overflow="fold", max_width=28)
    t.add_column("cases", justify="right")
    t.add_column("tol", justify="right")
    t.add_column("summary", overflow="fold", max_width=70)
    current = None
    for r in results:
        ob = r.obligation
        if ob.theorem != current:
            if current is not None:
                t.add_section()
            current = ob.theorem
        ev = r.outcome.evidence
        label = r.outcome.label() if hasattr(r.outcome, "label") else r.outcome.verdict.value
        t.add_row(verdict_text(label), ob.id, ob.location, num(ev.cases), num(ev.tolerance, 2), r.outcome.summary)
    out.print(t)
    s = Table(box=box.ROUNDED, title="summary", title_justify="left")
    s.add_column("part")
    verdicts = list(next(iter(summary.values())).keys()) if summary else []
    for v in verdicts:
        s.add_column(v, justify="right")
    for part, row in summary.items():
        s.add_row(part, *[str(row[v]) for v in verdicts])
    out.print(s)


def print_falsify(out: Console, claim: Any, res: Any, seed: int, max_rhs: int | None = None) -> None:
    """``gpc-verify falsify CLAIM``: the claim, the search (with its work per case ``max_rhs``), the
    best margin and the counterexample."""
    bm = res.best_margin
    rows: list[tuple[str, Any]] = [
        ("claim", f"{claim.name} ({claim.location})"), ("statement", claim.description),
        ("evaluations", str(res.evaluations)), ("seed", str(seed)), ("method", str(res.method)),
        ("best margin", f"{num(bm)} (tolerance {num(claim.tolerance)}; below -tolerance is a counterexample)"
         if math.isfinite(bm) else "none (no case in scope was decided)"),
    ]
    if max_rhs is not None:
        rows.insert(4, ("work per case", f"at most {max_rhs} right-hand-side evaluations (past it: timeout)"))
    if res.refuted and res.path is not None:
        rows.append(("result", Text("COUNTEREXAMPLE (written to the file below)", style="bold red")))
    elif math.isfinite(bm) and bm < -claim.tolerance:
        rows.append(("result", ("negative margin not confirmed as a counterexample: "
                                f"{res.details.get('not_confirmed', '')}")))
    else:
        rows.append(("result", "no counterexample found within the budget"))
    counts = getattr(res, "counts", None) or {}
    rows.append(("verdict", f"{res.verdict.value} (evaluations: {', '.join(f'{k} {n}' for k, n in counts.items())})"))
    out.print(_kv_table("falsification", rows))
    if res.refuted and res.path is not None:  # plain lines: a path or command is never wrapped
        print(f"COUNTEREXAMPLE written to {res.path}")
        print(f"reproduce: gpc-verify simulate {res.path}")


def print_claims(out: Console, claims: Iterable[Any]) -> None:
    """``gpc-verify falsify --list``."""
    t = Table(box=box.ROUNDED, title="claims the falsifier attacks", title_justify="left")
    t.add_column("claim", style="bold", no_wrap=True)
    t.add_column("where the paper states it", overflow="fold", max_width=36)
    t.add_column("statement", overflow="fold", max_width=80)
    for c in claims:
        t.add_row(c.name, c.location, c.description)
    out.print(t)


def print_explain(out: Console, kind: str, record: dict[str, Any]) -> None:
    """``gpc-verify explain ID``: one obligation (``kind="obligation"``) or finding."""
    if kind == "finding":
        rows = [("finding", record["id"]), ("severity", verdict_text(record["severity"])),
                ("title", record["title"]),
                ("paper's claim", f"{record['claim']['location']}: {record['claim']['text']}"),
                ("obligations", ", ".join(record["obligations"])),
                ("counterexample", record.get("counterexample") or "—"),
                ("reproduce", record.get("reproduce") or "—")]
        if record.get("repair"):
            rp = record["repair"]
            rows.append(("suggested repair", f"{rp['id']}: {rp['text']} ({rp['verdict']})"))
        out.print(_kv_table("finding", rows))
        return
    ev = record["evidence"]
    rows = [("obligation", record["id"]), ("where", record["location"]), ("kind", record["kind"]),
            ("verdict", verdict_text(record["verdict"])), ("statement", record["statement_text"]),
            ("summary", record.get("summary") or "—"), ("method", ev.get("method") or "—"),
            ("cases", num(ev.get("cases"))), ("failures", num(ev.get("failures"))),
            ("tolerance", num(ev.get("tolerance"), 3)), ("seed", num(ev.get("seed")))]
    sv = ev.get("solver")
    if sv:
        rows.append(("solver", f"{sv.get('name')} ({sv.get('status')}; {sv.get('version', '?')})"))
    out.print(_kv_table("obligation", rows))
    from gpc_verify.report.evidence_view import evidence_rows

    details = {k: v for k, v in (ev.get("details") or {}).items() if k != "traceback"}
    for title, obj in (("evidence", details), ("counterexample", ev.get("counterexample") or {})):
        shown = [(k, v) for k, v in evidence_rows(obj, skip=("spec_toml",))]
        if shown:
            out.print(_kv_table(title, shown))
    if (ev.get("counterexample") or {}).get("spec_toml"):
        out.print("counterexample as a spec file:")
        out.print(ev["counterexample"]["spec_toml"], markup=False, highlight=False)
