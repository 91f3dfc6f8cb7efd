"""SPH results beside the analytical models.

The committed sweep, its resolution uncertainty, the cone radius nearest to a chosen speed (the
momentum bound on V_r drawn beside them: :func:`solver.results.momentum_bound_curves`).

No Panel here. A *point* is a dict at edge units: ``name``, ``source`` ("sweep" or "run"),
``h1_mm``, ``h2_mm``, ``v0`` (m/s), ``spacing_mm`` (mm, or None), ``status`` and any of ``v_r``
(m/s), ``e_abs_j`` (J), ``cone_radius_mm`` (mm); a value that was not measured is left out.

The resolution uncertainty comes only from a data file (:data:`UNCERTAINTY_CSV`, written by the
resolution study): columns ``quantity`` (a key of :data:`QUANTITIES`), ``spacing_mm`` and
``half_width`` (the error bar's half-width in the quantity's unit), ``source`` optional. Without
the file there are no error bars, and :func:`read_uncertainty` says why.

Examples
--------
>>> points = read_sweep()
>>> sorted({(p["h1_mm"], p["h2_mm"]) for p in points})
[(3.0, 7.0), (6.0, 4.0)]
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from explorer.data import finite_number

#: the committed sweep and the resolution study's uncertainty table (``docs/data/``)
DATA_DIR = Path(__file__).resolve().parents[1] / "docs" / "data"
SWEEP_CSV = DATA_DIR / "sweep_summary.csv"
UNCERTAINTY_CSV = DATA_DIR / "resolution_uncertainty.csv"

#: quantities drawn beside the models -> their unit at the edge
QUANTITIES = {"v_r": "m/s", "e_abs_j": "J", "cone_radius_mm": "mm"}

#: statuses whose V_r (and so absorbed energy) is a result (``solver.results``)
SETTLED_STATUSES = ("perforated", "stopped", "rebound")

#: spacings within this many mm count as the same resolution
SPACING_TOLERANCE_MM = 1e-6


def sweep_point(row: dict) -> dict:
    """One row of a sweep summary CSV (:func:`solver.sweep.read_summary`) as a point."""
    point = {"name": row.get("case", ""), "source": "sweep", "h1_mm": finite_number(row["h1_mm"]),
             "h2_mm": finite_number(row["h2_mm"]), "v0": finite_number(row["v0"]),
             "spacing_mm": finite_number(row.get("spacing_mm")), "status": row.get("status", "")}
    settled = point["status"] in SETTLED_STATUSES
    for key in QUANTITIES:
        value = finite_number(row.get(key))
        if value is not None and (settled or key == "cone_radius_mm"):
            point[key] = value
    return point


def read_sweep(path: str | Path = SWEEP_CSV) -> list[dict]:
    """The points of a sweep summary CSV; [] when there is no such file."""
    from solver.sweep import read_summary

    return [sweep_point(row) for row in read_summary(path)]


def at_geometry(points, h1_mm: float, h2_mm: float, tol_mm: float) -> list[dict]:
    """The points whose h1 and h2 are both within ``tol_mm`` of the given ones (mm)."""
    return [p for p in points
            if p.get("h1_mm") is not None and p.get("h2_mm") is not None
            and abs(p["h1_mm"] - h1_mm) <= tol_mm and abs(p["h2_mm"] - h2_mm) <= tol_mm]


def geometries(points) -> list[tuple[float, float]]:
    """The distinct (h1, h2) of the points (mm), sorted."""
    return sorted({(p["h1_mm"], p["h2_mm"]) for p in points
                   if p.get("h1_mm") is not None and p.get("h2_mm") is not None})


def read_uncertainty(path: str | Path = UNCERTAINTY_CSV) -> tuple[dict, str]:
    """The resolution uncertainty table and a note for the plots.

    Returns
    -------
    table : dict
        ``(quantity, spacing_mm) -> half_width`` (the quantity's unit); empty when the file is
        absent or unreadable.
    note : str
        '' when the table was read, else why there are no error bars.
    """
    path = Path(path)
    if not path.is_file():
        return {}, f"no error bars: the resolution uncertainty is not measured yet ({path.name})"
    try:
        with open(path, newline="") as fh:
            table = {_uncertainty_key(row): _half_width(row) for row in csv.DictReader(fh)}
    except (KeyError, ValueError) as exc:
        return {}, f"no error bars: {path.name} unreadable ({exc})"
    return table, ""


def _uncertainty_key(row: dict) -> tuple[str, float]:
    quantity = row["quantity"].strip()
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity {quantity!r} is none of {', '.join(QUANTITIES)}")
    return quantity, float(row["spacing_mm"])


def _half_width(row: dict) -> float:
    value = float(row["half_width"])
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"half_width must be finite and >= 0, got {row['half_width']!r}")
    return value


def half_width(table: dict, quantity: str, spacing_mm: float | None) -> float | None:
    """The error bar's half-width of a quantity at a spacing, None when not measured."""
    if spacing_mm is None:
        return None
    for (q, spacing), value in table.items():
        if q == quantity and abs(spacing - spacing_mm) <= SPACING_TOLERANCE_MM:
            return value
    return None


def nearest_cone(points, v0: float, tol: float) -> dict | None:
    """The point with a cone radius whose V0 is nearest to ``v0``, within ``tol`` (m/s)."""
    with_cone = [p for p in points
                 if p.get("cone_radius_mm") is not None and p.get("v0") is not None
                 and abs(p["v0"] - v0) <= tol]
    return min(with_cone, key=lambda p: abs(p["v0"] - v0), default=None)


def _rows(points, key: str, uncertainty: dict) -> dict:
    """Columns of the points that have ``key``: v0, y, name, status, error bar ends."""
    rows = [p for p in points if p.get(key) is not None and p.get("v0") is not None]
    y = np.array([p[key] for p in rows], dtype=float)
    widths = np.array([half_width(uncertainty, key, p.get("spacing_mm")) for p in rows],
                      dtype=float)  # None -> NaN: no bar
    return {"v0": [p["v0"] for p in rows], "y": y.tolist(),
            "name": [str(p.get("name", "")) for p in rows],
            "status": [str(p.get("status", "") or "") for p in rows],
            "lower": (y - widths).tolist(), "upper": (y + widths).tolist()}


def overlay(sweep, runs, uncertainty: tuple[dict, str], h1_mm: float, h2_mm: float,
            tol_mm: float) -> dict:
    """What each velocity plot shows of SPH at a geometry.

    Parameters
    ----------
    sweep, runs : list of dict
        Points of the committed sweep and of the runs folder.
    uncertainty : (dict, str)
        :func:`read_uncertainty`'s table and note.
    h1_mm, h2_mm, tol_mm : float
        The geometry and how close a point's must be (mm).

    Returns
    -------
    dict
        quantity (a key of :data:`QUANTITIES`) -> ``{"sweep": columns, "runs": columns,
        "note": str}``, the columns those of the points having that quantity (error bar ends
        NaN where not measured), the note saying what is missing ('' when nothing is).
    """
    table, uncertainty_note = uncertainty
    sweep_here = at_geometry(sweep, h1_mm, h2_mm, tol_mm)
    runs_here = at_geometry(runs, h1_mm, h2_mm, tol_mm)
    out = {}
    for key in QUANTITIES:
        shown = {"sweep": _rows(sweep_here, key, table), "runs": _rows(runs_here, key, table)}
        notes = [] if shown["sweep"]["v0"] else [_no_sweep_note(sweep, h1_mm, h2_mm)]
        if shown["sweep"]["v0"] or shown["runs"]["v0"]:
            notes.append(uncertainty_note)
        out[key] = {**shown, "note": "; ".join(n for n in notes if n)}
    return out


def _no_sweep_note(sweep, h1_mm: float, h2_mm: float) -> str:
    have = ", ".join(f"{a:g}/{b:g}" for a, b in geometries(sweep)) or "none"
    return f"no SPH sweep point at h1/h2 = {h1_mm:.2f}/{h2_mm:.2f} mm (the sweep has {have} mm)"


def limits_on_sweep(limits, h1_mm, h2_mm, diameter_mm: float, tol_mm: float) -> list[dict]:
    """The SPH ballistic limits that lie on a design sweep's line, for the same projectile.

    Parameters
    ----------
    limits : list of dict
        :func:`explorer.data.ballistic_limits`.
    h1_mm, h2_mm : array_like
        The sweep's ceramic and backing thicknesses (mm), h1 increasing.
    diameter_mm, tol_mm : float
        The projectile diameter (mm); how far off the line (in h2) and off the diameter a limit
        may be (mm). A limit that does not record its projectile's diameter is kept.

    Returns
    -------
    list of dict
        Those limits, each with ``h1`` (its h1, the plot's x) added.
    """
    h1_mm, h2_mm = np.asarray(h1_mm, dtype=float), np.asarray(h2_mm, dtype=float)
    out = []
    for limit in limits:
        h1, h2, d = limit["h1_mm"], limit["h2_mm"], limit.get("diameter_mm")
        if not (h1_mm[0] <= h1 <= h1_mm[-1]) or (d is not None and abs(d - diameter_mm) > tol_mm):
            continue
        if abs(float(np.interp(h1, h1_mm, h2_mm)) - h2) <= tol_mm:
            out.append({**limit, "h1": h1})
    return out
