"""Pieces the formulations share: each module binds the ones it is made of under the interface names."""

from ...source.codegen import loop, shared


@loop
def mass_density_end(i, h_i, rho_i, drho_dh, pos, mass, thermal_pred, rho, grad_h, pressure, c_sound, force_factor,
                     cell_start, cell_end, params, iparams):
    """The end of the density pass of a mass-density formulation: f_i (Springel & Hernquist 2002 eq. 8), P_i
    from the module's ``pressure_from_thermal``, c_i, and the module's ``particle_force_factor``."""
    gamma = params[P_GAMMA]
    f_i = grad_h_factor(h_i, rho_i, drho_dh)
    p_i = pressure_from_thermal(thermal_pred[i], rho_i, gamma)
    c_i = sound_speed(p_i, rho_i, gamma)
    rho[i] = rho_i
    grad_h[i] = f_i
    pressure[i] = p_i
    c_sound[i] = c_i
    force_factor[i] = particle_force_factor(f_i, p_i, rho_i)
    return vec3(p_i, c_i, real(0.0))


@loop
def mass_density_predict(i, rho_i, thermal_pred, grad_h, rho, pressure, c_sound, force_factor, params):
    """An inactive particle's state drifted to the current time (individual time steps): the density
    ``rho_i`` predicted from div v, P_i from the predicted thermal variable, c_i and the force factor, with
    f_i kept from its last density pass (as SWIFT's ``hydro_predict_extra``)."""
    gamma = params[P_GAMMA]
    p_i = pressure_from_thermal(thermal_pred[i], rho_i, gamma)
    rho[i] = rho_i
    pressure[i] = p_i
    c_sound[i] = sound_speed(p_i, rho_i, gamma)
    force_factor[i] = particle_force_factor(grad_h[i], p_i, rho_i)


# ---- what particle i brings to every pair's pressure term
@shared
def grad_h_force_factor(grad_h, pressure, rho):
    """f_i P_i / rho_i^2 (Springel & Hernquist 2002)."""
    return grad_h * pressure / (rho * rho)


@shared
def classic_force_factor(grad_h, pressure, rho):
    """P_i / rho_i^2: classic SPH, no grad-h term."""
    return pressure / (rho * rho)


# ---- the symmetrised kernel
@shared
def kernel_average_gradient(r, h_i, h_j, dw_i, dw_j):
    """dW_bar/dr of W_bar = [W(h_i) + W(h_j)] / 2."""
    return real(0.5) * (dw_i + dw_j)


# ---- the pressure part of the pair coefficient
@loop
def grad_h_pressure_pair(i, j, factor_i, factor_j, dw_i, dw_j, dw_mean, mass, thermal_pred, grad_h, params):
    """f_i P_i/rho_i^2 dW(h_i)/dr + f_j P_j/rho_j^2 dW(h_j)/dr (Springel & Hernquist 2002)."""
    return factor_i * dw_i + factor_j * dw_j


@loop
def classic_pressure_pair(i, j, factor_i, factor_j, dw_i, dw_j, dw_mean, mass, thermal_pred, grad_h, params):
    """(P_i/rho_i^2 + P_j/rho_j^2) dW_bar/dr: the classic symmetric form."""
    return (factor_i + factor_j) * dw_mean


# ---- the adiabatic heating of the thermal variable
@shared
def no_pressure_heating(m_w, factor_i, factor_j, dw_i, dw_mean):
    """A is constant in an adiabatic flow: nothing to add."""
    return real(0.0)
