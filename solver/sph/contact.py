"""Contact between different bodies: a repulsive penalty force, never an attractive one.

Particles of different bodies do not see each other in the SPH sums (:mod:`.equations`). Three
laws (``SPHParameters.contact_normal``) push them apart: two of pair springs, ``"centres"`` and
``"surface"``, and ``"colour"`` (the default), a penalty on each particle's colour of the other
bodies, further below. The pair-spring laws: pairs (i, j) of different bodies push apart by a
penalty spring with a dashpot,

    k = kappa m_red (c_ij / r_c)^2,   m_red = m_i m_j / (m_i + m_j),
    r_c = contact_distance dx_ij      (dx_ij = h_ij / h_factor, the initial spacing),

acting only under overlap, the dashpot only while the pair approaches (ramped in over the first
5 % of r_c, so that the force is continuous in time, which keeps the leapfrog second order). The
force never pulls the bodies together (no tensile sticking) and the bodies separate freely. The
damping work heats both particles half-and-half, and the spring energy is reported by
:func:`contact_energy`, so the energy budget stays closed. ``contact_normal`` chooses how a pair
measures its overlap and which way it pushes.

``"centres"`` (the earlier law; Campbell, Vignjevic & Libersky 2000 [Campbell2000]): a pair
closer than r_c pushes along its line of centres x^ = (x_i - x_j)/r with

    F = [k d + 2 zeta sqrt(k m_red) min(1, d / (0.05 r_c)) max(0, -v_ij . x^)] x^,  d = r_c - r.

Two lattice faces sliding over each other then push along lines that tilt by up to 45 degrees
as the particles pass: a particle-scale roughness that acts as friction (tangential/normal
impulse 0.08-0.36 in oblique impacts, tests/sph/test_contact.py).

``"surface"`` (the default before the colour law): frictionless. Each particle near another body
carries the outward unit normal n of its own body's surface (from the gradient of the body's colour
function, sum_j V_j W_ij over its own body) and its flatness F, the kernel-weighted mean cosine
between its normal and its neighbours' (sum_j V_j W_ij n_i . n_j / sum_j V_j W_ij |n_j|^2), both
from the kinematic stage (:func:`.equations.kinematics`). Only the normal of a particle inside a
flat face (F >= 0.9, between the 0.85 of edges and the 0.99 of faces) is trusted. Hand sums over a
cubic lattice (cubic spline, h = 1.3 dx; tests/sph/test_contact.py): F = 1 inside a face and 0.993
two spacings from its edge, but 0.837 next to the edge, 0.845 on it and 0.795 at a corner; the
colour's level surfaces are rounded there (the normal next to an edge tilts by 4.75 degrees, on it
by 45), and a tilt theta shortens the gap to a partner at a tangential offset t by t sin(theta): a
contact felt before the faces touch. A pair pushes along the normal of the face it has, along the
mean of the two when both are faces,

    e = n_j,  -n_i,  or (n_j - n_i) / |n_j - n_i|     (e_ji = -e_ij: momentum conserved exactly),

the last only if both normals lie within 25 degrees of e (faces that face each other), and only
for a partner in front of the face, at a normal gap g = x_ij . e of at least r_c / 2 (overlaps
stay below 15 % of r_c up to 10 GPa: d / r_c ~ 2 P / (kappa rho c^2); a particle on a side face
sees the corner particles of the other body beside it, not in front). An edge that meets a face
takes the face's normal; pairs of edges, corners, faces at an angle or out of each other's front
keep the line of centres. (The mean of two edge normals, or an edge normal itself, tilts by up to
45 degrees from the faces that meet and measures gaps to the partners beside a particle far too
short: in the head-on collision of tests/sph/test_conservation.py that made 3 % of energy.)
It measures its overlap across the surfaces, d = r_c - g with the normal gap g = x_ij . e, and
shares the load with its neighbours on the surface by a weight w of the tangential offset t = x_ij
- g e: the 2D cubic spline (Monaghan & Lattanzio 1985) of smoothing length dx_ij, scaled by
dx_ij^2 so that its sum over a square lattice of spacing dx_ij is 1 (within 0.63 %, a hand sum:
tests/sph/test_contact.py). The pair's energy is U = 1/2 k w d^2 and its force the exact gradient
(for a given e),

    F_i = k w d e - 1/2 k d^2 w'(|t|) t/|t| + [2 zeta sqrt(k m_red) w ramp max(0, -v_ij . e)] e,

so the contact is conservative as the faces slide, and the energy of a particle on a flat face
does not depend on where it sits along the face (the sum of w is constant), which is exactly the
statement that the contact has no tangential force: the tangential terms of the pairs cancel over
the face. The normals are those of the last kinematic stage and are held fixed in the gradient:
the work of their turning (a dent forming under a block) is not accounted, -0.9 % of the energy in
the oblique impact of tests/sph/test_contact.py (+0.09 % with the normals frozen). A particle on
an aligned lattice face pushes as it did under the earlier law (the weights of its partners, all
at the same gap, add to 1). Used where r_c / 2 <= g < r_c. The tangential weight reaches 2 dx_ij,
inside the neighbour search radius 2h for h_factor >= 1.12 (r_c = dx). The normal that the simple
projection of the line-of-centres force would use, the mean (n_j - n_i)/2 everywhere, tilts by 23
degrees at an edge and there measures gaps to the neighbours' partners 0.4 dx too short: edge
particles then carried 3 times the load and the energy budget drifted by 3 % in the oblique
impact; projecting the line-of-centres force itself (keeping its corrugated magnitude) drifted it
by 16-39 % (a particle riding up the bumps gains normal energy that no tangential force paid for).

Friction is then a stated input, ``contact_friction`` mu (default 0): a force opposing the
tangential slip v_t = v_ij - (v_ij . e) e, of magnitude min(mu F_n, 2 sqrt(k m_red) w |v_t|)
with F_n the pair's normal force, i.e. Coulomb's law regularised at small slip by a critically
damped tangential dashpot (the normal dashpot's coefficient, which the CFL step resolves). Its
work heats both particles.

``"colour"`` (default): frictionless, and conservative as a function of the positions alone
(the surface law's thresholds and turning normals are not, docs/numerics.md). Each particle i
measures how far it has entered the other bodies by their colour at its position,

    phi_i = sum_{j of another body} V_j W(r_ij, h_ij),   V_j = dx_j^3 (the initial volume),

and the contact's energy is a penalty on the colour beyond the colour phi_c that a particle one
contact distance r_c outside a flat lattice face sees (:func:`lattice_colour`; 0.2302 for the
cubic spline at h = 1.3 dx, r_c = dx),

    U = sum_i m_i 1/2 K_i max(0, phi_i - phi_c)^2,   K_i = kappa c0_i^2 / (4 (g_c r_c / dx)^2),

g_c = dx |d phi / dz| at that gap (0.458), c0_i = sqrt(K / rho0) of the particle's material, so
that a face pair of lattice particles is as stiff as the pair springs above (k = kappa m_red
(c / r_c)^2, both bodies' penalties together). Its exact gradient is a central force per pair,

    F_i = -(m_i P_i V_j + m_j P_j V_i) grad_i W_ij = -F_j,   P_i = K_i max(0, phi_i - phi_c),

repulsive for every pair (P >= 0, dW/dr < 0), momentum-conserving, and, since U depends on the
positions only, energy-conserving to the time integration's error. Because phi sums a whole
kernel support of partners, its level sets are smooth: on a lattice face phi at the gap r_c varies
by +-0.0008 along the face (a gap ripple of 0.2 % of dx), where a pair spring's partners come and
go as the particles pass (the line of centres' roughness). The damping is Rayleigh's, on the rate
of the colour, phi_i' = sum_j V_j v_ij . grad_i W_ij, while it grows (the particle moves deeper):
P_i gains D_i = C_i ramp max(0, phi_i'), C_i = zeta sqrt(K_i) dx / g_c (zeta of critical for a
face pair; ramped over the first 5 % of r_c as the dashpot above), and the damping forces take
sum_i m_i D_i phi_i' >= 0 of kinetic energy, which heats particle i (its own term). Sliding along
a face leaves phi nearly unchanged, so neither the spring nor the damping resists it. A deep
overlap would weaken the push (phi saturates inside a body), but at the pair springs' stiffness
the overlaps stay small (tests/sph/test_contact.py: a block at 300 m/s onto a plate never comes
closer than half a spacing). ``contact_friction`` is not offered with this law.

Choice for the target: the ceramic and the aluminium backing are **bonded** (one body, two
materials, full SPH interaction across the interface, as an adhesive joint), and the projectile is
a separate body in contact with the target. tests/sph/test_contact.py shows both behaviours.
Eroded particles (``PairArrays.state``) are in contact with nothing.

.. [Campbell2000] J. Campbell, R. Vignjevic, L. Libersky, "A contact algorithm for smoothed
   particle hydrodynamics", CMAME 184 (2000) 49.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .equations import _rows, chunk_spans, reduce_spans
from .kernels import SIGMA, kernel_id, kernel_pair, kernel_values
from .pairs import ERODED

#: overlap (fraction of r_c) over which the contact damping is ramped in
DAMPING_RAMP = 0.05


#: flatness from which a particle counts as inside a flat face (module docstring)
FLAT_MIN = 0.9
#: least cosine between e and each of two face normals it is the mean of: cos 25 degrees
NORMALS_AGREE = math.cos(math.radians(25.0))
#: least normal gap, in r_c, of a partner in front of a face (module docstring)
GAP_MIN = 0.85
#: 2D cubic-spline normalisation 10 / (7 pi) (Monaghan & Lattanzio 1985)
SIGMA_2D = 10.0 / (7.0 * math.pi)


@njit(cache=True, inline="always")
def tangential_weight(q):
    """(w, dw/dq) of the tangential weight at q = |t| / dx: dx^2 W_2D(|t|, h = dx), support 2."""
    if q >= 2.0:
        return 0.0, 0.0
    if q < 1.0:
        return (SIGMA_2D * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
                SIGMA_2D * (-3.0 * q + 2.25 * q * q))
    u = 2.0 - q
    return SIGMA_2D * 0.25 * u * u * u, -SIGMA_2D * 0.75 * u * u


class ContactParameters(NamedTuple):
    """The contact law's parameters (:class:`~solver.sph.SPHParameters`' ``contact_*``).

    ``distance``: r_c in initial spacings; ``h_factor``: h / dx; ``stiffness``: kappa;
    ``damping``: zeta, the fraction of critical damping; ``surface``: 1.0 to push along the
    surface normals, 0.0 along the line of centres; ``friction``: Coulomb's mu; ``colour``:
    1.0 for the colour law, with ``colour_gap`` phi_c and ``colour_slope`` g_c of
    :func:`lattice_colour` at r_c and ``kernel`` the SPH kernel's id.
    """

    distance: float
    h_factor: float
    stiffness: float
    damping: float
    surface: float
    friction: float
    colour: float
    colour_gap: float
    colour_slope: float
    kernel: int


def contact_parameters(params) -> ContactParameters:
    """The :class:`ContactParameters` of an :class:`~solver.sph.SPHParameters` (as floats)."""
    kid = kernel_id(params.kernel)
    colour, slope = lattice_colour(kid, float(params.h_factor), float(params.contact_distance))
    return ContactParameters(float(params.contact_distance), float(params.h_factor),
                             float(params.contact_stiffness), float(params.contact_damping),
                             1.0 if params.contact_normal == "surface" else 0.0,
                             float(params.contact_friction),
                             1.0 if params.contact_normal == "colour" else 0.0,
                             colour, slope, kid)


@functools.lru_cache(maxsize=16)
def lattice_colour(kid: int, h_factor: float, gap: float) -> tuple[float, float]:
    """(phi, dx |d phi / dz|) that a point ``gap`` spacings outside a flat lattice face sees.

    phi = sum_j dx^3 W(|x - x_j|, h_factor dx) over the half-space lattice (spacing dx, its last
    plane at z = 0, the point at z = gap dx), averaged over a 4 x 4 grid of the point's
    positions along the face; the slope by central differences (+-1e-4 dx). Both are
    independent of dx.
    """
    h = float(h_factor)
    reach = int(np.ceil(2.0 * h + gap)) + 1
    n = np.arange(-reach, reach + 1, dtype=np.float64)
    zs = -np.arange(0, int(np.ceil(2.0 * h)) + 1, dtype=np.float64)
    lat = np.stack(np.meshgrid(n, n, zs, indexing="ij"), axis=-1).reshape(-1, 3)

    def colour(z):
        total = 0.0
        for a in range(4):
            for b in range(4):
                r = np.sqrt(((lat - (a / 4.0, b / 4.0, z)) ** 2).sum(axis=1))
                total += kernel_values(r, h, kid).sum()
        return total / 16.0

    step = 1e-4
    return colour(gap), abs(colour(gap + step) - colour(gap - step)) / (2.0 * step)


@njit(cache=True, inline="always", error_model="numpy")
def _pair(i, j, f, prm, zeta):
    """(force on i (3), spring energy, dissipated power) of a cross-body pair.

    ``zeta`` is the damping used (``prm.damping``, or 0 for the spring alone); the force and
    energy are the module docstring's, the power the damping and friction work, >= 0.
    """
    x, v, m, h, c, nrm = f.x, f.v, f.m, f.h, f.sound_speed, f.normal
    d0 = x[i, 0] - x[j, 0]
    d1 = x[i, 1] - x[j, 1]
    d2 = x[i, 2] - x[j, 2]
    r2 = d0 * d0 + d1 * d1 + d2 * d2
    dx = 0.5 * (h[i] + h[j]) / prm.h_factor
    rc = prm.distance * dx
    # out of reach: beyond r_c, or beyond the tangential weight's support 2 dx as well
    if r2 >= rc * rc + (4.0 * dx * dx if prm.surface != 0.0 else 0.0) or r2 == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    r = math.sqrt(r2)
    # line of centres: e = x^, overlap rc - r, no tangential weight
    e0, e1, e2 = d0 / r, d1 / r, d2 / r
    gap, w, dw, q = r, 1.0, 0.0, 0.0
    t0 = t1 = t2 = 0.0
    if prm.surface != 0.0:
        # the normal of a particle inside a flat face gives e
        flat_i = f.flatness[i] >= FLAT_MIN
        flat_j = f.flatness[j] >= FLAT_MIN
        a = 0.5 if flat_i and flat_j else (1.0 if flat_j else 0.0)
        s0 = a * nrm[j, 0] - (1.0 - a) * nrm[i, 0]
        s1 = a * nrm[j, 1] - (1.0 - a) * nrm[i, 1]
        s2 = a * nrm[j, 2] - (1.0 - a) * nrm[i, 2]
        s = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        # two faces: only if they face each other (each normal within 25 degrees of e)
        if (flat_i or flat_j) and s > 0.0 and (not (flat_i and flat_j) or min(
                nrm[j, 0] * s0 + nrm[j, 1] * s1 + nrm[j, 2] * s2,
                -(nrm[i, 0] * s0 + nrm[i, 1] * s1 + nrm[i, 2] * s2)) >= NORMALS_AGREE * s):
            g_e = (d0 * s0 + d1 * s1 + d2 * s2) / s
            if g_e >= GAP_MIN * rc:  # in front of the face
                e0, e1, e2 = s0 / s, s1 / s, s2 / s
                gap = g_e
                t0, t1, t2 = d0 - gap * e0, d1 - gap * e1, d2 - gap * e2
                q = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2) / dx
                w, dw = tangential_weight(q)
    if gap >= rc or w == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    m_red = m[i] * m[j] / (m[i] + m[j])
    cij = 0.5 * (c[i] + c[j])
    k = prm.stiffness * m_red * (cij / rc) ** 2
    overlap = rc - gap
    energy = 0.5 * k * w * overlap * overlap
    u0 = v[i, 0] - v[j, 0]
    u1 = v[i, 1] - v[j, 1]
    u2 = v[i, 2] - v[j, 2]
    vn = u0 * e0 + u1 * e1 + u2 * e2
    f_damp = 0.0
    if vn < 0.0:
        ramp = min(1.0, overlap / (DAMPING_RAMP * rc))
        f_damp = -2.0 * zeta * math.sqrt(k * m_red) * w * ramp * vn
    fn = k * w * overlap + f_damp
    f0, f1, f2 = fn * e0, fn * e1, fn * e2
    if q > 0.0:  # -dU/dx_i along the tangential offset: -1/2 k d^2 (dw/dq) t / (|t| dx)
        ft = -0.5 * k * overlap * overlap * dw / (q * dx * dx)
        f0 += ft * t0
        f1 += ft * t1
        f2 += ft * t2
    power = -f_damp * vn
    if prm.friction > 0.0:
        s0 = u0 - vn * e0
        s1 = u1 - vn * e1
        s2 = u2 - vn * e2
        vt = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        if vt > 0.0:
            fr = min(prm.friction * fn, 2.0 * math.sqrt(k * m_red) * w * vt)
            f0 -= fr * s0 / vt
            f1 -= fr * s1 / vt
            f2 -= fr * s2 / vt
            power += fr * vt
    return f0, f1, f2, energy, power


@njit(cache=True, parallel=True, error_model="numpy")
def contact_rate(pairs, f, prm, nchunk=1, spans=None):
    """Contact acceleration, damping heat rate and spring energy of the owned rows.

    ``pairs`` a half :class:`~solver.sph.pairs.NeighbourList`, ``f`` the
    :class:`~solver.sph.pairs.PairArrays`, ``prm`` the :class:`ContactParameters`. Each pair
    pushes both ends (a ghost end only feels it on its owner). The spring energy of each row is
    that of the pairs in its list, counted as :func:`contact_energy` counts them (its sum is
    that function's value, so the energy budget needs no pair loop of its own).

    Returns
    -------
    accel : (n_owned, 3) [m/s^2]
    heat : (n_owned,) [W/kg]
    spring : (n_owned,) [J]
    """
    n_owned, offsets, indices = pairs
    m, body, state = f.m, f.body, f.state
    if spans is None:
        spans = chunk_spans(pairs, nchunk)
    bounds, first, start = spans
    buf = np.zeros((start[nchunk], 4))
    spring = np.zeros(n_owned)  # row i's pairs only: each row is written by one chunk
    for ch in prange(nchunk):
        lo, hi = bounds[ch], bounds[ch + 1]
        o = start[ch] - first[ch]  # buffer row of row 0 in this chunk's span
        for i in range(lo, hi):
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                if body[j] == body[i] or (state[i] | state[j]) & ERODED:
                    continue
                f0, f1, f2, energy, power = _pair(i, j, f, prm, prm.damping)
                spring[i] += energy if j < n_owned else 0.5 * energy
                if f0 == 0.0 and f1 == 0.0 and f2 == 0.0:
                    continue
                buf[o + i, 0] += f0 / m[i]
                buf[o + i, 1] += f1 / m[i]
                buf[o + i, 2] += f2 / m[i]
                buf[o + i, 3] += 0.5 * power / m[i]
                if j < n_owned:
                    buf[o + j, 0] -= f0 / m[j]
                    buf[o + j, 1] -= f1 / m[j]
                    buf[o + j, 2] -= f2 / m[j]
                    buf[o + j, 3] += 0.5 * power / m[j]
    out = reduce_spans(buf, first, start, n_owned)
    return out[:, :3].copy(), out[:, 3].copy(), spring


@njit(cache=True, parallel=True, error_model="numpy")
def contact_energy(pairs, f, prm):
    """Spring energy stored in the contact pairs [J], from a half neighbour list.

    A pair with a ghost (across a symmetry plane) counts one half: the other half belongs to the
    mirrored part of the model.
    """
    n_owned, offsets, indices = pairs
    body, state = f.body, f.state
    e = np.zeros(n_owned)
    for i in prange(n_owned):
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            if body[j] == body[i] or (state[i] | state[j]) & ERODED:
                continue
            _f0, _f1, _f2, ej, _p = _pair(i, j, f, prm, 0.0)
            e[i] += ej if j < n_owned else 0.5 * ej
    return e.sum()


# --- the colour law (module docstring, ``contact_normal = "colour"``) ---------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _colour_pair(i, j, f, prm):
    """(x_i - x_j (3), (1/r) dW/dr, W) of a pair that the colour law sums.

    W = 0 (and nothing else computed) for a pair of one body or with an eroded particle; W is
    also 0 out of reach.
    """
    if f.body[j] == f.body[i] or (f.state[i] | f.state[j]) & ERODED:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    x, h = f.x, f.h
    d0 = x[i, 0] - x[j, 0]
    d1 = x[i, 1] - x[j, 1]
    d2 = x[i, 2] - x[j, 2]
    r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    hij = 0.5 * (h[i] + h[j])
    g, w = kernel_pair(r, 1.0 / hij, prm.kernel)
    return d0, d1, d2, g, SIGMA[prm.kernel] / (hij * hij * hij) * w


@njit(cache=True, parallel=True, error_model="numpy")
def colour_load(pairs, f, prm, rows, slot, mat, c0, nchunk=1):
    """Each owned row's colour penalty: (load P_i + D_i [J/kg], damping heat [W/kg], energy [J]).

    ``rows`` the owned rows with a neighbour of another body (``slot[rows[a]] == a``, the
    compact slots of :func:`.equations.contact_slots`), ``mat`` (n_owned,) each row's material
    and ``c0`` each material's reference sound speed. The colour and its rate sum over every
    pair of the half list (a ghost partner counts for the owned end only: its own sum is its
    owner's). Rows outside ``rows`` get 0.
    """
    n_owned, offsets, indices = pairs
    v, h = f.v, f.h
    n_near = rows.shape[0]
    buf = np.zeros((nchunk, n_near, 2))
    vol = 1.0 / (prm.h_factor * prm.h_factor * prm.h_factor)
    for ch in prange(nchunk):
        lo, hi = _rows(ch, nchunk, n_near)
        for a in range(lo, hi):
            i = rows[a]
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                d0, d1, d2, g, w = _colour_pair(i, j, f, prm)
                if w == 0.0:
                    continue
                # v_ij . grad_i W_ij (the same for j: both factors change sign)
                vg = g * ((v[i, 0] - v[j, 0]) * d0 + (v[i, 1] - v[j, 1]) * d1
                          + (v[i, 2] - v[j, 2]) * d2)
                vj = vol * h[j] * h[j] * h[j]
                buf[ch, a, 0] += vj * w
                buf[ch, a, 1] += vj * vg
                if j < n_owned:
                    b = slot[j]
                    vi = vol * h[i] * h[i] * h[i]
                    buf[ch, b, 0] += vi * w
                    buf[ch, b, 1] += vi * vg
    load = np.zeros(n_owned)
    heat = np.zeros(n_owned)
    energy = np.zeros(n_owned)
    ramp_span = DAMPING_RAMP * prm.colour_slope * prm.distance  # colour of 5 % of r_c
    for a in prange(n_near):
        phi = 0.0
        rate = 0.0
        for ch in range(nchunk):
            phi += buf[ch, a, 0]
            rate += buf[ch, a, 1]
        s = phi - prm.colour_gap
        if s <= 0.0:
            continue
        i = rows[a]
        c = c0[mat[i]]
        stiff = prm.stiffness * c * c / (
            4.0 * (prm.colour_slope * prm.distance) ** 2)
        load[i] = stiff * s
        energy[i] = 0.5 * f.m[i] * stiff * s * s
        if rate > 0.0 and prm.damping > 0.0:
            damp = prm.damping * math.sqrt(stiff) * (h[i] / prm.h_factor) / prm.colour_slope
            d = damp * min(1.0, s / ramp_span) * rate
            load[i] += d
            heat[i] = d * rate
    return load, heat, energy


@njit(cache=True, parallel=True, error_model="numpy")
def colour_rate(pairs, f, prm, rows, slot, load, nchunk=1):
    """Contact acceleration (n_owned, 3) [m/s^2] of the colour law, from every row's ``load``.

    ``load`` (owned rows, then the ghosts: :func:`colour_load`'s, gathered like any field);
    ``rows`` and ``slot`` as :func:`colour_load`'s.
    """
    n_owned, offsets, indices = pairs
    m, h = f.m, f.h
    n_near = rows.shape[0]
    buf = np.zeros((nchunk, n_near, 3))
    vol = 1.0 / (prm.h_factor * prm.h_factor * prm.h_factor)
    for ch in prange(nchunk):
        lo, hi = _rows(ch, nchunk, n_near)
        for a in range(lo, hi):
            i = rows[a]
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                if load[i] == 0.0 and load[j] == 0.0:
                    continue
                d0, d1, d2, g, w = _colour_pair(i, j, f, prm)
                if w == 0.0:
                    continue
                # F_i = -(m_i P_i V_j + m_j P_j V_i) grad_i W_ij, grad_i W_ij = g (x_i - x_j)
                c = -(m[i] * load[i] * vol * h[j] * h[j] * h[j]
                      + m[j] * load[j] * vol * h[i] * h[i] * h[i]) * g
                buf[ch, a, 0] += c * d0 / m[i]
                buf[ch, a, 1] += c * d1 / m[i]
                buf[ch, a, 2] += c * d2 / m[i]
                if j < n_owned:
                    b = slot[j]
                    buf[ch, b, 0] -= c * d0 / m[j]
                    buf[ch, b, 1] -= c * d1 / m[j]
                    buf[ch, b, 2] -= c * d2 / m[j]
    accel = np.zeros((n_owned, 3))
    for a in prange(n_near):
        for ch in range(nchunk):
            for q in range(3):
                accel[rows[a], q] += buf[ch, a, q]
    return accel
