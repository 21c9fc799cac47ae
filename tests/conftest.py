"""Hypothesis profiles of the test suite.

Select one with the environment variable ``GPC_HYPOTHESIS_PROFILE`` (default ``ci``):

``ci``
    Derandomized (the same examples on every run), 25 examples per property, no deadline,
    the reproduction blob printed with every failure, no example database (so a run
    depends on the code only).
``thorough``
    500 examples per property, random seeds, no deadline, failures kept in the local
    example database ``.hypothesis/examples`` (git-ignored) and replayed first next time.

Heavier tests carry ``@pytest.mark.thorough`` and run only with ``-m thorough``.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings
from hypothesis.database import DirectoryBasedExampleDatabase

PROFILE_ENV = "GPC_HYPOTHESIS_PROFILE"

settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=25,
    deadline=None,
    print_blob=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "thorough",
    max_examples=500,
    deadline=None,
    print_blob=True,
    database=DirectoryBasedExampleDatabase(".hypothesis/examples"),
    suppress_health_check=[HealthCheck.too_slow],
)

_profile = os.environ.get(PROFILE_ENV, "ci")
if _profile not in ("ci", "thorough"):
    raise RuntimeError(f"{PROFILE_ENV}={_profile!r}: unknown hypothesis profile (use 'ci' or 'thorough')")
settings.load_profile(_profile)


import pytest  # noqa: E402


@pytest.fixture(scope="session")
def ci_ledger() -> list:
    """One ci-profile ledger run (the default seed), shared by every test that reads the ledger."""
    from gpc_verify import ledger

    return ledger.run_ledger(profile="ci")
