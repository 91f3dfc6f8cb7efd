"""What a run means: projectile velocity, residual velocity, penetration time, energies, cone.

Pure functions of arrays (SI units), used on the live run by :mod:`solver.run` and on stored
runs by the notebooks and the explorer.

Definitions
-----------
Projectile velocity
    The mass-weighted axial velocity of the projectile's particles, counted positive in the
    direction of flight (-z): ``v = -sum(m v_z) / sum(m)``.
Impact and exit times
    Impact: the projectile's nose face (its lowest particle centre less half a plane spacing)
    reaches the front face z = 0. Exit: its tail (the 99th percentile of its particles' z, so that a
    few particles left stuck in the target do not count) has passed below the back face
    z = -(h1 + h2). The penetration time is exit time minus impact time.
Residual velocity V_r
    After exit, the first window of ``window`` seconds over which the projectile velocity varies
    by no more than ``settle_frac * V0`` ("settled"); V_r is the mean velocity over that window.
    If the projectile never exits (below the ballistic limit) and its velocity has settled at
    the end of the run: V_r = 0 when it has stopped (``|v| <= stop_frac * V0``, status
    ``"stopped"``), and V_r is the settled velocity, **negative**, when it rebounds (moves in +z,
    status ``"rebound"``). Otherwise V_r is NaN with status ``"unfinished"`` (run longer).
Absorbed energy
    ``M_p (V0^2 - V_r^2) / 2`` with the projectile's initial mass M_p, as in the paper's eq. (36).
Momentum bound on V_r
    A flat-nosed projectile that punches a plug out of the target must push that plug at
    least as fast as itself, and the clamped target can only take momentum away, so
    ``V_r <= V0 M_p / (M_p + m_plug)`` with ``m_plug`` the mass of the target material in the
    projectile's footprint (:func:`momentum_bound`). A computed V_r above it breaks momentum
    conservation. Two plugs are reported: the backing layer alone (the weakest bound, valid
    even if all ceramic in front of the nose is ejected sideways or backwards) and the whole
    stack.
Energy error
    The largest relative departure of the total energy from its initial value,
    ``max_t |E(t) - E(0)| / |E(0)|``.
Cone radius
    From the damage field on the ceramic's back face: the ceramic particles whose reference
    (initial) position lies within ``band`` above z = -h1, with damage >= ``threshold``; the
    radius of the disc of equal area (``method="area"``: ``sqrt(A / pi)`` with A the damaged
    cells' area, times the symmetry factor) or a quantile of their distances from the impact
    axis (``method="quantile"``). The area measure ignores where isolated damaged particles lie;
    the quantile measure ignores the farthest ``1 - quantile`` of them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from solver import tensors

#: default settling tolerance (fraction of V0 over the window) and window (s)
SETTLE_FRAC = 0.005
SETTLE_WINDOW = 2.0e-6
#: below this fraction of V0 a settled projectile counts as stopped
STOP_FRAC = 0.01
#: fraction of projectile particles allowed to lag behind at exit
TAIL_QUANTILE = 0.99


def projectile_velocity(velocity_z: np.ndarray, mass: np.ndarray, mask=None) -> float:
    """Mass-weighted axial speed of the projectile (m/s), positive in -z.

    Parameters
    ----------
    velocity_z : ndarray (N,)
        Particle velocity along z (m/s).
    mass : ndarray (N,)
        Particle mass (kg).
    mask : ndarray (N,) of bool, optional
        The projectile's particles (all if None).
    """
    vz = np.asarray(velocity_z, dtype=float)
    m = np.asarray(mass, dtype=float)
    if mask is not None:
        vz, m = vz[mask], m[mask]
    total = m.sum()
    if total <= 0:
        raise ValueError("the projectile has no mass")
    return float(-(m * vz).sum() / total)


def nose_and_tail(z: np.ndarray, half_plane: float = 0.0, tail_quantile: float = TAIL_QUANTILE):
    """The projectile's nose face and tail (m) from its particles' z.

    Parameters
    ----------
    z : ndarray (N,)
        The projectile's particle z (m).
    half_plane : float
        Half the projectile's plane spacing (m): the nose face lies this far below the lowest
        centre.
    tail_quantile : float
        Quantile of z taken as the tail.
    """
    z = np.asarray(z, dtype=float)
    return float(z.min() - half_plane), float(np.quantile(z, tail_quantile))


def _first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time y falls to or below level, linearly interpolated; NaN if never."""
    below = np.nonzero(y <= level)[0]
    if below.size == 0:
        return float("nan")
    k = int(below[0])
    if k == 0:
        return float(t[0])
    t0, t1, y0, y1 = t[k - 1], t[k], y[k - 1], y[k]
    return float(t0 + (level - y0) * (t1 - t0) / (y1 - y0))


@dataclass(frozen=True)
class Penetration:
    """Impact and exit times (s) and their difference; NaN where it did not happen."""

    t_impact: float
    t_exit: float

    @property
    def duration(self) -> float:
        """Penetration time t_exit - t_impact (s)."""
        return self.t_exit - self.t_impact

    @property
    def perforated(self) -> bool:
        """True when the projectile left the back face."""
        return bool(np.isfinite(self.t_exit))


def penetration_times(t, z_nose, z_tail, z_back: float, z_front: float = 0.0) -> Penetration:
    """Impact time (nose reaches the front face) and exit time (tail passes the back face).

    Parameters
    ----------
    t, z_nose, z_tail : ndarray (T,)
        Time (s) and the projectile's nose face and tail (m), as from :func:`nose_and_tail`.
    z_back : float
        The target's back face, -(h1 + h2) (m).
    z_front : float
        The target's front face (m), 0 by the conventions.
    """
    t = np.asarray(t, dtype=float)
    return Penetration(
        t_impact=_first_crossing(t, np.asarray(z_nose, dtype=float), z_front),
        t_exit=_first_crossing(t, np.asarray(z_tail, dtype=float), z_back),
    )


@dataclass(frozen=True)
class Residual:
    """A residual velocity (m/s) with its status and the time it was read (s).

    ``status`` is ``"perforated"``, ``"stopped"`` (value 0), ``"rebound"`` (value negative) or
    ``"unfinished"`` (value NaN).
    """

    value: float
    status: str
    time: float


def _settled_window(t, v, start_index, window, tol):
    """The first settled index range [a, b] (b inclusive), or None.

    It starts at or after ``start_index``, spans at least ``window`` of time, and
    max(v) - min(v) <= tol over it.
    """
    n = t.size
    b = start_index
    for a in range(start_index, n):
        b = max(b, a)
        while b < n and t[b] - t[a] < window:
            b += 1
        if b >= n:
            return None
        seg = v[a : b + 1]
        if seg.max() - seg.min() <= tol:
            return a, b
    return None


def residual_velocity(
    t,
    v,
    v0: float,
    t_exit: float,
    window: float = SETTLE_WINDOW,
    settle_frac: float = SETTLE_FRAC,
    stop_frac: float = STOP_FRAC,
) -> Residual:
    """The residual velocity of a velocity history (see the module's definitions).

    Parameters
    ----------
    t, v : ndarray (T,)
        Time (s) and projectile velocity (m/s, positive in -z), increasing t.
    v0 : float
        Impact speed (m/s).
    t_exit : float
        Exit time (s) from :func:`penetration_times`; NaN if the projectile did not exit.
    window : float
        Settling window (s).
    settle_frac, stop_frac : float
        Settling tolerance and stopping threshold as fractions of ``v0``.

    Examples
    --------
    >>> t = np.linspace(0, 10e-6, 101)
    >>> v = np.where(t < 5e-6, 675 - 10e6 * t, 625.0)
    >>> residual_velocity(t, v, 675.0, t_exit=5e-6).value
    625.0
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    if t.size != v.size:
        raise ValueError("t and v differ in length")
    tol = settle_frac * abs(v0)
    if np.isfinite(t_exit):
        start = int(np.searchsorted(t, t_exit, side="left"))
        found = _settled_window(t, v, start, window, tol)
        if found is None:
            return Residual(float("nan"), "unfinished", float("nan"))
        a, b = found
        return Residual(float(v[a : b + 1].mean()), "perforated", float(t[b]))
    if t.size == 0 or t[-1] - t[0] < window:
        return Residual(float("nan"), "unfinished", float("nan"))
    a = int(np.searchsorted(t, t[-1] - window, side="right")) - 1
    seg = v[max(a, 0) :]
    if seg.max() - seg.min() > tol:
        return Residual(float("nan"), "unfinished", float("nan"))
    value = float(seg.mean())
    if abs(value) <= stop_frac * abs(v0):
        return Residual(0.0, "stopped", float(t[-1]))
    if value < 0:
        return Residual(value, "rebound", float(t[-1]))
    return Residual(float("nan"), "unfinished", float("nan"))


def absorbed_energy(projectile_mass: float, v0: float, v_r: float) -> float:
    """Energy absorbed by the target, ``M_p (V0^2 - V_r^2) / 2`` (J); NaN if V_r is NaN."""
    return 0.5 * projectile_mass * (v0 * v0 - v_r * v_r)


def plug_mass(radius: float, layers: Sequence[tuple[float, float]]) -> float:
    """Mass (kg) of a cylindrical plug of ``radius`` (m) through ``layers``.

    ``layers`` is a sequence of ``(thickness [m], density [kg/m^3])``.
    """
    if radius <= 0:
        raise ValueError(f"plug radius must be positive, got {radius}")
    return float(np.pi * radius**2 * sum(float(t) * float(rho) for t, rho in layers))


def momentum_bound(v0: float, projectile_mass: float, plug: float) -> float:
    """Largest residual velocity momentum allows when a plug of mass ``plug`` is punched (m/s).

    ``V0 M_p / (M_p + m_plug)``: the projectile's momentum ``M_p V0`` is shared with a plug that
    moves at least as fast as the projectile; whatever the rest of the target takes only lowers
    V_r further.
    """
    if projectile_mass <= 0 or plug < 0:
        raise ValueError("projectile mass must be positive and plug mass non-negative")
    return float(v0) * projectile_mass / (projectile_mass + plug)


def momentum_bound_curves(target, projectile, v0) -> dict[str, np.ndarray]:
    """The momentum bound on V_r (m/s) at impact speeds ``v0`` (m/s), two plugs.

    ``V0 M_p / (M_p + m_plug)`` (:func:`momentum_bound`) for a plug of the
    projectile's radius through the backing alone (``"backing_plug"``) and through ceramic
    and backing (``"stack_plug"``), as in the run summaries' ``v_r_bound_*`` (flat nose).

    Parameters
    ----------
    target, projectile
        :class:`solver.analytic.Target` and :class:`~solver.analytic.Projectile` (SI).
    v0 : array_like
        Impact speeds (m/s).
    """
    backing = [(target.backing.thickness, target.backing.density)]
    stack = [(target.ceramic.thickness, target.ceramic.density), *backing]
    v0 = np.asarray(v0, dtype=float)
    return {name: v0 * momentum_bound(1.0, projectile.mass, plug_mass(projectile.radius, layers))
            for name, layers in (("backing_plug", backing), ("stack_plug", stack))}


def total_energy(series: Mapping[str, Sequence[float]], components: Sequence[str]) -> np.ndarray:
    """The sum of the named energy series (J), e.g. kinetic + internal."""
    if not components:
        raise ValueError("no energy components")
    return np.sum([np.asarray(series[name], dtype=float) for name in components], axis=0)


def energy_error(total) -> float:
    """Largest relative departure of the total energy from its start, ``max|E - E0| / |E0|``."""
    e = np.asarray(total, dtype=float)
    if e.size == 0 or e[0] == 0:
        return float("nan")
    return float(np.max(np.abs(e - e[0])) / abs(e[0]))


def cone_radius(
    position0,
    damage,
    is_ceramic,
    z_back_of_ceramic: float,
    band: float,
    cell_area: float,
    threshold: float = 0.5,
    symmetry_factor: int = 1,
    method: str = "area",
    quantile: float = 0.9,
) -> float:
    """Radius of the damaged (cone) region on the ceramic's back face (m).

    Parameters
    ----------
    position0 : ndarray (N, 3)
        Reference (initial) positions (m); the damage is mapped back onto where the material was.
    damage : ndarray (N,)
        Damage in [0, 1].
    is_ceramic : ndarray (N,) of bool
        Ceramic particles.
    z_back_of_ceramic : float
        The ceramic's back face, -h1 (m).
    band : float
        Particles with ``z_back <= z0 <= z_back + band`` count as the back face (m); one plane
        spacing picks the last plane.
    cell_area : float
        In-plane area of one particle, dx^2 (m^2).
    threshold : float
        Damage at and above which a particle counts as broken.
    symmetry_factor : int
        4 for a quarter model (its damaged area is a quarter of the disc's), else 1.
    method : {"area", "quantile"}
        Equal-area disc radius, or the ``quantile`` of the damaged particles' axial distances.

    Returns
    -------
    float
        Cone radius (m); 0 if nothing on the back face is damaged.
    """
    x0 = np.asarray(position0, dtype=float)
    d = np.asarray(damage, dtype=float)
    sel = (
        np.asarray(is_ceramic, dtype=bool)
        & (x0[:, 2] >= z_back_of_ceramic)
        & (x0[:, 2] <= z_back_of_ceramic + band)
        & (d >= threshold)
    )
    if not np.any(sel):
        return 0.0
    if method == "area":
        area = np.count_nonzero(sel) * cell_area * symmetry_factor
        return float(np.sqrt(area / np.pi))
    if method == "quantile":
        r = np.hypot(x0[sel, 0], x0[sel, 1])
        return float(np.quantile(r, quantile))
    raise ValueError(f"unknown method {method!r} (area, quantile)")


def von_mises(S: np.ndarray) -> np.ndarray:
    """Von Mises stress from the deviatoric stress ``S[N, 6]`` (xx, yy, zz, xy, yz, zx), Pa.

    ``sigma_vm = sqrt(3/2 S:S)``, the off-diagonal components counted twice: the formula of
    :func:`solver.tensors.von_mises`, the one the material update uses.
    """
    return tensors.von_mises_field(S)
