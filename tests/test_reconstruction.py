"""The viscosity's slope-limited reconstruction (physics.reconstruction): the velocity gradient it uses is exact
for linear fields, a linear flow is not dissipated, no pair is dissipated more than by the seed's viscosity,
and the conservation laws still hold to round-off."""

import numpy as np
import pytest

from gpusph.errors import UserError
from gpusph.simulation import Parameters

from helpers import by_id, lattice_box, make_sim
from test_conservation import shaken_box

CELLS = {1: 64, 2: 24, 3: 12}
GRADIENT = np.array([[0.3, -0.2, 0.1], [0.5, 0.1, -0.4], [0.2, 0.3, -0.6]])


def linear_flow(dim, gradient, shake, seed=5):
    """A periodic box whose particles (displaced by ``shake`` lattice spacings) move as v = G (x - 1/2); the
    field is linear away from the box's seam, so only particles within 0.3 < x < 0.7 are looked at."""
    cells = CELLS[dim]
    particles, domain = lattice_box(dim, cells)
    rng = np.random.default_rng(seed)
    particles.pos[:, :dim] = np.mod(particles.pos[:, :dim] + rng.uniform(-shake, shake, (len(particles), dim)) / cells,
                                    1.0)
    g = np.zeros((3, 3))
    g[:dim, :dim] = gradient[:dim, :dim]
    particles.vel[:] = (particles.pos - 0.5) @ g.T
    particles.vel[:, dim:] = 0.0
    return particles, domain, g


def interior(pos, dim):
    return np.all((pos[:, :dim] > 0.3) & (pos[:, :dim] < 0.7), axis=1)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_velocity_gradient_is_exact_for_a_linear_field(target, dim):
    particles, domain, g = linear_flow(dim, GRADIENT, shake=0.3)
    sim = make_sim(particles, domain, target, viscosity_reconstruction=True)
    be, a = sim.backend, sim.arrays
    rows = np.stack([be.to_numpy(a[name]) for name in ("grad_vx", "grad_vy", "grad_vz")], axis=1)
    inside = interior(be.to_numpy(a["pos"]), dim)
    assert inside.sum() > 10
    # the plain SPH gradient is off by ~10% on this disordered arrangement; the corrected one is exact
    np.testing.assert_allclose(rows[inside], np.broadcast_to(g, rows[inside].shape), rtol=0, atol=1e-12)


def test_a_linear_compression_is_not_dissipated(target):
    """Uniform compression v = -x/2: every pair approaches, so the seed's viscosity heats every particle;
    the reconstructed jump is zero (a lattice: no pair is closer than the mean spacing)."""
    particles, domain, _ = linear_flow(3, -0.5 * np.eye(3), shake=0.0)
    heating = {}
    for reconstruction in (False, True):
        sim = make_sim(particles, domain, target, viscosity_reconstruction=reconstruction)
        data = by_id(sim.particles())
        heating[reconstruction] = data["thermal_rate"][interior(data["pos"], 3)]
    assert heating[False].min() > 0
    assert np.abs(heating[True]).max() < 1e-10 * heating[False].max()


@pytest.mark.parametrize("dim,cells", [(1, 100), (2, 24), (3, 10)])
def test_never_more_dissipation_than_the_raw_jump_and_momentum_conserved(target, dim, cells):
    particles, domain = shaken_box(dim, cells)
    raw = by_id(make_sim(particles, domain, target).particles())
    sim = make_sim(particles, domain, target, viscosity_reconstruction=True)
    data = by_id(sim.particles())
    # entropy formulation: dA/dt is the viscous heating alone, a sum of non-negative pair terms, each at most
    # the seed's term for the same pair
    scale = raw["thermal_rate"].max()
    assert data["thermal_rate"].min() >= -1e-13 * scale
    assert np.all(data["thermal_rate"] <= raw["thermal_rate"] + 1e-13 * scale)
    assert data["thermal_rate"].sum() < 0.999 * raw["thermal_rate"].sum()  # and it does remove some
    mass = particles.mass[:, None]
    p0 = np.sum(mass * particles.vel, axis=0)
    scale_p = np.sum(mass * np.abs(particles.vel))
    for _ in range(10):
        diag = sim.step(0.5 * sim.last.dt_next)
        assert np.max(np.abs(np.array(diag.momentum) - p0)) < 1e-14 * scale_p * 10


def test_float32_agrees_with_float64(target):
    """Single precision compiles (every literal and constant bound to the real type) and gives the same
    accelerations and heating as double precision, to float32 round-off amplified by the shaken box's h
    iteration."""
    particles, domain = shaken_box(3, 8, seed=3)
    results = {precision: by_id(make_sim(particles, domain, target, precision, viscosity_reconstruction=True)
                                .particles()) for precision in ("f32", "f64")}
    for key in ("accel", "thermal_rate"):
        scale = np.abs(results["f64"][key]).max()
        np.testing.assert_allclose(results["f32"][key], results["f64"][key], rtol=0, atol=1e-4 * scale)


def test_backends_agree():
    particles, domain = shaken_box(2, 16, seed=11)
    results = [by_id(make_sim(particles, domain, (backend, "cpu"), viscosity_reconstruction=True).particles())
               for backend in ("warp", "taichi")]
    for key in ("accel", "thermal_rate"):
        scale = np.abs(results[0][key]).max()
        np.testing.assert_allclose(results[0][key], results[1][key], rtol=0, atol=1e-12 * scale)


def test_residual_out_of_range_is_a_user_error():
    with pytest.raises(UserError, match="reconstruction_residual"):
        Parameters(reconstruction_residual=1.5).check()
