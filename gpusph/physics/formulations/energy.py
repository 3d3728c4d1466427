"""The Springel & Hernquist (2002) equations of motion with the internal energy integrated.

du_i/dt = f_i P_i/rho_i^2 sum_j m_j v_ij . grad_i W_ij(h_i): conserves energy; entropy only up to the
accuracy of the h iteration.
"""

from ...source.codegen import shared
from ..eos import energy_unchanged as internal_energy_from_thermal
from ..eos import energy_unchanged as thermal_from_internal_energy
from ..eos import energy_unchanged as thermal_rate_from_heating
from ..eos import pressure_from_energy as pressure_from_thermal
from .common import mass_density_end as end_density
from .common import mass_density_predict as predict_state
from .common import grad_h_force_factor as particle_force_factor
from .common import grad_h_pressure_pair as pressure_pair
from .common import kernel_average_gradient as mean_kernel_gradient

NAME = "energy"
THERMAL = "energy"
DESCRIPTION = "energy: u evolved with the grad-h equations of Springel & Hernquist (2002)"


@shared
def pressure_heating(m_w, factor_i, factor_j, dw_i, dw_mean):
    """du_i/dt += m_j w_ij f_i P_i/rho_i^2 dW_ij(h_i)/dr."""
    return m_w * (factor_i * dw_i)
