"""Move particles to the rank that owns their position: all fields, nothing lost.

Used after particles have moved (each step or every few steps) and after a rebalance (a new
:class:`~solver.parallel.decomposition.Decomposition`). One ``Alltoall`` of counts, then one
``Alltoallv`` of the leaving particles, all their fields packed side by side in one contiguous
byte buffer sorted by destination.
"""

from __future__ import annotations

import numpy as np

from solver.ranks import is_serial

from .comm import allreduce, alltoallv_rows, pack_rows, unpack_rows


def exchange_by_destination(fields: dict[str, np.ndarray], dest: np.ndarray,
                            comm) -> dict[str, np.ndarray]:
    """Send particle ``i`` (every field's row ``i``) to rank ``dest[i]`` (collective).

    Parameters
    ----------
    fields : dict of str to ndarray
        Per-particle arrays with leading dimension N; the same names and dtypes on every rank.
    dest : ndarray of int, shape (N,)
        Destination rank of each particle.
    comm : mpi4py communicator or None

    Returns
    -------
    dict of str to ndarray
        The particles this rank owns afterwards: those that stayed (in their order), then the
        arrivals grouped by source rank. Only leaving particles are sent; when none leaves on
        any rank (or serially), ``fields`` itself is returned.
    """
    if is_serial(comm):
        return fields
    size = comm.Get_size()
    dest = np.asarray(dest)
    me = comm.Get_rank()
    stay = dest == me
    leaving = np.flatnonzero(~stay)
    invalid = bool(len(dest)) and (dest.min() < 0 or dest.max() >= size)
    flags = allreduce(comm, np.array([int(invalid), len(leaving)], dtype=np.int64), "sum")
    if flags[0]:  # raised on every rank, so no rank waits in a collective
        raise ValueError("every particle needs a destination rank in [0, size); a position "
                         "may be NaN or inf")
    if flags[1] == 0:
        return fields
    order = leaving[np.argsort(dest[leaving], kind="stable")]
    send_counts = np.bincount(dest[leaving], minlength=size).astype(np.int64)
    recv_counts = np.empty(size, dtype=np.int64)
    comm.Alltoall(send_counts, recv_counts)
    n_new = int(recv_counts.sum())
    keep = np.flatnonzero(stay)
    names = sorted(fields)
    arrays = [np.asarray(fields[name]) for name in names]
    for name, a in zip(names, arrays, strict=True):
        if a.shape[0] != len(dest):
            raise ValueError(f"field {name!r} has {a.shape[0]} rows for {len(dest)} particles")
    send = pack_rows(arrays, order, send_counts)  # every field of a particle: one message
    recv = np.empty((n_new, send.shape[1]), dtype=np.uint8)
    alltoallv_rows(comm, send, send_counts, recv, recv_counts)
    out = {}
    for name, a in zip(names, arrays, strict=True):
        result = np.empty((len(keep) + n_new, *a.shape[1:]), dtype=a.dtype)
        np.take(a, keep, axis=0, out=result[: len(keep)])
        out[name] = result
    unpack_rows(recv, [out[name][len(keep):] for name in names], recv_counts)
    return out


def migrate(fields: dict[str, np.ndarray], decomposition, comm,
            position: str = "x") -> dict[str, np.ndarray]:
    """Hand every particle whose position left this rank's box to its new owner (collective)."""
    if is_serial(comm):
        return fields
    return exchange_by_destination(fields, decomposition.owner(fields[position]), comm)
