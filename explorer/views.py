"""Panel components of the analytical view (one job each), usable in apps and notebooks.

Examples
--------
In a notebook::

    import panel as pn
    from explorer import AnalyticalView
    pn.extension(inline=True)
    AnalyticalView()          # the paper's 3/7 mm case
"""

from __future__ import annotations

import html
import io

import panel as pn
import param

from explorer import materials_choice as mc
from explorer import plots
from explorer import sph_points as sp
from explorer.state import (
    PAPER_CASE_TOLERANCE_MM,
    READOUT_FIELDS,
    VARIANTS,
    AnalyticalResult,
    AnalyticalState,
)

#: an SPH cone radius is drawn on the section when its V0 is this close to the chosen one (m/s)
CONE_V0_TOLERANCE = 25.0

_CONSTRAINT_LABELS = {
    "keep total thickness": "thickness",
    "keep areal density": "areal_density",
    "free": "free",
}


def readout_html(result: AnalyticalResult, inputs: dict) -> str:
    """The read-out table as HTML: one row per quantity, one column per model.

    Every value cell carries ``data-model``, ``data-key`` and ``data-value`` (the full float),
    so a browser test can compare the shown value with the analytical library exactly.
    """
    head = "".join(f"<th>{html.escape(plots.label(m))}</th>" for m in result.models)
    rows = []
    for key, (label, unit, fmt) in READOUT_FIELDS.items():
        cells = []
        for model in result.models:
            value = result.readouts[model][key]
            cells.append(
                f'<td class="readout" id="readout-{model}-{key}" data-model="{model}" '
                f'data-key="{key}" data-value="{value!r}" style="text-align:right">'
                f"{fmt.format(value)}</td>"
            )
        rows.append(f"<tr><td>{html.escape(label)} ({unit})</td>{''.join(cells)}</tr>")
    summary = (
        f'<div class="readout-inputs" data-h1-mm="{inputs["h1_mm"]!r}" '
        f'data-h2-mm="{inputs["h2_mm"]!r}" data-v0="{inputs["v0"]!r}">'
        f"h1 = {inputs['h1_mm']:.2f} mm, h2 = {inputs['h2_mm']:.2f} mm, "
        f"V0 = {inputs['v0']:.0f} m/s, areal density {inputs['areal_density']:.2f} kg/m²</div>"
    )
    return (
        f'{summary}<table class="readouts" style="border-collapse:collapse;font-size:10.5pt">'
        f"<tr><th></th>{head}</tr>{''.join(rows)}</table>"
    )


class AnalyticalView(pn.viewable.Viewer):
    """Inputs, live read-outs and plots of the Florence and modified models.

    Parameters
    ----------
    state : AnalyticalState, optional
        The headless state to drive; default: the paper's 3/7 mm case at 675 m/s.
    sweep_csv, uncertainty_csv : str or Path
        The SPH sweep drawn beside the models and the resolution uncertainty of its error bars
        (:mod:`explorer.sph_points`; default: the committed ``docs/data/`` files).

    Notes
    -----
    Sliders update on release (``value_throttled``), so one drag costs one update. Every update
    is one :meth:`AnalyticalState.update` plus in-place changes of the Bokeh sources inside one
    document hold.
    """

    last_error = param.String(default="", doc="Message of the last rejected input ('' if none).")

    def __init__(self, state: AnalyticalState | None = None, sweep_csv=sp.SWEEP_CSV,
                 uncertainty_csv=sp.UNCERTAINTY_CSV, **params):
        super().__init__(**params)
        self.state = state or AnalyticalState()
        s = self.state
        self._sweep_points = sp.read_sweep(sweep_csv)
        self._uncertainty = sp.read_uncertainty(uncertainty_csv)
        self._sph_points: list[dict] = []
        self._sph_limits: list[dict] = []
        self._syncing = False
        self.h1 = pn.widgets.FloatSlider(label="ceramic thickness h1 (mm)", start=0.5,
                                         end=max(s.total_mm - 0.5, s.h1_mm), step=0.1,
                                         value=s.h1_mm, width=300)
        self.h2 = pn.widgets.FloatSlider(label="backing thickness h2 (mm)", start=0.5, end=20.0,
                                         step=0.1, value=s.h2_mm, width=300)
        label = {v: k for k, v in _CONSTRAINT_LABELS.items()}[s.constraint]
        self.constraint = pn.widgets.RadioButtonGroup(label="when h1 moves",
                                                      options=list(_CONSTRAINT_LABELS),
                                                      value=label, width=300)
        self.total = pn.widgets.FloatInput(label="kept total thickness (mm)", value=s.total_mm,
                                           start=1.0, end=60.0, step=0.5, width=145)
        self.v0 = pn.widgets.FloatSlider(label="impact velocity V0 (m/s)", start=100.0, end=1100.0,
                                         step=5.0, value=s.v0, width=300)
        self.diameter = pn.widgets.FloatInput(label="projectile diameter (mm)",
                                              value=round(s.diameter_mm, 4), start=2.0, end=40.0,
                                              step=0.1, width=145)
        self.mass = pn.widgets.FloatInput(label="projectile mass (g)", value=round(s.mass_g, 4),
                                          start=0.5, end=500.0, step=0.1, width=145)
        self.ceramic = pn.widgets.Select(label="ceramic", options=mc.ceramic_names(),
                                         value=s.ceramic, width=145)
        self.backing = pn.widgets.Select(label="backing", options=mc.backing_names(),
                                         value=s.backing, width=145)
        self.variants = pn.widgets.CheckBoxGroup(
            label="model variants", options={plots.LABELS[v]: v for v in VARIANTS},
            value=list(s.variants), inline=True, width=300)
        self.momentum = pn.widgets.Checkbox(label="momentum form of Recht-Ipson",
                                            value=s.momentum, width=300)
        self.readouts = pn.pane.HTML("", sizing_mode="stretch_width", min_height=170)
        self.alert = pn.pane.Alert("", alert_type="danger", visible=False, width=300)
        self.download = pn.widgets.FileDownload(callback=self._csv_file, filename="analytic.csv",
                                                label="Download table (CSV)", width=300,
                                                color="primary")
        self.figures = plots.build_figures()
        self._figure_panes = {name: pn.pane.Bokeh(fig) for name, (fig, _) in self.figures.items()}

        self.h1.param.watch(lambda e: self._set(h1_mm=e.new, _from_widget=True),
                            "value_throttled")
        self.h2.param.watch(lambda e: self._set(h2_mm=e.new, _from_widget=True),
                            "value_throttled")
        self.v0.param.watch(lambda e: self._set(v0=e.new, _from_widget=True), "value_throttled")
        self.total.param.watch(lambda e: self._set(total_mm=e.new), "value")
        self.diameter.param.watch(lambda e: self._set(diameter_mm=e.new), "value")
        self.mass.param.watch(lambda e: self._set(mass_g=e.new), "value")
        self.ceramic.param.watch(lambda e: self._set(ceramic=e.new), "value")
        self.backing.param.watch(lambda e: self._set(backing=e.new), "value")
        self.variants.param.watch(lambda e: self._set(variants=tuple(e.new)), "value")
        self.momentum.param.watch(lambda e: self._set(momentum=e.new), "value")
        self.constraint.param.watch(
            lambda e: self._set(constraint=_CONSTRAINT_LABELS[e.new]), "value")
        self._show(self.state.result)

    # --------------------------------------------------------------------------- updating
    def set_inputs(self, **changes) -> bool:
        """Change inputs as the widgets would (names of :meth:`AnalyticalState.inputs`).

        Returns
        -------
        bool
            True when the inputs were accepted; otherwise :attr:`last_error` says why and the
            widgets return to the last valid inputs.
        """
        return self._set(**changes)

    def _set(self, _from_widget: bool = False, **changes) -> bool:
        if self._syncing:
            return False
        if any(v is None for v in changes.values()):
            self._sync_widgets()
            return False
        try:
            result = self.state.update(**changes)
        except ValueError as exc:
            self.last_error = str(exc)
            self.alert.object = html.escape(str(exc))
            self.alert.visible = True
            self._sync_widgets()
            return False
        self.last_error = ""
        self.alert.visible = False
        self._show(result, skip=set(changes) if _from_widget else set())
        return True

    def _show(self, result: AnalyticalResult, skip: set = frozenset()) -> None:
        s = self.state
        with pn.io.hold():
            self._sync_widgets(skip)
            self.readouts.object = readout_html(result, s.inputs())
            plots.update_sources(self.figures, result, s.v0, s.h1_mm)
            self._draw_sph_points()
            self._draw_sph_limits()

    def _sync_widgets(self, skip: set = frozenset()) -> None:
        """Show the state in the widgets, except the inputs named in ``skip``.

        The widget that sent a change keeps its own value: writing it back could overwrite a
        newer position the browser has already sent (fast key presses on a slider).
        """
        s = self.state
        self._syncing = True
        try:
            end = s.total_mm - 0.5 if s.constraint == "thickness" else 30.0
            self.h1.end = max(end, s.h1_mm, self.h1.start + 0.1)
            if "h1_mm" not in skip:
                self.h1.value = s.h1_mm
            self.h2.end = max(30.0, s.h2_mm)
            if "h2_mm" not in skip:
                self.h2.value = s.h2_mm
            self.h2.disabled = s.constraint != "free"
            self.total.value = round(s.total_mm, 6)
            self.total.disabled = s.constraint != "thickness"
            if "v0" not in skip:
                self.v0.value = s.v0
            self.diameter.value = round(s.diameter_mm, 6)
            self.mass.value = round(s.mass_g, 6)
            self.ceramic.value = s.ceramic
            self.backing.value = s.backing
            self.variants.value = list(s.variants)
            self.momentum.value = s.momentum
        finally:
            self._syncing = False

    def _csv_file(self):
        return io.BytesIO(self.state.csv().encode())

    # ----------------------------------------------------------------------------- layout
    def inputs_panel(self) -> pn.Column:
        """The input widgets, the error line and the CSV download."""
        return pn.Column(
            "### Target",
            self.h1, self.h2,
            pn.pane.Markdown("When h1 moves, keep:", margin=(0, 10)),
            self.constraint,
            pn.Row(self.total, self.ceramic),
            pn.Row(self.backing),
            "### Projectile",
            self.v0,
            pn.Row(self.diameter, self.mass),
            "### Models",
            self.variants,
            self.momentum,
            self.alert,
            self.download,
            width=330,
        )

    def plots_panel(self) -> pn.GridBox:
        """The five figures in a grid."""
        p = self._figure_panes
        return pn.GridBox(p["v_r"], p["e_abs"], p["cone_radius"], p["sweep"], p["section"],
                          ncols=2)

    def __panel__(self):
        return pn.Row(
            self.inputs_panel(),
            pn.Column(pn.pane.Markdown("### Read-outs at the chosen V0"), self.readouts,
                      self.plots_panel()),
        )

    def show_sph_points(self, points: list[dict]) -> None:
        """Place the runs folder's SPH results on the plots (those of the shown geometry only).

        Parameters
        ----------
        points : list of dict
            Points of :mod:`explorer.sph_points` (``name``, ``v0`` in m/s, ``h1_mm``,
            ``h2_mm``, ``spacing_mm`` and any of ``v_r`` in m/s, ``cone_radius_mm``,
            ``e_abs_j``). A run is drawn while the view's h1 and h2 are within
            :data:`explorer.state.PAPER_CASE_TOLERANCE_MM` of its own; a run lacking a value
            is left off that plot.
        """
        points = [{"source": "run", **p} for p in points]
        if points == self._sph_points:
            return  # unchanged (the run browser re-scans every few seconds)
        self._sph_points = points
        with pn.io.hold():
            self._draw_sph_points()

    def show_ballistic_limits(self, limits: list[dict]) -> None:
        """Mark ballistic limits found by SPH on the V_bl vs h1 plot (those on its line).

        Parameters
        ----------
        limits : list of dict
            :func:`explorer.data.ballistic_limits` (``name``, ``v_bl``, ``v_below``,
            ``v_above`` in m/s, ``h1_mm``, ``h2_mm``, ``diameter_mm``).
        """
        limits = list(limits)
        if limits == self._sph_limits:
            return
        self._sph_limits = limits
        with pn.io.hold():
            self._draw_sph_limits()

    def _draw_sph_limits(self) -> None:
        s, r = self.state, self.state.result
        shown = sp.limits_on_sweep(self._sph_limits, r.sweep_h1_mm, r.sweep_h2_mm,
                                   s.diameter_mm, PAPER_CASE_TOLERANCE_MM)
        kept = "total thickness" if r.sweep_constraint == "thickness" else "areal density"
        note = (f"SPH ballistic limits: {', '.join(p['name'] for p in shown)} (bar: the final "
                "bisection bracket)" if shown else
                f"no SPH ballistic limit at this {kept} and projectile diameter"
                + (f" ({len(self._sph_limits)} elsewhere)" if self._sph_limits else ""))
        plots.update_sph_v_bl(self.figures, shown, note)

    def _draw_sph_points(self) -> None:
        s = self.state
        tol = PAPER_CASE_TOLERANCE_MM
        plots.update_sph(self.figures, sp.overlay(self._sweep_points, self._sph_points,
                                                  self._uncertainty, s.h1_mm, s.h2_mm, tol))
        here = sp.at_geometry(self._sweep_points + self._sph_points, s.h1_mm, s.h2_mm, tol)
        cone = sp.nearest_cone(here, s.v0, CONE_V0_TOLERANCE)
        plots.update_sph_cone(self.figures, cone, s.result, self._cone_note(cone))

    def _cone_note(self, cone: dict | None) -> str:
        if cone is None:
            return (f"no SPH cone radius within {CONE_V0_TOLERANCE:g} m/s of V0 = "
                    f"{self.state.v0:g} m/s at this h1/h2")
        return (f"SPH cone: {cone['name']} ({cone['source']}), V0 = {cone['v0']:g} m/s, "
                f"a = {cone['cone_radius_mm']:.2f} mm")
