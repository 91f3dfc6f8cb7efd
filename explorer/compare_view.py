"""Two runs side by side at the same simulated time, cameras linked, velocities on one plot.

Typical use: the same impact on a 3 mm and a 6 mm ceramic, or one case at two spacings. Each
side shows the snapshot nearest to the chosen time; both use one colour range (the union of
their ranges for a field without a fixed one), one axes extent and one camera: in the browser
the two vtk.js cameras are linked (moving one moves the other), in static images the second
scene copies the first's camera.
"""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, Span
from bokeh.plotting import figure

from explorer.data import RunCatalogue, available_fields
from explorer.render import RunRenderer
from explorer.scene_panes import ScenePane
from explorer.scenes import VIEWS, field_style

_RENDER_MODES = ("interactive (vtk.js)", "static image")
#: line colours of run A and run B
RUN_COLOURS = ("#1f77b4", "#d62728")


def union_bounds(a, b) -> tuple:
    """The bounds (xmin, xmax, ...) holding both ``a`` and ``b``."""
    return tuple(min(a[i], b[i]) if i % 2 == 0 else max(a[i], b[i]) for i in range(6))


class CompareView(pn.viewable.Viewer):
    """Two runs of one directory at the same simulated time.

    Parameters
    ----------
    runs_dir : str or Path
        The runs directory.
    render_mode : str
        "interactive (vtk.js)" or "static image".
    cache : explorer.data.SnapshotCache, optional
        Decoded snapshots (default: the process-wide cache).
    """

    time_us = param.Number(default=0.0, doc="The chosen simulated time (us).")

    def __init__(self, runs_dir: str | Path = "runs", render_mode: str = _RENDER_MODES[0],
                 cache=None, **params):
        super().__init__(**params)
        self.catalogue = RunCatalogue(runs_dir)
        self.cache = cache
        self.renderers: list[RunRenderer | None] = [None, None]
        self._loading = False
        self._time_chosen = False
        self.run_a = pn.widgets.Select(label="run A", options=[], width=220)
        self.run_b = pn.widgets.Select(label="run B", options=[], width=220)
        self.time = pn.widgets.FloatSlider(label="time (us)", start=0.0, end=1.0, value=0.0,
                                           step=0.1, width=440)
        self.field = pn.widgets.Select(label="colour by", options=[], width=220)
        self.view = pn.widgets.Select(label="view", options={v: k for k, v in VIEWS.items()},
                                      value="section", width=220)
        self.mode = pn.widgets.RadioButtonGroup(options=list(_RENDER_MODES), value=render_mode,
                                                width=440)
        interactive = render_mode == _RENDER_MODES[0]
        self.panes = [ScenePane(520, 420, interactive), ScenePane(520, 420, interactive)]
        self.camera_link = self.panes[0].vtk.jslink(self.panes[1].vtk, camera="camera",
                                                    bidirectional=True)
        self.labels = [pn.pane.HTML("", width=520), pn.pane.HTML("", width=520)]
        self.message = pn.pane.HTML("", width=900)
        self.velocity_fig = figure(title="Projectile velocity", x_axis_label="time (us)",
                                   y_axis_label="velocity (m/s)", width=720, height=300,
                                   tools="pan,wheel_zoom,box_zoom,reset,save")
        self.velocity_sources = [ColumnDataSource({"t_us": [], "v": []}) for _ in range(2)]
        self._velocity_lines = [
            self.velocity_fig.line("t_us", "v", source=src, line_width=2, color=colour,
                                   legend_label=f"run {side}")
            for src, colour, side in zip(self.velocity_sources, RUN_COLOURS, "AB", strict=True)]
        self.velocity_fig.legend.location = "top_right"
        self.time_marker = Span(location=0.0, dimension="height", line_dash="dashed",
                                line_color="#555555")
        self.velocity_fig.add_layout(self.time_marker)

        self.run_a.param.watch(lambda e: self.load(0, e.new), "value")
        self.run_b.param.watch(lambda e: self.load(1, e.new), "value")
        self.time.param.watch(self._on_time, "value_throttled")
        self.field.param.watch(lambda e: self.show(), "value")
        self.view.param.watch(self._on_view, "value")
        self.mode.param.watch(self._on_mode, "value")
        self.refresh()

    # ------------------------------------------------------------------ runs
    def refresh(self, entries=None) -> None:
        """List the readable runs; choose the first two when nothing is chosen yet."""
        entries = self.catalogue.entries() if entries is None else entries
        names = [e.name for e in entries if e.status != "corrupt" and e.n_snapshots > 0]
        for i, select in enumerate((self.run_a, self.run_b)):
            if list(select.options) != names:
                current = select.value
                select.options = names
                if current not in names and names:
                    select.value = names[min(i, len(names) - 1)]

    def choose(self, run_a: str, run_b: str) -> None:
        """Compare two runs by name."""
        self.run_a.value = run_a
        self.run_b.value = run_b

    def load(self, side: int, name: str | None) -> None:
        """Open run ``name`` on side 0 (A) or 1 (B)."""
        self.renderers[side] = None
        if name:
            try:
                run = self.catalogue.open(name)
                self.renderers[side] = RunRenderer(run, cache=self.cache, name=name)
            except (KeyError, ValueError, OSError) as exc:
                self.message.object = f'<span class="run-error">{html.escape(str(exc))}</span>'
        self._update_controls()
        self._update_velocities()
        for pane in self.panes:
            pane.scene.reset_camera()
        self.show()

    def _update_controls(self) -> None:
        runs = [r for r in self.renderers if r is not None and r.run.n_snapshots]
        if not runs:
            return
        fields = [f for f in available_fields(runs[0].run.field_names)
                  if all(f in available_fields(r.run.field_names) for r in runs)]
        end = max(float(r.times_us[-1]) for r in runs)
        self._loading = True
        try:
            if list(self.field.options) != fields:
                current = self.field.value
                self.field.options = fields
                if fields:
                    self.field.value = current if current in fields else fields[0]
            self.time.end = max(end, 1e-3)
            step = min(float(np.min(np.diff(r.times_us))) if r.run.n_snapshots > 1 else end
                       for r in runs)
            self.time.step = max(step / 2.0, 1e-3)
            common_end = min(float(r.times_us[-1]) for r in runs)
            if self.time.value > end or (not self._time_chosen and len(runs) == 2):
                # start at the latest time both runs reached
                start = common_end if not self._time_chosen else end
                with param.edit_constant(self.time):
                    self.time.param.update(value=start, value_throttled=start)
                self._time_chosen = len(runs) == 2
        finally:
            self._loading = False

    def _update_velocities(self) -> None:
        from explorer.run_views import VELOCITY_COLUMNS

        for side, renderer in enumerate(self.renderers):
            data = {"t_us": [], "v": []}
            if renderer is not None:
                try:
                    series = renderer.run.series()
                except Exception:  # a damaged series leaves the line empty
                    series = {}
                column = next((c for c in VELOCITY_COLUMNS if c in series), None)
                if column is not None:
                    data = {"t_us": np.asarray(series["time"], dtype=float) * 1e6,
                            "v": np.asarray(series[column], dtype=float)}
            self.velocity_sources[side].data = data
            name = renderer.name if renderer is not None else "-"
            self.velocity_fig.legend.items[side].label = {"value": f"{'AB'[side]}: {name}"}

    # ------------------------------------------------------------------ drawing
    def set_time(self, time_us: float) -> None:
        """Show both runs at ``time_us`` (us)."""
        with param.edit_constant(self.time):
            self.time.param.update(value=float(time_us), value_throttled=float(time_us))

    def show(self) -> None:
        """Draw both runs at the chosen time (each its nearest snapshot)."""
        if self._loading or not self.field.value:
            return
        sides = [(i, r) for i, r in enumerate(self.renderers)
                 if r is not None and r.run.n_snapshots]
        if not sides:
            return
        label, view = self.field.value, self.view.value
        t_us = float(self.time.value)
        self.time_us = t_us
        self.time_marker.location = t_us
        indices = {i: r.nearest(t_us) for i, r in sides}
        frames = {i: r.frame(indices[i], label, view, caption=not self.panes[i].interactive)
                  for i, r in sides}
        bounds = None
        for frame in frames.values():
            bounds = frame.bounds if bounds is None else union_bounds(bounds, frame.bounds)
        clim = None
        style = field_style(label)
        if style.fixed_range is None and not style.categorical:
            lo = min(f.clim[0] for f in frames.values())
            hi = max(f.clim[1] for f in frames.values())
            clim = (lo, hi)
        camera = None
        for i, r in sides:
            frame = frames[i]
            frame.bounds = bounds
            if clim is not None:
                frame.clim = clim
            aimed = self.panes[i].show(frame)
            if camera is None:
                camera = self.panes[i].scene.camera_state() if aimed else None
            elif aimed:
                self.panes[i].set_camera(camera)  # the same camera as run A
                if not self.panes[i].interactive:
                    self.panes[i].png.object = self.panes[i].scene.png()
            info = r.run.snapshots[indices[i]]
            self.labels[i].object = (
                f'<span class="compare-time" data-side="{"AB"[i]}" data-run="{html.escape(r.name)}"'
                f' data-time-us="{info.time * 1e6!r}" data-shown="{len(frame.points)}">'
                f"<b>{'AB'[i]}: {html.escape(r.name)}</b>, snapshot {indices[i] + 1} of "
                f"{r.run.n_snapshots} at t = {info.time * 1e6:.2f} us</span>")
        self.message.object = ""

    def _on_time(self, event) -> None:
        if not self._loading:
            self._time_chosen = True
            self.show()

    def _on_view(self, event) -> None:
        for pane in self.panes:
            pane.scene.reset_camera()
        self.show()

    def _on_mode(self, event) -> None:
        for pane in self.panes:
            pane.set_interactive(event.new == _RENDER_MODES[0])
        self.show()

    # ------------------------------------------------------------------ layout
    def __panel__(self):
        controls = pn.Column(pn.Row(self.run_a, self.run_b), self.time,
                             pn.Row(self.field, self.view), self.mode, self.message)
        sides = [pn.Column(self.labels[i], self.panes[i].panel()) for i in range(2)]
        return pn.Column(controls, pn.Row(*sides), pn.pane.Bokeh(self.velocity_fig))
