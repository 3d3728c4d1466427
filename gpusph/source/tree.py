"""Self-gravity as shared loop bodies: direct summation, and an octree built on the device and walked by gather.

Direct summation (``gravity = direct``): particle i sums the softened attraction of every j in index order;
no atomics, every run reproducible, O(N^2).

The tree (``gravity = tree``) is built from scratch at every gravity computation, in four phases:

1. Keys: each particle's Morton key in the tree's cube (TREE_BITS bits per axis, interleaved from the most
   significant level down: the key's leading DIM * L bits name its cell at level L), and a bitonic sort of
   (key, index) pairs over the next power of two (a sorting network: the same order on every backend, ties
   broken by index). The sorted particles' positions and masses are gathered into tree order.
2. Levels, top down: level L's nodes are runs of particles in tree order. A node with at most I_TREE_LEAF
   particles, or at the deepest level, is a leaf; the particles of the others are split at level L + 1 where
   their key's leading DIM (L + 1) bits change. New nodes are numbered level after level, in tree order, by a
   blocked prefix sum (``tree_count_blocks``, ``tree_scan``, ``tree_place``) and so are a node's children:
   a contiguous run, the first of which the parent points to. Only the levels' node counts come to the host.
3. Links, top down: each node's ``node_next`` is its next sibling or else its parent's next, so that the walk
   needs no stack (GADGET-2's ``Nextnode``): open a node -> its first child; accept or finish it -> its next.
4. Moments, bottom up: a leaf sums its particles, a node its children: mass, centre of mass and the traceless
   quadrupole about it (``physics.gravity``).

The walk (``gravity_pass``) accepts a node when its edge l and the distance d to its centre of mass satisfy
l < theta d (Barnes & Hut 1986) and every particle it holds lies beyond the softening (d > r + h_s, r the
radius about the centre of mass that holds them: the expansion converges and the pair law is Newtonian); a
leaf not accepted is summed particle by particle.
"""

from .codegen import active, launch, loop, shared

TREE_BLOCK = 1024  # particles per block of the levels' prefix sum


# ------------------------------------------------------------------------------------------------ keys
@shared
def tree_cell(x, axis, params):
    """The particle's cell on one axis at the deepest level, clamped into [0, 2^TREE_BITS)."""
    c = to_int(floor((x - params[P_TREE_LO + axis]) * params[P_TREE_SCALE]))
    if c < 0:
        c = 0
    if c > TREE_CELLS - 1:
        c = TREE_CELLS - 1
    return c


@shared
def morton_key(x, params):
    """Bits of the DIM cell coordinates interleaved, the deepest level in the lowest DIM bits."""
    cx = tree_cell(x[0], 0, params)
    cy = int(0)
    cz = int(0)
    if static(DIM > 1):
        cy = tree_cell(x[1], 1, params)
    if static(DIM > 2):
        cz = tree_cell(x[2], 2, params)
    key = int(0)
    place = int(1)
    bit = int(1)
    for b in range(TREE_BITS):
        key += ((cx // bit) % 2) * place
        place = place * 2
        if static(DIM > 1):
            key += ((cy // bit) % 2) * place
            place = place * 2
        if static(DIM > 2):
            key += ((cz // bit) % 2) * place
            place = place * 2
        bit = bit * 2
    return key


@launch
def tree_keys(t, pos, tree_key, tree_order, params, iparams):
    """Phase 1: keys of the particles, and past them to the sort's power of two a key above every other."""
    key = int(TREE_SENTINEL)
    if t < iparams[I_N]:
        key = morton_key(pos[t], params)
    tree_key[t] = key
    tree_order[t] = t


@launch
def tree_sort_stage(t, tree_key, tree_order, tree_stage):
    """One stage (k, j) of the bitonic sort: t and t + j compare when bit j of t is 0, ascending where bit k
    of t is 0; (key, index) pairs, so the order is total."""
    k = tree_stage[0]
    j = tree_stage[1]
    if (t // j) % 2 == 0:
        p = t + j
        key_t = tree_key[t]
        key_p = tree_key[p]
        index_t = tree_order[t]
        index_p = tree_order[p]
        greater = int(0)
        if key_t > key_p or (key_t == key_p and index_t > index_p):
            greater = 1
        ascending = int(0)
        if (t // k) % 2 == 0:
            ascending = 1
        if greater == ascending:
            tree_key[t] = key_p
            tree_key[p] = key_t
            tree_order[t] = index_p
            tree_order[p] = index_t


@launch
def tree_sort_advance(t, tree_stage):
    """The next stage of the bitonic sort (one thread): j halves; past 1, k doubles and j = k / 2."""
    j = tree_stage[1] // 2
    if j == 0:
        tree_stage[0] = tree_stage[0] * 2
        j = tree_stage[0] // 2
    tree_stage[1] = j


@launch
def tree_gather(k, pos, mass, tree_order, tree_pos, tree_mass, tree_node, node_first, node_end, node_parent,
                node_next, iparams):
    """The sorted particles' positions and masses in tree order, all in the root (node 0)."""
    j = tree_order[k]
    tree_pos[k] = pos[j]
    tree_mass[k] = mass[j]
    tree_node[k] = 0
    if k == 0:
        node_first[0] = 0
        node_end[0] = iparams[I_N]
        node_parent[0] = -1
        node_next[0] = -1


# ------------------------------------------------------------------------------------------------ levels
@launch
def tree_split(t, node_first, node_end, node_child, node_edge, params, iparams):
    """Phase 2: level I_TREE_LEVEL's nodes: a leaf (child -1) or to be split (-2 until its first child is
    placed); each node's edge, the cube's halved once per level."""
    q = iparams[I_TREE_LEVEL_START] + t
    level = iparams[I_TREE_LEVEL]
    child = int(-2)
    if node_end[q] - node_first[q] <= iparams[I_TREE_LEAF] or level >= TREE_BITS:
        child = -1
    node_child[q] = child
    edge = real(params[P_TREE_EDGE])
    for k in range(level):
        edge = edge * real(0.5)
    node_edge[q] = edge


@loop
def starts_child(k, tree_key, tree_node, node_first, node_child, iparams):
    """1 if sorted particle k begins a node of the next level: it sits in a node being split and is the
    node's first or its key's leading bits of the next level differ from those of the particle before."""
    q = tree_node[k]
    flag = int(0)
    if q >= 0:
        if node_child[q] != -1:
            if k == node_first[q]:
                flag = 1
            else:
                divisor = iparams[I_TREE_DIVISOR]
                if tree_key[k] // divisor != tree_key[k - 1] // divisor:
                    flag = 1
    return flag


@launch
def tree_count_blocks(b, tree_key, tree_node, node_first, node_child, tree_block, iparams):
    """The next level's nodes that begin in block b of TREE_BLOCK particles."""
    start = b * TREE_BLOCK
    end = start + TREE_BLOCK
    if end > iparams[I_N]:
        end = iparams[I_N]
    count = int(0)
    for k in range(start, end):
        count += starts_child(k, tree_key, tree_node, node_first, node_child, iparams)
    tree_block[b] = count


@launch
def tree_scan(t, tree_block, iparams):
    """The blocks' exclusive prefix sum (one thread); the next level's node count after the last block."""
    blocks = iparams[I_TREE_BLOCKS]
    tree_block[blocks] = exclusive_scan(tree_block, 0, blocks)


@launch
def tree_place(b, tree_key, tree_node, node_first, node_child, node_parent, tree_block, iparams):
    """The next level's nodes of block b: numbered from the block's offset on, each with its first particle
    and parent, the parent pointed at its first child; every particle moved to its node of the next level
    (-1 once in a leaf). A thread reads tree_node of its own block only."""
    start = b * TREE_BLOCK
    end = start + TREE_BLOCK
    if end > iparams[I_N]:
        end = iparams[I_N]
    running = tree_block[b]
    base = iparams[I_TREE_NEXT_START]
    for k in range(start, end):
        q = tree_node[k]
        moved = int(-1)
        if q >= 0:
            if node_child[q] != -1:
                if starts_child(k, tree_key, tree_node, node_first, node_child, iparams) == 1:
                    node = base + running
                    running += 1
                    node_first[node] = k
                    node_parent[node] = q
                    if k == node_first[q]:
                        node_child[q] = node
                moved = base + running - 1
        tree_node[k] = moved


@launch
def tree_ends(k, tree_node, node_end, iparams):
    """One past each new node's last particle, written by that particle."""
    q = tree_node[k]
    if q >= 0:
        if k == iparams[I_N] - 1:
            node_end[q] = k + 1
        elif tree_node[k + 1] != q:
            node_end[q] = k + 1


@launch
def tree_link(t, node_parent, node_next, iparams):
    """Phase 3: a node's next is its next sibling (the next node of its level with the same parent), else
    its parent's next (written a level earlier)."""
    q = iparams[I_TREE_LEVEL_START] + t
    p = node_parent[q]
    following = node_next[p]
    if q + 1 < iparams[I_TREE_LEVEL_START] + iparams[I_TREE_LEVEL_NODES]:
        if node_parent[q + 1] == p:
            following = q + 1
    node_next[q] = following


@launch
def tree_moments(t, tree_pos, tree_mass, node_first, node_end, node_child, node_parent, node_mass, node_com,
                 node_quad_diag, node_quad_off, node_radius, iparams):
    """Phase 4: mass, centre of mass and traceless quadrupole of a node of level I_TREE_LEVEL: of its
    particles for a leaf, else of its children (each shifted to the node's centre of mass); and the radius
    about the centre of mass that holds all its particles (a bound, through the children's)."""
    q = iparams[I_TREE_LEVEL_START] + t
    total = real(0.0)
    weighted = vec3(real(0.0), real(0.0), real(0.0))
    diagonal = vec3(real(0.0), real(0.0), real(0.0))
    off = vec3(real(0.0), real(0.0), real(0.0))
    radius = real(0.0)
    first_child = node_child[q]
    nodes = iparams[I_TREE_NODES]
    if first_child == -1:
        for k in range(node_first[q], node_end[q]):
            m_k = tree_mass[k]
            total += m_k
            weighted = weighted + tree_pos[k] * m_k
        com = weighted * (real(1.0) / total)
        for k in range(node_first[q], node_end[q]):
            s = tree_pos[k] - com
            diagonal = diagonal + shifted_quadrupole(s, tree_mass[k])
            off = off + shifted_quadrupole_off(s, tree_mass[k])
            radius = fmax(radius, sqrt(dot(s, s)))
        node_mass[q] = total
        node_com[q] = com
    else:
        c = first_child
        while c < nodes and node_parent[c] == q:
            m_c = node_mass[c]
            total += m_c
            weighted = weighted + node_com[c] * m_c
            c += 1
        com = weighted * (real(1.0) / total)
        c = first_child
        while c < nodes and node_parent[c] == q:
            s = node_com[c] - com
            diagonal = diagonal + node_quad_diag[c] + shifted_quadrupole(s, node_mass[c])
            off = off + node_quad_off[c] + shifted_quadrupole_off(s, node_mass[c])
            radius = fmax(radius, sqrt(dot(s, s)) + node_radius[c])
            c += 1
        node_mass[q] = total
        node_com[q] = com
    node_quad_diag[q] = diagonal
    node_quad_off[q] = off
    node_radius[q] = radius


# ------------------------------------------------------------------------------------------------ the pass
@shared
def point_mass_acceleration(d, m_j, h_s):
    """a / G of particle i by a softened point mass m_j at x_i - d."""
    return d * (-m_j * softened_force_factor(sqrt(dot(d, d)), h_s))


@active
@launch
def gravity_pass(i, pos, mass, accel, potential, dt_local, tree_pos, tree_mass, tree_order, node_first, node_end,
                 node_child, node_next, node_mass, node_com, node_quad_diag, node_quad_off, node_edge, node_radius,
                 params, iparams):
    """Self-gravity of particle i, added to the acceleration of the force pass: its potential, and its time
    step bounded by GADGET-2's criterion. Direct summation over every j in index order, or the tree walk."""
    x_i = pos[i]
    h_s = params[P_SOFTENING_SUPPORT]
    acc = vec3(real(0.0), real(0.0), real(0.0))
    phi = real(0.0)
    if static(USE_TREE):
        theta = params[P_TREE_OPENING]
        node = int(0)
        while node >= 0:
            d = x_i - node_com[node]
            r2 = dot(d, d)
            edge = node_edge[node]
            beyond = node_radius[node] + h_s
            if edge * edge < theta * theta * r2 and r2 > beyond * beyond:
                m_node = node_mass[node]
                diagonal = node_quad_diag[node]
                off = node_quad_off[node]
                acc = acc + multipole_acceleration(d, m_node, diagonal, off)
                phi += multipole_potential(d, m_node, diagonal, off)
                node = node_next[node]
            elif node_child[node] == -1:
                for k in range(node_first[node], node_end[node]):
                    if tree_order[k] != i:
                        d_k = x_i - tree_pos[k]
                        m_k = tree_mass[k]
                        acc = acc + point_mass_acceleration(d_k, m_k, h_s)
                        phi += m_k * softened_potential(sqrt(dot(d_k, d_k)), h_s)
                node = node_next[node]
            else:
                node = node_child[node]
    else:
        for j in range(iparams[I_N]):
            if j != i:
                d_j = x_i - pos[j]
                m_j = mass[j]
                acc = acc + point_mass_acceleration(d_j, m_j, h_s)
                phi += m_j * softened_potential(sqrt(dot(d_j, d_j)), h_s)
    big_g = params[P_GRAVITATIONAL_CONSTANT]
    a_i = accel[i] + acc * big_g
    accel[i] = a_i
    potential[i] = phi * big_g
    dt_local[i] = fmin(dt_local[i], gravity_timestep(sqrt(dot(a_i, a_i)), params[P_SOFTENING],
                                                     params[P_GRAVITY_ETA]))
