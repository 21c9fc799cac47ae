"""The JSON outputs keep their shape: keys, texts and flags that readers and machines rely on.

report.json is the machine twin of the verification report: a tool reading a verdict's evidence, a
finding's severity or the referee data finds it under the same key path with the same text (its
numbers aside) as long as the suite's behaviour does not change on purpose. Each stored shape
(``tests/fixtures/*.shape.json``, see ``tests/snapshot.py``) was reviewed when written; after a
deliberate change, rewrite it with ``GPC_UPDATE_SHAPES=1`` and review the diff.
"""

from __future__ import annotations

import html.parser
import json
import re
from pathlib import Path
from typing import Any

import pytest

from .snapshot import UPDATE_ENV, compare, compare_numbers, flatten, mask, numbers, tree, words

FIXTURES = Path(__file__).parent / "fixtures"

REPORT_VOLATILE = frozenset({"$.provenance", "$.referee.made.commit"})
"""What differs between two runs of the same code beyond what :func:`mask` hides (dates, numbers):
the machine and versions, the commit."""


def test_mask_hides_numbers_and_paths_but_keeps_names() -> None:
    assert mask("T1.eq19 failed at 3 of 10 switches (margin -1.5e-03)") == \
        "T1.eq19 failed at # of # switches (margin #)"
    assert mask("x_2 and K_u, /tmp/pytest-of-u/run0/small.toml") == "x_2 and K_u, <path>"
    assert mask("within 1e-9") == "within #"
    assert mask("made 2026-12-20T07:12:33+00:00 and 2026-12-21 06:00") == "made <date> and <date>"
    assert mask("J = 1.25 and then some… (40 more characters)") == "J = … (cut)"
    assert mask("no number before the cut… (40 more characters)") == "no number before the cut… (cut)"
    assert mask("RA <= 0; tol = 1e-8; passes within tolerance only: the inequality itself fails by 3.28e-15, within "
                "the tolerance 2e-08 (an exact check of this value would fail)") == "RA <= #; tol = #"
    # Clarabel's status for an infeasible instance near the boundary differs between BLAS kernels
    assert mask("CLARABEL (solved x 4, infeasible x 2, infeasible_inaccurate x 1; cvxpy 1.9) · 1 s") == \
        mask("CLARABEL (solved x 4, infeasible x 3; cvxpy 1.9) · 1 s") == "CLARABEL (<solver statuses>; cvxpy #) · # s"
    assert mask("the solver said infeasible (no design)") == "the solver said infeasible (no design)"


def test_shape_keys_lists_by_id_and_leaves_by_type() -> None:
    value = {"a": [{"id": "T1", "ok": True, "n": 3}, {"id": "T2", "ok": None, "n": 0.5}], "t": [0.0, 1, 2.5],
             "b": [[1, 2], "x 2"], "e": [], "0.5": "z"}
    assert flatten(tree(value)) == {"$.a[T1].id": "T1", "$.a[T1].ok": True, "$.a[T1].n": "int", "$.a[T2].id": "T2",
                                    "$.a[T2].ok": None, "$.a[T2].n": "float", "$.t": "[numbers]",
                                    "$.b[0]": "[numbers]", "$.b[1]": "x #", "$.e": "[]", "$.#": "z"}
    assert tree(value, skip=frozenset({"$.a", "$.b[1]"})) == {"t": "[numbers]", "b": {"[0]": "[numbers]"}, "e": "[]",
                                                             "#": "z"}
    assert tree("<svg>" + "x" * 2000).startswith("sha256:")
    assert tree({"within tolerance only": [1], "k": 1}) == {"k": "int"}
    assert tree({"cases": 17, "failures": 0, "n": 3}) == {"cases": 17, "failures": 0, "n": "int"}
    assert tree({"solver": {"status": "optimal x 2, infeasible_inaccurate x 1", "runs": 3}, "status": "refuted"}) == \
        {"solver": {"status": "<solver statuses>", "runs": "int"}, "status": "refuted"}


def test_numbers_are_compared_within_tolerance_and_long_lists_summarized(tmp_path: Path,
                                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(UPDATE_ENV, raising=False)
    value = {"J": 2.0, "r": 1e-15, "t": list(range(60)), "ok": True}
    got = numbers(value)
    assert got == {"$.J": 2.0, "$.r": 1e-15, "$.t.first": 0.0, "$.t.last": 59.0, "$.t.min": 0.0, "$.t.max": 59.0}
    stored = tmp_path / "n.numbers.json"
    stored.write_text(json.dumps(got))
    assert compare_numbers({**got, "$.J": 2.0 * (1 + 1e-6), "$.r": -3e-15}, stored, 1e-5, 1e-8) == []
    assert compare_numbers({**got, "$.J": 2.0 * (1 + 1e-4)}, stored, 1e-5, 1e-8) == [
        f"changed $.J: 2.0 -> {2.0 * (1 + 1e-4)!r}"]
    assert compare_numbers({"$.J": 2.0}, stored, 1e-5, 1e-8)[0] == "missing $.r"


def test_compare_names_missing_new_and_changed_paths(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(UPDATE_ENV, raising=False)
    stored = tmp_path / "s.shape.json"
    stored.write_text(json.dumps({"a": "x", "b": True, "l": {"[T1]": "int"}}))
    assert compare({"a": "x", "b": True, "l": {"[T1]": "int"}}, stored) == []
    assert compare({"a": "y", "c": 1, "l": {"[T2]": "int"}}, stored) == [
        "missing $.b: True", "missing $.l[T1]: 'int'", "new $.c: 1", "new $.l[T2]: 'int'", "changed $.a: 'x' -> 'y'"]


def _check(current: Any, name: str) -> None:
    diffs = compare(current, FIXTURES / f"{name}.shape.json")
    assert not diffs, f"{name}: the output's shape changed ({len(diffs)} lines shown):\n" + "\n".join(diffs)


@pytest.fixture(scope="module")
def report_data(report_run: dict[str, Any]) -> dict[str, Any]:
    """The session's report.json, as a machine (and the referee command) reads it."""
    return json.loads(Path(report_run["json"]).read_text(encoding="utf-8"))


def test_report_json_keeps_its_shape(report_data: dict[str, Any]) -> None:
    """report.json of the ci ledger, Section V and two user specs (one simulated, one without a
    design): every obligation's evidence, every finding, the referee data, the proof graphs."""
    _check(tree(report_data, skip=REPORT_VOLATILE), "report")


REPORT_RTOL, REPORT_ATOL = 1e-3, 1e-7
"""report.json's numbers are pinned to 3 significant digits, or within 1e-7 absolute: its values at
round-off scale (residuals of exact identities, 1e-15) and the stopping points of the LMI solver
(within its tolerance, 1e-8) lie inside the absolute part; a changed formula, constant or case
moves a number by far more. Checked by building the report with other BLAS kernels and SIMD
paths (OpenBLAS core types Prescott, SandyBridge and Zen, numpy without AVX2/FMA, two BLAS
threads): apart from :data:`VOLATILE_NUMBERS`, no number moved by more than this."""

VOLATILE_NUMBERS: dict[str, str] = {
    "*.seconds": "how long an obligation ran",
    "$.meta.run_seconds": "how long the report took",
    "*.precision_digits": "the digits at which a certificate's rounded matrix first passes its exact check: the "
                          "search stops on the last bits of the floating solution it rounds",
    "$.ledger[T1.traj.vdot-identity].evidence.details.parts.*.t":
        "the time of the largest residual of an identity that holds exactly: a maximum over round-off",
    "$.ledger[T1.eq19].evidence.details.runs[3].*": "the pair with the largest sup-minus-final gap of a run whose "
                                                    "gaps are all round-off (1e-15): a choice among ties",
    "$.ledger[R1.small-gamma].evidence.details.parts.stored counterexamples re-run under the repair.details.runs[4]"
    ".envelope_trend": "the trend fitted to a disagreement already at 1e-18: the fit of round-off",
    "*at eps=# solution*": "an eigenvalue at the LMI solver's stopping point, on the boundary of its feasible set",
}
"""Numbers of report.json left out of the comparison (``*`` stands for any text), each with why it
differs between machines for the same code."""


_VOLATILE_RX = {pattern: re.compile(".*".join(map(re.escape, pattern.split("*")))) for pattern in VOLATILE_NUMBERS}


def _volatile(path: str) -> bool:
    return any(rx.fullmatch(path) for rx in _VOLATILE_RX.values())


def _report_numbers(report_data: dict[str, Any]) -> dict[str, float]:
    """Every number of report.json, its provenance (machine, versions, run time) aside."""
    return numbers({k: v for k, v in report_data.items() if k != "provenance"})


def test_report_json_keeps_its_numbers(report_data: dict[str, Any]) -> None:
    """Every number of report.json (evidence, thresholds, counterexamples, the referee data), to
    :data:`REPORT_RTOL`: a result the report states does not change unless the suite does."""
    current = {p: v for p, v in _report_numbers(report_data).items() if not _volatile(p)}
    diffs = compare_numbers(current, FIXTURES / "report.numbers.json", REPORT_RTOL, REPORT_ATOL)
    assert not diffs, f"report.json's numbers changed beyond rtol {REPORT_RTOL:g}, atol {REPORT_ATOL:g}:\n" + \
        "\n".join(diffs)


def test_volatile_numbers_name_paths_of_the_report(report_data: dict[str, Any]) -> None:
    """Each volatile pattern still matches a number of report.json, and leaves the rest pinned."""
    paths = list(_report_numbers(report_data))
    for pattern, rx in _VOLATILE_RX.items():
        assert any(rx.fullmatch(p) for p in paths), f"{pattern} matches no number of report.json"
    assert sum(map(_volatile, paths)) < len(paths) // 10


def _lines(text: str) -> dict[str, Any]:
    return tree({"lines": [line for line in text.splitlines() if line.strip()]})


def test_referee_reports_keep_their_text(report_data: dict[str, Any]) -> None:
    """The referee report an editor sends, Markdown and LaTeX, line by line (numbers masked): a
    changed sentence, a lost issue or a reordered section shows here."""
    from gpc_verify.report.referee_render import referee_latex, referee_markdown

    commit = re.compile(r"commit \S+")          # the date is masked with the numbers
    _check(_lines(commit.sub("commit <run>", referee_markdown(report_data))), "referee_md")
    # LaTeX's line-break hints inside paths and commands are typesetting, not text
    _check(_lines(commit.sub("commit <run>", referee_latex(report_data).replace("\\allowbreak{}", ""))),
           "referee_tex")


class _Text(html.parser.HTMLParser):
    """The visible text of an HTML page, one piece per line (scripts, styles and SVG left out:
    the figures are pinned by report.json's shape and the figures' tests)."""

    def __init__(self) -> None:
        super().__init__()
        self.parts: list[str] = []
        self._hidden = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag in ("script", "style", "svg"):
            self._hidden += 1

    def handle_endtag(self, tag: str) -> None:
        if tag in ("script", "style", "svg"):
            self._hidden -= 1

    def handle_data(self, data: str) -> None:
        if not self._hidden and data.strip():
            self.parts.append(" ".join(data.split()))


def test_html_report_keeps_its_text(report_run: dict[str, Any]) -> None:
    """The HTML report's visible text (numbers masked), its provenance section aside: what a
    reviewer reads, in its order."""
    page = Path(report_run["html"]).read_text(encoding="utf-8")
    # the provenance section and the meta line under the title describe the machine, the
    # install and the run (date, commit, versions, run time), not what the suite found
    start = page.index('<section id="provenance">')
    page = page[:start] + page[page.index("</section>", start):]
    page = re.sub(r'<p class="meta">.*?</p>', "", page, count=1, flags=re.S)
    parser = _Text()
    parser.feed(page)
    _check(_lines("\n".join(parser.parts)), "report_html")


COMMANDS = {
    "design_theorem1": ["design", "example:example1", "--json"],
    "design_given": ["design", "example:example1_published", "--json"],
    "design_corollary1": ["design", "counterexample:corollary1_jstar", "--json"],
    "design_theorem2": ["design", "counterexample:theorem2_consensus", "--json"],
    "design_corollary2": ["design", "counterexample:corollary2_jstar", "--json"],
    "simulate_example1": ["simulate", "example:example1", "--json"],
    # exit 1: Example 1's consensus under the reset rule is not guaranteed
    "check_example1": ["check", "example:example1", "--json"],
    "boundary_gamma": ["boundary", "counterexample:consensus_resets", "--parameter", "gamma", "--json"],
}
"""One ``--json`` output per design method (Theorem 1, the audit of given gains, Corollary 1,
Theorem 2, Corollary 2), a simulation, a user's check and a boundary search: what a script
reading the command's output gets."""


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_command_json_keeps_its_shape(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    from gpc_verify.cli.main import main

    assert main(COMMANDS[name]) == (1 if name == "check_example1" else 0)
    out = json.loads(capsys.readouterr().out)
    _check(tree(out), name)
    if name in PINNED_NUMBERS:
        diffs = compare_numbers(numbers(out), FIXTURES / f"{name}.numbers.json", RTOL, ATOL)
        assert not diffs, f"{name}: numbers changed beyond rtol {RTOL:g}, atol {ATOL:g}:\n" + "\n".join(diffs)


RTOL, ATOL = 1e-5, 1e-8
"""The numbers of an output are pinned to 5 significant digits (a value at round-off scale, such
as a Riccati residual of 1e-15, within the absolute 1e-8): far above what another CPU or BLAS
changes in a well-conditioned computation, far below what a changed formula changes."""

PINNED_NUMBERS = frozenset({"design_theorem1", "design_theorem2", "simulate_example1", "check_example1",
                            "boundary_gamma"})
"""The outputs whose numbers are unique: the stabilizing solutions of Riccati equations, a
simulation, a bisection. The LMI designs (Corollaries, the audit's certificate search) are left
out: an interior-point solver may stop at another point of a flat optimum on another machine."""


CONSOLE = {
    "console_design_theorem1": ["design", "example:example1"],
    "console_design_given": ["design", "example:example1_published"],
    "console_simulate_example1": ["simulate", "example:example1"],
    "console_check_example1": ["check", "example:example1"],
    "console_boundary_gamma": ["boundary", "counterexample:consensus_resets", "--parameter", "gamma"],
    "console_falsify": ["falsify", "jx_le_jstar", "--budget", "8"],
    "console_falsify_list": ["falsify", "--list"],
    "console_help": ["--help"],
    "console_help_check": ["check", "--help"],
    "console_help_design": ["design", "--help"],
}
"""What the commands print for a user to read: tables, verdict lines, guarantees, help."""


@pytest.mark.parametrize("name", sorted(CONSOLE))
def test_console_output_keeps_its_words(name: str, capsys: pytest.CaptureFixture[str],
                                        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from gpc_verify.cli.main import main

    monkeypatch.setenv("COLUMNS", "100")     # argparse wraps help at the terminal's width
    monkeypatch.setenv("GPC_VERIFY_OUT", str(tmp_path))
    try:
        code = main(CONSOLE[name])
    except SystemExit as exc:                # --help exits through argparse
        code = exc.code
    out = capsys.readouterr().out
    assert code in (0, 1), out
    _check(words(out), name)
