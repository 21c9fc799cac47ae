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


def _given() -> Design:
    return Design(method="given", gamma=None, epsilon=None, R=None, K_u=np.array([[1.0]]),
                  K_w=np.array([[1.0]]), checks=[], solver={})


def _run(**kw: object):
    return simulate(Agent(np.array([[0.1]]), np.ones((1, 1))), np.eye(1), _given(), TOP, X0, 2.0,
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
