"""Hypothesis runs whose draws depend on the seed only.

The ledger, the falsifier and random campaigns draw their cases with hypothesis. For one seed
the cases (and so the verdicts and counterexamples) must not depend on how the package is
installed, on the working directory, on pytest, or on earlier runs. Two inputs of hypothesis
break that unless controlled:

* **Local constants.** Hypothesis' default provider
  (``hypothesis.internal.conjecture.providers.HypothesisProvider``) occasionally replaces a draw
  by a literal constant mined from the source of every imported module that it considers
  *local* (``hypothesis.internal.constants_ast.is_local_module_file``: anything outside
  ``site-packages`` that is not a test file). An editable install makes this package local, a
  regular install does not, and the working directory adds its own modules, so the draws for
  one seed change with all three.
* **The example database.** A database replays stored examples before generating new ones.

:func:`controlled` empties the local-constant pool for the duration of a run: hypothesis
offers no setting for it, and its default provider is used both through the backend registry
and directly (``ConjectureData``'s default, the data tree's novel-prefix draws), so the one
place that covers every path is the module function that every provider instance asks for
the pool, ``hypothesis.internal.conjecture.providers._get_local_constants``. Hypothesis' own
global constants (part of the installed hypothesis, the same everywhere) stay; the engine,
generation, targeting and shrinking are unchanged. :func:`settings_for` gives settings with
``database=None`` built on hypothesis' ``default`` profile, not on whatever profile a test
suite loaded.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

from hypothesis import HealthCheck, Phase, Verbosity, settings
from hypothesis.internal.conjecture import providers as _providers

T = TypeVar("T")

HYPOTHESIS_RANGE = ">=6.100,<7"
"""The hypothesis versions whose internals :func:`controlled` relies on (pinned in pyproject.toml)."""


def hypothesis_internals_problems(module: Any = _providers) -> list[str]:
    """What is missing from the hypothesis internals that :func:`controlled` patches or reads.

    Parameters
    ----------
    module : module, optional
        ``hypothesis.internal.conjecture.providers`` (a parameter for tests).

    Returns
    -------
    list of str
        One sentence per missing or unusable attribute; empty when everything is in place.
    """
    problems = []
    for name in ("_get_local_constants", "Constants"):
        if not callable(getattr(module, name, None)):
            problems.append(f"{module.__name__}.{name} is missing or not callable")
    cache = getattr(getattr(module, "CONSTANTS_CACHE", None), "cache", None)
    if not callable(getattr(cache, "clear", None)):
        problems.append(f"{module.__name__}.CONSTANTS_CACHE.cache.clear is missing or not callable")
    return problems


_problems = hypothesis_internals_problems()
if _problems:
    import hypothesis

    raise ImportError("gpc_verify.search.reproducible controls hypothesis draws through its internals, which "
                      f"hypothesis {hypothesis.__version__} does not have: " + "; ".join(_problems)
                      + f". Install hypothesis{HYPOTHESIS_RANGE} (the range pinned in pyproject.toml).")

_EMPTY = _providers.Constants()
_lock = threading.RLock()
_depth = 0
_prev: Any = _providers._get_local_constants


def _no_local_constants() -> Any:
    """The local-constant pool under :func:`controlled`: empty."""
    return _EMPTY


@contextmanager
def controlled() -> Iterator[None]:
    """Within this context hypothesis draws depend only on the seed (see the module docstring).

    Re-entrant. The constants cache of hypothesis is cleared on entry and exit, since its
    entries are computed from the constant pools.
    """
    global _depth, _prev
    with _lock:
        if _depth == 0:
            _prev = _providers._get_local_constants
            _providers._get_local_constants = _no_local_constants
            _providers.CONSTANTS_CACHE.cache.clear()
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
            if _depth == 0:
                _providers._get_local_constants = _prev
                _providers.CONSTANTS_CACHE.cache.clear()


def run_controlled(fn: Callable[..., T]) -> Callable[..., T]:
    """Decorator: call ``fn`` inside :func:`controlled`."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> T:
        with controlled():
            return fn(*args, **kwargs)

    return wrapper


def settings_for(n: int, phases: Sequence[Phase] = (Phase.generate,), **extra: Any) -> settings:
    """Settings of a seeded run of ``n`` examples: no database, no deadline, no health checks,
    quiet, on hypothesis' ``default`` profile (independent of a profile loaded by a test suite)."""
    kw: dict[str, Any] = {"max_examples": max(1, int(n)), "database": None, "deadline": None, "derandomize": False,
                              "phases": tuple(phases), "suppress_health_check": list(HealthCheck),
                              "verbosity": Verbosity.quiet, "report_multiple_bugs": False, "print_blob": False}
    kw.update(extra)
    return settings(settings.get_profile("default"), **kw)


def is_controlled() -> bool:
    """True inside :func:`controlled` (for tests and evidence)."""
    return _providers._get_local_constants is _no_local_constants


CONTROL_NOTE = ("hypothesis draws depend on the seed only: no example database, no constants "
                "mined from local source files (gpc_verify.search.reproducible)")
