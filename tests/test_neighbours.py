"""The hash-grid neighbour search finds exactly the brute-force neighbour sets."""

import numpy as np
import pytest

from gpusph import Domain, Particles
from gpusph.grid import plan_grid

from helpers import make_sim
from reference import neighbour_counts


def random_set(dim, n, periodic, seed):
    """Random points with smoothing lengths spread over a factor ~10 (log-uniform), some near the walls."""
    rng = np.random.default_rng(seed)
    pos = np.zeros((n, 3))
    pos[:, :dim] = rng.random((n, dim)) * 2.0 - 1.0  # negative coordinates too
    h = np.exp(rng.uniform(np.log(0.03), np.log(0.3), n)) * (0.5 if dim == 3 else 0.3)
    domain = Domain(dim, (-1.0, -1.0, -1.0), tuple(2.0 if a < dim else 0.0 for a in range(3)),
                    tuple(periodic and a < dim for a in range(3)))
    return Particles(pos=pos, vel=np.zeros_like(pos), mass=np.ones(n) / n, entropy=np.ones(n), h=h), domain


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("periodic", [True, False], ids=["periodic", "open"])
def test_neighbour_sets_equal_brute_force(target, dim, periodic):
    particles, domain = random_set(dim, 700, periodic, seed=dim + 10 * periodic)
    sim = make_sim(particles, domain, target)
    # reset the smoothing lengths to the given ones (the constructor solved for its own)
    sim.backend.copy_into(sim.arrays["h"], _in_engine_order(sim, particles.h))
    counts = sim.neighbour_counts()
    own, force = neighbour_counts(particles.pos, particles.h, domain)
    np.testing.assert_array_equal(counts["density"], own)
    np.testing.assert_array_equal(counts["force"], force)
    assert np.all(counts["candidates"] >= counts["density"])


def _in_engine_order(sim, values):
    ids = sim.backend.to_numpy(sim.arrays["ids"])
    return values[ids]


def test_short_periodic_axes_visit_each_cell_once():
    domain = Domain(3, (0, 0, 0), (1.0, 0.1, 0.25), (True, True, True))
    plan = plan_grid(domain, 0.05, (0, 0, 0), (1, 0.1, 0.25), max_cells=10**6)
    assert plan.ncell == (20, 2, 5)
    assert plan.stencil_lo == (-1, 0, -1) and plan.stencil_hi == (1, 1, 1)
    assert plan.reach == pytest.approx(0.05)


def test_open_grid_respects_cell_budget():
    domain = Domain(2, (0, 0, 0), (0, 0, 0), (False, False, False))
    plan = plan_grid(domain, 1e-4, (0, 0, 0), (10.0, 10.0, 0), max_cells=10000)
    assert plan.ncells <= 10000 and plan.reach >= 1e-4
