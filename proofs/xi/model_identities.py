"""Model identities of Section III (Xi et al.): the transformation (3)-(9) and the quadratic-
form identities (14), (15), (17) and the sum behind (21), which Theorems 1-2 and
Corollaries 1-2 all use.

Every check is exact (sympy). Where the structure allows it the identity is proved for a
*symbolic* number of agents ``N`` (double sums linear in a bilinear form, see
:func:`proofs._symbolic_n.prove_double_sum_identity`, or block algebra of ``U = [u, U~]`` with
noncommutative symbols); in addition, or otherwise, it is checked exactly for every ``N``
of a stated range on concrete graphs with exact orthonormal eigenbases. The evidence of
each obligation says which was done.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import networkx as nx
import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Verdict
from gpc_verify.inputs.model import laplacian

from . import _general as GP
from ._graphs import CUBIC_EXCLUDED, L_N, exact_basis, graph_families, laplacian_exact
from ._outcomes import (
    IdentityCase,
    general_with_instances,
    identity_outcome,
    merge_outcomes,
    numeric_outcome,
    rescope_general,
)
from ._setups import make_setup, model_setups
from ._symbolic import block_vec, kron, scalar, sym_matrix, sym_symmetric
from ._symbolic_n import (
    _I,
    _K,
    B_FORM,
    N_SYM,
    _in_range,
    eq14_symbolic_N,
    nc_reduce,
    nc_symbols,
    quad_pair,
    symbolic_N_outcome,
)

THEOREM = "model"
_DELTA_METHOD = "sympy: coefficient of every b[p,q], Kronecker-delta sums evaluated exactly"

# ======================================================================================
# helpers (exposed so that tests can feed them a wrong statement)
# ======================================================================================


def state_vector(n: int, d: int, name: str = "x") -> tuple[list[sp.Matrix], sp.Matrix]:
    """Symbolic agent states ``x_1..x_N`` (each ``d x 1``) and the stacked ``x``."""
    xs = [sp.Matrix(d, 1, lambda j, _c, i=i: sp.Symbol(f"{name}{i + 1}_{j + 1}", real=True)) for i in range(n)]
    return xs, block_vec(xs)


def pair_sum_quadratic(xs: list[sp.Matrix], M: sp.Matrix, off_diagonal_only: bool = False) -> sp.Expr:
    """``sum_i sum_k (x_k - x_i)^T M (x_k - x_i)`` (optionally over ``k != i`` only)."""
    s = sp.Integer(0)
    n = len(xs)
    for i in range(n):
        for k in range(n):
            if off_diagonal_only and k == i:
                continue
            e = xs[k] - xs[i]
            s += scalar(e.T * M * e)
    return s


def eq14_cases(Ns: Iterable[int], ds: Iterable[int],
               LN_fn: Callable[[int], sp.Matrix] = L_N) -> list[IdentityCase]:
    """Instances of (14): ``(1/N) sum_i sum_k (x_k - x_i)^T Q (x_k - x_i) = x^T (2 L_N (x) Q) x``.
    ``LN_fn`` builds the matrix used for ``L_N`` (a test passes a wrong one)."""
    cases = []
    for n in Ns:
        for d in ds:
            xs, X = state_vector(n, d)
            Q = sym_symmetric("q", d)
            lhs = pair_sum_quadratic(xs, Q) / n
            rhs = scalar(X.T * kron(2 * LN_fn(n), Q) * X)
            cases.append(IdentityCase(f"N={n}, d={d}", lhs, rhs))
    return cases


# ======================================================================================
# static obligations
# ======================================================================================


@decides("M.eq3")
def check_eq3(ctx: Context) -> Outcome:
    cases = []
    per_n = 2 if ctx.profile == "ci" else 6
    for n in range(2, 6):
        for name, edges in graph_families(n, ctx.profile, rational_only=True)[:per_n]:
            for d, p in ((1, 1), (2, 1), (2, 2)):
                if ctx.profile == "ci" and (d, p) == (2, 2) and n > 3:
                    continue
                s = make_setup(exact_basis(n, tuple(edges), name), d, p)
                cases.append(IdentityCase(f"{name}, d={d}, p={p}", s.xdot_compact(), s.xdot_agents()))
    scope = ("N = 2..5, 2 graphs per N, (d,p) in {(1,1),(2,1)}, and (2,2) for N <= 3" if ctx.profile == "ci"
             else "N = 2..5, all rational-spectrum test graphs, (d,p) in {(1,1),(2,1),(2,2)}")
    inst = identity_outcome(cases, "sympy exact", scope)
    return general_with_instances(GP.eq3_general(), inst, "general proof (index calculus, symbolic N and graph, "
                                  "noncommutative A, B, K_u); exact instances as cross-checks")


@decides("M.UUt=LN")
def check_UUt(ctx: Context) -> Outcome:
    s = nc_symbols()
    u, ut, W, Wt = s["u"], s["ut"], s["W"], s["Wt"]
    U = sp.Matrix([[u, W]])
    UT = sp.Matrix([[ut], [Wt]])
    block = IdentityCase("U U^T = u u^T + U~ U~^T (symbolic N block product)", nc_reduce((U * UT)[0, 0], {}),
                         u * ut + W * Wt)
    # with U U^T = I: U~U~^T = I - u u^T, and (u u^T)_{ij} = (1/sqrt N)^2 = 1/N for every i, j
    entry = IdentityCase("(u u^T)_ij = 1/N for u = 1_N/sqrt(N), symbolic N", (1 / sp.sqrt(N_SYM)) ** 2, 1 / N_SYM)
    structural = identity_outcome([block, entry], "sympy noncommutative block algebra",
                                  "symbolic N: U U^T = I gives U~U~^T = I - u u^T = I - 11^T/N")
    cases = []
    graphs = []
    for n in range(2, 8):
        for name, edges in graph_families(n, ctx.profile):
            b = exact_basis(n, tuple(edges), name)
            graphs.append(name)
            G = b.V.T * b.V
            cases.append(IdentityCase(f"{name}: V^T V = diag(||v_k||^2) (U = V diag(||v_k||)^-1 orthonormal)",
                                      G, sp.diag(*b.nsq)))
            cases.append(IdentityCase(f"{name}: L_0 V = V diag(lambda)", b.L0 * b.V, b.V * sp.diag(*b.lams)))
            cases.append(IdentityCase(f"{name}: first column = 1_N", b.V[:, 0], sp.ones(n, 1)))
            cases.append(IdentityCase(f"{name}: U~U~^T = I - 11^T/N", b.UtUtT(), L_N(n)))
    concrete = identity_outcome(cases, "sympy exact eigenbases (Gram-Schmidt inside eigenspaces)",
                                f"{len(graphs)} graphs, N = 2..7")
    structural = rescope_general(structural, "noncommutative blocks u, U~: every N")
    return merge_outcomes({"symbolic N (structural)": structural, "concrete graphs": concrete},
                          "sympy: symbolic-N block algebra + exact eigenbases (cross-checks)",
                          corroboration=("concrete graphs",),
                          extra={"graphs": graphs, "repeated eigenvalues": "complete, star, cycle, wheel, bipartite",
                                 "excluded (cubic radicals; covered by the symbolic-N part)": sorted(CUBIC_EXCLUDED)})


@decides("M.LN")
def check_LN(ctx: Context) -> Outcome:
    i, j, k = sp.symbols("i j k", integer=True)
    lap_entry = (sp.KroneckerDelta(i, j) * sp.Sum((1 - sp.KroneckerDelta(i, k)) / N_SYM, (k, 1, N_SYM))
                 - (1 - sp.KroneckerDelta(i, j)) / N_SYM)
    lap_entry = sp.simplify(_in_range(lap_entry.doit(), i))
    target = sp.KroneckerDelta(i, j) - 1 / N_SYM
    sym = identity_outcome([IdentityCase("entry (i,j), symbolic N, 1 <= i <= N", lap_entry, target)],
                           "sympy Sum with KroneckerDelta (range conditions 1 <= i <= N resolved)", "symbolic N")
    cases = []
    for n in range(2, 8):
        edges = [(a, b) for a in range(n) for b in range(a + 1, n)]
        cases.append(IdentityCase(f"N={n}", laplacian_exact(n, edges, [sp.Rational(1, n)] * len(edges)), L_N(n)))
    conc = identity_outcome(cases, "sympy exact", "N = 2..7")
    return general_with_instances(rescope_general(sym, "entry (i, j) for symbolic N"), conc,
                                  "sympy: symbolic N; N = 2..7 as cross-checks")


@decides("M.block")
def check_block(ctx: Context) -> Outcome:
    s = nc_symbols()
    u, ut, W, Wt, M = s["u"], s["ut"], s["W"], s["Wt"], s["M"]
    U = sp.Matrix([[u, W]])
    UT = sp.Matrix([[ut], [Wt]])
    rel = {M * u: 0, ut * M: 0}  # L_w 1 = 0 and 1^T L_w = 0
    prod = (UT * M * U).applyfunc(lambda e: nc_reduce(e, rel))
    structural = identity_outcome([IdentityCase("U^T L_w U, symbolic N", prod, sp.Matrix([[0, 0], [0, Wt * M * W]]))],
                                  "sympy noncommutative block algebra", "symbolic N, relations L_w u = 0, u^T L_w = 0")
    cases = []
    for n in range(2, 6):
        for name, edges in graph_families(n, ctx.profile, rational_only=True):
            b = exact_basis(n, tuple(edges), name)
            ws = [sp.Symbol(f"w_{a + 1}{c + 1}", positive=True) for a, c in edges]
            Lw = laplacian_exact(n, edges, ws)
            cases.append(IdentityCase(f"{name}: L_w 1 = 0", Lw * sp.ones(n, 1), sp.zeros(n, 1)))
            cases.append(IdentityCase(f"{name}: 1^T L_w = 0", sp.ones(1, n) * Lw, sp.zeros(1, n)))
            Ub = b.U()
            T = Ub.T * Lw * Ub
            Ut = Ub[:, 1:]
            target = sp.diag(sp.Integer(0), Ut.T * Lw * Ut)
            cases.append(IdentityCase(f"{name}: U^T L_w U block form", T, target))
    conc = identity_outcome(cases, "sympy exact", "graphs N = 2..5 (rational spectra), symbolic weights")
    return general_with_instances(rescope_general(structural, "noncommutative blocks: every N, every L_w with "
                                                  "L_w 1 = 0 and 1^T L_w = 0"), conc,
                                  "sympy: symbolic-N block algebra; concrete graphs as cross-checks")


@decides("M.Lw-spectrum")
def check_Lw_spectrum(ctx: Context) -> Outcome:
    cases = []
    for n in range(2, 6):
        for name, edges in graph_families(n, ctx.profile):
            ws = [sp.Symbol(f"w_{a + 1}{c + 1}", positive=True) for a, c in edges]
            xs = sp.Matrix(n, 1, lambda i, _c: sp.Symbol(f"x{i + 1}", real=True))
            lhs = scalar(xs.T * laplacian_exact(n, edges, ws) * xs)
            rhs = sum((w * (xs[a] - xs[c]) ** 2 for w, (a, c) in zip(ws, edges)), sp.Integer(0))
            cases.append(IdentityCase(name, lhs, rhs))
    exact = identity_outcome(cases, "sympy exact", "test graphs N = 2..5, symbolic weights",
                             {"argument": "sum of squares with positive weights: PSD; kernel = span(1) iff connected"})
    rng = ctx.rng("M.Lw-spectrum")
    n_cases = ctx.n_cases(200, 5000)
    tol = 1e-9
    fails = []
    for _ in range(n_cases):
        n = int(rng.integers(2, 9))
        g = nx.gnp_random_graph(n, float(rng.uniform(0.2, 0.9)), seed=int(rng.integers(1 << 30)))
        if not nx.is_connected(g):
            g = nx.compose(g, nx.path_graph(n))
        edges = [tuple(sorted(e)) for e in g.edges()]
        lam = np.linalg.eigvalsh(laplacian(n, edges, rng.uniform(1.0, 10.0, size=len(edges))))
        if abs(lam[0]) > tol * max(1.0, lam[-1]) or lam[1] <= tol * max(1.0, lam[-1]):
            fails.append({"n": n, "edges": edges, "eigenvalues": lam})
    num = numeric_outcome(n_cases, fails, tol, "numpy eigvalsh, random connected graphs, w in [1, 10]", ctx.seed,
                          what="0 = lambda_1 < lambda_2")
    return merge_outcomes({"exact": exact, "numeric": num}, "sympy + numeric")


@decides("M.eq4-5")
def check_eq45(ctx: Context) -> Outcome:
    cases = []
    for name, d, s in model_setups(ctx.profile):
        Ud = kron(s.U.T, sp.eye(d))
        xt_dot = Ud * s.xdot_compact()
        xt = s.xtilde()
        zeta = s.zeta()
        Ut = s.Ut
        zdot = (kron(sp.eye(s.n - 1), s.A) - kron(Ut.T * s.Lw() * Ut, s.B * s.Ku)) * zeta
        cases.append(IdentityCase(f"{name}, d={d}: (4)", xt_dot[:d, :], s.A * xt[0]))
        cases.append(IdentityCase(f"{name}, d={d}: (5)", xt_dot[d:, :], zdot))
    inst = identity_outcome(cases, "sympy exact",
                            ("graphs N = 2..4 with rational spectra (3 per N), d = 1; d = 2 on one graph for N = 2, 3"
                             if ctx.profile == "ci" else "all rational-spectrum test graphs N = 2..4, d = 1..2")
                            + ", p = 1")
    return general_with_instances(GP.eq45_general(), inst, "general proof (Kronecker algebra); exact instances as "
                                  "cross-checks")


@decides("M.eq6-9")
def check_eq69(ctx: Context) -> Outcome:
    cases = []
    for n in range(2, 6):
        for name, edges in graph_families(n, ctx.profile, rational_only=True)[:3]:
            b = exact_basis(n, tuple(edges), name)
            U = b.U()
            for d in (1, 2):
                xs, X = state_vector(n, d)
                Xt = kron(U.T, sp.eye(d)) * X
                xt = [Xt[j * d:(j + 1) * d, :] for j in range(n)]
                zeta = Xt[d:, :]
                e = [sp.eye(n)[:, j] for j in range(n)]
                x_cbar = sum((kron(U * e[j], xt[j]) for j in range(1, n)), sp.zeros(n * d, 1))
                x_c = kron(U * e[0], xt[0])
                sum_e = sum((kron(e[j], xt[j]) for j in range(1, n)), sp.zeros(n * d, 1))
                cases += [
                    IdentityCase(f"{name}, d={d}: sum_(i>=2) e_i (x) x~_i = [0; zeta]", sum_e,
                                 block_vec([sp.zeros(d, 1), zeta])),
                    IdentityCase(f"{name}, d={d}: (7) U e_1 (x) x~_1 = 1/sqrt(N) 1 (x) x~_1", x_c,
                                 kron(sp.ones(n, 1) / sp.sqrt(n), xt[0])),
                    IdentityCase(f"{name}, d={d}: (8)", x_cbar, kron(U, sp.eye(d)) * block_vec([sp.zeros(d, 1), zeta])),
                    IdentityCase(f"{name}, d={d}: (9)", x_c,
                                 kron(U, sp.eye(d)) * block_vec([xt[0], sp.zeros((n - 1) * d, 1)])),
                    IdentityCase(f"{name}, d={d}: x = x_c + x_cbar", x_c + x_cbar, X),
                ]
    inst = identity_outcome(cases, "sympy exact", "graphs N = 2..5 (3 per N, rational spectra), d = 1..2")
    return general_with_instances(GP.eq69_general(), inst, "general proof (Kronecker algebra); exact instances as "
                                  "cross-checks")


@decides("M.xc-orth")
def check_xc_orth(ctx: Context) -> Outcome:
    i, k = _I, _K
    b = B_FORM
    sym = symbolic_N_outcome(
        [((sp.KroneckerDelta(i, k) - 1 / N_SYM) * b[i, k], [(i, 1, N_SYM), (k, 1, N_SYM)])],
        [(quad_pair(i, k) / (2 * N_SYM), [(i, 1, N_SYM), (k, 1, N_SYM)])],
        _DELTA_METHOD, "symbolic N: x^T(L_N (x) I)x = (1/2N) sum ||x_i - x_k||^2, b_ik = x_i^T x_k")
    cases = []
    for n in range(2, 6):
        for name, edges in graph_families(n, ctx.profile, rational_only=True)[:2]:
            U = exact_basis(n, tuple(edges), name).U()
            for d in (1, 2):
                xs, X = state_vector(n, d)
                Xt = kron(U.T, sp.eye(d)) * X
                zeta = Xt[d:, :]
                x_c = kron(U[:, 0], Xt[:d, :])
                x_cbar = X - x_c
                cases.append(IdentityCase(f"{name}, d={d}: x_c^T x_cbar = 0", scalar(x_c.T * x_cbar), 0))
                cases.append(IdentityCase(f"{name}, d={d}: ||x_cbar||^2 = ||zeta||^2", scalar(x_cbar.T * x_cbar),
                                          scalar(zeta.T * zeta)))
                cases.append(IdentityCase(f"{name}, d={d}: ||zeta||^2 = (1/2N) sum ||x_i-x_k||^2",
                                          scalar(zeta.T * zeta),
                                          pair_sum_quadratic(xs, sp.eye(d)) / (2 * n)))
    conc = identity_outcome(cases, "sympy exact", "graphs N = 2..5, d = 1..2")
    general = merge_outcomes({"symbolic N": sym, "orthogonality and norms": GP.xc_orth_general()}, "general proofs")
    return general_with_instances(general, conc, "general proof (index calculus + Kronecker algebra); exact "
                                  "instances as cross-checks")


@decides("M.xc-indep")
def check_xc_indep(ctx: Context) -> Outcome:
    n, d = 3, 1
    b = exact_basis(n, tuple([(0, 1), (1, 2)]), "path P_3")
    U = b.U()
    X = sp.Matrix([2, 2, 2])  # consensual state x_i = 2
    Xt = kron(U.T, sp.eye(d)) * X
    x_c = kron(U[:, 0], Xt[:d, :])
    x_cbar = X - x_c
    rank = sp.Matrix.hstack(x_c, x_cbar).rank()
    verdict = Verdict.PROVED if rank == 2 else Verdict.REFUTED
    ev = Evidence(method="exact instance (sympy rank)", cases=1, failures=int(rank < 2), tolerance=0.0,
                  counterexample=None if rank == 2 else {
                      "graph": "path P_3", "x": [2, 2, 2], "x_c": [str(v) for v in x_c],
                      "x_cbar": [str(v) for v in x_cbar],
                      "rank[x_c, x_cbar]": int(rank)},
                  details={"what holds": "x_c^T x_cbar = 0 (M.xc-orth)"})
    return Outcome(verdict, ev, f"rank[x_c, x_cbar] = {rank} for the consensual state x = (2,2,2)")


@decides("M.eq14")
def check_eq14(ctx: Context) -> Outcome:
    sym = eq14_symbolic_N()
    n3 = range(2, 6) if ctx.profile == "ci" else range(2, 8)
    cases = eq14_cases(range(2, 8), (1, 2)) + eq14_cases(n3, (3,))
    conc = identity_outcome(cases, "sympy exact (polynomial expansion)",
                            f"N = 2..7 with d = 1..2, and d = 3 for N = {n3.start}..{n3.stop - 1}")
    return general_with_instances(sym, conc, "sympy: symbolic N and d; exact instances as cross-checks")


def eq15_cases(profile: str, ds: tuple[int, ...] = (1, 2), Q_name: str = "q",
               max_n_high_d: int = 7) -> list[IdentityCase]:
    """Instances of (15)/(17): ``x^T (L_N (x) Q) x = sum_{i>=2} x~_i^T Q x~_i`` with exact bases
    (``x~_i = ((v_i/||v_i||)^T (x) I) x``, the square roots cancelling exactly); ``d > 1`` only
    for ``N <= max_n_high_d``."""
    cases = []
    for n in range(2, 8):
        for name, edges in graph_families(n, profile):
            b = exact_basis(n, tuple(edges), name)
            for d in ds:
                if d > 1 and n > max_n_high_d:
                    continue
                xs, X = state_vector(n, d)
                Q = sym_symmetric(Q_name, d)
                lhs = scalar(X.T * kron(L_N(n), Q) * X)
                rhs = b.zeta_form(X, d, Q)
                cases.append(IdentityCase(f"{name}, d={d}", lhs, rhs))
    return cases


@decides("M.eq15")
def check_eq15(ctx: Context) -> Outcome:
    s = nc_symbols()
    u, ut, W, Wt = s["u"], s["ut"], s["W"], s["Wt"]
    rel = {ut * u: 1, Wt * u: 0, ut * W: 0, Wt * W: 1}  # U^T U = I
    UT = sp.Matrix([[ut], [Wt]])
    U = sp.Matrix([[u, W]])
    LNnc = 1 - u * ut  # L_N = I - u u^T (M.UUt=LN)
    M = (UT * LNnc * U).applyfunc(lambda e: nc_reduce(e, rel))
    structural = identity_outcome([IdentityCase("U^T L_N U = diag(0, I), symbolic N", M, sp.Matrix([[0, 0], [0, 1]]))],
                                  "sympy noncommutative block algebra", "symbolic N")
    if ctx.profile == "ci":
        cases, scope = eq15_cases("ci", (1, 2), max_n_high_d=4), "test graphs N = 2..7 with d = 1; d = 2 for N <= 4"
    else:
        cases, scope = eq15_cases("thorough", (1, 2, 3)), "all test graphs N = 2..7, d = 1..3"
    conc = identity_outcome(cases, "sympy exact", scope + " (exact eigenbases)")
    quad_form = GP.quad_zeta_general("(15)", "Q", "x^T (L_N (x) Q) x = zeta^T (I (x) Q) zeta")
    general = merge_outcomes({"symbolic N (structural)": rescope_general(structural, "noncommutative blocks: every N"),
                              "quadratic form": quad_form}, "general proofs")
    return general_with_instances(general, conc, "general proof (block and Kronecker algebra); exact instances as "
                                  "cross-checks")


@decides("M.eq17")
def check_eq17(ctx: Context) -> Outcome:
    cases = []
    per_n = 1 if ctx.profile == "ci" else 6
    for n in range(2, 8):
        for name, edges in graph_families(n, ctx.profile, rational_only=True)[:per_n]:
            U = exact_basis(n, tuple(edges), name).U()
            for d in (1, 2):
                if ctx.profile == "ci" and d == 2 and n > 5:
                    continue
                xs, X = state_vector(n, d)
                R = sym_symmetric("r", d)
                sel = sp.Matrix.hstack(sp.zeros((n - 1) * d, d), sp.eye((n - 1) * d))
                zeta = sel * kron(U.T, sp.eye(d)) * X
                lhs = scalar(zeta.T * kron(sp.eye(n - 1), R) * zeta)
                rhs = scalar(X.T * kron(sp.eye(n) - sp.ones(n, n) / n, R) * X)
                cases.append(IdentityCase(f"{name}, d={d}", lhs, rhs))
    scope = ("one rational-spectrum graph per N = 2..7, d = 1; d = 2 for N <= 5" if ctx.profile == "ci"
             else "all rational-spectrum test graphs N = 2..7, d = 1..2")
    conc = identity_outcome(cases, "sympy exact", scope)
    general = GP.quad_zeta_general("(17)", "R", "zeta^T (I (x) R) zeta = x^T (L_N (x) R) x")
    method = "general proof (Kronecker algebra); exact instances as cross-checks"
    if ctx.profile == "ci":
        return general_with_instances(general, conc, method)
    more = identity_outcome(eq15_cases(ctx.profile, (1, 2), "r"), "sympy exact",
                            "all test graphs N = 2..7 via sum_{i>=2} x~_i^T R x~_i")
    return general_with_instances(general, merge_outcomes({"direct zeta": conc, "all graphs": more}, "sympy"), method)


def eq21_sum_cases(Ns: Iterable[int], ds: Iterable[int]) -> list[IdentityCase]:
    """Instances of the sum identity behind (21) with a general (non-symmetric) ``K_w``."""
    cases = []
    for n in Ns:
        for d in ds:
            xs, X = state_vector(n, d)
            Kw = sym_matrix("kw", d, d)
            lhs = pair_sum_quadratic(xs, Kw, off_diagonal_only=True)
            rhs = 2 * n * scalar(X.T * kron(L_N(n), Kw) * X)
            cases.append(IdentityCase(f"N={n}, d={d}", lhs, rhs))
    return cases


@decides("M.eq21-sum")
def check_eq21_sum(ctx: Context) -> Outcome:
    i, k = _I, _K
    lhs = [((1 - sp.KroneckerDelta(i, k)) * quad_pair(i, k), [(i, 1, N_SYM), (k, 1, N_SYM)])]
    rhs = [(2 * N_SYM * (sp.KroneckerDelta(i, k) - 1 / N_SYM) * B_FORM[i, k], [(i, 1, N_SYM), (k, 1, N_SYM)])]
    sym = symbolic_N_outcome(lhs, rhs, _DELTA_METHOD, "symbolic N and d, b_ik = x_i^T K_w x_k")
    conc = identity_outcome(eq21_sum_cases(range(2, 8), (1, 2)), "sympy exact", "N = 2..7, d = 1..2")
    return general_with_instances(sym, conc, "sympy: symbolic N and d; exact instances as cross-checks")
