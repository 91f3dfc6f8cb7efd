"""``python -m solver ballistic-limit``: both ends first, bisection, run files, resuming."""

import json
import math
from pathlib import Path

import pytest

from solver import config
from solver.cli import ballistic, main

V_BL = 310.0  # the synthetic target's limit: V_r = sqrt(V0^2 - V_BL^2) above it (a = 1, p = 2)
CASE = ["--layer", "Al6061-T651:6", "--plate-mm", "30", "--spacing-mm", "2", "--quarter"]
QUICK_CASE = Path(config.__file__).parent / "data" / "cases" / "quick.toml"


@pytest.fixture
def fake_runs(monkeypatch):
    """run_one replaced by the synthetic target, writing a real (snapshot-less) run file."""
    made = []

    def run_one(case, path, progress, resume=False):
        from solver.io import RunWriter

        v0 = case.projectile.v0
        v_r = math.sqrt(v0 * v0 - V_BL * V_BL) if v0 > V_BL else 0.0
        summary = {"v0": v0, "v_r": v_r, "status": "perforated" if v_r > 0 else "stopped"}
        if path is not None:
            writer = RunWriter(path, None, overwrite=True)
            writer.write_metadata(case.to_dict())
            writer.finish(summary)
        made.append(v0)
        return summary

    monkeypatch.setattr(ballistic, "run_one", run_one)
    return made


def test_search_checks_both_ends_then_bisects_into_run_files(tmp_path, capsys, fake_runs):
    out = tmp_path / "bl"
    argv = ["ballistic-limit", *CASE, "--v-min", "100", "--v-max", "500", "--tol", "25",
            "--out", str(out), "--json", "--quiet"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)
    # both ends first, then ceil(log2(400 / 25)) = 4 bisections: 300, 400, 350, 325
    assert fake_runs == [100.0, 500.0, 300.0, 400.0, 350.0, 325.0]
    assert res["v_below"] == 300.0 and res["v_above"] == 325.0 and res["v_bl"] == 312.5
    assert [r["v0"] for r in res["runs"]] == fake_runs
    assert [r["perforated"] for r in res["runs"]] == [False, True, False, True, True, True]
    assert res["runs"][1]["v_r"] == pytest.approx(math.sqrt(500.0**2 - 310.0**2))
    # the Recht-Ipson fit through the perforating runs finds the synthetic limit
    assert res["recht_ipson"]["v_bl"] == pytest.approx(V_BL, rel=1e-6)
    files = sorted(p.name for p in out.iterdir())
    assert files == sorted([*(ballistic.run_file_name(v) for v in fake_runs),
                            ballistic.RESULT_NAME])
    assert json.loads((out / ballistic.RESULT_NAME).read_text())["v_bl"] == 312.5
    # again: every run reused, none made
    fake_runs.clear()
    assert main(argv) == 0
    again = json.loads(capsys.readouterr().out)
    assert fake_runs == [] and again["n_new_runs"] == 0 and again["v_bl"] == 312.5
    # another case in the same folder is refused
    other = [*argv]
    other[other.index("Al6061-T651:6")] = "Al6061-T651:8"
    assert main(other) == 2
    assert "another case" in capsys.readouterr().err


@pytest.mark.parametrize(
    "extra, words",
    [
        (["--v-min", "400", "--v-max", "300", "--tol", "5"], "v_min must be below v_max"),
        (["--v-min", "100", "--v-max", "300", "--tol", "5"], "neither end perforates"),
        (["--v-min", "350", "--v-max", "500", "--tol", "5"], "both ends perforate"),
        (["--v-min", "100", "--v-max", "500", "--tol", "5", "--v0", "300"], "--v0 is set by"),
        (["--v-min", "100", "--v-max", "500", "--tol", "5", "--plate-mm", "5"],
         "target.plate_mm"),
    ],
)
def test_bad_searches_are_one_line_and_exit_2(capsys, fake_runs, extra, words):
    assert main(["ballistic-limit", *CASE, *extra, "--quiet"]) == 2
    lines = capsys.readouterr().err.splitlines()  # the runs' log lines, then one error line
    assert lines[-1].startswith("error: ") and words in lines[-1]
    assert sum(line.startswith("error") for line in lines) == 1
    assert all(line.startswith("V0 = ") for line in lines[:-1])


def test_text_output_without_a_folder(capsys, fake_runs):
    assert main(["ballistic-limit", *CASE, "--v-min", "200", "--v-max", "400", "--tol", "50",
                 "--quiet"]) == 0
    captured = capsys.readouterr()
    # 200 (no), 400 (yes), then 300 (no), 350 (yes): 50 m/s wide, done
    assert captured.out.startswith("ballistic limit  325 m/s  (bracket 300 - 350 m/s, 4 runs")
    assert "V0 = 200 m/s: stopped" in captured.err  # each run logged as it ends


def test_unfinished_runs_are_continued_then_refused(tmp_path, capsys, monkeypatch):
    """Near the limit (here 290-330 m/s) a run ends unfinished unless it ran at least twice the
    case's end time; the search continues such a run (end time doubled, up to 4 times) and
    goes on, and a run still unfinished at 4 times stops it with one error line."""
    base_end = 50e-6
    calls = []

    def run_one(case, path, progress, resume=False):
        v0, end = case.projectile.v0, case.run.end_time
        calls.append((v0, round(end / base_end, 6), resume))
        slow = 290.0 <= v0 <= 330.0
        if slow and end < 2.0 * base_end * (1 - 1e-9):
            return {"v0": v0, "v_r": None, "status": "unfinished"}
        v_r = math.sqrt(v0 * v0 - V_BL * V_BL) if v0 > V_BL else 0.0
        return {"v0": v0, "v_r": v_r, "status": "perforated" if v_r > 0 else "stopped"}

    monkeypatch.setattr(ballistic, "run_one", run_one)
    argv = ["ballistic-limit", *CASE, "--end-us", "50", "--v-min", "100", "--v-max", "500",
            "--tol", "25", "--out", str(tmp_path / "bl"), "--json", "--quiet"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)
    # 300 and 325 m/s ran at 1x, were unfinished, and were continued (resume) to 2x
    assert calls == [(100.0, 1.0, False), (500.0, 1.0, False), (300.0, 1.0, False),
                     (300.0, 2.0, True), (400.0, 1.0, False), (350.0, 1.0, False),
                     (325.0, 1.0, False), (325.0, 2.0, True)]
    assert res["v_below"] == 300.0 and res["v_above"] == 325.0

    def never_done(case, path, progress, resume=False):
        calls.append((case.projectile.v0, round(case.run.end_time / base_end, 6), resume))
        return {"v0": case.projectile.v0, "v_r": None, "status": "unfinished"}

    monkeypatch.setattr(ballistic, "run_one", never_done)
    calls.clear()
    argv[argv.index("--out") + 1] = str(tmp_path / "bl2")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert [c[1] for c in calls] == [1.0, 2.0, 4.0]  # doubled twice, then given up
    assert "continued to 200 us" in err and err.splitlines()[-1].startswith("error: ")
    assert "unfinished" in err.splitlines()[-1]


def test_a_continued_run_file_goes_on_from_its_last_snapshot(tmp_path):
    """run_one(resume=True) continues the file to the later end time: the first snapshots stay
    as they were, the time series runs on without a gap or a repeated step, and the run ends
    close to where one uninterrupted run to that time ends."""
    from solver.config import load_case
    from solver.io import open_run

    quick = ballistic._case_at(load_case(QUICK_CASE, {"end_us": 3.0, "output_us": 1.0}), 675.0)
    longer = ballistic._with_end_time(quick, 6e-6)
    path = tmp_path / "v0-675.h5"
    first = ballistic.run_one(quick, path, progress=False)
    before = open_run(path)
    t_before = [s.time for s in before.snapshots]
    x_before = before.read_snapshot(-1, ["x"])["x"]
    cont = ballistic.run_one(longer, path, progress=False, resume=True)
    after = open_run(path)
    assert after.status == "finished"
    assert [s.time for s in after.snapshots][: len(t_before)] == t_before
    assert after.snapshots[-1].time == pytest.approx(6e-6, rel=1e-9)
    assert after.read_snapshot(len(t_before) - 1, ["x"])["x"].tolist() == x_before.tolist()
    steps = after.series()["step"]
    assert list(steps) == list(range(int(steps[0]), int(steps[0]) + len(steps)))
    assert after.metadata()["case"]["run"]["end_us"] == pytest.approx(6.0)
    assert cont["steps"] > first["steps"]
    # the series goes on from the first run's last row, one row per step
    times = after.series()["time"]
    assert times[len(before.series()["time"]) - 1] == pytest.approx(3e-6, rel=1e-12)
    assert (times[1:] > times[:-1]).all()
    # an uninterrupted run to 6 us: not the same time steps (the first run shortened its last
    # step to end at 3 us), so the two differ by the integration error of that, not round-off
    # (0.3 % here); a continuation from the wrong state (t = 0, or lost velocities) would not
    # come close
    straight = ballistic.run_one(longer, tmp_path / "straight.h5", progress=False)
    assert cont["v_final"] == pytest.approx(straight["v_final"], rel=0.01)
    assert abs(cont["v_final"] - 675.0) > 100.0  # the projectile has been slowed, in both
