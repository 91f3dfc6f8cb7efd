"""Run the validation suite resumably and keep its report current.

:func:`run_suite` goes through the chosen experiments in the suite's order; each one whose
cache record (:mod:`solver.validation.cache`) holds the current key is skipped, every other
one is run (:func:`solver.validation.execute.run_experiment`) and its result, or the error that
ended it, stored under its key. After each experiment the report is written again from every
current record of the whole suite, so an interrupted campaign leaves a report of what it has.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from solver.validation import cache, execute
from solver.validation.report import write_report


def keys_of(suite, code: str | None = None) -> dict[str, str]:
    """Each experiment's current key (name -> key).

    ``code`` is the code fingerprint for all of them; default each kind's own
    (:func:`cache.code_fingerprint` with ``kind``).
    """
    codes = {kind: code if code is not None else cache.code_fingerprint(kind=kind)
             for kind in {e.kind for e in suite}}
    return {e.name: cache.experiment_key(e.argv, execute.build_case(e), codes[e.kind])
            for e in suite}


def one_parameter_set(suite):
    """The SPH parameters every experiment runs with; ValueError if they are not one set."""
    from solver.config import sph_parameters

    sets = {e.name: sph_parameters(execute.build_case(e)) for e in suite}
    first = next(iter(sets.values()))
    other = [name for name, s in sets.items() if s != first]
    if other:
        raise ValueError(f"the suite must run with one set of numerical parameters; "
                         f"{', '.join(other)} differ from {suite[0].name}'s")
    return first


def current_records(suite, out: Path, keys: dict[str, str]) -> list[tuple]:
    """``(experiment, record or None)`` for the whole suite: None where no current record."""
    return [(e, cache.load(out, e.name, keys[e.name])) for e in suite]


def run_one(experiment, out: Path, key: str, log=None) -> dict:
    """Run an experiment and store its record (result or error) under ``key``."""
    folder = out / execute.run_folder_name(experiment, key)
    start = time.perf_counter()
    try:
        result = execute.run_experiment(experiment, folder)
        error = None
    except execute.ExperimentFailed as exc:
        result, error = exc.partial, str(exc)
    elapsed = time.perf_counter() - start
    cache.store(out, experiment.name, key, result, error)
    if log:
        log(f"{experiment.name}: {'failed: ' + error if error else 'done'} ({elapsed:.0f} s)")
    return cache.load(out, experiment.name, key)


def run_suite(suite, chosen, out: str | Path, report: str | Path, *, settings, command: str,
              figures_dir: str | Path | None = None, log=None) -> list[tuple]:
    """Run the ``chosen`` experiments of ``suite`` that have no current record; write the report.

    Parameters
    ----------
    suite : list of Experiment
        The whole suite (the report covers it all).
    chosen : list of Experiment
        Those to run if not current (e.g. :func:`solver.validation.suite.select`).
    out : path
        The cache folder (records ``NAME.json``, a search's run files in ``NAME-KEY/``).
    report : path
        The Markdown report.
    settings : Settings
        The suite's settings (for the report).
    command : str
        The command line, for the report.
    figures_dir : path, optional
        The report's figures' folder.
    log : callable, optional
        ``log(line)`` for progress (default: stderr).

    Returns
    -------
    list of (Experiment, dict or None)
        The suite with its current records.
    """
    log = log or (lambda line: print(line, file=sys.stderr, flush=True))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    code = cache.code_fingerprint()
    keys = keys_of(suite)
    sph = one_parameter_set(suite)

    def report_now():
        return write_report(current_records(suite, out, keys), report, command=command,
                            settings=settings, sph_parameters=sph, code_key=code,
                            figures_dir=figures_dir)

    for e in chosen:
        if cache.load(out, e.name, keys[e.name]) is not None:
            log(f"{e.name}: current result in {cache.path_of(out, e.name)}, skipped")
            continue
        log(f"{e.name}: running `{e.command}`")
        run_one(e, out, keys[e.name], log)
        report_now()
    path = report_now()
    log(f"report: {path}")
    return current_records(suite, out, keys)
