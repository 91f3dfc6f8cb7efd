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


def start_writer(path, n_snap, pause, limit=0, base=500):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "1"}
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

    In a process of its own, as ParaView would read it: VTK carries its own HDF5 library, and
    reading in this process, which holds h5py handles of the same file, aborted the whole
    test run about one time in five (40 kills read this way: no abort).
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
        if run.n_snapshots:
            k = run.n_snapshots - 1
            steps, points = _vtk_read(path, k)
            assert steps == run.n_snapshots
            np.testing.assert_array_equal(points, make_fields(n_particles(k, 3000), k)["x"])
    assert sum(c > 0 for c in committed) >= 5, committed  # the kills fell mid-run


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
