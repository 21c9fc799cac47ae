"""Files read back (certificates, report.json) are read strictly: regular files of bounded size,
no duplicate keys, bounded nesting, caps before exact arithmetic, long numbers described by their
digit count; every refusal names the field."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import pytest

from gpc_verify.cli.main import main
from gpc_verify.core import safe_json
from gpc_verify.core.errors import SpecError
from gpc_verify.exact import checker as CC
from gpc_verify.exact.certificates import check_certificate
from gpc_verify.exact.rational import decide, fmat, short
from gpc_verify.inputs.resources import resolve_spec_argument  # noqa: F401  (the package's resources load)

CERT = Path(CC.__file__).parents[1] / "counterexamples" / "consensus_resets.cert.json"


def test_duplicate_keys_nesting_constants_and_long_numbers_are_refused() -> None:
    with pytest.raises(SpecError, match="duplicate key 'verdict'"):
        safe_json.loads('{"verdict": "refuted", "verdict": "proved"}', "f")
    with pytest.raises(SpecError, match="nested 100 levels deep"):
        safe_json.loads("[" * 100 + "]" * 100, "f")
    assert safe_json.loads('["[[[[", {"a": "}}}"}]', "f", max_depth=2) == ["[[[[", {"a": "}}}"}]
    with pytest.raises(SpecError, match="NaN is not a JSON number"):
        safe_json.loads("[NaN]", "f")
    with pytest.raises(SpecError, match="a number with 5000 digits is longer than the limit"):
        safe_json.loads("[" + "7" * 5000 + "]", "f")
    with pytest.raises(SpecError, match="overflows a float"):
        safe_json.loads("[1e999]", "f")


def test_a_huge_rational_is_described_by_its_digit_count() -> None:
    """str() of a 5000-digit integer raises ValueError; the message describes it instead."""
    x = Fraction(-(10**5000) - 1, 3)
    text = short(x)
    assert text.startswith("-(a rational of 5000/1 digits") and "10^4999" in text
    assert short(Fraction(-27, 8)) == "-27/8"
    ok, detail = decide("positive definite", fmat([[x]]))
    assert not ok and "5000/1 digits" in detail


def _cert() -> dict:
    return json.loads(CERT.read_text())


def test_certificate_with_duplicate_keys_or_from_a_device_is_bad_format(tmp_path: Path) -> None:
    good = tmp_path / "good.json"
    good.write_text(CERT.read_text())
    assert check_certificate(good).evidence.details["status"] == "valid"
    dup = tmp_path / "dup.json"
    dup.write_text(CERT.read_text().replace('"verdict": "proved"', '"verdict": "refuted", "verdict": "proved"'))
    out = check_certificate(dup)
    assert out.evidence.details["status"] == "bad_format" and "duplicate key 'verdict'" in out.summary
    link = tmp_path / "zero.json"
    link.symlink_to("/dev/zero")
    out = check_certificate(link)
    assert out.evidence.details["status"] == "bad_format" and "not a regular file" in out.summary
    assert main(["check-certificate", str(link)]) == 2


def test_certificate_caps_come_before_arithmetic(tmp_path: Path) -> None:
    c = _cert()
    n = CC.MAX_CERT_DIM + 1
    c["variables"] = {k: [["1"] * n] * n for k in c["variables"]}
    out = check_certificate(c)
    assert out.evidence.details["status"] == "bad_format" and f"more than {CC.MAX_CERT_DIM} rows" in out.summary
    c = _cert()                       # n = 20 with 300-digit rationals: minutes of exact elimination
    num = "7" * 300
    square = [[f"{num}/{num}{i + j}" for j in range(20)] for i in range(20)]
    c["inputs"] = {k: (square if k in ("A", "Q") else [[f"{num}/3"] for _ in range(20)] if k == "B" else v)
                   for k, v in c["inputs"].items()}
    c["variables"] = {k: square for k in c["variables"]}
    out = check_certificate(c)
    assert out.evidence.details["status"] == "bad_format" and "too large to check exactly: n = 20" in out.summary


@pytest.mark.parametrize("text, problem", [
    ("{}", "'schema_version' is a required property"),
    ("[" * 5000 + "]" * 5000, "nested 5000 levels deep"),
    ('{"a": 1, "a": 2}', "duplicate key 'a'"),
    ("not json", "not valid JSON"),
])
def test_report_json_read_back_strictly(tmp_path: Path, text: str, problem: str,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "report.json"
    p.write_text(text)
    assert main(["referee", "--from", str(p)]) == 2
    assert main(["explain", "T1.consensus", "--from", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count(problem) == 2 and "--from: " in err and "Traceback" not in err


def test_a_report_json_of_the_suite_is_read_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The strict reader accepts what the report writes (a one-obligation report)."""
    from gpc_verify.claims import ledger
    from gpc_verify.report import assemble, render

    results = [r for r in ledger.run_ledger(profile="ci", only="M.LN") if r.obligation.id == "M.LN"]
    reproduction = {"rows": [], "reconstruction": "none", "distribution": {"runs": 0},
                    "conclusions": [], "figures": []}
    data = assemble.assemble_report_data([r.to_json() for r in results], reproduction, [], [], profile="ci", seed=1,
                                       run_seconds=0.0)
    _, json_path = render.render_report(data, tmp_path / "out")
    assert assemble.read_report_json(json_path)["ledger"][0]["id"] == "M.LN"
    out = tmp_path / "referee.md"
    assert main(["referee", "--from", str(json_path), "--out", str(out)]) == 0
    assert out.read_text().startswith("# Referee report on ")
    assert main(["referee", "--from", str(json_path), "--out", str(out)]) == 2     # never overwritten
    assert main(["referee", "--from", str(json_path), "--out", str(out), "--force"]) == 0
    assert main(["explain", "M.LN", "--from", str(json_path)]) == 0
    assert [p.name for p in tmp_path.iterdir() if ".part" in p.name] == []
    capsys.readouterr()


def test_an_interrupt_waits_until_the_report_pair_is_in_place() -> None:
    """index.html and report.json are renamed with SIGINT held: the interrupt reaches the handler in
    force before the block only once the block (both renames) is done, and exactly once.

    The test installs that handler itself: a process started from a non-interactive shell's
    background job inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler.
    ``signal.raise_signal`` delivers to the calling (main) thread before it returns, whatever the
    machine's load.
    """
    import signal

    from gpc_verify.report import render

    seen: list[str] = []

    def previous(signum: int, frame: object) -> None:
        seen.append("handled")

    old = signal.signal(signal.SIGINT, previous)
    try:
        with render._signals_held():
            signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)
            seen.append("both renames")
        assert signal.getsignal(signal.SIGINT) is previous      # the previous handler is back
    finally:
        signal.signal(signal.SIGINT, old)
    assert seen == ["both renames", "handled"]


@pytest.mark.parametrize("exc,code", [(BrokenPipeError(), 1), (KeyboardInterrupt(), 130),
                                      (OSError(28, "No space left on device", "out.json"), 1)])
def test_guarded_main_exit_codes(exc: BaseException, code: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """A reader that closed the pipe, an interrupt and a failing write end the command with their
    documented exit codes and no traceback."""
    import io

    from gpc_verify.core.outputs import guarded_main

    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)

    def run() -> int:
        raise exc

    assert guarded_main(run) == code
    if isinstance(exc, OSError) and not isinstance(exc, BrokenPipeError):
        assert "No space left on device (out.json)" in err.getvalue()
