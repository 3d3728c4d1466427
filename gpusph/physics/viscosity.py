"""The Monaghan (1997) signal-velocity artificial viscosity (as in GADGET-2 and Springel's lecture notes), the
Balsara switch, and two per-particle viscosity coefficients: Morris & Monaghan (1997) and Cullen & Dehnen (2010).

    Pi_ij = -(alpha / 2) (c_i + c_j - 3 w_ij) w_ij / rho_ij    if v_ij . r_ij < 0, else 0,
    v_sig_ij = c_i + c_j - 3 w_ij,   w_ij = v_ij . r_ij / |r_ij|,   rho_ij = (rho_i + rho_j) / 2,

with the acceleration -sum_j m_j Pi_ij grad_i W_bar_ij and the entropy production
dA_i/dt = 1/2 (gamma - 1) / rho_i^(gamma - 1) sum_j m_j Pi_ij v_ij . grad_i W_bar_ij.
"""

from ..source.codegen import shared

VISCOSITY_SWITCHES = ("constant", "morris-monaghan", "cullen-dehnen")
# the switch's own alpha_min and decay constant l where the run does not set them: Morris & Monaghan's 0.1 and
# tau = h / (0.2 c); Cullen & Dehnen's alpha_min = 0 and tau = h / (2 x 0.05 v_sig) (their eq. 14, l = 0.05)
SWITCH_DEFAULTS = {"constant": {"alpha_min": 0.1, "alpha_decay": 0.2},
                   "morris-monaghan": {"alpha_min": 0.1, "alpha_decay": 0.2},
                   "cullen-dehnen": {"alpha_min": 0.0, "alpha_decay": 0.1}}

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


@shared
def divergence_sign(div_v):
    """sign(div v): -1 where the flow converges, 1 where it diverges, 0 at rest."""
    s = real(0.0)
    if div_v > real(0.0):
        s = real(1.0)
    if div_v < real(0.0):
        s = real(-1.0)
    return s


@shared
def shear_limiter(div_v, shear2, r_i):
    """xi_i of Cullen & Dehnen (2010, eq. 18): q^2 / (q^2 + tr(S S^T)) with q = 2 (1 - R_i)^4 div v_i, S the
    traceless symmetric part of the velocity gradient and R_i = sum_j sign(div v_j) m_j W_ij / rho_i (-1 where
    every neighbour is compressed, as in a shock front). Near 1 in a shock, near 0 in a shear flow; 1 where the
    gas is at rest (no shear to protect)."""
    weight = real(1.0) - r_i
    weight = weight * weight
    q = real(2.0) * weight * weight * div_v
    q2 = q * q
    xi = real(1.0)
    if q2 + shear2 > real(0.0):
        xi = q2 / (q2 + shear2)
    return xi


@shared
def cullen_dehnen_alpha(alpha, div_now, div_before, xi, h, v_sig, dt, params):
    """alpha_i over one step of Cullen & Dehnen (2010, eq. 13-14). The shock indicator is the rate at which the
    flow starts to converge, A_i = xi_i max(-d(div v_i)/dt, 0), taken as the change of div v over the step (as
    SPHENIX, Borrow et al. 2022, does): it fires where a shock is about to arrive, before div v itself is
    large. alpha_loc = alpha_max h^2 A / (v_sig^2 + h^2 A) (h the support radius, v_sig,i = max_j
    [(c_i + c_j)/2 - min(w_ij, 0)]), at least alpha_min. alpha jumps up to alpha_loc at once and decays towards
    it with tau = h / (l v_sig), l = alpha_decay, solved exactly over the step."""
    alpha_min = params[P_ALPHA_MIN]
    rate = (div_now - div_before) / dt
    indicator = xi * fmax(-rate, real(0.0)) * h * h
    alpha_loc = fmax(params[P_ALPHA_MAX] * indicator / (v_sig * v_sig + indicator), alpha_min)
    new_alpha = alpha_loc
    if alpha > alpha_loc:
        new_alpha = alpha_loc + (alpha - alpha_loc) * exp(-params[P_ALPHA_DECAY] * v_sig * dt / h)
    return new_alpha


@shared
def shear_squared(row_x, row_y, row_z):
    """tr(S S^T) of the traceless symmetric part S = (G + G^T)/2 - (div v / d) I of the velocity gradient G
    (rows row_x, row_y, row_z; the rows and columns of unused dimensions are zero)."""
    trace = gradient_trace(row_x, row_y, row_z) / real(DIM_REAL)
    s_xx = row_x[0] - trace
    s_yy = real(0.0)
    if static(DIM > 1):
        s_yy = row_y[1] - trace
    s_zz = real(0.0)
    if static(DIM > 2):
        s_zz = row_z[2] - trace
    s_xy = real(0.5) * (row_x[1] + row_y[0])
    s_xz = real(0.5) * (row_x[2] + row_z[0])
    s_yz = real(0.5) * (row_y[2] + row_z[1])
    off = s_xy * s_xy + s_xz * s_xz + s_yz * s_yz
    return s_xx * s_xx + s_yy * s_yy + s_zz * s_zz + real(2.0) * off
