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

Bounds: two-sided about the exact value (4, 16, 64; shock at R = t/3; 0 for the scatters), the measured error
times 1.05-1.15 (the runs are deterministic: Warp and Taichi agree to 1e-12, and a 1e-13 perturbation of the
initial positions moves every metric by < 1e-11; alpha_u = 3.5 instead of 4 gives 50.75 in 3D),
e.g. |rho_2 - 64| <= 1.05 x 12.39 in 3D; regression windows (+-10%) for the seed's documented failure.
"""

import pytest

from gpusph.run import run_scene


def noh(target, dim, n, settings=()):
    backend, device = target
    summary = run_scene("noh", dim=dim, n=n, backend=backend, device=device, progress=False, settings=settings)
    return summary["metrics"], summary


@pytest.mark.slow
def test_noh_1d(target):
    metrics, summary = noh(target, 1, 100)
    assert metrics["post_shock_density_exact"] == 4.0
    assert abs(metrics["post_shock_density"] - 4.0) <= 1.1 * 1.733e-3  # exact 4 (gamma + 1)/(gamma - 1)
    assert abs(metrics["shock_radius_error"]) <= 1.1 * 1.594e-2  # exact R = t/3
    # behind the shock the gas is at rest at one density (exact: 0 and 0)
    assert metrics["post_shock_speed_rms"] <= 1.15 * 8.87e-6
    assert metrics["post_shock_density_scatter"] <= 1.15 * 2.46e-4
    assert abs(summary["energy_error"]) <= 1.1 * 6.31e-4  # exact: conserved


@pytest.mark.slow
def test_noh_2d(target):
    metrics, _ = noh(target, 2, 40)
    assert metrics["post_shock_density_exact"] == pytest.approx(16.0)
    assert abs(metrics["post_shock_density"] - 16.0) <= 1.1 * 0.666  # exact 16
    assert abs(metrics["shock_radius_error"]) <= 1.1 * 5.93e-2  # exact R = t/3
    assert metrics["post_shock_speed_rms"] <= 1.15 * 1.567e-2  # exact 0 (0.019 without conduction, 0.011 seed's)
    assert metrics["post_shock_entropy_scatter"] <= 1.15 * 1.751e-2  # exact 0 (0.234 without conduction)


@pytest.mark.slow
def test_noh_3d_coarse(target):
    metrics, _ = noh(target, 3, 12)
    assert metrics["post_shock_density_exact"] == pytest.approx(64.0)
    assert abs(metrics["post_shock_density"] - 64.0) <= 1.05 * 12.39  # exact 64 (the seed's scheme 15.2, below)
    assert abs(metrics["shock_radius_error"]) <= 1.1 * 0.1886  # exact R = t/3
    # the scene's default (reconstructed viscosity and conduction): a quiet post-shock state, each particle
    # near one entropy (exact: rms speed, density scatter and ln A scatter 0)
    assert metrics["post_shock_speed_rms"] <= 1.15 * 0.02471
    assert metrics["post_shock_density_scatter"] <= 1.15 * 0.01210
    assert metrics["post_shock_entropy_scatter"] <= 1.15 * 0.006685


@pytest.mark.slow
def test_noh_3d_coarse_without_conduction_or_reconstruction():
    """What conduction and the reconstructed viscosity give this scene, against the same run without them (on
    Taichi only: both terms are tested on both frameworks in tests/test_formulations.py and
    tests/test_check_integrator.py, and the frameworks agree to round-off, tests/test_backends.py)."""
    target = ("taichi", "cpu")
    default_density, default_entropy_scatter = 64.0 - 12.39, 0.006685  # the default run's, measured above
    alone, _ = noh(target, 3, 12, settings=["conduction=false"])
    # without conduction less compression, and the shock heats the particles unevenly (measured 41.3, ln A
    # scatter 0.361, rms speed 0.078)
    assert abs(alone["post_shock_density"] - 64.0) <= 1.05 * 22.68  # exact 64
    assert alone["post_shock_entropy_scatter"] > 30.0 * default_entropy_scatter  # measured 54x
    assert alone["post_shock_speed_rms"] <= 1.15 * 0.07775 and alone["post_shock_density_scatter"] <= 1.15 * 0.1128
    seed, _ = noh(target, 3, 12, settings=["viscosity_reconstruction=false", "conduction=false"])
    # the seed's viscosity heats the inflow: far less compression at the same resolution (measured 15.2)
    assert seed["post_shock_density"] < 0.45 * default_density
    assert abs(seed["post_shock_density"] - 64.0) <= 1.03 * 48.78  # exact 64: the seed's viscosity fails here
    assert abs(seed["shock_radius_error"]) <= 1.1 * 0.6753
    assert seed["post_shock_speed_rms"] <= 1.15 * 0.03164
    # over-heated before the shock (exact: 0; a documented failure, so a window about the measured 3.870)
    assert 0.9 * 3.870 <= seed["post_shock_entropy_median_error"] <= 1.1 * 3.870
