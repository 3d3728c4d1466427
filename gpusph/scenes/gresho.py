"""Gresho--Chan vortex: a steady rotating flow in exact pressure balance, 2D periodic unit box, gamma = 5/3.

Uniform density rho = 1 on [0, 1)^2, the vortex centred at (1/2, 1/2) with the standard azimuthal velocity
v_phi(r) = 5r (r < 0.2), 2 - 5r (0.2 <= r < 0.4), 0 outside, and the pressure P(r) that balances it with
P(0) = ``p0`` = 5 (``gpusph.analytic.gresho``; Gresho & Chan 1990, Liska & Wendroff 2003, Springel 2010).
The initial state is the exact steady solution, so every later state is compared with it.

Initial conditions: a square lattice (``ic=lattice``, default) or a relaxed periodic glass tile
(``ic=glass``) repeated over the box. The lattice is the default because the code's 2D glass tiles still
scatter in density, hence in pressure, and the vortex does no better on them. The vortex is a shear flow, not
a shock, and the defaults here are the most accurate for their cost that ``gpusph bench accuracy --defaults``
measured: the Cullen & Dehnen (2010) switch starting from alpha = 0 (with the Balsara factor on top) keeps the
viscosity out of the shear, and the Wendland C4 kernel with 60 neighbours (no pairing instability, Dehnen &
Aly 2012) cuts the zeroth-order error of the pressure gradient that dominates with 15 (the cubic spline with
constant alpha: ``--set kernel=cubic --set n_neighbours=15 --set viscosity_switch=constant --set alpha=1``;
measured L1 errors of both: docs/results.md, "Dissipation switches and defaults"). The
default end time t = 1 is SWIFT's (GreshoVortex_2D); Springel (2010) and Hopkins (2015) also show t = 3
(``--t-end 3``).

Metrics: ``L1_vphi``, the particle-mean |v_phi - v_phi_exact(r)| over 0.02 < r < 0.6 (``gresho_l1``, the
literature's norm), ``L1_pressure`` the same for P, and ``vphi_peak``, the largest binned mean v_phi (exact:
1 at r = 0.2).
"""

from __future__ import annotations

import numpy as np

from ..analytic import gresho as gresho_solution
from ..errors import UserError
from ..grid import Domain
from ..host import host_physics
from ..simulation import Parameters, Particles
from .base import Setup
from .common import check_dim, radial_profile, smoothing_length_guess, uniform_positions

NAME = "gresho"
DESCRIPTION = "Gresho-Chan vortex, 2D periodic unit box, rho = 1, P0 = 5, gamma = 5/3 (t_end = 1)"
RESOLUTION_HELP = "particles per unit length of the box (default 64; for ic=glass a multiple of glass_tile = 16)"
DIMS = (2,)
DEFAULT_N = {2: 64}
SETTINGS = {"p0": 5.0, "ic": "lattice", "glass_tile": 16, "r_min": 0.02, "r_max": 0.6}
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0, "balsara": True, "viscosity_switch": "cullen-dehnen", "alpha": 0.0,
                      "kernel": "wendland_c4", "n_neighbours": 60.0}
GLASS_TILE = 16  # the tile (particles per side) that glass_tile = 0 stands for
CENTRE = (0.5, 0.5)


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    if not s["p0"] > 0:
        raise UserError("gresho: p0 must be positive")
    if not 0 <= s["r_min"] < s["r_max"]:
        raise UserError("gresho: need 0 <= r_min < r_max")
    if n < 8:
        raise UserError("gresho: --n must be at least 8")
    pos = uniform_positions(NAME, 2, n, s["ic"], s["glass_tile"] or GLASS_TILE, lower=0.0)
    n_total = len(pos)
    dx, dy = pos[:, 0] - CENTRE[0], pos[:, 1] - CENTRE[1]
    r = np.hypot(dx, dy)
    v_phi = gresho_solution.gresho_velocity(r)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(r > 0, v_phi / np.where(r > 0, r, 1.0), 0.0)
    vel = np.zeros_like(pos)
    vel[:, 0], vel[:, 1] = -dy * scale, dx * scale
    gamma = parameters.gamma
    pressure = gresho_solution.gresho_pressure(r, s["p0"])
    entropy = host_physics(2).entropy_from_pressure(pressure, 1.0, gamma)
    mass = np.full(n_total, 1.0 / n_total)
    # equal masses 1/N at rho = 1: the guess at unit mass and the number density N
    h0 = smoothing_length_guess(parameters.neighbour_number(2), 1.0, np.full(n_total, float(n_total)), 2)
    particles = Particles(pos=pos, vel=vel, mass=mass, entropy=entropy, h=h0)
    domain = Domain(dim=2, lower=(0.0, 0.0, 0.0), size=(1.0, 1.0, 0.0), periodic=(True, True, False))

    def compare(data: dict, time: float) -> dict:
        return gresho_metrics(data, s)

    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=1.0, snap_every=0.25,
                 compare=compare, info={"n_particles": n_total})


def gresho_metrics(data: dict, s: dict) -> dict:
    pos, vel = data["pos"], data["vel"]
    r, v_phi = gresho_solution.azimuthal_velocity(pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1], CENTRE)
    sel = (r > s["r_min"]) & (r < s["r_max"])
    p_exact = gresho_solution.gresho_pressure(r[sel], s["p0"])
    centres, mean = radial_profile(r, v_phi, 0.02, 0.5)
    return {
        "L1_vphi": gresho_solution.gresho_l1(r, v_phi, s["r_min"], s["r_max"]),
        "L1_pressure": float(np.mean(np.abs(data["pressure"][sel] - p_exact))),
        "vphi_peak": float(np.nanmax(mean)),
    }
