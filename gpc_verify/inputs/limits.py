"""Resource limits checked before any work starts (design, simulation).

A spec can ask for unbounded work without being malformed: ``horizon = 1e9`` with
``dwell = 0.5`` is two billion switching intervals of protocol (2), ``dwell = 1e-12`` is as
many integration breakpoints, a thousand agents with pair weights is half a million ODE
states. The estimates here are computed from the spec alone (no solver is run) and compared
with limits whose defaults fit a laptop; exceeding one is bad input (exit status 2) with a
message naming the spec field and the limit, and the limit can be raised from the command
line (``--max-intervals``, ``--max-memory``, ``--max-steps``, ``--max-agents``).

Estimates
---------
* switching intervals: ``ceil(horizon / T_d)`` -- the simulation integrates every interval
  ``[t_m, t_{m+1})`` of Section II.A separately (switching instants are breakpoints);
* recorded trajectory: ``(samples_per_interval + 1)`` samples per interval of the state
  ``(xbar, E, w, accumulators)`` of size ``d + N d + P + 3`` (``P`` the tracked weights: the
  edges of the union of the switching set, as ``simulate`` runs by default, or
  ``N (N - 1) / 2`` with pair weights, the ``w_ik`` of eq. (2) for every pair), plus the derived arrays (``x``, ``w``,
  ``J``, ``V``), at 8 bytes per number;
* integrator steps: a lower estimate, at least one step per interval and one per
  ``0.5 / rho`` time units, ``rho`` a bound on the open-loop rate ``||A||_2 + mu``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from gpc_verify.core.errors import SpecError

SAMPLES_PER_INTERVAL = 20
"""Samples per switching interval recorded by :func:`gpc_verify.run.simulate.simulate` (its default)."""

MAX_SPEC_BYTES = 2 * 2**20
"""Largest spec file read (a spec is a few kilobytes, 10,000 agents' ``x0`` about 1 MB; a bigger
file is refused unread: parsing 8 MB of TOML alone takes tens of seconds)."""


@dataclass(frozen=True)
class Limits:
    """Limits on the work one command may start.

    Attributes
    ----------
    max_intervals : int
        Switching intervals ``ceil(horizon / dwell)`` of one simulation (also the longest
        ``signal = "random"`` drawn when a spec is read).
    max_memory : int
        Bytes of the recorded trajectory of one simulation.
    max_steps : int
        Integrator steps (lower estimate) of one simulation.
    max_agents : int
        Agents ``N`` (nodes of the switching set).
    max_dim : int
        State dimension ``d`` (size of ``A``): the LMIs of Theorems 1-2 have ``d (d + 1) / 2``
        unknowns.
    max_graphs : int
        Graphs in the switching set.
    """

    max_intervals: int = 200_000
    max_memory: int = 1_000_000_000
    max_steps: int = 20_000_000
    max_agents: int = 10_000
    max_dim: int = 64
    max_graphs: int = 1_000

    def updated(self, **overrides: Any) -> Limits:
        """A copy with the given limits replaced (``None`` values are ignored)."""
        return replace(self, **{k: v for k, v in overrides.items() if v is not None})


DEFAULT = Limits()


@dataclass(frozen=True)
class Estimate:
    """Work a simulation would do (computed from the spec, nothing is run)."""

    intervals: int
    samples: int
    state_size: int
    memory_bytes: int
    steps: int

    def to_json(self) -> dict[str, int]:
        return {"intervals": self.intervals, "samples": self.samples, "state_size": self.state_size,
                "memory_bytes": self.memory_bytes, "steps": self.steps}


def n_intervals(horizon: float, dwell: float) -> int:
    """``ceil(horizon / dwell)`` without building anything (saturates at ``10**30``)."""
    ratio = horizon / dwell
    if not math.isfinite(ratio) or ratio > 1e30:
        return 10**30
    return max(1, math.ceil(ratio - 1e-12 * max(1.0, ratio)))


def check_interval_count(horizon: float, dwell: float, limits: Limits = DEFAULT) -> int:
    """Raise :class:`SpecError` naming ``simulation.horizon`` when the interval count exceeds the limit."""
    m = n_intervals(horizon, dwell)
    if m > limits.max_intervals:
        field = "topology.dwell" if dwell < 1e-6 else "simulation.horizon"
        raise SpecError(field, f"horizon {horizon:g} / dwell {dwell:g} = {float(m):.3g} switching intervals "
                        f"exceed the limit {limits.max_intervals} (raise it with --max-intervals)")
    return m


def _fmt_bytes(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000
    raise AssertionError("unreachable")


def estimate(spec: Any, *, samples_per_interval: int = SAMPLES_PER_INTERVAL, pair_weights: bool = False) -> Estimate:
    """Estimate the simulation of a validated spec (see the module docstring for the formulas).

    ``pair_weights`` as in :func:`gpc_verify.run.simulate.simulate`: by default (as ``simulate`` runs)
    only the weights of the union of the switching set's edges are states, else every pair's."""
    spec.require_simulation()
    topo = spec.topology
    N, d = int(spec.x0.shape[0]), int(spec.agent.d)
    m = n_intervals(float(spec.horizon), float(topo.dwell))
    P = N * (N - 1) // 2 if pair_weights else len({e for g in topo.graphs for e in g})
    ny = d + N * d + P + 3
    samples = m * (samples_per_interval + 1)
    # the sampled state, and its derived copies x (N d), w (P) and the scalar series (~8)
    per_sample = ny + N * d + P + 8
    memory = 8 * samples * per_sample
    import numpy as np

    A = np.asarray(spec.agent.A, float)
    with np.errstate(over="ignore", invalid="ignore"):
        rho = float(np.linalg.norm(A, 2)) + float(spec.agent.mu)
        rate = float(spec.horizon) * rho / 0.5
    # ||A|| near the float range (A = [[1e308]]) makes the estimate overflow: any limit refuses it
    steps_rate = (math.ceil(rate) if rate < 1e18 else 10**18) if rho > 0 else 0
    steps = max(m, steps_rate)
    return Estimate(m, samples, ny, memory, steps)


def check_design(spec: Any, limits: Limits = DEFAULT) -> None:
    """Raise :class:`SpecError` when the design problem exceeds the limits (before any solver runs)."""
    d = int(spec.agent.d)
    if d > limits.max_dim:
        raise SpecError("agent.A", f"state dimension {d} exceeds the limit {limits.max_dim} "
                        "(raise it with --max-dim)")


def check_simulation(spec: Any, limits: Limits = DEFAULT, *, samples_per_interval: int = SAMPLES_PER_INTERVAL,
                     pair_weights: bool = False) -> Estimate:
    """Raise :class:`SpecError` naming the field and the limit when the simulation of ``spec``
    would exceed one; return the estimate otherwise."""
    check_design(spec, limits)
    spec.require_simulation()
    N = int(spec.x0.shape[0])
    if N > limits.max_agents:
        raise SpecError("initial.x0", f"{N} agents exceed the limit {limits.max_agents} (raise it with --max-agents)")
    check_interval_count(float(spec.horizon), float(spec.topology.dwell), limits)
    est = estimate(spec, samples_per_interval=samples_per_interval, pair_weights=pair_weights)
    if est.memory_bytes > limits.max_memory:
        raise SpecError("simulation.horizon", "the recorded trajectory would take about "
                        f"{_fmt_bytes(est.memory_bytes)} "
                        f"({est.samples} samples x {est.state_size} states over {est.intervals} switching "
                        f"intervals of {N} agents), over the limit {_fmt_bytes(limits.max_memory)} "
                        "(raise it with --max-memory, or shorten the horizon)")
    if est.steps > limits.max_steps:
        raise SpecError("simulation.horizon", f"at least {est.steps:.3g} integrator steps (horizon x ||A|| + mu "
                        f"/ 0.5) exceed the limit {limits.max_steps} (raise it with --max-steps)")
    return est


def parse_size(text: str) -> int:
    """``"2G"``, ``"500M"``, ``"1e9"`` -> bytes (for ``--max-memory``)."""
    t = text.strip().upper().removesuffix("B")
    mult = {"K": 10**3, "M": 10**6, "G": 10**9, "T": 10**12}
    factor = 1
    if t and t[-1] in mult:
        factor = mult[t[-1]]
        t = t[:-1]
    try:
        v = float(t)
    except ValueError:
        raise ValueError(f"not a size: {text!r} (use e.g. 500M, 2G)") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"size must be > 0, got {text!r}")
    return int(v * factor)
