"""The push-only rigid wall (solver.sph.wall): normal force only, never a pull, energy closed."""

import math

import numpy as np
import pytest

from solver.sph import Solver, SPHParameters
from solver.sph.elastic import AL6061_ELASTIC, pack_elastic, update_points
from solver.sph.lattice import box
from solver.sph.wall import wall_energy, wall_parameters, wall_rate

DX = 1e-3
PRM = wall_parameters(SPHParameters(), axis=2, position=0.0, side=1)  # kappa 0.5, zeta 0.1


def one(z, v, m=7.85e-3, c=5000.0):
    """Arrays of one particle at height z (m) with velocity v (m/s), h = 1.3 dx."""
    x = np.array([[0.3e-3, -0.2e-3, z]])
    return x, np.array([v], dtype=float), np.array([m]), np.array([1.3 * DX]), np.array([c])


def test_a_particle_resting_on_the_wall_feels_nothing():
    # the reach is half the contact distance, 0.5 dx: a centre there touches, no overlap
    for z in (0.5e-3, 0.51e-3, 3e-3):
        x, v, m, h, c = one(z, [0.0, 0.0, 0.0])
        a, q = wall_rate(x, v, m, h, c, 1, PRM)
        assert np.all(a == 0.0) and q[0] == 0.0
        assert wall_energy(x, m, h, c, 1, PRM) == 0.0
    # even approaching fast, a particle beyond the reach feels nothing
    a, _ = wall_rate(*one(0.5e-3 + 1e-9, [0.0, 0.0, -500.0]), 1, PRM)
    assert np.all(a == 0.0)


def test_an_approaching_particle_is_pushed_along_the_normal_only():
    # hand: r_c = dx = 1 mm, overlap d = 0.5 - 0.4 = 0.1 mm, m = 7.85 g, c = 5000 m/s
    # k = kappa m (c / r_c)^2 = 0.5 * 7.85e-3 * (5e6)^2 = 9.8125e10 N/m; spring k d = 9.8125e6 N
    # damping (ramp min(1, d / (0.05 * 0.5 mm)) = 1): 2 zeta sqrt(k m) |v_n|
    #   = 2 * 0.1 * sqrt(9.8125e10 * 7.85e-3) * 10 = 5.5508e4 N
    m, d, vn = 7.85e-3, 0.1e-3, 10.0
    k = 0.5 * m * (5000.0 / 1e-3) ** 2
    assert k == pytest.approx(9.8125e10)
    f_damp = 2 * 0.1 * math.sqrt(k * m) * vn
    assert f_damp == pytest.approx(5.5508e4, rel=1e-4)
    # a tangential velocity changes nothing: frictionless
    for tangential in ([0.0, 0.0], [30.0, -70.0]):
        a, q = wall_rate(*one(0.4e-3, [*tangential, -vn]), 1, PRM)
        assert a[0, 0] == 0.0 and a[0, 1] == 0.0
        assert a[0, 2] == pytest.approx((k * d + f_damp) / m, rel=1e-12)
        assert q[0] == pytest.approx(f_damp * vn / m, rel=1e-12)  # the damping heats it
    x, _v, mm, h, c = one(0.4e-3, [0, 0, 0])
    assert wall_energy(x, mm, h, c, 1, PRM) == pytest.approx(0.5 * k * d * d, rel=1e-12)


def test_the_wall_never_pulls():
    rng = np.random.default_rng(7)
    n = 400
    x = np.column_stack([rng.uniform(-1e-3, 1e-3, n), rng.uniform(-1e-3, 1e-3, n),
                         rng.uniform(-0.2e-3, 1e-3, n)])
    v = rng.normal(0.0, 100.0, (n, 3))
    m, h, c = np.full(n, 7.85e-3), np.full(n, 1.3e-3), rng.uniform(3000, 6000, n)
    a, q = wall_rate(x, v, m, h, c, n, PRM)
    assert np.all(a[:, 2] >= 0.0) and np.all(a[:, :2] == 0.0) and np.all(q >= 0.0)
    inside = x[:, 2] < 0.5e-3
    assert np.all(a[~inside] == 0.0) and np.all(a[inside, 2] > 0.0)
    # leaving with an overlap: the spring alone, k d, still pushing, no damping pull
    a, q = wall_rate(*one(0.45e-3, [0.0, 0.0, +40.0]), 1, PRM)
    k = 0.5 * 7.85e-3 * (5000.0 / 1e-3) ** 2
    assert a[0, 2] == pytest.approx(k * 0.05e-3 / 7.85e-3, rel=1e-12) and q[0] == 0.0


def test_a_wall_on_the_other_side_pushes_the_other_way():
    prm = wall_parameters(SPHParameters(), axis=0, position=2e-3, side=-1)  # model at x <= 2 mm
    x = np.array([[1.6e-3, 0.0, 0.0]])  # 0.4 mm from the wall: overlap 0.1 mm
    a, _ = wall_rate(x, np.zeros((1, 3)), np.array([7.85e-3]), np.array([1.3e-3]),
                     np.array([5000.0]), 1, prm)
    assert a[0, 0] < 0.0 and a[0, 1] == a[0, 2] == 0.0


def test_a_block_bounces_off_the_wall_frictionless_with_its_energy_kept():
    """An elastic block dropped at 20 m/s (sliding at 5 m/s) leaves the wall: its x momentum
    untouched (no friction), its z momentum reversed, total energy (kinetic + internal +
    wall spring) kept; once off the wall nothing pulls it back. The artificial viscosity is off,
    so that the energy check is on the wall's bookkeeping (with it, its heating dominates the
    error at this coarse step: 0.9 %, 0.15 % at cfl 0.1; without, 0.4 %)."""
    dx = 0.5e-3
    block = box((0, 0, 0.0), (2e-3, 2e-3, 2e-3), dx, 2703.0, velocity=(5.0, 0.0, -20.0))
    assert block.x[:, 2].min() == pytest.approx(0.5 * dx)  # touching the wall, no overlap
    params = SPHParameters(alpha=0.0, beta=0.0)
    solver = Solver(params, pack_elastic([AL6061_ELASTIC]), update_points,
                    wall=wall_parameters(params))
    p0x = float((block.m * block.v[:, 0]).sum())
    p0z = float((block.m * block.v[:, 2]).sum())
    solver.initialise(block)
    e0 = solver.energy_budget(block)["total"]
    errors, t = [], 0.0
    while t < 3e-6:
        dt = solver.stable_dt(block)
        solver.step(block, dt)
        t += dt
        errors.append(abs(solver.energy_budget(block)["total"] - e0) / e0)
    px = float((block.m * block.v[:, 0]).sum())
    pz = float((block.m * block.v[:, 2]).sum())
    assert px == pytest.approx(p0x, rel=1e-12)
    assert pz > 0.5 * abs(p0z)  # it rebounds (an elastic block: most of its speed back)
    assert block.x[:, 2].min() > 0.5 * dx  # off the wall, nothing holds it back
    assert max(errors) < 0.01
