"""Tiny MPI helpers: the launcher's communicator, buffer reductions, gathers and row exchange.

``comm=None`` means serial everywhere (:mod:`solver.ranks`); mpi4py is imported only when there
is something to communicate.
"""

from __future__ import annotations

import os

import numpy as np

from solver.ranks import is_serial, size_of

#: environment variables that MPI launchers set in every rank (MPICH/Hydra, PMIx, Open MPI)
LAUNCHER_VARIABLES = ("PMI_RANK", "PMI_SIZE", "PMIX_RANK", "OMPI_COMM_WORLD_SIZE")


def world_comm(environ=None):
    """``MPI.COMM_WORLD`` when started by an MPI launcher with more than one rank, else None.

    MPI is not initialised (mpi4py not imported) unless a launcher variable is set, so a plain
    ``python -m solver run`` never touches MPI.
    """
    environ = os.environ if environ is None else environ
    if not any(name in environ for name in LAUNCHER_VARIABLES):
        return None
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    return comm if comm.Get_size() > 1 else None


def allreduce(comm, values: np.ndarray, op: str = "sum") -> np.ndarray:
    """Element-wise reduction of a numpy array over all ranks (``sum``, ``min`` or ``max``)."""
    values = np.ascontiguousarray(values)
    if is_serial(comm):
        return values.copy()
    from mpi4py import MPI

    out = np.empty_like(values)
    comm.Allreduce(values, out, op={"sum": MPI.SUM, "min": MPI.MIN, "max": MPI.MAX}[op])
    return out


def allgather_rows(comm, local: np.ndarray) -> np.ndarray:
    """Every rank's 1-D float64 ``local`` concatenated in rank order, on every rank (buffers)."""
    local = np.ascontiguousarray(local, dtype=np.float64)
    if is_serial(comm):
        return local.copy()
    counts = np.empty(comm.Get_size(), dtype=np.int64)
    comm.Allgather(np.array([local.size], dtype=np.int64), counts)
    out = np.empty(int(counts.sum()), dtype=np.float64)
    displ = np.concatenate([[0], np.cumsum(counts)[:-1]])
    from mpi4py import MPI

    comm.Allgatherv(local, [out, (counts.tolist(), displ.tolist()), MPI.DOUBLE])
    return out


def gather_by_id(comm, ids: np.ndarray, arrays: dict[str, np.ndarray], n: int, root: int = 0):
    """The named per-particle arrays of all ranks on ``root``, in global id order (else None).

    Meant for the end of a run (a pickled ``gather``; not for the time loop).
    """
    if size_of(comm) == 1:
        order = np.argsort(ids)
        return {k: np.asarray(v)[order] for k, v in arrays.items()}
    parts = comm.gather((ids, arrays), root=root)
    if comm.Get_rank() != root:
        return None
    all_ids = np.concatenate([p[0] for p in parts])
    if len(all_ids) != n:
        raise RuntimeError(f"{len(all_ids)} particles on the ranks, {n} in the case: lost some")
    order = np.argsort(all_ids)
    return {k: np.concatenate([p[1][k] for p in parts])[order] for k in arrays}


def alltoallv_rows(comm, send: np.ndarray, send_counts: np.ndarray, recv: np.ndarray,
                   recv_counts: np.ndarray) -> None:
    """``Alltoallv`` of whole rows: ``send`` is grouped by destination rank, ``recv`` by source.

    Both arrays must be C-contiguous with the same dtype and trailing shape; counts are rows.
    Sent as bytes, so any numpy dtype (bool included) travels unchanged.
    """
    from mpi4py import MPI

    if not (send.flags.c_contiguous and recv.flags.c_contiguous):
        raise ValueError("alltoallv_rows needs C-contiguous send and receive arrays")
    row = send.dtype.itemsize * int(np.prod(send.shape[1:], dtype=np.int64))
    sc = np.asarray(send_counts, dtype=np.int64) * row
    rc = np.asarray(recv_counts, dtype=np.int64) * row
    sd = np.concatenate([[0], np.cumsum(sc)[:-1]])
    rd = np.concatenate([[0], np.cumsum(rc)[:-1]])
    sbuf = send.reshape(-1).view(np.uint8) if send.size else np.empty(0, np.uint8)
    rbuf = recv.reshape(-1).view(np.uint8) if recv.size else np.empty(0, np.uint8)
    comm.Alltoallv([sbuf, (sc.tolist(), sd.tolist()), MPI.BYTE],
                   [rbuf, (rc.tolist(), rd.tolist()), MPI.BYTE])


def row_bytes(a: np.ndarray) -> int:
    """Bytes of one row (one particle) of a per-particle array."""
    return a.dtype.itemsize * int(np.prod(a.shape[1:], dtype=np.int64))


def _segments(counts, n: int) -> np.ndarray:
    """Row offsets of the per-rank segments [0, c0, c0 + c1, ...]; one segment without counts."""
    if counts is None:
        return np.array([0, n], dtype=np.int64)
    bounds = np.concatenate([[0], np.cumsum(np.asarray(counts, dtype=np.int64))])
    if bounds[-1] != n:
        raise ValueError(f"the counts add up to {bounds[-1]} rows, not {n}")
    return bounds


def pack_rows(arrays: list[np.ndarray], index: np.ndarray, counts=None) -> np.ndarray:
    """Rows ``index`` of several arrays in one ``uint8[len(index), bytes per row]`` buffer.

    One message then carries every field of a particle (fewer, larger messages). ``counts``
    (rows per destination rank, in the order of ``index``) cuts the rows into segments; within
    each segment the buffer holds one field's rows after the other's (field-major), so each
    field is one ``np.take`` straight into the buffer and one contiguous copy out of it
    (for 3,540 ghost rows of 321 bytes, packing took 1.7 ms against 2.4, unpacking 0.22
    against 0.84, with the fields interleaved row by row before; docs/performance.md).
    Segment r still takes ``counts[r]`` rows' worth of bytes at the same place, which is all
    :func:`alltoallv_rows` reads of the shape.
    """
    index = np.asarray(index, dtype=np.int64)
    widths = [row_bytes(a) for a in arrays]
    buf = np.empty((len(index), sum(widths)), dtype=np.uint8)
    flat = buf.reshape(-1)
    bounds = _segments(counts, len(index))
    off = 0
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        for a, w in zip(arrays, widths, strict=True):
            size = (hi - lo) * w
            if size:
                view = flat[off:off + size].view(a.dtype).reshape(hi - lo, *a.shape[1:])
                np.take(a, index[lo:hi], axis=0, out=view)
            off += size
    return buf


def unpack_rows(buf: np.ndarray, outs: list[np.ndarray], counts=None) -> None:
    """Inverse of :func:`pack_rows` with the same ``counts``: fill ``outs`` (in place)."""
    flat = buf.reshape(-1)
    bounds = _segments(counts, len(buf))
    off = 0
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        for out in outs:
            if not out.flags.c_contiguous:
                raise ValueError("unpack_rows needs C-contiguous output arrays")
            w = row_bytes(out)
            size = (hi - lo) * w
            if size:
                out.reshape(-1).view(np.uint8)[lo * w:hi * w] = flat[off:off + size]
            off += size
