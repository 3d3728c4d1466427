"""Tests of the Sedov-Taylor similarity solution (gpusph.analytic.sedov)."""

import math

import numpy as np
import pytest

from gpusph.analytic.sedov import (sedov_alpha, sedov_beta, sedov_profile,
                                   sedov_reduced, shock_radius, shock_speed)

SIGMA = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}
CASES = [(5.0 / 3.0, 1), (5.0 / 3.0, 2), (5.0 / 3.0, 3), (1.4, 1), (1.4, 2), (1.4, 3)]
E, RHO0, T = 2.5, 1.3, 0.7


@pytest.mark.parametrize("gamma, dim, ref", [
    (5.0 / 3.0, 3, 1.15167),   # alpha = 0.4936 (standard SPH Sedov test value)
    (5.0 / 3.0, 2, 1.15379),
    (1.4, 3, 1.03275),         # Taylor (1950) / Sedov (1959): 1.033
    (1.4, 2, 1.00403),         # Kamm & Timmes (2007) Table 4: alpha = 0.984041
])
def test_beta_literature(gamma, dim, ref):
    assert sedov_beta(gamma, dim) == pytest.approx(ref, rel=1e-3)


def test_alpha_kamm_timmes():
    # Kamm & Timmes (2007), Table 4, gamma = 1.4 (planar value is for a half-space)
    assert sedov_alpha(1.4, 3) == pytest.approx(0.851072, rel=1e-5)
    assert sedov_alpha(1.4, 2) == pytest.approx(0.984041, rel=1e-4)
    assert sedov_alpha(1.4, 1) / 2.0 == pytest.approx(0.538548, rel=1e-3)


@pytest.mark.parametrize("gamma, dim", CASES)
def test_post_shock_jump(gamma, dim):
    R = shock_radius(E, RHO0, T, gamma, dim)
    U = shock_speed(E, RHO0, T, gamma, dim)
    assert U == pytest.approx(2.0 / (dim + 2.0) * R / T, rel=1e-14)
    rho, v, p = sedov_profile(np.array([R * (1 - 1e-12), R * (1 + 1e-9)]),
                              T, E, RHO0, gamma, dim)
    assert rho[0] == pytest.approx(RHO0 * (gamma + 1) / (gamma - 1), rel=1e-9)
    assert v[0] == pytest.approx(2.0 / (gamma + 1) * U, rel=1e-9)
    assert p[0] == pytest.approx(2.0 / (gamma + 1) * RHO0 * U * U, rel=1e-9)
    assert (rho[1], v[1], p[1]) == (RHO0, 0.0, 0.0)


def _radial_integral(y, r, dim):
    return np.trapezoid(y * SIGMA[dim] * r ** (dim - 1), r)


@pytest.mark.parametrize("gamma, dim", CASES)
def test_energy_and_mass(gamma, dim):
    R = shock_radius(E, RHO0, T, gamma, dim)
    r = np.linspace(0.0, R, 100001)
    rho, v, p = sedov_profile(r, T, E, RHO0, gamma, dim)
    energy = _radial_integral(0.5 * rho * v * v + p / (gamma - 1.0), r, dim)
    mass = _radial_integral(rho, r, dim)
    assert energy == pytest.approx(E, rel=1e-6)
    assert mass == pytest.approx(RHO0 * SIGMA[dim] * R ** dim / dim, rel=1e-6)


@pytest.mark.parametrize("gamma, dim", CASES)
def test_energy_flux_integral(gamma, dim):
    # Sedov's energy integral: (f - xi)(g f^2/2 + h/(gamma-1)) + h f = 0
    xi = np.linspace(1e-3, 1.0, 2001)
    f, g, h = sedov_reduced(xi, gamma, dim)
    res = (f - xi) * (0.5 * g * f * f + h / (gamma - 1.0)) + h * f
    assert np.max(np.abs(res)) < 1e-8


# Kamm & Timmes (2007) Table 3: gamma = 1.4 spherical, lambda = r/R and
# v/v2, rho/rho2, P/P2 (4 decimals)
KT3 = np.array([
    [0.9913, 0.9814, 0.8388, 0.9116],
    [0.9622, 0.9238, 0.4984, 0.7082],
    [0.9080, 0.8335, 0.2275, 0.5238],
    [0.8359, 0.7398, 0.0968, 0.4273],
    [0.7493, 0.6497, 0.0379, 0.3857],
    [0.5794, 0.4971, 0.0052, 0.3672],
    [0.3600, 0.3086, 0.0001, 0.3655],
    [0.1040, 0.0891, 0.0000, 0.3655],
])


def test_profile_kamm_timmes_table3():
    f, g, h = sedov_reduced(KT3[:, 0], 1.4, 3)
    f1, g1, h1 = sedov_reduced(1.0, 1.4, 3)
    np.testing.assert_allclose(f / f1, KT3[:, 1], atol=2e-4)
    np.testing.assert_allclose(g / g1, KT3[:, 2], atol=2e-4)
    np.testing.assert_allclose(h / h1, KT3[:, 3], atol=2e-4)


@pytest.mark.parametrize("gamma, dim, ref", [
    (1.4, 3, 0.3655),          # Kamm & Timmes (2007) Table 3
    (5.0 / 3.0, 3, 0.3062),
])
def test_central_pressure(gamma, dim, ref):
    R = shock_radius(E, RHO0, T, gamma, dim)
    rho, v, p = sedov_profile(np.array([0.0, 1e-6 * R, R]), T, E, RHO0, gamma, dim)
    assert p[0] / p[2] == pytest.approx(ref, abs=2e-4)
    assert p[1] == pytest.approx(p[0], rel=1e-12)
    assert rho[0] == 0.0 and v[0] == 0.0
    assert np.all(np.isfinite(rho)) and np.all(np.isfinite(p))


@pytest.mark.parametrize("gamma, dim", [(5.0 / 3.0, 2), (1.4, 3), (1.4, 1)])
def test_self_similarity(gamma, dim):
    t1, t2 = 0.3, 1.7
    R1, R2 = shock_radius(E, RHO0, [t1, t2], gamma, dim)
    assert R2 / R1 == pytest.approx((t2 / t1) ** (2.0 / (dim + 2.0)), rel=1e-13)
    xi = np.linspace(0.0, 1.3, 57)
    rho1, v1, p1 = sedov_profile(xi * R1, t1, E, RHO0, gamma, dim)
    rho2, v2, p2 = sedov_profile(xi * R2, t2, E, RHO0, gamma, dim)
    U1, U2 = shock_speed(E, RHO0, t1, gamma, dim), shock_speed(E, RHO0, t2, gamma, dim)
    np.testing.assert_allclose(rho1, rho2, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(v1 / U1, v2 / U2, rtol=1e-12)
    np.testing.assert_allclose(p1 / U1 ** 2, p2 / U2 ** 2, rtol=1e-12)


def test_monotone_and_shape():
    r = np.linspace(0.0, 1.0, 501)
    rho, v, p = sedov_profile(r, 1.0, 1.0, 1.0, 1.4, 3)
    assert rho.shape == v.shape == p.shape == r.shape and rho.dtype == np.float64
    R = shock_radius(1.0, 1.0, 1.0, 1.4, 3)
    inside = r < R
    assert np.all(np.diff(rho[inside]) >= 0) and np.all(np.diff(p[inside]) >= 0)


def test_invalid():
    with pytest.raises(ValueError):
        sedov_beta(1.0, 3)
    with pytest.raises(ValueError):
        sedov_beta(1.4, 4)
    with pytest.raises(NotImplementedError):
        sedov_beta(7.0, 3)     # not the standard case
