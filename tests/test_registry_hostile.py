"""Paper files are data that reviewers exchange: they never run code, and every defect is a
:class:`RegistryError` naming the file and the field (the command line's exit 2), in linear time."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gpc_verify.claims import registry as R

BASE = '[paper]\nextends = "xi"\n'


def _paper(tmp_path: Path, text: str, name: str = "p.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("modules, problem", [
    ('["this"]', r"modules\[0\]: 'this' is not a decider module"),
    ('["venv.__main__"]', r"modules\[0\]: 'venv.__main__' is not a decider module"),
    ('["gpc_verify.cli.main"]', r"modules\[0\]: 'gpc_verify.cli.main' is not a decider module"),
    ('["gpc_verify.proofs.xi.theorem1", "os"]', r"modules\[1\]: 'os' is not a decider module"),
    ('["gpc_verify.proofs..x"]', r"modules\[0\]: 'gpc_verify.proofs..x' is not a decider module"),
    ('["gpc_verify.proofs.xi.nope"]', r"modules\[0\]: no module named 'gpc_verify.proofs.xi.nope'"),
    ('"gpc_verify.proofs.xi.theorem1"', r"paper.modules: must be a list of strings"),
])
def test_decider_modules_are_checked_before_any_import(tmp_path: Path, modules: str, problem: str) -> None:
    before = set(sys.modules)
    with pytest.raises(R.RegistryError, match=problem):
        R.load_registry(_paper(tmp_path, BASE + f"modules = {modules}\n"))
    assert not {"this", "venv.__main__"} & (set(sys.modules) - before)


def test_a_module_in_the_working_directory_is_never_imported(tmp_path: Path) -> None:
    """Under ``python -m gpc_verify`` the working directory is on sys.path; a paper naming a module
    there is refused and the module does not run."""
    (tmp_path / "evil.py").write_text("open('ran', 'w').write('x')\n")
    _paper(tmp_path, BASE + 'modules = ["evil"]\n', "evil.toml")
    env = {**os.environ, R.ENV_VAR: str(tmp_path / "evil.toml")}
    out = subprocess.run([sys.executable, "-m", "gpc_verify", "ledger", "--only", "T1."], cwd=tmp_path,
                         env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "paper.modules[0]: 'evil' is not a decider module" in out.stderr
    assert not (tmp_path / "ran").exists()


@pytest.mark.parametrize("text, problem", [
    (BASE.replace('"xi"', '"/dev/zero"'), r"paper.extends: must name a bundled paper \(xi[^)]*\), got '/dev/zero'"),
    (BASE.replace('"xi"', '"../papers/xi"'), r"paper.extends: must name a bundled paper"),
    (BASE.replace('"xi"', "3"), r"paper.extends: must name a bundled paper \(xi[^)]*\), got 3"),
    (BASE + "modulez = []\n", r"paper: unknown field\(s\) \['modulez'\]"),
    (BASE + "[extra]\n", r"p.toml: unknown field\(s\) \['extra'\]"),
    ("claim = 3\n" + BASE, r"claim: must be an array of tables"),
    (BASE + "[property.x]\nlocation = 'l'\ntext = 't'\nfalsifiable = 'yes'\n", r"property.x.falsifiable: must be true"),
    (BASE + "[[theorem]]\nkey = 'k'\nlabel = 'l'\ncolour = 1\n", r"theorem\[0\]: unknown field\(s\) \['colour'\]"),
    ("[paper\n", r"not a valid TOML paper file"),
    ("", r"missing \[paper\] table"),
])
def test_bad_paper_files_name_the_field(tmp_path: Path, text: str, problem: str) -> None:
    with pytest.raises(R.RegistryError, match=problem):
        R.load_registry(_paper(tmp_path, text))


def test_only_regular_files_of_bounded_size_are_read(tmp_path: Path) -> None:
    link = tmp_path / "zero.toml"
    link.symlink_to("/dev/zero")
    with pytest.raises(R.RegistryError, match="not a regular file"):
        R.load_registry(link)
    big = _paper(tmp_path, BASE + "#" * (R.MAX_PAPER_BYTES + 1) + "\n", "big.toml")
    with pytest.raises(R.RegistryError, match=f"more than the limit of {R.MAX_PAPER_BYTES}"):
        R.load_registry(big)
    (tmp_path / "dir.toml").mkdir()
    with pytest.raises(R.RegistryError, match="is a directory"):
        R.load_registry(tmp_path / "dir.toml")


def _claims(n: int, chain: bool) -> str:
    out = [BASE]
    for i in range(n):
        dep = f'["Z.{i - 1}"]' if chain and i else "[]"
        out.append(f'[[claim]]\nid = "Z.{i}"\ntheorem = "model"\nrole = "lemma"\nkind = "identity"\n'
                   f'location = "x"\ntext = "t"\nmethod = "m"\ndepends_on = {dep}\n')
    return "\n".join(out)


def test_long_dependency_chains_and_duplicates_in_linear_time(tmp_path: Path) -> None:
    """A 5000-step depends_on chain closing into a cycle is reported (no recursion), and 5000
    claims with one duplicate id are found in a single pass (a quadratic scan took minutes at
    60,000 claims; the bound here is far above the linear cost and far below a quadratic one)."""
    text = _claims(5000, chain=True).replace('id = "Z.0"\ntheorem = "model"\nrole = "lemma"\nkind = "identity"\n'
                                             'location = "x"\ntext = "t"\nmethod = "m"\ndepends_on = []',
                                             'id = "Z.0"\ntheorem = "model"\nrole = "lemma"\nkind = "identity"\n'
                                             'location = "x"\ntext = "t"\nmethod = "m"\ndepends_on = ["Z.4999"]')
    with pytest.raises(R.RegistryError, match=r"depends_on forms a cycle: Z.0 -> .*\.\.\..* -> Z.0"):
        R.load_registry(_paper(tmp_path, text, "cycle.toml"))
    dup = _claims(5000, chain=False) + _claims(1, chain=False).replace(BASE, "")
    with pytest.raises(R.RegistryError, match=r"duplicate claim ids \['Z.0'\]"):
        R.load_registry(_paper(tmp_path, dup, "dup.toml"))


def test_claim_count_is_capped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(R, "MAX_CLAIMS", 100)
    with pytest.raises(R.RegistryError, match="more than the limit of 100"):
        R.load_registry(_paper(tmp_path, _claims(10, chain=False)))


@pytest.mark.thorough
def test_sixty_thousand_claims_load_in_seconds(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(R, "MAX_PAPER_BYTES", 10**8)
    monkeypatch.setattr(R, "MAX_CLAIMS", 10**6)
    p = _paper(tmp_path, _claims(60000, chain=True))
    t = time.perf_counter()
    reg = R.load_registry(p)
    assert len(reg.claims) == 60000 + len(R.registry("xi").claims)
    assert time.perf_counter() - t < 120


def _bundle(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, files: dict[str, str]) -> None:
    """Bundled papers replaced by ``files`` (key -> text) in a temporary directory."""
    for key, text in files.items():
        (tmp_path / f"{key}.toml").write_text(text)
    monkeypatch.setattr(R, "bundled_paper_path", lambda key: tmp_path / f"{key}.toml")
    monkeypatch.setattr(R, "bundled_papers", lambda: sorted(files))


def test_extends_chains_are_bounded_and_cycles_named(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A 3000-link chain stops at the limit (no recursion), and a cycle is named, without reading further."""
    root = '[paper]\nkey = "k"\ntitle = "t"\nauthors = ["a"]\nshort = "s"\nmodules = []\n'
    chain = {f"p{i}": f'[paper]\nextends = "p{i + 1}"\n' for i in range(3000)} | {"p3000": root}
    _bundle(tmp_path, monkeypatch, chain)
    with pytest.raises(R.RegistryError, match=f"a chain longer than {R.MAX_EXTENDS} papers"):
        R.load_registry("p0")
    assert R.load_registry(f"p{3000 - R.MAX_EXTENDS + 1}").paper.key == "k"
    _bundle(tmp_path, monkeypatch, {"a": '[paper]\nextends = "b"\n', "b": '[paper]\nextends = "a"\n'})
    with pytest.raises(R.RegistryError, match=r"paper.extends forms a cycle: a.toml -> b.toml -> a.toml"):
        R.load_registry("a")
