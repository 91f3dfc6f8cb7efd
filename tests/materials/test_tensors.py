"""The tensors module: storage order, von Mises, equivalent strain rate, Jaumann rotation."""

import math

import numpy as np
import pytest

from solver import results, tensors
from solver.materials import strength


def test_storage_order_round_trip_and_positions():
    t = np.arange(1.0, 7.0)  # xx=1, yy=2, zz=3, xy=4, yz=5, zx=6
    m = tensors.to_matrix(t)
    assert np.array_equal(m, [[1, 4, 6], [4, 2, 5], [6, 5, 3]])
    assert np.array_equal(tensors.from_matrix(m), t)
    many = np.random.default_rng(0).standard_normal((5, 4, 6))
    assert np.array_equal(tensors.from_matrix(tensors.to_matrix(many)), many)
    for k, name in enumerate(tensors.SYMMETRIC_COMPONENTS):
        a, b = "xyz".index(name[0]), "xyz".index(name[1])
        assert tensors.SYMMETRIC_INDEX[a, b] == tensors.SYMMETRIC_INDEX[b, a] == k
    w = tensors.spin_matrix([1.0, 2.0, 3.0])  # W_xy, W_yz, W_zx
    assert np.array_equal(w, [[0, 1, -3], [-1, 0, 2], [3, -2, 0]])


def test_from_matrix_keeps_the_symmetric_part():
    m = np.array([[1.0, 2.0, 0.0], [4.0, 5.0, 6.0], [2.0, 0.0, 9.0]])
    assert np.array_equal(tensors.from_matrix(m), [1.0, 5.0, 9.0, 3.0, 3.0, 1.0])


def test_von_mises_of_uniaxial_stress_and_pure_shear():
    sigma, tau = 300e6, 100e6
    uniaxial = np.array([2.0, -1.0, -1.0, 0.0, 0.0, 0.0]) * sigma / 3.0  # deviator of sigma e_x e_x
    shear = np.array([0.0, 0.0, 0.0, 0.0, tau, 0.0])
    for vm in (tensors.von_mises, strength.von_mises):  # the numpy formula and its compiled twin
        assert vm(*uniaxial) == pytest.approx(sigma, rel=1e-15)
        assert vm(*shear) == pytest.approx(math.sqrt(3.0) * tau, rel=1e-15)
    both = np.vstack([uniaxial, shear])
    expected = [tensors.von_mises(*uniaxial), tensors.von_mises(*shear)]
    assert np.array_equal(tensors.von_mises_field(both), expected)
    assert np.array_equal(results.von_mises(both), expected)


def test_compiled_and_array_von_mises_agree_bit_for_bit():
    S = np.random.default_rng(1).standard_normal((1000, 6)) * 1e8
    point = np.array([strength.von_mises(*s) for s in S])
    assert np.array_equal(point, tensors.von_mises_field(S))


def test_equivalent_strain_rate_of_incompressible_tension_and_shear():
    rate = 1e3
    tension = (rate, -0.5 * rate, -0.5 * rate, 0.0, 0.0, 0.0)
    gamma_dot = 2e3  # engineering shear rate: D_xy = gamma_dot / 2
    shear = (0.0, 0.0, 0.0, 0.5 * gamma_dot, 0.0, 0.0)
    for f in (tensors.equivalent_strain_rate, strength.equivalent_strain_rate):
        assert f(*tension) == pytest.approx(rate, rel=1e-15)
        assert f(*shear) == pytest.approx(gamma_dot / math.sqrt(3.0), rel=1e-15)
        assert f(5.0, 5.0, 5.0, 0.0, 0.0, 0.0) == 0.0  # volumetric only


def test_one_jaumann_step_is_s_plus_dt_times_ws_minus_sw():
    rng = np.random.default_rng(2)
    s6, w3, dt = rng.standard_normal(6), rng.standard_normal(3), 0.1
    S, W = tensors.to_matrix(s6), tensors.spin_matrix(w3)
    expected = tensors.from_matrix(S + dt * (W @ S - S @ W))
    for rotate in (tensors.jaumann_rotate, strength.jaumann_rotate):
        assert np.allclose(rotate(*s6, *w3, dt), expected, rtol=0.0, atol=1e-15)


def test_jaumann_steps_of_a_rotating_stress_converge_to_the_closed_form():
    # constant spin W_xy = w: S(t) = R S0 R^T with R = expm(W t) = rotation by -w t about z
    w, t_end = 1e4, 1e-4  # total angle 1 rad
    s0 = np.array([200e6, -100e6, -100e6, 50e6, 30e6, -20e6])
    c, s = math.cos(w * t_end), math.sin(w * t_end)
    R = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    exact = tensors.from_matrix(R @ tensors.to_matrix(s0) @ R.T)

    def error(n):
        x = tuple(s0)
        for _ in range(n):
            x = tensors.jaumann_rotate(*x, w, 0.0, 0.0, t_end / n)
        return np.abs(np.array(x) - exact).max() / 200e6

    e1, e2 = error(2000), error(4000)
    assert e1 < 1e-3
    assert e1 / e2 == pytest.approx(2.0, rel=0.01)  # first order in dt: the explicit step
    # zz is untouched by a rotation about z
    assert tensors.jaumann_rotate(*s0, w, 0.0, 0.0, 1e-6)[2] == s0[2]


def test_double_dot_is_the_full_contraction_of_the_matrices():
    a = np.arange(1.0, 7.0)                      # xx 1, yy 2, zz 3, xy 4, yz 5, zx 6
    b = np.array([0.5, -1.0, 2.0, 3.0, -0.25, 1.5])
    # by hand: 0.5 - 2 + 6 + 2 (12 - 1.25 + 9) = 4.5 + 39.5 = 44
    assert tensors.double_dot(*a, *b) == 44.0
    assert tensors.double_dot(*a, *b) == np.sum(tensors.to_matrix(a) * tensors.to_matrix(b))
    from solver.sph.energy import double_dot  # the compiled one the kernels call
    assert double_dot(*a, *b) == 44.0
