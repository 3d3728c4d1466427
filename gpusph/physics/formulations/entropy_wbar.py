"""Classic SPH with the entropic function A evolved (the lecture's "standard entropy formulation").

dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_bar_ij with P_i = A_i rho_i^gamma and A constant
but for the viscosity (Springel & Hernquist 2002, sect. 2): without the grad-h terms the equations of motion
do not follow from a Lagrangian, so total energy is conserved only as well as h is constant.
"""

from ..eos import entropy_from_internal_energy as thermal_from_internal_energy
from ..eos import entropy_rate_from_heating as thermal_rate_from_heating
from ..eos import internal_energy_from_entropy as internal_energy_from_thermal
from ..eos import pressure_from_entropy as pressure_from_thermal
from .common import classic_force_factor as particle_force_factor
from .common import classic_pressure_pair as pressure_pair
from .common import kernel_average_gradient as mean_kernel_gradient
from .common import mass_density_end as end_density
from .common import mass_density_predict as predict_state
from .common import no_pressure_heating as pressure_heating

NAME = "entropy-wbar"
THERMAL = "entropy"
DESCRIPTION = "entropy-wbar: classic SPH, A evolved, no grad-h, W_bar = [W(h_i) + W(h_j)]/2"
