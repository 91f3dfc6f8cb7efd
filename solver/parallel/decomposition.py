"""Recursive coordinate bisection (RCB): one axis-aligned box per rank, balanced by count.

The domain box is cut across its longest axis at the weighted median (or the quantile matching
the split of the ranks, for a rank count that is not a power of two), and each half again, until
there is one box per rank. The cut positions come from global histograms (one ``Allreduce`` per
refinement round, all boxes of a tree level at once), so no rank ever holds all positions.

Boxes are half-open, ``lo <= x < hi``; faces on the outside of the domain are pushed to +-inf so
a particle that leaves the initial bounding box still has an owner.

References
----------
.. [Berger1987] M. J. Berger, S. H. Bokhari, "A partitioning strategy for nonuniform problems on
   multiprocessors", IEEE Trans. Computers C-36 (1987) 570-580.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from solver.ranks import is_serial, size_of

from .comm import allreduce


@njit(cache=True)
def _owner_kernel(x, lo, hi, out):
    n, nparts = x.shape[0], lo.shape[0]
    for i in range(n):
        out[i] = -1
        for r in range(nparts):
            inside = True
            for d in range(3):
                if not (lo[r, d] <= x[i, d] < hi[r, d]):
                    inside = False
                    break
            if inside:
                out[i] = r
                break


@dataclass(frozen=True)
class Decomposition:
    """One box per rank.

    Attributes
    ----------
    lo, hi : ndarray, shape (P, 3)
        Box corners, m; the outer faces are at -inf / +inf.
    bounds : ndarray, shape (2, 3)
        The finite domain box the cuts were made in, m.
    """

    lo: np.ndarray
    hi: np.ndarray
    bounds: np.ndarray

    @property
    def n_parts(self) -> int:
        """Number of boxes."""
        return self.lo.shape[0]

    def owner(self, x: np.ndarray) -> np.ndarray:
        """Rank owning each position ``x[N, 3]`` (int32; -1 for a non-finite position)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        out = np.empty(x.shape[0], dtype=np.int32)
        _owner_kernel(x, self.lo, self.hi, out)
        return out

    def finite_boxes(self) -> tuple[np.ndarray, np.ndarray]:
        """The boxes clipped to :attr:`bounds`: they tile the domain box."""
        return (np.maximum(self.lo, self.bounds[0]), np.minimum(self.hi, self.bounds[1]))


def _global_bounds(x, comm):
    lo = x.min(axis=0) if len(x) else np.full(3, np.inf)
    hi = x.max(axis=0) if len(x) else np.full(3, -np.inf)
    lo = allreduce(comm, lo, "min")
    hi = allreduce(comm, hi, "max")
    if not np.all(np.isfinite(lo)):
        raise ValueError("cannot decompose: no particles on any rank")
    pad = 1e-9 * max(float(np.max(hi - lo)), 1.0) + 1e-12
    return np.stack([lo - pad, hi + pad])


def rcb(x: np.ndarray, n_parts: int | None = None, *, comm=None, weights=None, bounds=None,
        nbins: int = 64, rounds: int = 4) -> Decomposition:
    """Recursive coordinate bisection of the particles at ``x`` into ``n_parts`` boxes.

    Collective over ``comm`` (each rank passes its own particles); with ``comm=None`` ``x`` is
    the whole cloud, which is how the logic is tested serially.

    Parameters
    ----------
    x : ndarray, shape (N, 3)
        Positions, m.
    n_parts : int, optional
        Number of boxes; default the communicator size.
    weights : ndarray, shape (N,), optional
        Cost of each particle (default 1: balance the particle count).
    bounds : ndarray, shape (2, 3), optional
        Domain box; default the global bounding box of ``x``.
    nbins, rounds : int
        Histogram bins and refinement rounds per cut: the cut is located to within
        ``extent / nbins**rounds``; with lattice particles the balance is limited by the
        number of particles on one lattice plane.

    Returns
    -------
    Decomposition
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    n_parts = size_of(comm) if n_parts is None else int(n_parts)
    if n_parts < 1:
        raise ValueError(f"n_parts must be >= 1, got {n_parts}")
    w = np.ones(len(x)) if weights is None else np.asarray(weights, dtype=np.float64)
    bounds = _global_bounds(x, comm) if bounds is None else np.asarray(bounds, dtype=np.float64)
    # a node: [lo, hi, first rank, number of ranks, local particle indices]
    nodes = [(bounds[0].copy(), bounds[1].copy(), 0, n_parts, np.arange(len(x)))]
    leaves = []
    while nodes:
        splitting = [nd for nd in nodes if nd[3] > 1]
        leaves += [nd for nd in nodes if nd[3] == 1]
        if not splitting:
            break
        cuts, axes = _find_cuts(x, w, splitting, comm, nbins, rounds)
        nodes = []
        for (lo, hi, r0, nr, idx), cut, ax in zip(splitting, cuts, axes, strict=True):
            left = x[idx, ax] < cut
            hi_l, lo_r = hi.copy(), lo.copy()
            hi_l[ax] = lo_r[ax] = cut
            nodes.append((lo, hi_l, r0, nr // 2, idx[left]))
            nodes.append((lo_r, hi, r0 + nr // 2, nr - nr // 2, idx[~left]))
    leaves.sort(key=lambda nd: nd[2])
    lo = np.array([nd[0] for nd in leaves])
    hi = np.array([nd[1] for nd in leaves])
    lo[lo <= bounds[0]] = -np.inf
    hi[hi >= bounds[1]] = np.inf
    return Decomposition(lo=np.ascontiguousarray(lo), hi=np.ascontiguousarray(hi),
                         bounds=bounds)


def _find_cuts(x, w, nodes, comm, nbins, rounds):
    """Cut position and axis of every node, by histogram refinement (collective)."""
    axes = [int(np.argmax(hi - lo)) for lo, hi, _, _, _ in nodes]
    a = np.array([lo[ax] for (lo, _, _, _, _), ax in zip(nodes, axes, strict=True)])
    b = np.array([hi[ax] for (_, hi, _, _, _), ax in zip(nodes, axes, strict=True)])
    frac = np.array([(nr // 2) / nr for _, _, _, nr, _ in nodes])
    coords = [x[idx, ax] for (_, _, _, _, idx), ax in zip(nodes, axes, strict=True)]
    weights = [w[idx] for _, _, _, _, idx in nodes]
    cuts = 0.5 * (a + b)
    for _ in range(rounds):
        hist = np.zeros((len(nodes), nbins + 2))  # [below a, bins..., at or above b]
        for k, (c, wk) in enumerate(zip(coords, weights, strict=True)):
            width = (b[k] - a[k]) / nbins
            j = np.floor((c - a[k]) / width).astype(np.int64) + 1
            hist[k] = np.bincount(np.clip(j, 0, nbins + 1), weights=wk, minlength=nbins + 2)
        hist = allreduce(comm, hist, "sum")
        for k in range(len(nodes)):
            total = hist[k].sum()
            if total == 0.0:
                continue
            target = frac[k] * total
            cum = np.cumsum(hist[k])  # cum[j]: weight below edge j (edges a + j width)
            j = int(np.searchsorted(cum[:-1], target))  # first edge with cum >= target
            j = min(max(j, 1), nbins)
            width = (b[k] - a[k]) / nbins
            lo_edge, hi_edge = a[k] + (j - 1) * width, a[k] + j * width
            below_lo, below_hi = cum[j - 1], cum[j]
            cuts[k] = lo_edge if target - below_lo <= below_hi - target else hi_edge
            a[k], b[k] = lo_edge, hi_edge
    # move each cut to the middle of the empty gap around it: the same particles on each side,
    # but a lattice is cut half way between planes, so both sides get equally thick halos
    below = np.full(len(nodes), -np.inf)
    above = np.full(len(nodes), np.inf)
    for k, c in enumerate(coords):
        lower, upper = c[c < cuts[k]], c[c >= cuts[k]]
        if len(lower):
            below[k] = lower.max()
        if len(upper):
            above[k] = upper.min()
    below, above = allreduce(comm, below, "max"), allreduce(comm, above, "min")
    gap = np.isfinite(below) & np.isfinite(above)
    cuts = np.where(gap, 0.5 * (below + above), cuts)
    return cuts, axes


def imbalance(n_local: float, comm=None) -> float:
    """Load imbalance ``max / mean - 1`` of a per-rank load (0 when perfectly balanced)."""
    if is_serial(comm):
        return 0.0
    loads = np.empty(comm.Get_size(), dtype=np.float64)
    comm.Allgather(np.array([float(n_local)]), loads)
    mean = loads.mean()
    return float(loads.max() / mean - 1.0) if mean > 0 else 0.0


def should_rebalance(n_local: float, comm=None, threshold: float = 0.1) -> bool:
    """Whether the imbalance passed ``threshold``; the same answer on every rank."""
    return imbalance(n_local, comm) > threshold
