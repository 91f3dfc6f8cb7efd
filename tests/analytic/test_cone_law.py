"""The SPH-calibrated cone law: the fit, its file, the model variant and the commands."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from solver import analytic
from solver.cone_calibration import (
    cone_radii,
    fit_cone_law,
    fit_points,
    points_from_summary,
)
from solver.cone_law import DEFAULT_FILE, ConeLaw, ConeLawError, load_cone_law

A_P = analytic.paper_projectile().radius


def _synthetic(theta_ref_deg, slope_deg, rng=None, noise=0.0):
    law = ConeLaw(math.radians(theta_ref_deg), math.radians(slope_deg))
    v = np.tile([350.0, 420.0, 500.0, 560.0, 675.0, 730.0, 800.0, 866.0], 2)
    h1 = np.repeat([3e-3, 6e-3], 8)
    a = cone_radii(law, v, h1, A_P)
    if noise:
        a = a + rng.normal(0.0, noise, a.shape)
    return v, h1, a


@pytest.mark.parametrize("theta_ref_deg, slope_deg", [(34.0, 34.0 / 780.0), (15.0, 0.013),
                                                      (-14.0, 0.059), (40.0, -0.01)])
def test_fit_recovers_the_coefficients_of_synthetic_radii(theta_ref_deg, slope_deg):
    v, h1, a = _synthetic(theta_ref_deg, slope_deg)
    fit = fit_cone_law(v, a, h1, A_P)
    assert math.degrees(fit.law.theta_ref) == pytest.approx(theta_ref_deg, abs=1e-6)
    assert math.degrees(fit.law.slope) == pytest.approx(slope_deg, abs=1e-9)
    assert fit.rms < 1e-9


def test_fit_with_noise_stays_near_the_coefficients():
    v, h1, a = _synthetic(20.0, 0.02, np.random.default_rng(1), noise=0.2e-3)
    fit = fit_cone_law(v, a, h1, A_P)
    assert math.degrees(fit.law.theta_ref) == pytest.approx(20.0, abs=2.0)
    assert math.degrees(fit.law.slope) == pytest.approx(0.02, abs=0.005)
    assert fit.rms == pytest.approx(0.2e-3, rel=0.5)


def test_fit_needs_two_speeds():
    with pytest.raises(ValueError, match="two speeds"):
        fit_cone_law([675.0, 675.0], [9e-3, 10e-3], [3e-3, 6e-3], A_P)


def test_eq5_law_is_the_papers_half_angle():
    v = np.linspace(100.0, 1400.0, 27)
    assert np.allclose(ConeLaw.eq5().half_angle(v), analytic.half_angle(v), rtol=1e-14)


def test_the_law_is_held_at_zero_and_refused_at_90_degrees():
    law = ConeLaw(math.radians(-10.0), math.radians(0.05))
    assert law.half_angle([300.0])[0] == 0.0           # -6 deg on the line: held at 0
    assert analytic.sph_calibrated_cone_radius(A_P, 3e-3, [300.0], law)[0] == A_P
    with pytest.raises(ValueError, match="90 deg"):
        law.half_angle([2300.0])


def _write_law(path, theta_ref_deg=20.0, slope=0.02, **extra):
    data = {**ConeLaw(math.radians(theta_ref_deg), math.radians(slope)).to_file_dict(),
            "sources": [{"case": "a"}, {"case": "b"}], **extra}
    path.write_text(json.dumps(data))
    return path


def test_the_variant_reads_the_file(tmp_path):
    target, proj = analytic.paper_target(3.0, 7.0), analytic.paper_projectile()
    law = load_cone_law(_write_law(tmp_path / "law.json", 20.0, 0.02))
    assert law.sources == ("a", "b")
    r = analytic.evaluate("sph-calibrated", target, proj, [675.0], cone_law=law)
    theta = math.radians(20.0 + 0.02 * (675.0 - 220.0))
    assert r.theta[0] == pytest.approx(theta)
    assert r.cone_radius[0] == pytest.approx(A_P + 2 * 3e-3 * math.tan(theta))
    flo = analytic.evaluate("florence", target, proj, [675.0])
    assert r.v_bl[0] < flo.v_bl[0]  # a narrower cone than eq. (5) gives: a lower V_bl
    # rewriting the file changes the law read (no stale cache)
    _write_law(tmp_path / "law.json", 30.0, 0.0, note="rewritten, longer")
    assert math.degrees(load_cone_law(tmp_path / "law.json").theta_ref) == pytest.approx(30.0)


def test_the_committed_file_is_the_fit_of_the_committed_sweep():
    law = load_cone_law()
    points = points_from_summary(DEFAULT_FILE.parent / "sweep_summary.csv")
    fit = fit_points(points)
    assert law.sources == tuple(p.case for p in points) and len(points) == 16
    # the Levenberg-Marquardt minimiser with its finite-difference Jacobian is reproducible to
    # about sqrt(eps) of each parameter from one machine to another (the committed file and a
    # refit on another CPU differ by 6.9e-8 and 3.3e-8 relative); one sweep point's cone radius
    # 0.1 % larger moves them by 4.1e-4 and 9.8e-5
    assert law.theta_ref == pytest.approx(fit.law.theta_ref, rel=1e-6)
    assert law.slope == pytest.approx(fit.law.slope, rel=1e-6)
    target, proj = analytic.paper_target(3.0, 7.0), analytic.paper_projectile()
    r = analytic.evaluate("sph-calibrated", target, proj, [675.0])  # the default file
    assert r.cone_radius[0] == pytest.approx(cone_radii(law, [675.0], 3e-3, A_P)[0])


@pytest.mark.parametrize("content, word", [
    (None, "no cone-law file"),
    ("{not json", "not JSON"),
    ("[1, 2]", "JSON object"),
    (json.dumps({"theta_ref_deg": 20, "v_ref_m_s": 220, "sources": [{"case": "a"}]}),
     "slope_deg_per_m_s"),
    (json.dumps({"theta_ref_deg": "x", "slope_deg_per_m_s": 0.1, "v_ref_m_s": 220,
                 "sources": [{"case": "a"}]}), "theta_ref_deg"),
    (json.dumps({"theta_ref_deg": 20, "slope_deg_per_m_s": 0.1, "v_ref_m_s": 220,
                 "sources": []}), "sources"),
])
def test_a_missing_or_malformed_file_is_a_clear_error(tmp_path, content, word):
    path = tmp_path / "law.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(ConeLawError, match=word) as info:
        load_cone_law(path)
    assert str(path) in str(info.value)


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "solver", *args], capture_output=True,
                          text=True, timeout=120, cwd=cwd)


def test_calibrate_cone_writes_a_file_that_analytic_uses(tmp_path):
    csv = tmp_path / "summary.csv"
    v, h1, a = _synthetic(18.0, 0.015)
    rows = ["case,h1_mm,h2_mm,v0,status,cone_radius_mm"] + [
        f"c{i},{h1[i] * 1e3},{10 - h1[i] * 1e3},{v[i]},perforated,{a[i] * 1e3}"
        for i in range(v.size)] + ["nocone,3,7,500,rebound,"]
    csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "law.json"
    res = _cli("calibrate-cone", "--from", str(csv), "--out", str(out))
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text())
    assert data["theta_ref_deg"] == pytest.approx(18.0, abs=1e-6)
    assert [s["case"] for s in data["sources"]] == [f"c{i}" for i in range(v.size)]
    assert data["from"] == str(csv) and "calibrate-cone" in data["command"]
    res = _cli("analytic", "--models", "florence,sph-calibrated", "--v0", "675",
               "--cone-law", str(out), "--json")
    assert res.returncode == 0, res.stderr
    cal = [r for r in json.loads(res.stdout) if r["model"] == "sph-calibrated"][0]
    assert cal["theta_deg"] == pytest.approx(18.0 + 0.015 * (675 - 220), abs=1e-6)
    text = _cli("analytic", "--models", "sph-calibrated", "--v0", "675",
                "--cone-law", str(out)).stdout
    assert "sph-calibrated vs florence" in text and "dV_bl" in text


def test_analytic_with_a_missing_cone_law_says_so(tmp_path):
    res = _cli("analytic", "--models", "sph-calibrated", "--cone-law", str(tmp_path / "x.json"))
    assert res.returncode == 2 and "no cone-law file" in res.stderr
    assert "Traceback" not in res.stderr
    res = _cli("calibrate-cone", "--from", str(tmp_path / "none.csv"), "--out",
               str(tmp_path / "o.json"))
    assert res.returncode == 2 and "--from" in res.stderr


def test_points_from_a_folder_of_finished_runs(tmp_path):
    from solver.cone_calibration import points_from_runs
    from solver.config import Case, ProjectileSpec, Resolution, TargetSpec
    from solver.io import RunWriter

    for name, h1, v0, cone, finish in (("a", 3e-3, 500.0, 8.0, True), ("b", 6e-3, 800.0, 11.0,
                                       True), ("unfinished", 3e-3, 600.0, 9.0, False)):
        w = RunWriter(tmp_path / f"{name}.h5", overwrite=True)
        case = Case(projectile=ProjectileSpec(v0=v0, diameter=10e-3),
                    target=TargetSpec(h1=h1, h2=10e-3 - h1), resolution=Resolution(spacing=5e-4))
        w.write_metadata(case.to_dict(), {})
        if finish:
            w.finish({"v_r": 100.0, "cone_radius_mm": cone, "status": "perforated"})
        else:
            w.close()
    points = points_from_runs(tmp_path)
    assert [p.case for p in points] == ["a", "b"]
    b = points[1]
    assert (b.h1, b.h2, b.v0, b.projectile_radius, b.cone_radius, b.spacing) == pytest.approx(
        (6e-3, 4e-3, 800.0, 5e-3, 11e-3, 5e-4))
    assert b.status == "perforated"
