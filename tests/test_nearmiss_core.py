"""Near misses of the core: the names the README and the docs use are exported under their own
names from their home modules; the strict JSON and file readers' limits hold just inside and
just outside, and every refusal names the field."""

from __future__ import annotations

from pathlib import Path

import pytest

import gpc_verify
from gpc_verify.core import outputs as O
from gpc_verify.core import safe_io, safe_json, solverlog
from gpc_verify.core.errors import SpecError

DOCUMENTED = {"run_ledger": "gpc_verify.claims.ledger", "load_obligations": "gpc_verify.claims.ledger",
              "decides": "gpc_verify.claims.ledger", "run_file": "gpc_verify.run.pipeline",
              "load_spec": "gpc_verify.inputs.spec", "design_theorem1": "gpc_verify.design.methods",
              "certify_design": "gpc_verify.exact.certificates", "main_report": "gpc_verify.report.build"}


@pytest.mark.parametrize("name, home", sorted(DOCUMENTED.items()))
def test_documented_names_are_exported_from_their_homes(name: str, home: str) -> None:
    assert name in gpc_verify.__all__
    obj = getattr(gpc_verify, name)
    assert obj.__module__ == home and obj.__name__ == name


# --------------------------------------------------------------------------------------------
# the strict JSON reader and the file reader: every limit just inside and just outside
# --------------------------------------------------------------------------------------------




def test_nesting_at_the_limit_is_read_and_one_more_level_is_refused() -> None:
    assert safe_json.loads("[" * 3 + "]" * 3, "f", max_depth=3) == [[[]]]
    assert safe_json.loads('{"a": [{"b": 1}]}', "f", max_depth=3) == {"a": [{"b": 1}]}
    with pytest.raises(SpecError, match=r"^f: .*nested 4 levels deep \(limit 3\)"):
        safe_json.loads('{"a": [{"b": [1]}]}', "f", max_depth=3)
    assert safe_json.nesting_depth('[[], [[]], {"x": "[[[["}]') == 3


def test_a_number_at_the_length_limit_is_read_and_one_digit_more_is_refused() -> None:
    assert safe_json.loads("[" + "9" * 12 + "]", "f", max_number_chars=12) == [10**12 - 1]
    with pytest.raises(SpecError, match=r"^f: 9{13} is longer than the limit of 12 characters"):
        safe_json.loads("[" + "9" * 13 + "]", "f", max_number_chars=12)
    assert safe_json.loads("[2, 2.5, -1e3]", "f") == [2, 2.5, -1000.0]
    assert type(safe_json.loads("[2]", "f")[0]) is int


def test_the_default_limits_read_400_digits_and_64_levels_and_refuse_one_more() -> None:
    """The defaults every reader of the suite's files uses (certificates, counterexamples,
    report.json): a certificate's exact rationals stay far below 400 digits and its files below 64
    levels, and one digit or level more is refused rather than parsed."""
    assert safe_json.loads("[" + "9" * 400 + "]", "f") == [10**400 - 1]
    with pytest.raises(SpecError, match=r"^f: a number with 401 digits is longer than the limit of 400 characters"):
        safe_json.loads("[" + "9" * 401 + "]", "f")
    assert safe_json.nesting_depth("[" * 64 + "]" * 64) == 64
    assert safe_json.loads("[" * 64 + "]" * 64, "f") is not None
    with pytest.raises(SpecError, match=r"nested 65 levels deep \(limit 64\)"):
        safe_json.loads("[" * 65 + "]" * 65, "f")


def test_a_number_is_shown_whole_up_to_40_characters() -> None:
    assert safe_json.describe_number("1" * 40) == "1" * 40
    assert safe_json.describe_number("-" + "1" * 40) == "a number with 40 digits"


def test_parse_number_builds_every_number_from_its_text() -> None:
    assert safe_json.loads('{"a": 1.5, "b": [7]}', "f", parse_number=lambda s: ("n", s)) == \
        {"a": ("n", "1.5"), "b": [("n", "7")]}


def test_a_file_of_exactly_the_limit_is_read_and_one_byte_more_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "x.json"
    p.write_bytes(b"[1234]")
    assert safe_io.read_regular_file(p, "--from", 6) == b"[1234]"
    with pytest.raises(SpecError, match=r"^--from: .*has 6 bytes, more than the limit of 5 for a report"):
        safe_io.read_regular_file(p, "--from", 5, "report")
    assert safe_json.load(p, "--from", max_bytes=6) == [1234]


def test_missing_directory_and_non_utf8_files_are_refused_by_field(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match=r"^cert: cannot read .*nope.json: no such file"):
        safe_io.read_regular_file(tmp_path / "nope.json", "cert", 100)
    with pytest.raises(SpecError, match=r"^cert: .* is a directory, not a certificate"):
        safe_io.read_regular_file(tmp_path, "cert", 100, "certificate")
    bad = tmp_path / "bad.json"
    bad.write_bytes(b'["ab\xff"]')
    with pytest.raises(SpecError, match=r"^cert: .*bad.json is not UTF-8 text \(byte 4: b'\\xff'\)"):
        safe_io.read_text(bad, "cert", 100)
    dup = tmp_path / "dup.json"
    dup.write_text('{"k": 1, "k": 2}')
    with pytest.raises(SpecError, match=r"^cert: .*dup.json: duplicate key 'k'"):
        safe_json.load(dup, "cert")


# --------------------------------------------------------------------------------------------
# outputs: written whole or not at all, refusals name the option
# --------------------------------------------------------------------------------------------

def test_the_default_output_directory_follows_the_environment(monkeypatch: pytest.MonkeyPatch,
                                                              tmp_path: Path) -> None:
    monkeypatch.setenv("GPC_VERIFY_OUT", str(tmp_path / "out"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert O.default_output_dir() == tmp_path / "out"
    monkeypatch.setenv("GPC_VERIFY_OUT", "")
    assert O.default_output_dir() == tmp_path / "cache" / "gpc-verify"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert O.default_output_dir() == Path.home() / ".cache" / "gpc-verify"


def test_a_destination_is_refused_by_its_option_unless_it_is_a_new_file(tmp_path: Path) -> None:
    old = tmp_path / "old.json"
    old.write_text("old")
    assert O.check_destination(tmp_path / "new.json", "--out") == tmp_path / "new.json"
    assert O.check_destination(old, "--out", force=True) == old
    with pytest.raises(SpecError, match=r"^--out: .*old.json exists; choose a new file name or pass --force"):
        O.check_destination(old, "--out")
    with pytest.raises(SpecError, match=r"^--out: .* is a directory; give a file name"):
        O.check_destination(tmp_path, "--out")
    link = tmp_path / "link.json"
    link.symlink_to(tmp_path / "elsewhere.json")
    with pytest.raises(SpecError, match=r"^--out: .*link.json is a symbolic link"):
        O.check_destination(link, "--out", force=True)
    with pytest.raises(O.OutputError, match=r"^--out: directory .*missing does not exist"):
        O.check_destination(tmp_path / "missing" / "x.json", "--out")


def test_write_atomic_writes_text_and_bytes_and_never_replaces_without_force(tmp_path: Path) -> None:
    p = tmp_path / "a.txt"
    assert O.write_atomic(p, "ä text", "--out") == p and p.read_text(encoding="utf-8") == "ä text"
    with pytest.raises(SpecError, match=r"^--out: .*a.txt exists"):
        O.write_atomic(p, "new", "--out")
    assert p.read_text(encoding="utf-8") == "ä text"
    O.write_atomic(p, b"\x00bytes", "--out", force=True)
    assert p.read_bytes() == b"\x00bytes"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.txt"]   # no temporary file is left


def test_a_directory_destination_refuses_a_taken_name_or_a_file(tmp_path: Path) -> None:
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "b.txt").write_text("x")
    assert O.check_directory_destination(tmp_path / "taken", ("a.txt",), "--dir") == tmp_path / "taken"
    assert O.check_directory_destination(tmp_path / "fresh" / "sub", ("a.txt",), "--dir") == \
        tmp_path / "fresh" / "sub"
    with pytest.raises(SpecError, match=r"^--dir: .*taken/b.txt exists; choose a new directory"):
        O.check_directory_destination(tmp_path / "taken", ("a.txt", "b.txt"), "--dir")
    with pytest.raises(SpecError, match=r"^--dir: .*b.txt exists and is not a directory"):
        O.check_directory_destination(tmp_path / "taken" / "b.txt", ("a.txt",), "--dir")


def test_write_files_atomic_links_every_file_or_leaves_nothing(tmp_path: Path) -> None:
    def both(d: Path) -> None:
        (d / "a.txt").write_text("A")
        (d / "b.txt").write_text("B")

    out = tmp_path / "ok"
    assert O.write_files_atomic(out, ("a.txt", "b.txt"), both, "--dir") == [out / "a.txt", out / "b.txt"]
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "b.txt"]
    assert (out / "b.txt").read_text() == "B"

    def one(d: Path) -> None:            # b.txt is never written: a.txt must not be left either
        (d / "a.txt").write_text("A")

    bad = tmp_path / "bad"
    with pytest.raises(O.OutputError, match=r"^--dir: cannot write into .*bad.*no file was left"):
        O.write_files_atomic(bad, ("a.txt", "b.txt"), one, "--dir")
    assert not bad.exists()


def test_guarded_main_turns_interrupts_and_output_errors_into_exit_codes(capsys: pytest.CaptureFixture[str]
                                                                       ) -> None:
    def interrupted() -> int:
        raise KeyboardInterrupt

    def unwritable() -> int:
        raise O.OutputError("--out: directory d does not exist")

    def oserror() -> int:
        raise PermissionError(13, "Permission denied", "/x/y")

    assert O.guarded_main(lambda: 0) == 0
    assert O.guarded_main(interrupted) == 130
    assert "interrupted" in capsys.readouterr().err
    assert O.guarded_main(unwritable) == 1
    assert "error: --out: directory d does not exist" in capsys.readouterr().err
    assert O.guarded_main(oserror) == 1
    assert "could not complete: Permission denied (/x/y)" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# the solver log: descriptions, summaries and counting once per capture
# --------------------------------------------------------------------------------------------

def test_a_solver_is_described_by_name_version_and_status() -> None:
    assert solverlog.describe(None) is None and solverlog.describe({}) is None
    schur = solverlog.describe({"solver": "schur"})
    assert schur is not None and schur["name"] == "schur" and schur["status"] == "solved"
    assert schur["version"].startswith("scipy ")
    sdp = solverlog.describe({"name": "CLARABEL", "status": "optimal_inaccurate"})
    assert sdp is not None and sdp["status"] == "optimal_inaccurate"
    assert sdp["version"].startswith("cvxpy ") and ", clarabel " in sdp["version"]
    assert solverlog.solver_version("hand-made") == "unknown"


def test_several_runs_are_summarized_with_their_status_counts() -> None:
    run = {"name": "a", "version": "v1", "status": "optimal"}
    assert solverlog.summarize([]) is None
    assert solverlog.summarize([run]) == {"name": "a", "version": "v1", "status": "optimal", "runs": 1}
    two = solverlog.summarize([run, run])
    assert two is not None and two["status"] == "optimal x 2" and two["runs"] == 2
    three = solverlog.summarize([run, run, {**run, "status": "infeasible"}])
    assert three is not None and three["status"] == "optimal x 2, infeasible x 1"
    mixed = solverlog.summarize([run, {**run, "status": "infeasible"}, run, {"name": "b", "version": "v2",
                                                                             "status": "infeasible"}])
    assert mixed == {"name": "a; b", "version": "v1; v2", "status": "optimal x 2, infeasible x 2", "runs": 4}


def test_a_cached_computation_counts_once_per_capture() -> None:
    solverlog.record({"name": "schur"})                    # no capture open: nothing is kept
    cache: dict = {}

    def solve() -> int:
        solverlog.record({"name": "schur"})
        return 7

    with solverlog.capture() as outer:
        with solverlog.capture() as inner:
            assert solverlog.cached(cache, "k", solve) == 7
            assert solverlog.cached(cache, "k", solve) == 7    # a hit in the same capture: not again
        assert [r["name"] for r in inner] == ["schur"] and len(outer) == 1
    with solverlog.capture() as later:
        assert solverlog.cached(cache, "k", solve) == 7        # a hit in a new capture names the run
    assert [r["name"] for r in later] == ["schur"]
