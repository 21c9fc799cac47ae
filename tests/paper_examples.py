"""The paper's two examples (Section V) as test data, read from the bundled spec files.

The spec files are the one place where the matrices of Examples 1 and 2 are typed; tests take
them from here (or from the ``example1`` / ``example2`` fixtures of ``conftest.py``) instead of
copying them.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from gpc_verify.inputs.spec import Spec, load_spec


@dataclass(frozen=True)
class PaperExample:
    """One example: its spec and the data as nested lists of floats (exact decimals as printed)."""

    spec: Spec
    A: list[list[float]]
    B: list[list[float]]
    Q: list[list[float]]
    mu: float
    gamma: float | None
    epsilon: float | None
    K_u_published: list[list[float]] | None


def paper_example(name: str) -> PaperExample:
    """The bundled spec ``gpc_verify/examples/<name>`` as a :class:`PaperExample`."""
    spec = load_spec(Path(str(resources.files("gpc_verify") / "examples" / name)))
    ds = spec.design
    return PaperExample(spec, spec.agent.A.tolist(), spec.agent.B.tolist(), spec.Q.tolist(), spec.agent.mu,
                        ds.gamma, ds.epsilon, None if ds.K_u is None else ds.K_u.tolist())


EXAMPLE1 = paper_example("example1_published.toml")
"""Example 1 (linear agents), gamma = 5 and the printed gain K_u."""
EXAMPLE2 = paper_example("example2_eps5_published.toml")
"""Example 2 (Lipschitz agents, mu = 0.0333), epsilon = 5, gamma = 21.1207 and the printed gain K_u."""
