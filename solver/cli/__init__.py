"""Command line: ``python -m solver <command> ...``.

Each command lives in its own module of this package with two functions,
``add_parser(subparsers)`` and ``run(args) -> int``. Bad input raises :class:`UsageError`
(or ``ValueError`` from the validated objects); :func:`main` turns both into one line on stderr
and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: command name -> module (imported only when that command runs, so ``--help`` stays fast)
COMMANDS = {
    "analytic": "solver.cli.analytic",
    "design": "solver.cli.design",
    "run": "solver.cli.run",
    "materials": "solver.cli.materials",
    "sweep": "solver.cli.sweep",
    "convergence": "solver.cli.convergence",
    "report": "solver.cli.report",
    "bench": "solver.cli.bench",
    "render": "solver.cli.render",
    "taylor": "solver.cli.taylor",
    "ballistic-limit": "solver.cli.ballistic",
    "calibrate-cone": "solver.cli.calibrate_cone",
    "validate": "solver.cli.validate",
}


class UsageError(Exception):
    """A bad command-line value; reported as one line and exit code 2."""


def _load(name: str):
    return importlib.import_module(COMMANDS[name])


class _Parser(argparse.ArgumentParser):
    """An argument parser that reports a bad flag as one line (and exit code 2)."""

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with one sub-parser per command."""
    parser = _Parser(
        prog="python -m solver",
        description="Ceramic/metal armour penetration: analytical models and SPH.",
    )
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )
    for name in COMMANDS:
        _load(name).add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(_load(args.command).run(args) or 0)
    except (UsageError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def float_list(text: str) -> list[float]:
    """Parse ``"350,675,866"`` into floats (an argparse ``type``)."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}"
        ) from None
    if not values:
        raise argparse.ArgumentTypeError("expected at least one number")
    return values
