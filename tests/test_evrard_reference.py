"""Tests of the 1D spherical Lagrangian reference solver for Evrard's collapse (gpusph.analytic.evrard)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from gpusph.analytic.evrard import (evrard_collapse, evrard_initial_conditions, evrard_reference, lagrangian_sphere,
                                    radial_profile_l1, shell_gravity_force, shell_potential_energy, shock_radius)
from gpusph.analytic.polytrope import polytrope_n1

GAMMA = 5.0 / 3.0
U0 = 0.05


@functools.lru_cache(maxsize=None)
def _run(n, t_end, t_out):
    return evrard_collapse(n_zones=n, t_out=t_out, t_end=t_end)


def _initial_entropy(n):
    r, dm, u = evrard_initial_conditions(n)
    rho = dm / (4.0 * np.pi / 3.0 * (r[1:] ** 3 - r[:-1] ** 3))
    return (GAMMA - 1.0) * u * rho ** (1.0 - GAMMA)


# ---------------------------------------------------------------- gravity of the zoned sphere


def test_uniform_sphere_and_shell_energy():
    # one zone = uniform sphere: W = -3/5 G M^2 / R
    assert shell_potential_energy([0.0, 2.0], [3.0], G=0.5) == pytest.approx(-0.6 * 0.5 * 9.0 / 2.0, rel=1e-14)
    # many zones of a uniform sphere: still exact, whatever the zoning
    r = np.array([0.0, 0.1, 0.35, 0.36, 0.8, 1.0])
    dm = r[1:] ** 3 - r[:-1] ** 3                        # uniform density, M = 1
    assert shell_potential_energy(r, dm) == pytest.approx(-0.6, rel=1e-13)


@pytest.mark.parametrize("n", [100, 400])
def test_initial_potential_energy_matches_continuous_sphere(n):
    r, dm, u = evrard_initial_conditions(n)
    # rho ~ 1/r: E_pot = -G int M(r) dm / r = -(2/3) G M^2 / R
    assert shell_potential_energy(r, dm) == pytest.approx(-2.0 / 3.0, abs=1e-3 if n == 100 else 1e-4)
    assert np.sum(dm * u) == pytest.approx(U0, rel=1e-14)


def test_gravity_force_is_minus_gradient_of_potential_energy():
    rng = np.random.default_rng(1)
    n = 40
    r = np.concatenate(([0.0], np.sort(rng.random(n)) * 2.0 + 0.01))
    dm = rng.random(n) + 0.1
    F = shell_gravity_force(r, dm, G=1.3)
    for i in range(1, n + 1):
        d = 1e-6 * (r[i] - r[i - 1])
        rp, rm = r.copy(), r.copy()
        rp[i] += d
        rm[i] -= d
        fd = -(shell_potential_energy(rp, dm, G=1.3) - shell_potential_energy(rm, dm, G=1.3)) / (2.0 * d)
        assert F[i] == pytest.approx(fd, rel=1e-5, abs=1e-9 * np.abs(F).max())


def test_gravity_force_thin_shell_limit():
    # fine zones: F_i -> -G m_i M(<r_i) / r_i^2 with the node mass and the mass inside the node
    r, dm, _ = evrard_initial_conditions(4000)
    F = shell_gravity_force(r, dm)
    M_node = np.concatenate(([0.0], np.cumsum(dm)))
    m_node = 0.5 * (np.concatenate((dm, [0.0])) + np.concatenate(([0.0], dm)))
    i = np.arange(200, 4001, 200)
    np.testing.assert_allclose(F[i], -m_node[i] * M_node[i] / r[i] ** 2, rtol=2e-3)


# ---------------------------------------------------------------- the collapse


def test_mass_and_total_energy_conserved_through_t3():
    res = _run(200, 3.0, (0.8, 3.0))
    E = res.energy
    assert E["t"][0] == 0.0 and E["t"][-1] == pytest.approx(3.0, abs=1e-12)
    assert E["e_tot"][0] == pytest.approx(U0 - 2.0 / 3.0, abs=1e-3)
    drift = np.max(np.abs(E["e_tot"] - E["e_tot"][0])) / abs(E["e_tot"][0])
    assert drift < 5e-3
    # the energies really are exchanged: collapse, bounce and partial virialisation
    assert E["e_pot"].min() < -2.0 and E["e_int"].max() > 1.2 and E["e_kin"].max() > 0.3
    i_k, i_u = np.argmax(E["e_kin"]), np.argmax(E["e_int"])
    assert 0.7 < E["t"][i_k] < E["t"][i_u] < 1.4
    for t, prof in res.profiles.items():
        r = prof["r_edges"]
        vol = 4.0 * np.pi / 3.0 * (r[1:] ** 3 - r[:-1] ** 3)
        assert np.sum(prof["rho"] * vol) == pytest.approx(1.0, rel=1e-12)
        assert np.all(np.diff(r) > 0.0)
        np.testing.assert_allclose(prof["mass"], np.cumsum(res.dm) - 0.5 * res.dm, rtol=1e-14)
        np.testing.assert_allclose(prof["pressure"], prof["entropy"] * prof["rho"] ** GAMMA, rtol=1e-12)


def test_early_infall_follows_gravity_minus_pressure_gradient():
    # At t = 0: a = -G M(r)/r^2 - grad P / rho = -1 + (gamma - 1) u0 / r  (rho ~ 1/r, u uniform), so shortly
    # after the start v(r) = a(r) t, up to O(t^2) corrections; the surface rarefaction has not reached r < 0.9.
    t = 0.05
    res = _run(200, 0.8, (0.05, 0.8))
    prof = res.profiles[t]
    r, v = prof["r_edges"], prof["v_edges"]
    sel = (r > 0.2) & (r < 0.9)
    expected = (-1.0 + (GAMMA - 1.0) * U0 / r[sel]) * t
    np.testing.assert_allclose(v[sel], expected, rtol=1e-2)


def test_shock_at_t08_obeys_jump_conditions():
    res = _run(800, 0.8, (0.05, 0.8))
    prof = res.profiles[0.8]
    r, v, rho, P, u = prof["r"], prof["v_r"], prof["rho"], prof["pressure"], prof["u"]
    k = int(np.argmax(prof["q"]))
    rs = shock_radius(prof)
    assert rs == r[k] and 0.1 < rs < 0.25
    # fast infall ahead of the shock, nearly at rest behind it
    assert v[(r > 1.05 * rs) & (r < 1.5 * rs)].min() < -1.0
    assert np.abs(v[(r < 0.95 * rs) & (r > 0.6 * rs)]).max() < 0.5
    # states a few zones either side of the smeared front: 1 = pre-shock, 2 = post-shock
    pre, post = k + 3, k - 3
    assert prof["q"][pre] == 0.0 and prof["q"][post] < 0.01 * P[post]
    rho1, rho2, dv = rho[pre], rho[post], v[pre] - v[post]
    assert 2.5 < rho2 / rho1 < 4.0                    # gamma = 5/3: at most 4
    # Rankine-Hugoniot without the shock speed: mass + momentum give P2 - P1 = rho1 rho2 dv^2 / (rho2 - rho1),
    # and the Hugoniot energy relation u2 - u1 = (P1 + P2) (1/rho1 - 1/rho2) / 2
    assert P[post] - P[pre] == pytest.approx(rho1 * rho2 * dv ** 2 / (rho2 - rho1), rel=0.2)
    assert u[post] - u[pre] == pytest.approx(0.5 * (P[pre] + P[post]) * (1.0 / rho1 - 1.0 / rho2), rel=0.2)


def test_preshock_flow_is_adiabatic():
    res = _run(200, 0.8, (0.05, 0.8))
    prof = res.profiles[0.8]
    r, A = prof["r"], prof["entropy"]
    rs = shock_radius(prof)
    A0 = _initial_entropy(200)
    # the shock raises the entropy; ahead of it each zone keeps its initial entropy (no spurious heating)
    assert A[(r < 0.95 * rs) & (r > 0.85 * rs)].min() > 1.5 * A[(r > 1.1 * rs) & (r < 1.5 * rs)].max()
    pre = (r > 1.3 * rs) & (r < 0.9)
    np.testing.assert_allclose(A[pre], A0[pre], rtol=2e-3)


def test_profiles_converge_with_resolution():
    runs = {n: _run(n, 0.8, (0.05, 0.8)).profiles[0.8] for n in (100, 200, 400, 800)}
    ref = runs[800]
    err = {}
    for n in (100, 200, 400):
        err[n] = {k: radial_profile_l1(runs[n]["r"], runs[n][k], ref["r"], ref[k], r_range=(0.02, 0.9), relative=True)
                  for k in ("v_r", "rho", "entropy")}
    for k in ("v_r", "rho", "entropy"):
        assert err[200][k] < 0.75 * err[100][k]
        assert err[400][k] < 0.75 * err[200][k]
    assert err[400]["v_r"] < 0.05


def test_output_times_are_hit_exactly_and_result_access():
    res = evrard_collapse(n_zones=60, t_out=(0.0, 0.3, 0.45), t_end=0.5, energy_every=0.1)
    assert sorted(res.profiles) == [0.0, 0.3, 0.45]
    assert res["profiles"] is res.profiles and res["n_steps"] == res.n_steps > 0
    p0 = res.profiles[0.0]
    np.testing.assert_array_equal(p0["v_r"], 0.0)
    np.testing.assert_allclose(p0["u"], U0)
    # equal-mass zones of M(r) = r^2; each zone's mass-midpoint radius lies inside it
    np.testing.assert_allclose(np.cumsum(res.dm), p0["r_edges"][1:] ** 2, rtol=1e-14)
    assert np.all((p0["r"] > p0["r_edges"][:-1]) & (p0["r"] < p0["r_edges"][1:]))
    assert np.all(np.diff(res.energy["t"]) > 0.0) and res.energy["t"][-1] == pytest.approx(0.5)
    assert len(res.energy["t"]) >= 6


def test_reference_is_memoised():
    a = evrard_reference(n_zones=50, t_out=(0.2,), t_end=0.2)
    b = evrard_reference(n_zones=50, t_out=(0.2,), t_end=0.2)
    assert a is b and 0.2 in a.profiles


# ---------------------------------------------------------------- the same scheme on a hydrostatic polytrope


def test_lagrangian_scheme_keeps_n1_polytrope_static():
    poly = polytrope_n1()
    n = 100
    r = poly.radial_positions_for_mass(np.arange(n + 1) / n)
    dm = np.full(n, 1.0 / n)
    rho = dm / (4.0 * np.pi / 3.0 * (r[1:] ** 3 - r[:-1] ** 3))
    u = poly.K * rho                      # P = K rho^2 = (gamma - 1) rho u with gamma = 2
    t_sc = poly.sound_crossing_time()
    times = tuple(np.linspace(0.5, 3.0, 11) * t_sc)
    res = lagrangian_sphere(r, dm, u, gamma=2.0, t_end=times[-1], t_out=times)
    r90 = poly.radius_of_mass_fraction(0.9)
    m_edges = np.concatenate(([0.0], np.cumsum(dm)))
    for prof in res.profiles.values():
        r90_num = np.interp(0.9, m_edges, prof["r_edges"])
        assert r90_num == pytest.approx(r90, rel=5e-3)
        assert np.abs(prof["v_edges"][:-1]).max() < 0.05      # c_s(0) = 1: residual motions stay tiny
    E = res.energy
    assert E["e_pot"][0] == pytest.approx(poly.potential_energy(), rel=1e-3)
    assert E["e_int"][0] == pytest.approx(poly.thermal_energy(), rel=1e-3)
    assert np.ptp(E["e_tot"]) < 1e-6


# ---------------------------------------------------------------- profile comparison helper


def test_radial_profile_l1():
    ref_r = np.logspace(-3, 0, 200)
    ref = np.log(ref_r) * 2.0 + 1.0                  # linear in log r: log interpolation is exact
    r = np.logspace(-2.5, -0.1, 57)
    vals = np.log(r) * 2.0 + 1.0
    assert radial_profile_l1(r, vals, ref_r, ref, r_range=(0.005, 0.9)) == pytest.approx(0.0, abs=1e-12)
    assert radial_profile_l1(r, vals + 0.25, ref_r, ref, r_range=(0.005, 0.9)) == pytest.approx(0.25, rel=1e-12)
    sel = (r >= 0.01) & (r <= 0.5)
    rel = radial_profile_l1(r, 1.1 * vals, ref_r, ref, r_range=(0.01, 0.5), relative=True)
    assert rel == pytest.approx(0.1 * np.mean(np.abs(vals[sel])) / np.mean(np.abs(vals[sel])), rel=1e-12)
    with pytest.raises(ValueError):
        radial_profile_l1(r, vals, ref_r, ref, r_range=(2.0, 3.0))
    with pytest.raises(ValueError):
        radial_profile_l1(r, vals, ref_r[::-1], ref)
