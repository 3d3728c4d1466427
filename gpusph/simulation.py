"""The step loop: backend-agnostic, drives the grid, the two passes and the leapfrog integrator.

One step (kick-drift-kick leapfrog with a global Courant time step, as GADGET-2 does it; ``time_steps =
individual`` runs the power-of-two bins of ``gpusph.source.timebins`` instead, see ``Simulation.substep``):

    kick_drift   v += a dt/2, thermal += rate dt/2, x += v dt, predict v and the thermal variable at t + dt
    grid         cell of each particle, counting sort, physical reorder by cell        (grid.HashGrid)
    density      h iteration on the Springel & Hernquist constraint, rho, f_i, P_i, c_i (source.passes)
    force        a_i, the thermal rate, signal velocities -> local time steps
    kick         v += a dt/2, thermal += rate dt/2
    reduce       conserved quantities, the next dt, the largest h (one small host transfer; reduction.py)
"""

from __future__ import annotations

import contextlib
import copy
import math
import time as wallclock
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Callable

import numpy as np

from . import backends as backends_pkg
from .backends.base import Backend
from .configuration import (FORMULATIONS, GRAVITY, KernelConfig, Launches, compile_launches, lane_kernels,
                            reorder_templates)
from .errors import SimulationError, UserError
from .gravity import GravityTree
from .grid import Domain, GridPlan, HashGrid, level_count
from .host import host_binding
from .physics import kernels
from .physics.gravity import SOFTENING_SUPPORT
from .physics.conduction import CONDUCTION_SWITCHES
from .physics.cooling import COOLING_FUNCTIONS
from .io.snapshot import CONVENTIONS as SNAPSHOT_CONVENTIONS
from .physics.viscosity import SWITCH_DEFAULTS, VISCOSITY_SWITCHES
from .reduction import ReductionTree
from .source import fields as table
from .source import lanes


THERMAL_COURANT = 0.25  # C_u of the thermal time step where a formulation evolves u
# a thermal step this far below the Courant step means u falls to zero at a finite rate, which no step
# prevents (the steps would shrink geometrically): the run stops instead
THERMAL_STALL = 1.0e-3
TIME_STEPS = ("global", "individual")
NO_LIMIT = 1 << 20  # the limiter's bin difference when it is off
TICKS = 2 ** table.TICK_BITS  # ticks of a synchronisation interval
# individual time steps keep the grid over sub-steps while every walk's extra reach (the farthest drift since
# it was built) is at most this fraction of the largest h, and the largest h within this factor of the grid's
GRID_SKIN = 0.1
MAX_WAKE_ROUNDS = 64  # a wake-up spreads one neighbour per round; each round deepens a bin, at most 30 times
GRID_H_RANGE = 1.25
# the symmetric walks' cell test (I_CELL_TEST) is on where the largest h is at least this many times the
# smallest: with h nearly uniform it drops almost no cell and only adds its reads to every row of the walk
# (measured in docs/results.md, "Neighbour search across a range of h"); on or off, every sum is the same to
# the bit (it drops only cells that no pair reaches)
CELL_TEST_H_RANGE = 2.0
# a walk dealt out to lanes (gpusph.source.lanes): the lanes of Warp on a GPU where walk_lanes is 0, and the
# most (particle, lane) threads a dealt-out pass runs (beyond, one thread per particle is as fast: docs/results.md)
WALK_LANES_CUDA = 16
LANE_THREADS = 2 ** 18
# the longest Courant factor allowed: Sod 1D, the hardest scene, stays bounded up to it and blows up beyond
# (docs/results.md, "Stability")
COURANT_STABLE = 0.4
# a time step this far below the run's first one is a collapse, not physics (a collapse under gravity shortens
# it by 1e3 or so): the run stops instead of crawling on
DT_COLLAPSE = 1e-12


def _bounded(default, low=None, high=None, open_low=False, open_high=False, choices=None):
    """A parameter with the values it may take, checked by ``Parameters.check``."""
    return field(default=default, metadata={"low": low, "high": high, "open_low": open_low,
                                            "open_high": open_high, "choices": choices})


@dataclass
class Parameters:
    """Physical and numerical parameters (``--set key=value``), each declared with its allowed values."""

    gamma: float = _bounded(5.0 / 3.0, low=1.0, open_low=True)
    formulation: str = _bounded("entropy", choices=FORMULATIONS)  # see gpusph.physics.formulations
    alpha: float = _bounded(1.0, low=0.0)  # artificial viscosity (with a switch: each particle's starting value)
    # morris-monaghan: time-dependent alpha_i (Morris & Monaghan 1997); cullen-dehnen: the shock indicator and
    # shear limiter of Cullen & Dehnen (2010) (physics.viscosity)
    viscosity_switch: str = _bounded("constant", choices=VISCOSITY_SWITCHES)
    alpha_min: float | None = _bounded(None, low=0.0)  # None: the switch's own (SWITCH_DEFAULTS)
    alpha_max: float = 2.0
    # l of the decay time tau = h / (l c) (morris-monaghan) or h / (l v_sig) (cullen-dehnen), h the support
    # radius; None: the switch's own
    alpha_decay: float | None = _bounded(None, low=0.0, open_low=True)
    # the viscosity sees the velocity jump left at the pair midpoint by slope-limited linear reconstruction
    # (Frontiere et al. 2017, Rosswog 2020; see physics.reconstruction) instead of the raw difference
    viscosity_reconstruction: bool = False
    reconstruction_residual: float = _bounded(0.0, low=0.0, high=1.0)  # the fraction of the jump always left
    conduction: bool = False  # artificial conduction of Price (2008)
    alpha_u: float = _bounded(1.0, low=0.0)  # its strength (with the switch: each particle's starting value)
    # laplacian: alpha_u,i from Price's (2008) laplacian-u source, limited where the viscosity switch sees a
    # shock (physics.conduction)
    conduction_switch: str = _bounded("constant", choices=CONDUCTION_SWITCHES)
    alpha_u_min: float = _bounded(0.0, low=0.0)
    alpha_u_max: float = _bounded(1.0, low=0.0)
    conduction_beta: float = _bounded(1.0, low=0.0)  # the strength of the switch's source
    # none | floor (du/dt = -(u - cooling_u_floor) / cooling_time, solved exactly)
    cooling: str = _bounded("none", choices=("none", *COOLING_FUNCTIONS))
    cooling_u_floor: float = _bounded(0.0, low=0.0)
    cooling_time: float = _bounded(1.0, low=0.0, open_low=True)
    viscosity: bool = True
    balsara: bool = False
    kernel: str = _bounded("cubic", choices=kernels.KERNELS)
    n_neighbours: float | None = _bounded(None, low=1.0, open_low=True)  # None: the kernel's default
    # dt_i = 2 C h_i / v_sig,i (GADGET-2); at most COURANT_STABLE, where the leapfrog is still stable on a shock
    courant: float = _bounded(0.15, low=0.0, high=COURANT_STABLE, open_low=True)
    # dt_i <= C_u thermal_i / |d thermal_i/dt| where it falls; None: THERMAL_COURANT where the formulation
    # evolves u (an expansion can drive u below zero), off where it evolves A; 0: off
    thermal_courant: float | None = _bounded(None, low=0.0, high=1.0)
    # an explicit internal-energy floor (None: off): no particle's u is let below it; the run counts the
    # particle-steps it held (``floored_particle_steps``). It replaces the thermal time step.
    energy_floor: float | None = _bounded(None, low=0.0, open_low=True)
    h_tolerance: float = _bounded(1e-5, low=0.0, high=0.1, open_low=True, open_high=True)  # on the constraint
    max_h_iterations: int = 100
    h_accept: float = _bounded(1e-3, low=0.0, high=0.1, open_high=True)  # accept a Newton step |dh|/h below this
    cells_per_h: int = _bounded(2, low=1, high=8)  # cell edge = largest h / cells_per_h
    # levels of the hash grid at most: one grid per octave of h, each with cells sized by its own largest h
    # (as many as the h range needs; 1: the single grid sized by the largest h)
    grid_levels: int = _bounded(table.MAX_LEVELS, low=1, high=table.MAX_LEVELS)
    # global: every particle takes the shortest step; individual: power-of-two bins (GADGET-2, SWIFT)
    time_steps: str = _bounded("global", choices=TIME_STEPS)
    # individual steps: the longest step is at most 2^max_time_bins times the shortest at a synchronisation
    # point (0: every particle shares one bin, which is the global step)
    max_time_bins: int = _bounded(16, low=0, high=20)
    # individual steps: no step longer than this factor times a neighbour's (Saitoh & Makino 2009); a power
    # of two; 0: no limiter
    limiter_factor: int = _bounded(4, low=0, high=1024)
    # individual steps: the threads each active particle's force-pass walk is dealt out to where few particles
    # are active (at most LANE_THREADS threads in all; gpusph.source.lanes), its rows shared among them;
    # 0: WALK_LANES_CUDA with Warp on a GPU, none with Taichi there (measured slower) or on the CPU (whose
    # threads are few); 1: none
    walk_lanes: int = _bounded(0, low=0, high=64)
    # self-gravity: none | direct (summation over every pair: the reference, fast for small N on a GPU) |
    # tree (an octree with quadrupole moments, walked with the opening angle tree_opening)
    gravity: str = _bounded("none", choices=GRAVITY)
    gravitational_constant: float = _bounded(1.0, low=0.0, open_low=True)
    # the Plummer-equivalent softening length epsilon (the spline's support is 2.8 epsilon, GADGET-2)
    softening: float | None = _bounded(None, low=0.0, open_low=True)
    tree_opening: float = _bounded(0.5, low=0.0, high=1.0, open_low=True)  # Barnes & Hut's theta
    tree_leaf: int = _bounded(8, low=1, high=64)  # a tree node of at most this many particles is a leaf
    gravity_eta: float = _bounded(0.025, low=0.0, open_low=True)  # dt_i <= sqrt(2 eta epsilon / |a_i|)
    reduce_block: int = _bounded(64, low=1)  # particles per row of the first reduction level
    # the blow-up guard: the run stops where the total energy has grown by more than this fraction of its
    # initial magnitude (0: off); far above any scheme's honest error, far below a blow-up's growth
    energy_guard: float = _bounded(0.5, low=0.0)
    # the snapshots' header: gadget (GADGET's, which yt's GADGET frontend and pynbody read) or swift (SWIFT's,
    # which swiftsimio reads: gpusph.io.snapshot); both carry SWIFT's unit metadata
    snapshot_format: str = _bounded("gadget", choices=SNAPSHOT_CONVENTIONS)
    # a distributed run gathers a snapshot of at most this many particles on rank 0 into one file; a larger one
    # is GADGET's multi-file snapshot, a file per rank (and is not compared with the scene's reference)
    snapshot_gather: int = _bounded(2 ** 26, low=1)

    def check(self) -> None:
        for f in fields(self):
            value, m = getattr(self, f.name), f.metadata
            if isinstance(value, float) and not math.isfinite(value):
                raise UserError(f"{f.name} must be a finite number (got {value})")
            if not m or value is None:
                continue
            if m["choices"] is not None:
                if value not in m["choices"]:
                    raise UserError(f"unknown {f.name} '{value}' (choose from {', '.join(m['choices'])})")
                continue
            if f.type == "int" and not (isinstance(value, int) and not isinstance(value, bool)):
                raise UserError(f"{f.name} must be an integer (got {value})")
            low, high = m["low"], m["high"]
            below = low is not None and (value <= low if m["open_low"] else value < low)
            above = high is not None and (value >= high if m["open_high"] else value > high)
            if below or above or value != value:
                if high is None:
                    bound = f"{'>' if m['open_low'] else '>='} {low:g}"
                else:
                    bound = (f"in {'(' if m['open_low'] else '['}{low:g}, {high:g}{')' if m['open_high'] else ']'}")
                raise UserError(f"{f.name} must be {bound} (got {value})")
        if self.limiter_factor & (self.limiter_factor - 1):
            raise UserError(f"limiter_factor must be a power of two or 0 (got {self.limiter_factor})")
        if self.alpha_u_min > self.alpha_u_max:
            raise UserError(f"need alpha_u_min <= alpha_u_max (got {self.alpha_u_min} > {self.alpha_u_max})")
        if self.switch_value("alpha_min") > self.alpha_max:
            raise UserError(f"need alpha_min <= alpha_max (got {self.switch_value('alpha_min')} > {self.alpha_max})")

    def switch_value(self, name: str) -> float:
        """alpha_min or alpha_decay: the value given, else the viscosity switch's own."""
        value = getattr(self, name)
        return SWITCH_DEFAULTS[self.viscosity_switch][name] if value is None else value

    def neighbour_number(self, dim: int) -> float:
        """The weighted neighbour number N_ngb = V_d h^d rho / m: the given one, else the kernel's default."""
        return self.n_neighbours or kernels.default_neighbours(self.kernel, dim)

    def grid_levels_in(self, dim: int) -> int:
        """The grid hierarchy's levels at most in ``dim`` dimensions: one in 1D, where a walk over a grid sized
        by the largest h wastes little (measured: Sod 1D on Warp runs 40% slower with 4 levels)."""
        return 1 if dim == 1 else self.grid_levels

    def thermal_courant_of(self, scheme) -> float:
        """The thermal time step's C_u in effect for the formulation ``scheme`` (0: off)."""
        if self.energy_floor is not None:
            return 0.0
        if self.thermal_courant is not None:
            return self.thermal_courant
        return THERMAL_COURANT if scheme.THERMAL == "energy" else 0.0

    def kernel_config(self, domain: Domain) -> KernelConfig:
        config = KernelConfig(dim=domain.dim, periodic=tuple(bool(p) for p in domain.periodic), kernel=self.kernel,
                              viscosity=self.viscosity, balsara=self.balsara, formulation=self.formulation,
                              conduction=self.conduction, conduction_switch=self.conduction_switch,
                              cooling=self.cooling,
                              viscosity_switch=self.viscosity_switch,
                              reconstruction=self.viscosity_reconstruction,
                              individual_steps=self.time_steps == "individual",
                              grid_levels=self.grid_levels_in(domain.dim) > 1, gravity=self.gravity)
        return replace(config, thermal_timestep=self.thermal_courant_of(config.scheme) > 0,
                       energy_floor=self.energy_floor is not None)


def check_neighbour_number(mass: np.ndarray, parameters: Parameters, dim: int) -> None:
    """Refuse a neighbour number the Springel & Hernquist (2002) constraint V_d h^d rho_i = M_sph (M_sph =
    N_ngb times the mean mass) cannot meet: where a particle's own term V_d sigma_d w(0) m_i already reaches
    M_sph no h converges, whatever max_h_iterations (``kernels.own_weight``)."""
    n_ngb = parameters.neighbour_number(dim)
    own = kernels.own_weight(parameters.kernel, dim)
    mean, heaviest = float(np.mean(mass)), float(np.max(mass))
    needed = own * heaviest / mean
    if n_ngb > needed:
        return
    count = int(np.sum(own * mass >= n_ngb * mean))
    equal = heaviest <= mean * (1 + 1e-12)
    why = (f"a particle's own weight V_d sigma_d w(0) = {own:.4g} ({parameters.kernel}, {dim}D)" if equal else
           f"the heaviest particles' own weight, {needed:.4g} in units of the mean mass")
    raise UserError(f"n_neighbours = {n_ngb:g} cannot be met by {count} particles: {why} already reaches it (the "
                    f"Springel & Hernquist constraint has no solution); use n_neighbours > {needed:.4g}"
                    + ("" if equal else " or more equal masses"))


@dataclass
class Particles:
    """Host-side particle data (float64), the input of a simulation."""

    pos: np.ndarray  # (N, 3)
    vel: np.ndarray  # (N, 3)
    mass: np.ndarray  # (N,)
    entropy: np.ndarray  # (N,) A = P / rho^gamma, whatever thermal variable the formulation evolves
    h: np.ndarray  # (N,) initial guess of the smoothing length (support radius)
    ids: np.ndarray = field(default=None)  # (N,)
    # (N,) optional: the specific internal energy u to start from; the thermal variable is then set from it with
    # each particle's SPH density of the first density pass (as GADGET-2 converts u to A), and ``entropy``
    # only serves that first pass
    internal_energy: np.ndarray | None = field(default=None)

    def __post_init__(self):
        n = len(self.mass)
        if self.ids is None:
            self.ids = np.arange(n)
        for name in ("pos", "vel"):
            if getattr(self, name).shape != (n, 3):
                raise ValueError(f"{name} must have shape ({n}, 3)")
        for name in ("mass", "entropy", "h", "ids", "internal_energy"):
            if getattr(self, name) is not None and getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape ({n},)")
        # values a run cannot start from (the grid would be planned from NaN, an h of 0 has no neighbours)
        for name, lowest, strict in (("pos", None, False), ("vel", None, False), ("mass", 0.0, True),
                                     ("h", 0.0, True), ("entropy", 0.0, False), ("internal_energy", 0.0, False)):
            values = getattr(self, name)
            if values is None:
                continue
            if not np.all(np.isfinite(values)):
                raise UserError(f"particles: {int(np.sum(~np.isfinite(values)))} non-finite values in {name}")
            if lowest is not None and np.any(values <= lowest if strict else values < lowest):
                raise UserError(f"particles: {name} must be {'>' if strict else '>='} {lowest:g} "
                                f"(smallest {np.min(values):g})")

    def __len__(self) -> int:
        return len(self.mass)


@dataclass
class Diagnostics:
    step: int
    time: float
    dt: float
    e_kin: float
    e_int: float
    momentum: tuple[float, float, float]
    mass: float
    h_max: float
    dt_next: float
    active: int = 0  # particles whose forces were computed in the step
    e_pot: float = 0.0  # gravitational potential energy (0 without self-gravity)

    @property
    def e_tot(self) -> float:
        return self.e_kin + self.e_int + self.e_pot

    def row(self) -> dict:
        return {"step": self.step, "time": self.time, "dt": self.dt, "E_kin": self.e_kin, "E_int": self.e_int,
                "E_tot": self.e_tot, "px": self.momentum[0], "py": self.momentum[1], "pz": self.momentum[2],
                "mass": self.mass, "h_max": self.h_max, "active": self.active, "E_pot": self.e_pot}


class ParameterRows:
    """The run-time scalars by name (``fields.REAL_PARAMETERS`` / ``INT_PARAMETERS``): host copies and the
    device rows ``params`` and ``iparams`` the loop bodies index with P_* / I_*."""

    def __init__(self, backend: Backend, arrays: dict):
        self.backend = backend
        self.real = np.zeros(table.PARAMETER_INDEX["N_PARAMS"])
        self.int = np.zeros(table.PARAMETER_INDEX["N_IPARAMS"], dtype=np.int64)
        self.arrays = arrays
        self._uploaded_int = None

    def set(self, **values) -> None:
        for name, value in values.items():
            k = table.PARAMETER_INDEX[f"P_{name.upper()}"]
            self.real[k:k + np.size(value)] = value

    def set_int(self, **values) -> None:
        for name, value in values.items():
            k = table.PARAMETER_INDEX[f"I_{name.upper()}"]
            self.int[k:k + np.size(value)] = value

    def allocate(self) -> None:
        self.arrays["params"] = self.backend.from_numpy(table.REAL, self.real)
        self.arrays["iparams"] = self.backend.from_numpy(table.INT, self.int)
        self._uploaded_int = self.int.copy()

    def upload(self, reals_only: bool = False, ints_only: bool = False) -> None:
        """Copy the scalars to the device (the int ones only when they changed)."""
        if not ints_only:
            self.backend.copy_into(self.arrays["params"], self.real)
        if not reals_only and not np.array_equal(self._uploaded_int, self.int):
            self.backend.copy_into(self.arrays["iparams"], self.int)
            self._uploaded_int = self.int.copy()


class Simulation:
    """A gas of SPH particles evolved by one backend. ``run`` advances to given times exactly."""

    DISTRIBUTED = False  # one rank of an MPI run (gpusph.parallel.DistributedSimulation)

    def __init__(self, particles: Particles, domain: Domain, parameters: Parameters | None = None,
                 backend: str | Backend | None = None, device: str | None = None, precision: str = "f64"):
        self.parameters = parameters = replace(parameters) if parameters else Parameters()
        parameters.check()
        self.domain = domain
        self.backend = be = (backend if isinstance(backend, Backend)
                             else backends_pkg.make_backend(backend, device, precision))
        self.n = n = len(particles)
        if n == 0:
            raise UserError("no particles")
        dim = domain.dim
        self.config = parameters.kernel_config(domain)
        if self.DISTRIBUTED:
            self.config = replace(self.config, distributed=True)
        self.walk_lanes = parameters.walk_lanes or (WALK_LANES_CUDA if (be.device, be.name) == ("cuda", "warp") else 1)
        if not (self.config.individual_steps and not self.DISTRIBUTED):
            self.walk_lanes = 1  # only a sub-step launches a pass over few particles
        if self.walk_lanes > 1:
            self.config = replace(self.config, walk_lanes=True)
        self.scheme = self.config.scheme  # the formulation's module
        self.host = host_binding(self.config)
        self.arrays: dict = {}  # every device array, by field name
        self.launches = Launches(compile_launches(be, self.config), self.arrays)

        n_ngb = parameters.neighbour_number(dim)
        check_neighbour_number(particles.mass, parameters, dim)
        self.rows = rows = ParameterRows(be, self.arrays)
        rows.set(**{name: getattr(parameters, name) for name, _, _ in table.REAL_PARAMETERS
                    if getattr(parameters, name, None) is not None})
        rows.set(thermal_courant=parameters.thermal_courant_of(self.scheme),
                 alpha_min=parameters.switch_value("alpha_min"), alpha_decay=parameters.switch_value("alpha_decay"),
                 m_sph=n_ngb * self._mean_mass(particles),
                 eta_crit=(kernels.UNIT_BALL_VOLUME[dim] / n_ngb) ** (1.0 / dim),
                 box_x=[s if s > 0 else 1.0 for s in domain.size])
        rows.set_int(n=n, max_h_iterations=parameters.max_h_iterations)
        if self.config.uses_gravity:
            if parameters.softening is None:
                raise UserError(f"gravity={parameters.gravity} needs a softening length (--set softening=...)")
            if any(domain.periodic[:dim]):
                raise UserError("self-gravity runs in an open box only (periodic gravity needs Ewald summation)")
            rows.set(softening_support=SOFTENING_SUPPORT * parameters.softening)
        self.individual = self.config.individual_steps
        factor = parameters.limiter_factor
        rows.set_int(bin_limit=factor.bit_length() - 1 if factor > 0 else NO_LIMIT)
        self.active_blocks = -(-n // table.ACTIVE_BLOCK)
        self.active_groups = -(-self.active_blocks // table.ACTIVE_BLOCK)
        rows.set_int(nactive_blocks=self.active_blocks, nactive_groups=self.active_groups)

        pos = np.array(particles.pos, dtype=np.float64)
        self._check_inside(pos)
        initial = {"pos": pos, "vel": particles.vel, "vel_pred": particles.vel, "mass": particles.mass,
                   "thermal": particles.entropy, "thermal_pred": particles.entropy, "h": particles.h,
                   "ids": particles.ids, "alpha_visc": np.full(n, parameters.alpha), "balsara": np.ones(n),
                   "alpha_cond": np.full(n, parameters.alpha_u), **self._initial_fields()}
        for name in table.run_arrays():
            f = table.FIELDS[name]
            used = table.compiled(f, self.config)
            if name in initial and used:
                self.arrays[name] = be.from_numpy(f.kind, initial[name])
            else:  # a field compiled out keeps a single row: no kernel reads it
                self.arrays[name] = be.array(f.kind, n if used else 1)
        self.arrays["active_block"] = be.array(table.INT, self.active_blocks if self.individual else 1)
        self.arrays["active_group"] = be.array(table.INT, self.active_groups + 1 if self.individual else 1)
        self.arrays["raised"] = be.array(table.INT, 1)
        lane_slots = min(LANE_THREADS, n * self.walk_lanes) if self.walk_lanes > 1 else 1
        rows.set_int(walk_lanes=self.walk_lanes, lane_slots=lane_slots)
        counts = lanes.slot_counts(lane_kernels()) if self.walk_lanes > 1 else {}
        for kind, name in lanes.LANE_ARRAYS.items():
            self.arrays[name] = be.array(kind, max(1, counts.get(kind, 0) * lane_slots))
        self.lane_slots = lane_slots
        carried = {name: table.FIELDS[name].kind for name in table.carried(self.config)}
        self.grid = HashGrid(domain, be, self.launches, self.arrays, carried, n, parameters.cells_per_h,
                             reorder_templates(self.config) if self.individual else None)
        self.grid.cell_budget_n = self.particle_count
        self.reduction = ReductionTree(be, self.launches, self.arrays, n, parameters.reduce_block)
        self.tree = None
        self.grid_builds = self.tree_builds = 0  # grid builds so far, and at the tree's last build
        if self.config.uses_tree:
            self.tree = GravityTree(be, self.launches, self.arrays, rows, n, dim, parameters.tree_leaf)
        else:  # the direct summation's launch takes the tree's arrays too: a single row each
            for name, f in table.FIELDS.items():
                if f.role == table.TREE:
                    self.arrays[name] = be.array(f.kind, 1)
        rows.set_int(reduce_rows=self.reduction.blocks, reduce_last_rows=self.reduction.last_rows)
        # the global step's launches in one sequence without a host round trip (one CUDA graph where the runner
        # captures one): where no host decision falls inside a step (no open axis whose bounding box the grid
        # needs, no tree, a single process)
        self.run_sequence = be.sequence_runner()
        self.step_in_one_sequence = (not self.individual and not self.DISTRIBUTED
                                     and not self.config.uses_gravity and all(domain.periodic[:dim]))
        rows.allocate()
        self.h_loops = 0.0  # neighbour loops of the h iteration, summed over particles and steps
        self.thermal_limited_steps = 0  # steps whose length the thermal time step set
        self.floored_particle_steps = 0  # particles held by the energy floor, summed over steps
        self.updates = 0  # particle updates (density and force passes), summed over steps
        self.raised = 0  # the time-step limiter's signals raised so far (the device counter "raised" as last read)
        self.output_state = None  # inside ``_drifted_to``: the run's own state (arrays, time, parameter row)
        self.skin = 0.0  # how far any particle may have drifted since the grid was built
        self.grid_h = 0.0  # the largest h the grid was built for
        self.grid_finest = 0.0  # the largest h of its finest level
        # individual time steps: every particle's step ends at the interval's last tick; the clock
        self.synchronised = True
        self.tick = 0
        self.interval = (0.0, 0.0, 0.0)  # (start time, Delta, end time)

        self.profile = False  # when on, every phase is synchronised and timed into self.phase_times
        self.phase_times: dict[str, float] = {}
        self.time = 0.0
        self.step_count = 0
        self.h_max, self.h_min, self.bbox = self._initial_extent(particles, pos)
        self.compute_forces()
        if self.scheme.THERMAL == "energy" or particles.internal_energy is not None:
            # the initial conditions give A (or u); energy formulations evolve u = A rho^(gamma-1)/(gamma-1),
            # taken with the SPH density of the first pass, so that both start from the same pressures
            rho = be.to_numpy(self.arrays["rho"]).astype(np.float64)
            if particles.internal_energy is not None:
                by_id = np.argsort(particles.ids)  # particles are in cell order now: u follows its id
                current = be.to_numpy(self.arrays["ids"])
                u = np.asarray(particles.internal_energy, dtype=np.float64)[by_id][
                    np.searchsorted(particles.ids[by_id], current)]
            else:
                entropy = be.to_numpy(self.arrays["thermal"]).astype(np.float64)
                u = self.host.internal_energy_from_entropy(entropy, rho, parameters.gamma)
            thermal = self.host.thermal_from_internal_energy(u, rho, parameters.gamma)
            be.copy_into(self.arrays["thermal"], thermal)
            be.copy_into(self.arrays["thermal_pred"], thermal)
            self.compute_forces()
        if self.config.uses_cullen_dehnen:
            self.launches("alpha_switch_start", n)
        self.initial = self._reduce(step=0, dt=0.0)

    # ------------------------------------------------------------------ helpers
    def _initial_fields(self) -> dict[str, np.ndarray]:
        """Initial values of fields beyond the particles' own (a distributed rank marks its halo copies)."""
        return {}

    def _initial_extent(self, particles: Particles, pos: np.ndarray) -> tuple:
        """The largest and smallest h and the bounding box of the run's initial particles."""
        return float(np.max(particles.h)), float(np.min(particles.h)), (pos.min(axis=0), pos.max(axis=0))

    def _mean_mass(self, particles: Particles) -> float:
        """The mean particle mass of the run (M_sph = N_ngb times it)."""
        return float(np.mean(particles.mass))

    def _merge(self, first: str = "reduce") -> dict:
        """The reduction tree's result over every particle of the run (``ReductionTree.rows`` / ``merge``; a
        distributed run merges every rank's rows here)."""
        return self.reduction.merge(self.reduction.rows(first))

    @property
    def particle_count(self) -> int:
        """The run's particles (a distributed rank holds some of them: ``self.n`` are the rows it computes)."""
        return self.n

    @contextlib.contextmanager
    def _phase(self, name: str):
        if not self.profile:
            yield
            return
        self.backend.synchronize()
        start = wallclock.perf_counter()
        yield
        self.backend.synchronize()
        self.phase_times[name] = self.phase_times.get(name, 0.0) + wallclock.perf_counter() - start

    def _unconverged_cause(self, count: int) -> str:
        """Why the h iteration failed for ``count`` particles: coincident particles (k at one point weigh k own
        terms, which may reach M_sph), else the iteration's budget."""
        be, a = self.backend, self.arrays
        status = be.to_numpy(a["status"]) % table.STATUS["STATUS_ITERATION"]
        failed = np.flatnonzero(status == table.STATUS["STATUS_NOT_CONVERGED"])
        pos = be.to_numpy(a["pos"]).astype(np.float64)
        _, inverse, counts = np.unique(pos, axis=0, return_inverse=True, return_counts=True)
        shared = counts[inverse.ravel()][failed]
        if np.any(shared > 1):
            return (f"h iteration did not converge for {count} particles: {int(np.sum(shared > 1))} of them share "
                    f"their position with up to {int(shared.max()) - 1} others (k coincident particles weigh k times "
                    f"{kernels.own_weight(self.parameters.kernel, self.domain.dim):.4g} of the "
                    f"{self.parameters.neighbour_number(self.domain.dim):g} neighbours the constraint asks for); "
                    "remove the duplicate particles")
        return (f"h iteration did not converge for {count} particles (raise max_h_iterations or loosen "
                "h_tolerance)")

    def _check_inside(self, pos: np.ndarray) -> None:
        d = self.domain
        for axis in range(3):
            if axis >= d.dim and np.any(pos[:, axis] != 0):
                raise UserError(f"a {d.dim}D run needs coordinate {axis} = 0")
            if axis < d.dim and d.periodic[axis]:
                lo, hi = d.lower[axis], d.lower[axis] + d.size[axis]
                if np.any(pos[:, axis] < lo) or np.any(pos[:, axis] >= hi):
                    raise UserError(f"particles outside the periodic box on axis {axis}")

    # ------------------------------------------------------------------ passes
    def _list_active(self) -> int:
        """The active list (particles whose step ends at this tick) by the blocked prefix sum; its length."""
        if not self.individual:
            return self.n
        blocks, groups = self.active_blocks, self.active_groups
        self.launches("count_active", blocks)
        self.launches("scan_active_groups", groups)
        self.launches("scan_active", 1)
        self.launches("list_active", blocks)
        return int(self.backend.to_numpy(self.arrays["active_group"])[groups])

    def lanes_of(self, name: str, n_active: int) -> int:
        """The lanes kernel ``name``'s walks are dealt out to over ``n_active`` of the active list: the run's
        where the kernel is compiled so and the lanes' threads fit the lane arrays, else 1 (one thread each)."""
        if name + lanes.LANES_SUFFIX in self.launches.kernels and n_active * self.walk_lanes <= self.lane_slots:
            return self.walk_lanes
        return 1

    def _launch_active(self, name: str, n_active: int) -> None:
        """Kernel ``name`` for the active particles: over the active list (its walks dealt out to lanes where
        ``lanes_of`` says so), or over all when all are."""
        if n_active == self.n:
            self.launches(name, self.n)
        elif n_active > 0:
            dealt = self.lanes_of(name, n_active)
            if dealt > 1:
                self.launches(name + lanes.LANES_SUFFIX, n_active * dealt)
                self.launches(name + lanes.FINISH_SUFFIX, n_active)
            else:
                self.launches.active(name, n_active)

    def _grid_kept(self) -> bool:
        """Whether the grid built earlier serves this sub-step (individual time steps only)."""
        return (self.individual and self.grid.plan is not None and self.skin <= GRID_SKIN * self.grid_finest
                and self.grid_h / GRID_H_RANGE <= self.h_max <= GRID_H_RANGE * self.grid_h
                and self.reduced["level_reach"] <= GRID_H_RANGE * self.grid_h)

    def _build_grid(self, h: float) -> None:
        self.grid_builds += 1  # each build reorders the particles
        levels = level_count(h, self.h_min, self.parameters.grid_levels_in(self.domain.dim))
        self.skin = 0.0
        self.grid_h = h
        self.grid_finest = h / 2 ** (levels - 1)
        self.rows.set(walk_skin=0.0)
        self.rows.set_int(cell_test=int(h >= CELL_TEST_H_RANGE * self.h_min))
        self.grid.build(h, self.bbox, self.rows, levels)

    def density_pass(self, keep_grid: bool = False, smoothing_on_device: bool = False) -> int:
        """The grid for the current largest h (or, with ``keep_grid``, the one built earlier, every walk
        reaching as far farther as particles may have drifted since), then pass 1 (h iteration, density,
        pressure, ...) for the active particles (all with the global step); returns how many were active.
        With ``smoothing_on_device`` the largest h and the levels' reach go from the pass's reduction to the
        parameter row on the device (``publish_smoothing``), with no host round trip, and the h iteration's
        status is left to the caller (``_smoothing_done``) on a later reduction that counts the same status."""
        with self._phase("grid"):
            if keep_grid:
                self.rows.set(walk_skin=self.skin)
                self.rows.upload(reals_only=True)
            else:
                self._build_grid(self.h_max)
            n_active = self._list_active()
        with self._phase("density"):
            self._launch_active("density_pass", n_active)
            self.grid.refresh_h_max()
        with self._phase("host sync"):
            if smoothing_on_device:
                self.reduction.launch("reduce_smoothing")
                self.launches("publish_smoothing", 1, target=self.reduction.last)
            else:
                self._smoothing_done(self._merge("reduce_smoothing"))
                self.rows.upload()
        self._after_density()
        return n_active

    def _smoothing_done(self, red: dict) -> None:
        """After a density pass, from a reduction that counts its status: the h iteration's failures stop the
        run; its neighbour loops are counted; the largest h and the levels' reach go to the parameter rows."""
        self.h_loops += red["h_loops"]
        if red["not_converged"] > 0:
            raise SimulationError(self._unconverged_cause(int(red["not_converged"])))
        if red["bad_pressure"] > 0:
            raise SimulationError(f"the pressure of {int(red['bad_pressure'])} particles is "
                                  f"negative at t = {self.time:.6g}: their thermal energy went negative (a "
                                  "non-conservative formulation at a hot/cold contact, or a time step too long)")
        if red["grid_too_small"] > 0:
            raise UserError("a smoothing length reached half the periodic box: the box is too small for "
                            "the resolution (use more particles across it, or fewer neighbours)")
        self.h_max = red["h_max"]
        self.rows.set(h_max=self.h_max, level_reach=red["level_reach"])

    def _before_forces(self) -> None:
        """After the drift, before the grid (a distributed run moves particles between ranks and refreshes its
        halo here)."""

    def _after_kick(self) -> None:
        """(Individual time steps) after the active particles' kicks (a distributed run refreshes its halo
        copies from their owners here)."""

    def _total(self, count: int) -> int:
        """A count of this process's particles summed over the run (a distributed run's ranks)."""
        return count

    def _merge_wake(self) -> None:
        """After a limiter signal: a distributed run merges the signal its halo copies received into their
        owners' and hands the merged value back."""

    def _any_raised(self, count: int) -> bool:
        """Whether the limiter's last signals raised a particle's (on any rank of a distributed run)."""
        return count != self.raised

    def _after_density(self) -> None:
        """Between the two passes (a distributed run sends its halo copies their density-pass results here)."""

    def force_pass(self, n_active: int | None = None) -> None:
        """Pass 2: accelerations, the thermal rate, local time steps (of the active particles)."""
        with self._phase("force"):
            self._launch_active("force_pass", self.n if n_active is None else n_active)

    def gravity_pass(self, n_active: int | None = None) -> None:
        """Self-gravity (where on): the tree of every particle's current position (where the grid has not been
        built since the tree, so no particle has moved in memory, the last tree with its moments anew), then
        for the active particles the acceleration added to the force pass's, the potential and the time
        step's bound."""
        with self._phase("gravity"):
            if self.tree is not None:
                if self.tree_builds == self.grid_builds:  # no reorder since the tree's build
                    self.tree.refresh()
                else:
                    self.tree.build(self.bbox)
                    self.tree_builds = self.grid_builds
            self._launch_active("gravity_pass", self.n if n_active is None else n_active)

    def compute_forces(self, keep_grid: bool = False, smoothing_on_device: bool = False) -> int:
        n_active = self.density_pass(keep_grid, smoothing_on_device)
        self.force_pass(n_active)
        if self.config.uses_gravity:
            self.gravity_pass(n_active)
        return n_active

    def _reduce(self, step: int, dt: float, active: int | None = None, merged: dict | None = None) -> Diagnostics:
        self.reduced = red = self._merge() if merged is None else merged
        self.h_max = red["h_max"]
        self.h_min = red["h_min"]
        self.bbox = (red["x_min"], red["x_max"])
        dt_next = red["dt_min"]
        if step > 0:
            self.floored_particle_steps += int(red["on_floor"])
        self.thermal_limits_next = self.config.thermal_timestep and red["dt_thermal_min"] < dt_next
        if self.thermal_limits_next:
            # with individual steps each particle's bin takes its own thermal step: no global stall
            if not self.individual and red["dt_thermal_min"] < THERMAL_STALL * dt_next:
                raise SimulationError(
                    f"at t = {self.time:.6g} the thermal variable falls to zero at a finite rate: the step that "
                    f"keeps it positive ({red['dt_thermal_min']:.3g}) is below {THERMAL_STALL:g} of the Courant "
                    f"step ({dt_next:.3g}); formulation '{self.parameters.formulation}' drives it negative")
            dt_next = red["dt_thermal_min"]
        diag = Diagnostics(step=step, time=self.time, dt=dt, e_kin=red["e_kin"], e_int=red["e_int"],
                           momentum=tuple(float(x) for x in red["p"]), mass=red["mass"], h_max=self.h_max,
                           dt_next=dt_next, active=self.particle_count if active is None else active,
                           e_pot=red["e_pot"])
        self.last = diag  # before the guard: the step that stopped a run is the run record's last row
        if step > 0:
            self._guard(diag)
        return diag

    def _guard(self, diag: Diagnostics) -> None:
        """The blow-up guard, on each step's reduction (no extra work): a non-finite or grown total energy, a
        collapsed time step. With self-gravity and individual steps the energy is current only where every
        particle is active (an inactive one's potential is that of its last step)."""
        first = self.initial
        if math.isfinite(first.dt_next) and not diag.dt_next >= DT_COLLAPSE * first.dt_next:
            raise SimulationError(f"at t = {self.time:.6g} the time step collapsed to {diag.dt_next:.3g} "
                                  f"({diag.dt_next / first.dt_next:.3g} of the first step's): the run is blowing up")
        guard = self.parameters.energy_guard
        if guard <= 0 or (self.config.uses_gravity and self.individual and diag.active < self.n):
            return
        grown = (diag.e_tot - first.e_tot) / max(abs(first.e_tot), 1e-300)
        if not grown <= guard:  # NaN too
            raise SimulationError(
                f"at t = {self.time:.6g} the total energy has grown by {grown:.3g} of its initial value (the "
                f"guard stops at {guard:g}, --set energy_guard): the run is blowing up; take shorter time "
                f"steps (--set courant, now {self.parameters.courant:g})")

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float) -> Diagnostics:
        """Advance by dt (the caller keeps dt within the Courant limit, see ``run``): the global step.

        Where no host decision falls inside a step (``step_in_one_sequence``) its launches are one sequence with
        no host round trip: the largest h and the levels' reach go from the density pass's reduction to the
        force pass on the device, and the h iteration's status is checked after the step on the step's own
        reduction, which counts the same status (the force pass and the kicks leave it and h as they are). The
        same launches in the same order, so the same bits; a failed h iteration stops the run one force pass
        and kick later. Where the runner collects (``run_sequence``: a CUDA graph on Warp, where asked for) the
        launches are handed to it together (the grid's parameters are then uploaded before the first runs,
        which reads none of them), else made as they are asked for."""
        if self.individual:
            raise UserError("step(dt) is the global step: with time_steps = individual, advance with run()")
        if self.thermal_limits_next:  # the step allowed was the thermal one
            self.thermal_limited_steps += 1
        self.rows.set(dt=dt, half_dt=0.5 * dt)
        one_sequence = self.step_in_one_sequence and not self.profile
        with self.launches.collecting(one_sequence and self.run_sequence.collects) as calls:
            with self._phase("integrate"):
                self.rows.upload(reals_only=True)
                self.launches("kick_drift", self.n)
            if not all(self.domain.periodic[:self.domain.dim]):
                with self._phase("host sync"):
                    red = self._merge()
                    self.bbox = (red["x_min"], red["x_max"])
            self._before_forces()
            self.compute_forces(smoothing_on_device=one_sequence)
            with self._phase("integrate"):
                self.launches("kick", self.n)
                if self.config.uses_switches:
                    self.launches("dissipation_switches", self.n)
            if one_sequence:
                self.reduction.launch("reduce")
        self.run_sequence(calls)
        merged = None
        if one_sequence:
            merged = self.reduction.merge(self.reduction.read())
            self._smoothing_done(merged)
        self.time += dt
        self.step_count += 1
        self.updates += self.particle_count
        with self._phase("host sync"):
            return self._reduce(self.step_count, dt, merged=merged)

    # ------------------------------------------------------------------ individual time steps
    def _limit(self, n_active: int) -> None:
        """The limiter's wake-up: active particles signal their bins, too long steps are cut short; the woken
        signal theirs, round after round, until no step is longer than the limit allows next to any other."""
        if self.parameters.limiter_factor == 0:
            return
        raised = self.arrays["raised"]  # counts every signal ever raised: signals that add none wake nobody
        self._launch_active("limiter_scatter", n_active)
        for _ in range(MAX_WAKE_ROUNDS):
            self._merge_wake()
            count = int(self.backend.to_numpy(raised)[0])
            if not self._any_raised(count):
                return
            self.raised = count
            self.launches("wake", self.n)
            self.launches("limiter_scatter", self.n)
        raise SimulationError(f"the time-step limiter's wake-up did not settle in {MAX_WAKE_ROUNDS} rounds "
                              f"at t = {self.time:.6g}")

    def open_interval(self, stop: float) -> None:
        """At a synchronisation point: the interval Delta (the stop split into equal intervals no longer than
        the shortest time step times the largest power of two, at most 2^max_time_bins, below the longest),
        then every particle's bin and opening kick, and the limiter's wake-up."""
        dt_min, dt_max = self.last.dt_next, self.reduced["dt_max"]
        if not (dt_min > 0 and math.isfinite(dt_min) and dt_max >= dt_min):
            raise SimulationError(f"invalid time step {dt_min} at t = {self.time}")
        # the shortest step a power of two below the longest: the deepest bin then wastes nothing
        bins = min(self.parameters.max_time_bins, math.floor(math.log2(min(dt_max / dt_min, TICKS))))
        longest = dt_min * 2.0 ** bins
        remaining = stop - self.time
        n_intervals = max(1, math.ceil(remaining / longest * (1 - 1e-12)))
        delta = remaining / n_intervals
        self.interval = (self.time, delta, stop if n_intervals == 1 else self.time + delta)
        self.tick = 0
        self.rows.set(tick_time=delta / TICKS)
        self.rows.set_int(tick=0)
        with self._phase("integrate"):
            self.rows.upload()
            self.launches("open_step", self.n)
            self._after_kick()
            self._limit(self.n)
        with self._phase("host sync"):
            self.reduced = self._merge()
            self._check_bins()
        self.synchronised = False

    def _check_bins(self) -> None:
        if self.reduced["bin_max"] > table.TICK_BITS:
            raise SimulationError(f"at t = {self.time:.6g} a time step is shorter than 2^-{table.TICK_BITS} of the "
                                  f"interval ({self.interval[1]:.3g}): the time steps collapsed")

    def substep(self) -> Diagnostics:
        """To the next tick at which a step ends (individual time steps): every particle drifted, the active
        ones' density and force passes, their closing kick and, unless the interval ends here, their next bin
        and opening kick, and the limiter's wake-up."""
        gap = int(round(self.reduced["tick_gap"]))
        if not 0 < gap <= TICKS - self.tick:
            raise SimulationError(f"the clock of the time bins is broken at t = {self.time:.6g} (gap {gap})")
        dt = gap * (self.interval[1] / TICKS)
        self.tick += gap
        self.rows.set(dt=dt, half_dt=0.5 * dt)
        self.rows.set_int(tick=self.tick)
        with self._phase("integrate"):
            self.rows.upload()
            self.launches("drift", self.n)
        self.skin += self.reduced["speed_max"] * dt
        keep_grid = self._grid_kept()
        if not keep_grid and not all(self.domain.periodic[:self.domain.dim]):
            with self._phase("host sync"):
                red = self._merge()
                self.bbox = (red["x_min"], red["x_max"])
        if not keep_grid:
            self._before_forces()
        n_active = self.compute_forces(keep_grid)
        with self._phase("integrate"):
            if self.tick == TICKS:
                self._launch_active("close_step", n_active)
                self._after_kick()
                self.synchronised = True
            else:
                self._launch_active("close_and_open", n_active)
                self._after_kick()
                self._limit(n_active)
            self.time = self._clock_time(self.tick)
        self.step_count += 1
        active = self._total(n_active)
        self.updates += active
        with self._phase("host sync"):
            self._reduce(self.step_count, dt, active=active)
            self._check_bins()
        return self.last

    def _clock_time(self, tick: int) -> float:
        """The time of a tick of the synchronisation interval (its end exactly, despite round-off)."""
        start, delta, end = self.interval
        return end if tick >= TICKS else start + tick * (delta / TICKS)

    def _next_tick_time(self) -> float:
        """The time of the next sub-step (individual time steps), as ``substep`` will set it."""
        return self._clock_time(self.tick + int(round(self.reduced["tick_gap"])))

    @contextlib.contextmanager
    def _drifted_to(self, t: float):
        """(Individual time steps) the state at a time t between two sub-steps, for an output: every particle
        drifted there as a sub-step drifts it (positions with their half-kicked velocities; v, the thermal
        variable, h, the density, pressure, sound speed predicted), as GADGET and SWIFT write snapshots between
        their time steps, so that no step is cut short for an output. On copies: the run's own state, and so
        the run itself, is the same with outputs and without; ``state()`` inside gives that state."""
        be, a = self.backend, self.arrays
        written = [name for name in self.launches.kernels["drift"][1] if name in table.FIELDS]
        saved = {name: be.to_numpy(a[name]) for name in written}
        saved_time, saved_rows = self.time, self.rows.real.copy()
        dt = t - self.time
        self.rows.set(dt=dt, half_dt=0.5 * dt)
        self.rows.upload(reals_only=True)
        self.launches("drift", self.n)
        self.time, self.output_state = t, (saved, saved_time, saved_rows)
        try:
            yield
        finally:
            for name, values in saved.items():
                be.copy_into(a[name], values)
            self.time, self.output_state = saved_time, None
            self.rows.real[:] = saved_rows
            self.rows.upload(reals_only=True)

    def run(self, t_end: float, output_times=(), on_output: Callable | None = None,
            on_step: Callable | None = None, max_steps: int | None = None) -> Diagnostics:
        """Advance to t_end, landing exactly on each output time (and calling ``on_output`` there).

        The interval to the next stop is split into equal steps no longer than the Courant step, so the run
        lands on the stop without a tiny last step. With individual time steps the synchronisation intervals
        (``open_interval``) run to t_end, each sub-step by sub-step (``substep``), ``on_step`` after each; an
        output time between two sub-steps is the state drifted there (``_drifted_to``), which leaves the run as
        it is without outputs."""
        if not (math.isfinite(t_end) and t_end >= self.time):
            raise UserError(f"run to t = {t_end}: the end time must be finite and not before now ({self.time:g})")
        outputs = sorted({float(t) for t in output_times if self.time < t < t_end})
        if self.individual:
            return self._run_individual(t_end, outputs, on_output, on_step, max_steps)
        for stop in outputs + [float(t_end)]:
            while self.time < stop:
                if max_steps is not None and self.step_count >= max_steps:
                    return self.last
                dt_cfl = self.last.dt_next
                if not (dt_cfl > 0 and math.isfinite(dt_cfl)):
                    raise SimulationError(f"invalid time step {dt_cfl} at t = {self.time}")
                remaining = stop - self.time
                n_steps = max(1, math.ceil(remaining / dt_cfl * (1 - 1e-12)))
                dt = remaining / n_steps
                diag = self.step(dt)
                if n_steps == 1:
                    self.time = stop  # exactly, despite round-off in the sum of steps
                    diag.time = stop
                if on_step:
                    on_step(diag)
            if on_output:
                on_output(self)
        return self.last

    def _run_individual(self, t_end: float, outputs: list, on_output, on_step, max_steps) -> Diagnostics:
        outputs = list(outputs)
        while self.time < t_end:
            if max_steps is not None and self.step_count >= max_steps:
                return self.last
            if self.synchronised:
                self.open_interval(t_end)
            while outputs and outputs[0] < self._next_tick_time():
                output = outputs.pop(0)
                if on_output:
                    with self._drifted_to(output):
                        on_output(self)
            diag = self.substep()
            if on_step:
                on_step(diag)
            while outputs and outputs[0] <= self.time:  # an output on this sub-step's tick
                outputs.pop(0)
                if on_output:
                    on_output(self)
        if on_output:
            on_output(self)
        return self.last

    def scale_velocities(self, factor: float) -> None:
        """Multiply every velocity by ``factor`` (used to damp motion, e.g. when relaxing a glass)."""
        be, a = self.backend, self.arrays
        vel = be.to_numpy(a["vel"]) * factor
        be.copy_into(a["vel"], vel)
        be.copy_into(a["vel_pred"], vel)

    def neighbour_counts(self) -> dict[str, np.ndarray]:
        """Per particle (keyed by id order): neighbours within h_i, within max(h_i, h_j) (j != i) and
        candidates visited, at the current smoothing lengths, on a grid built for them."""
        be, a = self.backend, self.arrays
        h = be.to_numpy(a["h"])
        h_max, self.h_min = float(h.max()), float(h.min())
        self._build_grid(h_max)
        self.grid.refresh_h_max()
        # the levels' reach of these h (the reduction's, as after a density pass)
        self.rows.set(h_max=h_max, level_reach=self._merge()["level_reach"])
        self.rows.upload()
        counts = be.array(table.INT, 3 * self.n)
        self.launches("neighbour_count", self.n, counts=counts)
        counted = be.to_numpy(counts)[: 3 * self.n].reshape(self.n, 3)
        rank = np.argsort(be.to_numpy(a["ids"]))
        return {"density": counted[rank, 0], "force": counted[rank, 1], "candidates": counted[rank, 2]}

    # ------------------------------------------------------------------ checkpoints
    # the host side of the state between two steps (with the device arrays, everything a step reads): a run
    # restored from it continues to the bit as the uninterrupted one
    HOST_STATE = ("time", "step_count", "h_max", "h_min", "bbox", "reduced", "thermal_limits_next", "skin",
                  "grid_h", "grid_finest", "synchronised", "tick", "interval", "h_loops", "thermal_limited_steps",
                  "floored_particle_steps", "updates", "raised", "grid_builds", "tree_builds")

    def state(self) -> tuple[dict[str, np.ndarray], dict]:
        """The run's state between two steps: every device array (host copies, in the run's precision) and
        the host scalars (``HOST_STATE``, the last and first diagnostics, the parameter rows, the grid's plan,
        the gravity tree's levels)."""
        arrays = {name: self.backend.to_numpy(array) for name, array in self.arrays.items()}
        host = {name: copy.deepcopy(getattr(self, name)) for name in self.HOST_STATE}  # not the live objects
        rows_real = self.rows.real
        if self.output_state is not None:  # at an output between two sub-steps: the state the run goes on from
            saved, host["time"], rows_real = self.output_state
            arrays.update(saved)
        host.update(last=asdict(self.last), initial=asdict(self.initial), rows_real=rows_real.copy(),
                    rows_int=self.rows.int.copy(),
                    grid_plan=[(p.lower, p.inv_cell, p.ncell) for p in self.grid.plan or []],
                    grid_ncells=self.grid.ncells, n=self.n, config=self.config.key())
        if self.tree is not None:  # the last build's levels, for a refresh of its moments
            host["tree"] = {"levels": list(self.tree.levels), "nodes": self.tree.nodes,
                            "capacity": self.tree.capacity}
        return arrays, host

    def restore(self, arrays: dict[str, np.ndarray], host: dict) -> None:
        """Put back a ``state()`` of a run of the same setup, backend and precision."""
        if host["n"] != self.n or host["config"] != self.config.key():
            raise UserError("the checkpoint is of another run (its particles or configuration differ)")
        missing = [name for name in self.HOST_STATE if name not in host]
        if missing:
            raise UserError(f"the checkpoint was written by another version of gpusph (it lacks {', '.join(missing)})")
        be = self.backend
        for name, values in arrays.items():
            current = self.arrays.get(name)
            if current is not None and be.nbytes(current) == values.nbytes:  # the same kind and length
                be.copy_into(current, values)
            else:  # the grid's cells, allocated for another cell count
                kind = table.INT if values.dtype.kind == "i" else (table.VEC if values.ndim == 2 else table.REAL)
                self.arrays[name] = be.from_numpy(kind, values)
        for name in self.HOST_STATE:
            setattr(self, name, host[name])
        self.bbox = tuple(np.asarray(x) for x in host["bbox"])
        self.interval = tuple(host["interval"])
        self.last, self.initial = (Diagnostics(**{**host[k], "momentum": tuple(host[k]["momentum"])})
                                   for k in ("last", "initial"))
        self.rows.real[:] = host["rows_real"]
        self.rows.int[:] = host["rows_int"]
        self.rows._uploaded_int = self.rows.int.copy()
        self.grid.plan = [GridPlan(tuple(lo), tuple(inv), tuple(nc)) for lo, inv, nc in host["grid_plan"]] or None
        self.grid.ncells = host["grid_ncells"]
        self.grid.capacity = max(self.grid.capacity, self.grid.ncells)
        if self.tree is not None:
            tree = host["tree"]
            self.tree.levels = [tuple(level) for level in tree["levels"]]
            self.tree.nodes, self.tree.capacity = tree["nodes"], tree["capacity"]

    def device_bytes(self) -> int:
        """Bytes of device memory in the simulation's arrays (the fields, the grid's cells and spare copies,
        the reduction tree), as allocated now."""
        arrays = {id(a): a for a in [*self.arrays.values(), *self.grid.spare.values(),
                                     *(level for _, level in self.reduction.levels)]}
        return sum(self.backend.nbytes(a) for a in arrays.values())

    # ------------------------------------------------------------------ output
    def write_snapshot(self, path: str, parameters: dict | None = None) -> str:
        """The current state as a GADGET-layout HDF5 snapshot (``io.snapshot``), as ``gpusph run`` writes
        them, written atomically; ``parameters`` go to its ``/Parameters`` group."""
        from .run import write_particles

        write_particles(path, self, self.particles(),
                        {"Formulation": self.scheme.DESCRIPTION, **(parameters or {})})
        return path

    def particles(self) -> dict[str, np.ndarray]:
        """Host copies of the particle data (in the current, cell-sorted order): the output fields of
        ``fields.FIELDS`` by name, and both forms of the thermal variable, ``entropy`` A and
        ``internal_energy`` u."""
        be, a = self.backend, self.arrays
        # individual time steps: v and the thermal variable of the current time are the predicted ones (the
        # kicked ones are a half step ahead where a step is open)
        source = {"vel": "vel_pred", "thermal": "thermal_pred"} if self.individual else {}
        out = {name: be.to_numpy(a[source.get(name, name)])[: self.n].astype(np.int64 if f.kind == table.INT
                                                                           else np.float64)
               for name, f in table.FIELDS.items() if f.output and table.compiled(f, self.config)}
        gamma = self.parameters.gamma
        if self.scheme.THERMAL == "entropy":
            out["entropy"] = out["thermal"]
            out["internal_energy"] = self.host.internal_energy_from_thermal(out["thermal"], out["rho"], gamma)
        else:  # u is evolved: A = P / rho^gamma
            out["internal_energy"] = out["thermal"]
            out["entropy"] = self.host.entropy_from_pressure(out["pressure"], out["rho"], gamma)
        return out
