"""Classic SPH with the internal energy and the asymmetric first law (the lecture's "asymmetric form").

dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_bar_ij and du_i/dt = P_i/rho_i^2 sum_j m_j v_ij .
grad_i W_bar_ij: the heating of particle i uses its own pressure only (Monaghan 1992 eq. 2.23), no grad-h.
"""

from ...source.codegen import shared
from ..eos import energy_unchanged as internal_energy_from_thermal
from ..eos import energy_unchanged as thermal_from_internal_energy
from ..eos import energy_unchanged as thermal_rate_from_heating
from ..eos import pressure_from_energy as pressure_from_thermal
from .common import classic_force_factor as particle_force_factor
from .common import classic_pressure_pair as pressure_pair
from .common import kernel_average_gradient as mean_kernel_gradient
from .common import mass_density_end as end_density
from .common import mass_density_predict as predict_state

NAME = "energy-asymmetric"
THERMAL = "energy"
DESCRIPTION = "energy-asymmetric: classic SPH, u evolved, du_i/dt = P_i/rho_i^2 sum_j m_j v_ij.grad W_bar, no grad-h"


@shared
def pressure_heating(m_w, factor_i, factor_j, dw_i, dw_mean):
    """du_i/dt += m_j w_ij P_i/rho_i^2 dW_bar/dr."""
    return m_w * (factor_i * dw_mean)
