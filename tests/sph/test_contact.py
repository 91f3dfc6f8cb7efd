"""Contact between bodies never pulls them together; bonded materials (one body) do hold."""

import numpy as np
import pytest

from solver.sph import SPHParameters
from solver.sph.contact import contact_parameters, contact_rate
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
    prm = SPHParameters()
    rng = np.random.default_rng(3)
    for v_top in (-30.0, +30.0):  # approaching, then separating, with overlap
        p = _pair_of_blocks(-0.2e-3, v_top, same_body=False)
        p.x += rng.normal(scale=0.05e-3, size=p.x.shape)
        p.v += rng.normal(scale=5.0, size=p.v.shape)
        p.sound_speed = np.full(len(p), 6000.0)
        pairs = NeighbourList(len(p), *build_neighbours(p.x, p.h))
        acc, heat = contact_rate(pairs, pair_arrays(p), contact_parameters(prm), 3)
        top = p.body == 1
        assert np.any(acc[top, 2] > 0)
        # the top body is pushed up and the bottom body down, never the reverse
        assert np.all(acc[top, 2] >= -1e-9 * abs(acc).max())
        assert np.all(acc[~top, 2] <= 1e-9 * abs(acc).max())
        assert np.all(heat >= 0.0)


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
def test_contact_weights_and_colour_on_a_lattice_match_hand_sums():
    # The tangential weight is dx^2 W_2D(|t|, dx) (cubic spline, sigma_2D = 10/(7 pi)); summed
    # over a square lattice of spacing dx it is 1 wherever the particle sits: the sum below over
    # shifts of a quarter cell, written out with the spline's pieces, varies by less than 0.6 %.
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
    assert max(sums) - min(sums) < 0.006 * np.mean(sums) and abs(np.mean(sums) - 1) < 0.002
    # The colour K_i = sum_j V_j W_ij and the normal -grad K / |grad K| of a block's particles:
    # on the middle of a face (neighbours only on one side) the lattice sum is
    # sum over offsets o with o_z <= 0 of W(|o| dx) dx^3 = 0.770 (cubic spline, h = 1.3 dx),
    # inside 0.997, at an edge 0.591 (the same sum, written out here).
    p = box((0, 0, 0), (9e-3, 9e-3, 9e-3), DX, 2703.0)
    solver = make_solver([AL6061_ELASTIC])
    solver.initialise(p)
    h = 1.3

    def lattice(keep):
        total = 0.0
        for a in range(-3, 4):
            for b in range(-3, 4):
                for c in range(-3, 4):
                    q = float(np.sqrt(a * a + b * b + c * c)) / h
                    if q < 2 and keep(a, b, c):
                        w = 1 - 1.5 * q**2 + 0.75 * q**3 if q < 1 else 0.25 * (2 - q) ** 3
                        total += w / (np.pi * h**3)
        return total

    def at(ix, iy, iz):
        return int(np.argmin(np.abs(p.x - (np.array([ix, iy, iz]) + 0.5) * DX).sum(1)))

    face, inside, edge = at(4, 4, 8), at(4, 4, 4), at(4, 8, 8)
    assert p.colour[inside] == pytest.approx(lattice(lambda a, b, c: True), rel=1e-9)
    assert p.colour[face] == pytest.approx(lattice(lambda a, b, c: c <= 0), rel=1e-9)
    assert p.colour[edge] == pytest.approx(lattice(lambda a, b, c: c <= 0 and b <= 0), rel=1e-9)
    np.testing.assert_allclose(p.normal[face], [0, 0, 1], atol=1e-12)
    assert np.all(p.normal[inside] == 0.0)  # no surface inside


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
    j_new, drift_new = _oblique(offset=offset)
    j_old, drift_old = _oblique(offset=offset, contact_normal="centres")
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
    j, drift = _oblique(contact_friction=0.2)
    print(f"mu = 0.2: tangential/normal impulse {abs(j[0] / j[2]):.4f}, energy drift {drift:+.2e}")
    assert abs(abs(j[0] / j[2]) - 0.2) < 0.01 and j[0] < 0.0
    assert abs(drift) < 0.01  # the friction work is heat


def test_head_on_impact_unchanged_by_the_surface_normals():
    # aligned faces meeting head on: every pair's partners sit at the same gap and their weights
    # add to 1, so the surface law pushes as the line-of-centres law did
    out = {}
    for law in ("surface", "centres"):
        a = box((0, 0, 0.02 * DX), (6e-3, 6e-3, 6e-3), DX, 2703.0, body=1,
                velocity=(0, 0, -50.0))
        b = box((-2e-3, -2e-3, -6e-3), (8e-3, 8e-3, 0), DX, 2703.0, body=0)
        p = Particles.concat([a, b])
        solver = make_solver([AL6061_ELASTIC], SPHParameters(contact_normal=law))
        e0 = solver.energy_budget(p)["total"]
        run_until(solver, p, 5e-6)
        up = p.body == 1
        out[law] = (float(np.sum(p.m[up] * p.v[up, 2])), solver.energy_budget(p)["total"] / e0)
    print(f"head on: upper block momentum {out}")
    assert out["surface"][0] == pytest.approx(out["centres"][0], rel=0.02)
    assert out["surface"][1] == pytest.approx(out["centres"][1], abs=0.005)


def test_surface_contact_is_never_attractive():
    # the same disordered, overlapping blocks as above, with the surface normals of a
    # kinematic stage: along each body's normal the push is outward, for every particle
    prm = SPHParameters()
    rng = np.random.default_rng(3)
    for v_top in (-30.0, +30.0):
        p = _pair_of_blocks(-0.2e-3, v_top, same_body=False)
        p.x += rng.normal(scale=0.05e-3, size=p.x.shape)
        p.v += rng.normal(scale=5.0, size=p.v.shape)
        p.sound_speed = np.full(len(p), 6000.0)
        solver = make_solver([AL6061_ELASTIC, SIC], prm)
        solver._build(p)
        solver.kinematic_rates(p)  # normals and colours
        pairs = NeighbourList(len(p), solver._offsets, solver._indices)
        acc, heat = contact_rate(pairs, pair_arrays(p), contact_parameters(prm), 3)
        top = p.body == 1
        assert np.any(acc[top, 2] > 0)
        assert np.all(acc[top, 2] >= -1e-9 * abs(acc).max())
        assert np.all(acc[~top, 2] <= 1e-9 * abs(acc).max())
        assert np.all(heat >= 0.0)
