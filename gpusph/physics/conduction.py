"""Artificial conduction of Price (2008): a thermal-energy diffusion that smooths contact discontinuities."""

from ..source.codegen import shared


@shared
def conduction_pair(alpha_u, u_i, u_j, p_i, p_j, rho_mean, dw_mean):
    """du_i/dt per unit m_j: alpha_u v_sig^u (u_i - u_j) / rho_ij dW_bar/dr with v_sig^u = sqrt(|P_i - P_j| /
    rho_ij); antisymmetric in i, j, so total energy is conserved."""
    v_signal_u = sqrt(fabs(p_i - p_j) / rho_mean)
    return alpha_u * v_signal_u * (u_i - u_j) / rho_mean * dw_mean
