"""Tests of the Gresho-Chan vortex (gpusph.analytic.gresho)."""

import math

import numpy as np
import pytest

from gpusph.analytic.gresho import (azimuthal_velocity, gresho_l1,
                                    gresho_pressure, gresho_velocity)


def test_velocity_values():
    r = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    np.testing.assert_allclose(gresho_velocity(r), [0.0, 0.5, 1.0, 0.5, 0.0, 0.0],
                               atol=1e-15)


@pytest.mark.parametrize("r0", [0.2, 0.4])
def test_pressure_continuity(r0):
    eps = 1e-12
    lo, hi = gresho_pressure(np.array([r0 - eps, r0 + eps]))
    assert abs(hi - lo) < 1e-10


def test_pressure_values():
    assert gresho_pressure(0.0) == 5.0
    assert gresho_pressure(0.0, p0=2.0) == 2.0
    assert gresho_pressure(0.2) == pytest.approx(5.5, rel=1e-15)
    assert gresho_pressure(1.0) == pytest.approx(3.0 + 4.0 * math.log(2.0), rel=1e-15)


def test_radial_balance():
    # dP/dr = rho v_phi^2 / r with rho = 1, by central differences
    r = np.linspace(0.01, 0.7, 691)
    r = r[(np.abs(r - 0.2) > 2e-3) & (np.abs(r - 0.4) > 2e-3)]
    h = 1e-5
    dpdr = (gresho_pressure(r + h) - gresho_pressure(r - h)) / (2 * h)
    np.testing.assert_allclose(dpdr, gresho_velocity(r) ** 2 / r, rtol=1e-7, atol=1e-8)


def test_l1():
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-0.5, 0.5, (2, 4000))
    r = np.hypot(x, y)
    vphi = gresho_velocity(r)
    vx, vy = -vphi * y / r, vphi * x / r
    r2, vphi2 = azimuthal_velocity(x, y, vx, vy)
    assert gresho_l1(r2, vphi2) < 1e-14
    assert gresho_l1(r, vphi) == 0.0
    # a uniform offset of 0.01 gives l1 = 0.01
    assert gresho_l1(r, vphi + 0.01) == pytest.approx(0.01, rel=1e-10)
    # particles outside (r_min, r_max) are ignored
    bad = vphi + np.where((r <= 0.02) | (r >= 0.6), 10.0, 0.0)
    assert gresho_l1(r, bad) == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError):
        gresho_l1(r, vphi, r_min=2.0, r_max=3.0)
