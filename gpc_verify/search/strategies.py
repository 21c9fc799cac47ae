"""Hypothesis strategies for the agents, costs and numbers of the paper.

Every strategy here generates an object of the family studied by Xi et al.: stabilizable pairs
``(A, B)`` (the hypothesis under which the Riccati equation of Theorem 1 has a solution ``R > 0``,
text after Theorem 1), cost matrices ``Q = Q^T > 0`` (protocol (2)), translation factors ``gamma``
and gain factors ``epsilon`` (Theorem 1, Corollary 1), initial states, and Lipschitz
nonlinearities ``f`` with a known constant ``mu`` (eq. (22), Theorem 2). The graphs, dwell times and
switching signals (Section II.A) are drawn by :mod:`gpc_verify.search.graph_strategies`.

Design rules
------------
* **Shrinking gives readable counterexamples.** Numbers are drawn with
  :func:`hypothesis.strategies.sampled_from` from grids ordered simplest first
  (``0, 1, -1, 0.5, -0.5, 2, ...``), dimensions from small integer ranges, and similarity
  transforms from unit-triangular matrices whose entries shrink to 0 (so the transform shrinks
  to the identity). A shrunk counterexample therefore has a small state dimension and 0/1-ish
  entries.
* **Construct, then check.** Each kind of ``(A, B)`` is built so that it is of its kind
  (e.g. block-triangular form with a Hurwitz uncontrollable block, then a similarity), and
  the result is asserted with :func:`gpc_verify.inputs.model.is_stabilizable`; the rare numeric
  corner case that fails the assertion is rejected with :func:`hypothesis.assume`, never
  passed on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from gpc_verify.inputs.model import Agent, Nonlinearity, PairDims, is_stabilizable

__all__ = [
    "SYSTEM_KINDS", "LIPSCHITZ_FUNCTIONS", "SystemSample", "grid_values",
    "controllability_matrix", "controllability_rank", "systems", "stabilizable_pairs",
    "smallest_shift", "spd_matrices", "gammas", "epsilons", "initial_states",
    "lipschitz_nonlinearities", "lipschitz_agents",
]

# --------------------------------------------------------------------------------------
# number grids (simplest first, so that shrinking moves towards 0 / 1 / small halves)
# --------------------------------------------------------------------------------------

_SIGNED_GRID: tuple[float, ...] = (
    0.0, 1.0, -1.0, 0.5, -0.5, 2.0, -2.0, 1.5, -1.5, 3.0, -3.0, 2.5, -2.5, 4.0, -4.0, 5.0, -5.0,
)
_POSITIVE_GRID: tuple[float, ...] = (1.0, 0.5, 2.0, 1.5, 3.0, 2.5, 4.0, 5.0)
_NEGATIVE_GRID: tuple[float, ...] = (-1.0, -0.5, -2.0, -1.5, -3.0, -2.5, -4.0)
_GAMMA_GRID: tuple[float, ...] = (1.0, 0.5, 2.0, 5.0, 0.2, 10.0, 0.1, 20.0, 50.0)
_EPSILON_GRID: tuple[float, ...] = (1.0, 2.0, 5.0, 0.5, 10.0, 20.0, 0.2, 50.0)
_SCALE_GRID: tuple[float, ...] = (1.0, 0.5, 2.0, 0.1, 0.05, 5.0, 10.0, 0.01)
_COEF_GRID: tuple[float, ...] = (1.0, 0.5, -1.0, -0.5, 0.25, -0.25, 2.0, -2.0, 0.1, -0.1)
_INNER_GRID: tuple[float, ...] = (1.0, 2.0, 0.5, -1.0, 3.0)


def grid_values(bound: float = 5.0, *, nonzero: bool = False, positive: bool = False,
                negative: bool = False) -> st.SearchStrategy[float]:
    """Numbers from a small half-integer grid ordered simplest first.

    Parameters
    ----------
    bound : float
        Largest absolute value allowed (the grid goes up to 5).
    nonzero, positive, negative : bool
        Restrict to nonzero, positive or negative grid values.

    Returns
    -------
    SearchStrategy[float]
        Shrinks towards ``0`` (or ``1`` / ``-1`` when zero is excluded).
    """
    if positive:
        grid = _POSITIVE_GRID
    elif negative:
        grid = _NEGATIVE_GRID
    else:
        grid = _SIGNED_GRID[1:] if nonzero else _SIGNED_GRID
    vals = tuple(v for v in grid if abs(v) <= bound)
    if not vals:
        raise ValueError(f"no grid value with |v| <= {bound}")
    return st.sampled_from(vals)


def _grid_matrix(draw: st.DrawFn, rows: int, cols: int, bound: float) -> np.ndarray:
    vals = draw(st.lists(grid_values(bound), min_size=rows * cols, max_size=rows * cols))
    return np.array(vals, dtype=float).reshape(rows, cols)


# --------------------------------------------------------------------------------------
# (A, B): stabilizable pairs of every kind
# --------------------------------------------------------------------------------------

SYSTEM_KINDS: tuple[str, ...] = (
    "controllable", "uncontrollable_stable", "unstable", "marginal", "multi_input", "badly_scaled",
)


@dataclass(frozen=True)
class SystemSample(PairDims):
    """A generated agent pair ``(A, B)`` of eq. (1) with its kind.

    Attributes
    ----------
    A, B : ndarray
        ``d x d`` and ``d x p``.
    kind : str
        One of :data:`SYSTEM_KINDS`.
    info : dict
        Construction facts a test can check independently, e.g. ``marginal_eig`` (the
        eigenvalue placed on the imaginary axis), ``uncontrollable_dim``, ``exponents``.
    """

    A: np.ndarray
    B: np.ndarray
    kind: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def pair(self) -> tuple[np.ndarray, np.ndarray]:
        return self.A, self.B


def controllability_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``[B, AB, ..., A^{d-1} B]``."""
    d = A.shape[0]
    blocks = [B]
    for _ in range(d - 1):
        blocks.append(A @ blocks[-1])
    return np.hstack(blocks)


def controllability_rank(A: np.ndarray, B: np.ndarray, rtol: float = 1e-9) -> int:
    """Numerical rank of the controllability matrix (singular values above ``rtol * s_max``).

    Rows are scaled to unit norm first, so a diagonal similarity (bad scaling) does not
    change the answer.
    """
    C = controllability_matrix(A, B)
    nrm = np.linalg.norm(C, axis=1)
    nrm[nrm == 0] = 1.0
    sv = np.linalg.svd(C / nrm[:, None], compute_uv=False)
    if sv.size == 0 or sv[0] == 0:
        return 0
    return int(np.sum(sv > rtol * sv[0]))


def _is_controllable(A: np.ndarray, B: np.ndarray) -> bool:
    return controllability_rank(A, B) == A.shape[0]


@st.composite
def _unimodular(draw: st.DrawFn, d: int) -> tuple[np.ndarray, np.ndarray]:
    """``T = U L`` with unit upper / unit lower triangular ``U, L`` of small grid entries:
    ``det T = 1`` and the entries shrink to the identity. Returns ``(T, T^{-1})``."""
    U = np.eye(d)
    L = np.eye(d)
    for i in range(d):
        for k in range(d):
            if k > i:
                U[i, k] = draw(grid_values(1.0))
            elif k < i:
                L[i, k] = draw(grid_values(1.0))
    T = U @ L
    Tinv = np.linalg.solve(L, np.linalg.solve(U, np.eye(d)))
    return T, Tinv


def _controllable_pair(draw: st.DrawFn, d: int, p: int, bound: float) -> tuple[np.ndarray, np.ndarray]:
    A = _grid_matrix(draw, d, d, bound)
    B = _grid_matrix(draw, d, p, bound)
    assume(_is_controllable(A, B))
    return A, B


def _max_real(A: np.ndarray) -> float:
    return float(np.max(np.linalg.eigvals(A).real))


@st.composite
def systems(draw: st.DrawFn, kind: str | None = None, min_d: int = 1, max_d: int = 3,
            max_p: int = 2, bound: float = 3.0, bb_norm_le_one: bool = False,
            kinds: Sequence[str] = SYSTEM_KINDS) -> SystemSample:
    """Stabilizable pairs ``(A, B)`` of the requested kind (one of :data:`SYSTEM_KINDS`).

    Kinds
    -----
    controllable
        ``rank [B, AB, ..., A^{d-1}B] = d``.
    uncontrollable_stable
        Stabilizable but not controllable: ``[[A11, A12], [0, A22]]``, ``B = [B1; 0]`` with
        ``(A11, B1)`` controllable and ``A22`` Hurwitz (triangular with negative diagonal, or
        a damped rotation block), then a random similarity ``T`` (``det T = 1``).
        Needs ``d >= 2``.
    unstable
        Controllable with ``max Re lambda(A) >= 1/2`` (a half-integer shift ``A + cI`` is
        applied when needed; controllability is shift invariant).
    marginal
        ``A = T blkdiag(J, A_rest) T^{-1}`` with ``J = [0]`` or ``[[0, w], [-w, 0]]``: an
        eigenvalue exactly on the imaginary axis (``info["marginal_eig"]``).
    multi_input
        Controllable with ``p >= 2`` inputs.
    badly_scaled
        ``D A D^{-1}``, ``D B E`` for a controllable pair, ``D = diag(10^e_i)``,
        ``E = diag(10^f_j)``, with exponents in ``[-2, 2]`` and spread at least 2 decades
        (entries bounded by ``bound * 10^4``).

    Parameters
    ----------
    bb_norm_le_one : bool
        Rescale ``B`` so that ``lambda_max(B B^T) <= 1`` (hypothesis of Corollaries 1, 2).

    Every sample satisfies :func:`gpc_verify.inputs.model.is_stabilizable`.
    """
    if kind is None:
        kind = draw(st.sampled_from(tuple(kinds)))
    if kind not in SYSTEM_KINDS:
        raise ValueError(f"unknown system kind {kind!r}; choose from {SYSTEM_KINDS}")
    info: dict[str, Any] = {}
    if kind in ("uncontrollable_stable", "marginal", "badly_scaled"):
        min_d = max(min_d, 2)
    max_d = max(max_d, min_d)
    d = draw(st.integers(min_d, max_d))
    if kind == "multi_input":
        p = draw(st.integers(2, max(2, max_p)))
    else:
        p = draw(st.integers(1, max(1, max_p)))

    if kind in ("controllable", "multi_input"):
        A, B = _controllable_pair(draw, d, p, bound)
    elif kind == "unstable":
        A, B = _controllable_pair(draw, d, p, bound)
        mr = _max_real(A)
        if mr < 0.5:
            c = math.ceil((0.5 - mr) * 2.0 - 1e-12) / 2.0
            A = A + c * np.eye(d)
            info["shift"] = c
    elif kind == "uncontrollable_stable":
        d1 = draw(st.integers(1, d - 1))
        d2 = d - d1
        A11, B1 = _controllable_pair(draw, d1, p, bound)
        A12 = _grid_matrix(draw, d1, d2, bound)
        A22 = np.zeros((d2, d2))
        use_rot = d2 >= 2 and draw(st.booleans())
        if use_rot:
            a = draw(grid_values(bound, positive=True))
            w = draw(grid_values(bound, positive=True))
            A22[:2, :2] = [[-a, w], [-w, -a]]
            start = 2
        else:
            start = 0
        for i in range(start, d2):
            A22[i, i] = draw(grid_values(bound, negative=True))
        for i in range(d2):
            for k in range(max(i + 1, start), d2):
                A22[i, k] = draw(grid_values(bound))
        M = np.block([[A11, A12], [np.zeros((d2, d1)), A22]])
        Bm = np.vstack([B1, np.zeros((d2, p))])
        T, Tinv = draw(_unimodular(d))
        A, B = T @ M @ Tinv, T @ Bm
        info.update(uncontrollable_dim=d2, uncontrollable_eigs=np.linalg.eigvals(A22).tolist())
    elif kind == "marginal":
        rot = d >= 2 and draw(st.booleans())
        if rot:
            w = draw(grid_values(bound, positive=True))
            J = np.array([[0.0, w], [-w, 0.0]])
            info["marginal_eig"] = complex(0.0, w)
        else:
            J = np.zeros((1, 1))
            info["marginal_eig"] = 0j
        r = d - J.shape[0]
        A_rest = _grid_matrix(draw, r, r, bound)
        M = np.block([[J, np.zeros((J.shape[0], r))], [np.zeros((r, J.shape[0])), A_rest]])
        T, Tinv = draw(_unimodular(d))
        A = T @ M @ Tinv
        B = _grid_matrix(draw, d, p, bound)
        assume(_is_controllable(A, B))
    else:  # badly_scaled
        A0, B0 = _controllable_pair(draw, d, p, bound)
        exps = draw(st.lists(st.integers(-2, 2), min_size=d, max_size=d))
        assume(max(exps) - min(exps) >= 2)
        fexp = draw(st.lists(st.integers(-2, 2), min_size=p, max_size=p))
        D = np.diag(10.0 ** np.array(exps, float))
        Dinv = np.diag(10.0 ** -np.array(exps, float))
        E = np.diag(10.0 ** np.array(fexp, float))
        A, B = D @ A0 @ Dinv, D @ B0 @ E
        info.update(exponents=list(exps), input_exponents=list(fexp))
        nz = np.abs(np.concatenate([A.ravel(), B.ravel()]))
        nz = nz[nz > 0]
        assume(nz.size > 0 and nz.max() / nz.min() >= 100.0)

    if bb_norm_le_one:
        s = float(np.linalg.norm(B, 2))
        if s > 1.0:
            B = B / s
            info["b_scaled_by"] = 1.0 / s
    assume(is_stabilizable(A, B))
    return SystemSample(np.array(A, float), np.array(B, float), kind, info)


def stabilizable_pairs(**kwargs: Any) -> st.SearchStrategy[tuple[np.ndarray, np.ndarray]]:
    """``(A, B)`` tuples from :func:`systems` (same keyword arguments)."""
    return systems(**kwargs).map(lambda s: s.pair)


# --------------------------------------------------------------------------------------
# Q, gamma, epsilon, initial states
# --------------------------------------------------------------------------------------


def _ceil_half(v: float) -> float:
    return math.ceil(v * 2.0 - 1e-12) / 2.0


def smallest_shift(lo: float, hi: float, max_cond: float) -> float:
    """The smallest half-integer ``c`` with ``lo + c >= 1`` and ``(hi + c) / (lo + c) <= max_cond``
    for a symmetric matrix with eigenvalues in ``[lo, hi]`` (the shift of :func:`spd_matrices`)."""
    need = 1.0 - lo
    if max_cond > 1.0:
        need = max(need, (hi - max_cond * lo) / (max_cond - 1.0))
    # the half-integer rounding only increases c, which only lowers the condition number
    return _ceil_half(need)


@st.composite
def spd_matrices(draw: st.DrawFn, d: int, max_cond: float = 10.0, diagonal: bool | None = None,
                 scale: float | None = None) -> np.ndarray:
    """``Q = Q^T > 0`` with condition number at most ``max_cond`` (protocol (2)).

    ``Q = s (S + c I)`` with ``S`` a symmetric grid matrix (diagonal when ``diagonal``),
    ``c`` the smallest half-integer making ``lambda_min(S + cI) >= 1`` and
    ``cond(S + cI) <= max_cond``, and ``s`` a scale from ``{1, 0.5, 2, 0.1, 0.05, 5, 10,
    0.01}``. Shrinks to the identity.
    """
    if max_cond < 1.0:
        raise ValueError("max_cond must be >= 1")
    if diagonal is None:
        diagonal = draw(st.booleans())
    S = np.zeros((d, d))
    for i in range(d):  # a fixed number of draws (whatever ``diagonal``) shrinks cleanly
        S[i, i] = draw(grid_values(3.0))
        for k in range(i + 1, d):
            v = draw(grid_values(2.0))
            S[i, k] = S[k, i] = 0.0 if diagonal else v
    if max_cond == 1.0:
        S = np.diag(np.full(d, S[0, 0]))
    lam = np.linalg.eigvalsh(S)
    Q0 = S + smallest_shift(float(lam[0]), float(lam[-1]), max_cond) * np.eye(d)
    s = scale if scale is not None else draw(st.sampled_from(_SCALE_GRID))
    return s * Q0


def gammas(min_value: float = 0.1, max_value: float = 50.0) -> st.SearchStrategy[float]:
    """Translation factors ``gamma > 0`` (Theorem 1) from a grid (shrinks to 1)."""
    vals = tuple(v for v in _GAMMA_GRID if min_value <= v <= max_value)
    if not vals:
        raise ValueError(f"no gamma in [{min_value}, {max_value}]")
    return st.sampled_from(vals)


def epsilons(min_value: float = 0.2, max_value: float = 50.0) -> st.SearchStrategy[float]:
    """Gain factors ``epsilon > 0`` (Corollaries 1, 2) from a grid (shrinks to 1)."""
    vals = tuple(v for v in _EPSILON_GRID if min_value <= v <= max_value)
    if not vals:
        raise ValueError(f"no epsilon in [{min_value}, {max_value}]")
    return st.sampled_from(vals)


@st.composite
def initial_states(draw: st.DrawFn, n: int, d: int, bound: float = 3.0,
                   nonconsensus: bool = True) -> np.ndarray:
    """Initial states ``x0`` as an ``(N, d)`` array (row ``i`` is agent ``i``).

    With ``nonconsensus`` the agents do not all start equal (otherwise ``J_x = 0``
    trivially): if the drawn rows coincide, ``x0[0, 0]`` is moved by 1.
    """
    x0 = _grid_matrix(draw, n, d, bound)
    if nonconsensus and np.allclose(x0, x0[0]):
        x0[0, 0] += 1.0
    return x0


# --------------------------------------------------------------------------------------
# Lipschitz nonlinearities (eq. (22))
# --------------------------------------------------------------------------------------

#: Scalar functions with global Lipschitz constant 1 in the whitelisted language of
#: :class:`gpc_verify.inputs.model.Nonlinearity`; ``linear`` is the identity ``z``.
LIPSCHITZ_FUNCTIONS: tuple[str, ...] = ("sin", "tanh", "sat", "atan", "cos", "linear")


def _fmt(v: float) -> str:
    return repr(float(v))


@st.composite
def lipschitz_nonlinearities(draw: st.DrawFn, d: int,
                             functions: Sequence[str] = LIPSCHITZ_FUNCTIONS,
                             nonzero: bool = True, max_coef: float = 2.0) -> Nonlinearity:
    """Lipschitz ``f`` (eq. (22)) with an exactly computed constant ``mu``.

    Component ``i`` is ``"0"`` or ``c_i * g_i(a_i * x_{j_i})`` with ``g_i`` a 1-Lipschitz
    function (sin, tanh, sat, atan, cos, or the identity). Then

    ``||f(x) - f(y)||^2 = sum_i c_i^2 (g_i(a_i x_{j_i}) - g_i(a_i y_{j_i}))^2
    <= sum_j (sum_{i: j_i = j} (c_i a_i)^2) (x_j - y_j)^2``,

    so ``mu = sqrt(max_j sum_{i: j_i = j} (c_i a_i)^2)`` is a valid constant, and it is
    attained in the limit ``x -> y`` at a point where every ``g_i' = 1`` (so it is the
    best constant for sin, tanh, sat, atan and the identity). ``sat`` and ``abs``-type
    kinks make ``f`` non-differentiable at isolated points; pass ``functions`` without
    ``sat`` to respect the paper's differentiability assumption strictly.

    With ``nonzero`` (the paper takes ``mu > 0``) at least one component is nonzero.
    """
    bad = [g for g in functions if g not in LIPSCHITZ_FUNCTIONS]
    if bad or not functions:
        raise ValueError(f"unknown functions {bad}; choose from {LIPSCHITZ_FUNCTIONS}")
    coefs = tuple(c for c in _COEF_GRID if abs(c) <= max_coef)
    comps: list[str] = []
    weight = np.zeros(d)
    for i in range(d):
        on = draw(st.booleans())
        if not on and not (nonzero and i == d - 1 and not np.any(weight)):
            comps.append("0")
            continue
        g = draw(st.sampled_from(tuple(functions)))
        j = draw(st.integers(0, d - 1))
        c = draw(st.sampled_from(coefs))
        a = draw(st.sampled_from(_INNER_GRID))
        arg = f"x{j + 1}" if a == 1.0 else f"{_fmt(a)}*x{j + 1}"
        body = arg if g == "linear" else f"{g}({arg})"
        comps.append(f"{_fmt(c)}*{body}")
        weight[j] += (c * a) ** 2
    mu = float(math.sqrt(float(np.max(weight))))
    return Nonlinearity.parse(comps, mu, d)


@st.composite
def lipschitz_agents(draw: st.DrawFn, kind: str | None = None, min_d: int = 1, max_d: int = 3,
                     max_p: int = 2, functions: Sequence[str] = LIPSCHITZ_FUNCTIONS,
                     bb_norm_le_one: bool = False, max_coef: float = 1.0) -> Agent:
    """Agents of eq. (22): a stabilizable ``(A, B)`` from :func:`systems` and a Lipschitz
    ``f`` from :func:`lipschitz_nonlinearities`."""
    s = draw(systems(kind=kind, min_d=min_d, max_d=max_d, max_p=max_p, bb_norm_le_one=bb_norm_le_one))
    f = draw(lipschitz_nonlinearities(s.d, functions=functions, max_coef=max_coef))
    return Agent(s.A, s.B, f)
