"""Helpers that several scenes share: the dimension check, particle positions from ``ic``, the first guess of
the smoothing lengths and radial profiles."""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..backends import SETUP, run_setup
from ..errors import UserError
from ..physics import kernels
from . import glass
from .lattice import cubic_lattice

IC_CHOICES = ("glass", "lattice")


def check_dim(scene: str, dim: int, dims, why: str = "") -> None:
    """A UserError unless ``dim`` is one of the scene's ``dims`` (``why``: an explanation to append)."""
    if dim not in dims:
        names = [f"{d}D" for d in sorted(dims)]
        allowed = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]
        raise UserError(f"{scene} runs in {allowed}, not {dim}D{f' ({why})' if why else ''}")


def check_ic(scene: str, ic: str) -> None:
    """A UserError unless ``ic`` names one of the initial-condition kinds (``IC_CHOICES``)."""
    if ic not in IC_CHOICES:
        raise UserError(f"{scene}: ic must be 'glass' or 'lattice', not '{ic}'")


def ic_positions(scene: str, ic: str, dim: int, lattice: Callable[[], object], glass_tiles: Callable[[], object],
                 tile_error: str):
    """The particles that ``ic`` asks for: ``lattice()`` for ``ic=lattice`` and in 1D (where a lattice is
    already uniform and a glass has nothing to relax), ``glass_tiles()`` for ``ic=glass``. A ValueError of
    ``glass.tile`` (the region is not a whole number of tiles) becomes a UserError with the message
    ``tile_error``, formatted with ``reason`` (the ValueError's text)."""
    check_ic(scene, ic)
    if dim == 1 or ic == "lattice":
        return lattice()
    try:
        return glass_tiles()
    except ValueError as exc:
        raise UserError(tile_error.format(reason=exc)) from None


def uniform_positions(scene: str, dim: int, n: int, ic: str, tile_n: int, lower: float = -0.5) -> np.ndarray:
    """n^dim particles in the periodic box [lower, lower + 1)^dim: a cubic lattice of spacing 1/n, or glass
    tiles of ``tile_n`` particles per side (n must be a multiple of tile_n)."""
    box_lower, box_upper = (lower,) * 3, (lower + 1.0,) * 3
    if ic == "glass" and n % tile_n:
        raise UserError(f"{scene}: --n {n} must be a multiple of glass_tile = {tile_n} (or use --set ic=lattice)")
    return ic_positions(scene, ic, dim,
                        lattice=lambda: cubic_lattice(box_lower, box_upper, 1.0 / n, dim),
                        glass_tiles=lambda: glass.tile(glass.glass(dim, tile_n), tile_n / n, box_lower, box_upper,
                                                       dim),
                        tile_error=f"{scene}: --n {n} must be a multiple of glass_tile = {tile_n} ({{reason}})")


def uniform_sphere(scene: str, n: int, ic: str, tile_n: int) -> np.ndarray:
    """Particles of a uniform unit sphere, n across its diameter: cut from the box [-1, 1)^3 of
    ``uniform_positions`` (with ``ic=glass`` n rounded up to a multiple of ``tile_n``: whole tiles)."""
    n_box = n + (tile_n - n % tile_n) % tile_n if ic == "glass" else n
    pos = 2.0 * uniform_positions(scene, 3, n_box, ic, tile_n)
    return pos[np.linalg.norm(pos, axis=1) < 1.0]


def energies(data: dict) -> dict:
    """Kinetic, thermal and (where the data has a potential) gravitational energy of particle data, E_pot =
    1/2 sum m phi, and their total."""
    mass, vel = data["mass"], data["vel"]
    e_kin = float(np.sum(0.5 * mass * np.sum(vel * vel, axis=1)))
    e_int = float(np.sum(mass * data["internal_energy"]))
    e_pot = float(0.5 * np.sum(mass * data["potential"])) if "potential" in data else 0.0
    return {"e_kin": e_kin, "e_int": e_int, "e_pot": e_pot, "e_tot": e_kin + e_int + e_pot}


def smoothing_length_guess(n_ngb: float, mass, rho, dim: int):
    """h0 = (N_ngb m / (V_d rho))^(1/d): the smoothing length that the constraint V_d h^d rho = N_ngb m gives
    for particles of mass ``mass`` at density ``rho`` (scalars or arrays), the engine's first guess."""
    return (n_ngb * mass / (kernels.UNIT_BALL_VOLUME[dim] * rho)) ** (1.0 / dim)


def radial_profile(r: np.ndarray, values: np.ndarray, bin_width: float, r_max: float):
    """Bin centres and mean values of ``values`` in shells of ``bin_width`` up to ``r_max`` (empty: NaN)."""
    edges = np.arange(0.0, r_max + bin_width, bin_width)
    index = np.digitize(r, edges) - 1
    ok = (index >= 0) & (index < len(edges) - 1)
    counts = np.bincount(index[ok], minlength=len(edges) - 1)
    sums = np.bincount(index[ok], weights=values[ok], minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    return 0.5 * (edges[1:] + edges[:-1]), mean


def _initial_state(particles, domain, parameters) -> dict:
    from ..simulation import Simulation

    return Simulation(particles, domain, parameters, **SETUP).particles()


def initial_state(particles, domain, parameters) -> dict:
    """The engine's particle arrays of a state with its density pass done (``Simulation.particles``), from a
    set-up run (``backends.SETUP``, whatever the run itself is on): the densities a scene's set-up needs."""
    return run_setup(_initial_state, particles, domain, parameters)
