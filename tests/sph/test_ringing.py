"""Elastic ringing in its first mode: the period against the closed form, the AV's loss per cycle.

Elastic aluminium (``solver.sph.elastic.AL6061_ELASTIC``: rho 2703, K = rho c0^2 = 74.2 GPa, G 26
GPa), 1 mm spacing, started with the mode's velocity profile (1 m/s amplitude) and no stress. The
kinetic energy peaks every half period; the peak after n periods over the initial one gives the
mechanical energy kept, the loss per cycle 1 - (KE_n / KE_0)^(1/n) (kinetic + internal is
conserved; what the AV heats is lost to the mode).

Measured (2 periods; period against the closed form, loss per cycle):

========================================================  ========  =========  ========
set-up                                                    period    monaghan   bulk
========================================================  ========  =========  ========
1D-strain column 2 x 2 x 60 mm, no artificial stress       +0.73 %   6.48 %     6.18 %
the same with the artificial stress (eps 0.3, default)     +2.53 %              6.47 %
free-free thin bar 6 x 6 x 24 mm                           +21 %     19.97 %    6.76 %
========================================================  ========  =========  ========

In uniaxial strain (the confined column) the bulk viscosity has the Monaghan form's strength by
construction (tests/sph/test_viscosity.py), so both lose about the same; in the thin bar the
deformation is uniaxial stress, mostly deviatoric (div v = (1 - 2 nu) eps_dot_zz), which the
Monaghan viscosity resists and the bulk viscosity does not.
"""

import math

import numpy as np
import pytest

from solver.sph import MirrorGhosts, SPHParameters, SymmetryPlane
from solver.sph.elastic import AL6061_ELASTIC as MAT
from solver.sph.lattice import box

from .helpers import make_solver

DX = 1.0e-3
K, G = MAT.bulk_modulus, MAT.shear_modulus
C_L = math.sqrt((K + 4.0 / 3.0 * G) / MAT.rho0)              # P wave, 6347 m/s
E = 9.0 * K * G / (3.0 * K + G)                              # 69.9 GPa
C_BAR = math.sqrt(E / MAT.rho0)                              # thin bar, 5085 m/s
PERIODS = 2


def _ring(p, planes, av, period, art_stress_eps=SPHParameters.art_stress_eps):
    """Measured period and loss per cycle over PERIODS periods.

    The kinetic energy KE0 cos^2(2 pi t / T) of the mode has its first minimum at T/4 (found
    within 0.1-0.6 of the closed-form period, which the free faces of the thin bar lengthen);
    the k-th peak is the largest sample within T/8 of k T/2, refined by a parabola.
    """
    solver = make_solver([MAT], SPHParameters(av=av, art_stress_eps=art_stress_eps),
                         ghosts=MirrorGhosts(planes))
    ke0 = 0.5 * float(np.sum(p.m * (p.v**2).sum(axis=1)))
    hist, t = [(0.0, ke0)], 0.0
    while t < 1.3 * (PERIODS + 0.25) * period:  # room for a bar 20 % slower than its closed form
        dt = solver.stable_dt(p)
        solver.step(p, dt)
        t += dt
        hist.append((t, 0.5 * float(np.sum(p.m * (p.v**2).sum(axis=1)))))
    tt, ke = np.array(hist).T
    first = np.flatnonzero((tt > 0.1 * period) & (tt < 0.6 * period))
    estimate = 4.0 * tt[first[np.argmin(ke[first])]]
    peaks = []
    for k in range(1, 2 * PERIODS + 1):
        near = np.flatnonzero(np.abs(tt - 0.5 * k * estimate) < estimate / 8.0)
        i = min(near[np.argmax(ke[near])], len(tt) - 2)
        a, b, c = ke[i - 1], ke[i], ke[i + 1]
        s = 0.5 * (a - c) / (a - 2.0 * b + c)
        peaks.append((tt[i] + s * (tt[i + 1] - tt[i]), b - 0.25 * (a - c) * s))
    peaks = np.array(peaks)
    measured = 2.0 * np.polyfit(np.arange(1, len(peaks) + 1), peaks[:, 0], 1)[0]
    loss = 1.0 - (peaks[-1, 1] / ke0) ** (1.0 / PERIODS)
    return measured, loss


def confined_column(av, art_stress_eps=SPHParameters.art_stress_eps):
    """2 x 2 column (mirror planes on its sides: 1D strain) fixed at both ends z = 0, L = 60 mm
    (mirror planes too: no free face): first mode v_z = sin(pi z / L), period 2 L / c_L.

    Long, for a small k h = 0.07 (h = 1.3 mm): the SPH sums' dispersion slows shorter waves
    (measured: +3.1 % on the period at L = 20 mm, k h = 0.2)."""
    length, width = 60 * DX, 2 * DX
    p = box((0, 0, 0), (width, width, length), DX, MAT.rho0)
    p.v[:, 2] = np.sin(math.pi * p.x[:, 2] / length)
    planes = [SymmetryPlane(0, 0.0, +1), SymmetryPlane(0, width, -1), SymmetryPlane(1, 0.0, +1),
              SymmetryPlane(1, width, -1), SymmetryPlane(2, 0.0, +1),
              SymmetryPlane(2, length, -1)]
    period = 2.0 * length / C_L
    return (*_ring(p, planes, av, period, art_stress_eps), period)


def thin_bar(av):
    """Free-free bar 6 x 6 x 24 mm (a quarter model: mirror planes x = 0, y = 0): first mode
    v_z = cos(pi z / L), period 2 L / c_bar for a thin bar (diameter 1/8 of the wavelength:
    Rayleigh-Love correction 0.4 %). Its free faces are within 2h of every particle, where the
    uncorrected kernel sums are short of neighbours: the bar rings slower (measured below)."""
    length, half = 24 * DX, 3 * DX
    p = box((0, 0, 0), (half, half, length), DX, MAT.rho0)
    p.v[:, 2] = np.cos(math.pi * p.x[:, 2] / length)
    planes = [SymmetryPlane(0, 0.0, +1), SymmetryPlane(1, 0.0, +1)]
    period = 2.0 * length / C_BAR
    return (*_ring(p, planes, av, period), period)


@pytest.fixture(scope="module")
def rings():
    out = {("thin_bar", av): thin_bar(av) for av in ("monaghan", "bulk")}
    out["column", "bulk"] = confined_column("bulk")
    for av in ("monaghan", "bulk"):
        out["column without artificial stress", av] = confined_column(av, art_stress_eps=0.0)
    for key, (measured, loss, period) in out.items():
        print(f"{key[0]}, {key[1]}: period {measured * 1e6:.3f} us vs closed form "
              f"{period * 1e6:.3f} us ({measured / period - 1:+.2%}), loss per cycle {loss:.2%}")
    return out


def test_confined_column_rings_at_the_p_wave_period(rings):
    # the period of the 1D-strain column is the closed form's once the artificial stress, which
    # softens the tension half-cycles (R = -eps sigma / rho^2 against the tensile stress), is off:
    # the rest is the lattice moment (c^2 scaled by 0.9935^2 in the SPH sums: +0.65 %)
    for av in ("monaghan", "bulk"):
        measured, loss, period = rings["column without artificial stress", av]
        assert abs(measured / period - 1.0) < 0.02
        assert 0.0 < loss < 0.2
    # with it (eps = 0.3) the column rings measurably slower
    with_stress = rings["column", "bulk"][0]
    assert with_stress > 1.01 * rings["column without artificial stress", "bulk"][0]


def test_bulk_viscosity_damps_a_ringing_bar_less_than_monaghan(rings):
    loss_m, loss_b = rings["thin_bar", "monaghan"][1], rings["thin_bar", "bulk"][1]
    assert 0.0 < loss_b < 0.5 * loss_m
    # in uniaxial strain both forms have the same continuum strength
    col_m = rings["column without artificial stress", "monaghan"][1]
    col_b = rings["column without artificial stress", "bulk"][1]
    assert 0.5 < col_b / col_m < 1.5
