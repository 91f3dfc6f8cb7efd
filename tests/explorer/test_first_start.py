"""The first start: an empty runs folder gets the paper's 3/7 mm case running in the background,
and the dashboard serves while it runs (the test stops the sample long before it ends)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
from _serving import CHROMIUM, get, serving

pytestmark = [pytest.mark.ui, pytest.mark.timeout(300),
              pytest.mark.skipif(not Path("/proc/self/task").is_dir(),
                                 reason="finds the sample's process in Linux /proc")]


def _solver_children(pid: int) -> list[int]:
    """Direct children of ``pid`` that run ``python -m solver`` (Linux /proc)."""
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            children = [int(c) for c in (task / "children").read_text().split()]
            out += [c for c in children
                    if b"solver" in Path(f"/proc/{c}/cmdline").read_bytes().split(b"\0")]
        except OSError:
            pass
    return out


def _sph_tab_follows_the_sample(url, tmp_path):
    """In the browser: the SPH tab lists the sample as running, with its output and progress."""
    sync_api = pytest.importorskip("playwright.sync_api")
    from _runfiles import FLAGS

    from explorer.first_start import SAMPLE_NAME

    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        page.goto(url)
        page.locator(".bk-tab", has_text="SPH runs").click(timeout=90_000)
        page.wait_for_selector(f'tr.run-row[data-run="{SAMPLE_NAME}"][data-status="running"]',
                               timeout=60_000)
        status = page.locator('.run-form-status[data-state="running"]')
        status.wait_for(timeout=30_000)
        assert SAMPLE_NAME in status.inner_text()
        page.wait_for_selector(".run-progress", timeout=30_000)
        page.screenshot(path=str(tmp_path / "first_start.png"), full_page=True)
        browser.close()


def test_the_app_serves_while_the_first_start_sample_runs(tmp_path):
    from explorer.data import RunCatalogue
    from explorer.first_start import SAMPLE_NAME

    runs = tmp_path / "runs"           # not there yet: the first start creates it
    samples: list[int] = []
    with serving(runs, tmp_path) as (url, server):   # the first session starts the sample
        try:
            samples = _solver_children(server.pid)
            assert len(samples) == 1, (tmp_path / "serve.log").read_text()
            argv = Path(f"/proc/{samples[0]}/cmdline").read_bytes().split(b"\0")
            assert argv[4].endswith(b"paper_3_7.toml") and b"--quarter" in argv
            assert get(url, 120) < 120  # a second session is served while the sample computes
            deadline = time.monotonic() + 60
            while not (runs / f"{SAMPLE_NAME}.h5").exists() and time.monotonic() < deadline:
                time.sleep(0.2)
            entry = RunCatalogue(runs).entry(SAMPLE_NAME)
            assert entry.status == "running", entry.problem
            c = entry.case
            assert (c["h1_mm"], c["h2_mm"], c["v0"], c["quarter"]) == (3.0, 7.0, 675.0, True)
            assert (runs / f"{SAMPLE_NAME}.log").exists()
            assert Path(f"/proc/{samples[0]}").exists()  # still computing: nothing waited
            if Path(CHROMIUM).exists():
                _sph_tab_follows_the_sample(url, tmp_path)
        finally:
            for pid in samples or _solver_children(server.pid):
                try:                   # the sample runs in its own session: stop it here
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
