"""Symmetric tensors in six components: storage order, von Mises, Jaumann rotation.

Storage (docs/conventions.md): a symmetric tensor is ``[..., 6]`` in the order
``xx, yy, zz, xy, yz, zx`` (tensor components, not engineering shear strains); a spin
``W = (L - L^T)/2`` is ``[..., 3]`` in the order ``W_xy, W_yz, W_zx``.

The point functions (:func:`double_dot`, :func:`von_mises`, :func:`equivalent_strain_rate`,
:func:`jaumann_rotate`)
are plain arithmetic on their arguments, so one formula serves twice: called with numpy arrays
(one component per argument) it works on whole fields, and compiled by numba
(:mod:`solver.materials.strength` wraps them with ``njit``) it runs inside the kernels. This
module itself imports only numpy.
"""

from __future__ import annotations

import numpy as np

#: component names of the ``[..., 6]`` storage of a symmetric tensor
SYMMETRIC_COMPONENTS = ("xx", "yy", "zz", "xy", "yz", "zx")
#: component names of the ``[..., 3]`` storage of a spin
SPIN_COMPONENTS = ("xy", "yz", "zx")
#: ``SYMMETRIC_INDEX[a, b]``: position of the component (a, b) in the ``[..., 6]`` storage
SYMMETRIC_INDEX = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2]], dtype=np.int64)


def to_matrix(t6) -> np.ndarray:
    """``[..., 6]`` symmetric tensors as ``[..., 3, 3]`` matrices."""
    t6 = np.asarray(t6, dtype=np.float64)
    return t6[..., SYMMETRIC_INDEX]


def from_matrix(m) -> np.ndarray:
    """``[..., 3, 3]`` matrices as ``[..., 6]`` symmetric tensors (their symmetric part)."""
    m = np.asarray(m, dtype=np.float64)
    sym = 0.5 * (m + np.swapaxes(m, -1, -2))
    return np.stack([sym[..., 0, 0], sym[..., 1, 1], sym[..., 2, 2],
                     sym[..., 0, 1], sym[..., 1, 2], sym[..., 2, 0]], axis=-1)


def spin_matrix(w3) -> np.ndarray:
    """``[..., 3]`` spins ``W_xy, W_yz, W_zx`` as antisymmetric ``[..., 3, 3]`` matrices."""
    w3 = np.asarray(w3, dtype=np.float64)
    out = np.zeros(w3.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 1, 2], out[..., 2, 0] = w3[..., 0], w3[..., 1], w3[..., 2]
    out[..., 1, 0], out[..., 2, 1], out[..., 0, 2] = -w3[..., 0], -w3[..., 1], -w3[..., 2]
    return out


def double_dot(a0, a1, a2, a3, a4, a5, b0, b1, b2, b3, b4, b5):
    """``A : B`` of two symmetric tensors (the shear components count twice).

    Scalars or arrays (one per component); the sum is ``(a0 b0 + a1 b1 + a2 b2) + 2 (a3 b3 +
    a4 b4 + a5 b5)``, in that order.
    """
    return a0 * b0 + a1 * b1 + a2 * b2 + 2.0 * (a3 * b3 + a4 * b4 + a5 * b5)


def von_mises(s0, s1, s2, s3, s4, s5):
    """Von Mises equivalent ``sqrt(3/2 S:S)`` of a deviatoric tensor (same unit as S).

    The shear components count twice in ``S:S``. Scalars or arrays (one per component).
    """
    return np.sqrt(1.5 * (s0 * s0 + s1 * s1 + s2 * s2 + 2.0 * (s3 * s3 + s4 * s4 + s5 * s5)))


def von_mises_field(S) -> np.ndarray:
    """:func:`von_mises` of ``[N, 6]`` deviatoric tensors, as an ``[N]`` array."""
    S = np.asarray(S, dtype=np.float64)
    return von_mises(S[:, 0], S[:, 1], S[:, 2], S[:, 3], S[:, 4], S[:, 5])


def equivalent_strain_rate(d0, d1, d2, d3, d4, d5):
    """Equivalent strain rate ``sqrt(2/3 D':D')`` of a strain-rate tensor (1/s)."""
    tr = (d0 + d1 + d2) / 3.0
    a0 = d0 - tr
    a1 = d1 - tr
    a2 = d2 - tr
    shear = d3 * d3 + d4 * d4 + d5 * d5
    return np.sqrt(2.0 / 3.0 * (a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * shear))


def jaumann_rotate(s0, s1, s2, s3, s4, s5, wxy, wyz, wzx, dt):
    """Rotate a symmetric tensor by the spin over dt: ``S + dt (W S - S W)`` (explicit step).

    ``W = (L - L^T)/2`` with ``W_xy = W[0,1]``, ``W_yz = W[1,2]``, ``W_zx = W[2,0]``. Since S
    is symmetric and W antisymmetric, ``W S - S W = W S + (W S)^T``. Returns the six rotated
    components.
    """
    # W = [[0, wxy, -wzx], [-wxy, 0, wyz], [wzx, -wyz, 0]]; S = [[s0, s3, s5], [s3, s1, s4],
    # [s5, s4, s2]]; A = W S
    a00 = wxy * s3 - wzx * s5
    a11 = -wxy * s3 + wyz * s4
    a22 = wzx * s5 - wyz * s4
    a01 = wxy * s1 - wzx * s4
    a10 = -wxy * s0 + wyz * s5
    a12 = -wxy * s5 + wyz * s2
    a21 = wzx * s3 - wyz * s1
    a20 = wzx * s0 - wyz * s3
    a02 = wxy * s4 - wzx * s2
    return (
        s0 + dt * 2.0 * a00,
        s1 + dt * 2.0 * a11,
        s2 + dt * 2.0 * a22,
        s3 + dt * (a01 + a10),
        s4 + dt * (a12 + a21),
        s5 + dt * (a20 + a02),
    )
