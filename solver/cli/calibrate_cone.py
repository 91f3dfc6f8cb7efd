"""``python -m solver calibrate-cone``: fit the cone half-angle law to SPH-measured cone radii.

::

    python -m solver calibrate-cone --from docs/data/sweep_summary.csv --out FILE.json

``--from`` is a sweep summary CSV or a folder of run files (its finished ``*.h5``). The file
written holds the law's coefficients (:mod:`solver.cone_law`), the fit's residual and every
source run; ``python -m solver analytic --models florence,sph-calibrated`` then uses it.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
from pathlib import Path

from solver.cli import UsageError
from solver.cone_law import EQ5_V_REF
from solver.config import PAPER_DIAMETER_MM

#: the committed sweep (``docs/data/``)
DEFAULT_SOURCE = "docs/data/sweep_summary.csv"
#: the file the ``sph-calibrated`` model reads (:data:`solver.cone_law.DEFAULT_FILE`)
DEFAULT_OUT = "docs/data/cone_law_sph.json"


def add_parser(sub) -> None:
    """Register the ``calibrate-cone`` command."""
    p = sub.add_parser(
        "calibrate-cone",
        help="fit the eq. (5) cone half-angle law to the cone radii of SPH runs",
        description="Fit theta(V0) = theta_ref + slope (V0 - v_ref) (the form of eq. 5) through "
        "Florence's eq. (4) to the cone radii SPH runs measured, and write it as JSON.",
    )
    p.add_argument("--from", dest="source", default=DEFAULT_SOURCE,
                   help=f"sweep summary CSV or folder of run files (default {DEFAULT_SOURCE})")
    p.add_argument("--out", default=DEFAULT_OUT,
                   help=f"the cone-law file to write (default {DEFAULT_OUT}, which the "
                   "sph-calibrated model reads)")
    p.add_argument("--status", default=None,
                   help="comma-separated run outcomes to keep (e.g. perforated); default all")
    p.add_argument("--diameter-mm", type=float, default=PAPER_DIAMETER_MM,
                   help="projectile diameter of CSV rows without a diameter_mm column (mm)")
    p.add_argument("--v-ref", type=float, default=EQ5_V_REF,
                   help="the law's reference speed (m/s), held in the fit (eq. 5's: 220)")
    p.add_argument("--json", action="store_true", help="print the file's content")


def run(args: argparse.Namespace) -> int:
    """Fit, write, print the law and the residual per run."""
    from solver.cone_calibration import (
        file_record,
        fit_points,
        points_from_runs,
        points_from_summary,
    )

    if not (math.isfinite(args.diameter_mm) and args.diameter_mm > 0):
        raise UsageError(f"--diameter-mm must be a finite number > 0 mm, got {args.diameter_mm}")
    source = Path(args.source)
    if source.is_dir():
        points = points_from_runs(source)
    elif source.is_file():
        points = points_from_summary(source, args.diameter_mm)
    else:
        raise UsageError(f"--from: no summary CSV or runs folder at {source}")
    if args.status:
        keep = {s.strip() for s in args.status.split(",") if s.strip()}
        points = [p for p in points if p.status in keep]
    if not points:
        raise UsageError(f"no run with a measured cone radius in {source}"
                         + (f" with status {args.status}" if args.status else ""))
    fit = fit_points(points, args.v_ref)
    argv = ["python", "-m", "solver", "calibrate-cone", "--from", str(source), "--out", args.out]
    if args.status:
        argv += ["--status", args.status]
    record = file_record(fit, points, str(source), shlex.join(argv))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=1) + "\n")
    if args.json:
        print(json.dumps(record, indent=1))
        return 0
    print(f"cone law fitted to {len(points)} runs of {source}: theta = "
          f"{record['theta_ref_deg']:.3f} deg + {record['slope_deg_per_m_s']:.5f} deg/(m/s) "
          f"(V0 - {record['v_ref_m_s']:g} m/s), held >= 0; eq. (5): 34 deg + 0.04359 deg/(m/s)")
    print(f"rms residual of the cone radius: {record['rms_residual_mm']:.3f} mm")
    print(f"{'case':<16}{'h1 mm':>7}{'V0 m/s':>8}{'status':>12}{'a SPH mm':>10}{'a fit mm':>10}")
    for s in record["sources"]:
        print(f"{s['case']:<16}{s['h1_mm']:>7g}{s['v0']:>8g}{s['status']:>12}"
              f"{s['cone_radius_mm']:>10.3f}{s['fitted_cone_radius_mm']:>10.3f}")
    print(f"written: {out}")
    return 0
