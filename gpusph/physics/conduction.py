"""Artificial conduction of Price (2008): a thermal-energy diffusion that smooths contact discontinuities, with a
constant coefficient or a per-particle one (``conduction_switch = laplacian``).

The switch gives each particle its own alpha_u,i, raised where the internal energy has a kink (the source
h |laplacian u| / sqrt(u) of Price 2008, eq. 30: large at a contact, small in a smooth flow) and decaying on
the signal-crossing time h / v_sig otherwise, and held below alpha_u,max (1 - max_j alpha_j / alpha_max)
where the viscosity switch has found a shock among the neighbours (SPHENIX's limiter, Borrow et al. 2022), so
that a shock is not smeared by conduction on top of viscosity. The pair term keeps Price's pressure-based
signal velocity sqrt(|P_i - P_j| / rho_ij), which vanishes in a shear flow at uniform pressure; its coefficient
is the pair mean (alpha_u,i + alpha_u,j) / 2, so the pair term stays antisymmetric and energy is conserved."""

from ..source.codegen import shared

CONDUCTION_SWITCHES = ("constant", "laplacian")
FAR_BELOW = 1.0e-30  # keeps 1 / sqrt(u) finite at u = 0


@shared
def conduction_pair(alpha_u, u_i, u_j, p_i, p_j, rho_mean, dw_mean):
    """du_i/dt per unit m_j: alpha_u v_sig^u (u_i - u_j) / rho_ij dW_bar/dr with v_sig^u = sqrt(|P_i - P_j| /
    rho_ij); antisymmetric in i, j, so total energy is conserved."""
    v_signal_u = sqrt(fabs(p_i - p_j) / rho_mean)
    return alpha_u * v_signal_u * (u_i - u_j) / rho_mean * dw_mean


@shared
def laplacian_pair(u_i, u_j, rho_j, dw_mean, r_inv):
    """Brookshaw's (1985) pair term of laplacian u_i = 2 sum_j m_j / rho_j (u_i - u_j) dW/dr / r, per unit m_j."""
    return real(2.0) * (u_i - u_j) / rho_j * dw_mean * r_inv


@shared
def switched_alpha_u(alpha_u, laplacian_u, u, h, v_sig, alpha_visc_max_ngb, dt, params):
    """alpha_u,i over a step dt: d alpha_u/dt = beta h |laplacian u| / sqrt(u) - (alpha_u - alpha_u,min) v_sig / h
    (Price 2008 eq. 30; h the support radius, beta = P_CONDUCTION_BETA), solved exactly with the rates of the
    step, then held within [alpha_u,min, alpha_u,max (1 - max_j alpha_j / alpha_max)] (the limiter in shocks;
    with constant viscosity max_j alpha_j is 0 here)."""
    alpha_min = params[P_ALPHA_U_MIN]
    inv_tau = v_sig / h
    source = params[P_CONDUCTION_BETA] * h * fabs(laplacian_u) / sqrt(fmax(u, real(FAR_BELOW)))
    alpha_eq = alpha_min + source / inv_tau
    alpha_new = alpha_eq + (alpha_u - alpha_eq) * exp(-inv_tau * dt)
    ceiling = params[P_ALPHA_U_MAX] * fmax(real(1.0) - alpha_visc_max_ngb / params[P_ALPHA_MAX], real(0.0))
    return fmax(fmin(alpha_new, ceiling), alpha_min)
