"""SPH smoothing kernels, written once as shared source (see ``gpusph.source.codegen``).

Convention (GADGET, Springel's 2010/2014 SPH lecture notes): ``h`` is the kernel's *support radius*,
W(r, h) = 0 for r >= h.
A kernel is W(r, h) = sigma_d / h^d * w(u) with u = r / h; its gradient is
grad_i W(r_ij, h) = sigma_d / h^(d+1) * w'(u) * r_ij / r, and the h-derivative that enters the grad-h terms
is dW/dh = -sigma_d / h^(d+1) * (d w(u) + u w'(u)).

Cubic spline (Monaghan & Lattanzio 1985 in the form of Springel's lecture notes, support radius h):
    w(u) = 1 - 6u^2 + 6u^3     for 0 <= u <= 1/2,
    w(u) = 2 (1 - u)^3         for 1/2 < u <= 1,
with sigma_d = 4/3, 40/(7 pi), 8/pi in 1, 2, 3 dimensions.
"""

import math

import numpy as np

from ..source.codegen import shared

CUBIC_SPLINE_NORM = {1: 4.0 / 3.0, 2: 40.0 / (7.0 * math.pi), 3: 8.0 / math.pi}

# Neighbour numbers of the cubic spline (weighted, N_ngb = V_d h^d rho / m): 3D 48 as GADGET (DesNumNgb) and
# SWIFT; 2D 15; 1D 4, i.e. h = 2 dx, where the cubic spline sums to exactly 1 on a lattice (a larger h biases
# a uniform 1D lattice's density and the Sod error: the README's "Physics" section has the measurement).
# Other kernels: see ``default_neighbours``.
DEFAULT_NEIGHBOURS = {1: 4.0, 2: 15.0, 3: 48.0}
RESOLUTION_ETA = 1.2348  # SWIFT's default: h_smooth = eta * mean spacing, h_smooth = H / gamma_K

# Volume of the unit d-ball: the Springel & Hernquist (2002) constraint (4 pi / 3) h^3 rho = M_sph and its analogues
# 2 h rho = M_sph (1D) and pi h^2 rho = M_sph (2D).
UNIT_BALL_VOLUME = {1: 2.0, 2: math.pi, 3: 4.0 * math.pi / 3.0}


@shared
def cubic_spline_w(u):
    w = real(0.0)
    if u < real(0.5):
        w = real(1.0) + real(6.0) * u * u * (u - real(1.0))
    elif u < real(1.0):
        q = real(1.0) - u
        w = real(2.0) * q * q * q
    return w


@shared
def cubic_spline_dw(u):
    dw = real(0.0)
    if u < real(0.5):
        dw = u * (real(18.0) * u - real(12.0))
    elif u < real(1.0):
        q = real(1.0) - u
        dw = real(-6.0) * q * q
    return dw


# ---- further kernel shapes (each normalised in 1D, 2D and 3D, support radius h) ----
# Non-dyadic constants are named: the compilers bind module floats at float64 (a Warp literal is float32).
QUARTIC_KNOT_OUTER = 0.6  # 1.5 / 2.5
QUARTIC_KNOT_INNER = 0.2  # 0.5 / 2.5
QUINTIC_KNOT_OUTER = 2.0 / 3.0
QUINTIC_KNOT_INNER = 1.0 / 3.0
WENDLAND_C4_QUADRATIC = 35.0 / 3.0
WENDLAND_C4_SLOPE = 56.0 / 3.0
# Quartic (M5) and quintic (M6) B-splines (Schoenberg 1946; Price 2012, eqs. 7-8), rescaled from their
# natural supports 2.5 and 3 to u in [0, 1]; Wendland (1995) C2, C4, C6 functions in the dimension-dependent
# forms of Dehnen & Aly (2012, Table 1). The normalisations sigma_d are computed exactly from the polynomials
# (``kernel_norms``), not typed in.


@shared
def quartic_spline_w(u):
    w = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        w = a * a * a * a
        if u < real(QUARTIC_KNOT_OUTER):
            b = real(QUARTIC_KNOT_OUTER) - u
            w -= real(5.0) * b * b * b * b
        if u < real(QUARTIC_KNOT_INNER):
            c = real(QUARTIC_KNOT_INNER) - u
            w += real(10.0) * c * c * c * c
    return w


@shared
def quartic_spline_dw(u):
    dw = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        dw = real(-4.0) * a * a * a
        if u < real(QUARTIC_KNOT_OUTER):
            b = real(QUARTIC_KNOT_OUTER) - u
            dw += real(20.0) * b * b * b
        if u < real(QUARTIC_KNOT_INNER):
            c = real(QUARTIC_KNOT_INNER) - u
            dw -= real(40.0) * c * c * c
    return dw


@shared
def quintic_spline_w(u):
    w = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        w = a * a * a * a * a
        if u < real(QUINTIC_KNOT_OUTER):
            b = real(QUINTIC_KNOT_OUTER) - u
            w -= real(6.0) * b * b * b * b * b
        if u < real(QUINTIC_KNOT_INNER):
            c = real(QUINTIC_KNOT_INNER) - u
            w += real(15.0) * c * c * c * c * c
    return w


@shared
def quintic_spline_dw(u):
    dw = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        dw = real(-5.0) * a * a * a * a
        if u < real(QUINTIC_KNOT_OUTER):
            b = real(QUINTIC_KNOT_OUTER) - u
            dw += real(30.0) * b * b * b * b
        if u < real(QUINTIC_KNOT_INNER):
            c = real(QUINTIC_KNOT_INNER) - u
            dw -= real(75.0) * c * c * c * c
    return dw


@shared
def wendland_c2_w(u):
    w = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        if static(DIM == 1):
            w = a * a * a * (real(1.0) + real(3.0) * u)
        else:
            w = a * a * a * a * (real(1.0) + real(4.0) * u)
    return w


@shared
def wendland_c2_dw(u):
    dw = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        if static(DIM == 1):
            dw = real(-12.0) * u * a * a
        else:
            dw = real(-20.0) * u * a * a * a
    return dw


@shared
def wendland_c4_w(u):
    w = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        if static(DIM == 1):
            w = a * a * a * a * a * (real(1.0) + real(5.0) * u + real(8.0) * u * u)
        else:
            w = a * a * a * a * a * a * (real(1.0) + real(6.0) * u + real(WENDLAND_C4_QUADRATIC) * u * u)
    return w


@shared
def wendland_c4_dw(u):
    dw = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        if static(DIM == 1):
            dw = real(-14.0) * u * a * a * a * a * (real(1.0) + real(4.0) * u)
        else:
            dw = -real(WENDLAND_C4_SLOPE) * u * a * a * a * a * a * (real(1.0) + real(5.0) * u)
    return dw


@shared
def wendland_c6_w(u):
    w = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        a2 = a * a
        a4 = a2 * a2
        if static(DIM == 1):
            w = a4 * a2 * a * (real(1.0) + real(7.0) * u + real(19.0) * u * u + real(21.0) * u * u * u)
        else:
            w = a4 * a4 * (real(1.0) + real(8.0) * u + real(25.0) * u * u + real(32.0) * u * u * u)
    return w


@shared
def wendland_c6_dw(u):
    dw = real(0.0)
    if u < real(1.0):
        a = real(1.0) - u
        a2 = a * a
        a4 = a2 * a2
        if static(DIM == 1):
            dw = real(-6.0) * u * a4 * a2 * (real(3.0) + real(18.0) * u + real(35.0) * u * u)
        else:
            dw = real(-22.0) * u * a4 * a2 * a * (real(1.0) + real(7.0) * u + real(16.0) * u * u)
    return dw


# Piecewise polynomial form of each shape, for exact normalisation: {dim: [(u_max, coefficients low->high)]},
# each piece valid on [0, u_max) and the pieces added (a shifted power (c - u)^k is expanded by numpy).
def _pieces(name: str, dim: int):
    from numpy.polynomial import polynomial as P

    def shifted(c, k, scale=1.0):  # scale * (c - u)^k on [0, c)
        return (c, scale * P.polypow([c, -1.0], k))

    if name == "cubic":
        return [(0.5, np.array([1.0, 0.0, -6.0, 6.0]) - 2.0 * P.polypow([1.0, -1.0], 3)),
                shifted(1.0, 3, 2.0)]
    if name == "quartic":
        return [shifted(1.0, 4), shifted(0.6, 4, -5.0), shifted(0.2, 4, 10.0)]
    if name == "quintic":
        return [shifted(1.0, 5), shifted(2.0 / 3.0, 5, -6.0), shifted(1.0 / 3.0, 5, 15.0)]
    base = {("wendland_c2", True): (3, [1.0, 3.0]), ("wendland_c2", False): (4, [1.0, 4.0]),
            ("wendland_c4", True): (5, [1.0, 5.0, 8.0]), ("wendland_c4", False): (6, [1.0, 6.0, 35.0 / 3.0]),
            ("wendland_c6", True): (7, [1.0, 7.0, 19.0, 21.0]), ("wendland_c6", False): (8, [1.0, 8.0, 25.0, 32.0])}
    k, poly = base[(name, dim == 1)]
    return [(1.0, P.polymul(P.polypow([1.0, -1.0], k), poly))]


def own_weight(name: str, dim: int) -> float:
    """V_d sigma_d w(0): a particle's own term of V_d h^d rho_i / m_i, the least that sum can be (every other
    term is >= 0 and grows with h), so that the Springel & Hernquist (2002) constraint V_d h^d rho_i = M_sph has
    no solution where it reaches M_sph / m_i (cubic: 8/3, 40/7, 32/3 in 1, 2, 3D)."""
    w_at_zero = sum(float(coefficients[0]) for _, coefficients in _pieces(name, dim))
    return float(UNIT_BALL_VOLUME[dim] * kernel_norms(name)[dim] * w_at_zero)


def kernel_norms(name: str) -> dict:
    """sigma_d = 1 / (S_d int_0^1 w(u) u^(d-1) du) per dimension, S_d = 2, 2 pi, 4 pi, exactly."""
    from numpy.polynomial import polynomial as P

    surface = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}
    norms = {}
    for dim in (1, 2, 3):
        total = 0.0
        for u_max, coefficients in _pieces(name, dim):
            antiderivative = P.polyint(P.polymul(coefficients, [0.0] * (dim - 1) + [1.0]))
            total += P.polyval(u_max, antiderivative)
        norms[dim] = 1.0 / (surface[dim] * total)
    return norms


def column_kernel_table(name: str, entries: int, nodes: int = 96) -> np.ndarray:
    """The 3D kernel integrated along a line of sight, F(q) = sigma_3 int w(sqrt(q^2 + s^2)) ds over the chord
    |s| < sqrt(1 - q^2), at q = k / (entries - 1): a particle of mass m adds m F(R / h) / h^2 to the column
    density at projected distance R (int F(q) 2 pi q dq = 1). Gauss-Legendre on each chord piece between the
    shape's knots, where the integrand is smooth."""
    pieces = _pieces(name, 3)
    knots = sorted({u_max for u_max, _ in pieces})
    t, weights = np.polynomial.legendre.leggauss(nodes)
    q = np.linspace(0.0, 1.0, entries)
    total = np.zeros(entries)
    lower = np.zeros(entries)
    for knot in knots:  # s from the chord's last knot to where u = sqrt(q^2 + s^2) reaches this one
        upper = np.sqrt(np.maximum(knot * knot - q * q, 0.0))
        half = 0.5 * (upper - lower)
        s = (lower + upper)[:, None] * 0.5 + half[:, None] * t[None, :]
        u = np.sqrt(q[:, None] ** 2 + s * s)
        w = sum(np.where(u < u_max, np.polynomial.polynomial.polyval(u, coefficients), 0.0)
                for u_max, coefficients in pieces)
        total += 2.0 * half * (w @ weights)  # both halves of the chord
        lower = np.maximum(lower, upper)
    return kernel_norms(name)[3] * total


KERNELS = ("cubic", "quartic", "quintic", "wendland_c2", "wendland_c4", "wendland_c6")


def kernel_shape(name: str) -> tuple[str, str, dict]:
    """The shared functions w(u) and w'(u) of kernel ``name`` and its normalisation sigma_d per dimension:
    a configuration binds them as ``kernel_w`` and ``kernel_dw``."""
    if name == "cubic":
        return "cubic_spline_w", "cubic_spline_dw", CUBIC_SPLINE_NORM
    stem = {"quartic": "quartic_spline", "quintic": "quintic_spline"}.get(name, name)
    return f"{stem}_w", f"{stem}_dw", kernel_norms(name)


def kernel_gamma(name: str, dim: int) -> float:
    """H / h_smooth with h_smooth = 2 sigma, sigma^2 = int r^2 W dV / d (Dehnen & Aly 2012; SWIFT's gamma_K)."""
    from numpy.polynomial import polynomial as P

    surface = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}
    second_moment = sum(P.polyval(u_max, P.polyint(P.polymul(c, [0.0] * (dim + 1) + [1.0])))
                        for u_max, c in _pieces(name, dim)) * kernel_norms(name)[dim] * surface[dim]
    return 1.0 / (2.0 * math.sqrt(second_moment / dim))


def default_neighbours(name: str, dim: int) -> float:
    """The weighted neighbour number of a kernel: V_d (eta gamma_K)^d at SWIFT's eta = 1.2348 (3D: cubic 48.0,
    quartic 64.9, quintic 83.5, Wendland C2 57.3, C4 84.9, C6 115.9); the cubic keeps DEFAULT_NEIGHBOURS."""
    if name == "cubic":
        return DEFAULT_NEIGHBOURS[dim]
    return round(UNIT_BALL_VOLUME[dim] * (RESOLUTION_ETA * kernel_gamma(name, dim)) ** dim, 1)


@shared
def inverse_h_power(h_inv):
    """h^-d for the scene's dimension (static, so no pow() at run time)."""
    result = h_inv
    if static(DIM == 2):
        result = h_inv * h_inv
    if static(DIM == 3):
        result = h_inv * h_inv * h_inv
    return result


@shared
def kernel_norm(h_inv):
    """sigma_d / h^d: W(r, h) = kernel_norm(1/h) w(r/h). Loops hoist it out of their neighbour sums."""
    return real(KERNEL_NORM) * inverse_h_power(h_inv)


@shared
def h_derivative_shape(u):
    """d w(u) + u w'(u): dW/dh = -sigma_d / h^(d+1) times this (the grad-h term of Springel & Hernquist 2002)."""
    return real(DIM_REAL) * kernel_w(u) + u * kernel_dw(u)


@shared
def kernel_value(r, h):
    """W(r, h): the kernel of the scene (``kernel_w`` is bound to the chosen shape)."""
    h_inv = real(1.0) / h
    return kernel_norm(h_inv) * kernel_w(r * h_inv)


@shared
def kernel_gradient_magnitude(r, h):
    """dW/dr (r, h), zero outside the support; grad_i W = dW/dr * r_ij / r."""
    h_inv = real(1.0) / h
    return kernel_norm(h_inv) * h_inv * kernel_dw(r * h_inv)


@shared
def kernel_h_derivative(r, h):
    """dW/dh (r, h) = -sigma / h^(d+1) (d w + u w'): the grad-h term of the density (f_i of Springel & Hernquist
    2002)."""
    h_inv = real(1.0) / h
    return -kernel_norm(h_inv) * h_inv * h_derivative_shape(r * h_inv)
