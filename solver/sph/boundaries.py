"""Boundary conditions: clamped particles and symmetry planes (mirror ghosts).

Clamped particles carry ``fixed = True``: their velocity is held at zero and they are not moved,
but they keep their stress and push on their neighbours like any other particle (the paper's
clamped plate edge, all degrees of freedom zero).

A symmetry plane ``x_axis = position`` is represented by mirror ghosts: every particle (owned, or
a ghost made by an earlier plane, so corners are covered) within the search radius of the plane
is reflected across it, with the normal component of each vector field (velocity, surface
normal, crack direction: :data:`GHOST_VECTORS`) reversed and the shear components of the
symmetric tensors (deviatoric stress, strain rate) that have one index along the normal
sign-flipped; scalars (damage among them) are copied. Ghosts are chosen when the neighbour list
is built (:meth:`MirrorGhosts.select`) and refilled from the current owned state at every stage
(:meth:`MirrorGhosts.fill`), so the ghost set and the neighbour list stay consistent between
rebuilds. On a decomposed run the other processes' halo particles are mirrored too, by the same
code (the ``halo`` argument).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .particles import Particles

#: the per-particle arrays the pair loops read from ghosts
GHOST_FIELDS = ("x", "v", "m", "rho", "h", "body", "mat", "pressure", "S", "sound_speed",
                "q_bulk", "balsara", "strain_rate", "damage", "eroded", "normal", "flatness",
                "crack")
#: the ghost fields that are vectors, mirrored like the velocity
GHOST_VECTORS = ("v", "normal", "crack")
#: the ghost fields that are symmetric tensors [..., 6], whose shear components change sign
GHOST_TENSORS = ("S", "strain_rate", "correction")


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

    Each ghost is an affine image ``x_g = s * x[src] + t`` of a source particle (s = +-1 per
    axis), with ``v_g = s * v[src]`` (and so every field of :data:`GHOST_VECTORS`) and S_ab
    (and the strain rate's D_ab) scaled by s_a s_b. The sources are the owned particles,
    followed by the ``halo`` rows when another process's particles are given too
    (:class:`solver.parallel.MPIDomain`): where a subdomain face meets a plane the images of
    halo particles are needed, and the halo holds them, since an image is never farther from an
    owned particle than its source (``|x_i + x_j| >= |x_i - x_j|`` for ``x_i, x_j >= 0``).
    """

    def __init__(self, planes: list[SymmetryPlane]):
        self.planes = list(planes)
        self.src = np.zeros(0, np.int64)
        self.s = np.ones((0, 3))
        self.t = np.zeros((0, 3))
        self._sources = 0
        self._rows = np.zeros(0, np.int64)
        self._shear = np.ones((0, 3))

    def __len__(self) -> int:
        return self.src.shape[0]

    def check_side(self, x: np.ndarray) -> None:
        """Raise ValueError if owned particles lie on the wrong side of a plane."""
        for pl in self.planes:
            if np.any(pl.side * (x[:, pl.axis] - pl.position) < 0):
                raise ValueError(f"particles lie on the mirrored side of {pl}")

    def select(self, p: Particles, radius: float, halo: dict | None = None) -> None:
        """Choose the ghosts of the sources within ``radius`` [m] of a plane.

        ``p`` holds the owned particles; ``halo``, if given, the :data:`GHOST_FIELDS` of other
        processes' particles near them (only ``"x"`` is read here).
        """
        x = p.x if halo is None else np.concatenate([p.x, halo["x"]])
        n = x.shape[0]
        src = np.arange(n)
        s = np.ones((n, 3))
        t = np.zeros((n, 3))
        for pl in self.planes:
            xa = s[:, pl.axis] * x[src, pl.axis] + t[:, pl.axis]
            near = np.abs(xa - pl.position) < radius
            s_new = s[near].copy()
            t_new = t[near].copy()
            s_new[:, pl.axis] *= -1.0
            t_new[:, pl.axis] = 2.0 * pl.position - t_new[:, pl.axis]
            src = np.concatenate([src, src[near]])
            s = np.concatenate([s, s_new])
            t = np.concatenate([t, t_new])
        self.src, self.s, self.t = src[n:], s[n:], t[n:]
        self._sources = n
        self._rows = src  # every source once, then each ghost's source
        self._shear = np.stack([self.s[:, 0] * self.s[:, 1], self.s[:, 1] * self.s[:, 2],
                                self.s[:, 2] * self.s[:, 0]], axis=1)

    def fill(self, p: Particles, halo: dict | None = None) -> dict[str, np.ndarray]:
        """The ghosts' :data:`GHOST_FIELDS` from the current state of the sources.

        ``p`` and ``halo`` as given to :meth:`select` (the same rows, current values).
        """
        return {name: rows[self._sources:] for name, rows in
                zip(GHOST_FIELDS, self.extend(p, GHOST_FIELDS, halo), strict=True)}

    def extend(self, p: Particles, names, halo: dict | None = None) -> list[np.ndarray]:
        """Each field of ``names``: the owned rows, the halo's (if given), then the ghosts'.

        One gather per field (the solver's pair loops read these arrays); ``p`` and ``halo``
        as given to :meth:`select`.
        """
        return [self._extended(getattr(p, name), None if halo is None else halo[name], name)
                for name in names]

    def _extended(self, owned: np.ndarray, halo_rows, name: str) -> np.ndarray:
        sources = owned if halo_rows is None else np.concatenate([owned, halo_rows])
        if sources.shape[0] != self._sources:
            raise ValueError(f"{sources.shape[0]} source rows, the ghosts were selected from "
                             f"{self._sources}")
        out = sources.take(self._rows, axis=0)
        images = out[self._sources:]
        if name == "x":
            images *= self.s
            images += self.t
        elif name in GHOST_VECTORS:
            images *= self.s
        elif name in GHOST_TENSORS:  # T_ab -> s_a s_b T_ab
            images[:, 3:] *= self._shear
        return out
