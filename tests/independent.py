"""An independent O(N^2) evaluation of the SPH equations of the README's 'Physics' table.

Everything is computed from the particles' positions, masses, entropies A (and velocities) alone: nothing is
taken from the engine, and nothing is imported from ``gpusph`` (not its kernel tables, not its shared physics
source). The formulas are written out here from the equations of Springel & Hernquist (2002) and Monaghan's
(1997) signal-velocity viscosity, as the README states them:

    kernel       W(r, h) = sigma_d / h^d w(r / h), support radius h, w = 1 - 6u^2 + 6u^3 (u < 1/2),
                 2 (1 - u)^3 (u < 1); sigma_d = 4/3, 40/(7 pi), 8/pi
    h            V_d h_i^d rho_i = N_ngb m_mean, V_d = 2, pi, 4 pi/3, solved per particle by bisection
    grad-h       f_i = 1 / (1 + h_i/(d rho_i) d rho_i/d h_i)
    EOS          P = A rho^gamma, c = sqrt(gamma P / rho)
    Balsara      |div v| / (|div v| + |curl v| + 1e-4 c / h), rho_i div v_i = sum_j m_j (v_j - v_i) . grad_i W_ij(h_i),
                 rho_i curl v_i = sum_j m_j (v_j - v_i) x grad_i W_ij(h_i)
    motion       dv_i/dt = -sum_j m_j [f_i P_i/rho_i^2 grad_i W_ij(h_i) + f_j P_j/rho_j^2 grad_i W_ij(h_j)
                 + Pi_ij grad_i W_bar_ij],  W_bar = (W(h_i) + W(h_j)) / 2
    viscosity    Pi_ij = -(alpha_ij/2)(c_i + c_j - 3 w_ij) w_ij / rho_bar_ij for w_ij < 0, w_ij = v_ij . r_ij / r_ij,
                 alpha_ij = alpha (B_i + B_j)/2 with the Balsara switch
    entropy      dA_i/dt = 1/2 (gamma - 1)/rho_i^(gamma - 1) sum_j m_j Pi_ij w_ij dW_bar/dr
    time step    dt = min_i 2 C h_i / v_sig,i,  v_sig,i = max(2 c_i, max_j c_i + c_j - 3 min(w_ij, 0)),
                 j over r_ij < max(h_i, h_j)
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

SIGMA = {1: 4.0 / 3.0, 2: 40.0 / (7.0 * math.pi), 3: 8.0 / math.pi}
UNIT_BALL = {1: 2.0, 2: math.pi, 3: 4.0 * math.pi / 3.0}
CUBIC_NEIGHBOURS = {1: 4.0, 2: 15.0, 3: 48.0}
BALSARA_EPSILON = 1e-4


def shape(u):
    """w(u) of the cubic spline with support 1: 2 (1 - u)_+^3 - 8 (1/2 - u)_+^3, i.e. 1 - 6u^2 + 6u^3 for u < 1/2
    and 2 (1 - u)^3 for 1/2 <= u < 1."""
    a = np.maximum(1.0 - u, 0.0)
    b = np.maximum(0.5 - u, 0.0)
    return 2.0 * a * a * a - 8.0 * b * b * b


def shape_slope(u):
    """w'(u) = -6 (1 - u)_+^2 + 24 (1/2 - u)_+^2."""
    a = np.maximum(1.0 - u, 0.0)
    b = np.maximum(0.5 - u, 0.0)
    return -6.0 * a * a + 24.0 * b * b


def kernel(r, h, dim):
    return SIGMA[dim] / h ** dim * shape(r / h)


def kernel_dr(r, h, dim):
    """dW/dr."""
    return SIGMA[dim] / h ** (dim + 1) * shape_slope(r / h)


def kernel_dh(r, h, dim):
    """dW/dh = -sigma/h^(d+1) (d w(u) + u w'(u))."""
    u = r / h
    return -SIGMA[dim] / h ** (dim + 1) * (dim * shape(u) + u * shape_slope(u))


def separations(pos, dim, box=None, periodic=(False, False, False)):
    """d_ij = x_i - x_j, nearest periodic image on periodic axes; (N, N, 3)."""
    pos = np.asarray(pos, dtype=np.float64)
    d = pos[:, None, :] - pos[None, :, :]
    for axis in range(dim):
        if periodic[axis]:
            d[..., axis] -= box[axis] * np.round(d[..., axis] / box[axis])
    return d


def density_sum(r, mass, h, dim):
    """rho_i(h_i) = sum_j m_j W(r_ij, h_i), and d rho_i / d h_i."""
    hh = h[:, None]
    return (mass[None, :] * kernel(r, hh, dim)).sum(axis=1), (mass[None, :] * kernel_dh(r, hh, dim)).sum(axis=1)


def solve_h(r, mass, dim, n_ngb, h_hi, iterations=56):
    """h_i with V_d h_i^d rho_i(h_i) = n_ngb * mean(m), by bisection on [0, h_hi] for every particle at once.
    V_d h^d rho(h) = V_d sigma_d sum_j m_j w(r_ij / h) grows monotonically with h."""
    target = n_ngb * float(np.mean(mass))
    lo = np.zeros(len(mass))
    hi = np.full(len(mass), float(h_hi))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        enclosed = UNIT_BALL[dim] * SIGMA[dim] * (mass[None, :] * shape(r / mid[:, None])).sum(axis=1)
        below = enclosed < target
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi)


@dataclass
class Evaluation:
    h: np.ndarray
    rho: np.ndarray
    drho_dh: np.ndarray
    grad_h: np.ndarray
    pressure: np.ndarray
    c_sound: np.ndarray
    div_v: np.ndarray
    curl_v: np.ndarray
    balsara: np.ndarray
    accel: np.ndarray
    dentropy_dt: np.ndarray
    dt_local: np.ndarray
    v_signal: np.ndarray

    @property
    def dt(self) -> float:
        return float(self.dt_local.min())


def evaluate(pos, vel, mass, entropy, dim, gamma, box=None, periodic=(False, False, False), n_ngb=None,
             alpha=1.0, balsara=False, viscosity=True, courant=0.15, alpha_particles=None, approach_fraction=1.0,
             h=None):
    """The state derived from (pos, vel, mass, A) by the SPH equations above.

    ``alpha_particles``: per-particle alpha (a time-dependent viscosity), alpha_ij their mean;
    ``approach_fraction``: the viscosity sees this fraction of every pair's approach speed w_ij (its heating
    keeps the raw w_ij) -- what a linear flow leaves under a reconstruction with that residual; ``h``: skip the
    h solve and use these."""
    pos, vel = np.asarray(pos, float), np.asarray(vel, float)
    mass, entropy = np.asarray(mass, float), np.asarray(entropy, float)
    n_ngb = CUBIC_NEIGHBOURS[dim] if n_ngb is None else n_ngb
    d = separations(pos, dim, box, periodic)
    r = np.linalg.norm(d, axis=-1)
    if h is None:
        reach = 0.5 * min(box[a] for a in range(dim) if periodic[a]) if any(periodic[:dim]) else \
            2.0 * float(np.ptp(pos[:, :dim], axis=0).max()) + 1.0
        h = solve_h(r, mass, dim, n_ngb, reach)
    rho, drho_dh = density_sum(r, mass, h, dim)
    grad_h = 1.0 / (1.0 + h / (dim * rho) * drho_dh)
    pressure = entropy * rho ** gamma
    c = np.sqrt(gamma * pressure / rho)

    off = ~np.eye(len(mass), dtype=bool)
    r_safe = np.where(off, r, 1e30)  # no self-pair (beyond every support)
    unit = d / np.where(off, r, 1.0)[..., None]
    dw_i = kernel_dr(r_safe, h[:, None], dim)  # dW/dr (r_ij, h_i)
    dw_j = kernel_dr(r_safe, h[None, :], dim)  # dW/dr (r_ij, h_j)
    grad_w_i = dw_i[..., None] * unit  # grad_i W_ij(h_i)
    dv = vel[None, :, :] - vel[:, None, :]  # v_j - v_i
    div_v = np.sum(mass[None, :, None] * dv * grad_w_i, axis=(1, 2)) / rho
    curl = np.sum(mass[None, :, None] * np.cross(dv, grad_w_i), axis=1) / rho[:, None]
    curl_v = np.linalg.norm(curl, axis=-1)
    switch = np.abs(div_v) / (np.abs(div_v) + curl_v + BALSARA_EPSILON * c / h)

    w = -np.sum(dv * unit, axis=-1)  # w_ij = (v_i - v_j) . r_ij / r
    w = np.where(off, w, 0.0)
    pair = (grad_h * pressure / rho ** 2)[:, None] * dw_i + (grad_h * pressure / rho ** 2)[None, :] * dw_j
    dw_mean = 0.5 * (dw_i + dw_j)
    heating = np.zeros(len(mass))
    if viscosity:
        a = np.full(len(mass), float(alpha)) if alpha_particles is None else np.asarray(alpha_particles, float)
        a_ij = 0.5 * (a[:, None] + a[None, :])
        if balsara:
            a_ij = a_ij * 0.5 * (switch[:, None] + switch[None, :])
        w_visc = approach_fraction * w
        rho_mean = 0.5 * (rho[:, None] + rho[None, :])
        pi = np.where(w_visc < 0, -0.5 * a_ij * (c[:, None] + c[None, :] - 3.0 * w_visc) * w_visc / rho_mean, 0.0)
        pair = pair + pi * dw_mean
        heating = 0.5 * np.sum(mass[None, :] * pi * w * dw_mean, axis=1)
    accel = -np.sum((mass[None, :] * pair)[..., None] * unit, axis=1)
    dentropy_dt = (gamma - 1.0) / rho ** (gamma - 1.0) * heating

    neighbours = off & (r < np.maximum(h[:, None], h[None, :]))
    pair_signal = np.where(neighbours, c[:, None] + c[None, :] - 3.0 * np.minimum(w, 0.0), 0.0)
    v_signal = np.maximum(2.0 * c, pair_signal.max(axis=1))
    dt_local = 2.0 * courant * h / v_signal
    return Evaluation(h=h, rho=rho, drho_dh=drho_dh, grad_h=grad_h, pressure=pressure, c_sound=c, div_v=div_v,
                      curl_v=curl_v, balsara=switch, accel=accel, dentropy_dt=dentropy_dt, dt_local=dt_local,
                      v_signal=v_signal)


def engine_rate(data):
    """The engine's d(thermal variable)/dt from sim.particles() (dA/dt for the entropy formulations)."""
    return data["thermal_rate"]


def read_diagnostics(path):
    """A run's diagnostics.csv (README: one row per step, step,time,dt,E_kin,E_int,E_tot,px,py,pz,mass,h_max),
    as columns of floats."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {key: [float(row[key]) for row in rows] for key in rows[0]}
