"""The figures are readable: magnitudes on the axes, the size of a violation printed, no text
under 8 pt at the size a figure prints (its natural size, at most the width of an A4 page)."""

from __future__ import annotations

import re
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest

from gpc_verify.report import figures as F

A4_TEXT_WIDTH_PT = (210 - 22) / 25.4 * 72  # A4 less the print stylesheet's 11 mm margins


def _cost_run(bound_final: float) -> SimpleNamespace:
    """J_x rising to 2, J* (Theorem form) to 2.2, J*_cor to ``bound_final`` (as the stored
    counterexamples of Corollaries 1-2 behave)."""
    t = np.linspace(0.0, 40.0, 81)
    rise = 1 - np.exp(-t / 2)
    return SimpleNamespace(t=t, J_x=1.9737 * rise, J_star=0.05 + 2.1532 * rise, J_star_corollary=bound_final * rise)


def _text_sizes(svg: str) -> list[float]:
    """The size of every text element (1 user unit = 1 pt at the natural size); a formula's
    sub- and superscripts (smaller tspans of one text) count at the size of their formula."""
    sizes = []
    for text in re.findall(r"<text\b.*?</text>", svg, re.DOTALL):
        found = [float(x) for x in re.findall(r"font-size: ?([\d.]+)px", text)]
        if found:
            sizes.append(max(found))
    return sizes


def _width_pt(svg: str) -> float:
    m = re.search(r'<svg[^>]* width="([\d.]+)pt"', svg)
    assert m, svg[:200]
    return float(m.group(1))


def test_a_violated_bound_is_marked_with_its_size() -> None:
    run = _cost_run(1.0825)
    fig = F.fig_cost(run, "cost", "caption")
    excess = float(np.max(run.J_x - run.J_star_corollary))
    label = F._plain(excess)
    assert len(label) >= 5  # four significant digits, as drawn
    assert "J_x − J*_cor = " + label in fig.svg
    assert "J_x − J* =" not in fig.svg  # J* (Theorem form) is not exceeded


def test_no_mark_without_a_violation() -> None:
    fig = F.fig_cost(_cost_run(2.5), "cost", "caption")
    assert "J_x −" not in fig.svg


def test_cost_axis_has_ticks_between_zero_and_the_curves() -> None:
    svg = F.fig_cost(_cost_run(1.1), "cost", "caption").svg  # curves within a factor 30: linear axis
    labels = re.findall(r">([\d.]+)</text>", svg)
    assert {"0", "0.4", "0.8", "1.2", "1.6", "2"} <= set(labels), labels


@pytest.mark.parametrize("lo, hi, want", [(1.05, 1.45, {"1.1", "1.2", "1.3", "1.4"}),
                                          (20.0, 6000.0, {"20", "50", "100", "200", "500", "1000"}),
                                          (1e-6, 10.0, {"$10^{-6}$", "0.001", "1"})])
def test_log_ticks_are_plain_decimals(lo: float, hi: float, want: set[str]) -> None:
    fig, ax = plt.subplots()
    try:
        ax.set_yscale("log")
        ax.set_ylim(lo, hi)
        F.readable_log_axis(ax)
        fig.canvas.draw()
        labels = {t.get_text() for t in ax.get_yticklabels() if t.get_text()}
    finally:
        plt.close(fig)
    assert want <= labels, labels
    assert not any("times" in x for x in labels), labels  # no "1.4 x 10^0"


def test_text_at_least_8pt_at_the_printed_size() -> None:
    rng = np.random.default_rng(1)
    panels = [(f"Example {k}", {f"Example {k}, published gains": rng.normal(100 * k, 5, 8)},
               {"published J*": 120.0 * k}) for k in (1, 2, 3)]
    figs = [F.fig_cost(_cost_run(1.1), "cost", "c"), F.fig_histograms(panels, "hist", "c", "J*")]
    for fig in figs:
        sizes = _text_sizes(fig.svg)
        assert sizes and min(sizes) >= F.MIN_FONT_PT, (fig.id, sorted(set(sizes)))
        assert _width_pt(fig.svg) <= A4_TEXT_WIDTH_PT, fig.id
    assert figs[1].wide and figs[1].to_json(include_svg=False)["wide"] is True
