r"""Kelvin--Helmholtz instability: the McNally et al. (2012) shear layers, their linear growth rate, the
mode amplitude diagnostic.

C. P. McNally, W. Lyra and J.-C. Passy, "A well-posed Kelvin-Helmholtz instability test and comparison",
ApJS 201, 18 (2012).  Unit box, periodic; a strip 1/4 <= y < 3/4 of density rho_2 moving with U_2, the rest
rho_1 moving with U_1, joined by exponential layers of width L (their eq. 1 and 3)::

    f(y) = f_1 - f_m exp(( y - 1/4) / L)     0   <= y < 1/4
         = f_2 + f_m exp((1/4 - y ) / L)     1/4 <= y < 1/2          f_m = (f_1 - f_2) / 2
         = f_2 + f_m exp(( y - 3/4) / L)     1/2 <= y < 3/4
         = f_1 - f_m exp((3/4 - y ) / L)     3/4 <= y < 1

for f = rho and f = v_x, uniform pressure, v_y = A sin(2 pi x / lambda) (A = 0.01, lambda = 1/2).
L -> 0 gives the sharp-interface setup of Agertz et al. (2007) and Price (2008).

Linear theory: the compressible, inviscid perturbation equations of a parallel shear flow U(y), rho(y) at
uniform pressure, for a mode exp(i (k x - omega t)) with Omega = omega - k U (Doppler-shifted frequency),
a^2 = gamma P / rho (derived from the linearised Euler equations; cf. Blumen 1970, J. Fluid Mech. 40, 769)::

    dp/dy = i rho Omega v
    dv/dy = i (Omega / (rho a^2) - k^2 / (rho Omega)) p - (k U' / Omega) v

with p, v the pressure and v_y amplitudes, decaying away from the layer (p ~ exp(-+ q y),
q^2 = k^2 - Omega^2 / a^2).  ``growth_rate`` integrates them (RK4) from both sides of one layer to its
centre and finds the complex omega where the two solutions match; Im(omega) is the growth rate sigma.  For
McNally's setup (rho 1 | 2, U +-0.5, P = 2.5, gamma = 5/3, L = 0.025, lambda = 1/2) it gives sigma = 2.83,
the value other codes quote for this test.  Its limits are tested: a sharp, incompressible interface gives
k dU sqrt(rho_1 rho_2) / (rho_1 + rho_2) (Chandrasekhar 1961, sec. 101), a tanh layer of uniform density
Michalke's (1964) 0.1897 U_0 / delta at k delta = 0.4446.

Mode amplitude (McNally et al. 2012, eq. 6-9, particle volumes V_i = m_i / rho_i as the cell volumes)::

    s = sum_i v_y,i V_i sin(k x_i) E(y_i),  c = sum_i v_y,i V_i cos(k x_i) E(y_i),  d = sum_i V_i E(y_i)
    E(y) = exp(-k |y - 1/4|) for y < 1/2, exp(-k |(1 - y) - 1/4|) otherwise,   M = 2 sqrt((s/d)^2 + (c/d)^2)

(they write 4 pi for k, their lambda = 1/2).
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["mcnally_profile", "mcnally_slope", "growth_rate", "mcnally_growth_rate", "kh_time", "mode_amplitude",
           "fit_growth_rate"]


def mcnally_profile(y, outer: float, inner: float, smoothing: float) -> np.ndarray:
    """McNally et al. (2012) eq. 1/3 for a field with value ``outer`` at y = 0 and ``inner`` at y = 1/2
    (periodic in y with period 1); ``smoothing`` = L, 0 for a sharp step at y = 1/4 and 3/4."""
    y = np.mod(np.asarray(y, dtype=np.float64), 1.0)
    if smoothing == 0:
        return np.where((y >= 0.25) & (y < 0.75), inner, outer)
    mid = 0.5 * (outer - inner)
    d = np.abs(np.where(y < 0.5, y - 0.25, y - 0.75))  # distance from the nearer layer
    in_strip = (y >= 0.25) & (y < 0.75)
    return np.where(in_strip, inner + mid * np.exp(-d / smoothing), outer - mid * np.exp(-d / smoothing))


def mcnally_slope(y, outer: float, inner: float, smoothing: float) -> np.ndarray:
    """d/dy of ``mcnally_profile`` (smoothing > 0)."""
    y = np.mod(np.asarray(y, dtype=np.float64), 1.0)
    mid = 0.5 * (outer - inner)
    d = np.abs(np.where(y < 0.5, y - 0.25, y - 0.75))
    # both branches of the lower layer have df/dy = -(f_m / L) exp(-d / L); the upper one is its mirror image
    sign = np.where(y < 0.5, 1.0, -1.0)
    return -sign * (mid / smoothing) * np.exp(-d / smoothing)


def kh_time(rho_1: float, rho_2: float, shear: float, wavelength: float) -> float:
    """tau_KH = (rho_1 + rho_2) / (sqrt(rho_1 rho_2) k |dU|): the sharp incompressible e-folding time."""
    k = 2.0 * np.pi / wavelength
    return (rho_1 + rho_2) / (np.sqrt(rho_1 * rho_2) * k * abs(shear))


def _shoot(omega: complex, k: float, y, rho, velocity, shear_rate, sound2) -> tuple[complex, complex]:
    """(p, v) at the last point of y, integrated by RK4 from the decaying solution of the uniform flow at
    y[0]; the fields (lists of floats) are sampled at every half step (plain Python complex arithmetic: ~10x
    faster than NumPy on two-element states)."""

    def rhs(i: int, p: complex, v: complex) -> tuple[complex, complex]:
        om = omega - k * velocity[i]
        return (1j * rho[i] * om * v,
                1j * (om / (rho[i] * sound2[i]) - k * k / (rho[i] * om)) * p - (k * shear_rate[i] / om) * v)

    om0 = omega - k * velocity[0]
    q = complex(np.sqrt(k * k - om0 * om0 / sound2[0] + 0j))
    if q.real < 0:
        q = -q
    direction = 1.0 if y[-1] > y[0] else -1.0
    # from the far side p ~ exp(q |y - y_far|): dp/dy = direction q p, and v = (dp/dy) / (i rho Omega)
    p, v = 1.0 + 0j, direction * q / (1j * rho[0] * om0)
    for i in range(0, len(y) - 2, 2):
        dy = y[i + 2] - y[i]
        a_p, a_v = rhs(i, p, v)
        b_p, b_v = rhs(i + 1, p + 0.5 * dy * a_p, v + 0.5 * dy * a_v)
        c_p, c_v = rhs(i + 1, p + 0.5 * dy * b_p, v + 0.5 * dy * b_v)
        d_p, d_v = rhs(i + 2, p + dy * c_p, v + dy * c_v)
        p += dy / 6.0 * (a_p + 2 * b_p + 2 * c_p + d_p)
        v += dy / 6.0 * (a_v + 2 * b_v + 2 * c_v + d_v)
    return p, v


def growth_rate(density, velocity, shear_rate, pressure: float, gamma: float, wavelength: float,
                y_centre: float, half_width: float, steps: int = 4000, guess: complex | None = None,
                tolerance: float = 1e-10) -> complex:
    """Complex frequency omega of the unstable mode of one shear layer centred at ``y_centre`` (its growth
    rate is omega.imag).  ``density``, ``velocity`` (U) and ``shear_rate`` (dU/dy) are callables of y; the
    layer is integrated over y_centre +- half_width, beyond which the flow must be uniform (there the
    decaying solution is exact, so half_width only has to hold the layer)."""
    k = 2.0 * np.pi / wavelength
    below = np.linspace(y_centre - half_width, y_centre, 2 * steps + 1)
    above = np.linspace(y_centre + half_width, y_centre, 2 * steps + 1)
    fields = []
    for y in (below, above):
        rho = np.asarray(density(y), dtype=float)
        columns = (y, rho, np.asarray(velocity(y), dtype=float), np.asarray(shear_rate(y), dtype=float),
                   gamma * pressure / rho)
        fields.append(tuple(column.tolist() for column in columns))  # once, not per secant step

    def mismatch(omega: complex) -> complex:
        p_lo, v_lo = _shoot(omega, k, *fields[0])
        p_hi, v_hi = _shoot(omega, k, *fields[1])
        return (p_lo * v_hi - p_hi * v_lo) / (p_lo * p_hi)  # Wronskian, scaled

    if guess is None:  # the sharp incompressible interface (Chandrasekhar 1961, sec. 101)
        r1, r2 = float(density(below[0])), float(density(above[0]))
        u1, u2 = float(velocity(below[0])), float(velocity(above[0]))
        guess = k * (r1 * u1 + r2 * u2) / (r1 + r2) + 1j * k * abs(u1 - u2) * np.sqrt(r1 * r2) / (r1 + r2)
    a, b = complex(guess), complex(guess) * (1 + 1e-3) + 1e-3j
    fa, fb = mismatch(a), mismatch(b)
    for _ in range(60):  # secant iteration on the complex plane
        if fb == fa:
            break
        c = b - fb * (b - a) / (fb - fa)
        a, fa = b, fb
        b, fb = c, mismatch(c)
        if abs(b - a) < tolerance * max(abs(b), 1.0):
            return b
    raise ValueError("the KH eigenvalue search did not converge")


@functools.lru_cache(maxsize=None)
def mcnally_growth_rate(rho_1: float = 1.0, rho_2: float = 2.0, u_1: float = 0.5, u_2: float = -0.5,
                        pressure: float = 2.5, gamma: float = 5.0 / 3.0, smoothing: float = 0.025,
                        wavelength: float = 0.5, steps: int = 4000) -> float:
    """Linear growth rate sigma of McNally's setup (its layer at y = 1/4); cached (a scene build asks for it)."""
    omega = growth_rate(lambda y: mcnally_profile(y, rho_1, rho_2, smoothing),
                        lambda y: mcnally_profile(y, u_1, u_2, smoothing),
                        lambda y: mcnally_slope(y, u_1, u_2, smoothing),
                        pressure, gamma, wavelength, 0.25, 0.25, steps=steps)
    return float(omega.imag)


def mode_amplitude(pos: np.ndarray, vel: np.ndarray, volume: np.ndarray, wavelength: float = 0.5) -> float:
    """McNally et al. (2012) eq. 6-9: the amplitude of the seeded v_y mode near the layers at y = 1/4, 3/4."""
    k = 2.0 * np.pi / wavelength
    x, y = pos[:, 0], np.mod(pos[:, 1], 1.0)
    weight = volume * np.where(y < 0.5, np.exp(-k * np.abs(y - 0.25)), np.exp(-k * np.abs((1.0 - y) - 0.25)))
    s = np.sum(vel[:, 1] * np.sin(k * x) * weight)
    c = np.sum(vel[:, 1] * np.cos(k * x) * weight)
    d = np.sum(weight)
    return float(2.0 * np.hypot(s / d, c / d))


# The fit window of ln M(t) for the smooth setup: from 1.5x the seeded amplitude (past the initial dephasing of
# the perturbation, not an eigenmode) to 0.04: the linear theory holds while the layer's displacement M / sigma
# stays well below its width L = 0.025 (M = 0.04 is a displacement of 0.014 = 0.6 L at sigma = 2.82).
FIT_LOW, FIT_HIGH = 0.015, 0.04


def fit_growth_rate(times, amplitudes, low: float = FIT_LOW, high: float = FIT_HIGH) -> tuple[float, int]:
    """Least-squares slope of ln M(t) over the samples with low <= M <= high (the linear phase, after the
    seeded perturbation's transient and before saturation), and how many samples it used (nan with fewer
    than 3)."""
    times, amplitudes = np.asarray(times, dtype=float), np.asarray(amplitudes, dtype=float)
    sel = (amplitudes >= low) & (amplitudes <= high)
    # only the first contiguous run: a saturated, oscillating M may re-enter the window later
    if sel.any():
        first = int(np.argmax(sel))
        end = first + int(np.argmin(sel[first:])) if not sel[first:].all() else len(sel)
        sel[end:] = False
    if sel.sum() < 3:
        return float("nan"), int(sel.sum())
    return float(np.polyfit(times[sel], np.log(amplitudes[sel]), 1)[0]), int(sel.sum())
