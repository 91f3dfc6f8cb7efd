"""A writer in another process: read it live, kill -9 it at random moments, fill its disk."""

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from _io_synthetic import make_fields, n_particles

from solver.io import RunWriter, open_run

SCRIPT = Path(__file__).with_name("_io_writer_proc.py")
ROOT = Path(__file__).resolve().parents[2]


def start_writer(path, n_snap, pause, limit=0, base=500, env=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "1", **(env or {})}
    proc = subprocess.Popen(
        [sys.executable, str(SCRIPT), str(path), str(n_snap), str(pause), str(limit), str(base)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    line = proc.stdout.readline()
    assert line.strip() == "ready", (line, proc.stderr.read())
    return proc


def assert_snapshots_intact(run, base=500):
    for info in run.snapshots:
        k = info.index
        want = make_fields(n_particles(k, base), k)
        got = run.read_snapshot(k)
        assert (info.step, info.n_particles) == (10 * k + 9, n_particles(k, base))
        for name in want:
            np.testing.assert_array_equal(got[name], want[name], err_msg=f"{name} of {k}")


@pytest.mark.timeout(60)
def test_live_reader_follows_a_running_writer(tmp_path):
    path = tmp_path / "live.h5"
    proc = start_writer(path, n_snap=12, pause=0.15)
    seen = []
    try:
        while proc.poll() is None:
            run = open_run(path)
            if run.status == "running" and run.n_snapshots:
                seen.append(run.n_snapshots)
                assert_snapshots_intact(run)
                assert len(run.series()["step"]) >= 10 * run.n_snapshots
            time.sleep(0.05)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == 0, proc.stderr.read()
    # the reader saw the run grow while it was running, and never a torn snapshot
    assert len(set(seen)) >= 3 and seen == sorted(seen)
    run = open_run(path)
    assert run.status == "finished" and run.n_snapshots == 12
    assert_snapshots_intact(run)


def _vtk_read(path: Path, step: int) -> tuple[int, np.ndarray]:
    """(number of steps, points of ``step``) as VTK's own reader sees the file.

    In a process of its own, as ParaView would read it, so that a reader that crashes fails
    this test and not the whole run: on a file whose ``Steps/Values`` was longer than its
    ``NSteps`` (a writer killed between the two, under an earlier commit order) VTK's reader
    corrupted its heap and aborted the process.
    """
    out = path.with_suffix(".npy")
    code = ("import sys, numpy, pyvista; r = pyvista.get_reader(sys.argv[1], force_ext='.vtkhdf'); "
            "n = r.reader.GetNumberOfSteps(); r.reader.SetStep(int(sys.argv[2])); "
            "numpy.save(sys.argv[3], r.read().points); print(n)")
    res = subprocess.run([sys.executable, "-c", code, str(path), str(step), str(out)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    return int(res.stdout), np.load(out)


@pytest.mark.timeout(120)
def test_kill9_at_random_moments_leaves_a_plainly_readable_file(tmp_path):
    pytest.importorskip("pyvista")
    rng = random.Random(5)
    committed = []
    for trial in range(8):
        path = tmp_path / f"kill{trial}.h5"
        proc = start_writer(path, n_snap=400, pause=0.0, base=3000)
        time.sleep(rng.uniform(0.05, 0.8))
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        with h5py.File(path, "r") as f:  # a plain open, file locking on: no recovery needed
            assert f["VTKHDF"].attrs["Type"] == b"PolyData"
        run = open_run(path)
        assert run.status == "failed" and "gone" in run.problem
        assert_snapshots_intact(run, base=3000)
        committed.append(run.n_snapshots)
        with h5py.File(path, "r") as f:
            n_vtk = int(f["VTKHDF/Steps"].attrs["NSteps"])
            n_times = f["VTKHDF/Steps/Values"].shape[0]
        # killed after NSteps and before progress, VTK lists one step more: its data complete
        assert run.n_snapshots <= n_times <= n_vtk <= run.n_snapshots + 1
        if n_vtk:
            k = n_vtk - 1
            steps, points = _vtk_read(path, k)
            assert steps == n_vtk
            np.testing.assert_array_equal(points, make_fields(n_particles(k, 3000), k)["x"])
    assert sum(c > 0 for c in committed) >= 5, committed  # the kills fell mid-run


@pytest.mark.timeout(120)
@pytest.mark.parametrize("n_flush", [1, 2, 3, 4])
def test_a_writer_gone_after_any_flush_of_a_commit_leaves_a_file_vtk_reads(tmp_path, n_flush):
    # the writer ends (os._exit, nothing closed) right after the n-th flush of snapshot 2's
    # commit: each state the commit order puts on disk, as a kill there would leave it
    pytest.importorskip("pyvista")
    path = tmp_path / "gone.h5"
    proc = start_writer(path, n_snap=5, pause=0.0, env={"IO_TEST_EXIT_AT": f"2:{n_flush}"})
    proc.wait(timeout=30)
    assert proc.returncode == 9, proc.stderr.read()
    run = open_run(path)
    assert run.n_snapshots == (3 if n_flush == 4 else 2)  # committed once progress says so
    assert_snapshots_intact(run)
    with h5py.File(path, "r") as f:
        n_vtk = int(f["VTKHDF/Steps"].attrs["NSteps"])
        assert f["VTKHDF/Steps/Values"].shape[0] <= n_vtk
    assert n_vtk == (2 if n_flush == 1 else 3)
    for k in range(n_vtk):  # every step VTK sees has all its points (the last one's too)
        steps, points = _vtk_read(path, k)
        assert steps == n_vtk
        np.testing.assert_array_equal(points, make_fields(n_particles(k), k)["x"])


@pytest.mark.timeout(60)
def test_resume_after_kill_continues_the_file(tmp_path):
    path = tmp_path / "resume.h5"
    proc = start_writer(path, n_snap=400, pause=0.0)
    while True:
        line = proc.stdout.readline()
        if line.startswith("snap 2"):
            break
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    before = open_run(path).n_snapshots
    assert before >= 3
    writer, state = RunWriter.resume(path)
    assert (state.index, state.step) == (before - 1, 10 * (before - 1) + 9)
    k = before
    writer.write_snapshot(1e-7 * k, 10 * k + 9, make_fields(n_particles(k), k))
    writer.finish({"v_r": 1.0})
    run = open_run(path)
    assert run.status == "finished" and run.n_snapshots == before + 1
    assert_snapshots_intact(run)
    assert len(run.series()["step"]) == 10 * before  # rows past the restart snapshot dropped


@pytest.mark.timeout(60)
def test_full_disk_mid_run_keeps_earlier_snapshots(tmp_path):
    # RLIMIT_FSIZE makes writes past 4 MiB fail with EFBIG, as a full disk would (ENOSPC)
    path = tmp_path / "full.h5"
    proc = start_writer(path, n_snap=100, pause=0.0, limit=4 * 2**20, base=3000)
    out, err = proc.communicate(timeout=50)
    assert proc.returncode == 3, (out, err)
    assert "could not write a snapshot" in out and "earlier snapshots are intact" in out
    run = open_run(path)
    assert run.status == "failed" and run.n_snapshots >= 2
    assert_snapshots_intact(run, base=3000)
