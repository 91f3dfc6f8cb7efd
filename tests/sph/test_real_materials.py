"""The SPH core with the project's material library (JC steel, JH-2 SiC, JC Al 6061-T651)."""

import numpy as np

from solver.materials import get_material, pack_materials, update_points
from solver.sph import Solver, SPHParameters
from solver.sph.lattice import box
from solver.sph.particles import Particles

from .helpers import momentum, run_until

DX = 0.5e-3


def test_steel_on_bonded_sic_aluminium_conserves_and_damages():
    mats = [get_material(n) for n in ("SiC", "Al6061-T651", "Steel4340")]
    cer = box((-3e-3, -3e-3, -2e-3), (3e-3, 3e-3, 0), DX, mats[0].density, mat=0, body=0)
    al = box((-3e-3, -3e-3, -4e-3), (3e-3, 3e-3, -2e-3), DX, mats[1].density, mat=1, body=0)
    rod = box((-1.5e-3, -1.5e-3, DX), (1.5e-3, 1.5e-3, DX + 3e-3), DX, mats[2].density, mat=2,
              body=1, velocity=(0, 0, -675.0))
    p = Particles.concat([cer, al, rod])
    solver = Solver(SPHParameters(), pack_materials(mats), update_points)
    e0 = solver.energy_budget(p)["total"]
    p0 = momentum(p)
    run_until(solver, p, 2.5e-6)
    budget = solver.energy_budget(p)
    assert np.all(np.isfinite(p.x)) and np.all(np.isfinite(p.S))
    assert p.v[p.body == 1, 2].mean() > -675.0 + 50.0     # the projectile was slowed
    assert p.damage[p.mat == 0].max() == 1.0                # the ceramic failed somewhere
    assert budget["plastic_work"] > 0.0                     # the metals yielded
    # conservation with plasticity, damage and contact: momentum to round-off, energy 1 %
    scale = float(np.sum(p.m * np.sqrt((p.v**2).sum(1))))
    assert np.all(np.abs(momentum(p) - p0) < 1e-12 * scale)
    print(f"real materials: energy drift {budget['total'] / e0 - 1:+.3%}")
    assert abs(budget["total"] / e0 - 1.0) < 0.01
    # the energy budget closes: the internal energy (initially 0) is the plastic work, the AV
    # heat, the artificial-stress work, the contact damping, the pressure work, the shear energy
    # released by failure and the elastic shear energy stored in S (a state function,
    # S:S / (4 G rho)), each counted on its own (solver.sph.Solver.energy_budget), to 0.5 % of
    # the initial kinetic energy (e0, all kinetic)
    print("  " + ", ".join(f"{k} {v / e0:+.2%}" for k, v in budget.items()))
    assert budget["art_stress_work"] != 0.0 and budget["failure_release"] > 0.0
    assert abs(budget["unaccounted"]) < 0.005 * e0
