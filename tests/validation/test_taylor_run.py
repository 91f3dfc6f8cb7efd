"""Taylor tests run by the solver: the rod-on-anvil case, the stopping rule, a coarse run, CLI."""

import json
import math

import numpy as np
import pytest

from solver.cli import main
from solver.config import CaseError
from solver.geometry import PROJECTILE, build_particles, wall_reach
from solver.stopping import REST_KE_FRACTION, RodAtRest
from solver.validation.taylor_run import matching_shot, taylor_case, taylor_yield_mpa

STEEL = "Steel4340-JC1985"


def test_taylor_case_builds_the_rod_above_the_wall():
    c = taylor_case(STEEL, 208.0, 25.4, 7.62, spacing_mm=0.5, quarter=True)
    assert c.target.is_anvil and c.target.wall == "push" and c.projectile.nose == "flat"
    assert c.run.quarter and c.run.stop_when_settled
    # end cap 3 L0 / V0 = 3 * 25.4 mm / 208 m/s = 366.3 us, 20 snapshots
    assert c.run.end_time == pytest.approx(366.346e-6, rel=1e-5)
    assert c.run.output_interval == pytest.approx(c.run.end_time / 20)
    ps = build_particles(c)
    assert np.all(ps.body == PROJECTILE) and ps.materials == (STEEL,)
    # mass rho pi r^2 L = 7850 * pi * 3.81e-3^2 * 25.4e-3 = 9.0930 g (library density)
    m_hand = 7850.0 * math.pi * 3.81e-3**2 * 25.4e-3
    assert m_hand == pytest.approx(9.0930e-3, rel=1e-4)
    assert ps.projectile_mass() == pytest.approx(m_hand, rel=1e-12)
    # 25.4 mm in 51 planes of 0.498 mm: the lowest centre would sit at 0.249 mm, inside the
    # wall's reach dx/2 = 0.25 mm, so the rod is lifted to start just out of it
    z = ps.position[:, 2]
    assert wall_reach(c) == pytest.approx(0.25e-3)
    assert z.min() == pytest.approx(0.25e-3, rel=1e-12)
    assert z.max() - z.min() == pytest.approx(25.4e-3 * 50 / 51, rel=1e-12)
    assert np.all(ps.velocity == [0.0, 0.0, -208.0])
    # at 1 mm: 25 planes of 1.016 mm, the lowest centre at 0.508 mm, the nose face on the wall
    ps1 = build_particles(taylor_case(STEEL, 208.0, 25.4, 7.62, spacing_mm=1.0))
    assert ps1.position[:, 2].min() == pytest.approx(0.508e-3, rel=1e-12)
    # a mirror plane: the nose face on it
    psm = build_particles(taylor_case(STEEL, 208.0, 25.4, 7.62, spacing_mm=0.5, wall="mirror"))
    assert psm.position[:, 2].min() == pytest.approx(0.5 * 25.4e-3 / 51, rel=1e-12)


def test_taylor_case_defaults_and_refusals():
    c = taylor_case(STEEL, 343.0, 8.1, 7.62)
    assert c.resolution.spacing == pytest.approx(7.62e-3 / 16)  # D0/16
    assert c.run.end_time == pytest.approx(3 * 8.1e-3 / 343.0)  # 70.8 us
    # 3 L0/V0 = 3 * 5 mm / 1000 m/s = 15 us: the 20 us floor
    assert taylor_case(STEEL, 1000.0, 5.0, 5.0).run.end_time == pytest.approx(20e-6)
    with pytest.raises(CaseError) as err:
        taylor_case(STEEL, 208.0, 25.4, 7.62, spacing_mm=3.0)
    assert err.value.field == "projectile.diameter_mm"
    with pytest.raises(CaseError) as err:
        taylor_case(STEEL, -208.0, 25.4, 7.62)
    assert err.value.field == "projectile.v0"
    with pytest.raises(CaseError) as err:
        taylor_case(STEEL, 208.0, 25.4, 7.62, wall="glue")
    assert err.value.field == "target.wall"


def test_matching_shot():
    shot = matching_shot(taylor_case(STEEL, 208.0, 25.4, 7.62))
    assert shot is not None and shot.lf == pytest.approx(22.479e-3) and shot.dm == 11.1e-3
    assert matching_shot(taylor_case(STEEL, 250.0, 25.4, 7.62)) is None
    assert matching_shot(taylor_case("OFHC-Cu", 208.0, 25.4, 7.62)) is None
    al = matching_shot(taylor_case("Al6061-T6-JC1985", 373.0, 23.47, 7.62, spacing_mm=1.0))
    assert al is not None and al.dm == pytest.approx(16.6e-3)
    # the strength-only variant of the same lot is compared with the same shots
    assert matching_shot(taylor_case("Al6061-T6-JC1985-no-failure", 373.0, 23.47, 7.62,
                                     spacing_mm=1.0)) == al


def test_a_material_file_is_matched_through_its_base(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "hot.toml").write_text(f'name = "hot"\nbase = "{STEEL}"\nsource = "t"\n'
                                       "taylor_quinney = 0.0\n")
    (tmp_path / "hotter.toml").write_text('name = "hotter"\nbase = "hot.toml"\nsource = "t"\n')
    (tmp_path / "alone.toml").write_text((tmp_path / "hot.toml").read_text()
                                         .replace(f'base = "{STEEL}"', 'base = "OFHC-Cu"'))
    ref = matching_shot(taylor_case(STEEL, 208.0, 25.4, 7.62))
    assert matching_shot(taylor_case("hot.toml", 208.0, 25.4, 7.62)) == ref
    assert matching_shot(taylor_case("hotter.toml", 208.0, 25.4, 7.62)) == ref
    assert matching_shot(taylor_case("alone.toml", 208.0, 25.4, 7.62)) is None


class _Domain:
    def global_min(self, value):
        return value


class _Solver:
    domain = _Domain()


class _P:
    def __init__(self, z, vz):
        self.x = np.column_stack([np.zeros(len(z)), np.zeros(len(z)), z])
        self.v = np.column_stack([np.zeros(len(z)), np.zeros(len(z)), vz])
        self.body = np.zeros(len(z), dtype=np.int32)


class _Tracker:
    def __init__(self, ke, v_proj):
        self.columns = {"e_kinetic": list(ke), "v_proj": list(v_proj)}


def test_rod_at_rest_rule():
    rule = RodAtRest(reach=0.25e-3)
    on_wall = _P([0.24e-3, 1e-3], [-1.0, 2.0])
    assert REST_KE_FRACTION == 1e-3
    # kinetic energy at 0.1 % of the initial: at rest; just above: not
    assert rule(_Tracker([100.0, 0.1], [208.0, 3.0]), _Solver(), on_wall) == "stopped"
    assert rule(_Tracker([100.0, 0.1001], [208.0, 3.0]), _Solver(), on_wall) is None
    # every particle moving away from the wall: rebound, even while touching it
    moving_away = _P([0.24e-3, 1e-3], [0.5, 2.0])
    assert rule(_Tracker([100.0, 5.0], [208.0, -1.0]), _Solver(), moving_away) == "rebound"
    # off the wall and moving away on average (one particle still coming back): rebound
    off = _P([0.3e-3, 1e-3], [-1.0, 9.0])
    assert rule(_Tracker([100.0, 5.0], [208.0, -4.0]), _Solver(), off) == "rebound"
    assert rule(_Tracker([100.0, 5.0], [208.0, +4.0]), _Solver(), off) is None
    # a mirror plane holds the rod: only the energy rule
    held = RodAtRest(reach=0.25e-3, can_leave=False)
    assert held(_Tracker([100.0, 5.0], [208.0, -1.0]), _Solver(), moving_away) is None


def test_a_few_steps_on_each_wall_through_the_run_loop():
    from solver.run import CaseRun

    for wall in ("push", "mirror"):
        case = taylor_case(STEEL, 208.0, 25.4, 7.62, spacing_mm=1.5, quarter=True, wall=wall)
        run = CaseRun(case)
        summary = run.run(progress=False, max_steps=30)
        assert summary.status == "unfinished" and run.stop_reason is None
        assert math.isnan(summary.cone_radius_mm) and summary.peak_von_mises_backing_mpa == 0.0
        assert summary.v_final < 205.0  # the wall has begun to stop the rod
        assert run.particles.x[:, 2].min() > 0.0  # nothing went through the wall
        assert summary.energy_error < 0.01


def test_coarse_taylor_run_through_the_cli(tmp_path, capsys):
    """The 208 m/s 4340 shot (Johnson & Cook 1983: L0 25.4, D0 7.62 mm, Lf 22.48 mm) at 1 mm
    spacing, quarter model (275 particles): L_f within 10 % of the measured, the energy kept
    within 2 %, the rod mushroomed (Dm 11.1 mm measured; a coarse run reads about 10.3)."""
    out = tmp_path / "taylor.h5"
    rc = main(["taylor", "--material", STEEL, "--v0", "208", "--length-mm", "25.4",
               "--diameter-mm", "7.62", "--spacing-mm", "1.0", "--quarter", "--json",
               "--quiet", "--out", str(out)])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    for key in ("final_length_mm", "mushroom_diameter_mm", "w_mm", "energy_error", "particles",
                "wall_s", "profile", "v0", "material", "l0_mm", "d0_mm", "spacing_mm", "status",
                "end_time_us", "measured", "final_length_anvil_mm", "face_offset_mm",
                "undeformed_length_mm", "taylor_yield_mpa", "failed_particles"):
        assert key in res, key
    assert res["material"] == STEEL and res["v0"] == 208.0 and res["spacing_mm"] == 1.0
    assert res["status"] in ("stopped", "rebound")
    assert res["end_time_us"] < 25.4e-3 / 208.0 * 1e6  # at rest within L0/V0, long before the cap
    assert 0.9 * 22.479 <= res["final_length_mm"] <= 1.1 * 22.479
    assert res["energy_error"] < 0.02
    assert 1.2 * 7.62 < res["mushroom_diameter_mm"] < 1.2 * 11.1
    assert 7.62 < res["w_mm"] < res["mushroom_diameter_mm"]
    assert len(res["profile"]["z_mm"]) == len(res["profile"]["radius_mm"]) > 10
    shot = res["measured"]
    assert shot["lf_mm"] == pytest.approx(22.479) and shot["dm_mm"] == pytest.approx(11.1)
    assert shot["lf_diff_pct"] == pytest.approx(100 * (res["final_length_mm"] / 22.479 - 1))
    assert 0 <= res["failed_particles"] < res["particles"]
    # the rear part behind the plastic front, and Taylor's estimate of run and shot alike
    assert 0.0 < res["undeformed_length_mm"] < res["final_length_mm"]
    assert shot["xf_mm"] == pytest.approx(8.3)
    assert res["taylor_yield_mpa"] == pytest.approx(taylor_yield_mpa(
        7850.0, 208.0, 25.4, res["final_length_mm"], res["undeformed_length_mm"]), rel=1e-9)
    assert shot["taylor_yield_mpa"] == pytest.approx(886.5, abs=0.1)
    # a normal run file, its case the anvil case
    from solver.io import open_run

    run_file = open_run(out)
    assert run_file.status == "finished"
    meta = run_file.metadata()
    assert meta["case"]["target"] == {"kind": "anvil", "wall": "push"}
    assert meta["summary"]["taylor"]["final_length_mm"] == pytest.approx(res["final_length_mm"])


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--spacing-mm", "3"], "projectile.diameter_mm: only 2.54 particles"),
        (["--material", "Unobtainium"], "projectile.material: unknown material"),
        (["--v0", "0"], "projectile.v0: must be positive"),
        (["--wall", "glue"], "argument --wall"),
        (["--rest-ke-fraction", "2"], "--rest-ke-fraction"),
    ],
)
def test_taylor_cli_bad_input_is_one_line_and_exit_2(capsys, argv, words):
    base = {"--material": STEEL, "--v0": "208", "--length-mm": "25.4", "--diameter-mm": "7.62"}
    args = ["taylor"]
    for flag, value in base.items():
        if flag not in argv:
            args += [flag, value]
    try:
        rc = main([*args, *argv, "--quiet"])
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("error")
    assert words in err


def test_taylor_yield_mpa_by_hand_and_where_undefined():
    """Taylor (1948): Y = rho V^2 (L0 - X) / (2 (L0 - L_f) ln(L0 / X)); the 208 m/s 4340
    shot (rho 7830, L0 25.4, L_f 22.479, X 8.3 mm): 7830 * 208^2 * 17.1e-3 /
    (2 * 2.921e-3 * ln(25.4 / 8.3)) = 5.79275e6 / 6.53424e-3 Pa = 886.5 MPa."""
    by_hand = 7830 * 208**2 * 17.1e-3 / (2 * 2.921e-3 * math.log(25.4 / 8.3)) / 1e6
    assert taylor_yield_mpa(7830.0, 208.0, 25.4, 22.479, 8.3) == pytest.approx(by_hand,
                                                                               rel=1e-12)
    assert by_hand == pytest.approx(886.5, abs=0.2)
    for x in (0.0, math.nan, 23.0, 25.4):   # all yielded, unknown, X > L_f, X = L0
        assert math.isnan(taylor_yield_mpa(7830.0, 208.0, 25.4, 22.479, x))


def test_failed_particles_count_the_rods_failure(capsys):
    """The 373 m/s 6061-T6 shot at 1 mm (253 particles): the library set's failure constants
    break the rod's foot (many particles at damage 1, the rod shorter); the same set that
    cannot fail (D1 = 1e6) has none."""
    counts, lengths = {}, {}
    for material in ("Al6061-T6-JC1985", "Al6061-T6-JC1985-no-failure"):
        rc = main(["taylor", "--material", material, "--v0", "373", "--length-mm", "23.47",
                   "--diameter-mm", "7.62", "--spacing-mm", "1.0", "--quarter", "--json",
                   "--quiet"])
        assert rc == 0
        res = json.loads(capsys.readouterr().out)
        counts[material], lengths[material] = res["failed_particles"], res["final_length_mm"]
    assert counts["Al6061-T6-JC1985-no-failure"] == 0
    assert counts["Al6061-T6-JC1985"] >= 10
    assert lengths["Al6061-T6-JC1985"] < lengths["Al6061-T6-JC1985-no-failure"]
