"""The sweep: grid, summary columns and units, and resuming (fake runner and real runs)."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from solver import sweep
from solver.sweep import SweepCase

ROOT = Path(__file__).resolve().parents[2]
QUICK = str(ROOT / "solver" / "data" / "cases" / "quick.toml")
# tiny real cases: quick.toml's 2 mm, 40 mm quarter plate, 6/6 mm, 2 us of simulated time
TINY = ["--ceramic-mm", "6", "--total-mm", "12", "--spacing-mm", "2", "--end-us", "2"]


def cli(*args, **kw):
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "solver", *args], capture_output=True,
                          text=True, env=env, cwd=ROOT, **kw)


# --- grid and columns -------------------------------------------------------------------------


def test_grid_h2_is_total_less_h1_and_names_are_unique():
    cases = sweep.sweep_grid([3, 6], [350, 866], [1, 2])
    assert [c.name for c in cases] == [
        "h3-7_v350_dx2", "h3-7_v866_dx2", "h6-4_v350_dx2", "h6-4_v866_dx2",
        "h3-7_v350_dx1", "h3-7_v866_dx1", "h6-4_v350_dx1", "h6-4_v866_dx1"]
    assert all(c.h1_mm + c.h2_mm == 10.0 for c in cases)
    assert sweep.sweep_grid([4.5], [500], [0.75], total_mm=12)[0].h2_mm == 7.5
    with pytest.raises(ValueError, match="leaves no backing"):
        sweep.sweep_grid([10], [500], [1])
    with pytest.raises(ValueError, match="v0"):
        sweep.sweep_grid([3], [-1], [1])
    with pytest.raises(ValueError, match="repeats"):
        sweep.sweep_grid([3, 3], [500], [1])


def test_case_command_is_an_argument_list():
    case = SweepCase(3.0, 7.0, 675.0, 1.0)
    cmd = sweep.case_command(case, "out/x.h5", ["--quarter"], ranks=1)
    assert cmd[:4] == [sys.executable, "-m", "solver", "run"]
    assert cmd[cmd.index("--ceramic-mm") + 1] == "3.0" and "--quarter" in cmd
    assert cmd[cmd.index("--out") + 1] == "out/x.h5" and "--json" in cmd
    mpi = sweep.case_command(case, "x.h5", ranks=2)
    assert Path(mpi[0]).name == "mpirun" and mpi[1:3] == ["-n", "2"]
    assert mpi[3:6] == [sys.executable, "-m", "solver"]


def test_summary_row_columns_units_and_references():
    case = SweepCase(3.0, 7.0, 675.0, 1.0)
    summary = {"v0": 675.0, "v_r": 600.0, "status": "perforated", "penetration_time_s": 3.2e-5,
               "e_abs_j": 714.0, "cone_radius_mm": 11.0, "energy_error": 0.01,
               "particles": 1234, "steps": 567, "wall_s": 8.5,
               "peak_von_mises_backing_mpa": 420.0}
    row = sweep.summary_row(case, summary, ranks=2, process_wall_s=10.0)
    assert set(row) == set(sweep.COLUMN_NAMES)
    assert row["penetration_time_us"] == pytest.approx(32.0)  # s -> us
    assert row["h2_mm"] == 7.0 and row["ranks"] == 2 and row["status"] == "perforated"
    # the paper's SPH columns, table 4 (3/7 mm, 675 m/s: 625.4 m/s) and table 6 (480.523 J)
    assert row["v_r_sph_paper"] == 625.4
    assert row["e_abs_sph_paper_j"] == 480.523
    # Florence eq. (4) by hand: theta = 34 + (675 - 220)/780 * 34 deg, a = a_p + 2 h1 tan(theta)
    theta = math.radians(34.0 + (675.0 - 220.0) / 780.0 * 34.0)
    assert row["cone_radius_florence_mm"] == pytest.approx(6.35 + 2 * 3.0 * math.tan(theta))
    # absorbed energy of the model from its own V_r: M_p (V0^2 - V_r^2)/2, M_p = 14.92 g
    m_p = 7850.0 * math.pi * 0.0127**2 / 4 * 0.015
    assert row["e_abs_florence_j"] == pytest.approx(
        0.5 * m_p * (675.0**2 - row["v_r_florence"] ** 2))
    assert row["v_r_florence"] == pytest.approx(math.sqrt(675.0**2 - row["v_bl_florence"] ** 2))
    # a case the paper does not have
    other = sweep.summary_row(SweepCase(6.0, 6.0, 675.0, 2.0), None, error="boom")
    assert other["status"] == sweep.FAILED and math.isnan(other["v_r_sph_paper"])
    assert math.isnan(other["v_r"]) and other["error"] == "boom"


def test_summary_round_trip(tmp_path):
    rows = [sweep.summary_row(SweepCase(3.0, 7.0, 500.0, 1.0),
                              {"v_r": 0.0, "status": "stopped", "particles": 10, "steps": 3,
                               "penetration_time_s": None}),
            sweep.summary_row(SweepCase(3.0, 7.0, 866.0, 1.0), None, error="x, \"quoted\"")]
    path = tmp_path / "summary.csv"
    sweep.write_summary(path, rows)
    header = path.read_text().splitlines()[0].split(",")
    assert tuple(header) == sweep.COLUMN_NAMES
    back = sweep.read_summary(path)
    assert back[0]["v_r"] == 0.0 and back[0]["particles"] == 10 and back[0]["status"] == "stopped"
    assert math.isnan(back[0]["penetration_time_us"])
    assert back[1]["error"] == "x, \"quoted\"" and back[1]["particles"] is None
    assert not list(tmp_path.glob(".*tmp"))


# --- resuming with a fake runner ----------------------------------------------------------------


class FakeRunner:
    """Answers like `python -m solver run --json`; counts calls; can fail or be interrupted."""

    def __init__(self, fail=(), interrupt=()):
        self.calls = []
        self.fail, self.interrupt = set(fail), set(interrupt)

    def __call__(self, cmd):
        v0 = float(cmd[cmd.index("--v0") + 1])
        self.calls.append(v0)
        if v0 in self.interrupt:
            raise KeyboardInterrupt
        if v0 in self.fail:
            return subprocess.CompletedProcess(cmd, 1, "", "progress\nerror: time step collapsed")
        out = {"v0": v0, "v_r": v0 - 100.0, "status": "perforated", "particles": 5, "steps": 7,
               "wall_s": 1.0, "penetration_time_s": 2e-5}
        return subprocess.CompletedProcess(cmd, 0, "noise\n" + json.dumps(out) + "\n", "")


def test_interrupted_sweep_keeps_finished_rows_and_resumes(tmp_path):
    cases = sweep.sweep_grid([3.0], [500.0, 675.0, 866.0], [1.0])
    first = FakeRunner(interrupt={675.0})
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(cases, tmp_path, runner=first)
    rows = sweep.read_summary(tmp_path / "summary.csv")
    assert [r["case"] for r in rows] == ["h3-7_v500_dx1"] and rows[0]["v_r"] == 400.0
    second = FakeRunner()
    result = sweep.run_sweep(cases, tmp_path, runner=second)
    assert second.calls == [675.0, 866.0]  # the finished case is not run again
    assert result.skipped == ["h3-7_v500_dx1"] and result.ran == ["h3-7_v675_dx1",
                                                                   "h3-7_v866_dx1"]
    rows = sweep.read_summary(tmp_path / "summary.csv")
    assert [r["case"] for r in rows] == [c.name for c in cases]  # no duplicate, none lost
    third = FakeRunner()
    sweep.run_sweep(cases, tmp_path, runner=third)
    assert third.calls == []
    assert len(sweep.read_summary(tmp_path / "summary.csv")) == 3


def test_failed_case_is_recorded_and_retried(tmp_path):
    cases = sweep.sweep_grid([3.0], [500.0, 675.0], [1.0])
    result = sweep.run_sweep(cases, tmp_path, runner=FakeRunner(fail={675.0}))
    bad = result.rows[1]
    assert bad["status"] == "failed" and bad["error"] == "error: time step collapsed"
    assert (tmp_path / "h3-7_v675_dx1.log").read_text().startswith("progress")
    again = FakeRunner()
    result = sweep.run_sweep(cases, tmp_path, runner=again)
    assert again.calls == [675.0] and result.rows[1]["status"] == "perforated"


def test_rows_of_other_cases_are_kept(tmp_path):
    sweep.run_sweep(sweep.sweep_grid([3.0], [500.0], [1.0]), tmp_path, runner=FakeRunner())
    sweep.run_sweep(sweep.sweep_grid([6.0], [500.0], [1.0]), tmp_path, runner=FakeRunner())
    names = [r["case"] for r in sweep.read_summary(tmp_path / "summary.csv")]
    assert sorted(names) == ["h3-7_v500_dx1", "h6-4_v500_dx1"]


# --- real runs ------------------------------------------------------------------------------------


def test_finished_run_file_is_not_run_again(tmp_path):
    """A case whose .h5 finished (killed before the CSV write) is restored, not re-run."""
    case = SweepCase(6.0, 6.0, 675.0, 2.0)
    h5 = tmp_path / f"{case.name}.h5"
    done = cli("run", QUICK, *case.run_flags(), "--end-us", "2", "--json", "--quiet",
               "--out", str(h5), timeout=120)
    assert done.returncode == 0, done.stderr
    expected = json.loads(done.stdout.strip().splitlines()[-1])
    runner = FakeRunner()
    result = sweep.run_sweep([case], tmp_path, [QUICK, "--end-us", "2"], runner=runner)
    assert runner.calls == [] and result.skipped == [case.name]
    row = sweep.read_summary(tmp_path / "summary.csv")[0]
    assert row["steps"] == expected["steps"] and row["particles"] == expected["particles"]
    assert row["status"] == expected["status"]


def test_cli_sweep_interrupted_then_resumed(tmp_path):
    """Kill a real 2-case sweep after its first case; the rerun runs only the second."""
    out = tmp_path / "sweep"
    args = ["sweep", QUICK, *TINY, "--v0", "675,700", "--out", str(out)]
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "solver", *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    summary = out / "summary.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if len(sweep.read_summary(summary)) >= 1:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=60)
    rows = sweep.read_summary(summary)
    assert [r["case"] for r in rows] == ["h6-6_v675_dx2"]
    first = rows[0]
    h5_first = out / "h6-6_v675_dx2.h5"
    mtime = h5_first.stat().st_mtime_ns
    assert sweep.finished_run_summary(out / "h6-6_v700_dx2.h5") is None  # killed, not finished

    again = cli(*args, timeout=120)
    assert again.returncode == 0, again.stderr
    assert "h6-6_v675_dx2: done (in the summary), skipped" in again.stderr
    assert "[2/2] h6-6_v700_dx2: running" in again.stderr
    rows = sweep.read_summary(summary)
    assert [r["case"] for r in rows] == ["h6-6_v675_dx2", "h6-6_v700_dx2"]
    assert rows[0]["wall_s"] == first["wall_s"] and h5_first.stat().st_mtime_ns == mtime
    assert rows[1]["status"] != "failed" and rows[1]["steps"] > 0
    manifest = json.loads((out / "sweep.json").read_text())
    assert len(manifest["invocations"]) == 2
    assert manifest["invocations"][0]["command"][3:5] == ["sweep", QUICK]


def test_cli_rejects_a_bad_case_before_running(tmp_path):
    # 3 mm of ceramic at 2 mm spacing: 1.5 particles across
    r = cli("sweep", "--ceramic-mm", "3", "--v0", "675", "--spacing-mm", "2",
            "--out", str(tmp_path / "s"), timeout=60)
    assert r.returncode == 2
    assert r.stderr.strip().startswith("error: case h3-7_v675_dx2: target.ceramic_mm")
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "s" / "summary.csv").exists()


def test_cli_refuses_to_resume_with_other_flags(tmp_path):
    out = tmp_path / "s"
    case = SweepCase(6.0, 6.0, 675.0, 2.0)
    sweep.write_manifest(out, ["sweep"], [case], [QUICK, "--end-us", "2.0"], 1)
    r = cli("sweep", QUICK, *TINY[:-2], "--end-us", "3", "--v0", "675", "--out", str(out),
            timeout=60)
    assert r.returncode == 2 and "was made with the run flags" in r.stderr
    assert not (out / "summary.csv").exists()


def test_cli_convergence_tabulates_two_spacings(tmp_path):
    out = tmp_path / "conv"
    r = cli("convergence", QUICK, "--ceramic-mm", "6", "--total-mm", "12", "--v0", "675",
            "--spacing-mm", "2,1.5", "--end-us", "4", "--out", str(out), timeout=120)
    assert r.returncode == 0, r.stderr
    from solver.cli.convergence import read_table

    table = read_table(out / "convergence.csv")
    assert [row["spacing_mm"] for row in table] == [2.0, 1.5]
    # a finer lattice of the same bodies holds more particles, about (2 / 1.5)^3 = 2.4 times
    assert 1.8 < table[1]["particles"] / table[0]["particles"] < 3.2
    runs = sweep.read_summary(out / "runs.csv")
    assert runs[0]["peak_von_mises_backing_mpa"] > 0  # 4 us: the stress wave is in the backing
    expected = 100 * (runs[1]["peak_von_mises_backing_mpa"] / runs[0]["peak_von_mises_backing_mpa"]
                      - 1)
    assert table[1]["vm_change_pct"] == pytest.approx(expected)
    assert "paper table 3" in r.stdout and "1.5" in r.stdout


@pytest.mark.mpi
def test_cli_sweep_under_mpirun(tmp_path):
    out = tmp_path / "mpi"
    r = cli("sweep", QUICK, *TINY, "--v0", "675", "--ranks", "2", "--out", str(out),
            timeout=180)
    assert r.returncode == 0, r.stderr
    (row,) = sweep.read_summary(out / "summary.csv")
    assert row["ranks"] == 2 and row["status"] != "failed" and row["particles"] > 0
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["invocations"][0]["ranks"] == 2


def test_resolution_uncertainty_is_the_largest_distance_to_a_finer_spacing(tmp_path):
    # four spacings of one case (values as a study would give them); an unfinished run at the
    # finest spacing has no V_r, so the V_r bars reach only the spacings above it
    from explorer import sph_points
    from solver.cli.convergence import uncertainty_table, write_uncertainty

    def row(dx, v_r, e, a):
        return {"h1_mm": 3.0, "h2_mm": 7.0, "v0": 675.0, "spacing_mm": dx, "v_r": v_r,
                "e_abs_j": e, "cone_radius_mm": a}

    rows = [row(1.0, 308.0, 2690.0, 11.1), row(0.75, 277.0, 2825.0, 11.7),
            row(0.6, 285.0, 2790.0, 11.4), row(0.5, math.nan, 2760.0, 11.5)]
    table = uncertainty_table(rows)
    got = {(t["quantity"], t["spacing_mm"]): t["half_width"] for t in table}
    assert got[("v_r", 1.0)] == pytest.approx(31.0)       # |308 - 277| > |308 - 285|
    assert got[("v_r", 0.75)] == pytest.approx(8.0)       # |277 - 285|: 0.6 mm is the finest
    assert ("v_r", 0.6) not in got and ("v_r", 0.5) not in got
    assert got[("e_abs_j", 1.0)] == pytest.approx(135.0)  # |2690 - 2825|
    assert got[("e_abs_j", 0.75)] == pytest.approx(65.0)  # |2825 - 2760| > |2825 - 2790|
    assert got[("e_abs_j", 0.6)] == pytest.approx(30.0)
    # the oscillating cone radius: 0.75 mm is 0.2 from 0.5 mm but 0.3 from 0.6 mm
    assert got[("cone_radius_mm", 0.75)] == pytest.approx(0.3)
    path = tmp_path / "resolution_uncertainty.csv"
    write_uncertainty(path, table)
    read, note = sph_points.read_uncertainty(path)  # the explorer's error bars read it back
    assert sph_points.half_width(read, "v_r", 1.0) == pytest.approx(31.0)
