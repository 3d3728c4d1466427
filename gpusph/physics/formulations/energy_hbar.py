"""Classic SPH with the internal energy, no grad-h terms, the kernel at the mean smoothing length.

dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W(r_ij, h_bar), h_bar = (h_i + h_j)/2, and
du_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) v_ij . grad_i W (Hernquist & Katz 1989; the lecture's
"standard energy formulation").
"""

from ...source.codegen import shared
from ..eos import energy_unchanged as internal_energy_from_thermal
from ..eos import energy_unchanged as thermal_from_internal_energy
from ..eos import energy_unchanged as thermal_rate_from_heating
from ..eos import pressure_from_energy as pressure_from_thermal
from .common import classic_force_factor as particle_force_factor
from .common import classic_pressure_pair as pressure_pair
from .common import mass_density_end as end_density
from .common import mass_density_predict as predict_state

NAME = "energy-hbar"
THERMAL = "energy"
DESCRIPTION = "energy-hbar: classic SPH, u evolved, no grad-h, W(r, (h_i + h_j)/2) (Hernquist & Katz 1989)"


@shared
def mean_kernel_gradient(r, h_i, h_j, dw_i, dw_j):
    """dW/dr (r, (h_i + h_j) / 2)."""
    return kernel_gradient_magnitude(r, real(0.5) * (h_i + h_j))


@shared
def pressure_heating(m_w, factor_i, factor_j, dw_i, dw_mean):
    """du_i/dt += m_j w_ij (P_i/rho_i^2 + P_j/rho_j^2)/2 dW_bar/dr (symmetric)."""
    return m_w * (real(0.5) * (factor_i + factor_j) * dw_mean)
