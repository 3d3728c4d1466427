"""The kick-drift-kick step and the predicted state its forces are computed from, against independent
recomputation; and the viscosity's reconstruction on a linear flow, where the jump it leaves is known exactly.

One step of the leapfrog (README 'Physics': KDK, GADGET-2's prediction), with the cooling of the entropy
Strang-split into each half kick, C(A, rho, tau) = A after tau of du/dt = -(u - u_f)/t_cool solved exactly:

    A_half = C(A_0 + dA_0 dt/2, rho_0, dt/2),  x_1 = x_0 + (v_0 + a_0 dt/2) dt
    predicted: v_p = v_0 + a_0 dt, A_p = C(A_half + dA_0 dt/2, rho_0, dt/2)  -> rho_1, P_1 = A_p rho_1^gamma, a_1, dA_1
    A_1 = C(A_half + dA_1 dt/2, rho_1, dt/2),  v_1 = v_0 + (a_0 + a_1) dt/2

Everything after the step is checked: P_1 against A_p rho_1^gamma (a predicted entropy lagging half a step, or
predicted without cooling, shows), and the accelerations and dA/dt against tests/independent.py evaluated from
(x_1, v_p, A_p) alone.
"""

import math

import numpy as np
import pytest

from helpers import by_id, lattice_box, make_sim
import independent

TIGHT = dict(h_tolerance=1e-10, h_accept=0.0)


def colliding_gas(dim, seed=2):
    """A periodic lattice, jittered, with colliding streams (every particle heated by the viscosity within a
    few steps) and unequal entropies."""
    cells = {1: 64, 2: 16}[dim]
    particles, domain = lattice_box(dim, cells, rho=2.0, pressure=1.0)
    rng = np.random.default_rng(seed)
    n = len(particles)
    particles.pos[:, :dim] = np.mod(particles.pos[:, :dim] + rng.uniform(-0.15, 0.15, (n, dim)) / cells, 1.0)
    x = particles.pos[:, 0]
    particles.vel[:, 0] = -1.0 * np.sin(2 * np.pi * x) + rng.normal(0, 0.2, n)
    if dim == 2:
        particles.vel[:, 1] = 0.6 * np.cos(2 * np.pi * particles.pos[:, 1]) + rng.normal(0, 0.2, n)
    particles.entropy *= rng.uniform(0.7, 1.3, n)
    return particles, domain


def cool(entropy, rho, tau, gamma, u_floor, t_cool):
    """C(A, rho, tau): exact relaxation of u = A rho^(gamma-1)/(gamma-1) towards u_floor (never below it)."""
    u = entropy * rho ** (gamma - 1) / (gamma - 1)
    u = np.where(u > u_floor, u_floor + (u - u_floor) * math.exp(-tau / t_cool), u)
    return u * (gamma - 1) / rho ** (gamma - 1)


@pytest.mark.parametrize("dim", [1, 2])
@pytest.mark.parametrize("cooling", [False, True], ids=["adiabatic", "cooling"])
def test_forces_after_a_step_are_those_of_the_predicted_state(target, dim, cooling):
    gamma = 5.0 / 3.0
    particles, domain = colliding_gas(dim)
    # cooling on a time scale of a few steps, towards a floor at 1/3 of the gas's u (u ~ 0.75)
    u_floor, t_cool = 0.25, 0.01
    extra = dict(cooling="floor", cooling_u_floor=u_floor, cooling_time=t_cool) if cooling else {}
    sim = make_sim(particles, domain, target, gamma=gamma, alpha=1.0, **TIGHT, **extra)
    for _ in range(3):  # into the flow: every particle now heats (dA/dt > 0)
        sim.step(sim.last.dt_next)
    before = by_id(sim.particles())
    rate_before = independent.engine_rate(before)
    assert np.mean(rate_before > 0) > 0.7  # measured 78% (1D), more in 2D
    dt = sim.last.dt_next
    sim.step(dt)
    after = by_id(sim.particles())
    rate_after = independent.engine_rate(after)
    half = 0.5 * dt

    def c(a, rho):
        return cool(a, rho, half, gamma, u_floor, t_cool) if cooling else a

    entropy_half = c(before["entropy"] + rate_before * half, before["rho"])
    entropy_pred = c(entropy_half + rate_before * half, before["rho"])
    vel_pred = before["vel"] + before["accel"] * dt
    # the pressure of the step's force pass comes from the predicted entropy (measured: equal to 3e-16; a
    # prediction lagging half a step is 0.6-2% off, one without cooling 7%)
    np.testing.assert_allclose(after["pressure"], entropy_pred * after["rho"] ** gamma, rtol=1e-12)
    # the closing kick: A_1 = C(A_half + dA_1 dt/2, rho_1) and v_1 = v_0 + (a_0 + a_1) dt/2
    np.testing.assert_allclose(after["entropy"], c(entropy_half + rate_after * half, after["rho"]),
                               rtol=1e-12)
    np.testing.assert_allclose(after["vel"], before["vel"] + (before["accel"] + after["accel"]) * half, rtol=0,
                               atol=1e-12 * np.abs(after["vel"]).max())
    # the prediction differs from the synchronised state by a relevant amount (else this tests nothing)
    assert np.max(np.abs(entropy_pred / after["entropy"] - 1)) > 1e-4
    # the forces of the step: those of (x_1, v_p, A_p), recomputed from scratch (measured agreement 9e-11)
    ref = independent.evaluate(after["pos"], vel_pred, after["mass"], entropy_pred, dim, gamma, box=(1.0, 1.0, 1.0),
                               periodic=domain.periodic, alpha=1.0)
    np.testing.assert_allclose(after["h"], ref.h, rtol=1e-8)
    np.testing.assert_allclose(after["accel"], ref.accel, rtol=0, atol=1e-8 * np.abs(ref.accel).max())
    np.testing.assert_allclose(rate_after, ref.dentropy_dt, rtol=0, atol=1e-8 * ref.dentropy_dt.max())


RESIDUAL = 0.75
GRADIENT = np.array([[-0.4, 0.3, 0.1], [0.2, -0.5, 0.2], [-0.1, 0.3, -0.3]])


@pytest.mark.parametrize("dim,cells", [(1, 64), (2, 32)])
def test_reconstruction_leaves_the_residual_of_a_linear_flow(target, dim, cells):
    """v = G (x - 1/2) on a periodic lattice. The reconstruction's gradient is exact for a linear field, so each
    side predicts the whole jump, G d, and both slopes agree (limiter 1); the jump left at the pair midpoint is
    v_ij - (1/2) (G d + G d) = 0, and with a residual r the viscosity sees exactly r w_ij. With r = 0.75 the
    viscous forces and heating are the seed's with w_ij -> 0.75 w_ij in Pi_ij (the heating keeps the raw w_ij):
    independent evaluation. (At r = 0 the result is 0 for any jump of the reconstruction at least the true one,
    because the approach speed is clipped to [w_ij, 0]: a full jump instead of the half would not show there.)
    Only particles whose neighbours' neighbours all lie within the linear part (away from the box's seam) are
    compared (their accelerations vanish by symmetry; the heating is the check); measured agreement 4e-16 (1D),
    2e-12 (2D); a full jump instead of the half would leave 0.5 w_ij, a heating 33% lower."""
    particles, domain = lattice_box(dim, cells)
    g = np.zeros((3, 3))
    g[:dim, :dim] = GRADIENT[:dim, :dim]
    particles.vel[:] = (particles.pos - 0.5) @ g.T
    gamma = 5.0 / 3.0
    sim = make_sim(particles, domain, target, gamma=gamma, viscosity_reconstruction=True,
                   reconstruction_residual=RESIDUAL, **TIGHT)
    data = by_id(sim.particles())
    ref = independent.evaluate(particles.pos, particles.vel, particles.mass, particles.entropy, dim, gamma,
                               box=(1.0, 1.0, 1.0), periodic=domain.periodic, approach_fraction=RESIDUAL)
    margin = 2.0 * ref.h.max() + 1.0 / cells
    inside = np.all((data["pos"][:, :dim] > margin) & (data["pos"][:, :dim] < 1.0 - margin), axis=1)
    assert inside.sum() >= 4
    heat = ref.dentropy_dt[inside]
    assert heat.min() > 0  # every interior particle is compressed along some pair and heated
    np.testing.assert_allclose(independent.engine_rate(data)[inside], heat, rtol=1e-9)
    # and the raw seed viscosity would be clearly different (the check has teeth)
    raw = independent.evaluate(particles.pos, particles.vel, particles.mass, particles.entropy, dim, gamma,
                               box=(1.0, 1.0, 1.0), periodic=domain.periodic, h=ref.h)
    assert np.all(raw.dentropy_dt[inside] > 1.2 * heat)
