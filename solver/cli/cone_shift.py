"""How far the SPH-calibrated cone law moves V_bl and V_r from Florence's (``analytic``)."""

from __future__ import annotations

from solver import analytic
from solver.cone_law import ConeLaw


def shift_records(target, projectile, v0, law: ConeLaw, momentum: bool = False) -> list[dict]:
    """Per speed: both half-angles (deg), both V_bl and V_r (m/s) and their differences."""
    flo = analytic.evaluate("florence", target, projectile, v0, momentum).records()
    cal = analytic.evaluate("sph-calibrated", target, projectile, v0, momentum,
                            cone_law=law).records()
    return [{"v0": f["v0"], "theta_florence_deg": f["theta_deg"],
             "theta_sph_deg": c["theta_deg"], "v_bl_florence": f["v_bl"], "v_bl_sph": c["v_bl"],
             "dv_bl": c["v_bl"] - f["v_bl"], "v_r_florence": f["v_r"], "v_r_sph": c["v_r"],
             "dv_r": c["v_r"] - f["v_r"]} for f, c in zip(flo, cal, strict=True)]


def print_shift(target, projectile, v0, law: ConeLaw, momentum: bool = False) -> None:
    """Print :func:`shift_records` as a table under the models' table."""
    print(f"\nsph-calibrated vs florence (cone law {law.origin}, fitted to "
          f"{len(law.sources)} SPH runs): the half-angle, V_bl and V_r it moves")
    print(f"{'v0 m/s':>9}{'theta F':>9}{'theta S':>9}{'V_bl F':>9}{'V_bl S':>9}{'dV_bl':>9}"
          f"{'V_r F':>9}{'V_r S':>9}{'dV_r':>9}")
    for r in shift_records(target, projectile, v0, law, momentum):
        print(f"{r['v0']:>9.1f}{r['theta_florence_deg']:>9.2f}{r['theta_sph_deg']:>9.2f}"
              f"{r['v_bl_florence']:>9.1f}{r['v_bl_sph']:>9.1f}{r['dv_bl']:>+9.1f}"
              f"{r['v_r_florence']:>9.1f}{r['v_r_sph']:>9.1f}{r['dv_r']:>+9.1f}")
