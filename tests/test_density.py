"""Pass 1: the density estimate and the h iteration on the seed's constraint."""

import numpy as np
import pytest

from gpusph import Domain, Particles
from gpusph.physics.kernels import DEFAULT_NEIGHBOURS, UNIT_BALL_VOLUME

from helpers import by_id, lattice_box, make_sim
from reference import check_kernel_table_against_shared_source, density
import independent


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_reference_kernel_is_the_shared_one(dim):
    assert check_kernel_table_against_shared_source(dim) < 1e-14


def clumpy_particles(dim, n, periodic, seed=1):
    """Random points whose number density varies by ~30x across the box: strongly varying h."""
    rng = np.random.default_rng(seed)
    pos = np.zeros((n, 3))
    u = rng.random((n, dim))
    pos[:, :dim] = u ** 3  # dense near the origin corner
    if periodic:
        pos[:, :dim] = np.mod(pos[:, :dim] + 0.1, 1.0)
    mass = rng.uniform(0.5, 1.5, n) / n
    domain = Domain(dim, (0.0, 0.0, 0.0), tuple(1.0 if a < dim else 0.0 for a in range(3)),
                    tuple(periodic and a < dim for a in range(3)))
    h0 = np.full(n, 0.5 * (DEFAULT_NEIGHBOURS[dim] / n) ** (1.0 / dim))
    return Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=np.ones(n), h=h0), domain


@pytest.mark.parametrize("dim,periodic", [(1, True), (2, False), (3, True), (3, False)])
def test_h_iteration_meets_constraint_and_density_is_the_sph_sum(target, dim, periodic):
    n = {1: 300, 2: 600, 3: 1200}[dim]
    particles, domain = clumpy_particles(dim, n, periodic)
    sim = make_sim(particles, domain, target, h_accept=0.0)  # every h verified by a neighbour loop
    data = by_id(sim.particles())
    m_sph = DEFAULT_NEIGHBOURS[dim] * particles.mass.mean()
    constraint = UNIT_BALL_VOLUME[dim] * data["h"] ** dim * data["rho"]
    assert np.max(np.abs(constraint / m_sph - 1)) < sim.parameters.h_tolerance * 1.0001
    reference = density(data["pos"], data["mass"], data["h"], domain)
    np.testing.assert_allclose(data["rho"], reference, rtol=1e-11)
    # h itself, solved independently by bisection on the same constraint (tests/independent.py), on a set whose
    # h varies by more than 5x: the engine meets h^d rho to 1e-5, and d ln(h^d rho) / d ln h = d / f, so h to
    # 1e-5 f / d to first order (measured: 6.6e-5 in 1D, where f reaches 13; 0.994e-5 f / d at most)
    d = independent.separations(data["pos"], dim, domain.size, domain.periodic)
    reach = 0.5 if periodic else 2.0
    h = independent.solve_h(np.linalg.norm(d, axis=-1), data["mass"], dim, DEFAULT_NEIGHBOURS[dim], reach)
    assert h.max() / h.min() > 5
    assert np.all(np.abs(data["h"] / h - 1) <= 1.1e-5 * np.maximum(data["grad_h"], 1.0) / dim)


@pytest.mark.parametrize("precision,tolerance", [("f64", 1e-12), ("f32", 1e-5)])
def test_uniform_lattice_1d_is_exact(target, precision, tolerance):
    # at the 1D default (h = 2 dx) the cubic spline sums to exactly one on a lattice
    particles, domain = lattice_box(1, 64)
    data = make_sim(particles, domain, target, precision).particles()
    assert np.max(np.abs(data["rho"] - 1.0)) < tolerance


@pytest.mark.parametrize("dim,n_neighbours,bound", [(2, 18.0, 1e-3), (3, 60.0, 1e-3), (3, 32.0, 1e-3)])
def test_uniform_lattice_density_within_1e_3(target, dim, n_neighbours, bound):
    particles, domain = lattice_box(dim, 12)
    data = make_sim(particles, domain, target, n_neighbours=n_neighbours).particles()
    assert np.max(np.abs(data["rho"] - 1.0)) < bound


def test_uniform_lattice_density_at_3d_default_shows_the_known_bias(target):
    # The cubic spline on a simple cubic lattice with 48 neighbours overestimates the density by 0.40%
    # (the lattice sum, computed independently: +4.02e-3); the code must reproduce exactly that.
    particles, domain = lattice_box(3, 12)
    data = make_sim(particles, domain, target).particles()
    assert np.ptp(data["rho"]) < 1e-12
    assert abs(data["rho"].mean() - 1.0 - 4.02e-3) < 1e-4


def test_accepted_newton_steps_keep_constraint_and_density(target):
    """The default h_accept = 1e-3 skips the verification loop after a small Newton step and moves the density
    along its slope: the constraint still holds to its tolerance and the density stays the SPH sum to that tolerance."""
    particles, domain = clumpy_particles(3, 1200, True, seed=2)
    sim = make_sim(particles, domain, target)
    for _ in range(5):  # steps start from predicted h, where small Newton steps are the rule
        sim.step(sim.last.dt_next)
    assert sim.h_loops / (sim.n * 6) < 1.9
    data = by_id(sim.particles())
    m_sph = DEFAULT_NEIGHBOURS[3] * particles.mass.mean()
    constraint = UNIT_BALL_VOLUME[3] * data["h"] ** 3 * data["rho"]
    assert np.max(np.abs(constraint / m_sph - 1)) < sim.parameters.h_tolerance * 1.0001
    reference = density(data["pos"], data["mass"], data["h"], domain)
    # measured 4.7e-6 at most on this clumpy set: the size of the constraint tolerance itself
    assert np.max(np.abs(data["rho"] / reference - 1)) < sim.parameters.h_tolerance


@pytest.mark.parametrize("dim,n", [(1, 300), (2, 600), (3, 800)])
def test_grad_h_factor_matches_finite_difference(target, dim, n):
    """f = 1 / (1 + h / (d rho) d rho / d h) in d dimensions (the 1/d comes from the constraint h^d rho = const)."""
    particles, domain = clumpy_particles(dim, n, True, seed=4)
    data = by_id(make_sim(particles, domain, target, h_accept=0.0).particles())
    eps = 1e-6
    drho_dh = (density(data["pos"], data["mass"], data["h"] * (1 + eps), domain)
               - density(data["pos"], data["mass"], data["h"] * (1 - eps), domain)) / (2 * eps * data["h"])
    f = 1.0 / (1.0 + data["h"] / (dim * data["rho"]) * drho_dh)
    assert np.abs(f - 1).max() > 0.05  # the factor matters on this set
    np.testing.assert_allclose(data["grad_h"], f, rtol=1e-5)
