"""The Noh implosion scene against the exact solution (post-shock density 4, 16, 64; shock at t/3).

Measured at t = 0.6 (f64, Warp and Taichi agree to 1e-12; 2D/3D glass), post-shock density over
0.1 R_s < r < 0.8 R_s and the shock radius from the velocity profile, with the scene's default viscosity
(the reconstructed jump, physics.reconstruction) and, where it says so, the seed's raw-jump viscosity:

    1D n = 100 (200 particles):   rho_2 = 3.995 (-0.12%), shock radius +2.9%, energy error 1.4e-3, at rest
                                  (seed's viscosity: 3.998, +3.1%, 5.7e-4)
    2D n =  40 (5025 particles):  rho_2 = 14.77 (-7.7%), shock radius +6.7%  (seed's: 14.36, +8.3%)
    3D n =  12 (7227 particles):  rho_2 = 41.3 (-35%), shock radius +25%; seed's viscosity 15.2 (-76%), +68%
                                  (far too coarse for 3D: regression bounds; the README has the convergence)

Bounds are the measurements plus ~15-20%.
"""

import pytest

from gpusph.run import run_scene


def noh(target, dim, n, settings=()):
    backend, device = target
    summary = run_scene("noh", dim=dim, n=n, backend=backend, device=device, progress=False, settings=settings)
    return summary["metrics"], summary


def test_noh_1d(target):
    metrics, summary = noh(target, 1, 100)
    assert metrics["post_shock_density_exact"] == 4.0
    assert abs(metrics["post_shock_density_error"]) < 1.5e-3
    assert abs(metrics["shock_radius_error"]) < 0.035
    assert metrics["post_shock_speed_rms"] < 1e-3 and metrics["post_shock_density_scatter"] < 1e-3
    assert abs(summary["energy_error"]) < 1.7e-3


def test_noh_2d(target):
    metrics, _ = noh(target, 2, 40)
    assert metrics["post_shock_density_exact"] == pytest.approx(16.0)
    assert abs(metrics["post_shock_density_error"]) < 0.09
    assert abs(metrics["shock_radius_error"]) < 0.08
    assert metrics["post_shock_speed_rms"] < 0.025  # measured 0.019 (0.011 with the seed's viscosity)


def test_noh_3d_coarse(target):
    metrics, _ = noh(target, 3, 12)
    assert metrics["post_shock_density_exact"] == pytest.approx(64.0)
    assert metrics["post_shock_density"] > 36.0
    assert abs(metrics["shock_radius_error"]) < 0.30
    # the price of less dissipation: a noisier post-shock state (measured rms speed 0.078 / 0.032, density
    # scatter 0.113 / 0.148 with the reconstructed / the seed's viscosity)
    assert metrics["post_shock_speed_rms"] < 0.095 and metrics["post_shock_density_scatter"] < 0.135
    seed, _ = noh(target, 3, 12, settings=["viscosity_reconstruction=false"])
    # the seed's viscosity heats the inflow: far less compression at the same resolution
    assert 13.0 < seed["post_shock_density"] < 0.45 * metrics["post_shock_density"]
    assert abs(seed["shock_radius_error"]) < 0.75
    assert seed["post_shock_speed_rms"] < 0.04
