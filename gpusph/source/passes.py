"""The two passes of a step, and the neighbour-search diagnostics, as shared loop bodies.

Both passes are gathers (SWIFT's "nonsym" interactions): particle i visits its neighbours and writes only
its own outputs, so there are no atomics and every run is deterministic. Each reads like a scheme of SWIFT's
hydro: per-particle set-up, the pair contribution inside ``for j in neighbours(x_i, radius):``, the
per-particle end. The formulation's own part is bound by name (``end_density``, ``pressure_pair``,
``pressure_heating``, ``thermal_rate_from_heating``: see ``gpusph.physics.formulations``).
"""

from .codegen import active, launch, loop
from .lanes import lanes

# Non-dyadic float constants are named: the compilers bind module floats at float64 (a Warp literal is float32).
H_EXPANSION = 1.26  # the h iteration's step up (2^(1/3)) while no upper bracket is known


# ------------------------------------------------------------------------------------------------ density
@loop
def density_sums(i, h_i, pos, mass, cell_start, cell_end, params, iparams):
    """rho_i(h_i) = sum_j m_j W(r_ij, h_i) and d rho_i / d h_i, gathered over the grid.
    The kernel's normalisation sigma_d / h_i^d is common to every term and applied once, after the sum."""
    shape_sum = real(0.0)
    h_shape_sum = real(0.0)
    x_i = pos[i]
    h2 = h_i * h_i
    h_inv = real(1.0) / h_i
    for j in neighbours(x_i, h_i):
        d = separation(x_i, pos[j], params)
        r2 = dot(d, d)
        if r2 < h2:
            u = sqrt(r2) * h_inv
            m_j = mass[j]
            shape_sum += m_j * kernel_w(u)
            h_shape_sum += m_j * h_derivative_shape(u)
    norm = kernel_norm(h_inv)
    return vec3(norm * shape_sum, -norm * h_inv * h_shape_sum, real(0.0))


@loop
def velocity_gradient_sums(i, h_i, pos, vel_pred, mass, cell_start, cell_end, params, iparams):
    """rho_i div v_i = sum_j m_j (v_j - v_i) . grad_i W_ij (the pairwise form) and |rho_i curl v_i|."""
    div = real(0.0)
    curl = vec3(real(0.0), real(0.0), real(0.0))
    x_i = pos[i]
    v_i = vel_pred[i]
    h2 = h_i * h_i
    for j in neighbours(x_i, h_i):
        d = separation(x_i, pos[j], params)
        r2 = dot(d, d)
        if r2 < h2 and r2 > real(0.0):
            r = sqrt(r2)
            grad_w = d * (kernel_gradient_magnitude(r, h_i) / r)
            dv = (vel_pred[j] - v_i) * mass[j]
            div += dot(dv, grad_w)
            curl = curl + cross(grad_w, dv)
    return vec3(div, sqrt(dot(curl, curl)), real(0.0))


@loop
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
    for j in neighbours(x_i, h_i):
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


@active
@launch
def density_pass(i, pos, vel_pred, mass, thermal_pred, h, rho, grad_h, pressure, c_sound, force_factor, balsara,
                 grad_vx, grad_vy, grad_vz, status, cell_start, cell_end, params, iparams):
    """Pass 1: solve the Springel & Hernquist (2002) constraint V_d h^d rho = M_sph for h_i (Newton-Raphson
    kept inside a bisection bracket), then the formulation's end of the pass (rho_i, f_i, P_i, c_i, ...) and,
    where on, the Balsara factor and the velocity gradient (of the viscosity's reconstruction and the Cullen &
    Dehnen switch)."""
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
    h[i] = h_i
    p_c = end_density(i, h_i, rho_i, drho_dh, pos, mass, thermal_pred, rho, grad_h, pressure, c_sound,
                      force_factor, cell_start, cell_end, params, iparams)
    if not (p_c[0] >= real(0.0)):  # written so that NaN is caught too
        state = STATUS_BAD_PRESSURE
    status[i] = state + STATUS_ITERATION * loops_done
    if static(USE_BALSARA):
        gradients = velocity_gradient_sums(i, h_i, pos, vel_pred, mass, cell_start, cell_end, params, iparams)
        balsara[i] = balsara_switch(gradients[0] / rho_i, gradients[1] / rho_i, p_c[1], h_i)
    if static(USE_VELOCITY_GRADIENT):
        velocity_gradient_rows(i, h_i, rho_i, pos, vel_pred, mass, grad_vx, grad_vy, grad_vz, cell_start, cell_end,
                               params, iparams)


# ------------------------------------------------------------------------------------------------ force
@lanes
@active
@launch
def force_pass(i, pos, vel_pred, mass, thermal_pred, h, rho, grad_h, pressure, c_sound, force_factor, balsara,
               alpha_visc, grad_vx, grad_vy, grad_vz, accel, thermal_rate, dt_local, dt_thermal, div_v, shock_limiter,
               v_signal, alpha_cond, laplace_u, alpha_visc_ngb, time_bin, ngb_bin, ngb_bin_min, cell_start, cell_end,
               cell_h_max, params, iparams):
    """Pass 2: the formulation's accelerations with the Monaghan (1997) signal-velocity viscosity, the thermal
    variable's rate and the Courant time step, over all j with r_ij < max(h_i, h_j). Every pair term is the
    same floating-point expression seen from i and from j, so the sum of m_i a_i vanishes to round-off. The
    velocity divergence rho_i div v_i = -sum_j m_j w_ij dW_ij(h_i)/dr comes for free (it predicts h); with
    individual time steps, so do the deepest and the shallowest bin among the neighbours (the limiter's); with
    the Cullen & Dehnen (2010) switch, its shear limiter and signal velocity; with the conduction switch,
    laplacian u and the neighbours' largest alpha."""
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
    gx_i = vec3(real(0.0), real(0.0), real(0.0))
    gy_i = vec3(real(0.0), real(0.0), real(0.0))
    gz_i = vec3(real(0.0), real(0.0), real(0.0))
    if static(USE_VELOCITY_GRADIENT):
        gx_i = grad_vx[i]
        gy_i = grad_vy[i]
        gz_i = grad_vz[i]
    acc = vec3(real(0.0), real(0.0), real(0.0))
    heating = real(0.0)
    divergence = real(0.0)
    v_signal_max = real(c_i + c_i)
    search = fmax(h_i, params[P_H_MAX])  # every j with r_ij < max(h_i, h_j) lies within this
    search2 = search * search
    h_inv_i = real(1.0) / h_i
    gradient_norm_i = kernel_norm(h_inv_i) * h_inv_i  # dW/dr(r, h_i) = this * w'(r / h_i)
    deepest = int(0)
    shallowest = int(TICK_BITS + 1)
    compressed = real(0.0)  # Cullen & Dehnen's rho_i R_i = sum_j sign(div v_j) m_j W_ij, i itself included
    v_signal_i = real(c_i)
    laplace = real(0.0)
    alpha_cond_i = real(0.0)
    visc_ngb = real(alpha_visc_i)
    if static(USE_CONDUCTION_SWITCH):
        alpha_cond_i = alpha_cond[i]
    if static(USE_CULLEN_DEHNEN):
        compressed = divergence_sign(gradient_trace(gx_i, gy_i, gz_i)) * mass[i] * kernel_w(real(0.0))
    for j in neighbours_symmetric(x_i, h_i):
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
            pair = pressure_pair(i, j, factor_i, factor_j, dw_i, dw_j, dw_mean, mass, thermal_pred, grad_h, params)
            c_j = c_sound[j]
            w_ij = dot(v_i - vel_pred[j], d) * r_inv
            m_j = mass[j]
            divergence -= m_j * w_ij * dw_i
            v_signal_max = fmax(v_signal_max, signal_velocity(c_i, c_j, w_ij))
            heating += pressure_heating(m_j * w_ij, factor_i, factor_j, dw_i, dw_mean)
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
                alpha_u_ij = params[P_ALPHA_U]
                if static(USE_CONDUCTION_SWITCH):
                    alpha_u_ij = real(0.5) * (alpha_cond_i + alpha_cond[j])
                    laplace += m_j * laplacian_pair(p_i / ((gamma - real(1.0)) * rho_i),
                                                    p_j / ((gamma - real(1.0)) * rho_j), rho_j, dw_mean, r_inv)
                    if static(USE_ALPHA_SWITCH):
                        visc_ngb = fmax(visc_ngb, alpha_visc[j])
                heating += m_j * conduction_pair(alpha_u_ij, p_i / ((gamma - real(1.0)) * rho_i),
                                                 p_j / ((gamma - real(1.0)) * rho_j), p_i, p_j,
                                                 real(0.5) * (rho_i + rho_j), dw_mean)
            acc = acc - d * (m_j * pair * r_inv)
            if static(USE_SIGNAL_VELOCITY):
                v_signal_i = fmax(v_signal_i, real(0.5) * (c_i + c_j) - fmin(w_ij, real(0.0)))
            if static(USE_CULLEN_DEHNEN):
                if r2 < h_i * h_i:
                    div_j = gradient_trace(grad_vx[j], grad_vy[j], grad_vz[j])
                    compressed += divergence_sign(div_j) * m_j * kernel_w(r * h_inv_i)
            if static(USE_INDIVIDUAL_STEPS):
                deepest = fmax(deepest, time_bin[j])
                shallowest = fmin(shallowest, time_bin[j])
    accel[i] = acc
    if static(USE_INDIVIDUAL_STEPS):
        ngb_bin[i] = deepest
        ngb_bin_min[i] = shallowest
    rate_i = thermal_rate_from_heating(heating, rho_i, gamma)
    thermal_rate[i] = rate_i
    dt_local[i] = real(2.0) * params[P_COURANT] * h_i / v_signal_max
    if static(USE_THERMAL_TIMESTEP):
        dt_thermal[i] = thermal_timestep(thermal_pred[i], rate_i, params[P_THERMAL_COURANT])
    div_v[i] = divergence / rho_i
    if static(USE_CULLEN_DEHNEN):
        shock_limiter[i] = shear_limiter(gradient_trace(gx_i, gy_i, gz_i), shear_squared(gx_i, gy_i, gz_i),
                                         kernel_norm(h_inv_i) * compressed / rho_i)
    if static(USE_SIGNAL_VELOCITY):
        v_signal[i] = v_signal_i
    if static(USE_CONDUCTION_SWITCH):
        laplace_u[i] = laplace
        alpha_visc_ngb[i] = visc_ngb


# ------------------------------------------------------------------------------------------------ diagnostics
@launch(eager=False)
def neighbour_count(i, pos, h, counts, cell_start, cell_end, cell_h_max, params, iparams):
    """Diagnostics of the neighbour search at the current h: neighbours within h_i (density pass), within
    max(h_i, h_j) (force pass), and candidates visited; i itself counts in the first only."""
    x_i = pos[i]
    h_i = h[i]
    n_density = int(0)
    n_force = int(0)
    n_candidates = int(0)
    for j in neighbours_symmetric(x_i, h_i):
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
