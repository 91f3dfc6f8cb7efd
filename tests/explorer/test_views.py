"""The analytical view without a browser: widget events give the analytical library's numbers."""

import csv
import re

import numpy as np
import panel as pn
import param
import pytest

from explorer.views import AnalyticalView
from solver.analytic import evaluate, paper_projectile, paper_target


@pytest.fixture(autouse=True)
def _reset_panel_state():
    yield
    pn.state.reset()


def release(slider, value):
    """What the browser does when a slider handle is released at ``value``."""
    with param.edit_constant(slider):
        slider.param.update(value=value, value_throttled=value)


def shown(view, model, key):
    match = re.search(rf'id="readout-{model}-{key}"[^>]*data-value="([^"]+)"',
                      view.readouts.object)
    return float(match.group(1))


def library(model, h1_mm, h2_mm, v0):
    return evaluate(model, paper_target(h1_mm=h1_mm, h2_mm=h2_mm), paper_projectile(), [v0])


def test_thickness_slider_updates_readouts_h2_and_plots():
    view = AnalyticalView()
    release(view.h1, 4.5)
    assert view.h2.value == pytest.approx(5.5)
    assert view.h2.disabled
    for model in ("florence", "modified"):
        want = library(model, 4.5, 5.5, 675.0)
        assert shown(view, model, "v_r") == pytest.approx(float(want.v_r[0]), rel=1e-12)
        assert shown(view, model, "cone_radius_mm") == pytest.approx(
            float(want.cone_radius[0]) * 1e3, rel=1e-12)
    curve = view.figures["v_r"][1]["curve"].data
    want = library("modified", 4.5, 5.5, 675.0)
    grid_want = evaluate("modified", paper_target(4.5, 5.5), paper_projectile(), curve["v0"])
    np.testing.assert_allclose(curve["modified"], grid_want.v_r, rtol=1e-12)
    assert view.figures["sweep"][1]["current"].location == pytest.approx(4.5)
    cone = view.figures["section"][1]["cone_modified"].data
    assert max(cone["x"]) == pytest.approx(float(want.cone_radius[0]) * 1e3)
    assert min(cone["z"]) == pytest.approx(-4.5)


def test_velocity_slider():
    view = AnalyticalView()
    release(view.v0, 866.0)
    want = library("florence", 3.0, 7.0, 866.0)
    assert shown(view, "florence", "e_abs_j") == pytest.approx(float(want.e_abs[0]), rel=1e-12)
    assert view.figures["v_r"][1]["current"].location == 866.0


def test_paper_points_follow_the_geometry():
    view = AnalyticalView()
    assert len(view.figures["v_r"][1]["paper"].data["v0"]) == 8
    release(view.h1, 4.0)
    assert len(view.figures["v_r"][1]["paper"].data["v0"]) == 0


def test_constraint_buttons_and_free_h2():
    view = AnalyticalView()
    view.constraint.value = "free"
    assert not view.h2.disabled
    release(view.h2, 9.0)
    release(view.h1, 5.0)
    assert view.state.h2_mm == 9.0
    want = library("modified", 5.0, 9.0, 675.0)
    assert shown(view, "modified", "v_bl") == pytest.approx(float(want.v_bl[0]), rel=1e-12)


def test_bad_input_shows_an_error_and_restores_widgets():
    view = AnalyticalView()
    before = view.readouts.object
    view.total.value = 3.0  # h1 = 3 mm would leave no backing
    assert "backing" in view.last_error and view.alert.visible
    assert view.total.value == 10.0
    assert view.readouts.object == before
    release(view.h1, 4.0)
    assert view.last_error == "" and not view.alert.visible


def test_csv_download_is_the_current_table():
    view = AnalyticalView()
    release(view.h1, 5.0)
    text = view._csv_file().read().decode()
    assert "h1_mm=5" in text
    first = next(ln for ln in text.splitlines() if ln.startswith("florence,"))
    v0 = float(first.split(",")[1])
    want = library("florence", 5.0, 5.0, v0)
    assert float(first.split(",")[5]) == pytest.approx(float(want.v_r[0]), rel=1e-12)


def test_sph_points_land_on_the_plots_of_their_geometry():
    view = AnalyticalView()
    g37 = {"h1_mm": 3.0, "h2_mm": 7.0}
    view.show_sph_points([{"name": "a", "v0": 675.0, "v_r": 600.0, "cone_radius_mm": None, **g37},
                          {"name": "b", "v0": 500.0, "v_r": 420.0, "cone_radius_mm": 12.0, **g37},
                          {"name": "c", "v0": 500.0, "v_r": 400.0, "h1_mm": 6.0, "h2_mm": 4.0}])
    assert view.figures["v_r"][1]["sph_runs"].data["y"] == [600.0, 420.0]
    assert view.figures["cone_radius"][1]["sph_runs"].data["v0"] == [500.0]
    release(view.h1, 6.0)  # now the 6/4 mm run is the one of this geometry
    assert view.figures["v_r"][1]["sph_runs"].data["name"] == ["c"]


def test_changes_from_code_move_the_widgets():
    view = AnalyticalView()
    assert view.set_inputs(h1_mm=6.0, v0=800.0)
    assert (view.h1.value, view.h2.value, view.v0.value) == (6.0, pytest.approx(4.0), 800.0)
    assert not view.set_inputs(h1_mm=12.0)  # no backing left at 10 mm total
    assert view.h1.value == 6.0 and "backing" in view.last_error


def sweep_csv(h1_mm, h2_mm):
    import csv

    from explorer.sph_points import SWEEP_CSV

    with open(SWEEP_CSV, newline="") as fh:
        return [r for r in csv.DictReader(fh)
                if (float(r["h1_mm"]), float(r["h2_mm"])) == (h1_mm, h2_mm)]


def test_the_committed_sweep_is_on_the_plots_of_its_geometry():
    view = AnalyticalView()
    rows = sweep_csv(3.0, 7.0)
    data = view.figures["v_r"][1]["sph_sweep"].data
    assert data["v0"] == [float(r["v0"]) for r in rows]
    assert data["y"] == [float(r["v_r"]) for r in rows]
    cone = view.figures["cone_radius"][1]["sph_sweep"].data
    assert cone["y"] == [float(r["cone_radius_mm"]) for r in rows]
    # the error bars: the committed resolution study's half-width at the sweep's spacing, read
    # here from its CSV by hand, on every point
    from explorer.sph_points import UNCERTAINTY_CSV

    with open(UNCERTAINTY_CSV, newline="") as fh:
        widths = {(r["quantity"], float(r["spacing_mm"])): float(r["half_width"])
                  for r in csv.DictReader(fh)}
    (dx,) = {float(r["spacing_mm"]) for r in rows}
    w = widths[("v_r", dx)]
    assert 0.0 < w < 0.2 * max(abs(v) for v in data["y"])
    assert data["lower"] == pytest.approx([y - w for y in data["y"]], abs=1e-9)
    assert data["upper"] == pytest.approx([y + w for y in data["y"]], abs=1e-9)
    assert "not measured" not in view.figures["v_r"][1]["note"].text
    release(view.h1, 6.0)
    rows = sweep_csv(6.0, 4.0)
    assert view.figures["e_abs"][1]["sph_sweep"].data["y"] == [float(r["e_abs_j"]) for r in rows]
    release(view.h1, 5.0)
    assert view.figures["v_r"][1]["sph_sweep"].data["v0"] == []
    assert "no SPH sweep point at h1/h2 = 5.00/5.00 mm" in view.figures["v_r"][1]["note"].text


def test_error_bars_from_the_uncertainty_file(tmp_path):
    path = tmp_path / "resolution_uncertainty.csv"
    (dx,) = {float(r["spacing_mm"]) for r in sweep_csv(3.0, 7.0)}
    path.write_text(f"quantity,spacing_mm,half_width\ne_abs_j,{dx},250.0\n")
    view = AnalyticalView(uncertainty_csv=path)
    data = view.figures["e_abs"][1]["sph_sweep"].data
    np.testing.assert_allclose(data["upper"], np.array(data["y"]) + 250.0)
    assert all(np.isnan(view.figures["v_r"][1]["sph_sweep"].data["upper"]))
    assert view.figures["e_abs"][1]["note"].text == ""


def test_variants_and_momentum_form_can_be_switched_on():
    view = AnalyticalView()
    sources = view.figures["v_r"][1]
    assert not sources["lines"]["consistent"].visible
    view.variants.value = ["consistent"]
    view.momentum.value = True
    grid = sources["curve"].data["v0"]
    target, proj = paper_target(3.0, 7.0), paper_projectile()
    np.testing.assert_allclose(sources["curve"].data["consistent"],
                               evaluate("consistent", target, proj, grid).v_r, rtol=1e-12)
    np.testing.assert_allclose(sources["curve"].data["modified+momentum"],
                               evaluate("modified", target, proj, grid, momentum=True).v_r,
                               rtol=1e-12)
    assert sources["lines"]["consistent"].visible
    assert sources["lines"]["modified+momentum"].visible
    assert not sources["lines"]["florence-eq3"].visible
    assert np.isnan(sources["curve"].data["florence-eq3"]).all()
    legend = {i.label["value"]: i.visible for i in view.figures["v_r"][0].legend[0].items}
    assert legend["consistent cone"] and not legend["Florence eq. (3)"]
    sweep = view.figures["sweep"][1]["curve"].data
    assert np.isfinite(sweep["consistent"]).all() and np.isnan(sweep["florence-eq3"]).all()
    want = evaluate("consistent", target, proj, [675.0])
    assert shown(view, "consistent", "v_r") == pytest.approx(float(want.v_r[0]), rel=1e-12)
    view.variants.value = []
    assert not sources["lines"]["consistent"].visible
    assert 'id="readout-consistent-v_r"' not in view.readouts.object


def test_the_sph_calibrated_variant_draws_the_committed_cone_law():
    from solver.cone_law import load_cone_law

    view = AnalyticalView()
    sources = view.figures["v_r"][1]
    assert not sources["lines"]["sph-calibrated"].visible
    view.variants.value = ["sph-calibrated"]
    assert view.last_error == ""
    grid = sources["curve"].data["v0"]
    target, proj = paper_target(3.0, 7.0), paper_projectile()
    law = load_cone_law()
    want = evaluate("sph-calibrated", target, proj, grid, cone_law=law)
    np.testing.assert_allclose(sources["curve"].data["sph-calibrated"], want.v_r, rtol=1e-12)
    assert sources["lines"]["sph-calibrated"].visible
    legend = {i.label["value"]: i.visible for i in view.figures["v_r"][0].legend[0].items}
    assert legend["SPH-calibrated cone"]
    theta = float(np.degrees(law.half_angle([675.0])[0]))
    assert shown(view, "sph-calibrated", "theta_deg") == pytest.approx(theta, rel=1e-12)
    sweep = view.figures["sweep"][1]["curve"].data
    assert np.isfinite(sweep["sph-calibrated"]).all()


def test_momentum_bound_curves_on_the_v_r_plot():
    from solver.results import momentum_bound, plug_mass

    view = AnalyticalView()
    data = view.figures["v_r"][1]["bounds"].data
    proj, t = paper_projectile(), paper_target(3.0, 7.0)
    plug = plug_mass(proj.radius, [(t.backing.thickness, t.backing.density)])
    i = len(data["v0"]) // 2
    assert data["backing_plug"][i] == pytest.approx(
        momentum_bound(data["v0"][i], proj.mass, plug), rel=1e-12)
    assert all(data["stack_plug"] < data["backing_plug"])


def test_measured_cone_on_the_section():
    view = AnalyticalView()  # 3/7 mm at 675 m/s: the sweep's h3-7_v675_dx*
    row = next(r for r in sweep_csv(3.0, 7.0) if r["case"].startswith("h3-7_v675_dx"))
    want = float(row["cone_radius_mm"])
    cone = view.figures["section"][1]["cone_sph"].data
    assert max(cone["x"]) == pytest.approx(want) and min(cone["z"]) == pytest.approx(-3.0)
    assert row["case"] in view.figures["section"][1]["note"].text
    release(view.v0, 1000.0)  # no SPH run near 1000 m/s
    assert view.figures["section"][1]["cone_sph"].data["x"] == []
    assert "no SPH cone radius" in view.figures["section"][1]["note"].text


def test_sph_ballistic_limits_on_the_sweep_plot():
    view = AnalyticalView()  # 3/7 mm: the sweep keeps 10 mm total
    limits = [{"name": "v50-3-7", "v_bl": 290.0, "v_below": 286.0, "v_above": 294.0,
               "h1_mm": 3.0, "h2_mm": 7.0, "diameter_mm": 12.7},
              {"name": "v50-6-4", "v_bl": 330.0, "v_below": 325.0, "v_above": 335.0,
               "h1_mm": 6.0, "h2_mm": 4.0, "diameter_mm": 12.7},
              {"name": "v50-3-9", "v_bl": 400.0, "v_below": 396.0, "v_above": 404.0,
               "h1_mm": 3.0, "h2_mm": 9.0, "diameter_mm": 12.7},      # 12 mm total: off
              {"name": "v50-other", "v_bl": 200.0, "v_below": 196.0, "v_above": 204.0,
               "h1_mm": 3.0, "h2_mm": 7.0, "diameter_mm": 7.62}]      # another projectile
    view.show_ballistic_limits(limits)
    sources = view.figures["sweep"][1]
    data = sources["sph_v_bl"].data
    assert data["name"] == ["v50-3-7", "v50-6-4"]
    assert (data["h1"], data["v_bl"]) == ([3.0, 6.0], [290.0, 330.0])
    assert (data["v_below"], data["v_above"]) == ([286.0, 325.0], [294.0, 335.0])
    assert "v50-3-7" in sources["note"].text
    view.total.value = 12.0  # h1 stays 3 mm, h2 becomes 9 mm
    assert sources["sph_v_bl"].data["name"] == ["v50-3-9"]
    view.total.value = 14.0
    assert sources["sph_v_bl"].data["name"] == []
    assert "no SPH ballistic limit" in sources["note"].text


def test_the_static_figure_draws_what_the_view_shows():
    from explorer.static_view import analytical_figure

    view = AnalyticalView()
    view.set_inputs(variants=("sph-calibrated",))
    fig = analytical_figure(view)
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels[:3] == ["Florence", "modified model", "SPH-calibrated cone"]
    sweep = view.figures["v_r"][1]["sph_sweep"].data
    drawn = next(line for line in ax.get_lines() if line.get_label() == "our SPH sweep")
    np.testing.assert_allclose(drawn.get_xdata(), sweep["v0"])
    np.testing.assert_allclose(drawn.get_ydata(), sweep["y"])
    assert [a.get_ylabel() for a in fig.axes] == [
        view.figures[q][0].yaxis[0].axis_label for q in ("v_r", "e_abs", "cone_radius")]
