r"""The n = 1 polytrope: the analytic Lane--Emden sphere used for hydrostatic-equilibrium tests.

S. Chandrasekhar, *An Introduction to the Study of Stellar Structure* (1939), ch. IV; the
Lane--Emden equation for ``P = K rho**(1 + 1/n)`` with ``rho = rho_c theta**n`` and ``r = alpha xi``::

    (1/xi**2) d/dxi (xi**2 dtheta/dxi) = -theta**n,
    alpha**2 = (n + 1) K rho_c**(1/n - 1) / (4 pi G).                                   (1)

For ``n = 1`` it is linear and solved by::

    theta(xi) = sin(xi) / xi,     xi_1 = pi,     alpha = R / pi,                         (2)

so ``P = K rho**2`` (an SPH run uses ``gamma = 2`` and ``P = A rho**gamma``, hence ``A = K``), and (1) with
``n = 1`` gives ``alpha**2 = K / (2 pi G)``::

    K = 2 pi G alpha**2 = 2 G R**2 / pi.                                                 (3)

Mass inside ``xi`` (integrate ``4 pi alpha**3 rho_c xi**2 theta d xi``; ``int xi sin xi = sin xi - xi cos xi``)::

    M(xi) = 4 pi alpha**3 rho_c (sin xi - xi cos xi),   M = M(pi) = 4 pi**2 alpha**3 rho_c,
    rho_c = M / (4 pi**2 alpha**3) = pi M / (4 R**3),      M(r) / M = (sin xi - xi cos xi) / pi.   (4)

Potential: hydrostatic balance ``dP / rho = -dPhi`` with ``dP / rho = 2 K drho`` gives
``Phi = const - 2 K rho`` inside; continuity with the exterior ``-G M / r`` at ``r = R`` (where ``rho = 0``)::

    Phi(r) = -G M / R - 2 K rho(r)   (r <= R),        Phi(r) = -G M / r   (r > R),       (5)

so ``Phi(0) = -2 G M / R`` (``2 K rho_c = G M / R``).  Potential energy (Chandrasekhar 1939, ch. IV,
``Omega = -3 G M**2 / ((5 - n) R)``)::

    E_pot = (1/2) int Phi dm = -3 G M**2 / (4 R).                                        (6)

Sound speed ``c_s**2 = dP/drho = 2 K rho = (G M / R) theta(xi)``; the sound-crossing time::

    t_sc = int_0^R dr / c_s = (R / pi) sqrt(R / (G M)) int_0^pi sqrt(xi / sin xi) dxi     (7)

converges (the integrand ~ (pi - xi)**-1/2 at the surface); it is evaluated with Gauss--Legendre after the
substitution ``xi = pi - s**2``, which makes the integrand smooth.

Particle initial conditions: a particle of a uniform sphere at radius ``r0`` holds the mass fraction
``f = (r0 / R)**3``; moving it radially to ``r(f)``, the inverse of (4), gives the polytrope's mass profile
(``radial_positions_for_mass``, ``stretch_uniform_sphere``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Polytrope1", "polytrope_n1"]


def _mass_shape(xi):
    """``sin xi - xi cos xi`` without cancellation at small ``xi`` (series: xi^3/3 - xi^5/30 + xi^7/840)."""
    xi = np.asarray(xi, dtype=np.float64)
    small = xi < 1e-2
    x2 = xi * xi
    series = xi * x2 * (1.0 / 3.0 - x2 * (1.0 / 30.0 - x2 / 840.0))
    return np.where(small, series, np.sin(xi) - xi * np.cos(xi))


def _theta(xi):
    """Lane--Emden n = 1 solution ``sin(xi) / xi`` (eq. 2), 1 at the centre."""
    xi = np.asarray(xi, dtype=np.float64)
    safe = np.where(xi > 0.0, xi, 1.0)
    return np.where(xi > 1e-8, np.sin(safe) / safe, 1.0 - xi * xi / 6.0)


def _xi_of_fraction(f):
    """Invert ``(sin xi - xi cos xi) / pi = f`` on ``[0, pi]`` (eq. 4): bisection, then Newton polish.

    The left side rises monotonically (its derivative ``xi sin xi / pi`` is positive inside), so bisection
    always brackets; Newton steps then bring it to round-off.
    """
    f = np.asarray(f, dtype=np.float64)
    if np.any((f < 0.0) | (f > 1.0)) or not np.all(np.isfinite(f)):
        raise ValueError("mass fractions must lie in [0, 1]")
    lo = np.zeros_like(f)
    hi = np.full_like(f, np.pi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = _mass_shape(mid) / np.pi < f
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    xi = 0.5 * (lo + hi)
    for _ in range(3):
        slope = xi * np.sin(xi) / np.pi
        ok = slope > 1e-300
        step = np.where(ok, (_mass_shape(xi) / np.pi - f) / np.where(ok, slope, 1.0), 0.0)
        xi = np.clip(xi - step, lo, hi)
    return np.where(f <= 0.0, 0.0, np.where(f >= 1.0, np.pi, xi))


@dataclass(frozen=True)
class Polytrope1:
    """An n = 1 polytrope of total ``mass``, ``radius`` and gravitational constant ``G`` (module eqs. 2-7)."""

    mass: float
    radius: float
    G: float

    @property
    def alpha(self) -> float:
        """Length scale ``alpha = R / pi`` (eq. 2)."""
        return self.radius / np.pi

    @property
    def rho_c(self) -> float:
        """Central density ``pi M / (4 R^3)`` (eq. 4)."""
        return np.pi * self.mass / (4.0 * self.radius ** 3)

    @property
    def K(self) -> float:
        """Polytropic constant ``K = 2 G R^2 / pi`` of ``P = K rho^2`` (eq. 3); the SPH entropy ``A`` for gamma=2."""
        return 2.0 * self.G * self.radius ** 2 / np.pi

    @property
    def gamma(self) -> float:
        """Adiabatic index ``1 + 1/n = 2`` of the hydrostatic structure."""
        return 2.0

    def _xi(self, r):
        return np.asarray(r, dtype=np.float64) / self.alpha

    def density(self, r):
        """``rho_c sin(xi)/xi`` inside, 0 outside (eq. 2)."""
        r = np.abs(np.asarray(r, dtype=np.float64))
        return np.where(r < self.radius, self.rho_c * _theta(self._xi(np.minimum(r, self.radius))), 0.0)

    def pressure(self, r):
        """``K rho(r)^2``."""
        return self.K * self.density(r) ** 2

    def sound_speed(self, r):
        """Adiabatic sound speed of the polytropic structure, ``sqrt(dP/drho) = sqrt(2 K rho)``."""
        return np.sqrt(2.0 * self.K * self.density(r))

    def enclosed_mass(self, r):
        """``M (sin xi - xi cos xi) / pi`` inside, ``M`` outside (eq. 4)."""
        r = np.abs(np.asarray(r, dtype=np.float64))
        xi = self._xi(np.minimum(r, self.radius))
        return np.where(r < self.radius, self.mass * _mass_shape(xi) / np.pi, self.mass)

    def radius_of_mass_fraction(self, f):
        """Radius holding the fraction ``f`` of the mass: the solution of ``M(r) = f M`` (array or scalar)."""
        r = self.alpha * _xi_of_fraction(f)
        return float(r) if np.ndim(r) == 0 else r

    def radial_positions_for_mass(self, m_fraction):
        """Inverse ``r(f)`` of the enclosed-mass fraction, for building particle ICs.

        A particle at radius ``r0`` of a uniform sphere of radius ``R`` encloses ``f = (r0/R)^3``; placing it at
        ``r(f)`` (same direction) reproduces the polytrope's ``M(r)``.  Same as ``radius_of_mass_fraction``.
        """
        return self.radius_of_mass_fraction(m_fraction)

    def stretch_uniform_sphere(self, positions, uniform_radius=None, center=(0.0, 0.0, 0.0)):
        """Move points of a uniform sphere radially so they sample this polytrope's mass profile.

        ``positions``: (N, 3) array inside a sphere of radius ``uniform_radius`` (default ``self.radius``) around
        ``center``.  Returns the stretched (N, 3) array.
        """
        pos = np.asarray(positions, dtype=np.float64)
        c = np.asarray(center, dtype=np.float64)
        r_u = self.radius if uniform_radius is None else float(uniform_radius)
        d = pos - c
        r0 = np.sqrt(np.sum(d * d, axis=-1))
        f = np.clip((r0 / r_u) ** 3, 0.0, 1.0)
        r1 = self.radial_positions_for_mass(f)
        scale = np.where(r0 > 0.0, r1 / np.where(r0 > 0.0, r0, 1.0), 0.0)
        return c + d * scale[..., None]

    def potential(self, r):
        """Gravitational potential, ``-G M/R - 2 K rho(r)`` inside and ``-G M/r`` outside (eq. 5)."""
        r = np.abs(np.asarray(r, dtype=np.float64))
        inside = -self.G * self.mass / self.radius - 2.0 * self.K * self.density(r)
        outside = -self.G * self.mass / np.where(r > 0.0, r, 1.0)
        return np.where(r <= self.radius, inside, outside)

    def potential_energy(self) -> float:
        """``E_pot = -3 G M^2 / (4 R)`` (eq. 6)."""
        return -0.75 * self.G * self.mass ** 2 / self.radius

    def thermal_energy(self, gamma: float = 2.0) -> float:
        """Thermal energy ``int P dV / (gamma - 1)`` of the hydrostatic structure.

        ``int P dV = K rho_c^2 4 pi alpha^3 int_0^pi sin^2 xi dxi = 2 pi^2 K rho_c^2 alpha^3 = G M^2 / (4 R)``,
        i.e. ``-E_pot / 3`` as the virial theorem requires.
        """
        return 2.0 * np.pi ** 2 * self.K * self.rho_c ** 2 * self.alpha ** 3 / (float(gamma) - 1.0)

    def dynamical_time(self) -> float:
        """``sqrt(R^3 / (G M))``, the time unit of the problem."""
        return float(np.sqrt(self.radius ** 3 / (self.G * self.mass)))

    def sound_crossing_time(self, n_nodes: int = 64) -> float:
        """``int_0^R dr / c_s`` (eq. 7), by Gauss--Legendre in ``s`` with ``xi = pi - s^2``.

        With ``dxi = 2 s ds`` the integrand ``2 s sqrt(xi / sin xi)`` tends to ``2 sqrt(pi)`` at the surface
        (``sin xi ~ s^2``), so it is smooth on ``[0, sqrt(pi)]`` and the quadrature converges fast.
        """
        x, w = np.polynomial.legendre.leggauss(int(n_nodes))
        s_max = np.sqrt(np.pi)
        s = 0.5 * s_max * (x + 1.0)
        xi = np.pi - s * s
        sin_xi = np.sin(s * s)  # = sin(pi - s^2), without the round-off of forming pi - s^2 first
        integrand = 2.0 * s * np.sqrt(xi / sin_xi)
        integral = 0.5 * s_max * float(np.sum(w * integrand))
        return self.alpha * np.sqrt(self.radius / (self.G * self.mass)) * integral


def polytrope_n1(mass: float = 1.0, radius: float = 1.0, G: float = 1.0) -> Polytrope1:
    """The n = 1 polytrope of total ``mass`` and ``radius`` (``P = K rho^2``, ``K = 2 G R^2 / pi``)."""
    mass, radius, G = float(mass), float(radius), float(G)
    if not (mass > 0.0 and radius > 0.0 and G > 0.0) or not np.isfinite(mass + radius + G):
        raise ValueError("mass, radius and G must be positive and finite")
    return Polytrope1(mass=mass, radius=radius, G=G)
