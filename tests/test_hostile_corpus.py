"""The hostile-input corpus (tests/hostile/cases.toml): every case ends cleanly -- the expected
exit status, a message naming the field, no traceback, no hang, within the memory limit, no code
run from a data file, nothing written where it must not be."""

from __future__ import annotations

import pytest

from tests.hostile.run_corpus import OUTCOMES, load_cases, run_case, table

CASES = load_cases()


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=[pytest.mark.thorough] if c.thorough else [])
                                  for c in CASES])
def test_hostile_case_ends_cleanly(case) -> None:
    r = run_case(case)
    assert r.outcome == "clean", f"{case.id}: {r.outcome}: {r.detail}\n{r.stderr[-2000:]}"


def test_corpus_covers_every_failure_class() -> None:
    """Each class of the counts table is attacked by at least one case, and ids are unique."""
    assert {c.cls for c in CASES} == set(OUTCOMES) - {"clean"}
    assert len({c.id for c in CASES}) == len(CASES)
    assert table([]).splitlines()[0] == "| tried | " + " | ".join(OUTCOMES) + " |"
