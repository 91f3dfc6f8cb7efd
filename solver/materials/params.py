"""Typed, immutable material parameter sets (SI units), validated when they are made.

A :class:`Material` is either a ``"metal"`` (Johnson-Cook strength [JC1983]_, Johnson-Cook
failure [JC1985]_, Mie-Grueneisen EOS [Steinberg1996]_) or a ``"ceramic"``
(Johnson-Holmquist 2 [JH1994]_). Every check happens here, in Python, so the numba kernels never
see a bad value; the error names the parameter.

References
----------
.. [JC1983] G.R. Johnson, W.H. Cook, "A constitutive model and data for metals subjected to
   large strains, high strain rates and high temperatures", 7th Int. Symp. Ballistics (1983).
.. [JC1985] G.R. Johnson, W.H. Cook, "Fracture characteristics of three metals subjected to
   various strains, strain rates, temperatures and pressures", Eng. Fract. Mech. 21 (1985) 31.
.. [Steinberg1996] D.J. Steinberg, "Equation of state and strength properties of selected
   materials", LLNL UCRL-MA-106439 (1991, change 1 1996).
.. [JH1994] G.R. Johnson, T.J. Holmquist, "An improved computational constitutive model for
   brittle materials", AIP Conf. Proc. 309 (1994) 981.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Taylor-Quinney coefficient used unless a set gives another (issue 3; Taylor & Quinney 1934)
TAYLOR_QUINNEY = 0.9
#: room temperature (K); the paper's table 2 T_0 = 293.2 (kelvin, see docs/conventions.md)
ROOM_TEMPERATURE = 293.2

KINDS = ("metal", "ceramic")


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return value


def _positive(name: str, value: float) -> float:
    value = _finite(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return value


def _non_negative(name: str, value: float, allow_inf: bool = False) -> float:
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if value < 0.0:
        raise ValueError(f"{name} must not be negative, got {value!r}")
    return value


@dataclass(frozen=True)
class JohnsonCookStrength:
    """Johnson-Cook flow stress ``(A + B eps_p^n)(1 + C ln eps_dot*)(1 - T*^m)`` [JC1983]_.

    Parameters
    ----------
    a, b : float
        Yield stress A and hardening modulus B (Pa).
    n, c, m : float
        Hardening exponent, strain-rate coefficient and thermal-softening exponent (-).
    reference_strain_rate : float
        eps_dot_0 (1/s); eps_dot* = eps_dot / eps_dot_0.
    melting_temperature, room_temperature : float
        T_m and T_r (K); T* = (T - T_r) / (T_m - T_r).
    """

    a: float
    b: float
    n: float
    c: float
    m: float
    reference_strain_rate: float = 1.0
    melting_temperature: float = 1793.0
    room_temperature: float = ROOM_TEMPERATURE

    def __post_init__(self):
        _non_negative("johnson_cook.a", self.a)
        _non_negative("johnson_cook.b", self.b)
        if self.a + self.b <= 0.0:
            raise ValueError("johnson_cook.a + johnson_cook.b must be positive")
        _non_negative("johnson_cook.n", self.n)
        _non_negative("johnson_cook.c", self.c)
        _positive("johnson_cook.m", self.m)
        _positive("johnson_cook.reference_strain_rate", self.reference_strain_rate)
        _positive("johnson_cook.room_temperature", self.room_temperature)
        if _positive("johnson_cook.melting_temperature", self.melting_temperature) <= float(
            self.room_temperature
        ):
            raise ValueError(
                "johnson_cook.melting_temperature must exceed room_temperature "
                f"({self.melting_temperature!r} <= {self.room_temperature!r})"
            )


@dataclass(frozen=True)
class JohnsonCookFailure:
    """Johnson-Cook failure strain, eqs. 23-24 of the paper [JC1985]_.

    ``eps_f = max(efmin, [D1 + D2 exp(D3 s)][1 + D4 ln eps_dot*][1 + D5 T*])`` with the stress
    triaxiality ``s = sigma_m / sigma_eq`` (positive in tension) capped at ``triaxiality_cap``.

    Parameters
    ----------
    d1, d2, d3, d4, d5 : float
        Johnson-Cook failure constants (-). ``D2 D3 <= 0`` is required: the failure strain must
        not rise with tensile triaxiality.
    triaxiality_cap : float
        Triaxiality above which eq. 24 (the value at the cap) is used; 1.5 in the paper.
    efmin : float
        Lower bound of the failure strain (-), the EFMIN of common codes; must make the failure
        strain positive for every triaxiality in [-1/3, cap].
    """

    d1: float
    d2: float
    d3: float
    d4: float
    d5: float
    triaxiality_cap: float = 1.5
    efmin: float = 0.0

    def __post_init__(self):
        for k in ("d1", "d2", "d3", "d4", "d5"):
            _finite(f"jc_failure.{k}", getattr(self, k))
        _positive("jc_failure.triaxiality_cap", self.triaxiality_cap)
        _non_negative("jc_failure.efmin", self.efmin)
        if self.d2 * self.d3 > 0.0:
            raise ValueError(
                "jc_failure.d3 has the sign of d2: the failure strain would rise with tensile "
                f"triaxiality (d2={self.d2!r}, d3={self.d3!r}); published sets have d2 d3 < 0"
            )
        s = np.linspace(-1.0 / 3.0, self.triaxiality_cap, 201)
        eps_f = np.maximum(self.efmin, self.d1 + self.d2 * np.exp(self.d3 * s))
        if np.min(eps_f) <= 0.0:
            bad = float(s[np.argmin(eps_f)])
            raise ValueError(
                f"jc_failure gives a failure strain <= 0 at triaxiality {bad:.3g} "
                "(d1 + d2 exp(d3 s)); raise jc_failure.efmin or correct d1..d3"
            )
        if 1.0 + self.d5 <= 0.0:
            raise ValueError(f"jc_failure.d5 must exceed -1, got {self.d5!r}")


@dataclass(frozen=True)
class MieGruneisen:
    """Mie-Grueneisen EOS on the linear Us-up Hugoniot, ``gamma rho = gamma0 rho0``.

    Parameters
    ----------
    c0 : float
        Bulk sound speed (m/s), intercept of ``Us = c0 + s up``.
    s : float
        Slope of the Us-up line (-).
    gamma0 : float
        Grueneisen coefficient at the reference density (-).
    """

    c0: float
    s: float
    gamma0: float

    def __post_init__(self):
        _positive("eos.c0", self.c0)
        _non_negative("eos.s", self.s)
        _non_negative("eos.gamma0", self.gamma0)


@dataclass(frozen=True)
class JohnsonHolmquist2:
    """Johnson-Holmquist 2 ceramic model [JH1994]_ (paper eqs. 25-35).

    Parameters
    ----------
    a, b, c, m, n : float
        Intact coefficient A, fractured coefficient B, strain-rate coefficient C, fractured
        exponent M and intact exponent N (-).
    tensile_strength : float
        Maximum hydrostatic tension T (Pa, positive).
    sfmax, simax : float
        Caps of the normalised fractured and intact strengths (-); ``inf`` for none.
    hel, phel : float
        Hugoniot elastic limit and the pressure there (Pa). ``phel`` normalises pressure,
        ``sigma_hel = 1.5 (hel - phel)`` normalises strength.
    beta : float
        Fraction of the elastic energy lost to damage that turns into bulking pressure (0..1).
    d1, d2 : float
        Damage constants of ``eps_f = D1 (P* + T*)^D2`` (eq. 32).
    k1, k2, k3 : float
        Polynomial EOS constants (Pa), eqs. 33-34.
    efmin, efmax : float
        Bounds of the plastic strain to fracture (-), EFMIN/EFMAX of the Abaqus input.
    fs : float
        Erosion criterion FS of the Abaqus input (element deletion); stored for reference only,
        the SPH kernels never delete points.
    reference_strain_rate : float
        eps_dot_0 (1/s).
    """

    a: float
    b: float
    c: float
    m: float
    n: float
    tensile_strength: float
    sfmax: float
    hel: float
    phel: float
    beta: float
    d1: float
    d2: float
    k1: float
    k2: float
    k3: float
    simax: float = math.inf
    efmin: float = 0.0
    efmax: float = math.inf
    fs: float = 0.0
    reference_strain_rate: float = 1.0

    def __post_init__(self):
        _positive("jh2.a", self.a)
        _non_negative("jh2.b", self.b)
        _non_negative("jh2.c", self.c)
        _positive("jh2.m", self.m)
        _positive("jh2.n", self.n)
        _non_negative("jh2.tensile_strength", self.tensile_strength)
        _positive("jh2.sfmax", self.sfmax if math.isfinite(self.sfmax) else 1.0)
        _positive("jh2.simax", self.simax if math.isfinite(self.simax) else 1.0)
        _positive("jh2.hel", self.hel)
        _positive("jh2.phel", self.phel)
        if self.phel >= self.hel:
            raise ValueError(f"jh2.phel must be below jh2.hel ({self.phel!r} >= {self.hel!r})")
        b = _non_negative("jh2.beta", self.beta)
        if b > 1.0:
            raise ValueError(f"jh2.beta must lie in [0, 1], got {b!r}")
        _positive("jh2.d1", self.d1)
        _non_negative("jh2.d2", self.d2)
        _positive("jh2.k1", self.k1)
        _finite("jh2.k2", self.k2)
        _finite("jh2.k3", self.k3)
        _non_negative("jh2.efmin", self.efmin)
        if not float(self.efmax) > float(self.efmin):
            raise ValueError(f"jh2.efmax must exceed jh2.efmin ({self.efmax!r})")
        _finite("jh2.fs", self.fs)
        _positive("jh2.reference_strain_rate", self.reference_strain_rate)
        mu = np.linspace(0.0, 0.5, 501)
        slope = self.k1 + 2.0 * self.k2 * mu + 3.0 * self.k3 * mu**2
        if np.min(slope) <= 0.0:
            raise ValueError(
                "jh2.k1..k3 give dP/dmu <= 0 for some compression mu in [0, 0.5] "
                f"(at mu = {float(mu[np.argmin(slope)]):.3g}): the EOS would be unstable"
            )

    @property
    def sigma_hel(self) -> float:
        """Equivalent stress at the HEL, ``1.5 (HEL - PHEL)`` (Pa)."""
        return 1.5 * (self.hel - self.phel)


@dataclass(frozen=True)
class Material:
    """One material: density, moduli, thermal and failure data, model constants and source.

    Parameters
    ----------
    name : str
        Library name (see :func:`solver.materials.material_names`).
    kind : {"metal", "ceramic"}
        ``"metal"`` needs ``johnson_cook``, ``jc_failure`` and ``eos``; ``"ceramic"`` needs
        ``jh2``.
    density : float
        Reference density rho0 (kg/m^3).
    shear_modulus : float
        G (Pa).
    specific_heat : float
        c_p (J/kg/K), for the plastic heating ``dT = chi w_p / c_p``.
    source : str
        Where every number comes from, and every correction made to it.
    ultimate_strength : float
        Ultimate tensile strength (Pa); nan for ceramics.
    failure_strain : float
        Elongation at break (fraction, e.g. 0.17); nan for ceramics. Used by the analytical
        models, not by the kernels (which use ``jc_failure``).
    taylor_quinney : float
        Fraction chi of plastic work converted to heat (-).
    spall_pressure : float
        Hydrostatic tension (Pa, positive) that fails an intact metal point outright; ``inf``
        (default) leaves spall to the Johnson-Cook failure model.
    erosion_strain : float
        Equivalent plastic strain (-) at which a point is eroded: the SPH solver takes it out of
        every interaction and lets it fly on as a free mass point with its mass, momentum and
        energy (AUTODYN's "erode on plastic strain" with the inertia of the eroded material
        retained; docs/numerics_failure.md). ``inf`` (default): no erosion.
    """

    name: str
    kind: str
    density: float
    shear_modulus: float
    specific_heat: float
    source: str
    ultimate_strength: float = math.nan
    failure_strain: float = math.nan
    johnson_cook: JohnsonCookStrength | None = None
    jc_failure: JohnsonCookFailure | None = None
    eos: MieGruneisen | None = None
    jh2: JohnsonHolmquist2 | None = None
    taylor_quinney: float = TAYLOR_QUINNEY
    spall_pressure: float = math.inf
    erosion_strain: float = math.inf

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError("name must be a non-empty string")
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        _positive("density", self.density)
        _positive("shear_modulus", self.shear_modulus)
        _positive("specific_heat", self.specific_heat)
        if not isinstance(self.source, str) or not self.source.strip():
            raise ValueError("source must name where the constants come from")
        for k in ("ultimate_strength", "failure_strain"):
            v = float(getattr(self, k))
            if not math.isnan(v) and not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{k} must be positive (or nan when unknown), got {v!r}")
        tq = _non_negative("taylor_quinney", self.taylor_quinney)
        if tq > 1.0:
            raise ValueError(f"taylor_quinney must lie in [0, 1], got {tq!r}")
        if not float(self.spall_pressure) > 0.0:
            raise ValueError(f"spall_pressure must be positive (inf = off), got "
                             f"{self.spall_pressure!r}")
        if not float(self.erosion_strain) > 0.0:
            raise ValueError(f"erosion_strain must be positive (inf = off), got "
                             f"{self.erosion_strain!r}")
        if self.kind == "metal":
            for k, t in (("johnson_cook", JohnsonCookStrength), ("jc_failure", JohnsonCookFailure),
                         ("eos", MieGruneisen)):
                if not isinstance(getattr(self, k), t):
                    raise ValueError(f"a metal needs {k} ({t.__name__})")
            if self.jh2 is not None:
                raise ValueError("a metal takes no jh2 parameters")
        else:
            if not isinstance(self.jh2, JohnsonHolmquist2):
                raise ValueError("a ceramic needs jh2 (JohnsonHolmquist2)")
            if any(getattr(self, k) is not None for k in ("johnson_cook", "jc_failure", "eos")):
                raise ValueError("a ceramic takes no johnson_cook, jc_failure or eos parameters")

    @property
    def bulk_modulus(self) -> float:
        """Reference bulk modulus (Pa): ``rho0 c0^2`` (metal) or ``K1`` (ceramic)."""
        if self.kind == "metal":
            return self.density * self.eos.c0**2
        return self.jh2.k1

    @property
    def poisson_ratio(self) -> float:
        """Poisson's ratio implied by the bulk and shear moduli (-)."""
        k, g = self.bulk_modulus, self.shear_modulus
        return (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g))

    @property
    def youngs_modulus(self) -> float:
        """Young's modulus implied by the bulk and shear moduli (Pa)."""
        k, g = self.bulk_modulus, self.shear_modulus
        return 9.0 * k * g / (3.0 * k + g)

    @property
    def longitudinal_wave_speed(self) -> float:
        """Elastic longitudinal wave speed ``sqrt((K + 4/3 G)/rho0)`` (m/s)."""
        return math.sqrt((self.bulk_modulus + 4.0 / 3.0 * self.shear_modulus) / self.density)
