"""Spec-file validation: one test per rule, each asserting the message names the field."""

from __future__ import annotations

import copy
import itertools
import math

import numpy as np
import pytest

from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.model import Nonlinearity
from gpc_verify.inputs.spec import bundled_examples, dump_spec, load_spec, loads_spec, parse_spec

BASE = {
    "title": "t",
    "agent": {"A": [[0.0, 1.0], [-1.0, 0.0]], "B": [[0.0], [1.0]]},
    "cost": {"Q": [[1.0, 0.0], [0.0, 1.0]]},
    "design": {"method": "theorem1", "gamma": 2.0},
    "topology": {"graphs": [[[1, 2], [2, 3]], [[1, 3], [2, 3]]], "dwell": 0.5, "signal": [0, 1]},
    "initial": {"x0": [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.5]]},
    "simulation": {"horizon": 5.0},
}


def doc_with(path: str, value: object) -> dict:
    d = copy.deepcopy(BASE)
    keys = path.split(".")
    cur = d
    for k in keys[:-1]:
        cur = cur[k]
    if value is _DELETE:
        del cur[keys[-1]]
    else:
        cur[keys[-1]] = value
    return d


_DELETE = object()


def test_base_is_valid() -> None:
    s = parse_spec(copy.deepcopy(BASE))
    assert s.agent.d == 2 and s.topology is not None and s.topology.n == 3
    assert s.can_simulate


@pytest.mark.parametrize(
    "path, value, field, words",
    [
        ("agent.A", [[0.0, 1.0]], "agent.A", "square"),
        ("agent.A", [[0.0, float("nan")], [1.0, 0.0]], "agent.A", "non-finite"),
        ("agent.A", "zero", "agent.A", "matrix"),
        ("agent.A", _DELETE, "agent.A", "required"),
        ("agent.B", [[0.0], [1.0], [2.0]], "agent.B", "shape"),
        ("cost.Q", [[1.0, 0.5], [0.0, 1.0]], "cost.Q", "symmetric"),
        ("cost.Q", [[1.0, 0.0], [0.0, -1.0]], "cost.Q", "positive definite"),
        ("cost.Q", [[1.0, 0.0], [0.0, 0.0]], "cost.Q", "positive definite"),
        ("cost.Q", [[1.0]], "cost.Q", "shape"),
        ("design.gamma", 0.0, "design.gamma", "> 0"),
        ("design.gamma", -1.0, "design.gamma", "> 0"),
        ("design.gamma", math.inf, "design.gamma", "finite"),
        ("design.gamma", _DELETE, "design.gamma", "required"),
        ("design.method", "magic", "design.method", "one of"),
        ("design.K_u", [[1.0, 2.0]], "design.K_u", "given"),
        ("topology.dwell", 0.0, "topology.dwell", "> 0"),
        ("topology.dwell", -0.5, "topology.dwell", "> 0"),
        ("topology.graphs", [[[1, 2]], [[1, 3], [2, 3]]], "topology.graphs[0]", "not connected"),
        ("topology.graphs", [[[1, 1], [1, 2], [2, 3]]], "topology.graphs[0][0]", "self-loop"),
        ("topology.graphs", [[[1, 2], [2, 1], [2, 3]]], "topology.graphs[0][1]", "repeated"),
        ("topology.graphs", [[[1, 2], [2, 4]]], "initial.x0", "3 rows but the topology has 4 agents"),
        ("initial.x0", [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.5], [2.0, 2.0]], "initial.x0", "4 rows"),
        ("initial.x0", [[1.0, 0.0], [0.0, 1.0]], "initial.x0", "2 rows"),
        ("agent.A", [[0.0, 1.0], [-1.0]], "agent.A", "matrix"),
        ("agent.A", [[0.0, True], [-1.0, 0.0]], "agent.A", "expected numbers"),
        ("agent.A", [[0.0, 10**400], [-1.0, 0.0]], "agent.A", "matrix"),
        ("design.gamma", 10**400, "design.gamma", "finite"),
        ("topology.graphs", [[[0, 1], [1, 2]]], "topology.graphs[0][0]", "out of range"),
        ("topology.signal", [0, 2], "topology.signal[1]", "no graph"),
        ("topology.signal", [], "topology.signal", "non-empty"),
        ("topology.signal", "random", "topology.seed", "seed"),
        ("initial.x0", [[1.0, 0.0, 2.0]], "initial.x0", "shape"),
        ("simulation.horizon", 0.0, "simulation.horizon", "> 0"),
        ("simulation.horizon", -2.0, "simulation.horizon", "> 0"),
        ("agent.f", ["0", "sin(x2)"], "agent.lipschitz", "required"),
        ("agent.color", "red", "agent.color", "unknown key"),
        ("design.foo", 1, "design.foo", "unknown key"),
        ("extra", 1, "extra", "unknown"),
        ("title", 3, "title", "string"),
        ("agent.B", _DELETE, "agent.B", "required"),
        ("agent.lipschitz", 0.5, "agent.lipschitz", "without agent.f"),
        ("cost.Q", _DELETE, "cost.Q", "required"),
        ("cost", [1, 2], "cost", "must be a table"),
        ("design", _DELETE, "design", "section is required"),
        ("design.K_w", [[1.0, 0.0], [0.0, 1.0]], "design.K_w", "only allowed with method = 'given'"),
        ("design.R", [[1.0, 0.0], [0.0, 1.0]], "design.R", "only allowed with method = 'given'"),
        ("design.objective", 7, "design.objective", "string"),
        ("design.method", "given", "design.K_u", "required for method 'given'"),
        ("simulation", {"rtol": 1e-6}, "simulation.horizon", "required in [simulation]"),
        ("simulation.rtol", 0.0, "simulation.rtol", "> 0"),
        ("simulation.atol", -1e-9, "simulation.atol", "> 0"),
        ("initial", {}, "initial.x0", "required in [initial]"),
        ("protocol", {"reset": "never"}, "protocol.reset", "must be one of"),
        ("refutes", [""], "refutes", "claim name"),
        ("refutes", 5, "refutes", "claim name"),
        ("topology.graphs", [], "topology.graphs", "non-empty list"),
        ("topology.dwell", _DELETE, "topology.dwell", "required"),
        ("topology.reconstruction", 1, "topology.reconstruction", "string"),
        ("topology.signal", [0, True], "topology.signal[1]", "integer graph index"),
        ("topology.seed", 4, "topology.seed", "only used with signal = 'random'"),
        ("agent", _DELETE, "agent", "section is required"),
        ("agent", "x", "agent", "must be a table"),
    ],
)
def test_validation_rule_names_field(path: str, value: object, field: str, words: str) -> None:
    with pytest.raises(SpecError) as ei:
        parse_spec(doc_with(path, value))
    assert ei.value.field == field
    assert field in str(ei.value)
    assert words in str(ei.value)


@pytest.mark.parametrize("dwell", [0.0, -0.5, 0])
def test_random_signal_with_a_bad_dwell_names_the_dwell(dwell: float) -> None:
    """signal = "random" draws ceil(horizon / T_d) graph indices while the spec is read, so the
    dwell time is refused before it is divided by."""
    d = doc_with("topology.dwell", dwell)
    d["topology"]["signal"] = "random"
    d["topology"]["seed"] = 1
    with pytest.raises(SpecError) as ei:
        parse_spec(d)
    assert ei.value.field == "topology.dwell" and "> 0" in str(ei.value)


def test_a_single_refuted_claim_may_be_a_string_and_sections_name_what_simulation_lacks() -> None:
    s = parse_spec(doc_with("refutes", "jx_le_jstar"))
    assert s.refutes == ("jx_le_jstar",)
    d = copy.deepcopy(BASE)
    del d["simulation"]
    s = parse_spec(d)
    assert not s.can_simulate
    with pytest.raises(SpecError) as ei:
        s.require_simulation()
    assert ei.value.field == "simulation.horizon" and "required to simulate" in str(ei.value)
    del d["initial"]
    with pytest.raises(SpecError) as ei:
        parse_spec(d).require_simulation()
    assert ei.value.field == "initial.x0"
    with pytest.raises(SpecError, match="must be a TOML document"):
        parse_spec([1, 2])  # type: ignore[arg-type]


def test_epsilon_rules() -> None:
    d = doc_with("design", {"method": "corollary1", "epsilon": -1.0})
    with pytest.raises(SpecError, match=r"design\.epsilon.*> 0"):
        parse_spec(d)
    d = doc_with("design", {"method": "corollary1"})
    with pytest.raises(SpecError, match=r"design\.epsilon.*required"):
        parse_spec(d)


def test_theorem2_requires_nonlinearity() -> None:
    d = doc_with("design", {"method": "theorem2", "gamma": 1.0})
    with pytest.raises(SpecError, match=r"agent\.f"):
        parse_spec(d)


def _assert_f_refused(expr: str, words: str) -> None:
    """``agent.f[1] = expr`` is refused at parse time with ``words`` in the message naming the field."""
    d = doc_with("agent", {"A": [[0.0, 1.0], [-1.0, 0.0]], "B": [[0.0], [1.0]],
                           "f": ["0", expr], "lipschitz": 1.0})
    with pytest.raises(SpecError) as ei:
        parse_spec(d)
    assert ei.value.field == "agent.f[1]"
    assert words in str(ei.value)


@pytest.mark.parametrize(
    "expr, words",
    [
        ("__import__('os').system('touch /tmp/gpc_pwned')", "only the functions"),
        ("().__class__.__bases__[0].__subclasses__()", "only the functions"),
        ("x1.__class__", "not allowed"),
        ("open('/etc/passwd').read()", "only the functions"),
        ("x1 if x2 else x3", "not allowed"),
        ("lambda: 0", "not allowed"),
        ("x9", "unknown symbol"),
        ("y1", "unknown symbol"),
        ("'abc'", "numeric"),
        ("sin(x1, x2)", "exactly one argument"),
        ("x1 @ x2", "not allowed"),
        ("x1 +", "cannot parse"),
    ],
)
def test_hostile_or_bad_f_is_refused_without_running(expr: str, words: str, tmp_path) -> None:
    marker = tmp_path / "pwned"
    expr = expr.replace("/tmp/gpc_pwned", str(marker))
    _assert_f_refused(expr, words)
    assert not marker.exists()


def test_nonlinearity_numpy_matches_sympy() -> None:
    f = Nonlinearity.parse(["0", "-0.0333*sin(x1) + tanh(x2)^2 - sat(2*x1)/3 + pi"], 1.0, 2)
    X = np.array([[0.3, -1.2], [2.0, 0.5], [-4.0, 3.0]])
    num = f.numpy()(X)
    x1, x2 = __import__("sympy").symbols("x1:3", real=True)
    exprs = f.sympy([x1, x2])
    for row, val in zip(X, num):
        ref = [float(e.subs({x1: row[0], x2: row[1]})) for e in exprs]
        np.testing.assert_allclose(val, ref, rtol=1e-12, atol=1e-12)


def test_invalid_toml_names_spec() -> None:
    with pytest.raises(SpecError, match="not valid TOML"):
        loads_spec("[agent\nA = 1")


def test_bundled_examples_load_and_round_trip(tmp_path) -> None:
    paths = bundled_examples()
    names = {p.name for p in paths}
    assert {"example1.toml", "example2_eps5.toml", "example2_eps10.toml"} <= names
    for p in paths:
        s = load_spec(p)
        assert s.topology is not None and s.topology.n == 6 and s.x0 is not None
        assert "reconstruction" in s.topology.reconstruction_note.lower()
        again = loads_spec(dump_spec(s))
        np.testing.assert_array_equal(again.agent.A, s.agent.A)
        np.testing.assert_array_equal(again.x0, s.x0)
        assert again.topology == s.topology


def test_random_signal_is_seeded() -> None:
    d = doc_with("topology.signal", "random")
    d["topology"]["seed"] = 3
    a, b = parse_spec(copy.deepcopy(d)), parse_spec(copy.deepcopy(d))
    assert a.topology.signal == b.topology.signal
    assert len(a.topology.signal) == math.ceil(5.0 / 0.5)
    d["topology"]["seed"] = 4
    c = parse_spec(d)
    assert c.topology.seed == 4


@pytest.mark.parametrize(
    "expr, words",
    [
        ("9**9**9**9", "exponents must be integer"),
        ("x1**x2", "exponents must be integer"),
        ("x1**0.5", "exponents must be integer"),
        ("x1**9", "exponents must be integer"),
        ("2**-9", "exponents must be integer"),
        ("1e999 * x1", "exceeds the limit"),
        ("10000000.0 * x1", "exceeds the limit"),
        ("1" + "0" * 400 + " * x1", "exceeds the limit"),
        ("(" * 40 + "x1" + ")" * 40 + " + " + "sin(" * 40 + "x1" + ")" * 40, "nested too deeply"),
        ("-" * 100 + "x1", "nested too deeply"),
        (" + ".join(["0.1*x1"] * 100), "nested too deeply"),
        (" + ".join(["sin(x1)*0.001"] * 30) + " + " + " + ".join(["x2"] * 30), "nested too deeply"),
    ],
)
def test_parser_bounds_constants_exponents_nesting(expr: str, words: str) -> None:
    _assert_f_refused(expr, words)


def test_parser_bounds_accept_the_ordinary() -> None:
    f = Nonlinearity.parse(["x1**2 - x1**-1 * 0 + 2**8 * 0", "0.0333*sin(x1) + tanh(x2)^3"], 1.0, 2)
    assert f.numpy()(np.array([[2.0, 0.0]]))[0, 0] == 4.0


def test_lipschitz_attack_special_points() -> None:
    """The attack's fixed points: the whole {-1, 0, 1}^d grid up to d = 5, then the origin and
    the +-unit vectors."""
    from gpc_verify.inputs.lipschitz import _special_points

    for d in (1, 5):
        P = _special_points(d)
        assert P.shape == (3**d, d) and len({tuple(r) for r in P}) == 3**d and set(P.ravel()) == {-1.0, 0.0, 1.0}
    P6 = _special_points(6)
    assert P6.shape == (13, 6)
    assert {tuple(r) for r in P6} == {(0.0,) * 6} | {tuple(s * np.eye(6)[i]) for i in range(6) for s in (1, -1)}


def test_nesting_bound_counts_the_levels_of_the_expression() -> None:
    """A variable is one level and each operation around it one more, so MAX_DEPTH levels are
    accepted and one more is refused, whatever the operation."""
    from gpc_verify.inputs.model import MAX_DEPTH

    for wrap in (lambda e: f"-{e}", lambda e: f"sin({e})", lambda e: f"({e} + 1)"):
        expr = "x1"
        for _ in range(MAX_DEPTH - 1):
            expr = wrap(expr)
        Nonlinearity.parse([expr], 1.0, 1)  # MAX_DEPTH levels
        _assert_f_refused(wrap(expr), f"limit {MAX_DEPTH} levels")


def test_size_node_bound() -> None:
    from gpc_verify.inputs.model import MAX_NODES

    # a flat sum is shallow in Python's AST only if parenthesised in a balanced way
    terms = ["x1"] * 64
    while len(terms) > 1:
        terms = [f"({a} + {b})" for a, b in zip(terms[::2], terms[1::2])]
    expr = " + ".join([terms[0]] * 4)
    with pytest.raises(SpecError, match=rf"agent\.f\[0\].*limit {MAX_NODES}"):
        Nonlinearity.parse([expr, "0"], 1.0, 2)


LIP = {"A": [[0.0, 1.0], [-1.0, 0.0]], "B": [[0.0], [1.0]]}


def test_lipschitz_violation_is_bad_input_with_witness() -> None:
    d = doc_with("agent", {**LIP, "f": ["0", "5*sin(x1)"], "lipschitz": 0.001})
    with pytest.raises(SpecError) as ei:
        parse_spec(d)
    assert ei.value.field == "agent.lipschitz"
    msg = str(ei.value)
    assert "violated" in msg and "x = [" in msg and "y = [" in msg
    # the witness pair really violates the declared constant
    import json
    import re

    x = np.array(json.loads(re.search(r"x = (\[[^\]]*\])", msg).group(1)))
    y = np.array(json.loads(re.search(r"y = (\[[^\]]*\])", msg).group(1)))
    ratio = np.linalg.norm(5 * np.sin(x[0]) - 5 * np.sin(y[0])) / np.linalg.norm(x - y)
    assert ratio > 0.001 * 100


@pytest.mark.parametrize("expr, mu", [("x1**2", 10.0), ("sin(x1*x2)", 1.0), ("exp(-x1**2)", 0.5),
                                      ("abs(x2) - 2*abs(x1)", 1.5), ("x1*x2/2", 10.0)])
def test_lipschitz_attack_refutes_wrong_constants(expr: str, mu: float) -> None:
    with pytest.raises(SpecError, match="agent.lipschitz"):
        parse_spec(doc_with("agent", {**LIP, "f": ["0", expr], "lipschitz": mu}))


@pytest.mark.parametrize("expr, mu, status", [
    ("5*sin(x1)", 5.0, "proved"),
    ("0.5*tanh(x1) + 0.2*sat(3*x2)", 1.1, "proved"),
    ("pi*cos(x1 - x2)/2", 3.1416, "proved"),      # bound (pi/2)(1 + 1)
    ("sin(x1)/pi", 0.3183098861838, "proved"),      # division by an irrational constant: 1/pi
    ("x1/4", 0.25, "proved"),                       # the declared constant equals the exact bound
    ("exp(-x1**2)", 0.86, "not refuted"),     # true constant sqrt(2/e) = 0.8578
])
def test_lipschitz_accepted_says_how(expr: str, mu: float, status: str) -> None:
    s = parse_spec(doc_with("agent", {**LIP, "f": ["0", expr], "lipschitz": mu}))
    assert s.lipschitz_check is not None and s.lipschitz_check["status"] == status
    if status == "not refuted":
        assert s.lipschitz_check["pairs"] > 1000 and s.lipschitz_check["best_ratio"] <= mu


@pytest.mark.parametrize("expr, true_mu", [("exp(-x1**2)", math.sqrt(2 / math.e)),
                                           ("0.3*exp(-(x1 - x2)**2)", 0.3 * math.sqrt(2) * math.sqrt(2 / math.e))])
def test_lipschitz_attack_is_sharp(expr: str, true_mu: float) -> None:
    """Outside the symbolic calculus the attack still refutes a declared constant only 2e-5
    (relative) below the true one; the true one is accepted as not refuted."""
    with pytest.raises(SpecError, match="agent.lipschitz"):
        parse_spec(doc_with("agent", {**LIP, "f": ["0", expr], "lipschitz": true_mu * (1 - 2e-5)}))
    s = parse_spec(doc_with("agent", {**LIP, "f": ["0", expr], "lipschitz": true_mu}))
    assert s.lipschitz_check["status"] == "not refuted" and s.lipschitz_check["best_ratio"] <= true_mu * (1 + 1e-9)
    assert s.lipschitz_check["local_searches"] == 4        # no violation found: every local search ran
    assert s.lipschitz_check["sampled_pairs"] == 3000      # the default n_pairs, special points included
    assert s.lipschitz_check["pairs"] > 3000


def test_lipschitz_symbolic_bound_is_not_trusted_when_too_small() -> None:
    # 0.5*tanh(x1) + 0.2*sat(3*x2) has bound 0.5 + 0.6 = 1.1 and true constant sqrt(0.25+0.36) = 0.781
    s = parse_spec(doc_with("agent", {**LIP, "f": ["0", "0.5*tanh(x1) + 0.2*sat(3*x2)"], "lipschitz": 0.79}))
    assert s.lipschitz_check["status"] == "not refuted"
    with pytest.raises(SpecError, match="agent.lipschitz"):
        parse_spec(doc_with("agent", {**LIP, "f": ["0", "0.5*tanh(x1) + 0.2*sat(3*x2)"], "lipschitz": 0.77}))


@pytest.mark.parametrize("expr, comp", [("1/0", "agent.f[1]"), ("x1/x1", "agent.f[1]"), ("1/(x1 - x1)", "agent.f[1]")])
def test_non_finite_f_is_bad_input(expr: str, comp: str) -> None:
    with pytest.raises(SpecError) as ei:
        parse_spec(doc_with("agent", {**LIP, "f": ["0", expr], "lipschitz": 1.0}))
    assert ei.value.field == comp and "not finite" in str(ei.value)


def test_random_signal_length_is_bounded_before_drawing() -> None:
    from gpc_verify.inputs.limits import Limits

    d = doc_with("topology.signal", "random")
    d["topology"]["seed"] = 3
    d["simulation"]["horizon"] = 1e12
    with pytest.raises(SpecError, match=r"simulation\.horizon.*--max-intervals"):
        parse_spec(d)
    d["simulation"]["horizon"] = 50.0
    with pytest.raises(SpecError, match="limit 10 "):
        parse_spec(d, limits=Limits(max_intervals=10))
    assert len(parse_spec(d, limits=Limits(max_intervals=100)).topology.signal) == 100


def test_intervals_end_exactly_at_a_horizon_not_a_multiple_of_dwell() -> None:
    s = parse_spec(doc_with("simulation.horizon", 5.3))
    ivs = s.topology.intervals(5.3)
    assert len(ivs) == 11 and ivs[-1][1] == 5.3 and ivs[-1][0] == 5.0
    assert all(a[1] == b[0] for a, b in itertools.pairwise(ivs))
    assert ivs[0][0] == 0.0
    assert [g for *_, g in ivs] == [m % 2 for m in range(11)]


def test_intervals_keep_a_short_last_interval_and_drop_only_rounding_slivers() -> None:
    """An interval of 1e-9 at the end is part of [0, horizon]; a remainder below the rounding
    level 1e-12 max(1, horizon) is float noise of horizon / dwell, not an interval."""
    top = parse_spec(copy.deepcopy(BASE)).topology
    ivs = top.intervals(2.0 + 1e-9)
    assert len(ivs) == 5 and ivs[-1] == (2.0, 2.0 + 1e-9, 0)
    ivs = top.intervals(2.0 + 1e-13)
    assert len(ivs) == 4 and ivs[-1][1] == 2.0
    from gpc_verify.inputs.limits import n_intervals

    assert n_intervals(2.0 + 1e-9, 0.5) == 5 and n_intervals(2.0 + 1e-13, 0.5) == 4


def test_graph_count_limit_is_inclusive() -> None:
    from gpc_verify.inputs.limits import Limits

    assert parse_spec(copy.deepcopy(BASE), limits=Limits(max_graphs=2)).topology.graphs
    with pytest.raises(SpecError) as ei:
        parse_spec(copy.deepcopy(BASE), limits=Limits(max_graphs=1))
    assert ei.value.field == "topology.graphs" and "2 graphs exceed the limit of 1" in str(ei.value)


def test_expression_length_bound_is_exact() -> None:
    ok = "x1" + " " * 1998                     # the documented limit: 2000 characters per component
    Nonlinearity.parse([ok, "0"], 1.0, 2)
    with pytest.raises(SpecError, match=r"agent\.f\[0\].*longer than 2000"):
        Nonlinearity.parse([ok + " ", "0"], 1.0, 2)


@pytest.mark.parametrize("edge", [[1], [1, 2, 3], ["1", 2], [1.0, 2], [True, 2], "12"])
def test_each_edge_is_a_pair_of_integers(edge: object) -> None:
    with pytest.raises(SpecError) as ei:
        parse_spec(doc_with("topology.graphs", [[[1, 2], edge, [2, 3]], [[1, 3], [2, 3]]]))
    assert ei.value.field == "topology.graphs[0][1]" and "pair of integer" in str(ei.value)


@pytest.mark.parametrize("key, value, ok", [("rtol", 1e-8, True), ("rtol", 0.0, False), ("rtol", -1e-8, False),
                                            ("atol", 1e-10, True), ("atol", 0.0, False), ("atol", -1.0, False),
                                            ("rtol", "1e-8", False)])
def test_simulation_tolerances(key: str, value: object, ok: bool) -> None:
    d = doc_with(f"simulation.{key}", value)
    if ok:
        assert getattr(parse_spec(d), key) == value
    else:
        with pytest.raises(SpecError, match=rf"simulation\.{key}"):
            parse_spec(d)


def test_zero_lipschitz_constant_is_allowed_for_zero_f() -> None:
    s = parse_spec(doc_with("agent", {**LIP, "f": ["0", "0*x1"], "lipschitz": 0}))
    assert s.agent.mu == 0.0 and s.lipschitz_check["status"] == "proved"
    with pytest.raises(SpecError, match=r"agent\.lipschitz.*>= 0"):
        parse_spec(doc_with("agent", {**LIP, "f": ["0", "0"], "lipschitz": -0.5}))


# --------------------------------------------------------------------------------------
# the matrix conditions behind the rules (gpc_verify.inputs.model)
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("Q, words", [
    (np.ones((2, 3)), "square, got 2 x 3"),
    (np.array([[1.0, 1e-6], [0.0, 1.0]]), "symmetric"),
    (np.array([[1.0, 0.0], [0.0, -1e-300]]), "positive definite"),
    (np.array([[1.0, 2.0], [2.0, 1.0]]), "smallest eigenvalue is -1"),
])
def test_require_spd_names_the_failing_condition(Q: np.ndarray, words: str) -> None:
    from gpc_verify.inputs.model import require_spd

    with pytest.raises(SpecError) as ei:
        require_spd(Q, "cost.Q")
    assert ei.value.field == "cost.Q" and words in str(ei.value)
    require_spd(np.array([[2.0, 1.0], [1.0, 2.0]]), "cost.Q")        # SPD: no error


def test_pbh_test_with_zero_tolerance_is_exact() -> None:
    """is_stabilizable(A, B, tol=0) is the exact PBH test: an exactly uncontrollable unstable
    mode (smallest singular value exactly 0) is not stabilizable; a stable one is harmless."""
    from gpc_verify.inputs.model import is_stabilizable

    B = np.array([[0.0], [1.0]])
    assert not is_stabilizable(np.diag([1.0, -1.0]), B, tol=0.0)       # mode +1 not reached by B
    assert not is_stabilizable(np.diag([0.0, -1.0]), B, tol=0.0)       # marginal mode counts too
    assert is_stabilizable(np.diag([-1.0, 1.0]), B, tol=0.0)
    assert is_stabilizable(np.diag([-1.0, 1.0]), B)


def test_a_scalar_agent_is_a_one_by_one_system_and_an_empty_matrix_is_refused() -> None:
    d = copy.deepcopy(BASE)
    d["agent"] = {"A": [[0.5]], "B": [[1.0]]}
    d["cost"] = {"Q": [[2.0]]}
    d["initial"] = {"x0": [[1.0], [0.0], [-1.0]]}
    s = parse_spec(d)
    assert s.agent.d == 1 and s.agent.p == 1 and s.Q.shape == (1, 1)
    d["agent"]["A"] = [[]]
    with pytest.raises(SpecError) as ei:
        parse_spec(d)
    assert ei.value.field == "agent.A" and "non-empty" in str(ei.value)


def test_constant_bound_is_exact_and_parses_compare_by_value() -> None:
    """Literals up to the documented |c| <= 1e6 are accepted, one more is refused, naming the
    component; two parses of the same text are equal (equality is by the expressions, not by
    the parse trees)."""
    Nonlinearity.parse(["1000000*sin(x1)", "-1000000.0*x2"], 2e6, 2)
    with pytest.raises(SpecError) as ei:
        Nonlinearity.parse(["0", "1000001*sin(x1)"], 2e6, 2)
    assert ei.value.field == "agent.f[1]"
    a = Nonlinearity.parse(["0", "0.5*sin(x1)"], 0.5, 2)
    assert a == Nonlinearity.parse(["0", "0.5*sin(x1)"], 0.5, 2)
    assert a != Nonlinearity.parse(["0", "0.25*sin(x1)"], 0.5, 2)
