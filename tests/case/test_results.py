"""Result functions on synthetic histories and fields with known answers."""

import math

import numpy as np
import pytest

from solver import results as R


def test_projectile_velocity_is_mass_weighted_and_positive_downwards():
    vz = np.array([-600.0, -700.0, 5.0, 0.0])
    m = np.array([1.0, 3.0, 10.0, 10.0])
    mask = np.array([True, True, False, False])
    # hand: -(1 * -600 + 3 * -700) / 4 = 675
    assert R.projectile_velocity(vz, m, mask) == pytest.approx(675.0)
    with pytest.raises(ValueError):
        R.projectile_velocity(vz, m, np.zeros(4, bool))


def test_nose_and_tail():
    z = np.linspace(1e-3, 16e-3, 1000)
    nose, tail = R.nose_and_tail(z, half_plane=0.5e-3)
    assert nose == pytest.approx(0.5e-3)
    assert tail == pytest.approx(1e-3 + 0.99 * 15e-3)


def test_penetration_times_from_a_constant_speed_flight():
    # nose starts at 1 mm above the front face, 10 mm target, 15 mm projectile, 500 m/s:
    # impact at 1e-3 / 500 = 2 us; tail (at 16 mm) passes -10 mm at 26e-3 / 500 = 52 us
    t = np.linspace(0, 80e-6, 801)
    nose = 1e-3 - 500.0 * t
    tail = 16e-3 - 500.0 * t
    p = R.penetration_times(t, nose, tail, z_back=-10e-3)
    assert p.t_impact == pytest.approx(2e-6, rel=1e-9)
    assert p.t_exit == pytest.approx(52e-6, rel=1e-9)
    assert p.duration == pytest.approx(50e-6, rel=1e-9)
    assert p.perforated
    stuck = R.penetration_times(t, nose, np.full_like(t, -5e-3), z_back=-10e-3)
    assert not stuck.perforated and math.isnan(stuck.duration)


def history(v_after, t_exit=30e-6, v0=675.0, end=60e-6, ring=0.0):
    t = np.linspace(0, end, 1201)
    v = np.where(t < t_exit, v0 + (v_after - v0) * t / t_exit, v_after)
    v = v + ring * np.sin(2 * np.pi * t / 1e-6) * np.exp(-(t - t_exit).clip(0) / 3e-6)
    return t, v


def test_residual_velocity_after_perforation():
    t, v = history(625.4)
    r = R.residual_velocity(t, v, 675.0, t_exit=30e-6)
    assert r.status == "perforated"
    assert r.value == pytest.approx(625.4, rel=1e-12)
    assert 30e-6 <= r.time <= 30e-6 + R.SETTLE_WINDOW + 1e-7


def test_residual_velocity_waits_for_ringing_to_settle():
    # a decaying 20 m/s ring after exit: settled once the ring's swing < 0.5% of V0 (3.375 m/s);
    # 20 exp(-t/3us) * 2 < 3.375 from t - t_exit > 3 ln(40/3.375) = 7.4 us
    t, v = history(600.0, ring=20.0)
    r = R.residual_velocity(t, v, 675.0, t_exit=30e-6)
    assert r.status == "perforated"
    assert r.value == pytest.approx(600.0, abs=3.375)
    assert r.time > 30e-6 + 5.4e-6


def test_residual_velocity_unfinished_when_not_settled():
    t = np.linspace(0, 40e-6, 401)
    v = 675.0 - 2e6 * t  # still decelerating at 2 m/s per us
    r = R.residual_velocity(t, v, 675.0, t_exit=20e-6)
    assert r.status == "unfinished" and math.isnan(r.value)


def test_below_the_ballistic_limit_stopped_is_zero_and_rebound_negative():
    t, v = history(0.5, t_exit=30e-6, v0=350.0)
    r = R.residual_velocity(t, v, 350.0, t_exit=float("nan"))
    assert r.status == "stopped" and r.value == 0.0
    t, v = history(-40.0, t_exit=30e-6, v0=350.0)
    r = R.residual_velocity(t, v, 350.0, t_exit=float("nan"))
    assert r.status == "rebound" and r.value == pytest.approx(-40.0)
    t, v = history(100.0, t_exit=30e-6, v0=350.0)  # still moving inside: not a result
    assert R.residual_velocity(t, v, 350.0, t_exit=float("nan")).status == "unfinished"


def test_absorbed_energy_by_hand():
    # 14.916 g, 675 -> 625.4 m/s: 0.5 * 0.014916 * (675^2 - 625.4^2) = 481.04 J
    e = R.absorbed_energy(0.014916, 675.0, 625.4)
    assert e == pytest.approx(0.5 * 0.014916 * (455625.0 - 391125.16), rel=1e-12)
    assert e == pytest.approx(481.04, abs=0.1)
    assert R.absorbed_energy(0.014916, 350.0, -40.0) == pytest.approx(0.5 * 0.014916 * 120900.0)


def test_energy_budget_and_drift():
    t = np.linspace(0, 1, 11)
    kinetic = 100.0 - 40.0 * t
    internal = 40.0 * t + 2.0 * t**2  # 2 J spurious gain at the end
    total = R.total_energy({"kinetic": kinetic, "internal": internal, "other": t},
                           ["kinetic", "internal"])
    assert np.allclose(total, 100.0 + 2.0 * t**2)
    assert R.energy_error(total) == pytest.approx(0.02)
    assert R.energy_error(np.full(5, 3.0)) == 0.0


def lattice_disc(radius, dx, quarter, h1=3e-3, damage_outside=0.0):
    n = int(round(25e-3 / dx))
    i = np.arange(0 if quarter else -n, n) + 0.5
    gx, gy = np.meshgrid(i * dx, i * dx)
    planes = -(np.arange(3) + 0.5) * (h1 / 3)
    pos = np.array([[x, y, z] for z in planes for x, y in zip(gx.ravel(), gy.ravel(), strict=True)])
    r = np.hypot(pos[:, 0], pos[:, 1])
    damage = np.where(r <= radius, 1.0, damage_outside)
    damage[pos[:, 2] > -2e-3] = 0.0  # only the back plane is damaged at the cone's base
    return pos, damage


@pytest.mark.parametrize("quarter", [False, True])
def test_cone_radius_of_a_damaged_disc(quarter):
    dx = 0.25e-3
    a = 9.35e-3  # Florence's a = a_p + 2 h1 for 3 mm SiC and a 12.7 mm projectile
    pos, damage = lattice_disc(a, dx, quarter)
    kw = dict(is_ceramic=np.ones(len(pos), bool), z_back_of_ceramic=-3e-3, band=1e-3,
              cell_area=dx * dx, symmetry_factor=4 if quarter else 1)
    area = R.cone_radius(pos, damage, method="area", **kw)
    assert area == pytest.approx(a, abs=dx)
    quant = R.cone_radius(pos, damage, method="quantile", quantile=1.0, **kw)
    assert a - dx <= quant <= a
    # a band above the last plane sees nothing: the damage is only at the back face
    assert R.cone_radius(pos, damage, **{**kw, "band": 0.4e-3, "z_back_of_ceramic": -2.4e-3}) == 0


def test_cone_radius_ignores_sub_threshold_and_non_ceramic():
    dx = 0.5e-3
    pos, damage = lattice_disc(5e-3, dx, False, damage_outside=0.3)
    kw = dict(z_back_of_ceramic=-3e-3, band=1e-3, cell_area=dx * dx)
    ceramic = np.ones(len(pos), bool)
    assert R.cone_radius(pos, damage, ceramic, threshold=0.5, **kw) == pytest.approx(5e-3, abs=dx)
    assert R.cone_radius(pos, damage, ~ceramic, **kw) == 0.0
    with pytest.raises(ValueError):
        R.cone_radius(pos, damage, ceramic, method="median", **kw)


def test_momentum_bound_of_the_papers_3_7_case_by_hand():
    # 12.7 mm x 15 mm steel 4340 (7850 kg/m^3): M_p = pi 6.35e-3^2 15e-3 7850 = 14.916 g.
    # Backing plug: pi 6.35e-3^2 * 7e-3 * 2703 = 2.3969 g -> 675 * 14.916 / 17.313 = 581.55 m/s;
    # with the SiC in front, + pi 6.35e-3^2 * 3e-3 * 3215 = 1.2218 g
    #   -> 675 * 14.916 / 18.535 = 543.2 m/s.
    r = 6.35e-3
    m_p = np.pi * r**2 * 15e-3 * 7850.0
    backing = R.plug_mass(r, [(7e-3, 2703.0)])
    stack = R.plug_mass(r, [(3e-3, 3215.0), (7e-3, 2703.0)])
    assert backing == pytest.approx(2.3969e-3, rel=1e-4)
    assert stack - backing == pytest.approx(1.2218e-3, rel=1e-4)
    assert R.momentum_bound(675.0, m_p, backing) == pytest.approx(581.55, abs=0.05)
    assert R.momentum_bound(675.0, m_p, stack) == pytest.approx(543.2, abs=0.05)
    # the paper's SPH V_r at this case (table 4, 625.4 m/s) breaks even the weaker bound
    assert 625.4 > R.momentum_bound(675.0, m_p, backing)


def test_momentum_bound_limits_and_bad_input():
    assert R.momentum_bound(500.0, 0.01, 0.0) == 500.0   # no plug: no bound below V0
    assert R.momentum_bound(500.0, 0.01, 0.01) == 250.0  # equal masses share equally
    with pytest.raises(ValueError):
        R.plug_mass(0.0, [(1e-3, 2700.0)])
    with pytest.raises(ValueError):
        R.momentum_bound(500.0, 0.0, 1e-3)
