"""The first start of the dashboard: the paper's case run in the background, and its progress.

When the runs folder holds no run, the served app starts :func:`sample_request` (the paper's
3/7 mm case at 675 m/s from ``solver/data/cases/paper_3_7.toml``, quarter model, the coarsest
spacing that puts :data:`solver.config.MIN_PARTICLES_ACROSS` particles across the ceramic, a
:data:`SAMPLE_PLATE_MM` plate; about two minutes on two cores) as a subprocess. The SPH tab
adopts it: the run browser lists and follows the growing file, the form shows its latest output
line, and :func:`run_progress` the share of its simulated time reached. No Panel here.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from explorer.launcher import LaunchRequest, RunProcess, build_command

#: the first-start case (package data of ``solver``) and the run's name
SAMPLE_CASE = "paper_3_7.toml"
SAMPLE_NAME = "sample_paper_3_7"
#: side of the sample's square plate (mm): small, yet wider than the cone at 675 m/s
SAMPLE_PLATE_MM = 40.0


def sample_case_file() -> str:
    """Path of the packaged case file the sample starts from."""
    return str(resources.files("solver").joinpath(f"data/cases/{SAMPLE_CASE}"))


def coarsest_spacing_mm(case) -> float:
    """The largest particle spacing (mm) that resolves the case's first (ceramic) layer."""
    from solver.config import MIN_PARTICLES_ACROSS

    return case.target.stack[0].thickness * 1e3 / MIN_PARTICLES_ACROSS


def sample_request() -> LaunchRequest:
    """The first-start sample: the paper's case file, quarter model, coarse, small plate."""
    from solver.config import load_case

    path = sample_case_file()
    return LaunchRequest(name=SAMPLE_NAME, case_file=path,
                         spacing_mm=coarsest_spacing_mm(load_case(path)),
                         extra={"plate_mm": SAMPLE_PLATE_MM, "quarter": True})


def start_sample_if_empty(runs_dir: str | Path) -> RunProcess | None:
    """Start the sample run when ``runs_dir`` holds no run file; returns it (or None)."""
    runs = Path(runs_dir)
    if runs.is_dir() and any(p.suffix.lower() in (".h5", ".hdf5") for p in runs.iterdir()):
        return None
    runs.mkdir(parents=True, exist_ok=True)
    argv, out, _ = build_command(sample_request(), runs)
    return RunProcess(argv, out)


def run_progress(time_us: float | None, end_us: float | None) -> float | None:
    """Share (0-1) of the end time a run has simulated; None when either is unknown.

    A run that stops once the projectile's speed settles ends before ``end_us``; its status
    (finished) says so, not this share.
    """
    if time_us is None or end_us is None or not end_us > 0:
        return None
    return min(max(float(time_us) / float(end_us), 0.0), 1.0)
