"""gpusph.analytic.riemann against the published exact solutions and the jump conditions, wave by wave.

Star states: Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics" (3rd ed. 2009), Table 4.2 (p*) and
Table 4.3 (u*, rho*_L, rho*_R) for the five tests of Table 4.1, gamma = 1.4. Every wave speed the solver reports
is checked against what these published numbers imply on their own:

    shock      S = (rho* u* - rho_K u_K) / (rho* - rho_K)        (Rankine-Hugoniot, mass)
    fan        head u_K -+ c_K, tail u* -+ c_K (p*/p_K)^((gamma - 1)/(2 gamma))
    contact    u*

and the sampled profile must switch state exactly there (probed 0.1% either side of the published speed). The
published values carry about 6 good digits, which bounds how well a speed derived from them is known (2e-4 of
the fastest wave; measured at most 3.7e-5); a shock speed 1% off fails every shock check.
"""

import math

import numpy as np
import pytest

from gpusph.analytic.riemann import sample, star_densities, star_state, wave_positions

GAMMA = 1.4
# Table 4.1 data (rho_L, u_L, p_L, rho_R, u_R, p_R) and Tables 4.2/4.3 (p*, u*, rho*_L, rho*_R)
TORO = {
    1: ((1.0, 0.0, 1.0, 0.125, 0.0, 0.1), (0.30313, 0.92745, 0.42632, 0.26557)),
    2: ((1.0, -2.0, 0.4, 1.0, 2.0, 0.4), (0.00189, 0.00000, 0.02185, 0.02185)),
    3: ((1.0, 0.0, 1000.0, 1.0, 0.0, 0.01), (460.894, 19.5975, 0.57506, 5.99924)),
    4: ((1.0, 0.0, 0.01, 1.0, 0.0, 100.0), (46.0950, -6.19633, 5.99242, 0.57511)),
    5: ((5.99924, 19.5975, 460.894, 5.99242, -6.19633, 46.0950), (1691.64, 8.68975, 14.2823, 31.0426)),
}
# the waves of each test: (left wave, right wave)
WAVES = {1: ("fan", "shock"), 2: ("fan", "fan"), 3: ("fan", "shock"), 4: ("shock", "fan"), 5: ("shock", "shock")}


def published(ref):
    """How well a tabulated value is known: Toro's tables carry 6 significant digits, not all of them right
    (test 5: u* = 8.68975 against the 8.689774 that the tabulated input gives; 1691.64 against 1691.647; test 2's
    p* is printed as 0.00189): 1e-5 relative, 5e-6 absolute."""
    return max(1e-5 * abs(ref), 5e-6)


@pytest.mark.parametrize("test", TORO)
def test_star_state_against_toro_tables(test):
    data, (p_ref, u_ref, rho_l_ref, rho_r_ref) = TORO[test]
    p_star, u_star = star_state(*data, GAMMA)
    rho_l, rho_r = star_densities(*data, GAMMA)
    for value, ref in ((p_star, p_ref), (u_star, u_ref), (rho_l, rho_l_ref), (rho_r, rho_r_ref)):
        assert abs(value - ref) <= published(ref), (value, ref)


def expected_speeds(test):
    """The wave speeds implied by the published star state alone."""
    (rho_l, u_l, p_l, rho_r, u_r, p_r), (p_s, u_s, rho_sl, rho_sr) = TORO[test]
    c_l, c_r = math.sqrt(GAMMA * p_l / rho_l), math.sqrt(GAMMA * p_r / rho_r)
    z = (GAMMA - 1) / (2 * GAMMA)
    left, right = WAVES[test]
    speeds = {"contact": u_s}
    if left == "shock":
        speeds["left_shock"] = (rho_sl * u_s - rho_l * u_l) / (rho_sl - rho_l)
    else:
        speeds["left_head"] = u_l - c_l
        speeds["left_tail"] = u_s - c_l * (p_s / p_l) ** z
    if right == "shock":
        speeds["right_shock"] = (rho_sr * u_s - rho_r * u_r) / (rho_sr - rho_r)
    else:
        speeds["right_head"] = u_r + c_r
        speeds["right_tail"] = u_s + c_r * (p_s / p_r) ** z
    return speeds


@pytest.mark.parametrize("test", TORO)
def test_wave_speeds_from_the_jump_conditions(test):
    data, _ = TORO[test]
    t = 0.1
    positions = wave_positions(*data, GAMMA, t)
    expected = expected_speeds(test)
    assert set(positions) == set(expected)
    scale = max(abs(s) for s in expected.values())
    for key, speed in expected.items():
        # 1e-4 of the fastest wave: what the published digits determine (measured worst 3.7e-5: test 2's fan
        # tails, from its 3-digit p*; shocks 1e-5)
        assert abs(positions[key] / t - speed) <= 1e-4 * scale, (key, positions[key] / t, speed)
    if test == 1:  # Sod's shock, as usually quoted
        assert positions["right_shock"] / t == pytest.approx(1.75216, abs=2e-5)


@pytest.mark.parametrize("test", TORO)
def test_sampled_profile_switches_state_at_the_published_speeds(test):
    """0.1% (of the fastest speed) either side of each published shock and contact speed, the sampled
    solution is the state of that side: undisturbed ahead of a shock, the star state behind it."""
    data, (p_s, u_s, rho_sl, rho_sr) = TORO[test]
    rho_l, u_l, p_l, rho_r, u_r, p_r = data
    t = 0.25
    speeds = expected_speeds(test)
    eps = 1e-3 * max(abs(s) for s in speeds.values())
    for key, outside, inside in (("left_shock", (rho_l, u_l, p_l), (rho_sl, u_s, p_s)),
                                 ("right_shock", (rho_r, u_r, p_r), (rho_sr, u_s, p_s))):
        if key not in speeds:
            continue
        sign = -1 if key == "left_shock" else 1
        x = np.array([(speeds[key] + sign * eps) * t, (speeds[key] - sign * eps) * t])
        rho, u, p = sample(*data, GAMMA, x, t)
        assert (rho[0], u[0], p[0]) == pytest.approx(outside, rel=1e-12)
        for value, ref in zip((rho[1], u[1], p[1]), inside):
            assert abs(value - ref) <= published(ref)
    x = np.array([(speeds["contact"] - eps) * t, (speeds["contact"] + eps) * t])
    rho, u, p = sample(*data, GAMMA, x, t)
    for value, ref in zip(rho, (rho_sl, rho_sr)):
        assert abs(value - ref) <= published(ref)


@pytest.mark.parametrize("test", [1, 3, 4, 5])
def test_solver_shocks_satisfy_rankine_hugoniot(test):
    """The solver's own shocks conserve mass, momentum and energy in the shock frame (to round-off)."""
    data, _ = TORO[test]
    rho_l, u_l, p_l, rho_r, u_r, p_r = data
    p_s, u_s = star_state(*data, GAMMA)
    rho_sl, rho_sr = star_densities(*data, GAMMA)
    t = 1.0
    positions = wave_positions(*data, GAMMA, t)
    for key, (rho, u, p), rho_star in (("left_shock", (rho_l, u_l, p_l), rho_sl),
                                       ("right_shock", (rho_r, u_r, p_r), rho_sr)):
        if key not in positions:
            continue
        s = positions[key] / t
        a, b = rho * (u - s), rho_star * (u_s - s)  # mass flux through the shock
        assert b == pytest.approx(a, rel=1e-9)
        assert rho_star * (u_s - s) ** 2 + p_s == pytest.approx(rho * (u - s) ** 2 + p, rel=1e-9)
        enthalpy = GAMMA / (GAMMA - 1)
        assert 0.5 * (u_s - s) ** 2 + enthalpy * p_s / rho_star == pytest.approx(
            0.5 * (u - s) ** 2 + enthalpy * p / rho, rel=1e-9)
