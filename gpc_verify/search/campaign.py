"""Falsification campaigns: many random cases of one property, run on Dask distributed.

``gpc-verify campaign CLAIM --cases N [--workers K] [--scheduler ADDRESS] [--seed S] [--json]``
draws ``N`` cases of a falsifier claim of :data:`gpc_verify.search.margins.CLAIMS` (the claims of
Theorem 1, Theorem 2 and Corollaries 1-2 attacked by the falsifier: ``J_x <= J*`` (16), ``V``
nonincreasing (10), ``V' <= 0`` after (13), consensus, bounded weights, ..., and the suite's
repaired statements) or of a property of :data:`gpc_verify.search.properties.PROPERTIES`, and evaluates
each one as a Dask task.

Same evidence, same word
------------------------
A claim's cases come from the space ``falsify`` searches
(:func:`gpc_verify.search.cases.search_space`), each case counts as ``falsify`` counts it
(:func:`gpc_verify.search.margins.outcome_of`) and the counts map to the verdict word by the one function
:func:`gpc_verify.search.margins.search_verdict`: ``campaign consensus`` and ``falsify consensus`` attack
the same cases and cannot say ``holds`` and ``refuted`` for the same evidence.

Determinism
-----------
Case ``i`` is drawn by hypothesis from the claim's search space under the seed
``SeedSequence([seed, i])``, inside the task, so verdicts, counts, the worst margin and the
counterexamples are identical for any number of workers and any completion order. No wall-clock
limit enters a result (tasks run outside the main thread, where the falsifier's time limit is
off); every simulation is bounded by its horizon and stops on non-finite or divergent states.

Counterexamples
---------------
The ``max_counterexamples`` worst failing cases (by margin, then index) are shrunk -- numbers
rounded, horizon halved, initial states rounded -- keeping each step only while the case still
fails, then written as spec files (``gpc-verify simulate FILE`` re-runs one) into ``out``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import jsonable

__all__ = ["CampaignResult", "case_seed", "draw_case", "evaluate_case", "run_campaign", "shrink_case"]

MAX_COUNTEREXAMPLES = 3
"""Counterexamples shrunk and written per campaign (the worst by margin)."""
SAMPLES_PER_INTERVAL = 8
"""Output samples per switching interval of a claim that has no property of its own (the
properties' default)."""


def case_seed(seed: int, index: int) -> int:
    """The seed of case ``index`` of a campaign with seed ``seed`` (independent of the workers)."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1, dtype=np.uint32)[0])


def _property(name: str) -> Any:
    """The falsifier claim (:data:`gpc_verify.search.margins.CLAIMS`) or the property of
    :data:`gpc_verify.search.properties.PROPERTIES` named ``name`` (a claim when it is both)."""
    from gpc_verify.search.margins import CLAIMS
    from gpc_verify.search.properties import PROPERTIES

    if name in CLAIMS:
        return CLAIMS[name]
    if name not in PROPERTIES:
        raise SpecError("claim", f"unknown claim {name!r}; choose one of {sorted({*CLAIMS, *PROPERTIES})}")
    return PROPERTIES[name]


def _space(name: str) -> Any:
    """Where the cases of a campaign on ``name`` come from: for a falsifier claim the space
    :func:`gpc_verify.search.falsify.falsify` searches (:func:`gpc_verify.search.cases.search_space`), so that a
    campaign and ``falsify`` of one claim weigh evidence from the same cases; for the other
    properties (``v_jumps_bookkeeping``, ``published_gains``) the property's own space."""
    from gpc_verify.search.cases import search_space
    from gpc_verify.search.margins import CLAIMS
    from gpc_verify.search.properties import PROPERTIES

    _property(name)
    return search_space(name) if name in CLAIMS else PROPERTIES[name].space()


_SPEC_CACHE: dict[str, Any] = {}


def _spec_of(spec_text: str) -> Any:
    """The validated spec of a campaign on a user's system (parsed once per worker process; the
    declared Lipschitz constant was checked when the command read the file)."""
    spec = _SPEC_CACHE.get(spec_text)
    if spec is None:
        import tomllib

        from gpc_verify.inputs.spec import parse_spec

        spec = _SPEC_CACHE[spec_text] = parse_spec(tomllib.loads(spec_text), "<campaign spec>",
                                                   check_lipschitz=False)
    return spec


def draw_case(name: str, seed: int, index: int, spec_text: str | None = None) -> Any:
    """Case ``index`` of property ``name`` under campaign seed ``seed`` (a :class:`~gpc_verify.search.cases.Case`).

    Hypothesis' first example of a run is its simplest one, the same for every seed; the case is
    the second example of a generation-only run seeded with :func:`case_seed`. With ``spec_text``
    (a spec file's TOML) the case is one of that system: its agent, design and graphs, a drawn
    switching signal (dwell >= the spec's) and x0 (:func:`gpc_verify.search.attack.spec_space`).
    """
    from hypothesis import HealthCheck, Phase, Verbosity, given, settings
    from hypothesis import seed as hypothesis_seed

    seen: list[Any] = []

    if spec_text is not None:
        from gpc_verify.search.attack import spec_space

        _property(name)
        space = spec_space(_spec_of(spec_text))
    else:
        space = _space(name)

    @settings(max_examples=2, database=None, deadline=None, derandomize=False, phases=(Phase.generate,),
              suppress_health_check=list(HealthCheck), print_blob=False, verbosity=Verbosity.quiet)
    @hypothesis_seed(case_seed(seed, index))
    @given(space)
    def collect(case: Any) -> None:
        seen.append(case)

    from gpc_verify.search.reproducible import controlled

    with controlled():  # the draws depend on the seed only, not on the install or the cwd
        collect()
    return seen[-1]


def _evaluate(name: str, case: Any) -> Any:
    """One case evaluated as the property of that name evaluates it (its evaluator and sampling),
    or, for a claim without a property, by :func:`gpc_verify.search.margins.evaluate`."""
    from gpc_verify.search.margins import evaluate
    from gpc_verify.search.properties import PROPERTIES

    p = PROPERTIES.get(name)
    if p is None:
        return evaluate(name, case, samples_per_interval=SAMPLES_PER_INTERVAL)
    if p.evaluator is not None:
        return p.evaluator(case)
    return evaluate(p.claim or name, case, samples_per_interval=p.samples_per_interval)


def _classify(ev: Any) -> str:
    """passed / failed / inconclusive / skipped (:func:`gpc_verify.search.margins.outcome_of`, as
    :func:`gpc_verify.search.falsify.falsify` and :func:`gpc_verify.search.properties.run_property` count)."""
    from gpc_verify.search.margins import outcome_of

    return str(outcome_of(ev))


def evaluate_case(name: str, seed: int, index: int, spec_text: str | None = None) -> dict[str, Any]:
    """Worker task: draw and evaluate case ``index``; a small picklable record of the outcome."""
    import warnings

    from gpc_verify.core.budget import work_budget

    # cut by work done, not by wall clock: the same outcome on every worker, under any load
    with np.errstate(all="ignore"), warnings.catch_warnings(), work_budget():
        warnings.simplefilter("ignore")
        case = draw_case(name, seed, index, spec_text)
        ev = _evaluate(name, case)
    return {"index": index, "case_seed": case_seed(seed, index), "outcome": _classify(ev),
            "status": ev.status, "margin": float(ev.margin) if math.isfinite(ev.margin) else None,
            "tolerance": float(ev.tolerance), "n": int(case.n), "method": case.method}


def shrink_case(name: str, seed: int, index: int, spec_text: str | None = None) -> dict[str, Any]:
    """Worker task: shrink failing case ``index``; its spec document and margins before/after.

    Steps, each kept only while the case still fails: readable numbers
    (:func:`gpc_verify.search.falsify.round_case`), the horizon halved (down to one dwell), initial
    states rounded to one decimal.
    """
    import warnings

    from gpc_verify.core.budget import work_budget
    from gpc_verify.search.falsify import round_case

    def fails(c: Any) -> tuple[bool, float]:
        ev = _evaluate(name, c)
        return _classify(ev) == "failed", float(ev.margin)

    with np.errstate(all="ignore"), warnings.catch_warnings(), work_budget():
        warnings.simplefilter("ignore")
        case = draw_case(name, seed, index, spec_text)
        ok, margin0 = fails(case)
        margin = margin0
        steps: list[str] = []
        if ok:
            steps_try = (("rounded", round_case), ("x0 to 1 decimal", lambda c: replace(c, x0=np.round(c.x0, 1))))
            for label, make in steps_try:
                cand = make(case)
                bad, m = fails(cand)
                if bad:
                    case, margin = cand, m
                    steps.append(label)
            while case.horizon / 2 >= case.dwell:
                cand = replace(case, horizon=float(case.horizon / 2))
                bad, m = fails(cand)
                if not bad:
                    break
                case, margin = cand, m
                steps.append(f"horizon {case.horizon:g}")
    doc = case.spec_dict()
    doc["notes"] = (f"campaign {name}: case {index} of seed {seed} (case seed {case_seed(seed, index)}); "
                    f"margin {margin:.6g} after shrinking ({', '.join(steps) or 'no step kept'}), "
                    f"{margin0:.6g} before")
    return {"index": index, "spec": doc, "margin": margin, "margin_before_shrink": margin0,
            "shrink_steps": steps, "still_fails": ok}


@dataclass
class CampaignResult:
    """Summary of a campaign (the JSON of ``gpc-verify campaign --json``)."""

    claim: str
    cases: int
    passed: int
    failed: int
    inconclusive: int
    skipped: int
    worst_margin: float | None
    counterexamples: list[dict[str, Any]]
    seed: int
    workers: int
    seconds: float
    out: str | None
    tolerance: float
    records: list[dict[str, Any]] = field(default_factory=list, repr=False)
    phase_seconds: dict[str, float] = field(default_factory=dict)

    @property
    def verdict(self) -> str:
        """``refuted`` on any failure, ``inconclusive`` on no decided or any undecided case, else ``holds``:
        :func:`gpc_verify.search.margins.search_verdict` of the counts, the mapping ``falsify`` uses."""
        from gpc_verify.search.margins import search_verdict

        return search_verdict({"passed": self.passed, "failed": self.failed,
                               "inconclusive": self.inconclusive, "skipped": self.skipped}).value

    def to_json(self) -> dict[str, Any]:
        return jsonable({
            "claim": self.claim, "cases": self.cases, "passed": self.passed, "failed": self.failed,
            "inconclusive": self.inconclusive, "skipped": self.skipped, "worst_margin": self.worst_margin,
            "counterexamples": self.counterexamples, "seed": self.seed, "workers": self.workers,
            "seconds": round(self.seconds, 3),
            "phase_seconds": {k: round(v, 3) for k, v in self.phase_seconds.items()},
            "verdict": self.verdict, "tolerance": self.tolerance,
            "out": self.out,
            "statuses": _count(r["status"] for r in self.records),
        })


def _count(items: Any) -> dict[str, int]:
    out: dict[str, int] = {}
    for x in items:
        out[x] = out.get(x, 0) + 1
    return dict(sorted(out.items()))


def default_out(claim: str, seed: int) -> Path:
    """Where counterexample specs go unless ``out`` is given: ``campaign-<claim>-<seed>`` in
    :func:`gpc_verify.core.outputs.default_output_dir` (never the current directory)."""
    from gpc_verify.core.outputs import default_output_dir

    return default_output_dir() / f"campaign-{claim}-{seed}"


def run_campaign(claim: str, cases: int, *, seed: int = 0, workers: int = 2, scheduler: str | None = None,
                 out: Path | None = None, max_counterexamples: int = MAX_COUNTEREXAMPLES,
                 progress: bool | None = None, client: Any = None, spec_text: str | None = None) -> CampaignResult:
    """Evaluate ``cases`` random cases of property ``claim`` on Dask; shrink and write counterexamples.

    Parameters
    ----------
    claim : str
        A property of :data:`gpc_verify.search.properties.PROPERTIES`.
    cases : int
        Number of cases drawn (``>= 1``).
    seed : int
        Campaign seed; case ``i`` uses :func:`case_seed` ``(seed, i)``.
    workers, scheduler
        An embedded ``LocalCluster`` of ``workers`` single-threaded processes, or the cluster at
        ``scheduler``; ``client`` (an existing ``distributed.Client``) overrides both.
    out : Path, optional
        Directory of the counterexample specs (default :func:`default_out`); created only when
        there is a counterexample.
    spec_text : str, optional
        A user's spec (TOML): the cases keep its agent, design and graphs and draw the switching
        signal (dwell >= the spec's) and x0 (:func:`gpc_verify.search.attack.spec_space`).

    Raises
    ------
    SpecError
        Unknown claim, ``cases < 1``, bad ``workers`` or unreachable ``scheduler``.
    """
    from gpc_verify.claims.parallel import dask_client, map_tasks
    from gpc_verify.search.falsify import write_spec

    p = _property(claim)
    if not isinstance(cases, int) or isinstance(cases, bool) or cases < 1:
        raise SpecError("--cases", f"must be an integer >= 1, got {cases!r}")
    out_dir = Path(out) if out is not None else default_out(claim, seed)
    if out_dir.exists() and not out_dir.is_dir():
        raise SpecError("--out", f"{out_dir} exists and is not a directory")
    t0 = time.perf_counter()

    phases: dict[str, float] = {}

    def body(cl: Any) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
        t_eval = time.perf_counter()
        recs = map_tasks(evaluate_case, [(claim, seed, i, spec_text) for i in range(cases)], client=cl,
                         label=f"campaign {claim}", progress=progress)
        phases["evaluate"] = time.perf_counter() - t_eval
        t_shrink = time.perf_counter()
        failing = sorted((r for r in recs if r["outcome"] == "failed"), key=lambda r: (r["margin"], r["index"]))
        shr = map_tasks(shrink_case, [(claim, seed, r["index"], spec_text) for r in failing[:max_counterexamples]],
                        client=cl, label="shrinking", progress=progress) if failing else []
        phases["shrink"] = time.perf_counter() - t_shrink
        return recs, shr

    n_workers = workers
    if client is not None:
        records, shrunk = body(client)
        n_workers = len(client.scheduler_info().get("workers", {}))
    else:
        with dask_client(workers, scheduler) as cl:
            records, shrunk = body(cl)
            if scheduler is not None:
                n_workers = len(cl.scheduler_info().get("workers", {}))
    cex = []
    for s in shrunk:
        path = write_spec(s["spec"], out_dir / f"{claim}-case{s['index']}.toml")
        cex.append({"index": s["index"], "case_seed": case_seed(seed, s["index"]), "file": str(path),
                    "margin": s["margin"], "margin_before_shrink": s["margin_before_shrink"],
                    "shrink_steps": s["shrink_steps"], "command": f"gpc-verify simulate {path} --json"})
    counts = _count(r["outcome"] for r in records)
    margins = [r["margin"] for r in records if r["outcome"] in ("passed", "failed")]
    tol = records[0]["tolerance"] if records else float(getattr(p, "tolerance", 0.0))
    return CampaignResult(claim=claim, cases=cases, passed=counts.get("passed", 0), failed=counts.get("failed", 0),
                          inconclusive=counts.get("inconclusive", 0), skipped=counts.get("skipped", 0),
                          worst_margin=min(margins) if margins else None, counterexamples=cex, seed=seed,
                          workers=n_workers, seconds=time.perf_counter() - t0,
                          out=str(out_dir) if cex else None, tolerance=tol, records=records,
                          phase_seconds=phases)


def cli_campaign(claim: str, cases: int, workers: int, scheduler: str | None, seed: int, out: str | None,
                 as_json: bool, emit: Callable[[Any], None], spec_text: str | None = None) -> int:
    """``gpc-verify campaign``: exit 0 when the campaign ran (whatever the verdict), 2 on bad input."""
    res = run_campaign(claim, cases, seed=seed, workers=workers, scheduler=scheduler,
                       out=Path(out) if out else None, spec_text=spec_text)
    if as_json:
        emit(res.to_json())
        return 0
    print(f"campaign {res.claim}: {res.cases} cases, seed {res.seed}, {res.workers} worker(s), {res.seconds:.1f} s")
    print(f"  passed {res.passed}  failed {res.failed}  inconclusive {res.inconclusive}  skipped {res.skipped}"
          f"  worst margin {res.worst_margin}  (tolerance {res.tolerance:g})  verdict: {res.verdict}")
    if res.counterexamples:
        print(f"  counterexamples (shrunk) written to {res.out}:")
        for c in res.counterexamples:
            print(f"    case {c['index']}: margin {c['margin']:.6g}  {c['file']}")
    return 0
