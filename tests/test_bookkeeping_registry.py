"""Near misses of the claim registry's validation: every field of a paper file, each on both sides.

A small, valid paper file (no ``extends``, no decider modules) is loaded through the public loader
:func:`gpc_verify.claims.registry.load_registry`; each test changes one field of it and expects either the
file accepted with exactly the value written, or a :class:`RegistryError` whose message names the
claim (or table) and the field.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

from gpc_verify.claims import registry as R
from gpc_verify.core.verdict import Kind

PAPER: dict[str, Any] = {"key": "toy", "title": "A toy paper", "authors": ["A. Author"], "short": "Author",
                         "modules": []}
THEOREMS: list[dict[str, Any]] = [{"key": "thm", "label": "Theorem 1"}, {"key": "cor", "label": "Corollary 1"}]
PROPERTIES: dict[str, dict[str, Any]] = {"prop": {"location": "Sec. 2", "text": "a property", "attacks": ["A.step"]}}


def _claim(cid: str, **kw: Any) -> dict[str, Any]:
    base = {"id": cid, "theorem": "thm", "role": "step", "kind": "identity", "location": "eq. (1)",
            "text": f"statement {cid}", "method": "by hand"}
    base.update(kw)
    return base


def _claims() -> list[dict[str, Any]]:
    """Five claims: a lemma, a step using it, a conclusion using the step, a part of the
    conclusion, and a suite repair of the step."""
    return [
        _claim("A.lemma", role="lemma"),
        _claim("A.step", depends_on=["A.lemma"], property="prop", corrected_by=["A.lemma"]),
        _claim("A.concl", role="conclusion", kind="implication", depends_on=["A.step"]),
        _claim("A.part", role="conclusion", kind="limit", part_of="A.concl", theorem="cor"),
        _claim("S.fix", role="repair", origin="suite", repairs=["A.step"], depends_on=["A.lemma"],
               latex="x = y"),
    ]


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(type(v))


def _toml(paper: dict[str, Any], theorems: list[dict[str, Any]], props: dict[str, dict[str, Any]],
          claims: list[dict[str, Any]], top: str = "") -> str:
    out = [top, "[paper]"] + [f"{k} = {_value(v)}" for k, v in paper.items()]
    for t in theorems:
        out += ["", "[[theorem]]"] + [f"{k} = {_value(v)}" for k, v in t.items()]
    for name, p in props.items():
        out += ["", f"[property.{name}]"] + [f"{k} = {_value(v)}" for k, v in p.items()]
    for c in claims:
        out += ["", "[[claim]]"] + [f"{k} = {_value(v)}" for k, v in c.items()]
    return "\n".join(out) + "\n"


def _load(tmp_path: Path, *, paper: dict[str, Any] | None = None, theorems: list[dict[str, Any]] | None = None,
          props: dict[str, dict[str, Any]] | None = None, claims: list[dict[str, Any]] | None = None,
          top: str = "") -> R.Registry:
    p = tmp_path / "toy.toml"
    p.write_text(_toml(PAPER if paper is None else paper, THEOREMS if theorems is None else theorems,
                       PROPERTIES if props is None else props, _claims() if claims is None else claims, top))
    return R.load_registry(p)


def _with(index: int, **changes: Any) -> list[dict[str, Any]]:
    """The claims with claim ``index`` changed (a value of ``None`` deletes the field)."""
    cs = _claims()
    for k, v in changes.items():
        if v is None:
            cs[index].pop(k, None)
        else:
            cs[index][k] = v
    return cs


# --------------------------------------------------------------------------------------
# the valid file, read exactly
# --------------------------------------------------------------------------------------


def test_the_minimal_paper_file_is_accepted_with_every_field_as_written(tmp_path: Path) -> None:
    reg = _load(tmp_path)
    assert reg.paper == R.Paper("toy", "A toy paper", ("A. Author",), "Author", "", ())
    assert reg.theorems == (R.Theorem("thm", "Theorem 1"), R.Theorem("cor", "Corollary 1"))
    assert reg.ids == ("A.lemma", "A.step", "A.concl", "A.part", "S.fix")
    step = reg.claim("A.step")
    assert (step.theorem, step.role, step.origin, step.kind) == ("thm", "step", "paper", Kind.IDENTITY)
    assert (step.depends_on, step.repairs, step.corrected_by, step.part_of, step.property) == (
        ("A.lemma",), (), ("A.lemma",), None, "prop")
    assert step.latex == ""
    part = reg.claim("A.part")
    assert (part.theorem, part.kind, part.part_of) == ("cor", Kind.LIMIT, "A.concl")
    fix = reg.claim("S.fix")
    assert (fix.origin, fix.role, fix.repairs, fix.latex) == ("suite", "repair", ("A.step",), "x = y")
    assert reg.properties["prop"] == R.Property("prop", "Sec. 2", "a property", ("A.step",), True)
    # the derived graph, written by hand
    assert reg.used_by("A.lemma") == ("A.step", "S.fix")
    assert reg.used_by("A.step") == ("A.concl",)
    assert reg.used_by("A.concl") == ()
    assert reg.serves("A.lemma") == ("A.concl",)
    assert reg.serves("A.concl") == ()


@pytest.mark.parametrize("role", R.ROLES)
def test_every_role_is_accepted(tmp_path: Path, role: str) -> None:
    # a repair is the suite's statement naming the paper claim it repairs
    extra: dict[str, Any] = {"origin": "suite", "repairs": ["A.concl"]} if role == "repair" else {}
    assert _load(tmp_path, claims=_with(0, role=role, **extra)).claim("A.lemma").role == role


@pytest.mark.parametrize("kind", [k.value for k in Kind])
def test_every_kind_is_accepted(tmp_path: Path, kind: str) -> None:
    assert _load(tmp_path, claims=_with(0, kind=kind)).claim("A.lemma").kind == Kind(kind)


def test_origin_defaults_to_the_paper_and_suite_is_accepted(tmp_path: Path) -> None:
    assert _load(tmp_path, claims=_with(0, origin="paper")).claim("A.lemma").origin == "paper"
    assert _load(tmp_path, claims=_with(0, origin="suite")).claim("A.lemma").origin == "suite"


# --------------------------------------------------------------------------------------
# one field wrong: refused, naming the claim and the field
# --------------------------------------------------------------------------------------

CLAIM_CASES = [
    # (claim index, changes, message)
    (0, {"id": None}, r"claim\[0\] \(\?\)\.id: must be a non-empty string"),
    (0, {"id": ""}, r"claim\[0\] \(\)\.id: must be a non-empty string, got ''"),
    (0, {"id": 7}, r"claim\[0\] \(7\)\.id: must be a non-empty string, got 7"),
    (1, {"theorem": None}, r"\(A\.step\)\.theorem: must be a non-empty string"),
    (1, {"theorem": "theorem9"}, r"claim A\.step\.theorem: must be one of \['thm', 'cor'\], got 'theorem9'"),
    (1, {"role": None}, r"\(A\.step\)\.role: must be a non-empty string"),
    (1, {"role": "corollary"}, r"\(A\.step\)\.role: must be one of \[.*'reproduction'\], got 'corollary'"),
    (1, {"origin": "reviewer"}, r"\(A\.step\)\.origin: must be one of \['paper', 'suite'\], got 'reviewer'"),
    (1, {"origin": ""}, r"\(A\.step\)\.origin: must be one of \['paper', 'suite'\], got ''"),
    (1, {"origin": 1}, r"\(A\.step\)\.origin: must be a non-empty string, got 1"),
    (1, {"kind": None}, r"\(A\.step\)\.kind: must be a non-empty string"),
    (1, {"kind": "equation"}, r"\(A\.step\)\.kind: must be one of \['identity', .*\], got 'equation'"),
    (1, {"location": None}, r"\(A\.step\)\.location: must be a non-empty string"),
    (1, {"text": ""}, r"\(A\.step\)\.text: must be a non-empty string"),
    (1, {"method": None}, r"\(A\.step\)\.method: must be a non-empty string"),
    (1, {"latex": 3}, r"\(A\.step\)\.latex: must be a non-empty string, got 3"),
    (1, {"depends_on": "A.lemma"}, r"\(A\.step\)\.depends_on: must be a list of strings, got 'A\.lemma'"),
    (1, {"depends_on": ["A.lemma", 2]}, r"\(A\.step\)\.depends_on: must be a list of strings"),
    (1, {"depends_on": ["A.lemma", "A.nope"]}, r"claim A\.step\.depends_on: unknown claim\(s\) \['A\.nope'\]"),
    (4, {"repairs": "A.step"}, r"\(S\.fix\)\.repairs: must be a list of strings"),
    (4, {"repairs": ["A.nope"]}, r"claim S\.fix\.repairs: unknown claim\(s\) \['A\.nope'\]"),
    (4, {"origin": None}, r"claim S\.fix\.repairs: only a suite statement \(origin = \"suite\"\) repairs a claim"),
    (4, {"origin": "paper"}, r"claim S\.fix\.repairs: only a suite statement"),
    (4, {"repairs": None}, r"claim S\.fix\.repairs: a repair must name the claim\(s\) of the paper it repairs"),
    (4, {"repairs": []}, r"claim S\.fix\.repairs: a repair must name the claim\(s\) of the paper it repairs"),
    (4, {"repairs": ["A.step", "S.fix"]}, r"claim S\.fix\.repairs: \['S\.fix'\] are not claims of the paper"),
    (1, {"corrected_by": "A.lemma"}, r"\(A\.step\)\.corrected_by: must be a list of strings"),
    (1, {"corrected_by": ["A.nope"]}, r"claim A\.step\.corrected_by: unknown claim\(s\) \['A\.nope'\]"),
    (1, {"corrected_by": ["A.step"]}, r"claim A\.step\.corrected_by: a claim cannot be its own correction"),
    (3, {"part_of": ""}, r"\(A\.part\)\.part_of: must be a claim id, got ''"),
    (3, {"part_of": ["A.concl"]}, r"\(A\.part\)\.part_of: must be a claim id"),
    (3, {"part_of": "A.nope"}, r"claim A\.part\.part_of: unknown claim\(s\) \['A\.nope'\]"),
    (3, {"part_of": "A.part"}, r"claim A\.part\.part_of: must name a whole claim"),
    (1, {"property": 5}, r"\(A\.step\)\.property: must be a string, got 5"),
    (1, {"property": "nope"}, r"claim A\.step\.property: unknown property 'nope'"),
    (1, {"colour": "red"}, r"\(A\.step\): unknown field\(s\) \['colour'\]"),
]


@pytest.mark.parametrize("index, changes, message", CLAIM_CASES,
                         ids=[f"{i}-{next(iter(c))}-{c[next(iter(c))]!r}" for i, c, _ in CLAIM_CASES])
def test_one_claim_field_wrong_is_refused_naming_it(tmp_path: Path, index: int, changes: dict[str, Any],
                                                    message: str) -> None:
    with pytest.raises(R.RegistryError, match=message):
        _load(tmp_path, claims=_with(index, **changes))


def test_a_part_of_a_part_is_refused_and_a_part_of_a_whole_accepted(tmp_path: Path) -> None:
    cs = _claims() + [_claim("A.sub", part_of="A.part")]
    with pytest.raises(R.RegistryError, match=r"claim A\.sub\.part_of: must name a whole claim"):
        _load(tmp_path, claims=cs)
    cs[-1]["part_of"] = "A.concl"
    assert _load(tmp_path, claims=cs).claim("A.sub").part_of == "A.concl"


def test_a_correction_by_another_claim_and_a_suite_repair_are_accepted(tmp_path: Path) -> None:
    reg = _load(tmp_path, claims=_with(1, corrected_by=["A.concl", "S.fix"]))
    assert reg.claim("A.step").corrected_by == ("A.concl", "S.fix")
    reg = _load(tmp_path, claims=_with(4, repairs=["A.step", "A.concl"]))
    assert reg.claim("S.fix").repairs == ("A.step", "A.concl")


def test_duplicate_ids_are_refused_naming_the_id(tmp_path: Path) -> None:
    cs = _claims() + [_claim("A.step")]
    with pytest.raises(R.RegistryError, match=r"duplicate claim ids \['A\.step'\]"):
        _load(tmp_path, claims=cs)
    cs[-1]["id"] = "A.step2"   # the near miss: a new id
    assert _load(tmp_path, claims=cs).ids[-1] == "A.step2"


def test_a_dependency_cycle_is_refused_naming_it(tmp_path: Path) -> None:
    with pytest.raises(R.RegistryError, match=r"depends_on forms a cycle: A\.lemma -> A\.concl -> A\.step -> A\.lemma"):
        _load(tmp_path, claims=_with(0, depends_on=["A.concl"]))
    with pytest.raises(R.RegistryError, match=r"depends_on forms a cycle: A\.lemma -> A\.lemma"):
        _load(tmp_path, claims=_with(0, depends_on=["A.lemma"]))
    # a diamond is not a cycle: the conclusion uses the lemma directly and through the step
    reg = _load(tmp_path, claims=_with(2, depends_on=["A.step", "A.lemma"]))
    assert reg.used_by("A.lemma") == ("A.step", "A.concl", "S.fix")


def test_a_reference_cycle_through_repairs_or_corrections_is_not_a_dependency_cycle(tmp_path: Path) -> None:
    reg = _load(tmp_path, claims=_with(0, corrected_by=["A.step"]))
    assert reg.claim("A.lemma").corrected_by == ("A.step",)


# --------------------------------------------------------------------------------------
# the other tables
# --------------------------------------------------------------------------------------

PAPER_CASES = [
    ({"key": None}, r"toy\.toml: paper\.key: must be a non-empty string"),
    ({"title": ""}, r"paper\.title: must be a non-empty string"),
    ({"authors": "A. Author"}, r"paper\.authors: must be a list of strings, got 'A\. Author'"),
    ({"short": None}, r"paper\.short: must be a non-empty string"),
    ({"source": 3}, r"paper\.source: must be a non-empty string, got 3"),
    ({"modules": "gpc_verify.proofs.xi.theorem1"}, r"paper\.modules: must be a list of strings"),
    ({"modules": ["os"]}, r"paper\.modules\[0\]: 'os' is not a decider module"),
    ({"modules": ["gpc_verify.proofs.xi.no_such_module"]}, r"paper\.modules\[0\]: no module named"),
    ({"extends": "no_such_paper"}, r"paper\.extends: must name a bundled paper \(xi[^)]*\), got 'no_such_paper'"),
    ({"extends": ""}, r"paper\.extends: must name a bundled paper"),
    ({"colour": 1}, r"toy\.toml: paper: unknown field\(s\) \['colour'\]"),
]


@pytest.mark.parametrize("changes, message", PAPER_CASES, ids=[next(iter(c)) + str(i) for i, (c, _) in
                                                               enumerate(PAPER_CASES)])
def test_one_paper_field_wrong_is_refused_naming_it(tmp_path: Path, changes: dict[str, Any], message: str) -> None:
    paper = {**PAPER}
    for k, v in changes.items():
        if v is None:
            paper.pop(k)
        else:
            paper[k] = v
    with pytest.raises(R.RegistryError, match=message):
        _load(tmp_path, paper=paper)


def test_paper_near_misses_are_accepted(tmp_path: Path) -> None:
    reg = _load(tmp_path, paper={**PAPER, "source": "doi:1", "modules": ["gpc_verify.proofs.xi.theorem1"]})
    assert (reg.paper.source, reg.paper.modules) == ("doi:1", ("gpc_verify.proofs.xi.theorem1",))
    # extends the bundled paper: its claims, theorems and modules first, then the toy's
    xi = R.registry("xi")
    ext = _load(tmp_path, paper={"extends": "xi", "modules": []})
    assert ext.ids == xi.ids + ("A.lemma", "A.step", "A.concl", "A.part", "S.fix")
    assert ext.theorem_keys == xi.theorem_keys + ("thm", "cor")
    assert ext.paper.key == xi.paper.key and ext.paper.modules == xi.paper.modules
    assert set(ext.properties) == set(xi.properties) | {"prop"}


def test_a_claim_colliding_with_the_extended_paper_is_refused(tmp_path: Path) -> None:
    cs = _with(0, id=R.registry("xi").ids[0])
    cs[1]["depends_on"] = [cs[0]["id"]]
    cs[1]["corrected_by"] = []
    cs[4]["depends_on"] = []
    with pytest.raises(R.RegistryError, match=rf"duplicate claim ids \['{re.escape(cs[0]['id'])}'\]"):
        _load(tmp_path, paper={"extends": "xi", "modules": []}, claims=cs)


def test_theorem_fields(tmp_path: Path) -> None:
    with pytest.raises(R.RegistryError, match=r"theorem\[1\]\.label: must be a non-empty string"):
        _load(tmp_path, theorems=[THEOREMS[0], {"key": "cor"}])
    with pytest.raises(R.RegistryError, match=r"theorem\[0\]\.key: must be a non-empty string"):
        _load(tmp_path, theorems=[{"label": "x"}, THEOREMS[1]])
    with pytest.raises(R.RegistryError, match=r"theorem\[1\]: unknown field\(s\) \['colour'\]"):
        _load(tmp_path, theorems=[THEOREMS[0], {**THEOREMS[1], "colour": 1}])
    with pytest.raises(R.RegistryError, match=r"duplicate theorem keys \['thm'\]"):
        _load(tmp_path, theorems=[THEOREMS[0], {**THEOREMS[1], "key": "thm"}], claims=_with(3, theorem="thm"))
    reg = _load(tmp_path, theorems=[THEOREMS[0], {**THEOREMS[1], "kind": "corollary"}])
    assert reg.theorems[1].kind == "corollary" and reg.theorems[0].kind == "theorem"
    assert reg.labels == {"thm": "Theorem 1", "cor": "Corollary 1"}


def test_property_fields(tmp_path: Path) -> None:
    good = PROPERTIES["prop"]
    with pytest.raises(R.RegistryError, match=r"property\.prop\.attacks: unknown claim\(s\) \['A\.nope'\]"):
        _load(tmp_path, props={"prop": {**good, "attacks": ["A.step", "A.nope"]}})
    with pytest.raises(R.RegistryError, match=r"property\.prop\.attacks: must be a list of strings"):
        _load(tmp_path, props={"prop": {**good, "attacks": "A.step"}})
    with pytest.raises(R.RegistryError, match=r"property\.prop\.falsifiable: must be true or false, got 1"):
        _load(tmp_path, props={"prop": {**good, "falsifiable": 1}})
    with pytest.raises(R.RegistryError, match=r"property\.prop\.location: must be a non-empty string"):
        _load(tmp_path, props={"prop": {k: v for k, v in good.items() if k != "location"}})
    with pytest.raises(R.RegistryError, match=r"property\.prop: unknown field\(s\) \['colour'\]"):
        _load(tmp_path, props={"prop": {**good, "colour": 1}})
    reg = _load(tmp_path, props={"prop": {**good, "falsifiable": False}})
    assert reg.properties["prop"].falsifiable is False


def test_unknown_top_level_tables_are_refused(tmp_path: Path) -> None:
    with pytest.raises(R.RegistryError, match=r"toy\.toml: unknown field\(s\) \['claims'\]"):
        _load(tmp_path, top='claims = "x"\n')
    with pytest.raises(R.RegistryError, match=r"claim: must be an array of tables"):
        _load(tmp_path, top="claim = 3\n", claims=[])
