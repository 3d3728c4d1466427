"""The Noh implosion scene against the exact solution (post-shock density 4, 16, 64; shock at t/3).

Measured at t = 0.6 (f64, Warp and Taichi agree to 1e-12; 2D/3D glass), post-shock density over
0.1 R_s < r < 0.8 R_s and the shock radius from the velocity profile, with the scene's default (the
reconstructed viscosity jump, physics.reconstruction, and conduction with alpha_u = 4) and, where it says
so, without conduction or with the seed's scheme (raw-jump viscosity, no conduction):

    1D n = 100 (200 particles):   rho_2 = 3.998 (-0.04%), shock radius +1.6%, energy error 6.3e-4, at rest
                                  (seed's viscosity: 3.998, +3.1%, 5.7e-4)
    2D n =  40 (5025 particles):  rho_2 = 15.33 (-4.2%), shock radius +5.9%, rms speed 0.016, ln A scatter
                                  0.018 (without conduction 14.77, +6.7%, 0.019, 0.234; seed's 14.36, +8.3%)
    3D n =  12 (7227 particles):  rho_2 = 51.6 (-19%), shock radius +19%, ln A scatter 0.007; without
                                  conduction 41.3, +25%, 0.361; seed's scheme 15.2 (-76%), +68%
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
    assert abs(metrics["post_shock_density_error"]) < 1e-3
    assert abs(metrics["shock_radius_error"]) < 0.02
    assert metrics["post_shock_speed_rms"] < 1e-3 and metrics["post_shock_density_scatter"] < 1e-3
    assert abs(summary["energy_error"]) < 8e-4


def test_noh_2d(target):
    metrics, _ = noh(target, 2, 40)
    assert metrics["post_shock_density_exact"] == pytest.approx(16.0)
    assert abs(metrics["post_shock_density_error"]) < 0.05
    assert abs(metrics["shock_radius_error"]) < 0.07
    assert metrics["post_shock_speed_rms"] < 0.02  # measured 0.016 (0.019 without conduction, 0.011 seed's)
    assert metrics["post_shock_entropy_scatter"] < 0.025  # measured 0.018 (0.234 without conduction)


def test_noh_3d_coarse(target):
    metrics, _ = noh(target, 3, 12)
    assert metrics["post_shock_density_exact"] == pytest.approx(64.0)
    assert metrics["post_shock_density"] > 48.0  # measured 51.6 (the seed's scheme 15.2, below)
    assert abs(metrics["shock_radius_error"]) < 0.22  # measured 0.189
    # the scene's default (reconstructed viscosity and conduction): a quiet post-shock state, each particle
    # near one entropy (measured rms speed 0.025, density scatter 0.012, ln A scatter 0.007)
    assert metrics["post_shock_speed_rms"] < 0.03 and metrics["post_shock_density_scatter"] < 0.015
    assert metrics["post_shock_entropy_scatter"] < 0.01
    alone, _ = noh(target, 3, 12, settings=["conduction=false"])
    # without conduction less compression, and the shock heats the particles unevenly (measured 41.3, ln A
    # scatter 0.361, rms speed 0.078)
    assert alone["post_shock_density"] > 36.0
    assert alone["post_shock_entropy_scatter"] > 10.0 * metrics["post_shock_entropy_scatter"]
    assert alone["post_shock_speed_rms"] < 0.095 and alone["post_shock_density_scatter"] < 0.135
    seed, _ = noh(target, 3, 12, settings=["viscosity_reconstruction=false", "conduction=false"])
    # the seed's viscosity heats the inflow: far less compression at the same resolution (measured 15.2)
    assert 13.0 < seed["post_shock_density"] < 0.45 * metrics["post_shock_density"]
    assert abs(seed["shock_radius_error"]) < 0.75
    assert seed["post_shock_speed_rms"] < 0.04
    assert seed["post_shock_entropy_median_error"] > 2.0  # measured 3.87: over-heated before the shock
