"""Fragments of a body: the connected pieces of its particles, and the largest of them.

Two particles belong to the same fragment when a chain of particles, each closer than a link
length to the next, joins them (single-linkage clustering at that length). The time series
follows the projectile's largest fragment by mass: what a flash X-ray behind the target
measures. The link is 1.5 particle spacings (``LINK_SPACINGS``): it joins every intact
neighbour, diagonals included (sqrt(2) spacings), and a piece is counted apart once half a
spacing of open gap surrounds it.

The search runs on every step of a run, so it is a numba loop over a sorted cell grid with a
union-find: 0.5 ms for the 465 particles of a 1 mm quarter-model projectile, 2.1 ms for 3,456
(a 0.5 mm one), about 1-2 % of a step; scipy's ``cKDTree.query_pairs`` plus
``csgraph.connected_components`` gives the same pieces (the tests compare the two) in 5.3 ms
for 2,880.
"""

from __future__ import annotations

import numpy as np
from numba import njit

LINK_SPACINGS = 1.5


@njit(cache=True)
def _root(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving
        i = parent[i]
    return i


@njit(cache=True)
def fragment_roots(x, link):
    """Each particle's fragment as the index of one of its particles (its union-find root).

    Parameters
    ----------
    x : ndarray (N, 3)
        Positions (m).
    link : float
        Link length (m): particles closer than this are joined.
    """
    n = x.shape[0]
    parent = np.arange(n)
    if n < 2:
        return parent
    lo = np.empty(3)
    dims = np.empty(3, dtype=np.int64)
    for d in range(3):
        lo[d] = x[:, d].min()
        dims[d] = int((x[:, d].max() - lo[d]) / link) + 3
    cell = np.empty((n, 3), dtype=np.int64)
    key = np.empty(n, dtype=np.int64)
    for i in range(n):
        for d in range(3):
            cell[i, d] = int((x[i, d] - lo[d]) / link) + 1
        key[i] = (cell[i, 0] * dims[1] + cell[i, 1]) * dims[2] + cell[i, 2]
    order = np.argsort(key)
    sorted_key = key[order]
    link2 = link * link
    # one cell at a time: the cells (c0 + a, c1 + b, c2 - 1 .. c2 + 1) of one column are
    # consecutive keys, so each of the 9 columns around a cell is one run of the sorted keys
    first = 0
    while first < n:
        last = first
        while last < n and sorted_key[last] == sorted_key[first]:
            last += 1
        i0 = order[first]
        for a in range(-1, 2):
            for b in range(-1, 2):
                k = ((cell[i0, 0] + a) * dims[1] + cell[i0, 1] + b) * dims[2] + cell[i0, 2] - 1
                s0 = np.searchsorted(sorted_key, k)
                s1 = np.searchsorted(sorted_key, k + 3)
                for si in range(first, last):
                    i = order[si]
                    for sj in range(s0, s1):
                        j = order[sj]
                        if j <= i:
                            continue
                        r2 = 0.0
                        for d in range(3):
                            r2 += (x[i, d] - x[j, d]) ** 2
                        if r2 < link2:
                            ri, rj = _root(parent, i), _root(parent, j)
                            if ri != rj:
                                parent[max(ri, rj)] = min(ri, rj)
        first = last
    for i in range(n):
        parent[i] = _root(parent, i)
    return parent


def largest_fragment(x: np.ndarray, m: np.ndarray, link: float) -> np.ndarray:
    """Mask of the particles of the heaviest fragment (ties: the one with the lowest index).

    Parameters
    ----------
    x : ndarray (N, 3)
        Positions (m).
    m : ndarray (N,)
        Masses (kg).
    link : float
        Link length (m), see :func:`fragment_roots`.
    """
    x = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 3)
    if len(x) == 0:
        return np.zeros(0, dtype=bool)
    if not link > 0.0:
        raise ValueError(f"the link length must be positive, got {link!r}")
    roots = fragment_roots(x, float(link))
    mass = np.bincount(roots, weights=np.asarray(m, dtype=np.float64), minlength=len(x))
    return roots == int(np.argmax(mass))
