"""Where consensus holds under the paper's reset rule: the boundary of validity of Theorems 1-2.

Criterion (periodic switching signals)
--------------------------------------
Under protocol (2) with the reset rule of Section II (``w = 1`` for a newly added edge), a
consensus state ``e = 0`` is an equilibrium of the disagreement dynamics, and near it the weights
stay ``1 + O(|e|^2)`` on every edge that is reset at least once per period (``w' `` is quadratic in
``e``). The linearization at consensus of the period map on the disagreement subspace is therefore

    M = prod_m  P^T expm((I_N (x) A_c - L_m (x) B K_u) T_m) P,

with ``P`` an orthonormal basis of ``1_N^perp (x) R^d``, ``L_m`` the Laplacian of the ``m``-th
graph of the period (weight 1 on reset edges, ``persistent_weight`` on edges present in every
graph of the period, which are never reset and keep the value reached in the transient), and
``A_c = A + Df(xbar_inf)`` for Lipschitz agents (22) (``Df`` at the settled consensus trajectory
``xbar' = A xbar + f(xbar)``; exactly ``A`` for linear agents (1)). Its spectral radius ``rho < 1``
makes consensus locally exponentially stable; ``rho > 1`` makes it unstable (only a null set of
initial states can reach it).

Non-periodic signals (``signal = "random"``): there is no period map. What is computed instead is
the geometric-mean growth factor per switching interval of the same linearization along the
realized signal, ``||Phi(h, 0)||_2^(1/K)`` over the ``K`` intervals of the horizon -- a
finite-horizon estimate of ``exp(lambda_top T_d)`` (top Lyapunov exponent); it is a diagnostic,
not a proof of stability or instability.

Under ``reset = "keep"`` no weight is reset: the consensus states form a continuum indexed by the
frozen weights, which keep growing while the disagreement persists, so a linearization at given
weights is not a criterion; :func:`boundary` refuses that variant (field ``protocol.reset``).

Search
------
The radius is sampled on a log-spaced grid of the parameter (``gamma``, ``dwell`` or
``epsilon``) over ``[lo, hi]`` (the spec's value included); every sign change of ``rho - 1``
is a bracket; the bracket nearest (in log scale) to the spec's value is bisected in log scale
until ``hi / lo - 1 <= tolerance``. The reported threshold is the bracket's geometric midpoint,
``radius_tolerance`` the largest ``|rho - 1|`` at the final bracket's ends, and ``side`` says
where consensus holds (``rho < 1``): ``below`` or ``above`` the threshold.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from .errors import DesignError, SpecError

if TYPE_CHECKING:
    from .falsify import Case

__all__ = [
    "PARAMETERS",
    "TABLE_DWELLS",
    "TABLE_TOPOLOGIES",
    "BoundaryResult",
    "boundary",
    "check_sides",
    "period_radius",
    "persistent_edges",
    "plot_boundary",
    "radius_function",
    "threshold_table",
]

PARAMETERS = ("gamma", "dwell", "epsilon")
DEFAULT_TOLERANCE = 1e-6
"""Relative width of the final bracket of the threshold (``hi / lo - 1``)."""
DEFAULT_GRID = 25
CHECK_OFFSET = 0.1
"""The side checks simulate at ``threshold * (1 -/+ CHECK_OFFSET)``."""
CHECK_SCALE = 1e-3
"""The side checks start from the spec's mean plus ``CHECK_SCALE`` times its disagreement (local criterion)."""
_MAX_CHECK_INTERVALS = 4000


@dataclass
class BoundaryResult:
    """Outcome of :func:`boundary`. ``to_json`` gives the CLI contract
    ``{parameter, threshold, tolerance, radius_at_threshold, side, samples, ...}``."""

    parameter: str
    threshold: float | None
    tolerance: float
    radius_at_threshold: float | None
    side: str | None
    samples: list[tuple[float, float]]
    value_in_spec: float
    radius_in_spec: float
    radius_tolerance: float | None = None
    crossings: list[tuple[float, float]] = field(default_factory=list)
    criterion: str = ""
    range: tuple[float, float] = (math.nan, math.nan)
    checks: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        from .verdict import jsonable

        return jsonable({
            "parameter": self.parameter, "threshold": self.threshold, "tolerance": self.tolerance,
            "radius_at_threshold": self.radius_at_threshold, "side": self.side,
            "samples": [[float(v), float(r)] for v, r in self.samples],
            "radius_tolerance": self.radius_tolerance, "value_in_spec": self.value_in_spec,
            "radius_in_spec": self.radius_in_spec, "crossings": [list(c) for c in self.crossings],
            "range": list(self.range), "criterion": self.criterion, "checks": self.checks, "notes": self.notes,
        })


# --------------------------------------------------------------------------------------
# the linearization
# --------------------------------------------------------------------------------------


def _jacobian(fn: Callable[[np.ndarray], np.ndarray], x: np.ndarray) -> np.ndarray:
    """Central-difference Jacobian of ``f`` (row-vectorized ``(N, d) -> (N, d)``) at ``x``."""
    d = x.size
    h = 1e-6 * max(1.0, float(np.max(np.abs(x))))
    X = np.vstack([x + h * np.eye(d)[j] for j in range(d)] + [x - h * np.eye(d)[j] for j in range(d)])
    FX = fn(X)
    return ((FX[:d] - FX[d:]) / (2 * h)).T


def consensus_matrix(case: Any) -> tuple[np.ndarray, str]:
    """``A_c``: ``A`` for linear agents, ``A + Df(xbar_inf)`` for Lipschitz agents (22).

    ``xbar`` solves ``xbar' = A xbar + f(xbar)`` from the mean of ``x(0)`` over the case's
    horizon; the Jacobian must have settled (``|Df(xbar(h)) - Df(xbar(h/2))| <= 1e-8``), else the
    linearization along the consensus trajectory is not periodic and a :class:`SpecError` names
    ``agent.f``.
    """
    A = np.asarray(case.A, float)
    if case.f is None:
        return A, "A (linear agents (1))"
    fn = case.f.numpy()
    xb0 = np.asarray(case.x0, float).mean(axis=0)
    sol = solve_ivp(lambda t, y: A @ y + fn(y[None, :])[0], (0.0, float(case.horizon)), xb0,
                    t_eval=[case.horizon / 2, case.horizon], rtol=1e-10, atol=1e-12, method="DOP853")
    if sol.status < 0 or not np.all(np.isfinite(sol.y)):
        raise SpecError("agent.f", "the consensus trajectory xbar' = A xbar + f(xbar) could not be integrated")
    J1 = _jacobian(fn, sol.y[:, 0])
    J2 = _jacobian(fn, sol.y[:, 1])
    if np.max(np.abs(J2 - J1)) > 1e-8 * max(1.0, float(np.max(np.abs(A)))):
        raise SpecError("agent.f", "the Jacobian of f along the consensus trajectory does not settle on the "
                                   "horizon: the linearization at consensus is not periodic")
    return A + J2, "A + Df(xbar_inf) (Lipschitz agents (22); Df settled on the consensus trajectory)"


def persistent_edges(case: Any) -> list[tuple[int, int]]:
    """Edges present in every graph the signal visits (never reset under the rule 'one')."""
    return sorted(set.intersection(*[set(case.graphs[int(s)]) for s in set(case.signal)]))


def _interval_laplacians(case: Any, persistent_weight: float) -> list[np.ndarray]:
    """Laplacians of one period at the linearization: 1 on reset edges, ``persistent_weight`` on
    edges present in every graph of the period (never reset)."""
    sig = [int(s) for s in case.signal]
    always = set.intersection(*[set(case.graphs[s]) for s in set(sig)])
    out = []
    for s in sig:
        L = np.zeros((case.n, case.n))
        for (i, k) in case.graphs[s]:
            w = persistent_weight if (i, k) in always else 1.0
            L[i, i] += w
            L[k, k] += w
            L[i, k] -= w
            L[k, i] -= w
        out.append(L)
    return out


def period_radius(case: Any, design: Any, *, persistent_weight: float = 1.0, random_signal: bool = False,
                  A_c: np.ndarray | None = None) -> float:
    """Spectral radius of the period map's linearization at consensus (see module docstring).

    For ``random_signal`` the geometric-mean growth per interval ``||Phi||_2^(1/K)`` over the
    case's realized signal is returned instead.
    """
    N, d = case.n, case.d
    Ac = consensus_matrix(case)[0] if A_c is None else A_c
    BK = np.asarray(case.B, float) @ np.asarray(design.K_u, float)
    U = sla.null_space(np.ones((1, N)))
    P = np.kron(U, np.eye(d))
    Ls = _interval_laplacians(case, persistent_weight)
    cache: dict[int, np.ndarray] = {}
    M = np.eye((N - 1) * d)
    log_norm = 0.0
    for m, s in enumerate(case.signal):
        key = int(s)
        if key not in cache:
            Acl = np.kron(np.eye(N), Ac) - np.kron(Ls[m], BK)
            cache[key] = P.T @ sla.expm(Acl * float(case.dwell)) @ P
        M = cache[key] @ M
        if random_signal:
            nrm = float(np.linalg.norm(M, 2))
            if nrm > 0:
                log_norm += math.log(nrm)
                M = M / nrm
    if random_signal:
        return float(math.exp(log_norm / max(1, len(case.signal))))
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def radius_function(spec: Any, parameter: str, *, persistent_weight: float = 1.0
                    ) -> tuple[Callable[[float], float], float, Any, str]:
    """``(rho(value), value_in_spec, case, criterion)`` for a validated spec.

    Raises
    ------
    SpecError
        naming the field: unknown parameter, a parameter the spec's design method does not have,
        ``protocol.reset = "keep"``, or a spec that cannot be simulated.
    """
    from .falsify import case_design, case_from_spec

    if parameter not in PARAMETERS:
        raise SpecError("--parameter", f"must be one of {list(PARAMETERS)}, got {parameter!r}")
    if getattr(spec, "reset", "one") != "one":
        raise SpecError("protocol.reset", "boundary is computed for the reset rule 'one' (Section II); under "
                                          "'keep' the consensus states form a continuum of frozen weights")
    case = case_from_spec(spec)
    if case.method == "given":
        raise SpecError("design.method", "boundary needs a design method with a parameter (theorem1/2, "
                                         "corollary1/2), got 'given'")
    if parameter == "gamma" and case.method not in ("theorem1", "theorem2"):
        raise SpecError("design.gamma", f"parameter gamma needs method theorem1 or theorem2 (for {case.method!r} "
                                        f"gamma is an output of the LMI); use epsilon")
    if parameter == "epsilon" and case.method not in ("corollary1", "corollary2"):
        raise SpecError("design.epsilon", f"parameter epsilon needs method corollary1 or corollary2, got "
                                          f"{case.method!r}")
    if len(case.graphs) < 1 or len(case.signal) < 1:
        raise SpecError("topology.signal", "must visit at least one graph")
    random_signal = bool(getattr(spec.topology, "random", False))
    A_c, how = consensus_matrix(case)
    value = {"gamma": case.gamma, "dwell": case.dwell, "epsilon": case.epsilon}[parameter]
    assert value is not None
    kind = ("geometric-mean growth per switching interval of the linearization at consensus along the realized "
            "(non-periodic) signal, ||Phi(h,0)||^(1/K)" if random_signal else
            "spectral radius of the linearization at consensus of the period map on the disagreement subspace")
    criterion = (f"{kind}; reset rule 'one' (weight 1 on reset edges, {persistent_weight:g} on edges never "
                 f"reset); A_c = {how}")

    def rho(v: float) -> float:
        c = _with_parameter(case, parameter, float(v))
        try:
            des = case_design(c)
        except (DesignError, SpecError, np.linalg.LinAlgError):
            return math.nan
        if not des.ok:
            return math.nan
        return period_radius(c, des, persistent_weight=persistent_weight, random_signal=random_signal, A_c=A_c)

    return rho, float(value), case, criterion


# --------------------------------------------------------------------------------------
# the search
# --------------------------------------------------------------------------------------


def _with_parameter(case: Case, parameter: str, value: float) -> Case:
    """``case`` with the searched parameter (gamma, dwell or epsilon) set to ``value``."""
    if parameter == "gamma":
        return replace(case, gamma=value)
    if parameter == "epsilon":
        return replace(case, epsilon=value)
    if parameter == "dwell":
        return replace(case, dwell=value)
    raise SpecError("--parameter", f"must be gamma, dwell or epsilon, got {parameter!r}")


def boundary(spec: Any, parameter: str, lo: float | None = None, hi: float | None = None, *,
             tolerance: float = DEFAULT_TOLERANCE, n_grid: int = DEFAULT_GRID, persistent_weight: float = 1.0,
             check: bool = False, check_offset: float = CHECK_OFFSET) -> BoundaryResult:
    """The threshold of ``parameter`` where the consensus criterion crosses 1 (Theorems 1-2 fail beyond it).

    Parameters
    ----------
    spec : Spec
        A validated spec that can be simulated (``[topology]``, ``[initial]``, ``[simulation]``).
    parameter : {"gamma", "dwell", "epsilon"}
        ``gamma`` for Theorem 1/2 designs, ``epsilon`` for Corollary 1/2 designs, ``dwell`` for all.
    lo, hi : float, optional
        Search range (default: the spec's value / 100 and * 100).
    tolerance : float
        Relative width of the final bracket (``hi / lo - 1 <= tolerance``).
    n_grid : int
        Log-spaced samples of the initial scan (the spec's value is added).
    check : bool
        Also simulate the nonlinear adaptive system just inside and just outside the threshold
        (:func:`check_sides`).

    Raises
    ------
    SpecError
        Bad parameter or range (field named: ``--parameter``, ``--range``, ``design.*``,
        ``protocol.reset``, ``agent.f``).
    """
    rho, value, case, criterion = radius_function(spec, parameter, persistent_weight=persistent_weight)
    lo = value / 100.0 if lo is None else float(lo)
    hi = value * 100.0 if hi is None else float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise SpecError("--range", f"must be 0 < LO < HI, got {lo!r} {hi!r}")
    if not (0 < tolerance < 1):
        raise SpecError("--tolerance", f"must be in (0, 1), got {tolerance!r}")
    grid = sorted(set(np.geomspace(lo, hi, max(3, int(n_grid))).tolist() + ([value] if lo <= value <= hi else [])))
    samples = [(float(v), rho(v)) for v in grid]
    good = [(v, r) for v, r in samples if math.isfinite(r)]
    r_spec = rho(value)
    notes: list[str] = []
    if len(good) < len(samples):
        notes.append(f"{len(samples) - len(good)} grid values have no valid design (radius nan, skipped)")
    brackets = [(a, b) for a, b in itertools.pairwise(good) if (a[1] - 1.0) * (b[1] - 1.0) < 0 or a[1] == 1.0]
    persistent = persistent_edges(case)
    if persistent:
        notes.append(f"edges {[(i + 1, k + 1) for i, k in persistent]} are in every graph of the period and are "
                     f"never reset: the radius uses their weight = {persistent_weight:g}, but at a consensus "
                     f"point they keep the value reached in the transient, so the radius is not a criterion "
                     f"for these edges' weights")
    res = BoundaryResult(parameter, None, tolerance, None, None, samples, value, r_spec, criterion=criterion,
                         range=(lo, hi), notes=notes)
    if not brackets:
        where = ("everywhere" if good and all(r < 1 for _, r in good) else
                 "nowhere" if good and all(r > 1 for _, r in good) else "undecided")
        res.notes.append(f"no crossing of radius 1 in [{lo:g}, {hi:g}]: the criterion holds {where} on the grid")
        return res
    lv = math.log(value)
    a, b = min(brackets, key=lambda ab: min(abs(math.log(ab[0][0]) - lv), abs(math.log(ab[1][0]) - lv)))
    (x0, r0), (x1, r1) = a, b
    for _ in range(200):
        if x1 / x0 - 1.0 <= tolerance:
            break
        xm = math.sqrt(x0 * x1)
        rm = rho(xm)
        if not math.isfinite(rm):
            res.notes.append(f"bisection stopped: no valid design at {xm:g}")
            break
        if (rm - 1.0) * (r0 - 1.0) <= 0:
            x1, r1 = xm, rm
        else:
            x0, r0 = xm, rm
    thr = math.sqrt(x0 * x1)
    res.threshold = thr
    res.radius_at_threshold = rho(thr)
    res.radius_tolerance = max(abs(r0 - 1.0), abs(r1 - 1.0))
    res.side = "below" if r0 < 1.0 else "above"
    res.crossings = [(float(p[0][0]), float(p[1][0])) for p in brackets]
    if len(brackets) > 1:
        res.notes.append(f"{len(brackets)} crossings on the grid; the one nearest the spec's value is reported")
    if check:
        res.checks = check_sides(spec, parameter, thr, res.side, offset=check_offset)
    return res


def check_sides(spec: Any, parameter: str, threshold: float, side: str, *, offset: float = CHECK_OFFSET,
                scale: float = CHECK_SCALE) -> dict[str, Any]:
    """Simulate the nonlinear adaptive system (protocol (2), reset rule) just inside and just outside.

    Values ``threshold * (1 -/+ offset)``; the initial state is the spec's mean plus ``scale``
    times its disagreement (the criterion is local). The horizon is long enough for the predicted
    factor ``rho^n`` to reach ``1e-2`` inside and ``1e2`` outside (capped at 4000 intervals).
    Inside must converge (final disagreement <= 1e-2 x initial); outside must fail (final
    disagreement > 1e-2 x initial and a non-decaying envelope, as in ``falsify``'s consensus claim).
    """
    from . import falsify as F
    from .simulate import simulate

    rho, _, case, _ = radius_function(spec, parameter)
    below, above = threshold * (1 - offset), threshold * (1 + offset)
    inside, outside = (below, above) if side == "below" else (above, below)
    xbar = case.x0.mean(axis=0)
    x0 = xbar + scale * (case.x0 - xbar)
    out: dict[str, Any] = {"offset": offset, "initial_scale": scale}
    for label, v in (("inside", inside), ("outside", outside)):
        c = replace(case, **{parameter: float(v)}, x0=x0)
        r = rho(v)
        des = F.case_design(c)
        period = float(c.dwell) * len(c.signal)
        lr = abs(math.log(r)) if math.isfinite(r) and r > 0 and r != 1 else 1e-3
        n_per = math.ceil(math.log(100.0) / lr) + 2
        horizon = min(n_per * period, _MAX_CHECK_INTERVALS * float(c.dwell))
        sim = simulate(c.agent(), c.Q, des, c.topology(), c.x0, horizon, samples_per_interval=4,
                       pair_weights=False, reset="one")
        d0 = max(float(sim.disagreement[0]), 1e-300)
        ratio = float(sim.disagreement[-1]) / d0
        T = float(sim.t[-1])
        w2 = sim.disagreement[sim.t >= 0.75 * T]
        w1 = sim.disagreement[(sim.t >= 0.5 * T) & (sim.t < 0.75 * T)]
        trend = float(np.max(w2) / max(float(np.max(w1)), 1e-300))
        converged = ratio <= F.CONSENSUS_THRESHOLD
        failed = (not converged) and trend >= F.NON_DECAY_RATIO
        agrees = converged if label == "inside" else failed
        out[label] = {"value": float(v), "radius": r, "horizon": horizon, "disagreement_ratio_final": ratio,
                      "envelope_trend": trend, "converged": converged, "failed": failed, "agrees": agrees}
    out["agree"] = bool(out["inside"]["agrees"] and out["outside"]["agrees"])
    return out


def plot_boundary(res: BoundaryResult, path: str | Path, title: str = "") -> Path:
    """Radius vs parameter (log axis), radius 1 and the threshold marked; written as PNG or SVG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    xs = [v for v, r in res.samples if math.isfinite(r)]
    ys = [r for v, r in res.samples if math.isfinite(r)]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.semilogx(xs, ys, "o-", ms=3, label="radius")
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="radius 1")
    ax.axvline(res.value_in_spec, color="tab:gray", lw=0.8, ls=":", label=f"spec: {res.value_in_spec:g}")
    if res.threshold is not None:
        ax.axvline(res.threshold, color="tab:red", lw=1.2,
                   label=f"threshold {res.threshold:.6g} (consensus {res.side})")
    ax.set_xlabel(res.parameter)
    ax.set_ylabel("radius of the linearized period map")
    ax.set_title(title or f"consensus boundary in {res.parameter}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(p)
    plt.close(fig)
    return p


def threshold_table(spec: Any, dwells: list[float], graph_sets: list[tuple[str, Any]] | None = None,
                    lo: float | None = None, hi: float | None = None,
                    tolerance: float = 1e-4) -> list[dict[str, Any]]:
    """The gamma (Theorem 1/2) or epsilon (Corollary 1/2) threshold for several dwell times and
    topologies: rows ``{topology, n, dwell, parameter, threshold, side, persistent_edges}``.

    ``graph_sets`` are ``(name, graphs)`` with 0-based edges (``None``: the spec's); a set on a
    different number of agents gets the initial state ``x_i = (i - (N-1)/2) 1_d`` (only the mean
    matters for linear agents). A threshold that moves with the dwell time or the topology
    means the design parameter that guarantees consensus under the reset rule depends on them.
    """
    from .spec import parse_spec

    parameter = "gamma" if spec.design.method in ("theorem1", "theorem2") else "epsilon"
    rows = []
    d = int(spec.agent.A.shape[0])
    for name, graphs in (graph_sets or [("spec", None)]):
        for dw in dwells:
            doc = {k: (dict(v) if isinstance(v, dict) else v) for k, v in spec.raw.items()}
            doc["topology"] = dict(doc["topology"])
            doc["topology"]["dwell"] = float(dw)
            if graphs is not None:
                n = 1 + max(max(e) for g in graphs for e in g)
                doc["topology"]["graphs"] = [[[i + 1, k + 1] for i, k in g] for g in graphs]
                doc["topology"]["signal"] = list(range(len(graphs)))
                if n != len(doc["initial"]["x0"]):
                    doc["initial"] = {"x0": [[float(i - (n - 1) / 2)] * d for i in range(n)]}
            s = parse_spec(doc)
            r = boundary(s, parameter, lo, hi, tolerance=tolerance, n_grid=15)
            from .falsify import case_from_spec

            n_agents = s.topology.n if s.topology is not None else n
            rows.append({"topology": name, "n": int(n_agents), "dwell": float(dw), "parameter": parameter,
                         "threshold": r.threshold, "side": r.side, "radius_at_threshold": r.radius_at_threshold,
                         "persistent_edges": len(persistent_edges(case_from_spec(s)))})
    return rows


#: Topologies with no persistent edge (every edge is reset once per period), used to show how the
#: threshold moves: the spec's two edge-disjoint paths on 4 agents commute (their Laplacians sum
#: to the complete graph's), the others do not.
TABLE_TOPOLOGIES: list[tuple[str, Any]] = [
    ("spec's graphs", None),
    ("N=4: P4 {12,23,34}, star {12,13,14}, P4 {13,34,24}", [[(0, 1), (1, 2), (2, 3)], [(0, 1), (0, 2), (0, 3)],
                                                            [(0, 2), (2, 3), (1, 3)]]),
    ("N=5: edge-disjoint paths 1-2-3-4-5, 1-3-5-2-4", [[(0, 1), (1, 2), (2, 3), (3, 4)],
                                                      [(0, 2), (2, 4), (1, 4), (1, 3)]]),
    ("N=6: edge-disjoint paths 1-..-6, 1-3-5-2-6-4", [[(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)],
                                                     [(0, 2), (2, 4), (1, 4), (1, 5), (3, 5)]]),
]
TABLE_DWELLS = [0.05, 0.2, 1.0, 5.0]
