"""The Gresho-Chan vortex scene: the initial state is the exact steady solution, and L1(v_phi) falls with n.

Measured at t = 1 (f64, lattice, the scene's defaults: Wendland C4 with 60 neighbours, the Cullen & Dehnen
switch from alpha = 0 with the Balsara factor; Warp and Taichi agree to 1e-12), particle-mean L1 of v_phi over
0.02 < r < 0.6:

    n =  16:  0.123139 (peak binned v_phi 0.9192)      n =  32:  0.060196 (peak 0.8290)
    (the cubic spline with constant alpha = 1 and Balsara, the earlier defaults: 0.2295 and 0.1996)

The exact solution is the steady initial state (L1 = 0, peak 1). The binned peak is not monotone in n: at
n = 16 the 60-neighbour kernel spans the whole inner vortex and smooths the kink at r = 0.2 into the bins
around it. The particle noise is chaotic: a tiny change in the step sequence (e.g. writing snapshots every
0.25, which splits the steps to land on those times) moves L1 by a few per cent. Bounds: windows of +-5% about
the measured L1; the initial state's balance of forces (with the cubic spline) against its exact value within
1.3x the measured error.
"""

import numpy as np

from gpusph import Domain, Parameters, Particles, Simulation
from gpusph.io.snapshot import read_snapshot
from gpusph.run import run_scene

from helpers import by_id


def gresho(target, n, **kwargs):
    backend, device = target
    return run_scene("gresho", dim=2, n=n, backend=backend, device=device, progress=False, **kwargs)["metrics"]


def test_gresho_initial_state_is_in_equilibrium(target, tmp_path):
    """The engine's accelerations at t = 0 (n = 32) are the centripetal ones, a_r = -v_phi^2 / r: the pressure
    gradient holds the vortex. Measured, shell means: 0.12% off at 0.05 < r < 0.15 (v_phi = 5r, smooth), 3.4%
    low where v_phi peaks at its kink (0.15 < r < 0.25), 3.8% high at 0.25 < r < 0.35; outside the vortex
    (0.45 < r < 0.6, exact a = 0) rms 2.4e-5."""
    backend, device = target
    run_scene("gresho", dim=2, n=32, backend=backend, device=device, t_end=0.0, progress=False, out=str(tmp_path))
    snap = read_snapshot(tmp_path / "snapshot_0000.hdf5")
    particles = Particles(pos=snap["Coordinates"], vel=snap["Velocities"], mass=snap["Masses"],
                          entropy=snap["Entropy"], h=snap["SmoothingLength"], ids=snap["ParticleIDs"].astype(np.int64))
    domain = Domain(2, (0.0, 0.0, 0.0), (1.0, 1.0, 0.0), (True, True, False))
    sim = Simulation(particles, domain, Parameters(gamma=5.0 / 3.0, balsara=True), backend=backend, device=device)
    data = by_id(sim.particles())
    dx, dy = data["pos"][:, 0] - 0.5, data["pos"][:, 1] - 0.5
    r = np.hypot(dx, dy)
    radial = (data["accel"][:, 0] * dx + data["accel"][:, 1] * dy) / np.maximum(r, 1e-12)
    centripetal = -np.sum(data["vel"] ** 2, axis=1) / np.maximum(r, 1e-12)
    for low, high, measured in ((0.05, 0.15, 1.24e-3), (0.15, 0.25, 3.41e-2), (0.25, 0.35, 3.78e-2)):
        shell = (r > low) & (r < high)
        assert abs(radial[shell].mean() / centripetal[shell].mean() - 1) <= 1.3 * measured
    outside = (r > 0.45) & (r < 0.6)
    assert np.sqrt(np.mean(data["accel"][outside] ** 2)) <= 1.3 * 2.42e-5


def test_gresho_l1_falls_with_resolution(target):
    coarse = gresho(target, 16)
    fine = gresho(target, 32)
    assert abs(coarse["L1_vphi"] - 0.123139) <= 0.05 * 0.123139  # exact 0 (a steady state)
    assert abs(fine["L1_vphi"] - 0.060196) <= 0.05 * 0.060196
    assert 0.44 < fine["L1_vphi"] / coarse["L1_vphi"] < 0.54  # measured 0.489: first order in n
    assert abs(fine["vphi_peak"] - 1.0) <= 1.05 * (1.0 - 0.8290)  # exact 1
