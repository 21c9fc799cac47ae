"""Near misses of the registry's messages: a bad value is quoted in the message, cut to 80
characters (a long value ends with ``...``; a long list or table is named by its length), so a
hostile paper file cannot flood the terminal and the message still names the field."""

from __future__ import annotations

from pathlib import Path

import pytest

from gpc_verify.claims import registry as R

BASE = '[paper]\nextends = "xi"\n'


def _message(tmp_path: Path, modules: str) -> str:
    p = tmp_path / "p.toml"
    p.write_text(BASE + f"modules = {modules}\n")
    with pytest.raises(R.RegistryError) as info:
        R.load_registry(p)
    return str(info.value)


def test_a_long_module_name_is_cut_to_80_characters(tmp_path: Path) -> None:
    msg = _message(tmp_path, '["' + "z" * 200 + '"]')
    assert "modules[0]: '" + "z" * 76 + "... is not a decider module" in msg
    assert "z" * 77 not in msg


def test_a_module_name_of_80_characters_is_quoted_whole(tmp_path: Path) -> None:
    name = "y" * 78                      # its repr has exactly 80 characters
    msg = _message(tmp_path, f'["{name}"]')
    assert f"modules[0]: '{name}' is not a decider module" in msg


def test_a_long_list_is_named_by_its_length(tmp_path: Path) -> None:
    msg = _message(tmp_path, "[" + ", ".join(["1"] * 25) + "]")
    assert "paper.modules: must be a list of strings, got a list of 25 entries" in msg
    short = _message(tmp_path, "[1, 2]")
    assert "paper.modules: must be a list of strings, got [1, 2]" in short


def test_an_embedded_cluster_of_zero_workers_is_refused_by_the_option() -> None:
    from gpc_verify.claims.parallel import dask_client
    from gpc_verify.core.errors import SpecError

    for bad in (0, -1, 1.5):
        with pytest.raises(SpecError, match=r"^--workers: must be an integer >= 1, got "), \
                dask_client(workers=bad):  # type: ignore[arg-type]
            pass
