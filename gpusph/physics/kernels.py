"""SPH smoothing kernels, written once as shared source (see ``gpusph.backends.codegen``).

Convention (GADGET, the seed lecture): ``h`` is the kernel's *support radius*, W(r, h) = 0 for r >= h.
A kernel is W(r, h) = sigma_d / h^d * w(u) with u = r / h; its gradient is
grad_i W(r_ij, h) = sigma_d / h^(d+1) * w'(u) * r_ij / r, and the h-derivative that enters the grad-h terms
is dW/dh = -sigma_d / h^(d+1) * (d w(u) + u w'(u)).

Cubic spline (Monaghan & Lattanzio 1985 in the seed's form, support radius h):
    w(u) = 1 - 6u^2 + 6u^3     for 0 <= u <= 1/2,
    w(u) = 2 (1 - u)^3         for 1/2 < u <= 1,
with sigma_d = 4/3, 40/(7 pi), 8/pi in 1, 2, 3 dimensions.
"""

import math

from ..backends.codegen import shared

CUBIC_SPLINE_NORM = {1: 4.0 / 3.0, 2: 40.0 / (7.0 * math.pi), 3: 8.0 / math.pi}

# Neighbour numbers (weighted, N_ngb = V_d h^d rho / m). 3D: 48 as GADGET (DesNumNgb) and SWIFT (eta = 1.2348);
# 2D: 15 (SWIFT eta); 1D: 4, i.e. h = 2 dx, where the cubic spline sums to exactly 1 on a lattice (at SWIFT's 4.94
# a uniform 1D lattice is off by 2.6e-3 and the Sod L1 error doubles: measured, see the README).
DEFAULT_NEIGHBOURS = {1: 4.0, 2: 15.0, 3: 48.0}

# Volume of the unit d-ball: the constraint of the seed (4 pi / 3) h^3 rho = M_sph and its analogues
# 2 h rho = M_sph (1D) and pi h^2 rho = M_sph (2D).
UNIT_BALL_VOLUME = {1: 2.0, 2: math.pi, 3: 4.0 * math.pi / 3.0}


@shared()
def cubic_spline_w(u):
    w = real(0.0)
    if u < real(0.5):
        w = real(1.0) + real(6.0) * u * u * (u - real(1.0))
    elif u < real(1.0):
        q = real(1.0) - u
        w = real(2.0) * q * q * q
    return w


@shared()
def cubic_spline_dw(u):
    dw = real(0.0)
    if u < real(0.5):
        dw = u * (real(18.0) * u - real(12.0))
    elif u < real(1.0):
        q = real(1.0) - u
        dw = real(-6.0) * q * q
    return dw


@shared()
def inverse_h_power(h_inv):
    """h^-d for the scene's dimension (static, so no pow() at run time)."""
    result = h_inv
    if static(DIM == 2):
        result = h_inv * h_inv
    if static(DIM == 3):
        result = h_inv * h_inv * h_inv
    return result


@shared()
def kernel_norm(h_inv):
    """sigma_d / h^d: W(r, h) = kernel_norm(1/h) w(r/h). Loops hoist it out of their neighbour sums."""
    return real(KERNEL_NORM) * inverse_h_power(h_inv)


@shared()
def h_derivative_shape(u):
    """d w(u) + u w'(u): dW/dh = -sigma_d / h^(d+1) times this (the grad-h term of the seed)."""
    return real(DIM_REAL) * kernel_w(u) + u * kernel_dw(u)


@shared()
def kernel_value(r, h):
    """W(r, h): the kernel of the scene (``kernel_w`` is bound to the chosen shape)."""
    h_inv = real(1.0) / h
    return kernel_norm(h_inv) * kernel_w(r * h_inv)


@shared()
def kernel_gradient_magnitude(r, h):
    """dW/dr (r, h), zero outside the support; grad_i W = dW/dr * r_ij / r."""
    h_inv = real(1.0) / h
    return kernel_norm(h_inv) * h_inv * kernel_dw(r * h_inv)


@shared()
def kernel_h_derivative(r, h):
    """dW/dh (r, h) = -sigma / h^(d+1) (d w + u w'): the grad-h term of the density (seed, f_i)."""
    h_inv = real(1.0) / h
    return -kernel_norm(h_inv) * h_inv * h_derivative_shape(r * h_inv)
