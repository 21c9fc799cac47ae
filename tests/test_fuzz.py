"""Fuzzing the CLI with generated spec documents: valid, near-valid and random bytes.

Every run of ``gpc-verify design`` and ``gpc-verify simulate`` on a generated document must
end with exit status 0, 1 or 2, within a time limit, without a traceback, in a subprocess
whose address space is limited (``RLIMIT_AS``). The runs pass small resource limits
(``--max-intervals``, ``--max-steps``), which is part of what is tested: a spec that asks
for more is refused with exit 2 before any work.

The default run tries a few documents; the ``thorough`` marker runs many more.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gpc_verify.inputs.spec import bundled_examples

EXAMPLES = {p.name: p for p in bundled_examples()}
MEMORY_LIMIT = 2 * 2**30          # bytes of address space of one fuzz run
TIME_LIMIT = 90                   # seconds per command (a hang guard; runs take ~1 s)
LIMIT_FLAGS = ["--max-intervals", "400", "--max-steps", "200000", "--max-agents", "40", "--max-dim", "8"]

DRIVER = r"""
import contextlib, io, json, resource, signal, sys
resource.setrlimit(resource.RLIMIT_AS, ({mem}, {mem}))
from gpc_verify.cli.main import main
codes = []
for cmd in ("design", "simulate"):
    signal.alarm({t})              # SIGALRM ends the process: reported as a time-out
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            codes.append(main([cmd, sys.argv[1], "--json", *sys.argv[3:]]))
        except SystemExit as exc:  # argparse
            codes.append(exc.code)
    signal.alarm(0)
with open(sys.argv[2], "w") as fh:
    json.dump(codes, fh)
"""


def _base() -> dict[str, Any]:
    doc = tomllib.loads(EXAMPLES["example2_eps5.toml"].read_text())
    doc["simulation"]["horizon"] = 1.0
    return doc


BASE = _base()
BASE_TEXT = tomli_w.dumps(BASE)
PATHS = [("agent", "A"), ("agent", "B"), ("agent", "f"), ("agent", "lipschitz"), ("cost", "Q"),
         ("design", "method"), ("design", "gamma"), ("design", "epsilon"), ("design", "K_u"),
         ("topology", "graphs"), ("topology", "dwell"), ("topology", "signal"), ("topology", "seed"),
         ("initial", "x0"), ("simulation", "horizon"), ("simulation", "rtol"), ("agent", "colour"), ("extra",)]

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
                    st.sampled_from([0, 1, -1, 0.5, 1e-12, 1e9, 1e300, 10**400]))
exprs = st.one_of(
    st.sampled_from(["0", "x1", "sin(x1)", "9**9**9**9", "1/0", "x1/x1", "exp(exp(exp(x1)))", "x1**8",
                     "__import__('os')", "x1 +", "(" * 60 + "x1" + ")" * 60, "tanh(x2)*1e6", "sat(x3)^2"]),
    st.text(alphabet="x1234sincotah()+-*/^. 0.5e", max_size=30))
leaves = st.one_of(numbers, st.text(max_size=12), st.booleans(), exprs)
values = st.recursive(leaves, lambda inner: st.lists(inner, max_size=5), max_leaves=25)


@st.composite
def near_valid_docs(draw: st.DrawFn) -> bytes:
    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(PATHS))
        cur: Any = doc
        for k in path[:-1]:
            cur = cur.setdefault(k, {})
        if draw(st.booleans()) and path[-1] in cur:
            del cur[path[-1]]
        elif path[-1] == "f":
            cur["f"] = draw(st.lists(exprs, min_size=0, max_size=5))
        else:
            cur[path[-1]] = draw(values)
    try:
        return tomli_w.dumps(doc).encode()
    except (TypeError, ValueError):       # a value TOML cannot hold: use the text form of the base
        return BASE_TEXT.encode()


@st.composite
def text_mutations(draw: st.DrawFn) -> bytes:
    text = BASE_TEXT
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 40)))
        text = text[:i] + draw(st.sampled_from(["", "0", "1e999", "[", "]", "\n[agent]\n", "=", '"', "-",
                                                "99999999999999999999", "1e-12", "nan"])) + text[j:]
    return text.encode()


documents = st.one_of(st.just(BASE_TEXT.encode()), near_valid_docs(), text_mutations(), st.binary(max_size=400))


_CODES: dict[bytes, list[int]] = {}
"""Exit codes of the documents already run in this session: a document is a pure input (the commands
read nothing else), so one that comes back (the unmodified base, which the fuzzer also draws) is
not run again."""


def run_document(data: bytes, tmp: Path) -> list[int]:
    if data in _CODES:
        return _CODES[data]
    spec = tmp / "fuzz.toml"
    spec.write_bytes(data)
    out = tmp / "codes.json"
    if out.exists():
        out.unlink()
    driver = DRIVER.format(mem=MEMORY_LIMIT, t=TIME_LIMIT)
    r = subprocess.run([sys.executable, "-c", driver, str(spec), str(out), *LIMIT_FLAGS],
                       capture_output=True, text=True, timeout=3 * TIME_LIMIT, check=False,
                       env={"OPENBLAS_NUM_THREADS": "1", "PATH": "/usr/bin:/bin", "HOME": str(tmp)})
    assert "Traceback" not in r.stderr, (data[:300], r.stderr[-3000:])
    assert r.returncode == 0, (data[:300], r.returncode, r.stderr[-2000:])   # -14: time-out, -9/MemoryError
    codes = json.loads(out.read_text())
    assert all(c in (0, 1, 2) for c in codes), (data[:300], codes, r.stderr[-1000:])
    if codes and 2 in codes:
        assert "error:" in r.stderr     # bad input is explained
    _CODES[data] = codes
    return codes


def test_the_unmodified_base_document_runs(tmp_path: Path) -> None:
    assert run_document(BASE_TEXT.encode(), tmp_path) == [0, 0]


@settings(max_examples=6, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(documents)
def test_fuzz_cli_short(tmp_path_factory: pytest.TempPathFactory, data: bytes) -> None:
    run_document(data, tmp_path_factory.mktemp("fuzz"))


@pytest.mark.thorough
@settings(max_examples=300, deadline=None, database=None, suppress_health_check=list(HealthCheck))
@given(documents)
def test_fuzz_cli_long(tmp_path_factory: pytest.TempPathFactory, data: bytes) -> None:
    run_document(data, tmp_path_factory.mktemp("fuzz"))
