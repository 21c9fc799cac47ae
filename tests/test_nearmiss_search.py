"""Near-miss tests of the search group: the user-system attack's space and refusals
(``gpc_verify.search.attack``), the refutation records of a stored counterexample
(``gpc_verify.search.refutes``) and the seeded hypothesis settings
(``gpc_verify.search.reproducible``). Each test pins a boundary or a refusal a one-token change
would move."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import find, settings
from hypothesis.errors import NoSuchExample

from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.spec import dump_spec, loads_spec
from gpc_verify.search import attack as ATK
from gpc_verify.search import reproducible as R

SMALL = (Path(__file__).parent / "fixtures" / "small.toml").read_text()
FEW = settings(max_examples=300, database=None, derandomize=True)


def _spec(edit: dict | None = None, drop: tuple[str, ...] = ()):  # type: ignore[no-untyped-def]
    doc = tomllib.loads(SMALL)
    for key in drop:
        doc.pop(key)
    for table, values in (edit or {}).items():
        doc.setdefault(table, {}).update(values)
    return loads_spec(dump_spec(doc))


# --------------------------------------------------------------------------------------
# attack: the searched space of ``falsify --spec``
# --------------------------------------------------------------------------------------


def test_base_case_without_x0_and_horizon_uses_a_placeholder_and_the_default_horizon() -> None:
    case = ATK.base_case(_spec(drop=("initial", "simulation")))
    assert case.horizon == ATK.DEFAULT_HORIZON == 20.0
    x0 = np.asarray(case.x0)
    assert x0.shape == (3, 2)
    # agents spread symmetrically about 0 (not all equal), every state component the same per agent
    assert np.array_equal(x0, np.array([[-1.0, -1.0], [0.0, 0.0], [1.0, 1.0]]))


def test_base_case_keeps_the_specs_own_x0_and_horizon() -> None:
    case = ATK.base_case(_spec())
    assert case.horizon == 4.0
    assert np.array_equal(np.asarray(case.x0), np.array([[1.0, 0.0], [-1.0, 2.0], [0.5, -1.5]]))


def test_searched_signals_are_periods_of_two_to_max_signal_graph_indices() -> None:
    space = ATK.spec_space(_spec())
    longest = find(space, lambda c: len(c.signal) >= ATK.MAX_SIGNAL, settings=FEW)
    assert len(longest.signal) == ATK.MAX_SIGNAL == 6
    assert len(find(space, lambda c: len(c.signal) <= 2, settings=FEW).signal) == 2
    assert set(find(space, lambda c: 1 in c.signal, settings=FEW).signal) <= {0, 1}
    with pytest.raises(NoSuchExample):
        find(space, lambda c: not 2 <= len(c.signal) <= ATK.MAX_SIGNAL or not set(c.signal) <= {0, 1},
             settings=FEW)


def test_a_single_graph_spec_searches_only_the_constant_signal() -> None:
    space = ATK.spec_space(_spec({"topology": {"graphs": [[[1, 2], [2, 3]]]}}))
    with pytest.raises(NoSuchExample):
        find(space, lambda c: tuple(c.signal) != (0,), settings=FEW)


def test_searched_initial_states_stay_within_the_bound_and_reach_near_it() -> None:
    space = ATK.spec_space(_spec())
    bound = 3.0  # the documented range [-3, 3] of ``falsify --spec``
    assert ATK.X0_BOUND == bound
    near = find(space, lambda c: float(np.max(np.abs(c.x0))) > 0.9 * bound, settings=FEW)
    assert float(np.max(np.abs(near.x0))) <= bound
    with pytest.raises(NoSuchExample):
        find(space, lambda c: float(np.max(np.abs(c.x0))) > bound, settings=FEW)


def test_the_spec_dwell_itself_is_searched() -> None:
    space = ATK.spec_space(_spec())
    assert find(space, lambda c: c.dwell == 0.5, settings=FEW).dwell == 0.5


def test_base_case_and_check_claim_refuse_a_spec_without_topology() -> None:
    spec = _spec(drop=("topology",))
    for call in (lambda: ATK.base_case(spec), lambda: ATK.check_claim(spec, "consensus")):
        with pytest.raises(SpecError) as e:
            call()
        assert e.value.field == "topology"


def test_check_claim_refuses_a_claim_of_another_design_method_naming_the_option() -> None:
    spec = _spec()  # theorem1
    with pytest.raises(SpecError) as e:
        ATK.check_claim(spec, "jx_le_jstar_corollary", option="--property")
    assert e.value.field == "--property" and "theorem1" in str(e.value)
    ATK.check_claim(spec, "jx_le_jstar")            # the theorem's own claim passes
    ATK.check_claim(spec, "not_a_falsifier_claim")  # names without a falsifier claim pass


def test_check_claim_refuses_a_linear_only_claim_for_an_agent_with_f() -> None:
    nonlinear = _spec({"agent": {"f": ["0", "0.1*sin(x1)"], "lipschitz": 0.1}})
    with pytest.raises(SpecError) as e:
        ATK.check_claim(nonlinear, "vdot_identity")
    assert e.value.field == "--claim" and "linear" in str(e.value)
    ATK.check_claim(_spec(), "vdot_identity")   # the linear agent passes
    ATK.check_claim(nonlinear, "consensus")     # a claim for every agent passes


def test_falsify_spec_refuses_an_unknown_claim_naming_the_option() -> None:
    with pytest.raises(SpecError) as e:
        ATK.falsify_spec(_spec(), "no_such_claim", budget=1)
    assert e.value.field == "--claim" and "consensus" in str(e.value)


# --------------------------------------------------------------------------------------
# reproducible: seeded settings and the re-entrant control
# --------------------------------------------------------------------------------------


def test_settings_for_never_runs_fewer_than_one_example() -> None:
    assert R.settings_for(0).max_examples == 1
    assert R.settings_for(1).max_examples == 1
    assert R.settings_for(2).max_examples == 2


def test_settings_for_extra_keys_override_the_defaults() -> None:
    s = R.settings_for(3, max_examples=9)
    assert s.max_examples == 9 and s.database is None


def test_controlled_restores_the_pool_after_an_error_inside() -> None:
    from hypothesis.internal.conjecture import providers

    before = providers._get_local_constants
    with pytest.raises(RuntimeError):
        with R.controlled():
            with R.controlled():
                raise RuntimeError("boom")
    assert providers._get_local_constants is before and not R.is_controlled()
    assert R._depth == 0


# --------------------------------------------------------------------------------------
# campaign: refusals and the shrinking of a failing case
# --------------------------------------------------------------------------------------


def test_campaign_refuses_an_out_path_that_is_a_file(tmp_path: Path) -> None:
    from gpc_verify.search.campaign import run_campaign

    f = tmp_path / "taken"
    f.write_text("x")
    with pytest.raises(SpecError) as e:
        run_campaign("v_nonincreasing", 1, out=f)
    assert e.value.field == "--out" and "not a directory" in str(e.value)
    for bad in (True, 1.0, -1):
        with pytest.raises(SpecError) as e:
            run_campaign("v_nonincreasing", bad)  # type: ignore[arg-type]
        assert e.value.field == "--cases"


def test_shrinking_keeps_each_step_only_while_the_case_fails() -> None:
    """Case 0 of seed 11 of ``v_nonincreasing`` fails (V jumps up on a reset edge); rounding, x0 to one
    decimal and one halving of the horizon (0.6 -> 0.3, dwell 0.1) keep it failing, the next halving
    (0.15) does not, so the shrunk spec's horizon is 0.3."""
    from gpc_verify.search.campaign import draw_case, shrink_case

    case = draw_case("v_nonincreasing", 11, 0)
    assert case.dwell == pytest.approx(0.1) and case.horizon == pytest.approx(0.6)
    s = shrink_case("v_nonincreasing", 11, 0)
    assert s["still_fails"] is True
    assert s["shrink_steps"] == ["rounded", "x0 to 1 decimal", "horizon 0.3"]
    assert s["spec"]["simulation"]["horizon"] == pytest.approx(0.3)
    assert s["margin"] < 0 and s["margin_before_shrink"] < 0
    notes = s["spec"]["notes"]
    assert "case 0 of seed 11" in notes and "after shrinking (rounded, x0 to 1 decimal" in notes


def test_status_counts_are_sorted_by_status() -> None:
    from gpc_verify.search.campaign import _count

    assert list(_count(["too_short", "ok", "ok", "diverged"]).items()) == [("diverged", 1), ("ok", 2), ("too_short", 1)]


# --------------------------------------------------------------------------------------
# strategies: inclusive grid bounds and refusals
# --------------------------------------------------------------------------------------


def _values(strategy) -> set:  # type: ignore[no-untyped-def]
    """Every value a sampled-from strategy draws (300 derandomized examples cover the small grids)."""
    seen: set = set()

    def collect(v) -> bool:  # type: ignore[no-untyped-def]
        seen.add(v)
        return False

    with pytest.raises(NoSuchExample):
        find(strategy, collect, settings=FEW)
    return seen


def test_grid_values_include_the_bound_itself_and_nothing_beyond() -> None:
    from gpc_verify.search import strategies as gs

    assert _values(gs.grid_values(1.0)) == {0.0, 1.0, -1.0, 0.5, -0.5}
    assert _values(gs.grid_values(1.0, nonzero=True)) == {1.0, -1.0, 0.5, -0.5}
    assert _values(gs.grid_values(1.0, positive=True)) == {1.0, 0.5}
    assert _values(gs.grid_values(1.0, negative=True)) == {-1.0, -0.5}
    with pytest.raises(ValueError, match="no grid value"):
        gs.grid_values(0.4, positive=True)


def test_gamma_and_epsilon_ranges_are_inclusive_and_an_empty_range_is_refused() -> None:
    from gpc_verify.search import strategies as gs

    assert _values(gs.gammas(0.1, 0.2)) == {0.1, 0.2}
    assert _values(gs.gammas(20.0, 50.0)) == {20.0, 50.0}
    assert _values(gs.epsilons(0.2, 0.5)) == {0.2, 0.5}
    assert _values(gs.epsilons(20.0, 50.0)) == {20.0, 50.0}
    with pytest.raises(ValueError, match="no gamma"):
        gs.gammas(60.0, 70.0)
    with pytest.raises(ValueError, match="no epsilon"):
        gs.epsilons(0.3, 0.4)


def test_initial_states_move_one_agent_off_a_consensus_draw_unless_allowed() -> None:
    from gpc_verify.search import strategies as gs

    moved = find(gs.initial_states(2, 1, bound=0.0), lambda x: True, settings=FEW)
    assert np.array_equal(moved, np.array([[1.0], [0.0]]))
    kept = find(gs.initial_states(2, 1, bound=0.0, nonconsensus=False), lambda x: True, settings=FEW)
    assert np.array_equal(kept, np.zeros((2, 1)))


def test_spd_matrices_refuse_a_condition_bound_below_one_and_give_a_scaled_identity_at_one() -> None:
    from gpc_verify.search import strategies as gs

    with pytest.raises(ValueError, match="max_cond"):
        find(gs.spd_matrices(2, max_cond=0.5), lambda q: True, settings=FEW)
    # condition number 1: S + cI is the identity whatever S is drawn (lambda_min shifted to 1)
    with pytest.raises(NoSuchExample):
        find(gs.spd_matrices(3, max_cond=1.0, scale=2.0), lambda q: not np.array_equal(q, 2.0 * np.eye(3)),
             settings=FEW)
    assert gs.smallest_shift(0.0, 0.0, 1.0) == 1.0 and gs.smallest_shift(2.0, 2.0, 1.0) == -1.0


# --------------------------------------------------------------------------------------
# graph_strategies: refusals and boundaries of the graph, dwell and signal strategies
# --------------------------------------------------------------------------------------


def test_node_counts_accept_two_agents_and_refuse_fewer_or_an_empty_range() -> None:
    from gpc_verify.search import graph_strategies as gg

    assert _values(gg.node_counts(2, 2)) == {2}
    assert _values(gg.node_counts(2, 3)) == {2, 3}
    for lo, hi in ((1, 4), (4, 3)):
        with pytest.raises(ValueError, match="min_n"):
            gg.node_counts(lo, hi)


def test_prufer_decode_refuses_a_sequence_of_the_wrong_length() -> None:
    from gpc_verify.search import graph_strategies as gg

    assert gg.prufer_decode([], 2) == ((0, 1),)
    assert gg.prufer_decode([1], 3) == ((0, 1), (1, 2))
    with pytest.raises(ValueError, match="length 1"):
        gg.prufer_decode([0, 1], 3)


def test_cycles_close_the_ring_from_three_agents_on() -> None:
    from gpc_verify.search import graph_strategies as gg

    assert _values(gg.cycles(n=2)) == {((0, 1),)}
    assert _values(gg.cycles(n=3)) == {((0, 1), (0, 2), (1, 2))}
    assert all(len(g) == 4 for g in _values(gg.cycles(n=4)))


def test_random_graph_density_outside_zero_one_is_refused() -> None:
    from gpc_verify.search import graph_strategies as gg

    for bad in (-0.25, 1.25):
        with pytest.raises(ValueError, match="density"):
            find(gg.random_connected_graphs(n=4, density=bad), lambda g: True, settings=FEW)
    assert {len(g) for g in _values(gg.random_connected_graphs(n=4, density=0.0))} == {3}   # trees only
    assert _values(gg.random_connected_graphs(n=3, density=1.0)) == {((0, 1), (0, 2), (1, 2))}
    # a half density adds some, never all, of the pairs missing from the tree over many draws
    sizes = {len(g) for g in _values(gg.random_connected_graphs(n=5, density=0.5))}
    assert min(sizes) == 4 and max(sizes) <= 10 and len(sizes) > 2


def test_two_agent_switching_sets_are_a_single_graph_when_distinct() -> None:
    from gpc_verify.search import graph_strategies as gg

    assert {len(s) for s in _values(gg.graph_sets(n=2, min_size=2, max_size=3))} == {1}
    assert {len(s) for s in _values(gg.graph_sets(n=2, min_size=2, max_size=2, distinct=False))} == {2}
    assert max(len(s) for s in _values(gg.graph_sets(n=4, min_size=3, max_size=3))) == 3


def test_dwell_time_grids_split_at_fast_switching_and_their_ranges_are_inclusive() -> None:
    from gpc_verify.search import graph_strategies as gg

    assert _values(gg.dwell_times(fast=True)) == {0.05, 0.1, 0.2}
    assert _values(gg.dwell_times(fast=False)) == {0.5, 1.0, 2.0, 5.0}
    assert _values(gg.dwell_times()) == {0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0}
    assert _values(gg.dwell_times(min_dwell=0.1, max_dwell=0.5)) == {0.1, 0.2, 0.5}
    with pytest.raises(ValueError, match="no dwell time"):
        gg.dwell_times(min_dwell=0.3, max_dwell=0.4)


def test_switching_signal_styles_and_refusals() -> None:
    from gpc_verify.search import graph_strategies as gg

    assert _values(gg.switching_signals(3, style="cyclic")) == {(0, 1, 2)}
    assert _values(gg.switching_signals(2, style="single")) == {(0,), (1,)}
    lengths = {len(s) for s in _values(gg.switching_signals(2, max_intervals=4, style="random"))}
    assert lengths == {1, 2, 3, 4}
    runs = _values(gg.switching_signals(1, style="long_runs"))
    assert min(len(s) for s in runs) == 3 and max(len(s) for s in runs) <= 40
    with pytest.raises(ValueError, match="n_graphs"):
        find(gg.switching_signals(0, style="single"), lambda s: True, settings=FEW)
    with pytest.raises(ValueError, match="unknown style"):
        find(gg.switching_signals(2, style="zigzag"), lambda s: True, settings=FEW)


# --------------------------------------------------------------------------------------
# falsify: the JSON record of a search (``gpc-verify falsify --json``)
# --------------------------------------------------------------------------------------


def test_falsify_result_json_names_every_field_a_reader_uses(tmp_path: Path) -> None:
    from gpc_verify.search.falsify import FalsifyResult

    counts = {"passed": 2, "failed": 1, "inconclusive": 0, "skipped": 0}
    res = FalsifyResult("consensus", -0.5, 3, {"title": "t"}, 7, "theorem1", refuted=True, tolerance=1e-6,
                        details={"search_margin": -0.5}, path=tmp_path / "c.toml", counts=counts, confirmed=True)
    data = res.to_json()
    assert data == {"claim": "consensus", "best_margin": -0.5, "evaluations": 3, "refuted": True,
                    "verdict": "refuted", "counts": counts, "tolerance": 1e-6, "seed": 7, "method": "theorem1",
                    "counterexample_spec": {"title": "t"}, "details": {"search_margin": -0.5},
                    "path": str(tmp_path / "c.toml")}
    none = FalsifyResult("consensus", 0.25, 1, None, 0, "m", counts={**counts, "failed": 0, "passed": 1}).to_json()
    assert none["path"] is None and none["refuted"] is False and none["verdict"] == "holds"


# --------------------------------------------------------------------------------------
# cases: a spec as a falsifier case
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("drop, field", [(("topology",), "topology"), (("initial",), "initial.x0"),
                                         (("simulation",), "simulation.horizon")])
def test_case_from_spec_names_the_missing_section(drop: tuple[str, ...], field: str) -> None:
    from gpc_verify.search.cases import case_from_spec

    with pytest.raises(SpecError) as e:
        case_from_spec(_spec(drop=drop))
    assert e.value.field == field and "section missing" in str(e.value)


def test_case_from_spec_keeps_the_spec_and_takes_a_given_x0_and_horizon() -> None:
    from gpc_verify.search.cases import case_from_spec

    spec = _spec({"protocol": {"reset": "keep"}})
    case = case_from_spec(spec)
    assert case.horizon == 4.0 and case.dwell == 0.5 and case.method == "theorem1" and case.gamma == 2.0
    assert case.reset == "keep" and case.graphs == tuple(tuple(g) for g in spec.topology.graphs)
    x0 = np.zeros((3, 2))
    moved = case_from_spec(_spec(drop=("initial", "simulation")), x0=x0, horizon=1.5)
    assert moved.horizon == 1.5 and np.array_equal(moved.x0, x0)


def test_a_cases_spec_records_a_reset_rule_other_than_the_papers() -> None:
    """A case's spec file (the counterexample a reader re-runs) names ``[protocol] reset`` when the
    rule is not the paper's ``w = 1`` (``one``), and only then; the file re-reads to the same rule."""
    from gpc_verify.search.cases import case_from_spec

    keep = case_from_spec(_spec({"protocol": {"reset": "keep"}})).spec_dict()
    assert keep["protocol"] == {"reset": "keep"}
    assert loads_spec(dump_spec(keep)).reset == "keep"
    one = case_from_spec(_spec()).spec_dict()
    assert "protocol" not in one and loads_spec(dump_spec(one)).reset == "one"


def test_q_of_the_default_condition_bound_never_exceeds_ten() -> None:
    """``spd_matrices`` draws ``Q`` with condition number at most 10 by default (its docstring); the
    bound binds only for wide eigenvalue spreads of the grid matrix ``S``, so on six states."""
    from gpc_verify.search import strategies as gs

    def cond(q: np.ndarray) -> float:
        lam = np.linalg.eigvalsh(q)
        return float(lam[-1] / lam[0])

    with pytest.raises(NoSuchExample):
        find(gs.spd_matrices(6), lambda q: cond(q) > 10.0 * (1 + 1e-9), settings=FEW)
