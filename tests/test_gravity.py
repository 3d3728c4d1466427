"""Self-gravity: direct summation against an O(N^2) NumPy sum, the tree against direct summation, momentum and
energy conservation, the potential energy of a uniform sphere, the settings' checks, snapshot datasets."""

import numpy as np
import pytest

from gpusph import Domain, Parameters, Particles, Simulation
from gpusph.errors import UserError
from gpusph.host import host_binding
from gpusph.physics.gravity import SOFTENING_SUPPORT
from gpusph.scenes.lattice import cubic_lattice

from helpers import by_id, make_sim

OPEN = Domain(3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (False, False, False))
COLD = 1e-12  # an entropy so small that the pressure forces are nothing beside gravity


def plummer_cloud(n, seed=1, scale=0.3, entropy=COLD):
    """n equal masses (total 1) drawn from a Plummer sphere of scale radius ``scale``, at rest."""
    rng = np.random.default_rng(seed)
    radius = scale / np.sqrt(rng.uniform(0.0, 0.99, n) ** (-2.0 / 3.0) - 1.0)
    direction = rng.normal(size=(n, 3))
    pos = direction / np.linalg.norm(direction, axis=1)[:, None] * radius[:, None]
    return Particles(pos=pos, vel=np.zeros((n, 3)), mass=np.full(n, 1.0 / n), entropy=np.full(n, entropy),
                     h=np.full(n, 0.1))


def numpy_gravity(pos, mass, softening, config):
    """Accelerations and potentials by the O(N^2) sum, with the shared source's softened pair law on NumPy."""
    host = host_binding(config)
    h_s = SOFTENING_SUPPORT * softening
    d = pos[:, None, :] - pos[None, :, :]
    r = np.sqrt(np.sum(d * d, axis=-1))
    off = ~np.eye(len(pos), dtype=bool)
    factor = np.where(off, np.vectorize(host.softened_force_factor)(np.where(off, r, 1.0), h_s), 0.0)
    potential = np.where(off, np.vectorize(host.softened_potential)(np.where(off, r, 1.0), h_s), 0.0)
    accel = -np.sum(d * (factor * mass[None, :])[..., None], axis=1)
    return accel, np.sum(potential * mass[None, :], axis=1)


def gravity_of(particles, target, precision="f64", **parameters):
    """(sim, particle data by id, the gravitational acceleration alone): the force pass's acceleration of a
    cold cloud is subtracted (a run without gravity)."""
    sim = make_sim(particles, OPEN, target, precision, **parameters)
    data = by_id(sim.particles())
    hydro = by_id(make_sim(particles, OPEN, target, precision).particles())["accel"]
    return sim, data, data["accel"] - hydro


def relative_errors(a, reference):
    return np.linalg.norm(a - reference, axis=1) / np.linalg.norm(reference, axis=1)


@pytest.mark.parametrize("precision, bound", [("f64", 1e-12), ("f32", 2e-5)])
def test_direct_summation_equals_numpy_sum(target, precision, bound):
    particles = plummer_cloud(300)
    sim, data, g = gravity_of(particles, target, precision, gravity="direct", softening=0.02)
    reference, potential = numpy_gravity(particles.pos, particles.mass, 0.02, sim.config)
    assert np.max(relative_errors(g, reference)) < bound
    assert np.max(np.abs(data["potential"] - potential) / np.abs(potential)) < bound
    # E_pot = 1/2 sum m phi
    assert sim.last.e_pot == pytest.approx(0.5 * np.sum(particles.mass * potential), rel=bound)


def test_softening_is_the_spline_potential():
    """The pair law: Newtonian from the support on, -2.8 / h_s at r = 0 (GADGET-2), the force its derivative."""
    from gpusph.configuration import KernelConfig

    host = host_binding(KernelConfig(dim=3, periodic=(False,) * 3, gravity="direct"))
    h_s = 0.7
    for r in (0.7, 0.9, 3.0):
        assert host.softened_potential(r, h_s) == pytest.approx(-1.0 / r, rel=1e-14)
        assert host.softened_force_factor(r, h_s) == pytest.approx(r ** -3, rel=1e-14)
    assert host.softened_potential(0.0, h_s) == pytest.approx(-2.8 / h_s, rel=1e-14)
    r = np.linspace(0.01, 0.99, 50) * h_s
    step = 1e-6
    slope = (np.vectorize(host.softened_potential)(r + step, h_s)
             - np.vectorize(host.softened_potential)(r - step, h_s)) / (2 * step)
    assert np.allclose(slope, r * np.vectorize(host.softened_force_factor)(r, h_s), rtol=1e-7)


def test_tree_against_direct_summation(target):
    """At the default opening angle the median relative force error is below 1e-3 and the 99th percentile
    below 1e-2; a smaller angle is more accurate, a larger one less."""
    particles = plummer_cloud(3000)
    _, _, direct = gravity_of(particles, target, gravity="direct", softening=0.01)
    errors = {}
    for theta in (0.3, 0.5, 0.8):
        _, _, tree = gravity_of(particles, target, gravity="tree", softening=0.01, tree_opening=theta)
        errors[theta] = relative_errors(tree, direct)
    default = errors[Parameters().tree_opening]
    assert np.median(default) < 1e-3 and np.percentile(default, 99) < 1e-2
    medians = [np.median(errors[t]) for t in (0.3, 0.5, 0.8)]
    assert medians[0] < medians[1] < medians[2]
    assert medians[2] > 1e-4  # the tree is an approximation: were it direct summation, this would fail


def test_tree_leaf_size_changes_nothing_but_round_off(cpu_backend):
    """Leaves of one particle or of many: the same far-field approximation up to which nodes are opened."""
    particles = plummer_cloud(2000, seed=3)
    _, _, direct = gravity_of(particles, (cpu_backend, "cpu"), gravity="direct", softening=0.01)
    for leaf in (1, 32):
        _, _, tree = gravity_of(particles, (cpu_backend, "cpu"), gravity="tree", softening=0.01, tree_leaf=leaf)
        assert np.percentile(relative_errors(tree, direct), 99) < 1e-2


def test_direct_summation_conserves_momentum(target):
    """Every pair's force is the same expression from both sides: sum m a vanishes to round-off."""
    particles = plummer_cloud(500, seed=2)
    _, data, g = gravity_of(particles, target, gravity="direct", softening=0.01)
    total = np.sum(data["mass"][:, None] * g, axis=0)
    scale = np.sum(data["mass"] * np.linalg.norm(g, axis=1))
    assert np.max(np.abs(total)) < 1e-13 * scale


def uniform_sphere(cells, radius=1.0):
    pos = cubic_lattice((-radius,) * 3, (radius,) * 3, 2.0 * radius / cells, 3)
    pos = pos[np.linalg.norm(pos, axis=1) < radius]
    n = len(pos)
    return pos, np.full(n, 1.0 / n)


@pytest.mark.parametrize("gravity", ["direct", "tree"])
def test_potential_energy_of_a_uniform_sphere(cpu_backend, gravity):
    """E_pot -> -3/5 G M^2 / R for lattice spheres: the discrete sum falls short of the continuum by a
    share of order the particle spacing squared (the missing self-energy of each particle's own cell)."""
    shortfall = []
    for cells in (12, 24):
        pos, mass = uniform_sphere(cells)
        particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=np.full(len(mass), COLD),
                              h=np.full(len(mass), 0.2))
        sim = make_sim(particles, OPEN, (cpu_backend, "cpu"), gravity=gravity, softening=0.002,
                       gravitational_constant=2.0)
        # the lattice's sphere is not quite of radius 1: its radius from its second moment, r^2 = 3/5 R^2
        radius = np.sqrt(5.0 / 3.0 * np.mean(np.sum(pos * pos, axis=1)))
        shortfall.append(1.0 - sim.last.e_pot / (-0.6 * 2.0 / radius))
    assert 0 < shortfall[1] < 5e-3
    assert 3.0 < shortfall[0] / shortfall[1] < 5.0


def test_energy_conserved_to_second_order_with_gravity(cpu_backend):
    """A warm gas sphere falling in on itself (smooth, no shock yet): the total energy error, potential
    energy included, falls by about four when the step is halved."""
    pos, mass = uniform_sphere(10, radius=0.5)
    n = len(mass)
    gamma = 5.0 / 3.0
    rho = 1.0 / (4.0 / 3.0 * np.pi * 0.125)
    entropy = np.full(n, (gamma - 1.0) * 0.2 / rho ** (gamma - 1.0))
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=np.full(n, 0.2))
    errors = []
    for dt in (0.004, 0.002):
        sim = make_sim(particles, OPEN, (cpu_backend, "cpu"), gravity="direct", softening=0.02)
        e0 = sim.last.e_tot
        for _ in range(int(round(0.12 / dt))):
            sim.step(dt)
        assert sim.last.e_pot < 0 and sim.last.e_kin > 1e-3 * abs(sim.last.e_pot)  # it moved
        errors.append(abs(sim.last.e_tot - e0) / abs(e0))
    assert errors[1] > 0
    assert 3.0 < errors[0] / errors[1] < 5.5


def test_tree_runs_with_individual_time_steps(cpu_backend):
    """Gravity in the bins: a run reproduces itself bit for bit, and conserves energy as the global step does."""
    pos, mass = uniform_sphere(10, radius=0.5)
    n = len(mass)
    entropy = np.full(n, 0.05)
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=np.full(n, 0.2))
    runs = []
    for _ in range(2):
        sim = make_sim(particles, OPEN, (cpu_backend, "cpu"), gravity="tree", softening=0.02,
                       time_steps="individual")
        e0 = sim.last.e_tot
        sim.run(0.1)
        runs.append(by_id(sim.particles()))
        assert abs(sim.last.e_tot - e0) < 2e-3 * abs(e0)
    for key in ("pos", "vel", "potential"):
        assert np.array_equal(runs[0][key], runs[1][key])


def test_gravity_settings_are_checked():
    particles = plummer_cloud(50)
    with pytest.raises(UserError, match="softening"):
        Simulation(particles, OPEN, Parameters(gravity="tree"), backend="taichi")
    with pytest.raises(UserError, match="unknown gravity"):
        Parameters(gravity="fmm").check()
    periodic = Domain(3, (-2.0, -2.0, -2.0), (4.0, 4.0, 4.0), (True, True, True))
    with pytest.raises(UserError, match="open box"):
        Simulation(particles, periodic, Parameters(gravity="direct", softening=0.1), backend="taichi")


def test_kept_tree_refresh_matches_a_fresh_build(cpu_backend):
    """With individual time steps a sub-step that keeps the grid refreshes the tree's moments instead of
    rebuilding it; the accelerations then agree with those of a fresh build to the tree's own accuracy."""
    pos, mass = uniform_sphere(10, radius=0.5)
    n = len(mass)
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=np.full(n, 0.05), h=np.full(n, 0.2))
    sim = make_sim(particles, OPEN, (cpu_backend, "cpu"), gravity="tree", softening=0.02, time_steps="individual")
    refreshed = []
    refresh = sim.tree.refresh
    sim.tree.refresh = lambda: (refreshed.append(sim.time), refresh())[1]
    sim.run(0.05)
    assert refreshed  # the path ran

    def gravity(rebuild):
        be, a = sim.backend, sim.arrays
        be.copy_into(a["accel"], np.zeros((sim.n, 3)))
        if rebuild:
            sim.tree.build(sim.bbox)
        else:
            refresh()
        sim.launches("gravity_pass", sim.n)
        return be.to_numpy(a["accel"])

    kept, fresh = gravity(False), gravity(True)
    difference = np.linalg.norm(kept - fresh, axis=1) / np.linalg.norm(fresh, axis=1)
    assert np.max(difference) > 0  # the particles drifted since the build: two different trees
    assert np.median(difference) < 1e-3 and np.max(difference) < 1e-2
