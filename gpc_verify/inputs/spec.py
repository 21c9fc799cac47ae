"""Spec files (TOML): the stable input format of the suite.

A spec describes one multiagent system of the paper's family: the agent (eq. (1) or (22)),
the cost matrix ``Q`` of ``J_x`` in protocol (2), the design method (Theorem 1, Theorem 2,
Corollary 1, Corollary 2, or given gains), and optionally a switching topology, initial
states and a horizon for simulation. A spec file never executes code: ``f`` is parsed by the
whitelisted expression language of :class:`gpc_verify.inputs.model.Nonlinearity`.

A ``[published]`` section may hold numbers printed in the paper; they are only ever compared
against (Section V audit), never used as results.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.inputs import limits as _limits
from gpc_verify.inputs.method import COROLLARY_METHODS, LIPSCHITZ_METHODS, METHOD_NAMES, RICCATI_METHODS, Method
from gpc_verify.inputs.model import (
    Agent,
    Nonlinearity,
    Topology,
    as_matrix,
    graph_shorthand,
    normalize_graph,
    require_spd,
)


def design_methods() -> tuple[str, ...]:
    """The accepted ``design.method`` names (:data:`METHOD_NAMES`)."""
    return METHOD_NAMES


RESET_RULES = ("one", "keep", "hold")
"""``[protocol] reset``: Section II's rule ``w = 1`` for a newly added edge (``one``); ``keep`` its
virtual weight (every pair adapts); ``hold`` (only current edges adapt, a removed edge holds its weight)."""

_ALLOWED: dict[str, set[str]] = {
    "": {"title", "agent", "cost", "design", "protocol", "topology", "initial", "simulation", "published",
         "notes", "refutes"},
    "protocol": {"reset"},
    "agent": {"A", "B", "f", "lipschitz"},
    "cost": {"Q"},
    "design": {"method", "gamma", "epsilon", "K_u", "K_w", "R", "objective"},
    "topology": {"graphs", "dwell", "signal", "seed", "reconstruction"},
    "initial": {"x0"},
    "simulation": {"horizon", "rtol", "atol"},
    "published": {"K_u", "K_w", "gamma", "J_star", "notes"},
}


@dataclass(frozen=True)
class DesignSpec:
    """The ``[design]`` section."""

    method: str
    gamma: float | None = None
    epsilon: float | None = None
    K_u: np.ndarray | None = None
    K_w: np.ndarray | None = None
    R: np.ndarray | None = None
    objective: str | None = None


@dataclass(frozen=True)
class Spec:
    """A validated spec. ``raw`` is the parsed TOML document (for re-writing counterexamples)."""

    title: str
    agent: Agent
    Q: np.ndarray
    design: DesignSpec
    topology: Topology | None = None
    x0: np.ndarray | None = None
    horizon: float | None = None
    rtol: float | None = None
    atol: float | None = None
    published: dict[str, Any] = field(default_factory=dict)
    source: str = "<string>"
    raw: dict[str, Any] = field(default_factory=dict)
    reset: str = "one"
    lipschitz_check: dict[str, Any] | None = None
    """How the declared ``agent.lipschitz`` was checked (:mod:`gpc_verify.inputs.lipschitz`), when ``f`` is given."""
    refutes: tuple[str, ...] = ()
    """Falsifier claims (``gpc-verify falsify --list``) this spec is a counterexample to; ``simulate``
    decides each on its run."""

    @property
    def can_simulate(self) -> bool:
        return self.topology is not None and self.x0 is not None and self.horizon is not None

    def require_simulation(self) -> None:
        """Raise naming the first missing section needed to simulate."""
        for name, val in (("topology", self.topology), ("initial.x0", self.x0),
                          ("simulation.horizon", self.horizon)):
            if val is None:
                raise SpecError(name, "required to simulate (section missing)")


def _number(v: Any, fieldname: str, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SpecError(fieldname, f"must be a number, got {type(v).__name__}")
    try:
        x = float(v)
    except OverflowError:
        raise SpecError(fieldname, "must be finite (the number is too large for a float)") from None
    if not math.isfinite(x):
        raise SpecError(fieldname, "must be finite")
    if positive and x <= 0:
        raise SpecError(fieldname, f"must be > 0, got {x:g}")
    if nonneg and x < 0:
        raise SpecError(fieldname, f"must be >= 0, got {x:g}")
    return x


def _table(doc: dict, name: str, required: bool) -> dict | None:
    sec = doc.get(name)
    if sec is None:
        if required:
            raise SpecError(name, "section is required")
        return None
    if not isinstance(sec, dict):
        raise SpecError(name, "must be a table ([" + name + "])")
    unknown = set(sec) - _ALLOWED[name]
    if unknown:
        raise SpecError(f"{name}.{sorted(unknown)[0]}", f"unknown key (allowed: {sorted(_ALLOWED[name])})")
    return sec


def parse_spec(doc: dict[str, Any], source: str = "<string>", *, limits: _limits.Limits | None = None,
               check_lipschitz: bool = True) -> Spec:
    """Validate a parsed TOML document and build a :class:`Spec`.

    ``limits`` bound the sizes read (agents, graphs, length of a random switching signal);
    default :data:`gpc_verify.inputs.limits.DEFAULT`. With ``check_lipschitz`` the declared
    ``agent.lipschitz`` is attacked (:func:`gpc_verify.inputs.lipschitz.check_declared`): a pair of
    states violating it is bad input, since Theorem 2 and Corollary 2 assume it.

    Raises
    ------
    SpecError
        naming the field and the problem, for every malformed input.
    """
    if not isinstance(doc, dict):
        raise SpecError("spec", "must be a TOML document (a table)")
    unknown = set(doc) - _ALLOWED[""]
    if unknown:
        raise SpecError(sorted(unknown)[0], f"unknown top-level key (allowed: {sorted(_ALLOWED[''])})")
    title = doc.get("title", "")
    if not isinstance(title, str):
        raise SpecError("title", "must be a string")

    ag = _table(doc, "agent", True)
    assert ag is not None
    if "A" not in ag:
        raise SpecError("agent.A", "is required")
    if "B" not in ag:
        raise SpecError("agent.B", "is required")
    A = as_matrix(ag["A"], "agent.A")
    if A.shape[0] != A.shape[1]:
        raise SpecError("agent.A", f"must be square, got {A.shape[0]} x {A.shape[1]}")
    d = A.shape[0]
    max_dim = (limits or _limits.DEFAULT).max_dim
    if d > max_dim:   # before any validation that costs more than reading the numbers
        raise SpecError("agent.A", f"state dimension {d} exceeds the limit {max_dim} (raise it with --max-dim)")
    B = as_matrix(ag["B"], "agent.B", (d, None))
    f = None
    lip_check = None
    if "f" in ag:
        if "lipschitz" not in ag:
            raise SpecError("agent.lipschitz", "is required when agent.f is given")
        mu = _number(ag["lipschitz"], "agent.lipschitz", nonneg=True)
        f = Nonlinearity.parse(ag["f"], mu, d, "agent.f")
        if check_lipschitz:
            from gpc_verify.inputs.lipschitz import check_declared

            lip_check = check_declared(f).to_json()
    elif "lipschitz" in ag:
        raise SpecError("agent.lipschitz", "given without agent.f")
    agent = Agent(A, B, f)

    cost = _table(doc, "cost", True)
    assert cost is not None
    if "Q" not in cost:
        raise SpecError("cost.Q", "is required")
    Q = as_matrix(cost["Q"], "cost.Q", (d, d))
    require_spd(Q, "cost.Q")

    ds = _table(doc, "design", True)
    assert ds is not None
    method = ds.get("method")
    if method not in design_methods():
        raise SpecError("design.method", f"must be one of {list(design_methods())}, got {method!r}")
    gamma = epsilon = None
    if "gamma" in ds:
        gamma = _number(ds["gamma"], "design.gamma", positive=True)
    if "epsilon" in ds:
        epsilon = _number(ds["epsilon"], "design.epsilon", positive=True)
    if method in RICCATI_METHODS and gamma is None:
        raise SpecError("design.gamma", f"is required for method {method!r} (translation factor > 0)")
    # method "given" without gamma: the audit searches gamma > 0 jointly with R (the LMI is
    # linear in (R, gamma) once K_u is fixed).
    if method in COROLLARY_METHODS and epsilon is None:
        raise SpecError("design.epsilon", f"is required for method {method!r} (gain factor > 0)")
    if method in LIPSCHITZ_METHODS and f is None:
        raise SpecError("agent.f", f"method {method!r} is the Lipschitz case: give agent.f and agent.lipschitz")
    K_u = K_w = R = None
    p = B.shape[1]
    if "K_u" in ds:
        if method != Method.GIVEN:
            raise SpecError("design.K_u", "only allowed with method = 'given'")
        K_u = as_matrix(ds["K_u"], "design.K_u", (p, d))
    elif method == Method.GIVEN:
        raise SpecError("design.K_u", "is required for method 'given'")
    if "K_w" in ds:
        if method != Method.GIVEN:
            raise SpecError("design.K_w", "only allowed with method = 'given'")
        K_w = as_matrix(ds["K_w"], "design.K_w", (d, d))
    if "R" in ds:
        if method != Method.GIVEN:
            raise SpecError("design.R", "only allowed with method = 'given'")
        R = as_matrix(ds["R"], "design.R", (d, d))
        require_spd(R, "design.R", rtol=1e-9)
    objective = ds.get("objective")
    if objective is not None and not isinstance(objective, str):
        raise SpecError("design.objective", "must be a string")
    design = DesignSpec(method, gamma, epsilon, K_u, K_w, R, objective)

    sim = _table(doc, "simulation", False)
    horizon = rtol = atol = None
    if sim is not None:
        if "horizon" not in sim:
            raise SpecError("simulation.horizon", "is required in [simulation]")
        horizon = _number(sim["horizon"], "simulation.horizon", positive=True)
        if "rtol" in sim:
            rtol = _number(sim["rtol"], "simulation.rtol", positive=True)
        if "atol" in sim:
            atol = _number(sim["atol"], "simulation.atol", positive=True)

    init = _table(doc, "initial", False)
    x0 = None
    if init is not None:
        if "x0" not in init:
            raise SpecError("initial.x0", "is required in [initial]")
        x0 = as_matrix(init["x0"], "initial.x0", (None, d))

    topo = _table(doc, "topology", False)
    topology = None
    if topo is not None:
        topology = _parse_topology(topo, x0, horizon, limits or _limits.DEFAULT)

    proto = _table(doc, "protocol", False) or {}
    reset = proto.get("reset", "one")
    if reset not in RESET_RULES:
        raise SpecError("protocol.reset", f"must be one of {list(RESET_RULES)}, got {reset!r}")

    published = _table(doc, "published", False) or {}
    refutes = doc.get("refutes", [])
    if isinstance(refutes, str):
        refutes = [refutes]
    if not isinstance(refutes, list) or not all(isinstance(r, str) and r for r in refutes):
        raise SpecError("refutes", "must be a claim name or a list of claim names (gpc-verify falsify --list)")
    return Spec(title, agent, Q, design, topology, x0, horizon, rtol, atol, dict(published), source, doc,
                reset, lipschitz_check=lip_check, refutes=tuple(refutes))


def _parse_topology(topo: dict, x0: np.ndarray | None, horizon: float | None,
                    limits: _limits.Limits = _limits.DEFAULT) -> Topology:
    graphs_raw = topo.get("graphs")
    if not isinstance(graphs_raw, list) or not graphs_raw:
        raise SpecError("topology.graphs", "must be a non-empty list of graphs (each a list of [i, k] pairs or "
                        "a shorthand ring:N, star:N, path:N, complete:N)")
    if len(graphs_raw) > limits.max_graphs:
        raise SpecError("topology.graphs", f"{len(graphs_raw)} graphs exceed the limit of {limits.max_graphs}")
    graphs = [normalize_graph(graph_shorthand(g, f"topology.graphs[{j}]", limits.max_agents)
                              if isinstance(g, str) else g, f"topology.graphs[{j}]")
              for j, g in enumerate(graphs_raw)]
    # The agents are the nodes of the switching set: 1..N with N the largest node named in any
    # graph. An x0 with another number of rows is an x0 problem (a graph that misses some of the
    # N agents is a connectivity problem of that graph, reported by Topology).
    n_nodes = 1 + max(k for g in graphs for (_, k) in g)
    if n_nodes > limits.max_agents:
        raise SpecError("topology.graphs", f"{n_nodes} agents exceed the limit of {limits.max_agents} "
                        "(raise it with --max-agents)")
    if x0 is not None and x0.shape[0] != n_nodes:
        raise SpecError("initial.x0", f"has {x0.shape[0]} rows but the topology has {n_nodes} agents "
                        f"(nodes 1..{n_nodes}); give one row per agent")
    if "dwell" not in topo:
        raise SpecError("topology.dwell", "is required (dwell time T_d > 0)")
    dwell = _number(topo["dwell"], "topology.dwell", positive=True)
    note = topo.get("reconstruction", "")
    if not isinstance(note, str):
        raise SpecError("topology.reconstruction", "must be a string")
    signal = topo.get("signal", list(range(len(graphs))))
    if signal == "random":
        seed = topo.get("seed")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise SpecError("topology.seed", "an integer seed is required with signal = 'random'")
        if not 0 <= seed < 2**64:
            raise SpecError("topology.seed", f"must be an integer from 0 to 2^64 - 1, got {seed}")
        if horizon is None:
            raise SpecError("simulation.horizon", "is required with signal = 'random' (sets its length)")
        # the random signal is drawn here, one graph index per interval: bound its length first
        _limits.check_interval_count(horizon, dwell, limits)
        return Topology.random_signal(n_nodes, graphs, dwell, horizon, seed, note)
    if isinstance(signal, str) or not isinstance(signal, list) or not signal:
        raise SpecError("topology.signal", "must be a non-empty list of graph indices or the string 'random'")
    for m, s in enumerate(signal):
        if isinstance(s, bool) or not isinstance(s, int):
            raise SpecError(f"topology.signal[{m}]", "must be an integer graph index")
    if "seed" in topo:
        raise SpecError("topology.seed", "only used with signal = 'random'")
    return Topology(n_nodes, tuple(graphs), dwell, tuple(signal), reconstruction_note=note)


def parse_override(text: str) -> tuple[str, Any]:
    """``SECTION.KEY=VALUE`` (or ``KEY=VALUE`` for a top-level key) of ``--set``; the value is read as
    a TOML value (``3``, ``[0, 1]``, ``"ring:8"``), or as a string when it is not one (``hold``).

    Raises
    ------
    SpecError
        ``--set``: no ``=``, an empty key or more than one dot.
    """
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or key.count(".") > 1 or any(not part for part in key.split(".")):
        raise SpecError("--set", f"expected SECTION.KEY=VALUE (e.g. design.gamma=3), got {text!r}")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except (tomllib.TOMLDecodeError, ValueError, RecursionError):
        parsed = value.strip()
    return key, parsed


def apply_overrides(doc: dict[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    """A copy of ``doc`` with each ``SECTION.KEY=VALUE`` of ``overrides`` set (:func:`parse_override`);
    the result is validated as any spec document (an unknown key is named there)."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in doc.items()}
    for text in overrides:
        key, value = parse_override(text)
        if "." in key:
            section, name = key.split(".")
            sec = out.get(section)
            if sec is None:
                sec = out[section] = {}
            if not isinstance(sec, dict):
                raise SpecError("--set", f"{section} is not a table of the spec")
            sec[name] = value
        else:
            out[key] = value
    return out


def loads_spec(text: str, source: str = "<string>", *, limits: _limits.Limits | None = None,
               overrides: Sequence[str] = ()) -> Spec:
    """Parse TOML text into a :class:`Spec`; ``overrides`` are ``--set SECTION.KEY=VALUE`` changes
    applied to the document before validation (:func:`apply_overrides`)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError("spec", f"not valid TOML: {exc}") from None
    except ValueError as exc:
        # e.g. an integer literal longer than Python's int-conversion limit (4300 digits)
        raise SpecError("spec", f"not a usable TOML document: {str(exc).splitlines()[0][:200]}") from None
    except RecursionError:
        raise SpecError("spec", "not a usable TOML document: nested too deeply") from None
    if overrides:
        doc = apply_overrides(doc, overrides)
    return parse_spec(doc, source, limits=limits)


def load_spec(path: str | Path, *, limits: _limits.Limits | None = None, overrides: Sequence[str] = ()) -> Spec:
    """Read and validate a spec file (UTF-8 TOML, at most :data:`gpc_verify.inputs.limits.MAX_SPEC_BYTES`):
    a path, or a bundled file's locator such as ``counterexample:consensus_resets`` (see
    :mod:`gpc_verify.inputs.resources`)."""
    from gpc_verify.core.safe_io import read_regular_file
    from gpc_verify.inputs.resources import resolve_spec_argument

    p = resolve_spec_argument(path)
    if p.is_dir():
        raise SpecError("spec", f"{p} is a directory, not a spec file")
    data = read_regular_file(p, "spec", _limits.MAX_SPEC_BYTES, "spec file (a small TOML file)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError("spec", f"{p} is not UTF-8 text (byte {exc.start}: {data[exc.start:exc.start + 1]!r}); "
                        "a spec is a TOML file") from None
    return loads_spec(text, str(p), limits=limits, overrides=overrides)


def dump_spec(doc: dict[str, Any] | Spec) -> str:
    """Write a spec document as TOML (used for counterexamples that ``simulate`` re-reads exactly).

    Floats are written with ``repr`` precision, so a round trip is exact.
    """
    import tomli_w

    raw = doc.raw if isinstance(doc, Spec) else doc
    return tomli_w.dumps(_plain(raw))


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def bundled_examples() -> list[Path]:
    """The paper's examples shipped as package data (``gpc_verify/examples/*.toml``)."""
    from gpc_verify.inputs.resources import bundled_files

    return bundled_files("example")
