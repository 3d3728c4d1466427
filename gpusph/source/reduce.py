"""The deterministic reduction tree: per-block partial results in a fixed order, merged level by level.

Every global reduction of a step (energies, momentum, mass, the next dt, the largest h, the bounding box, the
h iteration's status) goes through here; the slots and how each is merged are the table
``gpusph.source.fields.REDUCED``. The host merges the last few rows, so this is also the one place an MPI
all-reduce would go.
"""

from .codegen import launch

COMBINE = 64  # rows of partial results merged by one thread of a combine pass
FLOOR_MARGIN = 1.000001  # a particle within this factor of the energy floor counts as held by it


@launch
def reduce(b, pos, vel, mass, thermal, rho, h, dt_local, dt_thermal, status, partials, params, iparams):
    """Partial sums and extrema of one block of particles. Row b takes particles b, b + T, b + 2T, ... (T rows
    in all): neighbouring threads read neighbouring particles, so the reads are coalesced on a GPU, and the
    order of every sum is still fixed."""
    stride = iparams[I_REDUCE_ROWS]
    count = (iparams[I_N] - b + stride - 1) // stride
    gamma = params[P_GAMMA]
    e_kin = real(0.0)
    e_int = real(0.0)
    momentum = vec3(real(0.0), real(0.0), real(0.0))
    mass_sum = real(0.0)
    h_max = real(0.0)
    dt_min = real(FAR)
    dt_thermal_min = real(FAR)
    too_small = real(0.0)
    not_converged = real(0.0)
    bad_pressure = real(0.0)
    on_floor = real(0.0)
    h_loops = real(0.0)
    lower = pos[b]
    upper = pos[b]
    for t in range(count):
        k = b + t * stride
        m_k = mass[k]
        v_k = vel[k]
        e_kin += real(0.5) * m_k * dot(v_k, v_k)
        u_k = internal_energy_from_thermal(thermal[k], rho[k], gamma)
        e_int += m_k * u_k
        if static(USE_ENERGY_FLOOR):
            if u_k <= params[P_ENERGY_FLOOR] * real(FLOOR_MARGIN):
                on_floor += real(1.0)
        momentum = momentum + v_k * m_k
        mass_sum += m_k
        h_max = fmax(h_max, h[k])
        dt_min = fmin(dt_min, dt_local[k])
        if static(USE_THERMAL_TIMESTEP):
            dt_thermal_min = fmin(dt_thermal_min, dt_thermal[k])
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
    partials[base + R_P] = momentum[0]
    partials[base + R_P + 1] = momentum[1]
    partials[base + R_P + 2] = momentum[2]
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
    partials[base + R_DT_THERMAL_MIN] = dt_thermal_min
    partials[base + R_ON_FLOOR] = on_floor


@launch
def combine(b, source, target):
    """One level of the reduction tree: merge COMBINE rows of partial results into one, slot by slot in a fixed
    order: the first N_SUMMED slots are sums, the next N_MAXED maxima, the rest minima. Rows past the data
    are neutral (``fields.neutral_row``)."""
    for slot in range(N_REDUCED):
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
