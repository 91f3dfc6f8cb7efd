"""Single-point drivers: one material point under a prescribed constant strain rate.

Like a one-element test in a commercial code, each driver imposes a constant velocity
gradient on one point and calls :func:`solver.materials.update_points` with N = 1 every step,
so it exercises exactly the kernel the SPH solver runs. The density follows the imposed
volumetric rate exactly (``rho = rho0 exp(-tr(D) t)``) and the specific internal energy is
integrated as the solver does, ``de = sigma:D dt / rho``.

Strains are logarithmic; the impact axis z is the uniaxial-strain direction. Negative strain
means compression; stress is positive in tension, pressure positive in compression.

Examples
--------
>>> from solver.materials.drivers import uniaxial_strain
>>> h = uniaxial_strain("SiC", final_strain=-0.03, strain_rate=1e5, n_steps=300)
>>> bool(h.axial_stress.min() < -11e9)   # beyond the HEL of 11.7 GPa
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver.materials import slots as sl
from solver.materials.library import get_material
from solver.materials.pack import pack_row
from solver.materials.params import Material
from solver.materials.state import Deformation, MaterialResponse, MaterialState
from solver.materials.strength import von_mises
from solver.materials.update import update_points


@dataclass(frozen=True)
class PointHistory:
    """Histories of one driven point, index 0 the initial state (arrays of length n_steps+1).

    Attributes
    ----------
    material : str
        Material name.
    loading : str
        ``"uniaxial_strain"``, ``"pure_shear"`` or ``"hydrostatic"``.
    time : ndarray
        Time (s).
    strain : ndarray
        The driving strain: axial log strain, engineering shear strain or volumetric log
        strain (-).
    stress : ndarray (n, 6)
        Cauchy stress ``-p I + S`` (Pa).
    pressure, von_mises, eps_p, damage, temperature, density, energy, dp_bulk, sound_speed,
    plastic_work : ndarray
        Pressure (Pa), von Mises stress (Pa), equivalent plastic strain (-), damage (-),
        temperature (K), density (kg/m^3), specific internal energy (J/kg), JH-2 bulking
        pressure (Pa), sound speed (m/s) and cumulative specific plastic work (J/kg).
    """

    material: str
    loading: str
    time: np.ndarray
    strain: np.ndarray
    stress: np.ndarray
    pressure: np.ndarray
    von_mises: np.ndarray
    eps_p: np.ndarray
    damage: np.ndarray
    temperature: np.ndarray
    density: np.ndarray
    energy: np.ndarray
    dp_bulk: np.ndarray
    sound_speed: np.ndarray
    plastic_work: np.ndarray

    @property
    def axial_stress(self) -> np.ndarray:
        """sigma_zz (Pa), the uniaxial-strain axis."""
        return self.stress[:, 2]

    @property
    def shear_stress(self) -> np.ndarray:
        """sigma_xy (Pa), the pure-shear component."""
        return self.stress[:, 3]

    @property
    def mu(self) -> np.ndarray:
        """Compression ``rho/rho0 - 1`` (-)."""
        return self.density / self.density[0] - 1.0


def _resolve(material, params):
    if isinstance(material, str):
        material = get_material(material)
    if not isinstance(material, Material):
        raise ValueError(f"expected a Material or a name, got {type(material).__name__}")
    row = pack_row(material) if params is None else np.asarray(params, dtype=np.float64)
    if row.shape != (sl.NPARAM,):
        raise ValueError(f"params must be one packed row of {sl.NPARAM} values")
    return material, row


def _check(n_steps, rate, strain):
    if int(n_steps) < 1:
        raise ValueError(f"n_steps must be at least 1, got {n_steps!r}")
    if not (math.isfinite(rate) and rate > 0.0):
        raise ValueError(f"strain rate must be positive, got {rate!r}")
    if not (math.isfinite(strain) and strain != 0.0):
        raise ValueError(f"final strain must be a non-zero number, got {strain!r}")


def drive(material: Material | str, rate_tensor, spin, duration: float, n_steps: int,
          loading: str, strain_of_time, temperature: float | None = None,
          params: np.ndarray | None = None) -> PointHistory:
    """Drive one point with a constant strain rate D (6,) and spin W (3,) for ``duration`` s.

    ``strain_of_time(t)`` gives the driving strain recorded in the history. ``params``
    replaces the packed row of the material (to test a modified set).
    """
    material, row = _resolve(material, params)
    n = int(n_steps)
    dt = float(duration) / n
    D = np.asarray(rate_tensor, dtype=np.float64).reshape(1, 6)
    W = np.asarray(spin, dtype=np.float64).reshape(1, 3)
    table = row.reshape(1, -1).copy()
    mid = np.zeros(1, dtype=np.int32)
    rho = np.array([row[sl.RHO0]])
    e = np.zeros(1)
    S = np.zeros((1, 6))
    eps_p = np.zeros(1)
    dmg = np.zeros(1)
    temp = np.array([row[sl.T_ROOM] if temperature is None else float(temperature)])
    dpb = np.zeros(1)
    p = np.zeros(1)
    c = np.zeros(1)
    wp = np.zeros(1)
    state = MaterialState(rho, e, S, eps_p, dmg, temp, dpb)
    deformation = Deformation(D, W)
    response = MaterialResponse(p, c, wp)
    trd = D[0, 0] + D[0, 1] + D[0, 2]
    out = {k: np.zeros(n + 1) for k in ("p", "q", "ep", "d", "T", "rho", "e", "dp", "c", "wp")}
    stress = np.zeros((n + 1, 6))
    out["rho"][0] = rho[0]
    out["T"][0] = temp[0]
    out["c"][0] = material.longitudinal_wave_speed
    total_wp = 0.0
    for k in range(1, n + 1):
        rho[0] = row[sl.RHO0] * math.exp(-trd * k * dt)
        update_points(table, mid, state, deformation, dt, response)
        s = S[0]
        power = -p[0] * trd + (s[0] * D[0, 0] + s[1] * D[0, 1] + s[2] * D[0, 2]
                               + 2.0 * (s[3] * D[0, 3] + s[4] * D[0, 4] + s[5] * D[0, 5]))
        e[0] += dt * power / rho[0]
        total_wp += wp[0]
        stress[k, :] = s
        stress[k, :3] -= p[0]
        out["p"][k] = p[0]
        out["q"][k] = von_mises(s[0], s[1], s[2], s[3], s[4], s[5])
        out["ep"][k] = eps_p[0]
        out["d"][k] = dmg[0]
        out["T"][k] = temp[0]
        out["rho"][k] = rho[0]
        out["e"][k] = e[0]
        out["dp"][k] = dpb[0]
        out["c"][k] = c[0]
        out["wp"][k] = total_wp
    t = np.arange(n + 1) * dt
    return PointHistory(
        material=material.name, loading=loading, time=t, strain=strain_of_time(t),
        stress=stress, pressure=out["p"], von_mises=out["q"], eps_p=out["ep"],
        damage=out["d"], temperature=out["T"], density=out["rho"], energy=out["e"],
        dp_bulk=out["dp"], sound_speed=out["c"], plastic_work=out["wp"],
    )


def uniaxial_strain(material: Material | str, final_strain: float, strain_rate: float = 1e5,
                    n_steps: int = 1000, temperature: float | None = None,
                    params: np.ndarray | None = None) -> PointHistory:
    """Uniaxial strain along z (the plate-impact state) to ``final_strain``.

    Parameters
    ----------
    material : Material or str
        The material or its library name.
    final_strain : float
        Final axial log strain ``ln(l/l0)`` (-); negative = compression.
    strain_rate : float
        Magnitude of the axial strain rate (1/s).
    n_steps : int
        Number of equal steps.
    temperature : float, optional
        Initial temperature (K); default the set's room temperature.
    params : ndarray (NPARAM,), optional
        A modified packed row to use instead of the material's.
    """
    _check(n_steps, strain_rate, final_strain)
    sign = math.copysign(1.0, final_strain)
    rate = sign * strain_rate
    return drive(material, [0.0, 0.0, rate, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
                 abs(final_strain) / strain_rate, n_steps, "uniaxial_strain",
                 lambda t: rate * t, temperature, params)


@dataclass(frozen=True)
class ElasticLimit:
    """First yield of one point in uniaxial strain: the HEL as the kernel produces it.

    Attributes
    ----------
    material, kind : str
        Material name and kind.
    strain_rate : float
        Equivalent strain rate ``sqrt(2/3 D':D')`` of the loading (1/s), the rate the JH-2
        and Johnson-Cook rate terms see (the axial rate is 1.5 times it).
    hel : float
        Longitudinal stress ``-sigma_zz`` at the last step before plastic flow (Pa): the
        Hugoniot elastic limit of the kernel, exact to one load step below (``n_steps`` per
        run). The first plastic step is not used: its state already holds the return to the
        yield surface and, for a ceramic, the damage and bulking pressure of that step.
    pressure, von_mises : float
        Pressure and von Mises stress at that step (Pa).
    mu : float
        Compression ``rho/rho0 - 1`` there (-).
    reference : float
        What ``hel`` is to be compared with (Pa): the set's HEL for a ceramic; for a metal the
        elastic closed form ``Y (1 - nu)/(1 - 2 nu)`` with ``Y`` the Johnson-Cook stress at zero
        plastic strain, this rate and room temperature, and ``nu`` from ``K = rho0 c0^2`` and G.
    reference_kind : str
        ``"table"`` (ceramic) or ``"closed form"`` (metal).
    """

    material: str
    kind: str
    strain_rate: float
    hel: float
    pressure: float
    von_mises: float
    mu: float
    reference: float
    reference_kind: str


def uniaxial_strain_hel(material: Material | str, strain_rate: float = 1.0,
                        n_steps: int = 4000) -> ElasticLimit:
    """The Hugoniot elastic limit that the kernel gives: first yield in uniaxial strain.

    Drives one point in uniaxial strain (:func:`uniaxial_strain`) at the equivalent strain rate
    ``strain_rate`` to three times the elastic estimate of the yield strain in ``n_steps``
    equal steps and reports the last elastic state, the step before the first with plastic
    flow. For a JH-2 ceramic at ``strain_rate = eps_dot_0`` (rate term 1) a set that meets both
    consistency conditions of :mod:`solver.materials.derived` yields at its HEL, less the
    difference between the kernel's logarithmic strain and the ``mu/(1+mu)`` of the JH-2 HEL
    relation: 2.4 % of the HEL for SiC, where the deviator ``2 G ln(1+mu)`` runs 1.2 % ahead
    of ``2 G mu/(1+mu)`` at ``mu_HEL`` = 0.024 and first yield moves by about twice that.

    Parameters
    ----------
    material : Material or str
        The material or its library name.
    strain_rate : float
        Equivalent strain rate (1/s).
    n_steps : int
        Steps of the run (the result is exact to one step, 1/(3 n_steps) of the yield strain;
        at least 2).

    Raises
    ------
    ValueError
        If the point does not yield within the run (a bad set), or for a bad rate.
    """
    if isinstance(material, str):
        material = get_material(material)
    if not (math.isfinite(strain_rate) and strain_rate > 0.0):
        raise ValueError(f"strain rate must be positive, got {strain_rate!r}")
    if int(n_steps) < 2:
        raise ValueError(f"n_steps must be at least 2, got {n_steps!r}")
    g = material.shear_modulus
    if material.kind == "ceramic":
        reference, kind = material.jh2.hel, "table"
        # elastic estimate of the axial strain at the HEL (linear EOS)
        strain = reference / (material.jh2.k1 + 4.0 / 3.0 * g)
    else:
        jc, nu = material.johnson_cook, material.poisson_ratio
        ratio = strain_rate / jc.reference_strain_rate
        y = jc.a * (1.0 + jc.c * math.log(ratio) if ratio > 1.0 else 1.0)
        reference, kind = y * (1.0 - nu) / (1.0 - 2.0 * nu), "closed form"
        strain = y / (2.0 * g)  # the von Mises stress of uniaxial strain is 2 G |eps|
    h = uniaxial_strain(material, -3.0 * strain, 1.5 * strain_rate, n_steps)
    plastic = h.eps_p > 0.0
    if not plastic.any():
        raise ValueError(f"{material.name} does not yield in uniaxial strain up to a log "
                         f"strain of {-3.0 * strain:.3g}")
    k = int(np.argmax(plastic)) - 1  # the last elastic step (step 0 is the unloaded state)
    return ElasticLimit(material=material.name, kind=material.kind, strain_rate=strain_rate,
                        hel=float(-h.axial_stress[k]), pressure=float(h.pressure[k]),
                        von_mises=float(h.von_mises[k]), mu=float(h.mu[k]),
                        reference=float(reference), reference_kind=kind)


def pure_shear(material: Material | str, final_shear_strain: float, shear_rate: float = 1e5,
               n_steps: int = 1000, temperature: float | None = None,
               params: np.ndarray | None = None) -> PointHistory:
    """Irrotational pure shear in the xy plane (``D_xy = gamma_dot/2``, ``W = 0``).

    ``final_shear_strain`` is the engineering shear strain gamma (-); ``shear_rate`` its rate
    gamma_dot (1/s). The volume, and so the EOS pressure, stays constant.
    """
    _check(n_steps, shear_rate, final_shear_strain)
    rate = math.copysign(shear_rate, final_shear_strain)
    return drive(material, [0.0, 0.0, 0.0, 0.5 * rate, 0.0, 0.0], [0.0, 0.0, 0.0],
                 abs(final_shear_strain) / shear_rate, n_steps, "pure_shear",
                 lambda t: rate * t, temperature, params)


def hydrostatic(material: Material | str, final_volumetric_strain: float,
                strain_rate: float = 1e5, n_steps: int = 1000,
                temperature: float | None = None,
                params: np.ndarray | None = None) -> PointHistory:
    """Hydrostatic compression (negative strain) or tension (positive): ``D = eps_v_dot/3 I``.

    ``final_volumetric_strain`` is ``ln(V/V0)`` (-); ``strain_rate`` its rate (1/s).
    """
    _check(n_steps, strain_rate, final_volumetric_strain)
    rate = math.copysign(strain_rate, final_volumetric_strain)
    r3 = rate / 3.0
    return drive(material, [r3, r3, r3, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
                 abs(final_volumetric_strain) / strain_rate, n_steps, "hydrostatic",
                 lambda t: rate * t, temperature, params)


def plot_history(history: PointHistory, x: str = "strain", ax=None):
    """Plot stress, pressure, plastic strain and damage of a history (matplotlib).

    Parameters
    ----------
    history : PointHistory
        From one of the drivers.
    x : {"strain", "time"}
        The abscissa.
    ax : sequence of 3 matplotlib Axes, optional
        Where to draw; new figure otherwise.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True)
    else:
        fig = ax[0].figure
    xs = history.strain if x == "strain" else history.time * 1e6
    xl = {"uniaxial_strain": "axial log strain", "pure_shear": "shear strain gamma",
          "hydrostatic": "volumetric log strain"}[history.loading] if x == "strain" else "t (us)"
    main = {"uniaxial_strain": ("sigma_zz", history.axial_stress),
            "pure_shear": ("sigma_xy", history.shear_stress),
            "hydrostatic": ("sigma_zz", history.axial_stress)}[history.loading]
    ax[0].plot(xs, main[1] / 1e9, label=main[0])
    ax[0].plot(xs, history.pressure / 1e9, label="pressure")
    ax[0].plot(xs, history.von_mises / 1e9, label="von Mises")
    ax[0].set_ylabel("GPa")
    ax[0].legend()
    ax[1].plot(xs, history.eps_p)
    ax[1].set_ylabel("equivalent plastic strain")
    ax[2].plot(xs, history.damage)
    ax[2].set_ylabel("damage D")
    ax[2].set_ylim(-0.05, 1.05)
    for a in ax:
        a.set_xlabel(xl)
    fig.suptitle(f"{history.material}: {history.loading.replace('_', ' ')}")
    return fig
