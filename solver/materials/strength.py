"""Strength point functions (numba): Johnson-Cook, JH-2, elastic trial, radial return.

The model functions take a material row ``prm`` of the packed table (see
:mod:`solver.materials.slots`) and plain scalars; every function returns scalars or tuples
and none allocates, so they inline into the per-point loop of
:func:`solver.materials.update_points`.
Tensors are ``xx, yy, zz, xy, yz, zx`` (tensor components), spin is ``W_xy, W_yz, W_zx``.
:func:`von_mises`, :func:`equivalent_strain_rate` and :func:`jaumann_rotate` are the formulas
of :mod:`solver.tensors`, compiled here.
"""

from __future__ import annotations

import math

from numba import njit

from solver import tensors
from solver.materials import slots as sl

#: tensor point functions of :mod:`solver.tensors`, compiled for the kernels
von_mises = njit(cache=True, error_model="numpy")(tensors.von_mises)
equivalent_strain_rate = njit(cache=True, error_model="numpy")(tensors.equivalent_strain_rate)
jaumann_rotate = njit(cache=True, error_model="numpy")(tensors.jaumann_rotate)


@njit(cache=True, error_model="numpy")
def homologous_temperature(temperature, room, melt):
    """``T* = (T - T_r)/(T_m - T_r)`` clamped to [0, 1] (the usual Johnson-Cook guard)."""
    t = (temperature - room) / (melt - room)
    if t < 0.0:
        return 0.0
    if t > 1.0:
        return 1.0
    return t


@njit(cache=True, error_model="numpy")
def jc_flow_stress(prm, eps_p, strain_rate, temperature):
    """Johnson-Cook flow stress (Pa), paper eq. 21.

    ``(A + B eps_p^n)(1 + C ln eps_dot*)(1 - T*^m)`` with ``eps_dot* = max(eps_dot/eps_dot_0, 1)``
    (no rate softening below the reference rate) and ``T*`` clamped to [0, 1] (zero strength
    at and above melting).

    Parameters
    ----------
    prm : ndarray (NPARAM,)
        Packed metal row.
    eps_p : float
        Equivalent plastic strain (-).
    strain_rate : float
        Equivalent strain rate (1/s).
    temperature : float
        Temperature (K).
    """
    ep = eps_p if eps_p > 0.0 else 0.0
    rate = strain_rate / prm[sl.JC_EPS0]
    rate_term = 1.0 + prm[sl.JC_C] * math.log(rate) if rate > 1.0 else 1.0
    ts = homologous_temperature(temperature, prm[sl.T_ROOM], prm[sl.JC_TMELT])
    thermal = 1.0 - ts ** prm[sl.JC_M] if ts > 0.0 else 1.0
    return (prm[sl.JC_A] + prm[sl.JC_B] * ep ** prm[sl.JC_N]) * rate_term * thermal


@njit(cache=True, error_model="numpy")
def jh2_strength(prm, pressure, damage, strain_rate):
    """JH-2 equivalent strength (Pa), paper eqs. 25-28.

    ``sigma = sigma_HEL [sigma_i* - D (sigma_i* - sigma_f*)]`` with
    ``sigma_i* = min(A (P* + T*)^N (1 + C ln eps_dot*), simax)`` and
    ``sigma_f* = min(B P*^M (1 + C ln eps_dot*), sfmax)``, ``P* = P/PHEL``, ``T* = T/PHEL``.
    Intact strength is zero for ``P* + T* <= 0``, fractured strength zero for ``P* <= 0``.
    ``eps_dot* = max(eps_dot/eps_dot_0, 1)``.

    Parameters
    ----------
    prm : ndarray (NPARAM,)
        Packed ceramic row.
    pressure : float
        Pressure (Pa), positive in compression, bulking included.
    damage : float
        Damage D in [0, 1].
    strain_rate : float
        Equivalent strain rate (1/s).
    """
    phel = prm[sl.JH_PHEL]
    ps = pressure / phel
    ts = prm[sl.JH_T] / phel
    rate = strain_rate / prm[sl.JH_EPS0]
    rate_term = 1.0 + prm[sl.JH_C] * math.log(rate) if rate > 1.0 else 1.0
    si = 0.0
    if ps + ts > 0.0:
        si = prm[sl.JH_A] * (ps + ts) ** prm[sl.JH_N] * rate_term
        if si > prm[sl.JH_SIMAX]:
            si = prm[sl.JH_SIMAX]
    sf = 0.0
    if ps > 0.0:
        sf = prm[sl.JH_B] * ps ** prm[sl.JH_M] * rate_term
        if sf > prm[sl.JH_SFMAX]:
            sf = prm[sl.JH_SFMAX]
    d = damage
    if d < 0.0:
        d = 0.0
    elif d > 1.0:
        d = 1.0
    return prm[sl.JH_SIGHEL] * (si - d * (si - sf))


@njit(cache=True, error_model="numpy")
def radial_return(s0, s1, s2, s3, s4, s5, shear_modulus, yield_stress):
    """Return a trial deviatoric stress radially onto the von Mises surface.

    Parameters
    ----------
    s0..s5 : float
        Trial deviatoric stress (Pa).
    shear_modulus : float
        G (Pa).
    yield_stress : float
        Current yield stress (Pa), >= 0.

    Returns
    -------
    tuple
        ``(s0, s1, s2, s3, s4, s5, deps_p, q_trial)``: the returned stress (Pa), the plastic
        strain increment ``(q_trial - Y)/(3G)`` (0 when elastic) and the trial von Mises
        stress (Pa).
    """
    q = von_mises(s0, s1, s2, s3, s4, s5)
    y = yield_stress if yield_stress > 0.0 else 0.0
    if q <= y:
        return s0, s1, s2, s3, s4, s5, 0.0, q
    f = y / q
    return s0 * f, s1 * f, s2 * f, s3 * f, s4 * f, s5 * f, (q - y) / (3.0 * shear_modulus), q


@njit(cache=True, inline="always", error_model="numpy")
def elastic_trial(S, strain_rate, spin, i, shear_modulus, dt):
    """Point i's trial deviator: Jaumann rotation, then the elastic increment ``2 G dev(D) dt``.

    Parameters
    ----------
    S : ndarray (N, 6)
        Deviatoric stress at the start of the step (Pa); read only.
    strain_rate : ndarray (N, 6)
        Strain rate D (1/s).
    spin : ndarray (N, 3)
        Spin ``W_xy, W_yz, W_zx`` (1/s).
    i : int
        The point.
    shear_modulus : float
        G (Pa).
    dt : float
        Time step (s).

    Returns
    -------
    tuple
        The six trial components (Pa) and the equivalent strain rate ``sqrt(2/3 D':D')``
        (1/s).
    """
    d0 = strain_rate[i, 0]
    d1 = strain_rate[i, 1]
    d2 = strain_rate[i, 2]
    d3 = strain_rate[i, 3]
    d4 = strain_rate[i, 4]
    d5 = strain_rate[i, 5]
    tr = (d0 + d1 + d2) / 3.0
    s0, s1, s2, s3, s4, s5 = jaumann_rotate(S[i, 0], S[i, 1], S[i, 2], S[i, 3], S[i, 4],
                                            S[i, 5], spin[i, 0], spin[i, 1], spin[i, 2], dt)
    h = 2.0 * shear_modulus * dt
    return (s0 + h * (d0 - tr), s1 + h * (d1 - tr), s2 + h * (d2 - tr), s3 + h * d3,
            s4 + h * d4, s5 + h * d5, equivalent_strain_rate(d0, d1, d2, d3, d4, d5))


@njit(cache=True, error_model="numpy")
def store_deviatoric(S, i, s0, s1, s2, s3, s4, s5):
    """Write the six deviatoric components into row ``i`` of ``S`` (N, 6)."""
    S[i, 0] = s0
    S[i, 1] = s1
    S[i, 2] = s2
    S[i, 3] = s3
    S[i, 4] = s4
    S[i, 5] = s5
