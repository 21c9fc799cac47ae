"""One pipeline per spec: spec -> design -> simulation -> certificate, each computed once.

The ledger's trajectory and certificate obligations, the Section V reproduction and the report
all read the bundled examples and the stored counterexamples. They get them from here, so that a
report parses, designs, simulates and certifies each spec file once per process, and every part
of the report speaks of the same design and the same run.

Runs are keyed by the file's resolved path and its content, so an edited file is a new run.
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gpc_verify.core import solverlog
from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.method import Method
from gpc_verify.inputs.spec import Spec, load_spec, loads_spec

if TYPE_CHECKING:
    from gpc_verify.design.methods import Design
    from gpc_verify.exact.certificates import Certificate
    from gpc_verify.inputs.model import Topology
    from gpc_verify.run.sim_result import SimResult


@dataclass(eq=False)
class SpecRun:
    """A spec file and what the suite computes from it, each part on first use.

    Attributes
    ----------
    source : str
        The file's path (or ``"<string>"`` for TOML text).
    text : str
        The TOML text the spec was parsed from.
    spec : Spec
        The validated spec.
    """

    source: str
    text: str
    spec: Spec
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    _parts: dict[str, tuple[Any, solverlog.Trace]] = field(default_factory=dict, repr=False)

    def _part(self, name: str, compute: Callable[[], Any]) -> Any:
        """A part computed on first use; its solver runs are replayed on every use, so that a
        ledger obligation or a reproduction reading a cached run names the same solvers as when it
        computes the run itself (:mod:`gpc_verify.core.solverlog`)."""
        return solverlog.cached(self._parts, name, compute)

    @property
    def design(self) -> Design:
        """The spec's design (Theorem 1/2, Corollary 1/2 or the audit of given gains)."""
        from gpc_verify.design.methods import design_for_spec

        return self._part("design", lambda: design_for_spec(self.spec))

    @property
    def simulation(self) -> SimResult:
        """The run of protocol (2) exactly as ``gpc-verify simulate`` does it."""
        return self._part("simulation", self.simulate)

    def simulate(self, *, pair_weights: bool = False, topology: Topology | None = None,
                 horizon: float | None = None, Q: Any = None) -> SimResult:
        """A run of protocol (2) of the spec's design with the spec's tolerances and reset rule (not cached).

        Parameters
        ----------
        pair_weights : bool
            The simulator's per-pair reference mode.
        topology, horizon : optional
            Another switching signal or horizon than the spec's (Section V's audit runs of the
            examples on other reconstructions of Fig. 1); everything else is the spec's.
        Q : array, optional
            Another weight of the cost ``J_x`` (eq. (2)) than the spec's (``Q = I`` integrates
            ``||x~||^2`` along the same trajectory); the design stays the spec's.
        """
        import numpy as np

        from gpc_verify.run.simulate import simulate

        spec = self.spec
        spec.require_simulation()
        kw: dict[str, Any] = {}
        if spec.rtol is not None:
            kw["rtol"] = spec.rtol
        if spec.atol is not None:
            kw["atol"] = spec.atol
        kw["reset"] = getattr(spec, "reset", "one")
        topology = spec.topology if topology is None else topology
        horizon = spec.horizon if horizon is None else horizon
        if topology is None or horizon is None:  # require_simulation has said which section is missing
            raise SpecError("topology" if topology is None else "simulation.horizon", "is required to simulate")
        with np.errstate(all="ignore"):
            return simulate(spec.agent, spec.Q if Q is None else Q, self.design, topology, spec.x0, horizon,
                            pair_weights=pair_weights, **kw)

    @property
    def certificate(self) -> Certificate:
        """The exact rational certificate of the design's matrix inequality."""
        from gpc_verify.exact.certificates import certify_design

        s = self.spec
        return self._part("certificate", lambda: certify_design(self.design, s.agent.A, s.agent.B, s.Q, s.agent.mu))

    @property
    def strict_certificate(self) -> Certificate | None:
        """For a Riccati design of Theorem 1 or 2, whose inequality is tight by construction: the
        certificate of the strict variant (``certify_theorem1_strict`` / ``certify_theorem2_strict``);
        ``None`` for the other methods."""
        from gpc_verify.exact.certificates import certify_theorem1_strict, certify_theorem2_strict

        def make() -> Certificate | None:
            s, d = self.spec, self.design
            if d.method == Method.THEOREM1:
                return certify_theorem1_strict(s.agent.A, s.agent.B, s.Q, d.gamma)
            if d.method == Method.THEOREM2:
                return certify_theorem2_strict(s.agent.A, s.agent.B, s.Q, d.gamma, s.agent.mu)
            return None
        return self._part("strict_certificate", make)


_RUNS: dict[tuple[str, str], SpecRun] = {}
_RUNS_LOCK = threading.Lock()


def run_file(path: str | Path) -> SpecRun:
    """The (cached) pipeline of a spec file.

    Raises
    ------
    SpecError
        The file cannot be read or is not a valid spec (the message names the field).
    """
    p = Path(path).resolve()
    spec = load_spec(p)  # validates, and names the field on bad input
    text = p.read_text(encoding="utf-8")
    key = (str(p), hashlib.sha256(text.encode()).hexdigest())
    with _RUNS_LOCK:
        run = _RUNS.get(key)
        if run is None:
            run = _RUNS[key] = SpecRun(str(p), text, spec)
    return run


def run_text(text: str, source: str = "<string>") -> SpecRun:
    """The pipeline of a spec given as TOML text (not cached: a text has no identity)."""
    return SpecRun(source, text, loads_spec(text, source))


def clear() -> None:
    """Forget every cached run (tests that edit bundled files use this)."""
    with _RUNS_LOCK:
        _RUNS.clear()


def simulate_spec(spec: Any, *, pair_weights: bool = False) -> tuple[Any, SimResult]:
    """Design and simulate a validated spec exactly as ``gpc-verify simulate`` does.

    ``design_for_spec`` (Theorem 1/2, Corollary 1/2 or the audit of given gains), then
    :func:`simulate` with the spec's ``[simulation]`` tolerances when given (the one pipeline,
    :class:`SpecRun`). ``pair_weights=True`` tracks every pair's weight (the
    per-pair reference mode of :func:`simulate`; the CLI uses the default). Returns
    ``(design, result)``. Raises :class:`SpecError` naming the first missing section.
    """
    spec.require_simulation()
    run = SpecRun("<spec>", "", spec)
    return run.design, (run.simulate(pair_weights=True) if pair_weights else run.simulation)
