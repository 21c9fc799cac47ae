"""Where consensus holds under the paper's reset rule: the boundary of validity of Theorems 1-2.

The criterion is the radius of the linearization at consensus of the period map on the
disagreement subspace (master stability function; :mod:`gpc_verify.search.linearization`):
``rho < 1`` makes consensus locally exponentially stable, ``rho > 1`` unstable. This module
searches the value of a design parameter where ``rho`` crosses 1 (:func:`boundary`), plots
the radius (:func:`plot_boundary`) and tabulates the threshold over dwell times and topologies
(:func:`threshold_table`); :mod:`gpc_verify.search.side_checks` confirms a threshold by
simulating the nonlinear adaptive system either side of it.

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.core.tolerances import ALONG_AGREEMENT, BOUNDARY_BRACKET_RTOL, SAME_RADIUS_RTOL
from gpc_verify.inputs.method import RICCATI_METHODS
from gpc_verify.search.linearization import (
    _rho_for,
    _validated_case,
    consensus_linearization,
    persistent_edges,
    radius_function,
)
from gpc_verify.search.side_checks import CHECK_OFFSET, check_sides

__all__ = [
    "TABLE_DWELLS",
    "TABLE_TOPOLOGIES",
    "BoundaryResult",
    "boundary",
    "plot_boundary",
    "threshold_table",
]

DEFAULT_GRID = 25


@dataclass
class BoundaryResult:
    """Outcome of :func:`boundary`. ``to_json`` gives the CLI contract
    ``{parameter, threshold, tolerance, radius_at_threshold, side, samples, linearization, ...}``."""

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
    linearization: str = "constant"
    synchronous: dict[str, Any] = field(default_factory=dict)
    x0_dependent: bool = False
    x0_samples: list[dict[str, Any]] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        from gpc_verify.core.verdict import jsonable

        return jsonable({
            "parameter": self.parameter, "threshold": self.threshold, "tolerance": self.tolerance,
            "radius_at_threshold": self.radius_at_threshold, "side": self.side,
            "samples": [[float(v), float(r)] for v, r in self.samples],
            "radius_tolerance": self.radius_tolerance, "value_in_spec": self.value_in_spec,
            "radius_in_spec": self.radius_in_spec, "crossings": [list(c) for c in self.crossings],
            "range": list(self.range), "criterion": self.criterion, "linearization": self.linearization,
            "synchronous_trajectory": self.synchronous, "x0_dependent": self.x0_dependent,
            "x0_samples": self.x0_samples, "checks": self.checks, "notes": self.notes,
        })


@dataclass
class _Search:
    samples: list[tuple[float, float]]
    brackets: list[tuple[tuple[float, float], tuple[float, float]]]
    threshold: float | None = None
    radius_at_threshold: float | None = None
    radius_tolerance: float | None = None
    side: str | None = None
    notes: list[str] = field(default_factory=list)


def _search(rho: Callable[[float], float], value: float, lo: float, hi: float, tolerance: float,
            n_grid: int) -> _Search:
    """Grid scan of ``rho - 1`` over ``[lo, hi]`` and log-bisection of the bracket nearest ``value``."""
    grid = sorted(set(np.geomspace(lo, hi, max(3, int(n_grid))).tolist() + ([value] if lo <= value <= hi else [])))
    samples = [(float(v), rho(v)) for v in grid]
    good = [(v, r) for v, r in samples if math.isfinite(r)]
    out = _Search(samples, [(a, b) for a, b in itertools.pairwise(good)
                            if (a[1] - 1.0) * (b[1] - 1.0) < 0 or a[1] == 1.0])
    if len(good) < len(samples):
        out.notes.append(f"{len(samples) - len(good)} grid values have no valid design (radius nan, skipped)")
    if not out.brackets:
        where = ("everywhere" if good and all(r < 1 for _, r in good) else
                 "nowhere" if good and all(r > 1 for _, r in good) else "undecided")
        out.notes.append(f"no crossing of radius 1 in [{lo:g}, {hi:g}]: the criterion holds {where} on the grid")
        return out
    lv = math.log(value)
    a, b = min(out.brackets, key=lambda ab: min(abs(math.log(ab[0][0]) - lv), abs(math.log(ab[1][0]) - lv)))
    (x0, r0), (x1, r1) = a, b
    for _ in range(200):
        if x1 / x0 - 1.0 <= tolerance:
            break
        xm = math.sqrt(x0 * x1)
        rm = rho(xm)
        if not math.isfinite(rm):
            out.notes.append(f"bisection stopped: no valid design at {xm:g}")
            break
        if (rm - 1.0) * (r0 - 1.0) <= 0:
            x1, r1 = xm, rm
        else:
            x0, r0 = xm, rm
    out.threshold = math.sqrt(x0 * x1)
    out.radius_at_threshold = rho(out.threshold)
    out.radius_tolerance = max(abs(r0 - 1.0), abs(r1 - 1.0))
    out.side = "below" if r0 < 1.0 else "above"
    if len(out.brackets) > 1:
        out.notes.append(f"{len(out.brackets)} crossings on the grid; the one nearest the spec's value is reported")
    return out




def same_attractor(r_other: float, r_run: float, kind_run: str, kind_other: str) -> bool:
    """Whether a shifted start's radius ``r_other`` is the simulated run's ``r_run`` (same attractor).

    Relative distance at most :data:`ALONG_AGREEMENT` when either linearization is the
    finite-horizon along-trajectory estimate, else :data:`SAME_RADIUS_RTOL`; a non-finite
    radius is never the same."""
    rel = ALONG_AGREEMENT if "along-trajectory" in (kind_run, kind_other) else SAME_RADIUS_RTOL
    return (math.isfinite(r_other) and math.isfinite(r_run)
            and abs(r_other - r_run) <= rel * max(abs(r_run), 1e-300))


def boundary(spec: Any, parameter: str, lo: float | None = None, hi: float | None = None, *,
             tolerance: float = BOUNDARY_BRACKET_RTOL, n_grid: int = DEFAULT_GRID, persistent_weight: float = 1.0,
             check: bool = False, check_offset: float = CHECK_OFFSET) -> BoundaryResult:
    """The threshold of ``parameter`` where the consensus criterion crosses 1 (Theorems 1-2 fail beyond it).

    The linear part is the one along the synchronous trajectory the simulated run follows
    (:func:`consensus_linearization`; ``BoundaryResult.linearization`` names it).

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
        (:func:`check_sides`, at ``threshold * (1 -/+ check_offset)``).

    Raises
    ------
    SpecError
        Bad parameter or range (field named: ``--parameter``, ``--range``, ``design.*``,
        ``protocol.reset``, ``agent.f``).
    """
    case = _validated_case(spec, parameter)
    value = {"gamma": case.gamma, "dwell": case.dwell, "epsilon": case.epsilon}[parameter]
    assert value is not None
    lo = value / 100.0 if lo is None else float(lo)
    hi = value * 100.0 if hi is None else float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise SpecError("--range", f"must be 0 < LO < HI, got {lo!r} {hi!r}")
    if not (0 < tolerance < 1):
        raise SpecError("--tolerance", f"must be in (0, 1), got {tolerance!r}")
    lin, x0_lins = consensus_linearization(case)
    rho, value, case, criterion = radius_function(spec, parameter, persistent_weight=persistent_weight,
                                                  linearization=lin)
    random_signal = bool(getattr(spec.topology, "random", False))
    found = _search(rho, value, lo, hi, tolerance, n_grid)
    r_spec = rho(value)
    notes = list(found.notes)
    persistent = persistent_edges(case)
    if persistent:
        notes.append(f"edges {[(i + 1, k + 1) for i, k in persistent]} are in every graph of the period and are "
                     f"never reset: the radius uses their weight = {persistent_weight:g}, but at a consensus "
                     f"point they keep the value reached in the transient, so the radius is not a criterion "
                     f"for these edges' weights")
    if lin.kind == "limit" and lin.details.get("trajectory") == "leaves every compact set":
        notes.append("the synchronous trajectory of the simulated run leaves every compact set and Df has a limit "
                     "along it: the limit linearization A + lim Df is used (not A + Df(mean(x0)))")
    if lin.kind == "along-trajectory":
        notes.append("Df has no limit along the synchronous trajectory: the radius is a finite-horizon estimate "
                     "of the transverse growth per period (a diagnostic, not a proof)")
    res = BoundaryResult(parameter, found.threshold, tolerance, found.radius_at_threshold, found.side,
                         found.samples, value, r_spec, radius_tolerance=found.radius_tolerance,
                         crossings=[(float(p[0][0]), float(p[1][0])) for p in found.brackets],
                         criterion=criterion, range=(lo, hi), notes=notes, linearization=lin.kind,
                         synchronous={"linearization": lin.kind, "description": lin.description, **lin.details})
    for other in x0_lins:
        if other.kind == "undetermined":
            res.x0_samples.append({"start": other.details.get("start"), "linearization": other.kind,
                                   "trajectory": other.details.get("trajectory"), "radius_in_spec": None,
                                   "same_as_run": None})
            continue
        rho_k = _rho_for(case, parameter, other, persistent_weight, random_signal)
        r_k = rho_k(value)
        same = same_attractor(r_k, r_spec, lin.kind, other.kind)
        entry: dict[str, Any] = {"start": other.details.get("start"), "linearization": other.kind,
                                 "trajectory": other.details.get("trajectory"),
                                 "Df_limit": other.details.get("Df_limit"), "radius_in_spec": r_k,
                                 "same_as_run": bool(same)}
        if not same:
            alt = _search(rho_k, value, lo, hi, tolerance, n_grid)
            entry.update(threshold=alt.threshold, side=alt.side, radius_at_threshold=alt.radius_at_threshold)
        res.x0_samples.append(entry)
    if any(e["same_as_run"] is False for e in res.x0_samples):
        res.x0_dependent = True
        res.notes.append("x0-dependent: the agent's trajectories from shifted means reach synchronous trajectories "
                         "with another linearization (several attractors on the consensus manifold); the threshold "
                         "reported is the one of the simulated run's trajectory, the others are in x0_samples")
    if check and found.threshold is not None and found.side is not None:
        res.checks = check_sides(spec, parameter, found.threshold, found.side, offset=check_offset,
                                 linearization=lin)
    return res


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
    from gpc_verify.inputs.spec import parse_spec

    parameter = "gamma" if spec.design.method in RICCATI_METHODS else "epsilon"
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
            from gpc_verify.search.cases import case_from_spec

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
