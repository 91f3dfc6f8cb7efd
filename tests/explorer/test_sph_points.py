"""SPH results beside the models: the committed sweep, error bars from a file, momentum bound."""

import csv
import math

import numpy as np
import pytest

from explorer import sph_points as sp
from solver.analytic import paper_projectile, paper_target

SETTLED = ("perforated", "stopped", "rebound")


def csv_rows():
    with open(sp.SWEEP_CSV, newline="") as fh:
        return list(csv.DictReader(fh))


def test_sweep_points_are_the_csv_rows():
    rows = csv_rows()
    points = sp.read_sweep()
    assert len(points) == len(rows) == 16
    for row, point in zip(rows, points, strict=True):
        assert point["name"] == row["case"]
        assert (point["h1_mm"], point["h2_mm"], point["v0"]) == (
            float(row["h1_mm"]), float(row["h2_mm"]), float(row["v0"]))
        assert point["cone_radius_mm"] == float(row["cone_radius_mm"])
        if row["status"] in SETTLED:
            assert point["v_r"] == float(row["v_r"])
            assert point["e_abs_j"] == float(row["e_abs_j"])
        else:
            assert "v_r" not in point and "e_abs_j" not in point
    assert sp.geometries(points) == [(3.0, 7.0), (6.0, 4.0)]
    assert sp.read_sweep("/nonexistent/summary.csv") == []


def test_no_uncertainty_file_means_no_error_bars(tmp_path):
    table, note = sp.read_uncertainty(tmp_path / "resolution_uncertainty.csv")
    assert table == {} and "not measured" in note
    shown = sp.overlay(sp.read_sweep(), [], (table, note), 3.0, 7.0, 0.05)
    assert len(shown["v_r"]["sweep"]["v0"]) == 8
    assert all(math.isnan(v) for v in shown["v_r"]["sweep"]["lower"])
    assert "not measured" in shown["v_r"]["note"]


def test_error_bars_come_from_the_file(tmp_path):
    (dx,) = {p["spacing_mm"] for p in sp.read_sweep()}  # the committed sweep's one spacing
    path = tmp_path / "resolution_uncertainty.csv"
    path.write_text("quantity,spacing_mm,half_width,source\n"
                    f"v_r,{dx},40.0,test\ncone_radius_mm,0.5,1.5,test\n")
    uncertainty = sp.read_uncertainty(path)
    assert uncertainty == ({("v_r", dx): 40.0, ("cone_radius_mm", 0.5): 1.5}, "")
    shown = sp.overlay(sp.read_sweep(), [], uncertainty, 6.0, 4.0, 0.05)
    v_r = shown["v_r"]["sweep"]
    np.testing.assert_allclose(v_r["upper"], np.array(v_r["y"]) + 40.0)
    np.testing.assert_allclose(v_r["lower"], np.array(v_r["y"]) - 40.0)
    cone = shown["cone_radius_mm"]["sweep"]  # measured at 0.5 mm only, not the sweep's
    assert all(math.isnan(v) for v in cone["upper"])
    assert shown["v_r"]["note"] == ""


def test_a_bad_uncertainty_file_gives_a_note(tmp_path):
    path = tmp_path / "u.csv"
    path.write_text("quantity,spacing_mm,half_width\nspeed,1.0,40\n")
    table, note = sp.read_uncertainty(path)
    assert table == {} and "unreadable" in note and "speed" in note


def test_geometry_without_sweep_points_says_so():
    shown = sp.overlay(sp.read_sweep(), [], ({}, ""), 4.0, 6.0, 0.05)
    assert shown["v_r"]["sweep"]["v0"] == []
    assert shown["v_r"]["note"] == ("no SPH sweep point at h1/h2 = 4.00/6.00 mm "
                                    "(the sweep has 3/7, 6/4 mm)")


@pytest.mark.parametrize("h1_mm, h2_mm", [(3.0, 7.0), (6.0, 4.0)])
def test_momentum_bounds_are_the_run_summaries(h1_mm, h2_mm):
    from solver.config import load_case
    from solver.results import momentum_bound_curves
    from solver.summary import momentum_bounds

    projectile = paper_projectile()
    v0 = np.array([400.0, 675.0, 866.0])
    curves = momentum_bound_curves(paper_target(h1_mm, h2_mm), projectile, v0)
    for i, v in enumerate(v0):
        case = load_case(None, {"ceramic_mm": h1_mm, "backing_mm": h2_mm, "v0": float(v)})
        backing, stack = momentum_bounds(case, projectile.mass)
        assert curves["backing_plug"][i] == pytest.approx(backing, rel=1e-12)
        assert curves["stack_plug"][i] == pytest.approx(stack, rel=1e-12)
    assert np.all(curves["stack_plug"] < curves["backing_plug"])


def test_nearest_cone():
    points = sp.at_geometry(sp.read_sweep(), 3.0, 7.0, 0.05)
    assert sp.nearest_cone(points, 690.0, 25.0)["name"].startswith("h3-7_v675_dx")
    assert sp.nearest_cone(points, 1000.0, 25.0) is None
