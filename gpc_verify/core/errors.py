"""Errors raised for bad input. Every message names the field and the problem."""

from __future__ import annotations


class GpcError(Exception):
    """Base class of the suite's own errors."""


class SpecError(GpcError, ValueError):
    """Bad input: ``field`` names the offending spec field (e.g. ``agent.A``)."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}")


class DesignError(GpcError):
    """No design exists for the given data (e.g. the Riccati equation has no P > 0)."""


class NoDesignError(DesignError, SpecError):
    """No design exists, and the field that rules it out is known (``(A, B)`` not stabilizable:
    ``agent.B``). A :class:`DesignError` (the command line's exit status 1, "no design exists"), and
    a :class:`SpecError` with ``field`` for callers that report it as a problem of the input."""


class SimulationBudgetExceeded(GpcError):
    """A simulation needed more right-hand-side evaluations than its work budget allowed
    (:mod:`gpc_verify.core.budget`); the run was stopped at the same point on every machine."""


class SimulationDiverged(GpcError):
    """A simulated state became non-finite or grew past the stated divergence bound; the run was stopped.

    The message says which and at what time (``non-finite state at t = ...``).
    """


class SimulationError(GpcError):
    """The integrator failed (``solve_ivp`` status < 0) on some switching interval of a simulation."""
