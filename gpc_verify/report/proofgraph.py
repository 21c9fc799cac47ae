"""Each theorem's proof as a dependency graph, drawn as self-contained SVG.

As in the dependency graphs of Lean blueprints: one node per claim, shape = kind of claim, fill =
verdict, an edge from a claim to every claim whose argument uses it ("used by"), and the count of
users on the node. Claims of other theorems that the argument uses are drawn with a dashed
outline; the conclusions of the theorem have a heavy outline, the suite's own statements
(repairs) a dotted one. Layout: the Sugiyama layered layout of ``grandalf`` (pure Python), applied
to each connected component; no network, no script, every node links to its ledger entry.

A theorem whose graph would be wider than :data:`MAX_WIDTH` (so that a browser would shrink its
11 px labels below 9 px at the report's page width) is drawn as one graph per part of its
argument (:data:`PARTS`: the proof, the remarks, the suite's repairs, the Section V certificates);
a claim of another part that a part uses is drawn dashed, as a claim of another theorem is.
"""

from __future__ import annotations

import html
import itertools
import re
from collections.abc import Sequence
from typing import Any

from gpc_verify.claims.registry import Origin, Role

FILL = {"proved": "#cdeccf", "holds": "#d3e8fb", "refuted": "#f8c9c4", "inconclusive": "#fbe7a8"}
STROKE = {"proved": "#1a7f37", "holds": "#0b5cad", "refuted": "#b3261e", "inconclusive": "#8a5a00"}
SHAPES = {"identity": "rectangle", "inequality": "rounded rectangle", "implication": "hexagon",
          "limit": "ellipse", "assumption": "diamond"}
"""Shape of a node by the claim's kind (the legend prints these)."""

_SHAPE_WIDTH = {"limit": 1.3, "assumption": 1.6}
"""How much wider than its labels a node of this kind is drawn, so that the labels stay inside an
ellipse or a diamond."""
_CHAR = 6.6  # width of one character of the 11 px monospace label
_H = 36.0
_GAP_X, _GAP_Y = 14.0, 32.0
LABEL_PX = 11.0
"""Font size of a node's name; its second line (verdict, users) is 10 px."""
MAX_WIDTH = 1080.0
"""Widest graph drawn at its natural size: the report's text column is about 1100 px wide, so a
graph up to this width shows its labels at 10-11 px. Connected components wrap onto a new row at
this width, and a theorem whose graph is wider is split by :data:`PARTS`."""

PARTS = (("proof", "the proof", (Role.CONCLUSION, Role.HYPOTHESIS, Role.STEP, Role.LEMMA, Role.ASSUMPTION)),
         ("remarks", "the remarks", (Role.REMARK,)),
         ("repairs", "the suite's repairs", (Role.REPAIR,)),
         ("reproduction", "the Section V certificates", (Role.REPRODUCTION,)))
"""Parts of a theorem's argument, ``(key, label, roles)``; a claim of origin ``suite`` belongs to
the repairs whatever its role."""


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

    class _Vertex(Vertex):
        # grandalf keeps vertices and edges in sets; hashed by position in the drawing instead of
        # by memory address, their order (and so the layout, its width and whether a graph is
        # split) is the same in every run
        def __init__(self, data: str, order: int) -> None:
            super().__init__(data)
            self.order = order

        def __hash__(self) -> int:
            return self.order

    class _Edge(Edge):
        def __init__(self, x: Any, y: Any, order: int) -> None:
            super().__init__(x, y)
            self.order = order

        def __hash__(self) -> int:
            return self.order

    verts = {i: _Vertex(i, k) for k, i in enumerate(ids)}
    for i, v in verts.items():
        v.view = _VertexView(widths[i], _H)
    es = []
    for k, (a, b) in enumerate(edges):
        e = _Edge(verts[a], verts[b], k)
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
        _compact(sug, [e for _, _, e in es if e.v[0] in comp.sV])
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


def _isotonic(values: list[float]) -> list[float]:
    """The non-decreasing sequence closest to ``values`` in least squares (pool adjacent
    violators)."""
    blocks: list[list[float]] = []  # [mean, count]
    for v in values:
        blocks.append([v, 1.0])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            m2, c2 = blocks.pop()
            m1, c1 = blocks.pop()
            blocks.append([(m1 * c1 + m2 * c2) / (c1 + c2), c1 + c2])
    out: list[float] = []
    for m, c in blocks:
        out += [m] * int(c)
    return out


_PULL = 0.6
"""Weight of the pull of every vertex towards the drawing's centre (a neighbour weighs 1)."""


def _compact(sug: Any, edges: list[Any], sweeps: int = 12) -> None:
    """Horizontal placement of a grandalf layout, keeping its layers and the order within each
    layer: sweeps down and up the layers move every vertex (dummies of long edges included) to the
    weighted mean of its neighbours in the layer just passed, then place the layer as close to
    those wishes as the minimum gaps allow (a least-squares fit, by isotonic regression). Gives a
    narrower drawing than the averaged Brandes-Koepf placement, which spreads long edges apart.
    Edge routes are redrawn through the moved dummies."""
    layers = [sorted(layer, key=lambda v: v.view.xy[0]) for layer in sug.layers]
    rank = {v: r for r, layer in enumerate(layers) for v in layer}
    up: dict[Any, list[tuple[Any, float]]] = {v: [] for v in rank}
    down: dict[Any, list[tuple[Any, float]]] = {v: [] for v in rank}
    chains = {}
    for e in edges:
        a, b = e.v
        if e in sug.ctrls:
            ctrl = sug.ctrls[e]
            chain = [ctrl[r] for r in sorted(ctrl)]
        else:
            chain = sorted((a, b), key=lambda v: rank[v])
        chains[e] = chain
        for k, (u, w) in enumerate(itertools.pairwise(chain)):
            inner = 0 < k < len(chain) - 2  # between two dummies: keep long edges straight
            weight = 4.0 if inner else 1.0
            down[u].append((w, weight))
            up[w].append((u, weight))
    x = {v: float(v.view.xy[0]) for v in rank}

    def place(layer: list[Any], wish: dict[Any, float]) -> None:
        offsets = [0.0]
        for u, w in itertools.pairwise(layer):
            offsets.append(offsets[-1] + (u.view.w + w.view.w) / 2 + _GAP_X)
        fitted = _isotonic([wish[v] - o for v, o in zip(layer, offsets)])
        for v, f, o in zip(layer, fitted, offsets):
            x[v] = f + o

    order = list(range(len(layers)))
    for sweep in range(sweeps):
        down_pass = sweep % 2 == 0
        for r in (order[1:] if down_pass else order[-2::-1]):
            near = up if down_pass else down
            centre = sum(x.values()) / len(x)
            wish = {}
            for v in layers[r]:  # a weak pull to the centre keeps the drawing narrow
                nb = near[v]
                total = sum(wt for _, wt in nb) + _PULL
                wish[v] = (sum(x[u] * wt for u, wt in nb) + _PULL * centre) / total
            place(layers[r], wish)
        if sweep == 0:  # the first layer follows the second once
            place(layers[0], {v: (sum(x[u] * wt for u, wt in down[v]) / sum(wt for _, wt in down[v])
                                  if down[v] else x[v]) for v in layers[0]})
    for v in rank:
        v.view.xy = (x[v], v.view.xy[1])
    for e, chain in chains.items():
        pts = [v.view.xy for v in chain]
        if chain[0] is not e.v[0]:
            pts.reverse()
        e.view.setpath(pts)


def _shape(kind: str, x: float, y: float, w: float, h: float, cls: str, width: float, dash: str) -> str:
    common = f'class="{cls}" stroke-width="{width}"{dash}'
    l, t, r, b = x - w / 2, y - h / 2, x + w / 2, y + h / 2
    if kind == "inequality":
        return f'<rect x="{l:.0f}" y="{t:.0f}" width="{w:.0f}" height="{h:.0f}" rx="12" {common}/>'
    if kind == "implication":
        k = 10
        pts = [(l + k, t), (r - k, t), (r, y), (r - k, b), (l + k, b), (l, y)]
        return '<polygon points="' + " ".join(f"{px:.0f},{py:.0f}" for px, py in pts) + f'" {common}/>'
    if kind == "limit":
        return f'<ellipse cx="{x:.0f}" cy="{y:.0f}" rx="{w / 2:.0f}" ry="{h / 2:.0f}" {common}/>'
    if kind == "assumption":
        pts = [(x, t - 8), (r, y), (x, b + 8), (l, y)]
        return '<polygon points="' + " ".join(f"{px:.0f},{py:.0f}" for px, py in pts) + f'" {common}/>'
    return f'<rect x="{l:.0f}" y="{t:.0f}" width="{w:.0f}" height="{h:.0f}" {common}/>'


def part_of(entry: dict[str, Any]) -> str:
    """The key of the part of :data:`PARTS` a claim belongs to (by its origin and role)."""
    if entry.get("origin") == Origin.SUITE:
        return "repairs"
    role = entry.get("role")
    return next((key for key, _, roles in PARTS if role in roles), "proof")


def theorem_graph(entries: Sequence[dict[str, Any]], theorem: str, label: str,
                  parts: Sequence[str] | None = None, piece: tuple[int, int, Sequence[str]] | None = None
                  ) -> dict[str, Any]:
    """The dependency graph of one theorem, or of some parts of it, as ``{"id", "theorem",
    "parts", "part_label", "label", "svg", "nodes", "own", "edges", "width", "height", "file"}``.

    Nodes are the theorem's claims (those of ``parts`` only, when given: keys of :data:`PARTS`)
    and the claims they use directly that are drawn elsewhere (dashed: another theorem's, or
    another part's); an edge ``a -> b`` means "``a`` is used by ``b``". The ``used by N`` count on
    a node counts every claim of the whole paper that uses it directly. ``id`` is the figure's
    HTML id (``graph-THEOREM`` or ``graph-THEOREM-PART...``); ``file`` the name of its standalone
    SVG file. ``piece = (k, n, ids)`` draws only ``ids`` of those claims, as piece ``k`` of ``n``
    of a part too wide for one graph (id ``graph-THEOREM-PART-k``).
    """
    by_id = {e["id"]: e for e in entries}
    own = [e["id"] for e in entries if e["theorem"] == theorem and (parts is None or part_of(e) in parts)]
    if piece is not None:
        own = [i for i in own if i in set(piece[2])]
    gid = "-".join(["graph", theorem, *(parts or ()), *((str(piece[0]),) if piece else ())])
    ext = []
    for i in own:
        for d in by_id[i].get("depends_on", ()):
            if d in by_id and d not in own and d not in ext:
                ext.append(d)
    ids = ext + own
    edges = [(d, i) for i in own for d in by_id[i].get("depends_on", ()) if d in by_id]
    edges += [(r, i) for i in own for r in by_id[i].get("repairs", ()) if r in own]
    used = {i: sum(1 for e in entries if i in e.get("depends_on", ())) for i in ids}
    second = {i: f"{by_id[i]['verdict']} · used by {used[i]}" for i in ids}
    # wide enough for the name (11 px) and the second line (10 px, 6.0 px per character)
    widths = {i: max(84.0, _CHAR * max(len(i), 10) + 18, 6.0 * len(second[i]) + 14)
              * _SHAPE_WIDTH.get(by_id[i].get("kind", ""), 1.0) for i in ids}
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
            f'font-family="ui-monospace, DejaVu Sans Mono, monospace" font-size="{LABEL_PX:g}">'),
           f'<defs><marker id="arr-{gid}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" '
           'markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#57606a"/></marker></defs>',
           # one style sheet inside the SVG (it stays self-contained) instead of attributes on every node
           "<style>" + "".join(f".pg-{v}{{fill:{FILL[v]};stroke:{STROKE[v]}}}" for v in FILL)
           + ".pg-other{fill:#eee;stroke:#57606a}.pg-l1{text-anchor:middle;fill:#1b1f24}"
           ".pg-l2{text-anchor:middle;fill:#57606a;font-size:10px}.pg-e0{fill:none;stroke:#8c959f;stroke-width:1.1}"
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
        d = "M" + " L".join(f"{x:.0f},{y:.0f}" for x, y in pts)
        red = by_id[a]["verdict"] in ("refuted", "inconclusive")
        out.append(f'<path d="{d}" class="pg-e{int(red)}" marker-end="url(#arr-{gid})"/>')
    for i in ids:
        e = by_id[i]
        x, y = pos[i][0] - min_x, pos[i][1] - min_y
        w = widths[i]
        v = e["verdict"]
        conclusion = e.get("role") == Role.CONCLUSION and i in own
        dash = ' stroke-dasharray="4 3"' if i in ext else (' stroke-dasharray="1.5 2"'
                                                          if e.get("origin") == Origin.SUITE else "")
        # the tooltip names role and kind; the statement is one click away, in the ledger entry
        out.append(f'<a href="#{anchor(i)}"><title>{e.get("role", "")}, {e.get("kind", "")}</title>')
        out.append(_shape(e.get("kind", "identity"), x, y, w, _H, f"pg-{v if v in FILL else 'other'}",
                          3.0 if conclusion else 1.3, dash))
        bold = ' font-weight="700"' if conclusion else ""
        out.append(f'<text x="{x:.0f}" y="{y - 3:.0f}" class="pg-l1"{bold}>{html.escape(i)}</text>')
        out.append(f'<text x="{x:.0f}" y="{y + 11:.0f}" class="pg-l2">{html.escape(second[i])}</text></a>')
    out.append("</svg>")
    names = [pl for k, pl, _ in PARTS if parts and k in parts]
    part_label = (", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else names[0]) if names else None
    if piece is not None and part_label:
        part_label += f" ({piece[0]} of {piece[1]})"
    return {"id": gid, "theorem": theorem, "parts": list(parts or ()), "part_label": part_label, "label": label,
            "svg": "".join(out), "nodes": ids, "own": own, "edges": [[a, b] for a, b in edges],
            "width": round(W), "height": round(H), "file": f"{gid}.svg"}


def graphs(entries: Sequence[dict[str, Any]], labels: dict[str, str],
           max_width: float = MAX_WIDTH) -> list[dict[str, Any]]:
    """The dependency graph of every theorem and corollary that has claims (``model`` excluded:
    its identities appear, dashed, in the graphs that use them): one per theorem when it is at
    most ``max_width`` wide, else one per part of :data:`PARTS` that has claims, consecutive parts
    drawn together while their graph stays within ``max_width``."""
    out = []
    for key, label in labels.items():
        mine = [e for e in entries if e["theorem"] == key]
        if key == "model" or not mine:
            continue
        whole = theorem_graph(entries, key, label)
        if whole["width"] <= max_width:
            out.append(whole)
            continue
        present = {part_of(e) for e in mine}
        groups: list[dict[str, Any]] = []
        for part in (k for k, _, _ in PARTS if k in present):
            if groups:
                merged = theorem_graph(entries, key, label, [*groups[-1]["parts"], part])
                if merged["width"] <= max_width:
                    groups[-1] = merged
                    continue
            groups.append(theorem_graph(entries, key, label, [part]))
        for g in groups:
            out += _pieces(entries, key, label, g, max_width) if g["width"] > max_width else [g]
    return out


def _pieces(entries: Sequence[dict[str, Any]], key: str, label: str, graph: dict[str, Any],
            max_width: float) -> list[dict[str, Any]]:
    """A part whose own graph is wider than ``max_width``, as consecutive pieces (in the paper
    file's order of its claims), each grown claim by claim while its graph fits; the claims a piece
    uses from another piece are drawn dashed, as another part's are. A claim whose graph alone is
    wider is a piece of its own."""
    chunks: list[list[str]] = []
    for i in graph["own"]:
        trial = [*chunks[-1], i] if chunks else [i]
        if chunks and theorem_graph(entries, key, label, graph["parts"], (1, 1, trial))["width"] <= max_width:
            chunks[-1].append(i)
        else:
            chunks.append([i])
    return [theorem_graph(entries, key, label, graph["parts"], (k + 1, len(chunks), c)) for k, c in enumerate(chunks)]


def standalone_svg(graph: dict[str, Any], page: str = "index.html") -> str:
    """The graph as an SVG file of its own (an XML prolog, a title, every node linking to its
    ledger entry in ``page``), to open and zoom beside the report."""
    title = graph["label"] + (f", {graph['part_label']}" if graph.get("part_label") else "")
    svg = graph["svg"].replace('<a href="#', f'<a href="{html.escape(page)}#')
    head, rest = svg.split(">", 1)
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + head + ">"
            + f"<title>Dependency graph of {html.escape(title)}</title>" + rest + "\n")
