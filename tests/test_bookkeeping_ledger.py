"""Every refusal of the proof ledger, each with its near miss accepted.

A toy paper is built in code (:class:`gpc_verify.claims.registry.Registry`) whose one decider module is a
module object registered under the suite's decider package; the ledger's tables of deciders are
fresh for each test, so the bundled paper's registrations are untouched.
"""

from __future__ import annotations

import importlib.machinery
import json
import sys
import types
from collections.abc import Callable, Iterator

import pytest

from gpc_verify.claims import ledger
from gpc_verify.claims.registry import Claim, Paper, Registry, RegistryError, Theorem
from gpc_verify.cli.main import main
from gpc_verify.core.errors import SimulationDiverged
from gpc_verify.core.verdict import Evidence, Kind, Outcome, Scope, Verdict

MOD = "gpc_verify.proofs.xi._toy_ledger_deciders"
OTHER = "gpc_verify.proofs.xi._toy_other_deciders"


@pytest.fixture
def toy(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """Fresh decider tables and two importable toy decider modules."""
    monkeypatch.setattr(ledger, "_DECIDERS", {})
    monkeypatch.setattr(ledger, "_DECIDER_MODULES", {})
    for name in (MOD, OTHER):
        m = types.ModuleType(name)
        m.__spec__ = importlib.machinery.ModuleSpec(name, None)
        monkeypatch.setitem(sys.modules, name, m)
    yield


def claim(cid: str, theorem: str = "a", **kw: object) -> Claim:
    return Claim(id=cid, theorem=theorem, role=str(kw.get("role", "step")), origin=str(kw.get("origin", "paper")),
                 kind=Kind.IDENTITY, location=f"eq. ({cid})", text=f"text {cid}", latex=f"latex {cid}",
                 method=f"method {cid}")


def toy_registry(*claims: Claim, modules: tuple[str, ...] = (MOD,)) -> Registry:
    return Registry(Paper("toy", "Toy", ("A",), "A", "", modules), (Theorem("a", "A"), Theorem("b", "B")),
                    claims, {}, "toy.toml")


def decider(cid: str, outcome: Callable[[ledger.Context], object] | None = None, module: str = MOD,
            name: str | None = None) -> Callable[[ledger.Context], Outcome]:
    """Register a decider of ``cid`` defined in ``module`` (proved in general unless ``outcome``)."""
    def check(ctx: ledger.Context) -> Outcome:
        if outcome is not None:
            return outcome(ctx)  # type: ignore[return-value]
        return Outcome(Verdict.PROVED, Evidence(method="toy"), f"{cid} proved", scope=Scope.GENERAL)
    check.__module__ = module
    check.__qualname__ = name or f"check_{cid.replace('.', '_')}"
    return ledger.decides(cid)(check)


def test_every_claim_with_its_decider_is_an_obligation_in_theorem_order(toy: None) -> None:
    reg = toy_registry(claim("X.b1", "b"), claim("X.a1"), claim("X.b2", "b"), claim("X.a2"))
    for cid in reg.ids:
        decider(cid)
    obs = ledger.load_obligations(reg)
    assert [o.id for o in obs] == ["X.a1", "X.a2", "X.b1", "X.b2"]
    assert [o.order for o in obs] == [1, 3, 0, 2]
    o = obs[0]
    assert (o.theorem, o.location, o.statement_latex, o.statement_text, o.method) == (
        "a", "eq. (X.a1)", "latex X.a1", "text X.a1", "method X.a1")


def test_a_claim_without_a_decider_is_refused(toy: None) -> None:
    reg = toy_registry(claim("X.a1"), claim("X.a2"), claim("X.b1", "b"))
    decider("X.a1")
    decider("X.b1")
    with pytest.raises(RegistryError, match=r"toy\.toml: claims without a decider \(@decides\) in "
                                            rf"\['{MOD}'\]: \['X\.a2'\]$"):
        ledger.load_obligations(reg)
    decider("X.a2")                               # the near miss: now every claim is decided
    assert len(ledger.load_obligations(reg)) == 3


def test_a_decider_in_another_module_does_not_count(toy: None) -> None:
    """A claim decided only by a module the paper file does not name has a decider all the same
    (the table is global), but a decider of a claim unknown to the paper is refused only in the
    paper's own modules."""
    reg = toy_registry(claim("X.a1"))
    decider("X.a1")
    decider("X.ghost", module=OTHER)
    assert [o.id for o in ledger.load_obligations(reg)] == ["X.a1"]
    decider("Y.ghost", module=MOD)
    with pytest.raises(RegistryError, match=r"toy\.toml: deciders for claims that are not in the registry: "
                                            r"\['Y\.ghost'\]"):
        ledger.load_obligations(reg)


def test_more_than_ten_missing_deciders_are_counted(toy: None) -> None:
    reg = toy_registry(*[claim(f"X.a{i:02d}") for i in range(12)])
    with pytest.raises(RegistryError, match=r"\['X\.a00', .*'X\.a09'\] and 2 more$"):
        ledger.load_obligations(reg)
    decider("X.a00")
    with pytest.raises(RegistryError, match=r"'X\.a10'\] and 1 more$"):
        ledger.load_obligations(reg)
    decider("X.a01")
    with pytest.raises(RegistryError, match=r"'X\.a11'\]$"):
        ledger.load_obligations(reg)


def test_a_claim_decided_twice_is_refused(toy: None) -> None:
    decider("X.a1", name="first")
    with pytest.raises(ValueError, match=r"claim 'X\.a1' has two deciders: first and second"):
        decider("X.a1", name="second")
    # the near miss: the same function registered again (a module imported twice) replaces it
    again = decider("X.a1", name="first")
    assert ledger._DECIDERS["X.a1"] is again


def test_a_decider_module_outside_the_suite_is_refused_before_import(toy: None) -> None:
    reg = toy_registry(claim("X.a1"), modules=(MOD, "json"))
    decider("X.a1")
    with pytest.raises(RegistryError, match=r"toy\.toml: paper\.modules\[1\]: 'json' is not a decider module"):
        ledger.load_obligations(reg)


def _run(fn: Callable[[ledger.Context], object]) -> Outcome:
    reg = toy_registry(claim("X.a1"))
    decider("X.a1", fn)
    (ob,) = ledger.load_obligations(reg)
    return ledger.run_obligation(ob, ledger.Context()).outcome


def test_a_decider_returning_no_outcome_is_inconclusive(toy: None) -> None:
    out = _run(lambda ctx: "proved")
    assert out.verdict == Verdict.INCONCLUSIVE
    assert out.summary == "check crashed: TypeError: check returned str, not Outcome"
    assert out.evidence.details["error"] == "TypeError: check returned str, not Outcome"


def test_a_decider_returning_an_outcome_keeps_it(toy: None) -> None:
    ok = Outcome(Verdict.REFUTED, Evidence(method="toy", cases=4, failures=1), "a counterexample",
                 scope=Scope.INSTANCES)
    out = _run(lambda ctx: ok)
    assert (out.verdict, out.summary, out.evidence.cases, out.evidence.failures) == (
        Verdict.REFUTED, "a counterexample", 4, 1)


def test_a_crashing_decider_is_inconclusive_never_a_pass(toy: None) -> None:
    def crash(ctx: ledger.Context) -> Outcome:
        raise ZeroDivisionError("planted")
    out = _run(crash)
    assert out.verdict == Verdict.INCONCLUSIVE and out.summary == "check crashed: ZeroDivisionError: planted"
    assert "ZeroDivisionError" in out.evidence.details["traceback"]

    def diverged(ctx: ledger.Context) -> Outcome:
        raise SimulationDiverged("state blew up")
    out = _run(diverged)
    assert (out.verdict, out.evidence.method, out.evidence.details) == (
        Verdict.INCONCLUSIVE, "simulation stopped", {"reason": "state blew up"})


def test_only_selects_by_prefix(toy: None) -> None:
    reg = toy_registry(claim("X.a1"), claim("X.a2"), claim("X.b1", "b"), claim("Y.a1"))
    for cid in reg.ids:
        decider(cid)
    assert [r.obligation.id for r in ledger.run_ledger(only="X.a", reg=reg)] == ["X.a1", "X.a2"]
    assert [r.obligation.id for r in ledger.run_ledger(only="X.", reg=reg)] == ["X.a1", "X.a2", "X.b1"]
    assert [r.obligation.id for r in ledger.run_ledger(only="Z", reg=reg)] == []
    assert [r.obligation.id for r in ledger.run_ledger(reg=reg)] == ["X.a1", "X.a2", "Y.a1", "X.b1"]


def test_cli_refuses_an_only_prefix_that_selects_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ledger", "--only", "ZZ.nothing"]) == 2
    err = capsys.readouterr().err
    assert "--only: no obligation id starts with 'ZZ.nothing'" in err and "Traceback" not in err
    assert main(["ledger", "--id", "T1.no-such-step"]) == 2
    assert "--id: unknown obligation 'T1.no-such-step'" in capsys.readouterr().err
    # the near miss: a prefix that selects one obligation runs it
    assert main(["ledger", "--only", "M.LN", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [o["id"] for o in out["obligations"]] == ["M.LN"]
    assert out["summary"]["total"]["proved"] + out["summary"]["total"]["holds"] == 1


def test_summarize_counts_each_verdict_and_splits_proved_by_scope(toy: None) -> None:
    verdicts = {"X.a1": (Verdict.PROVED, Scope.GENERAL), "X.a2": (Verdict.PROVED, Scope.INSTANCES),
                "X.a3": (Verdict.PROVED, None), "X.b1": (Verdict.REFUTED, Scope.INSTANCES),
                "X.b2": (Verdict.HOLDS, Scope.INSTANCES), "X.b3": (Verdict.INCONCLUSIVE, None)}
    reg = toy_registry(*[claim(c, "a" if ".a" in c else "b") for c in verdicts])
    for cid, (v, sc) in verdicts.items():
        decider(cid, lambda ctx, v=v, sc=sc: Outcome(v, Evidence(method="toy", cases=2), "", scope=sc))
    rows = ledger.summarize(ledger.run_ledger(reg=reg))
    zero = {"proved": 0, "holds": 0, "refuted": 0, "inconclusive": 0, "proved_general": 0, "proved_instances": 0}
    assert rows == {"a": {**zero, "proved": 3, "proved_general": 1, "proved_instances": 2},
                    "b": {**zero, "holds": 1, "refuted": 1, "inconclusive": 1},
                    "total": {**zero, "proved": 3, "proved_general": 1, "proved_instances": 2, "holds": 1,
                              "refuted": 1, "inconclusive": 1}}


def test_an_obligation_carries_every_field_of_its_claim(toy: None) -> None:
    c = Claim(id="X.a1", theorem="a", role="repair", origin="suite", kind=Kind.LIMIT, location="loc", text="txt",
              latex="tex", method="meth", depends_on=("X.a0",), repairs=("X.a0",), property="prop",
              corrected_by=("X.a2",), part_of="X.a3")
    ob = ledger.Obligation.from_claim(c, lambda ctx: Outcome(Verdict.HOLDS, Evidence(method="m")), 7)
    r = ledger.ObligationResult(ob, Outcome(Verdict.HOLDS, Evidence(method="m", cases=5, tolerance=1e-9), "s"), 0.5)
    j = r.to_json()
    assert {k: j[k] for k in ("id", "theorem", "location", "statement_latex", "statement_text", "kind", "method",
                              "role", "origin", "depends_on", "repairs", "corrected_by", "part_of", "verdict",
                              "scope", "instance_count", "summary")} == {
        "id": "X.a1", "theorem": "a", "location": "loc", "statement_latex": "tex", "statement_text": "txt",
        "kind": "limit", "method": "meth", "role": "repair", "origin": "suite", "depends_on": ["X.a0"],
        "repairs": ["X.a0"], "corrected_by": ["X.a2"], "part_of": "X.a3", "verdict": "holds",
        "scope": "instances", "instance_count": 5, "summary": "s"}
    assert (ob.order, ob.property) == (7, "prop")


def test_context_profile_scales_cases_and_seeds_are_reproducible() -> None:
    assert ledger.Context(profile="ci").n_cases(3, 30) == 3
    assert ledger.Context(profile="thorough").n_cases(3, 30) == 30
    a, b = ledger.Context(seed=1), ledger.Context(seed=2)
    assert a.rng("x").integers(1 << 30) == ledger.Context(seed=1).rng("x").integers(1 << 30)
    assert a.rng("x").integers(1 << 30) != b.rng("x").integers(1 << 30)
    assert a.rng("x").integers(1 << 30) != a.rng("y").integers(1 << 30)


def test_a_check_runs_under_the_ledgers_work_budget(toy: None) -> None:
    """Simulated cases inside a check are cut by work done, never by wall clock: the check sees
    the ledger's budget of right-hand-side evaluations, and the budget ends with the check."""
    from gpc_verify.core.budget import LEDGER_MAX_RHS, current_budget, work_budget

    with work_budget(None):  # the tests' own budget lifted: the ledger sets its own
        out = _run(lambda ctx: Outcome(Verdict.HOLDS, Evidence(method="m", details={"budget": current_budget()}),
                                       "s"))
        assert current_budget() is None
    assert out.verdict == Verdict.HOLDS and out.evidence.details["budget"] == LEDGER_MAX_RHS


def test_the_context_scales_case_counts_by_profile_and_seeds_each_check_apart() -> None:
    ci, thorough = ledger.Context(), ledger.Context(profile="thorough")
    assert (ci.n_cases(3, 300), thorough.n_cases(3, 300)) == (3, 300)
    a, b = ledger.Context(seed=5), ledger.Context(seed=5)
    assert (a.rng("T1").integers(0, 2**62, 4) == b.rng("T1").integers(0, 2**62, 4)).all()
    assert (a.rng("ab").integers(0, 2**62, 4) == a.rng(1 * 97 + 2 * 98).integers(0, 2**62, 4)).all()
    assert (a.rng("ab").integers(0, 2**62, 4) != a.rng("ba").integers(0, 2**62, 4)).any()
    assert (a.rng(1).integers(0, 2**62, 4) != ledger.Context(seed=6).rng(1).integers(0, 2**62, 4)).any()
