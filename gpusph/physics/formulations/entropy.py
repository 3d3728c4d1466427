"""Springel & Hernquist (2002): the fully conservative entropy formulation (the default).

Lagrangian L = sum 1/2 m_i v_i^2 - 1/(gamma - 1) sum m_i A_i rho_i^(gamma - 1) with the constraints
V_d h_i^d rho_i = M_sph gives dv_i/dt = - sum_j m_j [f_i P_i/rho_i^2 grad_i W_ij(h_i) + f_j P_j/rho_j^2
grad_i W_ij(h_j)]; A changes only by the viscosity (and conduction, cooling). Conserves energy and entropy.
"""

from ..eos import entropy_from_internal_energy as thermal_from_internal_energy
from ..eos import entropy_rate_from_heating as thermal_rate_from_heating
from ..eos import internal_energy_from_entropy as internal_energy_from_thermal
from ..eos import pressure_from_entropy as pressure_from_thermal
from .common import mass_density_end as end_density
from .common import mass_density_predict as predict_state
from .common import grad_h_force_factor as particle_force_factor
from .common import grad_h_pressure_pair as pressure_pair
from .common import kernel_average_gradient as mean_kernel_gradient
from .common import no_pressure_heating as pressure_heating

NAME = "entropy"
THERMAL = "entropy"
DESCRIPTION = "entropy (Springel & Hernquist 2002): A evolved, grad-h terms, fully conservative"
