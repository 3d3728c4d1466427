"""Defaults that are physics, pinned with the measurement that chose them, and checked to be the ones the engine
actually uses."""

import math

import numpy as np
import pytest

from gpusph import Parameters
from gpusph.physics import kernels

from helpers import by_id, lattice_box, make_sim
import independent


def test_cubic_spline_neighbour_numbers():
    """N_ngb of the cubic spline (weighted: N_ngb = V_d h^d rho / m):

    - 1D: 4, i.e. h = 2 dx, where the cubic spline sums to exactly 1 on a uniform lattice (with 5, h = 2.5 dx, a
      lattice is 2.6e-3 off and the Sod L1(rho) nearly doubles: 2.9e-3 against 1.6e-3 at n = 1280, README);
    - 2D: 15 (the README's default; Gresho and Noh 2D are measured with it);
    - 3D: 48, GADGET's DesNumNgb and SWIFT's value (the 3D Sod and Sedov tables of the README are at 48).
    """
    assert kernels.DEFAULT_NEIGHBOURS == {1: 4.0, 2: 15.0, 3: 48.0}
    for dim, n_ngb in ((1, 4.0), (2, 15.0), (3, 48.0)):
        assert kernels.default_neighbours("cubic", dim) == n_ngb


def test_other_kernels_follow_swifts_eta():
    """The other kernels take SWIFT's resolution eta = 1.2348: N_ngb = V_3 (eta gamma_K)^3 with gamma_K = H / h_smooth
    from the kernel's second moment (Dehnen & Aly 2012): 3D values 64.9, 83.5, 57.3, 84.9, 115.9 (README)."""
    expected = {"quartic": 64.9, "quintic": 83.5, "wendland_c2": 57.3, "wendland_c4": 84.9, "wendland_c6": 115.9}
    for name, n_ngb in expected.items():
        assert kernels.default_neighbours(name, 3) == pytest.approx(n_ngb, abs=0.051)
    # eta itself: with the cubic spline's gamma_K = 1.825742 (Dehnen & Aly 2012, Table 1) it gives
    # 4 pi/3 (eta gamma_K)^3 = 48.0, GADGET's number: the two conventions agree for the cubic spline
    assert kernels.RESOLUTION_ETA == 1.2348
    assert kernels.kernel_gamma("cubic", 3) == pytest.approx(1.825742, rel=1e-6)
    assert 4 * math.pi / 3 * (1.2348 * 1.825742) ** 3 == pytest.approx(48.0, abs=0.05)


def test_courant_factor():
    """C = 0.15 in dt = 2 C h / v_sig (GADGET-2 convention with h the support radius, i.e. C h / c at rest): the
    README's Sod, Noh and Sedov tables and every energy error in the tests are measured at it (the Sedov scene
    halves it, 0.075, for its energy error, which scales as C^2)."""
    assert Parameters().courant == 0.15
    assert Parameters().alpha == 1.0 and Parameters().gamma == pytest.approx(5.0 / 3.0, rel=1e-15)


@pytest.mark.parametrize("dim,cells", [(1, 48), (2, 20), (3, 10)])
def test_engine_uses_the_default_neighbour_number(target, dim, cells):
    """On a uniform lattice the engine's h meets V_d h^d rho = N_ngb m with N_ngb = 4, 15, 48: in 2D
    h = sqrt(15 m / (pi rho)), with rho the engine's own density, which is the SPH sum at that h (independent
    O(N^2) evaluation). A neighbour number 10% off moves h by 10% / d."""
    particles, domain = lattice_box(dim, cells, rho=2.0)
    sim = make_sim(particles, domain, target)
    data = by_id(sim.particles())
    m = particles.mass[0]
    n_ngb = {1: 4.0, 2: 15.0, 3: 48.0}[dim]
    expected_h = (n_ngb * m / (independent.UNIT_BALL[dim] * data["rho"])) ** (1.0 / dim)
    np.testing.assert_allclose(data["h"], expected_h, rtol=1e-5)  # the constraint's tolerance, 1e-5
    ref = independent.evaluate(particles.pos, particles.vel, particles.mass, particles.entropy, dim, 5.0 / 3.0,
                               box=(1.0, 1.0, 1.0), periodic=domain.periodic)
    np.testing.assert_allclose(data["h"], ref.h, rtol=1e-5)
    np.testing.assert_allclose(data["rho"], ref.rho, rtol=1e-5)
    if dim == 1:  # h = 2 dx and the density exact
        np.testing.assert_allclose(data["h"], 2.0 / cells, rtol=1e-5)
        np.testing.assert_allclose(data["rho"], 2.0, rtol=1e-12)
    if dim == 2:
        np.testing.assert_allclose(data["h"], np.sqrt(15 * m / (math.pi * data["rho"])), rtol=1e-5)
