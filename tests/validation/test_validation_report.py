"""The validation report: % differences, goals, missed-goal reasons, on made-up results."""

import math

import pytest

from solver.validation import report, scoring
from solver.validation.suite import FULL, QUICK, build_suite, study_points


def _by_name(suite):
    return {e.name: e for e in suite}


def _taylor_result(lf, dm, w, status="stopped"):
    return {"final_length_mm": lf, "mushroom_diameter_mm": dm, "w_mm": w, "status": status,
            "particles": 1234, "wall_s": 56.7,
            "profile": {"z_mm": [0.5, 1.5, 10.0, 20.0], "radius_mm": [5.5, 5.0, 4.0, 3.9]}}


def test_percent_difference_and_goal():
    assert scoring.percent_difference(23.6, 22.479) == pytest.approx(4.98688, rel=1e-5)
    assert math.isnan(scoring.percent_difference(None, 22.479))
    assert math.isnan(scoring.percent_difference(1.0, math.nan))
    assert math.isnan(scoring.percent_difference(1.0, 0.0))
    # the goal's edge: 3 % exactly is met, just above is not
    assert scoring.Comparison("lf", "L_f", 103.0, 100.0, 3.0).meets is True
    assert scoring.Comparison("lf", "L_f", 96.9, 100.0, 3.0).meets is False
    assert scoring.Comparison("w", "W", 9.0, 8.0).meets is None  # no goal
    assert scoring.Comparison("dm", "D_m", 9.0, math.nan, 6.0).meets is None  # not reported


def test_suite_has_the_asked_experiments_with_one_command_each():
    suite = build_suite(FULL)
    names = [e.name for e in suite]
    assert len(names) == len(set(names))
    assert sum(e.series == "4340" and not e.study for e in suite) == 3
    assert sum(e.series == "6061" for e in suite) == 28  # Wilkins & Guinan, room temperature
    # the same shots with the set's failure off (the strength-only diagnostic), nothing else
    strength = [e for e in suite if e.series == "6061strength"]
    with_failure = [e for e in suite if e.series == "6061"]
    for a, b in zip(strength, with_failure, strict=True):
        assert a.measured == pytest.approx(b.measured, nan_ok=True)
        i = a.argv.index("--material") + 1
        assert (a.argv[i], b.argv[i]) == ("Al6061-T6-JC1985-no-failure", "Al6061-T6-JC1985")
        assert a.argv[:i] + a.argv[i + 1:] == b.argv[:i] + b.argv[i + 1:]
    plates = [e for e in suite if e.series == "v50"]
    assert [e.measured["v50"] for e in plates] == [162.0, 218.0, 339.0]
    # the FSP: 53.78 g over 7850 kg/m^3 * pi * (9.95 mm)^2 = 22.027 mm
    assert plates[0].argv[plates[0].argv.index("--length-mm") + 1] == "22.0270"
    # nothing numerical per experiment: no --sph flag anywhere
    assert not any("--sph" in e.argv for e in suite)
    spacings = [e.spacing_mm for e in study_points(suite)]
    assert spacings == pytest.approx([7.62 / 16, 7.62 / 24, 7.62 / 32])


def test_taylor_row_difference_and_missed_goal():
    e = _by_name(build_suite(QUICK))["taylor-4340-L25.4-V208"]
    # measured: Lf 22.479, Dm 11.1, W 8.32 mm
    record = {"result": _taylor_result(lf=23.6, dm=11.4, w=8.0), "error": None}
    row = report.taylor_row(e, record)
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[4:8] == ["22.48", "23.60", "+5.0 %", "**no**"]   # 100 (23.6 - 22.479) / 22.479
    assert cells[8:12] == ["11.10", "11.40", "+2.7 %", "yes"]     # 100 (11.4 - 11.1) / 11.1
    assert cells[12:15] == ["8.32", "8.00", "-3.8 %"]             # W: no goal column
    assert cells[-4:] == ["stopped", "-", "1234", "57"]               # no main piece: "-"
    piece = {"result": {**record["result"], "main_piece_fraction": 0.314}, "error": None}
    cells = [c.strip() for c in report.taylor_row(e, piece).strip("|").split("|")]
    assert cells[-4:] == ["stopped", "31 %", "1234", "57"]
    header = report.TAYLOR_HEADER.splitlines()
    assert len(cells) == header[0].count("|") - 1 == header[1].count("|") - 1
    misses = report.missed_goals([(e, record)], study=[])
    assert len(misses) == 1 and "L_f +5.0 % (goal 3 %)" in misses[0]
    assert "shortens less than in the experiment" in misses[0]
    # shortening 25.4 - 23.6 = 1.80 mm against 25.4 - 22.479 = 2.92 mm: 100 (1.8/2.921 - 1)
    assert "1.80 mm against 2.92 mm, -38 %" in misses[0]
    # within the goal: nothing listed
    ok = {"result": _taylor_result(lf=22.6, dm=11.4, w=8.0), "error": None}
    assert report.missed_goals([(e, ok)], study=[]) == []


def test_miss_reason_says_when_the_spacing_cannot_decide_and_what_the_study_shows():
    suite = build_suite(QUICK)
    e = _by_name(suite)["taylor-4340-L25.4-V208"]
    # D_m -8 %: beyond 6 %, but within 6 % + one spacing (0.95 / 11.1 = 8.6 %)
    c = scoring.Comparison("dm", "D_m (mm)", 0.92 * 11.1, 11.1, 6.0)
    points = study_points(suite)
    study = [(p, _taylor_result(lf=22.0 + i, dm=10.0, w=8.0)) for i, p in enumerate(points)]
    why = scoring.miss_reason(e, c, {"status": "stopped"}, study)
    assert "spreads less" in why and "+-8.6 %" in why
    # the study's L_f from its coarsest (22.0) to its finest (23.0): +4.5 %, not converged
    c_lf = scoring.Comparison("lf", "L_f (mm)", 21.0, 22.479, 3.0)
    why_lf = scoring.miss_reason(e, c_lf, {"status": "unfinished"}, study)
    assert "end-time cap" in why_lf and "+4.5 %" in why_lf and "not converged" in why_lf


def test_miss_reason_names_a_foot_spread_along_the_wall():
    e = build_suite(QUICK)[0]  # D0 7.62 mm
    c = scoring.Comparison("dm", "D_m (mm)", 40.0, 11.1, 6.0)
    spread = {"mushroom_diameter_max_mm": 3.1 * 7.62}
    assert "foot came apart" in scoring.miss_reason(e, c, spread)
    assert "3.1 D0" in scoring.miss_reason(e, c, spread)
    assert "foot came apart" not in scoring.miss_reason(e, c, {"mushroom_diameter_max_mm": 22.0})
    # a rod of a material that cannot fail flows apart; the reason says so, not failure
    free = next(x for x in build_suite(QUICK) if x.series == "6061strength")
    why = scoring.miss_reason(free, c, spread)
    assert "without failing" in why and "failed material" not in why


def test_v50_row_and_failed_search(tmp_path):
    plate = [e for e in build_suite(QUICK) if e.series == "v50"][0]
    runs = [{"v0": 81.0, "perforated": False, "v_r": 0.0, "status": "stopped"},
            {"v0": 243.0, "perforated": True, "v_r": 180.0, "status": "perforated"}]
    record = {"result": {"v_bl": 129.6, "v_below": 121.5, "v_above": 137.7, "runs": runs,
                         "particles": 900, "wall_s": 300.0}, "error": None}
    cells = [c.strip() for c in report.v50_row(plate, record).strip("|").split("|")]
    assert cells[3:7] == ["162", "129.6", "-20.0 %", "**no**"]  # 100 (129.6 - 162) / 162
    misses = report.missed_goals([(plate, record)], study=[])
    assert len(misses) == 1 and "particles through the plate" in misses[0]
    # a search stopped by an unfinished run: the bracket of its finished runs, 101.25-111.375
    # m/s = -37.5 % to -31.3 % of 162: wholly outside the 15 % goal
    stopped = {"result": {"runs": [*runs, {"v0": 101.25, "perforated": False, "v_r": -2.0},
                                   {"v0": 111.375, "perforated": True, "v_r": 38.0}]},
               "error": "run v0-106.312.h5: status 'unfinished'"}
    cells = [c.strip() for c in report.v50_row(plate, stopped).strip("|").split("|")]
    assert cells[4:8] == ["106.3 (partial)", "-34.4 %", "**no**", "101.2 - 111.4"]
    item = report.missed_goals([(plate, stopped)], study=[])[0]
    assert "-37.5 % to -31.2 %" in item and "misses the goal" in item
    wide = {"result": {"runs": runs}, "error": "run v0-162.h5: status 'unfinished'"}
    cells = [c.strip() for c in report.v50_row(plate, wide).strip("|").split("|")]
    assert cells[4:8] == ["-", "-", "undecided", "81.0 - 243.0"]  # -50 % to +50 %
    assert scoring.bracket_meets((150.0, 170.0), 162.0, 15.0) is True
    assert scoring.bracket_meets((130.0, 150.0), 162.0, 15.0) is None  # across -15 %
    failed = {"result": {"runs": runs[:1]}, "error": "neither end perforates"}
    assert "failed: neither end perforates" in report.v50_row(plate, failed)
    assert report.missed_goals([(plate, failed)], study=[]) == [
        f"- `{plate.name}`: no result: neither end perforates"]


def test_write_report_with_figures(tmp_path):
    from solver.config import sph_parameters
    from solver.validation.execute import build_case

    suite = build_suite(QUICK)
    named = _by_name(suite)
    records = {"taylor-4340-L25.4-V208": {"result": _taylor_result(23.6, 11.4, 8.0),
                                           "error": None}}
    plate = [e for e in suite if e.series == "v50"][0]
    records[plate.name] = {"result": {"v_bl": 129.6, "v_below": 121.5, "v_above": 137.7,
                                      "runs": [{"v0": 81.0, "perforated": False, "v_r": 0.0},
                                               {"v0": 243.0, "perforated": True,
                                                "v_r": 180.0}]}, "error": None}
    pairs = [(e, records.get(e.name)) for e in suite]
    path = report.write_report(pairs, tmp_path / "docs" / "validation.md", command="cmd",
                               settings=QUICK, code_key="0123456789abcdef",
                               sph_parameters=sph_parameters(build_case(suite[0])))
    text = path.read_text()
    # 3 + 28 + 28 Taylor shots (4340, 6061-T6, 6061-T6 strength only), the study's D0/6, 3 plates
    assert "2 of 63 experiments done" in text
    assert named["taylor-4340-L25.4-V208"].command in text
    assert "## Goals missed, and why" in text and "+5.0 % (goal 3 %)" in text
    assert "-20.0 % (goal 15 %)" in text
    assert report.TAYLOR_MISSES_NOTE in text  # a Taylor shot missed: where it is taken apart
    plates_only = [(e, records.get(e.name) if e.kind == "ballistic-limit" else None)
                   for e in suite]
    other = report.write_report(plates_only, tmp_path / "other" / "validation.md",
                                command="cmd", settings=QUICK, code_key="0123456789abcdef",
                                sph_parameters=sph_parameters(build_case(suite[0])))
    assert "-20.0 % (goal 15 %)" in other.read_text()
    assert report.TAYLOR_MISSES_NOTE not in other.read_text()
    assert "## Not run yet" in text and "`taylor-4340-L12.7-V282`" in text
    figs = tmp_path / "docs" / "figures" / "validation"
    for name in ("taylor_4340_lf_over_l0.png", "taylor_4340_L25.4_profiles.png",
                 "taylor_spacing_study.png", "v50_residual_velocity.png"):
        assert (figs / name).stat().st_size > 1000, name
        assert f"(figures/validation/{name})" in text


def test_miss_reason_sets_the_runs_taylor_yield_stress_beside_the_shots():
    e = _by_name(build_suite(QUICK))["taylor-4340-L25.4-V208"]
    c = scoring.Comparison("lf", "L_f (mm)", 21.0, 22.479, 3.0)
    result = {"status": "stopped", "taylor_yield_mpa": 700.0, "undeformed_length_mm": 7.0,
              "measured": {"taylor_yield_mpa": 886.5, "xf_mm": 8.3}}
    why = scoring.miss_reason(e, c, result)
    # 100 (700 / 886.5 - 1) = -21.0 %
    assert "700 MPa against the shot's 886 MPa (-21 %; X 7.00 mm against 8.30 mm)" in why
    # either one unknown (a rod that yielded through, a shot without X): nothing said
    for missing in ({**result, "taylor_yield_mpa": None},
                    {**result, "measured": {"taylor_yield_mpa": None, "xf_mm": None}}):
        assert "Taylor's" not in scoring.miss_reason(e, c, missing)
    # a footprint's miss does not carry it
    assert "Taylor's" not in scoring.miss_reason(
        e, scoring.Comparison("dm", "D_m (mm)", 13.0, 11.1, 6.0), result)
