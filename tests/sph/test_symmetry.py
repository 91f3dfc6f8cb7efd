"""Symmetry planes: a quarter model with mirror ghosts reproduces the full model."""

import numpy as np
import pytest

from solver.sph import MirrorGhosts, SymmetryPlane, quarter_planes
from solver.sph.elastic import AL6061_ELASTIC, ElasticMaterial
from solver.sph.lattice import box
from solver.sph.particles import Particles

from .helpers import make_solver, run_until

DX = 1.0e-3
STEEL = ElasticMaterial(7850.0, 4578.0, 1.33, 1.67, 80.0e9)


def _impact(quarter):
    lo = 0.0 if quarter else -6e-3
    plate = box((lo, lo, -3e-3), (6e-3, 6e-3, 0), DX, 2703.0, body=0, mat=0)
    plate.fixed = np.max(np.abs(plate.x[:, :2]), axis=1) > 5e-3  # clamped outer ring
    plo = 0.0 if quarter else -2e-3
    proj = box((plo, plo, 1e-3), (2e-3, 2e-3, 5e-3), DX, 7850.0, body=1, mat=1,
               velocity=(0, 0, -300.0))
    p = Particles.concat([plate, proj])
    solver = make_solver([AL6061_ELASTIC, STEEL],
                         ghosts=MirrorGhosts(quarter_planes()) if quarter else None)
    run_until(solver, p, 8e-6)
    proj = p.body == 1
    return p, (p.m[proj] * p.v[proj, 2]).sum() / p.m[proj].sum()


def test_quarter_model_matches_full_model():
    full, v_full = _impact(quarter=False)
    quarter, v_quarter = _impact(quarter=True)
    assert v_full > -300.0 + 30.0  # the impact happened
    print(f"projectile v_z: full {v_full:.3f} m/s, quarter {v_quarter:.3f} m/s")
    assert abs(v_quarter / v_full - 1.0) < 0.02
    # the full model's own x>0, y>0 quarter carries the same peak pressure
    q = (full.x[:, 0] > 0) & (full.x[:, 1] > 0)
    assert abs(quarter.pressure.max() / full.pressure[q].max() - 1.0) < 0.05


def test_mirror_ghosts_reflect_velocity_and_shear_and_reject_wrong_side():
    p = box((0, 0, 0), (3e-3, 3e-3, 1e-3), DX, 2703.0)
    p.v[:] = (1.0, 2.0, 3.0)
    p.S[:] = (1.0, 2.0, -3.0, 4.0, 5.0, 6.0)
    g = MirrorGhosts([SymmetryPlane(0, 0.0, +1), SymmetryPlane(1, 0.0, +1)])
    g.select(p, 1.2e-3)
    f = g.fill(p)
    corner = (f["x"][:, 0] < 0) & (f["x"][:, 1] < 0)
    xonly = (f["x"][:, 0] < 0) & (f["x"][:, 1] > 0)
    assert corner.any() and xonly.any()
    assert np.allclose(f["v"][xonly], (-1.0, 2.0, 3.0))
    assert np.allclose(f["S"][xonly], (1.0, 2.0, -3.0, -4.0, 5.0, -6.0))   # xy, zx flip
    assert np.allclose(f["v"][corner], (-1.0, -2.0, 3.0))
    assert np.allclose(f["S"][corner], (1.0, 2.0, -3.0, 4.0, -5.0, -6.0))  # xy twice
    p.strain_rate[:] = (1.0, 2.0, -3.0, 4.0, 5.0, 6.0)   # a symmetric tensor like S
    f = g.fill(p)
    assert np.allclose(f["strain_rate"][xonly], (1.0, 2.0, -3.0, -4.0, 5.0, -6.0))
    assert np.allclose(f["strain_rate"][corner], (1.0, 2.0, -3.0, 4.0, -5.0, -6.0))
    with pytest.raises(ValueError):
        p.x[0, 0] = -1e-4
        g.check_side(p.x)
