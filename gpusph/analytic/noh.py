r"""Exact solution of the Noh (1987) implosion problem.

W. F. Noh, "Errors for calculations of strong shocks using an artificial
viscosity and an artificial heat flux", J. Comput. Phys. 72, 78-120 (1987).

A cold (``P0 = 0``) ideal gas of uniform density ``rho0`` streams with speed
``v0`` towards the origin (plane ``x = 0`` for ``dim = 1``, axis for
``dim = 2``, point for ``dim = 3``).  An infinitely strong shock is born at the
centre at ``t = 0`` and moves outwards at constant speed, leaving gas at rest
behind it.  With ``m = dim - 1`` and ``r`` the distance to the centre:

Pre-shock (``r > r_s(t)``): the cold gas moves ballistically, ``v = -v0``,
``P = 0``.  The material now at ``r`` started at ``r + v0 t``, so mass
conservation of the converging shells (area ``~ r**m``) gives::

    rho1(r, t) = rho0 (1 + v0 t / r)**m.                                      (1)

Shock: with ``u_s`` the shock speed and the post-shock gas at rest, the
Rankine--Hugoniot conditions (P1 = 0, e1 = 0) read::

    mass      rho1 (u_s + v0)      = rho2 u_s                                  (2a)
    momentum  rho1 (u_s + v0) v0   = P2                                        (2b)
    energy    e2 = P2 (1/rho1 - 1/rho2) / 2 = v0**2 / 2                        (2c)

(2c) says all the kinetic energy of the inflow is thermalised.  With
``P2 = (gamma-1) rho2 e2`` and (2a, 2b), ``P2 = rho2 u_s v0``, hence::

    u_s  = (gamma - 1) v0 / 2,            r_s = u_s t                          (3)
    rho2 / rho1 = (u_s + v0)/u_s = (gamma + 1)/(gamma - 1)                     (4)
    rho2 = rho0 ((gamma + 1)/(gamma - 1))**dim,  using (1) at r = r_s          (5)
    v2 = 0,   P2 = (gamma - 1) rho2 v0**2 / 2.                                 (6)

For gamma = 5/3: ``u_s = v0/3``; ``rho2 = 4, 16, 64 rho0`` and
``P2 = 4/3, 16/3, 64/3 rho0 v0**2`` for ``dim = 1, 2, 3`` (Noh 1987).
"""

import numpy as np

__all__ = ["noh_shock_speed", "noh_shock_radius", "noh_post_shock", "noh_solution"]


def _check(gamma, dim, rho0, v0):
    gamma, rho0, v0 = float(gamma), float(rho0), float(v0)
    if not (np.isfinite(gamma) and gamma > 1.0):
        raise ValueError("gamma must be a finite number > 1")
    if dim not in (1, 2, 3):
        raise ValueError("dim must be 1, 2 or 3")
    if not (rho0 > 0.0 and v0 > 0.0):
        raise ValueError("rho0 and v0 must be positive")
    return gamma, int(dim), rho0, v0


def noh_shock_speed(gamma=5.0 / 3.0, v0=1.0):
    """Shock speed ``u_s = (gamma - 1) v0 / 2`` (eq. 3)."""
    gamma, _, _, v0 = _check(gamma, 1, 1.0, v0)
    return 0.5 * (gamma - 1.0) * v0


def noh_shock_radius(t, gamma=5.0 / 3.0, v0=1.0):
    """Shock position ``r_s = u_s t`` (eq. 3)."""
    return noh_shock_speed(gamma, v0) * np.asarray(t, dtype=np.float64)


def noh_post_shock(gamma=5.0 / 3.0, dim=3, rho0=1.0, v0=1.0):
    """Post-shock state ``(rho2, v2, P2)`` of eqs. (5)-(6)."""
    gamma, dim, rho0, v0 = _check(gamma, dim, rho0, v0)
    rho2 = rho0 * ((gamma + 1.0) / (gamma - 1.0)) ** dim
    return rho2, 0.0, 0.5 * (gamma - 1.0) * rho2 * v0 * v0


def noh_solution(r, t, gamma=5.0 / 3.0, dim=3, rho0=1.0, v0=1.0):
    """Density, radial velocity and pressure of the Noh problem at radii ``r``.

    ``r >= 0`` is the distance to the centre (``|x|`` for ``dim = 1``; the
    radial velocity is then the component pointing away from ``x = 0``).
    Points with ``r <= r_s(t)`` are in the shocked, resting gas.  At ``t = 0``
    the initial state ``(rho0, -v0, 0)`` is returned.
    """
    gamma, dim, rho0, v0 = _check(gamma, dim, rho0, v0)
    t = float(t)
    if t < 0.0:
        raise ValueError("t must be >= 0")
    r = np.asarray(r, dtype=np.float64)
    if np.any(r < 0.0):
        raise ValueError("radii must be non-negative")
    rho2, _, p2 = noh_post_shock(gamma, dim, rho0, v0)
    if t == 0.0:
        return (np.full_like(r, rho0), np.full_like(r, -v0), np.zeros_like(r))
    shocked = r <= noh_shock_speed(gamma, v0) * t
    r_safe = np.where(shocked, 1.0, r)          # no division by 0 inside
    rho = np.where(shocked, rho2, rho0 * (1.0 + v0 * t / r_safe) ** (dim - 1))
    v = np.where(shocked, 0.0, -v0)
    p = np.where(shocked, p2, 0.0)
    return rho, v, p
