"""The Sedov-Taylor scene against the similarity solution: bounds measured and stated.

Measured with the global step (f64, Warp and Taichi agree to 1e-12; 3D glass tiles, courant 0.075 and the
energy formulation as the scene's defaults), t = 0.05:

    3D n = 16 (4096 particles):  shock radius error -4.512%, energy error -4.402e-4, L1(rho) 0.3844
    2D n = 32 (1024 particles):  shock radius error -5.635%, energy error -4.647e-4, L1(rho) 0.4167
    2D n = 64 (4096 particles):  shock radius error -1.293%, energy error -5.207e-4, density peak 2.789 (n = 32: 2.296)
    (the entropy formulation, the default before: 3D n = 16 -4.509%, 3.848e-4, 0.3847; 2D n = 32 -5.627%,
    6.756e-4; 2D n = 64 -1.245%, 1.003e-3, 2.797)

Bounds: about the exact values (shock radius R(t), energy conserved, L1 0), the measured errors times 1.1 (the
runs are deterministic: a 1e-13 perturbation of the initial positions moves them by < 1e-12). The deposit
itself is exact: the run's initial thermal energy is the deposited E plus the background's to -4.26e-8 in 3D,
-3.44e-9 in 2D (measured, set by the engine's h tolerance), because the scene converts u to the entropy with the
heated particles' own SPH densities.
"""

import pytest

from gpusph.run import build_scene, run_scene
from gpusph.simulation import Simulation


def sedov(target, dim, n, **kwargs):
    """The scene with the global step (the scene's default individual steps: tests/test_time_bins.py)."""
    backend, device = target
    summary = run_scene("sedov", dim=dim, n=n, backend=backend, device=device, progress=False,
                        settings=["time_steps=global"], **kwargs)
    return summary["metrics"], summary


@pytest.mark.parametrize("dim, n, measured", [(3, 16, 4.26e-8), (2, 32, 3.44e-9)])
def test_sedov_deposit_is_exact(target, dim, n, measured):
    backend, device = target
    setup, _, _, _ = build_scene("sedov", dim, n)
    sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device)
    assert sim.initial.e_kin == 0.0
    assert sim.initial.e_int == pytest.approx(setup.info["e_initial"], rel=1.3 * measured)
    assert setup.info["n_heated"] > 10


def test_sedov_3d(target):
    metrics, summary = sedov(target, 3, 16)
    assert abs(metrics["shock_radius_error"]) <= 1.1 * 0.04512  # exact R(t) = 1.15167 (E t^2 / rho)^(1/5)
    assert abs(summary["energy_error"]) <= 1.1 * 4.402e-4
    # the metric's energy (from the particle data, against the deposited E) is the run's energy error (from the
    # diagnostics, against the first step's energy): they differ by the deposit's 4.3e-8
    assert metrics["energy_error"] == pytest.approx(summary["energy_error"], abs=2e-7)
    assert metrics["L1_density"] <= 1.1 * 0.3844
    assert metrics["shock_radius_exact"] == pytest.approx(1.15167 * (0.05 ** 2) ** 0.2, rel=1e-4)


def test_sedov_2d_converges(target):
    coarse, summary = sedov(target, 2, 32)
    assert abs(coarse["shock_radius_error"]) <= 1.1 * 0.05635  # exact R(t) = 1.15379 (E t^2 / rho)^(1/4)
    assert abs(summary["energy_error"]) <= 1.1 * 4.647e-4
    assert coarse["L1_density"] <= 1.1 * 0.4167
    fine, summary = sedov(target, 2, 64)
    assert abs(fine["shock_radius_error"]) <= 1.1 * 0.01293
    assert abs(summary["energy_error"]) <= 1.1 * 5.207e-4
    # exact peak (gamma + 1)/(gamma - 1) = 4, approached from below as the shock sharpens
    assert abs(fine["density_peak"] - 4.0) <= 1.1 * (4.0 - 2.789)
    assert fine["density_peak"] > coarse["density_peak"]
