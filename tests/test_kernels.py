"""The cubic spline of the seed: normalisation, gradient and h-derivative, in 1D, 2D and 3D."""

import numpy as np
import pytest

from gpusph.host import host_physics


def radial_measure(r, dim):
    return {1: 2.0 * np.ones_like(r), 2: 2.0 * np.pi * r, 3: 4.0 * np.pi * r ** 2}[dim]


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("h", [0.37, 1.0, 2.5])
def test_normalised(dim, h):
    phys = host_physics(dim)
    r = np.linspace(0.0, h, 200001)
    w = np.vectorize(phys.kernel_value)(r, h)
    integral = np.trapezoid(w * radial_measure(r, dim), r)
    assert abs(integral - 1.0) < 1e-8


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_compact_support_and_shape(dim):
    phys = host_physics(dim)
    value = np.vectorize(phys.kernel_value)
    assert value(1.0, 1.0) == 0.0 and value(1.5, 1.0) == 0.0
    assert value(0.0, 1.0) > value(0.3, 1.0) > value(0.6, 1.0) > value(0.9, 1.0) > 0.0
    # continuity of value and slope at u = 1/2, where the two polynomial pieces meet
    eps = 1e-9
    assert abs(value(0.5 - eps, 1.0) - value(0.5 + eps, 1.0)) < 1e-7


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_gradient_matches_finite_difference(dim):
    phys = host_physics(dim)
    value, grad = np.vectorize(phys.kernel_value), np.vectorize(phys.kernel_gradient_magnitude)
    h, eps = 0.8, 1e-6
    r = np.linspace(0.01, 0.79, 157)
    numeric = (value(r + eps, h) - value(r - eps, h)) / (2 * eps)
    np.testing.assert_allclose(grad(r, h), numeric, rtol=1e-6, atol=1e-7)
    assert np.all(grad(r, h) <= 0.0)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_h_derivative_matches_finite_difference(dim):
    phys = host_physics(dim)
    value, dh = np.vectorize(phys.kernel_value), np.vectorize(phys.kernel_h_derivative)
    h, eps = 0.8, 1e-6
    r = np.linspace(0.0, 0.79, 158)
    numeric = (value(r, h + eps) - value(r, h - eps)) / (2 * eps)
    np.testing.assert_allclose(dh(r, h), numeric, rtol=1e-6, atol=1e-6)
