"""Near-miss tests of the simulation (protocol (2) on a switching topology): the evidence numbers
of the recording and the boundaries of the decimation that a one-token change would move."""

from __future__ import annotations

import numpy as np
import pytest

from gpc_verify.design.methods import Design
from gpc_verify.inputs.model import Agent, Topology
from gpc_verify.run.simulate import simulate

# three agents on a path and a triangle, a scalar agent x' = 0.1 x + u (2 graphs, 4 intervals)
TOP = Topology(3, (((0, 1), (1, 2)), ((0, 1), (1, 2), (0, 2))), 0.5, (0, 1, 0, 1))
X0 = np.array([[1.0], [-2.0], [0.5]])
SPI = 5


def _design(**kw: object) -> Design:
    """A given scalar design (K_u = K_w = 1), with ``kw`` replacing its fields."""
    args: dict = {"method": "given", "gamma": None, "epsilon": None, "R": None, "K_u": np.array([[1.0]]),
                  "K_w": np.array([[1.0]]), "checks": [], "solver": {}}
    args.update(kw)
    return Design(**args)


def _run(**kw: object):
    return simulate(Agent(np.array([[0.1]]), np.ones((1, 1))), np.eye(1), _design(), TOP, X0, 2.0,
                    samples_per_interval=SPI, **kw)


def test_recording_counts_every_computed_and_every_stored_sample() -> None:
    """``integrator.recording`` states how many samples were computed and how many stored: without
    a cap the two agree and equal the trajectory's length, (samples_per_interval + 1) per interval."""
    res = _run()
    rec = res.integrator["recording"]
    n_iv = res.integrator["n_intervals"]
    assert n_iv == 4
    assert rec["computed_samples"] == n_iv * (SPI + 1) == len(res.t)
    assert rec["stored_samples"] == len(res.t)
    assert rec["decimated"] is False and rec["interval_stride"] == 1


@pytest.mark.parametrize("max_samples", [6, 12])
def test_decimated_recording_counts_the_samples_it_kept(max_samples: int) -> None:
    """With a cap, the stored count is the decimated trajectory's length, below the computed count,
    and the note of the result says the same numbers."""
    full = _run()
    res = _run(max_samples=max_samples)
    rec = res.integrator["recording"]
    assert rec["decimated"] is True
    assert rec["stored_samples"] == len(res.t) < rec["computed_samples"] == len(full.t)
    assert any(f"{len(res.t)} of {len(full.t)} computed samples stored" in n for n in res.notes)
    # the run still ends at the horizon with the full run's final state
    assert res.t[-1] == full.t[-1] == 2.0
    np.testing.assert_array_equal(res.x[-1], full.x[-1])


@pytest.mark.parametrize("change, field, message", [
    ({"A": np.ones((1, 2))}, "agent.A", "square"),
    ({"A": np.ones((0, 0))}, "agent.A", "square"),
    ({"B": np.ones((2, 1))}, "agent.B", r"expected \(1, p\)"),
    ({"B": np.ones((1, 0))}, "agent.B", r"expected \(1, p\)"),
    ({"Q": np.eye(2)}, "cost.Q", "expected 1 x 1"),
    ({"Q": [[float("nan")]]}, "cost.Q", "non-finite"),
    ({"Q": "big"}, "cost.Q", "matrix of numbers"),
    ({"design": _design(R=np.eye(2))}, "design.R", "expected 1 x 1"),
    ({"design": _design(gamma=0.0)}, "design.gamma", "> 0"),
    ({"design": _design(gamma="five")}, "design.gamma", "must be a number"),
    ({"design": _design(epsilon=-1.0)}, "design.epsilon", "> 0"),
    ({"design": _design(K_w=[[float("inf")]])}, "design.K_w", "non-finite"),
    ({"x0": "far"}, "initial.x0", "N x d matrix"),
    ({"horizon": "long"}, "simulation.horizon", "must be a number"),
    ({"atol": float("inf")}, "simulation.atol", "> 0"),
    ({"samples_per_interval": 0}, "simulation.samples_per_interval", ">= 1"),
    ({"samples_per_interval": True}, "simulation.samples_per_interval", ">= 1"),
    ({"samples_per_interval": 2.0}, "simulation.samples_per_interval", ">= 1"),
    ({"reset": "never"}, "protocol.reset", "must be one of"),
])
def test_each_simulation_input_is_refused_by_name(change: dict, field: str, message: str) -> None:
    from types import SimpleNamespace

    from gpc_verify.core.errors import SpecError

    args: dict = {"A": np.array([[0.1]]), "B": np.ones((1, 1)), "Q": np.eye(1), "design": _design(), "x0": X0,
                  "horizon": 2.0}
    opts: dict = {}
    for k, v in change.items():
        (args if k in args else opts)[k] = v
    agent = SimpleNamespace(A=args["A"], B=args["B"], f=None)
    with pytest.raises(SpecError, match=message) as e:
        simulate(agent, args["Q"], args["design"], TOP, args["x0"], args["horizon"], **opts)  # type: ignore[arg-type]
    assert e.value.field == field


def test_one_row_gains_may_be_given_flat_and_the_boundaries_are_accepted() -> None:
    """A 1 x d gain may be written as a flat list; samples_per_interval = 1 and a numpy integer work."""
    res = simulate(Agent(np.array([[0.1]]), np.ones((1, 1))), np.eye(1), _design(K_u=[1.0]), TOP, X0, 2.0,
                   samples_per_interval=np.int64(1))
    assert len(res.t) == 4 * 2 and res.integrator["samples_per_interval"] == 1


_SPEC = """
[agent]
A = [[0.1]]
B = [[1.0]]
[cost]
Q = [[1.0]]
[design]
method = "theorem1"
gamma = 2.0
[topology]
graphs = [[[1, 2], [2, 3]], [[1, 2], [2, 3], [1, 3]]]
dwell = 0.5
signal = [0, 1]
[initial]
x0 = [[1.0], [-2.0], [0.5]]
[simulation]
horizon = 2.0
"""


def test_the_pipeline_passes_the_spec_tolerances_and_reset_rule() -> None:
    """``gpc-verify simulate`` integrates with the spec's ``[simulation]`` tolerances and its
    ``protocol.reset``; without them, with the simulator's defaults."""
    from gpc_verify.run.pipeline import run_text

    plain = run_text(_SPEC).simulation.integrator
    assert (plain["rtol"], plain["atol"], plain["reset"]) == (1e-9, 1e-11, "one")
    text = _SPEC + "rtol = 1e-7\natol = 1e-10\n[protocol]\nreset = \"hold\"\n"
    given = run_text(text).simulation.integrator
    assert (given["rtol"], given["atol"], given["reset"]) == (1e-7, 1e-10, "hold")


def test_run_file_caches_by_path_and_content(tmp_path) -> None:
    from gpc_verify.run.pipeline import clear, run_file

    p = tmp_path / "s.toml"
    p.write_text(_SPEC)
    first = run_file(p)
    assert run_file(p) is first
    p.write_text(_SPEC.replace("horizon = 2.0", "horizon = 1.0"))
    second = run_file(p)
    assert second is not first and second.spec.horizon == 1.0
    clear()
    assert run_file(p) is not second
