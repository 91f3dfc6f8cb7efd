"""Serve the dashboard in a subprocess for a test (helpers; used by the UI tests)."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = "/usr/bin/chromium"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get(url: str, timeout_s: float) -> float:
    """Seconds one GET of the app took (it builds a whole session); asserts HTTP 200."""
    t0 = time.monotonic()
    with urllib.request.urlopen(url, timeout=timeout_s) as response:
        assert response.status == 200
        response.read()
    return time.monotonic() - t0


@contextlib.contextmanager
def serving(runs: Path, workdir: Path, wait_s: float = 180.0):
    """``panel serve explorer/app.py --args --runs RUNS``; yields ``(url, process)``.

    The first page is fetched before yielding: it builds the whole app (numba-compiled models,
    scenes), which on a loaded machine takes tens of seconds, so it is waited for rather than
    asked again.
    """
    port = free_port()
    log_path = workdir / "serve.log"
    log = open(log_path, "w")
    proc = subprocess.Popen(  # this interpreter's Panel (a copied venv's scripts may not be)
        [sys.executable, "-m", "panel", "serve", str(ROOT / "explorer" / "app.py"),
         "--port", str(port), "--address", "127.0.0.1", "--args", "--runs", str(runs)],
        stdout=log, stderr=subprocess.STDOUT, cwd=workdir,
        env={**os.environ, "NUMBA_NUM_THREADS": "1"},
    )
    url = f"http://127.0.0.1:{port}/app"
    try:
        deadline = time.monotonic() + wait_s
        while True:
            try:
                get(url, 60)
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(log_path.read_text()) from None
                time.sleep(0.5)
        yield url, proc
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()
