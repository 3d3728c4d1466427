"""The Monaghan (1997) signal-velocity artificial viscosity (as in GADGET-2 and Springel's lecture notes) and the
Balsara switch.

    Pi_ij = -(alpha / 2) (c_i + c_j - 3 w_ij) w_ij / rho_ij    if v_ij . r_ij < 0, else 0,
    v_sig_ij = c_i + c_j - 3 w_ij,   w_ij = v_ij . r_ij / |r_ij|,   rho_ij = (rho_i + rho_j) / 2,

with the acceleration -sum_j m_j Pi_ij grad_i W_bar_ij and the entropy production
dA_i/dt = 1/2 (gamma - 1) / rho_i^(gamma - 1) sum_j m_j Pi_ij v_ij . grad_i W_bar_ij.
"""

from ..source.codegen import shared

VISCOSITY_SWITCHES = ("constant", "morris-monaghan")

BALSARA_EPSILON = 1.0e-4  # the 1e-4 c / h of Balsara (1995) that keeps the switch finite


@shared
def signal_velocity(c_i, c_j, w_ij):
    """v_sig = c_i + c_j - 3 w_ij for approaching pairs, c_i + c_j otherwise (GADGET-2, Springel 2005 eq. 13)."""
    return c_i + c_j - real(3.0) * fmin(w_ij, real(0.0))


@shared
def viscous_pi(alpha_ij, c_i, c_j, w_ij, rho_mean):
    """Pi_ij of the Monaghan (1997) signal-velocity viscosity; zero unless the pair approaches (w_ij < 0)."""
    pi_ij = real(0.0)
    if w_ij < real(0.0):
        pi_ij = real(-0.5) * alpha_ij * (c_i + c_j - real(3.0) * w_ij) * w_ij / rho_mean
    return pi_ij


@shared
def balsara_switch(div_v, curl_v, c, h):
    """f = |div v| / (|div v| + |curl v| + 1e-4 c / h) (Balsara 1995), suppresses viscosity in shear flows."""
    abs_div = fabs(div_v)
    return abs_div / (abs_div + curl_v + real(BALSARA_EPSILON) * c / h)


@shared
def switched_alpha(alpha, div_v, h, c, dt, params):
    """Time-dependent viscosity of Morris & Monaghan (1997): d alpha/dt = -(alpha - alpha_min)/tau + S with
    tau = h / (l c) (h the support radius, l = P_ALPHA_DECAY) and the shock source S = max(-div v, 0)
    (alpha_max - alpha). Over one step the rates are constant, so the ODE is solved exactly: alpha relaxes to
    alpha_eq = (alpha_min / tau + S' alpha_max) / (1 / tau + S') with rate 1/tau + S', S' = max(-div v, 0);
    it stays within [alpha_min, alpha_max] at any time step."""
    alpha_min = params[P_ALPHA_MIN]
    alpha_max = params[P_ALPHA_MAX]
    inv_tau = params[P_ALPHA_DECAY] * c / h
    source = fmax(-div_v, real(0.0))
    rate = inv_tau + source
    alpha_eq = (alpha_min * inv_tau + source * alpha_max) / rate
    return alpha_eq + (alpha - alpha_eq) * exp(-rate * dt)
