"""The consensus linearization of a Lipschitz case is computed once per case content and process:
equal cases reuse it (and the error that ends it), a changed input is computed again. The two
expensive steps (the simulated run's mean, the agent's flow) are replaced by counting stand-ins
returning fixed values, so that the test sees exactly when the computation runs."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import gpc_verify
from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.spec import load_spec
from gpc_verify.search import cases as FC
from gpc_verify.search import linearization as BD

CEX = Path(gpc_verify.__file__).resolve().parent / "counterexamples"


@pytest.fixture()
def counted(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    state: dict[str, Any] = {"mean": 0, "classify": 0, "kind": "limit"}

    def mean(case: Any) -> tuple[np.ndarray, float, dict[str, Any]]:
        state["mean"] += 1
        return np.zeros((3, case.d)), 2.0, {"mean_at_horizon": [0.0] * case.d}

    def classify(A: np.ndarray, fn: Any, s0: np.ndarray, T: float, history: Any = None) -> dict[str, Any]:
        state["classify"] += 1
        d = A.shape[0]
        return {"kind": state["kind"], "J_inf": np.zeros((d, d)), "trajectory": "settles at an equilibrium",
                "sol": None, "duration": T, "escaped": state["kind"] == "undetermined", "s_end": np.zeros(d),
                "Df_spread_on_tail": 0.0}

    monkeypatch.setattr(BD, "_simulated_mean", mean)
    monkeypatch.setattr(BD, "_classify", classify)
    monkeypatch.setattr(BD, "_MAIN_LINEARIZATIONS", {})
    monkeypatch.setattr(BD, "_SAMPLE_CLASSIFICATIONS", {})
    return state


def _case() -> Any:
    case = FC.case_from_spec(load_spec(CEX / "theorem2_consensus.toml"))
    assert case.f is not None
    return case


def test_equal_cases_share_the_main_linearization(counted: dict[str, Any]) -> None:
    case = _case()
    lin, _ = BD.consensus_linearization(case, x0_samples=False)
    assert (counted["mean"], counted["classify"]) == (1, 1)
    assert lin.kind == "limit"
    # an equal case built again (a new object), with or without the x0 samples: no new main run
    again, samples = BD.consensus_linearization(_case(), x0_samples=True)
    assert counted["mean"] == 1 and counted["classify"] == 1 + len(samples) and samples
    assert again is lin
    # any input of the run changes the key: the gain parameter, the initial state, the horizon
    BD.consensus_linearization(replace(case, gamma=float(case.gamma) * 1.01), x0_samples=False)
    BD.consensus_linearization(replace(case, x0=np.asarray(case.x0, float) * 2.0), x0_samples=False)
    BD.consensus_linearization(replace(case, horizon=float(case.horizon) + 1.0), x0_samples=False)
    assert counted["mean"] == 4


def test_the_x0_samples_trajectories_are_followed_once(counted: dict[str, Any]) -> None:
    case = _case()
    _, samples = BD.consensus_linearization(case, x0_samples=True)
    first = counted["classify"]
    assert first == 1 + len(samples) and len(samples) == 2 * case.d
    _, again = BD.consensus_linearization(_case(), x0_samples=True)
    assert counted["classify"] == first and len(again) == len(samples)
    # a changed initial state moves the samples' starts: followed anew (and a new main run)
    BD.consensus_linearization(replace(case, x0=np.asarray(case.x0, float) + 1.0), x0_samples=True)
    assert counted["classify"] == 2 * first


def test_the_error_that_ends_a_linearization_is_raised_again(counted: dict[str, Any]) -> None:
    counted["kind"] = "undetermined"
    case = _case()
    for _ in range(2):
        with pytest.raises(SpecError, match="the consensus boundary is not decided") as exc:
            BD.consensus_linearization(case, x0_samples=False)
        assert exc.value.field == "agent.f"
    assert counted["mean"] == 1


def test_a_case_with_a_design_factory_is_not_cached(counted: dict[str, Any]) -> None:
    case = replace(_case(), design_factory=FC.case_design)
    BD.consensus_linearization(case, x0_samples=False)
    BD.consensus_linearization(case, x0_samples=False)
    assert counted["mean"] == 2
