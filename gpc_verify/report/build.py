"""The ``gpc-verify report`` command: collect, assemble, render, with a progress bar.

:func:`main_report` checks the output directory, finds an earlier report to reuse
(:func:`gpc_verify.report.collect.find_paper_results`), runs
:func:`gpc_verify.report.collect.collect_report_data` with a progress bar on a terminal and writes
the pair with :func:`gpc_verify.report.render.render_report`: exit code 0 whenever the report was
produced (whatever the verdicts), 2 for a bad spec file, 1 when the report could not be produced
for any other reason (the reason printed, no traceback). :func:`run_for_referee` is the new run
behind ``gpc-verify referee``.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TextIO

from gpc_verify.report.assemble import VERDICTS
from gpc_verify.report.collect import NullProgress, Progress, collect_report_data, find_paper_results
from gpc_verify.report.render import check_writable, render_report, render_spec_files

# --------------------------------------------------------------------------------------
# CLI entry
# --------------------------------------------------------------------------------------


@contextlib.contextmanager
def _console_progress(enabled: bool) -> Iterator[Progress]:
    if not enabled:
        yield NullProgress()
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )
    from rich.progress import Progress as RichBar

    with RichBar(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                 TimeElapsedColumn(), transient=False) as bar:
        sink = _RichSink(bar)
        yield sink
        sink.close()


class _RichSink:
    """Progress sink over a ``rich.progress.Progress``: one line per stage."""

    def __init__(self, bar: Any) -> None:
        self._bar = bar
        self._task: Any = None
        self._name = ""

    def stage(self, name: str, total: int | None = None) -> None:
        self.close()
        self._name = name
        self._task = self._bar.add_task(name, total=total)

    def step(self, item: str) -> None:
        if self._task is not None:
            self._bar.update(self._task, advance=1, description=f"{self._name}: {item}")

    def close(self) -> None:
        """Mark the current stage complete."""
        if self._task is not None:
            done = next(t.completed for t in self._bar.tasks if t.id == self._task)
            self._bar.update(self._task, total=max(done, 1), completed=max(done, 1),
                             description=self._name)


def run_for_referee(profile: str, seed: int, out_dir: Path | None, stream: TextIO) -> dict[str, Any]:
    """A new run of the ledger and the Section V reproduction for ``gpc-verify referee``: its progress
    on ``stream`` (a bar on a terminal, plain lines otherwise), the counterexample spec files in
    ``out_dir`` (:func:`gpc_verify.report.referee.obtain_report`'s ``run``)."""
    from gpc_verify.report.referee import _Lines

    if stream.isatty():
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn
        from rich.progress import Progress as RichBar

        with RichBar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                     console=Console(file=stream)) as bar:
            sink = _RichSink(bar)
            data = collect_report_data(None, profile, seed, sink, out_dir=out_dir)
            sink.close()
    else:
        data = collect_report_data(None, profile, seed, _Lines(stream), out_dir=out_dir)
    if out_dir is not None:
        render_spec_files(data, out_dir)
    return data


def main_report(specs: Sequence[Path] | None, out_dir: Path, profile: str = "ci", seed: int = 20261214,
                *, echo: Callable[[str], None] | None = None, workers: int | None = None,
                scheduler: str | None = None, report_json: Path | None = None, rerun: bool = False) -> int:
    """Produce the report in ``out_dir``; the ``gpc-verify report`` command.

    Parameters
    ----------
    specs : sequence of Path or None
        User spec files.
    out_dir : Path
        Output directory (``index.html``, ``report.json``).
    profile : {"ci", "thorough"}
    seed : int
    workers, scheduler : optional
        The ledger's worker processes or a Dask scheduler address; by default the available cores
        (:func:`gpc_verify.claims.ledger.default_workers`; the serial run on one core).
    report_json : Path, optional
        ``--from``: reuse the paper's results of this report.json (:func:`find_paper_results`).
    rerun : bool
        ``--rerun``: run the ledger and the reproduction even when a matching report.json exists.
        Without specs (the paper's own report) they are always run unless ``--from`` is given;
        with specs, a matching ``out_dir/report.json`` or ``reports/report.json`` is reused.

    Returns
    -------
    int
        0 when the report was produced, whatever its verdicts; 2 when a spec file is bad input
        (``SpecError``, the message names the field; the CLI's convention); 1 when the report could
        not be produced for any other reason. The reason is printed on stderr, without a traceback.
    """
    from gpc_verify.core.errors import GpcError, SpecError

    say = echo or (lambda msg: print(msg))
    out_dir = Path(out_dir)
    try:
        check_writable(out_dir)  # fail before the long run, not after it
    except OSError as exc:
        _fail(f"cannot write the report to {out_dir}: {exc.strerror or exc}")
        return 1
    paper = None
    if report_json is not None or (specs and not rerun):
        try:
            paper = find_paper_results(out_dir, profile, seed, report_json=report_json)
        except SpecError as exc:
            _fail(str(exc))
            return 2
    if workers is None and scheduler is None and paper is None:
        from gpc_verify.claims.ledger import default_workers

        workers = default_workers()  # the ledger on the available cores (serial on one core)
    try:
        with _console_progress(sys.stdout.isatty()) as prog:
            data = collect_report_data(list(specs) if specs else None, profile, seed, prog, workers=workers,
                                       scheduler=scheduler, out_dir=out_dir, paper=paper)
        html_path, json_path = render_report(data, out_dir)
    except SpecError as exc:
        _fail(f"bad spec file: {exc}")
        return 2
    except GpcError as exc:
        _fail(str(exc))
        return 1
    except OSError as exc:
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        _fail(f"{exc.strerror or exc}{where}")
        return 1
    except Exception as exc:  # noqa: BLE001 - the CLI reports the reason, never a traceback
        _fail(f"internal error while building the report: {type(exc).__name__}: {exc}")
        return 1
    total = data["summary"]["counts"]["total"]
    say(f"report written: {html_path} and {json_path.name} "
        f"({', '.join(f'{total[v]} {v}' for v in VERDICTS)}; {len(data['findings'])} findings)")
    for v in data["verdicts"]:
        say(f"  {v['line']}")
    return 0


def _fail(reason: str) -> None:
    print(f"gpc-verify report: error: {reason}", file=sys.stderr)
