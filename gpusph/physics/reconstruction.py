"""Slope-limited reconstruction of the velocity jump that the artificial viscosity sees.

The Monaghan (1997) signal-velocity viscosity acts on every approaching pair, with a strength set by the raw
velocity difference w_ij = v_ij . r_ij / |r_ij|. In a smooth compression (a converging inflow, say)
w_ij ~ h |grad v| is not zero, so the viscosity heats gas that no shock has reached; the heat scales as h,
which makes an otherwise second-order scheme first order. In Noh's implosion the pre-heated, decelerated
inflow is what keeps the 3D post-shock density far below 64.

The remedy of finite-volume schemes, carried to SPH by Christensen (1990), Frontiere, Raskin & Owen (2017,
CRKSPH) and Rosswog (2020, MAGMA2, eq. 27-31): extrapolate each velocity linearly from its particle to the
midpoint of the pair and give the viscosity the jump that is left there,

    v_ij^rec = v_ij - Phi_ij (G_i + G_j) r_ij / 2,        G = grad v (the 3x3 velocity gradient),

which vanishes for any linear flow and stays the full jump at a discontinuity, where the slope limiter
Phi_ij (van Leer 1974 in Rosswog's form) compares the projected slopes of the two sides,

    Phi_ij = max(0, min(1, 4 A / (1 + A)^2)),   A = (r_ij . G_i r_ij) / (r_ij . G_j r_ij),

and falls to zero when the slopes disagree in sign or size. Pairs closer than the mean particle spacing
(particles starting to interpenetrate) get full dissipation back through a Gaussian in eta = r / h (Rosswog
2020 eq. 31).

Two choices of gpusph keep the properties the Monaghan (1997) viscosity has: the reconstructed approach speed is
clipped to [w_ij, 0] (the reconstruction only removes dissipation, never adds any, and receding pairs get
none), and the heating term keeps the raw w_ij, so total energy is conserved exactly and the entropy change
of every pair is non-negative. G is the linearly exact estimate G = D C^-1 (Price 2012 eq. 52-53 in the
matrix form of Frontiere et al. 2017), with particle masses as weights: exact for a linear field on any
particle arrangement.
"""

from ..source.codegen import shared

CLOSE_PAIR_WIDTH = 0.1  # width of the close-pair Gaussian in units of the support radius (Rosswog's 0.2 h)
MIN_DETERMINANT = 1.0e-2  # det C below this times rho^d: too one-sided a neighbourhood to correct


@shared
def corrected_gradient_row(row_sums, c_x, c_y, c_z, rho):
    """One row of G = D C^-1 from its row of D = sum_j m_j (v_j - v_i) (x) grad_i W_ij and the rows of
    C = sum_j m_j (x_j - x_i) (x) grad_i W_ij (C = rho I for a uniform neighbourhood). The columns of C^-1 are
    cross(c_y, c_z), cross(c_z, c_x), cross(c_x, c_y) over det C. Where C is nearly singular (neighbours on
    one side only: a free surface) the plain SPH estimate D / rho is returned."""
    col_x = cross(c_y, c_z)
    det = dot(c_x, col_x)
    row = row_sums / rho
    if det > real(MIN_DETERMINANT) * pow(rho, real(DIM_REAL)):
        row = vec3(dot(row_sums, col_x), dot(row_sums, cross(c_z, c_x)), dot(row_sums, cross(c_x, c_y))) / det
    return row


@shared
def gradient_trace(row_x, row_y, row_z):
    """div v = tr G from the rows of the velocity gradient (unused dimensions' rows are zero)."""
    return row_x[0] + row_y[1] + row_z[2]


@shared
def slope_limiter(slope_i, slope_j):
    """Phi = 4 A / (1 + A)^2 with A = slope_i / slope_j, written symmetrically as 4 s_i s_j / (s_i + s_j)^2
    (at most 1; zero for slopes of opposite sign or when both vanish)."""
    total = slope_i + slope_j
    phi = real(0.0)
    if total * total > real(0.0):
        phi = fmin(fmax(real(4.0) * slope_i * slope_j / (total * total), real(0.0)), real(1.0))
    return phi


@shared
def close_pair_factor(eta, eta_crit):
    """1 for eta = r / max(h_i, h_j) beyond the mean spacing eta_crit; a Gaussian towards 0 inside it."""
    factor = real(1.0)
    if eta < eta_crit:
        x = (eta - eta_crit) / real(CLOSE_PAIR_WIDTH)
        factor = exp(-x * x)
    return factor


@shared
def reconstructed_approach(w_ij, d, r_inv, jump_i, jump_j, eta, eta_crit, residual):
    """The approach speed the viscosity is given: w_ij minus the part the two linear extrapolations explain.

    d = x_i - x_j, jump_i = G_i d and jump_j = G_j d (the velocity differences each side's gradient predicts
    over the pair); ``residual`` is the fraction of the jump always left to the viscosity. Clipped to [w_ij, 0]:
    never more dissipation than the raw pair, none for receding pairs."""
    phi = slope_limiter(dot(d, jump_i), dot(d, jump_j)) * close_pair_factor(eta, eta_crit) * (real(1.0) - residual)
    w_rec = w_ij - real(0.5) * phi * dot(jump_i + jump_j, d) * r_inv
    return fmin(fmax(w_rec, w_ij), real(0.0))
