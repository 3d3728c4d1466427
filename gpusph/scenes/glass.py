"""Glass initial conditions: particles relaxed by the code itself into a disordered, uniform, periodic tile.

Lattices bias SPH: when a flow stretches a lattice along one axis (a rarefaction, a shock), the planes of
particles move apart and the density estimate with ~48 neighbours is off by tens of percent in 3D. A glass
has no preferred direction. It is made as SWIFT's and GADGET's glass files are, but with SPH pressure forces:
random points in a periodic unit box, uniform entropy, evolved with the velocities damped after every step
until the density is uniform. The result is cached on disk (``$GPUSPH_CACHE`` or ``~/.cache/gpusph``), so it
is made once per machine.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

from ..backends import SETUP, run_setup
from ..errors import UserError
from ..grid import Domain
from ..io.diagnostics import atomic_path
from ..physics import kernels


def cache_dir() -> str:
    return os.environ.get("GPUSPH_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "gpusph")


def relax_glass(dim: int, per_side: int, seed: int = 0, steps: int = 300, damping: float = 0.2) -> np.ndarray:
    """Positions (N, 3) of a periodic glass of per_side^dim particles in the unit box [0, 1)^dim (a set-up run:
    ``backends.SETUP``)."""
    from ..simulation import Parameters, Particles, Simulation

    rng = np.random.default_rng(seed)
    n = per_side ** dim
    pos = np.zeros((n, 3))
    pos[:, :dim] = rng.random((n, dim))
    domain = Domain(dim, (0.0, 0.0, 0.0), tuple(1.0 if a < dim else 0.0 for a in range(3)),
                    tuple(a < dim for a in range(3)))
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=np.full(n, 1.0 / n), entropy=np.ones(n),
                          h=np.full(n, 2.5 / per_side))
    # the single grid (grid_levels=1): the relaxation's bits, and so every glass, stay those of earlier versions
    sim = Simulation(particles, domain, Parameters(gamma=5.0 / 3.0, courant=0.2, grid_levels=1), **SETUP)
    for _ in range(steps):
        sim.step(sim.last.dt_next)
        sim.scale_velocities(1.0 - damping)
    data = sim.particles()
    order = np.argsort(data["ids"])
    return data["pos"][order]


def smallest_tile(dim: int) -> int:
    """The fewest particles per side a glass tile can be relaxed with: h of the default neighbour number,
    (N_ngb / V_d)^(1/d) spacings, below half the tile with 30% to spare for the random start's voids."""
    return math.ceil(2.0 * (kernels.DEFAULT_NEIGHBOURS[dim] / kernels.UNIT_BALL_VOLUME[dim]) ** (1.0 / dim) * 1.3)


def glass(dim: int, per_side: int, seed: int = 0) -> np.ndarray:
    """The cached glass tile (made on first use; a cached file that does not load as the tile is made anew, and
    a cache that cannot be written only costs the next run the relaxation)."""
    path = os.path.join(cache_dir(), f"glass_{dim}d_{per_side}_seed{seed}.npy")
    if os.path.exists(path):
        try:
            positions = np.load(path)
            if positions.shape == (per_side ** dim, 3) and np.all(np.isfinite(positions)):
                return positions
        except (OSError, ValueError, EOFError):  # truncated or not an array: made anew below
            pass
    try:
        positions = run_setup(relax_glass, dim, per_side, seed)
    except UserError as error:
        if "half the periodic box" not in str(error):
            raise
        raise UserError(f"glass_tile = {per_side} is too small: a tile of {per_side}^{dim} random points cannot give "
                        f"each particle its {kernels.DEFAULT_NEIGHBOURS[dim]:g} neighbours within half the tile; "
                        f"use glass_tile >= {smallest_tile(dim)} (or --set ic=lattice)") from None
    try:
        os.makedirs(cache_dir(), exist_ok=True)
        with atomic_path(path) as tmp:
            np.save(tmp, positions)
    except OSError as error:  # a read-only or full cache: the run goes on with the glass it made
        sys.stderr.write(f"gpusph: warning: cannot cache the glass tile in {cache_dir()} ({error.strerror or error});"
                         " it will be made again next time (set GPUSPH_CACHE to a writable directory)\n")
    return positions


def tile(unit: np.ndarray, tile_size: float, lower, upper, dim: int) -> np.ndarray:
    """Copies of a unit-box tile scaled to ``tile_size`` filling [lower, upper) (whole tiles on each axis)."""
    counts = []
    for axis in range(3):
        if axis < dim:
            count = (upper[axis] - lower[axis]) / tile_size
            if abs(count - round(count)) > 1e-9:
                raise ValueError(f"the region is not a whole number of glass tiles on axis {axis}")
            counts.append(int(round(count)))
        else:
            counts.append(1)
    offsets = np.stack(np.meshgrid(*[np.arange(c) for c in counts], indexing="ij"), axis=-1).reshape(-1, 3)
    pos = (unit[None, :, :] + offsets[:, None, :]) * tile_size
    pos = pos.reshape(-1, 3) + np.asarray(lower, dtype=float)
    pos[:, dim:] = 0.0
    return pos
