"""Exact rational certificates for the Riccati and LMI conditions of Theorems 1-2 and Corollaries 1-2.

A floating-point solver that reports "optimal" proves nothing: its matrix may violate the
inequality by ``1e-5``. This module turns a numeric solution into a *proof* in exact rational
arithmetic, or says why it cannot.

Method (the rounding-projection method of Peyrl and Parrilo, "Computing sum of squares
decompositions with rational coefficients", Theoretical Computer Science 409, 2008):

1. the inputs ``A, B, Q, gamma, epsilon, mu, K_u`` are read as *exact* rationals (see
   :func:`to_fraction`);
2. the numeric variables (``R``, ``P``, ``Rt``, ``Pt``, ``gamma``) are rounded to the nearest
   multiple of ``10**-k``;
3. the rounded point is projected *exactly* onto the affine constraints: symmetry
   ``X -> (X + X^T)/2`` and, for the audits of given gains, the orthogonal (Frobenius)
   projection onto ``{R = R^T : B^T R = K_u}`` (:func:`project_onto_gain_constraint`);
4. every matrix inequality is decided exactly: ``M < 0`` iff every pivot of the
   ``LDL^T`` factorization of ``-M`` over the rationals is ``> 0``
   (:func:`ldl_pivots`); ``M <= 0`` by an exact ``LDL^T`` with symmetric pivoting that accepts
   zero pivots only with zero rows (:func:`is_positive_semidefinite`);
5. ``k = 4, 6, 8, ...`` is increased until the exact check succeeds or ``max_digits`` is reached.

Only *strict* inequalities survive rounding: if the numeric solution has no margin (for
example the stabilizing solution of the Riccati *equation*, which the Theorem 1 and Theorem 2
designs use, makes the inequality an equality), no rounding proves it, and the certificate is
``inconclusive`` with the reason ``no strict margin``. :func:`certify_theorem1_strict` and
:func:`certify_theorem2_strict` offer a strict variant: they solve the Riccati equation with
``2Q`` replaced by ``2(1 + delta) Q``, so that the left-hand side is ``-2 delta Q < 0``, prove
the hypothesis of the theorem for *that* ``R``, and state how far its gain is from the design's.

The matrix conditions of each kind are listed in :mod:`gpc_verify.exact.kinds`.

Layout: exact rational matrices and definiteness in :mod:`gpc_verify.exact.rational`, rounding and
projection in :mod:`gpc_verify.exact.projection`, the kinds and their claims in
:mod:`gpc_verify.exact.kinds`, the exact checker of certificate files in
:mod:`gpc_verify.exact.checker`; this module holds :func:`certify` and its front ends. Every name of
those modules that belongs to the public API is re-exported here.

Certificates are JSON files (format ``gpc_verify-certificate/1``) whose numbers are rational
strings ``"p/q"``; :func:`check_certificate` re-checks one with exact arithmetic only
(``fractions.Fraction``; no floats, no solvers); ``gpc-verify check-certificate FILE`` is its
command-line entry point (exit 0 valid, 1 invalid, 2 unreadable or bad format).

Input conventions
-----------------
Inputs are exact rationals: ``int``, :class:`fractions.Fraction`, ``sympy.Rational``, strings
such as ``"-27/8"``, ``"-3.375"`` or ``"1e-3"``, and floats. A float ``x`` is converted with
``Fraction(repr(x))``, the exact rational of its *shortest decimal string* (so ``0.1`` means
``1/10``, not the binary double nearest to it). Matrices are nested sequences or numpy arrays; a
one-dimensional ``B`` is a column, a one-dimensional ``K_u`` is a row.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.core.tolerances import TIGHT_MARGIN_RTOL
from gpc_verify.core.validate import check_system
from gpc_verify.core.verdict import Evidence, Outcome, Verdict
from gpc_verify.design.riccati import solve_stabilizing
from gpc_verify.exact.checker import CertificateFormatError, check_certificate
from gpc_verify.exact.kinds import CREATED_BY, FORMAT, KINDS, Claim, check_shapes, parse_inputs, parse_variables
from gpc_verify.exact.kinds import kind as kind_spec
from gpc_verify.exact.projection import (
    GainProjector,
    ProjectionInfeasible,
    project_onto_gain_constraint,
    round_fraction,
    round_matrix,
)
from gpc_verify.exact.rational import (
    ND,
    NSD,
    PD,
    PSD,
    ZERO,
    FMat,
    accepts,
    decide,
    eye,
    is_negative_definite,
    is_negative_semidefinite,
    is_positive_definite,
    is_positive_semidefinite,
    ldl_pivots,
    qstr,
    sym,
    to_floats,
    to_fraction,
    to_fraction_matrix,
)
from gpc_verify.inputs.method import RICCATI_METHODS, Method

__all__ = [
    "FORMAT",
    "KINDS",
    "Certificate",
    "CertificateFormatError",
    "DesignLike",
    "certify",
    "certify_design",
    "certify_theorem1_strict",
    "certify_theorem2_strict",
    "check_certificate",
    "to_fraction",
    "to_fraction_matrix",
    "round_fraction",
    "ldl_pivots",
    "is_positive_definite",
    "is_negative_definite",
    "is_positive_semidefinite",
    "is_negative_semidefinite",
    "project_onto_gain_constraint",
    "ProjectionInfeasible",
]



class DesignLike(Protocol):
    """What :func:`certify_design` reads of a design (:class:`gpc_verify.design.methods.Design` has it)."""

    @property
    def method(self) -> str: ...
    @property
    def gamma(self) -> float | None: ...
    @property
    def epsilon(self) -> float | None: ...
    @property
    def R(self) -> np.ndarray | None: ...
    @property
    def Rtilde(self) -> np.ndarray | None: ...
    @property
    def K_u(self) -> np.ndarray | None: ...
    @property
    def mu(self) -> float: ...


# --------------------------------------------------------------------------------------------
# certificates
# --------------------------------------------------------------------------------------------


def _mat_json(M: FMat) -> list[list[str]]:
    return [[qstr(v) for v in r] for r in M]


def _val_json(v: Any) -> Any:
    return qstr(v) if isinstance(v, Fraction) else _mat_json(v)


@dataclass
class Certificate:
    """An exact rational certificate (or the record of a failed attempt).

    Attributes
    ----------
    kind
        One of :data:`KINDS`.
    inputs, variables
        Exact rationals (``Fraction`` scalars, lists of rows of ``Fraction``).
    claims
        One dict per matrix claim: ``name``, ``expression``, ``matrix`` (the relation that was
        proved, or the required one if it failed), ``source`` (the paper's statement), ``holds``.
    outcome
        :class:`~gpc_verify.core.verdict.Outcome`: ``proved`` (exact certificate) or ``inconclusive``
        with the reason in ``outcome.summary`` and ``outcome.evidence.details["reason"]``.
    precision_digits
        ``k`` of the rounding ``10**-k`` that gave the certificate (``None`` if the variables were
        checked as given).
    derived
        Exact consequences recomputed by the checker (``K_u = B^T R``; ``B^T Rt^-1`` for the
        corollaries).
    """

    kind: str
    inputs: dict[str, Any]
    variables: dict[str, Any] | None
    claims: list[dict[str, Any]]
    outcome: Outcome
    precision_digits: int | None
    derived: dict[str, FMat] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    created_by: str = CREATED_BY

    @property
    def proved(self) -> bool:
        return self.outcome.verdict is Verdict.PROVED

    @property
    def reason(self) -> str:
        return str(self.outcome.evidence.details.get("reason", ""))

    def to_json(self) -> dict[str, Any]:
        """The certificate as JSON data: every number is a rational string ``"p/q"``."""
        return {
            "format": FORMAT,
            "kind": self.kind,
            "paper": KINDS[self.kind].source,
            "inputs": {k: _val_json(v) for k, v in self.inputs.items()},
            "variables": {k: _val_json(v) for k, v in (self.variables or {}).items()},
            "derived": {k: _mat_json(v) for k, v in self.derived.items()},
            "claims": [dict(c) for c in self.claims],
            "verdict": self.outcome.verdict.value,
            "reason": self.reason,
            "precision_digits": self.precision_digits,
            "created_by": self.created_by,
            "notes": list(self.notes),
        }

    def write(self, path: str | Path) -> Path:
        """Write :meth:`to_json` to ``path`` (UTF-8, indented); returns the path."""
        p = Path(path)
        p.write_text(json.dumps(self.to_json(), indent=1) + "\n", encoding="utf-8")
        return p


def _evaluate(claims: Iterable[Claim]) -> list[tuple[Claim, str | None, str]]:
    """For each claim the strongest accepted relation that holds exactly (or None) and a detail."""
    out = []
    for c in claims:
        got: str | None = None
        detail = ""
        for rel in accepts(c.relation):
            ok, detail = decide(rel, c.matrix)
            if ok:
                got = rel
                break
        out.append((c, got, detail))
    return out


def _numeric_margin(c: Claim) -> tuple[float, float]:
    """(signed margin, scale) from floating-point eigenvalues of the exact matrix: margin > 0
    means the claim holds strictly with that much room; ``scale = max(1, max |M_ij|)`` is what a
    margin is compared with (a claim is *tight* when ``|margin| <= TIGHT_MARGIN_RTOL * scale``).
    Diagnostics only, never a verdict."""
    M = to_floats(c.matrix)
    scale = max(1.0, float(np.max(np.abs(M))))      # claim matrices are never empty
    if c.relation == ZERO:
        return -float(np.max(np.abs(M))), scale
    w = np.linalg.eigvalsh((M + M.T) / 2)
    margin = float(w[0]) if c.relation in (PD, PSD) else float(-w[-1])
    return margin, scale


def _claim_json(c: Claim, got: str | None) -> dict[str, Any]:
    return {"name": c.name, "expression": c.expression, "matrix": got or c.relation, "source": c.source,
            "holds": got is not None}


def _round_vars(raw: dict[str, Any], k: int | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, v in raw.items():
        if isinstance(v, Fraction):
            out[name] = v if k is None else round_fraction(v, k)
        else:
            M = v if k is None else round_matrix(v, k)
            out[name] = sym(M) if M.shape[0] == M.shape[1] else M
    return out


def _same_point(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """The two rational points are equal entry by entry."""
    if a.keys() != b.keys():
        return False
    for name, v in a.items():
        w = b[name]
        if isinstance(v, Fraction) or isinstance(w, Fraction):
            if v != w:
                return False
        elif v.shape != w.shape or not bool((v == w).all()):
            return False
    return True


def certify(kind: str, inputs: Mapping[str, Any], variables: Mapping[str, Any], *, max_digits: int = 30,
            min_digits: int = 4, step: int = 2, interior_shift: bool = True,
            context: str | None = None) -> Certificate:
    """Prove a matrix condition of the paper exactly, by rounding and exact projection.

    The rounding-projection method of Peyrl and Parrilo (2008): round the numeric variables to
    ``10**-k``, project exactly onto the affine constraints (symmetry; ``B^T R = K_u`` for the
    audits), decide every inequality exactly over Q (:func:`ldl_pivots`); ``k = min_digits,
    min_digits + step, ...`` up to ``max_digits``.

    Parameters
    ----------
    kind
        ``"theorem1"`` (Theorem 1), ``"theorem2"`` (Theorem 2), ``"corollary1"`` (Corollary 1),
        ``"corollary2"`` (Corollary 2), ``"audit_theorem1"``, ``"audit_theorem2"`` (see the
        module docstring for the matrices).
    inputs
        Exact data (see :func:`to_fraction`): ``A, B, Q`` and, by kind, ``gamma`` (Theorems 1-2,
        audits), ``epsilon`` (corollaries; optional for ``audit_theorem1``: adds ``R <= eps I``),
        ``mu`` (Theorem 2, Corollary 2, ``audit_theorem2``), ``K_u`` (audits).
    variables
        The numeric solution: ``R`` (Theorem 1, audits), ``P`` (Theorem 2), ``Rt`` and ``gamma``
        (Corollary 1), ``Pt`` and ``gamma`` (Corollary 2). If no entry is a float, the variables
        are first checked exactly as given.
    max_digits, min_digits, step
        The precision schedule ``k``.
    interior_shift
        Corollaries only: if only ``Rt - eps^-1 I >= 0`` fails (the solver's ``Rt`` sits on that
        boundary, where rounding cannot prove a semidefinite constraint), also try
        ``Rt + tau I`` with a small power of ten ``tau``; Xi~ must still be proved exactly. The shift
        is reported in the notes.
    context
        Extra sentence for the reason when the margin is zero (used by :func:`certify_design`).

    Returns
    -------
    Certificate
        ``outcome.verdict`` is ``proved`` only when every claim holds in exact arithmetic, else
        ``inconclusive`` with the reason: ``input hypothesis false``, ``projection infeasible``,
        ``no strict margin``, ``violated`` (the numeric solution itself violates a claim), or
        ``precision limit reached``.
    """
    spec = kind_spec(kind)
    inp = parse_inputs(spec, inputs)
    raw, exact_given = parse_variables(spec, variables)
    check_shapes(spec, inp, raw, SpecError)
    notes: list[str] = []
    method = "exact rational certificate: Peyrl-Parrilo rounding + exact projection, LDL^T over Q"

    def finish(verdict: Verdict, reason: str, code: str, var: dict[str, Any] | None, results: list,
               k: int | None, attempts: list[dict[str, Any]], extra: dict[str, Any] | None = None) -> Certificate:
        claims_json = [_claim_json(c, got) for c, got, _ in results]
        derived: dict[str, FMat] = {}
        if verdict is Verdict.PROVED and spec.derived is not None and var is not None:
            derived = spec.derived(inp, var)
        details: dict[str, Any] = {
            "kind": spec.name, "paper": spec.source, "reason": reason, "reason_code": code,
            "precision_digits": k, "attempts": attempts,
            "claims": [{"name": c.name, "relation": got or c.relation, "holds": got is not None, "detail": d}
                       for c, got, d in results],
            "exact": True,
        }
        if extra:
            details.update(extra)
        if verdict is Verdict.PROVED:
            where = "as given" if k is None else f"rounded to 10^-{k}"
            summary = (f"proved (exact certificate): the hypotheses of {spec.source} hold exactly for the "
                       f"rational {', '.join(spec.variables)} ({where})")
        else:
            summary = f"inconclusive: {reason}"
        outcome = Outcome(verdict, Evidence(method=method, cases=len(attempts),
                                            failures=sum(1 for a in attempts if not a["proved"]),
                                            tolerance=0.0, details=details), summary)
        return Certificate(spec.name, inp, var, claims_json, outcome, k, derived, notes)

    # 1. standing hypotheses on the inputs (exact, independent of the rounding)
    in_results = _evaluate(spec.input_claims(inp))
    bad_in = [(c, d) for c, got, d in in_results if got is None]
    if bad_in:
        reason = "input hypothesis false (exact): " + "; ".join(
            f"{c.name} fails ({c.source}): {d}" for c, d in bad_in)
        return finish(Verdict.INCONCLUSIVE, reason, "input_hypothesis_false", _round_vars(raw, None), in_results,
                      None, [])

    # 2. the affine set of the audits (independent of the rounding: B and K_u are exact inputs)
    projector: GainProjector | None = None
    if spec.gain_projection:
        try:
            projector = GainProjector.build(inp["B"], inp["K_u"])
        except ProjectionInfeasible as e:
            reason = f"projection infeasible: {e}"
            return finish(Verdict.INCONCLUSIVE, reason, "projection_infeasible", _round_vars(raw, None),
                          in_results, None, [])

    # diagnostics: numeric margins of the claims at the (unrounded) numeric solution
    try:
        raw_claims = spec.variable_claims(inp, _round_vars(raw, None))
        margins0 = {c.name: _numeric_margin(c)[0] for c in raw_claims if c.relation != ZERO}
        tight0 = [c.name for c in raw_claims if c.relation != ZERO
                  and abs(_numeric_margin(c)[0]) <= TIGHT_MARGIN_RTOL * _numeric_margin(c)[1]]
    except ZeroDivisionError:  # pragma: no cover - excluded by the input claims
        margins0, tight0 = {}, []

    schedule: list[int | None] = ([None] if exact_given else []) + list(range(min_digits, max_digits + 1, step))
    attempts: list[dict[str, Any]] = []
    prev: dict[str, Any] | None = None
    last_var: dict[str, Any] | None = None
    last_results: list = []
    last_k: int | None = None
    n = len(inp["A"])
    for k in schedule:
        var = _round_vars(raw, k)
        if projector is not None:
            var[spec.gain_projection] = projector.project(var[spec.gain_projection])  # type: ignore[index]
        if prev is not None and _same_point(var, prev):
            notes.append(f"rounding to 10^-{k} reproduces the rational point of 10^-{last_k}: the "
                         "floating-point solution carries no more digits; stopped")
            break
        prev = var
        results = _evaluate(spec.variable_claims(inp, var))
        failing = [c.name for c, got, _ in results if got is None]
        attempt: dict[str, Any] = {"digits": k, "proved": not failing, "failing": failing}
        attempts.append(attempt)
        last_var, last_results, last_k = var, results, k
        if not failing:
            if tight0:
                tight = ", ".join(f"{t} (numeric margin {margins0[t]:.1e})" for t in tight0)
                if k is None:
                    notes.append(f"the solution as given has almost no margin in {tight}; it holds "
                                 "exactly all the same (the proof is exact for the point as given)")
                else:
                    notes.append(f"the numeric solution has no strict margin in {tight}; the rounding to "
                                 f"10^-{k} happened to land strictly inside the feasible set (the proof is "
                                 "exact for the rounded point)")
            return finish(Verdict.PROVED, "", "proved", var, in_results + results, k, attempts,
                          {"numeric_margins": margins0})
        if interior_shift and spec.shift and failing == [spec.shift[1]]:
            vname, cname = spec.shift
            bound = next(c for c, _, _ in results if c.name == cname)
            viol = max(0.0, -_numeric_margin(bound)[0])
            t = max(2.0 * viol, n * 10.0 ** -(k if k is not None else 16))
            tau = Fraction(1, 10 ** max(0, math.floor(-math.log10(t))))
            shifted = dict(var)
            shifted[vname] = var[vname] + eye(n, tau)
            res2 = _evaluate(spec.variable_claims(inp, shifted))
            fail2 = [c.name for c, got, _ in res2 if got is None]
            attempt["shift"] = qstr(tau)
            attempt["proved_with_shift"] = not fail2
            if not fail2:
                notes.append(f"{vname} = (solver's {vname} rounded to 10^-{k}) + {qstr(tau)} I: the solver's "
                             f"{vname} is on or near the boundary of {cname} (numeric margin "
                             f"{-viol:.1e}), which rounding cannot prove; the shift moves it inside while "
                             f"the strict LMI still holds exactly")
                return finish(Verdict.PROVED, "", "proved", shifted, in_results + res2, k, attempts,
                              {"interior_shift": {"variable": vname, "tau": qstr(tau)},
                               "numeric_margins": margins0})

    # 3. not proved: say why, from the claims that failed at the last (most precise) attempt
    assert last_results
    failing_claims = [c for c, got, _ in last_results if got is None]
    diag = []
    codes = []
    for c in failing_claims:
        m, scale = _numeric_margin(c)
        if m < -TIGHT_MARGIN_RTOL * scale:
            codes.append("violated")
            diag.append(f"'{c.name}' is violated by the numeric solution (numeric margin {m:.3e}: "
                        f"{'largest eigenvalue' if c.relation in (ND, NSD) else 'smallest eigenvalue'} "
                        f"{-m if c.relation in (ND, NSD) else m:+.3e})")
        elif m <= TIGHT_MARGIN_RTOL * scale:
            codes.append("no_strict_margin")
            diag.append(f"'{c.name}' is tight (numeric margin {m:.1e} at scale {scale:.1e})")
        else:
            codes.append("precision_limit")
            diag.append(f"'{c.name}' has numeric margin {m:.3e} but was not proved up to 10^-{last_k}")
    if "violated" in codes:
        code, head = "violated", "not provable: the numeric solution violates the inequality"
    elif "no_strict_margin" in codes:
        code, head = "no_strict_margin", "no strict margin"
    else:
        code, head = "precision_limit", f"precision limit reached (10^-{last_k})"
    reason = f"{head} — " + "; ".join(diag)
    if code == "no_strict_margin":
        if context:
            reason += f"; {context}"
        elif spec.name in RICCATI_METHODS:
            fn = "certify_theorem1_strict" if spec.name == Method.THEOREM1 else "certify_theorem2_strict"
            reason += ("; a stabilizing solution of the Riccati equation (the " + spec.source + " design) makes "
                       "the inequality an equality, which rounding cannot prove; " + fn + " proves the "
                       "hypothesis for a nearby strict solution")
        else:
            reason += "; only strict inequalities can be proved by rounding"
    return finish(Verdict.INCONCLUSIVE, reason, code, last_var, in_results + last_results, last_k, attempts,
                  {"numeric_margins": margins0})


# --------------------------------------------------------------------------------------------
# strict variants of the Riccati designs
# --------------------------------------------------------------------------------------------


def _strict_common(which: str, A: object, B: object, Q: object, gamma: object, mu: object | None, delta: float,
                   mode: str, max_digits: int) -> Certificate:
    if mode not in ("scale", "shift"):
        raise SpecError("mode", f"must be 'scale' (2(1+delta)Q) or 'shift' (2Q + delta I), got {mode!r}")
    d = to_fraction(delta, "delta")
    if d <= 0:
        raise SpecError("delta", f"must be > 0, got {delta!r}")
    Am, Bm, Qm = to_fraction_matrix(A, "A"), to_fraction_matrix(B, "B"), to_fraction_matrix(Q, "Q")
    g = to_fraction(gamma, "gamma")
    if g <= 0:
        raise SpecError("gamma", "must be > 0")
    # the shapes and Q = Q^T > 0 are checked before any solve, so that bad input names its field
    Af, Bf, Qf = check_system(to_floats(Am), to_floats(Bm), to_floats(Qm), names=("A", "B", "Q"))
    gf, df = float(g), float(d)
    n = Af.shape[0]
    inputs: dict[str, Any] = {"A": Am, "B": Bm, "Q": Qm, "gamma": g}
    if which == Method.THEOREM1:
        G = gf * Bf @ Bf.T
        Qc0 = 2 * Qf
        var_name, kind, fn = "R", Method.THEOREM1.value, "certify_theorem1_strict"
    else:
        mf = float(to_fraction(mu if mu is not None else 0, "mu"))
        inputs["mu"] = to_fraction(mu if mu is not None else 0, "mu")
        G = gf * Bf @ Bf.T - np.eye(n)
        Qc0 = 2 * Qf + mf**2 * np.eye(n)
        var_name, kind, fn = "P", Method.THEOREM2.value, "certify_theorem2_strict"
    Qd = Qc0 + (2 * df * Qf if mode == "scale" else df * np.eye(n))
    X0 = solve_stabilizing(Af, G, Qc0, f"{kind} design (delta = 0)")
    Xd = solve_stabilizing(Af, G, Qd, f"{kind} strict variant (delta = {delta})")
    cert = certify(kind, inputs, {var_name: Xd}, max_digits=max_digits)
    perturb = "2(1 + delta) Q" if mode == "scale" else "2Q + delta I"
    lhs = "-2 delta Q" if mode == "scale" else "-delta I"
    K0 = Bf.T @ X0
    Xc = to_floats(cert.variables[var_name]) if cert.variables else Xd  # the certified (rounded) solution
    Kc = Bf.T @ Xc
    dk = float(np.max(np.abs(Kc - K0)))
    rel = dk / max(float(np.max(np.abs(K0))), 1e-300)
    dX = float(np.max(np.abs(Xc - X0)))
    cert.notes.append(f"{fn}: {var_name} solves the Riccati equation of {KINDS[kind].source} with 2Q replaced "
                      f"by {perturb} (delta = {qstr(d)}, mode '{mode}'), so the left-hand side is {lhs} before "
                      "rounding")
    cert.notes.append(f"the certified gain K_u = B^T {var_name} differs from the design's (delta = 0, the "
                      f"stabilizing solution of the Riccati equation) by {dk:.3e} in max-abs "
                      f"({rel:.2e} relative); max |{var_name} - {var_name}_design| = {dX:.3e}")
    cert.outcome.evidence.details["strict_variant"] = {
        "delta": qstr(d), "mode": mode, "perturbed_term": perturb, "lhs_before_rounding": lhs,
        "K_u_design": K0.tolist(), "K_u_certified": Kc.tolist(), "gain_difference_maxabs": dk,
        "gain_difference_relative": rel, "variable_difference_maxabs": dX,
    }
    if cert.proved:
        cert.outcome.summary += (f"; strict variant (2Q -> {perturb}, delta = {qstr(d)}): its gain differs from "
                                 f"the design's by {dk:.2e} (max-abs)")
    return cert


def certify_theorem1_strict(A: object, B: object, Q: object, gamma: object, delta: float = 1e-3, *,
                            mode: str = "scale", max_digits: int = 30) -> Certificate:
    """Exact certificate of Theorem 1's hypothesis for a *strict* Riccati solution.

    The Theorem 1 design uses the stabilizing solution of ``R A + A^T R - gamma R B B^T R + 2Q = 0``,
    for which the inequality of Theorem 1 is an equality (no strict margin: rounding cannot
    prove it). Here ``R`` solves the equation with ``2Q`` replaced by ``2(1 + delta) Q``
    (``mode="scale"``) or by ``2Q + delta I`` (``mode="shift"``), so that Theorem 1's left-hand
    side is ``-2 delta Q < 0`` (resp. ``-delta I``) and survives rounding (Peyrl and Parrilo
    2008). The notes and ``outcome.evidence.details["strict_variant"]`` state how far the
    certified gain ``K_u = B^T R`` is from the design's.

    Parameters
    ----------
    A, B, Q, gamma
        Exact data (see :func:`to_fraction`).
    delta
        Relative strictness (> 0). The gain moves by ``O(delta)``.
    mode
        ``"scale"`` (needs ``Q > 0``, as the paper assumes) or ``"shift"``.
    max_digits
        Precision limit of the rounding.

    Raises
    ------
    DesignError
        If the Riccati equation has no stabilizing positive definite solution.
    """
    return _strict_common(Method.THEOREM1, A, B, Q, gamma, None, delta, mode, max_digits)


def certify_theorem2_strict(A: object, B: object, Q: object, gamma: object, mu: object, delta: float = 1e-3, *,
                            mode: str = "scale", max_digits: int = 30) -> Certificate:
    """Exact certificate of Theorem 2's hypothesis for a *strict* Riccati solution.

    ``P`` solves ``P A + A^T P - P (gamma B B^T - I) P + 2(1 + delta) Q + mu^2 I = 0`` (``mode="scale"``;
    ``mode="shift"`` uses ``2Q + delta I``) by the stable invariant subspace of the Hamiltonian
    matrix, so that Theorem 2's left-hand side is ``-2 delta Q < 0``. See
    :func:`certify_theorem1_strict`.

    Raises
    ------
    DesignError
        If the (indefinite) Riccati equation has no stabilizing positive definite solution.
    """
    return _strict_common(Method.THEOREM2, A, B, Q, gamma, mu, delta, mode, max_digits)


def certify_design(design: DesignLike, A: object, B: object, Q: object, mu: float | None = None, *,
                   max_digits: int = 30) -> Certificate:
    """Certificate for a design of :mod:`gpc_verify.design.methods` (any :class:`DesignLike`).

    Reads ``method``, ``gamma``, ``epsilon``, ``R``, ``Rtilde``, ``K_u`` and ``mu``:

    * ``theorem1`` -> kind ``theorem1`` with ``R``;
    * ``theorem2`` -> kind ``theorem2`` with ``P = design.R``;
    * ``corollary1`` / ``corollary2`` -> the LMI of Corollary 1 / 2 with ``Rt`` / ``Pt = design.Rtilde``
      and the design's ``gamma`` and ``epsilon``;
    * ``given`` -> ``audit_theorem1`` (``mu == 0``; ``R <= eps I`` too if ``epsilon`` is set) or
      ``audit_theorem2`` (``mu > 0``), with the design's audit certificate ``R`` and ``K_u``.

    For ``theorem1`` / ``theorem2`` designs (stabilizing solutions of the Riccati equation) the
    result is ``inconclusive: no strict margin — the design solves the Riccati equation``; use
    :func:`certify_theorem1_strict` / :func:`certify_theorem2_strict`.

    Parameters
    ----------
    design
        A :class:`~gpc_verify.design.methods.Design`, or any object with the attributes above.
    A, B, Q
        The agent data and weight (exact, see :func:`to_fraction`).
    mu
        Lipschitz constant; ``None`` takes ``design.mu`` (default 0).
    """
    method = getattr(design, "method", None)
    m = mu if mu is not None else (getattr(design, "mu", 0.0) or 0.0)

    def need(attr: str) -> Any:
        v = getattr(design, attr, None)
        if v is None:
            raise SpecError(f"design.{attr}", f"required to certify a {method} design")
        return v

    base = {"A": A, "B": B, "Q": Q}
    eq_ctx = ("the design solves the Riccati equation (the stabilizing solution), so the inequality holds "
              "with equality and rounding cannot prove it; use {fn} for a strict variant")
    if method == Method.THEOREM1:
        return certify(Method.THEOREM1.value, {**base, "gamma": need("gamma")}, {"R": need("R")}, max_digits=max_digits,
                       context=eq_ctx.format(fn="certify_theorem1_strict"))
    if method == Method.THEOREM2:
        return certify(Method.THEOREM2.value, {**base, "gamma": need("gamma"), "mu": m}, {"P": need("R")},
                       max_digits=max_digits, context=eq_ctx.format(fn="certify_theorem2_strict"))
    if method == Method.COROLLARY1:
        return certify(Method.COROLLARY1.value, {**base, "epsilon": need("epsilon")},
                       {"Rt": need("Rtilde"), "gamma": need("gamma")}, max_digits=max_digits)
    if method == Method.COROLLARY2:
        return certify(Method.COROLLARY2.value, {**base, "epsilon": need("epsilon"), "mu": m},
                       {"Pt": need("Rtilde"), "gamma": need("gamma")}, max_digits=max_digits)
    if method == Method.GIVEN:
        if to_fraction(m, "mu") == 0:
            inp = {**base, "gamma": need("gamma"), "K_u": need("K_u")}
            if getattr(design, "epsilon", None) is not None:
                inp["epsilon"] = design.epsilon
            return certify("audit_theorem1", inp, {"R": need("R")}, max_digits=max_digits)
        return certify("audit_theorem2", {**base, "gamma": need("gamma"), "mu": m, "K_u": need("K_u")},
                       {"R": need("R")}, max_digits=max_digits)
    raise SpecError("design.method", f"unknown method {method!r} (theorem1, theorem2, corollary1, corollary2, given)")
