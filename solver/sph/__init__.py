"""Updated-Lagrangian SPH for solids in 3D (numba).

Modules: :mod:`.particles` (state), :mod:`.kernels` (cubic spline, Wendland C2),
:mod:`.neighbours` (cell list -> CSR), :mod:`.pairs` (what the pair loops read),
:mod:`.equations` (one function per term), :mod:`.contact` (penalty contact between bodies),
:mod:`.boundaries` (clamped particles, symmetry planes), :mod:`.domain` (where the particles
live: one process, or one rank of a decomposition), :mod:`.integrator` (leapfrog
:class:`Solver`), :mod:`.parameters` (:class:`SPHParameters`), :mod:`.elastic` (a test
material), :mod:`.lattice` (particle blocks for tests and benchmarks).

:class:`Solver` is imported on first use, so that ``solver.sph.parameters`` (the defaults the
case layer reads) and the particle containers come without numba's import time.
"""

from .boundaries import MirrorGhosts, SymmetryPlane, quarter_planes
from .parameters import SPHParameters
from .particles import FIELDS, Particles

__all__ = ["FIELDS", "MirrorGhosts", "Particles", "SPHParameters", "Solver", "SymmetryPlane",
           "quarter_planes"]


def __getattr__(name):
    if name == "Solver":
        from .integrator import Solver

        return Solver
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
