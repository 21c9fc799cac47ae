"""Solver provenance does not depend on what ran before in the process.

A ledger obligation names the solver runs behind its verdict (``evidence.solver``, from
:mod:`gpc_verify.core.solverlog`). The designs and spec runs it uses are cached for the whole process
(``falsify._DESIGN_CACHE``, :mod:`gpc_verify.run.pipeline`) and for the ledger run (``Context.cached``).
A reused value must name the same solver runs as a freshly computed one, counted once per capture,
so that an obligation run after other work reports what the CLI reports for it alone.
"""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from gpc_verify.claims.ledger import Context
from gpc_verify.core import solverlog
from gpc_verify.inputs.resources import KINDS, package_dir
from gpc_verify.inputs.spec import loads_spec
from gpc_verify.run import pipeline
from gpc_verify.search import cases as FC

from .conftest import SMALL_SPEC

EXAMPLE1 = package_dir() / KINDS["example"] / "example1.toml"


def _case(q_scale: float) -> FC.Case:
    """The small test spec as a falsifier case, its Q scaled so that its design is its own."""
    case = FC.case_from_spec(loads_spec(SMALL_SPEC))
    return replace(case, Q=case.Q * q_scale)


def _names(runs: list[dict]) -> list[tuple[str, str]]:
    return [(r["name"], r["status"]) for r in runs]


def test_a_cached_design_names_its_solver_run_in_every_capture() -> None:
    case = _case(1.25)
    with solverlog.capture() as first:
        d1 = FC.case_design(case)
    with solverlog.capture() as second:
        d2 = FC.case_design(case)
        FC.case_design(case)          # a second use in the same capture is not a second solve
    assert d2 is d1                  # the design really came from the cache
    assert len(first) == 1 and "care" in first[0]["name"]
    assert _names(second) == _names(first)


def test_a_cached_spec_run_names_the_solver_runs_of_a_fresh_one(tmp_path: Path) -> None:
    assert pipeline.run_file(EXAMPLE1).simulation.t.size  # cached in this process, as after a ledger run
    copy = tmp_path / "example1.toml"
    shutil.copyfile(EXAMPLE1, copy)                  # another path: a run of its own, computed here
    with solverlog.capture() as fresh:
        run = pipeline.run_file(copy)
        fresh_sim = run.simulation
    with solverlog.capture() as reused:
        run = pipeline.run_file(EXAMPLE1)
        reused_sim = run.simulation
    assert fresh and _names(reused) == _names(fresh)
    assert np.array_equal(fresh_sim.x, reused_sim.x)


def test_a_value_shared_by_the_checks_of_a_run_names_its_solver_runs_in_each() -> None:
    ctx = Context(profile="ci", seed=1)
    inner, outer = _case(1.5), _case(1.75)

    def both() -> tuple:
        return FC.case_design(inner), FC.case_design(outer)

    with solverlog.capture() as first:
        ctx.cached("pair", both)
    with solverlog.capture() as second:   # a later check reusing the value
        ctx.cached("pair", both)
        FC.case_design(inner)              # already counted through the shared value
    with solverlog.capture() as third:    # the nested design alone, then the value that contains it
        FC.case_design(outer)
        ctx.cached("pair", both)
    assert len(first) == 2
    assert _names(second) == _names(first) and _names(third) == _names(first)



def test_an_obligation_reads_the_same_after_the_checks_it_shares_values_with() -> None:
    """``T1.statement`` reuses the outcome of ``T1.consensus`` (and its runs) within one ledger run:
    its evidence must be what it is when it runs first, so running ``T1.consensus`` before it may
    neither leave that outcome edited nor hide the solver runs behind it."""
    from gpc_verify.claims.ledger import load_obligations, run_obligation

    obs = {o.id: o for o in load_obligations()}
    seed = 2001450387

    def result(ctx: Context, oid: str) -> dict:
        out = run_obligation(obs[oid], ctx).to_json()
        out.pop("seconds")
        return out

    alone = result(Context(profile="ci", seed=seed), "T1.statement")
    ctx = Context(profile="ci", seed=seed)
    consensus = result(ctx, "T1.consensus")
    after = result(ctx, "T1.statement")
    assert after == alone
    assert (consensus["evidence"]["solver"] or {}).get("runs", 0) > 0   # it ran after T1.statement's designs
