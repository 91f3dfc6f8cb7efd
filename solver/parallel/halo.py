"""Ghost particles: copies of neighbours' particles within one kernel support of this box.

:func:`build_halo` decides once per neighbour-list rebuild which owned particles each other rank
needs (every particle closer than ``support`` to that rank's box, so a particle near a corner
goes to several ranks, and a thin box gets ghosts from beyond its face neighbours). The resulting
:class:`Halo` keeps those send lists; :meth:`Halo.exchange` then refreshes chosen ghost fields
as often as the kernels need them: one ``Alltoallv`` carries all the named fields (packed per
destination rank, field after field: :func:`~solver.parallel.comm.pack_rows`) and no
bookkeeping is redone.

Array convention for the kernels: ``n_local`` owned particles first, then ``n_ghost`` ghosts.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.ranks import is_serial, rank_of

from .comm import alltoallv_rows, pack_rows, unpack_rows


@njit(cache=True)
def _box_dist2(x, lo, hi):
    d2 = 0.0
    for d in range(3):
        if x[d] < lo[d]:
            d2 += (lo[d] - x[d]) ** 2
        elif x[d] > hi[d]:
            d2 += (x[d] - hi[d]) ** 2
    return d2


@njit(cache=True)
def _send_lists(x, lo, hi, me, support):
    """Indices of the particles within ``support`` of each other box, grouped by rank."""
    n, nparts = x.shape[0], lo.shape[0]
    s2 = support * support
    counts = np.zeros(nparts, dtype=np.int64)
    for i in range(n):
        for r in range(nparts):
            if r != me and _box_dist2(x[i], lo[r], hi[r]) < s2:
                counts[r] += 1
    starts = np.zeros(nparts + 1, dtype=np.int64)
    for r in range(nparts):
        starts[r + 1] = starts[r] + counts[r]
    fill = starts[:-1].copy()
    index = np.empty(starts[-1], dtype=np.int64)
    for i in range(n):
        for r in range(nparts):
            if r != me and _box_dist2(x[i], lo[r], hi[r]) < s2:
                index[fill[r]] = i
                fill[r] += 1
    return index, counts


class Halo:
    """Send lists of one halo; built by :func:`build_halo`, reused until the next rebuild.

    Attributes
    ----------
    n_local, n_ghost : int
        Owned particles and ghosts on this rank.
    send_index : ndarray of int64
        Owned particles to send, grouped by destination rank.
    send_counts, recv_counts : ndarray of int64, shape (P,)
    """

    def __init__(self, comm, n_local, send_index, send_counts, recv_counts):
        self.comm = comm
        self.n_local = int(n_local)
        self.send_index = send_index
        self.send_counts = send_counts
        self.recv_counts = recv_counts
        self.n_ghost = int(recv_counts.sum())
        self._buffers: dict[int, np.ndarray] = {}

    @property
    def n_total(self) -> int:
        """Owned plus ghost particles."""
        return self.n_local + self.n_ghost

    def _exchange(self, owned: list[np.ndarray], ghosts: list[np.ndarray]) -> None:
        """One ``Alltoallv``: the send-list rows of every array, packed by :func:`pack_rows`."""
        send = pack_rows(owned, self.send_index, self.send_counts)
        recv = self._recv_buffer(send.shape[1])
        alltoallv_rows(self.comm, send, self.send_counts, recv, self.recv_counts)
        unpack_rows(recv, ghosts, self.recv_counts)

    def _recv_buffer(self, width):
        buf = self._buffers.get(width)
        if buf is None:
            buf = np.empty((self.n_ghost, width), dtype=np.uint8)
            self._buffers[width] = buf
        return buf

    def extend(self, fields: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """New arrays of length ``n_total``: the owned rows then fresh ghost rows (collective).

        ``fields`` hold the owned particles (leading dimension ``n_local``); the same names on
        every rank.
        """
        names = sorted(fields)
        out = {}
        for name in names:
            a = np.asarray(fields[name])
            if a.shape[0] != self.n_local:
                raise ValueError(f"field {name!r} has {a.shape[0]} rows, halo expects "
                                 f"{self.n_local} owned particles")
            out[name] = np.empty((self.n_total, *a.shape[1:]), dtype=a.dtype)
            out[name][: self.n_local] = a
        if not is_serial(self.comm):
            self._exchange([out[n][: self.n_local] for n in names],
                           [out[n][self.n_local:] for n in names])
        return out

    def ghost_rows(self, owned: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """New arrays of length ``n_ghost``: the ghost rows of the named owned arrays.

        Fresh from their owners (collective; the same names on every rank).
        """
        names = list(owned)
        arrays = [np.asarray(owned[name]) for name in names]
        ghosts = [np.empty((self.n_ghost, *a.shape[1:]), dtype=a.dtype) for a in arrays]
        if not is_serial(self.comm):
            self._exchange(arrays, ghosts)
        return dict(zip(names, ghosts, strict=True))

    def exchange(self, arrays: dict[str, np.ndarray], names=None) -> None:
        """Refresh, in place, the ghost rows of the named arrays of length ``n_total``.

        Call it each time the kernels need current neighbour values (e.g. velocities and
        densities before the rates, stresses before the momentum equation). Collective: every
        rank passes the same names.
        """
        if is_serial(self.comm):
            return
        names = sorted(arrays if names is None else names)
        for name in names:
            a = arrays[name]
            if a.shape[0] != self.n_total or not a.flags.c_contiguous:
                raise ValueError(f"array {name!r} must be C-contiguous with {self.n_total} "
                                 f"rows (owned + ghosts), got shape {a.shape}")
        self._exchange([arrays[n][: self.n_local] for n in names],
                       [arrays[n][self.n_local:] for n in names])


def build_halo(x_local: np.ndarray, decomposition, support: float, comm) -> Halo:
    """Send lists for ghosts one kernel support wide (collective).

    Parameters
    ----------
    x_local : ndarray, shape (n_local, 3)
        Positions of the owned particles, m (all inside this rank's box).
    decomposition : Decomposition
        The boxes of all ranks.
    support : float
        Kernel support radius (e.g. ``2 max(h)`` over all ranks, plus any neighbour-list skin), m.
    comm : mpi4py communicator or None
    """
    x_local = np.ascontiguousarray(x_local, dtype=np.float64)
    if not support > 0.0:
        raise ValueError(f"support must be positive, got {support}")
    if is_serial(comm):
        zero = np.zeros(1, dtype=np.int64)
        return Halo(comm, len(x_local), np.zeros(0, dtype=np.int64), zero, zero.copy())
    index, send_counts = _send_lists(x_local, decomposition.lo, decomposition.hi,
                                     rank_of(comm), float(support))
    recv_counts = np.empty_like(send_counts)
    comm.Alltoall(send_counts, recv_counts)
    return Halo(comm, len(x_local), index, send_counts, recv_counts)
