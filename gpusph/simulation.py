"""The step loop: backend-agnostic, drives the grid, the two passes and the leapfrog integrator.

One step (kick-drift-kick leapfrog with a global Courant time step, as GADGET-2 does it):

    kick_drift   v += a dt/2, A += dA/dt dt/2, x += v dt, predict v and A at t + dt
    grid         cell of each particle, counting sort, physical reorder by cell
    density      h iteration on the seed's constraint, rho, f_i, P_i, c_i   (retried on a larger grid if a
                 particle's h outgrows the cells)
    force        a_i, dA_i/dt, signal velocities -> local time steps
    kick         v += a dt/2, A += dA/dt dt/2
    reduce       conserved quantities, the next dt, the largest h (one small host transfer)
"""

from __future__ import annotations

import contextlib
import math
import time as wallclock
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from . import backends as backends_pkg
from .backends import loops
from .backends.base import Backend, KernelConfig
from .backends.codegen import INT_ARRAY, REAL_ARRAY, VEC_ARRAY
from .errors import SimulationError, UserError
from .grid import Domain, GridPlan, plan_grid
from .physics import kernels
from .physics.cooling import COOLING_FUNCTIONS
from .physics.viscosity import VISCOSITY_SWITCHES
from .physics.formulations import FORMULATIONS
from .physics.host import host_physics

# Arrays that belong to a particle and move with it when particles are reordered by cell.
_CARRIED = dict(loops.CARRIED)
# Arrays recomputed every step from the carried ones.
_DERIVED = {"rho": REAL_ARRAY, "grad_h": REAL_ARRAY, "pressure": REAL_ARRAY, "c_sound": REAL_ARRAY,
            "force_factor": REAL_ARRAY, "balsara": REAL_ARRAY, "status": INT_ARRAY, "accel": VEC_ARRAY,
            "dentropy_dt": REAL_ARRAY, "dt_local": REAL_ARRAY, "div_v": REAL_ARRAY, "cell_of": INT_ARRAY, "order": INT_ARRAY}


@dataclass
class Parameters:
    """Physical and numerical parameters (``--set key=value``)."""

    gamma: float = 5.0 / 3.0
    formulation: str = "entropy"  # entropy | energy | energy-hbar | energy-wbar | geometric (see physics.formulations)
    alpha: float = 1.0  # artificial viscosity (with a switch: each particle's starting value)
    viscosity_switch: str = "constant"  # constant | morris-monaghan (time-dependent alpha, 1997)
    alpha_min: float = 0.1
    alpha_max: float = 2.0
    alpha_decay: float = 0.2  # l of tau = h / (l c), h the support radius
    # the viscosity sees the velocity jump left at the pair midpoint by slope-limited linear reconstruction
    # (Frontiere et al. 2017, Rosswog 2020; see physics.reconstruction) instead of the raw difference
    viscosity_reconstruction: bool = False
    reconstruction_residual: float = 0.0  # the fraction of the raw jump the reconstruction always leaves
    conduction: bool = False  # artificial conduction of Price (2008)
    alpha_u: float = 1.0  # its strength
    cooling: str = "none"  # none | floor (du/dt = -(u - cooling_u_floor) / cooling_time, solved exactly)
    cooling_u_floor: float = 0.0
    cooling_time: float = 1.0
    viscosity: bool = True
    balsara: bool = False
    kernel: str = "cubic"
    n_neighbours: float | None = None  # weighted neighbour number; None: the kernel's default for the dim
    courant: float = 0.15  # dt_i = 2 C h_i / v_sig,i (GADGET-2 convention, h = support radius)
    h_tolerance: float = 1e-5  # relative tolerance on the constraint (tighter costs loops, not accuracy)
    max_h_iterations: int = 100
    h_accept: float = 1e-3  # accept a Newton step |dh|/h below this without re-evaluating (0: always verify)
    cells_per_h: int = 2  # cell edge = largest h / cells_per_h (measured fastest, see the README)
    reduce_block: int = 64  # particles per row of the first reduction level

    def check(self) -> None:
        if self.formulation not in FORMULATIONS:
            raise UserError(f"unknown formulation '{self.formulation}' (choose from {', '.join(FORMULATIONS)})")
        if self.cooling != "none" and self.cooling not in COOLING_FUNCTIONS:
            raise UserError(f"unknown cooling '{self.cooling}' (choose from none, {', '.join(COOLING_FUNCTIONS)})")
        if not self.cooling_time > 0 or self.cooling_u_floor < 0:
            raise UserError("cooling_time must be > 0 and cooling_u_floor >= 0")
        if self.viscosity_switch not in VISCOSITY_SWITCHES:
            raise UserError(f"unknown viscosity_switch '{self.viscosity_switch}' "
                            f"(choose from {', '.join(VISCOSITY_SWITCHES)})")
        if not 0 <= self.alpha_min <= self.alpha_max or not self.alpha_decay > 0:
            raise UserError("need 0 <= alpha_min <= alpha_max and alpha_decay > 0")
        if self.alpha_u < 0:
            raise UserError(f"alpha_u must be >= 0 (got {self.alpha_u})")
        if self.kernel not in kernels.KERNELS:
            raise UserError(f"unknown kernel '{self.kernel}' (choose from {', '.join(kernels.KERNELS)})")
        if not self.gamma > 1.0:
            raise UserError(f"gamma must be > 1 (got {self.gamma})")
        if not 0 <= self.reconstruction_residual <= 1:
            raise UserError(f"reconstruction_residual must lie in [0, 1] (got {self.reconstruction_residual})")
        if self.alpha < 0:
            raise UserError(f"alpha must be >= 0 (got {self.alpha})")
        if not 0 < self.courant <= 1:
            raise UserError(f"courant must be in (0, 1] (got {self.courant})")
        if not 0 <= self.h_accept < 0.1:
            raise UserError(f"h_accept must be in [0, 0.1) (got {self.h_accept})")
        if not 0 < self.h_tolerance < 0.1:
            raise UserError(f"h_tolerance must be in (0, 0.1) (got {self.h_tolerance})")
        if not (isinstance(self.cells_per_h, int) and 1 <= self.cells_per_h <= 8):
            raise UserError(f"cells_per_h must be an integer in [1, 8] (got {self.cells_per_h})")
        if self.n_neighbours is not None and not self.n_neighbours > 1:
            raise UserError(f"n_neighbours must be > 1 (got {self.n_neighbours})")


@dataclass
class Particles:
    """Host-side particle data (float64), the input of a simulation and the content of a snapshot."""

    pos: np.ndarray  # (N, 3)
    vel: np.ndarray  # (N, 3)
    mass: np.ndarray  # (N,)
    entropy: np.ndarray  # (N,) A = P / rho^gamma
    h: np.ndarray  # (N,) initial guess of the smoothing length (support radius)
    ids: np.ndarray = field(default=None)  # (N,)

    def __post_init__(self):
        n = len(self.mass)
        if self.ids is None:
            self.ids = np.arange(n)
        for name in ("pos", "vel"):
            if getattr(self, name).shape != (n, 3):
                raise ValueError(f"{name} must have shape ({n}, 3)")
        for name in ("mass", "entropy", "h", "ids"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape ({n},)")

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

    @property
    def e_tot(self) -> float:
        return self.e_kin + self.e_int

    def row(self) -> dict:
        return {"step": self.step, "time": self.time, "dt": self.dt, "E_kin": self.e_kin, "E_int": self.e_int,
                "E_tot": self.e_tot, "px": self.momentum[0], "py": self.momentum[1], "pz": self.momentum[2],
                "mass": self.mass, "h_max": self.h_max}


class Simulation:
    """A gas of SPH particles evolved by one backend. ``run`` advances to given times exactly."""

    def __init__(self, particles: Particles, domain: Domain, parameters: Parameters | None = None,
                 backend: str | Backend | None = None, device: str | None = None, precision: str = "f64"):
        self.parameters = parameters = replace(parameters) if parameters else Parameters()
        parameters.check()
        self.domain = domain
        self.backend = backend if isinstance(backend, Backend) else backends_pkg.make_backend(backend, device, precision)
        self.n = len(particles)
        if self.n == 0:
            raise UserError("no particles")
        dim = domain.dim
        self.config = KernelConfig(dim=dim, periodic=tuple(bool(p) for p in domain.periodic),
                                   kernel=parameters.kernel, viscosity=parameters.viscosity,
                                   balsara=parameters.balsara, formulation=parameters.formulation,
                                   conduction=parameters.conduction, cooling=parameters.cooling,
                                   alpha_switch=parameters.viscosity_switch != "constant",
                                   reconstruction=parameters.viscosity_reconstruction)
        self.kernels = self.backend.compile(self.config)
        n_ngb = parameters.n_neighbours or kernels.default_neighbours(parameters.kernel, dim)
        self.params = np.zeros(loops.N_PARAMS)
        self.params[loops.P_GAMMA] = parameters.gamma
        self.params[loops.P_ALPHA] = parameters.alpha
        self.params[loops.P_ALPHA_U] = parameters.alpha_u
        self.params[loops.P_COOLING_U_FLOOR] = parameters.cooling_u_floor
        self.params[loops.P_COOLING_TIME] = parameters.cooling_time
        self.params[loops.P_ALPHA_MIN] = parameters.alpha_min
        self.params[loops.P_ALPHA_MAX] = parameters.alpha_max
        self.params[loops.P_ALPHA_DECAY] = parameters.alpha_decay
        self.params[loops.P_M_SPH] = n_ngb * float(np.mean(particles.mass))
        self.params[loops.P_RECONSTRUCTION_RESIDUAL] = parameters.reconstruction_residual
        self.params[loops.P_ETA_CRIT] = (kernels.UNIT_BALL_VOLUME[dim] / n_ngb) ** (1.0 / dim)
        self.params[loops.P_H_TOLERANCE] = parameters.h_tolerance
        self.params[loops.P_H_ACCEPT] = parameters.h_accept
        self.params[loops.P_COURANT] = parameters.courant
        self.params[loops.P_BOX_X:loops.P_BOX_X + 3] = [s if s > 0 else 1.0 for s in domain.size]
        self.iparams = np.zeros(loops.N_IPARAMS, dtype=np.int64)
        self.iparams[loops.I_N] = self.n
        self.iparams[loops.I_MAX_H_ITERATIONS] = parameters.max_h_iterations
        self.n_blocks = (self.n + parameters.reduce_block - 1) // parameters.reduce_block
        self.iparams[loops.I_REDUCE_ROWS] = self.n_blocks

        be = self.backend
        pos = np.array(particles.pos, dtype=np.float64)
        self._check_inside(pos)
        host = {"pos": pos, "vel": particles.vel, "vel_pred": particles.vel, "mass": particles.mass,
                "entropy": particles.entropy, "entropy_pred": particles.entropy, "h": particles.h,
                "ids": particles.ids, "alpha_visc": np.full(self.n, parameters.alpha)}
        self.arrays = {name: be.from_numpy(kind, host[name]) for name, kind in _CARRIED.items()}
        self.spare = {name: be.array(kind, self.n) for name, kind in _CARRIED.items()}
        self.arrays.update({name: be.array(kind, self.n) for name, kind in _DERIVED.items()})
        self.arrays["balsara"] = be.from_numpy(REAL_ARRAY, np.ones(self.n))
        rows = self.n if self.config.uses_reconstruction else 1  # read only where it is on
        self.arrays.update({name: be.array(VEC_ARRAY, rows) for name in loops.GRADIENT_ROWS})
        self.reduction_levels = self._reduction_tree(self.n_blocks)
        self.dev_params = be.from_numpy(REAL_ARRAY, self.params)
        self.dev_iparams = be.from_numpy(INT_ARRAY, self.iparams)
        self._uploaded_iparams = self.iparams.copy()
        self._cell_capacity = 0
        self.grid: GridPlan | None = None
        self.h_loops = 0.0  # neighbour loops of the h iteration, summed over particles and steps

        self.profile = False  # when on, every phase is synchronised and timed into self.phase_times
        self.phase_times: dict[str, float] = {}
        self.time = 0.0
        self.step_count = 0
        self.h_max = float(np.max(particles.h))
        self.bbox = (pos.min(axis=0), pos.max(axis=0))
        self._compute_forces()
        if parameters.formulation not in ("entropy", "pressure-entropy"):
            # the initial conditions give A; energy formulations evolve u = A rho^(gamma-1)/(gamma-1), taken
            # with the SPH density of the first pass, so that both start from the same pressures
            rho = be.to_numpy(self.arrays["rho"]).astype(np.float64)
            entropy = be.to_numpy(self.arrays["entropy"]).astype(np.float64)
            u = host_physics(dim).internal_energy_from_entropy(entropy, rho, parameters.gamma)
            be.copy_into(self.arrays["entropy"], u)
            be.copy_into(self.arrays["entropy_pred"], u)
            self._compute_forces()
        self.last = self._reduce(step=0, dt=0.0)
        self.initial = self.last

    # ------------------------------------------------------------------ helpers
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

    def _check_inside(self, pos: np.ndarray) -> None:
        d = self.domain
        for axis in range(3):
            if axis >= d.dim and np.any(pos[:, axis] != 0):
                raise UserError(f"a {d.dim}D run needs coordinate {axis} = 0")
            if axis < d.dim and d.periodic[axis]:
                lo, hi = d.lower[axis], d.lower[axis] + d.size[axis]
                if np.any(pos[:, axis] < lo) or np.any(pos[:, axis] >= hi):
                    raise UserError(f"particles outside the periodic box on axis {axis}")

    def _reduction_tree(self, rows: int) -> list:
        """Arrays of partial results, level by level, each padded with neutral rows to a multiple of COMBINE
        rows so that a combine thread never needs to know where the data end."""
        neutral = np.zeros(loops.N_REDUCED)
        neutral[loops.R_DT_MIN] = 1e30
        neutral[loops.R_X_MIN:loops.R_X_MIN + 3] = 1e30
        neutral[loops.R_X_MAX:loops.R_X_MAX + 3] = -1e30
        levels = []
        while True:
            padded = -(-rows // loops.COMBINE) * loops.COMBINE
            levels.append((rows, self.backend.from_numpy(REAL_ARRAY, np.tile(neutral, padded))))
            if rows <= 4 * loops.COMBINE:
                return levels
            rows = -(-rows // loops.COMBINE)

    def _upload_params(self) -> None:
        """Copy the run-time scalars to the device (the int ones only when they changed)."""
        self.backend.copy_into(self.dev_params, self.params)
        if self._uploaded_iparams is None or not np.array_equal(self._uploaded_iparams, self.iparams):
            self.backend.copy_into(self.dev_iparams, self.iparams)
            self._uploaded_iparams = self.iparams.copy()

    def _ensure_cells(self, ncells: int) -> None:
        if ncells <= self._cell_capacity:
            return
        capacity = int(ncells * 1.25) + 16
        be = self.backend
        for name in ("cell_count", "cell_start", "cell_end", "cell_fill"):
            self.arrays[name] = be.array(INT_ARRAY, capacity)
        self.arrays["block_sum"] = be.array(INT_ARRAY, capacity // loops.SCAN_BLOCK + 2)
        self._cell_capacity = capacity

    # ------------------------------------------------------------------ grid
    def _build_grid(self, h_needed: float) -> None:
        """Plan the cells, count-sort the particles by cell and reorder every carried array."""
        plan = plan_grid(self.domain, h_needed / self.parameters.cells_per_h, self.bbox[0], self.bbox[1],
                         max_cells=max(4 * self.n, 4096))
        self.grid = plan
        self._ensure_cells(plan.ncells)
        p, ip = self.params, self.iparams
        p[loops.P_H_REACH] = self.domain.reach
        p[loops.P_LO_X:loops.P_LO_X + 3] = plan.lower
        p[loops.P_INV_CELL_X:loops.P_INV_CELL_X + 3] = plan.inv_cell
        ip[loops.I_NCELL_X:loops.I_NCELL_X + 3] = plan.ncell
        ip[loops.I_NCELLS] = plan.ncells
        n_scan = (plan.ncells + loops.SCAN_BLOCK - 1) // loops.SCAN_BLOCK
        ip[loops.I_NSCAN_BLOCKS] = n_scan
        self._upload_params()
        k, a, n, nc = self.kernels, self.arrays, self.n, plan.ncells
        k["zero_cells"](nc, a["cell_count"])
        k["cell_index"](n, a["pos"], a["cell_of"], a["cell_count"], self.dev_params, self.dev_iparams)
        k["scan_blocks"](n_scan, a["cell_count"], a["cell_start"], a["block_sum"], self.dev_iparams)
        k["scan_block_sums"](1, a["block_sum"], self.dev_iparams)
        k["scan_finish"](nc, a["cell_count"], a["cell_start"], a["cell_end"], a["cell_fill"], a["block_sum"])
        k["scatter"](n, a["cell_of"], a["cell_start"], a["cell_fill"], a["order"])
        k["sort_cells"](nc, a["cell_start"], a["cell_end"], a["order"])
        k["reorder"](n, a["order"], *[a[name] for name in _CARRIED], *[self.spare[name] for name in _CARRIED])
        for name in _CARRIED:
            a[name], self.spare[name] = self.spare[name], a[name]

    # ------------------------------------------------------------------ passes
    def _density_pass(self) -> None:
        k, a = self.kernels, self.arrays
        with self._phase("grid"):
            self._build_grid(self.h_max)
        with self._phase("density"):
            k["density_pass"](self.n, a["pos"], a["vel_pred"], a["mass"], a["entropy_pred"], a["h"], a["rho"],
                              a["grad_h"], a["pressure"], a["c_sound"], a["force_factor"], a["balsara"],
                              *[a[name] for name in loops.GRADIENT_ROWS], a["status"], a["cell_start"],
                              a["cell_end"], self.dev_params, self.dev_iparams)
        with self._phase("host sync"):
            red = self._partials()
            self.h_loops += float(red[:, loops.R_H_LOOPS].sum())
            if red[:, loops.R_NOT_CONVERGED].sum() > 0:
                raise SimulationError(f"h iteration did not converge for {int(red[:, loops.R_NOT_CONVERGED].sum())}"
                                   " particles (raise max_h_iterations or loosen h_tolerance)")
            if red[:, loops.R_BAD_PRESSURE].sum() > 0:
                raise SimulationError(f"the pressure of {int(red[:, loops.R_BAD_PRESSURE].sum())} particles is "
                                   f"negative at t = {self.time:.6g}: their thermal energy went negative (a "
                                   "non-conservative formulation at a hot/cold contact, or a time step too long)")
            if red[:, loops.R_GRID_TOO_SMALL].sum() > 0:
                raise UserError("a smoothing length reached half the periodic box: the box is too small for "
                                "the resolution (use more particles across it, or fewer neighbours)")
            self.h_max = float(red[:, loops.R_H_MAX].max())
            self.params[loops.P_H_MAX] = self.h_max
            self._upload_params()

    def _force_pass(self) -> None:
        k, a = self.kernels, self.arrays
        with self._phase("force"):
            k["force_pass"](self.n, a["pos"], a["vel_pred"], a["mass"], a["h"], a["rho"], a["pressure"], a["c_sound"],
                            a["force_factor"], a["balsara"], a["alpha_visc"], a["entropy_pred"], a["grad_h"],
                            *[a[name] for name in loops.GRADIENT_ROWS], a["accel"], a["dentropy_dt"],
                            a["dt_local"],
                            a["div_v"], a["cell_start"], a["cell_end"], self.dev_params, self.dev_iparams)

    def _compute_forces(self) -> None:
        self._density_pass()
        self._force_pass()

    def _partials(self) -> np.ndarray:
        """Rows of partial reductions over all particles (a few hundred at most; the host merges them)."""
        k, a, levels = self.kernels, self.arrays, self.reduction_levels
        k["reduce"](self.n_blocks, a["pos"], a["vel"], a["mass"], a["entropy"], a["rho"], a["h"], a["dt_local"],
                    a["status"], levels[0][1], self.dev_params, self.dev_iparams)
        for (_, source), (rows, target) in zip(levels[:-1], levels[1:]):
            k["combine"](rows, source, target)
        rows, last = levels[-1]
        flat = self.backend.to_numpy(last).astype(np.float64)
        return flat[: rows * loops.N_REDUCED].reshape(rows, loops.N_REDUCED)

    def _reduce(self, step: int, dt: float) -> Diagnostics:
        red = self._partials()
        sums = red.sum(axis=0)
        self.h_max = float(red[:, loops.R_H_MAX].max())
        self.bbox = self._bounding_box(red)
        return Diagnostics(step=step, time=self.time, dt=dt, e_kin=float(sums[loops.R_E_KIN]),
                           e_int=float(sums[loops.R_E_INT]),
                           momentum=tuple(float(x) for x in sums[loops.R_PX:loops.R_PZ + 1]),
                           mass=float(sums[loops.R_MASS]), h_max=self.h_max,
                           dt_next=float(red[:, loops.R_DT_MIN].min()))

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float) -> Diagnostics:
        """Advance by dt (the caller keeps dt within the Courant limit, see ``run``)."""
        k, a = self.kernels, self.arrays
        self.params[loops.P_DT] = dt
        self.params[loops.P_HALF_DT] = 0.5 * dt
        with self._phase("integrate"):
            self.backend.copy_into(self.dev_params, self.params)
            k["kick_drift"](self.n, a["pos"], a["vel"], a["vel_pred"], a["accel"], a["entropy"],
                            a["entropy_pred"], a["dentropy_dt"], a["h"], a["div_v"], a["rho"], self.dev_params)
        if not all(self.domain.periodic[:self.domain.dim]):
            with self._phase("host sync"):
                self.bbox = self._bounding_box(self._partials())
        self._compute_forces()
        with self._phase("integrate"):
            k["kick"](self.n, a["vel"], a["vel_pred"], a["accel"], a["entropy"], a["entropy_pred"],
                      a["dentropy_dt"], a["rho"], self.dev_params)
            if self.config.alpha_switch:
                k["alpha_switch"](self.n, a["alpha_visc"], a["div_v"], a["h"], a["c_sound"], self.dev_params)
        self.time += dt
        self.step_count += 1
        with self._phase("host sync"):
            self.last = self._reduce(self.step_count, dt)
        return self.last

    @staticmethod
    def _bounding_box(red: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The particles' bounding box from rows of partial reductions (open axes span it)."""
        return (red[:, loops.R_X_MIN:loops.R_X_MIN + 3].min(axis=0),
                red[:, loops.R_X_MAX:loops.R_X_MAX + 3].max(axis=0))

    def run(self, t_end: float, output_times=(), on_output: Callable | None = None,
            on_step: Callable | None = None, max_steps: int | None = None) -> Diagnostics:
        """Advance to t_end, landing exactly on each output time (and calling ``on_output`` there).

        The interval to the next stop is split into equal steps no longer than the Courant step, so the run
        lands on the stop without a tiny last step."""
        stops = sorted({float(t) for t in output_times if self.time < t < t_end} | {float(t_end)})
        for stop in stops:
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
        h_max = float(be.to_numpy(a["h"]).max())
        self._build_grid(h_max)
        self.params[loops.P_H_MAX] = h_max
        self._upload_params()
        counts = be.array(INT_ARRAY, 3 * self.n)
        self.kernels["neighbour_count"](self.n, a["pos"], a["h"], counts, a["cell_start"], a["cell_end"],
                                        self.dev_params, self.dev_iparams)
        table = be.to_numpy(counts)[: 3 * self.n].reshape(self.n, 3)
        rank = np.argsort(be.to_numpy(a["ids"]))
        return {"density": table[rank, 0], "force": table[rank, 1], "candidates": table[rank, 2]}

    # ------------------------------------------------------------------ output
    def particles(self) -> dict[str, np.ndarray]:
        """Host copies of the particle data (in the current, cell-sorted order)."""
        be, a = self.backend, self.arrays
        out = {name: be.to_numpy(a[name]).astype(np.float64) for name in
               ("pos", "vel", "mass", "entropy", "h", "rho", "pressure", "grad_h", "c_sound", "accel",
                "dentropy_dt", "balsara", "alpha_visc")}
        out["ids"] = be.to_numpy(a["ids"]).astype(np.int64)
        gamma = self.parameters.gamma
        phys = host_physics(self.domain.dim)
        if self.parameters.formulation in ("entropy", "pressure-entropy"):
            out["internal_energy"] = phys.internal_energy_from_entropy(out["entropy"], out["rho"], gamma)
        else:  # the engine's thermal variable is u: report both u and A = P / rho^gamma
            out["internal_energy"] = out["entropy"]
            out["entropy"] = phys.entropy_from_pressure(out["pressure"], out["rho"], gamma)
        return out
