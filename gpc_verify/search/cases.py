"""The falsifier's cases: one complete scenario of Xi et al. (agent (1) or (22), cost, design by
Theorem 1-2 / Corollary 1-2 or given gains, switching topology, initial state, horizon), its design
(cached, with the solver runs replayed) and the hypothesis spaces the searches draw cases from.

* :class:`Case`, :func:`case_from_spec` (a spec as a case) and :meth:`Case.spec_dict` (a case as a
  spec, ``gpc_verify.inputs.spec`` format).
* :func:`case_design`: the case's design by its method (:mod:`gpc_verify.design.methods`), cached.
* Case spaces: :func:`generic_cases` (the paper's family), :func:`switching_cases` (V across switching
  instants), :func:`consensus_cases` (edge-disjoint spanning trees switched periodically),
  :func:`corollary_cases` (the Corollary 1 bound), :func:`published_gain_cases` (Example 1's gains,
  Section V) and :func:`search_space`, the space a search of one claim attacks.
"""

from __future__ import annotations

import functools
import importlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from gpc_verify.core import solverlog
from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import Check
from gpc_verify.design.methods import DESIGN_METHODS, Design
from gpc_verify.inputs.method import COROLLARY_METHODS as COROLLARY_METHOD_MEMBERS
from gpc_verify.inputs.method import LIPSCHITZ_METHODS, RICCATI_METHODS, Method
from gpc_verify.inputs.model import Agent, Edge, Nonlinearity, PairDims, Topology, laplacian


class _LazyModule:
    """A module imported on first attribute access: hypothesis (and the suite's strategies, which
    use it) are imported by the searches and the draws, not by ``import gpc_verify.search.cases`` (the
    cases, margins and claims are also used by ``simulate`` and the ledger without a search)."""

    def __init__(self, name: str) -> None:
        self._name = name

    def __getattr__(self, attr: str) -> Any:
        return getattr(importlib.import_module(self._name), attr)


if TYPE_CHECKING:
    from hypothesis import strategies as st

    from gpc_verify.search import graph_strategies as gg
    from gpc_verify.search import strategies as gs
else:
    st = _LazyModule("hypothesis.strategies")
    gs = _LazyModule("gpc_verify.search.strategies")
    gg = _LazyModule("gpc_verify.search.graph_strategies")


def _composite(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``hypothesis.strategies.composite``, applied when the strategy is first asked for."""
    built: list[Callable[..., Any]] = []

    @functools.wraps(fn)
    def strategy(*args: Any, **kwargs: Any) -> Any:
        if not built:
            from hypothesis import strategies as hst

            built.append(hst.composite(fn))
        return built[0](*args, **kwargs)

    return strategy


__all__ = [
    "Case", "case_from_spec", "case_design", "min_lambda2", "generic_cases", "switching_cases",
    "consensus_cases", "corollary_cases", "published_gain_cases", "search_space",
    "as_lists", "THEOREM_METHODS", "COROLLARY_METHODS", "ALL_METHODS",
]

THEOREM_METHODS = tuple(m.value for m in RICCATI_METHODS)
"""Names of the design methods of Theorems 1 and 2."""
COROLLARY_METHODS = tuple(m.value for m in COROLLARY_METHOD_MEMBERS)
"""Names of the design methods of Corollaries 1 and 2."""
ALL_METHODS = THEOREM_METHODS + COROLLARY_METHODS


@dataclass
class Case(PairDims):
    """One complete scenario: agent, cost, design, switching topology, initial state, horizon.

    ``graphs`` are 0-based edge tuples; :meth:`spec_dict` writes them 1-based. ``method``
    is a design method of :mod:`gpc_verify.design.methods` (``theorem1 | theorem2 | corollary1 |
    corollary2 | given``); for ``given`` the gains ``K_u`` (and ``R``) are part of the case.
    ``design_factory`` (not serialized) replaces the design entirely -- used to check that
    the falsifier catches deliberately broken designs.
    """

    A: np.ndarray
    B: np.ndarray
    Q: np.ndarray
    method: str
    graphs: tuple[tuple[Edge, ...], ...]
    dwell: float
    signal: tuple[int, ...]
    x0: np.ndarray
    horizon: float
    gamma: float | None = None
    epsilon: float | None = None
    objective: str | None = None
    f: Nonlinearity | None = None
    K_u: np.ndarray | None = None
    R: np.ndarray | None = None
    title: str = ""
    note: str = ""
    reset: str = "one"
    design_factory: Callable[[Case], Design] | None = field(default=None, repr=False, compare=False)

    @property
    def n(self) -> int:
        return int(self.x0.shape[0])

    @property
    def mu(self) -> float:
        return 0.0 if self.f is None else float(self.f.lipschitz)

    def agent(self) -> Agent:
        return Agent(np.asarray(self.A, float), np.asarray(self.B, float), self.f)

    def topology(self) -> Topology:
        return Topology(self.n, tuple(tuple(g) for g in self.graphs), float(self.dwell),
                        tuple(int(s) for s in self.signal))

    def spec_dict(self) -> dict[str, Any]:
        """The case as a spec document (TOML-able, 1-based graph pairs; see gpc_verify.inputs.spec)."""
        agent: dict[str, Any] = {"A": as_lists(self.A), "B": as_lists(self.B)}
        if self.f is not None:
            agent["f"] = list(self.f.components)
            agent["lipschitz"] = float(self.f.lipschitz)
        design: dict[str, Any] = {"method": self.method}
        if self.gamma is not None:
            design["gamma"] = float(self.gamma)
        if self.epsilon is not None:
            design["epsilon"] = float(self.epsilon)
        if self.objective is not None:
            design["objective"] = self.objective
        if self.method == Method.GIVEN.value:
            if self.K_u is not None:
                design["K_u"] = as_lists(self.K_u)
            if self.R is not None:
                design["R"] = as_lists(self.R)
        doc: dict[str, Any] = {
            "title": self.title or "gpc_verify.search.falsify case",
            "agent": agent,
            "cost": {"Q": as_lists(self.Q)},
            "design": design,
            "topology": {
                "graphs": [[[int(i) + 1, int(k) + 1] for i, k in g] for g in self.graphs],
                "dwell": float(self.dwell),
                "signal": [int(s) for s in self.signal],
            },
            "initial": {"x0": as_lists(self.x0)},
            "simulation": {"horizon": float(self.horizon)},
        }
        if self.note:
            doc["notes"] = self.note
        if self.reset != "one":
            doc["protocol"] = {"reset": self.reset}
        return doc


def as_lists(M: np.ndarray) -> list[list[float]]:
    return [[float(v) for v in row] for row in np.atleast_2d(np.asarray(M, float))]


def case_from_spec(spec: Any, *, x0: np.ndarray | None = None, horizon: float | None = None) -> Case:
    """A :class:`Case` from a validated :class:`gpc_verify.inputs.spec.Spec` that can be simulated
    (the inverse of :meth:`Case.spec_dict` for the design methods theorem1/2, corollary1/2).

    ``x0`` and ``horizon``, when given, replace the spec's (a search that draws its own initial
    states passes a placeholder for a spec without ``[initial]``).

    Raises
    ------
    SpecError
        ``topology``, ``initial.x0`` or ``simulation.horizon`` missing (and not given).
    """
    x0 = spec.x0 if x0 is None else x0
    horizon = spec.horizon if horizon is None else horizon
    for name, val in (("topology", spec.topology), ("initial.x0", x0), ("simulation.horizon", horizon)):
        if val is None:
            raise SpecError(name, "required to simulate (section missing)")
    ds, topo = spec.design, spec.topology
    return Case(np.asarray(spec.agent.A, float), np.asarray(spec.agent.B, float), np.asarray(spec.Q, float),
                ds.method, tuple(tuple(g) for g in topo.graphs), float(topo.dwell), tuple(topo.signal),
                np.asarray(x0, float), float(horizon), gamma=ds.gamma, epsilon=ds.epsilon,
                objective=ds.objective, f=spec.agent.f, K_u=ds.K_u, R=ds.R, title=spec.title,
                reset=getattr(spec, "reset", "one"))


# designs with the solver runs that made them, replayed on every reuse (gpc_verify.core.solverlog), so
# that a ledger obligation names the same solver runs whatever was designed before it in the process
_DESIGN_CACHE: dict[tuple, tuple[Design, solverlog.Trace]] = {}
_DESIGN_CACHE_MAX = 512


def _key(*arrays: Any) -> tuple:
    out: list[Any] = []
    for a in arrays:
        if isinstance(a, np.ndarray):
            out.append((a.shape, a.tobytes()))
        else:
            out.append(a)
    return tuple(out)


def case_design(case: Case) -> Design:
    """The design of a case (cached on the inputs that determine it).

    Raises
    ------
    DesignError, SpecError
        No design for these data (propagated from :mod:`gpc_verify.design.methods`).
    """
    if case.design_factory is not None:
        return case.design_factory(case)
    m = case.method
    fc = None if case.f is None else case.f.components
    key = _key(m, case.A, case.B, case.Q, case.gamma, case.epsilon, case.objective, fc, case.mu,
               case.K_u if case.K_u is not None else None, case.R if case.R is not None else None)

    def solve() -> Design:
        if m == Method.GIVEN.value:
            return _given_design(case)
        entry = DESIGN_METHODS.get(m)
        if entry is None or entry.solve is None:
            raise SpecError("design.method", f"unknown method {m!r}")
        return entry.solve(case.A, case.B, case.Q, gamma=case.gamma, epsilon=case.epsilon, mu=case.mu,
                           objective=case.objective)

    if key not in _DESIGN_CACHE and len(_DESIGN_CACHE) >= _DESIGN_CACHE_MAX:
        _DESIGN_CACHE.clear()
    return solverlog.cached(_DESIGN_CACHE, key, solve)


def _given_design(case: Case) -> Design:
    """Given gains used as they are (``K_w = K_u^T K_u``), with the caller's ``R``; the checks
    are the corollary hypotheses when ``epsilon`` is given, else Theorem 1's inequality."""
    from gpc_verify.design.methods import theorem1_lhs, xi_tilde

    if case.K_u is None or case.R is None or case.gamma is None:
        raise SpecError("design", "method 'given' in a falsification case needs K_u, R and gamma")
    K_u = np.asarray(case.K_u, float)
    R = np.asarray(case.R, float)
    g = float(case.gamma)
    checks: list[Check] = []
    lhs = theorem1_lhs(R, case.A, case.B, case.Q, g)
    lam = float(np.max(np.linalg.eigvalsh((lhs + lhs.T) / 2)))
    checks.append(Check("Theorem 1 inequality at R", lam, 1e-9, lam <= 1e-9 * max(1.0, np.abs(lhs).max())))
    checks.append(Check("K_u = B^T R", float(np.max(np.abs(K_u - case.B.T @ R))), 1e-12,
                        bool(np.max(np.abs(K_u - case.B.T @ R)) <= 1e-12 * max(1.0, np.abs(K_u).max()))))
    if case.epsilon is not None:
        eps = float(case.epsilon)
        Rt = np.linalg.inv(R)
        xi = float(np.max(np.linalg.eigvalsh(xi_tilde(Rt, case.A, case.B, case.Q, g))))
        checks.append(Check("Xi~ < 0 (Corollary 1)", xi, 0.0, xi < 0))
        rmin = float(np.min(np.linalg.eigvalsh(Rt - np.eye(case.d) / eps)))
        checks.append(Check("Rt >= I/epsilon", rmin, 0.0, rmin >= 0))
        lbb = float(np.max(np.linalg.eigvalsh(case.B @ case.B.T)))
        checks.append(Check("lambda_max(BB^T) <= 1", lbb, 1e-12, lbb <= 1 + 1e-12))
    return Design(Method.GIVEN.value, g, case.epsilon, R, K_u, K_u.T @ K_u, checks, {"name": "given (falsify)"})


def min_lambda2(case: Case) -> float:
    """``min_sigma lambda_2(L_{sigma,0})`` over the graphs the signal visits (algebraic connectivity)."""
    used = sorted(set(int(s) for s in case.signal))
    return float(min(np.linalg.eigvalsh(laplacian(case.n, case.graphs[g]))[1] for g in used))


_SIM_KINDS = ("controllable", "uncontrollable_stable", "unstable", "marginal", "multi_input")


@_composite
def generic_cases(draw: st.DrawFn, methods: Sequence[str] = (Method.THEOREM1.value,), min_n: int = 2, max_n: int = 4,
                  max_d: int = 2, min_graphs: int = 1, max_graphs: int = 3, horizon: float = 3.0,
                  kinds: Sequence[str] = _SIM_KINDS, fast: bool | None = None,
                  objectives: Sequence[str | None] = (None,)) -> Case:
    """Random cases of the paper's family (small N and d, short horizons)."""
    method = draw(st.sampled_from(tuple(methods)))
    cor = method in COROLLARY_METHODS
    lip = method in LIPSCHITZ_METHODS
    s = draw(gs.systems(max_d=max_d, max_p=2, kinds=kinds, bb_norm_le_one=cor))
    Q = draw(gs.spd_matrices(s.d, max_cond=10.0))
    f = draw(gs.lipschitz_nonlinearities(s.d, max_coef=0.5)) if lip else None
    gamma = None if cor else draw(gs.gammas(0.2, 20.0))
    eps = draw(gs.epsilons(0.5, 20.0)) if cor else None
    obj = draw(st.sampled_from(tuple(objectives))) if cor else None
    topo = draw(gg.topologies(min_n=min_n, max_n=max_n, min_graphs=min_graphs, max_graphs=max_graphs,
                              fast=fast, max_intervals=6))
    x0 = draw(gs.initial_states(topo.n, s.d, bound=2.0))
    return Case(s.A, s.B, Q, method, topo.graphs, topo.dwell, topo.signal, x0, float(horizon),
                gamma=gamma, epsilon=eps, objective=obj, f=f, title=f"{method} {s.kind}")


@_composite
def switching_cases(draw: st.DrawFn, methods: Sequence[str] = (Method.THEOREM1.value,),
                    horizon_intervals: int = 6) -> Case:
    """Cases aimed at V across switching instants: two or three graphs, often edge-disjoint
    spanning trees (every switch resets every current weight), large gamma."""
    method = draw(st.sampled_from(tuple(methods)))
    n = draw(st.integers(3, 5))
    graphs: tuple[tuple[Edge, ...], ...]
    if n >= 4 and draw(st.booleans()):
        graphs = draw(gg.edge_disjoint_spanning_trees(n=n))
    else:
        graphs = draw(gg.graph_sets(n=n, min_size=2, max_size=3))
        if len(graphs) < 2:  # graph_sets gave up finding a distinct second graph
            path = tuple((i, i + 1) for i in range(n - 1))
            star = tuple((0, k) for k in range(1, n))
            graphs = (graphs[0], path if graphs[0] != path else star)
    s = draw(gs.systems(max_d=2, max_p=1, kinds=("controllable", "unstable", "marginal")))
    Q = draw(gs.spd_matrices(s.d, max_cond=10.0))
    gamma = draw(st.sampled_from((10.0, 5.0, 20.0, 50.0, 2.0)))
    dwell = draw(st.sampled_from((0.5, 0.2, 1.0, 0.1)))
    sig = tuple(range(len(graphs)))
    x0 = draw(gs.initial_states(n, s.d, bound=3.0))
    return Case(s.A, s.B, Q, method, tuple(graphs), dwell, sig, x0, dwell * horizon_intervals,
                gamma=gamma, title="switching: V across resets")


@_composite
def consensus_cases(draw: st.DrawFn, horizon: float = 20.0) -> Case:
    """Cases aimed at consensus failure: edge-disjoint spanning trees switched periodically
    (every switch resets every weight to 1), fast switching, unstable A, large gamma, small Q."""
    n = draw(st.integers(4, 5))
    graphs = draw(gg.edge_disjoint_spanning_trees(n=n))
    d = draw(st.sampled_from((1, 1, 2)))
    if d == 1:
        a = draw(st.sampled_from((1.0, 0.5, 2.0, 1.5)))
        A, B = np.array([[a]]), np.array([[1.0]])
    else:
        s = draw(gs.systems(kind="unstable", min_d=2, max_d=2, max_p=1, bound=2.0))
        A, B = s.A, s.B
    q = draw(st.sampled_from((0.05, 0.01, 0.1, 0.02, 0.5)))
    Q = q * np.eye(A.shape[0])
    gamma = draw(st.sampled_from((5.0, 10.0, 20.0, 2.0, 50.0)))
    dwell = draw(st.sampled_from((0.2, 0.1, 0.3, 0.5)))
    x0 = draw(gs.initial_states(n, A.shape[0], bound=2.0))
    return Case(A, B, Q, Method.THEOREM1.value, tuple(graphs), dwell, (0, 1), x0, horizon, gamma=gamma,
                title="consensus under resets (edge-disjoint spanning trees)")


@_composite
def corollary_cases(draw: st.DrawFn, horizon: float = 40.0) -> Case:
    """Cases aimed at ``J_x <= J*_cor``: the bound replaces ``||B^T R xt||^2`` by
    ``eps^2 ||B^T xt||^2``, which fails when the disagreement lives along directions nearly
    orthogonal to B that R couples to B. Two agents (one edge), d = 2, unit-norm B, an unstable
    mode whose eigenvector is nearly orthogonal to B, small Q, small epsilon."""
    th = draw(st.sampled_from((0.0, 0.25, 0.5, 0.75, 1.0))) * math.pi / 2
    B = np.array([[math.sin(th)], [math.cos(th)]])
    lam_u = draw(st.sampled_from((0.5, 0.25, 1.0)))
    lam_s = draw(st.sampled_from((-1.0, -2.0, -0.5)))
    off = draw(st.sampled_from((0.1, 0.2, 0.05, -0.1)))
    c = draw(st.sampled_from((0.5, 1.0, -0.5, 2.0)))
    # unstable eigenvector B_perp + off B (nearly orthogonal to B), stable eigenvector B_perp + c B;
    # in modal coordinates B = (-1, 1) / (c - off): both modes are controllable
    bp = np.array([math.cos(th), -math.sin(th)])
    V = np.column_stack([bp + off * B[:, 0], bp + c * B[:, 0]])
    A = V @ np.diag([lam_u, lam_s]) @ np.linalg.inv(V)
    A = np.round(A, 6)
    q1 = draw(st.sampled_from((0.01, 0.05, 0.1)))
    q2 = draw(st.sampled_from((0.05, 0.01, 0.1)))
    Q = np.diag([q1, q2])
    eps = draw(st.sampled_from((0.2, 0.1, 0.5, 1.0)))
    obj = None  # the trace objectives drive gamma to GAMMA_MAX (very stiff runs)
    ang = draw(st.sampled_from((0.0, 0.5, 1.0, 1.5, 2.0, 2.5)))
    x = np.array([math.cos(ang), math.sin(ang)])
    x0 = np.vstack([x, -x])
    return Case(A, B, Q, Method.COROLLARY1.value, (((0, 1),),), horizon, (0,), x0, horizon, epsilon=eps, objective=obj,
                title="Corollary 1 bound with B^T R xt large, B^T xt small")


def _small_gamma(c: Case, u: float) -> Case:
    return replace(c, gamma=float(u * 2.0 * min_lambda2(c)), title="consensus, gamma <= 2 min lambda_2")


def search_space(claim: str) -> st.SearchStrategy[Case]:
    """The cases a search attacks ``claim`` on: :func:`gpc_verify.search.falsify.falsify` and a campaign of the claim
    (:mod:`gpc_verify.search.campaign`) draw from this one space, aimed at where the claim fails (for
    ``consensus``: edge-disjoint spanning trees switched periodically, so every switch resets
    every weight). :data:`gpc_verify.search.properties.PROPERTIES` keeps the ledger's own count spaces."""
    return _space(claim)


def _space(claim: str) -> st.SearchStrategy[Case]:
    if claim == "consensus":
        return consensus_cases()
    if claim in ("consensus_keep", "consensus_hold"):
        rule = claim.split("_")[1]
        return st.one_of(consensus_cases(), generic_cases(methods=ALL_METHODS, horizon=10.0, max_n=4)).map(
            lambda c: replace(c, reset=rule))
    if claim in ("consensus_small_gamma", "jx_le_jx0_small_gamma"):
        resets = st.sampled_from(("one", "keep"))
        return st.tuples(consensus_cases(), st.sampled_from((1.0, 0.99, 0.9, 0.5, 0.2)), resets).map(
            lambda t: replace(_small_gamma(t[0], t[1]), reset=t[2]))
    if claim == "jx_le_jstar_corollary_repaired":
        return st.one_of(corollary_cases(), generic_cases(methods=COROLLARY_METHODS, horizon=5.0))
    if claim == "jx_le_jstar_corollary":
        return st.one_of(corollary_cases(), generic_cases(methods=COROLLARY_METHODS, horizon=5.0))
    if claim == "v_nonincreasing":
        return switching_cases()
    if claim == "jx_le_jstar":
        t1, t2 = Method.THEOREM1.value, Method.THEOREM2.value
        return st.one_of(generic_cases(methods=(t1, t1, t2), horizon=4.0),
                        corollary_cases(horizon=10.0).map(
            lambda c: replace(c, method=Method.THEOREM1.value, gamma=5.0, epsilon=None, objective=None)))
    if claim == "vdot_identity":
        return generic_cases(methods=(Method.THEOREM1.value, Method.COROLLARY1.value), horizon=2.0)
    return generic_cases(methods=ALL_METHODS, horizon=3.0)


_EXAMPLE1: dict[str, tuple[tuple[Any, Design], solverlog.Trace]] = {}


def _example1_published() -> tuple[Any, Design]:
    """Example 1 with the published gains and its audited design (computed once per process; the
    audit's solver runs are replayed on every use, :mod:`gpc_verify.core.solverlog`)."""
    def make() -> tuple[Any, Design]:
        from gpc_verify.design.methods import design_for_spec
        from gpc_verify.inputs.spec import load_spec

        spec = load_spec("example:example1_published")
        return spec, design_for_spec(spec)
    return solverlog.cached(_EXAMPLE1, "example1_published", make)


@_composite
def published_gain_cases(draw: st.DrawFn, horizon: float = 20.0) -> Case:
    """Example 1's system and initial states with random connected switching sets on six
    agents (Section V: "randomly switch ... with switching interval 0.5 s")."""
    spec, design = _example1_published()
    graphs = draw(gg.graph_sets(n=6, min_size=1, max_size=4))
    dwell = 0.5
    m = int(math.ceil(horizon / dwell))
    sig = tuple(draw(st.lists(st.integers(0, len(graphs) - 1), min_size=m, max_size=m)))
    c = Case(spec.agent.A, spec.agent.B, spec.Q, Method.GIVEN.value, tuple(graphs), dwell, sig, spec.x0, horizon,
             gamma=design.gamma, K_u=design.K_u, R=design.R,
             title="Example 1, published gains (audit certificate R), random switching set")
    return replace(c, design_factory=lambda _c: _example1_published()[1])
