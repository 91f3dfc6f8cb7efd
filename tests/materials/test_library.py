"""Parameter sets: validation at construction, the library, TOML files and packing."""

import dataclasses
import math

import numpy as np
import pytest

from solver.materials import (
    JohnsonCookFailure,
    JohnsonCookStrength,
    JohnsonHolmquist2,
    Material,
    MieGruneisen,
    builtin_library,
    get_material,
    load_material_toml,
    material_names,
    pack_materials,
)
from solver.materials import slots as sl
from solver.materials.pack import NO_CAP

REQUIRED = ["SiC", "Al6061-T651", "Steel4340", "Al6061-T6-JC1985", "Steel4340-JC1985", "Al2O3",
            "B4C", "Al7075-T6", "Al5083-H116"]


def test_library_has_the_named_sets_with_sources():
    names = material_names()
    for n in REQUIRED:
        assert n in names
        m = get_material(n)
        assert m.name == n and len(m.source) > 80
        assert m.kind == ("ceramic" if n in ("SiC", "Al2O3", "B4C") else "metal")


def test_lookup_ignores_case_and_separators():
    assert get_material("sic") is get_material("SiC")
    assert get_material("steel_4340") is get_material("Steel4340")
    assert get_material("al_6061_t651") is get_material("Al6061-T651")
    with pytest.raises(ValueError,
                       match="known: SiC, SiC-paper-table1, SiC-PHEL-derived, Al6061-T651"):
        get_material("unobtainium")


def test_paper_sets_as_tabulated_and_corrected():
    al, st, sic = get_material("Al6061-T651"), get_material("Steel4340"), get_material("SiC")
    assert al.johnson_cook.a == 262e6 and al.johnson_cook.melting_temperature == 925.0
    assert al.ultimate_strength == 310e6 and al.failure_strain == 0.17
    assert st.johnson_cook.a == 1430e6 and st.johnson_cook.b == 2545e6
    # table 2 prints D3 > 0; the published sets have D3 < 0
    assert st.jc_failure.d3 == -2.12 and al.jc_failure.d3 == -0.47
    assert sic.jh2.hel == 11.7e9 and sic.jh2.sfmax == 1.3 and math.isnan(sic.ultimate_strength)
    classic = get_material("Steel4340-JC1985").johnson_cook
    assert (classic.a, classic.b, classic.n) == (792e6, 510e6, 0.26)
    # Steinberg EOS: bulk modulus rho0 c0^2
    assert al.bulk_modulus == pytest.approx(2703 * 5240.0**2, rel=1e-12)
    assert st.bulk_modulus == pytest.approx(7850 * 4578.0**2, rel=1e-12)


def _metal(**kw):
    base = dict(
        name="TestMetal", kind="metal", density=2700.0, shear_modulus=26e9, specific_heat=900.0,
        source="test", johnson_cook=JohnsonCookStrength(a=300e6, b=100e6, n=0.4, c=0.01, m=1.0,
                                                        melting_temperature=900.0),
        jc_failure=JohnsonCookFailure(d1=0.1, d2=1.0, d3=-1.5, d4=0.0, d5=0.0),
        eos=MieGruneisen(c0=5000.0, s=1.4, gamma0=2.0))
    base.update(kw)
    return Material(**base)


@pytest.mark.parametrize("field, value", [("density", -1.0), ("density", 0.0),
                                          ("shear_modulus", -26e9), ("specific_heat", 0.0),
                                          ("taylor_quinney", 1.5), ("kind", "polymer")])
def test_bad_material_fails_when_made(field, value):
    with pytest.raises(ValueError, match=field):
        _metal(**{field: value})


def test_bad_model_tables_fail_when_made():
    with pytest.raises(ValueError, match="johnson_cook.m"):
        JohnsonCookStrength(a=1e8, b=1e8, n=0.3, c=0.0, m=-1.0)
    with pytest.raises(ValueError, match="melting_temperature"):
        JohnsonCookStrength(a=1e8, b=1e8, n=0.3, c=0.0, m=1.0, melting_temperature=200.0)
    with pytest.raises(ValueError, match="eos.c0"):
        MieGruneisen(c0=-1.0, s=1.4, gamma0=2.0)
    # table 2's printed D3 > 0 with D2 > 0: failure strain rising with tension
    with pytest.raises(ValueError, match="jc_failure.d3"):
        JohnsonCookFailure(d1=0.05, d2=3.44, d3=2.12, d4=0.002, d5=0.61)
    # the Al 6061 set without a floor gives eps_f <= 0 at high triaxiality
    with pytest.raises(ValueError, match="failure strain <= 0"):
        JohnsonCookFailure(d1=-0.77, d2=1.45, d3=-0.47, d4=0.0, d5=1.6)
    good = dataclasses.asdict(get_material("SiC").jh2)
    for key, value, msg in [("phel", 12e9, "jh2.phel"), ("k1", -1.0, "jh2.k1"),
                            ("beta", 1.5, "jh2.beta"), ("k2", -5000e9, "dP/dmu"),
                            ("d1", 0.0, "jh2.d1")]:
        with pytest.raises(ValueError, match=msg):
            JohnsonHolmquist2(**{**good, key: value})


def test_kind_needs_its_models():
    with pytest.raises(ValueError, match="needs eos"):
        _metal(eos=None)
    with pytest.raises(ValueError, match="needs jh2"):
        _metal(kind="ceramic", johnson_cook=None, jc_failure=None, eos=None)


def test_pack_layout():
    mats = ["Steel4340", "SiC-paper-table1", "Al6061-T651"]  # table 1: PHEL 5.13 GPa
    t = pack_materials(mats)
    assert t.shape == (3, sl.NPARAM) and t.dtype == np.float64 and t.flags.c_contiguous
    assert t[0, sl.KIND] == sl.KIND_METAL and t[1, sl.KIND] == sl.KIND_CERAMIC
    assert t[0, sl.JC_B] == 2545e6 and t[0, sl.JCF_D3] == -2.12 and t[0, sl.MG_C0] == 4578.0
    assert t[1, sl.JH_SIGHEL] == pytest.approx(1.5 * (11.7e9 - 5.13e9), rel=1e-14)
    assert t[1, sl.BULK] == 220e9 and t[1, sl.JH_FS] == 0.2
    assert t[2, sl.RHO0] == 2703.0 and t[2, sl.SPALL] == NO_CAP
    assert pack_materials(["B4C"])[0, sl.JH_SIMAX] == NO_CAP
    assert np.all(np.isfinite(pack_materials(material_names())))


METAL_TOML = """
name = "TomlAl"
kind = "metal"
density = 2700.0
shear_modulus = 26.0e9
specific_heat = 900.0
ultimate_strength = 310.0e6
failure_strain = 0.12
source = "test file"

[johnson_cook]
a = 324.0e6
b = 114.0e6
n = 0.42
c = 0.002
m = 1.34
melting_temperature = 925.0

[jc_failure]
d1 = -0.77
d2 = 1.45
d3 = -0.47
d4 = 0.0
d5 = 1.6
efmin = 0.01

[eos]
c0 = 5240.0
s = 1.40
gamma0 = 1.97
"""


def test_toml_material_loads_and_joins_a_new_library(tmp_path):
    f = tmp_path / "al.toml"
    f.write_text(METAL_TOML)
    m = load_material_toml(f)
    assert m.johnson_cook.a == 324e6 and m.eos.c0 == 5240.0
    lib = builtin_library().with_materials(m)
    assert lib.get("tomlal") is m
    assert "TomlAl" in lib.names() and "TomlAl" not in material_names()  # built-ins unchanged
    with pytest.raises(ValueError, match="already exists"):
        lib.with_materials(m)
    assert lib.with_materials(m, replace=True).get("TomlAl") is m
    # a file name works wherever a library name does
    assert get_material(str(f)) == m
    assert pack_materials([str(f)])[0, sl.JC_A] == 324e6


def test_bad_toml_files_fail_with_a_clear_message(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(METAL_TOML.replace("shear_modulus = 26.0e9", "shear_modulus = -26.0e9"))
    with pytest.raises(ValueError, match="shear_modulus"):
        load_material_toml(f)
    f.write_text(METAL_TOML.replace("gamma0 = 1.97", "gamma0 = 1.97\nbogus = 1"))
    with pytest.raises(ValueError, match="bogus"):
        load_material_toml(f)
    f.write_text(METAL_TOML.replace("c0 = 5240.0\n", ""))
    with pytest.raises(ValueError, match="missing key.*c0"):
        load_material_toml(f)
    with pytest.raises(ValueError, match="no such material file"):
        load_material_toml(tmp_path / "none.toml")


CERAMIC_TOML = """
name = "TomlAlumina"
kind = "ceramic"
density = 3700.0
shear_modulus = 90.16e9
specific_heat = 880.0
source = "test file"

[jh2]
a = 0.93
b = 0.31
c = 0.0
m = 0.6
n = 0.6
tensile_strength = 0.2e9
sfmax = inf
hel = 2.79e9
phel = 1.46e9
beta = 1.0
d1 = 0.005
d2 = 1.0
k1 = 130.95e9
k2 = 0.0
k3 = 0.0
"""


def test_toml_ceramic_matches_the_library_set(tmp_path):
    f = tmp_path / "al2o3.toml"
    f.write_text(CERAMIC_TOML)
    m = load_material_toml(f)
    lib = get_material("Al2O3")
    assert m.jh2 == lib.jh2 and m.kind == "ceramic" and math.isnan(m.ultimate_strength)
    assert np.array_equal(pack_materials([m]), pack_materials([lib]))


def test_docstring_examples_run():
    import doctest

    import solver.materials.drivers as drivers
    import solver.materials.library as library
    import solver.materials.pack as pack
    import solver.materials.state as state

    for mod in (pack, drivers, library, state):
        res = doctest.testmod(mod)
        assert res.attempted > 0 and res.failed == 0
