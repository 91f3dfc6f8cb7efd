"""What the pair loops read, grouped: the neighbour list and the particle arrays it indexes.

Both are named tuples, which numba passes to a kernel as one typed argument (field access is
resolved at compile time, so a kernel reads them as fast as separate arrays).

Examples
--------
>>> from solver.sph.lattice import box
>>> from solver.sph.neighbours import build_neighbours
>>> p = box((0, 0, 0), (3e-3, 3e-3, 3e-3), 1e-3, 2700.0)
>>> pairs = NeighbourList(len(p), *build_neighbours(p.x, p.h))
>>> arrays = pair_arrays(p)
>>> arrays.x is p.x, pairs.n_owned, int(arrays.state.max())
(True, 27, 0)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

#: bits of :attr:`PairArrays.state`: crack material, fully failed (damage >= 1) and carrying no
#: pressure (p <= 0: stretched; failed material has no tension, so its p is clamped at 0)
OPEN = 1
#: ... has crack material of its own body within its kernel support (``crack`` is not zero)
NEAR_OPEN = 2
#: ... eroded: takes part in no interaction (:mod:`solver.sph.integrator`)
ERODED = 4


class NeighbourList(NamedTuple):
    """A CSR neighbour list of the first ``n_owned`` rows (half by default).

    Attributes
    ----------
    n_owned : int
        Rows with a list of their own; later rows of the arrays are ghosts.
    offsets : ndarray of int64, shape (n_owned + 1,)
        Row ``i``'s neighbours are ``indices[offsets[i]:offsets[i + 1]]``.
    indices : ndarray of uint32
        Neighbour rows (owned or ghost), from :func:`solver.sph.neighbours.build_neighbours`.
    """

    n_owned: int
    offsets: np.ndarray
    indices: np.ndarray


class PairArrays(NamedTuple):
    """Per-particle arrays the pair loops read: the owned rows, then the ghosts (SI units).

    All but ``state`` are fields of :data:`solver.sph.FIELDS` (:data:`GATHERED`), so
    ``make_pair_arrays(dict(zip(names, gather(names))))`` with ``names = GATHERED +
    STATE_SOURCES`` builds one from any source of named arrays; ``state`` is derived from
    damage, pressure, erosion and the crack direction by :func:`pair_state`.
    """

    x: np.ndarray            # (N, 3) position [m]
    v: np.ndarray            # (N, 3) velocity [m/s]
    m: np.ndarray            # (N,) mass [kg]
    rho: np.ndarray          # (N,) density [kg/m^3]
    h: np.ndarray            # (N,) smoothing length [m]
    body: np.ndarray         # (N,) int32 body id
    sound_speed: np.ndarray  # (N,) sound speed [m/s]
    normal: np.ndarray       # (N, 3) outward unit normal of the body's surface, 0 inside [-]
    flatness: np.ndarray     # (N,) mean cosine of normal and neighbours' normals, 1 flat [-]
    crack: np.ndarray        # (N, 3) unit direction to failed neighbours, 0 if none [-]
    state: np.ndarray        # (N,) uint8 bits OPEN | NEAR_OPEN | ERODED


#: the :class:`PairArrays` fields that are particle fields, in order
GATHERED = PairArrays._fields[:-1]
#: the particle fields :func:`pair_state` reads besides ``crack``
STATE_SOURCES = ("damage", "eroded", "pressure")


@njit(cache=True, parallel=True)
def pair_state(damage, eroded, pressure, crack, cracks):
    """The :attr:`PairArrays.state` bits of each row (uint8).

    ``OPEN`` and ``NEAR_OPEN`` are set only when ``cracks`` (the crack rule of
    :mod:`solver.sph.equations` is on); ``ERODED`` always.
    """
    n = damage.shape[0]
    out = np.zeros(n, np.uint8)
    for i in prange(n):
        s = 0
        if eroded[i]:
            s |= ERODED
        if cracks:
            if damage[i] >= 1.0 and pressure[i] <= 0.0:
                s |= OPEN
            if crack[i, 0] != 0.0 or crack[i, 1] != 0.0 or crack[i, 2] != 0.0:
                s |= NEAR_OPEN
        out[i] = s
    return out


def make_pair_arrays(arrays, cracks: bool = True) -> PairArrays:
    """A :class:`PairArrays` from a mapping of :data:`GATHERED` and :data:`STATE_SOURCES`."""
    state = pair_state(arrays["damage"], arrays["eroded"], arrays["pressure"], arrays["crack"],
                       bool(cracks))
    return PairArrays(*(arrays[name] for name in GATHERED), state)


def pair_arrays(p, cracks: bool = True) -> PairArrays:
    """The :class:`PairArrays` of a particle container's own arrays (no ghosts, no copies)."""
    return make_pair_arrays({name: getattr(p, name) for name in GATHERED + STATE_SOURCES},
                            cracks)
