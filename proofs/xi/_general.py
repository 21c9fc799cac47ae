"""General proofs of the matrix-algebra identities of Xi et al.: symbolic in ``N``, the graph
and its weights, ``d``, ``p`` and the matrices.

Two provers do the work: the Kronecker word algebra of :mod:`proofs._kron` (for (4)-(9),
(11), (13), (15), (17), the V-dot expression after (13), (23)-(26) and the suite's repair
argument) and the index calculus of :mod:`proofs._index` (for (3), (12), (14), (18), (21):
sums over agents and neighbours of a symbolic graph). The Laplacians enter only through
``L 1 = 0``, symmetry and, for ``L_0``, its eigendecomposition ``L_0 = U~ Lambda U~^T`` with
``U = [1/sqrt(N), U~]`` orthonormal (Section III). Every function returns an
:class:`~gpc_verify.core.verdict.Outcome` with scope ``general`` when proved; the parameters
marked "for tests" plant a wrong statement, which the prover must refute.
"""

from __future__ import annotations

from typing import Any

import sympy as sp

from gpc_verify.core.verdict import Outcome, conjoin

from . import _index as IX
from ._graphs import edges_path, exact_basis, laplacian_exact
from ._kron import (
    Algebra,
    KronIdentity,
    Rules,
    Witness,
    deriv,
    dot,
    op,
    prove,
    quad,
    vec,
)
from ._outcomes import general_outcome
from ._symbolic_n import _I, _K, _P, _Q, B_FORM, N_SYM, eq14_symbolic_N

GAMMA = sp.Symbol("gamma", positive=True)
MU = sp.Symbol("mu", positive=True)
LAMBDA = sp.Symbol("lambda", positive=True)
EPS = sp.Symbol("epsilon", positive=True)

KRON_METHOD = ("sympy: Kronecker word algebra (mixed-product rule, transposes, stated relations), "
               "symbolic N, graph, d, p")
INDEX_METHOD = "sympy: index calculus over symbolic N and a symbolic graph (adjacency a_ik, weights w_ik)"


# --------------------------------------------------------------------------------------
# the algebra of Section III
# --------------------------------------------------------------------------------------


def agent_rules() -> Rules:
    """Agent-side relations: ``U = [u, U~]`` orthonormal with ``u = 1/sqrt(N)``, Laplacians."""
    N = N_SYM
    r = Rules(symmetric={"L_w", "L_0", "Lam", "L_N"})
    r.add("u", [(1 / sp.sqrt(N), "one")], "u = U e_1 = 1_N / sqrt(N)")
    r.add("Ut^T Ut", "", "U~^T U~ = I_{N-1} (U orthonormal)")
    r.add("Ut^T one", 0, "U~^T 1 = 0 (U orthonormal, first column 1/sqrt(N))")
    r.add("Ut Ut^T", [(1, ""), (-1 / N, "one one^T")], "U~ U~^T = I - 11^T/N (U U^T = I, M.UUt=LN)")
    r.add("one^T one", [(N, "")], "1^T 1 = N")
    r.add("L_w one", 0, "L_w 1 = 0 (L_w symmetric: also 1^T L_w = 0)")
    r.add("L_0", "Ut Lam Ut^T", "L_0 = U diag(0, Lambda) U^T = U~ Lambda U~^T, Lambda = diag(lambda_2..lambda_N)")
    r.add("L_N", [(1, ""), (-1 / N, "one one^T")], "L_N = I - 11^T/N")
    return r


def state_rules(gains: str = "general", P: str = "R") -> Rules:
    """State-side relations: ``R`` (``P``) and ``Q`` symmetric; Theorem gains ``K_u = B^T R``,
    ``K_w = R B B^T R`` when ``gains == "theorem"``; general ``K_u``, ``K_w`` otherwise."""
    r = Rules(symmetric={"R", "P", "Q"})
    if gains == "theorem":
        r.add("K_u", f"B^T {P}", f"K_u = B^T {P}")
        r.add("K_w", f"{P} B B^T {P}", f"K_w = {P} B B^T {P}")
    return r


def algebra(gains: str = "general", P: str = "R") -> Algebra:
    return Algebra(agent_rules(), state_rules(gains, P))


def witness() -> Witness:
    """A concrete instance for nonzero residuals: ``N = 3`` (path P_3, exact eigenbasis,
    weights 2 and 3), ``d = 2``, ``p = 1``, integer matrices and states."""
    b = exact_basis(3, tuple(edges_path(3)), "path P_3")
    U = b.U()
    Lw = laplacian_exact(3, edges_path(3), [sp.Integer(2), sp.Integer(3)])
    env_n = {"one": sp.ones(3, 1), "u": U[:, 0], "Ut": U[:, 1:], "L_w": Lw, "L_0": b.L0,
             "Lam": sp.diag(*b.lams[1:]), "L_N": sp.eye(3) - sp.ones(3, 3) / 3}
    M = sp.Matrix
    env_d = {"A": M([[1, 2], [-1, 3]]), "B": M([[1], [2]]), "R": M([[2, 1], [1, 3]]), "P": M([[3, 1], [1, 2]]),
             "Q": M([[1, 0], [0, 2]]), "K_u": M([[1, -1]]), "K_w": M([[1, 2], [0, 1]]), "e": M([[1], [-2]])}
    vectors = {"x": M([1, -2, 3, 0, 2, 1]), "F": M([2, 1, -1, 3, 0, -2]), "e": M([1, -2])}
    return Witness(3, 2, env_n, env_d, vectors, {GAMMA: 2, MU: sp.Rational(1, 2), LAMBDA: 3, EPS: 5, N_SYM: 3},
                   "N = 3, path P_3 with weights w_12 = 2, w_23 = 3, exact orthonormal eigenbasis; d = 2, p = 1")


def _zeta() -> Any:
    return op("Ut^T") @ vec("x")


def _xdot(nonlinear: bool = False) -> Any:
    """(3): ``x' = (I (x) A - L_w (x) B K_u) x`` (plus ``F(x)`` for (22))."""
    v = (op("", "A") - op("L_w", "B K_u")) @ vec("x")
    return v + vec("F") if nonlinear else v


# --------------------------------------------------------------------------------------
# model identities (Section III)
# --------------------------------------------------------------------------------------


def eq3_general(nonlinear: bool = False) -> Outcome:
    """(3) (or (22) with ``nonlinear``) from (1)/(22) and protocol (2), agent ``i``, symbolic N
    and graph: ``sum_k [delta_ik A - (L_w)_ik B K_u] x_k (+ f_i) = A x_i (+ f_i) + B K_u sum_k a_ik
    w_ik (x_k - x_i)``, with ``A``, ``B``, ``K_u`` noncommutative (any ``d``, ``p``)."""
    A, B, Ku = sp.symbols("A B K_u", commutative=False)
    i, k, q = _I, _K, _Q
    x = IX.XV
    fv = sp.IndexedBase("f")
    lhs = [((sp.KroneckerDelta(i, k) * A - IX.lapw(i, k) * B * Ku) * x[k], [k])]
    rhs = [(A * x[i], []), (B * Ku * IX.ADJ[i, k] * IX.WGT[i, k] * (x[k] - x[i]), [k])]
    if nonlinear:
        lhs.append((fv[i], []))
        rhs.append((fv[i], []))
    out = IX.prove_index_identity(lhs, rhs, x[q], (i, q), INDEX_METHOD,
                                  "component i of (I (x) A - L_w (x) B K_u) x equals A x_i + B K_u sum_{k in N_i} "
                                  "w_ik (x_k - x_i): coefficient of every x_q, cases i = q and i != q",
                                  nc_values={A: 2, B: 3, Ku: 5})
    return out


def eq45_general(nonlinear: bool = False) -> Outcome:
    """(4)-(5) (or (23)-(24)): ``(u^T (x) I) x' = A x~_1 [+ (u^T (x) I) F]`` and
    ``(U~^T (x) I) x' = (I (x) A - U~^T L_w U~ (x) B K_u) zeta [+ (U~^T (x) I) F]``."""
    alg = algebra()
    xd = _xdot(nonlinear)
    x1 = op("u^T") @ vec("x")
    z = _zeta()
    r4 = op("", "A") @ x1
    r5 = (op("", "A") - op("Ut^T L_w Ut", "B K_u")) @ z
    if nonlinear:
        r4 = r4 + op("one^T", "", 1 / sp.sqrt(N_SYM)) @ vec("F")
        r5 = r5 + op("Ut^T") @ vec("F")
    ids = [KronIdentity("(23)" if nonlinear else "(4)", op("u^T") @ xd, r4),
           KronIdentity("(24)" if nonlinear else "(5)", op("Ut^T") @ xd, r5)]
    return prove(alg, ids, KRON_METHOD, "multiply (3) by U^T (x) I; u^T L_w = 0 and L_w U~ U~^T = L_w",
                 witness())


def eq69_general() -> Outcome:
    """(6)-(9) and ``x = x_c + x_cbar`` with ``x~_1 = (u^T (x) I) x``, ``zeta = (U~^T (x) I) x``."""
    alg = algebra()
    x = vec("x")
    x1 = op("u^T") @ x
    z = _zeta()
    x_c = op("u") @ x1             # (6)/(9): U e_1 (x) x~_1 = (U (x) I)[x~_1; 0]
    x_cbar = op("Ut") @ z          # (8): sum_{i>=2} U e_i (x) x~_i = (U (x) I)[0; zeta]
    ids = [KronIdentity("(7) U e_1 (x) x~_1 = (1/sqrt N) 1 (x) x~_1", x_c, op("one", "", 1 / sp.sqrt(N_SYM)) @ x1),
           KronIdentity("x = x_c + x_cbar", x_c + x_cbar, x)]
    return prove(alg, ids, KRON_METHOD,
                 "U = [u, U~], x~ = [x~_1; zeta]: sum_{i>=2} U e_i (x) x~_i = (U~ (x) I) zeta and (U (x) I)[a; b] = "
                 "(u (x) I) a + (U~ (x) I) b (block partition); u u^T + U~U~^T = I", witness())


def xc_orth_general() -> Outcome:
    """``x_c^T x_cbar = 0``, ``||x_cbar||^2 = ||zeta||^2 = x^T (L_N (x) I) x``."""
    alg = algebra()
    x = vec("x")
    x_c = op("u u^T") @ x
    x_cbar = op("Ut Ut^T") @ x
    z = _zeta()
    ids = [KronIdentity("x_c^T x_cbar = 0", dot(alg, x_c, x_cbar), dot(alg, x, x, op("", "", 0))),
           KronIdentity("||x_cbar||^2 = ||zeta||^2", dot(alg, x_cbar, x_cbar), dot(alg, z, z)),
           KronIdentity("||zeta||^2 = x^T (L_N (x) I) x", dot(alg, z, z), quad(alg, x, op("L_N")))]
    return prove(alg, ids, KRON_METHOD, "U~^T 1 = 0, U~^T U~ = I, U~ U~^T = L_N", witness())


def quad_zeta_general(name: str, M: str, label: str) -> Outcome:
    """``zeta^T (I (x) M) zeta = x^T (L_N (x) M) x = sum_{i>=2} x~_i^T M x~_i`` ((15), (17))."""
    alg = algebra()
    x = vec("x")
    z = _zeta()
    ids = [KronIdentity(label, quad(alg, z, op("", M)), quad(alg, x, op("L_N", M)))]
    return prove(alg, ids, KRON_METHOD,
                 f"zeta = (U~^T (x) I) x gives zeta^T (I (x) {M}) zeta = x^T (U~U~^T (x) {M}) x and U~U~^T = L_N; "
                 f"sum_(i>=2) x~_i^T {M} x~_i = zeta^T (I (x) {M}) zeta (zeta = [x~_2; ...; x~_N])",
                 witness(), {"identity": name})


# --------------------------------------------------------------------------------------
# Theorem 1
# --------------------------------------------------------------------------------------


def _vdot_quadratic(alg: Algebra, nonlinear: bool = False) -> Any:
    """d/dt zeta^T (I (x) R) zeta along (3) (or (22)), U~ constant on a switching interval."""
    P = "P" if nonlinear else "R"
    z = _zeta()
    return deriv(alg, quad(alg, z, op("", P)), {"x": _xdot(nonlinear)})


def _weight_terms_chain_rule() -> Outcome:
    """d/dt of the weight terms of (10) on a switching interval, symbolic N and graph:
    ``d/dt sum_i sum_{k in N_i} (w_ik + l_ik)^2 / 2 + (gamma/N) sum_i sum_{k != i} (gamma_ik - w_ik)
    = sum_i sum_{k in N_i} (w_ik + l_ik) w'_ik - (gamma/N) sum_i sum_{k != i} w'_ik``
    (chain rule inside the sum: the (i, k) summand depends on w_ik only; gamma_ik constant)."""
    i, k = _I, _K
    a, w = IX.ADJ, IX.WGT
    wd = sp.IndexedBase("wdot")
    V2 = a[i, k] * (w[i, k] + IX.lap0(i, k)) ** 2 / 2
    V3 = GAMMA / N_SYM * (1 - sp.KroneckerDelta(i, k)) * (IX.GAM[i, k] - w[i, k])
    ddt = [(sp.diff(IX.canon(V2), w[i, k]) * wd[i, k], [k, i]), (sp.diff(V3, w[i, k]) * wd[i, k], [k, i])]
    formula = [(a[i, k] * (w[i, k] + IX.lap0(i, k)) * wd[i, k], [k, i]),
               (-GAMMA / N_SYM * (1 - sp.KroneckerDelta(i, k)) * wd[i, k], [k, i])]
    return IX.prove_index_identity(ddt, formula, wd[_P, _Q], (_P, _Q), INDEX_METHOD,
                                   "chain rule inside the double sum (the (i,k) summand depends on w_ik only)",
                                   scalars={GAMMA: 2})


def eq11_general() -> Outcome:
    """(11): V-dot along (3) and (2), general ``K_u``, ``K_w``, symbolic N, graph, d, p."""
    alg = algebra("general")
    z = _zeta()
    M = op("", "R A") + op("", "A^T R") - op("Ut^T L_w Ut", "R B K_u") - op("Ut^T L_w Ut", "K_u^T B^T R")
    quad_part = prove(alg, [KronIdentity("d/dt zeta^T (I (x) R) zeta = first term of (11)",
                                         _vdot_quadratic(alg), quad(alg, z, M))],
                      KRON_METHOD, "zeta' = (U~^T (x) I) x', x' by (3); symmetrization of the quadratic form",
                      witness())
    return conjoin({"quadratic term": quad_part, "weight terms (chain rule)": _weight_terms_chain_rule()},
                   "general: Kronecker algebra + index calculus")


def eq12_general(gamma_sign: int = -1, LN_coef: sp.Expr | None = None) -> Outcome:
    """(12) for symbolic N, a symbolic graph, symbolic weights and a general ``K_w`` (any d):
    ``sum_{i,k} a_ik (w_ik + l_ik) w'_ik - (gamma/N) sum_{i, k != i} w'_ik =
    2 sum_{i,k} (L_w - L_0 + gamma_sign * gamma L_N)_{ik} b_ik``, ``b_ik = x_i^T K_w x_k``.
    The paper's statement is ``gamma_sign = -1``; ``gamma_sign`` and ``LN_coef`` (replacing
    ``1/N`` in ``L_N``) are for tests."""
    i, k = _I, _K
    coef = (1 / N_SYM) if LN_coef is None else LN_coef
    LNik = sp.KroneckerDelta(i, k) - coef
    lhs = [(IX.ADJ[i, k] * (IX.WGT[i, k] + IX.lap0(i, k)) * IX.qpair(i, k), [k, i]),
           (-GAMMA / N_SYM * (1 - sp.KroneckerDelta(i, k)) * IX.qpair(i, k), [k, i])]
    rhs = [(2 * (IX.lapw(i, k) - IX.lap0(i, k) + gamma_sign * GAMMA * LNik) * B_FORM[i, k], [k, i])]
    return IX.prove_index_identity(lhs, rhs, B_FORM[_P, _Q], (_P, _Q), INDEX_METHOD,
                                   "w'_ik = (x_k - x_i)^T K_w (x_k - x_i) = b_kk + b_ii - b_ik - b_ki; coefficient of "
                                   "every b_pq (cases p = q, p != q) with l_ik = (L_0)_ik, k in N_i <=> a_ik = 1",
                                   scalars={GAMMA: 2})


def eq13_general(gamma_sign: int = -1) -> Outcome:
    """(13): ``x^T ((L_w - L_0 - gamma L_N) (x) K_w) x = zeta^T ((U~^T L_w U~ - U~^T L_0 U~ - gamma I)
    (x) K_w) zeta``, and the two facts it uses, ``U~^T L_N U~ = I``, ``U~^T L_0 U~ = Lambda``."""
    alg = algebra("general")
    x = vec("x")
    z = _zeta()
    lhs = quad(alg, x, op("L_w", "K_w") - op("L_0", "K_w") + op("L_N", "K_w", gamma_sign * GAMMA))
    rhs = quad(alg, z, op("Ut^T L_w Ut", "K_w") - op("Ut^T L_0 Ut", "K_w") + op("", "K_w", gamma_sign * GAMMA))
    ids = [KronIdentity("(13)", lhs, rhs),
           KronIdentity("U~^T L_N U~ = I", op("Ut^T L_N Ut"), op()),
           KronIdentity("U~^T L_0 U~ = Lambda", op("Ut^T L_0 Ut"), op("Lam"))]
    return prove(alg, ids, KRON_METHOD, "zeta = (U~^T (x) I) x, U~U~^T = L_N, L_w 1 = 0, L_0 = U~ Lambda U~^T",
                 witness())


def vdot_general(nonlinear: bool = False, lam_coef: int = 2) -> Outcome:
    """The V-dot expression after (13) (Theorem 1), or its Theorem 2 analogue (``nonlinear``):
    with ``K_u = B^T R``, ``K_w = R B B^T R`` and the weight terms replaced by (12),
    ``V' = zeta^T (I (x) (RA + A^T R) - 2 (Lambda + gamma I) (x) R B B^T R) zeta [+ 2 zeta^T (U~^T (x) P) F]``,
    i.e. ``sum_{i>=2} x~_i^T (RA + A^T R - 2 (lambda_i + gamma) R B B^T R) x~_i [+ ...]``.
    ``lam_coef`` (the 2 in front of lambda_i) is for tests."""
    P = "P" if nonlinear else "R"
    alg = algebra("theorem", P)
    x = vec("x")
    z = _zeta()
    weights = 2 * quad(alg, x, op("L_w", "K_w") - op("L_0", "K_w") - op("L_N", "K_w", GAMMA))  # (12)
    vd = _vdot_quadratic(alg, nonlinear) + weights
    M = (op("", f"{P} A") + op("", f"A^T {P}") - op("Lam", f"{P} B B^T {P}", lam_coef)
         - op("", f"{P} B B^T {P}", 2 * GAMMA))
    target = quad(alg, z, M)
    if nonlinear:
        target = target + 2 * dot(alg, z, vec("F"), op("Ut^T", P))
    ids = [KronIdentity("V-dot = sum_(i>=2) x~_i^T (...) x~_i" + (" + 2 zeta^T (U~^T (x) P) F" if nonlinear else ""),
                        vd, target)]
    if nonlinear:
        # V' - bound = -||a - b||^2 + [F^T (U~U~^T (x) I) F - mu^2 ||zeta||^2], a = (I (x) P) zeta, b = (U~^T (x) I) F
        bound = quad(alg, z, M + op("", "P P") + op("", "", MU**2))
        a_v = op("", "P") @ z
        b_v = op("Ut^T") @ vec("F")
        lip = quad(alg, vec("F"), op("Ut Ut^T")) - MU**2 * dot(alg, z, z)
        ids.append(KronIdentity("V-dot - bound = -||a - b||^2 + lip", vd - bound,
                                -dot(alg, a_v - b_v, a_v - b_v) + lip))
    quad_part = prove(alg, ids, KRON_METHOD,
                      "(11) with K_u = B^T R; weight terms by (12) (T1.eq12, general); L_0 = U~ Lambda U~^T; "
                      "zeta = [x~_2; ...; x~_N], Lambda = diag(lambda_2..lambda_N)", witness())
    return conjoin({"V-dot expression": quad_part, "(12) for the weight terms": eq12_general()},
                   "general: Kronecker algebra + index calculus")


def gram_general(only: str = "") -> Outcome:
    """State-side identities used by T1.wdot>=0 (``only="w'"``), T1.translation (``"(RA"``) and
    T1.strict (``"RA"``), for any d, p (``only`` selects by label prefix)."""
    alg = algebra("general")
    K = op("", "B^T R")
    e = vec("e")
    v = K @ e
    ric = op("", "R A") + op("", "A^T R") - op("", "R B B^T R", GAMMA) + op("", "Q", 2)
    ids = [KronIdentity("w'_ik = e^T R B B^T R e = ||B^T R e||^2 (e = x_k - x_i)",
                        quad(alg, e, op("", "R B B^T R")), dot(alg, v, v)),
           KronIdentity("(RA + A^T R - 2 gamma RBB^TR) - (RA + A^T R - 2 (lambda + gamma) RBB^TR) = 2 lambda K^T K",
                        (op("", "R A") + op("", "A^T R") - op("", "R B B^T R", 2 * GAMMA))
                        - (op("", "R A") + op("", "A^T R") - op("", "R B B^T R", 2 * (LAMBDA + GAMMA))),
                        2 * LAMBDA * (K.T(alg) @ K)),
           KronIdentity("RA + A^T R - 2 gamma RBB^TR = Riccati - 2Q - gamma K^T K",
                        op("", "R A") + op("", "A^T R") - op("", "R B B^T R", 2 * GAMMA),
                        ric - op("", "Q", 2) - GAMMA * (K.T(alg) @ K))]
    ids = [i for i in ids if i.label.startswith(only)]
    return prove(alg, ids, KRON_METHOD, "R = R^T; K = B^T R", witness())


def jxh_general() -> Outcome:
    """``(1/N) sum_{i,k} (x_k - x_i)^T Q (x_k - x_i) = sum_{i>=2} 2 x~_i^T Q x~_i``: (14) in
    general (double sums) and (15) in general (Kronecker algebra)."""
    e14 = eq14_symbolic_N()
    e14.evidence.cases = None  # a general proof counts no cases; the instances are counted by the caller
    return conjoin({"(14)": e14, "(15)": quad_zeta_general("(15)", "Q", "x^T (L_N (x) Q) x = "
                                                                         "zeta^T (I (x) Q) zeta")},
                   "general: index calculus + Kronecker algebra")


def eq21_general() -> Outcome:
    """``(gamma/N) sum_{i, k != i} w'_ik = 2 gamma sum_{i>=2} x~_i^T K_w x~_i`` with ``K_w = R B B^T R``."""
    i, k = _I, _K
    lhs = [(GAMMA / N_SYM * (1 - sp.KroneckerDelta(i, k)) * IX.qpair(i, k), [k, i])]
    rhs = [(2 * GAMMA * IX.lapN(i, k) * B_FORM[i, k], [k, i])]
    sums = IX.prove_index_identity(lhs, rhs, B_FORM[_P, _Q], (_P, _Q), INDEX_METHOD,
                                   "(gamma/N) sum_{i,k != i} w'_ik = 2 gamma x^T (L_N (x) K_w) x, b_ik = x_i^T K_w x_k",
                                   scalars={GAMMA: 2})
    return conjoin({"sum of all w'": sums,
                    "L_N -> zeta": quad_zeta_general("(21)", "K_w", "x^T (L_N (x) K_w) x = zeta^T (I (x) K_w) zeta")},
                   "general: index calculus + Kronecker algebra")


def eq18_general() -> Outcome:
    """(18): the first sum is 0 at ``w(0) = 1``; the second is ``sum a_ik (w_ik - 1)^2 / 2 >= 0``."""
    i, k = _I, _K
    a, w = IX.ADJ, IX.WGT
    summand = a[i, k] * (w[i, k] + IX.lap0(i, k)) ** 2 / 2
    first = IX.canon(summand.subs(w[i, k], 1))
    square = IX.canon(summand - a[i, k] * (w[i, k] - 1) ** 2 / 2)
    ok = first == 0 and square == 0
    return general_outcome(ok if ok else None, INDEX_METHOD,
                           "summand a_ik (w_ik + l_ik)^2 / 2 with l_ik = (L_0)_ik: at w = 1 it is 0 (a_ik^2 = a_ik, "
                           "a_ii = 0); in general it is a_ik (w_ik - 1)^2 / 2 >= 0 (a_ik in {0, 1})",
                           {"summand at w = 1": str(first), "summand - a (w - 1)^2 / 2": str(square)})


def repair_general(nonlinear: bool) -> Outcome:
    """The suite's alternative argument (T1.repair / T2.repair) in general: (a) the derivative
    of ``W = zeta^T (I (x) R) zeta``; (b) the coupling term is ``x^T (L_w (x) K_w) x =
    (1/2) sum_{i,k} a_ik w_ik ||B^T R (x_i - x_k)||^2``; (c) ``W = x^T (L_N (x) R) x`` does not
    depend on the graph; (d) ``W' - sum x~^T (gamma K_w - 2Q) x~`` = hypothesis terms - squares."""
    P = "P" if nonlinear else "R"
    alg = algebra("theorem", P)
    x = vec("x")
    z = _zeta()
    W = quad(alg, z, op("", P))
    Wd = deriv(alg, W, {"x": _xdot(nonlinear)})
    coup = quad(alg, z, op("Ut^T L_w Ut", "K_w"))
    a_part = quad(alg, z, op("", f"{P} A") + op("", f"A^T {P}")) - 2 * coup
    if nonlinear:
        a_part = a_part + 2 * dot(alg, z, vec("F"), op("Ut^T", P))
    hyp = quad(alg, z, op("", "K_w", GAMMA) - op("", "Q", 2))
    if not nonlinear:
        ric = op("", "R A") + op("", "A^T R") - op("", "R B B^T R", GAMMA) + op("", "Q", 2)
        target = quad(alg, z, ric) - 2 * quad(alg, x, op("L_w", "K_w"))
    else:
        ric = (op("", "P A") + op("", "A^T P") - op("", "P B B^T P", GAMMA) + op("", "P P") + op("", "Q", 2)
               + op("", "", MU**2))
        a_v = op("", "P") @ z
        b_v = op("Ut^T") @ vec("F")
        lip = quad(alg, vec("F"), op("Ut Ut^T")) - MU**2 * dot(alg, z, z)
        target = quad(alg, z, ric) - 2 * quad(alg, x, op("L_w", "K_w")) - dot(alg, a_v - b_v, a_v - b_v) + lip
    ids = [KronIdentity("(a) derivative identity", Wd, a_part),
           KronIdentity("(b) coupling = x^T (L_w (x) K_w) x", coup, quad(alg, x, op("L_w", "K_w"))),
           KronIdentity("(c) W = x^T (L_N (x) R) x, no graph in it", W, quad(alg, x, op("L_N", P))),
           KronIdentity("(d) bound = -(hypothesis terms) - (squares)", Wd - hyp, target)]
    kron_part = prove(alg, ids, KRON_METHOD, "U~U~^T = L_N for every graph's eigenbasis; L_w 1 = 0", witness())
    i, k = _I, _K
    sos = IX.prove_index_identity(
        [(IX.lapw(i, k) * B_FORM[i, k], [k, i])],
        [(IX.ADJ[i, k] * IX.WGT[i, k] * IX.qpair(i, k) / 2, [k, i])], B_FORM[_P, _Q], (_P, _Q), INDEX_METHOD,
        "x^T (L_w (x) K_w) x = (1/2) sum_{i,k} a_ik w_ik (x_i - x_k)^T K_w (x_i - x_k), b_ik = x_i^T K_w x_k; with "
        "K_w = R B B^T R each term is w_ik ||B^T R (x_i - x_k)||^2 (T1.wdot>=0)")
    return conjoin({"(a)-(d) Kronecker algebra": kron_part, "(b) sum over edges": sos},
                   "general: Kronecker algebra + index calculus")


def young_general() -> Outcome:
    """(26): ``sum_{i>=2} x~_i^T P P x~_i + F^T (U~U~^T (x) I) F - 2 zeta^T (U~^T (x) P) F = ||a - b||^2``."""
    alg = algebra("theorem", "P")
    z = _zeta()
    F = vec("F")
    lhs = 2 * dot(alg, z, F, op("Ut^T", "P"))
    rhs = quad(alg, z, op("", "P P")) + quad(alg, F, op("Ut Ut^T"))
    a_v = op("", "P") @ z
    b_v = op("Ut^T") @ F
    return prove(alg, [KronIdentity("RHS - LHS = ||a - b||^2", rhs - lhs, dot(alg, a_v - b_v, a_v - b_v))],
                 KRON_METHOD, "a = (I (x) P) zeta, b = (U~^T (x) I) F; P = P^T", witness())


def lipschitz_equalities_general() -> Outcome:
    """``F^T (U~U~^T (x) I) F = F^T (L_N (x) I) F`` and ``mu^2 x^T (U~U~^T (x) I) x = mu^2 ||zeta||^2`` ((25))."""
    alg = algebra()
    F, x = vec("F"), vec("x")
    z = _zeta()
    return prove(alg, [KronIdentity("F^T (U~U~^T (x) I) F = F^T (L_N (x) I) F", quad(alg, F, op("Ut Ut^T")),
                                    quad(alg, F, op("L_N"))),
                       KronIdentity("mu^2 x^T (U~U~^T (x) I) x = mu^2 sum_(i>=2) x~_i^T x~_i",
                                    MU**2 * quad(alg, x, op("Ut Ut^T")), MU**2 * dot(alg, z, z))],
                 KRON_METHOD, "U~U~^T = L_N; zeta = (U~^T (x) I) x", witness())


def strict2_general() -> Outcome:
    """Theorem 2: ``PA + A^T P - 2 gamma PBB^TP + PP + mu^2 I = Riccati_2 - 2Q - gamma K^T K``."""
    alg = algebra("general", "P")
    K = op("", "B^T P")
    ric = (op("", "P A") + op("", "A^T P") - op("", "P B B^T P", GAMMA) + op("", "P P") + op("", "Q", 2)
           + op("", "", MU**2))
    lhs = op("", "P A") + op("", "A^T P") - op("", "P B B^T P", 2 * GAMMA) + op("", "P P") + op("", "", MU**2)
    return prove(alg, [KronIdentity("LHS = Riccati_2 - 2Q - gamma K^T K", lhs,
                                    ric - op("", "Q", 2) - GAMMA * (K.T(alg) @ K))],
                 KRON_METHOD, "P = P^T, K = B^T P", witness())


def jstar_x0_general() -> Outcome:
    """Corollaries 1-2: ``J*_x(0) = x^T (L_N (x) R) x = sum_{i>=2} x~_i^T R x~_i`` and
    ``eps sum_{i>=2} ||x~_i||^2 - J*_x(0) = zeta^T (I (x) (eps I - R)) zeta`` (``>= 0`` when ``R <= eps I``)."""
    alg = algebra()
    x = vec("x")
    z = _zeta()
    ids = [KronIdentity("x^T (L_N (x) R) x = zeta^T (I (x) R) zeta", quad(alg, x, op("L_N", "R")),
                        quad(alg, z, op("", "R"))),
           KronIdentity("eps ||zeta||^2 - zeta^T (I (x) R) zeta = zeta^T (I (x) (eps I - R)) zeta",
                        EPS * dot(alg, z, z) - quad(alg, z, op("", "R")),
                        quad(alg, z, op("", "", EPS) - op("", "R")))]
    return prove(alg, ids, KRON_METHOD, "U~U~^T = L_N; eps I - R >= 0 by hypothesis", witness())
