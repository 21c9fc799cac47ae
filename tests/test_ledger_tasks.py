"""How the ledger is split into independent tasks for its workers, and the commands' default
number of workers (no cluster is started here; the parallel run's identity with the serial run is
checked by the ``ci_ledger`` fixture's users and by CI)."""

from __future__ import annotations

import os

import pytest

from gpc_verify.claims import ledger, parallel
from gpc_verify.cli.main import main


def test_tasks_partition_the_obligations_in_ledger_order() -> None:
    obs = ledger.load_obligations()
    tasks = ledger.ledger_tasks(obs)
    flat = [i for t in tasks for i in t]
    assert sorted(flat) == sorted(ob.id for ob in obs) and len(flat) == len(set(flat))
    pos = {ob.id: k for k, ob in enumerate(obs)}
    by_id = {ob.id: ob for ob in obs}
    for t in tasks:
        assert [pos[i] for i in t] == sorted(pos[i] for i in t)  # ledger order inside a task
        assert len({by_id[i].theorem for i in t}) == 1  # a task never mixes theorems
    # one task per theorem besides the obligations that run alone
    assert len(tasks) == len({ob.theorem for ob in obs if ob.id not in ledger.OWN_TASK}) + len(
        ledger.OWN_TASK & set(pos))
    for oid in ledger.OWN_TASK & set(pos):
        assert [oid] in tasks
    own = [k for k, t in enumerate(tasks) if t[0] in ledger.OWN_TASK]
    assert own == list(range(len(own)))  # the longest tasks are handed out first
    rest = [len(t) for t in tasks[len(own):]]
    assert rest == sorted(rest, reverse=True)


def test_tasks_of_a_selection_keep_only_the_selection() -> None:
    obs = [ob for ob in ledger.load_obligations() if ob.id.startswith("C2")]
    tasks = ledger.ledger_tasks(obs)
    assert sorted(i for t in tasks for i in t) == sorted(ob.id for ob in obs)
    assert ledger.ledger_tasks([]) == []


def test_default_workers_is_capped_by_cores_and_tasks(monkeypatch: pytest.MonkeyPatch) -> None:
    n_tasks = len(ledger.ledger_tasks(ledger.load_obligations()))
    assert n_tasks >= 2
    for cores in (1, 2, 64):
        monkeypatch.setattr(parallel, "available_cores", lambda c=cores: c)
        assert parallel.default_workers(n_tasks) == min(cores, n_tasks)
        assert parallel.default_workers(0) == 1
        assert ledger.default_workers() == (1 if cores == 1 else min(cores, n_tasks))
        # a selection inside one task needs one worker: the serial run
        assert ledger.default_workers("R1.boundary") == 1


def test_one_worker_is_the_serial_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """``workers=1`` runs the obligations in this process (no cluster): the parallel entry point is
    never reached."""
    def no_cluster(*_a: object, **_k: object) -> None:
        raise AssertionError("a cluster was started for one worker")

    monkeypatch.setattr(ledger, "run_obligations_parallel", no_cluster)
    res = ledger.run_ledger(profile="ci", only="M.LN", workers=1)
    assert [r.obligation.id for r in res] and all(r.obligation.id.startswith("M.LN") for r in res)


def test_ledger_rejects_zero_workers(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ledger", "--only", "M.LN", "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err


def test_available_cores_reads_this_processs_affinity_mask() -> None:
    """A process restricted to one core (its own affinity mask, not its parent's or another
    process's) has one core available, whatever the machine has."""
    import subprocess
    import sys

    if not hasattr(os, "sched_setaffinity"):
        pytest.skip("no affinity masks on this platform")
    code = ("import os; os.sched_setaffinity(0, {min(os.sched_getaffinity(0))}); "
            "from gpc_verify.claims.parallel import available_cores; print(available_cores())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert out.stdout.strip() == "1"
