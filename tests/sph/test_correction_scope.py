"""The kernel-gradient correction of the metals alone (``SPHParameters.correct_ceramics``).

A steel block and a SiC block side by side (two bodies, 1 mm lattice, a gap of two spacings)
under one linear velocity field v = G x. Corrected SPH differentiates a linear field exactly
also where the kernel is truncated (test_equations); plain SPH is off by 20 % and more at a
free face. With ``correct_ceramics = False`` the steel rows must be the corrected solver's and
the SiC rows the plain solver's, to round-off.
"""

import numpy as np

from solver.materials import get_material, pack_materials, update_points
from solver.sph import Solver, SPHParameters
from solver.sph.lattice import box
from solver.sph.particles import Particles

DX = 1.0e-3
GRAD = np.array([[120.0, 40.0, -10.0], [-25.0, -60.0, 30.0], [15.0, 5.0, 80.0]])


def _two_blocks() -> Particles:
    steel = box((0, 0, 0), (6e-3, 6e-3, 6e-3), DX, 7830.0)
    sic = box((8e-3, 0, 0), (14e-3, 6e-3, 6e-3), DX, 3215.0)
    sic.mat[:] = 1
    sic.body[:] = 1
    p = Particles.concat([steel, sic])
    p.v = p.x @ GRAD.T
    return p


def _velocity_gradient(**sph) -> tuple[np.ndarray, Particles]:
    p = _two_blocks()
    mats = pack_materials([get_material("Steel4340"), get_material("SiC")])
    solver = Solver(SPHParameters(**sph), mats, update_points)
    solver.initialise(p)
    return solver.kinematic_rates(p).L, p


def test_metals_only_correction_is_exact_in_the_steel_and_plain_in_the_ceramic():
    plain, p = _velocity_gradient()
    both, _ = _velocity_gradient(use_correction=True)
    metals, _ = _velocity_gradient(use_correction=True, correct_ceramics=False)
    steel, sic = p.mat == 0, p.mat == 1
    scale = np.abs(GRAD).max()
    # the steel: the corrected gradient, exact at its faces and edges too (M's eigenvalues on
    # an undisturbed lattice block are above the correction's floor but at the corners)
    assert np.abs(metals[steel] - both[steel]).max() < 1e-12 * scale
    assert np.median(np.abs(metals[steel] - GRAD).reshape(-1, 9).max(axis=1)) < 1e-9 * scale
    # the SiC: the plain gradient, with its face error
    assert np.abs(metals[sic] - plain[sic]).max() < 1e-12 * scale
    assert np.abs(metals[sic] - GRAD).max() > 0.2 * scale
