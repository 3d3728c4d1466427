"""The kick-drift-kick leapfrog (GADGET-2) and the per-particle viscosity switch, as shared loop bodies."""

from .codegen import launch, loop

# Non-dyadic float constants are named: the compilers bind module floats at float64 (a Warp literal is float32).
H_GROWTH_LIMIT = 0.3  # the largest relative change of the predicted h in one step


@launch(when="global_steps")
def kick_drift(i, pos, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, h, div_v, rho, params):
    """Leapfrog (KDK): half kick, full drift, and the predicted v and thermal variable at the end of the step
    that the passes use (as GADGET-2 predicts them with the old accelerations). The first guess of the h
    iteration follows the constraint h^d rho = const along the flow: dh/dt = h div v / d (as GADGET-2)."""
    growth = div_v[i] * params[P_DT] / real(DIM_REAL)
    h[i] = h[i] * (real(1.0) + fmin(fmax(growth, -real(H_GROWTH_LIMIT)), real(H_GROWTH_LIMIT)))
    half = params[P_HALF_DT]
    a_i = accel[i]
    v_half = vel[i] + a_i * half
    vel[i] = v_half
    rho_i = rho[i]
    thermal_half = cooled_thermal(thermal[i] + thermal_rate[i] * half, rho_i, half, params)
    thermal[i] = thermal_half
    pos[i] = wrap_position(pos[i] + v_half * params[P_DT], params)
    vel_pred[i] = v_half + a_i * half
    thermal_pred[i] = cooled_thermal(thermal_half + thermal_rate[i] * half, rho_i, half, params)


@loop
def closing_kick(i, half, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, params):
    """The closing half kick with the new forces over ``half``: v and the thermal variable are synchronised."""
    v_new = vel[i] + accel[i] * half
    vel[i] = v_new
    vel_pred[i] = v_new
    thermal_new = cooled_thermal(thermal[i] + thermal_rate[i] * half, rho[i], half, params)
    thermal[i] = thermal_new
    thermal_pred[i] = thermal_new


@launch(when="global_steps")
def kick(i, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, params):
    """Leapfrog (KDK): closing half kick with the new forces; the state is synchronised afterwards."""
    closing_kick(i, params[P_HALF_DT], vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, params)


@loop
def advance_switches(i, dt, alpha_visc, div_v, h, c_sound, grad_vx, grad_vy, grad_vz, div_v_previous, shock_limiter,
                     v_signal, alpha_cond, laplace_u, alpha_visc_ngb, rho, pressure, params):
    """Advance particle i's dissipation coefficients over its step dt. Viscosity: Cullen & Dehnen (2010) from
    the change of the velocity gradient's trace over the step, or Morris & Monaghan (1997) from the SPH
    div v. Conduction: Price's (2008) laplacian-u switch with the shock limiter (``physics.conduction``)."""
    if static(USE_ALPHA_SWITCH):
        if static(USE_CULLEN_DEHNEN):
            div_now = gradient_trace(grad_vx[i], grad_vy[i], grad_vz[i])
            alpha_visc[i] = cullen_dehnen_alpha(alpha_visc[i], div_now, div_v_previous[i], shock_limiter[i], h[i],
                                                v_signal[i], dt, params)
            div_v_previous[i] = div_now
        else:
            alpha_visc[i] = switched_alpha(alpha_visc[i], div_v[i], h[i], c_sound[i], dt, params)
    if static(USE_CONDUCTION_SWITCH):
        u_i = pressure[i] / ((params[P_GAMMA] - real(1.0)) * rho[i])
        alpha_cond[i] = switched_alpha_u(alpha_cond[i], laplace_u[i], u_i, h[i], v_signal[i], alpha_visc_ngb[i], dt,
                                         params)


@launch(when="uses_switches")
def dissipation_switches(i, alpha_visc, div_v, h, c_sound, grad_vx, grad_vy, grad_vz, div_v_previous, shock_limiter,
                         v_signal, alpha_cond, laplace_u, alpha_visc_ngb, rho, pressure, params):
    """Advance each particle's dissipation coefficients over the step."""
    advance_switches(i, params[P_DT], alpha_visc, div_v, h, c_sound, grad_vx, grad_vy, grad_vz, div_v_previous,
                     shock_limiter, v_signal, alpha_cond, laplace_u, alpha_visc_ngb, rho, pressure, params)


@launch(when="uses_cullen_dehnen")
def alpha_switch_start(i, grad_vx, grad_vy, grad_vz, div_v_previous):
    """Cullen & Dehnen (2010): the first step's change of div v is measured from the initial conditions'."""
    div_v_previous[i] = gradient_trace(grad_vx[i], grad_vy[i], grad_vz[i])
