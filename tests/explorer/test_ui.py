"""End to end in a real headless browser: serve the app, move sliders, read the numbers.

Needs Debian's chromium at /usr/bin/chromium (``apt-get install -y chromium``), driven by
Playwright. Screenshots go to the test's temporary folder; with ARMOUR_SCREENSHOTS=1 the
analytical view's one also replaces docs/explorer.png (the README's picture). The SPH tab's
screenshot must show the damage scalar bar and the section's spheres; the comparison tab two
runs; the exports a PNG and a movie.
"""

from __future__ import annotations

import io
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from _runfiles import FLAGS, write_run
from PIL import Image

CHROMIUM = "/usr/bin/chromium"
ROOT = Path(__file__).resolve().parents[2]

pytestmark = [
    pytest.mark.ui,
    pytest.mark.timeout(240),
    pytest.mark.skipif(not Path(CHROMIUM).exists(),
                       reason=f"no chromium at {CHROMIUM} (apt-get install -y chromium)"),
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def served(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    write_run(runs / "another.h5", n_snapshots=2, v0=500.0)  # listed (and chosen) first
    write_run(runs / "sample.h5", n_snapshots=4, v0=675.0)
    (runs / "broken.h5").write_bytes(b"not a run file")
    port = _free_port()
    log = open(tmp_path / "serve.log", "w")
    proc = subprocess.Popen(  # this interpreter's Panel (a copied venv's scripts may not be)
        [sys.executable, "-m", "panel", "serve", str(ROOT / "explorer" / "app.py"),
         "--port", str(port),
         "--address", "127.0.0.1", "--args", "--runs", str(runs)],
        stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path,
        env={**os.environ, "NUMBA_NUM_THREADS": "1"},
    )
    url = f"http://127.0.0.1:{port}/app"
    try:
        # the first page builds the whole app (numba-compiled models, scenes): on a loaded
        # machine one request can take tens of seconds, so wait for it rather than re-asking
        deadline = time.monotonic() + 180
        while True:
            try:
                urllib.request.urlopen(url, timeout=60).read()
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError((tmp_path / "serve.log").read_text()) from None
                time.sleep(0.5)
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def _wait_attr(page, selector, attr, predicate, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while True:
        value = page.locator(selector).first.get_attribute(attr)
        if value is not None and predicate(value):
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"{selector}[{attr}] stayed {value!r}")
        time.sleep(0.05)


def test_dashboard_in_a_browser(served, tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    from solver.analytic import evaluate, paper_projectile, paper_target

    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        page.goto(served)
        page.wait_for_selector("#readout-modified-v_r", timeout=60_000)
        assert float(page.locator(".readout-inputs").get_attribute("data-h1-mm")) == 3.0

        # move the ceramic-thickness slider (the first slider) five steps of 0.1 mm
        handle = page.locator(".noUi-handle:visible").first
        handle.focus()
        t0 = time.monotonic()
        for _ in range(5):
            handle.press("ArrowRight")
        h1 = float(_wait_attr(page, ".readout-inputs", "data-h1-mm",
                              lambda v: abs(float(v) - 3.5) < 1e-9))
        print(f"\nslider keys -> read-out updated in {time.monotonic() - t0:.2f} s (5 updates)")
        h2 = float(page.locator(".readout-inputs").get_attribute("data-h2-mm"))
        assert h2 == pytest.approx(10.0 - h1)
        for model in ("florence", "modified"):
            cell = page.locator(f"#readout-{model}-v_r")
            want = float(evaluate(model, paper_target(h1_mm=h1, h2_mm=h2), paper_projectile(),
                                  [675.0]).v_r[0])
            assert float(cell.get_attribute("data-value")) == pytest.approx(want, rel=1e-12)
            assert cell.inner_text().strip() == f"{want:.1f}"
        # and back to the paper's 3/7 mm case for the README's screenshot (table 4/6 points)
        for _ in range(5):
            handle.press("ArrowLeft")
        h1 = float(_wait_attr(page, ".readout-inputs", "data-h1-mm",
                              lambda v: abs(float(v) - 3.0) < 1e-9))
        h2 = float(page.locator(".readout-inputs").get_attribute("data-h2-mm"))
        want = float(evaluate("modified", paper_target(h1_mm=h1, h2_mm=h2), paper_projectile(),
                              [675.0]).v_r[0])
        assert float(page.locator("#readout-modified-v_r").get_attribute(
            "data-value")) == pytest.approx(want, rel=1e-12)
        time.sleep(0.5)
        shot = tmp_path / "explorer.png"
        page.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 10_000  # a rendered page, not a blank one
        if os.environ.get("ARMOUR_SCREENSHOTS") == "1":
            shutil.copyfile(shot, ROOT / "docs" / "explorer.png")

        # the SPH tab: choose the sample run, move the time slider back one snapshot
        page.locator(".bk-tab", has_text="SPH runs").click()
        _wait_attr(page, ".snapshot-time", "data-index", lambda v: v == "1")  # "another"
        assert page.locator('tr.run-row[data-run="broken"]').get_attribute(
            "data-status") == "corrupt"
        select = page.locator("select:visible").first
        label = next(o for o in select.locator("option").all_inner_texts()
                     if o.startswith("sample"))
        select.select_option(label=label)
        _wait_attr(page, ".snapshot-time", "data-index", lambda v: v == "3")
        time_handle = page.locator(".noUi-handle:visible").first
        time_handle.focus()
        time_handle.press("ArrowLeft")
        _wait_attr(page, ".snapshot-time", "data-index", lambda v: v == "2")
        t_us = float(page.locator(".snapshot-time").get_attribute("data-time-us"))
        assert t_us == pytest.approx(4.0)  # snapshots every 2 us in the sample
        # the default view is the section; its legend is the damage scalar bar (0-1)
        assert page.locator(".snapshot-time").get_attribute("data-view") == "section"
        shown = int(page.locator(".snapshot-time").get_attribute("data-shown"))
        assert 0 < shown < 5800                                  # a slab, not the whole model
        bar = page.locator(".scalar-bar").first
        assert bar.get_attribute("data-title") == "damage (-)"
        assert (float(bar.get_attribute("data-min")), float(bar.get_attribute("data-max"))) \
            == (0.0, 1.0)
        time.sleep(2.0)  # let vtk.js draw
        shot = tmp_path / "explorer_sph.png"
        page.screenshot(path=str(shot))
        image = np.asarray(Image.open(shot).convert("RGB")).astype(int)
        colours = _box_pixels(image, page.locator(".scalar-bar-colours").first)
        assert _yellow(colours[: len(colours) // 4]).any()       # damage 1 at the top
        assert _dark_blue(colours[-len(colours) // 4:]).any()    # damage 0 at the bottom
        scene = _box_pixels(image, page.locator(".bk-panel-models-vtk-VTKSynchronizedPlot")
                            .first)
        # the section's spheres: the intact target (dark blue) and the damaged cone (yellow)
        assert _dark_blue(scene).sum() > 500 and _yellow(scene).sum() > 200

        # exports: the current view as a PNG, the run as a GIF
        with page.expect_download(timeout=120_000) as png_download:
            page.locator("button", has_text="PNG of this view").click()
        png = Image.open(png_download.value.path())
        assert png.format == "PNG" and png.size == (1200, 800)
        with page.expect_download(timeout=180_000) as gif_download:
            page.locator("button", has_text="GIF of the run").click()
        gif = Image.open(io.BytesIO(Path(gif_download.value.path()).read_bytes()))
        assert gif.format == "GIF" and gif.n_frames == 4          # one frame per snapshot

        # the comparison: two runs at one time, each drawn
        page.locator(".bk-tab", has_text="Compare runs").click()
        _wait_attr(page, '.compare-time[data-side="B"]', "data-run", lambda v: v != "")
        runs = {page.locator(f'.compare-time[data-side="{s}"]').get_attribute("data-run")
                for s in "AB"}
        assert runs == {"another", "sample"}
        times = {page.locator(f'.compare-time[data-side="{s}"]').get_attribute("data-time-us")
                 for s in "AB"}
        assert times == {"2.0"}              # both at the latest time both reached (2 us)
        time.sleep(2.0)
        shot = tmp_path / "explorer_compare.png"
        page.screenshot(path=str(shot))
        image = np.asarray(Image.open(shot).convert("RGB")).astype(int)
        panes = page.locator(".bk-panel-models-vtk-VTKSynchronizedPlot:visible").all()
        assert len(panes) == 2
        for pane in panes:
            assert _dark_blue(_box_pixels(image, pane)).sum() > 200
        # linked cameras: turning run A's scene turns run B's the same way
        before = _compare_cameras(page)
        box = panes[0].bounding_box()
        page.mouse.move(box["x"] + box["width"] * 0.5, box["y"] + box["height"] * 0.5)
        page.mouse.down()
        page.mouse.move(box["x"] + box["width"] * 0.7, box["y"] + box["height"] * 0.4, steps=8)
        page.mouse.up()
        time.sleep(1.0)
        after = _compare_cameras(page)
        assert after[0] != before[0]                              # A turned
        assert after[1] == pytest.approx(after[0], abs=1e-6)      # and B with it
        browser.close()


def _compare_cameras(page):
    """Camera positions of the two vtk.js models of the comparison (the last two made)."""
    return page.evaluate("""() => {
        const models = [...Bokeh.documents[0]._all_models.values()].filter(
            m => m.constructor.__name__ === "VTKSynchronizedPlot" && m.camera);
        return models.slice(-2).map(m => m.camera.position);
    }""")


def _box_pixels(image, locator):
    """The screenshot's pixels inside an element's box, as (n, 3)."""
    box = locator.bounding_box()
    assert box is not None, "element not laid out"
    x0, y0 = int(box["x"]), int(box["y"])
    x1, y1 = int(box["x"] + box["width"]), int(box["y"] + box["height"])
    return image[max(y0, 0):y1, max(x0, 0):x1].reshape(-1, 3)


def _yellow(pixels):
    return (pixels[:, 0] > 200) & (pixels[:, 1] > 190) & (pixels[:, 2] < 110)


def _dark_blue(pixels):
    return (pixels[:, 0] < 90) & (pixels[:, 1] < 40) & (pixels[:, 2] > 110)
