"""A rigid, frictionless wall that only pushes: the anvil of a Taylor impact test.

The wall is the plane ``x[axis] = position``; the model lies on its side ``side`` (+1: at
``x[axis] >= position``). A particle whose centre comes within the wall's reach
``a = r_c / 2`` of the plane (``r_c = contact_distance dx``, ``dx = h / h_factor``: half the
contact distance of :mod:`.contact`, so that a particle touches the wall when its own surface,
half a spacing out, does) is pushed along the wall's normal, never along the wall:

    F_n = k d + 2 zeta sqrt(k m) min(1, d / (0.05 a)) max(0, -v_n) >= 0,
    d = a - s (overlap), s = side (x[axis] - position), v_n = side v[axis],
    k = kappa m (c / r_c)^2.

This is exactly the force of the contact law of :mod:`.contact` between the particle and its own
mirror image across the plane (distance 2 s, overlap 2 d, reduced mass m/2, approach speed
2 |v_n|), so the wall is as stiff as the contact between two bodies and the same CFL step
resolves it. Only the particle's own image acts (not its neighbours'), so the wall adds no SPH
stress: it cannot pull (no tension holds a rod on it, which rebounds freely), and having no
tangential component it is exactly frictionless. The spring energy ``k d^2 / 2``
(:func:`wall_energy`, half of the image pair's) joins the contact spring energy of the budget;
the damping work heats the particle (the rigid wall takes none), so the energy budget stays
closed.

The other way to model a frictionless rigid anvil is a symmetry plane (mirror ghosts,
:class:`.boundaries.MirrorGhosts`): exact for the SPH sums, but it holds tension, so a rod cannot
leave it. ``docs/validation_plan.md`` compares the two on a Taylor shot.

Examples
--------
>>> import numpy as np
>>> prm = WallParameters(2, 0.0, 1.0, 1.0, 1.3, 0.5, 0.1)
>>> x = np.array([[0.0, 0.0, 0.5e-3]])        # resting exactly at the reach dx/2
>>> v = np.zeros((1, 3))
>>> m, h, c = np.array([1e-3]), np.array([1.3e-3]), np.array([5000.0])
>>> a, q = wall_rate(x, v, m, h, c, 1, prm)
>>> float(a[0, 2]), float(q[0])
(0.0, 0.0)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

#: overlap (fraction of the reach) over which the damping is ramped in (as :mod:`.contact`)
DAMPING_RAMP = 0.05


class WallParameters(NamedTuple):
    """The wall's plane and its contact law.

    ``axis`` (0, 1, 2) and ``position`` (m): the plane ``x[axis] = position``; ``side``: +1.0
    or -1.0, the side the model lies on; ``distance``, ``h_factor``, ``stiffness``,
    ``damping``: :class:`~solver.sph.SPHParameters`' ``contact_distance``, ``h_factor``,
    ``contact_stiffness`` (kappa) and ``contact_damping`` (zeta).
    """

    axis: int
    position: float
    side: float
    distance: float
    h_factor: float
    stiffness: float
    damping: float


def wall_parameters(params, axis: int = 2, position: float = 0.0,
                    side: int = 1) -> WallParameters:
    """The :class:`WallParameters` of a plane with the contact law of ``params``.

    Parameters
    ----------
    params : SPHParameters
        The solver's parameters (their ``contact_*`` and ``h_factor``).
    axis, position, side :
        The plane ``x[axis] = position`` with the model on its side ``side`` (+1 or -1).
    """
    if axis not in (0, 1, 2):
        raise ValueError(f"wall axis must be 0, 1 or 2, got {axis!r}")
    if side not in (-1, 1):
        raise ValueError(f"wall side must be +1 or -1, got {side!r}")
    return WallParameters(int(axis), float(position), float(side),
                          float(params.contact_distance), float(params.h_factor),
                          float(params.contact_stiffness), float(params.contact_damping))


@njit(cache=True, inline="always", error_model="numpy")
def _spring(i, x, m, h, c, prm):
    """(overlap d >= 0 [m], stiffness k [N/m], reach a [m]) of particle ``i`` on the wall."""
    rc = prm.distance * h[i] / prm.h_factor
    reach = 0.5 * rc
    overlap = reach - prm.side * (x[i, prm.axis] - prm.position)
    if overlap <= 0.0:
        return 0.0, 0.0, reach
    return overlap, prm.stiffness * m[i] * (c[i] / rc) ** 2, reach


@njit(cache=True, parallel=True, error_model="numpy")
def wall_rate(x, v, m, h, c, n_owned, prm):
    """The wall's acceleration (n_owned, 3) [m/s^2] and damping heat rate (n_owned,) [W/kg].

    ``x``, ``v`` (N, 3), ``m``, ``h``, ``c`` (N,): positions, velocities, masses, smoothing
    lengths and sound speeds, of which the first ``n_owned`` rows are read; ``prm`` the
    :class:`WallParameters`. The acceleration lies along the wall's normal, away from it.
    """
    accel = np.zeros((n_owned, 3))
    heat = np.zeros(n_owned)
    for i in prange(n_owned):
        overlap, k, reach = _spring(i, x, m, h, c, prm)
        if overlap <= 0.0:
            continue
        vn = prm.side * v[i, prm.axis]
        f_damp = 0.0
        if vn < 0.0:
            ramp = min(1.0, overlap / (DAMPING_RAMP * reach))
            f_damp = -2.0 * prm.damping * math.sqrt(k * m[i]) * ramp * vn
        accel[i, prm.axis] = prm.side * (k * overlap + f_damp) / m[i]
        heat[i] = -f_damp * vn / m[i]
    return accel, heat


@njit(cache=True, parallel=True, error_model="numpy")
def wall_energy(x, m, h, c, n_owned, prm):
    """Spring energy ``k d^2 / 2`` in the wall's overlaps of the first ``n_owned`` rows [J]."""
    e = np.zeros(n_owned)
    for i in prange(n_owned):
        overlap, k, _reach = _spring(i, x, m, h, c, prm)
        e[i] = 0.5 * k * overlap * overlap
    return e.sum()
