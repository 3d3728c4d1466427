"""Conservation laws: momentum to round-off (pairwise antisymmetry), energy to the integrator's accuracy."""

import math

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


@pytest.mark.parametrize("dim,cells,measured,ratio", [(1, 128, 7.494e-8, (3.8, 4.2)),
                                                       (3, 10, 1.3535e-5, (2.8, 3.6))])
def test_energy_conserved_to_second_order(target, dim, cells, measured, ratio):
    """Smooth adiabatic flow without viscosity: the leapfrog's energy error (exact: 0) falls as dt^2.

    Measured at t = 0.2 (f64, both backends): 1D 2.975e-7 (C = 0.3, 60 steps), 7.494e-8 (C = 0.15, 120 steps),
    ratio 3.97; 3D 4.29e-5 (5 steps), 1.354e-5 (9 steps), ratio 3.17 (too few steps for the asymptotic 4). The
    error is deterministic, so it is pinned to +-10%: a step half as long (or twice) shows as a 4x change, which
    the ratio alone would not see. The number of steps is bracketed by the time step of the gas at rest, dt =
    C h / c (1D: h = 2 dx, c = sqrt(gamma)): the wave's compressions only shorten it (measured 120 against
    ceil(0.2 / dt) = 111)."""
    coarse, _ = energy_error(target, dim, cells, 0.3)
    fine, sim = energy_error(target, dim, cells, 0.15)
    assert abs(fine - measured) <= 0.1 * measured
    assert ratio[0] < coarse / fine < ratio[1]
    if dim == 1:
        rest = math.ceil(0.2 / (0.15 * (2.0 / cells) / math.sqrt(5.0 / 3.0)))
        assert rest <= sim.step_count <= 1.15 * rest


def test_entropy_constant_without_viscosity(target):
    particles, domain = sound_wave(3, 8)
    sim = make_sim(particles, domain, target, viscosity=False)
    sim.run(0.1)
    data = by_id(sim.particles())
    np.testing.assert_array_equal(data["entropy"], particles.entropy)
