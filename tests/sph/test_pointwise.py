"""The step's per-particle updates against the numpy expressions they stand for, bit for bit.

Each kernel of :mod:`solver.sph.pointwise` claims numpy's result to the last bit (so a run does
not change when it moved from numpy to them, and does not depend on the thread count); the
references here are those numpy expressions, written out.
"""

from __future__ import annotations

import numpy as np
import pytest

from solver.sph import pointwise
from solver.sph.energy import double_dot


@pytest.fixture
def rng():
    return np.random.default_rng(7)


def _vectors(rng, n=1001):
    # magnitudes over many decades, so that a fused multiply-add or a reordering would show
    scale = 10.0 ** rng.uniform(-6, 4, (n, 1))
    return rng.standard_normal((n, 3)) * scale


def test_kick_is_numpy_and_holds_fixed_rows(rng):
    v, a = _vectors(rng), _vectors(rng) * 1e9
    fixed = rng.random(len(v)) < 0.1
    dt = 1.7e-8
    want = v + dt * a
    want[fixed] = 0.0
    pointwise.kick(v, a, dt, fixed)
    assert np.array_equal(v, want)


def test_kicked_is_numpy_and_leaves_its_input(rng):
    v, a = _vectors(rng), _vectors(rng) * 1e9
    fixed = rng.random(len(v)) < 0.1
    v0 = v.copy()
    half = 0.5 * 1.7e-8
    want = v + half * a
    want[fixed] = 0.0
    out = pointwise.kicked(v, a, half, fixed)
    assert np.array_equal(out, want)
    assert np.array_equal(v, v0)


def test_drift_is_numpy(rng):
    x, v = _vectors(rng) * 1e-6, _vectors(rng)
    want = x + 3.1e-9 * v
    pointwise.drift(x, v, 3.1e-9)
    assert np.array_equal(x, want)


def test_zero_fixed_touches_only_fixed_rows(rng):
    a = _vectors(rng)
    fixed = rng.random(len(a)) < 0.3
    want = a.copy()
    want[fixed] = 0.0
    pointwise.zero_fixed(a, fixed)
    assert np.array_equal(a, want)


def test_advance_density_is_the_numpy_step(rng):
    n = 997
    rho = 2700.0 * (1 + 0.1 * rng.standard_normal(n))
    rho_dot = 1e9 * rng.standard_normal(n)
    e = 1e5 * rng.random(n)
    sigma = 1e8 * rng.standard_normal((n, 6))
    D = 1e5 * rng.standard_normal((n, 6))
    L = 1e5 * rng.standard_normal((n, 3, 3))
    dt = 2.3e-8
    rho0 = rho.copy()
    rho_mid_want = rho0 + 0.5 * dt * rho_dot
    power = np.array([double_dot(*sigma[i], *D[i]) for i in range(n)]) / rho_mid_want
    e_want = e + dt * power
    rho_mid, e_pred, div_v = pointwise.advance_density(rho, rho_dot, e, sigma, D, L, dt)
    assert np.array_equal(rho_mid, rho_mid_want)
    assert np.array_equal(e_pred, e_want)
    assert np.array_equal(rho, rho0 + dt * rho_dot)
    assert np.array_equal(div_v, L[:, 0, 0] + L[:, 1, 1] + L[:, 2, 2])
