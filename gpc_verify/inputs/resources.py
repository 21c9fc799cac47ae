"""The one locator of the files shipped inside the package (bundled examples, stored counterexamples).

A bundled file is named by a *locator* ``KIND:NAME`` -- ``example:example1`` or
``counterexample:consensus_resets`` -- that works from any directory on an installed package, so
the commands the report prints (``gpc-verify simulate counterexample:consensus_resets``) run
anywhere. Every module that needs a bundled file goes through :func:`bundled_path` or
:func:`bundled_files`; the CLI resolves a spec argument with :func:`resolve_spec_argument`.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from gpc_verify.core.errors import SpecError

KINDS = {"example": "examples", "counterexample": "counterexamples"}
"""Locator prefix -> package data folder (the Section V examples; spec files found by searches)."""


def package_dir() -> Path:
    """The installed ``gpc_verify`` package folder."""
    return Path(str(resources.files("gpc_verify")))


def bundled_files(kind: str) -> list[Path]:
    """Every ``*.toml`` of one kind (``"example"`` or ``"counterexample"``), sorted by name."""
    if kind not in KINDS:
        raise ValueError(f"unknown kind of bundled file {kind!r}; known: {', '.join(KINDS)}")
    root = package_dir() / KINDS[kind]
    return sorted(p for p in root.iterdir() if p.name.endswith(".toml"))


def bundled_path(kind: str, name: str) -> Path:
    """Path of the bundled file ``KIND:NAME`` (``name`` with or without ``.toml``).

    Raises
    ------
    SpecError
        No such bundled file (the message lists the known names).
    """
    stem = name.removesuffix(".toml")
    files = {p.stem: p for p in bundled_files(kind)}
    if stem not in files:
        raise SpecError("spec", f"no bundled {kind} named {stem!r}; known: {', '.join(sorted(files))}")
    return files[stem]


def locator(path: str | Path) -> str | None:
    """The ``KIND:NAME`` locator of a bundled file, or ``None`` for any other path."""
    p = Path(path).resolve()
    for kind, folder in KINDS.items():
        if p.parent == (package_dir() / folder).resolve() and p.suffix == ".toml":
            return f"{kind}:{p.stem}"
    return None


def is_locator(arg: str) -> bool:
    """``True`` when ``arg`` has the form ``KIND:NAME`` of a known kind (not a path)."""
    kind, sep, name = arg.partition(":")
    return bool(sep) and kind in KINDS and bool(name) and "/" not in name


def resolve_spec_argument(arg: str | Path) -> Path:
    """A spec argument of the CLI as a path: ``KIND:NAME`` locators are looked up in the package,
    anything else is taken as a file path."""
    text = str(arg)
    if is_locator(text):
        kind, _, name = text.partition(":")
        return bundled_path(kind, name)
    return Path(text)
