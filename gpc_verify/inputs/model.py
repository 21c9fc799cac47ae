"""The model: agents (eq. (1) / (22)), interaction graphs, switching signals (Section II).

This module is the one home of the system description. It knows nothing of designs or
simulation. Graph nodes are 0-based internally; spec files use 1-based node pairs.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from gpc_verify.core.errors import SpecError

if TYPE_CHECKING:
    import sympy as sp

# --------------------------------------------------------------------------------------
# matrices
# --------------------------------------------------------------------------------------


def as_matrix(value: object, fieldname: str, shape: tuple[int | None, int | None] | None = None) -> np.ndarray:
    """Convert ``value`` to a finite 2-D float array, or raise :class:`SpecError` naming the field."""
    if isinstance(value, (list, tuple)):
        for i, row in enumerate(value):
            if not isinstance(row, (list, tuple, np.ndarray)):
                raise SpecError(fieldname, f"row {i + 1} is not a list of numbers")
            for v in row:
                if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
                    raise SpecError(fieldname, f"row {i + 1} holds {type(v).__name__} {str(v)[:20]!r}, "
                                    "expected numbers")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise SpecError(fieldname, "must be a matrix of numbers (a list of equal-length rows)") from None
    if arr.ndim != 2 or arr.size == 0:
        raise SpecError(fieldname, f"must be a non-empty matrix (list of rows), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise SpecError(fieldname, "contains non-finite numbers (nan or inf)")
    if shape is not None:
        r, c = shape
        if (r is not None and arr.shape[0] != r) or (c is not None and arr.shape[1] != c):
            want = f"{'?' if r is None else r} x {'?' if c is None else c}"
            raise SpecError(fieldname, f"has shape {arr.shape[0]} x {arr.shape[1]}, expected {want}")
    return arr


def require_spd(Q: np.ndarray, fieldname: str, rtol: float = 1e-12) -> None:
    """Raise unless ``Q`` is symmetric positive definite (symmetry to ``rtol`` relative)."""
    if Q.shape[0] != Q.shape[1]:
        raise SpecError(fieldname, f"must be square, got {Q.shape[0]} x {Q.shape[1]}")
    scale = max(1.0, float(np.max(np.abs(Q))))
    if np.max(np.abs(Q - Q.T)) > rtol * scale:
        raise SpecError(fieldname, "must be symmetric (Q^T = Q)")
    lam = np.linalg.eigvalsh((Q + Q.T) / 2)
    if lam[0] <= 0:
        raise SpecError(fieldname, f"must be positive definite; smallest eigenvalue is {lam[0]:.3g}")


def is_stabilizable(A: np.ndarray, B: np.ndarray, tol: float = 1e-9) -> bool:
    """PBH test: rank [A - sI, B] = d for every eigenvalue s of A with Re s >= 0."""
    d = A.shape[0]
    for s in np.linalg.eigvals(A):
        if s.real >= -tol:
            M = np.hstack([A - s * np.eye(d), B])
            sv = np.linalg.svd(M, compute_uv=False)
            if sv[-1] <= tol * max(1.0, sv[0]):
                return False
    return True


# --------------------------------------------------------------------------------------
# Lipschitz nonlinearity f(x) of eq. (22): a whitelisted expression language
# --------------------------------------------------------------------------------------

def _sympy_sat(z: Any) -> Any:
    import sympy as sp

    return sp.Max(-1, sp.Min(1, z))


_FUNCS: dict[str, tuple[str | Callable, Callable]] = {
    # name: (sympy function or its name in sympy, numpy function); sympy is imported only when an
    # expression is converted (it costs about a second of start-up)
    "sin": ("sin", np.sin),
    "cos": ("cos", np.cos),
    "tanh": ("tanh", np.tanh),
    "atan": ("atan", np.arctan),
    "exp": ("exp", np.exp),
    "abs": ("Abs", np.abs),
    "sat": (_sympy_sat, lambda z: np.clip(z, -1.0, 1.0)),
}
_CONSTS = {"pi": ("pi", math.pi)}
_MAX_EXPR_LEN = 2000
MAX_CONSTANT = 1e6
"""Largest magnitude of a numeric literal in ``f`` (bounded at parse time, so that evaluating ``f``
never builds huge integers and its values stay in floating-point range)."""
MAX_EXPONENT = 8
"""Exponents of ``**`` must be integer literals with ``|n| <= MAX_EXPONENT``: ``9**9**9**9`` or
``x1**x2`` would make evaluation unbounded (or a tower of huge integers in sympy)."""
MAX_TOTAL_EXPONENT = 64
"""Largest product of the exponents of nested powers (``(c**8)**8`` is 64): the exact rational bound
of a constant such as ``((((1.0000001**8)**8)**8)**8)**8`` would have millions of digits."""
MAX_DEPTH = 32
"""Most levels of one component's expression tree, counted by :func:`_tree_depth` (the compilers below
recurse on the tree)."""
MAX_NODES = 400
"""Most syntax-tree nodes in one component."""


def _exponent_value(node: ast.AST) -> float | None:
    """The value of an exponent written as a numeric literal, optionally signed; else None."""
    sign = 1.0
    while isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
        if isinstance(node.op, ast.USub):
            sign = -sign
        node = node.operand
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return sign * float(node.value)
    return None


def _operands(node: ast.AST) -> list[ast.AST]:
    """The subexpressions of ``node`` (its operator and context nodes are not levels)."""
    return [c for c in ast.iter_child_nodes(node) if not isinstance(c, (ast.operator, ast.unaryop, ast.expr_context))]


def _exponent_load(tree: ast.Expression) -> int:
    """The largest product of ``|exponent|`` over the powers enclosing any subexpression (the
    degree multiplier of the innermost base), computed without recursion. Exponents that are not
    integer literals are checked elsewhere and count as 1 here."""
    worst = 1
    stack: list[tuple[ast.AST, int]] = [(tree.body, 1)]
    while stack:
        node, load = stack.pop()
        worst = max(worst, load)
        if worst > MAX_TOTAL_EXPONENT:
            return worst
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            e = _exponent_value(node.right)
            k = int(abs(e)) if e is not None and math.isfinite(e) and e == int(e) and abs(e) <= MAX_EXPONENT else 1
            stack.append((node.left, load * max(k, 1)))
            stack.append((node.right, load))
            continue
        stack.extend((child, load) for child in _operands(node))
    return worst


def _tree_depth(tree: ast.Expression) -> int:
    """Levels of the expression ``tree.body``: a number or a variable is one level, ``-x1`` and
    ``sin(x1)`` are two. Computed without recursion, so deep input cannot overflow the stack."""
    deepest = 0
    stack: list[tuple[ast.AST, int]] = [(tree.body, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if depth > MAX_DEPTH:
            return depth
        stack.extend((child, depth + 1) for child in _operands(node))
    return deepest


def _parse_component(text: str, d: int, fieldname: str) -> ast.AST:
    """Parse one component of ``f`` in the whitelisted language, with bounds checked at parse time.

    Bounds: length (``_MAX_EXPR_LEN`` characters), nesting (``MAX_DEPTH``), size (``MAX_NODES``),
    literal magnitude (``MAX_CONSTANT``) and exponents (integer literals up to ``MAX_EXPONENT``).
    """
    if not isinstance(text, str):
        raise SpecError(fieldname, "each component must be a string expression in x1..xd")
    if len(text) > _MAX_EXPR_LEN:
        raise SpecError(fieldname, f"expression longer than {_MAX_EXPR_LEN} characters")
    try:
        tree = ast.parse(text.replace("^", "**"), mode="eval")
    except SyntaxError:
        raise SpecError(fieldname, f"cannot parse expression {text!r}") from None
    except (RecursionError, MemoryError):
        raise SpecError(fieldname, f"expression nested too deeply (limit {MAX_DEPTH} levels)") from None
    if _tree_depth(tree) > MAX_DEPTH:
        raise SpecError(fieldname, f"expression nested too deeply (limit {MAX_DEPTH} levels) in {text[:80]!r}")
    load = _exponent_load(tree)
    if load > MAX_TOTAL_EXPONENT:
        raise SpecError(fieldname, f"nested powers multiply their exponents to {load} (limit {MAX_TOTAL_EXPONENT}) in "
                        f"{text[:80]!r}")
    n_nodes = sum(1 for _ in ast.walk(tree))
    if n_nodes > MAX_NODES:
        raise SpecError(fieldname, f"expression too large ({n_nodes} syntax nodes, limit {MAX_NODES})")
    allowed_bin = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)
    for node in ast.walk(tree):
        if isinstance(node, ast.Expression):
            continue
        if isinstance(node, ast.BinOp):
            if not isinstance(node.op, allowed_bin):
                raise SpecError(fieldname, f"operator {type(node.op).__name__} not allowed in {text!r}")
            if isinstance(node.op, ast.Pow):
                e = _exponent_value(node.right)
                if e is None or not math.isfinite(e) or e != int(e) or abs(e) > MAX_EXPONENT:
                    raise SpecError(fieldname, "exponents must be integer numbers between "
                                    f"-{MAX_EXPONENT} and {MAX_EXPONENT}, got {ast.unparse(node.right)!r} "
                                    f"in {text[:80]!r}")
        elif isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.UAdd, ast.USub)):
                raise SpecError(fieldname, f"operator {type(node.op).__name__} not allowed in {text!r}")
        elif isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise SpecError(fieldname, f"only numeric constants are allowed in {text!r}")
            if not (abs(node.value) <= MAX_CONSTANT):  # also refuses inf from literals like 1e999
                raise SpecError(fieldname, f"constant {ast.unparse(node)[:40]} exceeds the limit "
                                f"{MAX_CONSTANT:g} in magnitude")
        elif isinstance(node, ast.Name):
            name = node.id
            if name in _FUNCS or name in _CONSTS:
                continue
            if name.startswith("x") and name[1:].isascii() and name[1:].isdigit() and 1 <= int(name[1:]) <= d:
                continue
            raise SpecError(fieldname, f"unknown symbol {name!r} in {text!r}; use x1..x{d} and "
                            f"functions {sorted(_FUNCS)}")
        elif isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in _FUNCS:
                raise SpecError(fieldname, f"only the functions {sorted(_FUNCS)} may be called in {text!r}")
            if node.keywords or len(node.args) != 1:
                raise SpecError(fieldname, f"functions take exactly one argument in {text!r}")
        elif isinstance(node, (ast.operator, ast.unaryop, ast.Load)):
            continue
        else:
            raise SpecError(fieldname, f"construct {type(node).__name__} not allowed in {text!r}")
    return tree


def _to_sympy(node: ast.AST, xs: Sequence[sp.Symbol]) -> sp.Expr:
    import sympy as sp

    if isinstance(node, ast.Expression):
        return _to_sympy(node.body, xs)
    if isinstance(node, ast.Constant):
        # a float literal enters as its shortest decimal, exactly (nsimplify would guess 1/3 for
        # 0.3333333333333333 or sqrt(2) for 1.4142135623730951, and turn 1e-32 into 0)
        return sp.Rational(repr(node.value)) if isinstance(node.value, float) else sp.Integer(node.value)
    if isinstance(node, ast.Name):
        if node.id in _CONSTS:
            return getattr(sp, str(_CONSTS[node.id][0]))
        return xs[int(node.id[1:]) - 1]
    if isinstance(node, ast.UnaryOp):
        v = _to_sympy(node.operand, xs)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp):
        a, b = _to_sympy(node.left, xs), _to_sympy(node.right, xs)
        op = node.op
        if isinstance(op, ast.Add):
            return a + b
        if isinstance(op, ast.Sub):
            return a - b
        if isinstance(op, ast.Mult):
            return a * b
        if isinstance(op, ast.Div):
            return a / b
        return a**b
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        fn = _FUNCS[node.func.id][0]
        return (getattr(sp, fn) if isinstance(fn, str) else fn)(_to_sympy(node.args[0], xs))
    raise AssertionError(f"unreachable: {node!r}")  # parser rejected everything else


def _to_numpy(node: ast.AST) -> Callable[[np.ndarray], np.ndarray | np.float64]:
    """Compile a validated AST into a closure over an (n, d) array (no eval/exec).

    A closure returns an (n,) array, or a numpy scalar for a constant subexpression (broadcast by
    the operations above it; numpy scalars, unlike Python floats, give ``inf`` for ``1/0`` as the
    arrays do, so a singular ``f`` is still caught as a non-finite value, not as an exception).
    """
    if isinstance(node, ast.Expression):
        return _to_numpy(node.body)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
        c = np.float64(node.value)
        return lambda X: c
    if isinstance(node, ast.Name):
        if node.id in _CONSTS:
            c = np.float64(_CONSTS[node.id][1])
            return lambda X: c
        j = int(node.id[1:]) - 1
        return lambda X: X[:, j]
    if isinstance(node, ast.UnaryOp):
        g = _to_numpy(node.operand)
        return (lambda X: -g(X)) if isinstance(node.op, ast.USub) else g
    if isinstance(node, ast.BinOp):
        a, b = _to_numpy(node.left), _to_numpy(node.right)
        op = node.op
        if isinstance(op, ast.Add):
            return lambda X: a(X) + b(X)
        if isinstance(op, ast.Sub):
            return lambda X: a(X) - b(X)
        if isinstance(op, ast.Mult):
            return lambda X: a(X) * b(X)
        if isinstance(op, ast.Div):
            return lambda X: a(X) / b(X)
        return lambda X: a(X) ** b(X)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        fn = _FUNCS[node.func.id][1]
        g = _to_numpy(node.args[0])
        return lambda X: fn(g(X))
    raise AssertionError(f"unreachable: {node!r}")


@dataclass(frozen=True)
class Nonlinearity:
    """The Lipschitz term ``f(x)`` of eq. (22), one whitelisted expression per component.

    Parameters
    ----------
    components : tuple of str
        Expressions in ``x1..xd`` using ``+ - * / **``, numbers, ``pi`` and the functions
        ``sin cos tanh atan exp abs sat``. Nothing is ever evaluated with ``eval``.
    lipschitz : float
        The Lipschitz constant ``mu`` claimed for ``f`` (Theorem 2).
    """

    components: tuple[str, ...]
    lipschitz: float
    _trees: tuple = field(default=(), repr=False, compare=False)

    @classmethod
    def parse(cls, components: Sequence[str], lipschitz: float, d: int, fieldname: str = "agent.f") -> Nonlinearity:
        if not isinstance(components, (list, tuple)) or len(components) != d:
            raise SpecError(fieldname, f"must be a list of {d} string expressions (one per state component)")
        trees = tuple(_parse_component(c, d, f"{fieldname}[{i}]") for i, c in enumerate(components))
        return cls(tuple(components), float(lipschitz), trees)

    @property
    def d(self) -> int:
        return len(self.components)

    def sympy(self, xs: Sequence[sp.Symbol]) -> list[sp.Expr]:
        """The components as sympy expressions of the symbols ``xs`` (standing for ``x1..xd``)."""
        return [_to_sympy(t, xs) for t in self._trees]

    def numpy(self) -> Callable[[np.ndarray], np.ndarray]:
        """A vectorized ``F(X)`` mapping an (n, d) array of states to an (n, d) array."""
        fs = tuple(enumerate(_to_numpy(t) for t in self._trees))
        d = len(fs)

        def F(X: np.ndarray) -> np.ndarray:
            X = np.atleast_2d(X)
            out = np.empty((X.shape[0], d))
            for i, f in fs:
                out[:, i] = f(X)                 # a constant component broadcasts over the rows
            return out

        return F


class PairDims:
    """The dimensions of a pair ``(A, B)`` of eq. (1): ``A`` is ``d x d``, ``B`` is ``d x p``."""

    A: np.ndarray
    B: np.ndarray

    @property
    def d(self) -> int:
        return int(self.A.shape[0])

    @property
    def p(self) -> int:
        return int(self.B.shape[1])


@dataclass(frozen=True)
class Agent(PairDims):
    """Agent dynamics, eq. (1) (``f is None``) or eq. (22)."""

    A: np.ndarray
    B: np.ndarray
    f: Nonlinearity | None = None

    @property
    def mu(self) -> float:
        """Lipschitz constant (0 for the linear agent (1))."""
        return 0.0 if self.f is None else self.f.lipschitz


# --------------------------------------------------------------------------------------
# graphs and switching
# --------------------------------------------------------------------------------------

Edge = tuple[int, int]


GRAPH_SHORTHANDS = ("ring", "star", "path", "complete")
"""Named graphs a spec may give instead of an edge list: ``ring:N`` (cycle 1-2-...-N-1), ``star:N``
(node 1 joined to every other), ``path:N`` (1-2-...-N), ``complete:N`` (every pair)."""
MAX_SHORTHAND_EDGES = 200_000
"""Largest number of edges a shorthand may expand to (``complete:N`` has N(N-1)/2)."""


def graph_shorthand(text: str, fieldname: str, max_nodes: int | None = None) -> list[list[int]]:
    """The 1-based edge list of a graph shorthand ``ring:N``, ``star:N``, ``path:N`` or ``complete:N``.

    Raises
    ------
    SpecError
        naming ``fieldname``: unknown name, N not an integer, N too small for the graph (ring needs
        N >= 3, the others N >= 2), more than ``max_nodes`` nodes or :data:`MAX_SHORTHAND_EDGES` edges.
    """
    kind, sep, count = text.strip().partition(":")
    kind = kind.strip().lower()
    if not sep or kind not in GRAPH_SHORTHANDS:
        raise SpecError(fieldname, f"unknown graph {text!r}: give a list of node pairs [i, k] or one of "
                                   f"{', '.join(k + ':N' for k in GRAPH_SHORTHANDS)}")
    try:
        n = int(count.strip())
    except ValueError:
        raise SpecError(fieldname, f"{kind}:N needs an integer number of nodes N, got {count.strip()!r}") from None
    least = 3 if kind == "ring" else 2
    if n < least:
        raise SpecError(fieldname, f"{kind}:N needs N >= {least}, got {n}")
    if max_nodes is not None and n > max_nodes:
        raise SpecError(fieldname, f"{kind}:{n} has {n} agents, more than the limit of {max_nodes} "
                                   "(raise it with --max-agents)")
    n_edges = n * (n - 1) // 2 if kind == "complete" else (n if kind == "ring" else n - 1)
    if n_edges > MAX_SHORTHAND_EDGES:
        raise SpecError(fieldname, f"{kind}:{n} has {n_edges} edges, more than {MAX_SHORTHAND_EDGES}")
    if kind == "ring":
        return [[i, i + 1] for i in range(1, n)] + [[n, 1]]
    if kind == "star":
        return [[1, k] for k in range(2, n + 1)]
    if kind == "path":
        return [[i, i + 1] for i in range(1, n)]
    return [[i, k] for i in range(1, n + 1) for k in range(i + 1, n + 1)]


def normalize_graph(pairs: object, fieldname: str, n: int | None = None) -> tuple[Edge, ...]:
    """Validate a 1-based list of node pairs (or a shorthand such as ``ring:8``, :func:`graph_shorthand`);
    return sorted 0-based edges ``(i, k)``, ``i < k``."""
    if isinstance(pairs, str):
        pairs = graph_shorthand(pairs, fieldname, n)
    if not isinstance(pairs, (list, tuple)) or not pairs:
        raise SpecError(fieldname, "must be a non-empty list of node pairs [i, k]")
    edges: set[Edge] = set()
    for j, pr in enumerate(pairs):
        if (not isinstance(pr, (list, tuple)) or len(pr) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in pr)):
            raise SpecError(f"{fieldname}[{j}]", "each edge must be a pair of integer node numbers [i, k]")
        i, k = pr
        if i < 1 or k < 1 or (n is not None and (i > n or k > n)):
            raise SpecError(f"{fieldname}[{j}]", f"node out of range in edge {list(pr)}" +
                            (f" (nodes are 1..{n})" if n is not None else " (nodes are 1-based)"))
        if i == k:
            raise SpecError(f"{fieldname}[{j}]", f"self-loop {list(pr)} is not allowed")
        e = (min(i, k) - 1, max(i, k) - 1)
        if e in edges:
            raise SpecError(f"{fieldname}[{j}]", f"repeated edge {list(pr)}")
        edges.add(e)
    return tuple(sorted(edges))


def stamp_laplacian(L: Any, edges: Sequence[Edge], weights: Sequence[Any]) -> Any:
    """Add the weighted Laplacian of ``edges`` to the zero matrix ``L`` in place and return it.

    Works for any matrix type with item assignment (numpy arrays, sympy matrices), so the float
    and the exact Laplacians share this one definition of Section II.A's ``L_{sigma,w}``.
    """
    for (i, k), wik in zip(edges, weights):
        L[i, k] -= wik
        L[k, i] -= wik
        L[i, i] += wik
        L[k, k] += wik
    return L


def laplacian(n: int, edges: Sequence[Edge], weights: np.ndarray | None = None) -> np.ndarray:
    """The 0-1 Laplacian ``L_{sigma,0}`` (or weighted ``L_{sigma,w}``) of Section II.A."""
    w = np.ones(len(edges)) if weights is None else np.asarray(weights, float)
    result: np.ndarray = stamp_laplacian(np.zeros((n, n)), edges, list(w))
    return result


def is_connected(n: int, edges: Sequence[Edge]) -> bool:
    """Whether the undirected graph on nodes ``0..n-1`` with ``edges`` is connected (a
    breadth-first search). The graph with no node, and an edge naming a node outside ``0..n-1``,
    give False."""
    if n <= 0:
        return False
    neighbours: list[list[int]] = [[] for _ in range(n)]
    for i, k in edges:
        if not (0 <= i < n and 0 <= k < n):
            return False
        neighbours[i].append(k)
        neighbours[k].append(i)
    seen = [False] * n
    seen[0] = True
    frontier = [0]
    count = 1
    while frontier:
        nxt = []
        for i in frontier:
            for k in neighbours[i]:
                if not seen[k]:
                    seen[k] = True
                    count += 1
                    nxt.append(k)
        frontier = nxt
    return count == n


@dataclass(frozen=True)
class Topology:
    """A switching set of connected undirected graphs on ``n`` nodes with dwell time ``T_d``.

    The switching signal ``sigma`` is piecewise constant on ``[m T_d, (m+1) T_d)`` and equals
    ``signal[m % len(signal)]`` (Section II.A: ``t_m - t_{m-1} >= T_d``).
    """

    n: int
    graphs: tuple[tuple[Edge, ...], ...]
    dwell: float
    signal: tuple[int, ...]
    seed: int | None = None
    random: bool = False
    reconstruction_note: str = ""

    def __post_init__(self) -> None:
        if self.n < 2:
            raise SpecError("topology.graphs", "need at least 2 agents")
        if not (isinstance(self.dwell, (int, float)) and math.isfinite(self.dwell) and self.dwell > 0):
            raise SpecError("topology.dwell", f"dwell time must be a finite number > 0, got {self.dwell!r}")
        for g, edges in enumerate(self.graphs):
            if not is_connected(self.n, edges):
                raise SpecError(f"topology.graphs[{g}]", f"graph {g} is not connected on nodes 1..{self.n}")
        if not self.signal:
            raise SpecError("topology.signal", "switching signal is empty")
        for m, s in enumerate(self.signal):
            if not (0 <= s < len(self.graphs)):
                raise SpecError(f"topology.signal[{m}]",
                                f"graph index {s} has no graph (indices are 0..{len(self.graphs) - 1})")

    @classmethod
    def random_signal(cls, n: int, graphs: Sequence[Sequence[Edge]], dwell: float, horizon: float,
                      seed: int, note: str = "") -> Topology:
        """A seeded random signal over ``ceil(horizon / dwell)`` intervals (uniform graph index)."""
        m = max(1, int(math.ceil(horizon / dwell)))
        rng = np.random.default_rng(seed)
        sig = tuple(int(v) for v in rng.integers(0, len(graphs), size=m))
        return cls(n, tuple(tuple(g) for g in graphs), float(dwell), sig, seed=seed, random=True,
                   reconstruction_note=note)

    def graph_at_interval(self, m: int) -> int:
        return self.signal[m % len(self.signal)]

    def intervals(self, horizon: float) -> list[tuple[float, float, int]]:
        """``[(t_m, t_{m+1}, sigma_m), ...]`` covering ``[0, horizon]``; switching instants are breakpoints."""
        out = []
        m = 0
        while m * self.dwell < horizon - 1e-12 * max(1.0, horizon):
            t0 = m * self.dwell
            t1 = min((m + 1) * self.dwell, horizon)
            out.append((t0, t1, self.graph_at_interval(m)))
            m += 1
        return out

    def laplacians(self) -> list[np.ndarray]:
        return [laplacian(self.n, g) for g in self.graphs]
