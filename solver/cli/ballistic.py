r"""``python -m solver ballistic-limit``: the ballistic limit of a case by bisection on V0.

::

    python -m solver ballistic-limit --layer Al6061-T651:6.4 --projectile Steel4340 \
        --diameter-mm 19.9 --length-mm 22.03 --plate-mm 80 --spacing-mm 0.8 \
        --v-min 80 --v-max 250 --tol 4 --out runs/v50-6.4/ --json

The case is that of ``python -m solver run`` (a case file and/or the same flags; ``--v0`` is the
search's to set). :func:`solver.validation.ballistic.find_ballistic_limit` runs it at ``--v-min``
and ``--v-max`` first (the lower must not perforate, the upper must), then halves the bracket
until it is at most ``--tol`` wide. With ``--out DIR`` each run is a normal run file
``DIR/v0-<V0>.h5`` and the result is also written to ``DIR/ballistic_limit.json``; running the
same command again reuses the finished runs in DIR (:func:`~solver.validation.ballistic.
finished_outcomes`) and makes no run twice. A DIR holding runs of another case is refused.

The summary (text, or one JSON object with ``--json``): ``v_bl`` (the final bracket's
midpoint), ``v_below``, ``v_above``, ``runs`` (each with ``v0``, ``perforated``, ``v_r``,
``status``, ``run``, ``reused``) and ``recht_ipson`` (the Recht-Ipson fit through the
perforating runs, or null with ``recht_ipson_error``). Each run is logged to stderr as it ends.
A run still unfinished at the end time (near the limit the projectile can still be moving
inside the target) is continued from its last snapshot with its end time doubled, up to
``EXTEND_UP_TO`` times the case's (logged); the run file then records the longer end time.
Exit codes: 0 done; 2 bad input, a bracket that does not bracket, a run unfinished even then,
or an unstable one: one ``error:`` line.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from solver.cli import UsageError
from solver.cli.run import _jsonable, add_case_flags, case_from_args

#: the result's file in ``--out``
RESULT_NAME = "ballistic_limit.json"
#: an unfinished run is continued (its end time doubled each time) up to this many times the
#: case's end time
EXTEND_UP_TO = 4.0


def add_parser(subparsers):
    """Register the ``ballistic-limit`` command."""
    p = subparsers.add_parser(
        "ballistic-limit",
        help="find a case's ballistic limit by bisection on the impact speed",
        description="Bisection on V0 between a speed that does not perforate and one that "
                    "does, each run a run file in --out (resumable).",
    )
    add_case_flags(p)
    s = p.add_argument_group("the search")
    s.add_argument("--v-min", type=float, required=True,
                   help="a speed that does not perforate (m/s)")
    s.add_argument("--v-max", type=float, required=True, help="a speed that perforates (m/s)")
    s.add_argument("--tol", type=float, required=True,
                   help="largest width of the final bracket (m/s)")
    s.add_argument("--p", type=float, help="hold the Recht-Ipson exponent at this value")
    o = p.add_argument_group("output")
    o.add_argument("--out", metavar="DIR", help="folder of the run files (resumable)")
    o.add_argument("--json", action="store_true", help="print the result as JSON")
    o.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(command="ballistic-limit")
    return p


def run_file_name(v0: float) -> str:
    """The run file of the run at ``v0`` (m/s) in ``--out``: ``v0-<V0>.h5``."""
    return f"v0-{v0:.6g}.h5"


def _case_at(case, v0: float):
    from solver.config import validate

    return validate(case.replace(projectile=_replace(case.projectile, v0=float(v0))))


def _replace(obj, **changes):
    import dataclasses

    return dataclasses.replace(obj, **changes)


def check_folder_case(case, known) -> None:
    """Refuse reused runs of another case than ``case`` (all but V0 compared).

    Raises
    ------
    UsageError
        A run file of ``known`` whose stored case differs.
    """
    from solver.config import case_from_tables
    from solver.io import open_run

    for o in known:
        try:
            stored = case_from_tables(open_run(o.run).metadata()["case"], source=o.run)
        except (KeyError, ValueError, OSError) as exc:
            raise UsageError(f"cannot read the case of {o.run}: {exc}") from None
        # a run continued past the end time (``EXTEND_UP_TO``) is still of this case
        stored = _with_end_time(stored, case.run.end_time)
        if stored.to_dict() != _case_at(case, stored.projectile.v0).to_dict():
            raise UsageError(f"{o.run} is a run of another case than this search's; use "
                             "another --out")


def _with_end_time(case, end_time: float):
    return case.replace(run=_replace(case.run, end_time=float(end_time)))


def run_one(case, path: Path | None, progress: bool, resume: bool = False) -> dict:
    """Run one case (into the run file ``path`` if given); returns its summary dict.

    ``resume``: continue ``path`` from its last snapshot to ``case``'s end time (a run of the
    same case with an earlier end time), instead of starting it again.
    """
    from solver.run import run_case

    if path is None:
        return run_case(case, progress=progress).to_dict()
    from solver.io import RunFileError, RunWriter, open_run
    from solver.materials import get_material, material_as_dict

    state = series = None
    try:
        if resume:
            series = open_run(path).series()
            writer, state = RunWriter.resume(path, None)
        else:
            writer = RunWriter(path, None, overwrite=True)  # not a finished run: run it again
    except RunFileError as exc:
        raise UsageError(str(exc)) from None
    names = {case.projectile.material, *(layer.material for layer in case.target.stack)}
    writer.write_metadata(case.to_dict(), {n: material_as_dict(get_material(n)) for n in names},
                          extra={"case_toml": case.to_toml(), "case_name": case.name})
    try:
        summary = run_case(case, on_snapshot=writer.write_snapshot, on_step=writer.append_series,
                           progress=progress, restart=state, restart_series=series).to_dict()
    except BaseException as exc:
        writer.finish(status="failed", error=f"{type(exc).__name__}: {exc}")
        raise
    writer.finish(_jsonable(summary))
    return summary


def format_result(result: dict) -> str:
    """The result as a few lines: the limit, the bracket and the runs."""
    lines = [f"ballistic limit  {result['v_bl']:.6g} m/s  (bracket {result['v_below']:.6g} - "
             f"{result['v_above']:.6g} m/s, {result['n_runs']} runs, {result['n_new_runs']} new)"]
    for r in result["runs"]:
        v_r = "n/a" if r["v_r"] is None else f"{r['v_r']:.4g}"
        lines.append(f"  V0 {r['v0']:>9.6g}  {r['status'] or '?':<10}  V_r {v_r:>8}  "
                     f"{'(reused) ' if r['reused'] else ''}{r['run']}")
    fit = result.get("recht_ipson")
    if fit:
        lines.append(f"Recht-Ipson: V_bl {fit['v_bl']:.6g} m/s, a {fit['a']:.4g}, "
                     f"p {fit['p']:.4g} ({fit['n']} runs, rms {fit['rms']:.3g} m/s)")
    else:
        lines.append(f"Recht-Ipson: no fit ({result.get('recht_ipson_error')})")
    return "\n".join(lines)


def run(args) -> int:
    """Search the ballistic limit; print the result. Returns the exit code."""
    from solver.run import TimeStepCollapse
    from solver.validation.ballistic import Outcome, find_ballistic_limit, finished_outcomes

    if args.v0 is not None:
        raise UsageError("--v0 is set by the search; give --v-min and --v-max instead")
    case = case_from_args(args)
    for v in (args.v_min, args.v_max):  # both ends are valid cases before anything runs
        if v is not None and v > 0:
            _case_at(case, v)
    folder = Path(args.out) if args.out else None
    known = []
    if folder is not None:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"cannot create --out {folder}: {exc.strerror or exc}") from None
        known = finished_outcomes(folder)
        check_folder_case(case, known)

    def run_at(v0: float) -> Outcome:
        path = None if folder is None else folder / run_file_name(v0)
        at = _case_at(case, v0)
        summary = run_one(at, path, progress=not args.quiet)
        while (summary.get("status") == "unfinished"
               and 2.0 * at.run.end_time <= EXTEND_UP_TO * case.run.end_time * (1.0 + 1e-9)):
            longer = _with_end_time(at, 2.0 * at.run.end_time)
            print(f"V0 = {v0:g} m/s: unfinished at {at.run.end_time * 1e6:g} us, continued to "
                  f"{longer.run.end_time * 1e6:g} us", file=sys.stderr, flush=True)
            summary = run_one(longer, path, progress=not args.quiet, resume=path is not None)
            at = longer
        return Outcome.from_summary(summary, run=str(path or ""))

    def log(o: Outcome) -> None:
        print(f"V0 = {o.v0:g} m/s: {o.status}, V_r = {o.v_r:.4g} m/s"
              f"{f' ({o.run})' if o.run else ''}", file=sys.stderr, flush=True)

    try:
        result = find_ballistic_limit(run_at, args.v_min, args.v_max, args.tol, known=known,
                                      p=args.p, on_outcome=log)
    except TimeStepCollapse as exc:
        raise UsageError(str(exc)) from None
    if folder is not None:
        result.write_json(folder / RESULT_NAME)
    out = result.to_dict()
    print(json.dumps(out) if args.json else format_result(out))
    return 0
