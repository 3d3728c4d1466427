"""A self-gravitating n = 1 polytrope in hydrostatic equilibrium (Lane-Emden, analytic), M = R = G = 1.

rho(r) = rho_c sin(xi) / xi, xi = pi r / R, rho_c = pi M / (4 R^3), P = K rho^2 with K = 2 G R^2 / pi
(``gpusph.analytic.polytrope``); gamma = 2, so the entropic function A = K everywhere. A star that stays put:
the run must keep its density profile and its radius for several sound-crossing times (t_sc = int dr / c_s =
1.876 in these units).

Initial conditions: a uniform sphere (``ic=glass`` or ``lattice``, n particles across its diameter) stretched
radially onto the polytrope's enclosed mass, then relaxed by the code itself: ``relax_crossings`` sound-crossing
times with the velocities damped by the factor ``1 - damping`` after every step, as glasses are made; the
relaxed positions start the run at rest with A = K again (the damped motions' viscous heat removed).

Metrics (``compare``): ``r90``, the radius holding 90% of the mass about the centre of mass, its change since
t = 0 (``r90_change``) and its difference from the analytic r_90 = 0.8485 R (``r90_error``); ``L1_density``,
the particle-mean |rho_i - rho(r_i)| over r_i < 0.8 R relative to the mean analytic density there; the energy
error of the particle data (E_pot = 1/2 sum m phi).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..analytic.polytrope import polytrope_n1
from ..backends import SETUP, run_setup
from ..errors import UserError
from ..grid import Domain
from ..simulation import Parameters, Particles, Simulation
from .base import Setup
from .common import check_dim, energies, smoothing_length_guess, uniform_sphere

NAME = "polytrope"
DESCRIPTION = ("n = 1 polytrope in hydrostatic equilibrium under self-gravity, M = R = G = 1, gamma = 2: it must "
               "keep its radius and profile (t_end = 5 sound-crossing times)")
RESOLUTION_HELP = ("particles across the diameter of the uniform sphere that is stretched, rounded up to a "
                   "multiple of the glass tile (8) with ic=glass (default 24: 7,200)")
DIMS = (3,)
DEFAULT_N = {3: 24}
SETTINGS = {"ic": "glass", "glass_tile": 0, "relax_crossings": 4.0, "damping": 0.02, "softening_spacing": 0.25,
            "crossings": 5.0}
DEFAULT_PARAMETERS = {"gamma": 2.0, "gravity": "tree"}
GLASS_TILE = 8
CORE = 0.8  # the density metric's range, r < CORE R: SPH smooths the surface over a smoothing length


def centred(pos: np.ndarray, mass: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the centre of mass, each particle's distance from it)."""
    centre = np.sum(pos * mass[:, None], axis=0) / np.sum(mass)
    return centre, np.linalg.norm(pos - centre, axis=1)


def mass_radius(r: np.ndarray, mass: np.ndarray, fraction: float = 0.9) -> float:
    """The radius holding ``fraction`` of the mass, from the particles' distances ``r`` to the centre."""
    order = np.argsort(r)
    cumulative = np.cumsum(mass[order]) / np.sum(mass)
    return float(np.interp(fraction, cumulative, r[order]))


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    if n < 8:
        raise UserError("polytrope: --n must be at least 8")
    if not (0 <= s["damping"] < 1 and s["relax_crossings"] >= 0 and s["softening_spacing"] > 0
            and s["crossings"] > 0):
        raise UserError("polytrope: need 0 <= damping < 1, relax_crossings >= 0, softening_spacing > 0 and "
                        "crossings > 0")
    if parameters.gravity == "none":
        raise UserError("polytrope: hydrostatic equilibrium needs self-gravity (gravity=direct or tree)")
    star = polytrope_n1(G=parameters.gravitational_constant)
    if parameters.softening is None:
        parameters = replace(parameters, softening=s["softening_spacing"] * 2.0 / n)
    pos = star.stretch_uniform_sphere(uniform_sphere(NAME, n, s["ic"], s["glass_tile"] or GLASS_TILE),
                                      uniform_radius=1.0)
    count = len(pos)
    mass = np.full(count, star.mass / count)
    rho = np.maximum(star.density(np.linalg.norm(pos, axis=1)), 0.05 * star.rho_c)
    entropy = np.full(count, star.K)
    h = smoothing_length_guess(parameters.neighbour_number(3), mass, rho, 3)
    domain = Domain(3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (False, False, False))
    t_sc = star.sound_crossing_time()
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=h)
    if s["relax_crossings"] > 0:
        particles = run_setup(relax, particles, domain, parameters, s["relax_crossings"] * t_sc, s["damping"],
                              star.K)
    r90_start = mass_radius(centred(particles.pos, particles.mass)[1], particles.mass)

    def compare(data: dict, time: float) -> dict:
        return polytrope_metrics(data, star, r90_start)

    info = {"n_particles": count, "softening": parameters.softening, "sound_crossing_time": t_sc,
            "r90_start": r90_start, "r90_exact": star.radius_of_mass_fraction(0.9)}
    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=s["crossings"] * t_sc,
                 snap_every=t_sc, compare=compare, info=info)


def relax(particles: Particles, domain: Domain, parameters: Parameters, duration: float, damping: float,
          entropy: float) -> Particles:
    """The particles after ``duration`` of damped motion (the velocities scaled by 1 - damping every step),
    at rest again and with A = ``entropy`` (a set-up run: ``backends.SETUP``)."""
    sim = Simulation(particles, domain, replace(parameters, time_steps="global"), **SETUP)
    while sim.time < duration:
        sim.step(min(sim.last.dt_next, duration - sim.time))
        sim.scale_velocities(1.0 - damping)
    data = sim.particles()
    order = np.argsort(data["ids"])
    pos = data["pos"][order]
    return Particles(pos=pos, vel=np.zeros_like(pos), mass=data["mass"][order],
                     entropy=np.full(len(pos), entropy), h=data["h"][order], ids=data["ids"][order])


def polytrope_metrics(data: dict, star, r90_start: float) -> dict:
    mass = data["mass"]
    centre, r = centred(data["pos"], mass)
    r90 = mass_radius(r, mass)
    core = r < CORE * star.radius
    exact = star.density(r[core])
    return {"r90": r90, "r90_change": r90 / r90_start - 1.0,
            "r90_error": r90 / star.radius_of_mass_fraction(0.9) - 1.0,
            "L1_density": float(np.mean(np.abs(data["rho"][core] - exact)) / np.mean(exact)),
            "centre_drift": float(np.linalg.norm(centre)), "energy": energies(data)["e_tot"]}
