"""One MPI rank's share of the particles: the domain of a decomposed :class:`~solver.sph.Solver`.

:class:`MPIDomain` answers the solver's four domain questions (:mod:`solver.sph.domain`) over the
ranks of a communicator; the solver, its kernels and its mirror ghosts are the serial code.

- **Redistribution at each neighbour-list rebuild**: particles are handed to the rank owning
  their position (:func:`~solver.parallel.migrate`, their global ids travelling with them), and
  when the load imbalance (max/mean - 1 of the particle counts) passes ``rebalance_threshold``
  the boxes are recomputed first by RCB. Between rebuilds every particle moves less than half
  the skin, so the halo chosen at the rebuild (one search radius wide) still holds every
  neighbour (the serial neighbour-list argument, applied to box distances).
- **Collective decisions**: the rebuild vote and the time step (minimum over ranks) are the same
  on every rank, so every rank calls the same collectives in the same order.
- **Halo**: the other ranks' particles within the search radius of this rank's box
  (:func:`~solver.parallel.build_halo`), their :data:`~solver.sph.boundaries.GHOST_FIELDS`
  refreshed by one ``Alltoallv`` before each rates stage; the solver mirrors them across the
  symmetry planes like its own particles.
- **Reductions**: ``Allreduce`` / ``Allgatherv`` on numpy buffers.

With ``comm=None`` (or one rank) nothing is communicated, and a solver on this domain is the
serial solver bit for bit (tests/parallel).

Examples
--------
>>> domain = MPIDomain(comm)                                                  # doctest: +SKIP
>>> solver = Solver(params, table, ghosts=MirrorGhosts(planes), domain=domain)  # doctest: +SKIP
>>> solver.initialise(p, ids)   # migrates p to this rank's box                # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np

from solver.ranks import is_serial
from solver.sph.boundaries import GHOST_FIELDS
from solver.sph.domain import Redistribution
from solver.sph.particles import FIELDS

from .comm import allgather_rows, allreduce
from .decomposition import imbalance, rcb
from .halo import build_halo
from .migration import migrate

#: default imbalance (max/mean - 1 of particle counts) above which the boxes are recomputed
REBALANCE_THRESHOLD = 0.1
#: name under which the global ids travel with the particle fields during a migration
_ID = "_id"


def replace_particles(p, fields: dict[str, np.ndarray]) -> None:
    """Give the container ``p`` the (possibly longer or shorter) arrays ``fields``, in place.

    Every name of :data:`~solver.sph.FIELDS` must be present with the same length; this is
    :meth:`Particles.reorder`'s mechanism, for a change of particle count by migration.
    """
    n = fields["x"].shape[0]
    for name, (shape, dtype) in FIELDS.items():
        arr = np.ascontiguousarray(fields[name], dtype=dtype)
        if arr.shape != (n, *shape):
            raise ValueError(f"field {name!r} has shape {arr.shape}, want {(n, *shape)}")
        object.__setattr__(p, name, arr)


class MPIDomain:
    """The particles of one rank of ``comm`` (see the module docstring).

    Parameters
    ----------
    comm : mpi4py communicator or None
        ``None`` (or one rank) runs serially through the same code.
    rebalance_threshold : float
        Imbalance above which the decomposition is recomputed at a rebuild.

    Attributes
    ----------
    decomposition : Decomposition or None
        The current RCB boxes (None before the first redistribution).
    halo : Halo or None
        The send lists chosen at the last rebuild.
    rebalances, migrations : int
        Decompositions computed; redistributions that changed this rank's particles.
    """

    def __init__(self, comm, rebalance_threshold: float = REBALANCE_THRESHOLD):
        self.comm = comm
        self.rebalance_threshold = float(rebalance_threshold)
        self.decomposition = None
        self.halo = None
        self.rebalances = 0
        self.migrations = 0

    def redistribute(self, p, ids: np.ndarray) -> Redistribution:
        """Migrate to the current boxes (collective).

        The boxes are recomputed first if there are none or the load is out of balance.
        """
        if len(ids) != len(p):
            raise ValueError(f"{len(ids)} ids for {len(p)} particles")
        if is_serial(self.comm):
            if self.decomposition is None:
                self.decomposition = rcb(p.x, 1)
                self.rebalances += 1
            return Redistribution(ids, changed=False)
        if self.decomposition is None or imbalance(len(p), self.comm) > self.rebalance_threshold:
            self.decomposition = rcb(p.x, comm=self.comm)
            self.rebalances += 1
        fields = p.fields()
        fields[_ID] = ids
        fields = migrate(fields, self.decomposition, self.comm)
        if fields[_ID] is ids:  # nothing left or arrived on any rank
            return Redistribution(ids, changed=False)
        new_ids = np.ascontiguousarray(fields.pop(_ID))
        replace_particles(p, fields)
        self.migrations += 1
        return Redistribution(new_ids, changed=True)

    def needs_rebuild(self, vote: bool) -> bool:
        """Whether any rank voted for a rebuild (collective)."""
        return bool(allreduce(self.comm, np.array([int(vote)]), "max")[0])

    def select_halo(self, p, radius: float) -> None:
        """Send lists for the other ranks' particles within ``radius`` [m] (collective).

        ``radius`` must be the same on every rank (the solver passes the largest), so that what a
        rank sends covers the neighbour search of the receiving rank.
        """
        if self.decomposition is None:
            raise RuntimeError("MPIDomain.select_halo before the first redistribution")
        self.halo = build_halo(p.x, self.decomposition, radius, self.comm)

    def halo_rows(self, p, names=None) -> dict[str, np.ndarray] | None:
        """The halo's ``names`` (default :data:`GHOST_FIELDS`), fresh from their owners.

        Collective, with the same names on every rank; read through ``p``'s attributes. None on
        one rank: there is no halo.
        """
        if is_serial(self.comm):
            return None
        names = GHOST_FIELDS if names is None else names
        return self.halo.ghost_rows({name: getattr(p, name) for name in names})

    def global_min(self, value: float) -> float:
        """The smallest ``value`` over the ranks (collective)."""
        return float(allreduce(self.comm, np.array([value], dtype=np.float64), "min")[0])

    def global_max(self, value: float) -> float:
        """The largest ``value`` over the ranks (collective)."""
        return float(allreduce(self.comm, np.array([value], dtype=np.float64), "max")[0])

    def global_sum(self, values: np.ndarray) -> np.ndarray:
        """Element-wise sum of a float array over the ranks (collective)."""
        return allreduce(self.comm, np.asarray(values, dtype=np.float64), "sum")

    def allgather(self, values: np.ndarray) -> np.ndarray:
        """Every rank's 1-D ``values`` concatenated in rank order, on every rank (collective)."""
        return allgather_rows(self.comm, values)
