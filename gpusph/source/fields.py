"""The tables everything else is derived from: particle fields, run-time parameters, reduction slots.

``FIELDS`` names every device array: its kind (real, vec3 or int32), its role (carried with the particle when
particles are reordered by cell, written by a pass, the grid's, the reductions'), how many rows it has, the
configuration property it is compiled under, and the snapshot dataset it is written to. Allocation, the
generated reorder kernel, kernel signatures (a loop body's argument named like a field is that array), launches
by name, ``Simulation.particles()`` and the snapshot writer all read it (compare SWIFT's ``hydro_part.h`` with
``hydro_io.h``).

``REAL_PARAMETERS`` / ``INT_PARAMETERS`` are the run-time scalars that travel in the two small arrays
``params`` and ``iparams``: the index constants ``P_GAMMA``, ``I_N``, ... follow from the order.
``REDUCED`` lists the slots of the deterministic reduction tree with the operation that merges them.
"""

from __future__ import annotations

from dataclasses import dataclass

# ---- kinds of device arrays ----
REAL = "real"
VEC = "vec"
INT = "int"

# ---- roles ----
CARRIED = "carried"  # belongs to a particle: moves with it when particles are reordered by cell
DENSITY = "density"  # written by the density pass
FORCE = "force"  # written by the force pass
GRID = "grid"  # the hash grid's
ACTIVITY = "activity"  # individual time steps: the list of active particles and its block counts
TREE = "tree"  # the gravity tree's: particles in tree order, the nodes (owned by gpusph.gravity.GravityTree)
RUN = "run"  # the run-time parameter rows
REDUCTION = "reduction"  # the reduction tree's levels, diagnostics
IMAGE = "image"  # an SPH-interpolated image's (gpusph.source.images): the quantity drawn, the pixels

# ---- sizes ----
PER_PARTICLE = "particles"
PER_CELL = "cells"
PER_SCAN_BLOCK = "scan blocks"
PER_SCAN_GROUP = "scan groups"  # groups of SCAN_BLOCK scan blocks
PER_ACTIVE_BLOCK = "active blocks"  # blocks of ACTIVE_BLOCK particles, for the compaction of the active list
PER_ACTIVE_GROUP = "active groups"  # groups of ACTIVE_BLOCK active blocks
OWN = "own"  # sized by its owner (parameter rows, reduction levels)


@dataclass(frozen=True)
class Field:
    kind: str
    role: str
    doc: str
    snapshot: str | None = None  # the GADGET HDF5 dataset it is written to
    size: str = PER_PARTICLE
    when: str | None = None  # a KernelConfig property: a single row unless it is true
    output: bool = False  # returned by Simulation.particles()
    scratch: bool = False  # read only in the sub-step that writes it: never carried
    snapshot_when: str | None = None  # a KernelConfig property: the snapshot dataset is written only if true


FIELDS: dict[str, Field] = {
    "pos": Field(VEC, CARRIED, "position", "Coordinates", output=True),
    "vel": Field(VEC, CARRIED, "velocity", "Velocities", output=True),
    "vel_pred": Field(VEC, CARRIED, "velocity predicted at the end of the step (GADGET-2), read by the passes"),
    "mass": Field(REAL, CARRIED, "mass", "Masses", output=True),
    "thermal": Field(REAL, CARRIED, "the thermal variable: entropic function A or internal energy u, as the "
                     "formulation's THERMAL says", output=True),
    "thermal_pred": Field(REAL, CARRIED, "the thermal variable predicted at the end of the step"),
    "h": Field(REAL, CARRIED, "smoothing length = kernel support radius", "SmoothingLength", output=True),
    "ids": Field(INT, CARRIED, "particle identifier", "ParticleIDs", output=True),
    "alpha_visc": Field(REAL, CARRIED, "per-particle viscosity coefficient (Morris & Monaghan 1997, Cullen & "
                        "Dehnen 2010)", "ViscosityParameters", output=True, snapshot_when="uses_alpha_switch"),
    "rho": Field(REAL, DENSITY, "density (pressure-entropy: y_i / A_i^(1/gamma))", "Density", output=True),
    "grad_h": Field(REAL, DENSITY, "grad-h factor f_i (pressure-entropy: the correction q_i)", output=True),
    "pressure": Field(REAL, DENSITY, "pressure", "Pressure", output=True),
    "c_sound": Field(REAL, DENSITY, "sound speed", output=True),
    "force_factor": Field(REAL, DENSITY, "what particle i brings to every pair's pressure term"),
    "balsara": Field(REAL, DENSITY, "Balsara (1995) factor, 1 where the switch is off", output=True),
    "grad_vx": Field(VEC, DENSITY, "row x of the velocity gradient", when="uses_velocity_gradient"),
    "grad_vy": Field(VEC, DENSITY, "row y of the velocity gradient", when="uses_velocity_gradient"),
    "grad_vz": Field(VEC, DENSITY, "row z of the velocity gradient", when="uses_velocity_gradient"),
    "status": Field(INT, DENSITY, "h iteration: state + STATUS_ITERATION * neighbour loops"),
    "accel": Field(VEC, FORCE, "acceleration (with self-gravity where on)", "Acceleration", output=True,
                   snapshot_when="uses_gravity"),
    "potential": Field(REAL, FORCE, "gravitational potential", "Potential", when="uses_gravity", output=True),
    "thermal_rate": Field(REAL, FORCE, "d(thermal)/dt", output=True),
    "dt_local": Field(REAL, FORCE, "the particle's Courant time step"),
    "dt_thermal": Field(REAL, FORCE, "the thermal variable's time step C_u |thermal / rate| where it falls",
                        when="thermal_timestep"),
    "div_v": Field(REAL, FORCE, "velocity divergence"),
    "div_v_previous": Field(REAL, CARRIED, "Cullen & Dehnen (2010): the velocity gradient's trace at the end of "
                            "the particle's previous step", when="uses_cullen_dehnen"),
    "shock_limiter": Field(REAL, FORCE, "Cullen & Dehnen (2010): the shear limiter xi_i", when="uses_cullen_dehnen",
                           scratch=True),
    "v_signal": Field(REAL, FORCE, "the signal velocity max_j [(c_i + c_j)/2 - min(w_ij, 0)] of Cullen & Dehnen "
                      "(2010), the switches' decay time h / v_sig", when="uses_signal_velocity", scratch=True),
    "alpha_cond": Field(REAL, CARRIED, "per-particle conduction coefficient alpha_u,i (Price 2008)",
                        "DiffusionParameters", when="uses_conduction_switch", output=True),
    "laplace_u": Field(REAL, FORCE, "laplacian of the internal energy (Brookshaw 1985), the conduction switch's "
                       "source", when="uses_conduction_switch", scratch=True),
    "alpha_visc_ngb": Field(REAL, FORCE, "the largest viscosity coefficient among the neighbours, i included (the "
                            "conduction switch's limiter)", when="uses_conduction_switch", scratch=True),
    "time_bin": Field(INT, CARRIED, "individual time steps: the bin b of the step, Delta / 2^b",
                      when="individual_steps", output=True),
    "tick_begin": Field(INT, CARRIED, "individual time steps: the tick the particle's step began at",
                        when="individual_steps"),
    "tick_end": Field(INT, CARRIED, "individual time steps: the tick it ends at (active when the clock is "
                      "there)", when="individual_steps"),
    "ngb_bin": Field(INT, FORCE, "individual time steps: the deepest bin among the neighbours (the limiter)",
                     when="individual_steps", scratch=True),
    "ngb_bin_min": Field(INT, FORCE, "individual time steps: the shallowest bin among the neighbours",
                         when="individual_steps", scratch=True),
    "limiter_signal": Field(INT, FORCE, "individual time steps: 1 where an opened step may be too short for a "
                            "neighbour's (its bin deepened, or a neighbour sits more than the limit shallower)",
                            when="individual_steps", scratch=True),
    "wake_bin": Field(INT, FORCE, "individual time steps: the deepest bin of an active neighbour (the "
                      "limiter's wake-up)", when="individual_steps", scratch=True),
    "raised": Field(INT, ACTIVITY, "the limiter's signals raised (an int32 counter: a round of signals that "
                    "leaves it unchanged would wake nobody, and ends the wake-up)", size=OWN),
    "active_list": Field(INT, ACTIVITY, "indices of the active particles, in particle order"),
    "active_block": Field(INT, ACTIVITY, "active particles per block, then their exclusive scan inside the "
                          "block's group", size=PER_ACTIVE_BLOCK),
    "active_group": Field(INT, ACTIVITY, "active particles per group of blocks, then their exclusive scan; the "
                          "total after the last group", size=PER_ACTIVE_GROUP),
    "lane_real": Field(REAL, ACTIVITY, "a walk dealt out to lanes (gpusph.source.lanes): each lane's part of the "
                       "real accumulators", size=OWN, when="walk_lanes"),
    "lane_vec": Field(VEC, ACTIVITY, "and of the vector ones", size=OWN, when="walk_lanes"),
    "lane_int": Field(INT, ACTIVITY, "and of the integer ones", size=OWN, when="walk_lanes"),
    "ghost": Field(INT, CARRIED, "a distributed run: 1 for a copy of another rank's particle (a halo particle: "
                   "a neighbour only, never updated here), 0 for the rank's own", when="distributed"),
    "grid_level": Field(INT, CARRIED, "the level of the grid the particle was placed in at the last build",
                        when="grid_levels"),
    "cell_of": Field(INT, GRID, "the particle's cell"),
    "order": Field(INT, GRID, "old index of the k-th particle of the new order"),
    "cell_count": Field(INT, GRID, "particles per cell", size=PER_CELL),
    "cell_start": Field(INT, GRID, "first particle of a cell", size=PER_CELL),
    "cell_end": Field(INT, GRID, "one past the last particle of a cell", size=PER_CELL),
    "cell_h_max": Field(REAL, GRID, "the largest h of a cell's particles, at the last density pass", size=PER_CELL),
    "cell_fill": Field(INT, GRID, "particles placed in a cell so far", size=PER_CELL),
    "block_sum": Field(INT, GRID, "totals of the scan blocks, then their exclusive scan inside the block's group",
                       size=PER_SCAN_BLOCK),
    "group_sum": Field(INT, GRID, "totals of the groups of scan blocks, then their exclusive scan",
                       size=PER_SCAN_GROUP),
    "tree_key": Field(INT, TREE, "Morton keys, sorted (to the sort's power of two)", size=OWN, when="uses_tree"),
    "tree_order": Field(INT, TREE, "the particle index of each place in tree order", size=OWN, when="uses_tree"),
    "tree_stage": Field(INT, TREE, "the bitonic sort's stage (k, j)", size=OWN, when="uses_tree"),
    "tree_pos": Field(VEC, TREE, "positions in tree order", size=OWN, when="uses_tree"),
    "tree_mass": Field(REAL, TREE, "masses in tree order", size=OWN, when="uses_tree"),
    "tree_node": Field(INT, TREE, "the node of the level being built each particle sits in (-1: in a leaf)",
                       size=OWN, when="uses_tree"),
    "tree_block": Field(INT, TREE, "new nodes per block of particles, then their exclusive scan", size=OWN,
                        when="uses_tree"),
    "node_first": Field(INT, TREE, "a node's first particle in tree order", size=OWN, when="uses_tree"),
    "node_end": Field(INT, TREE, "one past its last particle", size=OWN, when="uses_tree"),
    "node_child": Field(INT, TREE, "its first child (-1: a leaf)", size=OWN, when="uses_tree"),
    "node_parent": Field(INT, TREE, "its parent (-1: the root)", size=OWN, when="uses_tree"),
    "node_next": Field(INT, TREE, "the node the walk goes on to once this one is done (-1: the end)", size=OWN,
                       when="uses_tree"),
    "node_mass": Field(REAL, TREE, "a node's mass", size=OWN, when="uses_tree"),
    "node_edge": Field(REAL, TREE, "its cube's edge", size=OWN, when="uses_tree"),
    "node_com": Field(VEC, TREE, "its centre of mass", size=OWN, when="uses_tree"),
    "node_radius": Field(REAL, TREE, "the radius about the centre of mass that holds its particles", size=OWN,
                         when="uses_tree"),
    "node_quad_diag": Field(VEC, TREE, "its traceless quadrupole about the centre of mass: xx, yy, zz", size=OWN,
                            when="uses_tree"),
    "node_quad_off": Field(VEC, TREE, "and xy, xz, yz", size=OWN, when="uses_tree"),
    "params": Field(REAL, RUN, "run-time reals, indexed by P_*", size=OWN),
    "iparams": Field(INT, RUN, "run-time ints, indexed by I_*", size=OWN),
    "partials": Field(REAL, REDUCTION, "first level of the reduction tree", size=OWN),
    "source": Field(REAL, REDUCTION, "a level of the reduction tree being merged", size=OWN),
    "target": Field(REAL, REDUCTION, "the level it is merged into", size=OWN),
    "counts": Field(INT, REDUCTION, "neighbour-search diagnostics, three per particle", size=OWN),
    "quantity": Field(REAL, IMAGE, "the particle quantity an image interpolates (a slice: A_j / rho_j; a "
                      "density-weighted projection: A_j)", when="images"),
    "column_kernel": Field(REAL, IMAGE, "the smoothing kernel integrated along a line of sight, F(R / h) h^2, "
                           "tabulated at COLUMN_ENTRIES points of R / h in [0, 1]", size=OWN, when="images"),
    "pixels": Field(VEC, IMAGE, "an image's pixels: sum_j K_j q_j, sum_j K_j / rho_j, sum_j K_j (K_j = m_j W or "
                    "m_j F: gpusph.source.images)", size=OWN, when="images"),
}

# datasets a snapshot holds beyond the fields: both forms of the thermal variable
DERIVED_OUTPUTS = {"entropy": "Entropy", "internal_energy": "InternalEnergy"}


def compiled(f: Field, config) -> bool:
    """Whether field ``f`` is in use under ``config`` (a KernelConfig; None: every field)."""
    return f.when is None or config is None or bool(getattr(config, f.when))


def carried(config=None) -> list[str]:
    """The fields that move with their particle when particles are reordered (those in use under config).
    With individual time steps an inactive particle keeps what its last passes wrote, so those fields move
    with it too."""
    passes = (DENSITY, FORCE) if config is not None and config.individual_steps else ()
    return [name for name, f in FIELDS.items() if compiled(f, config) and not f.scratch
            and (f.role == CARRIED or (f.role in passes and f.size == PER_PARTICLE))]


def run_arrays() -> list[str]:
    """The per-particle arrays a run allocates (not the grid's, not an image's)."""
    return [name for name, f in FIELDS.items() if f.size == PER_PARTICLE and f.role not in (GRID, IMAGE)]


def kinds() -> dict[str, str]:
    return {name: f.kind for name, f in FIELDS.items()}


def snapshot_names(config=None) -> dict[str, str]:
    """Engine (or derived) name -> GADGET dataset name, of the fields written under ``config`` (a
    KernelConfig; None: every field)."""
    names = {name: f.snapshot for name, f in FIELDS.items() if f.snapshot and compiled(f, config)
             and (f.snapshot_when is None or config is None or getattr(config, f.snapshot_when))}
    return {**names, **DERIVED_OUTPUTS}


MAX_LEVELS = 4  # levels of the hash grid hierarchy at most (one per octave of h)

# ---- run-time parameters: (name, entries, what it is). Names that are Parameters fields are copied from them.
REAL_PARAMETERS = (
    ("gamma", 1, "adiabatic index"),
    ("alpha", 1, "artificial viscosity"),
    ("m_sph", 1, "M_sph = N_ngb * mean mass, of the Springel & Hernquist 2002 constraint"),
    ("h_tolerance", 1, "relative tolerance on the constraint"),
    ("courant", 1, "dt_i = 2 C h_i / v_sig,i"),
    ("dt", 1, "the step"),
    ("half_dt", 1, "half the step"),
    ("h_reach", 1, "the largest h the box allows (half the shortest periodic length)"),
    ("lo_x", 3 * MAX_LEVELS, "grid origin (x, y, z) of each level"),
    ("inv_cell_x", 3 * MAX_LEVELS, "inverse cell edge (x, y, z) of each level"),
    ("box_x", 3, "periodic length (x, y, z)"),
    ("h_max", 1, "the largest h after the density pass"),
    ("level_reach", 1, "the grid levels' reach: level L's particles have h <= this / 2^L (the force pass "
     "searches max(h_i, it) on each level)"),
    ("h_accept", 1, "relative Newton step below which the h iteration stops without a verification loop"),
    ("alpha_u", 1, "artificial conduction (Price 2008): the coefficient, or each particle's start with the switch"),
    ("alpha_u_min", 1, "conduction switch: the floor of alpha_u,i"),
    ("alpha_u_max", 1, "conduction switch: the ceiling of alpha_u,i"),
    ("conduction_beta", 1, "conduction switch: the strength of its laplacian source"),
    ("cooling_u_floor", 1, "cooling: the internal energy floor"),
    ("cooling_time", 1, "cooling: the cooling time"),
    ("alpha_min", 1, "per-particle viscosity (Morris & Monaghan 1997, Cullen & Dehnen 2010): the floor"),
    ("alpha_max", 1, ""),
    ("alpha_decay", 1, ""),
    ("eta_crit", 1, "viscosity reconstruction: the mean particle spacing over the support radius"),
    ("reconstruction_residual", 1, "the fraction of the velocity jump the reconstruction always leaves"),
    ("thermal_courant", 1, "C_u of the thermal time step dt_i <= C_u thermal_i / |d thermal_i / dt|"),
    ("energy_floor", 1, "the internal energy no particle is let below, where that is on"),
    ("tick_time", 1, "individual time steps: the time of one tick, Delta / 2^TICK_BITS"),
    ("gravitational_constant", 1, "self-gravity: G"),
    ("softening", 1, "self-gravity: the Plummer-equivalent softening length epsilon"),
    ("softening_support", 1, "self-gravity: the support of the spline softening, SOFTENING_SUPPORT epsilon"),
    ("tree_opening", 1, "self-gravity: the opening angle theta of the tree walk"),
    ("gravity_eta", 1, "self-gravity: eta of the time step sqrt(2 eta epsilon / |a|)"),
    ("tree_lo", 3, "self-gravity: the tree cube's lower corner"),
    ("tree_edge", 1, "self-gravity: the tree cube's edge"),
    ("tree_scale", 1, "self-gravity: deepest-level cells per unit length, 2^TREE_BITS / edge"),
    ("walk_skin", 1, "how far any particle may have drifted since the grid was built (0 with the global step, "
     "which builds it every step): every neighbour walk searches this much farther"),
    ("image_origin", 3, "an image's corner: where pixel (0, 0)'s lower corner lies"),
    ("image_step_u", 3, "an image's pixel edge along its width, as a vector"),
    ("image_step_v", 3, "and along its height"),
)
INT_PARAMETERS = (
    ("n", 1, "number of particles"),
    ("ncell_x", 3 * MAX_LEVELS, "cells per axis (x, y, z) of each level"),
    ("cell_base", MAX_LEVELS, "the first cell of each level"),
    ("levels", 1, "levels of the grid"),
    ("cell_test", 1, "1: the symmetric walks drop the cells at either end of a row that none of their particles "
     "reaches (from each cell's largest h); 0: they walk the whole chord (where h varies little the test drops "
     "almost nothing and costs its reads)"),
    ("ncells", 1, "cells in all"),
    ("max_h_iterations", 1, ""),
    ("reduce_rows", 1, "rows of the first reduction level (each sums every reduce_rows-th particle)"),
    ("reduce_last_rows", 1, "rows of the reduction tree's last level (merged by the host, or on the device by "
     "publish_smoothing)"),
    ("nscan_blocks", 1, "blocks of the exclusive scan"),
    ("nscan_groups", 1, "groups of blocks of the exclusive scan"),
    ("tick", 1, "individual time steps: the clock, in ticks since the synchronisation point"),
    ("bin_limit", 1, "individual time steps: the most bins a particle may be shallower than a neighbour"),
    ("nactive_blocks", 1, "blocks of the active list's compaction"),
    ("nactive_groups", 1, "groups of blocks of the active list's compaction"),
    ("walk_lanes", 1, "individual time steps: the threads a walk dealt out to lanes is shared by"),
    ("lane_slots", 1, "the (particle, lane) slots of the lane arrays"),
    ("tree_leaf", 1, "self-gravity: a tree node of at most this many particles is a leaf"),
    ("tree_level", 1, "self-gravity: the tree level being built"),
    ("tree_level_start", 1, "self-gravity: its first node"),
    ("tree_level_nodes", 1, "self-gravity: its nodes"),
    ("tree_next_start", 1, "self-gravity: the first node of the level below it"),
    ("tree_divisor", 1, "self-gravity: 2^(DIM (TREE_BITS - L - 1)): a key over it is its cell at level L + 1"),
    ("tree_blocks", 1, "self-gravity: blocks of TREE_BLOCK particles"),
    ("tree_nodes", 1, "self-gravity: nodes in all"),
    ("image_width", 1, "an image's pixels across"),
    ("image_column", 1, "1: an image is a column along the line of sight, 0: a slice"),
)


def _indices(table, prefix: str, count: str) -> dict[str, int]:
    """Offsets of a table of (name, entries, ...) rows: PREFIX_NAME for each, and ``count`` for the total."""
    out, k = {}, 0
    for name, entries, _ in table:
        out[f"{prefix}{name.upper()}"] = k
        k += entries
    out[count] = k
    return out


PARAMETER_INDEX = {**_indices(REAL_PARAMETERS, "P_", "N_PARAMS"), **_indices(INT_PARAMETERS, "I_", "N_IPARAMS")}

# ---- reduction slots: (name, entries, merge). Sums first, then maxima, then minima (combine relies on it).
SUM, MAX, MIN = "sum", "max", "min"
REDUCED = (
    ("e_kin", 1, SUM), ("e_int", 1, SUM), ("e_pot", 1, SUM), ("p", 3, SUM), ("mass", 1, SUM), ("grid_too_small", 1, SUM),
    ("not_converged", 1, SUM), ("h_loops", 1, SUM), ("bad_pressure", 1, SUM), ("on_floor", 1, SUM),
    ("h_max", 1, MAX), ("level_reach", 1, MAX), ("x_max", 3, MAX), ("bin_max", 1, MAX), ("dt_max", 1, MAX),
    ("speed_max", 1, MAX),
    ("dt_min", 1, MIN), ("x_min", 3, MIN), ("dt_thermal_min", 1, MIN), ("tick_gap", 1, MIN), ("h_min", 1, MIN),
)
FAR = 1.0e30  # neutral element of a minimum


REDUCED_INDEX = {**_indices(REDUCED, "R_", "N_REDUCED"),
                 "N_SUMMED": sum(e for _, e, op in REDUCED if op == SUM),
                 "N_MAXED": sum(e for _, e, op in REDUCED if op == MAX)}


def neutral_row() -> list[float]:
    """The reduction row that changes no merge: zeros, -FAR for maxima, +FAR for minima."""
    neutral = {SUM: 0.0, MAX: -FAR, MIN: FAR}
    return [neutral[op] for _, entries, op in REDUCED for _ in range(entries)]


# ---- the status of a particle's h iteration: state + STATUS_ITERATION * (neighbour loops it took) ----
STATUS = {
    "STATUS_OK": 0,
    "STATUS_GRID_TOO_SMALL": 1,  # the constraint needs h beyond half the periodic box
    "STATUS_NOT_CONVERGED": 2,
    "STATUS_BAD_PRESSURE": 3,  # P < 0 or not a number: the thermal variable went negative
    "STATUS_ITERATION": 4,
}

# ---- individual time steps: the clock of one synchronisation interval Delta has 2^TICK_BITS ticks; a step of
# bin b lasts 2^(TICK_BITS - b) ticks. 30 bits keep every tick an int32.
TICK_BITS = 30
ACTIVE_BLOCK = 128  # particles per block of the active list's compaction, and blocks per group
COLUMN_ENTRIES = 1025  # the column kernel's table: F at R / h = k / (COLUMN_ENTRIES - 1)

# the names shared source reads from here
CONSTANTS = {**PARAMETER_INDEX, **REDUCED_INDEX, **STATUS, "FAR": FAR, "TICK_BITS": TICK_BITS, "MAX_LEVELS": MAX_LEVELS,
             "ACTIVE_BLOCK": ACTIVE_BLOCK, "COLUMN_ENTRIES": COLUMN_ENTRIES}
