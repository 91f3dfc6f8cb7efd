"""Domain decomposition for MPI runs: RCB boxes, migration, halo exchange, threads per rank.

Plumbing only: :class:`MPIDomain` puts these together as the domain of one rank's
:class:`~solver.sph.Solver` (:mod:`solver.sph.domain`); the time loop that uses it is
:func:`solver.run.run_case`, which this package does not import.

Every function takes the communicator as an argument (``None`` or a one-rank communicator is the
serial no-op path); nothing is cached at import, and importing does not initialise MPI. Messages
are buffer-based mpi4py calls (``Alltoall``/``Alltoallv``/``Allreduce``) on contiguous numpy
arrays: no pickling in the time loop. The SPH kernels never see any of this: they get arrays of
owned particles followed by ghosts.

Examples
--------
The wiring a domain-decomposed run does (``fields`` is ``Particles.fields()`` of this rank):

>>> configure_threads(comm)                                   # doctest: +SKIP
>>> dec = rcb(fields["x"], comm=comm)                         # doctest: +SKIP
>>> fields = migrate(fields, dec, comm)                       # each rank owns its box
>>> halo = build_halo(fields["x"], dec, 2 * h_max + skin, comm)  # doctest: +SKIP
>>> arrays = halo.extend(fields)          # owned rows, then ghosts  # doctest: +SKIP
>>> halo.exchange(arrays, ["v", "rho"])   # before each kernel that reads neighbours
>>> if should_rebalance(len(fields["x"]), comm):              # doctest: +SKIP
...     dec = rcb(fields["x"], comm=comm)
"""

from .decomposition import Decomposition, imbalance, rcb, should_rebalance
from .domain import MPIDomain
from .halo import Halo, build_halo
from .migration import exchange_by_destination, migrate
from .threads import configure_threads, threads_for

__all__ = [
    "Decomposition",
    "Halo",
    "MPIDomain",
    "build_halo",
    "configure_threads",
    "exchange_by_destination",
    "imbalance",
    "migrate",
    "rcb",
    "should_rebalance",
    "threads_for",
]
