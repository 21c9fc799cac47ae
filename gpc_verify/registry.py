"""The claim registry: the audited paper, its theorems, claims and falsifiable properties, as data.

Every claim of the paper that the suite checks -- each step of each proof, the assumptions and
lemmas it uses, the conclusions of Theorems 1-2 and Corollaries 1-2, the remarks -- and every
statement the suite adds of its own (repairs, labelled ``origin = "suite"``) is one ``[[claim]]``
table of a paper file (``gpc_verify/papers/<key>.toml``). The ledger, the falsifier's claim list,
the report and the report's JSON schema are derived from the registry; the code that *decides* a
claim (``@decides(id)`` in :mod:`gpc_verify.ledger`) carries no metadata of its own.

A paper file may extend another (``[paper] extends = "xi"``): its claims, theorems, properties
and modules are added to those of the base paper. This is the seam for a second paper of the same
family and for experiments (a test adds a toy claim this way).

The file in use is the bundled ``xi`` paper, or the one named by the environment variable
``GPC_VERIFY_PAPER`` (a path or a bundled key).
"""

from __future__ import annotations

import os
import string
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from .verdict import Kind

ROLES = ("conclusion", "hypothesis", "step", "lemma", "assumption", "remark", "repair", "reproduction")
"""What a claim is in the paper's argument (the report's severity rule reads it)."""

ORIGINS = ("paper", "suite")
"""``paper``: the paper claims it. ``suite``: the suite's own statement, never shown as the paper's."""

DEFAULT_PAPER = "xi"
ENV_VAR = "GPC_VERIFY_PAPER"


class RegistryError(ValueError):
    """A paper file that is not a valid registry; the message names the file and the field."""


@dataclass(frozen=True)
class Theorem:
    """A theorem-level unit of the paper (``model`` collects the shared identities)."""

    key: str
    label: str
    kind: str = "theorem"


@dataclass(frozen=True)
class Paper:
    """Bibliographic record of the audited paper and the modules that decide its claims."""

    key: str
    title: str
    authors: tuple[str, ...]
    short: str
    source: str
    modules: tuple[str, ...]

    @property
    def citation(self) -> str:
        """``Authors: "Title"`` as the report prints it."""
        return f'{self.short}: "{self.title}"'


@dataclass(frozen=True)
class Claim:
    """One claim or proof step.

    Attributes
    ----------
    id : str
        Stable identifier, e.g. ``"T1.eq12"``.
    theorem : str
        Key of the theorem it belongs to (``theorem1`` ...).
    role : str
        One of :data:`ROLES`.
    origin : str
        One of :data:`ORIGINS`.
    kind : Kind
        identity, inequality, implication, limit or assumption.
    location : str
        Where it sits in the paper, e.g. ``"eq. (12)"``.
    text, latex : str
        The statement in plain text and in LaTeX.
    method : str
        How the suite decides it.
    depends_on : tuple of str
        Claims the argument for this one uses (steps, lemmas, assumptions).
    repairs : tuple of str
        For a suite statement: the paper claims it replaces.
    corrected_by : tuple of str
        Claims (of the paper or the suite) that state this claim's evident correction, e.g. a
        remark that says "linearly independent" where the proved statement is "orthogonal"; when
        one of them is proved, a refuted claim is a slip (:mod:`gpc_verify.findings`).
    part_of : str or None
        The claim whose sentence this one is a part (a conjunct) of, e.g. "the weights are
        bounded" of "the weights are bounded by gamma_ik and tend to it"; a flagged part joins
        the finding of the flagged whole instead of making a finding of its own.
    property : str or None
        Name of the falsifier property that attacks this claim.
    """

    id: str
    theorem: str
    role: str
    origin: str
    kind: Kind
    location: str
    text: str
    latex: str
    method: str
    depends_on: tuple[str, ...] = ()
    repairs: tuple[str, ...] = ()
    property: str | None = None
    corrected_by: tuple[str, ...] = ()
    part_of: str | None = None


@dataclass(frozen=True)
class Property:
    """A property attacked by hypothesis and the falsifier (``falsify --list`` shows these)."""

    name: str
    location: str
    text: str
    attacks: tuple[str, ...]
    falsifiable: bool = True

    def describe(self, **values: Any) -> str:
        """The text with its ``${name}`` placeholders filled (missing ones are left as written)."""
        return string.Template(self.text).safe_substitute({k: f"{v:g}" if isinstance(v, float) else v
                                                           for k, v in values.items()})


@dataclass(frozen=True)
class Registry:
    """The paper's claims with their dependency graph."""

    paper: Paper
    theorems: tuple[Theorem, ...]
    claims: tuple[Claim, ...]
    properties: dict[str, Property] = field(default_factory=dict)
    path: str = ""

    @property
    def theorem_keys(self) -> tuple[str, ...]:
        return tuple(t.key for t in self.theorems)

    @property
    def labels(self) -> dict[str, str]:
        """Theorem key -> printed label (``"theorem1" -> "Theorem 1"``)."""
        return {t.key: t.label for t in self.theorems}

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(c.id for c in self.claims)

    def claim(self, claim_id: str) -> Claim:
        """The claim with this id (``KeyError`` naming the id and the paper file otherwise)."""
        for c in self.claims:
            if c.id == claim_id:
                return c
        raise KeyError(f"no claim {claim_id!r} in {self.path or self.paper.key}")

    def used_by(self, claim_id: str) -> tuple[str, ...]:
        """Claims whose argument uses ``claim_id`` directly."""
        return tuple(c.id for c in self.claims if claim_id in c.depends_on)

    def serves(self, claim_id: str) -> tuple[str, ...]:
        """The conclusions whose argument uses ``claim_id``, directly or through other steps."""
        seen: set[str] = set()
        stack = [claim_id]
        while stack:
            cur = stack.pop()
            for user in self.used_by(cur):
                if user not in seen:
                    seen.add(user)
                    stack.append(user)
        return tuple(c.id for c in self.claims if c.id in seen and c.role == "conclusion")

    def property_of(self, name: str) -> Property:
        if name not in self.properties:
            raise KeyError(f"no property {name!r} in {self.path or self.paper.key}; "
                           f"known: {', '.join(self.properties)}")
        return self.properties[name]


# --------------------------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------------------------


def bundled_paper_path(key: str) -> Path:
    """Path of a bundled paper file ``gpc_verify/papers/<key>.toml``."""
    return Path(str(resources.files("gpc_verify") / "papers" / f"{key}.toml"))


def _resolve(name: str) -> Path:
    p = Path(name)
    if p.suffix == ".toml" or os.sep in name:
        return p.expanduser().resolve()
    return bundled_paper_path(name)


def _str(where: str, d: dict[str, Any], key: str, default: str | None = None) -> str:
    v = d.get(key, default)
    if not isinstance(v, str) or (default is None and not v):
        raise RegistryError(f"{where}.{key}: must be a non-empty string, got {v!r}")
    return v


def _strs(where: str, d: dict[str, Any], key: str) -> tuple[str, ...]:
    v = d.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise RegistryError(f"{where}.{key}: must be a list of strings, got {v!r}")
    return tuple(v)


def _parse_claim(where: str, d: dict[str, Any]) -> Claim:
    known = {"id", "theorem", "role", "origin", "kind", "location", "text", "latex", "method",
             "depends_on", "repairs", "property", "corrected_by", "part_of"}
    extra = sorted(set(d) - known)
    if extra:
        raise RegistryError(f"{where}: unknown field(s) {extra}; known: {sorted(known)}")
    role = _str(where, d, "role")
    if role not in ROLES:
        raise RegistryError(f"{where}.role: must be one of {list(ROLES)}, got {role!r}")
    origin = _str(where, d, "origin", "paper")
    if origin not in ORIGINS:
        raise RegistryError(f"{where}.origin: must be one of {list(ORIGINS)}, got {origin!r}")
    kind = _str(where, d, "kind")
    try:
        k = Kind(kind)
    except ValueError:
        raise RegistryError(f"{where}.kind: must be one of {[x.value for x in Kind]}, got {kind!r}") from None
    prop = d.get("property")
    if prop is not None and not isinstance(prop, str):
        raise RegistryError(f"{where}.property: must be a string, got {prop!r}")
    part_of = d.get("part_of")
    if part_of is not None and (not isinstance(part_of, str) or not part_of):
        raise RegistryError(f"{where}.part_of: must be a claim id, got {part_of!r}")
    return Claim(id=_str(where, d, "id"), theorem=_str(where, d, "theorem"), role=role, origin=origin,
                 kind=k, location=_str(where, d, "location"), text=_str(where, d, "text"),
                 latex=_str(where, d, "latex", ""), method=_str(where, d, "method"),
                 depends_on=_strs(where, d, "depends_on"), repairs=_strs(where, d, "repairs"), property=prop,
                 corrected_by=_strs(where, d, "corrected_by"), part_of=part_of)


def _read(path: Path) -> dict[str, Any]:
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise RegistryError(f"{path}: no such paper file") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise RegistryError(f"{path}: not a valid TOML paper file: {exc}") from None


def load_registry(name: str | Path, _seen: tuple[Path, ...] = ()) -> Registry:
    """Read and validate a paper file (a path or a bundled key), following ``extends``."""
    path = _resolve(str(name))
    if path in _seen:
        raise RegistryError(f"{path}: paper.extends forms a cycle")
    doc = _read(path)
    p = doc.get("paper")
    if not isinstance(p, dict):
        raise RegistryError(f"{path}: missing [paper] table")
    base = load_registry(p["extends"], (*_seen, path)) if "extends" in p else None
    where = f"{path.name}: paper"
    if base is None:
        paper = Paper(key=_str(where, p, "key"), title=_str(where, p, "title"),
                      authors=_strs(where, p, "authors"), short=_str(where, p, "short"),
                      source=_str(where, p, "source", ""), modules=_strs(where, p, "modules"))
        theorems: list[Theorem] = []
        claims: list[Claim] = []
        props: dict[str, Property] = {}
    else:
        paper = Paper(key=base.paper.key, title=base.paper.title, authors=base.paper.authors,
                      short=base.paper.short, source=base.paper.source,
                      modules=base.paper.modules + _strs(where, p, "modules"))
        theorems, claims, props = list(base.theorems), list(base.claims), dict(base.properties)
    for i, t in enumerate(doc.get("theorem", [])):
        w = f"{path.name}: theorem[{i}]"
        theorems.append(Theorem(_str(w, t, "key"), _str(w, t, "label"), _str(w, t, "kind", "theorem")))
    for name_, pd in doc.get("property", {}).items():
        w = f"{path.name}: property.{name_}"
        props[name_] = Property(name_, _str(w, pd, "location"), _str(w, pd, "text"), _strs(w, pd, "attacks"),
                                bool(pd.get("falsifiable", True)))
    for i, c in enumerate(doc.get("claim", [])):
        claims.append(_parse_claim(f"{path.name}: claim[{i}] ({c.get('id', '?')})", c))
    reg = Registry(paper, tuple(theorems), tuple(claims), props, str(path))
    validate(reg)
    return reg


def validate(reg: Registry) -> None:
    """Cross-field checks: unique ids, known theorems and references, an acyclic argument."""
    keys = reg.theorem_keys
    if len(set(keys)) != len(keys):
        raise RegistryError(f"{reg.path}: duplicate theorem keys in {list(keys)}")
    ids = reg.ids
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise RegistryError(f"{reg.path}: duplicate claim ids {dup}")
    known = set(ids)
    for c in reg.claims:
        w = f"{reg.path}: claim {c.id}"
        if c.theorem not in keys:
            raise RegistryError(f"{w}.theorem: must be one of {list(keys)}, got {c.theorem!r}")
        for ref_field, refs in (("depends_on", c.depends_on), ("repairs", c.repairs),
                                ("corrected_by", c.corrected_by), ("part_of", (c.part_of,) if c.part_of else ())):
            bad = [r for r in refs if r not in known]
            if bad:
                raise RegistryError(f"{w}.{ref_field}: unknown claim(s) {bad}")
        if c.repairs and c.origin != "suite":
            raise RegistryError(f"{w}.repairs: only a suite statement (origin = \"suite\") repairs a claim")
        if c.id in c.corrected_by:
            raise RegistryError(f"{w}.corrected_by: a claim cannot be its own correction")
        if c.part_of == c.id or (c.part_of and reg.claim(c.part_of).part_of):
            raise RegistryError(f"{w}.part_of: must name a whole claim (not itself, not another part)")
        if c.property is not None and c.property not in reg.properties:
            raise RegistryError(f"{w}.property: unknown property {c.property!r}")
    for p in reg.properties.values():
        bad = [a for a in p.attacks if a not in known]
        if bad:
            raise RegistryError(f"{reg.path}: property.{p.name}.attacks: unknown claim(s) {bad}")
    _check_acyclic(reg)


def _check_acyclic(reg: Registry) -> None:
    deps = {c.id: c.depends_on for c in reg.claims}
    state: dict[str, int] = {}

    def visit(node: str, trail: tuple[str, ...]) -> None:
        if state.get(node) == 2:
            return
        if state.get(node) == 1:
            cycle = " -> ".join((*trail[trail.index(node):], node))
            raise RegistryError(f"{reg.path}: depends_on forms a cycle: {cycle}")
        state[node] = 1
        for d in deps[node]:
            visit(d, (*trail, node))
        state[node] = 2

    for cid in deps:
        visit(cid, ())


@lru_cache(maxsize=8)
def _cached(name: str) -> Registry:
    return load_registry(name)


def registry(name: str | None = None) -> Registry:
    """The registry in use: ``name`` (path or bundled key), else ``$GPC_VERIFY_PAPER``, else ``xi``."""
    return _cached(name or os.environ.get(ENV_VAR) or DEFAULT_PAPER)


def schema_enums(reg: Registry | None = None) -> dict[str, list[str]]:
    """The enumerations the report's JSON schema takes from the registry."""
    reg = reg or registry()
    return {"theorem": list(reg.theorem_keys), "kind": [k.value for k in Kind], "role": list(ROLES),
            "origin": list(ORIGINS)}


def claims_of(theorem: str, reg: Registry | None = None) -> Iterable[Claim]:
    """The claims of one theorem, in ledger order."""
    return (c for c in (reg or registry()).claims if c.theorem == theorem)
