"""Every reproduction command the report prints works from a directory outside the repository and
states the verdict the report gives.

The commands are read from the rendered ``index.html`` (every ``<pre class="cmd">``), so what is
tested is what a reader copies. Each is run as a shell command, with ``gpc-verify`` taken from the
installed package (the interpreter's ``bin`` folder on ``PATH``), in a fresh temporary directory
that holds nothing of the repository.
"""

from __future__ import annotations

import html
import os
import re
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[1]


def _printed_commands(page: str) -> list[str]:
    found = re.findall(r'<pre class="cmd"><code>\$ (.*?)</code></pre>', page, re.DOTALL)
    cmds = [html.unescape(c).strip() for c in found]
    return list(dict.fromkeys(cmds))


def _expected(data: dict[str, Any], command: str) -> str:
    """The verdict the report states for a command: what its output must contain."""
    expects = {c["expect"] for cs in data["commands"].values() for c in cs if c["command"] == command}
    expects |= {f["reproduce_expect"] for f in data["findings"] if f["reproduce"] == command}
    assert len(expects) == 1, (command, expects)
    return expects.pop()


def test_every_printed_command_reproduces_its_verdict(report_run: dict[str, Any], tmp_path: Path) -> None:
    data = report_run["data"]
    page = report_run["html"].read_text(encoding="utf-8")
    commands = _printed_commands(page)
    assert commands, "the report prints no reproduction command"
    assert {f["reproduce"] for f in data["findings"]} <= set(commands)
    assert not any("<" in c or ">" in c for c in commands), "placeholder in a command"
    workdir = tmp_path / "elsewhere"
    workdir.mkdir()
    assert REPO not in workdir.resolve().parents
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
           "OPENBLAS_NUM_THREADS": "1"}
    env.pop("PYTHONPATH", None)
    argvs = [shlex.split(command) for command in commands]
    for command, argv in zip(commands, argvs):
        assert argv[0] == "gpc-verify", command

    def run(argv: list[str]) -> subprocess.CompletedProcess[str]:
        return subprocess.run(argv, cwd=workdir, env=env, capture_output=True, text=True, timeout=300, check=False)

    # independent processes, so they run side by side on the available cores
    with ThreadPoolExecutor(max_workers=max(1, min(2, os.cpu_count() or 1))) as pool:
        runs = list(pool.map(run, argvs))
    for command, r in zip(commands, runs):
        want = _expected(data, command)
        assert r.returncode == 0, (command, r.stderr[-2000:])
        assert want in r.stdout, (command, want, r.stdout[-2000:])
        assert "Traceback" not in r.stderr


@pytest.mark.parametrize("locator", ["counterexample:consensus_resets", "example:example1"])
def test_bundled_locators_resolve_from_anywhere(locator: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from gpc_verify.inputs.resources import bundled_files, resolve_spec_argument
    from gpc_verify.inputs.resources import locator as locator_of
    from gpc_verify.inputs.spec import load_spec

    monkeypatch.chdir(tmp_path)
    path = resolve_spec_argument(locator)
    assert path.is_file() and locator_of(path) == locator
    assert load_spec(locator).source == str(path)
    kind = locator.split(":")[0]
    assert path in bundled_files(kind)


def test_unknown_locator_is_bad_input(tmp_path: Path) -> None:
    r = subprocess.run([sys.executable, "-m", "gpc_verify", "simulate", "counterexample:no_such_file"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 2 and "no_such_file" in r.stderr and "consensus_resets" in r.stderr
    assert "Traceback" not in r.stderr
