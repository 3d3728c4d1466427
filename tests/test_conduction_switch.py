"""The conduction switch (``conduction_switch = laplacian``): Price's (2008) laplacian-u source with the shock
limiter, its formula on the NumPy binding, Brookshaw's laplacian against the analytic one, and Sod's tube on
both frameworks (alpha_u rises at the contact, is held down at the shock, stays zero where no wave has been)."""

import math

import numpy as np
import pytest

from gpusph.configuration import KernelConfig
from gpusph.host import host_binding
from gpusph.simulation import Parameters, Simulation

from helpers import by_id, lattice_box, make_sim, parameter_row
from test_check_cooling import sod_tube


def params(**values):
    return parameter_row(**{"alpha_u_min": 0.0, "alpha_u_max": 1.0, "conduction_beta": 1.0, "alpha_max": 2.0,
                            **values})


def test_switch_formula():
    phys = host_binding(KernelConfig(dim=3, periodic=(True,) * 3, conduction=True, conduction_switch="laplacian"))
    h, v_sig, dt, u = 0.05, 1.5, 0.002, 2.0
    lap = 40.0
    source = 1.0 * h * abs(lap) / math.sqrt(u)
    tau = h / v_sig
    expected = source * tau + (0.3 - source * tau) * math.exp(-dt / tau)
    assert phys.switched_alpha_u(0.3, lap, u, h, v_sig, 0.0, dt, params()) == pytest.approx(expected, rel=1e-13)
    assert phys.switched_alpha_u(0.3, -lap, u, h, v_sig, 0.0, dt, params()) == pytest.approx(expected, rel=1e-13)
    # no source: decay to alpha_u,min
    assert phys.switched_alpha_u(0.3, 0.0, u, h, v_sig, 0.0, dt, params(alpha_u_min=0.1)) == pytest.approx(
        0.1 + 0.2 * math.exp(-dt / tau), rel=1e-13)
    # the shock limiter: alpha_u <= alpha_u,max (1 - max_j alpha_j / alpha_max)
    assert phys.switched_alpha_u(0.9, 1e6, u, h, v_sig, 1.5, dt, params()) == pytest.approx(0.25, rel=1e-13)
    assert phys.switched_alpha_u(0.9, 1e6, u, h, v_sig, 2.0, dt, params(alpha_u_min=0.05)) == 0.05


def test_laplacian_of_the_internal_energy(cpu_backend):
    """Brookshaw's laplacian of u = u0 (1 + 0.1 cos 2 pi x) on a 2D lattice at uniform density against the
    analytic -(2 pi)^2 0.1 u0 cos 2 pi x: within 3% of its amplitude (measured 0.45%; h = 2 spacings of 48)."""
    particles, domain = lattice_box(2, 48)
    x = particles.pos[:, 0]
    particles.entropy *= 1.0 + 0.1 * np.cos(2 * np.pi * x)
    sim = make_sim(particles, domain, (cpu_backend, "cpu"), conduction=True, conduction_switch="laplacian",
                   gamma=5.0 / 3.0)
    be = sim.backend
    ids = be.to_numpy(sim.arrays["ids"])
    order = np.argsort(ids)
    lap = be.to_numpy(sim.arrays["laplace_u"])[order]
    data = by_id(sim.particles())
    u = data["pressure"] / (2.0 / 3.0 * data["rho"])
    wave = np.cos(2 * np.pi * data["pos"][:, 0])
    amplitude = (2 * np.pi) ** 2 * 0.1 * np.mean(u / (1 + 0.1 * wave))  # u0 (2 pi)^2 0.1, u0 from the run's u
    exact = -amplitude * wave
    assert np.abs(lap - exact).max() < 0.03 * amplitude


def test_switch_at_the_sod_contact_and_shock(target):
    """Sod's tube (n = 320, Cullen & Dehnen viscosity, alpha_u starting at 0), t = 0.2: alpha_u reaches 0.49 at
    the contact (measured), is held to 0.17 at the shock (the limiter; the ceiling is 1 - 0.69 / 2 there), stays
    below 1e-6 in gas no wave has reached and below 0.01 in the rarefaction; the contact's pressure blip falls
    from 19% without conduction to 4.9% (constant alpha_u = 1: 3.2%), energy conserved."""
    backend, device = target
    particles, domain = sod_tube(320)
    sim = Simulation(particles, domain, Parameters(gamma=1.4, viscosity_switch="cullen-dehnen", alpha=0.0,
                                                   conduction=True, conduction_switch="laplacian", alpha_u=0.0),
                     backend=backend, device=device)
    sim.run(0.2)
    data = by_id(sim.particles())
    x, a = data["pos"][:, 0], data["alpha_cond"]
    contact, shock = 0.92745 * 0.2, 1.7522 * 0.2
    assert a[np.abs(x - contact) < 0.03].max() > 0.35
    assert a[np.abs(x - shock) < 0.03].max() < 0.25
    assert a[(x > -0.6) & (x < -0.3)].max() < 1e-6
    assert a[(x > -0.25) & (x < 0.0)].max() < 0.02
    blip = np.abs(data["pressure"][np.abs(x - contact) < 0.05] / 0.30313 - 1).max()
    assert blip < 0.07
    assert abs(sim.last.e_tot / sim.initial.e_tot - 1) < 1e-5
