"""The CLI contracts of issues 2 and 3: JSON shapes and exit statuses."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gpc_verify.cli.main import main
from gpc_verify.inputs.spec import bundled_examples

EXAMPLES = {p.name: p for p in bundled_examples()}
REPO = Path(__file__).resolve().parents[1]
DESIGN_KEYS = {"method", "gamma", "epsilon", "R", "K_u", "K_w", "checks", "solver"}
SIM_KEYS = {"horizon", "J_x", "J_star", "J_star_x0", "J_star_xt", "J_star_corollary", "disagreement_final",
            "max_weight", "lyapunov", "signal", "seed", "integrator"}


def run_json(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, dict]:
    code = main(argv)
    out = capsys.readouterr().out
    return code, json.loads(out)  # exactly one JSON object on stdout


def test_design_json_contract_example1(capsys: pytest.CaptureFixture[str]) -> None:
    code, obj = run_json(["design", str(EXAMPLES["example1.toml"]), "--json"], capsys)
    assert code == 0
    assert DESIGN_KEYS <= set(obj)
    assert obj["method"] == "theorem1" and obj["gamma"] == 5.0 and obj["epsilon"] is None
    R, Ku, Kw = (np.array(obj[k]) for k in ("R", "K_u", "K_w"))
    B = np.array([[0.0], [1.5], [0.0], [0.0]])
    np.testing.assert_allclose(Ku, B.T @ R, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(Kw, R @ B @ B.T @ R, rtol=1e-12, atol=1e-14)
    assert obj["checks"] and all({"name", "value", "tolerance", "passed"} <= set(c) for c in obj["checks"])
    assert all(c["passed"] for c in obj["checks"])


def test_design_json_given_audit(capsys: pytest.CaptureFixture[str]) -> None:
    code, obj = run_json(["design", str(EXAMPLES["example1_published.toml"]), "--json"], capsys)
    assert obj["method"] == "given"
    np.testing.assert_allclose(obj["K_u"], [[0.2653, 1.0549, 0.7878, 0.6790]])
    # exit 0 exactly when a certificate exists and every check passed
    assert code == (0 if all(c["passed"] for c in obj["checks"]) and obj["R"] is not None else 1)


def test_simulate_json_contract(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    spec = tmp_path / "short.toml"
    text = EXAMPLES["example1.toml"].read_text().replace("horizon = 20.0", "horizon = 2.0")
    spec.write_text(text)
    code, obj = run_json(["simulate", str(spec), "--json", "--csv", str(tmp_path / "csv")], capsys)
    assert code == 0
    assert SIM_KEYS <= set(obj)
    assert obj["horizon"] == 2.0 and obj["seed"] == 1
    assert {"method", "rtol", "atol"} <= set(obj["integrator"])
    assert {"max_increase_between_switches", "jumps"} <= set(obj["lyapunov"])
    assert len(obj["lyapunov"]["jumps"]) == 3  # switching instants 0.5, 1.0, 1.5
    assert obj["J_x"] > 0 and obj["J_star"] >= obj["J_x"]
    assert any((tmp_path / "csv").iterdir())


def bad_spec(tmp_path: Path, old: str, new: str) -> Path:
    p = tmp_path / "bad.toml"
    text = EXAMPLES["example1.toml"].read_text()
    assert old in text
    p.write_text(text.replace(old, new, 1))
    return p


@pytest.mark.parametrize("old, new, field", [
    ("gamma = 5.0", "gamma = -5.0", "design.gamma"),
    ("horizon = 20.0", "horizon = 0.0", "simulation.horizon"),
    ("dwell = 0.5", "dwell = 0", "topology.dwell"),
    ("[[1, 2], [2, 3], [3, 4], [4, 5], [5, 6]],", "[[1, 2], [2, 3], [4, 5], [5, 6]],", "topology.graphs[0]"),
])
def test_bad_input_exit_2_no_traceback(tmp_path: Path, old: str, new: str, field: str) -> None:
    p = bad_spec(tmp_path, old, new)
    for cmd in ("design", "simulate"):
        r = subprocess.run([sys.executable, "-m", "gpc_verify", cmd, str(p), "--json"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2, r.stderr
        assert "Traceback" not in r.stderr
        assert field in r.stderr
        assert r.stdout == ""


def test_not_stabilizable_is_no_design(tmp_path: Path) -> None:
    """No design exists: exit 1 (the README's exit codes), the message naming agent.B."""
    p = tmp_path / "ns.toml"
    p.write_text('[agent]\nA = [[1.0, 0.0], [0.0, -1.0]]\nB = [[0.0], [1.0]]\n[cost]\nQ = [[1.0, 0.0], [0.0, 1.0]]\n'
                 '[design]\nmethod = "theorem1"\ngamma = 1.0\n')
    r = subprocess.run([sys.executable, "-m", "gpc_verify", "design", str(p)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 1 and "stabilizable" in r.stderr and "Traceback" not in r.stderr
    assert "no design" in r.stderr and "agent.B" in r.stderr


def test_missing_file_is_bad_input(tmp_path: Path) -> None:
    r = subprocess.run([sys.executable, "-m", "gpc_verify", "design", str(tmp_path / "nope.toml")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "cannot read" in r.stderr and "Traceback" not in r.stderr


# --------------------------------------------------------------------------------------
# hardening: every input error is exit 2 naming the field, before any work starts
# --------------------------------------------------------------------------------------


def run_cli(argv: list[str], cwd: Path | None = None, env: dict[str, str] | None = None,
            timeout: float = 120) -> subprocess.CompletedProcess[str]:
    import os

    return subprocess.run([sys.executable, "-m", "gpc_verify", *argv], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd, env={**os.environ, **(env or {})}, check=False)


def assert_bad_input(r: subprocess.CompletedProcess[str], *words: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr
    for w in words:
        assert w in r.stderr, r.stderr
    assert r.stdout == ""


def example_with(tmp_path: Path, old: str, new: str, name: str = "s.toml") -> Path:
    text = EXAMPLES["example1.toml"].read_text()
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


X0_LINE = "x0 = [[-1, 0, -4, 5], [5, -4, -8, -2], [-7, 3, -4, 7], [-2, 7, -1, -5], [4, 6, -1, -3], [8, 1, 5, -4]]"
F_SECTION = 'B = [[0.0], [1.5], [0.0], [0.0]]'


@pytest.mark.parametrize("old, new, words", [
    (X0_LINE, "x0 = [[-1, 0, -4, 5], [5, -4, -8, -2], [-7, 3, -4, 7], [-2, 7, -1, -5], [4, 6, -1, -3]]",
     ("initial.x0", "5 rows", "6 agents")),
    (X0_LINE, X0_LINE[:-1] + ", [1, 1, 1, 1]]", ("initial.x0", "7 rows")),
    (F_SECTION, F_SECTION + '\nf = ["0", "9**9**9**9", "0", "0"]\nlipschitz = 1.0', ("agent.f[1]", "exponents")),
    (F_SECTION, F_SECTION + '\nf = ["0", "5*sin(x1)", "0", "0"]\nlipschitz = 0.001',
     ("agent.lipschitz", "violated", "x = [")),
    (F_SECTION, F_SECTION + '\nf = ["0", "1/0", "0", "0"]\nlipschitz = 1.0', ("agent.f[1]", "not finite")),
    (F_SECTION, F_SECTION + '\nf = ["0", "x1/x1", "0", "0"]\nlipschitz = 1.0', ("agent.f[1]", "not finite")),
    ("gamma = 5.0", "gamma = 1" + "0" * 200_000, ("spec", "digits")),
])
def test_design_and_simulate_refuse_the_same_specs(tmp_path: Path, old: str, new: str, words: tuple[str, ...]) -> None:
    p = example_with(tmp_path, old, new)
    for cmd in ("design", "simulate"):
        assert_bad_input(run_cli([cmd, str(p), "--json"]), *words)


def test_non_utf8_and_directory_specs(tmp_path: Path) -> None:
    binary = tmp_path / "binary.toml"
    binary.write_bytes(bytes(range(128, 256)) * 4)
    for cmd in ("design", "simulate"):
        assert_bad_input(run_cli([cmd, str(binary)]), "spec:", "not UTF-8")
        assert_bad_input(run_cli([cmd, str(tmp_path)]), "spec:", "is a directory")


def test_simulate_csv_onto_an_existing_file(tmp_path: Path) -> None:
    target = tmp_path / "existing.csv"
    target.write_text("keep me\n")
    p = example_with(tmp_path, "horizon = 20.0", "horizon = 1.0")
    assert_bad_input(run_cli(["simulate", str(p), "--csv", str(target)]), "--csv", "not a directory")
    assert target.read_text() == "keep me\n"
    out = tmp_path / "csv"
    assert run_cli(["simulate", str(p), "--csv", str(out)]).returncode == 0
    before = (out / "trajectory.csv").read_text()
    assert_bad_input(run_cli(["simulate", str(p), "--csv", str(out)]), "--csv", "trajectory.csv exists")
    assert (out / "trajectory.csv").read_text() == before


def test_ledger_empty_selection_is_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ledger", "--only", "ZZZ"]) == 2
    err = capsys.readouterr().err
    assert "--only" in err and "ZZZ" in err and "T1" in err


def test_falsify_without_out_never_writes_into_cwd(tmp_path: Path) -> None:
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    cache = tmp_path / "cache"
    r = run_cli(["falsify", "jx_le_jstar", "--budget", "1", "--seed", "3"], cwd=cwd,
                env={"XDG_CACHE_HOME": str(cache), "GPC_VERIFY_OUT": ""})
    assert r.returncode == 0, r.stderr
    assert list(cwd.iterdir()) == []
    assert str(cache / "gpc-verify") in r.stderr        # the directory is stated
    existing = tmp_path / "taken.toml"
    existing.write_text("x")
    assert_bad_input(run_cli(["falsify", "jx_le_jstar", "--budget", "1", "--out", str(existing)]), "--out", "exists")
    assert existing.read_text() == "x"


@pytest.mark.wallclock
@pytest.mark.parametrize("old, new, field", [
    ("horizon = 20.0", "horizon = 1e9", "simulation.horizon"),
    ("dwell = 0.5", "dwell = 1e-12", "topology.dwell"),
])
def test_huge_horizon_or_tiny_dwell_exit_2_fast_and_small(tmp_path: Path, old: str, new: str, field: str) -> None:
    """Hang guard: the limits are checked before any work (the wall-clock bound is generous)."""
    import resource
    import time

    p = example_with(tmp_path, old, new)
    probe = ("import resource, subprocess, sys\n"
             "resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))\n"
             f"r = subprocess.run([sys.executable, '-m', 'gpc_verify', 'simulate', {str(p)!r}, '--json'],"
             " capture_output=True, text=True, timeout=60)\n"
             "sys.stderr.write(r.stderr)\n"
             "print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n")
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=False)
    elapsed = time.monotonic() - t0
    code, maxrss_kb = map(int, r.stdout.split())
    assert code == 2 and field in r.stderr and "--max-intervals" in r.stderr and "Traceback" not in r.stderr
    assert elapsed < 10.0
    assert maxrss_kb < 400 * 1024          # a few hundred MB at most (it is ~100 MB: imports only)
    del resource


def test_limits_are_overridable_and_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = example_with(tmp_path, "horizon = 20.0", "horizon = 2.0")
    assert main(["simulate", str(p), "--max-intervals", "3"]) == 2
    err = capsys.readouterr().err
    assert "limit 3" in err and "--max-intervals" in err
    assert main(["simulate", str(p), "--max-memory", "10k"]) == 2
    err = capsys.readouterr().err
    assert "--max-memory" in err and "simulation.horizon" in err
    assert main(["design", str(p), "--max-dim", "3"]) == 2
    assert "agent.A" in capsys.readouterr().err
    assert main(["simulate", str(p), "--max-intervals", "4", "--json"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize("n, text", [(0, "0 B"), (999, "999 B"), (1000, "1 kB"), (999_499, "999 kB"),
                                     (1_000_000, "1 MB"), (4.5e9, "4.5 GB"), (2e15, "2e+03 TB")])
def test_byte_counts_in_limit_messages_use_si_units(n: float, text: str) -> None:
    from gpc_verify.inputs.limits import _fmt_bytes

    assert _fmt_bytes(n) == text


def test_docs_state_the_default_limits() -> None:
    """The documented limits (docs/RELIABILITY.md, linked from the README) are the code's: every
    ``--max-X`` flag with its default, and the largest switching set."""
    import re

    from gpc_verify.inputs.limits import DEFAULT

    text = " ".join((REPO / "docs" / "RELIABILITY.md").read_text().split())
    stated = {"max_" + m.group(1): float(m.group(2))
              for m in re.finditer(r"`--max-([a-z]+)` \(default ([0-9.e]+)", text)}
    assert stated == {"max_intervals": DEFAULT.max_intervals, "max_memory": DEFAULT.max_memory,
                      "max_steps": DEFAULT.max_steps, "max_agents": DEFAULT.max_agents, "max_dim": DEFAULT.max_dim}
    assert f"at most {DEFAULT.max_graphs} graphs" in text


def test_limit_estimate_matches_the_simulation() -> None:
    from gpc_verify.inputs.limits import estimate
    from gpc_verify.inputs.spec import loads_spec
    from gpc_verify.run.pipeline import simulate_spec

    spec = loads_spec(EXAMPLES["example1.toml"].read_text().replace("horizon = 20.0", "horizon = 2.3"))
    est = estimate(spec)
    _, res = simulate_spec(spec)
    assert est.intervals == 5 == len(res.V_jumps) + 1
    assert est.samples >= len(res.t)
    # simulate tracks the weights of the 13 edges of the union of G1..G4 (not all 15 pairs)
    assert len(res.tracked_pairs) == 13 and est.state_size == 4 + 6 * 4 + 13 + 3


# --------------------------------------------------------------------------------------
# design --certify: an exact certificate of the user's design, re-checked by check-certificate
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("example, kind", [("example1.toml", "theorem1"), ("example2_eps5.toml", "corollary2")])
def test_design_certify_round_trip(tmp_path: Path, capsys: pytest.CaptureFixture[str], example: str,
                                   kind: str) -> None:
    cert = tmp_path / "cert.json"
    code, obj = run_json(["design", str(EXAMPLES[example]), "--json", "--certify", str(cert)], capsys)
    assert code == 0
    c = obj["certificate"]
    assert c["status"] == "proved" and c["file"] == str(cert) and c["kind"] == kind
    assert c["claims"] and all(cl["holds"] for cl in c["claims"])
    if kind == "theorem1":
        # the Riccati equation has no strict margin: a strict variant is certified, its gain within 1e-8
        assert "2(1 + delta) Q" in c["variant"]["strict_variant"]
        assert c["variant"]["gain_distance_relative"] <= 1e-8
        data = json.loads(cert.read_text())
        from fractions import Fraction

        R = np.array([[float(Fraction(v)) for v in row] for row in data["variables"]["R"]])
        B = np.array([[float(Fraction(v)) for v in row] for row in data["inputs"]["B"]])
        np.testing.assert_allclose(B.T @ R, obj["K_u"], rtol=1e-8, atol=1e-12)
    assert main(["check-certificate", str(cert)]) == 0
    assert "valid" in capsys.readouterr().out
    # the certificate file is never overwritten
    assert main(["design", str(EXAMPLES[example]), "--certify", str(cert)]) == 2
    assert "--certify" in capsys.readouterr().err


def test_design_json_carries_certificate_without_file(capsys: pytest.CaptureFixture[str]) -> None:
    code, obj = run_json(["design", str(EXAMPLES["example2_eps10.toml"]), "--json"], capsys)
    assert code == 0 and obj["certificate"]["status"] == "proved" and obj["certificate"]["file"] is None


def _tampered(tmp_path: Path, capsys: pytest.CaptureFixture[str], edit) -> int:
    cert = tmp_path / "cert.json"
    assert main(["design", str(EXAMPLES["example1.toml"]), "--certify", str(cert)]) == 0
    capsys.readouterr()
    data = json.loads(cert.read_text())
    edit(data)
    bad = tmp_path / "tampered.json"
    bad.write_text(json.dumps(data))
    return main(["check-certificate", str(bad)])


def test_tampered_certificate_is_rejected(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def flip_holds(d: dict) -> None:
        d["claims"][-1]["holds"] = False

    def change_R(d: dict) -> None:
        d["variables"]["R"][0][0] = d["variables"]["R"][0][0] + "1"

    def change_expression(d: dict) -> None:
        d["claims"][-1]["expression"] = "R A + A^T R + 2 Q"

    for edit, words in ((flip_holds, "holds"), (change_R, ""), (change_expression, "expression")):
        code = _tampered(tmp_path, capsys, edit)
        out = capsys.readouterr()
        assert code in (1, 2), (edit.__name__, out)
        assert words in out.out + out.err
        (tmp_path / "cert.json").unlink()


def test_oversized_number_in_certificate_names_the_field(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def huge_string(d: dict) -> None:
        d["variables"]["R"][1][1] = "1" * 200_000

    code = _tampered(tmp_path, capsys, huge_string)
    err = capsys.readouterr()
    assert code == 2 and "variables.R[1][1]" in err.out + err.err and "digits" in err.out + err.err
    (tmp_path / "cert.json").unlink()
    code = _tampered(tmp_path, capsys, lambda d: d["inputs"].__setitem__("gamma", 0))
    capsys.readouterr()
    cert = tmp_path / "cert.json"
    data = cert.read_text().replace('"gamma": "5"', '"gamma": ' + "7" * 200_000)
    (tmp_path / "big.json").write_text(data)
    assert main(["check-certificate", str(tmp_path / "big.json")]) == 2
    err = capsys.readouterr()
    assert "inputs.gamma" in err.out + err.err and "digits" in err.out + err.err
