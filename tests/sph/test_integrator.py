"""Integrator details: the Verlet skin changes nothing, clamped particles stay put, bad input."""

import numpy as np
import pytest

from solver.sph import SPHParameters
from solver.sph.elastic import AL6061_ELASTIC
from solver.sph.lattice import box
from solver.sph.particles import Particles

from .helpers import make_solver, run_until

DX = 1.0e-3


def _collision():
    a = box((0, 0, 0), (5e-3, 5e-3, 5e-3), DX, 2703.0, body=0, velocity=(3.0, 0, -300.0))
    b = box((0, 0, -5.5e-3), (6e-3, 6e-3, -0.5e-3), DX, 2703.0, body=1)
    b.fixed = b.x[:, 2] < -4.9e-3  # clamp the bottom layer of the lower block
    return Particles.concat([a, b])


def test_skin_and_rebuild_schedule_do_not_change_the_result():
    # pairs outside the support contribute exactly zero, so a list built with a skin (and
    # rebuilt only when a particle may have moved half of it) gives the same motion as a list
    # rebuilt every step, up to summation-order round-off. With the plain kernel gradient: the
    # default correction of the contact faces corrects the rows within (SUPPORT + skin) h of
    # another body at each rebuild (all that can come within reach before the next one), so
    # its band of corrected rows, and the motion, follow the skin
    runs = {}
    for skin in (0.0, 0.3):
        p = _collision()
        solver = make_solver([AL6061_ELASTIC], SPHParameters(skin=skin, use_correction=False))
        for _ in range(200):
            solver.step(p, 2.0e-8)
        runs[skin] = (p, solver.rebuilds)
    (p0, n0), (p1, n1) = runs[0.0], runs[0.3]
    assert n0 == 201 and n1 < 60  # every step (+ the initial build) versus a few rebuilds
    assert p0.v[p0.body == 0, 2].mean() > -300.0 + 20.0  # the blocks did meet
    assert np.allclose(p0.x, p1.x, rtol=0, atol=1e-12)
    assert np.allclose(p0.v, p1.v, rtol=0, atol=1e-7)


def test_clamped_particles_do_not_move_but_push():
    p = _collision()
    clamped = p.fixed.copy()
    x0 = p.x[clamped].copy()
    solver = make_solver([AL6061_ELASTIC])
    run_until(solver, p, 6e-6)
    assert np.array_equal(p.x[clamped], x0) and np.all(p.v[clamped] == 0.0)
    assert np.abs(p.S[clamped]).max() > 0.0  # they carry stress like any particle


def test_bad_input_is_refused_before_any_kernel_runs():
    p = _collision()
    solver = make_solver([AL6061_ELASTIC])
    with pytest.raises(ValueError):
        solver.step(p, 0.0)
    p.mat[0] = 3  # no such material row
    with pytest.raises(ValueError, match="material ids"):
        make_solver([AL6061_ELASTIC]).initialise(p)
    p.mat[0] = 0
    p.rho[1] = 0.0
    with pytest.raises(ValueError, match="rho"):
        make_solver([AL6061_ELASTIC]).initialise(p)
    with pytest.raises(ValueError):
        SPHParameters(cfl=1.5)
    with pytest.raises(ValueError):
        SPHParameters(kernel="gaussian")
