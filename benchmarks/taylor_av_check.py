"""Taylor check of an artificial-viscosity (or contact) change: 4340 rod at 208 m/s on a rigid wall.

The Johnson & Cook (1983) shot (solver.validation.data, first 4340 row): D0 7.62 mm, L0 25.4 mm,
V0 208 m/s, measured L_f 22.48 mm and footprint D_m 11.10 mm. The rod is the library's
``Steel4340-JC1985`` (the JC 1983 strength of that lot), a quarter model (symmetry planes x = 0,
y = 0) standing on the plane z = 0, which is a third symmetry plane: the frictionless rigid wall
is emulated by the rod's mirror image, one body with the rod (mirror ghosts carry the source's
body id, so the rod meets its image through the SPH sums, not through contact). The run stops
when the kinetic energy is below 1 % of the initial (or at ``--max-us``); the rod is measured by
:func:`solver.validation.taylor.measure_taylor_rod`.

    python benchmarks/taylor_av_check.py                        # all AV forms at 0.5 mm
    python benchmarks/taylor_av_check.py --spacing-mm 0.5 0.35 --av bulk monaghan

Not part of the test suite (minutes per run). Prints a table: L_f, D_m and their errors against
the measurement, W, the energy budget at the end (fractions of the initial kinetic energy) and
the wall time.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from solver.materials import get_material, pack_materials
from solver.sph import MirrorGhosts, Solver, SPHParameters, SymmetryPlane
from solver.sph.lattice import box
from solver.sph.parameters import AV_FORMS
from solver.validation.data import taylor_shots
from solver.validation.taylor import measure_taylor_rod

MATERIAL = "Steel4340-JC1985"
#: stop when the kinetic energy falls below this fraction of the initial
KE_STOP = 0.01


def rod(spacing: float, d0: float, l0: float, v0: float, density: float):
    """Quarter rod: x, y >= 0 inside radius d0/2, 0 < z < l0, moving at -v0 in z."""
    r = 0.5 * d0
    p = box((0.0, 0.0, 0.0), (r + spacing, r + spacing, l0), spacing, density,
            velocity=(0.0, 0.0, -v0))
    return p.take(np.hypot(p.x[:, 0], p.x[:, 1]) <= r)


def run(av: str, spacing: float, max_us: float, shot) -> dict:
    """One rod; ``spacing`` is rounded so that L0 is a whole number of spacings."""
    spacing = shot.l0 / round(shot.l0 / spacing)
    mat = get_material(MATERIAL)
    p = rod(spacing, shot.d0, shot.l0, shot.v0, mat.density)
    planes = [SymmetryPlane(0, 0.0, +1), SymmetryPlane(1, 0.0, +1), SymmetryPlane(2, 0.0, +1)]
    solver = Solver(SPHParameters(av=av), pack_materials([mat]), ghosts=MirrorGhosts(planes))
    e0 = solver.energy_budget(p)["total"]
    k0 = 0.5 * float(np.sum(p.m * (p.v**2).sum(axis=1)))
    t, t0 = 0.0, time.perf_counter()
    while t < max_us * 1e-6:
        dt = solver.stable_dt(p)
        solver.step(p, dt)
        t += dt
        if solver.steps % 20 == 0 and 0.5 * np.sum(p.m * (p.v**2).sum(axis=1)) < KE_STOP * k0:
            break
    wall = time.perf_counter() - t0
    m = measure_taylor_rod(p.x, spacing, l0=shot.l0)
    budget = solver.energy_budget(p)
    return {"av": av, "spacing_mm": spacing * 1e3, "n": len(p), "t_us": t * 1e6,
            "steps": solver.steps, "lf": m.final_length_mm, "dm": m.mushroom_diameter_mm,
            "w": m.w_mm, "budget": {k: v / k0 for k, v in budget.items()},
            "drift": budget["total"] / e0 - 1.0, "wall_s": wall}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--av", nargs="+", default=list(AV_FORMS), choices=AV_FORMS)
    ap.add_argument("--spacing-mm", nargs="+", type=float, default=[0.5])
    ap.add_argument("--max-us", type=float, default=150.0)
    args = ap.parse_args(argv)
    shot = taylor_shots("4340", source="Johnson & Cook")[0]
    lf_ref, dm_ref = shot.lf * 1e3, shot.dm * 1e3
    print(f"{MATERIAL}, D0 {shot.d0 * 1e3:.2f} mm, L0 {shot.l0 * 1e3:.1f} mm, V0 {shot.v0:.0f} m/s;"
          f" measured L_f {lf_ref:.2f} mm, D_m {dm_ref:.2f} mm, W {shot.w * 1e3:.2f} mm")
    head = (f"{'av':9s} {'dx mm':>5s} {'N':>6s} {'t us':>6s} {'L_f mm':>7s} {'err':>6s} "
            f"{'D_m mm':>7s} {'err':>6s} {'W mm':>5s} {'plastic':>7s} {'AV':>6s} {'AS':>6s} "
            f"{'unacc':>6s} {'drift':>6s} {'wall s':>6s}")
    print(head)
    for dx in args.spacing_mm:
        for av in args.av:
            r = run(av, dx * 1e-3, args.max_us, shot)
            b = r["budget"]
            w = r["w"] if math.isfinite(r["w"]) else float("nan")
            print(f"{av:9s} {r['spacing_mm']:5.3f} {r['n']:6d} {r['t_us']:6.1f} {r['lf']:7.2f} "
                  f"{r['lf'] / lf_ref - 1:+6.1%} {r['dm']:7.2f} {r['dm'] / dm_ref - 1:+6.1%} "
                  f"{w:5.2f} {b['plastic_work']:7.1%} {b['av_work']:6.1%} "
                  f"{b['art_stress_work']:+6.1%} {b['unaccounted']:+6.2%} {r['drift']:+6.2%} "
                  f"{r['wall_s']:6.0f}", flush=True)


if __name__ == "__main__":
    main()
