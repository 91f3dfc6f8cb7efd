"""The SPH view without a browser: browsing, time slider, fields, views, exports, live runs."""

import io

import numpy as np
import panel as pn
import param
import pytest
from _runfiles import lattice, write_run

from explorer.run_views import SPHView, energy_columns
from explorer.views import AnalyticalView


@pytest.fixture(autouse=True)
def _reset_panel_state():
    yield
    pn.state.reset()


def release(slider, value):
    with param.edit_constant(slider):
        slider.param.update(value=value, value_throttled=value)


def test_view_follows_the_time_slider_and_fields(runs_dir):
    write_run(runs_dir / "a.h5", n_snapshots=3, v0=500.0)
    (runs_dir / "bad.h5").write_bytes(b"junk")
    view = SPHView(runs_dir, render_mode="static image")
    assert view.browser.selected == "a"          # the readable run, not the corrupt one
    assert view.time.end == 2 and view.time.value == 2
    assert view.player.end == 2 and view.player.value == 2
    assert view.snapshot_time_us == pytest.approx(4.0)
    release(view.time, 0)
    assert view.snapshot_time_us == 0.0
    assert view.player.value == 0                # the player follows the slider
    assert 'data-index="0"' in view.time_label.object
    assert view.png.object[:8] == b"\x89PNG\r\n\x1a\n"
    x, _, body = lattice()
    # the default view is the section: the particles within one spacing (1 mm) of y = 0, i.e.
    # the lattice's two layers y = -0.5 and +0.5 mm
    assert view.view.value == "section"
    assert view.scene.cloud.n_points == int(np.sum(np.abs(x[:, 1]) < 1e-3))
    assert view.field.value == "damage (-)"
    assert list(view.scene.plotter.scalar_bars.keys()) == ["damage (-)"]
    view.field.value = "speed (m/s)"
    values = np.asarray(view.scene.cloud.point_data["speed (m/s)"])
    assert sorted(set(np.round(values, 3))) == [0.0, 500.0]
    assert list(view.scene.plotter.scalar_bars.keys()) == ["speed (m/s)"]
    view.view.value = "oblique"                  # a full model is cut at y = 0
    assert view.scene.cloud.n_points == int(np.sum(x[:, 1] <= 0))
    # the time series: velocity history and energy columns
    assert view.velocity_source.data["v"][0] == pytest.approx(500.0)
    assert set(view.energy_source.data) == {"t_us", "e_kin", "e_int", "e_total"}


def test_player_moves_the_snapshot(runs_dir):
    write_run(runs_dir / "a.h5", n_snapshots=3)
    view = SPHView(runs_dir, render_mode="static image")
    view.player.value = 1
    assert view.time.value == 1
    assert view.snapshot_time_us == pytest.approx(2.0)


def test_hiding_materials_removes_their_particles(runs_dir):
    write_run(runs_dir / "a.h5", n_snapshots=2)
    view = SPHView(runs_dir, render_mode="static image")
    view.view.value = "oblique"
    x, mat, _ = lattice()
    cut = x[:, 1] <= 0
    assert view.scene.cloud.n_points == int(cut.sum())
    assert view.hide.options == {"0: Steel4340 (projectile)": 0, "1: SiC (ceramic)": 1,
                                 "2: Al6061-T651 (backing)": 2}
    view.hide.value = [0]                        # hide the projectile: the crater shows
    assert view.scene.cloud.n_points == int(np.sum(cut & (mat != 0)))
    assert 0 not in view.scene.frame.materials
    assert "Steel4340" not in view.pane.legend.object


def test_interactive_mode_legend_and_axes(runs_dir):
    write_run(runs_dir / "a.h5", n_snapshots=2)
    view = SPHView(runs_dir, render_mode="interactive (vtk.js)")
    assert view.vtk.visible and not view.png.visible
    assert view.scene.actor.GetMapper().IsA("vtkGlyph3DMapper")    # spheres for vtk.js
    legend = view.pane.legend.object
    assert 'data-title="damage (-)"' in legend and 'data-min="0.0"' in legend
    assert 'data-max="1.0"' in legend
    assert view.vtk.axes["xticker"]["labels"][-1].endswith("mm (x)")
    assert view.vtk.axes["zticker"]["labels"][-1].endswith("mm (z)")
    assert view.vtk.camera["viewUp"] == pytest.approx([0.0, 0.0, 1.0])  # the section preset
    view.mode.value = "static image"
    assert view.scene.actor.GetMapper().IsA("vtkPointGaussianMapper")
    assert view.png.object[:4] == b"\x89PNG"


def test_exports_write_a_png_and_a_movie(runs_dir):
    from PIL import Image

    write_run(runs_dir / "a.h5", n_snapshots=3)
    view = SPHView(runs_dir, render_mode="static image")
    png = view._png_file().getvalue()
    assert Image.open(io.BytesIO(png)).size == (1200, 800)
    assert view.export_png.filename == "a_damage_section_t2.png"
    gif = view._movie_file(".gif").getvalue()
    assert Image.open(io.BytesIO(gif)).n_frames == 3
    assert view.export_gif.filename == "a_damage_section.gif"


def test_corrupt_run_selected_shows_the_reason(runs_dir):
    (runs_dir / "bad.h5").write_bytes(b"junk")
    view = SPHView(runs_dir, render_mode="static image")
    view.browser.select.value = "bad"
    assert view.run is None
    assert "cannot be read" in view.message.object


def test_finished_runs_go_onto_the_analytical_plots(runs_dir):
    write_run(runs_dir / "a.h5", n_snapshots=2, v0=700.0,
              summary={"v_r": 650.0, "cone_radius": 0.012})  # the default 3/7 mm geometry
    analytical = AnalyticalView()
    SPHView(runs_dir, analytical=analytical, render_mode="static image")
    data = analytical.figures["v_r"][1]["sph_runs"].data
    assert (data["v0"], data["y"]) == ([700.0], [650.0])
    cone = analytical.figures["cone_radius"][1]["sph_runs"].data
    assert cone["y"] == [pytest.approx(12.0)]
    assert analytical.figures["e_abs"][1]["sph_runs"].data["y"] == []


def test_a_growing_run_is_followed(runs_dir):
    from solver.io import RunWriter

    x, mat, _ = lattice()
    fields = {"x": x, "damage": np.zeros(len(x)), "mat": mat}
    w = RunWriter(runs_dir / "live.h5", overwrite=True)
    w.write_metadata({"target": {"ceramic_mm": 3.0, "backing_mm": 7.0}}, {})
    view = SPHView(runs_dir, render_mode="static image")  # the run has no snapshot yet
    assert view.run.status == "running" and view.run.n_snapshots == 0
    assert view.field.options == []
    w.write_snapshot(0.0, 0, fields)
    w.append_series({"time": 0.0, "v_proj": 675.0})
    view.refresh()
    assert view.run.n_snapshots == 1 and view.field.value == "damage (-)"
    assert view.snapshot_time_us == 0.0
    for i in (1, 2):
        w.append_series({"time": i * 1e-6, "v_proj": 675.0 - i})
        w.write_snapshot(i * 1e-6, i, fields)
    view.refresh()
    assert view.time.end == 2 and view.time.value == 2
    assert view.snapshot_time_us == pytest.approx(2.0)
    assert len(view.velocity_source.data["t_us"]) == 3
    w.finish({"v_r": 600.0})
    view.refresh()
    assert view.run.status == "finished"
    assert "finished" in view.browser.table.object


def test_energy_columns():
    cols = ["time", "step", "v_proj", "e_kin", "internal_energy", "work_j", "dt", "n_active"]
    assert energy_columns(cols) == ["e_kin", "internal_energy", "work_j"]
