"""Fit a cone half-angle law of the form of eq. (5) to cone radii measured by SPH runs.

Each run gives the damaged radius ``a`` on the ceramic's back face (``cone_radius_mm`` of its
summary). Florence's eq. (4), ``a = a_p + 2 h1 tan(theta)``, turns a half-angle law into radii;
:func:`fit_cone_law` finds the ``theta_ref`` and ``slope`` of :class:`solver.cone_law.ConeLaw`
(``v_ref`` held) that minimise the squared differences between these radii and the measured
ones, over every run at once (the law depends on V0 only). The points come from a sweep summary
CSV (:func:`points_from_summary`; the paper's projectile unless the CSV has ``diameter_mm``)
or from the finished run files of a folder (:func:`points_from_runs`).

Examples
--------
>>> import numpy as np
>>> from solver.cone_law import ConeLaw
>>> law = ConeLaw(np.radians(25.0), np.radians(0.02))
>>> v, h1 = np.array([400.0, 600.0, 800.0]), np.full(3, 3e-3)
>>> fit = fit_cone_law(v, cone_radii(law, v, h1, 6.35e-3), h1, 6.35e-3)
>>> round(float(np.degrees(fit.law.theta_ref)), 6), round(float(np.degrees(fit.law.slope)), 6)
(25.0, 0.02)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from solver.cone_law import EQ5_V_REF, ConeLaw
from solver.config import PAPER_DIAMETER_MM

MM = 1e-3


@dataclass(frozen=True)
class ConePoint:
    """One run's measured cone (SI).

    Attributes
    ----------
    case : str
        The run's name.
    h1, h2 : float
        Ceramic and backing thickness (m).
    v0 : float
        Impact speed (m/s).
    projectile_radius : float
        a_p (m).
    cone_radius : float
        Measured damaged radius on the ceramic's back face (m).
    spacing : float
        Particle spacing (m; NaN if not known).
    status : str
        The run's outcome (perforated, stopped, rebound ...).
    """

    case: str
    h1: float
    h2: float
    v0: float
    projectile_radius: float
    cone_radius: float
    spacing: float = math.nan
    status: str = ""

    def record(self) -> dict:
        """Edge units, for the cone-law file's ``sources``."""
        return {"case": self.case, "h1_mm": self.h1 / MM, "h2_mm": self.h2 / MM, "v0": self.v0,
                "diameter_mm": 2 * self.projectile_radius / MM,
                "spacing_mm": None if math.isnan(self.spacing) else self.spacing / MM,
                "status": self.status, "cone_radius_mm": self.cone_radius / MM}


def _finite(value) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return math.nan
    return value if math.isfinite(value) else math.nan


def _point(case, h1_mm, h2_mm, v0, diameter_mm, cone_mm, spacing_mm, status) -> ConePoint | None:
    values = [_finite(x) for x in (h1_mm, h2_mm, v0, diameter_mm, cone_mm)]
    if any(math.isnan(x) or x <= 0.0 for x in values):
        return None  # nothing measured (or no ceramic): not a point
    h1, h2, v, d, a = values
    return ConePoint(str(case), h1 * MM, h2 * MM, v, 0.5 * d * MM, a * MM,
                     _finite(spacing_mm) * MM, str(status or ""))


def points_from_summary(path: str | Path,
                        diameter_mm: float = PAPER_DIAMETER_MM) -> list[ConePoint]:
    """The measured cones of a sweep summary CSV (:func:`solver.sweep.read_summary`).

    Rows without a finite, positive ``cone_radius_mm`` are left out. ``diameter_mm`` is the
    projectile's diameter of rows without a ``diameter_mm`` column (a sweep runs the paper's).

    Raises
    ------
    ValueError
        A missing file, or one without the columns ``case``, ``h1_mm``, ``h2_mm``, ``v0``,
        ``cone_radius_mm``.
    """
    from solver.sweep import read_summary

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no summary file {path}")
    rows = read_summary(path)
    needed = {"case", "h1_mm", "h2_mm", "v0", "cone_radius_mm"}
    if rows and not needed <= set(rows[0]):
        raise ValueError(f"{path} lacks the columns {sorted(needed - set(rows[0]))}")
    points = [_point(r["case"], r["h1_mm"], r["h2_mm"], r["v0"], r.get("diameter_mm",
                     diameter_mm), r["cone_radius_mm"], r.get("spacing_mm"), r.get("status"))
              for r in rows]
    return [p for p in points if p is not None]


def points_from_runs(folder: str | Path) -> list[ConePoint]:
    """The measured cones of the finished run files (``*.h5``) in ``folder``, by name.

    A run's geometry comes from its stored case, the cone radius from its stored summary;
    unfinished or unreadable files, and runs without a ceramic first layer, are left out.
    """
    from solver.config import case_from_tables
    from solver.sweep import finished_run_summary

    points = []
    for path in sorted(Path(folder).glob("*.h5")):
        summary = finished_run_summary(path)
        if summary is None:
            continue
        from solver.io import open_run

        try:
            case = case_from_tables(open_run(path).metadata()["case"], source=str(path))
        except (KeyError, ValueError, OSError):
            continue
        stack = case.target.stack
        if len(stack) < 2:
            continue
        point = _point(path.stem, stack[0].thickness / MM, sum(s.thickness for s in stack[1:])
                       / MM, case.projectile.v0, case.projectile.diameter / MM,
                       summary.get("cone_radius_mm"), case.resolution.spacing / MM,
                       summary.get("status"))
        if point is not None:
            points.append(point)
    return points


def cone_radii(law: ConeLaw, v0, h1, projectile_radius) -> np.ndarray:
    """Eq. (4) with the law's half-angle: ``a = a_p + 2 h1 tan(theta(V0))`` (m)."""
    return np.asarray(projectile_radius) + 2.0 * np.asarray(h1) * np.tan(law.half_angle(v0))


@dataclass(frozen=True)
class ConeFit:
    """A fitted law and how well it fits (SI).

    Attributes
    ----------
    law : ConeLaw
    residuals : ndarray
        Fitted minus measured cone radius per point (m).
    """

    law: ConeLaw
    residuals: np.ndarray

    @property
    def rms(self) -> float:
        """Root-mean-square residual (m)."""
        return float(np.sqrt(np.mean(self.residuals**2)))


def fit_cone_law(v0, cone_radius, h1, projectile_radius, v_ref: float = EQ5_V_REF,
                 sources: tuple[str, ...] = ()) -> ConeFit:
    """Least-squares ``theta_ref``, ``slope`` of the law through measured cone radii.

    Parameters
    ----------
    v0 : array_like
        Impact speeds (m/s).
    cone_radius : array_like
        Measured cone radii (m).
    h1, projectile_radius : array_like or float
        Ceramic thickness and projectile radius of each point (m).
    v_ref : float
        The law's reference speed (m/s), held.
    sources : tuple of str
        Names of the runs, kept in the law.

    Raises
    ------
    ValueError
        Fewer than two distinct speeds (a line needs two), or non-finite input.
    """
    from scipy.optimize import least_squares  # deferred: keeps the import light

    v = np.asarray(v0, dtype=float)
    a = np.asarray(cone_radius, dtype=float)
    h1 = np.broadcast_to(np.asarray(h1, dtype=float), v.shape)
    a_p = np.broadcast_to(np.asarray(projectile_radius, dtype=float), v.shape)
    if not all(np.all(np.isfinite(x)) for x in (v, a, h1, a_p)) or a.shape != v.shape:
        raise ValueError("v0, cone radius, h1 and projectile radius must be finite, one per run")
    if np.unique(v).size < 2:
        raise ValueError(f"fitting a line in V0 needs runs at two speeds at least; got "
                         f"{np.unique(v).tolist()} m/s")
    # start: a straight line through the half-angles eq. (4) gives each point
    theta_pts = np.arctan(np.clip((a - a_p) / (2.0 * h1), 1e-3, None))
    slope0, intercept0 = np.polyfit(v - v_ref, theta_pts, 1)

    def residual(x):
        law = ConeLaw(x[0], x[1] * 1e-3, v_ref)
        theta = np.clip(law.raw_angle(v), 0.0, 0.5 * math.pi - 1e-6)
        return (a_p + 2.0 * h1 * np.tan(theta) - a) / np.max(np.abs(a))

    res = least_squares(residual, [intercept0, slope0 * 1e3], method="lm", xtol=1e-14,
                        ftol=1e-14, gtol=1e-14)
    law = ConeLaw(float(res.x[0]), float(res.x[1]) * 1e-3, float(v_ref), tuple(sources))
    fitted = cone_radii(law, v, h1, a_p)
    return ConeFit(law=law, residuals=fitted - a)


def fit_points(points: list[ConePoint], v_ref: float = EQ5_V_REF) -> ConeFit:
    """:func:`fit_cone_law` over measured cones."""
    if not points:
        raise ValueError("no run with a measured cone radius to fit")
    return fit_cone_law([p.v0 for p in points], [p.cone_radius for p in points],
                        [p.h1 for p in points], [p.projectile_radius for p in points], v_ref,
                        tuple(p.case for p in points))


def file_record(fit: ConeFit, points: list[ConePoint], source: str, command: str) -> dict:
    """The cone-law file's content: the law, the fit's quality and every source run."""
    v = [p.v0 for p in points]
    sources = [{**p.record(), "fitted_cone_radius_mm": (p.cone_radius + r) / MM}
               for p, r in zip(points, fit.residuals, strict=True)]
    return {**fit.law.to_file_dict(),
            "cone_radius": "a = a_p + 2 h1 tan(theta), Florence's eq. (4)",
            "from": source, "command": command,
            "n_points": len(points), "v0_range_m_s": [min(v), max(v)],
            "rms_residual_mm": fit.rms / MM, "sources": sources}
