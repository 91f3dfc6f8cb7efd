"""The SPH equations for solids, one njit function per term, acting on arrays.

Conventions (docs/conventions.md): symmetric tensors as [..., 6] in the order xx, yy, zz, xy,
yz, zx; spin as [..., 3] W_xy, W_yz, W_zx; stress positive in tension, sigma = -p I + S.
Pair loops take the neighbour list and the particle arrays as two grouped arguments
(:class:`~solver.sph.pairs.NeighbourList`, :class:`~solver.sph.pairs.PairArrays`) and run over
the first ``n_owned`` rows with a *half* CSR neighbour list (each pair once,
:func:`solver.sph.neighbours.build_neighbours` with ``half=True``); later rows are ghosts,
whose pairs are listed once from the owned side and act on the owned particle only. Each pair is
evaluated once and added to both ends, into per-chunk buffers (one chunk of rows per prange
iteration, no races) that are summed at the end; ``nchunk`` (default 1, serial) is what
:func:`n_chunks` gives for the numba thread count. Only pairs in the same
body interact here; different bodies meet through :mod:`solver.sph.contact`.

Artificial viscosity
--------------------
Three forms (``SPHParameters.av``); the default is ``"bulk"`` (docs/numerics.md has the
measurements behind the choice):

``"bulk"``
    The hydrocode treatment: a viscous pressure on the velocity divergence only, applied to the
    volume change and not to shear [VNR1950]_ [Landshoff1955]_, q_i = rho_i h_i (c_q h_i d_i^2
    - c_l c_i d_i) for d_i = tr L_i < 0 (:func:`bulk_viscosity`, from the midpoint velocity
    gradient of the kinematic stage), entering the momentum sum as the pressure term
    (q_i/rho_i^2 + q_j/rho_j^2) and heating particle i by q_i/rho_i^2 sum_j m_j v_ij . grad_i W_ij
    (its share of the pair's work: momentum and energy exact). c_l = 3/10 alpha, c_q = 3/14 beta:
    in uniaxial strain (a plane shock) the continuum limit of the Monaghan pair sum is the
    viscous stress -rho h (3/10 alpha c |d| + 3/14 beta h d^2), so the shock strength of the
    Monaghan AV with the same alpha, beta is kept.
    A divergence alone cannot see motion on the particle scale (a zig-zag mode has no kernel
    divergence; Monaghan & Gingold 1983, J. Comput. Phys. 52, 374, found bulk viscosities in
    SPH leave the shocked particles oscillating): measured here, q alone left a post-shock
    scatter of 2.7 % of u_p in the flyer plate (Monaghan 0.4 %), and with the artificial
    stress feeding on that motion a Taylor rod went unstable. So the Monaghan Pi_ij is kept for
    the part of a pair's approach that the smooth flow does not explain: it acts on
    min(|v_ij . x_ij|, |v_ij . x_ij - x_ij . D_ij . x_ij|) of an approaching pair, with D_ij the
    mean of the two particles' midpoint strain rates. For any linear velocity field (shear,
    rotation, uniform compression, which q covers) the remainder is zero, up to the lattice's
    error in D (0.65 % in the interior: 0.65 MPa at 1e5 1/s in Al 6061 at 1 mm); particle-scale
    motion and the unresolved jump of a shock keep their damping. Like the reconstruction of
    the relative velocity to the pair's midpoint in [Rosswog2015]_, without a limiter since q
    carries the smooth compression. Pi_ij is never larger than the Monaghan form's for the pair,
    and acts only while the pair approaches, so it heats.
``"monaghan"``
    Pi_ij of [Monaghan1992]_ on every approaching pair, shear included.
``"balsara"``
    Pi_ij (f_i + f_j)/2 with the switch of [Balsara1995]_ (:func:`balsara_factor`): off in
    simple shear and rotation, but on in irrotational shear (pure shear, the straining of plastic
    flow) whenever |div v| is not small against |curl v|.

Cracks
------
The pair state ``PairArrays.state`` (:mod:`solver.sph.pairs`). *Crack material* is fully failed
(damage >= 1) and carries no pressure (p <= 0: stretched, its tension clamped away by the material
update). A pair *opens a crack* when it separates (v_ij . x_ij > 0) and either one of its two
particles is crack material, or failed material lies between them (both see crack material
towards the other, :func:`_facing`: across a single failed plane the intact particles on either
side are 2 spacings apart, inside the kernel's reach). Such a pair is left out of the momentum
equation and of the velocity gradient (so of the continuity equation and of the stress power):
it carries no force and is no strain, the same pairs in both, so the energy budget stays closed,
and an intact particle next to a crack does not feel the separating material as strain. Every
other pair acts as before: failed material under pressure (crushed) pushes, closing pairs push,
so crushed material stays incompressible and a crack closes again under compression. The test
reads the state of both particles symmetrically, so it is the same seen from i or j (momentum
is conserved exactly, and a halo rank decides as the owner does). It reads no stress: a test on
the pair's own stress bracket would switch the pair on and off from step to step as the face
particle's stress rings about zero (each switch puts a strain step into it that its force never
worked for), which drifts the energy; crack material's pressure changes only as its density
does. Eroded particles take part in nothing.

References
----------
.. [Monaghan1992] J. J. Monaghan, "Smoothed particle hydrodynamics", ARA&A 30 (1992) 543.
.. [VNR1950] J. von Neumann, R. D. Richtmyer, "A method for the numerical calculation of
   hydrodynamic shocks", J. Appl. Phys. 21 (1950) 232.
.. [Landshoff1955] R. Landshoff, "A numerical method for treating fluid flow in the presence of
   shocks", Los Alamos report LA-1930 (1955).
.. [Balsara1995] D. S. Balsara, "von Neumann stability analysis of smoothed particle
   hydrodynamics - suggestions for optimal algorithms", J. Comput. Phys. 121 (1995) 357.
.. [Rosswog2015] S. Rosswog, "Boosting the accuracy of SPH techniques: Newtonian and
   special-relativistic tests", MNRAS 448 (2015) 3628.
.. [Libersky1993] L. D. Libersky et al., "High strain Lagrangian hydrodynamics", J. Comput.
   Phys. 109 (1993) 67.
.. [Gray2001] J. P. Gray, J. J. Monaghan, R. P. Swift, "SPH elastic dynamics", CMAME 190 (2001)
   6641.
.. [Bonet1999] J. Bonet, T.-S. L. Lok, "Variational and momentum preservation aspects of SPH
   formulations", CMAME 180 (1999) 97.
.. [Benz1995] W. Benz, E. Asphaug, "Simulations of brittle solids using smooth particle
   hydrodynamics", Comput. Phys. Commun. 87 (1995) 253.
.. [Smith1961] O. K. Smith, "Eigenvalues of a symmetric 3 x 3 matrix", Commun. ACM 4 (1961)
   168.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import get_num_threads, njit, prange

from .kernels import SIGMA, kernel_pair, w_shape
from .pairs import ERODED, NEAR_OPEN, OPEN

# index of tensor component (a, b) in the [6] storage xx, yy, zz, xy, yz, zx
_VOIGT = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2]], np.int64)


# ---------------------------------------------------------------------------------------------
# kinematics
# ---------------------------------------------------------------------------------------------
def n_chunks() -> int:
    """Accumulation buffers for the pair loops' ``nchunk``: 2 per numba thread, 1 when serial."""
    t = get_num_threads()
    return 1 if t == 1 else 2 * t


@njit(cache=True, inline="always")
def _rows(c, nchunk, n):
    """Rows [lo, hi) of chunk c."""
    return c * n // nchunk, (c + 1) * n // nchunk


@njit(cache=True, parallel=True)
def _reduce(buf):
    """Sum the per-chunk buffers (nchunk, n, k) -> (n, k)."""
    nchunk, n, k = buf.shape
    out = np.zeros((n, k))
    for i in prange(n):
        for c in range(nchunk):
            for a in range(k):
                out[i, a] += buf[c, i, a]
    return out


@njit(cache=True, parallel=True)
def chunk_spans(pairs, nchunk):
    """How a pair loop splits its rows into chunks and where each adds: (bounds, first, start).

    Chunk c takes the rows bounds[c] <= i < bounds[c + 1], cut so that each holds about the
    same number of listed pairs (with a half list the last rows have few later neighbours: cut
    by row count, the two threads' shares of the bench case's pairs differed by 23 %). It adds
    to its own rows and to their owned neighbours, rows first[c] <= r < first[c] + start[c + 1]
    - start[c], kept in buffer rows start[c] .. start[c + 1] (row r at start[c] + r - first[c]).
    With a half list ordered as :func:`solver.sph.neighbours.build_neighbours` orders it, a
    chunk's neighbours lie in a band past its rows (about a fifth of the rows for the bench
    case), so the buffers hold some 1.6 n rows for four chunks instead of 4 n, which is what
    the zeroing and the sum cost. One chunk: bounds [0, n_owned], one span of n_owned rows.
    They depend on the list and ``nchunk`` only: a pair loop takes them as ``spans`` (the
    solver's, made once per list) or makes them itself.
    """
    n_owned, offsets, indices = pairs
    bounds = np.empty(nchunk + 1, np.int64)
    bounds[0] = 0
    bounds[nchunk] = n_owned
    total = offsets[n_owned]
    for c in range(1, nchunk):
        row = np.searchsorted(offsets, c * total // nchunk)
        bounds[c] = min(max(row, bounds[c - 1]), n_owned)
    first = np.empty(nchunk, np.int64)
    top = np.empty(nchunk, np.int64)
    for c in prange(nchunk):
        lo, hi = bounds[c], bounds[c + 1]
        a, b = lo, hi
        if nchunk > 1:
            for k in range(offsets[lo], offsets[hi]):
                j = indices[k]
                if j < n_owned:
                    if j < a:
                        a = j
                    elif j >= b:
                        b = j + 1
        first[c] = a
        top[c] = b
    start = np.zeros(nchunk + 1, np.int64)
    for c in range(nchunk):
        start[c + 1] = start[c] + top[c] - first[c]
    return bounds, first, start


@njit(cache=True, parallel=True)
def reduce_spans(buf, first, start, n):
    """Sum the chunks' packed buffers of :func:`chunk_spans` -> (n, k), chunk by chunk in order.

    The same sums as :func:`_reduce` of full-size buffers to the last bit: a chunk that does
    not reach a row only ever added +0.0 to it.
    """
    nchunk = first.shape[0]
    k = buf.shape[1]
    out = np.zeros((n, k))
    for i in prange(n):
        for c in range(nchunk):
            r = i - first[c]
            if 0 <= r < start[c + 1] - start[c]:
                for a in range(k):
                    out[i, a] += buf[start[c] + r, a]
    return out


@njit(cache=True, inline="always")
def _pair_moment(srow, buf, q, d0, d1, d2, wj, wi):
    """One pair's share of the moment matrices, (x_j - x_i) (x) grad_i W = -g d (x) d.

    Returns row i's sums ``srow`` (Voigt, a 6-tuple) minus wj d (x) d; subtracts wi d (x) d
    from buffer row ``q`` (row j's) unless q < 0 (j is a ghost). wj = m_j g, wi = m_i g (each
    row's sum is divided by its density afterwards).
    """
    a0, a1, a2, a3, a4, a5 = d0 * d0, d1 * d1, d2 * d2, d0 * d1, d1 * d2, d2 * d0
    if q >= 0:
        buf[q, 0] -= wi * a0
        buf[q, 1] -= wi * a1
        buf[q, 2] -= wi * a2
        buf[q, 3] -= wi * a3
        buf[q, 4] -= wi * a4
        buf[q, 5] -= wi * a5
    return (srow[0] - wj * a0, srow[1] - wj * a1, srow[2] - wj * a2, srow[3] - wj * a3,
            srow[4] - wj * a4, srow[5] - wj * a5)


@njit(cache=True)
def correction_matrix(pairs, f, kid, nchunk=1, spans=None):
    """Kernel-gradient correction B_i = M_i^-1 [Bonet1999] of the moment matrices M_i.

    M_i = (1/rho_i) sum_j m_j (x_j - x_i) (x) grad_i W_ij has the weight m_j / rho_i of
    :func:`kinematics`' velocity gradient, so that for a linear field v = G x the plain L_i is G
    M_i and the corrected L_i B_i is G exactly, also where rho_j differs from rho_i (the bonded
    SiC/Al interface of one body); Bonet & Lok's volume weight m_j / rho_j weighs each neighbour
    j off by rho_i / rho_j there (an Al particle's SiC neighbours by 16 %, 2703 against 3215
    kg/m^3) and L B is not G.

    ``pairs`` a half :class:`~solver.sph.pairs.NeighbourList` (each pair once), ``f`` the
    :class:`~solver.sph.pairs.PairArrays`, ``kid`` the kernel id. Returns B (n_owned, 6),
    symmetric, in the stress's [6] order (:func:`correction_from_moments`), every row
    corrected. The moments are those :func:`kinematics` sums in its pair loop (``moments``),
    where the solver takes them.
    """
    n_owned = pairs[0]
    plain = np.zeros(n_owned, np.bool_)
    M6 = np.empty((n_owned, 6))
    kinematics(pairs, f, kid, nchunk, None, False, spans, M6, plain)
    return correction_from_moments(M6, plain, nchunk)


@njit(cache=True, parallel=True, error_model="numpy")
def correction_from_moments(M6, plain, nchunk=1):
    """B_i = M_i^-1 of the moment matrices ``M6`` (n, 6), I where ``plain[i]``; (n, 6) [6].

    M_i = (1/rho_i) sum_j m_j (x_j - x_i) (x) grad_i W_ij is symmetric and positive
    semi-definite (the spline's W' <= 0); it is inverted in its principal frame with each
    eigenvalue held at or above :data:`CORRECTION_MIN_EIGENVALUE`, so that B amplifies a
    gradient at most that many times over: at a flat free face M's normal eigenvalue is about
    0.5 (half the kernel), but a failed particle left with one or two neighbours has 1e-4, and
    its B (1e4) would turn the pressure it keeps into forces far beyond what the time step
    resolves. Rows without neighbours get I. B = V diag(1 / max(lam, lam_min)) V^T is symmetric
    to the last bit (each entry the same products in the same order as its mirror).
    """
    n = M6.shape[0]
    B6 = np.zeros((n, 6))
    lam_min = CORRECTION_MIN_EIGENVALUE
    for c in prange(nchunk):
        M = np.empty((3, 3))
        V = np.empty((3, 3))
        lo, hi = _rows(c, nchunk, n)
        for i in range(lo, hi):
            if plain[i] or M6[i, 0] + M6[i, 1] + M6[i, 2] == 0.0:  # no correction
                B6[i, 0] = B6[i, 1] = B6[i, 2] = 1.0
                continue
            for a in range(3):
                for b in range(3):
                    M[a, b] = M6[i, _VOIGT[a, b]]
            _jacobi_eigen(M, V)
            for a, b in ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)):
                acc = 0.0
                for e in range(3):
                    acc += V[a, e] * V[b, e] / max(M[e, e], lam_min)
                B6[i, _VOIGT[a, b]] = acc
    return B6


@njit(cache=True, parallel=True)
def correct_gradient(L, B6):
    """L_i B_i in place, B symmetric [6]: the gradient of the corrected kernel gradients.

    sum_j dv_a (B grad)_b = sum_c (sum_j dv_a grad_c) B_cb, B = B^T.
    """
    for i in prange(L.shape[0]):
        for a in range(3):
            l0, l1, l2 = L[i, a, 0], L[i, a, 1], L[i, a, 2]
            for b in range(3):
                L[i, a, b] = (l0 * B6[i, _VOIGT[0, b]] + l1 * B6[i, _VOIGT[1, b]]
                              + l2 * B6[i, _VOIGT[2, b]])
    return L


#: the smallest eigenvalue of the moment matrix that :func:`correction_matrix` inverts as it
#: is (B at most 4 I): twice the free face's amplification (M's normal eigenvalue there is
#: about 0.5); corners of a lattice reach about 0.2. A choice of this solver, not a published
#: constant: a bound on how much stiffer than the material the corrected force may make a
#: particle with a truncated neighbourhood (a failed particle with one neighbour has 1e-4).
CORRECTION_MIN_EIGENVALUE = 0.25


#: cosine of the half-angle of the cone in which a particle sees failed material "towards" a
#: neighbour (:func:`_facing`): 60 degrees. Across one failed lattice plane the pairs of intact
#: particles make at most 35 degrees with the plane's normal (offsets (1, 1, 2) dx), pairs on one
#: side of it at least 45 degrees (offsets (1, 0, 1) dx, and then only one end sees the crack
#: towards the other); 60 degrees lies between, with room for rough cracks. A choice of this
#: solver (docs/numerics_failure.md), not a published constant.
CRACK_COS = 0.5


@njit(cache=True, inline="always")
def _facing(crack, i, j, d0, d1, d2, r):
    """Whether failed material lies between i and j: each sees it towards the other.

    ``crack`` holds unit directions to each particle's failed neighbours; d = x_i - x_j.
    """
    ci = -(crack[i, 0] * d0 + crack[i, 1] * d1 + crack[i, 2] * d2)
    cj = crack[j, 0] * d0 + crack[j, 1] * d1 + crack[j, 2] * d2
    return ci >= CRACK_COS * r and cj >= CRACK_COS * r


@njit(cache=True, inline="always")
def _opens(f, i, j, d0, d1, d2, r):
    """Whether the pair opens a crack (module docstring), d = x_i - x_j; symmetric in (i, j)."""
    si = f.state[i]
    sj = f.state[j]
    if not ((si | sj) & OPEN or (si & sj & NEAR_OPEN and _facing(f.crack, i, j, d0, d1, d2,
                                                                    r))):
        return False
    v = f.v
    return (v[i, 0] - v[j, 0]) * d0 + (v[i, 1] - v[j, 1]) * d1 + (v[i, 2] - v[j, 2]) * d2 > 0.0


@njit(cache=True, parallel=True, error_model="numpy", fastmath=True)
def kinematics(pairs, f, kid, nchunk=1, slot=None, cracks=False, spans=None, moments=None,
               plain=None):
    """Velocity gradient of the owned rows; colour and its gradients where asked for.

    L_ab = dv_a/dx_b = (1/rho_i) sum_j m_j (v_j - v_i)_a (grad_i W_ij)_b [Gray2001] (the plain
    kernel gradient: the corrected one is :func:`correct_gradient` of it); ``kid`` is the kernel
    id (:data:`solver.sph.kernels.KERNEL_IDS`). The weight m_j / rho_i, not the volume m_j /
    rho_j of [Libersky1993], makes the stress power sigma_i : L_i / rho_i
    (:func:`.pointwise.advance_density`) the work that the pair terms of :func:`momentum_rate`
    take from the kinetic energy, pair by pair, also where rho_j differs from rho_i (the bonded
    SiC/Al interface, 3215 against 2703 kg/m^3): the volume weight left (rho_i / rho_j - 1) of
    each such pair's work unbooked (docs/numerics.md, the energy error). Half neighbour list
    ``pairs``: the pair product P = (v_j - v_i) (x) grad_i W_ij is the same seen from j, so m_j
    P is added to row i and m_i P to row j, and each row's sum is divided by its density at the
    end. Pairs that open a crack are left out (module docstring), pairs with an eroded particle
    are left out of everything.

    Over the same pairs of one body, for the owned rows i with ``slot[i] >= 0`` (the particles
    near another body, which the contact needs; ``None``: none), the colour gradient
    G_i = sum_j V_j grad_i W_ij (points into the body; its opposite is the surface normal,
    :func:`unit_normals`) and the two sums of the flatness, sum_j V_j W_ij n_i . n_j and
    sum_j V_j W_ij |n_j|^2, with the normals ``f.normal`` of the last stage, in row ``slot[i]`` of
    the returned ``KG``. With ``cracks`` (some particle is crack material or eroded), for every
    owned row the crack-colour gradient C_i = sum_{j crack material or eroded} V_j grad_i W_ij,
    which points from i towards that material (the ``crack`` direction of the next stages;
    eroded particles still mark where material went). Both cost nothing where not asked for.

    ``moments`` (n_owned, 6), if given, is filled with the moment matrices of
    :func:`correction_matrix`, summed over the same pairs in this loop (those of one body with no
    eroded particle, crack-opening pairs included), so that the correction costs no pass of its
    own; without it (None) the loop is compiled without them. With ``moments``, ``plain``
    (n_owned,) bool marks the rows that keep the plain gradient (B = I: the ceramics under
    ``correct_ceramics = False``, the rows away from a contact under ``correction_scope =
    "contact"``): their rows of ``moments`` are 0 and a pair of two such rows writes no moment
    (the other rows' sums are the same, in the same order).

    Returns
    -------
    L : (n_owned, 3, 3) [1/s]
    KG : (number of slots, 5): G [1/m], then the flatness sums [1/m^3... x m^3 = -]
    C : (n_owned, 3) [1/m], or (0, 3) without ``cracks``
    """
    n_owned, offsets, indices = pairs
    x, v, m, rho, h, body, state = f.x, f.v, f.m, f.rho, f.h, f.body, f.state
    gone = OPEN | ERODED
    if slot is None:
        slots = np.full(n_owned, -1, np.int32)
    else:
        slots = slot
    n_slot = 0
    for i in range(n_owned):
        if slots[i] >= n_slot:
            n_slot = slots[i] + 1
    if spans is None:
        spans = chunk_spans(pairs, nchunk)
    bounds, first, start = spans
    buf = np.zeros((start[nchunk], 9))
    kg = np.zeros((nchunk, n_slot, 5))
    nrm = f.normal
    cb = np.zeros((start[nchunk] if cracks else 0, 3))
    mb = np.zeros((start[nchunk] if moments is not None else 0, 6))
    for c in prange(nchunk):
        lo, hi = bounds[c], bounds[c + 1]
        o = start[c] - first[c]  # buffer row of row 0 in this chunk's span
        for i in range(lo, hi):
            bi = body[i]
            si = state[i]
            qi = slots[i]
            vi = m[i] / rho[i]
            l0 = l1 = l2 = l3 = l4 = l5 = l6 = l7 = l8 = 0.0
            if moments is not None:  # row i's moment sums in registers
                srow = (mb[o + i, 0], mb[o + i, 1], mb[o + i, 2], mb[o + i, 3], mb[o + i, 4],
                        mb[o + i, 5])
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                if body[j] != bi:
                    continue
                d0 = x[i, 0] - x[j, 0]
                d1 = x[i, 1] - x[j, 1]
                d2 = x[i, 2] - x[j, 2]
                r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                inv_h = 2.0 / (h[i] + h[j])
                g, w = kernel_pair(r, inv_h, kid)
                if g == 0.0:
                    continue
                g0, g1, g2 = g * d0, g * d1, g * d2
                sj = state[j]
                if si | sj:
                    if cracks:  # crack-colour gradient
                        vj = m[j] / rho[j]  # (a division: only where it is used)
                        if sj & gone and not si & ERODED:
                            cb[o + i, 0] += vj * g0
                            cb[o + i, 1] += vj * g1
                            cb[o + i, 2] += vj * g2
                        if si & gone and not sj & ERODED and j < n_owned:
                            cb[o + j, 0] -= vi * g0
                            cb[o + j, 1] -= vi * g1
                            cb[o + j, 2] -= vi * g2
                    if (si | sj) & ERODED:
                        continue
                if moments is not None:
                    q = o + j if j < n_owned and not plain[j] else -1
                    if q >= 0 or not plain[i]:
                        srow = _pair_moment(srow, mb, q, d0, d1, d2, m[j] * g, m[i] * g)
                if (si | sj) and _opens(f, i, j, d0, d1, d2, r):
                    continue
                qj = slots[j] if j < n_owned else -1
                if qi >= 0 or qj >= 0:  # colour gradient and flatness near another body
                    wij = SIGMA[kid] * inv_h * inv_h * inv_h * w
                    vj = m[j] / rho[j]
                    # n_i . n_j of the last stage's normals (unit, or 0 inside)
                    nn = nrm[i, 0] * nrm[j, 0] + nrm[i, 1] * nrm[j, 1] + nrm[i, 2] * nrm[j, 2]
                    if qi >= 0:
                        kg[c, qi, 0] += vj * g0
                        kg[c, qi, 1] += vj * g1
                        kg[c, qi, 2] += vj * g2
                        kg[c, qi, 3] += vj * wij * nn
                        kg[c, qi, 4] += vj * wij * (nrm[j, 0] ** 2 + nrm[j, 1] ** 2
                                                    + nrm[j, 2] ** 2)
                    if qj >= 0:
                        kg[c, qj, 0] -= vi * g0
                        kg[c, qj, 1] -= vi * g1
                        kg[c, qj, 2] -= vi * g2
                        kg[c, qj, 3] += vi * wij * nn
                        kg[c, qj, 4] += vi * wij * (nrm[i, 0] ** 2 + nrm[i, 1] ** 2
                                                    + nrm[i, 2] ** 2)
                u0, u1, u2 = v[j, 0] - v[i, 0], v[j, 1] - v[i, 1], v[j, 2] - v[i, 2]
                p = (u0 * g0, u0 * g1, u0 * g2, u1 * g0, u1 * g1, u1 * g2,
                     u2 * g0, u2 * g1, u2 * g2)
                mj = m[j]
                l0 += mj * p[0]
                l1 += mj * p[1]
                l2 += mj * p[2]
                l3 += mj * p[3]
                l4 += mj * p[4]
                l5 += mj * p[5]
                l6 += mj * p[6]
                l7 += mj * p[7]
                l8 += mj * p[8]
                if j < n_owned:  # written out: the loop over the tuple cost 5 % of this loop
                    mi, bj = m[i], o + j
                    buf[bj, 0] += mi * p[0]
                    buf[bj, 1] += mi * p[1]
                    buf[bj, 2] += mi * p[2]
                    buf[bj, 3] += mi * p[3]
                    buf[bj, 4] += mi * p[4]
                    buf[bj, 5] += mi * p[5]
                    buf[bj, 6] += mi * p[6]
                    buf[bj, 7] += mi * p[7]
                    buf[bj, 8] += mi * p[8]
            buf[o + i, 0] += l0
            buf[o + i, 1] += l1
            buf[o + i, 2] += l2
            buf[o + i, 3] += l3
            buf[o + i, 4] += l4
            buf[o + i, 5] += l5
            buf[o + i, 6] += l6
            buf[o + i, 7] += l7
            buf[o + i, 8] += l8
            if moments is not None:
                for a in range(6):
                    mb[o + i, a] = srow[a]
    L = reduce_spans(buf, first, start, n_owned).reshape((n_owned, 3, 3))
    for i in prange(n_owned):
        L[i] /= rho[i]
    if moments is not None:
        moments[:] = reduce_spans(mb, first, start, n_owned)
        for i in prange(n_owned):
            if plain[i]:
                moments[i] = 0.0
            else:
                moments[i] /= rho[i]
    return L, _reduce(kg), reduce_spans(cb, first, start, n_owned if cracks else 0)


@njit(cache=True)
def velocity_gradient(pairs, f, B, use_correction, kid, nchunk=1):
    """The velocity gradient (n_owned, 3, 3) [1/s] of :func:`kinematics` alone.

    With ``use_correction``, that of the corrected kernel gradients B_i grad_i W_ij, B (n_owned,
    6) from :func:`correction_matrix`.
    """
    L, _kg, _c = kinematics(pairs, f, kid, nchunk)
    if use_correction:
        correct_gradient(L, B)
    return L


#: colour-gradient magnitude, in units of 1/h, under which a particle has no surface normal.
#: On a cubic lattice with the cubic spline at h = 1.3 dx the face layer of a flat surface has
#: h |G| = 0.59 and the layer below it 0.058 (a hand sum over the lattice, tests/sph/
#: test_contact.py); 0.2 keeps the face layer (and edges, corners: larger) and drops the rest.
SURFACE_GRADIENT_MIN = 0.2


@njit(cache=True, parallel=True)
def unit_normals(KG, slot, C, h):
    """Unit normal, flatness and unit crack direction of each owned row, from :func:`kinematics`.

    Row i takes the normal -G/|G| (outward; 0 where h |G| < :data:`SURFACE_GRADIENT_MIN`) and
    the flatness, the kernel-weighted mean cosine between its normal and its neighbours'
    (sum_j V_j W_ij n_i . n_j / sum_j V_j W_ij |n_j|^2; 0 without a normal or neighbours with
    one), from ``KG[slot[i]]``, or no normal and flatness 0 where ``slot[i] < 0``; its crack
    direction is C_i/|C_i| (0 where C_i = 0, and everywhere when C has no rows).
    """
    n = slot.shape[0]
    normal = np.zeros((n, 3))
    flatness = np.zeros(n)
    crack = np.zeros((n, 3))
    for i in prange(n):
        q = slot[i]
        if q >= 0:
            g = math.sqrt(KG[q, 0] ** 2 + KG[q, 1] ** 2 + KG[q, 2] ** 2)
            if g * h[i] >= SURFACE_GRADIENT_MIN:
                for a in range(3):
                    normal[i, a] = -KG[q, a] / g
                if KG[q, 4] > 0.0:
                    flatness[i] = KG[q, 3] / KG[q, 4]
        if C.shape[0] > 0:
            c = math.sqrt(C[i, 0] ** 2 + C[i, 1] ** 2 + C[i, 2] ** 2)
            if c > 0.0:
                for a in range(3):
                    crack[i, a] = C[i, a] / c
    return normal, flatness, crack


@njit(cache=True)
def contact_slots(pairs, body):
    """Compact slot (int32, -1 if none) of each owned row with a neighbour of another body.

    These are the particles that can meet another body before the neighbour list is rebuilt,
    the only ones whose colour and normal :func:`kinematics` needs to sum.
    """
    n_owned, offsets, indices = pairs
    near = np.zeros(n_owned, np.bool_)
    for i in range(n_owned):
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            if body[j] != body[i]:
                near[i] = True
                if j < n_owned:
                    near[j] = True
    slot = np.full(n_owned, -1, np.int32)
    n = 0
    for i in range(n_owned):
        if near[i]:
            slot[i] = n
            n += 1
    return slot


@njit(cache=True, parallel=True)
def strain_rate_and_spin(L):
    """Strain rate D = (L + L^T)/2 as (N, 6) and spin W = (L - L^T)/2 as (N, 3) [1/s]."""
    n = L.shape[0]
    D = np.empty((n, 6))
    W = np.empty((n, 3))
    for i in prange(n):
        D[i, 0] = L[i, 0, 0]
        D[i, 1] = L[i, 1, 1]
        D[i, 2] = L[i, 2, 2]
        D[i, 3] = 0.5 * (L[i, 0, 1] + L[i, 1, 0])
        D[i, 4] = 0.5 * (L[i, 1, 2] + L[i, 2, 1])
        D[i, 5] = 0.5 * (L[i, 2, 0] + L[i, 0, 2])
        W[i, 0] = 0.5 * (L[i, 0, 1] - L[i, 1, 0])
        W[i, 1] = 0.5 * (L[i, 1, 2] - L[i, 2, 1])
        W[i, 2] = 0.5 * (L[i, 2, 0] - L[i, 0, 2])
    return D, W


@njit(cache=True, parallel=True)
def continuity_rate(rho, L):
    """Density rate d rho_i/dt = -rho_i tr(L_i) = sum_j m_j v_ij . grad_i W_ij [kg/m^3/s].

    (The standard SPH continuity equation, Monaghan 1992, without the gradient correction.)
    """
    n = L.shape[0]
    out = np.empty(n)
    for i in prange(n):
        out[i] = -rho[i] * (L[i, 0, 0] + L[i, 1, 1] + L[i, 2, 2])
    return out


#: bulk-viscosity coefficients per Monaghan alpha and beta: in uniaxial strain (a plane shock)
#: the continuum limit of the Monaghan pair sum is the stress sigma_zz = -rho h (3/10 alpha c
#: |d| + 3/14 beta h d^2) (docs/numerics.md); the bulk viscosity takes the same coefficients
BULK_LINEAR_PER_ALPHA = 3.0 / 10.0
BULK_QUADRATIC_PER_BETA = 3.0 / 14.0


@njit(cache=True, parallel=True, error_model="numpy")
def bulk_viscosity(L, rho, h, c, alpha, beta):
    """Bulk-viscosity pressure q_i [Pa] from the velocity divergence d = tr(L_i).

        q_i = rho_i h_i (3/14 beta h_i d^2 - 3/10 alpha c_i d)   where d < 0, else 0,

    the von Neumann-Richtmyer quadratic and Landshoff linear terms of hydrocodes [VNR1950]_,
    with the coefficients that make it equal, in uniaxial strain, to the continuum limit of the
    Monaghan AV with the same alpha, beta (:data:`BULK_LINEAR_PER_ALPHA`). Zero in any
    isochoric motion (shear, rotation, plastic flow) by construction.
    """
    cl = BULK_LINEAR_PER_ALPHA * alpha
    cq = BULK_QUADRATIC_PER_BETA * beta
    n = L.shape[0]
    q = np.zeros(n)
    for i in prange(n):
        d = L[i, 0, 0] + L[i, 1, 1] + L[i, 2, 2]
        if d < 0.0:
            q[i] = rho[i] * h[i] * (cq * h[i] * d * d - cl * c[i] * d)
    return q


@njit(cache=True, parallel=True, error_model="numpy")
def balsara_factor(L, c, h, eps):
    """Balsara's switch f_i = |div v| / (|div v| + |curl v| + eps c_i / h_i) [Balsara1995]_.

    In [0, 1], from the velocity gradient L (div v = tr L, curl v = the axial vector of
    L - L^T); ~1 in compression without rotation, 0 in rigid rotation and in simple shear.
    """
    n = L.shape[0]
    f = np.empty(n)
    for i in prange(n):
        d = abs(L[i, 0, 0] + L[i, 1, 1] + L[i, 2, 2])
        w0 = L[i, 2, 1] - L[i, 1, 2]
        w1 = L[i, 0, 2] - L[i, 2, 0]
        w2 = L[i, 1, 0] - L[i, 0, 1]
        curl = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        f[i] = d / (d + curl + eps * c[i] / h[i])
    return f


@njit(cache=True, parallel=True, error_model="numpy")
def smallest_signal_time(h, c, v, div_v, visc_coefficient):
    """min_i h_i / (c_i + |v_i| + k h_i max(0, -div v_i)) [s], ``k = visc_coefficient``.

    The CFL limit's particle time before the Courant number (:meth:`Solver.stable_dt` says
    where ``k`` comes from); one pass, the same arithmetic as the numpy expression (a minimum
    does not depend on the order it is taken in, so neither on the thread count).
    """
    best = np.inf
    for i in prange(h.shape[0]):
        speed = math.sqrt(v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2)
        compress = -div_v[i] if -div_v[i] > 0.0 else 0.0
        best = min(best, h[i] / (c[i] + speed + visc_coefficient * h[i] * compress))
    return best


# ---------------------------------------------------------------------------------------------
# stress
# ---------------------------------------------------------------------------------------------
@njit(cache=True, parallel=True)
def total_stress(pressure, S):
    """Cauchy stress sigma = -p I + S as (N, 6) [Pa]."""
    sigma = np.empty_like(S)
    for i in prange(S.shape[0]):
        for a in range(3):
            sigma[i, a] = S[i, a] - pressure[i]
        for a in range(3, 6):
            sigma[i, a] = S[i, a]
    return sigma


@njit(cache=True, inline="always", error_model="numpy")
def _jacobi_eigen(A, V):
    """Eigen-decomposition of a symmetric 3x3 by cyclic Jacobi rotations, in place.

    On return A's diagonal holds the eigenvalues and V's columns the eigenvectors. The caller
    owns both arrays (one pair per chunk of rows: no allocation per row, which cost as much as
    the rotations).
    """
    for a in range(3):
        for b in range(3):
            V[a, b] = 1.0 if a == b else 0.0
    for _sweep in range(12):
        off = A[0, 1] ** 2 + A[0, 2] ** 2 + A[1, 2] ** 2
        scale = A[0, 0] ** 2 + A[1, 1] ** 2 + A[2, 2] ** 2
        if off <= 1e-24 * scale or off == 0.0:
            break
        for p in range(2):
            for q in range(p + 1, 3):
                if A[p, q] == 0.0:
                    continue
                theta = (A[q, q] - A[p, p]) / (2.0 * A[p, q])
                t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(3):  # A <- J^T A J
                    akp = A[k, p]
                    akq = A[k, q]
                    A[k, p] = c * akp - s * akq
                    A[k, q] = s * akp + c * akq
                for k in range(3):
                    apk = A[p, k]
                    aqk = A[q, k]
                    A[p, k] = c * apk - s * aqk
                    A[q, k] = s * apk + c * aqk
                for k in range(3):
                    vkp = V[k, p]
                    vkq = V[k, q]
                    V[k, p] = c * vkp - s * vkq
                    V[k, q] = s * vkp + c * vkq


@njit(cache=True, inline="always", error_model="numpy")
def _eigenvector_of(s, lam):
    """Unit eigenvector (3 floats) of the symmetric 3x3 ``s`` (Voigt) for a simple eigenvalue.

    The largest cross product of two rows of s - lam I, which is rank 2 for a simple lam;
    (0, 0, 0) if every cross product vanishes (lam is not simple).
    """
    a0, a1, a2 = s[0] - lam, s[3], s[5]
    b0, b1, b2 = s[3], s[1] - lam, s[4]
    c0, c1, c2 = s[5], s[4], s[2] - lam
    x0, x1, x2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    y0, y1, y2 = a1 * c2 - a2 * c1, a2 * c0 - a0 * c2, a0 * c1 - a1 * c0
    z0, z1, z2 = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
    nx = x0 * x0 + x1 * x1 + x2 * x2
    ny = y0 * y0 + y1 * y1 + y2 * y2
    nz = z0 * z0 + z1 * z1 + z2 * z2
    if ny > nx and ny >= nz:
        x0, x1, x2, nx = y0, y1, y2, ny
    elif nz > nx:
        x0, x1, x2, nx = z0, z1, z2, nz
    if nx == 0.0:
        return 0.0, 0.0, 0.0
    w = 1.0 / math.sqrt(nx)
    return x0 * w, x1 * w, x2 * w


@njit(cache=True, inline="always", error_model="numpy")
def _polished(mu, p2, det):
    """One Newton step on a root mu of the deviator's cubic, if it lowers the residual.

    det(A' - mu I) = -mu^3 + p2/2 mu + det(A'), A' the deviator of A (near a double root
    Newton can overshoot, so the step is kept only where it helps).
    """
    g = (-mu * mu + 0.5 * p2) * mu + det
    dg = -3.0 * mu * mu + 0.5 * p2
    if dg == 0.0:
        return mu
    m = mu - g / dg
    return m if abs((-m * m + 0.5 * p2) * m + det) < abs(g) else mu


#: the trigonometric eigenvalues are trusted to decide a sign only beyond this fraction of
#: p + |q| (their error near a double root is ~sqrt(machine epsilon) p, 1.5e-8 p)
_SIGN_MARGIN = 1e-6


@njit(cache=True, inline="always", error_model="numpy")
def _quadratic_form(s, a0, a1, a2, b0, b1, b2):
    """The quadratic form a . s . b of the symmetric ``s`` (Voigt)."""
    return (a0 * (s[0] * b0 + s[3] * b1 + s[5] * b2) + a1 * (s[3] * b0 + s[1] * b1 + s[4] * b2)
            + a2 * (s[5] * b0 + s[4] * b1 + s[2] * b2))


@njit(cache=True, inline="always", error_model="numpy")
def _tensile_part(s, out):
    """``out`` (6,) = sum over the positive eigenvalues lam_e v_e v_e^T of the symmetric ``s``.

    Closed form, no iteration. The eigenvalues from the deviator's invariants (the
    trigonometric solution of the characteristic cubic [Smith1961]) decide the signs where
    they are clear (all >= 0: ``s``; all <= 0: 0). Otherwise the root that stands apart from
    the other two (the largest if the cubic's r >= 0, else the smallest: its gap to the others
    is at least sqrt(3) p) is polished by a Newton step, its eigenvector v taken from
    :func:`_eigenvector_of`, and ``s`` deflated to the 2x2 tensor T in the plane normal to v
    (orthonormal a, b), whose eigenvalues mu+- = tr T / 2 +- hypot((T_aa - T_bb)/2, T_ab) are
    accurate however close they are. The part is max(v.s.v, 0) v v^T plus the tensile part of
    T: T itself, nothing, or mu+ / (mu+ - mu-) (T - mu- I) with one positive mu. Its error is
    a few round-offs of |s| for any spectrum, repeated and near-zero eigenvalues included
    (tests/sph/test_equations.py, against numpy's eigh).
    """
    d, e, f = s[3], s[4], s[5]
    if d == 0.0 and e == 0.0 and f == 0.0:  # principal axes x, y, z
        for c in range(3):
            out[c] = s[c] if s[c] > 0.0 else 0.0
            out[3 + c] = 0.0
        return
    # scaled by a power of two to a largest entry in [0.5, 1): exact, and the cubic's p^3 and
    # det can neither underflow (stresses of 1e-111 Pa ahead of a wave gave 0 / 0) nor overflow
    big = 0.0
    for k in range(6):
        big = max(big, abs(s[k]))
    exponent = math.frexp(big)[1]
    t = np.empty(6)
    for k in range(6):
        t[k] = math.ldexp(s[k], -exponent)
    _unit_tensile_part(t, out)
    for k in range(6):
        out[k] = math.ldexp(out[k], exponent)


@njit(cache=True, inline="always", error_model="numpy")
def _unit_tensile_part(s, out):
    """:func:`_tensile_part` of an ``s`` with shear and its largest entry in [0.5, 1)."""
    d, e, f = s[3], s[4], s[5]
    off = d * d + e * e + f * f
    q = (s[0] + s[1] + s[2]) / 3.0
    a, b, c = s[0] - q, s[1] - q, s[2] - q
    p2 = a * a + b * b + c * c + 2.0 * off
    p = math.sqrt(p2 / 6.0)
    det = a * (b * c - e * e) - d * (d * c - e * f) + f * (d * e - b * f)
    r = det / (2.0 * p * p * p)
    r = -1.0 if r < -1.0 else (1.0 if r > 1.0 else r)
    phi = math.acos(r) / 3.0
    mu1 = 2.0 * p * math.cos(phi)
    mu3 = 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    margin = _SIGN_MARGIN * (p + abs(q))
    if q + mu3 > margin:  # no compression
        for k in range(6):
            out[k] = s[k]
        return
    if q + mu1 < -margin:  # no tension
        for k in range(6):
            out[k] = 0.0
        return
    v0, v1, v2 = _eigenvector_of(s, q + _polished(mu1 if r >= 0.0 else mu3, p2, det))
    if v0 == 0.0 and v1 == 0.0 and v2 == 0.0:  # not a simple root (cannot be, p > 0): x
        v0 = 1.0
    # a, b: orthonormal in the plane normal to v (a from the axis least along v)
    if abs(v0) <= abs(v1) and abs(v0) <= abs(v2):
        a0, a1, a2 = 0.0, v2, -v1
    elif abs(v1) <= abs(v2):
        a0, a1, a2 = -v2, 0.0, v0
    else:
        a0, a1, a2 = v1, -v0, 0.0
    w = 1.0 / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    a0, a1, a2 = a0 * w, a1 * w, a2 * w
    b0, b1, b2 = v1 * a2 - v2 * a1, v2 * a0 - v0 * a2, v0 * a1 - v1 * a0
    lam = _quadratic_form(s, v0, v1, v2, v0, v1, v2)
    taa = _quadratic_form(s, a0, a1, a2, a0, a1, a2)
    tbb = _quadratic_form(s, b0, b1, b2, b0, b1, b2)
    tab = _quadratic_form(s, a0, a1, a2, b0, b1, b2)
    mid = 0.5 * (taa + tbb)
    rad = math.hypot(0.5 * (taa - tbb), tab)
    hi, lo = mid + rad, mid - rad
    if lo >= 0.0:  # T whole
        ka, kb, kab = taa, tbb, tab
    elif hi > 0.0:  # mu+ u u^T = mu+ / (mu+ - mu-) (T - mu- I)
        g = hi / (hi - lo)
        ka, kb, kab = g * (taa - lo), g * (tbb - lo), g * tab
    else:
        ka = kb = kab = 0.0
    lv = lam if lam > 0.0 else 0.0
    out[0] = lv * v0 * v0 + ka * a0 * a0 + kb * b0 * b0 + 2.0 * kab * a0 * b0
    out[1] = lv * v1 * v1 + ka * a1 * a1 + kb * b1 * b1 + 2.0 * kab * a1 * b1
    out[2] = lv * v2 * v2 + ka * a2 * a2 + kb * b2 * b2 + 2.0 * kab * a2 * b2
    out[3] = lv * v0 * v1 + ka * a0 * a1 + kb * b0 * b1 + kab * (a0 * b1 + a1 * b0)
    out[4] = lv * v1 * v2 + ka * a1 * a2 + kb * b1 * b2 + kab * (a1 * b2 + a2 * b1)
    out[5] = lv * v2 * v0 + ka * a2 * a0 + kb * b2 * b0 + kab * (a2 * b0 + a0 * b2)


@njit(cache=True, parallel=True, error_model="numpy")
def artificial_stress(sigma, rho, eps, nchunk=1):
    """Artificial stress R_i / rho_i^2 against the tensile instability [Gray2001], (N, 6).

    In the principal frame R'_aa = -eps sigma'_aa / rho^2 where sigma'_aa > 0 (tension), else 0;
    rotated back to x, y, z: -eps / rho^2 times the tensile part of sigma
    (:func:`_tensile_part`, closed form). Rows with no tensile principal stress (checked first
    by Gershgorin discs) are zero. Units Pa m^6/kg^2. The rows are done in ``nchunk`` chunks,
    each with its own work row.
    """
    n = sigma.shape[0]
    R = np.zeros((n, 6))
    for ch in prange(nchunk):
        part = np.empty(6)
        lo, hi = _rows(ch, nchunk, n)
        for i in range(lo, hi):
            s = sigma[i]
            if (s[0] + abs(s[3]) + abs(s[5]) <= 0.0 and s[1] + abs(s[3]) + abs(s[4]) <= 0.0
                    and s[2] + abs(s[4]) + abs(s[5]) <= 0.0):
                continue
            _tensile_part(s, part)
            k = -eps / (rho[i] * rho[i])
            for c in range(6):
                R[i, c] = k * part[c]
    return R


# ---------------------------------------------------------------------------------------------
# momentum and energy
# ---------------------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _av_pi(vr, r2, hij, cij, rhoij, alpha, beta, eta2):
    """Monaghan artificial viscosity Pi_ij (zero unless the pair approaches, v_ij.x_ij < 0)."""
    if vr >= 0.0:
        return 0.0
    mu = hij * vr / (r2 + eta2 * hij * hij)
    return (-alpha * cij * mu + beta * mu * mu) / rhoij


#: artificial-viscosity form -> id inside the numba loops (``SPHParameters.av``)
AV_IDS = {"monaghan": 0, "balsara": 1, "bulk": 2}
AV_MONAGHAN, AV_BALSARA, AV_BULK = 0, 1, 2


class MomentumParameters(NamedTuple):
    """The numerical parameters of :func:`momentum_rate` (:class:`~solver.sph.SPHParameters`).

    ``alpha``, ``beta``, ``av_eta2``: Monaghan AV; ``h_factor``: h / dx; ``art_stress_n``: the
    exponent of the artificial stress' f_ij; ``av_form``: the AV form's id (:data:`AV_IDS`).
    """

    alpha: float
    beta: float
    av_eta2: float
    h_factor: float
    art_stress_n: float
    av_form: float = 0.0


def momentum_parameters(params) -> MomentumParameters:
    """The :class:`MomentumParameters` of an :class:`~solver.sph.SPHParameters` (as floats)."""
    return MomentumParameters(*(float(getattr(params, name))
                                for name in MomentumParameters._fields[:-1]),
                              float(AV_IDS[params.av]))


@njit(cache=True, parallel=True, error_model="numpy", fastmath=True)
def momentum_rate(pairs, f, sigma, R, visc, rate, prm, kid, nchunk=1, B=None, spans=None):
    """Acceleration in the symmetric stress form, with AV and artificial stress [Gray2001].

        dv_i/dt = sum_j m_j ( sigma_i/rho_i^2 + sigma_j/rho_j^2 + f_ij^n (R_i + R_j)
                              - (Pi_ij + Q_i + Q_j) I ) . grad_i W_ij,   f_ij = W(r_ij) / W(dx)

    with dx = h_ij / h_factor the initial spacing, R from :func:`artificial_stress` (both
    ``sigma`` and ``R`` given for every row of ``f``, ghosts included) and ``prm`` the
    :class:`MomentumParameters`. The AV (module docstring) is Pi_ij for the Monaghan form,
    Pi_ij (visc_i + visc_j)/2 for Balsara's (``visc`` = f), and Q_i = visc_i = q_i / rho_i^2
    with Pi_ij on the approach that the strain rates ``rate`` (n, 6) do not explain for the bulk
    viscosity; ``visc`` and ``rate`` (every row, ghosts included) are read only by the forms
    that use them.
    With the kernel-gradient correction ``B`` (every row, ghosts included, [6] as the stress;
    :func:`correction_matrix`), the stress terms are sigma_i B_i / rho_i^2 + sigma_j B_j / rho_j^2:
    the force whose work is the stress power of the corrected velocity gradient
    L_i = (1/rho_i) sum_j m_j (v_j - v_i) (x) B_i grad_i W_ij (:func:`kinematics`), pair by
    pair, so energy and momentum stay exact with the correction [Bonet1999]; the AV and the
    artificial stress keep the plain gradient.
    The bracket T_ij is symmetric in (i, j) and grad_j W_ji = -grad_i W_ij, so with a half
    neighbour list each pair adds m_j T.grad to i and -m_i T.grad to j: total momentum is
    conserved to round-off. Pairs with an eroded particle, and pairs that open a crack (module
    docstring), carry no force. Also returns the heating by the pair terms that are not stress
    work, q_i = sum_j m_j v_ij . ((Pi_ij/2 + Q_i) I - f^n (R_i + R_j)/2) . grad_i W_ij [W/kg]
    (AV heating and artificial-stress work; each pair's work goes to its two particles, the
    bulk pressure's by their own Q), for :func:`solver.sph.energy.advance_energy`.

    Returns
    -------
    accel : (n_owned, 3) [m/s^2]
    dissipation : (n_owned,) [W/kg]
    av_heating : (n_owned,) [W/kg], the AV part of ``dissipation``
    """
    n_owned, offsets, indices = pairs
    x, v, m, rho, h, body, c, state = f.x, f.v, f.m, f.rho, f.h, f.body, f.sound_speed, f.state
    alpha, beta, eta2, h_factor, n_as, av_form = prm
    corrected = B is not None
    A = _stress_over_rho2(sigma, rho)
    if corrected:  # sigma B / rho^2 = A + C: C only in the rows whose B is not I
        C, bent = _correction_part_over_rho2(sigma, B, rho)
    else:
        C, bent = np.zeros((0, 9)), np.zeros(0, np.bool_)
    inv_w_dx = 1.0 / w_shape(1.0 / h_factor, kid)
    tense = _nonzero_rows(R)
    if spans is None:
        spans = chunk_spans(pairs, nchunk)
    bounds, first, start = spans
    buf = np.zeros((start[nchunk], 5))  # ax, ay, az, AV heat, artificial-stress work
    for ch in prange(nchunk):
        lo, hi = bounds[ch], bounds[ch + 1]
        o = start[ch] - first[ch]  # buffer row of row 0 in this chunk's span
        for i in range(lo, hi):
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                if body[j] != body[i]:
                    continue
                dx, dy, dz = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2]
                r2 = dx * dx + dy * dy + dz * dz
                hij = 0.5 * (h[i] + h[j])
                g, w = kernel_pair(math.sqrt(r2), 1.0 / hij, kid)
                if g == 0.0:
                    continue
                if state[i] | state[j]:  # eroded, or opening a crack: no force
                    if ((state[i] | state[j]) & ERODED
                            or _opens(f, i, j, dx, dy, dz, math.sqrt(r2))):
                        continue
                gx, gy, gz = g * dx, g * dy, g * dz                       # grad_i W_ij
                vx, vy, vz = v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]
                qi = qj = 0.0
                if av_form == AV_BULK:   # bulk viscosity: q_i / rho_i^2 as a pressure ...
                    qi = visc[i]
                    qj = visc[j]
                    pi = 0.0
                    vr = vx * dx + vy * dy + vz * dz
                    if vr < 0.0:         # ... and Pi_ij on the approach the smooth flow lacks
                        smooth = 0.5 * (
                            (rate[i, 0] + rate[j, 0]) * dx * dx
                            + (rate[i, 1] + rate[j, 1]) * dy * dy
                            + (rate[i, 2] + rate[j, 2]) * dz * dz
                            + 2.0 * ((rate[i, 3] + rate[j, 3]) * dx * dy
                                     + (rate[i, 4] + rate[j, 4]) * dy * dz
                                     + (rate[i, 5] + rate[j, 5]) * dz * dx))
                        res = vr - smooth
                        if res < 0.0:
                            pi = _av_pi(max(vr, res), r2, hij, 0.5 * (c[i] + c[j]),
                                        0.5 * (rho[i] + rho[j]), alpha, beta, eta2)
                else:
                    pi = _av_pi(vx * dx + vy * dy + vz * dz, r2, hij, 0.5 * (c[i] + c[j]),
                                0.5 * (rho[i] + rho[j]), alpha, beta, eta2)
                    if av_form == AV_BALSARA:
                        pi *= 0.5 * (visc[i] + visc[j])
                pq = pi + qi + qj
                if tense[i] or tense[j]:  # else R_i + R_j = 0: the same zeros, not computed
                    fn = _power(w * inv_w_dx, n_as)
                    q0, q1, q2 = (fn * (R[i, 0] + R[j, 0]), fn * (R[i, 1] + R[j, 1]),
                                  fn * (R[i, 2] + R[j, 2]))
                    q3, q4, q5 = (fn * (R[i, 3] + R[j, 3]), fn * (R[i, 4] + R[j, 4]),
                                  fn * (R[i, 5] + R[j, 5]))
                    work = -0.5 * (vx * (q0 * gx + q3 * gy + q5 * gz)
                                   + vy * (q3 * gx + q1 * gy + q4 * gz)
                                   + vz * (q5 * gx + q4 * gy + q2 * gz))
                else:
                    q0 = q1 = q2 = q3 = q4 = q5 = work = 0.0
                t0 = A[i, 0] + A[j, 0] + q0 - pq       # the pair tensor T_ij, [6]
                t1 = A[i, 1] + A[j, 1] + q1 - pq
                t2 = A[i, 2] + A[j, 2] + q2 - pq
                t3 = A[i, 3] + A[j, 3] + q3
                t4 = A[i, 4] + A[j, 4] + q4
                t5 = A[i, 5] + A[j, 5] + q5
                fx = t0 * gx + t3 * gy + t5 * gz        # T_ij . grad_i W_ij
                fy = t3 * gx + t1 * gy + t4 * gz
                fz = t5 * gx + t4 * gy + t2 * gz
                if corrected and (bent[i] or bent[j]):  # + (C_i + C_j) . grad_i W_ij, [9]
                    fx += ((C[i, 0] + C[j, 0]) * gx + (C[i, 1] + C[j, 1]) * gy
                           + (C[i, 2] + C[j, 2]) * gz)
                    fy += ((C[i, 3] + C[j, 3]) * gx + (C[i, 4] + C[j, 4]) * gy
                           + (C[i, 5] + C[j, 5]) * gz)
                    fz += ((C[i, 6] + C[j, 6]) * gx + (C[i, 7] + C[j, 7]) * gy
                           + (C[i, 8] + C[j, 8]) * gz)
                vg = vx * gx + vy * gy + vz * gz
                heat_i = (0.5 * pi + qi) * vg
                heat_j = (0.5 * pi + qj) * vg
                mj = m[j]
                buf[o + i, 0] += mj * fx
                buf[o + i, 1] += mj * fy
                buf[o + i, 2] += mj * fz
                buf[o + i, 3] += mj * heat_i
                buf[o + i, 4] += mj * work
                if j < n_owned:
                    mi = m[i]
                    buf[o + j, 0] -= mi * fx
                    buf[o + j, 1] -= mi * fy
                    buf[o + j, 2] -= mi * fz
                    buf[o + j, 3] += mi * heat_j
                    buf[o + j, 4] += mi * work
    out = reduce_spans(buf, first, start, n_owned)
    return out[:, :3].copy(), out[:, 3] + out[:, 4], out[:, 3].copy()


@njit(cache=True, parallel=True)
def _nonzero_rows(R):
    """Whether each row of R has a nonzero entry (the rows with an artificial stress)."""
    out = np.zeros(R.shape[0], np.bool_)
    for i in prange(R.shape[0]):
        for c in range(R.shape[1]):
            if R[i, c] != 0.0:
                out[i] = True
                break
    return out


@njit(cache=True, inline="always", error_model="numpy")
def _power(t, n):
    """t**n, with the default n = 4 as two squarings."""
    if n == 4.0:
        t2 = t * t
        return t2 * t2
    return t**n


@njit(cache=True, parallel=True, error_model="numpy")
def _correction_part_over_rho2(sigma, B, rho):
    """C_i = sigma_i (B_i - I) / rho_i^2 as a row-major [9], and whether B_i is not I.

    Both given as [6], symmetric. The rows the correction leaves plain add nothing to a pair's
    force (:func:`momentum_rate` adds C only where a pair has a row with B not I).
    """
    n = sigma.shape[0]
    C = np.zeros((n, 9))
    bent = np.zeros(n, np.bool_)
    for i in prange(n):
        if (B[i, 0] == 1.0 and B[i, 1] == 1.0 and B[i, 2] == 1.0 and B[i, 3] == 0.0
                and B[i, 4] == 0.0 and B[i, 5] == 0.0):
            continue
        bent[i] = True
        inv = 1.0 / (rho[i] * rho[i])
        for a in range(3):
            for b in range(3):
                acc = 0.0
                for c in range(3):
                    acc += sigma[i, _VOIGT[a, c]] * (B[i, _VOIGT[c, b]] - (1.0 if c == b else 0.0))
                C[i, 3 * a + b] = acc * inv
    return C, bent


@njit(cache=True, parallel=True, error_model="numpy")
def _stress_over_rho2(sigma, rho):
    A = np.empty_like(sigma)
    for i in prange(sigma.shape[0]):
        inv = 1.0 / (rho[i] * rho[i])
        for c in range(6):
            A[i, c] = sigma[i, c] * inv
    return A
