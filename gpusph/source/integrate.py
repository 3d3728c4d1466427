"""The kick-drift-kick leapfrog (GADGET-2) and the per-particle viscosity switch, as shared loop bodies."""

from .codegen import launch, loop

# Non-dyadic float constants are named: the compilers bind module floats at float64 (a Warp literal is float32).
H_GROWTH_LIMIT = 0.3  # the largest relative change of the predicted h in one step


@launch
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


@launch
def kick(i, vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, params):
    """Leapfrog (KDK): closing half kick with the new forces; the state is synchronised afterwards."""
    closing_kick(i, params[P_HALF_DT], vel, vel_pred, accel, thermal, thermal_pred, thermal_rate, rho, params)


@launch
def alpha_switch(i, alpha_visc, div_v, h, c_sound, params):
    """Advance each particle's viscosity coefficient over the step (Morris & Monaghan 1997)."""
    alpha_visc[i] = switched_alpha(alpha_visc[i], div_v[i], h[i], c_sound[i], params[P_DT], params)
