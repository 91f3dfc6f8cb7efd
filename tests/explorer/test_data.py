"""The run catalogue: finished, running, killed, corrupt and foreign files, and its boundary."""

import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from _runfiles import lattice, write_run, write_search

from explorer.data import RunCatalogue, case_summary, field_values, run_summary


def by_name(cat):
    return {e.name: e for e in cat.entries()}


def test_finished_run_is_listed_with_case_and_summary(runs_dir):
    write_run(runs_dir / "a.h5", n_snapshots=3, v0=800.0, h1=6e-3, h2=4e-3)
    e = by_name(RunCatalogue(runs_dir))["a"]
    assert e.status == "finished" and e.n_snapshots == 3 and e.problem == ""
    assert e.case["h1_mm"] == pytest.approx(6.0) and e.case["h2_mm"] == pytest.approx(4.0)
    assert e.case["v0"] == 800.0
    assert e.summary["v_r"] == 612.5
    assert e.summary["cone_radius_mm"] == pytest.approx(9.1)  # stored as 9.1e-3 m
    assert "6/4 mm" in e.label() and "finished" in e.label()


def test_bad_files_show_as_corrupt_and_break_nothing(runs_dir):
    write_run(runs_dir / "good.h5")
    (runs_dir / "garbage.h5").write_bytes(b"this is not HDF5 at all" * 10)
    with h5py.File(runs_dir / "foreign.h5", "w") as f:
        f["data"] = np.arange(5)
    write_run(runs_dir / "cut.h5")
    data = (runs_dir / "cut.h5").read_bytes()
    (runs_dir / "cut.h5").write_bytes(data[: len(data) // 3])
    (runs_dir / "notes.txt").write_text("not a run")
    entries = by_name(RunCatalogue(runs_dir))
    assert set(entries) == {"good", "garbage", "foreign", "cut"}
    for name in ("garbage", "foreign", "cut"):
        assert entries[name].status == "corrupt", name
        assert entries[name].problem
        assert str(runs_dir) not in entries[name].problem  # names, not paths, are shown
    assert "not a run file" in entries["foreign"].problem
    assert entries["good"].status == "finished"
    cat = RunCatalogue(runs_dir)
    with pytest.raises(ValueError, match="cannot be read"):
        cat.open("garbage")
    assert cat.open("good").n_snapshots == 3


def test_nothing_outside_the_directory_is_opened(runs_dir, tmp_path):
    outside = write_run(tmp_path / "outside.h5")
    (runs_dir / "link.h5").symlink_to(outside)
    (runs_dir / "dir.h5").mkdir()
    cat = RunCatalogue(runs_dir)
    assert cat.names() == []
    for name in ("link", "../outside", str(outside), "dir"):
        with pytest.raises(KeyError):
            cat.open(name)


def test_missing_directory_is_an_empty_catalogue(tmp_path):
    assert RunCatalogue(tmp_path / "nope").entries() == []


def test_running_run_grows_then_finishes(runs_dir):
    from solver.io import RunWriter

    x, mat, _ = lattice()
    w = RunWriter(runs_dir / "live.h5", overwrite=True)
    w.write_metadata({"target": {"ceramic_mm": 3.0, "backing_mm": 7.0}}, {})
    w.write_snapshot(0.0, 0, {"x": x, "damage": np.zeros(len(x)), "mat": mat})
    cat = RunCatalogue(runs_dir)
    e = cat.entry("live")
    assert (e.status, e.n_snapshots) == ("running", 1)
    w.write_snapshot(1e-6, 1, {"x": x, "damage": np.zeros(len(x)), "mat": mat})
    assert cat.entry("live").n_snapshots == 2
    w.finish({"v_r": 100.0})
    e = cat.entry("live")
    assert (e.status, e.summary["v_r"]) == ("finished", 100.0)


def test_killed_writer_shows_as_failed(runs_dir):
    script = f"""
import os, sys
sys.path.insert(0, {str(Path(__file__).parent)!r})
from _runfiles import write_run
write_run({str(runs_dir / 'killed.h5')!r}, n_snapshots=2, finish=False)
os._exit(9)
"""
    subprocess.run([sys.executable, "-c", script], check=False, timeout=120,
                   env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    e = RunCatalogue(runs_dir).entry("killed")
    assert e.status == "failed"
    assert e.n_snapshots == 2
    assert "gone" in e.problem


def test_case_summary_reads_both_stored_forms():
    si = {"target": {"h1": 0.003, "h2": 0.007}, "projectile": {"v0": 675.0},
          "resolution": {"spacing": 0.0006}, "run": {"quarter": True}}
    edge = {"target": {"ceramic_mm": 3.0, "backing_mm": 7.0}, "projectile": {"v0": 675.0},
            "resolution": {"spacing_mm": 0.6}, "run": {"quarter": True}}
    a, b = case_summary(si), case_summary(edge)
    for key in ("h1_mm", "h2_mm", "v0", "spacing_mm", "quarter"):
        assert a[key] == pytest.approx(b[key]), key
    assert case_summary("nonsense")["h1_mm"] is None
    assert run_summary({"v_r": float("nan")})["v_r"] is None


def test_von_mises_from_deviatoric_stress():
    # uniaxial tension sigma: S = sigma * (2/3, -1/3, -1/3, 0, 0, 0), sigma_vm = sigma
    # pure shear tau: S = (0, 0, 0, tau, 0, 0), sigma_vm = sqrt(3) tau
    sigma, tau = 300e6, 100e6
    S = np.array([[2 * sigma / 3, -sigma / 3, -sigma / 3, 0, 0, 0], [0, 0, 0, tau, 0, 0]])
    vm = field_values("von Mises stress (MPa)", "S", S)
    np.testing.assert_allclose(vm, [300.0, np.sqrt(3) * 100.0], rtol=1e-12)
    speed = field_values("speed (m/s)", "v", np.array([[3.0, 4.0, 0.0]]))
    assert speed[0] == pytest.approx(5.0)
    assert field_values("pressure (MPa)", "pressure", np.array([2.5e9]))[0] == pytest.approx(2500)


def test_folder_status_says_what_is_wrong_with_the_runs_folder(tmp_path, monkeypatch):
    from explorer import data
    from explorer.data import folder_status

    assert folder_status(tmp_path) == (
        "info", f"The runs folder {tmp_path} holds no run files (*.h5) yet: start one with "
        f'"Run SPH" below, or `python -m solver run CASE --out {tmp_path}/NAME.h5`.')
    level, message = folder_status(tmp_path / "new")
    assert level == "info" and "does not exist yet" in message and "created" in message
    (tmp_path / "file").write_text("x")
    level, message = folder_status(tmp_path / "file")
    assert level == "danger" and "is a file, not a folder" in message
    level, message = folder_status(tmp_path / "file" / "runs")   # cannot be made there
    assert level == "danger" and "cannot be created" in message
    write_run(tmp_path / "a.h5", n_snapshots=1)
    assert folder_status(tmp_path) == ("", "")
    monkeypatch.setattr(data, "_writable", lambda folder: False)  # a read-only file system
    level, message = folder_status(tmp_path)
    assert level == "warning" and "read-only" in message and "viewed" in message
    (tmp_path / "a.h5").unlink()
    level, message = folder_status(tmp_path)
    assert level == "danger" and "empty and read-only" in message


def test_writable_probe_leaves_nothing_behind(tmp_path):
    from explorer.data import _writable

    assert _writable(tmp_path) and list(tmp_path.iterdir()) == []
    assert not _writable(tmp_path / "absent")


def test_ballistic_limits_of_the_runs_folder(runs_dir):
    from explorer.data import ballistic_limits

    result = write_search(runs_dir / "v50")
    (runs_dir / "broken").mkdir()
    (runs_dir / "broken" / "ballistic_limit.json").write_text("{not json")
    limits = ballistic_limits(runs_dir)
    assert limits == [{"name": "v50", "v_bl": result.v_bl, "v_below": result.v_below,
                       "v_above": result.v_above, "h1_mm": pytest.approx(3.0),
                       "h2_mm": pytest.approx(7.0), "diameter_mm": pytest.approx(12.7)}]
    assert result.v_below <= 350.0 < result.v_above and result.width <= 10.0
    assert ballistic_limits(runs_dir / "absent") == []
