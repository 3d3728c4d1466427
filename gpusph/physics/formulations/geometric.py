"""The geometric-mean symmetrisation of the pressure term: sqrt(P_i P_j) / (rho_i rho_j).

Using grad P = 2 sqrt(P) grad sqrt(P) (Springel's lecture, "symmetrization choices"): dv_i/dt = -sum_j m_j
2 sqrt(P_i P_j)/(rho_i rho_j) grad_i W_bar, du_i/dt = sum_j m_j sqrt(P_i P_j)/(rho_i rho_j) v_ij . grad_i W_bar.
"""

from ...source.codegen import loop, shared
from ..eos import energy_unchanged as internal_energy_from_thermal
from ..eos import energy_unchanged as thermal_from_internal_energy
from ..eos import energy_unchanged as thermal_rate_from_heating
from ..eos import pressure_from_energy as pressure_from_thermal
from .common import mass_density_end as end_density
from .common import mass_density_predict as predict_state
from .common import kernel_average_gradient as mean_kernel_gradient

NAME = "geometric"
THERMAL = "energy"
DESCRIPTION = "geometric: u evolved, pressure term sqrt(P_i P_j)/(rho_i rho_j), W_bar, no grad-h"


@shared
def particle_force_factor(grad_h, pressure, rho):
    """sqrt(P_i) / rho_i."""
    return sqrt(pressure) / rho


@loop
def pressure_pair(i, j, factor_i, factor_j, dw_i, dw_j, dw_mean, mass, thermal_pred, grad_h, params):
    """2 sqrt(P_i P_j)/(rho_i rho_j) dW_bar/dr."""
    return real(2.0) * factor_i * factor_j * dw_mean


@shared
def pressure_heating(m_w, factor_i, factor_j, dw_i, dw_mean):
    """du_i/dt += m_j w_ij sqrt(P_i P_j)/(rho_i rho_j) dW_bar/dr."""
    return m_w * (factor_i * factor_j * dw_mean)
