"""The formulations of Springel's lecture and Price's conduction: pair terms against the equations, conservation."""

import numpy as np
import pytest

from gpusph.configuration import FORMULATIONS
from gpusph.run import run_scene

from helpers import by_id, lattice_box, make_sim
from reference import ENTROPY_VARIABLE, forces
from test_conservation import energy_error, shaken_box


@pytest.mark.parametrize("formulation", FORMULATIONS)
@pytest.mark.parametrize("conduction", [False, True])
def test_forces_equal_the_equations(target, formulation, conduction):
    particles, domain = shaken_box(2, 16, seed=5)
    sim = make_sim(particles, domain, target, formulation=formulation, conduction=conduction, alpha_u=0.7,
                   h_accept=0.0)
    data = by_id(sim.particles())
    if formulation not in ENTROPY_VARIABLE:
        data["entropy"] = data["internal_energy"]
    accel, rate = forces(data, domain, gamma=5.0 / 3.0, alpha=1.0, formulation=formulation,
                         alpha_u=0.7 if conduction else None)
    np.testing.assert_allclose(data["accel"], accel, rtol=0, atol=1e-11 * np.abs(accel).max())
    np.testing.assert_allclose(data["thermal_rate"], rate, rtol=0, atol=1e-11 * np.abs(rate).max())


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_momentum_conserved_by_every_formulation(target, formulation):
    particles, domain = shaken_box(2, 16)
    sim = make_sim(particles, domain, target, formulation=formulation, conduction=True)
    scale = np.sum(particles.mass[:, None] * np.abs(particles.vel))
    p0 = np.sum(particles.mass[:, None] * particles.vel, axis=0)
    for _ in range(10):
        diag = sim.step(0.5 * sim.last.dt_next)
    assert np.max(np.abs(np.array(diag.momentum) - p0)) < 1e-13 * scale


def test_energy_formulation_conserves_energy_to_second_order(target):
    coarse, _ = energy_error(target, 3, 10, 0.3, formulation="energy")
    fine, _ = energy_error(target, 3, 10, 0.15, formulation="energy")
    assert fine < 2e-5 and 2.8 < coarse / fine < 5.0


def test_conduction_conserves_energy_and_leaves_a_uniform_state_alone(target):
    particles, domain = lattice_box(2, 16)
    sim = make_sim(particles, domain, target, formulation="energy", conduction=True, viscosity=False)
    assert np.abs(by_id(sim.particles())["thermal_rate"]).max() < 1e-14  # round-off only (u ~ 1, c ~ 1)
    # conduction only moves energy between particles: on a violently shaken box (shocks everywhere) the
    # energy error stays the integrator's, as without conduction
    errors = {}
    for conduction in (False, True):
        shaken, domain = shaken_box(2, 16)
        sim = make_sim(shaken, domain, target, formulation="energy", conduction=conduction, alpha_u=1.0)
        for _ in range(10):
            sim.step(0.5 * sim.last.dt_next)
        errors[conduction] = abs(sim.last.e_tot / sim.initial.e_tot - 1)
    assert errors[True] < 1.5 * errors[False] + 1e-7, errors


@pytest.mark.slow
@pytest.mark.parametrize("formulation", ["energy", "entropy"])
def test_conduction_removes_the_pressure_blip_of_a_contact(target, formulation):
    """A contact in pressure equilibrium (rho 1 | 4, P = 1, 1D): SPH's smoothed density makes a pressure
    blip at the contact; Price's conduction removes it (measured at t = 0.3, n = 200: max |P - 1| = 0.54
    without, 0.05 with, for both thermal variables), and energy stays conserved."""
    backend, device = target
    blips = {}
    for conduction in (False, True):
        summary = run_scene("sod", dim=1, n=200, backend=backend, device=device, progress=False, t_end=0.3,
                            settings=["rho_r=4.0", "p_r=1.0", f"formulation={formulation}",
                                      f"conduction={conduction}"])
        blips[conduction] = np.abs(summary.particles["pressure"] - 1.0).max()
        assert abs(summary["energy_error"]) < 2e-6
    assert blips[False] > 0.4
    assert blips[True] < 0.07 and blips[True] < 0.15 * blips[False]


def test_pressure_entropy_conserves_energy_to_second_order_and_keeps_entropy(target):
    """Pressure-entropy SPH on a smooth adiabatic flow with a 30% entropy variation (where it differs from
    Springel & Hernquist): energy error second order in dt (measured 1.8e-4 -> 4.6e-5, ratio 3.9; the
    entropy formulation on the same flow: 1.7e-4 -> 4.8e-5), A constant without viscosity."""
    errors = []
    for courant in (0.3, 0.15):
        particles, domain = lattice_box(3, 10)
        x = particles.pos
        particles.vel[:, 0] = 0.1 * np.sin(2 * np.pi * x[:, 0])
        particles.entropy *= 1 + 0.3 * np.sin(2 * np.pi * x[:, 1])
        sim = make_sim(particles, domain, target, viscosity=False, courant=courant, formulation="pressure-entropy")
        sim.run(0.2)
        errors.append(abs(sim.last.e_tot / sim.initial.e_tot - 1))
    assert errors[1] < 6e-5 and 3.0 < errors[0] / errors[1] < 5.0
    np.testing.assert_array_equal(by_id(sim.particles())["entropy"], particles.entropy)
