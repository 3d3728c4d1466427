"""Noh (1987) implosion in 1D, 2D and 3D: cold gas streaming at unit speed towards the origin, gamma = 5/3.

A segment, disc or ball of radius ``radius`` = 1 centred on the origin, uniform rho = 1, cold (P =
``p_background`` = 1e-6), velocity v = -v0 r_hat with v0 = 1, surrounded by vacuum (open boundaries). A
shock is born at the centre and runs outwards at u_s = v0/3; behind it the gas rests at rho = 4, 16, 64
(1D, 2D, 3D) and P = 4/3, 16/3, 64/3; ahead of it the converging inflow has rho = (1 + t/r)^(d-1)
(``gpusph.analytic.noh``).

The outer edge falls inwards with the flow (the cold gas has no pressure to expand it) and its density
deficit reaches only a smoothing length inwards; the gas that arrives at the shock by t started at r0 = 4t/3
(= 0.8 at the default t = 0.6, shock at 0.2), so the edge never touches what is measured.

The viscosity is given the slope-limited reconstructed velocity jump by default (``physics.reconstruction``):
the Monaghan (1997) signal-velocity viscosity on the raw jump acts on every approaching pair, so it heats and
brakes the converging inflow long before the shock arrives, an error ~ h that dominates in 3D. Artificial
conduction is on by default too: with the reconstruction alone the shock heats the particles unevenly (most
too little, a tail too much: the mean density comes out close, but the particles' entropies scatter and do
not converge); conduction evens them out. ``--set viscosity_reconstruction=false --set conduction=false``
runs the standard scheme of Springel's lecture notes (the raw-jump viscosity, no conduction). The measured
convergence of the three schemes is in docs/results.md, "Noh".

Initial conditions: lattice (1D, and ``ic=lattice``) or a tiled periodic glass (``ic=glass``, default in 2D
and 3D) cut to the ball. Metrics, with R_s = t/3:

* ``post_shock_density``: the mean particle density over r_in R_s < r < r_out R_s (default 0.1, 0.8: away
  from the centre, where SPH's "wall heating" leaves a density dip, and from the smeared shock);
  ``post_shock_density_exact`` (4, 16, 64) and ``post_shock_density_error`` (relative);
* ``post_shock_speed_rms`` (over v0) and ``post_shock_density_scatter`` (std / mean) in the same shell: the
  noise of a state that should rest at uniform density;
* ``post_shock_entropy_scatter`` (std of ln A, A = P / rho^gamma) and ``post_shock_entropy_median_error``
  (median A / A_exact - 1) in the same shell: whether each particle, not only the mean, reaches the
  post-shock state. A mean density can be right with most particles under-heated and a tail over-heated
  (the reconstructed viscosity without conduction: a ln A scatter that does not fall with n);
* ``shock_radius``: the shock in the velocity profile: going outward from the centre, the radius where the
  binned mean radial speed |v_r| first reaches v0/2 (linear interpolation between filled bins of width 0.5/n);
  ``shock_radius_error`` relative to R_s;
* ``L1_density_relative``: particle-mean |rho - rho_exact| / rho_exact over r < 1.5 R_s.
"""

from __future__ import annotations

import numpy as np

from ..analytic import noh as noh_solution
from ..errors import UserError
from ..grid import Domain
from ..host import host_physics
from ..simulation import Parameters, Particles
from .base import Setup
from . import glass
from .common import check_dim, ic_positions, radial_profile, smoothing_length_guess
from .lattice import cubic_lattice

NAME = "noh"
DESCRIPTION = ("Noh implosion: a cold ball of gas (rho = 1) falling at unit speed onto the origin, open boundaries, "
               "gamma = 5/3 (t_end = 0.6)")
RESOLUTION_HELP = ("particles per unit length (lattice spacing 1/n; default 400 in 1D, 80 in 2D, 24 in 3D; a "
                   "multiple of glass_tile / (2 radius) for ic=glass)")
DIMS = (1, 2, 3)
DEFAULT_N = {1: 400, 2: 80, 3: 24}
SETTINGS = {"radius": 1.0, "v0": 1.0, "p_background": 1e-6, "ic": "glass", "glass_tile": 0, "r_in": 0.1,
            "r_out": 0.8}
# the reconstructed viscosity leaves the cold inflow unheated, conduction (Price 2008; Noh 1987 himself cured
# wall heating with an artificial heat flux) spreads the shock's heat evenly among the particles, and
# alpha_u = 4 (the parameter's default is Price's 1) is the largest strength of a sweep that does not yet
# preheat the inflow (docs/results.md, "Noh").
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0, "viscosity_reconstruction": True, "conduction": True, "alpha_u": 4.0}
GLASS_TILE = {2: 20, 3: 8}


def ball_positions(dim: int, n: int, radius: float, ic: str, glass_tile: int) -> np.ndarray:
    lower, upper = (-radius,) * 3, (radius,) * 3
    tile_n = glass_tile or GLASS_TILE.get(dim, 1)  # 1D: always a lattice
    pos = ic_positions(NAME, ic, dim, lattice=lambda: cubic_lattice(lower, upper, 1.0 / n, dim),
                       glass_tiles=lambda: glass.tile(glass.glass(dim, tile_n), tile_n / n, lower, upper, dim),
                       tile_error=f"noh: 2 radius n / glass_tile = {2 * radius * n / tile_n:g} must be a whole "
                                  "number (or use --set ic=lattice)")
    r = np.sqrt(np.sum(pos * pos, axis=1))
    return pos[r < radius]


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    if not (s["radius"] > 0 and s["v0"] > 0 and s["p_background"] > 0):
        raise UserError("noh: radius, v0 and p_background must be positive")
    if not 0 <= s["r_in"] < s["r_out"]:
        raise UserError("noh: need 0 <= r_in < r_out")
    if n * s["radius"] < 4:
        raise UserError("noh: --n too small for the radius")
    pos = ball_positions(dim, n, s["radius"], s["ic"], s["glass_tile"])
    n_total = len(pos)
    r = np.sqrt(np.sum(pos * pos, axis=1))
    vel = np.zeros_like(pos)
    inside = r > 0
    vel[inside] = -s["v0"] * pos[inside] / r[inside, None]
    gamma = parameters.gamma
    mass = np.full(n_total, (1.0 / n) ** dim)  # rho = 1
    entropy = np.full(n_total, host_physics(dim).entropy_from_pressure(s["p_background"], 1.0, gamma))
    h0 = np.full(n_total, smoothing_length_guess(parameters.neighbour_number(dim), mass[0], 1.0, dim))
    particles = Particles(pos=pos, vel=vel, mass=mass, entropy=entropy, h=h0)
    domain = Domain(dim=dim, lower=(0.0, 0.0, 0.0), size=(0.0, 0.0, 0.0), periodic=(False, False, False))
    bin_width = 0.5 / n

    def compare(data: dict, time: float) -> dict:
        return noh_metrics(data, time, gamma, dim, s, bin_width)

    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=0.6, snap_every=0.1,
                 compare=compare, info={"n_particles": n_total})


def metric_shell(time: float, gamma: float, s: dict) -> tuple[float, float]:
    """The radii r_in R_s and r_out R_s between which the post-shock state is measured (R_s the exact shock
    radius at ``time``): away from the centre and from the smeared shock."""
    r_s = float(noh_solution.noh_shock_radius(time, gamma, s["v0"]))
    return s["r_in"] * r_s, s["r_out"] * r_s


def noh_metrics(data: dict, time: float, gamma: float, dim: int, s: dict, bin_width: float) -> dict:
    if time <= 0:
        return {}
    pos, vel, rho = data["pos"][:, :dim], data["vel"][:, :dim], data["rho"]
    r = np.sqrt(np.sum(pos * pos, axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        v_r = np.where(r > 0, np.sum(pos * vel, axis=1) / np.where(r > 0, r, 1.0), 0.0)
    v0 = s["v0"]
    r_s = float(noh_solution.noh_shock_radius(time, gamma, v0))
    rho2, _, p2 = noh_solution.noh_post_shock(gamma, dim, 1.0, v0)
    r_lo, r_hi = metric_shell(time, gamma, s)
    shell = (r > r_lo) & (r < r_hi)
    post = speed_rms = density_scatter = entropy_scatter = entropy_median_error = float("nan")
    if np.any(shell):
        post = float(np.mean(rho[shell]))
        # the noise of the post-shock state: the gas should rest (v = 0) at uniform density
        speed_rms = float(np.sqrt(np.mean(np.sum(vel[shell] ** 2, axis=1)))) / v0
        density_scatter = float(np.std(rho[shell])) / post
        # from P and rho, so the same for every formulation's thermal variable
        log_entropy = np.log(np.maximum(data["pressure"][shell], 1e-300) / rho[shell] ** gamma)
        entropy_scatter = float(np.std(log_entropy))
        entropy_median_error = float(np.exp(np.median(log_entropy)) * rho2 ** gamma / p2) - 1.0
    centres, mean_vr = radial_profile(r, v_r, bin_width, 3.0 * r_s)
    # empty bins (NaN) are left out: the centre's few particles can be farther apart than a bin is wide
    filled = np.isfinite(mean_vr)
    centres, mean_vr = centres[filled], mean_vr[filled]
    fast = np.flatnonzero(np.abs(mean_vr) >= 0.5 * v0)
    radius = float("nan")
    if len(fast) and fast[0] > 0:
        k = fast[0]
        a, b = abs(mean_vr[k - 1]), abs(mean_vr[k])
        radius = float(centres[k - 1] + (0.5 * v0 - a) / (b - a) * (centres[k] - centres[k - 1]))
    near = r < 1.5 * r_s
    rho_exact, _, _ = noh_solution.noh_solution(r[near], time, gamma, dim, 1.0, v0)
    return {
        "post_shock_density": post, "post_shock_density_exact": float(rho2),
        "post_shock_density_error": post / rho2 - 1.0,
        "post_shock_speed_rms": speed_rms, "post_shock_density_scatter": density_scatter,
        "post_shock_entropy_scatter": entropy_scatter, "post_shock_entropy_median_error": entropy_median_error,
        "shock_radius": radius, "shock_radius_exact": r_s, "shock_radius_error": radius / r_s - 1.0,
        "L1_density_relative": float(np.mean(np.abs(rho[near] - rho_exact) / rho_exact)),
        "n_metric": int(shell.sum()),
    }
