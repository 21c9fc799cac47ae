"""The symbolic multiagent model on one switching interval.

:class:`AdaptiveSetup` is the closed loop (3) of the agents (1) (or (22) with the Lipschitz
term) under the adaptive protocol (2) on a graph ``G_sigma``, with symbolic states, weights
and gains, and the Lyapunov function (10). It serves (11)-(13), the V-expression after (13),
(23)-(26) and the suite's alternative argument ``T1.repair`` / ``T2.repair``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import sympy as sp

from ._graphs import Edge, ExactBasis, exact_basis, graph_families, laplacian_exact
from ._symbolic import block_vec, kron, scalar, sym_matrix, sym_symmetric


@dataclass
class AdaptiveSetup:
    """The multiagent system (1) (or (22) with ``nonlinear=True``) under protocol (2) on one
    graph ``G_sigma`` (a switching interval), with symbolic states, weights and gains.

    ``w[(i, k)]`` (``i < k``) is the weight of the pair, practical if ``(i, k)`` is an edge,
    virtual otherwise (Section II.B); ``w_ik = w_ki``. ``gam[(i, k)]`` is the bound ``gamma_ik``.
    """

    basis: ExactBasis
    d: int
    p: int
    x: list[sp.Matrix]
    w: dict[Edge, sp.Symbol]
    gam: dict[Edge, sp.Symbol]
    gamma: sp.Symbol
    A: sp.Matrix
    B: sp.Matrix
    R: sp.Matrix
    Ku: sp.Matrix
    Kw: sp.Matrix
    f: list[sp.Matrix] | None = None
    _U: sp.Matrix | None = field(default=None, repr=False)

    @property
    def n(self) -> int:
        return self.basis.n

    @property
    def edges(self) -> tuple[Edge, ...]:
        return self.basis.edges

    @property
    def X(self) -> sp.Matrix:
        return block_vec(self.x)

    @property
    def U(self) -> sp.Matrix:
        if self._U is None:
            self._U = self.basis.U()
        return self._U

    @property
    def Ut(self) -> sp.Matrix:
        return self.U[:, 1:]

    def pair(self, i: int, k: int) -> Edge:
        return (min(i, k), max(i, k))

    def neighbors(self, i: int) -> list[int]:
        return [k for k in range(self.n) if k != i and self.pair(i, k) in self.edges]

    def l(self, i: int, k: int) -> int:
        """Entry ``l_{sigma,ik}`` of the 0-1 Laplacian (``-1`` for neighbours)."""
        return -1 if self.pair(i, k) in self.edges else 0

    def Lw(self) -> sp.Matrix:
        return laplacian_exact(self.n, self.edges, [self.w[e] for e in self.edges])

    def L0(self) -> sp.Matrix:
        return self.basis.L0

    def F(self) -> sp.Matrix:
        assert self.f is not None
        return block_vec(self.f)

    def u_input(self, i: int) -> sp.Matrix:
        """Protocol (2): ``u_i = K_u sum_{k in N_i} w_ik (x_k - x_i)``."""
        s = sp.zeros(self.d, 1)
        for k in self.neighbors(i):
            s += self.w[self.pair(i, k)] * (self.x[k] - self.x[i])
        return self.Ku * s

    def xdot_agents(self) -> sp.Matrix:
        """Agent by agent: (1) ``A x_i + B u_i`` (plus ``f(x_i)`` for (22))."""
        blocks = []
        for i in range(self.n):
            v = self.A * self.x[i] + self.B * self.u_input(i)
            if self.f is not None:
                v += self.f[i]
            blocks.append(v)
        return block_vec(blocks)

    def xdot_compact(self) -> sp.Matrix:
        """(3): ``(I_N (x) A - L_w (x) B K_u) x`` (plus ``F(x)`` for (22))."""
        M = kron(sp.eye(self.n), self.A) - kron(self.Lw(), self.B * self.Ku)
        v = M * self.X
        if self.f is not None:
            v += self.F()
        return v

    def wdot(self, i: int, k: int) -> sp.Expr:
        """(2): ``w_ik' = (x_k - x_i)^T K_w (x_k - x_i)`` (practical and virtual pairs)."""
        e = self.x[k] - self.x[i]
        return scalar(e.T * self.Kw * e)

    def xtilde(self) -> list[sp.Matrix]:
        """``x~_i = ((U e_i)^T (x) I_d) x``, i = 1..N."""
        Xt = kron(self.U.T, sp.eye(self.d)) * self.X
        return [Xt[j * self.d:(j + 1) * self.d, :] for j in range(self.n)]

    def zeta(self) -> sp.Matrix:
        """``zeta = [x~_2; ...; x~_N] = (U~^T (x) I_d) x``."""
        return kron(self.Ut.T, sp.eye(self.d)) * self.X

    def V_terms(self) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        """The three terms of the Lyapunov function (10)."""
        z = self.zeta()
        t1 = scalar(z.T * kron(sp.eye(self.n - 1), self.R) * z)
        t2 = sp.Integer(0)
        t3 = sp.Integer(0)
        for i in range(self.n):
            for k in self.neighbors(i):
                t2 += (self.w[self.pair(i, k)] + self.l(i, k)) ** 2 / 2
            for k in range(self.n):
                if k != i:
                    t3 += self.gam[self.pair(i, k)] - self.w[self.pair(i, k)]
        return t1, t2, self.gamma / self.n * t3

    def V(self) -> sp.Expr:
        return sum(self.V_terms(), sp.Integer(0))

    def state_symbols(self) -> list[sp.Symbol]:
        return [s for xi in self.x for s in xi]

    def Vdot_chain(self, expr: sp.Expr | None = None) -> sp.Expr:
        """Time derivative by the chain rule along (3) and (2) (``gamma_ik`` constant, ``f(x_i)``
        treated as the given values of the vector field; the graph is fixed on the interval)."""
        expr = self.V() if expr is None else expr
        xs = self.state_symbols()
        xd = self.xdot_compact()
        out = sp.Integer(0)
        for s, v in zip(xs, xd):
            out += sp.diff(expr, s) * v
        for (i, k), ws in self.w.items():
            out += sp.diff(expr, ws) * self.wdot(i, k)
        return out


def make_setup(basis: ExactBasis, d: int, p: int = 1, gains: str = "general",
               nonlinear: bool = False, matrix_name: str = "R") -> AdaptiveSetup:
    """Build the symbolic closed loop (3) (or (22)) with protocol (2) and the function (10).

    Parameters
    ----------
    basis : ExactBasis
        The graph ``G_sigma`` of the switching interval and its exact eigenbasis.
    d, p : int
        State and input dimensions.
    gains : {"general", "theorem"}
        ``"general"``: independent symbolic ``K_u``, ``K_w`` (as in (11)-(12));
        ``"theorem"``: ``K_u = B^T R``, ``K_w = R B B^T R`` (Theorems 1 and 2).
    nonlinear : bool
        Add symbolic values ``f(x_i)`` of the Lipschitz term of (22).
    matrix_name : str
        Name of the Riccati matrix (``"R"`` for Theorem 1, ``"P"`` for Theorem 2).

    Returns
    -------
    AdaptiveSetup
    """
    n = basis.n
    x = [sp.Matrix(d, 1, lambda j, _c, i=i: sp.Symbol(f"x{i + 1}_{j + 1}", real=True)) for i in range(n)]
    pairs = [(i, k) for i in range(n) for k in range(i + 1, n)]
    w = {pr: sp.Symbol(f"w_{pr[0] + 1}{pr[1] + 1}", positive=True) for pr in pairs}
    gam = {pr: sp.Symbol(f"gamma_{pr[0] + 1}{pr[1] + 1}", positive=True) for pr in pairs}
    A = sym_matrix("a", d, d)
    B = sym_matrix("b", d, p)
    R = sym_symmetric(matrix_name.lower(), d)
    if gains == "theorem":
        Ku = B.T * R
        Kw = R * B * B.T * R
    else:
        Ku = sym_matrix("ku", p, d)
        Kw = sym_matrix("kw", d, d)
    f = None
    if nonlinear:
        f = [sp.Matrix(d, 1, lambda j, _c, i=i: sp.Symbol(f"f{i + 1}_{j + 1}", real=True)) for i in range(n)]
    return AdaptiveSetup(basis, d, p, x, w, gam, sp.Symbol("gamma", positive=True), A, B, R, Ku, Kw, f)


def model_setups(profile: str, nonlinear: bool = False) -> Iterator[tuple[str, int, AdaptiveSetup]]:
    """The instances ``(graph name, d, setup)`` of the transformations (3)-(5) and (23)-(24):
    ``N = 2..4`` on the test graphs with rational Laplacian spectra, ``d = 1, 2``, ``p = 1``,
    symbolic gains. The ``ci`` profile keeps the first three graphs of each ``N`` with ``d = 1``
    and the first graph of ``N = 2, 3`` with ``d = 2``."""
    for n in range(2, 5):
        for gi, (name, edges) in enumerate(graph_families(n, profile, rational_only=True)):
            for d in (1, 2):
                if profile == "ci" and (gi > 2 or (d == 2 and (gi > 0 or n > 3))):
                    continue
                yield name, d, make_setup(exact_basis(n, tuple(edges), name), d, 1, nonlinear=nonlinear)
