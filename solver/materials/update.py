"""The per-step material update of all points: one numba loop, one call per time step."""

from __future__ import annotations

import math

from numba import njit, prange

from solver.materials import slots as sl
from solver.materials.damage import jc_failure_strain, jh2_failure_strain
from solver.materials.eos import (
    jh2_bulking,
    jh2_eos_pressure,
    jh2_eos_slope,
    mie_gruneisen_bulk_sound_speed_sq,
    mie_gruneisen_pressure,
)
from solver.materials.strength import (
    elastic_trial,
    jc_flow_stress,
    jh2_strength,
    radial_return,
    store_deviatoric,
    von_mises,
)


@njit(cache=True, error_model="numpy")
def _metal_point(prm, i, state, deformation, dt, response):
    S = state.deviatoric_stress
    eps_p = state.plastic_strain
    damage = state.damage
    temperature = state.temperature
    g = prm[sl.SHEAR]
    r = state.density[i]
    e = state.energy[i]
    s0, s1, s2, s3, s4, s5, rate = elastic_trial(S, deformation.strain_rate, deformation.spin,
                                                 i, g, dt)
    p = mie_gruneisen_pressure(prm, r, e)
    dmg = damage[i]
    wp = 0.0
    if dmg >= 1.0:
        s0 = s1 = s2 = s3 = s4 = s5 = 0.0
    else:
        y = jc_flow_stress(prm, eps_p[i], rate, temperature[i])
        s0, s1, s2, s3, s4, s5, deps, q_trial = radial_return(s0, s1, s2, s3, s4, s5, g, y)
        if deps > 0.0:
            wp = y * deps / r
            eps_p[i] += deps
            q = von_mises(s0, s1, s2, s3, s4, s5)
            triax = -p / q if q > 0.0 else 0.0
            dmg += deps / jc_failure_strain(prm, triax, rate, temperature[i])
            temperature[i] += prm[sl.TAYLOR_QUINNEY] * wp / prm[sl.CP]
        if -p > prm[sl.SPALL]:
            dmg = 1.0
        if dmg >= 1.0:
            dmg = 1.0
            s0 = s1 = s2 = s3 = s4 = s5 = 0.0
    if dmg >= 1.0 and p < 0.0:
        p = 0.0
    damage[i] = dmg
    store_deviatoric(S, i, s0, s1, s2, s3, s4, s5)
    response.pressure[i] = p
    response.plastic_work[i] = wp
    c2 = mie_gruneisen_bulk_sound_speed_sq(prm, r, e, p) + 4.0 / 3.0 * g / r
    response.sound_speed[i] = math.sqrt(c2)


@njit(cache=True, error_model="numpy")
def _ceramic_point(prm, i, state, deformation, dt, response):
    S = state.deviatoric_stress
    eps_p = state.plastic_strain
    damage = state.damage
    temperature = state.temperature
    dp_bulk = state.bulking_pressure
    g = prm[sl.SHEAR]
    r = state.density[i]
    rho0 = prm[sl.RHO0]
    mu = r / rho0 - 1.0
    s0, s1, s2, s3, s4, s5, rate = elastic_trial(S, deformation.strain_rate, deformation.spin,
                                                 i, g, dt)
    p_eos = jh2_eos_pressure(prm, mu)
    dp = dp_bulk[i]
    dmg = damage[i]
    tension = prm[sl.JH_T]
    p = p_eos + dp
    # tension cut: reaching -T(1 - D) fractures the point (D = 1); it then carries no tension
    if p < -tension * (1.0 - dmg):
        dmg = 1.0
    if dmg >= 1.0 and p < 0.0:
        p = 0.0
    y = jh2_strength(prm, p, dmg, rate)
    s0, s1, s2, s3, s4, s5, deps, q_trial = radial_return(s0, s1, s2, s3, s4, s5, g, y)
    wp = 0.0
    if deps > 0.0:
        wp = y * deps / r
        eps_p[i] += deps
        temperature[i] += prm[sl.TAYLOR_QUINNEY] * wp / prm[sl.CP]
        if dmg < 1.0:
            d_new = dmg + deps / jh2_failure_strain(prm, p)
            if d_new > 1.0:
                d_new = 1.0
            if prm[sl.JH_BETA] > 0.0:
                y_new = jh2_strength(prm, p, d_new, rate)
                dp = jh2_bulking(prm, mu, dp, y, y_new)
            dmg = d_new
    p = p_eos + dp
    cut = -tension * (1.0 - dmg)
    if p < cut:
        p = cut
    damage[i] = dmg
    dp_bulk[i] = dp
    store_deviatoric(S, i, s0, s1, s2, s3, s4, s5)
    response.pressure[i] = p
    response.plastic_work[i] = wp
    slope = jh2_eos_slope(prm, mu)
    c2 = (slope if slope > 0.0 else 0.0) / rho0 + 4.0 / 3.0 * g / r
    response.sound_speed[i] = math.sqrt(c2)


@njit(cache=True, error_model="numpy")
def _update_one(params, mat_id, i, state, deformation, dt, response):
    prm = params[mat_id[i]]
    if prm[sl.KIND] == sl.KIND_CERAMIC:
        _ceramic_point(prm, i, state, deformation, dt, response)
    else:
        _metal_point(prm, i, state, deformation, dt, response)


@njit(cache=True, error_model="numpy")
def update_points(params, mat_id, state, deformation, dt, response):
    """Advance the constitutive state of every point by one time step dt (in place).

    Parameters
    ----------
    params : ndarray (n_mat, NPARAM) float64
        Packed material table from :func:`solver.materials.pack_materials`.
    mat_id : ndarray (N,) int32
        Row of ``params`` of each point.
    state : MaterialState
        Density and energy (read; density already advanced to the end of the step by the
        caller), deviatoric stress, plastic strain, damage, temperature and JH-2 bulking
        pressure (advanced in place); see :class:`~solver.materials.state.MaterialState`.
    deformation : Deformation
        Strain rate D and spin W of the step (1/s).
    dt : float
        Time step (s).
    response : MaterialResponse
        Written: pressure (Pa, + in compression), sound speed for the CFL step
        ``sqrt(c_bulk^2 + 4/3 G/rho)`` (m/s), and the specific plastic work of this step
        ``Y deps_p / rho`` (J/kg).

    Notes
    -----
    Order of operations for a metal point (Johnson-Cook / Mie-Grueneisen):

    1. ``p = p_MG(rho, e)``; equivalent strain rate ``sqrt(2/3 D':D')``.
    2. If already failed (D >= 1): S = 0, ``p = max(p, 0)``; done.
    3. Jaumann rotation ``S += dt (W S - S W)``, elastic trial ``S += 2 G dt D'``.
    4. Yield ``Y = JC(eps_p, eps_dot, T)`` with the state at the start of the step; radial
       return gives ``deps_p``.
    5. Plastic work ``w_p = Y deps_p / rho``, ``eps_p += deps_p``, damage
       ``D += deps_p / eps_f(sigma* = -p/sigma_eq, eps_dot, T)``, ``T += chi w_p / c_p``.
       Strength is not degraded before D reaches 1 (uncoupled, as [JC1985]_).
    6. Hydrostatic tension beyond ``SPALL`` fails the point; if D >= 1: D = 1, S = 0,
       ``p = max(p, 0)``.

    Order for a ceramic point (JH-2):

    1. ``mu = rho/rho0 - 1``, ``p = K1 mu + K2 mu^2 + K3 mu^3 + dP`` (``K1 mu + dP`` in
       tension).
    2. Tension cut: if ``p < -T (1 - D)`` the point fractures (D = 1, no bulking from this
       tensile fracture); a fully damaged point carries no tension (``p >= 0``).
    3. Jaumann rotation and elastic trial as for metals.
    4. Yield ``Y = JH2(p, D, eps_dot)`` (intact/fractured blend, eq. 25); radial return.
    5. ``w_p``, ``eps_p``, ``T`` as for metals; ``D += deps_p / eps_f(p)`` (eqs. 31-32);
       when D grows, the bulking pressure dP follows from the energy lost, eq. 35.
    6. ``p = p_EOS + dP``, bounded below by ``-T (1 - D)``.

    The strength drop caused by new damage acts from the next step.
    """
    for i in range(state.density.shape[0]):
        _update_one(params, mat_id, i, state, deformation, dt, response)


@njit(cache=True, error_model="numpy", parallel=True)
def update_points_parallel(params, mat_id, state, deformation, dt, response):
    """:func:`update_points` with the loop spread over numba threads (``prange``).

    Same arguments, same results (each point is independent); uses ``NUMBA_NUM_THREADS``.
    """
    # the named tuples are written only inside _update_one, a call: numba (0.68) loses writes
    # made through a named tuple in the prange body itself (numba issues #5872, #7135)
    for i in prange(state.density.shape[0]):
        _update_one(params, mat_id, i, state, deformation, dt, response)
