"""One rank of a distributed run: its own particles, halo copies of its neighbours' particles, the exchanges.

A step of rank r (the global step of ``Simulation.step``, with three exchanges added):

    kick_drift      its own particles
    redistribute    the decomposition from all-reduced inputs (``decomposition.Decomposition.update``); particles
                    that left r's cells move to their new rank with every carried field (migration); each rank
                    sends a copy of every particle of its own that touches another rank's cells (the halo)
    grid            over own and halo particles, the run's grid (the same plan on every rank)
    density         for its own particles only (``density_pass`` over the list of them)
    halo results    the density pass's results (h, rho, f, P, c, the switches' inputs) of each halo particle,
                    from its owner
    force, kick     its own particles
    reduce          every rank's rows of the reduction tree, merged in rank order (an all-gather)

With individual time steps the redistribution comes with each grid build; every row is drifted, the active halo
copies get their owners' density results and, after the kicks, their state, and the limiter's wake-up signals
are merged over ranks each round. With the gravity tree every rank builds the single process's tree from every
rank's particles (``gravity_pass``).

Each cell's particles are summed in the order of their ids (``grid_loops.sort_cells``), the grid is planned from
all-reduced extents, the halo holds every neighbour of a rank's particles and the time step is a minimum (exact
in any order): a rank computes each of its particles to the bit as the single process does, whatever the rank
count. The sums of the diagnostics (energies, momentum) are merged in another order and agree to round-off.
Transfers are staged through the host (NumPy arrays through mpi4py).
"""

from __future__ import annotations

import time as wallclock
from dataclasses import replace

import numpy as np

from ..configuration import Launches, reorder_templates
from ..errors import UserError
from ..gravity import GravityTree
from ..grid import HashGrid
from ..reduction import ReductionTree
from ..simulation import Parameters, Particles, Simulation
from ..source import fields as table
from .decomposition import Decomposition

# the halo's width over the largest smoothing length after the drift: the h iteration of the next density pass
# looks this far at most before a wider halo is needed (``_HaloTooNarrow``)
HALO_FACTOR = 1.5
CAPACITY_SLACK = 1.25  # rows allocated over the particles a rank holds, so that not every change reallocates


def check_parameters(parameters: Parameters) -> None:
    """Refuse, in one line, what a distributed run cannot do yet."""
    if parameters.gravity == "direct":
        raise UserError("direct-summation gravity is not distributed: use --set gravity=tree (or one process)")


class _HaloTooNarrow(Exception):
    """A smoothing length outgrew the halo in the density pass: redo it with a wider one."""


def _select(data: dict, rows) -> dict:
    return {name: values[rows] for name, values in data.items()}


def _concat(parts: list[dict], names) -> dict:
    return {name: np.concatenate([p[name] for p in parts]) for name in names}


class DistributedSimulation(Simulation):
    """``Simulation`` on one rank of ``comm`` (an mpi4py communicator). Every rank is given the whole initial
    conditions and keeps its part; ``particles()`` gathers the run's particles (in id order) on rank 0 and
    returns None on the others."""

    DISTRIBUTED = True

    def __init__(self, particles: Particles, domain, parameters: Parameters | None = None, backend=None,
                 device: str | None = None, precision: str = "f64", comm=None, threshold: float = 0.05):
        parameters = replace(parameters) if parameters else Parameters()
        check_parameters(parameters)
        from mpi4py import MPI

        self._mpi = MPI
        self.comm = comm
        self.rank, self.ranks = comm.Get_rank(), comm.Get_size()
        ids = np.asarray(particles.ids)
        ordered = np.sort(ids)
        if np.any(ordered[1:] == ordered[:-1]):
            raise UserError("a distributed run needs distinct particle ids")
        self.n_total = len(particles)
        self._mass_mean = float(np.mean(particles.mass))
        pos = np.asarray(particles.pos, dtype=np.float64)
        self._extent = (float(np.max(particles.h)), float(np.min(particles.h)), (pos.min(axis=0), pos.max(axis=0)))
        self.decomposition = Decomposition(domain, self.ranks, threshold)
        # seconds spent in each part of the exchanges (host side, where the transfers are staged)
        self.exchange_times = {"download": 0.0, "decompose": 0.0, "migrate": 0.0, "halo": 0.0, "install": 0.0,
                               "halo results": 0.0, "wait": 0.0}
        # when on, a barrier before each exchange, timed as "wait" (ranks that finished their passes early): the
        # exchanges' own times then hold no waiting for the others
        self.measure_waits = False
        self.exchanges = 0
        self.halo_retries = 0

        # every rank holds the initial conditions: the first layout needs no communication
        self.halo_width = HALO_FACTOR * self._extent[0]
        self.decomposition.update(lambda g: np.bincount(g.cells(pos), minlength=g.count).astype(np.float64),
                                  *self._extent[2], self.halo_width)
        owner = self.decomposition.owners(pos)
        counts = np.bincount(owner, minlength=self.ranks)
        if np.any(counts == 0):  # every rank sees the same cut: each refuses alike
            raise UserError(f"{self.ranks} ranks for {self.n_total} particles: rank {int(np.argmin(counts))} "
                            "would hold none (use fewer ranks or more particles)")
        needed = self.decomposition.halo(pos)
        by_id = np.argsort(ids, kind="stable")
        own = by_id[owner[by_id] == self.rank]
        halo = [by_id[(owner[by_id] == r) & needed[by_id, self.rank]] if r != self.rank else own[:0]
                for r in range(self.ranks)]
        needed[:, self.rank] = False  # nothing is copied to the rank that owns it
        self._lay_out(len(own), list(needed[own].T), [len(theirs) for theirs in halo])
        rows = np.concatenate([own, *halo]).astype(np.int64)
        self.n_own = len(own)
        self._ghost_initial = (np.arange(len(rows)) >= len(own)).astype(np.int64)
        local = Particles(pos=pos[rows], vel=np.asarray(particles.vel)[rows], mass=np.asarray(particles.mass)[rows],
                          entropy=np.asarray(particles.entropy)[rows], h=np.asarray(particles.h)[rows],
                          ids=ids[rows], internal_energy=None if particles.internal_energy is None
                          else np.asarray(particles.internal_energy)[rows])
        self.capacity = len(rows)
        self._active_rows = None  # with individual time steps: the rows active in this sub-step
        self._own_before = None  # this rank's particles before the density pass (to redo it with a wider halo)
        super().__init__(local, domain, parameters, backend=backend, device=device, precision=precision)

    @property
    def _carried(self) -> list[str]:
        return table.carried(self.config)

    @property
    def _density_outputs(self) -> list[str]:
        """What a halo particle needs of its owner's density pass: the fields the pass writes, h among them."""
        return ["h"] + [name for name, f in table.FIELDS.items() if f.role == table.DENSITY
                        and f.size == table.PER_PARTICLE and table.compiled(f, self.config)]

    # ------------------------------------------------------------------ the base class's hooks
    @property
    def particle_count(self) -> int:
        return self.n_total

    def _initial_fields(self) -> dict[str, np.ndarray]:
        return {"ghost": self._ghost_initial}

    def _initial_extent(self, particles, pos) -> tuple:
        return self._extent

    def _mean_mass(self, particles) -> float:
        return self._mass_mean

    def _merge(self, first: str = "reduce") -> dict:
        rows = self.reduction.rows(first)
        return self.reduction.merge(np.vstack(self.comm.allgather(rows)))

    def _rows_key(self) -> tuple:
        """Changes whenever the rows move: a grid build, new rows from an exchange or a redo."""
        return self.grid_builds, self.exchanges, self.halo_retries

    def _own_mask(self) -> np.ndarray:
        """Which of this rank's rows are its own particles (not halo copies), kept until the rows move."""
        if getattr(self, "_own_mask_key", None) != self._rows_key():
            self._own_mask_cache = self.backend.to_numpy(self.arrays["ghost"])[: self.n] == 0
            self._own_mask_key = self._rows_key()
        return self._own_mask_cache

    def _own_state(self) -> dict:
        """Host copies of every carried field of this rank's own particles."""
        be, a, own = self.backend, self.arrays, self._own_mask()
        return {name: be.to_numpy(a[name])[: self.n][own] for name in self._carried}

    def _list_active(self) -> int:
        """This rank's own particles (with individual time steps its active ones): the list the passes run over
        (all rows where there is no halo and every particle is active)."""
        self._active_rows = None  # every row (the global step)
        if self.individual:
            self._active_rows = self.backend.to_numpy(self.arrays["tick_end"])[: self.n] == self.tick
        mine = self._own_mask()
        own = np.flatnonzero(mine if self._active_rows is None else mine & self._active_rows)
        if len(own) == self.n:
            return self.n
        listed = np.zeros(self.capacity, dtype=np.int64)
        listed[: len(own)] = own
        self.backend.copy_into(self.arrays["active_list"], listed)
        return len(own)

    def _before_forces(self) -> None:
        started = wallclock.perf_counter()
        own = self._own_state()
        self.exchange_times["download"] += wallclock.perf_counter() - started
        self._redistribute(own)

    def compute_forces(self, keep_grid: bool = False, smoothing_on_device: bool = False) -> int:
        for _ in range(8):
            try:
                n_active = super().compute_forces(keep_grid, smoothing_on_device)
                self._own_before = None  # kept grids: a redo starts from the particles as they are then
                return n_active
            except _HaloTooNarrow:
                self.halo_retries += 1
                if self._own_before is None:  # this rank's particles as the pass left them
                    self._own_before = self._own_state()
                self._redistribute(self._own_before, width=HALO_FACTOR * self.h_max)
                keep_grid = False
        raise UserError("the halo of a distributed run kept growing with the smoothing lengths")

    def _after_density(self) -> None:
        """Each halo particle's density-pass results from its owner (with individual time steps, of the active
        ones: an inactive copy predicts them as its owner does), then each cell's largest h anew; a smoothing
        length beyond the halo's width means a neighbour may be missing: the pass is redone."""
        if self.h_max > self.halo_width:
            raise _HaloTooNarrow
        self._refresh(self._density_outputs, "halo results", only=self._active_rows)
        self.grid.refresh_h_max()

    def _after_kick(self) -> None:
        """(Individual time steps) every carried field of the halo copies of the particles just kicked and
        given new bins, from their owners."""
        self._refresh([name for name in self._carried if name != "ghost"], "halo state", only=self._active_rows)

    def _total(self, count: int) -> int:
        return int(self.comm.allreduce(count))

    def _any_raised(self, count: int) -> bool:
        return bool(self.comm.allreduce(count != self.raised, op=self._mpi.LOR))

    def _merge_wake(self) -> None:
        """The limiter's signal to a particle is the largest bin of its active neighbours, on every rank:
        what the halo copies received goes to their owners (a maximum with their own), and the merged value
        back to every copy (only signals travel: a zero changes nothing)."""
        self._refresh(["wake_bin"], "limiter", reverse=True, signals=True)
        self._refresh(["wake_bin"], "limiter", signals=True)

    def _refresh(self, names: list[str], phase: str, reverse: bool = False, only: np.ndarray | None = None,
                 signals: bool = False) -> None:
        """The fields ``names`` of the halo copies from their owners: of every copy, of those whose row is set
        in ``only`` (a mask over the sender's rows), or (``signals``) of those where the first field is
        positive. ``reverse``: the copies' values to their owners, merged by a maximum. The sender picks the
        rows and sends their places in the halo lists, which both sides hold in the same order."""
        self._wait()
        started = wallclock.perf_counter()
        be, a = self.backend, self.arrays
        send_rows, receive_rows = self._halo_rows()
        if reverse:
            send_rows, receive_rows = receive_rows, send_rows
        views = {name: be.host_view(a[name]) for name in names}  # on the CPU: in place, no whole copies
        values = {name: be.to_numpy(a[name]) if view is None else view for name, view in views.items()}
        outgoing = [None] * self.ranks
        for r in range(self.ranks):
            rows = send_rows[r]
            if r == self.rank or len(rows) == 0:
                continue
            places = np.arange(len(rows))
            if only is not None:
                places = places[only[rows]]
            if signals:
                places = places[values[names[0]][rows[places]] > 0]
            if len(places):
                outgoing[r] = (places, {name: values[name][rows[places]] for name in names})
        changed = False
        for r, got in enumerate(self.comm.alltoall(outgoing)):
            if got is None:
                continue
            places, sent = got
            rows = receive_rows[r][places]
            for name in names:
                if reverse:
                    np.maximum.at(values[name], rows, sent[name])
                else:
                    values[name][rows] = sent[name]
            changed = True
        if changed:
            for name in names:
                if views[name] is None:
                    be.copy_into(a[name], values[name])
        self.exchange_times[phase] = self.exchange_times.get(phase, 0.0) + wallclock.perf_counter() - started

    def _lay_out(self, n_own: int, send: list[np.ndarray], received: list[int]) -> None:
        """The rows as installed: this rank's own particles, then the halo copies from each other rank in rank
        order; ``send[r]`` marks the own rows copied to rank r, ``received[r]`` counts those copied from it.
        Each halo list is kept as its places in that layout, in the order both sides hold it."""
        self._send_places = [np.flatnonzero(marked) for marked in send]
        starts = n_own + np.concatenate([[0], np.cumsum(received)[:-1]]).astype(np.int64)
        self._receive_places = [start + np.arange(count) for start, count in zip(starts, received)]
        self._row_of_place = None  # each installed row's row now (None: where it was installed)

    def _build_grid(self, h: float) -> None:
        """The grid, then where the build's reorder (row k now holds row order[k]) put each installed row (timed
        with the halo refreshes it serves)."""
        super()._build_grid(h)
        started = wallclock.perf_counter()
        order = self.backend.to_numpy(self.arrays["order"])[: self.n]
        moved = np.empty(self.n, dtype=np.int64)
        moved[order] = np.arange(self.n)
        self._row_of_place = moved if self._row_of_place is None else moved[self._row_of_place]
        self.exchange_times["halo results"] += wallclock.perf_counter() - started

    def _halo_rows(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The rows of the particles this rank copies to each rank, and of the copies it holds of each rank's
        particles, in the order of the halo lists (kept until the rows move: a grid build or new rows)."""
        key = self._rows_key()
        if getattr(self, "_halo_rows_key", None) != key:
            now = self._row_of_place
            row = (lambda places: places) if now is None else now.__getitem__  # noqa: E731
            self._halo_rows_cache = ([row(p) for p in self._send_places], [row(p) for p in self._receive_places])
            self._halo_rows_key = key
        return self._halo_rows_cache

    # ------------------------------------------------------------------ self-gravity
    def gravity_pass(self, n_active: int | None = None) -> None:
        """The tree of every rank's particles, built on every rank from their gathered positions and masses in
        the single process's order (by cell of the run's grid, then id), so that each rank's tree is the single
        process's: rebuilt where the grid was, its moments refreshed where it was kept. Then the walk for this
        rank's own (active) particles, each excluding itself."""
        with self._phase("gravity"):
            be, a = self.backend, self.arrays
            own = np.flatnonzero(self._own_mask())
            cell_end = be.to_numpy(a["cell_end"])[: self.grid.ncells]
            mine = {"cell": np.searchsorted(cell_end, own, side="right"), "ids": be.to_numpy(a["ids"])[own],
                    "pos": be.to_numpy(a["pos"])[own], "mass": be.to_numpy(a["mass"])[own],
                    "rank": np.full(len(own), self.rank), "row": own}
            everyone = _concat(self.comm.allgather(mine), mine.keys())
            order = np.lexsort((everyone["ids"], everyone["cell"]))
            full = _select(everyone, order)
            n = self.n_total
            if getattr(self, "_tree_arrays", None) is None:
                self._tree_arrays = {"params": a["params"], "iparams": a["iparams"],
                                     "pos": be.array(table.VEC, n), "mass": be.array(table.REAL, n)}
                self._full_tree = GravityTree(be, Launches(self.launches.kernels, self._tree_arrays),
                                              self._tree_arrays, self.rows, n, self.domain.dim,
                                              self.parameters.tree_leaf)
                self._tree_local_order = be.array(table.INT, n)
            t = self._tree_arrays
            be.copy_into(t["pos"], full["pos"])
            be.copy_into(t["mass"], full["mass"])
            self.rows.set_int(n=n)  # the tree's kernels count the run's particles
            self.rows.upload(ints_only=True)
            if self.tree_builds == self.grid_builds:
                self._full_tree.refresh()
            else:
                self._full_tree.build(self.bbox)
                self.tree_builds = self.grid_builds
            self.rows.set_int(n=self.n)
            self.rows.upload(ints_only=True)
            # each tree place's particle as a row of this rank (-1: another rank's), for the walk's self-exclusion
            slot = be.to_numpy(t["tree_order"])[:n]
            local = np.where(full["rank"] == self.rank, full["row"], -1)
            be.copy_into(self._tree_local_order, local[slot])
            tree = {name: t[name] for name in self.launches.kernels["gravity_pass"][1] if name in t
                    and table.FIELDS[name].role == table.TREE}
            tree["tree_order"] = self._tree_local_order
            count = self.n if n_active is None else n_active
            if count == self.n:
                self.launches("gravity_pass", self.n, **tree)
            elif count > 0:
                self.launches.active("gravity_pass", count, **tree)

    # ------------------------------------------------------------------ the exchanges
    def _wait(self) -> None:
        if self.measure_waits:
            started = wallclock.perf_counter()
            self.backend.synchronize()
            self.comm.Barrier()
            self.exchange_times["wait"] += wallclock.perf_counter() - started

    def _allreduce(self, values: np.ndarray, op) -> np.ndarray:
        total = np.empty_like(values)
        self.comm.Allreduce(np.ascontiguousarray(values), total, op=op)
        return total

    def _redistribute(self, own: dict, width: float | None = None) -> None:
        """Migration and halo: the decomposition for this step, this rank's particles after it, and the halo
        copies of the other ranks' particles that touch its cells; then the rows are installed."""
        MPI, comm = self._mpi, self.comm
        self._wait()
        started = wallclock.perf_counter()
        h_max = float(self._allreduce(np.array([own["h"].max() if len(own["h"]) else 0.0]), MPI.MAX)[0])
        self.halo_width = width if width is not None else HALO_FACTOR * h_max
        lo, hi = self.bbox
        pos = own["pos"]
        # the load a particle brings: its updates per synchronisation interval, 2^bin with individual time
        # steps (a blast's centre is updated far more often than the gas ahead of it), one with the global step
        weight = np.ldexp(1.0, own["time_bin"]) if self.individual else None
        self.decomposition.update(
            lambda g: self._allreduce(np.bincount(g.cells(pos), weights=weight, minlength=g.count)
                                      .astype(np.float64), MPI.SUM),
            lo, hi, self.halo_width)
        owner = self.decomposition.owners(pos)
        self.exchange_times["decompose"] += wallclock.perf_counter() - started

        started = wallclock.perf_counter()
        leaving = owner != self.rank  # only the particles that change rank travel
        outgoing = [None if r == self.rank or not np.any(owner == r) else _select(own, owner == r)
                    for r in range(self.ranks)]
        incoming = comm.alltoall(outgoing)
        incoming[self.rank] = _select(own, ~leaving) if np.any(leaving) else own
        parts = [part for part in incoming if part is not None]
        own = parts[0] if len(parts) == 1 else _concat(parts, self._carried)  # in any order: the grid sorts
        self.exchange_times["migrate"] += wallclock.perf_counter() - started

        started = wallclock.perf_counter()
        needed = self.decomposition.halo(own["pos"])
        needed[:, self.rank] = False  # nothing is copied to the rank that owns it
        outgoing = [None] * self.ranks
        for r in range(self.ranks):
            if r != self.rank:
                outgoing[r] = _select(own, needed[:, r])
        incoming = comm.alltoall(outgoing)
        halo = [got for r, got in enumerate(incoming) if r != self.rank]
        self._lay_out(len(own["ids"]), list(needed.T),
                      [0 if r == self.rank else len(got["ids"]) for r, got in enumerate(incoming)])
        self._own_before = own
        self.exchange_times["halo"] += wallclock.perf_counter() - started
        started = wallclock.perf_counter()
        self._install(own, halo)
        self.exchange_times["install"] += wallclock.perf_counter() - started
        self.exchanges += 1

    def _install(self, own: dict, halo: list[dict]) -> None:
        """This rank's rows: its own particles, then the halo copies (marked), in every carried array."""
        n_own = len(own["ids"])
        rows = _concat([own, *halo], self._carried)
        n = len(rows["ids"])
        rows["ghost"] = (np.arange(n) >= n_own).astype(np.int64)
        if n > self.capacity:
            self._allocate(int(n * CAPACITY_SLACK) + 64)
        be, a = self.backend, self.arrays
        for name in self._carried:
            values = rows[name]
            padded = np.zeros((self.capacity, *values.shape[1:]), dtype=values.dtype)
            padded[:n] = values
            be.copy_into(a[name], padded)
        self.n, self.n_own = n, n_own
        self.grid.n = n
        self.rows.set_int(n=n)
        self.rows.upload()

    def _allocate(self, capacity: int) -> None:
        """Every per-particle array, the grid's and the reduction tree anew for ``capacity`` rows."""
        be, a, config = self.backend, self.arrays, self.config
        for name in table.run_arrays():
            if table.compiled(table.FIELDS[name], config):
                a[name] = be.array(table.FIELDS[name].kind, capacity)
        carried = {name: table.FIELDS[name].kind for name in self._carried}
        self.grid = HashGrid(self.domain, be, self.launches, a, carried, capacity, self.parameters.cells_per_h,
                             reorder_templates(config) if self.individual else None)
        self.grid.cell_budget_n = self.n_total
        self.reduction = ReductionTree(be, self.launches, a, capacity, self.parameters.reduce_block)
        self.rows.set_int(reduce_rows=self.reduction.blocks)
        self.capacity = capacity

    # ------------------------------------------------------------------ output
    def particles(self, gather: bool = True) -> dict[str, np.ndarray] | None:
        """The run's particles on rank 0 (in id order), None on the other ranks (a collective call); without
        ``gather``, this rank's own particles (in id order) on every rank."""
        mine = _select(super().particles(), self._own_mask())
        if not gather:
            return _select(mine, np.argsort(mine["ids"], kind="stable"))
        gathered = self.comm.gather(mine, root=0)
        if self.rank != 0:
            return None
        data = _concat(gathered, gathered[0].keys())
        return _select(data, np.argsort(data["ids"], kind="stable"))

    def state(self):
        raise UserError("checkpoints of a distributed run are not written yet (run without --resume and "
                        "--checkpoint-every, or in one process)")
