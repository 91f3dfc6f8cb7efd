"""Where a solver's particles live: the serial domain, which also defines what a domain does.

:class:`~solver.sph.Solver` hands everything that depends on other processes to its domain,
at four seams, and is otherwise the same code on one process or many:

- **redistribution** at each neighbour-list rebuild: :meth:`~SingleDomain.redistribute` may
  hand particles to other processes and take theirs (in place), and says so;
- **the rebuild vote**: :meth:`~SingleDomain.needs_rebuild` makes one process's "my particles
  moved half a skin" the decision of all;
- **the halo**: other processes' particles within the search radius, chosen at a rebuild
  (:meth:`~SingleDomain.select_halo`) and refreshed before each rates stage
  (:meth:`~SingleDomain.halo_rows`);
- **reductions**: :meth:`~SingleDomain.global_min`, :meth:`~SingleDomain.global_max`,
  :meth:`~SingleDomain.global_sum`, :meth:`~SingleDomain.allgather`.

:class:`SingleDomain` (one process holds every particle) answers all of them without
communicating; :class:`solver.parallel.MPIDomain` is the MPI answer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Redistribution:
    """What a redistribution did.

    Attributes
    ----------
    ids : ndarray of int64
        Global ids of the particles owned afterwards, in the order of the particle arrays.
    changed : bool
        The owned particles (their number or their order) changed: per-particle state that the
        solver keeps outside the particle arrays is stale.
    """

    ids: np.ndarray
    changed: bool


class SingleDomain:
    """One process holds every particle: nothing moves, nothing is exchanged, nothing reduced."""

    def redistribute(self, p, ids: np.ndarray) -> Redistribution:
        """Hand particles to the processes that own their positions; here all stay.

        Parameters
        ----------
        p : Particles
            The owned particles; a parallel domain may replace their arrays (in place).
        ids : ndarray of int64, shape (len(p),)
            Their global ids.
        """
        if len(ids) != len(p):
            raise ValueError(f"{len(ids)} ids for {len(p)} particles")
        return Redistribution(ids, changed=False)

    def needs_rebuild(self, vote: bool) -> bool:
        """Whether any process voted for a neighbour-list rebuild."""
        return bool(vote)

    def select_halo(self, p, radius: float) -> None:
        """Choose the other processes' particles within ``radius`` [m] of ``p``: none here."""

    def halo_rows(self, p, names=None) -> dict[str, np.ndarray] | None:
        """The halo's ``names`` (default :data:`~solver.sph.boundaries.GHOST_FIELDS`), fresh.

        Read through ``p``'s attributes; None when there is no halo (always, here).
        """
        return None

    def global_min(self, value: float) -> float:
        """The smallest ``value`` over the processes."""
        return float(value)

    def global_max(self, value: float) -> float:
        """The largest ``value`` over the processes."""
        return float(value)

    def global_sum(self, values: np.ndarray) -> np.ndarray:
        """Element-wise sum of a float array over the processes (a new array)."""
        return np.array(values, dtype=np.float64)

    def allgather(self, values: np.ndarray) -> np.ndarray:
        """Every process's 1-D ``values`` concatenated in process order (a new array)."""
        return np.array(values, dtype=np.float64)
