r"""Gresho--Chan vortex: a stationary, rotating 2D flow in exact equilibrium.

P. M. Gresho and S. T. Chan, "On the theory of semi-implicit projection
methods for viscous incompressible flow and its implementation via a finite
element method that also introduces a nearly consistent mass matrix",
Int. J. Numer. Meth. Fluids 11, 621-659 (1990); used as a compressible test
(uniform density, ``P0 = 5``) by Liska & Wendroff, SIAM J. Sci. Comput. 25,
995-1017 (2003), and Springel, MNRAS 401, 791 (2010).

With uniform density ``rho = 1`` the azimuthal velocity is::

    v_phi(r) = 5 r          for        r < 0.2
             = 2 - 5 r      for 0.2 <= r < 0.4                                 (1)
             = 0            for 0.4 <= r

and the pressure follows from the radial balance ``dP/dr = rho v_phi**2 / r``
integrated from the centre with ``P(0) = P0``::

    P(r) = P0 + 12.5 r**2                                  r < 0.2
         = P0 + 12.5 r**2 + 4 - 20 r + 4 ln(5 r)     0.2 <= r < 0.4             (2)
         = P0 - 2 + 4 ln 2                           0.4 <= r

(continuous at r = 0.2 and 0.4).  The standard choice is ``P0 = 5``.
"""

import numpy as np

__all__ = ["gresho_velocity", "gresho_pressure", "gresho_l1", "azimuthal_velocity"]


def gresho_velocity(r):
    """Azimuthal velocity ``v_phi(r)`` of eq. (1)."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < 0.2, 5.0 * r, np.where(r < 0.4, 2.0 - 5.0 * r, 0.0))


def gresho_pressure(r, p0=5.0):
    """Pressure ``P(r)`` of eq. (2) for ``rho = 1``; ``p0`` is the central value."""
    r = np.asarray(r, dtype=np.float64)
    p0 = float(p0)
    rm = np.clip(r, 0.2, 0.4)                    # keep log finite where unused
    middle = p0 + 12.5 * rm * rm + 4.0 - 20.0 * rm + 4.0 * np.log(5.0 * rm)
    return np.where(r < 0.2, p0 + 12.5 * r * r,
                    np.where(r < 0.4, middle, p0 - 2.0 + 4.0 * np.log(2.0)))


def azimuthal_velocity(x, y, vx, vy, center=(0.0, 0.0)):
    """Radius and azimuthal velocity of particles around ``center``.

    Returns ``(r, v_phi)`` with ``v_phi = (dx vy - dy vx) / r`` (0 at ``r = 0``).
    """
    dx = np.asarray(x, dtype=np.float64) - float(center[0])
    dy = np.asarray(y, dtype=np.float64) - float(center[1])
    r = np.hypot(dx, dy)
    cross = dx * np.asarray(vy, dtype=np.float64) - dy * np.asarray(vx, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        vphi = np.where(r > 0.0, cross / np.where(r > 0.0, r, 1.0), 0.0)
    return r, vphi


def gresho_l1(r, v_phi, r_min=0.02, r_max=0.6):
    """Mean ``|v_phi - v_phi_exact(r)|`` over the particles with ``r_min < r < r_max``."""
    r = np.asarray(r, dtype=np.float64)
    v_phi = np.asarray(v_phi, dtype=np.float64)
    if r.shape != v_phi.shape:
        raise ValueError("r and v_phi must have the same shape")
    sel = (r > r_min) & (r < r_max)
    if not np.any(sel):
        raise ValueError("no particles with r_min < r < r_max")
    return float(np.mean(np.abs(v_phi[sel] - gresho_velocity(r[sel]))))
