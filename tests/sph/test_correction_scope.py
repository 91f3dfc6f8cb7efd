"""Where the kernel-gradient correction acts: the metals alone (``SPHParameters.correct_ceramics``)
and the rows near a contact alone (``SPHParameters.correction_scope = "contact"``).

A steel block and a SiC block side by side (two bodies, 1 mm lattice, a gap of two spacings)
under one linear velocity field v = G x. Corrected SPH differentiates a linear field exactly
also where the kernel is truncated (test_equations); plain SPH is off by 20 % and more at a
free face. With ``correct_ceramics = False`` the steel rows must be the corrected solver's and
the SiC rows the plain solver's, to round-off.
"""

import numpy as np
import pytest

from solver.materials import get_material, pack_materials, update_points
from solver.sph import Solver, SPHParameters
from solver.sph.kernels import SUPPORT
from solver.sph.lattice import box
from solver.sph.particles import Particles
from solver.sph.wall import wall_parameters

DX = 1.0e-3
#: the correction in every row, ceramics included (the defaults correct the metals' contact
#: faces alone)
EVERYWHERE = {"use_correction": True, "correct_ceramics": True, "correction_scope": "all"}
GRAD = np.array([[120.0, 40.0, -10.0], [-25.0, -60.0, 30.0], [15.0, 5.0, 80.0]])


def _two_blocks(gap: float = 2 * DX) -> Particles:
    steel = box((0, 0, 0), (6e-3, 6e-3, 6e-3), DX, 7830.0)
    sic = box((6e-3 + gap, 0, 0), (12e-3 + gap, 6e-3, 6e-3), DX, 3215.0)
    sic.mat[:] = 1
    sic.body[:] = 1
    p = Particles.concat([steel, sic])
    p.v = p.x @ GRAD.T
    return p


def _velocity_gradient(gap: float = 2 * DX, wall_at=None, **sph) -> tuple[np.ndarray, Particles]:
    p = _two_blocks(gap)
    mats = pack_materials([get_material("Steel4340"), get_material("SiC")])
    params = SPHParameters(**sph)
    push = None if wall_at is None else wall_parameters(params, 2, wall_at, 1)
    solver = Solver(params, mats, update_points, wall=push)
    solver.initialise(p)
    return solver.kinematic_rates(p).L, p


def test_metals_only_correction_is_exact_in_the_steel_and_plain_in_the_ceramic():
    plain, p = _velocity_gradient(use_correction=False)
    both, _ = _velocity_gradient(**EVERYWHERE)
    metals, _ = _velocity_gradient(**{**EVERYWHERE, "correct_ceramics": False})
    steel, sic = p.mat == 0, p.mat == 1
    scale = np.abs(GRAD).max()
    # the steel: the corrected gradient, exact at its faces and edges too (M's eigenvalues on
    # an undisturbed lattice block are above the correction's floor but at the corners)
    assert np.abs(metals[steel] - both[steel]).max() < 1e-12 * scale
    assert np.median(np.abs(metals[steel] - GRAD).reshape(-1, 9).max(axis=1)) < 1e-9 * scale
    # the SiC: the plain gradient, with its face error
    assert np.abs(metals[sic] - plain[sic]).max() < 1e-12 * scale
    assert np.abs(metals[sic] - GRAD).max() > 0.2 * scale


def test_contact_scope_corrects_the_rows_within_reach_of_another_body_or_a_wall():
    # blocks one spacing apart: the centres of the facing layers 2 mm apart, within the
    # kernel's reach plus the skin (SUPPORT h + skin h = 2.86 mm at h = 1.3 mm); the next
    # layers 3 mm and more from the other body: out of it
    reach = (SUPPORT + SPHParameters.skin) * SPHParameters.h_factor * DX
    assert 2 * DX < reach < 3 * DX
    plain, p = _velocity_gradient(DX, use_correction=False)
    both, _ = _velocity_gradient(DX, **EVERYWHERE)
    near, _ = _velocity_gradient(DX, **{**EVERYWHERE, "correction_scope": "contact"})
    metals, _ = _velocity_gradient(DX, use_correction=True, correction_scope="contact",
                                   correct_ceramics=False)
    assert np.array_equal(metals, _velocity_gradient(DX)[0])  # the defaults are that scope
    face = np.isclose(p.x[:, 0], 5.5e-3) | np.isclose(p.x[:, 0], 7.5e-3)  # the facing layers
    steel = p.mat == 0
    scale = np.abs(GRAD).max()
    assert face.sum() == 72
    for got, corrected in ((near, face), (metals, face & steel)):
        assert np.abs(got[corrected] - both[corrected]).max() < 1e-12 * scale
        assert np.abs(got[~corrected] - plain[~corrected]).max() < 1e-12 * scale
    assert np.abs(plain[face] - GRAD).max() > 0.1 * scale  # so the two differ on the face
    # a push wall under the blocks (z = 0): the rows within reach of it are corrected too
    walled, _ = _velocity_gradient(DX, wall_at=0.0,
                                   **{**EVERYWHERE, "correction_scope": "contact"})
    by_wall = p.x[:, 2] < reach
    assert set(np.round(p.x[by_wall, 2] * 1e3, 6)) == {0.5, 1.5, 2.5}
    corrected = face | by_wall
    assert np.abs(walled[corrected] - both[corrected]).max() < 1e-12 * scale
    assert np.abs(walled[~corrected] - plain[~corrected]).max() < 1e-12 * scale


def test_an_unknown_correction_scope_is_refused():
    with pytest.raises(ValueError, match="unknown correction_scope 'faces'; known: all, contact"):
        SPHParameters(correction_scope="faces")
