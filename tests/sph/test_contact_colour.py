"""The colour contact law (``contact_normal = "colour"``, :mod:`solver.sph.contact`).

Its energy is a function of the positions alone, its force that energy's exact gradient, its
damping a Rayleigh dissipation; a lattice face at the contact distance carries nothing.
"""

import numpy as np
import pytest

from solver.sph import SPHParameters
from solver.sph.contact import colour_load, colour_rate, contact_parameters, lattice_colour
from solver.sph.equations import contact_slots
from solver.sph.lattice import box
from solver.sph.neighbours import build_neighbours
from solver.sph.pairs import NeighbourList, pair_arrays
from solver.sph.particles import Particles

DX = 1.0e-3
C0 = 5000.0  # reference sound speed of every particle here [m/s]


def _blocks(gap, v_top=0.0, noise=0.0, seed=3):
    """A 4 x 4 x 3 mm block (body 0) under another (body 1) whose lowest layer is ``gap`` above."""
    low = box((0, 0, -3e-3), (4e-3, 4e-3, 0), DX, 2703.0, body=0)
    # box puts particles at cell centres: the top's lowest layer at 0.5 dx + z_lo
    top = box((0, 0, gap - DX), (4e-3, 4e-3, gap + 2e-3), DX, 2703.0, body=1,
              velocity=(0, 0, v_top))
    p = Particles.concat([low, top])
    if noise:
        rng = np.random.default_rng(seed)
        p.x += rng.normal(scale=noise * DX, size=p.x.shape)
        p.v += rng.normal(scale=5.0, size=p.v.shape)
    return p


def _contact(p, **sph):
    """(load, heat, energy, accel) of the colour law for the particles ``p`` (no ghosts)."""
    prm = contact_parameters(SPHParameters(contact_normal="colour", **sph))
    pairs = NeighbourList(len(p), *build_neighbours(p.x, p.h, len(p), 0.5 * DX))
    slot = contact_slots(pairs, p.body)
    rows = np.flatnonzero(slot >= 0)
    f = pair_arrays(p)
    mat = np.zeros(len(p), np.int32)  # one material, of reference sound speed C0
    load, heat, energy = colour_load(pairs, f, prm, rows, slot, mat, np.array([C0]), 3)
    accel = colour_rate(pairs, f, prm, rows, slot, load, 3)
    return load, heat, energy, accel


def test_lattice_colour_is_the_hand_sum():
    # phi = sum_j dx^3 W(|x - x_j|, 1.3 dx) over the half-space lattice z_j = 0, -dx, ...,
    # the cubic spline written out, and its slope from the spline's derivative (not the
    # function's finite difference), at the contact distance r_c = dx, averaged over a 4 x 4
    # grid of positions along the face
    h = 1.3
    n = np.arange(-5, 6)
    lat = np.stack(np.meshgrid(n, n, -np.arange(4), indexing="ij"), -1).reshape(-1, 3)
    phi = slope = 0.0
    for a in range(4):
        for b in range(4):
            d = (a / 4, b / 4, 1.0) - lat
            r = np.linalg.norm(d, axis=1)
            q = r / h
            w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3,
                         np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
            dw = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
            phi += (w / (np.pi * h**3)).sum() / 16
            slope += (dw / (np.pi * h**4) * d[:, 2] / r).sum() / 16  # d phi / dz
    got_phi, got_slope = lattice_colour(0, 1.3, 1.0)
    print(f"phi_c {got_phi:.6f}, g_c {got_slope:.6f}")
    assert got_phi == pytest.approx(phi, rel=1e-12)
    assert got_slope == pytest.approx(-slope, rel=1e-6)
    # one spacing out, a point sees less than a quarter of a body's colour: the face layer's
    # own colour (at z = 0) is about 0.77
    assert 0.22 < got_phi < 0.24


def test_faces_at_the_contact_distance_carry_nothing_until_they_overlap():
    load, _heat, energy, accel = _contact(_blocks(DX))
    assert np.all(load == 0.0) and np.all(energy == 0.0) and np.all(accel == 0.0)
    p = _blocks(0.9 * DX)
    load, _heat, energy, accel = _contact(p)
    top = p.body == 1
    assert energy.sum() > 0.0
    assert accel[top, 2].sum() > 0.0 and accel[~top, 2].sum() < 0.0


def test_colour_force_is_the_exact_gradient_of_its_energy():
    # disordered, overlapping blocks, no damping: F_i = -dU/dx_i by central differences, and
    # the forces sum to zero (momentum)
    p = _blocks(0.7 * DX, noise=0.05)
    _load, _heat, energy, accel = _contact(p, contact_damping=0.0)
    force = p.m[:, None] * accel
    assert np.abs(force.sum(axis=0)).max() < 1e-12 * np.abs(force).max() * len(p)
    step = 1e-7 * DX
    loaded = np.flatnonzero(np.abs(force).sum(axis=1) > 0.1 * np.abs(force).max())
    assert len(loaded) > 10
    for i in loaded[::3]:
        for a in range(3):
            p.x[i, a] += step
            up = _contact(p, contact_damping=0.0)[2].sum()
            p.x[i, a] -= 2 * step
            down = _contact(p, contact_damping=0.0)[2].sum()
            p.x[i, a] += step
            assert force[i, a] == pytest.approx(-(up - down) / (2 * step),
                                                abs=1e-6 * np.abs(force).max())


@pytest.mark.parametrize("v_top", [-30.0, 30.0])
def test_colour_contact_is_repulsive_and_its_damping_is_the_heat(v_top):
    p = _blocks(0.8 * DX, v_top=v_top, noise=0.05)
    load, heat, _energy, accel = _contact(p)
    top = p.body == 1
    assert np.all(load >= 0.0) and np.all(heat >= 0.0)
    # every pair pushes its ends apart, so the top block is pushed up, the lower one down
    assert np.all(accel[top, 2] >= -1e-9 * np.abs(accel).max())
    assert np.all(accel[~top, 2] <= 1e-9 * np.abs(accel).max())
    # Rayleigh: the damping forces take from the kinetic energy exactly the heat they book
    spring = _contact(p, contact_damping=0.0)[3]
    power = float((p.m[:, None] * (accel - spring) * p.v).sum())
    booked = float((p.m * heat).sum())
    print(f"v_top {v_top}: damping power {power:.4e} W, heat {booked:.4e} W")
    if v_top < 0:  # approaching: damped
        assert booked > 0.0
    assert power == pytest.approx(-booked, rel=1e-10, abs=1e-12 * abs(booked) + 1e-30)


@pytest.mark.parametrize("offset", [0.0, 0.5e-3])
def test_oblique_impact_is_frictionless_and_conserves_energy(offset):
    # the block of test_contact.py at (100, 0, -100) m/s: no tangential impulse beyond the
    # issue's 2 %, and (the energy a function of the positions) a drift of the total energy far
    # below the surface law's 0.9 %
    from .test_contact import _oblique

    j, drift = _oblique(offset=offset, contact_normal="colour")
    print(f"offset {offset * 1e3} mm: tangential/normal impulse {abs(j[0] / j[2]):.4f}, "
          f"energy drift {drift:+.2e}")
    assert j[2] > 0.1  # bounced (momentum 0.104 kg m/s along z)
    assert abs(j[0] / j[2]) < 0.02 and abs(j[1] / j[2]) < 1e-9
    assert abs(drift) < 1e-3


def test_head_on_impact_of_equal_bars_exchanges_their_velocities():
    # the uniaxial-strain column of test_contact.py (symmetry planes on its sides): two equal
    # elastic bars, 8 mm each, meet head on at 50 m/s; the closed form (a contact lasting the
    # wave's round trip 2 L / c_L = 2.5 us) leaves the striker at rest and the other bar at
    # 50 m/s, so after 5 us the striker keeps none of its momentum. Within 5 % of it (the pair
    # springs of the line of centres, exact for aligned faces, keep 5.4 %); momentum of the
    # whole to round-off
    from solver.sph import MirrorGhosts, SymmetryPlane
    from solver.sph.elastic import AL6061_ELASTIC

    from .helpers import make_solver, run_until

    a = box((0, 0, 0.02 * DX), (4e-3, 4e-3, 8e-3), DX, 2703.0, body=1, velocity=(0, 0, -50.0))
    b = box((0, 0, -8e-3), (4e-3, 4e-3, 0), DX, 2703.0, body=0)
    p = Particles.concat([a, b])
    planes = MirrorGhosts([SymmetryPlane(0, 0.0, +1), SymmetryPlane(0, 4e-3, -1),
                           SymmetryPlane(1, 0.0, +1), SymmetryPlane(1, 4e-3, -1)])
    solver = make_solver([AL6061_ELASTIC], SPHParameters(contact_normal="colour"), planes)
    e0 = solver.energy_budget(p)["total"]
    p0 = float(np.sum(p.m * p.v[:, 2]))
    up = p.body == 1
    striker0 = float(np.sum(p.m[up] * p.v[up, 2]))
    run_until(solver, p, 5e-6)
    kept = float(np.sum(p.m[up] * p.v[up, 2])) / striker0
    energy = solver.energy_budget(p)["total"] / e0
    print(f"head on: striker momentum kept {kept:.4f}, energy / initial {energy:.5f}")
    assert abs(float(np.sum(p.m * p.v[:, 2])) - p0) < 1e-12 * abs(p0)
    assert abs(kept) < 0.05
    assert abs(energy - 1.0) < 0.002
