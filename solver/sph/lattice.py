"""Particles on a cubic lattice filling a box: the building block of tests and benchmarks."""

from __future__ import annotations

import numpy as np

from .parameters import SPHParameters
from .particles import Particles


def box(lo, hi, dx: float, rho: float, *, h_factor: float = SPHParameters.h_factor, mat: int = 0,
        body: int = 0, velocity=(0.0, 0.0, 0.0)) -> Particles:
    """Particles at the centres of the cubic cells of side ``dx`` [m] filling [lo, hi] [m].

    Each particle has mass rho dx^3 [kg], smoothing length h_factor dx [m] (default the
    :class:`SPHParameters` default), and the given material row, body id and velocity [m/s].
    The box edges are rounded to whole cells.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    if not dx > 0 or not rho > 0 or np.any(hi <= lo):
        raise ValueError("box needs dx > 0, rho > 0 and hi > lo")
    counts = np.maximum(np.rint((hi - lo) / dx).astype(int), 1)
    axes = [lo[a] + dx * (np.arange(counts[a]) + 0.5) for a in range(3)]
    gx, gy, gz = np.meshgrid(*axes, indexing="ij")
    x = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    p = Particles.allocate(x.shape[0])
    p.x = x
    p.v = np.broadcast_to(np.asarray(velocity, dtype=float), x.shape)
    p.m = np.full(x.shape[0], rho * dx**3)
    p.rho = np.full(x.shape[0], rho)
    p.h = np.full(x.shape[0], h_factor * dx)
    p.mat = np.full(x.shape[0], mat)
    p.body = np.full(x.shape[0], body)
    return p
