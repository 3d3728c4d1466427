"""The hash-grid neighbour search finds exactly the brute-force neighbour sets."""

import numpy as np
import pytest

from gpusph import Domain, Particles
from gpusph.grid import plan_grid

from helpers import make_sim
from reference import neighbour_counts


def random_set(dim, n, periodic, seed, box=(2.0, 2.0, 2.0), h_top=0.3):
    """Random points with smoothing lengths spread over a factor ~10 (log-uniform), some near the walls."""
    rng = np.random.default_rng(seed)
    pos = np.zeros((n, 3))
    pos[:, :dim] = (rng.random((n, dim)) - 0.5) * np.array(box[:dim])  # negative coordinates too
    h = np.exp(rng.uniform(np.log(h_top / 10), np.log(h_top), n)) * (0.5 if dim == 3 else 0.3)
    domain = Domain(dim, tuple(-0.5 * b for b in box), tuple(box[a] if a < dim else 0.0 for a in range(3)),
                    tuple(periodic and a < dim for a in range(3)))
    return Particles(pos=pos, vel=np.zeros_like(pos), mass=np.ones(n) / n, entropy=np.ones(n), h=h), domain


@pytest.mark.parametrize("levels", [1, 4], ids=["one-grid", "4-levels"])
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("periodic", [True, False], ids=["periodic", "open"])
def test_neighbour_sets_equal_brute_force(target, dim, periodic, levels):
    """With one grid sized by the largest h, and with one grid per octave of h (the h range here is 10)."""
    particles, domain = random_set(dim, 700, periodic, seed=dim + 10 * periodic)
    sim = make_sim(particles, domain, target, grid_levels=levels)
    # reset the smoothing lengths to the given ones (the constructor solved for its own)
    sim.backend.copy_into(sim.arrays["h"], _in_engine_order(sim, particles.h))
    counts = sim.neighbour_counts()
    own, force = neighbour_counts(particles.pos, particles.h, domain)
    np.testing.assert_array_equal(counts["density"], own)
    np.testing.assert_array_equal(counts["force"], force)
    # the walk visits only the x-rows its search sphere cuts, shortened to the chord: every candidate lies
    # within the search radius max(h_i, max h) plus a cell diagonal of particle i (an upper bound that a walk
    # over too many rows or whole rows breaks; the lower bound, every neighbour found, is asserted above)
    edge = 1.0 / np.array(sim.grid.plan[0].inv_cell[:dim])
    reach = np.maximum(particles.h, particles.h.max()) + np.sqrt(np.sum(edge ** 2))
    d = particles.pos[:, None, :dim] - particles.pos[None, :, :dim]
    if periodic:
        size = np.array(domain.size[:dim])
        d -= size * np.round(d / size)
    within = (np.sqrt((d ** 2).sum(-1)) < reach[:, None]).sum(axis=1)
    assert np.all(counts["candidates"] <= within)
    assert len(sim.grid.plan) == (4 if levels == 4 and dim > 1 else 1)  # the hierarchy is for 2D and 3D


@pytest.mark.parametrize("dim", [2, 3])
def test_grid_levels_visit_fewer_candidates(cpu_backend, dim):
    """Where h spans a factor 10, the symmetric walk (r < max(h_i, h_j)) skips the cells whose largest h cannot
    reach the particle, so even the single grid sized by the largest h uses a good part of what it visits
    (without the cell test: 19% in 2D, 6.3% in 3D), and a grid per octave of h no less (36%, 12% without); the
    neighbours found are the same, see above."""
    particles, domain = random_set(dim, 2000, True, seed=3)
    used = {}
    for levels in (1, 4):
        sim = make_sim(particles, domain, (cpu_backend, "cpu"), grid_levels=levels)
        sim.backend.copy_into(sim.arrays["h"], _in_engine_order(sim, particles.h))
        counts = sim.neighbour_counts()
        used[levels] = counts["force"].sum() / counts["candidates"].sum()
    assert used[1] > {2: 0.28, 3: 0.11}[dim], used  # measured 0.34, 0.14
    assert used[4] > {2: 0.40, 3: 0.13}[dim], used  # measured 0.45, 0.15


@pytest.mark.parametrize("steps", ["global", "individual"])
def test_the_cell_test_changes_no_bit(cpu_backend, monkeypatch, steps):
    """The symmetric walks' cell test (I_CELL_TEST) drops only cells that no pair reaches: forced on and forced
    off, the Evrard sphere (rho ~ 1/r, h over a factor 3.7, self-gravity) gives the same particles to the bit.
    The automatic choice takes it where the largest h is CELL_TEST_H_RANGE times the smallest (the sphere) and
    leaves it off on a uniform box at rest, where it would only cost its reads."""
    from gpusph import simulation
    from gpusph.bench.throughput import uniform_box
    from gpusph.run import build_scene

    states, choices = [], []
    for h_range in (0.0, float("inf"), simulation.CELL_TEST_H_RANGE):
        monkeypatch.setattr(simulation, "CELL_TEST_H_RANGE", h_range)
        setup = build_scene("evrard", 3, 12, [f"time_steps={steps}"])[0]
        sim = simulation.Simulation(setup.particles, setup.domain, setup.parameters, backend=cpu_backend,
                                    precision="f64")
        sim.run(0.1)
        states.append(sim.particles())
        choices.append(int(sim.rows.int[simulation.table.PARAMETER_INDEX["I_CELL_TEST"]]))
    assert choices == [1, 0, 1] and sim.step_count >= 4
    for state in states[1:]:
        for name in ("pos", "vel", "rho", "h", "entropy", "potential"):
            np.testing.assert_array_equal(state[name], states[0][name], err_msg=name)
    particles, domain = uniform_box(4000)
    box = simulation.Simulation(particles, domain, simulation.Parameters(), backend=cpu_backend)
    box.step(box.last.dt_next)
    assert box.rows.int[simulation.table.PARAMETER_INDEX["I_CELL_TEST"]] == 0


@pytest.mark.parametrize("cells_per_h", [1, 2, 3])
def test_short_periodic_axes_and_cell_sizes(target, cells_per_h):
    """A box only ~2 h wide in y and z: rows wrap around and whole axes are visited once."""
    particles, domain = random_set(3, 900, True, seed=7, box=(2.0, 0.5, 0.4), h_top=0.39)
    sim = make_sim(particles, domain, target, cells_per_h=cells_per_h, n_neighbours=20.0)
    sim.backend.copy_into(sim.arrays["h"], _in_engine_order(sim, particles.h))
    counts = sim.neighbour_counts()
    own, force = neighbour_counts(particles.pos, particles.h, domain)
    np.testing.assert_array_equal(counts["density"], own)
    np.testing.assert_array_equal(counts["force"], force)


def _in_engine_order(sim, values):
    ids = sim.backend.to_numpy(sim.arrays["ids"])
    return values[ids]


def test_grid_plan_on_short_periodic_axes():
    domain = Domain(3, (0, 0, 0), (1.0, 0.1, 0.25), (True, True, True))
    plan = plan_grid(domain, 0.05, (0, 0, 0), (1, 0.1, 0.25), max_cells=10**6)
    assert plan.ncell == (20, 2, 5)
    assert domain.reach == pytest.approx(0.05)


def test_open_grid_respects_cell_budget():
    domain = Domain(2, (0, 0, 0), (0, 0, 0), (False, False, False))
    plan = plan_grid(domain, 1e-4, (0, 0, 0), (10.0, 10.0, 0), max_cells=10000)
    assert plan.ncells <= 10000 and 1.0 / plan.inv_cell[0] >= 1e-4
