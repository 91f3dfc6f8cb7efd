"""Analytical penetration models for ceramic/metal targets (the paper's sections 3 and 5).

All functions are vectorised over the impact velocity ``v0`` and work in SI units.

Models (:data:`MODELS`)
-----------------------
``"florence"``
    Florence's cone radius in the angle form of eq. (4), ``a = a_p + 2 h1 tan(theta)``, with the
    velocity-dependent half-angle theta of eq. (5) (Fellows). This is the form behind the paper's
    "Florence" columns: their ballistic limit grows with V0, which eq. (3) cannot do.
``"modified"``
    The paper's modified cone radius, eqs. (5)-(18) evaluated step by step (theta, beta, gamma,
    phi, then eq. (7)). See :func:`modified_cone_radius` for the geometry and the readings chosen
    where the printed equations are garbled.
``"florence-eq3"``
    Florence's original cone radius, eq. (3), ``a = a_p + 2 h1`` (a 63.4 deg half-angle, no
    velocity dependence).
``"consistent"``
    ``a = a_p + h1 tan(theta)``: eq. (4) counts Florence's factor 2 twice (his ``2 h1`` *is*
    ``h1 tan(63.4 deg)``), so this is the consistent generalisation of eq. (3) to another angle.
    Not in the paper; offered as a clearly labelled variant.

Every model then uses Florence's mass function eq. (19), his ballistic limit eq. (20) and the
Recht-Ipson residual velocity eqs. (36)-(37).

References
----------
.. [Florence1969] A. L. Florence, "Interaction of projectiles and composite armour, part II",
   Stanford Research Institute, AMMRC-CR-69-15, 1969.
.. [Fellows1999] N. A. Fellows, P. F. Barton, "Development of impact model for ceramic-faced
   semi-infinite armour", Int. J. Impact Eng. 22 (1999) 793-811.
.. [RechtIpson1963] R. F. Recht, T. W. Ipson, "Ballistic perforation dynamics", J. Appl. Mech. 30
   (1963) 384-390.
.. [Hetherington1992] J. G. Hetherington, "The optimization of two component composite armours",
   Int. J. Impact Eng. 12 (1992) 409-414.

Examples
--------
>>> from solver.analytic import paper_target, paper_projectile, evaluate
>>> r = evaluate("modified", paper_target(3.0, 7.0), paper_projectile(), [675.0])
>>> round(float(r.cone_radius[0]) * 1e3, 2)  # mm
14.55
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from solver.config import (
    PAPER_BACKING_MM,
    PAPER_CERAMIC_MM,
    PAPER_DIAMETER_MM,
    PAPER_LENGTH_MM,
)
from solver.materials.library import get_material  # reads data files; no numba

MODELS = ("florence", "modified", "florence-eq3", "consistent")
PAPER_MODELS = ("florence", "modified")

#: Florence's empirical factor in eq. (20) [Florence1969].
FLORENCE_FACTOR = 0.91

#: Eq. (5) [Fellows1999]: theta = (V - 220)/780 * 34 deg + 34 deg.
THETA_V_REF = 220.0  # m/s
THETA_V_SCALE = 780.0  # m/s
THETA_BASE = math.radians(34.0)

# Paper defaults. Densities, UTS and elongation: the material library's sets of the paper's
# tables 1-2 (solver/data/materials: SiC 3215 kg/m3, Al6061-T651 2703 kg/m3 with UTS 310 MPa and
# elongation 17 %, Steel4340 7850 kg/m3), read from there so that they are written in one place.
# Geometry: the case defaults of solver.config (PAPER_*). Projectile: steel 4340 cylinder
# 12.7 mm x 15 mm = 14.92 g; the
# paper's table 6 satisfies E = M_p (V0^2 - V_r^2)/2 with M_p = 0.0149 kg and it names no other
# projectile.
PAPER_CERAMIC_DENSITY = get_material("SiC").density
PAPER_BACKING_DENSITY = get_material("Al6061-T651").density
PAPER_BACKING_UTS = get_material("Al6061-T651").ultimate_strength
PAPER_BACKING_FAILURE_STRAIN = get_material("Al6061-T651").failure_strain
PAPER_PROJECTILE_DIAMETER = PAPER_DIAMETER_MM * 1e-3
PAPER_PROJECTILE_LENGTH = PAPER_LENGTH_MM * 1e-3
PAPER_PROJECTILE_DENSITY = get_material("Steel4340").density


def _positive(name: str, value: float, unit: str) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0 {unit}, got {value!r}")
    return value


@dataclass(frozen=True)
class Projectile:
    """A rigid cylindrical projectile.

    Parameters
    ----------
    diameter : float
        Diameter, m.
    mass : float
        Mass, kg.
    """

    diameter: float
    mass: float

    def __post_init__(self):
        _positive("projectile diameter", self.diameter, "m")
        _positive("projectile mass", self.mass, "kg")

    @classmethod
    def cylinder(cls, diameter: float, length: float, density: float) -> Projectile:
        """A solid cylinder of the given diameter (m), length (m) and density (kg/m3)."""
        _positive("projectile length", length, "m")
        _positive("projectile density", density, "kg/m3")
        _positive("projectile diameter", diameter, "m")
        return cls(diameter=diameter, mass=density * math.pi * diameter**2 / 4.0 * length)

    @property
    def radius(self) -> float:
        """Radius a_p, m."""
        return 0.5 * self.diameter


@dataclass(frozen=True)
class CeramicLayer:
    """The front (ceramic) layer: density (kg/m3) and thickness h1 (m)."""

    density: float
    thickness: float

    def __post_init__(self):
        _positive("ceramic density", self.density, "kg/m3")
        _positive("ceramic thickness", self.thickness, "m")


@dataclass(frozen=True)
class BackingLayer:
    """The backing (metal) layer.

    Parameters
    ----------
    density : float
        kg/m3.
    thickness : float
        h2, m.
    uts : float
        Ultimate tensile strength sigma_2, Pa.
    failure_strain : float
        Strain at failure eps_2 (elongation at break as a fraction).
    """

    density: float
    thickness: float
    uts: float
    failure_strain: float

    def __post_init__(self):
        _positive("backing density", self.density, "kg/m3")
        _positive("backing thickness", self.thickness, "m")
        _positive("backing UTS", self.uts, "Pa")
        _positive("backing failure strain", self.failure_strain, "(fraction)")


@dataclass(frozen=True)
class Target:
    """A two-layer target: ceramic in front of a metal backing."""

    ceramic: CeramicLayer
    backing: BackingLayer

    @property
    def total_thickness(self) -> float:
        """h1 + h2, m."""
        return self.ceramic.thickness + self.backing.thickness

    @property
    def areal_density(self) -> float:
        """rho1 h1 + rho2 h2, kg/m2."""
        return (
            self.ceramic.density * self.ceramic.thickness
            + self.backing.density * self.backing.thickness
        )

    def with_thicknesses(self, h1: float, h2: float) -> Target:
        """The same materials with other layer thicknesses (m)."""
        return Target(
            CeramicLayer(self.ceramic.density, h1),
            BackingLayer(self.backing.density, h2, self.backing.uts, self.backing.failure_strain),
        )


def paper_projectile() -> Projectile:
    """The steel 4340 cylinder, 12.7 mm x 15 mm (14.92 g)."""
    return Projectile.cylinder(
        PAPER_PROJECTILE_DIAMETER, PAPER_PROJECTILE_LENGTH, PAPER_PROJECTILE_DENSITY
    )


def paper_target(h1_mm: float = PAPER_CERAMIC_MM, h2_mm: float = PAPER_BACKING_MM) -> Target:
    """SiC on Al 6061-T651 with the paper's densities, UTS and elongation (tables 1-2)."""
    return Target(
        CeramicLayer(PAPER_CERAMIC_DENSITY, _positive("ceramic thickness", h1_mm, "mm") * 1e-3),
        BackingLayer(
            PAPER_BACKING_DENSITY,
            _positive("backing thickness", h2_mm, "mm") * 1e-3,
            PAPER_BACKING_UTS,
            PAPER_BACKING_FAILURE_STRAIN,
        ),
    )


def _velocities(v0) -> np.ndarray:
    v = np.atleast_1d(np.asarray(v0, dtype=float))
    if v.ndim != 1 or v.size == 0:
        raise ValueError("impact velocity v0 must be a number or a 1-D list of numbers (m/s)")
    if not np.all(np.isfinite(v)) or np.any(v <= 0.0):
        raise ValueError(f"impact velocity v0 must be finite and > 0 m/s, got {v.tolist()}")
    return v


def half_angle(v0) -> np.ndarray:
    """Cone half-angle theta (rad) of eq. (5) [Fellows1999].

    ``theta = (V - 220)/780 * 34 pi/180 + 34 pi/180``; the paper's "pi is in degrees" means the
    34 is in degrees. theta must lie in (0, 90 deg), which holds for 0 < V < 1504.7 m/s.

    Raises
    ------
    ValueError
        If a velocity gives theta outside (0, 90 deg): no cone exists.
    """
    v = _velocities(v0)
    theta = (v - THETA_V_REF) / THETA_V_SCALE * THETA_BASE + THETA_BASE
    if np.any(theta >= 0.5 * math.pi):
        v_max = THETA_V_REF + THETA_V_SCALE * (0.5 * math.pi - THETA_BASE) / THETA_BASE
        raise ValueError(
            f"impact velocity v0 must be < {v_max:.1f} m/s: eq. (5) gives a cone half-angle "
            f">= 90 deg for v0 = {v[theta >= 0.5 * math.pi].tolist()}"
        )
    return theta


def florence_eq3_cone_radius(a_p: float, h1: float, v0) -> np.ndarray:
    """Eq. (3): ``a = a_p + 2 h1`` (m), the same for every velocity."""
    return np.full(_velocities(v0).shape, a_p + 2.0 * h1)


def florence_cone_radius(a_p: float, h1: float, v0) -> np.ndarray:
    """Eq. (4): ``a = a_p + 2 h1 tan(theta)`` (m) with theta of eq. (5)."""
    return a_p + 2.0 * h1 * np.tan(half_angle(v0))


def consistent_cone_radius(a_p: float, h1: float, v0) -> np.ndarray:
    """``a = a_p + h1 tan(theta)`` (m): eq. (3) generalised to the half-angle of eq. (5)."""
    return a_p + h1 * np.tan(half_angle(v0))


@dataclass(frozen=True)
class ModifiedGeometry:
    """The intermediate angles of the modified model (rad), arrays over v0."""

    theta: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    phi: np.ndarray
    cone_radius: np.ndarray


def modified_geometry(a_p: float, h1: float, h2: float, v0) -> ModifiedGeometry:
    """The modified model's construction, eqs. (5)-(18), step by step.

    Geometry (figures 3-5): the projectile of radius a_p sits on the front face; the axis points
    into the target. The ray from the impact centre to the point (a_p, h1) on the ceramic's back
    face makes the angle beta with the axis (eq. 9, ``tan beta = a_p/h1``); the ray to
    (a_p, h2) makes the angle phi (eq. 6, ``a_p = h2 tan phi``); gamma is the angle between the
    two rays.

    Steps and the readings chosen where the OCR is garbled:

    1. theta from eq. (5); ``d = h1 tan(theta)`` (eq. 8).
    2. Eq. (11) read as ``beta = atan(sqrt((tan 2theta - 2 tan theta) a_p^2 / (d^2 tan 2theta)))``.
       Since ``(tan 2theta - 2 tan theta)/tan 2theta = tan^2 theta``, this is eq. (10)
       ``tan beta = a_p tan theta / d``, and with eq. (8) eq. (9). The ratio is evaluated as
       ``1 - 2 tan(theta) cos(2theta)/sin(2theta)``, which is finite at theta = 45 deg where
       tan 2theta is not (v0 = 472 m/s).
    3. Eq. (15), the law of cosines in the triangle with sides ``sqrt(a_p^2 + h1^2)``,
       ``sqrt(a_p^2 + h2^2)`` and ``|h1 - h2|`` (the printed "2 sqrt(...)" is "- 2 sqrt(...)";
       the printed result is this reading):
       ``gamma = acos((a_p^2 + h1 h2) / sqrt((a_p^2 + h1^2)(a_p^2 + h2^2)))``.
    4. phi = beta - gamma if h1 < h2 (eq. 14), beta + gamma if h1 > h2 (eq. 18); at h1 = h2
       gamma = 0 and both give phi = beta, so there is no jump.
    5. Eq. (7): ``a = h2 tan(phi) + 2 h1 tan(theta)``.

    With these readings phi = atan(a_p/h2) in both branches, so ``h2 tan(phi) = a_p`` (eq. 6)
    and the modified radius equals eq. (4) identically; ``tests/analytic`` shows it. The paper's
    small differences between its two models cannot come from eqs. (5)-(18) as printed.
    """
    a_p = _positive("projectile radius", a_p, "m")
    h1 = _positive("ceramic thickness", h1, "m")
    h2 = _positive("backing thickness", h2, "m")
    theta = half_angle(v0)
    d = h1 * np.tan(theta)  # eq. (8)
    tan2_ratio = 1.0 - 2.0 * np.tan(theta) * np.cos(2 * theta) / np.sin(2 * theta)  # eq. (11)
    beta = np.arctan(np.sqrt(tan2_ratio * a_p**2 / d**2))  # eq. (11), = atan(a_p/h1), eq. (9)
    cos_gamma = (a_p**2 + h1 * h2) / math.sqrt((a_p**2 + h1**2) * (a_p**2 + h2**2))  # eq. (15)
    gamma = math.acos(min(1.0, cos_gamma))
    if h1 < h2:
        phi = beta - gamma  # eq. (14)
    else:
        phi = beta + gamma  # eq. (18); h1 = h2 gives gamma = 0
    if np.any(phi <= 0.0) or np.any(phi >= 0.5 * math.pi):
        raise ValueError("no modified-model cone: the angle phi falls outside (0, 90 deg)")
    cone = h2 * np.tan(phi) + 2.0 * h1 * np.tan(theta)  # eq. (7)
    gamma_arr = np.full(theta.shape, gamma)
    return ModifiedGeometry(theta=theta, beta=beta, gamma=gamma_arr, phi=phi, cone_radius=cone)


def modified_cone_radius(a_p: float, h1: float, h2: float, v0) -> np.ndarray:
    """Cone radius (m) of the modified model, eq. (7); see :func:`modified_geometry`."""
    return modified_geometry(a_p, h1, h2, v0).cone_radius


def cone_radius(model: str, target: Target, projectile: Projectile, v0) -> np.ndarray:
    """Cone radius a (m) at the ceramic's back face for one of :data:`MODELS`."""
    a_p, h1 = projectile.radius, target.ceramic.thickness
    if model == "florence":
        return florence_cone_radius(a_p, h1, v0)
    if model == "modified":
        return modified_cone_radius(a_p, h1, target.backing.thickness, v0)
    if model == "florence-eq3":
        return florence_eq3_cone_radius(a_p, h1, v0)
    if model == "consistent":
        return consistent_cone_radius(a_p, h1, v0)
    raise ValueError(f"model must be one of {', '.join(MODELS)}; got {model!r}")


def mass_function(a, target: Target, projectile: Projectile) -> np.ndarray:
    """Florence's mass function f(a), eq. (19), in 1/m^2.

    ``f(a) = M_p / ([M_p + (rho1 h1 + rho2 h2) pi a^2] pi a^2)``.
    """
    area = math.pi * np.asarray(a, dtype=float) ** 2
    m_p = projectile.mass
    return m_p / ((m_p + target.areal_density * area) * area)


def ballistic_limit_from_radius(a, target: Target, projectile: Projectile) -> np.ndarray:
    """Florence's ballistic limit, eq. (20), m/s.

    ``V_bl = sqrt(eps2 sigma2 h2 / (0.91 M_p f(a)))``.
    """
    b = target.backing
    f = mass_function(a, target, projectile)
    return np.sqrt(b.failure_strain * b.uts * b.thickness / (FLORENCE_FACTOR * projectile.mass * f))


def plug_mass(a, target: Target) -> np.ndarray:
    """Mass (kg) of the ceramic cone and backing plug set in motion, ``(rho1 h1 + rho2 h2) pi a^2``.

    This is the target mass in Florence's mass function eq. (19).
    """
    return target.areal_density * math.pi * np.asarray(a, dtype=float) ** 2


def residual_velocity(v0, v_bl, mass_ratio=1.0) -> np.ndarray:
    """Recht-Ipson residual velocity, eqs. (36)-(37), m/s.

    ``V_r = mass_ratio * sqrt(V0^2 - V_bl^2)`` above the ballistic limit and exactly 0 at or below
    it. ``mass_ratio = 1`` is the paper's form; ``M_p/(M_p + m_plug)`` is the momentum form
    [RechtIpson1963] in which the projectile shares its momentum with the plug it pushes out.
    """
    v0 = np.asarray(v0, dtype=float)
    v_bl = np.asarray(v_bl, dtype=float)
    excess = np.clip(v0**2 - v_bl**2, 0.0, None)
    return np.where(v0 > v_bl, np.asarray(mass_ratio) * np.sqrt(excess), 0.0)


def absorbed_energy(mass: float, v0, v_r) -> np.ndarray:
    """Energy taken from the projectile, ``M_p (V0^2 - V_r^2)/2`` (J), eq. (36)."""
    return 0.5 * mass * (np.asarray(v0, dtype=float) ** 2 - np.asarray(v_r, dtype=float) ** 2)


@dataclass(frozen=True)
class ModelResult:
    """One model evaluated over impact velocities (SI arrays, one entry per v0)."""

    model: str
    v0: np.ndarray
    theta: np.ndarray
    cone_radius: np.ndarray
    v_bl: np.ndarray
    v_r: np.ndarray
    e_abs: np.ndarray
    momentum: bool = False

    def records(self) -> list[dict]:
        """One dict per velocity with edge units: the keys of ``analytic --json``."""
        return [
            {
                "model": self.model,
                "v0": float(self.v0[i]),
                "theta_deg": float(math.degrees(self.theta[i])),
                "cone_radius_mm": float(self.cone_radius[i] * 1e3),
                "v_bl": float(self.v_bl[i]),
                "v_r": float(self.v_r[i]),
                "e_abs_j": float(self.e_abs[i]),
            }
            for i in range(self.v0.size)
        ]


def evaluate(
    model: str, target: Target, projectile: Projectile, v0, momentum: bool = False
) -> ModelResult:
    """Cone radius, ballistic limit, residual velocity and absorbed energy for each v0.

    Parameters
    ----------
    model : str
        One of :data:`MODELS`.
    target, projectile
        The typed inputs (SI).
    v0 : float or array_like
        Impact velocities, m/s.
    momentum : bool
        Use the momentum form of Recht-Ipson (plug mass shares the momentum); see
        :func:`residual_velocity`.
    """
    v = _velocities(v0)
    a = cone_radius(model, target, projectile, v)
    v_bl = ballistic_limit_from_radius(a, target, projectile)
    ratio = projectile.mass / (projectile.mass + plug_mass(a, target)) if momentum else 1.0
    v_r = residual_velocity(v, v_bl, ratio)
    return ModelResult(
        model=model,
        v0=v,
        theta=half_angle(v) if model != "florence-eq3" else np.full(v.shape, math.atan(2.0)),
        cone_radius=a,
        v_bl=v_bl,
        v_r=v_r,
        e_abs=absorbed_energy(projectile.mass, v, v_r),
        momentum=momentum,
    )


@dataclass(frozen=True)
class DesignSweep:
    """V_bl over the ceramic thickness under one constraint (SI arrays)."""

    constraint: str
    v0: float
    h1: np.ndarray
    h2: np.ndarray
    v_bl: dict[str, np.ndarray] = field(default_factory=dict)
    optimum: dict[str, tuple[float, float, float]] = field(default_factory=dict)


def design_sweep(
    target: Target,
    projectile: Projectile,
    constraint: str = "thickness",
    v0: float = 675.0,
    h1: Sequence[float] | np.ndarray | None = None,
    models: Sequence[str] = PAPER_MODELS,
) -> DesignSweep:
    """Ballistic limit against ceramic thickness at fixed total thickness or areal density.

    The question of [Hetherington1992]: how to split a given thickness (``constraint =
    "thickness"``, h2 = H - h1) or a given areal density (``"areal_density"``,
    h2 = (rho1 h1 + rho2 h2 of ``target`` - rho1 h1)/rho2) between ceramic and backing. The
    cone half-angle of eq. (5) depends on the impact speed: ``v0`` (m/s) sets it.

    Returns
    -------
    DesignSweep
        ``h1``, ``h2`` (m), ``v_bl[model]`` (m/s) on the grid and ``optimum[model] = (h1, h2,
        v_bl)`` at the largest V_bl (the grid's best point refined by a bounded Brent search).
    """
    if constraint == "thickness":
        total = target.total_thickness
        h1_max = total
    elif constraint == "areal_density":
        total = target.areal_density
        h1_max = total / target.ceramic.density
    else:
        raise ValueError(f"constraint must be 'thickness' or 'areal_density', got {constraint!r}")
    if h1 is None:
        h1 = np.linspace(0.02, 0.98, 97) * h1_max
    h1 = np.asarray(h1, dtype=float)
    if np.any(h1 <= 0.0) or np.any(h1 >= h1_max):
        raise ValueError(
            f"ceramic thickness h1 must lie in (0, {h1_max * 1e3:.3f}) mm under the {constraint} "
            "constraint"
        )
    if constraint == "thickness":
        h2 = total - h1
    else:
        h2 = (total - target.ceramic.density * h1) / target.backing.density
    def backing(h1_value):
        if constraint == "thickness":
            return total - h1_value
        return (total - target.ceramic.density * h1_value) / target.backing.density

    from scipy.optimize import minimize_scalar  # deferred: keeps `import solver.analytic` light

    sweep = DesignSweep(constraint=constraint, v0=float(v0), h1=h1, h2=h2)
    for model in models:

        def v_bl_at(h1_value, model=model):
            layers = target.with_thicknesses(h1_value, backing(h1_value))
            return evaluate(model, layers, projectile, [v0]).v_bl[0]

        v_bl = np.array([v_bl_at(a) for a in h1])
        sweep.v_bl[model] = v_bl
        # refine the grid's best point between its neighbours (bounded Brent search)
        best = int(np.argmax(v_bl))
        lo, hi = h1[max(best - 1, 0)], h1[min(best + 1, h1.size - 1)]
        h1_opt, v_opt = float(h1[best]), float(v_bl[best])
        if hi > lo:
            res = minimize_scalar(lambda x: -v_bl_at(x), bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-9})
            if -res.fun > v_opt:
                h1_opt, v_opt = float(res.x), float(-res.fun)
        sweep.optimum[model] = (h1_opt, float(backing(h1_opt)), v_opt)
    return sweep
