"""Conservation laws: momentum to round-off (pairwise antisymmetry), energy to the integrator's accuracy."""

import numpy as np
import pytest

from helpers import by_id, lattice_box, make_sim


def shaken_box(dim, cells, seed=3):
    """A periodic lattice with random displacements and random supersonic velocities (strong viscosity)."""
    particles, domain = lattice_box(dim, cells)
    rng = np.random.default_rng(seed)
    particles.pos[:, :dim] = np.mod(particles.pos[:, :dim] + rng.normal(0, 0.15 / cells, (len(particles), dim)),
                                    1.0)
    particles.vel[:, :dim] = rng.normal(0, 1.0, (len(particles), dim))
    particles.entropy *= rng.uniform(0.5, 2.0, len(particles))
    return particles, domain


@pytest.mark.parametrize("dim,cells", [(1, 100), (2, 24), (3, 10)])
@pytest.mark.parametrize("balsara", [False, True])
def test_momentum_conserved_to_round_off(target, dim, cells, balsara):
    particles, domain = shaken_box(dim, cells)
    sim = make_sim(particles, domain, target, balsara=balsara)
    scale = np.sum(particles.mass[:, None] * np.abs(particles.vel))
    p0 = np.sum(particles.mass[:, None] * particles.vel, axis=0)
    for _ in range(15):
        diag = sim.step(0.5 * sim.last.dt_next)
        assert np.max(np.abs(np.array(diag.momentum) - p0)) < 1e-14 * scale * 15
    accel = sim.particles()
    net_force = np.abs(np.sum(accel["mass"][:, None] * accel["accel"], axis=0)).max()
    typical = np.sum(accel["mass"][:, None] * np.abs(accel["accel"]))
    assert net_force < 1e-13 * typical
    assert sim.last.e_int > sim.initial.e_int  # the viscosity really worked (shock heating)


@pytest.mark.parametrize("precision,bound", [("f32", 2e-6)])
def test_momentum_float32(target, precision, bound):
    particles, domain = shaken_box(3, 8)
    sim = make_sim(particles, domain, target, precision)
    scale = np.sum(particles.mass[:, None] * np.abs(particles.vel))
    p0 = np.sum(particles.mass[:, None] * particles.vel, axis=0)
    for _ in range(10):
        diag = sim.step(0.5 * sim.last.dt_next)
    assert np.max(np.abs(np.array(diag.momentum) - p0)) < bound * scale


def sound_wave(dim, cells):
    particles, domain = lattice_box(dim, cells)
    x = particles.pos
    particles.vel[:, 0] = 0.1 * np.sin(2 * np.pi * x[:, 0])
    if dim == 3:
        particles.vel[:, 1] = 0.1 * np.sin(2 * np.pi * x[:, 2])
        particles.vel[:, 2] = 0.1 * np.cos(2 * np.pi * x[:, 0])
    return particles, domain


def energy_error(target, dim, cells, courant, t_end=0.2, **parameters):
    particles, domain = sound_wave(dim, cells)
    sim = make_sim(particles, domain, target, viscosity=False, courant=courant, **parameters)
    sim.run(t_end)
    return abs(sim.last.e_tot / sim.initial.e_tot - 1), sim


@pytest.mark.parametrize("dim,cells,bound", [(1, 128, 1e-6), (3, 10, 2e-5)])
def test_energy_conserved_to_second_order(target, dim, cells, bound):
    """Smooth adiabatic flow without viscosity: the leapfrog's energy error falls as dt^2."""
    coarse, _ = energy_error(target, dim, cells, 0.3)
    fine, sim = energy_error(target, dim, cells, 0.15)
    assert fine < bound
    assert 2.8 < coarse / fine < 5.0


def test_entropy_constant_without_viscosity(target):
    particles, domain = sound_wave(3, 8)
    sim = make_sim(particles, domain, target, viscosity=False)
    sim.run(0.1)
    data = by_id(sim.particles())
    np.testing.assert_array_equal(data["entropy"], particles.entropy)
