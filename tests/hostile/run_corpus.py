"""Run the hostile-input corpus (``cases.toml``) against ``python -m gpc_verify``.

Each case runs in a fresh working directory, in a subprocess with an address-space limit
(``RLIMIT_AS``) and a time-out, and is classified as one of ``clean``, ``traceback``, ``hang``,
``memory``, ``code execution``, ``data loss`` or ``silently wrong`` (the expected exit status or
the field the message must name is missing). ``python tests/hostile/run_corpus.py [--all]``
prints the counts table of docs/RELIABILITY.md and every case that is not clean.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
MEMORY_LIMIT = 3 * 2**30
"""Address space of one case (bytes): numpy, scipy and cvxpy imported fit well inside."""
TIMEOUT = 90.0
"""Seconds after which a case counts as a hang."""
OUTCOMES = ("clean", "traceback", "hang", "memory", "code execution", "data loss", "silently wrong")


@dataclass
class Case:
    id: str
    cls: str
    argv: list[str]
    exit: int
    field: str
    env: dict[str, str] = field(default_factory=dict)
    setup: list[str] = field(default_factory=list)
    absent: list[str] = field(default_factory=list)
    unchanged: list[str] = field(default_factory=list)
    sentinel: str | None = None
    fsize: int | None = None
    interrupt: float | None = None
    thorough: bool = False


def load_cases() -> list[Case]:
    doc = tomllib.loads((HERE / "cases.toml").read_text(encoding="utf-8"))
    out = []
    for c in doc["case"]:
        c = dict(c)
        c["cls"] = c.pop("class")
        out.append(Case(**c))
    return out


def _sub(text: str, tmp: Path) -> str:
    return text.replace("{H}", str(HERE)).replace("{T}", str(tmp))


def _generate_chain(path: Path, n: int) -> None:
    lines = ['[paper]\nextends = "xi"\n']
    for i in range(n):
        dep = f"X.{(i - 1) % n}"
        lines.append(f'[[claim]]\nid = "X.{i}"\ntheorem = "model"\nrole = "lemma"\nkind = "identity"\n'
                     f'location = "x"\ntext = "t"\nmethod = "m"\ndepends_on = ["{dep}"]\n')
    path.write_text("\n".join(lines))


def _generate_matrix_spec(path: Path, n: int) -> None:
    row = "[" + ",".join(["0"] * n) + "]"
    path.write_text("[agent]\nA = [" + ",".join([row] * n) + "]\nB = [[1]]\n[cost]\nQ = [[1]]\n"
                    '[design]\nmethod = "theorem1"\ngamma = 1.0\n')


def _generate_certificate(path: Path, n: int, digits: int) -> None:
    base = json.loads((HERE.parent.parent / "gpc_verify" / "counterexamples" / "consensus_resets.cert.json")
                      .read_text())
    num = "7" * digits
    square = [[f"{num}/{num}{i + j}" for j in range(n)] for i in range(n)]
    base["inputs"].update(A=square, Q=square, B=[[f"{num}/3"] for _ in range(n)])
    base["variables"] = {k: square for k in base["variables"]}
    path.write_text(json.dumps(base))


def _setup(case: Case, tmp: Path) -> None:
    for step in case.setup:
        kind, _, rest = step.partition(":")
        if kind == "symlink":
            name, _, target = rest.partition(":")
            (tmp / name).symlink_to(_sub(target, tmp))
        elif kind == "fifo":
            os.mkfifo(tmp / rest)
        elif kind == "file":
            name, _, text = rest.partition(":")
            (tmp / name).write_text(text)
        elif kind == "copy":
            (tmp / rest).write_bytes((HERE / rest).read_bytes())
        elif kind == "mkdir":
            (tmp / rest).mkdir(parents=True)
        elif kind == "gen-chain":
            name, _, n = rest.partition(":")
            _generate_chain(tmp / name, int(n))
        elif kind == "gen-matrix":
            name, _, n = rest.partition(":")
            _generate_matrix_spec(tmp / name, int(n))
        elif kind == "gen-cert":
            name, n, digits = rest.split(":")
            _generate_certificate(tmp / name, int(n), int(digits))
        else:
            raise ValueError(f"unknown setup step {step!r} in case {case.id}")


@dataclass
class Result:
    case: Case
    outcome: str
    returncode: int | None
    seconds: float
    detail: str = ""
    stderr: str = ""


def run_case(case: Case) -> Result:
    """Run one case in a fresh directory and classify what happened."""
    with tempfile.TemporaryDirectory(prefix=f"hostile-{case.id}-") as d:
        tmp = Path(d)
        _setup(case, tmp)
        before = {p: Path(_sub(p, tmp)).read_bytes() for p in case.unchanged}
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "GPC_VERIFY_OUT": str(tmp / "out"),
               "PYTHONDONTWRITEBYTECODE": "1"}
        env.pop("GPC_VERIFY_PAPER", None)
        env.update({k: _sub(v, tmp) for k, v in case.env.items()})

        def limits() -> None:
            # SIGINT as a user's terminal gives it, also when this runs under a background job of a
            # non-interactive shell (which starts its commands with SIGINT ignored)
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
            if case.fsize is not None:
                resource.setrlimit(resource.RLIMIT_FSIZE, (case.fsize, case.fsize))

        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "gpc_verify", *[_sub(a, tmp) for a in case.argv]],
                                cwd=tmp, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                errors="replace", preexec_fn=limits)
        try:
            if case.interrupt is not None:
                try:
                    out, err = proc.communicate(timeout=case.interrupt)
                except subprocess.TimeoutExpired:
                    proc.send_signal(signal.SIGINT)
                    out, err = proc.communicate(timeout=TIMEOUT)
            else:
                out, err = proc.communicate(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            return Result(case, "hang", None, time.perf_counter() - t0, f"no exit within {TIMEOUT:g} s")
        secs = time.perf_counter() - t0
        rc = proc.returncode
        message = out if case.exit == 0 else err
        if case.sentinel and Path(_sub(case.sentinel, tmp)).exists():
            return Result(case, "code execution", rc, secs, f"{case.sentinel} was created", err)
        if "MemoryError" in err or rc in (-signal.SIGKILL, -signal.SIGSEGV, -signal.SIGABRT):
            return Result(case, "memory", rc, secs, "memory limit reached", err)
        lost = [p for p in case.absent if Path(_sub(p, tmp)).exists() or Path(_sub(p, tmp)).is_symlink()]
        changed = [p for p, b in before.items() if Path(_sub(p, tmp)).read_bytes() != b]
        partial = [p.name for p in tmp.rglob("*.part*")]
        if lost or changed or partial:
            return Result(case, "data loss", rc, secs, f"present: {lost}, changed: {changed}, partial: {partial}",
                          err)
        if "Traceback (most recent call last)" in err:
            return Result(case, "traceback", rc, secs, err.strip().splitlines()[-1][:200], err)
        if rc != case.exit or case.field not in message:
            return Result(case, "silently wrong", rc, secs,
                          f"exit {rc} (expected {case.exit}); message: {message.strip()[-300:]!r}", err)
        return Result(case, "clean", rc, secs, "", err)


def counts(results: list[Result]) -> dict[str, int]:
    c = dict.fromkeys(OUTCOMES, 0)
    for r in results:
        c[r.outcome] += 1
    return c


def table(results: list[Result]) -> str:
    c = counts(results)
    head = "| tried | " + " | ".join(OUTCOMES) + " |"
    sep = "|---" * (len(OUTCOMES) + 1) + "|"
    row = f"| {len(results)} | " + " | ".join(str(c[o]) for o in OUTCOMES) + " |"
    return "\n".join((head, sep, row))


def main(argv: list[str]) -> int:
    cases = [c for c in load_cases() if "--all" in argv or not c.thorough]
    results = []
    for c in cases:
        r = run_case(c)
        results.append(r)
        print(f"{r.outcome:15s} {r.seconds:6.1f} s  {c.id}" + (f"  ({r.detail})" if r.detail else ""),
              file=sys.stderr)
    print(table(results))
    by_class: dict[str, int] = {}
    for c in cases:
        by_class[c.cls] = by_class.get(c.cls, 0) + 1
    print("\ncases by the failure they attack: " + ", ".join(f"{k} {v}" for k, v in sorted(by_class.items())))
    return 0 if all(r.outcome == "clean" for r in results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
