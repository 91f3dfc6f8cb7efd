"""Case loading, overrides, validation rules and the TOML round trip."""

import math
from pathlib import Path

import pytest

from solver import config
from solver.config import CaseError, load_case

CASES = Path(config.__file__).parent / "data" / "cases"


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_defaults_are_the_papers_case():
    c = load_case()
    assert c.projectile.diameter == pytest.approx(12.7e-3, rel=1e-15)
    assert c.projectile.length == pytest.approx(15e-3, rel=1e-15)
    assert c.projectile.v0 == 675.0
    assert c.projectile.nose == "flat"
    assert c.target.h1 + c.target.h2 == pytest.approx(10e-3, rel=1e-15)
    assert c.target.side == pytest.approx(0.1, rel=1e-15)
    # 1.3 x the default spacing, 0.75 mm (the coarsest converged one, docs/data/convergence.csv)
    assert c.resolution.h == pytest.approx(1.3 * 0.75e-3, rel=1e-15)


def test_example_file_is_the_default_case():
    c = load_case(CASES / "paper_3_7.toml")
    assert c.name == "paper_3_7"
    assert c == load_case().replace(name="paper_3_7")


def test_file_units_are_converted_to_si(tmp_path):
    p = write(tmp_path, "[target]\nceramic_mm = 6\nbacking_mm = 4\n[run]\nend_us = 80\n")
    c = load_case(p)
    assert c.target.h1 == pytest.approx(6e-3, rel=1e-15)
    assert c.target.h2 == pytest.approx(4e-3, rel=1e-15)
    assert c.run.end_time == pytest.approx(80e-6, rel=1e-15)


def test_flags_override_the_file(tmp_path):
    p = write(tmp_path, "[target]\nceramic_mm = 6\n[projectile]\nv0 = 500\n[run]\nquarter = true\n")
    c = load_case(p, {"ceramic_mm": 3.0, "v0": None, "quarter": False, "spacing_mm": 0.5,
                      "sph.alpha": 1.5})
    assert c.target.h1 == pytest.approx(3e-3)
    assert c.projectile.v0 == 500.0  # None: flag not given, file value kept
    assert c.run.quarter is False
    assert c.resolution.spacing == pytest.approx(0.5e-3)
    assert c.sph["alpha"] == 1.5


def test_toml_round_trip(tmp_path):
    c = load_case(None, {"ceramic_mm": 4.3, "backing_mm": 5.7, "v0": 866.0, "spacing_mm": 0.45,
                         "plate_mm": 37.5, "end_us": 123.4, "output_us": 0.7, "quarter": True,
                         "sph.cfl": 0.25, "sph.kernel": "wendland_c2",
                         "sph.use_correction": False})
    text = c.to_toml()
    back = load_case(write(tmp_path, text, name="case.toml"))
    assert back == c
    assert back.to_dict() == c.to_dict()
    assert back.target.h1 == c.target.h1 and back.run.end_time == c.run.end_time


@pytest.mark.parametrize(
    "text, field",
    [
        ("[target]\nceramic_mm = 0\n", "target.ceramic_mm"),
        ("[target]\nbacking_mm = -1\n", "target.backing_mm"),
        ("[projectile]\nv0 = 0\n", "projectile.v0"),
        ("[projectile]\nv0 = -675\n", "projectile.v0"),
        ("[projectile]\ndiameter_mm = -12.7\n", "projectile.diameter_mm"),
        ("[resolution]\nspacing_mm = 0\n", "resolution.spacing_mm"),
        ("[run]\nend_us = 0\n", "run.end_us"),
        ("[run]\noutput_us = 0\n", "run.output_us"),
        ("[projectile]\nnose = 'ogive'\n", "projectile.nose"),
        ("[projectile]\nv0 = 'fast'\n", "projectile.v0"),
        ("[run]\nquarter = 1\n", "run.quarter"),
        ("[target]\ncolour = 'red'\n", "target.colour"),
        ("[targets]\nceramic_mm = 3\n", "targets"),
    ],
)
def test_each_rule_names_its_field(tmp_path, text, field):
    with pytest.raises(CaseError) as err:
        load_case(write(tmp_path, text))
    assert err.value.field == field
    assert isinstance(err.value, ValueError)
    assert field.split(".")[-1] in str(err.value)


def test_unknown_key_says_which_and_where(tmp_path):
    p = write(tmp_path, "[target]\nceramic_thickness = 3\n", name="mine.toml")
    with pytest.raises(CaseError, match=r"unknown key 'ceramic_thickness' in \[target\] of .*mine"):
        load_case(p)


def test_unknown_override_is_refused():
    with pytest.raises(CaseError, match="unknown override 'ceramic_thickness'"):
        load_case(None, {"ceramic_thickness": 3})


def test_fewer_than_three_particles_across_a_layer():
    # 3 mm ceramic at 1.2 mm spacing: 2.5 particles across
    with pytest.raises(CaseError, match=r"2\.5 particles across the ceramic") as err:
        load_case(None, {"spacing_mm": 1.2})
    assert err.value.field == "target.ceramic_mm"
    with pytest.raises(CaseError) as err:
        load_case(None, {"ceramic_mm": 6, "backing_mm": 4, "spacing_mm": 1.5})
    assert err.value.field == "target.backing_mm"
    load_case(None, {"spacing_mm": 1.0})  # exactly 3 across: allowed


def test_projectile_that_misses_the_plate():
    # 12.7 mm projectile on a 14 mm plate at 1 mm spacing: the clamped band (2 h = 2.6 mm)
    # leaves a 4.4 mm free half-width, less than the 6.35 mm radius
    with pytest.raises(CaseError, match="misses the free plate") as err:
        load_case(None, {"plate_mm": 14, "spacing_mm": 1.0})
    assert err.value.field == "target.plate_mm"
    # 6.35 + 2.6 = 8.95 mm half-width is the smallest plate that holds it
    load_case(None, {"plate_mm": 17.95, "spacing_mm": 1.0})
    with pytest.raises(CaseError):
        load_case(None, {"plate_mm": 17.85, "spacing_mm": 1.0})


def test_absurd_particle_count_is_refused():
    # hand: (100 / 0.05)^2 * 10 / 0.05 = 8e8 particles in the plate alone
    with pytest.raises(CaseError, match="needs about 8") as err:
        load_case(None, {"spacing_mm": 0.05})
    assert err.value.field == "resolution.spacing_mm"
    assert config.estimated_particles(load_case(None, {"spacing_mm": 0.6})) < 6e5


def test_unknown_material(monkeypatch):
    monkeypatch.setattr(config, "known_materials", lambda: ("Steel4340", "SiC", "Al6061-T651"))
    with pytest.raises(CaseError, match="unknown material 'unobtainium'") as err:
        load_case(None, {"backing_material": "unobtainium"})
    assert err.value.field == "target.backing"
    load_case()


def test_real_material_names_know_the_defaults():
    names = config.known_materials()
    if names is None:
        pytest.skip("solver.materials not available yet")
    c = load_case()
    for name in (c.projectile.material, c.target.ceramic, c.target.backing):
        assert name in names


def test_impact_speed_range():
    assert load_case(None, {"v0": config.MAX_V0}).projectile.v0 == 5000.0
    for v0 in (5000.5, 1e9):
        with pytest.raises(CaseError, match="hypervelocity") as err:
            load_case(None, {"v0": v0})
        assert err.value.field == "projectile.v0"


def test_case_file_not_utf8_or_unreadable_names_the_path(tmp_path):
    p = tmp_path / "utf16.toml"
    p.write_bytes("[run]\nend_us = 5\n".encode("utf-16"))
    with pytest.raises(CaseError, match="not UTF-8") as err:
        load_case(p)
    assert err.value.field == "case" and str(p) in str(err.value)
    with pytest.raises(CaseError, match="cannot read") as err:
        load_case(tmp_path)  # a folder
    assert str(tmp_path) in str(err.value)


def test_bad_toml_and_missing_file(tmp_path):
    with pytest.raises(CaseError, match="not valid TOML"):
        load_case(write(tmp_path, "[target\n"))
    with pytest.raises(CaseError, match="no such case file"):
        load_case(tmp_path / "absent.toml")


def test_case_is_frozen():
    c = load_case()
    with pytest.raises(AttributeError):
        c.projectile.v0 = 1.0
    with pytest.raises(TypeError):
        c.sph["x"] = 1


def test_edge_rounding_keeps_si_values():
    c = load_case(None, {"spacing_mm": 1 / 3, "ceramic_mm": 3.0})
    d = c.to_dict()
    assert math.isclose(d["resolution"]["spacing_mm"], 1 / 3, rel_tol=1e-11)


def test_sph_table_is_checked_against_the_core():
    if config.sph_parameter_names() is None:
        pytest.skip("solver.sph not available yet")
    c = load_case(None, {"sph.alpha": 0.5, "h_factor": 1.5})
    prm = config.sph_parameters(c)
    assert prm.alpha == 0.5 and prm.h_factor == 1.5  # h_factor comes from [resolution]
    with pytest.raises(CaseError) as err:
        load_case(None, {"sph.alpah": 0.5})
    assert err.value.field == "sph.alpah"
    with pytest.raises(CaseError):
        load_case(None, {"sph.alpha": -1.0})


def test_a_material_file_stands_for_a_library_name(tmp_path, monkeypatch):
    """A ``.toml`` material file (a library base, changed where it says) is a material of the
    case; the particles get its density: 8000 kg/m^3 * pi (6.35 mm)^2 * 15 mm = 15.201 g."""
    import math

    from solver.geometry import build_particles

    monkeypatch.chdir(tmp_path)
    (tmp_path / "heavy.toml").write_text(
        'name = "Steel4340-heavy"\nbase = "Steel4340"\ndensity = 8000.0\nsource = "a test"\n')
    c = load_case(None, {"projectile_material": "heavy.toml", "spacing_mm": 1.0})
    assert c.projectile.material == "heavy.toml"
    m_hand = 8000.0 * math.pi * 6.35e-3**2 * 15e-3
    assert m_hand == pytest.approx(15.201e-3, rel=1e-4)
    assert build_particles(c).projectile_mass() == pytest.approx(m_hand, rel=1e-9)
    # a missing or bad file is refused before anything runs, naming the field and the file
    with pytest.raises(CaseError, match="material file 'nowhere.toml'") as err:
        load_case(None, {"backing_material": "nowhere.toml"})
    assert err.value.field == "target.backing"
    (tmp_path / "bad.toml").write_text('name = "X"\nbase = "Steel4340"\nsource = "s"\n'
                                       'youngs_modulus = -1.0\n')
    with pytest.raises(CaseError, match="material file 'bad.toml'.*youngs_modulus"):
        load_case(None, {"ceramic_material": "bad.toml"})
