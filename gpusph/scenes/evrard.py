"""Evrard's (1988) adiabatic collapse of a cold gas sphere under its own gravity, M = R = G = 1, gamma = 5/3.

Initially rho(r) = M / (2 pi R^2 r) inside R (so M(<r) = M r^2 / R^2), u = 0.05 G M / R, at rest, vacuum around
it (an open box). The sphere falls in, a shock bounces off the dense core near t = 0.8 and runs outwards,
and the gas settles into a hot, nearly virialised core with an expanding envelope by t = 3 (time unit
sqrt(R^3 / (G M))). About 40% of the potential energy turns into heat.

Initial conditions: equal-mass particles of a uniform sphere (``ic=glass``, the relaxed periodic glass tile
repeated, or ``ic=lattice``) of n particles across its diameter, stretched radially, r = r_0^(3/2): the
uniform sphere's mass fraction r_0^3 inside r_0 becomes r^2, the enclosed mass of rho ~ 1/r. Each particle
starts at u = 0.05 (its thermal variable set from u with its SPH density of the first pass).

Reference: the 1D spherical Lagrangian hydro + gravity solution of ``gpusph.analytic.evrard`` (4000 shells,
``reference_shells``).
Metrics (``compare``), at any time: the kinetic, thermal and potential energy (``e_kin``, ``e_int``, ``e_pot``
from the particle data, E_pot = 1/2 sum m phi) and their differences from the reference's at that time; at
the reference's output times (0.5, 0.8, 1.2, 2, 3) also the particle-mean L1 differences of density and
entropy A = P / rho^gamma (relative to the reference's mean) and of the radial velocity (absolute) over
0.02 <= r <= 1, against the reference interpolated at each particle's radius.
"""

from __future__ import annotations

import functools
import os
from dataclasses import replace

import numpy as np

from ..analytic import evrard as reference
from ..errors import UserError
from ..grid import Domain
from ..io.diagnostics import atomic_path
from . import glass
from ..simulation import Parameters, Particles
from .base import Setup
from .common import check_dim, energies, smoothing_length_guess, uniform_sphere

NAME = "evrard"
DESCRIPTION = ("Evrard (1988) adiabatic collapse: a gas sphere rho ~ 1/r, M = R = G = 1, u = 0.05, under "
               "self-gravity in an open box (t_end = 3)")
RESOLUTION_HELP = ("particles across the diameter of the uniform sphere that is stretched, rounded up to a "
                   "multiple of the glass tile (8) with ic=glass (default 32: 17,000)")
DIMS = (3,)
DEFAULT_N = {3: 32}
SETTINGS = {"u": 0.05, "ic": "glass", "glass_tile": 0, "softening_spacing": 0.25, "reference_shells": 4000}
# self-gravity by the tree; the softening is set from n (``softening_spacing`` times the uniform sphere's
# spacing 2 / n) unless --set softening=... gives it. Courant 0.075, half the engine's default: the energy error
# through the bounce is set by the time step (measured: docs/results.md, "Self-gravity"); the energy formulation
# conserves it better than the entropy formulation with individual steps (docs/results.md, "The formulation with
# individual steps")
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0, "gravity": "tree", "time_steps": "individual", "courant": 0.075,
                      "formulation": "energy"}
GLASS_TILE = 8
PROFILE_RANGE = (0.02, 1.0)
REFERENCE_TIMES = (0.5, 0.8, 1.2, 2.0, 3.0)
PROFILE_KEYS = ("r", "rho", "v_r", "entropy", "u", "pressure")
ENERGY_KEYS = ("t", "e_kin", "e_int", "e_pot", "e_tot")


@functools.lru_cache(maxsize=2)
def reference_solution(shells: int = 4000) -> tuple[dict, dict]:
    """(profiles by time, energy curves) of the 1D reference with ``shells`` equal-mass shells, computed once
    per machine (4000 shells: under a minute) and cached beside the glasses (``$GPUSPH_CACHE``)."""
    path = os.path.join(glass.cache_dir(), f"evrard_reference_{shells}.npz")
    if os.path.exists(path):
        with np.load(path) as stored:
            profiles = {t: {key: stored[f"profile_{k}_{key}"] for key in PROFILE_KEYS}
                        for k, t in enumerate(REFERENCE_TIMES)}
            return profiles, {key: stored[f"energy_{key}"] for key in ENERGY_KEYS}
    solution = reference.evrard_reference(shells, REFERENCE_TIMES)
    profiles = {t: {key: np.asarray(solution.profiles[t][key]) for key in PROFILE_KEYS} for t in REFERENCE_TIMES}
    energy = {key: np.asarray(solution.energy[key]) for key in ENERGY_KEYS}
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with atomic_path(path) as tmp:
        np.savez(tmp, **{f"profile_{k}_{key}": profiles[t][key] for k, t in enumerate(REFERENCE_TIMES)
                         for key in PROFILE_KEYS}, **{f"energy_{key}": energy[key] for key in ENERGY_KEYS})
    return profiles, energy


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    if n < 8:
        raise UserError("evrard: --n must be at least 8")
    if not (s["u"] > 0 and s["softening_spacing"] > 0 and s["reference_shells"] >= 100):
        raise UserError("evrard: u and softening_spacing must be positive, reference_shells at least 100")
    if parameters.gravity == "none":
        raise UserError("evrard: the collapse needs self-gravity (gravity=direct or tree)")
    big_g = parameters.gravitational_constant
    if parameters.softening is None:
        parameters = replace(parameters, softening=s["softening_spacing"] * 2.0 / n)
    pos = uniform_sphere(NAME, n, s["ic"], s["glass_tile"] or GLASS_TILE)
    r0 = np.linalg.norm(pos, axis=1)
    # stretched: the mass fraction r_0^3 of the uniform sphere inside r_0 is the fraction r^2 of rho ~ 1/r
    stretch = np.sqrt(r0)
    pos = pos * stretch[:, None]
    r = r0 * stretch
    count = len(pos)
    mass = np.full(count, 1.0 / count)
    gamma = parameters.gamma
    rho = 1.0 / (2.0 * np.pi * np.maximum(r, 1e-3))
    u = np.full(count, s["u"] * big_g)
    entropy = (gamma - 1.0) * u / rho ** (gamma - 1.0)  # a first guess: the run sets A from u and the SPH rho
    h = smoothing_length_guess(parameters.neighbour_number(3), mass, rho, 3)
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=h, internal_energy=u)
    domain = Domain(3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (False, False, False))

    def compare(data: dict, time: float) -> dict:
        return evrard_metrics(data, time, gamma, s["reference_shells"])

    info = {"n_particles": count, "softening": parameters.softening}
    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=3.0, snap_every=0.2,
                 compare=compare, info=info)


def radial_velocity(data: dict) -> tuple[np.ndarray, np.ndarray]:
    pos, vel = data["pos"], data["vel"]
    r = np.linalg.norm(pos, axis=1)
    return r, np.sum(pos * vel, axis=1) / np.maximum(r, 1e-30)


def evrard_metrics(data: dict, time: float, gamma: float, shells: int = 4000) -> dict:
    metrics = energies(data)
    profiles, curve = reference_solution(shells)
    for key in ("e_kin", "e_int", "e_pot"):
        metrics[f"{key}_reference"] = float(np.interp(time, curve["t"], curve[key]))
        metrics[f"{key}_difference"] = metrics[key] - metrics[f"{key}_reference"]
    profile = next((p for t, p in profiles.items() if abs(t - time) < 1e-9), None)
    if profile is not None:
        r, v_r = radial_velocity(data)
        entropy = data["pressure"] / data["rho"] ** gamma
        for key, values, field, relative in (("rho", data["rho"], "rho", True), ("v_r", v_r, "v_r", False),
                                             ("entropy", entropy, "entropy", True)):
            metrics[f"L1_{key}"] = reference.radial_profile_l1(r, values, profile["r"], profile[field],
                                                               PROFILE_RANGE, relative=relative)
    return metrics
