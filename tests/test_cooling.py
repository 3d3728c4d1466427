"""Cooling: the exact relaxation to a floor, operator-split into the kicks, never drives u negative."""

import numpy as np
import pytest

from helpers import by_id, lattice_box, make_sim


@pytest.mark.parametrize("formulation", ["entropy", "energy"])
def test_static_gas_cools_exactly(target, formulation):
    """A uniform gas at rest: nothing but cooling changes u, and u(t) = u_f + (u_0 - u_f) exp(-t / t_cool)."""
    particles, domain = lattice_box(2, 12, pressure=1.0, gamma=5.0 / 3.0)
    sim = make_sim(particles, domain, target, formulation=formulation, cooling="floor", cooling_u_floor=0.2,
                   cooling_time=0.05, viscosity=False)
    u0 = sim.particles()["internal_energy"].mean()
    sim.run(0.1)
    u = by_id(sim.particles())["internal_energy"]
    np.testing.assert_allclose(u, 0.2 + (u0 - 0.2) * np.exp(-0.1 / 0.05), rtol=1e-9)


def test_cooling_never_makes_u_negative_at_large_steps(target):
    """Cooling a thousand times faster than the time step: u lands on the floor, never below zero."""
    particles, domain = lattice_box(2, 12)
    rng = np.random.default_rng(0)
    particles.vel[:, :2] = rng.normal(0, 0.5, (len(particles), 2))
    sim = make_sim(particles, domain, target, cooling="floor", cooling_u_floor=0.0, cooling_time=1e-6)
    for _ in range(20):
        sim.step(sim.last.dt_next)
        u = sim.particles()["internal_energy"]
        assert np.all(u >= 0.0) and np.all(np.isfinite(u))
    assert sim.particles()["internal_energy"].max() < 1e-3
