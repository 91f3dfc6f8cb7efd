"""A small elastic material (Hooke deviatoric + Mie-Grueneisen EOS), for tests of the SPH core.

It has the signature of ``solver.materials.update_points`` so the solver can be tested without
the full material library; the production runs use :mod:`solver.materials`. No strength limit,
no damage, no plastic work. The formulas are the library's: the Mie-Grueneisen pressure and
sound speed of :mod:`solver.materials.eos` (linear Us-up Hugoniot reference, Gamma rho =
Gamma0 rho0; Steinberg 1996, "Equation of state and strength properties of selected
materials", LLNL UCRL-MA-106439) and the trial deviator of
:func:`solver.materials.strength.elastic_trial` (Jaumann rate dS/dt = 2 G D' + W S - S W),
on a table packed in the library's slot layout (:mod:`solver.materials.slots`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from solver.materials import slots as sl
from solver.materials.eos import mie_gruneisen_bulk_sound_speed_sq, mie_gruneisen_pressure
from solver.materials.library import get_material
from solver.materials.strength import elastic_trial, store_deviatoric

#: floor of the squared bulk sound speed, as a fraction of rho0 c0^2 / rho (keeps the CFL step
#: finite for a fluid, G = 0, in deep tension); a choice of this test material
SOUND_SPEED_SQ_FLOOR = 0.01


@dataclass(frozen=True)
class ElasticMaterial:
    """Elastic solid with a Mie-Grueneisen EOS (SI units).

    Parameters
    ----------
    rho0 : float
        Reference density [kg/m^3].
    c0, s : float
        Linear Hugoniot Us = c0 + s up: bulk sound speed [m/s] and slope [-].
    gamma0 : float
        Grueneisen coefficient [-].
    shear_modulus : float
        G [Pa]; 0 makes a fluid (hydrodynamic) material.
    """

    rho0: float
    c0: float
    s: float = 0.0
    gamma0: float = 0.0
    shear_modulus: float = 0.0
    source: str = ""

    def __post_init__(self):
        if not (self.rho0 > 0 and self.c0 > 0):
            raise ValueError("rho0 and c0 must be positive")
        if self.shear_modulus < 0 or self.s < 0 or self.gamma0 < 0:
            raise ValueError("s, gamma0 and shear_modulus must be non-negative")

    @property
    def bulk_modulus(self) -> float:
        """K = rho0 c0^2 [Pa]."""
        return self.rho0 * self.c0**2

    @property
    def longitudinal_speed(self) -> float:
        """1D-strain (P-wave) speed sqrt((K + 4G/3)/rho0) [m/s]."""
        return math.sqrt((self.bulk_modulus + 4.0 * self.shear_modulus / 3.0) / self.rho0)

    @classmethod
    def from_material(cls, material, shear_modulus: float | None = None) -> ElasticMaterial:
        """The density and Mie-Grueneisen EOS of a library metal (:class:`~.params.Material`).

        ``shear_modulus`` (Pa) replaces the material's; 0 makes a fluid.
        """
        g = material.shear_modulus if shear_modulus is None else shear_modulus
        eos = material.eos
        return cls(material.density, eos.c0, eos.s, eos.gamma0, g,
                   f"{material.name} of the material library, G = {g / 1e9:g} GPa")


_AL6061 = get_material("Al6061-T651")  # rho0 2703, Steinberg (1996) Al 6061-T6 EOS
#: the library's Al 6061-T6 density and EOS as a fluid, and with G = 26 GPa, for tests
AL6061_HYDRO = ElasticMaterial.from_material(_AL6061, shear_modulus=0.0)
AL6061_ELASTIC = ElasticMaterial.from_material(_AL6061, shear_modulus=26.0e9)


def pack_elastic(materials: list[ElasticMaterial]) -> np.ndarray:
    """Parameter table (n_materials, NPARAM) in the library's slot layout; row k is id k.

    Only the slots this material uses are set: ``KIND`` (metal), ``RHO0``, ``SHEAR``, ``BULK``
    and the Mie-Grueneisen ``MG_C0``, ``MG_S``, ``MG_GAMMA0``.
    """
    table = np.zeros((len(materials), sl.NPARAM), dtype=np.float64)
    for row, mt in zip(table, materials, strict=True):
        row[sl.KIND] = sl.KIND_METAL
        row[sl.RHO0] = mt.rho0
        row[sl.SHEAR] = mt.shear_modulus
        row[sl.BULK] = mt.bulk_modulus
        row[sl.MG_C0] = mt.c0
        row[sl.MG_S] = mt.s
        row[sl.MG_GAMMA0] = mt.gamma0
    return table


@njit(cache=True, parallel=True, error_model="numpy")
def update_points(params, mat_id, state, deformation, dt, response):
    """Elastic update of all points (same signature as ``solver.materials.update_points``).

    Writes pressure and sound speed, a zero plastic work, and advances the deviatoric stress
    by the elastic trial; plastic strain, damage, temperature and bulking pressure are left
    as they are.
    """
    # the arrays are taken out of the tuples one by one before the prange loop: numba (0.68)
    # loses writes made through a named tuple inside a prange body (numba issues #5872,
    # #7135), and through arrays unpacked from one (``pressure, c, w = response``)
    density = state.density
    energy = state.energy
    S = state.deviatoric_stress
    strain_rate = deformation.strain_rate
    spin = deformation.spin
    pressure = response.pressure
    sound_speed = response.sound_speed
    plastic_work = response.plastic_work
    for i in prange(density.shape[0]):
        row = params[mat_id[i]]
        rho = density[i]
        e = energy[i]
        g = row[sl.SHEAR]
        c0 = row[sl.MG_C0]
        p = mie_gruneisen_pressure(row, rho, e)
        c2 = mie_gruneisen_bulk_sound_speed_sq(row, rho, e, p)
        floor = SOUND_SPEED_SQ_FLOOR * c0 * c0 * row[sl.RHO0] / rho
        pressure[i] = p
        sound_speed[i] = math.sqrt(max(c2, floor) + 4.0 * g / (3.0 * rho))
        plastic_work[i] = 0.0
        s0, s1, s2, s3, s4, s5, _ = elastic_trial(S, strain_rate, spin, i, g, dt)
        store_deviatoric(S, i, s0, s1, s2, s3, s4, s5)
