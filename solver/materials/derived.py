"""Quantities derived from a parameter set (Python, not kernels): the JH-2 HEL state.

A material file may ask for a derived value instead of a number (``phel = "derived"`` or
``a = "derived"`` in its ``[jh2]`` table); :data:`DERIVATIONS` names what can be derived and
how, so that the number is computed from the other constants when the file is read and cannot
drift from them.

The two JH-2 consistency conditions at the Hugoniot elastic limit (Johnson & Holmquist, AIP
Conf. Proc. 309 (1994) 981, [JH1994]_ of :mod:`.params`):

1. The HEL state lies on the elastic uniaxial-strain path: ``mu_HEL`` solves
   ``K1 mu + K2 mu^2 + K3 mu^3 + (4/3) G mu/(1+mu) = HEL``; ``PHEL`` is the pressure there and
   ``sigma_HEL = 1.5 (HEL - PHEL)`` the equivalent stress (``phel = "derived"``).
2. The intact strength curve passes through the HEL state at the reference strain rate:
   ``sigma_i*(P* = 1, eps_dot* = 1) = A (1 + T*)^N = 1`` (``a = "derived"`` gives
   ``A = (1 + T/PHEL)^-N``).

Published sets meet the first within the rounding of their PHEL (the alumina of 1994: 1.4624
vs 1.46 GPa, boron carbide of Johnson & Holmquist 1999 8.707 vs 8.71 GPa) and the second to a
few per cent: ``A (1 + T*)^N`` is 1.0045 for that alumina (C = 0) and 0.9454 for that boron
carbide at eps_dot* = 1, 1.000 with its rate term at 1e5/s.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from solver.materials.params import Material

#: the string a material file gives in place of a number to have it derived
DERIVED = "derived"


@dataclass(frozen=True)
class HelState:
    """Uniaxial-strain state at the HEL implied by G and K1..K3.

    Attributes
    ----------
    mu : float
        ``mu_HEL`` solving ``K1 mu + K2 mu^2 + K3 mu^3 + (4/3) G mu/(1+mu) = HEL`` (-).
    pressure : float
        ``K1 mu + K2 mu^2 + K3 mu^3`` at ``mu_HEL`` (Pa): the derived PHEL.
    sigma : float
        ``2 G mu/(1+mu)`` (Pa): the equivalent stress there, ``1.5 (HEL - pressure)``.
    published_phel : float
        The PHEL of the parameter set (Pa), used by the model for normalisation.
    intact_at_hel : float
        ``A (1 + T/PHEL)^N`` with the set's PHEL (-): the intact strength at ``P = PHEL`` and
        ``eps_dot* = 1`` in units of the set's ``sigma_HEL``; 1 for a set whose intact curve
        passes through its HEL.
    """

    mu: float
    pressure: float
    sigma: float
    published_phel: float
    intact_at_hel: float


def _hel_state(shear_modulus, hel, k1, k2, k3) -> tuple[float, float, float]:
    """(mu_HEL, pressure, sigma) of the uniaxial-strain HEL state; see :class:`HelState`.

    The root of ``K1 mu + K2 mu^2 + K3 mu^3 + (4/3) G mu/(1+mu) - HEL`` in [0, 0.5] by
    bisection down to adjacent floats (the left side rises with mu wherever the JH-2
    constants are valid, see :class:`~.params.JohnsonHolmquist2`); plain Python, so reading
    a material file needs no scipy.
    """

    def poly(mu):
        return mu * (k1 + mu * (k2 + mu * k3))

    def f(mu):
        return poly(mu) + 4.0 / 3.0 * shear_modulus * mu / (1.0 + mu) - hel

    lo, hi = 0.0, 0.5
    if not f(lo) < 0.0 < f(hi):
        raise ValueError(f"no HEL state with compression mu in [0, 0.5] (HEL {hel!r} Pa)")
    while True:
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            break
        if f(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    mu = lo if abs(f(lo)) <= abs(f(hi)) else hi
    return mu, poly(mu), 2.0 * shear_modulus * mu / (1.0 + mu)


def jh2_hel_state(material: Material) -> HelState:
    """Solve for the uniaxial-strain HEL state that the JH-2 constants imply.

    The JH-2 literature writes the elastic deviatoric strain as ``mu/(1+mu)``; that form is
    used here, as in issue 3.
    """
    if material.kind != "ceramic":
        raise ValueError(f"{material.name} is not a JH-2 ceramic")
    j = material.jh2
    mu, pressure, sigma = _hel_state(material.shear_modulus, j.hel, j.k1, j.k2, j.k3)
    return HelState(mu=mu, pressure=pressure, sigma=sigma, published_phel=j.phel,
                    intact_at_hel=j.a * (1.0 + j.tensile_strength / j.phel) ** j.n)


def _phel_from_hel(data: Mapping) -> tuple[float, str]:
    j = data["jh2"]
    hel = float(j["hel"])
    _, pressure, _ = _hel_state(float(data["shear_modulus"]), hel, float(j["k1"]),
                                float(j["k2"]), float(j["k3"]))
    note = (f"Derived when read (solver.materials.derived): PHEL = {pressure / 1e9:.4g} GPa, "
            f"so sigma_HEL = 1.5 (HEL - PHEL) = {1.5 * (hel - pressure) / 1e9:.4g} GPa.")
    return pressure, note


def _a_from_hel(data: Mapping) -> tuple[float, str]:
    j = data["jh2"]
    phel = j["phel"]
    if phel == DERIVED:
        phel, _ = _phel_from_hel(data)
    t_star = float(j["tensile_strength"]) / float(phel)
    a = (1.0 + t_star) ** -float(j["n"])
    note = (f"Derived when read (solver.materials.derived): A = (1 + T/PHEL)^-N = {a:.4g}, so "
            "that the intact strength at the HEL state, A (1 + T*)^N at P* = 1 and "
            "eps_dot* = 1, equals sigma_HEL.")
    return a, note


#: ``(table, key)`` -> function of the material's data (a nested dict with every other value
#: given) returning the derived value and a sentence appended to the material's source; in
#: this order (a derived ``a`` uses the derived ``phel``)
DERIVATIONS: dict[tuple[str, str], Callable[[Mapping], tuple[float, str]]] = {
    ("jh2", "phel"): _phel_from_hel,  # the pressure that G, K1..K3 give at the HEL
    ("jh2", "a"): _a_from_hel,  # the A that puts the HEL state on the intact curve
}
