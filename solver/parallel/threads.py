"""Numba threads per MPI rank, so that ranks x threads never exceeds the cores.

Measured on this kind of machine (issue 5): 2 ranks x 2 numba threads on 2 cores made short
parallel loops about 2000x slower, libgomp's threads spin-waiting for cores the other rank holds.
"""

from __future__ import annotations

import os

from solver.ranks import is_serial


def threads_for(cores: int, ranks_on_node: int, bound_cores: int | None = None) -> int:
    """Threads per rank: the rank's own cores if it is bound, else its share of the node's.

    Parameters
    ----------
    cores : int
        Cores of the node.
    ranks_on_node : int
        MPI ranks sharing the node.
    bound_cores : int, optional
        Cores in this process's affinity mask when it is smaller than the node (a rank pinned
        by the launcher).
    """
    if bound_cores is not None and bound_cores < cores:
        return max(1, bound_cores)
    return max(1, cores // max(1, ranks_on_node))


def ranks_on_node(comm) -> int:
    """Number of ranks of ``comm`` on this node (1 when serial)."""
    if is_serial(comm):
        return 1
    from mpi4py import MPI

    local = comm.Split_type(MPI.COMM_TYPE_SHARED)
    try:
        return local.Get_size()
    finally:
        local.Free()


def configure_threads(comm=None, cores: int | None = None) -> int:
    """Set numba's thread count for this rank (collective); returns it.

    Also sets ``OMP_WAIT_POLICY=passive`` (unless already set) when several ranks share the
    node, so OpenMP workers sleep instead of spinning; that only takes effect if numba's
    threading layer has not started yet, which is why this should run before the first kernel.
    """
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    total = cores if cores is not None else (os.cpu_count() or 1)
    local = ranks_on_node(comm)
    n = threads_for(total, local, affinity)
    if local > 1:
        os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    import numba

    n = min(n, numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(n)
    return n
