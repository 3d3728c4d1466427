"""Tests of the analytic n = 1 polytrope (gpusph.analytic.polytrope)."""

from __future__ import annotations

import numpy as np
import pytest

from gpusph.analytic.polytrope import polytrope_n1

CASES = [(1.0, 1.0, 1.0), (2.5, 0.4, 3.0)]


def _radial_grid(R, n=400_001):
    return np.linspace(0.0, R, n)


def test_constants_for_unit_sphere():
    p = polytrope_n1()
    assert p.rho_c == pytest.approx(np.pi / 4.0, rel=1e-15)
    assert p.K == pytest.approx(2.0 / np.pi, rel=1e-15)
    assert p.alpha == pytest.approx(1.0 / np.pi, rel=1e-15)
    # Lane-Emden scale (Chandrasekhar eq. 1 of the module): alpha^2 = (n + 1) K rho_c^(1/n - 1) / (4 pi G)
    assert p.alpha ** 2 == pytest.approx(2.0 * p.K / (4.0 * np.pi * p.G), rel=1e-14)
    # K sets the central sound speed: 2 K rho_c = G M / R
    assert 2.0 * p.K * p.rho_c == pytest.approx(1.0, rel=1e-14)


@pytest.mark.parametrize("M, R, G", CASES)
def test_total_mass_by_integrating_density(M, R, G):
    p = polytrope_n1(M, R, G)
    r = _radial_grid(R)
    m_num = np.trapezoid(4.0 * np.pi * r * r * p.density(r), r)
    assert m_num == pytest.approx(M, rel=1e-9)
    assert p.enclosed_mass(R) == pytest.approx(M, rel=1e-14)
    assert p.enclosed_mass(3.0 * R) == M
    assert p.density(R) == pytest.approx(0.0, abs=1e-15 * p.rho_c)
    assert p.density(1.5 * R) == 0.0


@pytest.mark.parametrize("M, R, G", CASES)
def test_enclosed_mass_matches_cumulative_integral(M, R, G):
    p = polytrope_n1(M, R, G)
    r = _radial_grid(R)
    dm = 4.0 * np.pi * r * r * p.density(r)
    cum = np.concatenate(([0.0], np.cumsum(0.5 * (dm[1:] + dm[:-1]) * np.diff(r))))
    for frac in (0.05, 0.3, 0.6, 0.95):
        i = int(frac * (r.size - 1))
        assert p.enclosed_mass(r[i]) == pytest.approx(cum[i], rel=1e-8)
    # small-radius series: M(r) ~ 4 pi rho_c r^3 / 3
    r_small = 1e-4 * R
    assert p.enclosed_mass(r_small) == pytest.approx(4.0 * np.pi * p.rho_c * r_small ** 3 / 3.0, rel=1e-7)


@pytest.mark.parametrize("M, R, G", CASES)
def test_hydrostatic_equilibrium(M, R, G):
    p = polytrope_n1(M, R, G)
    for frac in (0.05, 0.2, 0.4, 0.6, 0.8, 0.95):
        r = frac * R
        d = 1e-5 * R
        dP_dr = (p.pressure(r + d) - p.pressure(r - d)) / (2.0 * d)
        rhs = -G * p.enclosed_mass(r) * p.density(r) / r ** 2
        assert dP_dr == pytest.approx(rhs, rel=1e-6)


@pytest.mark.parametrize("M, R, G", CASES)
def test_potential_solves_poisson_and_is_continuous(M, R, G):
    p = polytrope_n1(M, R, G)
    for r in np.array([0.1, 0.5, 0.9, 1.3, 2.0]) * R:
        d = 1e-5 * R
        dphi = (p.potential(r + d) - p.potential(r - d)) / (2.0 * d)
        assert dphi == pytest.approx(G * p.enclosed_mass(r) / r ** 2, rel=1e-6)
    eps = 1e-10 * R
    assert p.potential(R - eps) == pytest.approx(p.potential(R + eps), rel=1e-8)
    assert p.potential(R) == pytest.approx(-G * M / R, rel=1e-14)
    assert p.potential(0.0) == pytest.approx(-2.0 * G * M / R, rel=1e-14)   # 2 K rho_c = G M / R
    assert p.potential(4.0 * R) == pytest.approx(-G * M / (4.0 * R), rel=1e-14)


@pytest.mark.parametrize("M, R, G", CASES)
def test_potential_energy_by_quadrature(M, R, G):
    p = polytrope_n1(M, R, G)
    r = _radial_grid(R)
    dm_dr = 4.0 * np.pi * r * r * p.density(r)
    w_phi = 0.5 * np.trapezoid(p.potential(r) * dm_dr, r)
    with np.errstate(invalid="ignore", divide="ignore"):
        integrand = np.where(r > 0.0, -G * p.enclosed_mass(r) * dm_dr / np.where(r > 0.0, r, 1.0), 0.0)
    w_mass = np.trapezoid(integrand, r)
    exact = -0.75 * G * M * M / R
    assert p.potential_energy() == pytest.approx(exact, rel=1e-15)
    assert w_phi == pytest.approx(exact, rel=1e-8)
    assert w_mass == pytest.approx(exact, rel=1e-8)
    # virial theorem for a static sphere: 3 int P dV + W = 0, and E_int = int P dV / (gamma - 1)
    pdv = np.trapezoid(4.0 * np.pi * r * r * p.pressure(r), r)
    assert 3.0 * pdv == pytest.approx(-exact, rel=1e-8)
    assert p.thermal_energy() == pytest.approx(pdv, rel=1e-8)


@pytest.mark.parametrize("M, R, G", CASES)
def test_radius_of_mass_fraction_inverts_enclosed_mass(M, R, G):
    p = polytrope_n1(M, R, G)
    f = np.array([1e-9, 1e-4, 0.01, 0.1, 0.5, 0.9, 0.99, 0.999999])
    r = p.radius_of_mass_fraction(f)
    assert np.all(np.diff(r) > 0.0) and r[-1] < R
    np.testing.assert_allclose(p.enclosed_mass(r) / M, f, rtol=1e-10)
    r_in = np.linspace(0.01, 0.99, 50) * R
    np.testing.assert_allclose(p.radius_of_mass_fraction(p.enclosed_mass(r_in) / M), r_in, rtol=1e-10)
    assert p.radius_of_mass_fraction(0.0) == 0.0
    assert p.radius_of_mass_fraction(1.0) == pytest.approx(R, rel=1e-15)
    assert isinstance(p.radius_of_mass_fraction(0.9), float)
    np.testing.assert_array_equal(p.radial_positions_for_mass(f), r)
    with pytest.raises(ValueError):
        p.radius_of_mass_fraction(1.5)
    with pytest.raises(ValueError):
        p.radius_of_mass_fraction(-0.1)


def test_r90_for_unit_sphere():
    p = polytrope_n1()
    r90 = p.radius_of_mass_fraction(0.9)
    # (sin xi - xi cos xi) / pi = 0.9 at xi = pi r90
    xi = np.pi * r90
    assert (np.sin(xi) - xi * np.cos(xi)) / np.pi == pytest.approx(0.9, rel=1e-13)
    assert 0.84 < r90 < 0.86


@pytest.mark.parametrize("M, R, G", CASES)
def test_sound_crossing_time_against_brute_force(M, R, G):
    p = polytrope_n1(M, R, G)
    # Independent quadrature: r = R (1 - w^2) removes the (R - r)^(-1/2) surface singularity of 1 / c_s.
    w = np.linspace(0.0, 1.0, 200_001)
    r = R * (1.0 - w * w)
    cs = p.sound_speed(r)
    with np.errstate(divide="ignore", invalid="ignore"):
        integrand = np.where(w > 0.0, 2.0 * R * w / cs, 0.0)
    # the integrand tends to a finite limit at w -> 0; take it from the next points
    integrand[0] = 2.0 * integrand[1] - integrand[2]
    t_brute = np.trapezoid(integrand, w)
    t = p.sound_crossing_time()
    assert t == pytest.approx(t_brute, rel=1e-7)
    assert t == pytest.approx(p.sound_crossing_time(n_nodes=200), rel=1e-12)
    # scaling: t_sc proportional to sqrt(R^3 / (G M))
    assert t / p.dynamical_time() == pytest.approx(polytrope_n1().sound_crossing_time(), rel=1e-12)


def test_stretch_uniform_sphere_samples_mass_profile():
    p = polytrope_n1(mass=1.0, radius=2.0)
    rng = np.random.default_rng(3)
    n = 20_000
    pts = rng.normal(size=(n, 3))
    pts *= (2.0 * rng.random(n) ** (1.0 / 3.0) / np.linalg.norm(pts, axis=1))[:, None]   # uniform in radius 2
    center = np.array([5.0, -1.0, 0.5])
    out = p.stretch_uniform_sphere(pts + center, center=center)
    d_in = pts
    d_out = out - center
    # directions unchanged
    cosang = np.sum(d_in * d_out, axis=1) / (np.linalg.norm(d_in, axis=1) * np.linalg.norm(d_out, axis=1))
    np.testing.assert_allclose(cosang, 1.0, atol=1e-12)
    # each particle's enclosed-mass fraction is kept: M(r_new)/M = (r_old/R_uniform)^3
    r_old = np.linalg.norm(d_in, axis=1)
    r_new = np.linalg.norm(d_out, axis=1)
    np.testing.assert_allclose(p.enclosed_mass(r_new), (r_old / 2.0) ** 3, atol=1e-10)
    # so the empirical mass profile follows the polytrope (Kolmogorov-Smirnov distance ~ n^-1/2)
    r_sorted = np.sort(r_new)
    ks = np.max(np.abs(p.enclosed_mass(r_sorted) - np.arange(1, n + 1) / n))
    assert ks < 2.0 / np.sqrt(n)


def test_invalid_parameters():
    with pytest.raises(ValueError):
        polytrope_n1(mass=0.0)
    with pytest.raises(ValueError):
        polytrope_n1(radius=-1.0)
    with pytest.raises(ValueError):
        polytrope_n1(G=float("nan"))
