"""Run one experiment of the validation suite through its own solver command.

An experiment is a command line of ``python -m solver`` (:mod:`solver.validation.suite`); it
is parsed by the solver's own parser and run by that command's own ``run`` (``taylor`` or
``ballistic-limit``) in this process, its JSON summary read back. So the command printed in the
report is exactly what made its numbers.

:func:`run_experiment` returns the command's JSON summary with ``particles`` and ``wall_s``
(the solver runs' own wall time, summed over a search's runs, reused ones included), or raises
:class:`ExperimentFailed` with the command's one-line error and what it had found.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

from solver.validation.suite import Experiment


class ExperimentFailed(RuntimeError):
    """An experiment whose command ended with an error; ``partial`` holds what it had found."""

    def __init__(self, message: str, partial: dict | None = None):
        super().__init__(message)
        self.partial = partial or {}


def parse(argv) -> object:
    """The solver's parsed arguments of a command line (after ``python -m solver``)."""
    from solver.cli import build_parser

    return build_parser().parse_args(list(argv))


def build_case(experiment: Experiment):
    """The validated case the experiment's command runs (for a search: at its default V0)."""
    args = parse(experiment.argv)
    if experiment.kind == "taylor":
        from solver.cli.taylor import case_from_args
    else:
        from solver.cli.run import case_from_args
    return case_from_args(args)


def run_folder_name(experiment: Experiment, key: str) -> str:
    """The run files' folder of a search, ``NAME-KEY``: another key never reuses its runs."""
    return f"{experiment.name}-{key}"


def _call(module_run, args, capture_stderr: bool = True) -> dict:
    """Run a command's ``run(args)``; its JSON summary, or ExperimentFailed with its error.

    With ``capture_stderr`` false the command's log lines pass through (a search logs each
    run); its errors are exceptions then.
    """
    from solver.cli import UsageError

    out, err = io.StringIO(), io.StringIO()
    to_err = contextlib.redirect_stderr(err) if capture_stderr else contextlib.nullcontext()
    try:
        with contextlib.redirect_stdout(out), to_err:
            rc = module_run(args)
    except (UsageError, ValueError) as exc:
        raise ExperimentFailed(str(exc)) from None
    if rc:
        lines = [ln for ln in err.getvalue().splitlines() if ln.startswith("error")]
        raise ExperimentFailed(lines[-1] if lines else f"exit code {rc}")
    return json.loads(out.getvalue())


def run_taylor_experiment(experiment: Experiment) -> dict:
    """The ``taylor`` command's summary (``wall_s`` and ``particles`` are the run's)."""
    from solver.cli.taylor import run

    return _call(run, parse(experiment.argv))


def search_runs(folder: Path) -> list[dict]:
    """The finished runs of a search's folder: V0, outcome, V_r, particles, wall time."""
    from solver.sweep import finished_run_summary
    from solver.validation.ballistic import finished_outcomes

    runs = []
    for o in finished_outcomes(folder):
        summary = finished_run_summary(o.run) or {}
        runs.append({**o.to_dict(), "particles": summary.get("particles"),
                     "wall_s": summary.get("wall_s")})
    return runs


def run_search_experiment(experiment: Experiment, folder: Path) -> dict:
    """The ``ballistic-limit`` command's result, its run files in ``folder``.

    Adds ``particles`` (of each run: the same case) and ``wall_s`` (summed over the runs) and,
    to each run, its ``wall_s``. On an error the :class:`ExperimentFailed` carries the finished
    runs (``partial["runs"]``) for the report's figure.
    """
    from solver.cli.ballistic import run

    args = parse([*experiment.argv, "--out", str(folder)])
    try:
        result = _call(run, args, capture_stderr=False)
    except ExperimentFailed as exc:
        runs = search_runs(folder)
        exc.partial = {"runs": runs, **_totals(runs)}
        raise
    by_file = {r["run"]: r for r in search_runs(folder)}
    for r in result["runs"]:
        r["wall_s"] = by_file.get(r["run"], {}).get("wall_s")
        r["particles"] = by_file.get(r["run"], {}).get("particles")
    return {**result, **_totals(result["runs"])}


def _totals(runs: list[dict]) -> dict:
    walls = [r["wall_s"] for r in runs if r.get("wall_s") is not None]
    particles = [r["particles"] for r in runs if r.get("particles") is not None]
    return {"wall_s": sum(walls) if walls else None,
            "particles": max(particles) if particles else None}


def run_experiment(experiment: Experiment, folder: Path | None = None) -> dict:
    """Run an experiment; a search needs the ``folder`` of its run files.

    Raises
    ------
    ExperimentFailed
        The command's error (bad bracket, unfinished or unstable run, ...).
    """
    if experiment.kind == "taylor":
        return run_taylor_experiment(experiment)
    if folder is None:
        raise ValueError(f"{experiment.name}: a ballistic-limit search needs a run folder")
    folder.mkdir(parents=True, exist_ok=True)
    return run_search_experiment(experiment, folder)
