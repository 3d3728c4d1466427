"""Domain decomposition: coarse cells along a Morton curve, split into ranks of equal load, and the halo.

The box is cut into coarse cells of edge at least the halo width w (at least the largest smoothing length any
particle can reach in the next step). Each cell belongs to one rank: the cells in Morton (Z-curve) order are cut
into R runs of equal weight (the load of the cell's particles, which the caller gives: their count, or their
updates per synchronisation interval), so a rank's domain is compact and its boundary short. A
particle is a halo particle of rank r when its coarse cell touches (shares a face, edge or corner with, across
periodic boundaries too) a cell of r: every pair closer than w then has both particles on the rank that owns
either, so each rank finds every neighbour of its own particles, r_ij < max(h_i, h_j) included, exactly as the
single process does. Everything here is NumPy on the host and identical on every rank (it is computed from
all-reduced inputs), so it is tested without MPI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MAX_COARSE_CELLS = 1 << 21  # the load histogram is all-reduced each step: keep it small (cells grow instead)
MORTON_BITS = 21  # per axis: 3 x 21 bits fit an int64 key
# coarse cells are planned this much wider than the halo needs, so that the grid (and the cut) lasts while the
# smoothing lengths grow by as much
CELL_SLACK = 1.25


@dataclass(frozen=True)
class CoarseGrid:
    """Cells of edge ``edge`` (per axis) from ``lower``, ``ncell`` per axis; periodic axes wrap."""

    dim: int
    lower: tuple[float, float, float]
    edge: tuple[float, float, float]
    ncell: tuple[int, int, int]
    periodic: tuple[bool, bool, bool]

    @property
    def count(self) -> int:
        return self.ncell[0] * self.ncell[1] * self.ncell[2]

    def coordinates(self, pos: np.ndarray) -> np.ndarray:
        """(N, 3) cell coordinates of positions (wrapped on periodic axes, clamped on open ones)."""
        c = np.zeros((len(pos), 3), dtype=np.int64)
        for a in range(self.dim):
            k = np.floor((pos[:, a] - self.lower[a]) / self.edge[a]).astype(np.int64)
            c[:, a] = np.mod(k, self.ncell[a]) if self.periodic[a] else np.clip(k, 0, self.ncell[a] - 1)
        return c

    def flat(self, c: np.ndarray) -> np.ndarray:
        return (c[:, 2] * self.ncell[1] + c[:, 1]) * self.ncell[0] + c[:, 0]

    def cells(self, pos: np.ndarray) -> np.ndarray:
        return self.flat(self.coordinates(pos))

    def morton_order(self) -> np.ndarray:
        """Every cell's flat index, in Morton order of its coordinates."""
        flat = np.arange(self.count, dtype=np.int64)
        c = np.stack([flat % self.ncell[0], (flat // self.ncell[0]) % self.ncell[1],
                      flat // (self.ncell[0] * self.ncell[1])], axis=1)
        key = np.zeros(self.count, dtype=np.int64)
        for bit in range(MORTON_BITS):
            for a in range(self.dim):
                key |= ((c[:, a] >> bit) & 1) << (self.dim * bit + a)
        return flat[np.argsort(key, kind="stable")]

    def touching(self, c: np.ndarray) -> list[np.ndarray]:
        """The flat indices of the cells touching each cell of ``c`` (the 3^dim block about it, itself
        included), one array per offset."""
        out = []
        for offset in np.ndindex(*(3,) * self.dim):
            shifted = c.copy()
            for a in range(self.dim):
                k = c[:, a] + offset[a] - 1
                shifted[:, a] = np.mod(k, self.ncell[a]) if self.periodic[a] else np.clip(k, 0, self.ncell[a] - 1)
            out.append(self.flat(shifted))
        return out


def plan_coarse(domain, bbox_lo, bbox_hi, width: float) -> CoarseGrid:
    """Coarse cells of edge at least ``width``: periodic axes split into whole cells, open axes over the
    particles' bounding box and a cell more on either side, cells wider where there would be more than
    MAX_COARSE_CELLS."""
    target = width
    while True:
        lower, edge, ncell = [], [], []
        for a in range(3):
            if a >= domain.dim:
                lower.append(0.0), edge.append(1.0), ncell.append(1)
            elif domain.periodic[a]:
                n = max(1, math.floor(domain.size[a] / target))
                lower.append(domain.lower[a]), edge.append(domain.size[a] / n), ncell.append(n)
            else:  # a cell's margin beyond the particles on either side: the grid lasts while they spread
                extent = max(float(bbox_hi[a] - bbox_lo[a]), 0.0) + 2 * target
                lower.append(float(bbox_lo[a]) - target), edge.append(target)
                ncell.append(math.floor(extent / target) + 1)
        grid = CoarseGrid(domain.dim, tuple(lower), tuple(edge), tuple(ncell), tuple(domain.periodic))
        if grid.count <= MAX_COARSE_CELLS:
            return grid
        target *= 1.25


class Decomposition:
    """The coarse grid, which rank owns each of its cells, and when to cut anew.

    ``update`` keeps the grid while the halo width fits its cells and the particles its open axes, and keeps the
    cut while the load of the most loaded rank is within ``threshold`` of the mean; otherwise it re-plans and
    re-cuts (the rebalancing). Every rank calls it with the same all-reduced inputs and gets the same result."""

    def __init__(self, domain, ranks: int, threshold: float = 0.05):
        self.domain, self.ranks, self.threshold = domain, ranks, threshold
        self.grid: CoarseGrid | None = None
        self.owner: np.ndarray | None = None  # rank of each coarse cell
        self.rebalances = 0

    def fits(self, bbox_lo, bbox_hi, width: float) -> bool:
        g = self.grid
        if g is None:
            return False
        for a in range(self.domain.dim):
            if width > g.edge[a] or (not g.periodic[a] and (
                    bbox_lo[a] < g.lower[a] or bbox_hi[a] >= g.lower[a] + g.edge[a] * g.ncell[a]
                    or g.edge[a] > 2 * width)):
                return False
        return True

    def plan(self, bbox_lo, bbox_hi, width: float) -> None:
        self.grid = plan_coarse(self.domain, bbox_lo, bbox_hi, CELL_SLACK * width)
        self.owner = None

    def imbalance(self, histogram: np.ndarray, owner: np.ndarray | None = None) -> float:
        """The most loaded rank's load over the mean, less 1 (under the cut ``owner``, else the current one)."""
        loads = np.bincount(self.owner if owner is None else owner, weights=histogram, minlength=self.ranks)
        mean = loads.sum() / self.ranks
        return float(loads.max() / mean - 1.0) if mean > 0 else 0.0

    def cut(self, histogram: np.ndarray) -> None:
        self._set_owner(self._cut_of(histogram))

    def _cut_of(self, histogram: np.ndarray) -> np.ndarray:
        """Cells in Morton order, cut into runs of equal weight: a cell goes to the rank its weight's midpoint
        falls in."""
        order = self.grid.morton_order()
        weight = histogram[order].astype(np.float64)
        total = weight.sum()
        midpoint = np.cumsum(weight) - 0.5 * weight
        rank = np.minimum((midpoint * self.ranks / max(total, 1e-300)).astype(np.int64), self.ranks - 1)
        if total == 0:
            rank = np.minimum(np.arange(len(order)) * self.ranks // max(len(order), 1), self.ranks - 1)
        owner = np.empty(self.grid.count, dtype=np.int64)
        owner[order] = rank
        return owner

    def _set_owner(self, owner: np.ndarray) -> None:
        self.owner = owner
        # the ranks each cell touches (its own among them): a particle is needed wherever its cell is
        c = np.stack(np.unravel_index(np.arange(self.grid.count), self.grid.ncell, order="F"), axis=1)
        self.cell_needed = np.zeros((self.grid.count, self.ranks), dtype=bool)
        rows = np.arange(self.grid.count)
        for cells in self.grid.touching(c):
            self.cell_needed[rows, self.owner[cells]] = True
        self.rebalances += 1

    def update(self, histogram_of, bbox_lo, bbox_hi, width: float) -> None:
        """Re-plan where the grid no longer serves, re-cut where the load is out of balance. ``histogram_of``
        (grid -> particles per coarse cell, every rank's summed) is called once the grid is known."""
        if not self.fits(bbox_lo, bbox_hi, width):
            self.plan(bbox_lo, bbox_hi, width)
        histogram = histogram_of(self.grid)
        if self.owner is None:
            self.cut(histogram)
            return
        current = self.imbalance(histogram)
        if current > self.threshold:
            # a new cut only where it balances clearly better: few particles per coarse cell (a small run) may
            # not allow the threshold at all, and a cut that gains nothing would only move particles
            owner = self._cut_of(histogram)
            if self.imbalance(histogram, owner) < current - 0.5 * self.threshold:
                self._set_owner(owner)

    def owners(self, pos: np.ndarray) -> np.ndarray:
        return self.owner[self.grid.cells(pos)]

    def halo(self, pos: np.ndarray) -> np.ndarray:
        """(N, R) booleans: whether each particle is needed by each rank (its own or a halo particle there)."""
        return self.cell_needed[self.grid.cells(pos)]
