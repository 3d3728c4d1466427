"""Individual time steps on power-of-two bins (GADGET-2, SWIFT), with the time-step limiter, as loop bodies.

A synchronisation interval Delta is a clock of 2^TICK_BITS ticks; a particle of bin b takes steps of
Delta / 2^b, 2^(TICK_BITS - b) ticks. Each particle is a kick-drift-kick leapfrog of its own: it is *active*
when the clock reaches the end of its step (``tick_end``), and then gets a density and a force pass, the
closing half kick (``close_step``), a new bin and the opening half kick of its next step (``open_step``).
Every particle is drifted at every sub-step (``drift``): the position with its half-kicked velocity, and the
velocity, thermal variable, h and density predicted to the current time, so that an active particle sees its
inactive neighbours where they are (the formulation's ``predict_state`` gives their pressure, sound speed and
force factor at the predicted density).

A particle moves to a shorter bin at once, to a longer one only where the clock is a multiple of the longer
step (the bins stay nested). The limiter (Saitoh & Makino 2009; Durier & Dalla Vecchia 2012) keeps every
particle within I_BIN_LIMIT bins of its neighbours: an opening step is no longer than that from its deepest
neighbour's (``ngb_bin``, gathered in the force pass), and an active particle wakes every neighbour whose step
is longer than that allows (``limiter_scatter``, ``wake``): the woken step ends at the first tick of the
allowed bin to come, and the part of its opening kick (and of the drift since) that it will not take is taken
back.

The active particles are listed in particle order by a blocked prefix sum (``count_active``, ``scan_active``,
``list_active``), so the passes run over them alone and every run is reproducible.
"""

from .codegen import active, launch, shared


@shared
def bin_period(b):
    """Ticks of a step of bin b: 2^(TICK_BITS - b)."""
    period = int(1)
    for k in range(TICK_BITS - b):
        period = period * 2
    return period


@launch(when="individual_steps")
def drift(i, pos, vel, vel_pred, accel, thermal_pred, thermal_rate, h, div_v, rho, grad_h, pressure, c_sound,
          force_factor, params):
    """Every particle from the last sub-step to this one (params P_DT): x with its half-kicked velocity; the
    predicted velocity and thermal variable with the rates of its last force pass; h along the flow as
    ``kick_drift`` predicts it (dh/dt = h div v / d) and the density with it (h^d rho constant), then the
    formulation's pressure, sound speed and force factor at that density (an active particle's own density
    pass overwrites them)."""
    dt = params[P_DT]
    pos[i] = wrap_position(pos[i] + vel[i] * dt, params)
    vel_pred[i] = vel_pred[i] + accel[i] * dt
    rho_i = rho[i]
    thermal_pred[i] = cooled_thermal(thermal_pred[i] + thermal_rate[i] * dt, rho_i, dt, params)
    growth = real(1.0) + fmin(fmax(div_v[i] * dt / real(DIM_REAL), -real(H_GROWTH_LIMIT)), real(H_GROWTH_LIMIT))
    h[i] = h[i] * growth
    expansion = growth
    if static(DIM > 1):
        expansion = expansion * growth
    if static(DIM > 2):
        expansion = expansion * growth
    predict_state(i, rho_i / expansion, thermal_pred, grad_h, rho, pressure, c_sound, force_factor, params)


@active
@launch(when="individual_steps")
def close_step(i, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, alpha_visc, div_v, h, c_sound,
               grad_vx, grad_vy, grad_vz, div_v_previous, shock_limiter, v_signal, alpha_cond, laplace_u,
               alpha_visc_ngb, pressure, tick_begin, tick_end, params):
    """The closing half kick of an active particle's step, with its new forces: v and the thermal variable are
    then those of the current time; the dissipation switches are advanced over the step."""
    dt = real(tick_end[i] - tick_begin[i]) * params[P_TICK_TIME]
    closing_kick(i, real(0.5) * dt, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, params)
    advance_switches(i, dt, alpha_visc, div_v, h, c_sound, grad_vx, grad_vy, grad_vz, div_v_previous, shock_limiter,
                     v_signal, alpha_cond, laplace_u, alpha_visc_ngb, rho, pressure, params)
    tick_begin[i] = tick_end[i]


@active
@launch(when="individual_steps")
def open_step(i, vel, accel, thermal, thermal_rate, rho, dt_local, dt_thermal, time_bin, tick_begin, tick_end,
              ngb_bin, ngb_bin_min, limiter_signal, params, iparams):
    """The next step of an active particle: the deepest of its own bin (the first b with Delta / 2^b no longer
    than its time step), the limiter's (at most I_BIN_LIMIT bins shallower than its deepest neighbour; not at
    the interval's first tick, where every particle opens and the wake-up applies the limiter) and the
    clock's (a step starts only where its bin's steps do); then the opening half kick. A step shorter than
    the clock can count is bin TICK_BITS + 1, which stops the run. The step signals its neighbours
    (``limiter_scatter``) only where one of them may now be too long: where its bin deepened, or where a
    neighbour sits more than the limit shallower; at the first tick every step signals."""
    dt_i = dt_local[i]
    if static(USE_THERMAL_TIMESTEP):
        dt_i = fmin(dt_i, dt_thermal[i])
    tick = iparams[I_TICK]
    tick_time = params[P_TICK_TIME]
    b = int(0)
    step = real(real(bin_period(0)) * tick_time)
    while step > dt_i and b <= TICK_BITS:
        step = step * real(0.5)
        b += 1
    if tick > 0:
        b = fmax(b, ngb_bin[i] - iparams[I_BIN_LIMIT])
    period = int(1)
    if b <= TICK_BITS:
        period = bin_period(b)
        while tick % period != 0:
            b += 1
            period = period // 2
    signal = int(0)
    if tick == 0 or b > time_bin[i] or b - iparams[I_BIN_LIMIT] > ngb_bin_min[i]:
        signal = 1
    limiter_signal[i] = signal
    tick_begin[i] = tick
    tick_end[i] = tick + period
    time_bin[i] = b
    half = real(0.5) * real(period) * tick_time
    vel[i] = vel[i] + accel[i] * half
    thermal[i] = cooled_thermal(thermal[i] + thermal_rate[i] * half, rho[i], half, params)


@active
@launch(when="individual_steps")
def close_and_open(i, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, alpha_visc, div_v, h, c_sound,
                   grad_vx, grad_vy, grad_vz, div_v_previous, shock_limiter, v_signal, alpha_cond, laplace_u,
                   alpha_visc_ngb, pressure, dt_local, dt_thermal, time_bin, tick_begin, tick_end, ngb_bin, ngb_bin_min,
                   limiter_signal, params, iparams):
    """``close_step`` then ``open_step``, in one launch (a sub-step inside an interval)."""
    close_step(i, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, alpha_visc, div_v, h, c_sound,
               grad_vx, grad_vy, grad_vz, div_v_previous, shock_limiter, v_signal, alpha_cond, laplace_u,
               alpha_visc_ngb, pressure, tick_begin, tick_end, params)
    open_step(i, vel, accel, thermal, thermal_rate, rho, dt_local, dt_thermal, time_bin, tick_begin, tick_end,
              ngb_bin, ngb_bin_min, limiter_signal, params, iparams)


@active
@launch(when="individual_steps")
def limiter_scatter(i, pos, h, time_bin, limiter_signal, wake_bin, raised, cell_start, cell_end, cell_h_max,
                    params, iparams):
    """The limiter's signal: an active particle gives its new bin to every neighbour (r_ij < max(h_i, h_j)),
    where ``open_step`` found it may matter. An integer maximum: whatever order the threads run in, the
    result is the same. Only a neighbour that ``wake`` may cut short (its bin more than I_BIN_LIMIT
    shallower) and that holds no deeper signal yet is written: the maximum is the same, with few atomics
    (a stale read only lets a write through). Each write counts in ``raised``: how many depends on the
    threads' order, whether there was any does not (the first write to a neighbour always passes), and
    without any the wake-up round would wake nobody."""
    if limiter_signal[i] == 1:
        x_i = pos[i]
        h_i = h[i]
        b_i = time_bin[i]
        shallowest = b_i - iparams[I_BIN_LIMIT]  # a neighbour in a shallower bin than this is woken
        for j in neighbours_symmetric(x_i, h_i):
            if time_bin[j] < shallowest and wake_bin[j] < b_i:
                d = separation(x_i, pos[j], params)
                h_ij = fmax(h_i, h[j])
                if dot(d, d) < h_ij * h_ij:
                    atomic_max(wake_bin, j, b_i)
                    atomic_inc(raised, 0)


@launch(when="individual_steps")
def wake(i, pos, vel, accel, thermal, thermal_rate, time_bin, tick_begin, tick_end, wake_bin, limiter_signal,
         params, iparams):
    """The wake-up (Durier & Dalla Vecchia 2012): a step more than I_BIN_LIMIT bins longer than an active
    neighbour's is cut to end at the first tick of the allowed bin to come; the opening kick over the part
    it will not take is taken back, and the drift made since with that part of the kick. A woken particle
    signals its own neighbours in the next round (``Simulation`` repeats until a round's signals raise
    nobody's), so the limit holds between all neighbours after every sub-step. The signal is cleared."""
    target = wake_bin[i] - iparams[I_BIN_LIMIT]
    wake_bin[i] = 0
    signal = int(0)
    tick = iparams[I_TICK]
    if tick_end[i] > tick and target > time_bin[i]:
        period = bin_period(target)
        next_tick = (tick // period + 1) * period
        if next_tick < tick_end[i]:
            tick_time = params[P_TICK_TIME]
            taken_back = real(0.5) * real(tick_end[i] - next_tick) * tick_time
            drifted = real(tick - tick_begin[i]) * tick_time
            a_i = accel[i]
            vel[i] = vel[i] - a_i * taken_back
            pos[i] = wrap_position(pos[i] - a_i * (taken_back * drifted), params)
            thermal[i] = thermal[i] - thermal_rate[i] * taken_back
            tick_end[i] = next_tick
        time_bin[i] = target  # the step now ends no later than one of this bin would
        signal = 1
    limiter_signal[i] = signal


# ------------------------------------------------------------------------------------------------ the active list
@launch(when="individual_steps")
def count_active(b, tick_end, active_block, iparams):
    """Active particles (their step ends at this tick) in block b of ACTIVE_BLOCK particles."""
    start = b * ACTIVE_BLOCK
    end = fmin(start + ACTIVE_BLOCK, iparams[I_N])
    count = int(0)
    for i in range(start, end):
        if tick_end[i] == iparams[I_TICK]:
            count += 1
    active_block[b] = count


@launch(when="individual_steps")
def scan_active_groups(g, active_block, active_group, iparams):
    """The exclusive scan of the blocks' counts inside one group of ACTIVE_BLOCK blocks; the group's total."""
    start = g * ACTIVE_BLOCK
    active_group[g] = exclusive_scan(active_block, start, fmin(start + ACTIVE_BLOCK, iparams[I_NACTIVE_BLOCKS]))


@launch(when="individual_steps")
def scan_active(k, active_group, iparams):
    """(One thread) the exclusive scan of the groups' totals; the total after the last group."""
    groups = iparams[I_NACTIVE_GROUPS]
    active_group[groups] = exclusive_scan(active_group, 0, groups)


@launch(when="individual_steps")
def list_active(b, tick_end, active_block, active_group, active_list, iparams):
    """Block b writes its active particles' indices from its offset (its own and its group's) on, in particle
    order."""
    start = b * ACTIVE_BLOCK
    end = fmin(start + ACTIVE_BLOCK, iparams[I_N])
    slot = active_block[b] + active_group[b // ACTIVE_BLOCK]
    for i in range(start, end):
        if tick_end[i] == iparams[I_TICK]:
            active_list[slot] = i
            slot += 1
