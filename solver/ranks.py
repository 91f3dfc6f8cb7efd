"""Rank and size of a communicator, ``None`` meaning serial; imports neither MPI nor numba."""

from __future__ import annotations


def size_of(comm) -> int:
    """Number of ranks (1 when serial)."""
    return 1 if comm is None else comm.Get_size()


def rank_of(comm) -> int:
    """Rank of the calling process (0 when serial)."""
    return 0 if comm is None else comm.Get_rank()


def is_serial(comm) -> bool:
    """True when there is nothing to communicate."""
    return size_of(comm) == 1
