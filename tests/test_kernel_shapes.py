"""Every kernel: normalised in 1D/2D/3D, compact support, derivative right, and usable by both backends."""

import math

import numpy as np
import pytest

from gpusph.host import host_physics
from gpusph.physics.kernels import KERNELS, default_neighbours, kernel_gamma, kernel_norms

from helpers import by_id, lattice_box, make_sim
from reference import pair_separations


def radial_measure(r, dim):
    return {1: 2.0 * np.ones_like(r), 2: 2.0 * np.pi * r, 3: 4.0 * np.pi * r ** 2}[dim]


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_normalised_by_quadrature(kernel, dim):
    phys = host_physics(dim, kernel)
    r = np.linspace(0.0, 0.7, 140001)
    w = np.vectorize(phys.kernel_value)(r, 0.7)
    assert abs(np.trapezoid(w * radial_measure(r, dim), r) - 1.0) < 1e-7
    assert phys.kernel_value(0.7, 0.7) == 0.0 and phys.kernel_value(0.69, 0.7) > 0.0


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_derivative_matches_finite_difference(kernel, dim):
    phys = host_physics(dim, kernel)
    value, grad = np.vectorize(phys.kernel_value), np.vectorize(phys.kernel_gradient_magnitude)
    r, eps = np.linspace(0.005, 0.995, 199), 1e-6
    numeric = (value(r + eps, 1.0) - value(r - eps, 1.0)) / (2 * eps)
    np.testing.assert_allclose(grad(r, 1.0), numeric, rtol=1e-6, atol=1e-6)
    assert np.all(grad(r, 1.0) <= 1e-12)  # monotonically decreasing


def test_known_normalisations_and_widths():
    # Dehnen & Aly (2012), Table 1, and SWIFT's kernel_gamma values
    assert kernel_norms("wendland_c2")[3] == pytest.approx(21 / (2 * math.pi), rel=1e-10)
    assert kernel_norms("wendland_c4")[3] == pytest.approx(495 / (32 * math.pi), rel=1e-10)
    assert kernel_norms("wendland_c6")[3] == pytest.approx(1365 / (64 * math.pi), rel=1e-10)
    assert kernel_norms("wendland_c2")[2] == pytest.approx(7 / math.pi, rel=1e-10)
    assert kernel_norms("quartic")[1] == pytest.approx(5 ** 5 / 768, rel=1e-10)
    assert kernel_norms("quintic")[1] == pytest.approx(3 ** 5 / 40, rel=1e-10)
    for name, gamma in (("cubic", 1.825742), ("quartic", 2.018932), ("quintic", 2.195775),
                        ("wendland_c2", 1.936492), ("wendland_c4", 2.207940), ("wendland_c6", 2.449490)):
        assert kernel_gamma(name, 3) == pytest.approx(gamma, abs=2e-6)
    assert default_neighbours("cubic", 3) == 48.0 and default_neighbours("wendland_c6", 3) == 115.9


@pytest.mark.parametrize("kernel", KERNELS)
def test_each_kernel_runs_on_the_backends(target, kernel):
    """A 3D lattice on both backends: the density is the SPH sum with that kernel (NumPy reference), uniform,
    within the kernel's known lattice bias (Wendland kernels overestimate by ~2%, Dehnen & Aly 2012), and
    the forces vanish by symmetry."""
    particles, domain = lattice_box(3, 10)
    data = by_id(make_sim(particles, domain, target, kernel=kernel, h_accept=0.0).particles())
    r = np.linalg.norm(pair_separations(data["pos"], domain), axis=-1)
    h = data["h"][:, None] * np.ones_like(r)
    inside = r < h
    w = np.zeros_like(r)
    w[inside] = np.vectorize(host_physics(3, kernel).kernel_value)(r[inside], h[inside])
    np.testing.assert_allclose(data["rho"], (w * data["mass"][None, :]).sum(axis=1), rtol=1e-11)
    assert np.ptp(data["rho"]) < 1e-10
    assert abs(data["rho"].mean() - 1.0) < 2.5e-2
    assert np.abs(data["accel"]).max() < 1e-9
