"""The device reduction tree (blocks, then combine levels, then the host) against NumPy on the same data."""

import numpy as np
import pytest

from gpusph.bench.throughput import uniform_box
from gpusph.host import host_physics

from helpers import make_sim


@pytest.mark.parametrize("n", [3000, 30000])  # one level of the tree; two levels
def test_diagnostics_equal_numpy_sums(target, n):
    particles, domain = uniform_box(n)
    sim = make_sim(particles, domain, target)
    assert len(sim.reduction.levels) == (1 if n < 16384 else 2)
    data = sim.particles()
    diag = sim.last
    e_kin = 0.5 * np.sum(data["mass"] * np.sum(data["vel"] ** 2, axis=1))
    e_int = np.sum(data["mass"] * host_physics(3).internal_energy_from_entropy(data["entropy"], data["rho"],
                                                                               sim.parameters.gamma))
    assert diag.e_kin == pytest.approx(e_kin, rel=1e-12)
    assert diag.e_int == pytest.approx(e_int, rel=1e-12)
    np.testing.assert_allclose(diag.momentum, np.sum(data["mass"][:, None] * data["vel"], axis=0),
                               rtol=1e-10, atol=1e-14)
    assert diag.mass == pytest.approx(data["mass"].sum(), rel=1e-12)
    assert diag.h_max == data["h"].max()
    assert np.all(sim.bbox[0] == data["pos"].min(axis=0)) and np.all(sim.bbox[1] == data["pos"].max(axis=0))
