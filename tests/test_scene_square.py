"""The hydrostatic square scene: how far the interface of the dense square moves (exact: not at all).

Measured at t = 0.5, n = 32 (f64, Warp and Taichi agree to 1e-12), in box lengths:

    masses=equal   (1792 particles): interface displacement 0.0296 (max 0.0567), normal shift 0.0157,
                                     v_rms 0.0583
    masses=spacing (1024 particles): interface displacement 0.0155 (max 0.0353), normal shift 0.0078,
                                     v_rms 0.0795

with energy errors 6.4e-5 and 2.1e-4. Standard SPH is known to fail this test (Saitoh & Makino 2013): the exact
displacements and speeds are 0, the square rounds off, so these are regression bounds of a failure, not of a
success: two-sided windows of +-10% about the deterministic measurements (Warp and Taichi agree to 1e-12; a
1e-13 perturbation of the initial positions moves them by < 1e-7). At t = 0 the pressure balance is checked
against its exact value.
"""

import numpy as np
import pytest

from gpusph.io.snapshot import read_snapshot
from gpusph.run import run_scene


def square(target, settings=()):
    backend, device = target
    summary = run_scene("square", dim=2, n=32, backend=backend, device=device, t_end=0.5, progress=False,
                        settings=settings)
    return summary["metrics"], summary


def within(value, measured, fraction=0.1):
    return abs(value - measured) <= fraction * measured


def test_square_equal_masses(target):
    metrics, summary = square(target)
    # exact: all 0 (nothing moves)
    assert within(metrics["interface_displacement"], 0.029565)
    assert within(metrics["interface_displacement_max"], 0.056713)
    assert within(metrics["interface_normal_shift"], 0.015671)
    assert within(metrics["velocity_rms"], 0.058271)
    assert abs(summary["energy_error"]) <= 1.3 * 6.36e-5  # exact: conserved


def test_square_equal_spacing(target):
    metrics, summary = square(target, ["masses=spacing"])
    assert within(metrics["interface_displacement"], 0.015589)
    assert within(metrics["interface_normal_shift"], 0.007744)
    assert within(metrics["velocity_rms"], 0.080573)
    assert abs(summary["energy_error"]) <= 1.3 * 2.07e-4


def test_square_initial_state_is_in_pressure_balance(target, tmp_path):
    """At t = 0 (equal masses): far from the square's edge the pressure is the exact 2.5, to the SPH density of a
    square lattice at 15 neighbours (+0.19%, so P +0.316%, measured on both lattices alike), and the density
    ratio of the two lattices (equal masses, half the spacing) is exactly 4; at the edge the smoothed density
    gives the known pressure error of standard SPH (measured up to 98%)."""
    backend, device = target
    run_scene("square", dim=2, n=32, backend=backend, device=device, t_end=0.0, progress=False, out=str(tmp_path))
    snap = read_snapshot(tmp_path / "snapshot_0000.hdf5")
    s = np.max(np.abs(snap["Coordinates"][:, :2] - 0.5), axis=1)  # L-infinity distance from the centre
    inside, outside = s < 0.15, s > 0.35  # 0.1 from the edge at s = 0.25, beyond the kernel's reach
    assert inside.sum() > 100 and outside.sum() > 300
    pressure, rho = snap["Pressure"], snap["Density"]
    assert np.abs(pressure[inside | outside] / 2.5 - 1).max() <= 1.1 * 3.164e-3
    assert rho[inside].mean() / rho[outside].mean() == pytest.approx(4.0, rel=1e-10)
    assert np.abs(pressure / 2.5 - 1).max() > 0.5
