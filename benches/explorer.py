"""The design explorer's latency (issue 14): how long a parameter change
takes to reach updated metrics and drawing, and how long a 40 x 40 sweep
around the design takes.

Three measurements, on the paper's design under the paper's DC motor
(pneumatic cylinder, plastic impacts, until="settled", time limit 4 s,
dt = 1e-4 s: the explorer's defaults):

    server   the work one change triggers, in the server process, without a
             browser, for --repeat values of d: "server" is
             Explorer._compute (simulate to the settled motion, check_motor,
             the 121 x 121 kinematic dwell map -- reused, as in the app,
             since over d x e a new d moves only the design on it -- the
             drawing's glyph data) and Explorer._show (the views' Bokeh
             models updated: those whose data changed);
             "drawing" the drawing's part of it (Explorer._draw: the
             points from isl.kinematics and the glyphs' columns, and
             MechanismView.show: the sources' data replaced); "metrics"
             server minus drawing; "scrub" one crank-angle step (the
             player's: Explorer.redraw, the moving glyphs only)
    browser  the whole round trip in headless Chromium (Playwright): a new
             value of d typed into its box and Enter pressed, until the
             page shows the new right dwell AND the drawing's right stop
             has moved to l1 + d (the Bokeh source's data in the page),
             plus one animation frame for the canvas to paint (a
             requestAnimationFrame poller in the page timestamps it;
             performance.now() at the key press and then, so the figure
             includes the websocket both ways, the work and the page's
             rendering)
    sweep    state.sweep_around over 40 x 40 (d, e) at ±5 % of the design
             (isl.sweep in 8 parts, so the page can show progress), as the
             "sweep around this design" button runs it

Each prints its median, min and max [ms] and the load average before it
(the machine is shared: figures taken while others compile are noisy).

    python benches/explorer.py [--repeat N] [--no-browser] [--screenshot PATH]

--screenshot PATH also writes the page (after a sweep) as a PNG, e.g. the
README's docs/img/explorer.png.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import socket
import statistics
import time

import numpy as np

import islider_rs as isl
from islider_rs.explorer import Explorer, drawing, free_port, serve, state


def _stats(name: str, ms: list[float]) -> None:
    print(
        f"{name:8s} median {statistics.median(ms):8.1f} ms   min {min(ms):8.1f}   "
        f"max {max(ms):8.1f}   (n = {len(ms)}, load {os.getloadavg()[0]:.2f})",
        flush=True,
    )


def bench_server(repeat: int) -> None:
    app = Explorer()
    ds = np.linspace(0.150, 0.160, repeat)
    metrics, drawing, both, scrub = [], [], [], []
    for i, d in enumerate(ds):
        setting = app.read()
        setting = state.Setting(
            setting.params.replace(d=float(d)), setting.drive, setting.options, setting.limits
        )
        theta = 0.7 + 0.01 * i
        t0 = time.perf_counter()
        app._show(app._compute(setting, theta, "d", "e"))
        t1 = time.perf_counter()
        pic, note = app._draw(setting.params, theta + 0.005)
        app.drawing.show(pic)
        t2 = time.perf_counter()
        assert note == "" and pic is not None
        app.theta.value = (5 * i) % 360  # the player's step: the moving glyphs only
        t3 = time.perf_counter()
        both.append(1e3 * (t1 - t0))
        drawing.append(1e3 * (t2 - t1))
        metrics.append(both[-1] - drawing[-1])
        scrub.append(1e3 * (t3 - t2))
    _stats("metrics", metrics)
    _stats("drawing", drawing)
    _stats("server", both)
    _stats("scrub", scrub)
    app.pool.shutdown()


_DEEP_TEXT = """
(sel) => {
  const find = (root) => {
    const hit = root.querySelector(sel);
    if (hit) return hit;
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) { const h = find(el.shadowRoot); if (h) return h; }
    }
    return null;
  };
  const el = find(document);
  return el ? el.textContent : null;
}
"""

_WATCH = """
([sel, old, face]) => {
  window.__changed = null;
  window.__text = null;
  window.__moved = null;
  const stops = Bokeh.documents[0].get_model_by_name('isl-mech-stops');
  const moved = () => Math.abs(stops.data.left[0] - face) < 1e-6;
  const find = (root) => {
    const hit = root.querySelector(sel);
    if (hit) return hit;
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) { const h = find(el.shadowRoot); if (h) return h; }
    }
    return null;
  };
  const poll = () => {
    const el = find(document);
    if (window.__text === null && el && el.textContent !== old) window.__text = performance.now();
    if (window.__moved === null && moved()) window.__moved = performance.now();
    if (window.__text !== null && window.__moved !== null) {
      requestAnimationFrame(() => { window.__changed = performance.now(); });  // painted
      return;
    }
    requestAnimationFrame(poll);
  };
  requestAnimationFrame(poll);
}
"""


def bench_browser(repeat: int, screenshot: str | None) -> None:
    from playwright.sync_api import expect, sync_playwright

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("browser  skipped: no chromium (apt-get install chromium)")
        return
    port = free_port()
    server = serve(port=port, show=False, threaded=True)
    url = f"http://127.0.0.1:{port}/"
    for _ in range(300):  # until it listens (a GET would start a session each time)
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                break
        except OSError:
            time.sleep(0.1)
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1500, "height": 1250})
            page.goto(url, timeout=120_000)
            right = page.locator("#m-dwell_right")
            expect(right).to_have_text(re.compile(r"\d+(\.\d+)? ms"), timeout=30_000)
            box = page.locator(".isl-text-d input")
            ms, text_ms, moved_ms = [], [], []
            for i in range(repeat):
                d = float(f"{150.0 + 10.0 * (i + 1) / repeat:.6g}")  # as typed
                old = page.evaluate(_DEEP_TEXT, "#m-dwell_right")
                box.fill(f"{d:.6g}")
                # where the drawing's right stop face will be: l1 + d, plus half the box
                face = drawing.frame(isl.Params(d=d / 1e3)).static["stops"]["left"][0]
                page.evaluate(_WATCH, ["#m-dwell_right", old, face])
                t_press = page.evaluate("performance.now()")
                box.press("Enter")
                page.wait_for_function("window.__changed !== null", timeout=10_000)
                ms.append(page.evaluate("window.__changed") - t_press)
                text_ms.append(page.evaluate("window.__text") - t_press)
                moved_ms.append(page.evaluate("window.__moved") - t_press)
            _stats("text", text_ms)
            _stats("moved", moved_ms)
            _stats("browser", ms)
            if screenshot:
                box.fill("160")
                box.press("Enter")
                page.get_by_text("sweep around this design", exact=True).first.click()
                page.get_by_role("button", name="run the sweep").click()
                expect(page.locator(".isl-sweep-status")).to_contain_text(
                    "designs in", timeout=120_000
                )
                page.wait_for_timeout(1000)  # let the canvases paint
                sweep_shot = screenshot.replace(".png", "-sweep.png")
                page.screenshot(path=sweep_shot, full_page=True)
                print(f"wrote {sweep_shot}")
                page.get_by_text("design", exact=True).first.click()
                expect(right).to_have_text(re.compile(r"\d+(\.\d+)? ms"), timeout=30_000)
                page.wait_for_timeout(1500)  # the canvases
                page.screenshot(path=screenshot, full_page=True)
                print(f"wrote {screenshot}")
            browser.close()
    finally:
        server.stop()


def bench_sweep(repeat: int) -> None:
    app = Explorer()
    s = app.read()
    xv = state.around(s.params.d, 0.05, 40)
    yv = state.around(s.params.e, 0.05, 40)
    ms = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        state.sweep_around(s, "d", "e", xv, yv)
        ms.append(1e3 * (time.perf_counter() - t0))
    _stats("sweep", ms)
    app.pool.shutdown()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20, help="changes timed (default 20)")
    ap.add_argument("--sweeps", type=int, default=3, help="40 x 40 sweeps timed (default 3)")
    ap.add_argument("--no-browser", action="store_true", help="skip the browser round trip")
    ap.add_argument("--screenshot", metavar="PATH", help="write the page as a PNG")
    args = ap.parse_args()
    print(f"islider_rs {isl.__version__}, {os.cpu_count()} cores", flush=True)
    bench_server(args.repeat)
    if not args.no_browser:
        bench_browser(args.repeat, args.screenshot)
    bench_sweep(args.sweeps)


if __name__ == "__main__":
    main()
