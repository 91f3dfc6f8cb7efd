r"""``python -m solver taylor``: a Taylor impact test, a flat-ended rod onto a rigid anvil.

::

    python -m solver taylor --material Steel4340-JC1985 --v0 208 --length-mm 25.4 \\
        --diameter-mm 7.62 --quarter --json

The rod (the case's projectile) moves in -z onto the rigid, frictionless anvil z = 0 (the push
wall of :mod:`solver.sph.wall`; ``--wall mirror`` for a symmetry plane) until it is at rest
(kinetic energy below 0.1 % of the initial) or rebounds (:class:`solver.stopping.RodAtRest`),
the end time being a cap (status ``unfinished`` if reached). Then the rod is measured
(:func:`solver.validation.taylor.measure_taylor_rod`) and, where the rod and speed match a
published shot of its material (:func:`solver.validation.data.taylor_shots`), set beside it.

The summary (text, or one JSON object with ``--json``; NaN becomes null):
``final_length_mm``, ``final_length_anvil_mm`` (counted from the anvil, see
:func:`solver.validation.taylor_run.final_length_from_anvil`), ``mushroom_diameter_mm`` (the
footprint diameter at the anvil), ``w_mm`` (the diameter at 0.2 L0 from the impact face),
``undeformed_length_mm`` (X, the rear part behind the plastic front) and ``taylor_yield_mpa``
(Taylor's 1948 dynamic yield stress of the computed L_f and X), ``energy_error``,
``particles``, ``failed_particles`` (the rod's particles with damage 1 at the end),
``wall_s``, ``profile`` (``z_mm``, ``radius_mm``), ``v0``, ``material``, ``l0_mm``, ``d0_mm``,
``spacing_mm``, ``status`` (``stopped``, ``rebound`` or ``unfinished``), ``end_time_us``,
``measured`` (the shot's Lf, Dm, W, X in mm and our differences in per cent,
and Taylor's yield stress of the shot, or null) and a few more. ``--out FILE.h5`` also writes a
normal run file. Exit codes: 0 done, 2 bad input or an unstable run (one ``error:`` line).
"""

from __future__ import annotations

import json
import sys

from solver.cli import UsageError
from solver.cli.run import _jsonable, format_summary, open_writer, sph_param
from solver.validation.scoring import percent_difference


def add_parser(subparsers):
    """Register the ``taylor`` command."""
    p = subparsers.add_parser(
        "taylor",
        help="run a Taylor impact test (a rod onto a rigid anvil) and measure the rod",
        description="A flat-ended rod at V0 onto a rigid, frictionless anvil, run until it is "
                    "at rest or rebounds; the final length, mushroom diameter and W, compared "
                    "with the published shot where one matches.",
    )
    g = p.add_argument_group("the rod")
    g.add_argument("--material", required=True,
                   help="rod material: a library name, or a .toml material file")
    g.add_argument("--v0", type=float, required=True, help="impact speed (m/s)")
    g.add_argument("--length-mm", type=float, required=True, help="rod length L0 (mm)")
    g.add_argument("--diameter-mm", type=float, required=True, help="rod diameter D0 (mm)")
    r = p.add_argument_group("the model")
    r.add_argument("--spacing-mm", type=float,
                   help="particle spacing (mm); default D0/16")
    r.add_argument("--quarter", action="store_true",
                   help="quarter model with symmetry planes x = 0, y = 0")
    r.add_argument("--wall", choices=("push", "mirror"), default="push",
                   help="the anvil: a push-only penalty wall (default) or a mirror plane")
    r.add_argument("--end-us", type=float,
                   help="end time cap (us); default 3 L0/V0, at least 20 us")
    r.add_argument("--output-us", type=float, help="snapshot interval (us), for --out")
    r.add_argument("--rest-ke-fraction", type=float,
                   help="at rest below this fraction of the initial kinetic energy "
                        "(default 0.001; 0 waits for the rebound)")
    r.add_argument("--sph", type=sph_param, action="append", default=[], metavar="NAME=VALUE",
                   help="an SPH numerical parameter (repeatable)")
    o = p.add_argument_group("output")
    o.add_argument("--json", action="store_true", help="print the summary as JSON")
    o.add_argument("--quiet", action="store_true", help="no progress bar")
    o.add_argument("--out", metavar="FILE.h5", help="also write a run file")
    o.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.set_defaults(command="taylor")
    return p


def case_from_args(args):
    """The validated Taylor case of the parsed arguments."""
    from solver.validation.taylor_run import taylor_case

    if args.rest_ke_fraction is not None and not 0.0 <= args.rest_ke_fraction < 1.0:
        raise UsageError(f"--rest-ke-fraction must lie in [0, 1), got {args.rest_ke_fraction:g}")
    return taylor_case(args.material, args.v0, args.length_mm, args.diameter_mm,
                       spacing_mm=args.spacing_mm, quarter=args.quarter, wall=args.wall,
                       end_us=args.end_us, output_us=args.output_us, sph=dict(args.sph),
                       name=f"taylor_{args.material}_{args.v0:g}")


def format_taylor(result: dict) -> str:
    """The Taylor summary as aligned lines (the profile left out)."""
    flat = {k: v for k, v in result.items() if k not in ("profile", "measured")}
    text = format_summary(flat)
    shot = result.get("measured")
    if shot:
        text += f"\nmeasured ({shot['source']}):"
        for name in ("lf", "dm", "w", "xf"):
            value, diff = shot[f"{name}_mm"], shot[f"{name}_diff_pct"]
            if value is None or diff is None:
                text += f"\n  {name:<3} not reported"
            else:
                text += f"\n  {name:<3} {value:.4g} mm, this run {diff:+.2f} %"
        ours, theirs = result.get("taylor_yield_mpa"), shot.get("taylor_yield_mpa")
        if ours is not None and theirs is not None:
            text += (f"\n  Taylor's yield stress {theirs:.4g} MPa, this run's "
                     f"{percent_difference(ours, theirs):+.1f} %")
    return text


def run(args) -> int:
    """Build, run and measure the Taylor test; print its summary. Returns the exit code."""
    from solver.run import TimeStepCollapse
    from solver.validation.taylor_run import run_taylor

    case = case_from_args(args)
    writer = open_writer(args, case)
    hooks = {} if writer is None else {"on_snapshot": writer.write_snapshot,
                                       "on_step": writer.append_series}
    try:
        result = run_taylor(case, progress=not args.quiet,
                            rest_ke_fraction=args.rest_ke_fraction, **hooks)
    except TimeStepCollapse as exc:
        if writer is not None:
            writer.finish(status="failed", error=str(exc))
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BaseException as exc:
        if writer is not None:
            writer.finish(status="failed", error=f"{type(exc).__name__}: {exc}")
        raise
    out = _jsonable_deep(result.to_dict())
    if writer is not None:
        writer.finish(_jsonable({**result.summary.to_dict(), "taylor": out}))
    print(json.dumps(out) if args.json else format_taylor(out))
    return 0


def _jsonable_deep(value):
    """NaN -> None throughout nested dicts and lists (JSON has no NaN)."""
    if isinstance(value, dict):
        return {k: _jsonable_deep(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable_deep(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalars
        value = value.item()
    return _jsonable({"v": value})["v"]
