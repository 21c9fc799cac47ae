"""The certificate kinds: which matrices of the paper a certificate decides, and how.

Each kind lists its exact inputs, its numeric variables, and the *claims*: one matrix per
condition with the relation the paper requires (``Q > 0``, ``Xi~ < 0``, ...). The matrices
come from :mod:`gpc_verify.design.conditions`, the same definitions the numeric designs use, applied
to exact rational arrays:

``theorem1``        ``R A + A^T R - gamma R B B^T R + 2Q <= 0``, ``R = R^T > 0`` (Theorem 1).
``theorem2``        ``P A + A^T P - P (gamma B B^T - I) P + 2Q + mu^2 I <= 0``, ``P = P^T > 0``
                    (Theorem 2).
``corollary1``      ``Xi~ = [[A Rt + Rt A^T - gamma B B^T, 2 Rt Q], [2 Q Rt, -2Q]] < 0``,
                    ``Rt - eps^-1 I >= 0``, ``gamma > 0``, ``lambda_max(B B^T) <= 1`` (Corollary 1).
``corollary2``      ``Xi^ = [[A Pt + Pt A^T - gamma B B^T + I, 2 Pt Q, mu Pt], [2 Q Pt, -2Q, 0],
                    [mu Pt, 0, -I]] < 0``, ``Pt - eps^-1 I >= 0``, ``gamma > 0``,
                    ``lambda_max(B B^T) <= 1`` (Corollary 2).
``audit_theorem1``  ``R A + A^T R - gamma K_u^T K_u + 2Q <= 0``, ``B^T R = K_u``, ``R > 0`` and,
                    if ``epsilon`` is an input, ``R <= eps I`` (Theorem 1 for given gains).
``audit_theorem2``  ``[[R A + A^T R - gamma K_u^T K_u + 2Q + mu^2 I, R], [R, -I]] <= 0``,
                    ``B^T R = K_u``, ``R > 0`` (Theorem 2 for given gains, by the Schur
                    complement).

Every kind also checks, exactly, the standing hypotheses on its inputs: ``Q = Q^T > 0``
(Section II), ``gamma > 0``, ``epsilon > 0``, ``mu >= 0``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from gpc_verify import __version__
from gpc_verify.core.errors import SpecError
from gpc_verify.core.validate import check_shape, check_square
from gpc_verify.design.conditions import audit_lhs, theorem1_lhs, theorem2_lhs, xi_hat, xi_tilde
from gpc_verify.exact.rational import ND, NSD, PD, PSD, ZERO, FMat, eye, fmat, inverse, to_fraction, to_fraction_matrix
from gpc_verify.inputs.method import Method

__all__ = ["CREATED_BY", "FORMAT", "KINDS", "SCALARS", "Claim", "KindSpec", "check_shapes", "kind",
           "parse_inputs", "parse_variables"]

FORMAT = "gpc_verify-certificate/1"
"""The format tag of a certificate file (JSON, every number a rational string ``"p/q"``)."""
CREATED_BY = f"gpc_verify {__version__} (gpc_verify.exact.certificates)"

SCALARS = {"gamma", "epsilon", "mu"}
"""Inputs and variables that are numbers; all others are matrices."""

Inputs = dict[str, Any]
"""Exact inputs by name: ``Fraction`` scalars (:data:`SCALARS`) and :data:`~gpc_verify.exact.rational.FMat`."""


@dataclass(frozen=True)
class Claim:
    """One matrix condition: ``matrix`` must have ``relation`` (the paper's requirement)."""

    name: str
    expression: str
    relation: str
    source: str
    matrix: FMat
    on_inputs: bool


def _s(x: Fraction) -> FMat:
    return fmat([[x]])


def _standing_claims(inp: Inputs, *, gamma: bool = True, mu: bool = False, eps: bool = False,
                     bbt: bool = False, src: str = "") -> list[Claim]:
    Q = inp["Q"]
    out = [
        Claim("Q symmetric", "Q - Q^T", ZERO, "Section II: Q^T = Q > 0", Q - Q.T, True),
        Claim("Q positive definite", "Q", PD, "Section II: Q^T = Q > 0", Q, True),
    ]
    if gamma:
        out.append(Claim("gamma > 0", "gamma", PD, f"{src}: translation factor gamma > 0", _s(inp["gamma"]), True))
    if mu:
        out.append(Claim("mu >= 0", "mu", PSD, "Theorem 2: Lipschitz constant mu >= 0", _s(inp["mu"]), True))
    if eps:
        out.append(Claim("epsilon > 0", "epsilon", PD, f"{src}: gain factor epsilon > 0", _s(inp["epsilon"]), True))
    if bbt:
        B = inp["B"]
        p = B.shape[1]
        out.append(Claim("lambda_max(B B^T) <= 1", "I_p - B^T B", PSD, f"{src}: lambda_max(B B^T) <= 1",
                         eye(p) - B.T @ B, True))
    return out


def _in_t1(inp: Inputs) -> list[Claim]:
    return _standing_claims(inp, src="Theorem 1")


def _var_t1(inp: Inputs, var: Inputs) -> list[Claim]:
    A, B, Q, g, R = inp["A"], inp["B"], inp["Q"], inp["gamma"], var["R"]
    return [
        Claim("R symmetric", "R - R^T", ZERO, "Theorem 1: R^T = R", R - R.T, False),
        Claim("R positive definite", "R", PD, "Theorem 1: R > 0", R, False),
        Claim("Theorem 1 Riccati inequality", "R A + A^T R - gamma R B B^T R + 2 Q", NSD,
              "Theorem 1: R A + A^T R - gamma R B B^T R + 2Q <= 0", theorem1_lhs(R, A, B, Q, g), False),
    ]


def _in_t2(inp: Inputs) -> list[Claim]:
    return _standing_claims(inp, mu=True, src="Theorem 2")


def _var_t2(inp: Inputs, var: Inputs) -> list[Claim]:
    A, B, Q, g, mu, P = inp["A"], inp["B"], inp["Q"], inp["gamma"], inp["mu"], var["P"]
    return [
        Claim("P symmetric", "P - P^T", ZERO, "Theorem 2: P^T = P", P - P.T, False),
        Claim("P positive definite", "P", PD, "Theorem 2: P > 0", P, False),
        Claim("Theorem 2 Riccati inequality", "P A + A^T P - P (gamma B B^T - I) P + 2 Q + mu^2 I", NSD,
              "Theorem 2: P A + A^T P - P(gamma B B^T - I)P + 2Q + mu^2 I <= 0",
              theorem2_lhs(P, A, B, Q, g, mu), False),
    ]


def _in_c1(inp: Inputs) -> list[Claim]:
    return _standing_claims(inp, gamma=False, eps=True, bbt=True, src="Corollary 1")


def _corollary_claims(cor: str, name: str, xi_name: str, xi_expr: str, Xt: FMat, g: Fraction, eps: Fraction,
                      xi: FMat) -> list[Claim]:
    """Corollary 1 / 2: ``gamma > 0``, ``Xt = Xt^T``, ``Xt >= eps^-1 I`` and the LMI ``xi < 0``."""
    n = Xt.shape[0]
    return [
        Claim("gamma > 0", "gamma", PD, f"{cor}: gamma > 0", _s(g), False),
        Claim(f"{name} symmetric", f"{name} - {name}^T", ZERO, f"{cor}: {name}^T = {name}", Xt - Xt.T, False),
        Claim(f"{name} - eps^-1 I >= 0", f"{name} - epsilon^-1 I", PSD, f"{cor}: {name} >= epsilon^-1 I",
              Xt + eye(n, -1 / eps), False),
        Claim(f"{cor} LMI {xi_name} < 0", xi_expr, ND, f"{cor}: {xi_name} < 0", xi, False),
    ]


def _var_c1(inp: Inputs, var: Inputs) -> list[Claim]:
    A, B, Q, eps, Rt, g = inp["A"], inp["B"], inp["Q"], inp["epsilon"], var["Rt"], var["gamma"]
    return _corollary_claims("Corollary 1", "Rt", "Xi~", "[[A Rt + Rt A^T - gamma B B^T, 2 Rt Q], [2 Q Rt, -2 Q]]",
                             Rt, g, eps, xi_tilde(Rt, A, B, Q, g))


def _in_c2(inp: Inputs) -> list[Claim]:
    return _standing_claims(inp, gamma=False, mu=True, eps=True, bbt=True, src="Corollary 2")


def _var_c2(inp: Inputs, var: Inputs) -> list[Claim]:
    A, B, Q, eps, mu, Pt, g = inp["A"], inp["B"], inp["Q"], inp["epsilon"], inp["mu"], var["Pt"], var["gamma"]
    return _corollary_claims(
        "Corollary 2", "Pt", "Xi^",
        "[[A Pt + Pt A^T - gamma B B^T + I, 2 Pt Q, mu Pt], [2 Q Pt, -2 Q, 0], [mu Pt, 0, -I]]",
        Pt, g, eps, xi_hat(Pt, A, B, Q, g, mu))


def _in_a1(inp: Inputs) -> list[Claim]:
    return _standing_claims(inp, eps="epsilon" in inp, src="Theorem 1")


def _audit_common(inp: Inputs, R: FMat, thm: str) -> list[Claim]:
    B, K = inp["B"], inp["K_u"]
    return [
        Claim("R symmetric", "R - R^T", ZERO, f"{thm}: R^T = R", R - R.T, False),
        Claim("B^T R = K_u", "B^T R - K_u", ZERO, f"{thm}: K_u = B^T R", B.T @ R - K, False),
        Claim("R positive definite", "R", PD, f"{thm}: R > 0", R, False),
    ]


def _var_a1(inp: Inputs, var: Inputs) -> list[Claim]:
    A, Q, g, K, R = inp["A"], inp["Q"], inp["gamma"], inp["K_u"], var["R"]
    n = A.shape[0]
    out = _audit_common(inp, R, "Theorem 1")
    out.append(Claim("audit Riccati inequality (Theorem 1)", "R A + A^T R - gamma K_u^T K_u + 2 Q", NSD,
                     "Theorem 1 with K_u = B^T R: R A + A^T R - gamma R B B^T R + 2Q <= 0",
                     audit_lhs(Method.THEOREM1, A, Q, K, R, g), False))
    if "epsilon" in inp:
        out.append(Claim("R <= eps I", "epsilon I - R", PSD, "Section III: R <= epsilon I",
                         eye(n, inp["epsilon"]) - R, False))
    return out


def _in_a2(inp: Inputs) -> list[Claim]:
    return _standing_claims(inp, mu=True, src="Theorem 2")


def _var_a2(inp: Inputs, var: Inputs) -> list[Claim]:
    A, Q, g, mu, K, R = inp["A"], inp["Q"], inp["gamma"], inp["mu"], inp["K_u"], var["R"]
    out = _audit_common(inp, R, "Theorem 2")
    out.append(Claim("audit block inequality (Theorem 2)",
                     "[[R A + A^T R - gamma K_u^T K_u + 2 Q + mu^2 I, R], [R, -I]]", NSD,
                     "Theorem 2 with K_u = B^T R, by the Schur complement of -I",
                     audit_lhs(Method.THEOREM2, A, Q, K, R, g, mu), False))
    return out


def _derived_gain_R(name: str) -> Callable[[Inputs, Inputs], dict[str, FMat]]:
    def f(inp: Inputs, var: Inputs) -> dict[str, FMat]:
        return {"K_u": inp["B"].T @ var[name]}
    return f


def _derived_gain_inv(name: str) -> Callable[[Inputs, Inputs], dict[str, FMat]]:
    def f(inp: Inputs, var: Inputs) -> dict[str, FMat]:
        return {"K_u": inp["B"].T @ inverse(var[name])}
    return f


@dataclass(frozen=True)
class KindSpec:
    """A certificate kind: the paper's result, its inputs and variables, and its claims."""

    name: str
    source: str
    inputs: tuple[str, ...]
    optional_inputs: tuple[str, ...]
    variables: tuple[str, ...]
    input_claims: Callable[[Inputs], list[Claim]]
    variable_claims: Callable[[Inputs, Inputs], list[Claim]]
    gain_projection: str | None = None  # variable projected onto B^T X = K_u
    shift: tuple[str, str] | None = None  # (variable, claim) for an interior shift X + tau I
    derived: Callable[[Inputs, Inputs], dict[str, FMat]] | None = None


KINDS: dict[str, KindSpec] = {k.name: k for k in (
    KindSpec(Method.THEOREM1.value, "Theorem 1", ("A", "B", "Q", "gamma"), (), ("R",), _in_t1, _var_t1,
                          derived=_derived_gain_R("R")),
    KindSpec(Method.THEOREM2.value, "Theorem 2", ("A", "B", "Q", "gamma", "mu"), (), ("P",), _in_t2, _var_t2,
                          derived=_derived_gain_R("P")),
    KindSpec(Method.COROLLARY1.value, "Corollary 1", ("A", "B", "Q", "epsilon"), (), ("Rt", "gamma"),
                            _in_c1, _var_c1, shift=("Rt", "Rt - eps^-1 I >= 0"), derived=_derived_gain_inv("Rt")),
    KindSpec(Method.COROLLARY2.value, "Corollary 2", ("A", "B", "Q", "epsilon", "mu"), (), ("Pt", "gamma"),
                            _in_c2, _var_c2, shift=("Pt", "Pt - eps^-1 I >= 0"), derived=_derived_gain_inv("Pt")),
    KindSpec("audit_" + Method.THEOREM1.value, "Theorem 1 (audit of a given K_u)", ("A", "B", "Q", "gamma", "K_u"),
                                ("epsilon",), ("R",), _in_a1, _var_a1, gain_projection="R"),
    KindSpec("audit_" + Method.THEOREM2.value, "Theorem 2 (audit of a given K_u)",
                                ("A", "B", "Q", "gamma", "mu", "K_u"), (), ("R",), _in_a2, _var_a2,
                                gain_projection="R"),
)}
"""The certificate kinds and the paper's results they certify."""


def kind(name: str) -> KindSpec:
    """The kind ``name``, or :class:`SpecError` naming the field ``kind``."""
    try:
        return KINDS[name]
    except KeyError:
        raise SpecError("kind", f"unknown certificate kind {name!r} (one of {', '.join(KINDS)})") from None


def check_shapes(spec: KindSpec, inp: Inputs, var: Inputs | None, err: type[SpecError]) -> None:
    """Dimensions: A n x n, B n x p, Q n x n, K_u p x n, matrix variables n x n."""
    n = check_square("inputs.A", inp["A"], error=err)
    _, p = check_shape("inputs.B", inp["B"], n, None, context=f"A is {n} x {n}", error=err)
    check_shape("inputs.Q", inp["Q"], n, n, context="as A", error=err)
    if "K_u" in inp:
        check_shape("inputs.K_u", inp["K_u"], p, n, context=f"B is {n} x {p}", error=err)
    for name, v in (var or {}).items():
        if name not in SCALARS:
            check_shape(f"variables.{name}", v, n, n, context="as A", error=err)


def parse_inputs(spec: KindSpec, inputs: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in spec.inputs + spec.optional_inputs:
        if name not in inputs or inputs[name] is None:
            if name in spec.inputs:
                raise SpecError(f"inputs.{name}", f"missing (kind {spec.name} needs {', '.join(spec.inputs)})")
            continue
        v = inputs[name]
        if name in SCALARS:
            out[name] = to_fraction(v, f"inputs.{name}")
        else:
            out[name] = to_fraction_matrix(v, f"inputs.{name}", vector="row" if name == "K_u" else "column")
    extra = set(inputs) - set(spec.inputs + spec.optional_inputs)
    if extra:
        raise SpecError("inputs", f"unexpected input(s) {sorted(extra)} for kind {spec.name}")
    return out


def parse_variables(spec: KindSpec, variables: Mapping[str, Any]) -> tuple[dict[str, Any], bool]:
    """Numeric variables as Fractions (floats via their shortest decimal string) and whether all
    were given exactly (no float anywhere)."""
    out: dict[str, Any] = {}
    exact = True

    def has_float(v: Any) -> bool:
        if hasattr(v, "dtype"):
            return v.dtype.kind == "f"
        if isinstance(v, float):
            return True
        if isinstance(v, (list, tuple)):
            return any(has_float(w) for w in v)
        return False

    for name in spec.variables:
        if name not in variables or variables[name] is None:
            raise SpecError(f"variables.{name}", f"missing (kind {spec.name} needs {', '.join(spec.variables)})")
        v = variables[name]
        exact = exact and not has_float(v)
        out[name] = to_fraction(v, f"variables.{name}") if name in SCALARS else to_fraction_matrix(
            v, f"variables.{name}")
    extra = set(variables) - set(spec.variables)
    if extra:
        raise SpecError("variables", f"unexpected variable(s) {sorted(extra)} for kind {spec.name}")
    return out, exact
