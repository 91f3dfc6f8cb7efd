"""``python -m solver ballistic-limit``: both ends first, bisection, run files, resuming."""

import json
import math

import pytest

from solver.cli import ballistic, main

V_BL = 310.0  # the synthetic target's limit: V_r = sqrt(V0^2 - V_BL^2) above it (a = 1, p = 2)
CASE = ["--layer", "Al6061-T651:6", "--plate-mm", "30", "--spacing-mm", "2", "--quarter"]


@pytest.fixture
def fake_runs(monkeypatch):
    """run_one replaced by the synthetic target, writing a real (snapshot-less) run file."""
    made = []

    def run_one(case, path, progress):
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
