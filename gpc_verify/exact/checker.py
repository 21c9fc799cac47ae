"""The exact checker of certificate files: re-decides every claim with ``Fraction`` arithmetic only.

A certificate file (format :data:`~gpc_verify.exact.kinds.FORMAT`) is read strictly: every number
must be a rational string ``"p/q"`` (a JSON float is refused, floats are not exact), the keys and
shapes must be those of its kind. Then every matrix of the kind is recomputed from the file's
inputs and variables (:mod:`gpc_verify.exact.kinds`) and each stated relation is decided exactly
(:func:`gpc_verify.exact.rational.decide`). No float and no solver takes part.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import Evidence, Outcome, Verdict
from gpc_verify.exact.kinds import FORMAT, KINDS, SCALARS, check_shapes
from gpc_verify.exact.rational import RELATIONS, FMat, accepts, decide, fmat

__all__ = ["CertificateFormatError", "check_certificate"]


class CertificateFormatError(SpecError):
    """A certificate file that cannot be read: ``field`` names the offending entry."""


_RATIONAL_RE = re.compile(r"[+-]?[0-9]+(/[0-9]+)?")
MAX_NUMBER_CHARS = 4000
"""Longest rational string read (numerator and denominator together); a longer one is refused
naming its field (Python's int conversion stops at 4300 digits, and no certificate needs as many)."""
_CLAIM_KEYS = ("name", "matrix", "expression", "source", "holds")


class _JsonNumber:
    """A JSON number kept as its text, so that a huge integer never reaches ``int()``."""

    def __init__(self, text: str) -> None:
        self.text = text

    def describe(self) -> str:
        digits = sum(ch.isdigit() for ch in self.text)
        if len(self.text) > 40:
            return f"the JSON number with {digits} digits"
        return f"the JSON number {self.text}"
_TOP_REQUIRED = ("format", "kind", "inputs", "variables", "claims", "verdict", "precision_digits", "created_by")
_TOP_OPTIONAL = ("paper", "derived", "reason", "notes")


def _strict_rational(x: object, where: str) -> Fraction:
    if isinstance(x, bool) or not isinstance(x, str):
        if isinstance(x, _JsonNumber):
            kind = x.describe() + (" (a float: floats are not exact)" if any(c in x.text for c in ".eE") else "")
        elif isinstance(x, float):
            kind = f"the JSON number {x!r} (a float: floats are not exact)"
        elif isinstance(x, int) and not isinstance(x, bool):
            kind = f"the JSON number {x!r}"
        else:
            kind = f"a {type(x).__name__}"
        raise CertificateFormatError(where, f"expected a rational string such as \"-27/8\" or \"5\", got {kind}")
    if len(x) > MAX_NUMBER_CHARS:
        raise CertificateFormatError(where, f"number with {len(x)} digits exceeds the limit of {MAX_NUMBER_CHARS} "
                                            "digits")
    if not _RATIONAL_RE.fullmatch(x):
        raise CertificateFormatError(where, f"expected a rational string \"p/q\" or \"p\", got {x!r}")
    num, _, den = x.partition("/")
    if den and int(den) == 0:
        raise CertificateFormatError(where, f"zero denominator in {x!r}")
    return Fraction(int(num), int(den) if den else 1)


def _strict_matrix(x: object, where: str) -> FMat:
    if not isinstance(x, list) or not x or not all(isinstance(r, list) for r in x):
        raise CertificateFormatError(where, "expected a matrix: a non-empty list of rows (lists of rational strings)")
    if len(x) > MAX_CERT_DIM or any(len(r) > MAX_CERT_DIM for r in x):
        raise CertificateFormatError(where, f"more than {MAX_CERT_DIM} rows or columns (the limit of the checker)")
    rows = [[_strict_rational(v, f"{where}[{i}][{j}]") for j, v in enumerate(r)] for i, r in enumerate(x)]
    if not rows[0] or any(len(r) != len(rows[0]) for r in rows):
        raise CertificateFormatError(where, "rows are empty or of different lengths")
    return fmat(rows)


def _strict_values(obj: object, where: str, required: Sequence[str], optional: Sequence[str]) -> dict[str, Any]:
    if not isinstance(obj, dict):
        raise CertificateFormatError(where, "expected an object")
    missing = [k for k in required if k not in obj]
    if missing:
        raise CertificateFormatError(where, f"missing {', '.join(missing)}")
    extra = [k for k in obj if k not in required and k not in optional]
    if extra:
        raise CertificateFormatError(where, f"unexpected entries {', '.join(map(str, extra))}")
    out: dict[str, Any] = {}
    for k, v in obj.items():
        out[k] = _strict_rational(v, f"{where}.{k}") if k in SCALARS else _strict_matrix(v, f"{where}.{k}")
    return out


MAX_CERT_BYTES = 8_000_000
"""Largest certificate file read (the suite's own are a few kB; n = 64 with long entries ~ 2 MB)."""
MAX_CERT_DIM = 64
"""Largest matrix dimension n checked (the design limit ``--max-dim`` of the suite)."""
MAX_CERT_WORK = 3e9
"""Largest work estimate ``n^3 (n D)^1.6`` of the exact LDL^T checks, D the longest number's digit
count: Fraction elimination lets entries grow to about n D digits; random 300-digit entries at
n = 20 would take minutes, the suite's certificates are far below the bound."""


def _load(data_or_path: Mapping[str, Any] | str | Path) -> dict[str, Any]:
    if isinstance(data_or_path, Mapping):
        return dict(data_or_path)
    from gpc_verify.core.safe_json import load

    p = Path(data_or_path)
    try:
        data = load(p, "certificate", max_bytes=MAX_CERT_BYTES, what="certificate (a JSON file)", max_depth=32,
                    max_number_chars=MAX_CERT_BYTES, parse_number=_JsonNumber)
    except SpecError as e:
        raise CertificateFormatError("certificate", e.problem) from None
    if not isinstance(data, dict):
        raise CertificateFormatError(str(p), "the certificate must be a JSON object")
    return data


def _digits(x: Fraction) -> int:
    """Decimal digits of numerator and denominator together (from their bit lengths: no ``str``)."""
    return int((abs(x.numerator).bit_length() + x.denominator.bit_length()) * 0.30103) + 2


def _check_size(values: Mapping[str, Any]) -> None:
    """Refuse, before any exact arithmetic, a certificate whose checks would not end in reasonable time."""
    n = 0
    longest = 1
    for k, v in values.items():
        if isinstance(v, Fraction):
            longest = max(longest, _digits(v))
            continue
        n = max(n, len(v), len(v[0]))
        if n > MAX_CERT_DIM:
            raise CertificateFormatError(k, f"dimension {n} exceeds the limit of {MAX_CERT_DIM}")
        longest = max(longest, max(_digits(e) for row in v for e in row))
    work = n**3 * (n * longest) ** 1.6
    if work > MAX_CERT_WORK:
        raise CertificateFormatError("certificate", f"too large to check exactly: n = {n} with numbers of up "
                                                    f"to {longest} digits (work estimate {work:.1e} > "
                                                    f"{MAX_CERT_WORK:.0e})")


def _bad_format(e: CertificateFormatError) -> Outcome:
    return Outcome(Verdict.INCONCLUSIVE,
                   Evidence(method="exact certificate check (fractions only)",
                            details={"status": "bad_format", "field": e.field, "error": e.problem}),
                   f"bad certificate format: {e}")


def check_certificate(data_or_path: Mapping[str, Any] | str | Path) -> Outcome:
    """Re-check a certificate in exact rational arithmetic only (no floats, no solvers).

    Recomputes every matrix of the kind from the certificate's inputs and variables, checks
    symmetry and the affine constraints (``B^T R = K_u``) exactly, and decides each stated
    definiteness exactly by ``LDL^T`` over Q (:func:`ldl_pivots`). Every claim the kind requires
    (Theorem 1, Theorem 2, Corollary 1 or Corollary 2, see :data:`KINDS`) must be present with a
    relation at least as strong as the paper's (``<= 0`` is met by "negative semidefinite" or
    "negative definite"; Corollary 1's ``Xi~ < 0`` only by "negative definite"), the derived
    gain (if present) must equal its exact recomputation, and the certificate must state the
    verdict ``proved``.

    Parameters
    ----------
    data_or_path
        The JSON data (a mapping) or the path of a certificate file.

    Returns
    -------
    Outcome
        ``evidence.details["status"]`` is ``"valid"`` (verdict ``proved``), ``"invalid"`` (verdict
        ``refuted``: exact recomputation refutes the certificate; the summary names the failing
        claim) or ``"bad_format"`` (verdict ``inconclusive``; unreadable, not JSON, a float instead
        of a rational string, wrong keys or shapes).
    """
    method = "exact certificate check (fractions only)"
    try:
        data = _load(data_or_path)
        missing = [k for k in _TOP_REQUIRED if k not in data]
        if missing:
            raise CertificateFormatError("certificate", f"missing {', '.join(missing)}")
        extra = [k for k in data if k not in _TOP_REQUIRED and k not in _TOP_OPTIONAL]
        if extra:
            raise CertificateFormatError("certificate", f"unexpected entries {', '.join(map(str, extra))}")
        if data["format"] != FORMAT:
            raise CertificateFormatError("format", f"expected {FORMAT!r}, got {data['format']!r}")
        kind = data["kind"]
        if not isinstance(kind, str) or kind not in KINDS:
            raise CertificateFormatError("kind", f"unknown kind {kind!r} (one of {', '.join(KINDS)})")
        spec = KINDS[kind]
        inp = _strict_values(data["inputs"], "inputs", spec.inputs, spec.optional_inputs)
        var = _strict_values(data["variables"], "variables", spec.variables, ())
        check_shapes(spec, inp, var, CertificateFormatError)
        _check_size({**{f"inputs.{k}": v for k, v in inp.items()}, **{f"variables.{k}": v for k, v in var.items()}})
        if data["verdict"] not in [v.value for v in Verdict]:
            raise CertificateFormatError("verdict", f"unknown verdict {data['verdict']!r}")
        pd_ = data["precision_digits"]
        if isinstance(pd_, _JsonNumber) and pd_.text.isdigit() and len(pd_.text) <= 6:
            pd_ = int(pd_.text)
        if pd_ is not None and (isinstance(pd_, bool) or not isinstance(pd_, int)):
            raise CertificateFormatError("precision_digits", f"expected an integer or null, got {pd_!r}")
        if not isinstance(data["created_by"], str):
            raise CertificateFormatError("created_by", "expected a string")
        claims = data["claims"]
        if not isinstance(claims, list):
            raise CertificateFormatError("claims", "expected a list")
        stated: dict[str, str] = {}
        stated_fields: dict[str, tuple[int, dict[str, Any]]] = {}
        for i, c in enumerate(claims):
            if not isinstance(c, dict) or not isinstance(c.get("name"), str) or not isinstance(c.get("matrix"), str):
                raise CertificateFormatError(f"claims[{i}]", "expected an object with string 'name' and 'matrix'")
            unknown = [k for k in c if k not in _CLAIM_KEYS]
            if unknown:
                raise CertificateFormatError(f"claims[{i}].{unknown[0]}",
                                             f"unexpected entry (a claim has {', '.join(_CLAIM_KEYS)})")
            if "holds" in c and not isinstance(c["holds"], bool):
                raise CertificateFormatError(f"claims[{i}].holds", f"expected true or false, got {c['holds']!r}")
            for k in ("expression", "source"):
                if k in c and not isinstance(c[k], str):
                    raise CertificateFormatError(f"claims[{i}].{k}", "expected a string")
            stated_fields[c["name"]] = (i, c)
            if c["matrix"] not in RELATIONS:
                raise CertificateFormatError(f"claims[{i}].matrix",
                                             f"unknown relation {c['matrix']!r} (one of {', '.join(RELATIONS)})")
            if c["name"] in stated:
                raise CertificateFormatError(f"claims[{i}].name", f"duplicate claim {c['name']!r}")
            stated[c["name"]] = c["matrix"]
        derived = data.get("derived", {}) or {}
        if not isinstance(derived, dict) or any(k != "K_u" for k in derived):
            raise CertificateFormatError("derived", "expected an object with at most the entry K_u")
        derived_m = {k: _strict_matrix(v, f"derived.{k}") for k, v in derived.items()}
    except CertificateFormatError as e:
        return _bad_format(e)

    # exact recomputation
    problems: list[str] = []
    try:
        required = spec.input_claims(inp) + spec.variable_claims(inp, var)
    except ZeroDivisionError:
        required = spec.input_claims(inp)
        problems.append("the variable claims cannot be evaluated (division by zero: epsilon = 0?)")
    known = {c.name for c in required}
    checked: list[dict[str, Any]] = []
    for name in stated:
        if name not in known:
            problems.append(f"claim {name!r} is not a claim of kind {kind}")
    for c in required:
        rel = stated.get(c.name)
        if rel is None:
            problems.append(f"claim {c.name!r} ({c.source}) is missing")
            continue
        if rel not in accepts(c.relation):
            problems.append(f"claim {c.name!r} states {rel!r}, weaker than the required {c.relation!r} ({c.source})")
            continue
        ok, detail = decide(rel, c.matrix)
        checked.append({"name": c.name, "relation": rel, "holds": ok, "detail": detail})
        if not ok:
            problems.append(f"claim {c.name!r} ({c.expression} is {rel}) fails: {detail}")
        # every other field the file states about the claim must be what the checker re-derives
        i, given = stated_fields[c.name]
        for key, derived_value in (("holds", ok), ("expression", c.expression), ("source", c.source)):
            if key in given and given[key] != derived_value:
                problems.append(f"claims[{i}].{key} states {given[key]!r}, but the exact re-derivation gives "
                                f"{derived_value!r}")
    if "K_u" in derived_m:
        if spec.derived is None:
            problems.append(f"kind {kind} has no derived K_u")
        else:
            try:
                K = spec.derived(inp, var)["K_u"]
            except ZeroDivisionError:
                K = None
            if K is None or K.shape != derived_m["K_u"].shape or not (K == derived_m["K_u"]).all():
                problems.append("derived K_u does not equal its exact recomputation")
    if data["verdict"] != Verdict.PROVED.value:
        problems.append(f"the certificate does not claim a proof (verdict {data['verdict']!r})")
    if "paper" in data and data["paper"] != spec.source:
        problems.append(f"paper states {data['paper']!r}, but kind {kind} is {spec.source!r}")
    if data.get("reason") not in (None, ""):
        problems.append(f"reason states {str(data['reason'])[:80]!r}, but a valid certificate has no failure reason")
    # reported fields are re-derived; precision_digits and notes are the writer's statements only
    details = {"status": "invalid" if problems else "valid", "kind": kind, "paper": spec.source,
               "claims": checked, "problems": problems,
               "stated_not_rederived": {"precision_digits": pd_, "notes": data.get("notes")}}
    ev = Evidence(method=method, cases=len(checked), failures=sum(1 for c in checked if not c["holds"]),
                  tolerance=0.0, details=details)
    if problems:
        return Outcome(Verdict.REFUTED, ev, "certificate invalid: " + "; ".join(problems))
    return Outcome(Verdict.PROVED, ev, f"certificate valid: the hypotheses of {spec.source} hold exactly "
                                       f"({len(checked)} claims re-checked over Q)")
