"""Test graphs and exact orthonormal eigenbases of their Laplacians (Section III).

* edge lists of the graph families (complete, star, path, cycle, wheel, bipartite) and the
  profile-dependent selection :func:`graph_families`;
* exact 0-1 and weighted Laplacians ``L_{sigma,0}``, ``L_{sigma,w}`` (Section II.A) and
  ``L_N = I_N - 1 1^T / N``;
* exact eigenbases ``U = [1/sqrt(N), U~]`` (:class:`ExactBasis`, :func:`exact_basis`);
* the small graph specs shared by Theorems 1 and 2 (:data:`P3`, :data:`K3`, :data:`S4`);
* seeded random connected graphs for the numeric checks (:func:`random_connected_graph`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import networkx as nx
import numpy as np
import sympy as sp

from gpc_verify.inputs.model import stamp_laplacian

from ._symbolic import kron, scalar

Edge = tuple[int, int]


def edges_complete(n: int) -> list[Edge]:
    return [(i, k) for i in range(n) for k in range(i + 1, n)]


def edges_star(n: int) -> list[Edge]:
    return [(0, i) for i in range(1, n)]


def edges_path(n: int) -> list[Edge]:
    return [(i, i + 1) for i in range(n - 1)]


def edges_cycle(n: int) -> list[Edge]:
    return sorted({tuple(sorted((i, (i + 1) % n))) for i in range(n)})  # type: ignore[misc]


def edges_wheel(n: int) -> list[Edge]:
    rim = {(min(1 + i, 1 + (i + 1) % (n - 1)), max(1 + i, 1 + (i + 1) % (n - 1))) for i in range(n - 1)}
    return sorted(set(edges_star(n)) | rim)


def edges_bipartite(n: int) -> list[Edge]:
    a = n // 2
    return [(i, k) for i in range(a) for k in range(a, n)]


# graphs whose spectra need cubic (casus irreducibilis) radicals: no exact basis here
CUBIC_EXCLUDED = {"cycle C_7", "path P_7"}
# graphs with irrational spectra (quadratic surds): exact, but slower; ci keeps two of them
IRRATIONAL_CI = {"path P_4", "cycle C_5"}


def graph_families(n: int, profile: str = "ci", rational_only: bool = False) -> list[tuple[str, list[Edge]]]:
    """Connected test graphs on ``n`` nodes: complete, star, path, cycle, wheel, complete
    bipartite (several have repeated Laplacian eigenvalues). Graphs needing cubic radicals
    (``C_7``, ``P_7``) are excluded; in the ``ci`` profile the slower quadratic-surd spectra
    are limited to ``P_4`` and ``C_5``. ``rational_only`` keeps the graphs with rational
    Laplacian spectra (cheap normalized bases)."""
    fams: list[tuple[str, list[Edge]]] = [(f"complete K_{n}", edges_complete(n))]
    if n >= 3:
        fams.append((f"star S_{n}", edges_star(n)))
    if n >= 4:
        fams.append((f"path P_{n}", edges_path(n)))
        fams.append((f"cycle C_{n}", edges_cycle(n)))
        fams.append((f"wheel W_{n}", edges_wheel(n)))
        fams.append((f"complete bipartite K_{{{n // 2},{n - n // 2}}}", edges_bipartite(n)))
    elif n == 3:
        fams.append(("path P_3", edges_path(3)))
    out = []
    seen: set[tuple[Edge, ...]] = set()
    for name, e in fams:
        key = tuple(sorted(e))
        if key in seen or name in CUBIC_EXCLUDED:
            continue
        seen.add(key)
        out.append((name, e))
    if rational_only:
        out = [(nm, e) for nm, e in out if exact_basis(n, tuple(e), nm).rational_spectrum]
    elif profile == "ci":
        out = [(nm, e) for nm, e in out
               if nm in IRRATIONAL_CI or exact_basis(n, tuple(e), nm).rational_spectrum]
    return out


def laplacian_exact(n: int, edges: Sequence[Edge], weights: Sequence[sp.Expr] | None = None) -> sp.Matrix:
    """The 0-1 Laplacian ``L_{sigma,0}`` (or weighted ``L_{sigma,w}``) of Section II.A, exact."""
    ws = [sp.Integer(1)] * len(edges) if weights is None else list(weights)
    L: sp.Matrix = stamp_laplacian(sp.zeros(n, n), edges, ws)
    return L


def L_N(n: int) -> sp.Matrix:
    """``L_N = I_N - (1/N) 1 1^T`` (the paper's Laplacian of the complete graph with weights 1/N)."""
    return sp.eye(n) - sp.ones(n, n) / n


def _clean(z: sp.Expr) -> sp.Expr:
    return sp.expand(sp.radsimp(z))


@dataclass(frozen=True)
class ExactBasis:
    """An exact orthonormal eigenbasis ``U = [1/sqrt(N), U~]`` of a 0-1 Laplacian ``L_0``.

    Stored as ``U = V diag(nsq)^{-1/2}``: the columns ``v_k`` of ``V`` are exactly orthogonal
    eigenvectors (Gram-Schmidt inside each eigenspace, without normalization), ``v_1 = 1``,
    ``nsq[k] = v_k^T v_k``. Products of ``U`` with itself are then computed exactly in the
    field of the eigenvalues, without nested radicals.
    """

    name: str
    n: int
    edges: tuple[Edge, ...]
    L0: sp.Matrix
    V: sp.Matrix
    nsq: tuple[sp.Expr, ...]
    lams: tuple[sp.Expr, ...]
    rational_spectrum: bool

    def U(self) -> sp.Matrix:
        """The normalized orthonormal matrix ``U`` (cheap only for rational spectra)."""
        cols = [self.V[:, k] / sp.sqrt(self.nsq[k]) for k in range(self.n)]
        return sp.Matrix.hstack(*cols).applyfunc(_clean)

    def Ut(self) -> sp.Matrix:
        """``U~`` (columns 2..N of ``U``)."""
        return self.U()[:, 1:]

    def UtUtT(self) -> sp.Matrix:
        """``U~ U~^T = sum_{k>=2} v_k v_k^T / nsq_k``, exactly."""
        P = sp.zeros(self.n, self.n)
        for k in range(1, self.n):
            P += self.V[:, k] * self.V[:, k].T / self.nsq[k]
        return P.applyfunc(_clean)

    def zeta_form(self, X: sp.Matrix, d: int, M: sp.Matrix) -> sp.Expr:
        """``zeta^T (I_{N-1} (x) M) zeta = sum_{j>=2} x~_j^T M x~_j`` for the stacked state ``X``
        (``N d`` entries), exactly: ``sum_{j>=2} y_j^T M y_j / nsq_j`` with ``y_j = (v_j^T (x) I_d) X``."""
        out = sp.Integer(0)
        for j in range(1, self.n):
            y = kron(self.V[:, j].T, sp.eye(d)) * X
            out += scalar(y.T * M * y) / self.nsq[j]
        return out


_BASIS_CACHE: dict[tuple[int, tuple[Edge, ...]], ExactBasis] = {}


def exact_basis(n: int, edges: tuple[Edge, ...], name: str = "") -> ExactBasis:
    """Exact orthonormal eigenbasis ``U = [1_N/sqrt(N), U~]`` of the 0-1 Laplacian (Section III).

    Parameters
    ----------
    n : int
        Number of agents ``N``.
    edges : tuple of (i, k)
        0-based undirected edges of a connected graph.
    name : str
        Label used in evidence.

    Returns
    -------
    ExactBasis
        Cached per process. Eigenspaces of repeated eigenvalues are orthogonalized exactly
        (Gram-Schmidt without normalization); raises ``ValueError`` if the graph is not
        connected (the zero eigenvalue must be simple, Section II.A).
    """
    key = (n, tuple(sorted(edges)))
    if key in _BASIS_CACHE:
        return _BASIS_CACHE[key]
    L = laplacian_exact(n, edges)
    cols = [sp.ones(n, 1)]
    nsq: list[sp.Expr] = [sp.Integer(n)]
    lams: list[sp.Expr] = [sp.Integer(0)]
    for lam, mult, vecs in sorted(L.eigenvects(), key=lambda t: float(t[0])):
        if lam == 0:
            if mult != 1:
                raise ValueError(f"graph {name or edges} is not connected")
            continue
        lam = _clean(lam)
        done: list[tuple[sp.Matrix, sp.Expr]] = []
        for v in vecs:
            v = sp.Matrix(v).applyfunc(_clean)
            for w, ws in done:
                c = sp.radsimp((w.T * v)[0] / ws)
                v = (v - c * w).applyfunc(_clean)
            done.append((v, _clean((v.T * v)[0])))
        for v, vs in done:
            cols.append(v)
            nsq.append(vs)
            lams.append(lam)
    rational = all(l.is_Rational for l in lams)
    B = ExactBasis(name or f"graph{key[1]}", n, key[1], L, sp.Matrix.hstack(*cols), tuple(nsq), tuple(lams), rational)
    _BASIS_CACHE[key] = B
    return B


# small graph specs ``(name, N, edges)`` shared by Theorems 1 and 2
P3 = ("path P_3", 3, tuple(edges_path(3)))
K3 = ("complete K_3", 3, tuple(edges_complete(3)))
S4 = ("star S_4", 4, tuple(edges_star(4)))


def spec_basis(spec: tuple[str, int, tuple]) -> ExactBasis:
    """Exact basis of a ``(name, n, edges)`` graph spec."""
    name, n, edges = spec
    return exact_basis(n, edges, name)


def random_connected_graph(rng: np.random.Generator, n: int, p: float) -> nx.Graph:
    """A G(n, p) graph conditioned on connectivity: redrawn (seeded from ``rng``) until connected."""
    g = nx.gnp_random_graph(n, p, seed=int(rng.integers(1 << 30)))
    while not nx.is_connected(g):
        g = nx.gnp_random_graph(n, p, seed=int(rng.integers(1 << 30)))
    return g


def random_network(rng: np.random.Generator) -> tuple[int, int, int, list[Edge]]:
    """Sizes and graph of a random numeric instance of the closed loop (3): ``N`` in 2..6 agents,
    state dimension ``d`` in 1..3, input dimension ``p`` in 1..d, and the edges ``(i, k)``,
    ``i < k``, of a connected ``G(N, 1/2)`` (drawn in this order from ``rng``)."""
    n = int(rng.integers(2, 7))
    d = int(rng.integers(1, 4))
    p = int(rng.integers(1, d + 1))
    edges: list[Edge] = [(min(e), max(e)) for e in random_connected_graph(rng, n, 0.5).edges()]
    return n, d, p, edges
