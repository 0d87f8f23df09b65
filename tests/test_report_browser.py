"""The study report (``orchestrator report``) as a reader sees it: opened in headless Chromium.

Chromium (Debian's ``chromium``; ``cargo xtask test`` installs it when missing) is driven through
its DevTools protocol over a websocket (``websockets``, pinned in requirements.txt). Asserted:

* the page loads with no console error, no exception and no network request (only the page's
  own ``file:`` URL and ``data:`` images);
* every figure is decoded, and every panel of it (``data-panels``: the plot areas in pixels,
  written by the orchestrator from the figure's geometry) has rendered coloured pixels, i.e.
  data lines, not only axes and grid;
* the claims table is there, one row per claim, each with a verdict;
* a screenshot of the first screen is taken; with ``UPDATE_REPORT_SCREENSHOT=1`` it is written to
  ``docs/report-first-screen.png`` (the README shows it).
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import pytest
from websockets.sync.client import connect

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--window-size=1400,1000"]
VERDICTS = {"supported", "not supported", "not measured"}


@pytest.fixture(scope="module")
def report(orchestrator_bin, repo_root, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report")
    started = time.monotonic()
    done = subprocess.run([str(orchestrator_bin), "report", "--output-dir", str(out), "--quiet"],
                          cwd=repo_root, capture_output=True, text=True, timeout=600)
    print(f"report: {time.monotonic() - started:.1f} s, exit {done.returncode}")
    # The paper preset diverges on track-square: a finding of the report (on the page), exit 0
    # (--fail-on-divergence would make it 3).
    assert done.returncode == 0, done.stderr
    index = out / "index.html"
    assert index.exists()
    return index


class DevTools:
    """One page of a headless Chromium, over the DevTools protocol."""

    def __init__(self, websocket_url: str):
        self.ws = connect(websocket_url, max_size=None, open_timeout=30)
        self.next_id = 0
        self.events: list[dict] = []

    def call(self, method: str, timeout: float = 60.0, **params) -> dict:
        self.next_id += 1
        ident = self.next_id
        self.ws.send(json.dumps({"id": ident, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while True:
            message = json.loads(self.ws.recv(timeout=max(0.1, deadline - time.monotonic())))
            if message.get("id") == ident:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self.events.append(message)

    def wait_for(self, event: str, timeout: float = 60.0) -> dict:
        for message in self.events:
            if message.get("method") == event:
                return message
        deadline = time.monotonic() + timeout
        while True:
            message = json.loads(self.ws.recv(timeout=max(0.1, deadline - time.monotonic())))
            self.events.append(message)
            if message.get("method") == event:
                return message

    def evaluate(self, expression: str):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(result["exceptionDetails"])
        return result["result"].get("value")


@pytest.fixture(scope="module")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.fail("chromium is missing: `cargo xtask test` installs it (apt-get install chromium)")
    profile = tempfile.mkdtemp(prefix="report-chromium-")
    process = subprocess.Popen([CHROMIUM, *FLAGS, f"--user-data-dir={profile}",
                                "--remote-debugging-port=0", "about:blank"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        port_file = Path(profile) / "DevToolsActivePort"
        deadline = time.monotonic() + 60
        while not port_file.exists() or not port_file.read_text().strip():
            if time.monotonic() > deadline or process.poll() is not None:
                raise RuntimeError("chromium did not open its DevTools port")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30) as r:
            pages = [t for t in json.load(r) if t["type"] == "page"]
        yield pages[0]["webSocketDebuggerUrl"]
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def page(browser, report):
    tools = DevTools(browser)
    for domain in ("Page", "Runtime", "Log", "Network"):
        tools.call(f"{domain}.enable")
    tools.call("Emulation.setDeviceMetricsOverride", width=1400, height=1000,
               deviceScaleFactor=1, mobile=False)
    tools.call("Page.navigate", url=report.as_uri())
    tools.wait_for("Page.loadEventFired", timeout=120)
    # Every image decoded.
    tools.evaluate("Promise.all([...document.images].map(i => i.decode()))")
    return tools, report


def test_the_report_loads_without_errors_or_network(page):
    tools, report = page
    errors = [e for e in tools.events
              if e.get("method") == "Runtime.exceptionThrown"
              or (e.get("method") == "Runtime.consoleAPICalled"
                  and e["params"]["type"] in ("error", "assert"))
              or (e.get("method") == "Log.entryAdded"
                  and e["params"]["entry"]["level"] == "error")]
    assert not errors, errors
    requests = [e["params"]["request"]["url"] for e in tools.events
                if e.get("method") == "Network.requestWillBeSent"]
    print(f"{len(requests)} requests, of them data: {sum(u.startswith('data:') for u in requests)}")
    foreign = [u for u in requests if not u.startswith("data:") and u != report.as_uri()]
    assert not foreign, foreign
    assert report.as_uri() in requests


def test_every_figure_has_data_in_every_panel(page):
    tools, _ = page
    # Per figure and panel: the pixels that are not white, and those that carry colour (the
    # data lines: axes, grid and text are grey or black).
    figures = tools.evaluate("""
        [...document.querySelectorAll('img.figure')].map(img => {
          const canvas = document.createElement('canvas');
          canvas.width = img.naturalWidth; canvas.height = img.naturalHeight;
          const context = canvas.getContext('2d');
          context.drawImage(img, 0, 0);
          const panels = img.dataset.panels.split(';').filter(p => p).map(p => {
            const [x0, y0, x1, y1] = p.split(',').map(Number);
            const data = context.getImageData(x0, y0, x1 - x0, y1 - y0).data;
            let inked = 0, coloured = 0;
            for (let i = 0; i < data.length; i += 4) {
              const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
              if (r < 250 || g < 250 || b < 250) inked++;
              if (Math.max(r, g, b) - Math.min(r, g, b) > 40) coloured++;
            }
            return {inked, coloured, area: (x1 - x0) * (y1 - y0)};
          });
          return {alt: img.alt, width: img.naturalWidth, height: img.naturalHeight, panels};
        })
    """)
    assert len(figures) == 70, len(figures)  # 55 runs and 15 overlays
    for figure in figures:
        assert figure["width"] == 1600 and figure["height"] > 400, figure["alt"]
        assert len(figure["panels"]) >= 6, figure
        for k, panel in enumerate(figure["panels"]):
            assert panel["coloured"] > 100, f"{figure['alt']} panel {k}: {panel}"
            # Not painted over: data lines are thin.
            assert panel["inked"] < 0.9 * panel["area"], f"{figure['alt']} panel {k}: {panel}"
    print(f"{len(figures)} figures, {sum(len(f['panels']) for f in figures)} panels with data")


def test_the_claims_table_has_a_verdict_for_every_claim(page):
    tools, _ = page
    rows = tools.evaluate("""
        [...document.querySelectorAll('#claims-table tr')].slice(1)
            .map(tr => [...tr.cells].map(td => td.innerText))
    """)
    assert len(rows) >= 5, rows
    for claim, verdict, measured in rows:
        print(f"{verdict:>13}: {claim[:70]}")
        assert verdict in VERDICTS, verdict
        assert measured.strip(), claim
    # The claims that the study measures: chattering, offset, disturbance, identifier, PID.
    text = " ".join(row[0] for row in rows)
    for word in ("chattering", "offset", "disturbances", "identifier", "Ziegler-Nichols"):
        assert word in text, word


def test_first_screen_screenshot(page, repo_root, tmp_path):
    tools, _ = page
    tools.evaluate("window.scrollTo(0, 0)")
    shot = base64.b64decode(tools.call("Page.captureScreenshot", format="png")["data"])
    assert shot[:8] == b"\x89PNG\r\n\x1a\n"
    width = int.from_bytes(shot[16:20], "big")
    height = int.from_bytes(shot[20:24], "big")
    assert (width, height) == (1400, 1000)
    (tmp_path / "first-screen.png").write_bytes(shot)
    if os.environ.get("UPDATE_REPORT_SCREENSHOT") == "1":
        (repo_root / "docs" / "report-first-screen.png").write_bytes(shot)
