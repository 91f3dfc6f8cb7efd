"""Scenes off-screen: scalar bars, views (section, back face, oblique), mirroring, spheres."""

import io

import numpy as np
import pytest
import pyvista as pv
from _runfiles import lattice, write_run
from PIL import Image

from explorer.data import SnapshotCache, material_names
from explorer.render import RunRenderer
from explorer.scenes import (
    ParticleScene,
    ViewGeometry,
    axes_spec,
    build_frame,
    colour_range,
    field_style,
    nice_ticks,
    rounded_bounds,
    view_mask,
    view_note,
)
from solver.io import RunWriter, open_run

pv.OFF_SCREEN = True
DX = 1e-3  # the test lattice's spacing (m)
NAMES = {0: "Steel4340 (projectile)", 1: "SiC (ceramic)", 2: "Al6061-T651 (backing)"}


def damage_frame(view="section", quarter=False, hidden=(), x=None, mat=None):
    if x is None:
        x, mat, _ = lattice()
    r = np.hypot(x[:, 0], x[:, 1])
    damage = np.where((mat == 1) & (r < 4e-3), 1.0, 0.0)
    geometry = ViewGeometry(spacing=DX, quarter=quarter, ceramic_back_z=-3e-3)
    return build_frame(x, damage, mat, "damage (-)", view, geometry, materials=NAMES,
                       hidden=hidden, caption="test")


def test_section_keeps_the_particles_next_to_the_plane_through_the_impact_axis():
    x, mat, _ = lattice()
    frame = damage_frame("section")
    # by hand: the layers y = -0.5 and +0.5 mm; per layer 20 x 10 target particles
    # (20 mm plate, 10 mm thick) and 12 x 15 projectile ones (|x| <= 5.5 mm inside r = 6.35 mm)
    assert len(frame.points) == 2 * (20 * 10 + 12 * 15) == 760
    assert np.all(np.abs(frame.points[:, 1]) < 1.0)              # mm
    assert np.allclose(np.sort(np.unique(np.round(frame.points[:, 1], 6))), [-0.5, 0.5])
    assert frame.spacing_mm == pytest.approx(1.0)


def test_quarter_model_section_is_mirrored_about_x0():
    x, mat, _ = lattice()
    quarter = (x[:, 0] > 0) & (x[:, 1] > 0)
    frame = damage_frame("section", quarter=True, x=x[quarter], mat=mat[quarter])
    # the layer y = 0.5 mm, x > 0: 10 x 10 target + 6 x 15 projectile particles, and images
    assert len(frame.points) == 2 * (10 * 10 + 6 * 15)
    left = frame.points[frame.points[:, 0] < 0]
    right = frame.points[frame.points[:, 0] > 0]
    assert np.allclose(np.sort(-left[:, 0]), np.sort(right[:, 0]))
    assert "mirrored about x = 0" in view_note("section", quarter=True)


def test_back_face_view_is_the_ceramics_last_layer():
    x, mat, _ = lattice()
    frame = damage_frame("back")
    # the ceramic layers z = -0.5, -1.5, -2.5 mm; the last one above z = -h1 = -3 mm
    assert len(frame.points) == 20 * 20
    assert np.allclose(frame.points[:, 2], -2.5)
    assert frame.materials == {1: NAMES[1]}
    # judged by the reference positions: a bulged back face still counts
    moved = x.copy()
    moved[mat == 1, 2] -= 0.8e-3
    geometry = ViewGeometry(spacing=DX, ceramic_back_z=-3e-3)
    keep = view_mask("back", moved, mat, geometry, x_reference=x)
    assert keep.sum() == 400


def test_oblique_view_cuts_a_full_model_and_hidden_materials_go():
    x, mat, _ = lattice()
    assert len(damage_frame("oblique").points) == int(np.sum(x[:, 1] <= 0))
    frame = damage_frame("oblique", hidden=[0])
    assert len(frame.points) == int(np.sum((x[:, 1] <= 0) & (mat != 0)))
    assert set(frame.materials) == {1, 2}
    quarter = damage_frame("oblique", quarter=True)
    assert len(quarter.points) == len(x)                          # open on its own planes


def test_damage_scene_has_its_scalar_bar_with_fixed_range_and_spheres_of_the_spacing():
    scene = ParticleScene(window_size=(400, 300))
    frame = damage_frame("section")
    scene.show(frame)
    bars = scene.plotter.scalar_bars
    assert list(bars.keys()) == ["damage (-)"]
    assert bars["damage (-)"].GetLookupTable().GetRange() == (0.0, 1.0)
    assert scene.actor.GetMapper().GetScalarRange() == (0.0, 1.0)
    assert scene.sphere_diameter == pytest.approx(1.0)            # mm: the spacing
    assert scene.actor.GetMapper().IsA("vtkPointGaussianMapper")
    scene.set_interactive(True)
    assert scene.actor.GetMapper().IsA("vtkGlyph3DMapper")
    assert scene.glyph_diameter == pytest.approx(1.0)
    # the section's camera looks along +y, z up
    cam = scene.camera_state()
    direction = np.subtract(cam["focalPoint"], cam["position"])
    assert direction / np.linalg.norm(direction) == pytest.approx([0.0, 1.0, 0.0], abs=1e-9)
    assert cam["viewUp"] == pytest.approx([0.0, 0.0, 1.0])
    scene.close()


def test_rendered_png_shows_the_scalar_bar_and_the_damaged_cone():
    scene = ParticleScene(window_size=(600, 400))
    scene.show(damage_frame("section"))
    image = np.asarray(Image.open(io.BytesIO(scene.png())).convert("RGB")).astype(int)
    assert image.shape == (400, 600, 3)
    # the scalar bar: a vertical strip near the right edge, plasma's yellow (1) at the top and
    # dark blue (0) at the bottom
    strip = image[int(0.25 * 400):int(0.88 * 400), int(0.88 * 600) + 8]
    yellow = (strip[:, 0] > 200) & (strip[:, 1] > 200) & (strip[:, 2] < 100)
    blue = (strip[:, 0] < 60) & (strip[:, 2] > 100)
    assert yellow[: len(strip) // 4].any() and blue[-len(strip) // 4:].any()
    # the particles: damaged (yellow) spheres in the middle of the picture
    centre = image[100:300, 150:450]
    assert np.sum((centre[..., 0] > 200) & (centre[..., 1] > 180) & (centre[..., 2] < 100)) > 200
    scene.close()


def test_material_field_is_categorical_with_names():
    x, mat, _ = lattice()
    geometry = ViewGeometry(spacing=DX)
    frame = build_frame(x, mat, mat, "material", "section", geometry, materials=NAMES)
    assert frame.clim == (-0.5, 2.5)
    scene = ParticleScene(window_size=(400, 300))
    scene.show(frame)
    lut = scene.plotter.scalar_bars["material"].GetLookupTable()
    assert lut.GetNumberOfTableValues() == 3
    assert {lut.GetAnnotatedValue(i).ToInt(): lut.GetAnnotation(i)
            for i in range(lut.GetNumberOfAnnotatedValues())} == NAMES
    scene.close()


def test_field_change_replaces_the_scalar_bar_and_a_new_snapshot_updates_in_place():
    x, mat, _ = lattice()
    geometry = ViewGeometry(spacing=DX)
    scene = ParticleScene(window_size=(300, 200))
    scene.show(damage_frame("section"))
    actor, cloud = scene.actor, scene.cloud
    speed = np.full(len(x), 5.0)
    speed[mat == 0] = 675.0
    scene.show(build_frame(x, speed, mat, "speed (m/s)", "section", geometry))
    assert list(scene.plotter.scalar_bars.keys()) == ["speed (m/s)"]
    assert scene.plotter.scalar_bars["speed (m/s)"].GetLookupTable().GetRange() == (5.0, 675.0)
    assert scene.actor is actor and scene.cloud is cloud          # the same actor, new arrays
    assert cloud.point_data.keys() == ["speed (m/s)"]
    scene.close()


def test_colour_range_and_ticks():
    assert colour_range(field_style("damage (-)"), np.array([0.2, 0.3])) == (0.0, 1.0)
    assert colour_range(field_style("pressure (MPa)"), np.array([3.0, -1.0])) == (-1.0, 3.0)
    assert colour_range(field_style("material"), np.array([0, 2]), NAMES) == (-0.5, 2.5)
    assert nice_ticks(-7.3, 21.0) == [0.0, 10.0, 20.0]
    assert nice_ticks(-20.0, 20.0) == [-20.0, -10.0, 0.0, 10.0, 20.0]
    bounds, counts = rounded_bounds((-19.5, 19.5, 0.0, 19.5, -31.9, 17.2))
    assert bounds == (-20.0, 20.0, 0.0, 20.0, -40.0, 20.0) and counts == (5, 5, 4)
    spec = axes_spec(bounds, "section")
    assert spec["xticker"]["labels"][-1] == "20 mm (x)"
    assert spec["yticker"]["labels"] == [""]                      # seen end-on


def test_material_names_from_the_stored_case():
    case = {"projectile": {"material": "Steel4340"}, "target": {"ceramic": "SiC",
                                                                "backing": "Al6061-T651"}}
    assert material_names(case) == NAMES
    assert material_names({}) == {0: "projectile", 1: "ceramic", 2: "backing"}


def test_snapshot_cache_serves_repeats_and_drops_the_oldest(tmp_path):
    run = open_run(write_run(tmp_path / "a.h5", n_snapshots=3))
    cache = SnapshotCache()
    first = cache.read(run, 0, ["x", "damage"])
    again = cache.read(run, 0, ["x", "damage"])
    assert again["x"] is first["x"] and (cache.hits, cache.misses) == (2, 2)
    assert not first["x"].flags.writeable
    np.testing.assert_array_equal(cache.read(run, -1, ["x"])["x"],
                                  run.read_snapshot(2, ["x"])["x"])
    small = SnapshotCache(max_bytes=first["x"].nbytes + 10)
    small.read(run, 0, ["x"])
    small.read(run, 1, ["x"])                                     # pushes snapshot 0 out
    small.read(run, 0, ["x"])
    assert small.misses == 3 and small.nbytes <= small.max_bytes


def test_renderer_reads_geometry_and_matches_reference_positions_by_id(tmp_path):
    x, mat, _ = lattice()
    ids = np.arange(len(x))
    w = RunWriter(tmp_path / "q.h5", overwrite=True)
    w.write_metadata({"resolution": {"spacing_mm": 1.0}, "run": {"quarter": True},
                      "target": {"ceramic_mm": 3.0, "backing_mm": 7.0, "ceramic": "SiC"}}, {})
    w.write_snapshot(0.0, 0, {"x": x, "mat": mat, "id": ids, "damage": np.zeros(len(x))})
    order = np.random.default_rng(1).permutation(len(x))          # a later, shuffled snapshot
    moved = x.copy()
    moved[:, 2] -= 0.7e-3
    w.write_snapshot(1e-6, 1, {"x": moved[order], "mat": mat[order], "id": ids[order],
                               "damage": np.zeros(len(x))})
    w.finish({})
    renderer = RunRenderer(open_run(tmp_path / "q.h5"), cache=SnapshotCache())
    assert renderer.geometry == ViewGeometry(spacing=1e-3, quarter=True, ceramic_back_z=-3e-3)
    assert renderer.materials[1] == "SiC (ceramic)"
    np.testing.assert_array_equal(renderer.reference_positions(1), x[order])
    assert renderer.nearest(0.8) == 1
    back = renderer.frame(1, "damage (-)", "back")
    assert len(back.points) == 4 * 400                            # mirrored twice
