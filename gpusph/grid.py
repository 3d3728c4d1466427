"""Planning the hash grid (host side): cell sizes and counts.

Cells are a fraction 1/K of the largest smoothing length (K = ``cells_per_h``, default 2), of each level of the
hierarchy where there are several (``grid_levels``: one grid per octave of h, see ``source.grid_loops``). A pass
walks, for each particle, only the x-rows of cells that its search sphere touches (see ``row_span``), so
smaller cells waste fewer candidates; any radius up to half a periodic box is served, on open axes any radius.
Open axes span the particles' bounding box; the cell count of a level is capped (larger cells past the cap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .source import fields
from .source.fields import MAX_LEVELS
from .source.grid_loops import SCAN_BLOCK

UNBOUNDED_REACH = 1e30


@dataclass(frozen=True)
class Domain:
    """The simulation box: lower corner, edge lengths and periodicity of each of the 3 axes. A 1D or 2D box may
    give only its ``dim`` axes (``Domain(1, (-1.0,), (2.0,), (True,))``); the others are padded with 0, 0, open.
    ``size`` 0 on an open axis: the particles' extent (the grid spans their bounding box)."""

    dim: int
    lower: tuple[float, float, float]
    size: tuple[float, float, float]
    periodic: tuple[bool, bool, bool]

    def __post_init__(self):
        if self.dim not in (1, 2, 3):
            raise ValueError(f"dimension must be 1, 2 or 3, not {self.dim}")
        for name, pad, kind in (("lower", 0.0, float), ("size", 0.0, float), ("periodic", False, bool)):
            values = tuple(kind(v) for v in getattr(self, name))
            if not self.dim <= len(values) <= 3:
                raise ValueError(f"{name} needs {self.dim} to 3 entries for a {self.dim}D box (got {len(values)})")
            object.__setattr__(self, name, values + (pad,) * (3 - len(values)))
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
    """Cells of edge about ``cell_target`` (larger to keep <= max_cells; on periodic axes at least that)."""
    open_axes = [a for a in range(domain.dim) if not domain.periodic[a]]
    periodic_axes = [a for a in range(domain.dim) if domain.periodic[a]]

    def periodic_counts_for(target):
        return {a: max(1, math.floor(domain.size[a] / target)) for a in periodic_axes}

    periodic_counts = periodic_counts_for(cell_target)
    while math.prod(periodic_counts.values()) > max_cells:  # a fine level of a small box
        cell_target *= 1.25
        periodic_counts = periodic_counts_for(cell_target)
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


def level_count(h_max: float, h_min: float, most: int) -> int:
    """Levels of the grid hierarchy for smoothing lengths in [h_min, h_max]: one per octave, at most ``most``."""
    if not (h_min > 0 and h_max > h_min):
        return 1
    return max(1, min(most, math.floor(math.log2(h_max / h_min)) + 1))


class HashGrid:
    """The cell list, rebuilt every step: plan the cells, count-sort the particles by cell (atomics only for the
    per-cell counts; each cell's particles then sorted by their previous index, so the order is reproducible)
    and physically reorder every carried array by cell.

    ``arrays`` is the simulation's table of device arrays (by field name): the grid keeps its own there."""

    def __init__(self, domain: Domain, backend, launches, arrays: dict, carried: dict[str, str], n: int,
                 cells_per_h: int, templates: dict[str, str] | None = None):
        """``templates`` (kind -> a carried field of that kind): reorder field by field through one spare array
        per kind (``reorder_<kind>``) instead of all at once through a spare copy of every carried field, which
        saves memory (individual time steps carry many fields) and costs a launch per field."""
        self.domain, self.backend, self.launches, self.arrays = domain, backend, launches, arrays
        self.carried, self.n, self.cells_per_h, self.templates = carried, n, cells_per_h, templates
        if templates:
            self.spare = {kind: backend.array(kind, n) for kind in templates}
        else:
            self.spare = {f"{name}_out": backend.array(kind, n) for name, kind in carried.items()}
        arrays["cell_of"] = backend.array("int", n)
        arrays["order"] = backend.array("int", n)
        self.capacity = 0
        self.ncells = 0
        self.plan: GridPlan | None = None
        # the particles the cell budget is planned for: a distributed rank plans the run's grid, not its own
        self.cell_budget_n = n

    def _ensure_cells(self, ncells: int) -> None:
        if ncells <= self.capacity:
            return
        capacity = int(ncells * 1.25) + 16
        for name, field in fields.FIELDS.items():
            if field.role == fields.GRID and field.size == fields.PER_CELL:
                self.arrays[name] = self.backend.array(field.kind, capacity)
        self.arrays["block_sum"] = self.backend.array("int", capacity // SCAN_BLOCK + 2)
        self.arrays["group_sum"] = self.backend.array("int", capacity // SCAN_BLOCK ** 2 + 2)
        self.capacity = capacity

    def build(self, h_needed: float, bbox, rows, levels: int = 1) -> list[GridPlan]:
        """``levels`` grids, level L with cells of ``h_needed / 2^L / cells_per_h``, over the box (open axes:
        over ``bbox``); ``rows`` are the run-time parameter rows the grids' geometry is written to and
        uploaded from. Returns the levels' plans."""
        max_cells = max(4 * self.cell_budget_n, 4096)
        plans = [plan_grid(self.domain, h_needed / 2 ** level / self.cells_per_h, bbox[0], bbox[1], max_cells)
                 for level in range(levels)]
        self.plan = plans
        unused = [GridPlan((0.0,) * 3, (1.0,) * 3, (1, 1, 1))] * (MAX_LEVELS - levels)
        bases = [sum(p.ncells for p in plans[:level]) for level in range(MAX_LEVELS)]
        ncells = self.ncells = sum(p.ncells for p in plans)
        self._ensure_cells(ncells)
        n_scan = -(-ncells // SCAN_BLOCK)
        n_groups = -(-n_scan // SCAN_BLOCK)
        rows.set(h_reach=self.domain.reach, level_reach=h_needed,
                 lo_x=[x for p in plans + unused for x in p.lower],
                 inv_cell_x=[x for p in plans + unused for x in p.inv_cell])
        rows.set_int(ncell_x=[c for p in plans + unused for c in p.ncell], cell_base=bases, levels=levels,
                     ncells=ncells, nscan_blocks=n_scan, nscan_groups=n_groups)
        rows.upload()
        launch, n, nc = self.launches, self.n, ncells
        launch("zero_cells", nc)
        launch("cell_index", n)
        launch("scan_blocks", n_scan)
        launch("scan_block_groups", n_groups)
        launch("scan_group_sums", 1)
        launch("scan_finish", nc)
        launch("scatter", n)
        launch("sort_cells", nc)
        if self.templates:
            for name, kind in self.carried.items():
                template = self.templates[kind]
                launch(f"reorder_{kind}", n, **{template: self.arrays[name], f"{template}_out": self.spare[kind]})
                self.arrays[name], self.spare[kind] = self.spare[kind], self.arrays[name]
            return plans
        launch("reorder", n, **self.spare)
        for name in self.carried:
            self.arrays[name], self.spare[f"{name}_out"] = self.spare[f"{name}_out"], self.arrays[name]
        return plans

    def refresh_h_max(self) -> None:
        """Each cell's largest h (``cell_h_max``) for the h of now: after every change of h."""
        self.launches("cell_smoothing_max", self.ncells)
