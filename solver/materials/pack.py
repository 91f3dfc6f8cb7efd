"""Packing materials into the float64 table the numba kernels read."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from solver.materials import slots as sl
from solver.materials.params import ROOM_TEMPERATURE, Material

#: stand-in for "no cap" in the packed table (finite, so no inf reaches a kernel)
NO_CAP = 1e30


def _cap(x: float) -> float:
    return NO_CAP if math.isinf(x) else float(x)


def pack_row(m: Material) -> np.ndarray:
    """One material as a row of ``NPARAM`` float64 values (layout: :mod:`~.slots`)."""
    row = np.zeros(sl.NPARAM, dtype=np.float64)
    row[sl.RHO0] = m.density
    row[sl.SHEAR] = m.shear_modulus
    row[sl.BULK] = m.bulk_modulus
    row[sl.CP] = m.specific_heat
    row[sl.TAYLOR_QUINNEY] = m.taylor_quinney
    row[sl.EROSION_STRAIN] = _cap(m.erosion_strain)
    if m.kind == "metal":
        jc, f, eos = m.johnson_cook, m.jc_failure, m.eos
        row[sl.KIND] = sl.KIND_METAL
        row[sl.T_ROOM] = jc.room_temperature
        row[sl.JC_A] = jc.a
        row[sl.JC_B] = jc.b
        row[sl.JC_N] = jc.n
        row[sl.JC_C] = jc.c
        row[sl.JC_M] = jc.m
        row[sl.JC_EPS0] = jc.reference_strain_rate
        row[sl.JC_TMELT] = jc.melting_temperature
        row[sl.JCF_D1] = f.d1
        row[sl.JCF_D2] = f.d2
        row[sl.JCF_D3] = f.d3
        row[sl.JCF_D4] = f.d4
        row[sl.JCF_D5] = f.d5
        row[sl.JCF_TRIAX_CAP] = f.triaxiality_cap
        row[sl.JCF_EFMIN] = f.efmin
        row[sl.SPALL] = _cap(m.spall_pressure)
        row[sl.MG_C0] = eos.c0
        row[sl.MG_S] = eos.s
        row[sl.MG_GAMMA0] = eos.gamma0
    else:
        j = m.jh2
        row[sl.KIND] = sl.KIND_CERAMIC
        row[sl.T_ROOM] = ROOM_TEMPERATURE  # JH-2 has no temperature term; for heating only
        row[sl.JH_A] = j.a
        row[sl.JH_B] = j.b
        row[sl.JH_C] = j.c
        row[sl.JH_M] = j.m
        row[sl.JH_N] = j.n
        row[sl.JH_EPS0] = j.reference_strain_rate
        row[sl.JH_T] = j.tensile_strength
        row[sl.JH_SFMAX] = _cap(j.sfmax)
        row[sl.JH_SIMAX] = _cap(j.simax)
        row[sl.JH_HEL] = j.hel
        row[sl.JH_PHEL] = j.phel
        row[sl.JH_SIGHEL] = j.sigma_hel
        row[sl.JH_BETA] = j.beta
        row[sl.JH_D1] = j.d1
        row[sl.JH_D2] = j.d2
        row[sl.JH_K1] = j.k1
        row[sl.JH_K2] = j.k2
        row[sl.JH_K3] = j.k3
        row[sl.JH_EFMIN] = j.efmin
        row[sl.JH_EFMAX] = _cap(j.efmax)
        row[sl.JH_FS] = j.fs
    return row


def pack_materials(materials: Sequence[Material | str]) -> np.ndarray:
    """Pack materials (objects or library names) into a ``(n_materials, NPARAM)`` float64 table.

    Row k holds ``materials[k]``; the kernels take ``params[mat_id[i]]``. Unbounded caps
    (``inf``) are stored as ``NO_CAP`` = 1e30.

    Examples
    --------
    >>> from solver.materials import pack_materials, slots
    >>> table = pack_materials(["Steel4340", "SiC", "Al6061-T651"])
    >>> table.shape == (3, slots.NPARAM)
    True
    """
    from solver.materials.library import get_material

    mats = [get_material(m) if isinstance(m, str) else m for m in materials]
    if not mats:
        raise ValueError("pack_materials needs at least one material")
    for m in mats:
        if not isinstance(m, Material):
            raise ValueError(f"expected Material or name, got {type(m).__name__}")
    return np.ascontiguousarray(np.vstack([pack_row(m) for m in mats]), dtype=np.float64)
