"""Figures redrawn from the suite's own runs (the paper's Figs. 2-7), as SVG and PNG.

Each figure function takes a :class:`gpc_verify.run.sim_result.SimResult` and returns a
:class:`Figure` holding the SVG text (inline-able in the HTML report) and a PNG byte string.
Captions name the paper's figure a plot redraws (Figs. 2-7); the topology reconstruction (Fig. 1
is not in the paper's source) is stated once by whoever shows a group of figures.

Long runs are thinned before plotting (:func:`thin`: the first and last sample, and the smallest
and largest value of every bucket), so an SVG stays a few tens of kilobytes while every peak,
jump and oscillation envelope of the run is still drawn.
"""

from __future__ import annotations

import io
import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

from gpc_verify.core.tolerances import SIMPLIFY_TOL

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib import ticker

MIN_FONT_PT = 8.0
"""Smallest text of any figure, in points at the figure's natural size: a figure is at most
7 inches wide, so it prints at its natural size on A4 or Letter and its text at >= 8 pt."""

plt.rcParams.update({"svg.fonttype": "none", "font.size": 9, "axes.grid": True, "grid.alpha": 0.3,
                     "svg.hashsalt": "gpc_verify", "font.family": "sans-serif",
                     "legend.fontsize": MIN_FONT_PT, "axes.titlesize": 9,
                     # one short font list, repeated on every label of the SVG
                     "font.sans-serif": ["DejaVu Sans", "Arial"]})


def _plain(v: float, _pos: Any = None) -> str:
    """A tick label in plain decimals (``0.05``, ``1.4``, ``2000``); powers of ten only for very
    small or very large magnitudes."""
    if v == 0:
        return "0"
    if 1e-3 <= abs(v) < 1e6:
        return str(np.format_float_positional(v, precision=4, unique=True, fractional=False, trim="-"))
    exp = int(np.floor(np.log10(abs(v))))
    mant = v / 10.0 ** exp
    return (f"$10^{{{exp}}}$" if abs(mant - 1) < 1e-9 else f"${mant:.3g}\\times 10^{{{exp}}}$")


def readable_log_axis(ax: Any, axis: str = "y") -> None:
    """Ticks of a log-scaled axis that show magnitudes in plain decimals: within a decade or two,
    a handful of evenly spaced ticks (1.1, 1.2, 1.3 ...); over more decades, the decades with
    1-2-5 steps between them when there is room (0.1, 1, 10, 100 ...)."""
    which = ax.yaxis if axis == "y" else ax.xaxis
    lo, hi = ax.get_ylim() if axis == "y" else ax.get_xlim()
    lo, hi = max(min(lo, hi), 1e-300), max(lo, hi)
    decades = np.log10(hi / lo) if hi > lo else 0.0
    if decades < 1.3:
        which.set_major_locator(ticker.MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
    elif decades < 3.5:
        which.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    else:
        which.set_major_locator(ticker.LogLocator(base=10, subs=(1.0,)))
    which.set_major_formatter(ticker.FuncFormatter(_plain))
    which.set_minor_locator(ticker.NullLocator())


@dataclass
class Figure:
    """One figure: id, caption, SVG text and PNG bytes."""

    id: str
    caption: str
    svg: str
    png: bytes
    wide: bool = False
    """Drawn wider than the other figures (several panels): the report gives it a row of its own."""

    def write(self, directory: Path) -> tuple[Path, Path]:
        directory.mkdir(parents=True, exist_ok=True)
        svg_path = directory / f"{self.id}.svg"
        png_path = directory / f"{self.id}.png"
        svg_path.write_text(self.svg, encoding="utf-8")
        png_path.write_bytes(self.png)
        return svg_path, png_path

    def to_json(self, include_svg: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {"id": self.id, "caption": self.caption}
        if self.wide:
            d["wide"] = True
        if include_svg:
            d["svg"] = self.svg
        return d


_GROUP_ID = re.compile(r' id="(?:figure|axes|patch|line2d|text|xtick|ytick|legend|matplotlib\.axis|PolyCollection|'
                       r'LineCollection|LineCollection|xaxis|yaxis|image)_?\d*"')
_DECIMALS = re.compile(r"(?<![#\w])(-?\d+\.\d)\d+")

MAX_POINTS = 400
"""Samples per curve after :func:`thin` (about two per horizontal pixel of a report figure)."""




def _rdp_keep(x: np.ndarray, y: np.ndarray, tol: float) -> np.ndarray:
    """Ramer-Douglas-Peucker on normalized coordinates: the points a polyline needs so that no
    dropped point lies farther than ``tol`` from it."""
    n = x.size
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        dx, dy = x[b] - x[a], y[b] - y[a]
        seg = np.hypot(dx, dy)
        xs, ys = x[a + 1:b] - x[a], y[a + 1:b] - y[a]
        d = np.abs(dx * ys - dy * xs) / seg if seg > 0 else np.hypot(xs, ys)
        k = int(np.argmax(d))
        if d[k] > tol:
            keep[a + 1 + k] = True
            stack += [(a, a + 1 + k), (a + 1 + k, b)]
    return keep


def simplify(t: np.ndarray, y: np.ndarray, tol: float = SIMPLIFY_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Drop the samples a plotted curve does not need (within ``tol`` of the plot's size)."""
    ok = np.isfinite(y)
    if t.size < 3 or not ok.all():
        return t, y
    span_t, span_y = float(np.ptp(t)), float(np.ptp(y))
    if span_t <= 0 or span_y <= 0:
        return t[[0, -1]], y[[0, -1]]
    keep = _rdp_keep((t - t[0]) / span_t, (y - y.min()) / span_y, tol)
    return t[keep], y[keep]


def thin(t: Any, y: Any, max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """Min/max decimation of one curve ``y(t)``: per bucket of samples the smallest and the largest
    value (in time order), plus the first and last sample, so jumps and envelopes survive; then
    :func:`simplify`."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float).ravel()
    n = t.size
    if n <= max_points:
        return simplify(t, y)
    edges = np.linspace(0, n, max(1, max_points // 2) + 1).astype(int)
    keep = {0, n - 1}
    finite = np.isfinite(y)
    for a, b in itertools.pairwise(edges):
        ok = np.nonzero(finite[a:b])[0]
        if ok.size:
            seg = y[a:b][ok]
            keep.add(int(a + ok[int(np.argmin(seg))]))
            keep.add(int(a + ok[int(np.argmax(seg))]))
    idx = np.array(sorted(keep))
    return simplify(t[idx], y[idx])


def _finish(fig: Any, fid: str, caption: str, wide: bool = False) -> Figure:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    svg = buf.getvalue()
    svg = svg[svg.index("<svg"):]  # drop the XML prolog/doctype: inline-able in HTML
    # a tenth of a point is finer than any screen or printer draws: shorter paths, same picture
    # (inside tags only: the text of tick labels and annotations keeps its digits)
    svg = re.sub(r"<[^>]*>", lambda m: _DECIMALS.sub(r"\1", m.group(0)), svg)
    svg = re.sub(r">\s+<", "><", svg)  # indentation between elements
    svg = re.sub(r"<!--.*?-->", "", svg, flags=re.DOTALL)
    svg = _GROUP_ID.sub("", svg)  # ids nothing refers to (clip paths and markers keep theirs)
    # the font list once, on the root element (inherited), instead of on every label
    svg = re.sub(r"font-family: [^;\"]*;? ?", "", svg)
    svg = svg.replace("<svg ", '<svg font-family="DejaVu Sans, Arial, sans-serif" ', 1)
    svg = re.sub(r"\s*\n\s*", " ", svg)  # one line per path
    pbuf = io.BytesIO()
    fig.savefig(pbuf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return Figure(fid, caption, svg, pbuf.getvalue(), wide)


def fig_switching(sim: Any, fid: str, caption: str) -> Figure:
    """Switching signal sigma(t) (the paper's Figs. 2 and 5), graphs numbered 1..M as in the paper."""
    fig, ax = plt.subplots(figsize=(6.0, 2.2))
    sig = np.asarray(sim.sigma)
    change = np.r_[True, sig[1:] != sig[:-1]]  # a step plot needs only the switching instants ...
    change[-1] = True  # ... and the end of the run
    t_all = np.asarray(sim.t)
    ax.step(t_all[change], sig[change] + 1, where="post", lw=1.2)
    ax.set_xlabel("t / s")
    ax.set_ylabel(r"$\sigma(t)$")
    ax.set_yticks(sorted(set(int(s) + 1 for s in sim.sigma)))
    return _finish(fig, fid, caption)


def fig_cost(sim: Any, fid: str, caption: str) -> Figure:
    """J_x(t) against J*(t) (the paper's Figs. 3 and 6); the Corollary form when available.

    Linear axis when the curves end within a factor 30 of each other, else a log axis with
    plain-decimal ticks; where J_x rises above a bound, the largest excess is marked with an arrow
    and its size printed (``J_x - J*_cor = 0.881 at t = 40 s``)."""
    fig, ax = plt.subplots(figsize=(6.0, 2.9), layout="constrained")
    t = np.asarray(sim.t, dtype=float)
    jx = np.asarray(sim.J_x, dtype=float)
    series: list[tuple[np.ndarray, str, str, float, str | None]] = [(jx, r"$J_{x}(t)$", "-", 1.4, None)]
    if sim.J_star is not None:
        series.append((np.asarray(sim.J_star, dtype=float), r"$J^*(t)$ (Theorem form)", "--", 1.2, "J*"))
    if getattr(sim, "J_star_corollary", None) is not None:
        series.append((np.asarray(sim.J_star_corollary, dtype=float), r"$J^*_{cor}(t)$ (Corollary form)", ":",
                       1.4, "J*_cor"))
    finals = [float(y[-1]) for y, *_ in series if np.isfinite(y[-1]) and y[-1] > 0]
    top = max((float(np.nanmax(y)) for y, *_ in series), default=1.0)
    log = bool(finals) and top / min(finals) > 30
    for y, label, ls, lw, _ in series:
        tt, yy = thin(t, y)
        if log:
            keep = yy > 0
            tt, yy = tt[keep], yy[keep]
        ax.plot(tt, yy, label=label, lw=lw, ls=ls)
    if log:
        ax.set_yscale("log")
        readable_log_axis(ax)
    else:
        ax.set_ylim(bottom=0)
        ax.yaxis.set_major_locator(ticker.MaxNLocator(6))
        ax.yaxis.set_major_formatter(ticker.FuncFormatter(_plain))
    worst = None  # (excess, sample, bound, name): the largest excess of J_x over any bound
    for y, _, _, _, name in series[1:]:
        excess = jx - y
        k = int(np.nanargmax(excess))
        if excess[k] > 1e-9 * max(1.0, abs(float(y[k]))) and (worst is None or excess[k] > worst[0]):
            worst = (float(excess[k]), k, y, name)
    if worst is not None:
        _, k, y, name = worst
        excess = jx - y
        tk = float(t[k])
        ax.annotate("", xy=(tk, jx[k]), xytext=(tk, y[k]),
                    arrowprops={"arrowstyle": "<->", "color": "C3", "lw": 1.3, "shrinkA": 0, "shrinkB": 0})
        right = tk > 0.6 * float(t[-1])
        # plain text: mathtext would draw every glyph as an element of its own
        ax.annotate(f"J_x − {name} = {_plain(float(excess[k]))} at t = {tk:g} s\n"
                    f"(J_x = {_plain(float(jx[k]))}, {name} = {_plain(float(y[k]))})",
                    xy=(tk, float(np.sqrt(jx[k] * y[k])) if log else (jx[k] + y[k]) / 2),
                    xytext=(-8 if right else 8, 0), textcoords="offset points", ha="right" if right else "left",
                    va="center", fontsize=MIN_FONT_PT, color="C3")
    ax.set_xlabel("t / s")
    ax.legend(loc="best")
    return _finish(fig, fid, caption)


def fig_states(sim: Any, fid: str, caption: str) -> Figure:
    """State trajectories x_ij(t) of all agents, one panel per component (Figs. 4 and 7)."""
    x = np.asarray(sim.x)
    d = x.shape[2]
    # squeeze=False: always a (d, 1) array of Axes, also for d == 1
    fig, grid = plt.subplots(d, 1, figsize=(6.0, 1.25 * d + 0.6), sharex=True, squeeze=False, layout="constrained")
    axes = grid[:, 0]
    for j in range(d):
        for i in range(x.shape[1]):
            axes[j].plot(*thin(sim.t, x[:, i, j], MAX_POINTS // 6), lw=0.9, label=f"agent {i + 1}")
        axes[j].set_ylabel(f"$x_{{i{j + 1}}}(t)$")
        axes[j].grid(False)  # many panels: the grid lines would outweigh the curves in the SVG
    axes[-1].set_xlabel("t / s")
    # above the panels, outside them: a legend inside would cover the curves
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, ncol=min(6, x.shape[1]), loc="outside upper center")
    return _finish(fig, fid, caption)


def fig_histogram(values: dict[str, np.ndarray], marks: dict[str, float], fid: str, caption: str,
                  xlabel: str) -> Figure:
    """Distribution of a quantity over reconstructed topology sets, with published values marked."""
    fig, ax = plt.subplots(figsize=(6.0, 2.6))
    for label, v in values.items():
        ax.hist(np.asarray(v, float), bins=20, alpha=0.6, label=label)
    for label, m in marks.items():
        ax.axvline(m, color="k", ls="--", lw=1)
        ax.annotate(label, (m, ax.get_ylim()[1] * 0.9), rotation=90, fontsize=MIN_FONT_PT, ha="right")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("count")
    ax.legend()
    return _finish(fig, fid, caption)


def fig_disagreement_weights(sim: Any, fid: str, caption: str) -> Figure:
    """Disagreement ||x - 1 (x) x_bar|| against time (log scale) above the adaptive weights w_ik:
    the reset of a newly added edge's weight to 1 shows as a sawtooth."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.0, 4.2), layout="constrained")
    t, dis = thin(sim.t, np.asarray(sim.disagreement, dtype=float))
    a1.semilogy(t, np.maximum(dis, 1e-300), lw=1.2)
    readable_log_axis(a1)
    a1.set_ylabel("disagreement")
    a1.set_xlabel("t / s")
    w = getattr(sim, "w_tracked", None)
    t_all = np.asarray(sim.t, dtype=float)
    # the sawtooth is drawn over the first switching intervals, where each reset is visible
    t_zoom = _zoom_end(sim)
    if w is not None and np.size(w):
        w = np.asarray(w, dtype=float).reshape(len(t_all), -1)
        sel = t_all <= t_zoom
        for k in range(w.shape[1]):
            a2.plot(*thin(t_all[sel], w[sel, k], MAX_POINTS // 3), lw=0.8)
    a2.set_ylabel(r"$w_{ik}(t)$")
    a2.set_xlabel("t / s")
    if t_zoom < float(t_all[-1]):
        a2.set_title(f"weights over the first 30 switching intervals (t <= {t_zoom:g} s)")
        a2.set_xlim(0, t_zoom)
    return _finish(fig, fid, caption)


def _zoom_end(sim: Any, intervals: int = 30) -> float:
    """End time of the first ``intervals`` switching intervals (the whole run when shorter)."""
    t_all = np.asarray(sim.t, dtype=float)
    iv = np.asarray(sim.interval)
    if not iv.size or int(iv.max()) + 1 <= intervals:
        return float(t_all[-1])
    return float(t_all[np.searchsorted(iv, intervals)])


def fig_lyapunov(sim: Any, fid: str, caption: str) -> Figure:
    """V(t) of eq. (10) with its upward jumps at switching instants marked (over the first 30
    switching intervals of a long run, where each jump is visible)."""
    fig, ax = plt.subplots(figsize=(6.0, 2.9), layout="constrained")
    t_all = np.asarray(sim.t, dtype=float)
    t_end = _zoom_end(sim)
    sel = t_all <= t_end
    if sim.V is not None:
        ax.plot(*thin(t_all[sel], np.asarray(sim.V, dtype=float)[sel]), lw=1.2, label=r"$V(t)$")
    ups = [j for j in (sim.V_jumps or []) if j.get("before") is not None and j.get("after") is not None
           and j["after"] > j["before"] and j["t"] <= t_end]
    if ups:
        ax.vlines([j["t"] for j in ups], [j["before"] for j in ups], [j["after"] for j in ups], colors="C3",
                  lw=1.6, label=f"upward jumps at switches ({len(ups)} shown)")
    ax.set_xlabel("t / s" + (f" (first 30 switching intervals of {t_all[-1]:g} s)" if t_end < t_all[-1] else ""))
    fig.legend(loc="outside upper center", ncol=2)
    return _finish(fig, fid, caption)


PAPER_FIGURES = {"example1": (2, 3, 4), "example2": (5, 6, 7)}
"""The paper's figures of each example: switching signal, J_x against J*, state trajectories."""


def fig_histograms(panels: list[tuple[str, dict[str, np.ndarray], dict[str, float]]], fid: str, caption: str,
                   xlabel: str) -> Figure:
    """Several distributions side by side (one panel each: title, values by label, marked values),
    one figure instead of one per panel, 7 inches wide whatever the number of panels (text at
    its natural size, >= 8 pt); one legend for all panels (a label that repeats the panel's title
    drops it)."""
    n = max(1, len(panels))
    fig, axes = plt.subplots(1, n, figsize=(7.0, 2.9), squeeze=False, layout="constrained")
    handles: dict[str, Any] = {}
    for ax, (title, values, marks) in zip(axes[0], panels):
        for k, (label, v) in enumerate(values.items()):
            short = label[len(title):].lstrip(" ,") if label.startswith(title) else label
            _, _, bars = ax.hist(np.asarray(v, float), bins=12, alpha=0.6, color=f"C{k}")
            handles.setdefault(short or label, bars[0] if len(bars) else None)
        for label, m in marks.items():
            line = ax.axvline(m, color="k", ls="--", lw=1)
            handles.setdefault(label, line)
        ax.set_title(title)
        ax.set_xlabel(xlabel)
        ax.xaxis.set_major_locator(ticker.MaxNLocator(3 if n > 2 else 5))
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(_plain))
        ax.yaxis.set_major_locator(ticker.MaxNLocator(integer=True))
        ax.grid(False)
    axes[0][0].set_ylabel("count")
    shown = {k: h for k, h in handles.items() if h is not None}
    fig.legend(list(shown.values()), list(shown.keys()), loc="outside lower center", ncol=min(4, len(shown)))
    return _finish(fig, fid, caption, wide=n > 1)


def simulation_figures(sim: Any, prefix: str, title: str, reconstruction: str = "",
                       paper_figures: tuple[int, int, int] | None = None) -> list[Figure]:
    """The three figures of one run: switching signal, cost, states.

    ``paper_figures`` are the numbers of the paper's figures they redraw (Figs. 2-4 for Example 1,
    5-7 for Example 2), named in the captions. The reconstruction of the topology is not repeated
    in each caption; it is named here only when given (a user's spec).
    """
    note = f" Topology: {reconstruction}" if reconstruction else ""
    redraws = [f" Redraws the paper's Fig. {k}." for k in paper_figures] if paper_figures else ["", "", ""]
    return [
        fig_switching(sim, f"{prefix}-switching", f"{title}: switching signal sigma(t).{redraws[0]}{note}"),
        fig_cost(sim, f"{prefix}-cost",
                 f"{title}: guaranteed-performance function J_x(t) against J*(t).{redraws[1]}{note}"),
        fig_states(sim, f"{prefix}-states", f"{title}: state trajectories of all agents.{redraws[2]}{note}"),
    ]


def run_figures(sim: Any, title: str) -> list[Figure]:
    """The figures ``gpc-verify simulate --plot DIR`` writes: disagreement and weights, V of (10)
    with its jumps at switching instants (when the design has R), and J_x against J*."""
    figs = [fig_disagreement_weights(sim, "disagreement_weights",
                                     f"{title}: disagreement ||x - 1 (x) x_bar|| and adaptive weights w_ik")]
    if sim.V is not None:
        figs.append(fig_lyapunov(sim, "lyapunov", f"{title}: V(t) of (10) and its jumps at switching instants"))
    figs.append(fig_cost(sim, "cost", f"{title}: J_x(t) against J*(t)"))
    return figs


def figure_files(figs: list[Figure]) -> list[str]:
    """The file names :func:`write_figures` writes for ``figs``."""
    return [f"{f.id}.{ext}" for f in figs for ext in ("svg", "png")]


def write_figures(figs: list[Figure], directory: Path) -> list[Path]:
    """Write each figure as SVG and PNG into ``directory`` (created when absent), whole or not at all:
    the files are written into a temporary directory beside it and then moved in; an existing file of
    the same name is never overwritten (``FileExistsError``)."""
    import os
    import shutil
    import tempfile

    directory = Path(directory)
    names = figure_files(figs)
    taken = [n for n in names if (directory / n).exists()]
    if taken:
        raise FileExistsError(str(directory / taken[0]))
    parent = directory.parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{directory.name}-", dir=parent))
    try:
        for f in figs:
            f.write(tmp)
        if not directory.exists():
            os.replace(tmp, directory)
        else:
            for n in names:
                os.replace(tmp / n, directory / n)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return [directory / n for n in names]
