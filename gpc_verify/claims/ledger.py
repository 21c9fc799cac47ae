"""The proof ledger: claims of the registry paired with their deciders, and the runner.

What is claimed (statement, location, kind, dependencies) is data in the claim registry
(:mod:`gpc_verify.claims.registry`, ``proofs/xi/claims.toml``); how it is decided is code in the
``gpc_verify.proofs`` package (the repository's top-level ``proofs/`` folder, installed inside
the package), one module per theorem or corollary (``proofs/xi/theorem1.py`` ...), plus
``proofs/xi/model_identities.py`` for the shared identities of Section III. Each module registers
its deciders with :func:`decides`; :func:`run_ledger` imports the modules the paper file names,
pairs every claim with its decider and runs every check.

No verdict is ever written as a literal: every check function computes its
:class:`~gpc_verify.core.verdict.Outcome` on the run.
"""

from __future__ import annotations

import importlib
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from gpc_verify.claims.registry import (
    Claim,
    Origin,
    Registry,
    RegistryError,
    Role,
    check_modules,
    registry,
    trusted_sys_path,
)
from gpc_verify.core import solverlog
from gpc_verify.core.budget import work_budget
from gpc_verify.core.errors import SimulationBudgetExceeded, SimulationDiverged
from gpc_verify.core.verdict import Evidence, Kind, Outcome, Scope, Verdict


@dataclass
class Context:
    """What a check may use: the profile, a seed, and a cache shared by checks of one run.

    ``profile`` is ``"ci"`` (fast, derandomized) or ``"thorough"`` (many cases). ``n_cases``
    scales a check's case count by the profile.
    """

    profile: str = "ci"
    seed: int = 20261214
    cache: dict[str, tuple[Any, solverlog.Trace]] = field(default_factory=dict)

    def rng(self, salt: int | str = 0) -> np.random.Generator:
        """A generator seeded from the run seed and a per-check salt (reproducible)."""
        if isinstance(salt, str):
            salt = sum((i + 1) * ord(c) for i, c in enumerate(salt))
        return np.random.default_rng([self.seed, int(salt)])

    def n_cases(self, ci: int, thorough: int) -> int:
        return thorough if self.profile == "thorough" else ci

    def cached(self, key: str, fn: Callable[[], Any]) -> Any:
        """``fn()`` computed once per run under ``key``. A check that reuses a value an earlier
        check computed also names the solver runs behind it (:func:`gpc_verify.core.solverlog.replay`),
        so its evidence does not depend on the order the checks ran in."""
        return solverlog.cached(self.cache, key, fn)


@dataclass
class Obligation:
    """A registry claim paired with the function that decides it.

    The fields repeat those of :class:`gpc_verify.claims.registry.Claim` (``statement_latex`` and
    ``statement_text`` are its ``latex`` and ``text``) so that a result carries its statement;
    ``check(ctx) -> Outcome`` computes the verdict.
    """

    id: str
    theorem: str
    location: str
    statement_latex: str
    statement_text: str
    kind: Kind
    method: str
    check: Callable[[Context], Outcome]
    order: int = 0
    role: str = Role.STEP.value
    origin: str = Origin.PAPER.value
    depends_on: tuple[str, ...] = ()
    repairs: tuple[str, ...] = ()
    property: str | None = None
    corrected_by: tuple[str, ...] = ()
    part_of: str | None = None

    @classmethod
    def from_claim(cls, claim: Claim, check: Callable[[Context], Outcome], order: int) -> Obligation:
        """The obligation for a registry claim, decided by ``check``."""
        return cls(claim.id, claim.theorem, claim.location, claim.latex, claim.text, claim.kind, claim.method,
                   check, order, claim.role, claim.origin, claim.depends_on, claim.repairs, claim.property,
                   claim.corrected_by, claim.part_of)


@dataclass
class ObligationResult:
    obligation: Obligation
    outcome: Outcome
    seconds: float

    def to_json(self) -> dict[str, Any]:
        ob = self.obligation
        return {
            "id": ob.id,
            "theorem": ob.theorem,
            "location": ob.location,
            "statement_latex": ob.statement_latex,
            "statement_text": ob.statement_text,
            "kind": ob.kind.value,
            "method": ob.method,
            "role": ob.role,
            "origin": ob.origin,
            "depends_on": list(ob.depends_on),
            "repairs": list(ob.repairs),
            "corrected_by": list(ob.corrected_by),
            "part_of": ob.part_of,
            "verdict": self.outcome.verdict.value,
            **self.outcome.scope_json(),
            "summary": self.outcome.summary,
            "evidence": self.outcome.evidence.to_json(),
            "seconds": round(self.seconds, 3),
        }


Check = Callable[[Context], Outcome]

_DECIDERS: dict[str, Check] = {}
_DECIDER_MODULES: dict[str, str] = {}


def decides(claim_id: str) -> Callable[[Check], Check]:
    """Register ``check(ctx) -> Outcome`` as the decider of the registry claim ``claim_id``.

    The claim's statement, location, kind and dependencies live in the paper file
    (:mod:`gpc_verify.claims.registry`); the decider only computes the verdict.
    """

    def deco(fn: Check) -> Check:
        prev = _DECIDERS.get(claim_id)
        if prev is not None and prev.__qualname__ != fn.__qualname__:
            raise ValueError(f"claim {claim_id!r} has two deciders: {prev.__qualname__} and {fn.__qualname__}")
        _DECIDERS[claim_id] = fn
        _DECIDER_MODULES[claim_id] = fn.__module__
        return fn

    return deco


def load_obligations(reg: Registry | None = None) -> list[Obligation]:
    """Import the paper's decider modules and pair every registry claim with its decider.

    Raises
    ------
    RegistryError
        A claim has no decider, or a decider module decides a claim the registry does not know.
    """
    reg = reg or registry()
    check_modules(f"{reg.path}: paper", reg.paper.modules)   # a Registry built in code is checked too
    with trusted_sys_path():
        for mod in reg.paper.modules:
            importlib.import_module(mod)
    known = set(reg.ids)
    orphans = sorted(cid for cid, mod in _DECIDER_MODULES.items() if mod in reg.paper.modules and cid not in known)
    if orphans:
        raise RegistryError(f"{reg.path}: deciders for claims that are not in the registry: {orphans[:10]}")
    missing = [c.id for c in reg.claims if c.id not in _DECIDERS]
    if missing:
        more = f" and {len(missing) - 10} more" if len(missing) > 10 else ""
        raise RegistryError(f"{reg.path}: claims without a decider (@decides) in {list(reg.paper.modules)}: "
                            f"{missing[:10]}{more}")
    order = {k: i for i, k in enumerate(reg.theorem_keys)}
    obs = [Obligation.from_claim(c, _DECIDERS[c.id], i) for i, c in enumerate(reg.claims)]
    return sorted(obs, key=lambda o: (order[o.theorem], o.order))


def run_obligation(ob: Obligation, ctx: Context) -> ObligationResult:
    """Run one check. An exception inside a check is an ``inconclusive`` verdict, with the
    traceback as evidence -- never a pass. The solvers that ran inside the check are recorded in
    the evidence (``solver``: name, version, status) when the check did not record one itself."""
    t0 = time.perf_counter()
    try:
        # simulated cases are cut by work done, not by wall clock: the verdict does not depend on load
        with solverlog.capture() as solver_runs, work_budget():
            out = ob.check(ctx)
        if not isinstance(out, Outcome):
            raise TypeError(f"check returned {type(out).__name__}, not Outcome")
        # a verdict resting on a solver names it: name, version and status of what ran. The outcome
        # may be shared with other checks of the run (decides_once), so it is copied, not edited.
        if out.evidence.solver is None and solver_runs:
            out = replace(out, evidence=replace(out.evidence, solver=solverlog.summarize(solver_runs)))
        elif out.evidence.solver is not None and "version" not in out.evidence.solver:
            solver = {**out.evidence.solver, **(solverlog.describe(out.evidence.solver) or {})}
            out = replace(out, evidence=replace(out.evidence, solver=solver))
    except (SimulationDiverged, SimulationBudgetExceeded) as exc:
        out = Outcome(Verdict.INCONCLUSIVE, Evidence(method="simulation stopped", details={"reason": str(exc)}),
                      f"inconclusive: {exc}")
    except Exception as exc:  # noqa: BLE001 - a crashed check must be visible, not fatal
        out = Outcome(Verdict.INCONCLUSIVE,
                      Evidence(method="check raised an exception",
                               details={"error": f"{type(exc).__name__}: {exc}",
                                        "traceback": traceback.format_exc(limit=6)}),
                      f"check crashed: {type(exc).__name__}: {exc}")
    return ObligationResult(ob, out, time.perf_counter() - t0)


def run_ledger(profile: str = "ci", seed: int = 20261214, only: str | None = None,
               progress: Callable[[str], None] | None = None, reg: Registry | None = None, *,
               workers: int | None = None, scheduler: str | None = None,
               client: Any = None) -> list[ObligationResult]:
    """Run every obligation of the registry (or those whose id starts with ``only``).

    With ``workers`` > 1 (or a Dask ``scheduler`` address) the obligations run as independent tasks
    on Dask distributed (:func:`run_obligations_parallel`): same verdicts
    and evidence as the serial run, in ledger order. ``workers`` None or 1 runs them here, one
    after the other (:func:`default_workers` gives the commands' default); so does a custom
    registry ``reg``, which the worker processes would not see. ``client`` (an existing
    ``distributed.Client``) runs them on its cluster.
    """
    selected = [ob for ob in load_obligations(reg) if not only or ob.id.startswith(only)]
    if client is not None or scheduler is not None or (workers is not None and workers != 1 and reg is None):
        return run_obligations_parallel(selected, profile, seed, workers=2 if workers is None else workers,
                                        scheduler=scheduler, progress=progress, client=client)
    ctx = Context(profile=profile, seed=seed)
    results = []
    for ob in selected:
        if progress:
            progress(ob.id)
        results.append(run_obligation(ob, ctx))
    return results


def default_workers(only: str | None = None) -> int:
    """Worker processes of a ledger run by default (``gpc-verify ledger`` and ``report`` without
    ``--workers``): the available cores, capped at the number of independent tasks of the selected
    obligations (:func:`ledger_tasks`); 1 (the serial run) on one core."""
    from gpc_verify.claims.parallel import available_cores
    from gpc_verify.claims.parallel import default_workers as _default

    if available_cores() < 2:
        return 1
    selected = [ob for ob in load_obligations() if not only or ob.id.startswith(only)]
    return _default(len(ledger_tasks(selected)))


def summarize(results: list[ObligationResult]) -> dict[str, dict[str, int]]:
    """Counts of each verdict, per theorem and in total.

    Besides one count per verdict, each row splits ``proved`` by scope: ``proved_general``
    (symbolic in everything the claim quantifies over) and ``proved_instances`` (exact on a
    listed set of instances, shown as "proved on k instances"); ``proved`` is their sum.
    """
    out: dict[str, dict[str, int]] = {}
    for r in results:
        for key in (r.obligation.theorem, "total"):
            row = out.setdefault(key, {**{v.value: 0 for v in Verdict}, "proved_general": 0, "proved_instances": 0})
            row[r.outcome.verdict.value] += 1
            if r.outcome.verdict == Verdict.PROVED:
                general = r.outcome.resolved_scope() == Scope.GENERAL
                row["proved_general" if general else "proved_instances"] += 1
    return out


# --------------------------------------------------------------------------------------
# the parallel ledger (the Dask machinery is gpc_verify.claims.parallel's)
# --------------------------------------------------------------------------------------

_WORKER_CONTEXTS: dict[tuple[str, int], Any] = {}
"""One ledger Context per (profile, seed) in each worker process, so that checks run on the same
worker share cached simulations as they do in a serial run (the cache holds deterministic values
only, so sharing it or not changes no result)."""


def _run_obligations_by_id(ids: Sequence[str], profile: str, seed: int) -> list[tuple[str, Any, float]]:
    """Worker side: run ledger obligations by id, in order; ``[(id, outcome, seconds), ...]``."""
    import warnings

    # the worker's own threads (heartbeats) draw from the global ``random`` module while hypothesis
    # generates, which hypothesis reports as a strategy using ``random``; the draws are unaffected
    warnings.filterwarnings("ignore", message="Do not use the `random` module inside strategies")
    ctx = _WORKER_CONTEXTS.setdefault((profile, seed), Context(profile=profile, seed=seed))
    by_id = {o.id: o for o in load_obligations()}
    out = []
    for oid in ids:
        r = run_obligation(by_id[oid], ctx)
        out.append((oid, r.outcome, r.seconds))
    return out


OWN_TASK = frozenset({"R1.boundary"})
"""Obligations that run as a task of their own: each costs about a third of the ci ledger's CPU and
shares no cached value with another obligation, so it would only hold up the rest of its group."""


def ledger_tasks(obligations: Sequence[Obligation]) -> list[list[str]]:
    """The ledger's obligations as independent tasks, ids in ledger order within each task.

    One task per theorem, since checks of one theorem share cached simulations and random cases
    and keeping them on one worker avoids computing those twice (a split of a theorem's paper
    claims from its repairs cost more CPU in duplicates than it gained in balance); the obligations
    of :data:`OWN_TASK` alone. Tasks come longest first (own tasks, then by the number of
    obligations), so that workers taking the next task as they become free finish at about the
    same time. Which worker runs what changes no result.
    """
    groups: dict[tuple[str, str], list[str]] = {}
    for ob in obligations:
        key = ("obligation", ob.id) if ob.id in OWN_TASK else ("theorem", ob.theorem)
        groups.setdefault(key, []).append(ob.id)
    return sorted(groups.values(), key=lambda ids: (ids[0] not in OWN_TASK, -len(ids)))


def run_obligations_parallel(obligations: Sequence[Obligation], profile: str, seed: int, *, workers: int = 2,
                             scheduler: str | None = None, progress: Callable[[str], None] | None = None,
                             client: Any = None) -> list[ObligationResult]:
    """Run ledger obligations as independent Dask tasks (:func:`ledger_tasks`); ``ObligationResult`` s
    in the given order.

    Each obligation is sent by id (the check functions are looked up in the worker), with the
    run's profile and seed, so every verdict and its evidence equal those of the serial run.
    ``client`` (an existing ``distributed.Client``) replaces ``workers``/``scheduler``.
    """
    from gpc_verify.claims.parallel import dask_client, map_tasks

    obs = list(obligations)
    by_id = {ob.id: ob for ob in obs}

    def done(_i: int, res: list[tuple[str, Any, float]]) -> None:
        if progress is not None:
            for oid, _, _ in res:
                progress(oid)

    args = [(ids, profile, seed) for ids in ledger_tasks(obs)]
    if client is not None:
        raw = map_tasks(_run_obligations_by_id, args, client=client, label="ledger", progress=False, on_result=done)
    else:
        with dask_client(workers, scheduler, one_task_at_a_time=True) as cl:
            raw = map_tasks(_run_obligations_by_id, args, client=cl, label="ledger", progress=False, on_result=done)
    got = {oid: (outcome, seconds) for chunk in raw for oid, outcome, seconds in chunk}
    return [ObligationResult(by_id[ob.id], *got[ob.id]) for ob in obs]
