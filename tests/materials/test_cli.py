"""``python -m solver materials``."""

import json

from solver.cli import main


def test_lists_library_with_sources(capsys):
    assert main(["materials"]) == 0
    out = capsys.readouterr().out
    for name in ("SiC", "Steel4340", "Al6061-T651", "B4C", "Al2O3", "Al7075-T6", "Al5083-H116"):
        assert name in out
    assert "Johnson & Cook (1985)" in out


def test_prints_one_set_with_units(capsys):
    assert main(["materials", "sic"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("SiC (ceramic)")
    assert "11.7 GPa" in out and "HEL state (derived)" in out and "5.577 GPa" in out
    assert main(["materials", "Steel4340"]) == 0
    assert "1430 MPa" in capsys.readouterr().out


def test_json_and_unknown_name(capsys):
    assert main(["materials", "B4C", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data[0]["jh2"]["hel"] == 19e9 and data[0]["jh2"]["simax"] == "inf"
    assert main(["materials", "nope"]) == 2
    assert "unknown material" in capsys.readouterr().err


def test_hel_of_a_ceramic_as_json(capsys):
    assert main(["materials", "SiC", "--hel", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"hel_gpa", "hel_table_gpa", "pressure_at_yield_gpa", "von_mises_at_yield_gpa",
            "mu_at_yield", "phel_gpa", "strain_rate", "relative_difference",
            "hel_closed_form_gpa", "material", "kind"} == set(data)
    assert data["material"] == "SiC" and data["kind"] == "ceramic" and data["strain_rate"] == 1.0
    assert data["hel_table_gpa"] == 11.7 and data["hel_closed_form_gpa"] is None
    assert abs(data["hel_gpa"] / 11.7 - 1) < 0.05  # the consistent default yields at its HEL
    assert abs(data["relative_difference"] - (data["hel_gpa"] / 11.7 - 1)) < 1e-12
    assert 5.0 < data["pressure_at_yield_gpa"] < data["phel_gpa"] < 5.6


def test_hel_of_a_metal_and_as_text(capsys):
    assert main(["materials", "Steel4340-JC1985", "--hel", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    # 792 MPa (1 - 0.29643)/(1 - 2 x 0.29643), nu from K = rho0 c0^2 and G
    assert data["hel_table_gpa"] is None and data["phel_gpa"] is None
    assert abs(data["hel_closed_form_gpa"] / 1.3686 - 1) < 2e-4
    assert abs(data["relative_difference"]) < 0.02
    assert main(["materials", "al2o3", "--hel", "--rate", "1e5"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Al2O3 (ceramic): first yield") and "HEL of the set (table)" in out
    assert "100000 1/s" in out


def test_hel_bad_input_is_one_line_and_exit_2(capsys):
    for argv in (["materials", "nope", "--hel"], ["materials", "--hel"],
                 ["materials", "SiC", "--hel", "--rate", "0"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("error:") and err.count("\n") == 1
