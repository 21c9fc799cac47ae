"""Side checks of a consensus boundary: the nonlinear adaptive system simulated either side.

Side checks (:func:`check_sides`)
---------------------------------
The nonlinear adaptive system (protocol (2), reset rule, :func:`gpc_verify.run.simulate.simulate`)
is simulated at ``threshold * (1 -/+ CHECK_OFFSET)`` (2 %) from the spec's mean plus
``CHECK_SCALE`` times its disagreement (the criterion is local). The trend is read on a window
that starts once the run's mean follows the linearization (``|Df(xbar(t)) - J_inf| <=
SETTLE_CHECK_TOL`` from then on; at ``t = 0`` for ``"constant"`` and ``"along-trajectory"``) and
lasts the number of periods in which the predicted factor ``rho^n`` reaches ``1e2`` (``1e-2``).
On the window the envelope ``D_k`` (largest disagreement in period ``k``) is fitted by
``log D_k = a + k log rho_sim``. Decay is established when ``D_last / D_first <= 1 / TREND_FACTOR``,
the last quarter's largest envelope is below the third quarter's and ``rho_sim < 1``; growth when
``D_last / D_first >= TREND_FACTOR``, the last quarter's envelope is above the third quarter's and
``rho_sim > 1``. A side agrees when the inside run decays and the outside run grows; a run that
establishes the opposite trend ``contradicts`` the reported side (the ledger's ``R1.boundary`` is
then refuted); a run that establishes neither (window too short, the horizon capped, the mean never
follows the linearization) is ``undecided``, does not agree, and leaves ``R1.boundary`` inconclusive.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from gpc_verify.core.errors import SimulationBudgetExceeded, SimulationDiverged, SimulationError
from gpc_verify.core.tolerances import SETTLE_CHECK_TOL, TREND_FACTOR
from gpc_verify.search.linearization import (
    Linearization,
    _jacobians,
    _rho_for,
    _validated_case,
    consensus_linearization,
)

__all__ = ["CHECK_CRITERION", "CHECK_OFFSET", "check_sides"]

CHECK_OFFSET = 0.02
"""The side checks simulate at ``threshold * (1 -/+ CHECK_OFFSET)``."""
CHECK_SCALE = 1e-3
"""The side checks start from the spec's mean plus ``CHECK_SCALE`` times its disagreement (local criterion)."""
WINDOW_FACTOR = 100.0
"""The window lasts the periods in which the predicted factor ``rho^n`` reaches ``WINDOW_FACTOR`` (its inverse)."""
_MAX_CHECK_INTERVALS = 20000
_MAX_MEAN_EXPONENT = 600.0
"""A side check's horizon keeps ``(max Re lambda(A) + mu) h`` below this, so that the mean stays finite."""


def _trend(t: np.ndarray, dis: np.ndarray, t_start: float, period: float) -> dict[str, Any]:
    """Envelope of the disagreement per period on ``[t_start, t_end]`` and its trend (module docstring)."""
    T = float(t[-1])
    n = int((T - t_start) // period + 1e-9)
    env = []
    for k in range(n):
        sel = (t >= t_start + k * period) & (t <= t_start + (k + 1) * period)
        if np.any(sel):
            env.append(float(np.max(dis[sel])))
    out: dict[str, Any] = {"window": [t_start, T], "periods": len(env)}
    if len(env) < 8 or min(env) <= 0:
        out.update(trend="undecided", window_factor=None, rho_sim=None, reason="fewer than 8 periods in the window")
        return out
    D = np.log(np.asarray(env))
    slope = float(np.polyfit(np.arange(len(D)), D, 1)[0])
    q = len(env) // 4
    q3, q4 = max(env[-2 * q:-q]), max(env[-q:])
    G = env[-1] / env[0]
    if G <= 1.0 / TREND_FACTOR and q4 < q3 and slope < 0:
        trend = "decay"
    elif G >= TREND_FACTOR and q4 > q3 and slope > 0:
        trend = "growth"
    else:
        trend = "undecided"
    out.update(trend=trend, window_factor=G, rho_sim=math.exp(slope), envelope_first=env[0], envelope_last=env[-1],
               envelope_q3=q3, envelope_q4=q4)
    return out


def _settle_time(case: Any, lin: Linearization, t: np.ndarray, xbar: np.ndarray) -> float | None:
    """First time after which ``Df(xbar(t))`` stays within SETTLE_CHECK_TOL of ``J_inf`` (limit linearization)."""
    if lin.kind != "limit" or lin.J_inf is None or case.f is None:
        return 0.0
    scale = max(1.0, float(np.max(np.abs(np.asarray(case.A, float)))))
    Js = _jacobians(case.f.numpy(), xbar)
    off = np.max(np.abs(Js - lin.J_inf[None]), axis=(1, 2)) > SETTLE_CHECK_TOL * scale
    if not off.any():
        return float(t[0])
    last = int(np.nonzero(off)[0][-1])
    return None if last + 1 >= len(t) else float(t[last + 1])


CHECK_CRITERION = (
    f"disagreement envelope per period on a window that starts once the mean follows the linearization "
    f"(|Df(xbar) - J_inf| <= {SETTLE_CHECK_TOL:g} x max(1, |A|)) and lasts until the predicted factor rho^n "
    f"reaches {WINDOW_FACTOR:g}; decay: last/first <= 1/{TREND_FACTOR:g}, last quarter below the third, fitted "
    f"factor < 1; growth: last/first >= {TREND_FACTOR:g}, last quarter above the third, fitted factor > 1")


def check_sides(spec: Any, parameter: str, threshold: float, side: str, *, offset: float = CHECK_OFFSET,
                scale: float = CHECK_SCALE, linearization: Linearization | None = None) -> dict[str, Any]:
    """Simulate the nonlinear adaptive system (protocol (2), reset rule) just inside and just outside.

    Values ``threshold * (1 -/+ offset)``; the initial state is the spec's mean plus ``scale``
    times its disagreement (the criterion is local). The trend is decided on a window (module
    docstring, :data:`CHECK_CRITERION`): the inside run must decay, the outside run must grow.
    The horizon is the window's start plus the periods in which the predicted factor reaches
    ``WINDOW_FACTOR`` (capped at ``_MAX_CHECK_INTERVALS`` intervals, and so that the mean of an
    unstable agent stays finite); a capped or too-short window leaves the side ``undecided``.
    """
    from gpc_verify.run.simulate import simulate
    from gpc_verify.search import cases as FC

    case = _validated_case(spec, parameter)
    lin = consensus_linearization(case, x0_samples=False)[0] if linearization is None else linearization
    rho = _rho_for(case, parameter, lin, 1.0, bool(getattr(spec.topology, "random", False)))
    below, above = threshold * (1 - offset), threshold * (1 + offset)
    inside, outside = (below, above) if side == "below" else (above, below)
    xbar = case.x0.mean(axis=0)
    x0 = xbar + scale * (case.x0 - xbar)
    A = np.asarray(case.A, float)
    rate = max(0.0, float(np.max(np.linalg.eigvals(A).real))) + case.mu
    out: dict[str, Any] = {"offset": offset, "initial_scale": scale, "linearization": lin.kind,
                           "criterion": CHECK_CRITERION}
    for label, v in (("inside", inside), ("outside", outside)):
        c = replace(case, **{parameter: float(v)}, x0=x0)
        r = rho(v)
        des = FC.case_design(c)
        period = float(c.dwell) * len(c.signal)
        lr = abs(math.log(r)) if math.isfinite(r) and r > 0 and r != 1 else 1e-3
        n_win = math.ceil(math.log(WINDOW_FACTOR) / lr) + 2
        cap = _MAX_CHECK_INTERVALS * float(c.dwell)
        if rate > 0:
            cap = min(cap, _MAX_MEAN_EXPONENT / rate)
        # the mean of a limit linearization needs a transient to follow it: guessed, then extended
        t_pre = min(float(case.horizon), 0.25 * n_win * period) if lin.kind == "limit" else 0.0
        horizon = min(t_pre + n_win * period, cap)
        entry: dict[str, Any] = {"value": float(v), "radius": r, "predicted_periods": n_win}
        t_s: float | None = None
        sim = None
        for _attempt in range(3):
            try:
                sim = simulate(c.agent(), c.Q, des, c.topology(), c.x0, horizon, samples_per_interval=4,
                               pair_weights=False, reset="one")
            except (SimulationError, SimulationDiverged, SimulationBudgetExceeded) as exc:
                entry["error"] = str(exc)
                sim = None
                break
            t_s = _settle_time(c, lin, sim.t, sim.xbar)
            if horizon >= cap or (t_s is not None and float(sim.t[-1]) - t_s >= n_win * period):
                break
            # the mean has not followed the linearization yet, or the window after it is too short
            horizon = min(2.0 * horizon if t_s is None else t_s + (n_win + 1) * period, cap)
        entry["horizon"] = horizon
        entry["horizon_capped"] = bool(horizon >= cap)
        if sim is None:
            entry.update(trend="undecided", disagreement_ratio_final=math.nan, envelope_trend=math.nan)
        else:
            d0 = max(float(sim.disagreement[0]), 1e-300)
            entry["disagreement_ratio_final"] = float(sim.disagreement[-1]) / d0
            entry["mean_follows_linearization"] = t_s is not None
            if t_s is None:
                entry.update(trend="undecided", reason="the run's mean never follows the limit linearization")
            else:
                entry.update(_trend(np.asarray(sim.t), np.asarray(sim.disagreement), t_s, period))
            q3, q4 = entry.get("envelope_q3"), entry.get("envelope_q4")
            entry["envelope_trend"] = float(q4 / q3) if q3 and q4 else math.nan
        entry["converged"] = entry["trend"] == "decay"
        entry["failed"] = entry["trend"] == "growth"
        entry["agrees"] = entry["converged"] if label == "inside" else entry["failed"]
        out[label] = entry
    out["agree"] = bool(out["inside"]["agrees"] and out["outside"]["agrees"])
    out["contradicts"] = bool(out["inside"]["failed"] or out["outside"]["converged"])
    return out
