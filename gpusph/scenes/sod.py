"""Sod shock tube (Sod 1978), periodic in x on [-1, 1) as SWIFT's SodShock_3D.

Dense state (rho, P) = (rho_l, p_l) = (1, 1) for x < 0 and thin state (0.125, 0.1) for x >= 0, v = 0, equal
particle masses; interfaces at x = 0 and x = +-1. In 3D the periodic cross-section is ``width`` dense-lattice
spacings wide (a few smoothing lengths), filled with a relaxed glass (``ic=glass``, default; as SWIFT) or
a cubic lattice (``ic=lattice``: lattice planes pulled apart by the rarefaction bias the density). The exact
Riemann solution holds around x = 0 for |x| < 0.5 until t = 0.2; the metric is the particle-mean L1 error of
density, velocity and pressure over |x| < 0.4.

``variant=toro3``: the strong-shock test 3 of Toro (2009, table 4.1): (rho, P) = (1, 1000) | (1, 0.01), v = 0,
gamma = 1.4, t_end = 0.012 (the left rarefaction's head, at the sound speed 37.4, reaches x = -0.45 then; the
waves from the interfaces at +-1 stay outside |x| < 0.4). Its shock has a pressure ratio of 4.6e4 (Mach 198
into the cold gas) and a thin post-shock shell of density 5.99 between the contact and the shock, which SPH
smears over a few smoothing lengths.
"""

from __future__ import annotations

import numpy as np

from ..analytic import riemann
from ..errors import UserError
from ..grid import Domain
from ..host import host_physics
from ..simulation import Parameters, Particles
from .base import Setup
from . import glass
from .common import check_dim, ic_positions
from .lattice import cubic_lattice

NAME = "sod"
DESCRIPTION = "Sod shock tube, periodic on [-1, 1) with interfaces at x = 0 and x = +-1 (t_end = 0.2)"
RESOLUTION_HELP = ("particles per unit length on the dense side (the thin side has rho_r/rho_l times as many per "
                   "unit volume); default 1280 in 1D, 64 in 3D")
DIMS = (1, 3)
DEFAULT_N = {1: 1280, 3: 64}
SETTINGS = {"rho_l": 1.0, "p_l": 1.0, "rho_r": 0.125, "p_r": 0.1, "width": 16, "x_metric": 0.4, "ic": "glass",
            "glass_tile": 8, "variant": "sod"}
# Initial states (rho_l, p_l, rho_r, p_r) and end time of the named variants.
VARIANTS = {"sod": ((1.0, 1.0, 0.125, 0.1), 0.2), "toro3": ((1.0, 1000.0, 1.0, 0.01), 0.012)}
STATE_KEYS = ("rho_l", "p_l", "rho_r", "p_r")
DEFAULT_PARAMETERS = {"gamma": 1.4}


def apply_variant(settings: dict) -> tuple[dict, float]:
    """The settings with the variant's initial states filled in, and the variant's end time."""
    if settings["variant"] not in VARIANTS:
        raise UserError(f"sod: variant must be one of {', '.join(VARIANTS)}, not '{settings['variant']}'")
    states, t_end = VARIANTS[settings["variant"]]
    if settings["variant"] == "sod":
        return settings, t_end
    default_states = VARIANTS["sod"][0]
    changed = [k for k, d in zip(STATE_KEYS, default_states) if settings[k] != d]
    if changed:
        raise UserError(f"sod: variant={settings['variant']} fixes the initial states; do not also set "
                        f"{', '.join(changed)}")
    return {**settings, **dict(zip(STATE_KEYS, states))}, t_end


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s, t_end = apply_variant(settings)
    check_dim(NAME, dim, DIMS)
    if not (s["rho_l"] > 0 and s["rho_r"] > 0 and s["p_l"] > 0 and s["p_r"] > 0):
        raise UserError("sod: densities and pressures must be positive")
    spacing_l = 1.0 / n
    # equal masses: the thin side's lattice spacing is (rho_l / rho_r)^(1/d) times larger
    ratio = (s["rho_l"] / s["rho_r"]) ** (1.0 / dim)
    spacing_r = spacing_l * ratio
    if abs(1.0 / spacing_r - round(1.0 / spacing_r)) > 1e-6 * n:
        raise UserError(f"sod: --n {n} does not give a whole number of thin-side particles per unit length "
                        f"(need n * (rho_r/rho_l)^(1/{dim}) to be an integer)")
    width = s["width"] * spacing_l
    if dim == 3 and abs(width / spacing_r - round(width / spacing_r)) > 1e-6:
        raise UserError("sod: width must hold a whole number of thin-side lattice cells")
    lo_l, hi_l = (-1.0, 0.0, 0.0), (0.0, width, width)
    lo_r, hi_r = (0.0, 0.0, 0.0), (1.0, width, width)

    def lattices():
        return cubic_lattice(lo_l, hi_l, spacing_l, dim), cubic_lattice(lo_r, hi_r, spacing_r, dim)

    def glass_tiles():
        # SWIFT's SodShock_3D does the same with its glass files: one periodic glass tile of glass_tile^3
        # particles, at the dense spacing on the left and scaled up (equal masses) on the right
        unit = glass.glass(dim, s["glass_tile"])
        return (glass.tile(unit, s["glass_tile"] * spacing_l, lo_l, hi_l, dim),
                glass.tile(unit, s["glass_tile"] * spacing_r, lo_r, hi_r, dim))

    left, right = ic_positions(NAME, s["ic"], dim, lattices, glass_tiles,
                               f"sod: --n {n}, width {s['width']} and glass_tile {s['glass_tile']} must give whole "
                               "glass tiles on both sides ({reason})")
    pos = np.concatenate([left, right])
    n_total = len(pos)
    mass = np.full(n_total, s["rho_l"] * spacing_l ** dim)
    rho = np.concatenate([np.full(len(left), s["rho_l"]), np.full(len(right), s["rho_r"])])
    pressure = np.concatenate([np.full(len(left), s["p_l"]), np.full(len(right), s["p_r"])])
    spacing = np.where(pos[:, 0] < 0, spacing_l, spacing_r)
    gamma = parameters.gamma
    entropy = host_physics(dim).entropy_from_pressure(pressure, rho, gamma)
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=2.3 * spacing)

    periodic = (True, True, True) if dim == 3 else (True, False, False)
    size = (2.0, width, width) if dim == 3 else (2.0, 0.0, 0.0)
    domain = Domain(dim=dim, lower=(-1.0, 0.0, 0.0), size=size, periodic=periodic)

    def compare(data: dict, time: float) -> dict:
        return sod_errors(data, time, gamma, s)

    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=t_end, snap_every=t_end / 4,
                 compare=compare, info={"n_particles": n_total}, settings=s)


def sod_errors(data: dict, time: float, gamma: float, s: dict) -> dict:
    """Particle-mean L1 errors of rho, v_x, P against the exact solution over |x| < x_metric."""
    x = data["pos"][:, 0]
    sel = np.abs(x) < s["x_metric"]
    rho, vel, p = riemann.sample(s["rho_l"], 0.0, s["p_l"], s["rho_r"], 0.0, s["p_r"], gamma, x[sel], time)
    return {
        "L1_density": float(np.mean(np.abs(data["rho"][sel] - rho))),
        "L1_velocity": float(np.mean(np.abs(data["vel"][sel, 0] - vel))),
        "L1_pressure": float(np.mean(np.abs(data["pressure"][sel] - p))),
        "n_metric": int(sel.sum()),
    }
