"""The seed's mixing Gedankenexperiment with the code's own density estimate.

Seed (exact densities): E_therm = 1 before mixing, (5/8)(9/2)^(2/3) = 1.7036 after mixing at fixed entropies,
Delta S = 2.5824 to mix at fixed energy (the slide rounds it to 2.55). Measured (f64, both backends identical):

    3D n = 16:    E_before 1.1449  E_after 1.7057  Delta S 3.186   (the mixed lattice 12 x 12 x 16: rho 4.5087)
    1D n = 1024:  E_before 1.00655 E_after 1.70355 Delta S 2.6117
    1D n = 4096:  E_before 1.00164 E_after 1.70355 Delta S 2.5897
    (3D n = 32: 1.0738, 2.897; n = 64: 1.0382, 2.746)

E_before exceeds 1 by the contact layer (SPH smooths the density across the interface), which shrinks as 1/n
(1D: the excess falls by 4.00 from n = 1024 to 4096); Delta S follows. Bounds: two-sided, 1 < E_before (the
contact layer only adds) and |value - seed value| <= 1.1 x the measured excess (3D n = 16: E_before +0.14494,
E_after +1.287e-3, rho +1.931e-3, Delta S +0.60328; 1D: E_before +6.551e-3, +1.638e-3, Delta S +0.029386,
+0.007365 over the seed's 2.582363).
"""

import numpy as np
import pytest

from gpusph.run import build_scene, run_scene
from gpusph.simulation import Simulation

SEED_E_AFTER = 0.625 * 4.5 ** (2.0 / 3.0)


def mixing(target, dim, n):
    backend, device = target
    return run_scene("mixing", dim=dim, n=n, backend=backend, device=device, progress=False)["metrics"]


def test_seed_values(target):
    ref = mixing(target, 1, 64)
    assert ref["E_therm_mixed_lecture"] == pytest.approx(SEED_E_AFTER, rel=1e-12)
    assert ref["E_therm_separated_lecture"] == pytest.approx(1.0, rel=1e-12)
    assert ref["A_bar_lecture"] == pytest.approx(2 ** (8 / 3) / 3 ** (13 / 3), rel=1e-12)
    assert ref["entropy_change_lecture"] == pytest.approx(2.5824, abs=1e-4)


def test_mixing_3d(target):
    m = mixing(target, 3, 16)
    assert 1.0 < m["E_therm_separated"] <= 1.0 + 1.1 * 0.14494  # the seed's 1
    assert abs(m["E_therm_mixed"] / SEED_E_AFTER - 1) <= 1.1 * 1.287e-3
    assert m["rho_mixed_spread"] < 1e-10 * m["rho_mixed_mean"]  # on the lattice all estimate the same density
    assert abs(m["rho_mixed_mean"] / 4.5 - 1) <= 1.1 * 1.931e-3  # exact 4.5
    assert 2.582363 < m["entropy_change"] <= 2.582363 + 1.1 * 0.60328


def test_mixing_1d_converges_to_the_seed(target):
    coarse = mixing(target, 1, 1024)
    fine = mixing(target, 1, 4096)
    assert 1.0 < coarse["E_therm_separated"] <= 1.0 + 1.1 * 6.551e-3  # the seed's 1
    assert 1.0 < fine["E_therm_separated"] <= 1.0 + 1.1 * 1.638e-3
    # the contact layer is a fixed number of particles: its excess falls as 1/n (4x finer: 4x smaller)
    assert 3.6 < (coarse["E_therm_separated"] - 1) / (fine["E_therm_separated"] - 1) < 4.4
    for m in (coarse, fine):
        assert m["E_therm_mixed"] == pytest.approx(SEED_E_AFTER, rel=1e-12)
    assert 2.582363 < coarse["entropy_change"] <= 2.582363 + 1.1 * 0.029386
    assert 2.582363 < fine["entropy_change"] <= 2.582363 + 1.1 * 0.007365


def test_mixed_densities_come_from_the_engine(target):
    """The mixed state's densities (made with the default backend in build) are those of the target backend."""
    backend, device = target
    setup, _, _, _ = build_scene("mixing", 3, 16)
    sim = Simulation(setup.info["mixed_particles"], setup.domain, setup.parameters, backend=backend, device=device)
    data = sim.particles()
    rho = np.empty_like(data["rho"])
    rho[data["ids"]] = data["rho"]
    assert np.max(np.abs(rho / setup.info["rho_mixed"] - 1.0)) < 1e-10
