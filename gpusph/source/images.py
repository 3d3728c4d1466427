"""SPH-interpolated images, one pixel per thread: a slice through the gas, or its column along a line of sight.

A pixel at x gathers every particle whose kernel reaches it, r < h_j: the scatter form of the SPH interpolant,
A(x) = sum_j (m_j / rho_j) A_j W(|x - x_j|, h_j) (Springel 2010, eq. 5 with each particle's own h), as
splash, sarracen and yt draw it. It is the symmetric walk at h_i = 0: each grid level searched out to its
largest h, the cells whose largest h cannot reach x left out, so a gather without atomics finds what a
particle-by-particle scatter would. Per pixel three sums, with K_j the kernel's weight m_j W(r, h_j) (slice)
or m_j F(R / h_j) / h_j^2 (column: the kernel integrated along the line of sight, tabulated):

    sum_j K_j q_j,    sum_j K_j / rho_j,    sum_j K_j

``q_j`` is the particle array ``quantity``. A slice with q_j = A_j / rho_j gives the interpolant (the first
sum) and its normalisation (the second, 1 where the particles fill space: Shepard's correction divides by it);
the third is the SPH density there. A column with q_j = A_j gives the density-weighted mean of A along the
line of sight (first over third), the third alone the column density. The image maker
(``gpusph.render.images``) projects the particles onto the image plane and builds a 2D grid for a column.
"""

from .codegen import launch, loop, shared
from .fields import COLUMN_ENTRIES

COLUMN_INTERVALS = float(COLUMN_ENTRIES - 1)  # a float constant: the compilers bind module floats at float64


@shared
def pixel_centre(p, params, iparams):
    """The centre of pixel p (row-major, ``I_IMAGE_WIDTH`` pixels across) in the run's coordinates, wrapped
    into the box on periodic axes (an image may reach past it)."""
    width = iparams[I_IMAGE_WIDTH]
    u = real(p % width) + real(0.5)
    v = real(p // width) + real(0.5)
    return wrap_position(vec3(params[P_IMAGE_ORIGIN] + u * params[P_IMAGE_STEP_U] + v * params[P_IMAGE_STEP_V],
                params[P_IMAGE_ORIGIN + 1] + u * params[P_IMAGE_STEP_U + 1] + v * params[P_IMAGE_STEP_V + 1],
                params[P_IMAGE_ORIGIN + 2] + u * params[P_IMAGE_STEP_U + 2] + v * params[P_IMAGE_STEP_V + 2]),
                         params)


@loop
def column_shape(q, column_kernel):
    """F(q) h^2 of the tabulated column kernel, linear between its COLUMN_ENTRIES entries (0 from q = 1 on)."""
    s = q * real(COLUMN_INTERVALS)
    k = to_int(floor(s))
    value = real(0.0)
    if k < COLUMN_ENTRIES - 1:
        t = s - real(k)
        value = column_kernel[k] * (real(1.0) - t) + column_kernel[k + 1] * t
    return value


@launch(when="images", images=True, eager=False)
def image_pixels(p, pos, h, mass, rho, quantity, column_kernel, pixels, cell_start, cell_end, cell_h_max, params,
                 iparams):
    """Pixel p of a slice (the particles' kernels W(r, h_j) of the run's dimension at the pixel's centre) or,
    where ``I_IMAGE_COLUMN`` is 1, of a column (the particles projected onto the image plane, a 2D
    configuration, each weighing its kernel integrated along the line of sight, F(R / h_j) / h_j^2)."""
    x_p = pixel_centre(p, params, iparams)
    column = iparams[I_IMAGE_COLUMN]
    sum_q = real(0.0)
    sum_volume = real(0.0)
    sum_mass = real(0.0)
    for j in neighbours_symmetric(x_p, real(0.0)):
        d = separation(x_p, pos[j], params)
        r2 = dot(d, d)
        h_j = h[j]
        if r2 < h_j * h_j:
            h_inv = real(1.0) / h_j
            u = sqrt(r2) * h_inv
            shape = real(0.0)
            if column == 1:
                shape = h_inv * h_inv * column_shape(u, column_kernel)
            else:
                shape = kernel_norm(h_inv) * kernel_w(u)
            weight = mass[j] * shape
            sum_q += weight * quantity[j]
            sum_volume += weight / rho[j]
            sum_mass += weight
    pixels[p] = vec3(sum_q, sum_volume, sum_mass)
