"""Springel's mixing Gedankenexperiment (Springel's 2010/2014 SPH lecture notes), evaluated with the code's own
density estimate.

Two phases at equal pressure P = 2/3 (gamma = 5/3) fill a periodic unit box: a dense phase of entropy
A_1 = 1/48 (rho_1 = (P/A_1)^(1/gamma) = 8) in x < 1/2 and a thin phase of A_2 = 2/3 (rho_2 = 1) in x >= 1/2:
total mass 9/2, thermal energy E_therm = int A rho^(gamma-1)/(gamma-1) dm = P V/(gamma-1) = 1. The lecture then
mixes the particles keeping their entropies: every particle estimates the mean density 9/2, so
E_therm = (M_1 A_1 + M_2 A_2) (9/2)^(2/3) / (2/3) = (5/8)(9/2)^(2/3) = 1.70: mixing at fixed entropies is
energetically forbidden. Mixing slowly at constant energy instead needs the common entropy
A_bar = (2/3) u_bar / rho_bar^(2/3) = 2^(8/3)/3^(13/3) = 0.054 and the entropy change
Delta S = M ln A_bar - (M_1 ln A_1 + M_2 ln A_2) = 2.58 (the lecture quotes 2.55) that SPH never generates.

Here the numbers come from the code, not from the ideal densities. Equal particle masses: cubic lattices
(or tiled glasses, ``ic=glass``) of spacing 1/n (dense) and (rho_1/rho_2)^(1/d)/n (thin: 2/n in 3D, 8/n in
1D; hence 3D and 1D, where that ratio is a whole number). The run's own density pass gives the densities of
the separated state, hence E_therm before mixing. The mixed state puts the same particles (masses,
entropies) at uniform positions -- a rectangular lattice of nx x ny x nz = N points as close to cubic as N
allows (``mixed=lattice``, default: all particles see the same neighbourhood, so all estimate the same
density, as in the lecture) or uniformly random points (``mixed=random``: Poisson noise biases the SPH density
upwards) -- with the species assigned by a random permutation (random-number ``seed``). Its densities come
from the engine's density pass too (a set-up run on the mixed particles, on ``backends.SETUP`` whatever the
run is on: the two frameworks agree to round-off).

The default end time is 0 (nothing to evolve: ``gpusph run mixing`` prints the numbers); with
``--t-end T > 0`` the separated state is evolved and compared again at T with the entropies it then has.

Metrics: ``E_therm_separated`` (lecture: 1), ``E_therm_mixed`` (lecture: 1.70), ``entropy_change`` (lecture:
2.58), ``A_bar`` (0.054), ``rho_mixed_mean`` (9/2) and ``E_therm_separated_lecture``, ``E_therm_mixed_lecture``,
``A_bar_lecture``, ``entropy_change_lecture``, ``rho_mixed_lecture``: the lecture's formulas evaluated with the
exact densities.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import UserError
from ..grid import Domain
from ..physics import kernels
from ..simulation import Parameters, Particles
from .base import Setup
from . import glass
from .common import check_dim, ic_positions, initial_state, smoothing_length_guess
from .lattice import cubic_lattice

NAME = "mixing"
DESCRIPTION = ("Springel's mixing Gedankenexperiment: two phases at P = 2/3 with A = 1/48 and 2/3, thermal energy "
               "before (1) and after mixing at fixed entropies (1.70), entropy needed to mix (2.58) (t_end = 0)")
RESOLUTION_HELP = ("dense-phase particles per unit length (default 64 in 3D, 4096 in 1D; the thin phase has "
                   "(rho_1/rho_2)^(1/d) times fewer)")
DIMS = (3, 1)
DEFAULT_N = {3: 64, 1: 4096}
SETTINGS = {"pressure": 2.0 / 3.0, "a_dense": 1.0 / 48.0, "a_thin": 2.0 / 3.0, "ic": "lattice", "glass_tile": 8,
            "mixed": "lattice", "seed": 0}
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0}


def near_cubic_shape(count: int, dim: int) -> tuple[int, ...]:
    """nx >= ny >= nz with nx ny nz = count and the smallest nx / nz (1D: (count,))."""
    if dim == 1:
        return (count,)
    best = None
    for nz in range(1, int(round(count ** (1.0 / 3.0))) + 2):
        if count % nz:
            continue
        rest = count // nz
        for ny in range(nz, int(math.isqrt(rest)) + 1):
            if rest % ny:
                continue
            nx = rest // ny
            if nx < ny:
                continue
            if best is None or nx / nz < best[0] / best[2]:
                best = (nx, ny, nz)
    return best


def phase_positions(dim: int, n: int, ratio: int, ic: str, glass_tile: int) -> tuple[np.ndarray, np.ndarray]:
    dense_box = ((0.0, 0.0, 0.0), (0.5, 1.0, 1.0))
    thin_box = ((0.5, 0.0, 0.0), (1.0, 1.0, 1.0))

    def lattices():
        return cubic_lattice(*dense_box, 1.0 / n, dim), cubic_lattice(*thin_box, ratio / n, dim)

    def glass_tiles():
        unit = glass.glass(dim, glass_tile)
        return (glass.tile(unit, glass_tile / n, *dense_box, dim),
                glass.tile(unit, ratio * glass_tile / n, *thin_box, dim))

    return ic_positions(NAME, ic, dim, lattices, glass_tiles,
                        f"mixing: --n {n} must give whole glass tiles of {glass_tile} particles per side in both "
                        "halves")


def mixed_positions(dim: int, count: int, kind: str, rng: np.random.Generator) -> np.ndarray:
    if kind == "random":
        pos = np.zeros((count, 3))
        pos[:, :dim] = rng.random((count, dim))
        return pos
    if kind != "lattice":
        raise UserError(f"mixing: mixed must be 'lattice' or 'random', not '{kind}'")
    shape = near_cubic_shape(count, dim)
    axes = [(np.arange(k) + 0.5) / k for k in shape] + [np.zeros(1)] * (3 - dim)
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS, "equal masses need a whole-number spacing ratio")
    if not (s["pressure"] > 0 and s["a_dense"] > 0 and s["a_thin"] > 0):
        raise UserError("mixing: pressure and entropies must be positive")
    gamma = parameters.gamma
    rho_dense = (s["pressure"] / s["a_dense"]) ** (1.0 / gamma)
    rho_thin = (s["pressure"] / s["a_thin"]) ** (1.0 / gamma)
    ratio_real = (rho_dense / rho_thin) ** (1.0 / dim)
    ratio = int(round(ratio_real))
    if abs(ratio_real - ratio) > 1e-6 or ratio < 1:
        raise UserError(f"mixing: (rho_dense/rho_thin)^(1/{dim}) = {ratio_real:.6g} must be a whole number for equal "
                        "masses")
    if (n // 2) * 2 != n or (n // (2 * ratio)) * 2 * ratio != n:
        raise UserError(f"mixing: --n {n} must be a multiple of {2 * ratio}")
    dense, thin = phase_positions(dim, n, ratio, s["ic"], s["glass_tile"])
    pos = np.concatenate([dense, thin])
    n_total = len(pos)
    mass = np.full(n_total, rho_dense / n ** dim)
    entropy = np.concatenate([np.full(len(dense), s["a_dense"]), np.full(len(thin), s["a_thin"])])
    n_ngb = parameters.neighbour_number(dim)
    rho_guess = np.concatenate([np.full(len(dense), rho_dense), np.full(len(thin), rho_thin)])
    h0 = smoothing_length_guess(n_ngb, mass, rho_guess, dim)
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=h0)
    domain = Domain(dim=dim, lower=(0.0, 0.0, 0.0), size=tuple(1.0 if a < dim else 0.0 for a in range(3)),
                    periodic=tuple(a < dim for a in range(3)))

    # the mixed state: the same particles at uniform positions, species by a random permutation
    rng = np.random.default_rng(s["seed"])
    spots = mixed_positions(dim, n_total, s["mixed"], rng)
    place = rng.permutation(n_total)  # particle with id i sits at spots[place[i]]
    mixed = Particles(pos=spots[place], vel=np.zeros((n_total, 3)), mass=mass, entropy=entropy,
                      h=np.full(n_total, (n_ngb * mass[0] / (kernels.UNIT_BALL_VOLUME[dim] * np.mean(mass) * n_total))
                                ** (1.0 / dim)))
    data = initial_state(mixed, domain, parameters)
    rho_mixed = np.empty(n_total)
    rho_mixed[data["ids"]] = data["rho"]  # by particle id

    # the lecture's formulas with the exact densities (M_k = rho_k V_k)
    volume_dense = 0.5
    m1, m2 = rho_dense * volume_dense, rho_thin * (1.0 - volume_dense)
    total = m1 + m2
    e_lecture = (m1 * s["a_dense"] + m2 * s["a_thin"]) * total ** (gamma - 1.0) / (gamma - 1.0)
    e_before_exact = s["pressure"] / (gamma - 1.0)
    a_bar_lecture = (gamma - 1.0) * e_before_exact / (total * total ** (gamma - 1.0))
    ds_lecture = total * math.log(a_bar_lecture) - (m1 * math.log(s["a_dense"]) + m2 * math.log(s["a_thin"]))
    reference = {"E_therm_separated_lecture": e_before_exact, "E_therm_mixed_lecture": e_lecture,
                 "A_bar_lecture": a_bar_lecture, "entropy_change_lecture": ds_lecture, "rho_mixed_lecture": total}

    def compare(data: dict, time: float) -> dict:
        return mixing_metrics(data, rho_mixed, gamma, reference)

    info = {"n_particles": n_total, "n_dense": len(dense), "n_thin": len(thin), "rho_mixed": rho_mixed,
            "mixed_particles": mixed, "mixed_shape": near_cubic_shape(n_total, dim) if s["mixed"] == "lattice" else None}
    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=0.0, snap_every=1.0,
                 compare=compare, info=info)


def mixing_metrics(data: dict, rho_mixed: np.ndarray, gamma: float, reference: dict) -> dict:
    """E_therm now and after mixing at fixed entropies, the entropy that mixing at fixed energy needs."""
    order = np.argsort(data["ids"])
    mass, entropy = data["mass"][order], data["entropy"][order]
    e_before = float(np.sum(mass * data["internal_energy"][order]))
    weight = mass * rho_mixed ** (gamma - 1.0) / (gamma - 1.0)
    e_mixed = float(np.sum(weight * entropy))
    a_bar = e_before / float(np.sum(weight))
    total = float(np.sum(mass))
    ds = total * math.log(a_bar) - float(np.sum(mass * np.log(entropy)))
    return {"E_therm_separated": e_before, "E_therm_mixed": e_mixed, "entropy_change": ds, "A_bar": a_bar,
            "rho_mixed_mean": float(np.mean(rho_mixed)), "rho_mixed_spread": float(np.std(rho_mixed)),
            **reference}
