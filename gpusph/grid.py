"""Planning the hash grid (host side): cell sizes, counts and the stencil of visited cells.

The cell edge is at least the largest smoothing length, so every neighbour j with r_ij < max(h_i, h_j) lies
in the 3^d cells around particle i (the seed: the hydro force needs all j with r_ij < max(h_i, h_j)).
On a periodic axis with fewer than three cells the stencil shrinks so that no cell is visited twice, and
the reach is then half the period (nearest-image convention). Open axes span the particles' bounding box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Domain:
    """The simulation box: lower corner, edge lengths and periodicity of each of the 3 axes."""

    dim: int
    lower: tuple[float, float, float]
    size: tuple[float, float, float]
    periodic: tuple[bool, bool, bool]

    def __post_init__(self):
        if self.dim not in (1, 2, 3):
            raise ValueError(f"dimension must be 1, 2 or 3, not {self.dim}")
        for axis in range(self.dim):
            if self.periodic[axis] and not self.size[axis] > 0:
                raise ValueError(f"periodic axis {axis} needs a positive box size")

    @property
    def upper(self) -> tuple[float, float, float]:
        return tuple(lo + s for lo, s in zip(self.lower, self.size))


@dataclass(frozen=True)
class GridPlan:
    lower: tuple[float, float, float]
    inv_cell: tuple[float, float, float]
    ncell: tuple[int, int, int]
    stencil_lo: tuple[int, int, int]
    stencil_hi: tuple[int, int, int]
    reach: float  # the largest h the grid serves

    @property
    def ncells(self) -> int:
        return self.ncell[0] * self.ncell[1] * self.ncell[2]


def plan_grid(domain: Domain, h_needed: float, bbox_lo, bbox_hi, max_cells: int) -> GridPlan:
    """Cells of edge >= h_needed (larger if needed to keep at most ``max_cells`` cells)."""
    lower, inv_cell, ncell, st_lo, st_hi, reaches = [], [], [], [], [], []
    open_extent = {}
    for axis in range(3):
        if axis < domain.dim and not domain.periodic[axis]:
            open_extent[axis] = max(float(bbox_hi[axis] - bbox_lo[axis]), 0.0)
    cell_open = h_needed
    if open_extent:
        cells_open = np.prod([math.floor(e / cell_open) + 1 for e in open_extent.values()])
        periodic_cells = np.prod([max(1, math.floor(domain.size[a] / h_needed)) for a in range(domain.dim)
                                  if domain.periodic[a]] or [1])
        budget = max(1, max_cells // int(periodic_cells))
        if cells_open > budget:
            cell_open *= (cells_open / budget) ** (1.0 / len(open_extent)) * 1.001
    for axis in range(3):
        if axis >= domain.dim:
            lower.append(0.0), inv_cell.append(1.0), ncell.append(1), st_lo.append(0), st_hi.append(0)
        elif domain.periodic[axis]:
            length = domain.size[axis]
            n = max(1, math.floor(length / h_needed))
            lower.append(domain.lower[axis]), inv_cell.append(n / length), ncell.append(n)
            if n >= 3:
                st_lo.append(-1), st_hi.append(1), reaches.append(length / n)
            else:
                st_lo.append(0), st_hi.append(n - 1), reaches.append(0.5 * length)
        else:
            n = math.floor(open_extent[axis] / cell_open) + 1
            lower.append(float(bbox_lo[axis])), inv_cell.append(1.0 / cell_open), ncell.append(n)
            st_lo.append(-1), st_hi.append(1), reaches.append(cell_open)
    return GridPlan(tuple(lower), tuple(inv_cell), tuple(ncell), tuple(st_lo), tuple(st_hi), min(reaches))
