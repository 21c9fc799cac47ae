"""Benchmark of :func:`gpc_verify.run.simulate.simulate` (protocol (2) on switching graphs).

Run: ``/work/venv/bin/python benchmarks/bench_simulate.py [--budget SECONDS]``. Prints a table and
saves nothing.

Rows
----
* Example 1 of Section V (N = 6, d = 4, A, B, Q of the paper, gamma = 5, Theorem-1 gains) on the
  suite's reconstructed switching set (``gpc_verify/examples/example1.toml``; Fig. 1 is not in the
  paper source), dwell 0.5 s, 20 switching instants (horizon 10.5 s).
* N = 10, 100, 1000, ... agents with d = 4 (same A, B, Q, gains) on 4 seeded sparse random
  connected graphs (random spanning tree + N/10 random extra edges, networkx), seeded random
  signal, 20 switching instants. Larger N is tried while the estimated time (linear in the number
  of edges) fits in the budget.

Each case runs ``simulate`` in its default mode ("aggregate": the weights on the union of the
switching set's edges are ODE states and the other pairs enter V through one accumulator -- V,
its jumps, J_x and J* exact) and, where N <= 300, with ``pair_weights=True`` ("pairs": all
N(N-1)/2 pair weights as ODE states, the reference). V is computed in both (V on). The ratio
column is the wall time of a straightforward dense implementation of eq. (3)
(``simulate_dense_reference``: x' = (I (x) A - L_w (x) B K_u) x with a dense ``np.kron`` per
evaluation and an N x N weight matrix) divided by the row's wall time, run in the same process
on the same case; it is skipped for N > 300 (one evaluation builds an (Nd)^2 dense matrix).
The last column is the largest |V_aggregate - V_pairs| / max V where both ran.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import networkx as nx
import numpy as np
import scipy

from gpc_verify.design.methods import design_theorem1
from gpc_verify.inputs.model import Agent, Edge, Topology
from gpc_verify.run.dense import simulate_dense_reference
from gpc_verify.run.simulate import simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "gpc_verify" / "examples"
DWELL = 0.5
HORIZON = 21 * DWELL          # 21 intervals: 20 switching instants
DENSE_MAX_N = 300
PAIRS_MAX_N = 300


def random_switching_set(n: int, seed: int, n_graphs: int = 4) -> list[tuple[Edge, ...]]:
    """``n_graphs`` sparse connected graphs: a random spanning tree plus ``max(1, n // 10)`` random edges."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_graphs):
        tree = nx.random_labeled_tree(n, seed=int(rng.integers(2**31)))
        edges = {(min(a, b), max(a, b)) for a, b in tree.edges()}
        target = n - 1 + max(1, n // 10)
        while len(edges) < min(target, n * (n - 1) // 2):
            i, k = (int(v) for v in rng.integers(0, n, 2))
            if i != k:
                edges.add((min(i, k), max(i, k)))
        out.append(tuple(sorted(edges)))
    return out


def example1_case() -> tuple[str, Agent, np.ndarray, object, Topology, np.ndarray]:
    from gpc_verify.inputs.spec import load_spec

    spec = load_spec(EXAMPLES / "example1.toml")
    des = design_theorem1(spec.agent.A, spec.agent.B, spec.Q, 5.0)
    top = Topology.random_signal(spec.topology.n, spec.topology.graphs, DWELL, HORIZON, seed=1,
                                 note=spec.topology.reconstruction_note)
    return "Example 1", spec.agent, spec.Q, des, top, spec.x0


def random_case(n: int, agent: Agent, Q: np.ndarray, des: object) -> tuple[str, Agent, np.ndarray, object,
                                                                           Topology, np.ndarray]:
    top = Topology.random_signal(n, random_switching_set(n, seed=n), DWELL, HORIZON, seed=n)
    x0 = np.random.default_rng(n).normal(scale=3.0, size=(n, agent.d))
    return f"random N={n}", agent, Q, des, top, x0


def timed(fn):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=240.0, help="total seconds to spend (approximate)")
    ap.add_argument("--max-n", type=int, default=10000, help="largest N tried")
    args = ap.parse_args()
    print(f"platform: {platform.platform()}; python {platform.python_version()}; "
          f"CPUs: {os.cpu_count()}; load average {os.getloadavg()[0]:.2f}; numpy {np.__version__}; "
          f"scipy {scipy.__version__}; networkx {nx.__version__}")
    print(f"protocol (2), d = 4, dwell {DWELL} s, horizon {HORIZON} s (20 switching instants), "
          f"DOP853 rtol 1e-9 atol 1e-11, 20 samples per interval, V on in every row")
    hdr = (f"{'case':<14}{'N':>7}{'edges/graph':>12}{'weights':>10}{'mode':>11}{'wall [s]':>10}"
           f"{'rhs evals':>11}{'dense [s]':>11}{'dense/ours':>11}{'|dJx|/Jx':>10}{'|dV|/V':>10}")
    print(hdr)
    print("-" * len(hdr))

    case0 = example1_case()
    agent, Q, des = case0[1], case0[2], case0[3]
    # warm-up (imports, first-call caches), not timed
    simulate(agent, Q, des, case0[4], case0[5], HORIZON)
    simulate_dense_reference(agent, Q, des, case0[4], case0[5], HORIZON)
    cases = [case0] + [random_case(n, agent, Q, des) for n in (10, 100, 300)]
    spent = 0.0
    per_edge = None      # seconds per (tracked weight x rhs evaluation) of the largest run, for extrapolation
    n = 1000
    skipped: list[str] = []
    while True:
        if not cases:
            if per_edge is None or n > args.max_n:
                break
            m_est = 4 * 1.1 * n  # tracked union edges ~ 4 graphs x 1.1 N
            est = per_edge * m_est * 2000
            if spent + est > args.budget:
                skipped.append(f"N={n} (estimated {est:.0f} s, budget left {args.budget - spent:.0f} s)")
                break
            cases.append(random_case(n, agent, Q, des))
            n = {1000: 3000, 3000: 10000, 10000: 30000}.get(n, 3 * n)
        label, agent_, Q_, des_, top, x0 = cases.pop(0)
        N = top.n
        m_graph = np.mean([len(g) for g in top.graphs])
        dense = None
        t_dense = None
        if N <= DENSE_MAX_N:
            dense, t_dense = timed(lambda a=agent_, q=Q_, g=des_, tp=top, x=x0:
                                   simulate_dense_reference(a, q, g, tp, x, HORIZON))
            spent += t_dense
        runs = {}
        for pw in ([False, True] if N <= PAIRS_MAX_N else [False]):
            res, t_ours = timed(lambda a=agent_, q=Q_, g=des_, tp=top, x=x0, p=pw: simulate(a, q, g, tp, x, HORIZON,
                                                                                   pair_weights=p))
            spent += t_ours
            runs[pw] = res
            assert res.V is not None
            tracked = res.w_tracked.shape[1]
            if not pw:
                per_edge = t_ours / (max(tracked, 1) * max(res.n_rhs, 1))
            ratio = "" if t_dense is None else f"{t_dense / t_ours:.1f}"
            dj = "" if dense is None else f"{abs(res.J_x[-1] - dense.J_x[-1]) / abs(dense.J_x[-1]):.1e}"
            dv = ""
            if pw and False in runs and len(runs[False].V) == len(res.V):
                dv = f"{float(np.max(np.abs(runs[False].V - res.V)) / np.max(res.V)):.1e}"
            print(f"{label:<14}{N:>7}{m_graph:>12.1f}{tracked:>10}{'pairs' if pw else 'aggregate':>11}"
                  f"{t_ours:>10.3f}{res.n_rhs:>11}{'' if t_dense is None else f'{t_dense:.3f}':>11}{ratio:>11}"
                  f"{dj:>10}{dv:>10}", flush=True)
        if N > DENSE_MAX_N:
            skipped.append(f"dense reference for N={N} (an (Nd)^2 = {(N * 4) ** 2:.1e}-entry np.kron per evaluation)")
    print("-" * len(hdr))
    print(f"total {spent:.1f} s. mode 'aggregate' (default): union of the switching set's edges tracked, the other "
          f"pairs through one accumulator; 'pairs': all N(N-1)/2 pair weights tracked (the reference).")
    for s in skipped:
        print(f"skipped: {s}")


if __name__ == "__main__":
    main()
