"""The fully conservative entropy formulation of Springel & Hernquist (2002), as Springel's lecture notes state it.

Lagrangian L = sum 1/2 m_i v_i^2 - 1/(gamma - 1) sum m_i A_i rho_i^(gamma - 1) with the constraints
(V_d h_i^d rho_i = M_sph) gives

    dv_i/dt = - sum_j m_j [ f_i P_i / rho_i^2 grad_i W_ij(h_i) + f_j P_j / rho_j^2 grad_i W_ij(h_j) ],
    f_i = [ 1 + h_i / (d rho_i) d rho_i / d h_i ]^-1,

(Springel & Hernquist 2002; d = 3 there, the same derivation in d dimensions gives d). Only viscosity changes
A_i.
"""

from ..source.codegen import shared


@shared
def grad_h_factor(h, rho, drho_dh):
    """f_i of Springel & Hernquist (2002) eq. 8, in DIM dimensions."""
    return real(1.0) / (real(1.0) + h * drho_dh / (real(DIM_REAL) * rho))


@shared
def smoothing_constraint(h, rho, m_sph):
    """The Springel & Hernquist (2002) constraint phi_i = V_d h^d rho_i - M_sph (zero at the solution)."""
    h_inv = real(1.0) / h
    return real(UNIT_BALL_VOLUME_D) * rho / inverse_h_power(h_inv) - m_sph


@shared
def smoothing_constraint_derivative(h, rho, drho_dh):
    """d phi / d h = V_d (d h^(d-1) rho + h^d d rho / d h), >= 0: the Newton-Raphson slope."""
    h_inv = real(1.0) / h
    return real(UNIT_BALL_VOLUME_D) / inverse_h_power(h_inv) * (real(DIM_REAL) * rho * h_inv + drho_dh)
