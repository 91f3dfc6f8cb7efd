"""The artificial-viscosity forms against closed forms: shear, compression, energy.

The block is Al 6061-T651 of the material library (rho 2703 kg/m^3, longitudinal sound speed
c = sqrt((rho c0^2 + 4/3 G)/rho) = 6347 m/s at rest) on a 16^3 lattice of 1 mm spacing, h = 1.3
mm, with a prescribed homogeneous velocity field; the solver's own stages are evaluated once
(kinematics -> the AV's per-particle state -> forces). The AV's stress is measured as the
momentum flux across the mid-plane: with zero stress, the net force on the particles below the
plane, in a central 6 x 6 mm window, over the window's area (the flux through the window's sides
cancels by translation invariance, the block's bottom is a free surface).

Yield for the comparison: the Johnson-Cook shear yield of the library set at zero plastic strain,
tau_y = A / sqrt(3) = 262 / sqrt(3) = 151 MPa (C = 0: no rate effect; the issue's ~217 MPa is the
JC flow stress at a plastic strain of about 0.29, 376 MPa / sqrt(3)). The lowest yield is the
strictest test.

Measured (1 mm spacing), viscous shear stress in simple shear v_x = gamma_dot y:

=============  ==============  ==============
gamma_dot      1e5 1/s         3e5 1/s
=============  ==============  ==============
monaghan 1, 2  101.3 MPa       314.5 MPa
balsara        0               0
bulk           0.65 MPa        1.95 MPa
=============  ==============  ==============

(the bulk form's residue: the lattice's 0.65 % error in the strain rate), and in irrotational pure
shear with 1 % volumetric compression (v_x = gamma_dot y / 2, v_y = gamma_dot x / 2, div v = -1e3
1/s): monaghan 102 MPa, balsara 69 MPa, bulk 0.65 MPa.
"""

import math

import numpy as np
import pytest

from solver.materials import get_material, pack_materials, update_points
from solver.sph import Solver, SPHParameters
from solver.sph import equations as eq
from solver.sph.lattice import box
from solver.sph.neighbours import build_neighbours
from solver.sph.pairs import NeighbourList, pair_arrays

DX = 1.0e-3
N = 16
AL = get_material("Al6061-T651")
RHO = AL.density
C_L = math.sqrt((RHO * AL.eos.c0**2 + 4.0 / 3.0 * AL.shear_modulus) / RHO)  # 6347 m/s
H = 1.3 * DX
TAU_Y = AL.johnson_cook.a / math.sqrt(3.0)  # 151 MPa


def _flux(av, velocity, normal=1):
    """Traction on the lower half's mid-plane (normal ``normal``) from the AV alone [Pa], (3,)."""
    p = box((0, 0, 0), (N * DX,) * 3, DX, RHO)
    p.v = velocity(p.x)
    solver = Solver(SPHParameters(av=av), pack_materials([AL]), update_points)
    solver.initialise(p)
    assert np.all(p.pressure == 0.0) and np.all(p.S == 0.0)   # only the AV acts
    kin = solver.kinematic_rates(p)
    solver._update_viscosity(p, kin)
    forces = solver.force_rates(p)
    lo, hi = 5 * DX, 11 * DX
    side = [a for a in range(3) if a != normal]
    sel = ((p.x[:, normal] < 0.5 * N * DX) & (p.x[:, side[0]] > lo) & (p.x[:, side[0]] < hi)
           & (p.x[:, side[1]] > lo) & (p.x[:, side[1]] < hi))
    return (p.m[sel, None] * forces.accel[sel]).sum(axis=0) / (hi - lo) ** 2, p, forces


def _simple_shear(rate):
    return lambda x: np.column_stack([rate * x[:, 1], 0 * x[:, 0], 0 * x[:, 0]])


def _monaghan_lattice_shear(rate, alpha=1.0, beta=2.0, eta2=0.01):
    """Virial shear stress of the Monaghan AV at an interior lattice point, summed in numpy.

    sigma_xy = -(rho/2) sum_j m_j Pi_ij |dW/dr|/r x_ij y_ij over the lattice offsets within 2h,
    with the pair's relative velocity v_ij = rate y_ij e_x (independent of the solver's loops).
    """
    k = np.arange(-3, 4)
    off = np.stack(np.meshgrid(k, k, k, indexing="ij"), axis=-1).reshape(-1, 3) * DX
    r = np.sqrt((off**2).sum(axis=1))
    off, r = off[(r > 0) & (r < 2 * H)], r[(r > 0) & (r < 2 * H)]
    q = r / H
    dw = np.where(q < 1, -3 * q + 2.25 * q * q, -0.75 * (2 - q) ** 2) / (math.pi * H**4)
    vr = rate * off[:, 1] * off[:, 0]                       # v_ij . x_ij
    mu = np.where(vr < 0, H * vr / (r * r + eta2 * H * H), 0.0)
    pi = (-alpha * C_L * mu + beta * mu * mu) / RHO
    return -0.5 * RHO * np.sum(RHO * DX**3 * pi * np.abs(dw) / r * off[:, 0] * off[:, 1])


@pytest.mark.parametrize("rate", [1e5, 3e5])
def test_monaghan_viscosity_carries_shear_stress_the_bulk_viscosity_none(rate):
    tau = {av: _flux(av, _simple_shear(rate))[0][0] for av in ("monaghan", "balsara", "bulk")}
    lattice = _monaghan_lattice_shear(rate)
    # continuum limit of the linear term, approaching pairs only (half of Monaghan's 1/10):
    # tau = rho alpha c h gamma_dot / 20
    continuum = RHO * C_L * H * rate / 20.0
    print(f"gamma_dot {rate:.0e}: tau_AV monaghan {tau['monaghan'] / 1e6:.1f} MPa (lattice "
          f"virial {lattice / 1e6:.1f}, continuum linear term {continuum / 1e6:.1f}), balsara "
          f"{tau['balsara'] / 1e6:.2f}, bulk {tau['bulk'] / 1e6:.2f} MPa; tau_y {TAU_Y / 1e6:.0f}")
    # the measurement: the flux through the plane is the virial stress of the pair sum
    assert abs(tau["monaghan"] / lattice - 1.0) < 1e-6
    assert 0.85 < tau["monaghan"] / continuum < 1.0
    assert tau["monaghan"] > 0.5 * TAU_Y                    # the problem: a numerical strength
    assert abs(tau["bulk"]) < 0.05 * TAU_Y                  # the criterion
    assert abs(tau["balsara"]) < 0.05 * TAU_Y


def test_irrotational_shear_with_compression_keeps_balsara_but_not_bulk_viscosity():
    # pure shear (no rotation, so curl v = 0) with 1 % volumetric compression: Balsara's switch
    # sees |div v| >> |curl v| and leaves the viscosity on; the bulk viscosity acts only on
    # the volume change, whose own normal stress is q (below), not on the shear
    rate, div = 1e5, -1e3

    def velocity(x):
        return np.column_stack([0.5 * rate * x[:, 1], 0.5 * rate * x[:, 0], 0 * x[:, 0]]) + (
            div / 3.0 * x)

    tau = {av: _flux(av, velocity)[0][0] for av in ("monaghan", "balsara", "bulk")}
    print({k: f"{v / 1e6:.2f} MPa" for k, v in tau.items()})
    assert tau["balsara"] > 0.5 * tau["monaghan"] > 0.25 * TAU_Y
    assert abs(tau["bulk"]) < 0.05 * TAU_Y


def test_bulk_viscosity_is_the_closed_form_pressure_in_isotropic_compression():
    # v = d/3 x: q = rho h (3/14 beta h d^2 - 3/10 alpha c d) for d < 0, a pressure: the normal
    # traction on the plane is -q times the lattice moment M = 0.9935 (tests/test_kernels)
    for d in (-1e3, -1e5):
        f, p, _ = _flux("bulk", lambda x, d=d: d / 3.0 * x)
        q = RHO * H * (3.0 / 14.0 * 2.0 * H * d * d - 0.3 * C_L * d)
        interior = np.all((p.x > 4 * DX) & (p.x < 12 * DX), axis=1)
        assert np.allclose(p.q_bulk[interior], q, rtol=0.01)   # d from the kernel sum
        print(f"div v {d:.0e}: q {q / 1e6:.3f} MPa, normal traction {f[1] / 1e6:.3f} MPa")
        assert abs(-f[1] / q - 0.9935) < 0.01
        assert abs(f[0]) < 1e-9 * q and abs(f[2]) < 1e-9 * q
    f, p, _ = _flux("bulk", lambda x: 1e4 / 3.0 * x)   # expansion: no viscosity
    assert np.all(p.q_bulk == 0.0) and np.all(f == 0.0)


@pytest.mark.parametrize("rate", [-1e4, -1e5])
def test_bulk_viscosity_equals_monaghan_in_uniaxial_compression(rate):
    # the bulk coefficients are chosen so: in uniaxial strain v_z = rate z (a plane shock), the
    # continuum limit of the Monaghan pair sum is sigma_zz = -rho h (3/10 alpha c |d| + 3/14 beta
    # h d^2); on the lattice the two differ by the lattice sums (measured 1.05-1.08)
    def velocity(x):
        return np.column_stack([0 * x[:, 0], 0 * x[:, 0], rate * x[:, 2]])

    szz = {av: _flux(av, velocity, normal=2)[0][2] for av in ("monaghan", "bulk")}
    continuum = -RHO * H * (0.3 * C_L * abs(rate) + 3.0 / 14.0 * 2.0 * H * rate * rate)
    print(f"uniaxial {rate:.0e}: sigma_zz monaghan {szz['monaghan'] / 1e6:.2f}, bulk "
          f"{szz['bulk'] / 1e6:.2f}, continuum {continuum / 1e6:.2f} MPa")
    for av in szz:
        assert abs(szz[av] / continuum - 1.0) < 0.1


@pytest.mark.parametrize("av", ["bulk", "balsara"])
def test_switched_viscosities_heat_exactly_what_they_take_from_kinetic_energy(av):
    # semi-discrete energy balance: sum_i m_i v_i . a_i(AV) + sum_i m_i q_i = 0 for any velocity
    # field (the bulk pressure heats each particle by q_i/rho_i^2 sum_j m_j v_ij . grad_i W_ij,
    # its share of the pair's work)
    p = box((0, 0, 0), (8e-3, 8e-3, 8e-3), DX, 2700.0)
    p.x += np.random.default_rng(2).uniform(-0.1, 0.1, p.x.shape) * DX
    p.v = np.random.default_rng(5).normal(size=p.v.shape) * 10.0
    p.sound_speed = np.full(len(p), 5000.0)
    pairs = NeighbourList(len(p), *build_neighbours(p.x, p.h))
    f = pair_arrays(p)
    L = eq.velocity_gradient(pairs, f, np.zeros((0, 6)), False, 0, 1)
    rate = np.zeros((0, 6))
    if av == "bulk":
        visc = eq.bulk_viscosity(L, p.rho, p.h, p.sound_speed, 1.0, 2.0)
        assert (visc > 0).any() and (visc == 0).any()
        visc = visc / p.rho**2
        rate = eq.strain_rate_and_spin(L)[0]
    else:
        visc = eq.balsara_factor(L, p.sound_speed, p.h, 1e-4)
        assert np.all((visc >= 0) & (visc <= 1))
    z = np.zeros((len(p), 6))
    prm = eq.MomentumParameters(1.0, 2.0, 0.01, 1.3, 4.0, float(eq.AV_IDS[av]))
    a, diss, heat = eq.momentum_rate(pairs, f, z, z, visc, rate, prm, 0, 1)
    power = (p.m[:, None] * p.v * a).sum()
    assert power < 0.0
    assert abs(power + (p.m * heat).sum()) < 1e-9 * abs(power)
    assert np.allclose(diss, heat)
    momentum = (p.m[:, None] * a).sum(axis=0)
    assert np.all(np.abs(momentum) < 1e-12 * (p.m[:, None] * np.abs(a)).sum(axis=0))


def test_unknown_viscosity_form_is_refused():
    with pytest.raises(ValueError, match="artificial viscosity"):
        SPHParameters(av="vnr")
    assert SPHParameters().av == "bulk"
