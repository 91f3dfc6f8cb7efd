"""The energy update of a step and the energy budget's sums, each one pass over the particles.

The step's internal energy and the counters of the energy budget
(:meth:`solver.sph.Solver.energy_budget`) are point functions of the step's stress, rates and
heating, so they are one loop here instead of some twenty numpy passes with temporaries
(about 6 % of a step at 100k particles). The arithmetic is that of the numpy expressions it
replaces, operation for operation, so the results are the same to the last bit:

- the midpoint stress ``sigma_mid = (sigma_n + sigma_{n+1}) / 2``, ``sigma = -p I + S``;
- ``e += dt (sigma_mid : D / rho_mid + q_mid)``, the heating ``q`` (the AV and
  artificial-stress dissipation of :func:`solver.sph.equations.momentum_rate` plus the
  contact's) by the trapezoidal rule, ``q_mid = (q_n + q_{n+1}) / 2``: centred like the kicks
  that remove the same work from the kinetic energy;
- the counters: AV work, artificial-stress work, contact work, the volumetric stress work
  ``(tr sigma_mid / 3) tr D / rho_mid``, and the failure release (below).

**Failure release.** A point that fails (metal damage 1, a fractured ceramic at zero pressure)
has its deviator set to zero by the material update: the elastic shear energy it stored,
``S_n : S_n / (4 G rho)``, and the step's deviatoric work ``(S_n / 2) : D dt / rho`` stay in
``e`` as heat but are neither plastic work (the material counts ``Y deps_p``) nor stored; this
counts them (J/kg), for the points whose deviator is zero after the step and was not before.

:func:`energy_sums` gives the budget's mass-weighted sums of a time-series row in one serial
loop (numpy's sums are pairwise, this one is sequential: the energies agree to round-off).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from solver import tensors
from solver.materials import slots

#: :func:`solver.tensors.double_dot`, compiled for the kernels
double_dot = njit(cache=True, error_model="numpy")(tensors.double_dot)


@njit(cache=True, parallel=True, error_model="numpy")
def advance_energy(dt, sigma_n, pressure, S, D, rho_mid, plastic, mat, material_params,
                   dissipation, av_heating, contact_heating, e, heat_rate, av_work,
                   art_stress_work, contact_work, pressure_work, failure_release):
    """Advance ``e`` and the energy counters over ``dt`` [s] in place (module docstring).

    ``sigma_n`` (N, 6) is the stress at the start of the step, ``pressure`` and ``S`` (N, 6) the
    state after the material update, ``D`` the midpoint strain rate (N, 6), ``rho_mid`` the
    midpoint density, ``plastic`` the step's specific plastic work, ``dissipation``,
    ``av_heating`` and ``contact_heating`` the force stage's heating rates [W/kg];
    ``heat_rate`` holds the last step's heating on entry and this step's on return.
    """
    for i in prange(e.shape[0]):
        lost = True  # the deviator is zero after the step ...
        for a in range(6):
            if S[i, a] != 0.0:
                lost = False
        if lost:
            tr = (sigma_n[i, 0] + sigma_n[i, 1] + sigma_n[i, 2]) / 3.0
            s0, s1, s2 = sigma_n[i, 0] - tr, sigma_n[i, 1] - tr, sigma_n[i, 2] - tr
            s3, s4, s5 = sigma_n[i, 3], sigma_n[i, 4], sigma_n[i, 5]
            if s0 != 0.0 or s1 != 0.0 or s2 != 0.0 or s3 != 0.0 or s4 != 0.0 or s5 != 0.0:
                # ... and was not before: count what the failure released
                g = material_params[mat[i], slots.SHEAR]
                ss = double_dot(s0, s1, s2, s3, s4, s5, s0, s1, s2, s3, s4, s5)
                sd = double_dot(s0, s1, s2, s3, s4, s5,
                                D[i, 0], D[i, 1], D[i, 2], D[i, 3], D[i, 4], D[i, 5])
                stored = ss / (4.0 * g * rho_mid[i]) if g > 0 else 0.0
                failure_release[i] += stored + 0.5 * sd * dt / rho_mid[i] - plastic[i]
        m0 = 0.5 * (sigma_n[i, 0] + (S[i, 0] - pressure[i]))
        m1 = 0.5 * (sigma_n[i, 1] + (S[i, 1] - pressure[i]))
        m2 = 0.5 * (sigma_n[i, 2] + (S[i, 2] - pressure[i]))
        m3 = 0.5 * (sigma_n[i, 3] + S[i, 3])
        m4 = 0.5 * (sigma_n[i, 4] + S[i, 4])
        m5 = 0.5 * (sigma_n[i, 5] + S[i, 5])
        heat = dissipation[i] + contact_heating[i]
        heat_mid = 0.5 * (heat_rate[i] + heat)
        power = double_dot(m0, m1, m2, m3, m4, m5,
                           D[i, 0], D[i, 1], D[i, 2], D[i, 3], D[i, 4], D[i, 5]) / rho_mid[i]
        e[i] += dt * (power + heat_mid)
        heat_rate[i] = heat
        av_work[i] += dt * av_heating[i]
        art_stress_work[i] += dt * (dissipation[i] - av_heating[i])
        contact_work[i] += dt * contact_heating[i]
        pressure_work[i] += (dt * (m0 + m1 + m2) / 3.0 * (D[i, 0] + D[i, 1] + D[i, 2])
                             / rho_mid[i])


#: the order of :func:`energy_sums`' result
SUMS = ("kinetic", "internal", "plastic_work", "av_work", "art_stress_work", "contact_work",
        "pressure_work", "failure_release", "elastic_shear")


@njit(cache=True, error_model="numpy")
def energy_sums(m, v, e, S, rho, mat, material_params, plastic_work, av_work, art_stress_work,
                contact_work, pressure_work, failure_release):
    """The energies [J] of the particles given, in the order of :data:`SUMS`, in one pass.

    Kinetic ``sum m v^2 / 2``, internal ``sum m e``, each counter ``sum m c``, and the shear
    strain energy stored in S, ``sum m S:S / (4 G rho)`` with G of the particle's material
    (points of a material without one count 0). Serial, so the sums do not depend on the
    thread count.
    """
    out = np.zeros(len(SUMS))
    for i in range(m.shape[0]):
        mi = m[i]
        out[0] += 0.5 * mi * (v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2)
        out[1] += mi * e[i]
        out[2] += mi * plastic_work[i]
        out[3] += mi * av_work[i]
        out[4] += mi * art_stress_work[i]
        out[5] += mi * contact_work[i]
        out[6] += mi * pressure_work[i]
        out[7] += mi * failure_release[i]
        g = material_params[mat[i], slots.SHEAR]
        if g > 0:
            s0, s1, s2, s3, s4, s5 = S[i, 0], S[i, 1], S[i, 2], S[i, 3], S[i, 4], S[i, 5]
            ss = double_dot(s0, s1, s2, s3, s4, s5, s0, s1, s2, s3, s4, s5)
            out[8] += mi * ss / (4.0 * g * rho[i])
    return out
