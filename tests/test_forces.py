"""Pass 2 against an O(N^2) NumPy evaluation of the seed's equations of motion."""

import numpy as np
import pytest

from helpers import by_id, make_sim
from reference import forces
from test_conservation import shaken_box


@pytest.mark.parametrize("dim,cells", [(1, 60), (2, 20), (3, 9)])
@pytest.mark.parametrize("balsara", [False, True])
def test_force_pass_equals_brute_force(target, dim, cells, balsara):
    particles, domain = shaken_box(dim, cells, seed=dim)
    sim = make_sim(particles, domain, target, balsara=balsara, alpha=0.8)
    data = by_id(sim.particles())
    accel, heating = forces(data, domain, gamma=5.0 / 3.0, alpha=0.8, balsara=balsara)
    scale = np.abs(accel).max()
    np.testing.assert_allclose(data["accel"], accel, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(data["thermal_rate"], heating, rtol=1e-10, atol=1e-12 * np.abs(heating).max())
