"""Softened Newtonian gravity: the pair law and the multipole expansion of a tree node (shared source).

Softening: the potential of a point mass smoothed with the cubic spline kernel itself (Springel, Yoshida &
White 2001; GADGET-2, Springel 2005, eqs. 4 and 71-72 of its code paper): with support radius
h_s = SOFTENING_SUPPORT * epsilon (epsilon the Plummer-equivalent softening length, h_s = 2.8 epsilon) and
u = r / h_s, the potential of mass m is phi = G m W2(u) / h_s and its acceleration -G m (x_i - x_j) W3(u) / h_s^3,
both exactly Newtonian (-1/u, 1/u^3) from u = 1 on:

    W2(u) = 16/3 u^2 - 48/5 u^4 + 32/5 u^5 - 14/5                           0 <= u < 1/2
          = 1/(15 u) + 32/3 u^2 - 16 u^3 + 48/5 u^4 - 32/15 u^5 - 16/5      1/2 <= u < 1
    W3(u) = 32/3 - 192/5 u^2 + 32 u^3                                       0 <= u < 1/2
          = 64/3 - 48 u + 192/5 u^2 - 32/3 u^3 - 1/(15 u^3)                 1/2 <= u < 1

A tree node far from particle i (every particle of the node farther than the softening) acts through its
mass M, centre of mass and traceless quadrupole Q = sum m (3 s s^T - |s|^2 I) about it (s = x - com): with
d = x_i - com, phi = -G (M / r + d.Q.d / (2 r^5)) and a = -grad phi = G (-M d / r^3 + Q d / r^5
- 5/2 (d.Q.d) d / r^7). Q is stored as its diagonal (xx, yy, zz) and off-diagonal (xy, xz, yz) triples.
"""

from ..source.codegen import shared

SOFTENING_SUPPORT = 2.8  # the spline's support radius in units of the Plummer-equivalent softening (GADGET-2)
# The spline's coefficients, named: the compilers bind module floats at float64 (a Warp literal is float32).
C_32_3 = 32.0 / 3.0
C_64_3 = 64.0 / 3.0
C_16_3 = 16.0 / 3.0
C_32_15 = 32.0 / 15.0
C_1_15 = 1.0 / 15.0
C_192_5 = 192.0 / 5.0
C_48_5 = 48.0 / 5.0
C_32_5 = 32.0 / 5.0
C_14_5 = 14.0 / 5.0
C_16_5 = 16.0 / 5.0


@shared
def softened_force_factor(r, h_s):
    """W3(r / h_s) / h_s^3: the acceleration of i by a unit mass j is -G (x_i - x_j) times this."""
    factor = real(0.0)
    if r >= h_s:
        factor = real(1.0) / (r * r * r)
    else:
        h_inv = real(1.0) / h_s
        u = r * h_inv
        u2 = u * u
        w3 = real(0.0)
        if u < real(0.5):
            w3 = real(C_32_3) - real(C_192_5) * u2 + real(32.0) * u2 * u
        else:
            w3 = (real(C_64_3) - real(48.0) * u + real(C_192_5) * u2 - real(C_32_3) * u2 * u
                  - real(C_1_15) / (u2 * u))
        factor = w3 * h_inv * h_inv * h_inv
    return factor


@shared
def softened_potential(r, h_s):
    """W2(r / h_s) / h_s: the potential of a unit mass at distance r is G times this (-1/r beyond h_s)."""
    value = real(0.0)
    if r >= h_s:
        value = real(-1.0) / r
    else:
        h_inv = real(1.0) / h_s
        u = r * h_inv
        u2 = u * u
        w2 = real(0.0)
        if u < real(0.5):
            w2 = real(C_16_3) * u2 - real(C_48_5) * u2 * u2 + real(C_32_5) * u2 * u2 * u - real(C_14_5)
        else:
            w2 = (real(C_1_15) / u + real(C_32_3) * u2 - real(16.0) * u2 * u + real(C_48_5) * u2 * u2
                  - real(C_32_15) * u2 * u2 * u - real(C_16_5))
        value = w2 * h_inv
    return value


@shared
def quadrupole_times(d, diagonal, off):
    """Q d for the symmetric Q of diagonal (xx, yy, zz) and off-diagonal (xy, xz, yz)."""
    return vec3(diagonal[0] * d[0] + off[0] * d[1] + off[1] * d[2],
                off[0] * d[0] + diagonal[1] * d[1] + off[2] * d[2],
                off[1] * d[0] + off[2] * d[1] + diagonal[2] * d[2])


@shared
def multipole_acceleration(d, mass, diagonal, off):
    """a / G of a node (mass, traceless quadrupole) at d = x_i - com: -M d / r^3 + Q d / r^5 - 5/2 (d.Q.d) d / r^7."""
    r2 = dot(d, d)
    r_inv = real(1.0) / sqrt(r2)
    r2_inv = r_inv * r_inv
    r3_inv = r_inv * r2_inv
    q_d = quadrupole_times(d, diagonal, off)
    r5_inv = r3_inv * r2_inv
    return d * (-mass * r3_inv - real(2.5) * dot(d, q_d) * r5_inv * r2_inv) + q_d * r5_inv


@shared
def multipole_potential(d, mass, diagonal, off):
    """phi / G of a node at d = x_i - com: -M / r - (d.Q.d) / (2 r^5)."""
    r2 = dot(d, d)
    r_inv = real(1.0) / sqrt(r2)
    r2_inv = r_inv * r_inv
    return -mass * r_inv - real(0.5) * dot(d, quadrupole_times(d, diagonal, off)) * r_inv * r2_inv * r2_inv


@shared
def shifted_quadrupole(s, mass):
    """The diagonal of m (3 s s^T - |s|^2 I): a mass m at s from the centre it is expanded about (the
    off-diagonal is 3 m (s_x s_y, s_x s_z, s_y s_z), ``shifted_quadrupole_off``)."""
    s2 = dot(s, s)
    return vec3(mass * (real(3.0) * s[0] * s[0] - s2), mass * (real(3.0) * s[1] * s[1] - s2),
                mass * (real(3.0) * s[2] * s[2] - s2))


@shared
def shifted_quadrupole_off(s, mass):
    return vec3(real(3.0) * mass * s[0] * s[1], real(3.0) * mass * s[0] * s[2], real(3.0) * mass * s[1] * s[2])


@shared
def gravity_timestep(accel_magnitude, softening, eta):
    """GADGET-2's dt_i = sqrt(2 eta epsilon / |a_i|) (Springel 2005, eq. 34)."""
    dt = real(FAR)
    if accel_magnitude > real(0.0):
        dt = sqrt(real(2.0) * eta * softening / accel_magnitude)
    return dt
