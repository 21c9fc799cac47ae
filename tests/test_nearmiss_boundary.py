"""Near-miss tests of the consensus boundary (search/boundary.py, linearization.py, side_checks.py).

Each test sits a case just inside and just outside a limit, a default or a validation branch of
the boundary search, so that a one-token change (a bound, a default range, a key a consumer reads,
a refused field) changes an observed result:

* the default search range is the spec's value / 100 to * 100, sampled at both ends;
* the synchronous-trajectory record names the linearization the radius used;
* the range and the tolerance are refused naming ``--range`` / ``--tolerance``, just outside
  their intervals, and accepted just inside;
* the grid scan: at least 3 samples, the spec's value added only inside the range, a sample at
  radius exactly 1 is a crossing and is counted once, the bisection stops at its tolerance;
* the settle time of the side checks at ``SETTLE_CHECK_TOL x max(1, |A|)`` either side;
* the period map's Laplacians weigh a never-reset edge by ``persistent_weight``, the random
  signal's growth per interval is the renormalized product's, the central-difference Jacobian is
  the derivative, and each searched parameter sets its own field.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import scipy.linalg as sla

import gpc_verify
from gpc_verify.core.errors import SpecError
from gpc_verify.core.tolerances import SETTLE_CHECK_TOL
from gpc_verify.inputs.spec import load_spec, loads_spec
from gpc_verify.search import cases as FC
from gpc_verify.search.boundary import _search, boundary
from gpc_verify.search.linearization import (
    Linearization,
    _interval_laplacians,
    _jacobians,
    _validated_case,
    _with_parameter,
    period_radius,
)
from gpc_verify.search.side_checks import _settle_time

PKG = Path(gpc_verify.__file__).resolve().parent
CEX = PKG / "counterexamples"


@pytest.fixture(scope="module")
def spec() -> Any:
    return load_spec(CEX / "consensus_resets.toml")     # theorem1, gamma = 5, linear agents


@pytest.fixture(scope="module")
def coarse(spec: Any) -> Any:
    """A coarse boundary search with the default range (3 grid points, a wide final bracket)."""
    return boundary(spec, "gamma", tolerance=0.5, n_grid=3)


# ------------------------------------------------------------------ boundary(): defaults and records


def test_default_range_is_the_specs_value_over_and_times_100(coarse: Any) -> None:
    v = coarse.value_in_spec
    assert v == 5.0
    assert coarse.range == (v / 100.0, v * 100.0)
    assert coarse.to_json()["range"] == [0.05, 500.0]
    xs = [x for x, _ in coarse.samples]
    # the grid spans the range, ends included, and has the spec's value added
    assert xs[0] == pytest.approx(0.05, rel=1e-12) and xs[-1] == pytest.approx(500.0, rel=1e-12)
    assert len(xs) == 4 and 5.0 in xs


def test_synchronous_record_names_the_linearization_the_radius_used(coarse: Any) -> None:
    assert coarse.linearization == "constant"
    assert coarse.synchronous["linearization"] == coarse.linearization
    assert coarse.synchronous["description"].startswith("A (linear agents (1))")
    out = coarse.to_json()
    assert out["synchronous_trajectory"]["linearization"] == out["linearization"] == "constant"


def test_each_x0_sample_names_its_own_linearization_and_trajectory() -> None:
    # x' = x - 1.5 tanh(x): the run's mean settles at the stable equilibrium 0 (Df = -1.5), a
    # mean shifted by the spread of x0 (r = 1.5) escapes (Df -> 0): two attractors, both limits
    text = (CEX / "theorem2_consensus.toml").read_text()
    for old, new in {'f = ["0.05*tanh(x1)"]': 'f = ["-1.5*tanh(x1)"]', "lipschitz = 0.05": "lipschitz = 1.5",
                     "x0 = [[1.0], [-1.0], [0.5], [-0.5]]": "x0 = [[1.75], [-1.25], [0.75], [-0.25]]"}.items():
        assert old in text
        text = text.replace(old, new)
    res = boundary(loads_spec(text), "gamma", 1.0, 100.0, tolerance=0.1, n_grid=4)
    assert res.synchronous["linearization"] == res.linearization == "limit"
    rows = res.to_json()["x0_samples"]
    assert [row["start"] for row in rows] == [pytest.approx([1.75]), pytest.approx([-1.25])]   # 0.25 +- 1.5
    for row in rows:
        assert row["linearization"] == "limit", row
        assert set(row) >= {"start", "linearization", "trajectory", "Df_limit", "radius_in_spec", "same_as_run"}
    escaped = [row for row in rows if row["same_as_run"] is False]
    assert escaped and all(row["trajectory"] == "leaves every compact set" for row in escaped)
    assert all("threshold" in row and row["side"] == "below" for row in escaped)


@pytest.mark.parametrize("lo,hi", [(0.0, 10.0), (-1.0, 10.0), (3.0, 3.0), (4.0, 3.0), (1.0, math.inf),
                                   (math.nan, 10.0)])
def test_a_bad_range_is_refused_naming_the_range(spec: Any, lo: float, hi: float) -> None:
    with pytest.raises(SpecError, match=r"must be 0 < LO < HI") as e:
        boundary(spec, "gamma", lo, hi)
    assert e.value.field == "--range"


@pytest.mark.parametrize("tolerance", [0.0, 1.0, -1e-3, 1.5])
def test_a_tolerance_outside_0_1_is_refused_naming_it(spec: Any, tolerance: float) -> None:
    with pytest.raises(SpecError, match=r"must be in \(0, 1\)") as e:
        boundary(spec, "gamma", 1.0, 20.0, tolerance=tolerance)
    assert e.value.field == "--tolerance"


def test_a_range_and_tolerance_just_inside_are_accepted(spec: Any) -> None:
    res = boundary(spec, "gamma", 1.0, 1.0 + 1e-9, tolerance=0.999, n_grid=3)
    assert res.range == (1.0, 1.0 + 1e-9) and res.tolerance == 0.999


def test_a_given_design_or_a_foreign_parameter_is_refused_naming_the_field() -> None:
    given = load_spec(PKG / "examples" / "example1_published.toml")
    with pytest.raises(SpecError) as e:
        _validated_case(given, "dwell")
    assert e.value.field == "design.method"
    corollary = load_spec(CEX / "corollary1_consensus.toml")
    with pytest.raises(SpecError, match="use epsilon") as e:
        _validated_case(corollary, "gamma")
    assert e.value.field == "design.gamma"
    assert _validated_case(corollary, "epsilon").epsilon is not None


# ------------------------------------------------------------------ the grid scan and the bisection


def test_the_grid_has_at_least_three_samples_and_the_value_only_inside_the_range() -> None:
    def rho(v: float) -> float:
        return v / 3.0

    assert [x for x, _ in _search(rho, 50.0, 1.0, 9.0, 0.5, 1).samples] == pytest.approx([1.0, 3.0, 9.0])
    assert len(_search(rho, 2.0, 1.0, 9.0, 0.5, 1).samples) == 4
    # the value at an end of the range is one grid point, not two
    assert len(_search(rho, 1.0, 1.0, 9.0, 0.5, 3).samples) == 3
    assert len(_search(rho, 9.0, 1.0, 9.0, 0.5, 3).samples) == 3
    assert len(_search(rho, 9.0 * (1 + 1e-9), 1.0, 9.0, 0.5, 3).samples) == 3


def test_a_sample_at_radius_exactly_one_is_one_crossing() -> None:
    def rho(v: float) -> float:
        return v / 3.0                          # exactly 1.0 at the spec's value 3

    res = _search(rho, 3.0, 1.0, 10.0, 1e-6, 4)
    assert (3.0, 1.0) in res.samples
    assert len(res.brackets) == 1 and res.brackets[0][0] == (3.0, 1.0)
    assert res.threshold == pytest.approx(3.0, rel=1e-5)
    assert not any("crossings" in n for n in res.notes)


@pytest.mark.parametrize("tolerance", [1e-2, 1e-4, 1e-6])
def test_the_bisection_stops_once_the_bracket_is_within_its_tolerance(tolerance: float) -> None:
    def rho(v: float) -> float:
        return v / 3.0

    res = _search(rho, 1.0, 0.5, 50.0, tolerance, 5)
    assert res.threshold is not None and res.side == "below"
    assert abs(res.threshold / 3.0 - 1.0) <= tolerance
    # the final bracket is within the tolerance, and the step before was not: it is no narrower
    # than about half of it (the radius moves with v here, so radius_tolerance measures the bracket)
    assert res.radius_tolerance is not None and tolerance / 8 < res.radius_tolerance <= tolerance


def test_a_radius_without_design_is_skipped_with_a_note() -> None:
    def rho(v: float) -> float:
        return math.nan if v > 20.0 else v / 3.0

    res = _search(rho, 1.0, 0.5, 50.0, 1e-4, 5)
    assert res.threshold == pytest.approx(3.0, rel=1e-4)
    assert any("1 grid values have no valid design" in n for n in res.notes)
    clean = _search(lambda v: v / 3.0, 1.0, 0.5, 10.0, 1e-4, 5)
    assert not any("no valid design" in n for n in clean.notes)


# ------------------------------------------------------------------ side checks: the settle time


class _Tanh:
    """``f(x) = tanh(x)`` row-wise (``Df = 1 - tanh(x)^2``), as a case's ``f`` exposes it."""

    def numpy(self) -> Any:
        return np.tanh


def _df_at(level: float) -> float:
    """The ``x > 0`` where ``Df = 1 - tanh(x)^2`` equals ``level``."""
    return float(np.arctanh(math.sqrt(1.0 - level)))


@pytest.mark.parametrize("a,expected", [(1.0, 2), (5.0, 1)])
def test_settle_time_is_read_at_the_tolerance_times_the_scale_of_A(a: float, expected: int) -> None:
    lin = Linearization("limit", np.array([[a]]), "limit", J_inf=np.zeros((1, 1)))
    case = SimpleNamespace(A=[[a]], f=_Tanh())
    t = np.arange(5.0)
    # Df - J_inf along the mean: 1, 1.2 x tol, 0.5 x tol, then ~0: off the limit for |A| = 1 until
    # t = 2, for |A| = 5 (tolerance 5 x tol) until t = 1
    xbar = np.array([[0.0], [_df_at(1.2 * SETTLE_CHECK_TOL)], [_df_at(0.5 * SETTLE_CHECK_TOL)], [40.0], [50.0]])
    assert _settle_time(case, lin, t, xbar) == float(expected)


def test_settle_time_of_a_mean_that_never_or_always_follows_the_limit() -> None:
    lin = Linearization("limit", np.array([[1.0]]), "limit", J_inf=np.zeros((1, 1)))
    case = SimpleNamespace(A=[[1.0]], f=_Tanh())
    t = np.arange(3.0) + 7.0
    assert _settle_time(case, lin, t, np.array([[30.0], [40.0], [50.0]])) == 7.0
    assert _settle_time(case, lin, t, np.array([[30.0], [40.0], [0.0]])) is None
    # off the limit up to the last sample but one: the mean follows it from the last sample on
    assert _settle_time(case, lin, t, np.array([[30.0], [0.0], [50.0]])) == 9.0
    const = Linearization("constant", np.array([[1.0]]), "A")
    assert _settle_time(case, const, t, np.array([[0.0], [0.0], [0.0]])) == 0.0


# ------------------------------------------------------------------ linearization pieces


def test_a_persistent_edge_carries_its_own_weight_in_every_laplacian(spec: Any) -> None:
    case = replace(FC.case_from_spec(spec), graphs=(((0, 1), (1, 2), (2, 3)), ((0, 1), (0, 2), (0, 3))),
                   signal=(0, 1))
    Ls = _interval_laplacians(case, 3.0)
    assert len(Ls) == 2
    assert Ls[0][0, 1] == -3.0 and Ls[0][1, 2] == -1.0 and Ls[0][0, 0] == 3.0 and Ls[0][1, 1] == 4.0
    assert Ls[1][0, 1] == -3.0 and Ls[1][0, 2] == -1.0 and Ls[1][0, 0] == 5.0
    for L in Ls:
        assert np.allclose(L.sum(axis=1), 0.0) and np.allclose(L, L.T)


def test_random_signal_radius_is_the_growth_per_interval_of_the_product(spec: Any) -> None:
    case = replace(FC.case_from_spec(spec), signal=(0, 1, 1, 0, 1))
    des = FC.case_design(case)
    rho = period_radius(case, des, random_signal=True)
    N, d = case.n, case.d
    U = sla.null_space(np.ones((1, N)))
    P = np.kron(U, np.eye(d))
    BK = np.asarray(case.B, float) @ np.asarray(des.K_u, float)
    M = np.eye((N - 1) * d)
    for s in case.signal:
        L = np.zeros((N, N))
        for i, k in case.graphs[s]:
            L[[i, k], [i, k]] += 1.0
            L[i, k] -= 1.0
            L[k, i] -= 1.0
        Acl = np.kron(np.eye(N), np.asarray(case.A, float)) - np.kron(L, BK)
        M = P.T @ sla.expm(Acl * float(case.dwell)) @ P @ M
    expected = float(np.linalg.norm(M, 2)) ** (1.0 / len(case.signal))
    assert rho == pytest.approx(expected, rel=1e-8)
    # the periodic radius of the same signal is another number (the spectral radius of the product)
    assert period_radius(case, des) == pytest.approx(float(np.max(np.abs(np.linalg.eigvals(M)))), rel=1e-8)


def test_central_difference_jacobians_are_the_derivative() -> None:
    X = np.array([[0.0, 1.0], [-2.0, 0.3], [50.0, -7.0]])

    def f(Y: np.ndarray) -> np.ndarray:
        return np.column_stack([np.tanh(Y[:, 0]) * Y[:, 1], np.sin(Y[:, 1])])

    J = _jacobians(f, X)
    for k, (x, y) in enumerate(X):
        exact = np.array([[(1 - np.tanh(x) ** 2) * y, np.tanh(x)], [0.0, np.cos(y)]])
        assert np.max(np.abs(J[k] - exact)) < 1e-6, (k, J[k], exact)


def test_each_searched_parameter_sets_its_own_field(spec: Any) -> None:
    case = FC.case_from_spec(spec)
    assert _with_parameter(case, "gamma", 7.0).gamma == 7.0
    assert _with_parameter(case, "dwell", 0.7).dwell == 0.7 and _with_parameter(case, "dwell", 0.7).gamma == 5.0
    assert _with_parameter(case, "epsilon", 0.3).epsilon == 0.3
    with pytest.raises(SpecError) as e:
        _with_parameter(case, "mu", 1.0)
    assert e.value.field == "--parameter"


# ------------------------------------------------------------------ side checks: the trend's quarters


@pytest.mark.parametrize("direction,level,trend", [("decay", 3e-3, "decay"), ("decay", 5e-3, "undecided"),
                                                   ("decay", 0.5 ** 8, "undecided"),
                                                   ("growth", 5000.0, "growth"), ("growth", 3000.0, "undecided")])
def test_trend_needs_the_last_quarter_beyond_the_third(direction: str, level: float, trend: str) -> None:
    from gpc_verify.search.side_checks import _trend

    # 16 periods of length 1: the envelope 2^-k (2^k) for 12 periods, then a plateau at `level` for the
    # last quarter; the third quarter's largest envelope is 2^-8 = 3.9e-3 (2^12 = 4096), the trend
    # is decided only when the plateau is below (above) it
    base = 0.5 if direction == "decay" else 2.0
    t = np.linspace(0.0, 16.0, 16 * 20 + 1)
    dis = np.where(t <= 12.0, base ** t, level)
    out = _trend(t, dis, 0.0, 1.0)
    assert out["periods"] == 16 and out["trend"] == trend, out
    q3 = base ** 8 if direction == "decay" else base ** 12
    assert out["envelope_q3"] == pytest.approx(q3, rel=1e-12)
    # the sample at t = 12 belongs to periods 11 and 12: a growing envelope's plateau below 2^12
    # leaves the last quarter's largest envelope equal to the third's, not above it
    assert out["envelope_last"] == level and out["envelope_q4"] == max(level, base ** 12)
    assert out["envelope_first"] == pytest.approx(1.0 if direction == "decay" else 2.0, rel=1e-12)
    assert out["window_factor"] == pytest.approx(out["envelope_last"] / out["envelope_first"], rel=1e-12)
    assert (out["rho_sim"] < 1.0) is (direction == "decay")
