"""Kelvin-Helmholtz instability, 2D periodic unit box: two shear layers at y = 1/4 and 3/4.

``interface=smooth`` (default): the well-posed setup of McNally, Lyra & Passy (2012): density ``rho_1`` = 1
outside and ``rho_2`` = 2 inside the strip 1/4 <= y < 3/4, v_x = ``v_1`` = 0.5 and ``v_2`` = -0.5, joined by
exponential layers of width ``smoothing`` = 0.025 (``gpusph.analytic.kh.mcnally_profile``), P = ``pressure``
= 2.5, gamma = 5/3, seed v_y = ``amplitude`` sin(2 pi x / ``wavelength``) = 0.01 sin(4 pi x) everywhere. Its
linear growth rate is sigma = 2.82 (``gpusph.analytic.kh.mcnally_growth_rate``, the compressible eigenvalue
problem of the profile; other codes quote 2.83): the mode amplitude M(t) should grow as 0.01 exp(sigma t)
until it saturates near t ~ 1.5.

``interface=sharp``: the same flow with a discontinuous density and velocity (the setup of Agertz et al.
2007 in 2D, as Price 2008, the KH comparison of Springel's lecture notes): standard SPH smooths the density
across the contact, the pressure of the particles next to it is off ("spurious surface tension") and the
instability is suppressed; Price's (2008) artificial conduction (``--set conduction=true``) removes the
pressure blip.
``seed_width`` > 0 confines the seed to |y - 1/4|, |y - 3/4| < seed_width, as Price (2008) does.

Particles: rows of a triangular lattice whose spacing follows the density, as sqrt(1 / rho(y)) (``--n``
particles per unit length along x where rho = rho_1): the rows are placed by the cumulative sqrt(rho), each row
holds a whole number of evenly spaced particles, and each row's particle mass is set so that its mass per area
is rho(y) (the masses vary by about 1/n from row to row, and are equal within each phase of the sharp setup).

Metrics: ``mode_amplitude`` M (McNally et al. 2012 eq. 6-9, from the particles), ``growth_rate`` of the
linear theory, ``kh_time`` = (rho_1 + rho_2) / (sqrt(rho_1 rho_2) k |dU|).
"""

from __future__ import annotations

import numpy as np

from ..analytic import kh as kh_solution
from ..errors import UserError
from ..grid import Domain
from ..host import host_physics
from ..simulation import Parameters, Particles
from .base import Setup
from .common import check_dim, smoothing_length_guess

NAME = "kh"
DESCRIPTION = ("Kelvin-Helmholtz instability, 2D periodic unit box: McNally et al. (2012) smooth shear layers "
               "(interface=smooth) or the sharp Agertz et al. (2007) contact (interface=sharp) (t_end = 2)")
RESOLUTION_HELP = "particles per unit length where rho = rho_1 (the dense strip has sqrt(rho_2/rho_1) times more)"
DIMS = (2,)
DEFAULT_N = {2: 64}
SETTINGS = {"interface": "smooth", "rho_1": 1.0, "rho_2": 2.0, "v_1": 0.5, "v_2": -0.5, "pressure": 2.5,
            "smoothing": 0.025, "amplitude": 0.01, "wavelength": 0.5, "seed_width": 0.0}
# Wendland C4 with 40 neighbours (Dehnen & Aly 2012: the Wendland kernels take large neighbour numbers
# without pairing): with fewer neighbours the particle noise diffuses the shear layer, and with the cubic
# spline's 15 the seeded mode does not grow at all. The Cullen & Dehnen (2010) switch, from alpha = 0, keeps
# the viscosity out of the shear (its limiter), which a constant alpha = 1 damps and the Morris & Monaghan
# (1997) switch, fed by the particle noise's div v, still slows. Measured growth rates: docs/results.md,
# "Kelvin-Helmholtz" and "Dissipation switches and defaults".
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0, "kernel": "wendland_c4", "n_neighbours": 40.0,
                      "viscosity_switch": "cullen-dehnen", "alpha": 0.0}


def layer_width(s: dict) -> float:
    """McNally's L of the setup: 0 for the sharp contact."""
    return s["smoothing"] if s["interface"] == "smooth" else 0.0


def profile_of(s: dict):
    """(density(y), v_x(y)) of the setup."""
    smoothing = layer_width(s)
    return (lambda y: kh_solution.mcnally_profile(y, s["rho_1"], s["rho_2"], smoothing),
            lambda y: kh_solution.mcnally_profile(y, s["v_1"], s["v_2"], smoothing))


def density_rows(density, n: int, reference_density: float, resolution: int = 200001):
    """Rows of a triangular (hexagonal close-packed) lattice for a density that varies with y on [0, 1):
    (y of each row, particles in each row, particle mass of each row, x offset of each row in units of its
    spacing). Where rho = reference_density the spacing along a row is 1/n and the rows are sqrt(3)/(2n)
    apart; elsewhere both scale as sqrt(reference_density / rho(y)). The 2D triangular lattice is the stable
    arrangement of SPH particles: a square lattice re-arranges itself, and the velocity noise of that
    re-arrangement swamps the seeded mode of amplitude 0.01."""
    row_height = np.sqrt(3.0) / 2.0
    grid = (np.arange(resolution) + 0.5) / resolution
    rows_per_length = n * np.sqrt(density(grid) / reference_density) / row_height
    cumulative = np.concatenate([[0.0], np.cumsum(rows_per_length) / resolution])  # at the cell edges
    edges = np.arange(resolution + 1) / resolution
    n_rows = 2 * max(int(round(0.5 * cumulative[-1])), 1)  # even: the alternating offsets close periodically
    row_y = np.interp((np.arange(n_rows) + 0.5) * cumulative[-1] / n_rows, cumulative, edges)
    rho_row = density(row_y)
    per_row = np.maximum(np.rint(n * np.sqrt(rho_row / reference_density)).astype(int), 1)
    # a row stands for the local row spacing of material: its particles share rho(y) times that strip (equal
    # masses within each phase of a sharp contact)
    strip = cumulative[-1] / n_rows / (n * np.sqrt(rho_row / reference_density) / row_height)
    return row_y, per_row, rho_row * strip / per_row, 0.5 * (np.arange(n_rows) % 2)


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    if s["interface"] not in ("smooth", "sharp"):
        raise UserError(f"kh: interface must be 'smooth' or 'sharp', not '{s['interface']}'")
    if not (s["rho_1"] > 0 and s["rho_2"] > 0 and s["pressure"] > 0):
        raise UserError("kh: densities and pressure must be positive")
    if s["interface"] == "smooth" and not 0 < s["smoothing"] < 0.1:
        raise UserError("kh: smoothing must be in (0, 0.1) (the layers at y = 1/4 and 3/4 must not overlap)")
    if not 0 < s["wavelength"] <= 1 or abs(1.0 / s["wavelength"] - round(1.0 / s["wavelength"])) > 1e-9:
        raise UserError("kh: wavelength must divide the unit box (1/2, 1/3, ...)")
    if s["seed_width"] < 0:
        raise UserError("kh: seed_width must be >= 0")
    if n < 16:
        raise UserError("kh: --n must be at least 16")
    density, velocity = profile_of(s)
    row_y, per_row, row_mass, row_offset = density_rows(density, n, s["rho_1"])
    x = np.concatenate([(np.arange(count) + 0.25 + offset) / count for count, offset in zip(per_row, row_offset)])
    y = np.repeat(row_y, per_row)
    pos = np.stack([x, y, np.zeros_like(x)], axis=1)
    mass = np.repeat(row_mass, per_row)
    rho = density(y)
    k = 2.0 * np.pi / s["wavelength"]
    vel = np.zeros_like(pos)
    vel[:, 0] = velocity(y)
    seed = s["amplitude"] * np.sin(k * x)
    if s["seed_width"] > 0:
        seed *= (np.abs(y - 0.25) < s["seed_width"]) | (np.abs(y - 0.75) < s["seed_width"])
    vel[:, 1] = seed
    gamma = parameters.gamma
    entropy = host_physics(2).entropy_from_pressure(np.full(len(x), s["pressure"]), rho, gamma)
    h0 = smoothing_length_guess(parameters.neighbour_number(2), np.mean(mass), rho, 2)
    particles = Particles(pos=pos, vel=vel, mass=mass, entropy=entropy, h=h0)
    domain = Domain(dim=2, lower=(0.0, 0.0, 0.0), size=(1.0, 1.0, 0.0), periodic=(True, True, False))
    tau = kh_solution.kh_time(s["rho_1"], s["rho_2"], s["v_1"] - s["v_2"], s["wavelength"])
    sigma = linear_growth_rate(s, gamma)

    def compare(data: dict, time: float) -> dict:
        return {"mode_amplitude": kh_solution.mode_amplitude(data["pos"], data["vel"], data["mass"] / data["rho"],
                                                             s["wavelength"]),
                "linear_growth_rate": sigma, "kh_time": tau}

    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=2.0, snap_every=0.05,
                 compare=compare, info={"n_particles": len(x), "linear_growth_rate": sigma, "kh_time": tau})


def linear_growth_rate(s: dict, gamma: float) -> float:
    """sigma of the linear theory: the smooth profile's eigenvalue; for the sharp one the incompressible
    vortex-sheet value (Chandrasekhar 1961, sec. 101; the L -> 0 limit of the same problem at low Mach)."""
    smoothing = layer_width(s)
    if smoothing == 0:
        return float(np.sqrt(s["rho_1"] * s["rho_2"]) / (s["rho_1"] + s["rho_2"]) * abs(s["v_1"] - s["v_2"])
                     * 2.0 * np.pi / s["wavelength"])
    return kh_solution.mcnally_growth_rate(s["rho_1"], s["rho_2"], s["v_1"], s["v_2"], s["pressure"], gamma,
                                           smoothing, s["wavelength"], steps=1000)
