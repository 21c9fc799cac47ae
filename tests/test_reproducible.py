"""Verdicts depend on the seed only: not on the install mode, the working directory or pytest.

Hypothesis mines literal constants from *local* source files (outside ``site-packages``) and
may replay an example database; :mod:`gpc_verify.search.reproducible` controls both. The decisive
test runs a ledger obligation with random cases from this (editable) checkout and from a
regular install (``pip install --no-deps --target .../site-packages``, run from a temporary
working directory) and requires identical verdicts and evidence.
"""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
import types
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st
from hypothesis.internal.conjecture import providers

from gpc_verify.search import reproducible as R

REPO = Path(__file__).resolve().parents[1]
OBLIGATION = "T1.assump-bounded"
SEED = 2001450387       # the seed under which this obligation once depended on the install mode


def _ledger_json(env: dict[str, str], cwd: Path) -> dict:
    r = subprocess.run([sys.executable, "-m", "gpc_verify", "ledger", "--only", OBLIGATION, "--seed", str(SEED),
                        "--json"], capture_output=True, text=True, timeout=600, cwd=cwd, check=False,
                       env={**os.environ, "OPENBLAS_NUM_THREADS": "1", **env})
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for ob in out["obligations"]:
        ob.pop("seconds")    # wall-clock time, the only field allowed to differ
    return out


def test_controlled_neutralises_local_constants_and_restores() -> None:
    before = providers._get_local_constants
    assert not R.is_controlled()
    with R.controlled():
        assert R.is_controlled()
        with R.controlled():              # re-entrant
            assert R.is_controlled()
        assert R.is_controlled()
    assert providers._get_local_constants is before and not R.is_controlled()


def test_controlled_draws_ignore_local_constants() -> None:
    """A constant planted in the local-constant pool is drawn without control, never with it."""
    planted = 987654.3125
    saved = providers._local_constants
    providers._local_constants = providers.Constants(floats=providers.SortedSet([planted], key=providers.float_to_int))
    providers._sys_modules_len = len(sys.modules)       # no rescan: the pool stays as planted
    providers.CONSTANTS_CACHE.cache.clear()

    def draws() -> list[float]:
        out: list[float] = []

        @R.settings_for(400)
        @hypothesis_seed(1)
        @given(st.floats(allow_nan=False, allow_infinity=False))
        def run(x: float) -> None:
            out.append(x)

        run()
        return out

    try:
        assert planted in draws()               # the uncontrolled provider uses the local pool
        with R.controlled():
            first = draws()
            assert planted not in first
            assert draws() == first             # and the draws are a function of the seed
    finally:
        providers._local_constants = saved
        providers._sys_modules_len = None
        providers.CONSTANTS_CACHE.cache.clear()


def test_the_patched_hypothesis_internals_exist() -> None:
    """``controlled`` replaces ``providers._get_local_constants``: a hypothesis without it must fail
    here by name, not silently draw local constants again."""
    problems = R.hypothesis_internals_problems()
    assert not problems, ("hypothesis internals patched by gpc_verify.search.reproducible changed: "
                          + "; ".join(problems) + f" (tested range hypothesis{R.HYPOTHESIS_RANGE})")
    assert callable(providers._get_local_constants)


def test_a_missing_or_uncallable_internal_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    fake = types.ModuleType("fake_providers")
    fake.Constants = providers.Constants                  # type: ignore[attr-defined]
    fake.CONSTANTS_CACHE = providers.CONSTANTS_CACHE      # type: ignore[attr-defined]
    assert R.hypothesis_internals_problems(fake) == ["fake_providers._get_local_constants is missing or not callable"]
    fake._get_local_constants = 3                         # type: ignore[attr-defined]
    assert "fake_providers._get_local_constants is missing or not callable" in R.hypothesis_internals_problems(fake)


def test_the_pinned_range_is_the_tested_one() -> None:
    text = (REPO / "pyproject.toml").read_text(encoding="utf-8")
    assert f'"hypothesis{R.HYPOTHESIS_RANGE}"' in text
    pinned = next(line.split("==")[1].strip() for line in (REPO / "constraints.txt").read_text().splitlines()
                  if line.startswith("hypothesis=="))
    assert pinned.split(".")[0] == "6" and tuple(map(int, pinned.split(".")[:2])) >= (6, 100)


def test_settings_do_not_inherit_the_loaded_profile() -> None:
    s = R.settings_for(7)
    assert s.database is None and s.max_examples == 7 and s.derandomize is False and s.deadline is None


def test_falsify_records_the_methods_that_ran() -> None:
    from gpc_verify.search.falsify import falsify

    res = falsify("jx_le_jstar", budget=3, seed=5)
    by = res.details["evaluations_by_method"]
    assert "differential_evolution" not in by and by.get("hypothesis.target", 0) >= 1
    assert res.method.startswith("hypothesis.target") and "differential_evolution" not in res.method


@pytest.fixture(scope="module")
def editable_cli() -> dict:
    """The obligation decided by the CLI of this (editable) checkout, run once for the tests below."""
    return _ledger_json({}, REPO)


@pytest.fixture(scope="module")
def regular_install(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A regular (non-editable) install of this checkout into a directory named site-packages."""
    root = tmp_path_factory.mktemp("regular")
    target = root / "lib" / "site-packages"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(REPO)],
                       capture_output=True, text=True, timeout=600, check=False)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (target / "gpc_verify" / "proofs" / "xi" / "theorem1.py").exists()
    assert (target / "gpc_verify" / "proofs" / "xi" / "claims.toml").exists()   # the claim registry's data
    return target


def test_ledger_identical_from_editable_and_regular_install(regular_install: Path, editable_cli: dict,
                                                           tmp_path: Path) -> None:
    editable = copy.deepcopy(editable_cli)
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    regular = _ledger_json({"PYTHONPATH": str(regular_install)}, elsewhere)
    # the second run really used the regular install
    probe = subprocess.run([sys.executable, "-c", "import gpc_verify; print(gpc_verify.__file__)"],
                           capture_output=True, text=True, cwd=elsewhere, check=False,
                           env={**os.environ, "PYTHONPATH": str(regular_install)})
    assert probe.stdout.strip().startswith(str(regular_install))
    assert editable["obligations"][0]["id"] == OBLIGATION
    assert editable == regular


def test_ledger_under_the_test_profile_equals_the_cli(editable_cli: dict) -> None:
    """The ledger run with the test suite's hypothesis profile loaded (``tests/conftest.py``: ci,
    derandomized) gives what the CLI gives: the ledger's draws ignore the loaded profile. It runs
    in a fresh interpreter, so that nothing an earlier test left in this process takes part."""
    code = ("import json, tests.conftest\n"
            "from gpc_verify.claims.ledger import run_ledger\n"
            "from gpc_verify.core.verdict import jsonable\n"
            f"out = [jsonable(r.to_json()) for r in run_ledger(profile='ci', seed={SEED}, only={OBLIGATION!r})]\n"
            "print(json.dumps(out))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=REPO,
                       check=False, env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
    assert r.returncode == 0, r.stderr[-2000:]
    inproc = json.loads(r.stdout)
    for ob in inproc:
        ob.pop("seconds")
    cli = copy.deepcopy(editable_cli)["obligations"]
    assert inproc == cli


def test_ledger_in_this_process_equals_the_cli(editable_cli: dict) -> None:
    """The in-process twin of the test above: in this process (the suite's profile loaded, designs
    and spec runs cached by earlier tests or by the first run here) the obligation gives what the
    CLI gives, solver provenance included."""
    from gpc_verify.claims.ledger import run_ledger
    from gpc_verify.core.verdict import jsonable

    cli = copy.deepcopy(editable_cli)["obligations"]
    for _ in range(2):  # the second run finds every design and spec run it needs cached
        inproc = [jsonable(r.to_json()) for r in run_ledger(profile="ci", seed=SEED, only=OBLIGATION)]
        for ob in inproc:
            ob.pop("seconds")
        assert inproc == cli
