"""Time per slider update of the analytical view on the server (target: < 100 ms).

One "update" is what a released slider costs the server: the state update (both models on the
V0 grid, the design sweep), the read-out HTML and the in-place Bokeh source changes, with the
view attached to a Bokeh document as in a served session (so the document events are built).

The SPH view's cost per time-slider move (target: < 200 ms at 100k particles) is measured on a
synthetic run file of ``--particles`` particles (written with :class:`solver.io.RunWriter`), per
view (the default side section, and the oblique 3D view of every particle) and per display mode:
the off-screen PNG render (the static image) or the vtk.js scene serialisation of Panel's VTK
pane (the browser's own rendering is not included). Each snapshot is visited twice: the first
visit reads it from the file ("cold"), the second finds it in the snapshot cache ("cached").

Run: ``python benchmarks/bench_explorer.py [--repeats N] [--particles N]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import panel as pn
import param
from bokeh.document import Document

from explorer.state import AnalyticalState
from explorer.views import AnalyticalView


def release(slider, value):
    with param.edit_constant(slider):
        slider.param.update(value=value, value_throttled=value)


def _stats(label: str, times: list[float]) -> None:
    ms = sorted(t * 1e3 for t in times)
    p95 = ms[min(len(ms) - 1, int(0.95 * len(ms)))]
    print(f"{label:<78s} median {statistics.median(ms):7.2f} ms   p95 {p95:7.2f} ms   "
          f"max {ms[-1]:7.2f} ms   (n={len(ms)})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=40)
    parser.add_argument("--particles", type=int, default=100_000,
                        help="particles of the synthetic run for the SPH view (0: skip)")
    args = parser.parse_args()
    pn.extension(inline=True)

    state = AnalyticalState()
    values = [2.0 + 0.1 * (i % 60) for i in range(args.repeats)]
    times = []
    for h1 in values:
        t0 = time.perf_counter()
        state.update(h1_mm=h1)
        times.append(time.perf_counter() - t0)
    _stats("state.update(h1_mm), total kept (sweep cached)", times)

    free = AnalyticalState(constraint="free")
    times = []
    for h1 in values:
        t0 = time.perf_counter()
        free.update(h1_mm=h1)
        times.append(time.perf_counter() - t0)
    _stats("state.update(h1_mm), free (sweep recomputed)", times)

    times = []
    for i in range(args.repeats):
        t0 = time.perf_counter()
        state.update(v0=300.0 + 10.0 * (i % 60))
        times.append(time.perf_counter() - t0)
    _stats("state.update(v0) (sweep recomputed)", times)

    view = AnalyticalView()
    doc = Document()
    pn.panel(view).get_root(doc)  # attach the Bokeh models as a served session does
    for name, slider, vals in (("h1 slider release (view, in a document)", view.h1, values),
                               ("V0 slider release (view, in a document)", view.v0,
                                [300.0 + 10.0 * (i % 60) for i in range(args.repeats)])):
        times = []
        for v in vals:
            t0 = time.perf_counter()
            release(slider, v)
            times.append(time.perf_counter() - t0)
        assert view.last_error == "", view.last_error
        _stats(name, times)
    print("target: < 100 ms per update on the server")
    if args.particles > 0:
        bench_sph(args.particles, max(args.repeats // 8, 3))


def _synthetic_run(path: Path, n: int, n_snapshots: int = 8) -> None:
    from solver.io import RunWriter

    rng = np.random.default_rng(0)
    x = rng.uniform(-0.02, 0.02, (n, 3))
    w = RunWriter(path, overwrite=True)
    w.write_metadata({"target": {"ceramic_mm": 3.0, "backing_mm": 7.0},
                      "resolution": {"spacing_mm": 1.0}, "run": {}}, {})
    for i in range(n_snapshots):
        x = x + rng.normal(0, 1e-5, (n, 3))
        w.write_snapshot(i * 1e-6, i, {"x": x, "damage": rng.uniform(0, 1, n),
                                        "v": rng.normal(0, 100, (n, 3)),
                                        "mat": rng.integers(0, 3, n).astype(np.int32)})
        w.append_series({"time": i * 1e-6, "v_proj": 675.0 - i})
    w.finish({"v_r": 600.0})


def bench_sph(n: int, repeats: int, n_snapshots: int = 8) -> None:
    from explorer.data import SnapshotCache
    from explorer.run_views import SPHView

    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    with tempfile.TemporaryDirectory() as tmp:
        _synthetic_run(Path(tmp) / "bench.h5", n, n_snapshots)
        for mode in ("interactive (vtk.js)", "static image"):
            for view in ("section", "oblique"):
                view_obj = SPHView(tmp, refresh_ms=0, render_mode=mode, cache=SnapshotCache())
                doc = Document()
                pn.panel(view_obj).get_root(doc)
                view_obj.view.value = view
                shown = view_obj.time_label.object.split('data-shown="')[1].split('"')[0]
                cold, cached = [], []
                for times in (cold, cached):
                    for i in range(n_snapshots):
                        t0 = time.perf_counter()
                        release(view_obj.time, (i + 1) % n_snapshots)
                        times.append(time.perf_counter() - t0)
                for label, times in (("cold", cold), ("cached", cached)):
                    _stats(f"SPH slider, {n} particles, {view} ({shown} shown), {mode}, {label}",
                           times)
    print("target: < 200 ms per SPH time-slider move on the server at 100k particles")


if __name__ == "__main__":
    main()
