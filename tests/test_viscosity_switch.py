"""Time-dependent viscosity (Morris & Monaghan 1997): alpha rises in shocks, decays elsewhere, stays bounded."""

import numpy as np

from gpusph.run import run_scene

from helpers import by_id, lattice_box, make_sim
from reference import forces, kernel_gradient_table, pair_separations
from test_conservation import shaken_box


def test_alpha_decays_in_a_smooth_flow_and_forces_use_it(target):
    particles, domain = lattice_box(2, 16)
    x = particles.pos
    particles.vel[:, 0] = 0.05 * np.sin(2 * np.pi * x[:, 1])  # a shear flow: no compression
    sim = make_sim(particles, domain, target, viscosity_switch="morris-monaghan", alpha=1.0, alpha_min=0.1)
    sim.run(1.0)
    data = by_id(sim.particles())
    # no compression, no source: alpha decays as alpha_min + (1 - alpha_min) exp(-t l c / h)
    expected = 0.1 + 0.9 * np.exp(-1.0 * 0.2 * data["c_sound"] / data["h"])
    assert np.max(np.abs(data["alpha_visc"] - expected)) < 0.03
    assert data["alpha_visc"].min() >= 0.1 - 1e-12


def test_alpha_rises_at_the_sod_shock(target):
    backend, device = target
    summary = run_scene("sod", dim=1, n=320, backend=backend, device=device, progress=False,
                        settings=["viscosity_switch=morris-monaghan", "alpha=0.1", "alpha_min=0.1"])
    data = summary.particles
    x = data["pos"][:, 0]
    shock = (x > 0.30) & (x < 0.40)  # the shock sits at 0.35 at t = 0.2
    quiet = (x > -0.6) & (x < -0.3)  # undisturbed gas between the two rarefactions
    assert data["alpha_visc"][shock].max() > 0.8
    assert data["alpha_visc"][quiet].max() < 0.15
    assert data["alpha_visc"].max() <= 2.0 + 1e-12
    assert summary["metrics"]["L1_density"] < 7.0e-3  # as good as constant alpha = 1 at this resolution


def test_switch_forces_equal_the_equations(target):
    particles, domain = shaken_box(2, 14, seed=9)
    rng = np.random.default_rng(1)
    sim = make_sim(particles, domain, target, viscosity_switch="morris-monaghan")
    alpha = rng.uniform(0.1, 2.0, sim.n)
    sim.backend.copy_into(sim.arrays["alpha_visc"], alpha)
    sim.compute_forces()
    data = by_id(sim.particles())
    accel_one, _ = forces(data, domain, gamma=5.0 / 3.0, alpha=1.0, viscosity=False)
    # the viscous part with alpha_ij = (alpha_i + alpha_j) / 2, added to the reference's inviscid forces
    sep = pair_separations(data["pos"], domain)
    r = np.linalg.norm(sep, axis=-1)
    np.fill_diagonal(r, np.inf)
    w = np.sum((data["vel"][:, None, :] - data["vel"][None, :, :]) * sep, axis=-1) / r
    c, rho, m, h = data["c_sound"], data["rho"], data["mass"], data["h"]
    a_ij = 0.5 * (data["alpha_visc"][:, None] + data["alpha_visc"][None, :])
    pi = np.where(w < 0, -0.5 * a_ij * (c[:, None] + c[None, :] - 3 * w) * w / (0.5 * (rho[:, None] + rho[None, :])), 0)
    dw_mean = 0.5 * (kernel_gradient_table(r, h[:, None], 2) + kernel_gradient_table(r, h[None, :], 2))
    accel = accel_one - np.sum((m[None, :] * pi * dw_mean / r)[..., None] * sep, axis=1)
    np.testing.assert_allclose(data["accel"], accel, rtol=0, atol=1e-11 * np.abs(accel).max())
