"""Hydrostatic square (Saitoh & Makino 2013): a dense square in pressure balance, 2D periodic unit box.

Density ``rho_in`` = 4 inside the central square of side ``side`` = 0.5 ([0.25, 0.75)^2), ``rho_out`` = 1
outside, pressure P = 2.5 everywhere, v = 0, gamma = 5/3. The exact solution is the initial state: nothing
should move. Standard (density-entropy) SPH smooths the density across the contact, so the pressure
P_i = A_i rho_i^gamma of the particles next to it is wrong, the "surface tension" pulls the square into a
rounded blob, and particles of the two phases open a gap (Saitoh & Makino 2013, figs. 4-5).

Particles: ``masses=equal`` (default): equal masses, square lattices of spacing 1/(2n) inside and 1/n outside
(density ratio 4 = 2^2); ``masses=spacing``: one lattice of spacing 1/n everywhere with 4x heavier particles
inside. ``--n`` is the number of outside particles per unit length.

Metrics (particles identified by their ids):

* ``interface_displacement``: mean distance that the dense particles of the outermost ring of the square (the
  interface) have moved since t = 0 (periodic nearest image), in box units; ``interface_displacement_max``;
* ``interface_normal_shift``: mean |s(t) - s(0)| over the same ring, with s = max(|x - 1/2|, |y - 1/2|) the
  distance from the centre in the square's own (L-infinity) norm: the motion across the square's edge, which
  is what rounding does (sliding along an edge is not counted);
* ``dense_displacement``: mean displacement of all dense particles; ``velocity_rms``: rms speed of all
  particles (the exact solution has none);
* ``corner_fill``: dense particles now in the four corner squares of side ``corner`` = 0.05 just inside the
  square's corners (both |x - 1/2| and |y - 1/2| between side/2 - corner and side/2), relative to their
  number at t = 0 (1: corners intact; a rounded blob empties them).
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from ..grid import Domain
from ..host import host_physics
from ..simulation import Parameters, Particles
from .base import Setup
from .common import check_dim, smoothing_length_guess
from .lattice import cubic_lattice

NAME = "square"
DESCRIPTION = ("Hydrostatic square (Saitoh & Makino 2013): density 4 inside a square of side 0.5, 1 outside, "
               "P = 2.5, 2D periodic unit box (t_end = 2)")
RESOLUTION_HELP = ("particles per unit length outside the square (default 64; equal masses put 2n per unit length "
                   "inside; n * side must be even)")
DIMS = (2,)
DEFAULT_N = {2: 64}
SETTINGS = {"rho_in": 4.0, "rho_out": 1.0, "pressure": 2.5, "side": 0.5, "masses": "equal", "corner": 0.05}
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0}


def linf_radius(pos: np.ndarray) -> np.ndarray:
    """max(|x - 1/2|, |y - 1/2|), periodic."""
    d = pos[:, :2] - 0.5
    d -= np.round(d)
    return np.max(np.abs(d), axis=1)


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    if not (s["rho_in"] > 0 and s["rho_out"] > 0 and s["pressure"] > 0):
        raise UserError("square: densities and pressure must be positive")
    if not 0 < s["side"] < 1:
        raise UserError("square: side must be in (0, 1)")
    lo, hi = 0.5 - 0.5 * s["side"], 0.5 + 0.5 * s["side"]
    spacing_out = 1.0 / n
    cells = s["side"] * n
    if abs(cells - round(cells)) > 1e-9 or round(cells) % 2:
        raise UserError(f"square: --n {n} times side {s['side']} must be an even whole number")
    if s["masses"] == "equal":
        ratio = np.sqrt(s["rho_in"] / s["rho_out"])
        if abs(ratio - round(ratio)) > 1e-9:
            raise UserError("square: masses=equal needs sqrt(rho_in / rho_out) to be a whole number "
                            "(or use --set masses=spacing)")
        spacing_in = spacing_out / round(ratio)
    elif s["masses"] == "spacing":
        spacing_in = spacing_out
    else:
        raise UserError(f"square: masses must be 'equal' or 'spacing', not '{s['masses']}'")
    inner = cubic_lattice((lo, lo, 0.0), (hi, hi, 0.0), spacing_in, 2)
    outer = cubic_lattice((0.0, 0.0, 0.0), (1.0, 1.0, 0.0), spacing_out, 2)
    in_square = np.all((outer[:, :2] >= lo) & (outer[:, :2] < hi), axis=1)
    outer = outer[~in_square]
    pos = np.concatenate([inner, outer])
    n_in, n_total = len(inner), len(inner) + len(outer)
    mass = np.concatenate([np.full(n_in, s["rho_in"] * spacing_in ** 2),
                           np.full(len(outer), s["rho_out"] * spacing_out ** 2)])
    rho = np.concatenate([np.full(n_in, s["rho_in"]), np.full(len(outer), s["rho_out"])])
    gamma = parameters.gamma
    entropy = host_physics(2).entropy_from_pressure(np.full(n_total, s["pressure"]), rho, gamma)
    h0 = smoothing_length_guess(parameters.neighbour_number(2), np.mean(mass), rho, 2)
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=h0)
    domain = Domain(dim=2, lower=(0.0, 0.0, 0.0), size=(1.0, 1.0, 0.0), periodic=(True, True, False))

    s0 = linf_radius(inner)
    ring = np.flatnonzero(s0 > 0.5 * s["side"] - spacing_in)  # ids of the outermost dense ring
    corner_lo = 0.5 * s["side"] - s["corner"]
    corner_count = int(np.sum(corner_mask(inner, corner_lo, 0.5 * s["side"])))
    initial = pos.copy()

    def compare(data: dict, time: float) -> dict:
        return square_metrics(data, initial, n_in, ring, s0, corner_lo, 0.5 * s["side"], corner_count)

    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=2.0, snap_every=0.5,
                 compare=compare, info={"n_particles": n_total, "n_dense": n_in, "n_interface": int(len(ring))})


def corner_mask(pos: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Points in the four corner squares lo < |x - 1/2|, |y - 1/2| < hi (periodic)."""
    d = pos[:, :2] - 0.5
    d -= np.round(d)
    a = np.abs(d)
    return np.all((a > lo) & (a < hi), axis=1)


def square_metrics(data: dict, initial: np.ndarray, n_in: int, ring: np.ndarray, s0: np.ndarray,
                   corner_lo: float, half: float, corner_count: int) -> dict:
    order = np.argsort(data["ids"])
    pos, vel = data["pos"][order], data["vel"][order]
    step = pos[:, :2] - initial[:, :2]
    step -= np.round(step)  # periodic nearest image (unit box)
    moved = np.sqrt(np.sum(step * step, axis=1))
    dense = pos[:n_in]
    s_now = linf_radius(dense)
    return {
        "interface_displacement": float(np.mean(moved[ring])),
        "interface_displacement_max": float(np.max(moved[ring])),
        "interface_normal_shift": float(np.mean(np.abs(s_now[ring] - s0[ring]))),
        "dense_displacement": float(np.mean(moved[:n_in])),
        "velocity_rms": float(np.sqrt(np.mean(np.sum(vel * vel, axis=1)))),
        "corner_fill": float(np.sum(corner_mask(dense, corner_lo, half)) / max(corner_count, 1)),
    }
