"""Tests of the exact Noh implosion solution (gpusph.analytic.noh)."""

import math

import numpy as np
import pytest

from gpusph.analytic.noh import (noh_post_shock, noh_shock_radius,
                                 noh_shock_speed, noh_solution)

SIGMA = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}


@pytest.mark.parametrize("dim, rho2", [(1, 4.0), (2, 16.0), (3, 64.0)])
def test_post_shock_density(dim, rho2):
    rho, v, p = noh_solution(np.array([0.0, 0.1, 0.19]), 0.6, dim=dim)
    np.testing.assert_allclose(rho, rho2, rtol=1e-14)
    np.testing.assert_array_equal(v, 0.0)
    # P2 = (gamma-1) rho2 e2 with e2 = v0^2/2
    np.testing.assert_allclose(p, rho2 / 3.0, rtol=1e-14)
    assert noh_post_shock(dim=dim) == pytest.approx((rho2, 0.0, rho2 / 3.0), rel=1e-14)


def test_shock_position():
    assert noh_shock_speed() == pytest.approx(1.0 / 3.0, rel=1e-15)
    assert noh_shock_speed(1.4, 2.0) == pytest.approx(0.4, rel=1e-15)
    t = 0.6
    rs = noh_shock_radius(t)
    assert rs == pytest.approx(0.2, rel=1e-15)
    rho, v, p = noh_solution(np.array([rs * (1 - 1e-12), rs * (1 + 1e-12)]), t, dim=3)
    assert rho[0] == pytest.approx(64.0) and v[0] == 0.0
    assert rho[1] == pytest.approx(16.0) and v[1] == -1.0 and p[1] == 0.0


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_pre_shock(dim):
    r = np.array([0.5, 1.0, 3.0])
    rho, v, p = noh_solution(r, 0.9, dim=dim, rho0=2.0, v0=1.5)
    np.testing.assert_allclose(rho, 2.0 * (1 + 1.5 * 0.9 / r) ** (dim - 1), rtol=1e-14)
    np.testing.assert_array_equal(v, -1.5)
    np.testing.assert_array_equal(p, 0.0)


@pytest.mark.parametrize("gamma", [5.0 / 3.0, 1.4])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_mass_conservation(gamma, dim):
    rho0, v0, t, R_big = 1.0, 1.0, 0.6, 1.0
    rs = float(noh_shock_radius(t, gamma, v0))
    r_in = np.linspace(0.0, rs, 2001)
    r_out = np.linspace(rs * (1 + 1e-14), R_big, 20001)
    mass = 0.0
    for r in (r_in, r_out):
        rho, _, _ = noh_solution(r, t, gamma, dim, rho0, v0)
        mass += np.trapezoid(rho * SIGMA[dim] * r ** (dim - 1), r)
    expected = rho0 * SIGMA[dim] * (R_big + v0 * t) ** dim / dim
    assert mass == pytest.approx(expected, rel=1e-6)


def test_initial_state_and_errors():
    rho, v, p = noh_solution(np.array([0.0, 1.0]), 0.0)
    np.testing.assert_array_equal(rho, 1.0)
    np.testing.assert_array_equal(v, -1.0)
    np.testing.assert_array_equal(p, 0.0)
    with pytest.raises(ValueError):
        noh_solution(np.array([1.0]), -1.0)
    with pytest.raises(ValueError):
        noh_solution(np.array([1.0]), 1.0, gamma=1.0)
    with pytest.raises(ValueError):
        noh_solution(np.array([1.0]), 1.0, dim=4)
