"""Tests of the exact Riemann solver against Toro (2009), Tables 4.2/4.3."""

import math

import numpy as np
import pytest

from gpusph.analytic.riemann import sample, star_densities, star_state, wave_positions

GAMMA = 1.4
SOD = (1.0, 0.0, 1.0, 0.125, 0.0, 0.1)

# (rho_l, u_l, p_l, rho_r, u_r, p_r), (p*, u*, rho*_L, rho*_R) -- Toro Table 4.3
TORO_TESTS = [
    (SOD, (0.30313, 0.92745, 0.42632, 0.26557)),
    ((1.0, -2.0, 0.4, 1.0, 2.0, 0.4), (0.00189, 0.0, None, None)),
    ((1.0, 0.0, 1000.0, 1.0, 0.0, 0.01), (460.894, 19.5975, 0.57506, 5.99924)),
    ((1.0, 0.0, 0.01, 1.0, 0.0, 100.0), (46.0950, -6.19633, 5.99242, 0.57511)),
    ((5.99924, 19.5975, 460.894, 5.99242, -6.19633, 46.0950),
     (1691.64, 8.68975, 14.2823, 31.0426)),
]


def _close(value, ref):
    # relative 1e-4 as quoted by Toro; absolute 1e-5 for the near-zero values of test 2
    return value == pytest.approx(ref, rel=1e-4, abs=1e-5)


@pytest.mark.parametrize("data, ref", TORO_TESTS, ids=[f"toro{i}" for i in range(1, 6)])
def test_star_state_toro(data, ref):
    p_star, u_star = star_state(*data, GAMMA)
    rho_sl, rho_sr = star_densities(*data, GAMMA)
    assert _close(p_star, ref[0])
    assert _close(u_star, ref[1])
    if ref[2] is not None:
        assert _close(rho_sl, ref[2])
        assert _close(rho_sr, ref[3])


@pytest.mark.parametrize("data, ref", TORO_TESTS, ids=[f"toro{i}" for i in range(1, 6)])
def test_star_pressure_is_root_of_pressure_function(data, ref):
    """u* computed from the left and from the right wave must agree (eq. 4.9)."""
    rho_l, u_l, p_l, rho_r, u_r, p_r = data
    p_star, u_star = star_state(*data, GAMMA)

    def f(p, rho, pk):
        c = math.sqrt(GAMMA * pk / rho)
        if p > pk:
            a, b = 2 / ((GAMMA + 1) * rho), (GAMMA - 1) / (GAMMA + 1) * pk
            return (p - pk) * math.sqrt(a / (p + b))
        return 2 * c / (GAMMA - 1) * ((p / pk) ** ((GAMMA - 1) / (2 * GAMMA)) - 1)

    u_from_left = u_l - f(p_star, rho_l, p_l)
    u_from_right = u_r + f(p_star, rho_r, p_r)
    scale = max(abs(u_l), abs(u_r), math.sqrt(GAMMA * max(p_l, p_r) / min(rho_l, rho_r)))
    assert abs(u_from_left - u_from_right) < 1e-10 * scale
    assert abs(u_star - 0.5 * (u_from_left + u_from_right)) < 1e-10 * scale


def test_sod_profile_waves():
    t = 0.2
    x = np.linspace(-0.5, 0.5, 200001)
    rho, u, p = sample(*SOD, GAMMA, x, t)
    assert rho.dtype == u.dtype == p.dtype == np.float64

    # Shock speed from the Rankine-Hugoniot mass jump, density from the Hugoniot.
    p_star, u_star = star_state(*SOD, GAMMA)
    rho_r, p_r = SOD[3], SOD[5]
    ratio = p_star / p_r
    rho_sr = rho_r * ((GAMMA + 1) * ratio + (GAMMA - 1)) / ((GAMMA - 1) * ratio + (GAMMA + 1))
    s_shock = rho_sr * u_star / (rho_sr - rho_r)
    assert s_shock == pytest.approx(1.7522, abs=1e-4)
    dx = x[1] - x[0]
    x_shock = x[np.argmax(np.abs(np.diff(p)))]  # largest pressure jump
    assert abs(x_shock - s_shock * t) <= dx
    assert np.all(rho[x > s_shock * t + dx] == rho_r)
    assert np.allclose(rho[(x > u_star * t + dx) & (x < s_shock * t - dx)], rho_sr, rtol=1e-12)

    # Rarefaction head at -c_L t: undisturbed to its left, disturbed right after it.
    x_head = -math.sqrt(GAMMA * SOD[2] / SOD[0]) * t
    assert np.all(rho[x < x_head] == SOD[0])
    assert np.all(rho[x > x_head + dx][:10] < SOD[0])
    assert wave_positions(*SOD, GAMMA, t)["left_head"] == pytest.approx(x_head, rel=1e-14)
    assert wave_positions(*SOD, GAMMA, t)["right_shock"] == pytest.approx(s_shock * t, rel=1e-12)

    # Velocity is monotone through the fan and p is continuous at its tail.
    fan = (x > x_head) & (x < wave_positions(*SOD, GAMMA, t)["left_tail"])
    assert np.all(np.diff(u[fan]) > 0)
    tail = wave_positions(*SOD, GAMMA, t)["left_tail"]
    _, _, p_tail = sample(*SOD, GAMMA, np.array([tail - 1e-9, tail + 1e-9]), t)
    assert p_tail == pytest.approx([p_star, p_star], rel=1e-7)


def test_sod_conservation():
    """Integrals of the exact solution match initial values plus boundary fluxes."""
    rho_l, u_l, p_l, rho_r, u_r, p_r = SOD
    t, a, b, n = 0.2, -1.0, 1.0, 400000
    dx = (b - a) / n
    x = a + (np.arange(n) + 0.5) * dx  # cell midpoints
    rho, u, p = sample(*SOD, GAMMA, x, t)
    energy = p / (GAMMA - 1) + 0.5 * rho * u**2

    def e0(rho, u, p):
        return p / (GAMMA - 1) + 0.5 * rho * u**2

    mass0 = -a * rho_l + b * rho_r
    mom0 = -a * rho_l * u_l + b * rho_r * u_r
    ene0 = -a * e0(rho_l, u_l, p_l) + b * e0(rho_r, u_r, p_r)
    # Fluxes through the undisturbed boundaries: only the pressure term is nonzero for Sod.
    mass_t = mass0 + t * (rho_l * u_l - rho_r * u_r)
    mom_t = mom0 + t * ((rho_l * u_l**2 + p_l) - (rho_r * u_r**2 + p_r))
    ene_t = ene0 + t * ((e0(rho_l, u_l, p_l) + p_l) * u_l - (e0(rho_r, u_r, p_r) + p_r) * u_r)

    assert mom_t == pytest.approx((p_l - p_r) * t)
    assert np.sum(rho) * dx == pytest.approx(mass_t, abs=5e-6)
    assert np.sum(rho * u) * dx == pytest.approx(mom_t, abs=5e-6)
    assert np.sum(energy) * dx == pytest.approx(ene_t, abs=5e-6)


def test_symmetric_double_rarefaction():
    x = np.linspace(-1, 1, 2001)
    rho, u, p = sample(1.0, -2.0, 0.4, 1.0, 2.0, 0.4, GAMMA, x, 0.15)
    assert np.allclose(rho, rho[::-1], rtol=1e-12)
    assert np.allclose(u, -u[::-1], rtol=1e-12, atol=1e-12)
    assert np.allclose(p, p[::-1], rtol=1e-12)
    assert p.min() == pytest.approx(star_state(1.0, -2.0, 0.4, 1.0, 2.0, 0.4, GAMMA)[0])


def test_right_rarefaction_and_offset_x0():
    """Toro test 4 mirrored is test 3: the right fan must mirror the left one."""
    x = np.linspace(-0.5, 0.5, 1001)
    t3 = sample(1.0, 0.0, 1000.0, 1.0, 0.0, 0.01, GAMMA, 0.3 + x, 0.01, x0=0.3)
    t3m = sample(1.0, 0.0, 0.01, 1.0, 0.0, 1000.0, GAMMA, 0.3 - x, 0.01, x0=0.3)
    assert np.allclose(t3[0][1:-1], t3m[0][1:-1], rtol=1e-12)
    assert np.allclose(t3[1][1:-1], -t3m[1][1:-1], rtol=1e-12)
    assert np.allclose(t3[2][1:-1], t3m[2][1:-1], rtol=1e-12)


def test_t_zero_returns_initial_state():
    x = np.linspace(-1, 1, 11) + 0.25
    rho, u, p = sample(*SOD, GAMMA, x, 0.0, x0=0.25)
    left = x < 0.25
    assert np.all(rho[left] == 1.0) and np.all(rho[~left] == 0.125)
    assert np.all(u == 0.0)
    assert np.all(p[left] == 1.0) and np.all(p[~left] == 0.1)


def test_vacuum_raises():
    with pytest.raises(ValueError, match="vacuum"):
        star_state(1.0, -4.0, 0.4, 1.0, 4.0, 0.4, GAMMA)
    with pytest.raises(ValueError, match="vacuum"):
        sample(1.0, -4.0, 0.4, 1.0, 4.0, 0.4, GAMMA, np.zeros(3), 0.1)


def test_invalid_input_raises():
    with pytest.raises(ValueError):
        star_state(-1.0, 0.0, 1.0, 0.125, 0.0, 0.1, GAMMA)
    with pytest.raises(ValueError):
        star_state(*SOD, 1.0)
    with pytest.raises(ValueError):
        sample(*SOD, GAMMA, np.zeros(3), -0.1)
