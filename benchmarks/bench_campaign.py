"""Benchmark of falsification campaigns and the ledger on Dask distributed: 2 workers against 1.

Run: ``.venv/bin/python benchmarks/bench_campaign.py [--cases N] [--claim NAME]``. Prints a table
and saves nothing (counterexample specs go to a temporary directory).

For 1 and then 2 worker processes of an embedded LocalCluster: the cluster start-up (including
the import of the suite in every worker), a campaign of ``--cases`` random cases of ``--claim``
(default ``v_nonincreasing``, V of eq. (10) across switching instants; evaluation, then shrinking
of the worst counterexamples, one task each, a sequential chain of re-evaluations per task)
and the ci-profile ledger, both on the started cluster. The results with 1 and 2 workers are
compared (they must be identical, timing aside); the speedup is wall(1 worker) / wall(2 workers).
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

from gpc_verify.claims.ledger import load_obligations, run_obligations_parallel
from gpc_verify.claims.parallel import dask_client
from gpc_verify.search.campaign import run_campaign


def _warm() -> None:
    import gpc_verify.claims.ledger
    import gpc_verify.search.campaign
    import gpc_verify.search.falsify
    import gpc_verify.search.properties

    gpc_verify.claims.ledger.load_obligations()
    del gpc_verify


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=120)
    ap.add_argument("--claim", default="v_nonincreasing")
    ap.add_argument("--seed", type=int, default=20261214)
    ap.add_argument("--no-ledger", action="store_true")
    args = ap.parse_args()
    print(f"platform: {platform.platform()}; python {platform.python_version()}; CPUs: {os.cpu_count()}; "
          f"load average at start {os.getloadavg()[0]:.2f}")
    rows: dict[str, dict[int, float]] = {}
    same: dict[str, list[object]] = {"campaign": [], "ledger": []}
    obs = load_obligations()
    with tempfile.TemporaryDirectory() as tmp:
        for k in (1, 2):
            t0 = time.perf_counter()
            with dask_client(k) as client:
                client.run(_warm)
                rows.setdefault("cluster start-up + imports", {})[k] = time.perf_counter() - t0
                t1 = time.perf_counter()
                res = run_campaign(args.claim, args.cases, seed=args.seed, client=client,
                                   out=Path(tmp) / f"w{k}", progress=False)
                rows.setdefault(f"campaign {args.claim} ({args.cases} cases)", {})[k] = time.perf_counter() - t1
                rows.setdefault("  of which: evaluating the cases", {})[k] = res.phase_seconds["evaluate"]
                rows.setdefault("  of which: shrinking 3 counterexamples", {})[k] = res.phase_seconds["shrink"]
                same["campaign"].append((res.passed, res.failed, res.inconclusive, res.skipped, res.worst_margin,
                                         res.records))
                if not args.no_ledger:
                    t2 = time.perf_counter()
                    results = run_obligations_parallel(obs, "ci", args.seed, client=client)
                    rows.setdefault(f"ledger ci ({len(results)} obligations)", {})[k] = time.perf_counter() - t2
                    same["ledger"].append([(r.obligation.id, r.outcome.verdict.value, r.outcome.evidence.to_json())
                                           for r in results])
            print(f"  {k} worker(s) done, load average {os.getloadavg()[0]:.2f}", flush=True)
    print(f"{'run':<40}{'1 worker [s]':>13}{'2 workers [s]':>14}{'speedup':>9}")
    for name, w in rows.items():
        print(f"{name:<40}{w[1]:>13.1f}{w[2]:>14.1f}{w[1] / w[2]:>8.2f}x")
    print(f"campaign: {same['campaign'][0][1]} of {args.cases} cases fail; "
          f"identical with 1 and 2 workers: {same['campaign'][0] == same['campaign'][1]}")
    if not args.no_ledger:
        print(f"ledger: identical verdicts and evidence with 1 and 2 workers: {same['ledger'][0] == same['ledger'][1]}")


if __name__ == "__main__":
    main()
