"""Near-miss tests of the spec inputs: the exact symbolic Lipschitz bound of eq. (22)'s ``f``
(its literals, its rounding just inside and just outside the declared constant)."""

from __future__ import annotations

import pytest

from gpc_verify.inputs.lipschitz import check_declared
from gpc_verify.inputs.model import Nonlinearity


def _status(expr: str, mu: float) -> str:
    return check_declared(Nonlinearity.parse([expr], mu, 1), n_pairs=100, n_local=0).status


@pytest.mark.parametrize("expr, mu", [
    ("1e-32*x1", 1e-33),                     # a tiny coefficient is not zero
    ("1e-40*sin(x1)", 1e-41),
    ("sin(x1)/0.3333333333333333", 3.0),     # the literal, not 1/3: the constant exceeds 3
    ("1.4142135623730951*x1", 1.414213562373095),   # the literal, not sqrt(2)
])
def test_a_literal_enters_the_symbolic_bound_as_its_decimal(expr: str, mu: float) -> None:
    """Theorem 2's ``||f(x) - f(y)|| <= mu ||x - y||`` is never *proved* for an ``f`` whose
    Lipschitz constant (the literal's exact value) exceeds the declared ``mu``."""
    assert _status(expr, mu) != "proved"


@pytest.mark.parametrize("expr, mu", [("0.1*sin(x1)", 0.1), ("sin(x1)/0.5", 2.0), ("1e-32*x1", 1e-32),
                                      ("1.4142135623730951*x1", 1.4142135623730951)])
def test_a_literal_at_the_declared_constant_is_proved(expr: str, mu: float) -> None:
    assert _status(expr, mu) == "proved"


@pytest.mark.parametrize("expr, proved", [
    # an irrational constant 1.5e-40 (relative) below mu = 2: within the bound's rounding of
    # 1e-40 relative, it is proved
    ("2*exp(-1.5e-40)*sin(x1)", True),
    ("sin(x1)/(0.5*exp(1.5e-40))", True),
    # just above mu: never proved
    ("2*exp(1e-45)*sin(x1)", False),
    ("sin(x1)/(0.5*exp(-1e-45))", False),
])
def test_the_rounded_bound_of_an_irrational_constant_just_inside_and_outside(expr: str, proved: bool) -> None:
    """The bound of a constant that is not rational (50-digit value) is rounded outwards by
    1e-40 relative: a constant 1.5e-40 below the declared mu is proved, one above it never is."""
    assert (_status(expr, 2.0) == "proved") is proved


# ------------------------------------------------------------------ resource limits


def test_parse_size_units_and_refusals() -> None:
    from gpc_verify.inputs.limits import parse_size

    assert parse_size("2G") == 2 * 10**9
    assert parse_size("500M") == 500 * 10**6
    assert parse_size("10kB") == 10**4
    assert parse_size("1T") == 10**12
    assert parse_size("1e9") == 10**9
    assert parse_size(" 7 ") == 7
    for bad, msg in (("0", "must be > 0"), ("-1M", "must be > 0"), ("inf", "must be > 0"),
                     ("lots", "not a size"), ("", "not a size")):
        with pytest.raises(ValueError, match=msg):
            parse_size(bad)


def test_interval_count_saturates_and_is_at_least_one() -> None:
    from gpc_verify.inputs.limits import n_intervals

    assert n_intervals(0.1, 1.0) == 1
    assert n_intervals(1.0, 1.0) == 1 and n_intervals(1.5, 1.0) == 2
    assert n_intervals(1e31, 1.0) == 10**30
    assert n_intervals(float("inf"), 1.0) == 10**30
    assert n_intervals(1e29, 1.0) < 10**30


@pytest.mark.parametrize("dwell, field", [(0.9e-6, "topology.dwell"), (1e-6, "simulation.horizon"),
                                          (0.5, "simulation.horizon")])
def test_too_many_intervals_blame_the_dwell_only_when_it_is_tiny(dwell: float, field: str) -> None:
    """A sub-microsecond dwell time is named as the cause; otherwise the horizon is."""
    from gpc_verify.core.errors import SpecError
    from gpc_verify.inputs.limits import Limits, check_interval_count

    limits = Limits(max_intervals=10)
    check_interval_count(10 * dwell, dwell, limits)
    with pytest.raises(SpecError, match="exceed the limit 10") as e:
        check_interval_count(11 * dwell, dwell, limits)
    assert e.value.field == field


def test_estimate_counts_the_tracked_weights() -> None:
    """The recorded state is ``d + N d + P + 3`` with ``P`` the union of the edges, or every pair."""
    from gpc_verify.inputs.limits import estimate
    from gpc_verify.inputs.resources import bundled_path
    from gpc_verify.inputs.spec import load_spec

    spec = load_spec(bundled_path("counterexample", "consensus_resets"))
    N, d = int(spec.x0.shape[0]), int(spec.agent.d)
    union = len({e for g in spec.topology.graphs for e in g})
    est, pairs = estimate(spec), estimate(spec, pair_weights=True)
    assert est.state_size == d + N * d + union + 3
    assert pairs.state_size == d + N * d + N * (N - 1) // 2 + 3
    assert est.samples == est.intervals * 21 and estimate(spec, samples_per_interval=4).samples == est.intervals * 5
    assert est.memory_bytes == 8 * est.samples * (est.state_size + N * d + union + 8)
    assert est.steps >= est.intervals


# ------------------------------------------------------------------ bundled files


def test_locators_of_bundled_files() -> None:
    from pathlib import Path

    from gpc_verify.core.errors import SpecError
    from gpc_verify.inputs import resources as R

    assert R.is_locator("example:example1") and R.is_locator("counterexample:consensus_resets")
    for text in ("example:", "examples:example1", "example1.toml", "example:sub/x", "C:/specs/x.toml"):
        assert not R.is_locator(text)
    p = R.bundled_path("example", "example1.toml")
    assert p == R.bundled_path("example", "example1") == R.resolve_spec_argument("example:example1")
    assert R.locator(p) == "example:example1"
    assert R.locator(Path("example1.toml")) is None
    assert R.resolve_spec_argument("specs/mine.toml") == Path("specs/mine.toml")
    names = [f.stem for f in R.bundled_files("counterexample")]
    assert names == sorted(names) and "consensus_resets" in names
    with pytest.raises(SpecError, match="no bundled example named 'nope'; known: example1") as e:
        R.bundled_path("example", "nope")
    assert e.value.field == "spec"
    with pytest.raises(ValueError, match="unknown kind"):
        R.bundled_files("figure")


# ------------------------------------------------------------------ matrix and number checks


@pytest.mark.parametrize("scale", [1.0, 1e-3, 1e4])
def test_symmetry_tolerance_just_inside_and_just_outside(scale: float) -> None:
    """A float matrix is symmetric to ``rtol * max(1, max|M|)``: an asymmetry of half that passes
    (and the symmetric part is returned), twice that is refused, naming the field."""
    import numpy as np

    from gpc_verify.core.errors import SpecError
    from gpc_verify.core.tolerances import INPUT_SYMMETRY_RTOL as RTOL
    from gpc_verify.core.validate import check_spd, check_symmetric

    M = scale * np.array([[2.0, 1.0], [1.0, 2.0]])
    allowed = RTOL * max(1.0, 2.0 * scale)
    inside = M.copy()
    inside[1, 0] += allowed / 2
    S = check_symmetric("cost.Q", inside)
    assert np.array_equal(S, S.T) and S[0, 1] == (inside[0, 1] + inside[1, 0]) / 2
    check_spd("cost.Q", inside)
    outside = M.copy()
    outside[1, 0] += 2 * allowed
    with pytest.raises(SpecError, match=r"must be symmetric \(Q\^T = Q\)") as e:
        check_symmetric("cost.Q", outside)
    assert e.value.field == "cost.Q"


def test_positive_definite_boundary_and_number_boundaries() -> None:
    import numpy as np

    from gpc_verify.core.errors import SpecError
    from gpc_verify.core.validate import check_number, check_spd

    check_spd("cost.Q", np.diag([1.0, 1e-9]))
    with pytest.raises(SpecError, match="positive definite; smallest eigenvalue is 0") as e:
        check_spd("cost.Q", np.diag([1.0, 0.0]))
    assert e.value.field == "cost.Q"
    assert check_number("design.gamma", 1e-300, positive=True) == 1e-300
    assert check_number("agent.lipschitz", 0.0, nonneg=True) == 0.0
    assert check_number("x", -1.0) == -1.0 and check_number("x", np.int64(3)) == 3.0
    with pytest.raises(SpecError, match="must be > 0, got 0"):
        check_number("design.gamma", 0.0, positive=True)
    with pytest.raises(SpecError, match="must be >= 0, got -1e-300"):
        check_number("agent.lipschitz", -1e-300, nonneg=True)
    with pytest.raises(SpecError, match="must be finite"):
        check_number("design.gamma", float("-inf"))
    with pytest.raises(SpecError, match="must be a number, got bool"):
        check_number("design.gamma", False)
