"""The Sedov-Taylor scene against the similarity solution: bounds measured and stated.

Measured (f64, Warp and Taichi agree to 1e-12; 3D glass tiles, courant 0.075 as the scene's default), t = 0.05:

    3D n = 16 (4096 particles):  shock radius error -4.50%, energy error 3.85e-4, L1(rho) 0.385
    2D n = 32 (1024 particles):  shock radius error -5.63%, energy error 6.76e-4, L1(rho) 0.417
    2D n = 64 (4096 particles):  shock radius error -1.25%, energy error 1.00e-3
    (demo resolution, 3D n = 32: -3.0%, 6.1e-4; 2D n = 128: -0.75%, 1.27e-3)

Bounds are the measurements plus ~15%. The deposit itself is exact: the run's initial thermal energy is the
deposited E plus the background's to 4.3e-8 in 3D, 3.4e-9 in 2D (measured, set by the engine's h
tolerance), because the scene converts u to the entropy with the
heated particles' own SPH densities.
"""

import pytest

from gpusph.run import build_scene, run_scene
from gpusph.simulation import Simulation


def sedov(target, dim, n, **kwargs):
    backend, device = target
    summary = run_scene("sedov", dim=dim, n=n, backend=backend, device=device, progress=False, **kwargs)
    return summary["metrics"], summary


@pytest.mark.parametrize("dim, n", [(3, 16), (2, 32)])
def test_sedov_deposit_is_exact(target, dim, n):
    backend, device = target
    setup, _, _, _ = build_scene("sedov", dim, n)
    sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device)
    assert sim.initial.e_kin == 0.0
    assert sim.initial.e_int == pytest.approx(setup.info["e_initial"], rel=2e-7)
    assert setup.info["n_heated"] > 10


def test_sedov_3d(target):
    metrics, summary = sedov(target, 3, 16)
    assert abs(metrics["shock_radius_error"]) < 0.052
    assert abs(summary["energy_error"]) < 4.5e-4
    # the metric's energy (from the particle data, against the deposited E) is the run's energy error (from the
    # diagnostics, against the first step's energy): they differ by the deposit's 4.3e-8
    assert metrics["energy_error"] == pytest.approx(summary["energy_error"], abs=2e-7)
    assert metrics["L1_density"] < 0.44
    assert metrics["shock_radius_exact"] == pytest.approx(1.15167 * (0.05 ** 2) ** 0.2, rel=1e-4)


def test_sedov_2d_converges(target):
    coarse, summary = sedov(target, 2, 32)
    assert abs(coarse["shock_radius_error"]) < 0.065
    assert abs(summary["energy_error"]) < 7.8e-4
    assert coarse["L1_density"] < 0.48
    fine, summary = sedov(target, 2, 64)
    assert abs(fine["shock_radius_error"]) < 0.0145
    assert abs(summary["energy_error"]) < 1.2e-3
    assert fine["density_peak"] > coarse["density_peak"]
