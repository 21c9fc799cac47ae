"""``gpc-verify report SPEC`` reuses the paper's results of an earlier report.json.

The paper's report is the session's (``default_report`` in ``conftest.py``: the shared ci ledger
run, written once per session). Every test here makes any ledger run, reproduction or drawing of
the findings' figures fail, so a report that re-ran them would fail the test.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest

from gpc_verify.claims import ledger
from gpc_verify.cli.main import main
from gpc_verify.report import html as report
from gpc_verify.report import reproduce as reproduce_module

from .conftest import SMALL_SPEC


def _no_run(*args: Any, **kwargs: Any) -> Any:
    raise AssertionError("the paper's results were computed again although a report.json was given")


@pytest.fixture()
def nothing_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(ledger, "run_ledger", _no_run)
    monkeypatch.setattr(reproduce_module, "reproduce", _no_run)
    monkeypatch.setattr(report, "attach_finding_figures", _no_run)


def _setup(default_report: dict[str, Any], tmp_path: Path, where: str = "out") -> tuple[Path, Path, dict[str, Any]]:
    out = tmp_path / "out"
    out.mkdir()
    paper = tmp_path / where / "report.json"
    paper.parent.mkdir(exist_ok=True)
    shutil.copy(default_report["json"], paper)
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL_SPEC)
    return out, spec, json.loads(paper.read_text(encoding="utf-8"))


def test_report_spec_reuses_the_report_json_in_the_output_dir(default_report: dict[str, Any], tmp_path: Path,
                                                               nothing_runs: None,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    out, spec, paper = _setup(default_report, tmp_path)
    assert main(["report", str(spec), "--out", str(out), "--seed", str(paper["meta"]["seed"])]) == 0
    err = capsys.readouterr().err
    assert f"reusing the paper's results of {out / 'report.json'}" in err and "not run again" in err
    data = json.loads((out / "report.json").read_text(encoding="utf-8"))
    report.validate_report_data(data)
    assert data["ledger"] == paper["ledger"] and data["reproduction"] == paper["reproduction"]
    assert [f["figures"] for f in data["findings"]] == [f["figures"] for f in paper["findings"]]
    reused = data["meta"]["reused"]
    assert reused["from"] == str(out / "report.json") and reused["matches_this_run"] and reused["problem"] is None
    assert "ledger" in reused["parts"] and reused["generated"] == paper["meta"]["generated"]
    # the spec's entry: the check verdicts, its figures and its certificates, from its own run
    (entry,) = data["specs"]
    assert entry["path"] == str(spec) and data["meta"]["spec_paths"] == [str(spec)]
    statuses = {g["property"]: g["status"] for g in entry["guarantees"]["guarantees"]}
    assert {"hypotheses", "consensus", "cost_bound"} <= set(statuses)
    assert "boundary" in entry["guarantees"]  # as `gpc-verify check --json` gives it (None when there is none)
    assert entry["figures"] and entry["simulation"] is not None
    assert any(r["source"] == "spec" for r in data["certificates"])
    assert "specs" in (out / "index.html").read_text(encoding="utf-8")


def test_report_from_names_a_mismatching_report_and_takes_its_profile_and_seed(
        default_report: dict[str, Any], tmp_path: Path, nothing_runs: None,
        capsys: pytest.CaptureFixture[str]) -> None:
    out, spec, paper = _setup(default_report, tmp_path, where="elsewhere")
    source = tmp_path / "elsewhere" / "report.json"
    other_seed = paper["meta"]["seed"] + 1
    assert main(["report", str(spec), "--out", str(out), "--from", str(source), "--seed", str(other_seed)]) == 0
    err = capsys.readouterr().err
    assert f"reusing the paper's results of {source}" in err
    assert f"seed {paper['meta']['seed']}, not {other_seed}" in err
    data = json.loads((out / "report.json").read_text(encoding="utf-8"))
    report.validate_report_data(data)
    assert data["meta"]["seed"] == paper["meta"]["seed"]  # the seed of the ledger shown, not the one asked for
    assert data["meta"]["reused"]["matches_this_run"] is False and "seed" in data["meta"]["reused"]["problem"]


def test_report_spec_runs_the_ledger_when_no_report_json_matches(default_report: dict[str, Any], tmp_path: Path,
                                                                  nothing_runs: None,
                                                                  monkeypatch: pytest.MonkeyPatch,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    out, spec, paper = _setup(default_report, tmp_path)
    monkeypatch.chdir(tmp_path)  # no reports/report.json here
    before = (out / "report.json").read_bytes()
    # another seed: the report.json in the output dir does not stand for this run, so the ledger runs
    # (one worker: the ledger would run in this process, where its stand-in stops it)
    assert main(["report", str(spec), "--out", str(out), "--seed", str(paper["meta"]["seed"] + 1),
                 "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert "does not match this run" in err and "running the ledger" in err
    assert (out / "report.json").read_bytes() == before  # nothing written when the report fails
    # --rerun asks for the run even when the report.json matches; a bad --from is bad input
    assert main(["report", str(spec), "--out", str(out), "--rerun", "--seed", str(paper["meta"]["seed"]),
                 "--workers", "1"]) == 1
    assert "reusing" not in capsys.readouterr().err
    assert main(["report", str(spec), "--out", str(out), "--from", str(tmp_path / "none.json")]) == 2
    assert "--from" in capsys.readouterr().err
