"""Per-particle (and per-cell) loop bodies of a step, written once as shared source.

Each ``*_item(i, ...)`` function is the body of a parallel loop over particles (or cells, or reduction
blocks); ``gpusph.backends.warp_backend`` and ``gpusph.backends.taichi_backend`` wrap them into kernels from
the :data:`KERNELS` specs. The physics lives in ``gpusph.physics``: these bodies only walk the hash grid and
call the pair formulas.

The density and force passes are gathers: particle i visits its neighbours and writes only its own outputs,
so there are no atomics in them and every run is deterministic (SWIFT's "nonsym" interactions). Atomics are
used only to count particles per cell; the order inside a cell is then made canonical by sorting each
cell's particles by their previous index, so the particle order, and hence every sum, is reproducible.

Each pass writes out the same three-line walk over the hash grid (rows of cells, the two pieces of a row that
wraps, the particles of a piece) around its own pair terms: neither compiler passes functions as arguments,
so the walk cannot be a higher-order function; ``row_count`` and ``row_span`` hold all of its logic.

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
P_H_REACH = 7  # the largest h the box allows (half the shortest periodic length)
P_LO_X = 8  # grid origin (x, y, z)
P_INV_CELL_X = 11  # inverse cell edge (x, y, z)
P_BOX_X = 14  # periodic length (x, y, z)
P_H_MAX = 17  # the largest h after the density pass: the force pass searches max(h_i, P_H_MAX)
P_H_ACCEPT = 18  # relative Newton step below which the h iteration stops without a verification loop
P_ALPHA_U = 19  # artificial conduction (Price 2008)
P_COOLING_U_FLOOR = 20  # cooling: the internal energy floor and the cooling time (``cool_to_floor``)
P_COOLING_TIME = 21
P_ALPHA_MIN = 22  # time-dependent viscosity (Morris & Monaghan 1997)
P_ALPHA_MAX = 23
P_ALPHA_DECAY = 24
P_ETA_CRIT = 25  # viscosity reconstruction: the mean particle spacing over the support radius
P_RECONSTRUCTION_RESIDUAL = 26  # the fraction of the velocity jump the reconstruction always leaves
N_PARAMS = 27

# ---- indices into iparams (ints) ----
I_N = 0  # number of particles
I_NCELL_X = 1  # cells per axis (x, y, z)
I_NCELLS = 4  # cells in all
I_MAX_H_ITERATIONS = 5
I_REDUCE_ROWS = 6  # rows of the first reduction level (each sums every I_REDUCE_ROWS-th particle)
I_NSCAN_BLOCKS = 7
N_IPARAMS = 8

SCAN_BLOCK = 1024  # cells per block of the exclusive scan

# Non-dyadic float constants are named: the compilers bind module floats at float64 (a Warp literal is float32).
H_EXPANSION = 1.26  # the h iteration's step up (2^(1/3)) while no upper bracket is known
H_GROWTH_LIMIT = 0.3  # the largest relative change of the predicted h in one step
FAR = 1.0e30  # neutral element of a minimum

# ---- status of a particle's h iteration: state + STATUS_ITERATION * (neighbour loops it took) ----
STATUS_OK = 0
STATUS_GRID_TOO_SMALL = 1  # the constraint needs h beyond the grid's reach: rebuild with larger cells
STATUS_NOT_CONVERGED = 2
STATUS_BAD_PRESSURE = 3  # P < 0 or not a number: the thermal variable went negative
STATUS_ITERATION = 4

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
R_H_LOOPS = 16  # neighbour loops of the h iteration, summed
R_BAD_PRESSURE = 17  # particles whose pressure is negative or not a number
N_REDUCED = 18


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


@shared("params", "iparams")
def cell_span(x, radius, axis, params, iparams):
    """Cells of one axis that overlap [x - radius, x + radius], as (first, last) unwrapped indices.

    Open axes and axes beyond DIM clamp into the grid. On a periodic axis the indices may run below 0 or past
    n - 1 (wrapped later); if the interval covers the whole period, the whole axis [0, n - 1] is returned once,
    so that no cell is visited twice (the nearest image then picks the right distance)."""
    n = iparams[I_NCELL_X + axis]
    first = int(0)
    last = int(0)
    if axis < DIM:
        inv_cell = params[P_INV_CELL_X + axis]
        top = real(2 * n + 2)  # a periodic span reaches at most 1.5 n (radius <= L / 2)
        below = fmin(fmax((x - radius - params[P_LO_X + axis]) * inv_cell, -top), top)
        above = fmin(fmax((x + radius - params[P_LO_X + axis]) * inv_cell, -top), top)
        first = to_int(floor(below))
        last = to_int(floor(above))
        periodic = int(PERIODIC_X)
        if axis == 1:
            periodic = PERIODIC_Y
        if axis == 2:
            periodic = PERIODIC_Z
        if periodic == 1:
            if last - first + 1 >= n:
                first = 0
                last = n - 1
        else:
            if first < 0:
                first = 0
            if last > n - 1:
                last = n - 1
    return vec2i(first, last)


@shared("params")
def slab_distance(x, cell, axis, full, params):
    """Distance from coordinate x to the slab of (unwrapped) cell ``cell`` on an axis; 0 if inside or if the
    axis is visited whole (``full``)."""
    distance = real(0.0)
    if full == 0:
        edge = real(1.0) / params[P_INV_CELL_X + axis]
        lower = params[P_LO_X + axis] + real(cell) * edge
        if x < lower:
            distance = lower - x
        elif x > lower + edge:
            distance = x - lower - edge
    return distance


@shared("params", "iparams")
def row_count(x_i, radius, params, iparams):
    """Number of x-rows of cells (fixed y, z) within ``radius`` of x_i: the outer loop of every pass."""
    span_y = cell_span(x_i[1], radius, 1, params, iparams)
    span_z = cell_span(x_i[2], radius, 2, params, iparams)
    return (span_y[1] - span_y[0] + 1) * (span_z[1] - span_z[0] + 1)


@shared("cell_start", "cell_end", "params", "iparams")
def row_span(x_i, radius, row, part, cell_start, cell_end, params, iparams):
    """Particles [begin, end) of one piece of x-row ``row`` that may lie within ``radius`` of x_i.

    Particles are sorted by cell, cells by (z, y, x), so the cells of an x-row that overlap the sphere are one
    contiguous range of particles: a pass reads a few long runs instead of 3^d short ones. A row whose (y, z)
    slab is farther than ``radius`` is skipped; the x-extent shrinks to the sphere's chord in that row. On a
    periodic x axis a row wrapping around the box comes in two pieces (``part`` 0 and 1)."""
    begin = int(0)
    end = int(0)
    span_y = cell_span(x_i[1], radius, 1, params, iparams)
    span_z = cell_span(x_i[2], radius, 2, params, iparams)
    width_y = span_y[1] - span_y[0] + 1
    cell_y = span_y[0] + row % width_y
    cell_z = span_z[0] + row // width_y
    ny = iparams[I_NCELL_X + 1]
    nz = iparams[I_NCELL_X + 2]
    full_y = int(0)
    if width_y >= ny:
        full_y = 1
    full_z = int(0)
    if span_z[1] - span_z[0] + 1 >= nz:
        full_z = 1
    dy = slab_distance(x_i[1], cell_y, 1, full_y, params)
    dz = slab_distance(x_i[2], cell_z, 2, full_z, params)
    chord2 = radius * radius - dy * dy - dz * dz
    if chord2 >= real(0.0):
        span_x = cell_span(x_i[0], sqrt(chord2), 0, params, iparams)
        nx = iparams[I_NCELL_X]
        first = span_x[0]
        last = span_x[1]
        if part == 0:
            if first < 0:
                first = first + nx
                last = nx - 1
            elif last > nx - 1:
                last = nx - 1
        else:
            if first < 0:
                first = 0
            elif last > nx - 1:
                first = 0
                last = last - nx
            else:
                last = -1  # no second piece
        if last >= first:
            wrapped_y = (cell_y + ny) % ny
            wrapped_z = (cell_z + nz) % nz
            row_base = (wrapped_z * ny + wrapped_y) * nx
            begin = cell_start[row_base + first]
            end = cell_end[row_base + last]
    return vec2i(begin, end)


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


@shared("order", "pos", "vel", "vel_pred", "mass", "entropy", "entropy_pred", "h", "ids", "alpha_visc", "pos_out",
        "vel_out", "vel_pred_out", "mass_out", "entropy_out", "entropy_pred_out", "h_out", "ids_out",
        "alpha_visc_out")
def reorder_item(k, order, pos, vel, vel_pred, mass, entropy, entropy_pred, h, ids, alpha_visc, pos_out, vel_out,
                 vel_pred_out, mass_out, entropy_out, entropy_pred_out, h_out, ids_out, alpha_visc_out):
    """Physical reordering by cell, all carried arrays in one pass: the k-th particle of the new order is the
    order[k]-th of the old (neighbours then sit next to each other in memory)."""
    old = order[k]
    pos_out[k] = pos[old]
    vel_out[k] = vel[old]
    vel_pred_out[k] = vel_pred[old]
    mass_out[k] = mass[old]
    entropy_out[k] = entropy[old]
    entropy_pred_out[k] = entropy_pred[old]
    h_out[k] = h[old]
    ids_out[k] = ids[old]
    alpha_visc_out[k] = alpha_visc[old]


# ------------------------------------------------------------------------------------------------ density
@shared("pos", "mass", "cell_start", "cell_end", "params", "iparams")
def density_sums(i, h_i, pos, mass, cell_start, cell_end, params, iparams):
    """rho_i(h_i) = sum_j m_j W(r_ij, h_i) (seed) and d rho_i / d h_i, gathered over the grid.
    The kernel's normalisation sigma_d / h_i^d is common to every term and applied once, after the sum."""
    shape_sum = real(0.0)
    h_shape_sum = real(0.0)
    x_i = pos[i]
    h2 = h_i * h_i
    h_inv = real(1.0) / h_i
    for row in range(row_count(x_i, h_i, params, iparams)):
        for part in range(2):
            span = row_span(x_i, h_i, row, part, cell_start, cell_end, params, iparams)
            for j in range(span[0], span[1]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                if r2 < h2:
                    u = sqrt(r2) * h_inv
                    m_j = mass[j]
                    shape_sum += m_j * kernel_w(u)
                    h_shape_sum += m_j * h_derivative_shape(u)
    norm = kernel_norm(h_inv)
    return vec3(norm * shape_sum, -norm * h_inv * h_shape_sum, real(0.0))


@shared("pos", "mass", "entropy_pred", "cell_start", "cell_end", "params", "iparams")
def entropy_weighted_sums(i, h_i, pos, mass, entropy_pred, cell_start, cell_end, params, iparams):
    """y_i = sum_j m_j A_j^(1/gamma) W(r_ij, h_i) and dy_i/dh_i: the pressure-entropy density (P_i = y_i^gamma)."""
    shape_sum = real(0.0)
    h_shape_sum = real(0.0)
    x_i = pos[i]
    h2 = h_i * h_i
    h_inv = real(1.0) / h_i
    inv_gamma = real(1.0) / params[P_GAMMA]
    for row in range(row_count(x_i, h_i, params, iparams)):
        for part in range(2):
            span = row_span(x_i, h_i, row, part, cell_start, cell_end, params, iparams)
            for j in range(span[0], span[1]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                if r2 < h2:
                    u = sqrt(r2) * h_inv
                    weight = mass[j] * pow(entropy_pred[j], inv_gamma)
                    shape_sum += weight * kernel_w(u)
                    h_shape_sum += weight * h_derivative_shape(u)
    norm = kernel_norm(h_inv)
    return vec3(norm * shape_sum, -norm * h_inv * h_shape_sum, real(0.0))


@shared("pos", "vel_pred", "mass", "cell_start", "cell_end", "params", "iparams")
def velocity_gradient_sums(i, h_i, pos, vel_pred, mass, cell_start, cell_end, params, iparams):
    """rho_i div v_i = sum_j m_j (v_j - v_i) . grad_i W_ij (seed's pairwise form) and |rho_i curl v_i|."""
    div = real(0.0)
    curl = vec3(real(0.0), real(0.0), real(0.0))
    x_i = pos[i]
    v_i = vel_pred[i]
    h2 = h_i * h_i
    for row in range(row_count(x_i, h_i, params, iparams)):
        for part in range(2):
            span = row_span(x_i, h_i, row, part, cell_start, cell_end, params, iparams)
            for j in range(span[0], span[1]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                if r2 < h2 and r2 > real(0.0):
                    r = sqrt(r2)
                    grad_w = d * (kernel_gradient_magnitude(r, h_i) / r)
                    dv = (vel_pred[j] - v_i) * mass[j]
                    div += dot(dv, grad_w)
                    curl = curl + cross(grad_w, dv)
    return vec3(div, sqrt(dot(curl, curl)), real(0.0))


@shared("pos", "vel_pred", "mass", "grad_vx", "grad_vy", "grad_vz", "cell_start", "cell_end", "params", "iparams")
def velocity_gradient_rows(i, h_i, rho_i, pos, vel_pred, mass, grad_vx, grad_vy, grad_vz, cell_start, cell_end,
                           params, iparams):
    """The linearly exact velocity gradient G_i = D C^-1 (``physics.reconstruction``), stored as its rows
    grad v_x, grad v_y, grad v_z; unused dimensions get C's diagonal 1, so their rows and columns are zero."""
    rows_x = vec3(real(0.0), real(0.0), real(0.0))
    rows_y = vec3(real(0.0), real(0.0), real(0.0))
    rows_z = vec3(real(0.0), real(0.0), real(0.0))
    c_x = vec3(real(0.0), real(0.0), real(0.0))
    c_y = vec3(real(0.0), real(0.0), real(0.0))
    c_z = vec3(real(0.0), real(0.0), real(0.0))
    x_i = pos[i]
    v_i = vel_pred[i]
    h2 = h_i * h_i
    for row in range(row_count(x_i, h_i, params, iparams)):
        for part in range(2):
            span = row_span(x_i, h_i, row, part, cell_start, cell_end, params, iparams)
            for j in range(span[0], span[1]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                if r2 < h2 and r2 > real(0.0):
                    r = sqrt(r2)
                    weighted_grad_w = d * (mass[j] * kernel_gradient_magnitude(r, h_i) / r)
                    dv = vel_pred[j] - v_i
                    rows_x = rows_x + weighted_grad_w * dv[0]
                    rows_y = rows_y + weighted_grad_w * dv[1]
                    rows_z = rows_z + weighted_grad_w * dv[2]
                    c_x = c_x - weighted_grad_w * d[0]  # x_j - x_i = -d
                    c_y = c_y - weighted_grad_w * d[1]
                    c_z = c_z - weighted_grad_w * d[2]
    if static(DIM < 3):
        c_z = vec3(real(0.0), real(0.0), real(1.0))
    if static(DIM < 2):
        c_y = vec3(real(0.0), real(1.0), real(0.0))
    grad_vx[i] = corrected_gradient_row(rows_x, c_x, c_y, c_z, rho_i)
    grad_vy[i] = corrected_gradient_row(rows_y, c_x, c_y, c_z, rho_i)
    grad_vz[i] = corrected_gradient_row(rows_z, c_x, c_y, c_z, rho_i)


@shared("pos", "vel_pred", "mass", "entropy_pred", "h", "rho", "grad_h", "pressure", "c_sound", "force_factor",
        "balsara", "grad_vx", "grad_vy", "grad_vz", "status", "cell_start", "cell_end", "params", "iparams")
def density_pass_item(i, pos, vel_pred, mass, entropy_pred, h, rho, grad_h, pressure, c_sound, force_factor,
                      balsara, grad_vx, grad_vy, grad_vz, status, cell_start, cell_end, params, iparams):
    """Pass 1: solve the seed's constraint V_d h^d rho = M_sph for h_i (Newton-Raphson kept inside a
    bisection bracket), then rho_i, f_i, P_i, c_i and (if on) the Balsara factor and the velocity gradient
    of the viscosity's reconstruction. Writes only particle i."""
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
    loops_done = int(0)
    for iteration in range(iparams[I_MAX_H_ITERATIONS]):
        sums = density_sums(i, h_i, pos, mass, cell_start, cell_end, params, iparams)
        loops_done += 1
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
            if fabs(h_new - h_i) < params[P_H_ACCEPT] * h_i:
                # a small Newton step: take it without another neighbour loop, with the density moved along
                # its slope; the constraint then holds to second order in the step (off unless h_accept > 0)
                rho_i = rho_i + drho_dh * (h_new - h_i)
                h_i = h_new
                state = STATUS_OK
                break
        if h_new <= h_lo or h_new >= h_hi:
            if have_upper == 1:
                h_new = real(0.5) * (h_lo + h_hi)
            else:
                h_new = fmin(real(H_EXPANSION) * h_i, h_reach)
        h_i = h_new
    gamma = params[P_GAMMA]
    f_i = grad_h_factor(h_i, rho_i, drho_dh)
    p_i = pressure_from_thermal(entropy_pred[i], rho_i, gamma)
    c_i = sound_speed(p_i, rho_i, gamma)
    h[i] = h_i
    rho[i] = rho_i
    grad_h[i] = f_i
    pressure[i] = p_i
    c_sound[i] = c_i
    force_factor[i] = particle_force_factor(f_i, p_i, rho_i)
    if static(FORMULATION == PRESSURE_ENTROPY):
        # rho holds the pressure-entropy density y_i / A_i^(1/gamma), grad_h the correction q_i, force_factor
        # y_i^(gamma - 2) (see physics.formulations)
        weighted = entropy_weighted_sums(i, h_i, pos, mass, entropy_pred, cell_start, cell_end, params, iparams)
        y_i = weighted[0]
        rho_tilde = y_i / pow(entropy_pred[i], real(1.0) / gamma)
        p_i = pow(y_i, gamma)
        c_i = sound_speed(p_i, rho_tilde, gamma)
        rho[i] = rho_tilde
        pressure[i] = p_i
        c_sound[i] = c_i
        grad_h[i] = h_i * f_i * weighted[1] / (real(DIM_REAL) * rho_i)
        force_factor[i] = pow(y_i, gamma - real(2.0))
    if not (p_i >= real(0.0)):  # written so that NaN is caught too
        state = STATUS_BAD_PRESSURE
    status[i] = state + STATUS_ITERATION * loops_done
    if static(USE_BALSARA):
        gradients = velocity_gradient_sums(i, h_i, pos, vel_pred, mass, cell_start, cell_end, params, iparams)
        balsara[i] = balsara_switch(gradients[0] / rho_i, gradients[1] / rho_i, c_i, h_i)
    if static(USE_RECONSTRUCTION):
        velocity_gradient_rows(i, h_i, rho_i, pos, vel_pred, mass, grad_vx, grad_vy, grad_vz, cell_start, cell_end,
                               params, iparams)


# ------------------------------------------------------------------------------------------------ force
@shared("pos", "vel_pred", "mass", "h", "rho", "pressure", "c_sound", "force_factor", "balsara", "alpha_visc",
        "entropy_pred", "grad_h", "grad_vx", "grad_vy", "grad_vz", "accel", "dentropy_dt", "dt_local", "div_v",
        "cell_start", "cell_end", "params", "iparams")
def force_pass_item(i, pos, vel_pred, mass, h, rho, pressure, c_sound, force_factor, balsara, alpha_visc,
                    entropy_pred, grad_h, grad_vx, grad_vy, grad_vz, accel, dentropy_dt, dt_local, div_v, cell_start,
                    cell_end, params, iparams):
    """Pass 2: Springel & Hernquist (2002) accelerations with the seed's viscosity, dA_i/dt and the Courant
    time step, over all j with r_ij < max(h_i, h_j). Every pair term is the same floating-point expression
    seen from i and from j, so the sum of m_i a_i vanishes to round-off. The velocity divergence
    rho_i div v_i = -sum_j m_j w_ij dW_ij(h_i)/dr comes for free (it predicts h for the next step)."""
    x_i = pos[i]
    v_i = vel_pred[i]
    h_i = h[i]
    rho_i = rho[i]
    c_i = c_sound[i]
    factor_i = force_factor[i]
    balsara_i = balsara[i]
    alpha = params[P_ALPHA]
    alpha_visc_i = real(0.0)
    if static(USE_ALPHA_SWITCH):
        alpha_visc_i = alpha_visc[i]
    gamma = params[P_GAMMA]
    p_i = pressure[i]
    inv_gamma = real(1.0) / gamma
    mass_i = mass[i]
    weight_i = real(0.0)
    correction_i = real(0.0)
    if static(FORMULATION == PRESSURE_ENTROPY):
        weight_i = mass_i * pow(entropy_pred[i], inv_gamma)
        correction_i = grad_h[i]
    gx_i = vec3(real(0.0), real(0.0), real(0.0))
    gy_i = vec3(real(0.0), real(0.0), real(0.0))
    gz_i = vec3(real(0.0), real(0.0), real(0.0))
    if static(USE_RECONSTRUCTION):
        gx_i = grad_vx[i]
        gy_i = grad_vy[i]
        gz_i = grad_vz[i]
    acc = vec3(real(0.0), real(0.0), real(0.0))
    heating = real(0.0)
    divergence = real(0.0)
    v_signal_max = c_i + c_i
    search = fmax(h_i, params[P_H_MAX])  # every j with r_ij < max(h_i, h_j) lies within this
    search2 = search * search
    h_inv_i = real(1.0) / h_i
    gradient_norm_i = kernel_norm(h_inv_i) * h_inv_i  # dW/dr(r, h_i) = this * w'(r / h_i)
    for row in range(row_count(x_i, search, params, iparams)):
        for part in range(2):
            span = row_span(x_i, search, row, part, cell_start, cell_end, params, iparams)
            for j in range(span[0], span[1]):
                d = separation(x_i, pos[j], params)
                r2 = dot(d, d)
                h_j = real(0.0)
                if r2 < search2 and r2 > real(0.0):  # the cheap test first: most candidates stop here
                    h_j = h[j]
                h_max = fmax(h_i, h_j)
                if r2 < h_max * h_max and h_j > real(0.0):
                    r = sqrt(r2)
                    r_inv = real(1.0) / r
                    dw_i = gradient_norm_i * kernel_dw(r * h_inv_i)
                    dw_j = kernel_gradient_magnitude(r, h_j)
                    dw_mean = mean_kernel_gradient(r, h_i, h_j, dw_i, dw_j)
                    factor_j = force_factor[j]
                    pair = real(0.0)
                    if static(FORMULATION == PRESSURE_ENTROPY):
                        pair = pressure_entropy_pair(weight_i, mass[j] * pow(entropy_pred[j], inv_gamma), mass_i,
                                                     mass[j], factor_i, factor_j, correction_i, grad_h[j], dw_i,
                                                     dw_j)
                    else:
                        pair = pressure_pair(factor_i, factor_j, dw_i, dw_j, dw_mean)
                    c_j = c_sound[j]
                    w_ij = dot(v_i - vel_pred[j], d) * r_inv
                    m_j = mass[j]
                    divergence -= m_j * w_ij * dw_i
                    v_signal_max = fmax(v_signal_max, signal_velocity(c_i, c_j, w_ij))
                    if static(FORMULATION != ENTROPY):
                        heating += m_j * w_ij * pressure_heating_pair(factor_i, factor_j, dw_i, dw_mean)
                    if static(USE_VISCOSITY):
                        alpha_ij = alpha
                        if static(USE_ALPHA_SWITCH):
                            alpha_ij = real(0.5) * (alpha_visc_i + alpha_visc[j])
                        if static(USE_BALSARA):
                            alpha_ij = alpha_ij * real(0.5) * (balsara_i + balsara[j])
                        w_visc = w_ij
                        if static(USE_RECONSTRUCTION):
                            jump_i = vec3(dot(gx_i, d), dot(gy_i, d), dot(gz_i, d))
                            jump_j = vec3(dot(grad_vx[j], d), dot(grad_vy[j], d), dot(grad_vz[j], d))
                            w_visc = reconstructed_approach(w_ij, d, r_inv, jump_i, jump_j, r / h_max,
                                                            params[P_ETA_CRIT], params[P_RECONSTRUCTION_RESIDUAL])
                        pi_ij = viscous_pi(alpha_ij, c_i, c_j, w_visc, real(0.5) * (rho_i + rho[j]))
                        pair = pair + pi_ij * dw_mean
                        # the raw w_ij: the viscous work is exactly the heat (energy conserved, dA_ij >= 0)
                        heating += real(0.5) * m_j * pi_ij * w_ij * dw_mean
                    if static(USE_CONDUCTION):
                        rho_j = rho[j]
                        p_j = pressure[j]
                        heating += m_j * conduction_pair(params[P_ALPHA_U], p_i / ((gamma - real(1.0)) * rho_i),
                                                         p_j / ((gamma - real(1.0)) * rho_j), p_i, p_j,
                                                         real(0.5) * (rho_i + rho_j), dw_mean)
                    acc = acc - d * (m_j * pair * r_inv)
    accel[i] = acc
    dentropy_dt[i] = thermal_rate_from_heating(heating, rho_i, gamma)
    dt_local[i] = real(2.0) * params[P_COURANT] * h_i / v_signal_max
    div_v[i] = divergence / rho_i


@shared("pos", "h", "counts", "cell_start", "cell_end", "params", "iparams")
def neighbour_count_item(i, pos, h, counts, cell_start, cell_end, params, iparams):
    """Diagnostics of the neighbour search at the current h: neighbours within h_i (density pass), within
    max(h_i, h_j) (force pass), and candidates visited; i itself counts in the first only."""
    x_i = pos[i]
    h_i = h[i]
    n_density = int(0)
    n_force = int(0)
    n_candidates = int(0)
    search = fmax(h_i, params[P_H_MAX])
    for row in range(row_count(x_i, search, params, iparams)):
        for part in range(2):
            span = row_span(x_i, search, row, part, cell_start, cell_end, params, iparams)
            for j in range(span[0], span[1]):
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
@shared("pos", "vel", "vel_pred", "accel", "entropy", "entropy_pred", "dentropy_dt", "h", "div_v", "rho", "params")
def kick_drift_item(i, pos, vel, vel_pred, accel, entropy, entropy_pred, dentropy_dt, h, div_v, rho, params):
    """Leapfrog (KDK): half kick, full drift, and the predicted v, A at the end of the step that the passes
    use (as GADGET-2 predicts them with the old accelerations). The first guess of the h iteration follows
    the constraint h^d rho = const along the flow: dh/dt = h div v / d (GADGET-2 does the same)."""
    growth = div_v[i] * params[P_DT] / real(DIM_REAL)
    h[i] = h[i] * (real(1.0) + fmin(fmax(growth, -real(H_GROWTH_LIMIT)), real(H_GROWTH_LIMIT)))
    half = params[P_HALF_DT]
    a_i = accel[i]
    v_half = vel[i] + a_i * half
    vel[i] = v_half
    rho_i = rho[i]
    entropy_half = cooled_thermal(entropy[i] + dentropy_dt[i] * half, rho_i, half, params)
    entropy[i] = entropy_half
    pos[i] = wrap_position(pos[i] + v_half * params[P_DT], params)
    vel_pred[i] = v_half + a_i * half
    entropy_pred[i] = cooled_thermal(entropy_half + dentropy_dt[i] * half, rho_i, half, params)


@shared("vel", "vel_pred", "accel", "entropy", "entropy_pred", "dentropy_dt", "rho", "params")
def kick_item(i, vel, vel_pred, accel, entropy, entropy_pred, dentropy_dt, rho, params):
    """Leapfrog (KDK): closing half kick with the new forces; the state is synchronised afterwards."""
    half = params[P_HALF_DT]
    v_new = vel[i] + accel[i] * half
    vel[i] = v_new
    vel_pred[i] = v_new
    entropy_new = cooled_thermal(entropy[i] + dentropy_dt[i] * half, rho[i], half, params)
    entropy[i] = entropy_new
    entropy_pred[i] = entropy_new


@shared("alpha_visc", "div_v", "h", "c_sound", "params")
def alpha_switch_item(i, alpha_visc, div_v, h, c_sound, params):
    """Advance each particle's viscosity coefficient over the step (Morris & Monaghan 1997)."""
    alpha_visc[i] = switched_alpha(alpha_visc[i], div_v[i], h[i], c_sound[i], params[P_DT], params)


# ------------------------------------------------------------------------------------------------ reductions
@shared("pos", "vel", "mass", "entropy", "rho", "h", "dt_local", "status", "partials", "params", "iparams")
def reduce_item(b, pos, vel, mass, entropy, rho, h, dt_local, status, partials, params, iparams):
    """Partial sums/extrema of one block of particles, in a fixed order (deterministic reductions); combine
    passes merge the blocks on the device and the host merges the last few rows. Every global reduction of a
    step goes through here."""
    # row b takes particles b, b + T, b + 2T, ... (T rows in all): neighbouring threads read neighbouring
    # particles, so the reads are coalesced on a GPU, and the order of every sum is still fixed
    stride = iparams[I_REDUCE_ROWS]
    count = (iparams[I_N] - b + stride - 1) // stride
    gamma = params[P_GAMMA]
    e_kin = real(0.0)
    e_int = real(0.0)
    momentum = vec3(real(0.0), real(0.0), real(0.0))
    mass_sum = real(0.0)
    h_max = real(0.0)
    dt_min = real(FAR)
    too_small = real(0.0)
    not_converged = real(0.0)
    bad_pressure = real(0.0)
    h_loops = real(0.0)
    lower = pos[b]
    upper = pos[b]
    for t in range(count):
        k = b + t * stride
        m_k = mass[k]
        v_k = vel[k]
        e_kin += real(0.5) * m_k * dot(v_k, v_k)
        e_int += m_k * internal_energy_from_thermal(entropy[k], rho[k], gamma)
        momentum = momentum + v_k * m_k
        mass_sum += m_k
        h_max = fmax(h_max, h[k])
        dt_min = fmin(dt_min, dt_local[k])
        state = status[k] % STATUS_ITERATION
        if state == STATUS_GRID_TOO_SMALL:
            too_small += real(1.0)
        if state == STATUS_NOT_CONVERGED:
            not_converged += real(1.0)
        if state == STATUS_BAD_PRESSURE:
            bad_pressure += real(1.0)
        h_loops += real(status[k] // STATUS_ITERATION)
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
    partials[base + R_H_LOOPS] = h_loops
    partials[base + R_BAD_PRESSURE] = bad_pressure


COMBINE = 64  # rows of partial results merged by one thread of a combine pass


@shared("source", "target")
def combine_item(b, source, target):
    """One level of the reduction tree: merge COMBINE rows of partial results into one, slot by slot
    (sums, maxima, minima) in a fixed order. Rows past the data are neutral (zeros, -1e30 or +1e30)."""
    for slot in range(N_REDUCED):
        merged = source[b * COMBINE * N_REDUCED + slot]
        for k in range(1, COMBINE):
            value = source[(b * COMBINE + k) * N_REDUCED + slot]
            if slot == R_H_MAX or (slot >= R_X_MAX and slot < R_X_MAX + 3):
                merged = fmax(merged, value)
            elif slot == R_DT_MIN or (slot >= R_X_MIN and slot < R_X_MIN + 3):
                merged = fmin(merged, value)
            else:
                merged = merged + value
        target[b * N_REDUCED + slot] = merged


# ------------------------------------------------------------------------------------------------ kernels
# the arrays that belong to a particle and move with it when particles are reordered by cell
CARRIED = [("pos", VEC_ARRAY), ("vel", VEC_ARRAY), ("vel_pred", VEC_ARRAY), ("mass", REAL_ARRAY),
           ("entropy", REAL_ARRAY), ("entropy_pred", REAL_ARRAY), ("h", REAL_ARRAY), ("ids", INT_ARRAY),
           ("alpha_visc", REAL_ARRAY)]
_PARTICLE_STATE = [("pos", VEC_ARRAY), ("vel", VEC_ARRAY), ("vel_pred", VEC_ARRAY), ("accel", VEC_ARRAY),
                   ("entropy", REAL_ARRAY), ("entropy_pred", REAL_ARRAY), ("dentropy_dt", REAL_ARRAY)]
# the velocity gradient's rows, allocated for every particle only where the reconstruction is on
GRADIENT_ROWS = ("grad_vx", "grad_vy", "grad_vz")
_GRADIENT_ROWS = [(name, VEC_ARRAY) for name in GRADIENT_ROWS]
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
    KernelSpec("reorder", "reorder_item", [("order", INT_ARRAY)] + CARRIED
               + [(name + "_out", kind) for name, kind in CARRIED]),
    KernelSpec("density_pass", "density_pass_item",
               [("pos", VEC_ARRAY), ("vel_pred", VEC_ARRAY), ("mass", REAL_ARRAY), ("entropy_pred", REAL_ARRAY),
                ("h", REAL_ARRAY), ("rho", REAL_ARRAY), ("grad_h", REAL_ARRAY), ("pressure", REAL_ARRAY),
                ("c_sound", REAL_ARRAY), ("force_factor", REAL_ARRAY), ("balsara", REAL_ARRAY)] + _GRADIENT_ROWS
               + [("status", INT_ARRAY)] + _GRID),
    KernelSpec("force_pass", "force_pass_item",
               [("pos", VEC_ARRAY), ("vel_pred", VEC_ARRAY), ("mass", REAL_ARRAY), ("h", REAL_ARRAY),
                ("rho", REAL_ARRAY), ("pressure", REAL_ARRAY), ("c_sound", REAL_ARRAY), ("force_factor", REAL_ARRAY),
                ("balsara", REAL_ARRAY), ("alpha_visc", REAL_ARRAY), ("entropy_pred", REAL_ARRAY),
                ("grad_h", REAL_ARRAY)] + _GRADIENT_ROWS + [("accel", VEC_ARRAY), ("dentropy_dt", REAL_ARRAY),
                ("dt_local", REAL_ARRAY), ("div_v", REAL_ARRAY)] + _GRID),
    KernelSpec("combine", "combine_item", [("source", REAL_ARRAY), ("target", REAL_ARRAY)]),
    KernelSpec("neighbour_count", "neighbour_count_item",
               [("pos", VEC_ARRAY), ("h", REAL_ARRAY), ("counts", INT_ARRAY)] + _GRID),
    KernelSpec("kick_drift", "kick_drift_item", _PARTICLE_STATE + [("h", REAL_ARRAY), ("div_v", REAL_ARRAY),
                                                                   ("rho", REAL_ARRAY), ("params", REAL_ARRAY)]),
    KernelSpec("alpha_switch", "alpha_switch_item", [("alpha_visc", REAL_ARRAY), ("div_v", REAL_ARRAY),
                                                     ("h", REAL_ARRAY), ("c_sound", REAL_ARRAY),
                                                     ("params", REAL_ARRAY)]),
    KernelSpec("kick", "kick_item", _PARTICLE_STATE[1:] + [("rho", REAL_ARRAY), ("params", REAL_ARRAY)]),
    KernelSpec("reduce", "reduce_item",
               [("pos", VEC_ARRAY), ("vel", VEC_ARRAY), ("mass", REAL_ARRAY), ("entropy", REAL_ARRAY),
                ("rho", REAL_ARRAY), ("h", REAL_ARRAY), ("dt_local", REAL_ARRAY), ("status", INT_ARRAY),
                ("partials", REAL_ARRAY), ("params", REAL_ARRAY), ("iparams", INT_ARRAY)]),
]
