"""``python -m solver design``: how to split a thickness or areal density (Hetherington 1992)."""

from __future__ import annotations

import argparse
import json

import numpy as np

from solver import analytic
from solver.cli import UsageError
from solver.cli.analytic import _models
from solver.config import PAPER_BACKING_MM, PAPER_CERAMIC_MM, PAPER_V0


def add_parser(sub) -> None:
    """Register the ``design`` command."""
    p = sub.add_parser(
        "design",
        help="ballistic limit over the ceramic/backing split, optimum marked",
        description="V_bl of the analytical models over the ceramic thickness at fixed total "
        "thickness or fixed areal density of the reference target (--ceramic-mm/--backing-mm).",
    )
    p.add_argument("--ceramic-mm", type=float, default=PAPER_CERAMIC_MM, help="reference h1, mm")
    p.add_argument("--backing-mm", type=float, default=PAPER_BACKING_MM, help="reference h2, mm")
    p.add_argument("--constraint", choices=("thickness", "areal_density"), default="thickness")
    p.add_argument("--v0", type=float, default=PAPER_V0,
                   help="impact speed that sets the cone half-angle of eq. (5), m/s")
    p.add_argument("--points", type=int, default=49, help="number of ceramic thicknesses")
    p.add_argument("--models", default=",".join(analytic.PAPER_MODELS))
    p.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    """Sweep and print."""
    if args.points < 2:
        raise UsageError(f"--points must be >= 2, got {args.points}")
    target = analytic.paper_target(args.ceramic_mm, args.backing_mm)
    projectile = analytic.paper_projectile()
    models = _models(args.models)
    h1_max = (target.total_thickness if args.constraint == "thickness"
              else target.areal_density / target.ceramic.density)
    h1 = np.linspace(0.02, 0.98, args.points) * h1_max
    s = analytic.design_sweep(target, projectile, args.constraint, args.v0, h1, models)
    if args.json:
        print(json.dumps({
            "constraint": s.constraint, "v0": s.v0,
            "h1_mm": (s.h1 * 1e3).tolist(), "h2_mm": (s.h2 * 1e3).tolist(),
            "v_bl": {m: v.tolist() for m, v in s.v_bl.items()},
            "optimum": {m: {"h1_mm": o[0] * 1e3, "h2_mm": o[1] * 1e3, "v_bl": o[2]}
                        for m, o in s.optimum.items()},
        }, indent=1))
        return 0
    held = (f"total thickness {target.total_thickness * 1e3:g} mm"
            if args.constraint == "thickness"
            else f"areal density {target.areal_density:.3f} kg/m2")
    print(f"V_bl (m/s) at fixed {held}, theta from v0 = {args.v0:g} m/s")
    print(f"{'h1 mm':>8}{'h2 mm':>8}" + "".join(f"{m:>14}" for m in models))
    for i in range(s.h1.size):
        marks = [" *" if i == int(np.argmax(s.v_bl[m])) else "  " for m in models]
        print(f"{s.h1[i] * 1e3:>8.3f}{s.h2[i] * 1e3:>8.3f}"
              + "".join(f"{s.v_bl[m][i]:>12.1f}{mk}" for m, mk in zip(models, marks, strict=True)))
    print("(* best grid point)")
    for m, (a, b, v) in s.optimum.items():
        print(f"optimum {m}: h1 = {a * 1e3:.2f} mm, h2 = {b * 1e3:.2f} mm, V_bl = {v:.1f} m/s")
    return 0
