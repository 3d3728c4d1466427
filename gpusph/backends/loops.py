"""Per-particle (and per-cell) loop bodies of a step, written once as shared source.

Each ``*_item(i, ...)`` function is the body of a parallel loop over particles (or cells, or reduction
blocks); ``gpusph.backends.warp_backend`` and ``gpusph.backends.taichi_backend`` wrap them into kernels from
the :data:`KERNELS` specs. The physics lives in ``gpusph.physics``: these bodies only walk the hash grid and
call the pair formulas.

The density and force passes are gathers: particle i visits its neighbours and writes only its own outputs,
so there are no atomics in them and every run is deterministic (SWIFT's "nonsym" interactions). Atomics are
used only to count particles per cell; the order inside a cell is then made canonical by sorting each
cell's particles by their previous index, so the particle order, and hence every sum, is reproducible.

Run-time scalars travel in two small arrays, ``params`` (reals) and ``iparams`` (ints), indexed by the
constants below; compile-time switches (``DIM``, ``PERIODIC_X``, ``USE_VISCOSITY``, ``USE_BALSARA``) are
bound by the compiler for each configuration so that a disabled term is not in the generated code.
"""

from .codegen import INT_ARRAY, REAL_ARRAY, VEC_ARRAY, KernelSpec, shared

# ---- indices into params (reals) ----
P_GAMMA = 0
P_ALPHA = 1
P_M_SPH = 2  # M_sph = N_ngb * mean mass, the seed's constraint
P_H_TOLERANCE = 3  # relative tolerance on the constraint
P_COURANT = 4
P_DT = 5
P_HALF_DT = 6
P_H_REACH = 7  # the largest h the current grid can serve
P_LO_X = 8  # grid origin (x, y, z)
P_INV_CELL_X = 11  # inverse cell edge (x, y, z)
P_BOX_X = 14  # periodic length (x, y, z)
N_PARAMS = 17

# ---- indices into iparams (ints) ----
I_N = 0  # number of particles
I_NCELL_X = 1  # cells per axis (x, y, z)
I_STENCIL_LO_X = 4  # lowest cell offset visited per axis (x, y, z)
I_STENCIL_HI_X = 7  # highest cell offset visited per axis (x, y, z)
I_NCELLS = 10  # cells in all
I_MAX_H_ITERATIONS = 11
I_REDUCE_BLOCK = 12  # particles per reduction block
I_NSCAN_BLOCKS = 13
N_IPARAMS = 14

SCAN_BLOCK = 1024  # cells per block of the exclusive scan

# ---- status of a particle's h iteration ----
STATUS_OK = 0
STATUS_GRID_TOO_SMALL = 1  # the constraint needs h beyond the grid's reach: rebuild with larger cells
STATUS_NOT_CONVERGED = 2

# ---- slots of a reduction block's partial results ----
R_E_KIN = 0
R_E_INT = 1
R_PX = 2
R_PY = 3
R_PZ = 4
R_MASS = 5
R_H_MAX = 6
R_DT_MIN = 7
R_GRID_TOO_SMALL = 8
R_NOT_CONVERGED = 9
R_X_MIN = 10  # x, y, z minima, then maxima at R_X_MAX
R_X_MAX = 13
N_REDUCED = 16


# ------------------------------------------------------------------------------------------------ geometry
@shared()
def minimum_image(d, box):
    """Nearest periodic image of a coordinate difference, for |d| < box (positions are wrapped)."""
    result = d
    if d > real(0.5) * box:
        result = d - box
    elif d < real(-0.5) * box:
        result = d + box
    return result


@shared("params")
def separation(x_i, x_j, params):
    """r_ij = x_i - x_j, with the nearest image on periodic axes. Exactly antisymmetric in i, j."""
    dx = x_i[0] - x_j[0]
    dy = x_i[1] - x_j[1]
    dz = x_i[2] - x_j[2]
    if static(PERIODIC_X):
        dx = minimum_image(dx, params[P_BOX_X])
    if static(PERIODIC_Y):
        dy = minimum_image(dy, params[P_BOX_X + 1])
    if static(PERIODIC_Z):
        dz = minimum_image(dz, params[P_BOX_X + 2])
    return vec3(dx, dy, dz)


@shared()
def wrap_coordinate(x, lo, box):
    return x - box * floor((x - lo) / box)


@shared("params")
def wrap_position(x, params):
    """Map a position into the periodic box [lo, lo + L) on periodic axes."""
    px = x[0]
    py = x[1]
    pz = x[2]
    if static(PERIODIC_X):
        px = wrap_coordinate(px, params[P_LO_X], params[P_BOX_X])
    if static(PERIODIC_Y):
        py = wrap_coordinate(py, params[P_LO_X + 1], params[P_BOX_X + 1])
    if static(PERIODIC_Z):
        pz = wrap_coordinate(pz, params[P_LO_X + 2], params[P_BOX_X + 2])
    return vec3(px, py, pz)


# ------------------------------------------------------------------------------------------------ hash grid
@shared("params", "iparams")
def cell_coordinate(x, axis, params, iparams):
    """Cell index of coordinate x on one axis, clamped into the grid."""
    c = to_int(floor((x - params[P_LO_X + axis]) * params[P_INV_CELL_X + axis]))
    n = iparams[I_NCELL_X + axis]
    if c < 0:
        c = 0
    if c > n - 1:
        c = n - 1
    return c


@shared("params", "iparams")
def cell_of_position(x, params, iparams):
    cx = cell_coordinate(x[0], 0, params, iparams)
    cy = cell_coordinate(x[1], 1, params, iparams)
    cz = cell_coordinate(x[2], 2, params, iparams)
    return (cz * iparams[I_NCELL_X + 1] + cy) * iparams[I_NCELL_X] + cx


@shared("iparams")
def stencil_size(iparams):
    """Number of cells visited around a particle's cell: 3^d, fewer on short periodic axes."""
    wx = iparams[I_STENCIL_HI_X] - iparams[I_STENCIL_LO_X] + 1
    wy = iparams[I_STENCIL_HI_X + 1] - iparams[I_STENCIL_LO_X + 1] + 1
    wz = iparams[I_STENCIL_HI_X + 2] - iparams[I_STENCIL_LO_X + 2] + 1
    return wx * wy * wz


@shared("iparams")
def shifted_cell(c, offset, axis, periodic, iparams):
    """Cell index c + offset on one axis, wrapped on a periodic axis, -1 outside an open one."""
    n = iparams[I_NCELL_X + axis]
    shifted = c + offset
    if periodic == 1:
        shifted = (shifted + n) % n
    elif shifted < 0 or shifted >= n:
        shifted = -1
    return shifted


@shared("params", "iparams")
def stencil_cell(x_i, s, params, iparams):
    """Linear index of the s-th cell of the stencil around position x_i, or -1 beyond an open boundary."""
    wx = iparams[I_STENCIL_HI_X] - iparams[I_STENCIL_LO_X] + 1
    wy = iparams[I_STENCIL_HI_X + 1] - iparams[I_STENCIL_LO_X + 1] + 1
    cx = shifted_cell(cell_coordinate(x_i[0], 0, params, iparams), iparams[I_STENCIL_LO_X] + s % wx, 0,
                      PERIODIC_X, iparams)
    cy = shifted_cell(cell_coordinate(x_i[1], 1, params, iparams), iparams[I_STENCIL_LO_X + 1] + (s // wx) % wy,
                      1, PERIODIC_Y, iparams)
    cz = shifted_cell(cell_coordinate(x_i[2], 2, params, iparams), iparams[I_STENCIL_LO_X + 2] + s // (wx * wy),
                      2, PERIODIC_Z, iparams)
    cell = int(-1)
    if cx >= 0 and cy >= 0 and cz >= 0:
        cell = (cz * iparams[I_NCELL_X + 1] + cy) * iparams[I_NCELL_X] + cx
    return cell


@shared("cells")
def zero_cell_item(c, cells):
    cells[c] = 0


@shared("pos", "cell_of", "cell_count", "params", "iparams")
def cell_index_item(i, pos, cell_of, cell_count, params, iparams):
    """Counting sort, step 1: each particle's cell and the number of particles per cell."""
    c = cell_of_position(pos[i], params, iparams)
    cell_of[i] = c
    atomic_inc(cell_count, c)


@shared("cell_count", "cell_start", "block_sum", "iparams")
def scan_block_item(b, cell_count, cell_start, block_sum, iparams):
    """Counting sort, step 2a: exclusive scan of the counts inside one block of SCAN_BLOCK cells."""
    start = b * SCAN_BLOCK
    end = start + SCAN_BLOCK
    if end > iparams[I_NCELLS]:
        end = iparams[I_NCELLS]
    running = int(0)
    for c in range(start, end):
        cell_start[c] = running
        running += cell_count[c]
    block_sum[b] = running


@shared("block_sum", "iparams")
def scan_block_sums_item(k, block_sum, iparams):
    """Counting sort, step 2b (one thread): exclusive scan of the block totals."""
    running = int(0)
    for b in range(iparams[I_NSCAN_BLOCKS]):
        total = block_sum[b]
        block_sum[b] = running
        running += total


@shared("cell_count", "cell_start", "cell_end", "cell_fill", "block_sum")
def scan_finish_item(c, cell_count, cell_start, cell_end, cell_fill, block_sum):
    """Counting sort, step 2c: add the block offsets; [cell_start, cell_end) are a cell's particles."""
    start = cell_start[c] + block_sum[c // SCAN_BLOCK]
    cell_start[c] = start
    cell_end[c] = start + cell_count[c]
    cell_fill[c] = 0


@shared("cell_of", "cell_start", "cell_fill", "order")
def scatter_item(i, cell_of, cell_start, cell_fill, order):
    """Counting sort, step 3: place each particle's index in its cell's range (order inside: arbitrary)."""
    c = cell_of[i]
    slot = atomic_inc(cell_fill, c)
    order[cell_start[c] + slot] = i


@shared("cell_start", "cell_end", "order")
def sort_cell_item(c, cell_start, cell_end, order):
    """Counting sort, step 4: insertion-sort a cell's indices, so the new order is stable and reproducible."""
    start = cell_start[c]
    for k in range(start + 1, cell_end[c]):
        key = order[k]
        m = k - 1
        moving = int(1)
        while moving == 1:
            if m < start:
                moving = 0
            elif order[m] > key:
                order[m + 1] = order[m]
                m -= 1
            else:
                moving = 0
        order[m + 1] = key


@shared("order", "source", "target")
def gather_item(k, order, source, target):
    """Physical reordering by cell: the k-th particle of the new order is the order[k]-th of the old."""
    target[k] = source[order[k]]


# ------------------------------------------------------------------------------------------------ density
@shared("pos", "mass", "cell_start", "cell_end", "params", "iparams")
def density_sums(i, h_i, pos, mass, cell_start, cell_end, params, iparams):
    """rho_i(h_i) = sum_j m_j W(r_ij, h_i) (seed) and d rho_i / d h_i, gathered over the grid."""
    rho = real(0.0)
    drho_dh = real(0.0)
    x_i = pos[i]
    h2 = h_i * h_i
    for s in range(stencil_size(iparams)):
        cell = stencil_cell(x_i, s, params, iparams)
        if cell >= 0:
            for j in range(cell_start[cell], cell_end[cell]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                if r2 < h2:
                    r = sqrt(r2)
                    m_j = mass[j]
                    rho += m_j * kernel_value(r, h_i)
                    drho_dh += m_j * kernel_h_derivative(r, h_i)
    return vec3(rho, drho_dh, real(0.0))


@shared("pos", "vel_pred", "mass", "cell_start", "cell_end", "params", "iparams")
def velocity_gradient_sums(i, h_i, pos, vel_pred, mass, cell_start, cell_end, params, iparams):
    """rho_i div v_i = sum_j m_j (v_j - v_i) . grad_i W_ij (seed's pairwise form) and |rho_i curl v_i|."""
    div = real(0.0)
    curl = vec3(real(0.0), real(0.0), real(0.0))
    x_i = pos[i]
    v_i = vel_pred[i]
    h2 = h_i * h_i
    for s in range(stencil_size(iparams)):
        cell = stencil_cell(x_i, s, params, iparams)
        if cell >= 0:
            for j in range(cell_start[cell], cell_end[cell]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                if r2 < h2 and r2 > real(0.0):
                    r = sqrt(r2)
                    grad_w = d * (kernel_gradient_magnitude(r, h_i) / r)
                    dv = (vel_pred[j] - v_i) * mass[j]
                    div += dot(dv, grad_w)
                    curl = curl + cross(grad_w, dv)
    return vec3(div, sqrt(dot(curl, curl)), real(0.0))


@shared("pos", "vel_pred", "mass", "entropy_pred", "h", "rho", "grad_h", "pressure", "c_sound", "force_factor",
        "balsara", "status", "cell_start", "cell_end", "params", "iparams")
def density_pass_item(i, pos, vel_pred, mass, entropy_pred, h, rho, grad_h, pressure, c_sound, force_factor,
                      balsara, status, cell_start, cell_end, params, iparams):
    """Pass 1: solve the seed's constraint V_d h^d rho = M_sph for h_i (Newton-Raphson kept inside a
    bisection bracket), then rho_i, f_i, P_i, c_i and (if on) the Balsara factor. Writes only particle i."""
    m_sph = params[P_M_SPH]
    tolerance = params[P_H_TOLERANCE] * m_sph
    h_reach = params[P_H_REACH]
    h_i = fmin(h[i], h_reach)
    h_lo = real(0.0)
    h_hi = h_reach
    have_upper = int(0)
    rho_i = real(0.0)
    drho_dh = real(0.0)
    state = int(STATUS_NOT_CONVERGED)
    for iteration in range(iparams[I_MAX_H_ITERATIONS]):
        sums = density_sums(i, h_i, pos, mass, cell_start, cell_end, params, iparams)
        rho_i = sums[0]
        drho_dh = sums[1]
        phi = smoothing_constraint(h_i, rho_i, m_sph)
        if fabs(phi) <= tolerance:
            state = STATUS_OK
            break
        if phi < real(0.0):
            h_lo = h_i
            if h_i >= h_reach:
                state = STATUS_GRID_TOO_SMALL
                break
        else:
            h_hi = h_i
            have_upper = 1
        slope = smoothing_constraint_derivative(h_i, rho_i, drho_dh)
        h_new = real(-1.0)
        if slope > real(0.0):
            h_new = h_i - phi / slope
        if h_new <= h_lo or h_new >= h_hi:
            if have_upper == 1:
                h_new = real(0.5) * (h_lo + h_hi)
            else:
                h_new = fmin(real(1.26) * h_i, h_reach)
        h_i = h_new
    gamma = params[P_GAMMA]
    f_i = grad_h_factor(h_i, rho_i, drho_dh)
    p_i = pressure_from_entropy(entropy_pred[i], rho_i, gamma)
    c_i = sound_speed(p_i, rho_i, gamma)
    h[i] = h_i
    rho[i] = rho_i
    grad_h[i] = f_i
    pressure[i] = p_i
    c_sound[i] = c_i
    force_factor[i] = pressure_force_factor(f_i, p_i, rho_i)
    status[i] = state
    if static(USE_BALSARA):
        gradients = velocity_gradient_sums(i, h_i, pos, vel_pred, mass, cell_start, cell_end, params, iparams)
        balsara[i] = balsara_switch(gradients[0] / rho_i, gradients[1] / rho_i, c_i, h_i)


# ------------------------------------------------------------------------------------------------ force
@shared("pos", "vel_pred", "mass", "h", "rho", "c_sound", "force_factor", "balsara", "accel", "dentropy_dt",
        "dt_local", "cell_start", "cell_end", "params", "iparams")
def force_pass_item(i, pos, vel_pred, mass, h, rho, c_sound, force_factor, balsara, accel, dentropy_dt, dt_local,
                    cell_start, cell_end, params, iparams):
    """Pass 2: Springel & Hernquist (2002) accelerations with the seed's viscosity, dA_i/dt and the Courant
    time step, over all j with r_ij < max(h_i, h_j). Every pair term is the same floating-point expression
    seen from i and from j, so the sum of m_i a_i vanishes to round-off."""
    x_i = pos[i]
    v_i = vel_pred[i]
    h_i = h[i]
    rho_i = rho[i]
    c_i = c_sound[i]
    factor_i = force_factor[i]
    balsara_i = balsara[i]
    alpha = params[P_ALPHA]
    acc = vec3(real(0.0), real(0.0), real(0.0))
    heating = real(0.0)
    v_signal_max = c_i + c_i
    for s in range(stencil_size(iparams)):
        cell = stencil_cell(x_i, s, params, iparams)
        if cell >= 0:
            for j in range(cell_start[cell], cell_end[cell]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                h_j = h[j]
                h_max = fmax(h_i, h_j)
                if r2 < h_max * h_max and r2 > real(0.0):
                    r = sqrt(r2)
                    dw_i = kernel_gradient_magnitude(r, h_i)
                    dw_j = kernel_gradient_magnitude(r, h_j)
                    pair = factor_i * dw_i + force_factor[j] * dw_j
                    c_j = c_sound[j]
                    w_ij = dot(v_i - vel_pred[j], d) / r
                    v_signal_max = fmax(v_signal_max, signal_velocity(c_i, c_j, w_ij))
                    if static(USE_VISCOSITY):
                        alpha_ij = alpha
                        if static(USE_BALSARA):
                            alpha_ij = alpha * real(0.5) * (balsara_i + balsara[j])
                        pi_ij = viscous_pi(alpha_ij, c_i, c_j, w_ij, real(0.5) * (rho_i + rho[j]))
                        dw_mean = real(0.5) * (dw_i + dw_j)
                        pair = pair + pi_ij * dw_mean
                        heating += mass[j] * pi_ij * w_ij * dw_mean
                    acc = acc - d * (mass[j] * pair / r)
    accel[i] = acc
    dentropy_dt[i] = entropy_rate_prefactor(rho_i, params[P_GAMMA]) * heating
    dt_local[i] = real(2.0) * params[P_COURANT] * h_i / v_signal_max


@shared("pos", "h", "counts", "cell_start", "cell_end", "params", "iparams")
def neighbour_count_item(i, pos, h, counts, cell_start, cell_end, params, iparams):
    """Diagnostics of the neighbour search at the current h: neighbours within h_i (density pass), within
    max(h_i, h_j) (force pass), and candidates visited; i itself counts in the first only."""
    x_i = pos[i]
    h_i = h[i]
    n_density = int(0)
    n_force = int(0)
    n_candidates = int(0)
    for s in range(stencil_size(iparams)):
        cell = stencil_cell(x_i, s, params, iparams)
        if cell >= 0:
            for j in range(cell_start[cell], cell_end[cell]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                n_candidates += 1
                if r2 < h_i * h_i:
                    n_density += 1
                h_max = fmax(h_i, h[j])
                if j != i and r2 < h_max * h_max:
                    n_force += 1
    counts[3 * i] = n_density
    counts[3 * i + 1] = n_force
    counts[3 * i + 2] = n_candidates


# ------------------------------------------------------------------------------------------------ integrator
@shared("pos", "vel", "vel_pred", "accel", "entropy", "entropy_pred", "dentropy_dt", "params")
def kick_drift_item(i, pos, vel, vel_pred, accel, entropy, entropy_pred, dentropy_dt, params):
    """Leapfrog (KDK): half kick, full drift, and the predicted v, A at the end of the step that the passes
    use (as GADGET-2 predicts them with the old accelerations)."""
    half = params[P_HALF_DT]
    a_i = accel[i]
    v_half = vel[i] + a_i * half
    vel[i] = v_half
    entropy_half = entropy[i] + dentropy_dt[i] * half
    entropy[i] = entropy_half
    pos[i] = wrap_position(pos[i] + v_half * params[P_DT], params)
    vel_pred[i] = v_half + a_i * half
    entropy_pred[i] = entropy_half + dentropy_dt[i] * half


@shared("vel", "vel_pred", "accel", "entropy", "entropy_pred", "dentropy_dt", "params")
def kick_item(i, vel, vel_pred, accel, entropy, entropy_pred, dentropy_dt, params):
    """Leapfrog (KDK): closing half kick with the new forces; the state is synchronised afterwards."""
    half = params[P_HALF_DT]
    v_new = vel[i] + accel[i] * half
    vel[i] = v_new
    vel_pred[i] = v_new
    entropy_new = entropy[i] + dentropy_dt[i] * half
    entropy[i] = entropy_new
    entropy_pred[i] = entropy_new


# ------------------------------------------------------------------------------------------------ reductions
@shared("pos", "vel", "mass", "entropy", "rho", "h", "dt_local", "status", "partials", "params", "iparams")
def reduce_item(b, pos, vel, mass, entropy, rho, h, dt_local, status, partials, params, iparams):
    """Partial sums/extrema of one block of particles, in a fixed order (deterministic reductions); the host
    combines the few block results. Every global reduction of a step goes through here."""
    block = iparams[I_REDUCE_BLOCK]
    start = b * block
    end = start + block
    if end > iparams[I_N]:
        end = iparams[I_N]
    gamma = params[P_GAMMA]
    e_kin = real(0.0)
    e_int = real(0.0)
    momentum = vec3(real(0.0), real(0.0), real(0.0))
    mass_sum = real(0.0)
    h_max = real(0.0)
    dt_min = real(1.0e30)
    too_small = real(0.0)
    not_converged = real(0.0)
    lower = pos[start]
    upper = pos[start]
    for k in range(start, end):
        m_k = mass[k]
        v_k = vel[k]
        e_kin += real(0.5) * m_k * dot(v_k, v_k)
        e_int += m_k * internal_energy_from_entropy(entropy[k], rho[k], gamma)
        momentum = momentum + v_k * m_k
        mass_sum += m_k
        h_max = fmax(h_max, h[k])
        dt_min = fmin(dt_min, dt_local[k])
        if status[k] == STATUS_GRID_TOO_SMALL:
            too_small += real(1.0)
        if status[k] == STATUS_NOT_CONVERGED:
            not_converged += real(1.0)
        x_k = pos[k]
        lower = vec3(fmin(lower[0], x_k[0]), fmin(lower[1], x_k[1]), fmin(lower[2], x_k[2]))
        upper = vec3(fmax(upper[0], x_k[0]), fmax(upper[1], x_k[1]), fmax(upper[2], x_k[2]))
    base = b * N_REDUCED
    partials[base + R_E_KIN] = e_kin
    partials[base + R_E_INT] = e_int
    partials[base + R_PX] = momentum[0]
    partials[base + R_PY] = momentum[1]
    partials[base + R_PZ] = momentum[2]
    partials[base + R_MASS] = mass_sum
    partials[base + R_H_MAX] = h_max
    partials[base + R_DT_MIN] = dt_min
    partials[base + R_GRID_TOO_SMALL] = too_small
    partials[base + R_NOT_CONVERGED] = not_converged
    partials[base + R_X_MIN] = lower[0]
    partials[base + R_X_MIN + 1] = lower[1]
    partials[base + R_X_MIN + 2] = lower[2]
    partials[base + R_X_MAX] = upper[0]
    partials[base + R_X_MAX + 1] = upper[1]
    partials[base + R_X_MAX + 2] = upper[2]


# ------------------------------------------------------------------------------------------------ kernels
_PARTICLE_STATE = [("pos", VEC_ARRAY), ("vel", VEC_ARRAY), ("vel_pred", VEC_ARRAY), ("accel", VEC_ARRAY),
                   ("entropy", REAL_ARRAY), ("entropy_pred", REAL_ARRAY), ("dentropy_dt", REAL_ARRAY)]
_GRID = [("cell_start", INT_ARRAY), ("cell_end", INT_ARRAY), ("params", REAL_ARRAY), ("iparams", INT_ARRAY)]

KERNELS = [
    KernelSpec("zero_cells", "zero_cell_item", [("cells", INT_ARRAY)]),
    KernelSpec("cell_index", "cell_index_item", [("pos", VEC_ARRAY), ("cell_of", INT_ARRAY),
                                                 ("cell_count", INT_ARRAY), ("params", REAL_ARRAY),
                                                 ("iparams", INT_ARRAY)]),
    KernelSpec("scan_blocks", "scan_block_item", [("cell_count", INT_ARRAY), ("cell_start", INT_ARRAY),
                                                  ("block_sum", INT_ARRAY), ("iparams", INT_ARRAY)]),
    KernelSpec("scan_block_sums", "scan_block_sums_item", [("block_sum", INT_ARRAY), ("iparams", INT_ARRAY)]),
    KernelSpec("scan_finish", "scan_finish_item", [("cell_count", INT_ARRAY), ("cell_start", INT_ARRAY),
                                                   ("cell_end", INT_ARRAY), ("cell_fill", INT_ARRAY),
                                                   ("block_sum", INT_ARRAY)]),
    KernelSpec("scatter", "scatter_item", [("cell_of", INT_ARRAY), ("cell_start", INT_ARRAY),
                                           ("cell_fill", INT_ARRAY), ("order", INT_ARRAY)]),
    KernelSpec("sort_cells", "sort_cell_item", [("cell_start", INT_ARRAY), ("cell_end", INT_ARRAY),
                                                ("order", INT_ARRAY)]),
    KernelSpec("gather_vec", "gather_item", [("order", INT_ARRAY), ("source", VEC_ARRAY), ("target", VEC_ARRAY)]),
    KernelSpec("gather_real", "gather_item", [("order", INT_ARRAY), ("source", REAL_ARRAY),
                                              ("target", REAL_ARRAY)]),
    KernelSpec("gather_int", "gather_item", [("order", INT_ARRAY), ("source", INT_ARRAY), ("target", INT_ARRAY)]),
    KernelSpec("density_pass", "density_pass_item",
               [("pos", VEC_ARRAY), ("vel_pred", VEC_ARRAY), ("mass", REAL_ARRAY), ("entropy_pred", REAL_ARRAY),
                ("h", REAL_ARRAY), ("rho", REAL_ARRAY), ("grad_h", REAL_ARRAY), ("pressure", REAL_ARRAY),
                ("c_sound", REAL_ARRAY), ("force_factor", REAL_ARRAY), ("balsara", REAL_ARRAY),
                ("status", INT_ARRAY)] + _GRID),
    KernelSpec("force_pass", "force_pass_item",
               [("pos", VEC_ARRAY), ("vel_pred", VEC_ARRAY), ("mass", REAL_ARRAY), ("h", REAL_ARRAY),
                ("rho", REAL_ARRAY), ("c_sound", REAL_ARRAY), ("force_factor", REAL_ARRAY),
                ("balsara", REAL_ARRAY), ("accel", VEC_ARRAY), ("dentropy_dt", REAL_ARRAY),
                ("dt_local", REAL_ARRAY)] + _GRID),
    KernelSpec("neighbour_count", "neighbour_count_item",
               [("pos", VEC_ARRAY), ("h", REAL_ARRAY), ("counts", INT_ARRAY)] + _GRID),
    KernelSpec("kick_drift", "kick_drift_item", _PARTICLE_STATE[:1] + _PARTICLE_STATE[1:] + [("params", REAL_ARRAY)]),
    KernelSpec("kick", "kick_item", _PARTICLE_STATE[1:] + [("params", REAL_ARRAY)]),
    KernelSpec("reduce", "reduce_item",
               [("pos", VEC_ARRAY), ("vel", VEC_ARRAY), ("mass", REAL_ARRAY), ("entropy", REAL_ARRAY),
                ("rho", REAL_ARRAY), ("h", REAL_ARRAY), ("dt_local", REAL_ARRAY), ("status", INT_ARRAY),
                ("partials", REAL_ARRAY), ("params", REAL_ARRAY), ("iparams", INT_ARRAY)]),
]
