"""Failure that opens cracks: failed material passes no pull, still passes push, and spalls where
1D wave theory says; erosion keeps mass and momentum.

The columns are 4 x 4 particles wide with symmetry planes on the four sides (uniaxial strain,
as in test_waves.py), of the library's Al 6061-T651 (Johnson-Cook, Mie-Grueneisen); a failed
particle (damage = 1) carries no deviatoric stress and no tension (solver.materials.update).
"""

import dataclasses

import numpy as np
import pytest

from solver.materials import get_material, pack_materials, update_points
from solver.sph import MirrorGhosts, Solver, SPHParameters, SymmetryPlane
from solver.sph import equations as eq
from solver.sph.lattice import box
from solver.sph.neighbours import build_neighbours
from solver.sph.pairs import OPEN, NeighbourList, pair_arrays
from solver.sph.particles import Particles

from .helpers import momentum, run_until

DX = 1.0e-3
WIDTH = 4 * DX
AL = get_material("Al6061-T651")
C_L = AL.longitudinal_wave_speed  # sqrt((rho0 c0^2 + 4/3 G) / rho0) = 6343 m/s


def _column_planes():
    return MirrorGhosts([SymmetryPlane(0, 0.0, +1), SymmetryPlane(0, WIDTH, -1),
                         SymmetryPlane(1, 0.0, +1), SymmetryPlane(1, WIDTH, -1)])


LAYERS, BAND, SPEED, T_END = 81, 15, 2.0, 8.0e-6


def _bar(n_failed, pull=True, **sph):
    """A column of 81 layers whose end bands (15 layers each) move apart (or together) at 2 m/s,
    with ``n_failed`` layers at the middle set failed. Returns the impulse the upper part (above
    the failed layers) received through the middle by T_END, and the worst energy drift."""
    p = box((0, 0, 0), (WIDTH, WIDTH, LAYERS * DX), DX, AL.density)
    layer = np.rint(p.x[:, 2] / DX - 0.5).astype(int)
    mid = LAYERS // 2
    p.damage[(layer >= mid) & (layer < mid + n_failed)] = 1.0
    sign = 1.0 if pull else -1.0
    p.v[layer >= LAYERS - BAND, 2] = sign * SPEED
    p.v[layer < BAND, 2] = -sign * SPEED
    upper = layer >= mid + max(n_failed, 1)
    solver = Solver(SPHParameters(**sph), pack_materials([AL]), update_points, _column_planes())
    p0 = float(np.sum(p.m[upper] * p.v[upper, 2]))
    e0 = solver.energy_budget(p)["total"]
    drift = [0.0]
    run_until(solver, p, T_END, lambda t: drift.append(solver.energy_budget(p)["total"] / e0 - 1))
    return float(np.sum(p.m[upper] * p.v[upper, 2])) - p0, max(drift, key=abs)


def test_a_failed_plane_passes_no_pull():
    # Closed form of the intact column: each band's edge sends a tension wave of particle speed
    # v/2 (stress rho c_L v/2) inward; the two meet at the middle after t1 = 25.5 dx / c_L =
    # 4.02 us, and from then on the middle carries rho c_L v (the reflections from the free
    # ends arrive after (15 + 15 + 25.5) dx / c_L = 8.7 us, after T_END). Impulse through the
    # middle: rho c_L v A (T_END - t1) = 2703 * 6343 * 2 * 16e-6 * 3.98e-6 = 2.18e-3 N s.
    t1 = (LAYERS / 2 - BAND) * DX / C_L
    closed = AL.density * C_L * SPEED * WIDTH**2 * (T_END - t1)
    intact, drift_intact = _bar(0)
    print(f"intact column: impulse {-intact:.4e} N s, closed form {closed:.4e} N s")
    assert abs(-intact / closed - 1.0) < 0.15  # the SPH front is smeared over a few spacings
    for n in (1, 2):
        cracked, drift = _bar(n)
        print(f"{n} failed plane(s): {cracked / intact:+.2%} of the intact impulse, "
              f"energy drift {drift:+.2e} (intact {drift_intact:+.2e})")
        assert abs(cracked / intact) < 0.01
        assert abs(drift) < 0.005
    # without the crack rule (the earlier behaviour) the same failed plane held the column
    held, _ = _bar(1, crack_opening=False)
    print(f"1 failed plane without the crack rule: {held / intact:+.2%}")
    assert held / intact > 0.5


def test_a_failed_plane_still_passes_push():
    # the same column pushed together: the failed (crushed) plane carries the compression
    intact, _ = _bar(0, pull=False)
    crushed, _ = _bar(1, pull=False)
    print(f"pushed: failed plane passes {crushed / intact:.2%} of the intact impulse")
    assert crushed / intact > 0.95


def test_crack_decisions_conserve_momentum_exactly():
    # a disordered cloud with random damage, pressures and velocities: every pair decision reads
    # both ends, so the pair forces stay equal and opposite and sum m a vanishes to round-off
    rng = np.random.default_rng(7)
    p = box((0, 0, 0), (6e-3, 6e-3, 6e-3), DX, AL.density)
    p.x += rng.normal(scale=0.1 * DX, size=p.x.shape)
    p.v = rng.normal(scale=20.0, size=p.v.shape)
    p.damage = np.where(rng.random(len(p)) < 0.3, 1.0, 0.0)
    p.pressure = rng.normal(scale=1e8, size=len(p))
    p.pressure[p.damage >= 1] = np.abs(p.pressure[p.damage >= 1]) * (rng.random(
        int((p.damage >= 1).sum())) < 0.5)
    p.S = rng.normal(scale=5e7, size=p.S.shape)
    p.crack = rng.normal(size=p.crack.shape)
    p.crack /= np.linalg.norm(p.crack, axis=1)[:, None]
    p.sound_speed = np.full(len(p), C_L)
    pairs = NeighbourList(len(p), *build_neighbours(p.x, p.h))
    f = pair_arrays(p)
    assert np.any(f.state & OPEN)
    sigma = eq.total_stress(p.pressure, p.S)
    R = eq.artificial_stress(sigma, p.rho, 0.3)
    prm = eq.momentum_parameters(SPHParameters())
    q = rng.uniform(0.0, 1e3, size=len(p))       # a bulk viscosity q / rho^2
    rate = rng.normal(scale=1e4, size=(len(p), 6))  # and strain rates for its pair term
    a, _d, _av = eq.momentum_rate(pairs, f, sigma, R, q, rate, prm, 0, 3)
    a_all, _d, _av = eq.momentum_rate(pairs, pair_arrays(p, cracks=False), sigma, R, q, rate,
                                      prm, 0, 3)
    scale = float(np.sum(p.m[:, None] * np.abs(a_all)))
    assert np.all(np.abs((p.m[:, None] * a).sum(axis=0)) < 1e-12 * scale)
    assert not np.allclose(a, a_all)  # the rule did cut pairs


def test_spall_at_the_plane_where_the_releases_meet():
    # Symmetric plate impact in uniaxial strain: a flyer of thickness t at V onto a target of 2t,
    # same material. Linear 1D wave theory (elastic: V = 40 m/s gives rho c_L V / 2 = 343 MPa,
    # below the Hugoniot elastic limit Y (1 - nu)/(1 - 2 nu) = 516 MPa): the shocks reach the
    # flyer's back face at t/c and the target's at 2t/c; the releases from these free faces
    # travel at c, the flyer's at X = c tau - 2t, the target's at X = 4t - c tau (X from the
    # impact face into the target). They meet at tau = 3t/c, X = t: there the target is first
    # pulled, by rho c_L V / 2 in z (hydrostatic tension (1 + 2 nu/(1 - nu))/3 of it = 227 MPa),
    # beyond the tension cut of 150 MPa given to the material here. So the first failure is at
    # the target's mid-plane, at tau = 3t/c; the crack then relieves the tension, so failure
    # stays within 2 spacings of that plane. The flyer is bonded to the target at impact (one
    # body, a velocity jump at the interface: the push-only contact would add the rise time of
    # its spring), and the interface is not pulled before 4t/c. In the column the SPH release
    # fronts rise over about 12 spacings (a layer's pressure goes from -220 to +100 MPa in 2 us),
    # so the first failure may come up to half of that, 6 dx / c, from 3t/c.
    t = 12 * DX
    mat = dataclasses.replace(AL, name="Al6061-T651, 150 MPa tension cut", spall_pressure=150e6)
    c = mat.longitudinal_wave_speed
    target = box((0, 0, -2 * t), (WIDTH, WIDTH, 0), DX, mat.density)
    flyer = box((0, 0, 0), (WIDTH, WIDTH, t), DX, mat.density, velocity=(0, 0, -40.0))
    p = Particles.concat([target, flyer])
    z0 = p.x[:, 2].copy()
    solver = Solver(SPHParameters(), pack_materials([mat]), update_points, _column_planes())
    first = []

    def watch(time):
        failed = p.damage >= 1.0
        if failed.any() and not first:
            first.append(time)

    run_until(solver, p, 4.5 * t / c, watch)
    failed = p.damage >= 1.0
    print(f"spall: first failure at {first[0] * 1e6:.2f} us (3t/c = {3 * t / c * 1e6:.2f} us); "
          f"failed layers at z = {np.unique(np.round(z0[failed] * 1e3, 1))} mm (plane -12 mm)")
    assert np.all(z0[failed] < 0.0)  # in the target
    assert np.all(np.abs(z0[failed] + t) <= 2 * DX)
    assert abs(first[0] - 3 * t / c) < 6 * DX / c


def test_erosion_frees_a_particle_with_its_mass_and_momentum():
    # a block pressed hard enough to yield, of a material with a low erosion strain: eroded
    # particles drop out of every pair (their velocity stays what it was when they eroded), and
    # mass and momentum stay exactly accounted for
    mat = dataclasses.replace(AL, name="Al6061-T651, erosion at 2 %", erosion_strain=0.02)
    low = box((0, 0, -4e-3), (6e-3, 6e-3, 0), DX, mat.density, body=0)
    top = box((1e-3, 1e-3, 0), (5e-3, 5e-3, 4e-3), DX, mat.density, body=1,
              velocity=(0, 0, -400.0))
    p = Particles.concat([low, top])
    solver = Solver(SPHParameters(), pack_materials([mat]), update_points)
    p0, m0 = momentum(p), p.m.sum()
    eroded_at = {}

    def watch(time):
        for i in np.nonzero(p.eroded)[0]:
            eroded_at.setdefault(int(i), p.v[i].copy())

    run_until(solver, p, 3e-6, watch)
    assert p.eroded.any()
    assert np.all(p.eps_p[p.eroded] >= 0.02)
    scale = float(np.sum(p.m * np.sqrt((p.v**2).sum(1))))
    assert np.all(np.abs(momentum(p) - p0) < 1e-12 * scale) and p.m.sum() == m0
    # eroded particles fly on at the velocity they had one step after eroding (the kick after
    # the material update still carries the last force): no later force acted on them
    late = [i for i in eroded_at if p.eroded[i]]
    v_now = p.v[late]
    v_then = np.array([eroded_at[i] for i in late])
    assert np.allclose(v_now, v_then, rtol=0, atol=1e-9 * 400.0)


@pytest.mark.parametrize("name", ["damage", "crack", "normal", "flatness"])
def test_mirror_ghosts_carry_the_crack_fields(name):
    # scalars are copied, vectors mirrored like the velocity
    p = box((0, 0, 0), (3e-3, 3e-3, 3e-3), DX, AL.density)
    rng = np.random.default_rng(1)
    p.damage = rng.random(len(p))
    p.flatness = rng.random(len(p))
    p.crack = rng.normal(size=(len(p), 3))
    p.normal = rng.normal(size=(len(p), 3))
    ghosts = MirrorGhosts([SymmetryPlane(0, 0.0, +1)])
    ghosts.select(p, 2.6 * 1.3 * DX)
    g = ghosts.fill(p)
    src = getattr(p, name)[ghosts.src]
    if src.ndim == 1:
        np.testing.assert_array_equal(g[name], src)
    else:
        np.testing.assert_array_equal(g[name], src * np.array([-1.0, 1.0, 1.0]))
