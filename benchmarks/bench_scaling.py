"""Scaling of :func:`gpc_verify.run.simulate.simulate` in the number of agents N and of edges |E|.

Run: ``python benchmarks/bench_scaling.py [--max-n N] [--skip-edges]``. Prints two tables and saves
nothing.

Every row is protocol (2) with V on (eq. (10), its jumps and V' at every stored sample), in the
default "aggregate" mode, for Example 1's agent (d = 4, p = 1, Theorem 1 gains with gamma = 5) on
4 seeded random connected graphs (a random recursive tree plus ``extra * N`` random edges each),
a seeded random signal, dwell 0.5 s, 21 intervals (20 switching instants), DOP853 rtol 1e-9,
atol 1e-11, 20 samples per interval (the recording is decimated where the stored trajectory would
exceed 5e7 numbers; V_jumps and gamma_ik still use every sample).

Columns: the tracked weights M (the union of the 4 graphs' edges), the state size
``ny = d + N d + M + 4``, right-hand-side evaluations, whole-run wall and CPU time, the CPU time of
one evaluation of the right-hand side alone (median of repeated evaluations at the initial state;
cost ``O(N d^2 + M r + |E_sigma| p)``, here r = p = 1), and the two normalized costs
``rhs / (N d + M)`` and ``run CPU / (evaluations x ny)`` in nanoseconds: constant columns mean
cost linear in N and |E|.

Table 1 grows N at a fixed density (about 1.1 N edges per graph); table 2 grows the edges at
N = 10,000.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import scipy

from gpc_verify.design.methods import design_theorem1
from gpc_verify.inputs.model import Edge, Topology
from gpc_verify.inputs.spec import load_spec
from gpc_verify.run.dynamics import _Dynamics
from gpc_verify.run.sim_inputs import _validate
from gpc_verify.run.simulate import simulate
from gpc_verify.run.weights import _weights

EXAMPLES = Path(__file__).resolve().parents[1] / "gpc_verify" / "examples"
DWELL = 0.5
HORIZON = 21 * DWELL


def random_graph(n: int, extra: float, rng: np.random.Generator) -> tuple[Edge, ...]:
    """A random recursive tree on ``n`` nodes plus ``round(extra * n)`` distinct random edges."""
    parent = np.floor(rng.random(n - 1) * np.arange(1, n)).astype(np.int64)   # node j + 1 joins a node <= j
    child = np.arange(1, n, dtype=np.int64)
    codes = np.minimum(parent, child) * n + np.maximum(parent, child)
    target = min(n * (n - 1) // 2, n - 1 + int(round(extra * n)))
    while len(codes) < target:
        i = rng.integers(0, n, 2 * (target - len(codes)))
        k = rng.integers(0, n, len(i))
        ok = i != k
        new = np.minimum(i[ok], k[ok]) * n + np.maximum(i[ok], k[ok])
        codes = np.unique(np.concatenate([codes, new]))
        if len(codes) > target:       # keep the tree, drop surplus random edges
            tree = np.minimum(parent, child) * n + np.maximum(parent, child)
            rest = np.setdiff1d(codes, tree)
            codes = np.sort(np.concatenate([tree, rng.choice(rest, target - len(tree), replace=False)]))
    return tuple(zip((codes // n).tolist(), (codes % n).tolist()))


def case(n: int, extra: float, seed: int) -> tuple[Topology, np.ndarray]:
    rng = np.random.default_rng(seed)
    graphs = [random_graph(n, extra, rng) for _ in range(4)]
    top = Topology.random_signal(n, graphs, DWELL, HORIZON, seed=seed)
    x0 = rng.normal(scale=3.0, size=(n, 4))
    return top, x0


def rhs_cost(agent: object, Q: np.ndarray, des: object, top: Topology, x0: np.ndarray) -> float:
    """CPU seconds of one right-hand-side evaluation at the initial state (median of batches)."""
    inp = _validate(agent, Q, des, top, x0, HORIZON, 1e-9, 1e-11, "DOP853", 20)  # type: ignore[arg-type]
    w = _weights(inp, top, False)
    dyn = _Dynamics(inp, w, 1e100)
    y = np.empty(dyn.ny)
    xbar = x0.mean(axis=0)
    y[:inp.d] = xbar
    y[dyn.oE:dyn.oW] = (x0 - xbar).ravel()
    y[dyn.oW:dyn.oA] = 1.0
    y[dyn.oA:] = 0.0
    f = dyn.rhs(w.graphs[top.signal[0]])
    f(0.0, y)
    reps = max(3, int(2e7 // dyn.ny))
    batches = []
    for _ in range(5):
        t0 = time.process_time()
        for _ in range(reps):
            f(0.0, y)
        batches.append((time.process_time() - t0) / reps)
    return statistics.median(batches)


def row(label: str, n: int, extra: float, agent: object, Q: np.ndarray, des: object) -> None:
    top, x0 = case(n, extra, seed=n + int(100 * extra))
    edges = float(np.mean([len(g) for g in top.graphs]))
    per_rhs = rhs_cost(agent, Q, des, top, x0)
    c0, t0 = time.process_time(), time.perf_counter()
    res = simulate(agent, Q, des, top, x0, HORIZON)  # type: ignore[arg-type]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert res.V is not None
    M = res.w_tracked.shape[1]
    ny = 4 + 4 * n + M + 4
    print(f"{label:<10}{n:>8}{edges:>11.0f}{M:>9}{ny:>9}{res.n_rhs:>7}{wall:>9.2f}{cpu:>9.2f}"
          f"{1e3 * per_rhs:>10.3f}{1e9 * per_rhs / (4 * n + M):>12.2f}{1e9 * cpu / (res.n_rhs * ny):>12.2f}",
          flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-n", type=int, default=100_000, help="largest N of table 1 (default 100000)")
    ap.add_argument("--skip-edges", action="store_true", help="only table 1")
    args = ap.parse_args()
    print(f"platform: {platform.platform()}; python {platform.python_version()}; CPUs: {os.cpu_count()}; "
          f"load average {os.getloadavg()[0]:.2f}; numpy {np.__version__}; scipy {scipy.__version__}; "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    spec = load_spec(EXAMPLES / "example1.toml")
    agent, Q = spec.agent, spec.Q
    des = design_theorem1(agent.A, agent.B, Q, 5.0)
    hdr = (f"{'table':<10}{'N':>8}{'edges/gr':>11}{'M':>9}{'ny':>9}{'evals':>7}{'wall [s]':>9}{'cpu [s]':>9}"
           f"{'rhs [ms]':>10}{'rhs/(Nd+M)':>12}{'cpu/ev/ny':>12}")
    print(hdr)
    print(f"{'':<10}{'':>8}{'':>11}{'':>9}{'':>9}{'':>7}{'':>9}{'':>9}{'':>10}{'[ns]':>12}{'[ns]':>12}")
    print("-" * len(hdr))
    row("warm-up", 100, 0.1, agent, Q, des)
    for n in (1000, 3000, 10_000, 30_000, 100_000):
        if n <= args.max_n:
            row("1: N", n, 0.1, agent, Q, des)
    if not args.skip_edges:
        for extra in (1.0, 3.0, 10.0):
            row("2: |E|", 10_000, extra, agent, Q, des)
    print("-" * len(hdr))
    print("M: tracked weights (union of the 4 graphs' edges); ny = d + N d + M + 4 ODE states; "
          "rhs: CPU of one right-hand-side evaluation; the last two columns are constant when the cost is "
          "linear in N and |E|")


if __name__ == "__main__":
    main()
