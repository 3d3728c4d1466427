"""Exact Riemann solver for the 1D Euler equations of an ideal gas.

Used as the reference solution for shock-tube tests (Sod and friends).
The method follows E. F. Toro, *Riemann Solvers and Numerical Methods for
Fluid Dynamics* (3rd ed., Springer 2009), chapter 4.  Equation numbers below
refer to that chapter:

* pressure function ``f(p) = f_L(p) + f_R(p) + (u_R - u_L)`` whose root is
  the star pressure p* -- eqs. (4.5)-(4.8); star velocity u* -- eq. (4.9);
* pressure positivity (no-vacuum) condition -- eq. (4.40);
* Newton-Raphson iteration and its relative-change stopping rule --
  eqs. (4.44)-(4.45), with the initial guesses of eqs. (4.46)-(4.48)
  (PVRS, two-rarefaction, two-shock);
* left wave: shock density and speed (4.50), (4.52); rarefaction density,
  star sound speed, head/tail speeds and fan state (4.53)-(4.56);
* right wave: shock density and speed (4.57), (4.59); rarefaction density,
  star sound speed, head/tail speeds and fan state (4.60)-(4.63).

Everything is float64; sampling is vectorised over the positions.
"""

import math

import numpy as np

__all__ = ["star_state", "star_densities", "sample", "wave_positions"]

_TOL = 1e-12  # relative change in p* at which Newton stops (eq. 4.45)
_MAX_ITER = 200


def _check(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma):
    """Convert to float64 and reject unphysical input."""
    vals = [float(v) for v in (rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)]
    if not all(np.isfinite(vals)):
        raise ValueError("Riemann data must be finite")
    rho_l, u_l, p_l, rho_r, u_r, p_r, gamma = vals
    if rho_l <= 0 or rho_r <= 0 or p_l <= 0 or p_r <= 0:
        raise ValueError("densities and pressures must be positive")
    if gamma <= 1:
        raise ValueError("gamma must be > 1")
    return rho_l, u_l, p_l, rho_r, u_r, p_r, gamma


def _f_k(p, rho_k, p_k, c_k, gamma):
    """One-sided pressure function f_K and its derivative (eqs. 4.6-4.8)."""
    if p > p_k:  # shock
        a_k = 2.0 / ((gamma + 1.0) * rho_k)
        b_k = (gamma - 1.0) / (gamma + 1.0) * p_k
        q = math.sqrt(a_k / (b_k + p))
        return (p - p_k) * q, q * (1.0 - 0.5 * (p - p_k) / (b_k + p))
    # rarefaction
    ratio = p / p_k
    f = 2.0 * c_k / (gamma - 1.0) * (ratio ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)
    df = ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (rho_k * c_k)
    return f, df


def _initial_guess(rho_l, u_l, p_l, c_l, rho_r, u_r, p_r, c_r, gamma):
    """Adaptive p* guess: PVRS, else two-rarefaction or two-shock (4.46-4.48)."""
    p_pv = 0.5 * (p_l + p_r) - 0.125 * (u_r - u_l) * (rho_l + rho_r) * (c_l + c_r)
    p_pv = max(p_pv, 0.0)
    p_min, p_max = min(p_l, p_r), max(p_l, p_r)
    if p_max / p_min <= 2.0 and p_min <= p_pv <= p_max:
        return p_pv
    if p_pv < p_min:  # two rarefactions expected: exact for that case (4.46)
        z = (gamma - 1.0) / (2.0 * gamma)
        num = c_l + c_r - 0.5 * (gamma - 1.0) * (u_r - u_l)
        den = c_l / p_l**z + c_r / p_r**z
        return (num / den) ** (1.0 / z)
    # two shocks (4.48) seeded with the PVRS value
    g_l = math.sqrt(2.0 / ((gamma + 1.0) * rho_l) / ((gamma - 1.0) / (gamma + 1.0) * p_l + p_pv))
    g_r = math.sqrt(2.0 / ((gamma + 1.0) * rho_r) / ((gamma - 1.0) / (gamma + 1.0) * p_r + p_pv))
    return (g_l * p_l + g_r * p_r - (u_r - u_l)) / (g_l + g_r)


def star_state(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma):
    """Return ``(p_star, u_star)`` of the Riemann problem.

    p* is found by Newton-Raphson on the pressure function to a relative
    change below 1e-12.  Raises ``ValueError`` when the data generate vacuum,
    i.e. when the pressure positivity condition (4.40)
    ``2 (c_L + c_R) / (gamma - 1) > u_R - u_L`` is violated.
    """
    rho_l, u_l, p_l, rho_r, u_r, p_r, gamma = _check(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)
    c_l = math.sqrt(gamma * p_l / rho_l)
    c_r = math.sqrt(gamma * p_r / rho_r)
    du = u_r - u_l
    du_crit = 2.0 * (c_l + c_r) / (gamma - 1.0)
    if du_crit <= du:
        raise ValueError(
            "Riemann data generate vacuum: pressure positivity condition "
            f"2(c_L + c_R)/(gamma - 1) = {du_crit:.6g} > u_R - u_L = {du:.6g} "
            "is violated (Toro eq. 4.40)"
        )

    p = _initial_guess(rho_l, u_l, p_l, c_l, rho_r, u_r, p_r, c_r, gamma)
    p = max(p, 1e-14 * min(p_l, p_r))
    for _ in range(_MAX_ITER):
        f_l, df_l = _f_k(p, rho_l, p_l, c_l, gamma)
        f_r, df_r = _f_k(p, rho_r, p_r, c_r, gamma)
        p_new = p - (f_l + f_r + du) / (df_l + df_r)
        if p_new <= 0.0:  # keep the iterate positive (f is monotone, p* > 0)
            p_new = 0.5 * p
        change = 2.0 * abs(p_new - p) / (p_new + p)
        p = p_new
        if change < _TOL:
            break
    else:
        raise RuntimeError(f"Newton iteration for p* did not converge (last change {change:.3g})")

    f_l, _ = _f_k(p, rho_l, p_l, c_l, gamma)
    f_r, _ = _f_k(p, rho_r, p_r, c_r, gamma)
    u = 0.5 * (u_l + u_r) + 0.5 * (f_r - f_l)
    return p, u


def _star_density(p_star, rho_k, p_k, gamma):
    """Density behind a shock (4.50/4.57) or a rarefaction (4.53/4.60)."""
    ratio = p_star / p_k
    if ratio > 1.0:
        g = (gamma - 1.0) / (gamma + 1.0)
        return rho_k * (ratio + g) / (g * ratio + 1.0)
    return rho_k * ratio ** (1.0 / gamma)


def star_densities(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma):
    """Return ``(rho_star_l, rho_star_r)``, the densities either side of the contact."""
    p_star, _ = star_state(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)
    return (_star_density(p_star, float(rho_l), float(p_l), float(gamma)),
            _star_density(p_star, float(rho_r), float(p_r), float(gamma)))


def _wave_speeds(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma):
    """Star state plus the speeds of all waves; shared by sampling and positions."""
    p_s, u_s = star_state(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)
    rho_l, u_l, p_l, rho_r, u_r, p_r, gamma = _check(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)
    c_l = math.sqrt(gamma * p_l / rho_l)
    c_r = math.sqrt(gamma * p_r / rho_r)
    z = (gamma - 1.0) / (2.0 * gamma)
    g1 = (gamma + 1.0) / (2.0 * gamma)
    w = dict(p_star=p_s, u_star=u_s, c_l=c_l, c_r=c_r,
             rho_star_l=_star_density(p_s, rho_l, p_l, gamma),
             rho_star_r=_star_density(p_s, rho_r, p_r, gamma))
    if p_s > p_l:  # left shock (4.52)
        w["left_shock"] = u_l - c_l * math.sqrt(g1 * p_s / p_l + z)
    else:  # left rarefaction (4.54)-(4.55)
        w["left_head"] = u_l - c_l
        w["left_tail"] = u_s - c_l * (p_s / p_l) ** z
    if p_s > p_r:  # right shock (4.59)
        w["right_shock"] = u_r + c_r * math.sqrt(g1 * p_s / p_r + z)
    else:  # right rarefaction (4.61)-(4.62)
        w["right_head"] = u_r + c_r
        w["right_tail"] = u_s + c_r * (p_s / p_r) ** z
    return w


def wave_positions(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma, t, x0=0.0):
    """Positions at time t of the waves, as a dict.

    Keys: ``contact``; ``left_shock`` or ``left_head``/``left_tail``;
    ``right_shock`` or ``right_head``/``right_tail``.
    """
    w = _wave_speeds(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)
    keys = ("left_shock", "left_head", "left_tail", "right_shock", "right_head", "right_tail")
    pos = {k: float(x0) + w[k] * float(t) for k in keys if k in w}
    pos["contact"] = float(x0) + w["u_star"] * float(t)
    return pos


def sample(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma, x, t, x0=0.0):
    """Exact solution ``(rho, u, p)`` at positions ``x`` and time ``t``.

    The discontinuity sits at ``x0`` at t = 0.  For t == 0 the initial state
    is returned (left state for x < x0, right state otherwise).  The solution
    is self-similar in s = (x - x0)/t and is sampled wave by wave.
    """
    x = np.asarray(x, dtype=np.float64)
    t = float(t)
    x0 = float(x0)
    if t < 0.0:
        raise ValueError("t must be >= 0")
    w = _wave_speeds(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)
    rho_l, u_l, p_l, rho_r, u_r, p_r, gamma = _check(rho_l, u_l, p_l, rho_r, u_r, p_r, gamma)

    rho = np.empty_like(x)
    u = np.empty_like(x)
    p = np.empty_like(x)
    if t == 0.0:
        left = x < x0
        rho[...] = np.where(left, rho_l, rho_r)
        u[...] = np.where(left, u_l, u_r)
        p[...] = np.where(left, p_l, p_r)
        return rho, u, p

    s = (x - x0) / t
    p_s, u_s, c_l, c_r = w["p_star"], w["u_star"], w["c_l"], w["c_r"]
    g = (gamma - 1.0) / (gamma + 1.0)
    e_rho, e_p = 2.0 / (gamma - 1.0), 2.0 * gamma / (gamma - 1.0)

    # Start from the star states on either side of the contact.
    left_of_contact = s <= u_s
    rho[...] = np.where(left_of_contact, w["rho_star_l"], w["rho_star_r"])
    u[...] = u_s
    p[...] = p_s

    # Left wave.
    if "left_shock" in w:
        undisturbed = s < w["left_shock"]
    else:
        undisturbed = s < w["left_head"]
        fan = left_of_contact & ~undisturbed & (s < w["left_tail"])
        b = 2.0 / (gamma + 1.0) + g / c_l * (u_l - s[fan])  # (4.56)
        rho[fan] = rho_l * b**e_rho
        u[fan] = 2.0 / (gamma + 1.0) * (c_l + 0.5 * (gamma - 1.0) * u_l + s[fan])
        p[fan] = p_l * b**e_p
    rho[undisturbed], u[undisturbed], p[undisturbed] = rho_l, u_l, p_l

    # Right wave.
    if "right_shock" in w:
        undisturbed = s > w["right_shock"]
    else:
        undisturbed = s > w["right_head"]
        fan = ~left_of_contact & ~undisturbed & (s > w["right_tail"])
        b = 2.0 / (gamma + 1.0) - g / c_r * (u_r - s[fan])  # (4.63)
        rho[fan] = rho_r * b**e_rho
        u[fan] = 2.0 / (gamma + 1.0) * (-c_r + 0.5 * (gamma - 1.0) * u_r + s[fan])
        p[fan] = p_r * b**e_p
    rho[undisturbed], u[undisturbed], p[undisturbed] = rho_r, u_r, p_r
    return rho, u, p
