"""The fused energy update of a step against the formulas it implements, written out here."""

from __future__ import annotations

import numpy as np
import pytest

from solver.materials import slots
from solver.sph.energy import advance_energy


def _reference(dt, sigma_n, pressure, S, D, rho, plastic, shear, diss, av, contact, state):
    """The step's energy update as numpy expressions (the solver's earlier implementation)."""
    out = {k: v.copy() for k, v in state.items()}
    sigma_1 = S.copy()
    sigma_1[:, :3] -= pressure[:, None]
    mid = 0.5 * (sigma_n + sigma_1)
    lost = ~S.any(axis=1)
    dev = sigma_n[lost].copy()
    dev[:, :3] -= (dev[:, 0] + dev[:, 1] + dev[:, 2])[:, None] / 3.0
    idx = np.flatnonzero(lost)[dev.any(axis=1)]
    dev = dev[dev.any(axis=1)]
    g, d, r = shear[idx], D[idx], rho[idx]
    ss = (dev[:, :3] ** 2).sum(axis=1) + 2.0 * (dev[:, 3:] ** 2).sum(axis=1)
    sd = (dev[:, :3] * d[:, :3]).sum(axis=1) + 2.0 * (dev[:, 3:] * d[:, 3:]).sum(axis=1)
    stored = np.divide(ss, 4.0 * g * r, out=np.zeros(idx.size), where=g > 0)
    out["failure_release"][idx] += stored + 0.5 * sd * dt / r - plastic[idx]
    heat = diss + contact
    heat_mid = 0.5 * (state["heat_rate"] + heat)
    power = (mid[:, 0] * D[:, 0] + mid[:, 1] * D[:, 1] + mid[:, 2] * D[:, 2]
             + 2.0 * (mid[:, 3] * D[:, 3] + mid[:, 4] * D[:, 4] + mid[:, 5] * D[:, 5])) / rho
    out["e"] += dt * (power + heat_mid)
    out["heat_rate"] = heat
    out["av_work"] += dt * av
    out["art_stress_work"] += dt * (diss - av)
    out["contact_work"] += dt * contact
    out["pressure_work"] += dt * (mid[:, 0] + mid[:, 1] + mid[:, 2]) / 3.0 * (
        D[:, 0] + D[:, 1] + D[:, 2]) / rho
    return out


def _run(dt, sigma_n, pressure, S, D, rho, plastic, mat, params, diss, av, contact, state):
    got = {k: v.copy() for k, v in state.items()}
    advance_energy(dt, sigma_n, pressure, S, D, rho, plastic, mat, params, diss, av, contact,
                   got["e"], got["heat_rate"], got["av_work"], got["art_stress_work"],
                   got["contact_work"], got["pressure_work"], got["failure_release"])
    return got


NAMES = ("e", "heat_rate", "av_work", "art_stress_work", "contact_work", "pressure_work",
         "failure_release")


def test_matches_the_formulas_bit_for_bit():
    rng = np.random.default_rng(7)
    n = 500
    sigma_n = rng.normal(0, 1e9, (n, 6))
    sigma_n[:20] = 0.0                        # unstressed before: nothing to release
    S = rng.normal(0, 3e8, (n, 6))
    S[:60] = 0.0                              # failed this step (40 of them with a deviator)
    S[60:70, 3:] = 0.0                        # a zero shear part alone is not failure
    pressure = rng.normal(0, 1e9, n)
    D = rng.normal(0, 1e5, (n, 6))
    rho = rng.uniform(2e3, 8e3, n)
    plastic = rng.uniform(0, 1e3, n)
    mat = rng.integers(0, 3, n).astype(np.int32)
    params = np.zeros((3, slots.NPARAM))
    params[:, slots.SHEAR] = (26e9, 0.0, 180e9)  # one material without a shear modulus
    diss, av, contact = (rng.uniform(0, 1e6, n) for _ in range(3))
    state = {k: rng.uniform(0, 1e5, n) for k in NAMES}
    dt = 1.7e-8
    args = (dt, sigma_n, pressure, S, D, rho, plastic)
    want = _reference(*args, params[mat, slots.SHEAR], diss, av, contact, state)
    got = _run(*args, mat, params, diss, av, contact, state)
    for name in NAMES:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    released = got["failure_release"] != state["failure_release"]
    assert released[20:60].all() and not released[:20].any() and not released[60:].any()


def test_failure_release_of_a_uniaxial_deviator_by_hand():
    # one point: sigma_n = diag(-3, 0, 0) GPa, pressure 1 GPa; its deviator is
    # diag(-2, 1, 1) GPa, S:S = 4 + 1 + 1 = 6 GPa^2; zeroed by the step with D = 0:
    # released = S:S / (4 G rho) = 6e18 / (4 * 26e9 * 2700) = 21,367.5 J/kg, minus the
    # step's plastic work 1,000 J/kg
    sigma_n = np.array([[-3e9, 0.0, 0.0, 0.0, 0.0, 0.0]])
    params = np.zeros((1, slots.NPARAM))
    params[0, slots.SHEAR] = 26e9
    zeros = np.zeros(1)
    state = {k: np.zeros(1) for k in NAMES}
    got = _run(1e-8, sigma_n, np.ones(1) * 1e9, np.zeros((1, 6)), np.zeros((1, 6)),
               np.full(1, 2700.0), np.full(1, 1000.0), np.zeros(1, np.int32), params,
               zeros, zeros, zeros, state)
    assert got["failure_release"][0] == np.float64(6e18 / (4 * 26e9 * 2700) - 1000.0)
    # the stress power at D = 0 and no heating: e unchanged
    assert got["e"][0] == 0.0


def test_energy_sums_against_numpy_and_by_hand():
    from solver.sph.energy import SUMS, energy_sums

    rng = np.random.default_rng(3)
    n = 1000
    m = rng.uniform(1e-6, 1e-5, n)
    v = rng.normal(0, 300, (n, 3))
    S = rng.normal(0, 2e8, (n, 6))
    rho = rng.uniform(2e3, 8e3, n)
    mat = rng.integers(0, 2, n).astype(np.int32)
    params = np.zeros((2, slots.NPARAM))
    params[:, slots.SHEAR] = (26e9, 0.0)  # the second material has no shear modulus
    counters = [rng.uniform(0, 1e5, n) for _ in range(7)]  # e, then the six counters
    got = dict(zip(SUMS, energy_sums(m, v, *counters[:1], S, rho, mat, params, *counters[1:]),
                   strict=True))
    g = params[mat, slots.SHEAR]
    s2 = (S[:, :3] ** 2).sum(axis=1) + 2.0 * (S[:, 3:] ** 2).sum(axis=1)
    want = {"kinetic": 0.5 * np.sum(m * (v ** 2).sum(axis=1)),
            "elastic_shear": np.sum(np.where(g > 0, m * s2 / (4.0 * np.where(g > 0, g, 1.0)
                                                              * rho), 0.0))}
    for name, c in zip(SUMS[1:8], counters, strict=True):
        want[name] = np.sum(m * c)
    for name in SUMS:
        assert got[name] == pytest.approx(want[name], rel=1e-12), name
    # one particle by hand: m 2 g at (3, 4, 0) m/s: 0.5 * 0.002 * 25 = 0.025 J; S = (1, 0, 0,
    # 0, 0, 1) MPa: S:S = 1e12 + 2e12 = 3e12 Pa^2, / (4 * 26e9 * 2500) * 0.002 = 2.3077e-5 J
    one = energy_sums(np.array([0.002]), np.array([[3.0, 4.0, 0.0]]), np.zeros(1),
                      np.array([[1e6, 0, 0, 0, 0, 1e6]]), np.array([2500.0]),
                      np.zeros(1, np.int32), params, *(np.zeros(1) for _ in range(6)))
    assert one[0] == pytest.approx(0.025, rel=1e-15)
    assert one[8] == pytest.approx(0.002 * 3e12 / (4 * 26e9 * 2500), rel=1e-15)
