"""The claim registry: the audited paper, its theorems, claims and falsifiable properties, as data.

Every claim of the paper that the suite checks -- each step of each proof, the assumptions and
lemmas it uses, the conclusions of Theorems 1-2 and Corollaries 1-2, the remarks -- and every
statement the suite adds of its own (repairs, labelled ``origin = "suite"``) is one ``[[claim]]``
table of a paper file (``proofs/<key>/claims.toml``). The ledger, the falsifier's claim list,
the report and the report's JSON schema are derived from the registry; the code that *decides* a
claim (``@decides(id)`` in :mod:`gpc_verify.claims.ledger`) carries no metadata of its own.

A paper file may extend another (``[paper] extends = "xi"``): its claims, theorems, properties
and modules are added to those of the base paper. This is the seam for a second paper of the same
family and for experiments (a test adds a toy claim this way).

The file in use is the bundled ``xi`` paper, or the one named by the environment variable
``GPC_VERIFY_PAPER`` (a path or a bundled key).
"""

from __future__ import annotations

import os
import re
import string
import tomllib
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import StrEnum
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from gpc_verify.core.errors import GpcError
from gpc_verify.core.verdict import Kind


class Role(StrEnum):
    """What a claim is in the paper's argument (the report's severity rule reads it). A member equals
    its value, so claims and JSON output hold the plain names of the paper file."""

    CONCLUSION = "conclusion"
    HYPOTHESIS = "hypothesis"
    STEP = "step"
    LEMMA = "lemma"
    ASSUMPTION = "assumption"
    REMARK = "remark"
    REPAIR = "repair"
    REPRODUCTION = "reproduction"


class Origin(StrEnum):
    """Who states a claim: ``paper``, the paper claims it; ``suite``, the suite's own statement (a
    repair), never shown as the paper's."""

    PAPER = "paper"
    SUITE = "suite"


ROLES = tuple(r.value for r in Role)
"""The accepted ``role`` names of a ``[[claim]]``, in :class:`Role`'s order."""

ORIGINS = tuple(o.value for o in Origin)
"""The accepted ``origin`` names of a ``[[claim]]``."""

DEFAULT_PAPER = "xi"
ENV_VAR = "GPC_VERIFY_PAPER"


class RegistryError(GpcError, ValueError):
    """A paper file that is not a valid registry; the message names the file and the field.
    The command line reports it as bad input (exit 2)."""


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
        one of them is proved, a refuted claim is a slip (:mod:`gpc_verify.report.findings`).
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
        return tuple(c.id for c in self.claims if c.id in seen and c.role == Role.CONCLUSION)

    def property_of(self, name: str) -> Property:
        if name not in self.properties:
            raise KeyError(f"no property {name!r} in {self.path or self.paper.key}; "
                           f"known: {', '.join(self.properties)}")
        return self.properties[name]


# --------------------------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------------------------


MAX_PAPER_BYTES = 2_000_000
"""Largest paper file read (the bundled one has about 70 kB)."""
MAX_EXTENDS = 8
"""Longest ``extends`` chain followed."""
MAX_CLAIMS = 20_000
"""Most claims a paper (with what it extends) may have."""
PLUGIN_GROUP = "gpc_verify.papers"
"""Entry-point group of installed plugins whose modules may decide claims."""
SUITE_PACKAGE = "gpc_verify.proofs"
"""The suite's own decider package: its modules may always be named in ``[paper] modules``."""

_TOP_KEYS = ("paper", "theorem", "claim", "property")
_PAPER_KEYS = ("key", "title", "authors", "short", "source", "modules", "extends")
_THEOREM_KEYS = ("key", "label", "kind")
_PROPERTY_KEYS = ("location", "text", "attacks", "falsifiable")
_KEY_RE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]{0,63}")
_MODULE_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def bundled_paper_path(key: str) -> Path:
    """Path of a bundled paper's claims file ``proofs/<key>/claims.toml`` (package ``gpc_verify.proofs.<key>``)."""
    return Path(str(resources.files(SUITE_PACKAGE) / key / "claims.toml"))


def bundled_papers() -> list[str]:
    """Keys of the bundled papers: the folders of ``gpc_verify.proofs`` holding a ``claims.toml``."""
    return sorted(p.name for p in resources.files(SUITE_PACKAGE).iterdir()
                  if p.is_dir() and p.joinpath("claims.toml").is_file())


def _resolve(name: str) -> Path:
    p = Path(name)
    if p.suffix == ".toml" or os.sep in name:
        return p.expanduser().resolve()
    if not _KEY_RE.fullmatch(name):
        raise RegistryError(f"{ENV_VAR}: {name!r} is neither a bundled paper key ({', '.join(bundled_papers())}) "
                            "nor a path of a .toml file")
    return bundled_paper_path(name)


def _str(where: str, d: dict[str, Any], key: str, default: str | None = None) -> str:
    v = d.get(key, default)
    if not isinstance(v, str) or (default is None and not v):
        raise RegistryError(f"{where}.{key}: must be a non-empty string, got {_short(v)}")
    return v


def _strs(where: str, d: dict[str, Any], key: str) -> tuple[str, ...]:
    v = d.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise RegistryError(f"{where}.{key}: must be a list of strings, got {_short(v)}")
    return tuple(v)


def _short(v: Any) -> str:
    """``repr`` of a value for a message, cut to 80 characters."""
    r = repr(v) if not isinstance(v, (list, dict)) or len(v) < 20 else f"a {type(v).__name__} of {len(v)} entries"
    return r if len(r) <= 80 else r[:77] + "..."


def _known_keys(where: str, d: dict[str, Any], known: tuple[str, ...]) -> None:
    extra = sorted(str(k) for k in d if k not in known)
    if extra:
        raise RegistryError(f"{where}: unknown field(s) {[e[:40] for e in extra[:5]]}; known: {list(known)}")


def _tables(where: str, v: Any) -> list[dict[str, Any]]:
    if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
        raise RegistryError(f"{where}: must be an array of tables ([[{where.rsplit(' ', 1)[-1]}]])")
    return v


def _parse_claim(where: str, d: dict[str, Any]) -> Claim:
    known = ("id", "theorem", "role", "origin", "kind", "location", "text", "latex", "method",
             "depends_on", "repairs", "property", "corrected_by", "part_of")
    _known_keys(where, d, known)
    role = _str(where, d, "role")
    if role not in ROLES:
        raise RegistryError(f"{where}.role: must be one of {list(ROLES)}, got {_short(role)}")
    origin = _str(where, d, "origin", Origin.PAPER.value)
    if origin not in ORIGINS:
        raise RegistryError(f"{where}.origin: must be one of {list(ORIGINS)}, got {_short(origin)}")
    kind = _str(where, d, "kind")
    try:
        k = Kind(kind)
    except ValueError:
        raise RegistryError(f"{where}.kind: must be one of {[x.value for x in Kind]}, got {_short(kind)}") from None
    prop = d.get("property")
    if prop is not None and not isinstance(prop, str):
        raise RegistryError(f"{where}.property: must be a string, got {_short(prop)}")
    part_of = d.get("part_of")
    if part_of is not None and (not isinstance(part_of, str) or not part_of):
        raise RegistryError(f"{where}.part_of: must be a claim id, got {_short(part_of)}")
    return Claim(id=_str(where, d, "id"), theorem=_str(where, d, "theorem"), role=role, origin=origin,
                 kind=k, location=_str(where, d, "location"), text=_str(where, d, "text"),
                 latex=_str(where, d, "latex", ""), method=_str(where, d, "method"),
                 depends_on=_strs(where, d, "depends_on"), repairs=_strs(where, d, "repairs"), property=prop,
                 corrected_by=_strs(where, d, "corrected_by"), part_of=part_of)


def _read(path: Path) -> dict[str, Any]:
    """The TOML document of a paper file: a regular file of at most :data:`MAX_PAPER_BYTES`."""
    from gpc_verify.core.errors import SpecError
    from gpc_verify.core.safe_io import read_text

    try:
        text = read_text(path, "paper", MAX_PAPER_BYTES, "paper file (TOML)")
    except SpecError as exc:
        raise RegistryError(f"{exc.field}: {exc.problem}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RegistryError(f"{path}: not a valid TOML paper file: {exc}") from None
    except RecursionError:
        raise RegistryError(f"{path}: not a valid TOML paper file: nested too deeply") from None


def plugin_modules() -> dict[str, str]:
    """Modules of installed plugins (entry points of group :data:`PLUGIN_GROUP`): module -> distribution.

    Only the installed metadata is read; nothing is imported. A distribution found in the current
    directory (which ``python -m`` puts on ``sys.path``) is not an installed plugin and is ignored.
    """
    from importlib.metadata import entry_points

    untrusted = _untrusted_path_entries()
    out: dict[str, str] = {}
    for ep in entry_points(group=PLUGIN_GROUP):
        dist = ep.dist
        if dist is not None:
            try:
                where = str(Path(str(dist.locate_file(""))).resolve())
            except (OSError, RuntimeError):
                continue
            if where in untrusted:
                continue
        out[ep.module] = dist.name if dist is not None else ep.name
    return out


def _untrusted_path_entries() -> set[str]:
    """``sys.path`` entries that are the working directory (``''`` under ``python -m`` and ``-c``)."""
    cwd = os.getcwd()
    return {str(Path(cwd).resolve())}


def allowed_module(name: str, plugins: dict[str, str] | None = None) -> bool:
    """Whether ``name`` may decide claims: a module of :data:`SUITE_PACKAGE`, or an installed
    plugin's module (or one of its submodules)."""
    if not _MODULE_RE.fullmatch(name):
        return False
    if name.startswith(SUITE_PACKAGE + "."):
        return True
    plugins = plugin_modules() if plugins is None else plugins
    return any(name == m or name.startswith(m + ".") for m in plugins)


def check_modules(where: str, modules: tuple[str, ...]) -> None:
    """Refuse a decider module that is neither the suite's nor an installed plugin's, before any
    import; then check, without running it, that each allowed module exists.

    Raises
    ------
    RegistryError
        Names the entry ``paper.modules[i]``.
    """
    import importlib.util

    plugins: dict[str, str] | None = None
    for i, m in enumerate(modules):
        if not m.startswith(SUITE_PACKAGE + ".") and plugins is None:
            plugins = plugin_modules()
        if not allowed_module(m, plugins or {}):
            allowed = f"{SUITE_PACKAGE}.*" + "".join(f", {p}" for p in sorted(plugins or {}))
            raise RegistryError(f"{where}.modules[{i}]: {_short(m)} is not a decider module of the suite or of an "
                                f"installed plugin (entry-point group {PLUGIN_GROUP!r}); allowed: {allowed}. "
                                "Nothing was imported")
    with trusted_sys_path():
        for i, m in enumerate(modules):
            try:
                found = importlib.util.find_spec(m) is not None
            except (ImportError, ValueError):
                found = False
            if not found:
                raise RegistryError(f"{where}.modules[{i}]: no module named {m!r}")


class trusted_sys_path:
    """Context manager: ``sys.path`` without the working directory while decider modules are
    located and imported (the suite's own package is already imported, so its modules resolve
    through the package; a file in the working directory cannot shadow a plugin)."""

    def __enter__(self) -> None:
        import sys

        self._saved = list(sys.path)
        bad = _untrusted_path_entries()
        sys.path[:] = [p for p in sys.path if p and str(Path(p).resolve()) not in bad]

    def __exit__(self, *exc: object) -> None:
        import sys

        sys.path[:] = self._saved


def load_registry(name: str | Path) -> Registry:
    """Read and validate a paper file (a path or a bundled key), following ``extends``.

    ``extends`` names a bundled paper (``"xi"``); a path, a cycle or a chain longer than
    :data:`MAX_EXTENDS` is refused. Decider modules are checked (:func:`check_modules`) before
    anything is imported.

    Raises
    ------
    RegistryError
        The message names the file and the field.
    """
    path = _resolve(str(name))
    chain: list[tuple[Path, dict[str, Any]]] = []
    seen: set[Path] = set()
    while True:
        if path in seen:
            raise RegistryError(f"{path}: paper.extends forms a cycle: "
                                + " -> ".join(p.name for p, _ in chain) + f" -> {path.name}")
        if len(chain) >= MAX_EXTENDS:
            raise RegistryError(f"{chain[0][0]}: paper.extends: a chain longer than {MAX_EXTENDS} papers")
        seen.add(path)
        doc = _read(path)
        _known_keys(f"{path.name}", doc, _TOP_KEYS)
        p = doc.get("paper")
        if not isinstance(p, dict):
            raise RegistryError(f"{path}: missing [paper] table")
        _known_keys(f"{path.name}: paper", p, _PAPER_KEYS)
        chain.append((path, doc))
        if "extends" not in p:
            break
        ext = p["extends"]
        if not isinstance(ext, str) or not _KEY_RE.fullmatch(ext) or not bundled_paper_path(ext).is_file():
            raise RegistryError(f"{path.name}: paper.extends: must name a bundled paper "
                                f"({', '.join(bundled_papers())}), got {_short(ext)}; paths are not followed")
        path = bundled_paper_path(ext)
    reg: Registry | None = None
    for path, doc in reversed(chain):
        reg = _build(path, doc, reg)
    assert reg is not None
    return reg


def _build(path: Path, doc: dict[str, Any], base: Registry | None) -> Registry:
    p = doc["paper"]
    where = f"{path.name}: paper"
    own_modules = _strs(where, p, "modules")
    if base is None:
        paper = Paper(key=_str(where, p, "key"), title=_str(where, p, "title"),
                      authors=_strs(where, p, "authors"), short=_str(where, p, "short"),
                      source=_str(where, p, "source", ""), modules=own_modules)
        theorems: list[Theorem] = []
        claims: list[Claim] = []
        props: dict[str, Property] = {}
    else:
        paper = Paper(key=base.paper.key, title=base.paper.title, authors=base.paper.authors,
                      short=base.paper.short, source=base.paper.source,
                      modules=base.paper.modules + own_modules)
        theorems, claims, props = list(base.theorems), list(base.claims), dict(base.properties)
    check_modules(where, own_modules)
    for i, t in enumerate(_tables(f"{path.name}: theorem", doc.get("theorem", []))):
        w = f"{path.name}: theorem[{i}]"
        _known_keys(w, t, _THEOREM_KEYS)
        theorems.append(Theorem(_str(w, t, "key"), _str(w, t, "label"), _str(w, t, "kind", "theorem")))
    prop_tables = doc.get("property", {})
    if not isinstance(prop_tables, dict):
        raise RegistryError(f"{path.name}: property: must be a table of [property.NAME] tables")
    for name_, pd in prop_tables.items():
        w = f"{path.name}: property.{name_[:40]}"
        if not isinstance(pd, dict):
            raise RegistryError(f"{w}: must be a table")
        _known_keys(w, pd, _PROPERTY_KEYS)
        fals = pd.get("falsifiable", True)
        if not isinstance(fals, bool):
            raise RegistryError(f"{w}.falsifiable: must be true or false, got {_short(fals)}")
        props[name_] = Property(name_, _str(w, pd, "location"), _str(w, pd, "text"), _strs(w, pd, "attacks"), fals)
    claim_tables = _tables(f"{path.name}: claim", doc.get("claim", []))
    if len(claims) + len(claim_tables) > MAX_CLAIMS:
        raise RegistryError(f"{path.name}: claim: {len(claims) + len(claim_tables)} claims, more than the limit "
                            f"of {MAX_CLAIMS}")
    for i, c in enumerate(claim_tables):
        cid = c.get("id", "?")
        claims.append(_parse_claim(f"{path.name}: claim[{i}] ({_short(cid) if not isinstance(cid, str) else cid[:60]})",
                                   c))
    reg = Registry(paper, tuple(theorems), tuple(claims), props, str(path))
    validate(reg)
    return reg


def validate(reg: Registry) -> None:
    """Cross-field checks: unique ids, known theorems and references, an acyclic argument (linear time).

    A suite repair (``role = "repair"``) must be the suite's statement and name in ``repairs`` the
    paper's claims it repairs; only a suite statement may repair, and only claims of the paper.
    """
    keys = reg.theorem_keys
    dup_keys = sorted(k for k, n in Counter(keys).items() if n > 1)
    if dup_keys:
        raise RegistryError(f"{reg.path}: duplicate theorem keys {dup_keys[:10]}")
    ids = reg.ids
    dup = sorted(i for i, n in Counter(ids).items() if n > 1)
    if dup:
        raise RegistryError(f"{reg.path}: duplicate claim ids {dup[:10]}" + (f" and {len(dup) - 10} more"
                                                                            if len(dup) > 10 else ""))
    known = set(ids)
    by_id = {c.id: c for c in reg.claims}
    key_set = set(keys)
    for c in reg.claims:
        w = f"{reg.path}: claim {c.id}"
        if c.theorem not in key_set:
            raise RegistryError(f"{w}.theorem: must be one of {list(keys)[:20]}, got {_short(c.theorem)}")
        for ref_field, refs in (("depends_on", c.depends_on), ("repairs", c.repairs),
                                ("corrected_by", c.corrected_by), ("part_of", (c.part_of,) if c.part_of else ())):
            bad = [r for r in refs if r not in known]
            if bad:
                raise RegistryError(f"{w}.{ref_field}: unknown claim(s) {bad[:10]}")
        if c.repairs and c.origin != Origin.SUITE:
            raise RegistryError(f"{w}.repairs: only a suite statement (origin = \"suite\") repairs a claim")
        if c.role == "repair" and not c.repairs:
            raise RegistryError(f"{w}.repairs: a repair must name the claim(s) of the paper it repairs")
        not_paper = [r for r in c.repairs if r in known and by_id[r].origin != "paper"]
        if not_paper:
            raise RegistryError(f"{w}.repairs: {not_paper[:10]} are not claims of the paper (origin = \"paper\")")
        if c.id in c.corrected_by:
            raise RegistryError(f"{w}.corrected_by: a claim cannot be its own correction")
        if c.part_of == c.id or (c.part_of and reg.claim(c.part_of).part_of):
            raise RegistryError(f"{w}.part_of: must name a whole claim (not itself, not another part)")
        if c.property is not None and c.property not in reg.properties:
            raise RegistryError(f"{w}.property: unknown property {_short(c.property)}")
    for p in reg.properties.values():
        bad = [a for a in p.attacks if a not in known]
        if bad:
            raise RegistryError(f"{reg.path}: property.{p.name}.attacks: unknown claim(s) {bad[:10]}")
    _check_acyclic(reg)


def _check_acyclic(reg: Registry) -> None:
    """Depth-first search with an explicit stack (a 100,000-step chain does not recurse)."""
    deps = {c.id: c.depends_on for c in reg.claims}
    state: dict[str, int] = {}
    for root in deps:
        if state.get(root) == 2:
            continue
        state[root] = 1
        path = [root]
        stack = [iter(deps[root])]
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
                continue
            st = state.get(nxt)
            if st == 2:
                continue
            if st == 1:
                trail = path[path.index(nxt):]
                shown = trail if len(trail) <= 12 else [*trail[:6], "...", *trail[-5:]]
                raise RegistryError(f"{reg.path}: depends_on forms a cycle: {' -> '.join((*shown, nxt))}")
            state[nxt] = 1
            path.append(nxt)
            stack.append(iter(deps[nxt]))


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
