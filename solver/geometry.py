"""Particle lattices for the impact case: the projectile, and the target's layers or an anvil.

Pure numpy: :func:`build_particles` turns a :class:`~solver.config.Case` (and the materials'
densities, by default the material library's) into plain arrays that the SPH core copies into its
particle container.

Lattice (axes as in ``docs/conventions.md``):

- In the plate's plane the particles sit on a square lattice of spacing dx offset by dx/2 from the
  planes x = 0 and y = 0 (x = (i + 1/2) dx), so the quarter model x >= 0, y >= 0 is exactly a
  quarter of the full model and no particle lies on a symmetry plane. The plate's half-side is
  rounded to a whole number of spacings (``ParticleSet.plate_side`` is the side modelled).
- Through each layer's thickness the lattice has ``n = round(h / dx)`` planes spaced ``h / n``
  (:func:`planes_through`), the layers following each other down from the front face z = 0, so
  that the front face, every interface and the back face lie exactly between particle planes; a
  particle's volume is dx * dx * (h / n). The projectile's length is divided the same way.
- The projectile is the set of lattice columns whose axis lies within its radius (x^2 + y^2 <= r^2),
  its nose one spacing above the front face (a gap of dx), moving at (0, 0, -v0). A nose other
  than flat is carved from that cylinder: in the nose (the first ``l_n`` behind the tip,
  :mod:`solver.noses`) a particle is kept when its column lies within the body's radius at its
  height, ``x^2 + y^2 <= y(s)^2``.
- Obliquity and yaw (full model only): the projectile is built along -z, then turned about the
  y axis through its nose tip by ``obliquity + yaw`` (its axis towards +x) and lifted so that its
  lowest particle lies where an upright one's would; it moves at v0 along the flight path, at
  ``obliquity`` from -z.
- The clamped edge: every plate particle whose centre lies within a band of
  :func:`solver.config.clamp_band` (two smoothing lengths) of the plate's edge is ``fixed``;
  in the quarter model only the outer edges x = +L/2 and y = +L/2 are edges. A free edge fixes
  nothing.
- An anvil has no particles: the wall z = 0 is a boundary of the solver
  (:mod:`solver.sph.wall`). The rod's nose face starts on it (no gap; for the push wall, just
  out of its reach when the plane spacing is below dx).

Material slots and bodies: slot 0 is the projectile (body 0), slots 1..n the layers in order,
strike face first (the two-layer shorthand: 1 ceramic, 2 backing, as :data:`MAT_CERAMIC` and
:data:`MAT_BACKING`). The first layer is body 1; a layer bonded to the one above joins its body,
a layer in contact with it starts the next body (2, 3, ...).

The projectile's cross-section: the lattice columns nearest the axis, taking whole rings of equal
distance, whose number N_columns makes ``N_columns dx^2`` closest to ``pi r^2`` (within a few
per cent at dx >= 0.5 mm; the outermost column lies within r + dx/sqrt(2) of the axis). The
projectile's particle volumes (and so masses) are then scaled by one factor so that its volume
and mass are exact: for the flat cylinder ``pi r^2 / (N_columns dx^2)``, giving ``rho pi r^2 L``
(14.92 g for the paper's 12.7 mm x 15 mm steel cylinder), which is what the residual velocity and
the absorbed energy depend on; for a nose, the body of revolution's exact volume
(:func:`solver.noses.body_volume`) over the carved particles' volume. The plate's layers need no
such correction: their lattice fills the modelled square exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from solver.config import Case, clamp_band

#: body index of each particle
PROJECTILE, TARGET = 0, 1

#: material slot of each particle (index into ``ParticleSet.materials``)
MAT_PROJECTILE, MAT_CERAMIC, MAT_BACKING = 0, 1, 2


@dataclass(frozen=True)
class ParticleSet:
    """The initial particles of a case (SI units; arrays of length N, or N x 3).

    Attributes
    ----------
    position, velocity : ndarray (N, 3)
        Initial positions (m) and velocities (m/s).
    volume, mass, density : ndarray (N,)
        Particle volume (m^3), mass (kg) and reference density (kg/m^3); mass = density * volume.
    material : ndarray (N,) int32
        Index into ``materials`` (0 projectile, 1..n the layers, strike face first).
    body : ndarray (N,) int32
        0 for the projectile, 1 for the target's first layer and those bonded to it, 2, 3, ...
        for each layer in contact with the one above (and the layers bonded to it).
    fixed : ndarray (N,) bool
        Clamped particles (all degrees of freedom held at zero).
    materials : tuple of str
        Material names of the slots: the projectile's, then each layer's.
    spacing, h : float
        Lattice spacing dx and smoothing length (m).
    plate_side : float
        Side of the modelled plate (m) after rounding to whole spacings (0 for an anvil).
    quarter : bool
        Quarter model (x >= 0, y >= 0).
    projectile_volume_factor : float
        pi r^2 / (N_columns dx^2): the factor by which the projectile's particle volumes (and
        masses) were scaled so that its volume and mass are exact.
    """

    position: np.ndarray
    velocity: np.ndarray
    volume: np.ndarray
    mass: np.ndarray
    density: np.ndarray
    material: np.ndarray
    body: np.ndarray
    fixed: np.ndarray
    materials: tuple[str, ...]
    spacing: float
    h: float
    plate_side: float
    quarter: bool
    projectile_volume_factor: float = 1.0

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.mass.size)

    @property
    def symmetry_factor(self) -> int:
        """Copies of the modelled part in the whole body: 4 for a quarter model, else 1."""
        return 4 if self.quarter else 1

    def projectile_mass(self) -> float:
        """Mass of the whole projectile (kg), including the unmodelled quarters."""
        return float(self.mass[self.body == PROJECTILE].sum()) * self.symmetry_factor

    @property
    def n_layers(self) -> int:
        """Layers of the target (0 for an anvil)."""
        return len(self.materials) - 1

    def counts(self) -> dict[str, int]:
        """Particles per material slot and fixed particles (of the modelled part).

        Keys ``projectile``, ``layer_1`` .. ``layer_n``, and for a two-layer target also
        ``ceramic`` and ``backing`` (slots 1 and 2, the shorthand's names), ``fixed``, ``total``.
        """
        out = {"projectile": int(np.count_nonzero(self.material == MAT_PROJECTILE))}
        for k in range(1, self.n_layers + 1):
            out[f"layer_{k}"] = int(np.count_nonzero(self.material == k))
        if self.n_layers == 2:
            out["ceramic"], out["backing"] = out["layer_1"], out["layer_2"]
        out["fixed"] = int(np.count_nonzero(self.fixed))
        out["total"] = self.n
        return out


def _axis_points(half_n: int, dx: float, quarter: bool) -> np.ndarray:
    """Lattice coordinates (i + 1/2) dx on one in-plane axis."""
    i = np.arange(0 if quarter else -half_n, half_n)
    return (i + 0.5) * dx


def planes_through(thickness: float, dx: float) -> tuple[int, float]:
    """Number of lattice planes through a thickness (m) at spacing ``dx`` and their spacing (m).

    ``n = round(thickness / dx)`` (at least 1) planes spaced ``thickness / n``: the rule of every
    layer and of the projectile's length.
    """
    n = max(1, int(round(thickness / dx)))
    return n, thickness / n


def projectile_half_plane(case: Case) -> float:
    """Half the projectile's plane spacing (m).

    The projectile's nose face lies this far below its lowest particle centres
    (:func:`solver.results.nose_and_tail`).
    """
    return 0.5 * planes_through(case.projectile.length, case.resolution.spacing)[1]


def _columns(xs: np.ndarray, keep=None) -> tuple[np.ndarray, np.ndarray]:
    gx, gy = np.meshgrid(xs, xs, indexing="ij")
    gx, gy = gx.ravel(), gy.ravel()
    if keep is not None:
        mask = keep(gx, gy)
        gx, gy = gx[mask], gy[mask]
    return gx, gy


def _stack(gx, gy, zs) -> np.ndarray:
    nz, nc = zs.size, gx.size
    pos = np.empty((nz * nc, 3))
    pos[:, 0] = np.tile(gx, nz)
    pos[:, 1] = np.tile(gy, nz)
    pos[:, 2] = np.repeat(zs, nc)
    return pos


def _projectile_columns(xs: np.ndarray, radius: float, quarter: bool):
    """Lattice columns (x, y) of the projectile's cross-section.

    Those nearest the axis whose total area is closest to pi r^2, whole rings of equal distance
    only, chosen on the quarter and mirrored for the full model.
    """
    q = xs[xs > 0]
    gx, gy = _columns(q)
    r2 = gx * gx + gy * gy
    order = np.argsort(r2, kind="stable")
    r2s = r2[order]
    dx2 = (q[1] - q[0]) ** 2 if q.size > 1 else (2 * q[0]) ** 2
    target = 0.25 * np.pi * radius * radius / dx2
    # candidate cuts: after each run of equal distance
    ends = np.nonzero(np.diff(r2s) > 1e-12 * r2s[-1])[0] + 1
    ends = np.append(ends, r2s.size)
    best = ends[np.argmin(np.abs(ends - target))]
    keep = order[:best]
    gx, gy = gx[keep], gy[keep]
    if not quarter:
        gx = np.concatenate([gx, -gx, -gx, gx])
        gy = np.concatenate([gy, gy, -gy, -gy])
    return gx, gy


def layer_planes(case: Case) -> dict[str, np.ndarray]:
    """The z of each lattice plane (m) of the projectile and of each layer.

    Keys ``projectile`` and ``layer_1`` .. ``layer_n`` (strike face first); for a two-layer
    target also ``ceramic`` and ``backing`` (the shorthand's names for layers 1 and 2).
    """
    dx = case.resolution.spacing
    length = case.projectile.length
    npz, dzp = planes_through(length, dx)
    out = {"projectile": projectile_gap(case) + (np.arange(npz) + 0.5) * dzp}
    top = 0.0
    layers = case.target.stack
    for k, layer in enumerate(layers, start=1):
        n, dz = planes_through(layer.thickness, dx)
        out[f"layer_{k}"] = top - (np.arange(n) + 0.5) * dz  # below the interface above
        top -= layer.thickness
    if len(layers) == 2:
        out["ceramic"], out["backing"] = out["layer_1"], out["layer_2"]
    return out


def wall_reach(case: Case) -> float:
    """How far above the anvil's face z = 0 a particle centre first feels the push wall (m).

    Half the contact distance, ``contact_distance * dx / 2`` (the rule of
    :func:`solver.sph.wall.wall_rate`: the wall acts as each particle's own mirror image
    would through the contact law).
    """
    from solver.config import sph_parameters

    return 0.5 * sph_parameters(case).contact_distance * case.resolution.spacing


def projectile_gap(case: Case) -> float:
    """Height of the projectile's nose face above the target's front face z = 0 (m).

    One spacing above a plate; on an anvil none (the rod starts touching it), except that on a
    push wall the lowest particle centre starts no closer than the wall's reach
    (:func:`wall_reach`), so that no overlap is stored at t = 0.
    """
    t, dx = case.target, case.resolution.spacing
    if not t.is_anvil:
        return dx
    if t.wall == "mirror":
        return 0.0
    half_plane = 0.5 * planes_through(case.projectile.length, dx)[1]
    return max(0.0, wall_reach(case) - half_plane)


def _carve_nose(case: Case, position: np.ndarray, gap: float) -> np.ndarray:
    """Which projectile particles lie inside its body of revolution (the nose carved)."""
    from solver.noses import nose_radius

    p = case.projectile
    if p.nose == "flat":
        return np.ones(len(position), dtype=bool)
    s = position[:, 2] - gap
    radius = np.array([nose_radius(p.nose, p.radius, float(v), p.nose_crh, p.nose_half_angle)
                       for v in s])
    in_nose = s < p.nose_length
    r2 = position[:, 0] ** 2 + position[:, 1] ** 2
    return ~in_nose | (r2 <= radius * radius)


def _tilt(case: Case, position: np.ndarray, gap: float) -> np.ndarray:
    """The projectile turned by ``obliquity + yaw`` about the y axis through its nose tip.

    Its axis (tip to tail) goes from +z to ``(-sin a, 0, cos a)``; then it is lifted so that
    its lowest particle lies as high as before.
    """
    a = case.projectile.tilt
    if a == 0.0:
        return position
    c, s = np.cos(a), np.sin(a)
    x, z = position[:, 0], position[:, 2] - gap
    out = position.copy()
    out[:, 0] = x * c - z * s
    out[:, 2] = gap + x * s + z * c
    out[:, 2] += position[:, 2].min() - out[:, 2].min()
    return out


def build_particles(case: Case, densities: Mapping[str, float] | None = None) -> ParticleSet:
    """The initial particles of a validated case.

    Parameters
    ----------
    case : Case
        A validated case (:func:`solver.config.load_case`).
    densities : Mapping[str, float], optional
        Reference density (kg/m^3) of each material name; by default the material library's
        (``solver.materials.get_material(name).density``).

    Returns
    -------
    ParticleSet
        Projectile particles first, then each layer's, strike face first.

    Examples
    --------
    >>> from solver.config import load_case
    >>> ps = build_particles(load_case(None, {"plate_mm": 20, "spacing_mm": 1, "quarter": True}))
    >>> ps.counts()["ceramic"]   # 10 x 10 columns x 3 planes
    300
    """
    proj, target = case.projectile, case.target
    layers = target.stack
    names = (proj.material, *(layer.material for layer in layers))
    if densities is None:
        from solver.materials import get_material

        densities = {name: float(get_material(name).density) for name in names}
    for name in names:
        if name not in densities:
            raise ValueError(f"no density for material {name!r}")
    dx = case.resolution.spacing
    quarter = case.run.quarter
    r = proj.radius
    if target.is_anvil:  # enough columns for the projectile's cross-section
        half_n = int(np.ceil(r / dx)) + 2
    else:
        half_n = max(1, int(round(0.5 * target.side / dx)))
    half = half_n * dx
    xs = _axis_points(half_n, dx, quarter)
    planes = layer_planes(case)
    gap = projectile_gap(case)

    px, py = _projectile_columns(xs, r, quarter)
    projectile = _stack(px, py, planes["projectile"])
    inside = _carve_nose(case, projectile, gap)
    projectile = _tilt(case, projectile[inside], gap)
    parts = [(projectile, proj.length, MAT_PROJECTILE, PROJECTILE)]
    if layers:
        tx, ty = _columns(xs)
        body = TARGET
        for k, layer in enumerate(layers, start=1):
            if k > 1 and not layer.bonded:
                body += 1
            parts.append((_stack(tx, ty, planes[f"layer_{k}"]), layer.thickness, k, body))
    position = np.concatenate([p[0] for p in parts])
    volume = np.concatenate(
        [np.full(len(p[0]), dx * dx * planes_through(p[1], dx)[1]) for p in parts]
    )
    n_proj = len(projectile)
    symmetry = 4 if quarter else 1
    if proj.nose == "flat":
        n_columns = px.size * symmetry
        volume_factor = np.pi * r * r / (n_columns * dx * dx)
    else:
        volume_factor = proj.volume / (volume[:n_proj].sum() * symmetry)
    volume[:n_proj] *= volume_factor
    material = np.concatenate([np.full(len(p[0]), p[2], dtype=np.int32) for p in parts])
    body = np.concatenate([np.full(len(p[0]), p[3], dtype=np.int32) for p in parts])
    density = np.array([densities[n] for n in names])[material]
    mass = density * volume
    velocity = np.zeros_like(position)
    theta = proj.obliquity
    if theta == 0.0:
        velocity[body == PROJECTILE, 2] = -proj.v0
    else:
        velocity[body == PROJECTILE, 0] = proj.v0 * np.sin(theta)
        velocity[body == PROJECTILE, 2] = -proj.v0 * np.cos(theta)

    fixed = np.zeros(len(position), dtype=bool)
    if layers and target.edge == "clamped":
        band = clamp_band(case)
        edge = np.maximum(np.abs(position[:, 0]), np.abs(position[:, 1])) > half - band
        fixed = edge & (body != PROJECTILE)
    return ParticleSet(
        position=position,
        velocity=velocity,
        volume=volume,
        mass=mass,
        density=density,
        material=material,
        body=body,
        fixed=fixed,
        materials=names,
        spacing=dx,
        h=case.resolution.h,
        plate_side=2.0 * half if layers else 0.0,
        quarter=quarter,
        projectile_volume_factor=float(volume_factor),
    )
