r"""``python -m solver convergence``: the resolution study of the paper's table 3.

One case (h1, V0; h2 = total - h1) at several particle spacings; prints the peak von Mises stress
in the backing and V_r against spacing, with the change from the next coarser spacing, beside the
paper's table 3 (peak von Mises stress against the critical-zone element size)::

    python -m solver convergence --ceramic-mm 3 --v0 675 --spacing-mm 2,1.5,1,0.75 \
        --plate-mm 40 --quarter --out runs/convergence/

The cases run as in ``sweep`` (resumable, one process each); the table is also written to
``OUT/convergence.csv``, and the resolution uncertainty it implies to
``OUT/resolution_uncertainty.csv`` (the error bars of the explorer's SPH points, when copied to
``docs/data/``). Spacings at which a layer would hold fewer than 3 particles are refused
before anything runs (exit code 2).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

from solver.cli import UsageError, float_list
from solver.cli.sweep import add_case_arguments, execute

#: the convergence table's file in the output directory
TABLE_NAME = "convergence.csv"
#: the runs' summary in the output directory (the sweep format)
RUNS_NAME = "runs.csv"
#: the resolution-uncertainty table in the output directory (explorer.sph_points reads it)
UNCERTAINTY_NAME = "resolution_uncertainty.csv"
#: the quantities whose resolution uncertainty the study gives (columns of the runs' summary)
UNCERTAIN_QUANTITIES = ("v_r", "e_abs_j", "cone_radius_mm")
#: convergence table columns (name, unit)
COLUMNS = (
    ("h1_mm", "ceramic thickness (mm)"),
    ("h2_mm", "backing thickness (mm)"),
    ("v0", "impact speed (m/s)"),
    ("spacing_mm", "particle spacing (mm)"),
    ("particles", "particles modelled"),
    ("peak_von_mises_backing_mpa", "peak von Mises stress in the backing (MPa)"),
    ("vm_change_pct", "change from the next coarser spacing (%)"),
    ("v_r", "residual velocity (m/s)"),
    ("v_r_change_pct", "change from the next coarser spacing (%)"),
    ("status", "the run's status"),
    ("wall_s", "wall time of the time loop (s)"),
)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``convergence`` command."""
    p = subparsers.add_parser(
        "convergence",
        help="resolution study (paper table 3): peak von Mises stress and V_r vs spacing",
        description="Run one case at several spacings and tabulate the peak von Mises stress "
                    "in the backing and V_r (the paper's table 3).",
    )
    p.add_argument("--ceramic-mm", type=float, required=True, help="ceramic thickness h1 (mm)")
    p.add_argument("--v0", type=float, required=True, help="impact speed (m/s)")
    p.add_argument("--spacing-mm", type=float_list, required=True,
                   help="particle spacings (mm), e.g. 2,1.5,1,0.75")
    p.add_argument("--out", default="runs/convergence", metavar="DIR",
                   help="output directory (default runs/convergence)")
    add_case_arguments(p)
    p.set_defaults(command="convergence")
    return p


def _change(new: float, old: float) -> float:
    if not (math.isfinite(new) and math.isfinite(old)) or old == 0:
        return math.nan
    return 100.0 * (new - old) / abs(old)


def convergence_table(rows: list[dict]) -> list[dict]:
    """Convergence rows (coarse to fine) from sweep summary rows of one case at several spacings.

    Each row's ``*_change_pct`` compares it with the previous, coarser spacing.
    """
    rows = sorted(rows, key=lambda r: -r["spacing_mm"])
    out, prev = [], None
    for r in rows:
        vm = r["peak_von_mises_backing_mpa"]
        out.append({
            "h1_mm": r["h1_mm"],
            "h2_mm": r["h2_mm"],
            "v0": r["v0"],
            "spacing_mm": r["spacing_mm"],
            "particles": r["particles"],
            "peak_von_mises_backing_mpa": vm,
            "vm_change_pct": _change(vm, prev["peak_von_mises_backing_mpa"]) if prev else math.nan,
            "v_r": r["v_r"],
            "v_r_change_pct": _change(r["v_r"], prev["v_r"]) if prev else math.nan,
            "status": r["status"],
            "wall_s": r["wall_s"],
        })
        prev = r
    return out


def write_table(path: str | Path, table: list[dict]) -> None:
    """Write the convergence table as CSV (empty cells for NaN)."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([name for name, _ in COLUMNS])
        for row in table:
            w.writerow(["" if isinstance(row[n], float) and not math.isfinite(row[n])
                        else ("" if row[n] is None else row[n]) for n, _ in COLUMNS])


def read_table(path: str | Path) -> list[dict]:
    """Read a convergence CSV back (numbers as float, NaN for empty cells)."""
    with open(path, newline="") as fh:
        rows = []
        for raw in csv.DictReader(fh):
            row = {}
            for k, v in raw.items():
                if k == "status":
                    row[k] = v
                else:
                    row[k] = float(v) if v != "" else math.nan
            rows.append(row)
    return rows


def uncertainty_table(rows: list[dict]) -> list[dict]:
    """Half-widths max |Q(dx) - Q(dx')| over every finer spacing dx' < dx of the study.

    The distance to the finest run alone can be small by chance where the values oscillate
    with refinement (3/7 mm at 675 m/s: 283.9 / 291.8 / 284.7 m/s at 0.75 / 0.6 / 0.5 mm would
    give 0.75 mm an error bar of 0.8 m/s beside a 7.9 m/s step to 0.6 mm), so the bar is the
    largest distance to any finer spacing. ``rows`` are the runs' summary rows (the sweep
    format); only runs with a finite value count, and the finest such spacing gets no row (its
    own error is unknown).
    """
    out = []
    for quantity in UNCERTAIN_QUANTITIES:
        done = sorted((r for r in rows if math.isfinite(r.get(quantity, math.nan))),
                      key=lambda r: -float(r["spacing_mm"]))
        for i, r in enumerate(done[:-1]):
            finer = done[i + 1:]
            out.append({
                "quantity": quantity,
                "spacing_mm": float(r["spacing_mm"]),
                "half_width": max(abs(float(r[quantity]) - float(f[quantity])) for f in finer),
                "source": (f"max |Q - Q(dx')| over the finer spacings "
                           f"{', '.join(format(float(f['spacing_mm']), 'g') for f in finer)} mm "
                           f"of the resolution study h1/h2 {float(r['h1_mm']):g}/"
                           f"{float(r['h2_mm']):g} mm at {float(r['v0']):g} m/s "
                           f"(python -m solver convergence)"),
            })
    return out


def write_uncertainty(path: str | Path, table: list[dict]) -> None:
    """Write :func:`uncertainty_table` as CSV (quantity, spacing_mm, half_width, source)."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["quantity", "spacing_mm", "half_width", "source"])
        w.writeheader()
        w.writerows(table)


def format_table(table: list[dict]) -> str:
    """The convergence table as aligned text, with the paper's table 3 below it."""
    from solver.paper import paper_table

    def f(x, spec):
        return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else \
            format(x, spec)

    lines = [f"SiC {table[0]['h1_mm']:g} mm / Al {table[0]['h2_mm']:g} mm at "
             f"{table[0]['v0']:g} m/s"] if table else []
    lines += [f"{'dx mm':>6} {'particles':>9} {'peak vM MPa':>11} {'chg %':>6} "
             f"{'V_r m/s':>8} {'chg %':>6} {'status':>10} {'wall s':>7}"]
    for r in table:
        lines.append(f"{f(r['spacing_mm'], 'g'):>6} {f(r['particles'], '.0f'):>9} "
                     f"{f(r['peak_von_mises_backing_mpa'], '.1f'):>11} "
                     f"{f(r['vm_change_pct'], '+.1f'):>6} {f(r['v_r'], '.1f'):>8} "
                     f"{f(r['v_r_change_pct'], '+.1f'):>6} {r['status']:>10} "
                     f"{f(r['wall_s'], '.1f'):>7}")
    t3 = paper_table(3)
    lines.append("paper table 3 (ABAQUS SPH, critical-zone element size -> peak von Mises MPa): "
                 + ", ".join(f"{c:g} mm: {s:.1f}" for c, s in
                             zip(t3["critical_mm"], t3["peak_von_mises_mpa"], strict=True)))
    return "\n".join(lines)


def run(args) -> int:
    """Run the study, write OUT/convergence.csv and print the table."""
    from solver import sweep

    if args.ceramic_mm >= args.total_mm:
        raise UsageError(f"--ceramic-mm {args.ceramic_mm:g} leaves no backing in "
                         f"--total-mm {args.total_mm:g}")
    cases = sweep.sweep_grid([args.ceramic_mm], [args.v0], args.spacing_mm, args.total_mm)
    result = execute(args, cases, RUNS_NAME, sys.argv[1:])
    table = convergence_table(result.rows)
    path = Path(args.out) / TABLE_NAME
    write_table(path, table)
    uncertainty = Path(args.out) / UNCERTAINTY_NAME
    write_uncertainty(uncertainty, uncertainty_table(result.rows))
    print(format_table(table))
    print(f"written: {path}, {uncertainty}")
    return 1 if any(r["status"] == sweep.FAILED for r in result.rows) else 0
