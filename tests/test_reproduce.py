"""Section V audit: printed-digit rules and the audit rows, computed on the run."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gpc_verify.report.reproduce import CONSISTENT, CONTRADICTED, NOT_REPRODUCIBLE, REPRODUCED, printed_unit, reproduce

VERDICTS = {REPRODUCED, CONSISTENT, NOT_REPRODUCIBLE, CONTRADICTED}


@pytest.mark.parametrize("value, unit", [
    (0.2653, 1e-4), ([[0.0704, 0.4610], [0.2799, 1.1128]], 1e-4), (267.9357, 1e-4),
    (4.1478e4, 1.0), (15.953e4, 10.0), (21.1207, 1e-4), (5.0, 1.0),
])
def test_printed_unit(value: object, unit: float) -> None:
    assert printed_unit(value) == pytest.approx(unit)


@pytest.fixture(scope="module")
def rep():
    return reproduce(profile="ci", seed=7, n_reconstructions=1)


def test_rows_well_formed(rep) -> None:
    assert len(rep.rows) >= 15
    for r in rep.rows:
        assert r.verdict in VERDICTS
        assert r.method and r.quantity
    obj = json.loads(json.dumps(rep.to_json(include_svg=False)))
    assert {"rows", "reconstruction", "distribution", "conclusions", "figures"} <= set(obj)
    assert "not in the paper" in obj["reconstruction"]
    assert obj["distribution"]["seed"] == 7


def row(rep, example: str, quantity_start: str):
    return next(r for r in rep.rows if r.example == example and r.quantity.startswith(quantity_start))


def test_example1_gain_row_is_computed(rep) -> None:
    r = row(rep, "Example 1", "K_u")
    # the recomputed value is the suite's own Riccati solution, never the published number
    assert not np.allclose(r.recomputed, r.published, atol=1e-3)
    assert r.difference == pytest.approx(float(np.max(np.abs(np.subtract(r.recomputed, r.published)))))
    assert r.verdict in {CONSISTENT, CONTRADICTED}


def test_kw_relation_row_detects_a_wrong_product(rep) -> None:
    from gpc_verify.report.reproduce import _kw_relation_row

    good = row(rep, "Example 1", "K_w = K_u^T K_u")
    assert good.verdict == REPRODUCED
    pub = {"K_u": [[0.2653, 1.0549, 0.7878, 0.6790]],
           "K_w": (np.outer([0.2653, 1.0549, 0.7878, 0.6790], [0.2653, 1.0549, 0.7878, 0.6790]) + 0.01).tolist()}
    assert _kw_relation_row("x", pub).verdict == CONTRADICTED


def test_jstar_rows_compare_lower_bounds(rep) -> None:
    for ex in ("Example 1", "Example 2, eps=5", "Example 2, eps=10"):
        r = row(rep, ex, "J*")
        assert r.verdict in {NOT_REPRODUCIBLE, CONTRADICTED}
        assert "topology" in r.note


def test_figures_written(rep, tmp_path) -> None:
    ids = {f.id for f in rep.figures}
    assert {"fig-ex1-switching", "fig-ex1-cost", "fig-ex1-states", "fig-ex2-switching", "fig-ex2-cost",
            "fig-ex2-states"} <= ids
    for f in rep.figures:
        svg, png = f.write(tmp_path)
        assert svg.read_text().startswith("<svg") and png.read_bytes()[:4] == b"\x89PNG"
        # captions name the paper's figure they redraw; the reconstruction is stated once, in rep.reconstruction
        assert "Redraws the paper's Fig." in f.caption or f.id.startswith("fig-dist")
    assert "Fig. 1 is not in the paper's source" in rep.reconstruction
    assert [k for k in range(2, 8) if f"Fig. {k}." in " ".join(f.caption for f in rep.figures)] == [2, 3, 4, 5, 6, 7]


def test_solver_provenance_of_the_reproduction(rep) -> None:
    assert rep.solvers and rep.solvers["runs"] > 0 and "clarabel" in rep.solvers["version"]
    gains = [r for r in rep.rows if r.quantity.startswith(("K_u (", "K_w (", "gamma ("))]
    assert gains and all(r.solver and {"name", "version", "status"} <= set(r.solver) for r in gains)
