"""Nose shapes of a projectile that is a body of revolution: length, radius profile, volume.

Pure math (SI units, no numpy), shared by the case's validation (:mod:`solver.config`: does the
nose fit the projectile?) and the particle lattice (:mod:`solver.geometry`: which lattice
particles lie inside the body, and the exact volume its mass is scaled to).

The projectile is a cylinder of radius ``r`` and overall length ``L`` (nose tip to tail) whose
front ``l_n`` is the nose; ``s`` is the distance from the nose tip along the axis and ``y(s)``
the body's radius there (``y = r`` on the cylinder, ``s >= l_n``).

``flat``
    No nose: ``l_n = 0``, the paper's flat-ended cylinder.
``hemispherical``
    A half sphere of the projectile's radius: ``l_n = r``, ``y(s) = sqrt(r^2 - (r - s)^2)``,
    volume ``2/3 pi r^3``.
``conical``
    A cone of half-angle ``alpha``: ``l_n = r / tan(alpha)``, ``y(s) = s tan(alpha)``, volume
    ``pi r^2 l_n / 3``.
``ogive``
    A tangent ogive of calibre-radius-head ``CRH`` (the ogive's arc radius in calibres,
    ``R = CRH d = 2 CRH r``; CRH >= 1/2, CRH = 1/2 is the hemisphere): the arc is tangent to the
    cylinder where the nose meets it, so ``l_n = sqrt(R^2 - (R - r)^2) = sqrt(2 R r - r^2)`` and
    ``y(s) = sqrt(R^2 - (l_n - s)^2) - (R - r)``. Its volume, from
    ``pi int_0^l_n y^2 ds`` with ``u = l_n - s`` and ``sqrt(R^2 - l_n^2) = R - r``::

        V = pi [ R^2 l_n - l_n^3 / 3 - (R - r) R^2 asin(l_n / R) ]

    (CRH = 1/2: ``R = l_n = r``, ``V = pi (r^3 - r^3/3) = 2/3 pi r^3``, the hemisphere).

The whole projectile's volume is ``pi r^2 (L - l_n) + V_nose``.

Examples
--------
>>> import math
>>> r = 6.35e-3
>>> round(nose_volume("hemispherical", r) / (2 / 3 * math.pi * r**3), 12)
1.0
>>> round(nose_length("ogive", r, crh=3.0) / r, 6)   # sqrt(11)
3.316625
"""

from __future__ import annotations

import math

#: the nose shapes
NOSES = ("flat", "hemispherical", "ogive", "conical")

#: the smallest calibre-radius-head of a tangent ogive (its arc radius equals the body radius:
#: a hemisphere)
MIN_CRH = 0.5


def _check(nose: str, radius: float, crh: float | None, half_angle: float | None) -> None:
    if nose not in NOSES:
        raise ValueError(f"unknown nose {nose!r} (known: {', '.join(NOSES)})")
    if not radius > 0:
        raise ValueError(f"radius must be positive, got {radius!r}")
    if nose == "ogive" and not (crh is not None and crh >= MIN_CRH):
        raise ValueError(f"an ogive nose needs crh >= {MIN_CRH}, got {crh!r}")
    if nose == "conical" and not (half_angle is not None and 0 < half_angle < 0.5 * math.pi):
        raise ValueError(f"a conical nose needs 0 < half_angle < pi/2 (rad), got {half_angle!r}")


def nose_length(nose: str, radius: float, crh: float | None = None,
                half_angle: float | None = None) -> float:
    """Length ``l_n`` of the nose along the axis (m).

    Parameters
    ----------
    nose : str
        One of :data:`NOSES`.
    radius : float
        The body's radius r (m).
    crh : float, optional
        Calibre-radius-head of an ogive (>= 1/2).
    half_angle : float, optional
        Half-angle of a cone (rad), in (0, pi/2).
    """
    _check(nose, radius, crh, half_angle)
    if nose == "flat":
        return 0.0
    if nose == "hemispherical":
        return radius
    if nose == "conical":
        return radius / math.tan(half_angle)
    big = 2.0 * crh * radius
    return math.sqrt(2.0 * big * radius - radius * radius)


def nose_radius(nose: str, radius: float, s: float, crh: float | None = None,
                half_angle: float | None = None) -> float:
    """Radius ``y(s)`` of the body at a distance ``s`` (m) behind the nose tip (m).

    0 ahead of the tip (``s < 0``), ``radius`` on the cylinder (``s >= l_n``).
    """
    length = nose_length(nose, radius, crh, half_angle)
    if s < 0.0:
        return 0.0
    if s >= length:
        return radius
    if nose == "hemispherical":
        return math.sqrt(max(0.0, radius * radius - (radius - s) ** 2))
    if nose == "conical":
        return s * math.tan(half_angle)
    big = 2.0 * crh * radius
    return math.sqrt(max(0.0, big * big - (length - s) ** 2)) - (big - radius)


def nose_volume(nose: str, radius: float, crh: float | None = None,
                half_angle: float | None = None) -> float:
    """Volume of the nose alone, ``0 <= s <= l_n`` (m^3): the closed forms of the module."""
    length = nose_length(nose, radius, crh, half_angle)
    if nose == "flat":
        return 0.0
    if nose == "hemispherical":
        return 2.0 / 3.0 * math.pi * radius**3
    if nose == "conical":
        return math.pi * radius * radius * length / 3.0
    big = 2.0 * crh * radius
    return math.pi * (big * big * length - length**3 / 3.0
                      - (big - radius) * big * big * math.asin(min(1.0, length / big)))


def body_volume(nose: str, radius: float, length: float, crh: float | None = None,
                half_angle: float | None = None) -> float:
    """Volume of the whole projectile of overall ``length`` (m): ``pi r^2 (L - l_n) + V_nose``.

    Raises
    ------
    ValueError
        The nose is longer than the projectile.
    """
    l_n = nose_length(nose, radius, crh, half_angle)
    if l_n > length:
        raise ValueError(f"the {nose} nose ({l_n:.6g} m) is longer than the projectile "
                         f"({length:.6g} m)")
    return math.pi * radius * radius * (length - l_n) + nose_volume(nose, radius, crh, half_angle)
