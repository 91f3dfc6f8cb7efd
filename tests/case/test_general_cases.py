"""General cases: layer stacks, noses, obliquity and yaw, free edges, the anvil (issue 12)."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

from solver import noses
from solver.config import CaseError, LayerSpec, TargetSpec, case_from_tables, load_case
from solver.geometry import PROJECTILE, TARGET, build_particles, layer_planes

DENS = {"Steel4340": 7850.0, "SiC": 3215.0, "Al6061-T651": 2703.0, "Al6061-T6-JC1985": 2703.0,
        "Steel4340-JC1985": 7850.0, "B4C": 2510.0}
BASE = {"plate_mm": 20.0, "spacing_mm": 1.0}
TWO = [{"material": "SiC", "thickness_mm": 3.0}, {"material": "Al6061-T651", "thickness_mm": 7.0}]


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def same_particles(a, b):
    for name in ("position", "velocity", "volume", "mass", "density", "material", "body",
                 "fixed"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.materials == b.materials and a.plate_side == b.plate_side


# --- the target stack -------------------------------------------------------------------------


@pytest.mark.parametrize("quarter", [False, True])
def test_shorthand_and_explicit_layers_give_identical_particles(quarter):
    short = load_case(None, {**BASE, "quarter": quarter, "spacing_mm": 0.9, "plate_mm": 18})
    explicit = load_case(None, {**BASE, "quarter": quarter, "spacing_mm": 0.9, "plate_mm": 18,
                                "layers": TWO})
    assert short.target.stack == explicit.target.stack
    assert short.target.thickness == explicit.target.thickness == pytest.approx(10e-3)
    assert explicit.target.ceramic is None and explicit.target.h1 is None
    same_particles(build_particles(short, DENS), build_particles(explicit, DENS))


def test_layers_in_a_file(tmp_path):
    text = """
[target]
plate_mm = 20.0
edge = "free"

[[target.layers]]
material = "B4C"
thickness_mm = 4.0

[[target.layers]]
material = "Al6061-T651"
thickness_mm = 3.0
bonded = false

[[target.layers]]
material = "Al6061-T651"
thickness_mm = 5.0

[resolution]
spacing_mm = 1.0
"""
    c = load_case(write(tmp_path, text))
    assert c.target.stack == (LayerSpec("B4C", 4e-3), LayerSpec("Al6061-T651", 3e-3, False),
                              LayerSpec("Al6061-T651", 5e-3, True))
    ps = build_particles(c, DENS)
    # slots: 0 projectile, 1..3 the layers in order; bodies: 1 (B4C), 2 (the aluminium in
    # contact with it and the one bonded below)
    assert ps.materials == ("Steel4340", "B4C", "Al6061-T651", "Al6061-T651")
    for k, planes in ((1, 4), (2, 3), (3, 5)):
        z = ps.position[ps.material == k, 2]
        assert np.unique(np.round(z, 12)).size == planes
        assert z.size == 20 * 20 * planes
    assert set(ps.body[ps.material == 1]) == {TARGET}
    assert set(ps.body[ps.material == 2]) == set(ps.body[ps.material == 3]) == {2}
    # interfaces between planes: layer 2 spans -4..-7 mm, layer 3 -7..-12 mm
    z2, z3 = ps.position[ps.material == 2, 2], ps.position[ps.material == 3, 2]
    assert z2.max() == pytest.approx(-4.5e-3) and z2.min() == pytest.approx(-6.5e-3)
    assert z3.max() == pytest.approx(-7.5e-3) and z3.min() == pytest.approx(-11.5e-3)
    # masses: rho side^2 h per layer; a free edge holds nothing
    side = ps.plate_side
    assert ps.mass[ps.material == 1].sum() == pytest.approx(2510.0 * side**2 * 4e-3, rel=1e-12)
    assert ps.mass[ps.material == 3].sum() == pytest.approx(2703.0 * side**2 * 5e-3, rel=1e-12)
    assert not ps.fixed.any()
    counts = ps.counts()
    assert counts["layer_1"] == 1600 and counts["layer_3"] == 2000 and "ceramic" not in counts
    assert c.target.thickness == pytest.approx(12e-3)
    assert set(layer_planes(c)) == {"projectile", "layer_1", "layer_2", "layer_3"}


def test_one_layer_plate_and_its_round_trip(tmp_path):
    c = load_case(None, {**BASE, "layers": [{"material": "Al6061-T651", "thickness_mm": 6}]})
    ps = build_particles(c, DENS)
    assert ps.materials == ("Steel4340", "Al6061-T651") and ps.n_layers == 1
    assert np.all(ps.position[ps.body == TARGET, 2] < 0) and ps.fixed.any()
    back = load_case(write(tmp_path, c.to_toml(), name="case.toml"))
    assert back == c and back.to_dict() == c.to_dict()
    # and as the JSON a run file stores
    assert case_from_tables(json.loads(json.dumps(c.to_dict()))) == c


def test_old_case_tables_read_as_before():
    # a run file written before the general cases: no kind, edge, angles or layers
    old = {"projectile": {"material": "Steel4340", "diameter_mm": 12.7, "length_mm": 15.0,
                          "nose": "flat", "v0": 675.0},
           "target": {"ceramic": "SiC", "ceramic_mm": 3.0, "backing": "Al6061-T651",
                      "backing_mm": 7.0, "plate_mm": 100.0},
           "resolution": {"spacing_mm": 1.0, "h_factor": 1.3},
           "run": {"end_us": 100.0, "output_us": 2.0, "quarter": False,
                   "stop_when_settled": True}, "sph": {}}
    assert case_from_tables(old) == load_case(None, {"spacing_mm": 1.0})


@pytest.mark.parametrize(
    "text, field",
    [
        ("[target]\nceramic_mm = 3\n[[target.layers]]\nmaterial = 'SiC'\nthickness_mm = 3\n",
         "target.ceramic_mm"),
        ("[target]\nbacking = 'SiC'\n[[target.layers]]\nmaterial = 'SiC'\nthickness_mm = 3\n",
         "target.backing"),
        ("[[target.layers]]\nmaterial = 'SiC'\nthickness_mm = 3\nbonded = false\n",
         "target.layers[1].bonded"),
        ("[[target.layers]]\nmaterial = 'SiC'\nthickness_mm = 3\n[[target.layers]]\n"
         "material = 'SiC'\nthickness_mm = 0.5\n", "target.layers[2].thickness_mm"),
        ("[[target.layers]]\nmaterial = 'SiC'\nthickness_mm = -3\n",
         "target.layers[1].thickness_mm"),
        ("[[target.layers]]\nmaterial = 'Unobtainium'\nthickness_mm = 3\n",
         "target.layers[1].material"),
        ("[[target.layers]]\nmaterial = 'SiC'\n", "target.layers[1].thickness_mm"),
        ("[[target.layers]]\nmaterial = 'SiC'\nthickness_mm = 3\ncolour = 1\n",
         "target.layers[1].colour"),
        ("[target]\nedge = 'glued'\n", "target.edge"),
        ("[target]\nkind = 'wall'\n", "target.kind"),
        ("[target]\nwall = 'push'\n", "target.wall"),
        ("[target]\nkind = 'anvil'\nplate_mm = 20\n", "target.plate_mm"),
        ("[target]\nkind = 'anvil'\nceramic_mm = 3\n", "target.ceramic_mm"),
        ("[target]\nkind = 'anvil'\nwall = 'sticky'\n", "target.wall"),
    ],
)
def test_target_rules_name_their_field(tmp_path, text, field):
    with pytest.raises(CaseError) as err:
        load_case(write(tmp_path, text + "[resolution]\nspacing_mm = 1.0\n"))
    assert err.value.field == field


def test_mixing_by_a_flag_is_refused(tmp_path):
    p = write(tmp_path, "[[target.layers]]\nmaterial = 'SiC'\nthickness_mm = 6\n")
    assert load_case(p).target.thickness == pytest.approx(6e-3)
    with pytest.raises(CaseError, match="mixed") as err:
        load_case(p, {"ceramic_mm": 3.0})
    assert err.value.field == "target.ceramic_mm"


def test_target_objects_are_checked_too():
    from solver.config import Case, validate

    with pytest.raises(CaseError) as err:  # both forms at once, built in code
        validate(Case(target=TargetSpec(layers=(LayerSpec("SiC", 3e-3),))))
    assert err.value.field == "target.ceramic"
    ok = Case(target=TargetSpec.layered([LayerSpec("SiC", 3e-3)]))
    assert validate(ok) is ok
    with pytest.raises(CaseError) as err:
        validate(Case(target=TargetSpec(kind="anvil")))
    assert err.value.field == "target.kind"


# --- noses ------------------------------------------------------------------------------------


def test_nose_closed_forms_against_quadrature():
    r = 6.35e-3
    # hemisphere 2/3 pi r^3 and cone pi r^2 l / 3, by hand
    assert noses.nose_volume("hemispherical", r) == pytest.approx(2 / 3 * math.pi * r**3)
    alpha = math.radians(30.0)
    l_cone = r / math.tan(alpha)  # 10.999 mm
    assert noses.nose_length("conical", r, half_angle=alpha) == pytest.approx(10.9985e-3,
                                                                              rel=1e-4)
    assert noses.nose_volume("conical", r, half_angle=alpha) == pytest.approx(
        math.pi * r**2 * l_cone / 3)
    # tangent ogive, CRH 3: R = 6 d = 76.2 mm, l = sqrt(2 R r - r^2) = sqrt(11) r = 21.06 mm
    big = 3.0 * 2 * r
    l_og = math.sqrt(2 * big * r - r * r)
    assert noses.nose_length("ogive", r, crh=3.0) == pytest.approx(math.sqrt(11) * r)

    def arc(s):  # the arc of radius R centred r - R off the axis, level with the nose's end
        return math.sqrt(big**2 - (l_og - s) ** 2) - (big - r)

    v_quad = quad(lambda s: math.pi * arc(s) ** 2, 0.0, l_og, epsabs=0, epsrel=1e-12)[0]
    assert noses.nose_volume("ogive", r, crh=3.0) == pytest.approx(v_quad, rel=1e-10)
    assert arc(0.0) == pytest.approx(0.0, abs=1e-12) and arc(l_og) == pytest.approx(r)
    # CRH 1/2 is the hemisphere
    assert noses.nose_volume("ogive", r, crh=0.5) == pytest.approx(
        noses.nose_volume("hemispherical", r), rel=1e-12)
    for nose, kw in (("hemispherical", {}), ("ogive", {"crh": 3.0}),
                     ("conical", {"half_angle": alpha})):
        length = noses.nose_length(nose, r, **kw)
        v = quad(lambda s, n=nose, k=kw: math.pi * noses.nose_radius(n, r, s, **k) ** 2,
                 0.0, length, epsabs=0, epsrel=1e-12)[0]
        assert noses.nose_volume(nose, r, **kw) == pytest.approx(v, rel=1e-9)


@pytest.mark.parametrize(
    "nose, extra, v_nose",
    [
        # whole body: pi r^2 (L - l_n) + V_nose, L = 30 mm, r = 6.35 mm
        ("hemispherical", {}, 2 / 3 * math.pi * 6.35e-3**3),
        ("ogive", {"nose_crh": 3.0}, None),
        ("conical", {"nose_half_angle_deg": 45.0}, math.pi * 6.35e-3**3 / 3),  # l_n = r
    ],
)
@pytest.mark.parametrize("quarter", [False, True])
def test_nose_lattice_mass_is_the_exact_bodys(nose, extra, v_nose, quarter):
    c = load_case(None, {**BASE, "plate_mm": 30.0, "spacing_mm": 0.5, "length_mm": 30.0,
                         "nose": nose, "quarter": quarter, **extra})
    r, p = 6.35e-3, c.projectile
    if v_nose is None:
        v_nose = noses.nose_volume("ogive", r, crh=3.0)
    volume = math.pi * r * r * (30e-3 - p.nose_length) + v_nose
    assert p.volume == pytest.approx(volume, rel=1e-12)
    ps = build_particles(c, DENS)
    assert ps.projectile_mass() == pytest.approx(7850.0 * volume, rel=1e-12)
    assert abs(ps.projectile_volume_factor - 1) < 0.05
    # every kept particle lies inside the body of revolution
    x = ps.position[ps.body == PROJECTILE]
    s = x[:, 2] - 0.5e-3  # behind the tip (a gap of one spacing)
    y = np.array([noses.nose_radius(p.nose, r, v, p.nose_crh, p.nose_half_angle) for v in s])
    nose_part = s < p.nose_length
    assert np.all(np.hypot(x[nose_part, 0], x[nose_part, 1]) <= y[nose_part] + 1e-15)
    assert nose_part.any() and (~nose_part).any()
    # the flat cylinder behind the nose is today's lattice
    flat = build_particles(load_case(None, {**BASE, "plate_mm": 30.0, "spacing_mm": 0.5,
                                            "length_mm": 30.0, "quarter": quarter}), DENS)
    xf = flat.position[flat.body == PROJECTILE]
    behind = xf[:, 2] - 0.5e-3 >= p.nose_length
    assert np.array_equal(np.sort(x[~nose_part], axis=0), np.sort(xf[behind], axis=0))


@pytest.mark.parametrize(
    "extra, field",
    [
        ({"nose": "ogive"}, "projectile.nose"),  # no CRH
        ({"nose": "ogive", "nose_crh": 0.4}, "projectile.nose_crh"),
        ({"nose_crh": 2.0}, "projectile.nose_crh"),  # a flat nose has none
        ({"nose": "conical"}, "projectile.nose"),
        ({"nose": "conical", "nose_half_angle_deg": 0.0}, "projectile.nose_half_angle_deg"),
        ({"nose": "conical", "nose_half_angle_deg": 90.0}, "projectile.nose_half_angle_deg"),
        ({"nose": "ogive", "nose_crh": 1.0, "nose_half_angle_deg": 20.0},
         "projectile.nose_half_angle_deg"),
        ({"nose": "ogive", "nose_crh": 3.0}, "projectile.length_mm"),  # 21 mm nose, 15 mm body
        ({"nose": "pointy"}, "projectile.nose"),
    ],
)
def test_bad_nose_parameters_are_refused(extra, field):
    with pytest.raises(CaseError) as err:
        load_case(None, {**BASE, **extra})
    assert err.value.field == field


# --- obliquity and yaw ------------------------------------------------------------------------


@pytest.mark.parametrize("key", ["obliquity_deg", "yaw_deg"])
def test_angles_need_the_full_model(key):
    with pytest.raises(CaseError, match="full model") as err:
        load_case(None, {**BASE, key: 10.0, "quarter": True})
    assert err.value.field == f"projectile.{key}"
    load_case(None, {**BASE, "plate_mm": 40.0, key: 10.0})


@pytest.mark.parametrize("extra, field", [({"obliquity_deg": -5.0}, "projectile.obliquity_deg"),
                                          ({"obliquity_deg": 90.0}, "projectile.obliquity_deg"),
                                          ({"yaw_deg": 95.0}, "projectile.yaw_deg"),
                                          ({"obliquity_deg": 60.0, "yaw_deg": 40.0},
                                           "projectile.yaw_deg"),
                                          ({"obliquity_deg": 30.0}, "target.plate_mm")])
def test_bad_angles_are_refused(extra, field):
    with pytest.raises(CaseError) as err:
        load_case(None, {**BASE, **extra})
    assert err.value.field == field


def test_oblique_and_yawed_projectile():
    # 20 deg obliquity, 10 deg yaw: flight path 20 deg from -z, axis 30 deg from -z
    c = load_case(None, {**BASE, "plate_mm": 60.0, "obliquity_deg": 20.0, "yaw_deg": 10.0,
                         "v0": 500.0})
    upright = build_particles(load_case(None, {**BASE, "plate_mm": 60.0, "v0": 500.0}), DENS)
    ps = build_particles(c, DENS)
    proj = ps.body == PROJECTILE
    v = ps.velocity[proj]
    th = math.radians(20.0)
    assert np.allclose(v, [500.0 * math.sin(th), 0.0, -500.0 * math.cos(th)], rtol=0, atol=1e-9)
    assert ps.projectile_mass() == pytest.approx(upright.projectile_mass(), rel=1e-12)
    x = ps.position[proj]
    assert x[:, 2].min() == pytest.approx(upright.position[upright.body == PROJECTILE, 2].min())
    # the axis: the principal direction of the particles, 30 deg from z, tail towards -x
    centred = x - x.mean(axis=0)
    w, vec = np.linalg.eigh(centred.T @ centred)
    axis = vec[:, np.argmax(w)] * np.sign(vec[2, np.argmax(w)])
    assert axis @ [-math.sin(math.radians(30.0)), 0.0, math.cos(math.radians(30.0))] == \
        pytest.approx(1.0, abs=1e-6)
    same = ps.body != PROJECTILE
    assert np.array_equal(ps.position[same], upright.position[upright.body != PROJECTILE])


# --- the anvil --------------------------------------------------------------------------------


def test_anvil_case_has_no_target_particles(tmp_path):
    c = load_case(write(tmp_path, "[target]\nkind = 'anvil'\n[projectile]\ndiameter_mm = 7.62\n"
                                  "length_mm = 25.4\n[resolution]\nspacing_mm = 1.0\n"))
    assert c.target.is_anvil and c.target.wall == "push" and c.target.stack == ()
    assert c.target.side is None and c.target.edge is None and c.target.thickness == 0.0
    ps = build_particles(c, DENS)
    assert np.all(ps.body == PROJECTILE) and not ps.fixed.any() and ps.plate_side == 0.0
    assert ps.materials == ("Steel4340",) and ps.n_layers == 0
    back = load_case(write(tmp_path, c.to_toml(), name="back.toml"))
    assert back == c.replace(name="back")
    assert "plate_mm" not in c.to_dict()["target"]


# --- the run command's flags ------------------------------------------------------------------


def test_run_flags_express_the_general_case(capsys):
    import tomllib

    from solver.cli import main

    rc = main(["run", "--layer", "SiC:3", "--layer", "Al6061-T651:7:contact", "--nose", "ogive",
               "--nose-crh", "2", "--length-mm", "30", "--edge", "free", "--obliquity-deg", "5",
               "--yaw-deg", "-2", "--print-case"])
    assert rc == 0
    tables = tomllib.loads(capsys.readouterr().out)
    assert tables["target"]["layers"] == [
        {"material": "SiC", "thickness_mm": 3.0, "bonded": True},
        {"material": "Al6061-T651", "thickness_mm": 7.0, "bonded": False}]
    assert "ceramic_mm" not in tables["target"] and tables["target"]["edge"] == "free"
    assert tables["projectile"]["nose"] == "ogive" and tables["projectile"]["nose_crh"] == 2.0
    assert tables["projectile"]["obliquity_deg"] == 5.0 and tables["projectile"]["yaw_deg"] == -2.0
    # the paper's shorthand flags still give the paper's case
    assert main(["run", "--ceramic-mm", "3", "--backing-mm", "7", "--print-case"]) == 0
    assert tomllib.loads(capsys.readouterr().out)["target"]["ceramic_mm"] == 3.0


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--layer", "SiC:3", "--ceramic-mm", "4"], "target.ceramic_mm: the two-layer shorthand"),
        (["--obliquity-deg", "10", "--quarter"], "projectile.obliquity_deg: 10 deg breaks"),
        (["--nose", "conical"], "projectile.nose: a conical nose needs"),
        (["--layer", "SiC"], "argument --layer: expected MATERIAL:THICKNESS_MM"),
        (["--layer", "SiC:3:glued"], "argument --layer: a layer is 'bonded'"),
        (["--layer", "SiC:3", "--layer", "Al6061-T651:7:contact", "--layer", "SiC:0.4",
          "--spacing-mm", "1"], "target.layers[3].thickness_mm: only 0.4 particles"),
    ],
)
def test_run_flags_bad_input_one_line_exit_2(capsys, argv, words):
    from solver.cli import main

    try:
        rc = main(["run", *argv, "--print-case"])
    except SystemExit as exc:
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and err.startswith("error")
    assert words in err


def test_shipped_example_cases_load():
    from pathlib import Path

    from solver import config

    cases = Path(config.__file__).parent / "data" / "cases"
    general = load_case(cases / "general.toml")
    assert general.projectile.nose == "ogive" and len(general.target.stack) == 3
    assert [la.bonded for la in general.target.stack] == [True, False, True]
    ps = build_particles(general)
    assert set(np.unique(ps.body)) == {PROJECTILE, 1, 2}
    taylor = load_case(cases / "taylor_4340_208.toml")
    from solver.validation.taylor_run import taylor_case

    built = taylor_case("Steel4340-JC1985", 208.0, 25.4, 7.62, quarter=True)
    assert taylor.projectile == built.projectile and taylor.target == built.target
    assert taylor.resolution == built.resolution
