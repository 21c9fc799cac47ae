"""Each theorem's proof as a dependency graph, drawn as self-contained SVG.

As in the dependency graphs of Lean blueprints: one node per claim, shape = kind of claim, fill =
verdict, an edge from a claim to every claim whose argument uses it ("used by"), and the count of
users on the node. Claims of other theorems that the argument uses are drawn with a dashed
outline; the conclusions of the theorem have a heavy outline, the suite's own statements
(repairs) a dotted one. Layout: the Sugiyama layered layout of ``grandalf`` (pure Python), applied
to each connected component; no network, no script, every node links to its ledger entry.
"""

from __future__ import annotations

import html
import re
from collections.abc import Sequence
from typing import Any

FILL = {"proved": "#cdeccf", "holds": "#d3e8fb", "refuted": "#f8c9c4", "inconclusive": "#fbe7a8"}
STROKE = {"proved": "#1a7f37", "holds": "#0b5cad", "refuted": "#b3261e", "inconclusive": "#8a5a00"}
SHAPES = {"identity": "rectangle", "inequality": "rounded rectangle", "implication": "hexagon",
          "limit": "ellipse", "assumption": "diamond"}
"""Shape of a node by the claim's kind (the legend prints these)."""

_CHAR = 6.6  # width of one character of the 11 px monospace label
_H = 36.0
_GAP_X, _GAP_Y = 14.0, 40.0
MAX_WIDTH = 1100.0
"""Width at which the connected components of a graph wrap onto a new row."""


class _VertexView:
    def __init__(self, w: float, h: float) -> None:
        self.w, self.h = w, h
        self.xy = (0.0, 0.0)


class _EdgeView:
    def __init__(self) -> None:
        self.points: list[tuple[float, float]] = []

    def setpath(self, pts: Sequence[tuple[float, float]]) -> None:
        self.points = [(float(x), float(y)) for x, y in pts]


def anchor(claim_id: str) -> str:
    """The ledger entry's HTML id (as the report's ``obligation_anchor``)."""
    return "ob-" + re.sub(r"[^A-Za-z0-9_-]", "-", claim_id)


def _layout(ids: list[str], edges: list[tuple[str, str]], widths: dict[str, float]
            ) -> tuple[dict[str, tuple[float, float]], list[tuple[str, str, list[tuple[float, float]]]]]:
    from grandalf.graphs import Edge, Graph, Vertex  # type: ignore[import-untyped]
    from grandalf.layouts import SugiyamaLayout  # type: ignore[import-untyped]

    verts = {i: Vertex(i) for i in ids}
    for i, v in verts.items():
        v.view = _VertexView(widths[i], _H)
    es = []
    for a, b in edges:
        e = Edge(verts[a], verts[b])
        e.view = _EdgeView()
        es.append((a, b, e))
    g = Graph(list(verts.values()), [e for _, _, e in es])
    pos: dict[str, tuple[float, float]] = {}
    x_off, y_off, row_h = 0.0, 0.0, 0.0
    comps = sorted(g.C, key=lambda c: -len(c.sV))
    for comp in comps:
        sug = SugiyamaLayout(comp)
        sug.xspace, sug.yspace = _GAP_X, _GAP_Y
        roots = [v for v in comp.sV if len(v.e_in()) == 0]
        sug.init_all(roots=roots or None, optimize=True)
        sug.draw(3)
        x_min = min(v.view.xy[0] - v.view.w / 2 for v in comp.sV)
        y_min = min(v.view.xy[1] - v.view.h / 2 for v in comp.sV)
        width = max(v.view.xy[0] + v.view.w / 2 for v in comp.sV) - x_min
        height = max(v.view.xy[1] + v.view.h / 2 for v in comp.sV) - y_min
        if x_off > 0 and x_off + width > MAX_WIDTH:  # small components wrap onto a new row
            x_off, y_off, row_h = 0.0, y_off + row_h + _GAP_Y, 0.0
        dx, dy = x_off - x_min, y_off - y_min
        for v in comp.sV:
            pos[v.data] = (v.view.xy[0] + dx, v.view.xy[1] + dy)
        for _, _, e in es:
            if e.v[0] in comp.sV and e.view.points:
                e.view.points = [(x + dx, y + dy) for x, y in e.view.points]
        x_off += width + 2 * _GAP_X
        row_h = max(row_h, height)
    routes = [(a, b, e.view.points or [pos[a], pos[b]]) for a, b, e in es]
    return pos, routes


def _shape(kind: str, x: float, y: float, w: float, h: float, cls: str, width: float, dash: str) -> str:
    common = f'class="{cls}" stroke-width="{width}"{dash}'
    l, t, r, b = x - w / 2, y - h / 2, x + w / 2, y + h / 2
    if kind == "inequality":
        return f'<rect x="{l:.1f}" y="{t:.1f}" width="{w:.1f}" height="{h:.1f}" rx="12" {common}/>'
    if kind == "implication":
        k = 10
        pts = [(l + k, t), (r - k, t), (r, y), (r - k, b), (l + k, b), (l, y)]
        return '<polygon points="' + " ".join(f"{px:.1f},{py:.1f}" for px, py in pts) + f'" {common}/>'
    if kind == "limit":
        return f'<ellipse cx="{x:.1f}" cy="{y:.1f}" rx="{w / 2:.1f}" ry="{h / 2:.1f}" {common}/>'
    if kind == "assumption":
        pts = [(x, t - 4), (r, y), (x, b + 4), (l, y)]
        return '<polygon points="' + " ".join(f"{px:.1f},{py:.1f}" for px, py in pts) + f'" {common}/>'
    return f'<rect x="{l:.1f}" y="{t:.1f}" width="{w:.1f}" height="{h:.1f}" {common}/>'


def theorem_graph(entries: Sequence[dict[str, Any]], theorem: str, label: str) -> dict[str, Any]:
    """The dependency graph of one theorem as ``{"theorem", "label", "svg", "nodes", "edges"}``.

    Nodes are the theorem's claims and the claims of other theorems its claims use directly
    (drawn dashed); an edge ``a -> b`` means "``a`` is used by ``b``". The ``used by N`` count on a
    node counts every claim of the whole paper that uses it directly.
    """
    by_id = {e["id"]: e for e in entries}
    own = [e["id"] for e in entries if e["theorem"] == theorem]
    ext = []
    for i in own:
        for d in by_id[i].get("depends_on", ()):
            if d in by_id and d not in own and d not in ext:
                ext.append(d)
    ids = ext + own
    edges = [(d, i) for i in own for d in by_id[i].get("depends_on", ()) if d in by_id]
    edges += [(r, i) for i in own for r in by_id[i].get("repairs", ()) if r in own]
    used = {i: sum(1 for e in entries if i in e.get("depends_on", ())) for i in ids}
    widths = {i: max(84.0, _CHAR * max(len(i), 10) + 18) for i in ids}
    pos, routes = _layout(ids, edges, widths)
    pad = 12.0
    route_pts = [pt for _, _, pts in routes for pt in pts]
    min_x = min([pos[i][0] - widths[i] / 2 for i in ids] + [x for x, _ in route_pts]) - pad
    min_y = min([p[1] - _H / 2 for p in pos.values()] + [y for _, y in route_pts]) - pad
    max_x = max([pos[i][0] + widths[i] / 2 for i in ids] + [x for x, _ in route_pts]) + pad
    max_y = max([p[1] + _H / 2 for p in pos.values()] + [y for _, y in route_pts]) + pad
    W, H = max_x - min_x, max_y - min_y
    out = [(f'<svg xmlns="http://www.w3.org/2000/svg" class="proofgraph" viewBox="0 0 {W:.0f} {H:.0f}" '
            f'width="{W:.0f}" height="{H:.0f}" role="img" aria-label="dependency graph of {html.escape(label)}" '
            f'font-family="ui-monospace, DejaVu Sans Mono, monospace" font-size="11">'),
           '<defs><marker id="arr-' + theorem + '" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" '
           'markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#57606a"/></marker></defs>',
           # one style sheet inside the SVG (it stays self-contained) instead of attributes on every node
           "<style>" + "".join(f".pg-{v}{{fill:{FILL[v]};stroke:{STROKE[v]}}}" for v in FILL)
           + ".pg-other{fill:#eee;stroke:#57606a}.pg-l1{text-anchor:middle;fill:#1b1f24}"
           ".pg-l2{text-anchor:middle;fill:#57606a;font-size:9.5px}.pg-e0{fill:none;stroke:#8c959f;stroke-width:1.1}"
           ".pg-e1{fill:none;stroke:#b3261e;stroke-width:1.1}</style>"]
    for a, _, pts in routes:
        pts = [(x - min_x, y - min_y) for x, y in pts]
        if len(pts) >= 2:  # end at the border of the target node, not its centre
            (_, y0), (x1, y1) = pts[-2], pts[-1]
            if y1 > y0:
                pts[-1] = (x1, y1 - _H / 2 - 2)
            (sx, sy) = pts[0]
            if len(pts) > 1 and pts[1][1] > sy:
                pts[0] = (sx, sy + _H / 2)
        d = "M" + " L".join(f"{x:.1f},{y:.1f}" for x, y in pts)
        red = by_id[a]["verdict"] in ("refuted", "inconclusive")
        out.append(f'<path d="{d}" class="pg-e{int(red)}" marker-end="url(#arr-{theorem})"/>')
    for i in ids:
        e = by_id[i]
        x, y = pos[i][0] - min_x, pos[i][1] - min_y
        w = widths[i]
        v = e["verdict"]
        conclusion = e.get("role") == "conclusion" and i in own
        dash = ' stroke-dasharray="4 3"' if i in ext else (' stroke-dasharray="1.5 2"'
                                                          if e.get("origin") == "suite" else "")
        # the tooltip names role and kind; the statement is one click away, in the ledger entry
        out.append(f'<a href="#{anchor(i)}"><title>{e.get("role", "")}, {e.get("kind", "")}</title>')
        out.append(_shape(e.get("kind", "identity"), x, y, w, _H, f"pg-{v if v in FILL else 'other'}",
                          3.0 if conclusion else 1.3, dash))
        bold = ' font-weight="700"' if conclusion else ""
        out.append(f'<text x="{x:.1f}" y="{y - 3:.1f}" class="pg-l1"{bold}>{html.escape(i)}</text>')
        out.append(f'<text x="{x:.1f}" y="{y + 11:.1f}" class="pg-l2">{html.escape(v)} · used by {used[i]}</text></a>')
    out.append("</svg>")
    return {"theorem": theorem, "label": label, "svg": "".join(out), "nodes": ids,
            "edges": [[a, b] for a, b in edges], "width": round(W), "height": round(H)}


def graphs(entries: Sequence[dict[str, Any]], labels: dict[str, str]) -> list[dict[str, Any]]:
    """The dependency graph of every theorem and corollary that has claims (``model`` excluded:
    its identities appear, dashed, in the graphs that use them)."""
    out = []
    for key, label in labels.items():
        if key == "model" or not any(e["theorem"] == key for e in entries):
            continue
        out.append(theorem_graph(entries, key, label))
    return out
