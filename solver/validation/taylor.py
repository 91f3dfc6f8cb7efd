"""Measures of a Taylor rod from its final particle positions: length, mushroom, W and profile.

Pure numpy (scipy only to estimate a missing spacing). Inputs in SI (m); the measures are
returned in mm, as the published shots give them (:mod:`solver.validation.data`).

Conventions
-----------
The rod stands on an anvil whose face is the plane ``x[axis] = anvil`` (default: z = 0), the rod
on the side ``direction`` (+1: the rod lies at ``z >= anvil``, as a rod fired in -z onto an anvil
at z = 0, the project's impact convention). The rod's axis is the line through ``centre`` (the
other two coordinates, default 0, 0) along ``axis``. A particle's *height* is its distance from
the anvil along the axis, ``h = direction * (x[axis] - anvil)``, its *radius* its distance from the
axis, ``sqrt(u^2 + v^2)`` in the other two coordinates: a quarter model (particles only in
u >= 0, v >= 0) needs no correction.

Particles stand for cells of one spacing ``dx``: the material's surface lies half a spacing beyond
the outermost particle centres. Hence the ``+ dx/2`` in every measure below (the convention of
:func:`solver.results.nose_and_tail` for the projectile's nose).

Definitions
-----------
Main piece
    The rod's largest connected piece (:func:`solver.fragments.largest_fragment`): particles
    joined by chains of links shorter than the kernel's reach, 2 h
    (:data:`MAIN_PIECE_LINK_SPACINGS` spacings at the default h = 1.3 dx), so that particles
    that still interact are one piece, also where a mushroom's rim has spread them apart. The
    experiments measure the recovered rod, so debris thrown off a fractured foot does not count.
    Every measure below is of the main piece; ``main_piece_fraction`` says how much of the rod
    it holds (1 for a rod in one piece).
Impact face
    ``h_face = min(h) - dx/2``: the lowest particle centre less half a spacing. For a rod resting
    on the anvil this is the anvil (``face_offset_mm`` reports ``h_face``, which is ~0 then;
    positive if the rod bounced off). Lengths and heights below count from the impact face, as in
    the experiments (measured on the recovered rod).
Final length L_f
    The height of the top particle plane plus half a spacing, less ``h_face``. The top plane is
    the set of particles within half a spacing of the highest particle whose slab of +-dx/2
    holds at least ``max(3, min_plane_fraction * n_ref)`` particles; its height is the median
    height of those particles. ``n_ref`` is the population of one lattice plane of the
    undeformed rod, ``N dx / L0`` (N the rod's particles, debris included), when ``l0`` is
    given; without it, the median slab population over all particles, which a mushroom holding
    most of the rod inflates: a rod flattened to a wide sheet with a thin tail standing on it
    would be read as the sheet alone. A few stray particles above the rod do not count, and a
    slightly uneven top plane gives its median. For a lattice of planes at (k + 1/2) dx over the
    face, L_f is exactly the lattice's length n dx.
Profile
    Bins of one spacing in height from the impact face, ``[h_face + k dx, h_face + (k+1) dx)``.
    In each bin the outline radius (below) of its particles, at the mean height of the particles
    that make the outline (the *rim*): points (z_k, r_k) of the profile. Empty bins are left out.
Outline radius of a layer
    The layer's particles are sorted into azimuthal sectors of equal angle, aligned with the
    quadrants (the quarter model's sectors are exactly the full model's first-quadrant sectors),
    each spanning at least :data:`SECTOR_ARC_SPACINGS` spacings of arc at the layer's outer
    radius (the 0.9 quantile of its particles' radii, :data:`SECTOR_RADIUS_QUANTILE`). In each
    sector the outermost particle radius plus dx/2 is the outline there, ``R_i``; the outline
    radius is that of the disc of equal area, ``sqrt(mean(R_i^2))`` over the occupied sectors.
    For a round layer it is the outermost radius plus dx/2; for a footprint imprinted with the
    square lattice (four lobes) it is its equal-area disc, and one stray particle moves only its
    own sector. The plain outermost radius plus dx/2 is reported beside it (``_max``). Why not
    the area of the particles (``N dx^2``)? In the mushroom the particles spread apart radially,
    so their count underestimates the footprint; the outline does not depend on how densely the
    layer is filled. On square-lattice cylinders cut at ``x^2 + y^2 <= R^2`` (the tests) the
    outline radius exceeds R by 0.1-0.3 dx and the outermost radius by 0.4-0.5 dx.
Mushroom diameter D_m
    Twice the outline radius of the first profile bin: the particles within half a spacing of the
    lowest particle centre (the layer on the anvil). That layer's rim lies dx/2 above the face,
    so a footprint that flares steeply at the face is read smaller by about |dr/dz| dx/2.
W
    Twice the profile radius at height 0.2 L0 above the impact face, linearly interpolated
    between the profile points (NaN without ``l0``, or outside the profile).
Undeformed length X
    The length of the rod's rear part behind the plastic zone, as the experiments measure it on
    the recovered rod (the part that kept its diameter): L_f less the height of the plastic
    front, the top of the run of deformed profile bins that starts at the impact face. A bin is
    deformed when the mean equivalent plastic strain of its particles is at least
    :data:`PLASTIC_THRESHOLD` (0.2 %, the offset that defines a yield strength: a mean radial
    strain of 0.1 %, 8 um on a 7.62 mm rod). Bins above the front that yield a little (the
    short rods' rear ends, where the reflected waves meet the free corner: mean 0.1-0.4 %) do
    not move it: X is the length behind the plastic zone that grows from the impact face, as
    the experiments define it. X is a whole number of
    spacings less the top plane's own offset, so it is known to one spacing; below half a
    spacing it is 0 (the rod yielded through). NaN without the plastic strains.

Examples
--------
>>> import numpy as np
>>> dx = 0.5e-3
>>> g = (np.arange(-8, 8) + 0.5) * dx
>>> X, Y, Z = np.meshgrid(g, g, (np.arange(40) + 0.5) * dx, indexing="ij")
>>> keep = np.hypot(X, Y) <= 3.81e-3
>>> pos = np.column_stack([X[keep], Y[keep], Z[keep]])
>>> m = measure_taylor_rod(pos, dx, l0=20e-3)
>>> round(m.final_length_mm, 6)
20.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver.fragments import largest_fragment
from solver.sph.kernels import SUPPORT
from solver.sph.parameters import SPHParameters

#: sector arc at the outermost radius, in particle spacings: at least two lattice columns of the
#: outline fall into each sector, so that no sector is empty or defined by an inner particle
SECTOR_ARC_SPACINGS = 2.0
#: the layer radius (a quantile of its particles' radii) at which that arc is measured
SECTOR_RADIUS_QUANTILE = 0.9
#: the main piece's link in spacings: the kernel's reach, SUPPORT h, at the default h / dx
MAIN_PIECE_LINK_SPACINGS = SUPPORT * SPHParameters.h_factor
#: a top plane must hold at least this fraction of one plane of the undeformed rod
MIN_PLANE_FRACTION = 0.1
#: mean plastic strain of a profile bin at and above which the bin counts as deformed (for the
#: undeformed length X): the 0.2 % offset of a yield strength's definition
PLASTIC_THRESHOLD = 0.002
#: fraction of the initial length, from the impact face, at which W is measured (the data's
#: definition, ``solver/data/validation/README.md``)
W_HEIGHT_FRACTION = 0.2

_MM = 1e3


@dataclass(frozen=True)
class TaylorMeasures:
    """The measures of a deformed Taylor rod (mm; see the module's definitions).

    Attributes
    ----------
    final_length_mm : float
        Final length L_f, top plane + dx/2 less the impact face.
    mushroom_diameter_mm : float
        Equal-area outline diameter of the layer on the anvil.
    mushroom_diameter_max_mm : float
        Outermost-particle diameter (+ dx) of that layer.
    w_mm : float
        Diameter at 0.2 L0 from the impact face (NaN without ``l0``).
    w_height_mm : float
        The height of W above the impact face, 0.2 L0 (NaN without ``l0``).
    undeformed_length_mm : float
        Undeformed length X of the rear part (NaN without the plastic strains).
    profile_z_mm, profile_radius_mm, profile_radius_max_mm : ndarray
        The profile: rim height above the impact face, outline radius and outermost radius
        (+ dx/2) of each occupied bin.
    profile_count : ndarray of int
        Particles in each bin.
    spacing_mm : float
        The particle spacing used.
    face_offset_mm : float
        Height of the impact face above the anvil plane.
    quarter : bool
        Whether the particles were measured as a quarter model.
    n_particles : int
        Particles measured (those of the main piece).
    main_piece_fraction : float
        The main piece's share of the rod's particles.
    """

    final_length_mm: float
    mushroom_diameter_mm: float
    mushroom_diameter_max_mm: float
    w_mm: float
    w_height_mm: float
    undeformed_length_mm: float
    profile_z_mm: np.ndarray
    profile_radius_mm: np.ndarray
    profile_radius_max_mm: np.ndarray
    profile_count: np.ndarray
    spacing_mm: float
    face_offset_mm: float
    quarter: bool
    n_particles: int
    main_piece_fraction: float = 1.0

    def to_dict(self) -> dict:
        """The measures as plain Python values (lists for the profile), JSON-ready but NaN."""
        out = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            out[name] = value.tolist() if isinstance(value, np.ndarray) else value
        return out


def estimate_spacing(positions) -> float:
    """The median nearest-neighbour distance of the particles (m).

    For a lattice it is the spacing; in a deformed rod the undeformed rear part dominates the
    median. Pass the run's spacing where it is known.
    """
    from scipy.spatial import cKDTree

    x = np.asarray(positions, dtype=float)
    if x.shape[0] < 2:
        raise ValueError("at least two particles are needed to estimate a spacing")
    dist, _ = cKDTree(x).query(x, k=2)
    return float(np.median(dist[:, 1]))


def _outline(u: np.ndarray, v: np.ndarray, h: np.ndarray, dx: float, quarter: bool):
    """Equal-area outline radius, outermost radius (both + dx/2) and rim height of a layer."""
    r = np.hypot(u, v)
    r_max = float(r.max())
    # the sectors' size from a quantile, not the maximum, so that one stray particle far out
    # does not make the sectors too narrow for the true outline ("inverted_cdf": the same value
    # for a quarter model and its four mirrored copies)
    r_ref = float(np.quantile(r, SECTOR_RADIUS_QUANTILE, method="inverted_cdf"))
    per_quadrant = max(1, int(math.floor(0.5 * math.pi * r_ref / (SECTOR_ARC_SPACINGS * dx))))
    width = 0.5 * math.pi / per_quadrant
    n_sectors = per_quadrant * (1 if quarter else 4)
    theta = np.mod(np.arctan2(v, u), 2.0 * math.pi)
    sector = np.clip(np.floor(theta / width).astype(np.int64), 0, n_sectors - 1)
    # outermost particle of each sector: sort by (sector, r) and take each sector's last
    order = np.lexsort((r, sector))
    s_sorted = sector[order]
    last = np.nonzero(np.diff(np.append(s_sorted, n_sectors)))[0]
    rim = order[last]
    outline = r[rim] + 0.5 * dx
    return (float(np.sqrt(np.mean(outline**2))), r_max + 0.5 * dx, float(np.mean(h[rim])))


def _top_plane_height(h_sorted: np.ndarray, dx: float, min_plane_fraction: float,
                      plane_population: float | None = None) -> float:
    """Median height of the top particle plane (see the module's definition of L_f)."""
    lo = np.searchsorted(h_sorted, h_sorted - 0.5 * dx, side="left")
    hi = np.searchsorted(h_sorted, h_sorted + 0.5 * dx, side="right")
    population = hi - lo
    n_ref = float(np.median(population)) if plane_population is None else plane_population
    need = max(3.0, min_plane_fraction * n_ref)
    full = np.nonzero(population >= need)[0]
    if full.size == 0:
        raise ValueError("no particle plane holds enough particles to be the rod's top "
                         f"(at least {need:g} within +-dx/2); is the spacing right?")
    top = h_sorted[full[-1]]
    plane = h_sorted[(h_sorted >= top - 0.5 * dx) & (h_sorted <= top + 0.5 * dx)]
    return float(np.median(plane))


def measure_taylor_rod(
    positions,
    spacing: float | None = None,
    *,
    l0: float | None = None,
    mask=None,
    plastic_strain=None,
    axis: int = 2,
    anvil: float = 0.0,
    direction: int = 1,
    centre: tuple[float, float] = (0.0, 0.0),
    quarter: bool | None = None,
    min_plane_fraction: float = MIN_PLANE_FRACTION,
    main_piece: bool = True,
    link: float | None = None,
) -> TaylorMeasures:
    """Final length, mushroom diameter, W and profile of a rod on an anvil.

    Parameters
    ----------
    positions : array_like (N, 3)
        Final particle positions (m).
    spacing : float, optional
        The particle spacing dx (m); default :func:`estimate_spacing`.
    l0 : float, optional
        The rod's initial length (m), for W at 0.2 L0 from the impact face.
    mask : array_like (N,) of bool, optional
        The rod's particles (e.g. ``body == PROJECTILE``); default all.
    plastic_strain : array_like (N,), optional
        Equivalent plastic strain of every particle (the rows of ``positions``), for the
        undeformed length X.
    axis : {0, 1, 2}
        The coordinate along the rod's axis.
    anvil : float
        The anvil face's coordinate along ``axis`` (m).
    direction : {1, -1}
        The side of the anvil the rod lies on (+1: at coordinates >= ``anvil``).
    centre : (float, float)
        The rod axis's other two coordinates (m), in increasing coordinate order (x, y for
        ``axis=2``).
    quarter : bool, optional
        Measure as a quarter model (particles in the first quadrant about ``centre`` only);
        default: True when every particle lies in it.
    min_plane_fraction : float
        See the module's definition of L_f.
    main_piece : bool
        Measure the rod's largest connected piece (default; the module's definitions); False
        measures every particle given.
    link : float, optional
        The main piece's link length (m); default :data:`MAIN_PIECE_LINK_SPACINGS` spacings
        (pass the run's SUPPORT h where h / dx is not the default).

    Returns
    -------
    TaylorMeasures

    Raises
    ------
    ValueError
        No particles, a bad axis/direction/spacing/l0, or particles outside the first quadrant
        with ``quarter=True``.
    """
    x = np.asarray(positions, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"positions must be an (N, 3) array, got shape {x.shape}")
    eps = None
    if plastic_strain is not None:
        eps = np.asarray(plastic_strain, dtype=float)
        if eps.shape != (x.shape[0],):
            raise ValueError(f"plastic_strain must have shape ({x.shape[0]},), got {eps.shape}")
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (x.shape[0],):
            raise ValueError(f"mask must have shape ({x.shape[0]},), got {mask.shape}")
        x = x[mask]
        eps = None if eps is None else eps[mask]
    if x.shape[0] == 0:
        raise ValueError("no particles to measure")
    if axis not in (0, 1, 2):
        raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
    if direction not in (1, -1):
        raise ValueError(f"direction must be +1 or -1, got {direction!r}")
    dx = estimate_spacing(x) if spacing is None else float(spacing)
    if not (math.isfinite(dx) and dx > 0):
        raise ValueError(f"spacing must be a finite length > 0 m, got {spacing!r}")
    if l0 is not None and not (math.isfinite(l0) and l0 > 0):
        raise ValueError(f"l0 must be a finite length > 0 m, got {l0!r}")
    n_rod = x.shape[0]
    if main_piece:
        reach = MAIN_PIECE_LINK_SPACINGS * dx if link is None else float(link)
        if not (math.isfinite(reach) and reach > 0):
            raise ValueError(f"link must be a finite length > 0 m, got {link!r}")
        keep = largest_fragment(x, np.ones(n_rod), reach)
        x = x[keep]
        eps = None if eps is None else eps[keep]
    others = [i for i in (0, 1, 2) if i != axis]
    u = x[:, others[0]] - float(centre[0])
    v = x[:, others[1]] - float(centre[1])
    h = direction * (x[:, axis] - float(anvil))
    in_first = bool(np.all(u >= 0) and np.all(v >= 0))
    if quarter is None:
        quarter = in_first
    elif quarter and not in_first:
        raise ValueError("quarter=True but some particles lie outside the first quadrant "
                         "about the axis (u < 0 or v < 0)")

    face = float(h.min()) - 0.5 * dx
    hr = h - face  # heights above the impact face
    order = np.argsort(hr, kind="stable")
    # one plane of the undeformed rod: N dx / L0 particles (see the definition of L_f)
    plane_population = None if l0 is None else n_rod * dx / float(l0)
    top = _top_plane_height(hr[order], dx, float(min_plane_fraction), plane_population)
    final_length = top + 0.5 * dx

    # profile: bins of one spacing from the impact face
    n_bins = int(math.floor(float(hr.max()) / dx)) + 1
    which = np.minimum(np.floor(hr / dx).astype(np.int64), n_bins - 1)
    by_bin = np.argsort(which, kind="stable")
    edges = np.searchsorted(which[by_bin], np.arange(n_bins + 1))
    z_p, r_p, rmax_p, n_p = [], [], [], []
    front = 0.0  # the plastic front: top of the deformed bins from the impact face up
    at_front = eps is not None
    for k in range(n_bins):
        idx = by_bin[edges[k]:edges[k + 1]]
        if idx.size == 0:
            continue
        if at_front:
            if float(eps[idx].mean()) >= PLASTIC_THRESHOLD:
                front = (k + 1) * dx
            else:
                at_front = False
        r_eq, r_out, z_rim = _outline(u[idx], v[idx], hr[idx], dx, quarter)
        z_p.append(z_rim)
        r_p.append(r_eq)
        rmax_p.append(r_out)
        n_p.append(idx.size)
    z_p, r_p, rmax_p = np.array(z_p), np.array(r_p), np.array(rmax_p)

    if l0 is None:
        w = w_height = math.nan
    else:
        w_height = W_HEIGHT_FRACTION * float(l0)
        inside = z_p.size and z_p[0] <= w_height <= z_p[-1]
        w = 2.0 * float(np.interp(w_height, z_p, r_p)) if inside else math.nan

    undeformed = math.nan
    if eps is not None:  # less than half a spacing is not resolved: the rod yielded through
        undeformed = final_length - front if final_length - front >= 0.5 * dx else 0.0
    return TaylorMeasures(
        final_length_mm=final_length * _MM,
        mushroom_diameter_mm=2.0 * r_p[0] * _MM,
        mushroom_diameter_max_mm=2.0 * rmax_p[0] * _MM,
        w_mm=w * _MM,
        w_height_mm=w_height * _MM,
        undeformed_length_mm=undeformed * _MM,
        profile_z_mm=z_p * _MM,
        profile_radius_mm=r_p * _MM,
        profile_radius_max_mm=rmax_p * _MM,
        profile_count=np.array(n_p, dtype=np.int64),
        spacing_mm=dx * _MM,
        face_offset_mm=face * _MM,
        quarter=bool(quarter),
        n_particles=int(x.shape[0]),
        main_piece_fraction=x.shape[0] / n_rod,
    )
