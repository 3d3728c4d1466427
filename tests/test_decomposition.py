"""The domain decomposition of distributed runs (gpusph.parallel.decomposition), without MPI: every rank's
halo holds every neighbour of its particles, the cut keeps every particle exactly once, and balances the load."""

import numpy as np
import pytest

from gpusph.grid import Domain
from gpusph.parallel.decomposition import Decomposition, plan_coarse


def _pairs_within(pos, h, domain):
    """Every pair (i, j), i != j, with r_ij < max(h_i, h_j) (nearest image on periodic axes): brute force."""
    d = pos[:, None, :] - pos[None, :, :]
    for a in range(3):
        if domain.periodic[a]:
            L = domain.size[a]
            d[..., a] -= L * np.round(d[..., a] / L)
    r = np.sqrt((d ** 2).sum(-1))
    close = r < np.maximum(h[:, None], h[None, :])
    np.fill_diagonal(close, False)
    return np.argwhere(close)


def _clumpy(rng, n, dim, lower, size):
    """Particles in a few dense clumps and a thin background: an uneven load and a wide range of h."""
    pos = np.zeros((n, 3))
    centres = lower[:dim] + rng.random((4, dim)) * size[:dim]
    clump = rng.integers(0, 5, n)
    for k in range(4):
        m = clump == k
        pos[m, :dim] = centres[k] + 0.04 * size[:dim] * rng.standard_normal((m.sum(), dim))
    m = clump == 4
    pos[m, :dim] = lower[:dim] + rng.random((m.sum(), dim)) * size[:dim]
    return pos


@pytest.mark.parametrize("dim,periodic,ranks", [(3, True, 4), (3, False, 3), (2, True, 8), (2, False, 2),
                                                (1, True, 4), (3, True, 7)])
def test_halo_holds_every_neighbour(dim, periodic, ranks):
    rng = np.random.default_rng(dim * 10 + ranks)
    lower, size = np.array([-0.5, 0.0, 1.0]), np.array([1.0, 2.0, 0.5])
    domain = Domain(dim, tuple(lower[:dim]), tuple(size[:dim]), (periodic,) * dim)
    n = 1500
    pos = _clumpy(rng, n, dim, lower, size)
    if periodic:
        pos[:, :dim] = lower[:dim] + np.mod(pos[:, :dim] - lower[:dim], size[:dim])
    h = 0.02 + 0.08 * rng.random(n)
    dec = Decomposition(domain, ranks)
    dec.update(lambda g: np.bincount(g.cells(pos), minlength=g.count).astype(float), pos.min(0), pos.max(0),
               1.5 * h.max())
    owner = dec.owners(pos)
    assert np.array_equal(np.bincount(owner, minlength=ranks).sum(), n)  # each particle once
    needed = dec.halo(pos)
    assert np.all(needed[np.arange(n), owner])  # a rank needs its own particles
    pairs = _pairs_within(pos, h, domain)
    assert len(pairs) > n  # the check has pairs to check, across ranks too
    across = owner[pairs[:, 0]] != owner[pairs[:, 1]]
    assert across.sum() > 0
    # the owner of i holds j: every neighbour of its particles, the far-reaching j of r_ij < h_j included
    assert np.all(needed[pairs[:, 1], owner[pairs[:, 0]]])


def test_cut_balances_and_rebalances():
    rng = np.random.default_rng(5)
    domain = Domain(3, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (True, True, True))
    pos = rng.random((20000, 3)) ** 2  # denser towards the origin
    hist = lambda g: np.bincount(g.cells(pos), minlength=g.count).astype(float)  # noqa: E731
    dec = Decomposition(domain, 4, threshold=0.05)
    dec.update(hist, pos.min(0), pos.max(0), 0.05)
    counts = np.bincount(dec.owners(pos), minlength=4)
    assert counts.max() / counts.mean() - 1 < 0.05
    assert dec.rebalances == 1
    dec.update(hist, pos.min(0), pos.max(0), 0.05)  # nothing moved: the cut stays
    assert dec.rebalances == 1
    pos = rng.random((20000, 3))  # the load moves: the cut follows
    dec.update(hist, pos.min(0), pos.max(0), 0.05)
    assert dec.rebalances == 2
    counts = np.bincount(dec.owners(pos), minlength=4)
    assert counts.max() / counts.mean() - 1 < 0.05


def test_coarse_cells_at_least_the_width():
    domain = Domain(2, (0.0, 0.0), (1.0, 0.0), (True, False))
    grid = plan_coarse(domain, np.array([0.0, -0.3, 0.0]), np.array([1.0, 0.4, 0.0]), 0.07)
    assert grid.edge[0] >= 0.07 and grid.edge[1] >= 0.07
    assert grid.lower[1] + grid.edge[1] * grid.ncell[1] > 0.4
    assert grid.ncell[0] == 14
