"""Headless state of the analytical view: inputs, thickness constraints and computed results.

No Panel widgets here: :class:`AnalyticalState` holds the inputs at the dashboard's edge units
(mm, m/s, g), applies the "keep total thickness" / "keep areal density" rules, and turns the
inputs into the analytical library's objects (:mod:`solver.analytic`, SI inside). The views
only copy numbers from :class:`AnalyticalResult` into plots and read-outs, so the unit tests of
this module are the tests of what the dashboard shows.

Examples
--------
>>> state = AnalyticalState()
>>> result = state.update(h1_mm=4.0)      # total thickness kept at 10 mm: h2 becomes 6 mm
>>> round(state.h2_mm, 6)
6.0
>>> sorted(result.readouts)
['florence', 'modified']
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from explorer import materials_choice as mc

#: the paper's two models, shown side by side (keys of ``solver.analytic.MODELS``)
SHOWN_MODELS = ("florence", "modified")

#: model variants that can be switched on beside them (``sph-calibrated`` reads the committed
#: cone-law file, :data:`solver.cone_law.DEFAULT_FILE`)
VARIANTS = ("florence-eq3", "consistent", "sph-calibrated")

#: suffix of a curve key for the momentum form of Recht-Ipson (``"modified+momentum"``)
MOMENTUM_SUFFIX = "+momentum"

#: constraint names: which quantity stays fixed when h1 moves
CONSTRAINTS = ("thickness", "areal_density", "free")

#: read-out quantities, in display order: key -> (label, unit, format)
READOUT_FIELDS = {
    "theta_deg": ("cone half-angle theta", "deg", "{:.2f}"),
    "cone_radius_mm": ("cone radius a", "mm", "{:.3f}"),
    "v_bl": ("ballistic limit V_bl", "m/s", "{:.1f}"),
    "v_r": ("residual velocity V_r", "m/s", "{:.1f}"),
    "e_abs_j": ("absorbed energy", "J", "{:.1f}"),
}

#: allowed ranges at the edge (mm, m/s, g); the analytical library checks physics limits
RANGES = {
    "h1_mm": (0.5, 30.0),
    "h2_mm": (0.5, 30.0),
    "total_mm": (1.0, 60.0),
    "v0": (50.0, 2000.0),
    "diameter_mm": (2.0, 40.0),
    "mass_g": (0.5, 500.0),
}

#: thicknesses within this many mm of a paper case count as that case (tables 4-7 shown)
PAPER_CASE_TOLERANCE_MM = 0.05


@lru_cache(maxsize=8)
def _checked_variants(variants) -> tuple[str, ...]:
    unknown = set(variants) - set(VARIANTS)
    if unknown:
        raise ValueError(f"variants must be among {VARIANTS}, got {sorted(unknown)}")
    return tuple(v for v in VARIANTS if v in variants)


def _header_value(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple):
        return "|".join(value)
    return str(value)


def _paper_table(number: int) -> dict:
    from solver.paper import paper_table

    return paper_table(number)


@dataclass(frozen=True)
class AnalyticalResult:
    """Everything the analytical view shows for one set of inputs.

    Attributes
    ----------
    models : tuple of str
        The curve keys shown: the paper's two models, the variants switched on, and with the
        momentum form each of those as ``model + MOMENTUM_SUFFIX``.
    readouts : dict
        curve key -> {theta_deg, cone_radius_mm, v_bl, v_r, e_abs_j} at the chosen V0 (deg, mm,
        m/s, m/s, J).
    v0_grid : ndarray
        Impact velocities of the curves (m/s).
    curves : dict
        curve key -> {"v_r": m/s, "cone_radius_mm": mm, "e_abs_j": J, "theta_deg": deg} arrays
        on ``v0_grid``.
    v_r_bounds : dict
        The momentum bound on V_r (m/s) on ``v0_grid``: ``"backing_plug"``, ``"stack_plug"``
        (:func:`solver.results.momentum_bound_curves`).
    sweep_h1_mm, sweep_h2_mm : ndarray
        Ceramic and backing thickness of the design sweep (mm).
    sweep_v_bl : dict
        model -> ballistic limit along the sweep (m/s), for the paper's models and the variants
        shown.
    sweep_optimum : dict
        model -> (h1_mm, h2_mm, v_bl) of the highest ballistic limit.
    sweep_constraint : str
        "thickness" or "areal_density": what the sweep keeps fixed.
    paper : dict
        The paper's table points for this geometry (keys ``table_vr``, ``table_e`` -> the
        column dicts of :func:`solver.paper.paper_table`), empty when the geometry is not one of
        the paper's cases.
    geometry : dict
        Numbers for the cross-section sketch (mm): h1, h2, projectile radius and length.
    records : list of dict
        The table that downloads as CSV: both models on ``v0_grid``.
    """

    models: tuple
    readouts: dict
    v0_grid: np.ndarray
    curves: dict
    v_r_bounds: dict
    sweep_h1_mm: np.ndarray
    sweep_h2_mm: np.ndarray
    sweep_v_bl: dict
    sweep_optimum: dict
    sweep_constraint: str
    paper: dict
    geometry: dict
    records: list = field(repr=False)


class AnalyticalState:
    """Inputs of the analytical view and the rules that tie h1 and h2 together.

    Parameters
    ----------
    h1_mm, h2_mm : float
        Ceramic and backing thickness (mm). Default: the paper's 3/7 mm case.
    constraint : {"thickness", "areal_density", "free"}
        What stays fixed when h1 moves: the total thickness ``total_mm``, the areal density
        (kg/m^2, taken from the thicknesses when the constraint is switched on), or nothing.
    v0 : float
        Impact velocity (m/s).
    diameter_mm, mass_g : float or None
        Projectile diameter (mm) and mass (g); None takes the paper's projectile.
    ceramic, backing : str or None
        Material names from :func:`explorer.materials_choice.ceramic_names` /
        :func:`~explorer.materials_choice.backing_names`; None takes the paper's.
    variants : tuple of str
        Model variants shown beside the paper's two (from :data:`VARIANTS`).
    momentum : bool
        Also show the momentum form of Recht-Ipson of every shown model.
    v0_range : (float, float)
        Range of the velocity curves (m/s).
    n_curve : int
        Points per velocity curve.

    Notes
    -----
    h1 is the design variable. Under a constraint, h2 follows h1; setting h2 directly changes the
    kept quantity (the total thickness or the areal density) instead.
    """

    def __init__(
        self,
        h1_mm: float = 3.0,
        h2_mm: float = 7.0,
        constraint: str = "thickness",
        v0: float = 675.0,
        diameter_mm: float | None = None,
        mass_g: float | None = None,
        ceramic: str | None = None,
        backing: str | None = None,
        variants: tuple[str, ...] = (),
        momentum: bool = False,
        v0_range: tuple[float, float] = (100.0, 1100.0),
        n_curve: int = 201,
    ):
        from solver.analytic import paper_projectile

        p = paper_projectile()
        self.h1_mm = float(h1_mm)
        self.h2_mm = float(h2_mm)
        self.constraint = "free"
        self.total_mm = self.h1_mm + self.h2_mm
        self.areal_density = 0.0
        self.v0 = float(v0)
        self.diameter_mm = float(p.diameter * 1e3 if diameter_mm is None else diameter_mm)
        self.mass_g = float(p.mass * 1e3 if mass_g is None else mass_g)
        self.ceramic = ceramic or mc.default_ceramic()
        self.backing = backing or mc.default_backing()
        self.variants = _checked_variants(variants)
        self.momentum = bool(momentum)
        self.v0_range = (float(v0_range[0]), float(v0_range[1]))
        self.n_curve = int(n_curve)
        self._sweeps: dict = {}
        self._check_all()
        self.areal_density = self._areal_density(self.h1_mm, self.h2_mm)
        self.update(constraint=constraint)

    # ----------------------------------------------------------------- inputs and constraints
    def inputs(self) -> dict:
        """The current inputs at edge units (a copy)."""
        return {
            "h1_mm": self.h1_mm,
            "h2_mm": self.h2_mm,
            "constraint": self.constraint,
            "total_mm": self.total_mm,
            "areal_density": self.areal_density,
            "v0": self.v0,
            "diameter_mm": self.diameter_mm,
            "mass_g": self.mass_g,
            "ceramic": self.ceramic,
            "backing": self.backing,
            "variants": self.variants,
            "momentum": self.momentum,
        }

    def update(self, **changes) -> AnalyticalResult:
        """Apply input changes, enforce the constraint, and compute the results.

        Parameters
        ----------
        **changes
            Any of the inputs returned by :meth:`inputs` (``areal_density`` in kg/m^2).

        Returns
        -------
        AnalyticalResult
            The results for the new inputs.

        Raises
        ------
        ValueError
            For an unknown name, a value outside :data:`RANGES`, or a constraint that leaves no
            positive backing thickness. The state is unchanged then.
        """
        unknown = set(changes) - set(self.inputs())
        if unknown:
            raise ValueError(f"unknown input(s): {', '.join(sorted(unknown))}")
        before = self.inputs()
        try:
            self._apply(changes)
            self._check_all()
            result = self.compute()
        except Exception:
            self.__dict__.update(before)
            raise
        self._result = result
        return result

    @property
    def result(self) -> AnalyticalResult:
        """The results of the current inputs (computed by the last :meth:`update`)."""
        return self._result

    def _apply(self, changes: dict) -> None:
        for key in ("v0", "diameter_mm", "mass_g"):
            if key in changes:
                setattr(self, key, float(changes[key]))
        if "variants" in changes:
            self.variants = _checked_variants(changes["variants"])
        if "momentum" in changes:
            self.momentum = bool(changes["momentum"])
        if "ceramic" in changes or "backing" in changes:
            self.ceramic = changes.get("ceramic", self.ceramic)
            self.backing = changes.get("backing", self.backing)
            mc.ceramic_properties(self.ceramic)
            mc.backing_properties(self.backing)
            # new densities: the thicknesses stay, the kept areal density follows them
            self.areal_density = self._areal_density(self.h1_mm, self.h2_mm)
        if "constraint" in changes:
            constraint = changes["constraint"]
            if constraint not in CONSTRAINTS:
                raise ValueError(f"constraint must be one of {CONSTRAINTS}, got {constraint!r}")
            self.constraint = constraint
            self.total_mm = self.h1_mm + self.h2_mm
            self.areal_density = self._areal_density(self.h1_mm, self.h2_mm)
        if "total_mm" in changes:
            self.total_mm = float(changes["total_mm"])
            if self.constraint == "thickness" and "h1_mm" not in changes:
                self.h2_mm = self.total_mm - self.h1_mm
        if "areal_density" in changes:
            self.areal_density = float(changes["areal_density"])
            if self.constraint == "areal_density" and "h1_mm" not in changes:
                self.h2_mm = self._h2_for_areal_density(self.h1_mm)
        if "h2_mm" in changes:
            self.h2_mm = float(changes["h2_mm"])
            self.total_mm = self.h1_mm + self.h2_mm
            self.areal_density = self._areal_density(self.h1_mm, self.h2_mm)
        if "h1_mm" in changes:
            self.h1_mm = float(changes["h1_mm"])
            if self.constraint == "thickness":
                self.h2_mm = self.total_mm - self.h1_mm
            elif self.constraint == "areal_density":
                self.h2_mm = self._h2_for_areal_density(self.h1_mm)
            else:
                self.total_mm = self.h1_mm + self.h2_mm
                self.areal_density = self._areal_density(self.h1_mm, self.h2_mm)
        if self.h2_mm <= 0.0:
            kept = "total thickness" if self.constraint == "thickness" else "areal density"
            raise ValueError(
                f"h1_mm = {self.h1_mm:g} mm leaves no backing layer at the kept {kept}; "
                f"choose a smaller ceramic thickness"
            )

    def models(self) -> tuple[str, ...]:
        """The analytical models shown: the paper's two, then the variants switched on."""
        return SHOWN_MODELS + tuple(v for v in VARIANTS if v in self.variants)

    def curve_keys(self) -> tuple[str, ...]:
        """The curves shown: :meth:`models`, then their momentum forms when switched on."""
        models = self.models()
        return models + (tuple(m + MOMENTUM_SUFFIX for m in models) if self.momentum else ())

    def _areal_density(self, h1_mm: float, h2_mm: float) -> float:
        rho_c = mc.ceramic_properties(self.ceramic)["density"]
        rho_b = mc.backing_properties(self.backing)["density"]
        return rho_c * h1_mm * 1e-3 + rho_b * h2_mm * 1e-3

    def _h2_for_areal_density(self, h1_mm: float) -> float:
        rho_c = mc.ceramic_properties(self.ceramic)["density"]
        rho_b = mc.backing_properties(self.backing)["density"]
        return (self.areal_density - rho_c * h1_mm * 1e-3) / rho_b * 1e3

    def _check_all(self) -> None:
        for key, (low, high) in RANGES.items():
            value = getattr(self, key)
            if not np.isfinite(value) or not (low <= value <= high):
                raise ValueError(f"{key} must lie in [{low:g}, {high:g}], got {value!r}")
        low, high = self.v0_range
        if not (0 < low < high):
            raise ValueError(f"v0_range must be increasing and positive, got {self.v0_range}")

    # ------------------------------------------------------------------------ library objects
    def target(self):
        """The :class:`solver.analytic.Target` of the current inputs (SI)."""
        return mc.build_target(self.ceramic, self.backing, self.h1_mm * 1e-3, self.h2_mm * 1e-3)

    def projectile(self):
        """The :class:`solver.analytic.Projectile` of the current inputs (SI)."""
        from solver.analytic import Projectile

        return Projectile(diameter=self.diameter_mm * 1e-3, mass=self.mass_g * 1e-3)

    def v0_grid(self) -> np.ndarray:
        """Impact velocities of the curves (m/s)."""
        return np.linspace(self.v0_range[0], self.v0_range[1], self.n_curve)

    # ------------------------------------------------------------------------------- results
    def compute(self) -> AnalyticalResult:
        """Evaluate the shown models for the current inputs (the sweep cached; ~ms)."""
        from solver.results import momentum_bound_curves

        target, proj = self.target(), self.projectile()
        grid = self.v0_grid()
        readouts, curves, records = {}, {}, []
        for key in self.curve_keys():
            values = self._evaluate(key, target, proj, np.append(grid, self.v0))
            readouts[key] = {name: float(values[name][-1]) for name in READOUT_FIELDS}
            curves[key] = {name: np.array(values[name][:-1]) for name in READOUT_FIELDS}
            records.extend(
                {"model": key, "v0": float(v), **{k: float(values[k][i]) for k in READOUT_FIELDS}}
                for i, v in enumerate(grid)
            )
        sweep = self._sweep(target, proj)
        models = self.models()
        optimum = {m: (float(sweep.optimum[m][0]) * 1e3, float(sweep.optimum[m][1]) * 1e3,
                       float(sweep.optimum[m][2])) for m in models}
        return AnalyticalResult(
            models=self.curve_keys(),
            readouts=readouts,
            v0_grid=grid,
            curves=curves,
            v_r_bounds=momentum_bound_curves(target, proj, grid),
            sweep_h1_mm=np.asarray(sweep.h1, dtype=float) * 1e3,
            sweep_h2_mm=np.asarray(sweep.h2, dtype=float) * 1e3,
            sweep_v_bl={m: np.asarray(sweep.v_bl[m], dtype=float) for m in models},
            sweep_optimum=optimum,
            sweep_constraint=self._sweep_constraint(),
            paper=self._paper_points(),
            geometry=self._geometry(proj),
            records=records,
        )

    @staticmethod
    def _evaluate(key: str, target, proj, v0) -> dict:
        """One curve key's read-out quantities at speeds ``v0`` (edge units)."""
        from solver.analytic import evaluate

        model = key.removesuffix(MOMENTUM_SUFFIX)
        r = evaluate(model, target, proj, v0, momentum=key.endswith(MOMENTUM_SUFFIX))
        return {
            "theta_deg": np.degrees(np.asarray(r.theta, dtype=float)),
            "cone_radius_mm": np.asarray(r.cone_radius, dtype=float) * 1e3,
            "v_bl": np.broadcast_to(np.asarray(r.v_bl, dtype=float), np.shape(v0)),
            "v_r": np.asarray(r.v_r, dtype=float),
            "e_abs_j": np.asarray(r.e_abs, dtype=float),
        }

    def _sweep_constraint(self) -> str:
        return "areal_density" if self.constraint == "areal_density" else "thickness"

    def _sweep(self, target, proj):
        """The design sweep of the shown models, cached by what it depends on.

        It depends on the kept quantity, not on where h1 sits along it, so a thickness-slider
        move under a constraint costs only the velocity curves.
        """
        from solver.analytic import design_sweep

        constraint = self._sweep_constraint()
        kept = target.areal_density if constraint == "areal_density" else target.total_thickness
        key = (constraint, round(kept, 9), self.v0, self.ceramic, self.backing,
               self.diameter_mm, self.mass_g, self.models())
        sweep = self._sweeps.get(key)
        if sweep is None:
            sweep = design_sweep(target, proj, constraint=constraint, v0=self.v0,
                                 models=self.models())
            if len(self._sweeps) >= 64:
                self._sweeps.pop(next(iter(self._sweeps)))
            self._sweeps[key] = sweep
        return sweep

    def _paper_points(self) -> dict:
        from solver.paper import TABLE_CASES

        tables = {}
        for number, (h1, h2) in TABLE_CASES.items():
            if (abs(h1 - self.h1_mm) <= PAPER_CASE_TOLERANCE_MM
                    and abs(h2 - self.h2_mm) <= PAPER_CASE_TOLERANCE_MM):
                table = _paper_table(number)
                key = "table_vr" if "v_r_sph" in table else "table_e"
                tables[key] = {"number": number, **table}
        return tables

    def _geometry(self, proj) -> dict:
        radius = self.diameter_mm / 2
        density = mc.projectile_density()
        length_mm = self.mass_g * 1e-3 / (density * np.pi * (radius * 1e-3) ** 2) * 1e3
        return {"h1_mm": self.h1_mm, "h2_mm": self.h2_mm, "radius_mm": radius,
                "length_mm": float(length_mm)}

    # ------------------------------------------------------------------------------- export
    def csv(self) -> str:
        """The current table (every shown curve over the V0 grid) as CSV text with a header."""
        lines = [
            "# armour-sph explorer: analytical models (Florence; modified cone radius)",
            "# inputs: " + ", ".join(f"{k}={_header_value(v)}" for k, v in self.inputs().items()),
            "# units: v0, v_bl, v_r in m/s; theta in deg; cone radius in mm; energy in J",
        ]
        out = io.StringIO()
        out.write("\n".join(lines) + "\n")
        header = ["model", "v0", *READOUT_FIELDS]
        out.write(",".join(header) + "\n")
        for rec in self.result.records:
            out.write(",".join(
                rec["model"] if k == "model" else repr(float(rec[k])) for k in header
            ) + "\n")
        return out.getvalue()
