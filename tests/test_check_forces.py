"""The engine's derived state and forces against an independent evaluation (tests/independent.py) that starts
from positions, masses, entropies and velocities alone, on gas far from rho = 1: mean density 4 with a +-30%
gradient, masses unequal by up to +-40%, entropy varying by +-30%, and a velocity field of compression plus
shear (supersonic in places), Balsara switch on, in 1D, 2D and 3D.

The existing force test (test_forces.py) takes rho, c, f and the Balsara factor from the engine; here every one of
them is recomputed, so a wrong sound speed (c without gamma), a grad-h factor written for 3D only, or a Balsara
switch fed rho |curl v| instead of |curl v| (identical at rho = 1) shows.

The engine runs with h_tolerance = 1e-10 and h_accept = 0 (every h verified), so that both sides solve the same
constraint to round-off. Measured agreement (f64, both backends): h and rho 1e-12 relative, f, P, c, B 1e-11,
accelerations and dA/dt 1e-11 of their largest value, dt_next 1e-12; the bounds below are 1e-8 (h, rho, f, P, c,
B, dt), 1e-8 of the largest value (forces): far above round-off, far below any of the bugs (1e-3 and more).
"""

import numpy as np
import pytest

from gpusph import Domain, Parameters, Particles, Simulation

from helpers import by_id
import independent

CELLS = {1: 64, 2: 18, 3: 9}
GAMMA = {1: 1.4, 2: 1.4, 3: 5.0 / 3.0}


def dense_sheared_gas(dim, seed=7):
    """Periodic unit box, lattice displaced into a +-30% density gradient along every axis, mean density 4,
    unequal masses, entropy gradient, and v = compression along each axis + shear across it."""
    rng = np.random.default_rng(seed)
    cells = CELLS[dim]
    grid = (np.arange(cells) + 0.5) / cells
    axes = np.meshgrid(*([grid] * dim), indexing="ij")
    q = np.stack([a.ravel() for a in axes], axis=1)
    n = len(q)
    pos = np.zeros((n, 3))
    # x = q + (a / 2 pi) sin(2 pi q): density ~ 1 / (1 + a cos 2 pi q), a = 0.3, plus a little disorder
    pos[:, :dim] = np.mod(q + 0.3 / (2 * np.pi) * np.sin(2 * np.pi * q)
                          + rng.uniform(-0.1, 0.1, (n, dim)) / cells, 1.0)
    mass = 4.0 / n * rng.uniform(0.6, 1.4, n)  # mean density 4
    x = pos[:, 0]
    y = pos[:, 1] if dim > 1 else 0.0 * x
    entropy = 0.2 * (1 + 0.3 * np.sin(2 * np.pi * (x + 0.5 * y)))  # P ~ 2 at rho ~ 4
    vel = np.zeros((n, 3))
    vel[:, 0] = -0.8 * np.sin(2 * np.pi * x)  # compression towards x = 0, expansion from x = 1/2
    if dim > 1:
        vel[:, 0] += 0.6 * np.sin(2 * np.pi * y)  # shear
        vel[:, 1] = -0.5 * np.sin(2 * np.pi * y) + 0.4 * np.cos(2 * np.pi * x)
    if dim > 2:
        z = pos[:, 2]
        vel[:, 2] = 0.5 * np.sin(2 * np.pi * x) - 0.3 * np.sin(2 * np.pi * z)
        vel[:, 1] += 0.3 * np.cos(2 * np.pi * z)
    vel[:, :dim] += rng.normal(0, 0.05, (n, dim))
    domain = Domain(dim, (0.0, 0.0, 0.0), tuple(1.0 if a < dim else 0.0 for a in range(3)),
                    tuple(a < dim for a in range(3)))
    h0 = np.full(n, 2.0 / cells)
    return Particles(pos=pos, vel=vel, mass=mass, entropy=entropy, h=h0), domain


def reference_for(particles, domain, gamma, **kw):
    return independent.evaluate(particles.pos, particles.vel, particles.mass, particles.entropy, domain.dim, gamma,
                                box=(1.0, 1.0, 1.0), periodic=domain.periodic, **kw)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_state_and_forces_from_positions_masses_entropies(target, dim):
    particles, domain = dense_sheared_gas(dim)
    gamma, alpha = GAMMA[dim], 0.8
    backend, device = target
    sim = Simulation(particles, domain, Parameters(gamma=gamma, alpha=alpha, balsara=True, h_tolerance=1e-10,
                                                   h_accept=0.0), backend=backend, device=device)
    data = by_id(sim.particles())
    ref = reference_for(particles, domain, gamma, alpha=alpha, balsara=True)
    # the set is what it claims to be: dense, with a density gradient, unequal masses, real shear, some switch
    assert 3.0 < ref.rho.mean() < 5.0 and ref.rho.max() / ref.rho.min() > 1.5
    assert np.abs(ref.grad_h - 1).max() > 0.01  # grad-h terms matter
    if dim > 1:
        assert np.median(ref.curl_v) > 0.5 * np.median(np.abs(ref.div_v))
        assert 0.05 < np.median(ref.balsara) < 0.95
    for key in ("h", "rho", "grad_h", "pressure", "c_sound", "balsara"):
        np.testing.assert_allclose(data[key], getattr(ref, key), rtol=1e-8, atol=0, err_msg=key)
    scale = np.abs(ref.accel).max()
    np.testing.assert_allclose(data["accel"], ref.accel, rtol=0, atol=1e-8 * scale)
    heat = np.abs(ref.dentropy_dt).max()
    assert heat > 0
    np.testing.assert_allclose(independent.engine_rate(data), ref.dentropy_dt, rtol=0, atol=1e-8 * heat)
    assert sim.last.dt_next == pytest.approx(ref.dt, rel=1e-8)
