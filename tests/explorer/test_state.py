"""The analytical view's state: constraints and numbers, compared with solver.analytic."""

import numpy as np
import pytest

from explorer import materials_choice as mc
from explorer.state import AnalyticalState
from solver.analytic import design_sweep, evaluate, paper_projectile, paper_target
from solver.paper import paper_table

FIELDS = ("theta_deg", "cone_radius_mm", "v_bl", "v_r", "e_abs_j")
# the paper's densities, tables 1-2 (kg/m^3)
RHO_SIC, RHO_AL = 3215.0, 2703.0


def expected(model, h1_mm, h2_mm, v0):
    rec = evaluate(model, paper_target(h1_mm=h1_mm, h2_mm=h2_mm), paper_projectile(),
                   np.array([v0])).records()[0]
    return {k: rec[k] for k in FIELDS}


def assert_readouts(state, h1_mm, h2_mm, v0):
    for model in ("florence", "modified"):
        want = expected(model, h1_mm, h2_mm, v0)
        got = state.result.readouts[model]
        for key in FIELDS:
            assert got[key] == pytest.approx(want[key], rel=1e-12, abs=1e-12), (model, key)


def test_default_is_the_papers_case():
    s = AnalyticalState()
    assert (s.h1_mm, s.h2_mm, s.v0, s.constraint) == (3.0, 7.0, 675.0, "thickness")
    assert_readouts(s, 3.0, 7.0, 675.0)


def test_h1_move_keeps_total_thickness():
    s = AnalyticalState()
    s.update(h1_mm=4.2)
    assert s.h2_mm == pytest.approx(10.0 - 4.2)
    assert_readouts(s, 4.2, 5.8, 675.0)


def test_h1_move_keeps_areal_density():
    s = AnalyticalState()
    s.update(constraint="areal_density")
    # hand calculation: 3215 * 0.003 + 2703 * 0.007 = 9.645 + 18.921 = 28.566 kg/m^2
    assert s.areal_density == pytest.approx(28.566)
    s.update(h1_mm=5.0)
    # h2 = (28.566 - 3215 * 0.005) / 2703 = 12.491 / 2703 m = 4.62116 mm
    assert s.h2_mm == pytest.approx(12.491 / 2703 * 1e3)
    assert RHO_SIC * 5e-3 + RHO_AL * s.h2_mm * 1e-3 == pytest.approx(28.566)
    assert s.result.sweep_constraint == "areal_density"
    assert_readouts(s, 5.0, s.h2_mm, 675.0)


def test_free_h1_move_leaves_h2():
    s = AnalyticalState(constraint="free")
    s.update(h1_mm=5.0)
    assert s.h2_mm == 7.0 and s.total_mm == 12.0
    assert_readouts(s, 5.0, 7.0, 675.0)


def test_h2_under_thickness_constraint_changes_the_kept_total():
    s = AnalyticalState()
    s.update(h2_mm=9.0)
    assert s.total_mm == pytest.approx(12.0)
    s.update(h1_mm=4.0)
    assert s.h2_mm == pytest.approx(8.0)


def test_velocity_change_and_bounds_of_residual_velocity():
    s = AnalyticalState()
    for v0 in (150.0, 350.0, 866.0):
        s.update(v0=v0)
        assert_readouts(s, 3.0, 7.0, v0)
        for model in ("florence", "modified"):
            r = s.result.readouts[model]
            assert 0.0 <= r["v_r"] <= v0
            assert (r["v_r"] == 0.0) == (v0 <= r["v_bl"])


def test_projectile_inputs_reach_the_library():
    s = AnalyticalState()
    s.update(diameter_mm=10.0, mass_g=8.0)
    from solver.analytic import Projectile

    want = evaluate("modified", paper_target(3.0, 7.0), Projectile(diameter=0.010, mass=0.008),
                    [675.0])
    assert s.result.readouts["modified"]["v_r"] == pytest.approx(float(want.v_r[0]), rel=1e-12)


@pytest.mark.parametrize("change", [{"h1_mm": 9.8}, {"v0": -5.0}, {"mass_g": float("nan")},
                                    {"constraint": "volume"}, {"colour": 1}])
def test_bad_input_is_refused_and_leaves_the_state(change):
    s = AnalyticalState()
    before = s.inputs()
    readouts = s.result.readouts
    with pytest.raises(ValueError):
        s.update(**change)
    assert s.inputs() == before
    assert s.result.readouts == readouts


def test_curves_on_the_grid_equal_the_library():
    s = AnalyticalState()
    r = evaluate("florence", paper_target(3.0, 7.0), paper_projectile(), s.v0_grid())
    np.testing.assert_allclose(s.result.curves["florence"]["v_r"], r.v_r, rtol=1e-12)
    np.testing.assert_allclose(s.result.curves["florence"]["cone_radius_mm"],
                               r.cone_radius * 1e3, rtol=1e-12)


def test_sweep_optimum_is_the_librarys():
    s = AnalyticalState()
    sweep = design_sweep(paper_target(3.0, 7.0), paper_projectile(), constraint="thickness",
                         v0=675.0)
    h1, h2, v_bl = sweep.optimum["modified"]
    assert s.result.sweep_optimum["modified"] == pytest.approx((h1 * 1e3, h2 * 1e3, v_bl))
    # the marked optimum is at least the largest V_bl on the curve shown, and next to it
    curve = s.result.sweep_v_bl["modified"]
    best = int(curve.argmax())
    assert s.result.sweep_optimum["modified"][2] >= curve[best]
    h1_grid = s.result.sweep_h1_mm
    assert h1_grid[max(best - 1, 0)] <= s.result.sweep_optimum["modified"][0] <= h1_grid[best + 1]


def test_paper_points_only_for_the_papers_cases():
    s = AnalyticalState()
    np.testing.assert_array_equal(s.result.paper["table_vr"]["v_r_sph"],
                                  paper_table(4)["v_r_sph"])
    np.testing.assert_array_equal(s.result.paper["table_e"]["e_abs_sph_j"],
                                  paper_table(6)["e_abs_sph_j"])
    s.update(h1_mm=6.0)
    assert s.result.paper["table_vr"]["number"] == 5
    assert s.result.paper["table_e"]["number"] == 7
    s.update(h1_mm=4.5)
    assert s.result.paper == {}


def test_projectile_length_in_the_sketch():
    # 14.916 g steel (7850 kg/m^3) of 12.7 mm diameter: L = m / (rho pi r^2) = 15 mm
    g = AnalyticalState().result.geometry
    assert g["length_mm"] == pytest.approx(15.0, rel=1e-6)
    assert g["radius_mm"] == pytest.approx(6.35)


def test_csv_reads_back_as_the_library_records():
    s = AnalyticalState(n_curve=11)
    text = s.csv()
    rows = [ln.split(",") for ln in text.splitlines() if ln and not ln.startswith("#")]
    header, body = rows[0], rows[1:]
    assert header == ["model", "v0", *FIELDS]
    assert len(body) == 2 * 11
    want = evaluate("modified", paper_target(3.0, 7.0), paper_projectile(),
                    s.v0_grid()).records()
    got = [dict(zip(header, r, strict=True)) for r in body if r[0] == "modified"]
    for g, w in zip(got, want, strict=True):
        for key in ("v0", *FIELDS):
            assert float(g[key]) == pytest.approx(w[key], rel=1e-12, abs=1e-12)


def test_materials_from_the_library_reach_the_models():
    materials = pytest.importorskip("solver.materials")
    if "B4C" not in materials.material_names() or "Al7075-T6" not in materials.material_names():
        pytest.skip("the materials library lacks B4C / Al7075-T6")
    from solver.analytic import BackingLayer, CeramicLayer, Target

    s = AnalyticalState()
    s.update(ceramic="B4C", backing="Al7075-T6")
    c, b = materials.get_material("B4C"), materials.get_material("Al7075-T6")
    target = Target(ceramic=CeramicLayer(density=c.density, thickness=3e-3),
                    backing=BackingLayer(density=b.density, thickness=7e-3,
                                         uts=b.ultimate_strength, failure_strain=b.failure_strain))
    want = evaluate("modified", target, paper_projectile(), [675.0])
    assert s.result.readouts["modified"]["v_bl"] == pytest.approx(float(want.v_bl[0]), rel=1e-12)
    # the kept areal density follows the new densities: rho1 h1 + rho2 h2 (kg/m^2)
    assert s.areal_density == pytest.approx(c.density * 3e-3 + b.density * 7e-3)
    with pytest.raises(ValueError, match="ceramic must be one of"):
        s.update(ceramic="Unobtainium")


def test_backings_on_offer_have_the_models_data():
    from solver.materials import get_material, material_names

    offered = mc.backing_names()
    assert "OFHC-Cu" not in offered and "Armco-iron" not in offered  # NaN UTS / elongation
    for name in offered:
        props = mc.backing_properties(name)
        assert np.isfinite(props["uts"]) and np.isfinite(props["failure_strain"])
    usable = [n for n in material_names() if get_material(n).kind == "metal"
              and "4340" not in n and np.isfinite(get_material(n).ultimate_strength)
              and np.isfinite(get_material(n).failure_strain)]
    assert sorted(offered) == sorted(usable)
    with pytest.raises(ValueError, match="backing must be one of"):
        AnalyticalState(backing="OFHC-Cu")
