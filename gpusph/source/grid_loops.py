"""The hash grid, written once as shared source: geometry, cells, the counting sort, the walk's two helpers.

The grid is a hierarchy of I_LEVELS hash grids, one per octave of h (level L holds the particles with
h in (R / 2^(L+1), R / 2^L], R = P_LEVEL_REACH at the build, the last level everything smaller), each with
cells sized by its own largest h, their cells numbered one after the other (I_CELL_BASE). A walk visits every
level: the density pass with the particle's own h, the force pass with max(h_i, the level's largest h), so
r < max(h_i, h_j) is still found while a small-h particle no longer searches the largest h of the box.
With one level (an h range under a factor 2, or ``grid_levels = 1``) it is the single grid sized by the
largest h. Particles are sorted by cell, cells by (level, z, y, x). ``cell_span`` and ``row_pieces`` are the
neighbour walk's logic: a walk (``for j in neighbours(x_i, radius):``, expanded by ``gpusph.source.codegen``)
visits the x-rows of cells its sphere cuts, each row one contiguous run of particles shortened to the sphere's chord. Atomics are
used only to count particles per cell; each cell's particles are then sorted by their previous index, so the
particle order, and hence every sum, is reproducible.
"""

from .codegen import launch, loop, shared

SCAN_BLOCK = 128  # cells per block of the exclusive scan, and blocks per group (a thread's chain of reads: on a
# GPU each is a memory latency, so the chains are short and the levels two)
CELL_TEST_MARGIN = 1.001  # relative: far above the round-off of a cell's edges, far below a cell


# ------------------------------------------------------------------------------------------------ geometry
@shared
def minimum_image(d, box):
    """Nearest periodic image of a coordinate difference, for |d| < box (positions are wrapped)."""
    result = d
    if d > real(0.5) * box:
        result = d - box
    elif d < real(-0.5) * box:
        result = d + box
    return result


@shared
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


@shared
def wrap_coordinate(x, lo, box):
    return x - box * floor((x - lo) / box)


@shared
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
@shared
def level_reach(level, params):
    """The largest h of a grid level: P_LEVEL_REACH / 2^level."""
    reach = real(params[P_LEVEL_REACH])
    for k in range(level):
        reach = reach * real(0.5)
    return reach


@shared
def grid_level_of(h_i, params, iparams):
    """The level of a particle of smoothing length h_i: the octave below P_LEVEL_REACH it falls in."""
    level = int(0)
    bound = real(real(0.5) * params[P_LEVEL_REACH])
    while level < iparams[I_LEVELS] - 1 and h_i <= bound:
        level += 1
        bound = bound * real(0.5)
    return level


@shared
def cell_coordinate(x, axis, level, params, iparams):
    """Cell index of coordinate x on one axis of a level, clamped into the grid."""
    k = 3 * level + axis
    c = to_int(floor((x - params[P_LO_X + k]) * params[P_INV_CELL_X + k]))
    n = iparams[I_NCELL_X + k]
    if c < 0:
        c = 0
    if c > n - 1:
        c = n - 1
    return c


@shared
def cell_of_position(x, level, params, iparams):
    cx = cell_coordinate(x[0], 0, level, params, iparams)
    cy = cell_coordinate(x[1], 1, level, params, iparams)
    cz = cell_coordinate(x[2], 2, level, params, iparams)
    k = 3 * level
    return iparams[I_CELL_BASE + level] + (cz * iparams[I_NCELL_X + k + 1] + cy) * iparams[I_NCELL_X + k] + cx


@shared
def cell_span(x, radius, axis, level, params, iparams):
    """Cells of one axis that overlap [x - radius, x + radius], as (first, last) unwrapped indices.

    Open axes and axes beyond DIM clamp into the grid. On a periodic axis the indices may run below 0 or past
    n - 1 (wrapped later); if the interval covers the whole period, the whole axis [0, n - 1] is returned once,
    so that no cell is visited twice (the nearest image then picks the right distance)."""
    k = 3 * level + axis
    n = iparams[I_NCELL_X + k]
    first = int(0)
    last = int(0)
    if axis < DIM:
        inv_cell = params[P_INV_CELL_X + k]
        top = real(2 * n + 2)  # a periodic span reaches at most 1.5 n (radius <= L / 2)
        below = fmin(fmax((x - radius - params[P_LO_X + k]) * inv_cell, -top), top)
        above = fmin(fmax((x + radius - params[P_LO_X + k]) * inv_cell, -top), top)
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


@shared
def slab_distance(x, cell, axis, level, full, edge, params):
    """Distance from coordinate x to the slab of (unwrapped) cell ``cell`` on an axis of a level, whose cells
    are ``edge`` long there; 0 if inside or if the axis is visited whole (``full``)."""
    distance = real(0.0)
    if full == 0:
        k = 3 * level + axis
        lower = params[P_LO_X + k] + real(cell) * edge
        if x < lower:
            distance = lower - x
        elif x > lower + edge:
            distance = x - lower - edge
    return distance


@shared
def cell_reaches(x, yz2, h_i, h_cell, cell, level, edge, params):
    """Whether a particle of a cell (x-index ``cell`` of a level, its row's (y, z) slab at squared distance
    yz2) may lie within max(h_i, h_cell) of x, h_cell the largest h in the cell, so that r < max(h_i, h_j)
    may hold: SWIFT's pair test of a cell's h_max. The nearest periodic image of the cell on a periodic x
    axis; the radius grown by the walk's skin (particles drifted since the build) and by a relative margin
    that round-off of the cell geometry cannot cross. ``edge``: the level's cell length on x."""
    k = 3 * level
    d = x - (params[P_LO_X + k] + (real(cell) + real(0.5)) * edge)
    if static(PERIODIC_X):
        d = minimum_image(d, params[P_BOX_X])
    dx = fmax(fabs(d) - real(0.5) * edge, real(0.0))
    reach = (fmax(h_i, h_cell) + params[P_WALK_SKIN]) * real(CELL_TEST_MARGIN)
    return dx * dx + yz2 < reach * reach


@loop
def reaching_cell(x, yz2, h_i, start, stop, step, row_base, level, edge, cell_h_max, params):
    """The first cell of a row from ``start`` towards ``stop`` (by ``step``, +1 or -1) that ``cell_reaches``;
    one past ``stop`` if none does."""
    c = start
    moving = int(1)
    while moving == 1:
        if (c - stop) * step > 0:
            moving = 0
        elif cell_reaches(x, yz2, h_i, real(cell_h_max[row_base + c]), c, level, edge, params):
            moving = 0
        else:
            c += step
    return c


@loop
def piece_range(x, yz2, h_i, symmetric, first, last, row_base, level, edge, cell_start, cell_end, cell_h_max,
                params):
    """Particles [begin, end) of the cells first..last of one x-row (its first cell at ``row_base``); a
    ``symmetric`` walk first drops the cells at either end where no particle can be close enough
    (``cell_reaches`` with the cells' largest h, ``cell_h_max``, the row's (y, z) slab at squared distance
    yz2); the other walks pass ``cell_start`` there, never read."""
    begin = int(0)
    end = int(0)
    lo = int(first)
    hi = int(last)
    if hi >= lo:
        if symmetric == 1:
            lo = reaching_cell(x, yz2, h_i, first, last, 1, row_base, level, edge, cell_h_max, params)
            hi = reaching_cell(x, yz2, h_i, last, lo, -1, row_base, level, edge, cell_h_max, params)
        if hi >= lo:
            begin = cell_start[row_base + lo]
            end = cell_end[row_base + hi]
    return vec2i(begin, end)


@loop
def row_pieces(x_i, radius, h_i, trim, level, cell_y, cell_z, span_y, span_z, edges, cell_start, cell_end,
               cell_h_max, params, iparams):
    """Particles [begin, end) of the pieces of the x-row (``cell_y``, ``cell_z``) (unwrapped cells of
    ``span_y``, ``span_z``, the level's cells the sphere overlaps on those axes: ``cell_span``) of a level that
    may lie within ``radius`` of x_i, as (begin_0, end_0, begin_1, end_1); ``edges``: the level's cell lengths
    (computed once per level by the walk, as is the row's place: no division per row).

    Particles are sorted by cell, cells by (z, y, x), so the cells of an x-row that overlap the sphere are one
    contiguous range of particles: a pass reads a few long runs instead of 3^d short ones. Where the grid has
    several levels, an empty row (its particle range is empty) costs two reads: on a level holding few particles
    most rows are. A row whose (y, z) slab is farther than ``radius`` is skipped; the x-extent shrinks to the
    sphere's chord in that row. On a periodic x axis a row wrapping around the box comes in two pieces (the
    second empty otherwise), both from one chord. Where ``trim`` is 1 (a symmetric walk, r < max(h_i, h_j), with
    I_CELL_TEST on and h_i under the level's largest h: the walk decides it once per level) each piece is then
    trimmed to the cells whose largest h may reach x_i (``piece_range``)."""
    pieces = vec4i(0, 0, 0, 0)
    k = 3 * level
    nx = iparams[I_NCELL_X + k]
    ny = iparams[I_NCELL_X + k + 1]
    nz = iparams[I_NCELL_X + k + 2]
    # a periodic span's cells lie in [-n, 2n): one period added or taken off wraps them
    wrapped_y = cell_y
    if wrapped_y < 0:
        wrapped_y += ny
    elif wrapped_y >= ny:
        wrapped_y -= ny
    wrapped_z = cell_z
    if wrapped_z < 0:
        wrapped_z += nz
    elif wrapped_z >= nz:
        wrapped_z -= nz
    row_base = iparams[I_CELL_BASE + level] + (wrapped_z * ny + wrapped_y) * nx
    full_y = int(0)
    if span_y[1] - span_y[0] + 1 >= ny:
        full_y = 1
    full_z = int(0)
    if span_z[1] - span_z[0] + 1 >= nz:
        full_z = 1
    dy = slab_distance(x_i[1], cell_y, 1, level, full_y, edges[1], params)
    dz = slab_distance(x_i[2], cell_z, 2, level, full_z, edges[2], params)
    yz2 = dy * dy + dz * dz
    chord2 = radius * radius - yz2
    # the rows of the (y, z) span outside the sphere's disc (a fifth of the square) are dropped before any read
    if chord2 >= real(0.0):
        occupied = int(1)
        if iparams[I_LEVELS] > 1:  # one grid's rows are seldom empty: there the test would only cost its reads
            if cell_end[row_base + nx - 1] <= cell_start[row_base]:
                occupied = 0
        if occupied == 1:
            span_x = cell_span(x_i[0], sqrt(chord2), 0, level, params, iparams)
            first = span_x[0]
            last = span_x[1]
            # the piece inside [0, nx): from the wrapped start to the row's end, or the span clipped; the piece
            # past the box's edge, wrapped: none unless the chord crosses it
            first_0 = first
            last_0 = last
            first_1 = int(0)
            last_1 = int(-1)
            if first < 0:
                first_0 = first + nx
                last_0 = nx - 1
                last_1 = last
            elif last > nx - 1:
                last_0 = nx - 1
                last_1 = last - nx
            head = piece_range(x_i[0], yz2, h_i, trim, first_0, last_0, row_base, level, edges[0], cell_start,
                               cell_end, cell_h_max, params)
            tail = piece_range(x_i[0], yz2, h_i, trim, first_1, last_1, row_base, level, edges[0], cell_start,
                               cell_end, cell_h_max, params)
            pieces = vec4i(head[0], head[1], tail[0], tail[1])
    return pieces


@launch(images=True)
def cell_smoothing_max(c, h, cell_start, cell_end, cell_h_max):
    """The largest h of each cell's particles (0 in an empty cell), for the symmetric walks' cell test: after
    every density pass, so that it holds for the h the force pass reads."""
    largest = real(0.0)
    for k in range(cell_start[c], cell_end[c]):
        largest = fmax(largest, h[k])
    cell_h_max[c] = largest


@launch(images=True)
def zero_cells(c, cell_count):
    cell_count[c] = 0


@launch(images=True)
def cell_index(i, pos, h, grid_level, cell_of, cell_count, params, iparams):
    """Counting sort, step 1: each particle's level and cell, and the number of particles per cell."""
    level = int(0)
    if static(USE_GRID_LEVELS):
        level = grid_level_of(h[i], params, iparams)
        grid_level[i] = level
    c = cell_of_position(pos[i], level, params, iparams)
    cell_of[i] = c
    atomic_inc(cell_count, c)


@launch(images=True)
def scan_blocks(b, cell_count, cell_start, block_sum, iparams):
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


@loop
def exclusive_scan(block_sum, start, end):
    """The exclusive prefix sum of block_sum[start:end], in place; returns the total (any int array of totals:
    the argument is named like a field so that the compilers take it as an array)."""
    running = int(0)
    for b in range(start, end):
        total = block_sum[b]
        block_sum[b] = running
        running += total
    return running


@launch(images=True)
def scan_block_groups(g, block_sum, group_sum, iparams):
    """Counting sort, step 2b: exclusive scan of the block totals inside one group of SCAN_BLOCK blocks."""
    start = g * SCAN_BLOCK
    group_sum[g] = exclusive_scan(block_sum, start, fmin(start + SCAN_BLOCK, iparams[I_NSCAN_BLOCKS]))


@launch(images=True)
def scan_group_sums(k, group_sum, iparams):
    """Counting sort, step 2c (one thread): exclusive scan of the group totals."""
    exclusive_scan(group_sum, 0, iparams[I_NSCAN_GROUPS])


@launch(images=True)
def scan_finish(c, cell_count, cell_start, cell_end, cell_fill, block_sum, group_sum):
    """Counting sort, step 2d: add the block's and the group's offsets; [cell_start, cell_end) are a cell's
    particles."""
    start = cell_start[c] + block_sum[c // SCAN_BLOCK] + group_sum[c // (SCAN_BLOCK * SCAN_BLOCK)]
    cell_start[c] = start
    cell_end[c] = start + cell_count[c]
    cell_fill[c] = 0


@launch(images=True)
def scatter(i, cell_of, cell_start, cell_fill, order):
    """Counting sort, step 3: place each particle's index in its cell's range (order inside: arbitrary)."""
    c = cell_of[i]
    slot = atomic_inc(cell_fill, c)
    order[cell_start[c] + slot] = i


@launch(images=True)
def sort_cells(c, cell_start, cell_end, order, ids):
    """Counting sort, step 4: insertion-sort a cell's particles by their identifiers, so the order within a cell
    (and so the order of every neighbour sum) is a function of the particles alone, not of their history or of
    which other particles are present: a rank of a distributed run that holds a particle's neighbours sums them
    as the single process does (``gpusph.parallel``)."""
    start = cell_start[c]
    for k in range(start + 1, cell_end[c]):
        key = order[k]
        key_id = ids[key]
        m = k - 1
        moving = int(1)
        while moving == 1:
            if m < start:
                moving = 0
            elif ids[order[m]] > key_id:
                order[m + 1] = order[m]
                m -= 1
            else:
                moving = 0
        order[m + 1] = key


def reorder_one_source(name: str, kind: str) -> str:
    """The loop body that reorders one array of a kind, written with the names of a field of that kind
    (``name``, ``name_out``): it is launched with any array of the kind bound to them."""
    return (f"def reorder_{kind}(k, order, {name}, {name}_out):\n"
            f"    {name}_out[k] = {name}[order[k]]\n")


def reorder_source(carried: list[str]) -> str:
    """The reorder kernel's loop body, generated from the field table: the k-th particle of the new order is
    the order[k]-th of the old, every carried array in one pass (neighbours then sit next to each other)."""
    outs = [f"{name}_out" for name in carried]
    lines = [f"def reorder(k, order, {', '.join(carried)}, {', '.join(outs)}):", "    old = order[k]"]
    lines += [f"    {name}_out[k] = {name}[old]" for name in carried]
    return "\n".join(lines) + "\n"
