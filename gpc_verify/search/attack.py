"""Attack a user's own system: ``gpc-verify falsify --spec SPEC --claim CLAIM``.

The agent, the cost, the design and the switching set of the spec stay fixed; the search runs over
what the paper's conclusions quantify over: the switching signal (any order of the spec's graphs,
dwell time ``>=`` the spec's ``topology.dwell``) and the initial state ``x0``. The search is the
falsifier's (:func:`gpc_verify.search.falsify.falsify`: hypothesis generation with ``target(-margin)``,
then confirmation of the best case with the CLI's settings and at twice the horizon for the
consensus claims); the optimizer phase, which also moves the design parameter, is not used. A
confirmed counterexample is written as a spec file that ``gpc-verify check`` and ``simulate``
re-decide.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from hypothesis import strategies as st

from gpc_verify.core.errors import SpecError

if TYPE_CHECKING:
    from gpc_verify.search.cases import Case

__all__ = ["DEFAULT_HORIZON", "MAX_SIGNAL", "base_case", "check_claim", "falsify_spec", "spec_space"]

DEFAULT_HORIZON = 20.0
"""Horizon of the searched runs when the spec has no ``[simulation] horizon`` (that of the
falsifier's consensus cases)."""
MAX_SIGNAL = 6
"""Longest period of the searched switching signals (graph indices, repeated cyclically)."""
DWELL_FACTOR = 4.0
"""Searched dwell times lie in ``[T_d, DWELL_FACTOR T_d]`` of the spec's ``T_d``."""
X0_BOUND = 3.0


def base_case(spec: Any) -> Case:
    """The spec as a falsifier case (:func:`gpc_verify.search.cases.case_from_spec`); x0, signal and
    horizon may be absent from the spec: a placeholder x0 and :data:`DEFAULT_HORIZON` are used (the
    search replaces x0 and the signal)."""
    from gpc_verify.search.cases import case_from_spec

    topo = spec.topology
    if topo is None:
        raise SpecError("topology", "is required: the search keeps the spec's graphs and searches the signal")
    d = int(spec.agent.A.shape[0])
    x0 = (np.asarray(spec.x0, float) if spec.x0 is not None
          else np.array([[float(i - (topo.n - 1) / 2)] * d for i in range(topo.n)]))
    horizon = float(spec.horizon) if spec.horizon is not None else DEFAULT_HORIZON
    return case_from_spec(spec, x0=x0, horizon=horizon)


def spec_space(spec: Any) -> st.SearchStrategy[Any]:
    """Cases of the spec's system: its agent, design and graphs; a drawn switching signal (a period of
    1..:data:`MAX_SIGNAL` graph indices), dwell time in ``[T_d, DWELL_FACTOR T_d]`` and x0 in
    ``[-X0_BOUND, X0_BOUND]`` (not all agents equal)."""
    from dataclasses import replace

    from gpc_verify.search.strategies import initial_states

    base = base_case(spec)
    n_graphs = len(base.graphs)
    dwell0 = float(base.dwell)

    @st.composite
    def cases(draw: st.DrawFn) -> Any:
        if n_graphs > 1:
            signal = tuple(draw(st.lists(st.integers(0, n_graphs - 1), min_size=2, max_size=MAX_SIGNAL)))
        else:
            signal = (0,)
        dwell = draw(st.one_of(st.just(dwell0), st.floats(dwell0, DWELL_FACTOR * dwell0)))
        x0 = draw(initial_states(base.n, base.d, bound=X0_BOUND))
        return replace(base, signal=signal, dwell=float(dwell), x0=x0,
                       title=f"{spec.title or 'spec'}: searched signal and x0")

    return cases()


def check_claim(spec: Any, claim: str, option: str = "--claim") -> None:
    """Refuse a falsifier claim that is not made for the spec's system (its design method, or the
    linear agents (1) when the spec has ``f``); names without a falsifier claim pass."""
    from gpc_verify.search.margins import CLAIMS

    if spec.topology is None:
        raise SpecError("topology", "is required: the search keeps the spec's graphs and searches the signal")
    cl = CLAIMS.get(claim)
    if cl is None:
        return
    if spec.design.method not in cl.methods:
        raise SpecError(option, f"claim {claim!r} is made for the design methods {list(cl.methods)}, the spec's "
                                f"is {spec.design.method!r}")
    if cl.linear_only and spec.agent.f is not None:
        raise SpecError(option, f"claim {claim!r} is for the linear agents (1); the spec has f")


def falsify_spec(spec: Any, claim: str, budget: int = 200, seed: int = 0, out: Path | None = None) -> Any:
    """Search the spec's switching signals and initial states for a counterexample to ``claim``.

    Parameters
    ----------
    spec : Spec
        A validated spec with ``[topology]`` (graphs and the least dwell time); its signal, ``x0`` and
        horizon are not needed (the horizon defaults to :data:`DEFAULT_HORIZON`).
    claim : str
        A falsifier claim (``gpc-verify falsify --list``) made for the spec's design method.
    budget, seed, out
        As for :func:`gpc_verify.search.falsify.falsify`; ``out`` receives the counterexample spec.

    Returns
    -------
    FalsifyResult
        ``details["search"]`` says what was kept fixed and what was searched.

    Raises
    ------
    SpecError
        ``--claim``: unknown, or not made for the spec's design method; ``topology``: missing.
    """
    from gpc_verify.search.falsify import falsify
    from gpc_verify.search.margins import CLAIMS

    if claim not in CLAIMS:
        raise SpecError("--claim", f"unknown claim {claim!r}; known claims: {', '.join(CLAIMS)}")
    check_claim(spec, claim)
    res = falsify(claim, budget=budget, seed=seed, out=out, space=spec_space(spec), optimizer=False)
    res.details["search"] = {
        "fixed": "agent, cost, design and graphs of the spec" + (f", reset rule {spec.reset!r}"
                                                                  if getattr(spec, "reset", "one") != "one" else ""),
        "searched": f"switching signal (period of 1..{MAX_SIGNAL} graph indices, any order), dwell time in "
                    f"[{spec.topology.dwell:g}, {DWELL_FACTOR * spec.topology.dwell:g}] (>= the spec's), x0 in "
                    f"[-{X0_BOUND:g}, {X0_BOUND:g}]",
        "spec": str(spec.source)}
    return res
