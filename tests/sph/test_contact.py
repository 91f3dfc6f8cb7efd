"""Contact between bodies never pulls them together; bonded materials (one body) do hold."""

import numpy as np
import pytest

from solver.sph import SPHParameters
from solver.sph.contact import contact_energy, contact_parameters, contact_rate
from solver.sph.elastic import AL6061_ELASTIC, ElasticMaterial
from solver.sph.lattice import box
from solver.sph.neighbours import build_neighbours
from solver.sph.pairs import NeighbourList, pair_arrays
from solver.sph.particles import Particles

from .helpers import make_solver, run_until

DX = 1.0e-3
SIC = ElasticMaterial(3215.0, 8000.0, 1.0, 1.0, 193.0e9, "SiC-like elastic test material")


def _pair_of_blocks(gap, v_top, same_body):
    low = box((0, 0, -4e-3), (4e-3, 4e-3, 0), DX, 2703.0, body=0, mat=0)
    top = box((0, 0, gap), (4e-3, 4e-3, gap + 4e-3), DX, 3215.0, body=0 if same_body else 1,
              mat=1, velocity=(0, 0, v_top))
    return Particles.concat([low, top])


def test_contact_force_is_repulsive_for_every_pair_approaching_or_separating():
    prm = SPHParameters(contact_normal="surface")
    rng = np.random.default_rng(3)
    for v_top in (-30.0, +30.0):  # approaching, then separating, with overlap
        p = _pair_of_blocks(-0.2e-3, v_top, same_body=False)
        p.x += rng.normal(scale=0.05e-3, size=p.x.shape)
        p.v += rng.normal(scale=5.0, size=p.v.shape)
        p.sound_speed = np.full(len(p), 6000.0)
        pairs = NeighbourList(len(p), *build_neighbours(p.x, p.h))
        acc, heat, spring = contact_rate(pairs, pair_arrays(p), contact_parameters(prm), 3)
        top = p.body == 1
        assert np.any(acc[top, 2] > 0)
        # the top body is pushed up and the bottom body down, never the reverse
        assert np.all(acc[top, 2] >= -1e-9 * abs(acc).max())
        assert np.all(acc[~top, 2] <= 1e-9 * abs(acc).max())
        assert np.all(heat >= 0.0)
        # the force loop's spring energy is the energy loop's, to round-off
        alone = contact_energy(pairs, pair_arrays(p), contact_parameters(prm))
        assert alone > 0.0 and spring.sum() == pytest.approx(alone, rel=1e-13)


def test_separating_bodies_are_not_held_and_bonded_materials_are():
    # Blocks touching at the lattice distance and pulled apart at 2 x 10 m/s.
    # In contact (two bodies): nothing resists, the top keeps its speed and the gap opens.
    # Bonded (one body, SiC-like on Al): the interface carries tension and slows the top.
    out = {}
    for same_body in (False, True):
        p = _pair_of_blocks(0.0, 10.0, same_body)
        p.v[p.x[:, 2] < 0, 2] = -10.0
        solver = make_solver([AL6061_ELASTIC, SIC])
        top = p.x[:, 2] > 0
        gap0 = p.x[top, 2].min() - p.x[~top, 2].max()
        run_until(solver, p, 2e-6)
        out[same_body] = (p.v[top, 2].mean(), p.x[top, 2].min() - p.x[~top, 2].max() - gap0)
    v_contact, opened_contact = out[False]
    v_bonded, opened_bonded = out[True]
    assert abs(v_contact - 10.0) < 1e-9       # contact: not a trace of pull
    assert opened_contact > 0.9 * 20.0 * 2e-6  # the gap opened at the separation speed
    assert v_bonded < 5.0                      # bonded: tension stopped most of the separation
    assert opened_bonded < 0.5 * opened_contact


def test_contact_resists_interpenetration():
    # a steel-like block at 300 m/s onto a plate; particle order along z is never inverted
    low = box((0, 0, -3e-3), (6e-3, 6e-3, 0), DX, 2703.0, body=0)
    top = box((1e-3, 1e-3, 1e-3), (5e-3, 5e-3, 5e-3), DX, 2703.0, body=1,
              velocity=(0, 0, -300.0))
    p = Particles.concat([low, top])
    solver = make_solver([AL6061_ELASTIC])
    closest = []
    run_until(solver, p, 8e-6, lambda t: closest.append(
        p.x[p.body == 1, 2].min() - p.x[p.body == 0, 2].max()))
    assert min(closest) > 0.5 * DX  # the penalty stops the bodies well before they overlap
    assert p.v[p.body == 1, 2].mean() > -300.0 + 100.0  # and the projectile was slowed


# --- frictionless contact along the surface normals (solver.sph.contact, "surface") ------------
def test_contact_weights_normals_and_flatness_on_a_lattice():
    # The tangential weight is dx^2 W_2D(|t|, dx) (cubic spline, sigma_2D = 10/(7 pi)); summed
    # over a square lattice of spacing dx it is 1 wherever the particle sits: the sum below over
    # shifts of a quarter cell, written out with the spline's pieces, varies by 0.63 %.
    from solver.sph.contact import tangential_weight

    sums = []
    for sx in (0.0, 0.25, 0.5):
        for sy in (0.0, 0.25, 0.5):
            total = 0.0
            for a in range(-3, 4):
                for b in range(-3, 4):
                    q = float(np.hypot(a - sx, b - sy))
                    piece = (1 - 1.5 * q**2 + 0.75 * q**3 if q < 1 else
                             0.25 * (2 - q) ** 3 if q < 2 else 0.0)
                    total += 10.0 / (7.0 * np.pi) * piece
                    assert tangential_weight(q)[0] == pytest.approx(10 / (7 * np.pi) * piece)
            sums.append(total)
    assert max(sums) - min(sums) < 0.007 * np.mean(sums) and abs(np.mean(sums) - 1) < 0.002
    # The normal -G/|G|, G = sum_j V_j grad W_ij, and the flatness (kernel-weighted mean cosine
    # between a particle's normal and its neighbours') of a lattice block, against the same sums
    # done here by brute force over all particle pairs (the solver sums them for particles near
    # another body; here for all, in two passes: the flatness reads the normals of the last).
    from solver.sph import equations as eq

    p = box((0, 0, 0), (12e-3, 12e-3, 8e-3), DX, 2703.0)
    pairs = NeighbourList(len(p), *build_neighbours(p.x, p.h))
    every = np.arange(len(p), dtype=np.int32)
    for _ in range(2):
        _L, kg, c = eq.kinematics(pairs, pair_arrays(p), 0, 3, every)
        p.normal, p.flatness, p.crack = eq.unit_normals(kg, every, c, p.h)
    h = 1.3 * DX
    d = p.x[:, None, :] - p.x[None, :, :]
    q = np.linalg.norm(d, axis=2) / h
    shape = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0))
    dshape = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0))
    W = shape / (np.pi * h**3)
    np.fill_diagonal(q, 1.0)
    grad = (dshape / (np.pi * h**4) / (q * h))[:, :, None] * d  # grad_i W_ij
    np.fill_diagonal(W, 0.0)
    V = DX**3
    G = V * grad.sum(axis=1)
    gn = np.linalg.norm(G, axis=1)
    normal = np.where((gn * h >= 0.2)[:, None], -G / np.maximum(gn, 1e-300)[:, None], 0.0)
    has = (normal**2).sum(1)
    flat = np.where(has > 0, (W * (normal @ normal.T)).sum(1)
                    / np.maximum((W * has[None, :]).sum(1), 1e-300), 0.0)
    np.testing.assert_allclose(p.normal, normal, atol=1e-9)
    np.testing.assert_allclose(p.flatness, flat, atol=1e-9)

    def at(ix, iy, iz):
        return int(np.argmin(np.abs(p.x - (np.array([ix, iy, iz]) + 0.5) * DX).sum(1)))

    # inside a face, two from its edge, next to it, on it, at a corner (the contact trusts >= 0.9)
    values = [p.flatness[at(*k)] for k in ((6, 6, 7), (2, 6, 7), (1, 6, 7), (0, 6, 7), (0, 0, 7))]
    print("flatness: face, 2 from edge, next to edge, edge, corner", np.round(values, 3))
    assert values[0] == pytest.approx(1.0) and values[1] > 0.9
    assert max(values[2:]) < 0.9
    np.testing.assert_allclose(p.normal[at(6, 6, 7)], [0, 0, 1], atol=1e-12)
    assert np.all(p.normal[at(6, 6, 3)] == 0.0)  # no surface inside


#: the pair-spring laws' tests run with the plain kernel gradient, as they were measured: with
#: the default correction of the contact faces the surface law's energy drift in the oblique
#: impact is 1.3 % (its turning normals' unbooked work; 0.9 % plain); the default colour law's
#: (corrected) is in tests/sph/test_contact_colour.py
PLAIN = {"use_correction": False}


def _oblique(**sph):
    """An 8 x 8 x 6 mm block at (100, 0, -100) m/s onto a 16 x 16 x 6 mm block, elastic Al.

    Returns the upper block's momentum change (the contact impulse on it) after 6 us, when it has
    bounced off, and the worst energy drift over the run.
    """
    low = box((-8e-3, -8e-3, -6e-3), (8e-3, 8e-3, 0), DX, 2703.0, body=0)
    top = box((-4e-3, -4e-3, 0.02 * DX), (4e-3, 4e-3, 6e-3 + 0.02 * DX), DX, 2703.0, body=1,
              velocity=(100.0, 0.0, -100.0))
    top.x[:, 0] += sph.pop("offset", 0.0)
    p = Particles.concat([low, top])
    solver = make_solver([AL6061_ELASTIC], SPHParameters(**sph))
    upper = p.body == 1
    p0 = (p.m[upper, None] * p.v[upper]).sum(axis=0)
    e0 = solver.energy_budget(p)["total"]
    drift = [0.0]
    run_until(solver, p, 6e-6, lambda t: drift.append(solver.energy_budget(p)["total"] / e0 - 1))
    return (p.m[upper, None] * p.v[upper]).sum(axis=0) - p0, max(drift, key=abs)


@pytest.mark.parametrize("offset", [0.0, 0.5e-3])
def test_oblique_impact_is_frictionless_and_conserves_energy(offset):
    # frictionless: the tangential impulse on the sliding block is (nearly) zero; the
    # line-of-centres law of before acts as friction through the lattice's roughness
    j_new, drift_new = _oblique(offset=offset, contact_normal="surface", **PLAIN)
    j_old, drift_old = _oblique(offset=offset, contact_normal="centres", **PLAIN)
    print(f"offset {offset * 1e3} mm: tangential/normal impulse {abs(j_new[0] / j_new[2]):.4f} "
          f"(line of centres {abs(j_old[0] / j_old[2]):.3f}); energy drift {drift_new:+.2e} "
          f"({drift_old:+.2e})")
    assert j_new[2] > 0.1  # the block (momentum 0.104 kg m/s along z) bounced: normal impulse
    assert abs(j_new[0] / j_new[2]) < 0.02 and abs(j_new[1] / j_new[2]) < 1e-9
    assert abs(j_old[0] / j_old[2]) > 0.05
    assert abs(drift_new) < 0.01


def test_coulomb_friction_is_the_stated_coefficient():
    # sliding throughout (the friction takes at most mu * 2 * 100 m/s = 40 m/s of the 100 m/s
    # slip), so Coulomb's law gives tangential impulse = mu * normal impulse
    j, drift = _oblique(contact_friction=0.2, contact_normal="surface", **PLAIN)
    print(f"mu = 0.2: tangential/normal impulse {abs(j[0] / j[2]):.4f}, energy drift {drift:+.2e}")
    assert abs(abs(j[0] / j[2]) - 0.2) < 0.01 and j[0] < 0.0
    assert abs(drift) < 0.01  # the friction work is heat


def test_head_on_impact_unchanged_by_the_surface_normals():
    # Aligned faces meeting head on in uniaxial strain (a 4 x 4 column with symmetry planes on
    # its sides, as in test_waves.py, so that no Poisson expansion slides along the faces): every
    # pair's partners sit at the same gap and their weights add to 1, so the surface law pushes
    # as the line-of-centres law did. (Between free blocks the two differ by the friction that
    # the line of centres puts against the faces' lateral expansion: 4 % in the rebound.)
    from solver.sph import MirrorGhosts, SymmetryPlane

    out = {}
    for law in ("surface", "centres"):
        a = box((0, 0, 0.02 * DX), (4e-3, 4e-3, 8e-3), DX, 2703.0, body=1,
                velocity=(0, 0, -50.0))
        b = box((0, 0, -8e-3), (4e-3, 4e-3, 0), DX, 2703.0, body=0)
        p = Particles.concat([a, b])
        planes = MirrorGhosts([SymmetryPlane(0, 0.0, +1), SymmetryPlane(0, 4e-3, -1),
                               SymmetryPlane(1, 0.0, +1), SymmetryPlane(1, 4e-3, -1)])
        solver = make_solver([AL6061_ELASTIC], SPHParameters(contact_normal=law), planes)
        e0 = solver.energy_budget(p)["total"]
        p0 = float(np.sum(p.m * p.v[:, 2]))
        run_until(solver, p, 5e-6)
        up = p.body == 1
        assert abs(float(np.sum(p.m * p.v[:, 2])) - p0) < 1e-12 * abs(p0)
        out[law] = (float(np.sum(p.m[up] * p.v[up, 2])), solver.energy_budget(p)["total"] / e0)
    print(f"head on: upper block momentum, energy / initial {out}")
    assert out["surface"][0] == pytest.approx(out["centres"][0], rel=0.01)
    assert out["surface"][1] == pytest.approx(out["centres"][1], abs=0.002)


def test_surface_contact_is_never_attractive():
    # the same disordered, overlapping blocks as above, with the surface normals of a
    # kinematic stage: along each body's normal the push is outward, for every particle
    prm = SPHParameters(contact_normal="surface")
    rng = np.random.default_rng(3)
    for v_top in (-30.0, +30.0):
        p = _pair_of_blocks(-0.2e-3, v_top, same_body=False)
        p.x += rng.normal(scale=0.05e-3, size=p.x.shape)
        p.v += rng.normal(scale=5.0, size=p.v.shape)
        p.sound_speed = np.full(len(p), 6000.0)
        solver = make_solver([AL6061_ELASTIC, SIC], prm)
        solver.initialise(p)  # the neighbour list, the normals and their flatness
        acc, heat, _spring = contact_rate(solver.neighbours, pair_arrays(p),
                                          contact_parameters(prm), 3)
        top = p.body == 1
        assert np.any(acc[top, 2] > 0)
        assert np.all(acc[top, 2] >= -1e-9 * abs(acc).max())
        assert np.all(acc[~top, 2] <= 1e-9 * abs(acc).max())
        assert np.all(heat >= 0.0)
