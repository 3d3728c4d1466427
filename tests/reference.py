"""O(N^2) NumPy references of the engine's sums, written from the equations (not from the engine's pair functions)."""

import numpy as np

from gpusph.host import host_physics


def pair_separations(pos, domain):
    """r_ij = x_i - x_j with nearest images on periodic axes, (N, N, 3)."""
    d = pos[:, None, :] - pos[None, :, :]
    for axis in range(domain.dim):
        if domain.periodic[axis]:
            box = domain.size[axis]
            d[..., axis] -= box * np.round(d[..., axis] / box)
    return d


def kernel_table(r, h, dim):
    """W(r, h) for arrays (vectorised cubic spline, u = r / h)."""
    from gpusph.physics.kernels import CUBIC_SPLINE_NORM

    u = r / h
    w = np.where(u < 0.5, 1 + 6 * u * u * (u - 1), np.where(u < 1, 2 * (1 - u) ** 3, 0.0))
    return CUBIC_SPLINE_NORM[dim] / h ** dim * w


def density(pos, mass, h, domain):
    r = np.linalg.norm(pair_separations(pos, domain), axis=-1)
    return (mass[None, :] * kernel_table(r, h[:, None], domain.dim)).sum(axis=1)


def neighbour_counts(pos, h, domain):
    r = np.linalg.norm(pair_separations(pos, domain), axis=-1)
    n = len(pos)
    within_own = r < h[:, None]
    within_max = (r < np.maximum(h[:, None], h[None, :])) & ~np.eye(n, dtype=bool)
    return within_own.sum(axis=1), within_max.sum(axis=1)


def check_kernel_table_against_shared_source(dim):
    """kernel_table is the vectorised twin of the shared kernel_value (asserted in tests)."""
    phys = host_physics(dim)
    r = np.linspace(0, 1.2, 97)
    return np.max(np.abs(np.vectorize(phys.kernel_value)(r, 1.0) - kernel_table(r, 1.0, dim)))


def kernel_gradient_table(r, h, dim):
    """dW/dr (r, h) for arrays."""
    from gpusph.physics.kernels import CUBIC_SPLINE_NORM

    u = r / h
    dw = np.where(u < 0.5, u * (18 * u - 12), np.where(u < 1, -6 * (1 - u) ** 2, 0.0))
    return CUBIC_SPLINE_NORM[dim] / h ** (dim + 1) * dw


ENTROPY_VARIABLE = ("entropy", "pressure-entropy", "entropy-wbar")  # formulations evolving A, not u


def forces(data, domain, gamma, alpha, viscosity=True, balsara=False, formulation="entropy", alpha_u=None):
    """Accelerations and d(thermal)/dt of each formulation of the seed, with its viscosity and (alpha_u) Price
    (2008) conduction, O(N^2), written from the equations, not from the engine's pair functions."""
    d = pair_separations(data["pos"], domain)
    r = np.linalg.norm(d, axis=-1)
    np.fill_diagonal(r, np.inf)
    h, rho, m, p = data["h"], data["rho"], data["mass"], data["pressure"]
    dw_i = kernel_gradient_table(r, h[:, None], domain.dim)
    dw_j = kernel_gradient_table(r, h[None, :], domain.dim)
    if formulation == "energy-hbar":
        dw_mean = kernel_gradient_table(r, 0.5 * (h[:, None] + h[None, :]), domain.dim)
    else:
        dw_mean = 0.5 * (dw_i + dw_j)
    w = np.sum((data["vel"][:, None, :] - data["vel"][None, :, :]) * d, axis=-1) / r
    if formulation == "pressure-entropy":
        # from scratch: the mass density and its grad-h factor, y_i = sum_j x_j W_ij(h_i), x = m A^(1/gamma)
        dim = domain.dim
        r0 = r.copy()
        np.fill_diagonal(r0, 0.0)
        w_i = kernel_table(r0, h[:, None], dim)
        u = r0 / h[:, None]
        dw_shape = np.where(u < 0.5, u * (18 * u - 12), np.where(u < 1, -6 * (1 - u) ** 2, 0.0))
        from gpusph.physics.kernels import CUBIC_SPLINE_NORM
        shape = np.where(u < 0.5, 1 + 6 * u * u * (u - 1), np.where(u < 1, 2 * (1 - u) ** 3, 0.0))
        dwdh = -CUBIC_SPLINE_NORM[dim] / h[:, None] ** (dim + 1) * (dim * shape + u * dw_shape)
        x = m * data["entropy"] ** (1.0 / gamma)
        rho_mass = (m[None, :] * w_i).sum(axis=1)
        drho = (m[None, :] * dwdh).sum(axis=1)
        f = 1.0 / (1.0 + h * drho / (dim * rho_mass))
        y = (x[None, :] * w_i).sum(axis=1)
        dy = (x[None, :] * dwdh).sum(axis=1)
        q = h * f * dy / (dim * rho_mass)
        big_y = y ** (gamma - 2)
        g_ij = 1 - q[:, None] * m[None, :] / x[None, :]
        g_ji = 1 - q[None, :] * m[:, None] / x[:, None]
        pair = (x[:, None] * x[None, :] / (m[:, None] * m[None, :])) * (big_y[:, None] * g_ij * dw_i
                                                                         + big_y[None, :] * g_ji * dw_j)
        du = 0.0 * rho
    elif formulation in ("entropy", "energy"):
        factor = data["grad_h"] * p / rho ** 2
        pair = factor[:, None] * dw_i + factor[None, :] * dw_j
        du = factor * np.sum(m[None, :] * w * dw_i, axis=1) if formulation == "energy" else 0.0 * rho
    elif formulation == "geometric":
        g = np.sqrt(p) / rho
        pair = 2 * g[:, None] * g[None, :] * dw_mean
        du = np.sum(m[None, :] * g[:, None] * g[None, :] * w * dw_mean, axis=1)
    else:  # classic SPH: (P_i/rho_i^2 + P_j/rho_j^2) grad W_bar
        q = p / rho ** 2
        pair = (q[:, None] + q[None, :]) * dw_mean
        if formulation == "entropy-wbar":  # A is evolved: no adiabatic term
            du = 0.0 * rho
        elif formulation == "energy-asymmetric":  # du_i/dt = P_i/rho_i^2 sum_j m_j v_ij . grad W_bar
            du = q * np.sum(m[None, :] * w * dw_mean, axis=1)
        else:
            du = 0.5 * np.sum(m[None, :] * (q[:, None] + q[None, :]) * w * dw_mean, axis=1)
    c = data["c_sound"]
    rho_mean = 0.5 * (rho[:, None] + rho[None, :])
    if viscosity:
        a_ij = alpha * (0.5 * (data["balsara"][:, None] + data["balsara"][None, :]) if balsara else 1.0)
        pi = np.where(w < 0, -0.5 * a_ij * (c[:, None] + c[None, :] - 3 * w) * w / rho_mean, 0.0)
        pair = pair + pi * dw_mean
        du = du + 0.5 * np.sum(m[None, :] * pi * w * dw_mean, axis=1)
    if alpha_u is not None:
        u = p / ((gamma - 1) * rho)
        v_u = np.sqrt(np.abs(p[:, None] - p[None, :]) / rho_mean)
        du = du + np.sum(m[None, :] * alpha_u * v_u * (u[:, None] - u[None, :]) / rho_mean * dw_mean, axis=1)
    accel = -np.sum((m[None, :] * pair / r)[..., None] * d, axis=1)
    rate = (gamma - 1) / rho ** (gamma - 1) * du if formulation in ENTROPY_VARIABLE else du
    return accel, rate
