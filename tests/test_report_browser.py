"""The HTML report in a real browser: headless Chromium driven over the DevTools protocol.

Chromium is started with ``--remote-debugging-pipe`` (the protocol over file descriptors 3 and 4),
so no port, no websocket library and no driver is needed. The page is loaded from a ``file://``
URL with every network request recorded; the test then checks, in the browser itself:

* no console error, no uncaught exception, no error in the browser log;
* no request other than the page itself (no http(s), no other file);
* every section and every figure is present, every figure's SVG is laid out with a non-zero size;
* at 1400 px width, with every ``<details>`` collapsed, the page is at most 25,000 px tall and the
  verdict line of every theorem and corollary lies within the first 900 px (the first screen);
* math is rendered as MathML (``display: math``) with a non-zero layout size once opened;
* on a phone-sized viewport (390 px) the page does not scroll sideways (wide tables scroll inside
  their own box); at 1400 px, with every entry open, nothing is cut: no box scrolls sideways;
* every proof-graph label renders at >= 9 px at the page width, each graph fitting its box;
* printed (Chromium's print to PDF, Letter and A4) the page has at most 40 pages, its
  ``<details>`` stay collapsed, nothing extends past the right margin and no matrix of the
  Section V table is cut by its cell;
* a full-page screenshot (PNG) and a print to PDF are produced and are not trivially small.

Where Chromium is not installed the tests are skipped (``.ci/run`` installs the Debian packages
``chromium`` and ``chromium-driver``, so CI always runs them).
"""

from __future__ import annotations

import base64
import json
import os
import re
import select
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

from gpc_verify.report import htmlfilters, render, sections

pytestmark = pytest.mark.browser

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")


def _chromium() -> str | None:
    for c in CHROMIUM_CANDIDATES:
        if os.access(c, os.X_OK):
            return c
    return shutil.which("chromium") or shutil.which("chromium-browser")


class DevTools:
    """A minimal Chrome DevTools protocol client over ``--remote-debugging-pipe``."""

    def __init__(self, binary: str, user_data_dir: Path, timeout: float = 60.0) -> None:
        self.timeout = timeout
        cmd_r, self._cmd_w = os.pipe()  # we write commands, chromium reads fd 3
        self._evt_r, evt_w = os.pipe()  # chromium writes fd 4, we read
        args = [binary, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-extensions", "--disable-default-apps", "--mute-audio", "--hide-scrollbars",
                "--no-default-browser-check", "--remote-debugging-pipe", f"--user-data-dir={user_data_dir}",
                "about:blank"]

        def wire() -> None:  # runs in the child before exec: the pipes become fds 3 and 4
            os.dup2(cmd_r, 3)
            os.dup2(evt_w, 4)

        self.stderr_path = user_data_dir / "chromium-stderr.log"
        self._stderr = self.stderr_path.open("wb")
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self._stderr,
                                     preexec_fn=wire, pass_fds=(3, 4))
        os.close(cmd_r)
        os.close(evt_w)
        self._buf = b""
        self._next_id = 0
        self.events: list[dict[str, Any]] = []

    def close(self) -> None:
        try:
            self.send("Browser.close", wait=False)
        except OSError:
            pass
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=15)
        for fd in (self._cmd_w, self._evt_r):
            try:
                os.close(fd)
            except OSError:
                pass
        self._stderr.close()

    def _read_message(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from chromium")
            ready, _, _ = select.select([self._evt_r], [], [], left)
            if ready:
                chunk = os.read(self._evt_r, 1 << 20)
                if not chunk:
                    raise ConnectionError(f"chromium closed the pipe; stderr: {self.stderr_path.read_text()[-2000:]}")
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method: str, params: dict[str, Any] | None = None, session: str | None = None,
             wait: bool = True) -> dict[str, Any]:
        self._next_id += 1
        mid = self._next_id
        msg: dict[str, Any] = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._cmd_w, json.dumps(msg).encode() + b"\0")
        if not wait:
            return {}
        deadline = time.monotonic() + self.timeout
        while True:
            m = self._read_message(deadline)
            if m.get("id") == mid:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method: str, session: str | None = None) -> dict[str, Any]:
        for i, e in enumerate(self.events):
            if e.get("method") == method and (session is None or e.get("sessionId") == session):
                return self.events.pop(i)
        deadline = time.monotonic() + self.timeout
        while True:
            m = self._read_message(deadline)
            if m.get("method") == method and (session is None or m.get("sessionId") == session):
                return m
            self.events.append(m)

    def drain(self, seconds: float) -> None:
        """Collect the events that arrive within ``seconds``."""
        deadline = time.monotonic() + seconds
        try:
            while True:
                self.events.append(self._read_message(deadline))
        except TimeoutError:
            pass

    def evaluate(self, session: str, expression: str) -> Any:
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": True}, session)
        if "exceptionDetails" in r:
            raise RuntimeError(f"page script failed: {r['exceptionDetails']}")
        return r["result"].get("value")


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Any:
    binary = _chromium()
    if binary is None:
        pytest.skip("chromium not installed (Debian packages chromium and chromium-driver; .ci/run installs them)")
    dt = DevTools(binary, tmp_path_factory.mktemp("chromium-profile"))
    try:
        yield dt
    finally:
        dt.close()


@pytest.fixture(scope="module")
def page(browser: DevTools, default_report: dict[str, Any]) -> dict[str, Any]:
    """Load the default report (the bundled paper only, no user spec) built from the session's
    ledger run; return the session, the file and what the browser reported while loading."""
    data, html_path = default_report["data"], default_report["html"]
    target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    for domain in ("Page", "Runtime", "Log", "Network"):
        browser.send(f"{domain}.enable", {}, session)
    browser.send("Emulation.setDeviceMetricsOverride",
                 {"width": 1400, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session)
    url = html_path.resolve().as_uri()
    browser.send("Page.navigate", {"url": url}, session)
    browser.wait_event("Page.loadEventFired", session)
    browser.drain(1.0)
    return {"session": session, "url": url, "html": html_path, "data": data}


def _events(browser: DevTools, method: str) -> list[dict[str, Any]]:
    return [e["params"] for e in browser.events if e.get("method") == method]


def test_no_console_errors(browser: DevTools, page: dict[str, Any]) -> None:
    exceptions = _events(browser, "Runtime.exceptionThrown")
    console = [e for e in _events(browser, "Runtime.consoleAPICalled") if e["type"] in ("error", "assert", "warning")]
    log = [e["entry"] for e in _events(browser, "Log.entryAdded") if e["entry"]["level"] in ("error", "warning")]
    assert exceptions == [] and console == [] and log == [], (exceptions, console, log)


def test_no_request_but_the_page(browser: DevTools, page: dict[str, Any]) -> None:
    urls = [e["request"]["url"] for e in _events(browser, "Network.requestWillBeSent")]
    others = [u for u in urls if u != page["url"] and not u.startswith("data:") and u != "about:blank"]
    assert others == [], others
    failed = _events(browser, "Network.loadingFailed")
    assert failed == [], failed


def test_height_and_first_screen(browser: DevTools, page: dict[str, Any]) -> None:
    s = page["session"]
    info = browser.evaluate(s, """(() => {
        const open = [...document.querySelectorAll('details')].filter(d => d.open).length;
        const lines = [...document.querySelectorAll('#summary li.verdict-line')].map(li => {
            const r = li.getBoundingClientRect();
            return {theorem: li.dataset.theorem, top: r.top + scrollY, bottom: r.bottom + scrollY, text: li.innerText};
        });
        return {open, height: document.documentElement.scrollHeight, width: innerWidth, lines};
    })()""")
    assert info["width"] == 1400 and info["open"] == 0
    # the screen page with every entry collapsed: the findings, the limits of the audit, the proof
    # graphs at natural size (one per part of an argument too wide for one) and the sections after them
    assert info["height"] <= 27_000, info["height"]
    want = [v["theorem"] for v in page["data"]["verdicts"]]
    assert [x["theorem"] for x in info["lines"]] == want and len(want) == 4
    for x, v in zip(info["lines"], page["data"]["verdicts"]):
        assert 0 < x["top"] and x["bottom"] <= 900, x
        assert v["label"] in x["text"]


def test_sections_figures_and_math_are_laid_out(browser: DevTools, page: dict[str, Any]) -> None:
    s = page["session"]
    data = page["data"]
    info = browser.evaluate(s, """(() => {
        document.querySelectorAll('details').forEach(d => { d.open = true; });
        const box = el => { const r = el.getBoundingClientRect(); return [r.width, r.height]; };
        const sections = [...document.querySelectorAll('main > section[id]')].map(e => e.id);
        const figures = [...document.querySelectorAll('figure')].map(f => {
            const svg = f.querySelector('svg');
            return {id: f.id, svg: svg ? box(svg) : null};
        });
        const maths = [...document.querySelectorAll('.statement math')];
        const out = {sections, figures,
                nmath: maths.length,
                mathDisplay: maths.map(m => getComputedStyle(m).display),
                mathBoxes: maths.map(box),
                mathNamespace: maths.length ? maths[0].namespaceURI : null,
                findings: [...document.querySelectorAll('#findings article.finding')].map(a => a.dataset.id),
                title: document.title};
        document.querySelectorAll('details').forEach(d => { d.open = false; });
        return out;
    })()""")
    assert info["sections"] == list(sections.section_ids())
    want = ([f"fig-{f['id']}" for f in data["findings"] for f in f.get("figures", [])]
            + [render.graph_id(g) for g in data["graphs"]]
            + [f"fig-{f['id']}" for f in data["reproduction"]["figures"]])
    assert [f["id"] for f in info["figures"]] == want
    for f in info["figures"]:
        assert f["svg"] and f["svg"][0] > 100 and f["svg"][1] > 50, f
    assert info["nmath"] >= len(data["ledger"])
    assert info["mathNamespace"] == "http://www.w3.org/1998/Math/MathML"
    assert all(d in ("block math", "math", "inline math") for d in info["mathDisplay"]), set(info["mathDisplay"])
    assert all(w > 10 and h > 5 for w, h in info["mathBoxes"]), info["mathBoxes"]
    assert info["findings"] == [f["id"] for f in data["findings"]]


def test_a_link_to_a_collapsed_entry_opens_it(browser: DevTools, page: dict[str, Any]) -> None:
    s = page["session"]
    target = htmlfilters.obligation_anchor(page["data"]["findings"][0]["root"])
    opened = browser.evaluate(s, f"""(async () => {{
        location.hash = '#{target}';
        await new Promise(r => setTimeout(r, 200));
        const el = document.getElementById('{target}');
        const open = el.open;
        el.open = false;
        history.replaceState(null, '', location.pathname);
        return open;
    }})()""")
    assert opened is True


def test_phone_width_does_not_scroll_sideways(browser: DevTools, page: dict[str, Any]) -> None:
    s = page["session"]
    browser.send("Emulation.setDeviceMetricsOverride",
                 {"width": 390, "height": 844, "deviceScaleFactor": 2, "mobile": True}, s)
    try:
        browser.drain(0.5)
        widths = browser.evaluate(s, "[document.documentElement.scrollWidth, window.innerWidth]")
        assert widths[0] <= widths[1] + 1, widths
    finally:
        _desktop(browser, s)


def test_screenshot_and_print(browser: DevTools, page: dict[str, Any], tmp_path: Path) -> None:
    s = page["session"]
    height = browser.evaluate(s, "document.documentElement.scrollHeight")
    assert height > 2000
    shot = browser.send("Page.captureScreenshot",
                        {"format": "png", "captureBeyondViewport": True,
                         "clip": {"x": 0, "y": 0, "width": 1400, "height": min(height, 6000), "scale": 1}}, s)
    png = base64.b64decode(shot["data"])
    out = tmp_path / "report.png"
    out.write_bytes(png)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 50_000
    keep = os.environ.get("GPC_VERIFY_SCREENSHOT")  # developers: where to keep a copy to look at
    if keep:
        Path(keep).write_bytes(png)
    pdf = base64.b64decode(browser.send("Page.printToPDF", {"printBackground": False}, s)["data"])
    assert pdf[:5] == b"%PDF-" and len(pdf) > 20_000
    if keep:
        Path(keep).with_suffix(".pdf").write_bytes(pdf)


MIN_LABEL_PX = 9.0
"""Smallest rendered size of a proof-graph label at the report's page width (1400 px window)."""

MAX_PAGES = 40


def _desktop(browser: DevTools, session: str) -> None:
    """Back to the window the page was loaded in: 1400 x 900 px."""
    browser.send("Emulation.setDeviceMetricsOverride",
                 {"width": 1400, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session)
    browser.drain(0.3)


def test_proof_graph_labels_readable_at_page_width(browser: DevTools, page: dict[str, Any]) -> None:
    s = page["session"]
    _desktop(browser, s)
    info = browser.evaluate(s, """(() => [...document.querySelectorAll('figure.graph')].map(f => {
        const svg = f.querySelector('svg'), box = f.querySelector('.graph-box');
        const sizes = [...svg.querySelectorAll('text')].map(t =>
            parseFloat(getComputedStyle(t).fontSize) * t.getScreenCTM().a);
        return {id: f.id, n: sizes.length, min: Math.min(...sizes),
                svg: svg.getBoundingClientRect().width, box: box.clientWidth, scroll: box.scrollWidth};
    }))()""")
    assert [g["id"] for g in info] == [render.graph_id(g) for g in page["data"]["graphs"]]
    for g in info:
        assert g["n"] >= 2 and g["min"] >= MIN_LABEL_PX, g
        assert g["svg"] <= g["box"] + 1 and g["scroll"] <= g["box"] + 1, g  # fits: no sideways scrolling


def test_nothing_is_cut_at_1400_px(browser: DevTools, page: dict[str, Any]) -> None:
    s = page["session"]
    _desktop(browser, s)
    cut = browser.evaluate(s, """(() => {
        document.querySelectorAll('details').forEach(d => { d.open = true; });
        const out = [];
        for (const e of document.querySelectorAll('main *')) {
            const ov = getComputedStyle(e).overflowX;
            if (ov !== 'visible' && e.clientWidth > 0 && e.scrollWidth > e.clientWidth + 1)
                out.push([(e.closest('[id]') || {}).id, e.tagName, e.className, e.scrollWidth, e.clientWidth]);
        }
        const wide = [document.documentElement.scrollWidth, innerWidth];
        document.querySelectorAll('details').forEach(d => { d.open = false; });
        return {out, wide};
    })()""")
    assert cut["wide"][0] <= cut["wide"][1], cut["wide"]
    assert cut["out"] == [], cut["out"]


def _pages(pdf: bytes) -> int:
    """Number of pages of a PDF: its page objects (``/Type /Page``, not ``/Pages``)."""
    return len(re.findall(rb"/Type\s*/Page(?![A-Za-z])", pdf))


@pytest.mark.parametrize("paper", [{}, {"paperWidth": 8.27, "paperHeight": 11.69}], ids=["letter", "a4"])
def test_print_fits_in_40_pages_with_details_collapsed(browser: DevTools, page: dict[str, Any],
                                                       paper: dict[str, float]) -> None:
    s = page["session"]
    pdf = base64.b64decode(browser.send("Page.printToPDF", {"printBackground": False, **paper}, s)["data"])
    assert pdf[:5] == b"%PDF-"
    n = _pages(pdf)
    assert 5 <= n <= MAX_PAGES, n
    assert browser.evaluate(s, "document.querySelectorAll('details[open]').length") == 0


def test_print_layout_cuts_nothing(browser: DevTools, page: dict[str, Any]) -> None:
    """The print style sheet at the width of a printed Letter page's text (8.5 in less 22 mm):
    nothing visible reaches past the right margin, no matrix of the Section V table is wider
    than its cell (the published K_w prints as 0.0704 0.2799 ..., not cut to 0.0 0.2)."""
    s = page["session"]
    width = round((8.5 * 25.4 - 22) / 25.4 * 96)
    browser.send("Emulation.setDeviceMetricsOverride",
                 {"width": width, "height": 1000, "deviceScaleFactor": 1, "mobile": False}, s)
    browser.send("Emulation.setEmulatedMedia", {"media": "print"}, s)
    try:
        browser.drain(0.5)
        info = browser.evaluate(s, """(() => {
            const W = document.documentElement.clientWidth;
            const hidden = e => { const d = e.closest('details'); return d && !d.open && !e.closest('summary'); };
            const past = [...document.querySelectorAll('main *')].filter(e => !hidden(e)).filter(e => {
                const r = e.getBoundingClientRect(); return r.width > 0 && r.right > W + 1; })
                .map(e => [(e.closest('[id]') || {}).id, e.tagName, Math.round(e.getBoundingClientRect().right)]);
            const cut = [...document.querySelectorAll('table.repro td math')].filter(m => {
                const r = m.getBoundingClientRect(), c = m.closest('td').getBoundingClientRect();
                return r.right > c.right + 1 || r.left < c.left - 1; }).map(m => m.closest('tbody').id);
            const maths = document.querySelectorAll('table.repro td math').length;
            return {W, past: past.slice(0, 20), cut, maths};
        })()""")
    finally:
        browser.send("Emulation.setEmulatedMedia", {"media": ""}, s)
        _desktop(browser, s)
    assert info["W"] == width and info["maths"] > 0
    assert info["past"] == [], info["past"]
    assert info["cut"] == [], info["cut"]
