"""Planning the hash grid (host side): cell sizes and counts.

Cells are a fraction 1/K of the largest smoothing length (K = ``cells_per_h``, default 2). A pass walks, for
each particle, only the x-rows of cells that its search sphere touches (see ``loops.row_span``), so smaller
cells waste fewer candidates; any radius up to half a periodic box is served, on open axes any radius.
Open axes span the particles' bounding box, with the cell count capped (larger cells past the cap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

UNBOUNDED_REACH = 1e30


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
    def reach(self) -> float:
        """The largest smoothing length the box allows: half the shortest periodic length."""
        periodic = [self.size[a] for a in range(self.dim) if self.periodic[a]]
        return 0.5 * min(periodic) if periodic else UNBOUNDED_REACH


@dataclass(frozen=True)
class GridPlan:
    lower: tuple[float, float, float]
    inv_cell: tuple[float, float, float]
    ncell: tuple[int, int, int]

    @property
    def ncells(self) -> int:
        return self.ncell[0] * self.ncell[1] * self.ncell[2]


def plan_grid(domain: Domain, cell_target: float, bbox_lo, bbox_hi, max_cells: int) -> GridPlan:
    """Cells of edge about ``cell_target`` (at least that on periodic axes; larger to keep <= max_cells)."""
    open_axes = [a for a in range(domain.dim) if not domain.periodic[a]]
    periodic_axes = [a for a in range(domain.dim) if domain.periodic[a]]
    periodic_counts = {a: max(1, math.floor(domain.size[a] / cell_target)) for a in periodic_axes}
    cell_open = cell_target
    if open_axes:
        budget = max(1, max_cells // math.prod(periodic_counts.values()))
        extents = [max(float(bbox_hi[a] - bbox_lo[a]), 0.0) for a in open_axes]
        cells = math.prod(math.floor(e / cell_open) + 1 for e in extents)
        while cells > budget:
            cell_open *= 1.25
            cells = math.prod(math.floor(e / cell_open) + 1 for e in extents)
    lower, inv_cell, ncell = [], [], []
    for axis in range(3):
        if axis >= domain.dim:
            lower.append(0.0), inv_cell.append(1.0), ncell.append(1)
        elif domain.periodic[axis]:
            n = periodic_counts[axis]
            lower.append(domain.lower[axis]), inv_cell.append(n / domain.size[axis]), ncell.append(n)
        else:
            extent = max(float(bbox_hi[axis] - bbox_lo[axis]), 0.0)
            lower.append(float(bbox_lo[axis])), inv_cell.append(1.0 / cell_open)
            ncell.append(math.floor(extent / cell_open) + 1)
    return GridPlan(tuple(lower), tuple(inv_cell), tuple(ncell))
