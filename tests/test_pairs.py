"""Pair-level tests of the shared source on its NumPy binding (``gpusph.host``): milliseconds, nothing compiled.

Each formulation's pressure term against its equation (written here again from the formulas of Springel's
lecture and the papers), the symmetry in i and j that conserves momentum, pressure-entropy reducing to the
Springel & Hernquist (2002) term for equal A, and the cooling conversion of every thermal variable.
"""

import math

import numpy as np
import pytest

from gpusph.configuration import FORMULATIONS, KernelConfig
from gpusph.host import host_binding, host_physics

GAMMA = 5.0 / 3.0
RNG = np.random.default_rng(7)


def cubic_dw_dr(r, h, dim=3):
    """dW/dr of the cubic spline with support h (sigma 4/3, 40/(7 pi), 8/pi), written out again."""
    sigma = {1: 4.0 / 3.0, 2: 40.0 / (7.0 * math.pi), 3: 8.0 / math.pi}[dim]
    u = r / h
    dw = u * (18.0 * u - 12.0) if u < 0.5 else (-6.0 * (1.0 - u) ** 2 if u < 1.0 else 0.0)
    return sigma / h ** (dim + 1) * dw


def pair_inputs(phys, h_i, h_j, r, p, rho, f):
    """The per-pair inputs the force pass hands a formulation: force factors and kernel gradients."""
    # pressure-entropy keeps y^(gamma - 2) there instead (its own end of the density pass)
    force_factor = getattr(phys, "particle_force_factor", lambda f, p, rho: rho ** (GAMMA - 2.0))
    factor = [force_factor(f[k], p[k], rho[k]) for k in (0, 1)]
    dw_i, dw_j = cubic_dw_dr(r, h_i), cubic_dw_dr(r, h_j)
    return factor, dw_i, dw_j, phys.mean_kernel_gradient(r, h_i, h_j, dw_i, dw_j)


# the pressure part of dv_i/dt = -m_j pair r_ij / r, from each formulation's equation of motion
EQUATIONS = {
    "entropy": lambda p, rho, f, dwi, dwj, dwh: f[0] * p[0] / rho[0] ** 2 * dwi + f[1] * p[1] / rho[1] ** 2 * dwj,
    "energy": lambda p, rho, f, dwi, dwj, dwh: f[0] * p[0] / rho[0] ** 2 * dwi + f[1] * p[1] / rho[1] ** 2 * dwj,
    "energy-hbar": lambda p, rho, f, dwi, dwj, dwh: (p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2) * dwh,
    "energy-wbar": lambda p, rho, f, dwi, dwj, dwh: (p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2) * 0.5 * (dwi + dwj),
    "energy-asymmetric": lambda p, rho, f, dwi, dwj, dwh: (p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2) * 0.5 * (dwi + dwj),
    "entropy-wbar": lambda p, rho, f, dwi, dwj, dwh: (p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2) * 0.5 * (dwi + dwj),
    "geometric": lambda p, rho, f, dwi, dwj, dwh: 2.0 * math.sqrt(p[0] * p[1]) / (rho[0] * rho[1]) * 0.5 * (dwi + dwj),
}
# the adiabatic du_i/dt per unit m_j w_ij (zero where A is evolved)
HEATING = {
    "entropy": lambda p, rho, f, dwi, dwj, dwh: 0.0,
    "entropy-wbar": lambda p, rho, f, dwi, dwj, dwh: 0.0,
    "energy": lambda p, rho, f, dwi, dwj, dwh: f[0] * p[0] / rho[0] ** 2 * dwi,
    "energy-hbar": lambda p, rho, f, dwi, dwj, dwh: 0.5 * (p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2) * dwh,
    "energy-wbar": lambda p, rho, f, dwi, dwj, dwh: 0.25 * (p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2) * (dwi + dwj),
    "energy-asymmetric": lambda p, rho, f, dwi, dwj, dwh: p[0] / rho[0] ** 2 * 0.5 * (dwi + dwj),
    "geometric": lambda p, rho, f, dwi, dwj, dwh: math.sqrt(p[0] * p[1]) / (rho[0] * rho[1]) * 0.5 * (dwi + dwj),
}


def random_pair():
    h_i, h_j = RNG.uniform(0.8, 1.2, 2)
    r = RNG.uniform(0.05, 0.95) * max(h_i, h_j)
    return h_i, h_j, r, RNG.uniform(0.5, 3.0, 2), RNG.uniform(0.5, 4.0, 2), RNG.uniform(0.7, 1.3, 2)


@pytest.mark.parametrize("formulation", sorted(EQUATIONS))
def test_pressure_term_is_its_equation(formulation):
    phys = host_physics(3, "cubic", formulation)
    arrays = (np.ones(2), np.ones(2), np.ones(2), np.array([GAMMA]))  # mass, thermal, grad_h, params
    for _ in range(20):
        h_i, h_j, r, p, rho, f = random_pair()
        factor, dw_i, dw_j, dw_mean = pair_inputs(phys, h_i, h_j, r, p, rho, f)
        hbar = cubic_dw_dr(r, 0.5 * (h_i + h_j))
        pair = phys.pressure_pair(0, 1, factor[0], factor[1], dw_i, dw_j, dw_mean, *arrays)
        expected = EQUATIONS[formulation](p, rho, f, dw_i, dw_j, hbar)
        assert pair == pytest.approx(expected, rel=1e-12)
        heating = phys.pressure_heating(1.0, factor[0], factor[1], dw_i, dw_mean)
        assert heating == pytest.approx(HEATING[formulation](p, rho, f, dw_i, dw_j, hbar), rel=1e-12, abs=0.0)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_pair_coefficient_is_symmetric(formulation):
    """a_i += -m_j pair r_ij / r and a_j += -m_i pair r_ji / r cancel in the total momentum only if the pair
    coefficient is the same number seen from both sides: exactly, not to a tolerance."""
    phys = host_physics(3, "cubic", formulation)
    for _ in range(20):
        h_i, h_j, r, p, rho, f = random_pair()
        mass, thermal = RNG.uniform(0.5, 2.0, 2), RNG.uniform(0.1, 2.0, 2)
        grad_h = RNG.uniform(-0.2, 0.2, 2)  # pressure-entropy's correction q
        factor, dw_i, dw_j, dw_mean = pair_inputs(phys, h_i, h_j, r, p, rho, f)
        dw_mean_ji = phys.mean_kernel_gradient(r, h_j, h_i, dw_j, dw_i)
        assert dw_mean_ji == dw_mean
        params = np.array([GAMMA])
        ij = phys.pressure_pair(0, 1, factor[0], factor[1], dw_i, dw_j, dw_mean, mass, thermal, grad_h, params)
        ji = phys.pressure_pair(1, 0, factor[1], factor[0], dw_j, dw_i, dw_mean_ji, mass, thermal, grad_h, params)
        assert ij == ji


def test_pressure_entropy_reduces_to_springel_hernquist_for_equal_entropy():
    """For A_i = A_j the pressure-entropy equations of motion (Hopkins 2013) are those of Springel & Hernquist:
    y = A^(1/gamma) rho, g_ij = 1 - q_i m_j / x_j = f_i, so the pair term is f_i P_i/rho_i^2 dW(h_i) + ..."""
    pe, se = host_physics(3, "cubic", "pressure-entropy"), host_physics(3, "cubic", "entropy")
    for _ in range(20):
        h_i, h_j, r, _, rho, _ = random_pair()
        a = RNG.uniform(0.2, 3.0)
        mass = RNG.uniform(0.5, 2.0, 2)
        drho_dh = RNG.uniform(-3.0, -0.5, 2) * rho
        h = np.array([h_i, h_j])
        f = 1.0 / (1.0 + h * drho_dh / (3.0 * rho))
        y = a ** (1.0 / GAMMA) * rho
        q = h * f * (a ** (1.0 / GAMMA) * drho_dh) / (3.0 * rho)
        dw_i, dw_j = cubic_dw_dr(r, h_i), cubic_dw_dr(r, h_j)
        dw_mean = 0.5 * (dw_i + dw_j)
        pair = pe.pressure_pair(0, 1, y[0] ** (GAMMA - 2.0), y[1] ** (GAMMA - 2.0), dw_i, dw_j, dw_mean, mass,
                                np.full(2, a), q, np.array([GAMMA]))
        p = a * rho ** GAMMA
        factor = [se.particle_force_factor(f[k], p[k], rho[k]) for k in (0, 1)]
        reference = se.pressure_pair(0, 1, factor[0], factor[1], dw_i, dw_j, dw_mean, mass, None, None, None)
        assert pair == pytest.approx(reference, rel=1e-12)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_cooling_keeps_the_thermal_variable_of_each_formulation(formulation):
    """With a cooling time far beyond the step, cooling changes nothing: A comes back as A, u as u. (Converting
    u back to A only for 'entropy' wrote u into pressure-entropy's A: 1 came back as 2.38 at rho = 2.)"""
    config = KernelConfig(dim=3, periodic=(True, True, True), formulation=formulation, cooling="floor")
    phys = host_binding(config)
    params = np.zeros(phys.N_PARAMS)
    params[phys.P_GAMMA], params[phys.P_COOLING_TIME], params[phys.P_COOLING_U_FLOOR] = GAMMA, 1e30, 0.0
    for thermal, rho in ((1.0, 2.0), (0.3, 0.5), (2.0, 7.0)):
        assert phys.cooled_thermal(thermal, rho, 0.01, params) == pytest.approx(thermal, rel=1e-12)
    # and with cooling: u relaxes to the floor as u_floor + (u - u_floor) exp(-dt / t_cool), in either variable
    params[phys.P_COOLING_TIME], params[phys.P_COOLING_U_FLOOR] = 0.5, 0.1
    rho, u = 2.0, 1.5
    thermal = phys.thermal_from_internal_energy(u, rho, GAMMA)
    cooled = phys.internal_energy_from_thermal(phys.cooled_thermal(thermal, rho, 0.2, params), rho, GAMMA)
    assert cooled == pytest.approx(0.1 + (u - 0.1) * math.exp(-0.2 / 0.5), rel=1e-12)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_thermal_variable_conversions_are_the_equation_of_state(formulation):
    phys = host_physics(3, "cubic", formulation)
    rho, u = 2.5, 0.7
    thermal = phys.thermal_from_internal_energy(u, rho, GAMMA)
    assert phys.internal_energy_from_thermal(thermal, rho, GAMMA) == pytest.approx(u, rel=1e-14)
    pressure = phys.pressure_from_thermal(thermal, rho, GAMMA)
    assert pressure == pytest.approx((GAMMA - 1.0) * rho * u, rel=1e-14)
    expected_thermal = u * (GAMMA - 1.0) / rho ** (GAMMA - 1.0) if phys.THERMAL == "entropy" else u
    assert thermal == pytest.approx(expected_thermal, rel=1e-14)
    # the rate: du/dt = 1 gives dA/dt = (gamma - 1) / rho^(gamma - 1)
    rate = phys.thermal_rate_from_heating(1.0, rho, GAMMA)
    assert rate == pytest.approx((GAMMA - 1.0) / rho ** (GAMMA - 1.0) if phys.THERMAL == "entropy" else 1.0)


def test_grad_h_factor_in_each_dimension():
    """f_i = [1 + h_i / (d rho_i) d rho_i/dh_i]^-1 with the dimension d of the run (not 3)."""
    for dim in (1, 2, 3):
        phys = host_physics(dim)
        assert phys.grad_h_factor(0.5, 2.0, -3.0) == pytest.approx(1.0 / (1.0 - 0.5 * 3.0 / (dim * 2.0)))


def test_signal_velocity_and_viscosity_of_a_pair():
    """v_sig = c_i + c_j - 3 w_ij for approaching pairs (w < 0), c_i + c_j otherwise; Pi_ij = -(alpha/2) v_sig
    w_ij / rho_ij for approaching pairs, else 0 (Monaghan 1997, Springel 2005 eq. 13-14)."""
    phys = host_physics(3)
    assert phys.signal_velocity(1.0, 2.0, -0.5) == pytest.approx(4.5)
    assert phys.signal_velocity(1.0, 2.0, 0.5) == pytest.approx(3.0)
    assert phys.viscous_pi(0.8, 1.0, 2.0, -0.5, 1.5) == pytest.approx(-0.4 * 4.5 * -0.5 / 1.5)
    assert phys.viscous_pi(0.8, 1.0, 2.0, 0.5, 1.5) == 0.0


def test_balsara_switch_uses_the_velocity_curl_not_the_momentum_curl():
    """f = |div v| / (|div v| + |curl v| + 1e-4 c / h) (Balsara 1995): pure compression 1, pure shear ~0."""
    phys = host_physics(3)
    assert phys.balsara_switch(-2.0, 0.0, 1.0, 0.1) == pytest.approx(2.0 / (2.0 + 1e-3))
    assert phys.balsara_switch(-1.0, 1.0, 1.0, 0.1) == pytest.approx(1.0 / (2.0 + 1e-3))
    assert phys.balsara_switch(0.0, 3.0, 1.0, 0.1) == 0.0


def test_conduction_pair_is_antisymmetric():
    phys = host_physics(3)
    ij = phys.conduction_pair(1.0, 2.0, 0.5, 1.3, 0.4, 1.1, -0.7)
    ji = phys.conduction_pair(1.0, 0.5, 2.0, 0.4, 1.3, 1.1, -0.7)
    assert ij == -ji and ij == pytest.approx(1.0 * math.sqrt(0.9 / 1.1) * 1.5 / 1.1 * -0.7)


def test_numpy_binding_runs_the_density_pass_like_the_device():
    """The loop bodies run on NumPy too (the walk expanded to brute force): the density pass of a small
    periodic 2D box gives the device's h, rho and pressure, summed in another order (to round-off)."""
    from gpusph.host import run_item

    from helpers import by_id, make_sim
    from test_conservation import shaken_box

    particles, domain = shaken_box(2, 6, seed=2)
    sim = make_sim(particles, domain, ("warp", "cpu"), h_accept=0.0)
    device = by_id(sim.particles())
    phys = host_binding(sim.config)
    n = sim.n
    rows = sim.rows
    arrays = {"pos": particles.pos.copy(), "vel_pred": particles.vel.copy(), "mass": particles.mass.copy(),
              "thermal_pred": particles.entropy.copy(), "h": particles.h.copy(), "params": rows.real.copy(),
              "iparams": rows.int.copy()}
    arrays.update({name: np.zeros(n) for name in ("rho", "grad_h", "pressure", "c_sound", "force_factor")})
    arrays["balsara"] = np.ones(n)
    arrays.update({name: np.zeros((1, 3)) for name in ("grad_vx", "grad_vy", "grad_vz")})
    arrays["status"] = np.zeros(n, dtype=np.int64)
    arrays["cell_start"] = arrays["cell_end"] = np.zeros(1, dtype=np.int64)
    item = phys.density_pass
    names = item.__code__.co_varnames[1:item.__code__.co_argcount]
    run_item(item, n, *[arrays[name] for name in names])
    for name, key in (("h", "h"), ("rho", "rho"), ("pressure", "pressure")):
        np.testing.assert_allclose(arrays[name], device[key], rtol=1e-12)
    assert np.all(arrays["status"] % phys.STATUS_ITERATION == phys.STATUS_OK)
