"""Sedov--Taylor point explosion in a periodic unit box (2D cylindrical, 3D spherical), gamma = 5/3.

A uniform gas (rho = 1, cold background pressure ``p_background`` = 1e-6) at rest on [-1/2, 1/2)^d; the energy
E = 1 is deposited as thermal energy in the particles within one smoothing length h_c of the origin, where h_c
is the smoothing length the engine's constraint V_d h^d rho = N_ngb m gives at the origin. Particle i there
gets the share E_i = E W(r_i, h_c) / sum_j W(r_j, h_c) (the kernel weighting of SWIFT's and GADGET's Sedov
set-ups) as specific energy u_i = E_i / m_i. The code's variable is the entropy A = P / rho^gamma =
(gamma - 1) u / rho^(gamma - 1), so u has to be converted with the particle's SPH density: the scene solves
the same constraint on the host for the heated particles (brute force, NumPy, the engine's cubic spline) and
uses that density, so the initial thermal energy of the run is E plus the background to the h tolerance
(1e-5) rather than to the glass's density scatter about 1. (The scene's default formulation, ``energy``,
evolves u itself: the engine turns A back into u with the same density.)

Initial conditions: a relaxed periodic glass tile (``ic=glass``, default; ``gpusph.scenes.glass``) repeated
over the box, or a cubic lattice (``ic=lattice``). The reference is the similarity solution
(``gpusph.analytic.sedov``), R(t) = beta (E t^2 / rho)^(1/(d+2)), beta = 1.15167 (3D), 1.15379 (2D).

Metrics (``compare``):

* ``shock_radius``: the radius of the peak of the binned density profile (mean particle density in radial
  shells of width ``bin_width``, the peak refined by a parabola through the largest bin and its two
  neighbours); ``shock_radius_exact`` = R(t) and ``shock_radius_error`` = shock_radius / R(t) - 1. SPH
  smooths the jump over ~ h, so the peak sits a fraction of a post-shock smoothing length behind R(t).
* ``density_peak``: the largest binned density (the exact jump is (gamma + 1)/(gamma - 1) = 4).
* ``energy_error``: sum m (v^2/2 + u) from the particle data, relative to the initial total energy (the
  deposited E plus the background's thermal energy), i.e. the same quantity as the run's energy error.
* ``L1_density``: particle-mean |rho_i - rho_exact(r_i)| over r_i < 1.25 R(t) (ambient density 1).
"""

from __future__ import annotations

import functools

import numpy as np

from ..analytic import sedov as sedov_solution
from ..errors import UserError
from ..grid import Domain
from ..physics import kernels
from ..host import host_physics
from ..simulation import Parameters, Particles
from .base import Setup
from .common import check_dim, radial_profile, smoothing_length_guess, uniform_positions

NAME = "sedov"
DESCRIPTION = ("Sedov-Taylor point explosion (E = 1 into the central particles, kernel-weighted) in a periodic unit "
               "box, rho = 1, gamma = 5/3 (t_end = 0.05)")
RESOLUTION_HELP = "particles per unit length of the box (default 32 in 3D, 128 in 2D)"
DIMS = (3, 2)
DEFAULT_N = {3: 32, 2: 128}
SETTINGS = {"energy": 1.0, "rho": 1.0, "p_background": 1e-6, "ic": "glass", "glass_tile": 0, "bin_width": 0.0}
# courant 0.075, half the engine's default: the run's total energy error scales as C^2 (docs/results.md,
# "Taylor-Sedov comparison of formulations")
# individual time steps: as accurate as the global step on the shock radius at a fraction of the particle updates
# (measured: docs/results.md, "Individual time steps"); with them the energy formulation (grad-h, u integrated)
# conserves the total energy better than the entropy formulation, at the same shock radius (docs/results.md,
# "The formulation with individual steps")
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0, "courant": 0.075, "time_steps": "individual", "formulation": "energy"}
GLASS_TILE = {2: 16, 3: 8}  # glass_tile = 0: these (particles per side of the periodic glass tile)


@functools.lru_cache(maxsize=None)
def _kernel_shape_table(dim: int, kernel: str) -> np.ndarray:
    """sigma_d w(u) on 20001 points of [0, 1] from the shared source (linear interpolation: ~1e-9 relative)."""
    u = np.linspace(0.0, 1.0, 20001)
    return np.vectorize(host_physics(dim, kernel).kernel_value)(u, 1.0)


def kernel_table(r: np.ndarray, h, dim: int, kernel: str = "cubic") -> np.ndarray:
    """W(r, h) on arrays: the engine's kernel (the cubic spline exactly, other shapes tabulated).

    The cubic spline is written out in NumPy rather than taken from the shared source's ``kernel_value``
    through ``np.vectorize``: that one is a scalar function (over a hundred times slower on the bisection's
    arrays) and forms u = r (1/h) and sigma (1/h)^d, which differ from r / h and sigma / h^d in the last bits,
    so it would change the deposit's initial conditions by round-off."""
    u = r / h
    if kernel == "cubic":
        w = np.where(u < 0.5, 1.0 + 6.0 * u * u * (u - 1.0), np.where(u < 1.0, 2.0 * (1.0 - u) ** 3, 0.0))
        return kernels.CUBIC_SPLINE_NORM[dim] / h ** dim * w
    table = _kernel_shape_table(dim, kernel)
    return np.interp(u, np.linspace(0.0, 1.0, len(table)), table, right=0.0) / h ** dim


def host_smoothing(points: np.ndarray, pos: np.ndarray, mass: np.ndarray, m_sph: float, dim: int,
                   box: float | None, kernel: str = "cubic") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(h, rho, distances) at ``points`` from the engine's constraint V_d h^d rho(h) = m_sph, rho = sum m W.

    Brute force over all particles ``pos`` (periodic nearest images with period ``box`` on every axis, or
    open when ``box`` is None), bisection to a relative 1e-12 (the engine stops at 1e-5). Meant for a
    few hundred points."""
    d = points[:, None, :dim] - pos[None, :, :dim]
    if box is not None:
        d -= box * np.round(d / box)
    r = np.sqrt(np.sum(d * d, axis=-1))
    volume = kernels.UNIT_BALL_VOLUME[dim]

    def excess(h):
        rho = np.sum(mass[None, :] * kernel_table(r, h[:, None], dim, kernel), axis=1)
        return volume * h ** dim * rho - m_sph, rho

    # bracket: the nearest particle sets a lower bound, the m_sph-th mass shell an upper one
    lo = np.full(len(points), 1e-12)
    hi = np.sort(r, axis=1)[:, min(r.shape[1] - 1, int(4 * m_sph / mass.min()) + 2)] * 2.0 + 1e-12
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        f, _ = excess(mid)
        lo, hi = np.where(f < 0, mid, lo), np.where(f < 0, hi, mid)
        if np.all(hi - lo < 1e-12 * hi):
            break
    h = 0.5 * (lo + hi)
    return h, excess(h)[1], r


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    if not (s["energy"] > 0 and s["rho"] > 0 and s["p_background"] > 0):
        raise UserError("sedov: energy, rho and p_background must be positive")
    if n < 8:
        raise UserError("sedov: --n must be at least 8")
    gamma, E, rho0 = parameters.gamma, s["energy"], s["rho"]
    pos = uniform_positions(NAME, dim, n, s["ic"], s["glass_tile"] or GLASS_TILE[dim])
    n_total = len(pos)
    mass = np.full(n_total, rho0 / n_total)
    n_ngb, mean_mass = parameters.neighbour_number(dim), float(np.mean(mass))
    m_sph = n_ngb * mean_mass

    # the deposit: h_c at the origin, kernel weights of the particles within it, their SPH densities
    radius = np.sqrt(np.sum(pos[:, :dim] ** 2, axis=1))
    h_guess = smoothing_length_guess(n_ngb, mean_mass, rho0, dim)
    near = np.flatnonzero(radius < 4.0 * h_guess)  # holds every neighbour of the heated particles
    h_c, _, _ = host_smoothing(np.zeros((1, 3)), pos[near], mass[near], m_sph, dim, 1.0, parameters.kernel)
    h_c = float(h_c[0])
    hot = np.flatnonzero(radius < h_c)
    weights = kernel_table(radius[hot], h_c, dim, parameters.kernel)
    _, rho_hot, _ = host_smoothing(pos[hot], pos[near], mass[near], m_sph, dim, 1.0, parameters.kernel)
    u_hot = E * weights / np.sum(weights) / mass[hot]

    phys = host_physics(dim)
    entropy = np.full(n_total, phys.entropy_from_pressure(s["p_background"], rho0, gamma))
    entropy[hot] += (gamma - 1.0) * u_hot / rho_hot ** (gamma - 1.0)
    h0 = np.full(n_total, h_guess)
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=h0)
    domain = Domain(dim=dim, lower=(-0.5, -0.5, -0.5 if dim == 3 else 0.0),
                    size=tuple(1.0 if a < dim else 0.0 for a in range(3)), periodic=tuple(a < dim for a in range(3)))
    e_background = s["p_background"] / (gamma - 1.0)  # P V / (gamma - 1), V = 1, densities ~ rho0
    e_initial = E + e_background
    bin_width = s["bin_width"] or 0.5 / n

    def compare(data: dict, time: float) -> dict:
        return sedov_metrics(data, time, E, rho0, gamma, dim, e_initial, bin_width)

    info = {"n_particles": n_total, "h_centre": h_c, "n_heated": int(len(hot)), "e_initial": e_initial}
    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=0.05, snap_every=0.01,
                 compare=compare, info=info)


def peak_radius(centres: np.ndarray, mean: np.ndarray) -> tuple[float, float]:
    """(radius, value) of the maximum of a binned profile, refined by a parabola through three bins."""
    k = int(np.nanargmax(mean))
    if 0 < k < len(mean) - 1 and np.all(np.isfinite(mean[k - 1:k + 2])):
        a, b, c = mean[k - 1], mean[k], mean[k + 1]
        denominator = a - 2.0 * b + c
        shift = 0.5 * (a - c) / denominator if denominator < 0 else 0.0
        width = centres[1] - centres[0]
        return float(centres[k] + shift * width), float(b - 0.25 * (a - c) * shift)
    return float(centres[k]), float(mean[k])


def sedov_metrics(data: dict, time: float, E: float, rho0: float, gamma: float, dim: int, e_initial: float,
                  bin_width: float) -> dict:
    vel, mass = data["vel"], data["mass"]
    energy = float(np.sum(mass * (0.5 * np.sum(vel * vel, axis=1) + data["internal_energy"])))
    metrics = {"energy_error": energy / e_initial - 1.0}
    if time <= 0:
        return metrics
    r = np.sqrt(np.sum(data["pos"][:, :dim] ** 2, axis=1))
    R = sedov_solution.shock_radius(E, rho0, time, gamma, dim)
    centres, mean = radial_profile(r, data["rho"], bin_width, 0.5)
    r_peak, rho_peak = peak_radius(centres, mean)
    sel = r < 1.25 * R
    rho_exact, _, _ = sedov_solution.sedov_profile(r[sel], time, E, rho0, gamma, dim)
    metrics.update({
        "shock_radius": r_peak, "shock_radius_exact": float(R), "shock_radius_error": r_peak / R - 1.0,
        "density_peak": rho_peak, "L1_density": float(np.mean(np.abs(data["rho"][sel] - rho_exact))),
    })
    return metrics
