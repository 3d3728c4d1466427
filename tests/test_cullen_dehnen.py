"""The Cullen & Dehnen (2010) viscosity switch: its formulas on the NumPy binding (milliseconds), then on both
frameworks a shear flow (alpha decays as if no shock were there), Sod's tube (alpha rises ahead of the shock,
before the particle is reached; gas no wave has reached keeps alpha_min = 0; energy conserved) and the same run
with individual time steps."""

import math

import numpy as np
import pytest

from gpusph.configuration import KernelConfig
from gpusph.host import host_binding
from gpusph.simulation import Parameters, Simulation

from helpers import by_id, lattice_box, make_sim, parameter_row
from test_check_cooling import sod_tube

SHOCK_SPEED = 1.7522  # Sod (gamma = 1.4): the exact shock speed (Rankine-Hugoniot)


@pytest.fixture(scope="module")
def phys():
    return host_binding(KernelConfig(dim=3, periodic=(True, True, True), viscosity_switch="cullen-dehnen"))


def params(alpha_min=0.0, alpha_max=2.0, decay=0.1):
    return parameter_row(alpha_min=alpha_min, alpha_max=alpha_max, alpha_decay=decay)


def test_shear_of_a_velocity_gradient(phys):
    s = 0.7
    shear = [np.array([0.0, s, 0.0]), np.zeros(3), np.zeros(3)]  # v_x = s y: tr(S S^T) = s^2 / 2
    assert phys.shear_squared(*shear) == pytest.approx(0.5 * s * s, rel=1e-14)
    compression = [np.array([-s, 0, 0.0]), np.array([0, -s, 0.0]), np.array([0, 0, -s])]  # isotropic: no shear
    assert phys.shear_squared(*compression) == pytest.approx(0.0, abs=1e-15)
    rotation = [np.array([0.0, s, 0.0]), np.array([-s, 0.0, 0.0]), np.zeros(3)]  # rigid rotation: no shear
    assert phys.shear_squared(*rotation) == pytest.approx(0.0, abs=1e-15)
    g = np.random.default_rng(4).normal(size=(3, 3))
    traceless = 0.5 * (g + g.T) - np.trace(g) / 3 * np.eye(3)
    assert phys.shear_squared(*g) == pytest.approx(np.sum(traceless ** 2), rel=1e-13)


def test_shear_limiter(phys):
    # xi = q^2 / (q^2 + tr(S S^T)), q = 2 (1 - R)^4 div v (Cullen & Dehnen 2010 eq. 18)
    assert phys.shear_limiter(-1.0, 0.0, -1.0) == 1.0  # pure compression
    assert phys.shear_limiter(0.0, 0.5, 0.0) == 0.0  # pure shear
    assert phys.shear_limiter(0.0, 0.0, 0.0) == 1.0  # at rest: nothing to protect
    div, shear2, r = -0.3, 0.2, -0.4
    q = 2 * (1 - r) ** 4 * div
    assert phys.shear_limiter(div, shear2, r) == pytest.approx(q * q / (q * q + shear2), rel=1e-14)
    # a particle whose neighbours all diverge (R = 1, a rarefaction) gets no shock weight
    assert phys.shear_limiter(-0.3, 0.2, 1.0) == 0.0


def test_alpha_follows_the_shock_indicator_up_at_once_and_decays_exponentially(phys):
    row = params(alpha_min=0.05)
    h, v_sig, dt = 0.1, 2.0, 0.01
    rate = -40.0  # d(div v)/dt
    a = 1.0 * (-rate) * h * h  # xi = 1
    alpha_loc = 2.0 * a / (v_sig ** 2 + a)
    assert phys.cullen_dehnen_alpha(0.05, 0.0 + rate * dt, 0.0, 1.0, h, v_sig, dt, row) == pytest.approx(
        alpha_loc, rel=1e-13)
    # above alpha_loc: an exponential decay towards it with tau = h / (l v_sig)
    alpha = phys.cullen_dehnen_alpha(1.5, rate * dt, 0.0, 1.0, h, v_sig, dt, row)
    assert alpha == pytest.approx(alpha_loc + (1.5 - alpha_loc) * math.exp(-0.1 * v_sig * dt / h), rel=1e-13)
    # a diverging flow, or one that converges ever less, is no shock: alpha decays to alpha_min
    for now, before in ((0.5, 0.1), (-0.1, -0.5)):
        alpha = phys.cullen_dehnen_alpha(1.0, now, before, 1.0, h, v_sig, dt, row)
        assert alpha == pytest.approx(0.05 + 0.95 * math.exp(-0.1 * v_sig * dt / h), rel=1e-13)
    # the shear limiter scales the indicator
    assert phys.cullen_dehnen_alpha(0.0, rate * dt, 0.0, 0.0, h, v_sig, dt, row) == 0.05
    # bounded by alpha_max however strong the shock
    assert phys.cullen_dehnen_alpha(0.0, -1e12, 0.0, 1.0, h, v_sig, dt, row) <= 2.0


def test_alpha_decays_in_a_shear_flow(target):
    """A shear flow v_x = 0.3 sin(2 pi y) on a perturbed lattice: div v is noise, and the shear limiter keeps
    it from feeding alpha, which decays from 1 at the pure rate exp(-l v_sig t / h) (v_sig >= c, so at least as
    fast as exp(-l c t / h); measured at t = 1: mean 0.229 against 0.241). Morris & Monaghan's switch,
    fed by the noise, stays above its pure decay (measured 0.189 against 0.058)."""
    particles, domain = lattice_box(2, 24)
    rng = np.random.default_rng(5)
    particles.pos[:, :2] = np.mod(particles.pos[:, :2] + rng.normal(0, 0.05 / 24, (len(particles), 2)), 1.0)
    particles.vel[:, 0] = 0.3 * np.sin(2 * np.pi * particles.pos[:, 1])
    sim = make_sim(particles, domain, target, viscosity_switch="cullen-dehnen", alpha=1.0)
    sim.run(1.0)
    data = by_id(sim.particles())
    pure = np.exp(-0.1 * data["c_sound"] / data["h"] * 1.0)
    assert 0.5 * pure.mean() < data["alpha_visc"].mean() < 1.0 * pure.mean()
    assert data["alpha_visc"].max() < 1.05 * pure.max()


def sod_run(target, time_steps="global", n=320):
    backend, device = target
    particles, domain = sod_tube(n)
    sim = Simulation(particles, domain, Parameters(gamma=1.4, viscosity_switch="cullen-dehnen", alpha=0.0,
                                                   time_steps=time_steps), backend=backend, device=device)
    snapshots = {}
    sim.run(0.2, output_times=[0.1, 0.15],
            on_output=lambda s: snapshots.setdefault(round(s.time, 9), by_id(s.particles())))
    return sim, snapshots


@pytest.mark.parametrize("time_steps", ["global", "individual"])
def test_alpha_rises_ahead_of_the_sod_shock(target, time_steps):
    """Sod's tube (n = 320 on the left, alpha starting at 0): at t = 0.1, 0.15 and 0.2 some particle still
    at rest ahead of the shock (density within 2% of 0.125, |v| < 0.02) already has alpha > 0.3 (measured
    0.46 at t = 0.2: the change of div v announces the shock before it arrives), the shock itself gets
    alpha > 0.5 (measured 0.7), gas between the rarefactions keeps alpha < 1e-6 and energy is conserved (the
    viscous work is the heat; measured -2.9e-6 with the global step)."""
    sim, snapshots = sod_run(target, time_steps)
    for time, data in snapshots.items():
        x, v, rho, alpha = data["pos"][:, 0], data["vel"][:, 0], data["rho"], data["alpha_visc"]
        front = SHOCK_SPEED * time
        ahead = (x > front) & (x < front + 0.1) & (np.abs(v) < 0.02) & (np.abs(rho / 0.125 - 1) < 0.02)
        assert ahead.any() and alpha[ahead].max() > 0.3, time
        assert alpha[np.abs(x - front) < 0.03].max() > 0.5, time
        assert alpha[(x > -0.6) & (x < -0.3)].max() < 1e-6
        # undisturbed between this shock and the mirror one running in from the periodic interface at x = 1
        # (measured at most 9e-4 two smoothing lengths ahead of either)
        assert alpha[(x > front + 0.12) & (x < 1 - front - 0.12)].max() < 1e-2
        assert alpha.max() <= 2.0
    # individual steps: 1.8e-4 (measured; constant alpha = 1 gives 1.5e-4 there, the bins' own error)
    assert abs(sim.last.e_tot / sim.initial.e_tot - 1) < (1e-5 if time_steps == "global" else 2.5e-4)


def test_sod_as_accurate_as_constant_viscosity(target):
    """Sod 1D at n = 320: L1 density 6.4e-3 with the switch (measured) against 6.6e-3 with constant alpha = 1."""
    from gpusph.run import run_scene

    backend, device = target
    result = run_scene("sod", dim=1, n=320, backend=backend, device=device, progress=False,
                       settings=["viscosity_switch=cullen-dehnen", "alpha=0"])
    assert result["metrics"]["L1_density"] < 6.6e-3


def test_sedov_blast_as_accurate_as_constant_viscosity(target):
    """Sedov 2D, n = 32 (individual time steps, the scene's default): shock radius -5.5% with the switch against
    -5.6% with constant alpha = 1, energy error 1.5e-3 against 1.7e-3 (measured, Taichi f64); the switch must
    not lose the blast (radius within 6.5% of the similarity solution, energy within 2.5e-3)."""
    from gpusph.run import run_scene

    backend, device = target
    result = run_scene("sedov", dim=2, n=32, backend=backend, device=device, progress=False,
                       settings=["viscosity_switch=cullen-dehnen", "alpha=0"])
    assert abs(result["metrics"]["shock_radius_error"]) < 0.065
    assert abs(result["energy_error"]) < 2.5e-3
