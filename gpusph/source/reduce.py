"""The deterministic reduction tree: per-block partial results in a fixed order, merged level by level.

Every global reduction of a step (energies, momentum, mass, the next dt, the largest h, the bounding box, the
h iteration's status) goes through here; the slots and how each is merged are the table
``gpusph.source.fields.REDUCED``. The host merges the last few rows, so this is also the one place an MPI
all-reduce would go.
"""

from .codegen import launch, loop

COMBINE = 64  # rows of partial results merged by one thread of a combine pass
FLOOR_MARGIN = 1.000001  # a particle within this factor of the energy floor counts as held by it


@loop
def reduce_block(b, pos, vel, vel_pred, mass, thermal, thermal_pred, rho, h, dt_local, dt_thermal, status,
                 time_bin, tick_end, grid_level, potential, ghost, partials, params, iparams, everything):
    """Partial sums and extrema of one block of particles. On a GPU row b takes particles b, b + T, b + 2T, ...
    (T rows in all): neighbouring threads read neighbouring particles, so the reads are coalesced; on a CPU the
    b-th run of consecutive particles, so that each thread reads whole cache lines of its own. Either way the
    order of every sum is fixed (the extrema, which steer the run, do not depend on it). With individual time
    steps the energies are those of the predicted (current-time) velocity and thermal variable, the h
    iteration's loops are counted for the particles active at this tick, and the clock's extrema are taken: the
    deepest bin, the longest time step, the fastest drift and the ticks to the next step's end. Unless
    ``everything``, only what the force pass waits for after a density pass is taken (the h iteration's
    status, the extrema of h); the other slots are stale. On a rank of a distributed run only the rank's own
    particles count (not its halo copies of other ranks' particles), and a block may hold none of them."""
    rows = iparams[I_REDUCE_ROWS]
    first = b
    stride = rows
    count = (iparams[I_N] - b + rows - 1) // rows
    if static(not COALESCED):
        run = (iparams[I_N] + rows - 1) // rows
        first = b * run
        stride = 1
        count = fmax(fmin(run, iparams[I_N] - first), 0)
    gamma = params[P_GAMMA]
    e_kin = real(0.0)
    e_int = real(0.0)
    e_pot = real(0.0)
    momentum = vec3(real(0.0), real(0.0), real(0.0))
    mass_sum = real(0.0)
    h_max = real(0.0)
    h_min = real(FAR)
    reach = real(0.0)
    dt_min = real(FAR)
    dt_thermal_min = real(FAR)
    too_small = real(0.0)
    not_converged = real(0.0)
    bad_pressure = real(0.0)
    on_floor = real(0.0)
    h_loops = real(0.0)
    bin_max = real(0.0)
    dt_max = real(0.0)
    speed_max = real(0.0)
    tick_gap = real(FAR)
    lower = pos[first]
    upper = pos[first]
    if static(DISTRIBUTED):
        lower = vec3(real(FAR), real(FAR), real(FAR))
        upper = vec3(real(-FAR), real(-FAR), real(-FAR))
    for t in range(count):
        k = first + t * stride
        if static(DISTRIBUTED):
            if ghost[k] != 0:
                continue
        h_k = h[k]
        h_max = fmax(h_max, h_k)
        h_min = fmin(h_min, h_k)
        scaled = real(h_k)
        if static(USE_GRID_LEVELS):
            for level in range(grid_level[k]):
                scaled = scaled + scaled
        reach = fmax(reach, scaled)  # h * 2^level: each level's largest h is at most reach / 2^level
        state = status[k] % STATUS_ITERATION
        if state == STATUS_GRID_TOO_SMALL:
            too_small += real(1.0)
        if state == STATUS_NOT_CONVERGED:
            not_converged += real(1.0)
        if state == STATUS_BAD_PRESSURE:
            bad_pressure += real(1.0)
        if static(USE_INDIVIDUAL_STEPS):
            if tick_end[k] == iparams[I_TICK]:
                h_loops += real(status[k] // STATUS_ITERATION)
        else:
            h_loops += real(status[k] // STATUS_ITERATION)
        if everything:
            m_k = mass[k]
            v_k = vel[k]
            thermal_k = thermal[k]
            if static(USE_INDIVIDUAL_STEPS):
                v_k = vel_pred[k]
                thermal_k = thermal_pred[k]
            e_kin += real(0.5) * m_k * dot(v_k, v_k)
            u_k = internal_energy_from_thermal(thermal_k, rho[k], gamma)
            e_int += m_k * u_k
            if static(USE_GRAVITY):
                e_pot += real(0.5) * m_k * potential[k]  # each pair once
            if static(USE_ENERGY_FLOOR):
                if u_k <= params[P_ENERGY_FLOOR] * real(FLOOR_MARGIN):
                    on_floor += real(1.0)
            momentum = momentum + v_k * m_k
            mass_sum += m_k
            dt_min = fmin(dt_min, dt_local[k])
            if static(USE_THERMAL_TIMESTEP):
                dt_thermal_min = fmin(dt_thermal_min, dt_thermal[k])
            if static(USE_INDIVIDUAL_STEPS):
                dt_k = dt_local[k]
                if static(USE_THERMAL_TIMESTEP):
                    dt_k = fmin(dt_k, dt_thermal[k])
                dt_max = fmax(dt_max, dt_k)
                bin_max = fmax(bin_max, real(time_bin[k]))
                drift_velocity = vel[k]
                speed_max = fmax(speed_max, sqrt(dot(drift_velocity, drift_velocity)))
                tick_gap = fmin(tick_gap, real(tick_end[k] - iparams[I_TICK]))
            x_k = pos[k]
            lower = vec3(fmin(lower[0], x_k[0]), fmin(lower[1], x_k[1]), fmin(lower[2], x_k[2]))
            upper = vec3(fmax(upper[0], x_k[0]), fmax(upper[1], x_k[1]), fmax(upper[2], x_k[2]))
    base = b * N_REDUCED
    partials[base + R_E_KIN] = e_kin
    partials[base + R_E_INT] = e_int
    partials[base + R_E_POT] = e_pot
    partials[base + R_P] = momentum[0]
    partials[base + R_P + 1] = momentum[1]
    partials[base + R_P + 2] = momentum[2]
    partials[base + R_MASS] = mass_sum
    partials[base + R_H_MAX] = h_max
    partials[base + R_H_MIN] = h_min
    partials[base + R_LEVEL_REACH] = reach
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
    partials[base + R_DT_THERMAL_MIN] = dt_thermal_min
    partials[base + R_ON_FLOOR] = on_floor
    partials[base + R_BIN_MAX] = bin_max
    partials[base + R_DT_MAX] = dt_max
    partials[base + R_SPEED_MAX] = speed_max
    partials[base + R_TICK_GAP] = tick_gap


@launch
def reduce(b, pos, vel, vel_pred, mass, thermal, thermal_pred, rho, h, dt_local, dt_thermal, status, time_bin,
           tick_end, grid_level, potential, ghost, partials, params, iparams):
    """Every slot of the reduction (``reduce_block``)."""
    reduce_block(b, pos, vel, vel_pred, mass, thermal, thermal_pred, rho, h, dt_local, dt_thermal, status,
                 time_bin, tick_end, grid_level, potential, ghost, partials, params, iparams, True)


@launch
def reduce_smoothing(b, pos, vel, vel_pred, mass, thermal, thermal_pred, rho, h, dt_local, dt_thermal, status,
                     time_bin, tick_end, grid_level, potential, ghost, partials, params, iparams):
    """Only what the force pass waits for after a density pass (``reduce_block``): the h iteration's status
    and the extrema of h."""
    reduce_block(b, pos, vel, vel_pred, mass, thermal, thermal_pred, rho, h, dt_local, dt_thermal, status,
                 time_bin, tick_end, grid_level, potential, ghost, partials, params, iparams, False)


@launch
def combine(t, source, target):
    """One level of the reduction tree, one thread per slot of an output row (t = row b times N_REDUCED plus
    the slot): merge that slot of COMBINE rows of partial results into row b, in a fixed order: the first
    N_SUMMED slots are sums, the next N_MAXED maxima, the rest minima. A thread per slot rather than per row:
    each thread's chain of reads is COMBINE long, not COMBINE * N_REDUCED, and neighbouring threads read
    neighbouring slots. Rows past the data are neutral (``fields.neutral_row``)."""
    b = t // N_REDUCED
    slot = t - b * N_REDUCED
    merged = source[b * COMBINE * N_REDUCED + slot]
    for k in range(1, COMBINE):
        value = source[(b * COMBINE + k) * N_REDUCED + slot]
        if slot < N_SUMMED:
            merged = merged + value
        elif slot < N_SUMMED + N_MAXED:
            merged = fmax(merged, value)
        else:
            merged = fmin(merged, value)
    target[b * N_REDUCED + slot] = merged


@launch(when="global_steps")
def publish_smoothing(k, target, params, iparams):
    """(One thread) the largest h and the levels' reach merged from the last level of a ``reduce_smoothing``
    tree (``target``) into the parameter row the force pass reads (P_H_MAX, P_LEVEL_REACH), on the device: a
    step then needs no host round trip between its two passes. Maxima, so the values are those the host's
    merge gives."""
    h_max = target[R_H_MAX]
    reach = target[R_LEVEL_REACH]
    for b in range(1, iparams[I_REDUCE_LAST_ROWS]):
        h_max = fmax(h_max, target[b * N_REDUCED + R_H_MAX])
        reach = fmax(reach, target[b * N_REDUCED + R_LEVEL_REACH])
    params[P_H_MAX] = h_max
    params[P_LEVEL_REACH] = reach
