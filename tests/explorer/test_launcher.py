"""Starting SPH runs from the dashboard: validation, the argument list, cancel."""

import sys
import time
from pathlib import Path

import panel as pn
import pytest

from explorer.launcher import LaunchRequest, RunProcess, build_command, max_ranks
from explorer.run_views import RunForm


@pytest.fixture(autouse=True)
def _reset_panel_state():
    yield
    pn.state.reset()


def test_command_is_an_argument_list_with_the_case_flags(runs_dir):
    argv, out, case = build_command(
        LaunchRequest(name="a-1", h1_mm=6.0, h2_mm=4.0, v0=800.0, spacing_mm=1.0), runs_dir)
    assert argv[:4] == [sys.executable, "-m", "solver", "run"]
    assert out == runs_dir / "a-1.h5"
    assert argv[argv.index("--out") + 1] == str(out)
    assert float(argv[argv.index("--ceramic-mm") + 1]) == 6.0
    assert float(argv[argv.index("--v0") + 1]) == 800.0
    assert case.target.h1 == pytest.approx(6e-3) and case.projectile.v0 == 800.0


@pytest.mark.skipif(max_ranks() < 2, reason="needs 2 cores")
def test_two_ranks_go_through_mpirun(runs_dir):
    argv, _, _ = build_command(LaunchRequest(name="b", ranks=2), runs_dir)
    assert Path(argv[0]).name == "mpirun" and argv[1:3] == ["-n", "2"]
    assert argv[3:7] == [sys.executable, "-m", "solver", "run"]


@pytest.mark.parametrize("request_, message", [
    (LaunchRequest(name="../escape"), "run name"),
    (LaunchRequest(name="has space"), "run name"),
    (LaunchRequest(name=""), "run name"),
    (LaunchRequest(name="ok", ranks=0), "ranks"),
    (LaunchRequest(name="ok", ranks=10_000), "ranks"),
    (LaunchRequest(name="ok", h1_mm=-3.0), "ceramic"),
    (LaunchRequest(name="ok", v0=float("nan")), "v0"),
])
def test_bad_requests_are_refused(runs_dir, request_, message):
    with pytest.raises(ValueError, match=message):
        build_command(request_, runs_dir)


def test_an_existing_run_is_not_overwritten(runs_dir):
    (runs_dir / "taken.h5").write_bytes(b"x")
    with pytest.raises(ValueError, match="exists"):
        build_command(LaunchRequest(name="taken"), runs_dir)


def test_process_output_and_cancel(runs_dir):
    script = "import time; print('t = 1.0 us', flush=True); time.sleep(60)"
    proc = RunProcess([sys.executable, "-c", script], runs_dir / "slow.h5")
    deadline = time.monotonic() + 30
    while proc.last_line() != "t = 1.0 us" and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.last_line() == "t = 1.0 us"
    assert proc.poll() is None
    t0 = time.monotonic()
    code = proc.cancel(timeout_s=5)
    assert code is not None and code != 0
    assert time.monotonic() - t0 < 6


def test_form_refuses_bad_input_without_starting(runs_dir):
    form = RunForm(runs_dir)
    form.h1.value = -1.0
    assert form.start() is False
    assert form.process is None
    assert 'data-state="error"' in form.status.object and "ceramic" in form.status.object
    assert list(runs_dir.iterdir()) == []


def test_the_first_start_sample_is_the_papers_case_coarse_and_quarter(runs_dir):
    from explorer.first_start import SAMPLE_NAME, sample_request, start_sample_if_empty
    from solver.config import MIN_PARTICLES_ACROSS

    argv, out, case = build_command(sample_request(), runs_dir)
    assert out == runs_dir / f"{SAMPLE_NAME}.h5"
    assert case.target.h1 == pytest.approx(3e-3) and case.target.h2 == pytest.approx(7e-3)
    assert case.projectile.v0 == 675.0 and case.run.quarter
    # the coarsest spacing that still puts the minimum count of particles across the ceramic
    assert case.resolution.spacing == pytest.approx(case.target.h1 / MIN_PARTICLES_ACROSS)
    assert case.target.side <= 50e-3  # a small plate
    (runs_dir / "existing.h5").write_bytes(b"")
    assert start_sample_if_empty(runs_dir) is None  # a directory with a run gets no sample
    assert sorted(p.name for p in runs_dir.iterdir()) == ["existing.h5"]


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_a_run_started_from_the_form_joins_the_browser(runs_dir):
    """A real, coarse SPH run (quarter model, 2 mm spacing, 20 us) through the form."""
    from explorer.run_views import SPHView

    view = SPHView(runs_dir, refresh_ms=0, render_mode="static image")
    form = view.form
    form.run_name.value = "from_form"
    form.h1.value, form.h2.value, form.spacing.value = 6.0, 6.0, 2.0
    form.plate.value, form.end_us.value, form.quarter.value = 40.0, 20.0, True
    assert form.start(), form.status.object
    deadline = time.monotonic() + 280
    while form.process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.5)
    view.refresh()
    assert form.process.poll() == 0, form.process.last_line()
    assert 'data-state="finished"' in form.status.object
    entry = view.browser.catalogue.entry("from_form")
    assert entry.status == "finished" and entry.n_snapshots >= 2
    assert entry.case["h1_mm"] == 6.0 and entry.case["quarter"]
    assert (runs_dir / "from_form.log").exists()
