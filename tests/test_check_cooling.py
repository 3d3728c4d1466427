"""Cooling, conduction and the time-dependent viscosity on moving gas, against exact solutions, small-step
references and conservation laws (test_cooling.py and test_viscosity_switch.py check them on gas at rest or
against the engine's own numbers)."""

import math

import numpy as np
import pytest

from gpusph import Domain, Parameters, Particles, Simulation

from helpers import by_id, lattice_box, make_sim

GAMMA = 5.0 / 3.0


def test_uniform_moving_box_cools_exactly(target):
    """A uniform lattice moving at v0 = (0.7, -0.4): no force acts (the lattice sums cancel), so E_kin stays
    m v0^2 / 2, every particle moves by v0 t, and u follows the exact exponential u_f + (u_0 - u_f) exp(-t/t_cool)
    (the cooling step is exact, so the time step does not enter: measured equal to 1e-15)."""
    particles, domain = lattice_box(2, 12, rho=1.0, pressure=1.0, gamma=GAMMA)
    v0 = np.array([0.7, -0.4, 0.0])
    particles.vel[:] = v0
    start = particles.pos.copy()
    sim = make_sim(particles, domain, target, gamma=GAMMA, cooling="floor", cooling_u_floor=0.3, cooling_time=0.04)
    u0 = sim.particles()["internal_energy"]  # A rho^(gamma-1)/(gamma-1) at the lattice's SPH density (1 + 4e-4)
    assert np.ptp(u0) < 1e-12
    sim.run(0.1)
    data = by_id(sim.particles())
    np.testing.assert_allclose(data["internal_energy"], 0.3 + (u0[0] - 0.3) * math.exp(-0.1 / 0.04), rtol=1e-12)
    assert sim.last.e_kin == pytest.approx(0.5 * np.sum(particles.mass) * v0 @ v0, rel=1e-12)
    moved = np.mod(start + v0 * 0.1 - data["pos"] + 0.5, 1.0) - 0.5
    assert np.abs(moved).max() < 1e-12


def cooling_wave(courant, target):
    """A 1D sound wave of amplitude 0.3 c cooling on t_cool = 0.01, 3 of the default steps (C = 0.15), towards a
    floor at 30% of its u, to t = 0.1."""
    particles, domain = lattice_box(1, 64, gamma=GAMMA)
    particles.vel[:, 0] = 0.3 * math.sqrt(GAMMA) * np.sin(2 * np.pi * particles.pos[:, 0])
    sim = make_sim(particles, domain, target, gamma=GAMMA, cooling="floor", cooling_u_floor=0.45, cooling_time=0.01,
                   courant=courant)
    sim.run(0.1)
    return sim.last


def test_cooling_moving_gas_converges_to_the_small_step_solution(target):
    """The cooling is Strang-split into the kicks and the predicted state is cooled too, so the scheme stays second
    order in dt on a moving, cooling gas. Reference: the same run at C = 0.15/16 (t_cool = 46 steps). Measured
    (both backends): E_kin off by -3.44e-3 at C = 0.3, -1.03e-3 at C = 0.15 (ratio 3.35); E_int by -2.2e-4,
    -1.1e-4. A predicted state left uncooled is first order: -5.6e-3 at C = 0.15, ratio 2."""
    reference = cooling_wave(0.15 / 16, target)
    coarse, default = cooling_wave(0.3, target), cooling_wave(0.15, target)
    error = default.e_kin / reference.e_kin - 1
    coarse_error = coarse.e_kin / reference.e_kin - 1
    assert abs(error) < 1.3e-3
    assert 2.8 < coarse_error / error < 5.0
    assert abs(default.e_int / reference.e_int - 1) < 1.5e-4
    # the cooling really acted: the thermal energy fell by a third from its start (u 1.5 -> floor 0.45)
    assert reference.e_int < 0.5 * 1.5


def sod_tube(n, rho_r=0.125, p_r=0.1, v0=0.0, gamma=1.4):
    """Sod's tube, periodic on [-1, 1): (rho, P) = (1, 1) on the left, (rho_r, p_r) on the right, equal masses on
    two lattices, all moving at v0."""
    left = -1.0 + (np.arange(n) + 0.5) / n
    spacing_r = 1.0 / (n * rho_r)
    right = (np.arange(int(round(1.0 / spacing_r))) + 0.5) * spacing_r
    x = np.concatenate([left, right])
    pos = np.zeros((len(x), 3))
    pos[:, 0] = x
    vel = np.zeros_like(pos)
    vel[:, 0] = v0
    rho = np.where(x < 0, 1.0, rho_r)
    pressure = np.where(x < 0, 1.0, p_r)
    particles = Particles(pos=pos, vel=vel, mass=np.full(len(x), 1.0 / n), entropy=pressure / rho ** gamma,
                          h=2.0 / np.where(x < 0, n, 1.0 / spacing_r))
    return particles, Domain(1, (-1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (True, False, False))


def test_conduction_on_moving_gas_conserves_energy(target):
    """Price's conduction moves energy between particles and nothing else: with it on, Sod's tube (n = 160,
    t = 0.2) keeps the total energy as well as without it (measured -7.8e-6 with, -4.7e-6 without), and a contact
    in pressure balance (rho 1 | 4, P = 1) moving at 0.5 c keeps it to 8.9e-7 at C = 0.15, 6.7e-8 at C = 0.075.
    A conduction term that is not antisymmetric (rho_i for rho_ij, say) loses 2e-3 and 7e-3."""
    backend, device = target
    particles, domain = sod_tube(160)
    sim = Simulation(particles, domain, Parameters(gamma=1.4, conduction=True), backend=backend, device=device)
    sim.run(0.2)
    assert abs(sim.last.e_tot / sim.initial.e_tot - 1) < 1.0e-5
    errors = []
    for courant in (0.15, 0.075):
        particles, domain = sod_tube(160, rho_r=4.0, p_r=1.0, v0=0.5 * math.sqrt(1.4))
        sim = Simulation(particles, domain, Parameters(gamma=1.4, conduction=True, courant=courant),
                         backend=backend, device=device)
        sim.run(0.2)
        errors.append(abs(sim.last.e_tot / sim.initial.e_tot - 1))
        pressure = sim.particles()["pressure"]
        assert np.abs(pressure - 1).max() < 0.1  # the conduction removed the contact's pressure blip
    assert errors[0] < 1.2e-6 and errors[1] < 1e-7


def test_viscosity_switch_rises_in_the_shock_and_decays_behind_it(target):
    """Morris & Monaghan (1997) in Sod's tube (n = 320, alpha starting at alpha_min = 0.1): at the shock alpha
    rises far above alpha_min (measured 0.87-0.88 at t = 0.15, 0.175, 0.2) while the undisturbed gas keeps 0.1;
    behind the shock, where div v ~ 0, alpha - alpha_min decays as exp(-l c / h dt) with l = alpha_decay = 0.2
    (tau = h / (l c), h the support radius): from t = 0.15 to 0.2, particles at least 0.04 behind the shock at
    t = 0.15 follow it to 1.8% (measured; the remaining source max(-div v, 0) only slows the decay). Energy is
    conserved to -2.9e-6 (measured)."""
    backend, device = target
    particles, domain = sod_tube(320)
    sim = Simulation(particles, domain, Parameters(gamma=1.4, viscosity_switch="morris-monaghan", alpha=0.1,
                                                   alpha_min=0.1), backend=backend, device=device)
    snapshots = {}
    sim.run(0.2, output_times=[0.15], on_output=lambda s: snapshots.setdefault(round(s.time, 9), by_id(s.particles())))
    early, late = snapshots[0.15], snapshots[0.2]
    shock_speed = 1.7522  # exact (Rankine-Hugoniot), contact 0.92745
    for time, data in ((0.15, early), (0.2, late)):
        x = data["pos"][:, 0]
        at_shock = np.abs(x - shock_speed * time) < 0.05
        assert data["alpha_visc"][at_shock].max() > 0.8
        quiet = (x > -0.6) & (x < -0.3)  # between the two rarefactions: never compressed
        assert np.abs(data["alpha_visc"][quiet] - 0.1).max() < 1e-6
        assert data["alpha_visc"].max() <= 2.0
    x0 = early["pos"][:, 0]
    behind = (x0 > 0.92745 * 0.15 + 0.02) & (x0 < shock_speed * 0.15 - 0.04)
    assert behind.sum() >= 4
    decay = 0.2 * 0.5 * (early["c_sound"] / early["h"] + late["c_sound"] / late["h"])[behind]
    expected = np.exp(-decay * 0.05)
    observed = (late["alpha_visc"][behind] - 0.1) / (early["alpha_visc"][behind] - 0.1)
    assert np.all(expected < 0.75)  # a real decay: alpha - alpha_min loses a quarter or more
    np.testing.assert_allclose(observed, expected, rtol=0.03)
    assert abs(sim.last.e_tot / sim.initial.e_tot - 1) < 4e-6
