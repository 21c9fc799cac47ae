"""``gpc-verify simulate`` against a plain dense Kronecker reference script, as whole processes.

Run: ``python benchmarks/bench_cli_dense.py [--n 300] [--runs 3]``. Writes its two files into a
temporary directory and prints a table; saves nothing.

The case (held out from the tests: generated here, never bundled): N = 300 agents with Example 1's
agent (d = 4, p = 1, A, B, Q of Section V), a Theorem 1 design with gamma = 5, 4 sparse random
connected graphs (a random recursive tree plus N/10 random edges each, seed 300), an explicit
seeded signal over 21 intervals of 0.5 s (horizon 10.5 s, 20 switching instants), seeded random
x0. It is written as a spec file and run by

* ``gpc-verify simulate SPEC --json`` -- the suite's command: Theorem 1 design with its checks,
  the simulation with V, its jumps, V', J_x, J* and the refutation bookkeeping;
* a plain script (numpy and scipy only, written below) that reads the same file, solves the
  Riccati equation with ``scipy.linalg.solve_continuous_are``, and integrates eq. (3) as written:
  ``x' = (I_N (x) A - L_{sigma,w} (x) B K_u) x`` with a dense ``np.kron`` per evaluation, the
  weights as a dense N x N matrix, the same reset rule and integrator settings, and J_x.

Both are whole processes (interpreter start-up and imports included); wall and CPU times are
medians of ``--runs`` runs (``gpc-verify`` after one warm-up run that fills its byte-code cache).
The J_x of both runs is compared to show they computed the same trajectory.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DWELL = 0.5
INTERVALS = 21

DENSE_SCRIPT = r'''
"""Dense reference: eq. (3) with np.kron at every evaluation (numpy + scipy only)."""
import json, sys, tomllib
import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_are

doc = tomllib.load(open(sys.argv[1], "rb"))
A = np.array(doc["agent"]["A"], float); B = np.array(doc["agent"]["B"], float)
Q = np.array(doc["cost"]["Q"], float); gamma = float(doc["design"]["gamma"])
R = solve_continuous_are(A, B, 2.0 * Q, np.eye(B.shape[1]) / gamma)
K_u = B.T @ R
K_w = K_u.T @ K_u
top = doc["topology"]
X0 = np.array(doc["initial"]["x0"], float)
N, d = X0.shape
horizon = float(doc["simulation"]["horizon"]); dwell = float(top["dwell"]); signal = top["signal"]
adj = []
for g in top["graphs"]:
    a = np.zeros((N, N))
    for i, k in g:
        a[i - 1, k - 1] = a[k - 1, i - 1] = 1.0
    adj.append(a)
IA = np.kron(np.eye(N), A)
BK = B @ K_u

def make_rhs(a):
    def rhs(t, y):
        x = y[:N * d]
        W = y[N * d:N * d + N * N].reshape(N, N)
        Lw = np.diag((a * W).sum(axis=1)) - a * W
        dx = (IA - np.kron(Lw, BK)) @ x
        X = x.reshape(N, d)
        Dif = X[None, :, :] - X[:, None, :]
        dW = np.einsum("ikd,de,ike->ik", Dif, K_w, Dif)
        dJ = np.einsum("ikd,de,ike->", Dif, Q, Dif) / N
        return np.concatenate([dx, dW.ravel(), [dJ]])
    return rhs

y = np.concatenate([X0.ravel(), np.ones(N * N), [0.0]])
prev = None
m = 0
while m * dwell < horizon - 1e-12 * max(1.0, horizon):
    t0, t1, g = m * dwell, min((m + 1) * dwell, horizon), signal[m % len(signal)]
    if prev is not None:
        W = y[N * d:N * d + N * N].reshape(N, N).copy()
        W[(adj[g] > 0) & (adj[prev] == 0)] = 1.0
        y[N * d:N * d + N * N] = W.ravel()
    sol = solve_ivp(make_rhs(adj[g]), (t0, t1), y, method="DOP853", rtol=1e-9, atol=1e-11,
                    t_eval=np.linspace(t0, t1, 21))
    y = sol.y[:, -1].copy()
    prev = g
    m += 1
print(json.dumps({"J_x": float(y[-1])}))
'''


def _graph(n: int, rng: np.random.Generator) -> list[list[int]]:
    parent = np.floor(rng.random(n - 1) * np.arange(1, n)).astype(int)
    edges = {(min(int(p), j + 1), max(int(p), j + 1)) for j, p in enumerate(parent)}
    while len(edges) < n - 1 + n // 10:
        i, k = (int(v) for v in rng.integers(0, n, 2))
        if i != k:
            edges.add((min(i, k), max(i, k)))
    return [[i + 1, k + 1] for i, k in sorted(edges)]


def write_spec(path: Path, n: int) -> None:
    """The held-out sparse case as a spec file (Example 1's agent, cost and gamma)."""
    import tomllib

    ex = tomllib.loads((ROOT / "gpc_verify" / "examples" / "example1.toml").read_text())
    rng = np.random.default_rng(n)
    graphs = [_graph(n, rng) for _ in range(4)]
    signal = [int(v) for v in rng.integers(0, 4, INTERVALS)]
    x0 = rng.normal(scale=3.0, size=(n, 4)).round(6)

    def mat(rows: object) -> str:
        return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in rows) + "]"  # type: ignore[attr-defined]

    graph_text = ", ".join("[" + ", ".join(f"[{i}, {k}]" for i, k in g) + "]" for g in graphs)
    text = "\n".join([
        f'title = "held-out sparse benchmark case, N = {n}"',
        "[agent]", f"A = {mat(ex['agent']['A'])}", f"B = {mat(ex['agent']['B'])}",
        "[cost]", f"Q = {mat(ex['cost']['Q'])}",
        "[design]", 'method = "theorem1"', "gamma = 5.0",
        "[topology]", f"graphs = [{graph_text}]",
        f"dwell = {DWELL}", f"signal = {signal}",
        "[initial]", f"x0 = {mat(x0)}",
        "[simulation]", f"horizon = {INTERVALS * DWELL}", "",
    ])
    path.write_text(text)


def run(argv: list[str], runs: int, warm_up: bool = True) -> tuple[float, float, dict[str, object]]:
    """Median wall and CPU time of ``runs`` runs (after one warm-up run when ``warm_up``), and the
    last run's JSON output."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS=os.environ.get("OPENBLAS_NUM_THREADS", "1"))
    walls, cpus = [], []
    out: dict[str, object] = {}
    for i in range(runs + 1 if warm_up else runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run(argv, capture_output=True, text=True, env=env, check=False)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode != 0:
            raise SystemExit(f"{argv} failed ({proc.returncode}): {proc.stderr[-2000:]}")
        out = json.loads(proc.stdout)
        if warm_up and i == 0:
            continue
        walls.append(wall)
        cpus.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
    return statistics.median(walls), statistics.median(cpus), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300, help="agents (default 300)")
    ap.add_argument("--runs", type=int, default=3, help="timed runs of each process (default 3), after a warm-up")
    args = ap.parse_args()
    cli = Path(sys.executable).with_name("gpc-verify")
    suite = [str(cli)] if cli.exists() else [sys.executable, "-m", "gpc_verify"]
    print(f"platform: {platform.platform()}; python {platform.python_version()}; CPUs: {os.cpu_count()}; "
          f"load average {os.getloadavg()[0]:.2f}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / f"sparse_n{args.n}.toml"
        write_spec(spec, args.n)
        dense_py = Path(tmp) / "dense_reference.py"
        dense_py.write_text(DENSE_SCRIPT)
        w_s, c_s, o_s = run([*suite, "simulate", str(spec), "--json"], args.runs)
        # the reference's libraries are already in the file-system cache: no warm-up run
        w_d, c_d, o_d = run([sys.executable, str(dense_py), str(spec)], args.runs, warm_up=False)
    jx_s, jx_d = float(o_s["J_x"]), float(o_d["J_x"])  # type: ignore[arg-type]
    print(f"case: N = {args.n}, d = 4, 4 sparse graphs (~{1.1 * args.n:.0f} edges each), 21 intervals of {DWELL} s")
    print(f"{'process':<44}{'wall [s]':>10}{'cpu [s]':>10}{'J_x':>16}")
    print(f"{'gpc-verify simulate SPEC --json':<44}{w_s:>10.2f}{c_s:>10.2f}{jx_s:>16.8g}")
    print(f"{'dense Kronecker reference script':<44}{w_d:>10.2f}{c_d:>10.2f}{jx_d:>16.8g}")
    print(f"dense / gpc-verify: {w_d / w_s:.1f}x wall, {c_d / c_s:.1f}x cpu; |dJ_x| / J_x = "
          f"{abs(jx_s - jx_d) / abs(jx_d):.1e} (medians of {args.runs} runs)")


if __name__ == "__main__":
    main()
