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

Shared fixtures: ``example1`` and ``example2``, the paper's examples of Section V read from the
bundled spec files (:mod:`tests.paper_examples`).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings
from hypothesis.database import DirectoryBasedExampleDatabase

from .paper_examples import EXAMPLE1, EXAMPLE2, PaperExample


@pytest.fixture(autouse=True)
def _work_budget_not_wall_clock():
    """Every falsifier case of a test is cut by work (right-hand-side evaluations), as in the ledger
    and the campaigns, never by the falsifier's wall-clock limit: a test's outcome must not depend
    on the machine's load. A test of the wall-clock limit itself lifts the budget with
    ``work_budget(None)``."""
    from gpc_verify.core.budget import work_budget

    with work_budget():
        yield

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


@pytest.fixture(scope="session")
def ci_ledger() -> list:
    """One ci-profile ledger run (the default seed), shared by every test that reads the ledger. The
    obligations run as independent tasks on the available cores (two at most), which gives the
    verdicts and evidence of the serial run; in a pytest-xdist worker they run serially, since the
    other workers keep the cores busy."""
    from gpc_verify.claims import ledger

    workers = 1 if os.environ.get("PYTEST_XDIST_WORKER") else min(2, os.cpu_count() or 1)
    return ledger.run_ledger(profile="ci", workers=workers) if workers > 1 else ledger.run_ledger(profile="ci")


@pytest.fixture(scope="session")
def shares_ci_ledger() -> None:
    """Requested by every fixture that reads the ledger through :func:`ci_results_for`, so that the
    tests using it are known at collection time (they run with the ``ci_ledger`` tests)."""


LEDGER_FIXTURES = frozenset({"ci_ledger", "report_run", "default_report", "shares_ci_ledger"})
"""Fixtures that (directly or not) read the one ci ledger run of the session."""


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under pytest-xdist (``make test``: ``-n auto --dist loadgroup``): the tests that read the
    ci ledger form one group, scheduled first, so one worker computes the ledger (about 90 s of
    CPU) while the others run the rest; every other test is grouped by file, so a module-scoped
    fixture is computed once. A serial run keeps the collection order."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return
    shared = [it for it in items if LEDGER_FIXTURES & set(getattr(it, "fixturenames", ()))]
    rest = [it for it in items if not LEDGER_FIXTURES & set(getattr(it, "fixturenames", ()))]
    for it in shared:
        it.add_marker(pytest.mark.xdist_group("ci-ledger"))
    for it in rest:
        it.add_marker(pytest.mark.xdist_group(it.nodeid.split("::", 1)[0]))
    items[:] = shared + rest


@pytest.fixture(scope="session")
def example1() -> PaperExample:
    """Example 1 (linear agents): A, B, Q, gamma = 5 and the printed K_u."""
    return EXAMPLE1


@pytest.fixture(scope="session")
def example2() -> PaperExample:
    """Example 2 (Lipschitz agents): A, B, Q, mu = 0.0333, epsilon = 5, gamma = 21.1207, printed K_u."""
    return EXAMPLE2


FIXTURES = Path(__file__).parent / "fixtures"
SMALL_SPEC = (FIXTURES / "small.toml").read_text()
"""A simulated user spec: 3 agents, d = 2, two paths switching."""
UNSTABILIZABLE_SPEC = (FIXTURES / "unstabilizable.toml").read_text()
"""A user spec without a design: (A, B) not stabilizable."""


@pytest.fixture(scope="session")
def report_run(ci_ledger: list, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The report of the shared ci ledger run, with the Section V reproduction and two user specs
    (one simulated, one without a design), written to a temporary directory once per session."""
    from gpc_verify.core.verdict import jsonable
    from gpc_verify.report import collect, render
    from gpc_verify.report.reproduce import reproduce

    specs = tmp_path_factory.mktemp("report-specs")
    small, bad = specs / "small.toml", specs / "unstabilizable.toml"
    small.write_text(SMALL_SPEC)
    bad.write_text(UNSTABILIZABLE_SPEC)
    out = tmp_path_factory.mktemp("report") / "out"
    seed = 20261214  # the ledger's default seed, that of ci_ledger
    rep = jsonable(reproduce(profile="ci", seed=seed).to_json())
    data = collect.collect_report_data([small, bad], "ci", seed, out_dir=out,
                                      ledger_entries=[r.to_json() for r in ci_ledger], reproduction=rep)
    html_path, json_path = render.render_report(data, out)
    return {"data": data, "out": out, "html": html_path, "json": json_path, "seed": seed}


@pytest.fixture(scope="session")
def default_report(report_run: dict, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The report as ``gpc-verify report`` writes it by default (the paper only, no user spec),
    from the same ledger run and reproduction as ``report_run``."""
    from gpc_verify.report import collect, render

    base = report_run["data"]
    out = tmp_path_factory.mktemp("report-default") / "out"
    data = collect.collect_report_data(None, "ci", report_run["seed"], out_dir=out, ledger_entries=base["ledger"],
                                      reproduction=base["reproduction"])
    html_path, json_path = render.render_report(data, out)
    return {"data": data, "out": out, "html": html_path, "json": json_path, "seed": report_run["seed"]}


def ci_results_for(request: pytest.FixtureRequest, ids: list[str]) -> dict:
    """The ci-profile results of the obligations ``ids`` (default seed), by id.

    When the session runs the whole ci ledger anyway (a selected test uses ``ci_ledger``), its
    results are taken from there, so that no obligation is decided twice; otherwise (a test file run
    alone) only these obligations are run, in one context of their own. The calling fixture must
    request ``shares_ci_ledger`` (see :data:`LEDGER_FIXTURES`)."""
    assert "shares_ci_ledger" in request.fixturenames, "a fixture calling ci_results_for must request shares_ci_ledger"
    if any("ci_ledger" in getattr(item, "fixturenames", ()) for item in request.session.items):
        by_id = {r.obligation.id: r for r in request.getfixturevalue("ci_ledger")}
        missing = [oid for oid in ids if oid not in by_id]
        assert not missing, f"not in the ci ledger: {missing}"
        return {oid: by_id[oid] for oid in ids}
    from gpc_verify.claims.ledger import Context, load_obligations, run_obligation

    obs = {ob.id: ob for ob in load_obligations()}
    ctx = Context(profile="ci")
    return {oid: run_obligation(obs[oid], ctx) for oid in ids}
