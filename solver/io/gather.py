"""MPI plumbing of the writer: gather counts, stream pieces to the writer rank, share errors.

Every function takes the communicator as an argument (``None`` means serial) and uses buffer-based
mpi4py calls on contiguous numpy arrays; only the error path pickles (one short message).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from solver.ranks import size_of

WRITER_RANK = 0


def allgather_counts(comm, n: int) -> np.ndarray:
    """Every rank's particle count, on every rank (int64 array of length ``size``)."""
    if size_of(comm) == 1:
        return np.array([n], dtype=np.int64)
    counts = np.empty(comm.Get_size(), dtype=np.int64)
    comm.Allgather(np.array([n], dtype=np.int64), counts)
    return counts


def stream_to_writer(comm, local: np.ndarray, counts: np.ndarray,
                     write_piece: Callable[[int, np.ndarray], None], tag: int = 7) -> None:
    """Hand every rank's piece of one field to ``write_piece(row_offset, piece)`` on the writer.

    Pieces arrive one rank at a time, in rank order, so the writer never holds more than the
    largest rank's piece (no gather-everything memory cliff). Non-writer ranks send and return.
    """
    local = np.ascontiguousarray(local)
    if size_of(comm) == 1:
        write_piece(0, local)
        return
    from mpi4py import MPI

    if comm.Get_rank() != WRITER_RANK:
        comm.Send([local.view(np.uint8).reshape(-1), MPI.BYTE], dest=WRITER_RANK, tag=tag)
        return
    offsets = np.concatenate([[0], np.cumsum(counts)[:-1]])
    for r in range(comm.Get_size()):
        if r == WRITER_RANK:
            piece = local
        else:
            piece = np.empty((int(counts[r]), *local.shape[1:]), dtype=local.dtype)
            comm.Recv([piece.view(np.uint8).reshape(-1), MPI.BYTE], source=r, tag=tag)
        write_piece(int(offsets[r]), piece)


def share_error(comm, error: BaseException | None, root: int = WRITER_RANK) -> None:
    """Raise ``root``'s error (or nothing) on every rank: root decides, then broadcasts.

    A one-integer ``Bcast`` says whether there is an error; only then is the message pickled.
    """
    if size_of(comm) == 1:
        if error is not None:
            raise error
        return
    flag = np.array([0 if error is None else 1], dtype=np.int64)
    comm.Bcast(flag, root=root)
    if flag[0] == 0:
        return
    payload = comm.bcast((type(error), str(error)) if comm.Get_rank() == root else None, root=root)
    if comm.Get_rank() == root:
        raise error
    kind, message = payload
    raise kind(message)


def raise_if_any(comm, error: BaseException | None) -> None:
    """Raise on every rank if any rank has an error (its own, or a generic one elsewhere).

    For checks each rank makes on its own data: one ``Allreduce`` keeps the ranks in step, so
    no rank is left waiting in a collective that the others skipped.
    """
    if size_of(comm) == 1:
        if error is not None:
            raise error
        return
    from mpi4py import MPI

    flag = np.array([0 if error is None else 1], dtype=np.int64)
    anyone = np.empty_like(flag)
    comm.Allreduce(flag, anyone, op=MPI.MAX)
    if error is not None:
        raise error
    if anyone[0]:
        raise ValueError("snapshot refused: another rank's fields are invalid")
