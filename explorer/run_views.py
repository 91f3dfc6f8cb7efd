"""Panel components of the SPH view: the run browser and the run viewer.

The viewer shows, for the chosen run, a time slider (and a player) over its snapshots, a 3D
view of the particles as spheres coloured by a chosen field, by default the section through the
impact axis (also: the ceramic's back face, an oblique 3D view), with a scalar bar, mm axes and a
materials legend (interactive vtk.js, or a static PNG rendered off-screen), the projectile
velocity history and the energy budget, and exports (PNG of the view, GIF/MP4 of the run). Runs'
V_r and cone radius go onto the analytical plots. A periodic refresh follows running runs.
"""

from __future__ import annotations

import html
import io
import tempfile
from pathlib import Path

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

from explorer.data import RunCatalogue, available_fields, ballistic_limits, folder_status
from explorer.first_start import run_progress
from explorer.launcher import LaunchRequest, RunProcess, build_command, max_ranks
from explorer.render import RunRenderer, snapshot_png, write_movie
from explorer.scene_panes import ScenePane
from explorer.scenes import VIEWS, view_note
from solver.config import Resolution

#: the run form's spacing: the solver's default, the coarsest converged one (mm)
DEFAULT_SPACING_MM = round(Resolution().spacing * 1e3, 9)
#: candidate series columns of the projectile velocity (m/s), first found wins
VELOCITY_COLUMNS = ("v_proj", "projectile_velocity", "v_projectile", "velocity")
#: series columns that are not energies
_NOT_ENERGY = {"time", "step", "dt", *VELOCITY_COLUMNS}

_RENDER_MODES = ("interactive (vtk.js)", "static image")
_STATUS_COLOURS = {"running": "#1f77b4", "finished": "#2ca02c", "failed": "#d62728",
                   "corrupt": "#7f7f7f"}


def energy_columns(columns) -> list[str]:
    """Series columns that hold energies (J): names with "energ", or ``e_*`` / ``*_j``."""
    out = []
    for c in columns:
        low = c.lower()
        if c in _NOT_ENERGY:
            continue
        if "energ" in low or low.startswith("e_") or low.endswith("_j"):
            out.append(c)
    return out


class FolderAlert:
    """A Panel alert that shows :func:`folder_status` of a runs folder (hidden when all is well).

    Parameters
    ----------
    runs_dir : str or Path
        The runs folder.
    """

    def __init__(self, runs_dir: str | Path, width: int = 420):
        self.runs_dir = Path(runs_dir)
        self.pane = pn.pane.Alert("", alert_type="info", visible=False, width=width,
                                  css_classes=["runs-folder-status"])
        self.update()

    def update(self) -> str:
        """Check the folder again; returns the message ('' when all is well)."""
        level, message = folder_status(self.runs_dir)
        if message != self.pane.object or bool(message) != self.pane.visible:
            self.pane.param.update(object=message, alert_type=level or "info",
                                   visible=bool(message))
        return message


class RunBrowser(pn.viewable.Viewer):
    """The runs of a directory, with status and summary; picks one run.

    Parameters
    ----------
    runs_dir : str or Path
        The runs directory (nothing outside it is read).
    """

    selected = param.String(default="", doc="Name of the chosen run ('' for none).")

    def __init__(self, runs_dir: str | Path = "runs", **params):
        super().__init__(**params)
        self.catalogue = RunCatalogue(runs_dir)
        self.select = pn.widgets.Select(label="run", options={}, width=420, size=6)
        self.table = pn.pane.HTML("", sizing_mode="stretch_width")
        self.select.param.watch(self._on_select, "value")
        self.refresh()

    def refresh(self) -> list:
        """Re-scan the directory; keeps the selection when its run is still there."""
        entries = self.catalogue.entries()
        options = {e.label(): e.name for e in entries}
        current = self.select.value
        if options != self.select.options:
            self.select.options = options
        if current in options.values():
            if self.select.value != current:
                self.select.value = current
        elif options:
            readable = [e.name for e in entries if e.status != "corrupt"]
            self.select.value = readable[0] if readable else next(iter(options.values()))
        table = self._table_html(entries)
        if table != self.table.object:
            self.table.object = table
        return entries

    def _on_select(self, event) -> None:
        self.selected = event.new or ""

    @staticmethod
    def _table_html(entries) -> str:
        if not entries:
            return "<i>No run files (*.h5) in this directory yet.</i>"
        rows = []
        for e in entries:
            c, s = e.case, e.summary
            colour = _STATUS_COLOURS.get(e.status, "#000")

            def fmt(v, f):
                return "" if v is None else f.format(v)

            rows.append(
                f'<tr class="run-row" data-run="{html.escape(e.name)}" '
                f'data-status="{e.status}"><td>{html.escape(e.name)}</td>'
                f'<td style="color:{colour}">{e.status}</td>'
                f"<td>{fmt(c.get('h1_mm'), '{:g}')}/{fmt(c.get('h2_mm'), '{:g}')}</td>"
                f"<td>{fmt(c.get('v0'), '{:g}')}</td><td>{e.n_snapshots}</td>"
                f"<td>{fmt(s.get('v_r'), '{:.1f}')}</td>"
                f"<td>{fmt(s.get('cone_radius_mm'), '{:.2f}')}</td>"
                f"<td>{html.escape(e.problem[:120])}</td></tr>"
            )
        head = ("<tr><th>run</th><th>status</th><th>h1/h2 (mm)</th><th>V0 (m/s)</th>"
                "<th>snapshots</th><th>V_r (m/s)</th><th>cone radius (mm)</th><th>note</th></tr>")
        return (f'<table class="runs" style="font-size:10pt;border-collapse:collapse">{head}'
                f"{''.join(rows)}</table>")

    def __panel__(self):
        return pn.Column(self.select, self.table)


class RunForm(pn.viewable.Viewer):
    """The "run SPH" form: starts ``[mpirun -n N] python -m solver run ...``, shows, cancels.

    Parameters
    ----------
    runs_dir : str or Path
        Where the new run's file (and its ``.log``) go.
    """

    def __init__(self, runs_dir: str | Path = "runs", **params):
        super().__init__(**params)
        self.runs_dir = Path(runs_dir)
        self.process = None
        self.run_name = pn.widgets.TextInput(label="run name", value="run1", width=200)
        self.h1 = pn.widgets.FloatInput(label="h1 (mm)", value=3.0, step=0.5, width=95)
        self.h2 = pn.widgets.FloatInput(label="h2 (mm)", value=7.0, step=0.5, width=95)
        self.v0 = pn.widgets.FloatInput(label="V0 (m/s)", value=675.0, step=25.0, width=95)
        self.spacing = pn.widgets.FloatInput(label="spacing (mm)", value=DEFAULT_SPACING_MM,
                                             step=0.05, width=95)
        self.ranks = pn.widgets.IntInput(label="ranks", value=1, start=1, end=max_ranks(),
                                         width=95)
        self.plate = pn.widgets.FloatInput(label="plate side (mm)", value=100.0, step=10.0,
                                           width=95)
        self.end_us = pn.widgets.FloatInput(label="end time (us)", value=60.0, step=10.0,
                                            width=95)
        self.quarter = pn.widgets.Checkbox(label="quarter model", value=True, width=120)
        self.start_button = pn.widgets.Button(label="Start run", color="primary", width=100)
        self.cancel_button = pn.widgets.Button(label="Cancel", width=100, disabled=True)
        self.status = pn.pane.HTML("", width=420)
        self.start_button.on_click(lambda e: self.start())
        self.cancel_button.on_click(lambda e: self.cancel())

    def request(self) -> LaunchRequest:
        """The form's inputs as a launch request."""
        return LaunchRequest(name=self.run_name.value.strip(), h1_mm=self.h1.value,
                             h2_mm=self.h2.value, v0=self.v0.value,
                             spacing_mm=self.spacing.value, ranks=int(self.ranks.value or 1),
                             extra={"plate_mm": self.plate.value, "end_us": self.end_us.value,
                                    "quarter": bool(self.quarter.value)})

    def adopt(self, process) -> None:
        """Show (and allow cancelling) a run started elsewhere: the first-start sample."""
        self.process = process
        self.cancel_button.disabled = process.poll() is not None
        self.poll()

    def start(self) -> bool:
        """Validate and start; False (with the reason shown) when refused."""
        if self.process is not None and self.process.poll() is None:
            self._say("error", "a run started here is still going; cancel it first")
            return False
        try:
            argv, out, _ = build_command(self.request(), self.runs_dir)
            self.process = RunProcess(argv, out)
        except (ValueError, OSError) as exc:
            self._say("error", str(exc))
            return False
        self.cancel_button.disabled = False
        command = html.escape(" ".join(argv[-12:]))
        self._say("running", f"started {self.process.name}: {command}")
        return True

    def cancel(self) -> None:
        """Stop the run started here."""
        if self.process is not None:
            code = self.process.cancel()
            self._say("cancelled", f"{self.process.name} cancelled (exit code {code})")
        self.cancel_button.disabled = True

    def poll(self) -> None:
        """Show the run's latest output line, or how it ended."""
        if self.process is None:
            return
        code = self.process.poll()
        line = html.escape(self.process.last_line()[-200:])
        if code is None:
            self._say("running", f"{self.process.name}: {line}")
        else:
            self.cancel_button.disabled = True
            state = "finished" if code == 0 else "error"
            self._say(state, f"{self.process.name} ended with exit code {code}: {line}")

    def _say(self, state: str, text: str) -> None:
        colour = {"error": "#d62728", "running": "#1f77b4", "finished": "#2ca02c"}.get(
            state, "#555")
        self.status.object = (f'<div class="run-form-status" data-state="{state}" '
                              f'style="color:{colour}">{text}</div>')

    def __panel__(self):
        return pn.Column(pn.Row(self.run_name, self.ranks),
                         pn.Row(self.h1, self.h2, self.v0, self.spacing),
                         pn.Row(self.plate, self.end_us, self.quarter),
                         pn.Row(self.start_button, self.cancel_button), self.status)


class SPHView(pn.viewable.Viewer):
    """Browser plus viewer of one run; places run results on an analytical view's plots.

    The viewer: a snapshot slider with play/pause, the field, the view (side section, back face
    of the ceramic, oblique 3D), materials to hide, vtk.js or static image, and exports (PNG of
    the current view, GIF or MP4 of the run).

    Parameters
    ----------
    runs_dir : str or Path
        The runs directory.
    analytical : explorer.views.AnalyticalView, optional
        Receives the runs' V_r, cone radius and absorbed energy as points.
    refresh_ms : int
        Period of the directory re-scan when served (ms); 0 turns it off.
    render_mode : str
        "interactive (vtk.js)" or "static image".
    cache : explorer.data.SnapshotCache, optional
        Decoded snapshots (default: the process-wide cache).
    sample : explorer.launcher.RunProcess, optional
        A run started with the app (the first-start sample): the form shows its output and
        can cancel it.
    """

    snapshot_time_us = param.Number(default=float("nan"), doc="Time of the shown snapshot (us).")

    def __init__(self, runs_dir: str | Path = "runs", analytical=None, refresh_ms: int = 2000,
                 render_mode: str = _RENDER_MODES[0], cache=None, sample=None, **params):
        super().__init__(**params)
        self.analytical = analytical
        self.cache = cache
        self.browser = RunBrowser(runs_dir)
        self.folder = FolderAlert(runs_dir)
        self.form = RunForm(runs_dir)
        if sample is not None:
            self.form.adopt(sample)
        self.progress = pn.indicators.Progress(value=0, max=1000,
                                               width=420, visible=False, bar_color="primary",
                                               css_classes=["run-progress"])
        self.progress_label = pn.pane.HTML("", width=420, visible=False)
        self.run = None
        self.renderer = None
        self.refresh_hooks: list = []
        self._loading = False
        self._n_shown = 0
        self.time = pn.widgets.IntSlider(label="snapshot", start=0, end=1, value=0, step=1,
                                         width=420, disabled=True)
        self.player = pn.widgets.Player(label="play / pause", start=0, end=1, value=0, step=1,
                                        interval=600, loop_policy="once", width=420,
                                        show_loop_controls=False, disabled=True,
                                        visible_buttons=["first", "previous", "pause", "play",
                                                         "next", "last"])
        self.time_label = pn.pane.HTML("", width=420)
        self.field = pn.widgets.Select(label="colour by", options=[], width=200)
        self.view = pn.widgets.Select(label="view", options={v: k for k, v in VIEWS.items()},
                                      value="section", width=200)
        self.hide = pn.widgets.CheckButtonGroup(label="hide materials", options={}, value=[],
                                                width=420)
        self.mode = pn.widgets.RadioButtonGroup(label="3D view", options=list(_RENDER_MODES),
                                                value=render_mode, width=420)
        self.reset_view = pn.widgets.Button(label="Reset camera", width=120)
        self.export_png = pn.widgets.FileDownload(callback=self._png_file, filename="view.png",
                                                  label="PNG of this view", width=140,
                                                  color="primary")
        self.export_gif = pn.widgets.FileDownload(callback=lambda: self._movie_file(".gif"),
                                                  filename="run.gif", label="GIF of the run",
                                                  width=130)
        self.export_mp4 = pn.widgets.FileDownload(callback=lambda: self._movie_file(".mp4"),
                                                  filename="run.mp4", label="MP4 of the run",
                                                  width=130, disabled=not mp4_available())
        self.message = pn.pane.HTML("", width=640)
        self.pane = ScenePane(580, 480, interactive=render_mode == _RENDER_MODES[0])
        self.velocity_fig, self.velocity_source = self._velocity_figure()
        self.energy_fig = figure(title="Energy budget", x_axis_label="time (us)",
                                 y_axis_label="energy (J)", width=380, height=280,
                                 tools="pan,wheel_zoom,box_zoom,reset,save")
        self.energy_pane = pn.pane.Bokeh(self.energy_fig)
        self._energy_names: tuple = ()
        self.energy_source = ColumnDataSource({"t_us": []})

        self.browser.param.watch(lambda e: self.load(e.new), "selected")
        self.time.param.watch(self._on_time, "value_throttled")
        self.player.param.watch(self._on_player, "value")
        self.field.param.watch(lambda e: self.show_snapshot(), "value")
        self.view.param.watch(self._on_view, "value")
        self.hide.param.watch(lambda e: self.show_snapshot(), "value")
        self.mode.param.watch(self._on_mode, "value")
        self.reset_view.on_click(lambda e: self._reset_camera())
        self._callback = None
        if refresh_ms and pn.state.curdoc is not None:
            self._callback = pn.state.add_periodic_callback(self.refresh, period=refresh_ms)
        self.load(self.browser.selected)
        self._place_on_analytical(self.browser.catalogue.entries())

    # ------------------------------------------------------------------ compatibility
    @property
    def scene(self):
        """The :class:`explorer.scenes.ParticleScene` drawn."""
        return self.pane.scene

    @property
    def vtk(self):
        """The vtk.js pane."""
        return self.pane.vtk

    @property
    def png(self):
        """The static image pane."""
        return self.pane.png

    # ------------------------------------------------------------------ figures
    @staticmethod
    def _velocity_figure():
        fig = figure(title="Projectile velocity", x_axis_label="time (us)",
                     y_axis_label="velocity (m/s)", width=380, height=280,
                     tools="pan,wheel_zoom,box_zoom,reset,save")
        source = ColumnDataSource({"t_us": [], "v": []})
        fig.line("t_us", "v", source=source, line_width=2, color="#000000")
        return fig, source

    def _set_energy_columns(self, names: tuple) -> None:
        if names == self._energy_names:
            return
        self.energy_fig.renderers = []
        for legend in self.energy_fig.legend:
            legend.items = []
        self.energy_source = ColumnDataSource({"t_us": [], **{n: [] for n in names}})
        for i, name in enumerate(names):
            self.energy_fig.line("t_us", name, source=self.energy_source, line_width=2,
                                 color=Category10_10[i % 10], legend_label=name)
        if names:
            self.energy_fig.legend.location = "top_right"
            self.energy_fig.legend.label_text_font_size = "8pt"
        self._energy_names = names

    # ------------------------------------------------------------------ actions
    def load(self, name: str) -> None:
        """Show run ``name`` (a catalogue name; '' clears the view)."""
        self.run = None
        self.renderer = None
        if not name:
            self.message.object = "<i>Choose a run.</i>"
            return
        try:
            self.run = self.browser.catalogue.open(name)
        except (KeyError, ValueError, OSError) as exc:
            self.message.object = f'<span class="run-error">{html.escape(str(exc))}</span>'
            self.time.disabled = True
            self.player.disabled = True
            return
        self.renderer = RunRenderer(self.run, cache=self.cache, name=name)
        self._loading = True
        try:
            options = {f"{k}: {n}": k for k, n in self.renderer.materials.items()}
            if options != self.hide.options:
                self.hide.options = options
                self.hide.value = [k for k in self.hide.value if k in options.values()]
        finally:
            self._loading = False
        self.pane.scene.reset_camera()
        self._update_fields()
        self._update_time_slider(follow=True)
        self._update_series()
        self._update_export_names()
        self.show_snapshot(self.time.value)

    def _update_export_names(self) -> None:
        if self.renderer is None:
            return
        field = (self.field.value or "field").split(" (")[0].replace(" ", "_")
        stem = f"{self.renderer.name}_{field}_{self.view.value}"
        self.export_png.filename = f"{stem}_t{self.time.value}.png"
        self.export_gif.filename = f"{stem}.gif"
        self.export_mp4.filename = f"{stem}.mp4"

    def _update_fields(self) -> None:
        """Offer the run's fields (a run without a snapshot yet has none)."""
        fields = available_fields(self.run.field_names)
        if fields == list(self.field.options):
            return
        current = self.field.value
        self._loading = True
        try:
            self.field.options = fields
            if fields:
                self.field.value = current if current in fields else fields[0]
        finally:
            self._loading = False

    def _set_index(self, index: int) -> None:
        """Move the slider and the player to ``index`` without showing anything."""
        self._loading = True
        try:
            with param.edit_constant(self.time):
                self.time.param.update(value=index, value_throttled=index)
            self.player.value = index
        finally:
            self._loading = False

    def _update_time_slider(self, follow: bool) -> None:
        n = self.run.n_snapshots if self.run is not None else 0
        at_end = self.time.value >= self._n_shown - 1
        self._n_shown = n
        self.time.disabled = n < 2
        self.player.disabled = n < 2
        self.time.end = max(n - 1, 1)
        self.player.end = max(n - 1, 1)
        if n and (follow or at_end):
            self._set_index(n - 1)  # the caller shows the snapshot once

    def _update_series(self) -> None:
        if self.run is None:
            return
        try:
            series = self.run.series()
        except Exception as exc:  # a damaged series must not break the rest
            self.message.object = html.escape(f"time series unreadable: {exc}")
            return
        t = np.asarray(series.get("time", []), dtype=float) * 1e6
        vel = next((c for c in VELOCITY_COLUMNS if c in series), None)
        self.velocity_source.data = {"t_us": t, "v": np.asarray(series[vel], dtype=float)
                                     if vel else np.full(len(t), np.nan)}
        names = tuple(energy_columns(series))
        self._set_energy_columns(names)
        self.energy_source.data = {"t_us": t, **{n: np.asarray(series[n], dtype=float)
                                                 for n in names}}
        self._update_progress(float(t[-1]) if len(t) else None)

    def _update_progress(self, time_us: float | None) -> None:
        """The shown run's simulated time against its end time, while it runs."""
        entry = next((e for e in self.browser.catalogue.entries()
                      if e.name == self.browser.selected), None)
        running = entry is not None and entry.status == "running"
        share = run_progress(time_us, entry.case.get("end_us")) if running else None
        if share is None:
            self.progress.visible = self.progress_label.visible = running
            self.progress.value = -1 if running else 0  # -1: Panel's "active, no share known"
            self.progress_label.object = (f"{html.escape(entry.name)}: starting" if running
                                          else "")
            return
        self.progress.param.update(value=int(round(share * 1000)), visible=True)
        self.progress_label.param.update(visible=True, object=(
            f'<span class="run-progress-text" data-share="{share:.4f}">'
            f"{html.escape(entry.name)}: {time_us:.1f} of {entry.case['end_us']:g} us "
            f"simulated ({100 * share:.0f} %); it stops earlier once the projectile's speed "
            "settles</span>"))

    def _on_time(self, event) -> None:
        if self._loading:
            return
        self._loading = True
        try:
            self.player.value = int(event.new)
        finally:
            self._loading = False
        self.show_snapshot(event.new)

    def _on_player(self, event) -> None:
        if self._loading:
            return
        self._loading = True
        try:
            with param.edit_constant(self.time):
                self.time.param.update(value=int(event.new), value_throttled=int(event.new))
        finally:
            self._loading = False
        self.show_snapshot(event.new)

    def show_snapshot(self, index: int | None = None) -> None:
        """Draw snapshot ``index`` (default: the slider's) with the chosen field and view."""
        if (self.run is None or self.run.n_snapshots == 0 or not self.field.value
                or self._loading):
            return
        index = self.time.value if index is None else int(index)
        index = min(max(index, 0), self.run.n_snapshots - 1)
        try:
            frame = self.renderer.frame(index, self.field.value, self.view.value,
                                        hidden=self.hide.value, caption=not self.pane.interactive)
        except Exception as exc:
            self.message.object = html.escape(f"snapshot {index} unreadable: {exc}")
            return
        info = self.run.snapshots[index]
        self.snapshot_time_us = info.time * 1e6
        self.pane.show(frame)
        self._update_export_names()
        n_shown = len(frame.points)
        self.time_label.object = (
            f'<span class="snapshot-time" data-index="{index}" '
            f'data-time-us="{self.snapshot_time_us!r}" data-view="{self.view.value}" '
            f'data-shown="{n_shown}">snapshot {index + 1} of '
            f"{self.run.n_snapshots}: t = {self.snapshot_time_us:.2f} us, "
            f"{n_shown} spheres of {info.n_particles} particles "
            f"({html.escape(view_note(self.view.value, self.renderer.geometry.quarter))})"
            "</span>"
        )
        self.message.object = ""

    def _on_view(self, event) -> None:
        self.pane.scene.reset_camera()
        self.show_snapshot()

    def _reset_camera(self) -> None:
        self.pane.scene.reset_camera()
        self.show_snapshot()

    def _on_mode(self, event) -> None:
        self.pane.set_interactive(event.new == _RENDER_MODES[0])
        self.show_snapshot()

    # ------------------------------------------------------------------ exports
    def _png_file(self):
        """The current view as a PNG file (bytes), at the export size."""
        if self.renderer is None or self.run.n_snapshots == 0:
            return None
        data = snapshot_png(self.renderer, self.time.value, self.field.value, self.view.value,
                            hidden=self.hide.value, camera=self._export_camera())
        return io.BytesIO(data)

    def _export_camera(self) -> dict:
        """The shown camera, scaled to the export's aspect by the scene itself."""
        return self.pane.camera()

    def _movie_file(self, suffix: str):
        """The run as a GIF or MP4 (bytes) over all snapshots, from the current camera."""
        if self.renderer is None or self.run.n_snapshots == 0:
            return None
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"run{suffix}"
            write_movie(self.renderer, self.field.value, self.view.value, path,
                        hidden=self.hide.value, camera=self._export_camera())
            return io.BytesIO(path.read_bytes())

    # ------------------------------------------------------------------ following runs
    def refresh(self) -> None:
        """Re-scan the runs; follow a growing run; update the analytical plots' SPH points."""
        self.form.poll()
        self.folder.update()
        entries = self.browser.refresh()
        self._place_on_analytical(entries)
        for hook in self.refresh_hooks:
            hook(entries)
        if self.run is None:
            return
        before, was_running = self.run.n_snapshots, self.run.status == "running"
        if not was_running:
            self._update_progress(None)
            return  # a finished, failed or corrupt run does not change
        self.run.refresh()
        self._update_fields()
        self._update_series()
        if self.run.n_snapshots != before:
            at_end = self.time.value >= before - 1
            self._update_time_slider(follow=at_end)
            if at_end:
                self.show_snapshot(self.time.value)

    def _place_on_analytical(self, entries) -> None:
        if self.analytical is None:
            return
        points = [{"name": e.name, "v0": e.case.get("v0"), "h1_mm": e.case.get("h1_mm"),
                   "h2_mm": e.case.get("h2_mm"), "spacing_mm": e.case.get("spacing_mm"),
                   **e.summary}
                  for e in entries if e.status == "finished"]
        self.analytical.show_sph_points(points)
        self.analytical.show_ballistic_limits(ballistic_limits(self.browser.catalogue.runs_dir))

    # ------------------------------------------------------------------ layout
    def __panel__(self):
        controls = pn.Column(
            "### Runs", self.folder.pane, self.browser, self.progress_label, self.progress,
            "### View", self.time, self.player, self.time_label,
            pn.Row(self.field, self.view), pn.pane.Markdown("hide:", margin=(0, 10)), self.hide,
            self.mode, pn.Row(self.reset_view), pn.Row(self.export_png, self.export_gif,
                                                       self.export_mp4),
            self.message, "### Run SPH", self.form, width=440)
        return pn.Row(controls, self.pane.panel(),
                      pn.Column(pn.pane.Bokeh(self.velocity_fig), self.energy_pane))


def mp4_available() -> bool:
    """True when an MP4 can be written (``imageio-ffmpeg`` is installed)."""
    import importlib.util

    return importlib.util.find_spec("imageio_ffmpeg") is not None
