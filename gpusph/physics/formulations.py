"""The SPH formulations that the seed compares, as pair formulas selected at compile time (``FORMULATION``).

    entropy        Springel & Hernquist (2002): thermal variable A, grad-h terms, fully conservative (default)
    energy         the same Lagrangian derivation with u integrated: du_i/dt = f_i P_i/rho_i^2 sum_j m_j
                   v_ij . grad_i W_ij(h_i)  (conserves energy; entropy only up to the h iteration)
    energy-hbar    classic SPH, no grad-h: dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W(r_ij, hbar),
                   hbar = (h_i + h_j)/2, du_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) v_ij . grad_i W
    energy-wbar    the same with the kernel average W_bar = [W(h_i) + W(h_j)]/2
    geometric      the seed's sqrt(P_i P_j)/(rho_i rho_j) symmetrisation of the pressure term (with W_bar)
    pressure-entropy  the seed's OSPH density of Ritchie & Thomas (2001) / Read et al. (2009),
                   rho_i = sum_j (A_j/A_i)^(1/gamma) m_j W_ij, with the conservative equations of motion that
                   follow from the Lagrangian with y_i = sum_j x_j W_ij(h_i), x_j = m_j A_j^(1/gamma)
                   (Hopkins 2013): dv_i/dt = -sum_j (x_i x_j / m_i) [y_i^(gamma-2) g_ij grad_i W_ij(h_i)
                   + y_j^(gamma-2) g_ji grad_i W_ij(h_j)], g_ij = 1 - q_i m_j / x_j, q_i = h_i f_i
                   (dy_i/dh_i) / (d rho_i) (our derivation with the mass-density constraint; it reduces to
                   Springel & Hernquist for equal A). A is the thermal variable; P_i = y_i^gamma.

Every pair term is written as a scalar "pair" coefficient of r_ij / r (acceleration) and of w_ij (heating),
each symmetric in i and j, so momentum is conserved to round-off in every formulation. The thermal variable
is A for ``entropy`` and u for the others; the equation of state below converts.
"""

from ..backends.codegen import shared

FORMULATIONS = ("entropy", "energy", "energy-hbar", "energy-wbar", "geometric", "pressure-entropy")
ENTROPY = 0
ENERGY = 1
ENERGY_HBAR = 2
ENERGY_WBAR = 3
GEOMETRIC = 4
PRESSURE_ENTROPY = 5


@shared()
def pressure_from_thermal(thermal, rho, gamma):
    """P from the thermal variable: A rho^gamma (entropy) or (gamma - 1) rho u (energy formulations)."""
    result = real(0.0)
    if static(FORMULATION == ENTROPY or FORMULATION == PRESSURE_ENTROPY):
        result = thermal * pow(rho, gamma)
    else:
        result = (gamma - real(1.0)) * rho * thermal
    return result


@shared()
def internal_energy_from_thermal(thermal, rho, gamma):
    result = thermal
    if static(FORMULATION == ENTROPY or FORMULATION == PRESSURE_ENTROPY):
        result = thermal * pow(rho, gamma - real(1.0)) / (gamma - real(1.0))
    return result


@shared()
def thermal_rate_from_heating(heating, rho, gamma):
    """d(thermal)/dt from a heating rate du/dt: (gamma - 1)/rho^(gamma - 1) du/dt for A, du/dt for u."""
    result = heating
    if static(FORMULATION == ENTROPY or FORMULATION == PRESSURE_ENTROPY):
        result = (gamma - real(1.0)) / pow(rho, gamma - real(1.0)) * heating
    return result


@shared()
def particle_force_factor(grad_h, pressure, rho):
    """What particle i contributes to every pair's pressure term: f_i P_i / rho_i^2 (grad-h formulations),
    P_i / rho_i^2 (classic) or sqrt(P_i) / rho_i (geometric)."""
    result = real(0.0)
    if static(FORMULATION == ENTROPY or FORMULATION == ENERGY):
        result = grad_h * pressure / (rho * rho)
    elif static(FORMULATION == GEOMETRIC):
        result = sqrt(pressure) / rho
    else:
        result = pressure / (rho * rho)
    return result


@shared()
def mean_kernel_gradient(r, h_i, h_j, dw_i, dw_j):
    """dW_bar/dr of the symmetrised kernel: W(r, (h_i + h_j)/2) for energy-hbar, else [W(h_i) + W(h_j)]/2."""
    result = real(0.5) * (dw_i + dw_j)
    if static(FORMULATION == ENERGY_HBAR):
        result = kernel_gradient_magnitude(r, real(0.5) * (h_i + h_j))
    return result


@shared()
def pressure_pair(factor_i, factor_j, dw_i, dw_j, dw_mean):
    """The pressure part of the pair coefficient: a_i += -m_j pair r_ij / r."""
    result = real(0.0)
    if static(FORMULATION == ENTROPY or FORMULATION == ENERGY):
        result = factor_i * dw_i + factor_j * dw_j
    elif static(FORMULATION == GEOMETRIC):
        result = real(2.0) * factor_i * factor_j * dw_mean
    else:
        result = (factor_i + factor_j) * dw_mean
    return result


@shared()
def pressure_heating_pair(factor_i, factor_j, dw_i, dw_mean):
    """The adiabatic du_i/dt per unit m_j w_ij of the energy formulations (zero for entropy: A is constant)."""
    result = real(0.0)
    if static(FORMULATION == ENERGY):
        result = factor_i * dw_i
    elif static(FORMULATION == GEOMETRIC):
        result = factor_i * factor_j * dw_mean
    elif static(FORMULATION == ENERGY_HBAR or FORMULATION == ENERGY_WBAR):
        result = real(0.5) * (factor_i + factor_j) * dw_mean
    return result


@shared()
def conduction_pair(alpha_u, u_i, u_j, p_i, p_j, rho_mean, dw_mean):
    """Price (2008) artificial conduction, du_i/dt per unit m_j: alpha_u v_sig^u (u_i - u_j) / rho_ij dW_bar/dr
    with v_sig^u = sqrt(|P_i - P_j| / rho_ij); antisymmetric in i, j, so total energy is conserved."""
    v_signal_u = sqrt(fabs(p_i - p_j) / rho_mean)
    return alpha_u * v_signal_u * (u_i - u_j) / rho_mean * dw_mean


@shared()
def pressure_entropy_pair(weight_i, weight_j, m_i, m_j, factor_i, factor_j, correction_i, correction_j, dw_i, dw_j):
    """The pressure-entropy pair coefficient (see the module docstring): factor = y^(gamma - 2), weight = x,
    correction = q; symmetric in i and j."""
    g_ij = real(1.0) - correction_i * m_j / weight_j
    g_ji = real(1.0) - correction_j * m_i / weight_i
    return weight_i * weight_j / (m_i * m_j) * (factor_i * g_ij * dw_i + factor_j * g_ji * dw_j)
