r"""Sedov--Taylor point-explosion similarity solution.

An energy ``E`` is released instantaneously at the origin of a uniform, cold
(``P = 0``), resting ideal gas of density ``rho0`` and adiabatic index
``gamma``.  Geometry: ``dim = 1`` planar (explosion in the plane ``x = 0``,
expanding to both sides), ``dim = 2`` cylindrical, ``dim = 3`` spherical.

Similarity form
---------------
The shock radius is (Sedov 1959, ch. IV; Taylor 1950)::

    R(t) = beta * (E t**2 / rho0) ** (1/(d+2)),   Rdot = a R / t,  a = 2/(d+2)   (1)

and with ``xi = r / R`` the flow is written as::

    v = Rdot f(xi),   rho = rho0 g(xi),   P = rho0 Rdot**2 h(xi).           (2)

Substituting (2) into the Euler equations with geometry factor
``m = d - 1`` (continuity, radial momentum and entropy conservation
``D(P rho**-gamma)/Dt = 0``) and using ``Rddot R / Rdot**2 = (a-1)/a = -d/2
=: lam`` gives, with ``w = f - xi`` and ``' = d/dxi``::

    w g' + g f'            = -m g f / xi                                      (3a)
    w f' + h'/g            = -lam f                                           (3b)
    w (h'/h - gamma g'/g)  = -2 lam                                           (3c)

These are the ordinary differential equations of Sedov (1959, ch. IV) and of
Kamm & Timmes (2007, LA-UR-07-2849, sec. 2) for the uniform (``omega = 0``)
"standard" case, written in the velocity/density/pressure variables above
(they are derived here directly, the equation labels are local to this file).

Numerical treatment
-------------------
Eliminating ``g'`` and ``h'`` from (3) gives ``f'`` explicitly.  The
equations are integrated in ``s = ln xi`` for ``ln g`` and ``ln h`` (regular
at the centre, no overflow), with ``F = f/xi`` and the inverse squared
reduced sound speed ``q = g xi**2 / (gamma h)`` (``-> 0`` at the centre)::

    f'         = (-lam F W q + 2 lam/gamma + m F) / (W**2 q - 1),  W = F - 1   (4a)
    dF/ds      = f' - F                                                       (4b)
    d ln g/ds  = -(f' + m F) / W                                              (4c)
    d ln h/ds  = -2 lam / W + gamma d ln g/ds                                 (4d)

from the strong-shock Rankine--Hugoniot state at ``xi = 1``::

    f(1) = 2/(gamma+1),  g(1) = (gamma+1)/(gamma-1),  h(1) = 2/(gamma+1).     (5)

Integrated *inward*, the homogeneous "source" mode ``F - 1/gamma ~ xi**-d``
of (4b) grows and destroys the solution near the centre.  It is removed by
using, instead of (4b), Sedov's energy integral (1959, ch. IV): the energy
inside every sphere ``xi = const`` is constant in time, so the energy flux
through it vanishes, ``(f - xi)(g f**2/2 + h/(gamma-1)) + h f = 0``, i.e.::

    (gamma q / 2) F**2 (F - 1) + (gamma F - 1)/(gamma - 1) = 0,               (6)

a cubic whose root in ``(0, 1)`` gives ``F(q)`` (safeguarded Newton).  (6) is
satisfied exactly by (5).  ``(ln g, ln h)`` are advanced with a fixed-step
classical RK4 in ``s`` (step <= 1e-3, smaller behind a steep shock) until
``q < 1e-10``; inside that radius the exact centre asymptotics are used:
``F = 1/gamma``, ``h = h(0)`` (finite central pressure) and
``g ~ xi**(d/(gamma-1))`` (vanishing density).  Cases whose centre is not of
this "standard" kind (e.g. ``dim = 3`` with ``gamma >= 7``) raise
``NotImplementedError``.

The constant ``beta`` follows from the energy integral::

    E = alpha rho0 R**(d+2) / t**2,   beta = alpha ** (-1/(d+2)),
    alpha = sigma_d a**2 \int_0^1 (g f**2/2 + h/(gamma-1)) xi**(d-1) dxi        (7)

with ``sigma_d = 2, 2 pi, 4 pi`` for ``d = 1, 2, 3``.  The planar case counts
the energy on *both* sides of ``x = 0`` (``V(R) = 2 R``); Kamm & Timmes
(2007) quote the planar ``alpha`` for one half-space, i.e. half of ours.

Literature values (checked in ``tests/test_sedov_analytic.py``):

* gamma = 1.4, spherical: ``beta = 1.033`` (Taylor 1950; Sedov 1959,
  ``xi_0``); Kamm & Timmes (2007, Table 4) ``alpha = 0.851072`` (spherical),
  ``0.984041`` (cylindrical), ``0.538548`` (planar, half-space), i.e.
  ``beta = 1.03278, 1.00403``.  This module gives 0.851072, 0.984074 and
  0.538743 (the latter two confirmed by an independent scipy DOP853
  integration of (3) with adaptive quadrature; the KT planar value is
  3.6e-4 lower; the cause was not investigated).
  Central pressure ``P(0)/P(R) = 0.3655`` (Kamm & Timmes 2007, Table 3).
* gamma = 5/3: ``beta = 1.15167`` (spherical, ``alpha = 0.4936``) and
  ``1.15379`` (cylindrical), the values commonly used for SPH tests.

Tables are built once per ``(gamma, dim)`` (cached) and evaluated by cubic
Hermite interpolation in ``ln xi`` using the exact derivatives (4).
"""

import functools
import math

import numpy as np

__all__ = [
    "sedov_alpha",
    "sedov_beta",
    "shock_radius",
    "shock_speed",
    "sedov_reduced",
    "sedov_profile",
]

_STEP = 0.001        # largest RK4 step in s = ln(xi)
_STEP_RATE = 0.02    # ... and at most this change of ln g, ln h per step
_Q_STOP = 1e-10      # stop once q = g xi^2 / (gamma h) is this small
_S_FLOOR = math.log(1e-9)
_SIGMA = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}


def _check(gamma, dim):
    gamma = float(gamma)
    if not (math.isfinite(gamma) and gamma > 1.0):
        raise ValueError("gamma must be a finite number > 1")
    if dim not in (1, 2, 3):
        raise ValueError("dim must be 1, 2 or 3")
    return gamma, int(dim)


def _F_of_q(q, gamma, F):
    """Root in (0, 1) of the energy integral (6) written as a cubic in F.

    Safeguarded Newton iteration started from the neighbouring value ``F``.
    """
    a, c = 0.5 * gamma * q, 1.0 / (gamma - 1.0)
    lo, hi = 0.0, 1.0
    for _ in range(100):
        P = a * F * F * (F - 1.0) + c * (gamma * F - 1.0)
        if P > 0.0:
            hi = F
        else:
            lo = F
        Fn = F - P / (a * F * (3.0 * F - 2.0) + c * gamma)
        if not lo < Fn < hi:
            Fn = 0.5 * (lo + hi)
        if abs(Fn - F) <= 4e-16 * Fn:
            return Fn
        F = Fn
    return F


def _rhs(s, lg, lh, gamma, m, lam, F_guess):
    """Eqs. (4) with F from (6): returns (F, dF/ds, dln g/ds, dln h/ds)."""
    q = math.exp(lg + 2.0 * s - lh) / gamma
    F = _F_of_q(q, gamma, F_guess)
    W = F - 1.0
    den = W * W * q - 1.0
    if not den < -1e-10:
        raise NotImplementedError("Sedov ODE reached a sonic point: this "
                                  "(gamma, dim) is not a standard Sedov case")
    fp = (-lam * F * W * q + 2.0 * lam / gamma + m * F) / den
    dlg = -(fp + m * F) / W
    dlh = -2.0 * lam / W + gamma * dlg
    return F, fp - F, dlg, dlh


class _Table:
    """Tabulated reduced profiles on a uniform grid in s = ln(xi)."""

    def __init__(self, gamma, dim):
        self.gamma, self.dim = gamma, dim
        m, lam = dim - 1.0, -0.5 * dim
        s = 0.0
        y = (math.log((gamma + 1.0) / (gamma - 1.0)), math.log(2.0 / (gamma + 1.0)))
        F, dF, dlg, dlh = _rhs(s, *y, gamma, m, lam, 2.0 / (gamma + 1.0))
        ys, ds = [(F, *y)], [(dF, dlg, dlh)]
        # profiles are steepest just behind the shock (thin shell for gamma -> 1)
        h = min(_STEP, _STEP_RATE / max(abs(dF), abs(dlg), abs(dlh)))
        try:
            F, ys, ds, q = self._integrate(s, y, F, dlg, dlh, ys, ds, h, m, lam)
        except (OverflowError, ZeroDivisionError):
            q = math.inf
        if q > 1e-8 or abs(gamma * F - 1.0) > 1e-6:
            raise NotImplementedError(
                f"gamma={gamma}, dim={dim}: the centre is not in the standard "
                "Sedov regime (rho -> 0, P(0) > 0); only that case is "
                "implemented (dim=3 needs gamma < 7)")
        # store in ascending s
        self.s = -h * np.arange(len(ys) - 1, -1, -1, dtype=np.float64)
        self.y = np.array(ys[::-1], dtype=np.float64)
        self.dy = np.array(ds[::-1], dtype=np.float64)
        self.h = h
        self.s_c = float(self.s[0])
        # asymptotic centre solution below xi_c = exp(s_c)
        self.F_c, self.lg_c, self.lh_c = (float(v) for v in self.y[0])
        self.p_c = dim / (gamma - 1.0)          # g ~ xi^p_c
        self._integrals()

    def _integrate(self, s, y, F, dlg, dlh, ys, ds, h, m, lam):
        """Classical RK4 for (ln g, ln h) in s, inward from the shock."""
        gamma = self.gamma
        q_max = 1e3 * math.exp(y[0] - y[1]) / gamma
        while True:
            k1 = (dlg, dlh)
            F2, _, *k2 = _rhs(s - 0.5 * h, *(a - 0.5 * h * b for a, b in zip(y, k1)),
                              gamma, m, lam, F)
            F3, _, *k3 = _rhs(s - 0.5 * h, *(a - 0.5 * h * b for a, b in zip(y, k2)),
                              gamma, m, lam, F2)
            F4, _, *k4 = _rhs(s - h, *(a - h * b for a, b in zip(y, k3)),
                              gamma, m, lam, F3)
            y = tuple(a - h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                      for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4))
            s -= h
            F, dF, dlg, dlh = _rhs(s, *y, gamma, m, lam, F4)
            ys.append((F, *y))
            ds.append((dF, dlg, dlh))
            q = math.exp(y[0] + 2.0 * s - y[1]) / gamma
            if q > q_max:
                return F, ys, ds, q            # not the standard case
            if len(ys) % 2 == 1 and (q < _Q_STOP or s <= _S_FLOOR):
                return F, ys, ds, q            # (even number of intervals)

    def _integrals(self):
        gamma, d = self.gamma, self.dim
        xi = np.exp(self.s)
        F, g, hh = self.y[:, 0], np.exp(self.y[:, 1]), np.exp(self.y[:, 2])
        wts = np.ones_like(xi)
        wts[1:-1:2], wts[2:-1:2] = 4.0, 2.0
        wts *= self.h / 3.0                      # Simpson weights in s
        e_int = (0.5 * g * (F * xi) ** 2 + hh / (gamma - 1.0)) * xi ** d
        m_int = g * xi ** d
        xc, gc, hc, p = xi[0], g[0], hh[0], self.p_c
        e_tail = hc * xc ** d / (d * (gamma - 1.0)) \
            + 0.5 * gc * self.F_c ** 2 * xc ** (d + 2) / (p + d + 2)
        m_tail = gc * xc ** d / (p + d)
        self.energy_integral = float(np.dot(wts, e_int) + e_tail)
        self.mass_integral = float(np.dot(wts, m_int) + m_tail)   # exact: 1/d
        a = 2.0 / (d + 2.0)
        self.alpha = _SIGMA[d] * a * a * self.energy_integral
        self.beta = self.alpha ** (-1.0 / (d + 2.0))

    def reduced(self, xi):
        """(f, g, h) of (2) at reduced radii 0 <= xi <= 1 (array)."""
        xi = np.asarray(xi, dtype=np.float64)
        with np.errstate(divide="ignore"):
            s = np.log(xi)
        inner = s < self.s_c
        sc = np.clip(s, self.s_c, 0.0)
        u = (sc - self.s_c) / self.h
        k = np.minimum(np.floor(u).astype(np.int64), len(self.s) - 2)
        t = (u - k)[..., None]
        t2, t3 = t * t, t * t * t
        y = ((2 * t3 - 3 * t2 + 1) * self.y[k] + (t3 - 2 * t2 + t) * self.h * self.dy[k]
             + (-2 * t3 + 3 * t2) * self.y[k + 1] + (t3 - t2) * self.h * self.dy[k + 1])
        F, lg, lh = y[..., 0], y[..., 1], y[..., 2]
        # centre: F, h constant, g ~ xi^p_c (exact asymptotics of (4) as q -> 0)
        F = np.where(inner, self.F_c, F)
        lh = np.where(inner, self.lh_c, lh)
        with np.errstate(invalid="ignore"):
            lg = np.where(inner, self.lg_c + self.p_c * (s - self.s_c), lg)
        return F * xi, np.exp(lg), np.exp(lh)


@functools.lru_cache(maxsize=64)
def _table(gamma, dim):
    return _Table(gamma, dim)


def sedov_alpha(gamma, dim):
    """Energy-integral constant ``alpha`` of eq. (7): E = alpha rho0 R^(d+2)/t^2."""
    return _table(*_check(gamma, dim)).alpha


def sedov_beta(gamma, dim):
    """Constant ``beta`` in R(t) = beta (E t^2/rho0)^(1/(d+2)) (eqs. 1, 7)."""
    return _table(*_check(gamma, dim)).beta


def shock_radius(E, rho0, t, gamma, dim):
    """Shock radius R(t) of eq. (1) (array-friendly in ``t``)."""
    gamma, dim = _check(gamma, dim)
    t = np.asarray(t, dtype=np.float64)
    R = sedov_beta(gamma, dim) * (float(E) * t * t / float(rho0)) ** (1.0 / (dim + 2.0))
    return R if R.ndim else float(R)


def shock_speed(E, rho0, t, gamma, dim):
    """Shock speed dR/dt = 2/(d+2) R/t."""
    gamma, dim = _check(gamma, dim)
    t = np.asarray(t, dtype=np.float64)
    U = 2.0 / (dim + 2.0) * shock_radius(E, rho0, t, gamma, dim) / t
    return U if np.ndim(U) else float(U)


def sedov_reduced(xi, gamma, dim):
    """Dimensionless profiles (f, g, h) of eq. (2) at reduced radii ``xi = r/R``.

    ``v = Rdot f``, ``rho = rho0 g``, ``P = rho0 Rdot^2 h``; for ``xi > 1``
    the ambient values (0, 1, 0) are returned.
    """
    gamma, dim = _check(gamma, dim)
    xi = np.asarray(xi, dtype=np.float64)
    if np.any(xi < 0) or not np.all(np.isfinite(xi)):
        raise ValueError("xi must be finite and non-negative")
    inside = xi <= 1.0
    f, g, h = _table(gamma, dim).reduced(np.where(inside, xi, 1.0))
    return (np.where(inside, f, 0.0), np.where(inside, g, 1.0),
            np.where(inside, h, 0.0))


def sedov_profile(r, t, E, rho0, gamma, dim):
    """Density, radial velocity and pressure of the Sedov blast at radii ``r``.

    ``r`` is the distance from the explosion point (``|x|`` in planar
    geometry, where ``v_r`` is then the velocity away from ``x = 0``).
    Outside the shock the cold ambient state ``(rho0, 0, 0)`` is returned.
    """
    gamma, dim = _check(gamma, dim)
    E, rho0, t = float(E), float(rho0), float(t)
    if not (E > 0 and rho0 > 0 and t > 0):
        raise ValueError("E, rho0 and t must be positive")
    r = np.asarray(r, dtype=np.float64)
    R = shock_radius(E, rho0, t, gamma, dim)
    U = 2.0 / (dim + 2.0) * R / t
    f, g, h = sedov_reduced(r / R, gamma, dim)
    return rho0 * g, U * f, rho0 * U * U * h
