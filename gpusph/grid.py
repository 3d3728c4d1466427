"""Planning the hash grid (host side): cell sizes and counts.

Cells are a fraction 1/K of the largest smoothing length (K = ``cells_per_h``, default 2). A pass walks, for
each particle, only the x-rows of cells that its search sphere touches (see ``loops.row_span``), so smaller
cells waste fewer candidates; any radius up to half a periodic box is served, on open axes any radius.
Open axes span the particles' bounding box, with the cell count capped (larger cells past the cap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .source.grid_loops import SCAN_BLOCK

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


class HashGrid:
    """The cell list, rebuilt every step: plan the cells, count-sort the particles by cell (atomics only for the
    per-cell counts; each cell's particles then sorted by their previous index, so the order is reproducible)
    and physically reorder every carried array by cell.

    ``arrays`` is the simulation's table of device arrays (by field name): the grid keeps its own there."""

    def __init__(self, domain: Domain, backend, launches, arrays: dict, carried: dict[str, str], n: int,
                 cells_per_h: int):
        self.domain, self.backend, self.launches, self.arrays = domain, backend, launches, arrays
        self.carried, self.n, self.cells_per_h = carried, n, cells_per_h
        self.spare = {f"{name}_out": backend.array(kind, n) for name, kind in carried.items()}
        arrays["cell_of"] = backend.array("int", n)
        arrays["order"] = backend.array("int", n)
        self.capacity = 0
        self.plan: GridPlan | None = None

    def _ensure_cells(self, ncells: int) -> None:
        if ncells <= self.capacity:
            return
        capacity = int(ncells * 1.25) + 16
        for name in ("cell_count", "cell_start", "cell_end", "cell_fill"):
            self.arrays[name] = self.backend.array("int", capacity)
        self.arrays["block_sum"] = self.backend.array("int", capacity // SCAN_BLOCK + 2)
        self.capacity = capacity

    def build(self, h_needed: float, bbox, rows) -> GridPlan:
        """Cells of ``h_needed / cells_per_h`` over the box (open axes: over ``bbox``); ``rows`` are the
        run-time parameter rows the grid's geometry is written to and uploaded from."""
        plan = plan_grid(self.domain, h_needed / self.cells_per_h, bbox[0], bbox[1], max_cells=max(4 * self.n, 4096))
        self.plan = plan
        self._ensure_cells(plan.ncells)
        n_scan = (plan.ncells + SCAN_BLOCK - 1) // SCAN_BLOCK
        rows.set(h_reach=self.domain.reach, lo_x=plan.lower, inv_cell_x=plan.inv_cell)
        rows.set_int(ncell_x=plan.ncell, ncells=plan.ncells, nscan_blocks=n_scan)
        rows.upload()
        launch, n, nc = self.launches, self.n, plan.ncells
        launch("zero_cells", nc)
        launch("cell_index", n)
        launch("scan_blocks", n_scan)
        launch("scan_block_sums", 1)
        launch("scan_finish", nc)
        launch("scatter", n)
        launch("sort_cells", nc)
        launch("reorder", n, **self.spare)
        for name in self.carried:
            self.arrays[name], self.spare[f"{name}_out"] = self.spare[f"{name}_out"], self.arrays[name]
        return plan
