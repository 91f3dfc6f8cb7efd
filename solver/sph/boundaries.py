"""Boundary conditions: clamped particles and symmetry planes (mirror ghosts).

Clamped particles carry ``fixed = True``: their velocity is held at zero and they are not moved,
but they keep their stress and push on their neighbours like any other particle (the paper's
clamped plate edge, all degrees of freedom zero).

A symmetry plane ``x_axis = position`` is represented by mirror ghosts: every particle (owned, or
a ghost made by an earlier plane, so corners are covered) within the search radius of the plane
is reflected across it, with the normal component of each vector field (velocity, surface
normal, crack direction: :data:`GHOST_VECTORS`) reversed and the shear stresses that have one
index along the normal sign-flipped; scalars (damage among them) are copied. Ghosts are chosen
when the neighbour list is built (:meth:`MirrorGhosts.select`) and refilled from the current
owned state at every stage (:meth:`MirrorGhosts.fill`), so the ghost set and the neighbour list
stay consistent between rebuilds. Any object with these two methods (a parallel halo, for
instance) can be given to the solver in the same place.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .particles import Particles

#: the per-particle arrays the pair loops read from ghosts
GHOST_FIELDS = ("x", "v", "m", "rho", "h", "body", "mat", "pressure", "S", "sound_speed",
                "damage", "eroded", "normal", "flatness", "crack")
#: the ghost fields that are vectors, mirrored like the velocity
GHOST_VECTORS = ("v", "normal", "crack")


def apply_fixed(fixed: np.ndarray, *vectors: np.ndarray) -> None:
    """Zero the rows of each (N, 3) array (velocity, acceleration) where ``fixed``."""
    if fixed.any():
        for vec in vectors:
            vec[fixed] = 0.0


@dataclass(frozen=True)
class SymmetryPlane:
    """A mirror plane ``x[axis] = position``; the model lies on the side ``side`` (+1 or -1).

    Examples
    --------
    >>> quarter = [SymmetryPlane(0, 0.0, +1), SymmetryPlane(1, 0.0, +1)]  # x >= 0, y >= 0
    """

    axis: int
    position: float = 0.0
    side: int = +1

    def __post_init__(self):
        if self.axis not in (0, 1, 2):
            raise ValueError(f"symmetry plane axis must be 0, 1 or 2, got {self.axis}")
        if self.side not in (-1, 1):
            raise ValueError(f"symmetry plane side must be +1 or -1, got {self.side}")


def quarter_planes() -> list[SymmetryPlane]:
    """The quarter model's planes x = 0 and y = 0 (model in x >= 0, y >= 0)."""
    return [SymmetryPlane(0, 0.0, +1), SymmetryPlane(1, 0.0, +1)]


class MirrorGhosts:
    """Mirror ghosts for a list of symmetry planes.

    Each ghost is an affine image ``x_g = s * x[src] + t`` of an owned particle (s = +-1 per axis),
    with ``v_g = s * v[src]`` (and so every field of :data:`GHOST_VECTORS`) and S_ab scaled by
    s_a s_b.
    """

    def __init__(self, planes: list[SymmetryPlane]):
        self.planes = list(planes)
        self.src = np.zeros(0, np.int64)
        self.s = np.ones((0, 3))
        self.t = np.zeros((0, 3))

    def __len__(self) -> int:
        return self.src.shape[0]

    def check_side(self, x: np.ndarray) -> None:
        """Raise ValueError if owned particles lie on the wrong side of a plane."""
        for pl in self.planes:
            if np.any(pl.side * (x[:, pl.axis] - pl.position) < 0):
                raise ValueError(f"particles lie on the mirrored side of {pl}")

    def select(self, p: Particles, radius: float) -> None:
        """Choose the ghosts of the owned particles ``p`` within ``radius`` [m] of a plane."""
        n = len(p)
        src = np.arange(n)
        s = np.ones((n, 3))
        t = np.zeros((n, 3))
        for pl in self.planes:
            xa = s[:, pl.axis] * p.x[src, pl.axis] + t[:, pl.axis]
            near = np.abs(xa - pl.position) < radius
            s_new = s[near].copy()
            t_new = t[near].copy()
            s_new[:, pl.axis] *= -1.0
            t_new[:, pl.axis] = 2.0 * pl.position - t_new[:, pl.axis]
            src = np.concatenate([src, src[near]])
            s = np.concatenate([s, s_new])
            t = np.concatenate([t, t_new])
        self.src, self.s, self.t = src[n:], s[n:], t[n:]

    def fill(self, p: Particles) -> dict[str, np.ndarray]:
        """The ghosts' :data:`GHOST_FIELDS` from the current owned state ``p``."""
        src, s = self.src, self.s
        out = {name: getattr(p, name)[src] for name in GHOST_FIELDS}
        out["x"] = s * p.x[src] + self.t
        for name in GHOST_VECTORS:
            out[name] = s * getattr(p, name)[src]
        shear = np.stack([s[:, 0] * s[:, 1], s[:, 1] * s[:, 2], s[:, 2] * s[:, 0]], axis=1)
        out["S"] = out["S"].copy()
        out["S"][:, 3:] *= shear
        return out
