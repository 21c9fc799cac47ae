"""Rendering the report: the HTML page from the report data, and writing the pair atomically.

:func:`render_html` renders ``templates/report.html.j2`` (its sections from
:data:`gpc_verify.report.sections.SECTIONS`) with the filters of :mod:`gpc_verify.report.htmlfilters`;
:func:`render_report` validates the data and writes ``index.html`` and ``report.json`` (with the
counterexample specs and the proof graphs' SVG files they name) whole or not at all, with
SIGINT/SIGTERM/SIGHUP held while the files are moved into place.

The HTML is one self-contained file: inline CSS and SVG, math as MathML converted offline with
``latex2mathml`` (browsers render it natively), no script or style loaded from anywhere.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup

from gpc_verify.claims.registry import registry
from gpc_verify.report import findings as _findings
from gpc_verify.report.assemble import REPRO_VERDICTS, VERDICTS, validate_report_data
from gpc_verify.report.htmlfilters import (
    VERDICT_MARKS,
    compact,
    fmt_num,
    inline_kv,
    inline_svg,
    is_flat_mapping,
    is_matrix,
    is_records,
    is_scalar,
    mathml,
    matrix_mathml,
    obligation_anchor,
    record_columns,
    solver_label,
    to_json_text,
    verdict_class,
)
from gpc_verify.report.sections import page_sections, template_dirs

RECONSTRUCTION_NOTICE = ("Fig. 1 is not in the paper's source; the topologies used are a documented "
                         "reconstruction.")

TEMPLATE_DIR = Path(__file__).resolve().parent / "templates"


def _environment() -> jinja2.Environment:
    folders = [str(TEMPLATE_DIR), *(str(d) for d in template_dirs())]
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(folders),
                             autoescape=jinja2.select_autoescape(["html", "j2", "html.j2"], default=True),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    from gpc_verify.report.evidence_view import compact_spec_text, evidence_rows, value_text

    env.filters.update(mathml=mathml, svg=inline_svg, num=fmt_num, solver=solver_label, json=to_json_text,
                       compact=compact, matrix=matrix_mathml, anchor=obligation_anchor, vclass=verdict_class,
                       inline_kv=inline_kv, columns=record_columns,
                       evrows=lambda obj, skip=(): list(evidence_rows(obj, skip)),
                       sevword=lambda s: _findings.SEVERITY_WORDS.get(s, s), vtext=value_text,
                       spec_text=compact_spec_text)
    env.tests.update(matrix=is_matrix, scalar=is_scalar, flat_mapping=is_flat_mapping, records=is_records,
                     startswith=lambda s, prefix: str(s).startswith(prefix))
    env.globals.update(THEOREMS=registry().theorem_keys, THEOREM_LABELS=registry().labels, VERDICTS=VERDICTS,
                       REPRO_VERDICTS=REPRO_VERDICTS, MARKS=VERDICT_MARKS,
                       RECONSTRUCTION_NOTICE=RECONSTRUCTION_NOTICE, SEVERITIES=_findings.SEVERITIES,
                       SHAPES=_shapes())
    return env


def _shapes() -> dict[str, str]:
    from gpc_verify.report.proofgraph import SHAPES

    return SHAPES


def figure_numbers(data: dict[str, Any]) -> dict[str, int]:
    """The number of every figure of the page, by its HTML id, in the order the page shows them:
    the findings' figures, the proof graphs, the Section V figures, the user specs' figures."""
    ids = [f"fig-{x['id']}" for f in data["findings"] for x in f.get("figures", [])]
    ids += [graph_id(g) for g in data["graphs"]]
    ids += [f"fig-{x['id']}" for x in data["reproduction"].get("figures", [])]
    ids += [f"fig-{x['id']}" for s in data["specs"] for x in s.get("figures", [])]
    return {fid: n for n, fid in enumerate(ids, start=1)}


def graph_id(graph: dict[str, Any]) -> str:
    """The HTML id of a proof graph's figure (reports written before graphs were split by part
    have one graph per theorem and no ``id``)."""
    return str(graph.get("id") or f"graph-{graph['theorem']}")


def render_html(data: dict[str, Any]) -> str:
    """The HTML text of the report (no validation, no writing): ``templates/report.html.j2`` with
    the sections of :data:`gpc_verify.report.sections.SECTIONS`, in their order."""
    by_theorem = {t: [e for e in data["ledger"] if e["theorem"] == t] for t in registry().theorem_keys}
    graph_of = {i: graph_id(g) for g in data["graphs"] for i in g.get("own", g["nodes"])}
    return _environment().get_template("report.html.j2").render(d=data, by_theorem=by_theorem,
                                                                 sections=page_sections(), css=_css(),
                                                                 fig_no=figure_numbers(data), graph_of=graph_of)


def _css() -> Markup:
    """The style sheet, without comments and indentation (it is inlined in every report)."""
    text = (TEMPLATE_DIR / "report.css").read_text(encoding="utf-8")
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.DOTALL)
    text = re.sub(r"\s*\n\s*", "\n", text)
    text = re.sub(r"\s*([{};,])\s*", r"\1", text)
    return Markup(text.strip())


# --------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------


def render_report(data: dict[str, Any], out_dir: Path) -> tuple[Path, Path]:
    """Validate ``data``, render it, and write ``out_dir/index.html`` and ``out_dir/report.json``
    (with the counterexample specs and the proof graphs' standalone SVG files they name).

    Both files are rendered completely in memory first, written to temporary files in ``out_dir``,
    fsynced and moved into place with :func:`os.replace`; if anything fails, the previous pair of
    files is left (or put back) as it was and no temporary file is left behind.

    Parameters
    ----------
    data : dict
        The report data (see :func:`collect_report_data`); ``report.json`` is exactly this.
    out_dir : Path
        Output directory, created if missing.

    Returns
    -------
    (Path, Path)
        Paths of ``index.html`` and ``report.json``.

    Raises
    ------
    jsonschema.ValidationError, ValueError
        ``data`` is not a valid report (a bug: nothing is written).
    OSError
        The directory cannot be created or written.
    """
    validate_report_data(data)
    json_text = json.dumps(data, indent=1, ensure_ascii=False, allow_nan=False) + "\n"
    html_text = render_html(data)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    html_path, json_path = out_dir / "index.html", out_dir / "report.json"
    render_spec_files(data, out_dir)  # before the pair that names them
    render_graph_files(data, out_dir)
    _atomic_write_pair([(json_path, json_text), (html_path, html_text)])
    return html_path, json_path


def render_spec_files(data: dict[str, Any], out_dir: Path) -> list[Path]:
    """Write the counterexample specs the reproduction commands name (``data["spec_files"]``,
    paths relative to ``out_dir``); refuses any path that would leave ``out_dir``."""
    written = []
    root = Path(out_dir).resolve()
    for f in data.get("spec_files", []):
        target = (root / f["path"]).resolve()
        if root not in target.parents:
            raise ValueError(f"spec file {f['path']!r} would be written outside {out_dir}")
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(f["toml"], encoding="utf-8")
        written.append(target)
    return written


_GRAPH_FILE = re.compile(r"[A-Za-z0-9_-]+\.svg")


def render_graph_files(data: dict[str, Any], out_dir: Path) -> list[Path]:
    """Write every proof graph as a standalone SVG file beside ``index.html`` (its ``file``, a
    plain file name), each written whole or not at all; the report links to them."""
    from gpc_verify.report.proofgraph import standalone_svg

    written = []
    for g in data.get("graphs", []):
        name = g.get("file")
        if not name:
            continue
        if not _GRAPH_FILE.fullmatch(name):
            raise ValueError(f"graph file name {name!r} is not a plain .svg file name")
        _atomic_write_pair([(Path(out_dir) / name, standalone_svg(g))])
        written.append(Path(out_dir) / name)
    return written


def _atomic_write_pair(files: list[tuple[Path, str]]) -> None:
    """Write several files so that either all are replaced or none is."""
    temps: list[Path] = []
    backups: dict[Path, Path] = {}
    replaced: list[Path] = []
    mode = 0o666 & ~_umask()  # what open() would have given; mkstemp's files are 0600
    try:
        for path, text in files:
            fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            temps.append(Path(tmp_name))
            os.fchmod(fd, mode)
            with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
        for path, _ in files:
            if path.exists():
                backup = path.parent / f".{path.name}.{os.getpid()}.bak"
                with contextlib.suppress(FileNotFoundError):
                    backup.unlink()
                os.link(path, backup)
                backups[path] = backup
        # SIGINT, SIGTERM and SIGHUP wait until every file is in place (a signal between two
        # renames would leave a new report.json next to an old index.html); they are delivered
        # right after, and the pair is then consistent
        with _signals_held():
            for (path, _), tmp in zip(files, temps):
                os.replace(tmp, path)
                replaced.append(path)
        _fsync_dir(files[0][0].parent)
    except BaseException:
        for path in replaced:  # roll back: put the previous version back in place
            if path in backups:
                os.replace(backups.pop(path), path)
        raise
    finally:
        for tmp in temps:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        for backup in backups.values():
            with contextlib.suppress(FileNotFoundError):
                backup.unlink()


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Defer SIGINT, SIGTERM and SIGHUP for the duration (main thread); a no-op elsewhere.

    A Python-level handler records each signal and the previous handlers see it once the block
    ends. A signal mask would not do: a process-directed signal is delivered to any thread that
    does not block it (a Dask or solver thread), and Python then runs the handler in the main
    thread at once, in the middle of the block.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    names = ("SIGINT", "SIGTERM", "SIGHUP")
    held = [getattr(signal, n) for n in names if hasattr(signal, n)]
    pending: list[int] = []

    def defer(signum: int, frame: Any) -> None:
        pending.append(signum)

    old = {sig: signal.signal(sig, defer) for sig in held}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        for sig in dict.fromkeys(pending):
            signal.raise_signal(sig)


def _umask() -> int:
    current = os.umask(0o022)
    os.umask(current)
    return current


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def check_writable(out_dir: Path) -> None:
    """Raise :class:`OSError` unless ``out_dir`` exists (or can be created) and accepts files."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not out_dir.is_dir():
        raise NotADirectoryError(f"{out_dir} is not a directory")
    fd, tmp = tempfile.mkstemp(dir=out_dir, prefix=".write-test.", suffix=".tmp")
    os.close(fd)
    os.unlink(tmp)
