"""``python -m solver run``: flags, bad cases (one line, exit code 2), --print-case, --out."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from solver import config
from solver.cli import main

CASES = Path(config.__file__).parent / "data" / "cases"


def test_flags_override_the_file_in_print_case(capsys):
    rc = main(["run", str(CASES / "paper_3_7.toml"), "--ceramic-mm", "6", "--backing-mm", "4",
               "--v0", "800", "--spacing-mm", "0.5", "--plate-mm", "50", "--quarter",
               "--end-us", "90", "--sph", "cfl=0.25", "--print-case"])
    assert rc == 0
    tables = tomllib.loads(capsys.readouterr().out)
    assert tables["target"]["ceramic_mm"] == 6.0 and tables["target"]["backing_mm"] == 4.0
    assert tables["projectile"]["v0"] == 800.0
    assert tables["resolution"]["spacing_mm"] == 0.5
    assert tables["target"]["plate_mm"] == 50.0
    assert tables["run"]["quarter"] is True and tables["run"]["end_us"] == 90.0
    assert tables["sph"] == {"cfl": 0.25}
    assert tables["projectile"]["material"] == "Steel4340"  # the file's value kept


def test_full_flag_overrides_quarter_in_file(capsys):
    assert main(["run", str(CASES / "quick.toml"), "--full", "--print-case"]) == 0
    assert tomllib.loads(capsys.readouterr().out)["run"]["quarter"] is False


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--spacing-mm", "2"], "target.ceramic_mm: only 1.5 particles across"),
        (["--v0", "-5"], "projectile.v0: must be positive"),
        (["--v0", "1e9"], "projectile.v0: 1e+09 m/s is outside the range"),
        (["--plate-mm", "10"], "target.plate_mm: the projectile"),
        (["--ceramic", "Unobtainium"], "target.ceramic: unknown material"),
        (["--sph", "kernel=gauss"], "sph"),
        (["--sph", "h_factor=1.5"], "sph.h_factor: unknown key"),
        (["--sph", "correct_ceramics=maybe"], "correct_ceramics must be true or false"),
        (["--sph", "correction_scope=faces"], "unknown correction_scope 'faces'; known: all, "
                                              "contact"),
        (["no_such_case.toml"], "no such case file"),
    ],
)
def test_bad_cases_give_one_line_and_exit_code_2(capsys, argv, words):
    rc = main(["run", *argv, "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert words in err


def test_unknown_key_in_file(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text("[run]\nend_time = 5\n")
    assert main(["run", str(p)]) == 2
    assert "unknown key 'end_time' in [run]" in capsys.readouterr().err


def test_out_refuses_an_existing_file(tmp_path, capsys):
    pytest.importorskip("solver.io.writer")
    out = tmp_path / "run.h5"
    out.write_bytes(b"precious")
    rc = main(["run", str(CASES / "quick.toml"), "--end-us", "0.5", "--out", str(out), "--quiet"])
    assert rc == 2
    assert "exists" in capsys.readouterr().err
    assert out.read_bytes() == b"precious"


def test_run_json_end_to_end():
    """A coarse run through the command line: 2 mm, quarter model, 40 mm plate, 4 us."""
    cmd = [sys.executable, "-m", "solver", "run", str(CASES / "quick.toml"), "--end-us", "4",
           "--json", "--quiet"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                          env={**__import__("os").environ, "NUMBA_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    s = json.loads(done.stdout)
    for key in ("v0", "v_r", "penetration_time_s", "e_abs_j", "cone_radius_mm", "energy_error",
                "particles", "steps", "wall_s"):
        assert key in s
    # hand count: target 10 x 10 columns x (3 + 3) planes; projectile: a quarter disc of
    # pi 6.35^2 / 4 = 31.7 mm^2 is closest to 8 lattice columns of 4 mm^2 (those at (1,1), (1,3),
    # (3,1), (3,3), (1,5), (5,1), (3,5), (5,3) mm), times 15 mm / 2 mm -> 8 planes
    assert s["particles"] == 10 * 10 * 6 + 8 * 8
    assert s["v0"] == 675.0 and s["end_time_us"] == pytest.approx(4.0)
    # contact at about 2.9 us: the projectile has been slowed, and is still in the target
    assert s["v_final"] < 0.95 * 675.0
    assert s["status"] == "unfinished" and s["v_r"] is None and s["e_abs_j"] is None
    assert s["steps"] > 10
    assert 0 <= s["energy_error"] < 0.02
    assert s["projectile_mass_g"] == pytest.approx(14.916, abs=1e-3)


def test_case_file_that_is_not_utf8_names_the_file(tmp_path, capsys):
    p = tmp_path / "latin1.toml"
    p.write_bytes("# Ma\u00dfe in mm\n[target]\nceramic_mm = 3.0\n".encode("latin-1"))
    assert main(["run", str(p), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: case: ")
    assert str(p) in err and "not UTF-8" in err


def test_collapsed_time_step_stops_the_run_with_exit_code_2(tmp_path, capsys, monkeypatch):
    """A blow-up is provoked by a time step that shrinks 100-fold after the third step."""
    from solver.sph.integrator import Solver

    calls = []
    cfl_step = Solver.stable_dt

    def shrinking(self, p):
        calls.append(1)
        return cfl_step(self, p) * (1.0 if len(calls) <= 3 else 1e-4)

    monkeypatch.setattr(Solver, "stable_dt", shrinking)
    out = tmp_path / "run.h5"
    rc = main(["run", str(CASES / "quick.toml"), "--end-us", "5", "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("error: time step collapsed")
    assert "below 0.001 of the first step" in err
    assert len(calls) == 4  # stopped at once, not crawling on
    from solver.io import open_run

    run = open_run(out)
    assert run.status == "failed" and run.n_snapshots == 1  # t = 0 only, intact
