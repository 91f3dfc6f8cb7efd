"""``python -m solver validate``: the validation suite against published experiments.

::

    python -m solver validate                      # everything; writes docs/validation.md
    python -m solver validate --only 'taylor-4340-*'
    python -m solver validate --quick --out /tmp/v --report /tmp/v/validation.md
    python -m solver validate --report-only        # the report from the cache, nothing run

Runs every experiment of :func:`solver.validation.suite.build_suite` (Taylor shots of 4340
and 6061-T6, a spacing study, plate V50s) with one set of numerical parameters, each through
its own ``taylor`` or ``ballistic-limit`` command, stores each result as ``OUT/NAME.json`` and
writes the report (Markdown + PNG figures). Resumable: a rerun skips the experiments whose
stored key (command, case, SPH parameters, materials, physics source) is current
(:mod:`solver.validation.campaign`). ``--quick`` is coarse, for the tests; its results and
report go to ``runs/validation-quick/`` unless ``--out``/``--report`` say otherwise.
"""

from __future__ import annotations

import argparse
import shlex
import sys

#: default cache folders and reports of the full and the quick suite
DEFAULT_OUT = {"full": "runs/validation", "quick": "runs/validation-quick"}
DEFAULT_REPORT = {"full": "docs/validation.md", "quick": "runs/validation-quick/validation.md"}


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``validate`` command."""
    p = subparsers.add_parser(
        "validate",
        help="run the validation suite (Taylor tests, plate V50s) and write docs/validation.md",
        description="Run the validation experiments with one set of numerical parameters "
                    "(resumable: finished ones are skipped) and write the report.",
    )
    p.add_argument("--quick", action="store_true",
                   help="coarse spacings, for the tests (default out and report in "
                        f"{DEFAULT_OUT['quick']}/)")
    p.add_argument("--out", metavar="DIR",
                   help=f"cache folder of the results (default {DEFAULT_OUT['full']})")
    p.add_argument("--report", metavar="FILE.md",
                   help=f"the report (default {DEFAULT_REPORT['full']}); figures in "
                        "figures/validation/ beside it")
    p.add_argument("--only", nargs="+", metavar="NAME",
                   help="run only these experiments (names or shell patterns; the report "
                        "still covers the suite)")
    p.add_argument("--list", action="store_true", help="list the experiments and exit")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: write the report from the results in the cache")
    p.set_defaults(command="validate")
    return p


def run(args) -> int:
    """Run the suite (or list it); returns the exit code."""
    from solver.validation.campaign import run_suite
    from solver.validation.suite import FULL, QUICK, build_suite, select

    settings = QUICK if args.quick else FULL
    suite = build_suite(settings)
    chosen = select(suite, args.only)
    if args.list:
        for e in chosen:
            print(f"{e.name}\t{e.command}")
        return 0
    out = args.out or DEFAULT_OUT[settings.name]
    report = args.report or DEFAULT_REPORT[settings.name]
    argv = sys.argv[1:] if sys.argv[1:2] == ["validate"] else ["validate"]
    run_suite(suite, [] if args.report_only else chosen, out, report, settings=settings,
              command=shlex.join(["python", "-m", "solver", *argv]))
    return 0
