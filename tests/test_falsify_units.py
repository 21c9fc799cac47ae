"""Unit tests of the falsifier's parts (gpc_verify/search/cases.py, margins.py, properties.py, falsify.py),
each on a hand-made input.

* the search spaces draw what they are documented to draw (agents, horizons, bounds, the
  Corollary-1 construction of ``corollary_cases``), checked on seeded draws without simulating;
* the optimizer's parametrization ``_params`` reproduces the case it starts from, for every
  kind of case (Theorem / Corollary / given design, one or several graphs, tuned A);
* the robustness margins on hand-computed runs: the number, its sign (``< 0`` is a violation),
  the index of the worst time, and the boundary of every strict/non-strict comparison;
* the bookkeeping of :func:`run_property` (every case counted once) and of :func:`falsify`
  (budget, evaluations per phase, when differential evolution runs);
* the given-gain design's checks at their exact boundaries.
"""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

from gpc_verify.core import tolerances
from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import Check, Verdict
from gpc_verify.design.methods import Design, design_theorem1, theorem1_lhs
from gpc_verify.inputs.model import Nonlinearity
from gpc_verify.inputs.spec import parse_spec
from gpc_verify.search import cases as FC
from gpc_verify.search import falsify as F
from gpc_verify.search import margins as FM
from gpc_verify.search import properties as FP
from gpc_verify.search.reproducible import controlled, settings_for

PATH3 = ((0, 1), (1, 2))
TRI3 = ((0, 1), (1, 2), (0, 2))


def _draws(strategy: st.SearchStrategy[Any], n: int = 150, seed: int = 0) -> list[Any]:
    out: list[Any] = []

    @settings_for(n)
    @hypothesis_seed(seed)
    @given(strategy)
    def run(case: Any) -> None:
        out.append(case)

    with controlled():
        run()
    return out


def _case(**kw: Any) -> FC.Case:
    """A small linear Theorem-1 case (two agents, one edge, scalar state)."""
    base = dict(A=np.array([[0.5]]), B=np.array([[1.0]]), Q=np.array([[1.0]]), method="theorem1",
                graphs=(((0, 1),),), dwell=1.0, signal=(0,), x0=np.array([[1.0], [-1.0]]), horizon=1.0,
                gamma=1.0)
    base.update(kw)
    return FC.Case(**base)  # type: ignore[arg-type]


def _design(gamma: float | None = 1.0, epsilon: float | None = None) -> Design:
    return Design("given", gamma, epsilon, np.eye(1), np.eye(1), np.eye(1), [Check("test", 0.0, 0.0, True)], {})


# ======================================================================================
# search spaces
# ======================================================================================


@pytest.fixture(scope="module")
def corollary_draws() -> list[FC.Case]:
    return _draws(FC.corollary_cases(), 150, seed=1)


def test_corollary_cases_construction(corollary_draws: list[FC.Case]) -> None:
    """Docstring of corollary_cases: two agents on one edge, d = 2, unit-norm B, an unstable mode
    whose eigenvector is nearly orthogonal to B and a stable one, both controllable; the
    unstable eigenvector is ``B_perp + off B`` and the stable one ``B_perp + c B``."""
    offs, cs, thetas, lam_us, lam_ss, angles = set(), set(), set(), set(), set(), set()
    for c in corollary_draws:
        assert c.method == "corollary1" and c.n == 2 and c.d == 2 and c.B.shape == (2, 1)
        assert c.graphs == (((0, 1),),) and c.signal == (0,) and c.dwell == c.horizon == 40.0
        assert c.gamma is None and c.objective is None and c.f is None
        assert np.linalg.norm(c.B) == pytest.approx(1.0, abs=1e-12)
        b = c.B[:, 0]
        bp = np.array([b[1], -b[0]])
        thetas.add(round(math.atan2(b[0], b[1]) / (math.pi / 2), 9))
        w, V = np.linalg.eig(c.A)
        assert np.all(np.abs(w.imag) < 1e-9)
        order = np.argsort(w.real)
        lam_s, lam_u = float(w.real[order[0]]), float(w.real[order[1]])
        lam_us.add(round(lam_u, 4))
        lam_ss.add(round(lam_s, 4))
        for idx, coeffs in ((order[1], offs), (order[0], cs)):
            v = V[:, idx].real
            v = v / (v @ bp)          # normalize the B_perp component to 1
            coeffs.add(round(float(v @ b), 4))
        # both modes controllable: rank [B, AB] = 2
        assert np.linalg.matrix_rank(np.column_stack([c.B, c.A @ c.B])) == 2
        # the two agents start at x and -x with |x| = 1
        x = c.x0[0]
        assert np.allclose(c.x0[1], -x) and np.linalg.norm(x) == pytest.approx(1.0)
        angles.add(round(math.atan2(x[1], x[0]), 6))
        assert c.Q[0, 1] == c.Q[1, 0] == 0.0
    assert thetas == {0.0, 0.25, 0.5, 0.75, 1.0}
    assert lam_us == {0.25, 0.5, 1.0} and lam_ss == {-2.0, -1.0, -0.5}
    assert offs == {0.05, 0.1, 0.2, -0.1}          # nearly orthogonal to B
    assert cs == {0.5, 1.0, -0.5, 2.0}
    assert angles == {round(a, 6) for a in (0.0, 0.5, 1.0, 1.5, 2.0, 2.5)}
    assert {c.epsilon for c in corollary_draws} == {0.2, 0.1, 0.5, 1.0}
    assert {(c.Q[0, 0], c.Q[1, 1]) for c in corollary_draws} == {
        (a, b) for a in (0.01, 0.05, 0.1) for b in (0.05, 0.01, 0.1)}


def test_corollary_cases_horizon_argument() -> None:
    c = _draws(FC.corollary_cases(horizon=7.0), 3)[0]
    assert c.dwell == c.horizon == 7.0


def test_consensus_cases_space() -> None:
    """Edge-disjoint spanning trees switched periodically, unstable A, large gamma, small Q."""
    cases = _draws(FC.consensus_cases(), 150)
    for c in cases:
        assert c.method == "theorem1" and c.n in (4, 5) and c.signal == (0, 1) and c.horizon == 20.0
        g0, g1 = set(c.graphs[0]), set(c.graphs[1])
        assert len(c.graphs) == 2 and not g0 & g1 and len(g0) == len(g1) == c.n - 1
        assert c.x0.shape == (c.n, c.d) and np.abs(c.x0).max() <= 2.0
        assert np.array_equal(c.Q, c.Q[0, 0] * np.eye(c.d))
        assert np.max(np.linalg.eigvals(c.A).real) > 0        # unstable
        if c.d == 1:
            assert c.B.tolist() == [[1.0]]
        assert c.B.shape == (c.d, 1) and np.abs(c.A).max() <= 2.0 + 1e-9
    assert {c.n for c in cases} == {4, 5} and {c.d for c in cases} == {1, 2}
    assert sum(c.d == 1 for c in cases) > sum(c.d == 2 for c in cases)   # d = 1 drawn twice as often
    assert {float(c.A[0, 0]) for c in cases if c.d == 1} == {1.0, 0.5, 2.0, 1.5}
    assert {float(c.Q[0, 0]) for c in cases} == {0.05, 0.01, 0.1, 0.02, 0.5}
    assert {c.gamma for c in cases} == {5.0, 10.0, 20.0, 2.0, 50.0}
    assert {c.dwell for c in cases} == {0.2, 0.1, 0.3, 0.5}
    assert max(np.abs(c.x0).max() for c in cases) > 1.5
    assert {c.horizon for c in _draws(FC.consensus_cases(horizon=3.0), 3)} == {3.0}


def test_switching_cases_space() -> None:
    """Two or three graphs on 3..5 agents (edge-disjoint spanning trees or a graph set with a
    path/star fallback), a single-input agent, large gamma, horizon = intervals * dwell."""
    cases = _draws(FC.switching_cases(), 150)
    path = {n: tuple((i, i + 1) for i in range(n - 1)) for n in (3, 4, 5)}
    star = {n: tuple((0, k) for k in range(1, n)) for n in (3, 4, 5)}
    other_second = 0
    for c in cases:
        assert c.method == "theorem1" and 3 <= c.n <= 5 and len(c.graphs) in (2, 3)
        assert len(set(map(frozenset, c.graphs))) == len(c.graphs)
        assert c.signal == tuple(range(len(c.graphs)))
        assert c.horizon == pytest.approx(6 * c.dwell)
        assert c.B.shape[1] == 1 and c.d <= 2
        assert np.abs(c.x0).max() <= 3.0
        # three agents: always a drawn graph set (edge-disjoint spanning trees need four)
        if c.n == 3 and len(c.graphs) == 2 and set(c.graphs[1]) not in (set(path[3]), set(star[3])):
            other_second += 1
    # a drawn two-graph set is kept as drawn (the path/star fallback is for a set of one graph)
    assert other_second > 0
    assert {c.n for c in cases} == {3, 4, 5} and {len(c.graphs) for c in cases} == {2, 3}
    assert {c.gamma for c in cases} == {10.0, 5.0, 20.0, 50.0, 2.0}
    assert {c.dwell for c in cases} == {0.5, 0.2, 1.0, 0.1}
    assert {c.d for c in cases} == {1, 2}
    assert max(np.abs(c.x0).max() for c in cases) > 2.0
    # four agents or more: sometimes two edge-disjoint spanning trees
    assert any(len(c.graphs) == 2 and not set(c.graphs[0]) & set(c.graphs[1]) and c.n == 4 for c in cases)
    for c in _draws(FC.switching_cases(horizon_intervals=3), 10):
        assert c.horizon == pytest.approx(3 * c.dwell)


@pytest.fixture(scope="module")
def generic_draws() -> list[FC.Case]:
    return _draws(FC.generic_cases(methods=FC.ALL_METHODS), 150)


def test_generic_cases_space(generic_draws: list[FC.Case]) -> None:
    cases = generic_draws
    assert {c.method for c in cases} == set(FC.ALL_METHODS)
    for c in cases:
        assert 2 <= c.n <= 4 and c.d <= 2 and 1 <= len(c.graphs) <= 3 and c.horizon == 3.0
        assert np.abs(c.x0).max() <= 2.0
        assert c.B.shape[1] <= 2
        cor = c.method in FC.COROLLARY_METHODS
        assert (c.gamma is None) == cor and (c.epsilon is None) == (not cor)
        assert (c.f is not None) == (c.method in ("theorem2", "corollary2"))
        if cor:
            assert 0.5 <= c.epsilon <= 20.0
            assert np.max(np.linalg.eigvalsh(c.B @ c.B.T)) <= 1 + 1e-9     # lambda_max(BB^T) <= 1
        else:
            assert 0.2 <= c.gamma <= 20.0
        if c.f is not None:
            assert c.f.lipschitz > 0 and c.mu == c.f.lipschitz
        assert np.all(np.linalg.eigvalsh(c.Q) > 0) and np.linalg.cond(c.Q) <= 10.0 + 1e-9
        assert len(c.topology().intervals(c.horizon)) >= 1
    assert max(np.abs(c.x0).max() for c in cases) > 1.5
    assert {c.n for c in cases} == {2, 3, 4} and {len(c.graphs) for c in cases} == {1, 2, 3}
    assert {c.d for c in cases} == {1, 2}
    assert max(c.gamma for c in cases if c.gamma) > 10 and min(c.gamma for c in cases if c.gamma) < 1
    assert max(c.epsilon for c in cases if c.epsilon) > 10 and min(c.epsilon for c in cases if c.epsilon) < 0.75
    assert min(c.gamma for c in cases if c.gamma) < 0.3
    c1 = _draws(FC.generic_cases(methods=("corollary1",), objectives=("trace_R",)), 5)
    assert {c.objective for c in c1} == {"trace_R"}


def test_published_gain_cases_space() -> None:
    """Example 1's system and gains, six agents, dwell 0.5 s, a random signal over 20 s."""
    spec, design = FC._example1_published()
    cases = _draws(FC.published_gain_cases(), 40)
    for c in cases:
        assert c.n == 6 and c.dwell == 0.5 and c.horizon == 20.0 and len(c.signal) == 40
        assert 1 <= len(c.graphs) <= 4 and set(c.signal) <= set(range(len(c.graphs)))
        assert np.array_equal(c.x0, spec.x0) and c.method == "given"
        assert c.design_factory is not None and c.design_factory(c) is design
        assert c.gamma == design.gamma and np.array_equal(c.K_u, design.K_u)
    assert {len(c.graphs) for c in cases} >= {1, 4}
    assert any(len(set(c.signal)) == len(c.graphs) > 1 for c in cases)


_SPACES = {
    # claim: (methods, horizons of the generic part, resets)
    "consensus": ({"theorem1"}, {20.0}, {"one"}),
    "jx_le_jstar": ({"theorem1", "theorem2"}, {4.0, 10.0}, {"one"}),
    "jx_le_jstar_corollary": (set(FC.COROLLARY_METHODS), {5.0, 40.0}, {"one"}),
    "jx_le_jstar_corollary_repaired": (set(FC.COROLLARY_METHODS), {5.0, 40.0}, {"one"}),
    "vdot_identity": ({"theorem1", "corollary1"}, {2.0}, {"one"}),
    "vdot_nonpositive": (set(FC.ALL_METHODS), {3.0}, {"one"}),
    "weights_bounded": (set(FC.ALL_METHODS), {3.0}, {"one"}),
    "consensus_keep": (set(FC.ALL_METHODS), {10.0, 20.0}, {"keep"}),
    "consensus_hold": (set(FC.ALL_METHODS), {10.0, 20.0}, {"hold"}),
}


@pytest.mark.parametrize("claim", sorted(_SPACES))
def test_claim_search_spaces(claim: str) -> None:
    methods, horizons, resets = _SPACES[claim]
    cases = _draws(FC._space(claim), 150 if "corollary" in claim else 60)
    assert {c.method for c in cases} == methods
    assert {c.horizon for c in cases} == horizons
    assert {c.reset for c in cases} == resets
    if claim == "jx_le_jstar":   # corollary_cases recast as Theorem-1 cases (gamma 5)
        assert {c.gamma for c in cases if c.horizon == 10.0} == {5.0}
        assert all(c.epsilon is None for c in cases)
    if claim.startswith("consensus_"):    # consensus_cases (4..5 agents) or generic cases (2..4 agents)
        assert max(c.n for c in cases) == 5 and max(c.n for c in cases if c.horizon == 10.0) == 4


def test_v_nonincreasing_space_is_switching_cases() -> None:
    for c in _draws(FC._space("v_nonincreasing"), 20):
        assert len(c.graphs) >= 2 and c.horizon == pytest.approx(6 * c.dwell)
        assert c.gamma in (10.0, 5.0, 20.0, 50.0, 2.0)


@pytest.mark.parametrize("claim", ["consensus_small_gamma", "jx_le_jx0_small_gamma"])
def test_small_gamma_space(claim: str) -> None:
    """gamma = u * 2 min lambda_2 with u in {1, 0.99, 0.9, 0.5, 0.2}; resets 'one' and 'keep'."""
    cases = _draws(FC._space(claim), 80)
    us = {round(c.gamma / (2.0 * FC.min_lambda2(c)), 9) for c in cases}
    assert us == {1.0, 0.99, 0.9, 0.5, 0.2}
    assert {c.reset for c in cases} == {"one", "keep"}
    assert all(FM.CLAIMS[claim].scope(c) is None for c in cases[:5])   # in scope: gamma <= 2 lambda_2
    assert {c.horizon for c in cases} == {20.0}


def test_property_spaces_and_settings() -> None:
    """Horizons of the property counts: the run_property spaces."""
    want = {"vdot_identity": {2.0}, "vdot_nonpositive": {2.0}, "jx_le_jstar": {4.0},
            "jx_le_jstar_corollary": {4.0}, "weights_bounded": {4.0}, "consensus": {10.0},
            "published_gains": {20.0}}
    for name, hs in want.items():
        cases = _draws(FP.PROPERTIES[name].space(), 3 if name == "published_gains" else 12)
        assert {c.horizon for c in cases} == hs, name
    for name in ("v_nonincreasing", "v_jumps_bookkeeping"):
        for c in _draws(FP.PROPERTIES[name].space(), 12):
            assert c.horizon == pytest.approx(4 * c.dwell), name   # four intervals
    assert {c.method for c in _draws(FP.PROPERTIES["jx_le_jstar"].space(), 30)} == set(FC.THEOREM_METHODS)
    assert {c.method for c in _draws(FP.PROPERTIES["jx_le_jstar_corollary"].space(), 30)} == set(FC.COROLLARY_METHODS)
    assert max(c.n for c in _draws(FP.PROPERTIES["consensus"].space(), 30)) <= 4
    assert FP.PROPERTIES["v_jumps_bookkeeping"].tolerance == tolerances.V_BOOKKEEPING_TOL


# ======================================================================================
# the optimizer's parametrization
# ======================================================================================


def _roundtrip(case: FC.Case, claim: str) -> tuple[list, np.ndarray, list, FC.Case]:
    bounds, x, integ, build = F._params(case, claim)
    assert len(bounds) == len(x) == len(integ)
    for (lo, hi), v in zip(bounds, x):
        assert lo <= v <= hi
    return bounds, x, integ, build(x)


def test_params_theorem_single_graph() -> None:
    case = _case(x0=np.array([[1.0, -5.0], [0.5, 2.0], [0.25, 0.0]]), A=np.eye(2), B=np.eye(2), Q=np.eye(2),
                 graphs=(PATH3,), gamma=4.0)
    bounds, x, integ, back = _roundtrip(case, "jx_le_jstar")
    assert bounds == [(-3.0, 3.0)] * 6 + [(-1.0, math.log10(50.0))]
    assert integ == [False] * 7
    assert x[1] == -3.0                       # x0 clipped to the search box
    assert x[-1] == pytest.approx(math.log10(4.0))
    assert np.array_equal(back.x0, np.clip(case.x0, -3, 3))
    assert back.gamma == pytest.approx(4.0, rel=1e-12)
    assert back.dwell == case.dwell and back.signal == case.signal and back.horizon == case.horizon
    assert np.array_equal(back.A, case.A) and back.epsilon is None


@pytest.mark.parametrize("sig, L", [((0, 1, 0), 3), ((1,), 2), ((0, 1) * 5, 6)])
def test_params_theorem_several_graphs(sig: tuple[int, ...], L: int) -> None:
    case = _case(x0=np.array([[1.0], [-1.0], [0.5]]), graphs=(PATH3, TRI3), dwell=0.3, signal=sig, horizon=2.0,
                 gamma=2.0)
    bounds, x, integ, back = _roundtrip(case, "jx_le_jstar")
    assert bounds == [(-3.0, 3.0)] * 3 + [(-1.0, math.log10(50.0)), (0.05, 1.0)] + [(0.0, 1.0)] * L
    assert integ == [False] * 5 + [True] * L
    assert np.array_equal(back.x0, case.x0) and back.gamma == pytest.approx(2.0)
    assert back.dwell == 0.3 and back.horizon == 2.0
    padded = (list(sig) + [sig[-1]] * L)[:L]
    assert back.signal == tuple(padded)
    # another point of the box: every parameter lands where it belongs
    theta = np.array([0.1, 0.2, 0.3, 0.0, 0.7] + [1.0, 0.0] * L)[: 5 + L]
    c2 = F._params(case, "jx_le_jstar")[3](theta)
    assert c2.x0.tolist() == [[0.1], [0.2], [0.3]] and c2.gamma == 1.0 and c2.dwell == 0.7
    assert c2.signal == tuple(int(v) for v in theta[5:])


def test_params_v_nonincreasing_shortens_the_horizon() -> None:
    for sig, intervals in (((0, 1), 4), ((0, 1, 0, 1, 0), 6)):
        case = _case(x0=np.array([[1.0], [-1.0], [0.5]]), graphs=(PATH3, TRI3), dwell=0.3, signal=sig,
                     horizon=9.0)
        back = _roundtrip(case, "v_nonincreasing")[3]
        assert back.horizon == pytest.approx(0.3 * intervals)   # max(4, L + 1) intervals
        assert back.signal == sig


def test_params_corollary_tunes_A() -> None:
    A = np.array([[0.1, 2.0], [-4.0, 0.3]])
    case = _case(A=A, B=np.array([[0.0], [1.0]]), Q=np.eye(2), method="corollary1", gamma=None, epsilon=0.5,
                 x0=np.array([[1.0, 0.0], [0.0, 1.0]]))
    bounds, x, integ, back = _roundtrip(case, "jx_le_jstar_corollary")
    assert bounds == [(-3.0, 3.0)] * 4 + [(-1.0, math.log10(20.0))] + [(-3.0, 3.0)] * 4
    assert back.epsilon == pytest.approx(0.5) and back.gamma is None
    assert np.array_equal(back.A, np.clip(A, -3, 3)) and np.array_equal(back.x0, case.x0)
    theta = np.arange(9, dtype=float) / 10
    c2 = F._params(case, "jx_le_jstar_corollary")[3](theta)
    assert c2.A.tolist() == [[0.5, 0.6], [0.7, 0.8]] and c2.epsilon == pytest.approx(10 ** 0.4)
    # other claims leave A alone
    b2, _, _, build = F._params(case, "vdot_nonpositive")
    assert len(b2) == 5 and np.array_equal(build(np.zeros(5)).A, A)
    # no epsilon yet: the search starts at epsilon = 1
    assert F._params(replace(case, epsilon=None), "vdot_nonpositive")[1][-1] == 0.0


def test_params_given_designs() -> None:
    # given gains without epsilon: gamma is searched (Theorem 1 checks)
    case = _case(method="given", gamma=3.0, K_u=np.eye(1), R=np.eye(1))
    bounds, x, _, back = _roundtrip(case, "jx_le_jstar")
    assert len(bounds) == 3 and back.gamma == pytest.approx(3.0)
    # with epsilon (corollary checks): neither gamma nor epsilon is a parameter
    case_e = replace(case, epsilon=0.5)
    bounds, x, _, back = _roundtrip(case_e, "jx_le_jstar")
    assert len(bounds) == 2 and back.gamma == 3.0 and back.epsilon == 0.5
    # a Theorem case without gamma: the search starts at gamma = 1
    assert F._params(_case(gamma=None), "jx_le_jstar")[1][-1] == 0.0


def test_round_case() -> None:
    case = _case(x0=np.array([[1.23456], [-0.98765]]), gamma=1.234567, dwell=0.123456, horizon=12.34567,
                 A=np.array([[0.123456789]]), epsilon=0.0456789)
    r = F.round_case(case)
    assert r.x0.tolist() == [[1.235], [-0.988]]
    assert (r.gamma, r.epsilon, r.dwell, r.horizon) == (1.235, 0.04568, 0.1235, 12.35)
    assert r.A.tolist() == [[0.1235]]
    assert F.round_case(replace(case, epsilon=None)).epsilon is None


# ======================================================================================
# cases
# ======================================================================================


def test_case_from_spec_takes_x0_and_horizon_in_place_of_missing_sections() -> None:
    """A spec without [initial] and [simulation] is refused naming the missing field, unless the
    caller supplies x0 and the horizon (the spec attack's placeholders)."""
    c = _case(x0=np.array([[1.0], [0.0], [2.0]]), A=np.zeros((1, 1)), B=np.eye(1), Q=np.eye(1), graphs=(PATH3,),
              signal=(0,), dwell=0.5, horizon=2.0)
    doc = c.spec_dict()
    del doc["initial"], doc["simulation"]
    spec = parse_spec(doc)
    with pytest.raises(SpecError) as err:
        FC.case_from_spec(spec)
    assert err.value.field == "initial.x0"
    with pytest.raises(SpecError) as err:
        FC.case_from_spec(spec, x0=np.zeros((3, 1)))
    assert err.value.field == "simulation.horizon"
    back = FC.case_from_spec(spec, x0=np.array([[3.0], [1.0], [0.0]]), horizon=7.0)
    assert back.x0.tolist() == [[3.0], [1.0], [0.0]] and back.horizon == 7.0 and back.graphs == c.graphs
    # the spec's own values when it has them
    assert FC.case_from_spec(parse_spec(c.spec_dict())).horizon == 2.0


def test_case_basics_and_spec_round_trip(tmp_path) -> None:  # noqa: ANN001
    c = _case(x0=np.array([[1.0, 0.0], [0.0, 1.0], [2.0, 2.0]]), A=np.zeros((2, 2)), B=np.eye(2), Q=np.eye(2),
              graphs=(PATH3, TRI3), signal=(1, 0), dwell=0.5, horizon=2.0)
    assert c.n == 3 and c.d == 2 and c.mu == 0.0
    f = Nonlinearity(("0.25*sin(x1)", "0"), 0.25)
    assert replace(c, f=f).mu == 0.25
    doc = c.spec_dict()
    assert doc["topology"]["graphs"] == [[[1, 2], [2, 3]], [[1, 2], [2, 3], [1, 3]]]
    assert doc["title"] == "gpc_verify.search.falsify case" and "protocol" not in doc and "notes" not in doc
    assert "K_u" not in doc["design"] and doc["design"] == {"method": "theorem1", "gamma": 1.0}
    back = FC.case_from_spec(parse_spec(doc))
    assert [set(g) for g in back.graphs] == [set(g) for g in c.graphs]
    assert back.signal == c.signal and back.dwell == c.dwell
    assert np.array_equal(back.x0, c.x0) and back.horizon == c.horizon and back.reset == "one"
    doc2 = replace(c, reset="keep", note="n", title="t").spec_dict()
    assert doc2["protocol"] == {"reset": "keep"} and doc2["notes"] == "n" and doc2["title"] == "t"
    g = replace(c, method="given", K_u=np.ones((2, 2)), R=np.eye(2), epsilon=0.5)
    dg = g.spec_dict()["design"]
    assert dg["K_u"] == [[1.0, 1.0], [1.0, 1.0]] and dg["R"] == [[1.0, 0.0], [0.0, 1.0]] and dg["epsilon"] == 0.5
    # write_spec creates missing folders and may overwrite
    p = tmp_path / "a" / "b" / "c.toml"
    assert F.write_spec(doc, p) == p and p.exists()
    F.write_spec(doc, p)
    F.write_spec(doc, tmp_path / "a" / "d.toml")


def test_min_lambda2_and_scopes() -> None:
    c = _case(x0=np.array([[1.0], [0.0], [-1.0]]), graphs=(PATH3, TRI3), signal=(0,))
    assert FC.min_lambda2(c) == pytest.approx(1.0)                   # path on 3 nodes: 0, 1, 3
    assert FC.min_lambda2(replace(c, signal=(1,))) == pytest.approx(3.0)  # triangle: 0, 3, 3
    assert FC.min_lambda2(replace(c, signal=(1, 0))) == pytest.approx(1.0)
    for reset in ("one", "keep", "hold"):
        r = replace(c, reset=reset)
        assert (FM._scope_keep(r) is None) == (reset == "keep")
        assert (FM._scope_hold(r) is None) == (reset == "hold")
        ev = FM.evaluate("consensus_hold", r)
        assert (ev.status == "out_of_scope") == (reset != "hold")
        assert ev.tolerance == 0.0 and (ev.conclusive is False or reset == "hold")
    # gamma <= 2 min lambda_2 is in scope, the boundary included
    lam = FC.min_lambda2(c)
    assert FM._scope_small_gamma(replace(c, gamma=2.0 * lam)) is None
    assert FM._scope_small_gamma(replace(c, gamma=2.0 * lam * 0.5)) is None
    why = FM._scope_small_gamma(replace(c, gamma=2.0 * lam * 1.001))
    assert why is not None and "> 2 min lambda_2" in why
    assert "no design" in FM._scope_small_gamma(replace(c, method="nope"))
    small = FC._small_gamma(c, 0.5)
    assert small.gamma == pytest.approx(0.5 * 2.0 * lam)


# ======================================================================================
# evaluations and margins on hand-made runs
# ======================================================================================


def test_evaluation_flags() -> None:
    E = FM.Evaluation
    assert E(-0.1, "ok", True, tolerance=0.1).violated is False      # -tolerance itself holds
    assert E(-0.1000001, "ok", True, tolerance=0.1).violated is True
    assert E(-1.0, "ok", False).violated is False and E(-1.0, "ok", False).decided is False
    assert E(-1.0, "too_short", True).decided is False and E(-1.0, "too_short", True).in_scope
    assert not E(math.nan, "out_of_scope", False).in_scope and E(0.0, "ok", True).decided
    assert E(0.0, "ok", True).tolerance == 0.0 and E(0.0, "ok", True).details == {}


def _sim(**kw: Any) -> SimpleNamespace:
    return SimpleNamespace(**kw)


def test_margin_jx_le_jstar_hand_computed() -> None:
    t = np.array([0.0, 1.0, 2.0])
    sim = _sim(t=t, J_x=np.array([0.5, 2.2, 3.0]), J_star=np.array([1.0, 2.0, 4.0]),
               J_star_corollary=np.array([1.0, 4.0, 2.0]), disagreement=np.array([1.0, 0.5, 1e-5]))
    m, concl, det = FM.CLAIMS["jx_le_jstar"].margin(_case(), _design(), sim)
    assert m == pytest.approx(-0.1) and concl is True               # 1 - 2.2 / 2 at t = 1
    assert det["t_worst"] == 1.0 and det["J_x_worst"] == 2.2 and det["J_star_worst"] == 2.0
    assert det["final_margin"] == pytest.approx(0.25) and det["J_x_final"] == 3.0 and det["J_star_final"] == 4.0
    assert det["converged"] is True and det["disagreement_ratio_final"] == pytest.approx(1e-5)
    assert det["paper_form_refuted"] is False
    m, _, det = FM.CLAIMS["jx_le_jstar_corollary"].margin(_case(), _design(), sim)
    assert m == pytest.approx(-0.5) and det["t_worst"] == 2.0 and det["paper_form_refuted"] is True
    # not converged at the horizon: only the finite-horizon form is refuted
    m, _, det = FM.CLAIMS["jx_le_jstar_corollary"].margin(_case(), _design(),
                                                          replace_ns(sim, disagreement=np.array([1.0, 0.5, 2e-4])))
    assert det["converged"] is False and det["paper_form_refuted"] is False
    # boundaries: the converged ratio itself counts as converged; a final margin of exactly -J_TOL does not refute
    sim_b = _sim(t=t, J_x=np.array([0.0, 0.0, 1e6 + 1.0]), J_star=np.array([1.0, 1.0, 1e6]),
                 J_star_corollary=None, disagreement=np.array([1.0, 0.5, 1e-4]))
    m, _, det = FM.CLAIMS["jx_le_jstar"].margin(_case(), _design(), sim_b)
    assert det["converged"] is True and det["final_margin"] == -tolerances.J_TOL and det["paper_form_refuted"] is False
    m, concl, det = FM.CLAIMS["jx_le_jstar_corollary"].margin(_case(), _design(), sim_b)
    assert math.isnan(m) and concl is False and "unavailable" in det["reason"]
    # a zero bound is guarded, and a J_x above it is a violation
    m, _, _ = FM.CLAIMS["jx_le_jstar"].margin(_case(), _design(), _sim(
        t=t, J_x=np.array([0.0, 1e-300, 1e-300]), J_star=np.zeros(3), J_star_corollary=None,
        disagreement=np.ones(3)))
    assert m < 0


def replace_ns(ns: SimpleNamespace, **kw: Any) -> SimpleNamespace:
    return SimpleNamespace(**{**vars(ns), **kw})


def test_converged_ratio() -> None:
    assert FM._converged(_sim(disagreement=np.array([2.0, 5.0, 3.0, 1.0]))) == 0.5
    assert FM._converged(_sim(disagreement=np.array([0.0, 1.0, 0.0]))) == 0.0


def test_margin_v_nonincreasing_hand_computed() -> None:
    # a switching instant at t = 0.5 appears twice in the grid
    sim = _sim(t=np.array([0.0, 0.5, 0.5, 1.0, 1.5]), V=np.array([2.0, 1.8, 1.9, 1.9, 1.6]),
               V_jumps=[{"before": 1.8, "after": 1.9}, {"before": 1.0, "after": 0.5},
                        {"before": 0.0, "after": 2e-7}],
               max_increase_between_switches=0.0)
    m, concl, det = FM.CLAIMS["v_nonincreasing"].margin(_case(), _design(), sim)
    assert m == pytest.approx(-0.05) and concl is True          # -(1.9 - 1.8) / V(0)
    assert det["largest_increase"] == pytest.approx(0.1) and det["t_largest_increase"] == 0.5
    assert det["at_switching_instant"] is True and det["max_jump"] == pytest.approx(0.1)
    assert det["increasing_jumps"] == 1 and det["switching_instants"] == 3 and det["V0"] == 2.0
    assert det["max_increase_between_switches"] == 0.0
    # an increase between switching instants; a jump of exactly V_TOL * V(0) is not an increase
    sim2 = _sim(t=np.array([0.0, 0.5, 1.0, 1.5]), V=np.array([1.0, 0.5, 0.7, 0.7]),
                V_jumps=[{"before": 0.0, "after": 1e-7}], max_increase_between_switches=0.2)
    m, _, det = FM.CLAIMS["v_nonincreasing"].margin(_case(), _design(), sim2)
    assert m == pytest.approx(-0.2) and det["t_largest_increase"] == 1.0 and det["at_switching_instant"] is False
    assert det["increasing_jumps"] == 0
    sim3 = _sim(t=np.array([0.0, 1.0]), V=np.array([1.0, 0.5]), V_jumps=[], max_increase_between_switches=None)
    m, _, det = FM.CLAIMS["v_nonincreasing"].margin(_case(), _design(), sim3)
    assert m == 0.5 and det["max_jump"] is None
    m, concl, _ = FM.CLAIMS["v_nonincreasing"].margin(_case(), _design(), replace_ns(sim3, V=None))
    assert math.isnan(m) and concl is False


def test_margins_vdot_and_weights_hand_computed() -> None:
    sim = _sim(t=np.array([0.0, 1.0, 2.0]), vdot_actual=np.array([-1.0, 0.2, -3.0]),
               vdot_formula=np.array([-1.0, 0.7, -3.0]), max_weight=5e5)
    m, concl, det = FM.CLAIMS["vdot_nonpositive"].margin(_case(), _design(), sim)
    assert m == pytest.approx(-0.2 / 3.0) and concl is True and det["t"] == 1.0 and det["scale"] == 3.0
    assert det["max_vdot"] == 0.2
    m, concl, det = FM.CLAIMS["vdot_identity"].margin(_case(), _design(), sim)
    assert m == pytest.approx(-0.5 / 3.0) and concl is True and det["t"] == 1.0
    assert det["max_abs_error"] == pytest.approx(0.5)
    m, concl, det = FM.CLAIMS["weights_bounded"].margin(_case(), _design(), sim)
    assert m == pytest.approx(0.5) and concl is True and det["cap"] == tolerances.WEIGHT_CAP
    for name in ("vdot_nonpositive", "vdot_identity"):
        m, concl, _ = FM.CLAIMS[name].margin(_case(), _design(), replace_ns(sim, vdot_actual=None))
        assert math.isnan(m) and concl is False
    m, concl, _ = FM.CLAIMS["vdot_identity"].margin(_case(), _design(), replace_ns(sim, vdot_formula=None))
    assert math.isnan(m) and concl is False


def test_margin_jx_le_jx0_hand_computed() -> None:
    sim = _sim(t=np.array([0.0, 1.0, 2.0]), J_x=np.array([0.0, 1.0, 3.0]), J_star_x0=2.0,
               disagreement=np.array([1.0, 0.5, 0.25]))
    m, concl, det = FM.CLAIMS["jx_le_jx0_small_gamma"].margin(_case(), _design(), sim)
    assert m == pytest.approx(-0.5) and concl is True                 # (2 - 3) / 2
    assert det["t_worst"] == 2.0 and det["J_x_worst"] == 3.0 and det["J_star_x0"] == 2.0
    assert det["disagreement_ratio_final"] == 0.25
    lower = replace_ns(sim, J_x=np.array([0.0, 1.0, 1.5]))
    m, _, _ = FM.CLAIMS["jx_le_jx0_small_gamma"].margin(_case(), _design(), lower)
    assert m == pytest.approx(0.25)
    m, concl, _ = FM.CLAIMS["jx_le_jx0_small_gamma"].margin(_case(), _design(), replace_ns(sim, J_star_x0=None))
    assert math.isnan(m) and concl is False


def test_margin_corollary_repaired_hand_computed() -> None:
    e = np.zeros((3, 2, 2))
    e[0] = [[1.0, 0.0], [-1.0, 0.0]]          # ||e(0)||^2 = 2
    e[1] = [[3.0, 0.0], [0.0, 0.0]]
    sim = _sim(t=np.array([0.0, 1.0, 2.0]), e=e, J_star_xt=np.array([0.0, 1.0, 2.0]), J_x=np.array([0.0, 3.0, 1.0]))
    # J*_rep = eps ||e(0)||^2 + J*_x(t) = [1, 2, 3]
    m, concl, det = FM.CLAIMS["jx_le_jstar_corollary_repaired"].margin(_case(), _design(epsilon=0.5), sim)
    assert m == pytest.approx(-0.5) and concl is True and det["t_worst"] == 1.0
    assert det["J_star_repaired_worst"] == pytest.approx(2.0) and det["final_margin"] == pytest.approx(2.0 / 3.0)
    assert det["J_x_worst"] == 3.0
    m, concl, _ = FM.CLAIMS["jx_le_jstar_corollary_repaired"].margin(_case(), _design(epsilon=None), sim)
    assert math.isnan(m) and concl is False


def _consensus_sim(d: list[float]) -> SimpleNamespace:
    return _sim(t=np.linspace(0.0, 4.0, 9), disagreement=np.array(d), max_weight=3.0)


def test_margin_consensus_hand_computed() -> None:
    case = _case()   # one graph: no monodromy radius
    # windows: [2, 3) -> t = 2, 2.5 and [3, 4] -> t = 3, 3.5, 4
    sim = _consensus_sim([1.0, 0.9, 0.8, 0.7, 0.5, 0.4, 0.45, 0.3, 0.2])
    m, concl, det = FM.CLAIMS["consensus"].margin(case, _design(), sim)
    assert m == pytest.approx(tolerances.CONSENSUS_THRESHOLD - 0.2)
    assert det["envelope_trend"] == pytest.approx(0.9) and det["non_decaying"] is False
    assert det["monodromy_radius"] is None and det["linearization_unstable"] is False
    assert concl is False and det["too_short"] is True and det["max_weight"] == 3.0
    assert det["disagreement_ratio_final"] == pytest.approx(0.2) and det["threshold"] == tolerances.CONSENSUS_THRESHOLD
    # the window [2, 3) excludes t = 3, which here is the largest value of both windows
    m, concl, det = FM.CLAIMS["consensus"].margin(case, _design(), _consensus_sim([1, .9, .8, .7, .5, .4, .6, .3, .2]))
    assert det["envelope_trend"] == pytest.approx(1.2) and det["non_decaying"] is True and concl is True
    assert det["too_short"] is False
    m, concl, det = FM.CLAIMS["consensus"].margin(case, _design(), _consensus_sim([1, .9, .8, .7, .4, .5, .3, .2, .1]))
    assert det["envelope_trend"] == pytest.approx(0.3 / 0.5)
    # a trend of exactly NON_DECAY_RATIO is non-decaying
    edge = _consensus_sim([2, 2, 2, 2, 1.0, 0.5, 0.99, 0.5, 0.5])
    m, concl, det = FM.CLAIMS["consensus"].margin(case, _design(), edge)
    assert det["envelope_trend"] == tolerances.NON_DECAY_RATIO and det["non_decaying"] is True and concl is True
    # a final disagreement of exactly the threshold decides consensus
    m, concl, det = FM.CLAIMS["consensus"].margin(case, _design(), _consensus_sim([1, .9, .8, .7, .6, .5, .4, .3, .01]))
    assert m == 0.0 and concl is True and det["too_short"] is False and det["non_decaying"] is False
    m, concl, det = FM.CLAIMS["consensus"].margin(case, _design(),
                                                  _consensus_sim([1, .9, .8, .7, .6, .5, .4, .3, .001]))
    assert m > 0 and concl is True
    # no windows (a run of one point): no trend
    m, concl, det = FM.CLAIMS["consensus"].margin(case, _design(), _sim(t=np.array([0.0]), disagreement=np.array([1.0]),
                                                                          max_weight=1.0))
    assert det["envelope_trend"] == 0.0


def test_score_statuses() -> None:
    case = _case()
    sim = _consensus_sim([1.0, 0.9, 0.8, 0.7, 0.5, 0.4, 0.45, 0.3, 0.2])
    ev = FM.score("consensus", case, _design(), sim)
    assert ev.status == "too_short" and not ev.conclusive and ev.tolerance == 0.0 and not ev.decided
    assert ev.details["design"] == {"method": "given", "gamma": 1.0, "epsilon": None}
    ev = FM.score(FM.CLAIMS["consensus"], case, _design(), _consensus_sim([1, .9, .8, .7, .5, .4, .6, .3, .2]))
    assert ev.status == "ok" and ev.conclusive and ev.violated
    ev = FM.score("vdot_nonpositive", case, _design(), _sim(t=np.zeros(1), vdot_actual=None))
    assert ev.status == "nonfinite" and math.isnan(ev.margin) and ev.tolerance == tolerances.VDOT_TOL
    assert not ev.conclusive


def test_expected_v_jumps_hand_computed() -> None:
    """Delta V = -sum_removed (w - 1)^2 + (2 gamma / N) sum_added (w_old - 1) at each switch."""
    case = _case(x0=np.array([[1.0], [0.0], [-1.0]]), graphs=(PATH3, TRI3[:1] + TRI3[2:]), dwell=1.0,
                 signal=(0, 1), horizon=3.0, gamma=3.0)
    # G0 = {01, 12}, G1 = {01, 02}: switch 1 removes 12 and adds 02, switch 2 the reverse
    interval = np.array([0, 0, 0, 1, 1, 1, 2, 2, 2])
    w = {(0, 1): np.linspace(1, 2, 9), (1, 2): np.array([1, 1.5, 2.0, 2, 2, 3.0, 1, 1, 1]),
         (0, 2): np.array([1, 1, 1.25, 1, 1.1, 1.5, 1.5, 1.5, 1.5])}
    sim = _sim(V=np.ones(9), interval=interval, edge_weights=lambda edges: np.column_stack(
        [w[e] for e in edges]) if edges else np.zeros((9, 0)))
    out = FM.expected_v_jumps(case, _design(gamma=3.0), sim)
    assert [j["t"] for j in out] == [1.0, 2.0]
    # switch at t = 1 (last sample of interval 0 is index 2): removed 12 (w = 2), added 02 (w = 1.25)
    assert out[0]["removed_term"] == pytest.approx(1.0) and out[0]["reset_term"] == pytest.approx(2 * 3 / 3 * 0.25)
    assert out[0]["delta"] == pytest.approx(-1.0 + 0.5)
    # switch at t = 2 (index 5): removed 02 (w = 1.5), added 12 (w = 3)
    assert out[1]["removed_term"] == pytest.approx(0.25) and out[1]["reset_term"] == pytest.approx(2 * 3 / 3 * 2.0)
    assert out[1]["delta"] == pytest.approx(-0.25 + 4.0)
    assert FM.expected_v_jumps(case, _design(gamma=None), sim) == []
    assert FM.expected_v_jumps(case, _design(), replace_ns(sim, V=None)) == []


def test_consensus_monodromy_radius_against_the_full_product() -> None:
    """For d = 1 the period map on the whole space is e^{a T} prod expm(-L k T_d); its
    consensus eigenvalue is e^{a T}, the disagreement radius is the largest of the others."""
    a, k, T = 0.3, 0.8, 0.4
    g0, g1 = ((0, 1), (2, 3), (1, 2)), ((0, 2), (1, 3), (0, 3))
    case = _case(A=np.array([[a]]), x0=np.arange(4.0).reshape(4, 1), graphs=(g0, g1), dwell=T, signal=(0, 1))
    des = Design("given", 1.0, None, np.eye(1), np.array([[k]]), np.eye(1), [], {})
    from scipy.linalg import expm

    from gpc_verify.inputs.model import laplacian

    M = np.eye(4)
    for g in (g0, g1):
        M = expm((a * np.eye(4) - k * laplacian(4, g)) * T) @ M
    ev = sorted(np.abs(np.linalg.eigvals(M)))
    cons = math.exp(a * 2 * T)
    others = list(ev)
    others.remove(min(others, key=lambda v: abs(v - cons)))
    rho = FM.consensus_monodromy_radius(case, des)
    assert rho == pytest.approx(max(others), rel=1e-9)
    assert FM.consensus_monodromy_radius(replace(case, signal=(0, 1, 1)), des) is None       # 1 -> 1 shares edges
    assert FM.consensus_monodromy_radius(replace(case, signal=(0,)), des) is None
    assert FM.consensus_monodromy_radius(replace(case, reset="keep"), des) is None
    assert FM.consensus_monodromy_radius(replace(case, f=Nonlinearity(("0",), 0.0)), des) is None
    # the cyclic wrap-around counts: graphs 0 and 2 share an edge, 0-1 and 1-2 do not
    g2 = ((0, 1), (1, 3), (2, 3))
    c3 = replace(case, graphs=(g0, g1, g2), signal=(0, 1, 2))
    assert FM.consensus_monodromy_radius(c3, des) is None
    # with the radius above one the consensus margin is conclusive although the run looks too short
    big = Design("given", 1.0, None, np.eye(1), np.array([[0.01]]), np.eye(1), [], {})
    c_un = replace(case, A=np.array([[1.0]]))
    assert FM.consensus_monodromy_radius(c_un, big) > 1.0
    m, concl, det = FM.CLAIMS["consensus"].margin(c_un, big, _consensus_sim([1, .9, .8, .7, .5, .4, .45, .3, .2]))
    assert det["linearization_unstable"] is True and concl is True and det["too_short"] is False


# ======================================================================================
# the given-gain design
# ======================================================================================


def test_given_design_theorem_inequality_boundary() -> None:
    """lambda_max of Theorem 1's left-hand side at R may reach 1e-9 (relative), not more."""
    # d = 1, gamma = 0, Q = 0: lhs = 2 r a exactly
    for a, ok in ((5e-10, True), (5.000001e-10, False), (-1.0, True)):
        case = _case(A=np.array([[a]]), Q=np.array([[0.0]]), method="given", gamma=0.0,
                     K_u=np.array([[1.0]]), R=np.array([[1.0]]))
        des = FC._given_design(case)
        chk = des.checks[0]
        assert chk.name == "Theorem 1 inequality at R" and bool(chk.passed) is ok, (a, chk)
        assert chk.tolerance == 1e-9 and des.checks[1].tolerance == 1e-12
        assert float(theorem1_lhs(case.R, case.A, case.B, case.Q, 0.0)[0, 0]) == pytest.approx(2 * a)
    # the relative scale: 1e-9 of max |lhs| when that exceeds 1
    case = _case(A=np.array([[0.0, 0.0], [0.0, -1e3]]), B=np.zeros((2, 1)), Q=np.diag([1e-7, 0.0]), method="given",
                 gamma=0.0, K_u=np.zeros((1, 2)), R=np.eye(2), x0=np.eye(2))
    assert FC._given_design(case).checks[0].passed       # 2e-7 <= 1e-9 * 2000
    case2 = replace(case, Q=np.diag([1.1e-6, 0.0]))
    assert not FC._given_design(case2).checks[0].passed


def test_given_design_gain_check_boundary() -> None:
    t1 = design_theorem1(np.array([[0.0, 1.0], [-1.0, 0.5]]), np.array([[0.0], [1.0]]), np.eye(2), 2.0)
    base = _case(A=np.array([[0.0, 1.0], [-1.0, 0.5]]), B=np.array([[0.0], [1.0]]), Q=np.eye(2), method="given",
                 gamma=2.0, K_u=t1.K_u, R=t1.R, x0=np.eye(2))
    des = FC._given_design(base)
    assert des.ok and des.method == "given" and np.allclose(des.K_w, base.K_u.T @ base.K_u)
    assert des.checks[1].name == "K_u = B^T R"
    bumped = FC._given_design(replace(base, K_u=base.K_u + 1e-10))
    assert not bumped.checks[1].passed
    # K_u compared with B^T R itself: an exactly equal gain passes, a 1e-4 perturbation fails
    exact = replace(base, K_u=base.B.T @ base.R)
    assert FC._given_design(exact).checks[1].passed
    assert not FC._given_design(replace(base, K_u=base.B.T @ base.R * (1 + 1e-4))).checks[1].passed
    # a gain of norm 1e3 may differ by 1e-12 relative, not by 1e-8 relative
    big_R = 1e3 * np.eye(1)
    c = _case(method="given", gamma=1e-6, R=big_R, K_u=np.array([[1e3 + 1e-10]]), A=np.array([[-1.0]]))
    assert FC._given_design(c).checks[1].passed
    assert not FC._given_design(replace(c, K_u=np.array([[1e3 + 1e-5]]))).checks[1].passed
    # |K_u| < 1: an absolute 1e-12
    half = _case(method="given", gamma=1.0, R=np.array([[0.5]]), K_u=np.array([[0.5 + 1.2e-12]]), A=np.array([[-1.0]]))
    assert not FC._given_design(half).checks[1].passed
    assert FC._given_design(replace(half, K_u=np.array([[0.5 + 0.8e-12]]))).checks[1].passed
    for missing in ("K_u", "R", "gamma"):
        with pytest.raises(SpecError, match="needs K_u, R and gamma"):
            FC._given_design(replace(base, **{missing: None}))


def test_given_design_corollary_checks() -> None:
    # d = 1: Rt = 1/r; Rt >= 1/eps <=> r <= eps; lambda_max(BB^T) = b^2
    def case(r: float, eps: float, b: float = 1.0) -> FC.Case:
        return _case(A=np.array([[-1.0]]), B=np.array([[b]]), Q=np.array([[0.1]]), method="given", gamma=1.0,
                     epsilon=eps, R=np.array([[r]]), K_u=np.array([[b * r]]))

    des = FC._given_design(case(0.5, 0.5))
    assert des.checks[2].passed and des.checks[2].value < 0
    # Q = 0 makes Xi~ singular (lambda_max = 0): not negative definite
    singular = replace(case(0.5, 0.5), Q=np.array([[0.0]]))
    assert FC._given_design(singular).checks[2].value == 0.0 and not FC._given_design(singular).checks[2].passed
    # lambda_max(Xi~) = 0.5 > 0 (A Rt + Rt A^T - gamma B B^T = 0.5, Q = 0)
    pos = replace(case(0.5, 0.5), A=np.array([[1.5 / 4]]), Q=np.array([[0.0]]))
    assert FC._given_design(pos).checks[2].value == pytest.approx(0.5) and not FC._given_design(pos).checks[2].passed
    names = [c.name for c in des.checks]
    assert names == ["Theorem 1 inequality at R", "K_u = B^T R", "Xi~ < 0 (Corollary 1)", "Rt >= I/epsilon",
                     "lambda_max(BB^T) <= 1"]
    assert des.checks[3].passed and des.checks[3].value == 0.0      # Rt = I/eps exactly
    assert not FC._given_design(case(0.5, 0.4)).checks[3].passed
    assert des.checks[4].passed
    assert FC._given_design(case(0.5, 0.5, b=1.0 + 1e-13)).checks[4].passed
    assert not FC._given_design(case(0.5, 0.5, b=1.0 + 1e-9)).checks[4].passed
    assert des.epsilon == 0.5 and des.gamma == 1.0
    assert [c.tolerance for c in des.checks] == [1e-9, 1e-12, 0.0, 0.0, 1e-12]


# ======================================================================================
# run_property bookkeeping
# ======================================================================================


_FAKE_MARGINS = {"pass": 0.5, "edge": -0.1, "fail": -0.3, "fail2": -0.7}


def _fake_eval(case: FC.Case) -> FM.Evaluation:
    if case.title == "skip":
        return FM.Evaluation(math.nan, "out_of_scope", False, {"reason": "test"})
    if case.title == "slow":
        return FM.Evaluation(math.nan, "timeout", False, {})
    if case.title == "undecided":
        return FM.Evaluation(-5.0, "ok", False, {})
    return FM.Evaluation(_FAKE_MARGINS[case.title], "ok", True,
                        {"increasing_jumps_expected": int(case.title.startswith("fail")),
                         "max_expected_jump": _FAKE_MARGINS[case.title]}, 0.1)


def _fake_property(monkeypatch: pytest.MonkeyPatch, name: str, titles: list[str]) -> None:
    cases = [_case(title=t) for t in titles]
    monkeypatch.setitem(FP.PROPERTIES, name, FP.PropertyDef(name, None, "fake", "here", lambda: st.sampled_from(cases),
                                                          evaluator=_fake_eval, tolerance=0.1))


def test_run_property_counts_every_case_once(monkeypatch: pytest.MonkeyPatch) -> None:
    titles = ["pass", "edge", "fail", "fail2", "skip", "slow", "undecided"]
    _fake_property(monkeypatch, "fake", titles)
    r = FP.run_property("fake", 40, seed=3)
    st_counts = r.details["statuses"]
    total = sum(st_counts.values())
    assert total == r.cases + r.inconclusive + r.skipped
    assert r.cases == r.passed + r.failed
    # the seven distinct cases are each drawn, each once per draw: rates by title
    assert r.passed >= 2 and r.failed >= 2 and r.skipped >= 1 and r.inconclusive >= 2
    assert r.worst_margin == -0.7 and r.tolerance == 0.1 and r.seed == 3
    assert r.counterexample is not None and "margin -0.7" in r.counterexample["notes"]
    assert "run_property(seed=3)" in r.counterexample["notes"]
    assert r.verdict == Verdict.REFUTED and r.description == "fake" and r.location == "here"
    js = r.to_json()
    assert js["cases"] == r.cases and js["verdict"] == "refuted"


def test_run_property_exact_counts(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each title once: hypothesis enumerates a small space exhaustively."""
    for titles, want in ((["pass", "edge", "fail"], (3, 2, 1, 0, 0)),
                         (["pass", "skip", "slow", "undecided"], (1, 1, 0, 2, 1)),
                         (["edge", "pass"], (2, 2, 0, 0, 0))):
        _fake_property(monkeypatch, "fake", titles)
        r = FP.run_property("fake", 30, seed=0)
        assert (r.cases, r.passed, r.failed, r.inconclusive, r.skipped) == want, titles
        assert sum(r.details["statuses"].values()) == len(titles)
    assert r.counterexample is None and r.worst_margin == -0.1 and r.verdict == Verdict.HOLDS
    assert r.details["worst_details"]["max_expected_jump"] == -0.1
    _fake_property(monkeypatch, "fake", ["skip"])
    r = FP.run_property("fake", 5, seed=0)
    assert r.cases == 0 and math.isnan(r.worst_margin) and r.verdict == Verdict.INCONCLUSIVE


def test_run_property_v_jumps_extras(monkeypatch: pytest.MonkeyPatch) -> None:
    _fake_property(monkeypatch, "v_jumps_bookkeeping", ["pass", "fail", "fail2", "edge"])
    r = FP.run_property("v_jumps_bookkeeping", 30, seed=0)
    assert r.details["runs_with_increasing_jump"] == 2
    _fake_property(monkeypatch, "fake", ["pass", "fail"])
    assert "runs_with_increasing_jump" not in FP.run_property("fake", 10, seed=0).details
    assert r.details["max_expected_jump"] == 0.5
    assert r.details["counterexample_details"]["max_expected_jump"] == -0.7


def test_run_property_unknown() -> None:
    with pytest.raises(KeyError, match="unknown property"):
        FP.run_property("nope", 1, 0)


# ======================================================================================
# falsify bookkeeping (tiny deterministic search spaces)
# ======================================================================================


def test_falsify_budget_and_phases() -> None:
    """One fixed case: hypothesis evaluates it once, differential evolution runs when the rest
    of the budget exceeds the dimension (x0: 2, log gamma: 1), and every evaluation is counted."""
    case = _case()
    for budget, de in ((4, False), (5, True), (9, True)):
        r = F.falsify("jx_le_jstar", budget=budget, seed=0, space=st.just(case))
        by = r.details["evaluations_by_method"]
        assert by.get("hypothesis.target") == 1
        assert ("differential_evolution" in by) == de, (budget, by)
        assert sum(by.values()) == r.details["tries"] == sum(r.details["statuses"].values())
        assert r.evaluations == (budget if de else 1) and r.details["budget"] == budget
        assert r.method.startswith("hypothesis.target+differential_evolution" if de else "hypothesis.target (")
        assert not r.refuted and r.best_margin >= -tolerances.J_TOL and r.counterexample_spec is None
        assert r.details["search_samples_per_interval"] == 6 and r.seed == 0
        assert r.details["search_margin"] == r.best_margin
    r = F.falsify("jx_le_jstar", budget=9, seed=0, space=st.just(case), optimizer=False)
    assert r.details["evaluations_by_method"] == {"hypothesis.target": 1} and r.evaluations == 1
    r = F.falsify("jx_le_jstar", budget=0, seed=0, space=st.just(case))
    assert r.details["budget"] == 1 and r.evaluations == 1


def test_falsify_defaults() -> None:
    r = F.falsify("jx_le_jstar", space=st.just(_case()), samples_per_interval=4)
    assert r.details["budget"] == 60 and r.seed == 0 and r.evaluations == 60
    assert r.details["evaluations_by_method"]["differential_evolution"] == 59


def test_falsify_out_of_scope_costs_no_simulation() -> None:
    bad = _case(gamma=None, title="no gamma")          # Theorem 1 needs gamma: no design
    r = F.falsify("jx_le_jstar", budget=3, seed=0, space=st.just(bad))
    assert r.evaluations == 0 and math.isnan(r.best_margin) and not r.refuted
    assert r.details["reason"] == "no case in scope was decided"
    assert r.details["statuses"] == {"out_of_scope": r.details["tries"]} and r.details["tries"] >= 1
    r = F.falsify("jx_le_jstar", budget=3, seed=0, space=st.sampled_from([bad, _case()]), optimizer=False)
    assert r.evaluations == 1 and r.details["statuses"]["out_of_scope"] >= 1
    assert r.details["tries"] == r.details["statuses"]["out_of_scope"] + 1


def _small_r(case: FC.Case) -> Design:
    R = design_theorem1(case.A, case.B, case.Q, case.gamma).R
    return Design("given", case.gamma, None, 0.01 * R, case.B.T @ R, R @ case.B @ case.B.T @ R,
                  [Check("synthetic", 0.0, 0.0, True)], {"name": "J* from 0.01 R"})


def test_falsify_refutes_a_broken_design_and_records_it(tmp_path) -> None:  # noqa: ANN001
    r = F.falsify("jx_le_jstar", budget=6, seed=2, space=st.just(_case(x0=np.array([[1.234567], [-1.0]]))),
                  design_factory=_small_r, out=tmp_path / "cex.toml")
    assert r.refuted and r.best_margin < -tolerances.J_TOL and r.path == tmp_path / "cex.toml" and r.path.exists()
    spec = r.counterexample_spec
    assert spec["refutes"] == ["jx_le_jstar"] and "seed 2" in spec["notes"] and "Counterexample" in spec["title"]
    assert spec["design"]["method"] == "given" and "R" in spec["design"] and "K_w" in spec["design"]
    assert spec["initial"]["x0"][0][0] == round(spec["initial"]["x0"][0][0], 3)   # rounded numbers
    # the reported margin is the confirmation run's, at the CLI's 20 samples per interval
    back = replace(FC.case_from_spec(parse_spec(spec)), design_factory=_small_r)
    ev = FM.evaluate("jx_le_jstar", back)
    assert ev.margin == pytest.approx(r.best_margin, rel=1e-9, abs=1e-12)
    assert r.details["confirmed_details"]["J_x_final"] == pytest.approx(ev.details["J_x_final"], rel=1e-9)
    assert "confirmation_2x_horizon" not in r.details       # only the consensus claim is re-run at 2x horizon
    assert r.details["found_by"] in ("hypothesis.target", "differential_evolution")


def test_falsify_shares_the_budget_between_the_phases() -> None:
    """ceil(0.6 * budget) simulations for hypothesis, the rest for differential evolution."""
    space = st.integers(0, 10**6).map(lambda k: _case(x0=np.array([[1.0 + k / 1e6], [-1.0]])))
    for budget, want in ((10, {"hypothesis.target": 6, "differential_evolution": 4}),
                         (6, {"hypothesis.target": 4}),
                         (12, {"hypothesis.target": 8, "differential_evolution": 4})):
        r = F.falsify("jx_le_jstar", budget=budget, seed=1, space=space)
        assert r.details["evaluations_by_method"] == want, budget
        assert r.evaluations == sum(want.values())


# ======================================================================================
# evaluators on small real runs
# ======================================================================================


def test_run_case_out_of_scope_reasons() -> None:
    ev = FM.evaluate("jx_le_jstar", _case(method="nope"))
    assert ev.status == "out_of_scope" and "SpecError" in ev.details["reason"] and ev.tolerance == tolerances.J_TOL
    R = design_theorem1(np.array([[0.5]]), np.eye(1), np.eye(1), 1.0).R
    bad = _case(method="given", K_u=2.0 * R, R=R)          # K_u != B^T R
    ev = FM.evaluate("jx_le_jstar", bad)
    assert ev.status == "out_of_scope" and ev.details == {"reason": "design checks failed", "failed": ["K_u = B^T R"]}
    f = Nonlinearity(("0.1*sin(x1)",), 0.1)
    ev = FM.evaluate("vdot_identity", _case(f=f))
    assert ev.status == "out_of_scope" and "linear agent" in ev.details["reason"]
    ev = FM.evaluate("vdot_identity", _case())
    assert ev.status == "ok" and ev.decided
    r = FM.run_case(_case())
    assert isinstance(r, tuple) and r[0].method == "theorem1" and r[1].t[-1] == 1.0


def test_eval_consensus_extending_doubles_the_horizon_up_to_four_times() -> None:
    # slow decay (A = 0, small Q): still too short at 2, 4 and 8 = 4 x the horizon
    slow = _case(A=np.array([[0.0]]), Q=np.array([[1e-2]]), gamma=1.0, horizon=2.0)
    assert FM.evaluate("consensus", slow, samples_per_interval=4).status == "too_short"
    ev = FP._eval_consensus_extending(slow)
    assert ev.status == "too_short" and ev.details["horizon_used"] == 8.0
    again = FM.evaluate("consensus", replace(slow, horizon=8.0), samples_per_interval=4)
    assert ev.margin == again.margin
    # decided at twice the horizon
    ev = FP._eval_consensus_extending(replace(slow, gamma=0.1))
    assert ev.status == "ok" and ev.details["horizon_used"] == 4.0 and ev.margin > 0
    # decided at once: no extension
    ev = FP._eval_consensus_extending(_case(horizon=10.0))
    assert ev.status == "ok" and "horizon_used" not in ev.details


def test_eval_published_combines_both_margins() -> None:
    case = _draws(FC.published_gain_cases(), 3)[0]
    short = replace(case, horizon=1.0)
    ev = FP._eval_published(short)
    assert ev.status == "too_short"            # consensus not decided in 1 s: that evaluation is returned
    mid = replace(case, horizon=5.0)
    ev = FP._eval_published(mid)
    design, sim = FM.run_case(mid, samples_per_interval=4)
    a, b = FM.score("jx_le_jstar", mid, design, sim), FM.score("consensus", mid, design, sim)
    assert ev.status == "ok" and ev.conclusive and ev.tolerance == 0.0
    assert ev.margin == min(a.margin + tolerances.J_TOL, b.margin)
    assert ev.details["jx_margin"] == a.margin and ev.details["consensus_margin"] == b.margin
    r = FP.run_property("published_gains", 1, seed=0)
    assert r.cases == 1 and r.tolerance == 0.0


def _v_case(graphs: tuple, signal: tuple[int, ...], intervals: int, gamma: float) -> FC.Case:
    return _case(A=np.array([[0.2]]), x0=np.array([[1.0], [0.0], [-1.5]]), graphs=graphs, dwell=0.5,
                 signal=signal, horizon=0.5 * intervals, gamma=gamma)


def test_eval_v_jumps_on_runs_with_and_without_increase() -> None:
    # triangle -> path: the switch only removes the edge (0, 2) (Delta V < 0), V does not increase
    calm = _v_case((TRI3, PATH3), (0, 1), 2, 2.0)
    ev = FP._eval_v_jumps(calm)
    assert ev.status == "ok" and ev.decided and ev.tolerance == tolerances.V_BOOKKEEPING_TOL
    assert ev.details["switching_instants"] == 1 and ev.details["increasing_jumps_expected"] == 0
    assert ev.details["verdict_consistent"] and not ev.details["claim_refuted_on_run"]
    assert ev.margin == -ev.details["bookkeeping_error"] and ev.margin >= -tolerances.V_BOOKKEEPING_TOL
    design, sim = FM.run_case(calm, samples_per_interval=4)
    exp = FM.expected_v_jumps(calm, design, sim)
    assert len(exp) == 1 and exp[0]["reset_term"] == 0.0 and exp[0]["delta"] < 0
    assert ev.details["max_expected_jump"] == max(j["delta"] for j in exp)
    # two edge-disjoint spanning trees of four agents, large gamma: every switch resets every weight
    t0, t1 = ((0, 1), (1, 2), (2, 3)), ((0, 2), (1, 3), (0, 3))
    up = _case(A=np.array([[0.2]]), x0=np.array([[1.0], [0.0], [-1.5], [2.0]]), graphs=(t0, t1), dwell=0.5,
               signal=(0, 1), horizon=2.0, gamma=50.0)
    ev = FP._eval_v_jumps(up)
    assert ev.decided and ev.details["verdict_consistent"] and ev.details["claim_refuted_on_run"]
    assert ev.details["increasing_jumps_expected"] >= 1 and ev.details["switching_instants"] == 3
    assert ev.margin == -ev.details["bookkeeping_error"] and ev.margin >= -tolerances.V_BOOKKEEPING_TOL
    # the bookkeeping error is max |jump - expected jump| / V(0), on the run at 4 samples per interval
    design, sim = FM.run_case(up, samples_per_interval=4)
    exp = FM.expected_v_jumps(up, design, sim)
    got = [j["after"] - j["before"] for j in sim.V_jumps]
    assert ev.details["bookkeeping_error"] == max(abs(a - b["delta"]) for a, b in zip(got, exp)) / sim.V[0]
    assert ev.details["bookkeeping_error"] > 0
    assert ev.details["increasing_jumps_expected"] == sum(b["delta"] > 1e-7 * sim.V[0] for b in exp)
    assert ev.details["claim_margin"] == FM.score("v_nonincreasing", up, design, sim).margin
    # one switch with an increasing jump
    ev = FP._eval_v_jumps(replace(up, horizon=1.0))
    assert ev.details["increasing_jumps_expected"] == 1 and ev.details["verdict_consistent"] and ev.decided
    # a single graph: no switching instant, nothing to book
    ev = FP._eval_v_jumps(_case())
    assert ev.details["switching_instants"] == 0 and ev.margin == 0.0


def test_consensus_monodromy_radius_boundary() -> None:
    """With K_u = 0 the period map is e^{A T} on the disagreement: radius e^{2 a T_d}; a radius
    of exactly one is not 'unstable', one above 1 + 1e-9 is."""
    g0, g1 = ((0, 1), (2, 3), (1, 2)), ((0, 2), (1, 3), (0, 3))
    zero = Design("given", 1.0, None, np.eye(1), np.zeros((1, 1)), np.zeros((1, 1)), [], {})
    sim = _consensus_sim([1, .9, .8, .7, .5, .4, .45, .3, .2])
    for a, unstable in ((0.0, False), (math.log1p(1e-6) / 0.8, True), (0.2, True)):
        case = _case(A=np.array([[a]]), x0=np.arange(4.0).reshape(4, 1), graphs=(g0, g1), dwell=0.4, signal=(0, 1))
        rho = FM.consensus_monodromy_radius(case, zero)
        assert rho == pytest.approx(math.exp(2 * a * 0.4), rel=1e-12)
        _, concl, det = FM.CLAIMS["consensus"].margin(case, zero, sim)
        assert det["linearization_unstable"] is unstable and concl is unstable


def test_falsify_differential_evolution_generations() -> None:
    """Differential evolution runs popsize 1 (a population of max(5, dim)) for
    remaining // dim - 1 generations, without polishing: with dim = 5 (x0: 4, log gamma: 1) it
    uses 5 (one generation) or 10 (two) of the remaining simulations and stops there."""
    c = _case(A=np.array([[0.5, 0.0], [0.0, -0.2]]), B=np.eye(2), Q=np.eye(2), x0=np.array([[1.0, 0.5], [-1.0, 0.0]]))
    for budget, de in ((6, 0), (7, 5), (13, 10)):
        r = F.falsify("jx_le_jstar", budget=budget, seed=0, space=st.just(c))
        want = {"hypothesis.target": 1, **({"differential_evolution": de} if de else {})}
        assert r.details["evaluations_by_method"] == want, budget
        assert r.evaluations == 1 + de <= budget


def test_falsify_keeps_the_worst_case() -> None:
    """The best (smallest-margin) case wins, whichever was drawn first; a budget of one is one simulation."""
    good = _case(title="good")
    bad = replace(_case(title="bad"), design_factory=_small_r)
    r = F.falsify("jx_le_jstar", budget=4, seed=0, space=st.sampled_from([good, bad]), optimizer=False)
    assert r.refuted and r.details["search_details"]["J_star_worst"] < r.details["search_details"]["J_x_worst"]
    space = st.integers(0, 10**6).map(lambda k: _case(x0=np.array([[1.0 + k / 1e6], [-1.0]])))
    r = F.falsify("jx_le_jstar", budget=1, seed=0, space=space)
    assert r.evaluations == 1 and r.details["evaluations_by_method"] == {"hypothesis.target": 1}


def test_falsify_consensus_is_confirmed_at_twice_the_horizon() -> None:
    # a counterexample of the consensus claim (edge-disjoint spanning trees, gamma = 50, dwell 0.3)
    c = _case(A=np.array([[1.5, 2.0], [2.0, 2.0]]), B=np.array([[-1.5], [0.0]]), Q=0.1 * np.eye(2), gamma=50.0,
              graphs=(((0, 2), (1, 2), (1, 3), (1, 4)), ((0, 1), (0, 3), (0, 4), (2, 4))), dwell=0.3, signal=(0, 1),
              x0=np.array([[1.0, -1.0], [0.0, -2.0], [2.0, -0.5], [0.0, 2.0], [0.5, -1.5]]), horizon=3.0)
    r = F.falsify("consensus", budget=1, seed=0, space=st.just(c), optimizer=False)
    assert r.refuted and r.evaluations == 1
    twice = FM.evaluate("consensus", replace(c, horizon=6.0))
    assert r.details["confirmation_2x_horizon"]["margin"] == twice.margin < 0
    assert r.best_margin == FM.evaluate("consensus", c).margin      # confirmed at the CLI's 20 samples per interval


def test_run_case_failure_statuses() -> None:
    from gpc_verify.core.budget import work_budget

    long = _case(x0=np.array([[1.0], [-1.0], [0.3]]), graphs=(PATH3,), horizon=20.0)
    with work_budget(None):    # no work budget: the wall clock cuts the run
        ev = FM.run_case(long, time_limit=1e-3)
    assert isinstance(ev, FM.Evaluation) and ev.status == "timeout" and not ev.conclusive
    assert ev.details == {"time_limit": 1e-3}
    with work_budget(50):      # a work budget replaces the wall clock
        ev = FM.run_case(long, time_limit=1e-6)
    assert ev.status == "timeout" and ev.details["max_rhs"] == 50 and not ev.conclusive
    ev = FM.evaluate("jx_le_jstar", _case(x0=np.array([[1e200], [-1e200]])))
    assert ev.status == "nonfinite" and not ev.conclusive and math.isnan(ev.margin) and ev.tolerance == tolerances.J_TOL
    ev = FM.run_case(_case(horizon=-1.0))
    assert ev.status == "error" and not ev.conclusive and "horizon" in ev.details["reason"]
    for bad in (_case(method="nope"), _case(gamma=None)):
        ev = FM.run_case(bad)
        assert ev.status == "out_of_scope" and not ev.conclusive
    ev = FM.run_case(_case(f=Nonlinearity(("0.1*sin(x1)",), 0.1)), linear_only=True)
    assert ev.status == "out_of_scope" and not ev.conclusive
    # the defaults are the CLI's: 20 samples per interval, weights of the switching set only
    design, sim = FM.run_case(_case())
    assert len(sim.t) == 21 and sim.w is None
    assert FM.run_case(_case(), pair_weights=True)[1].w is not None
    ev = FM.evaluate("vdot_identity", _case())
    assert ev.margin == FM.score("vdot_identity", _case(), design, sim).margin


def test_documented_tolerances() -> None:
    """J_x <= J*: 1e-6; V: 1e-7 of V(0); dV/dt: 1e-9 and the identity 1e-8 of max |dV/dt|."""
    t = np.array([0.0, 1.0])
    for claim, tol in (("jx_le_jstar", 1e-6), ("vdot_nonpositive", 1e-9), ("vdot_identity", 1e-8),
                       ("v_nonincreasing", 1e-7), ("consensus", 0.0), ("weights_bounded", 0.0)):
        assert FM.CLAIMS[claim].tolerance == tol
    for rel, violated in ((2e-6, True), (0.5e-6, False)):
        sim = _sim(t=t, J_x=np.array([0.0, 1.0 + rel]), J_star=np.array([1.0, 1.0]), disagreement=np.array([1.0, 1e-5]))
        ev = FM.score("jx_le_jstar", _case(), _design(), sim)
        assert ev.violated is violated and ev.details["paper_form_refuted"] is violated
    for rel, violated in ((2e-9, True), (0.5e-9, False)):
        ev = FM.score("vdot_nonpositive", _case(), _design(), _sim(t=t, vdot_actual=np.array([-1.0, rel])))
        assert ev.violated is violated
    for rel, violated in ((2e-8, True), (0.5e-8, False)):
        sim = _sim(t=t, vdot_actual=np.array([-1.0, 0.0]), vdot_formula=np.array([-1.0, rel]))
        assert FM.score("vdot_identity", _case(), _design(), sim).violated is violated
    for rel, counted in ((1.5e-7, 1), (0.5e-7, 0)):
        sim = _sim(t=t, V=np.array([2.0, 1.0]), V_jumps=[{"before": 1.0, "after": 1.0 + 2.0 * rel}],
                   max_increase_between_switches=None)
        assert FM.score("v_nonincreasing", _case(), _design(), sim).details["increasing_jumps"] == counted


def test_claim_table_flags() -> None:
    """Only the identity after (13) is for the linear agent; only V reads every pair's weight."""
    linear = {n for n, c in FM.CLAIMS.items() if c.linear_only}
    pairs = {n for n, c in FM.CLAIMS.items() if c.needs_pair_weights}
    assert linear == {"vdot_identity"} and pairs == {"v_nonincreasing"}
    assert FM.CLAIMS["consensus_hold"].scope is FM._scope_hold and FM.CLAIMS["consensus"].scope is None
    assert set(FM.CLAIMS["jx_le_jstar"].methods) == set(FC.THEOREM_METHODS) and len(FM.CLAIMS) == len(list(FM.CLAIMS))
    c = _case()
    assert "design_factory" not in repr(replace(c, design_factory=_small_r))
    assert replace(c, design_factory=_small_r) == c        # the factory is not part of the case's identity


def test_property_runs_at_eight_samples_per_interval(monkeypatch: pytest.MonkeyPatch) -> None:
    """A claim property without its own setting evaluates at 8 samples per interval.

    The case is built so that the sample grid matters far above round-off: a rotation
    (eigenvalues +-3i) whose dV/dt oscillates inside the one dwell interval, so the largest
    |dV/dt| (the margin's scale) falls between grid points and the margins at 8 and 9 samples
    differ in the third significant digit. (A margin that is itself round-off, such as the
    error of the dV/dt identity, differs between grids only by chance: its last bits follow
    the BLAS kernel the CPU selects.)
    """
    case = _case(A=np.array([[0.0, 3.0], [-3.0, 0.0]]), B=np.array([[0.0], [1.0]]), Q=np.eye(2),
                 x0=np.array([[1.0, 0.0], [-1.0, 0.0]]))
    prop = FP.PROPERTIES["vdot_nonpositive"]
    assert prop.evaluator is None and prop.samples_per_interval == 8
    monkeypatch.setitem(FP.PROPERTIES, "vdot_nonpositive", replace(prop, space=lambda: st.just(case)))
    r = FP.run_property("vdot_nonpositive", 1, seed=0)
    m8 = FM.evaluate("vdot_nonpositive", case, samples_per_interval=8).margin
    m9 = FM.evaluate("vdot_nonpositive", case, samples_per_interval=9).margin
    assert r.cases == 1 and r.passed == 1
    assert abs(m8 - m9) > 1e-3 * abs(m8)                       # the grids differ by much more than round-off
    assert abs(r.worst_margin - m8) < 1e-9 * abs(m8 - m9)


def test_switching_cases_complete_a_single_graph(monkeypatch: pytest.MonkeyPatch) -> None:
    """When the graph set has one graph, switching_cases adds the path (or the star, when that
    graph is the path), so that there is always a switch."""
    import gpc_verify.search.graph_strategies as gg_mod

    for first in ("path", "star"):
        def one_graph(n: int, min_size: int, max_size: int, first: str = first) -> st.SearchStrategy[Any]:
            assert (min_size, max_size) == (2, 3)
            g = tuple((i, i + 1) for i in range(n - 1)) if first == "path" else tuple((0, k) for k in range(1, n))
            return st.just((g,))

        monkeypatch.setattr(gg_mod, "graph_sets", one_graph)
        seen = 0
        for c in _draws(FC.switching_cases(), 40):
            path = tuple((i, i + 1) for i in range(c.n - 1))
            star = tuple((0, k) for k in range(1, c.n))
            if set(c.graphs[0]) & set(c.graphs[1]):       # not the edge-disjoint spanning trees
                assert c.graphs == ((path, star) if first == "path" else (star, path))
                seen += 1
        assert seen > 0


def test_generated_numbers_and_immutability(corollary_draws: list[FC.Case]) -> None:
    for c in corollary_draws:
        assert np.array_equal(np.round(c.A, 6), c.A)        # A is written with six decimals
    from dataclasses import FrozenInstanceError

    with pytest.raises(FrozenInstanceError):
        FP.PROPERTIES["consensus"].name = "x"  # type: ignore[misc]
    for claim in ("consensus_keep", "consensus_hold", "consensus_small_gamma"):
        assert FM.CLAIMS[claim].tolerance == 0.0
    assert FM.CLAIMS["jx_le_jx0_small_gamma"].tolerance == FM.CLAIMS["jx_le_jstar_corollary_repaired"].tolerance == 1e-6


def test_falsify_hypothesis_tries_and_paper_form() -> None:
    """Hypothesis gets 3 examples per simulation of its share; out-of-scope examples cost none."""
    bad = st.integers(0, 10**6).map(lambda k: _case(gamma=None, x0=np.array([[1.0 + k / 1e6], [-1.0]])))
    r = F.falsify("jx_le_jstar", budget=3, seed=0, space=bad, optimizer=False)
    assert r.details["tries"] == 9 and r.evaluations == 0
    r = F.falsify("jx_le_jstar", budget=3, seed=0, space=bad)
    assert r.details["tries"] == 6 and r.evaluations == 0              # ceil(0.6 * 3) = 2 simulations' worth
    # a converged run violating the bound at the horizon is preferred (the paper's h -> infinity form)
    c = _case(A=np.array([[-1.0]]), horizon=12.0, dwell=12.0)
    r = F.falsify("jx_le_jstar", budget=2, seed=0, space=st.just(c), design_factory=_small_r, optimizer=False)
    assert r.refuted and "preferred" in r.details
    assert r.details["confirmed_details"]["paper_form_refuted"] and r.details["confirmed_details"]["converged"]


def test_v_nonincreasing_property_runs_at_four_samples_per_interval() -> None:
    r = FP.run_property("v_nonincreasing", 1, seed=1)
    case = _draws(FP.PROPERTIES["v_nonincreasing"].space(), 1, seed=1)[0]
    ev = FM.evaluate("v_nonincreasing", case, samples_per_interval=4)
    assert r.failed == 1 and r.worst_margin == ev.margin               # V jumps up at a switching instant
    between = ev.details["max_increase_between_switches"]
    assert r.details["worst_details"]["max_increase_between_switches"] == between
    other = FM.evaluate("v_nonincreasing", case, samples_per_interval=5).details["max_increase_between_switches"]
    assert abs(other - between) > 1e-3 * abs(between)                  # the grid matters, far above round-off
