"""The pressure-entropy formulation: the OSPH density of Ritchie & Thomas (2001) / Read et al. (2009).

rho_i = sum_j (A_j/A_i)^(1/gamma) m_j W_ij, with the conservative equations of motion that follow from the
Lagrangian with y_i = sum_j x_j W_ij(h_i), x_j = m_j A_j^(1/gamma) (Hopkins 2013):

    dv_i/dt = -sum_j (x_i x_j / m_i) [y_i^(gamma-2) g_ij grad_i W_ij(h_i) + y_j^(gamma-2) g_ji grad_i W_ij(h_j)],
    g_ij = 1 - q_i m_j / x_j,   q_i = h_i f_i (dy_i/dh_i) / (d rho_i)

(derived with the mass-density constraint on h; it reduces to Springel & Hernquist for equal A). A is the
thermal variable and P_i = y_i^gamma. The arrays then hold: ``rho`` y_i / A_i^(1/gamma), ``grad_h`` the
correction q_i, ``force_factor`` y_i^(gamma - 2).

With individual time steps an inactive particle's y_i is predicted along the flow as its density is; next to
a large entropy contrast y_i is dominated by a hot neighbour's A_j^(1/gamma) W_ij, which that misses (on a 2D
Sedov blast a few particles' predicted P_i are off by tens of percent): run it with the global step there.
"""

from ...source.codegen import loop
from ..eos import entropy_from_internal_energy as thermal_from_internal_energy
from ..eos import entropy_rate_from_heating as thermal_rate_from_heating
from ..eos import internal_energy_from_entropy as internal_energy_from_thermal
from ..eos import pressure_from_entropy as pressure_from_thermal
from .common import kernel_average_gradient as mean_kernel_gradient
from .common import no_pressure_heating as pressure_heating

NAME = "pressure-entropy"
THERMAL = "entropy"
DESCRIPTION = ("pressure-entropy (Ritchie & Thomas 2001, Read et al. 2009; Hopkins 2013 equations of motion): "
               "A evolved, P = (sum_j m_j A_j^(1/gamma) W_ij)^gamma")


@loop
def entropy_weighted_sums(i, h_i, pos, mass, thermal_pred, cell_start, cell_end, params, iparams):
    """y_i = sum_j m_j A_j^(1/gamma) W(r_ij, h_i) and dy_i/dh_i."""
    shape_sum = real(0.0)
    h_shape_sum = real(0.0)
    x_i = pos[i]
    h2 = h_i * h_i
    h_inv = real(1.0) / h_i
    inv_gamma = real(1.0) / params[P_GAMMA]
    for j in neighbours(x_i, h_i):
        d = separation(x_i, pos[j], params)
        r2 = dot(d, d)
        if r2 < h2:
            u = sqrt(r2) * h_inv
            weight = mass[j] * pow(thermal_pred[j], inv_gamma)
            shape_sum += weight * kernel_w(u)
            h_shape_sum += weight * h_derivative_shape(u)
    norm = kernel_norm(h_inv)
    return vec3(norm * shape_sum, -norm * h_inv * h_shape_sum, real(0.0))


@loop
def end_density(i, h_i, rho_i, drho_dh, pos, mass, thermal_pred, rho, grad_h, pressure, c_sound, force_factor,
                cell_start, cell_end, params, iparams):
    """y_i and its h-derivative by a second walk at the converged h_i (set by the mass density)."""
    gamma = params[P_GAMMA]
    f_i = grad_h_factor(h_i, rho_i, drho_dh)
    weighted = entropy_weighted_sums(i, h_i, pos, mass, thermal_pred, cell_start, cell_end, params, iparams)
    y_i = weighted[0]
    rho_tilde = y_i / pow(thermal_pred[i], real(1.0) / gamma)
    p_i = pow(y_i, gamma)
    c_i = sound_speed(p_i, rho_tilde, gamma)
    rho[i] = rho_tilde
    pressure[i] = p_i
    c_sound[i] = c_i
    grad_h[i] = h_i * f_i * weighted[1] / (real(DIM_REAL) * rho_i)
    force_factor[i] = pow(y_i, gamma - real(2.0))
    return vec3(p_i, c_i, real(0.0))


@loop
def pressure_pair(i, j, factor_i, factor_j, dw_i, dw_j, dw_mean, mass, thermal_pred, grad_h, params):
    """(x_i x_j / (m_i m_j)) [y_i^(gamma-2) g_ij dW(h_i)/dr + y_j^(gamma-2) g_ji dW(h_j)/dr]: symmetric in i, j."""
    inv_gamma = real(1.0) / params[P_GAMMA]
    m_i = mass[i]
    m_j = mass[j]
    weight_i = m_i * pow(thermal_pred[i], inv_gamma)
    weight_j = m_j * pow(thermal_pred[j], inv_gamma)
    g_ij = real(1.0) - grad_h[i] * m_j / weight_j
    g_ji = real(1.0) - grad_h[j] * m_i / weight_i
    return weight_i * weight_j / (m_i * m_j) * (factor_i * g_ij * dw_i + factor_j * g_ji * dw_j)


@loop
def predict_state(i, rho_i, thermal_pred, grad_h, rho, pressure, c_sound, force_factor, params):
    """An inactive particle drifted to the current time: y_i predicted along the flow as the density is
    (``rho_i`` / rho_i before: y_i = P_i^(1/gamma) is a weighted density), P_i = y_i^gamma, whatever its own A
    did since (it enters only through rho~_i = y_i / A_i^(1/gamma)), c_i and y_i^(gamma-2); q_i kept."""
    gamma = params[P_GAMMA]
    y_i = pow(pressure[i], real(1.0) / gamma) * (rho_i / rho[i])
    rho_tilde = y_i / pow(thermal_pred[i], real(1.0) / gamma)
    p_i = pow(y_i, gamma)
    rho[i] = rho_tilde
    pressure[i] = p_i
    c_sound[i] = sound_speed(p_i, rho_tilde, gamma)
    force_factor[i] = pow(y_i, gamma - real(2.0))
