"""The time step's updates of each particle on its own: kicks, drifts, the midpoint density.

Each is one parallel numba pass doing the arithmetic of the numpy expression it stands for,
operation for operation (compiled without fastmath, so no fused multiply-add), so the results
are those of numpy to the last bit and do not depend on the thread count. They replace numpy
expressions that made a temporary per operation and ran on one core: about 3 ms of a 2-thread
step of the bench case (docs/performance.md). A fixed particle's velocity and acceleration are
held at zero (:func:`zero_fixed`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .energy import double_dot


@njit(cache=True, parallel=True)
def kick(v, a, dt, fixed):
    """In place v += dt a (N, 3), and v = 0 where ``fixed``."""
    for i in prange(v.shape[0]):
        if fixed[i]:
            v[i, 0] = v[i, 1] = v[i, 2] = 0.0
        else:
            for k in range(3):
                v[i, k] += dt * a[i, k]


@njit(cache=True, parallel=True)
def kicked(v, a, dt, fixed):
    """New (N, 3) array v + dt a, 0 where ``fixed`` (the end-of-step velocity predictor)."""
    out = np.empty_like(v)
    for i in prange(v.shape[0]):
        for k in range(3):
            out[i, k] = 0.0 if fixed[i] else v[i, k] + dt * a[i, k]
    return out


@njit(cache=True, parallel=True)
def drift(x, v, dt):
    """In place x += dt v (N, 3); a fixed particle has v = 0 and stays."""
    for i in prange(x.shape[0]):
        for k in range(3):
            x[i, k] += dt * v[i, k]


@njit(cache=True, parallel=True)
def zero_fixed(a, fixed):
    """In place a = 0 in the rows where ``fixed`` (N, 3)."""
    for i in prange(a.shape[0]):
        if fixed[i]:
            a[i, 0] = a[i, 1] = a[i, 2] = 0.0


@njit(cache=True, parallel=True, error_model="numpy")
def advance_density(rho, rho_dot, e, sigma, D, L, dt):
    """The density over the step, and what the material update reads with it.

    rho_mid = rho + dt/2 rho_dot; e_pred = e + dt sigma : D / rho_mid (the energy predicted
    with the start-of-step stress ``sigma``, the specific stress power with the shear terms
    counted twice, :func:`solver.tensors.double_dot`); then rho += dt rho_dot in place; and div v =
    tr L. Returns (rho_mid, e_pred, div_v), each (N,).
    """
    n = rho.shape[0]
    half = 0.5 * dt
    rho_mid = np.empty(n)
    e_pred = np.empty(n)
    div_v = np.empty(n)
    for i in prange(n):
        rho_mid[i] = rho[i] + half * rho_dot[i]
        power = double_dot(sigma[i, 0], sigma[i, 1], sigma[i, 2], sigma[i, 3], sigma[i, 4],
                           sigma[i, 5], D[i, 0], D[i, 1], D[i, 2], D[i, 3], D[i, 4],
                           D[i, 5]) / rho_mid[i]
        e_pred[i] = e[i] + dt * power
        rho[i] += dt * rho_dot[i]
        div_v[i] = L[i, 0, 0] + L[i, 1, 1] + L[i, 2, 2]
    return rho_mid, e_pred, div_v
