"""``python -m solver analytic``: the analytical models at chosen velocities."""

from __future__ import annotations

import argparse
import json
import math

from solver import analytic
from solver.cli import UsageError, float_list
from solver.config import (
    PAPER_BACKING_MM,
    PAPER_CERAMIC_MM,
    PAPER_DIAMETER_MM,
    PAPER_LENGTH_MM,
)
from solver.paper import table_speeds


def add_parser(sub) -> None:
    """Register the ``analytic`` command."""
    p = sub.add_parser(
        "analytic",
        help="Florence / modified cone-radius models with Recht-Ipson",
        description="Cone radius, ballistic limit, residual velocity and absorbed energy of the "
        "analytical models (SI inside, mm and m/s here).",
    )
    p.add_argument("--ceramic-mm", type=float, default=PAPER_CERAMIC_MM,
                   help="ceramic thickness h1, mm")
    p.add_argument("--backing-mm", type=float, default=PAPER_BACKING_MM,
                   help="backing thickness h2, mm")
    p.add_argument(
        "--v0",
        type=float_list,
        default=[float(v) for v in table_speeds()],
        help="impact velocities, m/s, comma separated (default: the paper's eight)",
    )
    p.add_argument(
        "--models",
        default=",".join(analytic.PAPER_MODELS),
        help=f"comma-separated models out of {', '.join(analytic.MODELS)}",
    )
    p.add_argument("--momentum", action="store_true", help="momentum form of Recht-Ipson")
    g = p.add_argument_group("projectile (default: steel 4340 cylinder 12.7 mm x 15 mm)")
    g.add_argument("--diameter-mm", type=float, default=PAPER_DIAMETER_MM)
    g.add_argument("--length-mm", type=float, default=PAPER_LENGTH_MM)
    g.add_argument(
        "--projectile-density", type=float, default=analytic.PAPER_PROJECTILE_DENSITY,
        help="kg/m3 (with --length-mm gives the mass)",
    )
    g.add_argument("--mass-g", type=float, default=None,
                   help="projectile mass, g (overrides length)")
    m = p.add_argument_group(
        "materials (default: the paper's SiC and Al 6061-T651; a numeric flag overrides the "
        "library value of --ceramic-material / --backing-material)"
    )
    m.add_argument("--ceramic-material", default=None,
                   help="a ceramic of the materials library (python -m solver materials)")
    m.add_argument("--backing-material", default=None,
                   help="a metal of the materials library: density, UTS and elongation")
    m.add_argument("--ceramic-density", type=float, default=None,
                   help=f"kg/m3 (default {analytic.PAPER_CERAMIC_DENSITY:g})")
    m.add_argument("--backing-density", type=float, default=None,
                   help=f"kg/m3 (default {analytic.PAPER_BACKING_DENSITY:g})")
    m.add_argument("--backing-uts-mpa", type=float, default=None,
                   help=f"MPa (default {analytic.PAPER_BACKING_UTS / 1e6:g})")
    m.add_argument("--backing-failure-strain", type=float, default=None,
                   help=f"fraction (default {analytic.PAPER_BACKING_FAILURE_STRAIN:g})")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print a JSON list of records")
    out.add_argument(
        "--compare-paper", action="store_true",
        help="print the paper's tables 4-7 columns beside ours (h1/h2 must be 3/7 or 6/4)",
    )


def inputs_from_args(args: argparse.Namespace) -> tuple[analytic.Target, analytic.Projectile]:
    """The typed target and projectile from parsed arguments (validated by the dataclasses)."""
    for flag in ("ceramic_mm", "backing_mm", "diameter_mm", "length_mm", "mass_g"):
        value = getattr(args, flag)
        if value is not None and not (math.isfinite(value) and value > 0.0):
            unit = flag.rsplit("_", 1)[1]
            raise UsageError(f"--{flag.replace('_', '-')} must be a finite number > 0 {unit}, "
                             f"got {value!r}")
    ceramic = {"density": analytic.PAPER_CERAMIC_DENSITY}
    backing = {"density": analytic.PAPER_BACKING_DENSITY, "uts": analytic.PAPER_BACKING_UTS,
               "failure_strain": analytic.PAPER_BACKING_FAILURE_STRAIN}
    if args.ceramic_material or args.backing_material:
        from solver.materials import get_material  # deferred: the library compiles kernels

        if args.ceramic_material:
            ceramic["density"] = get_material(args.ceramic_material).density
        if args.backing_material:
            mat = get_material(args.backing_material)
            if mat.kind != "metal":
                raise UsageError(f"--backing-material must be a metal, {mat.name} is {mat.kind}")
            backing.update(density=mat.density, uts=mat.ultimate_strength,
                           failure_strain=mat.failure_strain)
    if args.ceramic_density is not None:
        ceramic["density"] = args.ceramic_density
    for key, flag, scale in (("density", "backing_density", 1.0), ("uts", "backing_uts_mpa", 1e6),
                             ("failure_strain", "backing_failure_strain", 1.0)):
        if getattr(args, flag) is not None:
            backing[key] = getattr(args, flag) * scale
    target = analytic.Target(
        analytic.CeramicLayer(thickness=args.ceramic_mm * 1e-3, **ceramic),
        analytic.BackingLayer(thickness=args.backing_mm * 1e-3, **backing),
    )
    if args.mass_g is not None:
        projectile = analytic.Projectile(args.diameter_mm * 1e-3, args.mass_g * 1e-3)
    else:
        projectile = analytic.Projectile.cylinder(
            args.diameter_mm * 1e-3, args.length_mm * 1e-3, args.projectile_density
        )
    return target, projectile


def _models(text: str) -> list[str]:
    models = [m.strip() for m in text.split(",") if m.strip()]
    unknown = [m for m in models if m not in analytic.MODELS]
    if unknown or not models:
        raise UsageError(f"--models takes {', '.join(analytic.MODELS)}; got {text!r}")
    return models


def run(args: argparse.Namespace) -> int:
    """Evaluate and print."""
    target, projectile = inputs_from_args(args)
    models = _models(args.models)
    if args.compare_paper:
        from solver.cli.compare import print_comparison

        return print_comparison(target, projectile, models, args.momentum)
    records = []
    for model in models:
        records += analytic.evaluate(model, target, projectile, args.v0, args.momentum).records()
    if args.json:
        print(json.dumps(records, indent=1))
        return 0
    print(
        f"target: ceramic {target.ceramic.thickness * 1e3:g} mm ({target.ceramic.density:g} kg/m3)"
        f" on backing {target.backing.thickness * 1e3:g} mm ({target.backing.density:g} kg/m3, "
        f"UTS {target.backing.uts / 1e6:g} MPa, eps_f {target.backing.failure_strain:g}); "
        f"projectile {projectile.diameter * 1e3:g} mm, {projectile.mass * 1e3:.2f} g"
    )
    print(f"{'model':<13}{'v0 m/s':>9}{'theta deg':>11}{'a mm':>9}{'V_bl m/s':>10}"
          f"{'V_r m/s':>10}{'E_abs J':>10}")
    for r in records:
        print(f"{r['model']:<13}{r['v0']:>9.1f}{r['theta_deg']:>11.2f}{r['cone_radius_mm']:>9.3f}"
              f"{r['v_bl']:>10.2f}{r['v_r']:>10.2f}{r['e_abs_j']:>10.2f}")
    if any(math.isnan(r["v_r"]) for r in records):
        return 1
    return 0
